//! The requirements loader of `optimize`: raw bytes (first byte even) or the shipped
//! cases/requirements.json with structure-aware mutations (first byte odd). Valid requirements
//! go on to a tiny NSGA-II run (population 4, 2 generations) and the generated baseline and
//! compromise designs are validated and expanded; bit 1 of the first byte sets `hold_nominal`,
//! bit 2 adds the structural constraints of cases/requirements-dynamics.json, bit 3 its `search`.
//! Never a panic; the JSON has no NaN/Inf; plausibility warnings are never empty or NaN.
#![no_main]
use arbitrary::Unstructured;
use flapmodal::optimize::actuator::{optimize_actuator, Requirements};
use flapmodal::optimize::nsga2::Nsga2Settings;
use flapmodal_fuzz::{check_error, check_json_finite, FILE};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&first, rest)) = data.split_first() else {
        return;
    };
    let text = if first % 2 == 0 {
        match std::str::from_utf8(rest) {
            Ok(t) => t.to_string(),
            Err(_) => return,
        }
    } else {
        let mut u = Unstructured::new(rest);
        let mut v: serde_json::Value =
            serde_json::from_str(flapmodal_fuzz::SHIPPED_REQUIREMENTS).expect("shipped");
        // Bit 1 of the first byte holds K and ψ exactly (the one-parameter family search).
        if first & 2 != 0 {
            v["hold_nominal"] = true.into();
        }
        // Bit 2 adds the `structural` section of cases/requirements-dynamics.json (its modal
        // and stress constraints evaluated on every design; its cycle objectives, about a
        // second per design, are left out to keep the target fast), mutated like the rest;
        // bit 3 adds its `search` section.
        if first & 12 != 0 {
            let dynamics: serde_json::Value =
                serde_json::from_str(include_str!("../../cases/requirements-dynamics.json"))
                    .expect("shipped");
            if first & 4 != 0 {
                let mut structural = dynamics["structural"].clone();
                structural["objectives"] = serde_json::json!([]);
                v["structural"] = structural;
            }
            if first & 8 != 0 {
                v["search"] = dynamics["search"].clone();
            }
        }
        if flapmodal_fuzz::mutate(&mut v, &mut u).is_err() {
            return;
        }
        serde_json::to_string(&v).expect("serialise")
    };
    let requirements = match Requirements::from_json_str(&text, FILE) {
        Ok(r) => r,
        Err(e) => return check_error(&e, FILE),
    };
    for w in requirements.warnings() {
        assert!(!w.is_empty() && !w.contains("NaN"), "{w}");
    }
    let settings = Nsga2Settings {
        population: 4,
        generations: 2,
        seed: u64::from(first),
        ..Default::default()
    };
    let optimization = match optimize_actuator(&requirements, FILE, &settings, None) {
        Ok(o) => o,
        Err(e) => return check_error(&e, FILE),
    };
    let json: serde_json::Value =
        serde_json::from_str(&flapmodal::report::to_json(&optimization)).expect("JSON");
    check_json_finite(&json, "$");
    for d in [
        optimization.baseline().to_design(&requirements, "b"),
        optimization.compromise().to_design(&requirements, "c"),
    ] {
        match d.validate(FILE).and_then(|()| d.expand_actuator(FILE)) {
            Ok(_) => {}
            Err(e) => check_error(&e, FILE),
        }
    }
});
