//! Reproduces the experiment of *Kinematic Path Planning Under Uncertainty*: Covariant A\*, the
//! paper's own planner and Euclidean A\* on the paper's two 4-link arms (with and without joint
//! limits) and on a 3-link arm with an exact oracle; prints one table and draws the figures.
//!
//! ```text
//! cargo run --release --example paper                       # everything, figures into out/
//! cargo run --release --example paper -- --arm arm1 --json  # one arm, the table as JSON
//! cargo run --release --example paper -- --help
//! ```
//!
//! The defaults are embedded: `covplan::paper::Scenario` has them, and the README's
//! "Reproducing the paper" lists them.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, ValueEnum};
use covplan::kinematics::{IkSettings, Joints};
use covplan::metric::{inverse_pullback, pushforward, weighted_length};
use covplan::paper::{Comparison, Planner, Scenario, compare};
use covplan::render::{Trace, UncertaintyFigure, paths_figure, uncertainty_figure};
use nalgebra::Matrix2;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Reproduce the paper's comparison of Covariant A* and Euclidean A*: print the table, draw the
/// figures.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Directory for the figures (SVG).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Which arm to plan for.
    #[arg(long, value_enum, default_value_t = ArmChoice::All)]
    arm: ArmChoice,
    /// Skip the figures.
    #[arg(long)]
    no_figures: bool,
    /// Print the table as JSON instead of Markdown.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ArmChoice {
    /// The paper's arm 1: four equal links, without and with joint limits.
    Arm1,
    /// The paper's arm 2: four links of varying length, without and with joint limits.
    Arm2,
    /// A 3-link arm, where the joint-space geodesic is an exact oracle.
    Three,
    /// All of them.
    All,
}

/// One row of the table.
struct Row {
    scenario: &'static str,
    planner: &'static str,
    own_cost: f64,
    /// The factor within which the search proved `own_cost` of the least under that cost
    /// (+∞: nothing proven).
    bound: f64,
    /// The measures of a task-space plan; a joint-space plan's configurations are off the task
    /// lattice, and only its Σ-lengths and its sampled task-space length are measured.
    measures: Option<covplan::planner::PathMeasures>,
    euclidean_length: f64,
    executed_sigma_length: f64,
    least_sigma_length: Option<f64>,
    expansions: u64,
    edge_evaluations: u64,
    ik_calls: u64,
    millis: f64,
}

impl Row {
    /// The executed Σ-length over the least one.
    fn ratio(&self) -> Option<f64> {
        self.least_sigma_length
            .map(|least| self.executed_sigma_length / least)
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    let started = Instant::now();
    match run(&args) {
        Ok((rows, notes)) => {
            let seconds = started.elapsed().as_secs_f64();
            if args.json {
                println!("{}", json(&rows, &notes, seconds));
            } else {
                print_table(&rows);
                for note in &notes {
                    println!("\n{note}");
                }
                println!("\nrun time: {seconds:.2} s");
            }
            ExitCode::SUCCESS
        }
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::FAILURE
        }
    }
}

type Output = (Vec<Row>, Vec<String>);

fn run(args: &Args) -> Result<Output, Box<dyn std::error::Error>> {
    let figures = if args.no_figures {
        None
    } else {
        std::fs::create_dir_all(&args.out)
            .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
        Some(args.out.as_path())
    };
    let wanted = |choice| args.arm == ArmChoice::All || args.arm == choice;
    let (mut rows, mut notes) = (Vec::new(), Vec::new());
    for (choice, figure, limited) in [
        (ArmChoice::Arm1, "fig2-arm1", false),
        (ArmChoice::Arm1, "fig2-arm1-limits", true),
        (ArmChoice::Arm2, "fig3-arm2", false),
        (ArmChoice::Arm2, "fig3-arm2-limits", true),
    ] {
        if wanted(choice) {
            let scenario = if choice == ArmChoice::Arm1 {
                Scenario::arm1(limited)?
            } else {
                Scenario::arm2(limited)?
            };
            report(
                &scenario,
                figures.map(|out| out.join(format!("{figure}.svg"))),
                &mut rows,
                &mut notes,
            )?;
        }
    }
    if wanted(ArmChoice::Three) {
        let scenario = Scenario::three_link()?;
        report(
            &scenario,
            figures.map(|out| out.join("fig4-three-link.svg")),
            &mut rows,
            &mut notes,
        )?;
        if let Some(out) = figures {
            draw_uncertainty(&scenario, &out.join("fig1-uncertainty.svg"))?;
        }
    }
    Ok((rows, notes))
}

