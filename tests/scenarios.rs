//! Scenario files (`covplan::scenario`): every file of `scenarios/` plans, the paper's files are
//! the paper module's problems, obstacles change plans without being hit, the searches agree on a
//! detour, the exported edges add up to the cost, and a bad file gets an error that says where
//! and what to fix.
//!
//! The error tests edit `scenarios/three-link.toml` read at run time, so that each case differs
//! from a valid file by the one thing it tests.

#![cfg(feature = "scenario")]

use std::path::{Path, PathBuf};

use covplan::collision::{Contact, Workspace};
use covplan::kinematics::{Joints, PlanarArm, Unusable, wrap_angle, wrap_joints};
use covplan::lattice::Se2Lattice;
use covplan::metric::{CostRule, Endpoint, QueryError};
use covplan::paper::{Planner, Scenario, compare};
use covplan::planner::Status;
use covplan::planner::{
    Algorithm, Choice, HeuristicKind, MetricKind, PlanError, PlannerSettings, PolicyKind,
};
use covplan::scenario::{Location, Problem, ScenarioError, Solution, SolveError};
use covplan::search::INFINITE_LOOKAHEAD;

/// The scenario files, enumerated at run time so that a new file is covered.
fn scenario_files() -> Vec<PathBuf> {
    covplan::scenario::files_in(Path::new("scenarios")).expect("the scenarios folder")
}

