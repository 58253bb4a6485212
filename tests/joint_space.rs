//! The joint-space planner: its lattice, its search against Dijkstra (obstacles and limits
//! included), its heuristic's consistency, its exact connection to the goal pose, and its
//! shortened paths against the least motion.

#![cfg(feature = "arm")]

use covplan::collision::{Obstacle, Workspace};
use covplan::kinematics::{Covariance, JointLimits, Joints, PlanarArm, Pose};
use covplan::lattice::{JointLattice, JointLatticeError};
use covplan::metric::{JointMetric, JointNode, JointQuery, SelfMotionDistance};
use covplan::planner::{
    Algorithm, JointPlan, PlanError, PlannerSettings, SettingsFile, Space, plan_joint_space,
};
use covplan::search::{Heuristic, INFINITE_LOOKAHEAD, Lattice, Metric};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn settings(algorithm: Algorithm, steps: u32, shortcut: bool) -> PlannerSettings {
    PlannerSettings {
        algorithm,
        space: Space::Joint,
        joint_steps: steps,
        shortcut,
        ..PlannerSettings::default()
    }
}

/// A pose some configuration of `arm` reaches, drawn at random.
fn reachable_pose<const N: usize>(arm: &PlanarArm<N>, rng: &mut StdRng) -> Pose {
    arm.pose(&Joints::from_fn(|_, _| rng.random_range(-3.0..3.0)))
}

#[test]
fn the_lattice_lists_its_block_wraps_free_joints_and_stops_at_limits() {
    let free = JointLattice::new(8, Joints::from([0.1, 0.2, 0.3]), None).unwrap();
    assert_eq!(free.len(), 512);
    let mut out = Vec::new();
    for index in 0..free.len() {
        let cell = free.state_at(index).unwrap();
        assert_eq!(free.index_of(&cell), Some(index));
        assert_eq!(free.cell_of(&free.joints(cell)), Some(cell));
        out.clear();
        free.successors(&cell, &mut out);
        assert_eq!(out.len(), 26, "every cell of a torus has the whole block");
        for &(next, step) in &out {
            // Each successor is one step `h` away in each joint the offset moves, wrapped.
            let moved = free.joints(next) - free.joints(cell);
            let increment = free.increment(step);
            for joint in 0..3 {
                let d = covplan::kinematics::wrap_angle(moved[joint] - increment[joint]);
                assert!(d.abs() < 1e-12, "{cell:?} -> {next:?}");
            }
        }
    }
    let limits = JointLimits::new([-3.2, -1.0, -3.2], [3.2, 1.0, 3.2]).unwrap();
    let limited = JointLattice::new(8, Joints::from([0.0, 0.0, 0.0]), Some(&limits)).unwrap();
    // Joint 2 takes 0 and ±π/4 only (π/2 > 1): three angles, no wrap.
    assert_eq!(limited.size(), [8, 3, 8]);
    assert!(!limited.wraps(1) && limited.wraps(0));
    for index in 0..limited.len() {
        let cell = limited.state_at(index).unwrap();
        out.clear();
        limited.successors(&cell, &mut out);
        let edge = limited.coords(cell)[1] != 1;
        assert_eq!(out.len(), if edge { 17 } else { 26 });
        for &(next, _) in &out {
            assert!(limits.check(&limited.joints(next)).is_ok());
        }
    }
    assert_eq!(
        limited.joints(limited.anchor()),
        Joints::from([0.0, 0.0, 0.0])
    );
    // Limits beyond (−π, π], or at −π exactly: the lattice stays within the wrapped angles the
    // limits allow, its anchor exact.
    let anchor = Joints::from([-0.3, 0.1234, 0.0]);
    for (lower, upper) in [
        ([-10.0, -std::f64::consts::PI, 0.0], [0.0, 1e300, 0.0]),
        ([-std::f64::consts::PI, -1.0, -3.0], [3.0, 2.0, 0.5]),
    ] {
        let limits = JointLimits::new(lower, upper).unwrap();
        let lattice = JointLattice::new(16, anchor, Some(&limits)).unwrap();
        assert_eq!(lattice.joints(lattice.anchor()), anchor);
        assert!(lattice.size().iter().all(|&n| (1..=16).contains(&n)));
        for index in 0..lattice.len() {
            let cell = lattice.state_at(index).unwrap();
            let q = lattice.joints(cell);
            assert!(
                limits.check(&q).is_ok(),
                "{q:?} outside {lower:?} {upper:?}"
            );
            assert_eq!(lattice.cell_of(&q), Some(cell));
        }
    }
}

