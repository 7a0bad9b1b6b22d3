//! Mode-shape and deformed-shape figures: parallel projections of the mesh (top, front,
//! right, isometric or the linkage detail), coloured by |u|, with the model's springs, rigid
//! links and point masses drawn and a length scale bar in every view. This module builds the
//! figure (projection, drawing scale, detail view) and draws the elements; the symbols, the
//! axis triad, the scale bar and the colour bar are drawn by `shape/annotations.rs`.

use super::*;

mod annotations;

use annotations::draw_scale_bar;

/// A parallel projection: screen right and up unit vectors and the unit vector toward the
/// viewer (larger depth = nearer).
#[derive(Debug, Clone, Copy)]
pub(super) struct View {
    name: &'static str,
    right: Vector3<f64>,
    up: Vector3<f64>,
    toward_viewer: Vector3<f64>,
}

impl View {
    fn top() -> Self {
        Self {
            name: "Top view (x–y)",
            right: Vector3::x(),
            up: Vector3::y(),
            toward_viewer: Vector3::z(),
        }
    }
    fn front() -> Self {
        Self {
            name: "Front view (x–z)",
            right: Vector3::x(),
            up: Vector3::z(),
            toward_viewer: -Vector3::y(),
        }
    }
    fn right_side() -> Self {
        Self {
            name: "Right view (y–z)",
            right: Vector3::y(),
            up: Vector3::z(),
            toward_viewer: Vector3::x(),
        }
    }
    /// Isometric from (+x, −y, +z), consistent with the front and right views.
    fn isometric() -> Self {
        let toward = Vector3::new(1.0, -1.0, 1.0).normalize();
        let right = (-toward).cross(&Vector3::z()).normalize();
        let up = right.cross(&(-toward));
        Self {
            name: "Isometric view",
            right,
            up,
            toward_viewer: toward,
        }
    }
    fn project(&self, p: &Vector3<f64>) -> (f64, f64) {
        (p.dot(&self.right), p.dot(&self.up))
    }
}

pub(super) struct ModeShapeFigure<'a> {
    title: &'a str,
    pub(super) subtitle: String,
    undeformed: Vec<Vector3<f64>>,
    deformed: Vec<Vector3<f64>>,
    /// |u| / max |u| per node.
    level: Vec<f64>,
    beams: Vec<[usize; 2]>,
    /// Shell elements as node quadruples; a triangle `[a, b, c]` is the collapsed
    /// quadrilateral `[a, b, c, c]` (its bilinear facets then fill the triangle, and the
    /// zero-length edge `c–c` is skipped wherever edges are used).
    shells: Vec<[usize; 4]>,
    /// Free edges of the shell patches, for the undeformed outline.
    shell_boundary: Vec<[usize; 2]>,
    pub(super) max_node: Option<usize>,
    /// Bounding-box diagonal of the undeformed mesh (1 if it is a point), m.
    pub(super) size: f64,
    /// Springs, rigid links and point masses.
    symbols: MeshSymbols,
    /// The zoomed detail view, if any.
    detail: Option<DetailView>,
}

/// A view zoomed on a set of nodes, with the deformation exaggerated for that set's size.
struct DetailView {
    name: String,
    /// Deformed positions with the detail's own exaggeration.
    deformed: Vec<Vector3<f64>>,
    /// Nodes inside the zoomed box (elements with a node outside are not drawn).
    inside: Vec<bool>,
    /// The box's undeformed and deformed detail nodes, to fit the view on.
    fit: Vec<Vector3<f64>>,
}

impl<'a> ModeShapeFigure<'a> {
    pub(super) fn new(
        mesh: &Mesh,
        shape: &[f64],
        title: &'a str,
        symbols: &MeshSymbols,
    ) -> Result<Self, String> {
        Self::new_at(mesh, shape, title, symbols, None)
    }

