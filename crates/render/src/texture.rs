//! Textures on meshes and their transfer through point-to-point maps (the paper's Figs. 4, 8-10).
//!
//! A map is shown by colouring the target with a texture that varies everywhere (a checkerboard, the
//! normalised coordinates, or both) and pulling the colours back to the source: source vertex `i`
//! gets the colour of target vertex `p2p_21[i]`. A good map shows the same pattern on both shapes; a
//! left-right flip shows up as swapped colours, a collapse as large flat patches.
//!
//! Map direction follows the crate-wide (pyFM) convention: `p2p_21` has one entry per vertex of
//! shape 2 (here the source, the shape being coloured) naming the vertex of shape 1 (the target,
//! the shape carrying the texture) it maps to.

use crate::colormap::{unit_position, Rgb};
use crate::scale::{bounds, unit_points};
use crate::{RenderError, UpAxis};
use tofu_geometry::TriMesh;

/// Light and dark squares of the default checkerboard.
pub const CHECKER_COLORS: [Rgb; 2] = [[235, 235, 235], [60, 60, 60]];

/// Most squares a checkerboard may have along its longest side (a million: far more than the
/// vertices of any mesh can show, and small enough that cell indices never overflow).
pub const MAX_SQUARES: usize = 1 << 20;

fn check_squares(squares: usize) -> Result<(), RenderError> {
    if squares == 0 || squares > MAX_SQUARES {
        return Err(RenderError::invalid(format!(
            "a checkerboard needs 1 to {MAX_SQUARES} squares, not {squares}"
        )));
    }
    Ok(())
}

/// The vertices at a unit scale (a power of two, so every ratio below is unchanged) with their
/// bounding box: differences of coordinates near `1e308` do not overflow there.
fn unit_box(mesh: &TriMesh) -> (Vec<[f64; 3]>, [f64; 3], [f64; 3]) {
    let (pts, _) = unit_points(mesh, UpAxis::Y);
    let (lo, hi) = bounds(&pts);
    (pts, lo, hi)
}

/// A 3-D checkerboard: vertex `p` is coloured `colors[(floor(p_x / s) + floor(p_y / s) +
/// floor(p_z / s)) mod 2]` with `s = L / squares`, `L` the longest side of the bounding box, so there
/// are about `squares` cubes along the longest side. Cost `O(n)`.
///
/// # Errors
/// [`RenderError::InvalidInput`] if `squares` is 0 or above [`MAX_SQUARES`].
pub fn checkerboard_xyz(
    mesh: &TriMesh,
    squares: usize,
    colors: [Rgb; 2],
) -> Result<Vec<Rgb>, RenderError> {
    check_squares(squares)?;
    let (pts, lo, hi) = unit_box(mesh);
    let longest = (0..3).map(|d| hi[d] - lo[d]).fold(0.0, f64::max);
    let s = if longest > 0.0 {
        longest / squares as f64
    } else {
        1.0
    };
    Ok(pts
        .iter()
        .map(|p| {
            let k: i64 = (0..3).map(|d| ((p[d] - lo[d]) / s).floor() as i64).sum();
            colors[k.rem_euclid(2) as usize]
        })
        .collect())
}

/// A checkerboard in a 2-D parametrisation `(u, v)` (e.g. two eigenfunctions, or two coordinates):
/// both are rescaled to `[0, 1]` by their ranges and vertex `i` gets
/// `colors[(floor(squares u_i) + floor(squares v_i)) mod 2]`. Cost `O(n)`.
///
/// # Errors
/// [`RenderError::InvalidInput`] if the lengths differ, are 0, a value is not finite, or `squares`
/// is 0 or above [`MAX_SQUARES`].
pub fn checkerboard_uv(
    u: &[f64],
    v: &[f64],
    squares: usize,
    colors: [Rgb; 2],
) -> Result<Vec<Rgb>, RenderError> {
    check_squares(squares)?;
    if u.len() != v.len() || u.is_empty() {
        return Err(RenderError::invalid(format!(
            "checkerboard coordinates of lengths {} and {} (need equal, non-zero)",
            u.len(),
            v.len()
        )));
    }
    let range = |x: &[f64], name: &str| -> Result<(f64, f64), RenderError> {
        if let Some(i) = x.iter().position(|a| !a.is_finite()) {
            return Err(RenderError::invalid(format!(
                "checkerboard coordinate {name}[{i}] is not finite ({})",
                x[i]
            )));
        }
        let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Ok(if hi > lo { (lo, hi) } else { (lo, lo + 1.0) })
    };
    let (ul, uh) = range(u, "u")?;
    let (vl, vh) = range(v, "v")?;
    // The position in [0, 1] without overflow (a range like [-1e308, 1e308]); a constant
    // coordinate (lo + 1 == lo for huge values) is cell 0.
    let cell = |x: f64, lo: f64, hi: f64| {
        let t = if hi > lo {
            unit_position(x, lo, hi)
        } else {
            0.0
        };
        ((t * squares as f64).floor() as i64).clamp(0, squares as i64 - 1)
    };
    Ok(u.iter()
        .zip(v)
        .map(|(&a, &b)| colors[(cell(a, ul, uh) + cell(b, vl, vh)).rem_euclid(2) as usize])
        .collect())
}

