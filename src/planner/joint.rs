//! Planning in joint space: A\*, Dijkstra or LRA\* on a [`JointLattice`] anchored at the start
//! configuration, to the goal pose's self-motion set.

use std::fmt;
use std::time::{Duration, Instant};

use super::{
    Algorithm, HeuristicKind, PlanError, PlannerSettings, report, run_search, sigma_length,
};
use crate::collision::Workspace;
use crate::kinematics::{
    Covariance, Joints, KinematicsError, PlanarArm, Pose, Unusable, wrap_joints,
};
use crate::lattice::JointLattice;
use crate::metric::{ArmStats, JointMetric, JointNode, JointQuery, SelfMotionDistance};
use crate::search::{GoalState, Stats, Zero};

/// A joint-space plan: the configurations the arm moves through in straight joint steps, from
/// the start to a configuration at the goal pose.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPlan<const N: usize> {
    /// The configurations, from the start to the goal, moved between in straight joint
    /// motions: lattice steps and the connection, or the shortcuts that replaced them. Not
    /// wrapped, so a joint that turns past ±π keeps counting.
    pub joints: Vec<Joints<N>>,
    /// The end effector's pose at each.
    pub poses: Vec<Pose>,
    /// The path's cost: its Σ-length, `Σ sqrt(ΔqᵀΣΔq)`.
    pub cost: f64,
    /// The cost of the lattice path the search found, before the [shortcuts](shortcut) (equal
    /// to `cost` without them).
    pub lattice_cost: f64,
    /// The search's statistics.
    pub stats: Stats,
    /// Collision tests during the search and the shortcuts, and the connections priced and
    /// least motions tried (counted as IK calls).
    pub arm_stats: ArmStats,
    /// Each motion found that was shorter than those before, the last being this plan: one for
    /// a single search, more for an [anytime](super::plan_joint_anytime) plan.
    pub improvements: Vec<Improvement>,
}

/// A motion an anytime plan found, shorter than the ones before it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Improvement {
    /// When it was found, from the start of planning (the search and its shortcuts).
    pub elapsed: Duration,
    /// Its Σ-length.
    pub cost: f64,
    /// The steps a turn of the lattice that found it; `None` for the straight motion to the
    /// nearest goal configuration.
    pub joint_steps: Option<u32>,
}

impl<const N: usize> JointPlan<N> {
    /// The Σ-length of the motion, recomputed from the configurations (the cost, to rounding).
    pub fn executed_sigma_length(&self, sigma: &Covariance<N>) -> f64 {
        sigma_length(sigma, &self.joints)
    }
}

/// The plan as a person reads it, as [`ArmPlan`](super::ArmPlan)'s display writes it.
impl<const N: usize> fmt::Display for JointPlan<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "cost {:.6} over {} joint steps",
            self.cost,
            self.joints.len().saturating_sub(1)
        )?;
        let path = self.poses.iter().zip(&self.joints);
        report::write_path(f, path.map(|(pose, q)| (*pose, q.as_slice())))?;
        report::write_work(f, &self.stats, &self.arm_stats)
    }
}

/// Plans `arm` from the configuration `start` to the pose `goal` in joint space, among
/// `workspace`'s obstacles, as `settings` say.
///
/// # Arguments
///
/// * `settings`: the lattice's resolution [`joint_steps`](PlannerSettings::joint_steps) `K` (a
///   step is `2π/K` in every joint), whether the path is then [shortened](shortcut), the
///   algorithm, A\*'s weight and the limits; the heuristic is [`SelfMotionDistance`] unless it
///   is `none` (Dijkstra uses none). The metric, cost rule and IK policy do not apply: joint
///   steps cost their exact Σ-length.
///
/// # Returns
///
/// The plan: its lattice path optimal for Dijkstra, A\* and LRA\* (unweighted), then
/// shortened if asked; its last configuration at the goal pose to rounding.
///
/// # Complexity
///
/// A search over up to `K^N` cells with `3ᴺ − 1` successors each: `N ≤ 4` at `K ≈ 64` is the
/// intended size.
///
/// # Errors
///
/// [`PlanError`]: a start that is not finite, outside the limits or in collision, a goal out
/// of reach, a lattice that cannot be built, or a search without a path (its statistics are in
/// the error).
pub fn plan_joint_space<const N: usize>(
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    workspace: &Workspace,
    start: Joints<N>,
    goal: &Pose,
    settings: &PlannerSettings,
) -> Result<JointPlan<N>, PlanError> {
    plan_joint_counted(arm, sigma, workspace, start, goal, settings).map_err(|(error, _)| error)
}

