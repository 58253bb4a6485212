//! Benchmark sweeps of the A\* variants: planners × problems × seeds × runs, each run a
//! [`Record`] that tools and people can read.
//!
//! A sweep is a list of [`Job`]s ([`jobs`]); [`shard`] keeps the `k`-th of `n` disjoint parts of
//! it, so a cluster can spread a sweep over machines. [`Job::run`] plans one job and never fails:
//! a run that errs or hits its time limit is a record with that status. [`records`] writes and
//! reads records as CSV and JSON lines and writes OMPL benchmark logs; [`summary`] makes the
//! per-problem tables, checks that every planner found the same cost, and draws the plots. A
//! run's [`RunKey`] says which runs are the same across sweeps, shards and resumptions, and a
//! folder's [`resume::Manifest`] says how its records were made. The `sweep` example is the
//! command line over these.
//!
//! # Example
//!
//! ```
//! use covplan::planner::Algorithm;
//! use covplan::sweep::{ProblemSpec, jobs};
//!
//! let planners = Algorithm::parse_list("astar,lra:1,lra:inf")?;
//! let problems = vec![ProblemSpec::PartConn];
//! let sweep = jobs(&problems, &planners, 3, 1);
//! assert_eq!(sweep.len(), 9);
//! let records: Vec<_> = sweep.iter().map(|job| job.run(None)).collect();
//! // Every planner is optimal here, so all agree on each seed's cost.
//! assert!(covplan::sweep::summary::disagreements(&records).is_empty());
//! # Ok::<(), String>(())
//! ```

pub mod families;
mod memory;
pub mod records;
pub mod resume;
pub mod summary;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use rand::SeedableRng;
use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

pub use memory::PeakAllocator;

use crate::lattice::{Cell, Grid, GridDistance, Neighbourhood, movingai};
use crate::planner::{
    Algorithm, Planner, PlannerSettings, Searched, Space, run_search, run_search_both_ways,
};
use crate::scenario::Problem;
use crate::search::{
    BoundedSolution, GoalState, Heuristic, Lattice, Limits, Metric, SearchError, Stats, Zero,
};
use families::{BoxPlacement, StraightLineTo, part_conn, unit_square, unit_square_boxes};

/// A problem of a sweep: a scenario file, or a synthetic family instantiated per seed.
#[derive(Clone, Debug, PartialEq)]
pub enum ProblemSpec {
    /// A scenario file (deterministic: every seed plans the same problem).
    Scenario {
        /// Where it was read from.
        file: PathBuf,
        /// The problem.
        problem: Box<Problem>,
        /// A digest of the file's bytes, taken when it was read.
        digest: String,
    },
    /// A `side × side` 8-connected grid, corner to corner, entering a cell costing the step
    /// length times a multiplier in [1, 2) hashed from the seed; estimates are the step length.
    Grid {
        /// Cells per side.
        side: u32,
    },
    /// UnitSquare: a Halton roadmap among 10 random boxes, a random start and goal (LazySP).
    UnitSquare,
    /// PartConn: a random graph with half its edges blocked (LazySP).
    PartConn,
    /// Every scenario of a MovingAI map, octile with no corner cutting, each length checked
    /// against its `.scen` file. The job's seed is the scenario's index: [`jobs`] lists every
    /// scenario once per planner and run, whatever the number of seeds.
    MovingAi(Arc<MovingAiSet>),
}

/// A MovingAI map and its scenarios, for [`ProblemSpec::MovingAi`].
#[derive(Debug)]
pub struct MovingAiSet {
    /// The name records carry: `movingai` for the embedded arena map, else `movingai:PATH`.
    pub name: String,
    /// The map.
    pub grid: Grid<2>,
    /// Its scenarios.
    pub scenarios: Vec<movingai::Scenario>,
    /// A digest of the map's and the scenarios' text, as [`ProblemSpec::digest`] gives it.
    pub digest: String,
}

impl PartialEq for MovingAiSet {
    /// The same file and scenarios (the map is read from the file).
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name && self.scenarios == other.scenarios
    }
}

impl MovingAiSet {
    /// The embedded arena map and its 160 scenarios.
    ///
    /// # Errors
    ///
    /// As [`movingai::arena`].
    pub fn arena() -> Result<Self, String> {
        let (grid, scenarios) = movingai::arena().map_err(|e| e.to_string())?;
        Ok(Self {
            name: "movingai".into(),
            grid,
            scenarios,
            digest: digest([
                movingai::ARENA_MAP.as_bytes(),
                movingai::ARENA_SCENARIOS.as_bytes(),
            ]),
        })
    }

