//! Property-based fuzzing of every file reader (issue 19, deliver 1): arbitrary text and
//! seeded mutations of valid files (byte flips, insertions, deletions, truncations,
//! duplicated lines). The property: a typed error or a valid value, never a panic.
//! 1000-5000 cases per reader, about a second in all (the readers only parse and validate).

use lti::rng::Xorshift64;
use proptest::prelude::*;

/// `text` with 1-4 seeded mutations.
fn mutate(text: &[u8], seed: u64) -> Vec<u8> {
    let mut r = Xorshift64::new(seed | 1);
    let mut v = text.to_vec();
    let k = 1 + (r.next_u64() % 4) as usize;
    for _ in 0..k {
        let len = v.len().max(1);
        let at = (r.next_u64() as usize) % len;
        match r.next_u64() % 6 {
            0 if !v.is_empty() => v[at] = r.next_u64() as u8,
            1 => v.insert(
                at.min(v.len()),
                b"0-9.e+[]{}\",=\n#nanINF"[(r.next_u64() % 20) as usize],
            ),
            2 if !v.is_empty() => {
                let end = (at + 1 + (r.next_u64() % 40) as usize).min(v.len());
                v.drain(at..end);
            }
            3 => v.truncate(at),
            4 => {
                // Duplicate the line around `at`.
                let s = v[..at.min(v.len())]
                    .iter()
                    .rposition(|&b| b == b'\n')
                    .map_or(0, |p| p + 1);
                let e = v[at.min(v.len())..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .map_or(v.len(), |p| at + p + 1);
                let line = v[s..e.min(v.len())].to_vec();
                let pos = e.min(v.len());
                v.splice(pos..pos, line);
            }
            _ if !v.is_empty() => {
                // A number replaced by an extreme one.
                let extreme: &[u8] =
                    [&b"1e308"[..], b"-1e308", b"0", b"-0", b"1e-300", b"nan", b"inf"][(r.next_u64() % 7) as usize];
                v.splice(at..(at + 1).min(v.len()), extreme.iter().copied());
            }
            _ => {}
        }
    }
    v
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const RIG: &str = study::config::DEFAULT_RIG_TOML;
const WEIGHTS: &str = include_str!("../../../reference/p1-weights.toml");
const PLANT: &str = include_str!("../../../reference/p1-amb-mixsyn.json");

fn csv_log() -> String {
    let mut s = String::from("t,u1,u2,y1,y2,r1,r2\n");
    for k in 0..40 {
        let t = k as f64 * 1e-4;
        s += &format!(
            "{t:.7},{:?},{:?},{:?},{:?},0.01,-0.01\n",
            (k as f64).sin(),
            0.5,
            1e-5 * k as f64,
            -2e-6
        );
    }
    s
}

fn state_space_json() -> String {
    "{\"a\":[[0.5,0.1],[0.0,0.3]],\"b\":[[1.0],[0.5]],\"c\":[[1.0,0.0]],\"d\":[[0.0]],\"dt\":0.0001}".into()
}

fn lpv_json() -> String {
    let k = state_space_json().replace("0.0001", "null");
    format!("{{\"scheduling\":\"rotor speed (rad/s)\",\"range\":[0.0,1047.0],\"vertices\":[{k},{k}],\"gamma\":1.5,\"gamma_opt\":1.4,\"rate_bound\":null}}")
}

fn cin_json() -> String {
    let net =
        "{\"mean\":[0.0],\"scale\":[1.0],\"centres\":[[0.0],[1.0]],\"widths\":[0.5,0.5],\"weights\":[0.0,0.1,0.2]}";
    format!(
        "{{\"x\":[\"x\"],\"y\":\"y\",\"cin\":{{\"lower\":{net},\"upper\":{net},\"median\":null,\
         \"quantiles\":[0.001,0.999],\"calibration\":null,\"spread_floor\":0.0}}}}"
    )
}

fn mat_log() -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("log.mat");
    let col = |v: Vec<f64>| {
        let n = v.len();
        matrw::MatVariable::NumericArray(matrw::NumericArray::new(vec![n, 1], matrw::MatlabType::F64(v), None).unwrap())
    };
    let mut f = matrw::MatFile::new();
    f.insert("t", col((0..30).map(|k| k as f64 * 1e-4).collect()));
    f.insert("u", col((0..30).map(|k| (k as f64).sin()).collect()));
    f.insert("y", col((0..30).map(|k| 1e-5 * (k as f64).cos()).collect()));
    matrw::save_matfile_v7(p.to_str().unwrap(), f, false).unwrap();
    std::fs::read(p).unwrap()
}

/// Every JSON reader on one text.
fn json_readers(t: &str) {
    if let Ok(k) = serde_json::from_str::<lti::StateSpace>(t) {
        assert!(k.a().norm_max().is_finite() || k.order() == 0);
    }
    if let Ok(p) = serde_json::from_str::<synthesis::PlantFile>(t) {
        let _ = p.to_plant();
    }
    if let Ok(k) = serde_json::from_str::<synthesis::lpv::LpvController>(t) {
        if k.validate().is_ok() {
            let _ = k.at(0.5 * (k.range[0] + k.range[1]));
        }
    }
    let _ = serde_json::from_str::<synthesis::ControllerFile>(t);
    if let Ok(c) = serde_json::from_str::<uncertainty::cin::CinModelFile>(t) {
        let _ = c.validate();
    }
}

#[test]
fn the_seed_files_themselves_parse() {
    assert!(study::RigConfig::from_toml(RIG, "embedded").is_ok());
    let w: synthesis::mixsyn::NominalWeights = toml::from_str(WEIGHTS).unwrap();
    w.validate().unwrap();
    assert!(ident::data::parse_csv(&csv_log(), &Default::default()).is_ok());
    let p: synthesis::PlantFile = serde_json::from_str(PLANT).unwrap();
    p.to_plant().unwrap();
    let k: synthesis::lpv::LpvController = serde_json::from_str(&lpv_json()).unwrap();
    k.validate().unwrap();
    let c: uncertainty::cin::CinModelFile = serde_json::from_str(&cin_json()).unwrap();
    c.validate().unwrap();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.mat"), mat_log()).unwrap();
    ident::mat::read_mat_log(&dir.path().join("m.mat")).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, .. ProptestConfig::default() })]

    #[test]
    fn rig_toml_never_panics(seed in any::<u64>()) {
        let _ = study::RigConfig::from_toml(&text(&mutate(RIG.as_bytes(), seed)), "fuzz");
    }

    #[test]
    fn json_files_never_panic(seed in any::<u64>(), junk in ".{0,120}") {
        for valid in [state_space_json(), lpv_json(), cin_json(), PLANT.to_string()] {
            json_readers(&text(&mutate(valid.as_bytes(), seed)));
        }
        json_readers(&junk);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 5000, failure_persistence: None, .. ProptestConfig::default() })]

    #[test]
    fn weights_toml_never_panics(seed in any::<u64>()) {
        if let Ok(w) = toml::from_str::<synthesis::mixsyn::NominalWeights>(&text(&mutate(WEIGHTS.as_bytes(), seed))) {
            let _ = w.validate();
        }
    }

    #[test]
    fn csv_logs_never_panic(seed in any::<u64>(), junk in ".{0,200}") {
        let _ = ident::data::parse_csv(&text(&mutate(csv_log().as_bytes(), seed)), &Default::default());
        let _ = ident::data::parse_csv(&junk, &Default::default());
    }
}

proptest! {
    // File I/O per case: fewer cases.
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, .. ProptestConfig::default() })]

    #[test]
    fn mat_logs_never_panic(seed in any::<u64>()) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("m.mat");
        std::fs::write(&p, mutate(&mat_log(), seed)).unwrap();
        let _ = ident::mat::read_mat_log(&p);
    }
}
