//! `flapmodal cycle`: the flapping cycle of each actuator design, rigid and flexible
//! ([`crate::dynamics`]); writes `DIR/cycle-<name>/` (`cycle.json`, `cycle.csv`, figures,
//! `report.md`, `cycle.pvd` with one `cycle_NNN.vtu` frame per sampled step).

use std::path::PathBuf;

use crate::design::Design;
use crate::dynamics::{self, CycleOptions, CycleResult};
use crate::error::Error;
use crate::report;

/// The arguments of `cycle`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct CycleCommandOptions {
    /// Actuator design JSON files; each design's `name` names its folder DIR/cycle-<name>/.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Periods integrated from the periodic state found by shooting (the last two are
    /// compared for the periodicity error).
    #[arg(long, value_name = "N", default_value_t = dynamics::DEFAULT_PERIODS)]
    pub periods: usize,
    /// Time steps per period (crank turn).
    #[arg(long, value_name = "M", default_value_t = dynamics::DEFAULT_STEPS_PER_PERIOD)]
    pub steps_per_period: usize,
    /// Report directory.
    #[arg(long, value_name = "DIR", default_value = super::DEFAULT_REPORT_DIR)]
    pub out: PathBuf,
}

impl CycleCommandOptions {
    /// The command line's defaults for `files`.
    pub fn new(files: Vec<PathBuf>) -> Self {
        CycleCommandOptions {
            files,
            periods: dynamics::DEFAULT_PERIODS,
            steps_per_period: dynamics::DEFAULT_STEPS_PER_PERIOD,
            out: super::default_report_dir(),
        }
    }
}

/// One analysed design.
#[derive(Debug, Clone)]
pub struct CycleDesign {
    pub file: String,
    pub result: CycleResult,
    pub report_dir: PathBuf,
}

/// The outcome of [`cycle`].
#[derive(Debug, Clone)]
pub struct CycleRun {
    pub designs: Vec<CycleDesign>,
}

impl CycleRun {
    /// Every design's warnings, prefixed with its file.
    pub fn warnings(&self) -> Vec<String> {
        self.designs
            .iter()
            .flat_map(|d| {
                d.result
                    .warnings
                    .iter()
                    .map(move |w| format!("{}: {w}", d.file))
            })
            .collect()
    }

    /// The `--json` output: one object, or an array for several files.
    pub fn json(&self) -> String {
        super::json_one_or_many(&self.designs.iter().map(|d| &d.result).collect::<Vec<_>>())
    }

    /// The terminal summary.
    pub fn table(&self) -> String {
        let mut s = String::new();
        for d in &self.designs {
            s.push_str(&report::cycle::cycle_summary(&d.result));
            s.push_str(&format!("report: {}\n\n", d.report_dir.display()));
        }
        s
    }
}

/// Runs the cycle analysis of one design file and writes its folder: the library entry point
/// of `cycle` for one design.
pub fn cycle_file(
    file: &std::path::Path,
    options: &CycleOptions,
    out: &std::path::Path,
) -> Result<(dynamics::CycleAnalysis, PathBuf), Error> {
    let name = file.display().to_string();
    let design = Design::load(file)?;
    let folder = format!("cycle-{}", design.name);
    report::check_report_dir_owner(out, &folder, "cycle.json")?;
    let analysis = dynamics::cycle(&design, &name, options)?;
    let dir = report::write_owned_report_dir(out, &folder, "cycle.json", |dir| {
        report::cycle::write_cycle_report(dir, &analysis)
    })?;
    Ok((analysis, dir))
}

/// Analyses every file in turn and writes `DIR/cycle-<name>/` for each.
pub fn cycle(options: &CycleCommandOptions) -> Result<CycleRun, Error> {
    let cycle_options = CycleOptions {
        periods: options.periods,
        steps_per_period: options.steps_per_period,
        ..CycleOptions::default()
    };
    let mut names = std::collections::BTreeSet::new();
    for file in &options.files {
        let design = Design::load(file)?;
        if !names.insert(design.name.clone()) {
            return Err(Error::invalid(
                &file.display().to_string(),
                "name",
                format!(
                    "two designs of one run are named {:?}: their cycle reports would share a folder",
                    design.name
                ),
            ));
        }
    }
    let mut designs = Vec::new();
    for file in &options.files {
        let (analysis, report_dir) = cycle_file(file, &cycle_options, &options.out)?;
        designs.push(CycleDesign {
            file: file.display().to_string(),
            result: analysis.result,
            report_dir,
        });
    }
    Ok(CycleRun { designs })
}
