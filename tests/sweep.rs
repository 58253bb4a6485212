//! Benchmark sweeps (`covplan::sweep`): records survive CSV and JSON lines bit for bit, a sweep
//! over every planner finds one optimal cost per problem and seed (and the cross-check catches a
//! doctored one), shards split a sweep exactly and merge back, the OMPL log has the layout that
//! `ompl_benchmark_statistics.py` reads, the summary orders planners as planners and draws its
//! plots, specs parse as documented, a run stopped by its time limit is a record, not a
//! failure, a sweep killed at any instant keeps every run it finished and resumes, a signal
//! stops it with what it finished written, resuming with other settings is refused, and
//! overlapping shards merge into each run once.

#![cfg(feature = "sweep")]

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::time::Duration;

use covplan::planner::Algorithm;
use covplan::search::INFINITE_LOOKAHEAD;
use covplan::sweep::summary::{Spread, disagreements, markdown, plots, table};
use covplan::sweep::{Job, PeakAllocator, ProblemSpec, Record, jobs, parse_shard, records, shard};

mod common;

// Installed as the `sweep` example installs it, so that records carry a memory figure.
#[global_allocator]
static ALLOCATOR: PeakAllocator = PeakAllocator;

/// Every planner, in the order the summary must list them.
const ALL: &str = "dijkstra,astar,lra:1,lra:4,lra:inf";

/// A run's statuses, in the order of the OMPL log's enum.
const STATUSES: &str = "solved|no_path|time_limit|expansion_limit|error";

/// A fresh folder under the system's temporary folder, removed when dropped.
#[derive(Debug)]
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let name = format!("covplan-sweep-{name}-{}", std::process::id());
        let dir = std::env::temp_dir().join(name);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        Self(dir)
    }
}

/// The scenario file `scenarios/{name}.toml` with its lattice coarsened from 0.1 to
/// `resolution`, alone in a scratch folder (kept alive by the returned guard), as a problem.
fn coarse_scenario(name: &str, resolution: f64) -> (Scratch, Vec<ProblemSpec>) {
    let dir = Scratch::new(name);
    let text = std::fs::read_to_string(format!("scenarios/{name}.toml")).unwrap();
    let coarse = text.replace("resolution = 0.1", &format!("resolution = {resolution}"));
    assert_ne!(coarse, text, "no resolution = 0.1");
    std::fs::write(dir.0.join(format!("{name}-coarse.toml")), coarse).unwrap();
    let problems = ProblemSpec::scenarios(&dir.0).unwrap();
    (dir, problems)
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn planners(list: &str) -> Vec<Algorithm> {
    Algorithm::parse_list(list).unwrap()
}

/// Runs every job of the sweep, in order, without a time limit.
fn sweep(problems: &[ProblemSpec], list: &str, seeds: u64) -> Vec<Record> {
    let all = jobs(problems, &planners(list), seeds, 1);
    all.iter().map(|job| job.run(None)).collect()
}

/// The record's times are non-negative and split the total exactly.
fn check_times(r: &Record) {
    let split = (r.time_searching + r.time_evaluating - r.time_total).abs();
    assert!(
        r.time_searching >= 0.0 && r.time_evaluating >= 0.0 && split <= 1e-12,
        "{r:?}"
    );
}

/// The floating-point fields as bits, so that a round trip is checked to the last bit (and a
/// `-0.0` is not taken for `0.0`); a missing cost is NaN, which no record has.
fn float_bits(r: &Record) -> [u64; 4] {
    let cost = r.cost.unwrap_or(f64::NAN);
    [cost, r.time_total, r.time_evaluating, r.time_searching].map(f64::to_bits)
}

/// A failed run of job `job`: no cost, no path, no memory figure.
fn failed(template: &Record, job: usize, status: &str) -> Record {
    let mut r = template.clone();
    (r.job, r.status) = (job, status.into());
    (r.solved, r.cost, r.path_edges, r.peak_memory_bytes, r.error) =
        (false, None, None, None, None);
    r
}

/// The runs of `planner` on `problem`, in order.
fn runs_of<'a>(all: &'a [Record], problem: &str, planner: &str) -> Vec<&'a Record> {
    all.iter()
        .filter(|r| r.problem == problem && r.planner == planner)
        .collect()
}

