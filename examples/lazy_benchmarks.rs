//! LRA\* against A\*: Dellin & Srinivasa's LazySP benchmarks (UnitSquare, PartConn), the
//! lookahead sweep on the paper's covariant lattice, with edge evaluation at its real cost and
//! with an added delay per evaluation (emulating collision checks), and the sweep on the
//! scenarios with obstacles, where the collision checks are real.
//!
//! ```text
//! cargo run --release --example lazy_benchmarks            # everything, figures into out/
//! cargo run --release --example lazy_benchmarks -- --quick # fewer problems, no 100 µs delay
//! cargo run --release --example lazy_benchmarks -- --only obstacles   # one part
//! cargo run --release --example lazy_benchmarks -- --only dellin --seeds 20   # and the s.e. checked
//! ```
//!
//! Every lazy result is checked against A\*'s cost on the same problem; a mismatch is an error.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Parser;
use covplan::kinematics::IkSettings;
use covplan::lattice::Se2Cell;
use covplan::metric::{ArmMetric, ArmNodes, CertifiedBound, EdgeCost, IkPolicy, weighted_length};
use covplan::paper::Scenario;
use covplan::planner::Algorithm;
use covplan::render::{Series, line_chart};
use covplan::scenario::Problem;
use covplan::search::{
    AStar, GoalState, Heuristic, INFINITE_LOOKAHEAD, LazySp, LraStar, Metric, MetricStats,
    Path as Found, SearchError, Selector, Stats, Zero,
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
    /// Also run UnitSquare under seeds 1 to this, and compare the spread of the means with the
    /// standard errors (0: not).
    #[arg(long, default_value_t = 0)]
    seeds: u64,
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

/// How a family's problems were drawn, which decides the standard error of their mean.
#[derive(Clone, Copy, Debug)]
enum Design {
    /// Independent problems (PartConn draws a fresh graph for each).
    Independent,
    /// Every field with the same `pairs` start/goal pairs, field-major: fields × pairs crossed.
    Crossed { pairs: usize },
    /// Each field with `pairs` start/goal pairs of its own, field-major: pairs nested in fields.
    Nested { pairs: usize },
}

/// The standard error of the mean of `values`, each counted or not (`counted`), under `design`.
///
/// The mean is the ratio `Σ zᵢyᵢ / Σ zᵢ` with `zᵢ` 1 for a counted problem; its variance is
/// that of the mean of the linearised values `dᵢ = zᵢ (yᵢ − ȳ) / z̄` (the delta method), which
/// are the centred values themselves when every problem counts.
///
/// * Independent problems: the usual `s / √n`. Right for PartConn, whose 1000 graphs are drawn
///   independently.
/// * Crossed (UnitSquare: 30 fields × the same 30 start/goal pairs): the value of field `f` and
///   pair `p` is `μ + a_f + b_p + e_fp`, with field effects `a` (variance `σ²_F`), pair effects
///   `b` (`σ²_P`) and the rest `e` (`σ²_E`) independent. The grand mean then has variance
///   `σ²_F / F + σ²_P / P + σ²_E / (F P)`. The components come from the two-way ANOVA mean
///   squares by the method of moments, `σ²_F = (MS_F − MS_E) / P`, `σ²_P = (MS_P − MS_E) / F`,
///   `σ²_E = MS_E`, each clipped at 0. The naive `s / √(F P)` treats the 900 problems as
///   independent, but problems that share a field, or a start and goal, are alike, so it
///   understates the spread.
/// * Nested (pairs drawn per field): `σ²_F / F + σ²_E / (F P)`, which is the variance of the
///   field means over `F`.
///
/// References: S. R. Searle, G. Casella, C. E. McCulloch, *Variance Components*, Wiley, 1992,
/// ch. 4 (ANOVA estimation of variance components, two-way crossed classification); A. B. Owen,
/// "The pigeonhole bootstrap", *Annals of Applied Statistics* 1(2), 2007 (the variance of the
/// mean of a crossed random-effects array).
fn standard_error(values: &[f64], counted: &[bool], design: Design) -> f64 {
    let n = values.len();
    let weight = counted.iter().filter(|&&c| c).count() as f64 / n as f64;
    let mean = mean_of(values, counted);
    let d: Vec<f64> = values
        .iter()
        .zip(counted)
        .map(|(&y, &c)| if c { (y - mean) / weight } else { 0.0 })
        .collect();
    let average = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len() as f64;
    let grand = average(&d);
    match design {
        Design::Independent => {
            let variance = d.iter().map(|x| (x - grand).powi(2)).sum::<f64>() / (n as f64 - 1.0);
            (variance / n as f64).sqrt()
        }
        Design::Nested { pairs } => {
            let rows: Vec<f64> = d.chunks(pairs).map(average).collect();
            let f = rows.len() as f64;
            let variance = rows.iter().map(|r| (r - grand).powi(2)).sum::<f64>() / (f - 1.0);
            (variance / f).sqrt()
        }
        Design::Crossed { pairs } => {
            let rows: Vec<f64> = d.chunks(pairs).map(average).collect();
            let columns: Vec<f64> = (0..pairs)
                .map(|p| average(&d.iter().skip(p).step_by(pairs).copied().collect::<Vec<_>>()))
                .collect();
            let (f, p) = (rows.len() as f64, pairs as f64);
            let ms_field = p * rows.iter().map(|r| (r - grand).powi(2)).sum::<f64>() / (f - 1.0);
            let ms_pair = f * columns.iter().map(|c| (c - grand).powi(2)).sum::<f64>() / (p - 1.0);
            let residual: f64 = d
                .iter()
                .enumerate()
                .map(|(i, x)| (x - rows[i / pairs] - columns[i % pairs] + grand).powi(2))
                .sum();
            let ms_error = residual / ((f - 1.0) * (p - 1.0));
            let field = ((ms_field - ms_error) / p).max(0.0);
            let pair = ((ms_pair - ms_error) / f).max(0.0);
            (field / f + pair / p + ms_error / (f * p)).sqrt()
        }
    }
}

/// The mean of the counted `values`.
fn mean_of(values: &[f64], counted: &[bool]) -> f64 {
    let (sum, n) = values
        .iter()
        .zip(counted)
        .filter(|&(_, &c)| c)
        .fold((0.0, 0.0), |(s, n), (y, _)| (s + y, n + 1.0));
    sum / n
}

/// Per planner: evaluations, total and evaluation time over a family of problems.
#[derive(Default, Clone)]
struct Tally {
    /// One per problem, in the design's order.
    evaluations: Vec<f64>,
    /// Whether each problem counts towards the mean.
    counted: Vec<bool>,
    total: Duration,
    evaluating: Duration,
}

impl Tally {
    fn push(&mut self, evaluations: f64, counted: bool) {
        self.evaluations.push(evaluations);
        self.counted.push(counted);
    }

    /// Mean and standard error of the evaluations, the problems drawn as `design` says.
    fn mean(&self, design: Design) -> (f64, f64) {
        (
            mean_of(&self.evaluations, &self.counted),
            standard_error(&self.evaluations, &self.counted, design),
        )
    }

    /// The standard error as if every problem were independent.
    fn naive_error(&self) -> f64 {
        standard_error(&self.evaluations, &self.counted, Design::Independent)
    }
}

/// The LazySP selectors run beside LRA\*, each with its published name.
const SELECTORS: [(Selector, &str); 4] = [
    (Selector::Forward, "Forward"),
    (Selector::Reverse, "Reverse"),
    (Selector::Alternate, "Alternate"),
    (Selector::Expand, "Expand"),
];

/// The planners of the LazySP benchmarks, in tally order.
fn dellin_planners() -> Vec<String> {
    let mut names = planners();
    for (_, name) in &SELECTORS[..3] {
        names.push(format!("LazySP {name}"));
    }
    names.push("LazySP Expand, re-evaluations counted".to_string());
    names.push("LazySP Expand, distinct edges".to_string());
    names
}

/// Dellin & Srinivasa's published means (Dellin's thesis, table 3.2), per planner in tally order:
/// LRA\* at α = ∞ is LazySP Forward; Expand's figure counts re-evaluations.
fn published(unit_square: bool) -> Vec<Option<f64>> {
    let [forward, reverse, alternate, expand] = if unit_square {
        [27.29, 27.69, 17.82, 69.21]
    } else {
        [35.86, 34.84, 22.23, 87.10]
    };
    let mut values = vec![None; 1 + LOOKAHEADS.len()];
    *values.last_mut().unwrap() = Some(forward);
    values.extend([
        Some(forward),
        Some(reverse),
        Some(alternate),
        Some(expand),
        None,
    ]);
    values
}

/// Runs A\*, LRA\* at every lookahead and LazySP with every selector on one problem, checks
/// their costs agree, and adds to the tallies (in [`dellin_planners`] order).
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
    record(&mut tallies[0], &costs, &stats, costs.evaluated());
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
        record(&mut tallies[i + 1], &costs, &stats, costs.evaluated());
    }
    let first = 1 + LOOKAHEADS.len();
    for (i, (selector, name)) in SELECTORS.into_iter().enumerate() {
        let costs = graph.costs();
        let (found, stats) = outcome(
            LazySp::new(graph, &costs, heuristic)
                .selector(selector)
                .undirected(true)
                .search(&start, GoalState(goal)),
        )?;
        if !agree(found, reference) {
            return Err(format!("LazySP {name}: {found:?}, A* {reference:?}"));
        }
        let selected = (stats.edge_evaluations + stats.lazy.cache_hits) as usize;
        record(&mut tallies[first + i], &costs, &stats, selected);
        if selector == Selector::Expand {
            record(
                &mut tallies[first + i + 1],
                &costs,
                &stats,
                costs.evaluated(),
            );
        }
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

/// Adds one problem's `evaluations` and times to `tally`.
fn record(tally: &mut Tally, costs: &RoadmapCosts<'_>, stats: &Stats, evaluations: usize) {
    tally.push(evaluations as f64, true);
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

fn print_tallies(title: &str, tallies: &[Tally], design: Design, published: &[Option<f64>]) {
    println!("\n{title}\n");
    println!(
        "| planner | edge evaluations (mean ± s.e.) | naive s.e. | published | (ours − published) / s.e. | total time (ms) | evaluating (ms) |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for ((name, tally), published) in dellin_planners().iter().zip(tallies).zip(published) {
        let (mean, error) = tally.mean(design);
        let (published, distance) = match published {
            Some(p) => (format!("{p:.2}"), format!("{:+.2}", (mean - p) / error)),
            None => ("–".to_string(), "–".to_string()),
        };
        println!(
            "| {name} | {mean:.2} ± {error:.2} | {:.2} | {published} | {distance} | {:.1} | {:.1} |",
            tally.naive_error(),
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

/// Every planner on UnitSquare: `fields` fields of the default box placement, each with the
/// same `pairs` start/goal pairs.
fn unit_square_tallies(seed: u64, fields: usize, pairs: usize) -> Result<Vec<Tally>, String> {
    let mut rng = StdRng::seed_from_u64(seed);
    let pairs = start_goal_pairs(&mut rng, pairs, |_| true);
    let mut tallies = vec![Tally::default(); dellin_planners().len()];
    for _ in 0..fields {
        let graph = unit_square(&unit_square_boxes(&mut rng, BoxPlacement::default()));
        for &(start, goal) in &pairs {
            let heuristic = StraightLineTo::new(&graph, goal);
            compare_on(&graph, start, goal, heuristic, &mut tallies)?;
        }
    }
    Ok(tallies)
}

fn unit_square_benchmark(fields: usize, pairs: usize) -> Result<Vec<Tally>, String> {
    let tallies = unit_square_tallies(UNIT_SQUARE_SEED, fields, pairs)?;
    print_tallies(
        &format!(
            "UnitSquare: {fields} fields (boxes wholly inside the square) × {pairs} start/goal pairs (seed {UNIT_SQUARE_SEED}); s.e. for fields × pairs crossed"
        ),
        &tallies,
        Design::Crossed { pairs },
        &published(true),
    );
    Ok(tallies)
}

/// UnitSquare's LazySP means under `seeds` seeds: their spread is what the crossed standard
/// error of one seed's mean estimates, with no model.
fn unit_square_seeds(seeds: u64, fields: usize, pairs: usize) -> Result<(), String> {
    let planners = dellin_planners();
    // LazySP Forward, Reverse, Alternate and Expand (re-evaluations counted).
    let rows: Vec<usize> = (1 + LOOKAHEADS.len()..5 + LOOKAHEADS.len()).collect();
    let mut means = vec![Vec::new(); rows.len()];
    let mut crossed = vec![0.0; rows.len()];
    let mut naive = vec![0.0; rows.len()];
    for seed in 1..=seeds {
        let tallies = unit_square_tallies(seed, fields, pairs)?;
        for (k, &row) in rows.iter().enumerate() {
            let (mean, error) = tallies[row].mean(Design::Crossed { pairs });
            means[k].push(mean);
            crossed[k] += error / seeds as f64;
            naive[k] += tallies[row].naive_error() / seeds as f64;
        }
    }
    println!(
        "\nUnitSquare over seeds 1–{seeds} ({fields} fields × {pairs} pairs each): the spread of the means against the standard errors\n"
    );
    println!(
        "| planner | mean of the means | s.d. of the means | mean crossed s.e. | mean naive s.e. | lowest | highest |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for (k, &row) in rows.iter().enumerate() {
        let m = &means[k];
        let n = m.len() as f64;
        let average = m.iter().sum::<f64>() / n;
        let spread = (m.iter().map(|x| (x - average).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let (low, high) = m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
        println!(
            "| {} | {average:.2} | {spread:.2} | {:.2} | {:.2} | {low:.2} | {high:.2} |",
            planners[row], crossed[k], naive[k]
        );
    }
    Ok(())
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
        name: "boxes wholly inside the square (the default, the table above)",
        placement: BoxPlacement::Inside,
        free_endpoints: false,
        solvable_only: false,
    },
    Reading {
        name: "box lower corners uniform",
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
        name: "boxes inside; start and goal outside every box",
        placement: BoxPlacement::Inside,
        free_endpoints: true,
        solvable_only: false,
    },
    Reading {
        name: "boxes inside; solvable problems only",
        placement: BoxPlacement::Inside,
        free_endpoints: false,
        solvable_only: true,
    },
];

/// LazySP's (Forward and Expand) and A*'s mean evaluations on UnitSquare under each reading of
/// the generator.
fn unit_square_readings(fields: usize, pairs: usize) -> Result<(), String> {
    println!(
        "\nUnitSquare under readings of the generator ({fields} fields × {pairs} pairs, seed {UNIT_SQUARE_SEED}); published LazySP Forward 27.29, Expand 69.21\n"
    );
    println!(
        "| reading | problems counted | with a path | LazySP Forward | LazySP Expand (re-evaluations counted) | A* |"
    );
    println!("|---|---:|---:|---:|---:|---:|");
    for reading in &READINGS {
        let mut rng = StdRng::seed_from_u64(UNIT_SQUARE_SEED);
        let fixed = start_goal_pairs(&mut rng, pairs, |_| true);
        let (mut forward, mut expand, mut astar) =
            (Tally::default(), Tally::default(), Tally::default());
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
                let (costs_a, costs_f, costs_e) = (graph.costs(), graph.costs(), graph.costs());
                let (a, _) = outcome(
                    AStar::new(&graph, &costs_a, heuristic).search(&start, GoalState(goal)),
                )?;
                let (f, _) = outcome(
                    LazySp::new(&graph, &costs_f, heuristic)
                        .undirected(true)
                        .search(&start, GoalState(goal)),
                )?;
                let (e, stats) = outcome(
                    LazySp::new(&graph, &costs_e, heuristic)
                        .selector(Selector::Expand)
                        .undirected(true)
                        .search(&start, GoalState(goal)),
                )?;
                if !agree(f, a) || !agree(e, a) {
                    return Err(format!("{}: LazySP {f:?} / {e:?}, A* {a:?}", reading.name));
                }
                solvable += usize::from(a.is_some());
                let counted = a.is_some() || !reading.solvable_only;
                forward.push(costs_f.evaluated() as f64, counted);
                expand.push(
                    (stats.edge_evaluations + stats.lazy.cache_hits) as f64,
                    counted,
                );
                astar.push(costs_a.evaluated() as f64, counted);
            }
        }
        let design = if reading.free_endpoints {
            Design::Nested { pairs }
        } else {
            Design::Crossed { pairs }
        };
        let counted = forward.counted.iter().filter(|&&c| c).count();
        let [(fm, fe), (em, ee), (am, ae)] = [forward, expand, astar].map(|t| t.mean(design));
        println!(
            "| {} | {counted} | {solvable} of {} | {fm:.2} ± {fe:.2} | {em:.2} ± {ee:.2} | {am:.2} ± {ae:.2} |",
            reading.name,
            fields * pairs
        );
    }
    Ok(())
}

fn part_conn_benchmark(graphs: usize) -> Result<Vec<Tally>, String> {
    const SEED: u64 = 42;
    let mut rng = StdRng::seed_from_u64(SEED);
    let mut tallies = vec![Tally::default(); dellin_planners().len()];
    for _ in 0..graphs {
        let graph = part_conn(&mut rng);
        compare_on(&graph, 0, 99, Zero, &mut tallies)?;
    }
    print_tallies(
        &format!(
            "PartConn: {graphs} graphs, start 0, goal 99 (seed {SEED}); independent graphs, so the naive s.e. is the s.e."
        ),
        &tallies,
        Design::Independent,
        &published(false),
    );
    Ok(tallies)
}

// ---------------------------------------------------------------------------------------------
// The covariant lattice
// ---------------------------------------------------------------------------------------------

/// Which estimate a lazy search gets on the covariant lattice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Estimate {
    /// The metric's own: the edge's cost without its collision test (infinite for a jump
    /// between IK branches).
    Metric,
    /// The certified bound `c·|Δx|_W`, the estimate before the metric's own.
    Certified,
}

impl Estimate {
    fn name(self) -> &'static str {
        match self {
            Self::Metric => "the cost without its collision test",
            Self::Certified => "certified bound c·|Δx|_W",
        }
    }
}

/// How close the estimate of each evaluated edge came to its cost.
#[derive(Clone, Copy, Debug, Default)]
struct EstimateQuality {
    /// Edges evaluated.
    evaluated: u64,
    /// Of those, edges with a finite cost.
    finite: u64,
    /// Of those, edges whose estimate was at least half their cost.
    within_half: u64,
}

/// A metric that spins for `delay` on every evaluation, as a collision check would; optionally
/// it gives the certified bound as its estimate, and tallies the estimate of every evaluated
/// edge against its cost (untimed runs only: the tally takes time).
struct Delayed<M> {
    inner: M,
    delay: Duration,
    /// `(c, r)` of the certified bound, when it is the estimate.
    certified: Option<(f64, f64)>,
    /// The tally, when kept.
    quality: Option<EstimateQuality>,
    moves: Vec<[f64; 3]>,
}

impl<M: Metric<Se2Cell, u8>> Metric<Se2Cell, u8> for Delayed<M> {
    fn cost(&mut self, from: &Se2Cell, to: &Se2Cell, edge: u8) -> Option<f64> {
        let started = Instant::now();
        let cost = self.inner.cost(from, to, edge);
        while started.elapsed() < self.delay {
            std::hint::spin_loop();
        }
        if self.quality.is_some() {
            let estimate = self.estimate(from, to, edge);
            if let Some(quality) = &mut self.quality {
                quality.evaluated += 1;
                if let Some(cost) = cost {
                    quality.finite += 1;
                    quality.within_half += u64::from(estimate >= 0.5 * cost);
                }
            }
        }
        cost
    }
    fn estimate(&self, from: &Se2Cell, to: &Se2Cell, edge: u8) -> f64 {
        match self.certified {
            Some((c, r)) => c * weighted_length(&self.moves[usize::from(edge)], r),
            None => self.inner.estimate(from, to, edge),
        }
    }
    fn stats(&self) -> MetricStats {
        self.inner.stats()
    }
}

/// One planner's run on the covariant lattice.
struct Sweep {
    ik_calls: u64,
    stats: Stats,
    quality: EstimateQuality,
}

impl Sweep {
    fn evaluations(&self) -> u64 {
        self.stats.edge_evaluations
    }

    fn millis(&self) -> f64 {
        self.stats.elapsed.as_secs_f64() * 1e3
    }
}

fn covariant_sweep<const N: usize>(
    scenario: &Scenario<N>,
    delay: Duration,
    estimate: Estimate,
    tally: bool,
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
            certified: (estimate == Estimate::Certified).then(|| metric.bound()),
            inner: metric,
            delay,
            quality: tally.then(EstimateQuality::default),
            moves: nodes
                .lattice()
                .moves()
                .iter()
                .map(|m| m.increment)
                .collect(),
        };
        let before = nodes.stats();
        let (path, quality) = match alpha {
            None => {
                let mut search = AStar::new(nodes.lattice(), delayed, heuristic);
                let path = search.search(&s, GoalState(g))?;
                (path, search.metric().quality)
            }
            Some(alpha) => {
                let mut search = LraStar::new(nodes.lattice(), delayed, heuristic).lookahead(alpha);
                let path = search.search(&s, GoalState(g))?;
                (path, search.metric().quality)
            }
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
            ik_calls: nodes.stats().since(&before).ik_calls,
            stats: path.stats,
            quality: quality.unwrap_or_default(),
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
        if args.seeds > 1 {
            unit_square_seeds(args.seeds, fields, pairs)?;
        }
        let part = part_conn_benchmark(graphs)?;
        if let Some(out) = figures {
            let series = [
                ("UnitSquare", &unit, Design::Crossed { pairs }),
                ("PartConn", &part, Design::Independent),
            ]
            .map(|(label, tallies, design)| Series {
                label: label.to_string(),
                values: tallies.iter().map(|t| t.mean(design).0).collect(),
            });
            let categories: Vec<String> = dellin_planners()
                .iter()
                .map(|p| {
                    p.replace("LRA* α = ", "α = ")
                        .replace("LazySP ", "")
                        .replace(", re-evaluations counted", " (all)")
                        .replace(", distinct edges", " (distinct)")
                })
                .collect();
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
    // The long parts, counted in planner runs: 3 arms × (delays + the two estimates' tallies) ×
    // planners, and 2 scenarios × (Dijkstra and the planners) × repeats.
    let planner_count = (1 + LOOKAHEADS.len()) as u64;
    let mut total = 0;
    if runs(Part::Covariant) {
        total += 3 * (delays.len() as u64 + 2) * planner_count;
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
    estimate: Estimate,
    tally: bool,
    progress: &ProgressBar,
) -> Result<Vec<Sweep>, Box<dyn std::error::Error>> {
    match name {
        "arm 1" => covariant_sweep(&Scenario::arm1(false)?, delay, estimate, tally, progress),
        "arm 2" => covariant_sweep(&Scenario::arm2(false)?, delay, estimate, tally, progress),
        _ => covariant_sweep(&Scenario::three_link()?, delay, estimate, tally, progress),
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
        "\nCovariant lattice (canonical IK, trapezoid M, the metric's estimate, certified-bound heuristic)\n"
    );
    println!("| arm | delay (µs) | planner | edge evaluations | IK calls | total time (ms) |");
    println!("|---|---:|---|---:|---:|---:|");
    let mut upkeep = Vec::new();
    for name in ["arm 1", "arm 2", "3-link"] {
        for &delay in delays {
            let runs = sweep_named(
                name,
                Duration::from_micros(delay),
                Estimate::Metric,
                false,
                progress,
            )?;
            for (planner, run) in planners().iter().zip(&runs) {
                progress.suspend(|| {
                    println!(
                        "| {name} | {delay} | {planner} | {} | {} | {:.1} |",
                        run.evaluations(),
                        run.ik_calls,
                        run.millis()
                    );
                });
            }
            if delay == 0 {
                for (planner, run) in planners().iter().zip(&runs) {
                    let (stats, lazy) = (&run.stats, &run.stats.lazy);
                    upkeep.push(format!(
                        "| {name} | {planner} | {} | {} | {} | {} | {} | {:.1} | {:.1} |",
                        run.evaluations(),
                        stats.expansions,
                        lazy.reexpanded,
                        lazy.rewired,
                        lazy.kept_expanded,
                        lazy.rewired as f64 / run.evaluations().max(1) as f64,
                        run.millis()
                    ));
                }
                evaluation_series.push(Series {
                    label: name.to_string(),
                    values: runs.iter().map(|r| r.evaluations() as f64).collect(),
                });
            }
            if name == "arm 1" {
                time_series.push(Series {
                    label: format!("arm 1, {delay} µs per evaluation"),
                    values: runs.iter().map(Sweep::millis).collect(),
                });
            }
        }
    }
    progress.suspend(|| {
        println!("\nTree upkeep at 0 µs per evaluation\n");
        println!(
            "| arm | planner | edge evaluations | expansions | re-expansions | rewired | kept expanded | rewired per evaluation | time (ms) |"
        );
        println!("|---|---|---:|---:|---:|---:|---:|---:|---:|");
        for row in &upkeep {
            println!("{row}");
        }
    });
    estimate_report(progress)?;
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

/// How close each estimate came to the costs of the edges each planner evaluated.
fn estimate_report(progress: &ProgressBar) -> Result<(), Box<dyn std::error::Error>> {
    progress.suspend(|| {
        println!(
            "\nThe estimates against the costs of the edges evaluated (0 µs per evaluation)\n"
        );
        println!(
            "| arm | estimate | planner | edge evaluations | not traversable | estimate ≥ ½ cost |"
        );
        println!("|---|---|---|---:|---:|---:|");
    });
    for name in ["arm 1", "arm 2", "3-link"] {
        for estimate in [Estimate::Certified, Estimate::Metric] {
            let runs = sweep_named(name, Duration::ZERO, estimate, true, progress)?;
            for (planner, run) in planners().iter().zip(&runs) {
                let q = run.quality;
                let percent = |part: u64, whole: u64| 100.0 * part as f64 / whole.max(1) as f64;
                progress.suspend(|| {
                    println!(
                        "| {name} | {} | {planner} | {} | {:.1} % | {:.1} % |",
                        estimate.name(),
                        q.evaluated,
                        percent(q.evaluated - q.finite, q.evaluated),
                        percent(q.within_half, q.finite),
                    );
                });
            }
        }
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
