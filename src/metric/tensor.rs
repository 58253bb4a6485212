//! The covariant tensors of any `D × N` Jacobian, for planar (`D = 3`) and spatial (`D = 6`)
//! arms alike.

use nalgebra::{SMatrix, SVector};

use super::NUMERICALLY_SINGULAR;
use crate::kinematics::{Covariance, Kinematics, clamped_sqrt};

/// `M = (J⁺)ᵀΣJ⁺` and `M* = (JΣ⁻¹Jᵀ)⁻¹` at one configuration, `D × D`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tensors<const D: usize> {
    /// The paper's inverse pullback `M`.
    pub m: SMatrix<f64, D, D>,
    /// The submersion metric `M*`.
    pub m_star: SMatrix<f64, D, D>,
}

impl<const D: usize> Tensors<D> {
    /// The tensor of the given kind.
    pub fn get(&self, tensor: super::Tensor) -> &SMatrix<f64, D, D> {
        match tensor {
            super::Tensor::InversePullback => &self.m,
            super::Tensor::Submersion => &self.m_star,
        }
    }
}

/// `M` and `M*` of a `D × N` Jacobian, through Cholesky factors: `M = A (JΣJᵀ) A` with
/// `A = (JJᵀ)⁻¹`, and `M* = (JΣ⁻¹Jᵀ)⁻¹`. `None` when `JJᵀ` or `JΣ⁻¹Jᵀ` is [numerically
/// singular](NUMERICALLY_SINGULAR): `1 / tr(g⁻¹)`, a lower bound on its smallest eigenvalue
/// within a factor `D`, at most `1e-12` times its trace.
///
/// For `D = 3` this is [`inverse_pullback`](super::inverse_pullback) and
/// [`submersion`](super::submersion), which the planar nodes compute in closed form; the tests
/// hold the two to each other.
///
/// # Example
///
/// ```
/// use covplan::kinematics::Covariance;
/// use covplan::kinematics::spatial::models;
/// use covplan::metric::covariant_tensors;
///
/// let ur5 = models::ur5();
/// let q = covplan::kinematics::Joints::from(models::UR5_HOME);
/// let sigma = Covariance::from_std_devs([0.01; 6])?;
/// let tensors = covariant_tensors(&ur5.jacobian(&q), &sigma).ok_or("singular")?;
/// // Six joints for six task coordinates: J is square and both tensors are J⁻ᵀΣJ⁻¹.
/// assert!((tensors.m - tensors.m_star).amax() < 1e-9 * tensors.m.amax());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn covariant_tensors<const N: usize, const D: usize>(
    jacobian: &SMatrix<f64, D, N>,
    sigma: &Covariance<N>,
) -> Option<Tensors<D>> {
    tensors_with_gram(jacobian, &(jacobian * jacobian.transpose()), sigma)
}

/// [`covariant_tensors`] with the Gram matrix `JJᵀ` already computed (the node table's
/// conditioning test computes it first).
pub(crate) fn tensors_with_gram<const N: usize, const D: usize>(
    jacobian: &SMatrix<f64, D, N>,
    gram: &SMatrix<f64, D, D>,
    sigma: &Covariance<N>,
) -> Option<Tensors<D>> {
    let transpose = jacobian.transpose();
    let (weighted, precision_weighted) = match sigma.variances() {
        Some(variances) => {
            let mut weighted = transpose;
            let mut precision = transpose;
            for k in 0..N {
                let mut row = weighted.row_mut(k);
                row *= variances[k];
                let mut row = precision.row_mut(k);
                row /= variances[k];
            }
            (weighted, precision)
        }
        None => (sigma.matrix() * transpose, sigma.inverse() * transpose),
    };
    let pushed = symmetrised(&(jacobian * weighted));
    let pulled = symmetrised(&(jacobian * precision_weighted));
    let a = safe_inverse(&symmetrised(gram))?;
    Some(Tensors {
        m: symmetrised(&(a * pushed * a)),
        m_star: safe_inverse(&pulled)?,
    })
}

/// The inverse of a symmetric positive semi-definite `g` that is safely invertible: `1 / tr(g⁻¹)`,
/// which bounds its smallest eigenvalue from below (`‖g⁻¹‖ ≤ tr(g⁻¹)`) within a factor `D`,
/// exceeds [`NUMERICALLY_SINGULAR`] times its trace. One Cholesky factor gives the inverse and
/// the test.
fn safe_inverse<const D: usize>(g: &SMatrix<f64, D, D>) -> Option<SMatrix<f64, D, D>> {
    let floor = NUMERICALLY_SINGULAR * g.trace();
    if floor.is_nan() || floor <= 0.0 {
        return None;
    }
    let inverse = symmetrised(&g.cholesky()?.inverse());
    (inverse.trace() * floor < 1.0).then_some(inverse)
}

fn symmetrised<const D: usize>(m: &SMatrix<f64, D, D>) -> SMatrix<f64, D, D> {
    (m + m.transpose()) * 0.5
}

/// `sqrt(dᵀ T d)`, the length of a task increment under a tensor; NaN stays NaN.
#[inline]
pub fn length_under<const D: usize>(tensor: &SMatrix<f64, D, D>, d: &SVector<f64, D>) -> f64 {
    clamped_sqrt((d.transpose() * tensor * d)[(0, 0)])
}

/// `‖d‖_W = sqrt(|position part|² + r²|rotation part|²)`: the task length with rotation scale
/// `r` (metres per radian). For `D = 3` the rotation part is the heading, for `D = 6` the last
/// three coordinates.
#[inline]
pub fn scaled_length<const D: usize>(d: &SVector<f64, D>, rotation_scale: f64) -> f64 {
    let translations = if D == 6 { 3 } else { D - 1 };
    let mut sum = 0.0;
    for (i, value) in d.iter().enumerate() {
        let weight = if i < translations {
            1.0
        } else {
            rotation_scale
        };
        sum += (weight * value).powi(2);
    }
    sum.sqrt()
}

/// The constant `c` of the certified bound `cost ≥ c·‖Δx‖_W` for any arm and Σ, valid for both
/// tensors, every cost rule and every configuration with a full-rank Jacobian:
/// `c = sqrt(λ_min(Σ) / F)` with `F ≥ ‖WJ‖_F²` the arm's
/// [`jacobian_frobenius_bound`](Kinematics::jacobian_frobenius_bound)
/// (`‖W Δx‖ ≤ σ_max(WJ)‖Δq‖ ≤ ‖WJ‖_F ‖Δq‖` and `ΔqᵀΣΔq ≥ λ_min‖Δq‖²`).
pub fn certified_constant<K, const N: usize, const D: usize>(
    arm: &K,
    sigma: &Covariance<N>,
    rotation_scale: f64,
) -> f64
where
    K: Kinematics<N, D>,
{
    (sigma.smallest_eigenvalue() / arm.jacobian_frobenius_bound(rotation_scale)).sqrt()
}
