//! Sparse shift-invert block Lanczos for `K φ = λ M φ` on large models.
//!
//! Model: `K`, `M` symmetric positive semi-definite (reduced, both triangles stored), `K`
//! possibly singular (free structures, mechanisms: their `λ ≈ 0` modes are returned), `M`
//! possibly singular (massless DOFs: `λ = ∞`, never returned). Spectral transformation
//! (Ericsson & Ruhe, Math. Comp. 35, 1980; Grimes, Lewis & Simon, SIAM J. Matrix Anal. Appl. 15,
//! 1994): `OP = (K − σM)⁻¹ M` has eigenvalues `θ = 1/(λ − σ)`, largest for `λ` nearest `σ`,
//! and is self-adjoint in the M-inner product.
//!
//! Steps:
//! 1. One symbolic analysis (AMD ordering, supernodes) of the union pattern of `K` and `M`
//!    serves every numeric factorization. No dense `n × n` matrix is formed, except for tiny
//!    models with fewer DOFs carrying mass than a Krylov basis needs (≤ 2000 DOFs).
//! 2. `K − σM = LLᵀ`. Default `σ = −10⁻¹⁰ ‖K‖_F/‖M‖_F` ([`super::default_shift`], shared with
//!    the dense path): below the elastic spectrum of realistic meshes, so no clustering of the
//!    wanted `θ`, yet `K − σM` stays numerically definite for singular `K`. A pivot that
//!    fails, or keeps only round-off of its diagonal, grows `|σ|` 1000× (three times) before
//!    [`SolveError::NotPositiveDefinite`] (a direction with neither stiffness nor mass). A user
//!    `σ` inside the spectrum: intranodal Bunch–Kaufman `LBLᵀ`; `σ` on an eigenvalue is moved
//!    off it by 10⁻⁶ relative.
//! 3. Block Lanczos with thick restart on `OP` ([`lanczos`]): M-orthogonal basis, full
//!    re-orthogonalisation as matrix products, multi-vector solves, locking of converged pairs
//!    (rigid modes at a tiny `σ` would otherwise cap the others' accuracy at `ε λ/|σ|`).
//! 4. The converged Ritz vectors get one more `OP` application (purification: no component in
//!    the null space of `M`) and a Rayleigh–Ritz step on `(K, M)`: `φᵀ M φ = I`, `λ` is a
//!    Rayleigh quotient of the original matrices.
//! 5. Every returned pair meets `‖Kφ − λMφ‖ / max(‖Kφ‖, |λ|‖Mφ‖, λ₀‖Mφ‖) ≤ tolerance`, with
//!    `λ₀ = √ε ‖K‖_F/‖M‖_F` (the shared definition, [`super::residuals`]: rigid modes, `Kφ ≈ 0`,
//!    are measured against the smallest eigenvalue double precision resolves), or sits within 4× of that quotient's rounding
//!    floor `64 ε ‖|K||φ| + |λ||M||φ|‖ / (same)` — an ill-conditioned pencil can make the
//!    tolerance unreachable; the residuals returned say so. Otherwise the Lanczos tolerance is
//!    tightened 100× and the iteration continues.
//! 6. Sturm check: with `K − λ̂M = P L D Lᵀ Pᵀ`, the number of negative pivots is the number of
//!    eigenvalues below `λ̂` (Sylvester; Bathe, *Finite Element Procedures*, 2nd ed., §11.4.3);
//!    massless DOFs stay on the positive side. Fences `λ̂` sit in the first clear gap above the
//!    highest and below the lowest returned eigenvalue (the lower one is `σ` itself when
//!    `K − σM` is definite), placed from Ritz values converged to 10⁻⁴ (a cluster at the edge
//!    is found before the tight iteration); the count must equal the converged eigenvalues
//!    between the fences. The count factorization runs after the Krylov basis and the factor
//!    of `K − σM` are freed: one factor in memory at a time (or, opt-in, beside the final
//!    iteration: [`SparseSolverSettings::overlap_sturm`]). A count above it (a skipped mode)
//!    repeats the solve with a larger block; a cluster running past the converged pairs
//!    converges more pairs first.
//!
//! Here: the driver (settings, shift, restarts, the acceptance loop). Submodules: [`pencil`]
//! (union pattern, symbolic analysis, factorizations, products), [`lanczos`] (step 3), [`ritz`]
//! (steps 4–5 and the dense reduction of tiny models), [`sturm`] (step 6), [`kronecker`]
//! (pencils with a closed-form spectrum for tests and benchmarks).