/// `splitmix64`: a fixed stream of well-mixed bits for the float cases.
fn mix(i: u64) -> u64 {
    let mut z = i.wrapping_add(1).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A varied set of records: a real sweep's (memory figures, LRA\*'s `u32::MAX` lookahead, a
/// no-path run), an error with every optional field empty and a message with a comma, quotes and
/// a line break, floats from 5e-324 to `f64::MAX`, and many 17-digit floats, as timings are.
fn varied_records() -> Vec<Record> {
    let problems = [ProblemSpec::PartConn, ProblemSpec::UnitSquare];
    let mut all = sweep(&problems, "astar,lra:inf", 4);
    let lazy = all.iter().any(|r| r.lookahead == Some(u32::MAX));
    assert!(lazy && all.iter().any(|r| r.status == "no_path"));
    assert!(all.iter().all(|r| r.peak_memory_bytes.is_some()));
    let template = all[0].clone();
    let mut odd = failed(&template, 1000, "error");
    odd.error = Some("bad input, \"quoted\"; and\na second line".into());
    (odd.machine, odd.lookahead) = ("host, \"x\"; cpu".into(), None);
    all.push(odd);
    let mut extremes = vec![(0.1 + 0.2, 1e-300), (1e-300, f64::MAX)];
    extremes.push((f64::MIN_POSITIVE, 5e-324));
    for (i, (cost, time)) in extremes.into_iter().enumerate() {
        let mut r = template.clone();
        (r.job, r.cost, r.lookahead, r.seed) = (1001 + i, Some(cost), Some(u32::MAX), u64::MAX);
        (r.time_total, r.time_evaluating, r.time_searching) = (time, time, 0.1 + 0.7);
        (r.expansions, r.path_edges) = (u64::MAX, Some(u64::MAX));
        all.push(r);
    }
    for i in 0..300 {
        let unit = (mix(i) >> 11) as f64 / (1_u64 << 53) as f64;
        // Any sign and mantissa, exponents from 2^-1023 to 2^976.
        let wild = mix(i + 1000) & !(0x7ff << 52) | (mix(i + 2000) % 2000) << 52;
        let mut r = template.clone();
        (r.job, r.cost) = (2000 + i as usize, Some(f64::from_bits(wild)));
        (r.time_total, r.time_evaluating, r.time_searching) = (unit, unit * 1e-3, unit * 1e-6);
        all.push(r);
    }
    all
}

/// Checks that `back`, read from `format`, is `written`, to the last bit of every float.
fn check_same(format: &str, back: &[Record], written: &[Record]) {
    assert_eq!(back.len(), written.len(), "{format}");
    for (read, written) in back.iter().zip(written) {
        let bits = (float_bits(read), float_bits(written));
        assert_eq!(bits.0, bits.1, "{format}: {written:?}");
        assert_eq!(read, written, "{format}");
    }
}

/// CSV gives back exactly the records written, bit for bit (see [`varied_records`]).
#[test]
fn records_round_trip_through_csv() {
    let (dir, all) = (Scratch::new("csv"), varied_records());
    let file = dir.0.join("records.csv");
    records::write_csv(&file, &all).unwrap();
    check_same("CSV", &records::read_csv(&file).unwrap(), &all);
}

/// JSON lines give back exactly the records written, bit for bit (see [`varied_records`]).
/// Merging shards reads JSON lines, so a lost bit here makes a merged sweep's timings and costs
/// differ from the shards' own.
#[test]
fn records_round_trip_through_json_lines() {
    let (dir, all) = (Scratch::new("jsonl"), varied_records());
    let file = dir.0.join("records.jsonl");
    records::write_jsonl(&file, &all).unwrap();
    check_same("JSON lines", &records::read_jsonl(&file).unwrap(), &all);
}

/// Every planner is optimal, so a sweep over all of them (a coarse 3-link scenario, which is the
/// same for every seed, once; grids, `UnitSquare` and `PartConn` at 6 seeds, some without a path)
/// finds per problem and seed one outcome: the same cost within 1e-9 (checked here independently
/// of `disagreements`, which must agree), or no path for all. No run errs, and cost and path
/// length are present exactly for solved runs.
#[test]
fn a_sweep_over_every_planner_agrees_on_the_optimal_cost() {
    let (_dir, scenario) = coarse_scenario("three-link", 0.3);
    let families = [ProblemSpec::Grid { side: 20 }, ProblemSpec::UnitSquare];
    let families = [&families[..], &[ProblemSpec::PartConn]].concat();
    let mut all = sweep(&scenario, ALL, 1);
    all.extend(sweep(&families, ALL, 6));
    assert_eq!(all.len(), 5 + 3 * 6 * 5);

    let mut groups: BTreeMap<(&str, u64), Vec<&Record>> = BTreeMap::new();
    for r in &all {
        check_times(r);
        assert!(r.status == "solved" || r.status == "no_path", "{r:?}");
        assert_eq!(r.solved, r.status == "solved", "{r:?}");
        let found = (r.cost.is_some(), r.path_edges.is_some());
        assert_eq!(found, (r.solved, r.solved), "{r:?}");
        assert!(r.error.is_none(), "{r:?}");
        // Arm problems measure the motion against the least there is; the others have none.
        let lengths = (r.executed_sigma_length, r.least_sigma_length);
        if r.problem == "three-link-coarse" {
            let (Some(executed), Some(least)) = lengths else {
                panic!("{r:?}")
            };
            assert!(least > 0.0 && least <= executed + 1e-9, "{r:?}");
        } else {
            assert_eq!(lengths, (None, None), "{r:?}");
        }
        groups.entry((&r.problem, r.seed)).or_default().push(r);
    }
    let mut solved = BTreeSet::new();
    for ((problem, seed), runs) in &groups {
        let costs: Vec<f64> = runs.iter().filter_map(|r| r.cost).collect();
        let case = format!("{problem}, seed {seed}: {runs:?}");
        assert!(costs.is_empty() || costs.len() == 5, "{case}");
        let low = costs.iter().copied().fold(f64::INFINITY, f64::min);
        let high = costs.iter().copied().fold(0.0, f64::max);
        assert!(high - low <= 1e-9 * low.max(1.0), "{case}");
        solved.insert((*problem, !costs.is_empty()));
    }
    let names = ["three-link-coarse", "grid:20", "unitsquare", "partconn"];
    let each = names.iter().all(|name| solved.contains(&(*name, true)));
    let without = solved.contains(&("partconn", false));
    assert!(each && without, "{solved:?}");
    assert_eq!(disagreements(&all), Vec::<String>::new());

    // The check can fail: a cost off by a relative 1e-6, or a solved run turned into no path.
    let solved_partconn = |r: &Record| r.solved && r.problem == "partconn";
    let last = all.iter().rposition(solved_partconn).unwrap();
    let mut off = all.clone();
    off[last].cost = off[last].cost.map(|c| c * (1.0 + 1e-6));
    let found = disagreements(&off);
    let seed = all[last].seed;
    assert_eq!(found.len(), 1, "{found:?}");
    let costs = format!("partconn, seed {seed}: lra:inf costs");
    assert!(found[0].starts_with(&costs), "{found:?}");
    let mut lost = all.clone();
    lost[last] = failed(&all[last], all[last].job, "no_path");
    let found = disagreements(&lost);
    assert_eq!(found.len(), 1, "{found:?}");
    let none = format!("partconn, seed {seed}: lra:inf found no path");
    assert!(found[0].starts_with(&none), "{found:?}");
}

/// Among obstacles a record counts the configurations checked, and the summary shows them;
/// without obstacles there are none, and no such column.
#[test]
fn collision_checks_are_recorded_and_summarised_where_there_are_obstacles() {
    let (_dir, scenario) = coarse_scenario("narrow-passage", 0.2);
    let among = sweep(&scenario, "astar,lra:1", 1);
    let checks =
        |planner: &str| runs_of(&among, "narrow-passage-coarse", planner)[0].collision_checks;
    assert!(checks("astar") > 0 && checks("lra:1") > 0, "{among:?}");
    assert!(checks("lra:1") < checks("astar"), "{among:?}");
    let text = markdown(&among);
    assert!(text.contains("configurations checked: median |"), "{text}");
    assert!(text.contains(&format!("| {} |", checks("astar"))), "{text}");
    // Arm problems show the executed Σ-length and its ratio to the bound; covplan's planners
    // return one path, so it comes when they end.
    assert!(text.contains("executed Σ-length: median"), "{text}");
    let astar = &runs_of(&among, "narrow-passage-coarse", "astar")[0];
    assert_eq!(astar.time_first_solution, Some(astar.time_total));
    let line = &table(&among)["narrow-passage-coarse"][0];
    let ratio = astar.executed_sigma_length.unwrap() / astar.least_sigma_length.unwrap();
    assert!(ratio >= 1.0 - 1e-12, "{ratio}");
    assert!((line.to_bound.unwrap().median - ratio).abs() <= 1e-15 * ratio);

    let free = sweep(&[ProblemSpec::PartConn], "astar", 1);
    assert!(free.iter().all(|r| r.collision_checks == 0));
    assert!(!markdown(&free).contains("configurations checked"));
}

/// A scenario planned in joint space is its own problem (`NAME@joint`): the optimal planners
/// agree on its lattice cost, recorded as the cost, and its shortened motion is no longer and
/// no shorter than the least motion.
#[test]
fn joint_space_scenarios_are_recorded_as_their_own_problem() {
    let (_dir, mut problems) = coarse_scenario("narrow-passage", 0.2);
    if let Some(ProblemSpec::Scenario { problem, .. }) = problems.first_mut() {
        problem.planning.space = covplan::planner::Space::Joint;
        problem.planning.joint_steps = 32;
    }
    let records = sweep(&problems, "dijkstra,astar,lra:1,lra:inf", 1);
    assert!(disagreements(&records).is_empty(), "{records:?}");
    for record in &records {
        assert_eq!(record.problem, "narrow-passage-coarse@joint");
        assert!(record.solved && record.optimal, "{record:?}");
        let (cost, executed, least) = (
            record.cost.unwrap(),
            record.executed_sigma_length.unwrap(),
            record.least_sigma_length.unwrap(),
        );
        assert!(
            least - 1e-9 <= executed && executed <= cost + 1e-9,
            "{record:?}"
        );
        assert!(record.collision_checks > 0);
    }
}

/// Sweeps to shard: 2 problems × 3 seeds × 2 planners × 2 runs, 24 jobs, which 1 to 4 shards
/// split equally, and 23, which no shards do.
fn matrices() -> [Vec<Job>; 2] {
    let problems = [ProblemSpec::PartConn, ProblemSpec::Grid { side: 7 }];
    let full = jobs(&problems, &planners("astar,lra:2"), 3, 2);
    let mut short = full.clone();
    short.pop();
    [full, short]
}

/// For every `n` from 1 to 5, the `n` shards are disjoint, together hold every job exactly once
/// (the same jobs, in order), and differ in size by at most one; bad `K/N` are refused.
#[test]
fn shards_cover_the_sweep_exactly_once() {
    for all in matrices() {
        for n in 1..=5 {
            let mut seen = vec![0; all.len()];
            let mut sizes = Vec::new();
            for k in 1..=n {
                let part = shard(all.clone(), k, n).unwrap();
                assert!(part.windows(2).all(|w| w[0].index < w[1].index));
                for job in &part {
                    assert_eq!(job, &all[job.index]);
                    seen[job.index] += 1;
                }
                sizes.push(part.len());
            }
            assert!(seen.iter().all(|&count| count == 1), "n = {n}: {seen:?}");
            let (min, max) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
            assert!(max - min <= 1, "n = {n}: {sizes:?}");
        }
        for (k, n) in [(0, 3), (4, 3), (1, 0), (0, 0)] {
            let refused = shard(all.clone(), k, n).unwrap_err();
            assert!(refused.contains(&format!("{k}/{n}")), "{refused}");
        }
    }
    assert_eq!(parse_shard("2/4"), Ok((2, 4)));
    assert_eq!(parse_shard("4/4"), Ok((4, 4)));
    for bad in ["0/4", "5/4", "x", "2/", "/4", "1/0", "-1/4", "2/4/6"] {
        let refused = parse_shard(bad).unwrap_err();
        let named = refused.contains(&format!("`{bad}`"));
        let listed = named && refused.contains("K/N with 1 <= K <= N");
        assert!(listed, "{refused}");
    }
}

/// A sweep run as 3 shards, each written to JSON lines and read back, merges (in any order) into
/// the shards' records concatenated and sorted by job, each job of the sweep once; a shard merged
/// twice adds nothing, and two shards that ran one job index as different runs are refused.
#[test]
fn shards_merge_back_into_the_whole_sweep() {
    let problems = [ProblemSpec::PartConn, ProblemSpec::Grid { side: 12 }];
    let all = jobs(&problems, &planners("astar,lra:4"), 2, 1);
    let dir = Scratch::new("merge");
    let mut shards = Vec::new();
    for k in 1..=3 {
        let part = shard(all.clone(), k, 3).unwrap();
        let ran: Vec<Record> = part.iter().map(|job| job.run(None)).collect();
        let file = dir.0.join(format!("shard{k}.jsonl"));
        records::write_jsonl(&file, &ran).unwrap();
        shards.push(records::read_jsonl(&file).unwrap());
    }
    let mut expected: Vec<Record> = shards.concat();
    expected.sort_by_key(|r| r.job);
    assert_eq!(expected.len(), all.len());
    for (r, job) in expected.iter().zip(&all) {
        let run = (job.index, job.planner.name(), job.problem.name(), job.seed);
        assert_eq!((r.job, r.planner.clone(), r.problem.clone(), r.seed), run);
    }
    let [one, two, three] = [0, 1, 2].map(|k| shards[k].clone());
    assert_eq!(records::merge(shards.clone()).unwrap(), expected);
    let reversed = vec![three.clone(), two.clone(), one.clone()];
    assert_eq!(records::merge(reversed).unwrap(), expected);
    let twice = vec![one.clone(), two, one.clone(), three];
    assert_eq!(records::merge(twice).unwrap(), expected);

    let mut other = one[0].clone();
    other.planner = "dijkstra".into();
    let refused = records::merge(vec![one.clone(), vec![other]]).unwrap_err();
    let job = format!("job {} is recorded as two different runs", one[0].job);
    assert!(refused.contains(&job), "{refused}");
}

/// Checks that the next lines of a log are `patterns`, where a pattern ending in `*` stands for
/// every line that starts with the rest.
fn expect<'a>(lines: &mut impl Iterator<Item = &'a str>, patterns: &[String]) {
    for pattern in patterns {
        let line = lines.next().unwrap_or_else(|| panic!("no `{pattern}`"));
        let prefix = pattern.strip_suffix('*');
        let like = prefix.map_or(line == pattern, |p| line.starts_with(p));
        assert!(like, "expected `{pattern}`, found `{line}`");
    }
}

