//! Inverse kinematics: Newton–Raphson with the pseudo-inverse, seeded or canonical.

use nalgebra::{Matrix3, SMatrix, Vector3};

use super::{Covariance, Jacobian, Joints, PlanarArm, Pose, Unusable, wrap_angle, wrap_joints};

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
    /// pseudo-inverse step where `σ_min(J) < λ`. Default 0.05.
    pub damping: f64,
    /// A configuration is usable only if `σ_min(J)` is at least this. Default 0.05.
    pub min_singular_value: f64,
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

/// Canonical IK has settled on the self-motion manifold when its step is below this (radians).
const SETTLED_STEP: f64 = 1e-9;

/// The smallest singular value of a `3 × N` Jacobian: `sqrt(λ_min(J Jᵀ))`, 0 when `J` has rank
/// below 3.
pub fn smallest_singular_value<const N: usize>(jacobian: &Jacobian<N>) -> f64 {
    smallest_eigenvalue(&(jacobian * jacobian.transpose()))
        .max(0.0)
        .sqrt()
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

/// Solves `a x = b` for a symmetric positive semi-definite 3 × 3 `a`, adding `λ²I` to `a` when its
/// smallest eigenvalue is below `λ²` (a damped solve near singularities).
fn solve_damped(a: &Matrix3<f64>, b: &Vector3<f64>, damping: f64) -> Option<Vector3<f64>> {
    let floor = damping * damping;
    // λ_min ≥ det / (λ_mid λ_max) ≥ det / (tr / 2)²: a cheap certificate for the common case.
    let half_trace = a.trace() / 2.0;
    let well_conditioned =
        a.determinant() >= floor * half_trace * half_trace || smallest_eigenvalue(a) >= floor;
    let a = if well_conditioned {
        *a
    } else {
        a + Matrix3::identity() * floor
    };
    a.try_inverse().map(|inverse| inverse * b)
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
        self.reachability(pose)?;
        self.newton(pose, *seed, None, settings)
    }

    /// The canonical configuration of `pose`: one per pose, whatever the route to it.
    ///
    /// The rule: the configuration nearest `reference` in the Σ-norm `‖wrap(q − q_ref)‖_Σ`.
    /// - 3 links: the self-motion set of a pose is two points (elbow up, elbow down), both found in
    ///   closed form; the nearer one within the joint limits wins, so the rule is exact.
    /// - 4 or more links: Newton–Raphson started at `reference`, each step the Σ-weighted
    ///   least-change step `Δq = d + Σ⁻¹Jᵀ(JΣ⁻¹Jᵀ)⁻¹(e − J d)` with `d = wrap(q_ref − q)`,
    ///   which corrects the pose error and moves along the self-motion manifold towards the
    ///   reference. It stops when the pose error is within tolerance and the step is negligible:
    ///   a local minimum of the distance, a deterministic function of the pose (same reference,
    ///   same result, bit for bit).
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
        self.reachability(pose)?;
        if N == 3 {
            return self.nearest_elbow(pose, reference, sigma);
        }
        self.newton(
            pose,
            wrap_joints(reference),
            Some((reference, sigma.inverse())),
            settings,
        )
    }

    /// Newton–Raphson towards `target` from `q`; with a reference, Σ-weighted with a pull towards
    /// it (see [`solve_canonical`](Self::solve_canonical)).
    fn newton(
        &self,
        target: &Pose,
        mut q: Joints<N>,
        reference: Option<(&Joints<N>, &SMatrix<f64, N, N>)>,
        settings: &IkSettings,
    ) -> Result<Joints<N>, Unusable> {
        let mut errors = (f64::INFINITY, f64::INFINITY);
        for _ in 0..settings.max_iterations {
            let (pose, jacobian) = self.pose_and_jacobian(&q);
            let error = Vector3::new(
                target.x - pose.x,
                target.y - pose.y,
                wrap_angle(target.phi - pose.phi),
            );
            errors = (error[0].hypot(error[1]), error[2].abs());
            let converged = errors.0 < settings.tolerance && errors.1 < settings.tolerance;
            let step = match reference {
                None => {
                    if converged {
                        return Ok(wrap_joints(&q));
                    }
                    let a = jacobian * jacobian.transpose();
                    let Some(y) = solve_damped(&a, &error, settings.damping) else {
                        break;
                    };
                    jacobian.transpose() * y
                }
                Some((reference, weight_inverse)) => {
                    let d = wrap_joints(&(reference - q));
                    let weighted = weight_inverse * jacobian.transpose();
                    let a = jacobian * weighted;
                    let Some(y) = solve_damped(&a, &(error - jacobian * d), settings.damping)
                    else {
                        break;
                    };
                    let step = d + weighted * y;
                    if converged && step.amax() < SETTLED_STEP {
                        return Ok(wrap_joints(&q));
                    }
                    step
                }
            };
            let largest = step.amax();
            q += if largest > settings.max_step {
                step * (settings.max_step / largest)
            } else {
                step
            };
        }
        if reference.is_some() && errors.0 < settings.tolerance && errors.1 < settings.tolerance {
            // The pose is met; only the pull towards the reference had not settled.
            return Ok(wrap_joints(&q));
        }
        Err(Unusable::NotConverged {
            iterations: settings.max_iterations,
            position_error: errors.0,
            heading_error: errors.1,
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
        let (sin, cos) = pose.phi.sin_cos();
        let (wx, wy) = (pose.x - l3 * cos, pose.y - l3 * sin);
        let cos_elbow =
            ((wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let elbow = cos_elbow.acos();
        [elbow, -elbow].map(|q2| {
            let q1 = wy.atan2(wx) - (l2 * q2.sin()).atan2(l1 + l2 * cos_elbow);
            let mut q = Joints::<N>::zeros();
            q[0] = wrap_angle(q1);
            q[1] = q2;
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
        let sigma_min = smallest_singular_value(&jacobian);
        if sigma_min.is_nan() || sigma_min < settings.min_singular_value {
            return Err(Unusable::IllConditioned {
                sigma_min,
                threshold: settings.min_singular_value,
            });
        }
        self.check_limits(q)?;
        Ok((jacobian, sigma_min))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SymmetricEigen;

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
