//! The adaptive schemes (solver.method = 1, ROS2, 2, RK4(3), and 3, BS3(2))
//! against the paper's RK4 at 1 ms: same physics, payload within 1 mm over
//! scenario A; and their parameter checks.

use tethered_aerostat::params::{Method, Params};
use tethered_aerostat::Simulator;

/// Payload positions every 0.1 s over `t_end` s.
fn payload_track(p: Params, t_end: f64) -> Vec<[f64; 3]> {
    let mut sim = Simulator::new(p).expect("builds");
    (1..=(t_end * 10.0).round() as usize)
        .map(|k| {
            sim.advance_to(k as f64 * 0.1).expect("runs");
            let o = sim.outputs();
            [o.payload_m.x, o.payload_m.y, o.payload_m.z]
        })
        .collect()
}

fn max_gap(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter().zip(b).map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()).fold(0.0, f64::max)
}

#[test]
fn long_ros2_keeps_the_payload_within_a_millimetre_of_rk4_over_scenario_a() {
    for turbulence in [true, false] {
        let mut p = Params::scenario_a();
        p.turbulence.enabled = turbulence;
        let reference = payload_track(p.clone(), 60.0);
        for method in [Method::Ros2, Method::Rk43, Method::Bs32] {
            p.solver.method = method;
            let track = payload_track(p.clone(), 60.0);
            let gap = max_gap(&track, &reference);
            assert!(gap < 1e-3, "{method:?}, turbulence {turbulence}: payload {gap:e} m from RK4");
            if method == Method::Rk43 {
                // Regression (review): renewed ahead of the pieces' ends, the
                // gusts took their references where the nodes were at the
                // step's start and shortened the pieces by the lead, so RK4(3)'s
                // forcing drifted from RK4's: 2.6e-5 m (8.8e-6 m with the
                // shortening alone undone). With the references predicted to
                // the pieces' start, 2.7e-6 m (1.5e-7 m when the ends were
                // step boundaries); 5.3e-7 m without turbulence.
                let bound = if turbulence { 5e-6 } else { 1e-6 };
                assert!(gap < bound, "RK4(3), turbulence {turbulence}: payload {gap:e} m from RK4");
            }
            if method == Method::Bs32 {
                // Third order at its stability limit (~13 ms): 2.8e-6 m, 1.3e-6 m
                // in still air, measured; regression bounds under 2x those (all
                // four schemes' references to RK4 are measurements, not a closed form).
                let bound = if turbulence { 5e-6 } else { 2.5e-6 };
                assert!(gap < bound, "BS3(2), turbulence {turbulence}: payload {gap:e} m from RK4");
            }
        }
        // And it did move: the comparison is not between two resting payloads.
        let swing = reference.iter().map(|r| r[0].abs()).fold(0.0, f64::max);
        assert!(swing > 1e-2, "the payload barely moved ({swing} m)");
    }
}

#[test]
fn ros2_steps_over_the_axial_stiffness() {
    // 80 elements per tether: a 16 m element rings at ~560 rad/s, so explicit
    // RK4 would need steps under ~5 ms; the adaptive scheme takes steps set by
    // accuracy (here without turbulence, whose high frequencies ask for more).
    let mut p = Params::scenario_a();
    p.turbulence.enabled = false;
    p.geometry.tether_elements = 80;
    p.solver.method = Method::Ros2;
    let mut sim = Simulator::new(p).expect("builds");
    sim.advance_to(20.0).expect("runs");
    let s = sim.solver_stats();
    assert!(s.steps < 20 * 100, "{s:?}: mean step {} ms", 20e3 / s.steps as f64);
}

#[test]
fn unknown_method_codes_and_bad_tolerances_are_rejected() {
    use tethered_aerostat::fmu::variables::{method_code, method_from_code};
    assert!(method_from_code(7).unwrap_err().contains("unknown scheme 7"));
    let mut p = Params::default();
    p.solver.tolerance = 0.0;
    assert_eq!(p.validate().unwrap_err().name, "solver.tolerance");
    assert_eq!(method_from_code(1), Ok(Method::Ros2));
    assert_eq!(method_code(Method::Ros2), 1);
    assert_eq!(method_code(Method::Rk4), 0);
    assert_eq!(method_from_code(2), Ok(Method::Rk43));
    assert_eq!(method_from_code(3), Ok(Method::Bs32));
    assert!(method_from_code(4).is_err());
}

