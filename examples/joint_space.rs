//! The joint-space planner on every scenario file, against Covariant A\* in task space (with 1 to
//! 8 configuration classes a cell) and the least motion: cost over the bound, time, edge
//! evaluations and collision checks, for A\* and LRA\* at several resolutions, and the
//! convergence of the cost as the joint lattice is refined.
//!
//! ```text
//! cargo run --release --example joint_space                         # scenarios/, K = 32, 64, 128
//! cargo run --release --example joint_space -- --steps 32,64 --planners astar,lra:1
//! cargo run --release --example joint_space -- --scenarios my-scenarios/ --out figures/
//! ```
//!
//! Every plan is checked: it is never below the least motion, and Dijkstra, A\* and LRA\* find
//! one lattice cost (at the smallest resolution listed); a failed check is an error.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use covplan::planner::{Algorithm, PlanReport, Space};
use covplan::render::{Series, line_chart};
use covplan::scenario::{Problem, files_in};
use indicatif::{ProgressBar, ProgressStyle};

/// Joint-space planning against task-space planning and the least motion.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// The folder of scenario files.
    #[arg(long, default_value = "scenarios")]
    scenarios: PathBuf,
    /// Configuration classes a cell for the task-space plans (each a row).
    #[arg(long, value_delimiter = ',', default_value = "1,2,4,8")]
    classes: Vec<u32>,
    /// Joint lattice resolutions: angles a turn per joint.
    #[arg(long, value_delimiter = ',', default_value = "32,64,128")]
    steps: Vec<u32>,
    /// The joint-space searches.
    #[arg(long, value_delimiter = ',', default_value = "astar,lra:1", value_parser = Algorithm::parse)]
    planners: Vec<Algorithm>,
    /// Stop a search after this many seconds.
    #[arg(long, default_value_t = 60.0)]
    time_limit: f64,
    /// Directory for the convergence figure (SVG).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Skip the figure.
    #[arg(long)]
    no_figures: bool,
}

/// One plan of one scenario.
struct Row {
    planner: String,
    steps: Option<u32>,
    report: PlanReport,
}

impl Row {
    fn executed(&self) -> Option<f64> {
        self.report.executed_sigma_length
    }

    fn ratio(&self) -> Option<f64> {
        Some(self.executed()? / self.report.least_sigma_length?)
    }
}

fn cell(value: Option<f64>, digits: usize) -> String {
    value.map_or_else(|| "—".into(), |v| format!("{v:.digits$}"))
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<(), String> {
    let files = files_in(&args.scenarios)
        .map_err(|e| format!("cannot list {}: {e}", args.scenarios.display()))?;
    let problems = files
        .iter()
        .map(|file| Problem::load(file).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>()?;
    let limit = Duration::try_from_secs_f64(args.time_limit)
        .map_err(|_| format!("time limit {}: seconds, > 0", args.time_limit))?;
    let mut steps = args.steps.clone();
    steps.sort_unstable();
    let total = problems.len() * (args.classes.len() + steps.len() * args.planners.len() + 1);
    let progress = ProgressBar::new(total as u64).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} [{elapsed}, ETA {eta}]")
            .map_err(|e| e.to_string())?,
    );
    let mut all: Vec<(String, Vec<Row>)> = Vec::new();
    for problem in &problems {
        progress.set_message(problem.name().to_owned());
        let rows = measure(
            problem,
            &args.classes,
            &steps,
            &args.planners,
            limit,
            &progress,
        )?;
        all.push((problem.name().to_owned(), rows));
    }
    progress.finish_and_clear();
    print_plans(&all);
    let series = print_convergence(&all, &steps);
    if !args.no_figures {
        std::fs::create_dir_all(&args.out)
            .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
        let file = args.out.join("joint-space-convergence.svg");
        let categories: Vec<String> = steps.iter().map(|k| format!("K = {k}")).collect();
        line_chart(
            &file,
            "Joint-space planning: executed Σ-length above the least motion",
            (
                "joint lattice resolution (angles a turn)",
                "% above the least motion",
            ),
            &categories,
            &series,
            false,
        )
        .map_err(|e| e.to_string())?;
        eprintln!("wrote {}", file.display());
    }
    Ok(())
}

