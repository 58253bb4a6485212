//! Inverse kinematics of spatial arms: damped Newton steps on the pose error, seeded or
//! canonical, with null-space motion towards a reference posture for redundant arms.

use std::f64::consts::TAU;

use nalgebra::{Isometry3, SMatrix, SymmetricEigen};

use super::{JointKind, SpatialArm, SpatialJacobian, Twist, twist_between};
use crate::kinematics::{Covariance, IkSettings, Joints, Unusable, clamped_sqrt};

type Gram = SMatrix<f64, 6, 6>;

/// A canonical solve is done when, with the pose error within the tolerance, the next step
/// (then almost all null-space motion, the pull towards the reference) moves no joint by more
/// than this (radians or metres): the result is a stationary point of the Σ-distance to the
/// reference on the pose's self-motion set.
pub const STATIONARY: f64 = 1e-9;

/// A configuration found by inverse kinematics and the Jacobian there.
pub(crate) type Solution<const N: usize> = (Joints<N>, SpatialJacobian<N>);

/// The reference posture of a spatial arm's canonical IK with the bearing of its end effector
/// about the vertical (when the first joint turns about it), computed once
/// ([`Kinematics::reference`](crate::kinematics::Kinematics::reference)).
#[derive(Clone, Copy, Debug)]
pub struct SpatialReference<const N: usize> {
    q: Joints<N>,
    bearing: Option<f64>,
}

impl<const N: usize> SpatialReference<N> {
    /// The posture.
    pub fn joints(&self) -> &Joints<N> {
        &self.q
    }
}

/// What pulls Newton's iterates besides the pose error: nothing (seeded IK), or the reference
/// in the Σ-norm (canonical IK).
#[derive(Clone, Copy)]
struct Pull<'a, const N: usize> {
    reference: Joints<N>,
    sigma: &'a Covariance<N>,
}

impl<const N: usize> SpatialArm<N> {
    /// The configuration reached by damped Newton steps from `seed`: the paper's IK.
    ///
    /// Each step is the minimum-norm joint change `Jᵀ(JJᵀ)⁻¹e` of the pose error
    /// `e = (p* − p, log(R* Rᵀ))` (world axes), damped (`JJᵀ + μI` with `μ = min(λ², ‖e‖²)`,
    /// `λ` the [`IkSettings::damping`]: Levenberg–Marquardt, undamped in the limit) and clipped to [`IkSettings::max_step`]. Converged when
    /// the position error (metres) and the rotation angle (radians) are both below
    /// [`IkSettings::tolerance`]. The result depends on the seed.
    ///
    /// # Errors
    ///
    /// [`Unusable::BeyondReach`] (checked first) or [`Unusable::NotConverged`]. Conditioning and
    /// joint limits are not checked here; see [`configure`](Self::configure).
    pub fn solve_seeded(
        &self,
        pose: &Isometry3<f64>,
        seed: &Joints<N>,
        settings: &IkSettings,
    ) -> Result<Joints<N>, Unusable> {
        self.seeded_solution(pose, seed, settings).map(|(q, _)| q)
    }

    /// [`solve_seeded`](Self::solve_seeded) with the Jacobian at the result.
    pub(crate) fn seeded_solution(
        &self,
        pose: &Isometry3<f64>,
        seed: &Joints<N>,
        settings: &IkSettings,
    ) -> Result<Solution<N>, Unusable> {
        self.reachability(pose)?;
        self.newton(pose, *seed, None, settings)
    }

