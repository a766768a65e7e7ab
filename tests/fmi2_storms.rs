//! Storms through the FMI 2.0 C API (issue 14): scenario A at 25 and 30
//! m/s with the ground contact on keeps every node near the ground's
//! surface, every tension non-negative, and logs a warning when a tether
//! goes slack and touches the ground (once per event); a run that falls
//! through the ground (contact off) ends in fmi2Discard saying why; bad
//! ground and rope parameters are fmi2Error naming the variable.
#![allow(unused_imports)]

mod fmi2_common;

use fmi2_common::*;
use tethered_aerostat::fmi2::types::*;

/// Scenario A at `wind` m/s (RK4 at 1 ms) for `seconds` in 0.1 s steps;
/// returns per step (status, lowest point, lowest tension, highest tension over the tethers).
fn storm(f: &Fmu, wind: f64, seconds: f64) -> Vec<(Fmi2Status, f64, f64, f64)> {
    f.init_with(&[("wind.speed", Val::R(wind))]);
    let h = 0.1;
    let mut out = Vec::new();
    let mut t = 0.0;
    while t < seconds - 1e-9 {
        let s = f.step(t, h);
        let tmin = (1..=3).map(|j| f.real(&format!("winch{j}.min_tension"))).fold(f64::INFINITY, f64::min);
        let tmax = (1..=3).map(|j| f.real(&format!("winch{j}.max_tension"))).fold(f64::NEG_INFINITY, f64::max);
        out.push((s, f.real("ground.lowest_point"), tmin, tmax));
        if s != Fmi2Status::Ok {
            break;
        }
        t += h;
    }
    out
}

fn warnings(f: &Fmu, needle: &str) -> usize {
    f.lines().iter().filter(|l| l.category == "logStatusWarning" && l.message.contains(needle)).count()
}

#[test]
fn a_25_m_s_storm_keeps_the_nodes_at_the_ground_and_warns_once() {
    let f = Fmu::new("storm25");
    let run = storm(&f, 25.0, 30.0);
    assert!(run.iter().all(|r| r.0 == Fmi2Status::Ok), "a 25 m/s storm with ground contact must run: {:?}", f.lines().last());
    let lowest = run.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
    let tmin = run.iter().map(|r| r.2).fold(f64::INFINITY, f64::min);
    println!("lowest point {lowest:.4} m, lowest tension {tmin:.1} N");
    assert!(lowest > -0.05 && lowest < 0.0, "lowest point {lowest} m: the sagging tether must lie on the ground, within 5 cm");
    assert!(tmin >= 0.0, "a negative tension {tmin} N");
    // Tether 1 (the payload blown toward its winch) sags onto the ground: a
    // warning at each event's start (it may lift off and touch again), not
    // at each of the 100 steps it spends there.
    let (slack, ground) = (warnings(&f, "tether 1 went slack"), warnings(&f, "tether 1 touches the ground"));
    println!("warnings: {slack} slack, {ground} ground");
    assert!(slack <= 5 && (1..=5).contains(&ground), "{slack} slack and {ground} ground warnings");
    assert_eq!(warnings(&f, "breaking load"), 0);
}

#[test]
fn a_30_m_s_storm_runs_or_says_why_and_warns() {
    let f = Fmu::new("storm30");
    let run = storm(&f, 30.0, 30.0);
    let last = run.last().unwrap();
    let lowest = run.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
    let tmax = run.iter().map(|r| r.3).fold(f64::NEG_INFINITY, f64::max);
    println!("status {:?}, lowest point {lowest:.4} m, highest tension {tmax:.4e} N", last.0);
    assert!(run.iter().all(|r| r.2 >= 0.0), "a negative tension");
    match last.0 {
        Fmi2Status::Ok => {}
        Fmi2Status::Discard => f.assert_logged(Fmi2Status::Discard, &["fmi2DoStep", "diverged"]),
        s => panic!("a storm step returned {s:?}: {:?}", f.lines()),
    }
    assert!(lowest > -0.05, "lowest point {lowest} m");
    assert!(warnings(&f, "touches the ground") >= 1, "no ground warning");
}