/// Compares the planners on `scenario`, adds its rows and notes, and draws its paths to `file`.
fn report<const N: usize>(
    scenario: &Scenario<N>,
    file: Option<PathBuf>,
    rows: &mut Vec<Row>,
    notes: &mut Vec<String>,
) -> Result<(), Box<dyn std::error::Error>> {
    let comparison: Comparison<N> = compare(scenario)?;
    let goal = comparison.goal;
    if (goal.x - scenario.goal.x).hypot(goal.y - scenario.goal.y) > 1e-9 {
        notes.push(format!(
            "{}: the goal ({:.4}, {:.4}) is not a lattice point of the lattice anchored at the \
             start; planned to the nearest, ({:.4}, {:.4}).",
            scenario.name, scenario.goal.x, scenario.goal.y, goal.x, goal.y
        ));
    }
    if let Some(geodesic) = comparison.geodesic {
        let covariant = comparison.results[0].2.covariant_cost.unwrap_or(f64::NAN);
        notes.push(format!(
            "{}: joint-space geodesic {geodesic:.4}; Covariant A* {covariant:.4}; lattice / \
             geodesic = {:.4}.",
            scenario.name,
            covariant / geodesic
        ));
    }
    let mut traces = Vec::new();
    for ((planner, plan, measures), &bound) in comparison.results.iter().zip(&comparison.bounds) {
        rows.push(Row {
            scenario: scenario.name,
            planner: planner.label(),
            own_cost: plan.cost,
            bound,
            measures: Some(*measures),
            euclidean_length: measures.euclidean_length,
            executed_sigma_length: measures.executed_sigma_length,
            least_sigma_length: measures.least_sigma_length,
            expansions: plan.stats.expansions,
            edge_evaluations: plan.stats.edge_evaluations,
            ik_calls: plan.arm_stats.ik_calls,
            millis: plan.stats.elapsed.as_secs_f64() * 1e3,
        });
        let trace = Trace {
            label: planner.label().to_string(),
            colour: match planner {
                Planner::Covariant => (200, 30, 30),
                Planner::Replica => (230, 150, 0),
                Planner::Euclidean => (30, 80, 200),
                Planner::EuclideanSeeded => (40, 150, 60),
                _ => (240, 110, 160),
            },
            poses: plan.poses.clone(),
            arms: spaced(&plan.joints, 8)
                .map(|q| scenario.arm.joint_positions(q))
                .collect(),
        };
        // Weighted Covariant A* often finds the optimal path itself: drawn first, it leaves
        // that path visible on top.
        if *planner == Planner::CovariantWeighted {
            traces.insert(0, trace);
        } else {
            traces.push(trace);
        }
    }
    let joint = &comparison.joint_space;
    // The end effector along the joint motion: its straight steps are curves in the plane.
    let poses: Vec<_> = joint
        .joints
        .windows(2)
        .flat_map(|pair| {
            (0..MOTION_SAMPLES)
                .map(move |i| pair[0] + (pair[1] - pair[0]) * (i as f64 / MOTION_SAMPLES as f64))
        })
        .chain(joint.joints.last().copied())
        .map(|q| scenario.arm.pose(&q))
        .collect();
    let euclidean_length = poses
        .windows(2)
        .map(|pair| weighted_length(&pair[0].difference(&pair[1]), 1.0))
        .sum();
    rows.push(Row {
        scenario: scenario.name,
        planner: "joint space, LRA* (K = 64)",
        own_cost: joint.cost,
        // The search's path is optimal on its lattice; the shortened motion, whose cost this
        // is, has no proven bound against the continuous optimum.
        bound: f64::INFINITY,
        measures: None,
        euclidean_length,
        executed_sigma_length: joint.executed_sigma_length(&scenario.sigma),
        least_sigma_length: Some(comparison.least_sigma_length),
        expansions: joint.stats.expansions,
        edge_evaluations: joint.stats.edge_evaluations,
        ik_calls: joint.arm_stats.ik_calls,
        millis: joint.stats.elapsed.as_secs_f64() * 1e3,
    });
    traces.push(Trace {
        label: "joint space".into(),
        colour: (120, 60, 170),
        poses,
        arms: spaced(&joint.joints, 8)
            .map(|q| scenario.arm.joint_positions(q))
            .collect(),
    });
    if let Some(file) = file {
        paths_figure(&file, scenario.name, scenario.arm.reach(), &traces)?;
    }
    Ok(())
}

/// Points drawn and measured along each straight joint step of a joint-space plan.
const MOTION_SAMPLES: usize = 32;

/// `count` items of `items`, evenly spaced from the first to the last.
fn spaced<T>(items: &[T], count: usize) -> impl Iterator<Item = &T> {
    let last = items.len().saturating_sub(1);
    let count = count.min(items.len()).max(2);
    (0..count).map(move |i| &items[i * last / (count - 1)])
}

