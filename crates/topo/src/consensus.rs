//! The consensus of several point maps: the medoid under the mean distance between images.
//!
//! The topological energy cannot tell a map from its mirror image (both are equally continuous), so
//! a refinement sometimes flips a map onto the shape's symmetry; which pairs flip depends on the
//! regions drawn. Refining the same start with several independent region draws and keeping the
//! *medoid* of the results (together with the map refined without the energy) keeps a flip only when
//! most draws agree on it:
//!
//! `d(a, b) = (1 / m) sum_y |x(a[y]) - x(b[y])|` (the mean Euclidean distance between the images of
//! the `m` vertices `y` of the mapped shape under two point maps `a`, `b` into a shape with vertex
//! positions `x`), and the medoid of maps `p_0 .. p_{N-1}` is the `p_i` with the smallest
//! `sum_j d(p_i, p_j)` (the first on ties).
//!
//! Cost: `N (N - 1) / 2` distances of `O(m)` each. [`moved_fraction`] counts, instead of averaging,
//! the images farther apart than a limit (the symmetry-class test of the methods' `pick`).

use crate::TopoError;

/// Mean Euclidean distance `(1 / m) sum_y |x(a[y]) - x(b[y])|` between the images of two point maps
/// `a`, `b` (same length `m`, entries indices into `points`). Zero for `m = 0`.
pub fn mean_image_distance(
    points: &[[f64; 3]],
    a: &[usize],
    b: &[usize],
) -> Result<f64, TopoError> {
    check(points, a, b.len())?;
    check(points, b, a.len())?;
    Ok(distance(points, a, b))
}

/// Index of the medoid of `maps` under [`mean_image_distance`]: the map with the smallest sum of
/// distances to the others, the first one on ties. An error for no maps, maps of different lengths
/// or entries out of range.
pub fn medoid(points: &[[f64; 3]], maps: &[&[usize]]) -> Result<usize, TopoError> {
    let first = maps
        .first()
        .ok_or_else(|| TopoError::InvalidArgument("the medoid of no point maps".into()))?;
    for m in maps {
        check(points, m, first.len())?;
    }
    let n = maps.len();
    let mut total = vec![0.0; n];
    for i in 0..n {
        for j in i + 1..n {
            let d = distance(points, maps[i], maps[j]);
            total[i] += d;
            total[j] += d;
        }
    }
    let mut best = 0;
    for i in 1..n {
        if total[i] < total[best] {
            best = i;
        }
    }
    Ok(best)
}

/// Fraction of the entries `y` with `|x(a[y]) - x(b[y])| > limit`: how much of the mapped shape two
/// point maps send to places farther apart than `limit` (e.g. a change of symmetry class). Zero for
/// empty maps; errors as [`mean_image_distance`].
pub fn moved_fraction(
    points: &[[f64; 3]],
    a: &[usize],
    b: &[usize],
    limit: f64,
) -> Result<f64, TopoError> {
    check(points, a, b.len())?;
    check(points, b, a.len())?;
    let moved = image_distances(points, a, b).filter(|&d| d > limit).count();
    Ok(moved as f64 / a.len().max(1) as f64)
}

/// A point map of length `len` into `points`, or an error naming the fault.
fn check(points: &[[f64; 3]], map: &[usize], len: usize) -> Result<(), TopoError> {
    if map.len() != len {
        return Err(TopoError::InvalidArgument(format!(
            "point maps of different lengths ({} and {len})",
            map.len()
        )));
    }
    match map.iter().position(|&i| i >= points.len()) {
        Some(y) => Err(TopoError::InvalidArgument(format!(
            "point map entry {y} is {} but the shape has {} vertices",
            map[y],
            points.len()
        ))),
        None => Ok(()),
    }
}

/// `|x(a[y]) - x(b[y])|` for every `y` of checked maps.
fn image_distances<'a>(
    points: &'a [[f64; 3]],
    a: &'a [usize],
    b: &'a [usize],
) -> impl Iterator<Item = f64> + 'a {
    a.iter().zip(b).map(|(&i, &j)| {
        let d2: f64 = (0..3).map(|t| (points[i][t] - points[j][t]).powi(2)).sum();
        d2.sqrt()
    })
}

