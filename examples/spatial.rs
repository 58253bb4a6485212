//! A spatial arm among obstacles, planned three ways: covariant and Euclidean task-space plans
//! on the SE(3) lattice, and a joint-space plan on a roadmap; each executed under joint noise.
//!
//! ```text
//! cargo run --release --example spatial [-- scenarios/spatial/panda-shelf.toml] [--no-figures]
//! ```
//!
//! Without a file it plans the embedded default, a Franka Panda reaching round a divider
//! (`scenarios/spatial/panda-shelf.toml`). It prints a Markdown table: per planner the time, the
//! waypoints, the cost it minimised, the executed Σ-length against the best motion to the goal
//! found and the certified lower bound, and the final spread of Monte Carlo executions under
//! noise models R and G. The figure (top and side views, `--out`, default `docs/`) shows the
//! end-effector paths and the arm along them.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use covplan::kinematics::spatial::SpatialArm;
use covplan::kinematics::{Covariance, IkSettings, Joints};
use covplan::metric::{IkPolicy, SpatialNodes};
use covplan::planner::{
    MetricKind, PlannerSettings, SpatialJointPlan, plan_spatial, plan_spatial_joint_space,
};
use covplan::render::{SpatialTrace, spatial_extent, spatial_figure};
use covplan::scenario::{SpatialProblem, SpatialScenario};
use covplan::uncertainty::{NoiseModel, simulate_errors};
use nalgebra::SVector;

const DEFAULT: &str = include_str!("../scenarios/spatial/panda-shelf.toml");
const DEFAULT_NAME: &str = "scenarios/spatial/panda-shelf.toml";

