//! The checked-in modelDescription.xml must be what the variable table generates.

use tethered_aerostat::fmu::variables::{self, Variant};
use tethered_aerostat::fmu::model_description;

#[test]
fn checked_in_model_description_matches_the_code() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription/modelDescription.xml");
    let on_disk = std::fs::read_to_string(path).expect("modelDescription/modelDescription.xml is checked in");
    assert!(
        on_disk == model_description::xml(Variant::PAPER),
        "modelDescription/modelDescription.xml differs from the variable table in src/fmu/variables.rs; \
         regenerate it with `cargo run --release --bin build_fmu -- --update-model-description` and commit it"
    );
}

#[test]
fn guid_follows_the_variable_list() {
    let g = Variant::PAPER.guid();
    assert_eq!(g.len(), 38, "{g}");
    assert!(model_description::xml(Variant::PAPER).contains(&format!("guid=\"{g}\"")));
    // Any change to a name, type, causality, variability, unit or start value
    // changes the canonical text, and so the GUID.
    let text = Variant::PAPER.canonical();
    let renamed = text.replacen("winch1.payout", "winch1.payout_m", 1);
    let restarted = text.replacen("|Some(\"5.0\")", "|Some(\"5.5\")", 1);
    assert_ne!(renamed, text);
    assert_ne!(restarted, text);
    assert_ne!(variables::guid_of(&renamed), g);
    assert_ne!(variables::guid_of(&restarted), g);
}

#[test]
fn readme_lists_every_fmi_variable() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).expect("README.md");
    let missing: Vec<_> = Variant::PAPER.table().iter().map(|v| v.name).filter(|n| !readme.contains(&format!("| `{n}` |"))).collect();
    assert!(missing.is_empty(), "README.md's variable table lacks {missing:?}");
}
