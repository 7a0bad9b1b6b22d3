//! `flapmodal frf`: the harmonic response of a design under its `harmonic` section
//! ([`crate::harmonic`]); writes `DIR/frf-<name>/` and returns the frequency responses.

use std::path::PathBuf;

use crate::error::Error;
use crate::harmonic::{FrfOptions, FrfResult, Method};
use crate::report;

/// The arguments of `frf`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct FrfCommandOptions {
    /// Design JSON file with a `harmonic` section; its `name` names the report folder
    /// DIR/frf-<name>/.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Modal superposition (with the residual static correction) or the direct sparse complex
    /// solve at each frequency.
    #[arg(long, value_enum, default_value = "modal")]
    pub method: Method,
    /// Report directory.
    #[arg(long, value_name = "DIR", default_value = super::DEFAULT_REPORT_DIR)]
    pub out: PathBuf,
}

impl FrfCommandOptions {
    /// The command line's defaults for `file`.
    pub fn new(file: PathBuf) -> Self {
        FrfCommandOptions {
            file,
            method: Method::Modal,
            out: super::default_report_dir(),
        }
    }
}

/// The outcome of [`frf`].
#[derive(Debug, Clone)]
pub struct FrfRun {
    /// The design file as given.
    pub file: String,
    pub result: FrfResult,
    /// The report folder written.
    pub report_dir: PathBuf,
}

impl FrfRun {
    /// The warnings, each prefixed with the file.
    pub fn warnings(&self) -> Vec<String> {
        self.result
            .warnings
            .iter()
            .map(|w| format!("{}: {w}", self.file))
            .collect()
    }

    /// The `--json` output.
    pub fn json(&self) -> String {
        report::to_json(&self.result)
    }

    /// The terminal text: the report's summary (without its warnings, printed on stderr) and
    /// the report folder.
    pub fn text(&self) -> String {
        let mut summary = self.result.clone();
        summary.warnings.clear();
        format!(
            "{}report: {}\n\n",
            report::frf_report::frf_markdown(&summary),
            self.report_dir.display()
        )
    }
}

/// Analyses the file and writes `DIR/frf-<name>/`.
pub fn frf(options: &FrfCommandOptions) -> Result<FrfRun, Error> {
    let (analysis, report_dir) = crate::harmonic::run(
        &options.file,
        &options.out,
        &FrfOptions {
            method: options.method,
        },
    )?;
    Ok(FrfRun {
        file: options.file.display().to_string(),
        result: analysis.result,
        report_dir,
    })
}