    /// The map at `path` (a `.map` file, its scenarios in `PATH.scen`) or the scenarios at
    /// `path` (a `.scen` file, its map at the same path without `.scen`).
    ///
    /// # Errors
    ///
    /// A message naming the file that could not be read or parsed, or a scenario that does not
    /// fit the map.
    pub fn load(path: &Path) -> Result<Self, String> {
        let (map, scen) = if path.extension().is_some_and(|e| e == "scen") {
            (path.with_extension(""), path.to_path_buf())
        } else {
            let mut scen = path.as_os_str().to_owned();
            scen.push(".scen");
            (path.to_path_buf(), PathBuf::from(scen))
        };
        let grid = movingai::load_map(&map).map_err(|e| e.to_string())?;
        let scenarios = movingai::load_scenarios(&scen).map_err(|e| e.to_string())?;
        for (line, scenario) in scenarios.iter().enumerate() {
            let fits = scenario.size == grid.dims()
                && [scenario.start, scenario.goal]
                    .iter()
                    .all(|&cell| grid.cell(cell).is_some_and(|c| grid.passable(c)));
            if !fits {
                return Err(format!(
                    "{}: scenario {} does not fit the {}×{} map {} (its size {:?}, start {:?}, \
                     goal {:?}: both must be passable cells)",
                    scen.display(),
                    line + 1,
                    grid.dims()[0],
                    grid.dims()[1],
                    map.display(),
                    scenario.size,
                    scenario.start,
                    scenario.goal
                ));
            }
        }
        let read = |file: &Path| {
            std::fs::read(file).map_err(|e| format!("cannot read {}: {e}", file.display()))
        };
        Ok(Self {
            name: format!("movingai:{}", path.display()),
            grid,
            scenarios,
            digest: digest([read(&map)?.as_slice(), read(&scen)?.as_slice()]),
        })
    }
}

impl ProblemSpec {
    /// Every scenario file (`*.toml`) in `folder`, in name order.
    ///
    /// # Errors
    ///
    /// A message naming the folder or the file that could not be read.
    pub fn scenarios(folder: &Path) -> Result<Vec<Self>, String> {
        let files = crate::scenario::files_in(folder)
            .map_err(|e| format!("cannot read {}: {e}", folder.display()))?;
        files
            .into_iter()
            .map(|file| {
                let bytes = std::fs::read(&file)
                    .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
                let problem = Problem::load(&file).map_err(|e| e.to_string())?;
                Ok(Self::Scenario {
                    file,
                    problem: Box::new(problem),
                    digest: digest([bytes.as_slice()]),
                })
            })
            .collect()
    }

    /// Parses a family: `grid:SIDE`, `unitsquare`, `partconn`, `movingai` (the embedded arena
    /// map) or `movingai:PATH` (a MovingAI `.map` file and its `.scen`, or the `.scen` file).
    ///
    /// # Errors
    ///
    /// A message saying what is allowed, or why a MovingAI file could not be used.
    pub fn family(text: &str) -> Result<Self, String> {
        match text {
            "unitsquare" => Ok(Self::UnitSquare),
            "partconn" => Ok(Self::PartConn),
            "movingai" => Ok(Self::MovingAi(Arc::new(MovingAiSet::arena()?))),
            _ if text.starts_with("movingai:") => {
                let path = Path::new(&text["movingai:".len()..]);
                Ok(Self::MovingAi(Arc::new(MovingAiSet::load(path)?)))
            }
            _ => text
                .strip_prefix("grid:")
                .and_then(|side| side.parse::<u32>().ok())
                .filter(|side| (2..=4000).contains(side))
                .map(|side| Self::Grid { side })
                .ok_or_else(|| {
                    format!(
                        "family `{text}`: one of grid:SIDE (2 to 4000), unitsquare, partconn, \
                         movingai, movingai:PATH"
                    )
                }),
        }
    }

    /// The name records carry.
    pub fn name(&self) -> String {
        match self {
            Self::Scenario { file, problem, .. } => {
                let stem = file.file_stem().map_or_else(
                    || file.display().to_string(),
                    |s| s.to_string_lossy().into(),
                );
                // Plans in joint space solve another problem: their costs are not comparable.
                match problem.planning.space {
                    Space::Joint => format!("{stem}@joint"),
                    _ => stem,
                }
            }
            Self::Grid { side } => format!("grid:{side}"),
            Self::UnitSquare => "unitsquare".into(),
            Self::PartConn => "partconn".into(),
            Self::MovingAi(set) => set.name.clone(),
        }
    }

