//! Harmonic (steady-state) response: the frequency response functions of a structure under a
//! harmonic force, base acceleration or base rotation (`flapmodal frf`, the design's `harmonic`
//! section, [`crate::design::harmonic`]).
//!
//! **Model.** Linear structural dynamics on the reduced DOFs q of the modal analysis (the same
//! mesh, elements, supports, joints, rigid links, springs, `u = T q`):
//! `M q̈ + C q̇ + (K + iK_η) q = f e^{iωt}`, steady state `q = Q e^{iωt}`:
//! `(K − ω²M + iωC + iK_η) Q = F`. `C = αM + βK + C_d` is the design's viscous damping
//! (Rayleigh α, β, and `C_d`: the discrete dashpots and joint dampers and the component modal
//! damping of flexible bodies, `damping.component_modes`), `K_η = Σₚ ηₚKₚ` the
//! hysteretic damping of loss factors (frequency-independent complex stiffness `K(1 + iη)`,
//! as Nastran's `GE` and ANSYS's `DMPR` in a harmonic analysis), both from
//! [`crate::assembly::damping`]. A response is the complex amplitude U of one nodal DOF; the
//! physical response to the excitation `Re(F e^{iωt})` is `Re(U e^{iωt})`, its phase `arg U`.
//!
//! **Excitations** (amplitudes as given in the file, global axes):
//! - force/moment at a point: `F = Tᵀ f` with f on the point's node;
//! - base acceleration a: the supports and everything grounded (springs and dampers to ground)
//!   move as one rigid base, `ü_abs = r e^{iωt} + ü`, r the rigid translation by the amplitude a
//!   of every node. A rigid translation strains nothing, so the relative motion u (the
//!   deformation) obeys the equation above with `F = −Tᵀ M r` (Chopra, *Dynamics of
//!   Structures*, ch. 9 and 13), damping acting on relative velocities;
//! - base rotation θ̈ about an axis n through a point p: the same with r the rigid rotation
//!   field (translation `n × (x − p)`, rotation n on every node), small rotations.
//!
//! With base excitation the responses are relative to the moving base (what a shaker-table user
//! reads from a displacement transducer on the table); the output says so.
//!
//! **Methods.**
//! - `modal` (default): undamped modes φᵢ (`φᵀMφ = 1`), by default every mode up to
//!   [`MODAL_CUTOFF_FACTOR`] × `to_hz` (computed in growing batches; a warning says when the
//!   batch limit stops short of it). Modal coordinates `q = Φ y + q_r`:
//!   `(Λ − ω²I + iω ΦᵀCΦ + iΦᵀK_ηΦ) y = Φᵀ F`. With Rayleigh damping alone the modal equations
//!   are uncoupled, `yᵢ = φᵢᵀF / (ωᵢ² − ω² + 2iζᵢωᵢω)`, `ζᵢ = α/2ωᵢ + βωᵢ/2`; non-proportional
//!   damping (dashpots, joint dampers, loss factors) is *projected*: the coupled modal
//!   equations are solved as a dense complex system at each frequency (exact when every mode
//!   is kept; a warning names the sources and the check `--method direct`). The modes left out
//!   respond quasi-statically: the residual static correction (the mode-acceleration method,
//!   residual flexibility; Craig & Kurdila)
//!   `q_r = (K − σM)⁻¹F − Σᵢ φᵢ φᵢᵀF / (ωᵢ² − σ)` with σ = 0 for a supported structure and a
//!   negative shift below the lowest elastic mode when the model has rigid-body modes (the kept
//!   rigid modes then carry the rigid motion). Kept modes and the correction together are exact
//!   in the limit ω → 0 and for all modes kept.
//! - `direct`: `(K − ω²M + iωC + iK_η) Q = F` solved at every frequency with a sparse complex
//!   LU (faer, AMD-ordered; the symbolic analysis is shared across frequencies), any damping
//!   exactly. The modes are still computed, for the frequency grid.
//!
//! **Grid** ([`grid`]): the uniform grid always, plus [`grid::BAND_POINTS`] points across each
//! natural frequency's half-power band. Peaks ([`Peak`]) are the sampled local maxima of each
//! response's magnitude.
//!
//! References: Chopra, *Dynamics of Structures*, 4th ed., §3.2 (SDOF frequency response),
//! ch. 12 and 13 (modal superposition, base excitation); Craig & Kurdila, *Fundamentals of
//! Structural Dynamics*, 2nd ed., mode-acceleration method; docs/references.md.

