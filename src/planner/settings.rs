//! The one vocabulary of planner settings: [`PlannerSettings`], read from scenario files
//! (`[planner]`), overridden by the `plan` command line, set per job by sweeps and per planner
//! by the paper's experiment.
//!
//! Every setting that names a choice (an algorithm, a metric, a rule, an IK policy, a heuristic)
//! is an enum with a [`Choice`] table of names; files, command lines, JSON and reports all read
//! and write those names, so a new heuristic is one enum variant, one table entry and its
//! implementation.

use std::fmt;
use std::time::Duration;

use crate::kinematics::{Joints, shown};
use crate::metric::{CostRule, EdgeCost, IkPolicy, MOST_CLASSES, Tensor};
use crate::search::{INFINITE_LOOKAHEAD, Limits};

/// A value a setting can take, with the name files and command lines use for it.
pub trait Choice: Copy + PartialEq + Sized + 'static {
    /// Every value and its name.
    const CHOICES: &'static [(&'static str, Self)];

    /// The value called `name`.
    ///
    /// # Errors
    ///
    /// A message that lists the names allowed.
    fn parse(name: &str) -> Result<Self, String> {
        Self::CHOICES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, value)| value)
            .ok_or_else(|| format!("`{name}` is not one of {}", Self::names()))
    }

    /// The name of the value.
    fn name(self) -> &'static str {
        Self::CHOICES
            .iter()
            .find(|(_, value)| *value == self)
            .map_or("?", |(name, _)| name)
    }

    /// The names allowed, `a | b | c`.
    fn names() -> String {
        Self::CHOICES
            .iter()
            .map(|(name, _)| *name)
            .collect::<Vec<_>>()
            .join(" | ")
    }
}

/// Which search runs; ordered Dijkstra, A\*, then LRA\* by lookahead.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Algorithm {
    /// [`Dijkstra`](crate::search::Dijkstra): no heuristic.
    Dijkstra,
    /// [`AStar`](crate::search::AStar) with the chosen heuristic (weighted by
    /// [`PlannerSettings::weight`]).
    #[default]
    AStar,
    /// [`LraStar`](crate::search::LraStar) with the chosen heuristic and this lookahead `α ≥ 1`
    /// ([`INFINITE_LOOKAHEAD`] for LazySP). Needs the canonical IK policy: it refuses
    /// route-dependent costs.
    Lra(u32),
    /// [`Ara`](crate::search::Ara), anytime repairing A\*, with the chosen heuristic: its first
    /// weight `ε₀` in hundredths (300 for 3, the default), lowered by
    /// [`ARA_WEIGHT_STEP`] an iteration to 1 or until the time limit.
    Ara(u32),
    /// [`Focal`](crate::search::Focal) search (A\*ε) with the chosen heuristic as both its
    /// bound and its secondary estimate: its weight `w` in hundredths (200 for 2, the default).
    Focal(u32),
    /// [Bidirectional Dijkstra](crate::search::Bidirectional::dijkstra). Searches back from the
    /// goal, so it runs only where there is one goal state on a lattice that lists
    /// predecessors: the planar task lattice with one configuration class, and in sweeps the
    /// grid and MovingAI problems too. Elsewhere a plan says why not.
    BidirectionalDijkstra,
    /// [NBA\*](crate::search::Bidirectional), A\* from both ends, with the heuristic to the goal
    /// forward and the same heuristic to the start backward (the grid distance on grids); where
    /// [`BidirectionalDijkstra`] runs, and with a consistent heuristic only.
    ///
    /// [`BidirectionalDijkstra`]: Algorithm::BidirectionalDijkstra
    Nba,
    /// [LPA\*](crate::search::Lpa)'s first search, with the chosen heuristic (consistent only):
    /// where [`BidirectionalDijkstra`] runs, since it keeps the edges into each state. A plan or
    /// a sweep job has no changes for it to repair; `search::Lpa` and the `replan` example do.
    ///
    /// [`BidirectionalDijkstra`]: Algorithm::BidirectionalDijkstra
    Lpa,
}

/// How much ARA\*'s weight falls from one iteration to the next in a plan or a sweep.
pub const ARA_WEIGHT_STEP: f64 = 0.5;

/// The first weight of a bare `ara`, in hundredths.
const ARA_DEFAULT_WEIGHT: u32 = 300;

/// The weight of a bare `focal`, in hundredths.
const FOCAL_DEFAULT_WEIGHT: u32 = 200;

/// The largest weight in a name (`ara:E`, `focal:W`), in hundredths.
const MOST_WEIGHT: u32 = 100_000;