pub mod kronecker;
mod lanczos;
pub(crate) mod pencil;
mod ritz;
mod sturm;

use super::{EigenOptions, EigenSolution, SolveError, SturmCheck};
use faer::reborrow::*;
use faer::sparse::SparseColMatRef;
use faer::{Mat, MatMut, MatRef, Par};
use lanczos::{BlockLanczos, ShiftInvertOperator, Target};
use pencil::{sym_matmul, Factor, Pencil, SolveWorkspace};
/// The pencil and its factorizations, shared with the static solver ([`super::linear`]).
pub(crate) use pencil::{
    sym_matmul as pencil_matmul, Factor as PencilFactor, Pencil as SparsePencil,
    SolveWorkspace as PencilWorkspace,
};
use ritz::{
    assemble_solution, at_rounding_floor, dense_candidates, rayleigh_ritz, select_modes, Candidates,
};
use std::cell::RefCell;
use std::time::{Duration, Instant};
pub use sturm::eigenvalues_below;
use sturm::{judge_sturm, place_fences, sturm_counts, SturmOutcome};

pub use lanczos::LanczosStats;

/// Converged pairs beyond those requested: they place the Sturm fence in a gap.
const EXTRA_PAIRS: usize = 2;
/// Relative gap between neighbouring eigenvalues that a Sturm fence may sit in.
const FENCE_GAP: f64 = 1e-6;
/// Lanczos tolerance at which the eigenvalue estimates are good enough (errors ~ tol²) to
/// place the Sturm fences, so the Sturm factorization can start while the iteration finishes.
const FENCE_TOLERANCE: f64 = 1e-4;
/// Seed of the start block (results are reproducible).
const START_SEED: u64 = 0x5EED_F1A9_0DA1;
/// Above this many DOFs the small-model dense path is refused (`8 n²` bytes per matrix).
const DENSE_FALLBACK_MAX_DOFS: usize = 2000;

/// Tuning of the sparse solver; [`Default`] is what [`solve_sparse`] uses.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseSolverSettings {
    /// Vectors per Lanczos block (`None`: 8 — at least 6, so the six rigid-body modes of a
    /// free solid, all at `λ = 0`, fit in one block).
    pub block_size: Option<usize>,
    /// Basis vectors kept before a thick restart (`None`: from the number of pairs).
    pub max_basis: Option<usize>,
    /// Restarts allowed per convergence attempt.
    pub max_restarts: usize,
    /// Threads (default 1, see [`Default`]): with 2 or more, the
    /// factorizations use faer's parallel dense kernels inside supernodes and each block solve
    /// splits its right-hand sides across threads. The Sturm-count factorization runs after
    /// the iteration, once the Krylov basis and the first factor are freed (peak memory: one
    /// factor).
    pub threads: usize,
    /// Run the Sturm-count factorization on a second thread while the iteration converges
    /// (default off). Taken only with a second core and a memory budget
    /// ([`crate::memory`]) that holds both factors. Measured on the FV16 plate 129 × 129
    /// (100,620 DOF, `SPARSE_BENCH_OVERLAP=1`, benches/sparse_eigen.rs): 1.50 s against
    /// 1.97 s on a quiet machine, 1.64 against 1.87 s at load 4, for a solver peak of 345–486
    /// against 219–233 MiB — both threads stream a factor from memory, so each slows the
    /// other; not worth up to twice the solver memory by default.
    pub overlap_sturm: bool,
}

