//! Pointing as an input (issue 15): the feed-forward lengths' inverse statics
//! against a lumped-mass balance solved here by its own Newton, the pointing
//! inputs' bad values and FMU state, and (long_) a sidereal track and a slew.

mod common;
mod fmi2_common;

use fmi2_common::*;
use nalgebra::{DMatrix, DVector, Vector3};
use tethered_aerostat::fmi2::types::*;
use tethered_aerostat::forcing::pointing::desired_point;
use tethered_aerostat::params::{Controller, Params};
use tethered_aerostat::sky::{self, Site, Track};
use tethered_aerostat::statics;
use tethered_aerostat::Simulator;

/// Ten pointings across the usable hemisphere (zenith ≤ 60), toward and
/// between the winches (at azimuths 0, 120 and 240).
const POINTINGS: [[f64; 2]; 10] = [[0.0, 0.0], [15.0, 0.0], [15.0, 100.0], [30.0, 45.0], [30.0, 200.0], [45.0, -30.0], [45.0, 150.0], [60.0, 0.0], [60.0, 60.0], [60.0, 250.0]];

/// The static shape of one lumped-mass tether between fixed ends `a`
/// (winch) and `b` (payload), n elements of unstretched `lu` each, by Newton
/// on the interior nodes' balance (stiffness matrix assembled here): the
/// interior nodes and each element's tension, winch first.
fn lumped_shape(a: Vector3<f64>, b: Vector3<f64>, n: usize, lu: f64, ea: f64, w_node: f64) -> (Vec<Vector3<f64>>, Vec<f64>) {
    let m = n - 1;
    let mut x: Vec<Vector3<f64>> = (0..=n).map(|k| a + (b - a) * (k as f64 / n as f64)).collect();
    let element = |x: &[Vector3<f64>], k: usize| {
        let d = x[k + 1] - x[k];
        let l = d.norm();
        let t = (ea * (l - lu) / lu).max(0.0);
        (d / l, l, t)
    };
    for _ in 0..100 {
        let mut r = DVector::<f64>::zeros(3 * m);
        let mut jac = DMatrix::<f64>::zeros(3 * m, 3 * m);
        for k in 0..n {
            let (e, l, t) = element(&x, k);
            let f = e * t; // on node k (toward k+1); its opposite on k+1
            let kt = DMatrix::<f64>::from_fn(3, 3, |i, j| (if i == j { t / l } else { 0.0 }) + (ea / lu - t / l) * e[i] * e[j]);
            // d f / d x_{k+1} = kt, d f / d x_k = −kt.
            for (node, sign) in [(k, 1.0), (k + 1, -1.0)] {
                if node == 0 || node == n {
                    continue;
                }
                let row = 3 * (node - 1);
                for i in 0..3 {
                    r[row + i] += sign * f[i];
                }
                for (other, s2) in [(k + 1, 1.0), (k, -1.0)] {
                    if other == 0 || other == n {
                        continue;
                    }
                    let col = 3 * (other - 1);
                    for i in 0..3 {
                        for j in 0..3 {
                            jac[(row + i, col + j)] += sign * s2 * kt[(i, j)];
                        }
                    }
                }
            }
        }
        for node in 1..n {
            r[3 * (node - 1) + 2] -= w_node;
        }
        if r.norm() < 1e-7 * ea * 1e-6 {
            break;
        }
        let dx = jac.lu().solve(&(-&r)).expect("a taut tether's stiffness is regular");
        for node in 1..n {
            for i in 0..3 {
                x[node][i] += dx[3 * (node - 1) + i];
            }
        }
    }
    let tensions = (0..n).map(|k| element(&x, k).2).collect();
    (x, tensions)
}

