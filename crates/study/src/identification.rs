//! System identification on the rig (seed Sec. 2.3, Eq. 2.17-2.23, Table 2.2, Figs.
//! 3.1-3.2): the identified eighth-order model, the natural frequencies of every model
//! against the rig's true linearisation, k-step-ahead validation on held-out data, and the
//! singular values of the models.

use crate::context::Study;
use crate::design::DesignModel;
use crate::error::Result;
use crate::experiments::ID_ESTIMATION_SAMPLES;
use ident::data::IoData;
use ident::realize::{continuous_poles, lowpass};
use ident::validate::{predict, Prediction, PredictorNoise};
use lti::{Complex64, StateSpace};
use serde::Serialize;
use std::f64::consts::PI;

/// Validation band (Hz): both signals low-passed here (the eighth-order models hold no
/// dynamics above it; the plant between the filtered signals is unchanged).
pub const VALIDATION_LOWPASS_HZ: f64 = 400.0;
/// Prediction horizons of the validation (seed Figs. 3.1-3.2).
pub const HORIZONS: [usize; 2] = [10, 20];

/// A model the validation compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Validated {
    /// A design model.
    Design(DesignModel),
    /// The analytic model with the rig's computation delay added.
    AnalyticWithDelay,
    /// The rig's own sampled linearisation.
    RigTruth,
}

/// Unstable poles and the first bending pair of a model (Table 2.2's rows).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Signature {
    /// Unstable poles (Hz, ascending): the "actuator frequency".
    pub unstable_hz: Vec<f64>,
    /// The lowest lightly damped pair (Hz).
    pub first_bending_hz: Option<f64>,
}

impl Signature {
    /// The signature of a model's poles. Undamped design models put the bending pair on the
    /// axis: "unstable" needs a real part above rounding.
    pub fn of(poles: &[Complex64]) -> Self {
        let hz = |z: &Complex64| z.norm() / (2.0 * PI);
        let tol = |z: &Complex64| 1e-6 * z.norm();
        let mut unstable_hz: Vec<f64> = poles.iter().filter(|z| z.re > tol(z)).map(hz).collect();
        unstable_hz.sort_by(f64::total_cmp);
        let first_bending_hz = poles
            .iter()
            .filter(|z| z.im > 0.0 && z.re <= tol(z) && z.re.abs() < 0.2 * z.norm())
            .map(hz)
            .fold(None, |m: Option<f64>, f| Some(m.map_or(f, |m| m.min(f))));
        Signature {
            unstable_hz,
            first_bending_hz,
        }
    }
}

/// k-step validation of one model.
#[derive(Debug, Clone)]
pub struct ValidationRow {
    /// Which model.
    pub model: Validated,
    /// Its label.
    pub label: String,
    /// NRMSE per output at each horizon of [`HORIZONS`].
    pub nrmse: Vec<Vec<f64>>,
    /// The predictions (same order).
    pub predictions: Vec<Prediction>,
}

