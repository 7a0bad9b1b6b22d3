//! `flapmodal optimize`: NSGA-II on an actuator requirements file (the Pareto front of
//! transmission-angle deviation against peak compliant-segment energy, with baseline and
//! compromise designs written to the output folder), or on a classic benchmark problem.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::modal::AnalysisOptions;
use crate::optimize::actuator::{
    self as act, ActuatorOptimization, FrontModalSummary, Requirements,
};
use crate::optimize::benchmarks::BenchmarkReport;
use crate::optimize::nsga2::Nsga2Settings;
use crate::report;

use super::Progress;

/// The arguments of `optimize`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct OptimizeOptions {
    /// Actuator requirements JSON (see cases/requirements.json and `flapmodal schema
    /// --requirements`).
    #[arg(value_name = "REQUIREMENTS")]
    pub requirements: Option<PathBuf>,
    /// Benchmark problem instead: ZDT1, ZDT2, ZDT3, ZDT4, ZDT6, BNH, SRN, TNK, OSY.
    #[arg(long, value_name = "NAME", conflicts_with = "requirements")]
    pub benchmark: Option<String>,
    /// Output directory: of an actuator run (default reports/optimize-<name>/); with
    /// --benchmark, where benchmark.json (the --json output) and front.csv are written
    /// (nothing is written without it).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also run the modal analysis of every front design (in parallel).
    #[arg(long)]
    pub modal: bool,
    /// Population size (even, >= 4; default: the requirements file's `search.population`,
    /// else 100).
    #[arg(long)]
    pub population: Option<usize>,
    /// Number of generations (default: the requirements file's `search.generations`, else 100
    /// for an actuator, as in the study; 250 for a benchmark, as in Deb et al. 2002).
    #[arg(long)]
    pub generations: Option<usize>,
    /// Random seed (same seed, same front).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

impl OptimizeOptions {
    /// The command line's defaults for an actuator requirements file.
    pub fn actuator(requirements: PathBuf) -> Self {
        OptimizeOptions {
            requirements: Some(requirements),
            benchmark: None,
            out: None,
            modal: false,
            population: None,
            generations: None,
            seed: 1,
        }
    }

    /// The command line's defaults for a benchmark problem.
    pub fn benchmark(name: String) -> Self {
        OptimizeOptions {
            requirements: None,
            benchmark: Some(name),
            ..Self::actuator(PathBuf::new())
        }
    }
}

/// An actuator optimisation and the report folder written.
#[derive(Debug, Clone)]
pub struct ActuatorRun {
    pub requirements: Requirements,
    pub optimization: ActuatorOptimization,
    /// With `modal`: the first frequencies and damping ratios of each front design.
    pub front_modal: Option<Vec<FrontModalSummary>>,
    pub report_dir: PathBuf,
}

/// A benchmark front.
#[derive(Debug, Clone)]
pub struct BenchmarkRun {
    pub report: BenchmarkReport,
    /// The report folder written, when `out` was given.
    pub report_dir: Option<PathBuf>,
}

/// The outcome of [`optimize`].
#[derive(Debug, Clone)]
pub enum OptimizeRun {
    Actuator(Box<ActuatorRun>),
    Benchmark(BenchmarkRun),
}

impl OptimizeRun {
    /// Warning lines: implausible requirements (likely unit slips), then front designs whose
    /// modal analysis failed.
    pub fn warnings(&self) -> Vec<String> {
        match self {
            OptimizeRun::Actuator(run) => run
                .optimization
                .warnings
                .iter()
                .cloned()
                .chain(run.front_modal.iter().flatten().filter_map(|s| {
                    s.error
                        .as_ref()
                        .map(|e| format!("{}: modal analysis failed: {e}", s.name))
                }))
                .collect(),
            OptimizeRun::Benchmark(_) => Vec::new(),
        }
    }

