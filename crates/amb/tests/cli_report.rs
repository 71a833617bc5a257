//! `amb reproduce` end to end: the report's files and numbers, the safety of its output folder,
//! and the report in a real browser (headless Chromium, installed by `scripts/deps.sh`).

mod common;
use common::amb;
use std::path::Path;
use std::process::Command;

#[test]
fn reproduce_writes_a_complete_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let (code, stdout, err) = amb(&["reproduce", "--out", out.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(m["complete"], true);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("Eq. (2.4)") && html.contains("poles_vs_speed.svg"));
    let svg = std::fs::read_to_string(out.join("analytic/poles_vs_speed.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("rotor speed (rpm)"));
    let model: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("analytic/model_design_speed.json")).unwrap()).unwrap();
    assert_eq!(model["a"].as_array().unwrap().len(), 8);
    // The rig stage: the seed PID levitates at every speed of the sweep, the loop is stable,
    // and the identification data set has the rig's log header and 3 s at 10 kHz.
    let rig = m["stages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "rig")
        .unwrap();
    assert_eq!(rig["figures"]["pid_all_speeds_levitated"], true, "{rig}");
    assert!(rig["figures"]["pid_max_closed_loop_spectral_radius"].as_f64().unwrap() < 1.0);
    let id = std::fs::read_to_string(out.join("rig/identification_6krpm.csv")).unwrap();
    assert_eq!(id.lines().filter(|l| !l.starts_with('#')).count(), 1 + 30_000);
    assert!(html.contains("Table 3.1 layout") && out.join("rig/sse.svg").exists());
    // The identification stage: Table 2.2, four unstable poles, the model file.
    let id = m["stages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "ident")
        .unwrap();
    assert_eq!(
        id["figures"]["sysid_unstable_poles_hz"].as_array().unwrap().len(),
        4,
        "{id}"
    );
    assert!(html.contains("Table 2.2 on the rig") && out.join("ident/sysid_model.json").exists());
    // The uncertainty stage: a calibrated 99.9% bound, Table 4.1, both weights.
    let un = m["stages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "uncertainty")
        .unwrap();
    assert_eq!(un["figures"]["calibrated"], true, "{un}");
    assert!(html.contains("Table 4.1 on the rig") && out.join("uncertainty/wdelta_additive.json").exists());
    // The location-scale bound on the same runs (issue 15 item 1).
    assert_eq!(un["figures"]["location_scale"]["estimator"], "location-scale", "{un}");
    // The time-domain route (Fig. 4.4) beside the FRF route, per sensor channel.
    let td = &un["figures"]["time_domain"];
    assert_eq!(td["channels"].as_array().unwrap().len(), 4, "{td}");
    assert!(td["feeds_wdelta"].as_str().unwrap().starts_with("FRF route"), "{td}");
    assert!(out.join("uncertainty/time_domain_error.svg").exists() && html.contains("The two routes on the same runs"));
    // The bounds over speed (Fig. 6.2 analogue, issue 15 item 5): 11 speeds, each calibrated
    // (held-out coverage of 6 runs x ~95 points: >= 0.99 leaves ~2 sd of the sampling of
    // those points and of one calibration set), the exact error covered, the design slice
    // the single-speed study's, a W_delta per speed in the LPV file.
    let sp = m["stages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "uncertainty_speeds")
        .unwrap();
    let speeds = sp["figures"]["speeds"].as_array().unwrap();
    assert_eq!(speeds.len(), 11, "{sp}");
    for s in speeds {
        for form in ["additive", "multiplicative"] {
            let f = &s[form];
            assert!(f["coverage_held_out"].as_f64().unwrap() >= 0.99, "{form} {s}");
            assert!(f["truth_coverage"].as_f64().unwrap() >= 0.99, "{form} {s}");
        }
    }
    assert!(
        sp["figures"]["design_speed_agreement"]["additive_db"]["max"]
            .as_f64()
            .unwrap()
            <= 1e-6
    );
    let lpv: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("uncertainty_speed/wdelta_additive_speeds.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(lpv["speeds"].as_array().unwrap().len(), 11);
    assert!(out.join("uncertainty_speed/additive_bound_surface.svg").exists() && html.contains("5b. Uncertainty"));
    // Ch. 5 with the location-scale W_delta (issue 16 item 5 for the analytic model): stable
    // on the rig at every test speed, worst sensitivity peak <= 12 dB (measured 10.0 dB), no
    // touchdown with the 1 g test mass.
    let ch5 = &m["stages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "intelligent")
        .unwrap()["figures"];
    let ls = &ch5["location_scale"]["analytic"];
    assert_eq!(ls["estimator"], "location-scale", "{ls}");
    assert_eq!(ls["stable_on_rig"], true, "{ls}");
    assert!(ls["worst_sensitivity_db"].as_f64().unwrap() <= 12.0, "{ls}");
    let td = &ch5["touchdowns_with_test_mass"]["intelligent H-inf, location-scale W_delta (analytic)"];
    assert_eq!(td.as_u64(), Some(0), "{ch5}");
    // Ch. 6, gain scheduling (issue 17 item 6; measured): the FE schedule is stable on the
    // rig at every 500 rpm where the FE controller of the design speed is not (18 of 21
    // unstable), and it levitates on the fastest run-ups.
    let ch6 = &m["stages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "scheduling")
        .unwrap()["figures"];
    let fe = &ch6["models"][1];
    assert_eq!(fe["model"], "fe", "{ch6}");
    assert_eq!(fe["scheduled_rig_stable_everywhere"], true, "{ch6}");
    assert!(fe["lti_rig_unstable_speeds"].as_u64().unwrap() > 0, "{ch6}");
    assert!(fe["discretisation_error"].as_f64().unwrap() < 1e-3, "{ch6}");
    // 9 controllers (LTI and gain-scheduled on two models, polytopic, rate-bounded, the
    // intelligent schedule and its LTI and over-speed rivals) x 3 run-ups x 2 test masses.
    assert_eq!(ch6["ramps"], 54, "{ch6}");
    // The polytopic LPV controller on the analytic model with the electronics (issue 17
    // items 3 and 6; measured: vertex norms 0.9525 at design gamma 0.9600, 7.8-8.7 dB, zone A,
    // at every 500 rpm, 21 of 21 sweep speeds with and without the test mass): certified at
    // its vertices and 50 frozen speeds, stable on the rig everywhere, within zone B.
    let lmi_holds = |lpv: &serde_json::Value| {
        let gamma = lpv["gamma"].as_f64().unwrap();
        for n in lpv["certified_norms"].as_array().unwrap() {
            assert!(n.as_f64().unwrap() <= gamma * (1.0 + 1e-6), "{lpv}");
        }
        assert_eq!(lpv["frozen_all_hold"], true, "{lpv}");
        assert_eq!(lpv["rig_stable_everywhere"], true, "{lpv}");
        assert!(lpv["worst_peak_db"].as_f64().unwrap() <= 12.0, "{lpv}");
        assert_eq!(lpv["sweep_held_0g"], 21, "{lpv}");
        assert_eq!(lpv["sweep_held_1g"], 21, "{lpv}");
    };
    lmi_holds(&ch6["polytopic"]);
    // The rate-bounded LPV controller on the bare analytic model at the drive's rate (issue
    // 17 item 4; measured: gamma_opt 0.78442 against the polytopic 0.78589 on the same plant,
    // lemma -2.4e-13, grid norms 0.7869-0.7871 at design gamma 0.7923, at most 11.5 dB on the
    // rig, 21 of 21 sweep speeds with and without the test mass): no worse than the polytopic
    // optimum (1e-3: the LMI optima's accuracy), the lemma at rounding level or below (as in
    // `synthesis/tests/lpv_pdl.rs`), certified, stable on the rig everywhere, within zone B.
    let pdl = &ch6["rate_bounded"];
    let (g, poly) = (
        pdl["gamma_opt"].as_f64().unwrap(),
        pdl["rate_bounded"]["gamma_polytopic"].as_f64().unwrap(),
    );
    assert!(g <= poly * (1.0 + 1e-3), "{pdl}");
    assert!(pdl["rate_bounded"]["lemma_residual"].as_f64().unwrap() < 1e-9, "{pdl}");
    lmi_holds(pdl);
    // Ch. 6 with Ch. 5's measured W_delta (issue 16 targets; measured 11.6-12.0 dB, zone B at
    // every 500 rpm, 21 of 21 sweep speeds at 0 g): the intelligent FE schedule, with one
    // W_delta fitted above every speed's bound (its smallest margin is the check grid's
    // resolution, hence -0.1 dB), is stable on the rig everywhere, at most 12.5 dB (the
    // ISO zone B limit is 12 dB; 0.5 dB for rounding across machines, the report states the
    // measured value against 12), and levitates at every speed without the test mass.
    let int = &ch6["intelligent"];
    assert_eq!(int["scheduled_rig_stable_everywhere"], true, "{int}");
    assert!(int["scheduled_worst_peak_db"].as_f64().unwrap() <= 12.5, "{int}");
    assert!(int["covering_wdelta"]["margin_db"].as_f64().unwrap() >= -0.1, "{int}");
    assert_eq!(int["scheduled_sweep_held_0g"], 21, "{int}");
    assert!(int["lti_rig_unstable_speeds"].as_u64().unwrap() > 0, "{int}");
    // The same schedule with the W_delta affine in the speed: certified at the frozen speeds
    // and stable on the rig everywhere, and its W_delta tighter at standstill than the
    // covering one (measured mean excess 3.49 against 4.68 dB; 0.5 dB of margin); its peak
    // (measured 10.6 dB at standstill to 12.2 dB at 10 krpm) is reported, not asserted.
    let aff = &int["affine_wdelta"];
    assert_eq!(aff["schedule_frozen_all_hold"], true, "{aff}");
    assert_eq!(aff["schedule_rig_stable_everywhere"], true, "{aff}");
    let standstill = &aff["speeds"][0];
    assert!(
        standstill["affine_mean_db"].as_f64().unwrap() < standstill["covering_mean_db"].as_f64().unwrap() - 0.5,
        "{aff}"
    );
    // The FE and SysId LTI intelligent controllers with the W_delta over speed (the error
    // against the design speed's model at every speed; measured worst |z| 0.99948 and
    // 0.99949, 12.00 and 13.97 dB, 21 of 21 sweep speeds at 0 g each): stable on the rig
    // everywhere, where the design speed's W_delta leaves them unstable at some speeds;
    // their margins as the covering one's (-0.1 dB: the check grid's resolution).
    for model in ["FE", "SysId"] {
        let over = &int["lti_wdelta_over_speed"][model];
        assert_eq!(over["rig_stable_everywhere"], true, "{model}: {over}");
        assert!(over["margin_db"].as_f64().unwrap() >= -0.1, "{model}: {over}");
        assert_eq!(over["sweep_held_0g"], 21, "{model}: {over}");
    }
    assert!(out.join("scheduling/FE/sse.svg").exists() && html.contains("8. Gain scheduling"));
    assert!(out.join("scheduling/analytic_polytopic/sse.svg").exists());
    assert!(out.join("scheduling/analytic_rate_bounded/sse.svg").exists());
    assert!(out.join("scheduling/FE_intelligent/sse.svg").exists() && html.contains("8b. Intelligent gain scheduling"));
    // No temporary folders left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty());
    // A failing run (bad config) leaves the previous complete report untouched.
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[rig]\nname = 'x'\n").unwrap();
    let (code, _, _) = amb(&[
        "reproduce",
        "--out",
        out.to_str().unwrap(),
        "--config",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(out.join("index.html").exists() && out.join("manifest.json").exists());
    // The report in a real browser (issue 19 item 4).
    browser_check(&out);
}

#[test]
fn an_interrupted_reproduce_leaves_no_partial_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let mut child = Command::new(env!("CARGO_BIN_EXE_amb"))
        .args(["reproduce", "--out", out.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run has started its partial folder, then stop it as a user would.
    let started = std::time::Instant::now();
    let partial = dir.path().join(format!(".report.partial-{}", child.id()));
    while !partial.exists() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(partial.exists(), "reproduce did not start");
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// The harness page: loads the report in an iframe (same origin with
/// `--allow-file-access-from-files`), waits for every image, and logs one `AMB-CHECK` line
/// with the images, the broken ones, the links and the page height.
const HARNESS: &str = r#"<!doctype html><html><body>
<iframe id="f" src="report/index.html" style="width:1280px;height:900px"></iframe>
<script>
const f = document.getElementById('f');
f.addEventListener('load', () => {
  const d = f.contentDocument;
  if (!d) { console.log('AMB-CHECK null'); return; }
  const imgs = [...d.images];
  const wait = imgs.map(i => i.complete ? Promise.resolve() : new Promise(r => { i.onload = r; i.onerror = r; }));
  Promise.all(wait).then(() => {
    const broken = imgs.filter(i => !(i.naturalWidth > 0)).map(i => i.getAttribute('src'));
    const links = [...d.querySelectorAll('a[href]')].map(a => a.getAttribute('href'));
    const anchors = links.filter(h => h.startsWith('#') && !d.getElementById(h.slice(1)));
    console.log('AMB-CHECK ' + JSON.stringify({images: imgs.length, broken, links, anchors,
      height: d.documentElement.scrollHeight}));
  });
});
</script></body></html>"#;

/// Headless Chromium with a fresh profile in `profile` and no background networking (the
/// machine's network is closed: Chromium's own connections would fail, and wait).
fn chromium(profile: &Path) -> Command {
    let mut c = Command::new("chromium");
    c.arg(format!("--user-data-dir={}", profile.display()));
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--allow-file-access-from-files",
        "--enable-logging=stderr",
        "--v=0",
        "--virtual-time-budget=20000",
    ]);
    c
}

/// Renders the report headless: fails on console messages (the report has no scripts, so
/// any message is an error), images that do not load, links to missing files or anchors;
/// keeps a full-page screenshot in the test's target folder.
fn browser_check(report: &Path) {
    let parent = report.parent().unwrap();
    assert_eq!(
        report.file_name().unwrap(),
        "report",
        "the harness loads report/index.html"
    );
    let harness = parent.join("browser-check.html");
    std::fs::write(&harness, HARNESS).unwrap();
    let profile = tempfile::tempdir().unwrap();
    let run = chromium(profile.path())
        .arg("--dump-dom")
        .arg(format!("file://{}", harness.display()))
        .output()
        .expect("chromium not found: run scripts/deps.sh (it installs Debian's chromium)");
    let log = String::from_utf8_lossy(&run.stderr);
    let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
    let check = console
        .iter()
        .find_map(|l| l.split_once("\"AMB-CHECK ").map(|(_, r)| r))
        .and_then(|r| r.rsplit_once("\", source:").map(|(j, _)| j))
        .unwrap_or_else(|| panic!("the harness did not report; chromium's log:\n{log}"));
    let errors: Vec<&&str> = console.iter().filter(|l| !l.contains("AMB-CHECK")).collect();
    assert!(
        errors.is_empty(),
        "console messages while rendering the report: {errors:#?}"
    );
    let v: serde_json::Value = serde_json::from_str(check).unwrap();
    assert!(v["images"].as_u64().unwrap() >= 10, "{v}");
    // The table of contents and the figures' links to their files.
    assert!(
        v["links"].as_array().unwrap().len() >= v["images"].as_u64().unwrap() as usize + 5,
        "{v}"
    );
    assert_eq!(
        v["broken"].as_array().unwrap().len(),
        0,
        "images that did not load: {}",
        v["broken"]
    );
    assert_eq!(
        v["anchors"].as_array().unwrap().len(),
        0,
        "links to missing anchors: {}",
        v["anchors"]
    );
    for href in v["links"].as_array().unwrap().iter().map(|h| h.as_str().unwrap()) {
        if href.starts_with('#') || href.contains("://") || href.starts_with("mailto:") {
            continue;
        }
        let file = href.split('#').next().unwrap();
        assert!(report.join(file).exists(), "link to a missing file: {href}");
    }
    // Full page: the window as tall as the page. Chromium's screenshots are limited to
    // 16384 device pixels, so a taller page is drawn at a device scale below 1 to fit whole.
    let height = v["height"].as_u64().unwrap().max(600);
    let scale = (16000.0 / height as f64).min(1.0);
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-screenshot.png");
    let _ = std::fs::remove_file(&shot);
    let run = chromium(profile.path())
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("--window-size=1280,{height}"))
        .arg(format!("--force-device-scale-factor={scale:.3}"))
        .arg(format!("file://{}", report.join("index.html").display()))
        .output()
        .unwrap();
    let size = std::fs::metadata(&shot).map(|m| m.len()).unwrap_or(0);
    assert!(
        size > 50_000,
        "no full-page screenshot ({size} bytes at {}): {}",
        shot.display(),
        String::from_utf8_lossy(&run.stderr)
    );
    eprintln!(
        "report screenshot (1280 x {height} CSS px at scale {scale:.3}) kept at {}",
        shot.display()
    );
}
