//! [`ArmPlanner`]: plan an arm between two poses with sensible defaults, in one chain of calls.

use std::fmt;

use super::{
    ArmPlan, JointPlan, PlanError, PlanReport, PlannerSettings, plan_counted, plan_joint_counted,
};
use crate::collision::Workspace;
use crate::kinematics::{Covariance, IkSettings, JointLimits, Joints, PlanarArm, Pose, shown};
use crate::lattice::Se2Lattice;
use crate::metric::{ArmNodes, ArmStats, Endpoint, QueryError};
use crate::search::BoundedSolution;

/// Plans a planar arm from a start pose to a goal pose under joint noise Σ: the arm, the lattice,
/// the obstacles and the search, each with a default that can be changed by one call.
///
/// | setting | default | change with |
/// | --- | --- | --- |
/// | lattice resolution | the arm's reach / 40 | [`resolution`](Self::resolution) |
/// | headings | 4 (90° apart, the paper's) | [`headings`](Self::headings) |
/// | bounds | the square `[-reach, reach]²` | [`bounds`](Self::bounds) |
/// | start configuration | canonical IK of the start pose nearest a posture with every joint but the base bent by `π / N`; nodes then stay closest to it | [`posture`](Self::posture) |
/// | joint limits, obstacles | none | [`limits`](Self::limits), [`obstacles`](Self::obstacles) |
/// | search | A\*, covariant metric `M`, trapezoid rule, canonical IK, certified-bound heuristic | [`settings`](Self::settings) |
///
/// The lattice is anchored at the start, so the start is a lattice point (its heading must be a
/// multiple of `360° / headings`). A goal that is not a lattice point is planned to the nearest
/// one, and the plan says so in [`ArmPlan::snapped_goal`]; a lattice too coarse to tell the
/// start from the goal is refused.
///
/// # Example
///
/// ```
/// use std::f64::consts::FRAC_PI_2;
///
/// use covplan::kinematics::Pose;
/// use covplan::planner::{ArmPlanner, PlanError};
///
/// fn main() -> Result<(), PlanError> {
///     let plan = ArmPlanner::new([1.0, 0.8, 0.6], [0.04, 0.01, 0.0025])?
///         .resolution(0.1)
///         .plan(Pose::new(1.2, 1.0, FRAC_PI_2), Pose::new(-1.2, 1.0, FRAC_PI_2))?;
///     assert_eq!(plan.poses.len(), plan.joints.len());
///     assert!(plan.cost > 0.0 && plan.snapped_goal.is_none());
///     Ok(())
/// }
/// ```
#[derive(Clone, Debug)]
pub struct ArmPlanner<const N: usize> {
    arm: PlanarArm<N>,
    sigma: Covariance<N>,
    resolution: f64,
    headings: u32,
    bounds: Option<([f64; 2], [f64; 2])>,
    posture: Joints<N>,
    workspace: Workspace,
    settings: PlannerSettings,
    ik: IkSettings,
    record_edges: bool,
}

impl<const N: usize> ArmPlanner<N> {
    /// The planner of an arm with `links` (metres, from the base) and independent joint noise of
    /// `variances` (rad², from the base), with every other setting at its default.
    ///
    /// # Errors
    ///
    /// [`PlanError::Kinematics`] for a link length that is not finite and positive, or an arm of
    /// fewer than 3 links (which cannot choose its heading); [`PlanError::Covariance`] for a
    /// variance that is not finite and positive.
    pub fn new(links: [f64; N], variances: [f64; N]) -> Result<Self, PlanError> {
        Self::with_covariance(PlanarArm::new(links)?, Covariance::diagonal(variances)?)
    }

    /// The planner of `arm` under the joint covariance `sigma` (correlated noise, joint limits
    /// already set on the arm).
    ///
    /// # Errors
    ///
    /// [`PlanError::Kinematics`] for an arm of fewer than 3 links.
    pub fn with_covariance(arm: PlanarArm<N>, sigma: Covariance<N>) -> Result<Self, PlanError> {
        if N < 3 {
            return Err(crate::kinematics::KinematicsError::TooFewLinksToPlan { links: N }.into());
        }
        let reach: f64 = arm.links().iter().sum();
        let bend = std::f64::consts::PI / N as f64;
        Ok(Self {
            arm,
            sigma,
            resolution: reach / 40.0,
            headings: 4,
            bounds: None,
            posture: Joints::from_fn(|i, _| if i == 0 { 0.0 } else { bend }),
            workspace: Workspace::empty(),
            settings: PlannerSettings::default(),
            ik: IkSettings::default(),
            record_edges: false,
        })
    }

    /// Metres between neighbouring lattice positions.
    #[must_use]
    pub fn resolution(mut self, metres: f64) -> Self {
        self.resolution = metres;
        self
    }

