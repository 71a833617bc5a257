//! Numerical settings of the projected LMI programs ([`super::pdl`], and the polytope's
//! minimal gamma in [`super::gamma`]): clarabel's KKT regularisation and the bound on the
//! Lyapunov variables at a fixed gamma, with the measurements that chose them.

/// clarabel's static KKT regularisation for the grid programs: its default first, then 1e-7
/// when that stops short. Measured on the rig's analytic model (20 states, 6 grid points):
/// with the nominal weights the minimal-gamma program stops "numerical" at its first
/// iteration at 1e-8 and solves at 1e-7 (gamma_opt 0.7849 against the polytopic 0.7891;
/// 1e-6 solves too but loses accuracy: 0.7917, above the polytopic optimum it must not
/// exceed); with the p1 weights the polytope's fixed-gamma program finds a strict point at
/// 1% above the optimum with 1e-8 and only at 4% with 1e-7.
pub(super) const REGULARIZATIONS: [f64; 2] = [lti::conic::DEFAULT_STATIC_REGULARIZATION, 1e-7];

/// At a fixed gamma, `X(l)` and `Y` are bounded by this factor times the largest eigenvalue
/// of the minimal-gamma solution's: the margin grows with their scale, and without a bound
/// the maximiser drives them to the bound's scale (measured: margins of -1e8 in the
/// controller LMI with a fixed bound of 1e6). The bound is capped ([`CAPS`]).
pub(super) const SCALE_ROOM: f64 = 10.0;

/// The caps on that bound, tried in turn (with each solver) until a strict point is found:
/// the first is [`LYAPUNOV_CAP`](super::controller::LYAPUNOV_CAP), the limit for recovering
/// a controller, which leaves the largest margin; the second keeps `I - X Y` and the
/// interior-point method's Newton systems better conditioned. Measured (conditioned
/// coordinates, 2 cores, release):
/// - the rig's analytic model with its electronics (36 states): the minimal-gamma `X` reaches
///   7.7e8 in directions the inequalities hardly constrain; ten times that (no cap) let `I -
///   X Y` reach a condition number of 4.6e16, no controller recoverable; both caps certify
///   (design 26 s with 1e6, 34 s with 1e4);
/// - the rig's FE model with its electronics (40 states): at 1e6 the structured method stops
///   "numerical" (10 s) and clarabel takes 316 s; at 1e4 the structured method solves in
///   10 s; 1e3 leaves no controller recoverable at the controller step;
/// - S&P Ex. 2.11 (rate-bounded, clarabel): no strict point below 1e5.
pub(super) const CAPS: [f64; 2] = [super::controller::LYAPUNOV_CAP, 1e4];

/// The caps of the rate-bounded programs, the smaller first: on the rig's analytic model (6
/// points, the structured method) the fixed-gamma program at 1e6 stops "numerical" and at 1e4
/// solves, with the electronics (31 s then 32 s on one thread, 2026-12-24) and without (2.4 s
/// then 2.8 s); S&P Ex. 2.11 needs at least 1e5 (the larger cap then).
pub(super) const RATE_CAPS: [f64; 2] = [1e4, super::controller::LYAPUNOV_CAP];
