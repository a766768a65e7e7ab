//! Coverage-guided fuzzing of serialised FMU states: the input bytes are handed
//! to fmi2DeSerializeFMUstate as they are; a state that is accepted is restored,
//! stepped, read and serialised again, with the driver's invariants.
#![no_main]

#[path = "../../tests/fmi2_driver/mod.rs"]
mod fmi2_driver;

use tethered_aerostat as _;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Err(e) = fmi2_driver::run_state_bytes(data) {
        panic!("{e}");
    }
});
