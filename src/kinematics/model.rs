//! The one kinematics trait that planar and spatial arms share.

use nalgebra::{SMatrix, SVector};

use super::{
    Covariance, IkSettings, Joints, PlanarArm, Pose, Reference, Unusable, smallest_singular_value,
    wrap_joints,
};

/// What the metric, nodes and planners need of an arm of `N` joints whose task space has `D`
/// coordinates: `D = 3` for a planar arm (SE(2): `x, y, φ`), `D = 6` for a spatial one (SE(3):
/// a twist `v, ω`).
///
/// Code written against this trait serves both kinds of arm: the node table and metric
/// ([`ArmNodes`](crate::metric::ArmNodes), [`ArmMetric`](crate::metric::ArmMetric), through
/// [`TaskArm`](crate::metric::TaskArm)), the certified bound
/// ([`certified_constant`](crate::metric::certified_constant)) and Monte Carlo execution
/// ([`simulate_errors`](crate::uncertainty::simulate_errors)).
///
/// # Example
///
/// ```
/// use covplan::kinematics::{Joints, Kinematics, PlanarArm};
///
/// fn task_speed<K: Kinematics<N, D>, const N: usize, const D: usize>(arm: &K, q: &Joints<N>) -> f64 {
///     (arm.pose_and_jacobian(q).1 * Joints::<N>::repeat(1.0)).norm()
/// }
/// let arm = PlanarArm::new([1.0, 1.0, 1.0])?;
/// assert!(task_speed(&arm, &Joints::zeros()) > 0.0);
/// # Ok::<(), covplan::kinematics::KinematicsError>(())
/// ```
pub trait Kinematics<const N: usize, const D: usize> {
    /// The end effector's pose: [`Pose`] for a planar arm, an [`Isometry3`](nalgebra::Isometry3)
    /// for a spatial one.
    type Pose: Copy + std::fmt::Debug + Send + Sync;

    /// A reference posture prepared for canonical IK (computed once per table, not per solve).
    type Reference: Copy + std::fmt::Debug;

    /// The end-effector pose at `q`.
    fn pose_at(&self, q: &Joints<N>) -> Self::Pose;

    /// The pose and the world-frame Jacobian `D × N` at `q`.
    fn pose_and_jacobian(&self, q: &Joints<N>) -> (Self::Pose, SMatrix<f64, D, N>);

    /// The task increment, in world axes, of the straight task motion from `from` to `to`:
    /// `(Δx, Δy, wrap(Δφ))` in the plane, `(Δp, log(R_to R_fromᵀ))` in space.
    fn increment(from: &Self::Pose, to: &Self::Pose) -> SVector<f64, D>;

    /// The pose a fraction `t` along the straight task motion out of `from` with increment `d`
    /// (the inverse of [`increment`](Self::increment): `along(a, increment(a, b), 1) = b`).
    fn along(from: &Self::Pose, d: &SVector<f64, D>, t: f64) -> Self::Pose;

    /// `σ_min(J)`, a configuration's distance from a singularity.
    fn smallest_singular_value(jacobian: &SMatrix<f64, D, N>) -> f64;

    /// `q` with its revolute joints wrapped to (−π, π] (for a spatial arm, to their range:
    /// [`SpatialArm::wrapped`](crate::kinematics::spatial::SpatialArm::wrapped)).
    fn wrap(&self, q: &Joints<N>) -> Joints<N>;

    /// The straight joint motion from `a` to `b`: revolute joints the shorter way round, unless
    /// their limits forbid it.
    fn step(&self, a: &Joints<N>, b: &Joints<N>) -> Joints<N> {
        self.wrap(&(b - a))
    }

    /// `Ok` if `q` is within the joint limits.
    ///
    /// # Errors
    ///
    /// [`Unusable::OutsideJointLimits`] for the first joint out of its range.
    fn within_limits(&self, q: &Joints<N>) -> Result<(), Unusable>;

    /// Seeded inverse kinematics (the paper's; route-dependent).
    ///
    /// # Errors
    ///
    /// As the arm's own `solve_seeded`.
    fn seeded_ik(
        &self,
        pose: &Self::Pose,
        seed: &Joints<N>,
        settings: &IkSettings,
    ) -> Result<Joints<N>, Unusable>;

