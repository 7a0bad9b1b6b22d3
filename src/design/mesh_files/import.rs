//! Reading one mesh file against its `mesh_files` entry: the scale and transform, the node
//! merge within the file, the groups the entry names and their elements (types, degenerate or
//! inverted elements, warping), the topology warnings (flipped normals, non-manifold edges,
//! disconnected pieces) and the unit-slip check on the mesh's size. The result is an
//! [`ImportedMesh`]; errors name the design key or the mesh file's element tag.

use std::collections::BTreeMap;

use nalgebra::Vector3;

use super::{Imported, ImportedMesh, MeshFile, PLAUSIBLE_SIZE_M, WARP_WARNING};
use crate::design::Design;
use crate::error::Error;
use crate::mesh::gmsh::{self, MshMesh};

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Places and checks one parsed file against its design entry.
pub(super) fn import(
    design: &Design,
    spec: &MeshFile,
    msh: &MshMesh,
    shown: &str,
    file: &str,
    key: &str,
) -> Result<ImportedMesh, Error> {
    let err = |k: &str, m: String| Error::invalid(file, format!("{key}{k}"), m);
    if !(spec.scale.is_finite() && spec.scale > 0.0) {
        return Err(err(
            ".scale",
            format!(
                "must be a positive finite factor, found {} (a negative scale would mirror the mesh)",
                spec.scale
            ),
        ));
    }
    let transform = spec.transform.clone().unwrap_or_default();
    if !finite3(&transform.translate) {
        return Err(err(".transform.translate", "must be finite".into()));
    }
    if !finite3(&transform.rotate_deg) {
        return Err(err(".transform.rotate_deg", "must be finite".into()));
    }
    if spec.shells.is_empty() && spec.beams.is_empty() {
        return Err(err(
            "",
            format!("{shown}: the entry lists neither `shells` nor `beams`, so nothing of the mesh would be analysed"),
        ));
    }
    let group_names: Vec<&str> = {
        let mut v: Vec<&str> = msh.groups.iter().map(|g| g.name.as_str()).collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let known = || {
        if group_names.is_empty() {
            "the file defines no physical group (Gmsh: Physical Surface / Physical Curve)"
                .to_string()
        } else {
            format!("the file's physical groups are {group_names:?}")
        }
    };
    // Elements of each group (by name), by index into msh.elements.
    let mut members: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (e, el) in msh.elements.iter().enumerate() {
        for &g in &el.groups {
            members
                .entry(msh.groups[g].name.as_str())
                .or_default()
                .push(e);
        }
    }
    // Every element the design reaches must be of a type the import knows.
    for el in &msh.elements {
        if !el.groups.is_empty()
            && ![gmsh::POINT, gmsh::LINE2, gmsh::TRIANGLE3, gmsh::QUAD4].contains(&el.kind)
        {
            let name = gmsh::element_type(el.kind).map_or("unknown", |t| t.1);
            return Err(Error::invalid(
                shown,
                format!("element {}", el.tag),
                format!(
                    "is a {name} (Gmsh type {}), which cannot be imported: flapmodal takes 2-node lines, 3-node triangles and 4-node quadrangles (Gmsh: Mesh.ElementOrder = 1; volume meshes are not shells)",
                    el.kind
                ),
            ));
        }
    }

    // Placement, then merge duplicates within the file.
    let placed: Vec<Vector3<f64>> = msh
        .nodes
        .iter()
        .map(|p| transform.apply(Vector3::from(*p) * spec.scale))
        .collect();
    let (lo, hi) = bounds(&placed);
    let diagonal = (hi - lo).norm();
    let tol = if diagonal.is_finite() && diagonal > 0.0 {
        crate::design::COINCIDENCE_TOLERANCE * diagonal
    } else {
        f64::MIN_POSITIVE
    };
    let (nodes, map, duplicates) = merge_nodes(&placed, tol);
    let mut warnings = Vec::new();
    if let Some((a, b)) = duplicates.first() {
        warnings.push(format!(
            "{shown}: {} duplicate node(s) merged with a coincident node (e.g. node {} onto node {}); Gmsh: Geometry.Tolerance / Coherence",
            duplicates.len(),
            msh.node_tags[*a],
            msh.node_tags[*b]
        ));
    }

    let mut quads = Vec::new();
    let mut triangles = Vec::new();
    let mut lines = Vec::new();
    let mut beam_orientations = Vec::new();
    let mut worst_warp = (0.0, 0u64);
    for (j, g) in spec.shells.iter().enumerate() {
        let path = format!("{key}.shells[{j}]");
        if !(g.thickness.is_finite()
            && g.thickness > 0.0
            && g.thickness <= crate::design::validate::MAX_LENGTH)
        {
            return Err(Error::invalid(
                file,
                format!("{path}.thickness"),
                format!("must be a positive finite length, found {}", g.thickness),
            ));
        }
        material(design, file, &format!("{path}.material"), &g.material)?;
        let Some(list) = members.get(g.group.as_str()) else {
            return Err(Error::invalid(
                file,
                format!("{path}.group"),
                format!("{shown} has no physical group {:?}: {}", g.group, known()),
            ));
        };
        let mut q = Vec::new();
        let mut t = Vec::new();
        for &e in list {
            let el = &msh.elements[e];
            let ns: Vec<usize> = el.nodes.iter().map(|&n| map[n]).collect();
            match el.kind {
                gmsh::QUAD4 => {
                    let nodes4 = [ns[0], ns[1], ns[2], ns[3]];
                    let warp = check_quad(&nodes, nodes4, tol)
                        .map_err(|m| Error::invalid(shown, format!("element {}", el.tag), m))?;
                    if warp > worst_warp.0 {
                        worst_warp = (warp, el.tag);
                    }
                    q.push(Imported {
                        nodes: nodes4,
                        tag: el.tag,
                    });
                }
                gmsh::TRIANGLE3 => {
                    let nodes3 = [ns[0], ns[1], ns[2]];
                    check_triangle(&nodes, nodes3, tol)
                        .map_err(|m| Error::invalid(shown, format!("element {}", el.tag), m))?;
                    t.push(Imported {
                        nodes: nodes3,
                        tag: el.tag,
                    });
                }
                _ => {}
            }
        }
        if q.is_empty() && t.is_empty() {
            return Err(Error::invalid(
                file,
                format!("{path}.group"),
                format!(
                    "the group {:?} of {shown} holds no surface element (3-node triangle or 4-node quadrangle): list curve groups under `beams`",
                    g.group
                ),
            ));
        }
        quads.push(q);
        triangles.push(t);
    }
    for (j, g) in spec.beams.iter().enumerate() {
        let path = format!("{key}.beams[{j}]");
        if !design.sections.contains_key(&g.section) {
            return Err(Error::invalid(
                file,
                format!("{path}.section"),
                format!("no section named {:?}", g.section),
            ));
        }
        material(design, file, &format!("{path}.material"), &g.material)?;
        let orientation = match &g.orientation {
            Some(o) => {
                let v = Vector3::from(*o);
                if !(finite3(o) && v.norm() > 0.0) {
                    return Err(Error::invalid(
                        file,
                        format!("{path}.orientation"),
                        format!("must be a finite non-zero direction, found {o:?}"),
                    ));
                }
                // Turned with the mesh (the translation does not move a direction).
                Some((transform.apply(v) - transform.apply(Vector3::zeros())).normalize())
            }
            None => None,
        };
        beam_orientations.push(orientation.map(|o| [o.x, o.y, o.z]));
        let Some(list) = members.get(g.group.as_str()) else {
            return Err(Error::invalid(
                file,
                format!("{path}.group"),
                format!("{shown} has no physical group {:?}: {}", g.group, known()),
            ));
        };
        let mut l = Vec::new();
        for &e in list {
            let el = &msh.elements[e];
            match el.kind {
                gmsh::TRIANGLE3 | gmsh::QUAD4 => {
                    return Err(Error::invalid(
                        file,
                        format!("{path}.group"),
                        format!(
                            "the group {:?} of {shown} is a surface group (element {} is a {}): list it under `shells`",
                            g.group,
                            el.tag,
                            gmsh::element_type(el.kind).map_or("surface element", |t| t.1)
                        ),
                    ))
                }
                gmsh::LINE2 => {
                    let ab = [map[el.nodes[0]], map[el.nodes[1]]];
                    let axis = nodes[ab[1]] - nodes[ab[0]];
                    if axis.norm() <= tol {
                        return Err(Error::invalid(
                            shown,
                            format!("element {}", el.tag),
                            "the 2-node line is degenerate: its nodes coincide",
                        ));
                    }
                    if let Some(o) = orientation {
                        if axis.normalize().cross(&o).norm() < 1e-6 {
                            return Err(Error::invalid(
                                file,
                                format!("{path}.orientation"),
                                format!(
                                    "is parallel to element {} of {shown}: it must give the direction of the section's local z (height) axis",
                                    el.tag
                                ),
                            ));
                        }
                    }
                    l.push(Imported { nodes: ab, tag: el.tag });
                }
                _ => {}
            }
        }
        if l.is_empty() {
            return Err(Error::invalid(
                file,
                format!("{path}.group"),
                format!("the group {:?} of {shown} holds no 2-node line", g.group),
            ));
        }
        lines.push(l);
    }

    if worst_warp.0 > WARP_WARNING {
        warnings.push(format!(
            "{shown}: quadrangles far from planar: the worst, element {}, is warped by {:.3} of its mean edge (the flat shell is poor beyond about {WARP_WARNING}, refused beyond {})",
            worst_warp.1,
            worst_warp.0,
            crate::element::shell::WARPING_LIMIT
        ));
    }
    topology_warnings(
        &quads,
        &triangles,
        &lines,
        nodes.len(),
        shown,
        &mut warnings,
    );
    if spec.scale == 1.0 && diagonal > PLAUSIBLE_SIZE_M[1] {
        warnings.push(format!(
            "{shown}: the mesh spans {diagonal:.4} m, far larger than a flapping-wing structure: a mesh drawn in millimetres needs \"scale\": 0.001"
        ));
    } else if diagonal < PLAUSIBLE_SIZE_M[0] {
        warnings.push(format!(
            "{shown}: the mesh spans only {diagonal:.3e} m after scaling: check `scale`"
        ));
    }

    let mut groups: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for (name, list) in &members {
        let mut ns: Vec<usize> = list
            .iter()
            .flat_map(|&e| msh.elements[e].nodes.iter().map(|&n| map[n]))
            .collect();
        ns.sort_unstable();
        ns.dedup();
        groups.insert(name.to_string(), ns);
    }
    // Named groups without elements are still groups (selecting nothing).
    for g in &msh.groups {
        groups.entry(g.name.clone()).or_default();
    }
    Ok(ImportedMesh {
        path: shown.to_string(),
        format: msh.format.clone(),
        nodes,
        quads,
        triangles,
        lines,
        beam_orientations,
        groups,
        warnings,
    })
}

fn material(design: &Design, file: &str, path: &str, name: &str) -> Result<(), Error> {
    if design.materials.contains_key(name) {
        Ok(())
    } else {
        let known: Vec<&str> = design.materials.keys().map(String::as_str).collect();
        Err(Error::invalid(
            file,
            path,
            format!("no material named {name:?} (defined: {known:?})"),
        ))
    }
}

fn bounds(p: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for x in p {
        lo = lo.inf(x);
        hi = hi.sup(x);
    }
    if p.is_empty() {
        (Vector3::zeros(), Vector3::zeros())
    } else {
        (lo, hi)
    }
}

/// Merges nodes within `tol`: distinct positions, the new index of each node, and the
/// (duplicate, kept) pairs in file order.
#[allow(clippy::type_complexity)]
fn merge_nodes(
    p: &[Vector3<f64>],
    tol: f64,
) -> (Vec<Vector3<f64>>, Vec<usize>, Vec<(usize, usize)>) {
    let cell = tol * 4.0;
    let key = |x: &Vector3<f64>| {
        [
            (x.x / cell).floor() as i64,
            (x.y / cell).floor() as i64,
            (x.z / cell).floor() as i64,
        ]
    };
    // Looked up only, never iterated: the output order is the file's.
    let mut cells: std::collections::HashMap<[i64; 3], Vec<usize>> =
        std::collections::HashMap::new();
    let mut kept: Vec<Vector3<f64>> = Vec::new();
    let mut first_of: Vec<usize> = Vec::new();
    let mut map = Vec::with_capacity(p.len());
    let mut duplicates = Vec::new();
    for (i, x) in p.iter().enumerate() {
        let k = key(x);
        let mut found = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = cells.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        for &n in list {
                            let closer = match found {
                                None => true,
                                Some(f) => n < f,
                            };
                            if (kept[n] - x).norm() <= tol && closer {
                                found = Some(n);
                            }
                        }
                    }
                }
            }
        }
        match found {
            Some(n) => {
                duplicates.push((i, first_of[n]));
                map.push(n);
            }
            None => {
                let n = kept.len();
                kept.push(*x);
                first_of.push(i);
                cells.entry(k).or_default().push(n);
                map.push(n);
            }
        }
    }
    (kept, map, duplicates)
}

