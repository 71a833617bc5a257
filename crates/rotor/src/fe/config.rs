//! The TOML description of a finite-element rotor (section `[fe]` of a rig file): materials,
//! shaft sections from left to right, disks, added masses (sleeves), bearings, AMB
//! actuators, sensors and the drive coupling. Positions are axial coordinates in metres
//! from the left end of the shaft. Validated with errors that name the item.

pub use super::bearing_config::{Bearing, BearingTable};
use super::element::ShearCoefficient;
use crate::error::{Result, RotorError};
use serde::{Deserialize, Serialize};

/// A material by name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name referenced by shaft sections, disks and sleeves (optional for the only one).
    #[serde(default)]
    pub name: String,
    /// Young's modulus (Pa).
    pub e_pa: f64,
    /// Density (kg/m^3).
    pub rho_kg_m3: f64,
    /// Poisson ratio; give this or `g_pa`.
    #[serde(default)]
    pub nu: Option<f64>,
    /// Shear modulus (Pa); give this or `nu`.
    #[serde(default)]
    pub g_pa: Option<f64>,
}

impl Material {
    /// Shear modulus, from `g_pa` or `E / (2 (1 + nu))`.
    pub fn shear_modulus(&self) -> f64 {
        self.g_pa
            .unwrap_or_else(|| self.e_pa / (2.0 * (1.0 + self.nu.unwrap_or(0.3))))
    }
}

/// A uniform shaft section (a tube or a solid cylinder).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftSection {
    /// Length (m).
    pub length_m: f64,
    /// Outer diameter (m).
    pub outer_diameter_m: f64,
    /// Inner diameter (m), default 0 (solid).
    #[serde(default)]
    pub inner_diameter_m: f64,
    /// Material name (optional when there is one material).
    #[serde(default)]
    pub material: String,
}

/// A rigid body given by an annulus geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Annulus {
    /// Material name (optional when there is one material).
    #[serde(default)]
    pub material: String,
    /// Outer diameter (m).
    pub outer_diameter_m: f64,
    /// Bore (m).
    pub inner_diameter_m: f64,
    /// Axial width (m).
    pub width_m: f64,
}

/// A rigid body given by its mass properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lumped {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Diametral moment of inertia (kg m^2).
    pub id_kg_m2: f64,
    /// Polar moment of inertia (kg m^2).
    pub ip_kg_m2: f64,
}

/// A rigid disk at a node: give exactly one of `annulus` or `lumped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Disk {
    /// Name, e.g. "balancing disk 1" (optional: "disk 1", "disk 2", .. by position).
    #[serde(default)]
    pub name: String,
    /// Axial position of its centre (m).
    pub position_m: f64,
    /// Geometry.
    #[serde(default)]
    pub annulus: Option<Annulus>,
    /// Mass properties.
    #[serde(default)]
    pub lumped: Option<Lumped>,
}

/// A sleeve (AMB lamination stack, journal, collar): mass and inertia over `[start, end]`,
/// no stiffness. Its bore sits on the shaft.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AddedMass {
    /// Name (optional: numbered by position in the list when left out).
    #[serde(default)]
    pub name: String,
    /// Start (m).
    pub start_m: f64,
    /// End (m).
    pub end_m: f64,
    /// Outer diameter (m).
    pub outer_diameter_m: f64,
    /// Inner diameter (m), normally the shaft diameter.
    pub inner_diameter_m: f64,
    /// Material name (optional when there is one material).
    #[serde(default)]
    pub material: String,
    /// Model it as a beam element of its own material (its own shear parameter and bending
    /// stiffness, as ROSS models a second element on the same nodes) instead of mass and
    /// inertia carried with the shaft's shear parameter (default).
    #[serde(default)]
    pub as_element: bool,
}

/// A radial AMB linearised at the bearing centre: `f = -ks_eff x + ki i` is written
/// `f = ki i - ks x` with the seed's sign convention `ks < 0` entering the stiffness as `ks`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// Name, e.g. "A", "B" (optional: "actuator 1", .. by position).
    #[serde(default)]
    pub name: String,
    /// Axial position of the actuator centre (m).
    pub position_m: f64,
    /// Position stiffness ks (N/m, negative for an AMB; it enters K as ks).
    pub ks_n_per_m: f64,
    /// Current gain ki (N/A).
    pub ki_n_per_a: f64,
}

/// A displacement sensor pair (x and y) at an axial position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    /// Name (optional: numbered by position in the list when left out).
    #[serde(default)]
    pub name: String,
    /// Axial position (m).
    pub position_m: f64,
}

