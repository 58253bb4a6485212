//! Inverse kinematics: Newton–Raphson with the pseudo-inverse, seeded or canonical.

use nalgebra::{Matrix3, Vector3};

use super::trig::sin_cos;

use super::{
    Covariance, Jacobian, Joints, KinematicsError, PlanarArm, Pose, Unusable, clamped_sqrt,
    wrap_angle, wrap_joints,
};

/// How inverse kinematics iterates and when it gives up, and the conditioning threshold that
/// decides whether a configuration is usable.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct IkSettings {
    /// Convergence: position error and heading error (radians) both below this. Default 1e-10.
    pub tolerance: f64,
    /// Iteration cap. Default 100.
    pub max_iterations: u32,
    /// Each step is scaled down so that no joint moves more than this (radians). Default 0.5.
    pub max_step: f64,
    /// Damping `λ` of the damped-least-squares step `Jᵀ(JJᵀ + λ²I)⁻¹e`, taken instead of the
    /// pseudo-inverse step where `σ_min(J) < λ` (for the Σ-weighted canonical step, where the
    /// smallest eigenvalue of `JΣ⁻¹Jᵀ` is below `λ²`). Default 0.05.
    pub damping: f64,
    /// A configuration is usable only if `σ_min(J)` is at least this. Default 0.05.
    pub min_singular_value: f64,
}

impl IkSettings {
    /// Checks every setting: tolerance, step and damping finite and positive, at least one
    /// iteration, and a conditioning threshold finite and non-negative.
    ///
    /// # Errors
    ///
    /// [`KinematicsError::InvalidIkSettings`] naming the setting and its allowed range.
    pub fn validate(&self) -> Result<(), KinematicsError> {
        let positive = "finite and positive";
        for (setting, value, ok, allowed) in [
            (
                "tolerance",
                self.tolerance,
                self.tolerance.is_finite() && self.tolerance > 0.0,
                positive,
            ),
            (
                "max_step",
                self.max_step,
                self.max_step.is_finite() && self.max_step > 0.0,
                positive,
            ),
            (
                "damping",
                self.damping,
                self.damping.is_finite() && self.damping > 0.0,
                positive,
            ),
            (
                "min_singular_value",
                self.min_singular_value,
                self.min_singular_value.is_finite() && self.min_singular_value >= 0.0,
                "finite and non-negative",
            ),
            (
                "max_iterations",
                f64::from(self.max_iterations),
                self.max_iterations > 0,
                "at least 1",
            ),
        ] {
            if !ok {
                return Err(KinematicsError::InvalidIkSettings {
                    setting,
                    value,
                    allowed,
                });
            }
        }
        Ok(())
    }
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            max_iterations: 100,
            max_step: 0.5,
            damping: 0.05,
            min_singular_value: 0.05,
        }
    }
}

/// The smallest singular value of a `3 × N` Jacobian: `sqrt(λ_min(J Jᵀ))`, 0 when `J` has rank
/// below 3.
pub fn smallest_singular_value<const N: usize>(jacobian: &Jacobian<N>) -> f64 {
    singular_value_of(&(jacobian * jacobian.transpose()))
}

/// `sqrt(λ_min)` of a Gram matrix `JJᵀ`.
pub(crate) fn singular_value_of(gram: &Matrix3<f64>) -> f64 {
    clamped_sqrt(smallest_eigenvalue(gram))
}