impl Default for SparseSolverSettings {
    fn default() -> Self {
        Self {
            block_size: None,
            max_basis: None,
            max_restarts: 50,
            // Measured (benches/sparse_eigen.rs, FV16 plate 130×130, 102k DOF, this 2-core
            // machine under the other engineers' builds): 1 thread 2.0–2.2 s, 2 threads
            // 2.6–5.0 s — the block solves are bound by streaming the factor from memory, and a
            // second thread only competes for it.
            threads: 1,
            overlap_sturm: false,
        }
    }
}

/// Where the time went (wall clock), and how much work was done.
#[derive(Debug, Clone, Default)]
pub struct SparseSolveReport {
    /// Input checks, union pattern, ordering and symbolic factorization.
    pub analysis: Duration,
    /// The ordering and symbolic factorization alone (part of `analysis`).
    pub ordering: Duration,
    /// Numeric factorization of `K − σM` (all attempts).
    pub factorization: Duration,
    /// Lanczos iteration.
    pub iteration: Duration,
    /// Purification, Rayleigh–Ritz and residuals.
    pub refinement: Duration,
    /// Sturm-count factorizations (after the iteration).
    pub sturm: Duration,
    /// Nonzeros of one factor (8 bytes each).
    pub factor_nonzeros: usize,
    pub lanczos: LanczosStats,
    pub block_size: usize,
    pub max_basis: usize,
    /// Purification + Rayleigh–Ritz rounds (more than one when the first residuals failed).
    pub refinement_rounds: usize,
    /// The small-model dense path was taken.
    pub dense_fallback: bool,
}

/// Eigenpairs of `K φ = λ M φ` nearest `options.shift` (the lowest ones by default), from
/// sparse `K`, `M` (both triangles stored).
pub fn solve_sparse(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    options: &EigenOptions,
) -> Result<EigenSolution, SolveError> {
    solve_sparse_with(k, m, options, &SparseSolverSettings::default()).map(|(s, _)| s)
}

/// What the search looks for, shared by the Krylov and dense paths.
struct Search {
    modes: usize,
    user_shift: Option<f64>,
    tolerance: f64,
    /// `√ε ‖K‖_F/‖M‖_F`: eigenvalues below it count as zero in the residual denominator.
    zero_scale: f64,
    /// `‖K‖_F/‖M‖_F`.
    scale: f64,
}

