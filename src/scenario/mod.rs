//! Scenario files: an arm, its workspace, a query and planner settings in TOML, planned without
//! writing Rust.
//!
//! [`Problem::load`] reads and checks a file; [`Problem::solve`] plans it and returns a
//! [`Solution`] (JSON with serde, an SVG with [`render::workspace_figure`](crate::render::workspace_figure),
//! the evaluated edges as CSV). The `plan` example is the command line over these. The folder
//! `scenarios/` holds the paper's scenarios and some with obstacles.
//!
//! # The file
//!
//! Lengths are in metres, **angles in degrees**, Σ in rad². Every table rejects keys it does not
//! know. Only `[arm]`, `[sigma]`, `[lattice]`, `[start]` and `[goal]` are required:
//!
//! ```toml
//! name = "narrow passage"          # optional; defaults to the file's path
//!
//! [arm]
//! links = [1.0, 0.8, 0.6]          # 3 to 8 links, each > 0
//! limits = [[-180, 180], [-150, 150], [-150, 150]]   # optional, per joint
//! posture = [0, 60, 0]             # optional: the IK seed of the start configuration
//!
//! [sigma]                          # one of the two:
//! std_devs = [1.0, 0.5, 0.25]      # Σ = diag(std_devs²)
//! # matrix = [[1, 0, 0], [0, 0.25, 0], [0, 0, 0.0625]]   # symmetric positive definite
//!
//! [lattice]
//! resolution = 0.1                 # the step h, > 0
//! headings = 4                     # optional, 1 to 360
//! x = [-2.4, 2.4]                  # optional bounds; default [-reach, reach]
//! y = [-2.4, 2.4]                  # (the lattice is anchored at the start pose)
//!
//! [start]
//! x = 1.2
//! y = 1.0
//! phi = 90
//!
//! [goal]                           # planned to the lattice point nearest it
//! x = -1.2
//! y = 1.0
//! phi = 90
//!
//! [[obstacles]]
//! circle = { center = [0.0, 2.0], radius = 0.3 }
//! [[obstacles]]
//! box = { center = [0.0, -1.0], size = [0.4, 1.0], angle = 30 }   # angle optional
//! [[obstacles]]
//! polygon = { vertices = [[1.5, -1.5], [2.0, -1.5], [1.8, -1.0]] } # convex
//!
//! [collision]                      # optional
//! thickness = 0.05                 # link diameter, >= 0
//! resolution = 0.05                # checking resolution along edges, >= 1e-4
//! self_collision = true
//!
//! [planner]                        # optional; these are the defaults
//! algorithm = "astar"              # dijkstra | astar | lra | ara | focal | bidijkstra | nba | lpa
//!                                  # (or astar:W, lra:N, lra:inf, ara:E, focal:W)
//! lookahead = 1                    # lra only: an integer >= 1, or "inf"
//! weight = 1.0                     # astar only: >= 1, weighted A*
//! metric = "covariant"             # covariant (M) | mstar (M*) | euclidean
//! rule = "trapezoid"               # left | trapezoid | midpoint | gl2 | chord
//! ik = "canonical"                 # canonical | seeded
//! heuristic = "certified"          # certified | joint-distance | straight-line | none
//! heading_scale = 1.0              # euclidean metric: metres per radian, > 0
//! space = "task"                   # task (the SE(2) lattice) | joint (the joint lattice)
//! joint_steps = 64                 # joint space: angles a turn per joint, 4 to 4096
//! shortcut = true                  # joint space: shorten the path after the search
//! anytime = false                  # joint space: coarse to fine, best so far, within time_limit
//! classes = 1                      # task space: configuration classes a cell, 1 to 16
//! # max_expansions = 1000000       # optional limits
//! # time_limit = 10.0              # seconds
//! ```
//!
//! # Errors
//!
//! A [`ScenarioError`] names the file, the line and the key, and for a value out of range the
//! allowed range: `scenarios/x.toml:14: `lattice.resolution` = -0.1 is out of range: it must
//! be finite and > 0`.
//!
//! # Example
//!
//! ```
//! use covplan::scenario::Problem;
//!
//! fn main() -> Result<(), Box<dyn std::error::Error>> {
//!     let problem = Problem::load("scenarios/three-link.toml")?;
//!     let solution = problem.solve(false)?;
//!     assert!(solution.plan.solved);
//!     assert_eq!(solution.plan.path[0].cell, solution.plan.start_cell);
//!     println!("{solution}");
//!     Ok(())
//! }
//! ```

/// A key path from literals: `path!["lattice", "resolution"]`, `path!["obstacles", 2usize]`.
macro_rules! path {
    ($($step:expr),* $(,)?) => { [$(Step::from($step)),*] };
}

mod error;
mod format;
mod solve;
#[cfg(feature = "spatial")]
mod spatial;
mod validate;

use std::io::Read as _;
use std::path::Path;

pub use error::{Location, ScenarioError};
use format::File;
pub use solve::{EdgeRow, SettingsReport, Solution, SolveError};
#[cfg(feature = "spatial")]
pub use spatial::{SpatialProblem, SpatialScenario, SpatialSolution, SpatialWaypoint};
use validate::Reader;

