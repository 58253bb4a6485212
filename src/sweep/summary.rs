//! What a sweep's records say: per-problem tables, the optimality cross-check, and plots.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use super::Record;
use crate::planner::{Algorithm, Planner};
use crate::render::{Curves, RenderError, Series, box_plot, line_chart, step_chart};
use crate::search::INFINITE_LOOKAHEAD;

/// Median and interquartile range of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// The median.
    pub median: f64,
    /// The first quartile.
    pub q1: f64,
    /// The third quartile.
    pub q3: f64,
}

impl Spread {
    /// Of `values` (linear interpolation between order statistics); `None` when empty.
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let at = |q: f64| {
            let position = q * (sorted.len() - 1) as f64;
            let (low, high) = (position.floor() as usize, position.ceil() as usize);
            sorted[low] + (sorted[high] - sorted[low]) * (position - low as f64)
        };
        Some(Self {
            median: at(0.5),
            q1: at(0.25),
            q3: at(0.75),
        })
    }
}

/// One planner's line of a problem's table.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// The planner's name.
    pub planner: String,
    /// Its runs.
    pub runs: usize,
    /// How many found a path.
    pub solved: usize,
    /// Time per run, seconds (all runs).
    pub time: Spread,
    /// Edge evaluations per run (all runs).
    pub evaluations: Spread,
    /// Expansions per run (all runs).
    pub expansions: Spread,
    /// Configurations checked for collision per run (all runs).
    pub collision_checks: Spread,
    /// Time to the first path, seconds (solved runs; `None` if none was solved).
    pub first_solution: Option<Spread>,
    /// The executed Σ-length of the path (arm problems, solved runs).
    pub sigma_length: Option<Spread>,
    /// The executed Σ-length over the least of any joint motion (arm problems, solved runs):
    /// 1 is the best motion there is.
    pub to_bound: Option<Spread>,
}

/// Per problem, per planner (in planner order): the summary lines.
pub fn table(records: &[Record]) -> BTreeMap<String, Vec<Line>> {
    let mut groups: BTreeMap<(String, PlannerKey), Vec<&Record>> = BTreeMap::new();
    for record in records {
        groups
            .entry((record.problem.clone(), PlannerKey::of(&record.planner)))
            .or_default()
            .push(record);
    }
    let mut tables: BTreeMap<String, Vec<Line>> = BTreeMap::new();
    for ((problem, key), runs) in groups {
        let column = |f: fn(&Record) -> f64| runs.iter().map(|r| f(r)).collect::<Vec<_>>();
        let solved = |f: fn(&Record) -> Option<f64>| {
            runs.iter()
                .filter(|r| r.solved)
                .filter_map(|r| f(r))
                .collect::<Vec<_>>()
        };
        let spread = |f| {
            Spread::of(&column(f)).unwrap_or(Spread {
                median: f64::NAN,
                q1: f64::NAN,
                q3: f64::NAN,
            })
        };
        tables.entry(problem).or_default().push(Line {
            planner: key.name,
            runs: runs.len(),
            solved: runs.iter().filter(|r| r.solved).count(),
            time: spread(|r| r.time_total),
            evaluations: spread(|r| r.edge_evaluations as f64),
            expansions: spread(|r| r.expansions as f64),
            collision_checks: spread(|r| r.collision_checks as f64),
            first_solution: Spread::of(&solved(|r| r.time_first_solution)),
            sigma_length: Spread::of(&solved(|r| r.executed_sigma_length)),
            to_bound: Spread::of(&solved(|r| {
                Some(r.executed_sigma_length? / r.least_sigma_length?)
            })),
        });
    }
    tables
}

/// A planner name ordered as planners are (Dijkstra, A\* by weight, LRA\* by lookahead, ARA\*);
/// unknown names last, by name.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct PlannerKey {
    unknown: bool,
    /// The algorithm and the bits of its weight (which order as the weights do: they are
    /// positive).
    spec: Option<(Algorithm, u64)>,
    name: String,
}

impl PlannerKey {
    fn of(name: &str) -> Self {
        let spec = Planner::parse(name)
            .ok()
            .map(|planner| (planner.algorithm, planner.weight.to_bits()));
        Self {
            unknown: spec.is_none(),
            spec,
            name: name.to_owned(),
        }
    }
}