    /// For a problem read from files, a digest of what was read (for a scenario file, of its
    /// bytes and of the space and anytime setting a sweep may give it): records of an edited
    /// file do not pass for the old one's. `None` for the synthetic families, which their name,
    /// the seed and covplan's version fix.
    pub fn digest(&self) -> Option<String> {
        match self {
            Self::Scenario {
                problem, digest, ..
            } => {
                let planning = &problem.planning;
                let set = format!("{:?} anytime {}", planning.space, planning.anytime);
                Some(self::digest([digest.as_bytes(), set.as_bytes()]))
            }
            Self::MovingAi(set) => Some(set.digest.clone()),
            Self::Grid { .. } | Self::UnitSquare | Self::PartConn => None,
        }
    }
}

/// The 64-bit FNV-1a hash of `parts` in order, as 16 hexadecimal digits: stable across
/// platforms, builds and versions, as a digest kept in files must be.
fn digest<'a>(parts: impl IntoIterator<Item = &'a [u8]>) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in parts.into_iter().flatten() {
        hash = (hash ^ u64::from(*byte)).wrapping_mul(0x0100_0000_01b3);
    }
    format!("{hash:016x}")
}

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Its position in the whole sweep (shards keep it).
    pub index: usize,
    /// The problem.
    pub problem: ProblemSpec,
    /// The planner.
    pub planner: Algorithm,
    /// A\*'s weight ([`Planner::weight`]); 1 for the other planners.
    pub weight: f64,
    /// The seed of the problem instance.
    pub seed: u64,
    /// The repetition, from 0.
    pub run: u32,
}

/// The whole sweep: every problem × planner × seed (`0..seeds`, or each scenario of a MovingAI
/// map) × run (`0..runs`), problems outermost.
pub fn jobs<P: Copy + Into<Planner>>(
    problems: &[ProblemSpec],
    planners: &[P],
    seeds: u64,
    runs: u32,
) -> Vec<Job> {
    let mut all = Vec::new();
    for problem in problems {
        let instances = match problem {
            ProblemSpec::MovingAi(set) => set.scenarios.len() as u64,
            _ => seeds,
        };
        for seed in 0..instances {
            for &planner in planners {
                let planner: Planner = planner.into();
                for run in 0..runs {
                    all.push(Job {
                        index: all.len(),
                        problem: problem.clone(),
                        planner: planner.algorithm,
                        weight: planner.weight,
                        seed,
                        run,
                    });
                }
            }
        }
    }
    all
}

/// The `k`-th (from 1) of `n` disjoint parts of `jobs`. Jobs are dealt to the parts in a
/// fixed pseudo-random order, so each part mixes problems and planners (dealing them in sweep
/// order would give each part one planner when `n` divides the planners) and the parts' sizes
/// differ by at most one.
///
/// # Errors
///
/// A message when `k` is not in `1..=n`.
pub fn shard(jobs: Vec<Job>, k: usize, n: usize) -> Result<Vec<Job>, String> {
    if n == 0 || k == 0 || k > n {
        return Err(format!("shard {k}/{n}: K must be from 1 to N"));
    }
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by_key(|&position| (mix(jobs[position].index as u64), position));
    let mut part = vec![false; jobs.len()];
    for (rank, &position) in order.iter().enumerate() {
        part[position] = rank % n == k - 1;
    }
    Ok(jobs
        .into_iter()
        .zip(part)
        .filter_map(|(job, mine)| mine.then_some(job))
        .collect())
}

/// The `SplitMix64` finaliser: a fixed shuffle of job indices.
fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// Parses `K/N`.
///
/// # Errors
///
/// A message saying what is allowed.
pub fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    text.split_once('/')
        .and_then(|(k, n)| Some((k.parse().ok()?, n.parse().ok()?)))
        .filter(|&(k, n): &(usize, usize)| k >= 1 && k <= n)
        .ok_or_else(|| format!("shard `{text}`: K/N with 1 <= K <= N"))
}