pub mod grid;

mod direct;
mod modal;

use std::f64::consts::PI;

use faer::c64;
use rayon::prelude::*;
use serde::Serialize;

use crate::assembly::{self, damping::DampingMatrices, System};
use crate::design::harmonic::{ExcitationKind, Harmonic};
use crate::design::{Design, Dof};
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::modal::RayleighCoefficients;
use crate::solve::{self, EigenOptions, SolverChoice};

/// Default modal superposition: every mode below this multiple of `to_hz` (the usual rule of
/// thumb is 1.5 to 2; the residual static correction covers the rest).
pub const MODAL_CUTOFF_FACTOR: f64 = 2.0;

/// Most undamped modes the default modal superposition computes (in growing batches).
pub const MAX_AUTO_MODES: usize = 400;

/// Peaks below this fraction of a response's largest magnitude are not reported (the
/// round-off ripples of an antiresonance).
pub const PEAK_FLOOR: f64 = 1e-6;

/// Which solution method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Modal superposition with the residual static correction.
    #[default]
    Modal,
    /// Direct sparse complex solve at every frequency.
    Direct,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Modal => "modal",
            Method::Direct => "direct",
        }
    }
}

/// One response's frequency response function, sampled on [`FrfResult::frequencies_hz`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseCurve {
    pub point: usize,
    pub dof: Dof,
    /// "m" for translations, "rad" for rotations (per the excitation as given).
    pub unit: &'static str,
    pub magnitude: Vec<f64>,
    /// arg U in degrees, (−180, 180].
    pub phase_deg: Vec<f64>,
    pub real: Vec<f64>,
    pub imag: Vec<f64>,
}

/// A sampled resonance peak of one response.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Peak {
    pub point: usize,
    pub dof: Dof,
    pub frequency_hz: f64,
    pub magnitude: f64,
    pub phase_deg: f64,
}

/// A natural frequency of the model, with the damping ratio used for its grid band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NaturalFrequency {
    pub mode: usize,
    pub frequency_hz: f64,
    /// Rayleigh ratio, or the modal estimate `φᵀCφ/2ω + φᵀK_ηφ/2ω²` for non-proportional damping.
    pub damping_ratio: f64,
}

/// How the frequency grid was built.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridInfo {
    /// Points of the uniform grid (`harmonic.points`).
    pub uniform_points: usize,
    /// Points added around the natural frequencies in range.
    pub band_points: usize,
    pub rule: String,
}

/// The `--json` output of `frf` and `frf.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrfResult {
    pub name: String,
    /// "modal" or "direct".
    pub method: &'static str,
    /// Undamped modes in the superposition (modal), or computed for the grid (direct).
    pub modes_used: usize,
    /// Whether the residual static correction was added (modal).
    pub residual_correction: bool,
    /// Independent DOFs after constraints.
    pub dofs: usize,
    /// "force", "base_acceleration" or "base_rotation".
    pub excitation_kind: &'static str,
    /// The excitation in words, with its amplitude.
    pub excitation: String,
    /// What the response values are.
    pub response_quantity: String,
    /// The damping the response includes.
    pub damping: String,
    /// Rayleigh coefficients, `null` when none.
    pub rayleigh: Option<RayleighCoefficients>,
    /// The modes computed (natural frequencies and band damping ratios).
    pub natural_frequencies: Vec<NaturalFrequency>,
    pub grid: GridInfo,
    pub frequencies_hz: Vec<f64>,
    pub responses: Vec<ResponseCurve>,
    pub peaks: Vec<Peak>,
    pub warnings: Vec<String>,
}

