//! Generalized symmetric eigen solvers for `K φ = λ M φ`, `λ = ω²` (rad²/s²).
//!
//! K and M are the *reduced* (constrained) stiffness and mass matrices: symmetric, K positive
//! semi-definite (singular for free structures and mechanisms), M positive semi-definite
//! (massless drilling or rotational DOFs are allowed). Both solvers use a shift `σ < 0` and work
//! with the factor of `K − σM`, which is positive definite whenever no DOF is both massless and
//! unrestrained; rigid-body and mechanism modes then come out with `λ ≈ 0` instead of breaking
//! the factorization.
//!
//! - [`dense`]: shift-invert reduction `C = L⁻¹ M L⁻ᵀ` with the dense Cholesky `K − σM = L Lᵀ`
//!   and faer's symmetric eigen decomposition; `λ = σ + 1/μ`. Reducing with the factor of the
//!   stiffness side, not of M, keeps the low modes accurate (faer-notes).
//! - [`sparse`]: shift-invert Lanczos on a sparse factorization of `K − σM`, with a Sturm
//!   count that confirms no mode below the highest returned one was skipped.
//!
//! Both solvers share one default shift `σ = −10⁻¹⁰ ‖K‖_F/‖M‖_F` ([`default_shift`]) — the dense
//! one factors K unshifted whenever it is positive definite and otherwise uses its own,
//! larger shift ([`dense::dense_shift`]) — and one residual definition,
//! `‖Kφ − λMφ‖ / max(‖Kφ‖, |λ|‖Mφ‖, λ₀‖Mφ‖)` with `λ₀ = √ε ‖K‖_F/‖M‖_F`
//! ([`residuals`], [`residual_denominator`]), measured on the original matrices. Every solver
//! returns mass-normalised eigenvectors (`φᵀ M φ = 1`) in ascending order of `λ`.
//!
//! [`buckling`] solves the linear buckling pencil `(K + λ K_σ) φ = 0` with the same
//! factorizations; [`linear`] solves the static equilibrium `K q = f` on the same sparse factorization.
//!
//! This is the only module that touches faer.

pub mod arnoldi;
pub mod buckling;
pub mod dense;
pub mod fixed_pattern;
pub mod linear;
pub mod quadratic;
pub mod sparse;

use faer::Mat;
use serde::Serialize;

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct EigenOptions {
    /// Number of eigenpairs wanted (the lowest ones, or the ones nearest `shift`).
    pub modes: usize,
    /// Shift `σ` in rad²/s². `None` picks a small negative shift from the matrices' scale, so the
    /// lowest modes (rigid ones included) are found.
    pub shift: Option<f64>,
    /// Relative residual ([`residuals`]) that every returned pair must meet.
    pub tolerance: f64,
}

impl Default for EigenOptions {
    fn default() -> Self {
        Self {
            modes: 6,
            shift: None,
            tolerance: 1e-8,
        }
    }
}

/// Outcome of the Sturm-sequence check of the sparse solver.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum SturmCheck {
    /// The inertia of `K − λ̂M` just above the highest returned eigenvalue counts exactly the
    /// eigenvalues returned below it (for shift `σ`-based lowest-mode searches).
    Passed,
    /// The count disagrees: some mode was skipped or duplicated.
    Failed,
    /// Not performed (dense solver: it computes the full spectrum, nothing can be skipped).
    NotApplicable,
}

/// Eigenpairs of `K φ = λ M φ`.
#[derive(Debug, Clone)]
pub struct EigenSolution {
    /// `λ = ω²` in rad²/s², ascending.
    pub eigenvalues: Vec<f64>,
    /// `n × modes`, column `i` belongs to `eigenvalues[i]`, `φᵀ M φ = 1`.
    pub eigenvectors: Mat<f64>,
    /// Relative residual of each pair, measured on K and M ([`residuals`]).
    pub residuals: Vec<f64>,
    /// The shift `σ` actually used (rad²/s²).
    pub shift: f64,
    /// Sturm count result.
    pub sturm_check: SturmCheck,
}

