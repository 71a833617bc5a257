//! Interconnections: algebraic identities of feedback and LFTs, and `augw` against the
//! python-control 0.10.2 generalized plant in `reference/p1-amb-mixsyn.json`.

mod common;
use common::{random_stable, Rng};
use faer::Mat;
use lti::connect::{augw, feedback, lft_lower, lft_upper, parallel, series, FeedbackSign};
use lti::freq::freqresp;
use lti::matrix::{from_rows, CMat};
use lti::weights::{diagonal_weight, tf};
use lti::{Complex64, StateSpace, TimeDomain};

fn cmat(m: &CMat) -> Mat<faer::c64> {
    m.clone()
}

/// Entries row by row.
fn entries(m: &CMat) -> Vec<Complex64> {
    (0..m.nrows())
        .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
        .collect()
}

fn inv(m: &Mat<faer::c64>) -> Mat<faer::c64> {
    use faer::linalg::solvers::Solve;
    m.partial_piv_lu()
        .solve(Mat::<faer::c64>::identity(m.nrows(), m.nrows()))
}

fn assert_close(a: &Mat<faer::c64>, b: &Mat<faer::c64>, tol: f64, what: &str) {
    let d = (a - b).norm_l2();
    assert!(d <= tol * (1.0 + b.norm_l2()), "{what}: difference {d:e}");
}

#[test]
fn feedback_and_series_identities() {
    let mut rng = Rng::new(11);
    let g = random_stable(&mut rng, 5, 2, 2, true);
    let k = random_stable(&mut rng, 3, 2, 2, true);
    let cl = feedback(&g, &k, FeedbackSign::Negative).unwrap();
    let clp = feedback(&g, &k, FeedbackSign::Positive).unwrap();
    let gk = series(&k, &g).unwrap(); // G K
    let sum = parallel(&g, &k).unwrap();
    for &w in &[0.0, 0.3, 2.0, 40.0] {
        let (gw, kw) = (
            cmat(&freqresp(&g, &[w]).unwrap()[0]),
            cmat(&freqresp(&k, &[w]).unwrap()[0]),
        );
        let i2 = Mat::<faer::c64>::identity(2, 2);
        let want = inv(&(&i2 + &gw * &kw)) * &gw;
        assert_close(
            &cmat(&freqresp(&cl, &[w]).unwrap()[0]),
            &want,
            1e-12,
            "feedback(G,K,-) = (I + GK)^-1 G",
        );
        let wantp = inv(&(&i2 - &gw * &kw)) * &gw;
        assert_close(
            &cmat(&freqresp(&clp, &[w]).unwrap()[0]),
            &wantp,
            1e-12,
            "feedback(G,K,+) = (I - GK)^-1 G",
        );
        assert_close(
            &cmat(&freqresp(&gk, &[w]).unwrap()[0]),
            &(&gw * &kw),
            1e-12,
            "series(K, G) = G K",
        );
        assert_close(
            &cmat(&freqresp(&sum, &[w]).unwrap()[0]),
            &(&gw + &kw),
            1e-12,
            "parallel",
        );
    }
    assert_eq!(cl.order(), 8, "feedback states [x_G; x_K]");
}

