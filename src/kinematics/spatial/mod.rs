//! Spatial serial arms (SE(3)): forward kinematics, geometric Jacobians, joint limits and
//! inverse kinematics for chains of revolute (and prismatic) joints, described by standard DH,
//! modified DH or a URDF file, and the makers' models of three arms.
//!
//! | what | where |
//! | --- | --- |
//! | a chain from DH, modified DH or URDF | [`SpatialArm::from_dh`], [`SpatialArm::from_modified_dh`], [`SpatialArm::from_urdf`] |
//! | forward kinematics, joint frames | [`SpatialArm::pose`], [`SpatialArm::joint_positions`] |
//! | the `6 × N` geometric Jacobian, world and body frame | [`SpatialArm::jacobian`], [`SpatialArm::body_jacobian`] |
//! | the task increment between two poses (rotation by the log map) | [`twist_between`] |
//! | inverse kinematics, seeded and canonical | [`SpatialArm::solve_seeded`], [`SpatialArm::solve_canonical`] |
//! | is a configuration a usable node? | [`SpatialArm::configure`] |
//! | the Franka Panda, UR5 and KUKA LBR iiwa 14 | [`models`] |
//!
//! A pose is an [`Isometry3`]; a task velocity or increment is a [`Twist`] `(v, ω)`: the linear
//! velocity of the end effector's origin, then the angular velocity, both in world axes unless a
//! name says otherwise. Lengths are metres, angles radians. `docs/background.md` ("Spatial
//! arms") gives the conventions and the maths.

mod chain;
mod dh;
mod error;
mod ik;
pub mod models;
mod urdf;

pub use chain::{ChainJoint, JointKind, SpatialArm};
pub use dh::Dh;
pub use error::SpatialError;
pub use ik::{STATIONARY, SpatialReference, smallest_singular_value};

use nalgebra::{Isometry3, SMatrix, SVector, Vector3};

/// A task-space velocity or increment `(vx, vy, vz, ωx, ωy, ωz)`: linear part first.
pub type Twist = SVector<f64, 6>;

/// A `6 × N` geometric Jacobian: rows `(v, ω)`, one column per joint.
pub type SpatialJacobian<const N: usize> = SMatrix<f64, 6, N>;

/// The constant world-frame twist that carries `from` to `to` in unit time: the straight line
/// between the positions, and the rotation `exp(t ω̂) R_from` with `ω = log(R_to R_fromᵀ)` (the
/// log map of SO(3), never a difference of Euler angles). Along that motion the task velocity
/// is this twist at every instant, so it is the increment a cost rule integrates.
///
/// # Example
///
/// ```
/// use covplan::kinematics::spatial::twist_between;
/// use nalgebra::{Isometry3, Vector3};
///
/// let from = Isometry3::translation(0.1, 0.0, 0.5);
/// let to = Isometry3::new(Vector3::new(0.1, 0.2, 0.5), Vector3::z() * 0.3);
/// let d = twist_between(&from, &to);
/// assert!((d[1] - 0.2).abs() < 1e-15 && (d[5] - 0.3).abs() < 1e-15);
/// ```
pub fn twist_between(from: &Isometry3<f64>, to: &Isometry3<f64>) -> Twist {
    let v = to.translation.vector - from.translation.vector;
    let omega = (to.rotation * from.rotation.inverse()).scaled_axis();
    Twist::new(v.x, v.y, v.z, omega.x, omega.y, omega.z)
}

/// The pose at `t ∈ [0, 1]` along the motion of [`twist_between`]`(from, to)`.
pub fn interpolate(from: &Isometry3<f64>, to: &Isometry3<f64>, t: f64) -> Isometry3<f64> {
    interpolate_twist(from, &twist_between(from, to), t)
}

/// The pose a fraction `t` along the motion out of `from` by the world-axes twist `d`: the
/// position moved by `t·d_v`, the orientation turned by `exp(t·d_ω)`.
pub fn interpolate_twist(from: &Isometry3<f64>, d: &Twist, t: f64) -> Isometry3<f64> {
    let turn = nalgebra::UnitQuaternion::from_scaled_axis(Vector3::new(d[3], d[4], d[5]) * t);
    Isometry3::from_parts(
        (from.translation.vector + Vector3::new(d[0], d[1], d[2]) * t).into(),
        turn * from.rotation,
    )
}
