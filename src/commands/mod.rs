//! The `flapmodal` subcommands as library functions: one module per command, each with an
//! options struct (the command line's arguments; `clap` parses them straight into it) and one
//! function that does the command's work — load, analyse, write the report — and returns what
//! a caller prints: the result, the report directory, the warnings and the text of the
//! terminal table. The binary only parses arguments, calls that function and prints, so the
//! library can be driven from Rust exactly as the command line drives it:
//!
//! ```no_run
//! use flapmodal::commands::analyze::{analyze, AnalyzeOptions};
//! let options = AnalyzeOptions::new(vec!["cases/cantilever-beam.json".into()]);
//! let run = analyze(&options, &mut |_| {})?;
//! for design in &run.designs {
//!     println!("{}: f1 = {:.4} Hz, report in {}", design.result.name,
//!         design.result.modes[0].frequency_hz, design.report_dir.display());
//! }
//! # Ok::<(), flapmodal::Error>(())
//! ```
//!
//! # Output folders
//!
//! Each command writes its own folder under the report directory `DIR` (`--out`, default
//! `reports`), so no command replaces another's output:
//!
//! | command | folder | files |
//! |---|---|---|
//! | `analyze` | `DIR/<name>/` | `modal.json`, `modes.csv`, `report.md`, figures, `modes.vtu`, `modes.pvd` |
//! | `sweep` | `DIR/sweep-<name>/` | `sweep.json`, `sweep.csv`, `sweep.png` |
//! | `compare` | `DIR/compare-<A>-<B>/` | `compare.json`, `compare.md`, `mac.png` |
//! | `optimize` (actuator) | `--out` (default `reports/optimize-<name>/`) | `pareto.json`, `pareto.csv`, `baseline.json`, `compromise.json`, `pareto.png`, with `--modal` also `front_modal.*`, `front-NNN/modal.json` and two figures |
//! | `optimize --benchmark` | `--out`, only when given | `benchmark.json`, `front.csv` |
//! | `static` | `DIR/static-<name>/` | `static.json`, `displacements.csv`, `beam_forces.csv`, `static.vtu`, `deformed.png`/`.svg`, `report.md` |
//! | `cycle` | `DIR/cycle-<name>/` | `cycle.json`, `cycle.csv`, `report.md`, `angular_velocity`, `deformation`, `drive_torque`, `wing_com_path` figures, `cycle.pvd` with `cycle_NNN.vtu` |
//! | `buckle` | `DIR/buckle-<name>/` | `buckle.json`, `report.md`, `buckling_mode_<i>.png/svg`, `modes.vtu`, `mode_<i>.vtu`, `modes.pvd` |
//! | `frf` | `DIR/frf-<name>/` | `frf.json`, `frf.csv`, `bode_magnitude.png`/`.svg`, `bode_phase.png`/`.svg`, `report.md` |
//! | `export` | the `--inp` file | |
//!
//! `<name>` is the design's `name` key. A folder is assembled aside and swapped in whole
//! ([`crate::report::write_report_dir`]); a command replaces only a folder that is absent,
//! empty, or holds its own kind of report (its key file: `modal.json`, `sweep.json`, …), and
//! refuses any other (a folder of another command whose name happens to match, or a user's
//! folder given as `--out`). Two designs of one `analyze` run with the same `name` are refused
//! before anything is analysed. A new command follows the same rule: its own folder
//! `DIR/<command>-<name>/`, written with [`crate::report::write_owned_report_dir`] and a key
//! file of its own.
//!
//! # Errors and exit codes
//!
//! Every function returns [`crate::Error`]; [`crate::Error::is_input_error`] tells bad input
//! (the binary exits with 2) from an output failure (exit 1).

pub mod analyze;
pub mod buckle;
pub mod compare;
pub mod cycle;
pub mod export;
pub mod frf;
pub mod optimize;
pub mod schema;
pub mod statics;
pub mod sweep;

use std::path::PathBuf;

use crate::error::Error;

/// Default report directory of `analyze`, `sweep` and `compare`.
pub const DEFAULT_REPORT_DIR: &str = "reports";

fn default_report_dir() -> PathBuf {
    PathBuf::from(DEFAULT_REPORT_DIR)
}