/// One problem's OMPL log has the preamble `ompl_benchmark_statistics.py` reads, in order, then
/// per planner its 13 typed properties and one line of 13 `; `-terminated fields per run, the
/// counts matching the records (another problem's records left out). A failed run's cost and
/// path length are empty fields, never "inf" or "0"; the other fields read back as the record.
#[test]
fn the_ompl_log_has_the_layout_ompl_reads() {
    let problems = [ProblemSpec::PartConn, ProblemSpec::Grid { side: 10 }];
    let mut all = sweep(&problems, "astar,lra:1,lra:inf", 3);
    let mut late = jobs(&problems[..1], &planners("astar"), 1, 2);
    let mut late = late.pop().unwrap();
    late.index = all.len();
    all.push(late.run(Some(Duration::from_nanos(1))));
    assert_eq!(all.last().unwrap().status, "time_limit");
    let log = records::ompl_log("partconn", &all, 2.5);
    let mut lines = log.lines();
    let preamble = [
        &format!("covplan version {}", env!("CARGO_PKG_VERSION")),
        "Experiment partconn",
        "Running on *",
        "Starting at *",
        "<<<|",
        "problem partconn",
        "|>>>",
        "<<<|",
        &all[0].machine,
        "|>>>",
        "0 is the random seed",
        "2.5 seconds per run",
        "0 MB per run",
        "4 runs per planner",
        "*",
        "1 enum types",
        &format!("status|{STATUSES}"),
        "3 planners",
    ];
    expect(&mut lines, &preamble.map(String::from));
    let preamble: Vec<&str> = log.lines().take(18).collect();
    assert!(!preamble[2]["Running on ".len()..].contains(' '), "{log}");
    let total = preamble[14].strip_suffix(" seconds spent to collect the data");
    let total: f64 = total.and_then(|t| t.parse().ok()).expect(preamble[14]);
    let runs = all.iter().filter(|r| r.problem == "partconn");
    let sum: f64 = runs.map(|r| r.time_total).sum();
    let close = (total - sum).abs() <= 1e-12 * sum;
    assert!(close && sum > 0.0, "{total} is not {sum}");
    let mut failures = 0;
    for planner in ["astar", "lra:1", "lra:inf"] {
        let mine = runs_of(&all, "partconn", planner);
        let name = format!("covplan_{}", planner.replace(':', "_"));
        let head = [
            name,
            "0 common properties".into(),
            "15 properties for each run".into(),
        ];
        expect(&mut lines, &head);
        for property in lines.by_ref().take(15) {
            let kind = property.rsplit(' ').next().unwrap();
            let typed = ["REAL", "INTEGER", "BOOLEAN", "ENUM"].contains(&kind);
            assert!(typed, "{property}");
        }
        expect(&mut lines, &[format!("{} runs", mine.len())]);
        for r in mine {
            let line = lines.next().unwrap();
            let fields: Vec<&str> = line.split("; ").collect();
            assert_eq!((fields.len(), fields[15]), (16, ""), "{line}");
            let time = fields[0].parse::<f64>().map(f64::to_bits);
            assert_eq!(time, Ok(r.time_total.to_bits()), "{line}");
            let status = STATUSES.split('|').position(|s| s == r.status).unwrap();
            let solved = if r.solved { "1" } else { "0" };
            assert_eq!((fields[1], fields[2]), (solved, &*status.to_string()));
            assert_eq!(fields[14], r.seed.to_string(), "{line}");
            assert_eq!(fields[12], r.reexpansions.to_string(), "{line}");
            assert!(!fields[13].is_empty(), "{line}: no memory figure");
            assert_eq!(fields[9], r.collision_checks.to_string(), "{line}");
            if r.solved {
                assert_eq!(fields[3].parse::<f64>().ok(), r.cost, "{line}");
                assert_eq!(fields[4].parse().ok(), r.path_edges, "{line}");
            } else {
                failures += 1;
                assert_eq!((fields[3], fields[4]), ("", ""), "{line}");
            }
        }
        expect(&mut lines, &[".".into()]);
    }
    assert!(failures >= 1);
    assert_eq!(lines.next(), None);
}

