//! Linear-quadratic regulator design: the continuous algebraic Riccati
//! equation AᵀX + XA − X B R⁻¹ Bᵀ X + Q = 0, solved for its stabilising
//! solution by the matrix sign function of the Hamiltonian
//! H = [[A, −G], [−Q, −Aᵀ]], G = B R⁻¹ Bᵀ (Newton's iteration
//! Z ← (cZ + (cZ)⁻¹)/2 with determinant scaling; Roberts 1971, Byers 1987):
//! the stable invariant subspace [I; X] of H is the null space of
//! sign(H) + I. The gain is K = R⁻¹ Bᵀ X, the law u = −K x.
//!
//! The solution is checked before it is returned: finite, its relative
//! Riccati residual small, and A − BK stable; a design point without a
//! stabilising solution (an unstable or undamped mode that B cannot reach,
//! or that Q does not see) is an error, never NaN gains.

use super::{LinearError, StateSpace};
use crate::model::Model;
use nalgebra::DMatrix;

/// An LQR design.
#[derive(Debug, Clone)]
pub struct Lqr {
    /// The stabilising solution X (symmetric, n × n).
    pub x: DMatrix<f64>,
    /// The gain K = R⁻¹ Bᵀ X (m × n).
    pub k: DMatrix<f64>,
    /// Relative residual ‖AᵀX + XA − XGX + Q‖_F / (‖AᵀX‖_F + ‖XA‖_F + ‖XGX‖_F + ‖Q‖_F).
    pub residual: f64,
    /// Largest real part of the closed loop A − BK's eigenvalues [1/s].
    pub closed_loop_max_re: f64,
    /// Sign-function iterations taken.
    pub iterations: usize,
}

/// Largest relative residual accepted.
pub const MAX_RESIDUAL: f64 = 1e-8;

/// The relative Riccati residual of `x` (see [`Lqr::residual`]).
pub fn riccati_residual(a: &DMatrix<f64>, g: &DMatrix<f64>, q: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let (atx, xa, xgx) = (a.transpose() * x, x * a, x * g * x);
    let r = &atx + &xa - &xgx + q;
    r.norm() / (atx.norm() + xa.norm() + xgx.norm() + q.norm()).max(f64::MIN_POSITIVE)
}

/// The stabilising solution of the CARE for (A, B, Q, R) and its gain.
pub fn lqr(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<Lqr, LinearError> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(LinearError(format!("LQR: shapes A {:?}, B {:?}, Q {:?}, R {:?} do not agree", a.shape(), b.shape(), q.shape(), r.shape())));
    }
    if [a, b, q, r].iter().any(|mat| mat.iter().any(|v| !v.is_finite())) {
        return Err(LinearError("LQR: A, B, Q and R must be finite".into()));
    }
    if (q - q.transpose()).amax() > 1e-12 * q.amax().max(1.0) || (r - r.transpose()).amax() > 1e-12 * r.amax().max(1.0) {
        return Err(LinearError("LQR: Q and R must be symmetric".into()));
    }
    let r_chol = r.clone().cholesky().ok_or_else(|| LinearError("LQR: R must be positive definite".into()))?;
    if q.clone().symmetric_eigenvalues().iter().any(|&l| l < -1e-12 * q.amax().max(1.0)) {
        return Err(LinearError("LQR: Q must be positive semi-definite".into()));
    }
    let rinv_bt = r_chol.solve(&b.transpose());
    let g = b * &rinv_bt;
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let mut z = h;
    let mut iterations = 0;
    loop {
        iterations += 1;
        let lu = z.clone().lu();
        let Some(zinv) = lu.try_inverse() else {
            return Err(LinearError("LQR: the Hamiltonian has an eigenvalue on the imaginary axis (an undamped mode that B cannot reach or Q does not see)".into()));
        };
        // Determinant scaling c = |det Z|^(−1/2n), from the LU's diagonal in logs.
        let log_det: f64 = lu.u().diagonal().iter().map(|d| d.abs().ln()).sum();
        let c = (-log_det / (2 * n) as f64).exp();
        let c = if c.is_finite() && c > 0.0 && iterations < 10 { c } else { 1.0 };
        let next = (&z * c + zinv / c) * 0.5;
        let change = (&next - &z).norm() / next.norm();
        z = next;
        if !change.is_finite() {
            return Err(LinearError("LQR: the sign iteration diverged: the Hamiltonian has an eigenvalue on or near the imaginary axis (an undamped mode that B cannot reach or Q does not see)".into()));
        }
        if change < 1e-12 {
            break;
        }
        if iterations == 100 {
            return Err(LinearError(format!("LQR: the sign iteration did not converge (change {change:.2e} after 100 iterations): a mode near the imaginary axis that B cannot reach or Q does not see")));
        }
    }
    // [W12; W22 + I] X = −[W11 + I; W21], least squares.
    let mut lhs = DMatrix::zeros(2 * n, n);
    let mut rhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n)).copy_from(&(z.view((n, n), (n, n)) + DMatrix::identity(n, n)));
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-(z.view((0, 0), (n, n)) + DMatrix::identity(n, n))));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-z.view((n, 0), (n, n))));
    let svd = lhs.svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    if smin.is_nan() || smin <= 1e-12 * smax {
        return Err(LinearError("LQR: no stabilising solution (the stable subspace is not a graph: unstabilisable or undetectable)".into()));
    }
    let x = svd.solve(&rhs, 0.0).map_err(|e| LinearError(format!("LQR: {e}")))?;
    let x = (&x + x.transpose()) * 0.5;
    if x.iter().any(|v| !v.is_finite()) {
        return Err(LinearError("LQR: the Riccati solution is not finite".into()));
    }
    let residual = riccati_residual(a, &g, q, &x);
    let k = &rinv_bt * &x;
    let acl = a - b * &k;
    let ev = super::modes::eigenvalues(&acl)?;
    let closed_loop_max_re = ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    if residual.is_nan() || residual > MAX_RESIDUAL {
        return Err(LinearError(format!("LQR: the Riccati residual {residual:.2e} is above {MAX_RESIDUAL:.0e}: no reliable stabilising solution")));
    }
    if closed_loop_max_re.is_nan() || closed_loop_max_re >= 0.0 {
        return Err(LinearError(format!("LQR: the closed loop is not stable (largest Re λ = {closed_loop_max_re:.3e}): the design point is unstabilisable")));
    }
    Ok(Lqr { x, k, residual, closed_loop_max_re, iterations })
}

