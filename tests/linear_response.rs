//! The linear model against the nonlinear simulation (issue 16,
//! validation): a small payout step on the full antenna at zenith 0 in
//! steady 10 m/s wind, simulated by the real Simulator from the trimmed
//! equilibrium; the response's dominant poles, fitted in this file by
//! Prony's method (least-squares linear prediction, its polynomial's roots
//! by the Durand–Kerner iteration, amplitudes by least squares), must sit on
//! the linearisation's eigenvalues: the dominant frequency and decay rate
//! within 5 % open loop, the closed loop's decay within 10 %.
//!
//! Steady wind, not still air: in still air the slow modes have only the
//! rope's internal damping (ζ ~ 1e-4: a decay far too slow to measure in a
//! minute), while the mean wind's drag damps them by ζ ~ 0.1–0.3.

use nalgebra::{Complex, DMatrix, DVector};
use tethered_aerostat::linear::{self, FdSteps, modes};
use tethered_aerostat::{Params, Simulator};

const DT: f64 = 0.25;
/// Poles of the fit: with 20 or more the dominant ones stop moving (8 and
/// 12 lump neighbouring modes together).
const ORDER: usize = 24;

/// Roots of z^p − c[p−1] z^{p−1} − … − c[0] by Durand–Kerner.
fn roots(c: &[f64]) -> Vec<Complex<f64>> {
    let p = c.len();
    let poly = |z: Complex<f64>| {
        let mut v = Complex::new(1.0, 0.0);
        for k in (0..p).rev() {
            v = v * z - c[k];
        }
        v
    };
    let mut r: Vec<Complex<f64>> = (0..p).map(|k| Complex::from_polar(0.95, 0.4 + 2.0 * std::f64::consts::PI * k as f64 / p as f64)).collect();
    for _ in 0..2000 {
        let mut moved = 0.0_f64;
        for i in 0..p {
            let mut d = Complex::new(1.0, 0.0);
            for j in 0..p {
                if j != i {
                    d *= r[i] - r[j];
                }
            }
            let step = poly(r[i]) / d;
            r[i] -= step;
            moved = moved.max(step.norm());
        }
        if moved < 1e-15 {
            break;
        }
    }
    r
}

/// Prony fit of `s` (samples every DT) with `p` poles: (λ [1/s], |amplitude|),
/// largest amplitude first.
fn prony(s: &[f64], p: usize) -> Vec<(Complex<f64>, f64)> {
    let n = s.len();
    let h = DMatrix::from_fn(n - p, p, |r, c| s[r + c]);
    let b = DVector::from_fn(n - p, |r, _| s[r + p]);
    let coef = h.svd(true, true).solve(&b, 1e-12).unwrap();
    let z = roots(coef.as_slice());
    // Amplitudes: s_k = Σ a_i z_i^k by complex least squares.
    let v = DMatrix::from_fn(n, p, |k, i| z[i].powi(k as i32));
    let sc = DVector::from_fn(n, |k, _| Complex::new(s[k], 0.0));
    let a = v.svd(true, true).solve(&sc, 1e-14).unwrap();
    let mut out: Vec<(Complex<f64>, f64)> = z.iter().zip(a.iter()).map(|(z, a)| (z.ln() / DT, a.norm())).collect();
    out.sort_by(|x, y| y.1.total_cmp(&x.1));
    out
}

/// The payload's vertical response to a 1 cm payout on every winch from the
/// trimmed state of `p`, sampled every DT from `skip` s to `t_end` s, and
/// the linearisation's eigenvalues.
fn step_response(p: &Params, skip: f64, t_end: f64) -> (Vec<f64>, Vec<Complex<f64>>) {
    step_response_of(p, 0.01, skip, t_end)
}

fn step_response_of(p: &Params, payout_m: f64, skip: f64, t_end: f64) -> (Vec<f64>, Vec<Complex<f64>>) {
    let (mut plant, y, _) = linear::lar_operating_point(p).unwrap();
    let st = FdSteps::for_model(&plant.model);
    let ss = linear::linearise(&mut plant, &y, &st).unwrap();
    let ev = modes::eigenvalues(&ss.a).unwrap();
    let mut sim = Simulator::new(p.clone()).unwrap();
    let mut s = sim.state().clone();
    s.y = y;
    sim.restore(&s).unwrap();
    for j in 0..3 {
        sim.set_payout(j, payout_m).unwrap();
    }
    let mut out = Vec::new();
    let steps = (t_end / DT).round() as usize;
    for k in 1..=steps {
        let t = k as f64 * DT;
        sim.advance_to(t).unwrap();
        if t >= skip {
            out.push(sim.outputs_with(false).payload_m.z - ss.z0[2]);
        }
    }
    (out, ev)
}