/// A harmonic analysis with the mesh (for reports).
#[derive(Debug, Clone)]
pub struct FrfAnalysis {
    pub result: FrfResult,
    pub mesh: Mesh,
}

/// Options of an analysis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrfOptions {
    pub method: Method,
}

/// The model of a harmonic analysis on the reduced DOFs, shared by both methods.
pub(crate) struct HarmonicModel<'a> {
    pub system: &'a System,
    pub rayleigh: Option<RayleighCoefficients>,
    pub damping: &'a DampingMatrices,
    /// Reduced load `F`.
    pub load: Vec<f64>,
    /// Reduced row `Tᵢ` of each response DOF: `Uᵢ = Tᵢ · Q`.
    pub rows: Vec<Vec<(usize, f64)>>,
}

/// Undamped modes of the model (ascending), reduced and mass-normalised.
pub(crate) struct Modes {
    pub eigenvalues: Vec<f64>,
    pub vectors: faer::Mat<f64>,
}

fn solve_error(file: &str) -> impl Fn(solve::SolveError) -> Error + '_ {
    move |source| Error::Solve {
        file: file.to_string(),
        source,
    }
}

/// The node of design point `p`, or an error at `path`.
fn point_node(mesh: &Mesh, p: usize, file: &str, path: &str) -> Result<usize, Error> {
    mesh.point_nodes.get(p).copied().flatten().ok_or_else(|| {
        Error::invalid(
            file,
            path,
            format!("point {p} is used by no beam, shell, mass or spring, so it has no mesh node"),
        )
    })
}

/// `Tᵀ v`.
fn reduce(system: &System, v: &[f64]) -> Vec<f64> {
    system
        .reduction
        .t
        .outer_iterator()
        .map(|col| col.iter().map(|(row, &c)| c * v[row]).sum())
        .collect()
}

/// The full-DOF load of the excitation (per the amplitudes as given).
fn full_load(
    design: &Design,
    mesh: &Mesh,
    system: &System,
    kind: &ExcitationKind,
    file: &str,
) -> Result<Vec<f64>, Error> {
    let n_full = system.reduction.full_dofs;
    match *kind {
        ExcitationKind::PointLoad {
            point,
            force,
            moment,
        } => {
            let node = point_node(mesh, point, file, "harmonic.excitation.point")?;
            let mut f = vec![0.0; n_full];
            let d = node * DOFS_PER_NODE;
            f[d..d + 3].copy_from_slice(&force);
            f[d + 3..d + 6].copy_from_slice(&moment);
            Ok(f)
        }
        ExcitationKind::BaseAcceleration(a) => {
            let r = crate::statics::load_vector::uniform_translation(mesh.node_count(), &a);
            Ok(crate::statics::load_vector::csc_matvec(&system.m_full, &r)
                .into_iter()
                .map(|v| -v)
                .collect())
        }
        ExcitationKind::BaseRotation {
            point,
            axis,
            amplitude,
        } => {
            point_node(mesh, point, file, "harmonic.excitation.base_rotation.point")?;
            let about = crate::modal::participation::rotation_influence(mesh, design.points[point]);
            let r: Vec<f64> = (0..n_full)
                .map(|i| amplitude * (0..3).map(|k| axis[k] * about[k][i]).sum::<f64>())
                .collect();
            Ok(crate::statics::load_vector::csc_matvec(&system.m_full, &r)
                .into_iter()
                .map(|v| -v)
                .collect())
        }
    }
}

/// The reduced row of full DOF `d`: the entries `T[d, j]`.
fn reduced_row(system: &System, d: usize) -> Vec<(usize, f64)> {
    system
        .reduction
        .t
        .outer_iterator()
        .enumerate()
        .filter_map(|(j, col)| col.get(d).map(|&v| (j, v)))
        .filter(|(_, v)| *v != 0.0)
        .collect()
}