/// A multivariable PID in the winches' coordinates: the correction of
/// tether j's length is Σ_k kp[j,k] e_k + kd[j,k] ė_k + ki[j,k] ∫e_k dt, with
/// e_k = L_d,k − L_k the payload's distance error to winch k (the paper's
/// independent loops are the diagonal case, k·I).
#[derive(Debug, Clone, PartialEq)]
pub struct WinchGains {
    /// Proportional gains [-] (N × N).
    pub kp: DMatrix<f64>,
    /// Integral gains [1/s].
    pub ki: DMatrix<f64>,
    /// Derivative gains [s].
    pub kd: DMatrix<f64>,
}

impl WinchGains {
    /// The paper's independent loops: `c`'s gains on the diagonal.
    pub fn independent(c: &crate::params::Controller, n: usize) -> Self {
        let i = DMatrix::<f64>::identity(n, n);
        Self { kp: &i * c.kp, ki: &i * c.ki, kd: &i * c.kd }
    }
}

/// ∂L_j/∂p: the unit vectors from each winch to the measured node at
/// state `y` (N × 3).
pub fn distance_jacobian(model: &Model, y: &[f64]) -> DMatrix<f64> {
    let p = model.layout.position(y, model.measured_node);
    let mut d = DMatrix::zeros(model.winches.len(), 3);
    for (j, w) in model.winches.iter().enumerate() {
        let u = (p - w.position).normalize();
        for k in 0..3 {
            d[(j, k)] = u[k];
        }
    }
    d
}

/// The closed loop of the open-loop model `ss` (controller off; its states
/// the positions and velocities) under `g`: the state gains N integrals
/// İ_j = e_j, and the corrections enter where the payouts do (B). Returns
/// (A, E): the closed-loop state matrix and its wind-disturbance input.
pub fn closed_loop(ss: &StateSpace, model: &Model, g: &WinchGains) -> Result<(DMatrix<f64>, DMatrix<f64>), LinearError> {
    let (n, m, nf) = (ss.a.nrows(), model.winches.len(), model.n_free());
    if n != 6 * nf || ss.b.ncols() != m {
        return Err(LinearError("closed_loop needs the open-loop model (controller off) of this model".into()));
    }
    let d = distance_jacobian(model, &ss.y0);
    let mn = model.measured_node;
    // δe = −D δp, δė = −D δv.
    let mut ce = DMatrix::zeros(m, n);
    let mut cv = DMatrix::zeros(m, n);
    for j in 0..m {
        for k in 0..3 {
            ce[(j, model.layout.position_index(mn, k))] = -d[(j, k)];
            cv[(j, model.layout.velocity_index(mn, k))] = -d[(j, k)];
        }
    }
    let mut a = DMatrix::zeros(n + m, n + m);
    a.view_mut((0, 0), (n, n)).copy_from(&(&ss.a + &ss.b * (&g.kp * &ce + &g.kd * &cv)));
    a.view_mut((0, n), (n, m)).copy_from(&(&ss.b * &g.ki));
    a.view_mut((n, 0), (m, n)).copy_from(&ce);
    let mut e = DMatrix::zeros(n + m, 1);
    e.view_mut((0, 0), (n, 1)).copy_from(&ss.e_wind);
    Ok((a, e))
}

/// Weights of the LQR design on the payload's reduced model (Bryson's
/// rule: one over the square of what is acceptable).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Acceptable payload position error [m].
    pub position_m: f64,
    /// Acceptable payload speed [m/s].
    pub velocity_m_s: f64,
    /// Acceptable integral of the position error [m·s].
    pub integral_m_s: f64,
    /// Acceptable length correction per winch [m].
    pub correction_m: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Self { position_m: 0.01, velocity_m_s: 0.02, integral_m_s: 0.01, correction_m: 0.05 }
    }
}

