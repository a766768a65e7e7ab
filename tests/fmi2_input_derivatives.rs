//! fmi2SetRealInputDerivatives (a payout ramp inside the steps) and
//! fmi2GetRealOutputDerivatives, through the C API.
//!
//! The references are independent of the feature under test: a master that
//! holds each payout over 1 ms steps at the ramp's mid-step value (second-order
//! accurate in the step), closed forms of the ramp, and central differences
//! of the outputs along the trajectory.

mod fmi2_common;

use fmi2_common::*;
use tethered_aerostat::fmi2::types::*;

/// Still air, no gusts, internal PID off: the payouts alone move the payload.
const PLANT: &[(&str, Val)] = &[("turbulence.enabled", Val::B(false)), ("wind.onset", Val::R(1e6)), ("controller.enabled", Val::B(false))];

fn set_rates(f: &Fmu, names: &[&str], orders: &[i32], rates: &[f64]) -> Fmi2Status {
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    fmi2SetRealInputDerivatives(f.c, vrs.as_ptr(), vrs.len(), orders.as_ptr(), rates.as_ptr())
}

fn output_derivatives(f: &Fmu, names: &[&str], orders: &[i32]) -> (Fmi2Status, Vec<f64>) {
    let vrs: Vec<u32> = names.iter().map(|n| vr(n)).collect();
    let mut out = vec![f64::NAN; vrs.len()];
    let s = fmi2GetRealOutputDerivatives(f.c, vrs.as_ptr(), vrs.len(), orders.as_ptr(), out.as_mut_ptr());
    (s, out)
}

fn payload(f: &Fmu) -> [f64; 3] {
    ["payload.x", "payload.y", "payload.z"].map(|n| f.real(n))
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
}

/// Winch 1 reels out at 0.5 m/s and winch 2 in at 0.3 m/s for 1.5 s, then both
/// hold; the payload position at every multiple of `h` up to 3 s.
/// `ramp`: the master gives the rates (set once at 0 and 1.5 s, values never);
/// otherwise it sets the held value at each step, at the step's start.
fn payout_manoeuvre(h: f64, ramp: bool) -> Vec<[f64; 3]> {
    let f = Fmu::new("manoeuvre");
    f.init_with(PLANT);
    let rates = [0.5, -0.3];
    let n = (3.0 / h).round() as usize;
    let t_end_ramp = 1.5;
    let mut out = Vec::with_capacity(n);
    if ramp {
        assert_eq!(set_rates(&f, &["winch1.payout", "winch2.payout"], &[1, 1], &rates), Fmi2Status::Ok, "{:?}", f.lines());
    }
    for k in 0..n {
        let t = k as f64 * h;
        if ramp && (t - t_end_ramp).abs() < 1e-9 {
            assert_eq!(set_rates(&f, &["winch1.payout", "winch2.payout"], &[1, 1], &[0.0, 0.0]), Fmi2Status::Ok);
        }
        if !ramp {
            for (j, r) in rates.iter().enumerate() {
                assert_eq!(f.set1(&format!("winch{}.payout", j + 1), Val::R(r * t.min(t_end_ramp))), Fmi2Status::Ok);
            }
        }
        assert_eq!(f.step(t, h), Fmi2Status::Ok, "{:?}", f.lines().last());
        out.push(payload(&f));
    }
    out
}

/// The reference: 1 ms steps, each holding the ramp's value at mid-step.
fn staircase_reference() -> Vec<[f64; 3]> {
    let f = Fmu::new("staircase");
    f.init_with(PLANT);
    let (h, rates) = (1e-3, [0.5, -0.3]);
    (0..3000)
        .map(|k| {
            let t = k as f64 * h;
            for (j, r) in rates.iter().enumerate() {
                assert_eq!(f.set1(&format!("winch{}.payout", j + 1), Val::R(r * (t + 0.5 * h).min(1.5))), Fmi2Status::Ok);
            }
            assert_eq!(f.step(t, h), Fmi2Status::Ok);
            payload(&f)
        })
        .collect()
}