/// Fig. 1: joint samples from N(q, κ²Σ) pushed through forward kinematics, with the 1σ ellipse
/// of `κ²JΣJᵀ` and the unit ball of M scaled to κ, at the 3-link arm's start configuration.
fn draw_uncertainty(scenario: &Scenario<3>, file: &Path) -> Result<(), Box<dyn std::error::Error>> {
    const KAPPA: f64 = 0.05;
    const SAMPLES: usize = 2000;
    const SEED: u64 = 1;
    let arm = &scenario.arm;
    let q = arm.solve_canonical(
        &scenario.start,
        &scenario.posture,
        &scenario.sigma,
        &IkSettings::default(),
    )?;
    let jacobian = arm.jacobian(&q);
    let cholesky = scenario
        .sigma
        .matrix()
        .cholesky()
        .ok_or("Σ has no Cholesky factor")?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(SEED);
    let samples = (0..SAMPLES)
        .map(|_| {
            let z = Joints::<3>::from_fn(|_, _| StandardNormal.sample(&mut rng));
            let pose = arm.pose(&(q + cholesky.l() * z * KAPPA));
            [pose.x, pose.y]
        })
        .collect();
    let c = pushforward(&jacobian, &scenario.sigma);
    let m = inverse_pullback(&jacobian, &scenario.sigma).ok_or("singular start configuration")?;
    // In the plane: the marginal covariance of the position, and M on the constant-heading
    // slice (the metric of the motions that keep the heading).
    let covariance = Matrix2::new(c[(0, 0)], c[(0, 1)], c[(1, 0)], c[(1, 1)]) * (KAPPA * KAPPA);
    let slice = Matrix2::new(m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]);
    let metric_ball = slice.try_inverse().ok_or("degenerate metric")? * (KAPPA * KAPPA);
    let figure = UncertaintyFigure {
        arm: arm.joint_positions(&q),
        samples,
        covariance,
        metric_ball,
        extent: 0.3,
    };
    uncertainty_figure(
        file,
        &format!(
            "3-link arm at (1.2, 1.0, 90°): joint noise N(q, κ²Σ), κ = {KAPPA}, {SAMPLES} samples (seed {SEED})"
        ),
        &figure,
    )?;
    Ok(())
}

fn print_table(rows: &[Row]) {
    println!(
        "| scenario | planner | own cost | bound | covariant cost | Euclidean length | executed Σ-length | ÷ least | heading changes | turning (°) | direction changes | expansions | edge evaluations | IK calls | time (ms) |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for row in rows {
        let m = row.measures.as_ref();
        let lattice = |f: &dyn Fn(&covplan::planner::PathMeasures) -> String| {
            m.map_or_else(|| "–".to_string(), f)
        };
        println!(
            "| {} | {} | {:.4} | {} | {} | {:.4} | {:.4} | {} | {} | {} | {} | {} | {} | {} | {:.1} |",
            row.scenario,
            row.planner,
            row.own_cost,
            bound_text(row.bound),
            lattice(&|m| m
                .covariant_cost
                .map_or("not traversable".to_string(), |c| format!("{c:.4}"))),
            row.euclidean_length,
            row.executed_sigma_length,
            row.ratio().map_or("–".to_string(), |r| format!("{r:.3}")),
            lattice(&|m| m.heading_changes.to_string()),
            lattice(&|m| format!("{:.0}", m.total_turning.to_degrees())),
            lattice(&|m| m.direction_changes.to_string()),
            row.expansions,
            row.edge_evaluations,
            row.ik_calls,
            row.millis
        );
    }
}

/// A proven bound as the table gives it: `1` for an optimal search, `–` for none.
fn bound_text(bound: f64) -> String {
    if bound.is_finite() {
        format!("{bound}")
    } else {
        "–".to_string()
    }
}

fn json(rows: &[Row], notes: &[String], seconds: f64) -> String {
    let rows: Vec<_> = rows
        .iter()
        .map(|row| {
            let m = row.measures.as_ref();
            serde_json::json!({
                "scenario": row.scenario,
                "planner": row.planner,
                "own_cost": row.own_cost,
                "bound": row.bound.is_finite().then_some(row.bound),
                "covariant_cost": m.and_then(|m| m.covariant_cost),
                "euclidean_length": row.euclidean_length,
                "executed_sigma_length": row.executed_sigma_length,
                "least_sigma_length": row.least_sigma_length,
                "sigma_length_ratio": row.ratio(),
                "heading_changes": m.map(|m| m.heading_changes),
                "total_turning_degrees": m.map(|m| m.total_turning.to_degrees()),
                "direction_changes": m.map(|m| m.direction_changes),
                "edges": m.map(|m| m.edges),
                "expansions": row.expansions,
                "edge_evaluations": row.edge_evaluations,
                "ik_calls": row.ik_calls,
                "time_ms": row.millis,
            })
        })
        .collect();
    serde_json::json!({ "rows": rows, "notes": notes, "run_time_s": seconds }).to_string()
}