/// `text` as a weight from 1 to 1000 in hundredths, if it has at most two decimals.
fn hundredths(text: &str) -> Option<u32> {
    text.parse::<f64>()
        .ok()
        .map(|w| w * 100.0)
        .filter(|h| (h - h.round()).abs() < 1e-6)
        .map(f64::round)
        .filter(|h| (100.0..=f64::from(MOST_WEIGHT)).contains(h))
        .map(|h| h as u32)
}

impl Algorithm {
    /// Parses `dijkstra`, `astar`, `lra` (α = 1), `lra:N`, `lra:inf`, `ara` (ε₀ = 3), `ara:E`
    /// (ε₀ = E ≥ 1, to two decimals), `focal` (w = 2), `focal:W` (W ≥ 1, to two decimals),
    /// `bidijkstra`, `nba` or `lpa`.
    ///
    /// # Errors
    ///
    /// A message saying what is allowed.
    pub fn parse(text: &str) -> Result<Self, String> {
        let unknown = || {
            format!(
                "`{text}` is not one of dijkstra | astar | lra | lra:N (N >= 1) | lra:inf | ara | \
                 ara:E | focal | focal:W (E, W >= 1, to two decimals) | bidijkstra | nba | lpa"
            )
        };
        match text {
            "dijkstra" => Ok(Self::Dijkstra),
            "astar" => Ok(Self::AStar),
            "lra" => Ok(Self::Lra(1)),
            "ara" => Ok(Self::Ara(ARA_DEFAULT_WEIGHT)),
            "focal" => Ok(Self::Focal(FOCAL_DEFAULT_WEIGHT)),
            "bidijkstra" => Ok(Self::BidirectionalDijkstra),
            "nba" => Ok(Self::Nba),
            "lpa" => Ok(Self::Lpa),
            _ => {
                if let Some(alpha) = text.strip_prefix("lra:") {
                    return parse_lookahead(alpha).map(Self::Lra).map_err(|_| unknown());
                }
                if let Some(weight) = text.strip_prefix("ara:") {
                    return hundredths(weight).map(Self::Ara).ok_or_else(unknown);
                }
                let weight = text.strip_prefix("focal:").ok_or_else(unknown)?;
                hundredths(weight).map(Self::Focal).ok_or_else(unknown)
            }
        }
    }

    /// ARA\*'s first weight `ε₀`, or focal search's weight `w`.
    pub fn name_weight(self) -> Option<f64> {
        match self {
            Self::Ara(hundredths) | Self::Focal(hundredths) => Some(f64::from(hundredths) / 100.0),
            _ => None,
        }
    }

    /// Parses a comma-separated list.
    ///
    /// # Errors
    ///
    /// As [`parse`](Self::parse), for the first bad entry.
    pub fn parse_list(text: &str) -> Result<Vec<Self>, String> {
        text.split(',').map(|p| Self::parse(p.trim())).collect()
    }

    /// The name [`parse`](Self::parse) reads back.
    pub fn name(self) -> String {
        match self {
            Self::Dijkstra => "dijkstra".into(),
            Self::AStar => "astar".into(),
            Self::Lra(INFINITE_LOOKAHEAD) => "lra:inf".into(),
            Self::Lra(alpha) => format!("lra:{alpha}"),
            Self::Ara(hundredths) => format!("ara:{}", f64::from(hundredths) / 100.0),
            Self::Focal(hundredths) => format!("focal:{}", f64::from(hundredths) / 100.0),
            Self::BidirectionalDijkstra | Self::Nba | Self::Lpa => self.family().into(),
        }
    }

    /// The name without the lookahead or weight: `dijkstra`, `astar`, `lra`, `ara`, `focal`,
    /// `bidijkstra`, `nba` or `lpa`.
    pub const fn family(self) -> &'static str {
        match self {
            Self::Dijkstra => "dijkstra",
            Self::AStar => "astar",
            Self::Lra(_) => "lra",
            Self::Ara(_) => "ara",
            Self::Focal(_) => "focal",
            Self::BidirectionalDijkstra => "bidijkstra",
            Self::Nba => "nba",
            Self::Lpa => "lpa",
        }
    }

    /// The lookahead, for LRA\*.
    pub fn lookahead(self) -> Option<u32> {
        match self {
            Self::Lra(alpha) => Some(alpha),
            _ => None,
        }
    }
}