#[test]
fn a_ramped_payout_at_coarse_steps_follows_the_fine_reference_and_a_held_one_does_not() {
    let reference = staircase_reference();
    for h in [0.02_f64, 0.05] {
        let every = (h / 1e-3).round() as usize;
        let worst = |run: &[[f64; 3]]| run.iter().enumerate().map(|(k, p)| distance(*p, reference[(k + 1) * every - 1])).fold(0.0, f64::max);
        let (ramp, hold) = (worst(&payout_manoeuvre(h, true)), worst(&payout_manoeuvre(h, false)));
        println!("h = {h} s: largest payload gap to the 1 ms reference, ramp {ramp:.3e} m, hold {hold:.3e} m");
        // The hold lags the ramp by half a step of 0.5 m/s: millimetres.
        assert!(hold > 1e-3, "h = {h}: the held payout should lag visibly, gap {hold}");
        assert!(ramp < hold / 20.0, "h = {h}: ramp {ramp} m against hold {hold} m");
    }
}

#[test]
fn the_ramp_goes_on_across_steps_and_a_new_value_restarts_it() {
    // The law itself, without the winch limits (with them a value set
    // between steps is ramped in over the next, within the drums' 2 m/s:
    // tests/fmi2_derivatives.rs, tests/tracking.rs).
    let f = Fmu::new("ramp");
    f.init_with(&with(PLANT, &[("winch.limits", Val::B(false))]));
    let l0 = f.real("winch1.length");
    let l2 = f.real("winch2.length");
    assert_eq!(set_rates(&f, &["winch1.payout"], &[1], &[0.25]), Fmi2Status::Ok);
    let mut t = 0.0;
    f.run(&mut t, 0.1, 4);
    // Unstretched length = initial + payout, the controller being off.
    assert!((f.real("winch1.length") - (l0 + 0.25 * 0.4)).abs() < 1e-12, "{}", f.real("winch1.length") - l0);
    assert!((f.real("winch1.payout") - 0.1).abs() < 1e-12, "the input reads as the ramp's present value");
    assert_eq!(f.real("winch2.length"), l2, "winch 2 has no rate");
    // A value set now is where the ramp goes on from.
    assert_eq!(f.set1("winch1.payout", Val::R(-0.2)), Fmi2Status::Ok);
    f.run(&mut t, 0.1, 2);
    assert!((f.real("winch1.length") - (l0 - 0.2 + 0.25 * 0.2)).abs() < 1e-12);
    // Rate zero holds it; fmi2Reset forgets the rates.
    assert_eq!(set_rates(&f, &["winch1.payout"], &[1], &[0.0]), Fmi2Status::Ok);
    let held = f.real("winch1.length");
    f.run(&mut t, 0.1, 2);
    assert!((f.real("winch1.length") - held).abs() < 1e-12);
    assert_eq!(set_rates(&f, &["winch1.payout"], &[1], &[1.0]), Fmi2Status::Ok);
    assert_eq!(fmi2Reset(f.c), Fmi2Status::Ok);
    f.init_with(&with(PLANT, &[("winch.limits", Val::B(false))]));
    let mut t = 0.0;
    f.run(&mut t, 0.1, 1);
    assert_eq!(f.real("winch1.length"), l0);
}

#[test]
fn input_derivatives_that_are_not_first_order_payout_rates_are_refused_and_change_nothing() {
    let cases: [(&[&str], &[i32], &[f64], &[&str]); 5] = [
        (&["winch1.payout"], &[2], &[1.0], &["order 2", "first derivatives only"]),
        (&["winch1.payout"], &[0], &[1.0], &["order 0"]),
        (&["payload.x"], &[1], &[1.0], &["payload.x", "not a Real input"]),
        (&["winch1.payout", "winch2.payout"], &[1, 1], &[1.0, f64::NAN], &["winch2.payout", "finite"]),
        (&["winch3.payout"], &[1], &[1e4], &["winch3.payout", "within"]),
    ];
    for (names, orders, rates, why) in cases {
        let f = Fmu::new("bad-rates");
        f.init_with(PLANT);
        assert_eq!(set_rates(&f, names, orders, rates), Fmi2Status::Error, "{names:?} {orders:?} {rates:?}");
        f.assert_logged(Fmi2Status::Error, why);
        // The FMU state (allowed in the error state) holds no rate: a refused
        // batch sets none of its rates, the valid ones before the bad one neither.
        let st = f.get_state();
        let json: serde_json::Value = serde_json::from_slice(&f.serialize(st)).expect("JSON");
        f.free_state(st);
        assert_eq!(json["payout_rate_m_s"], serde_json::json!([0.0, 0.0, 0.0]), "{names:?}");
    }
}

