//! Plans a scenario file: `cargo run --release --example plan -- scenarios/narrow-passage.toml`.
//!
//! A spatial scenario file (its `[arm]` has `model`, `dh` or `urdf`, as
//! `scenarios/spatial/panda-shelf.toml`) is planned on its SE(3) lattice or, with
//! `--space joint`, on a joint-space roadmap; `--svg` then draws top and side views, and the
//! planar-only options (`--export-edges`, `--classes`, `--anytime`, the planar heuristics) are
//! refused.
//!
//! Options override the file's `[planner]` table. `--json` prints one JSON object (`solved`,
//! `cost`, `lattice_cost` in joint space, `path`, `executed_sigma_length`, `least_sigma_length`, `stats`, `settings`, ...);
//! `--svg FILE` draws the workspace, the obstacles,
//! the path and the arm along it; `--export-edges FILE` writes every edge whose true cost the
//! search evaluated as CSV.
//!
//! Exit codes: 0 solved; 1 a bad scenario file or query (the message says what to fix); 2 a bad
//! command line (an unknown option, a bad option value, options that do not go together); 3 no
//! path exists; 4 a limit stopped the search; 5 the result could not be written. Statistics are
//! printed in every case the search ran.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use covplan::kinematics::Pose;
use covplan::planner::Status;
use covplan::planner::{Choice, Lookahead, SettingsError, SettingsFile, Space};
use covplan::render::{Trace, workspace_figure};
use covplan::scenario::{Problem, Solution};

/// Plan an arm's path through a scenario file's lattice, among its obstacles.
///
/// The planner options override the file's `[planner]` table; the defaults shown are the
/// table's own.
#[derive(Parser, Debug)]
#[command(version)]
struct Args {
    /// The scenario file (TOML); see `scenarios/` and the `covplan::scenario` docs.
    scenario: PathBuf,
    /// The search: dijkstra | astar | astar:W (weighted A*) | lra | lra:N | lra:inf | ara (ARA*,
    /// first weight 3) | ara:E | focal (focal search, w = 2) | focal:W | bidijkstra | nba | lpa
    /// (the last three in task space) [default: astar]
    #[arg(long)]
    algorithm: Option<String>,
    /// LRA*'s lookahead: an integer >= 1, or inf (LazySP) [default: 1]
    #[arg(long)]
    lookahead: Option<String>,
    /// A*'s weight, >= 1 (weighted A*) [default: 1]
    #[arg(long)]
    weight: Option<f64>,
    /// The edge cost: covariant | mstar | euclidean [default: covariant]
    #[arg(long)]
    metric: Option<String>,
    /// How covariant costs are integrated: left | trapezoid | midpoint | gl2 | chord [default: trapezoid]
    #[arg(long)]
    rule: Option<String>,
    /// The Euclidean metric's metres per radian, > 0 [default: 1]
    #[arg(long)]
    heading_scale: Option<f64>,
    /// The IK policy: canonical | seeded [default: canonical]
    #[arg(long)]
    ik: Option<String>,
    /// The heuristic: certified | joint-distance | straight-line | none [default: certified]
    #[arg(long)]
    heuristic: Option<String>,
    /// Where to search: task | joint (the SE(2) lattice, or the joint lattice) [default: task]
    #[arg(long)]
    space: Option<String>,
    /// The joint lattice's angles a turn per joint, 4 to 4096 [default: 64]
    #[arg(long)]
    joint_steps: Option<i64>,
    /// Whether a joint-space path is shortened after the search: true | false [default: true]
    #[arg(long)]
    shortcut: Option<bool>,
    /// Whether joint space is planned coarse to fine within the time limit, keeping the best
    /// motion so far: true | false [default: false]
    #[arg(long)]
    anytime: Option<bool>,
    /// Configuration classes a cell of the task lattice holds, 1 to 16 (canonical IK from the
    /// start and from its shape with bends flipped) [default: 1]
    #[arg(long)]
    classes: Option<i64>,
    /// Stop after this many expansions, >= 1 [default: no limit]
    #[arg(long)]
    max_expansions: Option<i64>,
    /// Stop after this many seconds, > 0, rounded up to a nanosecond [default: no limit]
    #[arg(long)]
    time_limit: Option<f64>,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
    /// Draw the workspace, obstacles, path and arm to this SVG file.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Write the evaluated edges as CSV to this file.
    #[arg(long)]
    export_edges: Option<PathBuf>,
}