/// The drive coupling as a lateral spring to ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coupling {
    /// Axial position (m).
    pub position_m: f64,
    /// Lateral stiffness (N/m).
    pub k_n_per_m: f64,
}

/// `[fe]`: a whole FE rotor description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeRotorConfig {
    /// Shear coefficient choice for the Timoshenko elements.
    pub shear: ShearCoefficient,
    /// Target number of shaft elements: elements of about shaft length / `elements`, and a
    /// node at every feature (section end, disk, sleeve end, bearing, actuator, sensor,
    /// coupling), so the mesh has at least this many elements (48 gives 50 on the MBRotor).
    /// Give `nodes_m` for an exact mesh.
    pub elements: usize,
    /// An explicit mesh instead: node positions (m) from 0 to the shaft length, strictly
    /// increasing, with a node at every feature.
    #[serde(default)]
    pub nodes_m: Option<Vec<f64>>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Shaft sections from left to right.
    pub shaft: Vec<ShaftSection>,
    /// Rigid disks.
    #[serde(default)]
    pub disks: Vec<Disk>,
    /// Sleeves.
    #[serde(default)]
    pub added_masses: Vec<AddedMass>,
    /// Linear bearings (for supported modes and Campbell diagrams).
    #[serde(default)]
    pub bearings: Vec<Bearing>,
    /// AMB actuators, in input order (a then b).
    #[serde(default)]
    pub actuators: Vec<Actuator>,
    /// Sensors, in output order.
    #[serde(default)]
    pub sensors: Vec<Sensor>,
    /// Drive coupling.
    #[serde(default)]
    pub coupling: Option<Coupling>,
    /// What a speed outside a bearing table's range does (default: clamp).
    #[serde(default)]
    pub table_range: super::table::TableRange,
}

pub(crate) fn bad(field: String, value: impl ToString, allowed: impl Into<String>) -> RotorError {
    RotorError::InvalidParameter {
        field,
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

impl FeRotorConfig {
    /// Reads the `[fe]` table of a rig file (other tables are ignored) and validates it.
    pub fn from_rig_toml(text: &str) -> Result<Self> {
        #[derive(Deserialize)]
        struct RigFile {
            fe: FeRotorConfig,
        }
        let f: RigFile = toml::from_str::<toml::Table>(text)
            .and_then(|t| toml::Value::Table(t).try_into())
            .map_err(|e| RotorError::InvalidParameter {
                field: "fe".into(),
                value: e.to_string().split_whitespace().collect::<Vec<_>>().join(" "),
                allowed: "a valid [fe] table".into(),
            })?;
        let mut fe = f.fe;
        fe.name_unnamed();
        fe.validate("fe")?;
        Ok(fe)
    }

    /// Gives every disk, added mass, bearing, actuator and sensor left without a name one
    /// by its kind and position in its list ("bearing 2").
    pub fn name_unnamed(&mut self) {
        fn fill<'a>(kind: &str, names: impl Iterator<Item = &'a mut String>) {
            for (i, n) in names.enumerate() {
                if n.is_empty() {
                    *n = format!("{kind} {}", i + 1);
                }
            }
        }
        fill("disk", self.disks.iter_mut().map(|d| &mut d.name));
        fill("added mass", self.added_masses.iter_mut().map(|d| &mut d.name));
        fill("bearing", self.bearings.iter_mut().map(|d| &mut d.name));
        fill("actuator", self.actuators.iter_mut().map(|d| &mut d.name));
        fill("sensor", self.sensors.iter_mut().map(|d| &mut d.name));
    }

    /// Total shaft length (m).
    pub fn length(&self) -> f64 {
        self.shaft.iter().map(|s| s.length_m).sum()
    }

    /// Looks a material up by name; an empty name is the only material when there is one.
    pub fn material(&self, field: &str, name: &str) -> Result<&Material> {
        if name.is_empty() {
            return match self.materials.as_slice() {
                [only] => Ok(only),
                all => Err(RotorError::InvalidParameter {
                    field: field.to_string(),
                    value: "none given".into(),
                    allowed: format!("the name of one of the {} materials", all.len()),
                }),
            };
        }
        self.materials
            .iter()
            .find(|m| m.name == name)
            .ok_or_else(|| RotorError::UnknownName {
                field: field.to_string(),
                name: name.to_string(),
                known: self
                    .materials
                    .iter()
                    .map(|m| m.name.clone())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}