/// One run's record: everything a sweep measures. Missing values (a failed run's cost) are
/// `None`, never infinity or zero.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The job's position in the sweep.
    pub job: usize,
    /// The planner, as [`Planner::name`] writes it (`astar:1.5` for weighted A\*).
    pub planner: String,
    /// LRA\*'s lookahead (`u32::MAX` for ∞); empty for the others.
    pub lookahead: Option<u32>,
    /// The problem, as [`ProblemSpec::name`] writes it.
    pub problem: String,
    /// The instance's seed.
    pub seed: u64,
    /// The repetition.
    pub run: u32,
    /// The time limit the run was under, seconds: the sweep's `--time-limit`, else a scenario
    /// file's own. Empty for none.
    #[serde(default)]
    pub time_limit: Option<f64>,
    /// For a problem read from files, a digest of what was read ([`ProblemSpec::digest`]).
    #[serde(default)]
    pub digest: Option<String>,
    /// `solved`, `no_path`, `time_limit`, `expansion_limit` or `error`.
    pub status: String,
    /// Whether a path was found.
    pub solved: bool,
    /// The path's cost as the search found it: for a joint-space plan the lattice path's,
    /// before shortcuts (what optimal planners agree on; the shortened motion's length is
    /// `executed_sigma_length`).
    pub cost: Option<f64>,
    /// The path's length in edges.
    pub path_edges: Option<u64>,
    /// Whether the planner is sure to find an optimal path here: false for a scenario planned
    /// with an inadmissible heuristic or seeded IK. Only such runs are cross-checked.
    pub optimal: bool,
    /// Wall-clock time of the search, seconds (for a scenario, after its node table is built:
    /// the table's memory is in `peak_memory_bytes`, its time is not here).
    pub time_total: f64,
    /// When the first path was found, seconds: `time_total` for covplan's planners, which
    /// return one path; earlier for an anytime planner (a peer's, such as OMPL's RRT\*) that
    /// goes on improving it until its budget is spent. Empty when none was found.
    #[serde(default)]
    pub time_first_solution: Option<f64>,
    /// The proven bound on `cost` over the optimum of the problem's graph: 1 for the optimal
    /// planners, the weight for weighted A\*, ARA\*'s last bound (above 1 when a time limit
    /// stopped it). Empty when not solved or when nothing is proven (an inadmissible
    /// heuristic, the seeded policy, an anytime joint-space plan).
    #[serde(default)]
    pub bound: Option<f64>,
    /// Every solution the planner found, in order: `seconds:cost:bound` separated by `;`
    /// (the bound `inf` where none is proven). One for the one-shot planners, ARA\*'s
    /// sequence: its anytime curve.
    #[serde(default, with = "curve")]
    pub anytime: Vec<CurvePoint>,
    /// Time spent evaluating edges (inverse kinematics, collision checks, true costs), seconds.
    pub time_evaluating: f64,
    /// The rest: the search itself, seconds.
    pub time_searching: f64,
    /// States expanded.
    pub expansions: u64,
    /// Edge evaluations: calls of the metric's true cost (an undirected edge evaluated from both
    /// ends counts twice; the LazySP papers, and `lazy_benchmarks`, count it once).
    pub edge_evaluations: u64,
    /// Configurations checked for collision (scenarios among obstacles; 0 elsewhere): what lazy
    /// search saves there.
    #[serde(default)]
    pub collision_checks: u64,
    /// Evaluations answered from a cache (LRA\*'s, or the metric's).
    pub cache_hits: u64,
    /// Vertices re-attached in the lazy tree (LRA\*).
    pub rewires: u64,
    /// Expansions of a vertex expanded before (LRA\*).
    #[serde(default)]
    pub reexpansions: u64,
    /// Σ-length of the joint path executed (arm problems, when solved).
    #[serde(default)]
    pub executed_sigma_length: Option<f64>,
    /// The least Σ-length of any joint motion to the goal, obstacles ignored (arm problems,
    /// when solved): `executed_sigma_length` over it says how far the plan is from the best
    /// motion there is.
    #[serde(default)]
    pub least_sigma_length: Option<f64>,
    /// Peak heap bytes allocated during the run (search structures and the node table), when
    /// the [`PeakAllocator`] is installed.
    pub peak_memory_bytes: Option<u64>,
    /// The error, when the run failed.
    pub error: Option<String>,
    /// The machine.
    pub machine: String,
    /// covplan's version.
    pub version: String,
}

impl Record {
    /// What makes this run the same as another's.
    pub fn key(&self) -> RunKey {
        RunKey::new(
            &self.problem,
            self.seed,
            &self.planner,
            self.time_limit,
            self.digest.as_deref(),
            self.run,
        )
    }

    /// Whether the run's outcome may depend on how fast it ran: it was under a time limit.
    pub fn timed(&self) -> bool {
        self.time_limit.is_some()
    }
}

