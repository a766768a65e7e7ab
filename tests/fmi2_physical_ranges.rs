//! No input makes the FMU lie: every physical parameter has a declared range
//! a real system could have, and an initial equilibrium no real antenna has
//! is refused with a message that names the cause, before any output is
//! served (issue 13, part 1).

mod fmi2_common;

use fmi2_common::*;
use tethered_aerostat::fmi2::types::*;
use tethered_aerostat::fmu::variables::{Causality, VarType, Variant};

/// Regression: `leash.youngs_modulus = 1e-300` was accepted, and
/// `aerostat.z` then read as +inf with fmi2OK in initialisation mode and
/// after it; 1 Pa put the aerostat at 1.3e10 m, a 1e-100 m leash at 2.6e196 m.
#[test]
fn regression_a_vanishing_leash_modulus_is_refused_not_served_as_inf() {
    for (name, v) in [("leash.youngs_modulus", 1e-300), ("leash.youngs_modulus", 1.0), ("leash.diameter", 1e-100), ("leash.diameter", 1e-300)] {
        let f = Fmu::new("soft-leash");
        assert_eq!(f.set1(name, Val::R(v)), Fmi2Status::Error, "{name} = {v}");
        f.assert_logged(Fmi2Status::Error, &[name, "must be in"]);
    }
}

/// Inside the declared ranges, a leash that cannot hold the aerostat (the
/// softest rope at the thinnest diameter) is still no equilibrium: refused at
/// the first output and at fmi2ExitInitializationMode, naming the leash.
#[test]
fn a_leash_too_soft_for_its_aerostat_is_refused_before_any_output() {
    let f = Fmu::new("too-soft");
    assert_eq!(f.set(&[("leash.youngs_modulus", Val::R(1e8)), ("leash.diameter", Val::R(1e-3))]), Fmi2Status::Ok);
    assert_eq!(fmi2SetupExperiment(f.c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0), Fmi2Status::Ok);
    assert_eq!(fmi2EnterInitializationMode(f.c), Fmi2Status::Ok);
    let mut z = 0.0;
    // SAFETY: one reference, one value.
    let s = unsafe { fmi2GetReal(f.c, [vr("aerostat.z")].as_ptr(), 1, &mut z) };
    assert_eq!(s, Fmi2Status::Error, "aerostat.z = {z} served");
    f.assert_logged(Fmi2Status::Error, &["leash too soft to hold the aerostat", "leash.youngs_modulus"]);
    let g = Fmu::new("too-soft-exit");
    assert_eq!(g.set(&[("leash.youngs_modulus", Val::R(1e8)), ("leash.diameter", Val::R(1e-3))]), Fmi2Status::Ok);
    assert_eq!(fmi2SetupExperiment(g.c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0), Fmi2Status::Ok);
    assert_eq!(fmi2EnterInitializationMode(g.c), Fmi2Status::Ok);
    assert_eq!(fmi2ExitInitializationMode(g.c), Fmi2Status::Error);
    g.assert_logged(Fmi2Status::Error, &["leash too soft"]);
}

/// An RK4 step beyond the stability limit of the stiffest element is refused
/// at initialisation (it would only diverge), with the limit in the message.
#[test]
fn an_rk4_step_beyond_the_meshs_stability_limit_is_refused_at_initialisation() {
    let f = Fmu::new("fine-leash");
    assert_eq!(f.set(&[("leash.elements", Val::I(50))]), Fmi2Status::Ok);
    assert_eq!(fmi2SetupExperiment(f.c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0), Fmi2Status::Ok);
    assert_eq!(fmi2EnterInitializationMode(f.c), Fmi2Status::Ok);
    assert_eq!(fmi2ExitInitializationMode(f.c), Fmi2Status::Error);
    f.assert_logged(Fmi2Status::Error, &["solver.step", "stability limit", "ROS2"]);
    // With a step under the limit the same mesh runs.
    let g = Fmu::new("fine-leash-short-step");
    g.init_with(&[("leash.elements", Val::I(50)), ("solver.step", Val::R(2e-4))]);
    let mut t = 0.0;
    g.run(&mut t, 0.01, 20);
    assert!(g.outputs().iter().all(|v| v.is_finite()));
}