#[test]
fn feed_forward_lengths_balance_the_payload_at_ten_pointings() {
    let p = Params::default();
    let (g, geo) = (p.environment.gravity_m_s2, &p.geometry);
    let (ea, mu) = (p.tether.axial_stiffness_n(), p.tether.mass_per_length_kg_m());
    let n = geo.tether_elements;
    // Everything but the tethers, from the aerostat's net lift down: the
    // leash's whole weight and the payload's.
    let up = p.aerostat.buoyancy_n - g * p.aerostat.mass_kg - g * p.leash.mass_per_length_kg_m() * geo.leash_length_m - g * p.payload.mass_kg + p.payload.buoyancy_n;
    for [za, az] in POINTINGS {
        let p_d = desired_point(geo.hemisphere_radius_m, za, az);
        let eq = statics::equilibrium_at(&p, p_d, None).unwrap_or_else(|e| panic!("({za}, {az}): {e}"));
        let mut force = Vector3::z() * up;
        for j in 0..geo.tethers {
            let w = Vector3::from(geo.winch_position(j));
            let lu = eq.tether_length_m[j] / n as f64;
            let (x, t) = lumped_shape(w, p_d, n, lu, ea, mu * lu * g);
            // The settled geometry is the code's, node by node.
            for (k, (mine, theirs)) in x.iter().zip(&eq.tethers[j].positions).enumerate() {
                assert!((mine - theirs).norm() < 1e-6, "({za}, {az}) tether {} node {k}: {mine} vs {theirs}", j + 1);
            }
            for (k, (mine, theirs)) in t.iter().zip(&eq.tethers[j].tension_n).enumerate() {
                assert!((mine - theirs).abs() < 1e-6 * mine, "({za}, {az}) tether {} element {k}: {mine} vs {theirs} N", j + 1);
            }
            // The top element's pull on the payload and its half weight there.
            force += (x[n - 1] - p_d).normalize() * t[n - 1] - Vector3::z() * (0.5 * mu * lu * g);
        }
        assert!(force.norm() < 1e-6 * up, "({za}, {az}): the payload's net force is {force} N (up force {up} N)");
    }
}

#[test]
fn the_feed_forward_lengths_hold_the_payload_at_ten_pointings_in_still_air() {
    for [za, az] in POINTINGS {
        let mut p = Params::default();
        (p.geometry.zenith_deg, p.geometry.azimuth_deg) = (za, az);
        p.wind.speed_m_s = 0.0;
        p.turbulence.enabled = false;
        p.controller.enabled = false; // feed-forward alone
        let mut sim = Simulator::new(p).unwrap();
        let p_d = sim.desired_payload();
        let mut worst = 0.0f64;
        for k in 1..=20 {
            sim.advance_to(0.1 * k as f64).unwrap();
            worst = worst.max((sim.outputs_with(false).payload_m - p_d).norm());
        }
        assert!(worst < 1e-5, "({za}, {az}): the payload drifted {worst:.3e} m from p_d in 2 s of still air");
    }
}

#[test]
fn a_new_pointing_gets_the_lengths_of_its_own_equilibrium() {
    // From zenith 0 to each pointing: the feed-forward warm-started from the
    // old lengths lands on the cold solve at the new point, at the end of
    // the first advance, and ramps to it linearly inside it.
    for [za, az] in POINTINGS {
        let mut p = Params::default();
        p.controller.enabled = false;
        let mut sim = Simulator::new(p.clone()).unwrap();
        let l0: Vec<f64> = (0..3).map(|j| sim.feed_forward_now_m(j)).collect();
        sim.set_pointing([za, az], [0.0, 0.0]).unwrap();
        sim.advance_to(0.01).unwrap();
        let cold = statics::equilibrium_at(&p, desired_point(500.0, za, az), None).unwrap().tether_length_m;
        for j in 0..3 {
            assert!((sim.feed_forward_now_m(j) - cold[j]).abs() < 1e-6, "({za}, {az}) winch {}: {} vs {}", j + 1, sim.feed_forward_now_m(j), cold[j]);
            let ff = &sim.state().feed_forward;
            assert!((ff.length_at(j, 0.005) - 0.5 * (l0[j] + ff.to_m[j])).abs() < 1e-9, "linear inside the advance");
        }
        assert_eq!(sim.outputs_with(false).feed_forward_length_m, sim.state().feed_forward.to_m);
    }
}

