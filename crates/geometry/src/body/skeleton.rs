//! The skeleton of the articulated body: bones, joint angles ([`Pose`]), forward kinematics and
//! dual-quaternion skinning.
//!
//! Coordinates: `y` up, the body faces `+z`, the mirror plane is `x = 0`; the body's **left** is
//! the `+x` side. A bone turns about its pivot (the joint at its proximal end) by a rotation given
//! in rest-pose coordinates; a child bone's global motion is its parent's composed with its own:
//! `G_b = G_parent(b) o Rot(pivot_b, R_b)`. Left-side rotations are built from the angles as below;
//! the right side uses the mirror-conjugate rotation `M R M` (`M = diag(-1, 1, 1)`), so a pose with
//! equal left and right angles and no head turn is exactly mirror symmetric.
//!
//! Skinning is dual-quaternion (Kavan et al. 2007): each vertex's rigid motion is the normalised
//! weighted sum of its bones' unit dual quaternions (signs aligned with the heaviest bone's). Unlike
//! linear blend skinning it does not shrink a joint as it bends (LBS of two rotations `theta` apart
//! scales the blend region by `cos(theta / 2)`), which keeps the deformation near-isometric.

use crate::GeometryError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Number of bones of the body.
pub const N_BONES: usize = 10;

/// The bones of the body, in the order of the skinning weights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Bone {
    /// Torso and pelvis: the root, never moves.
    Torso,
    /// Neck and head, pivoting at the base of the neck.
    Head,
    /// Left (`+x`) upper arm, pivoting at the shoulder.
    LeftUpperArm,
    /// Left forearm and hand, pivoting at the elbow.
    LeftForearm,
    /// Right (`-x`) upper arm.
    RightUpperArm,
    /// Right forearm and hand.
    RightForearm,
    /// Left thigh, pivoting at the hip.
    LeftThigh,
    /// Left shin, pivoting at the knee.
    LeftShin,
    /// Right thigh.
    RightThigh,
    /// Right shin.
    RightShin,
}

impl Bone {
    /// All bones, in weight order (`Bone::ALL[b as usize] == b`).
    pub const ALL: [Bone; N_BONES] = [
        Bone::Torso,
        Bone::Head,
        Bone::LeftUpperArm,
        Bone::LeftForearm,
        Bone::RightUpperArm,
        Bone::RightForearm,
        Bone::LeftThigh,
        Bone::LeftShin,
        Bone::RightThigh,
        Bone::RightShin,
    ];

    /// The bone on the other side (the torso and head are their own mirror).
    pub fn mirror(self) -> Bone {
        match self {
            Bone::Torso => Bone::Torso,
            Bone::Head => Bone::Head,
            Bone::LeftUpperArm => Bone::RightUpperArm,
            Bone::LeftForearm => Bone::RightForearm,
            Bone::RightUpperArm => Bone::LeftUpperArm,
            Bone::RightForearm => Bone::LeftForearm,
            Bone::LeftThigh => Bone::RightThigh,
            Bone::LeftShin => Bone::RightShin,
            Bone::RightThigh => Bone::LeftThigh,
            Bone::RightShin => Bone::LeftShin,
        }
    }

    /// The parent bone (`None` for the torso).
    pub fn parent(self) -> Option<Bone> {
        match self {
            Bone::Torso => None,
            Bone::LeftForearm => Some(Bone::LeftUpperArm),
            Bone::RightForearm => Some(Bone::RightUpperArm),
            Bone::LeftShin => Some(Bone::LeftThigh),
            Bone::RightShin => Some(Bone::RightThigh),
            _ => Some(Bone::Torso),
        }
    }
}