#[test]
fn adaptive_schemes_roll_back_and_restep_bit_for_bit() {
    for method in [Method::Ros2, Method::Rk43, Method::Bs32] {
        let mut p = Params::scenario_a();
        p.solver.method = method;
        let mut sim = Simulator::new(p).expect("builds");
        sim.advance_to(6.0).expect("runs");
        let saved = sim.state().clone();
        sim.advance_to(6.5).expect("runs");
        let first = sim.state().y.clone();
        sim.restore(&saved).expect("restores");
        sim.advance_to(6.5).expect("runs");
        assert!(first.iter().zip(&sim.state().y).all(|(a, b)| a.to_bits() == b.to_bits()), "{method:?}");
    }
}

/// Regression: RK4(3)'s plain step control overshot the stability limit of
/// the leash mode and had one step in five rejected over scenario A (and
/// restarted from 50 ms at every advance); PI control with the step kept in
/// the state holds it just below the limit.
#[test]
fn regression_rk43_is_rarely_rejected_at_its_stability_limit() {
    let s = work_over_20s_at_a_tenth(Method::Rk43);
    assert!(s.rejected * 20 < s.steps, "{s:?}");
    // The steps are the stability limit's (~20 ms: 1016 steps in 20 s), not
    // the accuracy's.
    assert!(s.steps < 1300, "{s:?}");
}

/// BS3(2) at a 0.1 s communication step: its steps are its stability
/// limit's on the leash mode (|hω| ≤ √3 with ω = 127.6 1/s, the linear
/// model's fastest mode: 13.6 ms, so at least ~1470 steps in 20 s), not the
/// accuracy's, and the PI law holds them just under it (under 2000).
#[test]
fn bs32_steps_at_its_stability_limit_and_is_rarely_rejected() {
    let s = work_over_20s_at_a_tenth(Method::Bs32);
    assert!(s.rejected * 10 < s.steps, "{s:?}");
    assert!(s.steps > 1400 && s.steps < 2000, "{s:?}");
    assert_eq!(s.evaluations, 3 * (s.steps + s.rejected) + 2, "{s:?}");
}

/// The work of 20 s of scenario A on `method`, advancing every 0.1 s.
fn work_over_20s_at_a_tenth(method: Method) -> tethered_aerostat::integrate::StepStats {
    let mut p = Params::scenario_a();
    p.solver.method = method;
    let mut sim = Simulator::new(p).expect("builds");
    for k in 1..=200 {
        sim.advance_to(k as f64 * 0.1).expect("runs");
    }
    sim.solver_stats()
}

/// Regression: the ends of the gust pieces (every 30 ms) were step
/// boundaries, so RK4(3), whose stability limit on this mesh is ~20 ms, took
/// two steps per piece in the wind: a third more than in the same wind
/// without turbulence. Steps now go across the ends (the pieces are C¹
/// there), renewed before the step that crosses.
#[test]
fn regression_rk43_steps_go_across_the_ends_of_the_gust_pieces() {
    let steps_in_the_wind = |turbulence: bool| {
        let mut p = Params::scenario_a();
        p.solver.method = Method::Rk43;
        p.turbulence.enabled = turbulence;
        let mut sim = Simulator::new(p).expect("builds");
        sim.advance_to(6.0).expect("runs"); // past the onset at 5 s
        let before = sim.solver_stats().steps;
        for k in 61..=260 {
            sim.advance_to(k as f64 * 0.1).expect("runs");
        }
        sim.solver_stats().steps - before
    };
    let (gusty, steady) = (steps_in_the_wind(true), steps_in_the_wind(false));
    // 20 s of 30 ms pieces: 667 ends, which alone would force 1333 steps.
    assert!(gusty < 1333, "{gusty} steps in 20 s of gusts");
    assert!(gusty * 100 < steady * 110, "{gusty} steps with gusts, {steady} without");
}

/// Regression (review): an adaptive scheme integrates a whole advance in one
/// call, renewing the gust pieces ahead as it goes; on a divergence the state
/// went back to the advance's start while the pieces stayed up to a second
/// ahead, so the simulator's own state was refused by `restore`, and going
/// on would have evaluated the gusts' cubics far outside their pieces. The
/// state is now the last accepted step's, with pieces that cover it.
#[test]
fn regression_an_adaptive_divergence_leaves_a_state_that_restores() {
    for method in [Method::Ros2, Method::Rk43, Method::Bs32] {
        // A gain that lets the run go on for a while before it runs away, so
        // that the pieces have been renewed ahead within the failing advance.
        let (mut sim, t, last) = diverge(method, -10.0);
        assert!(last > t && last < t + 0.5 && sim.time() == last, "{method:?}: last good {last} in ({t}, {}), time {}", t + 0.5, sim.time());
        let own = sim.state().clone();
        sim.restore(&own).unwrap_or_else(|e| panic!("{method:?}: its own state after the divergence is refused: {e}"));
    }
}

