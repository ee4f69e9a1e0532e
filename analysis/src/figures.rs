//! Paper-style figures: FRF magnitude and phase, coherence, time responses, singular values,
//! pole maps, grouped bar charts. Data in, figure out: the primitives know nothing of where their data came from.
//!
//! Every [`Figure`] is written twice, as PNG (rendered by plotters' bitmap backend into memory,
//! encoded with the `png` crate) and as SVG, each through
//! [`avc_ident::fsio::write_atomic`]. Text is laid out with the embedded DejaVu Sans
//! (`analysis/assets/DejaVuSans.ttf`, Bitstream Vera licence in `LICENSE-DejaVu.txt`),
//! registered with plotters' `ab_glyph` backend as the `sans-serif` family, so no system font
//! library is needed and the output is the same on every machine.
//!
//! Conventions: magnitudes in dB are `20 log10 |H|`; phases are unwrapped along frequency
//! (jumps larger than 180 deg removed) and shown in degrees; logarithmic axes put labelled ticks
//! on the decades (1, 10, 100, 1000) and light grid lines on 2..9 times each decade, or on
//! 1-2-5 when the range spans less than two decades.

use avc_ident::fsio::{write_atomic, WriteError};
use num_complex::Complex64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Why a figure cannot be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// A curve's x and y data (or frequencies and responses) have different lengths.
    #[error("curve `{curve}`: {x_len} abscissae but {y_len} values")]
    LengthMismatch {
        curve: String,
        x_len: usize,
        y_len: usize,
    },
    /// Nothing plottable: no curve, or no finite point on a logarithmic axis.
    #[error("{0}: no finite data to plot")]
    NoData(String),
    /// A parameter of a primitive is inconsistent with its data.
    #[error("{0}")]
    BadParameter(String),
    /// The embedded font was rejected by the font backend.
    #[error("the embedded DejaVu Sans font could not be registered")]
    Font,
    /// The plotting backend failed.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
    /// Writing a file failed.
    #[error(transparent)]
    Write(#[from] WriteError),
}

const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn ensure_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    ok.then_some(()).ok_or(FigureError::Font)
}

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> FigureError {
    FigureError::Draw(e.to_string())
}

/// Dash pattern of a line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    Solid,
    /// Long dashes (10 px on, 6 px off).
    Long,
    /// Short dashes (4 px on, 4 px off).
    Short,
}

/// Colour, dash and width of a curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Style {
    /// sRGB colour.
    pub rgb: (u8, u8, u8),
    pub dash: Dash,
    /// Line width in pixels.
    pub width: u32,
}

/// Okabe-Ito colours (distinguishable with colour-vision deficiencies), black first.
const PALETTE: [(u8, u8, u8); 8] = [
    (0, 0, 0),
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (120, 120, 120),
];

impl Style {
    /// The `i`-th style of the figure palette: 8 distinct colours, dash patterns cycling
    /// solid / long / short so that neighbours also differ in grey-scale print. Callers give
    /// each controller a fixed index so it looks the same in every figure.
    pub fn nth(i: usize) -> Self {
        let dash = [Dash::Solid, Dash::Long, Dash::Short][i % 3];
        Self {
            rgb: PALETTE[i % PALETTE.len()],
            dash,
            width: 2,
        }
    }

    fn colour(&self) -> RGBColor {
        RGBColor(self.rgb.0, self.rgb.1, self.rgb.2)
    }

    fn shape(&self) -> ShapeStyle {
        self.colour().stroke_width(self.width)
    }
}

/// A named curve `y(x)`.
#[derive(Clone, Copy, Debug)]
pub struct Curve<'a> {
    /// Legend entry.
    pub name: &'a str,
    pub style: Style,
    pub x: &'a [f64],
    pub y: &'a [f64],
}

/// A named frequency response `H(f)` (one input, one output).
#[derive(Clone, Copy, Debug)]
pub struct FrfCurve<'a> {
    /// Legend entry.
    pub name: &'a str,
    pub style: Style,
    /// Frequencies in Hz (> 0 for the logarithmic axis; others are skipped).
    pub freq_hz: &'a [f64],
    /// Complex response at each frequency.
    pub response: &'a [Complex64],
}

/// One column of an FRF figure (e.g. one input of the plant).
#[derive(Clone, Debug)]
pub struct FrfPanel<'a> {
    /// Column title, e.g. `"input: piezo 1"`.
    pub title: &'a str,
    pub curves: Vec<FrfCurve<'a>>,
}

/// One stacked panel of a time-response figure.
#[derive(Clone, Debug)]
pub struct TimePanel<'a> {
    /// Vertical axis label with unit, e.g. `"Velocity (m/s)"`.
    pub ylabel: &'a str,
    /// Curves against time in seconds.
    pub curves: Vec<Curve<'a>>,
    /// A symmetric limit `+-value` drawn as dashed lines with its label (e.g. the
    /// amplifier limit `(200.0, "±200 V limit")`).
    pub limit: Option<(f64, &'a str)>,
}

/// One stacked panel of an [`xy_figure`], with its own axes.
#[derive(Clone, Debug)]
pub struct XyPanel<'a> {
    /// Panel title, e.g. `"(a) zoom on the first mode"`.
    pub title: Option<&'a str>,
    /// Horizontal axis label with unit and its scale.
    pub xlabel: &'a str,
    pub xscale: Scale,
    /// Vertical axis label with unit and its scale.
    pub ylabel: &'a str,
    pub yscale: Scale,
    pub curves: Vec<Curve<'a>>,
    /// Positions of unlabelled vertical guide lines (e.g. the modes), in data units.
    pub vlines: Vec<f64>,
}

/// A named set of discrete-time poles.
#[derive(Clone, Copy, Debug)]
pub struct PoleSet<'a> {
    /// Legend entry.
    pub name: &'a str,
    /// Colour of the markers (the marker shape follows the set's position).
    pub style: Style,
    pub poles: &'a [Complex64],
}

/// A named group of bars, one value per category of its [`BarPanel`] (`None`: no bar there).
#[derive(Clone, Copy, Debug)]
pub struct BarGroup<'a> {
    /// Legend entry.
    pub name: &'a str,
    /// Fill colour of the bars (the dash is not used).
    pub style: Style,
    pub values: &'a [Option<f64>],
}

/// One stacked panel of a [`bar_figure`]: categories along the horizontal axis, a bar per
/// group in each.
#[derive(Clone, Debug)]
pub struct BarPanel<'a> {
    pub title: Option<&'a str>,
    /// Horizontal axis label and the label of each category, e.g. `"Mode"`, `["16.1 Hz", ..]`.
    pub xlabel: &'a str,
    pub categories: &'a [String],
    /// Vertical axis label with unit, e.g. `"Attenuation (dB)"`.
    pub ylabel: &'a str,
    pub groups: Vec<BarGroup<'a>>,
    /// A horizontal reference line and its label (e.g. `(1.0, "open loop")`).
    pub reference: Option<(f64, &'a str)>,
    /// Legend entry of the grey cross that marks a missing value (e.g. `"not excited"`).
    pub missing: &'a str,
}