/// Degenerate, self-crossing or non-convex quadrangles are errors; returns the warping.
fn check_quad(nodes: &[Vector3<f64>], q: [usize; 4], tol: f64) -> Result<f64, String> {
    let x = q.map(|i| nodes[i]);
    for a in 0..4 {
        for b in (a + 1)..4 {
            if (x[a] - x[b]).norm() <= tol {
                return Err(format!(
                    "the quadrangle is degenerate: its nodes {} and {} coincide",
                    a + 1,
                    b + 1
                ));
            }
        }
    }
    let normal = (x[2] - x[0]).cross(&(x[3] - x[1]));
    let mean = (0..4).map(|k| (x[(k + 1) % 4] - x[k]).norm()).sum::<f64>() / 4.0;
    if normal.norm() <= 1e-12 * mean * mean {
        return Err(
            "the quadrangle is inverted (its node order crosses itself) or has no area (collinear nodes)"
                .into(),
        );
    }
    let n = normal.normalize();
    for k in 0..4 {
        let turn = (x[k] - x[(k + 3) % 4])
            .cross(&(x[(k + 1) % 4] - x[k]))
            .dot(&n);
        if turn <= 1e-9 * mean * mean {
            return Err(format!(
                "the quadrangle is inverted or not convex at its node {} (its node order crosses itself or folds back)",
                k + 1
            ));
        }
    }
    let c = x.iter().sum::<Vector3<f64>>() / 4.0;
    Ok(x.iter().map(|p| (p - c).dot(&n).abs()).fold(0.0, f64::max) / mean)
}

