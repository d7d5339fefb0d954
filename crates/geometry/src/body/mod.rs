//! A procedural articulated body (a mannequin: torso, head, two arms, two legs) in any pose, and
//! pairs of posed bodies with their ground-truth correspondence, for demos and tests of shape
//! matching.
//!
//! # The body
//! [`Body::new`] builds a closed, consistently oriented, genus-0 triangle mesh that is **exactly
//! mirror symmetric** through the plane `x = 0` in its rest pose, with its vertex symmetry map
//! [`Body::sym`] (an involution without fixed points off the plane: `sym[v]` is the vertex at the
//! mirror image of `v`'s position, bit for bit). Coordinates are in metres-like units: `y` up (the
//! soles at `y = 0.012`, the top of the head at `y = 1.718`, the hands at `x = +-0.645`, depth
//! `|z| <= 0.099`), the body faces `+z`, its **left** is the `+x` side; the rest pose is an "A"
//! pose (arms 40 degrees below horizontal). Total area about 1.42.
//!
//! Construction (see the submodules): a box-modelled quad control cage ([`CageLayout`]) is
//! subdivided by Catmull-Clark `level` times, every vertex is moved to its position on the smooth
//! limit surface, and every quad is split along the diagonal with the larger smallest angle (the
//! mirror quad along the mirrored diagonal). The mirror map is carried through each step
//! combinatorially, and positions are symmetrised exactly. Skinning weights (10 bones) are set on
//! the cage and subdivided with the positions, so they are smooth over the surface and the same
//! function of the surface point at every resolution.
//!
//! | [`Resolution`] | Catmull-Clark levels | vertices, [`CageLayout::Standard`] | vertices, [`CageLayout::Alternate`] |
//! |---|---|---|---|
//! | `Low` | 0 (the cage on its limit surface) | 1,682 | 1,450 |
//! | `Medium` (default) | 1 | 6,722 | 5,794 |
//! | `High` | 2 | 26,882 | 23,170 |
//!
//! A closed genus-0 mesh has `2V - 4` faces. The mean edge length is about 0.033 (`Low`), 0.017
//! (`Medium`), 0.008 (`High`); the smallest triangle angle is above 19 degrees at every
//! resolution (measured in `tests/body.rs`). Building costs `O(V log V)`; posing costs `O(V)` (10
//! bones per vertex).
//!
//! Hand-written rather than taken from a crate: no maintained Rust crate does Catmull-Clark
//! subdivision with limit positions while carrying per-vertex data and a symmetry map, nor
//! dual-quaternion skinning; each is a few dozen lines here, tested against a slow reference
//! (repeated subdivision; Rodrigues rotations along the joint chain).
//!
//! # Poses
//! [`Body::posed`] deforms the rest pose by dual-quaternion skinning with joint angles from a
//! [`Pose`] (presets [`Pose::rest`], [`Pose::walking`], [`Pose::arms_raised`], [`Pose::waving`],
//! [`Pose::crouching`], and [`Pose::random`] from a seed). The deformation is rigid on each limb
//! segment and bends smoothly at the joints, so two poses of one body are a near-isometric pair
//! whose correspondence is the identity on vertices. Measured at `Medium` (`tests/body.rs`,
//! `cargo test -p tofu-geometry --test body -- --nocapture`), rest to [`Pose::walking`]: edge
//! lengths change by `|l2 / l1 - 1|` = 1.6 % on average, 5.5 % at the 90th percentile and 22 % at
//! most (where the thigh meets the buttock; the joints stretch, the limbs are rigid); geodesic
//! distances between hands, feet and head change by at most 3.4 % (1.1 % on average over all
//! vertices farther than 0.2 from them); the first 30 Laplace-Beltrami eigenvalues by at most
//! 1.6 %. The other presets and random poses: mean 1.4-2.9 %, maximum 33-42 %.
//!
//! # Pairs
//! [`body_pair`] returns two posed bodies and the ground truth in the direction of the rest of
//! tofu (`p2p_21`, see docs/architecture.md): `gt_21[i]` is the vertex of shape 1 that vertex
//! `i` of shape 2 corresponds to. Shape 2's vertices are shuffled by default so that the identity
//! is never the answer; it can also be **remeshed** (built from the other cage, a different
//! connectivity and vertex count) and given another [`Physique`] (a non-isometric pair).