fn load(name: &str) -> Problem {
    let path = Path::new("scenarios").join(name);
    Problem::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn solve(problem: &Problem) -> Solution {
    problem
        .solve(false)
        .unwrap_or_else(|e| panic!("{}: {e}", problem.name()))
}

fn solved_cost(problem: &Problem) -> f64 {
    let solution = solve(problem);
    assert_eq!(solution.plan.status, Status::Solved, "{}", problem.name());
    solution.plan.cost.unwrap()
}

fn joints3(q: &[f64]) -> Joints<3> {
    Joints::from_column_slice(q)
}

/// The 3-link arm of a problem.
fn arm3(problem: &Problem) -> PlanarArm<3> {
    PlanarArm::new(problem.links().try_into().expect("a 3-link arm")).unwrap()
}

/// The end-effector pose at `q`, computed here from the link lengths (independent of the crate).
fn forward(links: &[f64], q: &[f64]) -> [f64; 3] {
    let (mut x, mut y, mut angle) = (0.0, 0.0, 0.0);
    for (length, joint) in links.iter().zip(q) {
        angle += joint;
        x += length * angle.cos();
        y += length * angle.sin();
    }
    [x, y, angle]
}

/// Checks a solved problem's path: from the start cell to the goal cell, a chain of lattice
/// moves (26-neighbours, headings wrapping round), each configuration reaching its waypoint.
fn check_path(problem: &Problem, solution: &Solution) {
    let name = problem.name();
    assert_eq!(solution.plan.status, Status::Solved, "{name}");
    assert!(
        solution.plan.solved && solution.plan.cost.is_some_and(|c| c > 0.0),
        "{name}"
    );
    let (first, last) = (&solution.plan.path[0], solution.plan.path.last().unwrap());
    assert_eq!(first.cell, solution.plan.start_cell, "{name}");
    assert_eq!(last.cell, solution.plan.goal_cell, "{name}");
    let headings = i64::from(problem.lattice_spec().1);
    for pair in solution.plan.path.windows(2) {
        let [a, b] = [pair[0].cell, pair[1].cell].map(|c| c.map(i64::from));
        let dk = (b[2] - a[2]).rem_euclid(headings);
        assert!(
            (a[0] - b[0]).abs() <= 1 && (a[1] - b[1]).abs() <= 1 && dk.min(headings - dk) <= 1,
            "{name}: {a:?} -> {b:?} is not a lattice move"
        );
        assert_ne!(a, b, "{name}: a waypoint repeated");
    }
    for waypoint in &solution.plan.path {
        assert_eq!(waypoint.q.len(), problem.links().len());
        let [x, y, phi] = forward(problem.links(), &waypoint.q);
        // Inverse kinematics converges to 1e-10 in position and heading.
        assert!(
            (x - waypoint.x).hypot(y - waypoint.y) < 1e-9
                && wrap_angle(phi - waypoint.phi).abs() < 1e-9,
            "{name}: q {:?} does not reach {:?}",
            waypoint.q,
            waypoint.cell
        );
    }
}

/// Every file of `scenarios/` loads and plans with the default planner settings to a valid path,
/// and its JSON has the fields the `plan` example documents.
#[test]
fn every_scenario_file_plans_to_a_lattice_path() {
    let files = scenario_files();
    assert!(files.len() >= 5, "{files:?}");
    let mut checked_against_numpy = 0;
    for path in files {
        let mut problem = Problem::load(&path).unwrap_or_else(|e| panic!("{e}"));
        problem.planning = PlannerSettings::default();
        let solution = solve(&problem);
        check_path(&problem, &solution);

        let json = serde_json::to_value(&solution).unwrap();
        let name = path.display();
        assert_eq!(json["solved"], true, "{name}");
        assert_eq!(json["cost"].as_f64(), solution.plan.cost, "{name}");
        let waypoints = json["path"].as_array().unwrap();
        assert_eq!(waypoints.len(), solution.plan.path.len(), "{name}");
        for (value, waypoint) in waypoints.iter().zip(&solution.plan.path) {
            for key in ["x", "y", "phi"] {
                assert!(value[key].is_f64(), "{name}: path.{key} in {value}");
            }
            assert_eq!(value["cell"], serde_json::json!(waypoint.cell), "{name}");
            assert_eq!(value["q"], serde_json::json!(waypoint.q), "{name}");
        }
        let (stats, settings) = (&json["stats"], &json["settings"]);
        assert!(stats["expansions"].as_u64() > Some(0), "{name}: {stats}");
        let obstacles = problem.workspace().obstacles().len();
        assert_eq!(settings["algorithm"], "astar", "{name}: {settings}");
        assert_eq!(settings["obstacles"], obstacles, "{name}: {settings}");
        check_sigma_lengths(&problem, &solution, &json, &mut checked_against_numpy);
    }
    assert_eq!(checked_against_numpy, 3);
}

/// The executed Σ-length, recomputed from the waypoints' configurations, and the least one: no
/// larger, both in the JSON. Where an independent minimisation over the goal's self-motion set
/// (numpy, in the issue that asked for the bound) gave the least motion, it agrees.
fn check_sigma_lengths(
    problem: &Problem,
    solution: &Solution,
    json: &serde_json::Value,
    checked_against_numpy: &mut usize,
) {
    let name = problem.name();
    let n = problem.links().len();
    let sigma = problem.sigma();
    let mut executed = 0.0;
    for pair in solution.plan.path.windows(2) {
        let delta: Vec<f64> = (0..n)
            .map(|j| covplan::kinematics::wrap_angle(pair[1].q[j] - pair[0].q[j]))
            .collect();
        let quadratic: f64 = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| delta[i] * sigma[i * n + j] * delta[j])
            .sum();
        executed += quadratic.sqrt();
    }
    let reported = solution.plan.executed_sigma_length.unwrap();
    assert!(
        (reported - executed).abs() < 1e-9,
        "{name}: {reported} vs {executed}"
    );
    let least = solution.plan.least_sigma_length.unwrap();
    assert!(
        least > 0.0 && least <= executed + 1e-9,
        "{name}: {least} vs {executed}"
    );
    assert_eq!(json["least_sigma_length"].as_f64(), Some(least), "{name}");
    let independent = match problem.name() {
        "3-link arm" => Some(2.575),
        "arm 1 (equal links)" => Some(1.77),
        "arm 2 (varying links)" => Some(2.457),
        _ => None,
    };
    *checked_against_numpy += usize::from(independent.is_some());
    if let Some(expected) = independent {
        assert!(
            (least - expected).abs() < 0.01,
            "{name}: {least} vs {expected}"
        );
    }
}

