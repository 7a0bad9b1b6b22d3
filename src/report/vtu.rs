//! Mode shapes for ParaView: VTK XML UnstructuredGrid files (ASCII) and a PVD collection.
//!
//! Files written into the report directory:
//! - `modes.vtu`: the mesh with every mode as point vector arrays `mode_<i>` (nodal
//!   translations) and `mode_<i>_rotation` (nodal rotations), for comparing modes side by side;
//!   field data `frequency_hz` lists the frequencies in mode order.
//! - `mode_<i>.vtu`: the mesh with one mode as `displacement` (translations), `rotation` and
//!   `displacement_magnitude`, and field data `mode` and `frequency_hz`.
//! - `modes.pvd`: a collection of the `mode_<i>.vtu` files with timestep = mode number.
//!
//! Complex modes (non-proportional damping, [`crate::modal::complex::ComplexShape`]) carry their
//! shape ψ, normalised with `ψᴴMψ = 1` and the largest translation component real and positive:
//! `displacement` and `rotation` are `Re ψ`, `displacement_imag` and `rotation_imag` are `Im ψ`,
//! `displacement_magnitude` is the translation amplitude `|ψ|` of each node and
//! `displacement_phase_deg` the phase of ux, uy, uz (degrees); in `modes.vtu` they are
//! `mode_<i>_imag` and `mode_<i>_rotation_imag`. The motion over one cycle is
//! `Re(ψ e^{iθ}) = Re ψ cos θ − Im ψ sin θ`: a Calculator with
//! `displacement*cos(θ) - displacement_imag*sin(θ)` for θ stepped over 0…2π, followed by
//! *Warp By Vector*, animates it. Real modes have no imaginary arrays.
//!
//! In ParaView: open `modes.pvd`, apply *Warp By Vector* on `displacement`, choose a scale
//! factor, and step through the modes with the time controls (the "time" is the mode number);
//! the warp filter follows because every step has the same array name. Shapes are
//! mass-normalised (φᵀMφ = 1, m·kg^-½), so only relative amplitudes mean anything.
//!
//! Cells: beams are `VTK_LINE` (3), then 4-node shells `VTK_QUAD` (9), then 3-node shells
//! `VTK_TRIANGLE` (5), all with the mesh's counter-clockwise node order; cell data
//! `element_kind` (0 beam, 1 shell of either kind) and `feature` (index of the design's beam
//! line or shell patch). Format: VTK File Formats, "XML File Formats" (Kitware, VTK User's
//! Guide, 11th ed.).

use std::fmt::Write as _;
use std::path::Path;

use rayon::prelude::*;

use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::report::write_atomic;

/// VTK cell type of a 2-node line.
pub const VTK_LINE: u8 = 3;
/// VTK cell type of a 4-node quadrilateral.
pub const VTK_QUAD: u8 = 9;
/// VTK cell type of a 3-node triangle.
pub const VTK_TRIANGLE: u8 = 5;

/// Writes `modes.vtu`, `mode_<i>.vtu` (i = 1…N) and `modes.pvd` into `dir`.
/// `shapes[i]` has 6 values per node (ux, uy, uz, rx, ry, rz); `frequencies_hz[i]` is its
/// frequency.
pub fn write_modes_vtu(
    dir: &Path,
    mesh: &Mesh,
    shapes: &[Vec<f64>],
    frequencies_hz: &[f64],
) -> Result<(), Error> {
    write_complex_modes_vtu(dir, mesh, shapes, &[], frequencies_hz)
}

