//! Import and analysis of a large Gmsh wing: the bird-wing planform of meshes/bird-wing.geo
//! meshed by Gmsh into about 100k 3-node triangles (`lc` 0.8 mm, no recombination), with its
//! spar, clamped along the root chord. Prints the wall time of the import (reading, placing
//! and checking the MSH file: `Design::from_json_str`), of meshing (merging the nodes),
//! assembly and the modal solve (6 modes).
//!
//! `cargo bench --bench gmsh_import` (needs `gmsh` on PATH, Debian package `gmsh`; without it
//! the bench prints a notice and stops). `GMSH_LC=1.2` changes the element size (mm).

use std::time::Instant;

use flapmodal::design::Design;
use flapmodal::mesh::Mesh;
use flapmodal::modal::{analyze, AnalysisOptions};

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let work = root.join("target/gmsh-bench");
    std::fs::create_dir_all(&work).unwrap();
    let lc = std::env::var("GMSH_LC").unwrap_or_else(|_| "0.8".into());
    // The shipped source with recombination off: triangles.
    let geo = std::fs::read_to_string(root.join("meshes/bird-wing.geo"))
        .unwrap()
        .replace("Mesh.RecombineAll = 1;", "Mesh.RecombineAll = 0;")
        .replace(
            "Mesh.SubdivisionAlgorithm = 1;",
            "Mesh.SubdivisionAlgorithm = 0;",
        );
    std::fs::write(work.join("bird-wing-tri.geo"), geo).unwrap();
    let msh = work.join("bird-wing-tri.msh");
    let clock = Instant::now();
    let status = std::process::Command::new("gmsh")
        .args(["-2", "-format", "msh41", "-bin", "-setnumber", "lc", &lc])
        .arg(work.join("bird-wing-tri.geo"))
        .arg("-o")
        .arg(&msh)
        .output();
    match status {
        Ok(o) if o.status.success() => {}
        _ => {
            println!("gmsh is not installed (apt-get install -y gmsh): bench skipped");
            return;
        }
    }
    let gmsh_s = clock.elapsed().as_secs_f64();
    let json = r#"{
  "name": "bird-wing-tri",
  "materials": {
    "pet": { "youngs_modulus": 4.5e9, "poisson_ratio": 0.38, "density": 1390.0 },
    "carbon": { "youngs_modulus": 1.34e11, "poisson_ratio": 0.3, "density": 1500.0 }
  },
  "sections": { "spar_tube": { "tube": { "outer_diameter": 0.006, "inner_diameter": 0.004 } } },
  "mesh_files": [ { "file": "bird-wing-tri.msh", "scale": 0.001,
    "shells": [ { "group": "membrane", "thickness": 5e-5, "material": "pet" } ],
    "beams": [ { "group": "spar", "section": "spar_tube", "material": "carbon", "orientation": [0, 0, 1] } ] } ],
  "supports": [ { "at": { "group": "root" }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] } ]
}"#;
    let file = work.join("bird-wing-tri.json").display().to_string();
    let clock = Instant::now();
    let design = Design::from_json_str(json, &file).expect("design");
    let import_s = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let mesh = Mesh::generate(&design, &file).expect("mesh");
    let merge_s = clock.elapsed().as_secs_f64();
    println!(
        "bird wing, lc {lc} mm: {} triangles, {} spar lines, {} nodes (gmsh {gmsh_s:.2} s); import {import_s:.3} s, node merge {merge_s:.3} s",
        mesh.triangles.len(),
        mesh.beams.len(),
        mesh.nodes.len(),
    );
    let options = AnalysisOptions {
        modes: Some(6),
        ..Default::default()
    };
    let clock = Instant::now();
    let analysis = analyze(&design, &file, &options).expect("analysis");
    let total_s = clock.elapsed().as_secs_f64();
    let t = analysis.timings;
    println!(
        "{} DOF: analysis {total_s:.2} s (mesh {:.3} s, assembly {:.3} s, solve {:.3} s, post-processing {:.3} s)",
        analysis.result.dofs, t.mesh_s, t.assembly_s, t.solve_s, t.postprocess_s
    );
    let f: Vec<String> = analysis
        .result
        .modes
        .iter()
        .map(|m| format!("{:.4}", m.frequency_hz))
        .collect();
    println!("frequencies (Hz): {}", f.join(", "));
}