#[test]
fn lft_of_augw_gives_mixed_sensitivity_blocks() {
    let mut rng = Rng::new(5);
    let g = random_stable(&mut rng, 4, 2, 2, false);
    let k = random_stable(&mut rng, 3, 2, 2, true);
    let w1 = diagonal_weight(&tf(&[1.0, 10.0], &[1.0, 0.1], TimeDomain::Continuous).unwrap(), 2).unwrap();
    let w2 = diagonal_weight(&tf(&[0.5], &[1.0], TimeDomain::Continuous).unwrap(), 2).unwrap();
    let w3 = diagonal_weight(&tf(&[1.0, 1.0], &[0.01, 1.0], TimeDomain::Continuous).unwrap(), 2).unwrap();
    let p = augw(&g, Some(&w1), Some(&w2), Some(&w3)).unwrap();
    assert_eq!(
        (p.inputs(), p.outputs(), p.order()),
        (4, 8, 8),
        "augw dimensions: W1 (2), W2 (static), W3 (2), G (4)"
    );
    let cl = lft_lower(&p, &k).unwrap();
    for &w in &[0.0, 0.7, 9.0] {
        let f = |s: &StateSpace| cmat(&freqresp(s, &[w]).unwrap()[0]);
        let (gw, kw) = (f(&g), f(&k));
        let sens = inv(&(Mat::<faer::c64>::identity(2, 2) + &gw * &kw));
        let t = &gw * &kw * &sens;
        let blocks = [&f(&w1) * &sens, &f(&w2) * &kw * &sens, &f(&w3) * &t];
        let clw = f(&cl);
        for (bi, want) in blocks.iter().enumerate() {
            let got = clw.as_ref().subrows(2 * bi, 2).to_owned();
            assert_close(&got, want, 1e-11, &format!("F_l(augw, K) block {bi} at w={w}"));
        }
    }
    // Upper LFT with the channels reordered is the same closed loop.
    let ins: Vec<usize> = vec![2, 3, 0, 1];
    let outs: Vec<usize> = vec![6, 7, 0, 1, 2, 3, 4, 5];
    let pu = lti::connect::select(&p, &ins, &outs).unwrap();
    let clu = lft_upper(&pu, &k).unwrap();
    let (a, b) = (
        cmat(&freqresp(&cl, &[1.3]).unwrap()[0]),
        cmat(&freqresp(&clu, &[1.3]).unwrap()[0]),
    );
    assert_close(&a, &b, 1e-12, "F_u with swapped channels = F_l");
}

fn json_mat(v: &serde_json::Value) -> Mat<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    from_rows("json", &rows).unwrap()
}

#[test]
fn augw_matches_python_control_p1() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let pl = &j["plant"];
    let g = StateSpace::continuous(
        json_mat(&pl["A"]),
        json_mat(&pl["B"]),
        json_mat(&pl["C"]),
        json_mat(&pl["D"]),
    )
    .unwrap();
    let w = |k: &str| {
        let num: Vec<f64> = serde_json::from_value(j["weights"][k]["num"].clone()).unwrap();
        let den: Vec<f64> = serde_json::from_value(j["weights"][k]["den"].clone()).unwrap();
        diagonal_weight(&tf(&num, &den, TimeDomain::Continuous).unwrap(), 4).unwrap()
    };
    let p = augw(&g, Some(&w("W1")), Some(&w("W2")), Some(&w("W3"))).unwrap();
    let (a, b1, b2) = (json_mat(&j["A"]), json_mat(&j["B1"]), json_mat(&j["B2"]));
    let (c1, c2) = (json_mat(&j["C1"]), json_mat(&j["C2"]));
    let (d11, d12, d21, d22) = (
        json_mat(&j["D11"]),
        json_mat(&j["D12"]),
        json_mat(&j["D21"]),
        json_mat(&j["D22"]),
    );
    let b = lti::matrix::stack_cols(b1.as_ref(), b2.as_ref());
    let c = lti::matrix::stack_rows(c1.as_ref(), c2.as_ref());
    let d = lti::matrix::block(&[
        vec![Some(d11.as_ref()), Some(d12.as_ref())],
        vec![Some(d21.as_ref()), Some(d22.as_ref())],
    ])
    .unwrap();
    let pref = StateSpace::continuous(a.clone(), b, c, d).unwrap();
    assert_eq!((p.order(), p.inputs(), p.outputs()), (20, 8, 16), "p1 dimensions");
    // Same state ordering: the sparsity pattern of A agrees (realisations of the first-order
    // weights differ only by a state scaling, which keeps zeros zero).
    for i in 0..20 {
        for jx in 0..20 {
            assert_eq!(
                p.a()[(i, jx)] == 0.0,
                a[(i, jx)] == 0.0,
                "p1 A sparsity at ({i},{jx}): state ordering W1, W2, W3, G"
            );
        }
    }
    // Same transfer function: 1e-9 relative (the plant entries are O(1e5), W2 spans 5 decades).
    for &wf in &[0.0, 1.0, 100.0, 1e3, 1e4, 1e6] {
        let (x, y) = (freqresp(&p, &[wf]).unwrap(), freqresp(&pref, &[wf]).unwrap());
        for (k, (u, v)) in entries(&x[0]).iter().zip(&entries(&y[0])).enumerate() {
            assert!(
                (u - v).norm() <= 1e-9 * (1.0 + v.norm()),
                "p1 augw entry {k} at w={wf}: {u} vs {v}"
            );
        }
    }
    let _ = Complex64::new(0.0, 0.0);
}