/// [`solve_sparse`] with explicit settings, also returning the work report.
pub fn solve_sparse_with(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    options: &EigenOptions,
    settings: &SparseSolverSettings,
) -> Result<(EigenSolution, SparseSolveReport), SolveError> {
    let mut report = SparseSolveReport::default();
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(SolveError::InvalidInput(format!(
            "tolerance must be finite and positive, got {}",
            options.tolerance
        )));
    }
    if let Some(s) = options.shift {
        if !s.is_finite() {
            return Err(SolveError::InvalidInput(format!(
                "shift must be finite, got {s}"
            )));
        }
    }
    let t0 = Instant::now();
    let par = if settings.threads >= 2 {
        Par::rayon(settings.threads)
    } else {
        Par::Seq
    };
    let pencil = Pencil::new(k, m, par)?;
    report.analysis = t0.elapsed();
    report.ordering = pencil.symbolic_time;
    report.factor_nonzeros = pencil.factor_len();
    let n = pencil.dim();
    let available = pencil.dofs_with_mass();
    if options.modes > available {
        return Err(SolveError::TooManyModes {
            requested: options.modes,
            available,
        });
    }
    // The numeric factor (L, or L and D) and the Krylov basis with its work blocks are the
    // large allocations still to come: refuse now if they cannot fit.
    let block_guess = settings.block_size.unwrap_or(8).max(1);
    let basis_guess = settings
        .max_basis
        .unwrap_or_else(|| default_basis(options.modes + EXTRA_PAIRS, block_guess));
    let needed =
        8 * (pencil.factor_len() as u64 + n as u64 * (basis_guess + 4 * block_guess) as u64);
    crate::memory::check(needed, crate::memory::available_bytes()).map_err(
        |(needed_bytes, available_bytes)| SolveError::OutOfMemory {
            needed_bytes,
            available_bytes,
        },
    )?;
    let scale = pencil.spectral_scale();
    let default_shift = -super::DEFAULT_SHIFT_FRACTION * scale;
    pencil.check_unsupported_dofs(options.shift.unwrap_or(default_shift))?;
    if options.modes == 0 {
        return Ok((
            EigenSolution {
                eigenvalues: Vec::new(),
                eigenvectors: Mat::zeros(n, 0),
                residuals: Vec::new(),
                shift: options.shift.unwrap_or(default_shift),
                sturm_check: SturmCheck::Passed,
            },
            report,
        ));
    }
    let search = Search {
        modes: options.modes,
        user_shift: options.shift,
        tolerance: options.tolerance,
        zero_scale: super::rigid_scale(scale),
        scale,
    };

    let t1 = Instant::now();
    let (mut sigma, first_factor) = factor_at_shift(&pencil, options.shift, default_shift)?;
    report.factorization = t1.elapsed();
    let mut definite = matches!(first_factor, Factor::Llt { .. });
    // `None` once the Krylov attempt has freed it for the Sturm factorization.
    let mut factor = Some(first_factor);

    let mut wanted = (options.modes + EXTRA_PAIRS).min(available);
    let mut block = settings.block_size.unwrap_or(8).max(1);
    let mut attempts = 0;
    loop {
        attempts += 1;
        let basis = settings
            .max_basis
            .unwrap_or_else(|| default_basis(wanted, block))
            .max(wanted + block);
        report.block_size = block;
        report.max_basis = basis;
        let outcome = if available < basis + 2 * block {
            if n > DENSE_FALLBACK_MAX_DOFS {
                return Err(SolveError::NotConverged(format!(
                    "only {available} DOFs carry mass: too few for a Krylov basis of {} \
                     vectors, and {n} DOFs are too many for the dense fallback",
                    basis + 2 * block
                )));
            }
            report.dense_fallback = true;
            let t = Instant::now();
            let c = dense_candidates(&pencil, default_shift, &search)?;
            report.iteration += t.elapsed();
            let t = Instant::now();
            let fences = place_fences(&c.lambda, &search, sigma, definite);
            let counts = sturm_counts(&pencil, &fences);
            report.sturm += t.elapsed();
            let sturm = judge_sturm(&c.lambda, &fences, counts);
            KrylovOutcome::Done(c, sturm)
        } else {
            let lanczos = LanczosSetup {
                sigma,
                definite,
                wanted,
                block,
                basis,
                max_restarts: settings.max_restarts,
                threads: settings.threads.max(1),
                more_pairs_possible: wanted < available,
                overlap_sturm: settings.overlap_sturm
                    && std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2)
                    && crate::memory::check(
                        16 * pencil.factor_len() as u64,
                        crate::memory::available_bytes(),
                    )
                    .is_ok(),
            };
            if factor.is_none() {
                // Freed by the previous attempt's Sturm count: factor again at the same shift.
                let t = Instant::now();
                factor = Some(refactor(&pencil, sigma, definite)?);
                report.factorization += t.elapsed();
            }
            krylov_solve(&pencil, &mut factor, &lanczos, &search, &mut report)?
        };
        let retry = attempts < 4 && !report.dense_fallback;
        match outcome {
            KrylovOutcome::Done(candidates, SturmOutcome::Missing(missing)) if retry => {
                // An eigenvalue was skipped (a multiplicity above the block size): retry with
                // room for it.
                let _ = candidates;
                block += missing.min(16);
            }
            KrylovOutcome::NoGap if retry => {
                // The eigenvalues just past the requested ones form a cluster with them: converge
                // more pairs so a Sturm fence fits in a gap.
                wanted = (wanted + block.max(EXTRA_PAIRS)).min(available);
            }
            KrylovOutcome::NoGap => {
                return Err(SolveError::NotConverged(
                    "no gap in the spectrum above the requested modes for the Sturm check".into(),
                ))
            }
            KrylovOutcome::ShiftOnEigenvalue if retry => {
                // Move σ off the eigenvalue by 10⁻⁶ of its scale and factor again.
                let t = Instant::now();
                let nudged = sigma + 1e-6 * sigma.abs().max(search.zero_scale);
                drop(factor.take());
                let (s, f) = factor_at_shift(&pencil, Some(nudged), default_shift)?;
                definite = matches!(f, Factor::Llt { .. });
                (sigma, factor) = (s, Some(f));
                report.factorization += t.elapsed();
            }
            KrylovOutcome::Stalled(_) if retry => {
                // Larger blocks converge in fewer, better-conditioned steps.
                block *= 2;
            }
            KrylovOutcome::ShiftOnEigenvalue => {
                return Err(SolveError::NotConverged(format!(
                    "the shift {sigma:e} stays on an eigenvalue"
                )))
            }
            KrylovOutcome::Stalled(e) => return Err(e),
            KrylovOutcome::Done(candidates, sturm) => {
                let selected = select_modes(&candidates.lambda, options.modes, options.shift);
                let solution = assemble_solution(&candidates, &selected, sigma, sturm);
                return Ok((solution, report));
            }
        }
    }
}

