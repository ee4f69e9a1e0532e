//! A frequency band: the one type every crate, the CLI and the Python package use for "the lines
//! from `lo` to `hi` Hz".
//!
//! **Conventions.** A [`Band`] is the closed interval `[lo_hz, hi_hz]`: `0 <= lo_hz <= hi_hz`,
//! `lo_hz` finite. `lo_hz == hi_hz` is allowed (one line, e.g. `avc identify --fmin 100 --fmax
//! 100`); a caller that needs a band of positive width (an excitation, a judged band) checks
//! [`Band::width`]. The upper end may be open (`hi_hz = +inf`, [`Band::above`]): "up to the last
//! line", which is what an omitted `--fmax` means; [`Band::new`] takes two finite edges. A band
//! is checked once, where it enters (CLI argument, JSON or TOML field), and trusted after.
//!
//! **JSON.** The array `[lo_hz, hi_hz]` (the shape the `(f64, f64)` tuples of earlier versions
//! wrote, so existing files read as before), `null` for an open upper end; a file's band is
//! checked as it is read. **Text** ([`std::str::FromStr`]): `LO:HI` in Hz, e.g. `5:800`.
//! **Display**: `5–800 Hz` (`5 Hz and above` for an open band).

use std::fmt;

/// A frequency band `[lo_hz, hi_hz]` in Hz (module documentation: the conventions).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "BandJson", into = "BandJson")]
pub struct Band {
    lo_hz: f64,
    hi_hz: f64,
}

/// Why a band is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BandError {
    /// An edge is NaN or infinite (the upper edge may be open only through [`Band::above`]).
    #[error("band {lo_hz}:{hi_hz} Hz: the edges must be finite numbers")]
    NotFinite { lo_hz: f64, hi_hz: f64 },
    /// The lower edge is below 0 Hz.
    #[error("band {lo_hz}:{hi_hz} Hz: the lower edge must be >= 0 Hz")]
    Negative { lo_hz: f64, hi_hz: f64 },
    /// The edges are the wrong way round.
    #[error("band {lo_hz}:{hi_hz} Hz: the lower edge is above the upper one")]
    Reversed { lo_hz: f64, hi_hz: f64 },
    /// Text that is not `LO:HI`.
    #[error("band `{0}`: expected LO:HI in Hz, e.g. 5:800")]
    Syntax(String),
}

impl Band {
    /// Every frequency: `[0, +inf)`.
    pub const ALL: Band = Band {
        lo_hz: 0.0,
        hi_hz: f64::INFINITY,
    };

    /// The band `[lo_hz, hi_hz]`: both finite, `0 <= lo_hz <= hi_hz`.
    pub fn new(lo_hz: f64, hi_hz: f64) -> Result<Band, BandError> {
        if !lo_hz.is_finite() || !hi_hz.is_finite() {
            return Err(BandError::NotFinite { lo_hz, hi_hz });
        }
        Self::checked(lo_hz, hi_hz)
    }

    /// The open band `[lo_hz, +inf)`: `lo_hz` finite and `>= 0`.
    pub fn above(lo_hz: f64) -> Result<Band, BandError> {
        if !lo_hz.is_finite() {
            return Err(BandError::NotFinite {
                lo_hz,
                hi_hz: f64::INFINITY,
            });
        }
        Self::checked(lo_hz, f64::INFINITY)
    }

    /// The band of optional edges, as the front ends' `--fmin`/`--fmax` give them: no lower edge
    /// is 0 Hz, no upper edge an open band.
    pub fn from_limits(lo_hz: Option<f64>, hi_hz: Option<f64>) -> Result<Band, BandError> {
        let lo_hz = lo_hz.unwrap_or(0.0);
        match hi_hz {
            Some(hi_hz) => Self::new(lo_hz, hi_hz),
            None => Self::above(lo_hz),
        }
    }

    /// A band known at compile time (a constant of the code, not input): `lo_hz <= hi_hz`, both
    /// finite and non-negative, checked when the constant is evaluated.
    pub const fn constant(lo_hz: f64, hi_hz: f64) -> Band {
        assert!(lo_hz >= 0.0 && lo_hz <= hi_hz && hi_hz < f64::INFINITY);
        Band { lo_hz, hi_hz }
    }

