//! Shift-invert Arnoldi on the linearised quadratic pencil `(λ²M + λC + K*)φ = 0`, with real
//! sparse M, C and a complex stiffness `K* = K + iK_η` (hysteretic loss factors): the full
//! complex-mode solve for models too large for the dense linearisation of [`super::quadratic`].
//!
//! **Linearisation** (Tisseur & Meerbergen, *The quadratic eigenvalue problem*, SIAM Rev. 43,
//! 2001, §3.4, first companion form): with `z = [φ; λφ]`,
//! ```text
//! A z = λ B z,   A = [ 0   I ],   B = [ I  0 ]
//!                    [ −K* −C ]        [ 0  M ]
//! ```
//! Shift-and-invert about a complex shift σ gives the operator `T = (A − σB)⁻¹B`, whose
//! eigenvalues `θ = 1/(λ − σ)` are largest for the roots nearest σ. `T` is never formed: for
//! `[u; v]`, `T[u; v] = [x; u + σx]` with `P(σ)x = −(Mv + (C + σM)u)` and
//! `P(σ) = σ²M + σC + K*` — one complex sparse LU of the n × n matrix `P(σ)` per shift (faer's
//! supernodal LU), a forward and back substitution per Arnoldi step. The second block is scaled
//! by `1/|σ|` (a diagonal similarity, same θ) so that both halves of z carry comparable weight.
//!
//! **Hysteretic damping.** With `K_η ≠ 0` the pencil is complex and its roots are not
//! conjugate pairs: the roots of `λ²M + K*` are `±i√μ`, μ the eigenvalues of `K*φ = μMφ`, and
//! only the one with `Im λ > 0` decays (the mirror `−i√μ` grows in time). The linearisation is
//! therefore done in complex arithmetic throughout (no real Arnoldi with conjugate pairs), and
//! the shifts lie on the positive imaginary axis, nearest the physical roots; roots with
//! `Im λ < 0` that the Krylov space still resolves are returned and discarded by the caller.
//!
//! **Shifts.** Placed along the positive imaginary axis at the wanted modes' undamped angular
//! frequencies ([`imaginary_axis_shifts`]): consecutive target frequencies are grouped (at most
//! [`ROOTS_PER_SHIFT`] per group, and a group spans at most a factor [`GROUP_SPAN`] in
//! frequency), one shift `σ = iω̄` per group at the group's mean frequency. σ is never 0, so a
//! singular K (rigid modes, mechanisms) needs no special care: `P(iω) = K* − ω²M + iωC` is
//! regular unless iω is itself a root, in which case the shift is moved by a relative 10⁻³ and
//! the factorization repeated.
//!
//! **Arnoldi.** Each shift runs an Arnoldi process with full (classical Gram–Schmidt, twice)
//! reorthogonalisation from a fixed pseudo-random start (so results repeat run to run), and
//! grows the basis without restarts until the `count + 2` Ritz values of largest |θ| meet
//! `‖Tx − θx‖ ≤ tol·|θ|` (the Arnoldi residual estimate `|h_{j+1,j} y_j|`), or the basis
//! reaches [`MAX_BASIS`] or the whole space. Converged Ritz pairs of all shifts are merged:
//! a root is taken from the shift nearest it (its cell), where shift-invert resolves it best; a
//! copy found by a farther shift (within 10⁻⁴|λ|, less accurate there) is dropped. Each Ritz
//! value is refined by the two-sided (complex-symmetric) Rayleigh quotient of its vector
//! ([`refine`]), and roots of
//! one shift are never merged (repeated roots stay repeated). The caller measures every
//! reported root's backward error in the full model.

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{c64, Mat};
use sprs::CsMat;

use super::quadratic::QuadraticEigen;
use super::SolveError;

/// Most wanted roots one shift is asked to resolve.
pub const ROOTS_PER_SHIFT: usize = 6;

/// Largest ratio of the highest to the lowest target frequency of one shift's group.
pub const GROUP_SPAN: f64 = 2.0;

/// Largest Arnoldi basis per shift.
pub const MAX_BASIS: usize = 120;

/// Relative Ritz residual a root must meet.
pub const TOLERANCE: f64 = 1e-11;

