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

mod geometry;
mod kinds;
mod render;
mod spec;
#[cfg(test)]
mod tests;
mod ticks;

pub use kinds::{
    bar_figure, coherence_figure, frf_figure, pole_map_figure, singular_value_figure, time_figure,
    unwrapped_phase_deg, xy_figure,
};
pub use spec::{
    BarGroup, BarPanel, Curve, Dash, Figure, FigureError, FigureFiles, FrfCurve, FrfPanel, PoleSet,
    Scale, Style, TimePanel, XyPanel,
};
