//! Modal analysis: the pipeline design → mesh → assembly → eigen solve → modal quantities.
//!
//! For each mass-normalised mode φᵢ (φᵢᵀMφᵢ = 1) on the full DOFs `u = Tq`:
//! - angular frequency ωᵢ = √λᵢ, frequency fᵢ = ωᵢ/2π, Rayleigh damping ratio
//!   ζᵢ = α/(2ωᵢ) + βωᵢ/2 ([`damping`]);
//! - participation factor Γᵢ,d = φᵢᵀ M r_d for the unit rigid translation r_d of the whole
//!   model along d ∈ {x, y, z}, effective mass Γ² and its fraction of the total mass rᵀMr
//!   (Chopra, *Dynamics of Structures*, §13.2);
//! - the largest nodal translation |uᵢ| and the node where it occurs, and the shape scaled to a
//!   1 mm reference translation with the part and design point where it moves most ([`scaled`]);
//! - rotational participation Γ_θ = φᵢᵀ M r_θ about global axes through a reference point (an
//!   actuator's rocker pivot D, whose x axis is the flapping axis), effective inertia Γ_θ² and
//!   its fraction of the total rotary inertia ([`participation`]);
//! - the share of its strain energy and of its kinetic energy held by each named part of the
//!   model ([`energy`]);
//! - for actuators, its distance from the nearest flapping harmonic ([`resonance`]).
//!
//! `--around-hz` searches keep the global mode numbers: a mode's number is one more than the
//! Sturm count of the eigenvalues below it. Shapes of two designs are compared in each wing's
//! frame ([`wing_frame`], [`compare`]).
//!
//! Modes are of three kinds. Rigid-body and zero-stiffness mechanism modes are recognised by
//! geometry ([`rigid`]) and reported with `"kind": "rigid"`, frequency 0 and no damping ratio
//! (ζ is undefined at ω = 0), never dropped. A mode storing most of its strain energy (more
//! than [`MECHANISM_ENERGY_SHARE`]) in the design's `compliant_joints` — an actuator's
//! compliant segment — is a compliant mechanism moving on its kinematic degree of freedom
//! against its pseudo-rigid-body spring, the links and the wing riding along nearly rigidly:
//! it is reported as `"kind": "mechanism"`, with its (physical, non-zero) frequency and
//! damping ratio. All other modes are `"elastic"`.
//! Every mode carries its residual on the original matrices; a mode above the tolerance is
//! marked `"converged": false` and a warning says so.

pub mod checks;
pub mod compare;
pub mod complex;
pub mod damping;
pub mod energy;
pub mod fast;
pub mod mac;
pub mod naming;
pub mod participation;
pub mod resonance;
pub mod rigid;
pub mod scaled;
pub mod sweep;
pub mod wing_frame;

use std::collections::BTreeMap;
use std::f64::consts::PI;

use rayon::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::assembly::{self, System};
use crate::design::prestress::PrestressSource;
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::solve::{self, EigenOptions, SolverChoice, SturmCheck};

pub use damping::{rayleigh_coefficients, RayleighCoefficients};

/// Backward error every reported mode must meet ([`crate::solve::backward_errors`]): a
/// thousand times the unit round-off leaves room for the dimension of the model while still
/// catching any pair that is not an eigenpair of K and M.
pub const BACKWARD_ERROR_TOLERANCE: f64 = 1e-12;

/// What `analyze` should compute.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AnalysisOptions {
    /// Number of modes; `None` takes the design's `modes` (default 6).
    pub modes: Option<usize>,
    /// Dense, sparse, or by size.
    pub solver: SolverChoice,
    /// Search for the modes nearest this frequency (Hz) instead of the lowest; the modes
    /// found keep their global numbers (one more than the eigenvalues below them).
    pub around_hz: Option<f64>,
    /// Proportional (real modes) or complex modes ([`complex`]); `auto` by the design.
    pub damping: complex::DampingChoice,
    /// Full or projected complex-mode solve.
    pub complex_method: complex::ComplexMethod,
    /// Undamped modes in the projection basis (default [`complex::projection_modes`]).
    pub projection_modes: Option<usize>,
    /// Flapping harmonics n = 1…N checked for resonance in actuator designs; `None` covers
    /// every computed mode ([`resonance::default_harmonics`]).
    pub harmonics: Option<usize>,
}

