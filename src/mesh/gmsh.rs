//! Reader for Gmsh MSH files: format 4.1 (ASCII and binary) and 2.2 (ASCII).
//!
//! The reader returns what the import needs and nothing more: node coordinates with their tags,
//! elements with their Gmsh type, their nodes and the physical groups they belong to, and the
//! physical groups with their dimension and name (`$PhysicalNames`). Everything else in the file
//! (`$PartitionedEntities`, `$NodeData`, `$Periodic`, parametric coordinates, …) is skipped.
//! Reference: the Gmsh reference manual, section "MSH file format" (version 4.1, and the legacy
//! version 2.2 it documents alongside).
//!
//! Why hand-written rather than the `mshio` crate: mshio 0.4 discards node tags when they are
//! dense, so a file whose node blocks list the tags out of order is silently renumbered; it does
//! not read `$PhysicalNames`, which is how a design names its groups; it reaches `unimplemented!`
//! on unusual integer sizes in the header, and preallocates vectors from counts in the file, so a
//! corrupt or hostile count aborts the process. This reader checks every count against the bytes
//! left before it allocates, so any input gives either a mesh or an error naming the file and
//! the line (ASCII) or byte offset (binary) — the fuzz target `msh_import` holds it to that.
//!
//! Binary files must be little-endian with 8-byte `size_t` (what Gmsh writes on every common
//! platform); 4-byte `size_t` is accepted too.

use std::collections::BTreeMap;

use crate::error::Error;

/// Gmsh element type of a 1-node point.
pub const POINT: i32 = 15;
/// Gmsh element type of a 2-node line.
pub const LINE2: i32 = 1;
/// Gmsh element type of a 3-node triangle.
pub const TRIANGLE3: i32 = 2;
/// Gmsh element type of a 4-node quadrangle.
pub const QUAD4: i32 = 3;

/// Number of nodes and name of a Gmsh element type, `None` for a type this reader does not know.
pub fn element_type(kind: i32) -> Option<(usize, &'static str)> {
    Some(match kind {
        1 => (2, "2-node line"),
        2 => (3, "3-node triangle"),
        3 => (4, "4-node quadrangle"),
        4 => (4, "4-node tetrahedron"),
        5 => (8, "8-node hexahedron"),
        6 => (6, "6-node prism"),
        7 => (5, "5-node pyramid"),
        8 => (3, "3-node second-order line"),
        9 => (6, "6-node second-order triangle"),
        10 => (9, "9-node second-order quadrangle"),
        11 => (10, "10-node second-order tetrahedron"),
        12 => (27, "27-node second-order hexahedron"),
        13 => (18, "18-node second-order prism"),
        14 => (14, "14-node second-order pyramid"),
        15 => (1, "1-node point"),
        16 => (8, "8-node second-order quadrangle"),
        17 => (20, "20-node second-order hexahedron"),
        18 => (15, "15-node second-order prism"),
        19 => (13, "13-node second-order pyramid"),
        20 => (9, "9-node third-order incomplete triangle"),
        21 => (10, "10-node third-order triangle"),
        22 => (12, "12-node fourth-order incomplete triangle"),
        23 => (15, "15-node fourth-order triangle"),
        24 => (15, "15-node fifth-order incomplete triangle"),
        25 => (21, "21-node fifth-order triangle"),
        26 => (4, "4-node third-order line"),
        27 => (5, "5-node fourth-order line"),
        28 => (6, "6-node fifth-order line"),
        29 => (20, "20-node third-order tetrahedron"),
        30 => (35, "35-node fourth-order tetrahedron"),
        31 => (56, "56-node fifth-order tetrahedron"),
        _ => return None,
    })
}

/// A physical group of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicalGroup {
    /// Dimension: 0 points, 1 curves, 2 surfaces, 3 volumes.
    pub dim: i32,
    /// Gmsh's physical tag.
    pub tag: i32,
    /// The name from `$PhysicalNames`, or the tag as text when the group has no name.
    pub name: String,
}

/// One element of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct MshElement {
    /// Gmsh's element tag.
    pub tag: u64,
    /// Gmsh element type ([`element_type`]).
    pub kind: i32,
    /// Indices into [`MshMesh::nodes`].
    pub nodes: Vec<usize>,
    /// Indices into [`MshMesh::groups`] of the physical groups holding the element, ascending.
    pub groups: Vec<usize>,
}

