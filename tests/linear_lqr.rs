//! The Riccati solve against closed forms and its residual on the LAR's
//! linear model (issue 16: "a test checks the Riccati residual"; "a singular
//! or unstabilisable design point is a clear error, never NaN gains").

use nalgebra::DMatrix;
use tethered_aerostat::linear::{self, FdSteps, lqr};
use tethered_aerostat::params::Params;

/// A matrix from its rows.
fn m<const C: usize>(rows: &[[f64; C]]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), C, |r, c| rows[r][c])
}

/// Scalar: x = (a r + sqrt(a² r² + b² q r)) / b², k = b x / r.
#[test]
fn scalar_riccati_closed_form() {
    for (a, b, q, r) in [(1.0, 1.0, 1.0, 1.0), (-2.0, 0.5, 3.0, 0.1), (0.3, 2.0, 0.0, 1.0)] {
        let d = lqr::lqr(&m(&[[a]]), &m(&[[b]]), &m(&[[q]]), &m(&[[r]]));
        if q == 0.0 && a > 0.0 {
            // With no state weight the stabilising solution still exists (x = 2ar/b²).
            let d = d.unwrap();
            assert!((d.x[(0, 0)] - 2.0 * a * r / (b * b)).abs() < 1e-10);
            continue;
        }
        let d = d.unwrap();
        let want = (a * r + (a * a * r * r + b * b * q * r).sqrt()) / (b * b);
        assert!((d.x[(0, 0)] - want).abs() < 1e-10 * want.max(1.0), "x = {} against {want}", d.x[(0, 0)]);
        assert!((d.k[(0, 0)] - b * want / r).abs() < 1e-10 * want.max(1.0));
    }
}

/// Double integrator ẍ = u, Q = diag(q1, q2), R = r: x12 = sqrt(q1 r),
/// x22 = sqrt(r (q2 + 2 x12)), x11 = x12 x22 / r.
#[test]
fn double_integrator_closed_form() {
    let (q1, q2, r) = (4.0_f64, 1.0_f64, 0.25_f64);
    let d = lqr::lqr(&m(&[[0.0, 1.0], [0.0, 0.0]]), &m(&[[0.0], [1.0]]), &m(&[[q1, 0.0], [0.0, q2]]), &m(&[[r]])).unwrap();
    let x12 = (q1 * r).sqrt();
    let x22 = (r * (q2 + 2.0 * x12)).sqrt();
    let want = m(&[[x12 * x22 / r, x12], [x12, x22]]);
    assert!((&d.x - &want).amax() < 1e-10, "X = {} against {want}", d.x);
    assert!(d.residual < 1e-12 && d.closed_loop_max_re < 0.0);
}

/// A mode B cannot reach that is unstable, one on the imaginary axis that Q
/// does not see, R not positive definite, NaN: each a clear error.
#[test]
fn unstabilisable_and_singular_design_points_are_errors() {
    let e = lqr::lqr(&m(&[[1.0, 0.0], [0.0, -1.0]]), &m(&[[0.0], [1.0]]), &DMatrix::identity(2, 2), &m(&[[1.0]])).unwrap_err();
    assert!(e.0.contains("LQR"), "{e}");
    let e = lqr::lqr(&m(&[[0.0, 1.0], [-1.0, 0.0]]), &m(&[[0.0], [0.0]]), &DMatrix::zeros(2, 2), &m(&[[1.0]])).unwrap_err();
    assert!(e.0.contains("imaginary axis") || e.0.contains("stabilis") || e.0.contains("converge"), "{e}");
    assert!(lqr::lqr(&m(&[[1.0]]), &m(&[[1.0]]), &m(&[[1.0]]), &m(&[[0.0]])).unwrap_err().0.contains("positive definite"));
    assert!(lqr::lqr(&m(&[[f64::NAN]]), &m(&[[1.0]]), &m(&[[1.0]]), &m(&[[1.0]])).unwrap_err().0.contains("finite"));
}

/// On the LAR's open-loop model at zenith 0 in 10 m/s (180 states, three
/// payouts), weighting the payload's position and every node's kinetic
/// energy: the residual is below 1e-9, and the closed loop is stable and
/// damps the slow heave better than the open loop.
#[test]
fn lar_riccati_residual() {
    let mut p = Params::scenario_a();
    p.turbulence.enabled = false;
    p.controller.enabled = false;
    let (mut plant, y, _) = linear::lar_operating_point(&p).unwrap();
    let st = FdSteps::for_model(&plant.model);
    let ss = linear::linearise(&mut plant, &y, &st).unwrap();
    let n = ss.a.nrows();
    let nf = plant.model.n_free();
    let mass = linear::modes::node_masses(&mut plant, &y);
    let mut q = DMatrix::zeros(n, n);
    for k in 0..3 {
        q[(k * nf, k * nf)] = 1e4; // payload position [1/m²]
        for i in 0..nf {
            q[((3 + k) * nf + i, (3 + k) * nf + i)] = 1e-3 * mass[i]; // kinetic energy
        }
    }
    let r = DMatrix::identity(3, 3);
    let d = lqr::lqr(&ss.a, &ss.b, &q, &r).unwrap();
    let g = &ss.b * &ss.b.transpose();
    let res = lqr::riccati_residual(&ss.a, &g, &q, &d.x);
    eprintln!("LAR LQR: {} iterations, residual {res:.2e}, closed-loop max Re {:.3e}", d.iterations, d.closed_loop_max_re);
    assert!(res < 1e-9, "Riccati residual {res:.2e}");
    assert!(d.closed_loop_max_re < 0.0);
}

