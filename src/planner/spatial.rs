//! Planning a spatial arm on the SE(3) lattice.

use std::cell::Cell;
use std::f64::consts::PI;

use nalgebra::Isometry3;

use super::{
    Algorithm, HeuristicKind, PlanError, PlannerSettings, Space, executed_nodes, run_search, search,
};
use crate::collision::SpatialWorkspace;
use crate::kinematics::spatial::SpatialArm;
use crate::kinematics::{Covariance, IkSettings, Joints, Unusable};
use crate::lattice::{Roadmap, RoadmapError, RoadmapNode, Se3Cell};
use crate::metric::{
    ArmStats, Endpoint, RoadmapDistance, RoadmapMetric, SpatialBound, SpatialMetric, SpatialNodes,
    SpatialQueryError, certified_constant,
};
use crate::search::{Stats, Zero};

/// A plan of a spatial arm: the lattice path, the configuration at each of its cells (canonical,
/// or under the seeded policy chained along the path from the start), its cost and how it was
/// found.
#[derive(Clone, Debug, PartialEq)]
pub struct SpatialPlan<const N: usize> {
    /// The lattice cells from start to goal.
    pub cells: Vec<Se3Cell>,
    /// Their poses.
    pub poses: Vec<Isometry3<f64>>,
    /// The arm's configuration at each cell.
    pub joints: Vec<Joints<N>>,
    /// The path's cost under the metric the search minimised; under the seeded policy, priced
    /// on `joints`.
    pub cost: f64,
    /// The search's statistics.
    pub stats: Stats,
    /// The node table's work during the search.
    pub arm_stats: ArmStats,
}

impl<const N: usize> SpatialPlan<N> {
    /// Σ-length of the joint path the arm executes, joints moving in straight lines between the
    /// plan's configurations ([`SpatialArm::step`]): `Σ sqrt(ΔqᵀΣΔq)`.
    pub fn executed_sigma_length(&self, arm: &SpatialArm<N>, sigma: &Covariance<N>) -> f64 {
        arm.path_sigma_length(sigma, &self.joints)
    }
}

/// Plans `start → goal` (both lattice poses) on the SE(3) lattice of `nodes`, as `settings`
/// say: the algorithm, weight, metric, cost rule, rotation scale (`heading_scale`) and limits.
/// The heuristic is [`SpatialBound`] (for the Euclidean metric, the straight-line distance)
/// unless `settings.heuristic` is `none`. The search, and the replay of the configurations
/// along the path, are the planar planner's ([`plan_with`](super::plan_with)); the IK policy is
/// the table's, and under the seeded policy the cost is priced on the configurations chained
/// along the path.
///
/// # Errors
///
/// [`PlanError::Settings`] for settings that a spatial task-space plan does not take (joint
/// space, configuration classes, anytime, the planar heuristics), [`PlanError::SpatialQuery`]
/// for an endpoint that is not a usable lattice node, [`PlanError::Metric`] for a bad rotation
/// scale, [`PlanError::SpatialSearch`] when the search ends without a path (its statistics in
/// the error), [`PlanError::SpatialReplay`] or [`PlanError::SpatialReplayedEdge`] when a seeded
/// replay diverges from the search.
///
/// # Example
///
/// ```
/// use covplan::kinematics::spatial::models;
/// use covplan::kinematics::{Covariance, IkSettings, Joints};
/// use covplan::lattice::{Orientations, Se3Lattice};
/// use covplan::metric::{IkPolicy, SpatialNodes, TaskLattice};
/// use covplan::planner::{PlannerSettings, plan_spatial};
///
/// let lattice = Se3Lattice::new([0.3, -0.2, 0.3], [0.6, 0.2, 0.5], 0.05, Orientations::yaw_only(8)?)?;
/// let sigma = Covariance::from_std_devs([0.01; 7])?;
/// let policy = IkPolicy::Canonical { reference: Joints::from(models::PANDA_READY) };
/// let nodes = SpatialNodes::new(models::panda(), sigma, lattice, policy, IkSettings::default())?;
/// let cell = |c| nodes.lattice().cell(c).ok_or("no cell");
/// let (start, goal) = (nodes.lattice().pose(cell([0, 2, 2, 0])?), nodes.lattice().pose(cell([6, 6, 2, 2])?));
/// let plan = plan_spatial(&nodes, &PlannerSettings::default(), &start, &goal)?;
/// assert!(plan.cost > 0.0 && plan.joints.len() == plan.cells.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn plan_spatial<const N: usize>(
    nodes: &SpatialNodes<N>,
    settings: &PlannerSettings,
    start: &Isometry3<f64>,
    goal: &Isometry3<f64>,
) -> Result<SpatialPlan<N>, PlanError> {
    check::<N>(settings)?;
    let (start, goal) = nodes.query(start, goal)?;
    let metric = SpatialMetric::new(nodes, settings.cost())?;
    let (found, arm_stats) = match (settings.algorithm, settings.heuristic) {
        (Algorithm::Dijkstra, _) | (_, HeuristicKind::Zero) => {
            search(nodes, metric, Zero, settings, start, goal)
        }
        _ => {
            let heuristic = SpatialBound::new(&metric, goal);
            search(nodes, metric, heuristic, settings, start, goal)
        }
    };
    let (path, _) = found?;
    let executed = executed_nodes(nodes, &path.states)
        .map_err(|(cell, reason)| PlanError::SpatialReplay { cell, reason })?;
    let cost = if nodes.is_seeded() {
        metric
            .chained_cost(&path.states, &executed)
            .map_err(|(from, to)| PlanError::SpatialReplayedEdge { from, to })?
    } else {
        path.cost
    };
    let lattice = nodes.lattice();
    Ok(SpatialPlan {
        poses: path.states.iter().map(|&cell| lattice.pose(cell)).collect(),
        cells: path.states,
        joints: executed.iter().map(|node| node.q).collect(),
        cost,
        stats: path.stats,
        arm_stats,
    })
}

