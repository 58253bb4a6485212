//! Spatial scenario files (`covplan::scenario::SpatialScenario`): the embedded Panda shelf
//! loads and plans, the three ways of naming an arm agree, and bad files are refused with the
//! file, line and key to fix.

#![cfg(all(feature = "spatial", feature = "scenario"))]

use std::path::Path;

use covplan::kinematics::spatial::models;
use covplan::kinematics::spatial::twist_between;
use covplan::scenario::{ScenarioError, SpatialScenario};

const SHELF: &str = include_str!("../scenarios/spatial/panda-shelf.toml");

fn load(text: &str) -> Result<SpatialScenario, ScenarioError> {
    SpatialScenario::from_toml(text, "test.toml", Path::new("models"))
}

#[test]
fn the_panda_shelf_loads_with_its_obstacles_and_poses() {
    let SpatialScenario::Seven(problem) =
        SpatialScenario::load("scenarios/spatial/panda-shelf.toml").unwrap()
    else {
        panic!("the Panda has seven joints");
    };
    assert_eq!(problem.name, "panda shelf");
    assert_eq!(problem.workspace.obstacles().len(), 2);
    assert_eq!(problem.lattice.size(), [11, 19, 12, 8]);
    // rpy = [180, 0, 0]: the flange pointing down, on the lattice.
    let down = problem.start.rotation * nalgebra::Vector3::z();
    assert!((down + nalgebra::Vector3::z()).norm() < 1e-12);
    assert!(problem.lattice.cell_at(&problem.start).is_ok());
    assert!(problem.lattice.cell_at(&problem.goal).is_ok());
    assert_eq!(
        problem.posture,
        covplan::kinematics::Joints::from(models::PANDA_READY)
    );
    assert_eq!(problem.roadmap.samples, 3000);
}

#[test]
fn a_model_its_dh_table_and_its_urdf_file_name_the_same_arm() {
    let by_model = SHELF.to_owned();
    let by_dh = SHELF.replace(
        "model = \"panda\"",
        "dh = [[0, 0, 0.333, 0], [0, -90, 0, 0], [0, 90, 0.316, 0], [0.0825, 90, 0, 0], \
         [-0.0825, -90, 0.384, 0], [0, 90, 0, 0], [0.088, 90, 0, 0]]\nconvention = \"modified\"\n\
         tool = [0, 0, 0.107]\nposture = [0, -45, 0, -135, 0, 90, 45]\n\
         limits = [[-166, 166], [-101, 101], [-166, 166], [-176, -4], [-166, 166], [-1, 215], [-166, 166]]",
    );
    let by_urdf = SHELF.replace(
        "model = \"panda\"",
        "urdf = \"panda.urdf\"\nposture = [0, -45, 0, -135, 0, 90, 45]",
    );
    let arms: Vec<_> = [by_model, by_dh, by_urdf]
        .iter()
        .map(|text| match load(text).unwrap() {
            SpatialScenario::Seven(problem) => problem.arm,
            _ => panic!("seven joints"),
        })
        .collect();
    let q = covplan::kinematics::Joints::<7>::from_fn(|j, _| 0.3 - 0.15 * j as f64);
    for arm in &arms[1..] {
        assert!(twist_between(&arm.pose(&q), &arms[0].pose(&q)).amax() < 1e-12);
    }
    // The UR5 by name is a six-joint scenario.
    let ur5 = SHELF
        .replace("model = \"panda\"", "model = \"ur5\"")
        .replace(
            "std_devs = [0.02, 0.02, 0.02, 0.015, 0.01, 0.01, 0.01]",
            "std_devs = [0.02, 0.02, 0.02, 0.015, 0.01, 0.01]",
        );
    assert!(matches!(load(&ur5), Ok(SpatialScenario::Six(_))));
}

/// The message of the error a change to the shelf file gives.
fn refused(from: &str, to: &str) -> String {
    let text = SHELF.replace(from, to);
    assert_ne!(text, SHELF, "the edit {from:?} does not apply");
    load(&text).expect_err("an invalid file").to_string()
}

