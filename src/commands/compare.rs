//! `flapmodal compare`: analyse two designs, pair their modes and write
//! `DIR/compare-<A>-<B>/`.

use std::path::PathBuf;

use crate::design::Design;
use crate::dynamics::compare::{compare_cycles, CycleComparison};
use crate::dynamics::{self, CycleOptions};
use crate::error::Error;
use crate::modal::compare::Comparison;
use crate::modal::{self, AnalysisOptions};
use crate::report;

/// The arguments of `compare`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct CompareOptions {
    /// Design A, the reference: changes are reported relative to it.
    #[arg(value_name = "A")]
    pub a: PathBuf,
    /// Design B, compared with A.
    #[arg(value_name = "B")]
    pub b: PathBuf,
    /// Number of modes (overrides the designs' `modes`).
    #[arg(long)]
    pub modes: Option<usize>,
    /// Also run both designs' flapping cycles (`cycle` with its defaults) and compare their
    /// output angular velocity, deformation, drive torque and wing CoM path.
    #[arg(long)]
    pub cycle: bool,
    /// Report directory (the report goes to DIR/compare-<A>-<B>/, with A and B the designs'
    /// names).
    #[arg(long, value_name = "DIR", default_value = super::DEFAULT_REPORT_DIR)]
    pub out: PathBuf,
}

impl CompareOptions {
    /// The command line's defaults for designs `a` and `b`.
    pub fn new(a: PathBuf, b: PathBuf) -> Self {
        CompareOptions {
            a,
            b,
            modes: None,
            cycle: false,
            out: super::default_report_dir(),
        }
    }
}

/// The outcome of [`compare`].
#[derive(Debug, Clone)]
pub struct CompareRun {
    pub comparison: Comparison,
    /// The flapping cycles compared (`--cycle`).
    pub cycle: Option<CycleComparison>,
    /// The report folder written.
    pub report_dir: PathBuf,
}

impl CompareRun {
    /// The comparison's warnings.
    pub fn warnings(&self) -> &[String] {
        &self.comparison.warnings
    }

    /// The `--json` output: the modal comparison, with a `cycle` object under `--cycle`.
    pub fn json(&self) -> String {
        report::to_json(&self.json_value())
    }

    fn json_value(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(&self.comparison).expect("reports serialise");
        if let (Some(c), Some(map)) = (&self.cycle, v.as_object_mut()) {
            map.insert(
                "cycle".into(),
                serde_json::to_value(c).expect("reports serialise"),
            );
        }
        v
    }

    /// The Markdown of the comparison (modal tables, then the cycle table under `--cycle`).
    fn markdown(&self) -> String {
        let mut s = report::comparison_markdown(&self.comparison);
        if let Some(c) = &self.cycle {
            s.push('\n');
            s.push_str(&c.markdown());
        }
        s
    }

    /// The terminal text: the comparison tables and the report folder.
    pub fn table(&self) -> String {
        format!("{}report: {}\n", self.markdown(), self.report_dir.display())
    }
}

/// Analyses both designs (in parallel), compares B with A and writes the report folder.
pub fn compare(options: &CompareOptions) -> Result<CompareRun, Error> {
    super::check_modes(options.modes)?;
    let analysis_options = AnalysisOptions {
        modes: options.modes,
        ..Default::default()
    };
    let (name_a, name_b) = (
        options.a.display().to_string(),
        options.b.display().to_string(),
    );
    let (da, db) = (Design::load(&options.a)?, Design::load(&options.b)?);
    let (ra, rb) = rayon::join(
        || modal::analyze_design(&da, &name_a, &analysis_options),
        || modal::analyze_design(&db, &name_b, &analysis_options),
    );
    let (ra, rb) = (ra?, rb?);
    let mut cmp = modal::compare::compare(&ra, &rb);
    let cycle = if options.cycle {
        let cycle_options = CycleOptions::default();
        let (ca, cb) = rayon::join(
            || dynamics::cycle(&da, &name_a, &cycle_options),
            || dynamics::cycle(&db, &name_b, &cycle_options),
        );
        let (ca, cb) = (ca?, cb?);
        for (file, r) in [(&name_a, &ca.result), (&name_b, &cb.result)] {
            cmp.warnings
                .extend(r.warnings.iter().map(|w| format!("{file}: cycle: {w}")));
        }
        Some(compare_cycles(&ca.result, &cb.result))
    } else {
        None
    };
    let run = CompareRun {
        comparison: cmp,
        cycle,
        report_dir: PathBuf::new(),
    };
    let cmp = &run.comparison;
    let dir_name = format!("compare-{}-{}", ra.result.name, rb.result.name);
    let report_dir =
        report::write_owned_report_dir(&options.out, &dir_name, "compare.json", |dir| {
            report::write_atomic(&dir.join("compare.json"), run.json().as_bytes())?;
            if !cmp.mac_matrix.is_empty() {
                let labels = |n: usize| (1..=n).map(|i| i.to_string()).collect::<Vec<_>>();
                report::plot::heatmap(
                    dir,
                    "mac",
                    &cmp.mac_matrix,
                    &labels(cmp.mac_matrix.len()),
                    &labels(cmp.mac_matrix.first().map_or(0, |r| r.len())),
                    &format!("MAC: {} (rows) vs {} (columns)", cmp.a, cmp.b),
                )?;
            }
            report::write_atomic(&dir.join("compare.md"), run.markdown().as_bytes())
        })?;
    Ok(CompareRun { report_dir, ..run })
}