/// A planner as a sweep's `--planners` and the `plan` command's `--algorithm` name it: an
/// [`Algorithm`] and A\*'s weight. `astar:W` is weighted A\* (`W ≥ 1`); every other name is
/// [`Algorithm::parse`]'s, with weight 1.
///
/// # Example
///
/// ```
/// use covplan::planner::{Algorithm, Planner};
///
/// let weighted = Planner::parse("astar:1.5")?;
/// assert_eq!((weighted.algorithm, weighted.weight), (Algorithm::AStar, 1.5));
/// assert_eq!(weighted.name(), "astar:1.5");
/// assert_eq!(Planner::parse("lra:4")?, Planner::from(Algorithm::Lra(4)));
/// # Ok::<(), String>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planner {
    /// The search.
    pub algorithm: Algorithm,
    /// A\*'s weight ([`PlannerSettings::weight`]); 1 for every other algorithm.
    pub weight: f64,
}

impl Planner {
    /// Parses `astar:W` or any name [`Algorithm::parse`] takes.
    ///
    /// # Errors
    ///
    /// A message saying what is allowed.
    pub fn parse(text: &str) -> Result<Self, String> {
        let Some(weight) = text.strip_prefix("astar:") else {
            return Algorithm::parse(text).map(Self::from);
        };
        match weight.parse::<f64>() {
            Ok(weight) if weight.is_finite() && weight >= 1.0 => Ok(Self {
                algorithm: Algorithm::AStar,
                weight,
            }),
            _ => Err(format!(
                "`{text}`: weighted A* is astar:W with a weight W, finite and >= 1"
            )),
        }
    }

    /// Parses a comma-separated list.
    ///
    /// # Errors
    ///
    /// As [`parse`](Self::parse), for the first bad entry.
    pub fn parse_list(text: &str) -> Result<Vec<Self>, String> {
        text.split(',').map(|p| Self::parse(p.trim())).collect()
    }

    /// The name [`parse`](Self::parse) reads back: `astar:W` for a weight above 1.
    pub fn name(&self) -> String {
        if self.weight > 1.0 {
            format!("{}:{}", self.algorithm.name(), self.weight)
        } else {
            self.algorithm.name()
        }
    }
}

impl From<Algorithm> for Planner {
    fn from(algorithm: Algorithm) -> Self {
        Self {
            algorithm,
            weight: 1.0,
        }
    }
}

impl fmt::Display for Planner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

/// Parses a lookahead as a command line or file writes it: an integer ≥ 1, or `inf`.
///
/// # Errors
///
/// A message saying what is allowed.
pub fn parse_lookahead(text: &str) -> Result<u32, String> {
    if text == "inf" {
        return Ok(INFINITE_LOOKAHEAD);
    }
    match text.parse::<u32>() {
        Ok(alpha) if (1..INFINITE_LOOKAHEAD).contains(&alpha) => Ok(alpha),
        _ => Err(format!(
            "lookahead `{text}`: it must be an integer from 1 to {} or \"inf\"",
            INFINITE_LOOKAHEAD - 1
        )),
    }
}

/// A time limit of `seconds`: finite and positive, rounded up to at least a nanosecond (the
/// clock's unit) so that a tiny limit stops a search at once rather than being refused.
///
/// # Errors
///
/// A message saying what is allowed, for zero, a negative number, NaN or infinity.
pub fn time_limit(seconds: f64) -> Result<Duration, String> {
    if seconds > 0.0 && seconds.is_finite() {
        Duration::try_from_secs_f64(seconds)
            .map(|limit| limit.max(Duration::from_nanos(1)))
            .map_err(|_| format!("time limit {seconds:?} s: too long for the clock"))
    } else {
        Err(format!("time limit {seconds:?}: seconds, finite and > 0"))
    }
}

/// Which heuristic guides the search.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum HeuristicKind {
    /// None: A\* with it is Dijkstra's algorithm.
    Zero,
    /// [`CertifiedBound`](crate::metric::CertifiedBound): consistent for every metric.
    #[default]
    CertifiedBound,
    /// [`JointDistance`](crate::metric::JointDistance): 3 or 4 links; admissible only with
    /// joint-chord costs.
    JointDistance,
    /// [`StraightLine`](crate::metric::StraightLine), the paper's: inadmissible.
    StraightLine,
}

impl HeuristicKind {
    /// Whether A\* guided by it is optimal with every covariant cost (the joint-distance
    /// heuristic only with joint-chord costs, and the straight line never).
    pub const fn is_admissible(self) -> bool {
        matches!(self, Self::Zero | Self::CertifiedBound)
    }
}

