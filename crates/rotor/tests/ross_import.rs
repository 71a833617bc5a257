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
            two.replace("odr = 0.05\nn = 1", "odr = 0.0\nn = 1"),
            "ShaftElement_S1",
            "0 <= idr < odr",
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

/// Issue 20 item 3: a bearing table over speed in amb's own `[fe]` description gives the
/// same rotor as the same table imported from a ROSS file.
#[test]
fn bearing_tables_in_amb_toml_match_the_ross_import() {
    let amb_toml = r#"
[fe]
shear = "cowper"
elements = 2
[[fe.materials]]
name = "steel"
e_pa = 211e9
rho_kg_m3 = 7810.0
g_pa = 81.2e9
[[fe.shaft]]
length_m = 0.5
outer_diameter_m = 0.05
material = "steel"
[[fe.bearings]]
name = "left"
position_m = 0.0
[fe.bearings.table]
speeds_rad_s = [100.0, 200.0, 400.0, 800.0, 1600.0]
kxx = [1e6, 1.2e6, 1.5e6, 1.9e6, 2.5e6]
kyy = [8e5, 9e5, 1.1e6, 1.4e6, 1.9e6]
kxy = [1e4, 3e4, 8e4, 1.5e5, 3e5]
kyx = [-1e4, -3e4, -8e4, -1.5e5, -3e5]
cxx = [200.0, 210.0, 230.0, 260.0, 300.0]
cyy = [200.0, 210.0, 230.0, 260.0, 300.0]
[[fe.bearings]]
name = "right"
position_m = 0.5
kxx_n_per_m = 1e6
kyy_n_per_m = 1e6
"#;
    let cfg = rotor::fe::FeRotorConfig::from_rig_toml(amb_toml).unwrap();
    let a = rotor::fe::FeRotor::new(&cfg).unwrap();
    let ross_toml = format!(
        "{}{}\n[\"BearingElement_left\"]\nn = 0\nfrequency = [100.0, 200.0, 400.0, 800.0, 1600.0]\n\
         kxx = [1e6, 1.2e6, 1.5e6, 1.9e6, 2.5e6]\nkyy = [8e5, 9e5, 1.1e6, 1.4e6, 1.9e6]\n\
         kxy = [1e4, 3e4, 8e4, 1.5e5, 3e5]\nkyx = [-1e4, -3e4, -8e4, -1.5e5, -3e5]\n\
         cxx = [200.0, 210.0, 230.0, 260.0, 300.0]\ncyy = [200.0, 210.0, 230.0, 260.0, 300.0]\n\
         [\"BearingElement_right\"]\nn = 2\nkxx = 1e6\nkyy = 1e6\n",
        shaft("S0", 0, 0.25),
        shaft("S1", 1, 0.25)
    );
    let (b, _) = ross::from_toml(&ross_toml, TableRange::Clamp).unwrap();
    assert_eq!(a.nodes, b.nodes);
    for w in [0.0, 150.0, 700.0, 3000.0] {
        let ma = rotor::modal::supported_modes(&a, w).unwrap();
        let mb = rotor::modal::supported_modes(&b, w).unwrap();
        for (x, y) in ma.iter().zip(&mb).take(6) {
            let d = (x.natural_frequency_hz - y.natural_frequency_hz).abs() / y.natural_frequency_hz;
            assert!(
                d < 1e-9,
                "at {w} rad/s: {} vs {} Hz",
                x.natural_frequency_hz,
                y.natural_frequency_hz
            );
        }
    }
    // Coefficients changing with speed change the modes.
    let m0 = rotor::modal::supported_modes(&a, 100.0).unwrap()[0].natural_frequency_hz;
    let m1 = rotor::modal::supported_modes(&a, 1600.0).unwrap()[0].natural_frequency_hz;
    assert!(m1 > m0 * 1.05, "{m0} -> {m1}");
    // Both constants and a table, or a table of the wrong length: errors naming the bearing.
    let both = amb_toml.replace(
        "name = \"left\"\nposition_m = 0.0\n",
        "name = \"left\"\nposition_m = 0.0\nkxx = 5.0\n",
    );
    let e = rotor::fe::FeRotorConfig::from_rig_toml(&both).unwrap_err().to_string();
    assert!(e.contains("left") && e.contains("not both"), "{e}");
    let short = amb_toml.replace("cyy = [200.0, 210.0, 230.0, 260.0, 300.0]", "cyy = [200.0, 210.0]");
    let e = rotor::fe::FeRotorConfig::from_rig_toml(&short).unwrap_err().to_string();
    assert!(e.contains("left") && e.contains("cyy"), "{e}");
}

