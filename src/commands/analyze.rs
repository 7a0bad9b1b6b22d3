//! `flapmodal analyze`: mesh, assemble and solve each design, write its report folder
//! `DIR/<name>/` and return the modal results.

use std::path::PathBuf;

use crate::design::Design;
use crate::error::Error;
use crate::modal::complex::{ComplexMethod, DampingChoice};
use crate::modal::{self, AnalysisOptions, ModalResult, StageTimings};
use crate::report;
use crate::solve::SolverChoice;

/// The arguments of `analyze`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct AnalyzeOptions {
    /// Design JSON files (structures or actuators). Each design's `name` key names its
    /// report folder DIR/<name>/, so the designs of one run must have different names.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Number of modes (overrides the design's `modes`).
    #[arg(long)]
    pub modes: Option<usize>,
    /// Report directory.
    #[arg(long, value_name = "DIR", default_value = super::DEFAULT_REPORT_DIR)]
    pub out: PathBuf,
    /// Eigen solver: dense, sparse shift-invert Lanczos, or by model size.
    #[arg(long, value_enum, default_value = "auto")]
    pub solver: SolverChoice,
    /// Find the modes nearest this frequency (Hz) instead of the lowest; they keep their
    /// global mode numbers.
    #[arg(long, value_name = "HZ")]
    pub around_hz: Option<f64>,
    /// Damping model: proportional (real modes), complex (complex modes), or auto (complex
    /// modes when the design has loss factors, dampers or joint dampers).
    #[arg(long, value_enum, default_value = "auto")]
    pub damping: DampingChoice,
    /// Complex-mode solver: projection on undamped modes plus static correction vectors, a
    /// full solve (dense up to 200 reduced DOFs, shift-invert Arnoldi above), dense, arnoldi,
    /// or auto (dense up to 200 reduced DOFs, projection above).
    #[arg(long, value_enum, default_value = "auto")]
    pub complex_solver: ComplexMethod,
    /// Flapping harmonics n = 1…N an actuator's modes are checked against for resonance
    /// (default: every harmonic up to the highest computed frequency).
    #[arg(long, value_name = "N")]
    pub harmonics: Option<usize>,
}

impl AnalyzeOptions {
    /// The command line's defaults for `files`.
    pub fn new(files: Vec<PathBuf>) -> Self {
        AnalyzeOptions {
            files,
            modes: None,
            out: super::default_report_dir(),
            solver: SolverChoice::Auto,
            around_hz: None,
            damping: DampingChoice::Auto,
            complex_solver: ComplexMethod::Auto,
            harmonics: None,
        }
    }
}

impl clap::ValueEnum for DampingChoice {
    fn value_variants<'a>() -> &'a [Self] {
        &[
            DampingChoice::Auto,
            DampingChoice::Proportional,
            DampingChoice::Complex,
        ]
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(match self {
            DampingChoice::Auto => "auto",
            DampingChoice::Proportional => "proportional",
            DampingChoice::Complex => "complex",
        }))
    }
}

impl clap::ValueEnum for ComplexMethod {
    fn value_variants<'a>() -> &'a [Self] {
        &[
            ComplexMethod::Auto,
            ComplexMethod::Projection,
            ComplexMethod::Full,
            ComplexMethod::Dense,
            ComplexMethod::Arnoldi,
        ]
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(match self {
            ComplexMethod::Auto => "auto",
            ComplexMethod::Projection => "projection",
            ComplexMethod::Full => "full",
            ComplexMethod::Dense => "dense",
            ComplexMethod::Arnoldi => "arnoldi",
        }))
    }
}

impl clap::ValueEnum for SolverChoice {
    fn value_variants<'a>() -> &'a [Self] {
        &[
            SolverChoice::Auto,
            SolverChoice::Dense,
            SolverChoice::Sparse,
        ]
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(match self {
            SolverChoice::Auto => "auto",
            SolverChoice::Dense => "dense",
            SolverChoice::Sparse => "sparse",
        }))
    }
}

