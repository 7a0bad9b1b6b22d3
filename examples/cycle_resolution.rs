//! The search's cycle resolution against the full `cycle` analysis on five designs of the
//! K = 1.1, ψ = 50° family of cases/requirements-dynamics.json (crank ratio 0.18…0.34, the
//! longest segment that fits): for each `structural.cycle` setting given as a JSON argument,
//! the mean wall time per design and the largest relative change of the three cycle
//! quantities. Prints; no assertions.
//!
//! `cargo run --release --example cycle_resolution -- '{}' '{"model_angles": 18}'`

use flapmodal::optimize::actuator::evaluate::{Resolution, StructuralEvaluator};
use flapmodal::optimize::actuator::{ActuatorProblem, Requirements};
use std::time::Instant;

fn main() {
    let text = std::fs::read_to_string("cases/requirements-dynamics.json").unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["structural"] = serde_json::json!({"objectives": [
        {"quantity": "max_deformation", "sense": "min"},
        {"quantity": "angular_velocity_std", "sense": "min"},
        {"quantity": "peak_drive_torque", "sense": "min"}]});
    let r = Requirements::from_json_str(&v.to_string(), "req").unwrap();
    let p = ActuatorProblem::new(&r, "req").unwrap();
    let mut xs = Vec::new();
    for ratio in [0.18, 0.22, 0.26, 0.30, 0.34] {
        let Some(x) = p.full_design(&[ratio, 0.02]) else {
            println!("{ratio}: none");
            continue;
        };
        let l = (x[2] * 0.03 / 0.85 * (1.0 - 1e-9)).min(0.04);
        xs.push([x[0], x[1], x[2], l]);
    }
    let args: Vec<String> = std::env::args().collect();
    let settings: Vec<serde_json::Value> = args[1..]
        .iter()
        .map(|a| serde_json::from_str(a).unwrap())
        .collect();
    let mut fulls = Vec::new();
    for x in &xs {
        let plan = r.structural_plan("req").unwrap().unwrap();
        let e = StructuralEvaluator::new(&r, "req", plan).unwrap();
        let t = Instant::now();
        let q = e.cycle_quantities(*x, Resolution::Full).unwrap();
        println!(
            "x {:?} full {:.3} s: def {:.4e} std {:.3} torque {:.4e}",
            x,
            t.elapsed().as_secs_f64(),
            q.max_deformation_m,
            q.angular_velocity_std_deg_s,
            q.peak_drive_torque_nm
        );
        fulls.push(q);
    }
    for s in &settings {
        let mut v2 = v.clone();
        v2["structural"]["cycle"] = s.clone();
        let r2 = Requirements::from_json_str(&v2.to_string(), "req").unwrap();
        let plan = r2.structural_plan("req").unwrap().unwrap();
        let e = StructuralEvaluator::new(&r2, "req", plan).unwrap();
        let mut worst = [0.0f64; 3];
        let mut time = 0.0;
        for (x, f) in xs.iter().zip(&fulls) {
            let t = Instant::now();
            let q = e.cycle_quantities(*x, Resolution::Search).unwrap();
            time += t.elapsed().as_secs_f64();
            let rel = |a: f64, b: f64| ((a - b) / b).abs();
            worst[0] = worst[0].max(rel(q.max_deformation_m, f.max_deformation_m));
            worst[1] = worst[1].max(rel(
                q.angular_velocity_std_deg_s,
                f.angular_velocity_std_deg_s,
            ));
            worst[2] = worst[2].max(rel(q.peak_drive_torque_nm, f.peak_drive_torque_nm));
        }
        println!(
            "{s}: {:.1} ms/design, worst rel def {:.2e} std {:.2e} torque {:.2e}",
            1e3 * time / xs.len() as f64,
            worst[0],
            worst[1],
            worst[2]
        );
    }
}