/// The undamped modes: `requested` of them, or (None) every mode up to `cutoff` rad²/s² in
/// growing batches up to [`MAX_AUTO_MODES`]. Returns the modes and whether the cutoff was
/// reached.
fn undamped_modes(
    system: &System,
    requested: Option<usize>,
    first_batch: usize,
    cutoff: f64,
    file: &str,
) -> Result<(Modes, bool), Error> {
    let n = system.reduction.reduced_dofs();
    let mut count = requested.unwrap_or(first_batch).clamp(1, n.max(1));
    loop {
        let options = EigenOptions {
            modes: count,
            shift: None,
            tolerance: 1e-8,
        };
        let solution = match solve::solve(&system.k, &system.m, SolverChoice::Auto, &options) {
            Ok((s, _)) => s,
            Err(solve::SolveError::TooManyModes { available, .. }) if available > 0 => {
                let options = EigenOptions {
                    modes: available,
                    ..options
                };
                solve::solve(&system.k, &system.m, SolverChoice::Auto, &options)
                    .map_err(solve_error(file))?
                    .0
            }
            Err(e) => return Err(solve_error(file)(e)),
        };
        let got = solution.eigenvalues.len();
        let top = solution.eigenvalues.last().copied().unwrap_or(0.0);
        let all = got < count || count >= n;
        let done = requested.is_some() || top > cutoff || all || count >= MAX_AUTO_MODES;
        if done {
            let reached = top > cutoff || all;
            let mut modes = Modes {
                eigenvalues: solution.eigenvalues,
                vectors: solution.eigenvectors,
            };
            if requested.is_none() {
                // Keep the modes up to the cutoff (and at least one).
                let keep = modes
                    .eigenvalues
                    .iter()
                    .take_while(|&&l| l <= cutoff)
                    .count()
                    .max(1);
                modes.eigenvalues.truncate(keep);
                modes.vectors = modes.vectors.subcols(0, keep).to_owned();
            }
            return Ok((modes, reached));
        }
        count = (2 * count).min(n).min(MAX_AUTO_MODES);
    }
}

/// ζ of each mode for its grid band: Rayleigh `α/2ω + βω/2` plus the projected
/// `φᵀC_dφ/2ω + φᵀK_ηφ/2ω²`.
fn band_ratios(model: &HarmonicModel<'_>, modes: &Modes) -> Vec<f64> {
    let n = modes.vectors.nrows();
    (0..modes.eigenvalues.len())
        .map(|i| {
            let lambda = modes.eigenvalues[i].max(0.0);
            let w = lambda.sqrt();
            if w <= 0.0 {
                return 0.0;
            }
            let phi: Vec<f64> = (0..n).map(|r| modes.vectors[(r, i)]).collect();
            let mut z = model.rayleigh.map_or(0.0, |r| r.damping_ratio(w));
            for c in [&model.damping.c_discrete, &model.damping.c_component]
                .into_iter()
                .flatten()
            {
                z += quad(c, &phi) / (2.0 * w);
            }
            if let Some(k) = &model.damping.k_loss {
                z += quad(k, &phi) / (2.0 * lambda);
            }
            z
        })
        .collect()
}

/// `xᵀ A x`.
fn quad(a: &sprs::CsMat<f64>, x: &[f64]) -> f64 {
    a.iter().map(|(v, (i, j))| x[i] * v * x[j]).sum()
}

/// Describes the design's damping for the report.
fn damping_text(design: &Design, rayleigh: Option<RayleighCoefficients>) -> String {
    let mut parts = Vec::new();
    if let Some(r) = rayleigh {
        parts.push(format!(
            "Rayleigh C = αM + βK, α = {:.6e} 1/s, β = {:.6e} s",
            r.alpha, r.beta
        ));
    }
    let sources = crate::design::damping::non_proportional_sources(design);
    if !sources.is_empty() {
        parts.push(format!(
            "non-proportional: {} (dashpots as viscous C, loss factors as K(1 + iη))",
            sources.join(", ")
        ));
    }
    if parts.is_empty() {
        "none (undamped)".to_string()
    } else {
        parts.join("; ")
    }
}