/// A paper file and the paper module's scenario describe one problem (arm, Σ, query, lattice,
/// posture), and the file plans to the paper's Covariant A\* cost.
fn same_as_paper<const N: usize>(file: &str, paper: &Scenario<N>) {
    let problem = load(file);
    let close = |a: f64, b: f64, what: &str| {
        assert!((a - b).abs() <= 1e-12, "{file}: {what} {a} vs {b}");
    };
    assert_eq!(problem.links(), paper.arm.links(), "{file}");
    match (problem.limits(), paper.arm.limits()) {
        (None, None) => {}
        (Some(file_limits), Some(paper_limits)) => {
            for (i, [lower, upper]) in file_limits.iter().enumerate() {
                // The file gives them in degrees.
                close(*lower, paper_limits.lower()[i], "lower limit");
                close(*upper, paper_limits.upper()[i], "upper limit");
            }
        }
        (file_limits, paper_limits) => {
            panic!("{file}: limits {file_limits:?} vs the paper's {paper_limits:?}")
        }
    }
    for i in 0..N {
        for j in 0..N {
            let (got, want) = (problem.sigma()[i * N + j], paper.sigma.matrix()[(i, j)]);
            close(got, want, "sigma");
        }
        // The file gives the posture in degrees.
        close(problem.posture()[i], paper.posture[i], "posture");
    }
    for (got, want, what) in [
        (problem.start(), paper.start, "start"),
        (problem.goal(), paper.goal, "goal"),
    ] {
        close(got.x, want.x, what);
        close(got.y, want.y, what);
        close(got.phi, want.phi, what);
    }
    let (resolution, headings, x, y) = problem.lattice_spec();
    close(resolution, paper.resolution, "resolution");
    assert_eq!(headings, Se2Lattice::PAPER_HEADINGS, "{file}");
    let reach = paper.arm.reach();
    assert_eq!((x, y), ([-reach, reach], [-reach, reach]), "{file}");

    let comparison = compare(paper).unwrap();
    let (_, covariant, _) = comparison
        .results
        .iter()
        .find(|(planner, _, _)| *planner == Planner::Covariant)
        .unwrap();
    let cost = solved_cost(&problem);
    // Same search on the same table: only rounding of the inputs (degrees) can differ.
    assert!(
        (cost - covariant.cost).abs() <= 1e-9,
        "{file}: {cost} vs the paper's {}",
        covariant.cost
    );
}

#[test]
fn paper_files_are_the_paper_modules_scenarios() {
    same_as_paper("arm1.toml", &Scenario::arm1(false).unwrap());
    same_as_paper("arm1-limits.toml", &Scenario::arm1(true).unwrap());
    same_as_paper("arm2.toml", &Scenario::arm2(false).unwrap());
    same_as_paper("three-link.toml", &Scenario::three_link().unwrap());
}

/// The arm along the joint-space segment `a → b` (the shorter way round, as edges move) at
/// `samples + 1` evenly spaced configurations, ends included.
fn along(a: &[f64], b: &[f64], samples: u32) -> impl Iterator<Item = Joints<3>> {
    let (a, b) = (joints3(a), joints3(b));
    let step = wrap_joints(&(b - a));
    (0..=samples).map(move |s| a + step * (f64::from(s) / f64::from(samples)))
}

/// Obstacles cost something and are not hit: the narrow passage is the three-link query made
/// dearer by its obstacles, and its path, sampled densely between waypoints with the links at
/// their true thickness (no checking margin), touches neither an obstacle nor itself.
#[test]
fn narrow_passage_costs_more_and_its_path_is_collision_free() {
    let free = load("three-link.toml");
    let passage = load("narrow-passage.toml");
    assert_eq!(passage.start(), free.start());
    assert_eq!(passage.goal(), free.goal());
    let solution = solve(&passage);
    check_path(&passage, &solution);
    let (cost, free_cost) = (solution.plan.cost.unwrap(), solved_cost(&free));
    assert!(
        cost > free_cost + 1e-6,
        "{cost} vs {free_cost} without obstacles"
    );

    let arm = arm3(&passage);
    let workspace = passage.workspace();
    assert!(workspace.self_collision() && workspace.thickness() > 0.0);
    for waypoint in &solution.plan.path {
        let contact = workspace.collision(&arm, &joints3(&waypoint.q));
        assert_eq!(contact, None, "at {:?}", waypoint.cell);
    }
    // The true arm: the same obstacles and links, a negligible checking margin.
    let exact = Workspace::new(workspace.obstacles().to_vec())
        .and_then(|w| w.with_thickness(workspace.thickness()))
        .and_then(|w| w.with_resolution(1e-9))
        .unwrap()
        .with_self_collision(true);
    for pair in solution.plan.path.windows(2) {
        for q in along(&pair[0].q, &pair[1].q, 200) {
            let contact = exact.collision(&arm, &q);
            assert_eq!(
                contact, None,
                "from {:?} to {:?}",
                pair[0].cell, pair[1].cell
            );
        }
    }
}

