//! What a shape figure draws besides the elements: the model's symbols (springs, rigid links,
//! point masses) and each view's axis triad and length scale bar, and the figure's colour bar.

use super::*;

impl ModeShapeFigure<'_> {
    /// Springs (zigzag between two points; a coil at a rotational or grounded spring), rigid
    /// links (dotted) and point masses (filled discs), on the deformed positions `def`.
    pub(super) fn draw_symbols<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        def: &[(f64, f64)],
        px: f64,
        shown: &dyn Fn(&[usize]) -> bool,
    ) -> DrawResult<DB> {
        let ink = RGBColor(20, 20, 20);
        let line = ShapeStyle::from(&ink).stroke_width((1.4 * px).round().max(1.0) as u32);
        for link in &self.symbols.rigid_links {
            if !shown(link) {
                continue;
            }
            let (a, b) = (def[link[0]], def[link[1]]);
            let length = (b.0 - a.0).hypot(b.1 - a.1);
            let dots = (length / (5.0 * px)).floor().max(1.0) as usize;
            for i in 0..=dots {
                let t = i as f64 / dots as f64;
                let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                area.draw(&Circle::new(ipt(p.0, p.1), (1.3 * px) as i32, ink.filled()))?;
            }
        }
        for &(a, b, rotational) in &self.symbols.springs {
            let ids: Vec<usize> = std::iter::once(a).chain(b).collect();
            if !shown(&ids) {
                continue;
            }
            let pa = def[a];
            let pb = b.map(|b| def[b]);
            let apart = pb.is_some_and(|q| (q.0 - pa.0).hypot(q.1 - pa.1) > 12.0 * px);
            match pb {
                Some(q) if apart && !rotational => {
                    let (dx, dy) = (q.0 - pa.0, q.1 - pa.1);
                    let length = dx.hypot(dy);
                    let (nx, ny) = (-dy / length, dx / length);
                    let teeth = 8;
                    let amp = 5.0 * px;
                    let mut pts = vec![ipt(pa.0, pa.1)];
                    for i in 1..teeth {
                        let t = 0.15 + 0.7 * i as f64 / teeth as f64;
                        let side = if i % 2 == 0 { -amp } else { amp };
                        pts.push(ipt(pa.0 + t * dx + side * nx, pa.1 + t * dy + side * ny));
                    }
                    pts.push(ipt(q.0, q.1));
                    area.draw(&PathElement::new(pts, line))?;
                }
                _ => {
                    // A coil: a spiral of 1¾ turns around the node.
                    let pts: Vec<(i32, i32)> = (0..=42)
                        .map(|i| {
                            let t = i as f64 / 42.0;
                            let angle = t * 3.5 * std::f64::consts::PI;
                            let r = (3.0 + 6.0 * t) * px;
                            ipt(pa.0 + r * angle.cos(), pa.1 - r * angle.sin())
                        })
                        .collect();
                    area.draw(&PathElement::new(pts, line))?;
                }
            }
        }
        for &m in &self.symbols.point_masses {
            if !shown(&[m]) {
                continue;
            }
            let p = ipt(def[m].0, def[m].1);
            area.draw(&Circle::new(p, (5.5 * px) as i32, WHITE.filled()))?;
            area.draw(&Circle::new(p, (4.5 * px) as i32, ink.filled()))?;
        }
        Ok(())
    }

    /// Axis triad in the lower-left corner: x red, y green, z blue; an axis along the line of
    /// sight is a circle with a dot (toward the viewer) or a cross (away).
    pub(super) fn draw_triad<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        view: &View,
        px: f64,
        h: f64,
    ) -> DrawResult<DB> {
        let origin = (34.0 * px, h - 34.0 * px);
        let len = 24.0 * px;
        let axes = [
            ("x", Vector3::x(), RGBColor(200, 40, 40)),
            ("y", Vector3::y(), RGBColor(30, 150, 40)),
            ("z", Vector3::z(), RGBColor(40, 70, 210)),
        ];
        let width = (1.6 * px).round() as u32;
        for (name, e, colour) in axes {
            let (r, u) = view.project(&e);
            let style = ShapeStyle::from(&colour).stroke_width(width);
            let label = font(12.0 * px)
                .color(&colour)
                .pos(Pos::new(HPos::Center, VPos::Center));
            if r.hypot(u) < 0.2 {
                let c = ipt(origin.0, origin.1);
                let rad = 5.0 * px;
                area.draw(&Circle::new(c, rad as i32, style))?;
                if e.dot(&view.toward_viewer) > 0.0 {
                    area.draw(&Circle::new(c, (1.6 * px) as i32, colour.filled()))?;
                } else {
                    let d = rad * 0.7;
                    for (sx, sy) in [(1.0, 1.0), (1.0, -1.0)] {
                        area.draw(&PathElement::new(
                            vec![
                                ipt(origin.0 - d * sx, origin.1 - d * sy),
                                ipt(origin.0 + d * sx, origin.1 + d * sy),
                            ],
                            style,
                        ))?;
                    }
                }
                area.draw(&Text::new(
                    name,
                    ipt(origin.0 - 11.0 * px, origin.1 + 10.0 * px),
                    label,
                ))?;
                continue;
            }
            let tip = (origin.0 + len * r, origin.1 - len * u);
            area.draw(&PathElement::new(
                vec![ipt(origin.0, origin.1), ipt(tip.0, tip.1)],
                style,
            ))?;
            // Arrow head.
            let (dx, dy) = ((tip.0 - origin.0) / len, (tip.1 - origin.1) / len);
            let norm = dx.hypot(dy);
            let (dx, dy) = (dx / norm, dy / norm);
            let head = 6.0 * px;
            for sign in [1.0, -1.0] {
                let (hx, hy) = (
                    tip.0 - head * (dx * 0.87 - sign * dy * 0.5),
                    tip.1 - head * (dy * 0.87 + sign * dx * 0.5),
                );
                area.draw(&PathElement::new(
                    vec![ipt(tip.0, tip.1), ipt(hx, hy)],
                    style,
                ))?;
            }
            area.draw(&Text::new(
                name,
                ipt(tip.0 + 8.0 * px * dx, tip.1 + 8.0 * px * dy),
                label,
            ))?;
        }
        Ok(())
    }

    pub(super) fn draw_colour_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        px: f64,
    ) -> DrawResult<DB> {
        let (_, h) = area.dim_in_pixel();
        let h = h as f64;
        let (x0, x1) = (14.0 * px, 36.0 * px);
        let (y0, y1) = (40.0 * px, h - 40.0 * px);
        area.draw(&Text::new(
            "|u| / max |u|",
            ipt(4.0 * px, 14.0 * px),
            font(13.0 * px),
        ))?;
        let steps = 128;
        for i in 0..steps {
            let t0 = i as f64 / steps as f64;
            let t1 = (i + 1) as f64 / steps as f64;
            let ya = y1 - t1 * (y1 - y0);
            let yb = y1 - t0 * (y1 - y0);
            area.draw(&Rectangle::new(
                [ipt(x0, ya), ipt(x1, yb + 1.0)],
                turbo(0.5 * (t0 + t1)).filled(),
            ))?;
        }
        area.draw(&Rectangle::new(
            [ipt(x0, y0), ipt(x1, y1)],
            ShapeStyle::from(&TEXT).stroke_width(px.round() as u32),
        ))?;
        for i in 0..=4 {
            let t = i as f64 / 4.0;
            let y = y1 - t * (y1 - y0);
            area.draw(&PathElement::new(
                vec![ipt(x1, y), ipt(x1 + 5.0 * px, y)],
                ShapeStyle::from(&TEXT).stroke_width(px.round() as u32),
            ))?;
            area.draw(&Text::new(
                tick_label(t),
                ipt(x1 + 8.0 * px, y),
                font(13.0 * px).pos(Pos::new(HPos::Left, VPos::Center)),
            ))?;
        }
        Ok(())
    }
}

