//! Modal assurance criterion (Allemang & Brown 1982):
//! `MAC(a, b) = (φₐᵀ φ_b)² / ((φₐᵀ φₐ)(φ_bᵀ φ_b))`, 1 for parallel shapes, 0 for orthogonal ones.
//!
//! For complex shapes (non-proportional damping) the complex MAC
//! `|ψₐᴴψ_b|² / ((ψₐᴴψₐ)(ψ_bᴴψ_b))` ([`complex_mac`]; Allemang 2003, §4): invariant under a
//! complex scaling of either shape, so the phase normalisation does not matter; for real shapes
//! it is the MAC above.
//!
//! Computed on nodal translations only, as in test–analysis correlation: rotations carry other
//! units and would weight the comparison by the mesh size.

use crate::element::DOFS_PER_NODE;

/// MAC of two full-DOF shapes on the same node numbering (translations only).
pub fn mac(a: &[f64], b: &[f64]) -> f64 {
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        if i % DOFS_PER_NODE < 3 {
            ab += x * y;
            aa += x * x;
            bb += y * y;
        }
    }
    if aa > 0.0 && bb > 0.0 {
        (ab * ab / (aa * bb)).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// MAC matrix: rows are the shapes of `a`, columns those of `b`.
pub fn mac_matrix(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<Vec<f64>> {
    a.iter()
        .map(|x| b.iter().map(|y| mac(x, y)).collect())
        .collect()
}

/// Complex MAC of two full-DOF complex shapes given as (real, imaginary) parts on the same node
/// numbering (translations only).
pub fn complex_mac(a: (&[f64], &[f64]), b: (&[f64], &[f64])) -> f64 {
    let (mut re, mut im, mut aa, mut bb) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..a.0.len().min(b.0.len()) {
        if i % DOFS_PER_NODE < 3 {
            let (ar, ai, br, bi) = (a.0[i], a.1[i], b.0[i], b.1[i]);
            // conj(a) b
            re += ar * br + ai * bi;
            im += ar * bi - ai * br;
            aa += ar * ar + ai * ai;
            bb += br * br + bi * bi;
        }
    }
    if aa > 0.0 && bb > 0.0 {
        ((re * re + im * im) / (aa * bb)).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Complex MAC matrix: rows are the shapes of `a`, columns those of `b`, each (real, imaginary).
pub fn complex_mac_matrix(a: &[(Vec<f64>, Vec<f64>)], b: &[(Vec<f64>, Vec<f64>)]) -> Vec<Vec<f64>> {
    a.iter()
        .map(|x| {
            b.iter()
                .map(|y| complex_mac((&x.0, &x.1), (&y.0, &y.1)))
                .collect()
        })
        .collect()
}