/// The content of an MSH file that the import uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MshMesh {
    /// Format read, e.g. `"4.1 binary"`.
    pub format: String,
    /// Node coordinates, in file units.
    pub nodes: Vec<[f64; 3]>,
    /// Gmsh's tag of each node.
    pub node_tags: Vec<u64>,
    /// Elements in file order.
    pub elements: Vec<MshElement>,
    /// Physical groups, ordered by (dimension, tag).
    pub groups: Vec<PhysicalGroup>,
}

/// Parses MSH bytes. `file` names the source in errors.
pub fn parse(bytes: &[u8], file: &str) -> Result<MshMesh, Error> {
    let mut r = Reader {
        bytes,
        pos: 0,
        file,
        binary: false,
        size_t: 8,
    };
    r.skip_blank();
    if r.peek_line() != Some("$MeshFormat") {
        return Err(r.err("the file does not start with $MeshFormat: not a Gmsh MSH file"));
    }
    r.next_line();
    let header = r
        .next_line()
        .ok_or_else(|| r.err("$MeshFormat has no version line"))?;
    let fields: Vec<&str> = header.split_whitespace().collect();
    if fields.len() != 3 {
        return Err(r.err(format!(
            "the $MeshFormat line must hold version, file type and data size, found {header:?}"
        )));
    }
    let version = fields[0];
    r.binary = match fields[1] {
        "0" => false,
        "1" => true,
        other => {
            return Err(r.err(format!(
                "file type must be 0 (ASCII) or 1 (binary), found {other:?}"
            )))
        }
    };
    r.size_t = match fields[2] {
        "8" => 8,
        "4" => 4,
        other => {
            return Err(r.err(format!(
                "data size (size_t) must be 8 or 4 bytes, found {other:?}"
            )))
        }
    };
    let v2 = match version {
        "4.1" => false,
        "2.2" | "2.1" | "2" | "2.0" => true,
        other => {
            return Err(r.err(format!(
                "MSH format version {other} is not supported: save the mesh as version 4.1 (Gmsh: File > Export, or `-format msh41`) or 2.2 ASCII"
            )))
        }
    };
    if v2 && r.binary {
        return Err(r.err(
            "binary MSH 2.2 is not supported: save the mesh as MSH 4.1 (ASCII or binary) or 2.2 ASCII",
        ));
    }
    if r.binary {
        let one = r.i32()?;
        if one != 1 {
            return Err(r.err(
                "the binary endianness marker is not 1 in little-endian: only little-endian binary files are supported",
            ));
        }
        r.skip_newline();
    }
    r.skip_blank();
    if r.next_line() != Some("$EndMeshFormat") {
        return Err(r.err("expected $EndMeshFormat"));
    }
    let mut mesh = MshMesh {
        format: format!("{version} {}", if r.binary { "binary" } else { "ASCII" }),
        ..MshMesh::default()
    };
    let mut names: BTreeMap<(i32, i32), String> = BTreeMap::new();
    // (dim, entity tag) → physical tags (4.1).
    let mut entity_groups: BTreeMap<(i32, i32), Vec<i32>> = BTreeMap::new();
    // Per element, its (dim, physical tags) before groups are indexed.
    let mut element_physicals: Vec<(i32, Vec<i32>)> = Vec::new();
    let mut raw_elements: Vec<(u64, i32, Vec<u64>)> = Vec::new();
    let mut seen_nodes = false;
    let mut seen_elements = false;
    loop {
        r.skip_blank();
        let Some(line) = r.next_line() else { break };
        match line {
            "$PhysicalNames" => read_physical_names(&mut r, &mut names)?,
            "$Entities" if !v2 => read_entities(&mut r, &mut entity_groups)?,
            "$Nodes" => {
                if seen_nodes {
                    return Err(r.err("a second $Nodes section"));
                }
                seen_nodes = true;
                if v2 {
                    read_nodes_v2(&mut r, &mut mesh)?
                } else {
                    read_nodes_v4(&mut r, &mut mesh)?
                }
            }
            "$Elements" => {
                if seen_elements {
                    return Err(r.err("a second $Elements section"));
                }
                seen_elements = true;
                if v2 {
                    read_elements_v2(&mut r, &mut raw_elements, &mut element_physicals)?
                } else {
                    read_elements_v4(
                        &mut r,
                        &entity_groups,
                        &mut raw_elements,
                        &mut element_physicals,
                    )?
                }
            }
            section if section.starts_with('$') && !section.starts_with("$End") => {
                skip_section(&mut r, &section[1..])?;
            }
            other => {
                return Err(r.err(format!(
                    "expected a section start such as $Nodes, found {:?}",
                    truncate(other)
                )))
            }
        }
    }
    if !seen_nodes {
        return Err(r.err("the file has no $Nodes section"));
    }
    if !seen_elements {
        return Err(r.err("the file has no $Elements section"));
    }

    // Groups: every (dim, tag) named or used by an element.
    let mut keys: BTreeMap<(i32, i32), usize> = BTreeMap::new();
    for key in names.keys() {
        keys.insert(*key, 0);
    }
    for (dim, tags) in &element_physicals {
        for &t in tags {
            keys.insert((*dim, t), 0);
        }
    }
    for (i, (key, slot)) in keys.iter_mut().enumerate() {
        *slot = i;
        mesh.groups.push(PhysicalGroup {
            dim: key.0,
            tag: key.1,
            name: names.get(key).cloned().unwrap_or_else(|| key.1.to_string()),
        });
    }

    // Node tags → indices.
    let mut node_index: std::collections::HashMap<u64, usize> =
        std::collections::HashMap::with_capacity(mesh.node_tags.len());
    for (i, &t) in mesh.node_tags.iter().enumerate() {
        if node_index.insert(t, i).is_some() {
            return Err(Error::invalid(
                file,
                "$Nodes",
                format!("node tag {t} is defined twice"),
            ));
        }
    }
    let mut element_tags = std::collections::HashSet::with_capacity(raw_elements.len());
    for ((tag, kind, nodes), (dim, physicals)) in raw_elements.into_iter().zip(element_physicals) {
        if !element_tags.insert(tag) {
            return Err(Error::invalid(
                file,
                format!("$Elements: element {tag}"),
                "the element tag is used twice",
            ));
        }
        let mut idx = Vec::with_capacity(nodes.len());
        for n in nodes {
            match node_index.get(&n) {
                Some(&i) => idx.push(i),
                None => {
                    return Err(Error::invalid(
                        file,
                        format!("$Elements: element {tag}"),
                        format!("refers to node {n}, which $Nodes does not define"),
                    ))
                }
            }
        }
        let mut groups: Vec<usize> = physicals.iter().map(|&t| keys[&(dim, t)]).collect();
        groups.sort_unstable();
        groups.dedup();
        mesh.elements.push(MshElement {
            tag,
            kind,
            nodes: idx,
            groups,
        });
    }
    Ok(mesh)
}

