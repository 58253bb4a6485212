//! Benchmark sweeps of the A* variants: planners × problems × seeds × runs, in parallel.
//!
//! ```text
//! cargo run --release --example sweep -- --scenarios scenarios/ --planners dijkstra,astar,lra:1,lra:4,lra:inf
//! cargo run --release --example sweep -- --families grid:200,unitsquare,partconn --seeds 20
//! cargo run --release --example sweep -- --problems movingai --planners dijkstra,astar,lra:1
//! cargo run --release --example sweep -- --problems movingai:maps/den312d.map --planners astar
//! cargo run --release --example sweep -- --scenarios scenarios/ --shard 2/4 --out out/shard2
//! cargo run --release --example sweep -- --scenarios scenarios/ --shard 2/4 --resume out/shard2
//! cargo run --release --example sweep -- --merge out/shard1 out/shard2 out/shard3 out/shard4 --out out/sweep
//! cargo run --release --example sweep -- --summarise out/sweep   # an interrupted sweep's products
//! ```
//!
//! Writes into `--out`: `sweep.json` (the manifest: covplan's version, the machine kind and the
//! settings), `records.csv` and `records.jsonl` (one record per run, each appended the moment
//! its run finishes, so a sweep killed at any instant keeps every finished run; sorted by job at
//! the end), `ompl/<problem>.log` (OMPL benchmark logs, for `ompl_benchmark_statistics.py` and
//! Planner Arena), `summary.md` (the tables printed), and `plots/` (box plots of time and edge
//! evaluations per planner, and the medians against LRA*'s lookahead). A run that fails or
//! times out is recorded with its status.
//!
//! `--resume DIR` runs the same command into `DIR`, skipping every run already recorded there
//! (runs are keyed by problem, seed, planner, settings and repetition); it refuses a folder whose
//! manifest names another version, machine kind or setting, unless `--force`.
//!
//! SIGINT or SIGTERM stops the sweep: no new run starts, runs in flight get `--grace` seconds
//! to finish (those still running then are abandoned, unrecorded, for `--resume` to redo), the
//! summary, OMPL logs and plots of the finished runs are written, and the exit code is 128 + the
//! signal's number (130 for SIGINT, 143 for SIGTERM). A second signal exits at once with that
//! code; every finished run is on disk already.
//!
//! Exit codes: 0 done; 1 planners disagreed (every planner is optimal, so all must find the same
//! cost on each problem and seed); 2 an error (bad arguments, a folder that cannot be written or
//! resumed); 130 or 143 interrupted.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::fmt::Write as _;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use clap::Parser;
use covplan::planner::{Choice, Planner, Space};
use covplan::sweep::resume::Manifest;
use covplan::sweep::{
    Job, PeakAllocator, ProblemSpec, Record, RunKey, jobs, parse_shard, records, shard, summary,
};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use signal_hook::consts::{SIGINT, SIGTERM};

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
    /// Where to write (its records are replaced).
    #[arg(long, default_value = "out/sweep")]
    out: PathBuf,
    /// Write into this folder of an earlier run of the same command, keeping its records and
    /// running only the runs not recorded there.
    #[arg(long, conflicts_with = "out")]
    resume: Option<PathBuf>,
    /// Resume even into a folder whose manifest names another covplan version, machine kind or
    /// setting (its records are kept; the manifest becomes this command's).
    #[arg(long, requires = "resume")]
    force: bool,
    /// After SIGINT or SIGTERM, the seconds that runs in flight may take to finish before they
    /// are abandoned (for --resume to run again).
    #[arg(long, default_value_t = 10.0)]
    grace: f64,
    /// Run only the K-th of N disjoint parts of the sweep.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    /// Instead of running, merge the records of these shard folders into `--out`, each run once.
    #[arg(long, num_args = 1.., conflicts_with_all = ["scenarios", "families", "shard", "resume"])]
    merge: Vec<PathBuf>,
    /// With --merge: refuse a shard folder that holds fewer runs than its manifest promises.
    #[arg(long, requires = "merge")]
    require_complete: bool,
    /// Instead of running, write the OMPL logs, summary and plots of the records in this folder
    /// (a sweep that was interrupted, say), and sort its records by job.
    #[arg(long, conflicts_with_all = ["scenarios", "families", "shard", "merge", "resume"])]
    summarise: Option<PathBuf>,
    /// Number the jobs from this one, so that the records merge with another sweep's.
    #[arg(long, default_value_t = 0)]
    first_job: usize,
    /// Threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