/// Share of a mode's strain energy in the design's compliant joints above which the mode is a
/// mechanism mode. "Most of it": the linkage's swing against the segment's spring stores
/// 99 % or more there (the rest is the wing's flexing under the swing's inertia, of order
/// (f₁/f₂)²), while the structure's own modes store a few % at most.
pub const MECHANISM_ENERGY_SHARE: f64 = 0.5;

/// What a mode does to the structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    /// Deforms the structure.
    Elastic,
    /// Strains nothing: rigid-body motion or a mechanism with no stiffness; f = 0.
    Rigid,
    /// An actuator's linkage swinging on its kinematic degree of freedom, held by the compliant
    /// segment alone (most of the strain energy there).
    Mechanism,
    /// A real root of a non-proportionally damped model: decays without oscillating.
    Overdamped,
}

impl ModeKind {
    /// The field's word for it, as in the JSON.
    pub fn name(self) -> &'static str {
        match self {
            ModeKind::Elastic => "elastic",
            ModeKind::Rigid => "rigid",
            ModeKind::Mechanism => "mechanism",
            ModeKind::Overdamped => "overdamped",
        }
    }
}

/// A value per translation direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Directional {
    pub ux: f64,
    pub uy: f64,
    pub uz: f64,
}

/// One mode of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// 1-based, ascending frequency.
    pub mode: usize,
    pub kind: ModeKind,
    /// Hz (0 for rigid modes).
    pub frequency_hz: f64,
    /// rad/s (0 for rigid modes).
    pub angular_frequency: f64,
    /// The computed eigenvalue λ = ω² in rad²/s², as the solver returned it.
    pub eigenvalue: f64,
    /// Rayleigh damping ratio (fraction of critical); `null` for rigid modes.
    pub damping_ratio: Option<f64>,
    /// Effective mass over total mass, per direction.
    pub effective_mass_fraction: Directional,
    /// Γ = φᵀ M r per direction, kg^½.
    pub participation_factor: Directional,
    /// Γ_θ = φᵀ M r_θ about the axes of [`ModalResult::rotation_axes`], kg^½·m.
    pub rotational_participation_factor: participation::Rotational,
    /// Effective inertia Γ_θ² about each axis, kg·m².
    pub effective_inertia: participation::Rotational,
    /// Effective inertia over the total rotary inertia about each axis.
    pub effective_inertia_fraction: participation::Rotational,
    /// The shape scaled to a 1 mm reference translation ([`scaled`]); absent for a shape
    /// without nodal translation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scaled: Option<scaled::ScaledShape>,
    /// Largest nodal translation of the mass-normalised shape, m·kg^-½.
    pub max_displacement: f64,
    /// Index of the node where it occurs.
    pub max_displacement_node: usize,
    /// Its position, m.
    pub max_displacement_at: [f64; 3],
    /// Relative residual ‖Kφ − λMφ‖ / ‖Kφ‖ on the reduced matrices (limited to about
    /// ε λ_max/λ in stiff–soft models, so informative rather than a pass mark).
    pub residual: f64,
    /// Normwise backward error ‖Kφ − λMφ‖ / ((‖K‖ + |λ|‖M‖)‖φ‖).
    pub backward_error: f64,
    /// Whether the backward error meets [`BACKWARD_ERROR_TOLERANCE`] and φᵀMφ = 1 holds.
    pub converged: bool,
    /// Share of the mode's strain energy in each part (summing to 1); empty for rigid modes.
    pub strain_energy_fraction: BTreeMap<String, f64>,
    /// Share of the mode's kinetic energy in each part (beams, shells and point masses by their
    /// `part`; summing to 1), rigid modes included ([`energy`]).
    pub kinetic_energy_fraction: BTreeMap<String, f64>,
    // Damping beyond Rayleigh ([`complex`]); all absent from undamped reports.
    /// −Re λ, 1/s (ζω for a Rayleigh-damped mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decay_rate: Option<f64>,
    /// Im λ/2π, Hz (ω√(1 − ζ²)/2π for a Rayleigh-damped mode; 0 when overdamped).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damped_frequency_hz: Option<f64>,
    /// "rayleigh" (real mode, proportional damping) or "complex" (complex eigenvalue).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_source: Option<complex::DampingSource>,
    /// Modal strain energy estimate Σₚ ηₚUₚ/(2U) + φᵀCφ/(2ω) on the paired undamped mode.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mse_damping_ratio: Option<f64>,
    /// The complex eigenvalue λ as `[Re, Im]`, 1/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub complex_eigenvalue: Option<[f64; 2]>,
    /// Normwise backward error of λ and its complex shape in the full reduced model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub complex_residual: Option<f64>,
    /// Magnitude and phase of the complex shape's nodal translations ([`complex::ComplexShape`]);
    /// absent for real modes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub complex_shape: Option<complex::ComplexShapeReport>,
}

