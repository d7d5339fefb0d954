//! Unsupervised quality of a point map: how well it preserves the matching descriptors, without
//! ground truth. Used to choose between candidate maps of the same pair (e.g. a refinement that
//! may have flipped a map onto its mirror image against the map it started from: symmetric
//! descriptors such as the WKS cannot tell the two apart, the wave kernel map of a landmark can).

use crate::FmapError;
use faer::MatRef;

/// `R(p2p_21) = sum_y m2[y] ||D2[y, :] - D1[p2p_21[y], :]||^2 / sum_y m2[y]`: the mass-weighted mean
/// squared difference between the descriptors of each vertex `y` of shape 2 and those of the
/// vertex of shape 1 it is mapped to. `d1` is `n1 x q`, `d2` is `n2 x q`, `mass2` and `p2p_21`
/// have `n2` entries. Cost `3 n2 q` flops; deterministic (sequential sum in vertex order).
///
/// # Errors
/// [`FmapError::Dimension`] if the sizes disagree; [`FmapError::InvalidArgument`] if an entry of
/// `p2p_21` is not a vertex of shape 1, or the masses do not sum to a positive finite value.
pub fn descriptor_residual(
    p2p_21: &[usize],
    d1: MatRef<'_, f64>,
    d2: MatRef<'_, f64>,
    mass2: &[f64],
) -> Result<f64, FmapError> {
    let (n1, n2, q) = (d1.nrows(), d2.nrows(), d1.ncols());
    if d2.ncols() != q || p2p_21.len() != n2 || mass2.len() != n2 {
        return Err(FmapError::Dimension(format!(
            "descriptor residual: D1 is {n1} x {q}, D2 is {n2} x {}, the map has {} entries and \
             the masses {}",
            d2.ncols(),
            p2p_21.len(),
            mass2.len()
        )));
    }
    if let Some((y, &x)) = p2p_21.iter().enumerate().find(|(_, &x)| x >= n1) {
        return Err(FmapError::InvalidArgument(format!(
            "descriptor residual: vertex {y} of shape 2 is mapped to {x}, but shape 1 has {n1} \
             vertices"
        )));
    }
    let total: f64 = mass2.iter().sum();
    if !(total.is_finite() && total > 0.0) {
        return Err(FmapError::InvalidArgument(format!(
            "descriptor residual: the masses of shape 2 sum to {total}"
        )));
    }
    let mut sum = 0.0;
    for (y, &x) in p2p_21.iter().enumerate() {
        let mut r = 0.0;
        for j in 0..q {
            let d = d2[(y, j)] - d1[(x, j)];
            r += d * d;
        }
        sum += mass2[y] * r;
    }
    Ok(sum / total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// The exact correspondence has zero residual; any other map of distinct descriptors has a
    /// positive one equal to the hand-computed value.
    #[test]
    fn zero_for_the_exact_map_and_hand_value_otherwise() {
        let d1 = Mat::from_fn(4, 2, |i, j| (i * 2 + j) as f64);
        let perm = [2usize, 0, 3, 1];
        let d2 = Mat::from_fn(4, 2, |y, j| d1[(perm[y], j)]);
        let mass = [1.0, 2.0, 1.0, 0.5];
        assert_eq!(
            descriptor_residual(&perm, d1.as_ref(), d2.as_ref(), &mass).unwrap(),
            0.0
        );
        let map = [0usize, 0, 3, 1];
        // Only vertex 0 differs: D2[0] = D1[2] = (4, 5) against D1[0] = (0, 1): 16 + 16 = 32.
        let r = descriptor_residual(&map, d1.as_ref(), d2.as_ref(), &mass).unwrap();
        assert!((r - 32.0 * 1.0 / 4.5).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_input() {
        let d = Mat::<f64>::zeros(3, 2);
        let m = [1.0; 3];
        assert!(matches!(
            descriptor_residual(&[0, 1], d.as_ref(), d.as_ref(), &m),
            Err(FmapError::Dimension(_))
        ));
        assert!(matches!(
            descriptor_residual(&[0, 1, 3], d.as_ref(), d.as_ref(), &m),
            Err(FmapError::InvalidArgument(_))
        ));
        assert!(matches!(
            descriptor_residual(&[0, 1, 2], d.as_ref(), d.as_ref(), &[0.0; 3]),
            Err(FmapError::InvalidArgument(_))
        ));
    }
}