#[test]
fn bad_lattices_are_refused_with_the_reason() {
    let q = Joints::from([0.0, 0.0, 0.0]);
    assert_eq!(
        JointLattice::new(3, q, None),
        Err(JointLatticeError::TooFewSteps { steps: 3 })
    );
    assert!(matches!(
        JointLattice::new(16, Joints::from([0.0, f64::NAN, 0.0]), None),
        Err(JointLatticeError::NonFiniteAnchor { joint: 1, .. })
    ));
    let limits = JointLimits::symmetric([3.2, 0.5, 3.2]).unwrap();
    let error = JointLattice::new(16, Joints::from([0.0, 1.0, 0.0]), Some(&limits)).unwrap_err();
    assert!(matches!(
        error,
        JointLatticeError::AnchorOutsideLimits { joint: 1, .. }
    ));
    assert!(error.to_string().contains("joint 2"), "{error}");
    assert!(matches!(
        JointLattice::new(4096, Joints::<4>::zeros(), None),
        Err(JointLatticeError::TooLarge { .. })
    ));
}

/// The arms, limits and obstacles of the comparison with Dijkstra.
fn cases() -> Vec<(PlanarArm<3>, Workspace)> {
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let limited = arm.with_limits(JointLimits::symmetric([3.2, 2.6, 2.6]).unwrap());
    let wall = Obstacle::Box {
        center: [0.0, 1.6],
        size: [0.4, 0.6],
        angle: 0.0,
    };
    let disc = Obstacle::Circle {
        center: [-1.2, -0.8],
        radius: 0.3,
    };
    let cluttered = Workspace::new(vec![wall, disc]).unwrap();
    vec![
        (arm, Workspace::empty()),
        (limited, Workspace::empty()),
        (arm, cluttered.clone()),
        (limited, cluttered.with_self_collision(true)),
    ]
}

#[test]
fn astar_and_lra_find_the_costs_dijkstra_finds_with_obstacles_and_limits() {
    let mut rng = StdRng::seed_from_u64(20);
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let mut compared = 0;
    for (arm, workspace) in cases() {
        for _ in 0..6 {
            let start = Joints::from_fn(|_, _| rng.random_range(-1.2..1.2));
            if arm.check_limits(&start).is_err() || workspace.collision(&arm, &start).is_some() {
                continue;
            }
            let goal = reachable_pose(&arm, &mut rng);
            let plan = |algorithm| {
                plan_joint_space(
                    &arm,
                    &sigma,
                    &workspace,
                    start,
                    &goal,
                    &settings(algorithm, 12, false),
                )
            };
            let optimum = match plan(Algorithm::Dijkstra) {
                Ok(plan) => Some(plan.lattice_cost),
                Err(PlanError::JointSearch(_)) => None,
                Err(error) => panic!("{error}"),
            };
            for algorithm in [
                Algorithm::AStar,
                Algorithm::Lra(1),
                Algorithm::Lra(3),
                Algorithm::Lra(INFINITE_LOOKAHEAD),
            ] {
                let found = plan(algorithm).ok().map(|plan| plan.lattice_cost);
                match (optimum, found) {
                    (Some(a), Some(b)) => assert!((a - b).abs() < 1e-9, "{algorithm}: {a} {b}"),
                    (a, b) => assert_eq!(a.is_some(), b.is_some(), "{algorithm}"),
                }
            }
            compared += 1;
        }
    }
    assert!(compared >= 16, "only {compared} queries compared");
}

