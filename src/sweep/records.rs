//! Records on disk: CSV, JSON lines, and OMPL benchmark logs.
//!
//! CSV and JSON lines hold the same fields ([`Record`]); a missing value is an empty CSV field or
//! a JSON `null`. A sweep appends each record the moment its job finishes ([`Appender`]), one
//! whole line at a time, so a process killed at any instant leaves at most one torn line: the
//! last, without its newline. The readers drop such a line, and [`Appender::open`] cuts it off
//! before appending; a line that ends in a newline is data, and a bad one is an error.
//!
//! The OMPL log (one per problem, one "experiment" each) follows the format that
//! `ompl_benchmark_statistics.py` parses and Planner Arena plots: each planner's runs with
//! `time REAL`, `solved BOOLEAN`, `status ENUM`-like integer, and covplan's counters; a failed
//! run's cost and path length are empty fields (missing), never `inf` or 0.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::{Record, RunKey};

/// The JSON lines file of a sweep's folder.
pub const JSONL: &str = "records.jsonl";
/// The CSV file of a sweep's folder.
pub const CSV: &str = "records.csv";

/// Writes `records` as CSV with a header, replacing `file` only once the new one is complete.
///
/// # Errors
///
/// A message naming the file.
pub fn write_csv(file: &Path, records: &[Record]) -> Result<(), String> {
    replace(file, |out| {
        let mut writer = csv::Writer::from_writer(out);
        for record in records {
            writer.serialize(record).map_err(|e| e.to_string())?;
        }
        writer.flush().map_err(|e| e.to_string())
    })
}

/// Reads records written by [`write_csv`] or appended by an [`Appender`], without a torn last
/// row.
///
/// # Errors
///
/// A message naming the file and the row.
pub fn read_csv(file: &Path) -> Result<Vec<Record>, String> {
    let text = whole_lines(file, Format::Csv)?;
    csv::Reader::from_reader(text.as_bytes())
        .deserialize()
        .enumerate()
        .map(|(row, record)| {
            record.map_err(|e| format!("{}: row {}: {e}", file.display(), row + 2))
        })
        .collect()
}

/// Writes `records` as JSON lines, one object a line, replacing `file` only once the new one is
/// complete.
///
/// # Errors
///
/// A message naming the file.
pub fn write_jsonl(file: &Path, records: &[Record]) -> Result<(), String> {
    replace(file, |out| {
        let mut out = std::io::BufWriter::new(out);
        for record in records {
            out.write_all(&json_line(record)?)
                .map_err(|e| e.to_string())?;
        }
        out.flush().map_err(|e| e.to_string())
    })
}

/// Reads records written by [`write_jsonl`] or appended by an [`Appender`], without a torn
/// last line.
///
/// # Errors
///
/// A message naming the file and the line.
pub fn read_jsonl(file: &Path) -> Result<Vec<Record>, String> {
    let text = whole_lines(file, Format::JsonLines)?;
    let mut records = Vec::new();
    for (number, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        records.push(
            serde_json::from_str(line)
                .map_err(|e| format!("{}: line {}: {e}", file.display(), number + 1))?,
        );
    }
    Ok(records)
}

/// Whether the JSON lines `file` ends in a torn line: bytes after its last newline, which a
/// process killed while writing left. The readers ignore them, and [`Appender::open`] cuts them
/// off.
///
/// # Errors
///
/// A message naming the file when it cannot be read.
pub fn has_torn_line(file: &Path) -> Result<bool, String> {
    let bytes = std::fs::read(file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    Ok(complete_len(&bytes, Format::JsonLines) < bytes.len())
}

/// How a record's line ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    /// At a newline: JSON escapes the newlines inside strings.
    JsonLines,
    /// At a newline outside quotes: a CSV field may hold a line break, quoted.
    Csv,
}

/// The length of the whole records at the start of `bytes`: up to and including the last
/// newline that ends one.
fn complete_len(bytes: &[u8], format: Format) -> usize {
    let mut quoted = false;
    let mut end = 0;
    for (i, &byte) in bytes.iter().enumerate() {
        match byte {
            // A doubled quote inside a field toggles twice: no change, as it should be.
            b'"' if format == Format::Csv => quoted = !quoted,
            b'\n' if !quoted => end = i + 1,
            _ => {}
        }
    }
    end
}

