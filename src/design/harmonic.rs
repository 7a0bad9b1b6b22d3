//! The `harmonic` section of a design: what `flapmodal frf` computes the steady-state
//! harmonic response (frequency response function) for.
//!
//! ```json
//! "harmonic": { "from_hz": 1.0, "to_hz": 200.0, "points": 400,
//!               "excitation": { "point": 3, "force": [0, 0, 1.0] },
//!               "responses": [ { "point": 5, "dof": "uz" }, { "point": 2, "dof": "rx" } ] }
//! ```
//!
//! - `from_hz` < `to_hz`, both positive (a 0 Hz response is a static analysis, `flapmodal
//!   static`); `to_hz` ≤ [`MAX_FREQUENCY_HZ`]. `points` (2 … [`MAX_FREQUENCY_POINTS`]) is the
//!   number of the uniform grid `from_hz + k (to_hz − from_hz)/(points − 1)`; points around the
//!   natural frequencies in range are added to it ([`crate::harmonic::grid`]).
//! - `excitation`, exactly one kind, amplitudes in SI and global axes:
//!   - `{ "point": p, "force": [Fx, Fy, Fz], "moment": [Mx, My, Mz] }`: a harmonic force (N)
//!     and/or moment (N·m) at design point p (either may be omitted, not both);
//!   - `{ "base_acceleration": [ax, ay, az] }`: every support (and everything grounded:
//!     springs and dampers to ground) moves as one rigid base with the uniform translational
//!     acceleration amplitude a (m/s²), a shaker table;
//!   - `{ "base_rotation": { "point": p, "axis": [nx, ny, nz], "amplitude_rad_s2": θ̈ } }`: the
//!     base turns rigidly about the axis n through design point p with angular acceleration
//!     amplitude θ̈ (rad/s²).
//! - `responses`: 1 … [`MAX_RESPONSES`] `{ "point": p, "dof": "ux" | "uy" | "uz" | "rx" | "ry" |
//!   "rz" }`, the displacement (m) or rotation (rad) of the point's node in global axes. Under
//!   base excitation they are relative to the moving base (the deformation).
//! - `modes` (optional): the number of undamped modes of the modal superposition; absent, every
//!   mode below [`crate::harmonic::MODAL_CUTOFF_FACTOR`] × `to_hz` is used.
//!
//! An actuator design's points are generated, so nothing in its file could name them: the
//! section is refused there (analyse the structure as a plain design).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::loads::{MAX_ACCELERATION, MAX_LOAD};
use super::{Design, Dof};
use crate::error::Error;

/// Largest `to_hz` accepted, Hz (10 MHz: far above any structural mode a beam and shell model
/// resolves).
pub const MAX_FREQUENCY_HZ: f64 = 1e7;

/// Largest `points` accepted: the uniform grid's size. Each point is one complex solve of the
/// whole model in `--method direct`, and one row of the report files.
pub const MAX_FREQUENCY_POINTS: usize = 100_000;

/// Largest number of responses.
pub const MAX_RESPONSES: usize = 100;

/// Largest base angular acceleration amplitude, rad/s².
pub const MAX_ANGULAR_ACCELERATION: f64 = 1e9;

/// The `harmonic` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    /// Lowest frequency of the sweep, Hz (> 0).
    pub from_hz: f64,
    /// Highest frequency of the sweep, Hz.
    pub to_hz: f64,
    /// Number of points of the uniform grid from `from_hz` to `to_hz` (ends included).
    pub points: usize,
    /// The harmonic load: a force/moment at a point, a base acceleration or a base rotation.
    pub excitation: Excitation,
    /// The degrees of freedom whose response is reported.
    pub responses: Vec<ResponseDof>,
    /// Undamped modes in the modal superposition (default: every mode below twice `to_hz`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modes: Option<usize>,
}

/// The excitation: exactly one of a point load (`point` with `force` and/or `moment`),
/// `base_acceleration` or `base_rotation`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Excitation {
    /// Design point of a force or moment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<usize>,
    /// Force amplitude, N, global axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force: Option<[f64; 3]>,
    /// Moment amplitude, N·m, global axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment: Option<[f64; 3]>,
    /// Uniform base (support) acceleration amplitude, m/s², global axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_acceleration: Option<[f64; 3]>,
    /// Rigid base rotation about an axis through a point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_rotation: Option<BaseRotation>,
}

/// A rigid rotation of the base about the axis `axis` through design point `point`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BaseRotation {
    /// Design point on the axis.
    pub point: usize,
    /// Axis direction (normalised by flapmodal).
    pub axis: [f64; 3],
    /// Angular acceleration amplitude, rad/s².
    pub amplitude_rad_s2: f64,
}

/// One reported degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ResponseDof {
    /// Design point.
    pub point: usize,
    /// `ux`, `uy`, `uz` (m) or `rx`, `ry`, `rz` (rad).
    pub dof: Dof,
}