fn check<const N: usize>(settings: &PlannerSettings) -> Result<(), PlanError> {
    settings.check(N)?;
    let refuse = |key, message: &str| {
        Err(PlanError::Settings(super::SettingsError::Invalid {
            key,
            message: message.to_owned(),
        }))
    };
    if settings.space != Space::Task {
        return refuse(
            "space",
            "plan_spatial plans on the SE(3) lattice; plan_spatial_joint_space plans spatial \
             arms in joint space, on a roadmap",
        );
    }
    if settings.classes != 1 {
        return refuse("classes", "configuration classes are for planar arms");
    }
    spatial_only(settings)
}

/// What task-space and joint-space spatial plans both refuse: anytime planning, and heuristics
/// other than `none` and `certified` (for the Euclidean metric the straight-line distance; in
/// joint space the distance to the goal configurations).
fn spatial_only(settings: &PlannerSettings) -> Result<(), PlanError> {
    if settings.anytime {
        return Err(PlanError::Settings(super::SettingsError::Invalid {
            key: "anytime",
            message: "anytime planning is for planar arms".to_owned(),
        }));
    }
    if matches!(
        settings.heuristic,
        HeuristicKind::JointDistance | HeuristicKind::StraightLine
    ) {
        return Err(PlanError::Settings(super::SettingsError::Invalid {
            key: "heuristic",
            message: "spatial plans take `none` or `certified` (the bound of the metric, for \
                      the Euclidean metric the straight-line distance)"
                .to_owned(),
        }));
    }
    Ok(())
}

/// How [`plan_spatial_joint_space`] builds its roadmap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadmapSettings {
    /// Halton samples drawn within the joint limits (those in collision are dropped).
    pub samples: usize,
    /// The connection radius in radians of wrapped joint differences; `None` for the radius at
    /// which a node has [`degree`](Self::degree) neighbours on average among the samples
    /// (`r = (degree · V / (samples · V_N))^(1/N)`, `V` the volume of the joints' sampling box,
    /// [`SpatialArm::sampling_range`], and `V_N` that of the unit `N`-ball).
    pub radius: Option<f64>,
    /// The average number of neighbours the default radius aims at. Default 15.
    pub degree: f64,
    /// Goal configurations kept at most: canonical IK from the start, then seeded IK from
    /// roadmap samples spread through it. Default 8.
    pub goal_configurations: usize,
}

impl Default for RoadmapSettings {
    fn default() -> Self {
        Self {
            samples: 2000,
            radius: None,
            degree: 15.0,
            goal_configurations: 8,
        }
    }
}

impl RoadmapSettings {
    /// The connection radius for joints sampled from `ranges` (see [`radius`](Self::radius));
    /// a degenerate box (a locked joint) falls back to the radius of the box without it.
    pub fn radius_for<const N: usize>(&self, ranges: &[(f64, f64); N]) -> f64 {
        if let Some(radius) = self.radius {
            return radius;
        }
        let spans: Vec<f64> = ranges
            .iter()
            .map(|(lower, upper)| upper - lower)
            .filter(|&span| span > 0.0)
            .collect();
        let volume: f64 = spans.iter().product();
        let dimensions = spans.len().max(1);
        let n = dimensions as f64;
        let ball = PI.powf(n / 2.0) / gamma_half_integer(dimensions + 2);
        (self.degree * volume / (self.samples.max(1) as f64 * ball)).powf(1.0 / n)
    }
}

