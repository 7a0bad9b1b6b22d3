//! Two-node 3-D Timoshenko frame element (12 DOF) with its consistent mass.
//!
//! Model: straight prismatic beam, linear elastic, small displacements; axial (`E A / L`),
//! Saint-Venant torsion (`G J / L`, no warping) and bending in the two principal planes with
//! shear deformation through the shear parameters
//! `Φ_y = 12 E I_z / (k_y G A L²)` (x–y plane) and `Φ_z = 12 E I_y / (k_z G A L²)` (x–z plane).
//! Stiffness and consistent mass are those of Przemieniecki, *Theory of Matrix Structural
//! Analysis* (1968): the interpolation is the unloaded static solution of the Timoshenko
//! equations ("exact interpolation", Friedman & Kosmatka, Comput. Struct. 47, 1993), so the
//! stiffness is exact in statics and the mass, with rotary inertia `ρ I` and torsional inertia
//! `ρ I_p`, is consistent with it. As `Φ → 0` (or a section without shear factors) both reduce
//! exactly to the Euler–Bernoulli Hermite-cubic element with rotary inertia. Frequencies
//! converge as h⁴ while elements are longer than the shear length `√(12 E I/(k G A))` (Φ < 1)
//! and as h² once Φ ≫ 1 (deep beams). The section's principal axes coincide with the local
//! axes and its shear centre with its centroid.
//!
//! Local frame (see [`beam_local_frame`]): x from node 1 to node 2, z = orientation vector made
//! perpendicular to x, y = z × x. Bending in x–z uses `I_y` (`uz`, `ry`; `ry = −duz/dx` in the
//! Euler–Bernoulli limit), bending in x–y uses `I_z` (`uy`, `rz`; `rz = duy/dx`).
//! DOF order per node `[ux, uy, uz, rx, ry, rz]`, node-major, as in [`super`].

use nalgebra::{Matrix3, Matrix4, Vector3};

use super::section::BeamSection;
use super::{ElementError, Mat12};
use crate::material::Isotropic;

/// Sine of the smallest accepted angle between the orientation vector and the beam axis.
const PARALLEL_SINE_TOLERANCE: f64 = 1e-6;

/// Local frame of a beam from `x1` to `x2` (m): rows are the local x, y, z unit vectors in
/// global coordinates, so `v_local = R v_global`.
///
/// x = (x2 − x1)/L; z = the component of `orientation` perpendicular to x, normalised;
/// y = z × x. Errors: coincident (or non-finite) nodes → [`ElementError::Degenerate`];
/// orientation zero, non-finite, or within ~1e-6 rad of the axis →
/// [`ElementError::BadOrientation`].
pub fn beam_local_frame(
    x1: &Vector3<f64>,
    x2: &Vector3<f64>,
    orientation: &Vector3<f64>,
) -> Result<Matrix3<f64>, ElementError> {
    let axis = x2 - x1;
    let length = axis.norm();
    // A length at round-off level of the coordinates carries no direction.
    let scale = x1.norm().max(x2.norm());
    if !length.is_finite() || length <= 64.0 * f64::EPSILON * scale || length == 0.0 {
        return Err(ElementError::Degenerate(format!(
            "beam nodes {:?} and {:?} coincide or are not finite",
            x1.as_slice(),
            x2.as_slice()
        )));
    }
    let ex = axis / length;
    let bad = || ElementError::BadOrientation {
        orientation: [orientation.x, orientation.y, orientation.z],
    };
    let v_norm = orientation.norm();
    if !v_norm.is_finite() || v_norm == 0.0 {
        return Err(bad());
    }
    let v = orientation / v_norm;
    let perpendicular = v - ex * ex.dot(&v);
    // |perpendicular| = sin(angle between v and the axis).
    let sine = perpendicular.norm();
    if sine < PARALLEL_SINE_TOLERANCE {
        return Err(bad());
    }
    let ez = perpendicular / sine;
    let ey = ez.cross(&ex);
    Ok(Matrix3::from_rows(&[
        ex.transpose(),
        ey.transpose(),
        ez.transpose(),
    ]))
}