/// Joint angles of the body, in radians; all zero is the rest pose (an "A" pose: arms 40 degrees
/// below horizontal, legs straight down). "Left" is the body's left, the `+x` side.
///
/// Rotations of the left side (the right side's are their mirror images):
/// * shoulder `[raise, swing]`: `R = R_x(-swing) R_z(raise)`; `raise > 0` lifts the arm in the
///   frontal plane (`raise = 0.7` is about horizontal), `swing > 0` turns it forwards about the
///   body's left-right axis;
/// * elbow `flex`: about `d x z` (`d` the arm's rest direction), `flex > 0` brings the forearm
///   forwards;
/// * hip `[swing, spread]`: `R = R_x(-swing) R_z(spread)`; `swing > 0` moves the leg forwards,
///   `spread > 0` outwards;
/// * knee `flex`: `R_x(flex)`, `flex > 0` moves the foot backwards;
/// * head `[nod, turn]`: `R = R_y(turn) R_x(nod)`, `nod > 0` tilts forwards, `turn > 0` turns the
///   face towards the body's left. A mirror-symmetric pose needs `turn = 0`.
///
/// The body does not self-intersect in the presets (checked at [`super::Resolution::Medium`]) nor
/// in [`Pose::random`] poses (checked for seeds 0..300 at [`super::Resolution::Low`]; the test
/// suite keeps 0..24). Larger angles (a shoulder lowered by more than about 0.4 rad, crossed legs)
/// may make limbs pass through the torso or each other, which [`super::Body::posed`] does not
/// check.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// Head `[nod, turn]`.
    pub head: [f64; 2],
    /// Left shoulder `[raise, swing]`.
    pub left_shoulder: [f64; 2],
    /// Right shoulder `[raise, swing]`.
    pub right_shoulder: [f64; 2],
    /// Left elbow flexion.
    pub left_elbow: f64,
    /// Right elbow flexion.
    pub right_elbow: f64,
    /// Left hip `[swing, spread]`.
    pub left_hip: [f64; 2],
    /// Right hip `[swing, spread]`.
    pub right_hip: [f64; 2],
    /// Left knee flexion.
    pub left_knee: f64,
    /// Right knee flexion.
    pub right_knee: f64,
}

/// The ranges [`Pose::random`] draws each angle from (uniformly), as `(low, high)` radians.
pub const RANDOM_RANGES: RandomRanges = RandomRanges {
    head_nod: (-0.3, 0.3),
    head_turn: (-0.6, 0.6),
    shoulder_raise: (-0.35, 1.2),
    shoulder_swing: (-0.5, 0.6),
    elbow: (0.0, 1.3),
    hip_swing: (-0.35, 0.7),
    hip_spread: (0.0, 0.3),
    knee: (0.0, 1.1),
};

/// The angle ranges of [`Pose::random`] (see [`RANDOM_RANGES`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RandomRanges {
    /// Head nod.
    pub head_nod: (f64, f64),
    /// Head turn.
    pub head_turn: (f64, f64),
    /// Shoulder raise.
    pub shoulder_raise: (f64, f64),
    /// Shoulder swing.
    pub shoulder_swing: (f64, f64),
    /// Elbow flexion.
    pub elbow: (f64, f64),
    /// Hip swing.
    pub hip_swing: (f64, f64),
    /// Hip spread.
    pub hip_spread: (f64, f64),
    /// Knee flexion.
    pub knee: (f64, f64),
}

impl Pose {
    /// The rest pose (all angles zero).
    pub fn rest() -> Pose {
        Pose::default()
    }

    /// Mid-stride: left leg forwards with a bent knee, right leg back, arms lowered and swinging
    /// opposite to the legs, elbows slightly bent, head turned a little. Not symmetric.
    pub fn walking() -> Pose {
        Pose {
            head: [0.05, 0.15],
            left_shoulder: [-0.3, -0.45],
            right_shoulder: [-0.3, 0.45],
            left_elbow: 0.25,
            right_elbow: 0.6,
            left_hip: [0.45, 0.02],
            right_hip: [-0.3, 0.02],
            left_knee: 0.35,
            right_knee: 0.2,
        }
    }

    /// Both arms raised above the shoulders with bent elbows, legs slightly apart; mirror symmetric.
    pub fn arms_raised() -> Pose {
        Pose {
            head: [-0.15, 0.0],
            left_shoulder: [1.1, 0.1],
            right_shoulder: [1.1, 0.1],
            left_elbow: 0.5,
            right_elbow: 0.5,
            left_hip: [0.0, 0.12],
            right_hip: [0.0, 0.12],
            left_knee: 0.0,
            right_knee: 0.0,
        }
    }