/// A spread, `q1 <= median <= q3`.
fn spread(q1: f64, median: f64, q3: f64) -> Spread {
    Spread { median, q1, q3 }
}

/// Quartiles interpolate between order statistics, as computed by hand.
#[test]
fn spreads_are_the_quartiles_computed_by_hand() {
    // Sorted 1, 3, 7, 10: positions 0.75, 1.5 and 2.25.
    let four = Spread::of(&[10.0, 1.0, 7.0, 3.0]);
    assert_eq!(four, Some(spread(2.5, 5.0, 7.75)));
    assert_eq!(Spread::of(&[4.5]), Some(spread(4.5, 4.5, 4.5)));
    assert_eq!(Spread::of(&[2.0, -1.0, 8.0]), Some(spread(0.5, 2.0, 5.0)));
    assert_eq!(Spread::of(&[]), None);
}

/// Records for the summary: six planners given out of order on a grid, two on `PartConn`.
fn summary_records() -> Vec<Record> {
    let grid = [ProblemSpec::Grid { side: 8 }];
    let mut all = sweep(&grid, "lra:inf,astar,lra:16,lra:4,dijkstra,lra:1", 3);
    all.extend(sweep(&[ProblemSpec::PartConn], "lra:inf,astar", 3));
    all
}

/// The table lists planners as planners (Dijkstra, A\*, LRA\* by lookahead, ∞ last), not by
/// name, with the counts and time spreads of their runs; the Markdown has a section per problem
/// and each planner's success count.
#[test]
fn the_summary_lists_planners_in_planner_order() {
    let all = summary_records();
    let tables = table(&all);
    assert_eq!(tables.keys().collect::<Vec<_>>(), ["grid:8", "partconn"]);
    let order: Vec<&str> = tables["grid:8"].iter().map(|l| &*l.planner).collect();
    let lazy = ["lra:1", "lra:4", "lra:16", "lra:inf"];
    assert_eq!(order, [&["dijkstra", "astar"][..], &lazy].concat());
    let text = markdown(&all);
    let sections: Vec<&str> = text.lines().filter(|l| l.starts_with("### ")).collect();
    assert_eq!(sections, ["### grid:8", "### partconn"]);
    for (problem, lines) in &tables {
        for line in lines {
            let mine = runs_of(&all, problem, &line.planner);
            let solved = mine.iter().filter(|r| r.solved).count();
            assert_eq!((line.runs, line.solved), (3, solved));
            let times: Vec<f64> = mine.iter().map(|r| r.time_total).collect();
            assert_eq!(Some(line.time), Spread::of(&times));
            let count = format!("| {} | {solved}/3 (", line.planner);
            assert!(text.contains(&count), "{text}");
        }
    }
    assert!(text.contains("| astar | 3/3 (100 %) |"), "{text}");
}

/// A planner name the crate does not know (a record from another tool) is listed after the
/// known planners, as `summary` documents ("unknown names last, by name").
#[test]
fn the_summary_lists_unknown_planners_last() {
    let mut all = sweep(&[ProblemSpec::PartConn], "lra:4,astar", 1);
    for name in ["rrt", "bit*"] {
        all.push(Record {
            planner: name.into(),
            lookahead: None,
            ..all[0].clone()
        });
    }
    let order: Vec<String> = table(&all)["partconn"]
        .iter()
        .map(|l| l.planner.clone())
        .collect();
    assert_eq!(order, ["astar", "lra:4", "bit*", "rrt"]);
}

/// The plots are SVG files, three box plots per problem, and the lookahead curve only where
/// LRA\* ran at two lookaheads or more (the anytime curve only where an anytime planner ran);
/// nothing else is written.
#[test]
fn the_summary_draws_the_plots() {
    let dir = Scratch::new("plots");
    let written = plots(&summary_records(), &dir.0).unwrap();
    let names = written
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy());
    let names: BTreeSet<String> = names.map(String::from).collect();
    let expected = [
        "grid-8-evaluations",
        "grid-8-expansions",
        "grid-8-lookahead",
        "grid-8-time",
    ];
    let partconn = [
        "partconn-evaluations",
        "partconn-expansions",
        "partconn-time",
    ];
    let expected = [&expected[..], &partconn].concat();
    let expected: BTreeSet<String> = expected.iter().map(|e| format!("{e}.svg")).collect();
    assert_eq!(names, expected);
    assert_eq!(std::fs::read_dir(&dir.0).unwrap().count(), expected.len());
    for file in &written {
        let svg = std::fs::read_to_string(file).unwrap();
        let whole = svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>");
        assert!(whole, "{}", file.display());
    }
}