/// A 2-node Timoshenko frame element between `x1` and `x2` (m) with a cross-section and a
/// material; `orientation` fixes the local z axis (see [`beam_local_frame`]).
#[derive(Debug, Clone, Copy)]
pub struct BeamElement<'a> {
    /// Node 1 position in m.
    pub x1: Vector3<f64>,
    /// Node 2 position in m.
    pub x2: Vector3<f64>,
    /// Any vector not parallel to the axis; its perpendicular part is local z.
    pub orientation: Vector3<f64>,
    /// Cross-section in the local (y, z) axes.
    pub section: &'a BeamSection,
    /// Material.
    pub material: &'a Isotropic,
}

/// Checked element constants.
struct Constants {
    length: f64,
    e: f64,
    g: f64,
    rho: f64,
    phi_y: f64,
    phi_z: f64,
}

fn positive(name: &'static str, value: f64) -> Result<f64, ElementError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ElementError::NonPositive { name, value })
    }
}

/// `Φ = 12 E I / (k G A L²)`; zero for a section rigid in shear.
fn shear_parameter(e: f64, i: f64, k: Option<f64>, g: f64, area: f64, length: f64) -> f64 {
    match k {
        Some(k) => 12.0 * e * i / (k * g * area * length * length),
        None => 0.0,
    }
}

/// Bending stiffness in one plane, DOFs `[v1, θ1, v2, θ2]` with `θ = dv/dx` in the
/// Euler–Bernoulli limit.
fn bending_stiffness(ei: f64, phi: f64, l: f64) -> Matrix4<f64> {
    let c = ei / ((1.0 + phi) * l.powi(3));
    let a = 12.0;
    let b = 6.0 * l;
    let d = (4.0 + phi) * l * l;
    let f = (2.0 - phi) * l * l;
    c * Matrix4::new(
        a, b, -a, b, //
        b, d, -b, f, //
        -a, -b, a, -b, //
        b, f, -b, d,
    )
}

/// Consistent bending mass in one plane, DOFs `[v1, θ1, v2, θ2]` (`θ = dv/dx` convention):
/// translational inertia `ρ A` plus rotary inertia `ρ I`.
fn bending_mass(rho_a: f64, rho_i: f64, phi: f64, l: f64) -> Matrix4<f64> {
    let p = phi;
    let p2 = phi * phi;
    let q = (1.0 + phi).powi(2);
    let t = rho_a * l / q;
    let t11 = 13.0 / 35.0 + 7.0 * p / 10.0 + p2 / 3.0;
    let t12 = (11.0 / 210.0 + 11.0 * p / 120.0 + p2 / 24.0) * l;
    let t13 = 9.0 / 70.0 + 3.0 * p / 10.0 + p2 / 6.0;
    let t14 = (13.0 / 420.0 + 3.0 * p / 40.0 + p2 / 24.0) * l;
    let t22 = (1.0 / 105.0 + p / 60.0 + p2 / 120.0) * l * l;
    let t24 = (1.0 / 140.0 + p / 60.0 + p2 / 120.0) * l * l;
    let translational = t * Matrix4::new(
        t11, t12, t13, -t14, //
        t12, t22, t14, -t24, //
        t13, t14, t11, -t12, //
        -t14, -t24, -t12, t22,
    );
    let r = rho_i / (q * l);
    let r11 = 6.0 / 5.0;
    let r12 = (1.0 / 10.0 - p / 2.0) * l;
    let r22 = (2.0 / 15.0 + p / 6.0 + p2 / 3.0) * l * l;
    let r24 = (-1.0 / 30.0 - p / 6.0 + p2 / 6.0) * l * l;
    let rotary = r * Matrix4::new(
        r11, r12, -r11, r12, //
        r12, r22, -r12, r24, //
        -r11, -r12, r11, -r12, //
        r12, r24, -r12, r22,
    );
    translational + rotary
}

/// Two-node bar block `c [[1, −1], [−1, 1]]` or `c [[2, 1], [1, 2]]`, written at DOF `dof`.
fn add_bar(m: &mut Mat12, dof: usize, diagonal: f64, off_diagonal: f64) {
    m[(dof, dof)] += diagonal;
    m[(dof + 6, dof + 6)] += diagonal;
    m[(dof, dof + 6)] += off_diagonal;
    m[(dof + 6, dof)] += off_diagonal;
}