/// Why the eigen solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error("K − σM is not positive definite at σ = {shift:e}: some degree of freedom has neither stiffness nor mass (an unsupported massless DOF or mechanism)")]
    NotPositiveDefinite { shift: f64 },
    #[error("the model has no free degrees of freedom")]
    Empty,
    #[error("{requested} modes requested but the model has only {available} degrees of freedom with mass")]
    TooManyModes { requested: usize, available: usize },
    #[error("the eigen solver did not converge: {0}")]
    NotConverged(String),
    #[error("matrices contain NaN or infinite entries")]
    NonFinite,
    #[error("invalid input: {0}")]
    InvalidInput(String),
    #[error("the sparse factorization and Krylov basis need about {}, but only {} of memory is available: use fewer elements", crate::memory::format_bytes(*needed_bytes), crate::memory::format_bytes(*available_bytes))]
    OutOfMemory {
        needed_bytes: u64,
        available_bytes: u64,
    },
}

use faer::sparse::SparseColMatRef;
use faer::MatRef;

/// Relative size of the default shift, shared by both solvers:
/// `σ = −DEFAULT_SHIFT_FRACTION · ‖K‖_F/‖M‖_F` ([`default_shift`]).
///
/// The Frobenius ratio is of the order of the largest eigenvalue, so `σ` sits far below the
/// elastic spectrum of any realistic mesh: the wanted `θ = 1/(λ − σ)` of the sparse Lanczos do
/// not cluster, and `K − σM` stays numerically definite on the rigid-body null space of a
/// singular `K`. Accuracy: with rigid modes present the dense reduction's absolute error
/// `ε‖C‖ = ε/|σ|` costs an elastic mode a relative `ε λ/|σ| ≈ 2·10⁻⁶ λ/(‖K‖_F/‖M‖_F)`, far below
/// 10⁻⁸ for the low modes of any model of more than a few elements; the sparse path locks the
/// rigid modes instead.
pub const DEFAULT_SHIFT_FRACTION: f64 = 1e-10;

/// `‖K‖_F / ‖M‖_F` over the stored entries: a scale of the upper spectrum (rad²/s²), shared by
/// the default shift and the residual definition. `None` when either matrix is zero.
pub fn spectrum_scale(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
) -> Option<f64> {
    let frob = |a: SparseColMatRef<'_, usize, f64>| a.val().iter().map(|v| v * v).sum::<f64>();
    let (kk, mm) = (frob(k), frob(m));
    let scale = (kk / mm).sqrt();
    (kk > 0.0 && mm > 0.0 && scale.is_finite()).then_some(scale)
}

/// The default negative shift for a lowest-modes search, `−DEFAULT_SHIFT_FRACTION ·
/// ‖K‖_F/‖M‖_F`.
pub fn default_shift(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
) -> Result<f64, SolveError> {
    let scale = spectrum_scale(k, m).ok_or(SolveError::TooManyModes {
        requested: 1,
        available: 0,
    })?;
    Ok(-DEFAULT_SHIFT_FRACTION * scale)
}

/// The eigenvalue below which a mode counts as rigid in the residual denominator:
/// `λ₀ = √ε · ‖K‖_F/‖M‖_F`, the smallest eigenvalue double precision resolves next to the top
/// of the spectrum.
pub fn rigid_scale(spectrum_scale: f64) -> f64 {
    f64::EPSILON.sqrt() * spectrum_scale
}

/// Denominator of the relative residual, the one definition both solvers use:
/// `max(‖Kφ‖, |λ|‖Mφ‖, λ₀‖Mφ‖)` with `λ₀` from [`rigid_scale`]. The last term measures a
/// rigid-body mode (`Kφ ≈ 0`, `λ ≈ 0`) against the smallest resolvable eigenvalue instead of
/// dividing round-off by round-off.
pub fn residual_denominator(kphi_norm: f64, mphi_norm: f64, lambda: f64, rigid_scale: f64) -> f64 {
    kphi_norm
        .max(lambda.abs() * mphi_norm)
        .max(rigid_scale * mphi_norm)
        .max(f64::MIN_POSITIVE)
}

