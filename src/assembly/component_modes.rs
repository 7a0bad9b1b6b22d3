//! Component modal damping: a flexible body damped mode by mode, as a multibody code damps it.
//!
//! **Model.** A body is one part or several (`damping.component_modes[i]`): its beams, shells
//! and springs give its stiffness `K_p`, its beams, shells and point masses its mass `M_p`
//! (elastic stiffness only: a prestress is the assembly's, not the body's). Its modes are those
//! of `K_p φ = ω² M_p φ` on the reduced DOFs the body touches, through the model's own
//! constraint transformation `u = T q`:
//! - **Interfaces to the rest are free.** DOFs the body shares with other parts (a common
//!   node, a joint, a rigid link) are ordinary free DOFs of the body, which carries only its own
//!   stiffness and mass there. This is what ADAMS damps: a flexible body's modes are the
//!   orthonormalised Craig–Bampton modes, i.e. the body's free–free modes within the
//!   Craig–Bampton basis, on which `CRATIO` acts (the fixed-interface and constraint modes are
//!   not kept apart). It is also what the physics asks for: the body's rigid motion then lies in
//!   the span of its zero-frequency modes, which get no damping, and every elastic mode is
//!   M-orthogonal to it, so `C_p r = 0` for each rigid motion r of the body: carrying a body
//!   around (a link swinging with the linkage, a wing flapping) dissipates nothing, only
//!   deforming it does. Fixed-interface modes are not M-orthogonal to the body's rigid
//!   motions and would damp the mechanism's swing.
//! - **Supports stay.** A support holds the body to the ground, which is no other body; its
//!   fixed DOFs are absent from the reduced DOFs, so the body's modes are those of the body on
//!   its supports (a clamped link vibrates on its clamp). A body that is the whole model thus
//!   has the model's own modes, and a constant ratio ζ gives every mode exactly ζ.
//! - **Massless interface DOFs** (an interface node where the body has stiffness but no mass,
//!   such as a spring's far end) are condensed statically: the shift-invert reduction gives
//!   them μ = 0, λ = ∞, and they are no modes ([`body_modes`]).
//! - **Every mode is kept**: the body is solved densely (up to [`MAX_COMPONENT_DOFS`] DOFs) and
//!   all its finite modes damped, so no deformation of the body escapes its damping (ADAMS
//!   damps what its modal neutral file holds; here that is the body's whole finite element
//!   model). Modes with `ω² ≤ RIGID_SHIFT_FRACTION · |σ|` ([`RIGID_SHIFT_FRACTION`]) are the
//!   body's rigid and mechanism modes and get none.
//!
//! **Damping matrix.** With the mass-normalised body modes `Φ_p` and each mode's ratio
//! `ζᵢ = ratio` or the ratio of the first band whose `below_hz` exceeds `ωᵢ/2π`,
//! `C_p = M_p Φ_p diag(2ζᵢωᵢ) Φ_pᵀ M_p` (the classical damping matrix formed from modal ratios,
//! Chopra, *Dynamics of Structures*, §11.4; `Φ_pᵀ C_p Φ_p = diag(2ζᵢωᵢ)`). The bodies'
//! matrices add to the model's viscous damping (with Rayleigh and dashpots), which makes it
//! non-proportional unless one body is the whole model: the damping ratios come from the
//! complex modes ([`crate::modal::complex`]).

use std::collections::BTreeSet;
use std::f64::consts::PI;

use faer::Mat;
use sprs::{CsMat, TriMat};

use super::scatter::congruence;
use super::{with_beam_element, with_shell_element, System};
use crate::design::damping::ComponentModes;
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::modal::energy::{UNNAMED_BEAMS, UNNAMED_POINT_MASSES, UNNAMED_SHELLS, UNNAMED_SPRINGS};

/// The body's shift `σ = −BODY_SHIFT_FRACTION · ‖K_p‖_F/‖M_p‖_F` (a scale of the top of its
/// spectrum): far enough below 0 that its rigid modes are no near-singular pivot, close enough
/// that the low modes keep their digits (absolute error about ε|σ|, 10⁻²⁰ of the top).
pub const BODY_SHIFT_FRACTION: f64 = 1e-4;

