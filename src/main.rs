//! The `flapmodal` command line: parses arguments into the options of [`flapmodal::commands`],
//! calls one library function per command, prints what it returns and maps errors to exit
//! codes (2 for bad input, 1 for output failures).

use std::io::Write as _;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering::Relaxed};

use clap::{Parser, Subcommand};

use flapmodal::commands::{
    self, analyze, buckle, compare, cycle, export, frf, optimize, schema, statics, sweep,
};
use flapmodal::Error;

#[derive(Parser)]
#[command(
    name = "flapmodal",
    version,
    about = "Modal analysis of flapping-wing actuators: beam and shell FEM, Rayleigh damping, faer eigen solver"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Mesh, assemble and solve each design; print the modes and write DIR/<name>/modal.json, modes.csv.
    Analyze {
        #[command(flatten)]
        options: analyze::AnalyzeOptions,
        /// Print JSON to stdout instead of a table (one object, or an array for several files).
        #[arg(long)]
        json: bool,
        /// Print the wall time of each stage (mesh, assembly, solve, post-processing, report) to stderr.
        #[arg(long)]
        timings: bool,
    },
    /// Compare design B with design A mode by mode (modes paired by MAC); writes
    /// DIR/compare-<A>-<B>/.
    Compare {
        #[command(flatten)]
        options: compare::CompareOptions,
        /// Print JSON to stdout instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Modal analysis of an actuator at a series of crank angles, modes tracked by MAC; writes
    /// DIR/sweep-<name>/.
    Sweep {
        #[command(flatten)]
        options: sweep::SweepOptions,
        /// Print JSON to stdout instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// NSGA-II optimisation: an actuator requirements file (Pareto front of transmission angle
    /// vs compliant-segment energy, baseline and compromise designs written to DIR), or a
    /// classic benchmark problem (`--benchmark`).
    Optimize {
        #[command(flatten)]
        options: optimize::OptimizeOptions,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Linear static analysis of each design under its `loads`: displacements, reactions and
    /// stresses; writes DIR/static-<name>/ (static.json, displacements.csv, static.vtu,
    /// deformed.png/svg, report.md).
    Static {
        #[command(flatten)]
        options: statics::StaticOptions,
        /// Print JSON to stdout instead of the report text (one object, or an array for several files).
        #[arg(long)]
        json: bool,
        /// Print the wall time of each stage (mesh and assembly, solve, stress recovery, report) to stderr.
        #[arg(long)]
        timings: bool,
    },
    /// Write the meshed design (an actuator expanded first) as a CalculiX 2.20 input deck
    /// with a *FREQUENCY step (or *STATIC, *BUCKLE or *STEADY STATE DYNAMICS with --step), for
    /// `ccx -i NAME`.
    Export(export::ExportOptions),
    /// Linear buckling (K + λ K_σ) φ = 0 of the design's loads (or, without loads, of its
    /// explicit prestress): the smallest positive load factors; writes DIR/buckle-<name>/.
    Buckle {
        #[command(flatten)]
        options: buckle::BuckleOptions,
        /// Print JSON to stdout instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Flapping-cycle dynamics of each actuator: rigid and flexible (kineto-elastodynamic)
    /// response over the steady period; writes DIR/cycle-<name>/.
    Cycle {
        #[command(flatten)]
        options: cycle::CycleCommandOptions,
        /// Print JSON to stdout instead of a table (one object, or an array for several files).
        #[arg(long)]
        json: bool,
    },
    /// Harmonic response (frequency response functions) under the design's `harmonic` section,
    /// by modal superposition or the direct solve; writes DIR/frf-<name>/.
    Frf {
        #[command(flatten)]
        options: frf::FrfCommandOptions,
        /// Print JSON to stdout instead of the report text.
        #[arg(long)]
        json: bool,
    },
    /// Print the JSON Schema of the design format (or, with --requirements, of the actuator
    /// requirements format).
    Schema(schema::SchemaOptions),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // faer's parallel dense kernels split their reductions by the thread count, so the last
    // digits of a dense solve changed with RAYON_NUM_THREADS. Sequential kernels make every
    // report byte-identical on any machine; the parallelism left is over designs and elements.
    faer::set_global_parallelism(faer::Par::Seq);
    match run(cli.command) {
        Ok(()) if STDOUT_FAILED.load(Relaxed) => ExitCode::from(1),
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            warn(&format!("error: {e}"));
            ExitCode::from(if e.is_input_error() { 2 } else { 1 })
        }
    }
}

fn run(command: Command) -> Result<(), Error> {
    match command {
        Command::Analyze {
            options,
            json,
            timings,
        } => {
            let run = analyze::analyze(&options, &mut |design| {
                warn_all(design.warnings());
                if timings {
                    warn(&format!("timings: {}", design.timings_line()));
                }
                if !json {
                    print(&design.table());
                }
            })?;
            if json {
                print(&run.json());
            }
        }
        Command::Compare { options, json } => {
            let run = compare::compare(&options)?;
            warn_all(run.warnings());
            print(&if json { run.json() } else { run.table() });
        }
        Command::Sweep { options, json } => {
            let run = sweep::sweep(&options)?;
            warn_all(run.warnings());
            print(&if json { run.json() } else { run.table() });
        }
        Command::Optimize { options, json } => {
            let run = optimize::optimize(&options, &commands::TerminalProgress::default())?;
            warn_all(run.warnings());
            print(&if json { run.json() } else { run.table() });
        }
        Command::Static {
            options,
            json,
            timings,
        } => {
            let run = statics::run_static(&options, &mut |design| {
                warn_all(design.warnings());
                if timings {
                    warn(&format!("timings: {}", design.timings_line()));
                }
                if !json {
                    print(&design.text());
                }
            })?;
            if json {
                print(&run.json());
            }
        }
        Command::Export(options) => print(&export::export(&options)?.text()),
        Command::Buckle { options, json } => {
            let run = buckle::buckle(&options)?;
            warn_all(run.warnings());
            print(&if json { run.json() } else { run.table() });
        }
        Command::Cycle { options, json } => {
            let run = cycle::cycle(&options)?;
            warn_all(run.warnings());
            print(&if json { run.json() } else { run.table() });
        }
        Command::Frf { options, json } => {
            let run = frf::frf(&options)?;
            warn_all(run.warnings());
            print(&if json { run.json() } else { run.text() });
        }
        Command::Schema(options) => print(&schema::schema(&options)),
    }
    Ok(())
}

/// Writes to stdout. A reader that closed the pipe early (`flapmodal … | head -1`) wants no
/// more: the rest of the output is dropped quietly and the command finishes its work.
/// Any other write error is reported and makes the exit code 1.
fn print(text: &str) {
    if STDOUT_CLOSED.load(Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        STDOUT_CLOSED.store(true, Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            STDOUT_FAILED.store(true, Relaxed);
            warn(&format!("error: cannot write to stdout: {e}"));
        }
    }
}

static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);
static STDOUT_FAILED: AtomicBool = AtomicBool::new(false);

/// One line to stderr; a closed stderr is ignored.
fn warn(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// Prints each warning on stderr as `warning: …`.
fn warn_all<S: std::fmt::Display>(warnings: impl IntoIterator<Item = S>) {
    for w in warnings {
        warn(&format!("warning: {w}"));
    }
}