/// How a sweep ended.
enum Ended {
    /// Every planner agreed (or only the products were written).
    Agreed,
    /// Planners found different costs.
    Disagreed,
    /// A signal stopped it: its number.
    Interrupted(i32),
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(Ended::Agreed) => ExitCode::SUCCESS,
        Ok(Ended::Disagreed) => ExitCode::from(1),
        Ok(Ended::Interrupted(signal)) => ExitCode::from(interrupted_code(signal)),
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}

/// The exit code of a sweep stopped by `signal`: 128 + its number, as a shell reports it.
fn interrupted_code(signal: i32) -> u8 {
    u8::try_from(128 + signal).unwrap_or(u8::MAX)
}

/// Runs, resumes, merges or summarises.
fn run(args: &Args) -> Result<Ended, String> {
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
    let mut ran = None;
    let (out, records) = if let Some(folder) = &args.summarise {
        let file = folder.join(records::JSONL);
        if records::has_torn_line(&file)? {
            eprintln!(
                "warning: {} ends in a torn line (a run cut short); it is left out",
                file.display()
            );
        }
        (folder.as_path(), records::read_jsonl(&file)?)
    } else if args.merge.is_empty() {
        let out = args.resume.as_deref().unwrap_or(&args.out);
        let (records, signals, panicked) = sweep(args, out, time_limit)?;
        ran = Some((signals, panicked));
        (out, records)
    } else {
        (
            args.out.as_path(),
            merge(&args.merge, args.require_complete)?,
        )
    };
    write_all(out, &records, args.time_limit.unwrap_or(0.0), started)?;
    let disagreements = summary::disagreements(&records);
    for line in &disagreements {
        eprintln!("planners disagree: {line}");
    }
    if let Some((signals, panicked)) = ran {
        // Read only now: a signal that came while the products were written counts too.
        if let Some(signal) = signals.received() {
            return Ok(Ended::Interrupted(signal));
        }
        if panicked {
            return Err(format!(
                "a run panicked, and the runs its thread had yet to make were not made; the \
                 others are recorded in {}, and --resume runs the rest",
                out.display()
            ));
        }
    }
    if !disagreements.is_empty() && args.shard.is_some() {
        eprintln!("(a shard's exit code leaves disagreements to the merge, which reports them)");
        return Ok(Ended::Agreed);
    }
    Ok(if disagreements.is_empty() {
        Ended::Agreed
    } else {
        Ended::Disagreed
    })
}

/// Runs the sweep the arguments describe into `out` (resuming it with `--resume`): its
/// records, the signals it listened to, and whether a run panicked.
fn sweep(
    args: &Args,
    out: &Path,
    time_limit: Option<Duration>,
) -> Result<(Vec<Record>, Signals, bool), String> {
    let grace = Duration::try_from_secs_f64(args.grace)
        .map_err(|_| format!("--grace {}: seconds, finite and >= 0", args.grace))?;
    let mut problems = match &args.scenarios {
        Some(folder) => in_spaces(ProblemSpec::scenarios(folder)?, &args.spaces, args.anytime),
        None => Vec::new(),
    };
    problems.extend(args.families.iter().cloned());
    if problems.is_empty() {
        return Err("nothing to run: give --scenarios DIR and/or --families".into());
    }
    let mut all = jobs(&problems, &args.planners, args.seeds, args.runs);
    for job in &mut all {
        job.index += args.first_job;
    }
    // Records that are not runs of this command are numbered after the whole sweep's last job,
    // so that they share no index with another shard's runs either.
    let last = all.iter().map(|job| job.index).max();
    if let Some((k, n)) = args.shard {
        all = shard(all, k, n)?;
    }
    let manifest = Manifest::new(settings(args, &problems), all.len());
    let mut previous = match &args.resume {
        Some(folder) => recorded(folder, &manifest, args.force)?,
        None => Vec::new(),
    };
    let indices: HashMap<RunKey, usize> = all
        .iter()
        .map(|job| (job.key(time_limit), job.index))
        .collect();
    renumber(&mut previous, &indices, last);
    let done: HashSet<RunKey> = previous.iter().map(Record::key).collect();
    let (resumed, to_run): (Vec<Job>, Vec<Job>) = all
        .into_iter()
        .partition(|job| done.contains(&job.key(time_limit)));
    if let Some(threads) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
            .map_err(|e| e.to_string())?;
    }
    let appender = if args.resume.is_some() {
        // Both files start again from the records kept: a kill between the two appends of a
        // record, or an older covplan's columns, leave the CSV file unlike the JSON lines.
        std::fs::create_dir_all(out)
            .map_err(|e| format!("cannot create {}: {e}", out.display()))?;
        records::write_jsonl(&out.join(records::JSONL), &previous)?;
        records::write_csv(&out.join(records::CSV), &previous)?;
        records::Appender::open(out)?
    } else {
        records::Appender::create(out)?
    };
    manifest.write(out)?;
    if !resumed.is_empty() {
        eprintln!(
            "resuming {}: {} resumed (already recorded), {} to run",
            out.display(),
            resumed.len(),
            to_run.len()
        );
    }
    let signals = Signals::listen()?;
    let (ran, panicked) = run_jobs(
        out,
        to_run,
        resumed.len(),
        time_limit,
        appender,
        grace,
        &signals,
    );
    let mut records = previous;
    records.extend(ran);
    records.sort_by_key(|r| r.job);
    Ok((records, signals, panicked))
}

