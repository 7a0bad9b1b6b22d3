//! Figures of the modal results: mode shapes, line charts, scatter charts and heat maps, each
//! written as both SVG and PNG.
//!
//! Mode shapes are drawn as engineers read drawings: a third-angle arrangement of top, front and
//! right views plus an isometric view, the undeformed outline in grey and the deformed mesh
//! coloured by the nodal translation magnitude |u| / max |u| (the shapes are mass-normalised, so
//! only relative amplitudes mean anything). The deformation is exaggerated so the largest
//! translation is drawn at [`DEFORMATION_FRACTION`] of the model's bounding-box diagonal. Shells
//! are filled quadrilaterals drawn far to near (painter's algorithm on the element centroid
//! depth: exact for the convex, non-intersecting patches of a plate or a wing, approximate for
//! interpenetrating geometry); beams are thick coloured lines.
//!
//! Colour maps: Turbo (A. Mikhailov, Google AI blog, 2019, polynomial fit) for magnitudes,
//! ColorBrewer "Blues" (C. Brewer, colorbrewer2.org) for heat maps. Text uses DejaVu Sans,
//! shipped in `assets/` and registered with plotters from bytes, so no system font lookup is
//! needed. PNGs are rendered at twice their size and box-filtered down (plotters' bitmap
//! rasteriser does not anti-alias lines). Every file is written to a temporary name in its
//! directory and renamed into place.

use std::fmt::Display;
use std::fs;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use nalgebra::Vector3;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;
use rayon::prelude::*;

use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mesh::{Mesh, MeshSymbols};
use crate::modal::{ModalAnalysis, ModeKind};
use crate::report::markdown::significant;
use crate::report::write_atomic;

mod chart;
mod shape;

use chart::{HeatmapFigure, LineFigure, ScatterFigure};
use shape::ModeShapeFigure;

/// Font family name under which the shipped DejaVu Sans is registered (and which SVG viewers
/// resolve to their own sans-serif font).
pub const FONT_FAMILY: &str = "sans-serif";

/// Largest drawn translation of a mode shape, as a fraction of the bounding-box diagonal.
pub const DEFORMATION_FRACTION: f64 = 0.12;

/// Pixel size of a mode-shape figure (PNG; the SVG's user units).
pub const MODE_SHAPE_SIZE: (u32, u32) = (1400, 1040);
/// Pixel size of a line chart.
pub const LINE_CHART_SIZE: (u32, u32) = (1000, 640);
/// Pixel size of a scatter chart.
pub const SCATTER_CHART_SIZE: (u32, u32) = (1000, 720);

/// DejaVu Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`).
static DEJAVU_SANS: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

/// PNG supersampling factor.
const SUPERSAMPLE: u32 = 2;

/// Tableau 10, the matplotlib default cycle: distinct and readable in print.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

const TEXT: RGBColor = RGBColor(30, 30, 30);
const GRID: RGBColor = RGBColor(225, 225, 225);
const REFERENCE_LINE: RGBColor = RGBColor(110, 110, 110);

/// A named curve or point set, in data units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend entry; empty for none.
    pub label: String,
    /// (x, y) samples; non-finite samples are skipped (a line breaks there).
    pub points: Vec<(f64, f64)>,
}

/// A line chart with optional dashed reference lines (limits, harmonics, markers).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LineChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Horizontal dashed lines at y = value, labelled; always inside the plotted range.
    pub horizontal_lines: Vec<(f64, String)>,
    /// Vertical dashed lines at x = value, labelled; always inside the plotted range.
    pub vertical_lines: Vec<(f64, String)>,
}

/// A labelled special point of a scatter chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Highlight {
    pub label: String,
    pub point: (f64, f64),
}

/// A scatter chart (e.g. a Pareto front) with highlighted, labelled points.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScatterChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub highlights: Vec<Highlight>,
}

// ---------------------------------------------------------------------------------------------
// Public entry points
// ---------------------------------------------------------------------------------------------

/// Writes `dir/<stem>.svg` and `dir/<stem>.png`: the mode `shape` (6 DOFs per node, the
/// layout of [`ModalAnalysis::shapes`]) on `mesh`, in top, front, right and isometric views.
pub fn mode_shape_figure(
    dir: &Path,
    stem: &str,
    mesh: &Mesh,
    shape: &[f64],
    title: &str,
) -> Result<(), Error> {
    mode_shape_figure_with(dir, stem, mesh, shape, title, &MeshSymbols::default())
}

