//! What a new user met when trying covplan from its README, each now with the behaviour they
//! should have met: refusals that say why, notices of what was changed, messages in the units
//! the user wrote, and errors where there were silent wrong answers.

#![cfg(feature = "scenario")]
#![allow(
    clippy::float_cmp,
    reason = "values read from a file come back exactly as written"
)]

use std::f64::consts::FRAC_PI_2;
use std::time::Duration;

use covplan::kinematics::{
    Contact, Covariance, IkSettings, JointLimits, Joints, KinematicsError, PlanarArm, Pose,
    Unusable,
};
use covplan::lattice::Se2Lattice;
use covplan::metric::{ArmNodes, IkPolicy, inverse_pullback, submersion};
use covplan::planner::Status;
use covplan::planner::{ArmPlanner, PlanError, PlannerSettings, time_limit};
use covplan::scenario::{Problem, ScenarioError, SolveError};
use covplan::search::{AStar, CarriedCost, FnLattice, LraStar, SearchError, Zero, dijkstra_fn};
use covplan::uncertainty::{NoiseModel, compare_paths};

const THREE_LINK: &str = include_str!("../scenarios/three-link.toml");

/// The 3-link scenario with `from` replaced by `to` (each must occur once).
fn three_link_with(from: &str, to: &str) -> String {
    assert_eq!(THREE_LINK.matches(from).count(), 1, "{from}");
    THREE_LINK.replace(from, to)
}

#[test]
fn an_arm_of_two_links_is_refused_up_front_with_the_reason() {
    let arm = PlanarArm::new([1.0, 0.8]).unwrap();
    let sigma = Covariance::diagonal([0.01, 0.01]).unwrap();
    let lattice = Se2Lattice::covering(0.1, 4, [1.0, 0.5], [-1.8, 1.8], [-1.8, 1.8]).unwrap();
    let policy = IkPolicy::Canonical {
        reference: Joints::from([0.0, 1.0]),
    };
    let refused = ArmNodes::new(arm, sigma, lattice, policy, IkSettings::default()).unwrap_err();
    assert_eq!(refused, KinematicsError::TooFewLinksToPlan { links: 2 });
    let message = refused.to_string();
    assert!(
        message.contains("heading") && message.contains("at least 3 links"),
        "{message}"
    );
    assert!(!message.contains("singular value"), "{message}");

    assert!(matches!(
        ArmPlanner::new([1.0, 0.8], [0.01, 0.01]),
        Err(PlanError::Kinematics(KinematicsError::TooFewLinksToPlan {
            links: 2
        }))
    ));

    let file = three_link_with("links = [1.0, 0.8, 0.6]", "links = [1.0, 0.8]")
        .replace(
            "posture = [0.0, 57.29577951308232, 0.0]",
            "posture = [0.0, 57.3]",
        )
        .replace("std_devs = [1.0, 0.5, 0.25]", "std_devs = [1.0, 0.5]");
    let error = Problem::from_toml(&file, "two.toml")
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("arm.links") && error.contains("3 to 8 links"),
        "{error}"
    );
}

#[test]
fn a_numerically_singular_gram_matrix_has_no_tensor() {
    let sigma2 = Covariance::diagonal([0.04, 0.01]).unwrap();
    let two = PlanarArm::new([1.0, 0.8]).unwrap();
    for q in [[0.3, 0.7], [-1.1, 2.0], [2.5, -0.4]] {
        let jacobian = two.jacobian(&Joints::from(q));
        assert_eq!(inverse_pullback(&jacobian, &sigma2), None, "{q:?}");
        assert_eq!(submersion(&jacobian, &sigma2), None, "{q:?}");
    }
    let three = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma3 = Covariance::diagonal([0.04, 0.01, 0.0025]).unwrap();
    // All but straight: σ_min(J) of order 1e-9.
    let jacobian = three.jacobian(&Joints::from([0.3, 1e-9, -1e-9]));
    assert_eq!(inverse_pullback(&jacobian, &sigma3), None);
    assert_eq!(submersion(&jacobian, &sigma3), None);
    // A well-conditioned configuration keeps its tensors, with moderate entries.
    let jacobian = three.jacobian(&Joints::from([0.3, 1.0, -0.8]));
    let m = inverse_pullback(&jacobian, &sigma3).unwrap();
    assert!(m.iter().all(|v| v.is_finite() && v.abs() < 1e3), "{m}");
    assert!(submersion(&jacobian, &sigma3).is_some());
}

