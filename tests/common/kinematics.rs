//! Random inputs and comparisons shared by the kinematics and metric-tensor tests.

use std::f64::consts::PI;

use covplan::kinematics::{Covariance, Joints, PlanarArm, Pose};
use nalgebra::{Matrix3, SMatrix};

/// Agreement asked of the golden vectors, of tensor identities and of inverse kinematics.
pub(crate) const TOL: f64 = 1e-9;

/// Random configurations (or poses) per property.
pub(crate) const SAMPLES: usize = 200;

/// A seeded `SplitMix64` generator: reproducible random inputs without a dependency.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[low, high)`.
    pub(crate) fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1_u64 << 53) as f64;
        low + (high - low) * unit
    }

    pub(crate) fn joints<const N: usize>(&mut self, low: f64, high: f64) -> Joints<N> {
        Joints::from_fn(|_, _| self.uniform(low, high))
    }

    /// An arm with links between 0.3 and 1.5 long.
    pub(crate) fn arm<const N: usize>(&mut self) -> PlanarArm<N> {
        PlanarArm::new(std::array::from_fn(|_| self.uniform(0.3, 1.5))).expect("positive lengths")
    }

    /// A random correlated covariance `A Aᵀ + 0.1 I`: symmetric and positive definite.
    pub(crate) fn covariance<const N: usize>(&mut self) -> Covariance<N> {
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| self.uniform(-1.0, 1.0));
        Covariance::new(a * a.transpose() + SMatrix::<f64, N, N>::identity() * 0.1)
            .expect("A Aᵀ + 0.1 I is positive definite")
    }

    /// A task-space increment `(Δx, Δy, Δφ)`.
    pub(crate) fn increment(&mut self) -> [f64; 3] {
        std::array::from_fn(|_| self.uniform(-1.0, 1.0))
    }

    /// A pose in the square of side `2·half_side` around the base, any heading.
    pub(crate) fn pose(&mut self, half_side: f64) -> Pose {
        Pose::new(
            self.uniform(-half_side, half_side),
            self.uniform(-half_side, half_side),
            self.uniform(-PI, PI),
        )
    }
}

/// `|actual − expected| ≤ tol · max(1, |expected|)`: absolute near zero, relative when large.
pub(crate) fn near(actual: f64, expected: f64, tol: f64) -> bool {
    (actual - expected).abs() <= tol * expected.abs().max(1.0)
}

pub(crate) fn assert_near(actual: f64, expected: f64, tol: f64, what: &str) {
    assert!(
        near(actual, expected, tol),
        "{what}: got {actual:e}, expected {expected:e} (difference {:e})",
        actual - expected
    );
}

/// Entry-wise agreement, relative to the largest entry of `expected` (a tensor near a singularity
/// has entries of very different sizes; the small ones carry the big ones' rounding).
pub(crate) fn assert_matrices_near<const R: usize, const C: usize>(
    actual: &SMatrix<f64, R, C>,
    expected: &SMatrix<f64, R, C>,
    tol: f64,
    what: &str,
) {
    let scale = expected.amax().max(1.0);
    let difference = (actual - expected).amax();
    assert!(
        difference <= tol * scale,
        "{what}: largest difference {difference:e} (scale {scale:e})\ngot {actual}expected {expected}"
    );
}

/// Whether `angle` lies in (−π, π], the range of wrapped angles.
pub(crate) fn is_wrapped(angle: f64) -> bool {
    angle > -PI && angle <= PI
}

/// `blockdiag(R(φ)ᵀ, 1)`: takes a world-frame increment `(Δx, Δy, Δφ)` to the end effector's axes.
pub(crate) fn world_to_body(phi: f64) -> Matrix3<f64> {
    let (sin, cos) = phi.sin_cos();
    Matrix3::new(cos, sin, 0.0, -sin, cos, 0.0, 0.0, 0.0, 1.0)
}
