//! 3-node flat shell element (18 DOF): Allman membrane with drilling rotations + DKT bending.
//!
//! The element is exactly flat (three points define a plane). Local matrices are built in the
//! element plane (e1 along edge 1→2, e3 the normal of `(x₂ − x₁) × (x₃ − x₁)`, e2 = e3 × e1)
//! and rotated to global axes.
//!
//! - **Membrane**: Allman's triangle with vertex drilling rotations (Allman 1984, Comput.
//!   Struct. 19:1; Cook, Malkus, Plesha & Witt, *Concepts and Applications of FEA*, 4th ed.,
//!   §9.5). The displacement is the complete quadratic field of the 6-node triangle whose
//!   mid-side values are tied to the corners: on edge i→j the mid-side point moves by
//!   `½(uᵢ + uⱼ) + (θz,ⱼ − θz,ᵢ) lᵢⱼ/8 n` (n the outward unit normal), the quadratic normal
//!   displacement whose end slopes are the corner rotations. It passes the constant-strain
//!   patch test and, unlike the constant-strain triangle (which locks in in-plane bending:
//!   the CST needs several elements across a strip to bend it at all), represents linear
//!   strain along its edges. Its one spurious zero-energy mode — equal drilling rotations at
//!   the three corners with no displacement — is removed by a Hughes–Brezzi-type penalty on
//!   the element mean, `½ γ h A (θ̄z − ω̄)²`, `θ̄z` the mean corner rotation, `ω̄` the mean
//!   continuum rotation `½(∂v/∂x − ∂u/∂y)` over the element, `γ = DRILLING_PENALTY_FACTOR ·
//!   G` as for the quadrilateral. The penalty is idle in rigid motions and constant strain
//!   (so the element keeps exactly six zero-energy modes and the patch test), and acts on one
//!   combination only, so it barely touches the membrane's response. 3-point mid-side rule,
//!   exact for the quadratic integrand.
//! - **Bending**: the Discrete Kirchhoff Triangle, DKT (Batoz, Bathe & Ho 1980, IJNME 15:1771).
//!   The normal rotations `βx, βy` are quadratic over the triangle; their values at the
//!   corners are the nodal rotations (`βx = θy`, `βy = −θx`, as in the quadrilateral) and at
//!   the mid-sides follow from the Kirchhoff constraint along each edge: the tangential part
//!   is the slope of the cubic (Hermite) `w` along the edge, the normal part the mean of the
//!   corner values. Curvatures `κ = [βx,x, βy,y, βx,y + βy,x]`, moments `h³/12 D κ`;
//!   transverse shear is zero by construction, so the element cannot lock as `h → 0`. DKT is
//!   chosen over MITC3+ (Lee, Lee & Bathe 2014) because the structures analysed are thin
//!   (wing membranes and skins with span/thickness in the hundreds to thousands): there DKT is
//!   the established, locking-free and cheaper choice (9 bending DOFs, no bubble, no tying),
//!   converges like MITC4 for plate bending and vibration, and its stiffness is independent
//!   of the shear modulus. Plain MITC3 would be the Mindlin alternative but still locks. The
//!   price: DKT has no transverse shear, so for thick plates (span/thickness ≲ 20) it gives
//!   the Kirchhoff answer, stiffer than MITC4's Mindlin one by the shear deformation (a few
//!   percent in the first modes of a plate at a/h = 10). As the elements approach the
//!   thickness, a DKT–MITC4 mixture is therefore slightly inconsistent; at element sizes well
//!   above it (tests: 12.5 h) a mixed mesh agrees with the pure quad mesh within the quad
//!   mesh's own discretisation error.
//! - **Mass** (consistent): `ρh LᵀL` for the three translations and `ρh³/12 LᵀL` for the two
//!   bending rotations, `L` the linear (area-coordinate) interpolation of the nodal values;
//!   the drilling rotation is massless (M is positive semi-definite), as in the
//!   quadrilateral. One interpolation for all three translations makes the translational mass
//!   invariant under the rotation to global axes and exact for rigid translations and
//!   rotations. DKT defines `w` only at the nodes and edges (its rotations are interpolated
//!   independently), so the linear `w` is the natural consistent choice; frequencies converge
//!   at O(h²) (tests: NAFEMS FV16 within 1.7 % at 12 × 12 × 2 triangles, 1.0 % at
//!   16 × 16 × 2).
//! - **Pressure**: consistent `p ∫ Lᵢ dA = pA/3` on each node's `w`.
//!
//! DOF order per node `[ux, uy, uz, rx, ry, rz]`, node-major, global axes. SI units.

