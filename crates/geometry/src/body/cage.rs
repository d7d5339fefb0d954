//! The control cage of the body: a coarse closed quad mesh (a box-modelled mannequin) whose
//! Catmull-Clark limit surface is the body, with a skinning weight vector per cage vertex.
//!
//! Construction ("box modelling"): the torso is the surface of an `8 x (r + 4) x 4`-cell box
//! (`x`, `y`, `z`; `r` rows below the armpits, three for the arm, one above), its vertices pushed
//! onto rounded (super-elliptic, exponent 2.2) cross-sections that taper at the waist and the
//! shoulders; with 8 cells across, the mirror plane `x = 0` is a column of cage vertices and no
//! quad is its own mirror image. Five patches of that surface are **extruded** ring by ring into
//! limbs: the top-middle `4 x 2` patch into the neck and head (12-vertex rings), a `3 x 2` patch
//! high on each side into an arm (10-vertex rings), the two outer `3 x 4` patches of the bottom into
//! the legs (14-vertex rings). A limb is a straight axis `c(s) = q + s d` with a radius profile
//! `r(s)` (piecewise linear); ring `k` of `N` sits at `s_k = s_0 + (s_1 - s_0) k / (N - 1)`, its
//! vertices at `c(s_k) + r(s_k) (cos t U + sin t V)`, `t` the angle of the vertex in the patch's
//! grid and `(U, V)` the patch's axes turned by the minimal rotation from the patch normal to the
//! ring normal. The patch itself closes the limb as a domed cap (hand, foot, top of the head).
//! Every extrusion adds one ring and keeps the mesh a closed genus-0 quad mesh. The ring spacing
//! (about 0.032) matches the spacing around the limbs, so the quads are close to square.
//!
//! Two [`CageLayout`]s sample the same analytic body with different numbers of rings (and torso
//! rows), so their limit surfaces nearly coincide while their connectivities differ: this is the
//! "remeshed" second shape of a pair.
//!
//! Skinning weights are set per ring from its axial position `s`: the limb's membership
//! `m(s) = 1/2 + smoothstep((s - s_0) / w_m) / 2` (so the first ring is shared half-half with the
//! torso) and the distal bone's share `h(s) = smoothstep(1/2 + (s - s_joint) / w_j)` of it; torso
//! vertices within a radius `R` of a limb's base give it `smoothstep(1 - d / R) / 2` of theirs
//! (`smoothstep(t) = 3t^2 - 2t^3` on `[0, 1]`). Subdivision then smooths them into weights that vary
//! smoothly over the surface. The joints' blend widths (0.15 at the shoulder, 0.2 at the elbow,
//! 0.24 at the knee, `R` = 0.16 at the shoulders and 0.14 at the hips) trade locality against the
//! stretching of the skin as a joint bends.

use super::skeleton::{Bone, Skeleton, N_BONES};
use crate::mesh::{cross, dot, norm};
use crate::GeometryError;
use std::collections::{HashMap, HashSet};

/// Shape parameters of the body, as scale factors of the standard mannequin (all 1 by default).
/// Changing them gives a different "person": a pair with different physiques is not
/// near-isometric (its ground truth stays exact, see [`super::BodyPair`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Physique {
    /// Thickness of the torso and limbs (radii and torso width and depth).
    pub girth: f64,
    /// Length of the arms.
    pub arm_length: f64,
    /// Length of the legs.
    pub leg_length: f64,
    /// Size of the head and neck.
    pub head_size: f64,
}

impl Default for Physique {
    fn default() -> Self {
        Physique {
            girth: 1.0,
            arm_length: 1.0,
            leg_length: 1.0,
            head_size: 1.0,
        }
    }
}

/// The range every [`Physique`] factor must lie in.
pub const PHYSIQUE_RANGE: (f64, f64) = (0.6, 1.6);

impl Physique {
    /// A visibly different person: thicker (girth 1.15), shorter arms (0.9), longer legs (1.08),
    /// smaller head (0.92).
    pub fn stocky() -> Physique {
        Physique {
            girth: 1.15,
            arm_length: 0.9,
            leg_length: 1.08,
            head_size: 0.92,
        }
    }

