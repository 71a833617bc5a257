//! Writing outputs without losing anything: atomic file writes (temp file + rename), and
//! report folders that appear only when complete, replace only an earlier amb report, and
//! record every file written into them.

use crate::error::{ReportError, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The file that marks a folder as an amb report.
pub const MANIFEST: &str = "manifest.json";

/// Writes `bytes` to `path` atomically: a temp file in the same folder, flushed and synced,
/// then renamed over `path`. A crash leaves either the old file or the new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| ReportError::Output {
            path: path.to_path_buf(),
            reason: "has no file name".into(),
        })?
        .to_string_lossy()
        .to_string();
    if path.is_dir() {
        return Err(ReportError::Output {
            path: path.to_path_buf(),
            reason: "is a folder, not a file".into(),
        });
    }
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let res = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(ReportError::io(path, e));
    }
    Ok(())
}

/// Whether `dir` holds an amb report (a manifest that amb wrote).
pub fn is_amb_report(dir: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) else {
        return false;
    };
    serde_json::from_str::<serde_json::Value>(&text)
        .map(|v| v.get("amb_version").is_some() && v.get("stages").is_some())
        .unwrap_or(false)
}

/// Whether process `pid` is alive (Linux `/proc`; elsewhere every process counts as alive,
/// so nothing is removed).
fn alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// `.NAME.TAG-PID` next to `path` for this process.
fn sibling(path: &Path, tag: &str) -> PathBuf {
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    parent.join(format!(".{name}.{tag}-{}", std::process::id()))
}

/// Undoes this process's unfinished report destined for `path` (for a signal handler): the
/// partial folder is removed, and an earlier report moved aside by [`ReportDir::finish`] is
/// put back if the new one is not yet in place.
pub fn abandon(path: &Path) {
    // The run's other threads keep writing while the handler runs, and a stage may create a
    // subfolder (and so the partial folder) again: remove it until it stays gone for 10 ms,
    // for at most half a second.
    let partial = sibling(path, "partial");
    for _ in 0..50 {
        let _ = std::fs::remove_dir_all(&partial);
        std::thread::sleep(std::time::Duration::from_millis(10));
        if !partial.exists() {
            break;
        }
    }
    let old = sibling(path, "old");
    if old.exists() && !path.exists() {
        let _ = std::fs::rename(&old, path);
    }
}

/// A report folder built under a temporary name (`.NAME.partial-PID` next to it) and
/// renamed into place by [`ReportDir::finish`]. A failed run removes its partial folder and
/// leaves any previous report untouched; partial folders of earlier runs whose process has
/// ended are removed when a new run starts.
pub struct ReportDir {
    final_path: PathBuf,
    work: PathBuf,
    finished: bool,
    written: Mutex<Vec<String>>,
}

impl ReportDir {
    /// Starts a report destined for `path`. Refuses a `path` that is a file, or a folder
    /// that is not an earlier amb report (it would be replaced).
    pub fn create(path: &Path) -> Result<Self> {
        if path.exists() {
            if !path.is_dir() {
                return Err(ReportError::Output {
                    path: path.to_path_buf(),
                    reason: "exists and is not a folder; not replaced (choose another --out)".into(),
                });
            }
            let empty = std::fs::read_dir(path).map(|mut d| d.next().is_none()).unwrap_or(false);
            if !empty && !is_amb_report(path) {
                return Err(ReportError::Output {
                    path: path.to_path_buf(),
                    reason: format!(
                        "exists and is not an amb report (no amb {MANIFEST}); not replaced (choose another --out)"
                    ),
                });
            }
        }
        let parent = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).map_err(|e| ReportError::io(parent, e))?;
        let name = path
            .file_name()
            .ok_or_else(|| ReportError::Output {
                path: path.to_path_buf(),
                reason: "has no folder name".into(),
            })?
            .to_string_lossy()
            .to_string();
        Self::remove_stale(parent, &name);
        let work = sibling(path, "partial");
        if work.exists() {
            std::fs::remove_dir_all(&work).map_err(|e| ReportError::io(&work, e))?;
        }
        std::fs::create_dir_all(&work).map_err(|e| ReportError::io(&work, e))?;
        Ok(ReportDir {
            final_path: path.to_path_buf(),
            work,
            finished: false,
            written: Mutex::new(Vec::new()),
        })
    }

    /// Removes `.NAME.partial-PID` and `.NAME.old-PID` folders of runs that have ended.
    fn remove_stale(parent: &Path, name: &str) {
        let Ok(entries) = std::fs::read_dir(parent) else {
            return;
        };
        for e in entries.flatten() {
            let file = e.file_name().to_string_lossy().to_string();
            for tag in [".partial-", ".old-"] {
                let prefix = format!(".{name}{tag}");
                if let Some(pid) = file.strip_prefix(&prefix).and_then(|p| p.parse::<u32>().ok()) {
                    if pid != std::process::id() && !alive(pid) && e.path().is_dir() {
                        let _ = std::fs::remove_dir_all(e.path());
                    }
                }
            }
        }
    }

    /// Path of a file inside the (temporary) report folder; creates sub-folders. The file
    /// is recorded as written.
    pub fn file(&self, rel: &str) -> Result<PathBuf> {
        let p = self.work.join(rel);
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d).map_err(|e| ReportError::io(d, e))?;
        }
        self.record(rel);
        Ok(p)
    }

    /// A sub-folder of the report (created), for routines that write several files into
    /// it; each file they write is then [`ReportDir::record`]ed.
    pub fn folder(&self, rel: &str) -> Result<PathBuf> {
        let p = self.work.join(rel);
        std::fs::create_dir_all(&p).map_err(|e| ReportError::io(&p, e))?;
        Ok(p)
    }

    /// Records a file written into the report (relative path) by someone else.
    pub fn record(&self, rel: &str) {
        let mut w = self.written.lock().unwrap_or_else(|e| e.into_inner());
        if !w.iter().any(|f| f == rel) {
            w.push(rel.to_string());
        }
    }

    /// Writes a file inside the report folder (atomically) and records it.
    pub fn write(&self, rel: &str, bytes: &[u8]) -> Result<()> {
        write_atomic(&self.file(rel)?, bytes)
    }

    /// The files recorded since the last call (relative to the report folder).
    pub fn take_written(&self) -> Vec<String> {
        std::mem::take(&mut *self.written.lock().unwrap_or_else(|e| e.into_inner()))
    }

    /// Moves the finished report into place, replacing an earlier amb report.
    pub fn finish(mut self) -> Result<PathBuf> {
        let fp = self.final_path.clone();
        if fp.exists() {
            let old = sibling(&fp, "old");
            std::fs::rename(&fp, &old).map_err(|e| ReportError::io(&fp, e))?;
            std::fs::rename(&self.work, &fp).map_err(|e| ReportError::io(&fp, e))?;
            let _ = std::fs::remove_dir_all(&old);
        } else {
            std::fs::rename(&self.work, &fp).map_err(|e| ReportError::io(&fp, e))?;
        }
        self.finished = true;
        Ok(fp)
    }
}