/// The excitation once checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExcitationKind {
    /// Force (N) and moment (N·m) at a design point.
    PointLoad {
        point: usize,
        force: [f64; 3],
        moment: [f64; 3],
    },
    /// Uniform base acceleration, m/s².
    BaseAcceleration([f64; 3]),
    /// Base angular acceleration θ̈ (rad/s²) about the unit `axis` through design point `point`.
    BaseRotation {
        point: usize,
        axis: [f64; 3],
        amplitude: f64,
    },
}

impl ExcitationKind {
    /// True for the base motions, whose responses are relative to the base.
    pub fn is_base_motion(&self) -> bool {
        !matches!(self, ExcitationKind::PointLoad { .. })
    }

    /// The field's words for it, with its amplitude.
    pub fn describe(&self) -> String {
        match self {
            ExcitationKind::PointLoad {
                point,
                force,
                moment,
            } => format!("force {force:?} N and moment {moment:?} N·m at points[{point}]"),
            ExcitationKind::BaseAcceleration(a) => {
                format!("uniform base acceleration {a:?} m/s² of the supports")
            }
            ExcitationKind::BaseRotation {
                point,
                axis,
                amplitude,
            } => format!(
                "base angular acceleration {amplitude} rad/s² about the axis {axis:?} through points[{point}]"
            ),
        }
    }
}

impl Excitation {
    /// The one kind given; `None` when none or several are (refused by validation).
    pub fn kind(&self) -> Option<ExcitationKind> {
        let point_load = self.point.is_some() || self.force.is_some() || self.moment.is_some();
        match (
            point_load,
            self.base_acceleration,
            self.base_rotation.as_ref(),
        ) {
            (true, None, None) => Some(ExcitationKind::PointLoad {
                point: self.point?,
                force: self.force.unwrap_or_default(),
                moment: self.moment.unwrap_or_default(),
            }),
            (false, Some(a), None) => Some(ExcitationKind::BaseAcceleration(a)),
            (false, None, Some(r)) => {
                let n = nalgebra::Vector3::from(r.axis);
                let n = n / n.norm();
                Some(ExcitationKind::BaseRotation {
                    point: r.point,
                    axis: [n.x, n.y, n.z],
                    amplitude: r.amplitude_rad_s2,
                })
            }
            _ => None,
        }
    }
}

fn err(file: &str, path: impl Into<String>, message: impl Into<String>) -> Error {
    Error::invalid(file, path, message)
}

fn point_index(design: &Design, file: &str, path: &str, p: usize) -> Result<(), Error> {
    if p >= design.points.len() {
        return Err(err(
            file,
            path,
            format!(
                "point index {p} is out of range (the design has {} points)",
                design.points.len()
            ),
        ));
    }
    Ok(())
}

fn bounded(file: &str, path: &str, v: &[f64; 3], bound: f64, unit: &str) -> Result<(), Error> {
    if !v.iter().all(|c| c.is_finite() && c.abs() <= bound) {
        return Err(err(
            file,
            path,
            format!("components must be finite and within ±{bound:e} {unit}, found {v:?}"),
        ));
    }
    Ok(())
}