#[test]
fn a_pointing_outside_the_hemisphere_is_an_error_naming_it_and_changes_nothing() {
    let cases: [(&str, f64, &str); 6] = [
        ("pointing.zenith", 90.0, "[0, 90)"),
        ("pointing.zenith", 95.0, "[0, 90)"),
        ("pointing.zenith", -1.0, "[0, 90)"),
        ("pointing.zenith", f64::NAN, "finite"),
        ("pointing.azimuth", f64::NAN, "finite"),
        ("pointing.azimuth", 400.0, "within"),
    ];
    for (name, bad, why) in cases {
        let f = Fmu::new("bad-pointing");
        f.init_with(&[("wind.onset", Val::R(0.0))]);
        let mut t = 0.0;
        f.run(&mut t, 0.01, 5);
        assert_eq!(f.set1("pointing.zenith", Val::R(20.0)), Fmi2Status::Ok);
        let before = f.output_bits();
        f.clear_log();
        assert_eq!(f.set1(name, Val::R(bad)), Fmi2Status::Error, "{name} = {bad}");
        f.assert_logged(Fmi2Status::Error, &[name, why]);
        assert_eq!((f.real("pointing.zenith"), f.real("pointing.azimuth")), (20.0, 0.0), "{name} = {bad} changed the pointing");
        assert_eq!(f.output_bits(), before, "{name} = {bad} changed the outputs");
    }
    // A rate beyond any winch's reach, too.
    let f = Fmu::new("bad-rate");
    f.init();
    let r = [vr("pointing.azimuth")];
    assert_eq!(fmi2SetRealInputDerivatives(f.c, r.as_ptr(), 1, [1].as_ptr(), [1e3].as_ptr()), Fmi2Status::Error);
    f.assert_logged(Fmi2Status::Error, &["pointing.azimuth", "rate"]);
}

#[test]
fn before_initialisation_the_pointing_inputs_are_the_initial_pointing() {
    let f = Fmu::new("initial-pointing");
    assert_eq!(f.set1("pointing.zenith", Val::R(30.0)), Fmi2Status::Ok);
    assert_eq!(fmi2SetupExperiment(f.c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0), Fmi2Status::Ok);
    assert_eq!(fmi2EnterInitializationMode(f.c), Fmi2Status::Ok);
    assert_eq!(f.real("payload.zenith"), 30.0);
    assert_eq!(f.set1("payload.azimuth", Val::R(40.0)), Fmi2Status::Ok);
    assert_eq!(f.real("pointing.azimuth"), 40.0);
    assert_eq!(fmi2ExitInitializationMode(f.c), Fmi2Status::Ok, "{:?}", f.lines());
    // The equilibrium is at the pointing: no error at rest.
    let expect = desired_point(500.0, 30.0, 40.0);
    assert!((f.real("payload.x") - expect.x).abs() < 1e-9 && (f.real("desired.y") - expect.y).abs() < 1e-9);
    assert!(f.real("error.focal_plane") < 1e-9);
    // After initialisation the parameter is fixed; the input moves on.
    assert_eq!(f.set1("payload.zenith", Val::R(31.0)), Fmi2Status::Error);
}

#[test]
fn an_fmu_state_carries_a_moving_pointing_and_its_feed_forward() {
    let f = Fmu::new("state-pointing");
    f.init_with(&[("wind.onset", Val::R(0.0)), ("payload.zenith", Val::R(10.0))]);
    let r = [vr("pointing.zenith"), vr("pointing.azimuth")];
    assert_eq!(fmi2SetRealInputDerivatives(f.c, r.as_ptr(), 2, [1, 1].as_ptr(), [0.5, 2.0].as_ptr()), Fmi2Status::Ok);
    let mut t = 0.0;
    f.run(&mut t, 0.05, 10);
    let st = f.get_state();
    let bytes = f.serialize(st);
    f.free_state(st);
    let t0 = t;
    let first = f.run(&mut t, 0.05, 10);
    assert!((f.real("pointing.zenith") - (10.0 + 0.5 * t)).abs() < 1e-9, "the zenith ramps at 0.5 deg/s");
    let json: serde_json::Value = serde_json::from_slice(&bytes).expect("JSON");
    assert_eq!(json["pointing"]["zenith_rate_deg_s"], 0.5);
    assert!(json["sim"]["feed_forward"]["to_m"].as_array().is_some_and(|a| a.len() == 3));
    let g = Fmu::new("state-pointing-2");
    g.init();
    let (s, st2) = g.deserialize(&bytes);
    assert_eq!(s, Fmi2Status::Ok, "{:?}", g.lines());
    assert_eq!(fmi2SetFMUstate(g.c, st2), Fmi2Status::Ok);
    g.free_state(st2);
    let mut t = t0;
    assert_same(&g.run(&mut t, 0.05, 10), &first, "a moving pointing restored from its serialisation");
}

