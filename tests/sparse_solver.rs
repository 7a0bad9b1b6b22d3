//! Sparse shift-invert Lanczos (`flapmodal::solve::sparse`) on pencils with a known spectrum.
//!
//! Test pencils: `K = L ⊗ A`, `M = Q ⊗ B` with the Q4 Laplacian stiffness `L` and consistent
//! mass `Q` of an element grid and 6 × 6 blocks (6 DOFs per node: the sparsity of a 4-node
//! shell mesh). Reference eigenvalues: `λ = (αx + αy)·β`, with the 1-D linear-element closed
//! form for `α` and a dense 6 × 6 solve for `β` (`kronecker` module); that closed form is itself
//! checked against an independent dense nalgebra solve first. Order: identities (symmetry of
//! the products, `φᵀMφ = I`, residuals, Sturm), then reference numbers, then error paths.

use faer::sparse::{SparseColMat, SymbolicSparseColMat, Triplet};
use faer::Mat;
use flapmodal::solve::sparse::kronecker::{
    block_eigenvalues, kronecker_eigenvalues, kronecker_shell_pencil, mass_block, stiffness_block,
    Grid, GridSupport,
};
use flapmodal::solve::sparse::{solve_sparse, solve_sparse_with, SparseSolverSettings};
use flapmodal::solve::{EigenOptions, EigenSolution, SolveError, SturmCheck};
use nalgebra::{DMatrix, SymmetricEigen};

type Sparse = SparseColMat<usize, f64>;

fn grid(nx: usize, ny: usize, support: GridSupport) -> Grid {
    Grid {
        nx,
        ny,
        lx: 1.0,
        ly: 0.8,
        support,
    }
}

fn pencil(g: &Grid, massless: bool) -> (Sparse, Sparse) {
    kronecker_shell_pencil(g, &stiffness_block(), &mass_block(massless))
}

fn options(modes: usize, shift: Option<f64>) -> EigenOptions {
    EigenOptions {
        modes,
        shift,
        tolerance: 1e-8,
    }
}

fn dense(a: &Sparse) -> DMatrix<f64> {
    let n = a.nrows();
    let mut d = DMatrix::zeros(n, n);
    for j in 0..n {
        let r = a.symbolic().col_range(j);
        for (&i, &v) in a.symbolic().row_idx()[r.clone()].iter().zip(&a.val()[r]) {
            d[(i, j)] += v;
        }
    }
    d
}

/// Independent dense reference (nalgebra): `K = LLᵀ` (K definite), eigenvalues `μ` of
/// `L⁻¹ M L⁻ᵀ`, `λ = 1/μ` for `μ > 0`; ascending.
fn dense_reference(k: &Sparse, m: &Sparse) -> Vec<f64> {
    let kd = dense(k);
    let md = dense(m);
    let l = kd.cholesky().expect("K definite").l();
    let linv = l.clone().try_inverse().expect("invertible factor");
    let c = &linv * md * linv.transpose();
    let c = (&c + c.transpose()) * 0.5;
    let mu = SymmetricEigen::new(c).eigenvalues;
    let mu_max = mu.iter().cloned().fold(0.0, f64::max);
    let mut lam: Vec<f64> = mu
        .iter()
        .filter(|&&x| x > 1e-12 * mu_max)
        .map(|x| 1.0 / x)
        .collect();
    lam.sort_by(f64::total_cmp);
    lam
}

fn mat_mul(a: &Sparse, x: &Mat<f64>) -> Mat<f64> {
    let mut y = Mat::zeros(a.nrows(), x.ncols());
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        y.as_mut(),
        faer::Accum::Replace,
        a.as_ref(),
        x.as_ref(),
        1.0,
        faer::Par::Seq,
    );
    y
}