/// Checks a plan's motion: it starts at `start`, each step is free of collision and within the
/// limits, it ends at the goal pose within 1e-9, and its cost is its Σ-length.
fn check_motion<const N: usize>(
    plan: &JointPlan<N>,
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    workspace: &Workspace,
    start: &Joints<N>,
    goal: &Pose,
) {
    assert_eq!(plan.joints[0], *start);
    for pair in plan.joints.windows(2) {
        assert!(workspace.collision(arm, &pair[1]).is_none());
        assert!(
            workspace
                .motion_collision(arm, &pair[0], &pair[1])
                .0
                .is_none()
        );
        assert!(arm.check_limits(&pair[1]).is_ok());
    }
    let end = arm.pose(plan.joints.last().unwrap());
    let d = end.difference(goal);
    assert!(
        d.iter().all(|e| e.abs() < 1e-9),
        "ends {end:?}, not at {goal:?}"
    );
    assert!((plan.cost - plan.executed_sigma_length(sigma)).abs() < 1e-9);
    assert!(plan.cost <= plan.lattice_cost + 1e-12);
}

#[test]
fn plans_reach_the_goal_pose_exactly_and_shortcuts_keep_them_free() {
    let mut rng = StdRng::seed_from_u64(21);
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    for (arm, workspace) in cases() {
        for _ in 0..4 {
            let start = Joints::from_fn(|_, _| rng.random_range(-1.2..1.2));
            if arm.check_limits(&start).is_err() || workspace.collision(&arm, &start).is_some() {
                continue;
            }
            let goal = reachable_pose(&arm, &mut rng);
            for shortcut in [false, true] {
                let chosen = settings(Algorithm::Lra(1), 24, shortcut);
                if let Ok(plan) = plan_joint_space(&arm, &sigma, &workspace, start, &goal, &chosen)
                {
                    check_motion(&plan, &arm, &sigma, &workspace, &start, &goal);
                    let least = arm.least_motion(&sigma, &start, &goal).unwrap().length;
                    assert!(
                        plan.cost >= least - 1e-9,
                        "{} below the bound {least}",
                        plan.cost
                    );
                }
            }
        }
    }
}

#[test]
fn without_obstacles_the_shortened_plan_is_the_least_motion() {
    let mut rng = StdRng::seed_from_u64(22);
    let three = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma3 = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let four = PlanarArm::new([1.0, 1.0, 1.0, 1.0]).unwrap();
    let sigma4 = Covariance::from_std_devs([1.0, 0.5, 0.25, 0.125]).unwrap();
    let empty = Workspace::empty();
    for _ in 0..10 {
        let start = Joints::from_fn(|_, _| rng.random_range(-3.0..3.0));
        let goal = reachable_pose(&three, &mut rng);
        let plan = plan_joint_space(
            &three,
            &sigma3,
            &empty,
            start,
            &goal,
            &settings(Algorithm::AStar, 32, true),
        )
        .unwrap();
        let least = three.least_motion(&sigma3, &start, &goal).unwrap().length;
        // Three links: the straight motion to the nearer goal configuration is free, so the end
        // pass finds it from the start.
        assert!(
            (plan.cost - least).abs() < 1e-9,
            "{} against {least}",
            plan.cost
        );
        assert!(plan.lattice_cost >= least - 1e-9);

        let start = Joints::from_fn(|_, _| rng.random_range(-3.0..3.0));
        let goal = reachable_pose(&four, &mut rng);
        let plan = plan_joint_space(
            &four,
            &sigma4,
            &empty,
            start,
            &goal,
            &settings(Algorithm::Lra(1), 32, true),
        )
        .unwrap();
        let least = four.least_motion(&sigma4, &start, &goal).unwrap().length;
        assert!(
            (plan.cost - least).abs() < 1e-9,
            "{} against {least}",
            plan.cost
        );
    }
}

