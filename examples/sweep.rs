//! Benchmark sweeps of the A* variants: planners × problems × seeds × runs, in parallel.
//!
//! ```text
//! cargo run --release --example sweep -- --scenarios scenarios/ --planners dijkstra,astar,lra:1,lra:4,lra:inf
//! cargo run --release --example sweep -- --families grid:200,unitsquare,partconn --seeds 20
//! cargo run --release --example sweep -- --problems movingai --planners dijkstra,astar,lra:1
//! cargo run --release --example sweep -- --problems movingai:maps/den312d.map --planners astar
//! cargo run --release --example sweep -- --scenarios scenarios/ --shard 2/4 --out out/shard2
//! cargo run --release --example sweep -- --merge out/shard1 out/shard2 out/shard3 out/shard4 --out out/sweep
//! cargo run --release --example sweep -- --summarise out/sweep   # an interrupted sweep's products
//! ```
//!
//! Writes into `--out`: `records.csv` and `records.jsonl` (one record per run, each appended the
//! moment its run finishes, so a sweep killed at any instant keeps every finished run; sorted by
//! job at the end), `ompl/<problem>.log`
//! (OMPL benchmark logs, for `ompl_benchmark_statistics.py` and Planner Arena), `summary.md`
//! (the tables printed), and `plots/` (box plots of time and edge evaluations per planner, and
//! the medians against LRA*'s lookahead). A run that fails or times out is recorded with its
//! status. Every planner is optimal, so the sweep checks that all of them found the same cost
//! on every problem and seed, and exits with code 1 if they did not.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Parser;
use covplan::planner::{Choice, Planner, Space};
use covplan::sweep::{
    Job, PeakAllocator, ProblemSpec, Record, jobs, parse_shard, records, shard, summary,
};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

#[global_allocator]
static ALLOCATOR: PeakAllocator = PeakAllocator;