fn truncate(s: &str) -> String {
    s.chars().take(40).collect()
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    file: &'a str,
    binary: bool,
    size_t: usize,
}

impl<'a> Reader<'a> {
    fn line_number(&self) -> usize {
        1 + self.bytes[..self.pos.min(self.bytes.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
    }

    fn err(&self, message: impl Into<String>) -> Error {
        let at = if self.binary {
            format!("byte {} (line {})", self.pos, self.line_number())
        } else {
            format!("line {}", self.line_number())
        };
        Error::invalid(self.file, at, message)
    }

    fn remaining(&self) -> usize {
        self.bytes.len().saturating_sub(self.pos)
    }

    /// Skips whitespace (including blank lines).
    fn skip_blank(&mut self) {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn skip_newline(&mut self) {
        if self.bytes.get(self.pos) == Some(&b'\r') {
            self.pos += 1;
        }
        if self.bytes.get(self.pos) == Some(&b'\n') {
            self.pos += 1;
        }
    }

    fn line_end(&self) -> usize {
        self.bytes[self.pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(self.bytes.len(), |k| self.pos + k)
    }

    /// The current line without consuming it, trimmed; `None` at the end or if not UTF-8.
    fn peek_line(&self) -> Option<&'a str> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let end = self.line_end();
        std::str::from_utf8(&self.bytes[self.pos..end])
            .ok()
            .map(str::trim)
    }

    /// The current line, trimmed, consumed; `None` at the end of the file. A line that is not
    /// UTF-8 comes back as a marker that no section matches.
    fn next_line(&mut self) -> Option<&'a str> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let end = self.line_end();
        let text = std::str::from_utf8(&self.bytes[self.pos..end])
            .map(str::trim)
            .unwrap_or("(not text)");
        self.pos = (end + 1).min(self.bytes.len());
        Some(text)
    }

    /// The next whitespace-separated ASCII token.
    fn token(&mut self, what: &str) -> Result<&'a str, Error> {
        self.skip_blank();
        let start = self.pos;
        while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(self.err(format!("the file ends where {what} was expected")));
        }
        std::str::from_utf8(&self.bytes[start..self.pos])
            .map_err(|_| self.err(format!("{what} is not text")))
    }