/// Relative distance under which two roots of different shifts are one root when the kept one
/// lies in its own shift's cell (nearest that shift).
const SAME_ROOT_IN_CELL: f64 = 1e-8;

/// The same for a root found only by a farther shift, which resolves it less accurately.
const SAME_ROOT_OUT_OF_CELL: f64 = 1e-4;

struct Candidate {
    lambda: c64,
    shift: usize,
    phi: Vec<c64>,
    in_cell: bool,
}

/// What one shift did (for reports and benchmarks).
#[derive(Debug, Clone, PartialEq)]
pub struct ShiftRun {
    /// The shift σ (1/s).
    pub shift: c64,
    /// Target roots of the group.
    pub targets: usize,
    /// Final Arnoldi basis size.
    pub basis: usize,
    /// Converged Ritz pairs kept from this shift.
    pub converged: usize,
}

/// The merged roots of all shifts.
#[derive(Debug, Clone)]
pub struct ArnoldiRoots {
    /// Roots and their φ (unit 2-norm), unordered.
    pub roots: QuadraticEigen,
    pub shifts: Vec<ShiftRun>,
}

/// Groups of target angular frequencies (ascending, > 0) and one shift `iω̄` per group:
/// `(ω̄, number of targets)`.
pub fn imaginary_axis_shifts(targets: &[f64]) -> Vec<(f64, usize)> {
    let mut sorted: Vec<f64> = targets
        .iter()
        .copied()
        .filter(|w| w.is_finite() && *w > 0.0)
        .collect();
    sorted.sort_by(f64::total_cmp);
    let mut groups: Vec<Vec<f64>> = Vec::new();
    for w in sorted {
        match groups.last_mut() {
            Some(g) if g.len() < ROOTS_PER_SHIFT && w <= GROUP_SPAN * g[0] => g.push(w),
            _ => groups.push(vec![w]),
        }
    }
    groups
        .into_iter()
        .map(|g| (g.iter().sum::<f64>() / g.len() as f64, g.len()))
        .collect()
}

/// `y += a · A x` for a real CSC matrix A (sprs) and complex x.
fn add_product(y: &mut [c64], a: &CsMat<f64>, x: &[c64], scale: c64) {
    for (j, col) in a.outer_iterator().enumerate() {
        let xj = x[j] * scale;
        if xj == c64::new(0.0, 0.0) {
            continue;
        }
        for (i, &v) in col.iter() {
            y[i] += xj * v;
        }
    }
}

/// The complex sparse matrix `σ²M + σC + K + iK_η`.
fn pencil_at(
    m: &CsMat<f64>,
    c: &CsMat<f64>,
    k: &CsMat<f64>,
    k_loss: Option<&CsMat<f64>>,
    sigma: c64,
) -> Result<SparseColMat<usize, c64>, SolveError> {
    let n = k.rows();
    let mut t: Vec<Triplet<usize, usize, c64>> =
        Vec::with_capacity(k.nnz() + m.nnz() + c.nnz() + k_loss.map_or(0, |a| a.nnz()));
    let s2 = sigma * sigma;
    for (v, (i, j)) in k.iter() {
        t.push(Triplet::new(i, j, c64::new(*v, 0.0)));
    }
    for (v, (i, j)) in m.iter() {
        t.push(Triplet::new(i, j, s2 * *v));
    }
    for (v, (i, j)) in c.iter() {
        t.push(Triplet::new(i, j, sigma * *v));
    }
    if let Some(kl) = k_loss {
        for (v, (i, j)) in kl.iter() {
            t.push(Triplet::new(i, j, c64::new(0.0, *v)));
        }
    }
    SparseColMat::<usize, c64>::try_new_from_triplets(n, n, &t)
        .map_err(|e| SolveError::InvalidInput(format!("P(σ): {e:?}")))
}

fn finite(x: &[c64]) -> bool {
    x.iter().all(|z| z.re.is_finite() && z.im.is_finite())
}

fn cdot(a: &[c64], b: &[c64]) -> c64 {
    // aᴴ b
    a.iter()
        .zip(b)
        .fold(c64::new(0.0, 0.0), |s, (x, y)| s + x.conj() * *y)
}

