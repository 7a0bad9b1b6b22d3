//! Geometric (stress, initial-stress) stiffness `K_σ` of the beam and shell elements.
//!
//! Model: a linear prestress state — a beam's axial force `N` (N, tension positive), a shell's
//! membrane forces `N₁₁, N₂₂, N₁₂` (N/m, tension positive) — held fixed while the structure
//! moves by small displacements about it. The second-order part of the Green strain, worked
//! through by the prestress, adds the energy `½ uᵀ K_σ u` (Cook, Malkus, Plesha & Witt,
//! *Concepts and Applications of FEA*, 4th ed., ch. 18; Bathe, *Finite Element Procedures*,
//! §6.6; docs/references.md, "Statics, prestress, buckling"). `K + K_σ` governs prestressed
//! vibration, `(K + λ K_σ) φ = 0` linear buckling. The prestress loads are dead loads: a
//! load-stiffness (follower) term is not included.
//!
//! - **Beam** ([`beam_geometric_stiffness`]): `∫ N (v′² + w′²) dx` with the element's own
//!   transverse interpolation — the Timoshenko "exact" shape functions of the total deflection
//!   (Przemieniecki, *Theory of Matrix Structural Analysis*, 1968, §11; Friedman & Kosmatka,
//!   Comput. Struct. 47, 1993), which reduce to the Hermite cubics as `Φ → 0`. The prestress
//!   works on the slope of the total deflection, so a stocky pinned column buckles at the
//!   Engesser load `P_E/(1 + P_E/κGA)`. Plus the torsional term `N I_p/(A L)` on the twist
//!   (fibres at radius r tilt by r θ′ when twisted: Przemieniecki's 12 × 12 matrix). The axial
//!   term `∫ N u′² dx` is left out (a change of relative order N/EA, as in Przemieniecki and
//!   Cook's Table 18.x). At `Φ = 0` each bending plane is the classic
//!   `N/(30L) [[36, 3L, −36, 3L], [3L, 4L², −3L, −L²], …]`. Integrated exactly (3-point Gauss).
//! - **Shell** ([`shell_geometric_stiffness`]): `∫ N_ij (u,ᵢ u,ⱼ + v,ᵢ v,ⱼ + w,ᵢ w,ⱼ) dA` in the
//!   element plane with the bilinear interpolation of the MITC4 element's `u, v, w` (its
//!   rotations carry no prestress term), 2×2 Gauss (exact on parallelograms). The transverse
//!   term is the classic plate one (`∫ N_ij w,ᵢ w,ⱼ dA`: membrane tension stiffens bending,
//!   compression buckles a plate); the in-plane terms make `K_σ` the full initial-stress
//!   matrix of the membrane (in-plane stability, rotation about the normal; their effect on
//!   in-plane stiffness is of relative order N/(E h)). The drilling rotation carries none.
//!
//! - **Triangle shell** ([`triangle_geometric_stiffness`]): the same integral with the linear
//!   interpolation of the 3-node triangle's `u, v, w` (the interpolation of its consistent
//!   mass), whose gradients are constant: exact with one point.
//!
//! Rigid translations have zero energy for every prestress (tested). On a linear rotation
//! field `ω × x` each element gives `K_σ,e (ω × x) = ω × f_e`, the rotated nodal forces of its
//! own prestress (both interpolations contain linear fields exactly). So a rigid rotation is a
//! null vector of `K + K_σ` exactly when the prestress is in nodal equilibrium with no
//! external load (a cable tensioned inside a tube joined at both ends: tested); a prestress
//! reacted by dead loads (a membrane tension with nothing modelled to carry it, a string
//! pulled at its ends) resists rotation — that is physics, not an artefact. The in-plane
//! terms of the shell are what makes this hold for in-plane rotations too. Bending moments of
//! a prestress carry no geometric stiffness here (only `N` and `N_ij`), so a state that needs
//! them for equilibrium is not self-equilibrated in this sense. Matrices are in global
//! coordinates, node-major `[ux, uy, uz, rx, ry, rz]`.

use nalgebra::{Matrix2, Matrix4, Vector2};