/// Run planners × problems × seeds × runs and write records, OMPL logs, a summary and plots.
#[derive(Parser, Debug)]
#[command(version)]
struct Args {
    /// A folder of scenario files (every `*.toml` in it is a problem).
    #[arg(long)]
    scenarios: Option<PathBuf>,
    /// Problem families (comma-separated): grid:SIDE, unitsquare, partconn; movingai (every
    /// scenario of the embedded arena map) or movingai:PATH (a MovingAI .map file with its
    /// PATH.scen, or the .scen file), one job per scenario whatever --seeds says.
    #[arg(long, alias = "problems", value_delimiter = ',', value_parser = ProblemSpec::family)]
    families: Vec<ProblemSpec>,
    /// Planners (comma-separated): dijkstra, astar, astar:W (weighted A*, W >= 1), lra:N,
    /// lra:inf, ara (ARA*, first weight 3), ara:E (first weight E), focal (focal search,
    /// w = 2), focal:W, bidijkstra (bidirectional Dijkstra), nba (NBA*) or lpa (LPA*'s first
    /// search); the last three on grids, MovingAI maps and the planar task lattice.
    #[arg(long, value_delimiter = ',', default_value = "dijkstra,astar,lra:1,lra:4,lra:inf", value_parser = Planner::parse)]
    planners: Vec<Planner>,
    /// Plan each scenario file in these spaces (comma-separated: task, joint) instead of the
    /// space its `[planner]` table names; a joint-space problem is recorded as `NAME@joint`.
    #[arg(long, value_delimiter = ',', value_parser = Space::parse)]
    spaces: Vec<Space>,
    /// Plan the scenario files' joint-space problems anytime: coarse to fine within
    /// --time-limit, the shortest motion so far kept; recorded as planner `anytime:NAME@Ts`.
    #[arg(long)]
    anytime: bool,
    /// Seeds per problem (instances of a family; scenario files are the same for every seed).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    seeds: u64,
    /// Repetitions of each (problem, planner, seed).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    runs: u32,
    /// Stop each run after this many seconds (recorded as `time_limit`).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Where to write.
    #[arg(long, default_value = "out/sweep")]
    out: PathBuf,
    /// Run only the K-th of N disjoint parts of the sweep.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    /// Instead of running, merge the records of these shard folders into `--out`.
    #[arg(long, num_args = 1.., conflicts_with_all = ["scenarios", "families", "shard"])]
    merge: Vec<PathBuf>,
    /// Instead of running, write the OMPL logs, summary and plots of the records in this folder
    /// (a sweep that was interrupted, say), and sort its records by job.
    #[arg(long, conflicts_with_all = ["scenarios", "families", "shard", "merge"])]
    summarise: Option<PathBuf>,
    /// Number the jobs from this one, so that the records merge with another sweep's.
    #[arg(long, default_value_t = 0)]
    first_job: usize,
    /// Threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}

/// Runs or merges; `Ok(false)` when planners disagreed.
fn run(args: &Args) -> Result<bool, String> {
    let started = Instant::now();
    let time_limit = args
        .time_limit
        .map(|s| {
            Duration::try_from_secs_f64(s)
                .ok()
                .filter(|d| !d.is_zero())
                .ok_or_else(|| format!("--time-limit {s}: seconds, finite and > 0"))
        })
        .transpose()?;
    let mut out = args.out.as_path();
    let records = if let Some(folder) = &args.summarise {
        out = folder;
        let file = folder.join(records::JSONL);
        if records::has_torn_line(&file)? {
            eprintln!(
                "warning: {} ends in a torn line (a run cut short); it is left out",
                file.display()
            );
        }
        records::read_jsonl(&file)?
    } else if args.merge.is_empty() {
        let mut problems = match &args.scenarios {
            Some(folder) => in_spaces(ProblemSpec::scenarios(folder)?, &args.spaces, args.anytime),
            None => Vec::new(),
        };
        problems.extend(args.families.iter().cloned());
        if problems.is_empty() {
            return Err("nothing to run: give --scenarios DIR and/or --families".into());
        }
        let mut sweep = jobs(&problems, &args.planners, args.seeds, args.runs);
        for job in &mut sweep {
            job.index += args.first_job;
        }
        if let Some((k, n)) = args.shard {
            sweep = shard(sweep, k, n)?;
        }
        if let Some(threads) = args.threads {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build_global()
                .map_err(|e| e.to_string())?;
        }
        run_jobs(&sweep, time_limit, &mut records::Appender::create(out)?)
    } else {
        let shards = args
            .merge
            .iter()
            .map(|dir| records::read_jsonl(&dir.join(records::JSONL)))
            .collect::<Result<Vec<_>, _>>()?;
        let merged = records::merge(shards)?;
        let present: std::collections::BTreeSet<usize> = merged.iter().map(|r| r.job).collect();
        let missing = present.last().map_or(0, |&last| last + 1 - present.len());
        if missing > 0 {
            eprintln!(
                "warning: {missing} jobs below the last one recorded are missing: a shard was \
                 not merged?"
            );
        }
        merged
    };
    write_all(out, &records, args.time_limit.unwrap_or(0.0), started)?;
    let disagreements = summary::disagreements(&records);
    for line in &disagreements {
        eprintln!("planners disagree: {line}");
    }
    Ok(disagreements.is_empty())
}

/// Each scenario file's problem once per space of `spaces` (as the files say when empty),
/// joint-space problems planned anytime if `anytime`.
fn in_spaces(problems: Vec<ProblemSpec>, spaces: &[Space], anytime: bool) -> Vec<ProblemSpec> {
    let spaces: Vec<Option<Space>> = if spaces.is_empty() {
        vec![None]
    } else {
        spaces.iter().copied().map(Some).collect()
    };
    problems
        .into_iter()
        .flat_map(|spec| {
            spaces.iter().map(move |&space| match &spec {
                ProblemSpec::Scenario { file, problem } => {
                    let mut problem = problem.clone();
                    if let Some(space) = space {
                        problem.planning.space = space;
                    }
                    problem.planning.anytime = anytime && problem.planning.space == Space::Joint;
                    ProblemSpec::Scenario {
                        file: file.clone(),
                        problem,
                    }
                }
                other => other.clone(),
            })
        })
        .collect()
}

/// Runs the jobs in parallel with a progress bar, appending each record to `appender` as its
/// job finishes; records come back in job order. A record that cannot be appended is reported
/// once, and the sweep goes on: its records are written again, whole, at the end.
fn run_jobs(
    sweep: &[Job],
    time_limit: Option<Duration>,
    appender: &mut records::Appender,
) -> Vec<Record> {
    let appender = std::sync::Mutex::new(appender);
    let unwritten = std::sync::Mutex::new(None);
    let progress = ProgressBar::new(sweep.len() as u64);
    progress.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {elapsed} elapsed, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut records: Vec<Record> = sweep
        .par_iter()
        .map(|job| {
            let record = job.run(time_limit);
            let written = appender
                .lock()
                .map_err(|_| "a thread panicked while writing a record".to_string())
                .and_then(|mut appender| appender.append(&record));
            if let Err(error) = written
                && let Ok(mut first) = unwritten.lock()
            {
                first.get_or_insert(error);
            }
            progress.set_message(format!("{} {}", record.problem, record.planner));
            progress.inc(1);
            record
        })
        .collect();
    progress.finish_and_clear();
    if let Some(error) = unwritten.into_inner().ok().flatten() {
        eprintln!("warning: records were not all appended as they finished: {error}");
    }
    records.sort_by_key(|r| r.job);
    records
}

/// Writes records, OMPL logs, the summary and the plots into `out`, and prints the summary.
fn write_all(
    out: &Path,
    records: &[Record],
    time_limit: f64,
    started: Instant,
) -> Result<(), String> {
    let create = |dir: &Path| {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))
    };
    create(out)?;
    records::write_csv(&out.join(records::CSV), records)?;
    records::write_jsonl(&out.join(records::JSONL), records)?;
    let ompl = out.join("ompl");
    create(&ompl)?;
    let tables = summary::table(records);
    for problem in tables.keys() {
        let file = ompl.join(format!("{}.log", summary::file_stem(problem)));
        std::fs::write(&file, records::ompl_log(problem, records, time_limit))
            .map_err(|e| format!("cannot write {}: {e}", file.display()))?;
    }
    let failed = records.iter().filter(|r| r.status == "error").count();
    let mut text = format!(
        "## Sweep: {} runs, {} problems ({failed} runs failed)\n\nMachine: {}; covplan {}.\n\n",
        records.len(),
        tables.len(),
        records.first().map_or("unknown", |r| r.machine.as_str()),
        env!("CARGO_PKG_VERSION"),
    );
    text.push_str(&summary::markdown(records));
    for record in records.iter().filter(|r| r.error.is_some()) {
        let _ = writeln!(
            text,
            "- job {} ({} on {}, seed {}): {}",
            record.job,
            record.planner,
            record.problem,
            record.seed,
            record.error.as_deref().unwrap_or_default()
        );
    }
    std::fs::write(out.join("summary.md"), &text)
        .map_err(|e| format!("cannot write summary.md: {e}"))?;
    println!("{text}");
    let plots = out.join("plots");
    create(&plots)?;
    summary::plots(records, &plots).map_err(|e| e.to_string())?;
    eprintln!(
        "wrote {} (records, OMPL logs, summary, plots) in {:.1} s",
        out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