/// What makes two runs the same run, in any sweep, shard or resumption: the problem, the seed,
/// the planner, the settings that decide the outcome (the time limit and the problem's digest),
/// and the repetition. A job's index is not part of it: it is a position in one sweep's list.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RunKey {
    /// The problem, as records name it.
    pub problem: String,
    /// The instance's seed.
    pub seed: u64,
    /// The planner, as records name it.
    pub planner: String,
    /// The time limit and the problem's digest, as text: `no time limit` or `time limit 2 s`,
    /// then `, digest 0123456789abcdef` for a problem read from files.
    pub settings: String,
    /// The repetition.
    pub run: u32,
}

impl RunKey {
    fn new(
        problem: &str,
        seed: u64,
        planner: &str,
        time_limit: Option<f64>,
        digest: Option<&str>,
        run: u32,
    ) -> Self {
        let mut settings =
            time_limit.map_or_else(|| "no time limit".into(), |s| format!("time limit {s} s"));
        if let Some(digest) = digest {
            settings.push_str(", digest ");
            settings.push_str(digest);
        }
        Self {
            problem: problem.into(),
            seed,
            planner: planner.into(),
            settings,
            run,
        }
    }
}

impl std::fmt::Display for RunKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} on {}, seed {}, run {} ({})",
            self.planner, self.problem, self.seed, self.run, self.settings
        )
    }
}

/// One solution of an anytime curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// When it was found, seconds from the start of the search.
    pub seconds: f64,
    /// Its cost.
    pub cost: f64,
    /// Its proven bound on the cost over the optimum; infinite where none is proven.
    pub bound: f64,
}

impl From<&BoundedSolution> for CurvePoint {
    fn from(solution: &BoundedSolution) -> Self {
        Self {
            seconds: solution.elapsed.as_secs_f64(),
            cost: solution.cost,
            bound: solution.bound,
        }
    }
}

/// The text form of an anytime curve in CSV and JSON lines: `seconds:cost:bound;…`.
mod curve {
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    use super::CurvePoint;

    pub(super) fn serialize<S: Serializer>(
        points: &[CurvePoint],
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        let text: Vec<String> = points
            .iter()
            .map(|p| format!("{}:{}:{}", p.seconds, p.cost, p.bound))
            .collect();
        serializer.serialize_str(&text.join(";"))
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(
        deserializer: D,
    ) -> Result<Vec<CurvePoint>, D::Error> {
        let text = String::deserialize(deserializer)?;
        text.split(';')
            .filter(|point| !point.is_empty())
            .map(|point| {
                let numbers: Vec<f64> = point
                    .split(':')
                    .map(str::parse)
                    .collect::<Result<_, _>>()
                    .map_err(|_| D::Error::custom(format!("anytime point `{point}`")))?;
                match numbers[..] {
                    [seconds, cost, bound] => Ok(CurvePoint {
                        seconds,
                        cost,
                        bound,
                    }),
                    _ => Err(D::Error::custom(format!(
                        "anytime point `{point}`: seconds:cost:bound"
                    ))),
                }
            })
            .collect()
    }
}

/// What a run found, before it becomes a record.
struct Outcome {
    status: &'static str,
    cost: Option<f64>,
    path_edges: Option<u64>,
    optimal: bool,
    stats: Stats,
    evaluating: Duration,
    cache_hits: u64,
    /// Configurations tested for collision (arm problems; 0 elsewhere).
    collision_checks: u64,
    /// The executed and the least Σ-length (arm problems, when solved).
    sigma_lengths: (Option<f64>, Option<f64>),
    /// When the first path was found, seconds, if earlier than the end (an anytime plan).
    first_solution: Option<f64>,
    /// Every solution found, with its bound.
    solutions: Vec<BoundedSolution>,
    error: Option<String>,
}

impl Outcome {
    fn of<S: std::fmt::Debug>(found: Searched<S>, evaluating: Duration) -> Self {
        let mut solutions = Vec::new();
        let (status, cost, path_edges, stats, error) = match found {
            Ok((path, found)) => {
                solutions = found;
                (
                    "solved",
                    Some(path.cost),
                    Some(path.states.len().saturating_sub(1) as u64),
                    path.stats,
                    None,
                )
            }
            Err(SearchError::NoPath { stats }) => ("no_path", None, None, stats, None),
            Err(SearchError::TimeLimit { stats, .. }) => ("time_limit", None, None, stats, None),
            Err(SearchError::ExpansionLimit { stats, .. }) => {
                ("expansion_limit", None, None, stats, None)
            }
            Err(error) => (
                "error",
                None,
                None,
                Stats::default(),
                Some(error.to_string()),
            ),
        };
        Self {
            status,
            cost,
            path_edges,
            // Proven optimal where solved; any complete planner agrees where none is.
            optimal: solutions.last().is_none_or(|last| last.bound <= 1.0),
            evaluating,
            cache_hits: stats.lazy.cache_hits + stats.metric.edge_cache_hits,
            collision_checks: 0,
            sigma_lengths: (None, None),
            first_solution: solutions.first().map(|first| first.elapsed.as_secs_f64()),
            solutions,
            stats,
            error,
        }
    }
}

impl Job {
    /// Plans the job, under `time_limit` if given (for a scenario file, in place of the file's
    /// own time limit; its expansion limit stands). Never fails: an error is a record with status
    /// `error` and the message.
    pub fn run(&self, time_limit: Option<Duration>) -> Record {
        PeakAllocator::reset_peak();
        let limits = Limits {
            max_expansions: None,
            time_limit,
        };
        let outcome = match &self.problem {
            ProblemSpec::Scenario { problem, .. } => self.scenario(problem, limits),
            ProblemSpec::Grid { side } => {
                match Grid::new([*side, *side], Neighbourhood::Full)
                    .and_then(|g| g.with_hashed_multipliers(self.seed, 1.0..2.0))
                {
                    Ok(grid) => {
                        let (start, goal) = (grid.cell([0, 0]), grid.cell([side - 1, side - 1]));
                        match (start, goal) {
                            (Some(start), Some(goal)) => {
                                let timed = Timed::new(grid.metric());
                                let found = self.search_grid(&grid, &timed, start, goal, limits);
                                Outcome::of(found, timed.time.get())
                            }
                            _ => failed("the grid has no corner cells".into()),
                        }
                    }
                    Err(error) => failed(error.to_string()),
                }
            }
            ProblemSpec::UnitSquare => {
                let mut rng = StdRng::seed_from_u64(self.seed);
                let graph = unit_square(&unit_square_boxes(&mut rng, BoxPlacement::default()));
                let start = rand::RngExt::random_range(&mut rng, 0..100_u32);
                let goal = (start + rand::RngExt::random_range(&mut rng, 1..100_u32)) % 100;
                let costs = graph.costs();
                let h = StraightLineTo::new(&graph, goal);
                let found = self.search(&graph, &costs, h, &start, goal, limits);
                Outcome::of(found, costs.time())
            }
            ProblemSpec::MovingAi(set) => self.movingai(set, limits),
            ProblemSpec::PartConn => {
                let mut rng = StdRng::seed_from_u64(self.seed);
                let graph = part_conn(&mut rng);
                let costs = graph.costs();
                let found = self.search(&graph, &costs, Zero, &0, 99, limits);
                Outcome::of(found, costs.time())
            }
        };
        self.record(outcome, time_limit)
    }

