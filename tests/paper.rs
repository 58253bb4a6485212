//! The paper's experiment (`covplan::paper`, run by the `paper` example): the acceptance checks
//! of the reproduction, and the path measures on hand-built paths.

#![cfg(feature = "arm")]

use std::f64::consts::FRAC_PI_2;

use covplan::kinematics::{IkSettings, Joints, PlanarArm, Pose};
use covplan::lattice::{Se2Cell, Se2Lattice};
use covplan::metric::{ArmMetric, ArmNodes, EdgeCost, IkPolicy};
use covplan::paper::{Comparison, Planner, Scenario, compare};
use covplan::planner::{ArmPlan, PathMeasures};
use covplan::search::Stats;

/// Checks what must hold for every scenario: each planner's path exists, Covariant A\*'s
/// measured cost is its own (same table, same rule), and no other path is cheaper under it.
fn check<const N: usize>(scenario: &Scenario<N>) -> Comparison<N> {
    let comparison = compare(scenario).unwrap();
    let planners: Vec<Planner> = comparison.results.iter().map(|r| r.0).collect();
    assert_eq!(planners, Planner::ALL);
    let (_, covariant, measured) = &comparison.results[0];
    let optimum = measured.covariant_cost.unwrap();
    assert!(
        (optimum - covariant.cost).abs() <= 1e-9 * optimum,
        "{}: measured {optimum}, planned {}",
        scenario.name,
        covariant.cost
    );
    for (planner, plan, measures) in &comparison.results[1..] {
        if *planner == Planner::Euclidean {
            // Same canonical table: its path is one Covariant A* could have taken.
            assert!(measures.covariant_cost.is_some(), "{}", scenario.name);
        }
        // A path with an edge the canonical table rejects costs +∞ there.
        let cost = measures.covariant_cost.unwrap_or(f64::INFINITY);
        assert!(
            optimum <= cost + 1e-9,
            "{}: Covariant A* {optimum} > {} {cost}",
            scenario.name,
            planner.label()
        );
        assert_eq!(plan.cells.first(), covariant.cells.first());
        assert_eq!(plan.cells.last(), covariant.cells.last());
        assert_eq!(plan.joints.len(), plan.cells.len());
    }
    comparison
}

/// Checks the joint-space plan: it starts at the start configuration, ends at the goal pose,
/// and without obstacles its shortened motion is the least motion, below every task-space
/// planner's executed motion.
fn check_joint_space<const N: usize>(scenario: &Scenario<N>, comparison: &Comparison<N>) {
    let plan = &comparison.joint_space;
    assert_eq!(plan.joints[0], comparison.start_joints);
    let end = scenario.arm.pose(plan.joints.last().unwrap());
    let goal = comparison.goal;
    assert!(
        (end.x - goal.x).hypot(end.y - goal.y) < 1e-9,
        "{}",
        scenario.name
    );
    let executed = plan.executed_sigma_length(&scenario.sigma);
    assert!(
        (executed - comparison.least_sigma_length).abs() < 1e-9,
        "{}: {executed} against the least {}",
        scenario.name,
        comparison.least_sigma_length
    );
    for (planner, _, measures) in &comparison.results {
        assert!(
            executed <= measures.executed_sigma_length + 1e-9,
            "{}: {}",
            scenario.name,
            planner.label()
        );
    }
}

#[test]
fn covariant_astar_is_cheapest_under_its_own_measure_on_the_papers_arms() {
    for limited in [false, true] {
        for scenario in [Scenario::arm1(limited), Scenario::arm2(limited)] {
            let scenario = scenario.unwrap();
            let comparison = check(&scenario);
            check_joint_space(&scenario, &comparison);
        }
    }
}

#[test]
#[expect(clippy::float_cmp, reason = "bounds are set, not computed")]
fn weighted_covariant_astar_stays_within_its_reported_bound() {
    for scenario in [Scenario::arm1(false), Scenario::arm2(true)] {
        let scenario = scenario.unwrap();
        let comparison = compare(&scenario).unwrap();
        let find = |wanted: Planner| {
            let i = Planner::ALL.iter().position(|&p| p == wanted).unwrap();
            (&comparison.results[i], comparison.bounds[i])
        };
        let ((_, optimal, _), optimal_bound) = find(Planner::Covariant);
        let ((_, weighted, measures), weighted_bound) = find(Planner::CovariantWeighted);
        assert_eq!(optimal_bound, 1.0, "{}", scenario.name);
        assert_eq!(weighted_bound, Planner::WEIGHT, "{}", scenario.name);
        // Same canonical table and rule: its cost on the common scale is its own.
        let measured = measures.covariant_cost.unwrap();
        assert!((measured - weighted.cost).abs() <= 1e-9 * measured);
        assert!(
            optimal.cost <= weighted.cost + 1e-9
                && weighted.cost <= Planner::WEIGHT * optimal.cost + 1e-9,
            "{}: {} against the optimum {}",
            scenario.name,
            weighted.cost,
            optimal.cost
        );
        // The replica's heuristic is inadmissible and its costs route-dependent: nothing proven.
        let (_, replica_bound) = find(Planner::Replica);
        assert_eq!(replica_bound, f64::INFINITY);
    }
}

#[test]
fn three_link_lattice_cost_lies_between_the_geodesic_and_ten_percent_above() {
    let scenario = Scenario::three_link().unwrap();
    let comparison = check(&scenario);
    check_joint_space(&scenario, &comparison);
    let geodesic = comparison.geodesic.unwrap();
    let lattice = comparison.results[0].2.covariant_cost.unwrap();
    assert!(
        geodesic <= lattice && lattice <= 1.1 * geodesic,
        "{lattice} not in [{geodesic}, {}]",
        1.1 * geodesic
    );
}

