//! Gmsh MSH import: arbitrary bytes, and the shipped meshes (meshes/, tests/fixtures/gmsh/)
//! with byte-level mutations, read by the MSH reader and then imported by a small design
//! (`mesh_files` with a shells group, a beams group and a group support), meshed and
//! assembled. Must never panic or abort on a count; every error must be an input error naming
//! the mesh file or the design file.
#![no_main]
use arbitrary::{Arbitrary, Unstructured};
use libfuzzer_sys::fuzz_target;

const SEEDS: [&[u8]; 5] = [
    include_bytes!("../../tests/fixtures/gmsh/plate.msh"),
    include_bytes!("../../tests/fixtures/gmsh/plate-binary.msh"),
    include_bytes!("../../tests/fixtures/gmsh/plate-v22.msh"),
    include_bytes!("../../meshes/rect-wing.msh"),
    include_bytes!("../../meshes/bird-wing-coarse.msh"),
];

/// A design importing `mesh.msh` from the working directory of the target.
const DESIGN: &str = r#"{
  "name": "fuzz-msh",
  "materials": { "steel": { "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 7800.0 } },
  "sections": { "rod": { "circle": { "diameter": 0.002 } } },
  "mesh_files": [ { "file": "mesh.msh", "scale": 0.001,
    "shells": [ { "group": "plate", "thickness": 0.001, "material": "steel" } ],
    "beams": [ { "group": "edge", "section": "rod", "material": "steel" } ] } ],
  "supports": [ { "at": { "group": "clamp" }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] } ]
}"#;

#[derive(Arbitrary, Debug)]
enum Input<'a> {
    Raw(&'a [u8]),
    Mutated {
        seed: u8,
        edits: Vec<(u16, u8, bool)>,
    },
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let Ok(input) = Input::arbitrary(&mut u) else {
        return;
    };
    let bytes: Vec<u8> = match input {
        Input::Raw(b) => b.to_vec(),
        Input::Mutated { seed, edits } => {
            let mut b = SEEDS[seed as usize % SEEDS.len()].to_vec();
            for (at, byte, insert) in edits.into_iter().take(8) {
                if b.is_empty() {
                    break;
                }
                let i = at as usize * 7 % b.len();
                if insert {
                    b.insert(i, byte);
                } else {
                    b[i] = byte;
                }
            }
            b
        }
    };
    // The reader alone.
    match flapmodal::mesh::gmsh::parse(&bytes, "fuzz.msh") {
        Ok(mesh) => {
            for e in &mesh.elements {
                assert!(e.nodes.iter().all(|&n| n < mesh.nodes.len()));
                assert!(e.groups.iter().all(|&g| g < mesh.groups.len()));
            }
        }
        Err(e) => {
            let m = e.to_string();
            assert!(m.starts_with("fuzz.msh: "), "{m}");
        }
    }
    // The import through a design.
    let dir = std::env::temp_dir().join(format!("flapmodal-fuzz-msh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("mesh.msh"), &bytes).unwrap();
    let file = dir.join("design.json").display().to_string();
    let mesh_file = dir.join("mesh.msh").display().to_string();
    match flapmodal::design::Design::from_json_str(DESIGN, &file) {
        Ok(design) => {
            match flapmodal::mesh::Mesh::generate(&design, &file) {
                Ok(mesh) if mesh.nodes.len() <= 400 => {
                    if let Err(e) = flapmodal::assembly::assemble(&design, &mesh, &file) {
                        flapmodal_fuzz::check_error(&e, &file);
                    }
                }
                Ok(_) => {}
                Err(e) => flapmodal_fuzz::check_error(&e, &file),
            }
        }
        Err(e) => {
            let m = e.to_string();
            assert!(e.is_input_error(), "{m}");
            assert!(m.starts_with(&file) || m.starts_with(&mesh_file), "{m}");
        }
    }
});
