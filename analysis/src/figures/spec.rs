//! What a figure is made of: the data the primitives take (curves, panels, styles) and the
//! figure model they build (rows of panels with axes, series and guide lines).

use avc_ident::fsio::WriteError;
use num_complex::Complex64;
use plotters::prelude::*;
use std::path::PathBuf;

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
pub(super) const PALETTE: [(u8, u8, u8); 8] = [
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
    /// each controller a fixed index so it looks the same in every figure. Black (index 0, the
    /// reference curve: the open loop) is not repeated: past the palette the colours cycle over
    /// the other seven.
    pub fn nth(i: usize) -> Self {
        let dash = [Dash::Solid, Dash::Long, Dash::Short][i % 3];
        let n = PALETTE.len();
        let colour = if i < n { i } else { 1 + (i - n) % (n - 1) };
        Self {
            rgb: PALETTE[colour],
            dash,
            width: 2,
        }
    }

    pub(super) fn colour(&self) -> RGBColor {
        RGBColor(self.rgb.0, self.rgb.1, self.rgb.2)
    }

    pub(super) fn shape(&self) -> ShapeStyle {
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
pub(super) enum Extent {
    /// Data range padded by 5 % (and guide lines included).
    Padded,
    /// Exactly the data range.
    Tight,
    Fixed(f64, f64),
}

#[derive(Clone, Debug)]
pub(super) struct Axis {
    pub(super) label: Option<String>,
    pub(super) scale: Scale,
    pub(super) extent: Extent,
    /// Major tick spacing (linear axes); `None`: chosen from the range.
    pub(super) step: Option<f64>,
    /// Category names of a categorical axis: ticks at 0, 1, .. labelled with them (empty: a
    /// numeric axis).
    pub(super) categories: Vec<String>,
}

impl Axis {
    pub(super) fn new(label: Option<&str>, scale: Scale, extent: Extent) -> Self {
        Self {
            label: label.map(str::to_string),
            scale,
            extent,
            step: None,
            categories: Vec::new(),
        }
    }
    pub(super) fn to_coord(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => v,
            Scale::Log if v > 0.0 => v.log10(),
            Scale::Log => f64::NAN,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Marker {
    Cross,
    Circle,
    Triangle,
    Dot,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Mark {
    Line,
    Points(Marker),
    Stems(Marker),
    /// Filled bars from 0 to each point, `width` wide in chart units, centred on the point.
    Bars(f64),
}

#[derive(Clone, Debug)]
pub(super) struct Series {
    pub(super) name: Option<String>,
    pub(super) style: Style,
    pub(super) mark: Mark,
    /// Points in chart coordinates (log10 of the value on logarithmic axes).
    pub(super) pts: Vec<(f64, f64)>,
}

#[derive(Clone, Debug)]
pub(super) struct Guide {
    pub(super) horizontal: bool,
    /// Position in data units.
    pub(super) at: f64,
    pub(super) label: Option<String>,
}

#[derive(Clone, Debug)]
pub(super) struct Panel {
    pub(super) title: Option<String>,
    pub(super) x: Axis,
    pub(super) y: Axis,
    pub(super) series: Vec<Series>,
    pub(super) guides: Vec<Guide>,
    pub(super) equal_aspect: bool,
}

impl Panel {
    pub(super) fn new(title: Option<&str>, x: Axis, y: Axis) -> Self {
        Self {
            title: title.map(str::to_string),
            x,
            y,
            series: Vec::new(),
            guides: Vec::new(),
            equal_aspect: false,
        }
    }

    pub(super) fn add(
        &mut self,
        name: Option<&str>,
        style: Style,
        mark: Mark,
        x: &[f64],
        y: &[f64],
    ) {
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

    pub(super) fn guide(&mut self, horizontal: bool, at: f64, label: Option<&str>) {
        self.guides.push(Guide {
            horizontal,
            at,
            label: label.map(str::to_string),
        });
    }
}

#[derive(Clone, Debug)]
pub(super) struct Row {
    pub(super) height: u32,
    pub(super) panels: Vec<Panel>,
}

/// A rendered-on-demand figure: a title and rows of panels. Build one with a primitive
/// ([`frf_figure`], [`coherence_figure`], [`time_figure`], [`singular_value_figure`],
/// [`pole_map_figure`], [`bar_figure`]) and write it with [`Figure::save`].
#[derive(Clone, Debug)]
pub struct Figure {
    pub(super) title: Option<String>,
    pub(super) width: u32,
    pub(super) rows: Vec<Row>,
}

/// The two files written by [`Figure::save`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FigureFiles {
    pub png: PathBuf,
    pub svg: PathBuf,
}
