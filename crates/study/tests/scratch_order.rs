use study::uncertainty::{analyse, measure, report_options};
use study::{ControllerSpec, DesignModel, RigConfig, Study};
#[test]
#[ignore]
fn scan() {
    let s = Study::new(RigConfig::load(None).unwrap());
    let m = measure(&s, &ControllerSpec::SeedPid, 40, &|| {}).unwrap();
    for model in [DesignModel::Fe, DesignModel::SysId, DesignModel::Analytic] {
        let t = std::time::Instant::now();
        let r = analyse(&s, &m, &report_options(model)).unwrap();
        for (form, b) in [("add", &r.additive), ("mul", &r.multiplicative)] {
            eprintln!(
                "{model:?} {form}: W order {} {:.2}/{:.2} meets {}",
                b.fit.weight.order(),
                b.fit.mean_excess_db,
                b.fit.max_excess_db,
                b.fit.meets_target
            );
        }
        eprintln!("  {:.1} s", t.elapsed().as_secs_f64());
    }
}