/// [`write_modes_vtu`] with the imaginary parts of complex modes: `imag[i]` is `Im ψ` of mode i
/// (`shapes[i]` its `Re ψ`), `None` (or missing) for a real mode.
pub fn write_complex_modes_vtu(
    dir: &Path,
    mesh: &Mesh,
    shapes: &[Vec<f64>],
    imag: &[Option<Vec<f64>>],
    frequencies_hz: &[f64],
) -> Result<(), Error> {
    let fail = |file: &str, message: String| Error::Write {
        path: dir.join(file).display().to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, message),
    };
    validate(mesh, shapes, frequencies_hz).map_err(|m| fail("modes.vtu", m))?;
    let imag: Vec<Option<&[f64]>> = (0..shapes.len())
        .map(|i| imag.get(i).and_then(|v| v.as_deref()))
        .collect();
    for v in imag.iter().flatten() {
        if v.len() != DOFS_PER_NODE * mesh.nodes.len() || v.iter().any(|x| !x.is_finite()) {
            return Err(fail(
                "modes.vtu",
                "an imaginary part has the wrong length or non-finite values".into(),
            ));
        }
    }

    let geometry = geometry_xml(mesh);
    // The combined file and the per-mode files are independent: written side by side.
    let (all_written, modes_written) = rayon::join(
        || write_all_modes(dir, mesh, shapes, &imag, frequencies_hz, &geometry),
        || {
            shapes
                .par_iter()
                .zip(frequencies_hz)
                .enumerate()
                .try_for_each(|(i, (shape, &f))| {
                    write_one_mode(dir, mesh, i, shape, imag[i], f, &geometry)
                })
        },
    );
    all_written?;
    modes_written?;

    // The collection last: it never names a file that is not there yet.
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for i in 1..=shapes.len() {
        let _ = writeln!(
            pvd,
            "    <DataSet timestep=\"{i}\" group=\"\" part=\"0\" file=\"mode_{i}.vtu\"/>"
        );
    }
    pvd.push_str("  </Collection>\n</VTKFile>\n");
    write_atomic(&dir.join("modes.pvd"), pvd.as_bytes())
}

/// `modes.vtu`: every mode as a pair of point arrays.
fn write_all_modes(
    dir: &Path,
    mesh: &Mesh,
    shapes: &[Vec<f64>],
    imag: &[Option<&[f64]>],
    frequencies_hz: &[f64],
    geometry: &str,
) -> Result<(), Error> {
    let mut all = String::new();
    header(&mut all);
    all.push_str("    <FieldData>\n");
    field_array(&mut all, "frequency_hz", frequencies_hz);
    all.push_str("    </FieldData>\n");
    piece_open(&mut all, mesh);
    let _ = writeln!(
        all,
        "      <PointData{}>",
        if shapes.is_empty() {
            String::new()
        } else {
            " Vectors=\"mode_1\"".to_string()
        }
    );
    for (i, shape) in shapes.iter().enumerate() {
        let name = format!("mode_{}", i + 1);
        float_array(&mut all, &name, 3, nodal(shape, 0), 8);
        float_array(&mut all, &format!("{name}_rotation"), 3, nodal(shape, 3), 8);
        if let Some(im) = imag[i] {
            float_array(&mut all, &format!("{name}_imag"), 3, nodal(im, 0), 8);
            float_array(
                &mut all,
                &format!("{name}_rotation_imag"),
                3,
                nodal(im, 3),
                8,
            );
        }
    }
    all.push_str("      </PointData>\n");
    all.push_str(geometry);
    footer(&mut all);

    write_atomic(&dir.join("modes.vtu"), all.as_bytes())
}