/// Planner names parse and print back; bad ones are refused with the allowed forms.
#[test]
fn planner_names_parse_and_print_back() {
    let inf = INFINITE_LOOKAHEAD;
    for (name, spec, lookahead) in [
        ("dijkstra", Algorithm::Dijkstra, None),
        ("astar", Algorithm::AStar, None),
        ("lra:1", Algorithm::Lra(1), Some(1)),
        ("lra:16", Algorithm::Lra(16), Some(16)),
        ("lra:inf", Algorithm::Lra(inf), Some(u32::MAX)),
    ] {
        assert_eq!(Algorithm::parse(name), Ok(spec));
        assert_eq!((spec.name().as_str(), spec.lookahead()), (name, lookahead));
    }
    for bad in ["lra:0", "lra:", "bfs", "lra:-1", "Astar"] {
        let refused = Algorithm::parse(bad).unwrap_err();
        let named = format!("`{bad}`");
        for form in [&*named, "dijkstra", "astar", "lra:N (N >= 1)", "lra:inf"] {
            assert!(refused.contains(form), "{refused}");
        }
    }
    let two = vec![Algorithm::AStar, Algorithm::Lra(4)];
    assert_eq!(Algorithm::parse_list("astar, lra:4"), Ok(two));
    assert!(Algorithm::parse_list("astar,,lra:4").is_err());
}

/// Family names parse and print back, bad ones are refused with the allowed forms, and `jobs`
/// lists problems × seeds × planners × runs, problems outermost, indexed in order.
#[test]
fn families_parse_and_the_sweep_lists_every_combination() {
    for (name, spec) in [
        ("grid:20", ProblemSpec::Grid { side: 20 }),
        ("grid:2", ProblemSpec::Grid { side: 2 }),
        ("unitsquare", ProblemSpec::UnitSquare),
        ("partconn", ProblemSpec::PartConn),
    ] {
        assert_eq!(ProblemSpec::family(name), Ok(spec.clone()));
        assert_eq!(spec.name(), name);
    }
    for bad in ["grid:1", "grid:x", "foo", "grid:4001", "grid:", "PartConn"] {
        let refused = ProblemSpec::family(bad).unwrap_err();
        let listed = refused.contains("grid:SIDE (2 to 4000), unitsquare, partconn");
        assert!(refused.contains(&format!("`{bad}`")) && listed, "{refused}");
    }

    let problems = [ProblemSpec::PartConn, ProblemSpec::Grid { side: 5 }];
    let list = planners("astar,lra:4,dijkstra");
    let all = jobs(&problems, &list, 3, 2);
    let mut expected = Vec::new();
    for problem in &problems {
        for seed in 0..3 {
            for &planner in &list {
                for run in 0..2 {
                    let index = expected.len();
                    let problem = problem.clone();
                    expected.push(Job {
                        index,
                        problem,
                        planner,
                        weight: 1.0,
                        seed,
                        run,
                    });
                }
            }
        }
    }
    assert_eq!((all.len(), all), (2 * 3 * 3 * 2, expected));
    assert!(jobs(&problems, &list, 0, 2).is_empty());
}

/// A run that hits its time limit is a record with status `time_limit`, not a failure: on a
/// 300 × 300 grid with a 1 ns limit every planner stops within its first clock period (256
/// expansions), finds no cost, and reports no error; a zero limit (which the search refuses) is
/// an `error` record with the message.
#[test]
fn a_run_out_of_time_is_a_record_not_a_failure() {
    let big = ProblemSpec::Grid { side: 300 };
    for job in jobs(std::slice::from_ref(&big), &planners(ALL), 1, 1) {
        let r = job.run(Some(Duration::from_nanos(1)));
        let outcome = (r.status.as_str(), r.solved, r.cost);
        assert_eq!(outcome, ("time_limit", false, None), "{r:?}");
        assert_eq!((r.path_edges, &r.error), (None, &None), "{r:?}");
        assert!(r.expansions <= 256, "{r:?}");
        check_times(&r);
    }
    let zero = jobs(&[big], &planners("astar"), 1, 1)[0].run(Some(Duration::ZERO));
    let outcome = (zero.status.as_str(), zero.solved, zero.cost);
    assert_eq!(outcome, ("error", false, None), "{zero:?}");
    let message = zero.error.as_deref().unwrap_or_default();
    assert!(message.contains("time_limit"), "{zero:?}");
    check_times(&zero);
}

/// The `movingai` family: every scenario of the embedded arena map once per planner, whatever
/// the number of seeds, each solved to the `.scen` file's length; a map read from a path; a
/// wrong length, a scenario off the map and a missing file reported.
#[test]
fn the_movingai_family_runs_every_scenario_and_checks_its_length() {
    let arena = ProblemSpec::family("movingai").unwrap();
    assert_eq!(arena.name(), "movingai");
    assert_eq!(
        jobs(std::slice::from_ref(&arena), &planners("astar"), 3, 2).len(),
        160 * 2
    );
    let records = sweep(&[arena], "astar,dijkstra", 3);
    assert_eq!(records.len(), 160 * 2);
    for record in &records {
        assert_eq!(record.status, "solved", "{record:?}");
    }
    assert!(disagreements(&records).is_empty());

    let dir = Scratch::new("movingai");
    let map = "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n";
    std::fs::write(dir.0.join("tiny.map"), map).unwrap();
    // Around the wall in five straight steps: a diagonal step past its end would cut a corner.
    let scen = "version 1\n0\ttiny.map\t4\t3\t0\t1\t3\t1\t5\n\
                0\ttiny.map\t4\t3\t0\t0\t3\t0\t2.5\n";
    std::fs::write(dir.0.join("tiny.map.scen"), scen).unwrap();
    for path in ["tiny.map", "tiny.map.scen"] {
        let text = format!("movingai:{}", dir.0.join(path).display());
        let tiny = ProblemSpec::family(&text).unwrap();
        assert_eq!(tiny.name(), text);
        let records = sweep(&[tiny], "astar", 1);
        assert_eq!(records.len(), 2);
        assert_eq!(records[0].status, "solved", "{:?}", records[0]);
        // The second scenario's length is wrong: 3 straight steps, not 2.5.
        assert_eq!(records[1].status, "error");
        let error = records[1].error.as_deref().unwrap();
        assert!(
            error.contains("length 3") && error.contains("2.5"),
            "{error}"
        );
    }

    std::fs::write(
        dir.0.join("off.map.scen"),
        "version 1\n0\toff.map\t4\t3\t0\t0\t9\t0\t9\n",
    )
    .unwrap();
    std::fs::write(dir.0.join("off.map"), map).unwrap();
    let off = ProblemSpec::family(&format!("movingai:{}", dir.0.join("off.map").display()));
    let message = off.unwrap_err();
    assert!(
        message.contains("scenario 1") && message.contains("off.map"),
        "{message}"
    );
    let missing = ProblemSpec::family("movingai:no/such.map").unwrap_err();
    assert!(missing.contains("no/such.map"), "{missing}");
}