impl Choice for HeuristicKind {
    const CHOICES: &'static [(&'static str, Self)] = &[
        ("certified", Self::CertifiedBound),
        ("joint-distance", Self::JointDistance),
        ("straight-line", Self::StraightLine),
        ("none", Self::Zero),
    ];
}

/// Which edge cost is minimised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum MetricKind {
    /// The covariant length under the paper's `M`.
    #[default]
    Covariant,
    /// The covariant length under `M*`.
    MStar,
    /// Task-space length with [`PlannerSettings::heading_scale`].
    Euclidean,
}

impl Choice for MetricKind {
    const CHOICES: &'static [(&'static str, Self)] = &[
        ("covariant", Self::Covariant),
        ("mstar", Self::MStar),
        ("euclidean", Self::Euclidean),
    ];
}

impl Choice for CostRule {
    const CHOICES: &'static [(&'static str, Self)] = &[
        ("left", Self::LeftPoint),
        ("trapezoid", Self::Trapezoid),
        ("midpoint", Self::Midpoint),
        ("gl2", Self::GaussLegendre2),
        ("chord", Self::JointChord),
    ];
}

/// How nodes get their configurations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum PolicyKind {
    /// [`IkPolicy::Canonical`] with the start configuration as reference.
    #[default]
    Canonical,
    /// [`IkPolicy::Seeded`] from the start configuration.
    Seeded,
}

impl PolicyKind {
    /// The policy, given the start configuration.
    pub fn policy<const N: usize>(self, start: Joints<N>) -> IkPolicy<N> {
        match self {
            Self::Canonical => IkPolicy::Canonical { reference: start },
            Self::Seeded => IkPolicy::Seeded { start },
        }
    }
}

impl Choice for PolicyKind {
    const CHOICES: &'static [(&'static str, Self)] =
        &[("canonical", Self::Canonical), ("seeded", Self::Seeded)];
}

/// Where the search runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Space {
    /// The paper's SE(2) lattice of end-effector poses, with the chosen metric and IK policy.
    #[default]
    Task,
    /// A [`JointLattice`](crate::lattice::JointLattice) of joint angles
    /// ([`PlannerSettings::joint_steps`] a turn), steps costing their exact Σ-length, to the
    /// goal pose's self-motion set ([`plan_joint_space`](super::plan_joint_space)).
    Joint,
}

impl Choice for Space {
    const CHOICES: &'static [(&'static str, Self)] =
        &[("task", Self::Task), ("joint", Self::Joint)];
}

/// Everything a planner is told besides the arm, the lattice and the query.
///
/// Serialised (feature `serde`) as a scenario file's `[planner]` table writes it: choices by
/// name, the lookahead as an integer or `"inf"`, limits in expansions and seconds.
///
/// # Example
///
/// ```
/// use covplan::planner::{Algorithm, PlannerSettings, SettingsFile};
///
/// let mut settings = PlannerSettings::default();
/// let overrides = SettingsFile {
///     algorithm: Some("lra".into()),
///     lookahead: Some(4.into()),
///     ..SettingsFile::default()
/// };
/// settings.apply(&overrides).expect("valid overrides");
/// assert_eq!(settings.algorithm, Algorithm::Lra(4));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "SettingsFile", into = "SettingsFile")
)]
pub struct PlannerSettings {
    /// The search (with its lookahead for LRA\*).
    pub algorithm: Algorithm,
    /// A\*'s weight `ε ≥ 1` (1 = plain A\*): a path within `ε` of the optimum, found with fewer
    /// expansions.
    pub weight: f64,
    /// The edge cost.
    pub metric: MetricKind,
    /// How covariant costs are integrated along an edge.
    pub rule: CostRule,
    /// The Euclidean metric's heading scale, metres per radian.
    pub heading_scale: f64,
    /// The IK policy.
    pub ik: PolicyKind,
    /// The heuristic of A\* and LRA\* (Dijkstra uses none).
    pub heuristic: HeuristicKind,
    /// When the search gives up.
    pub limits: Limits,
    /// Where the search runs: the task lattice or the joint lattice. In joint space the metric,
    /// cost rule, heading scale and IK policy do not apply (a step costs its exact Σ-length).
    pub space: Space,
    /// The joint lattice's angles a turn per joint, `K ≥ 4` (a step is `2π/K`).
    pub joint_steps: u32,
    /// Whether a joint-space path is shortened after the search ([`shortcut`](super::shortcut)).
    pub shortcut: bool,
    /// Whether joint space is planned coarse to fine, the best motion so far kept
    /// ([`plan_joint_anytime`](super::plan_joint_anytime)): the straight motion to the nearest
    /// goal configuration, then lattices of 8, 16, … up to `joint_steps` steps a turn, until
    /// the time limit.
    pub anytime: bool,
    /// Configuration classes a cell of the task lattice holds, 1 to 16: canonical IK from the
    /// start configuration and from its shape with bends flipped
    /// ([`ClassNodes`](crate::metric::ClassNodes)). 1 is one configuration a cell.
    pub classes: u32,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            algorithm: Algorithm::default(),
            weight: 1.0,
            metric: MetricKind::default(),
            rule: CostRule::default(),
            heading_scale: 1.0,
            ik: PolicyKind::default(),
            heuristic: HeuristicKind::default(),
            limits: Limits::default(),
            space: Space::default(),
            joint_steps: 64,
            shortcut: true,
            anytime: false,
            classes: 1,
        }
    }
}

