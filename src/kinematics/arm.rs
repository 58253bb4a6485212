//! The planar arm: links, joint limits, forward kinematics and Jacobians.

use super::trig::{sin_cos, sin_cos_each};
use super::{Jacobian, Joints, KinematicsError, Pose, Unusable, wrap_angle};

/// Per-joint limits on the wrapped joint angles, in radians.
///
/// A joint whose range is `[−π, π]` is unlimited. Angles are compared after wrapping to (−π, π].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits<const N: usize> {
    lower: [f64; N],
    upper: [f64; N],
}

impl<const N: usize> JointLimits<N> {
    /// Limits `lower[j] ≤ q[j] ≤ upper[j]`.
    ///
    /// # Errors
    ///
    /// [`KinematicsError::InvalidJointLimits`] when a lower limit exceeds its upper limit or
    /// either is NaN.
    pub fn new(lower: [f64; N], upper: [f64; N]) -> Result<Self, KinematicsError> {
        for joint in 0..N {
            let (lo, hi) = (lower[joint], upper[joint]);
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(KinematicsError::InvalidJointLimits {
                    joint,
                    lower: lo,
                    upper: hi,
                });
            }
        }
        Ok(Self { lower, upper })
    }

    /// Limits `|q[j]| ≤ bound[j]`; a bound of π or more leaves the joint free.
    ///
    /// # Errors
    ///
    /// [`KinematicsError::InvalidJointLimits`] for a negative or NaN bound.
    pub fn symmetric(bound: [f64; N]) -> Result<Self, KinematicsError> {
        Self::new(bound.map(|b| -b), bound)
    }

    /// The lower limits.
    pub fn lower(&self) -> &[f64; N] {
        &self.lower
    }

    /// The upper limits.
    pub fn upper(&self) -> &[f64; N] {
        &self.upper
    }

    /// `Ok` if every wrapped angle of `q` is within its limits, else the first joint that is not.
    ///
    /// # Errors
    ///
    /// [`Unusable::OutsideJointLimits`] naming the first joint out of its range.
    pub fn check(&self, q: &Joints<N>) -> Result<(), Unusable> {
        for joint in 0..N {
            let angle = wrap_angle(q[joint]);
            let (lower, upper) = (self.lower[joint], self.upper[joint]);
            if angle < lower || angle > upper {
                return Err(Unusable::OutsideJointLimits {
                    joint,
                    angle,
                    lower,
                    upper,
                });
            }
        }
        Ok(())
    }
}

/// A planar arm of `N ≥ 2` revolute links with relative joint angles.
///
/// Joint `j` (from 0 at the base, which sits at the origin) turns link `j`; the absolute angle of
/// link `k` is `s_k = q_0 + … + q_k`, and the pose is the end of the last link with heading
/// `s_{N−1}`.
///
/// # Example
///
/// ```
/// use covplan::kinematics::{Joints, PlanarArm};
///
/// let arm = PlanarArm::new([1.0, 0.8, 0.6])?;
/// let pose = arm.pose(&Joints::from([0.0, std::f64::consts::FRAC_PI_2, 0.0]));
/// assert!((pose.x - 1.0).abs() < 1e-12 && (pose.y - 1.4).abs() < 1e-12);
/// # Ok::<(), covplan::kinematics::KinematicsError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarArm<const N: usize> {
    links: [f64; N],
    limits: Option<JointLimits<N>>,
    /// Inner and outer radius of the annulus the wrist (links `0..N−1`) can reach.
    wrist_annulus: (f64, f64),
}

impl<const N: usize> PlanarArm<N> {
    /// An arm with these link lengths and no joint limits.
    ///
    /// # Errors
    ///
    /// [`KinematicsError::TooFewLinks`] for `N < 2`, [`KinematicsError::InvalidLinkLength`] for a
    /// length that is not finite and positive.
    pub fn new(links: [f64; N]) -> Result<Self, KinematicsError> {
        if N < 2 {
            return Err(KinematicsError::TooFewLinks { links: N });
        }
        if let Some((link, &length)) = links
            .iter()
            .enumerate()
            .find(|&(_, &l)| !(l.is_finite() && l > 0.0))
        {
            return Err(KinematicsError::InvalidLinkLength { link, length });
        }
        let inner = &links[..N - 1];
        let sum: f64 = inner.iter().sum();
        let longest = inner.iter().copied().fold(0.0, f64::max);
        Ok(Self {
            links,
            limits: None,
            wrist_annulus: ((2.0 * longest - sum).max(0.0), sum),
        })
    }