/// The phase of `z` in degrees, (−180, 180].
fn phase_deg(z: c64) -> f64 {
    let p = z.im.atan2(z.re).to_degrees();
    if p <= -180.0 {
        p + 360.0
    } else {
        p
    }
}

/// Harmonic analysis of a validated plain design with a `harmonic` section.
pub fn analyze_design(
    design: &Design,
    file: &str,
    options: &FrfOptions,
) -> Result<FrfAnalysis, Error> {
    let harmonic = design.harmonic.as_ref().ok_or_else(|| {
        Error::invalid(
            file,
            "harmonic",
            "a harmonic response needs a `harmonic` section: from_hz, to_hz, points, excitation and responses",
        )
    })?;
    let mesh = Mesh::generate(design, file)?;
    let system = assembly::assemble(design, &mesh, file)?;
    let frequencies = None;
    analyze_on(design, harmonic, mesh, &system, options, frequencies, file)
}

/// [`analyze_design`] at the given frequencies (Hz) instead of the section's grid (for
/// comparisons against another code's own frequencies).
pub fn analyze_at(
    design: &Design,
    file: &str,
    options: &FrfOptions,
    frequencies_hz: &[f64],
) -> Result<FrfAnalysis, Error> {
    let harmonic = design
        .harmonic
        .as_ref()
        .ok_or_else(|| Error::invalid(file, "harmonic", "needs a `harmonic` section"))?;
    let mesh = Mesh::generate(design, file)?;
    let system = assembly::assemble(design, &mesh, file)?;
    analyze_on(
        design,
        harmonic,
        mesh,
        &system,
        options,
        Some(frequencies_hz),
        file,
    )
}

