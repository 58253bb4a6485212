//! The `plan` command as a user runs it: its exit codes follow the one documented scheme
//! (README, `examples/plan.rs`): 0 solved, 1 a bad scenario file or query, 2 a bad command line,
//! 3 no path, 4 a limit stopped the search.

#![cfg(all(feature = "scenario", feature = "plot"))]

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The `plan` example, built once for this test binary (with the features it was built with).
fn plan_command() -> &'static PathBuf {
    static BUILT: OnceLock<PathBuf> = OnceLock::new();
    BUILT.get_or_init(|| {
        let status = Command::new(env!("CARGO"))
            .args(["build", "--quiet", "--example", "plan"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .status()
            .expect("cargo runs");
        assert!(status.success(), "building the plan example failed");
        let mut path = std::env::current_exe().expect("the test's own path");
        path.pop();
        if path.ends_with("deps") {
            path.pop();
        }
        path.join("examples")
            .join(format!("plan{}", std::env::consts::EXE_SUFFIX))
    })
}

fn plan(args: &[&str]) -> Output {
    Command::new(plan_command())
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the plan example runs")
}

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
    let output = plan(&["scenarios/three-link.toml", "--time-limit", "1e-10"]);
    let status = code(&output);
    assert!(
        status == 4 || status == 0,
        "{status}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn a_snapped_goal_is_announced() {
    let file = std::env::temp_dir().join(format!("covplan-cli-snap-{}.toml", std::process::id()));
    let text = include_str!("../scenarios/three-link.toml").replace("x = -1.2", "x = -1.23");
    std::fs::write(&file, text).unwrap();
    let output = plan(&[file.to_str().unwrap(), "--json"]);
    std::fs::remove_file(&file).unwrap();
    assert_eq!(code(&output), 0);
    assert!(String::from_utf8_lossy(&output.stderr).contains("not a lattice point"));
    let json: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(json["snapped_goal"]["given"][0], -1.23);
}