/// The text of `file`'s whole records (a torn line may end inside a character, so the cut is
/// made on bytes).
fn whole_lines(file: &Path, format: Format) -> Result<String, String> {
    let mut bytes =
        std::fs::read(file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    bytes.truncate(complete_len(&bytes, format));
    String::from_utf8(bytes).map_err(|e| format!("{}: not UTF-8 text: {e}", file.display()))
}

/// One record as a JSON line, newline included.
fn json_line(record: &Record) -> Result<Vec<u8>, String> {
    let mut line = serde_json::to_vec(record).map_err(|e| e.to_string())?;
    line.push(b'\n');
    Ok(line)
}

/// Writes `file` through `write` into a temporary file beside it, then renames that over it:
/// a kill during the write leaves the old file whole.
pub(super) fn replace(
    file: &Path,
    write: impl FnOnce(&mut File) -> Result<(), String>,
) -> Result<(), String> {
    let failed = |e: &dyn std::fmt::Display| format!("cannot write {}: {e}", file.display());
    let mut name = file.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    let partial = file.with_file_name(name);
    let mut out = File::create(&partial).map_err(|e| failed(&e))?;
    write(&mut out).map_err(|e| failed(&e))?;
    out.sync_all().map_err(|e| failed(&e))?;
    std::fs::rename(&partial, file).map_err(|e| failed(&e))
}

/// Appends a sweep's records to its folder's [`JSONL`] and [`CSV`] files as its jobs finish.
///
/// Each record is written as one whole line to each file and flushed to the operating system
/// before [`append`](Self::append) returns, so a process killed at any later instant keeps it.
/// (A power cut may still lose what the system had not yet written to the disk.)
#[derive(Debug)]
pub struct Appender {
    dir: PathBuf,
    jsonl: File,
    csv: File,
    csv_header: bool,
}

impl Appender {
    /// Starts both files afresh in `dir` (created if missing), replacing any records there.
    ///
    /// # Errors
    ///
    /// A message naming the folder or file that cannot be created.
    pub fn create(dir: &Path) -> Result<Self, String> {
        Self::opened(dir, true)
    }

    /// Opens both files in `dir` to append to the records already there (created if missing),
    /// first cutting off a torn last line.
    ///
    /// # Errors
    ///
    /// A message naming the folder or file that cannot be opened.
    pub fn open(dir: &Path) -> Result<Self, String> {
        Self::opened(dir, false)
    }

    fn opened(dir: &Path, fresh: bool) -> Result<Self, String> {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let open = |name: &str, format| -> Result<(File, bool), String> {
            let path = dir.join(name);
            let failed = |e: std::io::Error| format!("cannot open {}: {e}", path.display());
            let mut file = OpenOptions::new()
                .create(true)
                .read(true)
                .write(true)
                .truncate(fresh)
                .open(&path)
                .map_err(failed)?;
            let kept = if fresh {
                0
            } else {
                whole_lines(&path, format)?.len() as u64
            };
            file.set_len(kept).map_err(failed)?;
            file.seek(SeekFrom::End(0)).map_err(failed)?;
            Ok((file, kept == 0))
        };
        let (jsonl, _) = open(JSONL, Format::JsonLines)?;
        let (csv, csv_header) = open(CSV, Format::Csv)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            jsonl,
            csv,
            csv_header,
        })
    }

    /// Appends `record` to both files.
    ///
    /// # Errors
    ///
    /// A message naming the file that cannot be written.
    pub fn append(&mut self, record: &Record) -> Result<(), String> {
        let failed = |name: &str, e: &dyn std::fmt::Display| {
            format!("cannot write {}: {e}", self.dir.join(name).display())
        };
        let line = json_line(record).map_err(|e| failed(JSONL, &e))?;
        self.jsonl.write_all(&line).map_err(|e| failed(JSONL, &e))?;
        let mut writer = csv::WriterBuilder::new()
            .has_headers(self.csv_header)
            .from_writer(Vec::new());
        writer.serialize(record).map_err(|e| failed(CSV, &e))?;
        let row = writer.into_inner().map_err(|e| failed(CSV, &e))?;
        self.csv.write_all(&row).map_err(|e| failed(CSV, &e))?;
        self.csv_header = false;
        Ok(())
    }
}

/// Combines the records of several shards (or of a sweep and its resumptions): each run once,
/// by its [key](Record::key), sorted by job. A run recorded twice with the same outcome is
/// kept once (the first), so merging a shard twice, or shards that overlap, is harmless.
///
/// # Errors
///
/// A message naming the run, when
/// - a run is recorded twice with different outcomes (status, cost, path length, expansions,
///   edge evaluations or collision checks): the records are not of one covplan. Runs under a
///   time limit are not compared: how far they got depends on the machine's speed.
/// - a job index is recorded as two different runs: shards of different sweeps.
pub fn merge(shards: Vec<Vec<Record>>) -> Result<Vec<Record>, String> {
    let mut by_key: BTreeMap<RunKey, Record> = BTreeMap::new();
    let mut by_job: BTreeMap<usize, RunKey> = BTreeMap::new();
    for record in shards.into_iter().flatten() {
        let key = record.key();
        if let Some(kept) = by_key.get(&key) {
            if let Some(field) = different_outcome(kept, &record) {
                return Err(format!(
                    "{key} is recorded twice with different outcomes ({field}): the records \
                     are not of one covplan and machine"
                ));
            }
            continue;
        }
        if let Some(other) = by_job.insert(record.job, key.clone()) {
            return Err(format!(
                "job {} is recorded as two different runs ({other}; {key}): the shards are \
                 not from one sweep",
                record.job
            ));
        }
        by_key.insert(key, record);
    }
    let mut merged: Vec<Record> = by_key.into_values().collect();
    merged.sort_by_key(|record| record.job);
    Ok(merged)
}

/// The first outcome field in which two records of one run differ, with both values; `None`
/// when they agree or when the run was under a time limit.
fn different_outcome(a: &Record, b: &Record) -> Option<String> {
    if a.timed() || b.timed() {
        return None;
    }
    let fields = [
        ("status", a.status.clone(), b.status.clone()),
        ("cost", format!("{:?}", a.cost), format!("{:?}", b.cost)),
        (
            "path edges",
            format!("{:?}", a.path_edges),
            format!("{:?}", b.path_edges),
        ),
        (
            "expansions",
            a.expansions.to_string(),
            b.expansions.to_string(),
        ),
        (
            "edge evaluations",
            a.edge_evaluations.to_string(),
            b.edge_evaluations.to_string(),
        ),
        (
            "collision checks",
            a.collision_checks.to_string(),
            b.collision_checks.to_string(),
        ),
    ];
    fields
        .into_iter()
        .find(|(_, x, y)| x != y)
        .map(|(field, x, y)| format!("{field} {x} and {y}"))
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
