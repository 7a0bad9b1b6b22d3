//! Damping matrices: the viscous damping of discrete dampers and the hysteretic stiffness
//! `K_η = Σₚ ηₚ Kₚ`, both on the reduced DOFs through the same constraint transformation
//! `u = T q` as K and M.
//!
//! - A dashpot of coefficient c acting on `n·(u̇₂ − u̇₁)` (or `n·u̇₁` to ground) adds `c b bᵀ`
//!   with the pattern `b = n` on point 2's DOFs and `−n` on point 1's; a rotational damper on a
//!   revolute joint is the same on the relative rotation of the joint's two nodes about its
//!   axis (which the joint's constraint leaves free). Reduced: `Tᵀ b`.
//! - The hysteretic part scales each lossy element's (or spring's) stiffness by its loss factor
//!   ([`crate::design::damping::loss_factor_of`]): the complex stiffness is `K + i K_η`
//!   (structural damping, Nastran `GE`, ANSYS `MP,DMPR`).
//!
//! - Component modal damping of flexible bodies, `C_p = M_p Φ_p diag(2ζᵢωᵢ) Φ_pᵀ M_p` on the
//!   reduced DOFs each body touches ([`super::component_modes`]).
//!
//! Rayleigh damping `αM + βK` needs no assembly of its own (see [`crate::modal::complex`]).

use nalgebra::Vector3;
use sprs::{CsMat, TriMat};

use super::scatter::congruence;
use super::{with_beam_element, with_shell_element, System};
use crate::design::damping::loss_factor_of;
use crate::design::{Design, Joint};
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::modal::energy::{UNNAMED_BEAMS, UNNAMED_SHELLS, UNNAMED_SPRINGS};

/// A discrete viscous damper on the reduced DOFs: `C = coefficient · b bᵀ`.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteDamper {
    /// Key path of the feature (`dampers[0]`, `joints[1].revolute.damping`).
    pub source: String,
    /// c, N·s/m or N·m·s/rad.
    pub coefficient: f64,
    /// Reduced pattern `Tᵀ b` (dense, one entry per reduced DOF).
    pub pattern: Vec<f64>,
}

/// Non-proportional damping of a model, on the reduced DOFs.
#[derive(Debug, Clone)]
pub struct DampingMatrices {
    /// Dashpots and joint dampers.
    pub dampers: Vec<DiscreteDamper>,
    /// `Σ c b bᵀ` of [`Self::dampers`], CSC (`None` without dampers).
    pub c_discrete: Option<CsMat<f64>>,
    /// `Tᵀ (Σₚ ηₚ Kₚ) T`, CSC (`None` without loss factors).
    pub k_loss: Option<CsMat<f64>>,
    /// `Σ C_p` of the damped bodies of `damping.component_modes`, CSC (`None` without them).
    pub c_component: Option<CsMat<f64>>,
    /// Each body's own modes and ratios.
    pub components: Vec<super::component_modes::ComponentDamping>,
}

