//! Output helpers: atomic file writes (temp file + rename), report folders that appear only
//! when complete, and JSON printing.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically: a temp file in the same folder, flushed and synced,
/// then renamed over `path`. A crash leaves either the old file or the new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .context("output path has no file name")?
        .to_string_lossy()
        .to_string();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let res = (|| -> Result<()> {
        let mut f = std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path).with_context(|| format!("cannot rename into {}", path.display()))?;
        Ok(())
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

/// A report folder built under a temporary name and renamed into place by
/// [`ReportDir::finish`]; if the run fails, the partial folder is removed on drop and any
/// previous complete report stays untouched.
pub struct ReportDir {
    final_path: PathBuf,
    work: PathBuf,
    finished: bool,
}

impl ReportDir {
    /// Starts a report destined for `path`.
    pub fn create(path: &Path) -> Result<Self> {
        let parent = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
        let name = path
            .file_name()
            .context("report path has no folder name")?
            .to_string_lossy()
            .to_string();
        let work = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if work.exists() {
            std::fs::remove_dir_all(&work)?;
        }
        std::fs::create_dir_all(&work).with_context(|| format!("cannot create {}", work.display()))?;
        Ok(ReportDir {
            final_path: path.to_path_buf(),
            work,
            finished: false,
        })
    }

    /// Path of a file inside the (temporary) report folder; creates sub-folders.
    pub fn file(&self, rel: &str) -> Result<PathBuf> {
        let p = self.work.join(rel);
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d)?;
        }
        Ok(p)
    }

    /// Writes a file inside the report folder.
    pub fn write(&self, rel: &str, bytes: &[u8]) -> Result<()> {
        write_atomic(&self.file(rel)?, bytes)
    }

    /// Moves the finished report into place (replacing an older one).
    pub fn finish(mut self) -> Result<PathBuf> {
        if self.final_path.exists() {
            let old = self.final_path.with_file_name(format!(
                ".{}.old-{}",
                self.final_path.file_name().unwrap_or_default().to_string_lossy(),
                std::process::id()
            ));
            std::fs::rename(&self.final_path, &old)
                .with_context(|| format!("cannot move the old {} aside", self.final_path.display()))?;
            std::fs::rename(&self.work, &self.final_path)?;
            let _ = std::fs::remove_dir_all(&old);
        } else {
            std::fs::rename(&self.work, &self.final_path)?;
        }
        self.finished = true;
        Ok(self.final_path.clone())
    }
}

impl Drop for ReportDir {
    fn drop(&mut self) {
        if !self.finished {
            let _ = std::fs::remove_dir_all(&self.work);
        }
    }
}

/// Prints a value as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(v: &T) -> Result<()> {
    say(&serde_json::to_string_pretty(v)?)
}

/// Prints a line on stdout; a closed pipe (`amb ... | head`) ends output quietly instead of
/// panicking.
pub fn say(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}") {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}

/// Reads and parses a JSON file, naming the file in errors.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path, what: &str) -> Result<T> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {what} {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("invalid {what} {}", path.display()))
}