/// A length scale in the lower-right corner of a view drawn at `k` pixels per metre: a bar of
/// a round length (1, 2 or 5 × 10ⁿ m) near a fifth of the view's width, labelled in mm (m from
/// 1 m up).
pub(super) fn draw_scale_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    k: f64,
    px: f64,
    w: f64,
    h: f64,
) -> DrawResult<DB> {
    if !(k.is_finite() && k > 0.0) {
        return Ok(());
    }
    let target = 0.2 * w / k;
    let decade = 10f64.powf(target.log10().floor());
    let length = [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|l| *l <= target)
        .unwrap_or(decade);
    let bar = length * k;
    let (x1, y) = (w - 20.0 * px, h - 18.0 * px);
    let x0 = x1 - bar;
    let style = ShapeStyle::from(&TEXT).stroke_width((2.0 * px).round() as u32);
    area.draw(&PathElement::new(vec![ipt(x0, y), ipt(x1, y)], style))?;
    for x in [x0, x1] {
        area.draw(&PathElement::new(
            vec![ipt(x, y - 5.0 * px), ipt(x, y + 5.0 * px)],
            style,
        ))?;
    }
    let label = if length >= 1.0 {
        format!("{} m", significant(length, 1))
    } else {
        format!("{} mm", significant(1e3 * length, 1))
    };
    area.draw(&Text::new(
        label,
        ipt(0.5 * (x0 + x1), y - 8.0 * px),
        font(13.0 * px).pos(Pos::new(HPos::Center, VPos::Bottom)),
    ))
}
