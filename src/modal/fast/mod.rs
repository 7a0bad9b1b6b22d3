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
//! the values), its fill-reducing (AMD) order — the reduced DOFs are renumbered in it, so the
//! values are scattered where the factorization reads them and no solve copies them into a
//! permuted matrix — and symbolic Cholesky factorization ([`crate::solve::fixed_pattern`]),
//! and the reference design's converged modes as the start block of every solve. A design whose topology or constraint equations differ from the
//! reference is refused ([`FastModalError::Topology`]); the caller analyses it in full.
//!
//! The wing's 4-node shells, with the spar and battens on them, are a rigid part
//! ([`rigid_part`]): when a design's wing is a rigid motion of the reference's (the wing only
//! turns with the rocker), its reduced matrices are the reference's, written once, and the
//! design is solved with the wing's DOFs in the wing's own frame — no wing element matrix is
//! formed, rotated or scattered per design.
//!
//! Per design: mesh generation, the element matrices of everything but the wing (the links'
//! lengths and angles change with every design; the elements touching the wing are turned into
//! its frame), the planned scatter onto the wing's values, one numeric factorization and a few
//! restarts of the block Krylov iteration from a start block near the wanted modes. A design
//! whose wing is not a rigid motion of the reference's (another thickness, say) has every
//! element formed and scattered. The shapes and the start blocks a caller sees are in the
//! reduction's numbering and the global frame.
//!
//! Inside an optimiser's search ([`FastModal::evaluate_search`]) the wing's interior is also
//! reduced, once for the family, to its static constraint modes and its fixed-interface modes
//! ([`craig_bampton`]): on the shipped actuator the pencil solved per design has 189 DOFs
//! instead of 1,162, its frequencies within about 1e-7 of the unreduced pencil's, and the
//! pairs are converged to [`SEARCH_TOLERANCE`]. The final front is solved unreduced
//! ([`FastModal::evaluate_to`] at [`FAST_TOLERANCE`]).
//!
//! Left out against `analyze`: report quantities (participation, strain energy shares, scaled
//! shapes), backward errors on the assembled matrices and the Sturm check; the final front of
//! an optimisation is re-analysed in full by `analyze`, which checks all of them. Rigid-body
//! modes are not classified (the actuators of the search are held by their drive and have
//! none); a mode with `λ ≤ 0` gets frequency 0.

use std::f64::consts::PI;
use std::sync::OnceLock;
use std::time::Instant;

use faer::Mat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::assembly::constraints::{self, ConstraintEquation, Reduction};
use crate::assembly::{with_beam_element, with_shell_element, with_triangle_element};
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::solve::fixed_pattern::FixedPatternEigen;
use crate::solve::SolveError;
use craig_bampton::CraigBampton;
use rigid_part::RigidPart;

/// Relative residual every returned pair meets. The eigenvalues are Rayleigh quotients, whose
/// error is of the order of the residual squared (Parlett, *The Symmetric Eigenvalue Problem*,
/// §11-7): measured on the shipped actuator, the relative eigenvalue error of a pair with
/// residual r is about r² (r = 7e-6 → 5e-11, 5.5e-5 → 2.6e-9, 1.7e-4 → 3e-8, against the
/// converged value), so 1e-5 gives frequencies within about 1e-10 of the exact pencil's, ten
/// times below the 1e-9 agreement with `analyze` the tests check.
pub const FAST_TOLERANCE: f64 = 1e-5;