/// Diagonal of a square CSC matrix.
pub fn diagonal(a: SparseColMatRef<'_, usize, f64>) -> Vec<f64> {
    let sym = a.symbolic();
    let (ptr, idx, val) = (sym.col_ptr(), sym.row_idx(), a.val());
    let mut d = vec![0.0; a.ncols()];
    for (j, dj) in d.iter_mut().enumerate() {
        for p in ptr[j]..ptr[j + 1] {
            if idx[p] == j {
                *dj += val[p];
            }
        }
    }
    d
}

/// `y = A x` for a CSC matrix.
pub fn spmv(a: SparseColMatRef<'_, usize, f64>, x: &[f64]) -> Vec<f64> {
    let sym = a.symbolic();
    let (ptr, idx, val) = (sym.col_ptr(), sym.row_idx(), a.val());
    let mut y = vec![0.0; a.nrows()];
    for (j, &xj) in x.iter().enumerate().take(a.ncols()) {
        if xj != 0.0 {
            for p in ptr[j]..ptr[j + 1] {
                y[idx[p]] += val[p] * xj;
            }
        }
    }
    y
}

/// True when every stored entry is finite.
pub fn finite_entries(a: SparseColMatRef<'_, usize, f64>) -> bool {
    a.val().iter().all(|v| v.is_finite())
}

/// Relative residual `‖Kφ − λMφ‖ / max(‖Kφ‖, |λ|‖Mφ‖, λ₀‖Mφ‖)` of each pair
/// ([`residual_denominator`]; the sparse solver's acceptance test uses the same quotient).
///
/// In models whose parts differ in stiffness by many orders (stiff links, a film wing) this
/// ratio cannot fall below about ε λ_max/λ even for the exact eigenvector rounded to double:
/// see [`backward_errors`] for the scale-aware measure.
pub fn residuals(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    eigenvalues: &[f64],
    vectors: MatRef<'_, f64>,
) -> Vec<f64> {
    let lambda0 = rigid_scale(spectrum_scale(k, m).unwrap_or(0.0));
    pair_norms(k, m, eigenvalues, vectors)
        .into_iter()
        .zip(eigenvalues)
        .map(|(p, &lambda)| p.residual / residual_denominator(p.kphi, p.mphi, lambda, lambda0))
        .collect()
}

/// Normwise backward error `η = ‖Kφ − λMφ‖₂ / ((‖K‖₁ + |λ| ‖M‖₁) ‖φ‖₂)` of each pair
/// (Higham & Higham, *Structured backward error and condition of generalized eigenvalue
/// problems*, SIAM J. Matrix Anal. Appl. 20, 1998): the smallest relative perturbation of K and M
/// for which the computed pair is exact. A backward-stable solver reaches a small multiple of
/// the unit round-off whatever the conditioning of the model.
pub fn backward_errors(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    eigenvalues: &[f64],
    vectors: MatRef<'_, f64>,
) -> Vec<f64> {
    pair_norms(k, m, eigenvalues, vectors)
        .into_iter()
        .map(|p| {
            let denom = p.scale * p.phi;
            if denom > 0.0 {
                p.residual / denom
            } else {
                0.0
            }
        })
        .collect()
}

/// Euclidean norms of one eigenpair's residual and its parts.
struct PairNorms {
    /// ‖Kφ − λMφ‖
    residual: f64,
    /// ‖Kφ‖
    kphi: f64,
    /// ‖Mφ‖
    mphi: f64,
    /// ‖φ‖
    phi: f64,
    /// ‖K‖₁ + |λ| ‖M‖₁
    scale: f64,
}

fn pair_norms(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    eigenvalues: &[f64],
    vectors: MatRef<'_, f64>,
) -> Vec<PairNorms> {
    let k_norm = column_sum_norm(k);
    let m_norm = column_sum_norm(m);
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    (0..vectors.ncols())
        .map(|c| {
            let phi: Vec<f64> = (0..vectors.nrows()).map(|r| vectors[(r, c)]).collect();
            let kphi = spmv(k, &phi);
            let mphi = spmv(m, &phi);
            let lambda = eigenvalues[c];
            let residual = kphi
                .iter()
                .zip(&mphi)
                .map(|(a, b)| (a - lambda * b).powi(2))
                .sum::<f64>()
                .sqrt();
            PairNorms {
                residual,
                kphi: norm(&kphi),
                mphi: norm(&mphi),
                phi: norm(&phi),
                scale: k_norm + lambda.abs() * m_norm,
            }
        })
        .collect()
}

