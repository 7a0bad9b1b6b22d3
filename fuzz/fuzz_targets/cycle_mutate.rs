//! The flapping-cycle analysis on the shipped baseline actuator whose `actuator` section (drive,
//! flapping frequency, segment, wing, aerodynamics, gravity) carries 1–4 structure-aware
//! mutations: parse → validate → expand → rigid inverse dynamics → kineto-elastodynamics on a
//! coarse setting (few steps and model angles, so each input runs in well under a second) →
//! JSON. Never a panic; never a NaN/Inf in the result; errors are input errors naming the file.
#![no_main]
use arbitrary::Unstructured;
use flapmodal::design::Design;
use flapmodal::dynamics::{cycle, CycleOptions};
use flapmodal_fuzz::{check_error, check_json_finite, mutate, FILE};
use libfuzzer_sys::fuzz_target;
use serde_json::{json, Value};

const BASELINE: &str = include_str!("../../cases/baseline.json");

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let mut v: Value = serde_json::from_str(BASELINE).expect("shipped case parses");
    // Optional sections the shipped case leaves out, so the mutations reach them too.
    if u.arbitrary::<bool>().unwrap_or(false) {
        v["actuator"]["aerodynamics"] =
            json!({ "air_density": 1.225, "normal_force_coefficient": 3.4, "forward_speed": 0.0 });
    }
    if u.arbitrary::<bool>().unwrap_or(false) {
        v["loads"] = json!({ "gravity": [0.0, 0.0, -9.81] });
    }
    if mutate(&mut v["actuator"], &mut u).is_err() {
        return;
    }
    let design = match Design::from_json_str(&v.to_string(), FILE) {
        Ok(d) => d,
        Err(e) => return check_error(&e, FILE),
    };
    let mut options = CycleOptions {
        periods: 2,
        steps_per_period: 24,
        ..CycleOptions::default()
    };
    options.flexible.model_angles = 6;
    options.flexible.basis_angles = 3;
    options.flexible.mode_angles = 1;
    options.flexible.modes_per_angle = 3;
    match cycle(&design, FILE, &options) {
        Ok(a) => {
            let json = serde_json::to_value(&a.result).expect("serialises");
            check_json_finite(&json, "cycle");
        }
        Err(e) => check_error(&e, FILE),
    }
});
