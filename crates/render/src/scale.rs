//! Coordinates brought to a unit scale by a power of two, so that differences, squares and cross
//! products of a mesh's coordinates neither overflow (coordinates near `1e308`) nor underflow
//! (coordinates near `1e-310`). Multiplying by `2^-k` is exact unless the result is subnormal, so
//! every quantity that is invariant under scaling (positions in the picture, colours from
//! normalised coordinates, checkerboard cells) is the same as computed in the original units.

use crate::camera::UpAxis;
use tofu_geometry::TriMesh;

/// `x 2^k`, in two factors so that neither `2^(k/2)` nor `2^(k - k/2)` overflows or vanishes for
/// any `k` in `[-2100, 2100]`.
pub(crate) fn mul_pow2(x: f64, k: i32) -> f64 {
    let h = k / 2;
    x * (h as f64).exp2() * ((k - h) as f64).exp2()
}

/// The exponent `k` with `m 2^-k` in `(0.5, 1]` for a finite `m > 0` (0 for `m = 0`).
pub(crate) fn unit_exponent(m: f64) -> i32 {
    if m > 0.0 && m.is_finite() {
        let k = m.log2().ceil() as i32;
        // log2 rounds: correct by one either way.
        if mul_pow2(m, -k) > 1.0 {
            k + 1
        } else if mul_pow2(m, -k) <= 0.5 {
            k - 1
        } else {
            k
        }
    } else {
        0
    }
}

/// The mesh's vertices in the y-up frame of `up`, multiplied by `2^-k` so that the largest
/// absolute coordinate is in `(0.5, 1]`, and `k`. All-zero coordinates give `k = 0`.
pub(crate) fn unit_points(mesh: &TriMesh, up: UpAxis) -> (Vec<[f64; 3]>, i32) {
    let m = mesh
        .vertices()
        .iter()
        .flat_map(|p| p.iter().map(|c| c.abs()))
        .fold(0.0, f64::max);
    let k = unit_exponent(m);
    let pts = mesh
        .vertices()
        .iter()
        .map(|&p| up.to_y_up(p).map(|c| mul_pow2(c, -k)))
        .collect();
    (pts, k)
}

/// Per-axis minimum and maximum of points.
pub(crate) fn bounds(pts: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in pts {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_exponents_cover_the_whole_range() {
        for m in [5e-324, 1e-310, 1e-300, 0.3, 0.5, 1.0, 3.0, 1e300, f64::MAX] {
            let k = unit_exponent(m);
            let u = mul_pow2(m, -k);
            assert!(u > 0.5 && u <= 1.0, "{m}: {k} gives {u}");
            assert_eq!(mul_pow2(u, k), m, "{m}: exact round trip");
        }
        assert_eq!(unit_exponent(0.0), 0);
    }
}
