//! Finite elements: element matrices in global coordinates, knowing nothing of global numbering.
//!
//! Every structural node carries six degrees of freedom in the order
//! `[ux, uy, uz, rx, ry, rz]` (translations in m, rotations in rad, right-handed global axes).
//! Element matrices are ordered node-major: DOF `6 * local_node + component`.
//!
//! - [`beam`]: 2-node 3-D Timoshenko frame element (12 DOF) and its consistent mass.
//! - [`geometric`]: geometric (stress) stiffness of both elements under a prestress
//!   (beam axial force, shell membrane forces), for prestressed modes and buckling.
//! - [`section`]: beam cross-section properties (area, second moments, torsion constant, shear factors).
//! - [`shell`]: 4-node flat shell (24 DOF), membrane + MITC4 Reissner–Mindlin bending + drilling.
//! - [`shell_triangle`]: 3-node flat shell (18 DOF), Allman membrane with drilling + DKT
//!   (discrete Kirchhoff) bending.

pub mod beam;
pub mod geometric;
pub mod section;
pub mod shell;
pub mod shell_triangle;

use nalgebra::{Matrix3, SMatrix};

/// Degrees of freedom per node.
pub const DOFS_PER_NODE: usize = 6;

/// 12×12 matrix of a 2-node element.
pub type Mat12 = SMatrix<f64, 12, 12>;
/// 18×18 matrix of a 3-node element.
pub type Mat18 = SMatrix<f64, 18, 18>;
/// 24×24 matrix of a 4-node element.
pub type Mat24 = SMatrix<f64, 24, 24>;

/// Why an element's matrices could not be formed (a geometry or property defect).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ElementError {
    /// Geometry that has no valid element: zero length, zero area, collinear or coincident nodes,
    /// a non-convex or self-intersecting quadrilateral, a non-positive Jacobian.
    #[error("degenerate element: {0}")]
    Degenerate(String),
    /// The beam's orientation vector is zero or parallel to its axis.
    #[error("beam orientation {orientation:?} is parallel to the beam axis or zero")]
    BadOrientation { orientation: [f64; 3] },
    /// A property that must be positive and finite is not.
    #[error("{name} must be positive and finite, found {value}")]
    NonPositive { name: &'static str, value: f64 },
}

/// `A ← Λᵀ A Λ` for a column-major `size × size` element matrix whose DOFs come in triples,
/// `Λ` block diagonal with the rotation `q` on the triples flagged in `turned` and the identity
/// on the others: block by block, `(Λᵀ A Λ)_ij = Q_iᵀ A_ij Q_j` (the dense products would spend
/// most of their work on the zero blocks of `Λ`). A beam's local-to-global transformation turns
/// every triple; the fast modal evaluation's rigid part turns the triples of its own nodes.
/// Zero blocks stay zero and are skipped.
pub(crate) fn turn_triples(a: &mut [f64], size: usize, turned: &[bool], q: &Matrix3<f64>) {
    let triples = size / 3;
    for bj in 0..triples {
        for bi in 0..triples {
            if !(turned[bi] || turned[bj]) {
                continue;
            }
            let at = |r: usize, c: usize| (3 * bj + c) * size + 3 * bi + r;
            let mut b = Matrix3::zeros();
            for r in 0..3 {
                for c in 0..3 {
                    b[(r, c)] = a[at(r, c)];
                }
            }
            if b.iter().all(|&v| v == 0.0) {
                continue;
            }
            if turned[bi] {
                b = q.transpose() * b;
            }
            if turned[bj] {
                b *= q;
            }
            for r in 0..3 {
                for c in 0..3 {
                    a[at(r, c)] = b[(r, c)];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Λᵀ A Λ` on a 2-triple matrix with the second triple turned: the closed form block by
    /// block (`A₁₁`, `A₁₂ Q`, `Qᵀ A₂₁`, `Qᵀ A₂₂ Q`).
    #[test]
    fn only_the_flagged_triples_turn() {
        let q =
            nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), 0.7).into_inner();
        let full = nalgebra::DMatrix::<f64>::from_fn(6, 6, |i, j| (1 + i + 2 * j) as f64);
        let mut a: Vec<f64> = full.as_slice().to_vec();
        turn_triples(&mut a, 6, &[false, true], &q);
        let got = nalgebra::DMatrix::from_column_slice(6, 6, &a);
        let block = |i: usize, j: usize| full.fixed_view::<3, 3>(3 * i, 3 * j).into_owned();
        let want = [
            [block(0, 0), block(0, 1) * q],
            [q.transpose() * block(1, 0), q.transpose() * block(1, 1) * q],
        ];
        for (i, row) in want.iter().enumerate() {
            for (j, w) in row.iter().enumerate() {
                let g = got.fixed_view::<3, 3>(3 * i, 3 * j);
                assert!((g - w).norm() <= 1e-13 * w.norm(), "block ({i}, {j})");
            }
        }
    }
}