/// Coordinate colours: `(r, g, b) = 255 (p - lo) / (hi - lo)` per axis, with `[lo, hi]` the bounding
/// box (an axis of zero extent gives mid-grey 128). Smoothly varying and different on the left and
/// the right of a symmetric shape, so flips are visible. Cost `O(n)`.
pub fn coordinate_colors(mesh: &TriMesh) -> Vec<Rgb> {
    let (pts, lo, hi) = unit_box(mesh);
    pts.iter()
        .map(|p| {
            [0, 1, 2].map(|d| {
                let span = hi[d] - lo[d];
                if span > 0.0 {
                    (255.0 * (p[d] - lo[d]) / span).round().clamp(0.0, 255.0) as u8
                } else {
                    128
                }
            })
        })
        .collect()
}

/// Coordinate colours ([`coordinate_colors`]) darkened to `dark` (in `[0, 1]`) on the odd cubes of
/// [`checkerboard_xyz`] with `squares` cubes along the longest side: position and local stretch in
/// one texture. Cost `O(n)`.
///
/// # Errors
/// [`RenderError::InvalidInput`] if `squares` is 0 or above [`MAX_SQUARES`], or `dark` is outside
/// `[0, 1]`.
pub fn checkered_coordinates(
    mesh: &TriMesh,
    squares: usize,
    dark: f64,
) -> Result<Vec<Rgb>, RenderError> {
    if !(0.0..=1.0).contains(&dark) {
        return Err(RenderError::invalid(format!(
            "darkening {dark} is outside [0, 1]"
        )));
    }
    let checker = checkerboard_xyz(mesh, squares, [[255; 3], [0; 3]])?;
    Ok(coordinate_colors(mesh)
        .into_iter()
        .zip(checker)
        .map(|(c, k)| {
            if k[0] == 0 {
                c.map(|x| (x as f64 * dark).round() as u8)
            } else {
                c
            }
        })
        .collect())
}

/// Pull colours back through a map: `out[i] = colors_1[p2p_21[i]]` for every vertex `i` of shape 2.
/// Output has the length of `p2p_21`. Cost `O(n2)`.
///
/// # Errors
/// [`RenderError::InvalidInput`] naming the first entry of `p2p_21` that is `>= colors_1.len()`.
pub fn pull_back_colors(colors_1: &[Rgb], p2p_21: &[usize]) -> Result<Vec<Rgb>, RenderError> {
    p2p_21
        .iter()
        .enumerate()
        .map(|(i, &j)| {
            colors_1.get(j).copied().ok_or_else(|| {
                RenderError::invalid(format!(
                    "map entry {i} is vertex {j}, but the textured shape has {} vertices",
                    colors_1.len()
                ))
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> TriMesh {
        // Four vertices of a unit square in the xy plane.
        TriMesh::new(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn coordinates_map_the_box_to_the_colour_cube() {
        let c = coordinate_colors(&square());
        assert_eq!(c[0], [0, 0, 128]);
        assert_eq!(c[2], [255, 255, 128]);
        assert_eq!(c[1], [255, 0, 128]);
    }

    #[test]
    fn checkerboards_alternate() {
        let m = TriMesh::new(
            (0..4).map(|i| [i as f64 + 0.5, 0.5, 0.5]).collect(),
            vec![[0, 1, 2], [1, 2, 3]],
        )
        .unwrap();
        // Longest side 3 over 3 squares: cubes of side 1 starting at x = 0.5.
        let c = checkerboard_xyz(&m, 3, CHECKER_COLORS).unwrap();
        assert_eq!(
            c,
            vec![
                CHECKER_COLORS[0],
                CHECKER_COLORS[1],
                CHECKER_COLORS[0],
                CHECKER_COLORS[1]
            ]
        );
        let u = [0.0, 0.3, 0.6, 1.0];
        let v = [0.0, 0.0, 0.0, 0.0];
        let c = checkerboard_uv(&u, &v, 2, CHECKER_COLORS).unwrap();
        assert_eq!(
            c,
            vec![
                CHECKER_COLORS[0],
                CHECKER_COLORS[0],
                CHECKER_COLORS[1],
                CHECKER_COLORS[1]
            ]
        );
        assert!(checkerboard_uv(&u, &v[..3], 2, CHECKER_COLORS).is_err());
        assert!(checkerboard_uv(&[f64::NAN], &[0.0], 2, CHECKER_COLORS).is_err());
        assert!(checkerboard_xyz(&m, 0, CHECKER_COLORS).is_err());
        let cc = checkered_coordinates(&m, 3, 0.5).unwrap();
        let plain = coordinate_colors(&m);
        assert_eq!(cc[0], plain[0]);
        assert_eq!(cc[1], plain[1].map(|x| (x as f64 * 0.5).round() as u8));
    }

    #[test]
    fn pull_back_follows_the_map() {
        let colors_1 = vec![[1, 0, 0], [0, 2, 0], [0, 0, 3]];
        let out = pull_back_colors(&colors_1, &[2, 2, 0, 1]).unwrap();
        assert_eq!(out, vec![[0, 0, 3], [0, 0, 3], [1, 0, 0], [0, 2, 0]]);
        let e = pull_back_colors(&colors_1, &[0, 3])
            .unwrap_err()
            .to_string();
        assert!(e.contains("entry 1") && e.contains("vertex 3"), "{e}");
    }
}
