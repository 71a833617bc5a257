//! The forced responses against each other: an unbalance response is the superposition of
//! the frequency responses at the synchronous frequency, and a bad node is an error.

use rotor::fe::{ross, TableRange};
use rotor::response::{frequency_response, unbalance_response, Direction, Unbalance};

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../reference/ross/rotor_example.toml");

#[test]
fn unbalance_response_is_the_frequency_responses_at_one_x() {
    let (rotor, _) = ross::from_toml(&std::fs::read_to_string(FILE).unwrap(), TableRange::Refuse).unwrap();
    let u = Unbalance {
        node: 2,
        magnitude_kg_m: 2e-3,
        phase_rad: 0.7,
    };
    for w in [37.0, 95.0, 410.0] {
        let r = unbalance_response(&rotor, &[u], &[w], &[4]).unwrap();
        let h = |d| frequency_response(&rotor, w, (2, d), (4, Direction::X), &[w]).unwrap()[0];
        let fx = lti::Complex64::from_polar(u.magnitude_kg_m * w * w, u.phase_rad);
        let fy = lti::Complex64::new(0.0, -1.0) * fx;
        let c = |v: [f64; 2]| lti::Complex64::new(v[0], v[1]);
        let want = c(h(Direction::X)) * fx + c(h(Direction::Y)) * fy;
        let got = c(r.x[0][0]);
        assert!(
            (got - want).norm() <= 1e-10 * want.norm(),
            "at {w} rad/s: {got} vs {want}"
        );
    }
    let e = unbalance_response(&rotor, &[Unbalance { node: 9, ..u }], &[10.0], &[1]).unwrap_err();
    assert!(e.to_string().contains("0..=6"), "{e}");
    let e = frequency_response(&rotor, 0.0, (0, Direction::X), (1, Direction::Y), &[]).unwrap_err();
    assert!(e.to_string().contains("frequencies"), "{e}");
}