/// The smallest eigenvalue of a symmetric 3 × 3 matrix, in closed form (the trigonometric
/// solution of the characteristic cubic).
pub(crate) fn smallest_eigenvalue(m: &Matrix3<f64>) -> f64 {
    let off = m[(0, 1)].powi(2) + m[(0, 2)].powi(2) + m[(1, 2)].powi(2);
    if off == 0.0 {
        return m[(0, 0)].min(m[(1, 1)]).min(m[(2, 2)]);
    }
    let mean = m.trace() / 3.0;
    let spread = ((m[(0, 0)] - mean).powi(2)
        + (m[(1, 1)] - mean).powi(2)
        + (m[(2, 2)] - mean).powi(2)
        + 2.0 * off)
        / 6.0;
    let p = spread.sqrt();
    let b = (m - Matrix3::identity() * mean) / p;
    let angle = (b.determinant() / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    mean + 2.0 * p * (angle + 2.0 * std::f64::consts::FRAC_PI_3).cos()
}

/// A cheap certificate that the smallest eigenvalue of a symmetric positive semi-definite
/// 3 × 3 matrix is at least `floor`, from its adjugate and determinant; false when it cannot
/// tell (the caller then computes the eigenvalue) and for NaN.
fn certified_at_least((adjugate, determinant): &(Matrix3<f64>, f64), floor: f64) -> bool {
    // λ_min = det / (λ_mid λ_max) ≥ det / (λ_min λ_mid + λ_min λ_max + λ_mid λ_max), and the
    // denominator is the trace of the adjugate: within a factor 3 of λ_min, and much closer when
    // λ_min is small beside the others, so the exact test is rarely needed.
    let trace = adjugate.trace();
    trace > 0.0 && *determinant >= floor * trace
}

/// Solves `a x = b` for a symmetric positive semi-definite 3 × 3 `a`, adding `λ²I` to `a` when its
/// smallest eigenvalue is below `λ²` (a damped solve near singularities). Closed form (adjugate),
/// as this is in the inner loop of inverse kinematics.
fn solve_damped(a: &Matrix3<f64>, b: &Vector3<f64>, damping: f64) -> Option<Vector3<f64>> {
    let floor = damping * damping;
    let factors = adjugate(a);
    let undamped = certified_at_least(&factors, floor) || smallest_eigenvalue(a) >= floor;
    let (inverse_scaled, determinant) = if undamped {
        factors
    } else {
        adjugate(&(a + Matrix3::identity() * floor))
    };
    (determinant > 0.0).then(|| inverse_scaled * b / determinant)
}

/// The adjugate and the determinant of a symmetric 3 × 3 matrix.
pub(crate) fn adjugate(a: &Matrix3<f64>) -> (Matrix3<f64>, f64) {
    let c00 = a[(1, 1)] * a[(2, 2)] - a[(1, 2)] * a[(1, 2)];
    let c01 = a[(0, 2)] * a[(1, 2)] - a[(0, 1)] * a[(2, 2)];
    let c02 = a[(0, 1)] * a[(1, 2)] - a[(0, 2)] * a[(1, 1)];
    let c11 = a[(0, 0)] * a[(2, 2)] - a[(0, 2)] * a[(0, 2)];
    let c12 = a[(0, 1)] * a[(0, 2)] - a[(0, 0)] * a[(1, 2)];
    let c22 = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(0, 1)];
    let determinant = a[(0, 0)] * c00 + a[(0, 1)] * c01 + a[(0, 2)] * c02;
    (
        Matrix3::new(c00, c01, c02, c01, c11, c12, c02, c12, c22),
        determinant,
    )
}

/// A configuration found by inverse kinematics and the Jacobian there (computed on the way).
pub(crate) type Solution<const N: usize> = (Joints<N>, Jacobian<N>);

/// The reference posture of a planar arm's canonical IK, with its end effector's heading and
/// its bearing from the base (`None` at the base), computed once rather than on every solve
/// ([`Kinematics::reference`](super::Kinematics::reference)).
#[derive(Clone, Copy, Debug)]
pub struct Reference<const N: usize> {
    pub(crate) q: Joints<N>,
    heading: f64,
    bearing: Option<f64>,
}

impl<const N: usize> Reference<N> {
    /// The posture turned at the base towards `target`'s position, and at the last joint to its
    /// heading.
    fn facing(&self, target: &Pose) -> Joints<N> {
        let mut q = self.q;
        let turn = match self.bearing {
            Some(bearing) if target.x != 0.0 || target.y != 0.0 => {
                target.y.atan2(target.x) - bearing
            }
            _ => 0.0,
        };
        q[0] += turn;
        q[N - 1] += wrap_angle(target.phi - self.heading - turn);
        wrap_joints(&q)
    }
}

/// Where Newton–Raphson starts: a configuration, and its Jacobian if known.
#[derive(Clone, Copy)]
struct Start<'a, const N: usize> {
    q: Joints<N>,
    jacobian: Option<&'a Jacobian<N>>,
}

/// The pose at `q` from its Jacobian `J`: column 0 holds the end effector's position
/// (`[−y, x, 1]`, the base at the origin), the heading is the sum of the angles.
fn pose_from_jacobian<const N: usize>(jacobian: &Jacobian<N>, q: &Joints<N>) -> Pose {
    Pose::new(jacobian[(1, 0)], -jacobian[(0, 0)], wrap_angle(q.sum()))
}

