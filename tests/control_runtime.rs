//! The runtime controllers of `controller.type` (issue 16 part 3, issue 15
//! part 4): the gains the simulator runs with are the schedule's, linearly
//! interpolated between designs made at the nodes; the scheduled PID keeps
//! its stated damping; the LQR's closed loop on the nonlinear plant decays
//! as the eigenvalues of the linear closed loop predict (built here from
//! the open-loop model and the gains, independently of the runtime law).

use nalgebra::DMatrix;
use tethered_aerostat::control::MatrixGains;
use tethered_aerostat::linear::{self, lqr, modes, schedule};
use tethered_aerostat::params::{ControllerType, Params};
use tethered_aerostat::{lar, Simulator};

fn params(kind: ControllerType, zenith_deg: f64) -> Params {
    let mut p = Params::scenario_a();
    p.geometry.zenith_deg = zenith_deg;
    p.control.kind = kind;
    p
}

fn assert_close(a: &MatrixGains, b: &MatrixGains, what: &str) {
    assert_eq!(a.n, b.n);
    for (name, x, y) in [("kp", &a.kp, &b.kp), ("ki", &a.ki, &b.ki), ("kd", &a.kd, &b.kd)] {
        for (i, (x, y)) in x.iter().zip(y).enumerate() {
            assert!((x - y).abs() <= 1e-12 * y.abs().max(1.0), "{what}: {name}[{i}] = {x}, expected {y}");
        }
    }
}

/// The simulator's gains at zenith 37.5° are the mean of the designs at
/// 35° and 40°, made separately here; at a node they are its design.
#[test]
fn scheduled_gains_at_a_zenith_equal_the_interpolated_table() {
    for kind in [ControllerType::Lqr, ControllerType::ScheduledPid] {
        let base = params(kind, 0.0);
        let (g35, g40) = (schedule::design_at(&base, kind, 35.0).unwrap(), schedule::design_at(&base, kind, 40.0).unwrap());
        let mix = |a: &[f64], b: &[f64], s: f64| a.iter().zip(b).map(|(a, b)| a + s * (b - a)).collect::<Vec<_>>();
        for (z, s) in [(37.5, 0.5), (36.0, 0.2)] {
            let sim = Simulator::new(params(kind, z)).unwrap();
            let expected = MatrixGains { n: 3, kp: mix(&g35.kp, &g40.kp, s), ki: mix(&g35.ki, &g40.ki, s), kd: mix(&g35.kd, &g40.kd, s) };
            assert_close(sim.model().winch_gains.as_ref().expect("matrix gains"), &expected, &format!("{} at {z}°", kind.label()));
        }
        let sim = Simulator::new(params(kind, 40.0)).unwrap();
        assert_close(sim.model().winch_gains.as_ref().unwrap(), &g40, &format!("{} at the node 40°", kind.label()));
        // The design differs between the nodes (a schedule, not a constant).
        assert!(g35.kd.iter().zip(&g40.kd).any(|(a, b)| (a - b).abs() > 1e-3 * b.abs()), "{}: the gains do not change with zenith", kind.label());
    }
    // The paper's PID has no matrix gains: its tunable gains act.
    assert!(Simulator::new(params(ControllerType::Pid, 37.5)).unwrap().model().winch_gains.is_none());
}