/// A box across the route the free three-link arm takes forces a detour, and Dijkstra, A\* and
/// LRA\* with lookaheads 1, 4 and ∞ find detours of one cost: they search one graph with fixed
/// (canonical) edge costs. The query is the three-link one on a coarser window of its lattice
/// (h = 0.2), where LazySP (α = ∞) takes 2 s in a debug build (90 s on the full h = 0.1
/// lattice).
#[test]
fn a_blocked_route_forces_a_detour_all_searches_agree_on() {
    let text = edited(
        &edited(&three_link_text(), "resolution = 0.1", "resolution = 0.2"),
        "headings = 4",
        "headings = 4\nx = [-1.6, 1.6]\ny = [0.2, 2.2]",
    );
    let free = Problem::from_toml(&text, "free.toml").unwrap();
    let free_path = solve(&free);
    let blocked = appended(
        &text,
        "[[obstacles]]\nbox = { center = [0.0, 1.55], size = [0.2, 0.5] }\n\n\
         [collision]\nthickness = 0.02",
    );
    let mut problem = Problem::from_toml(&blocked, "blocked.toml").unwrap();

    // The box is across the free route: some waypoint or motion of it collides.
    let (arm, workspace) = (arm3(&problem), problem.workspace());
    let hit = free_path.plan.path.windows(2).any(|pair| {
        let (a, b) = (joints3(&pair[0].q), joints3(&pair[1].q));
        workspace.collision(&arm, &a).is_some()
            || workspace.motion_collision(&arm, &a, &b).0.is_some()
    });
    assert!(hit, "the box does not block the free route");

    let mut costs = Vec::new();
    for algorithm in [
        Algorithm::Dijkstra,
        Algorithm::AStar,
        Algorithm::Lra(1),
        Algorithm::Lra(4),
        Algorithm::Lra(INFINITE_LOOKAHEAD),
    ] {
        problem.planning.algorithm = algorithm;
        let solution = solve(&problem);
        check_path(&problem, &solution);
        costs.push((algorithm, solution.plan.cost.unwrap()));
    }
    let (detour, free_cost) = (costs[0].1, free_path.plan.cost.unwrap());
    assert!(
        detour > free_cost + 1e-6,
        "{detour} vs {free_cost} unblocked"
    );
    for &(algorithm, cost) in &costs {
        // One graph, one optimum: only the order of the additions can differ.
        assert!(
            (cost - detour).abs() <= 1e-9,
            "{algorithm}: {cost} vs Dijkstra's {detour}"
        );
    }
}

