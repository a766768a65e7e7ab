//! Coverage-guided fuzzing of FMI 2.0 call sequences: the input bytes are
//! decoded into up to 96 calls with arguments (tests/fmi2_driver), the
//! invariants are checked after each call; a broken one panics (a crash).
#![no_main]

#[path = "../../tests/fmi2_driver/mod.rs"]
mod fmi2_driver;

use tethered_aerostat as _;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Err(e) = fmi2_driver::run(data) {
        panic!("{e}");
    }
});