/// A setting that cannot be taken, naming its key in a `[planner]` table.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SettingsError {
    /// A name or value that is not allowed, or settings that do not go together.
    #[error("`{key}`: {message}")]
    Invalid {
        /// The key.
        key: &'static str,
        /// What is wrong and what to write instead.
        message: String,
    },
    /// A number outside its range.
    #[error("`{key}` = {value} is out of range: {allowed}")]
    OutOfRange {
        /// The key.
        key: &'static str,
        /// The value given.
        value: String,
        /// The range allowed.
        allowed: &'static str,
    },
}

impl SettingsError {
    /// The key the error is about.
    pub fn key(&self) -> &'static str {
        match self {
            Self::Invalid { key, .. } | Self::OutOfRange { key, .. } => key,
        }
    }
}

impl PlannerSettings {
    /// What edges cost under these settings.
    pub fn cost(&self) -> EdgeCost {
        match self.metric {
            MetricKind::Covariant => EdgeCost::Covariant {
                tensor: Tensor::InversePullback,
                rule: self.rule,
            },
            MetricKind::MStar => EdgeCost::Covariant {
                tensor: Tensor::Submersion,
                rule: self.rule,
            },
            MetricKind::Euclidean => EdgeCost::Euclidean {
                heading_scale: self.heading_scale,
            },
        }
    }

    /// Whether the plan is optimal on the lattice: a route-independent metric (the joint
    /// lattice's always is) and an admissible heuristic (or none), unweighted, and not anytime
    /// (whose lattice changes with the time it is given).
    pub fn is_optimal(&self) -> bool {
        (self.space == Space::Joint || self.ik == PolicyKind::Canonical)
            && !self.anytime
            && self.weight <= 1.0
            // ARA* stopped by a limit returns its best path so far.
            && !(matches!(self.algorithm, Algorithm::Ara(_)) && self.limits != Limits::default())
            && !matches!(self.algorithm, Algorithm::Focal(w) if w > 100)
            // The searches from both ends and LPA* refuse heuristics that are not consistent.
            && (matches!(
                self.algorithm,
                Algorithm::Dijkstra
                    | Algorithm::BidirectionalDijkstra
                    | Algorithm::Nba
                    | Algorithm::Lpa
            ) || self.heuristic.is_admissible())
    }