use crate::collision::Workspace;
use crate::kinematics::Pose;
use crate::planner::PlannerSettings;

/// The most links a scenario's arm may have (arms are sized at compile time; these are the
/// sizes compiled in).
pub const MAX_LINKS: usize = 8;

/// The largest scenario file read, bytes (1 MiB: tens of thousands of obstacles).
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// The most cells a scenario's lattice may have: the node table takes a few hundred bytes a
/// cell, allocated up front.
pub const MAX_CELLS: u64 = 2_000_000;

/// The finest collision resolution a scenario may ask for, metres: an edge is checked at
/// about its sweep length over the resolution configurations.
pub const MIN_COLLISION_RESOLUTION: f64 = 1e-4;

/// The finest collision resolution as a fraction of the arm's reach, so that no edge needs
/// more than a few million checks (a move sweeps at most `2π · N · reach`).
pub const MIN_RELATIVE_RESOLUTION: f64 = 1e-5;

/// A file's text, read through a cap of [`MAX_FILE_BYTES`] + 1 bytes (so that a larger file is
/// refused as too large) rather than trusting its size, which a pipe or device reports as 0.
fn read_capped(path: &Path) -> std::io::Result<String> {
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|opened| opened.take(MAX_FILE_BYTES + 1).read_to_string(&mut text))?;
    Ok(text)
}

/// Whether a scenario file's text describes a spatial arm (its `[arm]` has `model`, `dh` or
/// `urdf`) rather than a planar one (`links`): which of [`Problem`] and `SpatialScenario`
/// (feature `spatial`) reads it. `false` for text that is not TOML, which [`Problem`] then
/// reports.
pub fn is_spatial(text: &str) -> bool {
    text.parse::<toml::Table>().is_ok_and(|file| {
        file.get("arm")
            .and_then(toml::Value::as_table)
            .is_some_and(|arm| {
                ["model", "dh", "urdf"]
                    .iter()
                    .any(|key| arm.contains_key(*key))
            })
    })
}

/// The scenario files (`*.toml`) in `folder`, in name order.
///
/// # Errors
///
/// The I/O error when the folder cannot be read.
pub fn files_in(folder: &Path) -> std::io::Result<Vec<std::path::PathBuf>> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(folder)? {
        let path = entry?.path();
        if path.extension().is_some_and(|e| e == "toml") {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// A planning problem read from a scenario file and checked: an arm, Σ, a lattice, obstacles, a
/// query and planner settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    name: String,
    links: Vec<f64>,
    /// Per joint, radians.
    limits: Option<Vec<[f64; 2]>>,
    /// Radians.
    posture: Vec<f64>,
    /// Row-major, `N × N`.
    sigma: Vec<f64>,
    resolution: f64,
    headings: u32,
    x: [f64; 2],
    y: [f64; 2],
    start: Pose,
    goal: Pose,
    workspace: Workspace,
    /// The planner settings; override them freely before [`solve`](Self::solve).
    pub planning: PlannerSettings,
}

impl Problem {
    /// Reads and checks the scenario file at `path`.
    ///
    /// # Errors
    ///
    /// [`ScenarioError`] naming the file, line and key.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let read = |source| ScenarioError::Read {
            file: file.clone(),
            source,
        };
        // Refused before it is parsed: a huge file would take seconds and gigabytes.
        let text = read_capped(path).map_err(read)?;
        Self::from_toml(&text, &file)
    }

    /// Parses and checks a scenario from `text`; `origin` names it in errors, and is its name
    /// if the file gives none.
    ///
    /// # Errors
    ///
    /// [`ScenarioError`] naming `origin`, the line and the key.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let reader = Reader { text, origin };
        if is_spatial(text) {
            return Err(reader.invalid(
                &[format::Step::from("arm")],
                "this is a spatial scenario (its arm has `model`, `dh` or `urdf`, a planar one \
                 `links`): read it with `SpatialScenario` (feature `spatial`)",
            ));
        }
        let file: File = reader.parse()?;
        reader.check(&file)
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The link lengths.
    pub fn links(&self) -> &[f64] {
        &self.links
    }

    /// The joint limits, radians, if any.
    pub fn limits(&self) -> Option<&[[f64; 2]]> {
        self.limits.as_deref()
    }

    /// The posture inverse kinematics starts from to find the start configuration, radians.
    pub fn posture(&self) -> &[f64] {
        &self.posture
    }

    /// Σ, row-major.
    pub fn sigma(&self) -> &[f64] {
        &self.sigma
    }

    /// The lattice step, its number of headings and its bounds.
    pub fn lattice_spec(&self) -> (f64, u32, [f64; 2], [f64; 2]) {
        (self.resolution, self.headings, self.x, self.y)
    }

    /// The start pose (radians).
    pub fn start(&self) -> Pose {
        self.start
    }

    /// The goal pose as given (the lattice point nearest it is planned to).
    pub fn goal(&self) -> Pose {
        self.goal
    }

    /// The obstacles and collision model.
    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }
}
