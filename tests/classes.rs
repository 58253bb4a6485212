//! The task lattice with configuration classes: route-independent costs, one configuration per
//! state, Dijkstra = A* = LRA* on it, one class = the plain planner, and bad input refused.

#![cfg(feature = "arm")]

use covplan::kinematics::{Covariance, IkSettings, Joints, PlanarArm, Pose};
use covplan::lattice::{Se2Cell, Se2Lattice};
use covplan::metric::{
    AnyClass, ArmNodes, CertifiedBound, ClassCell, ClassError, ClassMetric, ClassNodes, EdgeCost,
    IkPolicy,
};
use covplan::planner::{
    ArmPlanner, HeuristicKind, PlanError, PlannerSettings, PolicyKind, Space, plan_with,
};
use covplan::search::{
    AStar, Dijkstra, INFINITE_LOOKAHEAD, Lattice, LraStar, Metric, SearchError, Stats,
};

/// The paper's arm 1 (four equal links) on a coarse lattice: the first class's table (canonical
/// IK from the start configuration), the start configuration and the query.
fn arm1() -> (ArmNodes<4>, Joints<4>, Pose, Pose) {
    let arm = PlanarArm::new([1.0, 1.0, 1.0, 1.0]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25, 0.125]).unwrap();
    let up = std::f64::consts::FRAC_PI_2;
    let (start, goal) = (Pose::new(2.2, 1.2, up), Pose::new(-2.2, 1.2, up));
    let posture = Joints::from([0.0, 1.0, 1.0, 0.5]);
    let q = arm
        .solve_canonical(&start, &posture, &sigma, &IkSettings::default())
        .unwrap();
    let lattice =
        Se2Lattice::covering(0.4, 4, [start.x, start.y], [-4.0, 4.0], [-4.0, 4.0]).unwrap();
    let policy = IkPolicy::Canonical { reference: q };
    let first = ArmNodes::new(arm, sigma, lattice, policy, IkSettings::default()).unwrap();
    (first, q, start, goal)
}

/// Every edge out of the first cells, in lattice order.
fn some_edges(nodes: &ClassNodes<'_, 4>) -> Vec<(ClassCell, ClassCell, u8)> {
    let mut edges = Vec::new();
    let mut out = Vec::new();
    for index in (0..nodes.index_count().unwrap()).step_by(37).take(400) {
        let from = nodes.state_at(index).unwrap();
        out.clear();
        nodes.successors(&from, &mut out);
        edges.extend(out.iter().map(|&(to, edge)| (from, to, edge)));
    }
    edges
}

/// A state's configuration and an edge's cost depend only on the states, never on what was
/// computed before: two lattices that meet the edges in opposite orders agree bit for bit.
#[test]
fn costs_are_route_independent() {
    let ((one, ..), (other, ..)) = (arm1(), arm1());
    let forward = ClassNodes::new(&one, 4).unwrap();
    let backward = ClassNodes::new(&other, 4).unwrap();
    let edges = some_edges(&forward);
    let mut a = ClassMetric::new(&forward, EdgeCost::default()).unwrap();
    let mut b = ClassMetric::new(&backward, EdgeCost::default()).unwrap();
    assert!(!a.route_dependent());
    let first: Vec<Option<f64>> = edges.iter().map(|(f, t, e)| a.cost(f, t, *e)).collect();
    let second: Vec<Option<f64>> = edges
        .iter()
        .rev()
        .map(|(f, t, e)| b.cost(f, t, *e))
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    assert_eq!(first, second);
    // Evaluated again on the first lattice, after everything else: the same.
    let again: Vec<Option<f64>> = edges.iter().map(|(f, t, e)| a.cost(f, t, *e)).collect();
    assert_eq!(first, again);
    for (from, to, _) in &edges {
        for state in [from, to] {
            assert_eq!(
                forward.node(*state).map(|n| n.q),
                backward.node(*state).map(|n| n.q)
            );
        }
    }
    let traversable = first.iter().flatten().count();
    let changing_class = edges
        .iter()
        .zip(&first)
        .filter(|((f, t, _), cost)| f.class != t.class && cost.is_some())
        .count();
    assert!(traversable > 1000, "{traversable}");
    assert!(changing_class > 0, "some edges join two classes");
}

