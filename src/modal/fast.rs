//! Fast modal evaluation of many designs of one topology: the lowest frequencies and shapes of
//! each design of an optimiser's search in a few milliseconds, equal to those of
//! [`super::analyze_design`] within about 1e-10 relative (the square of the residual
//! tolerance [`FAST_TOLERANCE`]; `tests/fast_modal.rs` checks 1e-9).
//!
//! Model: the same linear modal analysis as `analyze` — the design's beam, 4-node and 3-node
//! shell, point-mass and spring matrices, the constraints eliminated exactly (`u = T q`, Cook et al.,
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
//! Per design: mesh generation, the element matrices — the links' and 3-node shells' computed
//! afresh (the links' lengths and angles change with every design), the wing's 4-node shells rotated from the
//! reference's when their nodes are a rigid motion of the reference's (within
//! [`RIGID_MOTION_TOLERANCE`]: the wing only turns with the rocker) — the planned scatter, one
//! numeric factorization and a few restarts of the block Krylov iteration from a start block
//! near the wanted modes. Left out against `analyze`: report quantities (participation, strain
//! energy shares, scaled shapes), backward errors on the assembled matrices and the Sturm
//! check; the final front of an optimisation is re-analysed in full by `analyze`, which checks
//! all of them. Rigid-body modes are not classified (the actuators of the search are held by their
//! drive and have none); a mode with `λ ≤ 0` gets frequency 0.

use std::f64::consts::PI;
use std::time::Instant;

use faer::Mat;
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::assembly::constraints::{self, ConstraintEquation, Reduction};
use crate::assembly::{with_beam_element, with_shell_element, with_triangle_element};
use crate::design::Design;
use crate::element::shell::ShellElement;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::solve::fixed_pattern::FixedPatternEigen;
use crate::solve::SolveError;

/// Relative residual every returned pair meets. The eigenvalues are Rayleigh quotients, whose
/// error is of the order of the residual squared (Parlett, *The Symmetric Eigenvalue Problem*,
/// §11-7): measured on the shipped actuator, the relative eigenvalue error of a pair with
/// residual r is about r² (r = 7e-6 → 5e-11, 5.5e-5 → 2.6e-9, 1.7e-4 → 3e-8, against the
/// converged value), so 1e-5 gives frequencies within about 1e-10 of the exact pencil's, ten
/// times below the 1e-9 agreement with `analyze` the tests check.
pub const FAST_TOLERANCE: f64 = 1e-5;

/// Vectors per Krylov block beyond the wanted modes: the block spans the wanted modes and
/// their nearest neighbours of the reference design. Measured on the stroke evaluation of the
/// shipped actuator (3 modes, 8 crank angles, tolerance 1e-5), vectors solved per evaluation:
/// 1 extra × 3 blocks 35, 2 × 3 41, 2 × 2 41, 3 × 2 47, 3 × 3 49, 5 × 2 57 with the pairs
/// checked only before a restart; checked after every block (up to 4 blocks per restart):
/// 1 extra 32, 2 extra 36, 3 extra 42. 2 is taken (one extra vector alone makes a start
/// block deficient in a wanted mode too likely).
pub const EXTRA_VECTORS: usize = 2;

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
    /// Restarts of the Krylov basis taken (the first basis counts as one).
    pub iterations: usize,
    /// Block solves with the factor.
    pub block_solves: usize,
    /// The converged subspace, a start block for a neighbouring design ([`FastModal::evaluate_from`]).
    pub block: Mat<f64>,
    /// Wall time of each stage of this evaluation.
    pub seconds: FastStageSeconds,
    /// Shell elements whose matrices were rotated from the reference's (the others were
    /// computed).
    pub rotated_shells: usize,
}

/// Wall time of the stages of one fast evaluation, s.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FastStageSeconds {
    /// Mesh generation and the topology check.
    pub mesh: f64,
    /// Element, point-mass and spring matrices.
    pub elements: f64,
    /// The planned scatter into the reduced matrices.
    pub assembly: f64,
    /// Numeric factorization and the block Krylov iterations.
    pub solve: f64,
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
    /// Shell elements rotated from the reference's instead of computed.
    rotated_shells: usize,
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
    /// The reference's shell elements, reused under a rigid rotation.
    shells: Vec<ShellReference>,
}

