//! Gmsh MSH import (`mesh_files`): formats, placement, merging, groups, the error and warning
//! classes, and the comparison of imported wing meshes with the grids flapmodal generates.
//!
//! The fixtures are Gmsh 4.8 meshes of tests/fixtures/gmsh/plate.geo (a 0.1 m square, 4 × 4
//! transfinite quadrangles) in MSH 4.1 ASCII, 4.1 binary, 2.2 ASCII and second order, and the
//! wing meshes of meshes/. A transfinite quadrangle mesh of a planar four-sided surface with
//! uniform divisions has its nodes where flapmodal's bilinear patch grid puts them (Gmsh's
//! transfinite interpolation is the bilinear map on straight edges), so the imported and the
//! generated models are the same model: their frequencies agree to round-off (Gmsh writes the
//! coordinates to about 1e-13 relative), the 1e-8 bands below.

use std::path::{Path, PathBuf};

use flapmodal::design::Design;
use flapmodal::mesh::Mesh;
use flapmodal::modal::{analyze_design, AnalysisOptions};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/gmsh")
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

const PET: &str = r#""pet": { "youngs_modulus": 4.5e9, "poisson_ratio": 0.38, "density": 1390.0 }"#;
const STEEL: &str =
    r#""steel": { "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 7800.0 }"#;

/// A plate design importing `mesh` (relative to the fixtures) with `extra` keys in the entry.
fn plate_import(mesh: &str, entry_extra: &str, top_extra: &str) -> String {
    format!(
        r#"{{
  "name": "imported-plate",
  "materials": {{ {STEEL} }},
  "mesh_files": [ {{ "file": "{mesh}", "shells": [ {{ "group": "plate", "thickness": 0.002, "material": "steel" }} ]{entry_extra} }} ],
  "supports": [ {{ "at": {{ "group": "clamp" }}, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] }} ]{top_extra}
}}"#
    )
}

/// The same plate as a generated 4 × 4 patch.
const PLATE_GENERATED: &str = r#"{
  "name": "generated-plate",
  "materials": { "steel": { "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 7800.0 } },
  "points": [[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0], [0, 0.1, 0]],
  "shells": [ { "points": [0, 1, 2, 3], "thickness": 0.002, "material": "steel", "elements": [4, 4] } ],
  "supports": [ { "at": { "line": [0, 3] }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] } ]
}"#;

/// Loads `json` as if it were the file `dir/design.json`.
fn load_in(dir: &Path, json: &str) -> Result<Design, String> {
    let file = dir.join("design.json");
    Design::from_json_str(json, &file.display().to_string()).map_err(|e| e.to_string())
}

fn load(json: &str) -> Design {
    load_in(&fixtures(), json).expect("valid design")
}

fn frequencies(d: &Design) -> Vec<f64> {
    let options = AnalysisOptions {
        modes: Some(6),
        ..Default::default()
    };
    analyze_design(d, "design.json", &options)
        .expect("analysis")
        .result
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect()
}

fn assert_close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= rel * y.abs(),
            "{what}: mode {}: {x} vs {y} (rel {:.2e})",
            k + 1,
            (x - y).abs() / y.abs()
        );
    }
}

#[test]
fn every_format_gives_the_generated_plate() {
    let reference = frequencies(&Design::from_json_str(PLATE_GENERATED, "generated.json").unwrap());
    for mesh in ["plate.msh", "plate-binary.msh", "plate-v22.msh"] {
        let d = load(&plate_import(mesh, "", ""));
        let m = Mesh::generate(&d, "design.json").unwrap();
        assert_eq!((m.nodes.len(), m.shells.len()), (25, 16), "{mesh}");
        assert_eq!(m.groups["clamp"].len(), 5, "{mesh}");
        assert_eq!(m.groups["tip"].len(), 1, "{mesh}");
        // Same nodes as the bilinear 4 × 4 grid: same model (see the module doc).
        assert_close(&frequencies(&d), &reference, 1e-8, mesh);
    }
}