    /// The `--json` output.
    pub fn json(&self) -> String {
        match self {
            OptimizeRun::Actuator(run) => report::to_json(&run.optimization),
            OptimizeRun::Benchmark(run) => report::to_json(&run.report),
        }
    }

    /// The terminal table.
    pub fn table(&self) -> String {
        match self {
            OptimizeRun::Actuator(run) => actuator_table(run),
            OptimizeRun::Benchmark(run) => benchmark_table(run),
        }
    }
}

/// Runs NSGA-II on the requirements file or the benchmark and writes the actuator run's
/// report folder.
pub fn optimize(options: &OptimizeOptions, progress: &dyn Progress) -> Result<OptimizeRun, Error> {
    let settings = |file_search: Option<act::SearchSettings>| Nsga2Settings {
        population: options
            .population
            .or(file_search.and_then(|s| s.population))
            .unwrap_or(100),
        generations: options
            .generations
            .or(file_search.and_then(|s| s.generations))
            .unwrap_or(if options.benchmark.is_some() {
                250
            } else {
                100
            }),
        seed: options.seed,
        ..Default::default()
    };
    match (&options.requirements, &options.benchmark) {
        (Some(file), _) => optimize_actuator(file, options, settings, progress),
        (None, Some(name)) => {
            let out = options.out.as_deref().map(split_out_dir).transpose()?;
            if let Some((parent, dir_name)) = &out {
                report::check_report_dir_owner(parent, dir_name, "benchmark.json")?;
            }
            let report = crate::optimize::benchmarks::run_benchmark(name, &settings(None))
                .map_err(|source| Error::Optimize {
                    context: "optimize".into(),
                    source,
                })?;
            let report_dir = match &out {
                Some((parent, dir_name)) => Some(report::write_owned_report_dir(
                    parent,
                    dir_name,
                    "benchmark.json",
                    |dir| {
                        report::write_atomic(
                            &dir.join("benchmark.json"),
                            report::to_json(&report).as_bytes(),
                        )?;
                        report::write_atomic(
                            &dir.join("front.csv"),
                            benchmark_front_csv(&report).as_bytes(),
                        )
                    },
                )?),
                None => None,
            };
            Ok(OptimizeRun::Benchmark(BenchmarkRun { report, report_dir }))
        }
        (None, None) => Err(Error::invalid(
            "command line",
            "optimize",
            "give a requirements file or --benchmark NAME",
        )),
    }
}

/// `front.csv` of a benchmark: one row per front design, its variables x1… then f1, f2.
pub fn benchmark_front_csv(report: &BenchmarkReport) -> String {
    let n = report.front.first().map_or(0, |p| p.x.len());
    let mut s = (1..=n).map(|i| format!("x{i},")).collect::<String>();
    s.push_str("f1,f2\n");
    for p in &report.front {
        for v in p.x.iter().chain(&p.f) {
            let _ = write!(s, "{v},");
        }
        s.pop();
        s.push('\n');
    }
    s
}

fn benchmark_table(run: &BenchmarkRun) -> String {
    let report = &run.report;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} non-dominated feasible designs, hypervolume {:.6} (reference point {:?})",
        report.problem,
        report.front.len(),
        report.hypervolume,
        report.reference_point
    );
    for p in &report.front {
        let _ = writeln!(s, "  f = [{:.6}, {:.6}]", p.f[0], p.f[1]);
    }
    if let Some(dir) = &run.report_dir {
        let _ = writeln!(s, "report: {}", dir.display());
    }
    s
}

/// `parent` and last component of an output directory given as one path.
fn split_out_dir(out: &Path) -> Result<(PathBuf, String), Error> {
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."));
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| {
            Error::invalid(
                "command line",
                "--out",
                format!("must name a directory, found {}", out.display()),
            )
        })?;
    Ok((parent, name))
}

