//! Block Lanczos with thick restart (symmetric Krylov–Schur) for the shift-invert operator
//! `OP = (K − σM)⁻¹ M`, self-adjoint in the (semi-)inner product `⟨x, y⟩_M = xᵀ M y`.
//!
//! Relation kept: `OP V_k = V_k H_k + F R Eᵀ`, `V_kᵀ M V_k = I`, `F` the next block. A new block
//! `W = OP V_cur` is M-orthogonalised by classical Gram–Schmidt as matrix products, first against
//! the columns the recurrence couples to, then once more against the whole basis (full
//! re-orthogonalisation; "twice is enough", Giraud et al., Numer. Math. 101, 2005), then inside
//! the block by Cholesky QR applied twice (Yamamoto et al., ETNA 44, 2015), with a column-wise
//! Gram–Schmidt fallback that replaces deflated directions. The coefficients fill `H` as they
//! come, so `H` is the full Rayleigh quotient even after restarts (Stewart, SIAM J. Matrix Anal.
//! Appl. 23, 2001, Krylov–Schur; Wu & Simon, SIAM J. Matrix Anal. Appl. 22, 2000).
//!
//! A restart keeps the wanted Ritz vectors (largest `|θ|`: eigenvalues nearest `σ`) and the
//! residual block, and locks converged wanted pairs: they stay in the basis (new vectors are
//! orthogonalised against them) but leave `H`, where their round-off couplings `ε‖OP‖` would
//! cap the other pairs' accuracy at `ε θ_max/θ` — rigid modes at a tiny `σ` have
//! `θ_max = 1/|σ|`. The start block is `OP` applied to a seeded random block, so the basis lies
//! in the range of `OP` with no component in the null space of a singular `M` (Ericsson & Ruhe,
//! Math. Comp. 35, 1980; Nour-Omid, Parlett, Ericsson & Jensen, Math. Comp. 48, 1987).
//!
//! A block at least as wide as an eigenvalue's multiplicity finds every copy directly (six
//! rigid-body modes at `λ = 0` for a free solid); narrower blocks rely on the fresh vectors that
//! replace deflated directions, and the caller's Sturm check.

use super::super::SolveError;
use faer::linalg::matmul::matmul;
use faer::reborrow::*;
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};
use std::time::{Duration, Instant};

/// Column M-norm ratio (after / before orthogonalisation) below which a new direction is
/// considered already in the basis (round-off only) and replaced.
const DEFLATION_RATIO: f64 = 1e-12;
/// Ritz pairs with `‖OP y − θ y‖_M ≤ LOCK_TOLERANCE |θ|` are locked at a restart.
const LOCK_TOLERANCE: f64 = 1e-12;
/// Dynamic range `|θ|_max / |θ|_wanted min` above which converged pairs are locked at once
/// (`ε` times it approaches the tolerances asked for).
const LOCK_RANGE: f64 = 1e4;

