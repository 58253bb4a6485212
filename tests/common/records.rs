//! A sweep's folder as the tests read it.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::{Duration, Instant};

use covplan::sweep::{Record, records};

/// The records of `folder`'s JSON lines, by job; fails if a job is recorded twice.
pub(crate) fn by_job(folder: &Path) -> BTreeMap<usize, Record> {
    let all = records::read_jsonl(&folder.join(records::JSONL)).unwrap();
    let count = all.len();
    let by_job: BTreeMap<usize, Record> = all.into_iter().map(|r| (r.job, r)).collect();
    assert_eq!(
        by_job.len(),
        count,
        "{}: a job recorded twice",
        folder.display()
    );
    by_job
}

/// The runs recorded in `folder` so far (none when it has no records file yet).
pub(crate) fn recorded(folder: &Path) -> usize {
    records::read_jsonl(&folder.join(records::JSONL)).map_or(0, |r| r.len())
}

/// Waits until `folder` holds at least `runs` records; fails after a minute.
pub(crate) fn wait_for(folder: &Path, runs: usize) {
    let since = Instant::now();
    while recorded(folder) < runs {
        assert!(
            since.elapsed() < Duration::from_secs(60),
            "{} holds {} of the {runs} records awaited after a minute",
            folder.display(),
            recorded(folder)
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}