    fn ascii<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, Error> {
        let t = self.token(what)?;
        t.parse::<T>()
            .map_err(|_| self.err(format!("{what}: cannot read {:?} as a number", truncate(t))))
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], Error> {
        if self.remaining() < n {
            return Err(self.err(format!("the file ends inside {what}")));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn i32(&mut self) -> Result<i32, Error> {
        let b = self.take(4, "a binary integer")?;
        Ok(i32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn int(&mut self, what: &str) -> Result<i32, Error> {
        if self.binary {
            self.i32()
        } else {
            self.ascii(what)
        }
    }

    fn size(&mut self, what: &str) -> Result<u64, Error> {
        if self.binary {
            let b = self.take(self.size_t, what)?;
            Ok(if self.size_t == 8 {
                u64::from_le_bytes(b.try_into().expect("8 bytes"))
            } else {
                u32::from_le_bytes(b.try_into().expect("4 bytes")) as u64
            })
        } else {
            self.ascii(what)
        }
    }

    fn float(&mut self, what: &str) -> Result<f64, Error> {
        if self.binary {
            let b = self.take(8, what)?;
            Ok(f64::from_le_bytes(b.try_into().expect("8 bytes")))
        } else {
            self.ascii(what)
        }
    }

    /// A count read from the file that must fit in what is left, each item being at least
    /// `tokens` numbers (2 bytes each in ASCII, a digit and a separator; 4 in binary): refuses
    /// counts that could not be real before anything is allocated.
    fn count(&mut self, what: &str, tokens: usize) -> Result<usize, Error> {
        let n = self.size(what)?;
        let per = if self.binary { 4 } else { 2 };
        let limit = self.remaining() / (tokens.max(1) * per);
        if n > limit as u64 {
            return Err(self.err(format!(
                "{what} is {n}, more than the rest of the file can hold"
            )));
        }
        Ok(n as usize)
    }

    fn end_section(&mut self, name: &str) -> Result<(), Error> {
        self.skip_blank();
        let end = format!("$End{name}");
        match self.next_line() {
            Some(l) if l == end => Ok(()),
            Some(l) => Err(self.err(format!(
                "expected {end}, found {:?} (a count in the section does not match its content)",
                truncate(l)
            ))),
            None => Err(self.err(format!("the file ends before {end}"))),
        }
    }
}

fn skip_section(r: &mut Reader<'_>, name: &str) -> Result<(), Error> {
    let end = format!("$End{name}");
    let needle = end.as_bytes();
    let rest = &r.bytes[r.pos..];
    match rest.windows(needle.len()).position(|w| w == needle) {
        Some(k) => {
            r.pos += k;
            r.next_line();
            Ok(())
        }
        None => Err(r.err(format!("section ${name} has no {end}"))),
    }
}

fn read_physical_names(
    r: &mut Reader<'_>,
    names: &mut BTreeMap<(i32, i32), String>,
) -> Result<(), Error> {
    // Always ASCII, also in binary files.
    let binary = std::mem::replace(&mut r.binary, false);
    let n: usize = r.ascii("the number of physical names")?;
    if n > r.remaining() / 6 {
        return Err(r.err(format!(
            "the number of physical names is {n}, more than the rest of the file can hold"
        )));
    }
    for _ in 0..n {
        let dim: i32 = r.ascii("a physical group's dimension")?;
        let tag: i32 = r.ascii("a physical group's tag")?;
        r.skip_blank();
        let line = r
            .next_line()
            .ok_or_else(|| r.err("the file ends inside $PhysicalNames"))?;
        let name = line
            .strip_prefix('"')
            .and_then(|s| s.strip_suffix('"'))
            .ok_or_else(|| {
                r.err(format!(
                    "a physical name must be quoted, found {:?}",
                    truncate(line)
                ))
            })?;
        if !(0..=3).contains(&dim) {
            return Err(r.err(format!(
                "physical group {name:?} has dimension {dim}, not 0 to 3"
            )));
        }
        if names.insert((dim, tag), name.to_string()).is_some() {
            return Err(r.err(format!(
                "physical group {tag} of dimension {dim} is named twice"
            )));
        }
    }
    r.binary = binary;
    r.end_section("PhysicalNames")
}

fn read_entities(
    r: &mut Reader<'_>,
    entity_groups: &mut BTreeMap<(i32, i32), Vec<i32>>,
) -> Result<(), Error> {
    let mut counts = [0usize; 4];
    for c in counts.iter_mut() {
        *c = r.count("the number of entities", 5)?;
    }
    for (dim, &count) in counts.iter().enumerate() {
        for _ in 0..count {
            let tag = r.int("an entity tag")?;
            let coordinates = if dim == 0 { 3 } else { 6 };
            for _ in 0..coordinates {
                r.float("an entity's bounding box")?;
            }
            let n = r.count("the number of physical tags", 1)?;
            let mut tags = Vec::with_capacity(n);
            for _ in 0..n {
                tags.push(r.int("a physical tag")?);
            }
            if dim > 0 {
                let b = r.count("the number of bounding entities", 1)?;
                for _ in 0..b {
                    r.int("a bounding entity tag")?;
                }
            }
            if !tags.is_empty() {
                entity_groups.insert((dim as i32, tag), tags);
            }
        }
    }
    r.end_section("Entities")
}

fn read_nodes_v4(r: &mut Reader<'_>, mesh: &mut MshMesh) -> Result<(), Error> {
    let blocks = r.count("the number of node blocks", 4)?;
    let total = r.count("the number of nodes", 4)?;
    r.size("the minimum node tag")?;
    r.size("the maximum node tag")?;
    mesh.nodes.reserve(total);
    mesh.node_tags.reserve(total);
    for _ in 0..blocks {
        let dim = r.int("a node block's entity dimension")?;
        r.int("a node block's entity tag")?;
        let parametric = r.int("a node block's parametric flag")?;
        if !(0..=3).contains(&dim) || !(0..=1).contains(&parametric) {
            return Err(r.err(format!(
                "a node block has entity dimension {dim} and parametric flag {parametric}; expected 0–3 and 0 or 1"
            )));
        }
        let n = r.count("the number of nodes in a block", 4)?;
        for _ in 0..n {
            let t = r.size("a node tag")?;
            mesh.node_tags.push(t);
        }
        let extra = if parametric == 1 { dim as usize } else { 0 };
        for _ in 0..n {
            let x = r.float("a node coordinate")?;
            let y = r.float("a node coordinate")?;
            let z = r.float("a node coordinate")?;
            for _ in 0..extra {
                r.float("a parametric coordinate")?;
            }
            if !(x.is_finite() && y.is_finite() && z.is_finite()) {
                let tag = mesh.node_tags[mesh.nodes.len()];
                return Err(Error::invalid(
                    r.file,
                    format!("$Nodes: node {tag}"),
                    format!("coordinates must be finite, found [{x}, {y}, {z}]"),
                ));
            }
            mesh.nodes.push([x, y, z]);
        }
    }
    if r.binary {
        r.skip_newline();
    }
    if mesh.nodes.len() != total {
        return Err(r.err(format!(
            "$Nodes announces {total} nodes but its blocks hold {}",
            mesh.nodes.len()
        )));
    }
    r.end_section("Nodes")
}

fn read_elements_v4(
    r: &mut Reader<'_>,
    entity_groups: &BTreeMap<(i32, i32), Vec<i32>>,
    raw: &mut Vec<(u64, i32, Vec<u64>)>,
    physicals: &mut Vec<(i32, Vec<i32>)>,
) -> Result<(), Error> {
    let blocks = r.count("the number of element blocks", 4)?;
    let total = r.count("the number of elements", 2)?;
    r.size("the minimum element tag")?;
    r.size("the maximum element tag")?;
    raw.reserve(total);
    for _ in 0..blocks {
        let dim = r.int("an element block's entity dimension")?;
        let entity = r.int("an element block's entity tag")?;
        let kind = r.int("an element block's element type")?;
        let Some((nn, _)) = element_type(kind) else {
            return Err(r.err(format!("unknown Gmsh element type {kind}")));
        };
        let n = r.count("the number of elements in a block", nn + 1)?;
        let tags = entity_groups
            .get(&(dim, entity))
            .cloned()
            .unwrap_or_default();
        for _ in 0..n {
            let tag = r.size("an element tag")?;
            let mut nodes = Vec::with_capacity(nn);
            for _ in 0..nn {
                nodes.push(r.size("an element's node tag")?);
            }
            raw.push((tag, kind, nodes));
            physicals.push((dim, tags.clone()));
        }
    }
    if r.binary {
        r.skip_newline();
    }
    if raw.len() != total {
        return Err(r.err(format!(
            "$Elements announces {total} elements but its blocks hold {}",
            raw.len()
        )));
    }
    r.end_section("Elements")
}

fn read_nodes_v2(r: &mut Reader<'_>, mesh: &mut MshMesh) -> Result<(), Error> {
    let n = r.count("the number of nodes", 4)?;
    mesh.nodes.reserve(n);
    mesh.node_tags.reserve(n);
    for _ in 0..n {
        let tag: u64 = r.ascii("a node tag")?;
        let x: f64 = r.ascii("a node coordinate")?;
        let y: f64 = r.ascii("a node coordinate")?;
        let z: f64 = r.ascii("a node coordinate")?;
        if !(x.is_finite() && y.is_finite() && z.is_finite()) {
            return Err(Error::invalid(
                r.file,
                format!("$Nodes: node {tag}"),
                format!("coordinates must be finite, found [{x}, {y}, {z}]"),
            ));
        }
        mesh.node_tags.push(tag);
        mesh.nodes.push([x, y, z]);
    }
    r.end_section("Nodes")
}

/// Dimension of a Gmsh element type's reference shape.
fn element_dim(kind: i32) -> i32 {
    match kind {
        15 => 0,
        1 | 8 | 26..=28 => 1,
        2 | 3 | 9 | 10 | 16 | 20..=25 => 2,
        _ => 3,
    }
}

fn read_elements_v2(
    r: &mut Reader<'_>,
    raw: &mut Vec<(u64, i32, Vec<u64>)>,
    physicals: &mut Vec<(i32, Vec<i32>)>,
) -> Result<(), Error> {
    let n = r.count("the number of elements", 3)?;
    raw.reserve(n);
    for _ in 0..n {
        let tag: u64 = r.ascii("an element tag")?;
        let kind: i32 = r.ascii("an element type")?;
        let Some((nn, _)) = element_type(kind) else {
            return Err(r.err(format!("element {tag}: unknown Gmsh element type {kind}")));
        };
        let ntags: usize = r.ascii("the number of element tags")?;
        if ntags > 64 {
            return Err(r.err(format!(
                "element {tag} has {ntags} tags; at most 64 are read"
            )));
        }
        let mut tags = Vec::with_capacity(ntags);
        for _ in 0..ntags {
            tags.push(r.ascii::<i32>("an element tag")?);
        }
        let mut nodes = Vec::with_capacity(nn);
        for _ in 0..nn {
            nodes.push(r.ascii::<u64>("an element's node tag")?);
        }
        // The first tag is the physical group (0: none).
        let phys: Vec<i32> = tags
            .first()
            .copied()
            .filter(|&t| t != 0)
            .into_iter()
            .collect();
        raw.push((tag, kind, nodes));
        physicals.push((element_dim(kind), phys));
    }
    r.end_section("Elements")
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE_41: &str = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n2\n1 7 \"edge\"\n2 9 \"plate\"\n$EndPhysicalNames\n$Entities\n0 1 1 0\n3 0 0 0 1 0 0 1 7 2 1 -2\n5 0 0 0 1 1 0 1 9 1 3\n$EndEntities\n$Nodes\n2 4 1 4\n1 3 0 2\n3\n1\n0 0 0\n1 0 0\n2 5 0 2\n4\n2\n1 1 0\n0 1 0\n$EndNodes\n$Elements\n2 2 1 2\n1 3 1 1\n1 3 1\n2 5 3 1\n2 3 1 4 2\n$EndElements\n";

    #[test]
    fn reads_out_of_order_node_tags_and_names() {
        let m = parse(SQUARE_41.as_bytes(), "square.msh").unwrap();
        assert_eq!(m.format, "4.1 ASCII");
        assert_eq!(m.node_tags, vec![3, 1, 4, 2]);
        assert_eq!(m.groups.len(), 2);
        assert_eq!(m.groups[0].name, "edge");
        let quad = &m.elements[1];
        assert_eq!(quad.kind, QUAD4);
        // Tags 3 1 4 2 are at indices 0 1 2 3.
        assert_eq!(quad.nodes, vec![0, 1, 2, 3]);
        assert_eq!(m.groups[quad.groups[0]].name, "plate");
    }

    #[test]
    fn errors_name_the_file() {
        for text in [
            "",
            "$MeshFormat\n3.0 0 8\n",
            "$MeshFormat\n4.1 0 3\n$EndMeshFormat\n",
        ] {
            let e = parse(text.as_bytes(), "bad.msh").unwrap_err().to_string();
            assert!(e.starts_with("bad.msh: "), "{e}");
        }
    }
}