fn norm(a: &[c64]) -> f64 {
    a.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt()
}

/// Deterministic start vector (a linear congruential sequence in [−1, 1]).
fn start_vector(len: usize) -> Vec<c64> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    (0..len).map(|_| c64::new(next(), next())).collect()
}

/// The roots of `(λ²M + λC + K + iK_η)φ = 0` nearest the imaginary-axis shifts placed at the
/// target angular frequencies `targets` (rad/s).
pub fn quadratic_eigen_arnoldi(
    m: &CsMat<f64>,
    c: &CsMat<f64>,
    k: &CsMat<f64>,
    k_loss: Option<&CsMat<f64>>,
    targets: &[f64],
) -> Result<ArnoldiRoots, SolveError> {
    let n = k.rows();
    if n == 0 {
        return Err(SolveError::Empty);
    }
    let all_finite = |a: &CsMat<f64>| a.data().iter().all(|v| v.is_finite());
    if !all_finite(m) || !all_finite(c) || !all_finite(k) || !k_loss.map_or(true, all_finite) {
        return Err(SolveError::NonFinite);
    }
    let shifts = imaginary_axis_shifts(targets);
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut runs = Vec::new();
    let mut sigmas = Vec::new();
    for &(omega, count) in &shifts {
        let (sigma, lu) = factor_near(m, c, k, k_loss, omega)?;
        let found = arnoldi_at(m, c, &lu, sigma, n, count + 2)?;
        let id = runs.len();
        runs.push(ShiftRun {
            shift: sigma,
            targets: count,
            basis: found.basis,
            converged: 0,
        });
        sigmas.push(sigma);
        for (ritz, _, phi) in found.pairs {
            let lambda = refine(m, c, k, k_loss, &phi, ritz);
            candidates.push(Candidate {
                lambda,
                shift: id,
                phi,
                in_cell: false,
            });
        }
    }
    // A root is resolved best by the shift nearest it (its "cell"); a root found by a farther
    // shift is kept only when no nearer shift found it.
    for cand in &mut candidates {
        let own = (cand.lambda - sigmas[cand.shift]).norm();
        cand.in_cell = sigmas
            .iter()
            .all(|s| (cand.lambda - *s).norm() >= own * (1.0 - 1e-12));
    }
    candidates.sort_by(|a, b| {
        b.in_cell
            .cmp(&a.in_cell)
            .then(a.shift.cmp(&b.shift))
            .then(a.lambda.norm().total_cmp(&b.lambda.norm()))
            .then(a.lambda.im.total_cmp(&b.lambda.im))
    });
    let mut accepted: Vec<Candidate> = Vec::new();
    for cand in candidates {
        let tol = if cand.in_cell {
            SAME_ROOT_IN_CELL
        } else {
            SAME_ROOT_OUT_OF_CELL
        } * cand.lambda.norm();
        let duplicate = accepted
            .iter()
            .any(|a| a.shift != cand.shift && (a.lambda - cand.lambda).norm() <= tol);
        if !duplicate {
            runs[cand.shift].converged += 1;
            accepted.push(cand);
        }
    }
    let values: Vec<c64> = accepted.iter().map(|a| a.lambda).collect();
    let vectors: Vec<Vec<c64>> = accepted.into_iter().map(|a| a.phi).collect();
    let vectors = Mat::<c64>::from_fn(n, values.len(), |i, j| vectors[j][i]);
    Ok(ArnoldiRoots {
        roots: QuadraticEigen { values, vectors },
        shifts: runs,
    })
}