    fn checked(lo_hz: f64, hi_hz: f64) -> Result<Band, BandError> {
        if lo_hz < 0.0 {
            Err(BandError::Negative { lo_hz, hi_hz })
        } else if lo_hz > hi_hz {
            Err(BandError::Reversed { lo_hz, hi_hz })
        } else {
            Ok(Band { lo_hz, hi_hz })
        }
    }

    /// The lower edge, Hz.
    pub fn lo_hz(&self) -> f64 {
        self.lo_hz
    }

    /// The upper edge, Hz (`+inf` for an open band).
    pub fn hi_hz(&self) -> f64 {
        self.hi_hz
    }

    /// Whether the upper end is open.
    pub fn is_open(&self) -> bool {
        self.hi_hz.is_infinite()
    }

    /// Whether `lo_hz <= f_hz <= hi_hz` (both edges belong to the band).
    pub fn contains(&self, f_hz: f64) -> bool {
        (self.lo_hz..=self.hi_hz).contains(&f_hz)
    }

    /// `hi_hz - lo_hz` (0 for a single line, `+inf` for an open band).
    pub fn width(&self) -> f64 {
        self.hi_hz - self.lo_hz
    }

    /// The frequencies in both bands, `None` when they share none.
    pub fn intersection(&self, other: Band) -> Option<Band> {
        Self::checked(self.lo_hz.max(other.lo_hz), self.hi_hz.min(other.hi_hz)).ok()
    }

    /// The indices of the lines of `freqs_hz` (increasing) inside the band: a range, empty when
    /// the band holds no line.
    pub fn lines(&self, freqs_hz: &[f64]) -> std::ops::Range<usize> {
        let lo = freqs_hz.partition_point(|&f| f < self.lo_hz);
        let hi = freqs_hz.partition_point(|&f| f <= self.hi_hz);
        lo..hi.max(lo)
    }

    /// The DFT bins `k` (spacing `df_hz`, at most `last`) with `k df_hz` inside the band, DC (`k =
    /// 0`) left out: a range, empty when the band holds no such bin.
    pub fn bins(&self, df_hz: f64, last: usize) -> std::ops::Range<usize> {
        let lo = ((self.lo_hz / df_hz).ceil().max(1.0)) as usize;
        let hi = ((self.hi_hz / df_hz).floor() as usize).min(last);
        lo..(hi + 1).max(lo)
    }
}

impl fmt::Display for Band {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_open() {
            write!(f, "{} Hz and above", self.lo_hz)
        } else {
            write!(f, "{}–{} Hz", self.lo_hz, self.hi_hz)
        }
    }
}

impl std::str::FromStr for Band {
    type Err = BandError;

    /// `LO:HI` in Hz, e.g. `0:800`, checked as [`Band::new`].
    fn from_str(text: &str) -> Result<Band, BandError> {
        let syntax = || BandError::Syntax(text.to_string());
        let (a, b) = text.split_once(':').ok_or_else(syntax)?;
        let lo = a.trim().parse::<f64>().map_err(|_| syntax())?;
        let hi = b.trim().parse::<f64>().map_err(|_| syntax())?;
        Band::new(lo, hi)
    }
}

/// The JSON shape of a band: `[lo_hz, hi_hz]`, `null` for an open upper end.
#[derive(serde::Serialize, serde::Deserialize)]
struct BandJson(f64, Option<f64>);

impl From<Band> for BandJson {
    fn from(b: Band) -> BandJson {
        BandJson(b.lo_hz, (!b.is_open()).then_some(b.hi_hz))
    }
}

impl TryFrom<BandJson> for Band {
    type Error = BandError;

