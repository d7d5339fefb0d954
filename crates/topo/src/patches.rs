//! A test family of discontinuous point maps: the ground truth with patches mirrored or shuffled.
//!
//! From a ground-truth `gt_p2p_21` (vertex of shape 1 for each vertex of shape 2) and a symmetry
//! `sym1` of shape 1 (an involution, e.g. the left-right map of a human template), `k` patches of
//! shape 2 are chosen and the map is replaced on them:
//!
//! * [`PatchKind::Mirrored`]: `p2p_21[y] = sym1[gt_p2p_21[y]]` on the patch — a patch sent to the
//!   mirror image of where it belongs (the perturbation of the paper's section 7.3);
//! * [`PatchKind::Shuffled`]: the patch `P` is sent onto the ground-truth image of another patch
//!   `Q`: the vertices of `P` and of `Q`, each sorted by geodesic distance from its centre (ties by
//!   index), are matched by rank, `i`-th of `P` to the `floor(i |Q| / |P|)`-th of `Q`, and
//!   `p2p_21[y] = gt_p2p_21[q(y)]` — a patch teleported elsewhere, roughly preserving distance to
//!   the patch centre.
//!
//! Patches ([`PatchShape`]) are either `k` of the cells of a geodesic Voronoi partition of shape 2
//! into `cells` random seeds, or geodesic balls of a given radius around `k` random vertices
//! (overlapping balls: the later patch wins). Everything is drawn from one ChaCha8 stream seeded
//! with [`PatchOptions::seed`]. Cost: one distance field per patch centre (plus one per cell for
//! Voronoi patches) and `O(n2 log n2)`.

use crate::TopoError;
use rand::seq::index::sample;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_geometry::geodesic::{voronoi_regions, HeatGeodesics};

/// What replaces the map on a patch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PatchKind {
    /// `sym1 o gt` on the patch.
    Mirrored,
    /// The ground truth of another patch (module doc).
    Shuffled,
}

/// How patches are shaped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PatchShape {
    /// `k` random cells of a geodesic Voronoi partition of shape 2 into `cells` random seeds
    /// (`cells >= k`; for [`PatchKind::Shuffled`], `cells >= k + 1`).
    Voronoi {
        /// Number of cells of the partition.
        cells: usize,
    },
    /// Geodesic balls `{y : d(c, y) < radius}` around `k` random centres (radius in the units of
    /// the coordinates).
    Ball {
        /// Ball radius.
        radius: f64,
    },
}

/// Options of [`perturbed_p2p_21`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchOptions {
    /// Number of perturbed patches `k`.
    pub patches: usize,
    /// Mirrored or shuffled.
    pub kind: PatchKind,
    /// Voronoi cells or geodesic balls.
    pub shape: PatchShape,
    /// Seed of the ChaCha8 stream all choices are drawn from.
    pub seed: u64,
}

/// A perturbed map and where it was perturbed.
#[derive(Debug, Clone)]
pub struct PerturbedMap {
    /// The perturbed `p2p_21` (length `n2`).
    pub p2p_21: Vec<usize>,
    /// `patch[y]` = the index of the patch vertex `y` belongs to, or `None` where the ground truth is
    /// kept.
    pub patch: Vec<Option<usize>>,
    /// The centre (seed) vertex of each patch on shape 2.
    pub centres: Vec<usize>,
}

impl PerturbedMap {
    /// Fraction of shape 2's vertices whose image differs from the ground truth's.
    pub fn changed_fraction(&self, gt_p2p_21: &[usize]) -> f64 {
        let changed = self
            .p2p_21
            .iter()
            .zip(gt_p2p_21)
            .filter(|(a, b)| a != b)
            .count();
        changed as f64 / self.p2p_21.len().max(1) as f64
    }
}

