"""Times the peers of `cargo bench -p lti` on the same kinds of problems, in one run, so the
closing note can report ratios: scipy solve_continuous_are (n = 50, 200, 400), python-control
linfnorm via slycot AB13DD (n = 20, 100, 400), scipy dlsim (28 states, 4 inputs, 1e5 steps).

Usage: python3 benches/peers.py [ross]   (needs scipy, slycot, control from PyPI; `ross` runs
only the ROSS rotors, which need ross-rotordynamics 2.3.0)
"""
import time

import numpy as np
import scipy.linalg as sla
import scipy.signal as sig


def stable(rng, n, m, p):
    a = rng.standard_normal((n, n)) / np.sqrt(n)
    a -= (np.linalg.eigvals(a).real.max() + 0.1) * np.eye(n)
    return a, rng.standard_normal((n, m)), rng.standard_normal((p, n))


def best(f, reps):
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def main():
    rng = np.random.default_rng(1)
    for n in (50, 200, 400):
        a, b, _ = stable(rng, n, 4, 4)
        t = best(lambda: sla.solve_continuous_are(a, b, np.eye(n), np.eye(4)), 3)
        print(f"scipy solve_continuous_are n={n}: {t * 1e3:.2f} ms")
    try:
        import control
        for n in (20, 100, 400):
            a, b, c = stable(rng, n, 4, 4)
            s = control.ss(a, b, c, np.zeros((4, 4)))
            t = best(lambda: control.linfnorm(s), 3)
            print(f"slycot AB13DD (control.linfnorm) n={n}: {t * 1e3:.3f} ms")
    except ImportError:
        print("python-control/slycot not installed: AB13DD skipped")
    a, b, c = stable(rng, 28, 4, 4)
    ad, bd, cd, dd, _ = sig.cont2discrete((a, b, c, np.zeros((4, 4))), 1e-4)
    u = np.sin(np.arange(100000 * 4).reshape(100000, 4) * 1e-3)
    t = best(lambda: sig.dlsim((ad, bd, cd, dd, 1e-4), u), 3)
    print(f"scipy dlsim 28 states 1e5 steps: {t * 1e3:.1f} ms = {1e5 / t:.3e} steps/s")
    try:
        from sklearn.ensemble import GradientBoostingRegressor

        g = np.random.default_rng(1)
        x = g.uniform(0, 10, 5000)
        y = np.sin(x) + (0.1 + 0.1 * x) * g.standard_normal(5000)
        t = best(lambda: GradientBoostingRegressor(loss="quantile", alpha=0.999).fit(x[:, None], y), 3)
        print(f"sklearn GradientBoostingRegressor quantile 0.999, 5000 points: {t * 1e3:.1f} ms (compare: cargo bench -p uncertainty)")
    except ImportError:
        print("scikit-learn not installed: quantile GBR skipped")


def hinfsyn_p1():
    """python-control hinfsyn (slycot SB10AD) on reference/p1-amb-mixsyn.json (compare:
    cargo bench -p synthesis)."""
    import json
    import os

    try:
        import control
    except ImportError:
        print("python-control not installed: hinfsyn skipped")
        return
    path = os.path.join(os.path.dirname(__file__), "..", "reference", "p1-amb-mixsyn.json")
    d = json.load(open(path))
    m = {k: np.array(d[k]) for k in ["A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22"]}
    plant = control.ss(m["A"], np.hstack([m["B1"], m["B2"]]), np.vstack([m["C1"], m["C2"]]), np.block([[m["D11"], m["D12"]], [m["D21"], m["D22"]]]))
    out = {}
    t = best(lambda: out.update(r=control.hinfsyn(plant, d["nmeas"], d["ncon"])), 3)
    print(f"python-control hinfsyn (SB10AD) p1-amb-mixsyn, 20 states: {t * 1e3:.1f} ms, gamma {out['r'][2]:.6f}")


def ross_rotors():
    """ROSS 2.3.0 on the rotors of reference/ross/ (compare: cargo bench -p rotor --bench
    ross_rotors): run_campbell on the compressor over 0-1000 rad/s at 21 speeds (ROSS's
    default grid size), and run_unbalance_response over 1000 speeds."""
    import os
    import warnings

    try:
        import ross as rs
    except ImportError:
        print("ross-rotordynamics not installed (pip install ross-rotordynamics==2.3.0 'plotly<6'): ROSS skipped")
        return
    warnings.filterwarnings("ignore")
    d = os.path.join(os.path.dirname(__file__), "..", "reference", "ross")
    # ROSS caches run_modal's results on the rotor object, so every repetition loads the
    # rotor afresh and times only the run (the first repetition also pays numba's JIT).
    def fresh(name, run, reps):
        ts = []
        for _ in range(reps):
            rotor = rs.Rotor.load(os.path.join(d, name))
            t0 = time.perf_counter()
            run(rotor)
            ts.append(time.perf_counter() - t0)
        return min(ts)

    speeds = np.linspace(0, 1000, 21)
    t = fresh("compressor_example.toml", lambda r: r.run_campbell(speeds, frequencies=12), 3)
    print(f"ROSS run_campbell compressor_example 21 speeds, 12 frequencies: {t * 1e3:.0f} ms")
    w = np.arange(1000.0)
    t = fresh("rotor_example.toml", lambda r: r.run_unbalance_response(3, 0.001, 0.0, w), 3)
    print(f"ROSS run_unbalance_response rotor_example 1000 speeds: {t * 1e3:.0f} ms")
    t = fresh("compressor_example.toml", lambda r: r.run_unbalance_response(20, 0.001, 0.0, w), 1)
    print(f"ROSS run_unbalance_response compressor_example 1000 speeds: {t * 1e3:.0f} ms")


if __name__ == "__main__":
    import sys

    if sys.argv[1:] == ["ross"]:
        ross_rotors()
    else:
        hinfsyn_p1()
        main()
        ross_rotors()