    /// One arm waving (left arm up, forearm bent), the other lowered, weight on one leg; not
    /// symmetric.
    pub fn waving() -> Pose {
        Pose {
            head: [0.0, 0.35],
            left_shoulder: [1.0, 0.2],
            right_shoulder: [-0.25, 0.1],
            left_elbow: 1.2,
            right_elbow: 0.2,
            left_hip: [0.1, 0.0],
            right_hip: [-0.05, 0.1],
            left_knee: 0.3,
            right_knee: 0.0,
        }
    }

    /// A crouch: hips and knees bent, arms forwards; mirror symmetric.
    pub fn crouching() -> Pose {
        Pose {
            head: [0.2, 0.0],
            left_shoulder: [0.3, 0.7],
            right_shoulder: [0.3, 0.7],
            left_elbow: 0.4,
            right_elbow: 0.4,
            left_hip: [0.8, 0.15],
            right_hip: [0.8, 0.15],
            left_knee: 0.9,
            right_knee: 0.9,
        }
    }

    /// A pose with every angle drawn uniformly from [`RANDOM_RANGES`] by a ChaCha8 generator seeded
    /// with `seed` (same seed, same pose, on every platform).
    pub fn random(seed: u64) -> Pose {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x706f_7365_7261_6e64);
        let r = RANDOM_RANGES;
        let mut u = |(lo, hi): (f64, f64)| lo + (hi - lo) * rng.random::<f64>();
        Pose {
            head: [u(r.head_nod), u(r.head_turn)],
            left_shoulder: [u(r.shoulder_raise), u(r.shoulder_swing)],
            right_shoulder: [u(r.shoulder_raise), u(r.shoulder_swing)],
            left_elbow: u(r.elbow),
            right_elbow: u(r.elbow),
            left_hip: [u(r.hip_swing), u(r.hip_spread)],
            right_hip: [u(r.hip_swing), u(r.hip_spread)],
            left_knee: u(r.knee),
            right_knee: u(r.knee),
        }
    }

    /// The mirror image of this pose: left and right angles swapped, head turn negated. Posing a
    /// body with it gives the mirror image (through `x = 0`) of posing it with `self`.
    pub fn mirrored(&self) -> Pose {
        Pose {
            head: [self.head[0], -self.head[1]],
            left_shoulder: self.right_shoulder,
            right_shoulder: self.left_shoulder,
            left_elbow: self.right_elbow,
            right_elbow: self.left_elbow,
            left_hip: self.right_hip,
            right_hip: self.left_hip,
            left_knee: self.right_knee,
            right_knee: self.left_knee,
        }
    }

    /// All 14 angles in a fixed order (head, shoulders, elbows, hips, knees; left before right).
    pub fn angles(&self) -> [f64; 14] {
        [
            self.head[0],
            self.head[1],
            self.left_shoulder[0],
            self.left_shoulder[1],
            self.right_shoulder[0],
            self.right_shoulder[1],
            self.left_elbow,
            self.right_elbow,
            self.left_hip[0],
            self.left_hip[1],
            self.right_hip[0],
            self.right_hip[1],
            self.left_knee,
            self.right_knee,
        ]
    }

    /// Check every angle is finite and at most `2 pi` in magnitude.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] naming the first bad angle.
    pub fn check(&self) -> Result<(), GeometryError> {
        const NAMES: [&str; 14] = [
            "head nod",
            "head turn",
            "left shoulder raise",
            "left shoulder swing",
            "right shoulder raise",
            "right shoulder swing",
            "left elbow",
            "right elbow",
            "left hip swing",
            "left hip spread",
            "right hip swing",
            "right hip spread",
            "left knee",
            "right knee",
        ];
        for (name, a) in NAMES.iter().zip(self.angles()) {
            if !(a.is_finite() && a.abs() <= 2.0 * std::f64::consts::PI) {
                return Err(GeometryError::InvalidArgument(format!(
                    "pose angle '{name}' = {a} is not a finite angle in [-2 pi, 2 pi]"
                )));
            }
        }
        Ok(())
    }
}

