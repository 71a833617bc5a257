//! Bad ROSS files: errors that name the element (issue 20).

use rotor::fe::{ross, TableRange};

const SHAFT: &str = r#"
["ShaftElement_S0"]
L = 0.25
idl = 0.0
odl = 0.05
idr = 0.0
odr = 0.05
n = 0
["ShaftElement_S0".material]
rho = 7810.0
E = 211e9
G_s = 81.2e9
"#;

fn shaft(tag: &str, n: usize, l: f64) -> String {
    SHAFT
        .replace("S0", tag)
        .replace("n = 0", &format!("n = {n}"))
        .replace("L = 0.25", &format!("L = {l}"))
}

fn err(text: &str) -> String {
    ross::from_toml(text, TableRange::Clamp).unwrap_err().to_string()
}

#[test]
fn a_good_minimal_file_imports() {
    let text = format!(
        "{}{}\n[\"BearingElement_B0\"]\nn = 0\nkxx = 1e6\nkyy = 1e6\n[\"BearingElement_B1\"]\nn = 2\nkxx = [1e6]\nkyy = [1e6]\n",
        shaft("S0", 0, 0.25),
        shaft("S1", 1, 0.25)
    );
    let (r, s) = ross::from_toml(&text, TableRange::Clamp).unwrap();
    assert_eq!((s.shaft_elements, s.bearings, s.nodes), (2, 2, 3));
    assert_eq!(r.nodes, vec![0.0, 0.25, 0.5]);
    let modes = rotor::modal::supported_modes(&r, 0.0).unwrap();
    assert!(modes[0].natural_frequency_hz > 0.0);
}

#[test]
fn bad_files_name_the_element() {
    let two = format!("{}{}", shaft("S0", 0, 0.25), shaft("S1", 1, 0.25));
    let cases = [
        (
            format!("{two}[\"PointMass_P\"]\nn = 1\nm = 2.0\n"),
            "PointMass_P",
            "not modelled",
        ),
        (
            two.replace("odr = 0.05\nn = 1", "odr = 0.04\nn = 1"),
            "ShaftElement_S1",
            "tapered",
        ),
        (
            format!("{}{}", shaft("S0", 0, 0.25), shaft("S2", 2, 0.25)),
            "node 1",
            "no gaps",
        ),
        (format!("{two}{}", shaft("S9", 1, 0.3)), "S9", "same node pair"),
        (
            format!("{two}[\"BearingElement_B\"]\nn = 0\nn_link = 3\nkxx = 1e6\n"),
            "BearingElement_B",
            "n_link",
        ),
        (
            format!("{two}[\"SealElement_S\"]\nn = 1\nfrequency = [100.0, 50.0, 200.0]\nkxx = [1.0, 2.0, 3.0]\n"),
            "SealElement_S",
            "increasing",
        ),
        (
            format!("{two}[\"SealElement_S\"]\nn = 1\nfrequency = [100.0, 200.0]\nkxx = [1.0, 2.0, 3.0]\n"),
            "SealElement_S",
            "one value per",
        ),
        (
            format!("{two}[\"BearingElement_B\"]\nn = 7\nkxx = 1e6\n"),
            "BearingElement_B",
            "0..=2",
        ),
        (
            two.replace("torque = 0", "")
                .replace("n = 1\n", "n = 1\ntorque = 5.0\n"),
            "torque",
            "not modelled",
        ),
        ("not = toml = at all".to_string(), "ROSS file", "TOML"),
    ];
    for (text, name, what) in cases {
        let e = err(&text);
        assert!(e.contains(name) && e.contains(what), "expected {name} / {what}: {e}");
    }
}
