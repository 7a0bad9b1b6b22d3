//! Repeated eigen solves of pencils `(K, M)` that share one sparsity pattern: the lowest modes
//! of many designs of one topology (an optimiser's population), each solve a few milliseconds.
//!
//! Model: `K`, `M` symmetric, given by their lower triangles on one fixed CSC pattern (the
//! diagonal present in every column), `K − σM` positive definite for the shift `σ` used
//! (`σ = −10⁻¹⁰ ‖K‖_F/‖M‖_F`, the shared [`super::default_shift`] definition, so singular
//! `K` are allowed as on the other paths).
//!
//! What is reused across solves: the ordering and symbolic Cholesky factorization of the
//! pattern (computed once, [`FixedPatternEigen::new`]). Per solve: one numeric supernodal
//! `LLᵀ` of `K − σM`, then a **restarted block Krylov Rayleigh–Ritz** iteration on the
//! shift-invert operator `OP = (K − σM)⁻¹ M` (block Lanczos with explicit restarts; Grimes,
//! Lewis & Simon 1994; the subspace-iteration step of Bathe, *Finite Element Procedures*,
//! 2nd ed., §11.6.3, widened to [`KRYLOV_BLOCKS`] Krylov blocks): the basis
//! `[X, OP X, …, OP^(S−1) X]` is made M-orthonormal block by block (classical Gram–Schmidt
//! twice, then Cholesky QR), `K` and `M` are projected on it, the projected pencil is solved
//! densely, and the `q` lowest Ritz vectors restart the next round. A plain subspace iteration
//! converges like `(λ_p/λ_{q+1})^k`, slowly when the wing's membrane modes cluster just above
//! the wanted ones; the Krylov blocks give the polynomial acceleration of Lanczos instead.
//! The iteration stops when each wanted pair's relative residual
//! `‖Kφ − λMφ‖ / max(‖Kφ‖, |λ|‖Mφ‖, λ₀‖Mφ‖)` (the shared definition,
//! [`super::residual_denominator`]) is at most the tolerance; the eigenvalue error is then of
//! the order of the residual squared times `λ / gap`.
//!
//! A start block close to the wanted modes — the modes of a neighbouring design of the same
//! topology — cuts the iteration count several times; it must not be deficient in a wanted
//! mode, so the caller adds a few other vectors. There is **no Sturm check** here: subspace
//! iteration cannot skip a mode the start block contains, but a start block orthogonal to a
//! low mode would miss it. Callers that need the guarantee check the final result with
//! [`super::solve`] (the full path with its Sturm count).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::linalg::matmul::matmul;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Accum, Conj, Mat, MatRef, Par, Side};
use nalgebra::DMatrix;

use super::SolveError;

/// Largest number of restarts before the solve reports non-convergence.
pub const MAX_ITERATIONS: usize = 100;

/// Blocks of the Krylov basis `[X, OP X, …]` between restarts.
pub const KRYLOV_BLOCKS: usize = 6;

/// The shared symbolic analysis of one lower-triangular pattern.
pub struct FixedPatternEigen {
    n: usize,
    pattern: SymbolicSparseColMat<usize>,
    symbolic: SymbolicCholesky<usize>,
}

/// Lowest eigenpairs of one pencil.
#[derive(Debug, Clone)]
pub struct FixedPatternSolution {
    /// `λ = ω²`, ascending, rad²/s².
    pub eigenvalues: Vec<f64>,
    /// `n × modes`, mass-normalised (`φᵀMφ = 1`).
    pub eigenvectors: Mat<f64>,
    /// Relative residual of each returned pair.
    pub residuals: Vec<f64>,
    /// Subspace iterations taken.
    pub iterations: usize,
    /// The whole converged block (`n × q`, mass-normalised Ritz vectors), a start block for
    /// the next solve of a neighbouring pencil.
    pub block: Mat<f64>,
}

impl FixedPatternEigen {
    /// Ordering and symbolic factorization of the lower-triangular pattern `col_ptr`,
    /// `row_idx` (`n` columns, rows sorted, the diagonal first in each column).
    pub fn new(n: usize, col_ptr: Vec<usize>, row_idx: Vec<usize>) -> Result<Self, SolveError> {
        if n == 0 {
            return Err(SolveError::Empty);
        }
        let bad = |m: &str| SolveError::InvalidInput(format!("fixed pattern: {m}"));
        if col_ptr.len() != n + 1 || col_ptr[n] != row_idx.len() {
            return Err(bad("column pointers do not match the row indices"));
        }
        for j in 0..n {
            let rows = &row_idx[col_ptr[j]..col_ptr[j + 1]];
            if rows.first() != Some(&j) || rows.windows(2).any(|w| w[0] >= w[1]) {
                return Err(bad(
                    "each column must start with its diagonal, rows ascending",
                ));
            }
            if rows.iter().any(|&i| i >= n) {
                return Err(bad("row index out of range"));
            }
        }
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let symbolic = factorize_symbolic_cholesky(
            pattern.as_ref(),
            Side::Lower,
            SymmetricOrdering::Amd,
            params,
        )
        .map_err(|e| SolveError::NotConverged(format!("symbolic factorization failed: {e:?}")))?;
        Ok(Self {
            n,
            pattern,
            symbolic,
        })
    }

