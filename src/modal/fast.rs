//! Fast modal evaluation of many designs of one topology: the lowest frequencies and shapes of
//! each design of an optimiser's search in a few milliseconds, equal to those of
//! [`super::analyze_design`] to round-off of the converged eigenpairs.
//!
//! Model: the same linear modal analysis as `analyze` — the design's beam, shell, point-mass
//! and spring matrices, the constraints eliminated exactly (`u = T q`, Cook et al.,
//! *Concepts and Applications of FEA*, §9.2), `Tᵀ K T φ = λ Tᵀ M T φ` — with no prestress and
//! proportional (Rayleigh) damping only.
//!
//! What is shared between designs, built once from a reference design ([`FastModal::new`]):
//! the mesh topology (element and spring node lists, point-mass nodes, node count), the
//! constraint equations and hence `T` (supports, revolute joints about fixed axes: an
//! actuator's joints all turn about the fuselage axis x, so `T` is the same for every set of
//! link lengths and crank angles), a scatter plan taking each element matrix entry straight
//! to its slot in the lower triangle of the reduced matrices (weights `T_ia T_jb`), the fixed
//! sparsity pattern of those matrices (no entry dropped, so the pattern cannot change with
//! the values), its ordering and symbolic Cholesky factorization
//! ([`crate::solve::fixed_pattern`]), and the reference design's converged modes as the start
//! block of every solve. A design whose topology or constraint equations differ from the
//! reference is refused ([`FastModalError::Topology`]); the caller analyses it in full.
//!
//! Per design: mesh generation, the element matrices (links and the turned wing change with
//! every design), the planned scatter, one numeric factorization and a few subspace
//! iterations. Left out against `analyze`: report quantities (participation, strain energy
//! shares, scaled shapes), backward errors on the assembled matrices and the Sturm check; the
//! final front of an optimisation is re-analysed in full by `analyze`, which checks all of
//! them. Rigid-body modes are not classified (the actuators of the search are held by their
//! drive and have none); a mode with `λ ≤ 0` gets frequency 0.

use std::f64::consts::PI;

use faer::Mat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::assembly::constraints::{self, ConstraintEquation, Reduction};
use crate::assembly::{with_beam_element, with_shell_element};
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::solve::fixed_pattern::FixedPatternEigen;
use crate::solve::SolveError;

/// Relative residual every returned pair meets. The eigenvalue error is of the order of its
/// square times λ/gap (Rayleigh-quotient bound, Parlett, *The Symmetric Eigenvalue Problem*,
/// §11-7): about 1e-12 × 15 for the wing's membrane cluster (gap ≈ 7 %), far below the 1e-9
/// agreement with `analyze` the tests check.
pub const FAST_TOLERANCE: f64 = 1e-6;

/// Vectors per Krylov block beyond the wanted modes: the block spans the wanted modes and a
/// few neighbours of the reference design.
pub const EXTRA_VECTORS: usize = 3;

/// Why a fast evaluation did not give modes.
#[derive(Debug)]
pub enum FastModalError {
    /// The design's mesh or constraints differ from the reference's: analyse it in full.
    Topology(String),
    /// Meshing, element or solver failure of this design.
    Failed(Error),
}

impl std::fmt::Display for FastModalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FastModalError::Topology(s) => write!(f, "topology differs from the reference: {s}"),
            FastModalError::Failed(e) => write!(f, "{e}"),
        }
    }
}

/// The lowest modes of one design.
#[derive(Debug, Clone)]
pub struct FastModes {
    /// `λ = ω²`, ascending, rad²/s².
    pub eigenvalues: Vec<f64>,
    /// `√max(λ, 0) / 2π`, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Mass-normalised shapes on the reduced DOFs (`n × modes`).
    pub shapes: Mat<f64>,
    /// Relative residuals.
    pub residuals: Vec<f64>,
    /// Subspace iterations taken.
    pub iterations: usize,
    /// The converged subspace, a start block for a neighbouring design ([`FastModal::evaluate_from`]).
    pub block: Mat<f64>,
}

/// Where the entries of one element matrix go: `(entry of the column-major element matrix,
/// slot in the reduced lower-triangle values, weight T_ia T_jb)`.
type Plan = Vec<(u32, u32, f64)>;

/// The node lists of a design's matrix contributions, in assembly order.
#[derive(Debug, Clone, PartialEq)]
struct Topology {
    nodes: usize,
    /// Beams, then shells, then point masses, then springs: the nodes of each.
    groups: Vec<Vec<usize>>,
    equations: Vec<ConstraintEquation>,
}

/// The element matrices of one design, in the order of [`Topology::groups`].
struct Contributions {
    k: Vec<Vec<f64>>,
    m: Vec<Vec<f64>>,
}

/// The reusable structure of a family of designs.
pub struct FastModal {
    modes: usize,
    topology: Topology,
    reduction: Reduction,
    plans: Vec<Plan>,
    solver: FixedPatternEigen,
    /// The reference design's converged block: start of every solve.
    start: Mat<f64>,
}

