//! What can go wrong with an arm or a pose.

use super::Pose;

/// Why a pose cannot be a node of a plan: the arm cannot reach it, inverse kinematics did not
/// converge, the configuration found is too close to a singularity, breaks a joint limit, or
/// collides.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Unusable {
    /// The wrist point (the pose minus the last link) lies outside the annulus that links
    /// `1..N−1` can reach, so no configuration has this pose.
    #[error(
        "out of reach: the wrist point is {wrist_distance:.6} from the base, links 1..N-1 reach \
         only [{min:.6}, {max:.6}]"
    )]
    Unreachable {
        /// Distance of the wrist point from the base.
        wrist_distance: f64,
        /// Inner radius of the reachable annulus.
        min: f64,
        /// Outer radius of the reachable annulus.
        max: f64,
    },
    /// Newton–Raphson stopped at its iteration cap without meeting the tolerance.
    #[error(
        "inverse kinematics did not converge in {iterations} iterations (position error \
         {position_error:.3e}, heading error {heading_error:.3e}); raise `max_iterations` or \
         choose another seed"
    )]
    NotConverged {
        /// Iterations run.
        iterations: u32,
        /// Remaining position error.
        position_error: f64,
        /// Remaining heading error (for a spatial arm, the angle of the rotation error), radians.
        heading_error: f64,
    },
    /// The pose is farther from a spatial arm's shoulder than the arm reaches, so no
    /// configuration has it.
    #[error(
        "out of reach: the pose is {distance:.6} from the shoulder, the arm reaches {reach:.6}"
    )]
    BeyondReach {
        /// Distance of the pose's position from the shoulder.
        distance: f64,
        /// The arm's reach.
        reach: f64,
    },
    /// The configuration is too close to a singularity: its Jacobian's smallest singular value
    /// is below the threshold, where the pseudo-inverse would give a lost direction zero cost.
    #[error(
        "near a singularity: smallest singular value of the Jacobian {sigma_min:.3e} < \
         {threshold:.3e}"
    )]
    IllConditioned {
        /// `σ_min(J)` at the configuration.
        sigma_min: f64,
        /// The threshold of [`IkSettings::min_singular_value`](super::IkSettings::min_singular_value).
        threshold: f64,
    },
    /// The cell is not one of the lattice's: its index is out of range.
    #[error("cell {index} is not in the lattice, which has {cells} cells")]
    NotACell {
        /// The cell's index.
        index: u32,
        /// The number of cells.
        cells: usize,
    },
    /// The configuration breaks a joint limit.
    #[error(
        "joint {} (counting from 1 at the base) at {:.3}° is outside its limits [{:.3}°, {:.3}°]",
        joint + 1, angle.to_degrees(), lower.to_degrees(), upper.to_degrees()
    )]
    OutsideJointLimits {
        /// The joint, counted from 0 at the base.
        joint: usize,
        /// Its angle, wrapped to (−π, π].
        angle: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// The configuration collides with an obstacle or with itself.
    #[error("the arm collides there: {contact}")]
    Collision {
        /// What touches what.
        contact: Contact,
    },
}