fn optimize_actuator(
    file: &Path,
    options: &OptimizeOptions,
    settings: impl Fn(Option<act::SearchSettings>) -> Nsga2Settings,
    progress: &dyn Progress,
) -> Result<OptimizeRun, Error> {
    let requirements = Requirements::load(file)?;
    let settings = &settings(requirements.search);
    let out = options.out.clone().unwrap_or_else(|| {
        PathBuf::from(super::DEFAULT_REPORT_DIR).join(format!("optimize-{}", requirements.name))
    });
    let (parent, dir_name) = split_out_dir(&out)?;
    report::check_report_dir_owner(&parent, &dir_name, "pareto.json")?;
    progress.start("NSGA-II", act::progress_steps(settings));
    let on_generation = |g: usize| progress.set(g);
    let optimization = act::optimize_actuator(
        &requirements,
        &file.display().to_string(),
        settings,
        Some(&on_generation),
    );
    progress.finish();
    let optimization = optimization?;
    let baseline_name = format!("{}-baseline", requirements.name);
    let compromise_name = format!("{}-compromise", requirements.name);
    let baseline = optimization
        .baseline()
        .to_design(&requirements, &baseline_name);
    let compromise = optimization
        .compromise()
        .to_design(&requirements, &compromise_name);

    let front_modal = if options.modal {
        progress.start("modal", optimization.front.len());
        let on_design = |n: usize| progress.set(n);
        let results = optimization.analyze_front(
            &requirements,
            &AnalysisOptions::default(),
            Some(&on_design),
        );
        progress.finish();
        Some(results)
    } else {
        None
    };
    let summary = front_modal
        .as_ref()
        .map(|m| optimization.front_modal_summary(m));

    // The directory is assembled aside and swapped in whole (report::write_report_dir).
    let report_dir = report::write_owned_report_dir(&parent, &dir_name, "pareto.json", |dir| {
        report::write_atomic(
            &dir.join("pareto.json"),
            report::to_json(&optimization).as_bytes(),
        )?;
        report::write_atomic(
            &dir.join("pareto.csv"),
            optimization.pareto_csv().as_bytes(),
        )?;
        report::write_atomic(
            &dir.join("baseline.json"),
            report::to_json(&baseline).as_bytes(),
        )?;
        report::write_atomic(
            &dir.join("compromise.json"),
            report::to_json(&compromise).as_bytes(),
        )?;
        pareto_figure(dir, &requirements, &optimization)?;
        structural_figures(dir, &optimization)?;
        if let (Some(modal), Some(summary)) = (&front_modal, &summary) {
            front_modal_figures(dir, &requirements, summary)?;
            for m in modal {
                if let Ok(result) = &m.result {
                    report::write_atomic(
                        &dir.join(format!("front-{:03}", m.index)).join("modal.json"),
                        report::to_json(result).as_bytes(),
                    )?;
                }
            }
            report::write_atomic(
                &dir.join("front_modal.json"),
                report::to_json(summary).as_bytes(),
            )?;
            report::write_atomic(
                &dir.join("front_modal.csv"),
                act::front_modal_csv(summary).as_bytes(),
            )?;
        }
        Ok(())
    })?;
    Ok(OptimizeRun::Actuator(Box::new(ActuatorRun {
        requirements,
        optimization,
        front_modal: summary,
        report_dir,
    })))
}

/// `pareto.png`: the front with the baseline and compromise designs marked.
fn pareto_figure(
    dir: &Path,
    requirements: &Requirements,
    optimization: &ActuatorOptimization,
) -> Result<(), Error> {
    let front = optimization.front_objectives();
    let point = |i: usize| (front[i][0], front[i][1] * 1e3);
    report::plot::scatter_chart(
        dir,
        "pareto",
        &report::plot::ScatterChart {
            title: format!("Pareto front — {}", requirements.name),
            x_label: "max |90° − μ| over the crank turn [°]".into(),
            y_label: "peak PRBM potential energy [mJ]".into(),
            series: vec![report::plot::Series {
                label: "non-dominated designs".into(),
                points: (0..front.len()).map(point).collect(),
            }],
            highlights: vec![
                report::plot::Highlight {
                    label: "baseline (geometry only)".into(),
                    point: point(optimization.baseline_index),
                },
                report::plot::Highlight {
                    label: "compromise (knee)".into(),
                    point: point(optimization.compromise_index),
                },
            ],
        },
    )
}

