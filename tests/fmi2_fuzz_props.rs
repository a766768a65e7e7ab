//! The fuzz targets' invariants as a property test on stable Rust: proptest
//! feeds random byte strings to the same decoder as `fuzz/` (tests/fmi2_driver),
//! which turns them into FMI call sequences over the exported C symbols and
//! checks, after every call, a valid status (never fmi2Fatal), no non-finite
//! Real with fmi2OK, Get-after-Set returning the value set, Instantiate's
//! NULL exactly on bad arguments, and clean log lines. Any panic escaping the
//! C API aborts this test binary. See fuzz/README.md.

mod fmi2_driver;

// The C symbols are resolved against the crate's rlib.
use tethered_aerostat as _;

use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 384, max_shrink_iters: 2000, ..ProptestConfig::default() })]

    #[test]
    fn random_fmi_call_sequences_keep_the_invariants(data in proptest::collection::vec(any::<u8>(), 0..600)) {
        if let Err(e) = fmi2_driver::run(&data) {
            prop_assert!(false, "{e}");
        }
    }

    /// Framed calls weighted towards the stepping state: steps, gets and sets,
    /// FMU states, and the reinitialising macro that leaves the Error state.
    #[test]
    fn weighted_fmi_call_sequences_keep_the_invariants(
        prelude in 2u8..4,
        frames in proptest::collection::vec((weighted_op(), proptest::collection::vec(any::<u8>(), 0..40)), 0..60),
    ) {
        if let Err(e) = fmi2_driver::run_frames(prelude, &frames) {
            prop_assert!(false, "{e}");
        }
    }

    #[test]
    fn mutated_serialised_states_keep_the_invariants(edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..4), cut in any::<prop::sample::Index>(), truncate in any::<bool>()) {
        let mut bytes = valid_state().to_vec();
        for (at, x) in edits {
            let k = at.index(bytes.len());
            // Mostly printable replacements, so the JSON stays JSON-like.
            bytes[k] = if x < 200 { b" 0123456789.-+eE,:[]{}\"truefalsn"[x as usize % 32] } else { x };
        }
        if truncate {
            let n = cut.index(bytes.len() + 1);
            bytes.truncate(n);
        }
        if let Err(e) = fmi2_driver::run_state_bytes(&bytes) {
            prop_assert!(false, "{e}");
        }
    }
}

/// Operation bytes of tests/fmi2_driver (Driver::step), weighted.
fn weighted_op() -> impl Strategy<Value = u8> {
    prop_oneof![
        6 => Just(25u8),                             // fmi2DoStep
        4 => prop::sample::select(vec![8u8, 9, 10]), // fmi2Get{Real,Integer,Boolean}
        4 => prop::sample::select(vec![12u8, 13, 14]), // fmi2Set{Real,Integer,Boolean}
        3 => prop::sample::select(vec![16u8, 17, 18, 19, 20, 21]), // FMU states
        2 => Just(33u8),                             // reset + initialise
        3 => 0u8..33,                                // anything
    ]
}

/// A valid serialised state (1 s of scenario A), made once.
fn valid_state() -> &'static [u8] {
    static S: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    S.get_or_init(|| fmi2_driver::valid_state_bytes(1.0))
}

#[test]
fn unmodified_serialised_state_is_accepted_and_steps() {
    let r = fmi2_driver::run_state_bytes(valid_state()).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.trace.contains("fmi2DoStep(Some(1)"), "the valid state was not stepped:\n{}", r.trace);
}

/// Writes the state fuzz target's seed (run after a change of the state format):
/// `cargo test --test fmi2_fuzz_props -- --ignored write_state_seed`.
#[test]
#[ignore = "writes fuzz/corpus/fmi2_state_bytes/valid_state; run by hand"]
fn write_state_seed() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/fmi2_state_bytes");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("valid_state"), valid_state()).unwrap();
}

/// The corpus seeds in fuzz/corpus/fmi2_calls replayed (they are also the
/// fuzzer's starting points), so a checkout without cargo-fuzz still runs them.
#[test]
fn fuzz_seed_corpus_keeps_the_invariants() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/fmi2_calls");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        let data = std::fs::read(&path).unwrap();
        if let Err(e) = fmi2_driver::run(&data) {
            panic!("{}: {e}", path.display());
        }
        n += 1;
    }
    assert!(n >= 5, "only {n} seeds in {}", dir.display());
}

/// The decoder reaches the interesting states: a long run of valid steps.
#[test]
fn driver_steps_an_initialised_instance() {
    // Prelude 2 (one initialised instance), loggingOn 0, then fmi2DoStep on
    // slot 0 at its own time with h from the table, 40 times.
    let mut data = vec![2, 0];
    for _ in 0..40 {
        data.extend_from_slice(&[25, 2, 5, 3, 1, 0]);
    }
    let r = fmi2_driver::run(&data).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.trace.matches("fmi2DoStep(Some(0)").count() >= 40, "{}", r.trace);
    assert!(!r.trace.contains("fmi2Error"), "{}", r.trace);
}