/// Body modes with `ω² ≤ RIGID_SHIFT_FRACTION · |σ|` are its rigid (and mechanism) modes: the
/// solve resolves ω² to about nε|σ| ≤ 4·10⁻¹³|σ|, and a genuine mode this soft (below 10⁻¹³ of
/// the body's spectrum scale) would carry a negligible 2ζω anyway.
pub const RIGID_SHIFT_FRACTION: f64 = 1e-9;

/// `μ` below this fraction of the largest are massless directions (λ = ∞), not modes.
const MASSLESS_MU_FRACTION: f64 = 1e-10;

/// All finite modes of `K φ = ω² M φ` (ascending, mass-normalised) and the shift used, by the
/// shift-invert reduction `C = L⁻¹ M L⁻ᵀ`, `K − σM = LLᵀ` (as [`crate::solve::dense`]):
/// massless DOFs give `μ = 0` and drop out, i.e. they are condensed statically. `None` when
/// `K − σM` is not positive definite (a DOF with neither stiffness nor mass).
fn body_modes(k: &Mat<f64>, m: &Mat<f64>) -> Option<(Vec<f64>, Mat<f64>, f64)> {
    let n = k.nrows();
    let frob = |a: &Mat<f64>| a.norm_l2();
    let scale = frob(k) / frob(m);
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let sigma = -BODY_SHIFT_FRACTION * scale;
    let a = Mat::<f64>::from_fn(n, n, |i, j| k[(i, j)] - sigma * m[(i, j)]);
    let llt = a.llt(faer::Side::Lower).ok()?;
    let par = faer::get_global_parallelism();
    let c = crate::solve::dense::reduce_symmetric(llt.L(), m.clone(), par);
    let evd = c.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let mu = evd.S().column_vector();
    let u = evd.U();
    let mu_max = (0..n).map(|i| mu[i]).fold(0.0, f64::max);
    if mu_max <= 0.0 {
        return None;
    }
    // faer's μ ascend: descending index is ascending λ.
    let keep: Vec<usize> = (0..n)
        .rev()
        .filter(|&i| mu[i] > MASSLESS_MU_FRACTION * mu_max)
        .collect();
    let mut vectors = Mat::<f64>::from_fn(n, keep.len(), |r, c| u[(r, keep[c])]);
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        llt.L().transpose(),
        vectors.as_mut(),
        par,
    );
    let values: Vec<f64> = keep.iter().map(|&i| sigma + 1.0 / mu[i]).collect();
    let mv = m * &vectors;
    for col in 0..vectors.ncols() {
        let q: f64 = (0..n).map(|r| vectors[(r, col)] * mv[(r, col)]).sum();
        if !(q.is_finite() && q > 0.0) {
            return None;
        }
        let s = 1.0 / q.sqrt();
        for r in 0..n {
            vectors[(r, col)] *= s;
        }
    }
    Some((values, vectors, sigma))
}

/// Largest body (reduced DOFs it touches) solved for its modes: a dense O(n³) solve and an n²
/// damping block (a few seconds and 30 MB at this size).
pub const MAX_COMPONENT_DOFS: usize = 2000;

/// One body's modes and damping.
#[derive(Debug, Clone)]
pub struct ComponentDamping {
    /// Key path, `damping.component_modes[i]`.
    pub source: String,
    /// Reduced DOFs the body touches.
    pub dofs: usize,
    /// Its finite modes (all damped except the rigid ones).
    pub modes: usize,
    /// Its rigid and mechanism modes (undamped).
    pub rigid_modes: usize,
    /// Frequencies of its elastic modes, Hz, ascending.
    pub frequencies_hz: Vec<f64>,
    /// Their damping ratios.
    pub ratios: Vec<f64>,
}