/// Checks the `harmonic` section against the design's points (called by
/// [`Design::validate`]). Whether a point has a mesh node is checked on the mesh
/// ([`crate::harmonic`]), with the same key paths.
pub(crate) fn validate(design: &Design, file: &str) -> Result<(), Error> {
    let Some(h) = &design.harmonic else {
        return Ok(());
    };
    if design.actuator.is_some() {
        return Err(err(
            file,
            "harmonic",
            "an actuator's points are generated, so a harmonic excitation and its responses cannot name them: give the structure as a plain design (points, beams, shells) for `frf`",
        ));
    }
    if !(h.from_hz.is_finite() && h.from_hz > 0.0) {
        return Err(err(
            file,
            "harmonic.from_hz",
            format!(
                "must be a positive finite frequency in Hz, found {} (the 0 Hz response is `flapmodal static`)",
                h.from_hz
            ),
        ));
    }
    if !(h.to_hz.is_finite() && h.to_hz <= MAX_FREQUENCY_HZ) {
        return Err(err(
            file,
            "harmonic.to_hz",
            format!(
                "must be a finite frequency up to {MAX_FREQUENCY_HZ:e} Hz, found {}",
                h.to_hz
            ),
        ));
    }
    if h.from_hz >= h.to_hz {
        return Err(err(
            file,
            "harmonic.to_hz",
            format!(
                "must be above from_hz ({} Hz), found {} Hz",
                h.from_hz, h.to_hz
            ),
        ));
    }
    if !(2..=MAX_FREQUENCY_POINTS).contains(&h.points) {
        return Err(err(
            file,
            "harmonic.points",
            format!(
                "must be between 2 and {MAX_FREQUENCY_POINTS} (the uniform grid includes both ends), found {}",
                h.points
            ),
        ));
    }
    if let Some(m) = h.modes {
        if m == 0 || m > super::MAX_MODES {
            return Err(err(
                file,
                "harmonic.modes",
                format!("must be between 1 and {}, found {m}", super::MAX_MODES),
            ));
        }
    }
    let e = &h.excitation;
    let mut kinds = Vec::new();
    if e.point.is_some() || e.force.is_some() || e.moment.is_some() {
        kinds.push("point (with force and/or moment)");
    }
    if e.base_acceleration.is_some() {
        kinds.push("base_acceleration");
    }
    if e.base_rotation.is_some() {
        kinds.push("base_rotation");
    }
    match kinds.len() {
        0 => {
            return Err(err(
                file,
                "harmonic.excitation",
                "gives no excitation: give one of point with force and/or moment, base_acceleration or base_rotation",
            ))
        }
        1 => {}
        _ => {
            return Err(err(
                file,
                "harmonic.excitation",
                format!(
                    "gives several kinds of excitation ({}): give exactly one (run `frf` once per excitation)",
                    kinds.join(", ")
                ),
            ))
        }
    }
    if let Some(p) = e.point {
        point_index(design, file, "harmonic.excitation.point", p)?;
        if e.force.is_none() && e.moment.is_none() {
            return Err(err(
                file,
                "harmonic.excitation",
                "a point excitation needs a force and/or a moment",
            ));
        }
    } else if e.force.is_some() || e.moment.is_some() {
        return Err(err(
            file,
            "harmonic.excitation.point",
            "a force or moment needs the design point it acts at",
        ));
    }
    if let Some(f) = &e.force {
        bounded(file, "harmonic.excitation.force", f, MAX_LOAD, "N")?;
    }
    if let Some(m) = &e.moment {
        bounded(file, "harmonic.excitation.moment", m, MAX_LOAD, "N·m")?;
    }
    if e.point.is_some()
        && e.force.unwrap_or_default().iter().all(|&c| c == 0.0)
        && e.moment.unwrap_or_default().iter().all(|&c| c == 0.0)
    {
        return Err(err(
            file,
            "harmonic.excitation",
            "the force and moment are both zero: the response would be zero",
        ));
    }
    if let Some(a) = &e.base_acceleration {
        bounded(
            file,
            "harmonic.excitation.base_acceleration",
            a,
            MAX_ACCELERATION,
            "m/s²",
        )?;
        if a.iter().all(|&c| c == 0.0) {
            return Err(err(
                file,
                "harmonic.excitation.base_acceleration",
                "is zero: the response would be zero",
            ));
        }
    }
    if let Some(r) = &e.base_rotation {
        point_index(
            design,
            file,
            "harmonic.excitation.base_rotation.point",
            r.point,
        )?;
        let n = nalgebra::Vector3::from(r.axis);
        if !n.iter().all(|c| c.is_finite()) || n.norm() == 0.0 {
            return Err(err(
                file,
                "harmonic.excitation.base_rotation.axis",
                format!(
                    "must be a non-zero finite direction vector, found {:?}",
                    r.axis
                ),
            ));
        }
        let a = r.amplitude_rad_s2;
        if !(a.is_finite() && a != 0.0 && a.abs() <= MAX_ANGULAR_ACCELERATION) {
            return Err(err(
                file,
                "harmonic.excitation.base_rotation.amplitude_rad_s2",
                format!(
                    "must be a non-zero finite angular acceleration within ±{MAX_ANGULAR_ACCELERATION:e} rad/s², found {a}"
                ),
            ));
        }
    }
    if e.base_acceleration.is_some() || e.base_rotation.is_some() {
        let grounded = !design.supports.is_empty()
            || design.springs.iter().any(|s| s.points.len() == 1)
            || design.dampers.iter().any(|d| d.points.len() == 1);
        if !grounded {
            let key = if e.base_acceleration.is_some() {
                "harmonic.excitation.base_acceleration"
            } else {
                "harmonic.excitation.base_rotation"
            };
            return Err(err(
                file,
                key,
                "the design has no supports (nor springs or dampers to ground): there is no base to move; add supports or use a force excitation",
            ));
        }
    }
    if h.responses.is_empty() {
        return Err(err(
            file,
            "harmonic.responses",
            "lists no response: give at least one { \"point\": p, \"dof\": \"uz\" }",
        ));
    }
    if h.responses.len() > MAX_RESPONSES {
        return Err(err(
            file,
            "harmonic.responses",
            format!(
                "lists {} responses, more than the {MAX_RESPONSES} accepted",
                h.responses.len()
            ),
        ));
    }
    for (i, r) in h.responses.iter().enumerate() {
        point_index(
            design,
            file,
            &format!("harmonic.responses[{i}].point"),
            r.point,
        )?;
        if let Some(k) = h.responses[..i].iter().position(|q| q == r) {
            return Err(err(
                file,
                format!("harmonic.responses[{i}]"),
                format!("repeats harmonic.responses[{k}]"),
            ));
        }
    }
    Ok(())
}