impl Mode {
    /// The part holding the largest share of the strain energy, with that share; `None` for
    /// rigid modes.
    pub fn dominant_part(&self) -> Option<(&str, f64)> {
        self.strain_energy_fraction.iter().fold(
            None,
            |best: Option<(&str, f64)>, (part, &share)| match best {
                Some((_, b)) if b >= share => best,
                _ => Some((part.as_str(), share)),
            },
        )
    }
}

/// The modal report of one design (the `--json` contract).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModalResult {
    pub name: String,
    /// Independent DOFs after supports and constraints.
    pub dofs: usize,
    /// Mesh nodes.
    pub nodes: usize,
    /// Beam and shell elements.
    pub elements: usize,
    /// Total mass of the model, kg.
    pub total_mass: f64,
    /// Rayleigh coefficients, `null` when undamped.
    pub rayleigh: Option<RayleighCoefficients>,
    /// How complex modes were computed ("full", "projection (…)"); absent for real modes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub complex_modes: Option<String>,
    /// The non-proportional damping sources by key path (loss factors, dashpots, joint
    /// dampers, component modal damping; `design::damping::non_proportional_sources`); absent
    /// when there are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub damping_sources: Vec<String>,
    /// Solver that ran: "dense" or "sparse".
    pub solver: String,
    /// Sturm-sequence check of the sparse solver.
    pub sturm_check: SturmCheck,
    /// The axes of the rotational participation and the total rotary inertia about them.
    pub rotation_axes: participation::RotationAxes,
    /// Prestress of the modes, (K + K_σ) φ = ω² M φ: "none", "given" (explicit) or "loads".
    pub prestress: PrestressSource,
    /// Four-bar and PRBM metrics, for actuator designs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mechanism: Option<crate::mechanism::MechanismReport>,
    pub modes: Vec<Mode>,
    /// The modes against the flapping harmonics, for actuator designs ([`resonance`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub resonance: Option<resonance::ResonanceCheck>,
    /// Everything suspicious the analysis noticed.
    pub warnings: Vec<String>,
}

