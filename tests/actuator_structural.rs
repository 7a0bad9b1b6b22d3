//! The requirements' `structural` section inside the actuator optimisation: errors naming the
//! key, the exact hypervolume of more than two objectives against inclusion–exclusion, the
//! compromise rule, and a modal constraint that binds (the geometry-only knee violates
//! `frequency_hz ≥ 40 Hz`; every design of the constrained front meets it when re-analysed
//! independently by `analyze`, and the in-loop values agree with that analysis), with the
//! same front for 1 and 2 threads.

use flapmodal::modal::{self, AnalysisOptions};
use flapmodal::optimize::actuator::{
    compromise_programming_index, optimize_actuator, ActuatorOptimization, Requirements,
};
use flapmodal::optimize::{hypervolume, hypervolume_2d, Nsga2Settings};
use flapmodal::Error;

const REQUIREMENTS: &str = "cases/requirements.json";

fn with(edit: impl FnOnce(&mut serde_json::Value)) -> Result<Requirements, Error> {
    let text = std::fs::read_to_string(REQUIREMENTS).expect("shipped requirements");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    edit(&mut v);
    Requirements::from_json_str(&v.to_string(), "req.json")
}

fn bad_path(section: serde_json::Value) -> String {
    match with(|v| v["structural"] = section) {
        Err(Error::Invalid { path, .. }) => path,
        Err(Error::Json { path, .. }) => path,
        other => panic!("expected an error, got {other:?}"),
    }
}

#[test]
fn structural_errors_name_the_key() {
    use serde_json::json;
    let c = |c: serde_json::Value| json!({ "constraints": [c] });
    assert_eq!(
        bad_path(c(
            json!({"quantity": "frequency_hz", "mode": 0, "min": 20.0})
        )),
        "structural.constraints[0].mode"
    );
    assert_eq!(
        bad_path(c(
            json!({"quantity": "frequency_hz", "mode": 99, "min": 20.0})
        )),
        "structural.constraints[0].mode"
    );
    assert_eq!(
        bad_path(c(json!({"quantity": "frequency_hz", "min": 20.0}))),
        "structural.constraints[0].mode"
    );
    assert_eq!(
        bad_path(c(json!({"quantity": "frequency_hz", "mode": 1}))),
        "structural.constraints[0]"
    );
    assert_eq!(
        bad_path(c(
            json!({"quantity": "frequency_hz", "mode": 1, "min": 30.0, "max": 20.0})
        )),
        "structural.constraints[0].min"
    );
    assert_eq!(
        bad_path(c(json!({"quantity": "resonance_margin", "min": 0.1}))),
        "structural.constraints[0].harmonics"
    );
    assert_eq!(
        bad_path(c(
            json!({"quantity": "max_stress", "part": "wing", "max_fraction_of_allowable": 0.8})
        )),
        "structural.constraints[0].part"
    );
    assert_eq!(
        bad_path(c(
            json!({"quantity": "max_stress", "part": "compliant segment", "max": 1e9})
        )),
        "structural.constraints[0].max_fraction_of_allowable"
    );
    assert_eq!(
        bad_path(c(
            json!({"quantity": "peak_drive_torque", "mode": 1, "max": 1.0})
        )),
        "structural.constraints[0].mode"
    );
    assert_eq!(
        bad_path(
            json!({ "objectives": [{"quantity": "max_deformation", "part": "wing", "sense": "min"}] })
        ),
        "structural.objectives[0].part"
    );
    assert_eq!(
        bad_path(json!({ "cycle": { "model_angles": 2 } })),
        "structural.cycle.model_angles"
    );
    assert_eq!(
        bad_path(json!({ "stroke_angles": 1 })),
        "structural.stroke_angles"
    );
    // Closed sets: an unknown quantity, sense or over is a parse error at its key.
    let p = bad_path(c(json!({"quantity": "frequency", "mode": 1, "min": 1.0})));
    assert!(p.contains("structural.constraints[0]"), "{p}");
    let p = bad_path(
        json!({ "objectives": [{"quantity": "damping_ratio", "mode": 1, "sense": "up"}] }),
    );
    assert!(p.contains("structural.objectives[0]"), "{p}");
    let p = bad_path(c(
        json!({"quantity": "frequency_hz", "mode": 1, "min": 1.0, "over": "cycle"}),
    ));
    assert!(p.contains("structural.constraints[0]"), "{p}");
}

