//! The Slurm job-array recipe of `scripts/slurm`, run for real: a single-node Slurm cluster
//! started by the test, a sweep submitted as a 3-task array with its merge job, one task
//! cancelled mid-run with `scancel`, the task resubmitted (it resumes its shard), and the merged
//! records compared with a single-process run of the same sweep, job for job.
//!
//! It needs root (or sudo) and Debian's `slurm-wlm` and `munge`, so it is ignored by `cargo
//! test`; `.ci/run` runs it:
//!
//! ```text
//! scripts/slurm/single-node.sh install
//! cargo test --test slurm -- --ignored
//! ```

#![cfg(feature = "sweep")]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use covplan::sweep::Record;

mod common;

/// The sweep: 288 runs, about 25 s of work for one core at the test profile's speed.
const SWEEP: [&str; 6] = [
    "--families",
    "grid:50,partconn,unitsquare",
    "--seeds",
    "24",
    "--planners",
    "dijkstra,astar,lra:1,lra:inf",
];

/// The package's folder.
fn package() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `scripts/slurm/single-node.sh` with `args`.
fn script(args: &[&str]) -> Output {
    Command::new(package().join("scripts/slurm/single-node.sh"))
        .args(args)
        .output()
        .expect("scripts/slurm/single-node.sh runs")
}

/// A single-node Slurm cluster with its files in a fresh folder; stopped and removed on drop.
struct Cluster {
    root: PathBuf,
}

impl Cluster {
    fn start() -> Self {
        let root = std::env::temp_dir().join(format!("covplan-slurm-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let cluster = Self { root };
        let started = script(&["start", cluster.folder().to_str().unwrap()]);
        assert!(
            started.status.success(),
            "Slurm did not start:\n{}{}",
            String::from_utf8_lossy(&started.stdout),
            String::from_utf8_lossy(&started.stderr)
        );
        cluster
    }

    fn folder(&self) -> PathBuf {
        self.root.join("cluster")
    }

    /// `program` with `args`, in the package's folder, talking to this cluster and using the
    /// test's build of the sweep example; its stdout, after checking that it succeeded.
    fn run(&self, program: &str, args: &[&str]) -> String {
        let out = Command::new(program)
            .args(args)
            .current_dir(package())
            .env("SLURM_CONF", self.folder().join("slurm.conf"))
            .env("COVPLAN_SWEEP", common::examples::sweep_command())
            .output()
            .unwrap_or_else(|e| panic!("{program} does not run: {e}"));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{program} {args:?}: {stderr}");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Submits the sweep's array (or only `tasks` of it): the array's and the merge job's IDs.
    fn submit(&self, tasks: Option<&str>, out: &Path) -> (String, String) {
        let submit = package().join("scripts/slurm/submit.sh");
        let mut args: Vec<&str> = tasks.map_or_else(Vec::new, |t| vec!["--tasks", t]);
        args.extend(["3", out.to_str().unwrap()]);
        args.extend(SWEEP);
        let ids = self.run(submit.to_str().unwrap(), &args);
        let (array, merge) = ids.trim().split_once(' ').expect("two job IDs");
        (array.into(), merge.into())
    }

    /// The state of job `id` (`RUNNING`, `COMPLETED`, `CANCELLED`…), as `scontrol` shows it.
    fn state(&self, id: &str) -> String {
        let shown = self.run("scontrol", &["show", "job", id]);
        shown
            .split_whitespace()
            .find_map(|field| field.strip_prefix("JobState="))
            .unwrap_or("UNKNOWN")
            .into()
    }

    /// Waits until job `id` (every task, for an array) has left the queue.
    fn wait_gone(&self, id: &str, logs: &Path) {
        let since = Instant::now();
        while !self
            .run("squeue", &["-h", "-j", id, "-o", "%i"])
            .trim()
            .is_empty()
        {
            assert!(
                since.elapsed() < Duration::from_secs(600),
                "job {id} still queued after 10 minutes; logs:\n{}",
                read_logs(logs)
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = script(&["stop", self.folder().to_str().unwrap()]);
        let _ = std::fs::remove_dir_all(&self.root);
    }
}

/// Every log of the array, for failure messages.
fn read_logs(logs: &Path) -> String {
    let mut text = String::new();
    for entry in std::fs::read_dir(logs).into_iter().flatten().flatten() {
        let body = std::fs::read_to_string(entry.path()).unwrap_or_default();
        let _ = writeln!(text, "--- {}\n{body}", entry.path().display());
    }
    text
}

#[test]
#[ignore = "needs root and Debian's slurm-wlm and munge (scripts/slurm/single-node.sh install); \
            run with cargo test --test slurm -- --ignored"]
fn a_job_array_cancelled_and_resubmitted_merges_into_the_single_process_sweep() {
    let cluster = Cluster::start();
    let sweep = common::examples::sweep_command();
    let single = cluster.root.join("single");
    let status = Command::new(sweep)
        .args(SWEEP)
        .arg("--out")
        .arg(&single)
        .output()
        .unwrap();
    assert!(status.status.success(), "the single-process sweep failed");
    let expected = common::records::by_job(&single);

    let out = cluster.root.join("array");
    let logs = out.join("logs");
    let (array, merge) = cluster.submit(None, &out);
    let task = format!("{array}_2");
    let shard = out.join("shard-2");
    let since = Instant::now();
    while !(cluster.state(&task) == "RUNNING" && common::records::recorded(&shard) > 0) {
        assert!(
            since.elapsed() < Duration::from_secs(300),
            "task 2 never got under way (state {}); logs:\n{}",
            cluster.state(&task),
            read_logs(&logs)
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    cluster.run("scancel", &[&task]);
    cluster.wait_gone(&array, &logs);
    assert_eq!(cluster.state(&task), "CANCELLED", "{}", read_logs(&logs));
    // The array failed, so its merge job cancelled itself, without merging.
    cluster.wait_gone(&merge, &logs);
    assert_eq!(cluster.state(&merge), "CANCELLED");
    assert!(!out.join("merged").exists());
    let manifest = covplan::sweep::resume::Manifest::read(&shard)
        .unwrap()
        .expect("the shard's manifest");
    let kept = common::records::recorded(&shard);
    assert!(
        kept > 0 && kept < manifest.runs,
        "the cancelled task recorded {kept} of its {} runs: not mid-run",
        manifest.runs
    );

    let (again, merge) = cluster.submit(Some("2"), &out);
    cluster.wait_gone(&again, &logs);
    cluster.wait_gone(&merge, &logs);
    let log = read_logs(&logs);
    assert_eq!(cluster.state(&merge), "COMPLETED", "{log}");
    assert!(log.contains(&format!(": {kept} resumed")), "{log}");

    let merged = common::records::by_job(&out.join("merged"));
    assert_eq!(merged.len(), expected.len(), "{log}");
    for (job, record) in &merged {
        let reference = &expected[job];
        assert_eq!(record.key(), reference.key());
        assert_eq!(record.status, reference.status, "job {job}");
        assert_eq!(
            record.cost.map(f64::to_bits),
            reference.cost.map(f64::to_bits),
            "job {job}"
        );
        let counters = |r: &Record| (r.expansions, r.edge_evaluations, r.path_edges);
        assert_eq!(counters(record), counters(reference), "job {job}");
    }
    assert!(out.join("merged/summary.md").exists());
}
