//! Planning a [`Problem`] and what comes back.

use serde::Serialize;

use super::{MAX_LINKS, Problem};
use crate::kinematics::{
    Covariance, CovarianceError, JointLimits, Joints, KinematicsError, PlanarArm,
};
use crate::lattice::{Se2Cell, Se2Error, Se2Lattice};
use crate::metric::{ArmNodes, ArmStats};
use crate::planner::{ArmPlanner, PlanError, PlannerSettings, SnappedGoal};
use crate::search::{SearchError, Stats};

/// Runs `$body` with the const `$n` set to the run-time link count `$links` (3 to
/// [`MAX_LINKS`]); `$otherwise` for any other count.
macro_rules! with_links {
    ($links:expr, $n:ident => $body:expr, $otherwise:expr) => {
        match $links {
            3 => {
                const $n: usize = 3;
                $body
            }
            4 => {
                const $n: usize = 4;
                $body
            }
            5 => {
                const $n: usize = 5;
                $body
            }
            6 => {
                const $n: usize = 6;
                $body
            }
            7 => {
                const $n: usize = 7;
                $body
            }
            8 => {
                const $n: usize = 8;
                $body
            }
            _ => $otherwise,
        }
    };
}
const _: () = assert!(MAX_LINKS == 8, "with_links! covers 3 to 8 links");

/// Checks a row-major `n × n` Σ as [`Covariance::new`] does.
pub(super) fn check_covariance(entries: &[f64], n: usize) -> Result<(), String> {
    with_links!(n, N => Covariance::<N>::from_row_slice(entries).map(|_| ()).map_err(|e| e.to_string()),
        Err(format!("an arm has 3 to {MAX_LINKS} links")))
}

/// Why a problem could not be planned (a search that finds no path is not an error: see
/// [`Status`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    /// The arm or its limits.
    #[error("the arm: {0}")]
    Kinematics(#[from] KinematicsError),
    /// Σ.
    #[error("sigma: {0}")]
    Covariance(#[from] CovarianceError),
    /// The lattice could not be built, or the goal lies outside it.
    #[error("the lattice: {0}")]
    Lattice(#[from] Se2Error),
    /// The start or goal is not usable (out of reach, colliding, ...), or the settings do not
    /// fit together (LRA\* with the seeded policy, ...).
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The problem's arm has a number of links this build does not plan.
    #[error("an arm of {links} links: 3 to {MAX_LINKS} are supported")]
    Links {
        /// The links.
        links: usize,
    },
}

/// How a search ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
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

/// A node of a path.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Waypoint {
    /// Position, metres.
    pub x: f64,
    /// Position, metres.
    pub y: f64,
    /// Heading, radians.
    pub phi: f64,
    /// The lattice cell `[i, j, k]`.
    pub cell: [u32; 3],
    /// The arm's configuration, radians.
    pub q: Vec<f64>,
    /// The base, the joints and the end effector at `q` (for drawing).
    #[serde(skip)]
    pub joints: Vec<[f64; 2]>,
}

/// An edge whose true cost the search evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EdgeRow {
    /// Its source `[i, j, k]`.
    pub from: [u32; 3],
    /// Its target.
    pub to: [u32; 3],
    /// Its cost; `None` when it is not traversable.
    pub cost: Option<f64>,
}

/// The settings a solution was planned with: the planner's, as a `[planner]` table writes them,
/// and the lattice's and workspace's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SettingsReport {
    /// The planner settings.
    #[serde(flatten)]
    pub planner: PlannerSettings,
    /// The lattice step.
    pub lattice_resolution: f64,
    /// Its headings.
    pub headings: u32,
    /// Its size `[nx, ny, headings]`.
    pub lattice_size: [u32; 3],
    /// The number of obstacles.
    pub obstacles: usize,
    /// The links' thickness.
    pub thickness: f64,
    /// The collision-checking resolution along edges.
    pub collision_resolution: f64,
    /// Whether links are tested against each other.
    pub self_collision: bool,
}