/// Writes a plane block into the 12×12 matrix at DOFs `[v1, θ1, v2, θ2] = dofs`; `flip`
/// negates the rotations (x–z plane, where `ry = −dw/dx`).
fn add_plane(m: &mut Mat12, block: &Matrix4<f64>, dofs: [usize; 4], flip: bool) {
    let sign = |i: usize| if flip && i % 2 == 1 { -1.0 } else { 1.0 };
    for i in 0..4 {
        for j in 0..4 {
            m[(dofs[i], dofs[j])] += sign(i) * sign(j) * block[(i, j)];
        }
    }
}

/// Local DOFs of bending in the x–y plane: `[uy1, rz1, uy2, rz2]`.
const PLANE_XY: [usize; 4] = [1, 5, 7, 11];
/// Local DOFs of bending in the x–z plane: `[uz1, ry1, uz2, ry2]`.
const PLANE_XZ: [usize; 4] = [2, 4, 8, 10];

impl BeamElement<'_> {
    /// Distance between the nodes in m.
    pub fn length(&self) -> f64 {
        (self.x2 - self.x1).norm()
    }

    /// Shear parameters `(Φ_y, Φ_z)` = `(12 E I_z / (k_y G A L²), 12 E I_y / (k_z G A L²))`:
    /// the ratio of shear to bending flexibility in the x–y and x–z planes (0 for a section
    /// rigid in shear). Values near or above 1 mean the element is short compared with the
    /// section depth. Not validated: use [`BeamElement::stiffness`] for checked input.
    pub fn shear_parameters(&self) -> (f64, f64) {
        let e = self.material.youngs_modulus;
        let g = self.material.shear_modulus();
        let s = self.section;
        let l = self.length();
        (
            shear_parameter(e, s.iz, s.shear_factor_y, g, s.area, l),
            shear_parameter(e, s.iy, s.shear_factor_z, g, s.area, l),
        )
    }

    fn constants(&self) -> Result<Constants, ElementError> {
        beam_local_frame(&self.x1, &self.x2, &self.orientation)?;
        let m = self.material;
        let e = positive("Young's modulus", m.youngs_modulus)?;
        let rho = positive("density", m.density)?;
        // G > 0 and finite exactly when −1 < ν (and E is valid); ν ≥ 0.5 is harmless for a beam.
        let g = positive("shear modulus", m.shear_modulus())?;
        self.section.validate()?;
        let (phi_y, phi_z) = self.shear_parameters();
        Ok(Constants {
            length: self.length(),
            e,
            g,
            rho,
            phi_y,
            phi_z,
        })
    }

    /// Local→global transformation `T = diag(R, R, R, R)` (12×12, `R` from
    /// [`beam_local_frame`]): `u_local = T u_global`, `K_global = Tᵀ K_local T`.
    pub fn transformation(&self) -> Result<Mat12, ElementError> {
        let r = beam_local_frame(&self.x1, &self.x2, &self.orientation)?;
        let mut t = Mat12::zeros();
        for block in 0..4 {
            t.fixed_view_mut::<3, 3>(3 * block, 3 * block).copy_from(&r);
        }
        Ok(t)
    }

    /// Stiffness in local coordinates (N/m, N, N·m/rad).
    pub fn local_stiffness(&self) -> Result<Mat12, ElementError> {
        let c = self.constants()?;
        let s = self.section;
        let l = c.length;
        let mut k = Mat12::zeros();
        let axial = c.e * s.area / l;
        add_bar(&mut k, 0, axial, -axial);
        let torsion = c.g * s.torsion_constant / l;
        add_bar(&mut k, 3, torsion, -torsion);
        add_plane(
            &mut k,
            &bending_stiffness(c.e * s.iz, c.phi_y, l),
            PLANE_XY,
            false,
        );
        add_plane(
            &mut k,
            &bending_stiffness(c.e * s.iy, c.phi_z, l),
            PLANE_XZ,
            true,
        );
        Ok(k)
    }

    /// Consistent mass in local coordinates (kg, kg·m, kg·m²).
    pub fn local_consistent_mass(&self) -> Result<Mat12, ElementError> {
        let c = self.constants()?;
        let s = self.section;
        let l = c.length;
        let mut m = Mat12::zeros();
        let axial = c.rho * s.area * l / 6.0;
        add_bar(&mut m, 0, 2.0 * axial, axial);
        let torsion = c.rho * s.polar_moment * l / 6.0;
        add_bar(&mut m, 3, 2.0 * torsion, torsion);
        let rho_a = c.rho * s.area;
        add_plane(
            &mut m,
            &bending_mass(rho_a, c.rho * s.iz, c.phi_y, l),
            PLANE_XY,
            false,
        );
        add_plane(
            &mut m,
            &bending_mass(rho_a, c.rho * s.iy, c.phi_z, l),
            PLANE_XZ,
            true,
        );
        Ok(m)
    }

    /// Stiffness in global coordinates, `Tᵀ K_local T`.
    pub fn stiffness(&self) -> Result<Mat12, ElementError> {
        let r = beam_local_frame(&self.x1, &self.x2, &self.orientation)?;
        Ok(to_global(&self.local_stiffness()?, &r))
    }

    /// Consistent mass in global coordinates, `Tᵀ M_local T`.
    pub fn consistent_mass(&self) -> Result<Mat12, ElementError> {
        let r = beam_local_frame(&self.x1, &self.x2, &self.orientation)?;
        Ok(to_global(&self.local_consistent_mass()?, &r))
    }
}

