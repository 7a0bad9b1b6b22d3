//! The harmonic-response pipeline on small generated structures with a `harmonic` section
//! (force/moment, base acceleration, base rotation, and refused sections): parse → validate →
//! mesh → assemble → modes → modal superposition and direct solve → JSON. Never a panic; never
//! a NaN/Inf in the result; errors are input errors naming the file.
#![no_main]
use flapmodal::design::Design;
use flapmodal::harmonic::{self, FrfOptions, Method};
use flapmodal_fuzz::{check_error, check_json_finite, SmallModel, FILE};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|model: SmallModel| {
    let text = model.to_json();
    let design = match Design::from_json_str(&text, FILE) {
        Ok(d) => d,
        Err(e) => return check_error(&e, FILE),
    };
    for method in [Method::Modal, Method::Direct] {
        match harmonic::analyze_design(&design, FILE, &FrfOptions { method }) {
            Ok(a) => {
                let json: serde_json::Value =
                    serde_json::to_value(&a.result).expect("serialises");
                check_json_finite(&json, "frf");
            }
            Err(e) => check_error(&e, FILE),
        }
    }
});
