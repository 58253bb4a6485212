//! LRA\* against A\*: Dellin & Srinivasa's LazySP benchmarks (UnitSquare, PartConn), the
//! lookahead sweep on the paper's covariant lattice, with edge evaluation at its real cost and
//! with an added delay per evaluation (emulating collision checks), and the sweep on the
//! scenarios with obstacles, where the collision checks are real.
//!
//! ```text
//! cargo run --release --example lazy_benchmarks            # everything, figures into out/
//! cargo run --release --example lazy_benchmarks -- --quick # fewer problems, no 100 µs delay
//! cargo run --release --example lazy_benchmarks -- --only obstacles   # one part
//! ```
//!
//! Every lazy result is checked against A\*'s cost on the same problem; a mismatch is an error.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Parser;
use covplan::kinematics::IkSettings;
use covplan::lattice::Se2Cell;
use covplan::metric::{ArmMetric, ArmNodes, CertifiedBound, EdgeCost, IkPolicy};
use covplan::paper::Scenario;
use covplan::planner::Algorithm;
use covplan::render::{Series, line_chart};
use covplan::scenario::Problem;
use covplan::search::{
    AStar, GoalState, Heuristic, INFINITE_LOOKAHEAD, LraStar, Metric, MetricStats, Path as Found,
    SearchError, Stats, Zero,
};
use covplan::sweep::families::{
    BoxPlacement, RoadmapCosts, RoadmapGraph, StraightLineTo, in_boxes, part_conn, unit_square,
    unit_square_boxes,
};
use indicatif::{ProgressBar, ProgressStyle};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// Lazy Receding-Horizon A* against A*: LazySP benchmarks and the covariant lattice.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Directory for the figures (SVG).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Fewer problems, and no 100 µs delay.
    #[arg(long)]
    quick: bool,
    /// Skip the figures.
    #[arg(long)]
    no_figures: bool,
    /// Run only these parts (all by default).
    #[arg(long, value_enum, value_delimiter = ',')]
    only: Vec<Part>,
}

/// A part of the benchmark.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Part {
    /// UnitSquare and PartConn.
    Dellin,
    /// The lookahead sweep on the paper's covariant lattice.
    Covariant,
    /// The scenarios with obstacles.
    Obstacles,
}

const LOOKAHEADS: [u32; 6] = [1, 2, 4, 8, 16, INFINITE_LOOKAHEAD];

fn lookahead_name(alpha: u32) -> String {
    if alpha == INFINITE_LOOKAHEAD {
        "∞".to_string()
    } else {
        alpha.to_string()
    }
}

// ---------------------------------------------------------------------------------------------
// Explicit graphs with estimates and true costs (UnitSquare, PartConn)
// ---------------------------------------------------------------------------------------------

/// Per planner: evaluations, total and evaluation time over a family of problems.
#[derive(Default, Clone)]
struct Tally {
    evaluations: Vec<f64>,
    total: Duration,
    evaluating: Duration,
}

impl Tally {
    /// Mean and standard error of the evaluations.
    fn mean(&self) -> (f64, f64) {
        let n = self.evaluations.len() as f64;
        let mean = self.evaluations.iter().sum::<f64>() / n;
        let variance = self
            .evaluations
            .iter()
            .map(|x| (x - mean).powi(2))
            .sum::<f64>()
            / (n - 1.0);
        (mean, (variance / n).sqrt())
    }
}

/// Runs A* and LRA* at every lookahead on one problem, checks their costs agree, and adds to
/// the tallies (A* first).
fn compare_on<H: Heuristic<u32> + Copy>(
    graph: &RoadmapGraph,
    start: u32,
    goal: u32,
    heuristic: H,
    tallies: &mut [Tally],
) -> Result<(), String> {
    let costs = graph.costs();
    let (reference, stats) =
        outcome(AStar::new(graph, &costs, heuristic).search(&start, GoalState(goal)))?;
    record(&mut tallies[0], &costs, &stats);
    for (i, alpha) in LOOKAHEADS.into_iter().enumerate() {
        let costs = graph.costs();
        let (found, stats) = outcome(
            LraStar::new(graph, &costs, heuristic)
                .lookahead(alpha)
                .search(&start, GoalState(goal)),
        )?;
        if !agree(found, reference) {
            return Err(format!("α = {alpha}: LRA* {found:?}, A* {reference:?}"));
        }
        record(&mut tallies[i + 1], &costs, &stats);
    }
    Ok(())
}