impl Drop for ReportDir {
    fn drop(&mut self) {
        if !self.finished {
            let _ = std::fs::remove_dir_all(&self.work);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_abandoned_report_leaves_the_earlier_one_in_place() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("r");
        // Interrupted while building: the partial folder goes.
        std::fs::create_dir_all(sibling(&out, "partial").join("fe")).unwrap();
        abandon(&out);
        assert!(!sibling(&out, "partial").exists());
        // Interrupted between moving the earlier report aside and renaming the new one in.
        std::fs::create_dir_all(sibling(&out, "old")).unwrap();
        std::fs::write(sibling(&out, "old").join(MANIFEST), "{}").unwrap();
        abandon(&out);
        assert!(out.join(MANIFEST).exists() && !sibling(&out, "old").exists());
    }

    #[test]
    fn a_report_replaces_only_an_earlier_report() {
        let dir = tempfile::tempdir().unwrap();
        // A user's folder is refused and kept.
        let user = dir.path().join("mine");
        std::fs::create_dir(&user).unwrap();
        std::fs::write(user.join("thesis.tex"), "x").unwrap();
        let e = ReportDir::create(&user).err().unwrap().to_string();
        assert!(e.contains("not an amb report") && e.contains("mine"), "{e}");
        assert!(user.join("thesis.tex").exists());
        // A regular file is refused and kept.
        let file = dir.path().join("notes.txt");
        std::fs::write(&file, "keep").unwrap();
        assert!(ReportDir::create(&file).is_err());
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
        // A new report, then a second one replacing it.
        let out = dir.path().join("report");
        for run in 0..2 {
            let r = ReportDir::create(&out).unwrap();
            r.write("a/b.txt", format!("run {run}").as_bytes()).unwrap();
            r.write(MANIFEST, br#"{"amb_version": "0", "stages": []}"#).unwrap();
            assert_eq!(r.take_written(), vec!["a/b.txt".to_string(), MANIFEST.to_string()]);
            r.finish().unwrap();
        }
        assert_eq!(std::fs::read_to_string(out.join("a/b.txt")).unwrap(), "run 1");
        // Nothing hidden left behind.
        let hidden: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
            .collect();
        assert!(hidden.is_empty(), "{hidden:?}");
    }

    #[test]
    fn stale_partial_folders_of_dead_runs_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        // pid 0 is never a user process; u32::MAX - 1 is above any pid_max.
        let stale = dir.path().join(format!(".r.partial-{}", u32::MAX - 1));
        std::fs::create_dir(&stale).unwrap();
        std::fs::write(stale.join("big"), "x").unwrap();
        let r = ReportDir::create(&dir.path().join("r")).unwrap();
        assert!(!stale.exists());
        drop(r);
        assert!(
            std::fs::read_dir(dir.path()).unwrap().next().is_none(),
            "a failed run leaves nothing"
        );
    }
}
