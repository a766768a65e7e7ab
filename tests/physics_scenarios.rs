//! End-to-end validation through the `Simulator` (issue 2, tests 7, 8, 9):
//! still-air quietness of the initial equilibrium, the paper's scenarios A
//! and B against its reported results, and mesh integrity under large payouts.

use nalgebra::Vector3;
use std::sync::OnceLock;
use tethered_aerostat::{Params, Simulator};

/// Output sampling interval of the scenario runs [s].
const SAMPLE_S: f64 = 0.01;

/// What a run shows.
#[derive(Debug, Clone, Copy)]
struct Trace {
    /// Peak in-plane focal-plane error after the wind onset [m], and when.
    peak_in_plane_m: f64,
    peak_time_s: f64,
    /// Peak |out-of-plane error| after the onset [m].
    peak_out_of_plane_m: f64,
    /// Peak in-plane error over the last 10 s [m].
    late_peak_m: f64,
    /// Range of the winch-end tensions over the run [N].
    min_winch_tension_n: f64,
    max_winch_tension_n: f64,
}

fn run(mut params: Params, controlled: bool, t_end: f64) -> Trace {
    params.controller.enabled = controlled;
    let onset = params.wind.onset_s;
    let mut sim = Simulator::new(params).expect("simulator builds");
    let mut tr = Trace {
        peak_in_plane_m: 0.0,
        peak_time_s: 0.0,
        peak_out_of_plane_m: 0.0,
        late_peak_m: 0.0,
        min_winch_tension_n: f64::INFINITY,
        max_winch_tension_n: 0.0,
    };
    let steps = (t_end / SAMPLE_S).round() as usize;
    for k in 1..=steps {
        let t = k as f64 * SAMPLE_S;
        sim.advance_to(t).unwrap_or_else(|e| panic!("run stopped at t = {t} s: {e}"));
        let o = sim.outputs();
        assert!(o.payload_m.iter().all(|v| v.is_finite()) && o.focal_plane_error_m.is_finite());
        if t > onset {
            if o.focal_plane_error_m > tr.peak_in_plane_m {
                tr.peak_in_plane_m = o.focal_plane_error_m;
                tr.peak_time_s = t;
            }
            tr.peak_out_of_plane_m = tr.peak_out_of_plane_m.max(o.out_of_plane_error_m.abs());
        }
        if t > t_end - 10.0 {
            tr.late_peak_m = tr.late_peak_m.max(o.focal_plane_error_m);
        }
        for &w in &o.winch_tension_n {
            tr.min_winch_tension_n = tr.min_winch_tension_n.min(w);
            tr.max_winch_tension_n = tr.max_winch_tension_n.max(w);
        }
    }
    tr
}

fn report(name: &str, tr: &Trace) {
    println!(
        "{name}: peak in-plane {:.4} m at t = {:.2} s, peak out-of-plane {:.4} m, last-10-s in-plane peak {:.4} m, winch tension {:.0}..{:.0} N",
        tr.peak_in_plane_m, tr.peak_time_s, tr.peak_out_of_plane_m, tr.late_peak_m, tr.min_winch_tension_n, tr.max_winch_tension_n
    );
}

/// Scenario A, uncontrolled and controlled, run once and shared by the tests.
fn scenario_a() -> &'static (Trace, Trace) {
    static A: OnceLock<(Trace, Trace)> = OnceLock::new();
    A.get_or_init(|| (run(Params::scenario_a(), false, 60.0), run(Params::scenario_a(), true, 60.0)))
}

#[test]
fn still_air_equilibrium_is_quiet_at_zenith_0_and_60() {
    // The initial state is a static equilibrium of the dynamic model: in calm
    // air nothing may move (< 1 mm in 10 s), with or without the controller.
    for zenith in [0.0, 60.0] {
        for controlled in [false, true] {
            let mut p = Params::default();
            p.geometry.zenith_deg = zenith;
            p.wind.speed_m_s = 0.0;
            p.controller.enabled = controlled;
            let mut sim = Simulator::new(p).expect("simulator builds");
            let p_d = sim.desired_payload();
            let aerostat0 = sim.outputs().aerostat_m;
            let (mut worst, mut worst_aerostat) = (0.0f64, 0.0f64);
            for k in 1..=1000 {
                sim.advance_to(k as f64 * 0.01).expect("advance");
                let o = sim.outputs();
                worst = worst.max((o.payload_m - p_d).norm());
                worst_aerostat = worst_aerostat.max((o.aerostat_m - aerostat0).norm());
            }
            println!("zenith {zenith} deg, controller {controlled}: payload moved {worst:.2e} m, aerostat {worst_aerostat:.2e} m in 10 s");
            assert!(worst < 1e-3, "payload moved {worst} m at zenith {zenith}");
            assert!(worst_aerostat < 1e-3, "aerostat moved {worst_aerostat} m at zenith {zenith}");
        }
    }
}

#[test]
fn long_scenario_a_focal_plane_error_is_of_the_papers_order_and_pid_keeps_it_under_5_cm() {
    let (free, pid) = scenario_a();
    report("scenario A, uncontrolled", free);
    report("scenario A, PID (kd 2 s, kp 5, ki 5 1/s)", pid);
    // Paper: uncontrolled peak near 1.5 m; with PID under 5 cm.
    assert!((0.5..3.0).contains(&free.peak_in_plane_m), "uncontrolled peak {} m", free.peak_in_plane_m);
    assert!(pid.peak_in_plane_m < 0.05, "controlled peak {} m", pid.peak_in_plane_m);
    // The paper's tethers never go slack: the lift is large next to the weight aloft.
    assert!(free.min_winch_tension_n > 0.0 && pid.min_winch_tension_n > 0.0);
}