impl<const N: usize> PlanarArm<N> {
    /// The configuration reached by Newton–Raphson from `seed`: the paper's IK.
    ///
    /// Each step is the minimum-norm correction `J⁺e` of the pose error `e` (heading error
    /// wrapped), damped near singularities and clipped to [`IkSettings::max_step`]. The result
    /// depends on the seed: seeded from a neighbour's configuration it tracks that neighbour's
    /// branch, which is why the paper's planner gives a node a configuration that depends on the
    /// route to it.
    ///
    /// # Errors
    ///
    /// [`Unusable::Unreachable`] (checked first, in closed form) or
    /// [`Unusable::NotConverged`]. Conditioning and joint limits are not checked here; see
    /// [`configure`](Self::configure).
    pub fn solve_seeded(
        &self,
        pose: &Pose,
        seed: &Joints<N>,
        settings: &IkSettings,
    ) -> Result<Joints<N>, Unusable> {
        self.seeded_solution(pose, seed, None, settings)
            .map(|(q, _)| q)
    }

    /// [`solve_seeded`](Self::solve_seeded), with the Jacobian at the result; `seed` may come
    /// with its Jacobian (a neighbouring node's), which saves the first evaluation.
    pub(crate) fn seeded_solution(
        &self,
        pose: &Pose,
        seed: &Joints<N>,
        seed_jacobian: Option<&Jacobian<N>>,
        settings: &IkSettings,
    ) -> Result<Solution<N>, Unusable> {
        self.reachability(pose)?;
        let start = Start {
            q: *seed,
            jacobian: seed_jacobian,
        };
        self.newton(pose, start, None, settings)
    }

