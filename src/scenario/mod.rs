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
//! algorithm = "astar"              # dijkstra | astar | lra
//! lookahead = 1                    # lra only: an integer >= 1, or "inf"
//! weight = 1.0                     # astar only: >= 1, weighted A*
//! metric = "covariant"             # covariant (M) | mstar (M*) | euclidean
//! rule = "trapezoid"               # left | trapezoid | midpoint | gl2 | chord
//! ik = "canonical"                 # canonical | seeded
//! heuristic = "certified"          # certified | joint-distance | straight-line | none
//! heading_scale = 1.0              # euclidean metric: metres per radian, > 0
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
//! let problem = Problem::load("scenarios/three-link.toml")?;
//! let solution = problem.solve(false)?;
//! assert!(solution.solved);
//! assert_eq!(solution.path.first().unwrap().cell, solution.start_cell);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod file;
mod solve;

use std::path::Path;

use file::{File, ObstacleFile, Step, dotted, key_on_line, line_and_column, offset_of};
pub use solve::{EdgeRow, SettingsReport, Solution, SolveError, Status, Waypoint};

use crate::collision::{CollisionError, DEFAULT_RESOLUTION, Obstacle, Workspace};
use crate::kinematics::Pose;
use crate::planner::{PlannerSettings, SettingsError, shown};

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

/// Where in a scenario file something is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file (or the origin given to [`Problem::from_toml`]).
    pub file: String,
    /// The line, from 1, when known.
    pub line: Option<usize>,
    /// The key, dotted with array indices: `obstacles[2].circle.radius`.
    pub key: String,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}", self.file)?,
            None => write!(f, "{}", self.file)?,
        }
        if !self.key.is_empty() {
            write!(f, ": `{}`", self.key)?;
        }
        Ok(())
    }
}

/// What is wrong with a scenario file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{file}: cannot read it: {source}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{file}:{line}:{column}: {}not valid TOML: {message}", key.as_ref().map(|k| format!("`{k}`: ")).unwrap_or_default())]
    Syntax {
        /// The file.
        file: String,
        /// The line, from 1.
        line: usize,
        /// The column, from 1.
        column: usize,
        /// The key being written on that line, with its table (`goal.phi`), when it has one.
        key: Option<String>,
        /// The parser's message.
        message: String,
    },
    /// A key that is unknown, missing, of the wrong type, or a value that is not allowed.
    #[error("{at}: {message}")]
    Invalid {
        /// Where.
        at: Location,
        /// What is wrong and what to write instead.
        message: String,
    },
    /// The file is larger than any scenario needs ([`MAX_FILE_BYTES`]).
    #[error(
        "{file}: {bytes} bytes, more than the {limit} a scenario file may have: a scenario is \
         an arm, a lattice, a query and obstacles, a few kilobytes"
    )]
    TooLarge {
        /// The file.
        file: String,
        /// Its size.
        bytes: u64,
        /// The largest size read.
        limit: u64,
    },
    /// A number outside its allowed range.
    #[error("{at} = {value} is out of range: {allowed}")]
    OutOfRange {
        /// Where.
        at: Location,
        /// The value given.
        value: String,
        /// The allowed range.
        allowed: String,
    },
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
        // Refused before it is read: a huge file would take seconds and gigabytes to parse.
        let bytes = std::fs::metadata(path).map_err(read)?.len();
        if bytes > MAX_FILE_BYTES {
            return Err(ScenarioError::TooLarge {
                file,
                bytes,
                limit: MAX_FILE_BYTES,
            });
        }
        let text = std::fs::read_to_string(path).map_err(read)?;
        Self::from_toml(&text, &file)
    }

    /// Parses and checks a scenario from `text`; `origin` names it in errors, and is its name
    /// if the file gives none.
    ///
    /// # Errors
    ///
    /// [`ScenarioError`] naming `origin`, the line and the key.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        if text.len() as u64 > MAX_FILE_BYTES {
            return Err(ScenarioError::TooLarge {
                file: origin.to_owned(),
                bytes: text.len() as u64,
                limit: MAX_FILE_BYTES,
            });
        }
        let reader = Reader { text, origin };
        let deserializer =
            toml::Deserializer::parse(text).map_err(|error| reader.syntax(&error))?;
        let file: File =
            serde_path_to_error::deserialize(deserializer).map_err(|error| reader.shape(&error))?;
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

