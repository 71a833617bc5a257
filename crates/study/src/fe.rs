//! The FE rotor (seed Sec. 2.2, Table 2.1): the geometry fit against the analytic model and
//! the impact test, the mesh study, the modal reduction against the full model, the
//! Campbell diagram with critical speeds.

use crate::context::Study;
use crate::design::FE_DESIGN_MODES;
use crate::error::{Result, StudyError};
use crate::rotor_models::{LoadedRotor, SpeedArg};
use lti::Complex64;
use rotor::fe::{FeRotor, RigidBody};
use rotor::modal::{campbell, free_free_hz, Campbell, CampbellOptions};
use rotor::reduction::{ReducedPlant, SEED_EIGHTH_ORDER_MODES};

/// The seed's impact test, Table 2.1 (Hz), modes 7-8, 9-10, 12-13, 14-15, 17-18.
pub const IMPACT_TEST_HZ: [f64; 5] = [107.5, 293.0, 527.5, 946.5, 1182.0];
/// Target element counts of the mesh study.
pub const MESH_STUDY_ELEMENTS: [usize; 5] = [6, 12, 24, 48, 96];
/// Reduced-basis size used for Campbell diagrams: several times the modes reported.
pub const CAMPBELL_BASIS_MODES: usize = 40;
/// Speeds of the report's Campbell diagram.
pub const CAMPBELL_SPEEDS: usize = 41;
/// Modes tracked in the report's Campbell diagram.
pub const CAMPBELL_MODES: usize = 8;

/// One reduced model against the full FE model at one speed.
#[derive(Debug, Clone)]
pub struct ReductionRow {
    /// Model name.
    pub model: String,
    /// States of the reduced model.
    pub states: usize,
    /// "0 rpm" or "design speed".
    pub speed: &'static str,
    /// The retained eigenvalues (sorted).
    pub eigenvalues: Vec<Complex64>,
    /// Largest relative distance of a retained eigenvalue to the full model's.
    pub max_relative_error: f64,
}

/// The FE study's results.
#[derive(Debug, Clone)]
pub struct FeStudy {
    /// Elements and degrees of freedom of the nominal mesh.
    pub elements: usize,
    /// Degrees of freedom.
    pub dofs: usize,
    /// Rigid-body properties.
    pub rigid_body: RigidBody,
    /// Centre of mass to bearing A and B (m).
    pub la_lb_m: (f64, f64),
    /// Free-free bending frequencies (Hz).
    pub free_free_bending_hz: Vec<f64>,
    /// Mesh study: target elements and the first five free-free frequencies.
    pub mesh_study: Vec<(usize, Vec<f64>)>,
    /// Reduced models against the full model.
    pub reduction: Vec<ReductionRow>,
    /// The design model and the six-mode model at the design speed.
    pub reduced_models: Vec<(usize, lti::StateSpace)>,
    /// Campbell diagram 0 to the top speed.
    pub campbell: Campbell,
    /// The design model's actuator frequency at the design speed (Hz): its lowest unstable
    /// pole (seed Table 2.2, FEA column).
    pub actuator_hz: f64,
}

/// A Campbell diagram of `rotor` from `from` to `to` rpm at `steps` speeds, tracking
/// `modes` modes.
pub fn campbell_of(rotor: &FeRotor, from: f64, to: f64, steps: usize, modes: usize) -> Result<Campbell> {
    if !(from.is_finite() && to.is_finite() && from >= 0.0 && to > from) {
        return Err(StudyError::invalid(
            "from_rpm",
            format!("{from} (--to-rpm {to})"),
            "a speed range 0 <= from < to",
        ));
    }
    // Each speed is one eigensolution of a 2 * max(40, 4 modes)-state reduced model
    // (about 20 ms at 40 modes): these limits keep the worst case under a minute.
    if !(2..=2000).contains(&steps) {
        return Err(StudyError::invalid(
            "steps",
            steps,
            "2..=2000 (speeds; each costs one eigensolution)",
        ));
    }
    if modes == 0 || modes > 40 {
        return Err(StudyError::invalid(
            "modes",
            modes,
            "1..=40 (the reduced basis holds 4 times as many)",
        ));
    }
    let speeds: Vec<f64> = (0..steps)
        .map(|k| from + (to - from) * k as f64 / (steps - 1) as f64)
        .collect();
    let opt = CampbellOptions {
        modes,
        basis_modes: Some(CAMPBELL_BASIS_MODES.max(4 * modes)),
    };
    Ok(campbell(rotor, &speeds, opt)?)
}