/// Assembles the discrete dampers and the hysteretic stiffness of a meshed design.
pub fn assemble_damping(
    design: &Design,
    mesh: &Mesh,
    system: &System,
    file: &str,
) -> Result<DampingMatrices, Error> {
    let n_full = system.reduction.full_dofs;
    let node = |p: usize| mesh.point_nodes[p].expect("used point");
    let mut dampers = Vec::new();
    let reduce = |b: &[(usize, f64)]| -> Vec<f64> {
        let mut full = vec![0.0; n_full];
        for &(d, v) in b {
            full[d] += v;
        }
        system
            .reduction
            .t
            .outer_iterator()
            .map(|col| col.iter().map(|(r, &t)| t * full[r]).sum())
            .collect()
    };
    let pattern = |nodes: &[usize], axis: &Vector3<f64>, offset: usize| {
        let signs = [1.0, -1.0];
        let mut b = Vec::with_capacity(6);
        for (k, &n) in nodes.iter().enumerate() {
            for c in 0..3 {
                b.push((n * DOFS_PER_NODE + offset + c, signs[k] * axis[c]));
            }
        }
        b
    };
    for (i, d) in design.dampers.iter().enumerate() {
        let Some((axis, offset)) = d.axis_and_offset() else {
            unreachable!("validated: a damper has an axis")
        };
        let nodes: Vec<usize> = d.points.iter().map(|&p| node(p)).collect();
        dampers.push(DiscreteDamper {
            source: format!("dampers[{i}]"),
            coefficient: d.coefficient,
            pattern: reduce(&pattern(&nodes, &axis, offset)),
        });
    }
    for (i, j) in design.joints.iter().enumerate() {
        let Joint::Revolute {
            points,
            axis,
            damping: Some(c),
        } = j
        else {
            continue;
        };
        let n = Vector3::new(axis[0], axis[1], axis[2]).normalize();
        dampers.push(DiscreteDamper {
            source: format!("joints[{i}].revolute.damping"),
            coefficient: *c,
            pattern: reduce(&pattern(&[node(points[0]), node(points[1])], &n, 3)),
        });
    }
    let n_red = system.reduction.reduced_dofs();
    let c_discrete = (!dampers.is_empty()).then(|| {
        let mut tri = TriMat::new((n_red, n_red));
        for d in &dampers {
            let nz: Vec<(usize, f64)> = d
                .pattern
                .iter()
                .enumerate()
                .filter(|(_, v)| **v != 0.0)
                .map(|(j, v)| (j, *v))
                .collect();
            for &(r, a) in &nz {
                for &(c, b) in &nz {
                    tri.add_triplet(r, c, d.coefficient * a * b);
                }
            }
        }
        tri.to_csc()
    });

    // Hysteretic stiffness: each lossy element's stiffness scaled by its loss factor.
    let mut tri = TriMat::new((n_full, n_full));
    let mut lossy = false;
    let mut add_block = |nodes: &[usize], k: &[f64], size: usize, eta: f64| {
        for a in 0..size {
            for b in 0..size {
                let v = eta * k[a + b * size];
                if v != 0.0 {
                    let ra = nodes[a / DOFS_PER_NODE] * DOFS_PER_NODE + a % DOFS_PER_NODE;
                    let rb = nodes[b / DOFS_PER_NODE] * DOFS_PER_NODE + b % DOFS_PER_NODE;
                    tri.add_triplet(ra, rb, v);
                }
            }
        }
    };
    for (i, b) in mesh.beams.iter().enumerate() {
        let line = &design.beams[b.line];
        let eta = loss_factor_of(
            design,
            line.part.as_deref().unwrap_or(UNNAMED_BEAMS),
            Some(&line.material),
        );
        if eta > 0.0 {
            let k = with_beam_element(design, mesh, i, file, |el| el.stiffness())?;
            add_block(&b.nodes, k.as_slice(), 12, eta);
            lossy = true;
        }
    }
    for (i, s) in mesh.shells.iter().enumerate() {
        let patch = &design.shells[s.patch];
        let eta = loss_factor_of(
            design,
            patch.part.as_deref().unwrap_or(UNNAMED_SHELLS),
            Some(&patch.material),
        );
        if eta > 0.0 {
            let k = with_shell_element(design, mesh, i, file, |el| el.stiffness())?;
            add_block(&s.nodes, k.as_slice(), 24, eta);
            lossy = true;
        }
    }
    for s in &design.springs {
        let eta = loss_factor_of(design, s.part.as_deref().unwrap_or(UNNAMED_SPRINGS), None);
        if eta <= 0.0 {
            continue;
        }
        let Some((axis, offset)) = s.axis_and_offset() else {
            continue;
        };
        let nodes: Vec<usize> = s.points.iter().map(|&p| node(p)).collect();
        let b = pattern(&nodes, &axis, offset);
        for &(r, a) in &b {
            for &(c, v) in &b {
                tri.add_triplet(r, c, eta * s.stiffness * a * v);
            }
        }
        lossy = true;
    }
    let k_loss = lossy.then(|| congruence(&tri.to_csc(), &system.reduction.t));
    let (c_component, components) =
        super::component_modes::component_damping(design, mesh, system, file)?;
    Ok(DampingMatrices {
        dampers,
        c_discrete,
        k_loss,
        c_component,
        components,
    })
}