/// The payload's reduced model: the open-loop model condensed onto the
/// measured node's three coordinates (Guyan: every other node follows the
/// payload and the payouts statically, carrying its mass and damping
/// along), M ẍ + C ẋ + K x = B u. Returns (M, C, K, B).
pub fn payload_model(ss: &StateSpace, model: &Model, node_mass_kg: &[f64]) -> Result<[DMatrix<f64>; 4], LinearError> {
    let nf = model.n_free();
    let (np, m) = (3 * nf, ss.b.ncols());
    if ss.a.nrows() != 6 * nf {
        return Err(LinearError("payload_model needs the open-loop model (controller off)".into()));
    }
    // Forces: rows of accelerations times the node's mass.
    let mass = |row: usize| node_mass_kg[row % nf];
    let kf = DMatrix::from_fn(np, np, |r, c| -mass(r) * ss.a[(np + r, c)]);
    let cf = DMatrix::from_fn(np, np, |r, c| -mass(r) * ss.a[(np + r, np + c)]);
    let fu = DMatrix::from_fn(np, m, |r, c| mass(r) * ss.b[(np + r, c)]);
    let mn = model.measured_node;
    let p: Vec<usize> = (0..3).map(|k| model.layout.position_index(mn, k)).collect();
    let s: Vec<usize> = (0..np).filter(|i| !p.contains(i)).collect();
    let sub = |mat: &DMatrix<f64>, r: &[usize], c: &[usize]| DMatrix::from_fn(r.len(), c.len(), |i, j| mat[(r[i], c[j])]);
    let kss = sub(&kf, &s, &s).lu();
    let ts = kss.solve(&sub(&kf, &s, &p)).ok_or_else(|| LinearError("payload_model: the other nodes' stiffness is singular".into()))? * -1.0;
    let tu = kss.solve(&sub(&fu, &s, &(0..m).collect::<Vec<_>>())).ok_or_else(|| LinearError("payload_model: singular".into()))?;
    // T = [I; T_s] over (p, s).
    let mut t = DMatrix::zeros(np, 3);
    for (k, &i) in p.iter().enumerate() {
        t[(i, k)] = 1.0;
    }
    for (r, &i) in s.iter().enumerate() {
        for k in 0..3 {
            t[(i, k)] = ts[(r, k)];
        }
    }
    let mdiag = DMatrix::from_fn(np, np, |r, c| if r == c { mass(r) } else { 0.0 });
    let mr = t.transpose() * &mdiag * &t;
    let cr = t.transpose() * &cf * &t;
    let kr = t.transpose() * &kf * &t;
    let br = sub(&fu, &p, &(0..m).collect::<Vec<_>>()) - sub(&kf, &p, &s) * tu;
    Ok([mr, cr, kr, br])
}

/// An LQR design of a multivariable PID for the LAR at the operating point
/// of `ss` (the open-loop model there): the Riccati solve on the payload's
/// reduced model with states (x, ẋ, ∫(p_d − p)) and weights `w`, its gain
/// mapped to the winches' coordinates through the pseudo-inverse of
/// ∂L/∂p. Returns the gains and the design.
pub fn design(ss: &StateSpace, model: &Model, node_mass_kg: &[f64], w: &Weights) -> Result<(WinchGains, Lqr), LinearError> {
    let [mr, cr, kr, br] = payload_model(ss, model, node_mass_kg)?;
    let m = br.ncols();
    let minv = mr.clone().try_inverse().ok_or_else(|| LinearError("design: singular reduced mass".into()))?;
    let mut a = DMatrix::zeros(9, 9);
    a.view_mut((0, 3), (3, 3)).copy_from(&DMatrix::identity(3, 3));
    a.view_mut((3, 0), (3, 3)).copy_from(&(-&minv * &kr));
    a.view_mut((3, 3), (3, 3)).copy_from(&(-&minv * &cr));
    a.view_mut((6, 0), (3, 3)).copy_from(&(-DMatrix::identity(3, 3)));
    let mut b = DMatrix::zeros(9, m);
    b.view_mut((3, 0), (3, m)).copy_from(&(&minv * &br));
    let q = DMatrix::from_fn(9, 9, |r, c| {
        if r != c {
            0.0
        } else if r < 3 {
            w.position_m.powi(-2)
        } else if r < 6 {
            w.velocity_m_s.powi(-2)
        } else {
            w.integral_m_s.powi(-2)
        }
    });
    let r = DMatrix::identity(m, m) * w.correction_m.powi(-2);
    let design = lqr(&a, &b, &q, &r)?;
    let d = distance_jacobian(model, &ss.y0);
    let dplus = d.clone().pseudo_inverse(1e-12).map_err(|e| LinearError(format!("design: {e}")))?;
    let k = &design.k;
    let gains = WinchGains {
        kp: k.view((0, 0), (m, 3)) * &dplus,
        kd: k.view((0, 3), (m, 3)) * &dplus,
        ki: -(k.view((0, 6), (m, 3)) * &dplus),
    };
    Ok((gains, design))
}