/// What planning a [`Problem`] found: the path (if any), its cost, the statistics and the
/// settings used. Serialises to the JSON the `plan` example prints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Solution {
    /// The scenario's name.
    pub scenario: String,
    /// Whether a path was found.
    pub solved: bool,
    /// How the search ended.
    pub status: Status,
    /// The path's cost, when solved.
    pub cost: Option<f64>,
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
    /// The arm's work: nodes solved, IK calls, collision checks.
    pub arm_stats: ArmStats,
    /// The settings used.
    pub settings: SettingsReport,
    /// The edges whose true cost the search evaluated, in the order it evaluated them, when
    /// asked for; an edge evaluated twice (route-dependent costs) appears twice.
    #[serde(skip)]
    pub evaluated_edges: Vec<EdgeRow>,
}

/// What the `plan` command prints: the scenario, the settings, the lattice, the result and the
/// work done.
impl std::fmt::Display for Solution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = &self.settings;
        writeln!(f, "scenario   {}", self.scenario)?;
        writeln!(f, "planner    {}", s.planner)?;
        writeln!(
            f,
            "lattice    {} × {} × {} at h = {}; {} obstacles, links {} thick, checked every {} m",
            s.lattice_size[0],
            s.lattice_size[1],
            s.lattice_size[2],
            s.lattice_resolution,
            s.obstacles,
            s.thickness,
            s.collision_resolution
        )?;
        if let Some(snapped) = &self.snapped_goal {
            writeln!(f, "note       {snapped}")?;
        }
        match self.cost {
            Some(cost) => writeln!(
                f,
                "result     solved: cost {cost:.6}, {} edges",
                self.path.len().saturating_sub(1)
            )?,
            None => writeln!(f, "result     not solved: {:?}", self.status)?,
        }
        let (st, arm) = (&self.stats, &self.arm_stats);
        writeln!(
            f,
            "search     {:.3} s; {} expansions, {} edge evaluations, {} heap pushes",
            st.elapsed.as_secs_f64(),
            st.expansions,
            st.edge_evaluations,
            st.heap_pushes
        )?;
        write!(
            f,
            "metric     {} nodes solved ({:.3} s), {} IK calls, {} configurations checked for \
             collision ({:.3} s), {} edges collide",
            arm.metric.node_computations,
            arm.metric.evaluation_time.as_secs_f64(),
            arm.ik_calls,
            arm.collision_checks,
            arm.collision_time.as_secs_f64(),
            arm.colliding_edges
        )
    }
}

impl Solution {
    /// [`evaluated_edges`](Self::evaluated_edges) as CSV, a header and a row per edge:
    /// `from_i,from_j,from_k,to_i,to_j,to_k,cost`, the cost empty for an edge that is not
    /// traversable, numbers printed so that they read back exactly.
    pub fn edges_csv(&self) -> String {
        use std::fmt::Write as _;
        let mut csv = String::from("from_i,from_j,from_k,to_i,to_j,to_k,cost\n");
        for edge in &self.evaluated_edges {
            let [fi, fj, fk] = edge.from;
            let [ti, tj, tk] = edge.to;
            let cost = edge.cost.map(|c| c.to_string()).unwrap_or_default();
            let _ = writeln!(csv, "{fi},{fj},{fk},{ti},{tj},{tk},{cost}");
        }
        csv
    }
}

impl Problem {
    /// Plans the problem with its [`planning`](Self::planning) settings, recording the edges
    /// evaluated when `record_edges` is set.
    ///
    /// The start configuration is canonical inverse kinematics of the start pose from the
    /// posture; the lattice is anchored at the start and covers the bounds; the goal planned to
    /// is the lattice point nearest the goal given.
    ///
    /// # Errors
    ///
    /// [`SolveError`] when the problem cannot be searched (a start or goal that is out of
    /// reach, colliding or outside the joint limits, settings that do not fit together). A search
    /// that finds no path or hits a limit is a [`Solution`] with its [`Status`] and statistics.
    pub fn solve(&self, record_edges: bool) -> Result<Solution, SolveError> {
        with_links!(self.links.len(), N => self.solve_for::<N>(record_edges),
            Err(SolveError::Links { links: self.links.len() }))
    }