/// Peak focal-plane and out-of-plane error [m], and the peak winch power
/// (tension × reel-in speed between communication points) [W], along `track`
/// from `t_from` to `t_end`.
fn run_track(p: Params, track: &Track, comm: f64, t_from: f64, t_end: f64) -> (f64, f64, f64, f64) {
    let mut sim = Simulator::new(track.initial_params(p)).unwrap();
    let (mut fp, mut oop, mut power, mut tension) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut last: Option<(f64, Vec<f64>)> = None;
    sky::follow(&mut sim, track, comm, t_end, |sim| {
        let o = sim.outputs();
        let t = sim.time();
        if let Some((t0, l0)) = &last {
            for ((tension, l_then), l_now) in o.winch_tension_n.iter().zip(l0).zip(&o.tether_length_m) {
                power = power.max(tension * (l_then - l_now).abs() / (t - t0));
            }
        }
        last = Some((t, o.tether_length_m.clone()));
        tension = tension.max(o.winch_tension_n.iter().copied().fold(0.0, f64::max));
        if t >= t_from {
            fp = fp.max(o.focal_plane_error_m);
            oop = oop.max(o.out_of_plane_error_m.abs());
        }
    })
    .unwrap();
    (fp, oop, power, tension)
}

#[test]
fn long_sidereal_track_in_still_air_follows_p_d() {
    let mut p = Params::default();
    p.wind.speed_m_s = 0.0;
    p.turbulence.enabled = false;
    p.controller.enabled = false; // feed-forward alone
    p.solver.method = tethered_aerostat::params::Method::Rk43;
    // With a 60 s lead-in (the rate rising to the sidereal along a half
    // cosine) the feed-forward alone holds 0.8 mm over the hour (measured);
    // the issue asks 1 cm; bound 2 mm over ten minutes. Started abruptly
    // (0.03 m/s at once) the lightly damped pendulum modes ring at 1.5 cm.
    let smooth = Track::Source { site: Site::default(), dec_deg: 30.0, start_hour_angle_deg: -7.5, lead_in_s: 60.0 };
    let (fp, oop, ..) = run_track(p.clone(), &smooth, 0.1, 0.0, 600.0);
    assert!(fp.hypot(oop) < 2e-3, "feed-forward alone: {fp:.5} m in the focal plane, {oop:.5} m out of it");
    let abrupt = Track::Source { site: Site::default(), dec_deg: 30.0, start_hour_angle_deg: -7.5, lead_in_s: 0.0 };
    let (fp, oop, ..) = run_track(p, &abrupt, 0.1, 0.0, 120.0);
    assert!(fp.hypot(oop) > 5e-3, "not vacuous: the abrupt start rings the pendulum modes ({fp:.5} m)");
}

#[test]
fn long_slew_from_zenith_0_to_60_in_ten_minutes() {
    let mut p = Params::default();
    p.wind.speed_m_s = 0.0;
    p.turbulence.enabled = false;
    p.controller = Controller::scenario_b();
    let track = Track::Slew { azimuth_deg: 0.0, from_zenith_deg: 0.0, to_zenith_deg: 60.0, duration_s: 600.0 };
    let (fp, oop, power, tension) = run_track(p, &track, 0.1, 0.0, 660.0);
    // The winch work a slew needs: the peak rate of the geometric distance
    // |p_d − w| of winch 1 (closed form along the half-cosine slew) times the
    // largest tension; the payload's dynamics add to it, but the smooth
    // profile leaves no reason for more than 50 % on top.
    let w = Vector3::new(1200.0, 0.0, 0.0);
    let speed = (0..=6000)
        .map(|k| {
            let t = k as f64 * 0.1;
            let ([za, az], [rate, _]) = track.pointing_and_rate(t);
            let q = desired_point(500.0, za, az);
            let dq = (desired_point(500.0, za + 1e-6, az) - q) / 1e-6 * rate;
            ((q - w).dot(&dq) / (q - w).norm()).abs()
        })
        .fold(0.0, f64::max);
    assert!(power < 1.5 * speed * tension, "peak winch power {power:.0} W against {:.0} W of the geometry", speed * tension);
    // Error: the scenario-B loop with the feed-forward lags a slew by little;
    // within 5 cm (the LAR's pointing budget in wind, the paper's scenario A).
    assert!(fp.hypot(oop) < 0.05, "slew: {fp:.4} m in the focal plane, {oop:.4} m out of it");
}