#[test]
fn long_scenario_b_is_stable_and_the_pid_helps_less_than_in_a() {
    let free = run(Params::scenario_b(), false, 60.0);
    let pid = run(Params::scenario_b(), true, 60.0);
    report("scenario B, uncontrolled", &free);
    report("scenario B, PID (kd 4 s, kp 1, ki 1 1/s)", &pid);
    // Stable and bounded: the runs finish (a divergence stops `run`), and the
    // payload stays within metres of p_d, in plane and out of it.
    for tr in [&free, &pid] {
        assert!(tr.peak_in_plane_m < 3.0 && tr.peak_out_of_plane_m < 3.0, "{tr:?}");
        assert!(tr.min_winch_tension_n > 0.0, "a tether went slack: {tr:?}");
        assert!(tr.max_winch_tension_n < 1e5, "{tr:?}");
    }
    // The wind moves the payload by a visible amount at 60° too.
    assert!(free.peak_in_plane_m > 0.1 || free.peak_out_of_plane_m > 0.1, "{free:?}");
    // Paper: the controller "reduces the motion of the system, but not as
    // significantly as in the first test case".
    assert!(pid.peak_in_plane_m < free.peak_in_plane_m, "PID does not reduce the in-plane peak in B");
    assert!(pid.peak_out_of_plane_m < free.peak_out_of_plane_m, "PID does not reduce the out-of-plane peak in B");
    let (a_free, a_pid) = scenario_a();
    let (gain_a, gain_b) = (a_free.peak_in_plane_m / a_pid.peak_in_plane_m, free.peak_in_plane_m / pid.peak_in_plane_m);
    println!("peak reduction by the PID: scenario A x{gain_a:.1}, scenario B x{gain_b:.1}");
    assert!(gain_b < gain_a, "the PID should help less in B than in A");
}

#[test]
fn long_large_payout_does_not_break_the_mesh() {
    // ±30 m on winch 1, as a 10 s ramp (3 m/s) and as a step. The length change
    // is spread over all elements by design (3 m each, 2.3 %), so no element can
    // be driven toward zero length. Controller off, so the payload really moves.
    for (payout, ramp_s) in [(30.0, 10.0), (-30.0, 10.0), (30.0, 0.0), (-30.0, 0.0)] {
        let mut p = Params::default();
        p.wind.speed_m_s = 0.0;
        p.controller.enabled = false;
        let n_t = p.geometry.tether_elements;
        let mut sim = Simulator::new(p).expect("simulator builds");
        let base = sim.outputs().tether_length_m[0];
        let p_d = sim.desired_payload();
        let (mut min_ratio, mut max_ratio, mut max_tension) = (f64::INFINITY, 0.0f64, 0.0f64);
        let mut moved = 0.0f64;
        for k in 1..=4000 {
            let t = k as f64 * 0.01;
            let frac = if ramp_s > 0.0 { (t / ramp_s).min(1.0) } else { 1.0 };
            sim.set_payout(0, payout * frac).expect("payout accepted");
            sim.advance_to(t).unwrap_or_else(|e| panic!("payout {payout} m: stopped at {t} s: {e}"));
            let o = sim.outputs();
            assert!(o.payload_m.iter().all(|v| v.is_finite()));
            moved = moved.max((o.payload_m - p_d).norm());
            max_tension = o.winch_tension_n.iter().fold(max_tension, |m, &w| m.max(w));
            let pos: Vec<Vector3<f64>> = sim.node_positions();
            for (c, &length) in sim.model().cables.iter().zip(sim.cable_lengths_m()) {
                for e in 0..c.elements() {
                    let l = (pos[c.nodes[e + 1]] - pos[c.nodes[e]]).norm();
                    let r = l / c.element_length_m(e, length);
                    assert!(l > 0.0 && r.is_finite());
                    min_ratio = min_ratio.min(r);
                    max_ratio = max_ratio.max(r);
                }
            }
        }
        // The payout went where it was asked, shared equally by the elements.
        let (tether, length) = (&sim.model().cables[0], sim.cable_lengths_m()[0]);
        assert!((length - (base + payout)).abs() < 1e-9, "tether 1 length {length}");
        for e in 0..n_t {
            assert!((tether.element_length_m(e, length) - (base + payout) / n_t as f64).abs() < 1e-9);
        }
        println!(
            "payout {payout:+} m ({}): element length / unstretched in [{min_ratio:.4}, {max_ratio:.4}], payload moved up to {moved:.1} m, max winch tension {max_tension:.0} N",
            if ramp_s > 0.0 { format!("{ramp_s} s ramp") } else { "step".to_string() }
        );
        // The payload must follow the payout: tens of metres, not centimetres.
        assert!(moved > 10.0, "payload moved only {moved} m");
        if ramp_s > 0.0 {
            // A 3 m/s ramp is slow next to the tethers' dynamics: the lift keeps
            // every element taut, so each stays stretched by its tension.
            assert!(min_ratio > 1.0, "an element went slack during a ramp: {min_ratio}");
        } else {
            // A step slackens tether 1 (or jerks it); no element folds.
            assert!(min_ratio > 0.5, "an element collapsed to {min_ratio} of its length");
        }
        assert!(max_ratio < 1.05, "an element stretched by {max_ratio}");
    }
}
