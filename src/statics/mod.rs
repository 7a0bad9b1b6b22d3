//! Linear static analysis: `K u = f` for the design's `loads`, with reactions, deflections and
//! recovered stresses.
//!
//! Model: linear elasticity, small displacements, the same mesh, elements, supports, joints,
//! rigid links and springs as the modal analysis. The consistent load vector of the `loads`
//! section ([`load_vector`]) goes through the assembly's master–slave transformation,
//! `Tᵀ K T q = Tᵀ f`, `u = T q`; the reduced system is solved by sparse Cholesky
//! ([`crate::solve::linear`]). A structure that is not held against some rigid-body or
//! mechanism motion is an input error naming the motion ([`freedom`]), never a huge or NaN
//! displacement.
//!
//! Results (SI): the displacement and rotation of every design point; the applied load and the
//! reaction as force and moment resultants about the global origin, where the reaction is
//! `K u − f` (all DOFs, which is zero except at supports and at the DOFs of joints and rigid
//! links, whose internal forces cancel pairwise) plus the forces of springs to ground; the two
//! balance to round-off. The strain energy `½ qᵀ(TᵀKT)q`; the largest nodal translation and
//! where; per beam line the largest axial force (signed, tension positive), bending moment and
//! extreme-fibre stress, per shell patch the largest surface von Mises stress, principal bending
//! moment and principal membrane force ([`recovery`]). References: Cook, Malkus, Plesha & Witt,
//! *Concepts and Applications of Finite Element Analysis*, 4th ed., ch. 2 (assembly, reactions)
//! and §9.2 (constraints); Przemieniecki, *Theory of Matrix Structural Analysis* (consistent
//! beam loads, section forces); docs/references.md ("Statics").

pub mod freedom;
pub mod load_vector;
pub mod recovery;

use nalgebra::Vector3;
use serde::Serialize;

use crate::assembly::{self, System};
use crate::design::Design;
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::solve::linear::{solve_static, StaticSolution};

pub use load_vector::{load_vector, LoadVector};
pub use recovery::{element_resultants, BeamElementState, ElementResultants, ShellElementState};

/// A force and moment resultant about the global origin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Resultant {
    /// N.
    pub force: [f64; 3],
    /// N·m about the origin.
    pub moment: [f64; 3],
}

/// Displacement of one design point; `None` for a point no feature uses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointDisplacement {
    pub point: usize,
    /// m.
    pub displacement: Option<[f64; 3]>,
    /// rad.
    pub rotation: Option<[f64; 3]>,
}

/// Extremes of one beam line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BeamSummary {
    pub beam: usize,
    /// Largest-magnitude axial force over the line's element ends, with its sign (N, tension
    /// positive).
    pub max_axial_force: f64,
    /// Largest resultant bending moment `√(My² + Mz²)` (N·m).
    pub max_bending_moment: f64,
    /// Where the largest bending moment acts (an element end), m.
    pub max_bending_moment_at: [f64; 3],
    /// Largest extreme-fibre |σ_xx| (Pa); `null` for a general section without `c_y`, `c_z`.
    pub max_stress: Option<f64>,
    /// Where it acts (an element end), m.
    pub max_stress_at: Option<[f64; 3]>,
}

/// Extremes of one shell patch (element centroids).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShellSummary {
    pub shell: usize,
    /// Largest von Mises stress on either surface, Pa.
    pub max_von_mises: f64,
    /// Centroid of that element, m.
    pub max_von_mises_at: [f64; 3],
    /// Surface of `max_von_mises`: "top" (+normal side) or "bottom".
    pub max_von_mises_surface: &'static str,
    /// Largest nodal translation of the patch, m.
    pub max_displacement: f64,
    /// Largest absolute principal bending moment, N·m/m.
    pub max_bending_moment: f64,
    /// Largest absolute principal membrane force, N/m.
    pub max_membrane_force: f64,
}

/// The result of a static analysis, as written to `static.json` and printed by `--json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticResult {
    pub name: String,
    /// Independent DOFs after constraints.
    pub dofs: usize,
    /// Total translational mass, kg.
    pub total_mass: f64,
    pub applied: Resultant,
    pub reaction: Resultant,
    /// Largest nodal translation |u| (m), its node's position and index.
    pub max_displacement: f64,
    pub max_displacement_at: [f64; 3],
    pub max_displacement_node: usize,
    /// `½ uᵀ K u`, J.
    pub strain_energy: f64,
    /// Where stresses are evaluated.
    pub stress_points: String,
    pub points: Vec<PointDisplacement>,
    pub beams: Vec<BeamSummary>,
    pub shells: Vec<ShellSummary>,
    pub warnings: Vec<String>,
}