/// Largest absolute column sum (the 1-norm).
fn column_sum_norm(a: SparseColMatRef<'_, usize, f64>) -> f64 {
    let ptr = a.symbolic().col_ptr();
    let val = a.val();
    (0..a.ncols())
        .map(|j| val[ptr[j]..ptr[j + 1]].iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Makes each column's largest-magnitude entry positive, so shapes are reproducible.
pub fn normalize_sign(vectors: &mut faer::Mat<f64>) {
    for c in 0..vectors.ncols() {
        let col = vectors.col_as_slice_mut(c);
        let mut best = 0.0f64;
        let mut sign = 1.0;
        for &v in col.iter() {
            // Ties go to the first index: deterministic.
            if v.abs() > best * (1.0 + 1e-9) {
                best = v.abs();
                sign = v.signum();
            }
        }
        if sign < 0.0 {
            for v in col.iter_mut() {
                *v = -*v;
            }
        }
    }
}

/// Which eigen solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolverChoice {
    /// Dense up to [`DENSE_MAX_DOFS`] reduced DOFs, sparse above.
    #[default]
    Auto,
    Dense,
    Sparse,
}

/// Largest model the automatic choice solves densely. Measured crossover (`SPARSE_BENCH_CROSSOVER`
/// in `benches/sparse_eigen.rs`, FV16 plate, 10 modes, best of three, 2-core machine): dense /
/// sparse time 0.76 at 72 DOF, 0.97 at 180, 2.9 at 252, 9.9 at 660, 79 at 1,632. Below about
/// 200 DOFs the two cost the same (well under 10 ms); above, the sparse path wins and also
/// confirms the mode count by a Sturm check.
pub const DENSE_MAX_DOFS: usize = 200;

impl std::fmt::Display for SolverChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SolverChoice::Auto => "auto",
            SolverChoice::Dense => "dense",
            SolverChoice::Sparse => "sparse",
        })
    }
}

/// A sprs CSC matrix seen as a faer sparse matrix, without copying.
pub fn as_faer(a: &sprs::CsMat<f64>) -> Result<SparseColMatRef<'_, usize, f64>, SolveError> {
    assert!(a.is_csc(), "flapmodal keeps its matrices in CSC form");
    let symbolic = faer::sparse::SymbolicSparseColMatRef::new_checked(
        a.rows(),
        a.cols(),
        a.indptr().into_raw_storage(),
        None,
        a.indices(),
    );
    Ok(SparseColMatRef::new(symbolic, a.data()))
}

/// Solves with the chosen solver; returns the solution and the solver that ran.
pub fn solve(
    k: &sprs::CsMat<f64>,
    m: &sprs::CsMat<f64>,
    choice: SolverChoice,
    options: &EigenOptions,
) -> Result<(EigenSolution, SolverChoice), SolveError> {
    let (kf, mf) = (as_faer(k)?, as_faer(m)?);
    let chosen = match choice {
        SolverChoice::Auto if k.rows() <= DENSE_MAX_DOFS => SolverChoice::Dense,
        SolverChoice::Auto => SolverChoice::Sparse,
        c => c,
    };
    match chosen {
        SolverChoice::Dense => Ok((dense::solve_dense(kf, mf, options)?, chosen)),
        _ => match sparse::solve_sparse(kf, mf, options) {
            Ok(solution) => Ok((solution, chosen)),
            // The automatic choice falls back to the dense reduction where that is affordable:
            // it factors a positive definite K unshifted, which resolves the low modes of
            // models the sparse path's negative shift cannot (parts 10¹² times stiffer than
            // the rest). A forced `--solver sparse` reports the failure instead.
            Err(SolveError::NotConverged(_))
                if choice == SolverChoice::Auto && k.rows() <= DENSE_FALLBACK_MAX_DOFS =>
            {
                Ok((dense::solve_dense(kf, mf, options)?, SolverChoice::Dense))
            }
            Err(e) => Err(e),
        },
    }
}

/// Largest model the automatic choice hands to the dense solver when the sparse one does not
/// converge (O(n³): a few seconds at this size).
pub const DENSE_FALLBACK_MAX_DOFS: usize = 2500;