/// The exported edges are the graph the search paid for: the path's edges are among them with
/// their costs, which add up to the path's cost, and the CSV holds them exactly.
#[test]
fn exported_edges_contain_the_path_and_read_back_exactly() {
    let problem = load("narrow-passage.toml");
    let solution = problem.solve(true).unwrap();
    let edges = &solution.evaluated_edges;
    let mut total = 0.0;
    for pair in solution.plan.path.windows(2) {
        let (from, to) = (pair[0].cell, pair[1].cell);
        let cost = edges
            .iter()
            .find(|e| e.from == from && e.to == to)
            .and_then(|e| e.cost)
            .unwrap_or_else(|| panic!("path edge {from:?} -> {to:?} not evaluated with a cost"));
        total += cost;
    }
    let cost = solution.plan.cost.unwrap();
    assert!((total - cost).abs() <= 1e-9, "{total} vs {cost}");
    assert!(
        edges.iter().any(|e| e.cost.is_none()),
        "the obstacles block some evaluated edges"
    );

    let csv = solution.edges_csv();
    let mut lines = csv.lines();
    let header = "from_i,from_j,from_k,to_i,to_j,to_k,cost";
    assert_eq!(lines.next(), Some(header));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), edges.len());
    for (row, edge) in rows.iter().zip(edges) {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields.len(), 7, "{row}");
        let cells: Vec<u32> = fields[..6].iter().map(|f| f.parse().unwrap()).collect();
        assert_eq!(cells[..3], edge.from, "{row}");
        assert_eq!(cells[3..], edge.to, "{row}");
        match edge.cost {
            None => assert_eq!(fields[6], "", "{row}"),
            Some(cost) => {
                let read: f64 = fields[6].parse().unwrap();
                assert_eq!(read.to_bits(), cost.to_bits(), "{row}: {read} vs {cost}");
            }
        }
    }
}

fn three_link_text() -> String {
    std::fs::read_to_string("scenarios/three-link.toml").unwrap()
}

/// `text` with its only occurrence of `from` replaced by `to`.
fn edited(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "`{from}` once in the text");
    text.replacen(from, to, 1)
}

/// `text` with `tail` appended (new tables).
fn appended(text: &str, tail: &str) -> String {
    format!("{text}\n{tail}\n")
}

/// The line (from 1) of the only line of `text` that contains `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    let lines: Vec<usize> = (1..)
        .zip(text.lines())
        .filter(|(_, line)| line.contains(needle))
        .map(|(n, _)| n)
        .collect();
    assert_eq!(lines.len(), 1, "`{needle}` on one line");
    lines[0]
}

fn parse_error(text: &str) -> ScenarioError {
    match Problem::from_toml(text, "test.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(error) => error,
    }
}

/// Checks that `at` is `key` on the line of `needle`, and that `error`'s message says so.
fn check_at(error: &ScenarioError, at: &Location, text: &str, key: &str, needle: &str) {
    let line = line_of(text, needle);
    let want = (String::from("test.toml"), Some(line), key.to_owned());
    assert_eq!((at.file.clone(), at.line, at.key.clone()), want, "{error}");
    let message = error.to_string();
    assert!(
        message.starts_with(&format!("test.toml:{line}: `{key}`")),
        "{message}"
    );
}

/// An `Invalid` error at `key` on the line of `needle`; its message.
fn invalid(text: &str, key: &str, needle: &str) -> String {
    let error = parse_error(text);
    let ScenarioError::Invalid { at, message } = &error else {
        panic!("not Invalid: {error:?}");
    };
    check_at(&error, at, text, key, needle);
    message.clone()
}

/// A syntax error names the file and its line; unknown keys and tables are rejected where they
/// are written, not ignored (a typo must not silently drop a setting), and so is a mistyped value.
#[test]
fn syntax_errors_unknown_keys_and_wrong_types_are_located() {
    let text = three_link_text();
    let syntax = edited(&text, "headings = 4", "headings = = 4");
    let error = parse_error(&syntax);
    let ScenarioError::Syntax { file, line, .. } = &error else {
        panic!("not Syntax: {error:?}");
    };
    assert_eq!(
        (file.as_str(), *line),
        ("test.toml", line_of(&syntax, "headings"))
    );
    assert!(
        error.to_string().starts_with(&format!("test.toml:{line}:")),
        "{error}"
    );

    let colour = edited(
        &text,
        "links = [1.0, 0.8, 0.6]",
        "links = [1.0, 0.8, 0.6]\ncolour = 3",
    );
    let message = invalid(&colour, "arm.colour", "colour");
    assert!(
        message.contains("`colour`") && message.contains("`links`"),
        "{message}"
    );

    let extra = edited(&text, "[sigma]", "[extra]\nfoo = 1\n\n[sigma]");
    let message = invalid(&extra, "extra", "[extra]");
    assert!(message.contains("`planner`"), "lists the tables: {message}");

    let mistyped = edited(&text, "resolution = 0.1", "resolution = \"fine\"");
    let message = invalid(&mistyped, "lattice.resolution", "resolution");
    assert!(message.contains("\"fine\""), "{message}");
}

