//! Benchmark of the sparse eigen solver on the Kronecker shell-sparsity pencil
//! (`K = L ⊗ A`, `M = Q ⊗ B`, 6 DOFs per node, one clamped edge), 10 lowest modes.
//!
//! Prints, per size: wall and process CPU time, the phase split (analysis, factorization,
//! iteration with its solve share, refinement, Sturm count), work counters, the accuracy
//! against the closed-form spectrum, and the peak resident memory of that run (`VmHWM`, reset
//! through `/proc/self/clear_refs` between sizes). Then the growth exponent of the wall time
//! (least squares on log t vs log n) and, at one size, the ratio to faer's own
//! `partial_self_adjoint_eigen` (thick-restart Lanczos on `L⁻¹ M L⁻ᵀ`, same factorization).
//!
//! Run: `cargo bench --bench sparse_eigen` (plain `harness = false` main).
//! `SPARSE_BENCH_DOFS=5000,20000` overrides the sizes; `SPARSE_BENCH_PLATES=100,130` adds the
//! real FV16 plate (MITC4, mesh and assembly timed too) at those divisions;
//! `SPARSE_BENCH_BASELINE_DOFS=0` skips the faer comparison; `SPARSE_BENCH_THREADS=2` uses
//! two threads; `SPARSE_BENCH_BLOCK`, `SPARSE_BENCH_BASIS` override the block size and basis;
//! `SPARSE_BENCH_CROSSOVER=4,6,8` times dense against sparse on the plate at those divisions;
//! `SPARSE_BENCH_OVERLAP=1` runs the Sturm factorization beside the iteration (opt-in).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::matrix_free::eigen::{partial_self_adjoint_eigen, partial_self_adjoint_eigen_scratch};
use faer::matrix_free::LinOp;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Col, Conj, Mat, MatMut, MatRef, Par, Side};
use flapmodal::assembly;
use flapmodal::design::Design;
use flapmodal::mesh::Mesh;
use flapmodal::solve::sparse::kronecker::{
    kronecker_eigenvalues, kronecker_shell_pencil, mass_block, stiffness_block, Grid,
};
use flapmodal::solve::sparse::{solve_sparse_with, SparseSolverSettings};
use flapmodal::solve::EigenOptions;
use std::time::Instant;

const MODES: usize = 10;

/// User + system CPU seconds of this process (all threads), from `/proc/self/stat`.
fn process_cpu() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| {
        f.get(i)
            .and_then(|s| s.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (ticks(11) + ticks(12)) / 100.0
}

/// Peak resident set size in MiB (`VmHWM`).
fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

/// Resets `VmHWM` to the current RSS (Linux ≥ 4.0).
fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn env_list(name: &str, default: &[usize]) -> Vec<usize> {
    std::env::var(name)
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| default.to_vec())
}

struct Row {
    n: usize,
    wall: f64,
}

/// The cantilevered FV16 plate (references.md) meshed `div × div` with MITC4 shells, through
/// the library's own mesh and assembly; returns the reduced `K`, `M` and the assembly time.
fn plate(div: usize) -> (SparseColMat<usize, f64>, SparseColMat<usize, f64>, f64) {
    let text = format!(
        r#"{{ "name": "plate{div}", "materials": {{ "steel": {{ "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 8000.0 }} }},
  "points": [[0,0,0],[10,0,0],[10,10,0],[0,10,0]],
  "shells": [ {{ "points": [0,1,2,3], "thickness": 0.05, "material": "steel", "elements": [{div}, {div}] }} ],
  "supports": [ {{ "at": {{ "line": [0, 3] }}, "fixed": ["ux","uy","uz","rx","ry","rz"] }} ] }}"#
    );
    let design = Design::from_json_str(&text, "bench").expect("valid plate");
    let t = Instant::now();
    let mesh = Mesh::generate(&design, "bench").expect("mesh");
    let system = assembly::assemble(&design, &mesh, "bench").expect("assembly");
    let assembly_time = t.elapsed().as_secs_f64();
    let to_faer = |a: &sprs::CsMat<f64>| {
        let n = a.rows();
        let symbolic = faer::sparse::SymbolicSparseColMat::new_checked(
            n,
            a.cols(),
            a.indptr().into_raw_storage().to_vec(),
            None,
            a.indices().to_vec(),
        );
        SparseColMat::new(symbolic, a.data().to_vec())
    };
    (to_faer(&system.k), to_faer(&system.m), assembly_time)
}