    /// Number of rows and columns.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Number of stored (lower-triangle) entries of the pattern: the length of the value
    /// arrays [`Self::solve`] takes.
    pub fn nnz(&self) -> usize {
        self.pattern.row_idx().len()
    }

    /// Nonzeros of the Cholesky factor.
    pub fn factor_nonzeros(&self) -> usize {
        self.symbolic.len_val()
    }

    /// `y = A x` for the symmetric matrix with lower-triangle values `a` (x, y: `n × c`), all
    /// columns in one pass over the pattern (each entry used for its two triangles).
    fn sym_mul(&self, a: &[f64], x: MatRef<'_, f64>) -> Mat<f64> {
        let (cp, ri) = (self.pattern.col_ptr(), self.pattern.row_idx());
        let c = x.ncols();
        let n = self.n;
        // Row-major copies: the c values of one row sit together.
        let mut xr = vec![0.0; n * c];
        for col in 0..c {
            for (r, v) in x.col(col).iter().enumerate() {
                xr[r * c + col] = *v;
            }
        }
        let mut yr = vec![0.0; n * c];
        for j in 0..n {
            let start = cp[j];
            let d = a[start];
            for k in 0..c {
                yr[j * c + k] += d * xr[j * c + k];
            }
            for p in start + 1..cp[j + 1] {
                let i = ri[p];
                let v = a[p];
                for k in 0..c {
                    yr[i * c + k] += v * xr[j * c + k];
                    yr[j * c + k] += v * xr[i * c + k];
                }
            }
        }
        Mat::<f64>::from_fn(n, c, |r, k| yr[r * c + k])
    }

    /// `aᵀ b` or `a b` on one thread (the caller may run many solves in parallel).
    fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
        let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
        matmul(out.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
        out
    }

    /// The `modes` lowest eigenpairs of `(K, M)` given by their lower-triangle values on the
    /// pattern, by subspace iteration from the start block `start` (`n × q`, `q > modes`; its
    /// columns need not be orthogonal). `tolerance` is the relative residual each returned pair
    /// must meet.
    pub fn solve(
        &self,
        k: &[f64],
        m: &[f64],
        modes: usize,
        start: MatRef<'_, f64>,
        tolerance: f64,
    ) -> Result<FixedPatternSolution, SolveError> {
        let n = self.n;
        let q = start.ncols();
        if k.len() != self.nnz() || m.len() != self.nnz() || start.nrows() != n {
            return Err(SolveError::InvalidInput(
                "values or start block do not match the pattern".into(),
            ));
        }
        if modes == 0 || q <= modes || q > n {
            return Err(SolveError::InvalidInput(format!(
                "{modes} modes need a start block of more than {modes} and at most {n} vectors, found {q}"
            )));
        }
        if k.iter().chain(m).any(|v| !v.is_finite()) {
            return Err(SolveError::NonFinite);
        }
        // ‖·‖_F over both triangles: diagonal once, off-diagonal twice.
        let frob = |a: &[f64]| {
            let mut s = 0.0;
            for j in 0..n {
                let r = self.pattern.col_range(j);
                s += a[r.start] * a[r.start];
                s += 2.0 * a[r.start + 1..r.end].iter().map(|v| v * v).sum::<f64>();
            }
            s.sqrt()
        };
        let (kf, mf) = (frob(k), frob(m));
        if mf <= 0.0 || mf.is_nan() {
            return Err(SolveError::TooManyModes {
                requested: modes,
                available: 0,
            });
        }
        let scale = if kf > 0.0 { kf / mf } else { 1.0 };
        let sigma = -super::DEFAULT_SHIFT_FRACTION * scale;
        let zero_scale = f64::EPSILON.sqrt() * scale;
        let shifted: Vec<f64> = k.iter().zip(m).map(|(a, b)| a - sigma * b).collect();
        let a = SparseColMatRef::new(self.pattern.as_ref(), &shifted);
        let mut values = vec![0.0; self.symbolic.len_val()];
        let req = self
            .symbolic
            .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let mut mem = MemBuffer::new(req);
        self.symbolic
            .factorize_numeric_llt(
                &mut values,
                a,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|_| SolveError::NotPositiveDefinite { shift: sigma })?;
        let llt = LltRef::new(&self.symbolic, &values);
        let mut solve_mem =
            MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(q, Par::Seq));