/// Scale of a frequency axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Extent {
    /// Data range padded by 5 % (and guide lines included).
    Padded,
    /// Exactly the data range.
    Tight,
    Fixed(f64, f64),
}

#[derive(Clone, Debug)]
struct Axis {
    label: Option<String>,
    scale: Scale,
    extent: Extent,
    /// Major tick spacing (linear axes); `None`: chosen from the range.
    step: Option<f64>,
    /// Category names of a categorical axis: ticks at 0, 1, .. labelled with them (empty: a
    /// numeric axis).
    categories: Vec<String>,
}

impl Axis {
    fn new(label: Option<&str>, scale: Scale, extent: Extent) -> Self {
        Self {
            label: label.map(str::to_string),
            scale,
            extent,
            step: None,
            categories: Vec::new(),
        }
    }
    fn to_coord(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => v,
            Scale::Log if v > 0.0 => v.log10(),
            Scale::Log => f64::NAN,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Marker {
    Cross,
    Circle,
    Triangle,
    Dot,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Mark {
    Line,
    Points(Marker),
    Stems(Marker),
    /// Filled bars from 0 to each point, `width` wide in chart units, centred on the point.
    Bars(f64),
}

#[derive(Clone, Debug)]
struct Series {
    name: Option<String>,
    style: Style,
    mark: Mark,
    /// Points in chart coordinates (log10 of the value on logarithmic axes).
    pts: Vec<(f64, f64)>,
}

#[derive(Clone, Debug)]
struct Guide {
    horizontal: bool,
    /// Position in data units.
    at: f64,
    label: Option<String>,
}

#[derive(Clone, Debug)]
struct Panel {
    title: Option<String>,
    x: Axis,
    y: Axis,
    series: Vec<Series>,
    guides: Vec<Guide>,
    equal_aspect: bool,
}

impl Panel {
    fn new(title: Option<&str>, x: Axis, y: Axis) -> Self {
        Self {
            title: title.map(str::to_string),
            x,
            y,
            series: Vec::new(),
            guides: Vec::new(),
            equal_aspect: false,
        }
    }

    fn add(&mut self, name: Option<&str>, style: Style, mark: Mark, x: &[f64], y: &[f64]) {
        let pts = x
            .iter()
            .zip(y)
            .map(|(&a, &b)| (self.x.to_coord(a), self.y.to_coord(b)))
            .collect();
        self.series.push(Series {
            name: name.map(str::to_string),
            style,
            mark,
            pts,
        });
    }

    fn guide(&mut self, horizontal: bool, at: f64, label: Option<&str>) {
        self.guides.push(Guide {
            horizontal,
            at,
            label: label.map(str::to_string),
        });
    }
}

#[derive(Clone, Debug)]
struct Row {
    height: u32,
    panels: Vec<Panel>,
}

/// A rendered-on-demand figure: a title and rows of panels. Build one with a primitive
/// ([`frf_figure`], [`coherence_figure`], [`time_figure`], [`singular_value_figure`],
/// [`pole_map_figure`], [`bar_figure`]) and write it with [`Figure::save`].
#[derive(Clone, Debug)]
pub struct Figure {
    title: Option<String>,
    width: u32,
    rows: Vec<Row>,
}

/// The two files written by [`Figure::save`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FigureFiles {
    pub png: PathBuf,
    pub svg: PathBuf,
}

const TITLE_H: u32 = 44;
const PANEL_TITLE_H: u32 = 28;
const LEGEND_ROW_H: u32 = 26;
const Y_LABEL_AREA: u32 = 86;
const X_LABEL_AREA: u32 = 56;
const X_TICKS_ONLY_AREA: u32 = 32;
const MARGIN_L: u32 = 8;
const MARGIN_R: u32 = 28;
const MARGIN_T: u32 = 6;
const MARGIN_B: u32 = 6;
const TICK_FONT: f64 = 16.0;
const VALUE_FONT: f64 = 14.0;
/// Guide and reference lines: thin, dashed, dark grey.
const GUIDE_STYLE: Style = Style {
    rgb: (90, 90, 90),
    dash: Dash::Long,
    width: 1,
};
const DESC_FONT: f64 = 18.0;
const LEGEND_FONT: f64 = 16.0;

fn font(size: f64) -> FontDesc<'static> {
    (FONT, size).into_font()
}

impl Figure {
    /// Size in pixels (width, height) of the PNG; the SVG has the same user units.
    pub fn size(&self) -> (u32, u32) {
        let h = self.rows.iter().map(|r| r.height).sum::<u32>()
            + if self.title.is_some() { TITLE_H } else { 0 };
        (self.width, h)
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> Result<String, FigureError> {
        ensure_font()?;
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, self.size()).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(draw_err)?;
        }
        Ok(s)
    }

    /// The figure as a PNG file (8-bit RGB).
    pub fn to_png(&self) -> Result<Vec<u8>, FigureError> {
        ensure_font()?;
        let (w, h) = self.size();
        let mut rgb = vec![0u8; w as usize * h as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            self.draw(&root)?;
            root.present().map_err(draw_err)?;
        }
        let mut out = Vec::new();
        let png_err = |e: png::EncodingError| FigureError::Png(e.to_string());
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut writer = enc.write_header().map_err(png_err)?;
        writer.write_image_data(&rgb).map_err(png_err)?;
        writer.finish().map_err(png_err)?;
        Ok(out)
    }

    /// Write `<stem>.png` and `<stem>.svg` atomically (`stem` is a path without extension,
    /// e.g. `reports/paper/fig03_plant_frf`).
    pub fn save(&self, stem: &Path) -> Result<FigureFiles, FigureError> {
        let name = stem
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| {
                FigureError::BadParameter(format!("{}: not a file stem", stem.display()))
            })?;
        let files = FigureFiles {
            png: stem.with_file_name(format!("{name}.png")),
            svg: stem.with_file_name(format!("{name}.svg")),
        };
        write_atomic(&files.png, &self.to_png()?)?;
        write_atomic(&files.svg, self.to_svg()?.as_bytes())?;
        Ok(files)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        root.fill(&WHITE).map_err(draw_err)?;
        let mut rest = root.clone();
        if let Some(title) = &self.title {
            let (top, below) = rest.split_vertically(TITLE_H);
            let (w, _) = top.dim_in_pixel();
            let style = TextStyle::from(font(22.0)).pos(Pos::new(HPos::Center, VPos::Center));
            top.draw(&Text::new(
                title.clone(),
                (w as i32 / 2, TITLE_H as i32 / 2 + 2),
                style,
            ))
            .map_err(draw_err)?;
            rest = below;
        }
        for row in &self.rows {
            let (this, below) = rest.split_vertically(row.height);
            rest = below;
            let cols = this.split_evenly((1, row.panels.len()));
            for (panel, area) in row.panels.iter().zip(&cols) {
                draw_panel(panel, area)?;
            }
        }
        Ok(())
    }
}