/// The summed `C_p` of every body on the reduced DOFs (`None` without bodies or when none
/// damps), with each body's modes.
pub fn component_damping(
    design: &Design,
    mesh: &Mesh,
    system: &System,
    file: &str,
) -> Result<(Option<CsMat<f64>>, Vec<ComponentDamping>), Error> {
    let Some(entries) = design.damping.as_ref().map(|d| &d.component_modes) else {
        return Ok((None, Vec::new()));
    };
    let n_red = system.reduction.reduced_dofs();
    let mut total = TriMat::new((n_red, n_red));
    let mut bodies = Vec::new();
    let mut any = false;
    for (i, entry) in entries.iter().enumerate() {
        let source = format!("damping.component_modes[{i}]");
        let (triplets, body) = one_body(design, mesh, system, entry, &source, file)?;
        for (r, c, v) in triplets {
            total.add_triplet(r, c, v);
            any = true;
        }
        bodies.push(body);
    }
    Ok((any.then(|| total.to_csc()), bodies))
}

/// The body's stiffness and mass on all nodal DOFs.
fn body_matrices(
    design: &Design,
    mesh: &Mesh,
    parts: &BTreeSet<&str>,
    file: &str,
) -> Result<(CsMat<f64>, CsMat<f64>), Error> {
    let n_full = mesh.node_count() * DOFS_PER_NODE;
    let mut k = TriMat::new((n_full, n_full));
    let mut m = TriMat::new((n_full, n_full));
    let add = |kt: &mut TriMat<f64>, nodes: &[usize], a: &[f64], size: usize| {
        for r in 0..size {
            for c in 0..size {
                let v = a[r + c * size];
                if v != 0.0 {
                    let dr = nodes[r / DOFS_PER_NODE] * DOFS_PER_NODE + r % DOFS_PER_NODE;
                    let dc = nodes[c / DOFS_PER_NODE] * DOFS_PER_NODE + c % DOFS_PER_NODE;
                    kt.add_triplet(dr, dc, v);
                }
            }
        }
    };
    for (i, b) in mesh.beams.iter().enumerate() {
        let part = design.beams[b.line]
            .part
            .as_deref()
            .unwrap_or(UNNAMED_BEAMS);
        if parts.contains(part) {
            let (ke, me) = with_beam_element(design, mesh, i, file, |el| {
                Ok((el.stiffness()?, el.consistent_mass()?))
            })?;
            add(&mut k, &b.nodes, ke.as_slice(), 12);
            add(&mut m, &b.nodes, me.as_slice(), 12);
        }
    }
    for (i, s) in mesh.shells.iter().enumerate() {
        let part = design.shells[s.patch]
            .part
            .as_deref()
            .unwrap_or(UNNAMED_SHELLS);
        if parts.contains(part) {
            let (ke, me) = with_shell_element(design, mesh, i, file, |el| {
                Ok((el.stiffness()?, el.consistent_mass()?))
            })?;
            add(&mut k, &s.nodes, ke.as_slice(), 24);
            add(&mut m, &s.nodes, me.as_slice(), 24);
        }
    }
    let node = |p: usize| mesh.point_nodes[p].expect("used point");
    for s in &design.springs {
        if !parts.contains(s.part.as_deref().unwrap_or(UNNAMED_SPRINGS)) {
            continue;
        }
        let Some((axis, offset)) = s.axis_and_offset() else {
            continue;
        };
        let signs = [1.0, -1.0];
        for (a, &pa) in s.points.iter().enumerate() {
            for (b, &pb) in s.points.iter().enumerate() {
                for r in 0..3 {
                    for c in 0..3 {
                        k.add_triplet(
                            node(pa) * DOFS_PER_NODE + offset + r,
                            node(pb) * DOFS_PER_NODE + offset + c,
                            signs[a] * signs[b] * s.stiffness * axis[r] * axis[c],
                        );
                    }
                }
            }
        }
    }
    for pm in &design.point_masses {
        if !parts.contains(pm.part.as_deref().unwrap_or(UNNAMED_POINT_MASSES)) {
            continue;
        }
        let n = node(pm.point);
        for c in 0..3 {
            m.add_triplet(n * DOFS_PER_NODE + c, n * DOFS_PER_NODE + c, pm.mass);
        }
        if let Some(inertia) = pm.inertia {
            for (c, &j) in inertia.iter().enumerate() {
                m.add_triplet(n * DOFS_PER_NODE + 3 + c, n * DOFS_PER_NODE + 3 + c, j);
            }
        }
    }
    Ok((k.to_csc(), m.to_csc()))
}

type Triplets = Vec<(usize, usize, f64)>;