use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3};

use super::shell::{ShellResultants, DRILLING_PENALTY_FACTOR};
use super::{ElementError, Mat18, DOFS_PER_NODE};
use crate::material::Isotropic;

/// Relative size (of the squared mean edge length) below which twice the area counts as zero:
/// the triangle is degenerate (collinear or coincident nodes).
const DEGENERACY_TOLERANCE: f64 = 1e-8;

/// Edges `(i, j)` of the triangle, counter-clockwise; mid-side node `3 + k` lies on edge `k`.
const EDGES: [(usize, usize); 3] = [(0, 1), (1, 2), (2, 0)];

/// 3-point mid-side rule on the triangle: area coordinates of the points (weights A/3 each),
/// exact for quadratic integrands.
const MIDSIDE_POINTS: [[f64; 3]; 3] = [[0.5, 0.5, 0.0], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5]];

/// Flat 3-node shell element: node positions (m), counter-clockwise when seen from the normal
/// side, a uniform thickness (m) and an isotropic material.
#[derive(Debug, Clone, Copy)]
pub struct TriangleShellElement<'a> {
    /// Node positions in global coordinates, m.
    pub x: [Vector3<f64>; 3],
    /// Shell thickness `h`, m.
    pub thickness: f64,
    /// Material (Hooke's law, plane stress in the element plane).
    pub material: &'a Isotropic,
}

/// Shape measures of a triangle, for warnings (the element rejects only degenerate geometry).
/// Fields are NaN where the triangle has no plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleQuality {
    /// Longest over shortest edge (≥ 1; 1 for an equilateral triangle).
    pub aspect_ratio: f64,
    /// `4√3 A / (l₁² + l₂² + l₃²)`: 1 for an equilateral triangle, → 0 as it degenerates.
    pub shape_factor: f64,
    /// Smallest interior angle, degrees.
    pub min_angle_deg: f64,
    /// Largest interior angle, degrees.
    pub max_angle_deg: f64,
}

/// Element geometry in its own plane.
struct PlaneGeometry {
    /// Rows are the local axes e1, e2, e3 in global components (global → local rotation).
    frame: Matrix3<f64>,
    /// Node coordinates in the element plane about the centroid, m.
    xy: [Vector2<f64>; 3],
    /// Area, m².
    area: f64,
    /// Gradients of the area coordinates `∇Lᵢ` (constant), 1/m.
    grad: [Vector2<f64>; 3],
}

fn check_positive(name: &'static str, value: f64) -> Result<(), ElementError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ElementError::NonPositive { name, value })
    }
}

/// Values of the six quadratic shape functions (corners, then mid-sides of [`EDGES`]) and their
/// gradients at area coordinates `l`.
fn quadratic_shape(l: &[f64; 3], grad: &[Vector2<f64>; 3]) -> ([f64; 6], [Vector2<f64>; 6]) {
    let mut n = [0.0; 6];
    let mut g = [Vector2::zeros(); 6];
    for i in 0..3 {
        n[i] = l[i] * (2.0 * l[i] - 1.0);
        g[i] = grad[i] * (4.0 * l[i] - 1.0);
    }
    for (k, &(i, j)) in EDGES.iter().enumerate() {
        n[3 + k] = 4.0 * l[i] * l[j];
        g[3 + k] = (grad[i] * l[j] + grad[j] * l[i]) * 4.0;
    }
    (n, g)
}