/// Everything an analysis produced: the report and what reports and plots need.
#[derive(Debug, Clone)]
pub struct ModalAnalysis {
    pub result: ModalResult,
    pub mesh: Mesh,
    pub system: System,
    /// Mass-normalised shapes on all nodal DOFs (`6 × nodes`), one per mode; for a complex mode
    /// its best real approximation ([`complex`]).
    pub shapes: Vec<Vec<f64>>,
    /// The complex shape of each complex mode (`None` for real and rigid modes), one per mode.
    pub complex_shapes: Vec<Option<complex::ComplexShape>>,
    /// The wing's frame (root, spar, chord, normal) of an actuator design, in which mode shapes
    /// of designs whose wings sit at different angles are compared; `None` for plain designs
    /// (compared in global coordinates).
    pub wing_frame: Option<wing_frame::WingFrame>,
    /// Springs, rigid links, point masses and the linkage detail, for the figures.
    pub symbols: crate::mesh::MeshSymbols,
    /// Wall time of each stage. Kept out of the JSON, which must be byte-identical from run
    /// to run; `analyze --timings` prints it.
    pub timings: StageTimings,
}

/// Wall-clock seconds spent in each stage of [`analyze`] (cf. the step timings CalculiX
/// prints), for finding where a large model's time goes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimings {
    /// Mesh generation and node merging.
    pub mesh_s: f64,
    /// Element matrices, assembly and constraint reduction.
    pub assembly_s: f64,
    /// Eigen solve, Sturm check included.
    pub solve_s: f64,
    /// Backward errors, modal quantities, rigid-mode and strain-energy classification.
    pub postprocess_s: f64,
}

/// Analyses a validated design of either kind: an actuator is expanded into its structure
/// first and its mechanism report attached. `file` names the design in errors.
pub fn analyze_design(
    design: &Design,
    file: &str,
    options: &AnalysisOptions,
) -> Result<ModalAnalysis, Error> {
    if options.harmonics == Some(0) {
        return Err(Error::invalid(
            file,
            "--harmonics",
            "the number of flapping harmonics must be at least 1",
        ));
    }
    match design.expand_actuator(file)? {
        Some(expanded) => {
            let names = naming::ModelNames::actuator(&expanded);
            let mut analysis = analyze_named(&expanded.design, file, options, &names)?;
            analysis
                .result
                .warnings
                .extend(expanded.warnings.iter().cloned());
            analysis.wing_frame = Some(wing_frame::WingFrame::of_actuator(design, &expanded));
            let plausibility = checks::actuator_warnings(design, &analysis.result);
            analysis.result.warnings.extend(plausibility);
            if expanded.mechanism.prbm_exceeds_validity_range {
                analysis.result.warnings.push(format!(
                    "the compliant segment deflects {:.1}° over the cycle, beyond the PRBM's validity range (about 64°)",
                    expanded.mechanism.prbm_deflection_max_deg
                ));
            }
            if expanded.mechanism.exceeds_allowable_stress == Some(true) {
                analysis.result.warnings.push(format!(
                    "the compliant segment's bending stress bound {:.3e} Pa exceeds the material's allowable stress",
                    expanded.mechanism.bending_stress_max
                ));
            }
            if !expanded.mechanism.transmission_angle_feasible {
                analysis.result.warnings.push(format!(
                    "the transmission angle leaves the 45°–135° band ({:.1}°–{:.1}°)",
                    expanded.mechanism.transmission_angle_min_deg,
                    expanded.mechanism.transmission_angle_max_deg
                ));
            }
            analysis.result.mechanism = Some(expanded.mechanism);
            if let Some(actuator) = &design.actuator {
                let content = resonance::excitation_content(&expanded.linkage);
                let check = resonance::check(
                    &analysis.result.modes,
                    actuator.flapping_frequency_hz,
                    options.harmonics,
                    content.as_deref(),
                );
                analysis.result.warnings.extend(resonance::warnings(&check));
                analysis.result.resonance = Some(check);
            }
            Ok(analysis)
        }
        None => analyze(design, file, options),
    }
}

/// Meshes, assembles and solves a validated design with explicit geometry (no actuator
/// section). `file` names it in errors.
pub fn analyze(
    design: &Design,
    file: &str,
    options: &AnalysisOptions,
) -> Result<ModalAnalysis, Error> {
    analyze_named(design, file, options, &naming::ModelNames::plain())
}

