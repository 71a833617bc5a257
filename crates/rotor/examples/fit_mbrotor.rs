//! How the MBRotor geometry in `rigs/mbrotor.toml` was chosen: a Nelder-Mead search over
//! shaft diameter, bearing/journal placement and the two disks so that the FE model's
//! rigid-body properties match the seed's analytic parameters and its free-free bending
//! frequencies match the seed's impact test (Table 2.1). Run:
//! `cargo run --release -p rotor --example fit_mbrotor`.

use rotor::fe::config::*;
use rotor::fe::{FeRotor, ShearCoefficient};

const L: f64 = 0.457;
const LA: f64 = 0.153;
const LB: f64 = 0.170;
const TARGET_HZ: [f64; 3] = [107.5, 293.0, 527.5];

fn steel() -> Material {
    Material {
        name: "steel".into(),
        e_pa: 2.06e11,
        rho_kg_m3: 7783.0,
        nu: Some(0.32),
        g_pa: None,
    }
}

/// Parameters: [shaft d, z_a, journal OD, disk1 z, disk1 OD, disk2 z, disk2 OD, journal length]
fn build(p: &[f64]) -> FeRotorConfig {
    let (d, za, dj, z1, d1, z2, d2, lj) = (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]);
    let zb = za + LA + LB;
    let sleeve = |name: &str, zc: f64| AddedMass {
        name: name.into(),
        start_m: (zc - lj / 2.0).max(0.0),
        end_m: (zc + lj / 2.0).min(L),
        outer_diameter_m: dj,
        inner_diameter_m: d,
        material: "steel".into(),
        as_element: false,
    };
    let disk = |name: &str, z: f64, od: f64| Disk {
        name: name.into(),
        position_m: z.clamp(0.0, L),
        annulus: Some(Annulus {
            material: "steel".into(),
            outer_diameter_m: od,
            inner_diameter_m: d,
            width_m: 0.0254,
        }),
        lumped: None,
    };
    FeRotorConfig {
        shear: ShearCoefficient::Cowper,
        elements: 40,
        materials: vec![steel()],
        shaft: vec![ShaftSection {
            length_m: L,
            outer_diameter_m: d,
            inner_diameter_m: 0.0,
            material: "steel".into(),
        }],
        disks: vec![disk("disk 1", z1, d1), disk("disk 2", z2, d2)],
        added_masses: vec![sleeve("journal A", za), sleeve("journal B", zb)],
        bearings: vec![],
        actuators: vec![],
        sensors: vec![],
        coupling: None,
        table_range: Default::default(),
        nodes_m: None,
    }
}

fn cost(p: &[f64]) -> f64 {
    let cfg = build(p);
    if p[0] <= 0.004
        || p[2] <= p[0] + 0.002
        || p[4] <= p[0]
        || p[6] <= p[0]
        || p[1] < 0.01
        || p[1] + LA + LB > L - 0.01
        || p[7] < 0.01
        || p[7] > 0.05
    {
        return 1e9;
    }
    let Ok(r) = FeRotor::new(&cfg) else { return 1e9 };
    let rb = r.rigid_body();
    let Ok(f) = rotor::modal::free_free_hz(&r) else {
        return 1e9;
    };
    let bend: Vec<f64> = f.into_iter().filter(|&x| x > 1.0).collect();
    let e = |a: f64, b: f64| (a - b) / b;
    let terms = [
        e(rb.mass, 1.545),
        e(rb.transverse_inertia, 2.39e-2),
        e(rb.polar_inertia, 4.12e-4),
        e(rb.z_cm - p[1], LA),
        e(bend[0], TARGET_HZ[0]),
        0.5 * e(bend[1], TARGET_HZ[1]),
        0.3 * e(bend[2], TARGET_HZ[2]),
    ];
    terms.iter().map(|t| t * t).sum()
}

fn nelder_mead(mut x: Vec<Vec<f64>>, iters: usize) -> Vec<f64> {
    let mut f: Vec<f64> = x.iter().map(|p| cost(p)).collect();
    let n = x[0].len();
    for _ in 0..iters {
        let mut idx: Vec<usize> = (0..=n).collect();
        idx.sort_by(|&a, &b| f[a].total_cmp(&f[b]));
        x = idx.iter().map(|&i| x[i].clone()).collect();
        f = idx.iter().map(|&i| f[i]).collect();
        let c: Vec<f64> = (0..n)
            .map(|j| x[..n].iter().map(|p| p[j]).sum::<f64>() / n as f64)
            .collect();
        let pt = |t: f64| -> Vec<f64> { (0..n).map(|j| c[j] + t * (x[n][j] - c[j])).collect() };
        let xr = pt(-1.0);
        let fr = cost(&xr);
        if fr < f[0] {
            let xe = pt(-2.0);
            let fe = cost(&xe);
            if fe < fr {
                x[n] = xe;
                f[n] = fe
            } else {
                x[n] = xr;
                f[n] = fr
            }
        } else if fr < f[n - 1] {
            x[n] = xr;
            f[n] = fr;
        } else {
            let xc = pt(0.5);
            let fc = cost(&xc);
            if fc < f[n] {
                x[n] = xc;
                f[n] = fc;
            } else {
                for i in 1..=n {
                    x[i] = (0..n).map(|j| x[0][j] + 0.5 * (x[i][j] - x[0][j])).collect();
                    f[i] = cost(&x[i]);
                }
            }
        }
    }
    x[0].clone()
}

fn main() {
    // Start: 10 mm shaft, bearings near the ends, disks between them.
    let mut best = vec![0.0098, 0.06, 0.035, 0.17, 0.075, 0.30, 0.075, 0.03];
    for round in 0..6 {
        let n = best.len();
        let mut simplex = vec![best.clone()];
        for j in 0..n {
            let mut p = best.clone();
            p[j] *= 1.08;
            simplex.push(p);
        }
        best = nelder_mead(simplex, 1500);
        eprintln!("round {round}: cost {:.3e} params {:?}", cost(&best), best);
    }
    let cfg = build(&best);
    let r = FeRotor::new(&cfg).unwrap();
    let rb = r.rigid_body();
    let f: Vec<f64> = rotor::modal::free_free_hz(&r)
        .unwrap()
        .into_iter()
        .filter(|&x| x > 1.0)
        .take(3)
        .collect();
    println!(
        "mass {:.4} kg, Id_cm {:.4e}, Ip {:.4e}, la {:.4}, lb {:.4}",
        rb.mass,
        rb.transverse_inertia,
        rb.polar_inertia,
        rb.z_cm - best[1],
        best[1] + LA + LB - rb.z_cm
    );
    println!("free-free bending Hz {:?}", f);
    println!("{}", toml::to_string(&cfg).unwrap());
}
