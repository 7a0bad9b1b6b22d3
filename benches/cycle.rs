//! Wall time of one flapping-cycle analysis of the shipped baseline actuator
//! (cases/baseline.json, 1,162 DOF) at 360 steps per period to the periodic steady state,
//! the library call `dynamics::cycle` with the command's defaults (36 crank-angle models, Ritz
//! basis, shooting, 6 periods), on one thread and on the machine's threads; best of 3 for
//! each, with the split into model building, time integration and post-processing. Prints a
//! table; no assertions.
//!
//! `cargo bench --bench cycle` (`CYCLE_BENCH_RUNS=N` changes the 3 runs)

use flapmodal::design::Design;
use flapmodal::dynamics::{cycle, CycleAnalysis, CycleOptions};
use std::time::Instant;

/// CPU time (user + system) of the whole process so far, s (Linux `/proc/self/stat`, in clock
/// ticks of 1/100 s); `NaN` elsewhere.
fn process_cpu_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
    let Some(rest) = stat.rsplit(')').next() else {
        return f64::NAN;
    };
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
    match (tick(11), tick(12)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

/// The run of least wall time of `runs` cycle analyses: wall s, CPU s, phase split, result.
fn best_of(
    runs: usize,
    design: &Design,
    options: &CycleOptions,
) -> (f64, f64, [f64; 3], CycleAnalysis) {
    let mut best = (f64::INFINITY, f64::NAN, [0.0; 3], None);
    for _ in 0..runs {
        let (t, c) = (Instant::now(), process_cpu_s());
        let a = cycle(design, "cases/baseline.json", options).expect("cycle");
        let wall = t.elapsed().as_secs_f64();
        let cpu = process_cpu_s() - c;
        if wall < best.0 {
            best = (wall, cpu, a.timings, Some(a));
        }
    }
    (best.0, best.1, best.2, best.3.expect("at least one run"))
}

fn main() {
    let runs: usize = std::env::var("CYCLE_BENCH_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3)
        .max(1);
    let design = Design::load("cases/baseline.json".as_ref()).expect("baseline design");
    let options = CycleOptions::default();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let dofs = flapmodal::dynamics::model::model_at(&design, "bench", 0.0)
        .expect("model")
        .system
        .reduction
        .reduced_dofs();
    let mut counts = vec![1];
    if threads > 1 {
        counts.push(threads);
    }
    let mut rows = Vec::new();
    for t in counts {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .expect("thread pool");
        let (wall, cpu, split, a) = pool.install(|| best_of(runs, &design, &options));
        rows.push((t, wall, cpu, split, a));
    }
    let a = &rows[0].4.result;
    println!(
        "baseline actuator {} DOF, {} steps per period, {} periods after shooting, {} crank-angle models, {} Ritz vectors, best of {runs}",
        dofs,
        a.steps_per_period,
        a.periods,
        a.method.model_angles,
        a.method.basis_vectors,
    );
    println!(
        "| threads | wall s | CPU s | models + basis + reduction s | integration (shooting + periods) s | post-processing s |"
    );
    println!("|---|---|---|---|---|---|");
    for (t, wall, cpu, split, _) in &rows {
        println!(
            "| {t} | {wall:.3} | {cpu:.2} | {:.3} | {:.3} | {:.3} |",
            split[0], split[1], split[2]
        );
    }
    if let Ok(load) = std::fs::read_to_string("/proc/loadavg") {
        println!(
            "load average {}",
            load.split_whitespace()
                .take(3)
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    println!(
        "check: max deformation {:.4} mm, periodicity error {:.1e}",
        a.flexible.max_deformation_m * 1e3,
        a.periodicity_error
    );
}