#[test]
fn triangles_import_as_the_generated_triangle_patch() {
    // plate-tri.msh: the 4 × 4 cells split along the diagonal (x, y)–(x + h, y + h), the
    // uniform pattern of a `"triangles": true` patch: the same model (module doc).
    let generated = PLATE_GENERATED.replace(
        r#""elements": [4, 4]"#,
        r#""elements": [4, 4], "triangles": true"#,
    );
    let reference = frequencies(&Design::from_json_str(&generated, "generated.json").unwrap());
    let d = load(&plate_import("plate-tri.msh", "", ""));
    let m = Mesh::generate(&d, "design.json").unwrap();
    assert_eq!(
        (m.nodes.len(), m.shells.len(), m.triangles.len()),
        (25, 0, 32)
    );
    assert_close(&frequencies(&d), &reference, 1e-8, "triangle plate");
}

#[test]
fn transform_is_a_rigid_placement() {
    // Rotating and translating a free-standing clamped plate leaves its frequencies unchanged
    // (no gravity, no prestress): an exact invariance.
    let reference = frequencies(&load(&plate_import("plate.msh", "", "")));
    let moved = plate_import(
        "plate.msh",
        r#", "transform": { "rotate_deg": [30, -20, 75], "translate": [1, 2, -3] }"#,
        "",
    );
    let d = load(&moved);
    let m = Mesh::generate(&d, "design.json").unwrap();
    // Node 3 of the file (tip, (0.1, 0.1, 0)) goes to R_z R_y R_x x + t.
    let tip = m.nodes[m.groups["tip"][0]];
    let (a, b, c) = (
        30f64.to_radians(),
        (-20f64).to_radians(),
        75f64.to_radians(),
    );
    let rx = nalgebra::Rotation3::from_euler_angles(a, 0.0, 0.0);
    let ry = nalgebra::Rotation3::from_euler_angles(0.0, b, 0.0);
    let rz = nalgebra::Rotation3::from_euler_angles(0.0, 0.0, c);
    let expect = rz * ry * rx * nalgebra::Vector3::new(0.1, 0.1, 0.0)
        + nalgebra::Vector3::new(1.0, 2.0, -3.0);
    assert!((tip - expect).norm() < 1e-12, "{tip} vs {expect}");
    assert_close(&frequencies(&d), &reference, 1e-8, "rotated plate");
    // Scale: a plate drawn 1000 times larger with scale 0.001 is the same plate.
    let dir = tempfile::tempdir().unwrap();
    let big = scale_v22_coordinates(
        &std::fs::read_to_string(fixtures().join("plate-v22.msh")).unwrap(),
        1000.0,
    );
    std::fs::write(dir.path().join("mm.msh"), big).unwrap();
    let d = load_in(
        dir.path(),
        &plate_import("mm.msh", r#", "scale": 0.001"#, ""),
    )
    .unwrap();
    assert_close(&frequencies(&d), &reference, 1e-8, "scaled plate");
}

/// Multiplies the node coordinates of an MSH 2.2 text by `k`.
fn scale_v22_coordinates(text: &str, k: f64) -> String {
    let mut out = String::new();
    let mut in_nodes = false;
    let mut count_line = false;
    for line in text.lines() {
        if line == "$Nodes" {
            in_nodes = true;
            count_line = true;
            out.push_str(line);
        } else if line == "$EndNodes" {
            in_nodes = false;
            out.push_str(line);
        } else if in_nodes && count_line {
            count_line = false;
            out.push_str(line);
        } else if in_nodes {
            let f: Vec<&str> = line.split_whitespace().collect();
            let c: Vec<f64> = f[1..]
                .iter()
                .map(|v| v.parse::<f64>().unwrap() * k)
                .collect();
            out.push_str(&format!("{} {} {} {}", f[0], c[0], c[1], c[2]));
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

#[test]
fn nodes_merge_with_design_points_beams_and_other_meshes() {
    let dir = tempfile::tempdir().unwrap();
    let plate = std::fs::read_to_string(fixtures().join("plate-v22.msh")).unwrap();
    std::fs::write(dir.path().join("a.msh"), &plate).unwrap();
    // The same plate renamed, to be placed beside the first (sharing the edge x = 0.1).
    let renamed = plate
        .replace("\"plate\"", "\"plate2\"")
        .replace("\"clamp\"", "\"clamp2\"")
        .replace("\"edge\"", "\"edge2\"")
        .replace("\"tip\"", "\"tip2\"");
    std::fs::write(dir.path().join("b.msh"), &renamed).unwrap();
    let json = format!(
        r#"{{
  "name": "merged",
  "materials": {{ {STEEL} }},
  "sections": {{ "rod": {{ "circle": {{ "diameter": 0.004 }} }} }},
  "points": [[0.1, 0.1, 0], [0.1, 0.1, 0.05]],
  "beams": [ {{ "points": [0, 1], "section": "rod", "material": "steel", "elements": 2 }} ],
  "point_masses": [ {{ "point": 0, "mass": 0.01 }} ],
  "mesh_files": [
    {{ "file": "a.msh", "shells": [ {{ "group": "plate", "thickness": 0.002, "material": "steel" }} ] }},
    {{ "file": "b.msh", "transform": {{ "translate": [0.1, 0, 0] }},
      "shells": [ {{ "group": "plate2", "thickness": 0.002, "material": "steel" }} ] }}
  ],
  "supports": [ {{ "at": {{ "group": "clamp" }}, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] }} ]
}}"#
    );
    let d = load_in(dir.path(), &json).unwrap();
    assert_eq!(d.shells.len(), 2, "one patch per imported shells entry");
    let m = Mesh::generate(&d, "design.json").unwrap();
    // 25 + 25 − 5 shared edge nodes, + 2 beam nodes off the plate (the beam's base is the
    // plate's corner node, which is also design point 0).
    assert_eq!(m.nodes.len(), 25 + 20 + 2);
    assert_eq!(m.shells.len(), 32);
    let corner = m.point_nodes[0].unwrap();
    assert_eq!(m.groups["tip"], vec![corner]);
    assert!(m.groups["edge"]
        .iter()
        .all(|n| m.groups["clamp2"].contains(n)));
    assert!(m.beams.iter().any(|b| b.nodes.contains(&corner)));
}

#[test]
fn beams_from_line_groups_and_the_rectangular_wing_matches_the_generated_one() {
    // meshes/rect-wing.msh: the trapezoid of cases/baseline.json (300 × 120/80 mm) as 24 × 6
    // transfinite quadrangles in mm with its leading edge as the `spar` group; the generated
    // model: the same patch and a 24-element spar. Same nodes, so the same model (module doc).
    let wing = |membrane: &str| {
        format!(
            r#"{{
  "name": "wing",
  "materials": {{ {PET}, "carbon": {{ "youngs_modulus": 1.34e11, "poisson_ratio": 0.3, "density": 1500.0 }} }},
  "sections": {{ "spar_tube": {{ "tube": {{ "outer_diameter": 0.006, "inner_diameter": 0.004 }} }} }},
  {membrane}
}}"#
        )
    };
    let generated = wing(
        r#""points": [[0, 0, 0], [0.3, 0, 0], [0.3, 0.08, 0], [0, 0.12, 0]],
  "shells": [ { "points": [0, 1, 2, 3], "thickness": 5e-5, "material": "pet", "elements": [24, 6] } ],
  "beams": [ { "points": [0, 1], "section": "spar_tube", "material": "carbon", "elements": 24, "orientation": [0, 0, 1] } ],
  "supports": [ { "at": { "line": [0, 3] }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] } ]"#,
    );
    let imported = wing(
        r#""mesh_files": [ { "file": "../meshes/rect-wing.msh", "scale": 0.001,
    "shells": [ { "group": "membrane", "thickness": 5e-5, "material": "pet" } ],
    "beams": [ { "group": "spar", "section": "spar_tube", "material": "carbon", "orientation": [0, 0, 1] } ] } ],
  "supports": [ { "at": { "group": "root" }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] } ]"#,
    );
    let g = Design::from_json_str(&generated, "generated.json").unwrap();
    let i = load_in(&repo("cases"), &imported).unwrap();
    let mi = Mesh::generate(&i, "design.json").unwrap();
    assert_eq!(
        (mi.nodes.len(), mi.shells.len(), mi.beams.len()),
        (175, 144, 24)
    );
    let (fg, fi) = (frequencies(&g), frequencies(&i));
    println!("rectangular wing: generated {fg:?}\n                  imported  {fi:?}");
    assert_close(&fi, &fg, 1e-8, "rect wing");
}