impl ValidationRow {
    /// Mean NRMSE over the outputs at horizon index `h`.
    pub fn mean(&self, h: usize) -> f64 {
        let v = &self.nrmse[h];
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// The identification study's results.
#[derive(Debug, Clone)]
pub struct IdentStudy {
    /// Samples of the record (estimation + validation).
    pub samples: usize,
    /// Eigenvalues of the identified model (continuous, rad/s).
    pub poles: Vec<Complex64>,
    /// Eigenvalues of the rig's exact linearisation at the design speed below 2 kHz (rad/s),
    /// the rotor's only (amplifier and filter poles left out).
    pub truth_poles: Vec<Complex64>,
    /// The identified model sampled with its input delay (the model file).
    pub model: StateSpace,
    /// Its input delay (samples).
    pub input_delay_samples: usize,
    /// Table 2.2: the impact test's first free-free bending mode of the rig's rotor (Hz).
    pub impact_first_bending_hz: Option<f64>,
    /// Table 2.2: the signature of each model (analytic, FE, SysId) and of the rig.
    pub signatures: Vec<(Validated, Signature)>,
    /// Held-out validation data, low-passed.
    pub validation_data: IoData,
    /// k-step validation of every model.
    pub validation: Vec<ValidationRow>,
    /// Largest singular value (dB) over frequency (Hz) of the models and the rig.
    pub sigma_db: Vec<(Validated, Vec<(f64, f64)>)>,
}

impl IdentStudy {
    /// The validation row of `model`.
    pub fn row(&self, model: Validated) -> Option<&ValidationRow> {
        self.validation.iter().find(|r| r.model == model)
    }

    /// The Table 2.2 signature of `model`.
    pub fn signature(&self, model: Validated) -> Option<&Signature> {
        self.signatures.iter().find(|s| s.0 == model).map(|s| &s.1)
    }
}

/// Runs the identification study.
pub fn run(study: &Study) -> Result<IdentStudy> {
    let cfg = study.config();
    let dt = cfg.rig.sample_time_s;
    let w = cfg.design_speed_rad_s();
    let data = study.identification_data()?;
    let id = study.identified()?;
    let plant = study.plant()?;
    let truth = plant.linearisation(w)?;
    let analytic = DesignModel::Analytic.model(study)?;
    let fe = DesignModel::Fe.model(study)?;
    let poles = continuous_poles(id)?;
    let signatures = vec![
        (
            Validated::Design(DesignModel::Analytic),
            Signature::of(&lti::analysis::poles(&analytic)?),
        ),
        (
            Validated::Design(DesignModel::Fe),
            Signature::of(&lti::analysis::poles(&fe)?),
        ),
        (Validated::Design(DesignModel::SysId), Signature::of(&poles)),
        (Validated::RigTruth, Signature::of(&lti::analysis::poles(&truth)?)),
    ];
    let rig_rotor = rotor::fe::FeRotor::with_elements(&cfg.fe, cfg.virtual_rig.fe_elements)?;
    let impact_first_bending_hz = rotor::modal::free_free_hz(&rig_rotor)?.into_iter().find(|&f| f > 1.0);
    let test = lowpass(
        &data.slice(ID_ESTIMATION_SAMPLES.min(data.len()), data.len()),
        VALIDATION_LOWPASS_HZ,
        1,
    )?;
    let noise = PredictorNoise::for_data(&test, Some(cfg.rig.design_speed_rpm / 60.0));
    let zoh = |m: &StateSpace| lti::discretize::c2d(m, dt, lti::discretize::Discretization::Zoh);
    let delay = cfg.virtual_rig.delay_samples;
    let models: Vec<(Validated, String, StateSpace)> = vec![
        (
            Validated::Design(DesignModel::Analytic),
            "analytic".into(),
            zoh(&analytic)?,
        ),
        (
            Validated::AnalyticWithDelay,
            format!("analytic + the rig's {delay}-sample computation delay"),
            lti::discretize::input_delay(&zoh(&analytic)?, delay)?,
        ),
        (
            Validated::Design(DesignModel::Fe),
            format!("FE ({} states)", fe.order()),
            zoh(&fe)?,
        ),
        (
            Validated::Design(DesignModel::SysId),
            format!(
                "SysId ({} states, {}-sample input delay)",
                id.continuous.order(),
                id.input_delay_samples
            ),
            id.reduced.clone(),
        ),
        (
            Validated::RigTruth,
            "rig linearisation (true)".into(),
            plant.sampled_linearisation(w, dt, delay)?,
        ),
    ];
    let validation = models
        .into_iter()
        .map(|(model, label, m)| {
            let predictions: Vec<Prediction> = HORIZONS
                .iter()
                .map(|&k| predict(&m, &test, k, &noise))
                .collect::<std::result::Result<_, _>>()?;
            Ok(ValidationRow {
                model,
                label,
                nrmse: predictions.iter().map(|p| p.nrmse.clone()).collect(),
                predictions,
            })
        })
        .collect::<Result<_>>()?;
    let freqs = lti::freq::logspace(0.0, 3.0, 200);
    let omegas: Vec<f64> = freqs.iter().map(|f| 2.0 * PI * f).collect();
    let sigma_db = [
        (Validated::Design(DesignModel::Analytic), &analytic),
        (Validated::Design(DesignModel::Fe), &fe),
        (Validated::Design(DesignModel::SysId), &id.continuous),
        (Validated::RigTruth, &truth),
    ]
    .into_iter()
    .map(|(which, m)| {
        let s = lti::freq::sigma(m, &omegas)?;
        Ok((
            which,
            freqs.iter().zip(&s).map(|(f, sv)| (*f, 20.0 * sv[0].log10())).collect(),
        ))
    })
    .collect::<Result<_>>()?;
    let mut truth_poles: Vec<Complex64> = lti::analysis::poles(&truth)?
        .into_iter()
        .filter(|z| z.norm() < 2.0 * PI * 2000.0)
        .collect();
    truth_poles.sort_by(|a, b| a.norm().total_cmp(&b.norm()).then(a.im.total_cmp(&b.im)));
    Ok(IdentStudy {
        samples: data.len(),
        poles,
        truth_poles,
        model: id.reduced.clone(),
        input_delay_samples: id.input_delay_samples,
        impact_first_bending_hz,
        signatures,
        validation_data: test,
        validation,
        sigma_db,
    })
}