/// Issue 20 item 1: an explicit mesh gives exactly its elements; a mesh missing a feature
/// is refused naming it; the target count's meaning is the documented one.
#[test]
fn an_explicit_node_list_is_the_mesh() {
    let base = r#"
[fe]
shear = "cowper"
elements = 4
[[fe.materials]]
name = "steel"
e_pa = 211e9
rho_kg_m3 = 7810.0
g_pa = 81.2e9
[[fe.shaft]]
length_m = 1.5
outer_diameter_m = 0.05
material = "steel"
[[fe.bearings]]
name = "left"
position_m = 0.0
kxx = 1e6
kyy = 1e6
[[fe.bearings]]
name = "right"
position_m = 1.4
kxx = 1e6
kyy = 1e6
"#;
    // Target 4 elements of 0.375 m plus the node at the bearing at 1.4 m: 5 elements.
    let cfg = rotor::fe::FeRotorConfig::from_rig_toml(base).unwrap();
    assert_eq!(rotor::fe::FeRotor::new(&cfg).unwrap().nodes.len() - 1, 5);
    let nodes: Vec<String> = (0..=14).map(|i| format!("{}", i as f64 * 0.1)).collect();
    let exact = base.replace(
        "elements = 4\n",
        &format!("elements = 4\nnodes_m = [{}, 1.5]\n", nodes.join(", ")),
    );
    let cfg = rotor::fe::FeRotorConfig::from_rig_toml(&exact).unwrap();
    assert_eq!(rotor::fe::FeRotor::new(&cfg).unwrap().nodes.len() - 1, 15);
    let missing = base.replace("elements = 4\n", "elements = 4\nnodes_m = [0.0, 0.5, 1.0, 1.5]\n");
    let e = rotor::fe::FeRotorConfig::from_rig_toml(&missing)
        .unwrap_err()
        .to_string();
    assert!(e.contains("nodes_m") && e.contains("right") && e.contains("1.4"), "{e}");
    let unordered = base.replace("elements = 4\n", "elements = 4\nnodes_m = [0.0, 1.4, 1.0, 1.5]\n");
    let e = rotor::fe::FeRotorConfig::from_rig_toml(&unordered)
        .unwrap_err()
        .to_string();
    assert!(e.contains("nodes_m[2]") && e.contains("increasing"), "{e}");
}

/// Issue 20: names are optional in `[fe]` (numbered by kind and position; the only material
/// needs none), and the unnamed rotor is the named one.
#[test]
fn names_are_optional() {
    let named = r#"
[fe]
shear = "cowper"
elements = 6
[[fe.materials]]
name = "steel"
e_pa = 211e9
rho_kg_m3 = 7810.0
g_pa = 81.2e9
[[fe.shaft]]
length_m = 1.2
outer_diameter_m = 0.05
material = "steel"
[[fe.disks]]
name = "d"
position_m = 0.6
lumped = { mass_kg = 10.0, id_kg_m2 = 0.05, ip_kg_m2 = 0.1 }
[[fe.bearings]]
name = "left"
position_m = 0.0
kxx = 1e6
kyy = 1e6
[[fe.bearings]]
name = "right"
position_m = 1.2
kxx = 1e6
kyy = 1e6
"#;
    let unnamed: String = named
        .lines()
        .filter(|l| !l.starts_with("name =") && !l.starts_with("material ="))
        .map(|l| format!("{l}\n"))
        .collect();
    let a = rotor::fe::FeRotorConfig::from_rig_toml(named).unwrap();
    let b = rotor::fe::FeRotorConfig::from_rig_toml(&unnamed).unwrap();
    assert_eq!(b.bearings[1].name, "bearing 2");
    assert_eq!(b.disks[0].name, "disk 1");
    let (ra, rb) = (
        rotor::fe::FeRotor::new(&a).unwrap(),
        rotor::fe::FeRotor::new(&b).unwrap(),
    );
    assert_eq!((&ra.m - &rb.m).norm_max(), 0.0);
    assert_eq!((&ra.k_bearings - &rb.k_bearings).norm_max(), 0.0);
    // Two materials: a section must say which.
    let two = unnamed.replace(
        "[[fe.shaft]]",
        "[[fe.materials]]\nname = \"alu\"\ne_pa = 70e9\nrho_kg_m3 = 2700.0\ng_pa = 26e9\n[[fe.shaft]]",
    );
    let e = rotor::fe::FeRotorConfig::from_rig_toml(&two).unwrap_err().to_string();
    assert!(e.contains("material"), "{e}");
}
