//! Complex modes of non-proportionally damped models: `(λ²M + λC + K + iK_η)ψ = 0`.
//!
//! **Model.** Viscous damping `C = αM + βK + Σ c b bᵀ + Σ C_p` (Rayleigh, dashpots and joint
//! dampers, component modal damping of flexible bodies, [`crate::assembly::damping`]) and hysteretic damping `K_η = Σₚ ηₚKₚ` (loss factors of
//! materials and parts). For hysteretic damping alone the time-domain root is `λ = i√μ`, μ the
//! complex eigenvalue of `(K + iK_η)φ = μMφ`, taking the root with `Im λ > 0`: with complex
//! stiffness the roots are *not* conjugate pairs; their mirrors `−i√μ` grow in time and are
//! discarded. Mixed viscous + hysteretic damping is solved as the one quadratic problem with the
//! complex stiffness `K + iK_η` (the loss factor frequency-independent, as Nastran's `GE` in a
//! complex eigenvalue solution), keeping the roots with `Im λ > 0`; for `K_η = 0` it reduces to
//! the viscous problem and its conjugate pairs, of which the upper root is reported.
//!
//! **Per mode** (docs/references.md, "Damping beyond Rayleigh"): `damping_ratio` `ζ = −Re λ/|λ|`,
//! `decay_rate` `−Re λ` (1/s), `damped_frequency_hz` `Im λ/2π`, `frequency_hz` `|λ|/2π` (the
//! undamped-equivalent natural frequency; `angular_frequency = |λ|`, `eigenvalue = |λ|²`). Real
//! roots are `"kind": "overdamped"` entries (`damped_frequency_hz` 0, `damping_ratio` null),
//! sorted among the modes by |λ| but not counted in the requested number. Roots whose shape
//! lies mostly (M-weighted) in the undamped rigid-body modes are those rigid modes' own roots
//! (λ = 0, or −α under Rayleigh damping): the rigid modes stay `"rigid"` entries, no extra ones.
//! `mse_damping_ratio` is the modal strain energy estimate on the undamped mode the complex mode
//! pairs with (largest `|φᵀMψ|`): `φᵀK_ηφ/(2φᵀKφ) + φᵀCφ/(2ω)` (Johnson & Kienholz 1982).
//! With a target frequency (`--around-hz`) the roots nearest it in |λ| are kept instead of the
//! lowest. `complex_residual` is the normwise backward error of the root in the full reduced model,
//! `‖P(λ)ψ‖ / ((|λ|²‖M‖₁ + |λ|‖C‖₁ + ‖K + iK_η‖₁)‖ψ‖)` (Tisseur 2000). The real-mode
//! quantities of a complex mode (participation, effective mass, largest displacement, strain
//! energy shares, mechanism or elastic) are those of its paired undamped mode; its real shape
//! ([`super::ModalAnalysis::shapes`]) is its best real approximation, `Re(e^{−iθ}ψ)` with
//! `θ = ½ arg(ψᵀMψ)`, mass-normalised, while the reports (VTU, figures, `complex_shapes.csv`,
//! `modal.json`) carry the complex shape itself ([`ComplexShape`]).
//!
//! **Methods.** [`ComplexMethod::Dense`]: the dense quadratic problem on all reduced DOFs
//! ([`crate::solve::quadratic`]), exact to round-off, the automatic choice for models up to
//! [`FULL_MAX_DOFS`]. [`ComplexMethod::Arnoldi`]: shift-invert Arnoldi on the linearised pencil
//! ([`crate::solve::arnoldi`]), one sparse complex LU per shift, the shifts on the imaginary axis
//! at the wanted modes' undamped frequencies — the full solve of large models
//! ([`ComplexMethod::Full`] takes it above [`FULL_MAX_DOFS`]), which checks the projection.
//! [`ComplexMethod::Projection`] (the method for large models, as ANSYS QRDAMP and Nastran's
//! modal complex eigenvalue solution): the basis is the undamped modes solved
//! ([`projection_modes`]: twice the requested number plus four by default) and static
//! correction (residual) vectors `(K − σM)⁻¹ f` for the force patterns f the retained modes
//! cannot represent — each damper's pattern `b`, and `K_ηφᵢ` and the component modal damping force `C_pφᵢ`
//! ([`crate::assembly::component_modes`]) for each retained mode — with the
//! retained modes' content removed from f first, then M-orthonormalised (vectors that add less
//! than 10⁻⁸ of their norm are dropped). The reduced quadratic problem is solved densely and
//! its roots lifted. A basis of every mode is exact; `tests/damping.rs` and
//! `tests/complex_solvers.rs` show the convergence with the basis size against the full solve
//! (on the shipped 1,162-DOF damped actuator the default basis is within 6·10⁻⁷ in |λ| and
//! 3·10⁻⁶ in ζ of the Arnoldi solve). Large models use the projection by default: the full
//! solve costs several times more for a difference far below any damping model's uncertainty.
//!
//! **Shapes.** Besides the real approximation, each complex mode keeps its complex shape
//! ([`ComplexShape`]) for the reports and for `compare`'s complex MAC.