    /// The scenario numbered by the seed, its length checked against the `.scen` file's.
    fn movingai(&self, set: &MovingAiSet, limits: Limits) -> Outcome {
        let grid = &set.grid;
        let Some(scenario) = usize::try_from(self.seed)
            .ok()
            .and_then(|index| set.scenarios.get(index))
        else {
            return failed(format!(
                "{} has {} scenarios, no scenario {}",
                set.name,
                set.scenarios.len(),
                self.seed
            ));
        };
        let (Some(start), Some(goal)) = (scenario.start_cell(grid), scenario.goal_cell(grid))
        else {
            return failed(format!("scenario {} lies outside the map", self.seed));
        };
        let timed = Timed::new(grid.metric());
        let found = self.search_grid(grid, &timed, start, goal, limits);
        let mut outcome = Outcome::of(found, timed.time.get());
        // A bounded planner's length may exceed the optimum by its bound, no more.
        let bound = outcome.solutions.last().map_or(1.0, |last| last.bound);
        if let Some(cost) = outcome.cost
            && (cost < scenario.optimal - scenario.tolerance
                || cost > bound * scenario.optimal + scenario.tolerance)
        {
            outcome.status = "error";
            outcome.error = Some(format!(
                "length {cost}, where the .scen file gives {} for scenario {} (bound {bound})",
                scenario.optimal, self.seed
            ));
        }
        outcome
    }

