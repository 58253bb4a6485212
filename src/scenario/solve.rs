//! Planning a [`Problem`] and what comes back.

use serde::Serialize;

use super::{MAX_LINKS, Problem};
use crate::kinematics::{Covariance, JointLimits, PlanarArm};
use crate::lattice::Se2Lattice;
use crate::planner::{ArmPlanner, PlanError, PlanReport, PlannerSettings};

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
/// [`Status`](crate::planner::Status)).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
#[expect(
    clippy::large_enum_variant,
    reason = "returned once per problem, and boxing would break `SolveError::Plan(PlanError::..)` patterns"
)]
pub enum SolveError {
    /// The arm, Σ, the lattice, the start or goal cannot be planned (out of reach, colliding,
    /// ...), or the settings do not fit together (LRA\* with the seeded policy, ...).
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The problem's arm has a number of links this build does not plan.
    #[error("an arm of {links} links: 3 to {MAX_LINKS} are supported")]
    Links {
        /// The links.
        links: usize,
    },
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

/// What planning a [`Problem`] found: the scenario's name, the [`PlanReport`] (status, path,
/// cost, statistics) and the settings used. Serialises to the JSON the `plan` example prints,
/// the report's keys at the top level.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Solution {
    /// The scenario's name.
    pub scenario: String,
    /// What the search found.
    #[serde(flatten)]
    pub plan: PlanReport,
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
        write!(f, "{}", self.plan)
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
    /// that finds no path or hits a limit is a [`Solution`] with its [`Status`](crate::planner::Status) and statistics.
    pub fn solve(&self, record_edges: bool) -> Result<Solution, SolveError> {
        with_links!(self.links.len(), N => self.solve_for::<N>(record_edges),
            Err(SolveError::Links { links: self.links.len() }))
    }

    /// The problem's planner for an arm of `N` links: the arm with its limits, Σ, the lattice,
    /// the posture, the obstacles and the settings, as [`solve`](Self::solve) plans with. Other
    /// programs (a peer planner, a search of your own) start from it to plan exactly this
    /// problem; [`ArmPlanner::prepare`] then gives its start configuration.
    ///
    /// # Errors
    ///
    /// [`SolveError::Links`] when the problem's arm does not have `N` links; [`SolveError::Plan`]
    /// for limits or a Σ that the arm refuses.
    pub fn planner<const N: usize>(&self) -> Result<ArmPlanner<N>, SolveError> {
        let links: [f64; N] = self
            .links
            .as_slice()
            .try_into()
            .map_err(|_| SolveError::Links {
                links: self.links.len(),
            })?;
        let mut arm = PlanarArm::new(links).map_err(PlanError::from)?;
        if let Some(limits) = &self.limits {
            let lower = std::array::from_fn(|i| limits[i][0]);
            let upper = std::array::from_fn(|i| limits[i][1]);
            arm = arm.with_limits(JointLimits::new(lower, upper).map_err(PlanError::from)?);
        }
        let sigma = Covariance::<N>::from_row_slice(&self.sigma).map_err(PlanError::from)?;
        Ok(ArmPlanner::with_covariance(arm, sigma)?
            .resolution(self.resolution)
            .headings(self.headings)
            .bounds(self.x, self.y)
            .posture(std::array::from_fn(|i| self.posture[i]))
            .obstacles(self.workspace.clone())
            .settings(self.planning))
    }

    fn solve_for<const N: usize>(&self, record_edges: bool) -> Result<Solution, SolveError> {
        let query = self
            .planner::<N>()?
            .recording_edges(record_edges)
            .prepare(self.start, self.goal)?;
        let plan = query.plan_report()?;
        let lattice = query.nodes.lattice();
        let evaluated_edges = query
            .nodes
            .evaluated_edges()
            .iter()
            .map(|edge| EdgeRow {
                from: lattice.coords(edge.from),
                to: lattice.coords(edge.to),
                cost: edge.cost,
            })
            .collect();
        Ok(Solution {
            scenario: self.name.clone(),
            plan,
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
