//! # flapmodal
//!
//! Modal and structural analysis of the flapping-wing actuators of bird-like robots.
//!
//! The pipeline, one module per step:
//!
//! 1. [`design`] — the design JSON (SI units: m, kg, s, N, Pa; angles in degrees), parsed
//!    strictly and validated with errors that name the file and key path;
//! 2. [`mesh`] — beam lines and shell patches meshed into nodes and elements, coincident
//!    nodes merged (joint points never);
//! 3. [`element`] — the 12-DOF Timoshenko frame and the 24-DOF MITC4 flat shell, element
//!    stiffness and consistent mass in global coordinates;
//! 4. [`assembly`] — sparse global K and M (sprs), supports, revolute joints and rigid links
//!    eliminated exactly by a master–slave transformation;
//! 5. [`solve`] — the generalized eigenproblem `K φ = ω² M φ` with faer, dense or sparse
//!    shift-invert, mass-normalised modes, residuals checked;
//! 6. [`modal`] — frequencies, Rayleigh damping ratios, participation, effective mass,
//!    rigid-mode recognition, MAC;
//! 7. [`report`] — JSON, CSV and tables, written atomically;
//! 8. [`commands`] — the command line's subcommands as functions (options in, result, report
//!    folder and printable text out): the binary only parses arguments and prints.
//!
//! ```no_run
//! use flapmodal::{design::Design, modal};
//! let design = Design::load("cases/cantilever-plate.json".as_ref())?;
//! let analysis = modal::analyze(&design, "cases/cantilever-plate.json", &Default::default())?;
//! for m in &analysis.result.modes {
//!     println!("{} {:.4} Hz", m.mode, m.frequency_hz);
//! }
//! # Ok::<(), flapmodal::error::Error>(())
//! ```

pub mod assembly;
pub mod buckling;
pub mod commands;
pub mod design;
pub mod dynamics;
pub mod element;
pub mod error;
pub mod export;
pub mod harmonic;
pub mod material;
pub mod mechanism;
pub mod memory;
pub mod mesh;
pub mod modal;
pub mod optimize;
pub mod report;
pub mod solve;
pub mod statics;

pub use error::{Error, Result};