    fn scenario(&self, problem: &Problem, limits: Limits) -> Outcome {
        let mut problem = problem.clone();
        let planning = &mut problem.planning;
        // The file's own limits stand unless the sweep sets a time limit.
        if limits.time_limit.is_some() {
            planning.limits.time_limit = limits.time_limit;
        }
        planning.algorithm = self.planner;
        planning.weight = self.weight;
        match problem.solve(false) {
            Ok(solution) => {
                let m = &solution.plan.stats.metric;
                let arm = &solution.plan.arm_stats;
                Outcome {
                    status: solution.plan.status.name(),
                    cost: solution.plan.lattice_cost.or(solution.plan.cost),
                    optimal: problem.planning.is_optimal(),
                    path_edges: solution
                        .plan
                        .solved
                        .then(|| solution.plan.path.len().saturating_sub(1) as u64),
                    evaluating: m.evaluation_time + arm.collision_time,
                    cache_hits: solution.plan.stats.lazy.cache_hits + m.edge_cache_hits,
                    collision_checks: arm.collision_checks,
                    sigma_lengths: (
                        solution.plan.executed_sigma_length,
                        solution.plan.least_sigma_length,
                    ),
                    first_solution: solution.plan.first_solution_seconds,
                    solutions: solution.plan.solutions.clone(),
                    stats: solution.plan.stats,
                    error: None,
                }
            }
            Err(error) => failed(error.to_string()),
        }
    }

    /// Runs the job's planner on a lattice with `metric` and `heuristic`.
    fn search<L, M, H>(
        &self,
        lattice: &L,
        metric: M,
        heuristic: H,
        start: &L::State,
        goal: L::State,
        limits: Limits,
    ) -> Searched<L::State>
    where
        L: Lattice,
        M: Metric<L::State, L::Edge>,
        H: Heuristic<L::State>,
    {
        let settings = PlannerSettings {
            algorithm: self.planner,
            weight: self.weight,
            limits,
            ..PlannerSettings::default()
        };
        run_search(
            lattice,
            metric,
            heuristic,
            &settings,
            start,
            GoalState(goal),
        )
    }

    /// Runs the job's planner on a grid from `start` to `goal`, guided by the grid distance (to
    /// the goal, and to the start for NBA\*): every planner, the bidirectional ones included.
    fn search_grid<M: Metric<Cell, u32>>(
        &self,
        grid: &Grid<2>,
        metric: M,
        start: Cell,
        goal: Cell,
        limits: Limits,
    ) -> Searched<Cell> {
        let settings = PlannerSettings {
            algorithm: self.planner,
            weight: self.weight,
            limits,
            ..PlannerSettings::default()
        };
        let heuristics = (
            GridDistance::new(grid, goal),
            GridDistance::new(grid, start),
        );
        run_search_both_ways(grid, metric, heuristics, &settings, &start, &goal)
    }

    /// What makes the job's run, under the sweep's `time_limit`, the same as another's: the key
    /// of the record [`run`](Self::run) gives.
    pub fn key(&self, time_limit: Option<Duration>) -> RunKey {
        RunKey::new(
            &self.problem.name(),
            self.seed,
            &self.planner_name(time_limit),
            self.time_limit(time_limit).map(|limit| limit.as_secs_f64()),
            self.problem.digest().as_deref(),
            self.run,
        )
    }

    /// The time limit the run is under: the sweep's, else a scenario file's own.
    fn time_limit(&self, time_limit: Option<Duration>) -> Option<Duration> {
        match &self.problem {
            ProblemSpec::Scenario { problem, .. } => {
                time_limit.or(problem.planning.limits.time_limit)
            }
            _ => time_limit,
        }
    }

    /// The planner as records name it: an anytime plan of a scenario is `anytime:NAME`, and
    /// `anytime:NAME@Ts` under a time limit of `T` seconds (a budget, as a peer's records say).
    fn planner_name(&self, time_limit: Option<Duration>) -> String {
        let name = Planner {
            algorithm: self.planner,
            weight: self.weight,
        }
        .name();
        match &self.problem {
            ProblemSpec::Scenario { problem, .. } if problem.planning.anytime => {
                match self.time_limit(time_limit) {
                    Some(limit) => format!("anytime:{name}@{}s", limit.as_secs_f64()),
                    None => format!("anytime:{name}"),
                }
            }
            _ => name,
        }
    }