    /// The canonical configuration of `pose`: one per pose, whatever the route to it, near the
    /// posture `reference` in the Σ-norm `‖q − q_ref‖_Σ` (differences as [`step`](Self::step)
    /// takes them).
    ///
    /// Newton starts from `reference`, turned at the base towards the pose when the first joint
    /// turns the arm about the vertical, then at the last joint (when it is revolute) by the
    /// component along its axis of the rotation that remains to the pose's orientation, as the
    /// planar arm turns its last joint to the pose's heading (to the nearer limit, if that turn
    /// passes one); the Σ-distance is measured from that turned posture. Each step `Δq` is the least change in the Σ-norm,
    /// *measured from the reference*, that cancels the linearised pose error: with
    /// `n = q − q_ref`, `Δq = Σ⁻¹Jᵀ(JΣ⁻¹Jᵀ)⁻¹(e + Jn) − n`. For six joints this is the Newton
    /// step `J⁻¹e`; for seven the extra term moves the arm along its self-motion towards the
    /// reference, and the solve ends only when that pull has died out ([`STATIONARY`]), at a
    /// point of the self-motion set where the Σ-distance to the reference is stationary. The
    /// result is a deterministic function of the pose: same reference, same bits.
    ///
    /// # Errors
    ///
    /// As [`solve_seeded`](Self::solve_seeded).
    pub fn solve_canonical(
        &self,
        pose: &Isometry3<f64>,
        reference: &Joints<N>,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<Joints<N>, Unusable> {
        self.canonical_solution(pose, &self.reference(reference), sigma, settings)
            .map(|(q, _)| q)
    }

    /// `q` as the reference posture of canonical IK.
    pub(crate) fn reference(&self, q: &Joints<N>) -> SpatialReference<N> {
        let end = self.pose(q).translation.vector;
        let bearing =
            (self.turns_about_vertical() && end.xy().norm() > 1e-9).then(|| end.y.atan2(end.x));
        SpatialReference { q: *q, bearing }
    }

    /// [`solve_canonical`](Self::solve_canonical) with the Jacobian at the result.
    pub(crate) fn canonical_solution(
        &self,
        pose: &Isometry3<f64>,
        reference: &SpatialReference<N>,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<Solution<N>, Unusable> {
        self.reachability(pose)?;
        let target = pose.translation.vector;
        let mut facing = reference.q;
        if let Some(bearing) = reference.bearing
            && target.xy().norm() > 1e-9
        {
            facing[0] += target.y.atan2(target.x) - bearing;
            facing = self.wrapped(&facing);
        }
        let last = &self.joints()[N - 1];
        if last.kind == JointKind::Revolute {
            let at = self.pose(&facing);
            let turn = twist_between(&at, pose).fixed_rows::<3>(3).into_owned();
            // The last joint turns the flange about its own axis: in world axes, the axis is
            // the flange's rotation (tool frame undone) applied to it.
            let axis = at.rotation * self.tool().rotation.inverse() * last.axis.into_inner();
            facing[N - 1] += turn.dot(&axis);
            facing = self.wrapped(&facing);
            // Turned past a limit narrower than a turn: start at the nearer limit instead.
            if let (false, Some(limits)) = (self.turns_freely(N - 1), self.limits()) {
                let (lower, upper) = (limits.lower()[N - 1], limits.upper()[N - 1]);
                if facing[N - 1] > upper {
                    let (past, short) = (facing[N - 1] - upper, lower + TAU - facing[N - 1]);
                    facing[N - 1] = if past <= short { upper } else { lower };
                }
            }
        }
        let pull = Pull {
            reference: facing,
            sigma,
        };
        self.newton(pose, facing, Some(pull), settings)
    }

    fn newton(
        &self,
        target: &Isometry3<f64>,
        start: Joints<N>,
        pull: Option<Pull<'_, N>>,
        settings: &IkSettings,
    ) -> Result<Solution<N>, Unusable> {
        let mut q = start;
        let mut errors = (f64::INFINITY, f64::INFINITY);
        let mut iterations = 0;
        for _ in 0..settings.max_iterations {
            iterations += 1;
            let (pose, jacobian) = self.pose_and_jacobian(&q);
            let error = twist_between(&pose, target);
            errors = (
                error.fixed_rows::<3>(0).norm(),
                error.fixed_rows::<3>(3).norm(),
            );
            let converged = errors.0 < settings.tolerance && errors.1 < settings.tolerance;
            if converged && pull.is_none() {
                return Ok((self.wrapped(&q), jacobian));
            }
            let mut weighted = jacobian.transpose();
            let mut rhs = error;
            let mut from_reference = Joints::<N>::zeros();
            if let Some(pull) = &pull {
                weighted = weighted_transpose(&jacobian, pull.sigma);
                from_reference = self.step(&pull.reference, &q);
                rhs += jacobian * from_reference;
            }
            let pose_error = errors.0.hypot(errors.1);
            let Some(y) = solve_damped(&(jacobian * weighted), &rhs, settings.damping, pose_error)
            else {
                break;
            };
            let mut step = weighted * y - from_reference;
            let largest = step.amax();
            if converged && largest < STATIONARY {
                return Ok((self.wrapped(&q), jacobian));
            }
            if largest > settings.max_step {
                step *= settings.max_step / largest;
            }
            q += step;
        }
        Err(Unusable::NotConverged {
            iterations,
            position_error: errors.0,
            heading_error: errors.1,
        })
    }

    /// Checks that `q` is a usable node configuration: its Jacobian well conditioned
    /// (`σ_min(J) ≥` [`IkSettings::min_singular_value`], `J` in metres and radians as it is)
    /// and within the joint limits. Returns the Jacobian.
    ///
    /// # Errors
    ///
    /// [`Unusable::IllConditioned`] or [`Unusable::OutsideJointLimits`].
    pub fn configure(
        &self,
        q: &Joints<N>,
        settings: &IkSettings,
    ) -> Result<SpatialJacobian<N>, Unusable> {
        let jacobian = self.jacobian(q);
        self.validate(q, &jacobian, settings)?;
        Ok(jacobian)
    }

    /// [`configure`](Self::configure) for a configuration whose Jacobian is known.
    pub(crate) fn validate(
        &self,
        q: &Joints<N>,
        jacobian: &SpatialJacobian<N>,
        settings: &IkSettings,
    ) -> Result<(), Unusable> {
        self.validate_gram(q, &(jacobian * jacobian.transpose()), settings)
    }

    /// [`validate`](Self::validate) with the Gram matrix `JJᵀ` computed.
    pub(crate) fn validate_gram(
        &self,
        q: &Joints<N>,
        gram: &Gram,
        settings: &IkSettings,
    ) -> Result<(), Unusable> {
        let threshold = settings.min_singular_value;
        // λ_min(JJᵀ) ≥ t² exactly when JJᵀ − t²I is positive semi-definite: one Cholesky
        // certifies it, and only a failure pays for the eigenvalues.
        let floor = threshold * threshold;
        if (gram - Gram::identity() * floor).cholesky().is_none() {
            let sigma_min = smallest_singular_value_of(gram);
            if sigma_min.is_nan() || sigma_min < threshold {
                return Err(Unusable::IllConditioned {
                    sigma_min,
                    threshold,
                });
            }
        }
        self.check_limits(q)
    }
}

/// The smallest singular value of a `6 × N` Jacobian, 0 when its rank is below 6.
pub fn smallest_singular_value<const N: usize>(jacobian: &SpatialJacobian<N>) -> f64 {
    smallest_singular_value_of(&(jacobian * jacobian.transpose()))
}

fn smallest_singular_value_of(gram: &Gram) -> f64 {
    if gram.iter().any(|x| !x.is_finite()) {
        return f64::NAN;
    }
    clamped_sqrt(SymmetricEigen::new(*gram).eigenvalues.min())
}

/// Solves `(a + μI) x = b` for a symmetric positive semi-definite `a`, `μ = min(λ², ‖e‖²)` with
/// `e` the pose error: a Levenberg–Marquardt step damped far from the solution and near a
/// singularity, and all but undamped near a regular solution (where `μ` is negligible beside
/// `a`'s eigenvalues), so that Newton keeps its quadratic convergence; one Cholesky factor. `None`
/// when no factor exists (NaN entries, or `a` singular and the error zero).
fn solve_damped(a: &Gram, b: &Twist, damping: f64, error: f64) -> Option<Twist> {
    let floor = (damping * damping).min(error * error);
    let x = (a + Gram::identity() * floor).cholesky()?.solve(b);
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// `Σ⁻¹Jᵀ`; for a diagonal Σ the rows of `Jᵀ` scaled by the precisions.
fn weighted_transpose<const N: usize>(
    jacobian: &SpatialJacobian<N>,
    sigma: &Covariance<N>,
) -> SMatrix<f64, N, 6> {
    let mut weighted = jacobian.transpose();
    if sigma.is_diagonal() {
        let inverse = sigma.inverse();
        for (i, mut row) in weighted.row_iter_mut().enumerate() {
            row *= inverse[(i, i)];
        }
        weighted
    } else {
        sigma.inverse() * weighted
    }
}