/// Identities every solution must satisfy: ascending, `φᵀMφ = I`, recomputed residuals equal
/// the reported ones and meet `bound`, Sturm check passed.
fn check_identities(sol: &EigenSolution, k: &Sparse, m: &Sparse, bound: f64) {
    let p = sol.eigenvalues.len();
    assert_eq!(sol.eigenvectors.ncols(), p);
    assert_eq!(sol.residuals.len(), p);
    assert!(
        sol.eigenvalues.windows(2).all(|w| w[0] <= w[1]),
        "ascending"
    );
    let phi = &sol.eigenvectors;
    let mphi = mat_mul(m, phi);
    let kphi = mat_mul(k, phi);
    let gram = phi.transpose() * &mphi;
    for i in 0..p {
        for j in 0..p {
            let expected = if i == j { 1.0 } else { 0.0 };
            assert!(
                (gram[(i, j)] - expected).abs() < 1e-10,
                "φᵀMφ[{i},{j}] = {}",
                gram[(i, j)]
            );
        }
    }
    let scale = (k.val().iter().map(|v| v * v).sum::<f64>()
        / m.val().iter().map(|v| v * v).sum::<f64>())
    .sqrt();
    for j in 0..p {
        let lam = sol.eigenvalues[j];
        let norm =
            |f: &dyn Fn(usize) -> f64| (0..phi.nrows()).map(|i| f(i).powi(2)).sum::<f64>().sqrt();
        let r = norm(&|i| kphi[(i, j)] - lam * mphi[(i, j)]);
        let kn = norm(&|i| kphi[(i, j)]);
        let mn = norm(&|i| mphi[(i, j)]);
        // Definition of the reported residual (module doc, step 5).
        let denom = kn.max(lam.abs() * mn).max(f64::EPSILON.sqrt() * scale * mn);
        let res = r / denom;
        // Reported and recomputed residuals differ only by the rounding of two evaluation
        // orders (KZ·c versus K·(Zc)): within 10 % above 10⁻¹² for elastic modes; a rigid
        // mode's residual is rounding noise itself (Kφ ≈ 0), only the bound applies.
        if lam.abs() > f64::EPSILON.sqrt() * scale {
            assert!(
                (res - sol.residuals[j]).abs() <= 0.1 * res + 1e-12,
                "mode {j}: reported residual {} vs recomputed {res}",
                sol.residuals[j]
            );
        }
        assert!(res <= bound, "mode {j}: residual {res:e} above {bound:e}");
        assert!(
            sol.residuals[j] <= bound,
            "mode {j}: reported residual above {bound:e}"
        );
    }
    assert_eq!(sol.sturm_check, SturmCheck::Passed);
}

fn assert_close(computed: &[f64], reference: &[f64], rel: f64) {
    assert_eq!(computed.len(), reference.len());
    for (i, (c, r)) in computed.iter().zip(reference).enumerate() {
        assert!(
            (c - r).abs() <= rel * r.abs(),
            "eigenvalue {i}: {c} vs reference {r} (rel {:e})",
            ((c - r) / r).abs()
        );
    }
}

#[test]
fn closed_form_spectrum_matches_dense_solve() {
    // The fixture's closed form against an independent dense nalgebra solve of the assembled
    // pencil (4 × 3 clamped grid, 72 DOFs), with and without a massless drilling DOF.
    for massless in [false, true] {
        let g = grid(4, 3, GridSupport::ClampedEdge);
        let (k, m) = pencil(&g, massless);
        let reference = dense_reference(&k, &m);
        let closed = kronecker_eigenvalues(&g, &stiffness_block(), &mass_block(massless));
        assert_eq!(reference.len(), closed.len());
        assert_close(&closed, &reference, 1e-11);
    }
}

#[test]
fn clamped_grid_lowest_modes_match_closed_form() {
    // 14 × 13 clamped grid: 1 176 DOFs. Closed-form reference λ = (αx + αy)β.
    let g = grid(14, 13, GridSupport::ClampedEdge);
    let (k, m) = pencil(&g, false);
    let sol = solve_sparse(k.as_ref(), m.as_ref(), &options(10, None)).unwrap();
    check_identities(&sol, &k, &m, 1e-8);
    let exact = kronecker_eigenvalues(&g, &stiffness_block(), &mass_block(false));
    assert_close(&sol.eigenvalues, &exact[..10], 1e-8);
    assert!(sol.shift < 0.0, "default shift is negative");
}