    /// Check every factor is finite and within [`PHYSIQUE_RANGE`].
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] naming the first bad factor.
    pub fn check(&self) -> Result<(), GeometryError> {
        let (lo, hi) = PHYSIQUE_RANGE;
        for (name, v) in [
            ("girth", self.girth),
            ("arm_length", self.arm_length),
            ("leg_length", self.leg_length),
            ("head_size", self.head_size),
        ] {
            if !(v >= lo && v <= hi) {
                return Err(GeometryError::InvalidArgument(format!(
                    "physique factor {name} = {v} is outside [{lo}, {hi}]"
                )));
            }
        }
        Ok(())
    }
}

/// Which control cage a body is subdivided from. Both sample the same analytic body; they differ
/// in the number of rings along each limb and of torso rows, hence in connectivity and vertex count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CageLayout {
    /// Rings about 0.032 apart along the limbs (8, 19 and 27 rings on the head, each arm and each
    /// leg), 12 torso rows below the armpits; 1,682 cage vertices.
    #[default]
    Standard,
    /// Rings about 0.037 apart (7, 16 and 23 rings), 10 torso rows below the armpits; 1,450 cage
    /// vertices.
    Alternate,
}

impl CageLayout {
    /// (torso rows below the armpits, target spacing of the rings along the limbs).
    fn spacing(self) -> (usize, f64) {
        match self {
            CageLayout::Standard => (12, 0.032),
            CageLayout::Alternate => (10, 0.037),
        }
    }

    /// The number of rings over an axial length `length` of the standard physique (independent of
    /// the physique, so that every physique has the same connectivity).
    fn rings(self, length: f64) -> usize {
        ((length / self.spacing().1).round() as usize + 1).max(2)
    }
}

/// A closed quad mesh with per-vertex skinning weights and its mirror map.
#[derive(Clone, Debug)]
pub(crate) struct Cage {
    pub(crate) positions: Vec<[f64; 3]>,
    pub(crate) weights: Vec<[f64; N_BONES]>,
    pub(crate) quads: Vec<[usize; 4]>,
    pub(crate) skeleton: Skeleton,
}

const NX: usize = 8;
const NZ: usize = 4;
const Y_BOTTOM: f64 = 0.90;
const Y_ARMPIT: f64 = 1.25;
const Y_ARMTOP: f64 = 1.355;
const Y_TOP: f64 = 1.43;
const SHOULDER_SLOPE: f64 = 0.035;
const ARM_DROP: f64 = 40.0 * std::f64::consts::PI / 180.0;
const LEG_SPREAD: f64 = 3.0 * std::f64::consts::PI / 180.0;

fn lerp_knots(knots: &[(f64, f64)], x: f64) -> f64 {
    if x <= knots[0].0 {
        return knots[0].1;
    }
    for w in knots.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        if x <= x1 {
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
        }
    }
    knots[knots.len() - 1].1
}

fn half_width(y: f64, g: f64) -> f64 {
    g * lerp_knots(
        &[
            (0.90, 0.155),
            (1.08, 0.135),
            (1.25, 0.155),
            (1.36, 0.16),
            (1.43, 0.125),
        ],
        y,
    )
}

fn half_depth(y: f64, g: f64) -> f64 {
    g * lerp_knots(
        &[
            (0.90, 0.095),
            (1.08, 0.085),
            (1.25, 0.1),
            (1.36, 0.095),
            (1.43, 0.08),
        ],
        y,
    )
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    scale(a, 1.0 / norm(a))
}

/// Minimal rotation taking unit `a` to unit `b`, applied to `v` (Rodrigues; `a != -b`).
fn rotate_between(a: [f64; 3], b: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    let k = cross(a, b);
    let s = norm(k);
    let c = dot(a, b);
    if s < 1e-15 {
        return v;
    }
    let k = scale(k, 1.0 / s);
    let kv = cross(k, v);
    let kkv = dot(k, v);
    [
        v[0] * c + kv[0] * s + k[0] * kkv * (1.0 - c),
        v[1] * c + kv[1] * s + k[1] * kkv * (1.0 - c),
        v[2] * c + kv[2] * s + k[2] * kkv * (1.0 - c),
    ]
}

/// A torso lattice point `(i, j, k)` on the box surface, placed on the rounded cross-section.
fn torso_point(i: usize, y: f64, k: usize, g: f64) -> [f64; 3] {
    let xn = -1.0 + 2.0 * i as f64 / NX as f64;
    let zn = -1.0 + 2.0 * k as f64 / NZ as f64;
    let inf = xn.abs().max(zn.abs());
    let p = 2.2;
    let pn = (xn.abs().powf(p) + zn.abs().powf(p)).powf(1.0 / p);
    let s = if inf > 0.0 { inf / pn } else { 0.0 };
    [half_width(y, g) * xn * s, y, half_depth(y, g) * zn * s]
}

