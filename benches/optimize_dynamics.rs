//! The optimiser's fast modal evaluation of the shipped actuator (3 modes) against the full
//! `analyze` path on the same designs (per evaluation: mean over N rounds and best round); the
//! stroke evaluation the optimiser runs for `"over": "stroke"` terms (8 crank angles, each
//! started from the reference's modes at that angle, tracked by MAC; at the search's residual
//! and at the fast path's own) with its time split by stage; and
//! the wall time of pop 100 × 100 generations actuator runs (cases/requirements.json, both
//! NSGA-II passes) without structural terms, with a modal constraint and objective at the
//! design's crank angle (`frequency_hz` of mode 1 ≥ 40 Hz, maximised), and with modal
//! constraints over the stroke (`frequency_hz` of mode 1 ≥ 30 Hz and the `resonance_margin` of
//! mode 1 to harmonics 1–6 ≥ 0.1, both over 8 crank angles), on the machine's threads. Prints tables;
//! no assertions.
//!
//! Then the cycle path: one flapping-cycle analysis of a K = 1.1, ψ = 50° family design
//! (cases/requirements-dynamics.json) at the search's resolution and at the `cycle`
//! command's, on the machine's threads, best of 3.
//!
//! `cargo bench --bench optimize_dynamics` (`OPTIMIZE_BENCH_RUN=0` skips the 100 × 100 runs,
//! `OPTIMIZE_BENCH_CYCLE=0` the cycle path, `OPTIMIZE_BENCH_ROUNDS=N` sets the rounds, default 5)

use flapmodal::design::Design;
use flapmodal::modal::fast::{FastModal, FAST_TOLERANCE, SEARCH_TOLERANCE};
use flapmodal::modal::mac::mac_matrix;
use flapmodal::modal::wing_frame::WingFrame;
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

/// CPU time of the calling thread, s (Linux `/proc/thread-self/schedstat`: nanoseconds on a
/// CPU; 0 where unavailable). On a shared machine it leaves out the time spent waiting for a
/// core, which wall time includes.
fn thread_cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| ns * 1e-9)
}

/// CPU time of the whole process (all threads), s (Linux `/proc/self/stat` utime + stime, in
/// clock ticks of 10 ms; 0 where unavailable).
fn process_cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
    let Some(rest) = stat.rsplit_once(')').map(|(_, r)| r) else {
        return 0.0;
    };
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (ticks(11) + ticks(12)) * 0.01
}

/// `rounds` timings of `f` (s): the shortest and the mean.
fn rounds_of(rounds: usize, mut f: impl FnMut()) -> (f64, f64) {
    let times: Vec<f64> = (0..rounds.max(1))
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    let best = times.iter().copied().fold(f64::INFINITY, f64::min);
    (best, times.iter().sum::<f64>() / times.len() as f64)
}