    /// Canonical inverse kinematics: one configuration per pose, near `reference` in the Σ-norm.
    ///
    /// # Errors
    ///
    /// As the arm's own `solve_canonical`.
    fn canonical_ik(
        &self,
        pose: &Self::Pose,
        reference: &Joints<N>,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<Joints<N>, Unusable>;

    /// `q` as the reference posture of [`canonical_solution`](Self::canonical_solution).
    fn reference(&self, q: &Joints<N>) -> Self::Reference;

    /// [`canonical_ik`](Self::canonical_ik) from a prepared reference, with the Jacobian at the
    /// result (computed on the way): what a node table calls.
    ///
    /// # Errors
    ///
    /// As [`canonical_ik`](Self::canonical_ik).
    fn canonical_solution(
        &self,
        pose: &Self::Pose,
        reference: &Self::Reference,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<(Joints<N>, SMatrix<f64, D, N>), Unusable>;

    /// [`seeded_ik`](Self::seeded_ik) with the Jacobian at the result; `seed_jacobian`, the
    /// Jacobian at `seed` if known, may save the first evaluation of forward kinematics.
    ///
    /// # Errors
    ///
    /// As [`seeded_ik`](Self::seeded_ik).
    fn seeded_solution(
        &self,
        pose: &Self::Pose,
        seed: &Joints<N>,
        seed_jacobian: Option<&SMatrix<f64, D, N>>,
        settings: &IkSettings,
    ) -> Result<(Joints<N>, SMatrix<f64, D, N>), Unusable>;

    /// The Jacobian at `q` if `q` is a usable node configuration: `σ_min(J)` at least
    /// [`IkSettings::min_singular_value`] and within the limits.
    ///
    /// # Errors
    ///
    /// [`Unusable::IllConditioned`] or [`Unusable::OutsideJointLimits`].
    fn usable_jacobian(
        &self,
        q: &Joints<N>,
        settings: &IkSettings,
    ) -> Result<SMatrix<f64, D, N>, Unusable>;

    /// An upper bound on `‖W J(q)‖_F²` over every configuration, `W = diag(1, …, 1, r, …, r)` with
    /// `r` (metres per radian) on the rotation rows: the constant of the certified bound
    /// `cost ≥ sqrt(λ_min(Σ) / bound) · ‖Δx‖_W`.
    fn jacobian_frobenius_bound(&self, rotation_scale: f64) -> f64;
}

impl<const N: usize> Kinematics<N, 3> for PlanarArm<N> {
    type Pose = Pose;
    type Reference = Reference<N>;

    fn pose_at(&self, q: &Joints<N>) -> Pose {
        self.pose(q)
    }

    fn pose_and_jacobian(&self, q: &Joints<N>) -> (Pose, SMatrix<f64, 3, N>) {
        PlanarArm::pose_and_jacobian(self, q)
    }

    fn increment(from: &Pose, to: &Pose) -> SVector<f64, 3> {
        SVector::from(from.difference(to))
    }

    fn along(from: &Pose, d: &SVector<f64, 3>, t: f64) -> Pose {
        Pose::new(from.x + t * d[0], from.y + t * d[1], from.phi + t * d[2])
    }

    fn smallest_singular_value(jacobian: &SMatrix<f64, 3, N>) -> f64 {
        smallest_singular_value(jacobian)
    }

    fn wrap(&self, q: &Joints<N>) -> Joints<N> {
        wrap_joints(q)
    }

    fn within_limits(&self, q: &Joints<N>) -> Result<(), Unusable> {
        self.check_limits(q)
    }

    fn seeded_ik(
        &self,
        pose: &Pose,
        seed: &Joints<N>,
        settings: &IkSettings,
    ) -> Result<Joints<N>, Unusable> {
        self.solve_seeded(pose, seed, settings)
    }

    fn canonical_ik(
        &self,
        pose: &Pose,
        reference: &Joints<N>,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<Joints<N>, Unusable> {
        self.solve_canonical(pose, reference, sigma, settings)
    }

    fn reference(&self, q: &Joints<N>) -> Reference<N> {
        PlanarArm::reference(self, q)
    }

    fn canonical_solution(
        &self,
        pose: &Pose,
        reference: &Reference<N>,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<(Joints<N>, SMatrix<f64, 3, N>), Unusable> {
        PlanarArm::canonical_solution(self, pose, reference, sigma, settings)
    }

    fn seeded_solution(
        &self,
        pose: &Pose,
        seed: &Joints<N>,
        seed_jacobian: Option<&SMatrix<f64, 3, N>>,
        settings: &IkSettings,
    ) -> Result<(Joints<N>, SMatrix<f64, 3, N>), Unusable> {
        PlanarArm::seeded_solution(self, pose, seed, seed_jacobian, settings)
    }

    fn usable_jacobian(
        &self,
        q: &Joints<N>,
        settings: &IkSettings,
    ) -> Result<SMatrix<f64, 3, N>, Unusable> {
        self.configure(q, settings).map(|(jacobian, _)| jacobian)
    }

    fn jacobian_frobenius_bound(&self, rotation_scale: f64) -> f64 {
        // Column j is (−r_y, r_x, 1) with |r| ≤ L_j + … + L_N.
        let mut tail = 0.0;
        let mut bound = 0.0;
        for length in self.links().iter().rev() {
            tail += length;
            bound += tail * tail + rotation_scale * rotation_scale;
        }
        bound
    }
}

#[cfg(feature = "spatial")]
mod spatial_impl {
    use nalgebra::{Isometry3, SMatrix, SVector};

    use super::Kinematics;
    use crate::kinematics::spatial::{
        JointKind, SpatialArm, SpatialReference, interpolate_twist, smallest_singular_value,
        twist_between,
    };
    use crate::kinematics::{Covariance, IkSettings, Joints, Unusable};

    impl<const N: usize> Kinematics<N, 6> for SpatialArm<N> {
        type Pose = Isometry3<f64>;
        type Reference = SpatialReference<N>;

        fn pose_at(&self, q: &Joints<N>) -> Isometry3<f64> {
            self.pose(q)
        }

        fn pose_and_jacobian(&self, q: &Joints<N>) -> (Isometry3<f64>, SMatrix<f64, 6, N>) {
            SpatialArm::pose_and_jacobian(self, q)
        }

        fn increment(from: &Isometry3<f64>, to: &Isometry3<f64>) -> SVector<f64, 6> {
            twist_between(from, to)
        }

        fn along(from: &Isometry3<f64>, d: &SVector<f64, 6>, t: f64) -> Isometry3<f64> {
            interpolate_twist(from, d, t)
        }

        fn smallest_singular_value(jacobian: &SMatrix<f64, 6, N>) -> f64 {
            smallest_singular_value(jacobian)
        }

        fn wrap(&self, q: &Joints<N>) -> Joints<N> {
            self.wrapped(q)
        }

        fn step(&self, a: &Joints<N>, b: &Joints<N>) -> Joints<N> {
            SpatialArm::step(self, a, b)
        }

        fn within_limits(&self, q: &Joints<N>) -> Result<(), Unusable> {
            self.check_limits(q)
        }

        fn seeded_ik(
            &self,
            pose: &Isometry3<f64>,
            seed: &Joints<N>,
            settings: &IkSettings,
        ) -> Result<Joints<N>, Unusable> {
            self.solve_seeded(pose, seed, settings)
        }

        fn canonical_ik(
            &self,
            pose: &Isometry3<f64>,
            reference: &Joints<N>,
            sigma: &Covariance<N>,
            settings: &IkSettings,
        ) -> Result<Joints<N>, Unusable> {
            self.solve_canonical(pose, reference, sigma, settings)
        }

        fn reference(&self, q: &Joints<N>) -> SpatialReference<N> {
            SpatialArm::reference(self, q)
        }

        fn canonical_solution(
            &self,
            pose: &Isometry3<f64>,
            reference: &SpatialReference<N>,
            sigma: &Covariance<N>,
            settings: &IkSettings,
        ) -> Result<(Joints<N>, SMatrix<f64, 6, N>), Unusable> {
            SpatialArm::canonical_solution(self, pose, reference, sigma, settings)
        }

        fn seeded_solution(
            &self,
            pose: &Isometry3<f64>,
            seed: &Joints<N>,
            _seed_jacobian: Option<&SMatrix<f64, 6, N>>,
            settings: &IkSettings,
        ) -> Result<(Joints<N>, SMatrix<f64, 6, N>), Unusable> {
            SpatialArm::seeded_solution(self, pose, seed, settings)
        }

        fn usable_jacobian(
            &self,
            q: &Joints<N>,
            settings: &IkSettings,
        ) -> Result<SMatrix<f64, 6, N>, Unusable> {
            self.configure(q, settings)
        }

        fn jacobian_frobenius_bound(&self, rotation_scale: f64) -> f64 {
            // A revolute column is (a × (p − o), a): |a × (p − o)| is at most the distance from
            // the joint to the end effector, bounded by the offsets after it. A prismatic column
            // is (a, 0).
            let mut bound = 0.0;
            for (j, joint) in self.joints().iter().enumerate() {
                bound += match joint.kind {
                    JointKind::Revolute => {
                        let lever = self.distal_reach(j);
                        lever * lever + rotation_scale * rotation_scale
                    }
                    JointKind::Prismatic => 1.0,
                };
            }
            bound
        }
    }
}
