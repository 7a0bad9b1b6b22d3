//! The writing phase of a CalculiX deck: the text of a planned deck ([`DeckPlan`]), section by
//! section in the order ccx reads them: the header comments, `*NODE`, `*ELEMENT` blocks with
//! their element sets, the supports' `*NSET`s, `*MATERIAL`s and the beam, shell, mass and
//! spring sections, `*EQUATION` and `*BOUNDARY`, and the analysis step.

use std::collections::BTreeSet;
use std::fmt::Write as _;

use nalgebra::Vector3;

use super::plan::{BeamKind, DeckPlan};
use super::{harmonic, loads, num, point_node, write_id_lines, Step};
use crate::design::{Design, Dof};
use crate::error::Error;
use crate::mesh::Mesh;

/// Offset, in thicknesses, of the second copy of a knot element: above ccx's 1e-10 threshold
/// for "same offset", far below anything physical.
const KNOT_OFFSET: f64 = 1e-9;

/// Element edge over thickness above which ccx's S4 expansion (one layer of C3D8I bricks) is
/// far too stiff: measured on a cantilevered 0.3 m × 0.12 m PET strip meshed 24 × 6, +9 % on
/// mode 1 and a factor three on mode 3 at 250 (50 µm), +1.5 … +10 % at 12.5 (1 mm).
const THIN_SHELL_ASPECT: f64 = 50.0;

/// Terms per data line of an `*EQUATION` (four, as in Abaqus).
const EQUATION_TERMS_PER_LINE: usize = 4;

const DOF_NAMES: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];

/// A planned deck and what it is written for.
#[derive(Clone, Copy)]
pub(super) struct Writer<'a> {
    pub design: &'a Design,
    pub mesh: &'a Mesh,
    pub plan: &'a DeckPlan<'a>,
    pub step: &'a Step,
    /// Modes of the `*FREQUENCY` or `*BUCKLE` step.
    pub modes: usize,
    /// A `*STATIC` step under the loads precedes a `*FREQUENCY` perturbation step.
    pub preloaded: bool,
    /// The design file, named in errors and in the header.
    pub file: &'a str,
}

/// Element sets written: (name, beam line or shell patch, half material, offset knot twin).
struct ElementSets {
    beam_sets: Vec<(String, usize, bool, bool)>,
    shell_sets: Vec<(String, usize, bool, bool)>,
}