use std::f64::consts::PI;

use faer::{c64, Mat};
use serde::Serialize;
use sprs::CsMat;

use super::{Mode, ModeKind, RayleighCoefficients};
use crate::assembly::damping::DampingMatrices;
use crate::assembly::System;
use crate::error::Error;
use crate::solve::quadratic::{quadratic_eigen_dense, shifted_solve};

/// Largest reduced model the automatic choice solves by the full dense quadratic problem.
pub const FULL_MAX_DOFS: usize = 200;

/// Relative |Δλ| within which the projection with its default basis ([`projection_modes`] plus
/// the static correction vectors) agrees with the full solve on the verification models
/// (tests/complex_solvers.rs): far below the discretisation error of any mesh.
pub const PROJECTION_FREQUENCY_AGREEMENT: f64 = 1e-6;

/// Relative error of ζ within which the default projection agrees with the full solve: 0.1 %
/// of the damping ratio, far below the uncertainty of any damping model.
pub const PROJECTION_ZETA_AGREEMENT: f64 = 1e-3;

/// `|Im λ| / |λ|` below which a root is real (overdamped).
pub const REAL_ROOT_TOLERANCE: f64 = 1e-7;

/// Complex-mode backward error above which a warning says the root is not accurate.
pub const COMPLEX_RESIDUAL_WARNING: f64 = 1e-6;

/// Which damping model the analysis honours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DampingChoice {
    /// Proportional (real modes) when the design has only Rayleigh damping, complex modes
    /// otherwise.
    #[default]
    Auto,
    /// Real modes and Rayleigh ratios; an error when the design has non-proportional sources.
    Proportional,
    /// Complex modes always (Rayleigh damping too).
    Complex,
}

/// How complex modes are computed (`analyze --complex-solver`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ComplexMethod {
    /// The dense full solve up to [`FULL_MAX_DOFS`] reduced DOFs, projection above.
    #[default]
    Auto,
    /// A full solve: dense up to [`FULL_MAX_DOFS`] reduced DOFs, shift-invert Arnoldi above.
    Full,
    /// Undamped modes plus static correction vectors.
    Projection,
    /// The dense quadratic problem on all reduced DOFs, whatever the size.
    Dense,
    /// Shift-invert Arnoldi on the linearised pencil ([`crate::solve::arnoldi`]), whatever the
    /// size.
    Arnoldi,
}

/// Where a mode's damping ratio comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DampingSource {
    /// Proportional damping on a real mode: ζ = α/2ω + βω/2.
    Rayleigh,
    /// A complex eigenvalue.
    Complex,
}

/// Undamped modes in the projection basis for `requested` modes.
pub fn projection_modes(requested: usize) -> usize {
    2 * requested + 4
}

/// The damping fields a Rayleigh-damped real mode gains: decay rate ζω and damped frequency
/// ω√(1 − ζ²)/2π, 0 when |ζ| ≥ 1 (the roots −ζω ± ω√(ζ² − 1) of the mode's characteristic
/// equation are then real: no oscillation, decaying for ζ ≥ 1, growing for ζ ≤ −1 — negative
/// Rayleigh coefficients give such modes far from their anchors, with a warning).
pub fn rayleigh_fields(mode: &mut Mode) {
    let (Some(z), w) = (mode.damping_ratio, mode.angular_frequency) else {
        return;
    };
    mode.decay_rate = Some(z * w);
    mode.damped_frequency_hz = Some(if z.abs() < 1.0 {
        w * (1.0 - z * z).sqrt() / (2.0 * PI)
    } else {
        0.0
    });
    mode.damping_source = Some(DampingSource::Rayleigh);
}