/// A static analysis with what the report files need.
#[derive(Debug, Clone)]
pub struct StaticAnalysis {
    pub result: StaticResult,
    pub mesh: Mesh,
    /// Displacements on all nodal DOFs (`6 × nodes`).
    pub displacement: Vec<f64>,
    /// Load vector on all nodal DOFs.
    pub load: Vec<f64>,
    pub beam_states: Vec<BeamElementState>,
    pub shell_states: Vec<ShellElementState>,
    /// Nonzeros of the Cholesky factor.
    pub factor_nonzeros: usize,
    /// Springs, links and masses to draw in the figures.
    pub symbols: crate::mesh::MeshSymbols,
    /// Wall time of mesh + assembly, solve, recovery and (after [`run`]) the report, s (not
    /// in the JSON).
    pub timings: [f64; 4],
}

/// Static analysis of a design of either kind: an actuator is expanded first and its `loads`
/// (gravity) applied to the generated structure.
pub fn analyze_design(design: &Design, file: &str) -> Result<StaticAnalysis, Error> {
    match design.expand_actuator(file)? {
        Some(expanded) => solve_named(
            &expanded.design,
            file,
            &crate::modal::naming::ModelNames::actuator(&expanded),
        ),
        None => solve(design, file),
    }
}

/// `flapmodal static FILE`: loads, validates and analyses the design at `path` and writes
/// its report to `out/static-<name>/`; returns the analysis and the report directory.
pub fn run(
    path: &std::path::Path,
    out: &std::path::Path,
) -> Result<(StaticAnalysis, std::path::PathBuf), Error> {
    let file = path.display().to_string();
    let design = Design::load(path)?;
    let mut analysis = analyze_design(&design, &file)?;
    let clock = std::time::Instant::now();
    let dir = crate::report::static_report::write_static_report(out, &analysis)?;
    analysis.timings[3] = clock.elapsed().as_secs_f64();
    Ok((analysis, dir))
}

/// Resultant of nodal loads `f` (`6 × nodes`) about the origin.
pub fn resultant(mesh: &Mesh, f: &[f64]) -> Resultant {
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    for (node, x) in mesh.nodes.iter().enumerate() {
        let d = node * DOFS_PER_NODE;
        let fv = Vector3::new(f[d], f[d + 1], f[d + 2]);
        force += fv;
        moment += x.cross(&fv) + Vector3::new(f[d + 3], f[d + 4], f[d + 5]);
    }
    Resultant {
        force: force.into(),
        moment: moment.into(),
    }
}

/// `Tᵀ v`.
fn reduce(system: &System, v: &[f64]) -> Vec<f64> {
    let t = &system.reduction.t;
    t.outer_iterator()
        .map(|col| col.iter().map(|(row, &c)| c * v[row]).sum())
        .collect()
}

/// Meshes, assembles and solves a validated design with explicit geometry. Errors (exit 2): no
/// `loads`, a load that does not fit the mesh, a structure not held against some motion.
pub fn solve(design: &Design, file: &str) -> Result<StaticAnalysis, Error> {
    solve_named(design, file, &crate::modal::naming::ModelNames::plain())
}