    /// The same arm with joint limits.
    #[must_use]
    pub fn with_limits(mut self, limits: JointLimits<N>) -> Self {
        self.limits = Some(limits);
        self
    }

    /// The link lengths, from the base.
    pub fn links(&self) -> &[f64; N] {
        &self.links
    }

    /// The joint limits, if any.
    pub fn limits(&self) -> Option<&JointLimits<N>> {
        self.limits.as_ref()
    }

    /// The reach: the sum of the link lengths.
    pub fn reach(&self) -> f64 {
        self.links.iter().sum()
    }

    /// The end-effector pose at `q`, heading wrapped to (−π, π].
    pub fn pose(&self, q: &Joints<N>) -> Pose {
        let (heading, sines, cosines) = link_directions(q);
        let (mut x, mut y) = (0.0, 0.0);
        for k in 0..N {
            x += self.links[k] * cosines[k];
            y += self.links[k] * sines[k];
        }
        Pose::new(x, y, wrap_angle(heading))
    }

    /// The positions of the base (the origin), every joint, and the end effector: `N + 1` points.
    pub fn joint_positions(&self, q: &Joints<N>) -> Vec<[f64; 2]> {
        let (_, sines, cosines) = link_directions(q);
        let mut points = Vec::with_capacity(N + 1);
        let (mut x, mut y) = (0.0, 0.0);
        points.push([x, y]);
        for k in 0..N {
            x += self.links[k] * cosines[k];
            y += self.links[k] * sines[k];
            points.push([x, y]);
        }
        points
    }

    /// The pose and the world-frame Jacobian at `q`, sharing one pass of trigonometry.
    ///
    /// Column `j` of the Jacobian is `[−(y − y_j), x − x_j, 1]`, with `(x_j, y_j)` the position
    /// of joint `j` and `(x, y)` the end effector's: the rates `(ẋ, ẏ, φ̇)` that joint `j` alone
    /// produces, in world axes.
    pub fn pose_and_jacobian(&self, q: &Joints<N>) -> (Pose, Jacobian<N>) {
        // Suffix sums of the links' world-frame vectors give the lever arms.
        let (heading, sines, cosines) = link_directions(q);
        let mut jacobian = Jacobian::<N>::zeros();
        let (mut tail_x, mut tail_y) = (0.0, 0.0);
        for j in (0..N).rev() {
            tail_x += self.links[j] * cosines[j];
            tail_y += self.links[j] * sines[j];
            jacobian[(0, j)] = -tail_y;
            jacobian[(1, j)] = tail_x;
            jacobian[(2, j)] = 1.0;
        }
        (Pose::new(tail_x, tail_y, wrap_angle(heading)), jacobian)
    }

    /// The world-frame Jacobian `∂(x, y, φ)/∂q` at `q` (see [`pose_and_jacobian`](Self::pose_and_jacobian)).
    pub fn jacobian(&self, q: &Joints<N>) -> Jacobian<N> {
        self.pose_and_jacobian(q).1
    }

    /// The body-frame Jacobian at `q`: the world one with its position rows rotated into the
    /// end effector's axes, `J_b = blockdiag(R(φ)ᵀ, 1) · J_w`.
    pub fn body_jacobian(&self, q: &Joints<N>) -> Jacobian<N> {
        let (pose, world) = self.pose_and_jacobian(q);
        let (sin, cos) = sin_cos(pose.phi);
        let mut body = world;
        for j in 0..N {
            let (vx, vy) = (world[(0, j)], world[(1, j)]);
            body[(0, j)] = cos * vx + sin * vy;
            body[(1, j)] = -sin * vx + cos * vy;
        }
        body
    }

    /// The spatial Jacobian at `q`: the twist referred to the world origin, column `j` is
    /// `[y_j, −x_j, 1]`.
    pub fn spatial_jacobian(&self, q: &Joints<N>) -> Jacobian<N> {
        let points = self.joint_positions(q);
        Jacobian::<N>::from_fn(|row, j| match row {
            0 => points[j][1],
            1 => -points[j][0],
            _ => 1.0,
        })
    }

