//! PNG plots of run results: line plots (crater depth against time), marked scatter plots
//! (final crater depth and outcome against velocity) and section images of a cell field on a
//! rectilinear grid with a colour bar.
//!
//! Plain data in, one PNG file out. Rendering uses `plotters` into an in-memory RGB buffer with
//! an embedded DejaVu Sans font (no system fonts needed); the file is encoded with `png`, written
//! to `<path>.tmp` and renamed into place, so a failed plot never leaves a half-written file.
//! Non-finite data are skipped and degenerate ranges are padded: bad data never panic.

use std::ffi::OsString;
use std::fs::File;
use std::io::BufWriter;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// Default image size (width, height) in pixels.
pub const DEFAULT_SIZE: (u32, u32) = (900, 600);

/// Smallest accepted image size (width, height) in pixels: below it the labels cannot fit.
pub const MIN_SIZE: (u32, u32) = (200, 150);

/// Largest accepted image width or height in pixels.
pub const MAX_SIDE: u32 = 16_384;

/// The font family every text of these plots uses (registered from embedded bytes).
const FONT: &str = "sans-serif";

/// Why a plot could not be written; every variant names the target file.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The input data or the requested size cannot be plotted.
    #[error("plot {}: {what}", path.display())]
    BadInput {
        /// Target file.
        path: PathBuf,
        /// What is wrong with the input.
        what: String,
    },
    /// The embedded font could not be registered with the renderer.
    #[error("plot {}: the embedded font could not be registered", path.display())]
    Font {
        /// Target file.
        path: PathBuf,
    },
    /// Drawing into the in-memory image failed.
    #[error("plot {}: drawing failed: {message}", path.display())]
    Draw {
        /// Target file.
        path: PathBuf,
        /// The renderer's message.
        message: String,
    },
    /// PNG encoding failed.
    #[error("plot {}: PNG encoding failed: {source}", path.display())]
    Encode {
        /// Target file.
        path: PathBuf,
        /// The encoder's error.
        source: png::EncodingError,
    },
    /// The file (or its temporary `<path>.tmp`) could not be written or renamed.
    #[error("plot {}: cannot write the file: {source}", path.display())]
    Io {
        /// Target file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// One named curve of a line plot; non-finite points are skipped (the line breaks there).
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Legend entry (an empty name gets no legend entry).
    pub name: &'a str,
    /// (x, y) points in drawing order.
    pub points: &'a [(f64, f64)],
}

/// One marked point of a scatter plot with its category (e.g. "anchored" / "rebounded").
#[derive(Debug, Clone, Copy)]
pub struct Marked<'a> {
    /// Abscissa.
    pub x: f64,
    /// Ordinate.
    pub y: f64,
    /// Category: decides marker shape and colour, and names the legend entry.
    pub category: &'a str,
}

/// A section image: a cell field on a rectilinear (x, z) grid, coordinates in µm.
///
/// `x_nodes.len() = nx + 1`, `z_nodes.len() = nz + 1` (strictly increasing, graded spacing
/// allowed), `values.len() = nx * nz`, row-major with x fastest; a non-finite value (NaN = no
/// material) is drawn white.
#[derive(Debug, Clone, Copy)]
pub struct Section<'a> {
    /// Cell boundaries along x in µm.
    pub x_nodes: &'a [f64],
    /// Cell boundaries along z in µm.
    pub z_nodes: &'a [f64],
    /// Cell values, index `ix + nx * iz`.
    pub values: &'a [f64],
    /// Colour-map range; `None` takes the finite min/max (ignoring values drawn grey).
    pub range: Option<(f64, f64)>,
    /// Label of the colour bar (quantity and unit).
    pub unit_label: &'a str,
    /// Title above the image.
    pub title: &'a str,
    /// Time stamp written in the upper-left corner of the image.
    pub time_label: &'a str,
    /// Closed polylines (same coordinates) drawn black, e.g. the particle outline.
    pub outlines: &'a [Vec<(f64, f64)>],
    /// Mirror about x = 0: the field and outlines are drawn also at −x (quarter model).
    pub mirror: bool,
    /// Values above this are drawn light grey (e.g. the melted region).
    pub overflow_grey_above: Option<f64>,
}

/// Viridis control points (matplotlib's map sampled at t = 0, 1/8, …, 1).
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (72, 40, 120),
    (62, 73, 137),
    (49, 104, 142),
    (38, 130, 142),
    (31, 158, 137),
    (53, 183, 121),
    (110, 206, 88),
    (253, 231, 37),
];

/// Colour of the values above `overflow_grey_above`.
const OVERFLOW_GREY: RGBColor = RGBColor(198, 198, 203);

/// Distinguishable line / marker colours (Tableau 10).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Viridis-like perceptual colour for `t` in [0, 1] (clamped; NaN gives the low end),
/// linear between the control points of [`VIRIDIS`].
pub fn colormap(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = t * (VIRIDIS.len() - 1) as f64;
    let i = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let f = s - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + f * (f64::from(q) - f64::from(p))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Registers the embedded DejaVu Sans as the `sans-serif` family, once per process.
fn ensure_font(path: &Path) -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font {
            path: path.to_path_buf(),
        })
    }
}

fn bad(path: &Path, what: impl Into<String>) -> PlotError {
    PlotError::BadInput {
        path: path.to_path_buf(),
        what: what.into(),
    }
}