impl FastModal {
    /// The structure of `reference` (a plain design: an actuator already expanded), with
    /// `modes` modes per evaluation. Solves the reference once from a seeded random block.
    pub fn new(reference: &Design, file: &str, modes: usize) -> Result<Self, Error> {
        let solve_err = |source: SolveError| Error::Solve {
            file: file.to_string(),
            source,
        };
        let mesh = Mesh::generate(reference, file)?;
        let topology = topology(reference, &mesh, file)?;
        let full = mesh.node_count() * DOFS_PER_NODE;
        let reduction = constraints::eliminate(full, &topology.equations);
        let n = reduction.reduced_dofs();
        if n == 0 {
            return Err(Error::invalid(
                file,
                "supports",
                "every degree of freedom is fixed: there is nothing left to vibrate",
            ));
        }
        // Rows of T: for each full DOF, its (reduced DOF, coefficient) terms.
        let mut t_rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); full];
        for (col, vec) in reduction.t.outer_iterator().enumerate() {
            for (row, &v) in vec.iter() {
                t_rows[row].push((col, v));
            }
        }
        // Pattern: every (a ≥ b) pair an element couples, plus the diagonal.
        let mut columns: Vec<Vec<usize>> = (0..n).map(|j| vec![j]).collect();
        let local_terms = |group: &[usize]| -> Vec<Vec<(usize, f64)>> {
            group
                .iter()
                .flat_map(|&node| (0..DOFS_PER_NODE).map(move |c| node * DOFS_PER_NODE + c))
                .map(|f| t_rows[f].clone())
                .collect()
        };
        for group in &topology.groups {
            let terms = local_terms(group);
            for ti in &terms {
                for tj in &terms {
                    for &(a, _) in ti {
                        for &(b, _) in tj {
                            if a >= b {
                                columns[b].push(a);
                            }
                        }
                    }
                }
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for c in &mut columns {
            c.sort_unstable();
            c.dedup();
            row_idx.extend_from_slice(c);
            col_ptr.push(row_idx.len());
        }
        let slot = |a: usize, b: usize| -> usize {
            let range = col_ptr[b]..col_ptr[b + 1];
            range.start
                + row_idx[range]
                    .binary_search(&a)
                    .expect("pattern holds every coupled pair")
        };
        let plans: Vec<Plan> = topology
            .groups
            .iter()
            .map(|group| {
                let terms = local_terms(group);
                let size = terms.len();
                let mut plan = Plan::new();
                for (lj, tj) in terms.iter().enumerate() {
                    for (li, ti) in terms.iter().enumerate() {
                        for &(a, wa) in ti {
                            for &(b, wb) in tj {
                                if a >= b {
                                    plan.push((
                                        (lj * size + li) as u32,
                                        slot(a, b) as u32,
                                        wa * wb,
                                    ));
                                }
                            }
                        }
                    }
                }
                plan
            })
            .collect();
        let solver = FixedPatternEigen::new(n, col_ptr, row_idx).map_err(solve_err)?;
        let q = (modes + EXTRA_VECTORS).min(n);
        if modes == 0 || q <= modes {
            return Err(Error::invalid(
                file,
                "modes",
                format!("{modes} modes cannot be computed on {n} degrees of freedom"),
            ));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(0x5EED_FA57);
        let random = Mat::<f64>::from_fn(n, q, |_, _| rng.gen_range(-1.0..1.0));
        let mut this = Self {
            modes,
            topology,
            reduction,
            plans,
            solver,
            start: random,
        };
        let first = this
            .evaluate_from(reference, file, None)
            .map_err(|e| match e {
                FastModalError::Failed(e) => e,
                FastModalError::Topology(s) => Error::invalid(file, "design", s),
            })?;
        this.start = first.block;
        Ok(this)
    }

    /// Reduced DOFs of the family.
    pub fn dofs(&self) -> usize {
        self.reduction.reduced_dofs()
    }

    /// The constraint reduction `u = T q` shared by every design.
    pub fn reduction(&self) -> &Reduction {
        &self.reduction
    }

    /// Nonzeros of the Cholesky factor (the per-solve work).
    pub fn factor_nonzeros(&self) -> usize {
        self.solver.factor_nonzeros()
    }

    /// The modes of `design` (plain, same topology as the reference), started from the
    /// reference's modes.
    pub fn evaluate(&self, design: &Design, file: &str) -> Result<FastModes, FastModalError> {
        self.evaluate_from(design, file, None)
    }

    /// [`Self::evaluate`] started from `start` (the block of a neighbouring design's
    /// [`FastModes`]), or from the reference's modes.
    pub fn evaluate_from(
        &self,
        design: &Design,
        file: &str,
        start: Option<&Mat<f64>>,
    ) -> Result<FastModes, FastModalError> {
        let mesh = Mesh::generate(design, file).map_err(FastModalError::Failed)?;
        let topo = topology(design, &mesh, file).map_err(FastModalError::Failed)?;
        if topo != self.topology {
            let what = if topo.nodes != self.topology.nodes {
                format!("{} nodes against {}", topo.nodes, self.topology.nodes)
            } else if topo.groups != self.topology.groups {
                "element connectivity".to_string()
            } else {
                "constraint equations".to_string()
            };
            return Err(FastModalError::Topology(what));
        }
        let parts = contributions(design, &mesh, file).map_err(FastModalError::Failed)?;
        let nnz = self.solver.nnz();
        let (mut k, mut m) = (vec![0.0; nnz], vec![0.0; nnz]);
        for ((plan, ke), me) in self.plans.iter().zip(&parts.k).zip(&parts.m) {
            for &(local, slot, w) in plan {
                let (local, slot) = (local as usize, slot as usize);
                k[slot] += w * ke[local];
                m[slot] += w * me[local];
            }
        }
        let start = start.unwrap_or(&self.start);
        let solution = self
            .solver
            .solve(&k, &m, self.modes, start.as_ref(), FAST_TOLERANCE)
            .map_err(|source| {
                FastModalError::Failed(Error::Solve {
                    file: file.to_string(),
                    source,
                })
            })?;
        let frequencies_hz = solution
            .eigenvalues
            .iter()
            .map(|&l| l.max(0.0).sqrt() / (2.0 * PI))
            .collect();
        Ok(FastModes {
            eigenvalues: solution.eigenvalues,
            frequencies_hz,
            shapes: solution.eigenvectors,
            residuals: solution.residuals,
            iterations: solution.iterations,
            block: solution.block,
        })
    }
}

impl FastModes {
    /// Mode `i` on all nodal DOFs (`u = T q`).
    pub fn full_shape(&self, reduction: &Reduction, i: usize) -> Vec<f64> {
        let q: Vec<f64> = (0..self.shapes.nrows())
            .map(|r| self.shapes[(r, i)])
            .collect();
        reduction.expand(&q)
    }
}

fn topology(design: &Design, mesh: &Mesh, file: &str) -> Result<Topology, Error> {
    let node = |p: usize| mesh.point_nodes[p].expect("used point");
    let mut groups: Vec<Vec<usize>> = Vec::new();
    groups.extend(mesh.beams.iter().map(|b| b.nodes.to_vec()));
    groups.extend(mesh.shells.iter().map(|s| s.nodes.to_vec()));
    groups.extend(design.point_masses.iter().map(|pm| vec![node(pm.point)]));
    groups.extend(
        design
            .springs
            .iter()
            .map(|s| s.points.iter().map(|&p| node(p)).collect()),
    );
    Ok(Topology {
        nodes: mesh.node_count(),
        groups,
        equations: crate::assembly::constraint_equations(design, mesh, file)?,
    })
}

/// Element, point-mass and spring matrices (column-major, on the group's nodes), as
/// [`crate::assembly::assemble`] forms them.
fn contributions(design: &Design, mesh: &Mesh, file: &str) -> Result<Contributions, Error> {
    let mut k = Vec::new();
    let mut m = Vec::new();
    for i in 0..mesh.beams.len() {
        let (ke, me) = with_beam_element(design, mesh, i, file, |el| {
            Ok((el.stiffness()?, el.consistent_mass()?))
        })?;
        k.push(ke.as_slice().to_vec());
        m.push(me.as_slice().to_vec());
    }
    for i in 0..mesh.shells.len() {
        let (ke, me) = with_shell_element(design, mesh, i, file, |el| {
            Ok((el.stiffness()?, el.consistent_mass()?))
        })?;
        k.push(ke.as_slice().to_vec());
        m.push(me.as_slice().to_vec());
    }
    const B: usize = DOFS_PER_NODE;
    for pm in &design.point_masses {
        let mut me = vec![0.0; B * B];
        for c in 0..3 {
            me[c * B + c] = pm.mass;
        }
        if let Some(inertia) = pm.inertia {
            for (c, &i) in inertia.iter().enumerate() {
                me[(3 + c) * B + 3 + c] = i;
            }
        }
        k.push(vec![0.0; B * B]);
        m.push(me);
    }
    for s in &design.springs {
        let Some((axis, offset)) = s.axis_and_offset() else {
            unreachable!("validated: a spring has an axis")
        };
        let count = s.points.len();
        let size = B * count;
        let signs = [1.0, -1.0];
        let mut ke = vec![0.0; size * size];
        for a in 0..count {
            for b in 0..count {
                for r in 0..3 {
                    for c in 0..3 {
                        let row = a * B + offset + r;
                        let col = b * B + offset + c;
                        ke[col * size + row] +=
                            signs[a] * signs[b] * s.stiffness * axis[r] * axis[c];
                    }
                }
            }
        }
        k.push(ke);
        m.push(vec![0.0; size * size]);
    }
    Ok(Contributions { k, m })
}