/// A unit quaternion `w + x i + y j + z k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Quat(pub [f64; 4]);

impl Quat {
    pub(crate) const IDENTITY: Quat = Quat([1.0, 0.0, 0.0, 0.0]);

    /// Rotation by `angle` about the unit `axis`.
    pub(crate) fn about(axis: [f64; 3], angle: f64) -> Quat {
        let (s, c) = (angle / 2.0).sin_cos();
        Quat([c, s * axis[0], s * axis[1], s * axis[2]])
    }

    pub(crate) fn mul(self, o: Quat) -> Quat {
        let [a1, b1, c1, d1] = self.0;
        let [a2, b2, c2, d2] = o.0;
        Quat([
            a1 * a2 - b1 * b2 - c1 * c2 - d1 * d2,
            a1 * b2 + b1 * a2 + c1 * d2 - d1 * c2,
            a1 * c2 - b1 * d2 + c1 * a2 + d1 * b2,
            a1 * d2 + b1 * c2 - c1 * b2 + d1 * a2,
        ])
    }

    fn conj(self) -> Quat {
        let [w, x, y, z] = self.0;
        Quat([w, -x, -y, -z])
    }

    /// The mirror-conjugate rotation `M R M` for `M = diag(-1, 1, 1)`.
    fn mirrored(self) -> Quat {
        let [w, x, y, z] = self.0;
        Quat([w, x, -y, -z])
    }

    /// `R v`.
    pub(crate) fn rotate(self, v: [f64; 3]) -> [f64; 3] {
        let p = Quat([0.0, v[0], v[1], v[2]]);
        let r = self.mul(p).mul(self.conj());
        [r.0[1], r.0[2], r.0[3]]
    }
}

/// A rigid motion `x -> R x + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rigid {
    pub(crate) rot: Quat,
    pub(crate) trans: [f64; 3],
}

impl Rigid {
    const IDENTITY: Rigid = Rigid {
        rot: Quat::IDENTITY,
        trans: [0.0; 3],
    };

    /// Rotation `rot` about the point `pivot`: `x -> pivot + R (x - pivot)`.
    fn about(pivot: [f64; 3], rot: Quat) -> Rigid {
        let r = rot.rotate(pivot);
        Rigid {
            rot,
            trans: [pivot[0] - r[0], pivot[1] - r[1], pivot[2] - r[2]],
        }
    }

    /// `self o other`.
    fn then_apply(self, other: Rigid) -> Rigid {
        let t = self.rot.rotate(other.trans);
        Rigid {
            rot: self.rot.mul(other.rot),
            trans: [
                t[0] + self.trans[0],
                t[1] + self.trans[1],
                t[2] + self.trans[2],
            ],
        }
    }

    /// The unit dual quaternion `(q_r, q_d)`, `q_d = (0, t) q_r / 2`.
    fn dual(self) -> (Quat, Quat) {
        let t = Quat([0.0, self.trans[0], self.trans[1], self.trans[2]]);
        let d = t.mul(self.rot);
        (self.rot, Quat(d.0.map(|c| c / 2.0)))
    }
}

/// The pivots and rest directions of the skeleton, in rest-pose coordinates.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Skeleton {
    /// The pivot of each bone (the torso's is unused).
    pub(crate) pivots: [[f64; 3]; N_BONES],
    /// The rest direction of the left arm (from shoulder to hand).
    pub(crate) left_arm_dir: [f64; 3],
}

fn axis_rot(axis: usize, angle: f64) -> Quat {
    let mut a = [0.0; 3];
    a[axis] = 1.0;
    Quat::about(a, angle)
}