    /// [`Self::new`] with the drawing scale set by `amplitude` (the largest |u| that is drawn at
    /// [`DEFORMATION_FRACTION`] of the model size) instead of the shape's own largest
    /// translation: the real and imaginary parts of a complex mode at one scale.
    pub(super) fn new_at(
        mesh: &Mesh,
        shape: &[f64],
        title: &'a str,
        symbols: &MeshSymbols,
        amplitude: Option<f64>,
    ) -> Result<Self, String> {
        let n = mesh.nodes.len();
        if shape.len() != DOFS_PER_NODE * n {
            return Err(format!(
                "the mode shape has {} values, expected {} ({} per node for {n} nodes)",
                shape.len(),
                DOFS_PER_NODE * n,
                DOFS_PER_NODE
            ));
        }
        if shape.iter().any(|v| !v.is_finite()) {
            return Err("the mode shape has non-finite values".into());
        }
        if mesh.nodes.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
            return Err("the mesh has non-finite node coordinates".into());
        }
        let in_range = |ids: &[usize]| ids.iter().all(|&i| i < n);
        if !mesh.beams.iter().all(|b| in_range(&b.nodes))
            || !mesh.shell_elements().all(|(_, nodes)| in_range(nodes))
        {
            return Err("an element refers to a node outside the mesh".into());
        }
        let translation =
            |i: usize| Vector3::from_column_slice(&shape[i * DOFS_PER_NODE..i * DOFS_PER_NODE + 3]);
        let magnitude: Vec<f64> = (0..n).map(|i| translation(i).norm()).collect();
        let (max_node, max_u) = magnitude
            .iter()
            .enumerate()
            .fold(
                (None, 0.0),
                |best, (i, &m)| {
                    if m > best.1 {
                        (Some(i), m)
                    } else {
                        best
                    }
                },
            );
        let max_u = amplitude.filter(|a| *a > 0.0).unwrap_or(max_u);
        let (lo, hi) = bounding_box(&mesh.nodes);
        let diagonal = (hi - lo).norm();
        let size = if diagonal > 0.0 { diagonal } else { 1.0 };
        let scale = if max_u > 0.0 {
            DEFORMATION_FRACTION * size / max_u
        } else {
            0.0
        };
        let deformed = (0..n)
            .map(|i| mesh.nodes[i] + scale * translation(i))
            .collect();
        let level = magnitude
            .iter()
            .map(|&m| if max_u > 0.0 { m / max_u } else { 0.0 })
            .collect();
        // A mass-normalised shape has no physical amplitude, so no scale factor is quoted.
        let subtitle = match max_node {
            Some(m) if max_u > 0.0 => format!(
                "Shape drawn with its largest translation at {:.0} % of the model size · grey: undeformed · ○: largest |u| (node {m}) · ●: point mass · zigzag / coil: spring · dotted: rigid link",
                100.0 * DEFORMATION_FRACTION
            ),
            _ => "The shape has no nodal translation (rotations only) · grey: undeformed".into(),
        };
        let shells: Vec<[usize; 4]> = mesh
            .shells
            .iter()
            .map(|s| s.nodes)
            .chain(mesh.triangles.iter().map(|t| {
                let [a, b, c] = t.nodes;
                [a, b, c, c]
            }))
            .collect();
        let detail = symbols.detail.as_ref().and_then(|(name, nodes)| {
            let nodes: Vec<usize> = nodes.iter().copied().filter(|&i| i < n).collect();
            let pts: Vec<Vector3<f64>> = nodes.iter().map(|&i| mesh.nodes[i]).collect();
            let (lo, hi) = bounding_box(&pts);
            let dsize = (hi - lo).norm();
            if nodes.is_empty() || dsize <= 0.0 || dsize > 0.5 * size {
                return None;
            }
            let dmax = nodes.iter().map(|&i| magnitude[i]).fold(0.0, f64::max);
            let dscale = if dmax > 0.0 {
                DEFORMATION_FRACTION * dsize / dmax
            } else {
                0.0
            };
            let deformed: Vec<Vector3<f64>> = (0..n)
                .map(|i| mesh.nodes[i] + dscale * translation(i))
                .collect();
            let margin = Vector3::repeat(0.25 * dsize);
            let (blo, bhi) = (lo - margin, hi + margin);
            let inside = mesh
                .nodes
                .iter()
                .map(|p| (0..3).all(|k| p[k] >= blo[k] && p[k] <= bhi[k]))
                .collect();
            let fit = nodes
                .iter()
                .flat_map(|&i| [mesh.nodes[i], deformed[i]])
                .collect();
            Some(DetailView {
                name: format!(
                    "{name}, right view (y–z), deformation drawn at {:.0} % of its size",
                    100.0 * DEFORMATION_FRACTION
                ),
                deformed,
                inside,
                fit,
            })
        });
        Ok(Self {
            title,
            subtitle,
            undeformed: mesh.nodes.clone(),
            deformed,
            level,
            beams: mesh.beams.iter().map(|b| b.nodes).collect(),
            shell_boundary: free_edges(&shells),
            shells,
            max_node,
            size,
            symbols: symbols.clone(),
            detail,
        })
    }

    /// Draws one view into `area` (its own pixel frame).
    fn draw_view<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        view: &View,
        px: f64,
        detail: Option<&DetailView>,
    ) -> DrawResult<DB> {
        let (w, h) = area.dim_in_pixel();
        let (w, h) = (w as f64, h as f64);
        area.draw(&Rectangle::new(
            [(0, 0), (w as i32 - 1, h as i32 - 1)],
            ShapeStyle::from(&RGBColor(200, 200, 200)).stroke_width(px.round() as u32),
        ))?;
        area.draw(&Text::new(
            detail.map(|d| d.name.as_str()).unwrap_or(view.name),
            ipt(10.0 * px, 8.0 * px),
            font(15.0 * px),
        ))?;
        let deformed = detail.map(|d| &d.deformed).unwrap_or(&self.deformed);
        let shown = |ids: &[usize]| detail.map_or(true, |d| ids.iter().all(|&i| d.inside[i]));

        // Fit both shapes with equal axis scales, leaving room for the label and the triad.
        let all: Vec<&Vector3<f64>> = match detail {
            Some(d) => d.fit.iter().collect(),
            None => self.undeformed.iter().chain(&self.deformed).collect(),
        };
        let (mut r0, mut r1, mut u0, mut u1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in all {
            let (r, u) = view.project(p);
            r0 = r0.min(r);
            r1 = r1.max(r);
            u0 = u0.min(u);
            u1 = u1.max(u);
        }
        if r0 > r1 {
            return Ok(());
        }
        let (left, right, top, bottom) = (70.0 * px, 24.0 * px, 36.0 * px, 24.0 * px);
        let (aw, ah) = ((w - left - right).max(1.0), (h - top - bottom).max(1.0));
        let (dr, du) = (r1 - r0, u1 - u0);
        let k = match (dr > 0.0, du > 0.0) {
            (true, true) => (aw / dr).min(ah / du),
            (true, false) => aw / dr,
            (false, true) => ah / du,
            (false, false) => 1.0,
        };
        let (cr, cu) = (0.5 * (r0 + r1), 0.5 * (u0 + u1));
        let (cx, cy) = (left + 0.5 * aw, top + 0.5 * ah);
        let screen = |p: &Vector3<f64>| {
            let (r, u) = view.project(p);
            (cx + k * (r - cr), cy - k * (u - cu))
        };
        let und: Vec<(f64, f64)> = self.undeformed.iter().map(screen).collect();
        let def: Vec<(f64, f64)> = deformed.iter().map(screen).collect();

        // Undeformed outline: beams and the free edges of the shell patches.
        let grey = ShapeStyle::from(&RGBColor(165, 165, 165)).stroke_width((1.5 * px) as u32);
        for e in self.beams.iter().chain(&self.shell_boundary) {
            if !shown(e) {
                continue;
            }
            let (a, b) = (und[e[0]], und[e[1]]);
            area.draw(&PathElement::new(vec![ipt(a.0, a.1), ipt(b.0, b.1)], grey))?;
        }

        // Deformed elements, far to near.
        enum Item {
            Beam([usize; 2]),
            Shell([usize; 4]),
        }
        let depth = |ids: &[usize]| {
            ids.iter()
                .map(|&i| deformed[i].dot(&view.toward_viewer))
                .sum::<f64>()
                / ids.len() as f64
        };
        // A beam lying on a shell edge ties in depth with it: nudge beams toward the viewer so
        // they stay visible.
        let nudge = 1e-3 * self.size;
        let mut items: Vec<(f64, Item)> = self
            .beams
            .iter()
            .filter(|b| shown(&b[..]))
            .map(|b| (depth(b) + nudge, Item::Beam(*b)))
            .chain(
                self.shells
                    .iter()
                    .filter(|s| shown(&s[..]))
                    .map(|s| (depth(s), Item::Shell(*s))),
            )
            .collect();
        items.sort_by(|a, b| a.0.total_cmp(&b.0));

        // Sub-facets per shell edge: smooth colour on coarse meshes, bounded file size on fine.
        let sub = if self.shells.is_empty() {
            1
        } else {
            ((600.0 / self.shells.len() as f64).sqrt().floor() as usize).clamp(1, 4)
        };
        let mean_edge = mean_shell_edge(&self.shells, &def);
        let outline = mean_edge > 6.0 * px;
        let outline_style = ShapeStyle::from(&RGBColor(25, 25, 25).mix(0.55))
            .stroke_width(px.round().max(1.0) as u32);
        let beam_width = (3.5 * px).round() as u32;

        for (_, item) in &items {
            match item {
                Item::Beam([a, b]) => {
                    // Four coloured pieces per element, so the colour varies along the beam.
                    let pieces = 4;
                    for j in 0..pieces {
                        let (s0, s1) = (j as f64 / pieces as f64, (j + 1) as f64 / pieces as f64);
                        let lerp = |s: f64| {
                            (
                                def[*a].0 + s * (def[*b].0 - def[*a].0),
                                def[*a].1 + s * (def[*b].1 - def[*a].1),
                            )
                        };
                        let (p, q) = (lerp(s0), lerp(s1));
                        let sm = 0.5 * (s0 + s1);
                        let level = self.level[*a] + sm * (self.level[*b] - self.level[*a]);
                        area.draw(&PathElement::new(
                            vec![ipt(p.0, p.1), ipt(q.0, q.1)],
                            ShapeStyle::from(&turbo(level)).stroke_width(beam_width),
                        ))?;
                    }
                }
                Item::Shell(ids) => {
                    let c = ids.map(|i| def[i]);
                    let l = ids.map(|i| self.level[i]);
                    let area2 = polygon_area(&c);
                    let perimeter: f64 = (0..4)
                        .map(|j| {
                            let (p, q) = (c[j], c[(j + 1) % 4]);
                            (q.0 - p.0).hypot(q.1 - p.1)
                        })
                        .sum();
                    // Seen edge-on (e.g. a plate in its own plane's side view): no area to
                    // fill, so the edges carry the colour.
                    let edge_on = area2 < 0.04 * perimeter * perimeter / 16.0;
                    if edge_on {
                        for j in 0..4 {
                            let (p, q) = (c[j], c[(j + 1) % 4]);
                            let level = 0.5 * (l[j] + l[(j + 1) % 4]);
                            area.draw(&PathElement::new(
                                vec![ipt(p.0, p.1), ipt(q.0, q.1)],
                                ShapeStyle::from(&turbo(level)).stroke_width(beam_width),
                            ))?;
                        }
                        continue;
                    }
                    let bilinear = |s: f64, t: f64| {
                        let wts = [(1.0 - s) * (1.0 - t), s * (1.0 - t), s * t, (1.0 - s) * t];
                        let mut x = 0.0;
                        let mut y = 0.0;
                        let mut v = 0.0;
                        for j in 0..4 {
                            x += wts[j] * c[j].0;
                            y += wts[j] * c[j].1;
                            v += wts[j] * l[j];
                        }
                        (x, y, v)
                    };
                    for a in 0..sub {
                        for b in 0..sub {
                            let (s0, s1) = (a as f64 / sub as f64, (a + 1) as f64 / sub as f64);
                            let (t0, t1) = (b as f64 / sub as f64, (b + 1) as f64 / sub as f64);
                            let corners = [(s0, t0), (s1, t0), (s1, t1), (s0, t1)];
                            let facet = corners.map(|(s, t)| {
                                let (x, y, _) = bilinear(s, t);
                                (x, y)
                            });
                            let (_, _, v) = bilinear(0.5 * (s0 + s1), 0.5 * (t0 + t1));
                            // Grown by half a pixel on every side, so neighbouring facets
                            // overlap and the rasteriser leaves no hairline seam between them.
                            let pts: Vec<(i32, i32)> = grown(&facet, SEAM_OVERLAP * px)
                                .into_iter()
                                .map(|(x, y)| ipt(x, y))
                                .collect();
                            area.draw(&Polygon::new(pts, turbo(v).filled()))?;
                        }
                    }
                    if outline {
                        let mut ring: Vec<(i32, i32)> = c.iter().map(|p| ipt(p.0, p.1)).collect();
                        ring.push(ring[0]);
                        area.draw(&PathElement::new(ring, outline_style))?;
                    }
                }
            }
        }

        self.draw_symbols(area, &def, px, &shown)?;
        draw_scale_bar(area, k, px, w, h)?;

        // The node of largest translation.
        if let Some(m) = self.max_node.filter(|&m| shown(&[m])) {
            let p = def[m];
            area.draw(&Circle::new(
                ipt(p.0, p.1),
                (5.0 * px) as i32,
                ShapeStyle::from(&BLACK).stroke_width((1.5 * px) as u32),
            ))?;
        }

        self.draw_triad(area, view, px, h)
    }
}