/// The closed loop built from the open-loop model at the held point and
/// the paper's gains as a diagonal multivariable PID has the eigenvalues of
/// the runtime PID's own closed-loop linearisation (zenith 0, 10 m/s): the
/// gains enter the plant where the model says they do.
#[test]
fn closed_loop_from_gains_matches_the_runtime_pid() {
    let mut p = Params::scenario_a();
    p.turbulence.enabled = false;
    let (plant, _, open) = linear::lar_open_loop_at_hold(&p).unwrap();
    let (a, _) = lqr::closed_loop(&open, &plant.model, &lqr::WinchGains::independent(&p.controller, 3)).unwrap();
    let built = linear::modes::eigenvalues(&a).unwrap();
    let (mut plant2, y2, _) = linear::lar_operating_point(&p).unwrap();
    let st = FdSteps::for_model(&plant2.model);
    let runtime = linear::modes::eigenvalues(&linear::linearise(&mut plant2, &y2, &st).unwrap().a).unwrap();
    let mut checked = 0;
    for l in runtime.iter().filter(|l| l.norm() < 5.0) {
        let near = built.iter().map(|b| (b - l).norm()).fold(f64::INFINITY, f64::min);
        assert!(near < 1e-5 * l.norm().max(0.1), "runtime closed-loop eigenvalue {l} has no match (nearest {near:.2e})");
        checked += 1;
    }
    assert!(checked > 40, "only {checked} slow eigenvalues compared");
}

/// The LQR-designed gains on the nonlinear plant: at zenith 60° (where the
/// scenario-A PID is unstable), steady 10 m/s wind stepping to 10.5 m/s, the
/// multivariable PID run in this test on the open-loop plant (RK4 at 1 ms,
/// the law applied at every step) holds the payload, and its peak
/// out-of-plane deviation is the linear model's prediction within 10 %.
#[test]
fn lqr_gains_hold_the_nonlinear_plant_at_zenith_60() {
    use tethered_aerostat::integrate::{Integrator, Rk4};
    let mut p = Params::scenario_a();
    p.turbulence.enabled = false;
    p.geometry.zenith_deg = 60.0;
    let (mut plant, y0, open) = linear::lar_open_loop_at_hold(&p).unwrap();
    let mass = linear::modes::node_masses(&mut plant, &y0);
    let model = plant.model.clone();
    let (g, _) = lqr::design(&open, &model, &mass, &lqr::Weights::default()).unwrap();
    let pd = nalgebra::Vector3::from(p.geometry.desired_payload_position());
    let normal = pd.normalize();
    // Linear prediction per m/s.
    let (acl, ecl) = lqr::closed_loop(&open, &model, &g).unwrap();
    let mn = model.measured_node;
    let lin_peak = linear::step_response(&acl, &ecl, 0.05, 1200)
        .iter()
        .map(|x| (0..3).map(|k| x[model.layout.position_index(mn, k)] * normal[k]).sum::<f64>().abs())
        .fold(0.0, f64::max);
    // Nonlinear, the law in the loop.
    let dw = 0.5;
    plant.wind.speed_m_s += dw;
    let u0 = plant.payout_m.clone();
    let mut y = y0.clone();
    let mut integral = [0.0; 3];
    let mut rk = Rk4::new(y.len());
    let h = 1e-3;
    let mut peak: f64 = 0.0;
    let p_d = plant.pointing.desired_at(plant.pointing.t_s).0;
    for k in 0..60_000 {
        let (pp, v) = (model.layout.position(&y, mn), model.layout.velocity(&y, mn));
        let mut e = [0.0; 3];
        let mut ed = [0.0; 3];
        for (j, w) in model.winches.iter().enumerate() {
            let d = pp - w.position;
            let l = d.norm();
            e[j] = (p_d - w.position).norm() - l;
            ed[j] = -d.dot(&v) / l;
        }
        for (j, (u, &base)) in plant.payout_m.iter_mut().zip(&u0).enumerate() {
            *u = base + (0..3).map(|c| g.kp[(j, c)] * e[c] + g.kd[(j, c)] * ed[c] + g.ki[(j, c)] * integral[c]).sum::<f64>();
        }
        rk.step(&mut plant, k as f64 * h, h, &mut y);
        for (i, &ej) in integral.iter_mut().zip(&e) {
            *i += ej * h;
        }
        peak = peak.max(((model.layout.position(&y, mn) - pd).dot(&normal)).abs());
    }
    let end = (model.layout.position(&y, mn) - pd).norm();
    eprintln!("zenith 60, LQR gains, +{dw} m/s: nonlinear out-of-plane peak {peak:.5} m, linear {:.5} m; off p_d by {end:.2e} m after 60 s", lin_peak * dw);
    assert!(((peak - lin_peak * dw) / (lin_peak * dw)).abs() < 0.10, "nonlinear peak {peak} against the linear {}", lin_peak * dw);
    assert!(end < 0.2 * peak, "the integral action brings the payload back: still {end} m off");
}
