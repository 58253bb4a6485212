//! Records on disk: CSV, JSON lines, and OMPL benchmark logs.
//!
//! CSV and JSON lines hold the same fields ([`Record`]); a missing value is an empty CSV field or
//! a JSON `null`. The OMPL log (one per problem, one "experiment" each) follows the format that
//! `ompl_benchmark_statistics.py` parses and Planner Arena plots: each planner's runs with
//! `time REAL`, `solved BOOLEAN`, `status ENUM`-like integer, and covplan's counters; a failed
//! run's cost and path length are empty fields (missing), never `inf` or 0.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::{BufRead, Write};
use std::path::Path;

use super::Record;

/// Writes `records` as CSV with a header.
///
/// # Errors
///
/// A message naming the file.
pub fn write_csv(file: &Path, records: &[Record]) -> Result<(), String> {
    let failed = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", file.display());
    let mut writer = csv::Writer::from_path(file).map_err(|e| failed(&e))?;
    for record in records {
        writer.serialize(record).map_err(|e| failed(&e))?;
    }
    writer.flush().map_err(|e| failed(&e))
}

/// Reads records written by [`write_csv`].
///
/// # Errors
///
/// A message naming the file and the row.
pub fn read_csv(file: &Path) -> Result<Vec<Record>, String> {
    let mut reader =
        csv::Reader::from_path(file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    reader
        .deserialize()
        .enumerate()
        .map(|(row, record)| {
            record.map_err(|e| format!("{}: row {}: {e}", file.display(), row + 2))
        })
        .collect()
}

/// Writes `records` as JSON lines, one object a line.
///
/// # Errors
///
/// A message naming the file.
pub fn write_jsonl(file: &Path, records: &[Record]) -> Result<(), String> {
    let failed = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", file.display());
    let mut out = std::io::BufWriter::new(std::fs::File::create(file).map_err(|e| failed(&e))?);
    for record in records {
        serde_json::to_writer(&mut out, record).map_err(|e| failed(&e))?;
        out.write_all(b"\n").map_err(|e| failed(&e))?;
    }
    out.flush().map_err(|e| failed(&e))
}

/// Reads records written by [`write_jsonl`].
///
/// # Errors
///
/// A message naming the file and the line.
pub fn read_jsonl(file: &Path) -> Result<Vec<Record>, String> {
    let input =
        std::fs::File::open(file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    let mut records = Vec::new();
    for (number, line) in std::io::BufReader::new(input).lines().enumerate() {
        let line = line.map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        if line.trim().is_empty() {
            continue;
        }
        records.push(
            serde_json::from_str(&line)
                .map_err(|e| format!("{}: line {}: {e}", file.display(), number + 1))?,
        );
    }
    Ok(records)
}

/// Combines the records of several shards: sorted by job, each job once (the first record of a
/// job given twice is kept, so merging a shard twice is harmless).
///
/// # Errors
///
/// A message naming a job recorded twice as different runs (another planner, problem, seed or
/// repetition): shards of different sweeps.
pub fn merge(shards: Vec<Vec<Record>>) -> Result<Vec<Record>, String> {
    let mut by_job: BTreeMap<usize, Record> = BTreeMap::new();
    for record in shards.into_iter().flatten() {
        if let Some(previous) = by_job.get(&record.job) {
            if (
                &previous.planner,
                &previous.problem,
                previous.seed,
                previous.run,
            ) != (&record.planner, &record.problem, record.seed, record.run)
            {
                return Err(format!(
                    "job {} is recorded twice, as different runs: the shards are not from one sweep",
                    record.job
                ));
            }
            continue;
        }
        by_job.insert(record.job, record);
    }
    Ok(by_job.into_values().collect())
}

/// The properties of every run in the OMPL log, with their types.
const PROPERTIES: [&str; 15] = [
    "time REAL",
    "solved BOOLEAN",
    "status ENUM",
    "cost REAL",
    "path edges INTEGER",
    "time evaluating REAL",
    "time searching REAL",
    "expansions INTEGER",
    "edge evaluations INTEGER",
    "collision checks INTEGER",
    "cache hits INTEGER",
    "rewires INTEGER",
    "reexpansions INTEGER",
    "memory REAL",
    "seed INTEGER",
];

/// The statuses, in the order of the log's enum.
const STATUSES: [&str; 5] = [
    "solved",
    "no_path",
    "time_limit",
    "expansion_limit",
    "error",
];

/// The OMPL benchmark log of one problem's records (an experiment), as a string.
///
/// `time_limit` is in seconds (0 for none); the memory limit is written as 0 (none), and the
/// time spent collecting the data as the sum of the runs' times.
pub fn ompl_log(problem: &str, records: &[Record], time_limit: f64) -> String {
    let mut planners: BTreeMap<&str, Vec<&Record>> = BTreeMap::new();
    for record in records.iter().filter(|r| r.problem == problem) {
        planners
            .entry(record.planner.as_str())
            .or_default()
            .push(record);
    }
    let first = records.iter().find(|r| r.problem == problem);
    let (machine, version) = first.map_or(("unknown", "unknown"), |r| {
        (r.machine.as_str(), r.version.as_str())
    });
    let runs = planners.values().map(Vec::len).max().unwrap_or(0);
    let total_time: f64 = planners.values().flatten().map(|r| r.time_total).sum();
    let mut log = String::new();
    let _ = writeln!(log, "covplan version {version}");
    let _ = writeln!(
        log,
        "Experiment {}",
        problem.replace(char::is_whitespace, "_")
    );
    let host = machine.split(';').next().unwrap_or(machine).trim();
    let _ = writeln!(log, "Running on {}", host.replace(char::is_whitespace, "_"));
    let _ = writeln!(log, "Starting at {}", unix_time());
    let _ = writeln!(log, "<<<|\nproblem {problem}\n|>>>");
    let _ = writeln!(log, "<<<|\n{machine}\n|>>>");
    let _ = writeln!(log, "0 is the random seed");
    let _ = writeln!(log, "{time_limit} seconds per run");
    let _ = writeln!(log, "0 MB per run");
    let _ = writeln!(log, "{runs} runs per planner");
    let _ = writeln!(log, "{total_time} seconds spent to collect the data");
    let _ = writeln!(log, "1 enum types");
    let _ = writeln!(log, "status|{}", STATUSES.join("|"));
    let _ = writeln!(log, "{} planners", planners.len());
    for (planner, runs) in &planners {
        let _ = writeln!(log, "covplan_{}", planner.replace(':', "_"));
        let _ = writeln!(log, "0 common properties");
        let _ = writeln!(log, "{} properties for each run", PROPERTIES.len());
        for property in PROPERTIES {
            let _ = writeln!(log, "{property}");
        }
        let _ = writeln!(log, "{} runs", runs.len());
        for r in runs {
            let status = STATUSES.iter().position(|s| *s == r.status).unwrap_or(4);
            let optional = |v: Option<String>| v.unwrap_or_default();
            let fields = [
                r.time_total.to_string(),
                u8::from(r.solved).to_string(),
                status.to_string(),
                optional(r.cost.map(|c| c.to_string())),
                optional(r.path_edges.map(|e| e.to_string())),
                r.time_evaluating.to_string(),
                r.time_searching.to_string(),
                r.expansions.to_string(),
                r.edge_evaluations.to_string(),
                r.collision_checks.to_string(),
                r.cache_hits.to_string(),
                r.rewires.to_string(),
                r.reexpansions.to_string(),
                optional(
                    r.peak_memory_bytes
                        .map(|b| (b as f64 / 1_048_576.0).to_string()),
                ),
                r.seed.to_string(),
            ];
            for field in fields {
                let _ = write!(log, "{field}; ");
            }
            let _ = writeln!(log);
        }
        let _ = writeln!(log, ".");
    }
    log
}

fn unix_time() -> String {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or_else(
            |_| "unknown".into(),
            |d| format!("{} (Unix time)", d.as_secs()),
        )
}