/// Everything the complex-mode pass needs from the real-mode analysis.
pub struct UndampedModes<'a> {
    /// The real modes as reported (rigid ones first), one per column of `vectors`.
    pub modes: &'a [Mode],
    /// Reduced, mass-normalised shapes.
    pub vectors: &'a Mat<f64>,
}

/// A complex mode shape ψ on all nodal DOFs (`6 × nodes`, the layout of the real shapes),
/// normalised so that `ψᴴMψ = 1` and its largest nodal translation component is real and
/// positive: `Re ψ` is then the shape at the instant that component peaks, and the physical
/// motion is `Re(ψ e^{λt})`.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplexShape {
    pub re: Vec<f64>,
    pub im: Vec<f64>,
}

/// The per-node magnitude and phase of a complex shape's translations (`modal.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComplexShapeReport {
    /// How the shape is scaled and rotated.
    pub normalisation: String,
    /// The node and direction ("ux", "uy", "uz") of the largest translation component, whose
    /// phase is 0.
    pub reference_node: usize,
    pub reference_direction: String,
    /// |ψ| of ux, uy, uz per node (node order of the mesh), m·kg^-½.
    pub magnitude: Vec<[f64; 3]>,
    /// arg ψ of ux, uy, uz per node, degrees in (−180, 180]; 0 where the magnitude is zero.
    pub phase_deg: Vec<[f64; 3]>,
}

/// The normalisation every complex shape carries, in words.
pub const COMPLEX_SHAPE_NORMALISATION: &str =
    "ψᴴMψ = 1, largest translation component real and positive";

impl ComplexShape {
    /// Normalises `(re, im)` on all nodal DOFs with its Hermitian modal mass `mass = ψᴴMψ`.
    fn normalised(mut re: Vec<f64>, mut im: Vec<f64>, mass: f64) -> Self {
        let (mut best, mut at) = (0.0, None);
        for i in 0..re.len() {
            if i % crate::element::DOFS_PER_NODE < 3 {
                let a = re[i] * re[i] + im[i] * im[i];
                if a > best {
                    best = a;
                    at = Some(i);
                }
            }
        }
        let rot = at.map_or(c64::new(1.0, 0.0), |i| {
            c64::new(re[i], -im[i]) / best.sqrt()
        });
        let scale = if mass > 0.0 { 1.0 / mass.sqrt() } else { 1.0 };
        for (r, m) in re.iter_mut().zip(im.iter_mut()) {
            let z = c64::new(*r, *m) * rot * scale;
            *r = z.re;
            *m = z.im;
        }
        if let Some(i) = at {
            im[i] = 0.0;
        }
        Self { re, im }
    }

    /// Per-node magnitude and phase of the translations.
    pub fn report(&self) -> ComplexShapeReport {
        let dofs = crate::element::DOFS_PER_NODE;
        let nodes = self.re.len() / dofs;
        let mut magnitude = Vec::with_capacity(nodes);
        let mut phase_deg = Vec::with_capacity(nodes);
        let (mut best, mut reference) = (0.0, (0, 0));
        for n in 0..nodes {
            let mut mag = [0.0; 3];
            let mut ph = [0.0; 3];
            for d in 0..3 {
                let z = c64::new(self.re[n * dofs + d], self.im[n * dofs + d]);
                mag[d] = z.norm();
                ph[d] = if mag[d] > 0.0 {
                    z.im.atan2(z.re).to_degrees()
                } else {
                    0.0
                };
                if mag[d] > best {
                    best = mag[d];
                    reference = (n, d);
                }
            }
            magnitude.push(mag);
            phase_deg.push(ph);
        }
        ComplexShapeReport {
            normalisation: COMPLEX_SHAPE_NORMALISATION.to_string(),
            reference_node: reference.0,
            reference_direction: ["ux", "uy", "uz"][reference.1].to_string(),
            magnitude,
            phase_deg,
        }
    }
}