/// [`mean_image_distance`] of checked maps.
fn distance(points: &[[f64; 3]], a: &[usize], b: &[usize]) -> f64 {
    image_distances(points, a, b).sum::<f64>() / a.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Points on a line: `x_i = (i, 0, 0)`.
    fn line(n: usize) -> Vec<[f64; 3]> {
        (0..n).map(|i| [i as f64, 0.0, 0.0]).collect()
    }

    #[test]
    fn distance_on_a_line() {
        let p = line(5);
        assert_eq!(mean_image_distance(&p, &[0, 1], &[0, 1]).unwrap(), 0.0);
        assert_eq!(mean_image_distance(&p, &[0, 1], &[4, 3]).unwrap(), 3.0);
        assert_eq!(mean_image_distance(&p, &[], &[]).unwrap(), 0.0);
        assert_eq!(
            moved_fraction(&p, &[0, 1, 2, 3], &[0, 3, 2, 1], 1.5).unwrap(),
            0.5
        );
        assert_eq!(moved_fraction(&p, &[], &[], 1.0).unwrap(), 0.0);
        assert!(moved_fraction(&p, &[0], &[9], 1.0).is_err());
    }

    /// Two maps agree, a third is their mirror image: the medoid is one of the two, never the mirror,
    /// whatever the order.
    #[test]
    fn a_lone_mirror_image_is_never_the_medoid() {
        let p = line(11);
        let id: Vec<usize> = (0..11).collect();
        let mut near = id.clone();
        near.swap(3, 4);
        let mirror: Vec<usize> = (0..11).rev().collect();
        for order in [[0, 1, 2], [2, 0, 1], [1, 2, 0], [2, 1, 0]] {
            let all = [&id[..], &near[..], &mirror[..]];
            let maps: Vec<&[usize]> = order.iter().map(|&i| all[i]).collect();
            let m = medoid(&p, &maps).unwrap();
            assert_ne!(order[m], 2, "order {order:?}");
        }
        // With two mirror images against one direct map, the mirror wins.
        let maps = [&id[..], &mirror[..], &mirror[..]];
        assert_eq!(medoid(&p, &maps).unwrap(), 1);
    }

    #[test]
    fn bad_input_is_an_error() {
        let p = line(3);
        assert!(medoid(&p, &[]).is_err());
        assert!(medoid(&p, &[&[0, 1][..], &[0][..]]).is_err());
        assert!(medoid(&p, &[&[0, 3][..]]).is_err());
        assert!(mean_image_distance(&p, &[0], &[7]).is_err());
    }

    proptest! {
        /// The medoid equals a brute-force argmin over every candidate of its summed distances,
        /// computed independently (first index on ties), and the distance is a symmetric
        /// pseudo-metric.
        #[test]
        fn medoid_equals_brute_force(
            coords in prop::collection::vec((0u8..6, 0u8..6, 0u8..6), 2..9),
            raw in prop::collection::vec(prop::collection::vec(any::<prop::sample::Index>(), 6), 1..7),
        ) {
            let points: Vec<[f64; 3]> =
                coords.iter().map(|&(a, b, c)| [a as f64, b as f64, c as f64]).collect();
            let maps: Vec<Vec<usize>> = raw
                .iter()
                .map(|m| m.iter().map(|i| i.index(points.len())).collect())
                .collect();
            let refs: Vec<&[usize]> = maps.iter().map(|m| m.as_slice()).collect();
            let dist = |a: &[usize], b: &[usize]| -> f64 {
                a.iter()
                    .zip(b)
                    .map(|(&i, &j)| {
                        let (p, q) = (points[i], points[j]);
                        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
                    })
                    .sum::<f64>()
                    / a.len() as f64
            };
            let sums: Vec<f64> = refs
                .iter()
                .map(|a| refs.iter().map(|b| dist(a, b)).sum())
                .collect();
            let got = medoid(&points, &refs).unwrap();
            for (i, s) in sums.iter().enumerate() {
                prop_assert!(sums[got] <= s + 1e-9, "medoid {got} ({}) worse than {i} ({s})", sums[got]);
            }
            for a in &refs {
                for b in &refs {
                    let (ab, ba) = (
                        mean_image_distance(&points, a, b).unwrap(),
                        mean_image_distance(&points, b, a).unwrap(),
                    );
                    prop_assert!((ab - ba).abs() < 1e-12 && ab >= 0.0);
                    prop_assert!((ab - dist(a, b)).abs() < 1e-9);
                }
            }
        }
    }
}