/// Gives each record of a run of this sweep the job index the sweep gives that run, and the
/// others (a forced resume's) indices after the whole sweep's last, `last`, in their order: no
/// two records share an index, in this folder or across the shards of one sweep.
fn renumber(previous: &mut [Record], indices: &HashMap<RunKey, usize>, last: Option<usize>) {
    let mut next = last.map_or(0, |last| last + 1);
    let mut foreign = 0;
    for record in previous.iter_mut() {
        if let Some(&index) = indices.get(&record.key()) {
            record.job = index;
        } else {
            record.job = next;
            next += 1;
            foreign += 1;
        }
    }
    if foreign > 0 {
        eprintln!(
            "warning: {foreign} records in the folder are not runs of this command; they are \
             kept, numbered after its jobs"
        );
    }
}

/// The records already in `folder`, after checking that its manifest matches `manifest`
/// (unless `force`).
fn recorded(folder: &Path, manifest: &Manifest, force: bool) -> Result<Vec<Record>, String> {
    let file = folder.join(records::JSONL);
    let previous = if file.exists() {
        records::read_jsonl(&file)?
    } else {
        Vec::new()
    };
    let mut mismatches: Vec<String> = match Manifest::read(folder)? {
        Some(theirs) => manifest
            .mismatches(&theirs)
            .iter()
            .map(ToString::to_string)
            .collect(),
        None if previous.is_empty() => Vec::new(),
        None => vec![format!(
            "{}: `(missing)` in the folder, so nothing says how its {} records were made",
            covplan::sweep::resume::MANIFEST,
            previous.len()
        )],
    };
    // The records say who made them too (a forced resume rewrote the manifest).
    let kind = |machine: &str| {
        machine
            .split_once("; ")
            .map_or("", |(_, kind)| kind)
            .to_owned()
    };
    for (field, theirs, ours) in [
        (
            "version (of a record)",
            previous
                .iter()
                .map(|r| r.version.clone())
                .find(|v| *v != manifest.version),
            &manifest.version,
        ),
        (
            "machine kind (of a record)",
            previous
                .iter()
                .map(|r| kind(&r.machine))
                .find(|k| *k != manifest.machine_kind),
            &manifest.machine_kind,
        ),
    ] {
        if let Some(theirs) = theirs {
            mismatches.push(format!(
                "{field}: `{theirs}` in the folder, `{ours}` in this command"
            ));
        }
    }
    if !mismatches.is_empty() {
        let list = mismatches.join("\n  ");
        if !force {
            return Err(format!(
                "cannot resume into {}: its records were made another way:\n  {list}\nrerun \
                 with the folder's settings, or add --force to resume anyway (its records are \
                 kept, and only the runs not among them are run)",
                folder.display()
            ));
        }
        eprintln!(
            "warning: resuming into {} although its records were made another way (--force):\n  \
             {list}",
            folder.display()
        );
    }
    Ok(previous)
}

