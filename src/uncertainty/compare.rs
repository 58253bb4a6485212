//! Two paths for one query under the same noise: ratios with bootstrap confidence intervals.

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use super::{NoiseModel, PoseStatistics, Simulation, UncertaintyError, simulate};
use crate::kinematics::{Covariance, Joints, PlanarArm};

/// A ratio and its 95 % bootstrap confidence interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ratio {
    /// The ratio of the two full samples.
    pub value: f64,
    /// The 2.5th percentile of the bootstrap ratios.
    pub low: f64,
    /// The 97.5th percentile.
    pub high: f64,
}

impl Ratio {
    /// Whether the interval contains `x`.
    pub fn contains(&self, x: f64) -> bool {
        self.low <= x && x <= self.high
    }
}

/// Path `a` against path `b` under one noise model: `a / b` ratios of the final pose's
/// dispersion.
#[derive(Clone, Debug, PartialEq)]
pub struct PathComparison {
    /// The noise model.
    pub model: NoiseModel,
    /// The two simulations.
    pub a: Simulation,
    /// See `a`.
    pub b: Simulation,
    /// Ratio of the position traces.
    pub position_trace: Ratio,
    /// Ratio of the heading variances.
    pub heading_variance: Ratio,
    /// What each path's final configuration alone contributes, to read the ratios with when
    /// the two paths end differently: the first-order pose covariance `J_f Σ J_fᵀ` there.
    pub final_spread: [FinalSpread; 2],
}

/// The first-order pose covariance `C = J Σ Jᵀ` of a configuration, in its two blocks of
/// different units: `C` adds m² to rad² in its trace, so they are kept apart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FinalSpread {
    /// `C₀₀ + C₁₁`, the trace of the position block, m².
    pub position_trace: f64,
    /// `C₂₂`, the heading variance, rad².
    pub heading_variance: f64,
}

/// Simulates `path_a` and `path_b` with `trials` trials each under `model` and compares them.
///
/// Both use the same seed, so trial `t` of each draws from the same stream: for the ticked
/// models (G and A) with equal tick counts these are common random numbers, and the bootstrap
/// then resamples the trials in pairs. Confidence intervals are 95 % percentile intervals of
/// `resamples` bootstrap ratios (seeded from `seed` too).
///
/// # Errors
///
/// As [`simulate`], and [`UncertaintyError::NoResamples`] for `resamples == 0`.
#[expect(
    clippy::too_many_arguments,
    reason = "two paths, the arm, the noise and the sampling"
)]
pub fn compare_paths<const N: usize>(
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    path_a: &[Joints<N>],
    path_b: &[Joints<N>],
    model: NoiseModel,
    trials: usize,
    resamples: usize,
    seed: u64,
) -> Result<PathComparison, UncertaintyError> {
    if resamples == 0 {
        return Err(UncertaintyError::NoResamples);
    }
    let first = simulate(arm, sigma, path_a, model, trials, seed)?;
    let second = simulate(arm, sigma, path_b, model, trials, seed)?;
    let mut rng = StdRng::seed_from_u64(seed ^ 0xB007_57AB);
    let mut traces = Vec::with_capacity(resamples);
    let mut headings = Vec::with_capacity(resamples);
    let (mut x, mut y) = (Vec::with_capacity(trials), Vec::with_capacity(trials));
    for _ in 0..resamples {
        x.clear();
        y.clear();
        for _ in 0..trials {
            let i = rng.random_range(0..trials);
            x.push(first.errors[i]);
            y.push(second.errors[i]);
        }
        let (p, q) = (
            PoseStatistics::of_samples(&x),
            PoseStatistics::of_samples(&y),
        );
        traces.push(p.position_trace() / q.position_trace());
        headings.push(p.heading_variance() / q.heading_variance());
    }
    let ratio = |mut samples: Vec<f64>, value: f64| {
        samples.sort_by(f64::total_cmp);
        let at = |quantile: f64| samples[((samples.len() - 1) as f64 * quantile).round() as usize];
        Ratio {
            value,
            low: at(0.025),
            high: at(0.975),
        }
    };
    let final_spread = |path: &[Joints<N>]| {
        let jacobian = arm.jacobian(&path[path.len() - 1]);
        let c = jacobian * sigma.matrix() * jacobian.transpose();
        FinalSpread {
            position_trace: c[(0, 0)] + c[(1, 1)],
            heading_variance: c[(2, 2)],
        }
    };
    Ok(PathComparison {
        model,
        position_trace: ratio(
            traces,
            first.simulated.position_trace() / second.simulated.position_trace(),
        ),
        heading_variance: ratio(
            headings,
            first.simulated.heading_variance() / second.simulated.heading_variance(),
        ),
        final_spread: [final_spread(path_a), final_spread(path_b)],
        a: first,
        b: second,
    })
}