#[test]
fn a_lattice_too_coarse_to_separate_start_and_goal_is_refused() {
    let file = three_link_with("resolution = 0.1", "resolution = 1e12");
    let problem = Problem::from_toml(&file, "coarse.toml").unwrap();
    let error = problem.solve(false).unwrap_err();
    assert!(
        matches!(
            error,
            SolveError::Plan(PlanError::LatticeTooCoarse { headings: 4, .. })
        ),
        "{error}"
    );
    assert!(error.to_string().contains("too coarse"), "{error}");

    let planner = ArmPlanner::new([1.0, 0.8, 0.6], [1.0, 0.25, 0.0625])
        .unwrap()
        .resolution(1e12);
    let refused = planner.plan(
        Pose::new(1.2, 1.0, FRAC_PI_2),
        Pose::new(-1.2, 1.0, FRAC_PI_2),
    );
    assert!(matches!(refused, Err(PlanError::LatticeTooCoarse { .. })));
}

#[test]
fn a_goal_off_the_lattice_is_announced_in_text_and_json() {
    let file = three_link_with("x = -1.2", "x = -1.23");
    let solution = Problem::from_toml(&file, "snap.toml")
        .unwrap()
        .solve(false)
        .unwrap();
    assert_eq!(solution.plan.status, Status::Solved);
    let snapped = solution.plan.snapped_goal.expect("the goal was snapped");
    assert_eq!(snapped.given, [-1.23, 1.0, 90.0]);
    assert!((snapped.planned[0] + 1.2).abs() < 1e-9 && (snapped.distance - 0.03).abs() < 1e-9);
    assert!(snapped.to_string().contains("not a lattice point"));
    let json = serde_json::to_value(&solution).unwrap();
    assert_eq!(json["snapped_goal"]["given"][0], -1.23);

    let exact = Problem::from_toml(THREE_LINK, "exact.toml")
        .unwrap()
        .solve(false)
        .unwrap();
    assert!(exact.plan.snapped_goal.is_none());
    assert!(serde_json::to_value(&exact).unwrap()["snapped_goal"].is_null());

    let plan = ArmPlanner::new([1.0, 0.8, 0.6], [1.0, 0.25, 0.0625])
        .unwrap()
        .resolution(0.1)
        .posture([0.0, 1.0, 0.0])
        .plan(Pose::new(1.2, 1.0, FRAC_PI_2), Pose::new(-1.23, 1.0, 1.6))
        .unwrap();
    let snapped = plan.snapped_goal.expect("the goal was snapped");
    assert!((snapped.turn_degrees - (FRAC_PI_2 - 1.6).to_degrees()).abs() < 1e-9);
    assert!(plan.to_string().contains("not a lattice point"), "{plan}");
}

#[test]
fn messages_count_joints_from_one_and_speak_degrees() {
    let outside = Unusable::OutsideJointLimits {
        joint: 0,
        angle: 1.0,
        lower: -0.5,
        upper: 0.5,
    }
    .to_string();
    assert!(
        outside.contains("joint 1 ") && outside.contains("57.296°") && outside.contains("28.648°"),
        "{outside}"
    );
    let contact = Contact::Obstacle {
        link: 0,
        obstacle: 2,
    }
    .to_string();
    assert!(
        contact.contains("link 1 ") && contact.contains("obstacle 3"),
        "{contact}"
    );
    let limits = JointLimits::new([0.5, -1.0], [0.2, 1.0])
        .unwrap_err()
        .to_string();
    assert!(limits.contains("joint 1 "), "{limits}");

    // A start pose out of reach is shown as written, heading in degrees.
    let file = three_link_with("x = 1.2", "x = 3.2");
    let error = Problem::from_toml(&file, "far.toml")
        .unwrap()
        .solve(false)
        .unwrap_err()
        .to_string();
    assert!(error.contains("(3.2000, 1.0000, 90.0000°)"), "{error}");
    assert!(!error.contains("rad"), "{error}");
}

