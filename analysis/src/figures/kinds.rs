//! The figure kinds: FRF (magnitude and phase), coherence, time responses, xy panels, bar
//! charts, singular values, pole maps.

use super::geometry::data_extent;
use super::render::*;
use super::spec::*;
use num_complex::Complex64;

pub(super) fn check_len(curve: &str, x_len: usize, y_len: usize) -> Result<(), FigureError> {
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
pub(super) const DB_RANGE: f64 = 100.0;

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