/// Relative residual of the optimiser's evaluations inside the search
/// ([`FastModal::evaluate_to`]): a search needs frequencies to a few digits, not ten. By the
/// same r² law the relative eigenvalue error is about 1e-6, the frequency error 5e-7; measured
/// on the stroke evaluation of the shipped actuator (10 designs × 8 crank angles, 3 modes)
/// against solves converged to 1e-7: at most 3.5e-7 in frequency (1e-4: 2.0e-8; 3e-3: 7.9e-7;
/// 1e-2: 3.7e-6), for 3.67 block solves per evaluation against 7.24 at [`FAST_TOLERANCE`]
/// (each angle started from the previous one).
/// `tests/fast_modal.rs` checks 1e-5 against `analyze` (on the wing's Craig–Bampton reduction,
/// as the search runs it), and a MAC ≥ 0.999 (the shape error is about r / relative gap; the
/// closest wanted pair is 7 % apart). The optimiser's final front is evaluated again at
/// [`FAST_TOLERANCE`], unreduced.
pub const SEARCH_TOLERANCE: f64 = 1e-3;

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
    /// Shell elements whose matrices were the reference's, the wing turned as a rigid part
    /// (the others were computed).
    pub reused_shells: usize,
    /// Fixed-interface modes of the part's Craig–Bampton reduction the pencil was solved on
    /// (0: unreduced).
    pub component_modes: usize,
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

/// The element matrices of one design, in the order of [`Topology::groups`] (empty for the
/// rigid part's shells when they are not formed).
struct Contributions {
    k: Vec<Vec<f64>>,
    m: Vec<Vec<f64>>,
}

/// The family's data the part's Craig–Bampton reduction is built from.
struct ReductionInputs {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    touched_by_rest: Vec<bool>,
    cutoff_hz: f64,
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
    /// Each reduced DOF's index in the solver's (fill-reducing) numbering.
    position: Vec<usize>,
    /// The reference's 4-node shells and the beams on them as a rigid part, if it has any.
    rigid: Option<RigidPart>,
    /// Per group: one of the rigid part's elements (none without a part).
    in_part: Vec<bool>,
    /// The part's Craig–Bampton reduction for the search ([`Self::evaluate_search`]), built on
    /// its first use (a dense set-up of about half a second, which a caller that never
    /// searches should not pay).
    reduction_of_part: OnceLock<Option<CraigBampton>>,
    /// What the reduction is built from: the family's lower pattern, the DOFs anything but the
    /// part touches, and the fixed-interface modes' cutoff (Hz).
    reduction_inputs: Option<ReductionInputs>,
    /// Groups other than the rigid part's elements with a node on the part: index and, per
    /// triple of the group's DOFs, whether it is a part node's.
    touching: Vec<(usize, Vec<bool>)>,
}

pub use rigid_part::RIGID_MOTION_TOLERANCE;