#[test]
fn perturbed_pencil_matches_dense_reference() {
    // A pencil without Kronecker structure (diagonal congruence D K D, D M D with D varying
    // ±30 % between DOFs, plus a diagonal stiffness term): the reference is the dense nalgebra
    // solve. 10 × 9 clamped grid, 600 DOFs.
    let g = grid(10, 9, GridSupport::ClampedEdge);
    let (k0, m0) = pencil(&g, false);
    let n = k0.nrows();
    let d: Vec<f64> = (0..n)
        .map(|i| 1.0 + 0.3 * ((i as f64) * 0.7).sin())
        .collect();
    let congruence = |a: &Sparse, extra_diag: f64| {
        let mut t = Vec::new();
        for j in 0..n {
            let r = a.symbolic().col_range(j);
            for (&i, &v) in a.symbolic().row_idx()[r.clone()].iter().zip(&a.val()[r]) {
                t.push(Triplet::new(i, j, d[i] * v * d[j]));
            }
            t.push(Triplet::new(j, j, extra_diag * (1.0 + (j % 7) as f64)));
        }
        Sparse::try_new_from_triplets(n, n, &t).unwrap()
    };
    let k = congruence(&k0, 0.01);
    let m = congruence(&m0, 0.0);
    let sol = solve_sparse(k.as_ref(), m.as_ref(), &options(12, None)).unwrap();
    check_identities(&sol, &k, &m, 1e-8);
    let reference = dense_reference(&k, &m);
    assert_close(&sol.eigenvalues, &reference[..12], 1e-8);
}

#[test]
fn free_grid_finds_six_rigid_modes() {
    // Free grid: L has the constant null vector, so λ = 0·β six times (one per block
    // direction), then the elastic modes of the closed form. 12 × 11 grid, 936 DOFs.
    let g = grid(12, 11, GridSupport::Free);
    let (k, m) = pencil(&g, false);
    let sol = solve_sparse(k.as_ref(), m.as_ref(), &options(10, None)).unwrap();
    let exact = kronecker_eigenvalues(&g, &stiffness_block(), &mass_block(false));
    assert!(exact[..6].iter().all(|&l| l == 0.0) && exact[6] > 0.0);
    // Rigid modes: |λ| at round-off relative to the first elastic eigenvalue; their residual
    // is at the rounding floor 64 ε ‖|K||φ|‖ / (√ε ‖K‖_F/‖M‖_F ‖Mφ‖) ≲ 64 √ε ≈ 1e-6.
    for &l in &sol.eigenvalues[..6] {
        assert!(l.abs() < 1e-9 * exact[6], "rigid eigenvalue {l}");
    }
    check_identities(&sol, &k, &m, 1e-6);
    for &r in &sol.residuals[6..] {
        assert!(r <= 1e-8);
    }
    assert_close(&sol.eigenvalues[6..], &exact[6..10], 1e-8);
}

#[test]
fn block_smaller_than_the_rigid_multiplicity_still_finds_all_six() {
    // Block of 2 vectors against the 6-fold λ = 0: a block Krylov space from one start block
    // holds at most 2 copies in exact arithmetic; the others enter through the fresh vectors
    // that replace deflated (converged) directions, and the Sturm count confirms nothing was
    // skipped (the count-mismatch path itself is unit-tested in the solver module).
    let g = grid(12, 11, GridSupport::Free);
    let (k, m) = pencil(&g, false);
    let settings = SparseSolverSettings {
        block_size: Some(2),
        ..Default::default()
    };
    let (sol, _) = solve_sparse_with(k.as_ref(), m.as_ref(), &options(8, None), &settings).unwrap();
    let exact = kronecker_eigenvalues(&g, &stiffness_block(), &mass_block(false));
    check_identities(&sol, &k, &m, 1e-6);
    for &l in &sol.eigenvalues[..6] {
        assert!(l.abs() < 1e-9 * exact[6]);
    }
    assert_close(&sol.eigenvalues[6..], &exact[6..8], 1e-8);
}