    fn record(&self, outcome: Outcome, time_limit: Option<Duration>) -> Record {
        let total = outcome.stats.elapsed.as_secs_f64();
        let evaluating = outcome.evaluating.as_secs_f64().min(total);
        Record {
            job: self.index,
            planner: self.planner_name(time_limit),
            lookahead: self.planner.lookahead(),
            problem: self.problem.name(),
            seed: self.seed,
            run: self.run,
            time_limit: self.time_limit(time_limit).map(|limit| limit.as_secs_f64()),
            digest: self.problem.digest(),
            status: outcome.status.into(),
            solved: outcome.status == "solved",
            cost: outcome.cost,
            path_edges: outcome.path_edges,
            optimal: outcome.optimal,
            time_total: total,
            time_first_solution: (outcome.status == "solved")
                .then(|| outcome.first_solution.unwrap_or(total).min(total)),
            bound: outcome
                .solutions
                .last()
                .map(|last| last.bound)
                .filter(|bound| bound.is_finite() && outcome.status == "solved"),
            anytime: outcome.solutions.iter().map(CurvePoint::from).collect(),
            time_evaluating: evaluating,
            time_searching: total - evaluating,
            expansions: outcome.stats.expansions,
            edge_evaluations: outcome.stats.edge_evaluations,
            collision_checks: outcome.collision_checks,
            cache_hits: outcome.cache_hits,
            rewires: outcome.stats.lazy.rewired,
            reexpansions: outcome.stats.lazy.reexpanded,
            executed_sigma_length: outcome.sigma_lengths.0,
            least_sigma_length: outcome.sigma_lengths.1,
            peak_memory_bytes: PeakAllocator::peak(),
            error: outcome.error,
            machine: machine(),
            version: env!("CARGO_PKG_VERSION").into(),
        }
    }
}

fn failed(error: String) -> Outcome {
    Outcome {
        status: "error",
        cost: None,
        path_edges: None,
        optimal: true,
        stats: Stats::default(),
        evaluating: Duration::ZERO,
        cache_hits: 0,
        collision_checks: 0,
        sigma_lengths: (None, None),
        first_solution: None,
        solutions: Vec::new(),
        error: Some(error),
    }
}

/// A metric that times its cost calls.
struct Timed<M> {
    inner: std::cell::RefCell<M>,
    time: std::cell::Cell<Duration>,
}

impl<M> Timed<M> {
    fn new(inner: M) -> Self {
        Self {
            inner: std::cell::RefCell::new(inner),
            time: std::cell::Cell::new(Duration::ZERO),
        }
    }
}

impl<S, E, M: Metric<S, E>> Metric<S, E> for &Timed<M> {
    fn cost(&mut self, from: &S, to: &S, edge: E) -> Option<f64> {
        let started = std::time::Instant::now();
        let cost = self.inner.borrow_mut().cost(from, to, edge);
        self.time.set(self.time.get() + started.elapsed());
        cost
    }

    fn estimate(&self, from: &S, to: &S, edge: E) -> f64 {
        self.inner.borrow().estimate(from, to, edge)
    }

    fn min_cost(&self) -> f64 {
        self.inner.borrow().min_cost()
    }

    fn route_dependent(&self) -> bool {
        self.inner.borrow().route_dependent()
    }

    fn settle(&mut self, state: &S, parent: Option<&S>) {
        self.inner.borrow_mut().settle(state, parent);
    }
}

/// The machine: its host name and [kind](machine_kind), as far as the system tells.
pub fn machine() -> String {
    static MACHINE: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    MACHINE
        .get_or_init(|| {
            let host = std::fs::read_to_string("/etc/hostname")
                .ok()
                .map(|h| h.trim().to_owned())
                .filter(|h| !h.is_empty())
                .unwrap_or_else(|| "unknown host".into());
            format!("{host}; {}", machine_kind())
        })
        .clone()
}

/// The kind of machine: its CPU model and number of logical CPUs, whatever share of them this
/// process may use (the nodes of a cluster partition are one kind, whatever their host names
/// and a job's allocation).
pub fn machine_kind() -> String {
    static KIND: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    KIND.get_or_init(|| {
        let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let cpu = info
            .lines()
            .find(|l| l.starts_with("model name"))
            .and_then(|l| l.split_once(':'))
            .map_or_else(
                || "unknown CPU".into(),
                |(_, model)| model.trim().to_owned(),
            );
        let listed = info.lines().filter(|l| l.starts_with("processor")).count();
        let cores = if listed > 0 {
            listed
        } else {
            std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
        };
        format!("{cpu}; {cores} cores")
    })
    .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With as many shards as planners, dealing in sweep order would give each shard a single
    /// planner; the shuffled deal mixes them.
    #[test]
    fn shards_mix_planners() {
        let planners = Algorithm::parse_list("astar,lra:inf").unwrap();
        let sweep = jobs(&[ProblemSpec::PartConn], &planners, 50, 1);
        for k in 1..=2 {
            let part = shard(sweep.clone(), k, 2).unwrap();
            let astar = part
                .iter()
                .filter(|j| j.planner == Algorithm::AStar)
                .count();
            assert!(
                (15..=35).contains(&astar),
                "shard {k}: {astar} of {} are A*",
                part.len()
            );
        }
    }
}