/// [`plan_joint_space`], with the collision tests done during the search beside an error (zero
/// when the search did not start), so that a search without a path still reports them.
pub(crate) fn plan_joint_counted<const N: usize>(
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    workspace: &Workspace,
    start: Joints<N>,
    goal: &Pose,
    settings: &PlannerSettings,
) -> Result<JointPlan<N>, (PlanError, ArmStats)> {
    if settings.anytime {
        return super::anytime::plan_joint_anytime_counted(
            arm, sigma, workspace, start, goal, settings,
        );
    }
    let clock = Instant::now();
    let unsearched = |error: PlanError| (error, ArmStats::default());
    settings.check(N).map_err(|e| unsearched(e.into()))?;
    check_start(arm, workspace, &start).map_err(unsearched)?;
    let lattice = JointLattice::new(settings.joint_steps, start, arm.limits())
        .map_err(|e| unsearched(e.into()))?;
    let query = JointQuery::new(&lattice, arm, sigma, *goal).map_err(|e| unsearched(e.into()))?;
    let mut metric = JointMetric::new(query, workspace);
    let start_cell = JointNode::Cell(lattice.anchor());
    let path = match (settings.algorithm, settings.heuristic) {
        (Algorithm::Dijkstra, _) | (_, HeuristicKind::Zero) => run_search(
            &query,
            &mut metric,
            Zero,
            settings,
            &start_cell,
            GoalState(JointNode::Goal),
        ),
        _ => {
            let heuristic = SelfMotionDistance::new(query);
            run_search(
                &query,
                &mut metric,
                heuristic,
                settings,
                &start_cell,
                GoalState(JointNode::Goal),
            )
        }
    }
    .map(|(path, _)| path)
    .map_err(|error| (error.into(), metric.arm_stats()))?;
    let mut joints: Vec<Joints<N>> = Vec::with_capacity(path.states.len());
    for pair in path.states.windows(2) {
        let JointNode::Cell(cell) = pair[0] else {
            break;
        };
        let here = lattice.joints(cell);
        let previous = joints.last().copied();
        joints.push(previous.map_or(start, |before| before + wrap_joints(&(here - before))));
        // The search reached the goal by this cell's connection, which is a function of the cell.
        if let (JointNode::Goal, Some(end)) = (pair[1], query.connection(cell)) {
            let before = joints[joints.len() - 1];
            joints.push(before + (end - here));
        }
    }
    let mut arm_stats = metric.arm_stats();
    if settings.shortcut {
        joints = shortcut(arm, sigma, workspace, goal, &joints, &mut arm_stats);
    }
    let cost = sigma_length(sigma, &joints);
    Ok(JointPlan {
        poses: joints.iter().map(|q| arm.pose(q)).collect(),
        cost,
        joints,
        lattice_cost: path.cost,
        stats: path.stats,
        arm_stats,
        improvements: vec![Improvement {
            elapsed: clock.elapsed(),
            cost,
            joint_steps: Some(settings.joint_steps),
        }],
    })
}