fn check_size(path: &Path, (w, h): (u32, u32)) -> Result<(), PlotError> {
    if w < MIN_SIZE.0 || h < MIN_SIZE.1 || w > MAX_SIDE || h > MAX_SIDE {
        return Err(bad(
            path,
            format!(
                "image size {w} x {h} px is outside {} x {} ..= {MAX_SIDE} x {MAX_SIDE} px",
                MIN_SIZE.0, MIN_SIZE.1
            ),
        ));
    }
    Ok(())
}

/// Error type of the drawing closures (converted into [`PlotError::Draw`]).
type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// The frame the line and scatter plots share: title, axes over `xr` × `yr` with their
/// labels and light grid, and "no data" in the middle when there is nothing to draw.
fn framed_chart<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    title: &str,
    (xr, yr): (&Range<f64>, &Range<f64>),
    (x_label, y_label): (&str, &str),
    empty: bool,
) -> Result<
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    Box<dyn std::error::Error>,
> {
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 22))
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.clone(), yr.clone())?;
    let xf = |v: &f64| tick_label(*v, xr);
    let yf = |v: &f64| tick_label(*v, yr);
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style((FONT, 16))
        .label_style((FONT, 13))
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()?;
    if empty {
        let (px, py) = chart.plotting_area().get_pixel_range();
        root.draw(&Text::new(
            "no data",
            ((px.start + px.end) / 2 - 30, (py.start + py.end) / 2),
            (FONT, 18).into_font().color(&RGBColor(120, 120, 120)),
        ))?;
    }
    Ok(chart)
}

/// Renders with `draw` into a white RGB buffer of `size` and writes it atomically as PNG.
fn render_png<F>(path: &Path, size: (u32, u32), draw: F) -> Result<(), PlotError>
where
    F: FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> DrawResult,
{
    check_size(path, size)?;
    if path.file_name().is_none() {
        return Err(bad(path, "the path names no file"));
    }
    ensure_font(path)?;
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    // The renderer is not ours: turn a panic inside it into an error instead of unwinding
    // through the caller.
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())
    }));
    let message = match outcome {
        Ok(Ok(())) => None,
        Ok(Err(m)) => Some(m),
        Err(p) => Some(
            p.downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "the renderer panicked".into()),
        ),
    };
    if let Some(message) = message {
        return Err(PlotError::Draw {
            path: path.to_path_buf(),
            message,
        });
    }
    write_png_atomic(path, &buf, size)
}

/// `<path>.tmp` in the same folder.
fn tmp_path(path: &Path) -> PathBuf {
    let mut s: OsString = path.as_os_str().to_owned();
    s.push(".tmp");
    PathBuf::from(s)
}

/// Encodes the RGB buffer as PNG into `<path>.tmp`, then renames it to `path`.
fn write_png_atomic(path: &Path, rgb: &[u8], (w, h): (u32, u32)) -> Result<(), PlotError> {
    let tmp = tmp_path(path);
    let io = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = File::create(&tmp).map_err(io)?;
    let result = (|| {
        let mut out = BufWriter::new(file);
        {
            let mut enc = png::Encoder::new(&mut out, w, h);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let enc_err = |source| PlotError::Encode {
                path: path.to_path_buf(),
                source,
            };
            let mut writer = enc.write_header().map_err(enc_err)?;
            writer.write_image_data(rgb).map_err(enc_err)?;
            writer.finish().map_err(enc_err)?;
        }
        let file = out.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        drop(file);
        std::fs::rename(&tmp, path).map_err(io)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Finite min/max of `values`, or `None` when there is none.
fn finite_min_max(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// A drawable axis range: `None` becomes 0..1, a zero-width range is widened around its value,
/// and `margin` (a fraction of the width) is added on both sides.
fn axis_range(r: Option<(f64, f64)>, margin: f64) -> Range<f64> {
    let (mut lo, mut hi) = match r {
        Some((a, b)) if a.is_finite() && b.is_finite() => (a.min(b), a.max(b)),
        _ => (0.0, 1.0),
    };
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= scale * 1e-12 {
        let pad = if scale > 0.0 { 0.5 * scale } else { 0.5 };
        lo -= pad;
        hi += pad;
    }
    let m = (hi - lo) * margin;
    let (lo, hi) = (lo - m, hi + m);
    if lo.is_finite() && hi.is_finite() && hi > lo {
        lo..hi
    } else {
        -1.0..1.0
    }
}

/// Tick label with a precision suited to the tick spacing of `range` (about 10 ticks).
fn tick_label(v: f64, range: &Range<f64>) -> String {
    let step = (range.end - range.start).abs() / 10.0;
    let big = range.start.abs().max(range.end.abs());
    if v == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e5).contains(&big) {
        let s = format!("{v:.2e}");
        return s;
    }
    let decimals = if step > 0.0 {
        (-step.log10().floor()).clamp(0.0, 8.0) as usize
    } else {
        2
    };
    format!("{v:.decimals$}")
}

/// The corner of the plot with the fewest points, for the legend.
fn legend_corner(points: &[(f64, f64)], xr: &Range<f64>, yr: &Range<f64>) -> SeriesLabelPosition {
    let corners = [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ];
    let mut counts = [0usize; 4];
    for &(x, y) in points {
        let u = (x - xr.start) / (xr.end - xr.start);
        let v = (y - yr.start) / (yr.end - yr.start);
        let right = u > 0.6;
        let left = u < 0.4;
        let top = v > 0.65;
        let bottom = v < 0.35;
        counts[0] += usize::from(top && right);
        counts[1] += usize::from(top && left);
        counts[2] += usize::from(bottom && right);
        counts[3] += usize::from(bottom && left);
    }
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(0);
    corners[best].clone()
}

/// Splits a point list into runs of finite points.
fn finite_runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

/// Writes a line plot of `series` (e.g. crater depth against time for one or many cases).
///
/// Non-finite points are skipped (the curve breaks there); an empty input gives empty axes.
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
    size: (u32, u32),
) -> Result<(), PlotError> {
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let xr = axis_range(finite_min_max(all.iter().map(|p| p.0)), 0.0);
    let yr = axis_range(finite_min_max(all.iter().map(|p| p.1)), 0.05);
    let corner = legend_corner(&all, &xr, &yr);
    render_png(path, size, |root| {
        let mut chart = framed_chart(root, title, (&xr, &yr), (x_label, y_label), all.is_empty())?;
        let mut labelled = false;
        for (k, s) in series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let style = color.stroke_width(2);
            let mut first = true;
            for run in finite_runs(s.points) {
                let anno = if run.len() == 1 {
                    chart.draw_series(std::iter::once(Circle::new(run[0], 3, color.filled())))?
                } else {
                    chart.draw_series(LineSeries::new(run, style))?
                };
                if first && !s.name.is_empty() {
                    anno.label(s.name).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2))
                    });
                    labelled = true;
                }
                first = false;
            }
        }
        if labelled {
            chart
                .configure_series_labels()
                .position(corner)
                .label_font((FONT, 14))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(150, 150, 150))
                .draw()?;
        }
        Ok(())
    })
}