    fn solve_for<const N: usize>(&self, record_edges: bool) -> Result<Solution, SolveError> {
        let links: [f64; N] = self
            .links
            .as_slice()
            .try_into()
            .map_err(|_| SolveError::Links {
                links: self.links.len(),
            })?;
        let mut arm = PlanarArm::new(links)?;
        if let Some(limits) = &self.limits {
            let lower = std::array::from_fn(|i| limits[i][0]);
            let upper = std::array::from_fn(|i| limits[i][1]);
            arm = arm.with_limits(JointLimits::new(lower, upper)?);
        }
        let sigma = Covariance::<N>::from_row_slice(&self.sigma)?;
        let query = ArmPlanner::with_covariance(arm, sigma)?
            .resolution(self.resolution)
            .headings(self.headings)
            .bounds(self.x, self.y)
            .posture(std::array::from_fn(|i| self.posture[i]))
            .obstacles(self.workspace.clone())
            .settings(self.planning)
            .recording_edges(record_edges)
            .prepare(self.start, self.goal)?;
        let found = query.plan(&self.planning);
        let nodes = &query.nodes;
        let lattice = nodes.lattice();
        let evaluated_edges = nodes
            .evaluated_edges()
            .iter()
            .map(|edge| EdgeRow {
                from: lattice.coords(edge.from),
                to: lattice.coords(edge.to),
                cost: edge.cost,
            })
            .collect();
        let (status, cost, path, stats) = match found {
            Ok(plan) => {
                let path = plan
                    .cells
                    .iter()
                    .zip(&plan.joints)
                    .map(|(&cell, q)| waypoint(nodes, cell, q))
                    .collect();
                (Status::Solved, Some(plan.cost), path, plan.stats)
            }
            Err(PlanError::Search(SearchError::NoPath { stats })) => {
                (Status::NoPath, None, Vec::new(), stats)
            }
            Err(PlanError::Search(SearchError::ExpansionLimit { stats, .. })) => {
                (Status::ExpansionLimit, None, Vec::new(), stats)
            }
            Err(PlanError::Search(SearchError::TimeLimit { stats, .. })) => {
                (Status::TimeLimit, None, Vec::new(), stats)
            }
            Err(error) => return Err(SolveError::Plan(error)),
        };
        Ok(Solution {
            scenario: self.name.clone(),
            solved: status == Status::Solved,
            status,
            cost,
            start_cell: lattice.coords(lattice.cell_at(&query.start)?),
            goal_cell: lattice.coords(lattice.cell_at(&query.planned_goal)?),
            snapped_goal: query.snapped_goal(),
            path,
            stats,
            arm_stats: nodes.stats(),
            settings: self.report(lattice),
            evaluated_edges,
        })
    }

    fn report(&self, lattice: &Se2Lattice) -> SettingsReport {
        let [nx, ny, _] = lattice.size();
        SettingsReport {
            planner: self.planning,
            lattice_resolution: lattice.resolution(),
            headings: lattice.headings(),
            lattice_size: [nx, ny, lattice.headings()],
            obstacles: self.workspace.obstacles().len(),
            thickness: self.workspace.thickness(),
            collision_resolution: self.workspace.resolution(),
            self_collision: self.workspace.self_collision(),
        }
    }
}

fn waypoint<const N: usize>(nodes: &ArmNodes<N>, cell: Se2Cell, q: &Joints<N>) -> Waypoint {
    let pose = nodes.lattice().pose(cell);
    Waypoint {
        x: pose.x,
        y: pose.y,
        phi: pose.phi,
        cell: nodes.lattice().coords(cell),
        q: q.iter().copied().collect(),
        joints: nodes.arm().joint_positions(q),
    }
}