/// A search's cost (`None`: no path) and statistics; any other error as text.
fn outcome(result: Result<Found<u32>, SearchError<u32>>) -> Result<(Option<f64>, Stats), String> {
    match result {
        Ok(path) => Ok((Some(path.cost), path.stats)),
        Err(SearchError::NoPath { stats }) => Ok((None, stats)),
        Err(error) => Err(error.to_string()),
    }
}

/// Whether two searches found the same cost, or both no path.
fn agree(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() <= 1e-9 * b.max(1.0),
        (None, None) => true,
        _ => false,
    }
}

fn record(tally: &mut Tally, costs: &RoadmapCosts<'_>, stats: &Stats) {
    tally.evaluations.push(costs.evaluated() as f64);
    tally.total += stats.elapsed;
    tally.evaluating += costs.time();
}

fn planners() -> Vec<String> {
    std::iter::once("A*".to_string())
        .chain(
            LOOKAHEADS
                .iter()
                .map(|&a| format!("LRA* α = {}", lookahead_name(a))),
        )
        .collect()
}

fn print_tallies(title: &str, tallies: &[Tally]) {
    println!("\n{title}\n");
    println!("| planner | edge evaluations (mean ± s.e.) | total time (ms) | evaluating (ms) |");
    println!("|---|---:|---:|---:|");
    for (name, tally) in planners().iter().zip(tallies) {
        let (mean, error) = tally.mean();
        println!(
            "| {name} | {mean:.2} ± {error:.2} | {:.1} | {:.1} |",
            tally.total.as_secs_f64() * 1e3,
            tally.evaluating.as_secs_f64() * 1e3
        );
    }
}

/// The seed of the UnitSquare problems.
const UNIT_SQUARE_SEED: u64 = 1;

/// `count` start/goal pairs of distinct roadmap vertices, each vertex accepted by `usable`
/// (none if fewer than two are).
fn start_goal_pairs(
    rng: &mut StdRng,
    count: usize,
    usable: impl Fn(u32) -> bool,
) -> Vec<(u32, u32)> {
    if (0..100).filter(|&v| usable(v)).nth(1).is_none() {
        return Vec::new();
    }
    (0..count)
        .map(|_| {
            loop {
                let (s, g) = (rng.random_range(0..100), rng.random_range(0..100));
                if s != g && usable(s) && usable(g) {
                    break (s, g);
                }
            }
        })
        .collect()
}

fn unit_square_benchmark(fields: usize, pairs: usize) -> Result<Vec<Tally>, String> {
    let mut rng = StdRng::seed_from_u64(UNIT_SQUARE_SEED);
    let pairs = start_goal_pairs(&mut rng, pairs, |_| true);
    let mut tallies = vec![Tally::default(); 1 + LOOKAHEADS.len()];
    for _ in 0..fields {
        let graph = unit_square(&unit_square_boxes(&mut rng, BoxPlacement::default()));
        for &(start, goal) in &pairs {
            let heuristic = StraightLineTo::new(&graph, goal);
            compare_on(&graph, start, goal, heuristic, &mut tallies)?;
        }
    }
    print_tallies(
        &format!(
            "UnitSquare: {fields} fields × {} start/goal pairs (seed {UNIT_SQUARE_SEED}); published LazySP-Forward: 27.29",
            pairs.len()
        ),
        &tallies,
    );
    Ok(tallies)
}

/// A reading of the UnitSquare generator, which the LazySP papers describe only in outline.
struct Reading {
    name: &'static str,
    placement: BoxPlacement,
    /// Start and goal drawn per field among the vertices outside every box, instead of one set
    /// of pairs among all vertices for every field.
    free_endpoints: bool,
    /// Count only the problems that have a path.
    solvable_only: bool,
}

const READINGS: [Reading; 5] = [
    Reading {
        name: "box lower corners uniform (the table above)",
        placement: BoxPlacement::LowerCorner,
        free_endpoints: false,
        solvable_only: false,
    },
    Reading {
        name: "box centres uniform",
        placement: BoxPlacement::Centre,
        free_endpoints: false,
        solvable_only: false,
    },
    Reading {
        name: "boxes wholly inside the square",
        placement: BoxPlacement::Inside,
        free_endpoints: false,
        solvable_only: false,
    },
    Reading {
        name: "start and goal outside every box",
        placement: BoxPlacement::LowerCorner,
        free_endpoints: true,
        solvable_only: false,
    },
    Reading {
        name: "solvable problems only",
        placement: BoxPlacement::LowerCorner,
        free_endpoints: false,
        solvable_only: true,
    },
];