fn params(pid: bool) -> Params {
    let mut p = Params::scenario_a();
    p.turbulence.enabled = false;
    p.wind.onset_s = 0.0;
    p.controller.enabled = pid;
    p
}

/// The eigenvalue of `ev` nearest to `l`.
fn nearest(ev: &[Complex<f64>], l: Complex<f64>) -> Complex<f64> {
    *ev.iter().min_by(|a, b| (*a - l).norm().total_cmp(&(*b - l).norm())).unwrap()
}

#[test]
fn open_loop_step_rings_at_the_lowest_modes() {
    let (s, ev) = step_response(&params(false), 0.0, 60.0);
    let fit = prony(&s, ORDER);
    let osc: Vec<_> = fit.iter().filter(|(l, _)| l.im > 0.01).collect();
    let (l, _) = *osc[0];
    let e = nearest(&ev, l);
    eprintln!("dominant fitted pole {l}, nearest eigenvalue {e}");
    assert!(((l.im - e.im) / e.im).abs() < 0.05, "dominant frequency {} rad/s against the eigenvalue's {}", l.im, e.im);
    assert!(((l.re - e.re) / e.re).abs() < 0.05, "dominant decay rate {} 1/s against the eigenvalue's {}", -l.re, -e.re);
    // And it is one of the lowest modes (below 0.1 Hz).
    assert!(e.im < 0.2 * std::f64::consts::TAU, "the dominant mode {e} is not among the lowest");
}

#[test]
fn closed_loop_eigenvalues_predict_the_decay() {
    let (s, ev) = step_response(&params(true), 0.0, 60.0);
    let fit = prony(&s, ORDER);
    let osc: Vec<_> = fit.iter().filter(|(l, _)| l.im > 0.01).collect();
    let (l, _) = *osc[0];
    let e = nearest(&ev, l);
    eprintln!("dominant fitted pole {l}, nearest eigenvalue {e}");
    assert!(((l.re - e.re) / e.re).abs() < 0.10, "closed-loop decay rate {} 1/s against the eigenvalue's {}", -l.re, -e.re);
    assert!(((l.im - e.im) / e.im).abs() < 0.05, "closed-loop frequency {} rad/s against the eigenvalue's {}", l.im, e.im);
    // The closed loop's vertical ring is scenario A's ~4 s oscillation.
    let period = std::f64::consts::TAU / e.im;
    assert!((3.5..4.5).contains(&period), "the closed loop's dominant vertical mode has a period of {period} s");
}


/// At zenith 60° the scenario-A gains (k_p 5, k_i 5, k_d 2) make the
/// closed loop unstable in steady 10 m/s wind: the linear model has one
/// growing mode, and a millimetre payout step grows at its rate in the
/// nonlinear simulation (within 10 %).
#[test]
fn zenith_60_with_the_scenario_a_gains_grows_at_the_predicted_rate() {
    let mut p = params(true);
    p.geometry.zenith_deg = 60.0;
    let (s, ev) = step_response_of(&p, 1e-3, 0.0, 60.0);
    let growing: Vec<&Complex<f64>> = ev.iter().filter(|l| l.re > 1e-4 && l.im >= 0.0).collect();
    assert_eq!(growing.len(), 1, "one growing mode expected: {growing:?}");
    let fit = prony(&s, ORDER);
    let (l, _) = *fit.iter().filter(|(l, _)| l.re > 0.0 && l.im > 0.01).max_by(|a, b| a.1.total_cmp(&b.1)).expect("a growing oscillation in the simulation");
    let e = *growing[0];
    eprintln!("growing: fitted pole {l}, eigenvalue {e}");
    assert!(((l.re - e.re) / e.re).abs() < 0.10, "simulated growth rate {} 1/s against the eigenvalue's {}", l.re, e.re);
    assert!(((l.im - e.im) / e.im).abs() < 0.05, "simulated frequency {} rad/s against the eigenvalue's {}", l.im, e.im);
}
