//! Planning an arm between two poses in one call, and measuring the path found.
//!
//! [`ArmPlanner`] plans with sensible defaults in a dozen lines; [`plan_with`] plans on an
//! [`ArmNodes`] table built by hand, as [`PlannerSettings`] say. Both return an [`ArmPlan`]: the
//! lattice path, the arm configuration at each of its nodes (the joint path the arm executes),
//! the cost and the statistics. [`PathMeasures`] then
//! measures any plan the same way, so that plans found under different metrics and IK policies
//! can be compared on one scale.

mod anytime;
mod builder;
mod joint;
mod report;
mod settings;
#[cfg(feature = "spatial")]
mod spatial;

use std::fmt;

pub use anytime::plan_joint_anytime;
pub use builder::{ArmPlanner, PreparedQuery, SnappedGoal};
use joint::plan_joint_counted;
pub use joint::{Improvement, JointPlan, plan_joint_space, shortcut};
pub use report::{PlanReport, Status, Waypoint};
pub use settings::{
    ARA_WEIGHT_STEP, Algorithm, Choice, HeuristicKind, Lookahead, MetricKind, Planner,
    PlannerSettings, PolicyKind, SettingsError, SettingsFile, Space, parse_lookahead, time_limit,
};
#[cfg(feature = "spatial")]
pub use spatial::{
    RoadmapSettings, SpatialJointPlan, SpatialPlan, plan_spatial, plan_spatial_joint_space,
};

use crate::kinematics::{
    Covariance, CovarianceError, Joints, KinematicsError, PlanarArm, Pose, Unusable, wrap_joints,
};
use crate::lattice::{JointLatticeError, Se2Cell, Se2Error};
use crate::metric::{
    AnyClass, ArmMetric, ArmNodes, ArmStats, CertifiedBound, ClassCell, ClassError, ClassMetric,
    ClassNodes, Endpoint, JointDistance, JointNode, MetricError, Node, QueryError, StraightLine,
    TaskArm, TaskLattice, weighted_length,
};
use crate::search::{
    AStar, Ara, BoundedSolution, Dijkstra, Focal, Goal, GoalState, Heuristic, LraStar, Metric,
    Path, SearchError, Stats, Zero,
};