/// [`solve`] with the names its warnings give the design's features (an expanded actuator's
/// parts).
pub fn solve_named(
    design: &Design,
    file: &str,
    names: &crate::modal::naming::ModelNames,
) -> Result<StaticAnalysis, Error> {
    let clock = std::time::Instant::now();
    let loads = match &design.loads {
        Some(l) if !l.is_empty() => l.clone(),
        _ => {
            return Err(Error::invalid(
                file,
                "loads",
                "a static analysis needs loads: add a `loads` section with gravity, point_loads, line_loads or pressures",
            ))
        }
    };
    let mesh = Mesh::generate(design, file)?;
    let solve_error = |source| Error::Solve {
        file: file.to_string(),
        source,
    };
    let is_free = |system: &System, q: &[f64]| {
        let full = system.reduction.expand(q);
        crate::modal::rigid::deformation_ratio(design, &mesh, &full)
            < crate::modal::rigid::RIGID_DEFORMATION_RATIO
    };
    let solve_system = |system: &System, f_red: &[f64]| {
        let k = crate::solve::as_faer(&system.k)?;
        let m = crate::solve::as_faer(&system.m)?;
        solve_static(k, m, f_red, &|q: &[f64]| is_free(system, q))
    };
    // Without gravity the mass matrix serves only the total mass (summed from the elements
    // instead) and the free-motion probe (which then iterates on K alone): K is assembled
    // and factored by itself. Any other outcome than a solution — a DOF without stiffness, a
    // failed factorization, a free motion — is judged again with the mass assembled, so errors
    // read as they do with it.
    let gravity = loads.gravity.is_some_and(|g| g.iter().any(|&c| c != 0.0));
    let mut t_assembled = None;
    let mut stiffness_only = None;
    if !gravity {
        if let Some((system, mass)) = assembly::assemble_stiffness(design, &mesh, file)? {
            let lv = load_vector(design, &loads, &mesh, &system.m_full, file)?;
            let f_red = reduce(&system, &lv.full);
            t_assembled = Some(clock.elapsed().as_secs_f64());
            if let Ok(StaticSolution::Solved { q, factor_nonzeros }) = solve_system(&system, &f_red)
            {
                stiffness_only = Some((system, Some(mass), lv, q, factor_nonzeros));
            }
        }
    }
    let (system, element_mass, lv, q, factor_nonzeros) = match stiffness_only {
        Some(solved) => solved,
        None => {
            let system = assembly::assemble(design, &mesh, file)?;
            let lv = load_vector(design, &loads, &mesh, &system.m_full, file)?;
            let f_red = reduce(&system, &lv.full);
            t_assembled.get_or_insert(clock.elapsed().as_secs_f64());
            match solve_system(&system, &f_red).map_err(solve_error)? {
                StaticSolution::Solved { q, factor_nonzeros } => {
                    (system, None, lv, q, factor_nonzeros)
                }
                StaticSolution::Free { motions } => {
                    let full: Vec<Vec<f64>> =
                        motions.iter().map(|q| system.reduction.expand(q)).collect();
                    return Err(Error::invalid(
                        file,
                        "supports",
                        format!(
                            "the structure is not held against every rigid motion: {}; a static load would move it without limit. Add supports (or springs) that hold it",
                            freedom::describe_free_motions(&mesh, &full)
                        ),
                    ));
                }
            }
        }
    };
    let t_assembled = t_assembled.unwrap_or(0.0);
    let u = system.reduction.expand(&q);
    if u.iter().any(|v| !v.is_finite()) {
        return Err(Error::invalid(
            file,
            "loads",
            "the displacement is not finite: the loads or the stiffness are out of double range",
        ));
    }
    let t_solved = clock.elapsed().as_secs_f64();

    // Reaction: K u − f on all DOFs, plus the forces springs to ground exert on the structure.
    let ku = load_vector::csc_matvec(&system.k_full, &u);
    let mut r: Vec<f64> = ku.iter().zip(&lv.full).map(|(a, b)| a - b).collect();
    for s in &design.springs {
        if s.points.len() != 1 {
            continue;
        }
        let Some((axis, offset)) = s.axis_and_offset() else {
            continue;
        };
        let node = mesh.point_nodes[s.points[0]].expect("used point");
        let d = node * DOFS_PER_NODE + offset;
        let stretch = axis.dot(&Vector3::new(u[d], u[d + 1], u[d + 2]));
        for (c, a) in axis.iter().enumerate() {
            r[d + c] -= s.stiffness * stretch * a;
        }
    }
    let applied = resultant(&mesh, &lv.full);
    let reaction = resultant(&mesh, &r);
    let strain_energy = 0.5 * u.iter().zip(&ku).map(|(a, b)| a * b).sum::<f64>();
    let total_mass = element_mass.unwrap_or_else(|| {
        let ex = load_vector::uniform_translation(mesh.node_count(), &[1.0, 0.0, 0.0]);
        let mx = load_vector::csc_matvec(&system.m_full, &ex);
        ex.iter().zip(&mx).map(|(a, b)| a * b).sum::<f64>()
    });

    let translation = |node: usize| {
        let d = node * DOFS_PER_NODE;
        Vector3::new(u[d], u[d + 1], u[d + 2])
    };
    let (max_node, max_u) = (0..mesh.node_count())
        .map(|n| (n, translation(n).norm()))
        .fold(
            (0, -1.0),
            |best, (n, v)| if v > best.1 { (n, v) } else { best },
        );
    let points = mesh
        .point_nodes
        .iter()
        .enumerate()
        .map(|(p, node)| {
            let part = |o: usize| node.map(|n| [u[n * 6 + o], u[n * 6 + o + 1], u[n * 6 + o + 2]]);
            PointDisplacement {
                point: p,
                displacement: part(0),
                rotation: part(3),
            }
        })
        .collect();

    let beam_states = recovery::beam_states(design, &mesh, &u, &lv, loads.gravity, file)?;
    let shell_states = recovery::shell_states(design, &mesh, &u, file)?;
    let beams = beam_summaries(design, &mesh, &beam_states);
    let shells = shell_summaries(design, &mesh, &shell_states, &translation);
    let mut warnings = crate::modal::checks::model_warnings(design, &mesh, names);
    let scale = {
        let size = mesh.nodes.iter().map(|x| x.norm()).fold(0.0, f64::max);
        let f = Vector3::from(applied.force).norm();
        f * size.max(1.0) + Vector3::from(applied.moment).norm()
    };
    let imbalance = (Vector3::from(applied.force) + Vector3::from(reaction.force)).norm()
        + (Vector3::from(applied.moment) + Vector3::from(reaction.moment)).norm();
    if scale > 0.0 && imbalance > 1e-6 * scale {
        warnings.push(format!(
            "reactions and applied loads differ by {:.3e} of the load (equilibrium not met: an ill-conditioned stiffness)",
            imbalance / scale
        ));
    }
    for (i, b) in design.beams.iter().enumerate() {
        if let Some(
            crate::design::SectionSpec::General { c_y: None, .. }
            | crate::design::SectionSpec::General { c_z: None, .. },
        ) = design.sections.get(&b.section)
        {
            warnings.push(format!(
                "beams[{i}] has a general section without c_y and c_z: its stresses are not reported (forces and moments only)"
            ));
        }
    }
    let t_recovered = clock.elapsed().as_secs_f64();
    let symbols = crate::mesh::MeshSymbols::of(design, &mesh, None);
    Ok(StaticAnalysis {
        result: StaticResult {
            name: design.name.clone(),
            dofs: system.reduction.reduced_dofs(),
            total_mass,
            applied,
            reaction,
            max_displacement: max_u.max(0.0),
            max_displacement_at: mesh.nodes[max_node].into(),
            max_displacement_node: max_node,
            strain_energy,
            stress_points: "beams: element ends; shells: element centroids".into(),
            points,
            beams,
            shells,
            warnings,
        },
        mesh,
        displacement: u,
        load: lv.full,
        beam_states,
        shell_states,
        factor_nonzeros,
        symbols,
        timings: [
            t_assembled,
            t_solved - t_assembled,
            t_recovered - t_solved,
            0.0,
        ],
    })
}