/// Relative tolerance of the rigid-motion test of [`ShellReference::rotation_to`]: edge vectors
/// that differ from the rotated reference's by more than this fraction of the longest edge
/// make the element be computed afresh. Coordinates carry round-off of about 1e-16 of the
/// model size (0.3 m) against edges of about 1e-2 m, 1e-14 of an edge; a geometry difference
/// at the tolerance changes the element matrices by about as much, far below the 1e-9
/// frequency agreement with `analyze` the tests check.
pub const RIGID_MOTION_TOLERANCE: f64 = 1e-11;

/// A shell element of the reference design: its geometry, section and matrices. An element
/// of another design whose nodes are a rigid motion of these (the wing, which only turns with
/// the rocker and moves with its tip) and whose thickness and material are the same has the
/// matrices `Q_b K Q_bᵀ`, `Q_b M Q_bᵀ` with `Q_b` the rotation on each translation and
/// rotation triple: a flat-shell element is frame-indifferent (its local axes and in-plane
/// coordinates are built from the node positions, so a rotation of the nodes rotates only
/// the local-to-global transformation; Cook et al., §6.3).
struct ShellReference {
    /// Edges x₁ − x₀, x₂ − x₀, x₃ − x₀, m.
    edges: [Vector3<f64>; 3],
    /// Rows: the element's edge frame (global → frame).
    frame: Matrix3<f64>,
    thickness: f64,
    /// Young's modulus, Poisson's ratio and density.
    material: [f64; 3],
    /// Column-major 24 × 24 stiffness and consistent mass.
    k: Vec<f64>,
    m: Vec<f64>,
}

impl ShellReference {
    fn new(el: &ShellElement, k: &[f64], m: &[f64]) -> Option<Self> {
        let edges = [1, 2, 3].map(|i| el.x[i] - el.x[0]);
        Some(Self {
            edges,
            frame: edge_frame(&edges)?,
            thickness: el.thickness,
            material: material_key(el),
            k: k.to_vec(),
            m: m.to_vec(),
        })
    }

    /// The rotation `Q` taking this element onto `el` (`el.x_i − el.x_0 = Q (x_i − x_0)`), when
    /// `el` is a rigid motion of it with the same thickness and material.
    fn rotation_to(&self, el: &ShellElement) -> Option<Matrix3<f64>> {
        if el.thickness != self.thickness || material_key(el) != self.material {
            return None;
        }
        let edges = [1, 2, 3].map(|i| el.x[i] - el.x[0]);
        let q = edge_frame(&edges)?.transpose() * self.frame;
        let longest = self.edges.iter().map(|e| e.norm()).fold(0.0, f64::max);
        let rigid = edges
            .iter()
            .zip(&self.edges)
            .all(|(e, r)| (e - q * r).norm() <= RIGID_MOTION_TOLERANCE * longest);
        rigid.then_some(q)
    }
}

fn material_key(el: &ShellElement) -> [f64; 3] {
    let m = el.material;
    [m.youngs_modulus, m.poisson_ratio, m.density]
}

/// Orthonormal frame of three edge vectors (rows): e₁ along the first, e₃ normal to the first
/// and the third, e₂ = e₃ × e₁. `None` for degenerate edges.
fn edge_frame(edges: &[Vector3<f64>; 3]) -> Option<Matrix3<f64>> {
    let e1 = edges[0].try_normalize(0.0)?;
    let e3 = e1.cross(&edges[2]).try_normalize(0.0)?;
    let e2 = e3.cross(&e1);
    Some(Matrix3::from_rows(&[
        e1.transpose(),
        e2.transpose(),
        e3.transpose(),
    ]))
}