#[test]
fn directional_derivatives_with_respect_to_the_pointing_match_set_and_get() {
    for limits in [true, false] {
        pointing_derivatives_match_set_and_get(limits);
    }
}

/// With the winch limits on (the default) the drums hold the lengths at a
/// pointing change; off, the paper's law moves them at once.
fn pointing_derivatives_match_set_and_get(limits: bool) {
    let f = Fmu::new("dd-pointing");
    f.init_with(&[("wind.onset", Val::R(0.0)), ("payload.zenith", Val::R(20.0)), ("payload.azimuth", Val::R(30.0)), ("winch.limits", Val::B(limits))]);
    let mut t = 0.0;
    f.run(&mut t, 0.01, 30); // in wind, controller on
    let outputs = ["winch1.length", "winch2.tension", "error.focal_plane", "error.out_of_plane", "desired.x", "desired.z", "payload.x", "winch1.feed_forward"];
    let (u, k): (Vec<u32>, Vec<u32>) = (outputs.iter().map(|n| vr(n)).collect(), vec![vr("pointing.zenith"), vr("pointing.azimuth")]);
    let seed = [0.7, -1.3];
    let mut got = vec![f64::NAN; u.len()];
    assert_eq!(fmi2GetDirectionalDerivative(f.c, u.as_ptr(), u.len(), k.as_ptr(), 2, seed.as_ptr(), got.as_mut_ptr()), Fmi2Status::Ok, "{:?}", f.lines());
    // Central differences of Set/Get (no step) along the seed, here in the
    // test (a smaller step than the FMU's: the focal-plane error is a norm of
    // a few cm whose curvature a 1e-3° step would see).
    let h = 1e-5;
    let read = |s: f64| {
        assert_eq!(f.set(&[("pointing.zenith", Val::R(20.0 + s * seed[0])), ("pointing.azimuth", Val::R(30.0 + s * seed[1]))]), Fmi2Status::Ok);
        outputs.iter().map(|n| f.real(n)).collect::<Vec<f64>>()
    };
    let (plus, minus) = (read(h), read(-h));
    read(0.0);
    for (i, name) in outputs.iter().enumerate() {
        let fd = (plus[i] - minus[i]) / (2.0 * h);
        assert!((got[i] - fd).abs() <= 1e-4 * fd.abs().max(1e-6), "limits {limits}, {name}: {} vs {fd}", got[i]);
    }
    // Not vacuous: the errors and the desired point move with the pointing;
    // the payload and the feed-forward (a ramp from now) do not; the lengths
    // move with the law unless the drums hold them.
    assert!(got[2].abs() > 1.0 && got[4].abs() > 1.0, "{got:?}");
    assert_eq!((got[6], got[7]), (0.0, 0.0));
    if limits {
        assert_eq!(got[0], 0.0, "{got:?}");
    } else {
        assert!(got[0].abs() > 1.0, "{got:?}");
    }
}