/// The root nearest the Ritz value `ritz` of the scalar quadratic `φᵀP(λ)φ = 0`
/// (`φᵀ`, not `φᴴ`): M, C and K* are complex symmetric, so `φ̄` is the left eigenvector and this
/// two-sided Rayleigh quotient has an error of the order of the residual squared (Lancaster,
/// *Lambda-matrices and vibrating systems*, 1966, §7.4). Kept only as a refinement: when the
/// quotient's root moves by more than 10⁻⁶|λ| (a nearly isotropic φ, φᵀMφ ≈ 0), the Ritz value
/// stays.
fn refine(
    m: &CsMat<f64>,
    c: &CsMat<f64>,
    k: &CsMat<f64>,
    k_loss: Option<&CsMat<f64>>,
    phi: &[c64],
    ritz: c64,
) -> c64 {
    let n = phi.len();
    let form = |a: &CsMat<f64>| {
        let mut y = vec![c64::new(0.0, 0.0); n];
        add_product(&mut y, a, phi, c64::new(1.0, 0.0));
        phi.iter()
            .zip(&y)
            .fold(c64::new(0.0, 0.0), |s, (x, y)| s + *x * *y)
    };
    let (a, b) = (form(m), form(c));
    let mut q = form(k);
    if let Some(kl) = k_loss {
        q += c64::new(0.0, 1.0) * form(kl);
    }
    if a.norm() == 0.0 {
        return ritz;
    }
    let disc = (b * b - c64::new(4.0, 0.0) * a * q).sqrt();
    let two_a = c64::new(2.0, 0.0) * a;
    let roots = [(-b + disc) / two_a, (-b - disc) / two_a];
    let best = if (roots[0] - ritz).norm() <= (roots[1] - ritz).norm() {
        roots[0]
    } else {
        roots[1]
    };
    if best.re.is_finite() && best.im.is_finite() && (best - ritz).norm() <= 1e-6 * ritz.norm() {
        best
    } else {
        ritz
    }
}

/// The LU of `P(σ)` at `σ = iω`, moved by a relative 10⁻³ (up to four times) when iω is a root.
fn factor_near(
    m: &CsMat<f64>,
    c: &CsMat<f64>,
    k: &CsMat<f64>,
    k_loss: Option<&CsMat<f64>>,
    omega: f64,
) -> Result<(c64, faer::sparse::linalg::solvers::Lu<usize, c64>), SolveError> {
    let n = k.rows();
    let probe = start_vector(n);
    let mut last = String::new();
    for attempt in 0..5 {
        let sigma = c64::new(0.0, omega * (1.0 + 1e-3 * attempt as f64));
        let p = pencil_at(m, c, k, k_loss, sigma)?;
        match p.sp_lu() {
            Ok(lu) => {
                let b = Mat::<c64>::from_fn(n, 1, |i, _| probe[i]);
                let x = lu.solve(&b);
                if finite(x.col_as_slice(0)) {
                    return Ok((sigma, lu));
                }
                last = "the solution is not finite".to_string();
            }
            Err(e) => last = format!("{e:?}"),
        }
    }
    Err(SolveError::NotConverged(format!(
        "P(σ) is singular near σ = {omega:e}i: {last}"
    )))
}

struct ShiftResult {
    /// (λ, Ritz residual relative to |θ|, φ of unit norm).
    pairs: Vec<(c64, f64, Vec<c64>)>,
    basis: usize,
}