/// What the iteration needs from the pencil: `x ← (K − σM)⁻¹ x` and `y ← M x`.
pub trait ShiftInvertOperator {
    fn dim(&self) -> usize;
    fn solve_in_place(&self, x: MatMut<'_, f64>);
    fn mass(&self, x: MatRef<'_, f64>, y: MatMut<'_, f64>);
}

/// Seeded SplitMix64 (Steele, Lea & Flood 2014): a reproducible start block.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // Uniform in [-1, 1).
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Work counters and wall-clock split of the iteration, for the benchmark.
#[derive(Debug, Clone, Copy, Default)]
pub struct LanczosStats {
    /// Vectors passed through a solve with the factor.
    pub solved_vectors: usize,
    /// Block expansions.
    pub block_steps: usize,
    /// Thick restarts.
    pub restarts: usize,
    /// Time in solves with the factor.
    pub solve_time: Duration,
    /// Time in products with `M`.
    pub mass_time: Duration,
    /// Time in (re-)orthogonalisation.
    pub orthogonalization_time: Duration,
    /// Time in projected eigenproblems and restarts.
    pub projection_time: Duration,
}

/// Convergence target of [`BlockLanczos::run`].
#[derive(Debug, Clone, Copy)]
pub struct Target {
    /// Ritz pairs to converge, nearest σ first.
    pub wanted: usize,
    /// The first `primary` of them to `tol`...
    pub primary: usize,
    pub tol: f64,
    /// ...the others to `tol_extra` (they only place the Sturm fences).
    pub tol_extra: f64,
}

/// Converged Ritz data in wanted order (largest `|θ|` first).
pub struct RitzPairs {
    /// `M Y` for the Ritz vectors `Y` (n × p, `Yᵀ M Y = I`): what the purification step
    /// `Z = OP Y = (K − σM)⁻¹ M Y` needs.
    pub mass_vectors: Mat<f64>,
}

pub struct BlockLanczos<'o, O: ShiftInvertOperator> {
    op: &'o O,
    n: usize,
    block: usize,
    max_dim: usize,
    v: Mat<f64>,
    /// `M` times the block being (or last) orthonormalised, basis columns `at..at + block`:
    /// also the right-hand side `M V_cur` of the next expansion. The basis'
    /// own M-products are not stored: `⟨v_i, w⟩_M = v_iᵀ (M w)` needs only the block's, which
    /// halves the iteration's memory for one extra product with `M` per pass.
    mw: Mat<f64>,
    at: usize,
    h: Mat<f64>,
    /// Columns in the Krylov relation; the block `v[:, k..k + block]` is the next to expand.
    k: usize,
    /// First basis column that `OP` of the next block couples to in exact arithmetic.
    local_start: usize,
    /// Columns `0..locked` are converged Ritz vectors taken out of the projected problem.
    locked: usize,
    locked_theta: Vec<f64>,
    /// Ritz decomposition of the current relation (valid after `ritz`).
    theta: Vec<f64>,
    s: Mat<f64>,
    residual: Vec<f64>,
    order: Vec<usize>,
    rng: SplitMix64,
    pub stats: LanczosStats,
}

impl<'o, O: ShiftInvertOperator> BlockLanczos<'o, O> {
    /// `block` vectors per step, at most `max_dim` basis vectors before a restart.
    pub fn new(op: &'o O, block: usize, max_dim: usize, seed: u64) -> Result<Self, SolveError> {
        let n = op.dim();
        let mut this = Self {
            op,
            n,
            block,
            max_dim,
            v: Mat::zeros(n, max_dim + block),
            mw: Mat::zeros(n, block),
            at: 0,
            h: Mat::zeros(max_dim + block, max_dim),
            k: 0,
            local_start: 0,
            locked: 0,
            locked_theta: Vec::new(),
            theta: Vec::new(),
            s: Mat::zeros(0, 0),
            residual: Vec::new(),
            order: Vec::new(),
            rng: SplitMix64(seed),
            stats: LanczosStats::default(),
        };
        // Start block OP·X: in the range of OP, and already one step of inverse iteration.
        let mut x = Mat::zeros(n, block);
        for j in 0..block {
            for i in 0..n {
                x[(i, j)] = this.rng.next_unit();
            }
        }
        op.mass(x.as_ref(), this.v.as_mut().subcols_mut(0, block));
        op.solve_in_place(this.v.as_mut().subcols_mut(0, block));
        this.stats.solved_vectors += block;
        op.mass(this.v.as_ref().subcols(0, block), this.mw.as_mut());
        let mut r = Mat::zeros(block, block);
        this.orthonormalize_block(0, &[], r.as_mut(), Mat::zeros(0, block).as_mut())?;
        Ok(this)
    }

    /// M-orthonormalises the block at columns `at..at + block` in place (columns and their
    /// M-products); the caller has already projected out the basis `0..at`. Writes the
    /// triangular factor (`W_before = W_after R`) into `r` and adds to `basis_coef` (at × block)
    /// any further basis coefficients a repair pass finds. `prior` holds the squared M-norms
    /// already projected out (for the deflation test).
    fn orthonormalize_block(
        &mut self,
        at: usize,
        prior: &[f64],
        mut r: MatMut<'_, f64>,
        basis_coef: MatMut<'_, f64>,
    ) -> Result<(), SolveError> {
        if self.cholesky_qr2(at, prior, r.rb_mut()) {
            return Ok(());
        }
        self.gram_schmidt_block(at, prior, r, basis_coef)
    }