    /// Overrides every setting `file` gives, then checks that the result goes together.
    ///
    /// # Errors
    ///
    /// [`SettingsError`] naming the key: an unknown name, a number out of range, a lookahead
    /// for another algorithm than LRA\*, a weight for another than A\*. On an error `self` is
    /// unchanged.
    pub fn apply(&mut self, file: &SettingsFile) -> Result<(), SettingsError> {
        let mut next = *self;
        let invalid = |key, message: String| SettingsError::Invalid { key, message };
        if let Some(name) = &file.algorithm {
            let planner = Planner::parse(name).map_err(|m| invalid("algorithm", m))?;
            // A bare `lra` keeps the lookahead already set, so that overriding the algorithm
            // alone does not reset it.
            next.algorithm = match (name.as_str(), next.algorithm) {
                ("lra", Algorithm::Lra(alpha)) => Algorithm::Lra(alpha),
                _ => planner.algorithm,
            };
            if name.starts_with("astar:") {
                next.weight = planner.weight;
            }
        }
        if let Some(lookahead) = &file.lookahead {
            next.algorithm = Algorithm::Lra(lookahead_for(next.algorithm, lookahead)?);
        }
        if let Some(weight) = file.weight {
            if !(weight.is_finite() && weight >= 1.0) {
                return Err(SettingsError::OutOfRange {
                    key: "weight",
                    value: shown(weight),
                    allowed: "finite and >= 1 (1 = plain A*)",
                });
            }
            next.weight = weight;
        }
        if let Some(name) = &file.metric {
            next.metric = MetricKind::parse(name).map_err(|m| invalid("metric", m))?;
        }
        if let Some(name) = &file.rule {
            next.rule = CostRule::parse(name).map_err(|m| invalid("rule", m))?;
        }
        if let Some(name) = &file.ik {
            next.ik = PolicyKind::parse(name).map_err(|m| invalid("ik", m))?;
        }
        if let Some(name) = &file.heuristic {
            next.heuristic = HeuristicKind::parse(name).map_err(|m| invalid("heuristic", m))?;
        }
        if let Some(scale) = file.heading_scale {
            if !(scale.is_finite() && scale > 0.0) {
                return Err(SettingsError::OutOfRange {
                    key: "heading_scale",
                    value: shown(scale),
                    allowed: "it must be finite and > 0",
                });
            }
            next.heading_scale = scale;
        }
        if let Some(name) = &file.space {
            next.space = Space::parse(name).map_err(|m| invalid("space", m))?;
        }
        if let Some(steps) = file.joint_steps {
            next.joint_steps = u32::try_from(steps)
                .ok()
                .filter(|&k| (4..=MOST_JOINT_STEPS).contains(&k))
                .ok_or_else(|| SettingsError::OutOfRange {
                    key: "joint_steps",
                    value: steps.to_string(),
                    allowed: "an integer from 4 to 4096 (angles a turn per joint)",
                })?;
        }
        if let Some(shortcut) = file.shortcut {
            next.shortcut = shortcut;
        }
        if let Some(anytime) = file.anytime {
            next.anytime = anytime;
        }
        if let Some(classes) = file.classes {
            next.classes = u32::try_from(classes)
                .ok()
                .filter(|&c| (1..=MOST_CLASSES as u32).contains(&c))
                .ok_or_else(|| SettingsError::OutOfRange {
                    key: "classes",
                    value: classes.to_string(),
                    allowed: "an integer from 1 to 16 (configuration classes a cell)",
                })?;
        }
        if let Some(max) = file.max_expansions {
            next.limits.max_expansions =
                Some(u64::try_from(max).ok().filter(|&m| m >= 1).ok_or_else(|| {
                    SettingsError::OutOfRange {
                        key: "max_expansions",
                        value: max.to_string(),
                        allowed: "an integer >= 1 (leave it out for no limit)",
                    }
                })?);
        }
        if let Some(seconds) = file.time_limit {
            next.limits.time_limit =
                Some(time_limit(seconds).map_err(|_| SettingsError::OutOfRange {
                    key: "time_limit",
                    value: shown(seconds),
                    allowed: "seconds, > 0 and at most 1.8e19 (leave it out for no limit)",
                })?);
        }
        next.check_combination()?;
        *self = next;
        Ok(())
    }

    /// Checks that the settings go together: a lookahead ≥ 1, a weight ≥ 1 and above 1 only
    /// for A\*, a positive heading scale.
    fn check_combination(&self) -> Result<(), SettingsError> {
        let invalid = |key, message: String| Err(SettingsError::Invalid { key, message });
        if self.algorithm == Algorithm::Lra(0) {
            return invalid("lookahead", "LRA*'s lookahead is at least 1".into());
        }
        if !(self.weight.is_finite() && self.weight >= 1.0) {
            return invalid("weight", format!("{}: finite and >= 1", shown(self.weight)));
        }
        if self.weight > 1.0 && self.algorithm != Algorithm::AStar {
            return invalid(
                "weight",
                format!(
                    "a weight ({}) applies only to algorithm = \"astar\", not {}",
                    shown(self.weight),
                    self.algorithm
                ),
            );
        }
        if !(self.heading_scale.is_finite() && self.heading_scale > 0.0) {
            return invalid(
                "heading_scale",
                format!("{}: finite and > 0", shown(self.heading_scale)),
            );
        }
        if !(4..=MOST_JOINT_STEPS).contains(&self.joint_steps) {
            return invalid(
                "joint_steps",
                format!("{}: an integer from 4 to 4096", self.joint_steps),
            );
        }
        if !(1..=MOST_CLASSES as u32).contains(&self.classes) {
            return invalid(
                "classes",
                format!("{}: an integer from 1 to 16", self.classes),
            );
        }
        if self.anytime && self.space != Space::Joint {
            return invalid(
                "anytime",
                "anytime planning is coarse to fine on the joint lattice: set space = \"joint\""
                    .into(),
            );
        }
        if self.classes > 1 {
            if self.space == Space::Joint {
                return invalid(
                    "classes",
                    "classes apply to the task lattice: joint space has every configuration".into(),
                );
            }
            if self.ik == PolicyKind::Seeded {
                return invalid(
                    "classes",
                    "classes are canonical tables: use ik = \"canonical\"".into(),
                );
            }
            if !matches!(
                self.heuristic,
                HeuristicKind::CertifiedBound | HeuristicKind::Zero
            ) {
                return invalid(
                    "heuristic",
                    format!(
                        "with classes the heuristic is \"certified\" or \"none\" (they hold \
                         for every configuration), not \"{}\"",
                        self.heuristic.name()
                    ),
                );
            }
        }
        if self.space == Space::Joint
            && !matches!(
                self.heuristic,
                HeuristicKind::CertifiedBound | HeuristicKind::Zero
            )
        {
            return invalid(
                "heuristic",
                format!(
                    "in joint space the heuristic is \"certified\" (the lattice distance to the \
                     goal's cells) or \"none\", not \"{}\"",
                    self.heuristic.name()
                ),
            );
        }
        Ok(())
    }

