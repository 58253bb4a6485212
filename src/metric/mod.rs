//! Edge costs for an arm on its task lattice (a planar arm on SE(2), a spatial arm on SE(3)):
//! the covariant metric of the paper, its Σ-optimal variant, the Euclidean baseline, and
//! heuristics for them.
//!
//! The paper carries the joint covariance Σ to the task space with the *inverse pullback*
//! `M = (J⁺)ᵀ Σ J⁺` (its eq. 1/13) and prices a task-space segment `Δx` at `sqrt(Δxᵀ M Δx)`
//! (eq. 11). Here:
//!
//! | piece | what |
//! | --- | --- |
//! | [`Tensor`] | `M = (J⁺)ᵀΣJ⁺` (the paper) or `M* = (JΣ⁻¹Jᵀ)⁻¹` (the least Σ-weighted joint motion for a task motion) |
//! | [`CostRule`] | how an edge is integrated: left point (eq. 11), trapezoid (default), midpoint, Gauss–Legendre 2, joint chord |
//! | [`TaskArm`], [`TaskLattice`] | what the node table and metric need of an arm and its lattice, beyond [`Kinematics`](crate::kinematics::Kinematics): one table and one metric serve planar and spatial arms |
//! | [`ArmNodes`] | per-node inverse kinematics, Jacobian and tensors, computed on first use and cached; the [`IkPolicy`] |
//! | [`ArmMetric`] | the [`Metric`](crate::search::Metric) of the lattice: covariant or Euclidean costs |
//! | [`CertifiedBound`], [`JointDistance`], [`StraightLine`] | heuristics (and `search::Zero`) |
//! | [`JointQuery`], [`JointMetric`], [`SelfMotionDistance`] | planning in joint space: the query on a [`JointLattice`](crate::lattice::JointLattice) that ends on the goal's self-motion set, exact Σ-lengths with lazy collision tests, the distance to the goal set |
//!
//! Where the maths comes from, and the test oracles: `docs/background.md` in the repository, "Planar arms" to "Heuristics".

mod arm_metric;
mod classes;
mod heuristics;
mod joint_space;
mod nodes;
mod roadmap;
#[cfg(feature = "spatial")]
mod spatial;
mod task;
mod tensor;

pub use arm_metric::{ArmMetric, EdgeCost};
pub use classes::{AnyClass, ClassCell, ClassError, ClassMetric, ClassNodes, MOST_CLASSES};
pub use heuristics::{CertifiedBound, JointDistance, StraightLine};
pub use joint_space::{JointEdge, JointMetric, JointNode, JointQuery, SelfMotionDistance};
pub use nodes::{ArmNodes, ArmStats, Endpoint, EvaluatedEdge, IkPolicy, Node, QueryError};
pub use roadmap::{RoadmapDistance, RoadmapMetric};
#[cfg(feature = "spatial")]
pub use spatial::{SpatialBound, SpatialMetric, SpatialNode, SpatialNodes, SpatialQueryError};
pub use task::{TaskArm, TaskLattice};
pub use tensor::{Tensors, certified_constant, covariant_tensors, length_under, scaled_length};

use nalgebra::Matrix3;

use crate::kinematics::{Covariance, Jacobian, PlanarArm, Pose, Unusable, adjugate, clamped_sqrt};

/// A metric or heuristic that cannot be built as asked.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MetricError {
    /// The Euclidean heading scale must be finite and positive.
    #[error("heading scale {value} is invalid: it must be finite and positive (metres per radian)")]
    InvalidHeadingScale {
        /// The value given.
        value: f64,
    },
    /// The heuristic exists only for some arm sizes.
    #[error("the joint-distance heuristic needs an arm of 3 or 4 links, this one has {links}")]
    UnsupportedLinks {
        /// The arm's number of links.
        links: usize,
    },
    /// The goal is not a usable node.
    #[error("goal pose {pose:.6} is not usable: {reason}")]
    UnusableGoal {
        /// The goal's pose.
        pose: Pose,
        /// Why.
        reason: Unusable,
    },
}

/// Which task-space tensor prices a motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Tensor {
    /// The paper's inverse pullback `M = (J⁺)ᵀ Σ J⁺`: `dxᵀMdx` is the Σ-length² of the
    /// minimum-*Euclidean*-norm joint motion `J⁺dx`. Not invariant under a change of joint
    /// coordinates when `N > 3`.
    #[default]
    InversePullback,
    /// `M* = (J Σ⁻¹ Jᵀ)⁻¹`: `dxᵀM*dx` is the least Σ-length² of any joint motion that makes
    /// `dx`. `M* ⪯ M`, with equality for 3 links; coordinate-invariant.
    Submersion,
}