/// [`mode_shape_figure`] with the design's springs, rigid links and point masses drawn, and, when
/// `symbols` names a detail (an actuator's linkage), the isometric view replaced by a right view
/// zoomed on it.
pub fn mode_shape_figure_with(
    dir: &Path,
    stem: &str,
    mesh: &Mesh,
    shape: &[f64],
    title: &str,
    symbols: &MeshSymbols,
) -> Result<(), Error> {
    let figure = ModeShapeFigure::new(mesh, shape, title, symbols)
        .map_err(|m| plot_error(&dir.join(format!("{stem}.png")), m))?;
    save(dir, stem, &figure)
}

/// Writes `dir/<stem>.svg` and `.png`: a static displacement field (6 DOFs per node, m and
/// rad) on `mesh`, drawn magnified so that its largest translation spans
/// [`DEFORMATION_FRACTION`] of the model size; the magnification is stated in the figure.
pub fn deformed_shape_figure(
    dir: &Path,
    stem: &str,
    mesh: &Mesh,
    displacement: &[f64],
    title: &str,
    symbols: &MeshSymbols,
) -> Result<(), Error> {
    let mut figure = ModeShapeFigure::new(mesh, displacement, title, symbols)
        .map_err(|m| plot_error(&dir.join(format!("{stem}.png")), m))?;
    let max_u = displacement
        .chunks_exact(DOFS_PER_NODE)
        .map(|u| (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt())
        .fold(0.0, f64::max);
    figure.subtitle = match figure.max_node {
        Some(m) if max_u > 0.0 => format!(
            "Deformation × {} (largest |u| = {} m at node {m}, ○) · grey: undeformed",
            significant(DEFORMATION_FRACTION * figure.size / max_u, 3),
            significant(max_u, 4)
        ),
        _ => "No translation · grey: undeformed".into(),
    };
    save(dir, stem, &figure)
}

/// Writes the figures of the first `n` modes that deform the structure (rigid-body modes have
/// no shape worth drawing) as `mode_<i>.svg/png` and returns (caption, PNG file name) pairs for
/// [`crate::report::markdown::modal_markdown`].
pub fn write_modal_figures(
    dir: &Path,
    analysis: &ModalAnalysis,
    n: usize,
) -> Result<Vec<(String, String)>, Error> {
    let pairs: Vec<_> = analysis
        .result
        .modes
        .iter()
        .zip(&analysis.shapes)
        .filter(|(m, _)| m.kind != ModeKind::Rigid)
        .take(n)
        .collect();
    // Figures of a large mesh take a while each, and they are independent.
    pairs
        .into_par_iter()
        .map(|(mode, shape)| {
            let title = mode_title(mode);
            let stem = format!("mode_{}", mode.mode);
            mode_shape_figure_with(dir, &stem, &analysis.mesh, shape, &title, &analysis.symbols)?;
            Ok((title, format!("{stem}.png")))
        })
        .collect()
}

/// "Mode 2 — f = 12.346 Hz, ζ = 2.00 %" (ζ = 0 reads "0 (undamped)"), or the rigid-body
/// wording.
pub fn mode_title(mode: &crate::modal::Mode) -> String {
    match mode.kind {
        ModeKind::Rigid => format!("Mode {} — rigid-body / mechanism mode (f = 0)", mode.mode),
        ModeKind::Elastic | ModeKind::Mechanism | ModeKind::Overdamped => {
            let zeta = match mode.damping_ratio {
                Some(0.0) => "0 (undamped)".to_string(),
                Some(z) => format!("{} %", significant(100.0 * z, 3)),
                None => "–".into(),
            };
            let what = if mode.kind == ModeKind::Mechanism {
                " (mechanism)"
            } else {
                ""
            };
            format!(
                "Mode {}{what} — f = {} Hz, ζ = {zeta}",
                mode.mode,
                significant(mode.frequency_hz, 5)
            )
        }
    }
}

/// Writes `dir/<stem>.svg` and `.png`: a line chart.
pub fn line_chart(dir: &Path, stem: &str, chart: &LineChart) -> Result<(), Error> {
    save(dir, stem, &LineFigure(chart))
}

/// Writes `dir/<stem>.svg` and `.png`: a scatter chart with labelled highlights.
pub fn scatter_chart(dir: &Path, stem: &str, chart: &ScatterChart) -> Result<(), Error> {
    save(dir, stem, &ScatterFigure(chart))
}

/// Writes `dir/<stem>.svg` and `.png`: `matrix[row][col]` as coloured cells with the values
/// printed (e.g. a MAC matrix). The colour scale spans [0, 1] when all values lie there, the
/// data range otherwise; non-finite cells are grey.
pub fn heatmap(
    dir: &Path,
    stem: &str,
    matrix: &[Vec<f64>],
    row_labels: &[String],
    col_labels: &[String],
    title: &str,
) -> Result<(), Error> {
    let png = dir.join(format!("{stem}.png"));
    ensure_font(&png)?;
    let figure = HeatmapFigure::new(matrix, row_labels, col_labels, title)
        .map_err(|m| plot_error(&png, m))?;
    save(dir, stem, &figure)
}

// ---------------------------------------------------------------------------------------------
// Rendering: one drawing routine, two backends
// ---------------------------------------------------------------------------------------------

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Something drawable at any pixel scale `px` (1 for SVG, [`SUPERSAMPLE`] for the PNG pass).
trait Figure: Sync {
    /// Size at scale 1, pixels.
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, px: f64) -> DrawResult<DB>;
}