    /// Checks that the settings go together and fit an arm of `links` links: what
    /// [`apply`](Self::apply) checks, for settings whose fields were set directly.
    ///
    /// # Errors
    ///
    /// [`SettingsError::Invalid`] for a zero lookahead, a weight for another algorithm than
    /// A\*, a heading scale that is not positive, or the joint-distance heuristic on an arm
    /// that is not 3 or 4 links.
    pub fn check(&self, links: usize) -> Result<(), SettingsError> {
        self.check_combination()?;
        if self.space == Space::Task
            && self.heuristic == HeuristicKind::JointDistance
            && !(3..=4).contains(&links)
        {
            return Err(SettingsError::Invalid {
                key: "heuristic",
                message: format!(
                    "the joint-distance heuristic needs an arm of 3 or 4 links, not {links}"
                ),
            });
        }
        Ok(())
    }
}

/// Most angles a turn a joint lattice takes.
const MOST_JOINT_STEPS: u32 = 4096;

/// The lookahead `written` gives LRA\* (refused for any other algorithm).
fn lookahead_for(algorithm: Algorithm, written: &Lookahead) -> Result<u32, SettingsError> {
    let Algorithm::Lra(_) = algorithm else {
        return Err(SettingsError::Invalid {
            key: "lookahead",
            message: "a lookahead applies only to algorithm = \"lra\"".into(),
        });
    };
    let out_of_range = |value: String| SettingsError::OutOfRange {
        key: "lookahead",
        value,
        allowed: "an integer >= 1, or \"inf\"",
    };
    match written {
        Lookahead::Count(alpha) => u32::try_from(*alpha)
            .ok()
            .filter(|a| (1..INFINITE_LOOKAHEAD).contains(a))
            .ok_or_else(|| out_of_range(alpha.to_string())),
        Lookahead::Word(word) if word == "inf" => Ok(INFINITE_LOOKAHEAD),
        Lookahead::Word(word) => Err(out_of_range(format!("\"{word}\""))),
    }
}

impl TryFrom<SettingsFile> for PlannerSettings {
    type Error = SettingsError;

    fn try_from(file: SettingsFile) -> Result<Self, SettingsError> {
        let mut settings = Self::default();
        settings.apply(&file)?;
        Ok(settings)
    }
}

/// The settings as a `[planner]` table writes them, every key given.
impl From<PlannerSettings> for SettingsFile {
    fn from(settings: PlannerSettings) -> Self {
        SettingsFile {
            algorithm: Some(match settings.algorithm {
                Algorithm::Ara(_) | Algorithm::Focal(_) => settings.algorithm.name(),
                _ => settings.algorithm.family().into(),
            }),
            lookahead: settings.algorithm.lookahead().map(|alpha| match alpha {
                INFINITE_LOOKAHEAD => Lookahead::Word("inf".into()),
                alpha => Lookahead::Count(i64::from(alpha)),
            }),
            weight: Some(settings.weight),
            metric: Some(settings.metric.name().into()),
            rule: Some(settings.rule.name().into()),
            heading_scale: Some(settings.heading_scale),
            ik: Some(settings.ik.name().into()),
            heuristic: Some(settings.heuristic.name().into()),
            max_expansions: settings
                .limits
                .max_expansions
                .map(|m| i64::try_from(m).unwrap_or(i64::MAX)),
            time_limit: settings.limits.time_limit.map(|t| t.as_secs_f64()),
            space: Some(settings.space.name().into()),
            joint_steps: Some(i64::from(settings.joint_steps)),
            shortcut: Some(settings.shortcut),
            anytime: Some(settings.anytime),
            classes: Some(i64::from(settings.classes)),
        }
    }
}