/// How the cost of an edge from `x_a` to `x_b = x_a + d` is integrated, with
/// `F(t) = sqrt(dᵀ T(x_a + t d) d)` along the straight segment in `(x, y, φ)` and `T` the
/// [`Tensor`].
///
/// | rule | cost | order | inverse kinematics inside the edge |
/// | --- | --- | --- | --- |
/// | `LeftPoint` (the paper's eq. 11) | `F(0)` | 1, asymmetric | none |
/// | `Trapezoid` (default) | `(F(0) + F(1)) / 2` | 2 | none |
/// | `Midpoint` | `F(½)` | 2 | 1 point |
/// | `GaussLegendre2` | `(F(½ − 1/√12) + F(½ + 1/√12)) / 2` | 4 | 2 points |
/// | `JointChord` | `sqrt(Δqᵀ Σ Δq)`, `Δq = wrap(q_b − q_a)` | exact for joint-space straight lines | none |
///
/// The orders are those of the global error of a path as the lattice is refined. The joint
/// chord ignores the tensor: it is the Σ-length of moving the joints in a straight line between
/// the end configurations, which is what an arm executing the plan does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum CostRule {
    /// `F(0)`: the paper's rule.
    LeftPoint,
    /// `(F(0) + F(1)) / 2`.
    #[default]
    Trapezoid,
    /// `F(½)`.
    Midpoint,
    /// Two-point Gauss–Legendre.
    GaussLegendre2,
    /// The Σ-length of the joint-space chord.
    JointChord,
}

impl CostRule {
    /// Whether the rule needs configurations inside the edge.
    pub const fn has_interior_points(self) -> bool {
        matches!(self, Self::Midpoint | Self::GaussLegendre2)
    }
}

/// The paper's inverse pullback `M = (J⁺)ᵀ Σ J⁺` at a configuration with Jacobian `J`, computed as
/// `A (JΣJᵀ) A` with `A = (JJᵀ)⁻¹`; `None` when `JJᵀ` is [numerically
/// singular](NUMERICALLY_SINGULAR) (always for an arm of fewer than 3 links).
pub fn inverse_pullback<const N: usize>(
    jacobian: &Jacobian<N>,
    sigma: &Covariance<N>,
) -> Option<Matrix3<f64>> {
    let grams = Grams::new(jacobian, sigma);
    invertible(&grams.plain)
        .then(|| grams.inverse_pullback())
        .flatten()
}

/// `M* = (J Σ⁻¹ Jᵀ)⁻¹`; `None` when `JΣ⁻¹Jᵀ` is [numerically singular](NUMERICALLY_SINGULAR).
pub fn submersion<const N: usize>(
    jacobian: &Jacobian<N>,
    sigma: &Covariance<N>,
) -> Option<Matrix3<f64>> {
    let grams = Grams::new(jacobian, sigma);
    invertible(&grams.inverse)
        .then(|| grams.submersion())
        .flatten()
}

/// The ratio of smallest to largest eigenvalue below which [`inverse_pullback`] and
/// [`submersion`] call a Gram matrix singular. At `1e-12` (a Jacobian whose singular values
/// differ by a factor of a million) the inverse's entries would carry relative errors of about
/// `1e-4`, and beyond it they soon become rounding noise of size `1e15`.
///
/// The planner's nodes apply their own, stricter test ([`IkSettings::min_singular_value`]).
///
/// [`IkSettings::min_singular_value`]: crate::kinematics::IkSettings::min_singular_value
pub const NUMERICALLY_SINGULAR: f64 = 1e-12;

/// Whether a symmetric positive semi-definite `a` is safely invertible: its smallest eigenvalue,
/// which `det / tr(adj a)` bounds within a factor of 3, is above [`NUMERICALLY_SINGULAR`] times
/// its largest (at most `tr a`). False for NaN entries.
fn invertible(a: &Matrix3<f64>) -> bool {
    let (adjugate, determinant) = adjugate(a);
    determinant > NUMERICALLY_SINGULAR * adjugate.trace() * a.trace()
}

/// The push-forward `C = J Σ Jᵀ`: the first-order task-space covariance of a joint error with
/// covariance Σ (the ellipse of the paper's Fig. 1, which is not `M`'s unit ball).
pub fn pushforward<const N: usize>(jacobian: &Jacobian<N>, sigma: &Covariance<N>) -> Matrix3<f64> {
    Grams::new(jacobian, sigma).sigma
}

