//! Issue 16, item 4 on the rig: the updated uncertainty identification with the intelligent
//! controller in the loop. Ignored (three updates of 40 identification runs each, a CIN, a
//! W_delta fit and a synthesis per update: minutes in a debug build); run with
//! `cargo test --release -p study --test intelligent_update_rig -- --ignored`.

use study::intelligent_update::{update, UpdatePlan, UpdateStop, BOUND_TOLERANCE_DB, MAX_UPDATES};
use study::uncertainty::BoundEstimator;
use study::{DesignModel, RigConfig, Study};

#[test]
#[ignore]
fn the_update_loop_stops_by_its_rule() {
    let study = Study::new(RigConfig::load(None).unwrap());
    let plan = UpdatePlan {
        sweep: false,
        ..UpdatePlan::new(DesignModel::SysId, BoundEstimator::Cin)
    };
    let u = update(&study, &plan, &|_, _| {}, &|| {}).unwrap();
    for r in &u.rows {
        eprintln!("{r:?}");
    }
    assert_eq!(u.rows[0].identified_with, "seed PID");
    assert!(u.rows[0].bound_change_db.is_none());
    assert!(u.rows.len() <= MAX_UPDATES + 1);
    let changes: Vec<f64> = u.rows.iter().filter_map(|r| r.bound_change_db).collect();
    match u.stop {
        UpdateStop::Settled => assert!(*changes.last().unwrap() < BOUND_TOLERANCE_DB),
        UpdateStop::IterationLimit => {
            assert_eq!(u.rows.len(), MAX_UPDATES + 1);
            assert!(changes.iter().all(|c| *c >= BOUND_TOLERANCE_DB));
        }
        UpdateStop::UnstableInLoop => assert!(!u.rows.is_empty()),
    }
    // Every update identifies with the previous iteration's controller, not the PID.
    for (k, r) in u.rows.iter().enumerate().skip(1) {
        assert_eq!(
            r.identified_with,
            format!("intelligent controller of iteration {}", k - 1)
        );
    }
}