/// Marker shapes of the scatter plot categories, in order.
#[derive(Clone, Copy)]
enum Shape {
    Circle,
    Triangle,
    Square,
    Cross,
}

const SHAPES: [Shape; 4] = [Shape::Circle, Shape::Triangle, Shape::Square, Shape::Cross];

/// Writes a scatter plot of `points` with one marker shape and colour per category (categories
/// in alphabetical order, so "anchored" and "rebounded" look the same in every plot), a legend,
/// and a thin grey line joining the points in x order.
pub fn scatter_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[Marked<'_>],
    size: (u32, u32),
) -> Result<(), PlotError> {
    let mut good: Vec<Marked<'_>> = points
        .iter()
        .copied()
        .filter(|p| p.x.is_finite() && p.y.is_finite())
        .collect();
    good.sort_by(|a, b| a.x.total_cmp(&b.x));
    let mut categories: Vec<&str> = good.iter().map(|p| p.category).collect();
    categories.sort_unstable();
    categories.dedup();
    let xy: Vec<(f64, f64)> = good.iter().map(|p| (p.x, p.y)).collect();
    let xr = axis_range(finite_min_max(xy.iter().map(|p| p.0)), 0.05);
    let yr = axis_range(finite_min_max(xy.iter().map(|p| p.1)), 0.08);
    let corner = legend_corner(&xy, &xr, &yr);
    render_png(path, size, |root| {
        let mut chart = framed_chart(root, title, (&xr, &yr), (x_label, y_label), xy.is_empty())?;
        if xy.len() > 1 {
            chart.draw_series(LineSeries::new(
                xy.iter().copied(),
                RGBColor(160, 160, 160).stroke_width(1),
            ))?;
        }
        for (k, cat) in categories.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let shape = SHAPES[k % SHAPES.len()];
            let pts = good
                .iter()
                .filter(|p| p.category == *cat)
                .map(|p| (p.x, p.y));
            let fill = color.filled();
            let line = color.stroke_width(2);
            let anno = match shape {
                Shape::Circle => chart.draw_series(pts.map(|c| Circle::new(c, 5, fill)))?,
                Shape::Triangle => {
                    chart.draw_series(pts.map(|c| TriangleMarker::new(c, 7, fill)))?
                }
                Shape::Square => chart.draw_series(
                    pts.map(|c| EmptyElement::at(c) + Rectangle::new([(-5, -5), (5, 5)], fill)),
                )?,
                Shape::Cross => chart.draw_series(pts.map(|c| Cross::new(c, 5, line)))?,
            };
            let name = if cat.is_empty() { "(none)" } else { cat };
            anno.label(name).legend(move |(x, y)| {
                let c = (x + 10, y);
                match shape {
                    Shape::Circle => EmptyElement::at(c) + Circle::new((0, 0), 5, fill).into_dyn(),
                    Shape::Triangle => {
                        EmptyElement::at(c) + TriangleMarker::new((0, 0), 7, fill).into_dyn()
                    }
                    Shape::Square => {
                        EmptyElement::at(c) + Rectangle::new([(-5, -5), (5, 5)], fill).into_dyn()
                    }
                    Shape::Cross => EmptyElement::at(c) + Cross::new((0, 0), 5, line).into_dyn(),
                }
            });
        }
        if !categories.is_empty() {
            chart
                .configure_series_labels()
                .position(corner)
                .label_font((FONT, 14))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(150, 150, 150))
                .draw()?;
        }
        Ok(())
    })
}

