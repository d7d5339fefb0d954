//! Colour maps: viridis for functions, a diverging blue-white-red map for signed values, a qualitative
//! palette for regions and for several series in one plot.
//!
//! A colour is `[r, g, b]` in sRGB bytes ([`Rgb`]). A continuous map takes `t` in `[0, 1]` (clamped)
//! and interpolates linearly (in sRGB, as matplotlib's `LinearSegmentedColormap` does) between
//! published samples:
//! - **viridis** (van der Walt and Smith, matplotlib's default; the data are CC0): 33 of its 256
//!   entries (every 8th and the last); the linear interpolation is within 1.7/255 of the full table.
//! - **diverging**: ColorBrewer's 11-class RdBu reversed (blue for negative, white `#f7f7f7` at 0, red
//!   for positive), matplotlib's `RdBu_r`. With [`ValueRange::Symmetric`] the value 0 is at the centre.
//! - **qualitative**: Tableau's ten colours (matplotlib's `tab10`), cycled.

use crate::RenderError;

/// An sRGB colour, one byte per channel.
pub type Rgb = [u8; 3];

/// `(t, r, g, b)` knots of viridis: entries `0, 8, ..., 248, 255` of matplotlib's 256-entry table.
const VIRIDIS: [(f64, [f64; 3]); 33] = [
    (0.0 / 255.0, [0.267004, 0.004874, 0.329415]),
    (8.0 / 255.0, [0.277018, 0.050344, 0.375715]),
    (16.0 / 255.0, [0.282327, 0.094955, 0.417331]),
    (24.0 / 255.0, [0.282884, 0.135920, 0.453427]),
    (32.0 / 255.0, [0.278826, 0.175490, 0.483397]),
    (40.0 / 255.0, [0.270595, 0.214069, 0.507052]),
    (48.0 / 255.0, [0.258965, 0.251537, 0.524736]),
    (56.0 / 255.0, [0.244972, 0.287675, 0.537260]),
    (64.0 / 255.0, [0.229739, 0.322361, 0.545706]),
    (72.0 / 255.0, [0.214298, 0.355619, 0.551184]),
    (80.0 / 255.0, [0.199430, 0.387607, 0.554642]),
    (88.0 / 255.0, [0.185556, 0.418570, 0.556753]),
    (96.0 / 255.0, [0.172719, 0.448791, 0.557885]),
    (104.0 / 255.0, [0.160665, 0.478540, 0.558115]),
    (112.0 / 255.0, [0.149039, 0.508051, 0.557250]),
    (120.0 / 255.0, [0.137770, 0.537492, 0.554906]),
    (128.0 / 255.0, [0.127568, 0.566949, 0.550556]),
    (136.0 / 255.0, [0.120565, 0.596422, 0.543611]),
    (144.0 / 255.0, [0.120638, 0.625828, 0.533488]),
    (152.0 / 255.0, [0.132268, 0.655014, 0.519661]),
    (160.0 / 255.0, [0.157851, 0.683765, 0.501686]),
    (168.0 / 255.0, [0.196571, 0.711827, 0.479221]),
    (176.0 / 255.0, [0.246070, 0.738910, 0.452024]),
    (184.0 / 255.0, [0.304148, 0.764704, 0.419943]),
    (192.0 / 255.0, [0.369214, 0.788888, 0.382914]),
    (200.0 / 255.0, [0.440137, 0.811138, 0.340967]),
    (208.0 / 255.0, [0.515992, 0.831158, 0.294279]),
    (216.0 / 255.0, [0.595839, 0.848717, 0.243329]),
    (224.0 / 255.0, [0.678489, 0.863742, 0.189503]),
    (232.0 / 255.0, [0.762373, 0.876424, 0.137064]),
    (240.0 / 255.0, [0.845561, 0.887322, 0.099702]),
    (248.0 / 255.0, [0.926106, 0.897330, 0.104071]),
    (1.0, [0.993248, 0.906157, 0.143936]),
];

/// ColorBrewer RdBu (11 classes), reversed: from dark blue (t = 0) through `#f7f7f7` (t = 0.5) to
/// dark red (t = 1).
const RDBU_R: [Rgb; 11] = [
    [0x05, 0x30, 0x61],
    [0x21, 0x66, 0xac],
    [0x43, 0x93, 0xc3],
    [0x92, 0xc5, 0xde],
    [0xd1, 0xe5, 0xf0],
    [0xf7, 0xf7, 0xf7],
    [0xfd, 0xdb, 0xc7],
    [0xf4, 0xa5, 0x82],
    [0xd6, 0x60, 0x4d],
    [0xb2, 0x18, 0x2b],
    [0x67, 0x00, 0x1f],
];