/// A region of the surface to extrude: its quads and, for each of its vertices, the normalised
/// grid coordinates `(a, b)` in `[-1, 1]^2` (boundary where `max(|a|, |b|) = 1`).
struct Patch {
    faces: Vec<usize>,
    coords: Vec<(usize, f64, f64)>,
}

/// One limb: its patch frame and axial description.
struct Limb {
    n0: [f64; 3],
    u0: [f64; 3],
    v0: [f64; 3],
    origin: [f64; 3],
    dir: [f64; 3],
    s_first: f64,
    s_last: f64,
    s_cap: f64,
    radius: Vec<(f64, f64)>,
    proximal: Bone,
    distal: Option<(Bone, f64)>,
    membership_width: f64,
    joint_width: f64,
    /// Centre of the patch on the torso, and the radius about it within which torso vertices
    /// take part of the limb's motion.
    base: [f64; 3],
    torso_radius: f64,
}

/// `3t^2 - 2t^3` on `[0, 1]`, clamped outside.
fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl Limb {
    fn weights(&self, s: f64) -> [f64; N_BONES] {
        let m = 0.5 + 0.5 * smoothstep((s - self.s_first) / self.membership_width);
        let mut w = [0.0; N_BONES];
        w[Bone::Torso as usize] = 1.0 - m;
        match self.distal {
            None => w[self.proximal as usize] = m,
            Some((d, sj)) => {
                let h = smoothstep(0.5 + (s - sj) / self.joint_width);
                w[self.proximal as usize] = m * (1.0 - h);
                w[d as usize] = m * h;
            }
        }
        w
    }
}

struct Builder {
    positions: Vec<[f64; 3]>,
    weights: Vec<[f64; N_BONES]>,
    quads: Vec<[usize; 4]>,
    dead: HashSet<usize>,
}

impl Builder {
    fn push(&mut self, p: [f64; 3], w: [f64; N_BONES]) -> usize {
        self.positions.push(p);
        self.weights.push(w);
        self.positions.len() - 1
    }

    /// Extrude `patch`: copy its vertices, move its faces to the copies, join the old and new
    /// boundaries by side quads; the old interior vertices become unreferenced.
    fn extrude(&mut self, patch: &mut Patch) {
        let mut map = HashMap::new();
        for &(v, _, _) in &patch.coords {
            let (p, w) = (self.positions[v], self.weights[v]);
            map.insert(v, self.push(p, w));
        }
        let directed: HashSet<(usize, usize)> = patch
            .faces
            .iter()
            .flat_map(|&f| {
                let q = self.quads[f];
                (0..4).map(move |i| (q[i], q[(i + 1) % 4]))
            })
            .collect();
        let mut boundary = Vec::new();
        let mut on_boundary = HashSet::new();
        for &f in &patch.faces {
            let q = self.quads[f];
            for i in 0..4 {
                let (a, b) = (q[i], q[(i + 1) % 4]);
                if !directed.contains(&(b, a)) {
                    boundary.push((a, b));
                    on_boundary.insert(a);
                    on_boundary.insert(b);
                }
            }
        }
        for &f in &patch.faces {
            self.quads[f] = self.quads[f].map(|v| map[&v]);
        }
        for (a, b) in boundary {
            self.quads.push([a, b, map[&b], map[&a]]);
        }
        for c in &mut patch.coords {
            if !on_boundary.contains(&c.0) {
                self.dead.insert(c.0);
            }
            c.0 = map[&c.0];
        }
    }