/// LazySP's and A*'s mean evaluations on UnitSquare under each reading of the generator.
fn unit_square_readings(fields: usize, pairs: usize) -> Result<(), String> {
    println!(
        "\nUnitSquare under readings of the generator ({fields} fields × {pairs} pairs, seed {UNIT_SQUARE_SEED}); published LazySP-Forward: 27.29\n"
    );
    println!("| reading | problems counted | with a path | LazySP (α = ∞) | A* |");
    println!("|---|---:|---:|---:|---:|");
    for reading in &READINGS {
        let mut rng = StdRng::seed_from_u64(UNIT_SQUARE_SEED);
        let fixed = start_goal_pairs(&mut rng, pairs, |_| true);
        let (mut lazy, mut astar) = (Tally::default(), Tally::default());
        let mut solvable = 0;
        for _ in 0..fields {
            let boxes = unit_square_boxes(&mut rng, reading.placement);
            let graph = unit_square(&boxes);
            let problems = if reading.free_endpoints {
                start_goal_pairs(&mut rng, pairs, |v| {
                    !in_boxes(&boxes, graph.points()[v as usize])
                })
            } else {
                fixed.clone()
            };
            for (start, goal) in problems {
                let heuristic = StraightLineTo::new(&graph, goal);
                let (costs_a, costs_l) = (graph.costs(), graph.costs());
                let (a, _) = outcome(
                    AStar::new(&graph, &costs_a, heuristic).search(&start, GoalState(goal)),
                )?;
                let (l, _) = outcome(
                    LraStar::new(&graph, &costs_l, heuristic)
                        .lookahead(INFINITE_LOOKAHEAD)
                        .search(&start, GoalState(goal)),
                )?;
                if !agree(l, a) {
                    return Err(format!("{}: LazySP {l:?}, A* {a:?}", reading.name));
                }
                solvable += usize::from(a.is_some());
                if a.is_some() || !reading.solvable_only {
                    lazy.evaluations.push(costs_l.evaluated() as f64);
                    astar.evaluations.push(costs_a.evaluated() as f64);
                }
            }
        }
        let ((lm, le), (am, ae)) = (lazy.mean(), astar.mean());
        println!(
            "| {} | {} | {solvable} of {} | {lm:.2} ± {le:.2} | {am:.2} ± {ae:.2} |",
            reading.name,
            lazy.evaluations.len(),
            fields * pairs
        );
    }
    Ok(())
}

fn part_conn_benchmark(graphs: usize) -> Result<Vec<Tally>, String> {
    const SEED: u64 = 42;
    let mut rng = StdRng::seed_from_u64(SEED);
    let mut tallies = vec![Tally::default(); 1 + LOOKAHEADS.len()];
    for _ in 0..graphs {
        let graph = part_conn(&mut rng);
        compare_on(&graph, 0, 99, Zero, &mut tallies)?;
    }
    print_tallies(
        &format!(
            "PartConn: {graphs} graphs, start 0, goal 99 (seed {SEED}); published LazySP-Forward: 35.86"
        ),
        &tallies,
    );
    Ok(tallies)
}

// ---------------------------------------------------------------------------------------------
// The covariant lattice
// ---------------------------------------------------------------------------------------------

/// A metric that spins for `delay` on every evaluation, as a collision check would.
struct Delayed<M> {
    inner: M,
    delay: Duration,
}

impl<M: Metric<Se2Cell, u8>> Metric<Se2Cell, u8> for Delayed<M> {
    fn cost(&mut self, from: &Se2Cell, to: &Se2Cell, edge: u8) -> Option<f64> {
        let started = Instant::now();
        let cost = self.inner.cost(from, to, edge);
        while started.elapsed() < self.delay {
            std::hint::spin_loop();
        }
        cost
    }
    fn estimate(&self, from: &Se2Cell, to: &Se2Cell, edge: u8) -> f64 {
        self.inner.estimate(from, to, edge)
    }
    fn stats(&self) -> MetricStats {
        self.inner.stats()
    }
}

/// One planner's run on the covariant lattice.
struct Sweep {
    evaluations: u64,
    millis: f64,
    ik_calls: u64,
}