mod cage;
mod skeleton;
mod subdivision;

pub use cage::{CageLayout, Physique, PHYSIQUE_RANGE};
pub use skeleton::{Bone, Pose, RandomRanges, N_BONES, RANDOM_RANGES};

use crate::{GeometryError, TriMesh};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use skeleton::{bone_duals, skin_point, Skeleton};
use subdivision::QuadMesh;

/// How finely the body is meshed: the number of Catmull-Clark levels applied to the cage (see
/// the table in the module documentation for the vertex counts).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Resolution {
    /// No subdivision, the cage moved to its limit surface: 1,682 vertices (standard cage), for
    /// fast tests.
    Low,
    /// One level: 6,722 vertices (standard cage), about the size of a FAUST mesh.
    #[default]
    Medium,
    /// Two levels: 26,882 vertices (standard cage).
    High,
}

impl Resolution {
    /// The number of Catmull-Clark levels (0, 1 or 2).
    pub fn levels(self) -> usize {
        match self {
            Resolution::Low => 0,
            Resolution::Medium => 1,
            Resolution::High => 2,
        }
    }
}

/// Position (3) and skinning weights of a vertex.
const ROW: usize = 3 + N_BONES;

/// An articulated body in its rest pose, with its mirror map, skinning weights and skeleton.
#[derive(Clone, Debug)]
pub struct Body {
    rest: TriMesh,
    sym: Vec<usize>,
    weights: Vec<[f64; N_BONES]>,
    skeleton: Skeleton,
    physique: Physique,
    resolution: Resolution,
    layout: CageLayout,
}

impl Body {
    /// Build the body with `physique` at `resolution` from the cage `layout` (see the module
    /// documentation). Deterministic (no randomness). Cost `O(V log V)`.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if a physique factor is outside [`PHYSIQUE_RANGE`] or
    /// not finite; [`GeometryError::Numerical`] if the construction's internal checks fail (the
    /// cage's mirror map cannot be found), which the tests show does not happen in that range.
    pub fn new(
        physique: &Physique,
        resolution: Resolution,
        layout: CageLayout,
    ) -> Result<Body, GeometryError> {
        physique.check()?;
        let (mesh, skeleton) = limit_mesh(physique, resolution, layout)?;
        // The diagonals are chosen on the default physique, so that every physique has the same
        // connectivity (and the identity is the exact correspondence between physiques).
        let faces = if *physique == Physique::default() {
            mesh.triangulate()?
        } else {
            limit_mesh(&Physique::default(), resolution, layout)?
                .0
                .triangulate()?
        };
        let positions = mesh.rows.iter().map(|r| [r[0], r[1], r[2]]).collect();
        let weights = mesh
            .rows
            .iter()
            .map(|r| {
                let mut w = [0.0; N_BONES];
                for b in 0..N_BONES {
                    // Subdivision keeps weights in [0, 1] and summing to 1 up to rounding.
                    w[b] = r[3 + b].max(0.0);
                }
                let s: f64 = w.iter().sum();
                w.map(|x| x / s)
            })
            .collect();
        Ok(Body {
            rest: TriMesh::new(positions, faces)?,
            sym: mesh.sym,
            weights,
            skeleton,
            physique: *physique,
            resolution,
            layout,
        })
    }

    /// The standard body: default physique, [`Resolution::Medium`], [`CageLayout::Standard`]
    /// (6,722 vertices).
    ///
    /// # Errors
    /// As [`Body::new`] (never for these arguments).
    pub fn standard() -> Result<Body, GeometryError> {
        Body::new(
            &Physique::default(),
            Resolution::Medium,
            CageLayout::Standard,
        )
    }