/// Plane-stress elasticity matrix per unit thickness (Voigt order εx, εy, γxy).
fn plane_stress(material: &Isotropic) -> Matrix3<f64> {
    let e = material.youngs_modulus;
    let nu = material.poisson_ratio;
    let c = e / (1.0 - nu * nu);
    Matrix3::new(
        c,
        c * nu,
        0.0,
        c * nu,
        c,
        0.0,
        0.0,
        0.0,
        c * (1.0 - nu) / 2.0,
    )
}

impl<'a> TriangleShellElement<'a> {
    /// An element from node positions (m, counter-clockwise about the intended normal),
    /// thickness (m) and material.
    pub fn new(x: [Vector3<f64>; 3], thickness: f64, material: &'a Isotropic) -> Self {
        Self {
            x,
            thickness,
            material,
        }
    }

    fn edge_lengths(&self) -> [f64; 3] {
        EDGES.map(|(i, j)| (self.x[j] - self.x[i]).norm())
    }

    /// Area (m²), `½ |(x₂ − x₁) × (x₃ − x₁)|`.
    pub fn area(&self) -> f64 {
        0.5 * (self.x[1] - self.x[0])
            .cross(&(self.x[2] - self.x[0]))
            .norm()
    }

    /// Unit normal along `(x₂ − x₁) × (x₃ − x₁)` (the side from which the nodes turn
    /// counter-clockwise), or an error for a degenerate triangle. A triangle is inverted
    /// against an intended normal `n` when `normal · n < 0`.
    pub fn normal(&self) -> Result<Vector3<f64>, ElementError> {
        Ok(self.local_frame()?.row(2).transpose())
    }