/// Plans `problem` in task space with its own settings and each number of `classes`, and in
/// joint space with each of `planners` at each resolution; checks the plans.
fn measure(
    problem: &Problem,
    classes: &[u32],
    steps: &[u32],
    planners: &[Algorithm],
    limit: Duration,
    progress: &ProgressBar,
) -> Result<Vec<Row>, String> {
    let solve = |space, algorithm, steps: Option<u32>, classes: u32| -> Result<Row, String> {
        let mut chosen = problem.clone();
        let planning = &mut chosen.planning;
        planning.space = space;
        planning.classes = classes;
        planning.limits.time_limit = Some(limit);
        if let Some(algorithm) = algorithm {
            planning.algorithm = algorithm;
        }
        if let Some(steps) = steps {
            planning.joint_steps = steps;
        }
        let solution = chosen
            .solve(false)
            .map_err(|e| format!("{}: {e}", problem.name()))?;
        progress.inc(1);
        let algorithm = chosen.planning.algorithm;
        Ok(Row {
            planner: match space {
                Space::Joint => format!("joint {algorithm}"),
                _ if classes > 1 => format!("task {algorithm}, {classes} classes"),
                _ => format!("task {algorithm}"),
            },
            steps,
            report: solution.plan,
        })
    };
    let mut rows = classes
        .iter()
        .map(|&c| solve(Space::Task, None, None, c))
        .collect::<Result<Vec<_>, _>>()?;
    for &k in steps {
        for &algorithm in planners {
            rows.push(solve(Space::Joint, Some(algorithm), Some(k), 1)?);
        }
    }
    // The checks: Dijkstra's lattice cost at the coarsest resolution is every search's.
    let mut exact = problem.clone();
    exact.planning.shortcut = false;
    exact.planning.space = Space::Joint;
    exact.planning.joint_steps = steps[0];
    exact.planning.limits.time_limit = Some(limit);
    let mut lattice_costs = Vec::new();
    for algorithm in [Algorithm::Dijkstra].iter().chain(planners) {
        exact.planning.algorithm = *algorithm;
        let plan = exact.solve(false).map_err(|e| e.to_string())?.plan;
        lattice_costs.push((*algorithm, plan.cost));
    }
    progress.inc(1);
    let (_, optimum) = lattice_costs[0];
    for (algorithm, cost) in &lattice_costs {
        if let (Some(a), Some(b)) = (optimum, cost)
            && (a - b).abs() > 1e-9
        {
            return Err(format!(
                "{}: {algorithm} finds lattice cost {b}, Dijkstra {a} (K = {})",
                problem.name(),
                steps[0]
            ));
        }
    }
    for row in &rows {
        let plan = &row.report;
        if let (Some(cost), Some(executed), Some(least)) = (
            plan.cost,
            plan.executed_sigma_length,
            plan.least_sigma_length,
        ) {
            if row.steps.is_some() && (cost - executed).abs() > 1e-9 {
                return Err(format!(
                    "{}, {}: cost {cost} is not the Σ-length {executed} of its motion",
                    problem.name(),
                    row.planner
                ));
            }
            if executed < least - 1e-9 {
                return Err(format!(
                    "{}, {}: Σ-length {executed} below the least motion {least}",
                    problem.name(),
                    row.planner
                ));
            }
        }
    }
    Ok(rows)
}

/// The table of every plan.
fn print_plans(all: &[(String, Vec<Row>)]) {
    println!(
        "| scenario | planner | K | executed Σ-length | ÷ least | lattice cost | time (ms) | \
         expansions | edge evaluations | collision checks |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (name, rows) in all {
        for row in rows {
            let plan = &row.report;
            println!(
                "| {name} | {} | {} | {} | {} | {} | {:.1} | {} | {} | {} |",
                row.planner,
                row.steps.map_or_else(|| "—".into(), |k| k.to_string()),
                cell(row.executed(), 4),
                cell(row.ratio(), 3),
                cell(plan.lattice_cost, 4),
                plan.stats.elapsed.as_secs_f64() * 1e3,
                plan.stats.expansions,
                plan.stats.edge_evaluations,
                plan.arm_stats.collision_checks,
            );
        }
    }
}

/// The convergence table, and its series for the figure: per problem, the percentage above the
/// least motion at each resolution.
fn print_convergence(all: &[(String, Vec<Row>)], steps: &[u32]) -> Vec<Series> {
    println!();
    println!(
        "Convergence: the best joint-space Σ-length at each K over the least motion to the goal \
         (obstacles ignored)"
    );
    println!();
    let header: Vec<String> = steps.iter().map(|k| format!("K = {k}")).collect();
    println!("| scenario | least motion | {} |", header.join(" | "));
    println!("|---|---|{}", "---|".repeat(steps.len()));
    let mut series = Vec::new();
    for (name, rows) in all {
        // The joint-space plans' own bound: they plan to the goal itself, where the task lattice
        // plans to the lattice point nearest it.
        let least = rows
            .iter()
            .find(|row| row.steps.is_some())
            .and_then(|row| row.report.least_sigma_length);
        let best: Vec<Option<f64>> = steps
            .iter()
            .map(|&k| {
                rows.iter()
                    .filter(|row| row.steps == Some(k))
                    .filter_map(Row::executed)
                    .reduce(f64::min)
            })
            .collect();
        let shown: Vec<String> = best
            .iter()
            .map(|b| match (b, least) {
                (Some(b), Some(l)) => format!("{b:.4} ({:.3}×)", b / l),
                _ => "—".into(),
            })
            .collect();
        println!("| {name} | {} | {} |", cell(least, 4), shown.join(" | "));
        series.push(Series {
            label: name.clone(),
            values: best
                .iter()
                .map(|b| match (b, least) {
                    (Some(b), Some(l)) => 100.0 * (b / l - 1.0),
                    _ => f64::NAN,
                })
                .collect(),
        });
    }
    series
}