/// Why [`plan_with`] or [`ArmPlanner`] found no plan.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The arm, its limits or its IK settings.
    #[error("the arm: {0}")]
    Kinematics(#[from] KinematicsError),
    /// The joint covariance.
    #[error("sigma: {0}")]
    Covariance(#[from] CovarianceError),
    /// The lattice cannot be built, or a pose lies outside it.
    #[error("the lattice: {0}")]
    Lattice(#[from] Se2Error),
    /// Inverse kinematics finds no usable start configuration from the reference posture.
    #[error("the start pose {pose:.4} has no configuration: {reason}")]
    Start {
        /// The start pose.
        pose: Pose,
        /// Why.
        reason: Unusable,
    },
    /// The goal given is not a lattice point, and the lattice point nearest it cannot be a node.
    #[error(
        "the goal {given:.4} is planned to the nearest lattice point {planned:.4}, which cannot \
         be a node: {reason}"
    )]
    Goal {
        /// The goal as given.
        given: Pose,
        /// The lattice point planned to.
        planned: Pose,
        /// Why it is unusable.
        reason: Unusable,
    },
    /// The lattice is so coarse that the start and goal, which differ, fall on one cell.
    #[error(
        "the lattice (resolution {resolution:?} m, {headings} headings) is too coarse to tell \
         the start {start:.4} from the goal {goal:.4}: both fall on one cell; lower the \
         resolution or raise the headings"
    )]
    LatticeTooCoarse {
        /// The lattice's resolution, metres.
        resolution: f64,
        /// Its number of headings.
        headings: u32,
        /// The start given.
        start: Pose,
        /// The goal given.
        goal: Pose,
    },
    /// Settings that do not go together, or do not fit the arm.
    #[error("the planner settings: {0}")]
    Settings(#[from] SettingsError),
    /// The start or goal cannot be planned from or to.
    #[error(transparent)]
    Query(#[from] QueryError),
    /// The metric or heuristic cannot be built.
    #[error(transparent)]
    Metric(#[from] MetricError),
    /// The search found no path (its statistics are in the error).
    #[error(transparent)]
    Search(#[from] SearchError<Se2Cell>),
    /// The joint lattice cannot be built.
    #[error("the joint lattice: {0}")]
    JointLattice(#[from] JointLatticeError),
    /// The lattice of configuration classes cannot be built.
    #[error("the configuration classes: {0}")]
    Classes(#[from] ClassError),
    /// The joint-space search found no path (its statistics are in the error).
    #[error(transparent)]
    JointSearch(#[from] SearchError<JointNode>),
    /// The start or goal of a spatial plan cannot be planned from or to.
    #[cfg(feature = "spatial")]
    #[error(transparent)]
    SpatialQuery(#[from] crate::metric::SpatialQueryError),
    /// The SE(3) search found no path (its statistics are in the error).
    #[cfg(feature = "spatial")]
    #[error(transparent)]
    SpatialSearch(#[from] SearchError<crate::lattice::Se3Cell>),
    /// The joint-space roadmap cannot be built.
    #[error("the roadmap: {0}")]
    Roadmap(#[from] crate::lattice::RoadmapError),
    /// The roadmap search found no path (its statistics are in the error).
    #[error(transparent)]
    RoadmapSearch(#[from] SearchError<crate::lattice::RoadmapNode>),
    /// A node of a spatial path found is not usable when asked again (never, for the
    /// canonical table: a defect if seen).
    #[cfg(feature = "spatial")]
    #[error("node {cell:?} of the spatial path could not be solved again: {reason}")]
    SpatialReplay {
        /// The node.
        cell: crate::lattice::Se3Cell,
        /// Why.
        reason: Unusable,
    },
    /// An edge of a spatial path found is not traversable when priced on the configurations
    /// along it (a seeded replay that diverged from the search's).
    #[cfg(feature = "spatial")]
    #[error("the edge {from:?} -> {to:?} of the spatial path is not traversable as replayed")]
    SpatialReplayedEdge {
        /// Its source.
        from: crate::lattice::Se3Cell,
        /// Its target.
        to: crate::lattice::Se3Cell,
    },
    /// A node of the path found could not be solved again for its configuration (a seeded
    /// replay that diverged from the search's).
    #[error("node {cell:?} of the path could not be solved again: {reason}")]
    Replay {
        /// The node.
        cell: Se2Cell,
        /// Why.
        reason: Unusable,
    },
    /// An edge of the path found is not traversable with the configurations replayed along it
    /// (a seeded replay that diverged from the search's).
    #[error("the edge {from:?} -> {to:?} of the path is not traversable as replayed")]
    ReplayedEdge {
        /// Its source.
        from: Se2Cell,
        /// Its target.
        to: Se2Cell,
    },
}

/// A plan: the lattice path, the configurations along it, its cost and how it was found.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmPlan<const N: usize> {
    /// The lattice cells from start to goal.
    pub cells: Vec<Se2Cell>,
    /// Their poses.
    pub poses: Vec<Pose>,
    /// The arm's configuration at each cell: canonical, or under the seeded policy chained by
    /// Newton–Raphson along the path from the start configuration, as the arm executes it.
    pub joints: Vec<Joints<N>>,
    /// The path's cost under the metric the search minimised. Under the seeded policy it is
    /// priced on `joints`: a search that re-opens nodes can keep a node's cost and
    /// configuration from a route to its parent that the parent later left, so its own sum
    /// can differ from what the path costs as executed.
    pub cost: f64,
    /// The search's statistics (with the metric's generic counters in `stats.metric`).
    pub stats: Stats,
    /// The arm table's work during the search: nodes, IK calls, collision checks.
    pub arm_stats: ArmStats,
    /// Set when the goal asked for is not a lattice point and the plan ends at the nearest one
    /// (by [`ArmPlanner`]; [`plan_with`] takes lattice points only).
    pub snapped_goal: Option<SnappedGoal>,
}

impl<const N: usize> ArmPlan<N> {
    /// Σ-length of the joint path the arm executes, joints moving in straight lines between the
    /// plan's configurations, each the shorter way round: `Σ sqrt(ΔqᵀΣΔq)`.
    pub fn executed_sigma_length(&self, sigma: &Covariance<N>) -> f64 {
        sigma_length(sigma, &self.joints)
    }

    /// The least Σ-length of any joint motion from the plan's first configuration to the pose
    /// of its last cell, obstacles ignored and joint limits kept
    /// ([`PlanarArm::least_motion`]): no executed motion can be shorter, so
    /// `executed_sigma_length / least_sigma_length ≥ 1` says how far the plan is from the best
    /// motion there is. `None` for an empty plan, or if the last pose is out of reach within
    /// the limits (which a plan of configurations within them does not allow).
    pub fn least_sigma_length(&self, arm: &PlanarArm<N>, sigma: &Covariance<N>) -> Option<f64> {
        let (start, goal) = (self.joints.first()?, self.poses.last()?);
        arm.least_motion(sigma, start, goal)
            .ok()
            .map(|least| least.length)
    }
}

/// Σ-length of the straight joint motions through `joints`, each step the shorter way round.
fn sigma_length<const N: usize>(sigma: &Covariance<N>, joints: &[Joints<N>]) -> f64 {
    joints
        .windows(2)
        .map(|pair| sigma.norm(&wrap_joints(&(pair[1] - pair[0]))))
        .sum()
}

/// The plan as a person reads it: cost, notice of a snapped goal, the path's poses (headings in
/// degrees) and configurations (degrees), and the work done; as [`PlanReport`] writes it.
impl<const N: usize> fmt::Display for ArmPlan<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "cost {:.6} over {} edges",
            self.cost,
            self.cells.len().saturating_sub(1)
        )?;
        if let Some(snapped) = &self.snapped_goal {
            writeln!(f, "note: {snapped}")?;
        }
        let path = self.poses.iter().zip(&self.joints);
        report::write_path(f, path.map(|(pose, q)| (*pose, q.as_slice())))?;
        report::write_work(f, &self.stats, &self.arm_stats)
    }
}

/// Plans from `start` to `goal` on `nodes` as `settings` say (the IK policy is the table's:
/// `settings.ik` says how [`ArmPlanner`] and scenario files build one).
///
/// # Errors
///
/// [`PlanError`]: an endpoint that is not a usable lattice node (out of reach, colliding, ...),
/// a metric that cannot be built (a bad heading scale, a joint-distance heuristic for an arm
/// that is not 3 or 4 links), or a search that ends without a path (no path, a limit; its
/// statistics are in the error).
pub fn plan_with<const N: usize>(
    nodes: &ArmNodes<N>,
    settings: &PlannerSettings,
    start: &Pose,
    goal: &Pose,
) -> Result<ArmPlan<N>, PlanError> {
    plan_counted(nodes, settings, start, goal)
        .map(|(plan, _)| plan)
        .map_err(|(error, _)| error)
}

/// [`plan_with`], with every solution the search found and its bound (see
/// [`PlanReport::solutions`]), and with the table's work during the search beside an error (zero
/// when the search did not start), so that a search without a path still reports it.
pub(crate) fn plan_counted<const N: usize>(
    nodes: &ArmNodes<N>,
    settings: &PlannerSettings,
    start: &Pose,
    goal: &Pose,
) -> Result<(ArmPlan<N>, Vec<BoundedSolution>), (PlanError, ArmStats)> {
    let unsearched = |error: PlanError| (error, ArmStats::default());
    if settings.classes > 1 {
        return plan_classes(nodes, settings, start, goal);
    }
    let (start, goal) = nodes.query(start, goal).map_err(|e| unsearched(e.into()))?;
    let metric = ArmMetric::new(nodes, settings.cost()).map_err(|e| unsearched(e.into()))?;
    let (path, arm_stats) = match (settings.algorithm, settings.heuristic) {
        (Algorithm::BidirectionalDijkstra, _)
        | (Algorithm::Nba | Algorithm::Lpa, HeuristicKind::Zero) => {
            search_both_ways(nodes, metric, (Zero, Zero), settings, start, goal)
        }
        // LPA* takes the first heuristic only; the second costs little to build.
        (Algorithm::Nba | Algorithm::Lpa, HeuristicKind::CertifiedBound) => {
            let heuristics = (
                CertifiedBound::new(&metric, goal),
                CertifiedBound::new(&metric, start),
            );
            search_both_ways(nodes, metric, heuristics, settings, start, goal)
        }
        (Algorithm::Nba | Algorithm::Lpa, HeuristicKind::JointDistance) => {
            let to_goal = JointDistance::new(&metric, goal).map_err(|e| unsearched(e.into()))?;
            let to_start = JointDistance::new(&metric, start).map_err(|e| unsearched(e.into()))?;
            search_both_ways(nodes, metric, (to_goal, to_start), settings, start, goal)
        }
        (Algorithm::Nba | Algorithm::Lpa, HeuristicKind::StraightLine) => {
            let heuristics = (
                StraightLine::new(&metric, goal),
                StraightLine::new(&metric, start),
            );
            search_both_ways(nodes, metric, heuristics, settings, start, goal)
        }
        (Algorithm::Dijkstra, _) | (_, HeuristicKind::Zero) => {
            search(nodes, metric, Zero, settings, start, goal)
        }
        (_, HeuristicKind::CertifiedBound) => {
            let heuristic = CertifiedBound::new(&metric, goal);
            search(nodes, metric, heuristic, settings, start, goal)
        }
        (_, HeuristicKind::JointDistance) => {
            let heuristic = JointDistance::new(&metric, goal).map_err(|e| unsearched(e.into()))?;
            search(nodes, metric, heuristic, settings, start, goal)
        }
        (_, HeuristicKind::StraightLine) => {
            let heuristic = StraightLine::new(&metric, goal);
            search(nodes, metric, heuristic, settings, start, goal)
        }
    };
    let searched = |error: PlanError| (error, arm_stats);
    let (path, solutions) = path.map_err(|e| searched(e.into()))?;
    let executed = executed_nodes(nodes, &path.states)
        .map_err(|(cell, reason)| searched(PlanError::Replay { cell, reason }))?;
    let cost = if nodes.is_seeded() {
        metric
            .chained_cost(&path.states, &executed)
            .map_err(|(from, to)| searched(PlanError::ReplayedEdge { from, to }))?
    } else {
        path.cost
    };
    let lattice = nodes.lattice();
    Ok((
        ArmPlan {
            poses: path.states.iter().map(|&cell| lattice.pose(cell)).collect(),
            cells: path.states,
            joints: executed.iter().map(|node| node.q).collect(),
            cost,
            stats: path.stats,
            arm_stats,
            snapped_goal: None,
        },
        solutions,
    ))
}

/// [`plan_counted`] on the lattice of `settings.classes` configuration classes
/// ([`ClassNodes`], `nodes` the first): from the start in its class, to the goal cell in any
/// class.
fn plan_classes<const N: usize>(
    nodes: &ArmNodes<N>,
    settings: &PlannerSettings,
    start: &Pose,
    goal: &Pose,
) -> Result<(ArmPlan<N>, Vec<BoundedSolution>), (PlanError, ArmStats)> {
    let unsearched = |error: PlanError| (error, ArmStats::default());
    // Settings built by hand reach here unchecked (`ArmPlanner` checks them).
    settings.check(N).map_err(|e| unsearched(e.into()))?;
    let lattice = nodes.lattice();
    let cell = |endpoint, pose: &Pose| {
        lattice
            .cell_at(pose)
            .map_err(|error| unsearched(QueryError::NotOnLattice { endpoint, error }.into()))
    };
    let (start_cell, goal_cell) = (cell(Endpoint::Start, start)?, cell(Endpoint::Goal, goal)?);
    let classes =
        ClassNodes::new(nodes, settings.classes as usize).map_err(|e| unsearched(e.into()))?;
    let unusable = |endpoint, pose: &Pose, reason| {
        unsearched(
            QueryError::Unusable {
                endpoint,
                pose: *pose,
                reason,
            }
            .into(),
        )
    };
    // The start is in the first class, whose table is `nodes`.
    if let Err(reason) = nodes.node(start_cell) {
        return Err(unusable(Endpoint::Start, start, reason));
    }
    let any_goal = (0..classes.classes() as u8).any(|class| {
        classes
            .node(ClassCell {
                cell: goal_cell,
                class,
            })
            .is_some()
    });
    if let (false, Err(reason)) = (any_goal, nodes.node(goal_cell)) {
        return Err(unusable(Endpoint::Goal, goal, reason));
    }
    let from = ClassCell {
        cell: start_cell,
        class: 0,
    };
    let metric = ClassMetric::new(&classes, settings.cost()).map_err(|e| unsearched(e.into()))?;
    let at_goal = |state: &ClassCell| state.cell == goal_cell;
    let before = classes.stats();
    let found = match (settings.algorithm, settings.heuristic) {
        (Algorithm::Dijkstra, _) | (_, HeuristicKind::Zero) => {
            run_search(&classes, metric, Zero, settings, &from, at_goal)
        }
        _ => {
            let heuristic = AnyClass(CertifiedBound::new(metric.arm_metric(), goal_cell));
            run_search(&classes, metric, heuristic, settings, &from, at_goal)
        }
    };
    let arm_stats = classes.stats().since(&before);
    let (path, solutions) = found.map_err(|e| (e.map_states(|s| s.cell).into(), arm_stats))?;
    // Every state of a path is usable: its edges were priced.
    let joints = path
        .states
        .iter()
        .map(|&state| classes.node(state).map(|node| node.q))
        .collect::<Option<Vec<_>>>()
        .ok_or((
            PlanError::ReplayedEdge {
                from: start_cell,
                to: goal_cell,
            },
            arm_stats,
        ))?;
    Ok((
        ArmPlan {
            cells: path.states.iter().map(|s| s.cell).collect(),
            poses: path.states.iter().map(|s| lattice.pose(s.cell)).collect(),
            joints,
            cost: path.cost,
            stats: path.stats,
            arm_stats,
            snapped_goal: None,
        },
        solutions,
    ))
}

/// The search `settings` name on the lattice of `nodes`, with `heuristic` (Dijkstra ignores
/// it), and the arm table's work during it: planar and spatial arms alike.
fn search<const N: usize, A, const D: usize, H>(
    nodes: &ArmNodes<N, A, D>,
    metric: ArmMetric<'_, N, A, D>,
    heuristic: H,
    settings: &PlannerSettings,
    start: CellOf<N, A, D>,
    goal: CellOf<N, A, D>,
) -> (Searched<CellOf<N, A, D>>, ArmStats)
where
    A: TaskArm<N, D>,
    H: Heuristic<CellOf<N, A, D>>,
{
    let before = nodes.stats();
    let found = run_search(
        nodes.lattice(),
        metric,
        heuristic,
        settings,
        &start,
        GoalState(goal),
    );
    (found, nodes.stats().since(&before))
}

/// [`search`] by [`run_search_both_ways`] on the planar task lattice, which lists predecessors:
/// the bidirectional searches, with `heuristics` to the goal and to the start.
fn search_both_ways<const N: usize, H, B>(
    nodes: &ArmNodes<N>,
    metric: ArmMetric<'_, N>,
    heuristics: (H, B),
    settings: &PlannerSettings,
    start: Se2Cell,
    goal: Se2Cell,
) -> (Searched<Se2Cell>, ArmStats)
where
    H: Heuristic<Se2Cell>,
    B: Heuristic<Se2Cell>,
{
    let before = nodes.stats();
    let found = run_search_both_ways(nodes.lattice(), metric, heuristics, settings, &start, &goal);
    (found, nodes.stats().since(&before))
}

/// A search's path with every solution found on the way, or why there is none.
pub(crate) type Searched<S> = Result<(Path<S>, Vec<BoundedSolution>), SearchError<S>>;

/// The search `settings` name on `lattice` from `start` to `goal`: Dijkstra (which ignores
/// `heuristic`), weighted A\*, LRA\*, ARA\* or focal search, under the settings' limits. Task and joint space
/// alike. Returns the path with every solution found on the way and its bound: ARA\*'s
/// sequence, or the one path of the others. With [`run_search_both_ways`], which adds the
/// searches that need predecessors, the one dispatch on [`Algorithm`]: sweeps use it too.
pub(crate) fn run_search<L, M, H>(
    lattice: &L,
    metric: M,
    heuristic: H,
    settings: &PlannerSettings,
    start: &L::State,
    goal: impl Goal<L::State>,
) -> Searched<L::State>
where
    L: crate::search::Lattice,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
{
    let route_dependent = metric.route_dependent();
    // What a one-shot search proves: its weight for an admissible heuristic on costs that do
    // not depend on the route (Dijkstra's is 1 whatever the heuristic), nothing otherwise.
    let proven = if route_dependent {
        f64::INFINITY
    } else if settings.algorithm == Algorithm::Dijkstra {
        1.0
    } else if heuristic.admissibility().is_admissible() {
        settings.algorithm.name_weight().unwrap_or(settings.weight)
    } else {
        f64::INFINITY
    };
    let found = match settings.algorithm {
        Algorithm::Dijkstra => Dijkstra::new(lattice, metric)
            .limits(settings.limits)
            .search(start, goal),
        Algorithm::Lra(lookahead) => LraStar::new(lattice, metric, heuristic)
            .lookahead(lookahead)
            .limits(settings.limits)
            .search(start, goal),
        Algorithm::AStar => AStar::new(lattice, metric, heuristic)
            .weight(settings.weight)
            .limits(settings.limits)
            .search(start, goal),
        Algorithm::Focal(_) => Focal::new(lattice, metric, heuristic)
            .weight(settings.algorithm.name_weight().unwrap_or(1.0))
            .limits(settings.limits)
            .search(start, goal),
        Algorithm::BidirectionalDijkstra | Algorithm::Nba | Algorithm::Lpa => {
            return Err(SearchError::NeedsPredecessors {
                search: match settings.algorithm {
                    Algorithm::Nba => "NBA*",
                    Algorithm::Lpa => "LPA*",
                    _ => "bidirectional Dijkstra",
                },
            });
        }
        Algorithm::Ara(_) => {
            let first = settings.algorithm.name_weight().unwrap_or(1.0);
            let found = Ara::new(lattice, metric, heuristic)
                .initial_weight(first)
                .weight_step(ARA_WEIGHT_STEP)
                .limits(settings.limits)
                .search(start, goal)?;
            return Ok((found.path, found.solutions));
        }
    }?;
    let solution = BoundedSolution {
        cost: found.cost,
        bound: proven,
        weight: settings.algorithm.name_weight().unwrap_or(settings.weight),
        elapsed: found.stats.elapsed,
        expansions: found.stats.expansions,
    };
    Ok((found, vec![solution]))
}

/// [`run_search`] on a lattice that lists predecessors, from `start` to the state `goal`, with
/// `to_start` as the backward heuristic: the bidirectional searches and LPA\* run here, the
/// others as in [`run_search`].
pub(crate) fn run_search_both_ways<L, M, H, B>(
    lattice: &L,
    metric: M,
    (to_goal, to_start): (H, B),
    settings: &PlannerSettings,
    start: &L::State,
    goal: &L::State,
) -> Searched<L::State>
where
    L: crate::search::Predecessors,
    M: Metric<L::State, L::Edge>,
    H: Heuristic<L::State>,
    B: Heuristic<L::State>,
{
    let found = match settings.algorithm {
        Algorithm::BidirectionalDijkstra => crate::search::Bidirectional::dijkstra(lattice, metric)
            .limits(settings.limits)
            .search(start, goal),
        Algorithm::Nba => crate::search::Bidirectional::new(lattice, metric, to_goal, to_start)
            .limits(settings.limits)
            .search(start, goal),
        Algorithm::Lpa => crate::search::Lpa::new(lattice, start.clone(), goal.clone())?
            .limits(settings.limits)
            .search(lattice, metric, to_goal),
        _ => {
            let goal = GoalState(goal.clone());
            return run_search(lattice, metric, to_goal, settings, start, goal);
        }
    }?;
    let solution = BoundedSolution {
        cost: found.cost,
        bound: 1.0,
        weight: 1.0,
        elapsed: found.stats.elapsed,
        expansions: found.stats.expansions,
    };
    Ok((found, vec![solution]))
}

/// The cell type of an arm's lattice.
type CellOf<const N: usize, A, const D: usize> =
    <<A as TaskArm<N, D>>::Lattice as crate::search::Lattice>::State;

/// The nodes along `cells` as the policy gives them: canonical per cell, or seeded IK chained
/// from the start configuration; `Err` with the first cell that is not a usable node.
#[allow(clippy::type_complexity, reason = "the cell and why")]
fn executed_nodes<const N: usize, A: TaskArm<N, D>, const D: usize>(
    nodes: &ArmNodes<N, A, D>,
    cells: &[CellOf<N, A, D>],
) -> Result<Vec<Node<N, D>>, (CellOf<N, A, D>, Unusable)> {
    let mut executed: Vec<Node<N, D>> = Vec::with_capacity(cells.len());
    let mut previous: Option<Node<N, D>> = None;
    for &cell in cells {
        let pose = nodes.lattice().pose(cell);
        let node = match (&previous, nodes.is_seeded()) {
            // As the search settled it: from the parent's node.
            (Some(parent), true) => nodes.solve_from(&pose, parent),
            (None, true) => nodes.solve(&pose, nodes.policy().joints()),
            (_, false) => nodes.node(cell),
        }
        .map_err(|reason| (cell, reason))?;
        executed.push(node);
        previous = Some(node);
    }
    Ok(executed)
}

/// One plan measured on common scales.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathMeasures {
    /// The covariant cost of the path's cells on a reference table under a reference metric
    /// (see [`PathMeasures::of`]); `None` when one of its edges is not traversable there.
    pub covariant_cost: Option<f64>,
    /// Task-space length `Σ sqrt(Δx² + Δy² + Δφ²)` (heading scale 1 m/rad).
    pub euclidean_length: f64,
    /// Σ-length of the joint path the arm executes ([`ArmPlan::executed_sigma_length`]).
    pub executed_sigma_length: f64,
    /// The least Σ-length of any joint motion to the plan's last pose
    /// ([`ArmPlan::least_sigma_length`]), `None` where it cannot be computed.
    pub least_sigma_length: Option<f64>,
    /// Edges that change the heading.
    pub heading_changes: usize,
    /// The sum of the heading changes' magnitudes, radians.
    pub total_turning: f64,
    /// Changes of the direction of travel in the plane between consecutive moving edges.
    pub direction_changes: usize,
    /// Edges.
    pub edges: usize,
}

impl PathMeasures {
    /// Measures `plan`; its covariant cost is that of its cells under `reference` (a metric over
    /// a canonical table, so every path is priced with the same configurations and rule).
    pub fn of<const N: usize>(plan: &ArmPlan<N>, reference: &mut ArmMetric<'_, N>) -> Self {
        let nodes = reference.nodes();
        let lattice = nodes.lattice();
        let mut covariant_cost = Some(0.0);
        let mut measures = Self {
            covariant_cost: None,
            euclidean_length: 0.0,
            executed_sigma_length: 0.0,
            least_sigma_length: plan.least_sigma_length(nodes.arm(), nodes.sigma()),
            heading_changes: 0,
            total_turning: 0.0,
            direction_changes: 0,
            edges: 0,
        };
        // Public fields: measure only as far as cells, poses and configurations all go.
        let len = plan
            .cells
            .len()
            .min(plan.poses.len())
            .min(plan.joints.len());
        measures.edges = len.saturating_sub(1);
        let mut direction: Option<[i8; 2]> = None;
        for (i, pair) in plan.cells[..len].windows(2).enumerate() {
            let d = plan.poses[i].difference(&plan.poses[i + 1]);
            measures.euclidean_length += weighted_length(&d, 1.0);
            let step = lattice.move_between(pair[0], pair[1]);
            covariant_cost = covariant_cost.and_then(|total| {
                step.and_then(|step| reference.cost(&pair[0], &pair[1], step))
                    .map(|c| total + c)
            });
            if let Some(step) = step {
                let [di, dj, dk] = lattice.moves()[usize::from(step)].delta;
                if dk != 0 {
                    measures.heading_changes += 1;
                    measures.total_turning += d[2].abs();
                }
                if (di, dj) != (0, 0) {
                    if direction.is_some_and(|before| before != [di, dj]) {
                        measures.direction_changes += 1;
                    }
                    direction = Some([di, dj]);
                }
            }
        }
        measures.covariant_cost = covariant_cost;
        measures.executed_sigma_length = sigma_length(nodes.sigma(), &plan.joints[..len]);
        measures
    }

    /// The executed Σ-length over the least one: 1 for the best motion there is.
    pub fn sigma_length_ratio(&self) -> Option<f64> {
        self.least_sigma_length
            .map(|least| self.executed_sigma_length / least)
    }
}
