//! Anytime planning in joint space: the straight motion to the nearest goal configuration if it
//! is free, then joint lattices from coarse to fine, each motion kept while it is the shortest.

use std::time::{Duration, Instant};

use super::joint::{Improvement, check_start, plan_joint_counted, straight_motion_is_free};
use super::{JointPlan, PlanError, PlannerSettings};
use crate::collision::Workspace;
use crate::kinematics::{Covariance, Joints, PlanarArm, Pose};
use crate::metric::ArmStats;
use crate::search::{SearchError, Stats};

/// The coarsest lattice tried: 8 steps a turn (45°).
const COARSEST: u32 = 8;

/// Plans `arm` from `start` to the pose `goal` in joint space, keeping the shortest motion
/// found so far, until the settings' time limit or the finest lattice.
///
/// 1. The straight motion to the nearest goal configuration with no obstacles
///    ([`PlanarArm::least_motion`], without its certificate). If it is free of collision it is
///    the least motion found without obstacles, which no lattice improves on, and planning
///    ends.
/// 2. Otherwise [`plan_joint_space`](super::plan_joint_space) on lattices of 8, 16, 32, …
///    steps a turn, doubling up to [`joint_steps`](PlannerSettings::joint_steps), each search
///    given the time that is left. A lattice too coarse to pass the obstacles finds no path and
///    the next is tried.
///
/// # Arguments
///
/// As [`plan_joint_space`](super::plan_joint_space); `settings.anytime` need not be set.
/// `settings.limits.time_limit` bounds the whole plan (without one, every lattice is tried);
/// `max_expansions` bounds each lattice's search.
///
/// # Returns
///
/// The shortest motion found, with the [improvements](JointPlan::improvements) that led to it
/// (the first is the first motion found, and when) and the work of all the searches together.
/// Its `lattice_cost` is that of the lattice path it came from (its own cost for the straight
/// motion). Without a time limit the result is never longer than
/// [`plan_joint_space`](super::plan_joint_space)'s at `joint_steps`, which is among those tried.
///
/// # Errors
///
/// As [`plan_joint_space`](super::plan_joint_space), if no motion was found: an error of a
/// lattice (an expansion limit, a lattice too large) is returned as it comes, and once a motion
/// is found it ends planning instead. Without a motion, [`SearchError::NoPath`] if the finest
/// lattice has none, else [`SearchError::TimeLimit`], with the work of all the searches.
///
/// # Example
///
/// ```
/// use covplan::collision::Workspace;
/// use covplan::kinematics::{Covariance, Joints, PlanarArm, Pose};
/// use covplan::planner::{PlannerSettings, Space, plan_joint_anytime};
///
/// let arm = PlanarArm::new([1.0, 0.8, 0.6])?;
/// let sigma = Covariance::diagonal([1.0, 0.5, 0.25]).unwrap();
/// let settings = PlannerSettings { space: Space::Joint, ..PlannerSettings::default() };
/// let start = Joints::from([0.3, 0.4, 0.2]);
/// let plan = plan_joint_anytime(
///     &arm, &sigma, &Workspace::empty(), start, &Pose::new(-1.2, 1.0, 2.0), &settings,
/// )?;
/// // Without obstacles the straight motion to the nearest goal configuration is the answer.
/// assert_eq!(plan.improvements.len(), 1);
/// assert_eq!(plan.improvements[0].joint_steps, None);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn plan_joint_anytime<const N: usize>(
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    workspace: &Workspace,
    start: Joints<N>,
    goal: &Pose,
    settings: &PlannerSettings,
) -> Result<JointPlan<N>, PlanError> {
    plan_joint_anytime_counted(arm, sigma, workspace, start, goal, settings)
        .map_err(|(error, _)| error)
}

/// [`plan_joint_anytime`], with the collision tests done beside an error.
pub(super) fn plan_joint_anytime_counted<const N: usize>(
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    workspace: &Workspace,
    start: Joints<N>,
    goal: &Pose,
    settings: &PlannerSettings,
) -> Result<JointPlan<N>, (PlanError, ArmStats)> {
    let clock = Instant::now();
    let unsearched = |error: PlanError| (error, ArmStats::default());
    settings.check(N).map_err(|e| unsearched(e.into()))?;
    check_start(arm, workspace, &start).map_err(unsearched)?;
    let mut arm_stats = ArmStats::default();
    let mut stats = Stats::default();
    arm_stats.ik_calls += 1;
    // A goal out of reach within the limits is left to the lattice search to report.
    if let Ok(least) = arm.least_motion_within(sigma, &start, goal, f64::INFINITY)
        && straight_motion_is_free(arm, workspace, &start, &least.end, true, &mut arm_stats)
    {
        let joints = vec![start, least.end];
        let elapsed = clock.elapsed();
        return Ok(JointPlan {
            poses: joints.iter().map(|q| arm.pose(q)).collect(),
            joints,
            cost: least.length,
            lattice_cost: least.length,
            stats: Stats { elapsed, ..stats },
            arm_stats,
            improvements: vec![Improvement {
                elapsed,
                cost: least.length,
                joint_steps: None,
            }],
        });
    }
    let mut best: Option<JointPlan<N>> = None;
    let mut improvements = Vec::new();
    // Whether the finest lattice found no path: only then is "no path" the answer.
    let mut finest_has_no_path = false;
    let mut steps = COARSEST.min(settings.joint_steps);
    loop {
        let left = match settings.limits.time_limit {
            Some(limit) => match limit.checked_sub(clock.elapsed()) {
                Some(left) if left > Duration::ZERO => Some(left),
                _ => break,
            },
            None => None,
        };
        let mut one = *settings;
        one.anytime = false;
        one.joint_steps = steps;
        one.limits.time_limit = left;
        match plan_joint_counted(arm, sigma, workspace, start, goal, &one) {
            Ok(plan) => {
                stats = stats.plus(&plan.stats);
                arm_stats = arm_stats.plus(&plan.arm_stats);
                if best.as_ref().is_none_or(|b| plan.cost < b.cost) {
                    improvements.push(Improvement {
                        elapsed: clock.elapsed(),
                        cost: plan.cost,
                        joint_steps: Some(steps),
                    });
                    best = Some(plan);
                }
            }
            // Too coarse to pass the obstacles, or out of time: what was found stands.
            Err((PlanError::JointSearch(error), work))
                if matches!(
                    error,
                    SearchError::NoPath { .. } | SearchError::TimeLimit { .. }
                ) =>
            {
                if let Some(searched) = error.stats() {
                    stats = stats.plus(searched);
                }
                arm_stats = arm_stats.plus(&work);
                if matches!(error, SearchError::TimeLimit { .. }) {
                    break;
                }
                finest_has_no_path = steps == settings.joint_steps;
            }
            // Another limit, or a lattice too large: the motions found stand.
            Err(error) if best.is_none() => return Err(error),
            Err(_) => break,
        }
        if steps == settings.joint_steps {
            break;
        }
        steps = steps.saturating_mul(2).min(settings.joint_steps);
    }
    stats.elapsed = clock.elapsed();
    if let Some(plan) = best {
        return Ok(JointPlan {
            stats,
            arm_stats,
            improvements,
            ..plan
        });
    }
    let error = match settings.limits.time_limit {
        Some(limit) if !finest_has_no_path => SearchError::TimeLimit { limit, stats },
        _ => SearchError::NoPath { stats },
    };
    Err((PlanError::JointSearch(error), arm_stats))
}
