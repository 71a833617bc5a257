//! The FE mesh: nodes from a target element count with a node at every feature, or an
//! explicit node list (`[fe] nodes_m`), checked to hold every feature.

use super::config::{bad, FeRotorConfig};
use crate::error::Result;

/// Nodes for `elements` target elements of about `length / elements`, with a node at every
/// feature (section end, disk, sleeve end, bearing, actuator, sensor, coupling).
pub(crate) fn mesh(cfg: &FeRotorConfig, elements: usize) -> Vec<f64> {
    let len = cfg.length();
    let mut pts = vec![0.0];
    let mut z = 0.0;
    for s in &cfg.shaft {
        z += s.length_m;
        pts.push(z);
    }
    pts.extend(cfg.disks.iter().map(|d| d.position_m));
    pts.extend(cfg.added_masses.iter().flat_map(|a| [a.start_m, a.end_m]));
    pts.extend(cfg.bearings.iter().map(|b| b.position_m));
    pts.extend(cfg.actuators.iter().map(|a| a.position_m));
    pts.extend(cfg.sensors.iter().map(|s| s.position_m));
    pts.extend(cfg.coupling.iter().map(|c| c.position_m));
    pts.sort_by(f64::total_cmp);
    let tol = 1e-9 * len;
    pts.dedup_by(|a, b| (*a - *b).abs() <= tol);
    let h = len / elements as f64;
    let mut nodes = vec![pts[0]];
    for w in pts.windows(2) {
        let n = ((w[1] - w[0]) / h - 1e-9).ceil().max(1.0) as usize;
        for k in 1..=n {
            nodes.push(w[0] + (w[1] - w[0]) * k as f64 / n as f64);
        }
    }
    nodes
}

/// Checks an explicit mesh: 0 to the shaft length, strictly increasing, a node at every
/// feature; errors name the field (`section.nodes_m`) and the feature.
pub(crate) fn check_nodes(cfg: &FeRotorConfig, section: &str) -> Result<()> {
    let len = cfg.length();
    if let Some(nodes) = &cfg.nodes_m {
        let f = format!("{section}.nodes_m");
        let tol = 1e-9 * len;
        if nodes.len() < 2 || nodes.len() - 1 > super::assembly::MAX_ELEMENTS {
            let allowed = format!("2..={} nodes", super::assembly::MAX_ELEMENTS + 1);
            return Err(bad(f, format!("{} nodes", nodes.len()), &allowed));
        }
        if (nodes[0]).abs() > tol || (nodes[nodes.len() - 1] - len).abs() > tol {
            return Err(bad(
                f,
                format!("{} .. {}", nodes[0], nodes[nodes.len() - 1]),
                format!("first node at 0, last at the shaft length {len} m"),
            ));
        }
        if let Some(i) = (1..nodes.len()).find(|&i| !(nodes[i] > nodes[i - 1])) {
            return Err(bad(format!("{f}[{i}]"), nodes[i], "strictly increasing positions"));
        }
        let mut features: Vec<(String, f64)> = Vec::new();
        let mut z = 0.0;
        for (i, sct) in cfg.shaft.iter().enumerate() {
            z += sct.length_m;
            features.push((format!("{section}.shaft[{i}] end"), z));
        }
        features.extend(cfg.disks.iter().map(|d| (d.name.clone(), d.position_m)));
        features.extend(
            cfg.added_masses
                .iter()
                .flat_map(|a| [(a.name.clone(), a.start_m), (a.name.clone(), a.end_m)]),
        );
        features.extend(cfg.bearings.iter().map(|b| (b.name.clone(), b.position_m)));
        features.extend(cfg.actuators.iter().map(|a| (a.name.clone(), a.position_m)));
        features.extend(cfg.sensors.iter().map(|s| (s.name.clone(), s.position_m)));
        features.extend(cfg.coupling.iter().map(|c| ("coupling".to_string(), c.position_m)));
        if let Some((name, z)) = features
            .iter()
            .find(|(_, z)| !nodes.iter().any(|n| (n - z).abs() <= tol))
        {
            return Err(bad(f, format!("no node at {z} m ({name})"), "a node at every feature"));
        }
    }
    Ok(())
}
