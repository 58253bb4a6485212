//! A plan as people and programs read it: [`PlanReport`], the one result that the `plan`
//! command prints, scenario files return and JSON carries. `Display` writes headings and joint
//! angles in degrees; JSON keeps the computed radians (`phi`, `q`) and gives a snapped goal in
//! degrees, as scenario files write it.

use std::fmt;

use super::{PlanError, PreparedQuery, SnappedGoal, Space};
use crate::kinematics::{Joints, Pose};
use crate::lattice::Se2Cell;
use crate::metric::{ArmNodes, ArmStats};
use crate::search::{BoundedSolution, SearchError, Stats};

/// How a planning attempt ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize),
    serde(rename_all = "snake_case")
)]
#[non_exhaustive]
pub enum Status {
    /// A path was found.
    Solved,
    /// No path exists on the lattice.
    NoPath,
    /// The expansion limit stopped the search.
    ExpansionLimit,
    /// The time limit stopped the search.
    TimeLimit,
}

impl Status {
    /// The name JSON and records use: `solved`, `no_path`, `expansion_limit`, `time_limit`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Solved => "solved",
            Self::NoPath => "no_path",
            Self::ExpansionLimit => "expansion_limit",
            Self::TimeLimit => "time_limit",
        }
    }
}

impl Status {
    /// How a search that found no path ended, or `None` for an error that is not an ending.
    pub fn ending<S>(error: &SearchError<S>) -> Option<Self> {
        match error {
            SearchError::NoPath { .. } => Some(Self::NoPath),
            SearchError::ExpansionLimit { .. } => Some(Self::ExpansionLimit),
            SearchError::TimeLimit { .. } => Some(Self::TimeLimit),
            _ => None,
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A node of a path: its pose, its lattice cell and the arm's configuration there.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Waypoint {
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Heading, radians.
    pub phi: f64,
    /// The lattice cell `[i, j, k]`. A joint-space plan's configurations are not on the task
    /// lattice: theirs is the cell nearest the pose (clamped to the lattice's bounds).
    pub cell: [u32; 3],
    /// The arm's configuration, radians.
    pub q: Vec<f64>,
    /// The base, the joints and the end effector at `q` (for drawing).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub joints: Vec<[f64; 2]>,
}

impl Waypoint {
    /// The waypoint of `cell` with configuration `q` on `nodes`' lattice.
    pub fn of<const N: usize>(nodes: &ArmNodes<N>, cell: Se2Cell, q: &Joints<N>) -> Self {
        let pose = nodes.lattice().pose(cell);
        Self {
            x: pose.x,
            y: pose.y,
            phi: pose.phi,
            cell: nodes.lattice().coords(cell),
            q: q.iter().copied().collect(),
            joints: nodes.arm().joint_positions(q),
        }
    }

    /// The waypoint of the configuration `q`, off the lattice: at its pose, labelled with the
    /// nearest cell ([`Se2Lattice::nearest_clamped`](crate::lattice::Se2Lattice::nearest_clamped)).
    pub fn at<const N: usize>(nodes: &ArmNodes<N>, q: &Joints<N>) -> Self {
        let (arm, lattice) = (nodes.arm(), nodes.lattice());
        let pose = arm.pose(q);
        Self {
            x: pose.x,
            y: pose.y,
            phi: pose.phi,
            cell: lattice
                .nearest_clamped(&pose)
                .map_or([0; 3], |cell| lattice.coords(cell)),
            q: q.iter().copied().collect(),
            joints: arm.joint_positions(q),
        }
    }

    /// Its pose.
    pub fn pose(&self) -> Pose {
        Pose::new(self.x, self.y, self.phi)
    }
}

/// What planning a query found, whatever the arm's size: the status, the path (if any) with its
/// poses and configurations, its cost and the work done. `Display` writes it in degrees.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlanReport {
    /// Whether a path was found.
    pub solved: bool,
    /// How the search ended.
    pub status: Status,
    /// The path's cost, when solved.
    pub cost: Option<f64>,
    /// For a joint-space plan, the cost of the lattice path the search found, before the
    /// shortcuts ([`JointPlan::lattice_cost`](super::JointPlan::lattice_cost)).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub lattice_cost: Option<f64>,
    /// The start's cell.
    pub start_cell: [u32; 3],
    /// The cell planned to: the lattice point nearest the goal given.
    pub goal_cell: [u32; 3],
    /// Set when the goal given is not a lattice point: it and the point planned to instead.
    pub snapped_goal: Option<SnappedGoal>,
    /// The path from start to goal; empty when not solved.
    pub path: Vec<Waypoint>,
    /// Every counter the search keeps.
    pub stats: Stats,
    /// The node table's work during the search, as [`ArmPlan::arm_stats`](super::ArmPlan):
    /// nodes solved, IK calls, collision checks.
    pub arm_stats: ArmStats,
    /// Σ-length of the joint path executed ([`ArmPlan::executed_sigma_length`](super::ArmPlan::executed_sigma_length)), when solved.
    pub executed_sigma_length: Option<f64>,
    /// The least Σ-length of any joint motion to the goal, obstacles ignored
    /// ([`ArmPlan::least_sigma_length`](super::ArmPlan::least_sigma_length)), when solved.
    pub least_sigma_length: Option<f64>,
    /// When the first path was found, seconds from the start of the search: the search's
    /// elapsed time, earlier for an [anytime](super::plan_joint_anytime) plan or ARA\*; `None`
    /// when not solved.
    pub first_solution_seconds: Option<f64>,
    /// Task space: every path the search found, in order, with its proven bound on the cost over
    /// the optimum of the lattice: ARA\*'s sequence, or the one path of the other searches
    /// (bound 1 for the optimal ones, the weight for weighted A\*; infinite where nothing is
    /// proven: an inadmissible heuristic, the seeded policy). Empty in joint space and when not
    /// solved.
    pub solutions: Vec<BoundedSolution>,
}

impl<const N: usize> PreparedQuery<N> {
    /// Plans the query and reports the outcome: solved, or a search that ended without a path
    /// (no path, a limit) with its statistics.
    ///
    /// # Errors
    ///
    /// Any other [`PlanError`] of [`plan`](Self::plan).
    pub fn plan_report(&self) -> Result<PlanReport, PlanError> {
        let nodes = &self.nodes;
        let (mut executed_sigma_length, mut least_sigma_length) = (None, None);
        let (mut lattice_cost, mut first_solution_seconds) = (None, None);
        let mut solutions = Vec::new();
        let unsolved = |status, stats| (status, None, Vec::new(), stats);
        let outcome = if self.settings.space == Space::Joint {
            match self.plan_joint_counted() {
                Ok(plan) => {
                    executed_sigma_length = Some(plan.executed_sigma_length(nodes.sigma()));
                    lattice_cost = Some(plan.lattice_cost);
                    first_solution_seconds = plan
                        .improvements
                        .first()
                        .map(|first| first.elapsed.as_secs_f64());
                    least_sigma_length = nodes
                        .arm()
                        .least_motion(nodes.sigma(), &self.start_joints, &self.goal)
                        .ok()
                        .map(|least| least.length);
                    let path = plan.joints.iter().map(|q| Waypoint::at(nodes, q));
                    let solved = (Status::Solved, Some(plan.cost), path.collect(), plan.stats);
                    Ok((solved, plan.arm_stats))
                }
                Err((PlanError::JointSearch(error), arm_stats)) => {
                    let stats = error.stats().copied().unwrap_or_default();
                    let status = Status::ending(&error).ok_or(PlanError::JointSearch(error))?;
                    Ok((unsolved(status, stats), arm_stats))
                }
                Err((error, _)) => Err(error),
            }
        } else {
            match self.plan_counted() {
                Ok((plan, found)) => {
                    executed_sigma_length = Some(plan.executed_sigma_length(nodes.sigma()));
                    least_sigma_length = plan.least_sigma_length(nodes.arm(), nodes.sigma());
                    first_solution_seconds = Some(
                        found
                            .first()
                            .map_or(plan.stats.elapsed, |first| first.elapsed)
                            .as_secs_f64(),
                    );
                    solutions = found;
                    let path = plan
                        .cells
                        .iter()
                        .zip(&plan.joints)
                        .map(|(&cell, q)| Waypoint::of(nodes, cell, q))
                        .collect();
                    Ok((
                        (Status::Solved, Some(plan.cost), path, plan.stats),
                        plan.arm_stats,
                    ))
                }
                Err((PlanError::Search(error), arm_stats)) => {
                    let stats = error.stats().copied().unwrap_or_default();
                    let status = Status::ending(&error).ok_or(PlanError::Search(error))?;
                    Ok((unsolved(status, stats), arm_stats))
                }
                Err((error, _)) => Err(error),
            }
        };
        let ((status, cost, path, stats), arm_stats) = outcome?;
        let lattice = nodes.lattice();
        Ok(PlanReport {
            solved: status == Status::Solved,
            status,
            cost,
            lattice_cost,
            start_cell: lattice.coords(lattice.cell_at(&self.start)?),
            goal_cell: lattice.coords(lattice.cell_at(&self.planned_goal)?),
            snapped_goal: match self.settings.space {
                Space::Task => self.snapped_goal(),
                Space::Joint => None,
            },
            path,
            stats,
            arm_stats,
            executed_sigma_length,
            least_sigma_length,
            first_solution_seconds,
            solutions,
        })
    }
}

/// The proven bound of the path found, and the sequence of an anytime search: one line each.
pub(super) fn write_solutions(
    f: &mut fmt::Formatter<'_>,
    solutions: &[BoundedSolution],
) -> fmt::Result {
    let Some(last) = solutions.last() else {
        return Ok(());
    };
    if last.bound.is_finite() {
        writeln!(f, "bound: cost <= {} × the lattice optimum", last.bound)?;
    } else {
        writeln!(f, "bound: none proven")?;
    }
    if solutions.len() > 1 {
        for solution in solutions {
            writeln!(
                f,
                "  at {:.3} s (weight {}): cost {:.6}, bound {:.4}",
                solution.elapsed.as_secs_f64(),
                solution.weight,
                solution.cost,
                solution.bound
            )?;
        }
    }
    Ok(())
}

/// The path, one pose (heading in degrees) and configuration (degrees) a line.
pub(super) fn write_path<'p>(
    f: &mut fmt::Formatter<'_>,
    path: impl Iterator<Item = (Pose, &'p [f64])>,
) -> fmt::Result {
    for (pose, q) in path {
        let degrees: Vec<String> = q.iter().map(|a| format!("{:.2}", a.to_degrees())).collect();
        writeln!(f, "  {pose:.4}  q = [{}]°", degrees.join(", "))?;
    }
    Ok(())
}

/// The work done, one line.
pub(super) fn write_work(f: &mut fmt::Formatter<'_>, s: &Stats, arm: &ArmStats) -> fmt::Result {
    write!(
        f,
        "{} expansions, {} edge evaluations, {} nodes solved, {} IK calls, {} collision checks \
         ({} edges collide) in {:.3} ms",
        s.expansions,
        s.edge_evaluations,
        arm.metric.node_computations,
        arm.ik_calls,
        arm.collision_checks,
        arm.colliding_edges,
        s.elapsed.as_secs_f64() * 1e3
    )
}

/// The result, a notice of a snapped goal, the path and the work done.
impl fmt::Display for PlanReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.cost {
            Some(cost) => writeln!(
                f,
                "solved: cost {cost:.6} over {} edges",
                self.path.len().saturating_sub(1)
            )?,
            None => writeln!(f, "not solved: {}", self.status)?,
        }
        if let Some(snapped) = &self.snapped_goal {
            writeln!(f, "note: {snapped}")?;
        }
        write_solutions(f, &self.solutions)?;
        if let (Some(executed), Some(least)) = (self.executed_sigma_length, self.least_sigma_length)
        {
            writeln!(
                f,
                "executed Σ-length {executed:.4}: {:.3}× the least joint motion to the goal \
                 ({least:.4}, obstacles ignored)",
                executed / least
            )?;
        }
        write_path(f, self.path.iter().map(|w| (w.pose(), w.q.as_slice())))?;
        write_work(f, &self.stats, &self.arm_stats)
    }
}