#[test]
fn an_unusable_snapped_goal_is_reported_as_written_and_as_planned() {
    // Joint limits that forbid the goal's configuration; the goal is off the lattice.
    let file = three_link_with("x = -1.2", "x = -1.23").replace(
        "[sigma]",
        "limits = [[0, 90], [-180, 180], [-180, 180]]\n\n[sigma]",
    );
    let error = Problem::from_toml(&file, "limited.toml")
        .unwrap()
        .solve(false)
        .unwrap_err();
    let message = error.to_string();
    assert!(
        matches!(error, SolveError::Plan(PlanError::Goal { .. })),
        "{message}"
    );
    assert!(
        message.contains("(-1.2300, 1.0000, 90.0000°)")
            && message.contains("(-1.2000, 1.0000, 90.0000°)"),
        "{message}"
    );
}

#[test]
fn a_tiny_time_limit_is_a_nanosecond_not_an_error() {
    assert_eq!(time_limit(1e-10), Ok(Duration::from_nanos(1)));
    assert_eq!(time_limit(2.5), Ok(Duration::from_millis(2500)));
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(time_limit(bad).is_err(), "{bad}");
    }
    let file = three_link_with(
        "headings = 4",
        "headings = 4\n\n[planner]\ntime_limit = 1e-10",
    );
    let problem = Problem::from_toml(&file, "tiny.toml").unwrap();
    assert_eq!(
        problem.planning.limits.time_limit,
        Some(Duration::from_nanos(1))
    );
}

#[test]
fn a_huge_scenario_file_is_refused_before_it_is_read() {
    let huge = format!("{THREE_LINK}\n{}", "# padding\n".repeat(200_000));
    let error = Problem::from_toml(&huge, "huge.toml").unwrap_err();
    assert!(matches!(error, ScenarioError::TooLarge { .. }), "{error}");
    let path = std::env::temp_dir().join(format!("covplan-huge-{}.toml", std::process::id()));
    std::fs::write(&path, &huge).unwrap();
    let loaded = Problem::load(&path);
    std::fs::remove_file(&path).unwrap();
    assert!(matches!(loaded, Err(ScenarioError::TooLarge { .. })));
    // A device reports a size of 0; it is read no further than the cap.
    #[cfg(unix)]
    assert!(matches!(
        Problem::load("/dev/zero"),
        Err(ScenarioError::TooLarge { .. })
    ));
}

#[test]
fn tiny_numbers_in_messages_are_short() {
    let file = three_link_with("resolution = 0.1", "resolution = 1e-300");
    let error = Problem::from_toml(&file, "fine.toml")
        .unwrap_err()
        .to_string();
    assert!(error.contains("1e-300") && error.len() < 300, "{error}");
    let file = three_link_with(
        "std_devs = [1.0, 0.5, 0.25]",
        "std_devs = [1.0, 0.5, -1e-200]",
    );
    let error = Problem::from_toml(&file, "sigma.toml")
        .unwrap_err()
        .to_string();
    assert!(error.len() < 300, "{error}");
}

#[test]
fn a_path_cost_that_overflows_is_an_error_not_no_path() {
    // 0 → 1 → 2 with edges of 1e308 each: the second sum is infinite.
    let successors = |&n: &u32| -> Vec<(u32, f64)> {
        if n < 2 {
            vec![(n + 1, 1e308)]
        } else {
            Vec::new()
        }
    };
    let is_overflow =
        |e: &SearchError<u32>| matches!(e, SearchError::CostOverflow { from: 1, to: 2, .. });
    let dijkstra = dijkstra_fn(&0, successors, |&n| n == 2).unwrap_err();
    assert!(is_overflow(&dijkstra), "{dijkstra}");
    assert!(dijkstra.to_string().contains("overflows"), "{dijkstra}");
    let lattice = FnLattice::new(successors);
    let astar = AStar::new(&lattice, CarriedCost, Zero)
        .search(&0, |&n: &u32| n == 2)
        .unwrap_err();
    assert!(is_overflow(&astar), "{astar}");
    let lra = LraStar::new(&lattice, CarriedCost, Zero)
        .search(&0, |&n: &u32| n == 2)
        .unwrap_err();
    assert!(matches!(lra, SearchError::CostOverflow { .. }), "{lra}");
    assert!(lra.stats().is_some());
}