fn main() {
    let r = Requirements::load("cases/requirements.json".as_ref()).expect("requirements");
    let x_reference = [0.27, 0.9, 0.72, 0.02];
    let designs: Vec<Design> = [
        x_reference,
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
    let rounds: usize = std::env::var("OPTIMIZE_BENCH_ROUNDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    let n = designs.len() as f64;
    let (t_full, mean_full) = rounds_of(rounds, || {
        for d in &designs {
            modal::analyze_design(d, "bench", &options).expect("analysis");
        }
    });
    let (t_setup, fast) = best_of(3, || {
        FastModal::new(&expanded[0], "bench", 3).expect("fast")
    });
    let reps = 25;
    let mut iterations = 0;
    let cpu_start = thread_cpu_seconds();
    let (t_fast, mean_fast) = rounds_of(rounds, || {
        for _ in 0..reps {
            for d in &expanded {
                iterations = fast.evaluate(d, "bench").expect("fast").iterations;
            }
        }
    });
    let cpu_fast = (thread_cpu_seconds() - cpu_start) / rounds.max(1) as f64;
    let clock = Instant::now();
    let reduction = fast.part_reduction();
    let t_reduction = clock.elapsed().as_secs_f64();
    let (t_search, mean_search) = rounds_of(rounds, || {
        for _ in 0..reps {
            for d in &expanded {
                fast.evaluate_search(d, "bench", None).expect("fast");
            }
        }
    });
    println!(
        "actuator {} DOF, 3 modes, factor nonzeros {}, one thread, {rounds} rounds",
        fast.dofs(),
        fast.factor_nonzeros()
    );
    println!("| path | ms per evaluation, mean of rounds | best round |");
    println!("|---|---|---|");
    println!(
        "| analyze (mesh, assembly, Lanczos + Sturm, modal quantities) | {:.2} | {:.2} |",
        1e3 * mean_full / n,
        1e3 * t_full / n
    );
    let per_fast = 1e3 / (n * reps as f64);
    println!(
        "| fast evaluation from the reference's modes (reused pattern in its fill-reducing order, symbolic factor and the wing's reduced matrices; {iterations} restarts on the last design) | {:.2} | {:.2} |",
        mean_fast * per_fast,
        t_fast * per_fast
    );
    println!(
        "| the search's evaluation: the wing's Craig–Bampton reduction ({} fixed-interface modes, {} DOFs), residual {SEARCH_TOLERANCE:.0e} (the optimiser's loop) | {:.2} | {:.2} |",
        reduction.map_or(0, |r| r.0),
        reduction.map_or(fast.dofs(), |r| r.1),
        mean_search * per_fast,
        t_search * per_fast
    );
    println!(
        "| one-off set-up of the fast evaluation | {:.2} (best of 3) | |",
        1e3 * t_setup
    );
    println!(
        "| one-off set-up of the search's wing reduction (at its first use) | {:.2} | |",
        1e3 * t_reduction
    );
    println!(
        "fast evaluation CPU time (thread, mean of rounds): {:.2} ms",
        cpu_fast * per_fast
    );
    println!(
        "ratio analyze / fast (same run, best rounds): {:.1} at residual {FAST_TOLERANCE:.0e}, {:.1} at {SEARCH_TOLERANCE:.0e}",
        (t_full / n) / (t_fast * per_fast * 1e-3),
        (t_full / n) / (t_search * per_fast * 1e-3)
    );

    // The stroke evaluation as the optimiser runs it (search residual), then at the fast
    // path's own, split by stage.
    let angles = 8;
    let stroke_designs: Vec<[f64; 4]> = (0..10)
        .map(|i| [0.26 + 0.002 * i as f64, 0.9, 0.72 - 0.002 * i as f64, 0.02])
        .collect();
    let at_angle = |x: [f64; 4], k: usize| {
        let mut design = r.design_for(x, "stroke");
        design.actuator.as_mut().unwrap().crank_angle_deg = 360.0 * k as f64 / angles as f64;
        design
    };
    // As the optimiser's evaluator: the reference's modes at each angle start every design's
    // solve at that angle.
    let mut angle_starts: Vec<faer::Mat<f64>> = Vec::new();
    for k in 0..angles {
        let ex = at_angle(x_reference, k)
            .expand_actuator("bench")
            .unwrap()
            .unwrap();
        let modes = fast
            .evaluate_from(&ex.design, "bench", angle_starts.last())
            .expect("fast");
        angle_starts.push(modes.block);
    }
    // Frequencies of every (design, angle) of the last variant (the unreduced 1e-5 solve):
    // the reference of the others' errors.
    let mut frequencies: Vec<Vec<Vec<f64>>> = Vec::new();
    let variants = [
        ("search: wing reduced, residual", true, SEARCH_TOLERANCE),
        ("unreduced, residual", false, SEARCH_TOLERANCE),
        ("final front: unreduced, residual", false, FAST_TOLERANCE),
    ];
    for (label, reduce, tolerance) in variants {
        let mut found: Vec<Vec<f64>> = Vec::new();
        let mut best_total = f64::INFINITY;
        let mut sum_total = 0.0;
        let mut best_stages = [0.0; 6];
        let mut restarts = 0;
        let mut block_solves = 0;
        let cpu_start = thread_cpu_seconds();
        for _ in 0..rounds {
            let mut stages = [0.0f64; 6];
            restarts = 0;
            block_solves = 0;
            found.clear();
            let clock = Instant::now();
            for x in &stroke_designs {
                let mut previous: Option<Vec<Vec<f64>>> = None;
                for (k, start) in angle_starts.iter().enumerate() {
                    let c = Instant::now();
                    let design = at_angle(*x, k);
                    let ex = design.expand_actuator("bench").unwrap().unwrap();
                    let frame = WingFrame::of_actuator(&design, &ex);
                    stages[0] += c.elapsed().as_secs_f64();
                    let modes = if reduce {
                        fast.evaluate_search(&ex.design, "bench", Some(start))
                    } else {
                        fast.evaluate_to(&ex.design, "bench", Some(start), tolerance)
                    }
                    .expect("fast");
                    found.push(modes.frequencies_hz.clone());
                    stages[1] += modes.seconds.mesh;
                    stages[2] += modes.seconds.elements;
                    stages[3] += modes.seconds.assembly;
                    stages[4] += modes.seconds.solve;
                    restarts += modes.iterations;
                    block_solves += modes.block_solves;
                    let c = Instant::now();
                    let shapes: Vec<Vec<f64>> = (0..3)
                        .map(|i| frame.local_shape(&modes.full_shape(fast.reduction(), i)))
                        .collect();
                    if let Some(p) = &previous {
                        std::hint::black_box(mac_matrix(p, &shapes));
                    }
                    previous = Some(shapes);
                    stages[5] += c.elapsed().as_secs_f64();
                }
            }
            let total = clock.elapsed().as_secs_f64();
            sum_total += total;
            if total < best_total {
                best_total = total;
                best_stages = stages;
            }
        }
        let cpu_stroke = (thread_cpu_seconds() - cpu_start) / rounds.max(1) as f64;
        let evaluations = (stroke_designs.len() * angles) as f64;
        let ms = |s: f64| 1e3 * s / evaluations;
        frequencies.push(found);
        println!(
        "stroke evaluation, {label} {tolerance:.0e} ({} designs x {angles} crank angles, each angle started from the reference's modes at that angle, one thread): {:.2} ms per modal evaluation, mean of rounds ({:.2} ms CPU); best round {:.2} ms = expansion and wing frame {:.2} + mesh {:.2} + element matrices {:.2} + assembly {:.2} + factorization and eigen iterations {:.2} + shapes and MAC {:.2}; {:.2} Krylov bases and {:.2} block solves per evaluation",
        stroke_designs.len(),
        ms(sum_total / rounds as f64),
        ms(cpu_stroke),
        ms(best_total),
        ms(best_stages[0]),
        ms(best_stages[1]),
        ms(best_stages[2]),
        ms(best_stages[3]),
        ms(best_stages[4]),
        ms(best_stages[5]),
        restarts as f64 / evaluations,
        block_solves as f64 / evaluations
    );
    }
    let reference = frequencies.last().expect("variants");
    for ((label, _, tolerance), found) in variants.iter().zip(&frequencies) {
        let worst = found
            .iter()
            .zip(reference)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(f, g)| ((f - g) / g).abs()))
            .fold(0.0, f64::max);
        println!("stroke evaluation, {label} {tolerance:.0e}: largest relative frequency difference from the final front's {worst:.1e}");
    }

    if std::env::var("OPTIMIZE_BENCH_CYCLE").as_deref() != Ok("0") {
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
    text["structural"] = serde_json::json!({
        "constraints": [
            { "quantity": "frequency_hz", "mode": 1, "min": 30.0, "over": "stroke" },
            { "quantity": "resonance_margin", "mode": 1, "harmonics": 6, "min": 0.1, "over": "stroke" }
        ],
        "stroke_angles": 8
    });
    let stroke = Requirements::from_json_str(&text.to_string(), "bench").unwrap();
    let settings = Nsga2Settings {
        population: 100,
        generations: 100,
        seed: 1,
        ..Default::default()
    };
    for (label, req) in [
        ("geometry only", &r),
        (
            "with the modal constraint and objective at the design's crank angle",
            &constrained,
        ),
        (
            "with modal constraints over the stroke (8 crank angles)",
            &stroke,
        ),
    ] {
        let t = Instant::now();
        let cpu = process_cpu_seconds();
        let o = optimize_actuator(req, "bench", &settings, None).expect("run");
        println!(
            "pop 100 x 100 generations, both passes, {label}: {:.1} s wall, {:.1} s CPU on {} threads ({} evaluations, front of {})",
            t.elapsed().as_secs_f64(),
            process_cpu_seconds() - cpu,
            rayon::current_num_threads(),
            o.evaluations,
            o.front.len()
        );
    }
}