impl Writer<'_> {
    /// The deck's text.
    pub fn deck(&self) -> Result<String, Error> {
        let mut out = String::new();
        let w = &mut out;
        self.header(w);
        self.nodes(w);
        let sets = self.elements(w)?;
        let mut boundary = String::new();
        self.supports(w, &mut boundary);
        self.materials_and_sections(w, &sets, &mut boundary)?;
        self.constraints(w, &boundary);
        self.step(w, &sets)?;
        Ok(out)
    }

    /// Comments on what the deck holds and how it maps flapmodal's model, then `*HEADING`.
    fn header(&self, w: &mut String) {
        let Writer {
            design,
            mesh,
            plan,
            step,
            modes,
            preloaded,
            file,
        } = *self;
        let (n_mesh, n_structure) = (plan.n_mesh, plan.n_structure);
        let (helpers, masses, knots) = (&plan.helpers, &plan.masses, &plan.knots);
        let _ = writeln!(
            w,
            "** CalculiX 2.20 input deck written by flapmodal {} (flapmodal export --inp)",
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(w, "** design: {} (file: {file})", design.name);
        let _ = match step {
            Step::Frequency { .. } => writeln!(
                w,
                "** analysis: *FREQUENCY, the lowest {modes} modes (undamped); units SI: m, kg, s, N, Pa"
            ),
            Step::Static => writeln!(
                w,
                "** analysis: *STATIC under the design's loads (linear); units SI: m, kg, s, N, Pa"
            ),
            Step::SteadyState { .. } => writeln!(
                w,
                "** analysis: *FREQUENCY ({modes} modes), then *STEADY STATE DYNAMICS under the design's harmonic excitation; units SI: m, kg, s, N, Pa"
            ),
            Step::Buckle { .. } => writeln!(
                w,
                "** analysis: *BUCKLE, the lowest {modes} load factors of the design's loads; units SI: m, kg, s, N, Pa"
            ),
        };
        if preloaded {
            let _ = writeln!(
                w,
                "** prestress \"loads\": a *STATIC step under the loads, then *FREQUENCY as a PERTURBATION step (stress stiffness of the static state)"
            );
        }
        if let Some(crate::design::prestress::Prestress::Given(_)) = &design.prestress {
            let _ = writeln!(
                w,
                "** not exported: the design's explicit prestress (ccx takes *INITIAL CONDITIONS, TYPE=STRESS per integration point of its expanded beam and shell elements, which this deck does not write); the deck's modes and load factors are those without it"
            );
        }
        let _ = writeln!(
            w,
            "** model: {n_mesh} mesh nodes, {} midside nodes of B32R beams and S6 shells, {} helper nodes",
            n_structure - n_mesh,
            helpers.len()
        );
        let _ = writeln!(
            w,
            "**   {} beam elements in {} lines (ELSET BEAM_i), {} S4 shells in {} patches (ELSET SHELL_i)",
            mesh.beams.len(),
            design.beams.len(),
            mesh.shells.len(),
            design.shells.len()
        );
        if !mesh.triangles.is_empty() {
            let _ = writeln!(
                w,
                "**   {} 3-node shells as S6 (ELSET TRI_i) with midside nodes on their straight edges: ccx 2.20's",
                mesh.triangles.len()
            );
            let _ = writeln!(
                w,
                "**   S3 (one layer of C3D6 wedges) is far too stiff in bending to compare with; S6 (C3D15) is not"
            );
        }
        if !mesh.triangles.is_empty() && !mesh.shells.is_empty() {
            let _ = writeln!(
                w,
                "**   with triangles in the mesh the 4-node shells are S8R (ELSET SHELL_i) with midside nodes on"
            );
            let _ = writeln!(
                w,
                "**   their straight edges, so that S6 and S8R share the nodes of common edges"
            );
        }
        let _ = writeln!(
            w,
            "**   {} point masses, {} springs, {} joints, {} rigid links, {} supports (NSET SUPPORT_i)",
            masses.len(),
            design.springs.len(),
            design.joints.len(),
            design.rigid_links.len(),
            design.supports.len()
        );
        let _ = writeln!(
            w,
            "** mapping: rectangle -> B31, SECTION=RECT, width along direction 1 = local y, height along local z;"
        );
        let _ = writeln!(
            w,
            "**   circle, tube -> B32R, SECTION=CIRC, PIPE; shell -> S4, S6; point mass -> MASS;"
        );
        let _ = writeln!(
            w,
            "**   translational spring -> SPRING1/SPRING2 on DOF 1 of an *ORIENTATION along its axis;"
        );
        let _ = writeln!(
            w,
            "**   joints, rigid links -> *EQUATION; rotational springs, rotary inertia -> *EQUATION to DOF 1"
        );
        let _ = writeln!(
            w,
            "**   of a helper node carrying a SPRING1 or MASS element (DOFs 2, 3 of helpers are fixed)"
        );
        if !knots.is_empty() {
            let _ = writeln!(
                w,
                "** knots: {} nodes whose rotations enter equations; one element at each is written twice,",
                knots.len()
            );
            let _ = writeln!(
                w,
                "**   each copy with half E and half density, the second offset by {KNOT_OFFSET:e} of its thickness,"
            );
            let _ = writeln!(
                w,
                "**   so that ccx makes the node a knot with rotational DOFs (ELSETs *_KNOT, *_KNOT_TWIN)"
            );
        }
        let _ = writeln!(
            w,
            "** ccx expands beams and shells into bricks (C3D8I, C3D20R): its frequencies differ from"
        );
        let _ = writeln!(
            w,
            "**   flapmodal's by the two discretisation errors (torsion of one brick across a section is stiff)"
        );
        if design.damping.is_some() && !matches!(step, Step::SteadyState { .. }) {
            let _ = writeln!(
                w,
                "** not exported: the design's Rayleigh damping (a *FREQUENCY step computes undamped modes,"
            );
            let _ = writeln!(
                w,
                "**   as flapmodal does before it assigns damping ratios)"
            );
        }
        for (pi, patch) in design.shells.iter().enumerate() {
            let edge = mesh
                .shells
                .iter()
                .filter(|e| e.patch == pi)
                .flat_map(|e| {
                    (0..4).map(move |k| {
                        (mesh.nodes[e.nodes[(k + 1) % 4]] - mesh.nodes[e.nodes[k]]).norm()
                    })
                })
                .fold(0.0_f64, f64::max);
            let aspect = edge / patch.thickness;
            if aspect > THIN_SHELL_ASPECT {
                let _ = writeln!(
                    w,
                    "** warning: shells[{pi}] has elements {aspect:.0} times wider than thick; ccx's S4 (one layer of"
                );
                let _ = writeln!(
                    w,
                    "**   C3D8I bricks) locks at such aspect ratios and its shell frequencies come out far too high"
                );
            }
        }
        let zero_masses = design.point_masses.len() - masses.len();
        if zero_masses > 0 {
            let _ = writeln!(
                w,
                "** not exported: {zero_masses} point masses of zero mass (no effect)"
            );
        }
        let _ = writeln!(w, "*HEADING");
        let _ = writeln!(w, "flapmodal design {}", design.name);
    }

    /// `*NODE`: every deck node.
    fn nodes(&self, w: &mut String) {
        let nodes = &self.plan.nodes;
        let _ = writeln!(w, "*NODE, NSET=NALL");
        for (i, x) in nodes.iter().enumerate() {
            let _ = writeln!(w, "{}, {}, {}, {}", i + 1, num(x.x), num(x.y), num(x.z));
        }
    }

    /// `*ELEMENT` blocks: beams, shells, point masses, springs and helpers, with their sets.
    fn elements(&self, w: &mut String) -> Result<ElementSets, Error> {
        let Writer {
            design,
            mesh,
            plan,
            file,
            ..
        } = *self;
        let DeckPlan {
            kinds,
            beam_midside,
            quad_midside,
            triangle_midside,
            twin_beams,
            twin_shells,
            twin_triangles,
            masses,
            translational_springs,
            helpers,
            ..
        } = plan;
        let mut next_element = 1usize;
        let mut beam_sets: Vec<(String, usize, bool, bool)> = Vec::new(); // name, line, half, offset
        let line_elements = by_feature(design.beams.len(), mesh.beams.iter().map(|b| b.line));
        for (li, elements) in line_elements.iter().enumerate() {
            if elements.is_empty() {
                continue;
            }
            let kind = kinds[li];
            let _ = writeln!(
                w,
                "** beam line beams[{li}]: section {:?}, material {:?}",
                design.beams[li].section, design.beams[li].material
            );
            element_blocks(
                w,
                &mut next_element,
                &mut beam_sets,
                ("BEAM", li),
                kind.element_type(),
                elements,
                |e| twin_beams.contains(&e),
                |e| {
                    let b = &mesh.beams[e];
                    match beam_midside[e] {
                        Some(m) => vec![b.nodes[0], m, b.nodes[1]],
                        None => vec![b.nodes[0], b.nodes[1]],
                    }
                },
            );
        }
        let mut shell_sets: Vec<(String, usize, bool, bool)> = Vec::new();
        let patch_elements = by_feature(design.shells.len(), mesh.shells.iter().map(|s| s.patch));
        for (pi, elements) in patch_elements.iter().enumerate() {
            if elements.is_empty() {
                continue;
            }
            let _ = writeln!(
                w,
                "** shell patch shells[{pi}]: thickness {} m, material {:?}",
                num(design.shells[pi].thickness),
                design.shells[pi].material
            );
            // S8R with quadratic triangles in the model (midsides on every shell edge), else S4.
            let quad_type = if mesh.triangles.is_empty() {
                "S4"
            } else {
                "S8R"
            };
            element_blocks(
                w,
                &mut next_element,
                &mut shell_sets,
                ("SHELL", pi),
                quad_type,
                elements,
                |e| twin_shells.contains(&e),
                |e| {
                    let n = mesh.shells[e].nodes;
                    match quad_midside[e] {
                        // S8R: the corners, then the midsides of edges 1–2, 2–3, 3–4, 4–1.
                        Some(m) => vec![n[0], n[1], n[2], n[3], m[0], m[1], m[2], m[3]],
                        None => n.to_vec(),
                    }
                },
            );
        }
        let patch_triangles =
            by_feature(design.shells.len(), mesh.triangles.iter().map(|t| t.patch));
        for (pi, elements) in patch_triangles.iter().enumerate() {
            if elements.is_empty() {
                continue;
            }
            let _ = writeln!(
                w,
                "** shell patch shells[{pi}], 3-node shells: thickness {} m, material {:?}",
                num(design.shells[pi].thickness),
                design.shells[pi].material
            );
            element_blocks(
                w,
                &mut next_element,
                &mut shell_sets,
                ("TRI", pi),
                "S6",
                elements,
                |e| twin_triangles.contains(&e),
                |e| {
                    // S6: the corners, then the midsides of edges 1–2, 2–3, 3–1.
                    let (n, m) = (mesh.triangles[e].nodes, triangle_midside[e]);
                    vec![n[0], n[1], n[2], m[0], m[1], m[2]]
                },
            );
        }
        for &(i, pm) in masses {
            let node = point_node(mesh, pm.point, file, &format!("point_masses[{i}].point"))?;
            let _ = writeln!(w, "** point mass point_masses[{i}] at point {}", pm.point);
            let _ = writeln!(w, "*ELEMENT, TYPE=MASS, ELSET=PMASS_{i}");
            let _ = writeln!(w, "{next_element}, {}", node + 1);
            next_element += 1;
        }
        for (i, axis, ends) in translational_springs {
            let _ = writeln!(
                w,
                "** spring springs[{i}]: k = {} N/m along {:?}",
                num(design.springs[*i].stiffness),
                [axis.x, axis.y, axis.z]
            );
            let (kind, ids) = match ends.as_slice() {
                [a] => ("SPRING1", (a + 1).to_string()),
                [a, b] => ("SPRING2", format!("{}, {}", a + 1, b + 1)),
                _ => unreachable!("refused by check_representable"),
            };
            let _ = writeln!(w, "*ELEMENT, TYPE={kind}, ELSET=SPRING_{i}");
            let _ = writeln!(w, "{next_element}, {ids}");
            next_element += 1;
        }
        for (k, h) in helpers.iter().enumerate() {
            let _ = writeln!(w, "** helper node {} for the {}", h.node + 1, h.what);
            let kind = if h.spring.is_some() {
                "SPRING1"
            } else {
                "MASS"
            };
            let _ = writeln!(w, "*ELEMENT, TYPE={kind}, ELSET=HELPER_{k}");
            let _ = writeln!(w, "{next_element}, {}", h.node + 1);
            next_element += 1;
        }
        Ok(ElementSets {
            beam_sets,
            shell_sets,
        })
    }

    /// `*NSET`s of the supports; their fixed DOFs go to `boundary`.
    fn supports(&self, w: &mut String, boundary: &mut String) {
        let design = self.design;
        let DeckPlan {
            support_nodes,
            structural,
            ..
        } = self.plan;
        for (i, (support, selected)) in design.supports.iter().zip(support_nodes).enumerate() {
            let ids: Vec<usize> = selected.iter().map(|n| n + 1).collect();
            let dofs: BTreeSet<Dof> = support.fixed.iter().copied().collect();
            let names: Vec<&str> = dofs.iter().map(|d| DOF_NAMES[d.index()]).collect();
            let _ = writeln!(
                w,
                "** support supports[{i}]: {} nodes, fixed {}",
                ids.len(),
                names.join(" ")
            );
            let _ = writeln!(w, "*NSET, NSET=SUPPORT_{i}");
            write_id_lines(w, &ids);
            for d in dofs.iter().filter(|d| d.index() < 3) {
                let _ = writeln!(boundary, "SUPPORT_{i}, {0}, {0}", d.index() + 1);
            }
            let rotations: Vec<&Dof> = dofs.iter().filter(|d| d.index() >= 3).collect();
            if rotations.is_empty() {
                continue;
            }
            let rotating: Vec<usize> = selected
                .iter()
                .filter(|&&n| structural[n])
                .map(|n| n + 1)
                .collect();
            if rotating.is_empty() {
                continue;
            }
            let set = if rotating.len() == ids.len() {
                format!("SUPPORT_{i}")
            } else {
                let _ = writeln!(
                    w,
                    "** rotations of supports[{i}]: only its beam and shell nodes have rotational DOFs in ccx"
                );
                let _ = writeln!(w, "*NSET, NSET=SUPPORT_{i}_ROT");
                write_id_lines(w, &rotating);
                format!("SUPPORT_{i}_ROT")
            };
            for d in rotations {
                let _ = writeln!(boundary, "{set}, {0}, {0}", d.index() + 1);
            }
        }
    }

    /// `*MATERIAL`s, then the sections of beams, shells, masses, springs and helpers; the
    /// helpers' fixed DOFs 2 and 3 go to `boundary`.
    fn materials_and_sections(
        &self,
        w: &mut String,
        sets: &ElementSets,
        boundary: &mut String,
    ) -> Result<(), Error> {
        let Writer {
            design, plan, file, ..
        } = *self;
        let DeckPlan {
            kinds,
            directions,
            material_names,
            halved_materials,
            masses,
            translational_springs,
            helpers,
            ..
        } = plan;
        let material_name =
            |name: &str, half: bool, path: String| plan.material_name(name, half, path, file);
        let ElementSets {
            beam_sets,
            shell_sets,
        } = sets;
        for (name, ccx_name) in material_names {
            let m = &design.materials[*name];
            let mut variants = vec![(ccx_name.clone(), 1.0)];
            if halved_materials.contains(name) {
                variants.push((format!("{ccx_name}_HALF"), 0.5));
            }
            for (variant, factor) in variants {
                let _ = writeln!(
                    w,
                    "** material {name:?}{}",
                    if factor < 1.0 {
                        ", half E and density (knot element copies)"
                    } else {
                        ""
                    }
                );
                let _ = writeln!(w, "*MATERIAL, NAME={variant}");
                let _ = writeln!(w, "*ELASTIC");
                let _ = writeln!(
                    w,
                    "{}, {}",
                    num(factor * m.youngs_modulus),
                    num(m.poisson_ratio)
                );
                let _ = writeln!(w, "*DENSITY");
                let _ = writeln!(w, "{}", num(factor * m.density));
            }
        }
        for (set, li, half, offset) in beam_sets {
            let line = &design.beams[*li];
            let material = material_name(&line.material, *half, format!("beams[{li}].material"))?;
            let (section, dims) = match kinds[*li] {
                BeamKind::Rect { width, height } => {
                    ("RECT", format!("{}, {}", num(width), num(height)))
                }
                BeamKind::Circ { diameter } => {
                    ("CIRC", format!("{}, {}", num(diameter), num(diameter)))
                }
                BeamKind::Pipe {
                    outer_radius,
                    wall_thickness,
                } => (
                    "PIPE",
                    format!("{}, {}", num(outer_radius), num(wall_thickness)),
                ),
            };
            let offset = if *offset {
                format!(", OFFSET1={}", num(KNOT_OFFSET))
            } else {
                String::new()
            };
            let n1 = directions[*li];
            let _ = writeln!(
                w,
                "*BEAM SECTION, ELSET={set}, MATERIAL={material}, SECTION={section}{offset}"
            );
            let _ = writeln!(w, "{dims}");
            let _ = writeln!(w, "{}, {}, {}", num(n1.x), num(n1.y), num(n1.z));
        }
        for (set, pi, half, offset) in shell_sets {
            let patch = &design.shells[*pi];
            let material = material_name(&patch.material, *half, format!("shells[{pi}].material"))?;
            let offset = if *offset {
                format!(", OFFSET={}", num(KNOT_OFFSET))
            } else {
                String::new()
            };
            let _ = writeln!(
                w,
                "*SHELL SECTION, ELSET={set}, MATERIAL={material}{offset}"
            );
            let _ = writeln!(w, "{}", num(patch.thickness));
        }
        for &(i, pm) in masses {
            let _ = writeln!(w, "*MASS, ELSET=PMASS_{i}");
            let _ = writeln!(w, "{}", num(pm.mass));
        }
        for (i, axis, ends) in translational_springs {
            // Local x along the spring axis; any vector off that axis fixes the local x–y plane.
            let helper = if axis.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let b = axis.cross(&helper).cross(axis).normalize();
            let _ = writeln!(w, "*ORIENTATION, NAME=OR_SPRING_{i}");
            let _ = writeln!(
                w,
                "{}, {}, {}, {}, {}, {}",
                num(axis.x),
                num(axis.y),
                num(axis.z),
                num(b.x),
                num(b.y),
                num(b.z)
            );
            let _ = writeln!(w, "*SPRING, ELSET=SPRING_{i}, ORIENTATION=OR_SPRING_{i}");
            let _ = writeln!(w, "{}", if ends.len() == 1 { "1" } else { "1, 1" });
            let _ = writeln!(w, "{}", num(design.springs[*i].stiffness));
        }
        for (k, h) in helpers.iter().enumerate() {
            if let Some(stiffness) = h.spring {
                let _ = writeln!(w, "*SPRING, ELSET=HELPER_{k}");
                let _ = writeln!(w, "1");
                let _ = writeln!(w, "{}", num(stiffness));
            }
            if let Some(mass) = h.mass {
                let _ = writeln!(w, "*MASS, ELSET=HELPER_{k}");
                let _ = writeln!(w, "{}", num(mass));
            }
            let _ = writeln!(boundary, "{}, 2, 3", h.node + 1);
        }
        Ok(())
    }

    /// `*EQUATION` and `*BOUNDARY`.
    fn constraints(&self, w: &mut String, boundary: &str) {
        let equations = &self.plan.equations;
        if !equations.is_empty() {
            let _ = writeln!(w, "*EQUATION");
            let mut last_path = "";
            for eq in equations {
                if eq.path != last_path {
                    let _ = writeln!(w, "** {}", eq.path);
                    last_path = &eq.path;
                }
                let _ = writeln!(w, "{}", eq.terms.len());
                for chunk in eq.terms.chunks(EQUATION_TERMS_PER_LINE) {
                    let line: Vec<String> = chunk
                        .iter()
                        .map(|((node, comp), c)| format!("{}, {}, {}", node + 1, comp + 1, num(*c)))
                        .collect();
                    let _ = writeln!(w, "{}", line.join(", "));
                }
            }
        }
        if !boundary.is_empty() {
            let _ = writeln!(w, "*BOUNDARY");
            w.push_str(boundary);
        }
    }

    /// The analysis step.
    fn step(&self, w: &mut String, sets: &ElementSets) -> Result<(), Error> {
        let Writer {
            design,
            mesh,
            plan,
            step,
            modes,
            preloaded,
            file,
        } = *self;
        let (beam_midside, structural) = (&plan.beam_midside, &plan.structural);
        let ElementSets {
            beam_sets,
            shell_sets,
        } = sets;
        let deck = || loads::Deck {
            beam_midside,
            structural,
            beam_sets: beam_sets
                .iter()
                .map(|(name, line, _, _)| (name.as_str(), *line))
                .collect(),
            shell_sets: shell_sets
                .iter()
                .map(|(name, patch, _, twin)| (name.as_str(), *patch, *twin))
                .collect(),
        };
        match step {
            Step::Frequency { .. } if preloaded => {
                loads::static_step(w, design, mesh, &deck(), file)?;
                let _ = writeln!(w, "*STEP, PERTURBATION");
                let _ = writeln!(w, "*FREQUENCY");
                let _ = writeln!(w, "{modes}");
                let _ = writeln!(w, "*NODE FILE");
                let _ = writeln!(w, "U");
                let _ = writeln!(w, "*END STEP");
            }
            Step::Buckle { .. } => {
                // The load cards of the static step, inside a *BUCKLE step.
                let mut body = String::new();
                loads::static_step(&mut body, design, mesh, &deck(), file)?;
                let body = body
                    .replacen("*STEP\n*STATIC\n", &format!("*STEP\n*BUCKLE\n{modes}\n"), 1)
                    .replace("*NODE PRINT, NSET=NALL, TOTALS=ONLY\nRF\n", "")
                    .replace("*EL FILE\nS\n", "");
                w.push_str(&body);
            }
            Step::Frequency { .. } => {
                let _ = writeln!(w, "*STEP");
                let _ = writeln!(w, "*FREQUENCY");
                let _ = writeln!(w, "{modes}");
                let _ = writeln!(w, "*NODE FILE");
                let _ = writeln!(w, "U");
                let _ = writeln!(w, "*END STEP");
            }
            Step::Static => {
                loads::static_step(w, design, mesh, &deck(), file)?;
            }
            Step::SteadyState { modes } => {
                harmonic::steady_state_steps(w, design, mesh, &deck(), *modes, file)?;
            }
        }
        Ok(())
    }
}