fn check_triangle(nodes: &[Vector3<f64>], t: [usize; 3], tol: f64) -> Result<(), String> {
    let x = t.map(|i| nodes[i]);
    let mean = ((x[1] - x[0]).norm() + (x[2] - x[1]).norm() + (x[0] - x[2]).norm()) / 3.0;
    if mean <= tol || (x[1] - x[0]).cross(&(x[2] - x[0])).norm() <= 1e-9 * mean * mean {
        return Err("the triangle is degenerate: its nodes coincide or are collinear".into());
    }
    Ok(())
}

/// Orientation flips and non-manifold edges of the shells, and disconnected pieces.
fn topology_warnings(
    quads: &[Vec<Imported<4>>],
    triangles: &[Vec<Imported<3>>],
    lines: &[Vec<Imported<2>>],
    n_nodes: usize,
    shown: &str,
    warnings: &mut Vec<String>,
) {
    // Directed edge → elements using it in that direction.
    let mut edges: BTreeMap<(usize, usize), Vec<(bool, u64)>> = BTreeMap::new();
    let shells = quads
        .iter()
        .flatten()
        .map(|e| (&e.nodes[..], e.tag))
        .chain(triangles.iter().flatten().map(|e| (&e.nodes[..], e.tag)));
    for (nodes, tag) in shells.clone() {
        let n = nodes.len();
        for k in 0..n {
            let (a, b) = (nodes[k], nodes[(k + 1) % n]);
            edges
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push((a < b, tag));
        }
    }
    let mut flipped = None;
    let mut nonmanifold = None;
    for (edge, users) in &edges {
        if users.len() > 2 && nonmanifold.is_none() {
            nonmanifold = Some((*edge, users.len()));
        }
        if users.len() == 2 && users[0].0 == users[1].0 && flipped.is_none() {
            flipped = Some((users[0].1, users[1].1));
        }
    }
    if let Some((a, b)) = flipped {
        warnings.push(format!(
            "{shown}: shell elements {a} and {b} share an edge but face opposite ways (their normals flip across it): pressures act on opposite sides; reorient the surfaces in Gmsh (ReorientMesh or Reverse Surface)"
        ));
    }
    if let Some((_, n)) = nonmanifold {
        warnings.push(format!(
            "{shown}: an edge is shared by {n} shell elements (a non-manifold junction)"
        ));
    }
    // Connected pieces over shells and beams.
    let mut parent: Vec<usize> = (0..n_nodes).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut used = vec![false; n_nodes];
    let mut join = |ns: &[usize], parent: &mut Vec<usize>| {
        for &n in ns {
            used[n] = true;
        }
        for w in ns.windows(2) {
            let (a, b) = (find(parent, w[0]), find(parent, w[1]));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    };
    for (nodes, _) in shells {
        join(nodes, &mut parent);
    }
    for e in lines.iter().flatten() {
        join(&e.nodes, &mut parent);
    }
    let mut roots: Vec<usize> = (0..n_nodes)
        .filter(|&i| used[i])
        .map(|i| find(&mut parent, i))
        .collect();
    roots.sort_unstable();
    roots.dedup();
    if roots.len() > 1 {
        warnings.push(format!(
            "{shown}: the imported elements form {} disconnected pieces (they may still be joined through the design's own features)",
            roots.len()
        ));
    }
}
