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

use super::LinearError;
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
    if !(smin > 1e-12 * smax) {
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
    if !(residual <= MAX_RESIDUAL) {
        return Err(LinearError(format!("LQR: the Riccati residual {residual:.2e} is above {MAX_RESIDUAL:.0e}: no reliable stabilising solution")));
    }
    if !(closed_loop_max_re < 0.0) {
        return Err(LinearError(format!("LQR: the closed loop is not stable (largest Re λ = {closed_loop_max_re:.3e}): the design point is unstabilisable")));
    }
    Ok(Lqr { x, k, residual, closed_loop_max_re, iterations })
}