/// `algorithm α=… weight … metric … (rule) IK … heuristic …`, one line.
impl fmt::Display for PlannerSettings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.algorithm)?;
        if self.weight > 1.0 {
            write!(f, " (weight {})", self.weight)?;
        }
        if self.space == Space::Joint {
            let coarsest = if self.anytime { "up to " } else { "" };
            write!(
                f,
                ", joint space ({coarsest}{} steps a turn",
                self.joint_steps
            )?;
            f.write_str(if self.shortcut { ", shortcuts" } else { "" })?;
            f.write_str(if self.anytime { ", anytime)" } else { ")" })?;
        } else {
            write!(f, ", metric {}", self.metric.name())?;
            match self.metric {
                MetricKind::Euclidean => write!(f, " ({} m/rad)", self.heading_scale)?,
                _ => write!(f, " ({} rule)", self.rule.name())?,
            }
            write!(f, ", IK {}", self.ik.name())?;
            if self.classes > 1 {
                write!(f, " ({} classes)", self.classes)?;
            }
        }
        if self.algorithm != Algorithm::Dijkstra {
            write!(f, ", heuristic {}", self.heuristic.name())?;
        }
        Ok(())
    }
}

/// Planner settings as written: every key optional, names and numbers unchecked until
/// [`PlannerSettings::apply`] takes them. A scenario file's `[planner]` table, and what a command
/// line overrides.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct SettingsFile {
    /// `dijkstra | astar | lra | ara | focal | bidijkstra | nba | lpa` (or `astar:W`, `lra:N`,
    /// `lra:inf`, `ara:E`, `focal:W`).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub algorithm: Option<String>,
    /// LRA\*'s lookahead: an integer ≥ 1, or `"inf"`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub lookahead: Option<Lookahead>,
    /// A\*'s weight, ≥ 1.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub weight: Option<f64>,
    /// `covariant | mstar | euclidean`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub metric: Option<String>,
    /// `left | trapezoid | midpoint | gl2 | chord`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub rule: Option<String>,
    /// The Euclidean metric's metres per radian, > 0.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub heading_scale: Option<f64>,
    /// `canonical | seeded`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub ik: Option<String>,
    /// `certified | joint-distance | straight-line | none`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub heuristic: Option<String>,
    /// Stop after this many expansions, ≥ 1.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub max_expansions: Option<i64>,
    /// Stop after this many seconds, > 0.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub time_limit: Option<f64>,
    /// `task | joint`.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub space: Option<String>,
    /// The joint lattice's angles a turn, 4 to 4096.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub joint_steps: Option<i64>,
    /// Whether joint-space paths are shortened after the search.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub shortcut: Option<bool>,
    /// Whether joint space is planned coarse to fine within the time limit.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub anytime: Option<bool>,
    /// Configuration classes a cell of the task lattice holds, 1 to 16.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub classes: Option<i64>,
}

/// A lookahead as written: a count, or a word (`"inf"`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Lookahead {
    /// An integer (checked to be ≥ 1 when applied).
    Count(i64),
    /// A word: `"inf"` is the only one allowed.
    Word(String),
}

impl From<i64> for Lookahead {
    fn from(count: i64) -> Self {
        Self::Count(count)
    }
}

#[cfg(feature = "serde")]
impl serde::Serialize for Lookahead {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Count(count) => serializer.serialize_i64(*count),
            Self::Word(word) => serializer.serialize_str(word),
        }
    }
}

#[cfg(feature = "serde")]
impl<'de> serde::Deserialize<'de> for Lookahead {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Lookahead;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an integer >= 1 or \"inf\"")
            }
            fn visit_i64<E>(self, value: i64) -> Result<Lookahead, E> {
                Ok(Lookahead::Count(value))
            }
            fn visit_u64<E: serde::de::Error>(self, value: u64) -> Result<Lookahead, E> {
                i64::try_from(value)
                    .map(Lookahead::Count)
                    .map_err(|_| E::custom("lookahead too large"))
            }
            fn visit_str<E>(self, value: &str) -> Result<Lookahead, E> {
                Ok(Lookahead::Word(value.to_owned()))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}