/// The tables as Markdown: a section per problem.
pub fn markdown(records: &[Record]) -> String {
    let mut out = String::new();
    for (problem, lines) in table(records) {
        // Configurations checked only where there are obstacles to check them against; the
        // path's Σ-length only on arm problems.
        let checks = lines.iter().any(|line| line.collision_checks.median > 0.0);
        let lengths = lines.iter().any(|line| line.sigma_length.is_some());
        let _ = writeln!(out, "### {problem}\n");
        let _ = write!(
            out,
            "| planner | solved | time (ms): median [Q1, Q3] | first path (ms): median | edge evaluations: median [Q1, Q3] | expansions: median |"
        );
        let mut rule = String::from("|---|---:|---:|---:|---:|---:|");
        if checks {
            out.push_str(" configurations checked: median |");
            rule.push_str("---:|");
        }
        if lengths {
            out.push_str(" executed Σ-length: median [Q1, Q3] | / bound: median |");
            rule.push_str("---:|---:|");
        }
        let _ = writeln!(out, "\n{rule}");
        let ms = |x: f64| x * 1e3;
        let missing = "–".to_owned();
        for line in lines {
            let _ = write!(
                out,
                "| {} | {}/{} ({:.0} %) | {:.2} [{:.2}, {:.2}] | {} | {:.0} [{:.0}, {:.0}] | {:.0} |",
                line.planner,
                line.solved,
                line.runs,
                100.0 * line.solved as f64 / line.runs.max(1) as f64,
                ms(line.time.median),
                ms(line.time.q1),
                ms(line.time.q3),
                line.first_solution
                    .map_or_else(|| missing.clone(), |s| format!("{:.2}", ms(s.median))),
                line.evaluations.median,
                line.evaluations.q1,
                line.evaluations.q3,
                line.expansions.median,
            );
            if checks {
                let _ = write!(out, " {:.0} |", line.collision_checks.median);
            }
            if lengths {
                let _ = write!(
                    out,
                    " {} | {} |",
                    line.sigma_length.map_or_else(
                        || missing.clone(),
                        |s| format!("{:.4} [{:.4}, {:.4}]", s.median, s.q1, s.q3)
                    ),
                    line.to_bound
                        .map_or_else(|| missing.clone(), |s| format!("{:.3}", s.median)),
                );
            }
            let _ = writeln!(out);
        }
        let _ = writeln!(out);
    }
    out
}

/// Every `(problem, seed)` on which planners disagree: solved at different costs (beyond a
/// relative 1e-9), or solved by some and found to have no path by others. Runs stopped by a
/// limit or an error say nothing either way, and neither do runs that are not
/// [`optimal`](Record::optimal). The others are optimal (admissible heuristics, optimistic
/// estimates), so a disagreement among them is a bug.
pub fn disagreements(records: &[Record]) -> Vec<String> {
    let mut groups: BTreeMap<(&str, u64), Vec<&Record>> = BTreeMap::new();
    for record in records.iter().filter(|r| r.optimal) {
        groups
            .entry((record.problem.as_str(), record.seed))
            .or_default()
            .push(record);
    }
    let mut found = Vec::new();
    for ((problem, seed), runs) in groups {
        let solved: Vec<&&Record> = runs.iter().filter(|r| r.solved).collect();
        let no_path: Vec<&&Record> = runs.iter().filter(|r| r.status == "no_path").collect();
        if let Some(first) = solved.first() {
            let reference = first.cost.unwrap_or(f64::NAN);
            for run in &solved {
                let cost = run.cost.unwrap_or(f64::NAN);
                if (cost - reference).abs() > 1e-9 * reference.abs().max(1.0) || cost.is_nan() {
                    found.push(format!(
                        "{problem}, seed {seed}: {} costs {cost}, {} costs {reference}",
                        run.planner, first.planner
                    ));
                }
            }
            if let Some(none) = no_path.first() {
                found.push(format!(
                    "{problem}, seed {seed}: {} found no path, {} found one",
                    none.planner, first.planner
                ));
            }
        }
    }
    found
}

/// A problem's name made safe as a file name.
pub fn file_stem(problem: &str) -> String {
    problem.replace([':', '/', '\\', ' '], "-")
}