/// Values out of range name the key, the line and the range allowed.
#[test]
fn out_of_range_values_name_key_line_and_range() {
    let text = three_link_text();
    let set = |from: &str, to: &str| edited(&text, from, to);
    let add = |tail: &str| appended(&text, tail);
    let positive = "it must be finite and > 0";
    let cases = [
        (
            set("resolution = 0.1", "resolution = -0.1"),
            "lattice.resolution",
            "-0.1",
            positive,
        ),
        (
            set("[1.0, 0.8, 0.6]", "[1.0, 0, 0.6]"),
            "arm.links[1]",
            "0",
            positive,
        ),
        (
            set("headings = 4", "headings = 0"),
            "lattice.headings",
            "0",
            "an integer from 1 to 360",
        ),
        (
            add("[planner]\nalgorithm = \"lra\"\nlookahead = 0"),
            "planner.lookahead",
            "0",
            "an integer >= 1, or \"inf\"",
        ),
        (
            add("[collision]\nthickness = -1"),
            "collision.thickness",
            "-1",
            "it must be finite and >= 0",
        ),
        (
            add("[planner]\ntime_limit = 0"),
            "planner.time_limit",
            "0",
            "seconds, > 0 and at most 1.8e19 (leave it out for no limit)",
        ),
    ];
    for (text, key, given, range) in cases {
        // The line to find: the last part of the key, without an index.
        let needle = key.rsplit('.').next().unwrap().split('[').next().unwrap();
        let error = parse_error(&text);
        let ScenarioError::OutOfRange { at, value, allowed } = &error else {
            panic!("{key}: not OutOfRange: {error:?}");
        };
        check_at(&error, at, &text, key, needle);
        assert_eq!((value.as_str(), allowed.as_str()), (given, range), "{key}");
        assert!(
            error
                .to_string()
                .ends_with(&format!("= {given} is out of range: {range}")),
            "{error}"
        );
    }
}

/// A bad name, a bad obstacle or a bad Σ is rejected with what is allowed.
#[test]
fn bad_choices_obstacles_and_sigma_say_what_is_allowed() {
    let text = three_link_text();
    let bfs = appended(&text, "[planner]\nalgorithm = \"bfs\"");
    let message = invalid(&bfs, "planner.algorithm", "algorithm");
    assert!(
        message.contains("`bfs`") && message.contains("dijkstra | astar | lra"),
        "{message}"
    );

    // The second obstacle, an arrowhead, is concave at (0.5, 0.3); it is named by its index and
    // located at its table.
    let concave = appended(
        &text,
        "[[obstacles]]\ncircle = { center = [0.0, 2.0], radius = 0.3 }\n\n[[obstacles]] # concave\n\
         polygon = { vertices = [[0, 0], [0.5, 0.3], [1, 0], [0.5, 1]] }",
    );
    let message = invalid(&concave, "obstacles[1]", "# concave");
    assert!(message.contains("convex"), "{message}");

    let both = edited(
        &text,
        "std_devs = [1.0, 0.5, 0.25]",
        "std_devs = [1.0, 0.5, 0.25]\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]",
    );
    let message = invalid(&both, "sigma", "[sigma]");
    assert!(message.contains("exactly one"), "{message}");

    // Symmetric with eigenvalues 3, −1 and 1.
    let indefinite = edited(
        &text,
        "std_devs = [1.0, 0.5, 0.25]",
        "matrix = [[1, 2, 0], [2, 1, 0], [0, 0, 1]]",
    );
    let message = invalid(&indefinite, "sigma", "[sigma]");
    assert!(message.contains("positive definite"), "{message}");
}

fn solve_error(text: &str) -> SolveError {
    match Problem::from_toml(text, "test.toml").unwrap().solve(false) {
        Ok(solution) => panic!("planned: {:?}", solution.plan.status),
        Err(error) => error,
    }
}