#[test]
fn dimension_errors_name_the_operands() {
    let mut rng = Rng::new(2);
    let g = random_stable(&mut rng, 2, 2, 3, false);
    let k = random_stable(&mut rng, 2, 2, 2, false);
    let e = feedback(&g, &k, FeedbackSign::Negative).unwrap_err().to_string();
    assert!(e.contains("feedback: K shape"), "{e}");
    let gd = lti::discretize::c2d(&k, 0.1, lti::discretize::Discretization::Zoh).unwrap();
    let e = series(&k, &gd).unwrap_err().to_string();
    assert!(e.contains("sample times do not match in series"), "{e}");
}

/// The named-block builder rebuilds python-control's augw plant of p1 (same weights, same
/// analytic plant): transfer functions agree to 1e-9.
#[test]
fn interconnect_by_names_rebuilds_p1() {
    use lti::interconnect::{signals, Interconnection};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/p1-amb-mixsyn.json");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let pl = &j["plant"];
    let g = StateSpace::continuous(
        json_mat(&pl["A"]),
        json_mat(&pl["B"]),
        json_mat(&pl["C"]),
        json_mat(&pl["D"]),
    )
    .unwrap();
    let w = |k: &str| {
        let num: Vec<f64> = serde_json::from_value(j["weights"][k]["num"].clone()).unwrap();
        let den: Vec<f64> = serde_json::from_value(j["weights"][k]["den"].clone()).unwrap();
        diagonal_weight(&tf(&num, &den, TimeDomain::Continuous).unwrap(), 4).unwrap()
    };
    let s = signals;
    let ic = Interconnection::new()
        .block("G", &g, &s("u", 4), &s("y", 4))
        .unwrap()
        .sum("e", 4, &[("w", 1.0), ("y", -1.0)])
        .unwrap()
        .block("W1", &w("W1"), &s("e", 4), &s("z1", 4))
        .unwrap()
        .block("W2", &w("W2"), &s("u", 4), &s("z2", 4))
        .unwrap()
        .block("W3", &w("W3"), &s("y", 4), &s("z3", 4))
        .unwrap();
    let ins: Vec<String> = [s("w", 4), s("u", 4)].concat();
    let outs: Vec<String> = [s("z1", 4), s("z2", 4), s("z3", 4), s("e", 4)].concat();
    let p = ic.build(&ins, &outs).unwrap();
    let pa = augw(&g, Some(&w("W1")), Some(&w("W2")), Some(&w("W3"))).unwrap();
    for &wf in &[0.0, 1.0, 100.0, 1e3, 1e4, 1e6] {
        let (x, y) = (freqresp(&p, &[wf]).unwrap(), freqresp(&pa, &[wf]).unwrap());
        // Relative to the largest entry of the response: the two realisations differ, and an
        // entry that is structurally zero in augw (e.g. z1[3] from w[2]) comes out of the
        // interconnection as a cancellation residue (1.1e-9 measured at w = 0 on one
        // fresh clone, where the largest entry, the weighted DC gain, is 100).
        let scale = 1.0 + entries(&y[0]).iter().map(|v| v.norm()).fold(0.0, f64::max);
        for (k, (u, v)) in entries(&x[0]).iter().zip(&entries(&y[0])).enumerate() {
            assert!(
                (u - v).norm() <= 1e-9 * scale,
                "p1 interconnect entry {k} at w={wf}: {u} vs {v} (scale {scale:e})"
            );
        }
    }
    // Errors name the signal: an undeclared input, a doubly produced output, an algebraic loop.
    let e = Interconnection::new()
        .block("G", &g, &s("u", 4), &s("y", 4))
        .unwrap()
        .build(&s("v", 4), &s("y", 4))
        .unwrap_err()
        .to_string();
    assert!(e.contains("input signal u[1] of block G"), "{e}");
    let e = Interconnection::new()
        .block("G", &g, &s("u", 4), &s("y", 4))
        .unwrap()
        .block("H", &g, &s("u", 4), &s("y", 4))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("already produced by block G"), "{e}");
    let one = StateSpace::gain(Mat::from_fn(1, 1, |_, _| 1.0), TimeDomain::Continuous).unwrap();
    let e = Interconnection::new()
        .block("K", &one, &["a".to_string()], &["b".to_string()])
        .unwrap()
        .block("L", &one, &["b".to_string()], &["a".to_string()])
        .unwrap()
        .build(&[], &["a".to_string()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("not well posed"), "{e}");
}
