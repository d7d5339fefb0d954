//! An on-disk cache of prepared bases, so that benchmark shards sharing shapes (or reruns) do not
//! recompute them.
//!
//! An entry is keyed by the mesh's content (the bit patterns of its vertices and faces, not its
//! file name) and by the settings the basis depends on (its size, the eigensolver's options), hashed
//! with 64-bit FNV-1a. It is three `.npy` arrays, `KEY.values.npy` (`k`), `KEY.vectors.npy`
//! (`n x k`) and `KEY.mass.npy` (`n`), each written atomically (the values last, so an entry
//! without them is incomplete), so that concurrent jobs at worst compute an entry twice. An entry
//! that does not read back with the expected shapes is recomputed and replaced. The arrays hold the
//! `f64` bits themselves, so a cached basis is identical to a computed one. Cost: `8 n k` bytes
//! per entry.

use crate::PipelineError;
use faer::Mat;
use std::path::{Path, PathBuf};
use tofu_formats::matrix::{npy_bytes, read_matrix};
use tofu_formats::output::write_atomic;
use tofu_geometry::eigen::Eigenbasis;
use tofu_geometry::TriMesh;

/// 64-bit FNV-1a of `bytes`, continuing from `h` (start with [`FNV_OFFSET`]).
pub fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The FNV-1a offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// The key of `mesh`'s basis under `settings` (a canonical description of what the basis
/// depends on): vertices' and faces' bits, then the settings' bytes.
pub fn basis_key(mesh: &TriMesh, settings: &str) -> u64 {
    let mut h = FNV_OFFSET;
    h = fnv1a(h, &(mesh.n_vertices() as u64).to_le_bytes());
    for v in mesh.vertices() {
        for c in v {
            h = fnv1a(h, &c.to_bits().to_le_bytes());
        }
    }
    for f in mesh.faces() {
        for i in f {
            h = fnv1a(h, &(*i as u64).to_le_bytes());
        }
    }
    fnv1a(h, settings.as_bytes())
}

/// A folder of cached bases.
#[derive(Debug, Clone)]
pub struct BasisCache {
    dir: PathBuf,
}

impl BasisCache {
    /// The cache in `dir`, created if needed.
    ///
    /// # Errors
    /// [`PipelineError::On`] naming the folder if it cannot be created.
    pub fn new(dir: &Path) -> Result<Self, PipelineError> {
        std::fs::create_dir_all(dir)
            .map_err(|e| PipelineError::on(dir.display().to_string(), e))?;
        Ok(BasisCache {
            dir: dir.to_path_buf(),
        })
    }

    fn paths(&self, key: u64) -> [PathBuf; 3] {
        ["values", "vectors", "mass"].map(|w| self.dir.join(format!("{key:016x}.{w}.npy")))
    }

    /// The cached basis of `key` if present and of `n` vertices and `k` functions.
    pub fn load(&self, key: u64, n: usize, k: usize) -> Option<Eigenbasis> {
        let [pv, pe, pm] = self.paths(key);
        let (v, e, m) = (
            read_matrix(&pv).ok()?,
            read_matrix(&pe).ok()?,
            read_matrix(&pm).ok()?,
        );
        if v.data.len() != k || (e.rows, e.cols) != (n, k) || m.data.len() != n {
            return None;
        }
        Some(Eigenbasis {
            eigenvalues: v.data,
            vectors: Mat::from_fn(n, k, |i, j| e.data[i * k + j]),
            mass: m.data,
        })
    }

    /// Store `basis` under `key`.
    ///
    /// # Errors
    /// [`PipelineError::Format`] if a file cannot be written.
    pub fn store(&self, key: u64, basis: &Eigenbasis) -> Result<(), PipelineError> {
        let (n, k) = (basis.n(), basis.k());
        let mut rows = vec![0.0; n * k];
        for j in 0..k {
            for (i, v) in basis.vectors.col(j).iter().enumerate() {
                rows[i * k + j] = *v;
            }
        }
        let [pv, pe, pm] = self.paths(key);
        write_atomic(&pe, &npy_bytes(&rows, n, Some(k)))?;
        write_atomic(&pm, &npy_bytes(&basis.mass, n, None))?;
        // The values last: an entry without them is incomplete and recomputed.
        write_atomic(&pv, &npy_bytes(&basis.eigenvalues, k, None))?;
        Ok(())
    }
}