/// The scheduled PID's k_d is the smallest that gives the payload's
/// reduced closed loop the stated damping ratio: at it the least damping
/// ratio is the target, 2 % less k_d falls short, and at 60° the paper's
/// k_d = 2 s leaves that loop unstable.
#[test]
fn the_scheduled_pid_keeps_the_stated_heave_damping() {
    for (z, zeta) in [(0.0, 0.2), (0.0, 0.25), (30.0, 0.2), (60.0, 0.2)] {
        let mut p = params(ControllerType::ScheduledPid, z);
        p.control.heave_damping_ratio = zeta;
        let g = schedule::design_at(&p, ControllerType::ScheduledPid, z).unwrap();
        let (kp, ki, kd) = (g.kp[0], g.ki[0], g.kd[0]);
        assert_eq!((kp, ki), (schedule::SCHEDULED_KP, schedule::SCHEDULED_KI));
        assert!(g.kd.iter().enumerate().all(|(i, &v)| if i % 4 == 0 { v == kd } else { v == 0.0 }), "independent loops expected: {:?}", g.kd);
        let (mut plant, y, open) = linear::lar_open_loop_at_hold(&schedule::design_params(&p, z)).unwrap();
        let mass = modes::node_masses(&mut plant, &y);
        let [m, c, k, b] = lqr::payload_model(&open, &plant.model, &mass).unwrap();
        let d = lqr::distance_jacobian(&plant.model, &open.y0);
        // The reduced closed loop, written out here: states (x, v, ∫x), e = −D x.
        let least = |kd: f64| {
            let minv = m.clone().try_inverse().unwrap();
            let bd = &b * &d;
            let mut a = DMatrix::zeros(9, 9);
            for i in 0..3 {
                a[(i, 3 + i)] = 1.0;
                a[(6 + i, i)] = 1.0;
            }
            a.view_mut((3, 0), (3, 3)).copy_from(&(-&minv * (&k + &bd * kp)));
            a.view_mut((3, 3), (3, 3)).copy_from(&(-&minv * (&c + &bd * kd)));
            a.view_mut((3, 6), (3, 3)).copy_from(&(-&minv * (&bd * ki)));
            let ev = a.complex_eigenvalues();
            ev.iter().map(|l| -l.re / l.norm()).fold(f64::INFINITY, f64::min)
        };
        eprintln!("zenith {z}, zeta {zeta}: k_d = {kd:.4} s, least damping {:.5}; at 0.98 k_d {:.5}; paper's k_d 2 s {:.4}", least(kd), least(0.98 * kd), least(2.0));
        assert!((least(kd) - zeta).abs() < 2e-3, "least damping ratio {} at k_d = {kd}, target {zeta}", least(kd));
        assert!(least(0.98 * kd) < zeta);
        if z == 60.0 {
            assert!(least(2.0) < 0.0, "the paper's gains should leave the reduced loop unstable at 60°");
        }
    }
    // A damping the law cannot reach is a clear error, never NaN gains, and
    // the simulator refuses to build.
    let mut p = params(ControllerType::ScheduledPid, 0.0);
    p.control.heave_damping_ratio = 0.5;
    let e = Simulator::new(p).unwrap_err();
    assert!(e.contains("controller.type") && e.contains("damping ratio of 0.5"), "{e}");
}


