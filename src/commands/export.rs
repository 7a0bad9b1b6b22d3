//! `flapmodal export`: write the meshed design (an actuator expanded first) as a CalculiX 2.20
//! input deck with a `*FREQUENCY` step (`--step frequency`, the default), a `*STATIC` step
//! under the design's loads (`--step static`), a `*BUCKLE` step (`--step buckle`) or a
//! `*STEADY STATE DYNAMICS` step under the design's `harmonic` excitation after a
//! `*FREQUENCY` step (`--step steady-state`).

use std::path::PathBuf;

use crate::design::Design;
use crate::error::Error;
use crate::report;

/// The arguments of `export`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct ExportOptions {
    /// Design JSON file (structure or actuator).
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Output CalculiX/Abaqus input deck (.inp), written atomically.
    #[arg(long, value_name = "FILE.inp")]
    pub inp: PathBuf,
    /// Number of modes in the *FREQUENCY step (overrides the design's `modes`).
    #[arg(long)]
    pub modes: Option<usize>,
    /// Analysis step of the deck: frequency, static (under `loads`), buckle (`loads` scaled) or
    /// steady-state (the `harmonic` section, after a frequency step).
    #[arg(long, value_enum, default_value = "frequency")]
    pub step: StepKind,
}

/// The `--step` of an exported deck; each maps to a [`crate::export::calculix::Step`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StepKind {
    // `*FREQUENCY` for the lowest modes. (Plain comments: documented values would switch
    // clap's help to its long layout.)
    Frequency,
    // `*STATIC` under the design's `loads`.
    Static,
    // `*BUCKLE` under the `loads`.
    Buckle,
    // `*FREQUENCY`, then `*STEADY STATE DYNAMICS` under the `harmonic` excitation.
    SteadyState,
}

/// The outcome of [`export`].
#[derive(Debug, Clone)]
pub struct ExportRun {
    /// The deck written.
    pub inp: PathBuf,
}

impl ExportRun {
    /// The terminal line naming the deck.
    pub fn text(&self) -> String {
        format!("wrote {}\n", self.inp.display())
    }
}

/// Meshes the design and writes the deck.
pub fn export(options: &ExportOptions) -> Result<ExportRun, Error> {
    super::check_modes(options.modes)?;
    let name = options.file.display().to_string();
    let design = Design::load(&options.file)?;
    let design = match design.expand_actuator(&name)? {
        Some(expanded) => expanded.design,
        None => design,
    };
    let mesh = crate::mesh::Mesh::generate(&design, &name)?;
    let modes = options.modes.unwrap_or(design.requested_modes());
    let step = match options.step {
        StepKind::Frequency => crate::export::calculix::Step::Frequency { modes },
        StepKind::Static => crate::export::calculix::Step::Static,
        StepKind::Buckle => crate::export::calculix::Step::Buckle { modes },
        StepKind::SteadyState => crate::export::calculix::Step::SteadyState {
            modes: options
                .modes
                .or(design.harmonic.as_ref().and_then(|h| h.modes))
                .unwrap_or(modes),
        },
    };
    let deck = crate::export::calculix::write_inp_step(&design, &mesh, &step, &name)?;
    report::write_atomic(&options.inp, deck.as_bytes())?;
    Ok(ExportRun {
        inp: options.inp.clone(),
    })
}