use super::beam::BeamElement;
use super::shell::{gauss_points, jacobian_checked, shape, ShellElement};
use super::shell_triangle::TriangleShellElement;
use super::{ElementError, Mat12, Mat18, Mat24, DOFS_PER_NODE};

/// 3-point Gauss–Legendre on [0, 1]: abscissae and weights.
const GAUSS_3_01: [(f64, f64); 3] = [
    (0.112_701_665_379_258_31, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// Derivatives with respect to ξ = x/L of the Timoshenko transverse shape functions of the
/// deflection, DOFs `[v1, θ1, v2, θ2]` (`θ = dv/dx` as `Φ → 0`), at ξ:
/// `N₁ = (1 − 3ξ² + 2ξ³ + Φ(1 − ξ))/(1+Φ)`, `N₂ = L(ξ − 2ξ² + ξ³ + Φ(ξ − ξ²)/2)/(1+Φ)`,
/// `N₃ = (3ξ² − 2ξ³ + Φξ)/(1+Φ)`, `N₄ = L(−ξ² + ξ³ + Φ(ξ² − ξ)/2)/(1+Φ)`.
fn transverse_shape_derivatives(xi: f64, phi: f64, l: f64) -> [f64; 4] {
    let c = 1.0 / (1.0 + phi);
    [
        c * (-6.0 * xi + 6.0 * xi * xi - phi),
        c * l * (1.0 - 4.0 * xi + 3.0 * xi * xi + phi * (1.0 - 2.0 * xi) / 2.0),
        c * (6.0 * xi - 6.0 * xi * xi + phi),
        c * l * (-2.0 * xi + 3.0 * xi * xi + phi * (2.0 * xi - 1.0) / 2.0),
    ]
}

/// `N ∫ v′ᵀ v′ dx` in one bending plane, DOFs `[v1, θ1, v2, θ2]`.
fn plane_geometric_stiffness(axial_force: f64, phi: f64, l: f64) -> Matrix4<f64> {
    let mut g = Matrix4::zeros();
    for (xi, w) in GAUSS_3_01 {
        let d = transverse_shape_derivatives(xi, phi, l);
        for i in 0..4 {
            for j in 0..4 {
                g[(i, j)] += w * d[i] * d[j];
            }
        }
    }
    // dv/dx = (dv/dξ)/L and dx = L dξ.
    g * (axial_force / l)
}

/// Local DOFs of bending in the x–y plane `[uy1, rz1, uy2, rz2]` and x–z plane
/// `[uz1, ry1, uz2, ry2]` (where `ry = −dw/dx`), as in [`super::beam`].
const PLANE_XY: [usize; 4] = [1, 5, 7, 11];
const PLANE_XZ: [usize; 4] = [2, 4, 8, 10];

/// Geometric stiffness of a beam element in its local axes (N/m, N, N·m) under the axial
/// force `axial_force` (N, tension positive).
pub fn beam_local_geometric_stiffness(
    element: &BeamElement,
    axial_force: f64,
) -> Result<Mat12, ElementError> {
    if !axial_force.is_finite() {
        return Err(ElementError::NonPositive {
            name: "finite axial force",
            value: axial_force,
        });
    }
    // Same checks as the stiffness (frame, section, material).
    element.local_stiffness()?;
    let l = element.length();
    let (phi_y, phi_z) = element.shear_parameters();
    let mut k = Mat12::zeros();
    for (block, dofs, flip) in [
        (
            plane_geometric_stiffness(axial_force, phi_y, l),
            PLANE_XY,
            false,
        ),
        (
            plane_geometric_stiffness(axial_force, phi_z, l),
            PLANE_XZ,
            true,
        ),
    ] {
        let sign = |i: usize| if flip && i % 2 == 1 { -1.0 } else { 1.0 };
        for i in 0..4 {
            for j in 0..4 {
                k[(dofs[i], dofs[j])] += sign(i) * sign(j) * block[(i, j)];
            }
        }
    }
    let s = element.section;
    let torsion = axial_force * s.polar_moment / (s.area * l);
    k[(3, 3)] += torsion;
    k[(9, 9)] += torsion;
    k[(3, 9)] -= torsion;
    k[(9, 3)] -= torsion;
    Ok(k)
}

/// Geometric stiffness of a beam element in global axes, `Tᵀ K_σ,local T`.
pub fn beam_geometric_stiffness(
    element: &BeamElement,
    axial_force: f64,
) -> Result<Mat12, ElementError> {
    let t = element.transformation()?;
    Ok(t.transpose() * beam_local_geometric_stiffness(element, axial_force)? * t)
}

/// Geometric stiffness of a shell element in global axes under the membrane forces
/// `[N₁₁, N₂₂, N₁₂]` (N/m, tension positive) in the element frame
/// ([`ShellElement::local_frame`]: e₁ bisecting the diagonals, e₃ the normal).
pub fn shell_geometric_stiffness(
    element: &ShellElement,
    membrane_force: [f64; 3],
) -> Result<Mat24, ElementError> {
    if let Some(&bad) = membrane_force.iter().find(|v| !v.is_finite()) {
        return Err(ElementError::NonPositive {
            name: "finite membrane force",
            value: bad,
        });
    }
    let (xy, scale) = element.plane_coordinates()?;
    let [n11, n22, n12] = membrane_force;
    let stress = Matrix2::new(n11, n12, n12, n22);
    let mut g = Matrix4::<f64>::zeros();
    for (xi, eta) in gauss_points() {
        let s = shape(xi, eta);
        let (det, j_inv) = jacobian_checked(&s, &xy, scale)?;
        let grads: [Vector2<f64>; 4] =
            std::array::from_fn(|i| j_inv * Vector2::new(s.d_xi[i], s.d_eta[i]));
        for a in 0..4 {
            let sa = stress * grads[a];
            for b in 0..4 {
                g[(a, b)] += sa.dot(&grads[b]) * det;
            }
        }
    }
    let mut local = Mat24::zeros();
    for a in 0..4 {
        for b in 0..4 {
            // u, v, w of the element frame.
            for c in 0..3 {
                local[(DOFS_PER_NODE * a + c, DOFS_PER_NODE * b + c)] = g[(a, b)];
            }
        }
    }
    element.local_to_global(&local)
}

/// Geometric stiffness of a 3-node shell element in global axes under the membrane forces
/// `[N₁₁, N₂₂, N₁₂]` (N/m, tension positive) in the element frame
/// ([`TriangleShellElement::local_frame`]: e₁ along edge 1→2, e₃ the normal):
/// `A ∇Lₐᵀ N ∇L_b` on each of `u, v, w`.
pub fn triangle_geometric_stiffness(
    element: &TriangleShellElement,
    membrane_force: [f64; 3],
) -> Result<Mat18, ElementError> {
    if let Some(&bad) = membrane_force.iter().find(|v| !v.is_finite()) {
        return Err(ElementError::NonPositive {
            name: "finite membrane force",
            value: bad,
        });
    }
    let (grads, area) = element.plane_gradients()?;
    let [n11, n22, n12] = membrane_force;
    let stress = Matrix2::new(n11, n12, n12, n22);
    let mut local = Mat18::zeros();
    for a in 0..3 {
        let sa = stress * grads[a];
        for b in 0..3 {
            let g = sa.dot(&grads[b]) * area;
            for c in 0..3 {
                local[(DOFS_PER_NODE * a + c, DOFS_PER_NODE * b + c)] = g;
            }
        }
    }
    element.local_to_global(&local)
}

/// Membrane forces `[N₁₁, N₂₂, N₁₂]` given in the in-plane axes `from = (a₁, a₂)` (unit,
/// orthogonal, global components, e.g. a patch's corner-0→1 axis and n × a₁) re-expressed in
/// the element frame `frame` (rows e₁, e₂, e₃, as [`ShellElement::local_frame`] returns).
/// The axes are first laid into the element plane (a₁ projected and normalised, a₂ = ±e₃ × a₁
/// on a₂'s side), so an isotropic tension stays exactly isotropic on a slightly warped
/// element; then `N'_kl = e_kᵀ (Σ N_ij aᵢ aⱼᵀ) e_l`.
pub fn membrane_force_in_frame(
    membrane_force: [f64; 3],
    from: (&nalgebra::Vector3<f64>, &nalgebra::Vector3<f64>),
    frame: &nalgebra::Matrix3<f64>,
) -> [f64; 3] {
    let [n11, n22, n12] = membrane_force;
    let e1 = frame.row(0).transpose();
    let e2 = frame.row(1).transpose();
    let e3 = frame.row(2).transpose();
    let in_plane = from.0 - e3 * e3.dot(from.0);
    let a1 = if in_plane.norm() > 0.0 {
        in_plane.normalize()
    } else {
        e1
    };
    let mut a2 = e3.cross(&a1);
    if a2.dot(from.1) < 0.0 {
        a2 = -a2;
    }
    let tensor = a1 * a1.transpose() * n11
        + a2 * a2.transpose() * n22
        + (a1 * a2.transpose() + a2 * a1.transpose()) * n12;
    [
        e1.dot(&(tensor * e1)),
        e2.dot(&(tensor * e2)),
        e1.dot(&(tensor * e2)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::section::BeamSection;
    use crate::material::Isotropic;
    use nalgebra::{SVector, Vector3};

    fn steel() -> Isotropic {
        Isotropic::new(210e9, 0.3, 7850.0)
    }

    fn rigid_translation<const N: usize>(d: usize) -> SVector<f64, N> {
        SVector::from_fn(|i, _| if i % DOFS_PER_NODE == d { 1.0 } else { 0.0 })
    }

    #[test]
    fn beam_euler_bernoulli_limit_is_przemieniecki_matrix() {
        // Reference: Przemieniecki (1968) / Cook et al. ch. 18, Hermite-cubic geometric
        // stiffness N/(30L)[[36, 3L, −36, 3L], [3L, 4L², −3L, −L²], ...] per plane, torsion
        // N I_p/(A L) (docs/references.md, "Statics, prestress, buckling").
        let m = steel();
        let section = BeamSection::general(2e-4, 3e-9, 5e-9, 4e-9, None).unwrap();
        let el = BeamElement {
            x1: Vector3::zeros(),
            x2: Vector3::new(0.7, 0.0, 0.0),
            orientation: Vector3::z(),
            section: &section,
            material: &m,
        };
        let n = 123.0;
        let l = 0.7;
        let k = beam_local_geometric_stiffness(&el, n).unwrap();
        let c = n / (30.0 * l);
        let reference = [
            [36.0, 3.0 * l, -36.0, 3.0 * l],
            [3.0 * l, 4.0 * l * l, -3.0 * l, -l * l],
            [-36.0, -3.0 * l, 36.0, -3.0 * l],
            [3.0 * l, -l * l, -3.0 * l, 4.0 * l * l],
        ];
        for i in 0..4 {
            for j in 0..4 {
                let r = c * reference[i][j];
                assert!((k[(PLANE_XY[i], PLANE_XY[j])] - r).abs() < 1e-12 * c * 36.0);
                // x–z plane: ry = −dw/dx flips the rotation signs.
                let s = if (i % 2 == 1) != (j % 2 == 1) {
                    -1.0
                } else {
                    1.0
                };
                assert!((k[(PLANE_XZ[i], PLANE_XZ[j])] - s * r).abs() < 1e-12 * c * 36.0);
            }
        }
        let t = n * section.polar_moment / (section.area * l);
        assert!((k[(3, 3)] - t).abs() < 1e-12 * t && (k[(3, 9)] + t).abs() < 1e-12 * t);
    }

    #[test]
    fn beam_is_symmetric_and_translation_free_in_any_orientation() {
        let m = steel();
        let section = BeamSection::rectangle(0.02, 0.01, 0.3).unwrap();
        let el = BeamElement {
            x1: Vector3::new(0.1, -0.2, 0.3),
            x2: Vector3::new(0.5, 0.1, -0.1),
            orientation: Vector3::new(0.2, 0.3, 1.0),
            section: &section,
            material: &m,
        };
        let k = beam_geometric_stiffness(&el, -4.5e3).unwrap();
        let scale = k.abs().max();
        assert!((k - k.transpose()).abs().max() <= 1e-14 * scale);
        for d in 0..3 {
            let f = k * rigid_translation::<12>(d);
            assert!(
                f.abs().max() <= 1e-13 * scale,
                "translation {d}: {}",
                f.abs().max()
            );
        }
    }

    #[test]
    fn beam_shear_interpolation_keeps_rigid_slope_energy() {
        // A rigid rotation v = θx has v′ = θ for any interpolation that represents it exactly:
        // energy N θ² L whatever Φ (the Timoshenko shape functions contain the linear field).
        let l = 0.3;
        for phi in [0.0, 0.4, 3.0] {
            let g = plane_geometric_stiffness(1.0, phi, l);
            let theta = 0.01;
            let u = nalgebra::Vector4::new(0.0, theta, theta * l, theta);
            let energy = (u.transpose() * g * u)[0];
            assert!((energy - theta * theta * l).abs() < 1e-14, "Φ = {phi}");
        }
    }

    fn square_shell(m: &Isotropic, a: f64) -> ShellElement<'_> {
        ShellElement::new(
            [
                Vector3::new(0.0, 0.0, 0.0),
                Vector3::new(a, 0.0, 0.0),
                Vector3::new(a, a, 0.0),
                Vector3::new(0.0, a, 0.0),
            ],
            1e-3,
            m,
        )
    }

    #[test]
    fn shell_is_symmetric_translation_free_and_frame_invariant() {
        let m = steel();
        let el = ShellElement::new(
            [
                Vector3::new(0.0, 0.0, 0.0),
                Vector3::new(0.11, 0.01, 0.02),
                Vector3::new(0.12, 0.09, 0.03),
                Vector3::new(-0.01, 0.1, 0.01),
            ],
            1e-3,
            &m,
        );
        let k = shell_geometric_stiffness(&el, [120.0, -40.0, 15.0]).unwrap();
        let scale = k.abs().max();
        assert!((k - k.transpose()).abs().max() <= 1e-13 * scale);
        for d in 0..3 {
            let f = k * rigid_translation::<24>(d);
            assert!(f.abs().max() <= 1e-12 * scale, "translation {d}");
        }
        // An isotropic tension is the same tensor in any in-plane axes.
        let frame = el.local_frame().unwrap();
        let a1 = (el.x[1] - el.x[0]).normalize();
        let n = frame.row(2).transpose();
        let a2 = n.cross(&a1);
        let iso = membrane_force_in_frame([50.0, 50.0, 0.0], (&a1, &a2), &frame);
        assert!((iso[0] - 50.0).abs() < 1e-12 && (iso[1] - 50.0).abs() < 1e-12);
        assert!(iso[2].abs() < 1e-12);
    }

    #[test]
    fn shell_uniform_tension_energy_of_a_linear_field() {
        // A linear transverse field w = g·x has ∇w = g: energy ∫ gᵀ N g dA = A gᵀ N g
        // (exact: the bilinear interpolation contains linear fields).
        let m = steel();
        let a = 0.2;
        let el = square_shell(&m, a);
        let k = shell_geometric_stiffness(&el, [30.0, 10.0, 5.0]).unwrap();
        let frame = el.local_frame().unwrap();
        let g_global = Vector3::new(0.3, -0.2, 0.0);
        let mut u = SVector::<f64, 24>::zeros();
        for (i, x) in el.x.iter().enumerate() {
            u[DOFS_PER_NODE * i + 2] = g_global.dot(x);
        }
        let g = frame.fixed_view::<2, 3>(0, 0) * g_global;
        let stress = Matrix2::new(30.0, 5.0, 5.0, 10.0);
        let expected = a * a * g.dot(&(stress * g));
        let energy = (u.transpose() * k * u)[0];
        assert!((energy - expected).abs() < 1e-12 * expected.abs());
    }

    #[test]
    fn non_finite_prestress_is_an_element_error() {
        let m = steel();
        let el = square_shell(&m, 0.1);
        assert!(shell_geometric_stiffness(&el, [f64::NAN, 0.0, 0.0]).is_err());
    }
}