#[test]
fn falling_through_the_ground_is_a_discard_that_says_why() {
    // The ground contact off: the slack tether falls through z = 0.
    let f = Fmu::new("through");
    f.set1("ground.stiffness", Val::R(0.0));
    let run = storm(&f, 25.0, 40.0);
    let last = run.last().unwrap();
    assert_eq!(last.0, Fmi2Status::Discard, "falling through the ground must end in fmi2Discard: {:?}", f.lines().last());
    f.assert_logged(Fmi2Status::Discard, &["fmi2DoStep", "below the ground"]);
    // The outputs are those of the last good state, still above the limit.
    let (_, t_last) = f.last_successful_time();
    println!("discarded at t = {t_last} s, lowest point before {:.3} m", run[run.len() - 2].1);
    assert!(f.outputs().iter().all(|v| v.is_finite()));
}

#[test]
fn negative_ground_and_rope_parameters_are_errors_naming_them() {
    for name in ["ground.stiffness", "ground.damping_ratio", "ground.friction", "ground.slip_speed", "tether.breaking_load", "leash.breaking_load"] {
        let f = Fmu::new("bad");
        assert_eq!(f.set1(name, Val::R(-1.0)), Fmi2Status::Error, "{name} = -1 must be refused");
        f.assert_logged(Fmi2Status::Error, &[name]);
    }
}

/// Each winch's (peak speed, peak power, lowest tension) over each 0.1 s step of a storm at `wind` m/s.
fn winch_trace(f: &Fmu, wind: f64, seconds: f64) -> Vec<[[f64; 3]; 3]> {
    f.init_with(&[("wind.speed", Val::R(wind))]);
    let mut t = 0.0;
    let mut out = Vec::new();
    while t < seconds - 1e-9 {
        assert_eq!(f.step(t, 0.1), Fmi2Status::Ok);
        out.push(std::array::from_fn(|j| {
            let w = format!("winch{}", j + 1);
            [f.real(&format!("{w}.peak_speed")), f.real(&format!("{w}.peak_power")), f.real(&format!("{w}.min_tension"))]
        }));
        t += 0.1;
    }
    out
}

#[test]
fn winches_keep_their_speed_power_and_minimum_tension_in_a_storm() {
    let f = Fmu::new("limits");
    let trace = winch_trace(&f, 25.0, 30.0);
    let (v_max, p_max) = (f.real("winch.max_speed"), f.real("winch.max_power"));
    let fastest = trace.iter().flatten().map(|w| w[0].abs()).fold(0.0, f64::max);
    let strongest = trace.iter().flatten().map(|w| w[1].abs()).fold(0.0, f64::max);
    println!("fastest {fastest:.3} m/s (limit {v_max}), most power {strongest:.2} kW (limit {p_max})");
    assert!(fastest <= v_max * (1.0 + 1e-12), "a winch ran at {fastest} m/s");
    assert!(strongest <= p_max * (1.0 + 1e-9), "a winch took {strongest} kW");
    // The limits bind: without them the law runs a winch at up to 144 m/s in this storm.
    assert!(fastest > 0.5 * v_max, "the storm should drive a winch to its limit");
    let f = Fmu::new("unlimited");
    f.set1("winch.limits", Val::B(false));
    let free = winch_trace(&f, 25.0, 30.0).iter().flatten().map(|w| w[0].abs()).fold(0.0, f64::max);
    println!("without the limits: fastest {free:.1} m/s");
    assert!(free > 10.0 * v_max, "the unlimited law ran at most {free} m/s");
}

#[test]
fn within_the_limits_the_winch_law_is_the_papers_bit_for_bit() {
    // Scenario A never meets a limit: the offsets stay exactly zero, so the
    // run with the limits on is the run without them.
    use tethered_aerostat::{Params, Simulator, params::WinchDrive};
    let run = |winch: WinchDrive| {
        let mut p = Params::scenario_a();
        p.winch = winch;
        let mut sim = Simulator::new(p).unwrap();
        sim.advance_to(12.0).unwrap();
        let o = sim.outputs();
        (o.payload_m, o.winch_tension_n, o.tether_length_m)
    };
    assert_eq!(run(WinchDrive::default()), run(WinchDrive::off()));
}