    /// The rest-pose mesh (exactly mirror symmetric through `x = 0`).
    pub fn rest(&self) -> &TriMesh {
        &self.rest
    }

    /// The mirror map: `sym()[v]` is the vertex at the mirror image `(-x, y, z)` of vertex `v`'s
    /// rest position (exactly). An involution; it maps faces to faces (with reversed orientation).
    pub fn sym(&self) -> &[usize] {
        &self.sym
    }

    /// The skinning weights, one row of [`N_BONES`] non-negative weights summing to 1 per vertex,
    /// indexed by [`Bone`] (`weights()[v][Bone::LeftForearm as usize]`).
    pub fn weights(&self) -> &[[f64; N_BONES]] {
        &self.weights
    }

    /// The body part of every vertex: the bone with the largest skinning weight (ties to the
    /// first in [`Bone::ALL`] order, except that a vertex and its mirror image always get mirror
    /// bones). Useful as region indicators ("left hand" is `Bone::LeftForearm` beyond the wrist,
    /// ...). Cost `O(V N_BONES)`.
    pub fn parts(&self) -> Vec<Bone> {
        (0..self.n_vertices())
            .map(|v| {
                // Decide on the vertex with the smaller index of each mirror pair, mirror the other.
                let s = self.sym[v];
                let u = v.min(s);
                let w = &self.weights[u];
                let best = (0..N_BONES).fold(0, |b, k| if w[k] > w[b] { k } else { b });
                let bone = Bone::ALL[best];
                if u == v {
                    bone
                } else {
                    bone.mirror()
                }
            })
            .collect()
    }

    /// The rest-pose pivot (joint centre) of `bone`; the torso's is the origin.
    pub fn pivot(&self, bone: Bone) -> [f64; 3] {
        self.skeleton.pivots[bone as usize]
    }

    /// The physique, resolution and cage this body was built with.
    pub fn parameters(&self) -> (Physique, Resolution, CageLayout) {
        (self.physique, self.resolution, self.layout)
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.rest.n_vertices()
    }

    /// The body in `pose`: same faces, vertex `v` moved by the dual-quaternion blend of its bones'
    /// rigid motions (see [`Pose`] for the joint conventions). `posed(&Pose::rest())` is the rest
    /// mesh up to rounding. Cost `O(V N_BONES)`.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if an angle is not finite or exceeds `2 pi` in
    /// magnitude.
    pub fn posed(&self, pose: &Pose) -> Result<TriMesh, GeometryError> {
        pose.check()?;
        let duals = bone_duals(&self.skeleton, pose);
        let v = self
            .rest
            .vertices()
            .iter()
            .zip(&self.weights)
            .map(|(&x, w)| skin_point(&duals, w, x))
            .collect();
        TriMesh::new(v, self.rest.faces().to_vec())
    }
}

/// The cage of `layout` with `physique`, subdivided `resolution.levels()` times, moved to the
/// limit surface and symmetrised; with the skeleton.
fn limit_mesh(
    physique: &Physique,
    resolution: Resolution,
    layout: CageLayout,
) -> Result<(QuadMesh<ROW>, Skeleton), GeometryError> {
    let cage = cage::build_cage(physique, layout);
    let sym = mirror_map(&cage.positions)?;
    let rows = cage
        .positions
        .iter()
        .zip(&cage.weights)
        .map(|(p, w)| {
            let mut r = [0.0; ROW];
            r[..3].copy_from_slice(p);
            r[3..].copy_from_slice(w);
            r
        })
        .collect();
    let mut mirror_component = [0usize; ROW];
    for (d, m) in mirror_component.iter_mut().enumerate().take(3) {
        *m = d;
    }
    for b in Bone::ALL {
        mirror_component[3 + b as usize] = 3 + b.mirror() as usize;
    }
    let mut mesh = QuadMesh::<ROW> {
        rows,
        quads: cage.quads,
        sym,
    };
    mesh.symmetrize(&mirror_component);
    for _ in 0..resolution.levels() {
        mesh = mesh.subdivide()?;
    }
    let mut mesh = mesh.limit();
    mesh.symmetrize(&mirror_component);
    Ok((mesh, cage.skeleton))
}