fn covariant_sweep<const N: usize>(
    scenario: &Scenario<N>,
    delay: Duration,
    progress: &ProgressBar,
) -> Result<Vec<Sweep>, Box<dyn std::error::Error>> {
    let settings = IkSettings::default();
    let start_q = scenario.start_joints()?;
    let (lattice, goal) = scenario.lattice()?;
    let mut runs = Vec::new();
    let mut reference = None;
    for alpha in std::iter::once(None).chain(LOOKAHEADS.map(Some)) {
        // A fresh table per run, so that each counts its own inverse kinematics.
        let nodes = ArmNodes::new(
            scenario.arm,
            scenario.sigma,
            lattice.clone(),
            IkPolicy::Canonical { reference: start_q },
            settings,
        )?;
        let (s, g) = nodes.query(&scenario.start, &goal)?;
        let metric = ArmMetric::new(&nodes, EdgeCost::default())?;
        let heuristic = CertifiedBound::new(&metric, g);
        let delayed = Delayed {
            inner: metric,
            delay,
        };
        let before = nodes.stats();
        let path = match alpha {
            None => AStar::new(nodes.lattice(), delayed, heuristic).search(&s, GoalState(g))?,
            Some(alpha) => LraStar::new(nodes.lattice(), delayed, heuristic)
                .lookahead(alpha)
                .search(&s, GoalState(g))?,
        };
        let optimum = *reference.get_or_insert(path.cost);
        if (path.cost - optimum).abs() > 1e-9 * optimum {
            return Err(format!(
                "{}: α = {alpha:?} cost {} ≠ A* {optimum}",
                scenario.name, path.cost
            )
            .into());
        }
        progress.inc(1);
        runs.push(Sweep {
            evaluations: path.stats.edge_evaluations,
            millis: path.stats.elapsed.as_secs_f64() * 1e3,
            ik_calls: nodes.stats().since(&before).ik_calls,
        });
    }
    Ok(runs)
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    let figures = if args.no_figures {
        None
    } else {
        std::fs::create_dir_all(&args.out)?;
        Some(args.out.as_path())
    };
    let runs = |part| args.only.is_empty() || args.only.contains(&part);
    let categories: Vec<String> = planners()
        .iter()
        .map(|p| p.replace("LRA* α = ", "α = "))
        .collect();
    if runs(Part::Dellin) {
        let (fields, pairs, graphs) = if args.quick {
            (6, 10, 200)
        } else {
            (30, 30, 1000)
        };
        let unit = unit_square_benchmark(fields, pairs)?;
        unit_square_readings(fields, pairs)?;
        let part = part_conn_benchmark(graphs)?;
        if let Some(out) = figures {
            let series =
                [("UnitSquare", &unit), ("PartConn", &part)].map(|(label, tallies)| Series {
                    label: label.to_string(),
                    values: tallies.iter().map(|t| t.mean().0).collect(),
                });
            line_chart(
                &out.join("lazy-dellin.svg"),
                "LazySP benchmarks: mean edge evaluations",
                ("planner", "edge evaluations"),
                &categories,
                &series,
                true,
            )?;
        }
    }
    let delays: Vec<u64> = if args.quick {
        vec![0, 10]
    } else {
        vec![0, 10, 100]
    };
    let repeats = if args.quick { 1 } else { 5 };
    // The long parts, counted in planner runs: 3 arms × delays × planners, and 2 scenarios ×
    // (Dijkstra and the planners) × repeats.
    let planner_count = (1 + LOOKAHEADS.len()) as u64;
    let mut total = 0;
    if runs(Part::Covariant) {
        total += 3 * delays.len() as u64 * planner_count;
    }
    if runs(Part::Obstacles) {
        total += 2 * (planner_count + 1) * repeats as u64;
    }
    let progress = ProgressBar::new(total).with_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} planner runs, {elapsed} (ETA {eta})",
    )?);
    if runs(Part::Covariant) {
        covariant_report(&delays, figures, &categories, &progress)?;
    }
    if runs(Part::Obstacles) {
        obstacle_report(repeats, &progress)?;
    }
    progress.finish_and_clear();
    println!("\nrun time: {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}

/// The covariant sweep of one arm, by name.
fn sweep_named(
    name: &str,
    delay: Duration,
    progress: &ProgressBar,
) -> Result<Vec<Sweep>, Box<dyn std::error::Error>> {
    match name {
        "arm 1" => covariant_sweep(&Scenario::arm1(false)?, delay, progress),
        "arm 2" => covariant_sweep(&Scenario::arm2(false)?, delay, progress),
        _ => covariant_sweep(&Scenario::three_link()?, delay, progress),
    }
}

/// Sweeps the lookahead on the covariant lattice for each arm and delay; prints and draws it.
fn covariant_report(
    delays: &[u64],
    figures: Option<&std::path::Path>,
    categories: &[String],
    progress: &ProgressBar,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut evaluation_series = Vec::new();
    let mut time_series = Vec::new();
    println!(
        "\nCovariant lattice (canonical IK, trapezoid M, certified-bound estimates and heuristic)\n"
    );
    println!("| arm | delay (µs) | planner | edge evaluations | IK calls | total time (ms) |");
    println!("|---|---:|---|---:|---:|---:|");
    for name in ["arm 1", "arm 2", "3-link"] {
        for &delay in delays {
            let runs = sweep_named(name, Duration::from_micros(delay), progress)?;
            for (planner, run) in planners().iter().zip(&runs) {
                progress.suspend(|| {
                    println!(
                        "| {name} | {delay} | {planner} | {} | {} | {:.1} |",
                        run.evaluations, run.ik_calls, run.millis
                    );
                });
            }
            if delay == 0 {
                evaluation_series.push(Series {
                    label: name.to_string(),
                    values: runs.iter().map(|r| r.evaluations as f64).collect(),
                });
            }
            if name == "arm 1" {
                time_series.push(Series {
                    label: format!("arm 1, {delay} µs per evaluation"),
                    values: runs.iter().map(|r| r.millis).collect(),
                });
            }
        }
    }
    if let Some(out) = figures {
        line_chart(
            &out.join("lazy-covariant-evaluations.svg"),
            "Covariant lattice: edge evaluations",
            ("planner", "edge evaluations"),
            categories,
            &evaluation_series,
            false,
        )?;
        line_chart(
            &out.join("lazy-covariant-time.svg"),
            "Covariant lattice, arm 1: total planning time",
            ("planner", "time (ms)"),
            categories,
            &time_series,
            true,
        )?;
    }
    Ok(())
}

/// A\* and LRA\* on the scenarios with obstacles: median time of `repeats` runs.
fn obstacle_report(
    repeats: usize,
    progress: &ProgressBar,
) -> Result<(), Box<dyn std::error::Error>> {
    progress.suspend(|| {
        println!("\nScenarios with obstacles (real collision checks; median of {repeats} runs)\n");
        println!(
            "| scenario | planner | edge evaluations | configurations checked | collision time \
             (ms) | total time (ms) |"
        );
        println!("|---|---|---:|---:|---:|---:|");
    });
    for file in [
        "scenarios/narrow-passage.toml",
        "scenarios/cluttered-shelf.toml",
    ] {
        let mut problem = Problem::load(file)?;
        let mut reference = None;
        let runs = [Algorithm::Dijkstra, Algorithm::AStar]
            .into_iter()
            .chain(LOOKAHEADS.map(Algorithm::Lra));
        for (algorithm, planner) in runs.zip(["Dijkstra".to_string()].into_iter().chain(planners()))
        {
            problem.planning.algorithm = algorithm;
            let mut solutions = (0..repeats)
                .map(|_| {
                    progress.inc(1);
                    problem.solve(false)
                })
                .collect::<Result<Vec<_>, _>>()?;
            solutions.sort_by_key(|solution| solution.plan.stats.elapsed);
            let median = &solutions[repeats / 2];
            let cost = median
                .plan
                .cost
                .ok_or_else(|| format!("{file}: {planner} found no path"))?;
            let optimum = *reference.get_or_insert(cost);
            if (cost - optimum).abs() > 1e-9 * optimum {
                return Err(format!("{file}: {planner} cost {cost} ≠ Dijkstra's {optimum}").into());
            }
            let arm = &median.plan.arm_stats;
            progress.suspend(|| {
                println!(
                    "| {} | {planner} | {} | {} | {:.1} | {:.1} |",
                    problem.name(),
                    median.plan.stats.edge_evaluations,
                    arm.collision_checks,
                    arm.collision_time.as_secs_f64() * 1e3,
                    median.plan.stats.elapsed.as_secs_f64() * 1e3
                );
            });
        }
    }
    Ok(())
}