impl Skeleton {
    /// The local rotation of every bone (in rest coordinates) for `pose`.
    fn local_rotations(&self, pose: &Pose) -> [Quat; N_BONES] {
        let shoulder = |[raise, swing]: [f64; 2]| axis_rot(0, -swing).mul(axis_rot(2, raise));
        let hip = |[swing, spread]: [f64; 2]| axis_rot(0, -swing).mul(axis_rot(2, spread));
        let d = self.left_arm_dir;
        // d x z for d in the xy-plane.
        let elbow_axis = {
            let a = [d[1], -d[0], 0.0];
            let l = (a[0] * a[0] + a[1] * a[1]).sqrt();
            [a[0] / l, a[1] / l, 0.0]
        };
        let elbow = |flex: f64| Quat::about(elbow_axis, flex);
        let knee = |flex: f64| axis_rot(0, flex);
        let mut r = [Quat::IDENTITY; N_BONES];
        r[Bone::Head as usize] = axis_rot(1, pose.head[1]).mul(axis_rot(0, pose.head[0]));
        r[Bone::LeftUpperArm as usize] = shoulder(pose.left_shoulder);
        r[Bone::RightUpperArm as usize] = shoulder(pose.right_shoulder).mirrored();
        r[Bone::LeftForearm as usize] = elbow(pose.left_elbow);
        r[Bone::RightForearm as usize] = elbow(pose.right_elbow).mirrored();
        r[Bone::LeftThigh as usize] = hip(pose.left_hip);
        r[Bone::RightThigh as usize] = hip(pose.right_hip).mirrored();
        r[Bone::LeftShin as usize] = knee(pose.left_knee);
        r[Bone::RightShin as usize] = knee(pose.right_knee).mirrored();
        r
    }

    /// The global rigid motion of every bone for `pose` (forward kinematics).
    pub(crate) fn global_motions(&self, pose: &Pose) -> [Rigid; N_BONES] {
        let local = self.local_rotations(pose);
        let mut g = [Rigid::IDENTITY; N_BONES];
        // Bone::ALL lists every parent before its children.
        for b in Bone::ALL {
            let own = Rigid::about(self.pivots[b as usize], local[b as usize]);
            g[b as usize] = match b.parent() {
                None => own,
                Some(p) => g[p as usize].then_apply(own),
            };
        }
        g
    }
}

/// Dual-quaternion skinning: `x` moved by the normalised blend of the bones' dual quaternions with
/// `weights` (non-negative, summing to 1). Cost `O(N_BONES)`.
pub(crate) fn skin_point(
    duals: &[(Quat, Quat); N_BONES],
    weights: &[f64; N_BONES],
    x: [f64; 3],
) -> [f64; 3] {
    let heaviest = (0..N_BONES)
        .max_by(|&a, &b| weights[a].total_cmp(&weights[b]).then(b.cmp(&a)))
        .unwrap_or(0);
    let pivot = duals[heaviest].0 .0;
    let mut br = [0.0; 4];
    let mut bd = [0.0; 4];
    for b in 0..N_BONES {
        let w = weights[b];
        if w == 0.0 {
            continue;
        }
        let (r, d) = duals[b];
        let dotp: f64 = (0..4).map(|i| r.0[i] * pivot[i]).sum();
        let s = if dotp < 0.0 { -w } else { w };
        for i in 0..4 {
            br[i] += s * r.0[i];
            bd[i] += s * d.0[i];
        }
    }
    let l = br.iter().map(|c| c * c).sum::<f64>().sqrt();
    let r = Quat(br.map(|c| c / l));
    let d = Quat(bd.map(|c| c / l));
    // t = 2 q_d conj(q_r) (the vector part; the scalar part vanishes for a unit dual quaternion up
    // to the normalisation, which the projection onto the vector part absorbs).
    let t = d.mul(r.conj());
    let p = r.rotate(x);
    [
        p[0] + 2.0 * t.0[1],
        p[1] + 2.0 * t.0[2],
        p[2] + 2.0 * t.0[3],
    ]
}

/// The dual quaternions of the bones' global motions for `pose`.
pub(crate) fn bone_duals(skeleton: &Skeleton, pose: &Pose) -> [(Quat, Quat); N_BONES] {
    skeleton.global_motions(pose).map(|g| g.dual())
}