/// The complex modes replacing the elastic real ones, with their shapes on all nodal DOFs.
pub struct ComplexModes {
    pub modes: Vec<Mode>,
    pub shapes: Vec<Vec<f64>>,
    /// `None` for the rigid modes.
    pub complex_shapes: Vec<Option<ComplexShape>>,
    pub warnings: Vec<String>,
    /// "full" or "projection (N modes + R static correction vectors)".
    pub method: String,
}

/// Dense copy of a sparse matrix.
fn dense(a: &CsMat<f64>) -> Mat<f64> {
    let mut d = Mat::<f64>::zeros(a.rows(), a.cols());
    for (v, (i, j)) in a.iter() {
        d[(i, j)] += *v;
    }
    d
}

fn sp_mul(a: &CsMat<f64>, x: &[f64]) -> Vec<f64> {
    super::sp_mul(a, x)
}

fn column_sum_norm(a: &CsMat<f64>) -> f64 {
    let mut sums = vec![0.0; a.cols()];
    for (v, (_, j)) in a.iter() {
        sums[j] += v.abs();
    }
    sums.into_iter().fold(0.0, f64::max)
}

/// Viscous damping `αM + βK + C_discrete` on the reduced DOFs.
pub fn viscous_damping(
    system: &System,
    rayleigh: Option<RayleighCoefficients>,
    damping: &DampingMatrices,
) -> CsMat<f64> {
    let n = system.k.rows();
    let mut c: CsMat<f64> = CsMat::zero((n, n)).to_csc();
    if let Some(r) = rayleigh {
        if r.alpha != 0.0 {
            c = &c + &system.m.map(|v| r.alpha * v);
        }
        if r.beta != 0.0 {
            c = &c + &system.k.map(|v| r.beta * v);
        }
    }
    if let Some(cd) = &damping.c_discrete {
        c = &c + cd;
    }
    if let Some(cp) = &damping.c_component {
        c = &c + cp;
    }
    c.to_csc()
}

/// The roots of a (full or projected) problem, lifted to the reduced DOFs.
struct Roots {
    values: Vec<c64>,
    /// Reduced DOFs × roots.
    vectors: Mat<c64>,
}