    /// The number of lattice headings, `360° / headings` apart.
    #[must_use]
    pub fn headings(mut self, headings: u32) -> Self {
        self.headings = headings;
        self
    }

    /// The box `x × y` (metres) the lattice covers.
    #[must_use]
    pub fn bounds(mut self, x: [f64; 2], y: [f64; 2]) -> Self {
        self.bounds = Some((x, y));
        self
    }

    /// The posture (radians) that the start configuration is solved nearest to (canonical IK of
    /// the start pose); under canonical IK every node then stays closest to that configuration.
    #[must_use]
    pub fn posture(mut self, q: [f64; N]) -> Self {
        self.posture = Joints::from(q);
        self
    }

    /// Joint limits, radians from the base.
    #[must_use]
    pub fn limits(mut self, limits: JointLimits<N>) -> Self {
        self.arm = self.arm.with_limits(limits);
        self
    }

    /// Obstacles, and how links are checked against them.
    #[must_use]
    pub fn obstacles(mut self, workspace: Workspace) -> Self {
        self.workspace = workspace;
        self
    }

    /// The search: algorithm, edge cost, IK policy, heuristic, limits.
    #[must_use]
    pub fn settings(mut self, settings: PlannerSettings) -> Self {
        self.settings = settings;
        self
    }

    /// The inverse-kinematics tolerances and conditioning threshold.
    #[must_use]
    pub fn ik_settings(mut self, settings: IkSettings) -> Self {
        self.ik = settings;
        self
    }

    /// Keeps every edge cost the search computes, in [`PreparedQuery::nodes`] (see
    /// [`ArmNodes::recording_edges`]).
    #[must_use]
    pub fn recording_edges(mut self, record: bool) -> Self {
        self.record_edges = record;
        self
    }

    /// Plans from `start` to `goal`.
    ///
    /// # Errors
    ///
    /// [`PlanError`]: a lattice that cannot be built or is too coarse for the query, a start
    /// without a usable configuration, an unusable goal, settings that do not fit together, or a
    /// search that ends without a path (its statistics are in the error).
    pub fn plan(&self, start: Pose, goal: Pose) -> Result<ArmPlan<N>, PlanError> {
        self.prepare(start, goal)?.plan()
    }

    /// Plans from `start` to `goal` and reports the outcome whatever the arm's size: a search
    /// that ends without a path is a report with its [`Status`](super::Status) and statistics.
    ///
    /// # Errors
    ///
    /// As [`plan`](Self::plan), except a search that finds no path or meets a limit.
    pub fn plan_report(&self, start: Pose, goal: Pose) -> Result<PlanReport, PlanError> {
        self.prepare(start, goal)?.plan_report()
    }

    /// Everything [`plan`](Self::plan) builds before it searches: the lattice anchored at
    /// `start`, the start configuration, the node table and the goal planned to, to search with
    /// [`PreparedQuery::plan`] (or any search of your own on [`PreparedQuery::nodes`]).
    ///
    /// # Errors
    ///
    /// As [`plan`](Self::plan), except the search's.
    pub fn prepare(&self, start: Pose, goal: Pose) -> Result<PreparedQuery<N>, PlanError> {
        self.settings.check(N)?;
        let start_q = self
            .arm
            .solve_canonical(&start, &self.posture, &self.sigma, &self.ik)
            .map_err(|reason| PlanError::Start {
                pose: start,
                reason,
            })?;
        let reach: f64 = self.arm.links().iter().sum();
        let (x, y) = self.bounds.unwrap_or(([-reach, reach], [-reach, reach]));
        let lattice =
            Se2Lattice::covering(self.resolution, self.headings, [start.x, start.y], x, y)?;
        let planned_goal = lattice.pose(lattice.nearest(&goal)?);
        if lattice.nearest(&start)? == lattice.cell_at(&planned_goal)? && start != goal {
            return Err(PlanError::LatticeTooCoarse {
                resolution: self.resolution,
                headings: self.headings,
                start,
                goal,
            });
        }
        let policy = self.settings.ik.policy(start_q);
        let mut nodes = ArmNodes::new(self.arm, self.sigma, lattice, policy, self.ik)?
            .with_workspace(self.workspace.clone());
        if self.record_edges {
            nodes = nodes.recording_edges();
        }
        Ok(PreparedQuery {
            nodes,
            settings: self.settings,
            start_joints: start_q,
            start,
            goal,
            planned_goal,
        })
    }
}