#[cfg(test)]
mod tests_support {
    use super::*;

    /// Rodrigues' rotation of `v` about the unit `axis` through `pivot` by `angle`: the independent
    /// reference for the quaternion code.
    pub(super) fn rodrigues(axis: [f64; 3], angle: f64, pivot: [f64; 3], v: [f64; 3]) -> [f64; 3] {
        let x = [v[0] - pivot[0], v[1] - pivot[1], v[2] - pivot[2]];
        let (s, c) = angle.sin_cos();
        let k = axis;
        let kx = [
            k[1] * x[2] - k[2] * x[1],
            k[2] * x[0] - k[0] * x[2],
            k[0] * x[1] - k[1] * x[0],
        ];
        let kd = k[0] * x[0] + k[1] * x[1] + k[2] * x[2];
        [0, 1, 2].map(|d| pivot[d] + x[d] * c + kx[d] * s + k[d] * kd * (1.0 - c))
    }

    pub(super) fn skeleton() -> Skeleton {
        let mut pivots = [[0.0; 3]; N_BONES];
        pivots[Bone::LeftThigh as usize] = [0.09, 0.87, 0.0];
        pivots[Bone::LeftShin as usize] = [0.1, 0.45, 0.0];
        pivots[Bone::RightThigh as usize] = [-0.09, 0.87, 0.0];
        pivots[Bone::RightShin as usize] = [-0.1, 0.45, 0.0];
        pivots[Bone::LeftUpperArm as usize] = [0.17, 1.28, 0.0];
        pivots[Bone::LeftForearm as usize] = [0.39, 1.1, 0.0];
        pivots[Bone::RightUpperArm as usize] = [-0.17, 1.28, 0.0];
        pivots[Bone::RightForearm as usize] = [-0.39, 1.1, 0.0];
        Skeleton {
            pivots,
            left_arm_dir: [0.766, -0.643, 0.0],
        }
    }

    pub(super) fn one_hot(b: Bone) -> [f64; N_BONES] {
        let mut w = [0.0; N_BONES];
        w[b as usize] = 1.0;
        w
    }

    pub(super) fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|d| (a[d] - b[d]).abs() < 1e-12)
    }
}

#[cfg(test)]
mod tests {
    use super::tests_support::*;
    use super::*;

    #[test]
    fn a_single_bone_moves_rigidly_through_the_chain() {
        let sk = skeleton();
        let pose = Pose {
            left_hip: [0.4, 0.0],
            left_knee: 0.7,
            ..Pose::rest()
        };
        let duals = bone_duals(&sk, &pose);
        let x = [0.12, 0.2, 0.03];
        // Knee about its pivot (R_x(0.7)), then the hip swing R_x(-0.4) about the hip.
        let hip = sk.pivots[Bone::LeftThigh as usize];
        let knee = sk.pivots[Bone::LeftShin as usize];
        let expected = rodrigues(
            [1.0, 0.0, 0.0],
            -0.4,
            hip,
            rodrigues([1.0, 0.0, 0.0], 0.7, knee, x),
        );
        assert!(close(
            skin_point(&duals, &one_hot(Bone::LeftShin), x),
            expected
        ));
        // The right side mirrors: the mirrored pose moves the mirrored point to the mirror image.
        let m = bone_duals(&sk, &pose.mirrored());
        let y = skin_point(&m, &one_hot(Bone::RightShin), [-x[0], x[1], x[2]]);
        assert!(close(y, [-expected[0], expected[1], expected[2]]));
    }

    #[test]
    fn half_blend_of_a_rotation_is_the_half_rotation() {
        // Dual-quaternion blending of the identity and a rotation by theta about p, half-half, is
        // the rotation by theta / 2 about p (linear blending would shrink the point towards p).
        let sk = skeleton();
        let theta = 1.2;
        let pose = Pose {
            left_shoulder: [theta, 0.0],
            ..Pose::rest()
        };
        let duals = bone_duals(&sk, &pose);
        let mut w = [0.0; N_BONES];
        w[Bone::Torso as usize] = 0.5;
        w[Bone::LeftUpperArm as usize] = 0.5;
        let p = sk.pivots[Bone::LeftUpperArm as usize];
        for x in [[0.3, 1.2, 0.05], [0.2, 1.0, -0.04]] {
            let got = skin_point(&duals, &w, x);
            assert!(close(got, rodrigues([0.0, 0.0, 1.0], theta / 2.0, p, x)));
        }
    }

