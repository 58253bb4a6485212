//! Planar N-link arms: forward kinematics, Jacobians, reachability and inverse kinematics; the
//! [`Kinematics`] trait that planar and spatial arms share; spatial arms in `spatial` (feature
//! `spatial`).
//!
//! An arm of `N` revolute links in the plane has relative joint angles `q` ([`Joints`]) and an
//! end-effector [`Pose`] `(x, y, φ)` with `φ = q₁ + … + q_N` wrapped to (−π, π]. The maths (and
//! its test oracles) follows `docs/background.md` ("Planar arms and their Jacobians", "Inverse kinematics"):
//!
//! | what | where |
//! | --- | --- |
//! | forward kinematics, joint positions | [`PlanarArm::pose`], [`PlanarArm::joint_positions`] |
//! | Jacobians (world, body, spatial frame) | [`PlanarArm::jacobian`], [`PlanarArm::body_jacobian`], [`PlanarArm::spatial_jacobian`] |
//! | reachability (closed-form annulus test) | [`PlanarArm::is_reachable`] |
//! | conditioning `σ_min(J)` | [`smallest_singular_value`] |
//! | inverse kinematics, seeded and canonical | [`PlanarArm::solve_seeded`], [`PlanarArm::solve_canonical`] |
//! | is a pose a usable lattice node? | [`PlanarArm::configure`] |
//! | the self-motion set, the least Σ-length of a motion to a pose ("The least motion") | [`PlanarArm::complete`], [`PlanarArm::least_motion`] |
//!
//! Sizes are compile-time constants: an arm of `N` links is a `PlanarArm<N>`, its Jacobian a
//! `3 × N` [`nalgebra`] matrix on the stack, so nothing on the inverse-kinematics path allocates.

mod arm;
mod certificate;
mod covariance;
mod error;
mod ik;
mod model;
mod pose;
mod self_motion;
#[cfg(feature = "spatial")]
pub mod spatial;
mod trig;

pub(crate) use arm::link_directions;
pub use arm::{JointLimits, PlanarArm};
pub use covariance::{Covariance, CovarianceError};
pub use error::{Contact, KinematicsError, Unusable};
pub(crate) use ik::adjugate;
pub use ik::{IkSettings, Reference, smallest_singular_value};
pub use model::Kinematics;
pub(crate) use trig::sin_cos;

pub use pose::{Pose, shown, wrap_angle};
pub(crate) use self_motion::Turns;
pub use self_motion::{DEFAULT_GAP, LeastMotion, MOST_BOXES};

use nalgebra::{SMatrix, SVector};

/// Relative joint angles, radians: `q[0]` at the base.
pub type Joints<const N: usize> = SVector<f64, N>;

/// A `3 × N` Jacobian: rows `(ẋ, ẏ, φ̇)`, one column per joint.
pub type Jacobian<const N: usize> = SMatrix<f64, 3, N>;

/// `√x` of a quantity that is a square up to rounding: a negative rounding clamps to 0, NaN stays
/// NaN (for the caller's checks to refuse).
#[inline]
pub(crate) fn clamped_sqrt(x: f64) -> f64 {
    if x < 0.0 { 0.0 } else { x.sqrt() }
}

/// Every component of `q` wrapped to (−π, π].
#[expect(clippy::inline_always, reason = "a call cost a tenth of a cached edge")]
#[inline(always)]
pub fn wrap_joints<const N: usize>(q: &Joints<N>) -> Joints<N> {
    // A loop rather than `map`, which did not inline.
    let mut wrapped = *q;
    for angle in wrapped.iter_mut() {
        *angle = wrap_angle(*angle);
    }
    wrapped
}