/// The runtime LQR (controller.type = 2, winch limits on) at zenith 60° in
/// steady 10 m/s wind, from its trimmed equilibrium, after a 1 cm payout
/// step on every winch: the payload's response is the linear closed loop's
/// (made from the open-loop linearisation and the gains by
/// [`lqr::closed_loop`], its response by the matrix exponential) within
/// 10 % of its peak at every sample over 60 s, and it decays as fast: the
/// time after which it stays under 10 % of its peak agrees within 10 %.
#[test]
fn the_runtime_lqr_decays_as_the_linear_closed_loop_predicts() {
    let mut p = params(ControllerType::Lqr, 60.0);
    p.turbulence.enabled = false;
    p.wind.onset_s = 0.0;
    let gains = schedule::winch_gains(&p).unwrap().unwrap();
    // The prediction: open loop at the held point, closed with the gains.
    let (_, _, open) = linear::lar_open_loop_at_hold(&p).unwrap();
    let model = lar::build(&p).unwrap().plant.model;
    let n = gains.n;
    let to = |v: &[f64]| DMatrix::from_row_slice(n, n, v);
    let wg = lqr::WinchGains { kp: to(&gains.kp), ki: to(&gains.ki), kd: to(&gains.kd) };
    let (acl, _) = lqr::closed_loop(&open, &model, &wg).unwrap();
    let ev = modes::eigenvalues(&acl).unwrap();
    assert!(ev.iter().all(|l| l.re < 0.0), "the linear closed loop is unstable");
    let (nx, step_m) = (acl.nrows(), 0.01);
    // A payout adds to the correction: the open loop's B, nothing on the integrals.
    let mut b = DMatrix::zeros(nx, 1);
    for j in 0..n {
        for r in 0..open.b.nrows() {
            b[(r, 0)] += open.b[(r, j)] * step_m;
        }
    }
    let (dt, samples) = (0.1, 600);
    let predicted: Vec<f64> = linear::step_response(&acl, &b, dt, samples).iter().map(|x| (0..open.b.nrows()).map(|c| open.c[(2, c)] * x[c]).sum()).collect();
    // The simulation: the runtime law's trimmed equilibrium.
    let antenna = lar::build(&p).unwrap();
    let mut plant = antenna.plant;
    plant.model.winch_gains = Some(gains);
    let mut y = antenna.y0;
    linear::trim(&mut plant, &mut y, &linear::TrimOptions::default()).unwrap();
    let z0 = model.layout.position(&y, lar::PAYLOAD).z;
    assert!((z0 - p.geometry.desired_payload_position()[2]).abs() < 1e-6, "the trimmed payload is not at p_d");
    let mut sim = Simulator::new(p.clone()).unwrap();
    let mut s = sim.state().clone();
    s.y.copy_from_slice(&y);
    sim.restore(&s).unwrap();
    for j in 0..n {
        sim.set_payout(j, step_m).unwrap();
    }
    let simulated: Vec<f64> = (1..=samples)
        .map(|k| {
            sim.advance_to(k as f64 * dt).unwrap();
            sim.outputs_with(false).payload_m.z - z0
        })
        .collect();
    let peak = predicted.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = simulated.iter().zip(&predicted).map(|(s, l)| (s - l).abs()).fold(0.0, f64::max);
    let settle = |r: &[f64]| dt * (r.iter().rposition(|v| v.abs() > 0.1 * peak).unwrap_or(0) + 1) as f64;
    let (ts, tl) = (settle(&simulated), settle(&predicted));
    eprintln!("peak {peak:.4e} m, worst difference {worst:.3e} m; under 10 % of the peak after {ts:.1} s simulated, {tl:.1} s predicted");
    assert!(peak > 2e-4, "the step should move the payload");
    assert!(worst < 0.10 * peak, "the simulated response departs from the linear closed loop's by {worst:.3e} m (peak {peak:.3e} m)");
    assert!((ts - tl).abs() <= 0.10 * tl, "settling {ts} s simulated against {tl} s predicted");
}

/// The matrix law with the paper's gains on the diagonal is the paper's
/// PID, winch limits and anti-windup included: scenario A's gains at zenith
/// 60° with gusts drive the drums into a 20 kW limit, and the two runs
/// agree to rounding over 20 s.
#[test]
fn diagonal_matrix_gains_are_the_papers_pid_through_the_limits() {
    let mut p = params(ControllerType::Pid, 60.0);
    p.wind.onset_s = 1.0;
    p.winch.max_power_kw = 20.0;
    let c = p.controller.clone();
    let mut a = Simulator::new(p.clone()).unwrap();
    let mut b = Simulator::with_winch_gains(p, Some(MatrixGains::diagonal(3, c.kp, c.ki, c.kd))).unwrap();
    let (mut worst, mut peak_power) = (0.0f64, 0.0f64);
    for k in 1..=2000 {
        let t = k as f64 * 0.01;
        a.advance_to(t).unwrap();
        b.advance_to(t).unwrap();
        let (oa, ob) = (a.outputs_with(false), b.outputs_with(false));
        worst = worst.max((oa.payload_m - ob.payload_m).norm());
        peak_power = oa.winch_peak_power_kw.iter().copied().fold(peak_power, f64::max);
    }
    eprintln!("largest payload difference {worst:.3e} m; peak power {peak_power:.2} kW");
    assert!(peak_power >= 0.999 * 20.0, "the power limit should have held a drum (peak {peak_power} kW)");
    assert!(worst < 1e-6, "the diagonal matrix law departs from the PID by {worst:.3e} m");
    assert!(Simulator::with_winch_gains(params(ControllerType::Pid, 0.0), Some(MatrixGains::diagonal(3, f64::NAN, 1.0, 1.0))).is_err());
}