fn one_body(
    design: &Design,
    mesh: &Mesh,
    system: &System,
    entry: &ComponentModes,
    source: &str,
    file: &str,
) -> Result<(Triplets, ComponentDamping), Error> {
    let parts: BTreeSet<&str> = entry.part_names().into_iter().collect();
    let (k_full, m_full) = body_matrices(design, mesh, &parts, file)?;
    let t = &system.reduction.t;
    let (kr, mr) = (congruence(&k_full, t), congruence(&m_full, t));
    // The reduced DOFs the body touches, ascending.
    let mut touched = vec![false; kr.rows()];
    for a in [&kr, &mr] {
        for (v, (r, c)) in a.iter() {
            if *v != 0.0 {
                touched[r] = true;
                touched[c] = true;
            }
        }
    }
    let dofs: Vec<usize> = (0..touched.len()).filter(|&j| touched[j]).collect();
    let nd = dofs.len();
    let mut body = ComponentDamping {
        source: source.to_string(),
        dofs: nd,
        modes: 0,
        rigid_modes: 0,
        frequencies_hz: Vec::new(),
        ratios: Vec::new(),
    };
    if nd == 0 {
        return Ok((Vec::new(), body));
    }
    if nd > MAX_COMPONENT_DOFS {
        return Err(Error::invalid(
            file,
            source,
            format!(
                "the body touches {nd} DOFs, more than the {MAX_COMPONENT_DOFS} its dense modal solve allows: damp a large part with a loss factor (damping.parts) instead"
            ),
        ));
    }
    let mut local = vec![usize::MAX; kr.rows()];
    for (l, &g) in dofs.iter().enumerate() {
        local[g] = l;
    }
    let sub = |a: &CsMat<f64>| {
        let mut tri = TriMat::new((nd, nd));
        for (v, (r, c)) in a.iter() {
            if *v != 0.0 {
                tri.add_triplet(local[r], local[c], *v);
            }
        }
        tri.to_csc::<usize>()
    };
    let (kb, mb) = (sub(&kr), sub(&mr));
    let dense = |a: &CsMat<f64>| {
        let mut d = Mat::<f64>::zeros(nd, nd);
        for (v, (r, c)) in a.iter() {
            d[(r, c)] += *v;
        }
        d
    };
    let (kdense, mdense) = (dense(&kb), dense(&mb));
    let Some((eigenvalues, vectors, sigma)) = body_modes(&kdense, &mdense) else {
        return Err(Error::invalid(
            file,
            source,
            "the body's own modes could not be solved: its stiffness and mass leave a DOF with neither (check that the body has mass)",
        ));
    };
    let count = eigenvalues.len();
    body.modes = count;
    // C_p = B diag(2ζω) Bᵀ with B = M_p Φ_p.
    let mut weights = Vec::with_capacity(count);
    let mut kept = Vec::with_capacity(count);
    for (j, &lambda) in eigenvalues.iter().enumerate() {
        if lambda <= RIGID_SHIFT_FRACTION * sigma.abs() {
            body.rigid_modes += 1;
            continue;
        }
        let omega = lambda.sqrt();
        let f = omega / (2.0 * PI);
        let zeta = entry.ratio_at(f);
        body.frequencies_hz.push(f);
        body.ratios.push(zeta);
        if zeta > 0.0 {
            weights.push(2.0 * zeta * omega);
            kept.push(j);
        }
    }
    if kept.is_empty() {
        return Ok((Vec::new(), body));
    }
    let phi = Mat::<f64>::from_fn(nd, kept.len(), |r, c| vectors[(r, kept[c])]);
    let b = &mdense * &phi;
    let bw = Mat::<f64>::from_fn(nd, kept.len(), |r, c| b[(r, c)] * weights[c]);
    let c = &bw * b.transpose();
    let mut triplets = Vec::with_capacity(nd * nd);
    for cj in 0..nd {
        for ri in 0..nd {
            // Symmetrised against round-off.
            let v = 0.5 * (c[(ri, cj)] + c[(cj, ri)]);
            if v != 0.0 {
                triplets.push((dofs[ri], dofs[cj], v));
            }
        }
    }
    Ok((triplets, body))
}