#[test]
fn hypervolume_of_three_objectives_is_the_union_of_boxes() {
    // Inclusion–exclusion by hand, reference (4, 4, 4): box of (1, 2, 3) is 3·2·1 = 6, of
    // (2, 1, 2) is 2·3·2 = 12, their intersection [2,4]×[2,4]×[3,4] is 2·2·1 = 4: union 14.
    let hv = hypervolume(
        &[vec![1.0, 2.0, 3.0], vec![2.0, 1.0, 2.0]],
        &[4.0, 4.0, 4.0],
    )
    .unwrap();
    assert!((hv - 14.0).abs() < 1e-12, "{hv}");
    // A dominated point and one outside the reference add nothing.
    let hv2 = hypervolume(
        &[
            vec![1.0, 2.0, 3.0],
            vec![2.0, 1.0, 2.0],
            vec![3.0, 3.0, 3.0],
            vec![0.0, 0.0, 5.0],
        ],
        &[4.0, 4.0, 4.0],
    )
    .unwrap();
    assert!((hv2 - 14.0).abs() < 1e-12, "{hv2}");
    // Four objectives: a single point's box is the product of its sides.
    let hv4 = hypervolume(&[vec![0.5, 0.25, 0.0, 0.9]], &[1.0, 1.0, 1.0, 1.0]).unwrap();
    assert!((hv4 - 0.5 * 0.75 * 1.0 * 0.1).abs() < 1e-15);
    // Two objectives: the same as the exact sweep.
    let pts = [[0.1, 0.9], [0.4, 0.5], [0.8, 0.2]];
    let v: Vec<Vec<f64>> = pts.iter().map(|p| p.to_vec()).collect();
    let a = hypervolume(&v, &[1.0, 1.0]).unwrap();
    assert!((a - hypervolume_2d(&pts, [1.0, 1.0])).abs() < 1e-15);
    assert!(hypervolume(&[vec![1.0, 2.0]], &[1.0, 1.0, 1.0]).is_err());
}

#[test]
fn compromise_of_many_objectives_is_nearest_the_ideal_point() {
    // Normalised: (0, 1, 1) → √2, (1, 0, 0) → 1, (0.5, 0.5, 0.5) → √0.75: the third.
    let pts = vec![
        vec![0.0, 10.0, 5.0],
        vec![2.0, 0.0, 1.0],
        vec![1.0, 5.0, 3.0],
    ];
    assert_eq!(compromise_programming_index(&pts), Some(2));
}

fn settings() -> Nsga2Settings {
    Nsga2Settings {
        population: 32,
        generations: 20,
        seed: 3,
        ..Default::default()
    }
}

fn run(r: &Requirements, threads: usize) -> ActuatorOptimization {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool")
        .install(|| optimize_actuator(r, "req.json", &settings(), None).expect("optimisation runs"))
}

/// Mode 1 of a front design by the full `analyze` path (Sturm-checked sparse solver).
fn analyzed_mode_1(r: &Requirements, o: &ActuatorOptimization, i: usize) -> f64 {
    let design = o.front[i].to_design(r, &o.front_design_name(i));
    let options = AnalysisOptions {
        modes: Some(3),
        ..Default::default()
    };
    modal::analyze_design(&design, "front", &options)
        .expect("front design analyses")
        .result
        .modes[0]
        .frequency_hz
}