#[test]
fn joint_limits_bind_only_the_replica_on_arm_one() {
    let widest = |limited: bool| {
        let comparison = compare(&Scenario::arm1(limited).unwrap()).unwrap();
        comparison
            .results
            .iter()
            .map(|(planner, plan, _)| {
                let bend = plan
                    .joints
                    .iter()
                    .map(|q| q[1].abs().max(q[2].abs()).max(q[3].abs()))
                    .fold(0.0, f64::max);
                (*planner, bend.to_degrees())
            })
            .collect::<Vec<_>>()
    };
    // Without limits the seeded configurations (the replica's, the seeded Euclidean baseline's)
    // bend a joint past 160°; the canonical planners' do not, so the limits change only the
    // seeded paths.
    for (planner, degrees) in widest(false) {
        assert_eq!(
            degrees > 160.0,
            matches!(planner, Planner::Replica | Planner::EuclideanSeeded),
            "{planner:?}: {degrees:.1}°"
        );
    }
    for (planner, degrees) in widest(true) {
        assert!(
            degrees <= 160.0 + 1e-9,
            "{planner:?}: {degrees:.1}° with limits"
        );
    }
}

#[test]
fn replica_configurations_are_chained_from_the_start() {
    let scenario = Scenario::arm1(false).unwrap();
    let comparison = compare(&scenario).unwrap();
    let (planner, plan, _) = &comparison.results[1];
    assert_eq!(*planner, Planner::Replica);
    assert_eq!(plan.joints[0], comparison.start_joints);
    for (i, q) in plan.joints.iter().enumerate() {
        let pose = scenario.arm.pose(q);
        let target = plan.poses[i];
        assert!((pose.x - target.x).hypot(pose.y - target.y) < 1e-9);
    }
    // The replayed configurations are the search's: its left-point cost, re-priced on them,
    // is the cost it reported (re-openings included).
    let replayed: f64 = plan
        .joints
        .windows(2)
        .zip(plan.poses.windows(2))
        .map(|(q, p)| {
            let m =
                covplan::metric::inverse_pullback(&scenario.arm.jacobian(&q[0]), &scenario.sigma)
                    .unwrap();
            covplan::metric::tensor_length(&m, &p[0].difference(&p[1]))
        })
        .sum();
    assert!(
        (replayed - plan.cost).abs() < 1e-9 * plan.cost,
        "{replayed} vs {}",
        plan.cost
    );
    assert!(
        plan.stats.reopened > 0,
        "the inadmissible heuristic re-opens states"
    );
}

/// A 3-link plan through `coords` on a small lattice, with canonical configurations.
fn hand_plan(nodes: &ArmNodes<3>, coords: &[[u32; 3]]) -> ArmPlan<3> {
    let cells: Vec<Se2Cell> = coords
        .iter()
        .map(|&c| nodes.lattice().cell(c).unwrap())
        .collect();
    ArmPlan {
        poses: cells.iter().map(|&c| nodes.lattice().pose(c)).collect(),
        joints: cells.iter().map(|&c| nodes.node(c).unwrap().q).collect(),
        cells,
        cost: 0.0,
        stats: Stats::default(),
        arm_stats: covplan::metric::ArmStats::default(),
        snapped_goal: None,
    }
}

#[test]
fn path_measures_count_turns_and_lengths() {
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma = covplan::kinematics::Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let start = Pose::new(1.2, 1.0, FRAC_PI_2);
    let reference = arm
        .solve_canonical(
            &start,
            &Joints::from([0.0, 1.0, 0.0]),
            &sigma,
            &IkSettings::default(),
        )
        .unwrap();
    let lattice = Se2Lattice::covering(0.1, 4, [1.2, 1.0], [0.8, 1.3], [0.8, 1.3]).unwrap();
    let nodes = ArmNodes::new(
        arm,
        sigma,
        lattice,
        IkPolicy::Canonical { reference },
        IkSettings::default(),
    )
    .unwrap();
    let mut reference_metric = ArmMetric::new(&nodes, EdgeCost::default()).unwrap();
    let at = |pose: Pose| {
        nodes
            .lattice()
            .coords(nodes.lattice().cell_at(&pose).unwrap())
    };
    let [i, j, k] = at(start);

    // Straight along −x, then a diagonal step, then a turn in place by −90°.
    let plan = hand_plan(
        &nodes,
        &[
            [i, j, k],
            [i - 1, j, k],
            [i - 2, j, k],
            [i - 3, j + 1, k],
            [i - 3, j + 1, (k + 3) % 4],
        ],
    );
    let measures = PathMeasures::of(&plan, &mut reference_metric);
    assert_eq!(measures.edges, 4);
    assert_eq!(measures.heading_changes, 1);
    assert!((measures.total_turning - FRAC_PI_2).abs() < 1e-12);
    assert_eq!(
        measures.direction_changes, 1,
        "−x then diagonal; the turn in place does not move"
    );
    let expected_length = 0.2 + 0.1 * 2_f64.sqrt() + FRAC_PI_2;
    assert!((measures.euclidean_length - expected_length).abs() < 1e-12);
    let chord: f64 = plan
        .joints
        .windows(2)
        .map(|w| sigma.norm(&covplan::kinematics::wrap_joints(&(w[1] - w[0]))))
        .sum();
    assert!((measures.executed_sigma_length - chord).abs() < 1e-12);
    assert!(measures.covariant_cost.is_some_and(|c| c > 0.0));

    // Not a path of the lattice: two cells apart, so no edge and no covariant cost.
    let broken = hand_plan(&nodes, &[[i, j, k], [i - 2, j, k]]);
    assert_eq!(
        PathMeasures::of(&broken, &mut reference_metric).covariant_cost,
        None
    );
}