/// Scenario A to 6 s, then derivative gain `kd` and advances of 0.5 s until
/// one diverges: the simulator, that advance's start and its last good time.
fn diverge(method: Method, kd: f64) -> (Simulator, f64, f64) {
    let mut p = Params::scenario_a();
    p.solver.method = method;
    // Unlimited winches: their rate limits would hold the run-away back.
    p.winch = tethered_aerostat::params::WinchDrive::off();
    let mut sim = Simulator::new(p).expect("builds");
    sim.advance_to(6.0).expect("runs");
    let mut c = sim.params().controller.clone();
    c.kd = kd;
    sim.set_controller(c).expect("a finite gain");
    let mut t = 6.0;
    loop {
        assert!(t < 60.0, "{method:?}: no divergence");
        match sim.advance_to(t + 0.5) {
            Ok(()) => t += 0.5,
            Err(tethered_aerostat::sim::SimError::Diverged { last_good_s }) => return (sim, t, last_good_s),
            Err(e) => panic!("{method:?}: {e}"),
        }
    }
}

/// Regressions (review): under a strongly destabilising gain ROS2 took 9
/// million ever shorter steps over 1.5 s of the run-away before the steps had
/// a floor of 1 µs; and the state then kept the failed step, under that
/// floor, so every advance from it failed at once. It is reported soon, and
/// with the gains put back the run goes on from the last good state.
#[test]
fn regression_a_run_away_is_reported_soon_and_the_run_can_go_on() {
    for method in [Method::Ros2, Method::Rk43, Method::Bs32] {
        let (mut sim, _, last) = diverge(method, -1.0e3);
        let s = sim.solver_stats();
        assert!(s.steps < 100_000, "{method:?}: {s:?}");
        sim.set_controller(Params::scenario_a().controller).expect("the default gains");
        sim.advance_to(last + 0.01).unwrap_or_else(|e| panic!("{method:?}: cannot go on from the last good state: {e}"));
    }
}

/// Regression (review): a communication step under the adaptive schemes'
/// floor (an importer's event iteration, say) left that tiny landing step as
/// the next advance's first step, which then counted as a full-length step
/// under the floor: the next ordinary step reported a divergence. After any
/// tiny advance the run goes on, and close to the run without it: well
/// inside each scheme's error against RK4 over scenario A (RK4(3) 3e-6 m,
/// ROS2 5e-4 m), which its steps, restarted small, may reshuffle.
#[test]
fn regression_a_tiny_advance_is_not_a_divergence() {
    for (method, bound) in [(Method::Rk43, 1e-6), (Method::Bs32, 1e-6), (Method::Ros2, 2e-5)] {
        let mut p = Params::scenario_a();
        p.solver.method = method;
        let mut sim = Simulator::new(p.clone()).expect("builds");
        let mut plain = Simulator::new(p).expect("builds");
        sim.advance_to(6.0).expect("runs");
        plain.advance_to(6.0).expect("runs");
        for dt in [3e-7, 1e-9] {
            let t = sim.time() + dt;
            sim.advance_to(t).unwrap_or_else(|e| panic!("{method:?}: the tiny advance to {t}: {e}"));
        }
        let t = sim.time() + 0.5;
        sim.advance_to(t).unwrap_or_else(|e| panic!("{method:?}: the advance after a tiny one: {e}"));
        plain.advance_to(t).expect("runs");
        let gap = (sim.outputs().payload_m - plain.outputs().payload_m).norm();
        assert!(gap < bound, "{method:?}: {gap:e} m from the run without the tiny advances");
    }
}

/// Regression (issue 19): at a 10 ms communication step RK4(3) took two 5 ms
/// steps per interval (a landing step's growth was capped by its own length,
/// h_try settled at 8.98 ms) and re-evaluated f at every interval's start.
/// Now one step per interval, its last stage carried in the state as the
/// next one's first: four evaluations per interval, one more at the start
/// and at the wind onset. A rollback, through the state's serialised form
/// too, re-steps bit for bit; an input change drops the carried stage.
///
/// BS3(2), the same with three evaluations per interval.
#[test]
fn regression_rk43_takes_one_step_per_coupling_interval() {
    for (method, stages) in [(Method::Rk43, 4), (Method::Bs32, 3)] {
        one_step_per_coupling_interval(method, stages);
    }
}