/// The settings a resumed sweep must share with the folder's records, by name.
fn settings(args: &Args, problems: &[ProblemSpec]) -> BTreeMap<String, String> {
    let join = |items: Vec<String>| items.join(",");
    let problems = problems
        .iter()
        .map(|problem| match problem.digest() {
            Some(digest) => format!("{} [{digest}]", problem.name()),
            None => problem.name(),
        })
        .collect();
    let planners = args.planners.iter().map(Planner::name).collect();
    let spaces = args.spaces.iter().map(|s| format!("{s:?}")).collect();
    [
        ("problems", join(problems)),
        ("planners", join(planners)),
        ("spaces", join(spaces)),
        ("anytime", args.anytime.to_string()),
        ("seeds", args.seeds.to_string()),
        ("runs", args.runs.to_string()),
        (
            "time limit",
            args.time_limit.map_or("none".into(), |s| format!("{s} s")),
        ),
        (
            "shard",
            args.shard
                .map_or("none".into(), |(k, n)| format!("{k}/{n}")),
        ),
        ("first job", args.first_job.to_string()),
    ]
    .into_iter()
    .map(|(name, value)| (name.to_owned(), value))
    .collect()
}

/// The records of the shard folders, each run once. A shard whose manifest promises more runs
/// than it holds is reported, and refused if `complete`.
fn merge(folders: &[PathBuf], complete: bool) -> Result<Vec<Record>, String> {
    let mut shards = Vec::new();
    for folder in folders {
        let shard = records::read_jsonl(&folder.join(records::JSONL))?;
        let manifest = Manifest::read(folder)?;
        if complete && manifest.is_none() {
            return Err(format!(
                "{} has no {}, so nothing says how many runs it should hold (--require-complete)",
                folder.display(),
                covplan::sweep::resume::MANIFEST
            ));
        }
        if let Some(manifest) = manifest {
            let runs: HashSet<RunKey> = shard.iter().map(Record::key).collect();
            if runs.len() < manifest.runs {
                let message = format!(
                    "{} holds {} of its {} runs: finish it with --resume {0}",
                    folder.display(),
                    runs.len(),
                    manifest.runs
                );
                if complete {
                    return Err(format!("{message} (--require-complete)"));
                }
                eprintln!("warning: {message}");
            }
        }
        shards.push(shard);
    }
    let merged = records::merge(shards)?;
    let present: std::collections::BTreeSet<usize> = merged.iter().map(|r| r.job).collect();
    let missing = present.last().map_or(0, |&last| last + 1 - present.len());
    if missing > 0 {
        eprintln!(
            "warning: {missing} jobs below the last one recorded are missing: a shard was not \
             merged?"
        );
    }
    Ok(merged)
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
                ProblemSpec::Scenario {
                    file,
                    problem,
                    digest,
                } => {
                    let mut problem = problem.clone();
                    if let Some(space) = space {
                        problem.planning.space = space;
                    }
                    problem.planning.anytime = anytime && problem.planning.space == Space::Joint;
                    ProblemSpec::Scenario {
                        file: file.clone(),
                        problem,
                        digest: digest.clone(),
                    }
                }
                other => other.clone(),
            })
        })
        .collect()
}

/// SIGINT and SIGTERM: the first sets a flag (and which signal it was), a second exits at once.
struct Signals {
    stopping: Arc<AtomicBool>,
    which: Arc<AtomicUsize>,
}

impl Signals {
    fn listen() -> Result<Self, String> {
        let signals = Self {
            stopping: Arc::new(AtomicBool::new(false)),
            which: Arc::new(AtomicUsize::new(0)),
        };
        for signal in [SIGINT, SIGTERM] {
            let code = i32::from(interrupted_code(signal));
            // The exit must be registered first, so that the first signal finds it disarmed.
            signal_hook::flag::register_conditional_shutdown(
                signal,
                code,
                Arc::clone(&signals.stopping),
            )
            .and_then(|_| {
                let number = usize::try_from(signal).unwrap_or_default();
                signal_hook::flag::register_usize(signal, Arc::clone(&signals.which), number)
            })
            .and_then(|_| signal_hook::flag::register(signal, Arc::clone(&signals.stopping)))
            .map_err(|e| format!("cannot handle signal {signal}: {e}"))?;
        }
        Ok(signals)
    }

    fn stopping(&self) -> bool {
        self.stopping.load(Ordering::SeqCst)
    }

    /// The signal received, if any.
    fn received(&self) -> Option<i32> {
        i32::try_from(self.which.load(Ordering::SeqCst))
            .ok()
            .filter(|&signal| signal != 0)
    }
}