/// `structural_N.png`, one per structural quantity of the requirements: its value on every
/// front design against objective 1, the baseline and compromise marked.
fn structural_figures(dir: &Path, optimization: &ActuatorOptimization) -> Result<(), Error> {
    for (k, name) in optimization.structural_quantity_names.iter().enumerate() {
        let point = |i: usize| {
            let f = &optimization.front[i];
            (f.transmission_deviation_deg, f.structural[k])
        };
        let points: Vec<(f64, f64)> = (0..optimization.front.len())
            .map(point)
            .filter(|p| p.1.is_finite())
            .collect();
        if points.is_empty() {
            continue;
        }
        report::plot::scatter_chart(
            dir,
            &format!("structural_{}", k + 1),
            &report::plot::ScatterChart {
                title: format!("{name} along the Pareto front"),
                x_label: "max |90° − μ| over the crank turn [°]".into(),
                y_label: name.clone(),
                series: vec![report::plot::Series {
                    label: "non-dominated designs".into(),
                    points,
                }],
                highlights: vec![
                    report::plot::Highlight {
                        label: "baseline".into(),
                        point: point(optimization.baseline_index),
                    },
                    report::plot::Highlight {
                        label: "compromise".into(),
                        point: point(optimization.compromise_index),
                    },
                ],
            },
        )?;
    }
    Ok(())
}

/// `front_frequencies.png` and `front_damping.png`: the first three modes along the front.
fn front_modal_figures(
    dir: &Path,
    requirements: &Requirements,
    summary: &[FrontModalSummary],
) -> Result<(), Error> {
    let along =
        |f: &dyn Fn(&FrontModalSummary, usize) -> Option<f64>, k: usize| report::plot::Series {
            label: format!("mode {}", k + 1),
            points: summary
                .iter()
                .filter_map(|s| f(s, k).map(|v| (s.transmission_deviation_deg, v)))
                .collect(),
        };
    report::plot::line_chart(
        dir,
        "front_frequencies",
        &report::plot::LineChart {
            title: "First three frequencies along the Pareto front".into(),
            x_label: "max |90° − μ| [°]".into(),
            y_label: "frequency [Hz]".into(),
            series: (0..3)
                .map(|k| along(&|s, k| s.frequencies_hz.get(k).copied(), k))
                .collect(),
            horizontal_lines: vec![(requirements.flapping_frequency_hz, "flapping".into())],
            vertical_lines: Vec::new(),
        },
    )?;
    report::plot::line_chart(
        dir,
        "front_damping",
        &report::plot::LineChart {
            title: "Damping ratios of the first three modes along the Pareto front".into(),
            x_label: "max |90° − μ| [°]".into(),
            y_label: "damping ratio ζ".into(),
            series: (0..3)
                .map(|k| along(&|s, k| s.damping_ratios.get(k).copied().flatten(), k))
                .collect(),
            horizontal_lines: Vec::new(),
            vertical_lines: Vec::new(),
        },
    )
}

