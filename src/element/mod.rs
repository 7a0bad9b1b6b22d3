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

use nalgebra::SMatrix;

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