/// `Γ(k/2)` for an integer `k ≥ 1`.
fn gamma_half_integer(k: usize) -> f64 {
    if k == 1 {
        PI.sqrt()
    } else if k == 2 {
        1.0
    } else {
        (k as f64 / 2.0 - 1.0) * gamma_half_integer(k - 2)
    }
}

/// A joint-space plan of a spatial arm on a roadmap.
#[derive(Clone, Debug, PartialEq)]
pub struct SpatialJointPlan<const N: usize> {
    /// The configurations from the start to a goal configuration.
    pub joints: Vec<Joints<N>>,
    /// The Σ-length of the path, as the search minimised it.
    pub cost: f64,
    /// The search's statistics.
    pub stats: Stats,
    /// The roadmap's nodes (samples kept, the start and the goal configurations) and edges.
    pub roadmap: (usize, usize),
    /// The goal configurations the search could end at.
    pub goals: Vec<Joints<N>>,
    /// The least Σ-length of a straight motion from the start to one of `goals`, obstacles
    /// ignored: the best motion to the goal pose found (not certified: other configurations of
    /// the goal pose may be nearer).
    pub least_found: f64,
    /// A certified lower bound on the Σ-length of any motion to the goal pose:
    /// `c · sqrt(|Δp|² + θ²)` with `c` the constant of [`certified_constant`] at a rotation
    /// scale of 1 m/rad.
    pub certified_lower: f64,
    /// Configurations tested for collision while building the roadmap and searching it.
    pub collision_checks: u64,
}

/// Plans a spatial arm in joint space from the configuration `start` to any configuration of
/// the pose `goal`, on a Halton roadmap within the joint limits, among the obstacles of
/// `workspace` if any: A\*, LRA\* or LazySP (`settings.algorithm`) with the exact Σ-length of
/// each edge and its collision test deferred ([`RoadmapMetric`]), guided by
/// [`RoadmapDistance`] unless `settings.heuristic` is `none`.
///
/// # Errors
///
/// [`PlanError::Settings`] for a heuristic other than `none` and `certified` (the settings of
/// task-space plans, the metric, rule, IK policy and so on, do not apply and are ignored),
/// [`PlanError::SpatialQuery`] for a start outside the limits or colliding, or a goal with no
/// usable configuration,
/// [`PlanError::Roadmap`], [`PlanError::RoadmapSearch`] when no path is found.
pub fn plan_spatial_joint_space<const N: usize>(
    arm: &SpatialArm<N>,
    sigma: &Covariance<N>,
    workspace: Option<&SpatialWorkspace>,
    start: &Joints<N>,
    goal: &Isometry3<f64>,
    settings: &PlannerSettings,
    roadmap_settings: &RoadmapSettings,
) -> Result<SpatialJointPlan<N>, PlanError> {
    settings.check(N)?;
    spatial_only(settings)?;
    let ik = IkSettings::default();
    let checks = Cell::new(0_u64);
    let collides = |q: &Joints<N>| {
        checks.set(checks.get() + 1);
        workspace.is_some_and(|w| w.collision(arm, q).is_some())
    };
    let unusable = |endpoint, reason| {
        let pose = match endpoint {
            Endpoint::Start => arm.pose(start),
            Endpoint::Goal => *goal,
        };
        PlanError::SpatialQuery(SpatialQueryError::Unusable {
            endpoint,
            pose,
            reason,
        })
    };
    arm.check_limits(start)
        .map_err(|reason| unusable(Endpoint::Start, reason))?;
    if let Some(contact) = workspace.and_then(|w| w.collision(arm, start)) {
        return Err(unusable(Endpoint::Start, Unusable::Collision { contact }));
    }
    let mut ranges = [(0.0, 0.0); N];
    for (j, range) in ranges.iter_mut().enumerate() {
        *range = arm.sampling_range(j).ok_or(RoadmapError::InvalidRange {
            joint: j,
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
        })?;
    }
    let radius = roadmap_settings.radius_for(&ranges);
    let wraps = std::array::from_fn(|j| arm.turns_freely(j));
    let mut roadmap = Roadmap::halton(&ranges, roadmap_settings.samples, radius, wraps, |q| {
        !collides(q)
    })?;
    let start = &arm.wrapped(start);
    let start_node = roadmap.add(*start)?;
    let goals = goal_configurations(arm, sigma, start, goal, &roadmap, roadmap_settings, &ik)
        .map_err(|reason| unusable(Endpoint::Goal, reason))?;
    checks.set(checks.get() + u64::from(workspace.is_some()) * goals.len() as u64);
    let usable = usable_goals(arm, workspace, goals, &ik)
        .map_err(|reason| unusable(Endpoint::Goal, reason))?;
    let mut goal_nodes = Vec::with_capacity(usable.len());
    for q in &usable {
        goal_nodes.push(roadmap.add(*q)?);
    }
    let free = |a: &Joints<N>, b: &Joints<N>| {
        workspace.is_none_or(|w| {
            let (contact, checked) = w.motion_collision(arm, a, b);
            checks.set(checks.get() + u64::from(checked));
            contact.is_none()
        })
    };
    let metric = RoadmapMetric::new(&roadmap, sigma, free);
    let at_goal = |node: &RoadmapNode| goal_nodes.contains(node);
    let path = match (settings.algorithm, settings.heuristic) {
        (Algorithm::Dijkstra, _) | (_, HeuristicKind::Zero) => {
            run_search(&roadmap, metric, Zero, settings, &start_node, at_goal)
        }
        _ => {
            let heuristic = RoadmapDistance::new(&roadmap, sigma, &goal_nodes);
            run_search(&roadmap, metric, heuristic, settings, &start_node, at_goal)
        }
    }
    .map(|(path, _)| path)?;
    let least_found = usable
        .iter()
        .map(|q| sigma.norm(&arm.step(start, q)))
        .fold(f64::INFINITY, f64::min);
    let from = arm.pose(start);
    let distance = (goal.translation.vector - from.translation.vector).norm();
    let angle = goal.rotation.angle_to(&from.rotation);
    Ok(SpatialJointPlan {
        joints: path
            .states
            .iter()
            .map(|&node| *roadmap.configuration(node))
            .collect(),
        cost: path.cost,
        stats: path.stats,
        roadmap: (roadmap.len(), roadmap.edges()),
        goals: usable,
        least_found,
        certified_lower: certified_constant(arm, sigma, 1.0) * distance.hypot(angle),
        collision_checks: checks.get(),
    })
}