    #[test]
    fn elbow_flexion_turns_the_forearm_forwards() {
        let sk = skeleton();
        let pose = Pose {
            left_elbow: 0.5,
            ..Pose::rest()
        };
        let duals = bone_duals(&sk, &pose);
        let e = sk.pivots[Bone::LeftForearm as usize];
        let d = sk.left_arm_dir;
        let hand = [e[0] + 0.2 * d[0], e[1] + 0.2 * d[1], e[2]];
        let moved = skin_point(&duals, &one_hot(Bone::LeftForearm), hand);
        assert!(moved[2] > 0.09, "{moved:?}");
        let l = |a: [f64; 3]| {
            ((a[0] - e[0]).powi(2) + (a[1] - e[1]).powi(2) + (a[2] - e[2]).powi(2)).sqrt()
        };
        assert!((l(moved) - l(hand)).abs() < 1e-12);
    }

    #[test]
    fn random_poses_stay_in_their_ranges() {
        for seed in 0..20 {
            let p = Pose::random(seed);
            assert!(p.check().is_ok());
            let r = RANDOM_RANGES;
            assert!((r.elbow.0..=r.elbow.1).contains(&p.left_elbow));
            assert!((r.knee.0..=r.knee.1).contains(&p.right_knee));
        }
        assert!(Pose {
            left_knee: f64::INFINITY,
            ..Pose::rest()
        }
        .check()
        .is_err());
    }
}

#[cfg(test)]
mod properties {
    use super::tests_support::*;
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// A vertex bound to one bone moves by the composition of Rodrigues rotations along the
        /// chain (hip then knee; shoulder then elbow), on both sides.
        #[test]
        fn one_bone_vertices_follow_the_chain(
            swing in -1.0f64..1.0, spread in -0.5f64..0.5, knee in 0.0f64..1.5,
            raise in -0.5f64..1.5, arm_swing in -1.0f64..1.0, elbow in 0.0f64..1.5,
            x in proptest::array::uniform3(-0.5f64..0.5),
        ) {
            let sk = skeleton();
            let pose = Pose {
                left_hip: [swing, spread],
                left_knee: knee,
                left_shoulder: [raise, arm_swing],
                left_elbow: elbow,
                ..Pose::rest()
            };
            let duals = bone_duals(&sk, &pose);
            let hip = sk.pivots[Bone::LeftThigh as usize];
            let kp = sk.pivots[Bone::LeftShin as usize];
            let ex = [1.0, 0.0, 0.0];
            let ez = [0.0, 0.0, 1.0];
            let thigh = |v| rodrigues(ex, -swing, hip, rodrigues(ez, spread, hip, v));
            let expected = thigh(rodrigues(ex, knee, kp, x));
            prop_assert!(close(skin_point(&duals, &one_hot(Bone::LeftShin), x), expected));
            let sp = sk.pivots[Bone::LeftUpperArm as usize];
            let ep = sk.pivots[Bone::LeftForearm as usize];
            let d = sk.left_arm_dir;
            let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
            let axis = [d[1] / l, -d[0] / l, 0.0];
            let upper = |v| rodrigues(ex, -arm_swing, sp, rodrigues(ez, raise, sp, v));
            let expected = upper(rodrigues(axis, elbow, ep, x));
            prop_assert!(close(skin_point(&duals, &one_hot(Bone::LeftForearm), x), expected));
            // The right side, through the mirror.
            let m = bone_duals(&sk, &pose.mirrored());
            let y = skin_point(&m, &one_hot(Bone::RightForearm), [-x[0], x[1], x[2]]);
            prop_assert!(close(y, [-expected[0], expected[1], expected[2]]));
        }
    }
}