        // Block Krylov Rayleigh–Ritz with restarts: basis [X, OP X, …, OP^(S−1) X],
        // M-orthonormal, Rayleigh–Ritz on (K, M); restart from the q lowest Ritz vectors.
        let mut x = start.to_owned();
        let mut iterations = 0;
        loop {
            iterations += 1;
            let mut basis: Vec<Mat<f64>> = Vec::with_capacity(KRYLOV_BLOCKS);
            let mut m_basis: Vec<Mat<f64>> = Vec::with_capacity(KRYLOV_BLOCKS);
            let mut next = x.clone();
            for s in 0..KRYLOV_BLOCKS {
                if s > 0 {
                    let mut y = m_basis[s - 1].clone();
                    llt.solve_in_place_with_conj(
                        Conj::No,
                        y.as_mut(),
                        Par::Seq,
                        MemStack::new(&mut solve_mem),
                    );
                    next = y;
                }
                // M-orthogonalise against the basis (twice; Vᵀ M Y = (M V)ᵀ Y), then
                // Cholesky QR in the M-inner product.
                for _ in 0..2 {
                    for (v, mv) in basis.iter().zip(&m_basis) {
                        let coef = Self::product(mv.transpose(), next.as_ref());
                        let vc = Self::product(v.as_ref(), coef.as_ref());
                        next = &next - &vc;
                    }
                }
                let my = self.sym_mul(m, next.as_ref());
                let g = Self::product(next.transpose(), my.as_ref());
                let gd = DMatrix::from_fn(q, q, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
                let Some(chol) = gd.cholesky() else {
                    if s == 0 {
                        return Err(SolveError::NotConverged(
                            "the start block is rank deficient".into(),
                        ));
                    }
                    break; // the Krylov space is exhausted: converged directions
                };
                let l_inv = chol
                    .l()
                    .try_inverse()
                    .ok_or_else(|| SolveError::NotConverged("singular block".into()))?;
                let r = Mat::<f64>::from_fn(q, q, |i, j| l_inv[(j, i)]);
                basis.push(Self::product(next.as_ref(), r.as_ref()));
                m_basis.push(Self::product(my.as_ref(), r.as_ref()));
            }
            let cols = basis.len() * q;
            let v = Mat::<f64>::from_fn(n, cols, |r, c| basis[c / q][(r, c % q)]);
            let mv = Mat::<f64>::from_fn(n, cols, |r, c| m_basis[c / q][(r, c % q)]);
            let kv = self.sym_mul(k, v.as_ref());
            let kr = Self::product(v.transpose(), kv.as_ref());
            let mr = Self::product(v.transpose(), mv.as_ref());
            let sym =
                |a: &Mat<f64>| DMatrix::from_fn(cols, cols, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
            let (kr_d, mr_d) = (sym(&kr), sym(&mr));
            let Some(chol) = mr_d.cholesky() else {
                return Err(SolveError::NotConverged(
                    "the Krylov basis lost M-orthogonality".into(),
                ));
            };
            let l_inv = chol
                .l()
                .try_inverse()
                .ok_or_else(|| SolveError::NotConverged("singular projected mass".into()))?;
            let c = &l_inv * &kr_d * l_inv.transpose();
            let c = (&c + c.transpose()) * 0.5;
            let eig = c.symmetric_eigen();
            let mut order: Vec<usize> = (0..cols).collect();
            order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
            let vecs = l_inv.transpose() * &eig.eigenvectors;
            let qm = Mat::<f64>::from_fn(cols, q, |i, j| vecs[(i, order[j])]);
            let lambdas: Vec<f64> = order[..q].iter().map(|&i| eig.eigenvalues[i]).collect();
            let x_new = Self::product(v.as_ref(), qm.as_ref());
            let mx_new = Self::product(mv.as_ref(), qm.as_ref());
            let kx_new = Self::product(kv.as_ref(), qm.as_ref());
            let mut residuals = Vec::with_capacity(modes);
            for (i, &lambda) in lambdas.iter().enumerate().take(modes) {
                let (kc, mc) = (kx_new.col(i), mx_new.col(i));
                let (mut r2, mut k2, mut m2) = (0.0, 0.0, 0.0);
                for r in 0..n {
                    let res = kc[r] - lambda * mc[r];
                    r2 += res * res;
                    k2 += kc[r] * kc[r];
                    m2 += mc[r] * mc[r];
                }
                let denom = super::residual_denominator(k2.sqrt(), m2.sqrt(), lambda, zero_scale);
                residuals.push(if denom > 0.0 { r2.sqrt() / denom } else { 0.0 });
            }
            x = x_new;
            let converged = residuals.iter().all(|&r| r <= tolerance);
            if converged || iterations >= MAX_ITERATIONS {
                if !converged {
                    return Err(SolveError::NotConverged(format!(
                        "block Krylov iteration: residuals {residuals:?} after {iterations} restarts"
                    )));
                }
                let mut eigenvectors = Mat::<f64>::from_fn(n, modes, |r, c| x[(r, c)]);
                super::normalize_sign(&mut eigenvectors);
                return Ok(FixedPatternSolution {
                    eigenvalues: lambdas[..modes].to_vec(),
                    eigenvectors,
                    residuals,
                    iterations,
                    block: x,
                });
            }
        }
    }
}