    /// Local axes as the ROWS of the returned matrix (global → local): e1 along edge 1→2, e3
    /// the unit normal, e2 = e3 × e1. Fails for non-finite or coincident nodes and collinear
    /// (zero-area) triangles.
    pub fn local_frame(&self) -> Result<Matrix3<f64>, ElementError> {
        if self.x.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(ElementError::Degenerate(
                "non-finite node coordinate".into(),
            ));
        }
        let lengths = self.edge_lengths();
        let mean = lengths.iter().sum::<f64>() / 3.0;
        if !(mean > 0.0) || lengths.iter().any(|&l| l <= DEGENERACY_TOLERANCE * mean) {
            return Err(ElementError::Degenerate("coincident nodes".into()));
        }
        let a = self.x[1] - self.x[0];
        let n = a.cross(&(self.x[2] - self.x[0]));
        if !(n.norm() > DEGENERACY_TOLERANCE * mean * mean) {
            return Err(ElementError::Degenerate(format!(
                "collinear nodes: zero-area triangle (area {:e} m², mean edge {mean:e} m)",
                0.5 * n.norm()
            )));
        }
        let e3 = n.normalize();
        let e1 = a.normalize();
        let e2 = e3.cross(&e1);
        Ok(Matrix3::from_rows(&[
            e1.transpose(),
            e2.transpose(),
            e3.transpose(),
        ]))
    }

    fn plane_geometry(&self) -> Result<PlaneGeometry, ElementError> {
        let frame = self.local_frame()?;
        let centroid = (self.x[0] + self.x[1] + self.x[2]) / 3.0;
        let xy = self.x.map(|p| {
            let l = frame * (p - centroid);
            Vector2::new(l.x, l.y)
        });
        let two_a =
            (xy[1].x - xy[0].x) * (xy[2].y - xy[0].y) - (xy[2].x - xy[0].x) * (xy[1].y - xy[0].y);
        // ∇Lᵢ = (y_j − y_k, x_k − x_j) / 2A, (i, j, k) cyclic.
        let grad = std::array::from_fn(|i| {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            Vector2::new(xy[j].y - xy[k].y, xy[k].x - xy[j].x) / two_a
        });
        Ok(PlaneGeometry {
            frame,
            xy,
            area: 0.5 * two_a,
            grad,
        })
    }

    fn check_stiffness_properties(&self) -> Result<(), ElementError> {
        check_positive("thickness", self.thickness)?;
        check_positive("youngs_modulus", self.material.youngs_modulus)?;
        let nu = self.material.poisson_ratio;
        check_positive("1 + poisson_ratio", 1.0 + nu)?;
        check_positive("0.5 - poisson_ratio", 0.5 - nu)
    }

    /// Element stiffness matrix (18×18, global axes) with the default drilling penalty
    /// [`DRILLING_PENALTY_FACTOR`].
    pub fn stiffness(&self) -> Result<Mat18, ElementError> {
        self.stiffness_with_drilling_factor(DRILLING_PENALTY_FACTOR)
    }

    /// Element stiffness with a chosen drilling penalty `γ / G` (> 0); for sensitivity checks.
    pub fn stiffness_with_drilling_factor(
        &self,
        drilling_factor: f64,
    ) -> Result<Mat18, ElementError> {
        self.check_stiffness_properties()?;
        check_positive("drilling_factor", drilling_factor)?;
        let g = self.plane_geometry()?;
        let membrane = self.membrane_stiffness(&g, drilling_factor);
        let bending = self.bending_stiffness(&g);
        let mut local = Mat18::zeros();
        scatter(&mut local, &membrane, &MEMBRANE_COMPONENTS);
        scatter(&mut local, &bending, &BENDING_COMPONENTS);
        Ok(to_global(&local, &g.frame))
    }

    /// Consistent mass matrix (18×18, global axes, kg and kg·m²); see the module doc.
    pub fn consistent_mass(&self) -> Result<Mat18, ElementError> {
        check_positive("thickness", self.thickness)?;
        check_positive("density", self.material.density)?;
        let g = self.plane_geometry()?;
        let h = self.thickness;
        let rho = self.material.density;
        // ∫ Lₐ L_b dA = A (1 + δₐb) / 12.
        let per_component = [
            rho * h,
            rho * h,
            rho * h,
            rho * h.powi(3) / 12.0,
            rho * h.powi(3) / 12.0,
            0.0,
        ];
        let mut local = Mat18::zeros();
        for a in 0..3 {
            for b in 0..3 {
                let nn = g.area * if a == b { 2.0 } else { 1.0 } / 12.0;
                for (c, m) in per_component.iter().enumerate() {
                    local[(DOFS_PER_NODE * a + c, DOFS_PER_NODE * b + c)] = m * nn;
                }
            }
        }
        Ok(to_global(&local, &g.frame))
    }

    /// Allman's map from the 9 element DOFs `[u, v, θz]` per node to the 12 DOFs `[u, v]` of
    /// the 6-node quadratic triangle (corners, then mid-sides of [`EDGES`]).
    fn allman_map(g: &PlaneGeometry) -> SMatrix<f64, 12, 9> {
        let mut t = SMatrix::<f64, 12, 9>::zeros();
        for i in 0..3 {
            t[(2 * i, 3 * i)] = 1.0;
            t[(2 * i + 1, 3 * i + 1)] = 1.0;
        }
        for (k, &(i, j)) in EDGES.iter().enumerate() {
            let d = g.xy[j] - g.xy[i];
            let (ru, rv) = (2 * (3 + k), 2 * (3 + k) + 1);
            for n in [i, j] {
                t[(ru, 3 * n)] = 0.5;
                t[(rv, 3 * n + 1)] = 0.5;
            }
            // l n_out / 8 (θj − θi), l n_out = (dy, −dx).
            t[(ru, 3 * j + 2)] = d.y / 8.0;
            t[(ru, 3 * i + 2)] = -d.y / 8.0;
            t[(rv, 3 * j + 2)] = -d.x / 8.0;
            t[(rv, 3 * i + 2)] = d.x / 8.0;
        }
        t
    }

    /// Strain `[εx, εy, γxy]` and rotation `½(v,x − u,y)` rows of the quadratic field at area
    /// coordinates `l`, on the 9 membrane DOFs.
    fn membrane_rows(
        g: &PlaneGeometry,
        map: &SMatrix<f64, 12, 9>,
        l: &[f64; 3],
    ) -> (SMatrix<f64, 3, 9>, SMatrix<f64, 1, 9>) {
        let (_, dn) = quadratic_shape(l, &g.grad);
        let mut b = SMatrix::<f64, 3, 12>::zeros();
        let mut w = SMatrix::<f64, 1, 12>::zeros();
        for (a, d) in dn.iter().enumerate() {
            b[(0, 2 * a)] = d.x;
            b[(1, 2 * a + 1)] = d.y;
            b[(2, 2 * a)] = d.y;
            b[(2, 2 * a + 1)] = d.x;
            w[2 * a] = -0.5 * d.y;
            w[2 * a + 1] = 0.5 * d.x;
        }
        (b * map, w * map)
    }

    /// Membrane stiffness (Allman + mean drilling penalty); 9×9 per node `[u, v, θz]`.
    fn membrane_stiffness(&self, g: &PlaneGeometry, drilling_factor: f64) -> SMatrix<f64, 9, 9> {
        let h = self.thickness;
        let d = plane_stress(self.material) * h;
        let map = Self::allman_map(g);
        let mut k = SMatrix::<f64, 9, 9>::zeros();
        let mut mean_rotation = SMatrix::<f64, 1, 9>::zeros();
        for l in &MIDSIDE_POINTS {
            let (b, w) = Self::membrane_rows(g, &map, l);
            k += b.transpose() * d * b * (g.area / 3.0);
            mean_rotation += w / 3.0;
        }
        // θ̄z − ω̄.
        let mut c = -mean_rotation;
        for i in 0..3 {
            c[3 * i + 2] += 1.0 / 3.0;
        }
        let gamma = drilling_factor * self.material.shear_modulus() * h;
        k + c.transpose() * c * (gamma * g.area)
    }

    /// DKT rotations `[βx, βy]` at the six nodes of the quadratic field (corners, mid-sides of
    /// [`EDGES`]) as rows on the 9 bending DOFs `[w, θx, θy]` per node: 12×9, rows `2a`, `2a+1`.
    fn dkt_nodal_rotations(g: &PlaneGeometry) -> SMatrix<f64, 12, 9> {
        // Corner gradients ∇wᵢ = −βᵢ = (−θy, θx) as rows on the DOFs.
        let grad_w = |i: usize| {
            let mut r = SMatrix::<f64, 2, 9>::zeros();
            r[(0, 3 * i + 2)] = -1.0;
            r[(1, 3 * i + 1)] = 1.0;
            r
        };
        let mut t = SMatrix::<f64, 12, 9>::zeros();
        for i in 0..3 {
            t.fixed_view_mut::<2, 9>(2 * i, 0).copy_from(&(-grad_w(i)));
        }
        for (k, &(i, j)) in EDGES.iter().enumerate() {
            let d = g.xy[j] - g.xy[i];
            let len = d.norm();
            let s = d / len;
            let n = Vector2::new(-s.y, s.x);
            let (gi, gj) = (grad_w(i), grad_w(j));
            // Cubic w along the edge: w,s(mid) = 3/(2l)(wⱼ − wᵢ) − ¼(w,sᵢ + w,sⱼ).
            let mut ws = (s.transpose() * (gi + gj)) * -0.25;
            ws[3 * j] += 1.5 / len;
            ws[3 * i] -= 1.5 / len;
            // Linear normal slope: w,n(mid) = ½(w,nᵢ + w,nⱼ).
            let wn = (n.transpose() * (gi + gj)) * 0.5;
            let grad_mid = s * ws + n * wn;
            t.fixed_view_mut::<2, 9>(2 * (3 + k), 0)
                .copy_from(&(-grad_mid));
        }
        t
    }

    /// DKT curvature rows `κ = [βx,x, βy,y, βx,y + βy,x]` at area coordinates `l`.
    fn dkt_curvature(
        g: &PlaneGeometry,
        nodal: &SMatrix<f64, 12, 9>,
        l: &[f64; 3],
    ) -> SMatrix<f64, 3, 9> {
        let (_, dn) = quadratic_shape(l, &g.grad);
        let mut b = SMatrix::<f64, 3, 9>::zeros();
        for (a, d) in dn.iter().enumerate() {
            let bx = nodal.row(2 * a);
            let by = nodal.row(2 * a + 1);
            b.set_row(0, &(b.row(0) + bx * d.x));
            b.set_row(1, &(b.row(1) + by * d.y));
            b.set_row(2, &(b.row(2) + bx * d.y + by * d.x));
        }
        b
    }

    /// DKT plate stiffness; 9×9 per node `[w, θx, θy]`.
    fn bending_stiffness(&self, g: &PlaneGeometry) -> SMatrix<f64, 9, 9> {
        let d_b = plane_stress(self.material) * (self.thickness.powi(3) / 12.0);
        let nodal = Self::dkt_nodal_rotations(g);
        let mut k = SMatrix::<f64, 9, 9>::zeros();
        for l in &MIDSIDE_POINTS {
            let b = Self::dkt_curvature(g, &nodal, l);
            k += b.transpose() * d_b * b * (g.area / 3.0);
        }
        k
    }

    /// Gradients of the area coordinates in the element plane (constant, 1/m) and the area
    /// (m²), after the degeneracy checks; for the geometric stiffness built in
    /// [`super::geometric`].
    pub(crate) fn plane_gradients(&self) -> Result<([Vector2<f64>; 3], f64), ElementError> {
        let g = self.plane_geometry()?;
        Ok((g.grad, g.area))
    }

    /// An 18×18 matrix in the element frame (node-major `[u, v, w, θx, θy, θz]` local
    /// components) rotated to global axes, as the stiffness is: `Tᵀ A T`.
    pub(crate) fn local_to_global(&self, local: &Mat18) -> Result<Mat18, ElementError> {
        Ok(to_global(local, &self.local_frame()?))
    }

    /// Shape measures for warnings; never fails (NaN where undefined).
    pub fn quality(&self) -> TriangleQuality {
        let lengths = self.edge_lengths();
        let max_edge = lengths.iter().copied().fold(f64::NAN, f64::max);
        let min_edge = lengths.iter().copied().fold(f64::NAN, f64::min);
        let sum_sq: f64 = lengths.iter().map(|l| l * l).sum();
        let angles: [f64; 3] = std::array::from_fn(|i| {
            let a = self.x[(i + 1) % 3] - self.x[i];
            let b = self.x[(i + 2) % 3] - self.x[i];
            a.cross(&b).norm().atan2(a.dot(&b)).to_degrees()
        });
        let degenerate = self.local_frame().is_err();
        let or_nan = |v: f64| if degenerate { f64::NAN } else { v };
        TriangleQuality {
            aspect_ratio: max_edge / min_edge,
            shape_factor: or_nan(4.0 * 3f64.sqrt() * self.area() / sum_sq),
            min_angle_deg: or_nan(angles.iter().copied().fold(f64::NAN, f64::min)),
            max_angle_deg: or_nan(angles.iter().copied().fold(f64::NAN, f64::max)),
        }
    }

    /// Global consistent nodal loads (18) of a uniform pressure `p` (Pa) along the normal e3:
    /// `pA/3` on each node.
    pub fn pressure_load(&self, p: f64) -> Result<[f64; 18], ElementError> {
        let frame = self.local_frame()?;
        let e3: Vector3<f64> = frame.row(2).transpose();
        let f = e3 * (p * self.area() / 3.0);
        let mut out = [0.0; 18];
        for a in 0..3 {
            out[DOFS_PER_NODE * a..DOFS_PER_NODE * a + 3].copy_from_slice(f.as_slice());
        }
        Ok(out)
    }

    /// Membrane forces and bending moments at the centroid from the element's 18 global nodal
    /// DOFs `u` (node-major), in the element frame ([`TriangleShellElement::local_frame`]);
    /// same conventions as the quadrilateral's [`ShellResultants`]. The Allman strain and the
    /// DKT curvature are linear over the element; the centroid value is their mean.
    pub fn stress_resultants(&self, u: &[f64; 18]) -> Result<ShellResultants, ElementError> {
        self.check_stiffness_properties()?;
        let g = self.plane_geometry()?;
        let mut um = SVector::<f64, 9>::zeros();
        let mut ub = SVector::<f64, 9>::zeros();
        for a in 0..3 {
            let global = |c: usize| Vector3::from_column_slice(&u[6 * a + c..6 * a + c + 3]);
            let t = g.frame * global(0);
            let r = g.frame * global(3);
            um[3 * a] = t.x;
            um[3 * a + 1] = t.y;
            um[3 * a + 2] = r.z;
            ub[3 * a] = t.z;
            ub[3 * a + 1] = r.x;
            ub[3 * a + 2] = r.y;
        }
        let centroid = [1.0 / 3.0; 3];
        let (b, _) = Self::membrane_rows(&g, &Self::allman_map(&g), &centroid);
        let kappa = Self::dkt_curvature(&g, &Self::dkt_nodal_rotations(&g), &centroid);
        let d = plane_stress(self.material);
        let h = self.thickness;
        let n = d * (b * um) * h;
        let m = d * (kappa * ub) * (h.powi(3) / 12.0);
        Ok(ShellResultants {
            frame: g.frame,
            membrane: [n.x, n.y, n.z],
            bending: [m.x, m.y, m.z],
        })
    }
}