/// Eigenvalues of the full (unreduced) FE model on its AMBs at `w` rad/s.
fn full_poles(rotor: &FeRotor, w: f64) -> Result<Vec<Complex64>> {
    let k = &rotor.k_shaft + &rotor.k_actuators + &rotor.k_coupling;
    let a = rotor::modal::first_order(&rotor.m, &k, &(&rotor.g * lti::matrix::scale(w)))?;
    Ok(lti::eig::eigenvalues(a.as_ref())?)
}

/// Runs the FE study.
pub fn run(study: &Study) -> Result<FeStudy> {
    let cfg = study.config();
    let rotor = FeRotor::new(&cfg.fe)?;
    let rigid_body = rotor.rigid_body();
    let free_free_bending_hz: Vec<f64> = free_free_hz(&rotor)?.into_iter().filter(|&f| f > 1.0).collect();
    let (za, zb) = match cfg.fe.actuators.as_slice() {
        [a, b, ..] => (a.position_m, b.position_m),
        _ => return Err(StudyError::invalid("fe.actuators", cfg.fe.actuators.len(), "two AMBs")),
    };
    let mesh_study = MESH_STUDY_ELEMENTS
        .iter()
        .map(|&ne| {
            let r = FeRotor::with_elements(&cfg.fe, ne)?;
            Ok((ne, free_free_hz(&r)?.into_iter().filter(|&f| f > 1.0).take(5).collect()))
        })
        .collect::<Result<_>>()?;
    let wd = cfg.design_speed_rad_s();
    let rigid = SEED_EIGHTH_ORDER_MODES;
    let models = [
        (
            format!("{rigid} modes (rigid body)"),
            rigid,
            ReducedPlant::new(&rotor, rigid)?,
        ),
        (
            format!("{FE_DESIGN_MODES} modes (rigid body + first bending, the design model)"),
            FE_DESIGN_MODES,
            ReducedPlant::new(&rotor, FE_DESIGN_MODES)?,
        ),
        (
            format!("{FE_DESIGN_MODES} modes, two-point basis (0 rpm + design speed)"),
            FE_DESIGN_MODES,
            ReducedPlant::two_point(&rotor, FE_DESIGN_MODES, wd)?,
        ),
    ];
    let mut reduction = Vec::new();
    for (name, count, red) in &models {
        let retained_one = ReducedPlant::new(&rotor, *count)?;
        for (label, w) in [("0 rpm", 0.0), ("design speed", wd)] {
            let full = full_poles(&rotor, w)?;
            let zall = lti::analysis::poles(&red.state_space(w)?)?;
            // The retained modes are those of the fixed-basis model; find each in this model.
            let mut z: Vec<Complex64> = lti::analysis::poles(&retained_one.state_space(w)?)?
                .iter()
                .map(|t| {
                    *zall
                        .iter()
                        .min_by(|a, b| (*a - t).norm().total_cmp(&(*b - t).norm()))
                        .unwrap_or(t)
                })
                .collect();
            z.sort_by(|a, b| b.re.total_cmp(&a.re).then(a.im.total_cmp(&b.im)));
            let err = z
                .iter()
                .map(|p| {
                    full.iter()
                        .map(|q| (p - q).norm() / q.norm())
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max);
            reduction.push(ReductionRow {
                model: name.clone(),
                states: red.a0.nrows(),
                speed: label,
                eigenvalues: z,
                max_relative_error: err,
            });
        }
    }
    let reduced_models = models
        .iter()
        .take(2)
        .map(|(_, count, red)| Ok((*count, red.state_space(wd)?)))
        .collect::<Result<_>>()?;
    Ok(FeStudy {
        elements: rotor.nodes.len() - 1,
        dofs: rotor.ndof(),
        la_lb_m: (rigid_body.z_cm - za, zb - rigid_body.z_cm),
        rigid_body,
        free_free_bending_hz,
        mesh_study,
        reduction,
        reduced_models,
        campbell: campbell_of(&rotor, 0.0, cfg.rig.max_speed_rpm, CAMPBELL_SPEEDS, CAMPBELL_MODES)?,
        actuator_hz: lti::analysis::poles(&crate::DesignModel::Fe.model(study)?)?
            .iter()
            .filter(|z| z.re > 1e-6 * z.norm())
            .map(|z| z.norm() / (2.0 * std::f64::consts::PI))
            .fold(f64::NAN, f64::min),
    })
}

/// Rigid-body properties (`amb model fe --json`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct RigidBodySummary {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass (m).
    pub z_cm_m: f64,
    /// Transverse inertia about the centre of mass (kg m^2).
    pub transverse_inertia_kg_m2: f64,
    /// Polar inertia (kg m^2).
    pub polar_inertia_kg_m2: f64,
}