fn beam_summaries(design: &Design, mesh: &Mesh, states: &[BeamElementState]) -> Vec<BeamSummary> {
    let mut out: Vec<BeamSummary> = (0..design.beams.len())
        .map(|beam| BeamSummary {
            beam,
            max_axial_force: 0.0,
            max_bending_moment: 0.0,
            max_bending_moment_at: design.points[design.beams[beam].points[0]],
            max_stress: None,
            max_stress_at: None,
        })
        .collect();
    for (rec, state) in mesh.beams.iter().zip(states) {
        let s = &mut out[rec.line];
        for (end, f) in state.ends.iter().enumerate() {
            let at: [f64; 3] = mesh.nodes[rec.nodes[end]].into();
            if f.n.abs() > s.max_axial_force.abs() {
                s.max_axial_force = f.n;
            }
            let m = recovery::bending_resultant(f);
            if m > s.max_bending_moment {
                s.max_bending_moment = m;
                s.max_bending_moment_at = at;
            }
        }
        if let Some(stress) = state.max_stress {
            if s.max_stress.is_none_or_less(stress) {
                s.max_stress = Some(stress);
                s.max_stress_at = Some(mesh.nodes[rec.nodes[state.critical_end]].into());
            }
        }
    }
    out
}

trait NoneOrLess {
    fn is_none_or_less(&self, v: f64) -> bool;
}
impl NoneOrLess for Option<f64> {
    fn is_none_or_less(&self, v: f64) -> bool {
        match self {
            None => true,
            Some(x) => v > *x,
        }
    }
}

fn shell_summaries(
    design: &Design,
    mesh: &Mesh,
    states: &[ShellElementState],
    translation: &dyn Fn(usize) -> Vector3<f64>,
) -> Vec<ShellSummary> {
    let mut out: Vec<ShellSummary> = (0..design.shells.len())
        .map(|shell| ShellSummary {
            shell,
            max_von_mises: 0.0,
            max_von_mises_at: design.points[design.shells[shell].points[0]],
            max_von_mises_surface: "top",
            max_displacement: 0.0,
            max_bending_moment: 0.0,
            max_membrane_force: 0.0,
        })
        .collect();
    for (rec, state) in mesh.shells.iter().zip(states) {
        let s = &mut out[rec.patch];
        for (k, &vm) in state.von_mises.iter().enumerate() {
            if vm > s.max_von_mises {
                s.max_von_mises = vm;
                s.max_von_mises_at = state.centroid.into();
                s.max_von_mises_surface = if k == 0 { "top" } else { "bottom" };
            }
        }
        s.max_bending_moment = s
            .max_bending_moment
            .max(recovery::principal_magnitude(&state.bending));
        s.max_membrane_force = s
            .max_membrane_force
            .max(recovery::principal_magnitude(&state.membrane));
        for &n in &rec.nodes {
            s.max_displacement = s.max_displacement.max(translation(n).norm());
        }
    }
    out
}
