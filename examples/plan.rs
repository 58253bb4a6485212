//! Plans a scenario file: `cargo run --release --example plan -- scenarios/narrow-passage.toml`.
//!
//! Options override the file's `[planner]` table. `--json` prints one JSON object (`solved`,
//! `cost`, `path`, `stats`, `settings`, ...); `--svg FILE` draws the workspace, the obstacles,
//! the path and the arm along it; `--export-edges FILE` writes every edge whose true cost the
//! search evaluated as CSV.
//!
//! Exit codes: 0 solved; 1 a bad scenario file or query (the message says what to fix); 2 a bad
//! command line (an unknown option, a bad option value, options that do not go together); 3 no
//! path exists; 4 a limit stopped the search; 5 the result could not be written. Statistics are
//! printed in every case the search ran.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use covplan::metric::CostRule;
use covplan::planner::{HeuristicKind, parse_lookahead, time_limit};
use covplan::render::{Trace, workspace_figure};
use covplan::scenario::{Choice, MetricKind, PolicyKind, Problem, SearchKind, Solution, Status};

/// Plan an arm's path through a scenario file's lattice, among its obstacles.
#[derive(Parser, Debug)]
#[command(version)]
struct Args {
    /// The scenario file (TOML); see `scenarios/` and the `covplan::scenario` docs.
    scenario: PathBuf,
    /// The search: dijkstra | astar | lra.
    #[arg(long, value_parser = SearchKind::parse)]
    algorithm: Option<SearchKind>,
    /// LRA*'s lookahead: an integer >= 1, or inf (LazySP).
    #[arg(long, value_parser = parse_lookahead)]
    lookahead: Option<u32>,
    /// The edge cost: covariant | mstar | euclidean.
    #[arg(long, value_parser = MetricKind::parse)]
    metric: Option<MetricKind>,
    /// How covariant costs are integrated: left | trapezoid | midpoint | gl2 | chord.
    #[arg(long, value_parser = CostRule::parse)]
    rule: Option<CostRule>,
    /// The IK policy: canonical | seeded.
    #[arg(long, value_parser = PolicyKind::parse)]
    ik: Option<PolicyKind>,
    /// The heuristic: certified | joint-distance | straight-line | none.
    #[arg(long, value_parser = HeuristicKind::parse)]
    heuristic: Option<HeuristicKind>,
    /// Stop after this many expansions.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    max_expansions: Option<u64>,
    /// Stop after this many seconds (rounded up to at least a nanosecond).
    #[arg(long, value_parser = positive_seconds)]
    time_limit: Option<Duration>,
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

fn positive_seconds(text: &str) -> Result<Duration, String> {
    let seconds = text
        .parse::<f64>()
        .map_err(|_| format!("`{text}`: seconds, a number"))?;
    time_limit(seconds)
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
    let mut problem = Problem::load(&args.scenario).map_err(|e| Failure::Input(e.to_string()))?;
    let planning = &mut problem.planning;
    planning.search = args.algorithm.unwrap_or(planning.search);
    if let Some(lookahead) = args.lookahead {
        if planning.search != SearchKind::Lra {
            return Err(Failure::Usage(
                "--lookahead applies only to --algorithm lra".into(),
            ));
        }
        planning.lookahead = lookahead;
    }
    planning.metric = args.metric.unwrap_or(planning.metric);
    planning.rule = args.rule.unwrap_or(planning.rule);
    planning.policy = args.ik.unwrap_or(planning.policy);
    planning.heuristic = args.heuristic.unwrap_or(planning.heuristic);
    if args.max_expansions.is_some() {
        planning.limits.max_expansions = args.max_expansions;
    }
    if args.time_limit.is_some() {
        planning.limits.time_limit = args.time_limit;
    }

    let solution = problem
        .solve(args.export_edges.is_some())
        .map_err(|e| Failure::Input(format!("{}: {e}", args.scenario.display())))?;
    if let Some(snapped) = &solution.snapped_goal {
        eprintln!("note: {snapped}");
    }
    if args.json {
        let json =
            serde_json::to_string_pretty(&solution).map_err(|e| Failure::Output(e.to_string()))?;
        println!("{json}");
    } else {
        print_summary(&solution);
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
    Ok(solution.status)
}

fn print_summary(solution: &Solution) {
    let s = &solution.settings;
    let lookahead = match s.lookahead {
        Some(alpha) => format!(" α={}", serde_json::to_string(&alpha).unwrap_or_default()),
        None => String::new(),
    };
    println!("scenario   {}", solution.scenario);
    println!(
        "planner    {}{lookahead}, metric {} ({} rule), IK {}, heuristic {}",
        s.algorithm, s.metric, s.rule, s.ik, s.heuristic
    );
    println!(
        "lattice    {} × {} × {} at h = {}; {} obstacles, links {} thick, checked every {} m",
        s.lattice_size[0],
        s.lattice_size[1],
        s.lattice_size[2],
        s.lattice_resolution,
        s.obstacles,
        s.thickness,
        s.collision_resolution
    );
    match solution.cost {
        Some(cost) => println!(
            "result     solved: cost {cost:.6}, {} edges",
            solution.path.len().saturating_sub(1)
        ),
        None => println!("result     not solved: {:?}", solution.status),
    }
    let st = &solution.stats;
    let arm = &solution.arm_stats;
    println!(
        "search     {:.3} s; {} expansions, {} edge evaluations, {} heap pushes",
        st.elapsed.as_secs_f64(),
        st.expansions,
        st.edge_evaluations,
        st.heap_pushes
    );
    println!(
        "metric     {} nodes solved ({:.3} s), {} configurations checked for collision \
         ({:.3} s), {} edges collide",
        arm.metric.node_computations,
        arm.metric.evaluation_time.as_secs_f64(),
        arm.collision_checks,
        arm.collision_time.as_secs_f64(),
        arm.colliding_edges
    );
}

/// The workspace with the path and the arm at a dozen points along it.
fn draw(
    problem: &Problem,
    solution: &Solution,
    file: &std::path::Path,
) -> Result<(), covplan::render::RenderError> {
    let path = &solution.path;
    let samples = 12.min(path.len());
    let arms = (0..samples)
        .map(|i| {
            path[i * (path.len() - 1) / (samples - 1).max(1)]
                .joints
                .clone()
        })
        .collect();
    let trace = Trace {
        label: match solution.cost {
            Some(cost) => format!(
                "{} ({}), cost {cost:.4}",
                solution.settings.algorithm, solution.settings.metric
            ),
            None => format!("{:?}", solution.status),
        },
        colour: (200, 40, 40),
        poses: path
            .iter()
            .map(|w| covplan::kinematics::Pose::new(w.x, w.y, w.phi))
            .collect(),
        arms,
    };
    let reach = problem.links().iter().sum();
    workspace_figure(file, problem.name(), reach, problem.workspace(), &trace)
}