#[test]
fn monte_carlo_reports_the_position_block_and_the_heading_apart() {
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma = Covariance::diagonal([0.04, 0.01, 0.0025]).unwrap();
    let path: Vec<Joints<3>> = (0..5)
        .map(|i| Joints::from([0.1 * f64::from(i), 1.0, -0.5]))
        .collect();
    let model = NoiseModel::RateIndependent { kappa: 1e-4 };
    let comparison = compare_paths(&arm, &sigma, &path, &path, model, 50, 10, 1).unwrap();
    // An independent first-order spread: the Jacobian by central differences of the pose.
    let q = path[4];
    let h = 1e-6;
    let mut jacobian = nalgebra::Matrix3::<f64>::zeros();
    for j in 0..3 {
        let mut step = Joints::<3>::zeros();
        step[j] = h;
        let (plus, minus) = (arm.pose(&(q + step)), arm.pose(&(q - step)));
        jacobian[(0, j)] = (plus.x - minus.x) / (2.0 * h);
        jacobian[(1, j)] = (plus.y - minus.y) / (2.0 * h);
        jacobian[(2, j)] = (plus.phi - minus.phi) / (2.0 * h);
    }
    let c = jacobian * sigma.matrix() * jacobian.transpose();
    for spread in comparison.final_spread {
        assert!((spread.position_trace - (c[(0, 0)] + c[(1, 1)])).abs() < 1e-8);
        assert!((spread.heading_variance - c[(2, 2)]).abs() < 1e-8);
        // The heading term is in rad², the position block in m²: both count, apart.
        assert!(spread.heading_variance > 0.0 && spread.position_trace > spread.heading_variance);
    }
}

#[test]
fn the_planner_and_a_scenario_file_report_one_result() {
    let solution = Problem::from_toml(THREE_LINK, "three.toml")
        .unwrap()
        .solve(false)
        .unwrap();
    let report = ArmPlanner::new([1.0, 0.8, 0.6], [1.0, 0.25, 0.0625])
        .unwrap()
        .resolution(0.1)
        .bounds([-2.4, 2.4], [-2.4, 2.4])
        .posture([0.0, 1.0, 0.0])
        .plan_report(
            Pose::new(1.2, 1.0, FRAC_PI_2),
            Pose::new(-1.2, 1.0, FRAC_PI_2),
        )
        .unwrap();
    let plan = &solution.plan;
    assert_eq!((report.status, report.cost), (plan.status, plan.cost));
    assert_eq!(report.path, plan.path);
    assert_eq!(
        (report.start_cell, report.goal_cell),
        (plan.start_cell, plan.goal_cell)
    );
    assert_eq!(report.stats.expansions, plan.stats.expansions);
    // The same work, counted over the search alike.
    let work = |s: &covplan::metric::ArmStats| {
        (s.metric.node_computations, s.ik_calls, s.collision_checks)
    };
    assert_eq!(work(&report.arm_stats), work(&plan.arm_stats));
    assert!(report.arm_stats.metric.node_computations > 0);
    let text = report.to_string();
    assert!(text.starts_with("solved: cost 2.6516"), "{text}");
    assert!(text.contains("(1.2000, 1.0000, 90.0000°)"), "{text}");

    // A limit is a report with its status, not an error.
    let limited = ArmPlanner::new([1.0, 0.8, 0.6], [1.0, 0.25, 0.0625])
        .unwrap()
        .resolution(0.1)
        .settings(PlannerSettings {
            limits: covplan::search::Limits {
                max_expansions: Some(3),
                time_limit: None,
            },
            ..PlannerSettings::default()
        })
        .plan_report(
            Pose::new(1.2, 1.0, FRAC_PI_2),
            Pose::new(-1.2, 1.0, FRAC_PI_2),
        )
        .unwrap();
    assert_eq!(limited.status, Status::ExpansionLimit);
    assert!(!limited.solved && limited.path.is_empty() && limited.stats.expansions == 3);
}