/// Dense against sparse solve time (best of three, 10 modes) on the FV16 plate at small
/// divisions: where the automatic choice should switch ([`flapmodal::solve::DENSE_MAX_DOFS`]).
fn dense_sparse_crossover(divisions: &[usize], options: &EigenOptions) {
    use flapmodal::solve::{solve, SolverChoice};
    println!("dense vs sparse, FV16 plate, {MODES} modes, best of 3 solves");
    println!(
        "{:>5} {:>6} {:>9} {:>9} {:>7} {:>9}",
        "div", "DOF", "dense s", "sparse s", "ratio", "max dλ/λ"
    );
    for &div in divisions {
        let text = format!(
            r#"{{ "name": "plate{div}", "materials": {{ "steel": {{ "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 8000.0 }} }},
  "points": [[0,0,0],[10,0,0],[10,10,0],[0,10,0]],
  "shells": [ {{ "points": [0,1,2,3], "thickness": 0.05, "material": "steel", "elements": [{div}, {div}] }} ],
  "supports": [ {{ "at": {{ "line": [0, 3] }}, "fixed": ["ux","uy","uz","rx","ry","rz"] }} ] }}"#
        );
        let design = Design::from_json_str(&text, "bench").expect("valid plate");
        let mesh = Mesh::generate(&design, "bench").expect("mesh");
        let system = assembly::assemble(&design, &mesh, "bench").expect("assembly");
        let time = |choice: SolverChoice| {
            let mut best = f64::INFINITY;
            let mut last = None;
            for _ in 0..3 {
                let t = Instant::now();
                let r = solve(&system.k, &system.m, choice, options);
                best = best.min(t.elapsed().as_secs_f64());
                last = r.ok();
            }
            (best, last)
        };
        let (td, d) = time(SolverChoice::Dense);
        let (ts, sp) = time(SolverChoice::Sparse);
        let diff = match (d, sp) {
            (Some((d, _)), Some((s, _))) => d
                .eigenvalues
                .iter()
                .zip(&s.eigenvalues)
                .map(|(a, b)| ((a - b) / a).abs())
                .fold(0.0, f64::max),
            _ => f64::NAN,
        };
        println!(
            "{:>5} {:>6} {:>9.4} {:>9.4} {:>7.2} {:>9.1e}",
            div,
            system.k.rows(),
            td,
            ts,
            td / ts,
            diff
        );
    }
}

/// One benchmark model: the Kronecker pencil with its closed-form spectrum, or the plate.
enum Case {
    Kronecker(usize),
    Plate(usize),
}

