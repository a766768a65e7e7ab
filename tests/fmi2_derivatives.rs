//! fmi2GetDirectionalDerivative: the outputs' partial derivatives with
//! respect to the payout inputs, against central differences of Set/Get
//! (no step between), and refused for what is no input or no output.

mod fmi2_common;

use fmi2_common::*;
use std::ptr::null;
use tethered_aerostat::fmi2::types::*;

/// J·dv for outputs `unknowns` and inputs `knowns` through the C API.
fn dd(f: &Fmu, unknowns: &[&str], knowns: &[&str], seed: &[f64]) -> (Fmi2Status, Vec<f64>) {
    let (u, k): (Vec<u32>, Vec<u32>) = (unknowns.iter().map(|n| vr(n)).collect(), knowns.iter().map(|n| vr(n)).collect());
    let mut out = vec![f64::NAN; u.len()];
    // SAFETY: arrays of the stated lengths.
    let s = fmi2GetDirectionalDerivative(f.c, u.as_ptr(), u.len(), k.as_ptr(), k.len(), seed.as_ptr(), out.as_mut_ptr());
    (s, out)
}

#[test]
fn directional_derivatives_match_central_differences_of_set_and_get() {
    // Without the winch limits, where a payout moves the tether at once.
    let f = Fmu::new("dd");
    f.init_with(&[("wind.onset", Val::R(0.0)), ("winch.limits", Val::B(false))]);
    let mut t = 0.0;
    f.run(&mut t, 0.01, 80); // in wind, controller on: a moving, loaded state
    let outputs: Vec<&str> = vec!["winch1.tension", "winch2.tension", "winch3.tension", "winch1.length", "winch2.length", "winch3.length", "winch1.distance", "payload.x", "leash.tension"];
    for j in 1..=3 {
        let input = format!("winch{j}.payout");
        let (s, got) = dd(&f, &outputs, &[&input], &[1.0]);
        assert_eq!(s, Fmi2Status::Ok, "{:?}", f.lines().last());
        let h = 1e-4;
        let read = |p: f64| {
            assert_eq!(f.set1(&input, Val::R(p)), Fmi2Status::Ok);
            outputs.iter().map(|n| f.real(n)).collect::<Vec<f64>>()
        };
        let (plus, minus) = (read(h), read(-h));
        read(0.0);
        for (k, name) in outputs.iter().enumerate() {
            let fd = (plus[k] - minus[k]) / (2.0 * h);
            let scale = fd.abs().max(1e-9);
            assert!((got[k] - fd).abs() <= 1e-6 * scale + 1e-9, "d {name}/d {input}: {} vs central difference {fd}", got[k]);
        }
        // Its own tension falls and length grows one for one; the others are untouched.
        assert!(got[j - 1] < -1e3 && (got[3 + j - 1] - 1.0).abs() < 1e-12, "{got:?}");
    }
    // Linear in the seed, summed over knowns.
    let (_, a) = dd(&f, &["winch1.tension"], &["winch1.payout", "winch2.payout"], &[2.0, 5.0]);
    let (_, b) = dd(&f, &["winch1.tension"], &["winch1.payout"], &[1.0]);
    assert!((a[0] - 2.0 * b[0]).abs() <= 1e-9 * b[0].abs());
    // With the limits on, the drum holds the length at a payout's change:
    // both the derivative and Set/Get say so.
    let g = Fmu::new("dd-limits");
    g.init_with(&[("wind.onset", Val::R(0.0))]);
    let mut t = 0.0;
    g.run(&mut t, 0.01, 80);
    let (s, got) = dd(&g, &["winch1.length", "winch1.tension"], &["winch1.payout"], &[1.0]);
    assert_eq!(s, Fmi2Status::Ok);
    let before = [g.real("winch1.length"), g.real("winch1.tension")];
    assert_eq!(g.set1("winch1.payout", Val::R(0.5)), Fmi2Status::Ok);
    assert_eq!([g.real("winch1.length"), g.real("winch1.tension")], before);
    assert_eq!(got, vec![0.0, 0.0]);
    // It follows within the drum's speed (2 m/s; the PID then takes some back).
    let mut last = before[0];
    for _ in 0..100 {
        g.run(&mut t, 0.01, 1);
        let l = g.real("winch1.length");
        assert!((l - last).abs() <= 2.0 * 0.01 * (1.0 + 1e-9), "{l} after {last} in 10 ms");
        last = l;
    }
    assert!(last > before[0] + 0.05, "the drum paid out {} m", last - before[0]);
}

#[test]
fn a_derivative_of_or_by_what_is_no_output_or_no_input_is_an_error_naming_it() {
    let f = Fmu::new("dd-bad");
    f.init();
    let (s, _) = dd(&f, &["winch1.tension"], &["wind.speed"], &[1.0]);
    assert_eq!(s, Fmi2Status::Error);
    f.assert_logged(Fmi2Status::Error, &["wind.speed", "not an input"]);
    let g = Fmu::new("dd-bad-unknown");
    g.init();
    let (s, _) = dd(&g, &["winch1.payout"], &["winch1.payout"], &[1.0]);
    assert_eq!(s, Fmi2Status::Error);
    g.assert_logged(Fmi2Status::Error, &["winch1.payout", "not an output"]);
    let h = Fmu::new("dd-bad-ref");
    h.init();
    let mut out = 0.0;
    // SAFETY: one reference each way.
    let s = fmi2GetDirectionalDerivative(h.c, [vr("winch1.tension")].as_ptr(), 1, [9999].as_ptr(), 1, [1.0].as_ptr(), &mut out);
    assert_eq!(s, Fmi2Status::Error);
    h.assert_logged(Fmi2Status::Error, &["9999"]);
    let k = Fmu::new("dd-null");
    k.init();
    // SAFETY: a null seed with one known: the FMU must refuse it, not read it.
    let s = fmi2GetDirectionalDerivative(k.c, [vr("winch1.tension")].as_ptr(), 1, [vr("winch1.payout")].as_ptr(), 1, null(), &mut out);
    assert_eq!(s, Fmi2Status::Error);
}
