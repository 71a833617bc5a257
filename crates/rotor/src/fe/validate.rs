//! Validation of an `[fe]` rotor table on load: every field against its allowed range,
//! names unique and referenced names present.

use super::config::{bad, FeRotorConfig};
use crate::error::{check_range, Result};

impl FeRotorConfig {
    /// Validates every item; `section` prefixes field names (e.g. "fe").
    pub fn validate(&self, section: &str) -> Result<()> {
        if self.shaft.is_empty() {
            return Err(bad(format!("{section}.shaft"), "[]", "at least one section"));
        }
        if !(1..=super::assembly::MAX_ELEMENTS).contains(&self.elements) {
            let allowed = format!("1..={}", super::assembly::MAX_ELEMENTS);
            return Err(bad(format!("{section}.elements"), self.elements, &allowed));
        }
        for (i, m) in self.materials.iter().enumerate() {
            let f = |n: &str| format!("{section}.materials[{i}] ({}).{n}", m.name);
            check_range(&f("e_pa"), m.e_pa, 1.0, 1e15, "0 < E <= 1e15 Pa")?;
            check_range(&f("rho_kg_m3"), m.rho_kg_m3, 1e-3, 1e6, "0 < rho <= 1e6 kg/m^3")?;
            match (m.nu, m.g_pa) {
                (Some(nu), None) => check_range(&f("nu"), nu, -0.99, 0.4999, "-1 < nu < 0.5")?,
                (None, Some(g)) => check_range(&f("g_pa"), g, 1.0, 1e15, "0 < G <= 1e15 Pa")?,
                _ => return Err(bad(f("nu / g_pa"), "both or neither", "exactly one of nu and g_pa")),
            }
        }
        for (i, s) in self.shaft.iter().enumerate() {
            let f = |n: &str| format!("{section}.shaft[{i}].{n}");
            check_range(&f("length_m"), s.length_m, 1e-9, 1e3, "0 < length <= 1000 m")?;
            check_range(
                &f("outer_diameter_m"),
                s.outer_diameter_m,
                1e-9,
                1e2,
                "0 < outer diameter <= 100 m",
            )?;
            if !(s.inner_diameter_m >= 0.0 && s.inner_diameter_m < s.outer_diameter_m) {
                return Err(bad(
                    f("inner_diameter_m"),
                    s.inner_diameter_m,
                    format!("0 <= inner < outer diameter {}", s.outer_diameter_m),
                ));
            }
            self.material(&f("material"), &s.material)?;
        }
        let len = self.length();
        super::mesh::check_nodes(self, section)?;
        let pos =
            |field: String, z: f64| check_range(&field, z, 0.0, len, &format!("0 <= position <= shaft length {len} m"));
        for (i, d) in self.disks.iter().enumerate() {
            let f = |n: &str| format!("{section}.disks[{i}] ({}).{n}", d.name);
            pos(f("position_m"), d.position_m)?;
            match (&d.annulus, &d.lumped) {
                (Some(a), None) => {
                    self.material(&f("annulus.material"), &a.material)?;
                    check_range(
                        &f("annulus.outer_diameter_m"),
                        a.outer_diameter_m,
                        1e-9,
                        1e2,
                        "0 < outer <= 100 m",
                    )?;
                    if !(a.inner_diameter_m >= 0.0 && a.inner_diameter_m < a.outer_diameter_m) {
                        return Err(bad(
                            f("annulus.inner_diameter_m"),
                            a.inner_diameter_m,
                            "0 <= bore < outer diameter",
                        ));
                    }
                    check_range(&f("annulus.width_m"), a.width_m, 1e-9, 1e2, "0 < width <= 100 m")?;
                }
                (None, Some(l)) => {
                    check_range(&f("lumped.mass_kg"), l.mass_kg, 0.0, 1e9, "0 <= m <= 1e9 kg")?;
                    check_range(&f("lumped.id_kg_m2"), l.id_kg_m2, 0.0, 1e9, "0 <= Id")?;
                    check_range(&f("lumped.ip_kg_m2"), l.ip_kg_m2, 0.0, 1e9, "0 <= Ip")?;
                }
                _ => {
                    return Err(bad(
                        f("annulus / lumped"),
                        "both or neither",
                        "exactly one of annulus and lumped",
                    ))
                }
            }
        }
        for (i, a) in self.added_masses.iter().enumerate() {
            let f = |n: &str| format!("{section}.added_masses[{i}] ({}).{n}", a.name);
            pos(f("start_m"), a.start_m)?;
            pos(f("end_m"), a.end_m)?;
            if a.end_m <= a.start_m {
                return Err(bad(f("end_m"), a.end_m, format!("> start_m = {}", a.start_m)));
            }
            if !(a.inner_diameter_m >= 0.0 && a.inner_diameter_m < a.outer_diameter_m) {
                return Err(bad(
                    f("inner_diameter_m"),
                    a.inner_diameter_m,
                    "0 <= inner < outer diameter",
                ));
            }
            self.material(&f("material"), &a.material)?;
        }
        for (i, b) in self.bearings.iter().enumerate() {
            let f = |n: &str| format!("{section}.bearings[{i}] ({}).{n}", b.name);
            pos(f("position_m"), b.position_m)?;
            for (n, v) in [
                ("kxx", b.kxx),
                ("kyy", b.kyy),
                ("kxy", b.kxy),
                ("kyx", b.kyx),
                ("cxx", b.cxx),
                ("cyy", b.cyy),
                ("cxy", b.cxy),
                ("cyx", b.cyx),
            ] {
                check_range(&f(n), v, -1e13, 1e13, "|value| <= 1e13")?;
            }
            if let Some(t) = &b.table {
                let constants = [b.kxx, b.kyy, b.kxy, b.kyx, b.cxx, b.cyy, b.cxy, b.cyx];
                if constants.iter().any(|v| *v != 0.0) {
                    return Err(bad(
                        f("table"),
                        "given with constant coefficients",
                        "the coefficients either as numbers or in the table, not both",
                    ));
                }
                if t.speeds_rad_s.is_empty() {
                    return Err(bad(f("table.speeds_rad_s"), "[]", "at least one speed"));
                }
                t.speed_bearing(&b.name, 0, &format!("{section}.bearings[{i}] ({})", b.name))?;
            }
        }
        for (i, a) in self.actuators.iter().enumerate() {
            let f = |n: &str| format!("{section}.actuators[{i}] ({}).{n}", a.name);
            pos(f("position_m"), a.position_m)?;
            check_range(&f("ks_n_per_m"), a.ks_n_per_m, -1e12, 1e12, "|ks| <= 1e12 N/m")?;
            check_range(&f("ki_n_per_a"), a.ki_n_per_a, 1e-9, 1e9, "0 < ki <= 1e9 N/A")?;
        }
        for (i, s) in self.sensors.iter().enumerate() {
            pos(format!("{section}.sensors[{i}] ({}).position_m", s.name), s.position_m)?;
        }
        if let Some(c) = &self.coupling {
            pos(format!("{section}.coupling.position_m"), c.position_m)?;
            check_range(
                &format!("{section}.coupling.k_n_per_m"),
                c.k_n_per_m,
                0.0,
                1e13,
                "0 <= k <= 1e13 N/m",
            )?;
        }
        Ok(())
    }
}