fn plot_error(path: &Path, message: impl Display) -> Error {
    Error::Write {
        path: path.display().to_string(),
        source: std::io::Error::other(message.to_string()),
    }
}

/// Registers DejaVu Sans once per process.
fn ensure_font(path: &Path) -> Result<(), Error> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(plot_error(path, "the bundled DejaVu Sans font is invalid"))
    }
}

/// A unique temporary name next to `target`, matching the `*.tmp-*` ignore pattern.
fn temporary_path(dir: &Path, file_name: &str, extension: &str) -> std::path::PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    dir.join(format!(
        ".{file_name}.tmp-{}-{n}.{extension}",
        std::process::id()
    ))
}

fn save<F: Figure>(dir: &Path, stem: &str, figure: &F) -> Result<(), Error> {
    let svg_path = dir.join(format!("{stem}.svg"));
    let png_path = dir.join(format!("{stem}.png"));
    if stem.is_empty() || stem.contains(['/', '\\']) || stem.starts_with('.') {
        return Err(plot_error(
            &png_path,
            format!("invalid figure name {stem:?}: expected a plain file stem"),
        ));
    }
    ensure_font(&png_path)?;
    fs::create_dir_all(dir).map_err(|source| Error::Write {
        path: dir.display().to_string(),
        source,
    })?;

    // The vector and the raster pass are independent: drawn side by side.
    let (svg_written, png_written) = rayon::join(
        || write_svg(&svg_path, figure),
        || write_png(dir, stem, &png_path, figure),
    );
    svg_written?;
    png_written
}

fn write_svg<F: Figure>(svg_path: &Path, figure: &F) -> Result<(), Error> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, figure.size()).into_drawing_area();
        let drawn = root
            .fill(&WHITE)
            .and_then(|_| figure.draw(&root, 1.0))
            .and_then(|_| root.present());
        drawn.map_err(|e| plot_error(svg_path, e))?;
    }
    write_atomic(svg_path, svg.as_bytes())
}

/// Drawn at [`SUPERSAMPLE`] times the size and box-filtered down, for anti-aliased edges.
fn write_png<F: Figure>(dir: &Path, stem: &str, png_path: &Path, figure: &F) -> Result<(), Error> {
    let (w, h) = figure.size();
    let (sw, sh) = (w * SUPERSAMPLE, h * SUPERSAMPLE);
    let mut big = vec![255u8; sw as usize * sh as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut big, (sw, sh)).into_drawing_area();
        let drawn = figure
            .draw(&root, SUPERSAMPLE as f64)
            .and_then(|_| root.present());
        drawn.map_err(|e| plot_error(png_path, e))?;
    }
    let small = downsample(&big, sw as usize, sh as usize, SUPERSAMPLE as usize);
    let file_name = format!("{stem}.png");
    let tmp = temporary_path(dir, &file_name, "png");
    let written = (|| -> Result<(), String> {
        let mut backend = BitMapBackend::new(&tmp, (w, h));
        backend
            .blit_bitmap((0, 0), (w, h), &small)
            .map_err(|e| e.to_string())?;
        backend.present().map_err(|e| e.to_string())?;
        drop(backend);
        fs::rename(&tmp, png_path).map_err(|e| e.to_string())
    })();
    if let Err(e) = written {
        let _ = fs::remove_file(&tmp);
        return Err(plot_error(png_path, e));
    }
    Ok(())
}

