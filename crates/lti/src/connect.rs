//! Interconnection of state-space systems: series, parallel, append, feedback, lower and
//! upper linear fractional transformations, and the `augw` mixed-sensitivity plant.
//!
//! State ordering is documented per function; it follows MATLAB/python-control
//! (`series(g1, g2)`: `[x1; x2]`; `augw`: `[x_W1; x_W2; x_W3; x_G]`).
//! Reference for the LFT formulas: Zhou, Doyle & Glover, *Robust and Optimal Control*
//! (1996), Sec. 10.1.

use crate::error::{LtiError, Result};
use crate::matrix::{add_block, block_diag, eye, inverse, stack_cols, stack_rows};
use crate::ss::StateSpace;
use faer::Mat;

/// Sign of a feedback connection: `u = r + sign * K y`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedbackSign {
    /// `u = r - K y` (the usual negative feedback).
    Negative,
    /// `u = r + K y`.
    Positive,
}

impl FeedbackSign {
    fn value(self) -> f64 {
        match self {
            FeedbackSign::Negative => -1.0,
            FeedbackSign::Positive => 1.0,
        }
    }
}

fn ss(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>, like: &StateSpace) -> Result<StateSpace> {
    StateSpace::new(a, b, c, d, like.domain())
}

/// `y = G2 (G1 u)`; states `[x1; x2]`.
pub fn series(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace> {
    g1.check_same_domain(g2, "series")?;
    if g2.inputs() != g1.outputs() {
        return Err(LtiError::dims(
            "series: inputs of G2 vs outputs of G1",
            g1.outputs(),
            g2.inputs(),
        ));
    }
    let n1 = g1.order();
    let mut a = block_diag(&[g1.a().as_ref(), g2.a().as_ref()]);
    add_block(&mut a, n1, 0, (g2.b() * g1.c()).as_ref());
    let b = stack_rows(g1.b().as_ref(), (g2.b() * g1.d()).as_ref());
    let c = stack_cols((g2.d() * g1.c()).as_ref(), g2.c().as_ref());
    ss(a, b, c, g2.d() * g1.d(), g1)
}

/// `y = G1 u + G2 u`; states `[x1; x2]`.
pub fn parallel(g1: &StateSpace, g2: &StateSpace) -> Result<StateSpace> {
    g1.check_same_domain(g2, "parallel")?;
    if g1.inputs() != g2.inputs() || g1.outputs() != g2.outputs() {
        return Err(LtiError::dims(
            "parallel: G2 shape vs G1",
            format!("{}x{}", g1.outputs(), g1.inputs()),
            format!("{}x{}", g2.outputs(), g2.inputs()),
        ));
    }
    let a = block_diag(&[g1.a().as_ref(), g2.a().as_ref()]);
    let b = stack_rows(g1.b().as_ref(), g2.b().as_ref());
    let c = stack_cols(g1.c().as_ref(), g2.c().as_ref());
    ss(a, b, c, g1.d() + g2.d(), g1)
}

/// Block-diagonal append: inputs `[u1; u2]`, outputs `[y1; y2]`, states `[x1; x2]`.
pub fn append(systems: &[&StateSpace]) -> Result<StateSpace> {
    let first = systems
        .first()
        .ok_or_else(|| LtiError::invalid("append: number of systems", 0, ">= 1"))?;
    for s in systems {
        first.check_same_domain(s, "append")?;
    }
    let m = |f: fn(&StateSpace) -> &Mat<f64>| block_diag(&systems.iter().map(|s| f(s).as_ref()).collect::<Vec<_>>());
    ss(
        m(StateSpace::a),
        m(StateSpace::b),
        m(StateSpace::c),
        m(StateSpace::d),
        first,
    )
}

/// `n` copies of a SISO or MIMO system on the diagonal (e.g. a diagonal MIMO weight).
pub fn diagonal(w: &StateSpace, n: usize) -> Result<StateSpace> {
    let v: Vec<&StateSpace> = std::iter::repeat_n(w, n).collect();
    append(&v)
}

/// Feedback of `G` with `K` in the return path: `u_G = r + sign * K y_G`, output `y_G`;
/// states `[x_G; x_K]`. Errors when the loop is algebraically singular (`I - s D_G D_K`).
pub fn feedback(g: &StateSpace, k: &StateSpace, sign: FeedbackSign) -> Result<StateSpace> {
    g.check_same_domain(k, "feedback")?;
    if k.inputs() != g.outputs() || k.outputs() != g.inputs() {
        return Err(LtiError::dims(
            "feedback: K shape (inputs = outputs of G, outputs = inputs of G)",
            format!("{}x{}", g.inputs(), g.outputs()),
            format!("{}x{}", k.outputs(), k.inputs()),
        ));
    }
    let s = sign.value();
    let (p, m) = (g.outputs(), g.inputs());
    let e = inverse(
        "feedback: I - sign*D_G*D_K",
        (eye(p) - (g.d() * k.d()) * faer::Scale(s)).as_ref(),
    )?;
    // y1 = E (C1 x1 + s D1 C2 x2 + D1 r)
    let cy = &e * stack_cols(g.c().as_ref(), ((g.d() * k.c()) * faer::Scale(s)).as_ref());
    let dy = &e * g.d();
    // u1 = r + s (C2 x2 + D2 y1)
    let cu = (stack_cols(Mat::<f64>::zeros(m, g.order()).as_ref(), k.c().as_ref()) + k.d() * &cy) * faer::Scale(s);
    let du = eye(m) + (k.d() * &dy) * faer::Scale(s);
    let bb = block_diag(&[g.b().as_ref(), k.b().as_ref()]);
    let a = block_diag(&[g.a().as_ref(), k.a().as_ref()]) + &bb * stack_rows(cu.as_ref(), cy.as_ref());
    let b = stack_rows((g.b() * &du).as_ref(), (k.b() * &dy).as_ref());
    ss(a, b, cy, dy, g)
}

/// Lower LFT `F_l(P, K)`: `P` has inputs `[w; u]` and outputs `[z; y]`, `u = K y` with
/// `K` of size `nu x ny`. States `[x_P; x_K]`. Zhou-Doyle-Glover (1996), Eq. (10.2).
pub fn lft_lower(p: &StateSpace, k: &StateSpace) -> Result<StateSpace> {
    p.check_same_domain(k, "lower LFT")?;
    let (nu, ny) = (k.outputs(), k.inputs());
    if nu > p.inputs() || ny > p.outputs() {
        return Err(LtiError::dims(
            "lower LFT: K larger than P",
            format!("at most {}x{}", p.inputs(), p.outputs()),
            format!("{nu}x{ny}"),
        ));
    }
    let (nw, nz, nk) = (p.inputs() - nu, p.outputs() - ny, k.order());
    let (a, b, c, d) = (p.a().as_ref(), p.b().as_ref(), p.c().as_ref(), p.d().as_ref());
    let b1 = b.subcols(0, nw);
    let b2 = b.subcols(nw, nu);
    let c1 = c.subrows(0, nz);
    let c2 = c.subrows(nz, ny);
    let d11 = d.submatrix(0, 0, nz, nw);
    let d12 = d.submatrix(0, nw, nz, nu);
    let d21 = d.submatrix(nz, 0, ny, nw);
    let d22 = d.submatrix(nz, nw, ny, nu);
    let f = inverse(
        "lower LFT: I - D_K D22 (ill-posed loop)",
        (eye(nu) - k.d() * d22).as_ref(),
    )?;
    // u = F (Dk C2 xp + Ck xk + Dk D21 w)
    let cu = &f * stack_cols((k.d() * c2).as_ref(), k.c().as_ref());
    let du = &f * (k.d() * d21);
    // y = [C2 0] x + D22 u + D21 w
    let cy = stack_cols(c2, Mat::<f64>::zeros(ny, nk).as_ref()) + d22 * &cu;
    let dy = d21.to_owned() + d22 * &du;
    let acl = block_diag(&[a, k.a().as_ref()]) + stack_rows((b2 * &cu).as_ref(), (k.b() * &cy).as_ref());
    let bcl = stack_rows((b1.to_owned() + b2 * &du).as_ref(), (k.b() * &dy).as_ref());
    let ccl = stack_cols(c1, Mat::<f64>::zeros(nz, nk).as_ref()) + d12 * &cu;
    let dcl = d11.to_owned() + d12 * &du;
    ss(acl, bcl, ccl, dcl, p)
}

/// Upper LFT `F_u(P, Delta)`: `P` has inputs `[w_D; w]` and outputs `[z_D; z]`,
/// `w_D = Delta z_D`. States `[x_P; x_Delta]`.
pub fn lft_upper(p: &StateSpace, delta: &StateSpace) -> Result<StateSpace> {
    let (nwd, nzd) = (delta.outputs(), delta.inputs());
    if nwd > p.inputs() || nzd > p.outputs() {
        return Err(LtiError::dims(
            "upper LFT: Delta larger than P",
            format!("at most {}x{}", p.inputs(), p.outputs()),
            format!("{nwd}x{nzd}"),
        ));
    }
    // Move the Delta channels last and reuse the lower LFT.
    let ins: Vec<usize> = (nwd..p.inputs()).chain(0..nwd).collect();
    let outs: Vec<usize> = (nzd..p.outputs()).chain(0..nzd).collect();
    lft_lower(&select(p, &ins, &outs)?, delta)
}

/// Subsystem with the given input and output indices (in the given order).
pub fn select(g: &StateSpace, inputs: &[usize], outputs: &[usize]) -> Result<StateSpace> {
    for &i in inputs {
        if i >= g.inputs() {
            return Err(LtiError::invalid("input index", i, format!("0..{}", g.inputs())));
        }
    }
    for &o in outputs {
        if o >= g.outputs() {
            return Err(LtiError::invalid("output index", o, format!("0..{}", g.outputs())));
        }
    }
    let b = Mat::from_fn(g.order(), inputs.len(), |i, j| g.b()[(i, inputs[j])]);
    let c = Mat::from_fn(outputs.len(), g.order(), |i, j| g.c()[(outputs[i], j)]);
    let d = Mat::from_fn(outputs.len(), inputs.len(), |i, j| g.d()[(outputs[i], inputs[j])]);
    ss(g.a().clone(), b, c, d, g)
}

/// Mixed-sensitivity generalized plant `P = augw(G, W1, W2, W3)` (MATLAB/python-control):
/// inputs `[w; u]`, outputs `[z1 = W1 e; z2 = W2 u; z3 = W3 G u; v = e]` with `e = w - G u`.
/// States `[x_W1; x_W2; x_W3; x_G]`. Any weight may be `None` (its output block is omitted).
/// The controller closes `u = K v` (negative feedback of `y = G u` through `e`).
pub fn augw(
    g: &StateSpace,
    w1: Option<&StateSpace>,
    w2: Option<&StateSpace>,
    w3: Option<&StateSpace>,
) -> Result<StateSpace> {
    let (ny, nu, ng) = (g.outputs(), g.inputs(), g.order());
    for (name, w, need) in [("W1", w1, ny), ("W2", w2, nu), ("W3", w3, ny)] {
        if let Some(w) = w {
            g.check_same_domain(w, "augw")?;
            if w.inputs() != need {
                return Err(LtiError::dims(format!("augw: inputs of {name}"), need, w.inputs()));
            }
        }
    }
    let empty = StateSpace::gain(Mat::zeros(0, 0), g.domain())?;
    let (w1, w2, w3) = (w1.unwrap_or(&empty), w2.unwrap_or(&empty), w3.unwrap_or(&empty));
    let (n1, n2, n3) = (w1.order(), w2.order(), w3.order());
    let (z1, z2, z3) = (w1.outputs(), w2.outputs(), w3.outputs());
    let n = n1 + n2 + n3 + ng;
    let (o1, o2, o3, og) = (0, n1, n1 + n2, n1 + n2 + n3);
    let has = |w: &StateSpace| w.inputs() > 0;
    let (cg, dg) = (g.c(), g.d());
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, ny + nu);
    let nz = z1 + z2 + z3;
    let mut c = Mat::<f64>::zeros(nz + ny, n);
    let mut d = Mat::<f64>::zeros(nz + ny, ny + nu);
    let put = add_block;
    if has(w1) {
        put(&mut a, o1, o1, w1.a().as_ref());
        put(&mut a, o1, og, (-(w1.b() * cg)).as_ref());
        put(&mut b, o1, 0, w1.b().as_ref());
        put(&mut b, o1, ny, (-(w1.b() * dg)).as_ref());
        put(&mut c, 0, o1, w1.c().as_ref());
        put(&mut c, 0, og, (-(w1.d() * cg)).as_ref());
        put(&mut d, 0, 0, w1.d().as_ref());
        put(&mut d, 0, ny, (-(w1.d() * dg)).as_ref());
    }
    if has(w2) {
        put(&mut a, o2, o2, w2.a().as_ref());
        put(&mut b, o2, ny, w2.b().as_ref());
        put(&mut c, z1, o2, w2.c().as_ref());
        put(&mut d, z1, ny, w2.d().as_ref());
    }
    if has(w3) {
        put(&mut a, o3, o3, w3.a().as_ref());
        put(&mut a, o3, og, (w3.b() * cg).as_ref());
        put(&mut b, o3, ny, (w3.b() * dg).as_ref());
        put(&mut c, z1 + z2, o3, w3.c().as_ref());
        put(&mut c, z1 + z2, og, (w3.d() * cg).as_ref());
        put(&mut d, z1 + z2, ny, (w3.d() * dg).as_ref());
    }
    put(&mut a, og, og, g.a().as_ref());
    put(&mut b, og, ny, g.b().as_ref());
    put(&mut c, nz, og, (-cg).as_ref());
    put(&mut d, nz, 0, eye(ny).as_ref());
    put(&mut d, nz, ny, (-dg).as_ref());
    ss(a, b, c, d, g)
}