#[test]
fn the_heuristic_is_consistent_and_exact_on_the_free_lattice_for_three_links() {
    let mut rng = StdRng::seed_from_u64(23);
    let empty = Workspace::empty();
    let sigmas = [
        Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap(),
        // Correlated joints: the heuristic falls back to the Σ-norm with exact turns.
        Covariance::new(nalgebra::Matrix3::new(
            1.0, 0.3, 0.1, 0.3, 0.5, 0.05, 0.1, 0.05, 0.2,
        ))
        .unwrap(),
    ];
    for (index, sigma) in sigmas.iter().enumerate() {
        for limits in [None, Some(JointLimits::symmetric([3.2, 2.0, 2.0]).unwrap())] {
            let mut arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
            if let Some(limits) = limits {
                arm = arm.with_limits(limits);
            }
            let lattice =
                JointLattice::new(10, Joints::from([0.0, 0.5, -0.5]), arm.limits()).unwrap();
            // A goal off the lattice, and one whose configuration has its second joint on a
            // lattice angle (three cells are then within a step of it in that joint).
            let h = lattice.step();
            let on_lattice = lattice.joints(lattice.cell([3, 1, 2]).unwrap());
            for goal in [
                arm.pose(&Joints::from([2.0, -1.2, 0.7])),
                arm.pose(&(on_lattice + Joints::from([0.5 * h, 0.0, 0.3 * h]))),
            ] {
                let query = JointQuery::new(&lattice, &arm, sigma, goal).unwrap();
                let mut metric = JointMetric::new(query, &empty);
                let mut heuristic = SelfMotionDistance::new(query);
                assert!(heuristic.targets() > 0);
                let mut out = Vec::new();
                for _ in 0..400 {
                    let cell = lattice
                        .state_at(rng.random_range(0..lattice.len()))
                        .unwrap();
                    let here = heuristic.estimate(&JointNode::Cell(cell));
                    out.clear();
                    query.successors(&JointNode::Cell(cell), &mut out);
                    for &(next, edge) in &out {
                        let cost = metric.cost(&JointNode::Cell(cell), &next, edge).unwrap();
                        assert!(
                            (metric.estimate(&JointNode::Cell(cell), &next, edge) - cost).abs()
                                < 1e-12
                        );
                        let there = heuristic.estimate(&next);
                        assert!(
                            here <= cost + there + 1e-9,
                            "h({cell:?}) = {here} > {cost} + {there}"
                        );
                    }
                }
                if index == 0 {
                    // With a diagonal Σ the heuristic is the exact cost to go on the free lattice:
                    // A* expands only states on an optimal path and ties.
                    let start = lattice.anchor();
                    let h = heuristic.estimate(&JointNode::Cell(start));
                    let optimum = covplan::search::Dijkstra::new(&query, &mut metric)
                        .search(
                            &JointNode::Cell(start),
                            covplan::search::GoalState(JointNode::Goal),
                        )
                        .unwrap()
                        .cost;
                    assert!(
                        (h - optimum).abs() < 1e-9,
                        "h {h} against the optimum {optimum}"
                    );
                }
                // At every cell that connects, the heuristic is at most the connection's cost.
                for index in 0..lattice.len() {
                    let cell = lattice.state_at(index).unwrap();
                    if let Some(end) = query.connection(cell) {
                        let cost = sigma.norm(&(end - lattice.joints(cell)));
                        let h = heuristic.estimate(&JointNode::Cell(cell));
                        assert!(h <= cost + 1e-9, "h({cell:?}) = {h} > connection {cost}");
                    }
                }
            }
        }
    }
}