fn one_step_per_coupling_interval(method: Method, stages: u64) {
    let mut p = Params::scenario_a();
    p.solver.method = method;
    let mut sim = Simulator::new(p).expect("builds");
    let n = 2000; // 20 s at 10 ms, the wind onset at 10 s
    let mut saved = None;
    for k in 1..=n {
        sim.advance_to(k as f64 * 0.01).expect("runs");
        if k == 1500 {
            saved = Some(serde_json::to_string(sim.state()).expect("serialises"));
        }
    }
    let s = sim.solver_stats();
    assert!(s.steps <= n + 5 && s.rejected == 0, "{method:?}: {s:?}");
    assert_eq!(s.evaluations, stages * s.steps + 2, "{method:?}: {s:?}");
    let end = sim.state().y.clone();
    let state: tethered_aerostat::sim::SimState = serde_json::from_str(&saved.expect("saved")).expect("parses");
    assert_eq!(state.rate.len(), state.y.len(), "the carried stage is in the state");
    sim.restore(&state).expect("restores");
    for k in 1501..=n {
        sim.advance_to(k as f64 * 0.01).expect("runs");
    }
    assert!(end.iter().zip(&sim.state().y).all(|(a, b)| a.to_bits() == b.to_bits()), "{method:?}: the rollback re-stepped differently");
    // A new payout rate: the stage carried was for the old forcing.
    let before = sim.solver_stats().evaluations;
    sim.set_payout_rate(0, 0.1).expect("a rate");
    assert!(sim.state().rate.is_empty());
    sim.advance_to(20.01).expect("runs");
    assert_eq!(sim.solver_stats().evaluations - before, stages + 1, "{method:?}: a fresh first stage, then one step");
    // A malformed carried stage is refused.
    let mut bad = sim.state().clone();
    bad.rate.pop();
    assert!(sim.restore(&bad).is_err());
}

/// Regression (issue 19): ROS2 factored W afresh at every communication
/// point (6 010 factorisations over scenario A at 10 ms, one per interval);
/// the factorisation's point is now carried in the state, so W is kept
/// across intervals (made again after 20 steps or a step ratio out of
/// [0.5, 2]) and a rollback, through the serialised state too, makes the
/// same W again and re-steps bit for bit.
#[test]
fn regression_ros2_keeps_its_factorisation_across_coupling_intervals() {
    let mut p = Params::scenario_a();
    p.solver.method = Method::Ros2;
    let mut sim = Simulator::new(p).expect("builds");
    let n = 1000; // 10 s at 10 ms, the wind from 5 s
    let mut saved = None;
    for k in 1..=n {
        sim.advance_to(k as f64 * 0.01).expect("runs");
        if k == 700 {
            saved = Some(serde_json::to_string(sim.state()).expect("serialises"));
        }
    }
    let s = sim.solver_stats();
    // At most one W per 20 steps, a few more for the steps' changes.
    assert!(s.factorizations * 10 < s.steps, "{s:?}");
    let end = sim.state().y.clone();
    let state: tethered_aerostat::sim::SimState = serde_json::from_str(&saved.expect("saved")).expect("parses");
    assert_eq!(state.jacobian_y.len(), state.y.len(), "the factorisation point is in the state");
    // Restored into a fresh simulator (no W of its own) and into this one (another W).
    let mut fresh = Simulator::new(sim.params().clone()).expect("builds");
    fresh.restore(&state).expect("restores");
    sim.restore(&state).expect("restores");
    for k in 701..=n {
        sim.advance_to(k as f64 * 0.01).expect("runs");
        fresh.advance_to(k as f64 * 0.01).expect("runs");
    }
    for other in [&sim, &fresh] {
        assert!(end.iter().zip(&other.state().y).all(|(a, b)| a.to_bits() == b.to_bits()), "the rollback re-stepped differently");
    }
    // An input change drops the kept W: the next advance factors afresh.
    sim.set_payout_rate(2, -0.1).expect("a rate");
    assert!(sim.state().jacobian_y.is_empty());
    let mut bad = sim.state().clone();
    bad.jacobian_y = vec![f64::NAN; bad.y.len()];
    assert!(sim.restore(&bad).is_err());
}