/// Weighted A\* and ARA\* by name: each record carries the planner's bound and its anytime
/// curve, both survive CSV and JSON lines, bounded planners stay within their bound of
/// Dijkstra's cost, and only the proven-optimal runs are cross-checked.
#[test]
fn bounded_planners_record_their_bounds_and_curves() {
    use covplan::planner::Planner;
    let list =
        Planner::parse_list("dijkstra,astar:2.5,ara,ara:1.5,focal:1.5,bidijkstra,nba,lpa").unwrap();
    let names: Vec<String> = list.iter().map(Planner::name).collect();
    assert_eq!(
        names,
        [
            "dijkstra",
            "astar:2.5",
            "ara:3",
            "ara:1.5",
            "focal:1.5",
            "bidijkstra",
            "nba",
            "lpa"
        ]
    );
    let problems = [ProblemSpec::Grid { side: 60 }, ProblemSpec::PartConn];
    let all: Vec<Record> = jobs(&problems, &list, 2, 1)
        .iter()
        .map(|job| job.run(None))
        .collect();
    assert!(disagreements(&all).is_empty(), "{:?}", disagreements(&all));
    for problem in ["grid:60", "partconn"] {
        for seed in 0..2 {
            let of = |planner: &str| {
                all.iter()
                    .find(|r| r.problem == problem && r.seed == seed && r.planner == planner)
                    .unwrap_or_else(|| panic!("no {planner} run of {problem} seed {seed}"))
            };
            let optimum = of("dijkstra").cost.unwrap();
            assert_eq!(of("dijkstra").bound, Some(1.0));
            let weighted = of("astar:2.5");
            assert_eq!(weighted.bound, Some(2.5));
            assert!(!weighted.optimal, "not proven optimal, whatever its cost");
            assert!(weighted.cost.unwrap() <= 2.5 * optimum + 1e-9);
            for name in ["bidijkstra", "nba", "lpa"] {
                let both_ways = of(name);
                if problem == "partconn" {
                    // Its roadmap lists no predecessors: refused by name, with what to do.
                    assert_eq!(both_ways.status, "error");
                    let message = both_ways.error.as_deref().unwrap_or_default();
                    assert!(message.contains("predecessors"), "{message}");
                } else {
                    let cost = both_ways.cost.unwrap();
                    assert!((cost - optimum).abs() <= 1e-9 * optimum, "{name}");
                    assert_eq!((both_ways.bound, both_ways.optimal), (Some(1.0), true));
                }
            }
            let focal = of("focal:1.5");
            assert_eq!((focal.bound, focal.optimal), (Some(1.5), false));
            assert!(focal.cost.unwrap() <= 1.5 * optimum + 1e-9);
            for name in ["ara:3", "ara:1.5"] {
                let ara = of(name);
                assert!((ara.cost.unwrap() - optimum).abs() <= 1e-9 * (1.0 + optimum));
                assert_eq!((ara.bound, ara.optimal), (Some(1.0), true));
                let curve = &ara.anytime;
                assert!(!curve.is_empty());
                let last = curve.last().unwrap();
                assert!((last.cost - ara.cost.unwrap()).abs() < 1e-12);
                for pair in curve.windows(2) {
                    assert!(pair[1].seconds >= pair[0].seconds && pair[1].cost <= pair[0].cost);
                }
                for point in curve {
                    assert!(point.cost <= point.bound * optimum * (1.0 + 1e-12));
                }
                let first = ara.time_first_solution.unwrap();
                assert!((first - curve[0].seconds).abs() < 1e-12 && first <= ara.time_total);
            }
        }
    }
    let scratch = Scratch::new("bounded");
    let written = plots(&all, &scratch.0).unwrap();
    assert!(
        written.iter().any(|f| f.ends_with("grid-60-anytime.svg")),
        "{written:?}"
    );
    let file = scratch.0.join("records.csv");
    records::write_csv(&file, &all).unwrap();
    assert_eq!(records::read_csv(&file).unwrap(), all);
    let file = scratch.0.join("records.jsonl");
    records::write_jsonl(&file, &all).unwrap();
    assert_eq!(records::read_jsonl(&file).unwrap(), all);
    // A bad weight is refused with the form.
    for bad in [
        "astar:0.5",
        "astar:x",
        "ara:0.9",
        "ara:1.001",
        "ara:",
        "focal:0",
        "focal:",
    ] {
        let refused = Planner::parse(bad).unwrap_err();
        assert!(refused.contains(&format!("`{bad}`")), "{refused}");
    }
}

/// The files of `dir` as an [`records::Appender`] leaves them after `records`.
fn appended(dir: &std::path::Path, records: &[Record]) -> [Vec<u8>; 2] {
    let mut appender = records::Appender::create(dir).unwrap();
    for record in records {
        appender.append(record).unwrap();
    }
    [records::JSONL, records::CSV].map(|name| std::fs::read(dir.join(name)).unwrap())
}

/// A line cut short by a kill, anywhere in it (inside a quoted CSV field with a line break
/// too), is left out on reading and cut off before the next append; a bad line that ends in a
/// newline is an error, never skipped.
#[test]
fn a_torn_last_line_is_dropped_on_reading_and_cut_before_appending() {
    let all = varied_records();
    // The record whose error message holds a line break, quotes and a comma comes next.
    let odd = all.iter().position(|r| r.error.is_some()).unwrap();
    let (done, rest) = all.split_at(odd);
    let (before, after) = (Scratch::new("torn-before"), Scratch::new("torn-after"));
    let whole = appended(&before.0, done);
    let longer = appended(&after.0, &all[..=odd]);
    for fraction in [0.05, 0.3, 0.5, 0.7, 0.95] {
        let dir = Scratch::new("torn");
        for (name, (short, long)) in [records::JSONL, records::CSV]
            .iter()
            .zip(whole.iter().zip(&longer))
        {
            let cut = short.len() + ((long.len() - short.len()) as f64 * fraction) as usize;
            std::fs::write(dir.0.join(name), &long[..cut]).unwrap();
        }
        let jsonl = dir.0.join(records::JSONL);
        assert!(records::has_torn_line(&jsonl).unwrap(), "{fraction}");
        check_same(
            "torn JSON lines",
            &records::read_jsonl(&jsonl).unwrap(),
            done,
        );
        check_same(
            "torn CSV",
            &records::read_csv(&dir.0.join(records::CSV)).unwrap(),
            done,
        );
        let mut appender = records::Appender::open(&dir.0).unwrap();
        for record in rest {
            appender.append(record).unwrap();
        }
        assert!(!records::has_torn_line(&jsonl).unwrap());
        check_same(
            "appended JSON lines",
            &records::read_jsonl(&jsonl).unwrap(),
            &all,
        );
        check_same(
            "appended CSV",
            &records::read_csv(&dir.0.join(records::CSV)).unwrap(),
            &all,
        );
    }
    let dir = Scratch::new("torn-middle");
    let file = dir.0.join(records::JSONL);
    let mut text = b"{\"job\": 1, \"broken\n".to_vec();
    text.extend_from_slice(&whole[0]);
    std::fs::write(&file, text).unwrap();
    let refused = records::read_jsonl(&file).unwrap_err();
    assert!(refused.contains("line 1"), "{refused}");
}

/// The sweep example's arguments for the kill, signal and resume tests (about 50 runs, under a
/// second), `--out` or `--resume` to follow.
const KILLED_SWEEP: [&str; 8] = [
    "--families",
    "grid:50,partconn,unitsquare",
    "--seeds",
    "4",
    "--planners",
    "dijkstra,astar,lra:1,lra:inf",
    "--threads",
    "2",
];