/// The element numbers of each of `count` features (beam lines, shell patches), given each
/// element's feature in element order.
fn by_feature(count: usize, features: impl Iterator<Item = usize>) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); count];
    for (e, f) in features.enumerate() {
        out[f].push(e);
    }
    out
}

/// A feature's elements as up to three `*ELEMENT` blocks, numbered from `next_element`:
/// `PREFIX_i` (the regular elements), `PREFIX_i_KNOT` and `PREFIX_i_KNOT_TWIN` (the doubled
/// elements at a knot, [`DeckPlan`]'s twins: each half, the twin on the offset nodes), each
/// recorded in `sets` as (name, feature, half, offset). Empty blocks are left out.
#[allow(clippy::too_many_arguments)]
fn element_blocks(
    w: &mut String,
    next_element: &mut usize,
    sets: &mut Vec<(String, usize, bool, bool)>,
    (prefix, feature): (&str, usize),
    element_type: &str,
    elements: &[usize],
    is_doubled: impl Fn(usize) -> bool,
    nodes: impl Fn(usize) -> Vec<usize>,
) {
    let (doubled, regular): (Vec<usize>, Vec<usize>) =
        elements.iter().partition(|&&e| is_doubled(e));
    for (name, list, half, offset) in [
        (format!("{prefix}_{feature}"), &regular, false, false),
        (format!("{prefix}_{feature}_KNOT"), &doubled, true, false),
        (
            format!("{prefix}_{feature}_KNOT_TWIN"),
            &doubled,
            true,
            true,
        ),
    ] {
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(w, "*ELEMENT, TYPE={element_type}, ELSET={name}");
        for &e in list {
            let _ = write!(w, "{next_element}");
            for n in nodes(e) {
                let _ = write!(w, ", {}", n + 1);
            }
            w.push('\n');
            *next_element += 1;
        }
        sets.push((name, feature, half, offset));
    }
}