/// The three Gram matrices of a Jacobian that the tensors are made of, symmetric by
/// construction. With a diagonal Σ all three come from one pass over the columns of `J`: `24N`
/// operations, where the general products take about `12N²`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Grams {
    /// `J Jᵀ`.
    pub(crate) plain: Matrix3<f64>,
    /// `J Σ Jᵀ`.
    pub(crate) sigma: Matrix3<f64>,
    /// `J Σ⁻¹ Jᵀ`.
    pub(crate) inverse: Matrix3<f64>,
}

impl Grams {
    pub(crate) fn new<const N: usize>(jacobian: &Jacobian<N>, sigma: &Covariance<N>) -> Self {
        let Some(variances) = sigma.variances() else {
            let transpose = jacobian.transpose();
            return Self {
                plain: symmetrised(&(jacobian * transpose)),
                sigma: symmetrised(&(jacobian * sigma.matrix() * transpose)),
                inverse: symmetrised(&(jacobian * sigma.inverse() * transpose)),
            };
        };
        // The upper triangles, entry by entry: (0,0) (0,1) (0,2) (1,1) (1,2) (2,2).
        let (mut plain, mut weighted, mut inverse) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        for k in 0..N {
            let (a, b, c) = (jacobian[(0, k)], jacobian[(1, k)], jacobian[(2, k)]);
            let products = [a * a, a * b, a * c, b * b, b * c, c * c];
            let (variance, precision) = (variances[k], sigma.inverse()[(k, k)]);
            for (entry, product) in products.iter().enumerate() {
                plain[entry] += product;
                weighted[entry] += variance * product;
                inverse[entry] += precision * product;
            }
        }
        let full = |[m00, m01, m02, m11, m12, m22]: [f64; 6]| {
            Matrix3::new(m00, m01, m02, m01, m11, m12, m02, m12, m22)
        };
        Self {
            plain: full(plain),
            sigma: full(weighted),
            inverse: full(inverse),
        }
    }

    /// `M = A (JΣJᵀ) A`, `A = (JJᵀ)⁻¹`.
    pub(crate) fn inverse_pullback(&self) -> Option<Matrix3<f64>> {
        let (adjugate, determinant) = adjugate(&self.plain);
        if determinant == 0.0 {
            return None;
        }
        let a = adjugate / determinant;
        Some(symmetrised(&(a * self.sigma * a)))
    }

    /// `M* = (JΣ⁻¹Jᵀ)⁻¹`.
    pub(crate) fn submersion(&self) -> Option<Matrix3<f64>> {
        let (adjugate, determinant) = adjugate(&self.inverse);
        (determinant != 0.0).then(|| adjugate / determinant)
    }
}

fn symmetrised(m: &Matrix3<f64>) -> Matrix3<f64> {
    (m + m.transpose()) * 0.5
}

/// `sqrt(dᵀ T d)`, the length of the task increment `d` under the tensor `T`.
#[inline]
pub fn tensor_length(tensor: &Matrix3<f64>, d: &[f64; 3]) -> f64 {
    clamped_sqrt(task::pair_form(&task::pair_products(d), |i, j| {
        tensor[(i, j)]
    }))
}

/// The constant `c` of the certified bound `cost ≥ c·|Δx|_W` (`W = diag(1, 1, r)`) for an arm and
/// Σ, valid for both tensors, every cost rule and every configuration with full-rank Jacobian:
///
/// `c = sqrt(λ_min(Σ)) / sqrt(Σ_j (R_j² + r²))`, `R_j = L_j + … + L_N`
///
/// (docs/background.md, "The certified bound": `|Δx|_W ≤ σ_max(WJ)|Δq|`, `σ_max(WJ)² ≤ ‖WJ‖_F² ≤ Σ_j (R_j² + r²)`, and
/// `Δqᵀ Σ Δq ≥ λ_min |Δq|²`).
pub fn certified_bound_constant<const N: usize>(
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    heading_scale: f64,
) -> f64 {
    certified_constant(arm, sigma, heading_scale)
}

/// `|d|_W = sqrt(Δx² + Δy² + (r Δφ)²)`: task-space length with heading scale `r` (metres per
/// radian).
#[inline]
pub fn weighted_length(d: &[f64; 3], heading_scale: f64) -> f64 {
    (d[0] * d[0] + d[1] * d[1] + (heading_scale * d[2]).powi(2)).sqrt()
}