/// What the runs share: the record files, the records of the runs finished, and progress.
struct Finished {
    appender: records::Appender,
    records: Vec<Record>,
    /// The first record that could not be appended.
    unwritten: Option<String>,
}

/// Runs the jobs into `out` in parallel with a progress bar (a line every 10 s where stderr is
/// not a terminal, as in a batch job's log), appending each record to `appender` as its job
/// finishes. After a signal no job starts, and the jobs in flight get `grace` to finish. The
/// records of those finished come back, and whether a run panicked. A record that cannot be
/// appended is reported once, and the sweep goes on: its records are written again, whole, at
/// the end.
fn run_jobs(
    out: &Path,
    to_run: Vec<Job>,
    resumed: usize,
    time_limit: Option<Duration>,
    appender: records::Appender,
    grace: Duration,
    signals: &Signals,
) -> (Vec<Record>, bool) {
    let total = to_run.len();
    let started = Instant::now();
    let finished = Arc::new(Mutex::new(Finished {
        appender,
        records: Vec::with_capacity(total),
        unwritten: None,
    }));
    let begun = Arc::new(AtomicUsize::new(0));
    let terminal = std::io::stderr().is_terminal();
    let progress = ProgressBar::new(total as u64);
    progress.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {prefix}{elapsed} elapsed, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    if resumed > 0 {
        progress.set_prefix(format!("{resumed} resumed (already recorded), "));
    }
    // The searches run on their own thread, so that this one can stop waiting for them.
    let worker = {
        let (finished, begun, progress) =
            (Arc::clone(&finished), Arc::clone(&begun), progress.clone());
        let stopping = Arc::clone(&signals.stopping);
        std::thread::spawn(move || {
            to_run.par_iter().for_each(|job| {
                if stopping.load(Ordering::SeqCst) {
                    return;
                }
                begun.fetch_add(1, Ordering::SeqCst);
                let record = job.run(time_limit);
                let mut shared = finished.lock().unwrap_or_else(PoisonError::into_inner);
                if let Err(error) = shared.appender.append(&record) {
                    shared.unwritten.get_or_insert(error);
                }
                progress.set_message(format!("{} {}", record.problem, record.planner));
                shared.records.push(record);
                progress.inc(1);
            });
        })
    };
    let report = |done: usize| {
        let elapsed = started.elapsed().as_secs_f64();
        let eta = elapsed / done.max(1) as f64 * (total - done) as f64;
        eprintln!(
            "{done}/{total} runs, {resumed} resumed (already recorded), {elapsed:.0} s \
             elapsed, ETA {eta:.0} s"
        );
    };
    let mut reported = Instant::now();
    let mut deadline = None;
    while !worker.is_finished() {
        if deadline.is_none() && signals.stopping() {
            deadline = Some(Instant::now() + grace);
            progress.suspend(|| {
                eprintln!(
                    "stopping: no new run starts; the runs in flight get {:.1} s to finish \
                     (a second signal exits at once)",
                    grace.as_secs_f64()
                );
            });
        }
        if deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        if !terminal && reported.elapsed() >= Duration::from_secs(10) {
            reported = Instant::now();
            report(progress.position().try_into().unwrap_or(usize::MAX));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    progress.finish_and_clear();
    let completed = worker.is_finished();
    let panicked = completed && worker.join().is_err();
    let mut shared = finished.lock().unwrap_or_else(PoisonError::into_inner);
    let records = std::mem::take(&mut shared.records);
    if !terminal {
        report(records.len());
    }
    if let Some(error) = shared.unwritten.take() {
        eprintln!("warning: records were not all appended as they finished: {error}");
    }
    if let Some(signal) = signals.received() {
        let name = signal_hook::low_level::signal_name(signal).unwrap_or("a signal");
        let abandoned = begun.load(Ordering::SeqCst) - records.len();
        eprintln!(
            "interrupted by {name}: {} of {total} runs finished ({abandoned} abandoned in \
             flight, {} not started); rerun the command with --resume {} to finish",
            records.len(),
            total - begun.load(Ordering::SeqCst),
            out.display()
        );
    }
    if !completed {
        // Runs still in flight must not append after the files are rewritten: they wait on
        // this lock until the process exits.
        std::mem::forget(shared);
    }
    (records, panicked)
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
