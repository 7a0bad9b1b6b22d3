//! The optimiser's fast modal evaluation of the shipped actuator (3 modes) against the full
//! `analyze` path on the same designs, and the wall time of a pop 100 × 100 generations
//! actuator run with a modal constraint and objective (cases/requirements.json with
//! `frequency_hz` of mode 1 ≥ 40 Hz, maximised), on the machine's threads. Best of 3 for the
//! per-design figures; prints a table; no assertions.
//!
//! Then the cycle path: one flapping-cycle analysis of a K = 1.1, ψ = 50° family design
//! (cases/requirements-dynamics.json) at the search's resolution and at the `cycle`
//! command's, on the machine's threads, best of 3.
//!
//! `cargo bench --bench optimize_dynamics` (`OPTIMIZE_BENCH_RUN=0` skips the 100 × 100 run)

use flapmodal::design::Design;
use flapmodal::modal::fast::FastModal;
use flapmodal::modal::{self, AnalysisOptions};
use flapmodal::optimize::actuator::{optimize_actuator, Requirements};
use flapmodal::optimize::Nsga2Settings;
use std::time::Instant;

/// The shortest of `runs` timings of `f` (s), with its last result.
fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..runs {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.expect("at least one run"))
}

fn main() {
    let r = Requirements::load("cases/requirements.json".as_ref()).expect("requirements");
    let designs: Vec<Design> = [
        [0.27, 0.9, 0.72, 0.02],
        [0.3, 0.8, 0.7, 0.024],
        [0.25, 0.95, 0.6, 0.015],
        [0.31, 0.81, 0.77, 0.027],
    ]
    .iter()
    .enumerate()
    .map(|(i, x)| r.design_for(*x, &format!("d{i}")))
    .collect();
    let expanded: Vec<Design> = designs
        .iter()
        .map(|d| d.expand_actuator("bench").unwrap().unwrap().design)
        .collect();
    let options = AnalysisOptions {
        modes: Some(3),
        ..Default::default()
    };
    let (t_full, _) = best_of(3, || {
        for d in &designs {
            modal::analyze_design(d, "bench", &options).expect("analysis");
        }
    });
    let (t_setup, fast) = best_of(3, || {
        FastModal::new(&expanded[0], "bench", 3).expect("fast")
    });
    let reps = 25;
    let mut iterations = 0;
    let (t_fast, _) = best_of(3, || {
        for _ in 0..reps {
            for d in &expanded {
                iterations = fast.evaluate(d, "bench").expect("fast").iterations;
            }
        }
    });
    let n = designs.len() as f64;
    println!(
        "actuator {} DOF, 3 modes, factor nonzeros {}, one thread",
        fast.dofs(),
        fast.factor_nonzeros()
    );
    println!("| path | ms per design |");
    println!("|---|---|");
    println!(
        "| analyze (mesh, assembly, Lanczos + Sturm, modal quantities) | {:.2} |",
        1e3 * t_full / n
    );
    println!(
        "| fast evaluation (reused pattern and symbolic factor, block-Krylov Rayleigh-Ritz, {iterations} restarts on the last design) | {:.2} |",
        1e3 * t_fast / (n * reps as f64)
    );
    println!(
        "| one-off set-up of the fast evaluation | {:.2} |",
        1e3 * t_setup
    );

    {
        use flapmodal::optimize::actuator::evaluate::{Resolution, StructuralEvaluator};
        let mut v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string("cases/requirements-dynamics.json").unwrap(),
        )
        .unwrap();
        v["structural"] = serde_json::json!({
            "objectives": [ { "quantity": "max_deformation", "sense": "min" } ]
        });
        let rd = Requirements::from_json_str(&v.to_string(), "bench").unwrap();
        let x = [
            0.26,
            0.977176048841952,
            0.637361128969856,
            0.022495098647029,
        ];
        let mut times = Vec::new();
        for resolution in [Resolution::Search, Resolution::Full] {
            let (t, _) = best_of(3, || {
                // A fresh evaluator each time: its cache would otherwise answer.
                let plan = rd.structural_plan("bench").unwrap().unwrap();
                let e = StructuralEvaluator::new(&rd, "bench", plan).unwrap();
                e.cycle_quantities(x, resolution).expect("cycle")
            });
            times.push(t);
        }
        println!(
            "cycle path on {} threads: search resolution {:.0} ms per design (evaluator set-up included), full resolution {:.0} ms",
            rayon::current_num_threads(),
            1e3 * times[0],
            1e3 * times[1]
        );
    }

    if std::env::var("OPTIMIZE_BENCH_RUN").as_deref() == Ok("0") {
        return;
    }
    let mut text: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string("cases/requirements.json").unwrap()).unwrap();
    text["structural"] = serde_json::json!({
        "constraints": [ { "quantity": "frequency_hz", "mode": 1, "min": 40.0 } ],
        "objectives": [ { "quantity": "frequency_hz", "mode": 1, "sense": "max" } ]
    });
    let constrained = Requirements::from_json_str(&text.to_string(), "bench").unwrap();
    let settings = Nsga2Settings {
        population: 100,
        generations: 100,
        seed: 1,
        ..Default::default()
    };
    for (label, req) in [
        ("geometry only", &r),
        ("with the modal constraint and objective", &constrained),
    ] {
        let t = Instant::now();
        let o = optimize_actuator(req, "bench", &settings, None).expect("run");
        println!(
            "pop 100 x 100 generations, both passes, {label}: {:.1} s wall on {} threads ({} evaluations, front of {})",
            t.elapsed().as_secs_f64(),
            rayon::current_num_threads(),
            o.evaluations,
            o.front.len()
        );
    }
}