/// `mode_<i + 1>.vtu`.
fn write_one_mode(
    dir: &Path,
    mesh: &Mesh,
    i: usize,
    shape: &[f64],
    imag: Option<&[f64]>,
    f: f64,
    geometry: &str,
) -> Result<(), Error> {
    let mut s = String::new();
    header(&mut s);
    s.push_str("    <FieldData>\n");
    let _ = writeln!(
        s,
        "      <DataArray type=\"Int32\" Name=\"mode\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>",
        i + 1
    );
    field_array(&mut s, "frequency_hz", &[f]);
    s.push_str("    </FieldData>\n");
    piece_open(&mut s, mesh);
    s.push_str("      <PointData Vectors=\"displacement\" Scalars=\"displacement_magnitude\">\n");
    float_array(&mut s, "displacement", 3, nodal(shape, 0), 8);
    float_array(&mut s, "rotation", 3, nodal(shape, 3), 8);
    match imag {
        None => {
            let magnitude = shape
                .chunks_exact(DOFS_PER_NODE)
                .map(|u| (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt());
            float_array(&mut s, "displacement_magnitude", 1, magnitude, 8);
        }
        Some(im) => {
            float_array(&mut s, "displacement_imag", 3, nodal(im, 0), 8);
            float_array(&mut s, "rotation_imag", 3, nodal(im, 3), 8);
            let pairs = || {
                shape
                    .chunks_exact(DOFS_PER_NODE)
                    .zip(im.chunks_exact(DOFS_PER_NODE))
            };
            let magnitude = pairs().map(|(r, m)| {
                (0..3)
                    .map(|d| r[d] * r[d] + m[d] * m[d])
                    .sum::<f64>()
                    .sqrt()
            });
            float_array(&mut s, "displacement_magnitude", 1, magnitude, 8);
            let phase = pairs().flat_map(|(r, m)| {
                (0..3).map(move |d| {
                    if r[d] == 0.0 && m[d] == 0.0 {
                        0.0
                    } else {
                        m[d].atan2(r[d]).to_degrees()
                    }
                })
            });
            float_array(&mut s, "displacement_phase_deg", 3, phase, 8);
        }
    }
    s.push_str("      </PointData>\n");
    s.push_str(geometry);
    footer(&mut s);
    write_atomic(&dir.join(format!("mode_{}.vtu", i + 1)), s.as_bytes())
}

fn validate(mesh: &Mesh, shapes: &[Vec<f64>], frequencies_hz: &[f64]) -> Result<(), String> {
    let n = mesh.nodes.len();
    if shapes.len() != frequencies_hz.len() {
        return Err(format!(
            "{} mode shapes but {} frequencies",
            shapes.len(),
            frequencies_hz.len()
        ));
    }
    for (i, shape) in shapes.iter().enumerate() {
        if shape.len() != DOFS_PER_NODE * n {
            return Err(format!(
                "mode {} has {} values, expected {} for {n} nodes",
                i + 1,
                shape.len(),
                DOFS_PER_NODE * n
            ));
        }
        if shape.iter().any(|v| !v.is_finite()) {
            return Err(format!("mode {} has non-finite values", i + 1));
        }
    }
    if let Some(i) = frequencies_hz.iter().position(|f| !f.is_finite()) {
        return Err(format!("the frequency of mode {} is not finite", i + 1));
    }
    if mesh.nodes.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
        return Err("the mesh has non-finite node coordinates".into());
    }
    let bad = mesh
        .beams
        .iter()
        .flat_map(|b| b.nodes)
        .chain(
            mesh.shell_elements()
                .flat_map(|(_, nodes)| nodes.iter().copied()),
        )
        .any(|i| i >= n);
    if bad {
        return Err("an element refers to a node outside the mesh".into());
    }
    Ok(())
}

/// Translations (`offset` 0) or rotations (`offset` 3) of every node, flattened.
fn nodal(shape: &[f64], offset: usize) -> impl Iterator<Item = f64> + '_ {
    shape
        .chunks_exact(DOFS_PER_NODE)
        .flat_map(move |u| u[offset..offset + 3].iter().copied())
}

fn header(s: &mut String) {
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    s.push_str("  <UnstructuredGrid>\n");
}

fn piece_open(s: &mut String, mesh: &Mesh) {
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        mesh.nodes.len(),
        mesh.beams.len() + mesh.shell_element_count()
    );
}

