//! Direct solution `(K − ω²M + iωC + iK_η) Q = F` at each frequency: one complex sparse matrix
//! on the union pattern of K, M, C_d and K_η, a sparse LU (faer, partial pivoting; the
//! matrix is complex symmetric, not Hermitian, so Cholesky does not apply) whose symbolic
//! analysis is computed once and shared by every frequency.

use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{Pair, SparseColMat, SymbolicSparseColMat};
use faer::{c64, Conj, Mat};

use super::HarmonicModel;
use crate::error::Error;

/// The coefficient multiplying one source matrix at angular frequency ω.
#[derive(Clone, Copy)]
enum Source {
    /// K: `1 + iωβ`.
    Stiffness,
    /// M: `−ω² + iωα`.
    Mass,
    /// C_d (dashpots, joint dampers, component modal damping): `iω`.
    Damper,
    /// K_η: `i`.
    Loss,
}

/// The response DOFs at every frequency (Hz), `[frequency][response]`.
pub(super) fn solve(
    model: &HarmonicModel<'_>,
    frequencies: &[f64],
    file: &str,
) -> Result<Vec<Vec<c64>>, Error> {
    let n = model.system.reduction.reduced_dofs();
    let mut pairs = Vec::new();
    let mut entries: Vec<(Source, f64)> = Vec::new();
    let mut add = |a: &sprs::CsMat<f64>, s: Source| {
        for (v, (i, j)) in a.iter() {
            pairs.push(Pair::new(i, j));
            entries.push((s, *v));
        }
    };
    add(&model.system.k, Source::Stiffness);
    add(&model.system.m, Source::Mass);
    if let Some(c) = &model.damping.c_discrete {
        add(c, Source::Damper);
    }
    if let Some(c) = &model.damping.c_component {
        add(c, Source::Damper);
    }
    if let Some(k) = &model.damping.k_loss {
        add(k, Source::Loss);
    }
    let creation = |e: faer::sparse::CreationError| {
        Error::invalid(
            file,
            "harmonic",
            format!("the dynamic stiffness matrix cannot be formed: {e:?}"),
        )
    };
    let (symbolic, argsort) =
        SymbolicSparseColMat::<usize>::try_new_from_indices(n, n, &pairs).map_err(creation)?;
    let symbolic_lu = SymbolicLu::try_new(symbolic.as_ref()).map_err(|e| {
        Error::invalid(
            file,
            "harmonic",
            format!("the sparse LU analysis failed: {e:?}"),
        )
    })?;
    let (alpha, beta) = model.rayleigh.map_or((0.0, 0.0), |r| (r.alpha, r.beta));
    super::per_frequency(frequencies, |hz| {
        let w = 2.0 * std::f64::consts::PI * hz;
        let coefficient = |s: Source| match s {
            Source::Stiffness => c64::new(1.0, w * beta),
            Source::Mass => c64::new(-w * w, w * alpha),
            Source::Damper => c64::new(0.0, w),
            Source::Loss => c64::new(0.0, 1.0),
        };
        let values: Vec<c64> = entries.iter().map(|&(s, v)| coefficient(s) * v).collect();
        let a = SparseColMat::<usize, c64>::new_from_argsort(symbolic.clone(), &argsort, &values)
            .map_err(|e| {
            Error::invalid(
                file,
                "harmonic",
                format!("out of memory forming the dynamic stiffness: {e:?}"),
            )
        })?;
        let lu = Lu::try_new_with_symbolic(symbolic_lu.clone(), a.as_ref()).map_err(|e| {
            Error::invalid(
                file,
                "harmonic",
                format!(
                    "the dynamic stiffness K − ω²M + iωC is singular at {hz} Hz ({e:?}): an undamped natural frequency lies on the grid, or the structure is free and undamped"
                ),
            )
        })?;
        let mut rhs = Mat::<c64>::from_fn(n, 1, |i, _| c64::new(model.load[i], 0.0));
        lu.solve_in_place_with_conj(Conj::No, rhs.as_mut());
        let q: Vec<c64> = (0..n).map(|i| rhs[(i, 0)]).collect();
        Ok(super::pick(&model.rows, &q))
    })
}
