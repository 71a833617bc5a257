//! The stages of `amb reproduce`, one file each, in the order of the dissertation.

pub mod analytic;
pub mod fe;
pub mod ident;
pub mod intelligent;
mod intelligent_sweep;
pub mod nominal;
mod nominal_sweep;
pub mod rig;
pub mod scheduling;
mod scheduling_intelligent;
mod scheduling_lmi;
pub mod uncertainty;
pub mod uncertainty_speeds;

use crate::stage::Stage;

/// Every stage, in order.
pub fn all() -> Vec<Box<dyn Stage>> {
    vec![
        Box::new(analytic::Analytic),
        Box::new(fe::Fe),
        Box::new(rig::Rig),
        Box::new(ident::Ident),
        Box::new(uncertainty::Uncertainty),
        Box::new(uncertainty_speeds::UncertaintySpeeds),
        Box::new(nominal::Nominal),
        Box::new(intelligent::Intelligent),
        Box::new(scheduling::Scheduling),
    ]
}