/// The configurations of `goals` that are usable nodes (well conditioned, within the limits,
/// free); `Err` with the first one's reason when none is.
fn usable_goals<const N: usize>(
    arm: &SpatialArm<N>,
    workspace: Option<&SpatialWorkspace>,
    goals: Vec<Joints<N>>,
    ik: &IkSettings,
) -> Result<Vec<Joints<N>>, Unusable> {
    let mut usable = Vec::with_capacity(goals.len());
    let mut refused = None;
    for q in goals {
        let verdict = arm.validate(&q, &arm.jacobian(&q), ik).and_then(|()| {
            match workspace.and_then(|w| w.collision(arm, &q)) {
                Some(contact) => Err(Unusable::Collision { contact }),
                None => Ok(()),
            }
        });
        match verdict {
            Ok(()) => usable.push(q),
            Err(reason) => refused = refused.or(Some(reason)),
        }
    }
    match (usable.is_empty(), refused) {
        (true, Some(reason)) => Err(reason),
        _ => Ok(usable),
    }
}

/// Configurations of `goal`: canonical IK from the start, then seeded IK from roadmap samples
/// spread through it; duplicates (within 1e-6 rad) dropped. `Err` with canonical IK's reason
/// when none is found.
fn goal_configurations<const N: usize>(
    arm: &SpatialArm<N>,
    sigma: &Covariance<N>,
    start: &Joints<N>,
    goal: &Isometry3<f64>,
    roadmap: &Roadmap<N>,
    settings: &RoadmapSettings,
    ik: &IkSettings,
) -> Result<Vec<Joints<N>>, Unusable> {
    let mut found: Vec<Joints<N>> = Vec::new();
    let mut keep = |q: Joints<N>| {
        if found.len() < settings.goal_configurations.max(1)
            && found.iter().all(|p| roadmap.distance(p, &q) > 1e-6)
        {
            found.push(q);
        }
    };
    let canonical = arm.solve_canonical(goal, start, sigma, ik);
    if let Ok(q) = canonical {
        keep(q);
    }
    let seeds = settings.goal_configurations.max(1);
    let stride = (roadmap.len() / seeds).max(1);
    for seed in roadmap.configurations().iter().step_by(stride) {
        if let Ok(q) = arm.solve_seeded(goal, seed, ik) {
            keep(q);
        }
    }
    match canonical {
        Err(reason) if found.is_empty() => Err(reason),
        _ => Ok(found),
    }
}