#[test]
fn an_fmu_state_carries_the_rates() {
    let f = Fmu::new("state-rates");
    f.init_with(PLANT);
    assert_eq!(set_rates(&f, &["winch1.payout", "winch3.payout"], &[1, 1], &[0.4, -0.2]), Fmi2Status::Ok);
    let mut t = 0.0;
    f.run(&mut t, 0.05, 4);
    let st = f.get_state();
    let bytes = f.serialize(st);
    let t0 = t;
    let first = f.run(&mut t, 0.05, 6);
    // Rates changed after the snapshot are undone by restoring it.
    assert_eq!(set_rates(&f, &["winch1.payout"], &[1], &[0.0]), Fmi2Status::Ok);
    assert_eq!(fmi2SetFMUstate(f.c, st), Fmi2Status::Ok);
    let mut t = t0;
    assert_same(&f.run(&mut t, 0.05, 6), &first, "after fmi2SetFMUstate");
    let g = Fmu::new("state-rates-2");
    g.init_with(PLANT);
    let (s, st2) = g.deserialize(&bytes);
    assert_eq!(s, Fmi2Status::Ok, "{:?}", g.lines());
    assert_eq!(fmi2SetFMUstate(g.c, st2), Fmi2Status::Ok);
    let mut t = t0;
    assert_same(&g.run(&mut t, 0.05, 6), &first, "in another instance, from the serialised state");
    f.free_state(st);
    g.free_state(st2);
}

#[test]
fn output_derivatives_match_central_differences_along_the_trajectory() {
    let f = Fmu::new("output-derivatives");
    // Gusty wind with the PID on: the payload accelerates in every direction.
    f.init_with(&[("wind.onset", Val::R(0.0)), ("turbulence.seed", Val::I(3)), ("wind.speed", Val::R(12.0))]);
    let mut t = 0.0;
    f.run(&mut t, 0.01, 150);
    let names = ["payload.x", "payload.y", "payload.z", "winch1.distance", "winch2.distance"];
    let read = |f: &Fmu| names.map(|n| f.real(n));
    let d = 1e-3; // the RK4 step: the differences then see every step the FMU takes
    f.run(&mut t, d, 1);
    let minus = read(&f);
    f.run(&mut t, d, 1);
    let mid = read(&f);
    let (s, d1) = output_derivatives(&f, &names, &[1; 5]);
    assert_eq!(s, Fmi2Status::Ok, "{:?}", f.lines().last());
    let (s, d2) = output_derivatives(&f, &names[..3], &[2; 3]);
    assert_eq!(s, Fmi2Status::Ok);
    let (s, dv) = output_derivatives(&f, &["payload.vx", "payload.vy", "payload.vz"], &[1; 3]);
    assert_eq!(s, Fmi2Status::Ok);
    f.run(&mut t, d, 1);
    let plus = read(&f);
    for k in 0..names.len() {
        let fd1 = (plus[k] - minus[k]) / (2.0 * d);
        assert!((d1[k] - fd1).abs() <= 1e-4 * fd1.abs().max(1e-3), "d/dt {}: {} vs {fd1}", names[k], d1[k]);
    }
    for k in 0..3 {
        let fd2 = (plus[k] - 2.0 * mid[k] + minus[k]) / (d * d);
        assert!((d2[k] - fd2).abs() <= 2e-3 * fd2.abs().max(1e-2), "d2/dt2 {}: {} vs {fd2}", names[k], d2[k]);
        assert_eq!(dv[k], d2[k], "the velocity's derivative is the position's second");
    }
}

#[test]
fn output_derivatives_that_are_not_provided_are_errors_naming_them() {
    let f = Fmu::new("bad-output-derivatives");
    f.init();
    f.run(&mut 0.0, 0.01, 1);
    for (name, order, why) in [("payload.x", 3, "order 3"), ("winch1.tension", 1, "winch1.tension"), ("winch1.payout", 1, "not an output"), ("payload.vx", 0, "order 0")] {
        f.clear_log();
        let (s, _) = output_derivatives(&f, &[name], &[order]);
        assert_eq!(s, Fmi2Status::Error, "{name} order {order}");
        f.assert_logged(Fmi2Status::Error, &["fmi2GetRealOutputDerivatives", why]);
    }
}