/// Checks a `--modes` override against the design format's bounds.
pub(crate) fn check_modes(modes: Option<usize>) -> Result<(), Error> {
    match modes {
        Some(m) if m == 0 || m > crate::design::MAX_MODES => Err(Error::invalid(
            "command line",
            "--modes",
            format!(
                "must be between 1 and {}, found {m}",
                crate::design::MAX_MODES
            ),
        )),
        _ => Ok(()),
    }
}

/// Progress of a long command (the NSGA-II generations, the front's modal analyses), reported
/// from worker threads. The command line draws a bar ([`TerminalProgress`]); a Rust caller
/// may pass [`NoProgress`].
pub trait Progress: Sync {
    /// A stage of `total` steps begins.
    fn start(&self, stage: &'static str, total: usize);
    /// `done` steps of the current stage are complete.
    fn set(&self, done: usize);
    /// The current stage is over.
    fn finish(&self);
}

/// Reports nothing.
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _: &'static str, _: usize) {}
    fn set(&self, _: usize) {}
    fn finish(&self) {}
}

/// A progress bar on stderr when stderr is a terminal, hidden otherwise.
#[derive(Default)]
pub struct TerminalProgress {
    bar: std::sync::Mutex<Option<indicatif::ProgressBar>>,
}

impl Progress for TerminalProgress {
    fn start(&self, stage: &'static str, total: usize) {
        use std::io::IsTerminal;
        let bar = if std::io::stderr().is_terminal() {
            indicatif::ProgressBar::with_draw_target(
                Some(total as u64),
                indicatif::ProgressDrawTarget::stderr(),
            )
        } else {
            indicatif::ProgressBar::hidden()
        };
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} ({elapsed}, ETA {eta})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(stage);
        if let Ok(mut slot) = self.bar.lock() {
            *slot = Some(bar);
        }
    }

    fn set(&self, done: usize) {
        if let Ok(slot) = self.bar.lock() {
            if let Some(bar) = slot.as_ref() {
                bar.set_position(done as u64);
            }
        }
    }

    fn finish(&self) {
        if let Ok(mut slot) = self.bar.lock() {
            if let Some(bar) = slot.take() {
                bar.finish_and_clear();
            }
        }
    }
}

/// The `--json` output of a command over several files: the one result itself, or an array of
/// them (the form `analyze` and `static` print).
pub(crate) fn json_one_or_many<T: serde::Serialize>(results: &[&T]) -> String {
    match results {
        [one] => crate::report::to_json(one),
        _ => crate::report::to_json(&results),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    /// One options struct as a whole command line.
    #[derive(Parser)]
    struct Line<T: clap::Args> {
        #[command(flatten)]
        options: T,
    }

    fn parse<T: clap::Args>(args: &[&str]) -> T {
        Line::<T>::try_parse_from(std::iter::once("flapmodal").chain(args.iter().copied()))
            .unwrap_or_else(|e| panic!("{args:?}: {e}"))
            .options
    }

    #[test]
    fn library_defaults_are_the_command_line_defaults() {
        assert_eq!(
            parse::<analyze::AnalyzeOptions>(&["a.json", "b.json"]),
            analyze::AnalyzeOptions::new(vec!["a.json".into(), "b.json".into()])
        );
        assert_eq!(
            parse::<compare::CompareOptions>(&["a.json", "b.json"]),
            compare::CompareOptions::new("a.json".into(), "b.json".into())
        );
        assert_eq!(
            parse::<sweep::SweepOptions>(&["a.json"]),
            sweep::SweepOptions::new("a.json".into())
        );
        assert_eq!(
            parse::<optimize::OptimizeOptions>(&["r.json"]),
            optimize::OptimizeOptions::actuator("r.json".into())
        );
        assert_eq!(
            parse::<optimize::OptimizeOptions>(&["--benchmark", "ZDT1"]),
            optimize::OptimizeOptions::benchmark("ZDT1".into())
        );
        assert_eq!(
            parse::<frf::FrfCommandOptions>(&["a.json"]),
            frf::FrfCommandOptions::new("a.json".into())
        );
        assert_eq!(
            parse::<schema::SchemaOptions>(&[]),
            schema::SchemaOptions::default()
        );
    }
}