    /// Extrude `limb` from `patch` ring by ring and close it with the patch as a cap.
    fn grow(&mut self, mut patch: Patch, limb: &Limb, rings: usize) {
        let frame = |t: [f64; 3]| {
            (
                rotate_between(limb.n0, t, limb.u0),
                rotate_between(limb.n0, t, limb.v0),
            )
        };
        let mut last = (limb.origin, limb.dir, limb.dir, 0.0, limb.s_first);
        for k in 0..rings {
            self.extrude(&mut patch);
            let s = limb.s_first + (limb.s_last - limb.s_first) * k as f64 / (rings - 1) as f64;
            let t = if k == 0 {
                unit(add(limb.n0, limb.dir))
            } else {
                limb.dir
            };
            let (u, v) = frame(t);
            let c = add(limb.origin, scale(limb.dir, s));
            let r = lerp_knots(&limb.radius, s);
            let w = limb.weights(s);
            for &(i, a, b) in &patch.coords {
                let l = (a * a + b * b).sqrt();
                let p = if a.abs().max(b.abs()) == 1.0 {
                    add(c, add(scale(u, r * a / l), scale(v, r * b / l)))
                } else {
                    c
                };
                self.positions[i] = p;
                self.weights[i] = w;
            }
            last = (c, u, v, r, s);
        }
        let (c, u, v, r, s) = last;
        let w = limb.weights(s);
        for &(i, a, b) in &patch.coords {
            if a.abs().max(b.abs()) < 1.0 {
                let rho = a.abs().max(b.abs());
                let l = (a * a + b * b).sqrt();
                let (da, db) = if l > 0.0 { (a / l, b / l) } else { (0.0, 0.0) };
                let dome = (1.0 - rho * rho).sqrt() * (limb.s_cap - s);
                self.positions[i] = add(
                    add(c, scale(limb.dir, dome)),
                    add(scale(u, r * rho * da), scale(v, r * rho * db)),
                );
                self.weights[i] = w;
            }
        }
    }
}