/// Box filter: each output pixel is the mean of a `k × k` block of RGB pixels.
fn downsample(rgb: &[u8], w: usize, h: usize, k: usize) -> Vec<u8> {
    let (ow, oh) = (w / k, h / k);
    let mut out = vec![0u8; ow * oh * 3];
    let n = (k * k) as u32;
    if k == 2 && ow > 0 {
        // The supersampling factor in use: two source rows at a time, the same sums and
        // rounding as the general loop below.
        for (oy, row_out) in out.chunks_exact_mut(ow * 3).enumerate() {
            let top = &rgb[2 * oy * w * 3..(2 * oy + 1) * w * 3];
            let bottom = &rgb[(2 * oy + 1) * w * 3..(2 * oy + 2) * w * 3];
            for (ox, px) in row_out.chunks_exact_mut(3).enumerate() {
                let (a, b) = (&top[6 * ox..6 * ox + 6], &bottom[6 * ox..6 * ox + 6]);
                for c in 0..3 {
                    let sum = a[c] as u32 + a[3 + c] as u32 + b[c] as u32 + b[3 + c] as u32;
                    px[c] = ((sum + n / 2) / n) as u8;
                }
            }
        }
        return out;
    }
    for oy in 0..oh {
        for ox in 0..ow {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..k {
                    let row = (oy * k + dy) * w;
                    for dx in 0..k {
                        sum += rgb[(row + ox * k + dx) * 3 + c] as u32;
                    }
                }
                out[(oy * ow + ox) * 3 + c] = ((sum + n / 2) / n) as u8;
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Colour maps and small helpers
// ---------------------------------------------------------------------------------------------

/// Turbo colour map at `t` ∈ [0, 1] (Mikhailov's degree-5 polynomial approximation).
pub fn turbo(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let poly = |c: [f64; 6]| {
        let v = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    };
    RGBColor(
        poly([
            0.135_721_38,
            4.615_392_6,
            -42.660_322_58,
            132.131_082_34,
            -152.942_393_96,
            59.286_379_43,
        ]),
        poly([
            0.091_402_61,
            2.194_188_39,
            4.842_966_58,
            -14.185_033_33,
            4.277_298_57,
            2.829_566_04,
        ]),
        poly([
            0.106_673_3,
            12.641_946_08,
            -60.582_048_36,
            110.362_767_71,
            -89.903_109_12,
            27.348_249_73,
        ]),
    )
}

/// ColorBrewer "Blues" (9 classes), interpolated, at `t` ∈ [0, 1].
pub fn blues(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (0xf7, 0xfb, 0xff),
        (0xde, 0xeb, 0xf7),
        (0xc6, 0xdb, 0xef),
        (0x9e, 0xca, 0xe1),
        (0x6b, 0xae, 0xd6),
        (0x42, 0x92, 0xc6),
        (0x21, 0x71, 0xb5),
        (0x08, 0x51, 0x9c),
        (0x08, 0x30, 0x6b),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT_FAMILY, size).into_font()).color(&TEXT)
}

fn ipt(x: f64, y: f64) -> (i32, i32) {
    (x.round() as i32, y.round() as i32)
}

/// Tick label: plain decimals for moderate magnitudes, scientific otherwise, with a true minus
/// sign (U+2212).
fn tick_label(v: f64) -> String {
    let a = v.abs();
    let s = if a == 0.0 {
        "0".to_string()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.2e}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    if s == "-0" {
        "0".into()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// A closed range covering `values` with a fractional `pad` each side, never empty.
fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d, hi + d);
    }
    (lo - pad * span, hi + pad * span)
}