/// The vertex at the mirror image of every cage vertex (exact match up to `1e-9`), checked to be
/// an involution. Cost `O(V^2)` on the ~400-vertex cage.
fn mirror_map(p: &[[f64; 3]]) -> Result<Vec<usize>, GeometryError> {
    let mut sym = Vec::with_capacity(p.len());
    for (v, a) in p.iter().enumerate() {
        let target = [-a[0], a[1], a[2]];
        let (best, d) = p
            .iter()
            .enumerate()
            .map(|(w, b)| (w, crate::mesh::norm(crate::mesh::sub(*b, target))))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap_or((v, f64::INFINITY));
        if d > 1e-9 {
            return Err(GeometryError::Numerical(format!(
                "cage vertex {v} at {a:?} has no mirror image (nearest at distance {d})"
            )));
        }
        sym.push(best);
    }
    if let Some(v) = (0..sym.len()).find(|&v| sym[sym[v]] != v) {
        return Err(GeometryError::Numerical(format!(
            "cage mirror map is not an involution at vertex {v}"
        )));
    }
    Ok(sym)
}

/// Options of [`body_pair`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyPairOptions {
    /// Seed of the shuffle of shape 2's vertices (ChaCha8; same seed, same pair on every
    /// platform). Default 0.
    pub seed: u64,
    /// Mesh resolution of both shapes. Default [`Resolution::Medium`].
    pub resolution: Resolution,
    /// Pose of shape 1. Default [`Pose::rest`].
    pub pose1: Pose,
    /// Pose of shape 2. Default [`Pose::walking`].
    pub pose2: Pose,
    /// Physique of shape 1. Default [`Physique::default`].
    pub physique1: Physique,
    /// Physique of shape 2 (a different one makes the pair non-isometric). Default
    /// [`Physique::default`].
    pub physique2: Physique,
    /// Shuffle shape 2's vertex order by a seeded random permutation (faces renumbered). Default
    /// `true`.
    pub shuffle: bool,
    /// Build shape 2 from the other cage ([`CageLayout::Alternate`]): a different connectivity and
    /// vertex count (5,794 instead of 6,722 at `Medium`). Default `false`.
    pub remesh: bool,
}

impl Default for BodyPairOptions {
    fn default() -> Self {
        BodyPairOptions {
            seed: 0,
            resolution: Resolution::Medium,
            pose1: Pose::rest(),
            pose2: Pose::walking(),
            physique1: Physique::default(),
            physique2: Physique::default(),
            shuffle: true,
            remesh: false,
        }
    }
}

impl BodyPairOptions {
    /// The defaults with both poses drawn from `seed`: `pose1 = Pose::random(2 seed)`,
    /// `pose2 = Pose::random(2 seed + 1)`, and `seed` for the shuffle; so every seed gives another
    /// near-isometric pair (neither shape in the symmetric rest pose).
    pub fn random_poses(seed: u64) -> BodyPairOptions {
        BodyPairOptions {
            seed,
            pose1: Pose::random(seed.wrapping_mul(2)),
            pose2: Pose::random(seed.wrapping_mul(2).wrapping_add(1)),
            ..BodyPairOptions::default()
        }
    }
}