/// Build the control cage of the body with `physique` and `layout`. Cost `O(V log V)` for its
/// `V` (1,682 or 1,450) vertices.
pub(crate) fn build_cage(physique: &Physique, layout: CageLayout) -> Cage {
    let (lower_rows, _) = layout.spacing();
    let (head_rings, arm_rings, leg_rings) =
        (layout.rings(0.22), layout.rings(0.56), layout.rings(0.82));
    // Rows: `lower_rows` uniform rows up to the armpit, three for the arm patch, one above it.
    let ny = lower_rows + 4;
    let g = physique.girth;
    let ys: Vec<f64> = (0..=ny)
        .map(|j| {
            if j <= lower_rows {
                Y_BOTTOM + (Y_ARMPIT - Y_BOTTOM) * j as f64 / lower_rows as f64
            } else if j <= lower_rows + 3 {
                Y_ARMPIT + (Y_ARMTOP - Y_ARMPIT) * (j - lower_rows) as f64 / 3.0
            } else {
                Y_TOP
            }
        })
        .collect();

    // The box surface: one vertex per lattice point with an extreme coordinate.
    let mut b = Builder {
        positions: Vec::new(),
        weights: Vec::new(),
        quads: Vec::new(),
        dead: HashSet::new(),
    };
    let mut index: HashMap<(usize, usize, usize), usize> = HashMap::new();
    let mut torso_w = [0.0; N_BONES];
    torso_w[Bone::Torso as usize] = 1.0;
    for (j, &yj) in ys.iter().enumerate() {
        for k in 0..=NZ {
            for i in 0..=NX {
                if i == 0 || i == NX || j == 0 || j == ny || k == 0 || k == NZ {
                    let xn = -1.0 + 2.0 * i as f64 / NX as f64;
                    let y = if j == ny {
                        yj - SHOULDER_SLOPE * xn * xn
                    } else {
                        yj
                    };
                    let v = b.push(torso_point(i, y, k, g), torso_w);
                    index.insert((i, j, k), v);
                }
            }
        }
    }
    let id = |i: usize, j: usize, k: usize| index[&(i, j, k)];
    // Quads keyed by (face, cell) to find patches: face 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z.
    let mut cell: HashMap<(u8, usize, usize), usize> = HashMap::new();
    let mut add_quad = |b: &mut Builder, key: (u8, usize, usize), q: [usize; 4]| {
        cell.insert(key, b.quads.len());
        b.quads.push(q);
    };
    for j in 0..ny {
        for k in 0..NZ {
            let q = [
                id(NX, j, k),
                id(NX, j + 1, k),
                id(NX, j + 1, k + 1),
                id(NX, j, k + 1),
            ];
            add_quad(&mut b, (0, j, k), q);
            let q = [
                id(0, j, k),
                id(0, j, k + 1),
                id(0, j + 1, k + 1),
                id(0, j + 1, k),
            ];
            add_quad(&mut b, (1, j, k), q);
        }
    }
    for i in 0..NX {
        for k in 0..NZ {
            let q = [
                id(i, ny, k),
                id(i, ny, k + 1),
                id(i + 1, ny, k + 1),
                id(i + 1, ny, k),
            ];
            add_quad(&mut b, (2, i, k), q);
            let q = [
                id(i, 0, k),
                id(i + 1, 0, k),
                id(i + 1, 0, k + 1),
                id(i, 0, k + 1),
            ];
            add_quad(&mut b, (3, i, k), q);
        }
    }
    for i in 0..NX {
        for j in 0..ny {
            let q = [
                id(i, j, NZ),
                id(i + 1, j, NZ),
                id(i + 1, j + 1, NZ),
                id(i, j + 1, NZ),
            ];
            add_quad(&mut b, (4, i, j), q);
            let q = [
                id(i, j, 0),
                id(i, j + 1, 0),
                id(i + 1, j + 1, 0),
                id(i + 1, j, 0),
            ];
            add_quad(&mut b, (5, i, j), q);
        }
    }

    let mut pivots = [[0.0; 3]; N_BONES];

    // Neck and head, from the top-middle 4 x 2 patch.
    let hs = physique.head_size;
    let head_patch = Patch {
        faces: (2..6)
            .flat_map(|i| (1..3).map(move |k| (i, k)))
            .map(|(i, k)| cell[&(2, i, k)])
            .collect(),
        coords: (2..=6)
            .flat_map(|i| (1..=3).map(move |k| (i, k)))
            .map(|(i, k)| (id(i, ny, k), (i as f64 - 4.0) / 2.0, k as f64 - 2.0))
            .collect(),
    };
    let head_origin = [0.0, Y_TOP, 0.0];
    let head = Limb {
        n0: [0.0, 1.0, 0.0],
        u0: [1.0, 0.0, 0.0],
        v0: [0.0, 0.0, 1.0],
        origin: head_origin,
        dir: [0.0, 1.0, 0.0],
        s_first: 0.03 * hs,
        s_last: 0.25 * hs,
        s_cap: 0.31 * hs,
        radius: [
            (0.03, 0.048),
            (0.08, 0.05),
            (0.13, 0.085),
            (0.19, 0.097),
            (0.25, 0.08),
        ]
        .map(|(s, r)| (s * hs, r * hs))
        .to_vec(),
        proximal: Bone::Head,
        distal: None,
        membership_width: 0.08 * hs,
        joint_width: 1.0,
        base: head_origin,
        torso_radius: 0.08 * hs,
    };
    pivots[Bone::Head as usize] = add(head_origin, [0.0, 0.02 * hs, 0.0]);
    let n_torso = b.positions.len();
    b.grow(head_patch, &head, head_rings);
    let mut limbs = vec![head];

    let la = physique.arm_length;
    let ll = physique.leg_length;
    let mut left_arm_dir = [0.0; 3];
    for sigma in [1.0f64, -1.0] {
        let left = sigma > 0.0;
        // Arm, from a 3 x 2 patch high on the side face.
        let side = if left { 0u8 } else { 1u8 };
        let ix = if left { NX } else { 0 };
        let y_c = 0.5 * (Y_ARMPIT + Y_ARMTOP);
        let j0 = lower_rows;
        let base = [sigma * half_width(y_c, g), y_c, 0.0];
        let origin = add(base, [sigma * 0.035 * g, 0.0, 0.0]);
        let dir = [sigma * ARM_DROP.cos(), -ARM_DROP.sin(), 0.0];
        if left {
            left_arm_dir = dir;
        }
        let patch = Patch {
            faces: (j0..j0 + 3)
                .flat_map(|j| (1..3).map(move |k| (j, k)))
                .map(|(j, k)| cell[&(side, j, k)])
                .collect(),
            coords: (j0..=j0 + 3)
                .flat_map(|j| (1..=3).map(move |k| (j, k)))
                .map(|(j, k)| {
                    (
                        id(ix, j, k),
                        (j as f64 - j0 as f64 - 1.5) / 1.5,
                        k as f64 - 2.0,
                    )
                })
                .collect(),
        };
        let (upper, fore) = if left {
            (Bone::LeftUpperArm, Bone::LeftForearm)
        } else {
            (Bone::RightUpperArm, Bone::RightForearm)
        };
        let s_elbow = 0.27 * la;
        let arm = Limb {
            n0: [sigma, 0.0, 0.0],
            u0: [0.0, 1.0, 0.0],
            v0: [0.0, 0.0, 1.0],
            origin,
            dir,
            s_first: 0.0,
            s_last: 0.56 * la,
            s_cap: 0.60 * la,
            radius: [
                (0.0, 0.058),
                (0.12, 0.05),
                (0.27, 0.042),
                (0.40, 0.04),
                (0.48, 0.032),
                (0.56, 0.036),
            ]
            .map(|(s, r)| (s * la, r * g))
            .to_vec(),
            proximal: upper,
            distal: Some((fore, s_elbow)),
            membership_width: 0.15 * la,
            joint_width: 0.2 * la,
            base,
            torso_radius: 0.16 * g,
        };
        pivots[upper as usize] = add(base, [sigma * 0.01 * g, 0.0, 0.0]);
        pivots[fore as usize] = add(origin, scale(dir, s_elbow));
        b.grow(patch, &arm, arm_rings);
        limbs.push(arm);

        // Leg, from an outer 3 x 4 patch of the bottom face.
        let i0 = if left { NX - 3 } else { 0 };
        let centre = i0 as f64 + 1.5;
        let patch = Patch {
            faces: (i0..i0 + 3)
                .flat_map(|i| (0..NZ).map(move |k| (i, k)))
                .map(|(i, k)| cell[&(3, i, k)])
                .collect(),
            coords: (i0..=i0 + 3)
                .flat_map(|i| (0..=NZ).map(move |k| (i, k)))
                .map(|(i, k)| {
                    (
                        id(i, 0, k),
                        (i as f64 - centre) / 1.5,
                        (k as f64 - 2.0) / 2.0,
                    )
                })
                .collect(),
        };
        let x_leg = sigma * half_width(Y_BOTTOM, g) * (NX as f64 - 3.0) / NX as f64;
        let base = [x_leg, Y_BOTTOM, 0.0];
        let origin = add(base, [0.0, -0.03, 0.0]);
        let dir = [sigma * LEG_SPREAD.sin(), -LEG_SPREAD.cos(), 0.0];
        let (thigh, shin) = if left {
            (Bone::LeftThigh, Bone::LeftShin)
        } else {
            (Bone::RightThigh, Bone::RightShin)
        };
        let s_knee = 0.42 * ll;
        let leg = Limb {
            n0: [0.0, -1.0, 0.0],
            u0: [1.0, 0.0, 0.0],
            v0: [0.0, 0.0, 1.0],
            origin,
            dir,
            s_first: 0.0,
            s_last: 0.82 * ll,
            s_cap: 0.865 * ll,
            radius: [
                (0.0, 0.07),
                (0.2, 0.062),
                (0.42, 0.048),
                (0.55, 0.05),
                (0.76, 0.036),
                (0.82, 0.042),
            ]
            .map(|(s, r)| (s * ll, r * g))
            .to_vec(),
            proximal: thigh,
            distal: Some((shin, s_knee)),
            membership_width: 0.2 * ll,
            joint_width: 0.24 * ll,
            base,
            torso_radius: 0.14 * g,
        };
        pivots[thigh as usize] = add(base, [0.0, -0.02, 0.0]);
        pivots[shin as usize] = add(origin, scale(dir, s_knee));
        b.grow(patch, &leg, leg_rings);
        limbs.push(leg);
    }
    // Torso vertices near a limb's base take part of its motion: membership
    // `smoothstep(1 - d / radius) / 2` at distance `d` from the base, the torso keeping the rest.
    for v in 0..n_torso {
        let p = b.positions[v];
        let mut w = [0.0; N_BONES];
        let mut total = 0.0;
        for limb in &limbs {
            let d = norm(crate::mesh::sub(p, limb.base));
            let m = 0.5 * smoothstep(1.0 - d / limb.torso_radius);
            w[limb.proximal as usize] += m;
            total += m;
        }
        w[Bone::Torso as usize] = 1.0 - total;
        b.weights[v] = w;
    }

    // Drop the vertices extrusion left unreferenced.
    let mut new_index = vec![usize::MAX; b.positions.len()];
    let mut positions = Vec::new();
    let mut weights = Vec::new();
    for (v, slot) in new_index.iter_mut().enumerate() {
        if !b.dead.contains(&v) {
            *slot = positions.len();
            positions.push(b.positions[v]);
            weights.push(b.weights[v]);
        }
    }
    let quads = b.quads.iter().map(|q| q.map(|v| new_index[v])).collect();
    Cage {
        positions,
        weights,
        quads,
        skeleton: Skeleton {
            pivots,
            left_arm_dir,
        },
    }
}