/// One analysed design.
#[derive(Debug, Clone)]
pub struct AnalyzedDesign {
    /// The design file as given.
    pub file: String,
    pub result: ModalResult,
    /// The report folder written.
    pub report_dir: PathBuf,
    /// Wall time of the analysis stages.
    pub timings: StageTimings,
    /// Wall time of writing the report folder, s.
    pub report_s: f64,
}

impl AnalyzedDesign {
    /// The design's warnings, each prefixed with its file (the lines the CLI prints to stderr).
    pub fn warnings(&self) -> Vec<String> {
        self.result
            .warnings
            .iter()
            .map(|w| format!("{}: {w}", self.file))
            .collect()
    }

    /// The terminal table of the modes and the report folder.
    pub fn table(&self) -> String {
        format!(
            "{}report: {}\n\n",
            report::modes_table(&self.result),
            self.report_dir.display()
        )
    }

    /// The wall time of each stage on one line (`analyze --timings`).
    pub fn timings_line(&self) -> String {
        let t = self.timings;
        format!(
            "{}: mesh {:.3} s, assembly {:.3} s, solve {:.3} s, post-processing {:.3} s, report {:.3} s",
            self.file, t.mesh_s, t.assembly_s, t.solve_s, t.postprocess_s, self.report_s
        )
    }
}

/// The outcome of [`analyze`].
#[derive(Debug, Clone)]
pub struct AnalyzeRun {
    pub designs: Vec<AnalyzedDesign>,
}

impl AnalyzeRun {
    /// The `--json` output: the modal result, or an array of them for several files.
    pub fn json(&self) -> String {
        super::json_one_or_many(&self.designs.iter().map(|d| &d.result).collect::<Vec<_>>())
    }
}

/// Analyses every file in turn, writes `DIR/<name>/` for each and calls `on_design` as each
/// is done (the CLI prints its table there).
pub fn analyze(
    options: &AnalyzeOptions,
    on_design: &mut dyn FnMut(&AnalyzedDesign),
) -> Result<AnalyzeRun, Error> {
    if let Some(f) = options.around_hz {
        if !(f.is_finite() && f >= 0.0) {
            return Err(Error::invalid(
                "command line",
                "--around-hz",
                format!("must be a non-negative frequency in Hz, found {f}"),
            ));
        }
    }
    super::check_modes(options.modes)?;
    let analysis_options = AnalysisOptions {
        modes: options.modes,
        solver: options.solver,
        around_hz: options.around_hz,
        harmonics: options.harmonics,
        damping: options.damping,
        complex_method: options.complex_solver,
        ..Default::default()
    };
    // Every file is read and validated first: a bad file or two designs of one name (whose
    // reports would share DIR/<name>/) are refused before anything is analysed or written.
    let mut loaded: Vec<(String, Design)> = Vec::with_capacity(options.files.len());
    for file in &options.files {
        let name = file.display().to_string();
        let design = Design::load(file)?;
        if let Some((first, _)) = loaded.iter().find(|(_, d)| d.name == design.name) {
            return Err(Error::invalid(
                &name,
                "name",
                format!(
                    "{:?} is also the name of {first} in this run: both reports would go to {}; give each design its own name",
                    design.name,
                    options.out.join(&design.name).display()
                ),
            ));
        }
        report::check_report_dir_owner(&options.out, &design.name, "modal.json")?;
        loaded.push((name, design));
    }
    let mut designs = Vec::new();
    for (name, design) in loaded {
        let analysis = modal::analyze_design(&design, &name, &analysis_options)?;
        let clock = std::time::Instant::now();
        let report_dir = report::write_modal_report(&options.out, &analysis)?;
        let done = AnalyzedDesign {
            file: name,
            timings: analysis.timings,
            result: analysis.result,
            report_dir,
            report_s: clock.elapsed().as_secs_f64(),
        };
        on_design(&done);
        designs.push(done);
    }
    Ok(AnalyzeRun { designs })
}