/// The terminal table of an actuator run: the front, the modal summary, the report folder.
fn actuator_table(run: &ActuatorRun) -> String {
    let (requirements, optimization) = (&run.requirements, &run.optimization);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} Pareto-optimal designs ({} evaluations, {} failed)",
        requirements.name,
        optimization.front.len(),
        optimization.evaluations,
        optimization.failed_evaluations
    );
    let _ = writeln!(
        s,
        "{:>4}  {:>10}  {:>10}  {:>6}  {:>7}  {:>6}  {:>7}  {:>13}  {:>7}  {:>7}  {:>7}  {:>7}  role",
        "#",
        "max|90-mu|",
        "V_max mJ",
        "K",
        "dK",
        "psi",
        "dpsi",
        "mu deg",
        "a mm",
        "b mm",
        "c mm",
        "L mm"
    );
    for (i, f) in optimization.front.iter().enumerate() {
        let role = match (
            i == optimization.baseline_index,
            i == optimization.compromise_index,
        ) {
            (true, true) => "baseline, compromise",
            (true, false) => "baseline",
            (false, true) => "compromise",
            _ => "",
        };
        let m = &f.mechanism;
        let _ = writeln!(
            s,
            "{i:>4}  {:>10.3}  {:>10.4}  {:>6.4}  {:>+7.4}  {:>6.2}  {:>+7.2}  {:>6.2}-{:<6.2}  {:>7.3}  {:>7.3}  {:>7.3}  {:>7.3}  {role}",
            f.transmission_deviation_deg,
            f.peak_potential_energy * 1e3,
            m.time_ratio,
            f.time_ratio_offset,
            m.rocker_swing_deg,
            f.rocker_swing_offset_deg,
            m.transmission_angle_min_deg,
            m.transmission_angle_max_deg,
            f.crank * 1e3,
            f.coupler * 1e3,
            f.rocker * 1e3,
            f.segment_length * 1e3
        );
    }
    if let Some(hv) = &optimization.hypervolume {
        let _ = writeln!(
            s,
            "hypervolume {:.6} (objectives normalised over the front, reference point 1.1 each = {:?})",
            hv.value, hv.reference_point
        );
    }
    if !optimization.structural_quantity_names.is_empty() {
        let _ = writeln!(s);
        let _ = writeln!(s, "structural quantities:");
        for (k, name) in optimization.structural_quantity_names.iter().enumerate() {
            let values: Vec<String> = optimization
                .front
                .iter()
                .map(|f| format!("{:.5}", f.structural[k]))
                .collect();
            let _ = writeln!(s, "  {name}: {}", values.join(" "));
        }
    }
    if let Some(v) = &optimization.front_verification {
        let _ = writeln!(
            s,
            "structural quantities re-analysed at full resolution on {} front designs; dropped: {} infeasible, {} dominated",
            v.designs,
            v.dropped_infeasible,
            v.dropped_dominated
        );
        if let Some(t) = &v.modal_tolerance {
            let _ = writeln!(
                s,
                "  modes converged to a relative residual of {:.0e} in the search, {:.0e} on the front",
                t.search, t.full
            );
        }
        if v.search.is_some() {
            let _ = writeln!(
                s,
                "  cycle analysis {:.3} s per design in the search, {:.3} s at full resolution",
                v.search_seconds_per_design, v.full_seconds_per_design
            );
        }
        for e in &v.errors {
            let _ = writeln!(
                s,
                "  search error of {}: max {:.2e}, mean {:.2e} (relative)",
                e.quantity, e.max_relative_error, e.mean_relative_error
            );
        }
    }
    if let Some(summary) = &run.front_modal {
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:>4}  {:>10}  {:>10}  {:>10}  {:>7}  {:>7}  {:>7}",
            "#", "f1 Hz", "f2 Hz", "f3 Hz", "zeta1", "zeta2", "zeta3"
        );
        for m in summary {
            let f = |k: usize| {
                m.frequencies_hz
                    .get(k)
                    .map_or("-".to_string(), |v| format!("{v:.3}"))
            };
            let z = |k: usize| {
                m.damping_ratios
                    .get(k)
                    .copied()
                    .flatten()
                    .map_or("-".to_string(), |v| format!("{v:.4}"))
            };
            let _ = writeln!(
                s,
                "{:>4}  {:>10}  {:>10}  {:>10}  {:>7}  {:>7}  {:>7}",
                m.index,
                f(0),
                f(1),
                f(2),
                z(0),
                z(1),
                z(2)
            );
        }
    }
    let _ = writeln!(s, "report: {}", run.report_dir.display());
    s
}