/// Result of one Krylov attempt.
enum KrylovOutcome {
    Done(Candidates, SturmOutcome),
    /// The converged pairs end inside a cluster: ask for more.
    NoGap,
    /// The start block collapsed onto one direction: σ sits on an eigenvalue (to round-off).
    ShiftOnEigenvalue,
    /// No convergence with this block size.
    Stalled(SolveError),
}

fn default_basis(wanted: usize, block: usize) -> usize {
    // Wanted pairs plus four blocks. Measured at 100k DOFs, 10 modes, block 8 (benches/
    // sparse_eigen.rs, Kronecker pencil and FV16 plate 130×130): bases of 64 and 48 vectors
    // solve the same 96 / 72 vectors, 40 and 32 need up to 25 % more; 48 keeps 25 % less
    // basis memory than 64.
    let target = (2 * wanted).max(wanted + 4 * block);
    target.div_ceil(block) * block
}

/// Factors `K − σM`: Cholesky at the default shift (growing `|σ|` on a pivot failure), or at a
/// user shift Cholesky when definite and Bunch–Kaufman otherwise.
fn factor_at_shift(
    pencil: &Pencil<'_>,
    user_shift: Option<f64>,
    default_shift: f64,
) -> Result<(f64, Factor), SolveError> {
    match user_shift {
        None => {
            let mut sigma = default_shift;
            for _ in 0..4 {
                if let Some(f) = pencil.factor_llt(sigma) {
                    return Ok((sigma, f));
                }
                sigma *= 1e3;
            }
            Err(SolveError::NotPositiveDefinite {
                shift: default_shift,
            })
        }
        Some(s) => {
            if let Some(f) = pencil.factor_llt(s) {
                return Ok((s, f));
            }
            // Indefinite: LBLᵀ. An exactly zero pivot means σ is an eigenvalue: move σ off it.
            let mut sigma = s;
            for _ in 0..3 {
                let f = pencil.factor_lblt(sigma);
                if pencil.inertia(&f).zero == 0 {
                    return Ok((sigma, f));
                }
                sigma += 1e-6 * sigma.abs().max(default_shift.abs());
            }
            Err(SolveError::NotPositiveDefinite { shift: s })
        }
    }
}

/// The factorization of `K − σM` again at an accepted shift (after the Sturm count freed it).
fn refactor(pencil: &Pencil<'_>, sigma: f64, definite: bool) -> Result<Factor, SolveError> {
    if definite {
        pencil
            .factor_llt(sigma)
            .ok_or(SolveError::NotPositiveDefinite { shift: sigma })
    } else {
        Ok(pencil.factor_lblt(sigma))
    }
}