#[test]
fn bad_files_say_which_key_to_fix() {
    let cases = [
        ("model = \"panda\"", "model = \"puma\"", "arm.model"),
        (
            "model = \"panda\"",
            "model = \"panda\"\nurdf = \"x.urdf\"",
            "arm",
        ),
        ("model = \"panda\"", "urdf = \"missing.urdf\"", "arm.urdf"),
        (
            "std_devs = [0.02, 0.02, 0.02, 0.015, 0.01, 0.01, 0.01]",
            "std_devs = [0.02, 0.02]",
            "sigma.std_devs",
        ),
        (
            "std_devs = [0.02, 0.02, 0.02, 0.015, 0.01, 0.01, 0.01]",
            "std_devs = [0.02, 0.02, 0.02, 0.015, 0.01, 0.01, -0.01]",
            "sigma.std_devs[6]",
        ),
        ("step = 0.05", "step = 0", "lattice.step"),
        (
            "orientations = \"yaw:8\"",
            "orientations = \"hopf:9\"",
            "lattice.orientations",
        ),
        (
            "rpy = [180, 0, 0]                # degrees",
            "rpy = [180, 0, 0]\nquaternion = [1, 0, 0, 0] # degrees",
            "start",
        ),
        (
            "size = [0.5, 0.02, 0.5]",
            "size = [0.5, 0.0, 0.5]",
            "obstacles[0]",
        ),
        ("radius = 0.05 ", "radius = -1.0 ", "collision.radius"),
        ("samples = 3000", "samples = 3", "roadmap.samples"),
        ("lookahead = 1", "lookahead = 0", "planner.lookahead"),
        (
            "step = 0.05",
            "step = 0.05\ncolour = \"red\"",
            "lattice.colour",
        ),
    ];
    for (from, to, key) in cases {
        let message = refused(from, to);
        assert!(
            message.contains(&format!("`{key}`")) && message.starts_with("test.toml"),
            "{key}: {message}"
        );
    }
    // A syntax error names its line.
    let message = refused("step = 0.05", "step = = 0.05");
    assert!(
        message.contains("test.toml:") && message.contains("not valid TOML"),
        "{message}"
    );
}

/// The shelf shrunk for tests: a lattice of 2 080 cells round the start and goal, the divider
/// moved under the table, a roadmap of 500 samples.
fn small_shelf() -> String {
    SHELF
        .replace("min = [0.2, -0.45, 0.2]", "min = [0.35, -0.3, 0.25]")
        .replace("max = [0.7, 0.45, 0.75]", "max = [0.55, 0.3, 0.4]")
        .replace("center = [0.55, 0.0, 0.25]", "center = [0.55, 0.0, -0.3]")
        .replace("samples = 3000", "samples = 500")
}

#[test]
fn a_spatial_file_is_told_apart_and_solved_as_its_planner_table_says() {
    use covplan::planner::{Space, Status};
    use covplan::scenario::{Problem, is_spatial};

    assert!(is_spatial(SHELF));
    assert!(!is_spatial(include_str!("../scenarios/three-link.toml")));
    let refused = Problem::from_toml(SHELF, "shelf.toml")
        .unwrap_err()
        .to_string();
    assert!(refused.contains("spatial scenario"), "{refused}");

    let SpatialScenario::Seven(mut problem) = load(&small_shelf()).unwrap() else {
        panic!("seven joints");
    };
    let arm = problem.arm;
    for space in [Space::Task, Space::Joint] {
        problem.planning.space = space;
        let solution = problem.solve().unwrap();
        assert!(
            solution.solved && solution.status == Status::Solved,
            "{space:?}"
        );
        let joints: Vec<_> = solution
            .path
            .iter()
            .map(|w| covplan::kinematics::Joints::<7>::from_row_slice(&w.q))
            .collect();
        let (first, last) = (&joints[0], &joints[joints.len() - 1]);
        assert!(twist_between(&arm.pose(first), &problem.start).amax() < 1e-9);
        assert!(twist_between(&arm.pose(last), &problem.goal).amax() < 1e-9);
        let executed = solution.executed_sigma_length.unwrap();
        assert!(executed >= solution.certified_lower);
        assert_eq!(solution.least_found.is_some(), space == Space::Joint);
        let json = serde_json::to_value(&solution).unwrap();
        assert_eq!(json["status"], "solved");
        let text = solution.to_string();
        assert!(text.starts_with("solved ("), "{text}");
    }
    // A limit is an outcome, not an error.
    problem.planning.space = Space::Task;
    problem.planning.limits.max_expansions = Some(3);
    let limited = problem.solve().unwrap();
    assert!(!limited.solved && limited.status == Status::ExpansionLimit);
    assert!(limited.path.is_empty() && limited.stats.expansions <= 3);
}