pub mod craig_bampton;
pub mod rigid_part;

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
        // The reduced DOFs renumbered in the pattern's fill-reducing order, so that every
        // factorization reads the values as they are scattered (no permuted copy per solve).
        let (col_ptr, row_idx) = lower_pattern(n, &t_rows, &topology.groups);
        let order = FixedPatternEigen::new(n, col_ptr, row_idx)
            .map_err(solve_err)?
            .ordering();
        let mut position: Vec<usize> = (0..n).collect();
        for (new, &old) in order.iter().enumerate() {
            position[old] = new;
        }
        for terms in &mut t_rows {
            for term in terms.iter_mut() {
                term.0 = position[term.0];
            }
        }
        let (col_ptr, row_idx) = lower_pattern(n, &t_rows, &topology.groups);
        let plans = scatter_plans(&col_ptr, &row_idx, &t_rows, &topology.groups);
        let pattern = (col_ptr.clone(), row_idx.clone());
        let solver = FixedPatternEigen::new_ordered(n, col_ptr, row_idx).map_err(solve_err)?;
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
        // The reference's 4-node shells and the beams on them, scattered once: the rigid
        // part's values.
        let fresh = contributions(reference, &mesh, file, None)?;
        let first_shell = mesh.beams.len();
        let mut in_part = vec![false; topology.groups.len()];
        for g in (first_shell..first_shell + mesh.shells.len()).chain(rigid_part::part_beams(&mesh))
        {
            in_part[g] = true;
        }
        let nnz = solver.nnz();
        let (mut part_k, mut part_m) = (vec![0.0; nnz], vec![0.0; nnz]);
        for g in (0..in_part.len()).filter(|&g| in_part[g]) {
            scatter(
                &plans[g],
                &fresh.k[g],
                &fresh.m[g],
                &mut part_k,
                &mut part_m,
            );
        }
        // The DOFs anything but the part touches (the part's interior is the others).
        let mut touched_by_rest = vec![false; n];
        for (g, group) in topology.groups.iter().enumerate() {
            if !in_part[g] {
                for terms in local_terms(&t_rows, group) {
                    for &(j, _) in terms {
                        touched_by_rest[j] = true;
                    }
                }
            }
        }
        let mut masters = vec![0; n];
        for (j, &f) in reduction.master_dofs.iter().enumerate() {
            masters[position[j]] = f;
        }
        let rigid = RigidPart::new(reference, &mesh, t_rows, &masters, part_k, part_m);
        if rigid.is_none() {
            in_part.fill(false);
        }
        let touching = match &rigid {
            Some(part) => topology
                .groups
                .iter()
                .enumerate()
                .filter(|(g, _)| !in_part[*g])
                .filter_map(|(g, nodes)| {
                    let turned: Vec<bool> = nodes
                        .iter()
                        .flat_map(|&node| [part.contains(node); 2])
                        .collect();
                    turned.contains(&true).then_some((g, turned))
                })
                .collect(),
            None => Vec::new(),
        };
        let mut this = Self {
            modes,
            topology,
            reduction,
            plans,
            solver,
            start: random,
            position,
            rigid,
            in_part,
            reduction_of_part: OnceLock::new(),
            reduction_inputs: None,
            touching,
        };
        let first = this
            .evaluate_from(reference, file, None)
            .map_err(|e| match e {
                FastModalError::Failed(e) => e,
                FastModalError::Topology(s) => Error::invalid(file, "design", s),
            })?;
        this.start = first.block;
        if this.rigid.is_some() {
            let top = first.frequencies_hz.iter().copied().fold(0.0, f64::max);
            this.reduction_inputs = Some(ReductionInputs {
                col_ptr: pattern.0,
                row_idx: pattern.1,
                touched_by_rest,
                cutoff_hz: craig_bampton::CUTOFF_FACTOR * top,
            });
        }
        Ok(this)
    }

    /// The part's Craig–Bampton reduction, built on the first call. `None` without a rigid
    /// part, where [`craig_bampton`] does not apply, if its dense set-up fails, or if the
    /// reduced pencil is too small for the solver's Krylov basis (fewer DOFs than
    /// [`crate::solve::fixed_pattern::KRYLOV_BLOCKS`] blocks); the search then solves
    /// unreduced, which is only more accurate.
    fn part_reduction_built(&self) -> Option<&CraigBampton> {
        self.reduction_of_part
            .get_or_init(|| {
                let (part, inputs) = (self.rigid.as_ref()?, self.reduction_inputs.as_ref()?);
                CraigBampton::new(
                    &inputs.col_ptr,
                    &inputs.row_idx,
                    &part.k,
                    &part.m,
                    &inputs.touched_by_rest,
                    inputs.cutoff_hz,
                )
                .ok()
                .flatten()
                .filter(|r| {
                    r.dofs()
                        >= crate::solve::fixed_pattern::KRYLOV_BLOCKS * (self.modes + EXTRA_VECTORS)
                })
            })
            .as_ref()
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
        self.evaluate_to(design, file, start, FAST_TOLERANCE)
    }

    /// [`Self::evaluate_from`] with every pair converged to the relative residual `tolerance`
    /// instead of [`FAST_TOLERANCE`].
    pub fn evaluate_to(
        &self,
        design: &Design,
        file: &str,
        start: Option<&Mat<f64>>,
        tolerance: f64,
    ) -> Result<FastModes, FastModalError> {
        self.evaluate_with(design, file, start, tolerance, false)
    }

    /// The optimiser's evaluation inside the search: the part's Craig–Bampton reduction
    /// ([`craig_bampton`]; frequencies within about 1e-7 of the unreduced pencil's) where the
    /// family has one and the design's part is a rigid motion of the reference's, each pair
    /// converged to [`SEARCH_TOLERANCE`] on it.
    pub fn evaluate_search(
        &self,
        design: &Design,
        file: &str,
        start: Option<&Mat<f64>>,
    ) -> Result<FastModes, FastModalError> {
        self.evaluate_with(design, file, start, SEARCH_TOLERANCE, true)
    }

    /// Fixed-interface modes of the part's Craig–Bampton reduction and DOFs of the reduced
    /// pencil, if the family has one (built by the first call of this or of
    /// [`Self::evaluate_search`]).
    pub fn part_reduction(&self) -> Option<(usize, usize)> {
        self.part_reduction_built().map(|r| (r.modes(), r.dofs()))
    }

    fn evaluate_with(
        &self,
        design: &Design,
        file: &str,
        start: Option<&Mat<f64>>,
        tolerance: f64,
        reduce: bool,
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
        // The wing's rotation from the reference's, when it is a rigid motion of it.
        let turn = self
            .rigid
            .as_ref()
            .and_then(|part| part.rotation(design, &mesh).map(|q| (part, q)));
        let skip = turn.is_some().then_some(self.in_part.as_slice());
        let mut parts = contributions(design, &mesh, file, skip).map_err(FastModalError::Failed)?;
        if let Some((_, q)) = &turn {
            for (g, turned) in &self.touching {
                let size = DOFS_PER_NODE * turned.len() / 2;
                crate::element::turn_triples(&mut parts.k[*g], size, turned, q);
                crate::element::turn_triples(&mut parts.m[*g], size, turned, q);
            }
        }
        seconds.elements = clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let (mut k, mut m) = match &turn {
            Some((part, _)) => (part.k.clone(), part.m.clone()),
            None => (vec![0.0; self.solver.nnz()], vec![0.0; self.solver.nnz()]),
        };
        for ((plan, ke), me) in self.plans.iter().zip(&parts.k).zip(&parts.m) {
            if !ke.is_empty() {
                scatter(plan, ke, me, &mut k, &mut m);
            }
        }
        seconds.assembly = clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        // The solve runs in the solver's numbering and the wing's frame: the start block is
        // taken into them, the modes and the block back.
        let given = start.unwrap_or(&self.start);
        if given.nrows() != self.position.len() {
            return Err(FastModalError::Failed(Error::Solve {
                file: file.to_string(),
                source: SolveError::InvalidInput(format!(
                    "a start block of {} rows for {} reduced DOFs",
                    given.nrows(),
                    self.position.len()
                )),
            }));
        }
        let mut start = Mat::<f64>::zeros(given.nrows(), given.ncols());
        for (j, &p) in self.position.iter().enumerate() {
            for c in 0..given.ncols() {
                start[(p, c)] = given[(j, c)];
            }
        }
        if let Some((part, q)) = &turn {
            part.turn_reduced(q, start.as_mut(), false);
        }
        let reduction = match &turn {
            Some(_) if reduce => self.part_reduction_built(),
            _ => None,
        };
        let mut solution = match reduction {
            Some(r) => r.solve(&k, &m, self.modes, start.as_ref(), tolerance),
            None => self
                .solver
                .solve(&k, &m, self.modes, start.as_ref(), tolerance),
        }
        .map_err(|source| {
            FastModalError::Failed(Error::Solve {
                file: file.to_string(),
                source,
            })
        })?;
        if let Some((part, q)) = &turn {
            part.turn_reduced(q, solution.eigenvectors.as_mut(), true);
            part.turn_reduced(q, solution.block.as_mut(), true);
        }
        let back = |x: &Mat<f64>| {
            Mat::<f64>::from_fn(x.nrows(), x.ncols(), |j, c| x[(self.position[j], c)])
        };
        let mut shapes = back(&solution.eigenvectors);
        crate::solve::normalize_sign(&mut shapes);
        let block = back(&solution.block);
        let frequencies_hz = solution
            .eigenvalues
            .iter()
            .map(|&l| l.max(0.0).sqrt() / (2.0 * PI))
            .collect();
        Ok(FastModes {
            eigenvalues: solution.eigenvalues,
            frequencies_hz,
            shapes,
            residuals: solution.residuals,
            iterations: solution.iterations,
            block_solves: solution.block_solves,
            block,
            seconds: FastStageSeconds {
                solve: clock.elapsed().as_secs_f64(),
                ..seconds
            },
            reused_shells: match &turn {
                Some((part, _)) => part.shells(),
                None => 0,
            },
            component_modes: reduction.map_or(0, |r| r.modes()),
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

/// The DOF rows of `T` (`(reduced DOF, coefficient)` terms) of a group's nodes, in the group's
/// local DOF order.
fn local_terms<'a>(t_rows: &'a [Vec<(usize, f64)>], group: &'a [usize]) -> Vec<&'a [(usize, f64)]> {
    group
        .iter()
        .flat_map(|&node| (0..DOFS_PER_NODE).map(move |c| node * DOFS_PER_NODE + c))
        .map(|f| t_rows[f].as_slice())
        .collect()
}

/// The lower-triangular CSC pattern of the reduced matrices: every `(a ≥ b)` pair an element
/// couples, plus the diagonal (no entry dropped, so the pattern cannot change with the values).
fn lower_pattern(
    n: usize,
    t_rows: &[Vec<(usize, f64)>],
    groups: &[Vec<usize>],
) -> (Vec<usize>, Vec<usize>) {
    let mut columns: Vec<Vec<usize>> = (0..n).map(|j| vec![j]).collect();
    for group in groups {
        let terms = local_terms(t_rows, group);
        for ti in &terms {
            for tj in &terms {
                for &(a, _) in *ti {
                    for &(b, _) in *tj {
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
    (col_ptr, row_idx)
}

/// For each group, where each entry of its element matrices goes in the reduced values.
fn scatter_plans(
    col_ptr: &[usize],
    row_idx: &[usize],
    t_rows: &[Vec<(usize, f64)>],
    groups: &[Vec<usize>],
) -> Vec<Plan> {
    let slot = |a: usize, b: usize| -> usize {
        let range = col_ptr[b]..col_ptr[b + 1];
        range.start
            + row_idx[range]
                .binary_search(&a)
                .expect("pattern holds every coupled pair")
    };
    groups
        .iter()
        .map(|group| {
            let terms = local_terms(t_rows, group);
            let size = terms.len();
            let mut plan = Plan::new();
            for (lj, tj) in terms.iter().enumerate() {
                for (li, ti) in terms.iter().enumerate() {
                    for &(a, wa) in *ti {
                        for &(b, wb) in *tj {
                            if a >= b {
                                plan.push(((lj * size + li) as u32, slot(a, b) as u32, wa * wb));
                            }
                        }
                    }
                }
            }
            plan
        })
        .collect()
}

/// Adds the element matrices `ke`, `me` to the reduced values `k`, `m` by their plan.
fn scatter(plan: &Plan, ke: &[f64], me: &[f64], k: &mut [f64], m: &mut [f64]) {
    for &(local, slot, w) in plan {
        let (local, slot) = (local as usize, slot as usize);
        k[slot] += w * ke[local];
        m[slot] += w * me[local];
    }
}

/// Element, point-mass and spring matrices (column-major, on the group's nodes), as
/// [`crate::assembly::assemble`] forms them; the beams and shells `skip` marks (by group) are
/// left empty (the rigid part's values stand for them).
fn contributions(
    design: &Design,
    mesh: &Mesh,
    file: &str,
    skip: Option<&[bool]>,
) -> Result<Contributions, Error> {
    let skipped = |g: usize| skip.is_some_and(|s| s[g]);
    let mut k = Vec::new();
    let mut m = Vec::new();
    for i in 0..mesh.beams.len() {
        if skipped(i) {
            k.push(Vec::new());
            m.push(Vec::new());
            continue;
        }
        let (ke, me) = with_beam_element(design, mesh, i, file, |el| {
            Ok((el.stiffness()?, el.consistent_mass()?))
        })?;
        k.push(ke.as_slice().to_vec());
        m.push(me.as_slice().to_vec());
    }
    for i in 0..mesh.shells.len() {
        if skipped(mesh.beams.len() + i) {
            k.push(Vec::new());
            m.push(Vec::new());
            continue;
        }
        let (ke, me) = with_shell_element(design, mesh, i, file, |el| {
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
    Ok(Contributions { k, m })
}