/// Draws, per problem, box plots of time, edge evaluations and expansions per planner
/// (`<problem>-time.svg`, `<problem>-evaluations.svg`, `<problem>-expansions.svg`; for arm
/// problems also `<problem>-bound.svg`), the cost of every run against time where an anytime
/// planner ran (`<problem>-anytime.svg`), and, where LRA\* ran at several lookaheads, the
/// medians of time and evaluations against α (`<problem>-lookahead.svg`), into `folder`.
///
/// # Errors
///
/// [`RenderError`] when a file cannot be written.
pub fn plots(records: &[Record], folder: &Path) -> Result<Vec<std::path::PathBuf>, RenderError> {
    let mut written = Vec::new();
    for problem in table(records).keys() {
        let mine: Vec<&Record> = records.iter().filter(|r| &r.problem == problem).collect();
        let mut by_planner: BTreeMap<PlannerKey, Vec<&Record>> = BTreeMap::new();
        for record in &mine {
            by_planner
                .entry(PlannerKey::of(&record.planner))
                .or_default()
                .push(record);
        }
        let stem = file_stem(problem);
        for (what, label, value) in [
            (
                "time",
                "time per run (ms)",
                (|r: &Record| Some(r.time_total * 1e3)) as fn(&Record) -> Option<f64>,
            ),
            ("evaluations", "edge evaluations per run", |r: &Record| {
                Some(r.edge_evaluations as f64)
            }),
            ("expansions", "expansions per run", |r: &Record| {
                Some(r.expansions as f64)
            }),
            // Arm problems: how far each solved run's motion is from the best there is.
            ("bound", "executed Σ-length / bound", |r: &Record| {
                Some(r.executed_sigma_length? / r.least_sigma_length?).filter(|_| r.solved)
            }),
        ] {
            let groups: Vec<(String, Vec<f64>)> = by_planner
                .iter()
                .map(|(key, runs)| {
                    (
                        key.name.clone(),
                        runs.iter().filter_map(|r| value(r)).collect(),
                    )
                })
                .collect();
            if groups.iter().all(|(_, values)| values.is_empty()) {
                continue;
            }
            let file = folder.join(format!("{stem}-{what}.svg"));
            box_plot(&file, &format!("{problem}: {label}"), label, &groups)?;
            written.push(file);
        }
        if let Some(file) = anytime_plot(problem, &stem, &by_planner, folder)? {
            written.push(file);
        }
        let lazy: Vec<(u32, Vec<&Record>)> = by_planner
            .iter()
            .filter_map(|(key, runs)| match key.spec {
                Some((Algorithm::Lra(alpha), _)) => Some((alpha, runs.clone())),
                _ => None,
            })
            .collect();
        if lazy.len() >= 2 {
            let categories: Vec<String> = lazy
                .iter()
                .map(|(alpha, _)| match *alpha {
                    INFINITE_LOOKAHEAD => "∞".to_string(),
                    alpha => alpha.to_string(),
                })
                .collect();
            let median = |runs: &[&Record], f: fn(&Record) -> f64| {
                Spread::of(&runs.iter().map(|r| f(r)).collect::<Vec<_>>())
                    .map_or(f64::NAN, |s| s.median)
            };
            let series = vec![
                Series {
                    label: "edge evaluations (median)".into(),
                    values: lazy
                        .iter()
                        .map(|(_, runs)| median(runs, |r| r.edge_evaluations as f64))
                        .collect(),
                },
                Series {
                    label: "time, µs (median)".into(),
                    values: lazy
                        .iter()
                        .map(|(_, runs)| median(runs, |r| r.time_total * 1e6))
                        .collect(),
                },
            ];
            let file = folder.join(format!("{stem}-lookahead.svg"));
            line_chart(
                &file,
                &format!("{problem}: LRA* against its lookahead α"),
                ("lookahead α", "median per run"),
                &categories,
                &series,
                true,
            )?;
            written.push(file);
        }
    }
    Ok(written)
}

/// Draws `<problem>-anytime.svg` when some planner reported more than one solution in a run:
/// every run's cost against time, over the cheapest cost any planner found for the same seed
/// and run (1 is the best known), for every planner (a one-shot planner is a single point).
fn anytime_plot(
    problem: &str,
    stem: &str,
    by_planner: &BTreeMap<PlannerKey, Vec<&Record>>,
    folder: &Path,
) -> Result<Option<std::path::PathBuf>, RenderError> {
    let anytime = by_planner
        .values()
        .flatten()
        .any(|record| record.anytime.len() > 1);
    if !anytime {
        return Ok(None);
    }
    let mut cheapest: BTreeMap<(u64, u32), f64> = BTreeMap::new();
    for record in by_planner.values().flatten() {
        for point in &record.anytime {
            let best = cheapest
                .entry((record.seed, record.run))
                .or_insert(f64::INFINITY);
            *best = best.min(point.cost);
        }
    }
    let planners: Vec<Curves> = by_planner
        .iter()
        .map(|(key, runs)| Curves {
            label: key.name.clone(),
            runs: runs
                .iter()
                .map(|record| {
                    let best = cheapest[&(record.seed, record.run)];
                    record
                        .anytime
                        .iter()
                        .map(|point| (point.seconds, point.cost / best))
                        .collect()
                })
                .collect(),
        })
        .collect();
    let file = folder.join(format!("{stem}-anytime.svg"));
    step_chart(
        &file,
        &format!("{problem}: cost against time"),
        ("time (s)", "cost / cheapest found for the instance"),
        &planners,
    )?;
    Ok(Some(file))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quartiles_interpolate() {
        let spread = Spread::of(&[4.0, 1.0, 3.0, 2.0, 5.0]).unwrap();
        assert_eq!((spread.q1, spread.median, spread.q3), (2.0, 3.0, 4.0));
        let even = Spread::of(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!((even.q1, even.median, even.q3), (1.75, 2.5, 3.25));
        assert!(Spread::of(&[]).is_none());
    }
}