#[test]
fn a_frequency_constraint_binds_and_the_front_meets_it_in_the_full_analysis() {
    const MIN_HZ: f64 = 40.0;
    let plain = with(|_| {}).expect("shipped requirements");
    let free = run(&plain, 2);
    // The geometry-only compromise (the shipped `optimized.json` sits at 36.4 Hz) flaps below
    // the bound: the constraint has something to do.
    let knee_hz = analyzed_mode_1(&plain, &free, free.compromise_index);
    assert!(knee_hz < MIN_HZ, "unconstrained compromise at {knee_hz} Hz");

    let constrained = with(|v| {
        v["structural"] = serde_json::json!({
            "constraints": [ { "quantity": "frequency_hz", "mode": 1, "min": MIN_HZ } ],
            "objectives": [ { "quantity": "frequency_hz", "mode": 1, "sense": "max" } ]
        })
    })
    .expect("valid structural section");
    let one = run(&constrained, 1);
    let two = run(&constrained, 2);
    assert_eq!(one, two, "same seed, same front for 1 and 2 threads");
    assert_eq!(one.objective_names.len(), 3);
    assert!(one.hypervolume.is_some());
    let k = one
        .structural_quantity_names
        .iter()
        .position(|n| n == "frequency_hz[mode 1]")
        .expect("quantity column");
    for (i, f) in one.front.iter().enumerate() {
        let full = analyzed_mode_1(&constrained, &one, i);
        assert!(
            full >= MIN_HZ,
            "front design {i} at {full} Hz in the full analysis"
        );
        // The front carries the modes converged to FAST_TOLERANCE (tests/fast_modal.rs:
        // 1e-9 against analyze), the search's (SEARCH_TOLERANCE) are kept beside them (1e-5).
        let rel = ((f.structural[k] - full) / full).abs();
        assert!(
            rel <= 1e-9,
            "design {i}: front {} Hz, analyze {full} Hz",
            f.structural[k]
        );
        let rel = ((f.structural_search[k] - full) / full).abs();
        assert!(
            rel <= 1e-5,
            "design {i}: search {} Hz, analyze {full} Hz",
            f.structural_search[k]
        );
    }
    let v = one
        .front_verification
        .as_ref()
        .expect("modal terms are verified");
    assert!(v.search.is_none(), "no cycle quantity");
    assert_eq!(v.errors.len(), 1);
    assert!(v.errors[0].max_relative_error <= 1e-5, "{v:?}");
    // The front moved: the constrained compromise is another design.
    let moved = one.compromise().x() != free.compromise().x();
    assert!(moved, "the compromise did not move");
}

/// A search resolution coarser than the default cycle model gets a warning naming the key
/// (the resolution study in benches/README.md measured 12–18 model angles or a smaller basis
/// changing the largest deformation by 20 % to orders of magnitude); the default resolution,
/// and coarse settings without any cycle quantity, get none.
#[test]
fn coarse_cycle_search_resolution_is_warned() {
    use serde_json::json;
    let objective = json!([{ "quantity": "max_deformation", "sense": "min" }]);
    let coarse = with(|v| {
        v["structural"] = json!({ "objectives": objective, "cycle": { "model_angles": 12 } })
    })
    .expect("valid requirements");
    let warnings = coarse.warnings();
    assert!(
        warnings
            .iter()
            .any(|w| w.starts_with("structural.cycle.model_angles: 12")),
        "{warnings:?}"
    );
    let default =
        with(|v| v["structural"] = json!({ "objectives": objective })).expect("valid requirements");
    assert!(
        !default
            .warnings()
            .iter()
            .any(|w| w.contains("structural.cycle")),
        "{:?}",
        default.warnings()
    );
    let modal_only = with(|v| {
        v["structural"] = json!({
            "objectives": [{ "quantity": "frequency_hz", "mode": 1, "sense": "max" }],
            "cycle": { "model_angles": 12 }
        })
    })
    .expect("valid requirements");
    assert!(
        !modal_only
            .warnings()
            .iter()
            .any(|w| w.contains("structural.cycle")),
        "{:?}",
        modal_only.warnings()
    );
}
