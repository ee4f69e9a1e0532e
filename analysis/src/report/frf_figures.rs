//! The frequency figures of a run set: closed-loop FRF and its coherence (disturbance ->
//! output), controller FRF (output -> actuators).

use super::traces::{controller_label, controller_style, mark_coincident, selected, COINCIDENT_DB};
use crate::figures::{
    coherence_figure, frf_figure, xy_figure, Curve, Dash, Figure, FigureError, FrfCurve, FrfPanel,
    Scale, Style, XyPanel,
};
use crate::runs::RunSet;
use avc_ident::spectral::FrfEstimate;
use num_complex::Complex64;

/// Lowest frequency of the FRF figures, Hz.
pub const FMIN_HZ: f64 = 1.0;

/// Responses of one channel pair of several estimates, from [`FMIN_HZ`] (or the excitation
/// band's lower end) on.
pub(super) struct Responses {
    labels: Vec<String>,
    styles: Vec<Style>,
    freqs: Vec<Vec<f64>>,
    h: Vec<Vec<Complex64>>,
    coh: Vec<Vec<f64>>,
}

impl Responses {
    pub(super) fn collect(
        set: &RunSet,
        estimates: &[(String, FrfEstimate)],
        controllers: &[&str],
        output: usize,
        fmax_hz: f64,
        min_coherence: f64,
    ) -> Self {
        // below the excitation band the estimates are noise
        let fmin_hz = set
            .manifest
            .excitation_hz
            .map_or(FMIN_HZ, |band| band.lo_hz().max(FMIN_HZ));
        let mut r = Responses {
            labels: Vec::new(),
            styles: Vec::new(),
            freqs: Vec::new(),
            h: Vec::new(),
            coh: Vec::new(),
        };
        for (i, name, _) in selected(set, controllers) {
            let Some((_, est)) = estimates.iter().find(|(n, _)| n == name) else {
                continue;
            };
            let f = est.frf.freqs_hz();
            let keep: Vec<usize> = (0..f.len())
                .filter(|&k| f[k] >= fmin_hz && f[k] <= fmax_hz)
                .collect();
            r.labels.push(controller_label(name));
            r.styles.push(Style {
                dash: Dash::Solid,
                ..controller_style(name, i)
            });
            r.freqs.push(keep.iter().map(|&k| f[k]).collect());
            let coh: Vec<f64> = keep
                .iter()
                .map(|&k| est.multiple_coherence[output][k])
                .collect();
            r.h.push(
                keep.iter()
                    .zip(&coh)
                    .map(|(&k, &c)| {
                        if c >= min_coherence {
                            est.frf.h()[k][(output, 0)]
                        } else {
                            Complex64::new(f64::NAN, f64::NAN)
                        }
                    })
                    .collect(),
            );
            r.coh.push(coh);
        }
        let db: Vec<Vec<f64>> =
            r.h.iter()
                .map(|h| h.iter().map(|v| 20.0 * v.norm().log10()).collect())
                .collect();
        let db: Vec<&[f64]> = db.iter().map(Vec::as_slice).collect();
        mark_coincident(&mut r.labels, &mut r.styles, &db, COINCIDENT_DB);
        r
    }

    pub(super) fn frf_curves(&self) -> Vec<FrfCurve<'_>> {
        (0..self.labels.len())
            .map(|i| FrfCurve {
                name: &self.labels[i],
                style: self.styles[i],
                freq_hz: &self.freqs[i],
                response: &self.h[i],
            })
            .collect()
    }
}

/// Closed-loop FRF disturbance -> output magnitude and phase of each selected run (paper
/// Fig. 12); `closed` from [`crate::evaluate::closed_loop_frfs`].
pub fn closed_loop_frf_figure(
    title: &str,
    set: &RunSet,
    closed: &[(String, FrfEstimate)],
    controllers: &[&str],
    fmax_hz: f64,
) -> Result<Figure, FigureError> {
    let m = &set.manifest;
    let r = Responses::collect(set, closed, controllers, 0, fmax_hz, 0.0);
    let panel_title = format!("{} / {}", m.output, m.disturbance);
    frf_figure(
        title,
        if m.output == "ldv" && m.disturbance == "shaker" {
            "Magnitude (dB re 1 m/s per N)"
        } else {
            "Magnitude (dB)"
        },
        &[FrfPanel {
            title: &panel_title,
            curves: r.frf_curves(),
        }],
    )
}