fn main() {
    let sizes = env_list(
        "SPARSE_BENCH_DOFS",
        &[5_000, 20_000, 60_000, 100_000, 150_000, 300_000],
    );
    let plates = env_list("SPARSE_BENCH_PLATES", &[]);
    let baseline_dofs = env_list("SPARSE_BENCH_BASELINE_DOFS", &[20_000]);
    let threads = env_list("SPARSE_BENCH_THREADS", &[1])[0];
    let block = env_list("SPARSE_BENCH_BLOCK", &[]).first().copied();
    let basis = env_list("SPARSE_BENCH_BASIS", &[]).first().copied();
    let settings = SparseSolverSettings {
        threads,
        block_size: block,
        max_basis: basis,
        overlap_sturm: std::env::var("SPARSE_BENCH_OVERLAP").is_ok_and(|v| v == "1"),
        ..Default::default()
    };
    let options = EigenOptions {
        modes: MODES,
        shift: None,
        tolerance: 1e-8,
    };
    println!("sparse shift-invert block Lanczos, {MODES} modes, threads {threads}, block {block:?}, basis {basis:?}");
    println!(
        "{:>9} {:>8} {:>10} {:>7} {:>7} | {:>6} {:>6} {:>6} {:>6} | {:>6} {:>6} {:>6} {:>6} {:>6} | {:>6} {:>6} | {:>5} {:>5} | {:>8} {:>8} {:>6} | {:>7}",
        "model", "DOF", "nnz(L)", "wall s", "cpu s", "asmbly", "analys", "order", "factor", "iter",
        "solves", "ortho", "mass", "proj", "refine", "sturm", "vecs", "rest", "max err",
        "max res", "sturm", "peak MiB"
    );
    let mut rows = Vec::new();
    let cases: Vec<Case> = sizes
        .iter()
        .map(|&d| Case::Kronecker(d))
        .chain(plates.iter().map(|&d| Case::Plate(d)))
        .collect();
    for case in &cases {
        let (label, k, m, exact, assembly_time) = match *case {
            Case::Kronecker(dofs) => {
                let grid = Grid::clamped_square_with_dofs(dofs);
                let (k, m) = kronecker_shell_pencil(&grid, &stiffness_block(), &mass_block(false));
                let exact = kronecker_eigenvalues(&grid, &stiffness_block(), &mass_block(false));
                ("kronecker".to_string(), k, m, Some(exact), f64::NAN)
            }
            Case::Plate(div) => {
                let (k, m, t) = plate(div);
                (format!("plate{div}"), k, m, None, t)
            }
        };
        // Peak of the solve alone, above the resident K and M (assembly excluded).
        reset_peak_rss();
        let base_rss = peak_rss_mib();
        let (t0, c0) = (Instant::now(), process_cpu());
        let result = solve_sparse_with(k.as_ref(), m.as_ref(), &options, &settings);
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), process_cpu() - c0);
        let peak = peak_rss_mib() - base_rss;
        match result {
            Ok((sol, rep)) => {
                let err = exact.map_or(f64::NAN, |exact| {
                    sol.eigenvalues
                        .iter()
                        .zip(&exact)
                        .map(|(c, e)| ((c - e) / e).abs())
                        .fold(0.0, f64::max)
                });
                let res = sol.residuals.iter().cloned().fold(0.0, f64::max);
                let l = &rep.lanczos;
                println!(
                    "{:>9} {:>8} {:>10} {:>7.3} {:>7.3} | {:>6.3} {:>6.3} {:>6.3} {:>6.3} | {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} | {:>6.3} {:>6.3} | {:>5} {:>5} | {:>8.1e} {:>8.1e} {:>6} | {:>7.0}",
                    label,
                    k.nrows(),
                    rep.factor_nonzeros,
                    wall,
                    cpu,
                    assembly_time,
                    rep.analysis.as_secs_f64(),
                    rep.ordering.as_secs_f64(),
                    rep.factorization.as_secs_f64(),
                    rep.iteration.as_secs_f64(),
                    l.solve_time.as_secs_f64(),
                    l.orthogonalization_time.as_secs_f64(),
                    l.mass_time.as_secs_f64(),
                    l.projection_time.as_secs_f64(),
                    rep.refinement.as_secs_f64(),
                    rep.sturm.as_secs_f64(),
                    l.solved_vectors,
                    l.restarts,
                    err,
                    res,
                    format!("{:?}", sol.sturm_check),
                    peak
                );
                if matches!(case, Case::Plate(_)) {
                    let hz: Vec<String> = sol
                        .eigenvalues
                        .iter()
                        .map(|l| format!("{:.4}", l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)))
                        .collect();
                    println!("{:>9} f [Hz] {}", "", hz.join(" "));
                } else {
                    rows.push(Row { n: k.nrows(), wall });
                }
            }
            Err(e) => println!("{:>9} {:>8} failed: {e}", label, k.nrows()),
        }
    }
    if rows.len() >= 2 {
        // Least-squares slope of log(wall) against log(n).
        let xs: Vec<f64> = rows.iter().map(|r| (r.n as f64).ln()).collect();
        let ys: Vec<f64> = rows.iter().map(|r| r.wall.ln()).collect();
        let (mx, my) = (
            xs.iter().sum::<f64>() / xs.len() as f64,
            ys.iter().sum::<f64>() / ys.len() as f64,
        );
        let slope = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x - mx) * (y - my))
            .sum::<f64>()
            / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
        println!("growth exponent of the wall time: t ∝ n^{slope:.2}");
    }
    let crossover = env_list("SPARSE_BENCH_CROSSOVER", &[]);
    if !crossover.is_empty() {
        dense_sparse_crossover(&crossover, &options);
    }
    for &dofs in baseline_dofs.iter().filter(|&&d| d > 0) {
        baseline(dofs, &options, &settings);
    }
}

/// `C = L⁻¹ P M Pᵀ L⁻ᵀ` with `P (K − σM) Pᵀ = L Lᵀ` (supernodal), for faer's Lanczos.
#[derive(Debug)]
struct HalfSolveOperator {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    m: SparseColMat<usize, f64>,
}

impl HalfSolveOperator {
    fn supernodal(
        &self,
    ) -> faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef<'_, usize, f64> {
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(sn) => {
                faer::sparse::linalg::cholesky::supernodal::SupernodalLltRef::new(sn, &self.values)
            }
            SymbolicCholeskyRaw::Simplicial(_) => unreachable!("supernodal forced"),
        }
    }
}