    /// The canonical configuration of `pose`: one per pose, whatever the route to it, close to
    /// the posture `reference` in the Σ-norm `‖wrap(q − q_ref)‖_Σ`.
    ///
    /// - 3 links: the self-motion set of a pose is two points (elbow up, elbow down), both found in
    ///   closed form; the one nearer `reference` within the joint limits wins. Exact.
    /// - 4 or more links: Newton–Raphson from `reference` turned about the base to face the
    ///   pose (and its last joint turned to the pose's heading), each step the Σ-weighted least
    ///   change `Δq = Σ⁻¹Jᵀ(JΣ⁻¹Jᵀ)⁻¹e` of the pose error `e`, clipped and damped as in
    ///   [`solve_seeded`](Self::solve_seeded). The arm keeps the reference's shape where it can
    ///   and bends its cheapest joints (smallest variance) most; the result is a deterministic
    ///   function of the pose: same reference, same result, bit for bit.
    ///
    /// # Errors
    ///
    /// [`Unusable::Unreachable`], [`Unusable::NotConverged`], and for 3 links
    /// [`Unusable::OutsideJointLimits`] when neither elbow solution is within the limits.
    pub fn solve_canonical(
        &self,
        pose: &Pose,
        reference: &Joints<N>,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<Joints<N>, Unusable> {
        self.canonical_solution(pose, &self.reference(reference), sigma, settings)
            .map(|(q, _)| q)
    }

    /// `q` as the reference posture of canonical IK, with what each solve needs of it.
    pub(crate) fn reference(&self, q: &Joints<N>) -> Reference<N> {
        let pose = self.pose(q);
        let bearing = (pose.x != 0.0 || pose.y != 0.0).then(|| pose.y.atan2(pose.x));
        Reference {
            q: *q,
            heading: pose.phi,
            bearing,
        }
    }

    /// [`solve_canonical`](Self::solve_canonical), with the Jacobian at the result.
    pub(crate) fn canonical_solution(
        &self,
        pose: &Pose,
        reference: &Reference<N>,
        sigma: &Covariance<N>,
        settings: &IkSettings,
    ) -> Result<Solution<N>, Unusable> {
        self.reachability(pose)?;
        if N == 3 {
            let q = self.nearest_elbow(pose, &reference.q, sigma)?;
            return Ok((q, self.jacobian(&q)));
        }
        let start = Start {
            q: reference.facing(pose),
            jacobian: None,
        };
        self.newton(pose, start, Some(sigma), settings)
    }

    /// Newton–Raphson towards `target` from `start`, each step the least change of the pose error
    /// in the joint metric `W = Σ` (identity without one): `Δq = W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹e`.
    fn newton(
        &self,
        target: &Pose,
        start: Start<'_, N>,
        weight: Option<&Covariance<N>>,
        settings: &IkSettings,
    ) -> Result<Solution<N>, Unusable> {
        let tolerance_squared = settings.tolerance * settings.tolerance;
        let mut error = Vector3::repeat(f64::INFINITY);
        let mut iterations = 0;
        let mut q = start.q;
        let mut known = start.jacobian;
        for _ in 0..settings.max_iterations {
            iterations += 1;
            let (pose, jacobian) = match known.take() {
                Some(jacobian) => (pose_from_jacobian(jacobian, &q), *jacobian),
                None => self.pose_and_jacobian(&q),
            };
            error = Vector3::new(
                target.x - pose.x,
                target.y - pose.y,
                wrap_angle(target.phi - pose.phi),
            );
            if error[0] * error[0] + error[1] * error[1] < tolerance_squared
                && error[2].abs() < settings.tolerance
            {
                return Ok((wrap_joints(&q), jacobian));
            }
            let weighted = weighted_transpose(&jacobian, weight);
            let Some(y) = solve_damped(&gram(&jacobian, &weighted), &error, settings.damping)
            else {
                break;
            };
            let mut step = Joints::<N>::from_fn(|k, _| {
                weighted[(k, 0)] * y[0] + weighted[(k, 1)] * y[1] + weighted[(k, 2)] * y[2]
            });
            let largest = step.amax();
            if largest > settings.max_step {
                step *= settings.max_step / largest;
            }
            q += step;
        }
        Err(Unusable::NotConverged {
            iterations,
            position_error: error[0].hypot(error[1]),
            heading_error: error[2].abs(),
        })
    }

    /// For 3 links: the elbow solution nearest `reference` in the Σ-norm, within the limits.
    fn nearest_elbow(
        &self,
        pose: &Pose,
        reference: &Joints<N>,
        sigma: &Covariance<N>,
    ) -> Result<Joints<N>, Unusable> {
        let mut best: Option<(f64, Joints<N>)> = None;
        let mut limit_error = None;
        for q in self.elbow_solutions(pose) {
            if let Err(error) = self.check_limits(&q) {
                limit_error = Some(error);
                continue;
            }
            let distance = sigma.norm_squared(&wrap_joints(&(q - reference)));
            if best.as_ref().is_none_or(|(d, _)| distance < *d) {
                best = Some((distance, q));
            }
        }
        match (best, limit_error) {
            (Some((_, q)), _) => Ok(q),
            (None, Some(error)) => Err(error),
            // Unreachable: ruled out by the annulus test before this is called.
            (None, None) => Err(Unusable::NotConverged {
                iterations: 0,
                position_error: f64::NAN,
                heading_error: f64::NAN,
            }),
        }
    }

    /// The two closed-form solutions of a 3-link arm (elbow `q[1] ≥ 0` first); the wrist point is
    /// assumed reachable, so the elbow cosine is clamped against rounding only.
    fn elbow_solutions(&self, pose: &Pose) -> [Joints<N>; 2] {
        debug_assert_eq!(N, 3, "closed-form IK is for 3 links");
        let [l1, l2, l3] = [self.links()[0], self.links()[1], self.links()[2]];
        let (sin, cos) = sin_cos(pose.phi);
        let (wx, wy) = (pose.x - l3 * cos, pose.y - l3 * sin);
        let cos_elbow =
            ((wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let elbow = cos_elbow.acos();
        [elbow, -elbow].map(|q2| {
            let q1 = wy.atan2(wx) - (l2 * q2.sin()).atan2(l1 + l2 * cos_elbow);
            let mut q = Joints::<N>::zeros();
            q[0] = wrap_angle(q1);
            q[1] = wrap_angle(q2);
            q[2] = wrap_angle(pose.phi - q1 - q2);
            q
        })
    }

    /// Checks that `q` is a usable node configuration: its Jacobian well conditioned
    /// (`σ_min(J) ≥` [`IkSettings::min_singular_value`]) and its angles within the joint limits.
    /// Returns the Jacobian and `σ_min`.
    ///
    /// # Errors
    ///
    /// [`Unusable::IllConditioned`] or [`Unusable::OutsideJointLimits`].
    pub fn configure(
        &self,
        q: &Joints<N>,
        settings: &IkSettings,
    ) -> Result<(Jacobian<N>, f64), Unusable> {
        let jacobian = self.jacobian(q);
        self.validate(q, &(jacobian * jacobian.transpose()), settings)?;
        Ok((jacobian, smallest_singular_value(&jacobian)))
    }

    /// [`configure`](Self::configure) for a configuration whose Gram matrix `JJᵀ` is known.
    pub(crate) fn validate(
        &self,
        q: &Joints<N>,
        gram: &Matrix3<f64>,
        settings: &IkSettings,
    ) -> Result<(), Unusable> {
        let threshold = settings.min_singular_value;
        if !certified_at_least(&adjugate(gram), threshold * threshold) {
            let sigma_min = singular_value_of(gram);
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

/// `J W⁻¹Jᵀ` from `J` and `W⁻¹Jᵀ`, the upper triangle summed column by column and mirrored:
/// symmetric by construction, in half the products of the general matrix product (which also
/// did not unroll for a generic `N`).
fn gram<const N: usize>(
    jacobian: &Jacobian<N>,
    weighted: &nalgebra::SMatrix<f64, N, 3>,
) -> Matrix3<f64> {
    let mut upper = [0.0; 6];
    for k in 0..N {
        let (a, b, c) = (jacobian[(0, k)], jacobian[(1, k)], jacobian[(2, k)]);
        let (wa, wb, wc) = (weighted[(k, 0)], weighted[(k, 1)], weighted[(k, 2)]);
        upper[0] += a * wa;
        upper[1] += a * wb;
        upper[2] += a * wc;
        upper[3] += b * wb;
        upper[4] += b * wc;
        upper[5] += c * wc;
    }
    let [m00, m01, m02, m11, m12, m22] = upper;
    Matrix3::new(m00, m01, m02, m01, m11, m12, m02, m12, m22)
}

/// `W⁻¹Jᵀ` for the joint metric `W = Σ` (`Jᵀ` without one). For a diagonal `Σ` it scales the
/// rows of `Jᵀ`: the product with the diagonal inverse bit for bit, in `3N` products instead of
/// `3N²`.
fn weighted_transpose<const N: usize>(
    jacobian: &Jacobian<N>,
    weight: Option<&Covariance<N>>,
) -> nalgebra::SMatrix<f64, N, 3> {
    let mut weighted = jacobian.transpose();
    match weight {
        Some(sigma) if sigma.is_diagonal() => {
            let inverse = sigma.inverse();
            for (i, mut row) in weighted.row_iter_mut().enumerate() {
                row *= inverse[(i, i)];
            }
        }
        Some(sigma) => weighted = sigma.inverse() * weighted,
        None => {}
    }
    weighted
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SymmetricEigen;

    #[test]
    fn a_diagonal_weight_scales_rows_exactly_as_the_full_product() {
        let jacobian = Jacobian::<7>::from_fn(|r, c| ((r * 7 + c) as f64 * 0.37).sin() * 1.7);
        let sigma = Covariance::from_std_devs([1.0, 0.7, 0.5, 0.35, 0.25, 0.18, 0.125]).unwrap();
        assert!(sigma.is_diagonal());
        let fast = weighted_transpose(&jacobian, Some(&sigma));
        let full = sigma.inverse() * jacobian.transpose();
        assert_eq!(fast.map(f64::to_bits), full.map(f64::to_bits));
        assert_eq!(weighted_transpose(&jacobian, None), jacobian.transpose());
    }

    #[test]
    fn closed_form_eigenvalue_matches_nalgebra() {
        let mut state = 0x1234_5678_u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..200 {
            let a = Matrix3::from_fn(|_, _| next());
            let m = a * a.transpose();
            let reference = SymmetricEigen::new(m).eigenvalues.min();
            assert!((smallest_eigenvalue(&m) - reference).abs() < 1e-12, "{m}");
        }
        let diagonal = Matrix3::from_diagonal(&Vector3::new(3.0, 1.0, 2.0));
        assert!((smallest_eigenvalue(&diagonal) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn seeded_ik_reaches_the_pose_and_stops_on_unreachable_ones() {
        let arm = PlanarArm::new([1.0, 1.0, 1.0, 1.0]).unwrap();
        let settings = IkSettings::default();
        let q0 = Joints::from([0.3, 0.4, -0.2, 0.5]);
        let target = arm.pose(&Joints::from([0.5, 0.2, 0.1, 0.3]));
        let q = arm.solve_seeded(&target, &q0, &settings).unwrap();
        let reached = arm.pose(&q);
        assert!((reached.x - target.x).hypot(reached.y - target.y) < 1e-10);
        assert!(wrap_angle(reached.phi - target.phi).abs() < 1e-10);
        assert!(matches!(
            arm.solve_seeded(&Pose::new(5.0, 0.0, 0.0), &q0, &settings),
            Err(Unusable::Unreachable { .. })
        ));
    }
}