/// One shift's Arnoldi process; returns the converged Ritz pairs among the `wanted` nearest σ
/// (all converged pairs when the space is exhausted).
fn arnoldi_at(
    m: &CsMat<f64>,
    c: &CsMat<f64>,
    lu: &faer::sparse::linalg::solvers::Lu<usize, c64>,
    sigma: c64,
    n: usize,
    wanted: usize,
) -> Result<ShiftResult, SolveError> {
    let dim = 2 * n;
    let scale = sigma.norm();
    let max_basis = MAX_BASIS.max(2 * wanted + 10).min(dim);
    // T[u; w] with w = v/|σ|: x = −P(σ)⁻¹(M v + (C + σM)u), result [x; (u + σx)/|σ|].
    let apply = |z: &[c64]| -> Result<Vec<c64>, SolveError> {
        let (u, w) = z.split_at(n);
        let mut rhs = vec![c64::new(0.0, 0.0); n];
        add_product(&mut rhs, m, w, c64::new(-scale, 0.0));
        add_product(&mut rhs, c, u, c64::new(-1.0, 0.0));
        add_product(&mut rhs, m, u, -sigma);
        let b = Mat::<c64>::from_fn(n, 1, |i, _| rhs[i]);
        let x = lu.solve(&b);
        let x = x.col_as_slice(0);
        if !finite(x) {
            return Err(SolveError::NonFinite);
        }
        let mut out = Vec::with_capacity(dim);
        out.extend_from_slice(x);
        out.extend((0..n).map(|i| (u[i] + sigma * x[i]) / scale));
        Ok(out)
    };
    // Start from T applied to a pseudo-random vector: removes the infinite roots (λ = ∞,
    // massless DOFs) from the start.
    let mut v0 = apply(&start_vector(dim))?;
    let nv = norm(&v0);
    if nv == 0.0 {
        return Err(SolveError::NotConverged("zero Krylov start vector".into()));
    }
    v0.iter_mut().for_each(|z| *z /= nv);
    let mut basis: Vec<Vec<c64>> = vec![v0];
    // h[j] is column j of the Hessenberg matrix (length j + 2).
    let mut h: Vec<Vec<c64>> = Vec::new();
    let mut exhausted = false;
    let mut pairs = Vec::new();
    loop {
        let j = basis.len() - 1;
        let mut w = apply(&basis[j])?;
        let mut col = vec![c64::new(0.0, 0.0); j + 2];
        for _ in 0..2 {
            for (i, b) in basis.iter().enumerate() {
                let a = cdot(b, &w);
                col[i] += a;
                for (wr, br) in w.iter_mut().zip(b) {
                    *wr -= a * *br;
                }
            }
        }
        let beta = norm(&w);
        col[j + 1] = c64::new(beta, 0.0);
        h.push(col);
        let size = j + 1;
        let hnorm = h
            .iter()
            .flat_map(|c| c.iter())
            .map(|z| z.norm_sqr())
            .sum::<f64>()
            .sqrt();
        if beta <= 1e-14 * hnorm || size == dim {
            exhausted = true;
        } else {
            w.iter_mut().for_each(|z| *z /= beta);
            basis.push(w);
        }
        let check = exhausted || size >= max_basis || (size >= wanted + 2 && size % 4 == 0);
        if check {
            let hm = Mat::<c64>::from_fn(size, size, |r, q| {
                if r < h[q].len() {
                    h[q][r]
                } else {
                    c64::new(0.0, 0.0)
                }
            });
            let eig = hm.eigen().map_err(|e| {
                SolveError::NotConverged(format!("Arnoldi Hessenberg eigen solver: {e:?}"))
            })?;
            let (s, y) = (eig.S(), eig.U());
            let mut order: Vec<usize> = (0..size).collect();
            order.sort_by(|&a, &b| s[b].norm().total_cmp(&s[a].norm()).then(a.cmp(&b)));
            let h_last = if exhausted { 0.0 } else { beta };
            let resid = |i: usize| -> f64 {
                let ynorm = (0..size).map(|r| y[(r, i)].norm_sqr()).sum::<f64>().sqrt();
                h_last * y[(size - 1, i)].norm() / (ynorm * s[i].norm().max(f64::MIN_POSITIVE))
            };
            let top = order.len().min(wanted);
            let all = order[..top].iter().all(|&i| resid(i) <= TOLERANCE);
            if all || exhausted || size >= max_basis {
                for &i in &order {
                    let theta = s[i];
                    let r = resid(i);
                    if theta.norm() == 0.0 || r > TOLERANCE.sqrt() {
                        continue;
                    }
                    if !exhausted && r > TOLERANCE && !order[..top].contains(&i) {
                        continue;
                    }
                    // φ: the first half of V y.
                    let mut phi = vec![c64::new(0.0, 0.0); n];
                    for (q, b) in basis.iter().take(size).enumerate() {
                        let yq = y[(q, i)];
                        for (p, br) in phi.iter_mut().zip(&b[..n]) {
                            *p += yq * *br;
                        }
                    }
                    let pn = norm(&phi);
                    if pn == 0.0 {
                        continue;
                    }
                    phi.iter_mut().for_each(|z| *z /= pn);
                    pairs.push((sigma + c64::new(1.0, 0.0) / theta, r, phi));
                }
                return Ok(ShiftResult { pairs, basis: size });
            }
        }
    }
}