/// Coherence of the closed-loop FRF estimates (paper Fig. 13) on a logarithmic frequency axis;
/// with `zoom_hz`, a second panel shows that band on a linear axis (the paper's 14–18 Hz
/// subplot around the first mode).
pub fn closed_loop_coherence_figure(
    title: &str,
    set: &RunSet,
    closed: &[(String, FrfEstimate)],
    controllers: &[&str],
    fmax_hz: f64,
    zoom_hz: Option<(f64, f64)>,
) -> Result<Figure, FigureError> {
    let r = Responses::collect(set, closed, controllers, 0, fmax_hz, 0.0);
    let curves: Vec<Curve> = (0..r.labels.len())
        .map(|i| Curve {
            name: &r.labels[i],
            style: Style {
                width: r.styles[i].width.min(2),
                ..r.styles[i]
            },
            x: &r.freqs[i],
            y: &r.coh[i],
        })
        .collect();
    let Some((z0, z1)) = zoom_hz else {
        return coherence_figure(title, &curves, Scale::Log);
    };
    let zoomed: Vec<(Vec<f64>, Vec<f64>)> = curves
        .iter()
        .map(|c| {
            c.x.iter()
                .zip(c.y)
                .filter(|(f, _)| (z0..=z1).contains(*f))
                .map(|(f, g)| (*f, *g))
                .unzip()
        })
        .collect();
    let zoom_curves: Vec<Curve> = curves
        .iter()
        .zip(&zoomed)
        .map(|(c, (x, y))| Curve {
            x,
            y,
            style: Style {
                width: 2,
                ..c.style
            },
            ..*c
        })
        .collect();
    let full_title = format!(
        "(a) {:.0}–{fmax_hz:.0} Hz",
        r.freqs
            .first()
            .and_then(|f| f.first())
            .copied()
            .unwrap_or(FMIN_HZ)
    );
    let zoom_title = format!("(b) zoom {z0}–{z1} Hz (around the first mode)");
    xy_figure(
        title,
        &[
            XyPanel {
                title: Some(&full_title),
                xlabel: "Frequency (Hz)",
                xscale: Scale::Log,
                ylabel: "Coherence (-)",
                yscale: Scale::Linear,
                curves,
                vlines: vec![z0, z1],
            },
            XyPanel {
                title: Some(&zoom_title),
                xlabel: "Frequency (Hz)",
                xscale: Scale::Linear,
                ylabel: "Coherence (-)",
                yscale: Scale::Linear,
                curves: zoom_curves,
                vlines: Vec::new(),
            },
        ],
    )
}

/// Lines of a controller FRF drawn only where the coherence output -> actuator reaches this
/// (0.5 still left islands of the LQG's estimate above 300 Hz whose phase unwrapped by turns):
/// above the band where the output is at the sensor's noise floor the H2 estimate is noise, and
/// its unwrapped phase would wander over thousands of degrees.
pub const CONTROLLER_FRF_MIN_COHERENCE: f64 = 0.7;

/// The controllers' FRF output -> each actuator (one column per actuator, paper Fig. 14),
/// drawn where the coherence is at least [`CONTROLLER_FRF_MIN_COHERENCE`] (gaps elsewhere);
/// `controller` from [`crate::evaluate::controller_frfs`].
pub fn controller_frf_figure(
    title: &str,
    set: &RunSet,
    controller: &[(String, FrfEstimate)],
    controllers: &[&str],
    fmax_hz: f64,
) -> Result<Figure, FigureError> {
    let m = &set.manifest;
    let per_actuator: Vec<Responses> = (0..m.actuators.len())
        .map(|j| {
            Responses::collect(
                set,
                controller,
                controllers,
                j,
                fmax_hz,
                CONTROLLER_FRF_MIN_COHERENCE,
            )
        })
        .collect();
    let titles: Vec<String> = m
        .actuators
        .iter()
        .map(|a| format!("{a} / {}", m.output))
        .collect();
    let panels: Vec<FrfPanel> = per_actuator
        .iter()
        .zip(&titles)
        .map(|(r, t)| FrfPanel {
            title: t,
            curves: r.frf_curves(),
        })
        .collect();
    let ylabel = if m.output == "ldv" {
        "Magnitude (dB re 1 V at the actuator per m/s)"
    } else {
        "Magnitude (dB)"
    };
    frf_figure(title, ylabel, &panels)
}