fn footer(s: &mut String) {
    s.push_str("    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
}

/// A Float64 DataArray, `per_line` tuples a line.
fn float_array(
    s: &mut String,
    name: &str,
    components: usize,
    values: impl Iterator<Item = f64>,
    per_line: usize,
) {
    let _ = writeln!(
        s,
        "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"ascii\">"
    );
    write_values(s, values, components * per_line, push_float);
    s.push_str("        </DataArray>\n");
}

/// A Float64 array of the dataset's field data (VTK needs `NumberOfTuples` there).
fn field_array(s: &mut String, name: &str, values: &[f64]) {
    let _ = writeln!(
        s,
        "      <DataArray type=\"Float64\" Name=\"{name}\" NumberOfTuples=\"{}\" format=\"ascii\">",
        values.len()
    );
    write_values(s, values.iter().copied(), 6, push_float);
    s.push_str("      </DataArray>\n");
}

/// Shortest decimal that reads back to the same f64 (Ryū; e.g. `0.25`, `-1.5e-7`): exact,
/// and without the allocation per value of `format!`, which dominated the writing of large
/// meshes.
fn push_float(s: &mut String, v: f64) {
    s.push_str(ryu::Buffer::new().format_finite(v));
}

fn push_integer(s: &mut String, v: impl std::fmt::Display) {
    let _ = write!(s, "{v}");
}

/// Values separated by spaces, `per_line` a line, indented for a DataArray.
fn write_values<T>(
    s: &mut String,
    values: impl Iterator<Item = T>,
    per_line: usize,
    push: impl Fn(&mut String, T),
) {
    let mut count = 0;
    for v in values {
        if count % per_line == 0 {
            if count > 0 {
                s.push('\n');
            }
            s.push_str("          ");
        } else {
            s.push(' ');
        }
        push(s, v);
        count += 1;
    }
    if count > 0 {
        s.push('\n');
    }
}

/// Points, cells and cell data: identical in every file.
fn geometry_xml(mesh: &Mesh) -> String {
    let mut s = String::new();
    s.push_str("      <CellData Scalars=\"element_kind\">\n");
    s.push_str("        <DataArray type=\"Int32\" Name=\"element_kind\" format=\"ascii\">\n");
    write_values(
        &mut s,
        std::iter::repeat(0)
            .take(mesh.beams.len())
            .chain(std::iter::repeat(1).take(mesh.shell_element_count())),
        24,
        push_integer,
    );
    s.push_str("        </DataArray>\n");
    s.push_str("        <DataArray type=\"Int32\" Name=\"feature\" format=\"ascii\">\n");
    write_values(
        &mut s,
        mesh.beams
            .iter()
            .map(|b| b.line)
            .chain(mesh.shell_elements().map(|(patch, _)| patch)),
        24,
        push_integer,
    );
    s.push_str("        </DataArray>\n");
    s.push_str("      </CellData>\n");

    s.push_str("      <Points>\n");
    float_array(
        &mut s,
        "coordinates",
        3,
        mesh.nodes.iter().flat_map(|p| [p.x, p.y, p.z]),
        4,
    );
    s.push_str("      </Points>\n");

    s.push_str("      <Cells>\n");
    s.push_str("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    write_values(
        &mut s,
        mesh.beams.iter().flat_map(|b| b.nodes).chain(
            mesh.shell_elements()
                .flat_map(|(_, nodes)| nodes.iter().copied()),
        ),
        16,
        push_integer,
    );
    s.push_str("        </DataArray>\n");
    s.push_str("        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    let quads_end = 2 * mesh.beams.len() + 4 * mesh.shells.len();
    let offsets = (1..=mesh.beams.len())
        .map(|k| 2 * k)
        .chain((1..=mesh.shells.len()).map(|k| 2 * mesh.beams.len() + 4 * k))
        .chain((1..=mesh.triangles.len()).map(|k| quads_end + 3 * k));
    write_values(&mut s, offsets, 16, push_integer);
    s.push_str("        </DataArray>\n");
    s.push_str("        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    write_values(
        &mut s,
        std::iter::repeat(VTK_LINE)
            .take(mesh.beams.len())
            .chain(std::iter::repeat(VTK_QUAD).take(mesh.shells.len()))
            .chain(std::iter::repeat(VTK_TRIANGLE).take(mesh.triangles.len())),
        24,
        push_integer,
    );
    s.push_str("        </DataArray>\n");
    s.push_str("      </Cells>\n");
    s
}

/// A cell array of a static report: name, components per cell, values in cell order (beams,
/// then quads, then triangles).
pub type CellArray = (String, usize, Vec<f64>);

/// Writes `static.vtu` into `dir`: the mesh with point arrays `displacement` (m), `rotation`
/// (rad) and `displacement_magnitude`, and the given cell arrays next to `element_kind` and
/// `feature` (ParaView: *Warp By Vector* on `displacement`, colour by a cell array).
pub fn write_static_vtu(
    dir: &Path,
    mesh: &Mesh,
    displacement: &[f64],
    cells: &[CellArray],
) -> Result<(), Error> {
    let fail = |message: String| Error::Write {
        path: dir.join("static.vtu").display().to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, message),
    };
    validate(mesh, &[displacement.to_vec()], &[0.0]).map_err(fail)?;
    let n_cells = mesh.beams.len() + mesh.shell_element_count();
    let mut extra = String::new();
    for (name, components, values) in cells {
        if values.len() != components * n_cells || values.iter().any(|v| !v.is_finite()) {
            return Err(fail(format!(
                "cell array {name} has {} values (finite: {}) for {n_cells} cells",
                values.len(),
                values.iter().all(|v| v.is_finite())
            )));
        }
        float_array(&mut extra, name, *components, values.iter().copied(), 8);
    }
    let geometry = geometry_xml(mesh).replacen(
        "      </CellData>\n",
        &format!("{extra}      </CellData>\n"),
        1,
    );
    let mut s = String::new();
    header(&mut s);
    piece_open(&mut s, mesh);
    s.push_str("      <PointData Vectors=\"displacement\" Scalars=\"displacement_magnitude\">\n");
    float_array(&mut s, "displacement", 3, nodal(displacement, 0), 8);
    float_array(&mut s, "rotation", 3, nodal(displacement, 3), 8);
    let magnitude = displacement
        .chunks_exact(DOFS_PER_NODE)
        .map(|u| (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt());
    float_array(&mut s, "displacement_magnitude", 1, magnitude, 8);
    s.push_str("      </PointData>\n");
    s.push_str(&geometry);
    footer(&mut s);
    write_atomic(&dir.join("static.vtu"), s.as_bytes())
}

/// One frame of a time series: node positions (m, global), the elastic displacement on all
/// nodal DOFs and the time (s).
pub struct Frame<'a> {
    pub time_s: f64,
    pub positions: &'a [[f64; 3]],
    pub displacement: &'a [f64],
}

/// Writes `<stem>_NNN.vtu` per frame and `<stem>.pvd` (timestep = time in s) into `dir`: the mesh
/// at each frame's positions (the rigid motion, which ParaView animates as the geometry moves)
/// with point arrays `displacement` (the elastic part, m — *Warp By Vector* magnifies it),
/// `rotation` and `displacement_magnitude`.
pub fn write_time_series_vtu(
    dir: &Path,
    stem: &str,
    mesh: &Mesh,
    frames: &[Frame<'_>],
) -> Result<(), Error> {
    let fail = |message: String| Error::Write {
        path: dir.join(format!("{stem}.pvd")).display().to_string(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, message),
    };
    for f in frames {
        if f.positions.len() != mesh.nodes.len()
            || f.positions.iter().flatten().any(|v| !v.is_finite())
            || !f.time_s.is_finite()
        {
            return Err(fail(format!(
                "a frame has {} positions for {} nodes, or a non-finite value",
                f.positions.len(),
                mesh.nodes.len()
            )));
        }
        validate(mesh, &[f.displacement.to_vec()], &[0.0]).map_err(fail)?;
    }
    frames.par_iter().enumerate().try_for_each(|(i, f)| {
        let mut moved = mesh.clone();
        for (n, p) in moved.nodes.iter_mut().zip(f.positions) {
            *n = nalgebra::Vector3::new(p[0], p[1], p[2]);
        }
        let mut s = String::new();
        header(&mut s);
        piece_open(&mut s, &moved);
        s.push_str(
            "      <PointData Vectors=\"displacement\" Scalars=\"displacement_magnitude\">\n",
        );
        float_array(&mut s, "displacement", 3, nodal(f.displacement, 0), 8);
        float_array(&mut s, "rotation", 3, nodal(f.displacement, 3), 8);
        let magnitude = f
            .displacement
            .chunks_exact(DOFS_PER_NODE)
            .map(|u| (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt());
        float_array(&mut s, "displacement_magnitude", 1, magnitude, 8);
        s.push_str("      </PointData>\n");
        s.push_str(&geometry_xml(&moved));
        footer(&mut s);
        write_atomic(&dir.join(format!("{stem}_{i:03}.vtu")), s.as_bytes())
    })?;
    let mut pvd = String::new();
    pvd.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n");
    for (i, f) in frames.iter().enumerate() {
        let _ = writeln!(
            pvd,
            "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{stem}_{i:03}.vtu\"/>",
            ryu::Buffer::new().format_finite(f.time_s)
        );
    }
    pvd.push_str("  </Collection>\n</VTKFile>\n");
    write_atomic(&dir.join(format!("{stem}.pvd")), pvd.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{BeamRecord, ShellRecord, TriangleRecord};
    use nalgebra::Vector3;

    /// A unit square shell with a beam hanging from one corner: 5 nodes, 2 cells.
    fn mixed_mesh() -> Mesh {
        Mesh {
            nodes: vec![
                Vector3::new(0.0, 0.0, 0.0),
                Vector3::new(1.0, 0.0, 0.0),
                Vector3::new(1.0, 1.0, 0.0),
                Vector3::new(0.0, 1.0, 0.0),
                Vector3::new(0.0, 0.0, -1.0),
            ],
            point_nodes: vec![],
            beams: vec![BeamRecord {
                nodes: [4, 0],
                line: 0,
                orientation: Vector3::y(),
            }],
            shells: vec![ShellRecord {
                nodes: [0, 1, 2, 3],
                patch: 0,
            }],
            triangles: vec![],
            tolerance: 1e-9,
            groups: Default::default(),
        }
    }

    /// The whitespace-normalised contents of the `DataArray` named `name` in a VTU text.
    fn data_array(text: &str, name: &str) -> String {
        let at = text.find(&format!("Name=\"{name}\"")).unwrap();
        let open = text[at..].find('>').unwrap() + at + 1;
        let close = text[open..].find("</DataArray>").unwrap() + open;
        text[open..close]
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    }

    #[test]
    fn beams_then_shells_with_running_offsets() {
        let dir = tempfile::tempdir().unwrap();
        let mesh = mixed_mesh();
        let shape: Vec<f64> = (0..30).map(|i| i as f64 * 0.5).collect();
        write_modes_vtu(dir.path(), &mesh, &[shape], &[12.5]).unwrap();
        let text = std::fs::read_to_string(dir.path().join("modes.vtu")).unwrap();
        let array = |name: &str| data_array(&text, name);
        // VTK offsets are the running end of each cell's connectivity: 2 for the line, 2 + 4.
        assert_eq!(array("connectivity"), "4 0 0 1 2 3");
        assert_eq!(array("offsets"), "2 6");
        assert_eq!(array("types"), "3 9");
        assert_eq!(array("element_kind"), "0 1");
        // Node 1 translations are shape[6..9], rotations shape[9..12].
        let numbers = |name: &str| -> Vec<f64> {
            array(name)
                .split(' ')
                .map(|v| v.parse().expect("a number"))
                .collect()
        };
        assert_eq!(numbers("mode_1")[..6], [0.0, 0.5, 1.0, 3.0, 3.5, 4.0]);
        assert_eq!(numbers("mode_1_rotation")[..4], [1.5, 2.0, 2.5, 4.5]);
        let one = std::fs::read_to_string(dir.path().join("mode_1.vtu")).unwrap();
        assert!(one.contains("Name=\"frequency_hz\" NumberOfTuples=\"1\""));
    }

    #[test]
    fn triangles_follow_the_quads_as_vtk_triangles() {
        let dir = tempfile::tempdir().unwrap();
        let mut mesh = mixed_mesh();
        mesh.nodes.push(Vector3::new(2.0, 0.0, 0.0));
        mesh.triangles.push(TriangleRecord {
            nodes: [1, 5, 2],
            patch: 1,
        });
        write_modes_vtu(dir.path(), &mesh, &[vec![0.0; 36]], &[1.0]).unwrap();
        let text = std::fs::read_to_string(dir.path().join("modes.vtu")).unwrap();
        let array = |name: &str| data_array(&text, name);
        // VTK File Formats: VTK_TRIANGLE = 5; offsets run on: 2, 2 + 4, 6 + 3.
        assert_eq!(array("connectivity"), "4 0 0 1 2 3 1 5 2");
        assert_eq!(array("offsets"), "2 6 9");
        assert_eq!(array("types"), "3 9 5");
        assert_eq!(array("element_kind"), "0 1 1");
        assert_eq!(array("feature"), "0 0 1");
        assert!(text.contains("NumberOfCells=\"3\""));
    }

    #[test]
    fn inconsistent_input_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let mesh = mixed_mesh();
        let short = vec![0.0; 29];
        assert!(write_modes_vtu(dir.path(), &mesh, &[short], &[1.0]).is_err());
        assert!(write_modes_vtu(dir.path(), &mesh, &[vec![0.0; 30]], &[]).is_err());
        assert!(write_modes_vtu(dir.path(), &mesh, &[vec![f64::NAN; 30]], &[1.0]).is_err());
        // Nothing was written for a rejected input.
        assert!(!dir.path().join("modes.pvd").exists());
    }
}