/// Two posed bodies and their ground-truth correspondence, from [`body_pair`].
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPair {
    /// Shape 1: the standard-cage body with `physique1` in `pose1`, vertices in template order.
    pub shape1: TriMesh,
    /// Shape 2: the body with `physique2` in `pose2` (alternate cage if remeshed), vertices
    /// shuffled if asked.
    pub shape2: TriMesh,
    /// Ground truth `p2p_21`: for each vertex `i` of shape 2, its vertex `gt_21[i]` on shape 1.
    /// Without remeshing it is the exact correspondence (a bijection: shape 2's vertex `i` is the
    /// same surface point as shape 1's vertex `gt_21[i]`). With remeshing it is the vertex of
    /// shape 1's rest pose nearest (Euclidean) to shape 2's vertex in the rest pose, both bodies
    /// taken with `physique1` (not a bijection; off by at most about one edge length).
    pub gt_21: Vec<usize>,
    /// Mirror map of shape 1 (`sym1[v]`: the left-right mirror vertex of `v`, an involution;
    /// exact in the rest pose).
    pub sym1: Vec<usize>,
    /// Mirror map of shape 2 in its own (shuffled) numbering.
    pub sym2: Vec<usize>,
    /// The shuffle: vertex `i` of shape 2 is vertex `order2[i]` of its unshuffled template (the
    /// mesh [`Body::posed`] returns). The identity when `shuffle` is false.
    pub order2: Vec<usize>,
    /// The body part of every vertex of shape 1 ([`Body::parts`]).
    pub parts1: Vec<Bone>,
    /// The body part of every vertex of shape 2, in its (shuffled) numbering.
    pub parts2: Vec<Bone>,
}

/// Build a pair of posed bodies with ground truth (see [`BodyPair`] for the conventions).
/// Deterministic from `options`. Cost: two or three [`Body::new`] and two [`Body::posed`]
/// (`O(V log V)`), plus `O(n1 n2)` nearest-vertex queries when remeshed.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] for a bad physique factor or pose angle (see
/// [`Physique::check`], [`Pose::check`]); those of [`Body::new`].
pub fn body_pair(options: &BodyPairOptions) -> Result<BodyPair, GeometryError> {
    let o = options;
    o.pose1.check()?;
    o.pose2.check()?;
    let body1 = Body::new(&o.physique1, o.resolution, CageLayout::Standard)?;
    let layout2 = if o.remesh {
        CageLayout::Alternate
    } else {
        CageLayout::Standard
    };
    let body2 = if layout2 == CageLayout::Standard && o.physique2 == o.physique1 {
        body1.clone()
    } else {
        Body::new(&o.physique2, o.resolution, layout2)?
    };
    let shape1 = body1.posed(&o.pose1)?;
    let template2 = body2.posed(&o.pose2)?;
    let n2 = template2.n_vertices();
    let mut order2: Vec<usize> = (0..n2).collect();
    if o.shuffle {
        let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
        for i in (1..n2).rev() {
            let j = rng.random_range(0..=i);
            order2.swap(i, j);
        }
    }
    let shape2 = template2.permuted(&order2)?;
    let mut inverse = vec![0usize; n2];
    for (i, &t) in order2.iter().enumerate() {
        inverse[t] = i;
    }
    let sym2 = order2.iter().map(|&t| inverse[body2.sym[t]]).collect();
    let gt_21 = if o.remesh {
        let rest2 = if o.physique2 == o.physique1 {
            body2.rest.clone()
        } else {
            Body::new(&o.physique1, o.resolution, layout2)?.rest
        };
        let nearest = nearest_vertices(rest2.vertices(), body1.rest.vertices());
        order2.iter().map(|&t| nearest[t]).collect()
    } else {
        order2.clone()
    };
    let template_parts2 = body2.parts();
    Ok(BodyPair {
        parts1: body1.parts(),
        parts2: order2.iter().map(|&t| template_parts2[t]).collect(),
        shape1,
        sym1: body1.sym.clone(),
        shape2,
        gt_21,
        sym2,
        order2,
    })
}

/// For each query point, the index of the nearest point of `points` (ties to the lower index).
/// Brute force, `O(n_q n_p)`, parallel over queries (the result does not depend on the number of
/// threads).
fn nearest_vertices(queries: &[[f64; 3]], points: &[[f64; 3]]) -> Vec<usize> {
    queries
        .par_iter()
        .map(|q| {
            let mut best = (f64::INFINITY, 0usize);
            for (j, p) in points.iter().enumerate() {
                let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                if d < best.0 {
                    best = (d, j);
                }
            }
            best.1
        })
        .collect()
}