/// The FE rotor at one speed (`amb model fe`): mesh, rigid body, free-free and supported
/// modes, and the reduced plant with its eigenvalues when the rotor has AMBs and sensors.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FeModelSummary {
    /// Elements.
    pub elements: usize,
    /// Nodes.
    pub nodes: usize,
    /// Degrees of freedom.
    pub dofs: usize,
    /// Speed (rpm).
    pub speed_rpm: f64,
    /// Speed (rad/s).
    pub speed_rad_s: f64,
    /// Rigid-body properties.
    pub rigid_body: RigidBodySummary,
    /// Lowest free-free frequencies (Hz), each distinct frequency once; the first ones at
    /// 0 Hz are the rigid-body modes (translation and tilt).
    pub free_free_hz: Vec<f64>,
    /// Free-free rigid-body modes at the head of `free_free_hz`.
    pub rigid_body_modes: usize,
    /// The lowest supported modes at the speed (smallest eigenvalue magnitude, sorted by
    /// damped frequency), with damped and natural frequency, damping ratio and whirl.
    pub modes: Vec<rotor::modal::Mode>,
    /// What a ROSS import read.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ross: Option<rotor::fe::ross::RossSummary>,
    /// For a ROSS rotor on magnetic bearings: the lowest modes with the AMBs' PIDs in closed
    /// loop (integrator and derivative filter as states), where `modes` uses ROSS's
    /// equivalent coefficients evaluated at the spin speed for every mode.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub closed_loop_modes: Vec<rotor::modal::Mode>,
    /// Modes kept in the reduced plant (0 without a plant).
    pub reduced_modes: usize,
    /// The reduced plant (absent for a rotor without AMBs and sensors).
    #[serde(flatten)]
    pub reduced: Option<lti::StateSpace>,
    /// Its eigenvalues as `[re, im]`, sorted.
    pub reduced_eigenvalues: Vec<[f64; 2]>,
}

/// Modes listed per speed by `amb model fe`.
pub const SUMMARY_MODES: usize = 12;

/// `loaded` at `speed` with `elements` target elements (the description's when `None`; not for ROSS rotors, whose
/// mesh is the file's) and a reduced plant of `modes` modes when the rotor has one.
pub fn model_summary(
    loaded: &LoadedRotor,
    elements: Option<usize>,
    speed: SpeedArg,
    modes: usize,
) -> Result<FeModelSummary> {
    loaded.check_speed(&speed)?;
    let omega = speed.rad_s;
    let rotor = match (elements, &loaded.fe) {
        (Some(n), Some(fe)) => FeRotor::with_elements(fe, n)?,
        (Some(_), None) => {
            return Err(StudyError::invalid(
                "elements",
                "given",
                "a ROSS rotor keeps the file's elements",
            ))
        }
        (None, _) => loaded.rotor.clone(),
    };
    let rb = rotor.rigid_body();
    let (reduced, ev) = if loaded.has_plant() {
        let ss = ReducedPlant::new(&rotor, modes)?.state_space(omega)?;
        let mut ev = lti::analysis::poles(&ss)?;
        ev.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        (Some(ss), ev)
    } else {
        (None, Vec::new())
    };
    let free_free: Vec<f64> = free_free_hz(&rotor)?.into_iter().take(SUMMARY_MODES).collect();
    let supported = if rotor.is_supported() {
        rotor::modal::lowest_modes(rotor::modal::supported_modes(&rotor, omega)?, SUMMARY_MODES)
    } else {
        Vec::new()
    };
    let closed_loop_modes = match &loaded.ross {
        Some(r) if !r.ambs.is_empty() => rotor::modal::lowest_modes(
            rotor::fe::ross_amb::closed_loop_modes(&rotor, &r.ambs, omega)?,
            SUMMARY_MODES,
        ),
        _ => Vec::new(),
    };
    Ok(FeModelSummary {
        closed_loop_modes,
        elements: rotor.nodes.len() - 1,
        nodes: rotor.nodes.len(),
        dofs: rotor.ndof(),
        speed_rpm: omega * 30.0 / std::f64::consts::PI,
        speed_rad_s: omega,
        rigid_body: RigidBodySummary {
            mass_kg: rb.mass,
            z_cm_m: rb.z_cm,
            transverse_inertia_kg_m2: rb.transverse_inertia,
            polar_inertia_kg_m2: rb.polar_inertia,
        },
        rigid_body_modes: free_free.iter().take_while(|f| **f == 0.0).count(),
        free_free_hz: free_free,
        modes: supported,
        ross: loaded.ross.clone(),
        reduced_modes: if reduced.is_some() { modes } else { 0 },
        reduced,
        reduced_eigenvalues: ev.iter().map(|z| [z.re, z.im]).collect(),
    })
}