/// Finite extent of the chart coordinates along one axis.
fn data_extent(panel: &Panel, horizontal: bool) -> Option<(f64, f64)> {
    let axis = if horizontal { &panel.x } else { &panel.y };
    let values = panel
        .series
        .iter()
        .flat_map(|s| {
            s.pts
                .iter()
                .map(move |p| if horizontal { p.0 } else { p.1 })
        })
        .chain(
            panel
                .guides
                .iter()
                .filter(|g| g.horizontal != horizontal)
                .map(|g| axis.to_coord(g.at)),
        )
        .filter(|v| v.is_finite());
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

fn resolve(axis: &Axis, extent: Option<(f64, f64)>, what: &str) -> Result<(f64, f64), FigureError> {
    if let Extent::Fixed(lo, hi) = axis.extent {
        return Ok((axis.to_coord(lo), axis.to_coord(hi)));
    }
    let (lo, hi) = extent.ok_or_else(|| FigureError::NoData(what.to_string()))?;
    let (lo, hi) = if hi - lo > 1e-12 * hi.abs().max(1.0) {
        (lo, hi)
    } else {
        let half = match axis.scale {
            Scale::Log => 0.5,
            Scale::Linear => 0.1 * lo.abs().max(1e-9),
        };
        (lo - half, hi + half)
    };
    Ok(match axis.extent {
        Extent::Tight => (lo, hi),
        _ => {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        }
    })
}

/// Grow the smaller range so that one unit has the same length in pixels on both axes.
fn equalise(x: (f64, f64), y: (f64, f64), w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
    let (sx, sy) = ((x.1 - x.0) / w, (y.1 - y.0) / h);
    let grow = |r: (f64, f64), span: f64| {
        let c = 0.5 * (r.0 + r.1);
        (c - 0.5 * span, c + 0.5 * span)
    };
    if sx > sy {
        (x, grow(y, sx * h))
    } else {
        (grow(x, sy * w), y)
    }
}

/// Major ticks, minor grid lines and the label text of a tick, for one axis in chart coordinates.
struct Ticks {
    major: Vec<f64>,
    minor: Vec<f64>,
    decimals: usize,
    log: bool,
    /// Labels of the ticks 0, 1, .. of a categorical axis.
    categories: Vec<String>,
}

impl Ticks {
    fn new(axis: &Axis, (lo, hi): (f64, f64)) -> Self {
        if !axis.categories.is_empty() {
            return Self {
                major: (0..axis.categories.len()).map(|k| k as f64).collect(),
                minor: Vec::new(),
                decimals: 0,
                log: false,
                categories: axis.categories.clone(),
            };
        }
        match axis.scale {
            Scale::Log => Self::log(lo, hi),
            Scale::Linear => Self::linear(lo, hi, axis.step),
        }
    }

    fn linear(lo: f64, hi: f64, step: Option<f64>) -> Self {
        let (step, minor_div) = match step {
            Some(s) => (s, 2.0),
            None => {
                let raw = (hi - lo) / 6.0;
                let mag = 10f64.powf(raw.log10().floor());
                let (m, div) = [(1.0, 5.0), (2.0, 4.0), (2.5, 5.0), (5.0, 5.0), (10.0, 5.0)]
                    .into_iter()
                    .find(|(m, _)| m * mag >= raw)
                    .unwrap_or((10.0, 5.0));
                (m * mag, div)
            }
        };
        let grid = |s: f64| -> Vec<f64> {
            let (k0, k1) = ((lo / s).ceil() as i64, (hi / s).floor() as i64);
            (k0..=k1).map(|k| k as f64 * s).collect()
        };
        let exponent = (step.log10() + 1e-9).floor();
        let mantissa = step / 10f64.powf(exponent);
        let decimals = (-exponent).max(0.0) as usize + usize::from((mantissa - 2.5).abs() < 1e-9);
        Self {
            major: grid(step),
            minor: grid(step / minor_div),
            decimals,
            log: false,
            categories: Vec::new(),
        }
    }

    fn log(lo: f64, hi: f64) -> Self {
        let (d0, d1) = (lo.floor() as i32, hi.ceil() as i32);
        let within = |v: &f64| *v >= lo - 1e-9 && *v <= hi + 1e-9;
        let at = |mantissas: &[f64]| -> Vec<f64> {
            (d0..=d1)
                .flat_map(|d| mantissas.iter().map(move |m| m.log10() + d as f64))
                .filter(within)
                .collect()
        };
        let decades = at(&[1.0]);
        let major = if decades.len() >= 2 {
            decades
        } else {
            at(&[1.0, 2.0, 5.0])
        };
        let minor = at(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        Self {
            major,
            minor,
            decimals: 0,
            log: true,
            categories: Vec::new(),
        }
    }

    fn label(&self, v: f64) -> String {
        if !self.categories.is_empty() {
            let k = v.round().max(0.0) as usize;
            self.categories.get(k).cloned().unwrap_or_default()
        } else if self.log {
            let x = 10f64.powf(v);
            if (1.0..1e6).contains(&x) {
                format!("{}", x.round())
            } else if (1e-4..1.0).contains(&x) {
                let digits = (-x.log10().floor()) as usize;
                format!("{:.*}", digits, x)
            } else {
                format!("1e{}", v.round())
            }
        } else {
            let s = format!("{:.*}", self.decimals, v);
            // no "-0"
            if s.trim_start_matches('-')
                .chars()
                .all(|c| c == '0' || c == '.')
            {
                s.trim_start_matches('-').to_string()
            } else {
                s
            }
        }
    }
}

/// Split a polyline at non-finite points into runs of finite points.
fn finite_runs(pts: &[(f64, f64)]) -> Vec<&[(f64, f64)]> {
    pts.split(|p| !(p.0.is_finite() && p.1.is_finite()))
        .filter(|r| !r.is_empty())
        .collect()
}

/// Keep the first, minimum, maximum and last point of each of `buckets` equal x-intervals,
/// so a long monotone-x run draws the same envelope with a few points per pixel column.
fn decimate(run: &[(f64, f64)], (x0, x1): (f64, f64), buckets: usize) -> Vec<(f64, f64)> {
    let sorted = run.windows(2).all(|w| w[0].0 <= w[1].0);
    if run.len() <= 4 * buckets || !sorted {
        return run.to_vec();
    }
    let bucket = |x: f64| (((x - x0) / (x1 - x0) * buckets as f64).floor() as i64).max(-1);
    let mut out = Vec::with_capacity(4 * buckets + 8);
    let mut start = 0;
    while start < run.len() {
        let b = bucket(run[start].0);
        let mut end = start + 1;
        while end < run.len() && bucket(run[end].0) == b {
            end += 1;
        }
        let chunk = &run[start..end];
        let (imin, imax) = chunk.iter().enumerate().fold((0, 0), |(a, b), (i, p)| {
            (
                if p.1 < chunk[a].1 { i } else { a },
                if p.1 > chunk[b].1 { i } else { b },
            )
        });
        let mut keep = [0, imin.min(imax), imin.max(imax), chunk.len() - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for i in keep {
            if i != last {
                out.push(chunk[i]);
                last = i;
            }
        }
        start = end;
    }
    out
}

/// Liang-Barsky clipping of the segment `p -> q` to the rectangle.
fn clip_segment(
    p: (f64, f64),
    q: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (den, num) in [
        (-dx, p.0 - x0),
        (dx, x1 - p.0),
        (-dy, p.1 - y0),
        (dy, y1 - p.1),
    ] {
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
        } else {
            let t = num / den;
            if den < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((
        (p.0 + t0 * dx, p.1 + t0 * dy),
        (p.0 + t1 * dx, p.1 + t1 * dy),
    ))
}

/// The visible pieces of a polyline inside the rectangle.
fn clip_polyline(run: &[(f64, f64)], xr: (f64, f64), yr: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut pieces = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in run.windows(2) {
        match clip_segment(w[0], w[1], xr, yr) {
            Some((a, b)) => {
                if current.last() != Some(&a) {
                    if current.len() > 1 {
                        pieces.push(std::mem::take(&mut current));
                    }
                    current.clear();
                    current.push(a);
                }
                current.push(b);
            }
            None => {
                if current.len() > 1 {
                    pieces.push(std::mem::take(&mut current));
                }
                current.clear();
            }
        }
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    marker: Marker,
    style: ShapeStyle,
) -> Result<(), FigureError> {
    let r = 5;
    match marker {
        Marker::Cross => area.draw(&Cross::new(at, r, style)),
        Marker::Circle => area.draw(&Circle::new(at, r, style)),
        Marker::Triangle => area.draw(&TriangleMarker::new(at, r + 1, style)),
        Marker::Dot => area.draw(&Circle::new(at, 3, style.filled())),
    }
    .map_err(draw_err)
}

fn draw_path<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pixels: Vec<(i32, i32)>,
    style: &Style,
) -> Result<(), FigureError> {
    let shape = style.shape();
    match style.dash {
        Dash::Solid => area.draw(&PathElement::new(pixels, shape)),
        Dash::Long => area.draw(&DashedPathElement::new(pixels, 10, 6, shape)),
        Dash::Short => area.draw(&DashedPathElement::new(pixels, 4, 4, shape)),
    }
    .map_err(draw_err)
}

/// Legend entries laid out in rows across the panel width; returns (row, x offset) per entry.
fn legend_layout<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    names: &[&str],
    width: u32,
) -> Result<Vec<(u32, u32)>, FigureError> {
    let mut out = Vec::with_capacity(names.len());
    let (mut row, mut x) = (0u32, Y_LABEL_AREA + MARGIN_L);
    for name in names {
        let (tw, _) = area
            .estimate_text_size(name, &TextStyle::from(font(LEGEND_FONT)))
            .map_err(draw_err)?;
        let entry = 36 + tw + 26;
        if x + entry > width && x > Y_LABEL_AREA + MARGIN_L {
            row += 1;
            x = Y_LABEL_AREA + MARGIN_L;
        }
        out.push((row, x));
        x += entry;
    }
    Ok(out)
}

/// Grid, frame, ticks, tick labels and axis titles of a panel whose plot rectangle is
/// `(ox, oy, width, height)` pixels.
fn draw_axes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    (xt, yt): (&Ticks, &Ticks),
    (xr, yr): ((f64, f64), (f64, f64)),
    (ox, oy, pw, ph): (i32, i32, i32, i32),
    to_px: &dyn Fn((f64, f64)) -> (i32, i32),
) -> Result<(), FigureError> {
    let line = |a: (i32, i32), b: (i32, i32), c: RGBColor| {
        area.draw(&PathElement::new(vec![a, b], c.stroke_width(1)))
            .map_err(draw_err)
    };
    let (bottom, right) = (oy + ph - 1, ox + pw - 1);
    let (light, major) = (RGBColor(236, 236, 236), RGBColor(200, 200, 200));
    // no vertical grid through the bars of a categorical axis
    let x_grid = if xt.categories.is_empty() {
        [&xt.minor[..], &xt.major[..]]
    } else {
        [&[][..], &[][..]]
    };
    for (vals, colour) in x_grid.into_iter().zip([light, major]) {
        for &v in vals.iter().filter(|v| **v >= xr.0 && **v <= xr.1) {
            let (x, _) = to_px((v, yr.0));
            line((x, oy), (x, bottom), colour)?;
        }
    }
    for (vals, colour) in [(&yt.minor, light), (&yt.major, major)] {
        for &v in vals.iter().filter(|v| **v >= yr.0 && **v <= yr.1) {
            let (_, y) = to_px((xr.0, v));
            line((ox, y), (right, y), colour)?;
        }
    }
    area.draw(&Rectangle::new(
        [(ox, oy), (right, bottom)],
        BLACK.stroke_width(1),
    ))
    .map_err(draw_err)?;
    let tick_style = TextStyle::from(font(TICK_FONT));
    for &v in xt
        .major
        .iter()
        .filter(|v| **v >= xr.0 - 1e-9 && **v <= xr.1 + 1e-9)
    {
        let (x, _) = to_px((v, yr.0));
        line((x, bottom), (x, bottom + 5), BLACK)?;
        area.draw(&Text::new(
            xt.label(v),
            (x, bottom + 8),
            tick_style.pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(draw_err)?;
    }
    for &v in yt
        .major
        .iter()
        .filter(|v| **v >= yr.0 - 1e-9 && **v <= yr.1 + 1e-9)
    {
        let (_, y) = to_px((xr.0, v));
        line((ox - 5, y), (ox, y), BLACK)?;
        area.draw(&Text::new(
            yt.label(v),
            (ox - 8, y),
            tick_style.pos(Pos::new(HPos::Right, VPos::Center)),
        ))
        .map_err(draw_err)?;
    }
    let desc = TextStyle::from(font(DESC_FONT));
    if let Some(l) = &panel.x.label {
        area.draw(&Text::new(
            l.clone(),
            (ox + pw / 2, bottom + X_LABEL_AREA as i32 - 4),
            desc.pos(Pos::new(HPos::Center, VPos::Bottom)),
        ))
        .map_err(draw_err)?;
    }
    if let Some(l) = &panel.y.label {
        area.draw(&Text::new(
            l.clone(),
            (MARGIN_L as i32 + 2, oy + ph / 2),
            desc.transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(draw_err)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), FigureError> {
    let (w, _) = area.dim_in_pixel();
    let mut rest = area.clone();
    if let Some(title) = &panel.title {
        let (top, below) = rest.split_vertically(PANEL_TITLE_H);
        let centre = Y_LABEL_AREA + MARGIN_L + (w - Y_LABEL_AREA - MARGIN_L - MARGIN_R) / 2;
        top.draw(&Text::new(
            title.clone(),
            (centre as i32, PANEL_TITLE_H as i32 / 2 + 2),
            TextStyle::from(font(DESC_FONT)).pos(Pos::new(HPos::Center, VPos::Center)),
        ))
        .map_err(draw_err)?;
        rest = below;
    }
    let named: Vec<&Series> = panel.series.iter().filter(|s| s.name.is_some()).collect();
    let names: Vec<&str> = named.iter().filter_map(|s| s.name.as_deref()).collect();
    let layout = legend_layout(area, &names, w)?;
    if let Some(rows) = layout.iter().map(|l| l.0 + 1).max() {
        let (top, below) = rest.split_vertically(rows * LEGEND_ROW_H);
        for (s, (row, x)) in named.iter().zip(&layout) {
            let y = (row * LEGEND_ROW_H + LEGEND_ROW_H / 2) as i32;
            let x = *x as i32;
            match s.mark {
                // at least 3 px, so that the colour of a thin curve reads in the legend
                Mark::Line => draw_path(
                    &top,
                    vec![(x, y), (x + 30, y)],
                    &Style {
                        width: s.style.width.max(3),
                        ..s.style
                    },
                )?,
                Mark::Points(m) | Mark::Stems(m) => {
                    draw_marker(&top, (x + 15, y), m, s.style.shape())?
                }
                Mark::Bars(_) => top
                    .draw(&Rectangle::new(
                        [(x + 6, y - 8), (x + 24, y + 8)],
                        s.style.colour().filled(),
                    ))
                    .map_err(draw_err)?,
            }
            top.draw(&Text::new(
                s.name.clone().unwrap_or_default(),
                (x + 36, y),
                TextStyle::from(font(LEGEND_FONT)).pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .map_err(draw_err)?;
        }
        rest = below;
    }

    let x_area = if panel.x.label.is_some() {
        X_LABEL_AREA
    } else {
        X_TICKS_ONLY_AREA
    };
    let title = panel.title.as_deref().unwrap_or("panel");
    let mut xr = resolve(&panel.x, data_extent(panel, true), title)?;
    let mut yr = resolve(&panel.y, data_extent(panel, false), title)?;
    if panel.equal_aspect {
        let (rw, rh) = rest.dim_in_pixel();
        let pw = rw.saturating_sub(Y_LABEL_AREA + MARGIN_L + MARGIN_R).max(1) as f64;
        let ph = rh.saturating_sub(x_area + MARGIN_T + MARGIN_B).max(1) as f64;
        (xr, yr) = equalise(xr, yr, pw, ph);
    }
    let (xt, yt) = (Ticks::new(&panel.x, xr), Ticks::new(&panel.y, yr));
    let (rw, rh) = rest.dim_in_pixel();
    let (ox, oy) = ((MARGIN_L + Y_LABEL_AREA) as i32, MARGIN_T as i32);
    let pw = rw.saturating_sub(MARGIN_L + Y_LABEL_AREA + MARGIN_R).max(2) as i32;
    let ph = rh.saturating_sub(MARGIN_T + x_area + MARGIN_B).max(2) as i32;
    let to_px = |p: (f64, f64)| -> (i32, i32) {
        let fx = (p.0 - xr.0) / (xr.1 - xr.0);
        let fy = (p.1 - yr.0) / (yr.1 - yr.0);
        (
            ox + (fx * (pw - 1) as f64).round() as i32,
            oy + ((1.0 - fy) * (ph - 1) as f64).round() as i32,
        )
    };
    draw_axes(&rest, panel, (&xt, &yt), (xr, yr), (ox, oy, pw, ph), &to_px)?;
    let canvas = rest.clone();
    for g in &panel.guides {
        let (a, b) = if g.horizontal {
            let y = panel.y.to_coord(g.at);
            ((xr.0, y), (xr.1, y))
        } else {
            let x = panel.x.to_coord(g.at);
            ((x, yr.0), (x, yr.1))
        };
        if let Some((a, b)) = clip_segment(a, b, xr, yr) {
            draw_path(&canvas, vec![to_px(a), to_px(b)], &GUIDE_STYLE)?;
            if let Some(label) = &g.label {
                let (anchor, at) = if g.horizontal {
                    let (x, y) = to_px(b);
                    (Pos::new(HPos::Right, VPos::Bottom), (x - 6, y - 4))
                } else {
                    let (x, y) = to_px(b);
                    (Pos::new(HPos::Left, VPos::Top), (x + 6, y + 6))
                };
                canvas
                    .draw(&Text::new(
                        label.clone(),
                        at,
                        TextStyle::from(font(LEGEND_FONT))
                            .color(&RGBColor(60, 60, 60))
                            .pos(anchor),
                    ))
                    .map_err(draw_err)?;
            }
        }
    }
    let buckets = pw as usize;
    let inside = |p: &(f64, f64)| {
        p.0 >= xr.0
            && p.0 <= xr.1
            && p.1 >= yr.0
            && p.1 <= yr.1
            && p.0.is_finite()
            && p.1.is_finite()
    };
    for s in &panel.series {
        match s.mark {
            Mark::Line => {
                for run in finite_runs(&s.pts) {
                    for piece in clip_polyline(&decimate(run, xr, buckets), xr, yr) {
                        let mut pixels: Vec<(i32, i32)> = piece.into_iter().map(to_px).collect();
                        pixels.dedup();
                        draw_path(&canvas, pixels, &s.style)?;
                    }
                }
            }
            Mark::Points(m) => {
                for p in s.pts.iter().filter(|p| inside(p)) {
                    draw_marker(&canvas, to_px(*p), m, s.style.shape())?;
                }
            }
            Mark::Stems(m) => {
                for p in s.pts.iter().filter(|p| inside(p)) {
                    let (x, y) = to_px(*p);
                    let (_, bottom) = to_px((p.0, yr.0));
                    canvas
                        .draw(&PathElement::new(
                            vec![(x, bottom), (x, y)],
                            s.style.shape(),
                        ))
                        .map_err(draw_err)?;
                    draw_marker(&canvas, (x, y), m, s.style.shape())?;
                }
            }
            Mark::Bars(width) => {
                let base = 0f64.clamp(yr.0, yr.1);
                let value_style = TextStyle::from(font(VALUE_FONT));
                for p in s.pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
                    let (x0, x1) = ((p.0 - 0.5 * width).max(xr.0), (p.0 + 0.5 * width).min(xr.1));
                    let top = p.1.clamp(yr.0, yr.1);
                    let (a, b) = (to_px((x0, base)), to_px((x1, top)));
                    canvas
                        .draw(&Rectangle::new([a, b], s.style.colour().filled()))
                        .map_err(draw_err)?;
                    // the value at the bar's end, where it fits the bar's width
                    let text = bar_value(p.1);
                    let (tw, _) = canvas
                        .estimate_text_size(&text, &value_style)
                        .map_err(draw_err)?;
                    if (tw as i32) < b.0 - a.0 {
                        let (vpos, dy) = if p.1 >= 0.0 {
                            (VPos::Bottom, -3)
                        } else {
                            (VPos::Top, 3)
                        };
                        canvas
                            .draw(&Text::new(
                                text,
                                ((a.0 + b.0) / 2, b.1 + dy),
                                value_style.pos(Pos::new(HPos::Center, vpos)),
                            ))
                            .map_err(draw_err)?;
                    }
                }
            }
        }
    }
    Ok(())
}

/// A bar's value label: three significant digits, at most two decimals.
fn bar_value(v: f64) -> String {
    let decimals = match v.abs() {
        a if a >= 100.0 => 0,
        a if a >= 10.0 => 1,
        _ => 2,
    };
    format!("{v:.decimals$}")
}

fn check_len(curve: &str, x_len: usize, y_len: usize) -> Result<(), FigureError> {
    if x_len == y_len {
        Ok(())
    } else {
        Err(FigureError::LengthMismatch {
            curve: curve.to_string(),
            x_len,
            y_len,
        })
    }
}

/// Phase in degrees, unwrapped along the sequence: every jump larger than 180 deg between
/// neighbours is removed by adding a multiple of 360 deg (the first value is in (-180, 180]).
pub fn unwrapped_phase_deg(response: &[Complex64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(response.len());
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    for h in response {
        let raw = h.arg().to_degrees();
        if let Some(p) = prev {
            let mut v = raw + offset;
            while v - p > 180.0 {
                offset -= 360.0;
                v -= 360.0;
            }
            while v - p < -180.0 {
                offset += 360.0;
                v += 360.0;
            }
            out.push(v);
            prev = Some(v);
        } else {
            out.push(raw);
            prev = Some(raw);
        }
    }
    out
}

/// Dynamic range shown on a dB axis below the largest value: deeper anti-resonances are clipped.
const DB_RANGE: f64 = 100.0;

/// FRF magnitude (dB, top row) and unwrapped phase (deg, bottom row) on a logarithmic
/// frequency axis, one column per panel (e.g. one per input, as in the paper's Fig. 3).
///
/// `magnitude_label` names the magnitude axis with its reference unit, e.g.
/// `"Magnitude (dB re 1 m/s/V)"`. The dB axis spans the data, at most 100 dB below the maximum.
pub fn frf_figure(
    title: &str,
    magnitude_label: &str,
    panels: &[FrfPanel],
) -> Result<Figure, FigureError> {
    if panels.is_empty() || panels.iter().any(|p| p.curves.is_empty()) {
        return Err(FigureError::NoData(format!("{title}: FRF figure")));
    }
    let mut mags = Vec::new();
    let mut phases = Vec::new();
    for (i, p) in panels.iter().enumerate() {
        let first = i == 0;
        let mut mag = Panel::new(
            Some(p.title),
            Axis::new(None, Scale::Log, Extent::Tight),
            Axis::new(
                first.then_some(magnitude_label),
                Scale::Linear,
                Extent::Padded,
            ),
        );
        let mut ph = Panel::new(
            None,
            Axis::new(Some("Frequency (Hz)"), Scale::Log, Extent::Tight),
            Axis::new(
                first.then_some("Phase (deg)"),
                Scale::Linear,
                Extent::Padded,
            ),
        );
        for c in &p.curves {
            check_len(c.name, c.freq_hz.len(), c.response.len())?;
            let db: Vec<f64> = c.response.iter().map(|h| 20.0 * h.norm().log10()).collect();
            let deg = unwrapped_phase_deg(c.response);
            mag.add(Some(c.name), c.style, Mark::Line, c.freq_hz, &db);
            ph.add(None, c.style, Mark::Line, c.freq_hz, &deg);
        }
        // dB range: the data, clipped to DB_RANGE below the maximum, padded to 10 dB
        let (lo, hi) = data_extent(&mag, false)
            .ok_or_else(|| FigureError::NoData(format!("{title}: {}", p.title)))?;
        let lo = lo.max(hi - DB_RANGE);
        mag.y.extent = Extent::Fixed(
            10.0 * (lo / 10.0 - 0.3).floor(),
            10.0 * (hi / 10.0 + 0.3).ceil(),
        );
        let (plo, phi) = data_extent(&ph, false).unwrap_or((-180.0, 180.0));
        // 90 deg times a power of two, at most 8 steps over the range
        let mut step = 90.0;
        while (phi - plo) / step > 8.0 {
            step *= 2.0;
        }
        ph.y.step = Some(step);
        mags.push(mag);
        phases.push(ph);
    }
    let cols = panels.len() as u32;
    Ok(Figure {
        title: Some(title.to_string()),
        width: (560 * cols).max(1100),
        rows: vec![
            Row {
                height: 440,
                panels: mags,
            },
            Row {
                height: 300,
                panels: phases,
            },
        ],
    })
}

/// Coherence (0..1) against frequency, several named curves, linear or logarithmic frequency axis.
pub fn coherence_figure(
    title: &str,
    curves: &[Curve],
    scale: Scale,
) -> Result<Figure, FigureError> {
    if curves.is_empty() {
        return Err(FigureError::NoData(format!("{title}: coherence figure")));
    }
    let mut p = Panel::new(
        None,
        Axis::new(Some("Frequency (Hz)"), scale, Extent::Tight),
        Axis::new(
            Some("Coherence (-)"),
            Scale::Linear,
            Extent::Fixed(0.0, 1.05),
        ),
    );
    p.y.step = Some(0.2);
    for c in curves {
        check_len(c.name, c.x.len(), c.y.len())?;
        p.add(Some(c.name), c.style, Mark::Line, c.x, c.y);
    }
    Ok(Figure {
        title: Some(title.to_string()),
        width: 1100,
        rows: vec![Row {
            height: 480,
            panels: vec![p],
        }],
    })
}

/// Stacked time responses sharing the time axis (seconds): one panel per [`TimePanel`], the
/// legend of each panel above it, optional `+-limit` lines.
///
/// Long records are dense oscillations at the figure's resolution, where dashes carry no
/// information: every curve is drawn solid, 1 px wide, in its style's colour.
pub fn time_figure(title: &str, panels: &[TimePanel]) -> Result<Figure, FigureError> {
    if panels.is_empty() || panels.iter().any(|p| p.curves.is_empty()) {
        return Err(FigureError::NoData(format!("{title}: time figure")));
    }
    let n = panels.len();
    let t_range = panels
        .iter()
        .flat_map(|p| p.curves.iter())
        .flat_map(|c| c.x.iter().copied())
        .filter(|t| t.is_finite())
        .fold(None, |acc: Option<(f64, f64)>, t| match acc {
            None => Some((t, t)),
            Some((a, b)) => Some((a.min(t), b.max(t))),
        })
        .ok_or_else(|| FigureError::NoData(format!("{title}: time figure")))?;
    let mut rows = Vec::with_capacity(n);
    for (i, tp) in panels.iter().enumerate() {
        let last = i + 1 == n;
        let mut p = Panel::new(
            None,
            Axis::new(
                last.then_some("Time (s)"),
                Scale::Linear,
                Extent::Fixed(t_range.0, t_range.1),
            ),
            Axis::new(Some(tp.ylabel), Scale::Linear, Extent::Padded),
        );
        for c in &tp.curves {
            check_len(c.name, c.x.len(), c.y.len())?;
            let style = Style {
                dash: Dash::Solid,
                width: 1,
                ..c.style
            };
            p.add(Some(c.name), style, Mark::Line, c.x, c.y);
        }
        if let Some((limit, label)) = tp.limit {
            p.guide(true, limit, Some(label));
            p.guide(true, -limit, None);
        }
        rows.push(Row {
            height: if last { 320 } else { 290 },
            panels: vec![p],
        });
    }
    Ok(Figure {
        title: Some(title.to_string()),
        width: 1200,
        rows,
    })
}

/// Stacked panels of curves `y(x)`, each with its own axes (e.g. a zoomed time window above a
/// statistic against frequency): the styles as given, the horizontal range the data's, the
/// vertical one padded. Non-positive values on a logarithmic axis are left out.
pub fn xy_figure(title: &str, panels: &[XyPanel]) -> Result<Figure, FigureError> {
    if panels.is_empty() || panels.iter().any(|p| p.curves.is_empty()) {
        return Err(FigureError::NoData(format!("{title}: figure")));
    }
    let mut rows = Vec::with_capacity(panels.len());
    for xp in panels {
        let mut p = Panel::new(
            xp.title,
            Axis::new(Some(xp.xlabel), xp.xscale, Extent::Tight),
            Axis::new(Some(xp.ylabel), xp.yscale, Extent::Padded),
        );
        for c in &xp.curves {
            check_len(c.name, c.x.len(), c.y.len())?;
            p.add(Some(c.name), c.style, Mark::Line, c.x, c.y);
        }
        for &at in &xp.vlines {
            p.guide(false, at, None);
        }
        rows.push(Row {
            height: 360,
            panels: vec![p],
        });
    }
    Ok(Figure {
        title: Some(title.to_string()),
        width: 1200,
        rows,
    })
}

/// Grouped bar charts, one panel per [`BarPanel`]: in each category the groups' bars side by
/// side in group order (together 80 % of the category's width, a bar at most 35 %), each value written at its
/// bar's end where it fits, the legend above the panel, a grey cross on the zero line where a
/// group has no value, the reference line dashed (a legend entry). The vertical range is the
/// data's, 0 and the reference included, padded by 12 % where value labels sit, else 5 %.
pub fn bar_figure(title: &str, panels: &[BarPanel]) -> Result<Figure, FigureError> {
    if panels.is_empty() || panels.iter().any(|p| p.groups.is_empty()) {
        return Err(FigureError::NoData(format!("{title}: bar figure")));
    }
    let mut rows = Vec::with_capacity(panels.len());
    for bp in panels {
        let n = bp.categories.len();
        let mut x = Axis::new(
            Some(bp.xlabel),
            Scale::Linear,
            Extent::Fixed(-0.5, n as f64 - 0.5),
        );
        x.categories = bp.categories.to_vec();
        // 0, the reference and every value, with room for the value labels at the bars' ends
        let (lo, hi) = bp
            .groups
            .iter()
            .flat_map(|g| g.values.iter().flatten())
            .chain(bp.reference.iter().map(|r| &r.0))
            .filter(|v| v.is_finite())
            .fold((0f64, 0f64), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
        // all zero: a unit range above 0
        let hi = if hi > lo { hi } else { lo + 1.0 };
        let span = hi - lo;
        let pad = |labelled: bool| if labelled { 0.12 * span } else { 0.05 * span };
        let extent = Extent::Fixed(lo - pad(lo < 0.0), hi + pad(hi > 0.0));
        let mut p = Panel::new(
            bp.title,
            x,
            Axis::new(Some(bp.ylabel), Scale::Linear, extent),
        );
        let groups = bp.groups.len() as f64;
        let width = (0.8 / groups).min(0.35);
        let mut missing = Vec::new();
        for (g, group) in bp.groups.iter().enumerate() {
            check_len(group.name, n, group.values.len())?;
            let xs: Vec<f64> = (0..n)
                .map(|k| k as f64 + (g as f64 + 0.5 - 0.5 * groups) * width)
                .collect();
            let ys: Vec<f64> = group.values.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
            missing.extend(
                xs.iter()
                    .zip(group.values)
                    .filter(|(_, v)| v.is_none())
                    .map(|(x, _)| *x),
            );
            p.add(Some(group.name), group.style, Mark::Bars(width), &xs, &ys);
        }
        if !missing.is_empty() {
            let grey = Style {
                width: 2,
                ..Style::nth(7)
            };
            let zeros = vec![0.0; missing.len()];
            p.add(
                Some(bp.missing),
                grey,
                Mark::Points(Marker::Cross),
                &missing,
                &zeros,
            );
        }
        // a legend entry drawn over the bars
        if let Some((at, label)) = bp.reference {
            let ends = [-0.5, n as f64 - 0.5];
            p.add(Some(label), GUIDE_STYLE, Mark::Line, &ends, &[at, at]);
        }
        rows.push(Row {
            height: 400,
            panels: vec![p],
        });
    }
    Ok(Figure {
        title: Some(title.to_string()),
        width: 1200,
        rows,
    })
}

/// Singular values (log scale) as stems against their index, the first `order` (the chosen
/// model order) in colour, the rest grey, with the cut marked.
pub fn singular_value_figure(
    title: &str,
    singular_values: &[f64],
    order: usize,
) -> Result<Figure, FigureError> {
    let n = singular_values.len();
    if n == 0 {
        return Err(FigureError::NoData(format!("{title}: singular values")));
    }
    if order == 0 || order > n {
        return Err(FigureError::BadParameter(format!(
            "{title}: order {order} must be in 1..={n}"
        )));
    }
    let mut p = Panel::new(
        None,
        Axis::new(
            Some("Index"),
            Scale::Linear,
            Extent::Fixed(0.3, n as f64 + 0.7),
        ),
        Axis::new(Some("Singular value (-)"), Scale::Log, Extent::Padded),
    );
    p.x.step = Some(if n <= 20 {
        1.0
    } else {
        (n as f64 / 10.0).ceil()
    });
    let idx: Vec<f64> = (1..=n).map(|i| i as f64).collect();
    let kept = format!("retained (order {order})");
    p.add(
        Some(&kept),
        Style::nth(1),
        Mark::Stems(Marker::Dot),
        &idx[..order],
        &singular_values[..order],
    );
    if order < n {
        p.add(
            Some("discarded"),
            Style::nth(7),
            Mark::Stems(Marker::Circle),
            &idx[order..],
            &singular_values[order..],
        );
    }
    p.guide(false, order as f64 + 0.5, Some(&format!("n = {order}")));
    Ok(Figure {
        title: Some(title.to_string()),
        width: 1000,
        rows: vec![Row {
            height: 520,
            panels: vec![p],
        }],
    })
}

/// Discrete-time poles of several named sets (markers: cross, circle, triangle, dot in set
/// order) with the unit circle, on equal axes. With `zoom = Some((centre, half_width))` a
/// second panel shows the square around `centre` (e.g. the lightly damped poles near `z = 1`).
pub fn pole_map_figure(
    title: &str,
    sets: &[PoleSet],
    zoom: Option<(Complex64, f64)>,
) -> Result<Figure, FigureError> {
    if sets.is_empty() || sets.iter().all(|s| s.poles.is_empty()) {
        return Err(FigureError::NoData(format!("{title}: pole map")));
    }
    let circle: Vec<(f64, f64)> = (0..=720)
        .map(|k| {
            let a = k as f64 * std::f64::consts::PI / 360.0;
            (a.cos(), a.sin())
        })
        .collect();
    let (cx, cy): (Vec<f64>, Vec<f64>) = circle.into_iter().unzip();
    let markers = [Marker::Cross, Marker::Circle, Marker::Triangle, Marker::Dot];
    let panel = |name: Option<&str>, x: (f64, f64), y: (f64, f64)| {
        let mut p = Panel::new(
            name,
            Axis::new(Some("Re z"), Scale::Linear, Extent::Fixed(x.0, x.1)),
            Axis::new(Some("Im z"), Scale::Linear, Extent::Fixed(y.0, y.1)),
        );
        p.equal_aspect = true;
        let grey = Style {
            rgb: (150, 150, 150),
            dash: Dash::Solid,
            width: 1,
        };
        p.add(None, grey, Mark::Line, &cx, &cy);
        for (i, s) in sets.iter().enumerate() {
            let (re, im): (Vec<f64>, Vec<f64>) = s.poles.iter().map(|z| (z.re, z.im)).unzip();
            p.add(
                Some(s.name),
                s.style,
                Mark::Points(markers[i % markers.len()]),
                &re,
                &im,
            );
        }
        p
    };
    let mut panels = vec![panel(
        zoom.is_some().then_some("unit circle"),
        (-1.15, 1.15),
        (-1.15, 1.15),
    )];
    if let Some((c, h)) = zoom {
        if !(h.is_finite() && h > 0.0 && c.re.is_finite() && c.im.is_finite()) {
            return Err(FigureError::BadParameter(format!(
                "{title}: zoom half width {h} must be finite and > 0"
            )));
        }
        panels.push(panel(
            Some("zoom"),
            (c.re - h, c.re + h),
            (c.im - h, c.im + h),
        ));
    }
    let cols = panels.len() as u32;
    Ok(Figure {
        title: Some(title.to_string()),
        width: 700 * cols,
        rows: vec![Row {
            height: 700,
            panels,
        }],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_is_unwrapped_across_the_branch_cut() {
        // a pure delay: the phase falls linearly far below -180 deg
        let h: Vec<Complex64> = (0..200)
            .map(|k| Complex64::from_polar(1.0, -0.1 * k as f64))
            .collect();
        let deg = unwrapped_phase_deg(&h);
        for (k, d) in deg.iter().enumerate() {
            assert!(
                (d + 0.1f64.to_degrees() * k as f64).abs() < 1e-9,
                "k={k}: {d}"
            );
        }
    }

    #[test]
    fn log_ticks_sit_on_decades_with_minor_lines_between() {
        let t = Ticks::log(0.0, 3.0);
        assert_eq!(t.major, vec![0.0, 1.0, 2.0, 3.0]);
        assert_eq!(t.minor.len(), 3 * 9 + 1);
        let labels: Vec<String> = t.major.iter().map(|v| t.label(*v)).collect();
        assert_eq!(labels, ["1", "10", "100", "1000"]);
        // less than two decades: 1-2-5 labels
        let t = Ticks::log(6f64.log10(), 25f64.log10());
        let labels: Vec<String> = t.major.iter().map(|v| t.label(*v)).collect();
        assert_eq!(labels, ["10", "20"]);
    }

    #[test]
    fn linear_ticks_have_round_steps_and_clean_labels() {
        let t = Ticks::linear(-0.022, 0.021, None);
        let labels: Vec<String> = t.major.iter().map(|v| t.label(*v)).collect();
        assert_eq!(labels, ["-0.02", "-0.01", "0.00", "0.01", "0.02"]);
        let t = Ticks::linear(-210.0, 210.0, None);
        assert_eq!(t.major, vec![-200.0, -100.0, 0.0, 100.0, 200.0]);
    }

    #[test]
    fn polylines_are_clipped_to_the_plot_rectangle() {
        let run = [(0.0, 0.0), (1.0, 2.0), (2.0, 0.0), (3.0, 0.5)];
        let pieces = clip_polyline(&run, (0.0, 3.0), (0.0, 1.0));
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0], vec![(0.0, 0.0), (0.5, 1.0)]);
        assert_eq!(pieces[1], vec![(1.5, 1.0), (2.0, 0.0), (3.0, 0.5)]);
        for p in pieces.iter().flatten() {
            assert!(p.1 >= 0.0 && p.1 <= 1.0);
        }
    }

    #[test]
    fn decimation_keeps_the_envelope() {
        let run: Vec<(f64, f64)> = (0..10_000)
            .map(|k| {
                (
                    k as f64,
                    if k % 2 == 0 { 1.0 } else { -1.0 } * (k as f64 / 10_000.0),
                )
            })
            .collect();
        let d = decimate(&run, (0.0, 9999.0), 100);
        assert!(d.len() <= 4 * 101);
        let max = d.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = d.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert_eq!((min, max), (-0.9999, 0.9998));
    }
}