impl Figure for ModeShapeFigure<'_> {
    fn size(&self) -> (u32, u32) {
        MODE_SHAPE_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, px: f64) -> DrawResult<DB> {
        let (w, h) = self.size();
        let (w, h) = (w as f64 * px, h as f64 * px);
        root.draw(&Text::new(
            self.title,
            ipt(w / 2.0, 14.0 * px),
            font(24.0 * px).pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
        root.draw(&Text::new(
            self.subtitle.as_str(),
            ipt(w / 2.0, 48.0 * px),
            font(14.0 * px)
                .color(&RGBColor(90, 90, 90))
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
        let (top, margin, bar) = (76.0 * px, 12.0 * px, 110.0 * px);
        let gap = 10.0 * px;
        let pw = ((w - 2.0 * margin - bar - gap) / 2.0).floor();
        let ph = ((h - top - margin - gap) / 2.0).floor();
        // Third-angle arrangement: top above front, right beside front; isometric top right.
        // An actuator's linkage, ten times smaller than its wing, takes the isometric view's
        // place, zoomed in its own plane (y–z).
        let second = match &self.detail {
            Some(_) => View::right_side(),
            None => View::isometric(),
        };
        let layout = [
            (View::top(), 0.0, 0.0, false),
            (second, 1.0, 0.0, self.detail.is_some()),
            (View::front(), 0.0, 1.0, false),
            (View::right_side(), 1.0, 1.0, false),
        ];
        for (view, col, row, zoomed) in layout {
            let x = margin + col * (pw + gap);
            let y = top + row * (ph + gap);
            let area = root.clone().shrink(ipt(x, y), (pw as u32, ph as u32));
            let detail = if zoomed { self.detail.as_ref() } else { None };
            self.draw_view(&area, &view, px, detail)?;
        }
        let bar_area = root.clone().shrink(
            ipt(margin + 2.0 * pw + gap + 8.0 * px, top),
            ((bar - 8.0 * px) as u32, (2.0 * ph + gap) as u32),
        );
        self.draw_colour_bar(&bar_area, px)
    }
}

fn bounding_box(points: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    if points.is_empty() {
        return (Vector3::zeros(), Vector3::zeros());
    }
    let mut lo = points[0];
    let mut hi = points[0];
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

/// Edges used by exactly one shell, in a deterministic order (collapsed edges of triangles
/// skipped).
pub(super) fn free_edges(shells: &[[usize; 4]]) -> Vec<[usize; 2]> {
    let mut count = std::collections::BTreeMap::<[usize; 2], usize>::new();
    for s in shells {
        for j in 0..4 {
            let (a, b) = (s[j], s[(j + 1) % 4]);
            if a == b {
                continue;
            }
            *count.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    count
        .into_iter()
        .filter(|&(_, c)| c == 1)
        .map(|(e, _)| e)
        .collect()
}

/// Twice the signed area's magnitude / 2: the area of the projected quadrilateral.
/// How far each shell facet is grown beyond its edges (pixels at the drawing's scale): half a
/// pixel, so two neighbours overlap by one and no background shows through the seam.
const SEAM_OVERLAP: f64 = 0.5;

/// The polygon `c` with every edge moved outward by `by` (vertices on the mitre of their two
/// edges, the mitre capped at `2 by` for sharp corners); repeated corners (a triangle's
/// collapsed edge) are dropped first. A polygon without area is returned as it is.
fn grown(c: &[(f64, f64)], by: f64) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = Vec::with_capacity(c.len());
    for &q in c {
        if p.last() != Some(&q) {
            p.push(q);
        }
    }
    while p.len() > 1 && p.first() == p.last() {
        p.pop();
    }
    let n = p.len();
    let signed: f64 = (0..n)
        .map(|j| {
            let (a, b) = (p[j], p[(j + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum();
    if n < 3 || signed == 0.0 || !signed.is_finite() {
        return p;
    }
    // Outward unit normal of edge j (p[j] → p[j+1]) for either orientation.
    let side = signed.signum();
    let normal = |j: usize| {
        let (a, b) = (p[j], p[(j + 1) % n]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = dx.hypot(dy);
        (side * dy / len, -side * dx / len)
    };
    (0..n)
        .map(|j| {
            let (n1, n2) = (normal((j + n - 1) % n), normal(j));
            let (sx, sy) = (n1.0 + n2.0, n1.1 + n2.1);
            let scale = by / (1.0 + n1.0 * n2.0 + n1.1 * n2.1).max(0.5);
            (p[j].0 + scale * sx, p[j].1 + scale * sy)
        })
        .collect()
}

fn polygon_area(c: &[(f64, f64); 4]) -> f64 {
    let mut s = 0.0;
    for j in 0..4 {
        let (p, q) = (c[j], c[(j + 1) % 4]);
        s += p.0 * q.1 - q.0 * p.1;
    }
    0.5 * s.abs()
}

fn mean_shell_edge(shells: &[[usize; 4]], screen: &[(f64, f64)]) -> f64 {
    if shells.is_empty() {
        return 0.0;
    }
    let mut sum = 0.0;
    let mut edges = 0usize;
    for s in shells {
        for j in 0..4 {
            if s[j] == s[(j + 1) % 4] {
                continue;
            }
            let (p, q) = (screen[s[j]], screen[s[(j + 1) % 4]]);
            sum += (q.0 - p.0).hypot(q.1 - p.1);
            edges += 1;
        }
    }
    sum / edges.max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::grown;

    /// A unit square grown by 0.5 on each side is the square −0.5…1.5, whichever way it turns.
    #[test]
    fn grown_square_moves_every_edge_outward() {
        let ccw = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
        let mut cw = ccw;
        cw.reverse();
        for square in [ccw, cw] {
            for ((x, y), (x0, y0)) in grown(&square, 0.5).into_iter().zip(square) {
                assert!((x - (2.0 * x0 - 0.5)).abs() < 1e-12, "x {x} from {x0}");
                assert!((y - (2.0 * y0 - 0.5)).abs() < 1e-12, "y {y} from {y0}");
            }
        }
    }

    /// A triangle stored as a quad with a repeated corner grows as the triangle: an
    /// equilateral one (60° corners, just inside the mitre cap) grown by `by` has every grown
    /// corner at distance `by` outside both of its edges' lines.
    #[test]
    fn grown_collapsed_quad_is_a_grown_triangle() {
        let h = 3f64.sqrt();
        let quad = [(0.0, 0.0), (2.0, 0.0), (1.0, h), (1.0, h)];
        let g = grown(&quad, 0.25);
        assert_eq!(g.len(), 3);
        let corners = [quad[0], quad[1], quad[2]];
        // Signed distance outside the edge a → b of the counter-clockwise triangle.
        let outside = |p: (f64, f64), a: (f64, f64), b: (f64, f64)| {
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            (dy * (p.0 - a.0) - dx * (p.1 - a.1)) / dx.hypot(dy)
        };
        for j in 0..3 {
            let before = (corners[(j + 2) % 3], corners[j]);
            let after = (corners[j], corners[(j + 1) % 3]);
            for (a, b) in [before, after] {
                let d = outside(g[j], a, b);
                assert!((d - 0.25).abs() < 1e-12, "corner {j}: {d}");
            }
        }
        // A degenerate polygon is returned without change.
        assert_eq!(grown(&[(1.0, 1.0), (1.0, 1.0)], 0.5), vec![(1.0, 1.0)]);
    }
}