/// Each configuration is held once: a class whose configuration at a cell is a lower class's is
/// not usable there (for 3 links, whose cells have two configurations, most classes repeat
/// one), and the first class is the canonical table from the start configuration.
#[test]
fn each_configuration_is_one_state() {
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let lattice = Se2Lattice::around_base(arm.reach(), 0.3, 4).unwrap();
    let q = Joints::from([0.2, 1.0, -0.5]);
    let plain = ArmNodes::new(
        arm,
        sigma,
        lattice.clone(),
        IkPolicy::Canonical { reference: q },
        IkSettings::default(),
    )
    .unwrap();
    let nodes = ClassNodes::new(&plain, 4).unwrap();
    assert_eq!(nodes.classes(), 4);
    let (mut distinct, mut duplicates) = (0, 0);
    for cell in (0..lattice.len() as u32).map(Se2Cell) {
        let configurations: Vec<Joints<3>> = (0..nodes.classes() as u8)
            .filter_map(|class| nodes.node(ClassCell { cell, class }).map(|n| n.q))
            .collect();
        for (i, a) in configurations.iter().enumerate() {
            for b in &configurations[i + 1..] {
                assert!((a - b).amax() > 1e-9, "{cell:?}: one configuration twice");
            }
        }
        assert!(
            configurations.len() <= 2,
            "a 3-link pose has two configurations"
        );
        let first = nodes.node(ClassCell { cell, class: 0 }).map(|n| n.q);
        assert_eq!(first, plain.node(cell).ok().map(|n| n.q));
        let usable_tables = (0..nodes.classes())
            .filter(|&c| nodes.table(c).unwrap().node(cell).is_ok())
            .count();
        distinct += configurations.len();
        duplicates += usable_tables - configurations.len();
    }
    assert!(
        distinct > 400 && duplicates > 400,
        "{distinct} distinct, {duplicates} duplicates"
    );
}

/// The references: the start first, its mirror image (every bend flipped) second, all distinct.
#[test]
fn references_start_with_the_start_and_its_mirror_image() {
    let start = Joints::from([0.3, 1.0, -0.5, 0.25]);
    let references = ClassNodes::references(&start, 16);
    assert_eq!(references.len(), 8, "2^(N-1) sign patterns of the bends");
    assert_eq!(references[0], start);
    assert_eq!(references[1], Joints::from([0.3, -1.0, 0.5, -0.25]));
    for (i, a) in references.iter().enumerate() {
        assert!(references[i + 1..].iter().all(|b| a != b));
        assert_eq!(
            a[0].to_bits(),
            start[0].to_bits(),
            "the base joint is never flipped"
        );
    }
    // A straight bend flips to itself: fewer postures come back.
    let straight = Joints::from([0.3, 0.0, -0.5, 0.25]);
    assert_eq!(ClassNodes::references(&straight, 16).len(), 4);
    assert_eq!(ClassNodes::references(&start, 3).len(), 3);
}

/// Dijkstra, A* and LRA* (α = 1, 4, ∞) find one cost from the start in its class to the goal
/// cell in any class; more classes never cost more.
#[test]
fn searches_agree_on_the_class_lattice() {
    let mut previous = f64::INFINITY;
    for classes in [1, 2, 4] {
        let (first, _, start, goal) = arm1();
        let nodes = ClassNodes::new(&first, classes).unwrap();
        let lattice = nodes.lattice();
        let from = ClassCell {
            cell: lattice.cell_at(&start).unwrap(),
            class: 0,
        };
        let goal_cell = lattice.nearest(&goal).unwrap();
        let at_goal = |s: &ClassCell| s.cell == goal_cell;
        let metric = ClassMetric::new(&nodes, EdgeCost::default()).unwrap();
        let bound = AnyClass(CertifiedBound::new(metric.arm_metric(), goal_cell));
        let dijkstra = Dijkstra::new(&nodes, metric)
            .search(&from, at_goal)
            .unwrap();
        let astar = AStar::new(&nodes, metric, bound)
            .search(&from, at_goal)
            .unwrap();
        assert!((astar.cost - dijkstra.cost).abs() <= 1e-9 * dijkstra.cost);
        for alpha in [1, 4, INFINITE_LOOKAHEAD] {
            let lazy = LraStar::new(&nodes, metric, bound)
                .lookahead(alpha)
                .search(&from, at_goal)
                .unwrap();
            assert!(
                (lazy.cost - dijkstra.cost).abs() <= 1e-9 * dijkstra.cost,
                "{classes} classes, α = {alpha}: {} vs {}",
                lazy.cost,
                dijkstra.cost
            );
        }
        assert!(
            dijkstra.cost <= previous + 1e-9,
            "{classes} classes cost more"
        );
        previous = dijkstra.cost;
    }
}