/// Regression (issue 19): after an RK4(3) advance the outputs' tensions and
/// lengths are those its last stage, f at the end state, left in the
/// workspace (no refresh); they must be the bits a refresh makes, with the
/// forcing moving (a slew, a winch reeling, the gusts from 5 s), and after
/// an input changed between the advance and the read (then it refreshes).
#[test]
fn regression_rk43_outputs_from_its_last_stage_are_those_of_a_refresh() {
    for method in [Method::Rk43, Method::Bs32] {
        outputs_from_the_last_stage(method);
    }
}

fn outputs_from_the_last_stage(method: Method) {
    use tethered_aerostat::sim::{Outputs, Refresh};
    let mut p = Params::scenario_a();
    p.solver.method = method;
    let mut sim = Simulator::new(p).expect("builds");
    let read = |sim: &mut Simulator| {
        let mut o = Outputs::empty();
        sim.outputs_into(Refresh::Tensions, &mut o);
        let cables = sim.model().cables.len();
        let el: Vec<(Vec<f64>, Vec<f64>)> = (0..cables).map(|c| (sim.element_tensions_n(c).to_vec(), sim.element_unstretched_lengths_m(c).to_vec())).collect();
        format!("{o:?} {el:?} {:?}", sim.winch_partials())
    };
    for k in 1..=1200 {
        let t = k as f64 * 0.01;
        match k {
            200 => sim.set_pointing([10.0, 30.0], [0.2, 1.0]).expect("a slew"),
            300 => sim.set_payout_rate(0, 0.5).expect("a rate"),
            _ => {}
        }
        sim.advance_to(t).expect("runs");
        if k % 2 == 0 {
            every_input_set_again(&mut sim);
        }
        match k % 100 {
            17 => sim.set_payout(1, sim.payout_now_m(1) + 0.01).expect("a payout"),
            53 => sim.set_pointing(sim.pointing_now_deg(), [0.0, 0.5]).expect("a new rate"),
            _ => {}
        }
        let fresh = read(&mut sim);
        sim.rebuild_workspace();
        assert_eq!(fresh, read(&mut sim), "{method:?} at {t} s");
    }
}

/// What the FMU does before every step and read: each input and tunable set
/// again as it is.
fn every_input_set_again(sim: &mut Simulator) {
    let s = sim.state().clone();
    let p = s.pointing;
    sim.set_wind(s.wind.clone()).expect("the wind");
    sim.set_controller(s.controller.clone()).expect("the gains");
    sim.set_payouts(&s.payout_m, &s.payout_rate_m_s, s.payout_t_s).expect("the payouts");
    sim.set_pointing_ramp([p.zenith_deg, p.azimuth_deg], [p.zenith_rate_deg_s, p.azimuth_rate_deg_s], p.t_s).expect("the pointing");
}

/// Regression (issue 19): the FMU sets every input and tunable again before
/// each step and each read; each setter evaluated the winch law twice to
/// look for a jump and marked the outputs stale, so an explicit pair's
/// outputs (its last stage) were refreshed anyway: 23 k instructions per
/// 10 ms step, 28 % of BS3(2)'s work through the FMU. Inputs set to what
/// they are now keep the outputs fresh and the state as it was, bit for
/// bit; a changed one still marks them stale.
#[test]
fn regression_inputs_set_again_unchanged_keep_the_outputs_fresh() {
    for method in [Method::Rk43, Method::Bs32] {
        let mut p = Params::scenario_a();
        p.solver.method = method;
        p.wind.onset_s = 0.5;
        let mut sim = Simulator::new(p).expect("builds");
        sim.set_payout_rate(0, 0.2).expect("a rate");
        sim.set_pointing([1.0, 30.0], [0.1, 0.0]).expect("a ramp");
        sim.advance_to(1.0).expect("runs");
        assert!(sim.outputs_are_fresh(), "{method:?}");
        let before = serde_json::to_string(sim.state()).expect("serialises");
        every_input_set_again(&mut sim);
        assert!(sim.outputs_are_fresh(), "{method:?}: an unchanged input marked the outputs stale");
        assert_eq!(before, serde_json::to_string(sim.state()).expect("serialises"), "{method:?}: an unchanged input changed the state");
        let s = sim.state().clone();
        let mut c = s.controller.clone();
        c.kp *= 1.01;
        sim.set_controller(c).expect("new gains");
        assert!(!sim.outputs_are_fresh(), "{method:?}: a changed gain kept the outputs");
        sim.advance_to(1.01).expect("runs");
        sim.set_payouts(&s.payout_m, &[0.3, 0.0, 0.0], s.payout_t_s).expect("a new rate");
        assert!(!sim.outputs_are_fresh(), "{method:?}: a changed payout rate kept the outputs");
    }
}