/// Refuses a start that is not finite, outside the limits or in collision.
pub(super) fn check_start<const N: usize>(
    arm: &PlanarArm<N>,
    workspace: &Workspace,
    start: &Joints<N>,
) -> Result<(), PlanError> {
    if let Some((joint, &value)) = start.iter().enumerate().find(|(_, q)| !q.is_finite()) {
        return Err(KinematicsError::NonFiniteJoints { joint, value }.into());
    }
    arm.check_limits(start).map_err(|reason| PlanError::Start {
        pose: arm.pose(start),
        reason,
    })?;
    if let Some(contact) = workspace.collision(arm, start) {
        return Err(PlanError::Start {
            pose: arm.pose(start),
            reason: Unusable::Collision { contact },
        });
    }
    Ok(())
}

/// Whether the straight joint motion `from → to` is free of collision (`to` itself tested
/// only if `test_end`) and short enough that the motion checked is the one the arm makes, each
/// joint turning the shorter way round. Collision tests are counted in `stats`.
pub(super) fn straight_motion_is_free<const N: usize>(
    arm: &PlanarArm<N>,
    workspace: &Workspace,
    from: &Joints<N>,
    to: &Joints<N>,
    test_end: bool,
    stats: &mut ArmStats,
) -> bool {
    if (to - from).iter().any(|d| d.abs() > LONGEST_SHORTCUT) {
        return false;
    }
    if !workspace.can_collide() {
        return true;
    }
    if test_end {
        stats.collision_checks += 1;
        if workspace.collision(arm, to).is_some() {
            return false;
        }
    }
    let (contact, checked) = workspace.motion_collision(arm, from, to);
    stats.collision_checks += u64::from(checked);
    contact.is_none()
}

/// Largest joint motion a shortcut may make, radians: below a half turn, so that the straight
/// motion is the one the collision test checks (it takes each joint the shorter way round).
const LONGEST_SHORTCUT: f64 = 0.999 * std::f64::consts::PI;

/// Shortens a path of joint configurations that ends at the `goal` pose, never lengthening it
/// and never making it collide:
///
/// 1. **Shortcuts**: from each kept configuration, the straight motion to the farthest later one
///    that is free of collision replaces the configurations between.
/// 2. **A better end**: from each kept configuration, the straight motion to the nearest
///    configuration of the goal's self-motion set ([`PlanarArm::least_motion`], obstacles
///    ignored), if it is free of collision and makes the whole path shorter.
///
/// A lattice path turns only by multiples of 45° in each pair of joints, so it is longer than
/// the straight motions it follows by a few per cent; this removes most of that, as a path
/// simplifier does after a sampling planner. Collision tests are counted in `stats`.
pub fn shortcut<const N: usize>(
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    workspace: &Workspace,
    goal: &Pose,
    joints: &[Joints<N>],
    stats: &mut ArmStats,
) -> Vec<Joints<N>> {
    let Some(&first) = joints.first() else {
        return Vec::new();
    };
    let mut kept = vec![first];
    let mut at = 0;
    while at + 1 < joints.len() {
        let next = (at + 2..joints.len())
            .rev()
            .find(|&later| {
                straight_motion_is_free(arm, workspace, &joints[at], &joints[later], false, stats)
            })
            .unwrap_or(at + 1);
        kept.push(joints[next]);
        at = next;
    }
    // The cost to each kept configuration, and the best end reachable from one of them.
    let mut prefix = 0.0;
    let mut best: Option<(f64, usize, Joints<N>)> = None;
    let total = sigma_length(sigma, &kept);
    for (index, q) in kept.iter().enumerate() {
        if index > 0 {
            prefix += sigma.norm(&(q - kept[index - 1]));
        }
        if prefix >= best.map_or(total, |(cost, ..)| cost) {
            break;
        }
        stats.ik_calls += 1;
        // Any good end will do here: the certificate is not needed.
        if let Ok(least) = arm.least_motion_within(sigma, q, goal, f64::INFINITY)
            && prefix + least.length < best.map_or(total, |(cost, ..)| cost) - 1e-12
            && straight_motion_is_free(arm, workspace, q, &least.end, true, stats)
        {
            best = Some((prefix + least.length, index, least.end));
        }
    }
    if let Some((_, index, end)) = best {
        kept.truncate(index + 1);
        kept.push(end);
    }
    kept
}