/// A bad arm description or setting, or a pose that cannot be reached.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// An arm of fewer than 3 links cannot hold a pose `(x, y, φ)`: its Jacobian has rank at
    /// most 2, so `JJᵀ` is singular everywhere and the covariant metric is undefined.
    #[error(
        "an arm of {links} links cannot be planned on the SE(2) lattice: with fewer than 3 \
         joints it cannot choose its heading (x, y and phi are 3 task coordinates), so the \
         covariant metric is undefined everywhere; plan an arm of at least 3 links"
    )]
    TooFewLinksToPlan {
        /// The number of links.
        links: usize,
    },
    /// An arm of fewer joints than its task has coordinates (6 for an SE(3) pose) cannot hold a
    /// pose: `JJᵀ` is singular everywhere, so the covariant metric is undefined.
    #[error(
        "an arm of {joints} joints cannot be planned on a lattice of {coordinates}-coordinate \
         poses: its Jacobian has rank at most {joints}, so the covariant metric is undefined \
         everywhere; plan an arm of at least {coordinates} joints"
    )]
    TooFewJointsForPoses {
        /// The number of joints.
        joints: usize,
        /// The task coordinates of a pose.
        coordinates: usize,
    },
    /// An arm needs at least two links.
    #[error("an arm needs at least 2 links, got {links}")]
    TooFewLinks {
        /// The number given.
        links: usize,
    },
    /// Link lengths must be finite and positive.
    #[error(
        "link {} (counting from 1 at the base) has length {length:?}: link lengths must be \
         finite and positive",
        link + 1
    )]
    InvalidLinkLength {
        /// The link, counted from 0 at the base.
        link: usize,
        /// The length given.
        length: f64,
    },
    /// A joint's limits must be ordered and not NaN.
    #[error(
        "joint {} (counting from 1 at the base) has limits [{:.3}°, {:.3}°] ([{lower:?}, \
         {upper:?}] rad): the lower limit must not exceed the upper, and neither may be NaN",
        joint + 1, lower.to_degrees(), upper.to_degrees()
    )]
    InvalidJointLimits {
        /// The joint, counted from 0 at the base.
        joint: usize,
        /// Lower limit given.
        lower: f64,
        /// Upper limit given.
        upper: f64,
    },
    /// A pose or configuration with a NaN or infinite coordinate.
    #[error("pose ({}, {}, {}) is not finite", pose.x, pose.y, pose.phi)]
    NonFinitePose {
        /// The pose given.
        pose: Pose,
    },
    /// An inverse-kinematics setting out of range.
    #[error("IK setting `{setting}` is {value:?}: it must be {allowed}")]
    InvalidIkSettings {
        /// The field of [`IkSettings`](super::IkSettings).
        setting: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A joint vector (a seed or reference configuration) with a NaN or infinite angle.
    #[error(
        "joint {} (counting from 1 at the base) of the configuration given is {value:?}: joint \
         angles must be finite",
        joint + 1
    )]
    NonFiniteJoints {
        /// The joint, counted from 0 at the base.
        joint: usize,
        /// The angle given.
        value: f64,
    },
    /// The pose is within reach, but no configuration within the joint limits puts the end
    /// effector there.
    #[error(
        "no configuration within the joint limits reaches pose {pose:.6}: widen the limits or \
         move the goal"
    )]
    NoConfigurationWithinLimits {
        /// The pose.
        pose: Pose,
    },
    /// The gap a least motion is certified to is not a number from 0 up.
    #[error(
        "the least motion's certified gap is {gap:?}: it must be 0 or more (a fraction of the \
         length; infinity for no certificate)"
    )]
    InvalidGap {
        /// The gap given.
        gap: f64,
    },
    /// The pose cannot be a node: see the reason.
    #[error("pose {pose:.6} is not usable: {reason}")]
    Unusable {
        /// The pose.
        pose: Pose,
        /// Why.
        reason: Unusable,
    },
}

/// What a configuration collides with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Contact {
    /// Link `link` (from 0 at the base) touches obstacle `obstacle` (from 0, in the workspace's
    /// order).
    Obstacle {
        /// The link.
        link: usize,
        /// The obstacle.
        obstacle: usize,
    },
    /// Two links that are not neighbours touch.
    SelfCollision {
        /// The lower link.
        first: usize,
        /// The higher link.
        second: usize,
    },
    /// A joint angle is NaN or infinite: such a configuration is never taken for free.
    NotFinite,
}

impl std::fmt::Display for Contact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Obstacle { link, obstacle } => write!(
                f,
                "link {} collides with obstacle {} (counting both from 1)",
                link + 1,
                obstacle + 1
            ),
            Self::SelfCollision { first, second } => write!(
                f,
                "links {} and {} collide with each other (counting from 1 at the base)",
                first + 1,
                second + 1
            ),
            Self::NotFinite => f.write_str("a joint angle is not finite"),
        }
    }
}