/// Starts the sweep example with `args`, its output discarded (stderr piped if `stderr`).
fn start_sweep(args: &[&str], stderr: bool) -> std::process::Child {
    use std::process::{Command, Stdio};
    Command::new(common::examples::sweep_command())
        .args(args)
        .stdout(Stdio::null())
        .stderr(if stderr {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .spawn()
        .expect("the sweep example runs")
}

/// Runs the sweep example with `args` to its end: its exit code and its stderr.
fn run_sweep(args: &[&str]) -> (Option<i32>, String) {
    let out = start_sweep(args, true).wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// `args` then `flag` and `dir`.
fn with_folder<'a>(args: &[&'a str], flag: &'a str, dir: &'a Scratch) -> Vec<&'a str> {
    let mut all = args.to_vec();
    all.extend([flag, dir.0.to_str().unwrap()]);
    all
}

/// What a run found, without its times: the fields that must be the same in any two runs of one
/// job (costs to the bit, and the counters).
fn outcome(r: &Record) -> impl PartialEq + std::fmt::Debug {
    let cost = r.cost.map(f64::to_bits);
    let counters = (r.expansions, r.edge_evaluations, r.path_edges);
    (r.key(), r.status.clone(), cost, counters)
}

/// The records of `dir`'s JSON lines, by job (no job twice).
fn by_job(dir: &Scratch) -> BTreeMap<usize, Record> {
    common::records::by_job(&dir.0)
}

/// The sweep killed (SIGKILL) at 20 pseudo-random instants of its run (the first at its
/// start, the others a few milliseconds after it has recorded a growing share of its runs):
/// every record it left on disk, in both files, is one of the finished runs of an uninterrupted
/// sweep, whole; and `--resume` then completes the set, each job once, with the uninterrupted
/// sweep's outcomes.
#[test]
fn a_sweep_killed_at_any_instant_keeps_every_run_it_finished_and_resumes() {
    let whole = Scratch::new("killed-whole");
    let (code, stderr) = run_sweep(&with_folder(&KILLED_SWEEP, "--out", &whole));
    assert_eq!(code, Some(0), "{stderr}");
    let expected = by_job(&whole);
    let mut partial = 0;
    for i in 0..20 {
        let dir = Scratch::new(&format!("killed-{i}"));
        let mut child = start_sweep(&with_folder(&KILLED_SWEEP, "--out", &dir), false);
        if i > 0 {
            common::records::wait_for(&dir.0, i * (expected.len() - 1) / 20);
            let jitter = mix(i as u64) % 5_000;
            std::thread::sleep(Duration::from_micros(jitter));
        }
        let _ = child.kill();
        child.wait().unwrap();
        let jsonl = dir.0.join(records::JSONL);
        if !jsonl.exists() {
            continue; // killed before it created its folder
        }
        let kept = records::read_jsonl(&jsonl).unwrap();
        let rows = records::read_csv(&dir.0.join(records::CSV)).unwrap();
        // JSON lines are written first: a kill between the two writes leaves CSV one behind.
        assert!(
            rows.len() == kept.len() || rows.len() + 1 == kept.len(),
            "kill {i}"
        );
        for record in kept.iter().chain(&rows) {
            assert_eq!(outcome(record), outcome(&expected[&record.job]), "kill {i}");
        }
        let jobs: BTreeSet<usize> = kept.iter().map(|r| r.job).collect();
        assert_eq!(jobs.len(), kept.len(), "kill {i}: a job recorded twice");
        if !kept.is_empty() && kept.len() < expected.len() {
            partial += 1;
        }
        let (code, stderr) = run_sweep(&with_folder(&KILLED_SWEEP, "--resume", &dir));
        assert_eq!(code, Some(0), "resuming after kill {i}: {stderr}");
        let resumed = format!(": {} resumed", kept.len());
        assert!(
            kept.is_empty() || stderr.contains(&resumed),
            "kill {i}: {stderr}"
        );
        let completed = by_job(&dir);
        assert_eq!(completed.len(), expected.len(), "kill {i}");
        for (job, record) in &completed {
            assert_eq!(outcome(record), outcome(&expected[job]), "kill {i}");
        }
        let rows = records::read_csv(&dir.0.join(records::CSV)).unwrap();
        assert_eq!(rows.len(), expected.len(), "kill {i}: CSV");
    }
    assert!(
        partial >= 10,
        "only {partial} of 20 kills came in the middle of the sweep"
    );
}

/// SIGTERM in the middle of a sweep: no run starts after it, the finished runs' records and the
/// summary are written, the exit code is 143; `--resume` finishes the set.
#[test]
fn a_terminated_sweep_writes_what_it_finished_and_exits_with_143() {
    let whole = Scratch::new("term-whole");
    let (code, _) = run_sweep(&with_folder(&KILLED_SWEEP, "--out", &whole));
    assert_eq!(code, Some(0));
    let expected = by_job(&whole);
    let dir = Scratch::new("term");
    // On one thread the sweep takes a second or two after its first record.
    let mut one_thread = KILLED_SWEEP.to_vec();
    one_thread[7] = "1";
    let child = start_sweep(&with_folder(&one_thread, "--out", &dir), true);
    common::records::wait_for(&dir.0, 1);
    signal(child.id(), "TERM");
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    assert!(stderr.contains("interrupted by SIGTERM"), "{stderr}");
    let kept = by_job(&dir);
    assert!(
        kept.len() < expected.len(),
        "the sweep ended before the signal"
    );
    for (job, record) in &kept {
        assert_eq!(outcome(record), outcome(&expected[job]));
    }
    let summary = std::fs::read_to_string(dir.0.join("summary.md")).unwrap();
    let count = format!("## Sweep: {} runs", kept.len());
    assert!(summary.contains(&count), "{summary}");
    // A merge that requires complete shards refuses this one, naming how much it holds.
    let merged = Scratch::new("term-merged");
    let folder = dir.0.to_str().unwrap();
    let merge = ["--merge", folder, "--require-complete"];
    let (code, stderr) = run_sweep(&with_folder(&merge, "--out", &merged));
    assert_eq!(code, Some(2), "{stderr}");
    let holds = format!("holds {} of its {} runs", kept.len(), expected.len());
    assert!(stderr.contains(&holds), "{stderr}");
    let (code, stderr) = run_sweep(&with_folder(&KILLED_SWEEP, "--resume", &dir));
    assert_eq!(code, Some(0), "{stderr}");
    let completed = by_job(&dir);
    assert_eq!(completed.len(), expected.len());
    for (job, record) in &completed {
        assert_eq!(outcome(record), outcome(&expected[job]));
    }
    let (code, stderr) = run_sweep(&with_folder(&merge, "--out", &merged));
    assert_eq!(code, Some(0), "the resumed shard is complete: {stderr}");
}

/// Sends `SIG{name}` to the process `pid`.
fn signal(pid: u32, name: &str) {
    let sent = std::process::Command::new("kill")
        .args([format!("-{name}"), pid.to_string()])
        .status()
        .unwrap();
    assert!(sent.success(), "kill -{name} {pid}");
}