#[test]
fn bad_queries_say_what_is_wrong() {
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let wall = Obstacle::Circle {
        center: [2.4, 0.0],
        radius: 0.2,
    };
    let workspace = Workspace::new(vec![wall]).unwrap();
    let chosen = settings(Algorithm::AStar, 16, true);
    let stretched = Joints::from([0.0, 0.0, 0.0]);
    let goal = Pose::new(0.0, 1.5, 0.0);
    let colliding = plan_joint_space(&arm, &sigma, &workspace, stretched, &goal, &chosen);
    assert!(matches!(colliding, Err(PlanError::Start { .. })));
    let far = Pose::new(5.0, 0.0, 0.0);
    let unreachable = plan_joint_space(&arm, &sigma, &Workspace::empty(), stretched, &far, &chosen);
    assert!(unreachable.unwrap_err().to_string().contains("reach"));
    let coarse = PlannerSettings {
        joint_steps: 2,
        ..chosen
    };
    let refused = plan_joint_space(&arm, &sigma, &Workspace::empty(), stretched, &goal, &coarse);
    assert!(refused.unwrap_err().to_string().contains("joint_steps"));
    let two = PlanarArm::new([1.0, 1.0]).unwrap();
    let sigma2 = Covariance::from_std_devs([1.0, 0.5]).unwrap();
    let short = plan_joint_space(
        &two,
        &sigma2,
        &Workspace::empty(),
        Joints::from([0.0, 0.5]),
        &Pose::new(0.0, 1.5, 1.0),
        &chosen,
    );
    assert!(matches!(short, Err(PlanError::Kinematics(_))), "{short:?}");
    let nan = Joints::from([0.0, f64::NAN, 0.0]);
    let refused = plan_joint_space(&arm, &sigma, &Workspace::empty(), nan, &goal, &chosen);
    assert!(refused.unwrap_err().to_string().contains("joint 2"));
    let limited = arm.with_limits(JointLimits::symmetric([3.2, 0.5, 3.2]).unwrap());
    let bent = Joints::from([0.0, 1.0, 0.0]);
    let outside = plan_joint_space(&limited, &sigma, &Workspace::empty(), bent, &goal, &chosen);
    assert!(
        matches!(outside, Err(PlanError::Start { .. })),
        "{outside:?}"
    );
}

#[test]
fn joint_space_settings_are_read_checked_and_written_back() {
    let mut chosen = PlannerSettings::default();
    let file = SettingsFile {
        space: Some("joint".into()),
        joint_steps: Some(48),
        shortcut: Some(false),
        ..SettingsFile::default()
    };
    chosen.apply(&file).unwrap();
    assert_eq!(
        (chosen.space, chosen.joint_steps, chosen.shortcut),
        (Space::Joint, 48, false)
    );
    assert_eq!(
        PlannerSettings::try_from(SettingsFile::from(chosen)),
        Ok(chosen)
    );
    assert!(chosen.to_string().contains("joint space (48 steps a turn)"));
    for (bad, key) in [
        (
            SettingsFile {
                joint_steps: Some(3),
                ..SettingsFile::default()
            },
            "joint_steps",
        ),
        (
            SettingsFile {
                space: Some("configuration".into()),
                ..SettingsFile::default()
            },
            "space",
        ),
        (
            SettingsFile {
                heuristic: Some("straight-line".into()),
                ..SettingsFile::default()
            },
            "heuristic",
        ),
    ] {
        let before = chosen;
        assert_eq!(chosen.apply(&bad).unwrap_err().key(), key);
        assert_eq!(chosen, before, "a refused setting changes nothing");
    }
}

#[cfg(feature = "scenario")]
#[test]
fn a_scenario_file_plans_in_joint_space() {
    let mut text = std::fs::read_to_string("scenarios/narrow-passage.toml").unwrap();
    text = text.replace(
        "[lattice]",
        "[planner]\nspace = \"joint\"\nalgorithm = \"lra\"\n\n[lattice]",
    );
    let problem =
        covplan::scenario::Problem::from_toml(&text, "narrow passage, joint space").unwrap();
    let solution = problem.solve(false).unwrap();
    let plan = &solution.plan;
    assert!(plan.solved);
    let (executed, least) = (
        plan.executed_sigma_length.unwrap(),
        plan.least_sigma_length.unwrap(),
    );
    assert!((plan.cost.unwrap() - executed).abs() < 1e-9);
    assert!(executed >= least - 1e-9);
    let last = plan.path.last().unwrap();
    let goal = problem.goal();
    assert!((last.x - goal.x).abs() < 1e-9 && (last.y - goal.y).abs() < 1e-9);
    assert!(plan.snapped_goal.is_none());
}