/// Runs of consecutive finite points (a line breaks at non-finite samples).
fn finite_runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            if let Some(run) = runs.last_mut() {
                run.push((x, y));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

// ---------------------------------------------------------------------------------------------
// Mode shapes
// ---------------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::shape::free_edges;
    use super::*;

    #[test]
    fn turbo_runs_blue_green_red() {
        // Turbo's hue order (Mikhailov 2019): blue at the low end, green in the middle, red at
        // the high end.
        let low = turbo(0.15);
        let mid = turbo(0.5);
        let high = turbo(0.95);
        assert!(low.2 > low.0 && low.2 > low.1, "{low:?}");
        assert!(mid.1 > mid.0 && mid.1 > mid.2, "{mid:?}");
        assert!(high.0 > high.1 && high.0 > high.2, "{high:?}");
    }

    #[test]
    fn ranges_are_never_empty() {
        assert_eq!(padded_range([].into_iter(), 0.1), (0.0, 1.0));
        let (lo, hi) = padded_range([2.0, 2.0].into_iter(), 0.1);
        assert!(lo < 2.0 && hi > 2.0);
        let (lo, hi) = padded_range([0.0, f64::NAN, 10.0].into_iter(), 0.1);
        assert_eq!((lo, hi), (-1.0, 11.0));
    }

    #[test]
    fn non_finite_samples_break_lines() {
        let runs = finite_runs(&[(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0), (3.0, 4.0)]);
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 3.0), (3.0, 4.0)]]);
    }

    #[test]
    fn downsampling_averages_blocks() {
        let big = [0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 255];
        assert_eq!(downsample(&big, 2, 2, 2), vec![191, 191, 191]);
        // The k = 2 path against the block means formed by hand on a 4 × 2 image.
        let img: Vec<u8> = (0..4 * 2 * 3).map(|i| (i * 37 % 256) as u8).collect();
        let fast = downsample(&img, 4, 2, 2);
        let by_hand: Vec<u8> = (0..2)
            .flat_map(|ox| {
                let img = &img;
                (0..3).map(move |c| {
                    let at = |x: usize, y: usize| img[(y * 4 + x) * 3 + c] as u32;
                    let sum = at(2 * ox, 0) + at(2 * ox + 1, 0) + at(2 * ox, 1) + at(2 * ox + 1, 1);
                    ((sum + 2) / 4) as u8
                })
            })
            .collect();
        assert_eq!(fast, by_hand);
    }

    #[test]
    fn free_edges_of_two_quads() {
        // Two quads sharing edge 1–2: 8 edges, one shared, so 6 free.
        let e = free_edges(&[[0, 1, 2, 3], [1, 4, 5, 2]]);
        assert_eq!(e.len(), 6);
        assert!(!e.contains(&[1, 2]));
    }

    /// Degenerate inputs render (or fail with an error) without panicking.
    #[test]
    fn degenerate_inputs_do_not_panic() {
        use crate::mesh::BeamRecord;
        let dir = tempfile::tempdir().unwrap();
        let dir = dir.path();
        let empty = LineChart::default();
        line_chart(dir, "empty", &empty).unwrap();
        let odd = LineChart {
            series: vec![
                Series {
                    label: "nan".into(),
                    points: vec![(f64::NAN, 1.0), (1.0, f64::INFINITY)],
                },
                Series {
                    label: "one".into(),
                    points: vec![(2.0, 2.0)],
                },
            ],
            horizontal_lines: vec![(f64::NAN, "nan".into())],
            ..LineChart::default()
        };
        line_chart(dir, "odd", &odd).unwrap();
        scatter_chart(dir, "scatter", &ScatterChart::default()).unwrap();
        heatmap(
            dir,
            "one",
            &[vec![0.5]],
            &["a".into()],
            &["b".into()],
            "1 × 1",
        )
        .unwrap();
        assert!(heatmap(dir, "none", &[], &[], &[], "empty").is_err());

        // A beam-only mesh, a zero shape, and a mesh without elements.
        let mesh = Mesh {
            nodes: vec![Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0)],
            point_nodes: vec![],
            beams: vec![BeamRecord {
                nodes: [0, 1],
                line: 0,
                orientation: Vector3::z(),
            }],
            shells: vec![],
            tolerance: 1e-9,
        };
        let mut shape = vec![0.0; 12];
        mode_shape_figure(dir, "zero", &mesh, &shape, "zero").unwrap();
        shape[8] = 1.0;
        mode_shape_figure(dir, "beam", &mesh, &shape, "beam").unwrap();
        let bare = Mesh {
            beams: vec![],
            ..mesh.clone()
        };
        mode_shape_figure(dir, "bare", &bare, &shape, "bare").unwrap();
        assert!(mode_shape_figure(dir, "short", &mesh, &shape[..11], "short").is_err());
        shape[0] = f64::NAN;
        assert!(mode_shape_figure(dir, "nan", &mesh, &shape, "nan").is_err());
    }
}