/// One run with `values`: either it starts and runs `steps` steps of 10 ms
/// with finite outputs at every step, or it is refused (at the Set, at
/// initialisation or at the first read) with an error naming a variable or
/// the cause. Returns whether it ran.
fn runs_or_is_refused_clearly(values: &[(&str, Val)], steps: usize) -> bool {
    let f = Fmu::new("range");
    let names: Vec<&str> = values.iter().map(|(n, _)| *n).collect();
    let refused = |f: &Fmu, stage: &str| {
        let errors: Vec<_> = f.lines().into_iter().filter(|l| l.status == Fmi2Status::Error as i32).collect();
        let clear = errors.iter().any(|l| {
            let m = &l.message;
            names.iter().any(|n| m.contains(n)) || ["too soft", "cannot", "stability limit", "lift", "inside the winch circle", "off the domain", "taut", "equilibrium"].iter().any(|c| m.contains(c))
        });
        assert!(clear, "{values:?} refused at {stage} without a clear message: {errors:?}");
        false
    };
    if f.set(values) != Fmi2Status::Ok {
        return refused(&f, "fmi2Set*");
    }
    if fmi2SetupExperiment(f.c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0) != Fmi2Status::Ok || fmi2EnterInitializationMode(f.c) != Fmi2Status::Ok {
        return refused(&f, "setup");
    }
    if fmi2ExitInitializationMode(f.c) != Fmi2Status::Ok {
        return refused(&f, "fmi2ExitInitializationMode");
    }
    let outs = output_vrs();
    let mut values_out = vec![0.0; outs.len()];
    for k in 0..steps {
        assert_eq!(f.step(k as f64 * 0.01, 0.01), Fmi2Status::Ok, "{values:?}: step {k} failed: {:?}", f.lines().last());
        // SAFETY: arrays of the given length.
        let s = unsafe { fmi2GetReal(f.c, outs.as_ptr(), outs.len(), values_out.as_mut_ptr()) };
        assert_eq!(s, Fmi2Status::Ok, "{values:?}: outputs at step {k}: {:?}", f.lines().last());
        assert!(values_out.iter().all(|v| v.is_finite()), "{values:?}: non-finite output at step {k}");
    }
    true
}

/// Every parameter with a declared range at its `which` bound (0: min, 1:
/// max), alone and paired with each element count's bounds.
fn every_parameter_at_its_bound(which: usize) -> (usize, usize) {
    let table = Variant::PAPER.table();
    let counts = [("tether.elements", 1), ("tether.elements", 200), ("leash.elements", 1), ("leash.elements", 50)];
    let (mut ran, mut refused) = (0, 0);
    for v in table.iter().filter(|v| v.causality == Causality::Parameter) {
        let (Some(lo), Some(hi)) = v.range else { continue };
        let bound = [lo, hi][which];
        let val = if v.var_type() == VarType::Integer { Val::I(bound as i32) } else { Val::R(bound) };
        let mut cases = vec![vec![(v.name, val)]];
        cases.extend(counts.iter().filter(|(n, _)| *n != v.name).map(|&(n, c)| vec![(v.name, val), (n, Val::I(c))]));
        for case in cases {
            // 1 s of 10 ms steps, shortened where a step costs much more than
            // the default's (an instability shows within a few steps): 0.2 s
            // with 200 elements per tether, one 10 ms step at the finest RK4
            // step (10 000 sub-steps).
            let fine = case.iter().find_map(|&(n, v)| match v {
                Val::R(h) if n == "solver.step" => Some(h),
                _ => None,
            });
            let mut steps = if case.iter().any(|&(n, v)| n == "tether.elements" && matches!(v, Val::I(200))) { 20 } else { 100 };
            if let Some(h) = fine {
                steps = steps.min(((h / 1e-3) * 100.0).ceil() as usize).max(1);
            }
            if runs_or_is_refused_clearly(&case, steps) { ran += 1 } else { refused += 1 }
        }
    }
    println!("at the {} bounds: {ran} runs ran (up to 1 s) with finite outputs, {refused} were refused with a clear error", ["min", "max"][which]);
    (ran, refused)
}

#[test]
fn long_every_physical_parameter_at_its_declared_min_runs_or_is_refused_clearly() {
    let (ran, refused) = every_parameter_at_its_bound(0);
    assert!(ran > 50 && refused > 5, "{ran} ran, {refused} refused");
}

#[test]
fn long_every_physical_parameter_at_its_declared_max_runs_or_is_refused_clearly() {
    let (ran, refused) = every_parameter_at_its_bound(1);
    assert!(ran > 50 && refused > 5, "{ran} ran, {refused} refused");
}