#[test]
fn the_overlapped_sturm_count_gives_the_same_solution() {
    // The Sturm factorization beside the iteration changes when the count runs, not what the
    // iteration computes: same pairs, bit for bit, and the same passed check, on a clamped
    // grid (closed-form spectrum, 20 × 18, 2,160 DOFs) and on the free one (six λ = 0).
    for support in [GridSupport::ClampedEdge, GridSupport::Free] {
        let g = grid(20, 18, support);
        let (k, m) = pencil(&g, false);
        let run = |overlap_sturm| {
            let settings = SparseSolverSettings {
                overlap_sturm,
                ..Default::default()
            };
            solve_sparse_with(k.as_ref(), m.as_ref(), &options(10, None), &settings)
                .unwrap()
                .0
        };
        let (plain, overlapped) = (run(false), run(true));
        assert_eq!(plain.eigenvalues, overlapped.eigenvalues);
        assert_eq!(plain.residuals, overlapped.residuals);
        assert_eq!(plain.sturm_check, SturmCheck::Passed);
        assert_eq!(overlapped.sturm_check, SturmCheck::Passed);
    }
}

#[test]
fn square_free_grid_with_double_eigenvalues() {
    // Free square grid with equal sides: αx = αy families give double eigenvalues (x ↔ y
    // symmetry). 11 × 11 elements, lx = ly, 864 DOFs.
    let g = Grid {
        nx: 11,
        ny: 11,
        lx: 1.0,
        ly: 1.0,
        support: GridSupport::Free,
    };
    let (k, m) = pencil(&g, false);
    let sol = solve_sparse(k.as_ref(), m.as_ref(), &options(14, None)).unwrap();
    let exact = kronecker_eigenvalues(&g, &stiffness_block(), &mass_block(false));
    check_identities(&sol, &k, &m, 1e-6);
    assert_close(&sol.eigenvalues[6..], &exact[6..14], 1e-8);
}

#[test]
fn massless_drilling_dofs_give_no_infinite_modes() {
    // Last DOF of every node massless: the pencil keeps only the 5 finite β per grid mode,
    // λ = ∞ never appears, and the TooManyModes bound counts DOFs with mass.
    let g = grid(14, 13, GridSupport::ClampedEdge);
    let (k, m) = pencil(&g, true);
    let beta = block_eigenvalues(&stiffness_block(), &mass_block(true));
    assert_eq!(beta.len(), 5);
    let sol = solve_sparse(k.as_ref(), m.as_ref(), &options(10, None)).unwrap();
    check_identities(&sol, &k, &m, 1e-8);
    let exact = kronecker_eigenvalues(&g, &stiffness_block(), &mass_block(true));
    assert_close(&sol.eigenvalues, &exact[..10], 1e-8);
    let n = k.nrows();
    let err = solve_sparse(k.as_ref(), m.as_ref(), &options(n, None)).unwrap_err();
    assert_eq!(
        err,
        SolveError::TooManyModes {
            requested: n,
            available: n / 6 * 5
        }
    );
}

#[test]
fn free_and_massless_direction_is_an_error() {
    // Free grid with a massless drilling DOF: the constant drilling field u₀ ⊗ e₆ is in the
    // null space of both K and M, so K − σM is singular for every σ.
    let g = grid(8, 7, GridSupport::Free);
    let (k, m) = pencil(&g, true);
    let err = solve_sparse(k.as_ref(), m.as_ref(), &options(6, None)).unwrap_err();
    assert!(
        matches!(err, SolveError::NotPositiveDefinite { .. }),
        "got {err:?}"
    );
}

#[test]
fn shift_inside_the_spectrum_returns_the_nearest_modes() {
    // σ between the 20th and 21st closed-form eigenvalues: K − σM indefinite (Bunch–Kaufman
    // path); the 8 eigenvalues nearest σ, ascending.
    let g = grid(14, 13, GridSupport::ClampedEdge);
    let (k, m) = pencil(&g, false);
    let exact = kronecker_eigenvalues(&g, &stiffness_block(), &mass_block(false));
    let sigma = 0.5 * (exact[19] + exact[20]);
    let sol = solve_sparse(k.as_ref(), m.as_ref(), &options(8, Some(sigma))).unwrap();
    check_identities(&sol, &k, &m, 1e-8);
    let mut nearest = exact.clone();
    nearest.sort_by(|a, b| (a - sigma).abs().total_cmp(&(b - sigma).abs()));
    let mut nearest: Vec<f64> = nearest[..8].to_vec();
    nearest.sort_by(f64::total_cmp);
    assert_close(&sol.eigenvalues, &nearest, 1e-8);
    assert_eq!(sol.shift, sigma);
}