/// Checks that `nodes` are finite and strictly increasing, at least two of them.
fn check_nodes(path: &Path, name: &str, nodes: &[f64]) -> Result<(), PlotError> {
    if nodes.len() < 2 {
        return Err(bad(
            path,
            format!("{name} has {} entries, at least 2 needed", nodes.len()),
        ));
    }
    if let Some(i) = nodes.iter().position(|v| !v.is_finite()) {
        return Err(bad(
            path,
            format!("{name}[{i}] = {} is not finite", nodes[i]),
        ));
    }
    if let Some(i) = nodes.windows(2).position(|w| w[1] <= w[0]) {
        return Err(bad(
            path,
            format!(
                "{name} must increase strictly, but {name}[{}] = {} follows {name}[{i}] = {}",
                i + 1,
                nodes[i + 1],
                nodes[i]
            ),
        ));
    }
    Ok(())
}

/// Pixel layout of a section plot: chart area margins that keep 1 µm in x as long as 1 µm in z.
struct SectionLayout {
    /// Width of the area holding the section chart (from the left edge).
    main_width: i32,
    /// Extra margins (left, right, top, bottom) around the section chart.
    margins: (i32, i32, i32, i32),
}

const SEC_MARGIN: i32 = 12;
const SEC_Y_LABELS: i32 = 75;
const SEC_X_LABELS: i32 = 50;
const BAR_WIDTH: i32 = 140;

fn section_layout(w: i32, h: i32, dx: f64, dz: f64) -> SectionLayout {
    let avail_w = (w - BAR_WIDTH - SEC_Y_LABELS - 2 * SEC_MARGIN).max(10);
    let avail_h = (h - SEC_X_LABELS - 2 * SEC_MARGIN).max(10);
    let (pw, ph) = if dx * f64::from(avail_h) > dz * f64::from(avail_w) {
        let ph = (f64::from(avail_w) * dz / dx).round() as i32;
        (avail_w, ph.clamp(10, avail_h))
    } else {
        let pw = (f64::from(avail_h) * dx / dz).round() as i32;
        (pw.clamp(10, avail_w), avail_h)
    };
    let spare_w = avail_w - pw;
    let spare_h = avail_h - ph;
    let left = SEC_MARGIN + spare_w / 2;
    SectionLayout {
        main_width: left + SEC_Y_LABELS + pw + SEC_MARGIN,
        margins: (
            left,
            SEC_MARGIN,
            SEC_MARGIN + spare_h / 2,
            SEC_MARGIN + spare_h - spare_h / 2,
        ),
    }
}