/// Through the planner: one class is the plain plan; more classes plan through states whose
/// configurations are their classes' and end at the goal cell.
#[test]
fn the_planner_plans_with_classes() {
    let arm = PlanarArm::new([1.0, 1.0, 1.0, 1.0]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25, 0.125]).unwrap();
    let up = std::f64::consts::FRAC_PI_2;
    let (start, goal) = (Pose::new(2.2, 1.2, up), Pose::new(-2.2, 1.2, up));
    let planner = |classes| {
        let settings = PlannerSettings {
            classes,
            ..PlannerSettings::default()
        };
        ArmPlanner::with_covariance(arm, sigma)
            .unwrap()
            .resolution(0.4)
            .posture([0.0, 1.0, 1.0, 0.5])
            .settings(settings)
            .plan(start, goal)
            .unwrap()
    };
    let (one, eight) = (planner(1), planner(8));
    let plain = ArmPlanner::with_covariance(arm, sigma)
        .unwrap()
        .resolution(0.4)
        .posture([0.0, 1.0, 1.0, 0.5])
        .plan(start, goal)
        .unwrap();
    assert_eq!(one.cells, plain.cells);
    assert_eq!(one.cost.to_bits(), plain.cost.to_bits());
    assert!(eight.cost <= one.cost + 1e-9);
    // The classes were searched: far more edges, each class's nodes solved.
    assert!(
        eight.stats.edge_evaluations > 4 * one.stats.edge_evaluations,
        "{} against {}",
        eight.stats.edge_evaluations,
        one.stats.edge_evaluations
    );
    assert!(eight.arm_stats.ik_calls > one.arm_stats.ik_calls);
    // The edges a class search evaluates are recorded on the query's table, as without classes.
    let query = ArmPlanner::with_covariance(arm, sigma)
        .unwrap()
        .resolution(0.4)
        .posture([0.0, 1.0, 1.0, 0.5])
        .settings(PlannerSettings {
            classes: 4,
            ..PlannerSettings::default()
        })
        .recording_edges(true)
        .prepare(start, goal)
        .unwrap();
    let plan = query.plan().unwrap();
    let recorded = query.nodes.evaluated_edges().len() as u64;
    assert!(recorded > 0 && recorded <= plan.stats.edge_evaluations);
    assert_eq!(eight.joints.len(), eight.cells.len());
    assert_eq!(eight.joints[0], one.joints[0], "the start configuration");
    let end = arm.pose(eight.joints.last().unwrap());
    let planned = eight.poses.last().unwrap();
    assert!((end.x - planned.x).abs() < 1e-6 && (end.y - planned.y).abs() < 1e-6);
}

#[test]
fn bad_class_settings_are_refused() {
    let arm = PlanarArm::new([1.0, 1.0, 1.0]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let lattice = Se2Lattice::around_base(3.0, 0.5, 4).unwrap();
    let q = Joints::from([0.0, 1.0, 0.5]);
    let table = |policy| ArmNodes::new(arm, sigma, lattice.clone(), policy, IkSettings::default());
    let canonical = table(IkPolicy::Canonical { reference: q }).unwrap();
    for classes in [0, 17] {
        let built = ClassNodes::new(&canonical, classes);
        assert!(matches!(built, Err(ClassError::Count { classes: c }) if c == classes));
    }
    let seeded = table(IkPolicy::Seeded { start: q }).unwrap();
    assert!(matches!(
        ClassNodes::new(&seeded, 2),
        Err(ClassError::Seeded)
    ));
    // Settings built by hand and given to `plan_with` are checked there too.
    let up = std::f64::consts::FRAC_PI_2;
    let (start, goal) = (Pose::new(1.5, 1.0, up), Pose::new(-1.5, 1.0, up));
    let settings = PlannerSettings {
        classes: 4,
        heuristic: HeuristicKind::StraightLine,
        ..PlannerSettings::default()
    };
    let snapped = |pose: &Pose| lattice.pose(lattice.nearest(pose).unwrap());
    let refused = plan_with(&canonical, &settings, &snapped(&start), &snapped(&goal));
    assert!(
        matches!(refused, Err(PlanError::Settings(_))),
        "{refused:?}"
    );
    let refused = plan_with(
        &seeded,
        &PlannerSettings {
            classes: 4,
            ..PlannerSettings::default()
        },
        &snapped(&start),
        &snapped(&goal),
    );
    assert!(refused.is_err());
    let check = |settings: PlannerSettings| settings.check(3).unwrap_err().to_string();
    let with = |f: fn(&mut PlannerSettings)| {
        let mut settings = PlannerSettings {
            classes: 4,
            ..PlannerSettings::default()
        };
        f(&mut settings);
        settings
    };
    assert!(check(with(|s| s.space = Space::Joint)).contains("classes"));
    assert!(check(with(|s| s.ik = PolicyKind::Seeded)).contains("canonical"));
    assert!(check(with(|s| s.heuristic = HeuristicKind::StraightLine)).contains("heuristic"));
    assert!(check(with(|s| s.classes = 0)).contains("classes"));
    // A search error on the class lattice speaks of cells.
    let error: SearchError<Se2Cell> = SearchError::<ClassCell>::InvalidHeuristic {
        state: ClassCell {
            cell: Se2Cell(7),
            class: 2,
        },
        value: f64::NAN,
        stats: Stats::default(),
    }
    .map_states(|s| s.cell);
    assert!(matches!(
        error,
        SearchError::InvalidHeuristic {
            state: Se2Cell(7),
            ..
        }
    ));
}
