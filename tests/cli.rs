//! The `plan` command as a user runs it: its exit codes follow the one documented scheme
//! (README, `examples/plan.rs`): 0 solved, 1 a bad scenario file or query, 2 a bad command line,
//! 3 no path, 4 a limit stopped the search, 5 an output that cannot be written.

#![cfg(all(feature = "scenario", feature = "plot"))]

use std::process::Output;

mod common;

use common::examples::plan;

fn code(output: &Output) -> i32 {
    output.status.code().expect("exited, not killed")
}

#[test]
fn exit_codes_follow_the_documented_scheme() {
    let solved = plan(&["scenarios/three-link.toml"]);
    assert_eq!(
        code(&solved),
        0,
        "{}",
        String::from_utf8_lossy(&solved.stderr)
    );

    let limited = plan(&["scenarios/three-link.toml", "--max-expansions", "5"]);
    assert_eq!(code(&limited), 4);

    // A wall between start and goal (as in tests/scenarios.rs): no path.
    let walled = temp_scenario(
        "walled",
        &format!(
            "{}\n[[obstacles]]\nbox = {{ center = [0.0, 1.45], size = [0.1, 2.2] }}\n",
            include_str!("../scenarios/three-link.toml")
                .replace("headings = 4", "headings = 4\ny = [0.4, 2.4]")
        ),
    );
    let no_path = plan(&[walled.to_str().unwrap()]);
    std::fs::remove_file(&walled).unwrap();
    assert_eq!(
        code(&no_path),
        3,
        "{}",
        String::from_utf8_lossy(&no_path.stderr)
    );

    // An output that cannot be written.
    let unwritable = plan(&[
        "scenarios/three-link.toml",
        "--svg",
        "/no/such/folder/plan.svg",
    ]);
    assert_eq!(code(&unwritable), 5);

    let missing = plan(&["scenarios/no-such-file.toml"]);
    assert_eq!(code(&missing), 1);
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no-such-file.toml"));

    // Bad option values and options that do not go together are command-line errors, like an
    // unknown option: 2, as clap exits.
    for args in [
        &["scenarios/three-link.toml", "--unknown"][..],
        &["scenarios/three-link.toml", "--algorithm", "bfs"],
        &["scenarios/three-link.toml", "--time-limit", "0"],
        &["scenarios/three-link.toml", "--lookahead", "2"],
    ] {
        let output = plan(args);
        assert_eq!(
            code(&output),
            2,
            "{args:?}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
}

#[test]
fn a_tiny_time_limit_is_accepted_and_stops_the_search() {
    // The clock is read every 256 expansions, and the search needs 1 656: a nanosecond has
    // passed by the first reading.
    let output = plan(&["scenarios/three-link.toml", "--time-limit", "1e-10"]);
    assert_eq!(
        code(&output),
        4,
        "{}",
        String::from_utf8_lossy(&output.stdout)
    );
    assert!(String::from_utf8_lossy(&output.stdout).contains("not solved: time_limit"));
}

/// `text` written to a scenario file of its own in the temporary folder.
fn temp_scenario(name: &str, text: &str) -> std::path::PathBuf {
    let file = std::env::temp_dir().join(format!("covplan-cli-{name}-{}.toml", std::process::id()));
    std::fs::write(&file, text).unwrap();
    file
}

#[test]
fn a_snapped_goal_is_announced() {
    let file = temp_scenario(
        "snap",
        &include_str!("../scenarios/three-link.toml").replace("x = -1.2", "x = -1.23"),
    );
    let output = plan(&[file.to_str().unwrap(), "--json"]);
    std::fs::remove_file(&file).unwrap();
    assert_eq!(code(&output), 0);
    assert!(String::from_utf8_lossy(&output.stderr).contains("not a lattice point"));
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["snapped_goal"]["given"][0], -1.23);
}

#[cfg(feature = "spatial")]
#[test]
fn a_spatial_file_is_planned_with_the_same_options_and_codes() {
    let file = temp_scenario(
        "spatial",
        &include_str!("../scenarios/spatial/panda-shelf.toml")
            .replace("min = [0.2, -0.45, 0.2]", "min = [0.35, -0.3, 0.25]")
            .replace("max = [0.7, 0.45, 0.75]", "max = [0.55, 0.3, 0.4]")
            .replace("center = [0.55, 0.0, 0.25]", "center = [0.55, 0.0, -0.3]"),
    );
    let path = file.to_str().unwrap();
    let svg = std::env::temp_dir().join(format!("covplan-cli-spatial-{}.svg", std::process::id()));
    let solved = plan(&[path, "--svg", svg.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&solved.stdout);
    assert_eq!(
        code(&solved),
        0,
        "{}",
        String::from_utf8_lossy(&solved.stderr)
    );
    assert!(stdout.starts_with("solved (task space)"), "{stdout}");
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("from the side")
    );
    std::fs::remove_file(&svg).unwrap();
    let json = plan(&[path, "--json", "--algorithm", "dijkstra"]);
    let json: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(json["status"], "solved");
    assert_eq!(json["settings"]["algorithm"], "dijkstra");
    assert_eq!(code(&plan(&[path, "--max-expansions", "3"])), 4);
    // Options for planar arms only: a bad command line.
    for planar_only in [
        &["--classes", "2"][..],
        &["--heuristic", "straight-line"],
        &["--export-edges", "edges.csv"],
    ] {
        let refused = plan(&[&[path][..], planar_only].concat());
        assert_eq!(code(&refused), 2, "{planar_only:?}");
    }
    std::fs::remove_file(&file).unwrap();
}

#[test]
fn ara_and_weighted_astar_report_their_bounds() {
    let ara = plan(&["scenarios/three-link.toml", "--algorithm", "ara"]);
    let text = String::from_utf8_lossy(&ara.stdout);
    assert_eq!(code(&ara), 0, "{text}");
    assert!(
        text.contains("bound: cost <= 1 × the lattice optimum"),
        "{text}"
    );
    assert!(
        text.contains("(weight 3): cost"),
        "the anytime sequence, from weight 3: {text}"
    );
    let weighted = plan(&["scenarios/three-link.toml", "--algorithm", "astar:2"]);
    let text = String::from_utf8_lossy(&weighted.stdout);
    assert!(
        text.contains("bound: cost <= 2 × the lattice optimum"),
        "{text}"
    );
    let json = plan(&[
        "scenarios/three-link.toml",
        "--algorithm",
        "ara:2",
        "--json",
    ]);
    let report: serde_json::Value = serde_json::from_slice(&json.stdout).expect("JSON");
    let solutions = report["solutions"].as_array().expect("solutions");
    assert_eq!(solutions[0]["weight"], 2.0);
    assert_eq!(solutions.last().unwrap()["bound"], 1.0);
    let refused = plan(&["scenarios/three-link.toml", "--algorithm", "ara:0.5"]);
    assert_eq!(code(&refused), 2, "a bad planner name on the command line");
}