/// [`analyze`] with the names warnings and reports use for the model's features and points,
/// its rotation axes and its shape-scaling reference ([`naming`]).
pub fn analyze_named(
    design: &Design,
    file: &str,
    options: &AnalysisOptions,
    names: &naming::ModelNames,
) -> Result<ModalAnalysis, Error> {
    let clock = std::time::Instant::now();
    let mesh = Mesh::generate(design, file)?;
    let mesh_s = clock.elapsed().as_secs_f64();
    let mut system = assembly::assemble(design, &mesh, file)?;
    // Prestress: the solve and every check below see K + K_σ (element strain energies stay
    // the elastic ones); a prestress that buckles the structure is refused here.
    let (prestress, k_sigma) =
        match crate::buckling::prestressed_stiffness(design, &mesh, &system, file)? {
            Some(p) => {
                system.k = p.total;
                (p.source, Some(p.k_sigma))
            }
            None => (PrestressSource::None, None),
        };
    let prestress_scale = k_sigma
        .as_ref()
        .and_then(|g| {
            solve::spectrum_scale(solve::as_faer(g).ok()?, solve::as_faer(&system.m).ok()?)
        })
        .unwrap_or(0.0);
    let assembly_s = clock.elapsed().as_secs_f64() - mesh_s;
    let requested = options.modes.unwrap_or(design.requested_modes());
    let sources = crate::design::damping::non_proportional_sources(design);
    let complex_modes = match options.damping {
        complex::DampingChoice::Proportional if !sources.is_empty() => {
            return Err(Error::invalid(
                file,
                "--damping",
                format!(
                    "proportional damping was asked for, but the design has non-proportional damping: {}",
                    sources.join(", ")
                ),
            ));
        }
        complex::DampingChoice::Proportional => false,
        complex::DampingChoice::Auto => !sources.is_empty(),
        complex::DampingChoice::Complex => true,
    };
    let undamped_modes = if complex_modes {
        options
            .projection_modes
            .unwrap_or(complex::projection_modes(requested))
            .max(requested)
            .min(system.reduction.reduced_dofs())
    } else {
        requested
    };
    let eig_options = EigenOptions {
        modes: undamped_modes,
        shift: options.around_hz.map(|f| (2.0 * PI * f).powi(2)),
        tolerance: 1e-8,
    };
    let (solution, solver) = solve::solve(&system.k, &system.m, options.solver, &eig_options)
        .map_err(|source| Error::Solve {
            file: file.to_string(),
            source,
        })?;
    let solve_s = clock.elapsed().as_secs_f64() - mesh_s - assembly_s;

    let (kf, mf) = (
        solve::as_faer(&system.k).map_err(|source| Error::Solve {
            file: file.to_string(),
            source,
        })?,
        solve::as_faer(&system.m).map_err(|source| Error::Solve {
            file: file.to_string(),
            source,
        })?,
    );
    let backward = solve::backward_errors(
        kf,
        mf,
        &solution.eigenvalues,
        solution.eigenvectors.as_ref(),
    );
    let modes_below = modes_below(kf, mf, &solution.eigenvalues, options.around_hz.is_some())
        .map_err(|source| Error::Solve {
            file: file.to_string(),
            source,
        })?;
    let mut warnings = checks::model_warnings(design, &mesh, names);
    if solution.eigenvalues.len() < requested {
        warnings.push(format!(
            "{requested} modes were requested but the model has only {} with mass",
            solution.eigenvalues.len()
        ));
    }
    let rayleigh = rayleigh_coefficients(design.damping.as_ref());
    if let Some(r) = rayleigh {
        if r.alpha < 0.0 || r.beta < 0.0 {
            warnings.push(format!(
                "the damping anchors give a negative Rayleigh coefficient (alpha {:.4e}, beta {:.4e}): modes far outside the anchor band get negative damping",
                r.alpha, r.beta
            ));
        }
    }

    let n_full = system.reduction.full_dofs;
    let mut influence = [vec![0.0; n_full], vec![0.0; n_full], vec![0.0; n_full]];
    for node in 0..mesh.node_count() {
        for (d, r) in influence.iter_mut().enumerate() {
            r[node * DOFS_PER_NODE + d] = 1.0;
        }
    }
    let m_r: [Vec<f64>; 3] = influence.each_ref().map(|r| sp_mul(&system.m_full, r));
    let direction_mass: [f64; 3] = [0, 1, 2].map(|d| dot(&influence[d], &m_r[d]));
    let total_mass = direction_mass[0];
    let (rotation_origin, through) = match names.rotation_origin {
        Some(p) => (design.points[p], names.point(p)),
        None => ([0.0; 3], "global origin".to_string()),
    };
    let rotations = participation::rotation_influence(&mesh, rotation_origin);
    let m_rot: [Vec<f64>; 3] = rotations.each_ref().map(|r| sp_mul(&system.m_full, r));
    let total_inertia: [f64; 3] = [0, 1, 2].map(|k| dot(&rotations[k], &m_rot[k]));
    let node_parts = scaled::node_parts(design, &mesh, names);

    // Modes are independent here: formed in parallel, collected in order (warnings too).
    let per_mode: Vec<(Mode, Vec<f64>, Vec<String>)> = solution
        .eigenvalues
        .par_iter()
        .enumerate()
        .map(|(i, &lambda)| {
            let mut warnings = Vec::new();
            let q: Vec<f64> = (0..solution.eigenvectors.nrows())
                .map(|r| solution.eigenvectors[(r, i)])
                .collect();
            let shape = system.reduction.expand(&q);
            let deformation = rigid::deformation_ratio(design, &mesh, &shape);
            // A motion that strains no element is rigid only if the prestress does no work on
            // it either (judged on K + K_σ): a prestress that is not self-equilibrated resists
            // rigid rotations like dead loads do.
            let held = k_sigma
                .as_ref()
                .map(|g| rigid::prestress_energy_ratio(g, &q, prestress_scale))
                .is_some_and(|r| r > rigid::RIGID_PRESTRESS_RATIO);
            let kind = if deformation < rigid::RIGID_DEFORMATION_RATIO && !held {
                ModeKind::Rigid
            } else {
                ModeKind::Elastic
            };
            if held && deformation < rigid::RIGID_DEFORMATION_RATIO {
                warnings.push(format!(
                    "mode {} is a rigid motion held only by the prestress (ω² = {lambda:.4e} rad²/s²): the given prestress is not self-equilibrated, so it acts like dead loads fixed in space",
                    i + 1
                ));
            }
            if kind == ModeKind::Elastic && lambda <= 0.0 {
                warnings.push(format!(
                    "mode {} deforms the structure but has ω² = {lambda:.3e} ≤ 0: the model may be unstable or ill-conditioned",
                    modes_below + i + 1
                ));
            }
            let omega = match kind {
                ModeKind::Rigid => 0.0,
                _ => lambda.max(0.0).sqrt(),
            };
            let damping_ratio = match (kind, rayleigh) {
                (ModeKind::Rigid, _) => None,
                (_, Some(r)) if omega > 0.0 => Some(r.damping_ratio(omega)),
                (_, None) => Some(0.0),
                _ => None,
            };
            let gamma: [f64; 3] = [0, 1, 2].map(|d| dot(&shape, &m_r[d]));
            let fraction = |d: usize| {
                if direction_mass[d] > 0.0 {
                    gamma[d] * gamma[d] / direction_mass[d]
                } else {
                    0.0
                }
            };
            let (max_node, max_disp) = (0..mesh.node_count())
                .map(|n| {
                    let d = n * DOFS_PER_NODE;
                    (
                        n,
                        (shape[d].powi(2) + shape[d + 1].powi(2) + shape[d + 2].powi(2)).sqrt(),
                    )
                })
                .fold(
                    (0, 0.0),
                    |best, cur| if cur.1 > best.1 { cur } else { best },
                );
            let at = mesh.nodes[max_node];
            let gamma_theta: [f64; 3] = [0, 1, 2].map(|k| dot(&shape, &m_rot[k]));
            let (eff_inertia, eff_inertia_fraction) =
                participation::effective_inertia(gamma_theta, total_inertia);
            let scaled_shape = scaled::scale_shape(design, &mesh, names, &node_parts, &shape);
            let residual = solution.residuals[i];
            let backward_error = backward[i];
            let mphi = solve::spmv(mf, &q);
            let modal_mass: f64 = q.iter().zip(&mphi).map(|(a, b)| a * b).sum();
            let normalised = (modal_mass - 1.0).abs() <= 1e-8;
            let converged = backward_error <= BACKWARD_ERROR_TOLERANCE && normalised;
            if !converged {
                warnings.push(format!(
                    "mode {} did not converge: backward error {backward_error:.2e} (limit {BACKWARD_ERROR_TOLERANCE:.0e}), modal mass {modal_mass:.9}",
                    modes_below + i + 1
                ));
            }
            let mode = Mode {
                mode: modes_below + i + 1,
                kind,
                frequency_hz: omega / (2.0 * PI),
                angular_frequency: omega,
                eigenvalue: lambda,
                damping_ratio,
                effective_mass_fraction: Directional {
                    ux: fraction(0),
                    uy: fraction(1),
                    uz: fraction(2),
                },
                participation_factor: Directional {
                    ux: gamma[0],
                    uy: gamma[1],
                    uz: gamma[2],
                },
                rotational_participation_factor: participation::Rotational::from_array(
                    gamma_theta,
                ),
                effective_inertia: eff_inertia,
                effective_inertia_fraction: eff_inertia_fraction,
                scaled: scaled_shape,
                max_displacement: max_disp,
                max_displacement_node: max_node,
                max_displacement_at: [at.x, at.y, at.z],
                residual,
                backward_error,
                converged,
                strain_energy_fraction: BTreeMap::new(),
                kinetic_energy_fraction: BTreeMap::new(),
                decay_rate: None,
                damped_frequency_hz: None,
                damping_source: None,
                mse_damping_ratio: None,
                complex_eigenvalue: None,
                complex_residual: None,
                complex_shape: None,
            };
            (mode, shape, warnings)
        })
        .collect();
    let mut modes = Vec::with_capacity(per_mode.len());
    let mut shapes = Vec::with_capacity(per_mode.len());
    for (mode, shape, mode_warnings) in per_mode {
        modes.push(mode);
        shapes.push(shape);
        warnings.extend(mode_warnings);
    }
    warnings.extend(checks::unresolved_warnings(&modes));
    let energies = energy::strain_energy_by_part(design, &mesh, &system.k_full, &shapes, file)?;
    let kinetic = energy::kinetic_energy_by_part(design, &mesh, &system.m_full, &shapes, file)?;
    for (mode, t) in modes.iter_mut().zip(&kinetic) {
        mode.kinetic_energy_fraction = energy::fractions(t);
    }
    for (mode, e) in modes.iter_mut().zip(&energies) {
        if mode.kind == ModeKind::Rigid {
            continue;
        }
        mode.strain_energy_fraction = energy::fractions(e);
        let in_joints: f64 = design
            .compliant_joints
            .iter()
            .filter_map(|part| mode.strain_energy_fraction.get(part))
            .sum();
        if in_joints > MECHANISM_ENERGY_SHARE {
            mode.kind = ModeKind::Mechanism;
        }
    }

    let mut complex_method = None;
    let mut complex_shapes = vec![None; shapes.len()];
    if complex_modes {
        let matrices = crate::assembly::damping::assemble_damping(design, &mesh, &system, file)?;
        let undamped = complex::UndampedModes {
            modes: &modes,
            vectors: &solution.eigenvectors,
        };
        let out = complex::complex_modes(
            &system,
            &undamped,
            rayleigh,
            &matrices,
            requested,
            options.complex_method,
            options.projection_modes,
            options.around_hz.map(|f| 2.0 * PI * f),
            file,
        )?;
        modes = out.modes;
        shapes = out.shapes;
        complex_shapes = out.complex_shapes;
        warnings.extend(out.warnings);
        complex_method = Some(out.method);
    } else if rayleigh.is_some() {
        modes
            .iter_mut()
            .filter(|m| m.kind != ModeKind::Rigid)
            .for_each(complex::rayleigh_fields);
    }
    warnings.extend(checks::overdamped_warnings(design, &modes));

    let result = ModalResult {
        name: design.name.clone(),
        dofs: system.reduction.reduced_dofs(),
        nodes: mesh.node_count(),
        elements: mesh.beams.len() + mesh.shell_element_count(),
        total_mass,
        rayleigh,
        complex_modes: complex_method,
        damping_sources: crate::design::damping::non_proportional_sources(design),
        solver: solver.to_string(),
        sturm_check: solution.sturm_check,
        rotation_axes: participation::RotationAxes {
            origin: rotation_origin,
            through,
            flapping_axis: names.actuator.then(|| "rx".to_string()),
            total_inertia: participation::Rotational::from_array(total_inertia),
        },
        prestress,
        mechanism: None,
        modes,
        resonance: None,
        warnings,
    };
    let timings = StageTimings {
        mesh_s,
        assembly_s,
        solve_s,
        postprocess_s: clock.elapsed().as_secs_f64() - mesh_s - assembly_s - solve_s,
    };
    let symbols = crate::mesh::MeshSymbols::of(
        design,
        &mesh,
        names
            .actuator
            .then_some(("Linkage", naming::LINKAGE_PARTS.as_slice())),
    );
    Ok(ModalAnalysis {
        result,
        symbols,
        mesh,
        system,
        shapes,
        complex_shapes,
        wing_frame: None,
        timings,
    })
}