#[test]
fn shift_exactly_at_an_eigenvalue() {
    // σ equal to the closed-form 5th eigenvalue: K − σM is singular up to round-off; the
    // solver must still return it.
    let g = grid(14, 13, GridSupport::ClampedEdge);
    let (k, m) = pencil(&g, false);
    let exact = kronecker_eigenvalues(&g, &stiffness_block(), &mass_block(false));
    let sol = solve_sparse(k.as_ref(), m.as_ref(), &options(3, Some(exact[4]))).unwrap();
    check_identities(&sol, &k, &m, 1e-8);
    assert!(sol
        .eigenvalues
        .iter()
        .any(|&l| (l - exact[4]).abs() <= 1e-8 * exact[4]));
}

#[test]
fn invariant_under_scaling_of_k_and_m() {
    // K → 10⁶ K, M → 10⁻³ M scales every λ by 10⁹ and φ by 10^1.5 (mass normalisation); the
    // default shift follows the scale.
    let g = grid(14, 13, GridSupport::ClampedEdge);
    let (k, m) = pencil(&g, false);
    let scaled = |a: &Sparse, s: f64| {
        Sparse::new(
            a.symbolic().to_owned().unwrap(),
            a.val().iter().map(|v| v * s).collect(),
        )
    };
    let (ks, ms) = (scaled(&k, 1e6), scaled(&m, 1e-3));
    let a = solve_sparse(k.as_ref(), m.as_ref(), &options(6, None)).unwrap();
    let b = solve_sparse(ks.as_ref(), ms.as_ref(), &options(6, None)).unwrap();
    check_identities(&b, &ks, &ms, 1e-8);
    let expected: Vec<f64> = a.eigenvalues.iter().map(|l| l * 1e9).collect();
    assert_close(&b.eigenvalues, &expected, 1e-10);
    assert!((b.shift / a.shift - 1e9).abs() < 1e-3 * 1e9);
}

#[test]
fn small_model_uses_the_dense_path() {
    // 3 × 2 clamped grid, 54 DOFs: fewer than a Krylov basis needs; all 10 lowest from the
    // closed form.
    let g = grid(3, 2, GridSupport::ClampedEdge);
    let (k, m) = pencil(&g, false);
    let (sol, report) = solve_sparse_with(
        k.as_ref(),
        m.as_ref(),
        &options(10, None),
        &Default::default(),
    )
    .unwrap();
    assert!(report.dense_fallback);
    check_identities(&sol, &k, &m, 1e-8);
    let exact = kronecker_eigenvalues(&g, &stiffness_block(), &mass_block(false));
    assert_close(&sol.eigenvalues, &exact[..10], 1e-10);
}

#[test]
fn one_and_two_threads_agree() {
    // One thread or two (parallel dense kernels in the factorization, block solves split by
    // columns): the same pencil and iteration, so only the summation order of the factor's
    // dense updates differs — eigenvalues agree to round-off (1e-12: four orders above double
    // rounding, four below the 1e-8 the solvers are held to).
    let g = grid(14, 13, GridSupport::ClampedEdge);
    let (k, m) = pencil(&g, false);
    let run = |threads| {
        let s = SparseSolverSettings {
            threads,
            ..Default::default()
        };
        solve_sparse_with(k.as_ref(), m.as_ref(), &options(6, None), &s)
            .unwrap()
            .0
    };
    let (a, b) = (run(1), run(2));
    assert_close(&a.eigenvalues, &b.eigenvalues, 1e-12);
    assert_eq!(a.sturm_check, SturmCheck::Passed);
    assert_eq!(b.sturm_check, SturmCheck::Passed);
}