/// `OP` for the Lanczos iteration, with the solve workspace kept between calls (fresh
/// allocations of `n × block` scratch cost page faults every step).
struct PencilOperator<'p, 'a> {
    pencil: &'p Pencil<'a>,
    factor: &'p Factor,
    /// One workspace per solving thread.
    workspaces: RefCell<Vec<SolveWorkspace>>,
}

impl<'p, 'a> PencilOperator<'p, 'a> {
    fn new(pencil: &'p Pencil<'a>, factor: &'p Factor, threads: usize) -> Self {
        Self {
            pencil,
            factor,
            workspaces: RefCell::new(
                (0..threads.max(1))
                    .map(|_| SolveWorkspace::default())
                    .collect(),
            ),
        }
    }
}

impl ShiftInvertOperator for PencilOperator<'_, '_> {
    fn dim(&self) -> usize {
        self.pencil.dim()
    }
    /// The right-hand sides are split into one column group per thread: each group streams the
    /// factor once with a multi-vector kernel, so two groups on two cores nearly halve the
    /// time of a block solve (the supernodal solve itself is sequential in faer).
    fn solve_in_place(&self, mut x: MatMut<'_, f64>) {
        let mut workspaces = self.workspaces.borrow_mut();
        let groups = workspaces.len().min(x.ncols()).max(1);
        if groups == 1 {
            self.pencil
                .solve_in_place(self.factor, x, &mut workspaces[0]);
            return;
        }
        let (pencil, factor) = (self.pencil, self.factor);
        let ncols = x.ncols();
        std::thread::scope(|scope| {
            let mut rest = x.rb_mut();
            let mut start = 0;
            for (g, ws) in workspaces.iter_mut().take(groups).enumerate() {
                let end = ncols * (g + 1) / groups;
                let (group, tail) = rest.split_at_col_mut(end - start);
                rest = tail;
                start = end;
                if g + 1 == groups {
                    pencil.solve_in_place(factor, group, ws);
                } else {
                    scope.spawn(move || pencil.solve_in_place(factor, group, ws));
                }
            }
        });
    }
    fn mass(&self, x: MatRef<'_, f64>, y: MatMut<'_, f64>) {
        sym_matmul(self.pencil.m, x, y);
    }
}

struct LanczosSetup {
    sigma: f64,
    definite: bool,
    wanted: usize,
    block: usize,
    basis: usize,
    max_restarts: usize,
    /// Threads for the block solves.
    threads: usize,
    /// More pairs than `wanted` exist (a cluster at the end can be extended).
    more_pairs_possible: bool,
    /// Sturm factorization concurrently with the final iteration.
    overlap_sturm: bool,
}