    fn try_from(BandJson(lo, hi): BandJson) -> Result<Band, BandError> {
        Band::from_limits(Some(lo), hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bad_band_is_a_named_error() {
        let nan = f64::NAN;
        assert!(matches!(
            Band::new(nan, 1.0),
            Err(BandError::NotFinite { .. })
        ));
        assert!(matches!(
            Band::new(1.0, nan),
            Err(BandError::NotFinite { .. })
        ));
        assert!(matches!(
            Band::new(1.0, f64::INFINITY),
            Err(BandError::NotFinite { .. })
        ));
        assert!(matches!(Band::above(nan), Err(BandError::NotFinite { .. })));
        assert!(matches!(
            Band::above(f64::INFINITY),
            Err(BandError::NotFinite { .. })
        ));
        assert!(matches!(
            Band::new(-1.0, 10.0),
            Err(BandError::Negative { .. })
        ));
        assert!(matches!(Band::above(-0.5), Err(BandError::Negative { .. })));
        assert!(matches!(
            Band::new(300.0, 100.0),
            Err(BandError::Reversed { .. })
        ));
        for text in ["800", "a:b", "1:", ":5", ""] {
            assert!(
                matches!(text.parse::<Band>(), Err(BandError::Syntax(_))),
                "{text}"
            );
        }
        assert!(matches!(
            "300:100".parse::<Band>(),
            Err(BandError::Reversed { .. })
        ));
        assert!(matches!(
            "nan:100".parse::<Band>(),
            Err(BandError::NotFinite { .. })
        ));
        assert_eq!(
            Band::new(300.0, 100.0).unwrap_err().to_string(),
            "band 300:100 Hz: the lower edge is above the upper one"
        );
    }

    #[test]
    fn accessors_contains_width_and_display() {
        let b = Band::new(5.0, 800.0).unwrap();
        assert_eq!((b.lo_hz(), b.hi_hz(), b.width()), (5.0, 800.0, 795.0));
        assert!(b.contains(5.0) && b.contains(800.0) && b.contains(100.0));
        assert!(!b.contains(4.999) && !b.contains(800.001) && !b.contains(f64::NAN));
        assert_eq!(b.to_string(), "5–800 Hz");
        assert_eq!("5:800".parse::<Band>(), Ok(b));
        // one line
        let one = Band::new(100.0, 100.0).unwrap();
        assert_eq!(one.width(), 0.0);
        assert!(one.contains(100.0));
        // open
        let open = Band::from_limits(Some(1.0), None).unwrap();
        assert!(open.is_open() && open.contains(1e12) && !open.contains(0.5));
        assert_eq!(open.to_string(), "1 Hz and above");
        assert_eq!(Band::from_limits(None, None), Ok(Band::ALL));
        assert_eq!(Band::constant(40.0, 250.0), Band::new(40.0, 250.0).unwrap());
    }

    #[test]
    fn intersections_lines_and_bins() {
        let b = Band::new(5.0, 800.0).unwrap();
        assert_eq!(
            b.intersection(Band::new(0.125, 499.0).unwrap()),
            Band::new(5.0, 499.0).ok()
        );
        assert_eq!(b.intersection(Band::ALL), Some(b));
        assert_eq!(b.intersection(Band::new(900.0, 1000.0).unwrap()), None);
        let f = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(Band::new(1.0, 3.0).unwrap().lines(&f), 1..4);
        assert_eq!(Band::new(1.5, 1.7).unwrap().lines(&f), 2..2);
        assert_eq!(Band::above(2.5).unwrap().lines(&f), 3..5);
        assert_eq!(Band::new(10.0, 20.0).unwrap().lines(&f), 5..5);
        // DC never; the last bin caps an open band
        assert_eq!(Band::ALL.bins(0.5, 100), 1..101);
        assert_eq!(Band::new(1.2, 2.0).unwrap().bins(0.5, 100), 3..5);
        assert!(Band::new(1.1, 1.2).unwrap().bins(0.5, 100).is_empty());
        assert!(Band::new(80.0, 90.0).unwrap().bins(0.5, 100).is_empty());
    }

    #[test]
    fn json_is_an_array_checked_on_reading() {
        let b = Band::new(5.0, 800.0).unwrap();
        let json = serde_json::to_string(&b).unwrap();
        assert_eq!(json, "[5.0,800.0]");
        assert_eq!(serde_json::from_str::<Band>(&json).unwrap(), b);
        let open = Band::above(1.0).unwrap();
        let json = serde_json::to_string(&open).unwrap();
        assert_eq!(json, "[1.0,null]");
        assert_eq!(serde_json::from_str::<Band>(&json).unwrap(), open);
        // the tuples of earlier files read as bands
        let old = serde_json::to_string(&(0.125, 499.0)).unwrap();
        assert_eq!(
            serde_json::from_str::<Band>(&old).unwrap(),
            Band::new(0.125, 499.0).unwrap()
        );
        for bad in [
            "[300.0,100.0]",
            "[-1.0,5.0]",
            "[null,5.0]",
            "[1.0]",
            "{\"lo\":1}",
        ] {
            assert!(serde_json::from_str::<Band>(bad).is_err(), "{bad}");
        }
        let e = serde_json::from_str::<Band>("[300.0,100.0]").unwrap_err();
        assert!(e.to_string().contains("lower edge is above"), "{e}");
    }
}