impl Args {
    /// The planner options, as a `[planner]` table would write them.
    fn overrides(&self) -> SettingsFile {
        SettingsFile {
            algorithm: self.algorithm.clone(),
            lookahead: self
                .lookahead
                .as_ref()
                .map(|text| match text.parse::<i64>() {
                    Ok(count) => Lookahead::Count(count),
                    Err(_) => Lookahead::Word(text.clone()),
                }),
            weight: self.weight,
            metric: self.metric.clone(),
            rule: self.rule.clone(),
            heading_scale: self.heading_scale,
            ik: self.ik.clone(),
            heuristic: self.heuristic.clone(),
            max_expansions: self.max_expansions,
            time_limit: self.time_limit,
            space: self.space.clone(),
            joint_steps: self.joint_steps,
            shortcut: self.shortcut,
            anytime: self.anytime,
            classes: self.classes,
        }
    }
}

/// A settings error in the words of the command line: the option, not the file's key.
fn option_error(error: &SettingsError) -> String {
    let option = format!("--{}", error.key().replace('_', "-"));
    match error {
        SettingsError::Invalid { message, .. } => format!("{option}: {message}"),
        SettingsError::OutOfRange { value, allowed, .. } => format!("{option} {value}: {allowed}"),
        _ => error.to_string(),
    }
}

/// Why the command failed, each with its exit code.
enum Failure {
    /// A bad scenario file or query: 1.
    Input(String),
    /// Options that do not go together: 2, as clap exits for a bad command line.
    Usage(String),
    /// An output that could not be written: 5.
    Output(String),
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(Status::Solved) => ExitCode::SUCCESS,
        Ok(Status::NoPath) => ExitCode::from(3),
        Ok(_) => ExitCode::from(4),
        Err(Failure::Input(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(1)
        }
        Err(Failure::Usage(message)) => {
            eprintln!("error: {message}\n\nFor more information, try '--help'.");
            ExitCode::from(2)
        }
        Err(Failure::Output(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(5)
        }
    }
}

fn run(args: &Args) -> Result<Status, Failure> {
    #[cfg(feature = "spatial")]
    if is_spatial_file(&args.scenario) {
        return spatial::run(args);
    }
    let mut problem = Problem::load(&args.scenario).map_err(|e| Failure::Input(e.to_string()))?;
    problem
        .planning
        .apply(&args.overrides())
        .and_then(|()| problem.planning.check(problem.links().len()))
        .map_err(|e| Failure::Usage(option_error(&e)))?;
    let solution = problem
        .solve(args.export_edges.is_some())
        .map_err(|e| Failure::Input(format!("{}: {e}", args.scenario.display())))?;
    if let (true, Some(snapped)) = (args.json, &solution.plan.snapped_goal) {
        // The text output says so itself.
        eprintln!("note: {snapped}");
    }
    if args.json {
        let json =
            serde_json::to_string_pretty(&solution).map_err(|e| Failure::Output(e.to_string()))?;
        println!("{json}");
    } else {
        println!("{solution}");
    }
    if let Some(file) = &args.export_edges {
        std::fs::write(file, solution.edges_csv())
            .map_err(|e| Failure::Output(format!("cannot write {}: {e}", file.display())))?;
        eprintln!(
            "wrote {} evaluated edges to {}",
            solution.evaluated_edges.len(),
            file.display()
        );
    }
    if let Some(file) = &args.svg {
        draw(&problem, &solution, file).map_err(|e| Failure::Output(e.to_string()))?;
        eprintln!("drew {}", file.display());
    }
    Ok(solution.plan.status)
}

/// Whether the file is a spatial scenario (an unreadable file is not: the planar loader says
/// why it cannot be read).
#[cfg(feature = "spatial")]
fn is_spatial_file(path: &std::path::Path) -> bool {
    use std::io::Read as _;
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|file| {
            file.take(covplan::scenario::MAX_FILE_BYTES + 1)
                .read_to_string(&mut text)
        })
        .is_ok_and(|_| covplan::scenario::is_spatial(&text))
}

/// Spatial scenario files: planned, printed and drawn.
#[cfg(feature = "spatial")]
mod spatial {
    use super::{Args, Failure, option_error};
    use covplan::planner::{PlanError, Status};
    use covplan::render::{SpatialTrace, spatial_extent, spatial_figure};
    use covplan::scenario::{SpatialProblem, SpatialScenario};