/// Writes a section image of a cell field (see [`Section`]) with a viridis colour bar, axes in
/// µm, the time stamp in the upper-left corner and the outlines in black.
pub fn section_plot(path: &Path, section: &Section<'_>, size: (u32, u32)) -> Result<(), PlotError> {
    let s = section;
    check_nodes(path, "x_nodes", s.x_nodes)?;
    check_nodes(path, "z_nodes", s.z_nodes)?;
    let nx = s.x_nodes.len() - 1;
    let nz = s.z_nodes.len() - 1;
    if s.values.len() != nx * nz {
        return Err(bad(
            path,
            format!(
                "values has {} entries but the grid has {nx} x {nz} = {} cells",
                s.values.len(),
                nx * nz
            ),
        ));
    }
    let grey = s.overflow_grey_above.filter(|g| !g.is_nan());
    let is_grey = |v: f64| grey.is_some_and(|g| v > g);
    // Colour range.
    let (lo, hi) = {
        let given = s
            .range
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .map(|(a, b)| (a.min(b), a.max(b)));
        let r = given.or_else(|| finite_min_max(s.values.iter().copied().filter(|&v| !is_grey(v))));
        let r = axis_range(r, 0.0);
        (r.start, r.end)
    };
    // Extent: the grid (and its mirror) plus the outlines.
    let (gx0, gx1) = (s.x_nodes[0], s.x_nodes[nx]);
    let (mut x0, mut x1) = if s.mirror {
        (gx0.min(-gx1), gx1.max(-gx0))
    } else {
        (gx0, gx1)
    };
    let (mut z0, mut z1) = (s.z_nodes[0], s.z_nodes[nz]);
    for &(x, z) in s.outlines.iter().flatten() {
        if x.is_finite() && z.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            if s.mirror {
                x0 = x0.min(-x);
                x1 = x1.max(-x);
            }
            z0 = z0.min(z);
            z1 = z1.max(z);
        }
    }
    let xr = axis_range(Some((x0, x1)), 0.0);
    let zr = axis_range(Some((z0, z1)), 0.0);
    let layout = section_layout(
        size.0 as i32,
        size.1 as i32 - 40,
        xr.end - xr.start,
        zr.end - zr.start,
    );
    render_png(path, size, |root| {
        let area = root.titled(s.title, (FONT, 22))?;
        let (main, bar) = area.split_horizontally(layout.main_width);
        let (ml, mr, mt, mb) = layout.margins;
        let mut chart = ChartBuilder::on(&main)
            .margin_left(ml)
            .margin_right(mr)
            .margin_top(mt)
            .margin_bottom(mb)
            .x_label_area_size(SEC_X_LABELS)
            .y_label_area_size(SEC_Y_LABELS)
            .build_cartesian_2d(xr.clone(), zr.clone())?;
        let xf = |v: &f64| tick_label(*v, &xr);
        let zf = |v: &f64| tick_label(*v, &zr);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (µm)")
            .y_desc("z (µm)")
            .axis_desc_style((FONT, 16))
            .label_style((FONT, 13))
            .x_label_formatter(&xf)
            .y_label_formatter(&zf)
            .x_labels(7)
            .y_labels(7)
            .draw()?;
        let colour = |v: f64| -> Option<RGBColor> {
            if !v.is_finite() {
                None
            } else if is_grey(v) {
                Some(OVERFLOW_GREY)
            } else {
                Some(colormap((v - lo) / (hi - lo)))
            }
        };
        let cells = (0..nz).flat_map(|iz| (0..nx).map(move |ix| (ix, iz)));
        let mut rects = Vec::with_capacity(if s.mirror { 2 } else { 1 } * nx * nz);
        for (ix, iz) in cells {
            let Some(c) = colour(s.values[ix + nx * iz]) else {
                continue;
            };
            let (xa, xb) = (s.x_nodes[ix], s.x_nodes[ix + 1]);
            let (za, zb) = (s.z_nodes[iz], s.z_nodes[iz + 1]);
            rects.push(Rectangle::new([(xa, za), (xb, zb)], c.filled()));
            if s.mirror {
                rects.push(Rectangle::new([(-xb, za), (-xa, zb)], c.filled()));
            }
        }
        chart.draw_series(rects)?;
        for outline in s.outlines {
            // Mirrored, the outline continues through its mirror image (a half outline that
            // ends on x = 0 becomes the whole one), then closes.
            let mut closed = outline.clone();
            if s.mirror {
                closed.extend(outline.iter().rev().map(|&(x, z)| (-x, z)));
            }
            if let Some(&first) = outline.first() {
                closed.push(first);
            }
            let style = BLACK.stroke_width(2);
            for run in finite_runs(&closed) {
                chart.draw_series(std::iter::once(PathElement::new(run, style)))?;
            }
        }
        // Frame drawn last so cells do not cover it.
        // Pixel ranges are absolute: shift them into `main`'s own coordinates.
        let (px, py) = chart.plotting_area().get_pixel_range();
        let (bx, by) = main.get_base_pixel();
        let (px, py) = (px.start - bx..px.end - bx, py.start - by..py.end - by);
        let frame = [(px.start, py.start), (px.end - 1, py.end - 1)];
        main.draw(&Rectangle::new(frame, BLACK.stroke_width(1)))?;
        if !s.time_label.is_empty() {
            let font: TextStyle<'_> = (FONT, 16).into();
            let (tw, th) = main.estimate_text_size(s.time_label, &font)?;
            let (tx, ty) = (px.start + 8, py.start + 8);
            main.draw(&Rectangle::new(
                [(tx - 4, ty - 3), (tx + tw as i32 + 4, ty + th as i32 + 4)],
                WHITE.mix(0.85).filled(),
            ))?;
            main.draw(&Text::new(s.time_label, (tx, ty), font))?;
        }
        draw_colour_bar(&bar, s, (lo, hi), grey, (mt, mb + SEC_X_LABELS))?;
        Ok(())
    })
}

