//! Arbitrary bytes → design loader, validation, actuator expansion, meshing and assembly
//! (and the dense analysis when the mesh is tiny). Must never panic; every error must be an
//! input error naming the file.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        flapmodal_fuzz::check_design_text(text, 40);
    }
});