impl LinOp<f64> for HalfSolveOperator {
    fn apply_scratch(&self, rhs_ncols: usize, par: Par) -> StackReq {
        let n = self.symbolic.nrows();
        StackReq::all_of(&[
            faer::linalg::temp_mat_scratch::<f64>(n, rhs_ncols),
            faer::linalg::temp_mat_scratch::<f64>(n, rhs_ncols),
            self.symbolic.solve_in_place_scratch::<f64>(rhs_ncols, par),
        ])
    }
    fn nrows(&self) -> usize {
        self.symbolic.nrows()
    }
    fn ncols(&self) -> usize {
        self.symbolic.nrows()
    }
    fn apply(
        &self,
        mut out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        let n = self.nrows();
        let k = rhs.ncols();
        let Some(perm) = self.symbolic.perm() else {
            unreachable!("AMD ordering present")
        };
        let (fwd, inv) = perm.arrays();
        let ll = self.supernodal();
        let mut y = rhs.to_owned();
        ll.l_transpose_solve_with_conj(Conj::No, y.as_mut(), par, stack);
        // Back to the original ordering, M, and forward again.
        let z = Mat::from_fn(n, k, |i, j| y[(inv[i], j)]);
        let mut w = Mat::zeros(n, k);
        faer::sparse::linalg::matmul::sparse_dense_matmul(
            w.as_mut(),
            faer::Accum::Replace,
            self.m.as_ref(),
            z.as_ref(),
            1.0,
            par,
        );
        let mut u = Mat::from_fn(n, k, |i, j| w[(fwd[i], j)]);
        ll.l_solve_with_conj(Conj::No, u.as_mut(), par, stack);
        out.copy_from(&u);
    }
    fn conj_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        self.apply(out, rhs, par, stack);
    }
}

/// faer's `partial_self_adjoint_eigen` on the same pencil and shift, against ours.
fn baseline(dofs: usize, options: &EigenOptions, settings: &SparseSolverSettings) {
    let grid = Grid::clamped_square_with_dofs(dofs);
    let (k, m) = kronecker_shell_pencil(&grid, &stiffness_block(), &mass_block(false));
    let exact = kronecker_eigenvalues(&grid, &stiffness_block(), &mass_block(false));
    let n = k.nrows();
    let t0 = Instant::now();
    let ours = solve_sparse_with(k.as_ref(), m.as_ref(), options, settings);
    let ours_wall = t0.elapsed().as_secs_f64();
    let sigma = ours.as_ref().map(|(s, _)| s.shift).unwrap_or(-1e-3);

    let t0 = Instant::now();
    let mut trip = Vec::new();
    for (a, w) in [(&k, 1.0), (&m, -sigma)] {
        for j in 0..n {
            let r = a.symbolic().col_range(j);
            for (&i, &v) in a.symbolic().row_idx()[r.clone()].iter().zip(&a.val()[r]) {
                if i >= j {
                    trip.push(Triplet::new(i, j, w * v));
                }
            }
        }
    }
    let Ok(a) = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip) else {
        println!("baseline: assembly failed");
        return;
    };
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    let Ok(symbolic) =
        factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, params)
    else {
        println!("baseline: symbolic failed");
        return;
    };
    let mut values = vec![0.0; symbolic.len_val()];
    let mut mem =
        MemBuffer::new(symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
    if symbolic
        .factorize_numeric_llt(
            &mut values,
            a.as_ref(),
            Side::Lower,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .is_err()
    {
        println!("baseline: factorization failed");
        return;
    }
    let factor_time = t0.elapsed().as_secs_f64();
    let op = HalfSolveOperator {
        symbolic,
        values,
        m: m.clone(),
    };
    // Absolute Ritz tolerance: 10⁻⁸ of the largest μ = 1/(λ₁ − σ).
    let tol = 1e-8 / (exact[0] - sigma);
    let params = faer::matrix_free::eigen::PartialEigenParams::default();
    let mut vecs = Mat::<f64>::zeros(n, MODES);
    let mut vals = vec![0.0; MODES];
    let v0 = Col::<f64>::from_fn(n, |i| 1.0 + ((i * 7919) % 101) as f64 / 101.0);
    let mut mem = MemBuffer::new(partial_self_adjoint_eigen_scratch(
        &op,
        MODES,
        Par::Seq,
        params,
    ));
    let t1 = Instant::now();
    let info = partial_self_adjoint_eigen(
        vecs.as_mut(),
        &mut vals,
        &op,
        v0.as_ref(),
        tol,
        Par::Seq,
        MemStack::new(&mut mem),
        params,
    );
    let lanczos_time = t1.elapsed().as_secs_f64();
    let mut lam: Vec<f64> = vals.iter().map(|mu| sigma + 1.0 / mu).collect();
    lam.sort_by(f64::total_cmp);
    let err = lam
        .iter()
        .zip(&exact)
        .map(|(c, e)| ((c - e) / e).abs())
        .fold(0.0, f64::max);
    let faer_wall = factor_time + lanczos_time;
    println!(
        "baseline at {n} DOF: faer partial_self_adjoint_eigen {faer_wall:.3} s (factorization {factor_time:.3} s, \
         Lanczos {lanczos_time:.3} s, {} converged, max rel err {err:.1e}); this solver {ours_wall:.3} s \
         incl. Sturm check → ratio {:.1}×",
        info.n_converged_eigen,
        faer_wall / ours_wall
    );
}