    /// Whether some configuration has this pose (joint limits aside): its wrist point, the pose
    /// minus the last link, must lie in the annulus that the other links reach. Closed form, O(N).
    ///
    /// # Errors
    ///
    /// [`Unusable::Unreachable`] with the wrist distance and the annulus.
    pub fn reachability(&self, pose: &Pose) -> Result<(), Unusable> {
        let last = self.links[N - 1];
        let (sin, cos) = sin_cos(pose.phi);
        let (wx, wy) = (pose.x - last * cos, pose.y - last * sin);
        let wrist_distance = (wx * wx + wy * wy).sqrt();
        let (min, max) = self.wrist_annulus;
        // A relative slack of a few ulps, so that poses computed by forward kinematics at the
        // annulus' edge (a stretched or folded arm) still count as reachable.
        let slack = 1e-12 * self.reach();
        // Written so that a NaN distance (a non-finite pose) is out of reach too.
        if !(wrist_distance >= min - slack && wrist_distance <= max + slack) {
            return Err(Unusable::Unreachable {
                wrist_distance,
                min,
                max,
            });
        }
        Ok(())
    }

    /// Whether `pose` is reachable (see [`reachability`](Self::reachability)).
    pub fn is_reachable(&self, pose: &Pose) -> bool {
        self.reachability(pose).is_ok()
    }

    /// `Ok` if `q` is within the joint limits (always, without limits).
    ///
    /// # Errors
    ///
    /// [`Unusable::OutsideJointLimits`] for the first joint out of its range.
    pub fn check_limits(&self, q: &Joints<N>) -> Result<(), Unusable> {
        self.limits
            .as_ref()
            .map_or(Ok(()), |limits| limits.check(q))
    }
}

/// The direction of each link at `q`: the running sums `s_k = q_0 + … + q_k` of the joint
/// angles, whose last is the unwrapped heading, as sines and cosines computed together.
#[expect(
    clippy::inline_always,
    reason = "as a call, its arrays went through memory: 17 % slower on 7 links"
)]
#[inline(always)]
pub(crate) fn link_directions<const N: usize>(q: &Joints<N>) -> (f64, [f64; N], [f64; N]) {
    let mut angles = [0.0; N];
    let mut sum = 0.0;
    for k in 0..N {
        sum += q[k];
        angles[k] = sum;
    }
    let (sines, cosines) = sin_cos_each(&angles);
    (sum, sines, cosines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn construction_errors_name_the_problem() {
        assert_eq!(
            PlanarArm::new([1.0]),
            Err(KinematicsError::TooFewLinks { links: 1 })
        );
        assert!(matches!(
            PlanarArm::new([1.0, f64::NAN, 1.0]),
            Err(KinematicsError::InvalidLinkLength { link: 1, .. })
        ));
        assert!(matches!(
            PlanarArm::new([1.0, 1.0, 0.0]),
            Err(KinematicsError::InvalidLinkLength { link: 2, .. })
        ));
        assert!(matches!(
            JointLimits::new([0.0, 1.0], [1.0, 0.5]),
            Err(KinematicsError::InvalidJointLimits { joint: 1, .. })
        ));
        assert!(JointLimits::symmetric([-0.1, 1.0]).is_err());
    }

    #[test]
    fn annulus_of_equal_and_unequal_arms() {
        let equal = PlanarArm::new([1.0; 4]).unwrap();
        assert_eq!(equal.wrist_annulus, (0.0, 3.0));
        let varying = PlanarArm::new([1.5, 0.3, 0.2, 0.5]).unwrap();
        assert!((varying.wrist_annulus.0 - 1.0).abs() < 1e-15);
        // Stretched straight: the wrist sits at the outer radius and still counts as reachable.
        let pose = equal.pose(&Joints::zeros());
        assert!((pose.x - 4.0).abs() < 1e-15);
        assert!(equal.is_reachable(&pose));
        assert!(!equal.is_reachable(&Pose::new(4.01, 0.0, 0.0)));
        assert!(!varying.is_reachable(&Pose::new(0.5, 0.0, 0.0)));
    }

    #[test]
    fn joint_positions_end_at_the_pose() {
        let arm = PlanarArm::new([1.0, 0.5, 0.25]).unwrap();
        let q = Joints::from([0.3, -1.1, 2.0]);
        let points = arm.joint_positions(&q);
        let pose = arm.pose(&q);
        assert_eq!(points.len(), 4);
        assert!(points[0][0] == 0.0 && points[0][1] == 0.0);
        assert!((points[3][0] - pose.x).abs() < 1e-15 && (points[3][1] - pose.y).abs() < 1e-15);
    }
}
