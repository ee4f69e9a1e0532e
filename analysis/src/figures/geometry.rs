//! Geometry in chart coordinates: data extents, axis ranges, equal aspect, finite runs,
//! decimation to the pixel grid and clipping to the plot rectangle.

use super::spec::{Axis, Extent, FigureError, Panel, Scale};

/// Finite extent of the chart coordinates along one axis.
pub(super) fn data_extent(panel: &Panel, horizontal: bool) -> Option<(f64, f64)> {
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

pub(super) fn resolve(
    axis: &Axis,
    extent: Option<(f64, f64)>,
    what: &str,
) -> Result<(f64, f64), FigureError> {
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
pub(super) fn equalise(x: (f64, f64), y: (f64, f64), w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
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

/// Split a polyline at non-finite points into runs of finite points.
pub(super) fn finite_runs(pts: &[(f64, f64)]) -> Vec<&[(f64, f64)]> {
    pts.split(|p| !(p.0.is_finite() && p.1.is_finite()))
        .filter(|r| !r.is_empty())
        .collect()
}

/// Keep the first, minimum, maximum and last point of each of `buckets` equal x-intervals,
/// so a long monotone-x run draws the same envelope with a few points per pixel column.
pub(super) fn decimate(
    run: &[(f64, f64)],
    (x0, x1): (f64, f64),
    buckets: usize,
) -> Vec<(f64, f64)> {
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
pub(super) fn clip_segment(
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
pub(super) fn clip_polyline(
    run: &[(f64, f64)],
    xr: (f64, f64),
    yr: (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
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