/// Runs of a few seconds each (a 1500 × 1500 grid), two in flight: after SIGINT the sweep waits
/// `--grace` for them, then abandons them (exit 130, the finished runs recorded, the abandoned
/// ones not, the summary written); a second signal exits at once, with 128 + its number, long
/// before the grace is over.
#[test]
fn runs_in_flight_are_abandoned_after_the_grace_or_a_second_signal() {
    use std::time::Instant;
    let long = [
        "--families",
        "partconn,grid:1500",
        "--planners",
        "dijkstra",
        "--seeds",
        "2",
        "--threads",
        "2",
    ];
    let dir = Scratch::new("grace");
    let mut args = with_folder(&long, "--out", &dir);
    args.extend(["--grace", "0.2"]);
    let child = start_sweep(&args, true);
    // PartConn's two runs finish at once; the grid's take seconds.
    common::records::wait_for(&dir.0, 2);
    signal(child.id(), "INT");
    let signalled = Instant::now();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    let kept = by_job(&dir);
    let grid = kept.values().filter(|r| r.problem == "grid:1500").count();
    assert!(
        grid < 2,
        "both grid runs finished: the test's runs are too short"
    );
    assert!(
        stderr.contains(&format!("({} abandoned", 2 - grid)),
        "{stderr}"
    );
    assert!(signalled.elapsed() < Duration::from_secs(20), "{stderr}");
    assert!(dir.0.join("summary.md").exists());

    let dir = Scratch::new("second-signal");
    let mut args = with_folder(&long, "--out", &dir);
    args.extend(["--grace", "60"]);
    let child = start_sweep(&args, true);
    common::records::wait_for(&dir.0, 2);
    signal(child.id(), "INT");
    std::thread::sleep(Duration::from_millis(100));
    signal(child.id(), "TERM");
    let signalled = Instant::now();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    assert!(
        signalled.elapsed() < Duration::from_secs(2),
        "the second signal waited {:?}",
        signalled.elapsed()
    );
    assert!(
        !dir.0.join("summary.md").exists(),
        "it did not exit at once"
    );
    assert!(by_job(&dir).len() >= 2, "the finished runs are kept");
}

/// `--resume` refuses a folder made another way, naming the field, and leaves its records as
/// they were: another time limit, other seeds, another covplan version or machine kind (as
/// the manifest says), or records without a manifest; `--force` resumes anyway, and runs only
/// what the folder lacks.
#[test]
fn resuming_with_other_settings_is_refused_and_names_the_field() {
    let small = [
        "--families",
        "partconn,unitsquare",
        "--planners",
        "astar,lra:1",
        "--seeds",
        "2",
    ];
    let dir = Scratch::new("refused");
    let (code, stderr) = run_sweep(&with_folder(&small, "--out", &dir));
    assert_eq!(code, Some(0), "{stderr}");
    let before = std::fs::read(dir.0.join(records::JSONL)).unwrap();
    let manifest_file = dir.0.join(covplan::sweep::resume::MANIFEST);
    let manifest = std::fs::read_to_string(&manifest_file).unwrap();
    let refused = |extra: &[&str], field: &str| {
        let mut args = with_folder(&small, "--resume", &dir);
        args.extend(extra);
        let (code, stderr) = run_sweep(&args);
        assert_eq!(code, Some(2), "{field}: {stderr}");
        assert!(stderr.contains(&format!("{field}: `")), "{field}: {stderr}");
        assert!(stderr.contains("--force"), "{stderr}");
        let after = std::fs::read(dir.0.join(records::JSONL)).unwrap();
        assert_eq!(after, before, "{field}: the records changed");
    };
    refused(&["--time-limit", "5"], "time limit");
    let mut more_seeds = small.to_vec();
    more_seeds[5] = "3";
    let mut args = with_folder(&more_seeds, "--resume", &dir);
    let (code, stderr) = run_sweep(&args);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("seeds: `2` in the folder, `3` in this command"),
        "{stderr}"
    );
    for (field, from, to) in [
        ("version", "\"version\": \"", "\"version\": \"0.0.0-other"),
        (
            "machine kind",
            "\"machine_kind\": \"",
            "\"machine_kind\": \"Z80; ",
        ),
    ] {
        assert!(manifest.contains(from), "{manifest}");
        std::fs::write(&manifest_file, manifest.replacen(from, to, 1)).unwrap();
        refused(&[], field);
    }
    std::fs::remove_file(&manifest_file).unwrap();
    refused(&[], "sweep.json");

    // Forced, with a third seed: the folder's 8 runs are kept, renumbered as this sweep
    // numbers them (a third seed moves UnitSquare's jobs), and the 4 new ones run.
    args.push("--force");
    let (code, stderr) = run_sweep(&args);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stderr.contains(": 8 resumed"), "{stderr}");
    let all = by_job(&dir);
    let sweep = jobs(
        &[ProblemSpec::PartConn, ProblemSpec::UnitSquare],
        &planners("astar,lra:1"),
        3,
        1,
    );
    assert_eq!(all.len(), sweep.len());
    for job in &sweep {
        assert_eq!(all[&job.index].key(), job.key(None), "job {}", job.index);
    }
    let mut plain = small.to_vec();
    plain[5] = "3";
    let (code, stderr) = run_sweep(&with_folder(&plain, "--resume", &dir));
    assert_eq!(
        code,
        Some(0),
        "the forced manifest is the folder's now: {stderr}"
    );
    assert!(stderr.contains(": 12 resumed"), "{stderr}");
}

/// Shards that overlap (a run recorded in two of them, as when a task is resubmitted into
/// another folder) merge into each run once; the same run with another outcome is refused,
/// naming it, unless a time limit made its outcome depend on the machine's speed.
#[test]
fn a_merge_of_overlapping_shards_deduplicates_and_refuses_conflicts() {
    let problems = [ProblemSpec::PartConn, ProblemSpec::Grid { side: 12 }];
    let all = jobs(&problems, &planners("astar,lra:4"), 3, 1);
    let ran: Vec<Record> = all.iter().map(|job| job.run(None)).collect();
    let (first, second) = (ran[..8].to_vec(), ran[4..].to_vec());
    assert_eq!(
        records::merge(vec![first.clone(), second.clone()]).unwrap(),
        ran
    );
    assert_eq!(records::merge(vec![second, first.clone()]).unwrap(), ran);

    let mut other = first[5].clone();
    other.expansions += 1;
    let refused = records::merge(vec![first.clone(), vec![other.clone()]]).unwrap_err();
    let run = other.key().to_string();
    assert!(refused.contains(&run), "{refused}");
    assert!(
        refused.contains("different outcomes (expansions"),
        "{refused}"
    );

    // Under a time limit, a run's outcome depends on the machine: the first record is kept.
    let timed = |mut r: Record| {
        r.time_limit = Some(1.0);
        r
    };
    let first: Vec<Record> = first.into_iter().map(timed).collect();
    let merged = records::merge(vec![first.clone(), vec![timed(other)]]).unwrap();
    assert_eq!(merged, first);
}