#[test]
fn reeling_in_500_m_keeps_the_rope_mass_of_the_unstretched_lengths() {
    // The slew 0 → 60° in 10 min (within the winches' 2 m/s): 500 m reeled
    // in at winch 1, 180 m paid out at each of the others. The model's rope mass is μ times the
    // unstretched lengths at every instant (rope paid out comes off the drum,
    // rope reeled in goes onto it): model + drums conserve it.
    let mut p = Params::default();
    p.wind.speed_m_s = 0.0;
    p.turbulence.enabled = false;
    p.controller = Controller::scenario_b();
    let (mu_t, mu_l, leash) = (p.tether.mass_per_length_kg_m(), p.leash.mass_per_length_kg_m(), p.geometry.leash_length_m);
    p.solver.method = tethered_aerostat::params::Method::Rk43;
    let track = Track::Slew { azimuth_deg: 0.0, from_zenith_deg: 0.0, to_zenith_deg: 60.0, duration_s: 600.0 };
    let mut sim = Simulator::new(track.initial_params(p)).unwrap();
    let (mut reeled, mut first) = (0.0f64, None);
    sky::follow(&mut sim, &track, 5.0, 610.0, |sim| {
        common::assert_rope_mass_of_the_unstretched_lengths(sim, mu_t, mu_l, leash);
        let o = sim.outputs();
        let l0 = first.get_or_insert_with(|| o.tether_length_m.clone());
        reeled = reeled.max(l0[0] - o.tether_length_m[0]);
    })
    .unwrap();
    assert!(reeled > 450.0, "the slew reels in {reeled:.0} m only");
}

#[test]
fn a_pointing_stepped_at_every_communication_point_keeps_the_drums_within_their_speed() {
    // The bug: an importer without input derivatives (fmpy simulate) holds
    // the pointing over each step, so p_d jumps at every communication
    // point; each jump of the PID's length went past the winch limits into
    // the tether at once, the drums' offsets ratcheted, and winch 1 reeled
    // in at 6.4 m/s with the payload 83 m off p_d after 20 s.
    let mut p = Params::default();
    p.wind.speed_m_s = 0.0;
    p.turbulence.enabled = false;
    p.solver.method = tethered_aerostat::params::Method::Rk43;
    let max_speed = p.winch.max_speed_m_s;
    let mut sim = Simulator::new(p).unwrap();
    let h = 0.5;
    let (mut worst_error, mut worst_speed) = (0.0f64, 0.0f64);
    let mut last = sim.outputs().tether_length_m.clone();
    for k in 0..60 {
        let t = k as f64 * h;
        sim.set_pointing([0.2 * t, 0.0], [0.0, 0.0]).unwrap();
        sim.advance_to(t + h).unwrap();
        let o = sim.outputs();
        for (l, l0) in o.tether_length_m.iter().zip(&last) {
            worst_speed = worst_speed.max((l - l0).abs() / h);
        }
        last = o.tether_length_m.clone();
        worst_error = worst_error.max(o.focal_plane_error_m.hypot(o.out_of_plane_error_m));
    }
    assert!(worst_speed <= max_speed * (1.0 + 1e-9), "a drum moved at {worst_speed:.3} m/s");
    // The drums follow each 0.87 m step of p_d in about their recovery time
    // (1 s): the payload lags a staircase by ~2.6 m, where a ramp (the same
    // track with its rate) is followed within a few cm.
    assert!(worst_error < 4.0, "the payload is {worst_error:.2} m off p_d");
}

#[test]
fn regression_a_pointing_change_drops_rk43s_carried_stage() {
    // The bug: set_pointing kept RK4(3)'s first stage carried from the last
    // advance, made for the old desired point, so the next step started from
    // a stale derivative (states up to 0.6 apart in one 10 ms step).
    // (Without the winch limits: with them the law's jump at the change
    // already starts the step afresh.)
    let mut p = Params::default();
    p.solver.method = tethered_aerostat::params::Method::Rk43;
    p.wind.onset_s = 0.0;
    p.winch.enabled = false;
    let mut a = Simulator::new(p).unwrap();
    for k in 1..=100 {
        a.advance_to(k as f64 * 0.01).unwrap();
    }
    assert!(!a.state().rate.is_empty(), "RK4(3) carries its last stage");
    let mut b = a.clone();
    let mut s = b.state().clone();
    s.rate.clear();
    b.restore(&s).unwrap();
    for sim in [&mut a, &mut b] {
        sim.set_pointing([2.0, 30.0], [0.0, 0.0]).unwrap();
        sim.advance_to(1.01).unwrap();
    }
    let bits = |s: &Simulator| s.state().y.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b), "the step after a pointing change starts afresh");
}