/// A query endpoint the arm cannot take is an error naming the endpoint and why, before any
/// search: colliding start, colliding goal, unreachable start.
#[test]
fn unusable_start_and_goal_are_errors_that_name_them() {
    let text = three_link_text();
    // A small disc on the end effector's position (the tip of link 2).
    for (x, endpoint) in [("1.2", Endpoint::Start), ("-1.2", Endpoint::Goal)] {
        let disc = format!("[[obstacles]]\ncircle = {{ center = [{x}, 1.0], radius = 0.05 }}");
        let SolveError::Plan(error) = solve_error(&appended(&text, &disc)) else {
            panic!("{endpoint}: not a Plan error");
        };
        let message = error.to_string();
        assert!(
            message.contains(&endpoint.to_string()) && message.contains("collides"),
            "{message}"
        );
        assert!(
            matches!(
                error,
                PlanError::Query(QueryError::Unusable {
                    endpoint: e,
                    reason: Unusable::Collision {
                        contact: Contact::Obstacle { link: 2, obstacle: 0 }
                    },
                    ..
                }) if e == endpoint
            ),
            "{error:?}"
        );
    }
    // Inside the lattice's bounds but 2.5 from the base, beyond the reach of 2.4.
    let far = edited(&text, "x = 1.2", "x = 2.3");
    let error = solve_error(&far);
    assert!(
        matches!(
            error,
            SolveError::Plan(PlanError::Start {
                reason: Unusable::Unreachable { .. },
                ..
            })
        ),
        "{error:?}"
    );
    assert!(error.to_string().contains("start pose"), "{error}");
}

/// A search that stops is a solution with the status and statistics, not an error: at an
/// expansion limit, and when a wall cuts the lattice in two.
#[test]
fn limits_and_missing_paths_are_solutions_with_statistics() {
    let text = three_link_text();
    let limited = appended(&text, "[planner]\nmax_expansions = 5");
    let solution = solve(&Problem::from_toml(&limited, "test.toml").unwrap());
    assert_eq!(solution.plan.status, Status::ExpansionLimit);
    assert!(!solution.plan.solved && solution.plan.cost.is_none() && solution.plan.path.is_empty());
    assert!(
        (1..=5).contains(&solution.plan.stats.expansions),
        "{:?}",
        solution.plan.stats
    );

    // The lattice's y range [0.4, 2.4] meets x = 0 only inside the wall, so the end effector
    // cannot cross from the start's side (x > 0) to the goal's; the wall stays 0.35 from the
    // base and clear of the start and goal configurations.
    let walled = appended(
        &edited(&text, "headings = 4", "headings = 4\ny = [0.4, 2.4]"),
        "[[obstacles]]\nbox = { center = [0.0, 1.45], size = [0.1, 2.2] }",
    );
    let solution = solve(&Problem::from_toml(&walled, "test.toml").unwrap());
    assert_eq!(solution.plan.status, Status::NoPath);
    assert!(!solution.plan.solved && solution.plan.cost.is_none() && solution.plan.path.is_empty());
    assert!(
        solution.plan.stats.expansions > 0 && solution.plan.arm_stats.colliding_edges > 0,
        "{:?}",
        solution.plan.arm_stats
    );
}

/// Every name of a choice parses to its value and back, and a wrong name lists them all.
fn round_trip<T: Choice + std::fmt::Debug>() {
    let names: Vec<&str> = T::CHOICES.iter().map(|(name, _)| *name).collect();
    for &(name, value) in T::CHOICES {
        assert_eq!(T::parse(name), Ok(value), "{name}");
        assert_eq!(value.name(), name);
    }
    let unique: std::collections::HashSet<&str> = names.iter().copied().collect();
    assert_eq!(unique.len(), names.len(), "a name twice: {names:?}");
    let message = T::parse("nonsense").unwrap_err();
    assert!(message.contains("`nonsense`"), "{message}");
    for name in &names {
        assert!(message.contains(name), "{message} misses {name}");
    }
    assert_eq!(T::names(), names.join(" | "));
}

#[test]
fn choice_names_round_trip() {
    round_trip::<MetricKind>();
    round_trip::<CostRule>();
    round_trip::<PolicyKind>();
    round_trip::<HeuristicKind>();
}