/// A query ready to search: its node table, and the goal as given and as planned to.
#[derive(Debug)]
pub struct PreparedQuery<const N: usize> {
    /// The node table on the lattice anchored at the start, built for `settings.ik`.
    pub nodes: ArmNodes<N>,
    /// The settings the query is planned with.
    pub settings: PlannerSettings,
    /// The start configuration: canonical inverse kinematics from the reference posture.
    pub start_joints: Joints<N>,
    /// The start pose, a lattice point.
    pub start: Pose,
    /// The goal as given.
    pub goal: Pose,
    /// The lattice point nearest the goal, which the search plans to.
    pub planned_goal: Pose,
}

impl<const N: usize> PreparedQuery<N> {
    /// The goal given and the one planned to, when they differ.
    pub fn snapped_goal(&self) -> Option<SnappedGoal> {
        SnappedGoal::of(&self.goal, &self.planned_goal)
    }

    /// Plans the query.
    ///
    /// # Errors
    ///
    /// As [`plan_with`](super::plan_with); a snapped goal that is unusable is [`PlanError::Goal`], with the goal
    /// as given and as planned to.
    pub fn plan(&self) -> Result<ArmPlan<N>, PlanError> {
        self.plan_counted()
            .map(|(plan, _)| plan)
            .map_err(|(error, _)| error)
    }

    /// Plans the query in joint space ([`plan_joint_space`](super::plan_joint_space)), from the start configuration to
    /// the goal as given (a joint-space plan reaches it exactly: no lattice point to snap to),
    /// among the table's obstacles.
    ///
    /// # Errors
    ///
    /// As [`plan_joint_space`](super::plan_joint_space).
    pub fn plan_joint_space(&self) -> Result<JointPlan<N>, PlanError> {
        self.plan_joint_counted().map_err(|(error, _)| error)
    }

    /// [`plan_joint_space`](Self::plan_joint_space), with the collision tests done during the
    /// search beside an error.
    pub(super) fn plan_joint_counted(&self) -> Result<JointPlan<N>, (PlanError, ArmStats)> {
        let empty = Workspace::empty();
        plan_joint_counted(
            self.nodes.arm(),
            self.nodes.sigma(),
            self.nodes.workspace().unwrap_or(&empty),
            self.start_joints,
            &self.goal,
            &self.settings,
        )
    }

    /// [`plan`](Self::plan), with every solution found and its bound, and the table's work
    /// during the search beside an error.
    #[allow(
        clippy::type_complexity,
        reason = "the plan and its solutions, or why not"
    )]
    pub(super) fn plan_counted(
        &self,
    ) -> Result<(ArmPlan<N>, Vec<BoundedSolution>), (PlanError, ArmStats)> {
        let snapped_goal = self.snapped_goal();
        match plan_counted(&self.nodes, &self.settings, &self.start, &self.planned_goal) {
            Ok((mut plan, solutions)) => {
                plan.snapped_goal = snapped_goal;
                Ok((plan, solutions))
            }
            Err((
                PlanError::Query(QueryError::Unusable {
                    endpoint: Endpoint::Goal,
                    pose,
                    reason,
                }),
                work,
            )) if snapped_goal.is_some() => Err((
                PlanError::Goal {
                    given: self.goal,
                    planned: pose,
                    reason,
                },
                work,
            )),
            Err(error) => Err(error),
        }
    }
}

/// A goal that is not a lattice point, and the lattice point planned to instead.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SnappedGoal {
    /// The goal given: `[x, y, phi_degrees]`.
    pub given: [f64; 3],
    /// The lattice point planned to: `[x, y, phi_degrees]`.
    pub planned: [f64; 3],
    /// The distance between their positions, metres.
    pub distance: f64,
    /// The heading turned from the given to the planned one, degrees.
    pub turn_degrees: f64,
}

impl SnappedGoal {
    /// `None` when `planned` is `given` up to rounding (1e-9 m, 1e-9 rad).
    pub fn of(given: &Pose, planned: &Pose) -> Option<Self> {
        let [dx, dy, dphi] = given.difference(planned);
        let distance = dx.hypot(dy);
        (distance > 1e-9 || dphi.abs() > 1e-9).then(|| Self {
            given: [given.x, given.y, given.phi.to_degrees()],
            planned: [planned.x, planned.y, planned.phi.to_degrees()],
            distance,
            turn_degrees: dphi.to_degrees(),
        })
    }
}

impl fmt::Display for SnappedGoal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [gx, gy, gphi] = self.given;
        let [px, py, pphi] = self.planned;
        write!(
            f,
            "the goal ({}, {}, {}°) is not a lattice point: planned to the nearest, \
             ({px:.4}, {py:.4}, {pphi:.2}°), {:.4} m and {:.2}° away",
            shown(gx),
            shown(gy),
            shown(gphi),
            self.distance,
            self.turn_degrees
        )
    }
}