    pub(super) fn run(args: &Args) -> Result<Status, Failure> {
        if args.export_edges.is_some() {
            return Err(Failure::Usage(
                "--export-edges: edges are exported for planar scenarios only".to_owned(),
            ));
        }
        match SpatialScenario::load(&args.scenario) {
            Ok(SpatialScenario::Six(mut problem)) => plan(&mut problem, args),
            Ok(SpatialScenario::Seven(mut problem)) => plan(&mut problem, args),
            Ok(_) => Err(Failure::Input(
                "arms of 6 or 7 joints are planned".to_owned(),
            )),
            Err(error) => Err(Failure::Input(error.to_string())),
        }
    }

    fn plan<const N: usize>(
        problem: &mut SpatialProblem<N>,
        args: &Args,
    ) -> Result<Status, Failure> {
        problem
            .planning
            .apply(&args.overrides())
            .and_then(|()| problem.planning.check(N))
            .map_err(|e| Failure::Usage(option_error(&e)))?;
        let solution = problem.solve().map_err(|e| match e {
            // Settings a spatial plan does not take are options that do not go together.
            PlanError::Settings(error) => Failure::Usage(option_error(&error)),
            _ => Failure::Input(format!("{}: {e}", args.scenario.display())),
        })?;
        if args.json {
            let json = serde_json::to_string_pretty(&solution)
                .map_err(|e| Failure::Output(e.to_string()))?;
            println!("{json}");
        } else {
            println!("{solution}");
        }
        if let Some(file) = &args.svg {
            let joints: Vec<_> = solution
                .path
                .iter()
                .map(|waypoint| covplan::kinematics::Joints::<N>::from_row_slice(&waypoint.q))
                .collect();
            let label = match solution.cost {
                Some(cost) => format!(
                    "{} ({} space), cost {cost:.4}",
                    solution.settings.algorithm, solution.space
                ),
                None => solution.status.to_string(),
            };
            let trace = SpatialTrace::of_motion(&problem.arm, &joints, label, (200, 40, 40));
            let extent = spatial_extent(&problem.lattice);
            spatial_figure(file, &problem.name, extent, &problem.workspace, &[trace])
                .map_err(|e| Failure::Output(e.to_string()))?;
            eprintln!("drew {}", file.display());
        }
        Ok(solution.status)
    }
}

/// The end effector's pose of an arm with links `links` at the joint angles `q`.
fn pose_of(links: &[f64], q: &[f64]) -> Pose {
    let (mut x, mut y, mut phi) = (0.0, 0.0, 0.0);
    for (length, angle) in links.iter().zip(q) {
        phi += angle;
        x += length * phi.cos();
        y += length * phi.sin();
    }
    Pose::new(x, y, phi)
}

/// The workspace with the path and the arm at a dozen points along it.
fn draw(
    problem: &Problem,
    solution: &Solution,
    file: &std::path::Path,
) -> Result<(), covplan::render::RenderError> {
    let path = &solution.plan.path;
    let samples = 12.min(path.len());
    let arms = (0..samples)
        .map(|i| {
            path[i * (path.len() - 1) / (samples - 1).max(1)]
                .joints
                .clone()
        })
        .collect();
    let planner = &solution.settings.planner;
    let (space, poses) = match planner.space {
        // A joint step is a curve in the plane: drawn through 16 points.
        Space::Joint => (
            "joint space".to_owned(),
            path.windows(2)
                .flat_map(|pair| {
                    (0..16).map(move |i| {
                        let t = f64::from(i) / 16.0;
                        let q: Vec<f64> = pair[0]
                            .q
                            .iter()
                            .zip(&pair[1].q)
                            .map(|(a, b)| a + (b - a) * t)
                            .collect();
                        pose_of(problem.links(), &q)
                    })
                })
                .chain(path.last().map(covplan::planner::Waypoint::pose))
                .collect(),
        ),
        _ => (
            planner.metric.name().to_owned(),
            path.iter().map(covplan::planner::Waypoint::pose).collect(),
        ),
    };
    let trace = Trace {
        label: match solution.plan.cost {
            Some(cost) => format!("{} ({space}), cost {cost:.4}", planner.algorithm),
            None => solution.plan.status.to_string(),
        },
        colour: (200, 40, 40),
        poses,
        arms,
    };
    let reach = problem.links().iter().sum();
    workspace_figure(file, problem.name(), reach, problem.workspace(), &trace)
}