    /// Cholesky QR applied twice (Yamamoto et al., ETNA 44, 2015) in the M-inner product:
    /// `G = WᵀMW = RᵀR`, `W ← W R⁻¹`, all matrix products. Declines (returns `false`, the block
    /// untouched) when a column has lost more than 99.9 % of its M-norm to the projection or
    /// `G` is ill-conditioned; the column-wise path then handles the deflation.
    fn cholesky_qr2(&mut self, at: usize, prior: &[f64], mut r: MatMut<'_, f64>) -> bool {
        let b = self.block;
        let mut g = Mat::<f64>::zeros(b, b);
        let mut total = Mat::<f64>::identity(b, b);
        for pass in 0..2 {
            matmul(
                g.as_mut(),
                Accum::Replace,
                self.v.as_ref().subcols(at, b).transpose(),
                self.mw.as_ref(),
                1.0,
                Par::Seq,
            );
            let gs = Mat::from_fn(b, b, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
            let dmax = (0..b).map(|j| gs[(j, j)]).fold(0.0f64, f64::max);
            if pass == 0 {
                let lost = (0..b).any(|j| {
                    let p = prior.get(j).copied().unwrap_or(0.0);
                    !above(gs[(j, j)], 1e-6 * (p + gs[(j, j)]))
                });
                if lost || !above(dmax, 0.0) {
                    return false;
                }
            }
            let Ok(llt) = gs.llt(Side::Lower) else {
                return false;
            };
            let l = llt.L();
            let dmin = (0..b)
                .map(|j| l[(j, j)] * l[(j, j)])
                .fold(f64::INFINITY, f64::min);
            if !above(dmin, 1e-10 * dmax) {
                return false;
            }
            // W ← W L⁻ᵀ, i.e. (W L⁻ᵀ)ᵀ = L⁻¹ Wᵀ; same for M W.
            for block in [
                self.v.as_mut().subcols_mut(at, b),
                self.mw.as_mut().subcols_mut(0, b),
            ] {
                faer::linalg::triangular_solve::solve_lower_triangular_in_place(
                    l,
                    block.transpose_mut(),
                    Par::Seq,
                );
            }
            // W_before = W_after (Lᵀ_pass2 Lᵀ_pass1).
            let mut next = Mat::<f64>::zeros(b, b);
            matmul(
                next.as_mut(),
                Accum::Replace,
                l.transpose(),
                total.as_ref(),
                1.0,
                Par::Seq,
            );
            total = next;
        }
        r.copy_from(&total);
        true
    }

    /// Column-wise modified Gram–Schmidt with re-orthogonalisation and deflation.
    fn gram_schmidt_block(
        &mut self,
        at: usize,
        prior: &[f64],
        mut r: MatMut<'_, f64>,
        mut basis_coef: MatMut<'_, f64>,
    ) -> Result<(), SolveError> {
        let b = self.block;
        r.fill(0.0);
        for j in 0..b {
            let cj = at + j;
            let mut projected = prior.get(j).copied().unwrap_or(0.0);
            for _pass in 0..2 {
                for i in 0..j {
                    let ci = at + i;
                    let coef = dot(self.mw.col_as_slice(i), self.v.col_as_slice(cj));
                    axpy_col(&mut self.v, cj, ci, -coef);
                    axpy_col(&mut self.mw, j, i, -coef);
                    r[(i, j)] += coef;
                    projected += coef * coef;
                }
            }
            let nrm2 = dot(self.v.col_as_slice(cj), self.mw.col_as_slice(j)).max(0.0);
            let total = projected + nrm2;
            if total > 0.0 && nrm2.sqrt() > 1e-3 * total.sqrt() {
                let nrm = nrm2.sqrt();
                scale_col(&mut self.v, cj, 1.0 / nrm);
                scale_col(&mut self.mw, j, 1.0 / nrm);
                r[(j, j)] = nrm;
                continue;
            }
            // Heavy cancellation: recompute M·w exactly and orthogonalise once more.
            self.refresh_mass_col(cj);
            let extra = self.reorthogonalize_col(cj, cj);
            for (i, e) in extra.iter().enumerate() {
                if i >= at {
                    r[(i - at, j)] += e;
                } else if basis_coef.nrows() == at {
                    basis_coef[(i, j)] += e;
                }
            }
            let nrm2 = dot(self.v.col_as_slice(cj), self.mw.col_as_slice(j)).max(0.0);
            if total > 0.0 && nrm2.sqrt() > DEFLATION_RATIO * total.sqrt() {
                let nrm = nrm2.sqrt();
                scale_col(&mut self.v, cj, 1.0 / nrm);
                scale_col(&mut self.mw, j, 1.0 / nrm);
                r[(j, j)] = nrm;
            } else {
                // The direction is already in the basis: drop it (R_jj = 0) and continue the
                // Krylov space with a fresh vector in the range of OP.
                self.fresh_direction(cj)?;
            }
        }
        Ok(())
    }

    /// `M v_c` into the block's mass column (`c` lies in the block `at..at + block`).
    fn refresh_mass_col(&mut self, c: usize) {
        self.op.mass(
            self.v.as_ref().subcols(c, 1),
            self.mw.as_mut().subcols_mut(c - self.at, 1),
        );
    }

    /// Two classical Gram–Schmidt passes of column `c` (in the block) against columns
    /// `0..upto`; returns the accumulated coefficients. `M·v_c` is recomputed after each pass.
    fn reorthogonalize_col(&mut self, c: usize, upto: usize) -> Vec<f64> {
        let mut total = vec![0.0; upto];
        if upto == 0 {
            return total;
        }
        let mc = c - self.at;
        for _pass in 0..2 {
            let mut coef = Mat::<f64>::zeros(upto, 1);
            matmul(
                coef.as_mut(),
                Accum::Replace,
                self.v.as_ref().subcols(0, upto).transpose(),
                self.mw.as_ref().subcols(mc, 1),
                1.0,
                Par::Seq,
            );
            let (basis, mut target) = self.v.as_mut().split_at_col_mut(c);
            matmul(
                target.rb_mut().subcols_mut(0, 1),
                Accum::Add,
                basis.rb().subcols(0, upto),
                coef.as_ref(),
                -1.0,
                Par::Seq,
            );
            self.refresh_mass_col(c);
            for (t, cf) in total.iter_mut().zip(coef.col_as_slice(0)) {
                *t += cf;
            }
        }
        total
    }

    /// Puts into column `c` a random vector of the range of OP, M-orthonormal to columns
    /// `0..c`. Fails when the basis already spans the range of OP.
    fn fresh_direction(&mut self, c: usize) -> Result<(), SolveError> {
        let n = self.n;
        let mut x = Mat::zeros(n, 1);
        for i in 0..n {
            x[(i, 0)] = self.rng.next_unit();
        }
        let mut y = Mat::zeros(n, 1);
        self.op.mass(x.as_ref(), y.as_mut());
        self.op.solve_in_place(y.as_mut());
        self.stats.solved_vectors += 1;
        self.v.as_mut().subcols_mut(c, 1).copy_from(&y);
        self.refresh_mass_col(c);
        let mc = c - self.at;
        let before = dot(self.v.col_as_slice(c), self.mw.col_as_slice(mc)).max(0.0);
        self.reorthogonalize_col(c, c);
        self.reorthogonalize_col(c, c);
        let after = dot(self.v.col_as_slice(c), self.mw.col_as_slice(mc)).max(0.0);
        if !above(after, 1e-16 * before) || before == 0.0 {
            return Err(SolveError::NotConverged(format!(
                "the Krylov basis spans the whole range of (K − σM)⁻¹M after {c} vectors \
                 (fewer finite eigenvalues than requested)"
            )));
        }
        let nrm = after.sqrt();
        scale_col(&mut self.v, c, 1.0 / nrm);
        scale_col(&mut self.mw, mc, 1.0 / nrm);
        Ok(())
    }

    /// One block step: `W = OP V_cur`, orthogonalised against the basis, appended.
    fn expand(&mut self) -> Result<(), SolveError> {
        let (b, k) = (self.block, self.k);
        let kb = k + b;
        // W = (K − σM)⁻¹ (M V_cur), written straight into the next block's columns. `mw`
        // still holds M V_cur: V_cur is the block orthonormalised last (`at == k`, kept so by
        // the restart), and its orthonormalisation updated `mw` alongside.
        if self.at == k {
            self.v.as_mut().subcols_mut(kb, b).copy_from(&self.mw);
        } else {
            let t = Instant::now();
            let (left, mut right) = self.v.as_mut().split_at_col_mut(kb);
            self.op
                .mass(left.rb().subcols(k, b), right.rb_mut().subcols_mut(0, b));
            self.stats.mass_time += t.elapsed();
        }
        let t = Instant::now();
        self.op.solve_in_place(self.v.as_mut().subcols_mut(kb, b));
        self.stats.solved_vectors += b;
        self.stats.block_steps += 1;
        self.stats.solve_time += t.elapsed();
        self.at = kb;
        // Classical Gram–Schmidt as matrix products: first against the columns the
        // recurrence couples to (the previous and current blocks; everything right after a
        // restart), then once more against the whole basis 0..kb to keep it orthogonal.
        // Coefficients `Vᵀ (M W)`, with M W recomputed for each pass and once more after.
        let mut hcol = Mat::<f64>::zeros(kb, b);
        for from in [self.local_start, 0] {
            let t = Instant::now();
            self.op
                .mass(self.v.as_ref().subcols(kb, b), self.mw.as_mut());
            self.stats.mass_time += t.elapsed();
            let t = Instant::now();
            let width = kb - from;
            let mut coef = Mat::<f64>::zeros(width, b);
            matmul(
                coef.as_mut(),
                Accum::Replace,
                self.v.as_ref().subcols(from, width).transpose(),
                self.mw.as_ref(),
                1.0,
                Par::Seq,
            );
            let (basis, mut target) = self.v.as_mut().split_at_col_mut(kb);
            matmul(
                target.rb_mut().subcols_mut(0, b),
                Accum::Add,
                basis.rb().subcols(from, width),
                coef.as_ref(),
                -1.0,
                Par::Seq,
            );
            let mut rows = hcol.as_mut().submatrix_mut(from, 0, width, b);
            rows += &coef;
            self.stats.orthogonalization_time += t.elapsed();
        }
        self.local_start = k;
        // M W, then orthonormalisation inside the block.
        let t = Instant::now();
        self.op
            .mass(self.v.as_ref().subcols(kb, b), self.mw.as_mut());
        self.stats.mass_time += t.elapsed();
        let t = Instant::now();
        let prior: Vec<f64> = (0..b)
            .map(|j| (0..kb).map(|i| hcol[(i, j)] * hcol[(i, j)]).sum())
            .collect();
        let mut r = Mat::zeros(b, b);
        self.orthonormalize_block(kb, &prior, r.as_mut(), hcol.as_mut())?;
        // Components along locked vectors are round-off of size ε‖OP‖ (ε/|σ| for rigid modes
        // at a tiny shift): projected out of the basis above, but kept out of H, where they
        // would cap the attainable accuracy of the other pairs at ε θ_max/θ.
        hcol.as_mut().subrows_mut(0, self.locked).fill(0.0);
        self.stats.orthogonalization_time += t.elapsed();
        // H: projection coefficients in rows 0..kb, R below.
        self.h.as_mut().submatrix_mut(0, k, kb, b).copy_from(&hcol);
        self.h.as_mut().submatrix_mut(kb, k, b, b).copy_from(&r);
        self.k = kb;
        Ok(())
    }

    /// Ritz values and residual norms of the current relation; `order` = wanted first.
    fn ritz(&mut self) -> Result<(), SolveError> {
        let t = Instant::now();
        let (k, b, lk) = (self.k, self.block, self.locked);
        let ka = k - lk;
        let hs = Mat::from_fn(ka, ka, |i, j| {
            0.5 * (self.h[(lk + i, lk + j)] + self.h[(lk + j, lk + i)])
        });
        let evd = hs
            .self_adjoint_eigen(Side::Lower)
            .map_err(|e| SolveError::NotConverged(format!("projected eigenproblem: {e:?}")))?;
        // Full Ritz decomposition: locked pairs (identity block) then the active ones.
        let mut theta = self.locked_theta.clone();
        theta.extend((0..ka).map(|i| evd.S()[i]));
        let mut s = Mat::<f64>::zeros(k, k);
        for j in 0..lk {
            s[(j, j)] = 1.0;
        }
        s.as_mut().submatrix_mut(lk, lk, ka, ka).copy_from(evd.U());
        // ‖R · S[k−b..k, j]‖: the residual of Ritz pair j (M-norm); locked pairs: zero.
        let r = self.h.as_ref().submatrix(k, k - b, b, b);
        let mut rs = Mat::<f64>::zeros(b, k);
        matmul(
            rs.as_mut(),
            Accum::Replace,
            r,
            s.as_ref().submatrix(k - b, 0, b, k),
            1.0,
            Par::Seq,
        );
        self.residual = (0..k)
            .map(|j| (0..b).map(|i| rs[(i, j)] * rs[(i, j)]).sum::<f64>().sqrt())
            .collect();
        let mut order: Vec<usize> = (0..k).collect();
        order.sort_by(|&a, &c| theta[c].abs().total_cmp(&theta[a].abs()));
        self.theta = theta;
        self.s = s;
        self.order = order;
        self.stats.projection_time += t.elapsed();
        Ok(())
    }

    /// Active pairs among the first `wanted` that can be locked.
    fn lockable(&self, wanted: usize) -> usize {
        self.order
            .iter()
            .take(wanted)
            .filter(|&&j| {
                j >= self.locked && self.residual[j] <= LOCK_TOLERANCE * self.theta[j].abs()
            })
            .count()
    }

    /// Largest active `|θ|` over the smallest wanted `|θ|`: the dynamic range that limits the
    /// attainable relative accuracy (`ε` times it) while large pairs stay active.
    fn active_range(&self, wanted: usize) -> f64 {
        let active_max = (self.locked..self.k)
            .map(|j| self.theta[j].abs())
            .fold(0.0f64, f64::max);
        let wanted_min = self
            .order
            .iter()
            .take(wanted)
            .map(|&j| self.theta[j].abs())
            .fold(f64::INFINITY, f64::min);
        active_max / wanted_min
    }

    fn converged(&self, target: &Target) -> bool {
        self.order.len() >= target.wanted
            && self.order[..target.wanted]
                .iter()
                .enumerate()
                .all(|(rank, &j)| {
                    let tol = if rank < target.primary {
                        target.tol
                    } else {
                        target.tol_extra.max(target.tol)
                    };
                    self.residual[j] <= tol * self.theta[j].abs()
                })
    }

    /// Thick restart keeping the locked vectors, the wanted Ritz vectors up to `keep` columns in
    /// all, and the residual block; converged wanted pairs are locked on the way.
    fn restart(&mut self, keep: usize, wanted: usize) {
        let t = Instant::now();
        let (n, b, k, lk) = (self.n, self.block, self.k, self.locked);
        // Active pairs to keep, wanted first; the lockable ones go in front.
        let mut chosen: Vec<usize> = self.order.iter().copied().filter(|&j| j >= lk).collect();
        chosen.truncate(keep.saturating_sub(lk).max(1));
        let lock_now = |j: usize, rank: usize| {
            rank < wanted && self.residual[j] <= LOCK_TOLERANCE * self.theta[j].abs()
        };
        let ranks: Vec<usize> = chosen
            .iter()
            .map(|&j| {
                self.order
                    .iter()
                    .position(|&o| o == j)
                    .unwrap_or(usize::MAX)
            })
            .collect();
        let mut newly: Vec<usize> = Vec::new();
        let mut rest: Vec<usize> = Vec::new();
        for (&j, &rank) in chosen.iter().zip(&ranks) {
            if lock_now(j, rank) {
                newly.push(j);
            } else {
                rest.push(j);
            }
        }
        let cols: Vec<usize> = newly.iter().chain(&rest).copied().collect();
        let kept = lk + cols.len();
        let ka = k - lk;
        // Active columns lk..k times the chosen active Ritz vectors.
        let sel = Mat::from_fn(ka, cols.len(), |i, j| self.s[(lk + i, cols[j])]);
        let mut tmp = Mat::zeros(n, cols.len());
        matmul(
            tmp.as_mut(),
            Accum::Replace,
            self.v.as_ref().subcols(lk, ka),
            sel.as_ref(),
            1.0,
            Par::Seq,
        );
        self.v.as_mut().subcols_mut(lk, cols.len()).copy_from(&tmp);
        drop(tmp);
        // Residual block k..k+b moves to kept..kept+b (kept < k, ascending copy is safe).
        for j in 0..b {
            let col = self.v.col_as_slice(k + j).to_vec();
            self.v.col_as_slice_mut(kept + j).copy_from_slice(&col);
        }
        // H = [diag(θ); R S_last] on the kept active columns; locked ones decouple.
        let r = self.h.as_ref().submatrix(k, k - b, b, b).to_owned();
        let mut coupling = Mat::<f64>::zeros(b, cols.len());
        matmul(
            coupling.as_mut(),
            Accum::Replace,
            r.as_ref(),
            sel.as_ref().submatrix(ka - b, 0, b, cols.len()),
            1.0,
            Par::Seq,
        );
        self.h.fill(0.0);
        for (j, &c) in cols.iter().enumerate() {
            self.h[(lk + j, lk + j)] = self.theta[c];
        }
        for j in 0..lk {
            self.h[(j, j)] = self.locked_theta[j];
        }
        for &c in &newly {
            self.locked_theta.push(self.theta[c]);
        }
        let new_lk = lk + newly.len();
        let active_cols = kept - new_lk;
        self.h
            .as_mut()
            .submatrix_mut(kept, new_lk, b, active_cols)
            .copy_from(coupling.as_ref().subcols(newly.len(), active_cols));
        self.locked = new_lk;
        self.k = kept;
        // The residual block (now at `kept`) is the block whose M-product `mw` holds.
        self.at = kept;
        self.local_start = 0;
        self.stats.restarts += 1;
        self.stats.projection_time += t.elapsed();
    }

    /// Iterates until the `target.wanted` Ritz pairs nearest σ have
    /// `‖OP y − θ y‖_M ≤ tol·|θ|` (`tol_extra` beyond the first `primary`). Can be called again
    /// with a tighter target to continue from the current state.
    pub fn run(&mut self, target: &Target, max_restarts: usize) -> Result<(), SolveError> {
        let b = self.block;
        let wanted = target.wanted;
        if self.k >= wanted
            && !self.order.is_empty()
            && self.order.len() == self.k
            && self.converged(target)
        {
            return Ok(());
        }
        let restarts_at_entry = self.stats.restarts;
        loop {
            let keep = ((wanted + self.max_dim) / 2)
                .max(wanted)
                .min(self.max_dim - b);
            // Lock early when large converged pairs (rigid modes at a tiny shift) would
            // otherwise cap the accuracy of the rest (needs a restart to compress the basis).
            let lock_due = self.order.len() == self.k
                && keep + b <= self.k
                && self.lockable(wanted) > 0
                && self.active_range(wanted) > LOCK_RANGE;
            if self.k + b > self.max_dim || lock_due {
                self.restart(keep, wanted);
                if self.stats.restarts - restarts_at_entry > max_restarts {
                    return Err(SolveError::NotConverged(format!(
                        "{wanted} eigenpairs not converged after {max_restarts} restarts \
                         (basis {} vectors, block {b})",
                        self.max_dim
                    )));
                }
            }
            self.expand()?;
            if self.k >= wanted {
                self.ritz()?;
                if self.converged(target) {
                    return Ok(());
                }
            }
        }
    }

    /// The `count` wanted Ritz pairs of the last `run`.
    pub fn ritz_pairs(&self, count: usize) -> RitzPairs {
        let (n, k) = (self.n, self.k);
        let count = count.min(self.order.len());
        let sel = Mat::from_fn(k, count, |i, j| self.s[(i, self.order[j])]);
        let mut y = Mat::zeros(n, count);
        matmul(
            y.as_mut(),
            Accum::Replace,
            self.v.as_ref().subcols(0, k),
            sel.as_ref(),
            1.0,
            Par::Seq,
        );
        let mut mass_vectors = Mat::zeros(n, count);
        self.op.mass(y.as_ref(), mass_vectors.as_mut());
        RitzPairs { mass_vectors }
    }

    /// Ritz values `θ` of the `count` wanted pairs of the last `run`.
    pub fn ritz_values(&self, count: usize) -> Vec<f64> {
        self.order
            .iter()
            .take(count)
            .map(|&j| self.theta[j])
            .collect()
    }
}

/// `a > b`, false for NaN (a NaN norm counts as a failed test).
fn above(a: f64, b: f64) -> bool {
    a.partial_cmp(&b) == Some(std::cmp::Ordering::Greater)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Column `dst` += alpha · column `src` of the same matrix (`src < dst`).
fn axpy_col(m: &mut Mat<f64>, dst: usize, src: usize, alpha: f64) {
    let (left, right) = m.as_mut().split_at_col_mut(dst);
    let (Some(x), Some(d)) = (
        left.rb().col(src).try_as_col_major(),
        right.col_mut(0).try_as_col_major_mut(),
    ) else {
        return;
    };
    for (d, x) in d.as_slice_mut().iter_mut().zip(x.as_slice()) {
        *d += alpha * x;
    }
}

fn scale_col(m: &mut Mat<f64>, c: usize, alpha: f64) {
    for d in m.col_as_slice_mut(c) {
        *d *= alpha;
    }
}