/// How many eigenvalues lie below the lowest one returned, so that modes found by a shifted
/// search (`--around-hz`) keep their global numbers: 0 for a lowest-modes search; otherwise the
/// Sturm count of `K − λ̂M` at `λ̂ = λ_lo (1 − 10⁻⁶)` ([`solve::sparse::eigenvalues_below`]),
/// just below the lowest returned `λ_lo` (eigenvalues closer than 10⁻⁶ relative count as one
/// cluster). A lowest returned mode at the rigid-body level `λ₀` ([`solve::rigid_scale`]) has
/// no mode below it.
fn modes_below(
    k: faer::sparse::SparseColMatRef<'_, usize, f64>,
    m: faer::sparse::SparseColMatRef<'_, usize, f64>,
    eigenvalues: &[f64],
    shifted: bool,
) -> Result<usize, solve::SolveError> {
    let Some(&lowest) = eigenvalues.first() else {
        return Ok(0);
    };
    let Some(scale) = solve::spectrum_scale(k, m) else {
        return Ok(0);
    };
    if !shifted || lowest <= solve::rigid_scale(scale) {
        return Ok(0);
    }
    solve::sparse::eigenvalues_below(k, m, lowest * (1.0 - 1e-6))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `A x` for a square sprs CSC matrix.
pub(crate) fn sp_mul(a: &sprs::CsMat<f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.rows()];
    if a.is_csc() {
        // Column by column over the raw arrays: the order of the generic iterator below,
        // without its per-entry index bookkeeping.
        let (indptr, indices, data) = (a.indptr(), a.indices(), a.data());
        for (j, &xj) in x.iter().enumerate().take(a.cols()) {
            let range = indptr.outer_inds_sz(j);
            for (&i, &v) in indices[range.clone()].iter().zip(&data[range]) {
                y[i] += v * xj;
            }
        }
        return y;
    }
    for (v, (i, j)) in a.iter() {
        y[i] += v * x[j];
    }
    y
}