/// `Q_b A Q_bᵀ` for a column-major `size × size` matrix `a` whose DOFs come in triples, `Q_b`
/// block diagonal with `q` on each triple. Zero blocks (the consistent mass's couplings of
/// translations and rotations) stay zero and are skipped.
fn rotate_triples(a: &[f64], size: usize, q: &Matrix3<f64>) -> Vec<f64> {
    let mut out = vec![0.0; size * size];
    let triples = size / 3;
    for bj in 0..triples {
        for bi in 0..triples {
            // B = block (bi, bj); out block = Q B Qᵀ.
            let mut b = [[0.0; 3]; 3];
            for (r, row) in b.iter_mut().enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = a[(3 * bj + c) * size + 3 * bi + r];
                }
            }
            if b.iter().flatten().all(|&v| v == 0.0) {
                continue;
            }
            // t = Q B
            let mut t = [[0.0; 3]; 3];
            for (r, row) in t.iter_mut().enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = q[(r, 0)] * b[0][c] + q[(r, 1)] * b[1][c] + q[(r, 2)] * b[2][c];
                }
            }
            for r in 0..3 {
                for c in 0..3 {
                    out[(3 * bj + c) * size + 3 * bi + r] =
                        t[r][0] * q[(c, 0)] + t[r][1] * q[(c, 1)] + t[r][2] * q[(c, 2)];
                }
            }
        }
    }
    out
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
        let fresh = contributions(reference, &mesh, file, &[])?;
        let first_shell = mesh.beams.len();
        let shells = (0..mesh.shells.len())
            .map(|i| {
                with_shell_element(reference, &mesh, i, file, |el| {
                    Ok(ShellReference::new(
                        el,
                        &fresh.k[first_shell + i],
                        &fresh.m[first_shell + i],
                    ))
                })
            })
            .collect::<Result<Option<Vec<_>>, Error>>()?
            .unwrap_or_default();
        let mut this = Self {
            modes,
            topology,
            reduction,
            plans,
            solver,
            start: random,
            shells,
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
        let clock = Instant::now();
        let mesh = Mesh::generate(design, file).map_err(FastModalError::Failed)?;
        let topo = topology(design, &mesh, file).map_err(FastModalError::Failed)?;
        let mut seconds = FastStageSeconds {
            mesh: clock.elapsed().as_secs_f64(),
            ..Default::default()
        };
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
        let clock = Instant::now();
        let parts =
            contributions(design, &mesh, file, &self.shells).map_err(FastModalError::Failed)?;
        seconds.elements = clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let nnz = self.solver.nnz();
        let (mut k, mut m) = (vec![0.0; nnz], vec![0.0; nnz]);
        for ((plan, ke), me) in self.plans.iter().zip(&parts.k).zip(&parts.m) {
            for &(local, slot, w) in plan {
                let (local, slot) = (local as usize, slot as usize);
                k[slot] += w * ke[local];
                m[slot] += w * me[local];
            }
        }
        seconds.assembly = clock.elapsed().as_secs_f64();
        let clock = Instant::now();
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
            block_solves: solution.block_solves,
            block: solution.block,
            seconds: FastStageSeconds {
                solve: clock.elapsed().as_secs_f64(),
                ..seconds
            },
            rotated_shells: parts.rotated_shells,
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
    groups.extend(mesh.triangles.iter().map(|t| t.nodes.to_vec()));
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
fn contributions(
    design: &Design,
    mesh: &Mesh,
    file: &str,
    shells: &[ShellReference],
) -> Result<Contributions, Error> {
    let mut k = Vec::new();
    let mut m = Vec::new();
    let mut rotated_shells = 0;
    for i in 0..mesh.beams.len() {
        let (ke, me) = with_beam_element(design, mesh, i, file, |el| {
            Ok((el.stiffness()?, el.consistent_mass()?))
        })?;
        k.push(ke.as_slice().to_vec());
        m.push(me.as_slice().to_vec());
    }
    for i in 0..mesh.shells.len() {
        let (ke, me) = with_shell_element(design, mesh, i, file, |el| {
            if let Some((reference, q)) = shells
                .get(i)
                .and_then(|r| r.rotation_to(el).map(|q| (r, q)))
            {
                rotated_shells += 1;
                return Ok((
                    rotate_triples(&reference.k, 24, &q),
                    rotate_triples(&reference.m, 24, &q),
                ));
            }
            Ok((
                el.stiffness()?.as_slice().to_vec(),
                el.consistent_mass()?.as_slice().to_vec(),
            ))
        })?;
        k.push(ke);
        m.push(me);
    }
    for i in 0..mesh.triangles.len() {
        let (ke, me) = with_triangle_element(design, mesh, i, file, |el| {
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
    Ok(Contributions {
        k,
        m,
        rotated_shells,
    })
}