#[test]
fn anytime_plans_improve_and_end_no_longer_than_the_finest_lattice() {
    let mut rng = StdRng::seed_from_u64(23);
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let (mut direct, mut refined) = (0, 0);
    for (arm, workspace) in cases() {
        for _ in 0..16 {
            let start = Joints::from_fn(|_, _| rng.random_range(-1.2..1.2));
            if arm.check_limits(&start).is_err() || workspace.collision(&arm, &start).is_some() {
                continue;
            }
            let goal = reachable_pose(&arm, &mut rng);
            let finest = settings(Algorithm::Lra(1), 16, true);
            let anytime = PlannerSettings {
                anytime: true,
                ..finest
            };
            let single = plan_joint_space(&arm, &sigma, &workspace, start, &goal, &finest);
            let plan = match plan_joint_space(&arm, &sigma, &workspace, start, &goal, &anytime) {
                Ok(plan) => plan,
                Err(error) => {
                    // Failing, it fails as the finest lattice alone does (with more work done).
                    match (&error, &single) {
                        (PlanError::JointSearch(a), Err(PlanError::JointSearch(b))) => {
                            let kind = std::mem::discriminant;
                            assert_eq!(kind(a), kind(b), "{a} against {b}");
                        }
                        (a, Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                        (a, Ok(_)) => panic!("{a}, where the finest lattice alone found a path"),
                    }
                    continue;
                }
            };
            check_motion(&plan, &arm, &sigma, &workspace, &start, &goal);
            let least = arm.least_motion(&sigma, &start, &goal).unwrap();
            assert!(plan.cost >= least.lower - 1e-9);
            if let Ok(single) = single {
                assert!(
                    plan.cost <= single.cost + 1e-12,
                    "{} > {}",
                    plan.cost,
                    single.cost
                );
            }
            let improvements = &plan.improvements;
            assert!((improvements.last().unwrap().cost - plan.cost).abs() < 1e-15);
            for pair in improvements.windows(2) {
                assert!(pair[1].cost < pair[0].cost && pair[1].elapsed >= pair[0].elapsed);
            }
            if improvements[0].joint_steps.is_none() {
                // The straight motion to the nearest goal configuration: nothing is shorter.
                assert_eq!(improvements.len(), 1);
                assert!((plan.cost - least.length).abs() < 1e-9);
                direct += 1;
            } else {
                refined += 1;
            }
        }
    }
    assert!(
        direct >= 5 && refined >= 4,
        "{direct} direct, {refined} refined"
    );
}

#[test]
fn an_anytime_plan_out_of_time_says_so_and_anytime_needs_joint_space() {
    let (arm, workspace) = cases().swap_remove(2);
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let start = Joints::from([0.3, 0.2, -0.4]);
    assert!(workspace.collision(&arm, &start).is_none());
    // Behind the wall: the straight motion collides, so a lattice must be searched.
    let goal = Pose::new(-0.2, 1.9, 1.5);
    let mut chosen = PlannerSettings {
        anytime: true,
        ..settings(Algorithm::AStar, 64, true)
    };
    chosen.limits.time_limit = Some(std::time::Duration::from_nanos(1));
    match plan_joint_space(&arm, &sigma, &workspace, start, &goal, &chosen) {
        Err(PlanError::JointSearch(covplan::search::SearchError::TimeLimit { .. })) => {}
        other => panic!("expected the time limit, got {other:?}"),
    }
    let task = PlannerSettings {
        anytime: true,
        ..PlannerSettings::default()
    };
    let error = task.check(3).unwrap_err();
    assert_eq!(error.key(), "anytime");
}