/// Tableau 10 (matplotlib's `tab10`).
const TAB10: [Rgb; 10] = [
    [0x1f, 0x77, 0xb4],
    [0xff, 0x7f, 0x0e],
    [0x2c, 0xa0, 0x2c],
    [0xd6, 0x27, 0x28],
    [0x94, 0x67, 0xbd],
    [0x8c, 0x56, 0x4b],
    [0xe3, 0x77, 0xc2],
    [0x7f, 0x7f, 0x7f],
    [0xbc, 0xbd, 0x22],
    [0x17, 0xbe, 0xcf],
];

fn to_byte(x: f64) -> u8 {
    (x * 255.0).round().clamp(0.0, 255.0) as u8
}

/// Viridis at `t` (clamped to `[0, 1]`; NaN gives the low end). `viridis(0) = (68, 1, 84)`,
/// `viridis(1) = (253, 231, 37)`. Cost `O(log 33)`.
pub fn viridis(t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    // The knots are sorted; find the segment [k, k+1] containing t.
    let k = VIRIDIS
        .partition_point(|(x, _)| *x <= t)
        .saturating_sub(1)
        .min(VIRIDIS.len() - 2);
    let (x0, c0) = VIRIDIS[k];
    let (x1, c1) = VIRIDIS[k + 1];
    let u = ((t - x0) / (x1 - x0)).clamp(0.0, 1.0);
    [0, 1, 2].map(|d| to_byte(c0[d] * (1.0 - u) + c1[d] * u))
}

/// The diverging map at `t` (clamped to `[0, 1]`; NaN gives the centre): blue below 0.5, near-white
/// `(247, 247, 247)` at 0.5, red above. Endpoints `(5, 48, 97)` and `(103, 0, 31)`.
pub fn diverging(t: f64) -> Rgb {
    let t = if t.is_nan() { 0.5 } else { t.clamp(0.0, 1.0) };
    let s = t * (RDBU_R.len() - 1) as f64;
    let k = (s.floor() as usize).min(RDBU_R.len() - 2);
    let u = s - k as f64;
    let (c0, c1) = (RDBU_R[k], RDBU_R[k + 1]);
    [0, 1, 2].map(|d| to_byte((c0[d] as f64 * (1.0 - u) + c1[d] as f64 * u) / 255.0))
}

/// The `i`-th qualitative colour (Tableau 10, cycled): distinct hues for regions or plot series.
pub fn qualitative(i: usize) -> Rgb {
    TAB10[i % TAB10.len()]
}

/// A continuous colour map for vertex functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorMap {
    /// Perceptually uniform, for functions (the default).
    #[default]
    Viridis,
    /// Blue-white-red, for signed values (use with [`ValueRange::Symmetric`]).
    Diverging,
}

impl ColorMap {
    /// The colour at `t` in `[0, 1]`.
    pub fn at(self, t: f64) -> Rgb {
        match self {
            ColorMap::Viridis => viridis(t),
            ColorMap::Diverging => diverging(t),
        }
    }
}

/// Which values go to the ends of the colour map.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ValueRange {
    /// `[min f, max f]`.
    #[default]
    Auto,
    /// `[-m, m]` with `m = max |f|`, so 0 is at the centre (for a diverging map).
    Symmetric,
    /// `[lo, hi]` as given (values outside are clamped); needs `lo < hi`, both finite.
    Given(f64, f64),
}

impl ValueRange {
    /// The concrete `[lo, hi]` for these values, always finite with `lo < hi`. A constant function
    /// `v` (or `m = 0`) gets the range `[v - h, v + h]` with `h = max(0.5, |v| 2^-20)`, so it maps
    /// to the centre of the map (when `v` is so close to the largest finite number that `v + h`
    /// overflows, the range is `[v - 2h, v]` and `v` maps to the top end). The width `hi - lo` may
    /// exceed the largest finite number (e.g. `[-1e308, 1e308]`); [`unit_position`] handles it.
    ///
    /// # Errors
    /// [`RenderError::InvalidInput`] for an empty slice, a non-finite value (naming its index) or a
    /// given range that is not finite with `lo < hi`.
    pub fn resolve(self, values: &[f64]) -> Result<(f64, f64), RenderError> {
        if values.is_empty() {
            return Err(RenderError::invalid("no values to colour"));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(RenderError::invalid(format!(
                "value {i} is not finite ({})",
                values[i]
            )));
        }
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        match self {
            ValueRange::Auto => Ok(if hi > lo { (lo, hi) } else { around(lo) }),
            ValueRange::Symmetric => {
                let m = lo.abs().max(hi.abs());
                Ok(if m > 0.0 { (-m, m) } else { around(0.0) })
            }
            ValueRange::Given(a, b) => {
                if a.is_finite() && b.is_finite() && a < b {
                    Ok((a, b))
                } else {
                    Err(RenderError::invalid(format!(
                        "the colour range [{a}, {b}] must be finite with low < high"
                    )))
                }
            }
        }
    }
}

