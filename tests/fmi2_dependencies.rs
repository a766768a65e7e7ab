//! The ModelStructure's declared dependencies are the model's: an output
//! changes at once (without a step) when an input it is declared to depend on
//! changes, and not otherwise. Exactly so with the winch limits off; with
//! them on (the default) the drums hold the tethers' lengths at an input's
//! change, so the lengths and tensions then depend on none: the declared
//! ones are a superset.

mod fmi2_common;

use fmi2_common::*;
use tethered_aerostat::fmi2::types::*;
use tethered_aerostat::fmu::variables::{Causality, Variant};

/// (output index, declared input indices) of the `<Outputs>` section of the
/// checked-in modelDescription.xml (1-based indices, as in the XML).
fn declared_outputs() -> Vec<(usize, Vec<usize>)> {
    let xml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription/modelDescription.xml")).unwrap();
    let section = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
    let attr = |line: &str, name: &str| -> String {
        let key = format!("{name}=\"");
        let start = line.find(&key).unwrap_or_else(|| panic!("{name} missing in {line}")) + key.len();
        line[start..start + line[start..].find('"').unwrap()].to_string()
    };
    section
        .lines()
        .filter(|l| l.contains("<Unknown"))
        .map(|l| (attr(l, "index").parse().unwrap(), attr(l, "dependencies").split_whitespace().map(|d| d.parse().unwrap()).collect()))
        .collect()
}

#[test]
fn each_declared_dependency_is_a_direct_dependency_of_the_model_and_no_other() {
    check_dependencies(false);
}

#[test]
fn with_the_winch_limits_no_output_depends_on_an_undeclared_input() {
    check_dependencies(true);
}

fn check_dependencies(limits: bool) {
    let table = Variant::PAPER.table();
    let declared = declared_outputs();
    assert_eq!(declared.len(), table.iter().filter(|v| v.causality == Causality::Output).count());
    let inputs: Vec<usize> = table.iter().enumerate().filter(|(_, v)| v.causality == Causality::Input).map(|(i, _)| i).collect();
    let outs = output_vrs();
    let f = Fmu::new("deps");
    // Tilted, so that the azimuth moves the desired point too.
    f.init_with(&[("wind.onset", Val::R(0.0)), ("payload.zenith", Val::R(20.0)), ("payload.azimuth", Val::R(10.0)), ("winch.limits", Val::B(limits))]);
    let mut held = 0;
    let mut t = 0.0;
    f.run(&mut t, 0.01, 50); // in wind: every output moving, every tether taut
    let before = f.outputs();
    for &input in &inputs {
        let name = table[input].name;
        let v0 = f.real(name);
        assert_eq!(f.set1(name, Val::R(v0 + 0.5)), Fmi2Status::Ok);
        let after = f.outputs();
        for ((k, &vr), (b, a)) in outs.iter().enumerate().zip(before.iter().zip(&after)) {
            let (index, deps) = &declared[k];
            assert_eq!(*index, vr as usize + 1);
            let depends = deps.contains(&(input + 1));
            let changed = a != b;
            let what = table[vr as usize].name;
            let drum_held = what.ends_with(".length") || what.ends_with(".tension");
            if limits && drum_held {
                // The drums hold every length and tension at any input's change.
                assert!(!changed, "{what} after {name} += 0.5 with the winch limits: {b} -> {a}, the drum must hold it");
                held += usize::from(depends);
                continue;
            }
            assert_eq!(changed, depends, "{what} after {name} += 0.5 (m or deg) without a step: {b} -> {a}, declared dependent: {depends}");
        }
        assert_eq!(f.set1(name, Val::R(v0)), Fmi2Status::Ok);
        assert_eq!(f.outputs(), before, "setting {name} back restores every output");
    }
    // With the limits, each of the 3 lengths and 3 tensions holds at the
    // change of every input it is declared on (its payout, the zenith, the azimuth).
    assert!(!limits || held == 18, "{held} held");
    // Not vacuous: some outputs depend on an input, most on none.
    let dependent = declared.iter().filter(|(_, d)| !d.is_empty()).count();
    // The 3 lengths, 3 tensions, 2 errors and 3 desired coordinates.
    assert!(dependent == 11 && declared.len() > 20, "{dependent} of {}", declared.len());
}