fn analyze_on(
    design: &Design,
    harmonic: &Harmonic,
    mesh: Mesh,
    system: &System,
    options: &FrfOptions,
    frequencies_hz: Option<&[f64]>,
    file: &str,
) -> Result<FrfAnalysis, Error> {
    let kind = harmonic.excitation.kind().ok_or_else(|| {
        Error::invalid(
            file,
            "harmonic.excitation",
            "give exactly one kind of excitation",
        )
    })?;
    let n = system.reduction.reduced_dofs();
    if n == 0 {
        return Err(solve_error(file)(solve::SolveError::Empty));
    }
    let damping = assembly::damping::assemble_damping(design, &mesh, system, file)?;
    let rayleigh = crate::modal::rayleigh_coefficients(design.damping.as_ref());
    let load = reduce(system, &full_load(design, &mesh, system, &kind, file)?);
    let mut rows = Vec::with_capacity(harmonic.responses.len());
    for (i, r) in harmonic.responses.iter().enumerate() {
        let node = point_node(
            &mesh,
            r.point,
            file,
            &format!("harmonic.responses[{i}].point"),
        )?;
        rows.push(reduced_row(system, node * DOFS_PER_NODE + r.dof.index()));
    }
    let model = HarmonicModel {
        system,
        rayleigh,
        damping: &damping,
        load,
        rows,
    };
    let mut warnings = crate::modal::checks::model_warnings(
        design,
        &mesh,
        &crate::modal::naming::ModelNames::plain(),
    );

    let cutoff_hz = MODAL_CUTOFF_FACTOR * harmonic.to_hz;
    let cutoff = (2.0 * PI * cutoff_hz).powi(2);
    let first_batch = design.requested_modes().max(12);
    let (modes, reached) = undamped_modes(system, harmonic.modes, first_batch, cutoff, file)?;
    let zetas = band_ratios(&model, &modes);
    let natural: Vec<NaturalFrequency> = modes
        .eigenvalues
        .iter()
        .zip(&zetas)
        .enumerate()
        .map(|(i, (&l, &z))| NaturalFrequency {
            mode: i + 1,
            frequency_hz: l.max(0.0).sqrt() / (2.0 * PI),
            damping_ratio: z,
        })
        .collect();
    let top_hz = natural.last().map_or(0.0, |m| m.frequency_hz);
    if options.method == Method::Modal && harmonic.modes.is_none() && !reached {
        warnings.push(format!(
            "modal superposition truncated: {} modes reach {top_hz:.4} Hz, below {cutoff_hz:.4} Hz ({MODAL_CUTOFF_FACTOR} × to_hz); the residual static correction covers the rest quasi-statically (check with --method direct)",
            natural.len()
        ));
    }
    if options.method == Method::Modal && harmonic.modes.is_some() && top_hz < harmonic.to_hz {
        warnings.push(format!(
            "harmonic.modes = {} reaches only {top_hz:.4} Hz, below to_hz = {} Hz: modes in the range are missing from the superposition (only the residual static correction stands for them)",
            natural.len(),
            harmonic.to_hz
        ));
    }
    let sources = crate::design::damping::non_proportional_sources(design);
    if options.method == Method::Modal && !sources.is_empty() {
        warnings.push(format!(
            "non-proportional damping ({}) is projected onto the {} undamped modes (coupled modal equations, exact only with every mode): check with --method direct",
            sources.join(", "),
            natural.len()
        ));
    }
    if rayleigh.is_none() && sources.is_empty() {
        warnings.push(
            "the design has no damping: the response is unbounded at every natural frequency, and the peaks reported are limited by the frequency grid"
                .to_string(),
        );
    }
    if let ExcitationKind::BaseRotation { point, .. } = kind {
        let supported = design.supports.iter().any(|s| match &s.at {
            crate::design::NodeSelector::Point(p) => *p == point,
            crate::design::NodeSelector::Line([a, b]) => *a == point || *b == point,
            crate::design::NodeSelector::All => true,
            // A group's nodes are known only after meshing; a point that coincides with one of
            // them merges with it, so no warning is given.
            crate::design::NodeSelector::Group(_) => true,
        });
        if !supported {
            warnings.push(format!(
                "harmonic.excitation.base_rotation.point: points[{point}] is not a supported point; the base still turns rigidly about the axis through it"
            ));
        }
    }

    let band_input: Vec<(f64, f64)> = natural
        .iter()
        .filter(|m| m.frequency_hz > 0.0)
        .map(|m| (m.frequency_hz, m.damping_ratio))
        .collect();
    let (frequencies, band_points) = match frequencies_hz {
        Some(f) => (f.to_vec(), 0),
        None => grid::frequencies(
            harmonic.from_hz,
            harmonic.to_hz,
            harmonic.points,
            &band_input,
        ),
    };

    let values: Vec<Vec<c64>> = match options.method {
        Method::Modal => modal::solve(&model, &modes, &frequencies, file)?,
        Method::Direct => direct::solve(&model, &frequencies, file)?,
    };
    if values
        .iter()
        .flatten()
        .any(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        return Err(Error::invalid(
            file,
            "harmonic",
            "the response is not finite: a frequency of the grid coincides with an undamped natural frequency, or the model is out of double range; add damping",
        ));
    }

    let mut responses = Vec::with_capacity(harmonic.responses.len());
    let mut peaks = Vec::new();
    for (i, r) in harmonic.responses.iter().enumerate() {
        let column: Vec<c64> = values.iter().map(|v| v[i]).collect();
        let magnitude: Vec<f64> = column.iter().map(|z| z.norm()).collect();
        let phase: Vec<f64> = column.iter().map(|&z| phase_deg(z)).collect();
        let max = magnitude.iter().copied().fold(0.0, f64::max);
        for k in 1..magnitude.len().saturating_sub(1) {
            let m = magnitude[k];
            if m > magnitude[k - 1] && m >= magnitude[k + 1] && m > PEAK_FLOOR * max {
                peaks.push(Peak {
                    point: r.point,
                    dof: r.dof,
                    frequency_hz: frequencies[k],
                    magnitude: m,
                    phase_deg: phase[k],
                });
            }
        }
        responses.push(ResponseCurve {
            point: r.point,
            dof: r.dof,
            unit: if r.dof.index() < 3 { "m" } else { "rad" },
            magnitude,
            phase_deg: phase,
            real: column.iter().map(|z| z.re).collect(),
            imag: column.iter().map(|z| z.im).collect(),
        });
    }

    let kind_name = match kind {
        ExcitationKind::PointLoad { .. } => "force",
        ExcitationKind::BaseAcceleration(_) => "base_acceleration",
        ExcitationKind::BaseRotation { .. } => "base_rotation",
    };
    let response_quantity = if kind.is_base_motion() {
        "complex amplitude U of each response DOF relative to the moving base (the deformation, u_abs = u_base + u): displacement in m, rotation in rad, for the excitation amplitude as given; u(t) = Re(U e^{iωt}) for the base motion Re(a e^{iωt})".to_string()
    } else {
        "complex amplitude U of each response DOF: displacement in m, rotation in rad, for the excitation amplitude as given; u(t) = Re(U e^{iωt}) for the load Re(F e^{iωt})".to_string()
    };
    let result = FrfResult {
        name: design.name.clone(),
        method: options.method.name(),
        modes_used: natural.len(),
        residual_correction: options.method == Method::Modal,
        dofs: n,
        excitation_kind: kind_name,
        excitation: kind.describe(),
        response_quantity,
        damping: damping_text(design, rayleigh),
        rayleigh,
        natural_frequencies: natural,
        grid: GridInfo {
            uniform_points: if frequencies_hz.is_some() {
                0
            } else {
                harmonic.points
            },
            band_points,
            rule: format!(
                "uniform from_hz + k (to_hz − from_hz)/(points − 1), plus {} points fₙ(1 + 4ζt), t ∈ [−1, 1] in steps of 1/16, across each natural frequency fₙ in range (ζ clamped to [{:e}, {}])",
                grid::BAND_POINTS,
                grid::MIN_BAND_RATIO,
                grid::MAX_BAND_RATIO
            ),
        },
        frequencies_hz: frequencies,
        responses,
        peaks,
        warnings,
    };
    Ok(FrfAnalysis { result, mesh })
}

