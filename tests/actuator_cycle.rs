//! Cycle quantities inside the actuator optimisation (cases/requirements-dynamics.json, the
//! K = 1.1, ψ = 50° family): the search's coarse cycle analysis agrees with the `cycle`
//! analysis of the same design within the documented search error, and a cycle constraint
//! binds — every design of the constrained front meets it when re-analysed independently by
//! the full cycle analysis, whose values the front carries.
//!
//! Runtime: each cycle analysis of the 1,162-DOF family model takes about 1.5 s of CPU.

use flapmodal::dynamics::{cycle, CycleOptions};
use flapmodal::optimize::actuator::evaluate::{Resolution, StructuralEvaluator};
use flapmodal::optimize::actuator::structural::SEARCH_ERROR;
use flapmodal::optimize::actuator::{optimize_actuator, ActuatorProblem, Requirements};
use flapmodal::optimize::Nsga2Settings;

const CASE: &str = "cases/requirements-dynamics.json";

fn requirements(structural: serde_json::Value) -> Requirements {
    let text = std::fs::read_to_string(CASE).expect("shipped case");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("json");
    v["structural"] = structural;
    Requirements::from_json_str(&v.to_string(), "req.json").expect("valid")
}

/// The full `cycle` analysis (the command's defaults) of design `x` of the family: the
/// independent computation the tests compare with.
fn full_cycle(r: &Requirements, x: [f64; 4]) -> (f64, f64, f64) {
    let design = r.design_for(x, &r.name);
    let a = cycle(&design, "design.json", &CycleOptions::default()).expect("cycle runs");
    let f = &a.result.flexible;
    (
        f.max_deformation_m,
        f.motion.output_angular_velocity_std_deg_s,
        f.motion.peak_drive_torque_nm,
    )
}

#[test]
fn search_cycle_quantities_agree_with_the_cycle_command_within_the_documented_error() {
    let r = requirements(serde_json::json!({
        "objectives": [
            { "quantity": "max_deformation", "sense": "min" },
            { "quantity": "angular_velocity_std", "sense": "min" },
            { "quantity": "peak_drive_torque", "sense": "min" }
        ]
    }));
    let problem = ActuatorProblem::new(&r, "req.json").expect("problem");
    let plan = r.structural_plan("req.json").unwrap().unwrap();
    let evaluator = StructuralEvaluator::new(&r, "req.json", plan).expect("evaluator");
    // Two members of the family (crank ratio 0.22 and 0.30, the longest segment that fits).
    for ratio in [0.22, 0.30] {
        let x = problem.full_design(&[ratio, 0.02]).expect("family member");
        let x = [
            x[0],
            x[1],
            x[2],
            (x[2] * r.ground / 0.85 * (1.0 - 1e-9)).min(0.04),
        ];
        let search = evaluator
            .cycle_quantities(x, Resolution::Search)
            .expect("search cycle");
        let (def, std, torque) = full_cycle(&r, x);
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(
            rel(search.max_deformation_m, def) <= SEARCH_ERROR,
            "{ratio}: {} vs {def}",
            search.max_deformation_m
        );
        assert!(rel(search.angular_velocity_std_deg_s, std) <= SEARCH_ERROR);
        assert!(rel(search.peak_drive_torque_nm, torque) <= SEARCH_ERROR);
        // The full resolution is the cycle command's analysis itself.
        let full = evaluator.cycle_quantities(x, Resolution::Full).unwrap();
        assert_eq!(full.max_deformation_m, def);
        assert_eq!(full.angular_velocity_std_deg_s, std);
    }
}

#[test]
fn a_deformation_constraint_binds_and_the_front_meets_it_in_the_full_cycle_analysis() {
    let settings = Nsga2Settings {
        population: 8,
        generations: 3,
        seed: 5,
        ..Default::default()
    };
    let free = requirements(serde_json::json!({
        "objectives": [ { "quantity": "max_deformation", "sense": "min" } ]
    }));
    let run_free = optimize_actuator(&free, "req.json", &settings, None).expect("runs");
    let k = run_free
        .structural_quantity_names
        .iter()
        .position(|n| n == "max_deformation")
        .unwrap();
    let values: Vec<f64> = run_free.front.iter().map(|f| f.structural[k]).collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(lo < hi, "the free front spans deformations {lo}..{hi}");
    // A bound inside the free front's span: some free designs break it.
    let bound = 0.5 * (lo + hi);
    let constrained = requirements(serde_json::json!({
        "constraints": [ { "quantity": "max_deformation", "max": bound } ],
        "objectives": [ { "quantity": "max_deformation", "sense": "min" } ]
    }));
    let run = optimize_actuator(&constrained, "req.json", &settings, None).expect("runs");
    let v = run.front_verification.as_ref().expect("verified");
    assert!(v.errors[0].max_relative_error <= SEARCH_ERROR, "{v:?}");
    for (i, f) in run.front.iter().enumerate() {
        let (def, _, _) = full_cycle(&constrained, f.x());
        assert!(def <= bound, "front design {i}: {def} m > {bound} m");
        assert_eq!(f.structural[k], def, "the front carries the full analysis");
    }
}