#[test]
fn group_names_are_global_and_checked() {
    let two = r#"{
  "name": "twice",
  "materials": { "steel": { "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 7800.0 } },
  "mesh_files": [
    { "file": "plate.msh", "shells": [ { "group": "plate", "thickness": 0.002, "material": "steel" } ] },
    { "file": "plate-v22.msh", "transform": { "translate": [0, 0, 1] }, "shells": [ { "group": "plate", "thickness": 0.002, "material": "steel" } ] }
  ]
}"#;
    let e = load_in(&fixtures(), two).unwrap_err();
    assert!(e.contains("mesh_files[1]") && e.contains("global"), "{e}");
    let e = load_in(
        &fixtures(),
        &plate_import("plate.msh", "", "").replace(r#""group": "clamp""#, r#""group": "nowhere""#),
    )
    .unwrap_err();
    assert!(
        e.contains("supports[0].at.group") && e.contains("nowhere"),
        "{e}"
    );
    let e = load_in(
        &fixtures(),
        &plate_import("plate.msh", "", "").replace(r#""group": "plate""#, r#""group": "wing""#),
    )
    .unwrap_err();
    assert!(
        e.contains("mesh_files[0].shells[0].group") && e.contains("\"plate\""),
        "{e}"
    );
}

/// Loads `design` (a plate import of `mesh.msh`) with the mesh text `msh` in a temporary
/// directory; the error or the warnings.
fn with_mesh(msh: &str, design: &str) -> Result<Vec<String>, String> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mesh.msh"), msh).unwrap();
    let d = load_in(dir.path(), design)?;
    Ok(d.import_warnings())
}

/// A minimal MSH 2.2 file: `nodes` (tag x y z) and `elements` (tag type phys node…), with the
/// groups 1 = "sheet" (surface), 2 = "line" (curve), 3 = "pin" (point).
fn msh22(nodes: &[(u64, [f64; 3])], elements: &[(u64, i32, i32, &[u64])]) -> String {
    let mut s = String::from("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n3\n2 1 \"sheet\"\n1 2 \"line\"\n0 3 \"pin\"\n$EndPhysicalNames\n$Nodes\n");
    s += &format!("{}\n", nodes.len());
    for (t, x) in nodes {
        s += &format!("{t} {} {} {}\n", x[0], x[1], x[2]);
    }
    s += &format!("$EndNodes\n$Elements\n{}\n", elements.len());
    for (t, kind, phys, ns) in elements {
        let ns: Vec<String> = ns.iter().map(|n| n.to_string()).collect();
        s += &format!("{t} {kind} 2 {phys} 1 {}\n", ns.join(" "));
    }
    s + "$EndElements\n"
}

fn sheet_design(entry_extra: &str) -> String {
    format!(
        r#"{{
  "name": "sheet",
  "materials": {{ {STEEL} }},
  "sections": {{ "rod": {{ "circle": {{ "diameter": 0.004 }} }} }},
  "mesh_files": [ {{ "file": "mesh.msh"{entry_extra} }} ],
  "supports": [ {{ "at": {{ "group": "pin" }}, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] }} ]
}}"#
    )
}

