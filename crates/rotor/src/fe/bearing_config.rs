//! Bearings of the `[fe]` description: constant coefficients or a table over speed.

use super::config::bad;
use crate::error::Result;
use serde::{Deserialize, Serialize};

/// A linear bearing (or spring-damper to ground) at a node: constant coefficients, or a
/// [`BearingTable`] over speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bearing {
    /// Name (optional: "bearing 1", .. by position in the list when left out).
    #[serde(default)]
    pub name: String,
    /// Axial position (m).
    pub position_m: f64,
    /// Direct stiffness x (N/m).
    #[serde(default, alias = "kxx_n_per_m")]
    pub kxx: f64,
    /// Direct stiffness y (N/m).
    #[serde(default, alias = "kyy_n_per_m")]
    pub kyy: f64,
    /// Cross stiffness (N/m).
    #[serde(default, alias = "kxy_n_per_m")]
    pub kxy: f64,
    /// Cross stiffness (N/m).
    #[serde(default, alias = "kyx_n_per_m")]
    pub kyx: f64,
    /// Direct damping x (N s/m).
    #[serde(default, alias = "cxx_n_s_per_m")]
    pub cxx: f64,
    /// Direct damping y (N s/m).
    #[serde(default, alias = "cyy_n_s_per_m")]
    pub cyy: f64,
    /// Cross damping (N s/m).
    #[serde(default, alias = "cxy_n_s_per_m")]
    pub cxy: f64,
    /// Cross damping (N s/m).
    #[serde(default, alias = "cyx_n_s_per_m")]
    pub cyx: f64,
    /// Coefficients over speed instead of the constants above (interpolated as ROSS does,
    /// see [`super::table`]).
    #[serde(default)]
    pub table: Option<BearingTable>,
}

/// Bearing coefficients tabulated over rotor speed, with cross-coupled terms; a coefficient
/// left out is zero.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingTable {
    /// Speeds (rad/s), strictly increasing.
    pub speeds_rad_s: Vec<f64>,
    /// Direct stiffness x (N/m) per speed.
    #[serde(default)]
    pub kxx: Vec<f64>,
    /// Cross stiffness (N/m).
    #[serde(default)]
    pub kxy: Vec<f64>,
    /// Cross stiffness (N/m).
    #[serde(default)]
    pub kyx: Vec<f64>,
    /// Direct stiffness y (N/m).
    #[serde(default)]
    pub kyy: Vec<f64>,
    /// Direct damping x (N s/m).
    #[serde(default)]
    pub cxx: Vec<f64>,
    /// Cross damping (N s/m).
    #[serde(default)]
    pub cxy: Vec<f64>,
    /// Cross damping (N s/m).
    #[serde(default)]
    pub cyx: Vec<f64>,
    /// Direct damping y (N s/m).
    #[serde(default)]
    pub cyy: Vec<f64>,
}

impl BearingTable {
    /// The table as a speed-dependent bearing at `node`; `field` names it in errors.
    pub fn speed_bearing(&self, name: &str, node: usize, field: &str) -> Result<super::table::SpeedBearing> {
        use super::table::Coefficient;
        let x = &self.speeds_rad_s;
        let coef = |key: &str, v: &Vec<f64>| -> Result<Coefficient> {
            if v.is_empty() {
                return Ok(Coefficient::Constant(0.0));
            }
            let c = Coefficient::table(&format!("{field}.table.{key}"), x, v)?;
            if v.len() == 1 && x.len() != 1 {
                return Err(bad(format!("{field}.table.{key}"), "1 value", "one value per speed"));
            }
            Ok(c)
        };
        let zero = || Coefficient::Constant(0.0);
        Ok(super::table::SpeedBearing {
            name: name.to_string(),
            node,
            k: [
                coef("kxx", &self.kxx)?,
                coef("kxy", &self.kxy)?,
                coef("kyx", &self.kyx)?,
                coef("kyy", &self.kyy)?,
            ],
            c: [
                coef("cxx", &self.cxx)?,
                coef("cxy", &self.cxy)?,
                coef("cyx", &self.cyx)?,
                coef("cyy", &self.cyy)?,
            ],
            m: [zero(), zero(), zero(), zero()],
        })
    }
}