/// Local DOF components of the membrane (`u, v, θz`) and bending (`w, θx, θy`) sub-matrices.
const MEMBRANE_COMPONENTS: [usize; 3] = [0, 1, 5];
const BENDING_COMPONENTS: [usize; 3] = [2, 3, 4];

/// Adds a 9×9 (3 components per node) sub-matrix into the 18×18 local matrix.
fn scatter(target: &mut Mat18, sub: &SMatrix<f64, 9, 9>, components: &[usize; 3]) {
    for a in 0..3 {
        for (ca, &ga) in components.iter().enumerate() {
            for b in 0..3 {
                for (cb, &gb) in components.iter().enumerate() {
                    target[(DOFS_PER_NODE * a + ga, DOFS_PER_NODE * b + gb)] +=
                        sub[(3 * a + ca, 3 * b + cb)];
                }
            }
        }
    }
}

/// `Tᵀ A T` with `T` block diagonal, the rotation `R` (rows e1, e2, e3) on each node's
/// translations and rotations; exactly symmetric.
fn to_global(local: &Mat18, frame: &Matrix3<f64>) -> Mat18 {
    let mut r6 = SMatrix::<f64, 6, 6>::zeros();
    r6.fixed_view_mut::<3, 3>(0, 0).copy_from(frame);
    r6.fixed_view_mut::<3, 3>(3, 3).copy_from(frame);
    let mut global = Mat18::zeros();
    for a in 0..3 {
        for b in a..3 {
            let l_ab = (local.fixed_view::<6, 6>(6 * a, 6 * b)
                + local.fixed_view::<6, 6>(6 * b, 6 * a).transpose())
                * 0.5;
            let mut gm = r6.transpose() * l_ab * r6;
            if a == b {
                gm = (gm + gm.transpose()) * 0.5;
            }
            global.fixed_view_mut::<6, 6>(6 * a, 6 * b).copy_from(&gm);
            global
                .fixed_view_mut::<6, 6>(6 * b, 6 * a)
                .copy_from(&gm.transpose());
        }
    }
    global
}
