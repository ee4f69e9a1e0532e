//! Drawing a [`Figure`] with plotters: the embedded font, the layout, axes, series, legends,
//! and the PNG and SVG encodings.

use super::geometry::*;
use super::spec::*;
use super::ticks::Ticks;
use avc_ident::fsio::write_atomic;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;
use std::path::Path;
use std::sync::OnceLock;

pub(super) const FONT: &str = "sans-serif";
pub(super) static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

pub(super) fn ensure_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    ok.then_some(()).ok_or(FigureError::Font)
}

pub(super) fn draw_err<E: std::error::Error + Send + Sync>(
    e: DrawingAreaErrorKind<E>,
) -> FigureError {
    FigureError::Draw(e.to_string())
}

pub(super) const TITLE_H: u32 = 44;
pub(super) const PANEL_TITLE_H: u32 = 28;
pub(super) const LEGEND_ROW_H: u32 = 26;
pub(super) const Y_LABEL_AREA: u32 = 86;
pub(super) const X_LABEL_AREA: u32 = 56;
pub(super) const X_TICKS_ONLY_AREA: u32 = 32;
pub(super) const MARGIN_L: u32 = 8;
pub(super) const MARGIN_R: u32 = 28;
pub(super) const MARGIN_T: u32 = 6;
pub(super) const MARGIN_B: u32 = 6;
pub(super) const TICK_FONT: f64 = 16.0;
pub(super) const VALUE_FONT: f64 = 14.0;
/// Guide and reference lines: thin, dashed, dark grey.
pub(super) const GUIDE_STYLE: Style = Style {
    rgb: (90, 90, 90),
    dash: Dash::Long,
    width: 1,
};
pub(super) const DESC_FONT: f64 = 18.0;
pub(super) const LEGEND_FONT: f64 = 16.0;

pub(super) fn font(size: f64) -> FontDesc<'static> {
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

    pub(super) fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), FigureError> {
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

pub(super) fn draw_marker<DB: DrawingBackend>(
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

pub(super) fn draw_path<DB: DrawingBackend>(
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
pub(super) fn legend_layout<DB: DrawingBackend>(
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
pub(super) fn draw_axes<DB: DrawingBackend>(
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

pub(super) fn draw_panel<DB: DrawingBackend>(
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
pub(super) fn bar_value(v: f64) -> String {
    let decimals = match v.abs() {
        a if a >= 100.0 => 0,
        a if a >= 10.0 => 1,
        _ => 2,
    };
    format!("{v:.decimals$}")
}