#[test]
fn bad_input_returns_errors() {
    let g = grid(6, 5, GridSupport::ClampedEdge);
    let (k, m) = pencil(&g, false);
    // Empty model.
    let empty = Sparse::new(
        SymbolicSparseColMat::new_checked(0, 0, vec![0], None, vec![]),
        vec![],
    );
    assert_eq!(
        solve_sparse(empty.as_ref(), empty.as_ref(), &options(1, None)).unwrap_err(),
        SolveError::Empty
    );
    // More modes than DOFs with mass.
    let n = k.nrows();
    assert!(matches!(
        solve_sparse(k.as_ref(), m.as_ref(), &options(n + 1, None)).unwrap_err(),
        SolveError::TooManyModes { .. }
    ));
    // NaN entry.
    let mut vals = k.val().to_vec();
    vals[3] = f64::NAN;
    let knan = Sparse::new(k.symbolic().to_owned().unwrap(), vals);
    assert_eq!(
        solve_sparse(knan.as_ref(), m.as_ref(), &options(3, None)).unwrap_err(),
        SolveError::NonFinite
    );
    // One triangle only.
    let mut t = Vec::new();
    for j in 0..n {
        let r = k.symbolic().col_range(j);
        for (&i, &v) in k.symbolic().row_idx()[r.clone()].iter().zip(&k.val()[r]) {
            if i >= j {
                t.push(Triplet::new(i, j, v));
            }
        }
    }
    let klow = Sparse::try_new_from_triplets(n, n, &t).unwrap();
    assert!(matches!(
        solve_sparse(klow.as_ref(), m.as_ref(), &options(3, None)).unwrap_err(),
        SolveError::InvalidInput(_)
    ));
    // Size mismatch.
    let g2 = grid(5, 5, GridSupport::ClampedEdge);
    let (_, m2) = pencil(&g2, false);
    assert!(matches!(
        solve_sparse(k.as_ref(), m2.as_ref(), &options(3, None)).unwrap_err(),
        SolveError::InvalidInput(_)
    ));
    // Bad options.
    let bad_tol = EigenOptions {
        modes: 3,
        shift: None,
        tolerance: 0.0,
    };
    assert!(matches!(
        solve_sparse(k.as_ref(), m.as_ref(), &bad_tol).unwrap_err(),
        SolveError::InvalidInput(_)
    ));
    assert!(matches!(
        solve_sparse(k.as_ref(), m.as_ref(), &options(3, Some(f64::NAN))).unwrap_err(),
        SolveError::InvalidInput(_)
    ));
    // Zero modes: an empty, valid solution.
    let sol = solve_sparse(k.as_ref(), m.as_ref(), &options(0, None)).unwrap();
    assert!(sol.eigenvalues.is_empty());
    assert_eq!(sol.eigenvectors.nrows(), n);
}

#[test]
fn agrees_with_the_dense_solver() {
    // Same pencil through `solve::dense` (full dense shift-invert reduction): the eigenvalues
    // agree to 1e-8 relative; massless drilling DOFs included.
    let g = grid(9, 8, GridSupport::ClampedEdge);
    let (k, m) = pencil(&g, true);
    let sparse = solve_sparse(k.as_ref(), m.as_ref(), &options(8, None)).unwrap();
    let dense =
        flapmodal::solve::dense::solve_dense(k.as_ref(), m.as_ref(), &options(8, None)).unwrap();
    assert_close(&sparse.eigenvalues, &dense.eigenvalues, 1e-8);
    // One residual definition (solve/mod.rs) for both paths: each path's reported residuals
    // equal `solve::residuals` recomputed independently from K, M and the returned pairs (to
    // the round-off of the residual itself: 1e-12 absolute, a thousand times below the 1e-8
    // tolerance). The sparse path uses the default shift; the dense one factors this clamped
    // (positive definite) K unshifted (solve/dense.rs).
    assert_eq!(dense.shift, 0.0);
    assert_eq!(
        sparse.shift,
        flapmodal::solve::default_shift(k.as_ref(), m.as_ref()).unwrap()
    );
    for sol in [&sparse, &dense] {
        let again = flapmodal::solve::residuals(
            k.as_ref(),
            m.as_ref(),
            &sol.eigenvalues,
            sol.eigenvectors.as_ref(),
        );
        for (r, q) in sol.residuals.iter().zip(&again) {
            assert!(
                *r <= 1e-8 && (r - q).abs() <= 1e-12,
                "residual {r:e} vs recomputed {q:e}"
            );
        }
    }
}