const SHEETS: &str =
    r#", "shells": [ { "group": "sheet", "thickness": 0.002, "material": "steel" } ]"#;

/// Two unit-square quadrangles side by side, a line along y = 0 and a point group at node 1.
fn two_quads() -> Vec<(u64, [f64; 3])> {
    vec![
        (1, [0.0, 0.0, 0.0]),
        (2, [0.1, 0.0, 0.0]),
        (3, [0.1, 0.1, 0.0]),
        (4, [0.0, 0.1, 0.0]),
        (5, [0.2, 0.0, 0.0]),
        (6, [0.2, 0.1, 0.0]),
    ]
}

/// An MSH 2.2 element: tag, Gmsh type, physical group, nodes.
type Element = (u64, i32, i32, &'static [u64]);

fn sheet_elements() -> Vec<Element> {
    vec![
        (1, 3, 1, &[1, 2, 3, 4]),
        (2, 3, 1, &[2, 5, 6, 3]),
        (3, 1, 2, &[1, 2]),
        (4, 1, 2, &[2, 5]),
        (5, 15, 3, &[1]),
    ]
}

#[test]
fn a_clean_sheet_loads_without_warnings() {
    let w = with_mesh(
        &msh22(&two_quads(), &sheet_elements()),
        &sheet_design(SHEETS),
    )
    .unwrap();
    assert!(w.is_empty(), "{w:?}");
}

#[test]
fn entry_errors_name_the_design_file_and_key() {
    let msh = msh22(&two_quads(), &sheet_elements());
    let cases: [(&str, &[&str]); 7] = [
        (r#", "scale": 0"#, &["mesh_files[0].scale", "positive"]),
        (r#", "scale": -0.001"#, &["mesh_files[0].scale", "mirror"]),
        ("", &["mesh_files[0]", "neither `shells` nor `beams`"]),
        (
            r#", "beams": [ { "group": "sheet", "section": "rod", "material": "steel" } ]"#,
            &["mesh_files[0].beams[0].group", "surface group"],
        ),
        (
            r#", "shells": [ { "group": "line", "thickness": 0.002, "material": "steel" } ]"#,
            &["mesh_files[0].shells[0].group", "no surface element"],
        ),
        (
            r#", "shells": [ { "group": "sheet", "thickness": 0.002, "material": "tin" } ]"#,
            &["mesh_files[0].shells[0].material", "tin"],
        ),
        (
            r#", "beams": [ { "group": "line", "section": "rod", "material": "steel", "orientation": [1, 0, 0] } ]"#,
            &["mesh_files[0].beams[0].orientation", "parallel"],
        ),
    ];
    for (extra, expect) in cases {
        let e = with_mesh(&msh, &sheet_design(extra)).unwrap_err();
        assert!(e.contains("design.json: "), "{e}");
        for x in expect {
            assert!(e.contains(x), "{extra}: {e}");
        }
    }
    // A non-finite transform cannot come from JSON; through the API it is refused too.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mesh.msh"), &msh).unwrap();
    let mut d: Design = serde_json::from_str(&sheet_design(SHEETS)).unwrap();
    d.mesh_files[0].transform = Some(flapmodal::design::mesh_files::Transform {
        translate: [f64::NAN, 0.0, 0.0],
        rotate_deg: [0.0; 3],
    });
    let e = d
        .import_mesh_files(dir.path(), "design.json")
        .unwrap_err()
        .to_string();
    assert!(e.contains("mesh_files[0].transform.translate"), "{e}");
    // A missing file names the key and the path.
    let e = load_in(
        dir.path(),
        &sheet_design(SHEETS).replace("mesh.msh", "absent.msh"),
    )
    .unwrap_err();
    assert!(
        e.contains("mesh_files[0].file") && e.contains("absent.msh"),
        "{e}"
    );
}

#[test]
fn element_errors_name_the_mesh_file_and_element() {
    let nodes = two_quads();
    let mut bow_tie = sheet_elements();
    bow_tie[1] = (2, 3, 1, &[2, 5, 3, 6]);
    let mut degenerate = sheet_elements();
    degenerate[1] = (2, 3, 1, &[2, 5, 5, 3]);
    let mut duplicate_tag = sheet_elements();
    duplicate_tag[1].0 = 1;
    let mut missing_node = sheet_elements();
    missing_node[1] = (2, 3, 1, &[2, 5, 6, 9]);
    let mut second_order = sheet_elements();
    second_order[2] = (3, 8, 2, &[1, 2, 3]);
    let cases: Vec<(Vec<Element>, &[&str])> = vec![
        (bow_tie, &["mesh.msh: element 2", "inverted"]),
        (degenerate, &["mesh.msh: element 2", "degenerate"]),
        (
            duplicate_tag,
            &["mesh.msh: $Elements: element 1", "used twice"],
        ),
        (missing_node, &["mesh.msh: $Elements: element 2", "node 9"]),
        (
            second_order,
            &[
                "mesh.msh: element 3",
                "3-node second-order line (Gmsh type 8)",
            ],
        ),
    ];
    for (elements, expect) in cases {
        let e = with_mesh(&msh22(&nodes, &elements), &sheet_design(SHEETS)).unwrap_err();
        for x in expect {
            assert!(e.contains(x), "{e}");
        }
    }
    // A real second-order Gmsh mesh (9-node quadrangles).
    let e = load_in(&fixtures(), &plate_import("plate-order2.msh", "", "")).unwrap_err();
    assert!(
        e.contains("plate-order2.msh: element")
            && e.contains("second-order")
            && e.contains("(Gmsh type"),
        "{e}"
    );
    // No physical group at all.
    let bare = msh22(&nodes, &sheet_elements()).replace(
        "$PhysicalNames\n3\n2 1 \"sheet\"\n1 2 \"line\"\n0 3 \"pin\"\n$EndPhysicalNames\n",
        "",
    );
    let bare: String = bare
        .lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split_whitespace().collect();
            // Element lines (tag type 2 phys elementary nodes…): physical tag 0, no group.
            if f.len() >= 6 && f[2] == "2" {
                f[3] = "0";
            }
            f.join(" ") + "\n"
        })
        .collect();
    let e = with_mesh(&bare, &sheet_design(SHEETS)).unwrap_err();
    assert!(e.contains("defines no physical group"), "{e}");
    // Parse errors name the mesh file and the line.
    let broken = msh22(&nodes, &sheet_elements()).replace("0.2 0.1 0", "0.2 zero 0");
    let e = with_mesh(&broken, &sheet_design(SHEETS)).unwrap_err();
    assert!(e.contains("mesh.msh: line 17"), "{e}");
}

#[test]
fn suspicious_meshes_warn() {
    // A duplicate node (7 at node 3's place) used by the second quadrangle: merged, warned, and
    // the model is the clean one.
    let mut nodes = two_quads();
    nodes.push((7, [0.1, 0.1, 0.0]));
    let mut elements = sheet_elements();
    elements[1] = (2, 3, 1, &[2, 5, 6, 7]);
    let w = with_mesh(&msh22(&nodes, &elements), &sheet_design(SHEETS)).unwrap();
    assert!(
        w.iter()
            .any(|w| w.contains("1 duplicate node(s) merged") && w.contains("node 7 onto node 3")),
        "{w:?}"
    );
    // Disconnected: the second quadrangle moved away.
    let mut apart = two_quads();
    apart.extend([(7, [0.3, 0.0, 0.0]), (8, [0.3, 0.1, 0.0])]);
    let mut elements = sheet_elements();
    elements[1] = (2, 3, 1, &[7, 5, 6, 8]);
    let w = with_mesh(&msh22(&apart, &elements), &sheet_design(SHEETS)).unwrap();
    assert!(
        w.iter().any(|w| w.contains("2 disconnected pieces")),
        "{w:?}"
    );
    // Warped: node 6 lifted by h; a quadrangle with one corner lifted by h has its corners ±h/4
    // off the mean plane, so a warping of h/4 over the 0.1 m edge: 0.0075 for 3 mm (below the
    // 0.01 threshold), 0.02 for 8 mm (warned).
    for (lift, warns) in [(0.003, false), (0.008, true)] {
        let mut warped = two_quads();
        warped[5].1[2] = lift;
        let w = with_mesh(&msh22(&warped, &sheet_elements()), &sheet_design(SHEETS)).unwrap();
        assert_eq!(
            w.iter()
                .any(|w| w.contains("far from planar") && w.contains("element 2")),
            warns,
            "{lift}: {w:?}"
        );
    }
    // Orientation flip: the second quadrangle listed clockwise.
    let mut elements = sheet_elements();
    elements[1] = (2, 3, 1, &[2, 3, 6, 5]);
    let w = with_mesh(&msh22(&two_quads(), &elements), &sheet_design(SHEETS)).unwrap();
    assert!(w.iter().any(|w| w.contains("face opposite ways")), "{w:?}");
    // Unit slip: drawn in mm, no scale.
    let mm: Vec<(u64, [f64; 3])> = two_quads()
        .into_iter()
        .map(|(t, x)| (t, x.map(|c| c * 1000.0)))
        .collect();
    let w = with_mesh(&msh22(&mm, &sheet_elements()), &sheet_design(SHEETS)).unwrap();
    assert!(w.iter().any(|w| w.contains("\"scale\": 0.001")), "{w:?}");
}

#[test]
fn line_groups_not_under_beams_are_node_sets_and_beams_come_from_lines() {
    let msh = msh22(&two_quads(), &sheet_elements());
    let json = sheet_design(&format!(
        r#"{SHEETS}, "beams": [ {{ "group": "line", "section": "rod", "material": "steel" }} ]"#
    ));
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mesh.msh"), &msh).unwrap();
    let d = load_in(dir.path(), &json).unwrap();
    let m = Mesh::generate(&d, "design.json").unwrap();
    assert_eq!((m.nodes.len(), m.shells.len(), m.beams.len()), (6, 2, 2));
    // Default orientation for a line along x: global z.
    assert_eq!(m.beams[0].orientation, nalgebra::Vector3::z());
    let d = load_in(
        dir.path(),
        &sheet_design(SHEETS).replace(r#""group": "pin""#, r#""group": "line""#),
    )
    .unwrap();
    let m = Mesh::generate(&d, "design.json").unwrap();
    assert_eq!(m.groups["line"].len(), 3);
    assert!(m.beams.is_empty());
    // Serialising the design writes the mesh_files entry, not the patches it expanded into.
    let text: serde_json::Value = serde_json::to_value(&d).unwrap();
    assert_eq!(text["shells"], serde_json::json!([]), "{text}");
    assert_eq!(
        text["mesh_files"][0]["shells"][0]["group"], "sheet",
        "{text}"
    );
}

#[test]
fn export_writes_imported_meshes() {
    let d = load(&plate_import("plate.msh", "", ""));
    let m = Mesh::generate(&d, "design.json").unwrap();
    let deck = flapmodal::export::write_inp(&d, &m, 6, "design.json").unwrap();
    let g = Design::from_json_str(PLATE_GENERATED, "generated.json").unwrap();
    let mg = Mesh::generate(&g, "generated.json").unwrap();
    let deck_g = flapmodal::export::write_inp(&g, &mg, 6, "generated.json").unwrap();
    let shells = |deck: &str| {
        let start = deck.find("*ELEMENT, TYPE=S4").expect("shell block");
        deck[start..]
            .lines()
            .skip(1)
            .take_while(|l| !l.starts_with('*'))
            .count()
    };
    assert_eq!(shells(&deck), 16);
    assert_eq!(shells(&deck), shells(&deck_g));
    let fixed = |deck: &str| {
        let start = deck.find("*BOUNDARY").expect("boundary block");
        deck[start..]
            .lines()
            .skip(1)
            .take_while(|l| !l.starts_with('*'))
            .count()
    };
    assert_eq!(fixed(&deck), fixed(&deck_g));
}

#[test]
fn shipped_meshes_regenerate_with_gmsh() {
    let Ok(out) = std::process::Command::new("gmsh").arg("--version").output() else {
        println!(
            "gmsh is not installed (Debian: apt-get install -y gmsh): regeneration not checked"
        );
        return;
    };
    println!("gmsh {}", String::from_utf8_lossy(&out.stderr).trim());
    let dir = tempfile::tempdir().unwrap();
    for (geo, args, msh) in [
        ("meshes/rect-wing.geo", vec![], "meshes/rect-wing.msh"),
        (
            "meshes/bird-wing.geo",
            vec!["-setnumber", "lc", "24"],
            "meshes/bird-wing-coarse.msh",
        ),
        (
            "meshes/bird-wing.geo",
            vec!["-setnumber", "lc", "12"],
            "meshes/bird-wing-fine.msh",
        ),
    ] {
        let target = dir.path().join("out.msh");
        let status = std::process::Command::new("gmsh")
            .args(["-2", "-format", "msh41"])
            .args(&args)
            .arg(repo(geo))
            .arg("-o")
            .arg(&target)
            .output()
            .unwrap();
        assert!(status.status.success(), "{geo}");
        let parse = |p: &Path| {
            flapmodal::mesh::gmsh::parse(&std::fs::read(p).unwrap(), &p.display().to_string())
                .unwrap()
        };
        let (fresh, shipped) = (parse(&target), parse(&repo(msh)));
        assert_eq!(fresh.elements.len(), shipped.elements.len(), "{msh}");
        assert_eq!(fresh.groups, shipped.groups, "{msh}");
        let d = fresh
            .nodes
            .iter()
            .zip(&shipped.nodes)
            .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        assert!(d < 1e-6, "{msh}: nodes moved by {d} mm");
    }
}

/// cases/baseline.json without battens at the mesh's 24 × 6 divisions, and `wing_mesh` added
/// to its wing (None: the generated trapezoid).
fn baseline_actuator(wing_mesh: Option<serde_json::Value>) -> Design {
    let text = std::fs::read_to_string(repo("cases/baseline.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let wing = v["actuator"]["wing"].as_object_mut().unwrap();
    wing.remove("battens");
    wing.insert("elements".into(), serde_json::json!([24, 6]));
    if let Some(m) = wing_mesh {
        wing.insert("mesh".into(), m);
    }
    load_in(&repo("cases"), &v.to_string()).unwrap()
}

fn wing_mesh(file: &str) -> serde_json::Value {
    serde_json::json!({
        "file": file, "scale": 0.001,
        "shells": [ { "group": "membrane", "thickness": 5e-5, "material": "pet", "part": "wing membrane" } ],
        "beams": [ { "group": "spar", "section": "spar_tube", "material": "carbon", "part": "wing spar", "orientation": [0, -1, 0] } ]
    })
}

#[test]
fn actuator_with_the_imported_rectangular_wing_matches_the_generated_wing() {
    // The wing frame puts rect-wing.msh's nodes where the actuator generates its 24 × 6 wing
    // (x along the spar from D, y aft), and its spar orientation [0, −1, 0] is the generated
    // spar's global x: the same model (module doc), attached at D through the root_le node.
    let generated = baseline_actuator(None);
    let imported = baseline_actuator(Some(wing_mesh("../meshes/rect-wing.msh")));
    let (fg, fi) = (frequencies(&generated), frequencies(&imported));
    println!("actuator, generated wing {fg:?}\n          imported wing  {fi:?}");
    assert_close(&fi, &fg, 1e-8, "actuator wing");
}

#[test]
fn bird_wing_case_analyses() {
    let d = Design::load(&repo("cases/bird-wing.json")).unwrap();
    let options = AnalysisOptions {
        modes: Some(6),
        ..Default::default()
    };
    let a = analyze_design(&d, "cases/bird-wing.json", &options).unwrap();
    let f: Vec<f64> = a.result.modes.iter().map(|m| m.frequency_hz).collect();
    println!("bird wing (coarse): {f:?}");
    println!("warnings: {:?}", a.result.warnings);
    // 304 membrane quadrangles and 24 spar lines of the coarse mesh, attached at D.
    assert_eq!(a.mesh.shells.len(), 304);
    assert!(f.iter().all(|x| x.is_finite() && *x > 0.0));
    assert!(f.windows(2).all(|w| w[0] <= w[1]));
}

#[test]
fn mutated_meshes_never_panic_and_errors_name_the_file() {
    // The msh_import fuzz oracle on a deterministic sample: 400 single- and multi-byte edits of
    // each shipped mesh (a xorshift sequence), read by the MSH reader.
    let seeds = [
        "tests/fixtures/gmsh/plate.msh",
        "tests/fixtures/gmsh/plate-binary.msh",
        "tests/fixtures/gmsh/plate-v22.msh",
        "meshes/rect-wing.msh",
    ];
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut errors = 0;
    for seed in seeds {
        let original = std::fs::read(repo(seed)).unwrap();
        for _ in 0..400 {
            let mut b = original.clone();
            for _ in 0..(1 + next() % 4) {
                let i = (next() as usize) % b.len();
                match next() % 3 {
                    0 => b[i] = (next() % 256) as u8,
                    1 => b.insert(i, b"0123456789 -.\n$e"[(next() % 16) as usize]),
                    _ => {
                        b.remove(i);
                    }
                }
            }
            if let Err(e) = flapmodal::mesh::gmsh::parse(&b, "mutated.msh") {
                errors += 1;
                assert!(e.to_string().starts_with("mutated.msh: "), "{e}");
            }
        }
    }
    println!("{errors} of 1600 mutated meshes refused");
    assert!(errors > 0);
}