/// Draws the vertical colour bar of a section into `bar`, aligned with the section's plotting
/// area by the `(top, bottom)` margins.
fn draw_colour_bar(
    bar: &DrawingArea<BitMapBackend<'_>, Shift>,
    s: &Section<'_>,
    (lo, hi): (f64, f64),
    grey: Option<f64>,
    (top, bottom): (i32, i32),
) -> DrawResult {
    let grey_box = 26;
    let grey_shown = grey.is_some();
    let vr = lo..hi;
    let mut cb = ChartBuilder::on(bar)
        .margin_top(top + if grey_shown { grey_box } else { 0 })
        .margin_bottom(bottom)
        .margin_left(14)
        .margin_right(4)
        .right_y_label_area_size(BAR_WIDTH - 14 - 4 - 40)
        .build_cartesian_2d(0.0..1.0, vr.clone())?;
    let n = 256;
    cb.draw_series((0..n).map(|i| {
        let a = lo + (hi - lo) * f64::from(i) / f64::from(n);
        let b = lo + (hi - lo) * f64::from(i + 1) / f64::from(n);
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            colormap((f64::from(i) + 0.5) / f64::from(n)).filled(),
        )
    }))?;
    // Axis after the bar so the tick labels are never covered.
    let vf = |v: &f64| format!(" {}", tick_label(*v, &vr));
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(s.unit_label)
        .axis_desc_style((FONT, 15))
        .label_style((FONT, 13))
        .y_label_formatter(&vf)
        .y_labels(8)
        .y_label_offset(0)
        .draw()?;
    let (px, py) = cb.plotting_area().get_pixel_range();
    let (bx, by) = bar.get_base_pixel();
    let (px, py) = (px.start - bx..px.end - bx, py.start - by..py.end - by);
    bar.draw(&Rectangle::new(
        [(px.start, py.start), (px.end - 1, py.end - 1)],
        BLACK.stroke_width(1),
    ))?;
    if let Some(g) = grey {
        let (y0, y1) = (py.start - grey_box + 2, py.start - 6);
        bar.draw(&Rectangle::new(
            [(px.start, y0), (px.end - 1, y1)],
            OVERFLOW_GREY.filled(),
        ))?;
        bar.draw(&Rectangle::new(
            [(px.start, y0), (px.end - 1, y1)],
            BLACK.stroke_width(1),
        ))?;
        bar.draw(&Text::new(
            format!("> {}", tick_label(g, &vr)),
            (px.end + 6, y0 + 2),
            (FONT, 13),
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    /// Decodes a PNG file into (width, height, RGB bytes).
    fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
        let dec = png::Decoder::new(File::open(path).expect("png file exists"));
        let mut reader = dec.read_info().expect("valid png header");
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).expect("valid png data");
        assert_eq!(info.color_type, png::ColorType::Rgb);
        buf.truncate(info.buffer_size());
        (info.width, info.height, buf)
    }

    fn colours(rgb: &[u8]) -> HashSet<[u8; 3]> {
        rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
    }

    fn has(rgb: &[u8], c: RGBColor) -> bool {
        rgb.chunks_exact(3).any(|p| p == [c.0, c.1, c.2])
    }

    /// Checks size and non-trivial content, returns the pixels.
    fn check_png(path: &Path, size: (u32, u32)) -> Vec<u8> {
        let (w, h, rgb) = decode(path);
        assert_eq!((w, h), size);
        assert!(colours(&rgb).len() > 20, "too few colours in {path:?}");
        assert!(!tmp_path(path).exists(), "temporary file left behind");
        rgb
    }

    fn depth_curve(scale: f64) -> Vec<(f64, f64)> {
        (0..=60)
            .map(|i| {
                let t = f64::from(i);
                (t, scale * (1.0 - (-t / 12.0).exp()))
            })
            .collect()
    }

    #[test]
    fn colormap_matches_viridis_ends_and_is_monotone_in_brightness() {
        assert_eq!(colormap(0.0), RGBColor(68, 1, 84));
        assert_eq!(colormap(1.0), RGBColor(253, 231, 37));
        assert_eq!(colormap(0.5), RGBColor(38, 130, 142));
        assert_eq!(colormap(-3.0), colormap(0.0));
        assert_eq!(colormap(7.0), colormap(1.0));
        assert_eq!(colormap(f64::NAN), colormap(0.0));
        let luma =
            |c: RGBColor| 0.3 * f64::from(c.0) + 0.59 * f64::from(c.1) + 0.11 * f64::from(c.2);
        let mut prev = -1.0;
        for i in 0..=100 {
            let l = luma(colormap(f64::from(i) / 100.0));
            assert!(l > prev, "brightness must increase along the map");
            prev = l;
        }
    }

    #[test]
    fn degenerate_ranges_are_padded() {
        assert_eq!(axis_range(None, 0.0), 0.0..1.0);
        let r = axis_range(Some((3.0, 3.0)), 0.0);
        assert!(r.start < 3.0 && r.end > 3.0);
        let r = axis_range(Some((0.0, 0.0)), 0.1);
        assert!(r.start < 0.0 && r.end > 0.0);
        let r = axis_range(Some((f64::NAN, 1.0)), 0.0);
        assert_eq!(r, 0.0..1.0);
        let r = axis_range(Some((2.0, -1.0)), 0.0);
        assert_eq!(r, -1.0..2.0);
        assert_eq!(
            finite_min_max([f64::NAN, 2.0, f64::INFINITY, -1.0]),
            Some((-1.0, 2.0))
        );
        assert_eq!(finite_min_max([f64::NAN]), None);
    }

    #[test]
    fn line_plot_writes_png_of_the_size_with_each_curve() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("depth.png");
        let a = depth_curve(10.0);
        let b = depth_curve(6.0);
        let series = [
            Series {
                name: "500 m/s",
                points: &a,
            },
            Series {
                name: "400 m/s",
                points: &b,
            },
        ];
        line_plot(
            &path,
            "Crater depth",
            "time (ns)",
            "crater depth (µm)",
            &series,
            DEFAULT_SIZE,
        )
        .unwrap();
        let rgb = check_png(&path, DEFAULT_SIZE);
        assert!(has(&rgb, PALETTE[0]) && has(&rgb, PALETTE[1]));
        // Overwriting an existing plot works.
        line_plot(&path, "again", "t", "d", &series[..1], (400, 300)).unwrap();
        let (w, h, _) = decode(&path);
        assert_eq!((w, h), (400, 300));
    }

    #[test]
    fn line_plot_survives_bad_data() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.png");
        let nan = [(f64::NAN, 1.0), (1.0, f64::INFINITY)];
        let one = [(2.0, 5.0)];
        let flat = [
            (0.0, 1.0),
            (1.0, 1.0),
            (f64::NAN, 0.0),
            (2.0, 1.0),
            (3.0, 1.0),
        ];
        let cases: [&[Series<'_>]; 4] = [
            &[],
            &[Series {
                name: "nan",
                points: &nan,
            }],
            &[Series {
                name: "",
                points: &one,
            }],
            &[Series {
                name: "flat",
                points: &flat,
            }],
        ];
        for s in cases {
            line_plot(&path, "t", "x", "y", s, DEFAULT_SIZE).unwrap();
            let (w, h, rgb) = decode(&path);
            assert_eq!((w, h), DEFAULT_SIZE);
            assert!(colours(&rgb).len() > 2);
        }
    }

    #[test]
    fn scatter_plot_marks_each_category() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sweep.png");
        let points: Vec<Marked<'_>> = (0..10)
            .map(|i| {
                let v = 300.0 + 40.0 * f64::from(i);
                Marked {
                    x: v,
                    y: 0.02 * (v - 250.0),
                    category: if v < 500.0 { "rebounded" } else { "anchored" },
                }
            })
            .chain(std::iter::once(Marked {
                x: f64::NAN,
                y: 1.0,
                category: "broken",
            }))
            .collect();
        scatter_plot(
            &path,
            "Final crater depth",
            "impact velocity (m/s)",
            "crater depth (µm)",
            &points,
            DEFAULT_SIZE,
        )
        .unwrap();
        let rgb = check_png(&path, DEFAULT_SIZE);
        // Two categories (the NaN point's category is dropped): first two palette colours.
        assert!(has(&rgb, PALETTE[0]) && has(&rgb, PALETTE[1]));
        assert!(!has(&rgb, PALETTE[2]));
        scatter_plot(&path, "empty", "x", "y", &[], (300, 200)).unwrap();
        let (w, h, _) = decode(&path);
        assert_eq!((w, h), (300, 200));
    }

    /// A graded grid of `nx` × `nz` cells over x ∈ [0, 30], z ∈ [−20, 0] µm with a field that
    /// grows with depth and radius, a NaN hole (crater) and a hot spot.
    fn field(nx: usize, nz: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let xn: Vec<f64> = (0..=nx)
            .map(|i| 30.0 * (i as f64 / nx as f64).powf(1.3))
            .collect();
        let zn: Vec<f64> = (0..=nz)
            .map(|j| -20.0 + 20.0 * j as f64 / nz as f64)
            .collect();
        let mut v = Vec::with_capacity(nx * nz);
        for j in 0..nz {
            for i in 0..nx {
                let (x, z) = (0.5 * (xn[i] + xn[i + 1]), 0.5 * (zn[j] + zn[j + 1]));
                let r = (x * x + (z + 2.0) * (z + 2.0)).sqrt();
                v.push(if z > -6.0 && x < 6.0 {
                    f64::NAN
                } else {
                    2.0 / (1.0 + 0.1 * r)
                });
            }
        }
        (xn, zn, v)
    }

    fn circle(cx: f64, cz: f64, r: f64) -> Vec<(f64, f64)> {
        (0..48)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 48.0;
                (cx + r * a.cos(), cz + r * a.sin())
            })
            .collect()
    }

    #[test]
    fn section_plot_draws_field_bar_grey_and_white() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("section.png");
        let (xn, zn, v) = field(300, 200);
        let outlines = vec![circle(0.0, 4.0, 10.0)];
        let s = Section {
            x_nodes: &xn,
            z_nodes: &zn,
            values: &v,
            range: None,
            unit_label: "plastic strain (-)",
            title: "Equivalent plastic strain",
            time_label: "t = 40 ns",
            outlines: &outlines,
            mirror: true,
            overflow_grey_above: Some(1.2),
        };
        section_plot(&path, &s, DEFAULT_SIZE).unwrap();
        let rgb = check_png(&path, DEFAULT_SIZE);
        assert!(has(&rgb, OVERFLOW_GREY), "grey region missing");
        assert!(has(&rgb, colormap(0.0)), "low end of the map missing");
        // Many distinct map colours are present (field + colour bar).
        let map_colours: HashSet<[u8; 3]> = (0..=1000)
            .map(|i| {
                let c = colormap(f64::from(i) / 1000.0);
                [c.0, c.1, c.2]
            })
            .collect();
        let used = colours(&rgb).intersection(&map_colours).count();
        assert!(used > 100, "only {used} colour-map colours drawn");
        // Without the grey threshold there is no grey, and an explicit range works.
        let s2 = Section {
            overflow_grey_above: None,
            range: Some((0.0, 2.0)),
            mirror: false,
            ..s
        };
        section_plot(&path, &s2, (600, 400)).unwrap();
        let rgb = check_png(&path, (600, 400));
        assert!(!has(&rgb, OVERFLOW_GREY));
    }

    #[test]
    fn mirrored_section_is_symmetric() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("mirror.png");
        // Left half of the image should mirror the right half: a field that is high only
        // near x = 30 must colour both the far right and the far left of the plot.
        let xn: Vec<f64> = (0..=30).map(f64::from).collect();
        let zn: Vec<f64> = (0..=10).map(|j| -10.0 + f64::from(j)).collect();
        let v: Vec<f64> = (0..300)
            .map(|k| if k % 30 >= 25 { 1.0 } else { 0.0 })
            .collect();
        let s = Section {
            x_nodes: &xn,
            z_nodes: &zn,
            values: &v,
            range: Some((0.0, 1.0)),
            unit_label: "u",
            title: "mirror",
            time_label: "",
            outlines: &[],
            mirror: true,
            overflow_grey_above: None,
        };
        section_plot(&path, &s, DEFAULT_SIZE).unwrap();
        let (w, h, rgb) = decode(&path);
        let top = colormap(1.0);
        let row = (h / 2) as usize;
        let xs: Vec<usize> = (0..w as usize)
            .filter(|&x| {
                let p = &rgb[3 * (row * w as usize + x)..][..3];
                p == [top.0, top.1, top.2]
            })
            .collect();
        // Drop the colour bar (at the right edge): keep pixels left of the bar.
        let bar_left = w as usize - BAR_WIDTH as usize;
        let field: Vec<usize> = xs.into_iter().filter(|&x| x < bar_left).collect();
        assert!(!field.is_empty());
        // Two separate strips (right edge and its mirror at the left edge) of equal width.
        let mut runs: Vec<usize> = vec![1];
        for w in field.windows(2) {
            if w[1] == w[0] + 1 {
                *runs.last_mut().unwrap() += 1;
            } else {
                runs.push(1);
            }
        }
        assert_eq!(runs.len(), 2, "strips {runs:?}");
        assert!(
            runs[0] > 10 && runs[0].abs_diff(runs[1]) <= 2,
            "strips {runs:?}"
        );
    }

    #[test]
    fn section_plot_rejects_bad_grids_without_writing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.png");
        let xn = [0.0, 1.0, 2.0];
        let zn = [0.0, 1.0];
        let base = Section {
            x_nodes: &xn,
            z_nodes: &zn,
            values: &[1.0, 2.0, 3.0],
            range: None,
            unit_label: "K",
            title: "T",
            time_label: "t",
            outlines: &[],
            mirror: false,
            overflow_grey_above: None,
        };
        let err = section_plot(&path, &base, DEFAULT_SIZE).unwrap_err();
        assert!(matches!(err, PlotError::BadInput { .. }), "{err}");
        assert!(err.to_string().contains("bad.png"), "{err}");
        assert!(err.to_string().contains("values has 3 entries"), "{err}");
        let backwards = [0.0, 2.0, 1.0];
        let s = Section {
            x_nodes: &backwards,
            values: &[1.0, 2.0],
            ..base
        };
        assert!(matches!(
            section_plot(&path, &s, DEFAULT_SIZE),
            Err(PlotError::BadInput { .. })
        ));
        let s = Section {
            z_nodes: &[0.0],
            values: &[],
            ..base
        };
        assert!(section_plot(&path, &s, DEFAULT_SIZE).is_err());
        let nan_nodes = [0.0, f64::NAN, 2.0];
        let s = Section {
            x_nodes: &nan_nodes,
            values: &[1.0, 2.0],
            ..base
        };
        assert!(section_plot(&path, &s, DEFAULT_SIZE).is_err());
        // All-NaN values, a NaN range and a zero-width range still draw.
        let s = Section {
            values: &[f64::NAN, f64::NAN],
            range: Some((f64::NAN, 1.0)),
            ..base
        };
        section_plot(&path, &s, DEFAULT_SIZE).unwrap();
        let s = Section {
            values: &[1.0, 1.0],
            range: Some((1.0, 1.0)),
            overflow_grey_above: Some(f64::NAN),
            ..base
        };
        section_plot(&path, &s, DEFAULT_SIZE).unwrap();
        std::fs::remove_file(&path).unwrap();
        // Sizes out of bounds are refused.
        let s = Section {
            values: &[1.0, 2.0],
            ..base
        };
        assert!(matches!(
            section_plot(&path, &s, (0, 0)),
            Err(PlotError::BadInput { .. })
        ));
        assert!(line_plot(&path, "t", "x", "y", &[], (10, 600)).is_err());
        assert!(!path.exists());
    }

    #[test]
    fn unwritable_path_is_an_error_and_leaves_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing-folder").join("plot.png");
        let pts = depth_curve(1.0);
        let err = line_plot(
            &path,
            "t",
            "x",
            "y",
            &[Series {
                name: "a",
                points: &pts,
            }],
            DEFAULT_SIZE,
        )
        .unwrap_err();
        assert!(matches!(err, PlotError::Io { .. }), "{err}");
        assert!(err.to_string().contains("plot.png"), "{err}");
        let err = scatter_plot(&path, "t", "x", "y", &[], DEFAULT_SIZE).unwrap_err();
        assert!(matches!(err, PlotError::Io { .. }), "{err}");
        assert!(!path.exists() && !tmp_path(&path).exists());
        assert!(!dir.path().join("missing-folder").exists());
        // A path that is a folder cannot be replaced by the plot either.
        let err = line_plot(dir.path(), "t", "x", "y", &[], DEFAULT_SIZE).unwrap_err();
        assert!(matches!(
            err,
            PlotError::Io { .. } | PlotError::BadInput { .. }
        ));
        assert!(dir.path().is_dir());
        assert!(!tmp_path(dir.path()).exists());
    }

    #[test]
    fn plots_from_many_threads_at_once() {
        let dir = tempfile::tempdir().unwrap();
        std::thread::scope(|sc| {
            for k in 0..4 {
                let path = dir.path().join(format!("p{k}.png"));
                sc.spawn(move || {
                    let pts = depth_curve(f64::from(k + 1));
                    line_plot(
                        &path,
                        "t",
                        "x",
                        "y",
                        &[Series {
                            name: "a",
                            points: &pts,
                        }],
                        (400, 300),
                    )
                    .unwrap();
                    check_png(&path, (400, 300));
                });
            }
        });
    }
}