#[derive(Parser)]
#[command(
    about = "Plan a spatial arm covariant, Euclidean and in joint space, and execute the plans under noise"
)]
struct Args {
    /// A spatial scenario file; the embedded Panda shelf without one.
    scenario: Option<PathBuf>,
    /// Where the figure goes.
    #[arg(long, default_value = "docs")]
    out: PathBuf,
    /// Skip the figure.
    #[arg(long)]
    no_figures: bool,
    /// Monte Carlo executions of each plan under each noise model.
    #[arg(long, default_value_t = 2000)]
    trials: usize,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let loaded = match &args.scenario {
        Some(path) => SpatialScenario::load(path),
        None => SpatialScenario::from_toml(DEFAULT, DEFAULT_NAME, Path::new("scenarios/spatial")),
    };
    let result = match loaded {
        Ok(SpatialScenario::Six(problem)) => run(&problem, &args),
        Ok(SpatialScenario::Seven(problem)) => run(&problem, &args),
        Ok(_) => Err("this example plans arms of 6 or 7 joints".into()),
        Err(error) => Err(error.to_string()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// One planner's outcome.
struct Row<const N: usize> {
    name: &'static str,
    seconds: f64,
    cost: f64,
    joints: Vec<Joints<N>>,
    work: String,
}

/// The three plans: covariant and Euclidean on the SE(3) lattice (each with its own node
/// table, so that each pays for its own nodes), then joint space from the canonical start
/// configuration; and the joint plan's bounds.
fn plans<const N: usize>(
    problem: &SpatialProblem<N>,
) -> Result<(Vec<Row<N>>, SpatialJointPlan<N>), String> {
    let lattice = &problem.lattice;
    let start_cell = lattice
        .nearest(&problem.start)
        .map_err(|e| format!("start: {e}"))?;
    let goal_cell = lattice
        .nearest(&problem.goal)
        .map_err(|e| format!("goal: {e}"))?;
    let (start, goal) = (lattice.pose(start_cell), lattice.pose(goal_cell));
    let table = || {
        SpatialNodes::new(
            problem.arm,
            problem.sigma,
            lattice.clone(),
            IkPolicy::Canonical {
                reference: problem.posture,
            },
            IkSettings::default(),
        )
        .map(|nodes| nodes.with_workspace(problem.workspace.clone()))
        .map_err(|e| e.to_string())
    };
    let mut rows: Vec<Row<N>> = Vec::new();
    for (name, metric) in [
        ("covariant task space", MetricKind::Covariant),
        ("Euclidean task space", MetricKind::Euclidean),
    ] {
        let nodes = table()?;
        let settings = PlannerSettings {
            metric,
            ..problem.planning
        };
        let started = Instant::now();
        let plan =
            plan_spatial(&nodes, &settings, &start, &goal).map_err(|e| format!("{name}: {e}"))?;
        rows.push(Row {
            name,
            seconds: started.elapsed().as_secs_f64(),
            cost: plan.cost,
            work: format!(
                "{} expansions, {} nodes solved, {} configurations checked",
                plan.stats.expansions, plan.arm_stats.ik_calls, plan.arm_stats.collision_checks
            ),
            joints: plan.joints,
        });
    }
    let start_q = table()?
        .node(start_cell)
        .map_err(|e| format!("the start has no configuration: {e}"))?
        .q;
    let started = Instant::now();
    let joint = plan_spatial_joint_space(
        &problem.arm,
        &problem.sigma,
        Some(&problem.workspace),
        &start_q,
        &goal,
        &problem.planning,
        &problem.roadmap,
    )
    .map_err(|e| format!("joint space: {e}"))?;
    rows.push(Row {
        name: "joint space (roadmap)",
        seconds: started.elapsed().as_secs_f64(),
        cost: joint.cost,
        work: format!(
            "{} roadmap nodes, {} edges, {} edges evaluated, {} configurations checked",
            joint.roadmap.0, joint.roadmap.1, joint.stats.edge_evaluations, joint.collision_checks
        ),
        joints: joint.joints.clone(),
    });
    Ok((rows, joint))
}

fn run<const N: usize>(problem: &SpatialProblem<N>, args: &Args) -> Result<(), String> {
    let (rows, joint) = plans(problem)?;
    println!("# {}\n", problem.name);
    println!(
        "Bounds on the Σ-length of any motion from the start configuration to the goal pose: \
         best straight motion found {:.4} (over {} goal configurations), certified lower bound \
         {:.4}.\n",
        joint.least_found,
        joint.goals.len(),
        joint.certified_lower
    );
    println!(
        "| planner | time (ms) | waypoints | cost minimised | executed Σ-length | ÷ best found | R: position (mm) | R: rotation (°) | G: position (mm) | G: rotation (°) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let models = [
        NoiseModel::RateIndependent { kappa: 1.0 },
        NoiseModel::JointGain {
            kappa: 1.0,
            ticks: 200,
        },
    ];
    for row in &rows {
        let executed = problem.arm.path_sigma_length(&problem.sigma, &row.joints);
        let mut spreads = Vec::new();
        for model in models {
            let (position, rotation) = spread(
                &problem.arm,
                &problem.sigma,
                &row.joints,
                model,
                args.trials,
            )?;
            spreads.push(format!(
                "{:.2} | {:.3}",
                1e3 * position,
                rotation.to_degrees()
            ));
        }
        println!(
            "| {} | {:.1} | {} | {:.4} | {:.4} | {:.3} | {} |",
            row.name,
            1e3 * row.seconds,
            row.joints.len(),
            row.cost,
            executed,
            executed / joint.least_found,
            spreads.join(" | ")
        );
    }
    println!();
    for row in &rows {
        println!("- {}: {}", row.name, row.work);
    }
    if !args.no_figures {
        std::fs::create_dir_all(&args.out)
            .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
        let file = args
            .out
            .join(format!("spatial-{}.svg", slug(&problem.name)));
        figure(problem, &rows, &file)?;
        println!("\nfigure: {}", file.display());
    }
    Ok(())
}

/// The root-mean-square final position error (metres) and rotation angle (radians) of
/// `trials` executions of `path` under `model`, with Σ as the per-unit noise (κ = 1).
fn spread<const N: usize>(
    arm: &SpatialArm<N>,
    sigma: &Covariance<N>,
    path: &[Joints<N>],
    model: NoiseModel,
    trials: usize,
) -> Result<(f64, f64), String> {
    let (errors, _) =
        simulate_errors(arm, sigma, path, model, trials, 2026).map_err(|e| e.to_string())?;
    let count = errors.len() as f64;
    let (mut position, mut rotation) = (0.0, 0.0);
    for e in &errors {
        let e: &SVector<f64, 6> = e;
        position += e.fixed_rows::<3>(0).norm_squared();
        rotation += e.fixed_rows::<3>(3).norm_squared();
    }
    Ok(((position / count).sqrt(), (rotation / count).sqrt()))
}

fn figure<const N: usize>(
    problem: &SpatialProblem<N>,
    rows: &[Row<N>],
    file: &Path,
) -> Result<(), String> {
    let colours = [(200, 30, 30), (30, 90, 200), (20, 140, 60)];
    let traces: Vec<SpatialTrace> = rows
        .iter()
        .zip(colours)
        .map(|(row, colour)| SpatialTrace::of_motion(&problem.arm, &row.joints, row.name, colour))
        .collect();
    let extent = spatial_extent(&problem.lattice);
    spatial_figure(file, &problem.name, extent, &problem.workspace, &traces)
        .map_err(|e| e.to_string())
}

fn slug(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect()
}