/// `Tᵀ A T` for `T` = [`BeamElement::transformation`], block diagonal with the frame `r` on
/// each of the four triples ([`super::turn_triples`]: `rᵀ A_ij r` block by block).
fn to_global(a: &Mat12, r: &Matrix3<f64>) -> Mat12 {
    let mut out = *a;
    super::turn_triples(out.as_mut_slice(), 12, &[true; 4], r);
    out
}

/// Section forces at one end of a beam element, in the element frame (see [`beam_local_frame`]):
/// axial force `n` (N, tension positive), shear forces `vy`, `vz` (N), torque `t` (N·m) and
/// bending moments `my`, `mz` (N·m) about the local y and z axes, as stress resultants on the
/// cross-section (internal forces, the same sign at either end for the same state of stress).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SectionForces {
    pub n: f64,
    pub vy: f64,
    pub vz: f64,
    pub t: f64,
    pub my: f64,
    pub mz: f64,
}

impl BeamElement<'_> {
    /// Work-equivalent (consistent) nodal loads of a uniform load `q` (N/m, global axes) in
    /// local coordinates: forces `qL/2` at each end and end moments `±qL²/12` of the
    /// transverse part. They are also the element's fixed-end reactions with the sign reversed,
    /// and exact for the Timoshenko element: its interpolation is the static solution, whose
    /// end moments under a uniform load do not depend on the shear parameter (Przemieniecki
    /// 1968, §5.6).
    pub fn uniform_load_local(&self, q: &Vector3<f64>) -> Result<[f64; 12], ElementError> {
        let r = beam_local_frame(&self.x1, &self.x2, &self.orientation)?;
        let ql = r * q;
        let l = self.length();
        let (f, m) = (l / 2.0, l * l / 12.0);
        Ok([
            ql.x * f,
            ql.y * f,
            ql.z * f,
            0.0,
            -ql.z * m,
            ql.y * m,
            ql.x * f,
            ql.y * f,
            ql.z * f,
            0.0,
            ql.z * m,
            -ql.y * m,
        ])
    }

    /// Section forces at both ends from the element's global nodal displacements `u` (12, the
    /// node-major `[ux, uy, uz, rx, ry, rz]` of both nodes) and the consistent nodal loads of
    /// the loads acting along the element (`along`, local coordinates, e.g. from
    /// [`BeamElement::uniform_load_local`]): the nodal forces on the element are
    /// `k_local T u − along`; the section forces are their negatives at node 1 and the forces
    /// themselves at node 2.
    pub fn section_forces(
        &self,
        u: &[f64; 12],
        along: &[f64; 12],
    ) -> Result<[SectionForces; 2], ElementError> {
        let t = self.transformation()?;
        let k = self.local_stiffness()?;
        let ug = nalgebra::SVector::<f64, 12>::from_column_slice(u);
        let f = k * (t * ug) - nalgebra::SVector::<f64, 12>::from_column_slice(along);
        let at = |o: usize, sign: f64| SectionForces {
            n: sign * f[o],
            vy: sign * f[o + 1],
            vz: sign * f[o + 2],
            t: sign * f[o + 3],
            my: sign * f[o + 4],
            mz: sign * f[o + 5],
        };
        Ok([at(0, -1.0), at(6, 1.0)])
    }
}