/// The ground truth `gt_p2p_21` (length `geo2.n_vertices()`, entries vertices of shape 1) with `k`
/// patches of shape 2 perturbed as `options` says (module doc). `sym1` is a map of shape 1 to
/// itself (length `n1`), only used by [`PatchKind::Mirrored`].
///
/// # Errors
/// [`TopoError::InvalidArgument`] if the lengths do not match, an entry is out of range, `k` is 0,
/// there are not enough cells or vertices for the patches, or the radius is not positive and
/// finite; the geometry errors of the distance fields.
pub fn perturbed_p2p_21(
    gt_p2p_21: &[usize],
    sym1: &[usize],
    geo2: &HeatGeodesics,
    options: &PatchOptions,
) -> Result<PerturbedMap, TopoError> {
    let n2 = geo2.n_vertices();
    let n1 = sym1.len();
    if gt_p2p_21.len() != n2 {
        return Err(TopoError::InvalidArgument(format!(
            "gt_p2p_21 has {} entries for a shape 2 of {n2} vertices",
            gt_p2p_21.len()
        )));
    }
    if let Some((y, &x)) = gt_p2p_21.iter().enumerate().find(|(_, &x)| x >= n1) {
        return Err(TopoError::InvalidArgument(format!(
            "gt_p2p_21[{y}] = {x} but shape 1 has {n1} vertices (the length of sym1)"
        )));
    }
    if let Some((x, &s)) = sym1.iter().enumerate().find(|(_, &s)| s >= n1) {
        return Err(TopoError::InvalidArgument(format!(
            "sym1[{x}] = {s} is not a vertex of shape 1 ({n1} vertices)"
        )));
    }
    let k = options.patches;
    let extra = usize::from(options.kind == PatchKind::Shuffled);
    if k == 0 {
        return Err(TopoError::InvalidArgument("0 patches requested".into()));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    // Patches as vertex lists, plus (for shuffling) the partner patch of each.
    let (patches, centres, partners): (Vec<Vec<usize>>, Vec<usize>, Vec<Vec<usize>>) =
        match options.shape {
            PatchShape::Voronoi { cells } => {
                if cells < k + extra || cells > n2 {
                    return Err(TopoError::InvalidArgument(format!(
                        "{k} {:?} patches need at least {} of the cells and at most {n2} cells, \
                         got {cells}",
                        options.kind,
                        k + extra
                    )));
                }
                let seeds = sample(&mut rng, n2, cells).into_vec();
                let labels = voronoi_regions(geo2, &seeds)?;
                let mut members = vec![Vec::new(); cells];
                for (y, &l) in labels.iter().enumerate() {
                    members[l].push(y);
                }
                let chosen = sample(&mut rng, cells, k).into_vec();
                let mut partners = Vec::new();
                if options.kind == PatchKind::Shuffled {
                    for &c in &chosen {
                        let mut q = rng.random_range(0..cells - 1);
                        if q >= c {
                            q += 1;
                        }
                        partners.push(q);
                    }
                }
                let sorted = |cell: usize| -> Result<Vec<usize>, TopoError> {
                    sort_by_distance(geo2, seeds[cell], &members[cell])
                };
                let patches = chosen
                    .iter()
                    .map(|&c| sorted(c))
                    .collect::<Result<Vec<_>, _>>()?;
                let partner_lists = partners
                    .iter()
                    .map(|&q| sorted(q))
                    .collect::<Result<Vec<_>, _>>()?;
                (
                    patches,
                    chosen.iter().map(|&c| seeds[c]).collect(),
                    partner_lists,
                )
            }
            PatchShape::Ball { radius } => {
                if !(radius > 0.0 && radius.is_finite()) {
                    return Err(TopoError::InvalidArgument(format!(
                        "patch radius {radius} must be positive and finite"
                    )));
                }
                if k * (1 + extra) > n2 {
                    return Err(TopoError::InvalidArgument(format!(
                        "{k} patches need {} centres on a shape of {n2} vertices",
                        k * (1 + extra)
                    )));
                }
                let all = sample(&mut rng, n2, k * (1 + extra)).into_vec();
                let centres = all[..k].to_vec();
                let ball = |c: usize| -> Result<Vec<usize>, TopoError> {
                    let d = geo2.distance_from(c)?;
                    let mut v: Vec<usize> = (0..n2).filter(|&y| d[y] < radius).collect();
                    v.sort_by(|&a, &b| d[a].total_cmp(&d[b]).then(a.cmp(&b)));
                    Ok(v)
                };
                let patches = centres
                    .iter()
                    .map(|&c| ball(c))
                    .collect::<Result<Vec<_>, _>>()?;
                let partners = all[k..]
                    .iter()
                    .map(|&c| ball(c))
                    .collect::<Result<Vec<_>, _>>()?;
                (patches, centres, partners)
            }
        };
    let mut p2p = gt_p2p_21.to_vec();
    let mut patch = vec![None; n2];
    for (i, members) in patches.iter().enumerate() {
        for (rank, &y) in members.iter().enumerate() {
            p2p[y] = match options.kind {
                PatchKind::Mirrored => sym1[gt_p2p_21[y]],
                PatchKind::Shuffled => {
                    let q = &partners[i];
                    gt_p2p_21[q[rank * q.len() / members.len()]]
                }
            };
            patch[y] = Some(i);
        }
    }
    Ok(PerturbedMap {
        p2p_21: p2p,
        patch,
        centres,
    })
}

/// `members` sorted by heat-method distance from `centre` (ties by index).
fn sort_by_distance(
    geo: &HeatGeodesics,
    centre: usize,
    members: &[usize],
) -> Result<Vec<usize>, TopoError> {
    let d = geo.distance_from(centre)?;
    let mut v = members.to_vec();
    v.sort_by(|&a, &b| d[a].total_cmp(&d[b]).then(a.cmp(&b)));
    Ok(v)
}