/// Checks a parsed file against the text it came from, so that errors can name lines.
struct Reader<'t> {
    text: &'t str,
    origin: &'t str,
}

/// A key path from literals: `path!["lattice", "resolution"]`, `path!["obstacles", 2usize]`.
macro_rules! path {
    ($($step:expr),* $(,)?) => { [$(Step::from($step)),*] };
}

impl From<&str> for Step {
    fn from(key: &str) -> Self {
        Self::Key(key.to_owned())
    }
}

impl From<usize> for Step {
    fn from(index: usize) -> Self {
        Self::Index(index)
    }
}

impl Reader<'_> {
    fn at(&self, path: &[Step]) -> Location {
        Location {
            file: self.origin.to_owned(),
            line: offset_of(self.text, path).map(|offset| line_and_column(self.text, offset).0),
            key: dotted(path),
        }
    }

    fn invalid(&self, path: &[Step], message: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            at: self.at(path),
            message: message.into(),
        }
    }

    fn out_of_range(
        &self,
        path: &[Step],
        value: impl std::fmt::Display,
        allowed: &str,
    ) -> ScenarioError {
        ScenarioError::OutOfRange {
            at: self.at(path),
            value: value.to_string(),
            allowed: allowed.to_owned(),
        }
    }

    fn syntax(&self, error: &toml::de::Error) -> ScenarioError {
        let (line, column) = line_and_column(self.text, error.span().map_or(0, |s| s.start));
        ScenarioError::Syntax {
            file: self.origin.to_owned(),
            line,
            column,
            key: key_on_line(self.text, line),
            message: error.message().trim().to_owned(),
        }
    }

    /// An error of the file's shape: an unknown, missing or mistyped key.
    fn shape(&self, error: &serde_path_to_error::Error<toml::de::Error>) -> ScenarioError {
        let path: Vec<Step> = error
            .path()
            .iter()
            .filter_map(|segment| match segment {
                serde_path_to_error::Segment::Seq { index } => Some(Step::Index(*index)),
                serde_path_to_error::Segment::Map { key } => Some(Step::Key(key.clone())),
                serde_path_to_error::Segment::Enum { variant } => Some(Step::Key(variant.clone())),
                serde_path_to_error::Segment::Unknown => None,
            })
            .collect();
        let mut at = self.at(&path);
        // The parser knows where a mistyped value or an unknown key is; trust it over the path.
        if let Some(span) = error.inner().span() {
            at.line = Some(line_and_column(self.text, span.start).0);
        }
        ScenarioError::Invalid {
            at,
            message: error.inner().message().trim().to_owned(),
        }
    }

    /// Checks every value of `file` and builds the problem.
    fn check(&self, file: &File) -> Result<Problem, ScenarioError> {
        let n = file.arm.links.len();
        if !(3..=MAX_LINKS).contains(&n) {
            return Err(self.out_of_range(
                &path!["arm", "links"],
                format!("{n} links"),
                &format!(
                    "an arm has 3 to {MAX_LINKS} links: the lattice plans x, y and the heading, \
                     which an arm of fewer than 3 links cannot choose"
                ),
            ));
        }
        for (i, &length) in file.arm.links.iter().enumerate() {
            self.positive(&path!["arm", "links", i], length)?;
        }
        let reach: f64 = file.arm.links.iter().sum();
        let limits = match &file.arm.limits {
            None => None,
            Some(limits) => {
                self.per_joint(&path!["arm", "limits"], limits.len(), n)?;
                for (i, &[lower, upper]) in limits.iter().enumerate() {
                    if !(-180.0..=180.0).contains(&lower)
                        || !(-180.0..=180.0).contains(&upper)
                        || lower > upper
                    {
                        return Err(self.out_of_range(
                            &path!["arm", "limits", i],
                            format!("[{}, {}]", shown(lower), shown(upper)),
                            "limits are [lower, upper] degrees with -180 <= lower <= upper <= 180",
                        ));
                    }
                }
                Some(limits.iter().map(|l| l.map(f64::to_radians)).collect())
            }
        };
        let posture = match &file.arm.posture {
            None => vec![0.0; n],
            Some(posture) => {
                self.per_joint(&path!["arm", "posture"], posture.len(), n)?;
                for (i, &angle) in posture.iter().enumerate() {
                    self.finite(&path!["arm", "posture", i], angle)?;
                }
                posture.iter().map(|a| a.to_radians()).collect()
            }
        };
        let sigma = self.sigma(file, n)?;

        let lattice = &file.lattice;
        self.positive(&path!["lattice", "resolution"], lattice.resolution)?;
        let headings = match lattice.headings {
            None => 4,
            Some(k) if (1..=360).contains(&k) => k as u32,
            Some(k) => {
                return Err(self.out_of_range(
                    &path!["lattice", "headings"],
                    k,
                    "an integer from 1 to 360",
                ));
            }
        };
        let bounds = |key: &str, given: Option<[f64; 2]>| match given {
            None => Ok([-reach, reach]),
            Some([lo, hi]) if lo.is_finite() && hi.is_finite() && lo < hi => Ok([lo, hi]),
            Some([lo, hi]) => Err(self.out_of_range(
                &path!["lattice", key],
                format!("[{}, {}]", shown(lo), shown(hi)),
                "bounds are [low, high] with finite low < high",
            )),
        };
        let (x, y) = (bounds("x", lattice.x)?, bounds("y", lattice.y)?);
        let cells = ((x[1] - x[0]) / lattice.resolution + 1.0)
            * ((y[1] - y[0]) / lattice.resolution + 1.0)
            * f64::from(headings);
        if cells > MAX_CELLS as f64 {
            return Err(self.out_of_range(
                &path!["lattice", "resolution"],
                shown(lattice.resolution),
                &format!(
                    "the lattice would have {cells:.3e} cells, at most {MAX_CELLS} are allowed: \
                     raise the resolution, lower the headings or narrow the bounds"
                ),
            ));
        }
        let start = self.pose("start", &file.start)?;
        let goal = self.pose("goal", &file.goal)?;
        let workspace = self.workspace(file)?;
        let planning = self.planning(file, n)?;
        Ok(Problem {
            name: file.name.clone().unwrap_or_else(|| self.origin.to_owned()),
            links: file.arm.links.clone(),
            limits,
            posture,
            sigma,
            resolution: lattice.resolution,
            headings,
            x,
            y,
            start,
            goal,
            workspace,
            planning,
        })
    }

    fn finite(&self, path: &[Step], value: f64) -> Result<(), ScenarioError> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(self.out_of_range(path, shown(value), "it must be finite"))
        }
    }

    fn positive(&self, path: &[Step], value: f64) -> Result<(), ScenarioError> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(self.out_of_range(path, shown(value), "it must be finite and > 0"))
        }
    }

    fn per_joint(&self, path: &[Step], len: usize, n: usize) -> Result<(), ScenarioError> {
        if len == n {
            Ok(())
        } else {
            Err(self.invalid(
                path,
                format!("{len} entries given, the arm has {n} links: give one per joint"),
            ))
        }
    }

    fn pose(&self, key: &str, pose: &file::PoseFile) -> Result<Pose, ScenarioError> {
        self.finite(&path![key, "x"], pose.x)?;
        self.finite(&path![key, "y"], pose.y)?;
        self.finite(&path![key, "phi"], pose.phi)?;
        Ok(Pose::new(pose.x, pose.y, pose.phi.to_radians()))
    }

    /// Σ, row-major, checked symmetric positive definite.
    fn sigma(&self, file: &File, n: usize) -> Result<Vec<f64>, ScenarioError> {
        let entries = match (&file.sigma.std_devs, &file.sigma.matrix) {
            (Some(std_devs), None) => {
                self.per_joint(&path!["sigma", "std_devs"], std_devs.len(), n)?;
                let mut entries = vec![0.0; n * n];
                for (i, &s) in std_devs.iter().enumerate() {
                    self.positive(&path!["sigma", "std_devs", i], s)?;
                    entries[i * n + i] = s * s;
                }
                entries
            }
            (None, Some(matrix)) => {
                self.per_joint(&path!["sigma", "matrix"], matrix.len(), n)?;
                for (i, row) in matrix.iter().enumerate() {
                    self.per_joint(&path!["sigma", "matrix", i], row.len(), n)?;
                    for (j, &value) in row.iter().enumerate() {
                        self.finite(&path!["sigma", "matrix", i, j], value)?;
                    }
                }
                matrix.concat()
            }
            _ => {
                return Err(self.invalid(
                    &path!["sigma"],
                    "give exactly one of `std_devs` (a list) and `matrix` (a list of rows)",
                ));
            }
        };
        if let Err(error) = solve::check_covariance(&entries, n) {
            return Err(self.invalid(&path!["sigma"], error));
        }
        Ok(entries)
    }

    fn workspace(&self, file: &File) -> Result<Workspace, ScenarioError> {
        let obstacles = file
            .obstacles
            .iter()
            .map(|obstacle| match obstacle {
                ObstacleFile::Circle { center, radius } => Obstacle::Circle {
                    center: *center,
                    radius: *radius,
                },
                ObstacleFile::Box {
                    center,
                    size,
                    angle,
                } => Obstacle::Box {
                    center: *center,
                    size: *size,
                    angle: angle.to_radians(),
                },
                ObstacleFile::Polygon { vertices } => Obstacle::Polygon {
                    vertices: vertices.clone(),
                },
            })
            .collect();
        let collision = &file.collision;
        let resolution = collision.resolution.unwrap_or(DEFAULT_RESOLUTION);
        let reach: f64 = file.arm.links.iter().sum();
        let finest = MIN_COLLISION_RESOLUTION.max(reach * MIN_RELATIVE_RESOLUTION);
        if resolution < finest {
            return Err(self.out_of_range(
                &path!["collision", "resolution"],
                shown(resolution),
                &format!(
                    "metres, at least {finest:e} ({MIN_COLLISION_RESOLUTION} m, and \
                     {MIN_RELATIVE_RESOLUTION} of the arm's reach)"
                ),
            ));
        }
        let obstacle_error = |error: CollisionError| match error {
            CollisionError::NonFinite { obstacle }
            | CollisionError::NonPositiveSize { obstacle, .. }
            | CollisionError::NotConvex { obstacle, .. } => {
                self.invalid(&path!["obstacles", obstacle], error.to_string())
            }
            CollisionError::InvalidThickness { value } => self.out_of_range(
                &path!["collision", "thickness"],
                shown(value),
                "it must be finite and >= 0",
            ),
            CollisionError::InvalidResolution { value } => self.out_of_range(
                &path!["collision", "resolution"],
                shown(value),
                "it must be finite and > 0",
            ),
        };
        Workspace::new(obstacles)
            .and_then(|w| w.with_thickness(collision.thickness.unwrap_or(0.0)))
            .and_then(|w| w.with_resolution(resolution))
            .map(|w| w.with_self_collision(collision.self_collision.unwrap_or(false)))
            .map_err(obstacle_error)
    }

    fn planning(&self, file: &File, n: usize) -> Result<PlannerSettings, ScenarioError> {
        let mut settings = PlannerSettings::default();
        settings
            .apply(&file.planner)
            .and_then(|()| settings.check_links(n))
            .map_err(|error| {
                let at = path!["planner", error.key()];
                match error {
                    SettingsError::OutOfRange { value, allowed, .. } => {
                        self.out_of_range(&at, value, allowed)
                    }
                    SettingsError::Invalid { message, .. } => self.invalid(&at, message),
                }
            })?;
        Ok(settings)
    }
}
