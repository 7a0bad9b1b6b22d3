//! The flapping-cycle analysis on the shipped baseline actuator — or the shipped bench-top
//! rocker (no wing, a plain pin at D), or the baseline with its wing or its compliant segment
//! removed — whose `actuator` section (drive, flapping frequency, segment, wing, aerodynamics,
//! gravity, payloads) carries 1–4 structure-aware mutations: parse → validate → expand → rigid inverse dynamics → kineto-elastodynamics on a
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
const BENCHTOP: &str = include_str!("../../cases/benchtop-rocker.json");

fuzz_target!(|data: &[u8]| {
    // The starting design from the input's last byte (so most of the corpus keeps its meaning):
    // 5 the bench-top rocker, 6 the baseline without its wing, 7 without its segment.
    let start = data.last().map_or(0, |b| b % 8);
    let mut u = Unstructured::new(data);
    let text = if start == 5 { BENCHTOP } else { BASELINE };
    let mut v: Value = serde_json::from_str(text).expect("shipped case parses");
    if let Some(act) = v["actuator"].as_object_mut() {
        match start {
            6 => {
                act.remove("wing");
            }
            7 => {
                act.remove("compliant_segment");
            }
            _ => {}
        }
    }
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