/// Lanczos to [`FENCE_TOLERANCE`], Sturm fences from those estimates (their factorization on a
/// second thread when allowed), then the iteration to the requested tolerance, purification
/// and Rayleigh–Ritz.
fn krylov_solve(
    pencil: &Pencil<'_>,
    factor_slot: &mut Option<Factor>,
    setup: &LanczosSetup,
    search: &Search,
    report: &mut SparseSolveReport,
) -> Result<KrylovOutcome, SolveError> {
    let Some(factor) = factor_slot.as_ref() else {
        return Err(SolveError::NotConverged(
            "internal: no factorization for the Krylov iteration".into(),
        ));
    };
    let op = PencilOperator::new(pencil, factor, setup.threads);
    let t = Instant::now();
    let mut lanczos = match BlockLanczos::new(&op, setup.block, setup.basis, START_SEED) {
        Ok(l) => l,
        Err(_) if search.user_shift.is_some() => return Ok(KrylovOutcome::ShiftOnEigenvalue),
        Err(e) => return Err(e),
    };
    let loose = FENCE_TOLERANCE.max(search.tolerance);
    let target = Target {
        wanted: setup.wanted,
        primary: setup.wanted,
        tol: loose,
        tol_extra: loose,
    };
    if let Err(e) = lanczos.run(&target, setup.max_restarts) {
        return Ok(KrylovOutcome::Stalled(e));
    }
    report.iteration += t.elapsed();
    let mut estimates: Vec<f64> = lanczos
        .ritz_values(setup.wanted)
        .iter()
        .map(|&theta| setup.sigma + 1.0 / theta)
        .collect();
    estimates.sort_by(f64::total_cmp);
    let fences = place_fences(&estimates, search, setup.sigma, setup.definite);
    if !fences.in_gaps && setup.more_pairs_possible {
        return Ok(KrylovOutcome::NoGap);
    }
    let (converged, counts) = if setup.overlap_sturm {
        // The fences are known: count on a second thread while the iteration converges.
        std::thread::scope(|scope| {
            let counting = scope.spawn(|| {
                let t = Instant::now();
                (sturm_counts(pencil, &fences), t.elapsed())
            });
            let converged = converge(&mut lanczos, &op, setup, search, report);
            let (counts, elapsed) = counting
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            report.sturm += elapsed;
            (converged, Some(counts))
        })
    } else {
        (converge(&mut lanczos, &op, setup, search, report), None)
    };
    let candidates = match converged {
        Ok(c) => c,
        Err(e @ SolveError::NotConverged(_)) => return Ok(KrylovOutcome::Stalled(e)),
        Err(e) => return Err(e),
    };
    // Without the overlap the Sturm factorization runs after the Krylov basis and the factor
    // of K − σM are freed, so at most one factor is alive at a time (a retry factors again).
    drop(lanczos);
    drop(op);
    *factor_slot = None;
    let counts = counts.unwrap_or_else(|| {
        let t = Instant::now();
        let counts = sturm_counts(pencil, &fences);
        report.sturm += t.elapsed();
        counts
    });
    let outcome = judge_sturm(&candidates.lambda, &fences, counts);
    Ok(KrylovOutcome::Done(candidates, outcome))
}

/// Iterates to the requested tolerance: purification `Z = OP Y`, Rayleigh–Ritz, residual
/// check on `(K, M)`; tightens the Lanczos tolerance 100× while a residual is above both the
/// tolerance and its rounding floor.
fn converge(
    lanczos: &mut BlockLanczos<'_, PencilOperator<'_, '_>>,
    op: &PencilOperator<'_, '_>,
    setup: &LanczosSetup,
    search: &Search,
    report: &mut SparseSolveReport,
) -> Result<Candidates, SolveError> {
    let mut tol = search.tolerance.min(1e-6);
    let mut worst = f64::NAN;
    for _ in 0..5 {
        let t = Instant::now();
        let target = Target {
            wanted: setup.wanted,
            primary: search.modes.min(setup.wanted),
            tol,
            tol_extra: FENCE_TOLERANCE,
        };
        lanczos.run(&target, setup.max_restarts)?;
        report.iteration += t.elapsed();
        report.lanczos = lanczos.stats;
        let t = Instant::now();
        report.refinement_rounds += 1;
        // Purification: one more application of OP removes null(M) components and is one
        // inverse-iteration step.
        let mut z = lanczos.ritz_pairs(setup.wanted).mass_vectors;
        op.solve_in_place(z.as_mut());
        let c = rayleigh_ritz(op.pencil, z, search.zero_scale, setup.sigma)?;
        let selected = select_modes(&c.lambda, search.modes, search.user_shift);
        let accepted = selected.iter().all(|&j| c.residual[j] <= search.tolerance)
            || at_rounding_floor(op.pencil, &c, &selected, search);
        report.refinement += t.elapsed();
        if accepted {
            return Ok(c);
        }
        worst = selected.iter().map(|&j| c.residual[j]).fold(0.0, f64::max);
        tol *= 1e-2;
        if tol < 1e-15 {
            break;
        }
    }
    Err(SolveError::NotConverged(format!(
        "largest residual {worst:e} above the tolerance {:e} and above its rounding floor",
        search.tolerance
    )))
}