/// `flapmodal frf FILE`: loads and analyses the design and writes `out/frf-<name>/`; returns
/// the analysis and the report directory.
pub fn run(
    path: &std::path::Path,
    out: &std::path::Path,
    options: &FrfOptions,
) -> Result<(FrfAnalysis, std::path::PathBuf), Error> {
    let file = path.display().to_string();
    let design = Design::load(path)?;
    crate::report::check_report_dir_owner(
        out,
        &crate::report::frf_report::folder_name(&design.name),
        crate::report::frf_report::KEY_FILE,
    )?;
    let analysis = analyze_design(&design, &file, options)?;
    let dir = crate::report::frf_report::write_frf_report(out, &analysis)?;
    Ok((analysis, dir))
}

/// The responses at each frequency from the reduced solution: `Uᵢ = Tᵢ · Q`.
pub(crate) fn pick(rows: &[Vec<(usize, f64)>], q: &[c64]) -> Vec<c64> {
    rows.iter()
        .map(|row| {
            row.iter()
                .fold(c64::new(0.0, 0.0), |acc, &(j, t)| acc + q[j] * t)
        })
        .collect()
}

/// Runs `f` over the frequencies in parallel, in order.
pub(crate) fn per_frequency<T: Send>(
    frequencies: &[f64],
    f: impl Fn(f64) -> Result<T, Error> + Sync,
) -> Result<Vec<T>, Error> {
    frequencies.par_iter().map(|&hz| f(hz)).collect()
}