/// Computes the complex modes. `requested` counts the rigid modes among `undamped`.
#[allow(clippy::too_many_arguments)]
pub fn complex_modes(
    system: &System,
    undamped: &UndampedModes<'_>,
    rayleigh: Option<RayleighCoefficients>,
    damping: &DampingMatrices,
    requested: usize,
    method: ComplexMethod,
    basis_modes: Option<usize>,
    target_omega: Option<f64>,
    file: &str,
) -> Result<ComplexModes, Error> {
    let solve_err = |source| Error::Solve {
        file: file.to_string(),
        source,
    };
    let n = system.k.rows();
    let c = viscous_damping(system, rayleigh, damping);
    let kl = damping.k_loss.clone();
    let rigid: Vec<usize> = (0..undamped.modes.len())
        .filter(|&i| undamped.modes[i].kind == ModeKind::Rigid)
        .collect();
    let elastic: Vec<usize> = (0..undamped.modes.len())
        .filter(|&i| undamped.modes[i].kind != ModeKind::Rigid)
        .collect();
    let omega_low = elastic
        .iter()
        .map(|&i| undamped.modes[i].angular_frequency)
        .find(|w| *w > 0.0)
        .unwrap_or(1.0);
    // Below the spectrum, clear of the roots; 0 when K is regular.
    let shift = if rigid.is_empty() {
        0.0
    } else {
        -0.5 * omega_low
    };
    let path = match method {
        ComplexMethod::Dense => ComplexMethod::Dense,
        ComplexMethod::Arnoldi => ComplexMethod::Arnoldi,
        ComplexMethod::Projection => ComplexMethod::Projection,
        ComplexMethod::Full if n <= FULL_MAX_DOFS => ComplexMethod::Dense,
        ComplexMethod::Full => ComplexMethod::Arnoldi,
        ComplexMethod::Auto if n <= FULL_MAX_DOFS => ComplexMethod::Dense,
        ComplexMethod::Auto => ComplexMethod::Projection,
    };
    let wanted = requested.saturating_sub(rigid.len());
    let (roots, method_name) = if path == ComplexMethod::Arnoldi {
        // Shifts at the undamped frequencies of the wanted elastic modes and two more (damping
        // may reorder neighbouring roots in |λ|); nearest the target of an `--around-hz` search.
        let mut targets: Vec<f64> = elastic
            .iter()
            .map(|&i| undamped.modes[i].angular_frequency)
            .filter(|w| *w > 0.0)
            .collect();
        if let Some(t) = target_omega {
            targets.sort_by(|a, b| (a - t).abs().total_cmp(&(b - t).abs()));
        }
        targets.truncate(wanted + 2);
        let found = crate::solve::arnoldi::quadratic_eigen_arnoldi(
            &system.m,
            &c,
            &system.k,
            kl.as_ref(),
            &targets,
        )
        .map_err(solve_err)?;
        let shifts = found.shifts.len();
        let largest = found.shifts.iter().map(|r| r.basis).max().unwrap_or(0);
        (
            Roots {
                values: found.roots.values,
                vectors: found.roots.vectors,
            },
            format!(
                "full (shift-invert Arnoldi: {shifts} shift{} on the imaginary axis, one sparse LU each, largest basis {largest})",
                if shifts == 1 { "" } else { "s" }
            ),
        )
    } else if path == ComplexMethod::Dense {
        let m = dense(&system.m);
        let cd = dense(&c);
        let kd = dense(&system.k);
        let kld = kl.as_ref().map(dense);
        let kc = Mat::<c64>::from_fn(n, n, |i, j| {
            c64::new(kd[(i, j)], kld.as_ref().map_or(0.0, |a| a[(i, j)]))
        });
        let q = quadratic_eigen_dense(&m, &cd, &kc, shift).map_err(solve_err)?;
        (
            Roots {
                values: q.values,
                vectors: q.vectors,
            },
            "full".to_string(),
        )
    } else {
        let keep = basis_modes
            .unwrap_or(usize::MAX)
            .min(undamped.modes.len())
            .max(1);
        let phi = undamped.vectors.subcols(0, keep).to_owned();
        let (v, residual_count) =
            projection_basis(system, &phi, &c, damping, omega_low, &rigid).map_err(solve_err)?;
        let nb = v.ncols();
        let project = |a: &CsMat<f64>| {
            let mut r = Mat::<f64>::zeros(nb, nb);
            let av: Vec<Vec<f64>> = (0..nb).map(|j| sp_mul(a, v.col_as_slice(j))).collect();
            for i in 0..nb {
                for (j, avj) in av.iter().enumerate() {
                    r[(i, j)] = dot(v.col_as_slice(i), avj);
                }
            }
            r
        };
        let mr = project(&system.m);
        let cr = project(&c);
        let kr = project(&system.k);
        let klr = kl.as_ref().map(project);
        let kc = Mat::<c64>::from_fn(nb, nb, |i, j| {
            c64::new(kr[(i, j)], klr.as_ref().map_or(0.0, |a| a[(i, j)]))
        });
        let q = quadratic_eigen_dense(&mr, &cr, &kc, shift).map_err(solve_err)?;
        let mut vectors = Mat::<c64>::zeros(n, q.values.len());
        for col in 0..q.values.len() {
            for b in 0..nb {
                let y = q.vectors[(b, col)];
                if y != c64::new(0.0, 0.0) {
                    for r in 0..n {
                        vectors[(r, col)] += y * v[(r, b)];
                    }
                }
            }
        }
        (
            Roots {
                values: q.values,
                vectors,
            },
            format!(
                "projection ({keep} undamped modes + {residual_count} static correction vectors)"
            ),
        )
    };

    // Classify: discard mirrors/conjugates and the rigid modes' own roots.
    let mphi_rigid: Vec<Vec<f64>> = rigid
        .iter()
        .map(|&i| sp_mul(&system.m, undamped.vectors.col_as_slice(i)))
        .collect();
    let m_norm = column_sum_norm(&system.m);
    let c_norm = column_sum_norm(&c);
    let k_norm = column_sum_norm(&system.k) + kl.as_ref().map_or(0.0, column_sum_norm);
    struct Root {
        lambda: c64,
        psi: Vec<c64>,
        overdamped: bool,
    }
    let mut kept: Vec<Root> = Vec::new();
    for (col, &lambda) in roots.values.iter().enumerate() {
        let abs = lambda.norm();
        if !abs.is_finite() {
            continue;
        }
        if lambda.im < -REAL_ROOT_TOLERANCE * abs {
            continue;
        }
        let psi: Vec<c64> = (0..n).map(|r| roots.vectors[(r, col)]).collect();
        let re: Vec<f64> = psi.iter().map(|z| z.re).collect();
        let im: Vec<f64> = psi.iter().map(|z| z.im).collect();
        let (mre, mim) = (sp_mul(&system.m, &re), sp_mul(&system.m, &im));
        let mass = dot(&re, &mre) + dot(&im, &mim);
        if mass <= 0.0 {
            continue;
        }
        let rigid_content: f64 = mphi_rigid
            .iter()
            .map(|mr| dot(mr, &re).powi(2) + dot(mr, &im).powi(2))
            .sum::<f64>()
            / mass;
        if rigid_content > 0.5 {
            continue;
        }
        kept.push(Root {
            lambda,
            psi,
            overdamped: lambda.im.abs() <= REAL_ROOT_TOLERANCE * abs,
        });
    }
    // Lowest |λ| first, or nearest the target frequency of an `--around-hz` search.
    let distance = |r: &Root| match target_omega {
        Some(w) => (r.lambda.norm() - w).abs(),
        None => r.lambda.norm(),
    };
    kept.sort_by(|a, b| {
        distance(a)
            .total_cmp(&distance(b))
            .then(a.lambda.im.total_cmp(&b.lambda.im))
    });
    let mut chosen: Vec<Root> = Vec::new();
    let mut oscillating = 0;
    for r in kept {
        if oscillating == wanted {
            break;
        }
        if !r.overdamped {
            oscillating += 1;
        }
        chosen.push(r);
    }
    chosen.sort_by(|a, b| {
        a.lambda
            .norm()
            .total_cmp(&b.lambda.norm())
            .then(a.lambda.im.total_cmp(&b.lambda.im))
    });
    let mut warnings = Vec::new();
    if oscillating < wanted {
        warnings.push(format!(
            "{wanted} oscillating complex modes were asked for but the {method_name} solve gave {oscillating}"
        ));
    }

    // Modes: the rigid ones as they were, then the complex roots.
    let mut modes: Vec<Mode> = rigid.iter().map(|&i| undamped.modes[i].clone()).collect();
    let mut shapes: Vec<Vec<f64>> = rigid
        .iter()
        .map(|&i| system.reduction.expand(undamped.vectors.col_as_slice(i)))
        .collect();
    let mut complex_shapes: Vec<Option<ComplexShape>> = vec![None; shapes.len()];
    let mphi: Vec<Vec<f64>> = elastic
        .iter()
        .map(|&i| sp_mul(&system.m, undamped.vectors.col_as_slice(i)))
        .collect();
    for root in &chosen {
        let (lambda, psi) = (root.lambda, &root.psi);
        let re: Vec<f64> = psi.iter().map(|z| z.re).collect();
        let im: Vec<f64> = psi.iter().map(|z| z.im).collect();
        // Pair with the undamped mode of largest |φᵀMψ|.
        let pair = elastic
            .iter()
            .zip(&mphi)
            .map(|(&i, mp)| (i, dot(mp, &re).powi(2) + dot(mp, &im).powi(2)))
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
            .map(|(i, _)| i);
        let Some(pair) = pair else {
            continue;
        };
        let template = &undamped.modes[pair];
        let phi = undamped.vectors.col_as_slice(pair);
        let w2 = dot(phi, &sp_mul(&system.k, phi));
        let w = w2.max(0.0).sqrt();
        let mse = if w > 0.0 {
            let hyst = kl
                .as_ref()
                .map_or(0.0, |a| dot(phi, &sp_mul(a, phi)) / (2.0 * w2));
            Some(hyst + dot(phi, &sp_mul(&c, phi)) / (2.0 * w))
        } else {
            None
        };
        // Backward error of (λ, ψ) in the full reduced model.
        let (kre, kim) = (sp_mul(&system.k, &re), sp_mul(&system.k, &im));
        let (cre, cim) = (sp_mul(&c, &re), sp_mul(&c, &im));
        let (mre, mim) = (sp_mul(&system.m, &re), sp_mul(&system.m, &im));
        let (lre, lim) = match &kl {
            Some(a) => (sp_mul(a, &re), sp_mul(a, &im)),
            None => (vec![0.0; n], vec![0.0; n]),
        };
        let hermitian_mass = dot(&re, &mre) + dot(&im, &mim);
        let l2 = lambda * lambda;
        let mut res = 0.0;
        for r in 0..n {
            let mpsi = c64::new(mre[r], mim[r]);
            let cpsi = c64::new(cre[r], cim[r]);
            // (K + iK_η)ψ = Kψ + iK_ηψ
            let kpsi = c64::new(kre[r] - lim[r], kim[r] + lre[r]);
            res += (l2 * mpsi + lambda * cpsi + kpsi).norm_sqr();
        }
        let psi_norm = psi.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let abs = lambda.norm();
        let denom = (abs * abs * m_norm + abs * c_norm + k_norm) * psi_norm;
        let complex_residual = if denom > 0.0 { res.sqrt() / denom } else { 0.0 };
        // Best real approximation of the shape, mass-normalised, largest entry positive.
        let mut psi_m = c64::new(0.0, 0.0);
        for r in 0..n {
            psi_m += psi[r] * c64::new(mre[r], mim[r]);
        }
        let theta = 0.5 * psi_m.im.atan2(psi_m.re);
        let rot = c64::new(theta.cos(), -theta.sin());
        let mut real: Vec<f64> = psi.iter().map(|z| (*z * rot).re).collect();
        let mr = sp_mul(&system.m, &real);
        let mass = dot(&real, &mr);
        let (imax, _) =
            real.iter().enumerate().fold(
                (0, 0.0),
                |b, (i, v)| if v.abs() > b.1 { (i, v.abs()) } else { b },
            );
        let scale = if mass > 0.0 {
            real[imax].signum() / mass.sqrt()
        } else {
            1.0
        };
        real.iter_mut().for_each(|v| *v *= scale);

        let mut mode = template.clone();
        mode.frequency_hz = abs / (2.0 * PI);
        mode.angular_frequency = abs;
        mode.eigenvalue = abs * abs;
        mode.decay_rate = Some(-lambda.re);
        mode.damping_source = Some(DampingSource::Complex);
        mode.mse_damping_ratio = mse;
        mode.complex_eigenvalue = Some([lambda.re, if root.overdamped { 0.0 } else { lambda.im }]);
        mode.complex_residual = Some(complex_residual);
        if root.overdamped {
            mode.kind = ModeKind::Overdamped;
            mode.damping_ratio = None;
            mode.damped_frequency_hz = Some(0.0);
        } else {
            mode.damping_ratio = Some(-lambda.re / abs);
            mode.damped_frequency_hz = Some(lambda.im / (2.0 * PI));
        }
        if complex_residual > COMPLEX_RESIDUAL_WARNING {
            warnings.push(format!(
                "complex mode at {:.6e} Hz has a backward error of {complex_residual:.2e} in the full model ({method_name}): enlarge the basis or use the full solve",
                mode.frequency_hz
            ));
        }
        let shape = ComplexShape::normalised(
            system.reduction.expand(&re),
            system.reduction.expand(&im),
            hermitian_mass,
        );
        mode.complex_shape = Some(shape.report());
        modes.push(mode);
        shapes.push(system.reduction.expand(&real));
        complex_shapes.push(Some(shape));
    }
    // Ascending ω² (the rigid modes' computed ω², the roots' |λ|²), as the real modes are: a
    // root whose |λ| is at round-off level may sort among the rigid modes
    // (checks::unresolved_warnings says so). The sort is stable, so the rigid modes keep
    // their order.
    let mut entries: Vec<_> = modes.into_iter().zip(shapes).zip(complex_shapes).collect();
    entries.sort_by(|a, b| a.0 .0.eigenvalue.total_cmp(&b.0 .0.eigenvalue));
    let ((mut modes, shapes), complex_shapes): ((Vec<Mode>, Vec<Vec<f64>>), Vec<_>) =
        entries.into_iter().unzip();
    // Consecutive numbers in ascending |λ|; an `--around-hz` search starts from the global
    // number of the lowest undamped mode the kept roots pair with.
    let first = match target_omega {
        Some(_) => modes.iter().map(|m| m.mode).min().unwrap_or(1),
        None => 1,
    };
    for (i, m) in modes.iter_mut().enumerate() {
        m.mode = first + i;
    }
    Ok(ComplexModes {
        modes,
        shapes,
        complex_shapes,
        warnings,
        method: method_name,
    })
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The projection basis: the retained modes `phi` and the M-orthonormalised static correction
/// vectors; returns the basis and the number of correction vectors kept.
fn projection_basis(
    system: &System,
    phi: &Mat<f64>,
    c: &CsMat<f64>,
    damping: &DampingMatrices,
    omega_low: f64,
    rigid: &[usize],
) -> Result<(Mat<f64>, usize), crate::solve::SolveError> {
    let n = phi.nrows();
    let modes = phi.ncols();
    // Force patterns the retained modes cannot represent.
    let mut forces: Vec<Vec<f64>> = damping.dampers.iter().map(|d| d.pattern.clone()).collect();
    // Damping forces of the retained modes: hysteretic K_ηφᵢ and the bodies' C_pφᵢ.
    for a in [&damping.k_loss, &damping.c_component]
        .into_iter()
        .flatten()
    {
        for j in 0..modes {
            if !rigid.contains(&j) {
                forces.push(sp_mul(a, phi.col_as_slice(j)));
            }
        }
    }
    let _ = c;
    let mphi: Vec<Vec<f64>> = (0..modes)
        .map(|j| sp_mul(&system.m, phi.col_as_slice(j)))
        .collect();
    // f ← f − MΦ(Φᵀf): Φ is M-orthonormal, so this removes the modes' share of the load.
    for f in &mut forces {
        for (j, mp) in mphi.iter().enumerate() {
            let a = dot(phi.col_as_slice(j), f);
            if a != 0.0 {
                for (fr, m) in f.iter_mut().zip(mp) {
                    *fr -= a * m;
                }
            }
        }
    }
    let sigma = if rigid.is_empty() {
        0.0
    } else {
        -0.25 * omega_low * omega_low
    };
    let mut basis: Vec<Vec<f64>> = (0..modes).map(|j| phi.col_as_slice(j).to_vec()).collect();
    // M times each basis vector, kept beside it for the M-inner products.
    let mut m_basis: Vec<Vec<f64>> = mphi;
    let mut added = 0;
    if !forces.is_empty() {
        let rhs = Mat::<f64>::from_fn(n, forces.len(), |i, j| forces[j][i]);
        let x = shifted_solve(&system.k, &system.m, sigma, &rhs)?;
        for j in 0..x.ncols() {
            let mut v: Vec<f64> = x.col_as_slice(j).to_vec();
            let norm0 = dot(&v, &sp_mul(&system.m, &v)).max(0.0).sqrt();
            if norm0 == 0.0 {
                continue;
            }
            // Classical Gram–Schmidt in the M-inner product, twice ("twice is enough").
            for _ in 0..2 {
                for (b, mb) in basis.iter().zip(&m_basis) {
                    let a = dot(mb, &v);
                    for (vr, br) in v.iter_mut().zip(b) {
                        *vr -= a * br;
                    }
                }
            }
            let mv = sp_mul(&system.m, &v);
            let norm = dot(&v, &mv).max(0.0).sqrt();
            if norm > 1e-8 * norm0 {
                v.iter_mut().for_each(|x| *x /= norm);
                basis.push(v);
                m_basis.push(mv.into_iter().map(|x| x / norm).collect());
                added += 1;
            }
        }
    }
    let v = Mat::<f64>::from_fn(n, basis.len(), |i, j| basis[j][i]);
    Ok((v, added))
}
