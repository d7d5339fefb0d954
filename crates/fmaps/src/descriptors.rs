//! The descriptors the functional-map solve matches: wave kernel signatures plus wave kernel maps of
//! landmarks (Nogneng & Ovsjanikov 2017; the paper's section 7.4 uses 20 energies and one landmark),
//! on pyFM's energy grid by default so that maps can be compared with pyFM's.

use crate::FmapError;
use faer::Mat;
use tofu_geometry::descriptors::{
    normalize_columns, wave_kernel_map_on_grid, wks_on_grid, WksGrid,
};
use tofu_geometry::eigen::Eigenbasis;

/// Options of [`matching_descriptors`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DescriptorOptions {
    /// Number of eigenpairs the descriptors are computed from (pyFM's `k_descr`; default 128, pyFM
    /// 1.3's default). More eigenpairs than the map's `k = 50` make the WKS and wave-kernel-map
    /// columns sharper (the energy grid reaches higher frequencies): on the first 10 FAUST pairs of
    /// `pairs_100.txt` the initial map's mean geodesic error is 0.105 from 50 eigenpairs, 0.089 from
    /// 100 and 0.087 from 128 (k = 50, weights 1/10/1, constant column fixed;
    /// `tofu bench --limit 10 --methods init --descriptor-k K`). The basis must hold `k` pairs.
    pub k: usize,
    /// Number of WKS energies, also used for every landmark's wave kernel map (default 20).
    pub n_energies: usize,
    /// WKS bandwidth factor `w` in `sigma = w (e_max - e_min) / n_energies` (default 7).
    pub sigma_factor: f64,
    /// Energies shrunk by `2 sigma` at both ends, as pyFM's `auto_WKS` (default `true`; see
    /// [`WksGrid`]), or spread over the whole log-spectrum.
    pub shrink: bool,
}

impl Default for DescriptorOptions {
    fn default() -> Self {
        DescriptorOptions {
            k: 128,
            n_energies: 20,
            sigma_factor: 7.0,
            shrink: true,
        }
    }
}

/// `[WKS | WKM(l_1) | ... | WKM(l_L)]`, `n x (E (1 + L))`, every column scaled to unit A-norm,
/// computed from the first `options.k` eigenpairs of `basis`. The two shapes of a pair must be given
/// corresponding landmarks in the same order, so that column `j` means the same on both.
/// Cost `O(n k E (1 + L))`.
///
/// # Errors
/// [`FmapError::InvalidArgument`] if `options.k` exceeds the basis or is below 2, or a landmark is
/// not a vertex; those of the WKS.
pub fn matching_descriptors(
    basis: &Eigenbasis,
    landmarks: &[usize],
    options: &DescriptorOptions,
) -> Result<Mat<f64>, FmapError> {
    if options.k < 2 || options.k > basis.k() {
        return Err(FmapError::InvalidArgument(format!(
            "descriptors need between 2 and {} eigenpairs, asked for {}",
            basis.k(),
            options.k
        )));
    }
    let b = basis.truncated(options.k)?;
    let grid = if options.shrink {
        WksGrid::shrunk(&b, options.n_energies, options.sigma_factor)?
    } else {
        WksGrid::full(&b, options.n_energies, options.sigma_factor)?
    };
    let mut blocks = vec![wks_on_grid(&b, &grid)];
    for &l in landmarks {
        if l >= b.n() {
            return Err(FmapError::InvalidArgument(format!(
                "landmark {l} is not a vertex (the shape has {} vertices)",
                b.n()
            )));
        }
        blocks.push(wave_kernel_map_on_grid(&b, l, &grid)?);
    }
    let n = b.n();
    let cols: usize = blocks.iter().map(|m| m.ncols()).sum();
    let mut out = Mat::zeros(n, cols);
    let mut c0 = 0;
    for m in &blocks {
        for j in 0..m.ncols() {
            for i in 0..n {
                out[(i, c0 + j)] = m[(i, j)];
            }
        }
        c0 += m.ncols();
    }
    normalize_columns(&mut out, &b.mass)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions};
    use tofu_geometry::shapes::bumpy_sphere;

    #[test]
    fn shape_and_normalisation() {
        let mesh = bumpy_sphere(2, 3, 1);
        let basis = laplace_beltrami_basis(&mesh, 30, &EigenOptions::default()).unwrap();
        let opts = DescriptorOptions {
            k: 30,
            n_energies: 8,
            ..Default::default()
        };
        let d = matching_descriptors(&basis, &[0, 5], &opts).unwrap();
        assert_eq!((d.nrows(), d.ncols()), (mesh.n_vertices(), 24));
        for j in 0..d.ncols() {
            let norm: f64 = (0..d.nrows())
                .map(|i| basis.mass[i] * d[(i, j)] * d[(i, j)])
                .sum();
            assert!((norm - 1.0).abs() < 1e-12, "column {j} has A-norm^2 {norm}");
        }
        assert!(matching_descriptors(&basis, &[mesh.n_vertices()], &opts).is_err());
        let too_many = DescriptorOptions { k: 31, ..opts };
        assert!(matching_descriptors(&basis, &[], &too_many).is_err());
    }

    #[test]
    fn intrinsic_under_vertex_permutation() {
        // Shuffling the vertices shuffles the descriptor rows: WKS and WKM do not see eigenvector
        // signs, and a bumpy sphere has no symmetry that would rotate eigenspaces.
        let mesh = bumpy_sphere(2, 4, 9);
        let n = mesh.n_vertices();
        let order: Vec<usize> = (0..n).map(|i| (i * 7 + 3) % n).collect();
        let shuffled = mesh.permuted(&order).unwrap();
        let opts = DescriptorOptions {
            k: 30,
            n_energies: 6,
            ..Default::default()
        };
        let b1 = laplace_beltrami_basis(&mesh, 30, &EigenOptions::default()).unwrap();
        let b2 = laplace_beltrami_basis(&shuffled, 30, &EigenOptions::default()).unwrap();
        let landmark = 17;
        let new_landmark = order.iter().position(|&o| o == landmark).unwrap();
        let d1 = matching_descriptors(&b1, &[landmark], &opts).unwrap();
        let d2 = matching_descriptors(&b2, &[new_landmark], &opts).unwrap();
        let mut worst: f64 = 0.0;
        for (new, &old) in order.iter().enumerate() {
            for j in 0..d1.ncols() {
                worst = worst.max((d1[(old, j)] - d2[(new, j)]).abs());
            }
        }
        assert!(worst < 1e-6, "max row difference {worst}");
    }
}