/// A finite range `lo < hi` around the constant `v`, with `v` at its centre when the numbers allow.
fn around(v: f64) -> (f64, f64) {
    let h = (v.abs() * (-20f64).exp2()).max(0.5);
    if (v + h).is_finite() && (v - h).is_finite() {
        (v - h, v + h)
    } else if v > 0.0 {
        (v - 2.0 * h, v)
    } else {
        (v, v + 2.0 * h)
    }
}

/// The position `t = (v - lo) / (hi - lo)` of `v` in the range `[lo, hi]` (`lo < hi`, both finite),
/// computed so that it cannot overflow: when `hi - lo` exceeds the largest finite number (e.g.
/// `[-1e308, 1e308]`), as `(v/2 - lo/2) / (hi/2 - lo/2)`, which is the same number. Values outside
/// the range give `t` outside `[0, 1]` (possibly infinite, never NaN for finite `v`). Cost `O(1)`.
pub fn unit_position(v: f64, lo: f64, hi: f64) -> f64 {
    let span = hi - lo;
    if span.is_finite() {
        (v - lo) / span
    } else {
        (0.5 * v - 0.5 * lo) / (0.5 * hi - 0.5 * lo)
    }
}

/// The colour of every value: `map(t_i)` with `t_i = (f_i - lo) / (hi - lo)` (see
/// [`unit_position`], exact for any finite range) and `[lo, hi] = range.resolve(values)`.
/// Output has the length of `values`. Cost `O(n)`.
///
/// # Errors
/// As [`ValueRange::resolve`].
pub fn colorize(values: &[f64], map: ColorMap, range: ValueRange) -> Result<Vec<Rgb>, RenderError> {
    let (lo, hi) = range.resolve(values)?;
    Ok(values
        .iter()
        .map(|&v| map.at(unit_position(v, lo, hi)))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_endpoints_are_the_published_values() {
        // matplotlib's first and last entries, 0.267004 0.004874 0.329415 and 0.993248 0.906157 0.143936.
        assert_eq!(viridis(0.0), [68, 1, 84]);
        assert_eq!(viridis(1.0), [253, 231, 37]);
        // Entry 128 (t = 128/255) is a knot: 0.127568 0.566949 0.550556.
        assert_eq!(viridis(128.0 / 255.0), [33, 145, 140]);
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
    }

    #[test]
    fn viridis_lightness_increases() {
        // Perceptual: luminance is monotone along the map.
        let lum = |c: Rgb| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
        let mut prev = -1.0;
        for i in 0..=100 {
            let l = lum(viridis(i as f64 / 100.0));
            assert!(l >= prev - 0.5, "luminance drops at {i}");
            prev = l;
        }
    }

    #[test]
    fn diverging_is_white_at_the_centre_and_symmetric_in_lightness() {
        assert_eq!(diverging(0.5), [247, 247, 247]);
        assert_eq!(diverging(0.0), [5, 48, 97]);
        assert_eq!(diverging(1.0), [103, 0, 31]);
        let c = diverging(0.2);
        assert!(c[2] > c[0], "negative side is blue");
        let c = diverging(0.8);
        assert!(c[0] > c[2], "positive side is red");
    }

    #[test]
    fn ranges() {
        assert_eq!(ValueRange::Auto.resolve(&[1.0, 3.0]).unwrap(), (1.0, 3.0));
        assert_eq!(
            ValueRange::Symmetric.resolve(&[-1.0, 3.0]).unwrap(),
            (-3.0, 3.0)
        );
        assert_eq!(ValueRange::Auto.resolve(&[2.0, 2.0]).unwrap(), (1.5, 2.5));
        assert!(ValueRange::Given(1.0, 1.0).resolve(&[0.0]).is_err());
        assert!(ValueRange::Auto.resolve(&[]).is_err());
        let e = ValueRange::Auto.resolve(&[0.0, f64::NAN]).unwrap_err();
        assert!(e.to_string().contains("value 1"));
        let c = colorize(
            &[-2.0, 0.0, 1.0],
            ColorMap::Diverging,
            ValueRange::Symmetric,
        )
        .unwrap();
        assert_eq!(c[1], [247, 247, 247]);
        assert_eq!(c[0], diverging(0.0));
        assert_eq!(qualitative(10), qualitative(0));
    }
}
