//! The covariant and Euclidean metrics on the SE(2) lattice, checked against independent routes:
//! the order of accuracy of each cost rule, the joint-space geodesic of a 3-link arm, Dijkstra
//! against A\* with every admissible heuristic on the paper's arms, every heuristic's claim
//! against the true cost to go from a reverse Dijkstra written here, and the seeded policy's
//! route dependence.
//!
//! Reference values come from an independent numpy study of the same arms (docs/background.md, "The
//! reference study").

#![cfg(feature = "arm")]
#![allow(
    clippy::float_cmp,
    reason = "a repeated search over cached values must return the same cost, bit for bit"
)]

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::f64::consts::{FRAC_PI_2, PI};

use covplan::collision::{Obstacle, Workspace};
use covplan::kinematics::{
    Covariance, IkSettings, JointLimits, Joints, PlanarArm, Pose, Unusable, wrap_joints,
};
use covplan::lattice::{Se2Cell, Se2Error, Se2Lattice};
use covplan::metric::{
    ArmMetric, ArmNodes, CertifiedBound, CostRule, EdgeCost, Endpoint, IkPolicy, JointDistance,
    QueryError, StraightLine, Tensor, weighted_length,
};
use covplan::search::{
    AStar, Admissibility, Dijkstra, EdgeCache, GoalState, Heuristic, Lattice, Metric, Zero,
};
use ordered_float::OrderedFloat;

const RULES: [CostRule; 5] = [
    CostRule::LeftPoint,
    CostRule::Trapezoid,
    CostRule::Midpoint,
    CostRule::GaussLegendre2,
    CostRule::JointChord,
];

fn covariant(rule: CostRule) -> EdgeCost {
    EdgeCost::Covariant {
        tensor: Tensor::InversePullback,
        rule,
    }
}

/// The notes' 3-link arm and Σ = diag(1, 0.5, 0.25)².
fn three_link() -> (PlanarArm<3>, Covariance<3>) {
    (
        PlanarArm::new([1.0, 0.8, 0.6]).unwrap(),
        Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap(),
    )
}

/// The paper's arm 1 (equal links) and arm 2 (varying links), Σ = diag(1, 0.5, 0.25, 0.125)².
fn four_link(links: [f64; 4]) -> (PlanarArm<4>, Covariance<4>) {
    (
        PlanarArm::new(links).unwrap(),
        Covariance::from_std_devs([1.0, 0.5, 0.25, 0.125]).unwrap(),
    )
}

/// The 3-link showcase query of the notes, (1.2, 1.0, 90°) → (−1.2, 1.0, 90°).
const SHOWCASE: (Pose, Pose) = (
    Pose::new(1.2, 1.0, FRAC_PI_2),
    Pose::new(-1.2, 1.0, FRAC_PI_2),
);

/// The start configuration of the showcase on the elbow with `q[1] > 0`.
fn showcase_start(arm: &PlanarArm<3>, sigma: &Covariance<3>) -> Joints<3> {
    let q = arm
        .solve_canonical(
            &SHOWCASE.0,
            &Joints::from([0.0, 1.0, 0.0]),
            sigma,
            &IkSettings::default(),
        )
        .unwrap();
    assert!(q[1] > 0.0);
    q
}

/// The paper's 4-link query, (0.55R, 0.3R, 90°) → (−0.55R, 0.3R, 90°), on a lattice of
/// resolution `h` anchored at the start; the goal is the lattice point nearest its pose.
fn paper_query<const N: usize>(arm: &PlanarArm<N>, h: f64) -> (Se2Lattice, Pose, Pose) {
    let reach = arm.reach();
    let start = Pose::new(0.55 * reach, 0.3 * reach, FRAC_PI_2);
    let lattice =
        Se2Lattice::covering(h, 4, [start.x, start.y], [-reach, reach], [-reach, reach]).unwrap();
    let goal = lattice.pose(
        lattice
            .nearest(&Pose::new(-0.55 * reach, 0.3 * reach, FRAC_PI_2))
            .unwrap(),
    );
    (lattice, start, goal)
}

fn canonical_nodes<const N: usize>(
    arm: PlanarArm<N>,
    sigma: Covariance<N>,
    lattice: Se2Lattice,
    reference: Joints<N>,
) -> ArmNodes<N> {
    ArmNodes::new(
        arm,
        sigma,
        lattice,
        IkPolicy::Canonical { reference },
        IkSettings::default(),
    )
    .unwrap()
}

/// A canonical table of the 3-link arm on the lattice of step `h` around its base,
/// referenced at the showcase start configuration.
fn showcase_nodes(h: f64) -> ArmNodes<3> {
    let (arm, sigma) = three_link();
    let reference = showcase_start(&arm, &sigma);
    let lattice = Se2Lattice::around_base(arm.reach(), h, 4).unwrap();
    canonical_nodes(arm, sigma, lattice, reference)
}

/// A start configuration for the 4-link query (IK from a bent posture).
fn four_link_start(arm: &PlanarArm<4>, start: &Pose) -> Joints<4> {
    arm.solve_seeded(
        start,
        &Joints::from([0.0, 1.0, 1.0, 0.5]),
        &IkSettings::default(),
    )
    .unwrap()
}

#[test]
fn three_link_lattice_optimum_lies_between_the_geodesic_and_ten_percent_above() {
    let (arm, sigma) = three_link();
    let q_start = showcase_start(&arm, &sigma);
    let lattice = Se2Lattice::around_base(arm.reach(), 0.1, 4).unwrap();
    let nodes = canonical_nodes(arm, sigma, lattice, q_start);
    let (start, goal) = nodes.query(&SHOWCASE.0, &SHOWCASE.1).unwrap();
    let q_goal = nodes.node(goal).unwrap().q;
    assert!(q_goal[1] > 0.0, "the goal is on the start's elbow");
    // On one elbow branch the task space is isometric to flat joint space: the geodesic is the
    // joint-space straight line.
    let geodesic = sigma.norm(&wrap_joints(&(q_goal - q_start)));
    assert!(
        (geodesic - 2.5750).abs() < 5e-5,
        "reference study: 2.5750, got {geodesic}"
    );
    for rule in [
        CostRule::JointChord,
        CostRule::Trapezoid,
        CostRule::GaussLegendre2,
    ] {
        let metric = ArmMetric::new(&nodes, covariant(rule)).unwrap();
        let path = Dijkstra::new(nodes.lattice(), metric)
            .search(&start, GoalState(goal))
            .unwrap();
        assert!(
            geodesic <= path.cost && path.cost <= 1.1 * geodesic,
            "{rule:?}: {} not in [{geodesic}, {}]",
            path.cost,
            1.1 * geodesic
        );
        if rule == CostRule::Trapezoid {
            assert!(
                (path.cost - 2.6516).abs() < 5e-5,
                "reference study: 2.6516, got {}",
                path.cost
            );
        }
    }
}

/// The covariant cost of the straight segment `from → from + (length, 0, 0)` as a lattice path
/// of `steps` edges, under `rule`.
fn straight_cost(
    arm: PlanarArm<3>,
    sigma: Covariance<3>,
    from: Pose,
    length: f64,
    steps: u32,
    rule: CostRule,
) -> f64 {
    let h = length.abs() / f64::from(steps);
    let reference = arm
        .solve_canonical(
            &from,
            &Joints::from([0.0, 1.0, 0.0]),
            &sigma,
            &IkSettings::default(),
        )
        .unwrap();
    let lattice =
        Se2Lattice::new(h, 4, [from.x.min(from.x + length), from.y], [steps + 1, 1]).unwrap();
    let nodes = canonical_nodes(arm, sigma, lattice, reference);
    let mut metric = ArmMetric::new(&nodes, covariant(rule)).unwrap();
    let heading = nodes.lattice().nearest(&from).unwrap();
    let k = nodes.lattice().coords(heading)[2];
    let step = nodes
        .lattice()
        .moves()
        .iter()
        .position(|m| m.delta == [1, 0, 0])
        .unwrap() as u8;
    (0..steps)
        .map(|i| {
            let a = nodes.lattice().cell([i, 0, k]).unwrap();
            let b = nodes.lattice().cell([i + 1, 0, k]).unwrap();
            metric.cost(&a, &b, step).unwrap()
        })
        .sum()
}

#[test]
fn each_cost_rule_has_its_order_of_accuracy() {
    let (arm, sigma) = three_link();
    // Heading up, from x = 0.4 to 1.2 at y = 0.8: the wrist stays well inside the annulus.
    let from = Pose::new(0.4, 0.8, FRAC_PI_2);
    let exact = straight_cost(arm, sigma, from, 0.8, 512, CostRule::GaussLegendre2);
    // (rule, expected error ratio when the step is halved: 2^order)
    for (rule, ratio) in [
        (CostRule::LeftPoint, 2.0),
        (CostRule::Trapezoid, 4.0),
        (CostRule::Midpoint, 4.0),
        (CostRule::GaussLegendre2, 16.0),
    ] {
        let errors: Vec<f64> = [4, 8, 16]
            .map(|steps| (straight_cost(arm, sigma, from, 0.8, steps, rule) - exact).abs())
            .to_vec();
        for pair in errors.windows(2) {
            let measured = pair[0] / pair[1];
            assert!(
                (measured / ratio - 1.0).abs() < 0.25,
                "{rule:?}: errors {errors:?}, halving the step divided the error by {measured}, \
                 expected about {ratio}"
            );
        }
    }
}

#[test]
fn dijkstra_and_astar_with_every_admissible_heuristic_agree_on_the_papers_arms() {
    for links in [[1.0, 1.0, 1.0, 1.0], [1.5, 1.0, 0.75, 0.5]] {
        let (arm, sigma) = four_link(links);
        let (lattice, start, goal) = paper_query(&arm, 0.2);
        let reference = four_link_start(&arm, &start);
        let nodes = canonical_nodes(arm, sigma, lattice, reference);
        let (start, goal) = nodes.query(&start, &goal).unwrap();
        for cost in [
            covariant(CostRule::Trapezoid),
            covariant(CostRule::JointChord),
            EdgeCost::Covariant {
                tensor: Tensor::Submersion,
                rule: CostRule::Trapezoid,
            },
            EdgeCost::Euclidean { heading_scale: 1.0 },
        ] {
            let metric = ArmMetric::new(&nodes, cost).unwrap();
            let optimum = Dijkstra::new(nodes.lattice(), metric)
                .search(&start, GoalState(goal))
                .unwrap()
                .cost;
            let mut costs = vec![
                AStar::new(nodes.lattice(), metric, Zero)
                    .search(&start, GoalState(goal))
                    .unwrap()
                    .cost,
                AStar::new(nodes.lattice(), metric, CertifiedBound::new(&metric, goal))
                    .search(&start, GoalState(goal))
                    .unwrap()
                    .cost,
            ];
            let joint = JointDistance::new(&metric, goal).unwrap();
            if joint.admissibility().is_admissible() {
                costs.push(
                    AStar::new(nodes.lattice(), metric, joint)
                        .search(&start, GoalState(goal))
                        .unwrap()
                        .cost,
                );
            }
            for found in costs {
                assert!(
                    (found - optimum).abs() <= 1e-9 * optimum,
                    "{links:?} {cost:?}: A* {found}, Dijkstra {optimum}"
                );
            }
        }
    }
}

#[test]
fn three_link_agreement_includes_the_exact_joint_distance() {
    let nodes = showcase_nodes(0.1);
    let (start, goal) = nodes.query(&SHOWCASE.0, &SHOWCASE.1).unwrap();
    let metric = ArmMetric::new(&nodes, covariant(CostRule::JointChord)).unwrap();
    let joint = JointDistance::new(&metric, goal).unwrap();
    assert_eq!(joint.admissibility(), Admissibility::Consistent);
    let optimum = Dijkstra::new(nodes.lattice(), metric)
        .search(&start, GoalState(goal))
        .unwrap();
    let informed = AStar::new(nodes.lattice(), metric, joint)
        .search(&start, GoalState(goal))
        .unwrap();
    assert!((informed.cost - optimum.cost).abs() <= 1e-9 * optimum.cost);
    // Notes §5.3: the exact heuristic expands an order of magnitude fewer states.
    assert!(
        informed.stats.expansions * 5 < optimum.stats.expansions,
        "{} vs {}",
        informed.stats.expansions,
        optimum.stats.expansions
    );
}

/// Every edge of the lattice: `(from, to, move)`.
fn edges(lattice: &Se2Lattice) -> Vec<(Se2Cell, Se2Cell, u8)> {
    let mut all = Vec::new();
    let mut successors = Vec::new();
    for index in 0..lattice.len() {
        let from = Se2Cell(index as u32);
        successors.clear();
        lattice.successors(&from, &mut successors);
        all.extend(successors.iter().map(|&(to, step)| (from, to, step)));
    }
    all
}

/// The exact cost to go to `goal` from every cell, by Dijkstra over the reversed edges of the
/// lattice (written here, independent of the crate's searches).
fn cost_to_go<M: Metric<Se2Cell, u8>>(
    lattice: &Se2Lattice,
    metric: &mut M,
    goal: Se2Cell,
) -> Vec<f64> {
    let mut reverse = vec![Vec::new(); lattice.len()];
    for (from, to, step) in edges(lattice) {
        if let Some(cost) = metric.cost(&from, &to, step) {
            reverse[to.0 as usize].push((from.0 as usize, cost));
        }
    }
    let mut best = vec![f64::INFINITY; lattice.len()];
    let mut queue = BinaryHeap::new();
    best[goal.0 as usize] = 0.0;
    queue.push(Reverse((OrderedFloat(0.0), goal.0 as usize)));
    while let Some(Reverse((OrderedFloat(d), v))) = queue.pop() {
        if d > best[v] {
            continue;
        }
        for &(u, cost) in &reverse[v] {
            if d + cost < best[u] {
                best[u] = d + cost;
                queue.push(Reverse((OrderedFloat(d + cost), u)));
            }
        }
    }
    best
}

/// Checks what `heuristic` claims against the exact cost to go (and, for a consistent claim,
/// every edge); returns how many states it overestimates.
fn check_claim<H: Heuristic<Se2Cell>, M: Metric<Se2Cell, u8>>(
    lattice: &Se2Lattice,
    metric: &mut M,
    heuristic: &mut H,
    exact: &[f64],
    label: &str,
) -> usize {
    let claim = heuristic.admissibility();
    let h: Vec<f64> = (0..lattice.len())
        .map(|i| heuristic.estimate(&Se2Cell(i as u32)))
        .collect();
    let over = (0..lattice.len())
        .filter(|&i| exact[i].is_finite() && h[i] > exact[i] + 1e-9)
        .count();
    if claim.is_admissible() {
        assert_eq!(
            over, 0,
            "{label}: claims {claim:?} but overestimates {over} states"
        );
    }
    if claim.is_consistent() {
        for (from, to, step) in edges(lattice) {
            if let Some(cost) = metric.cost(&from, &to, step) {
                let (a, b) = (h[from.0 as usize], h[to.0 as usize]);
                assert!(
                    a <= cost + b + 1e-9,
                    "{label}: h({from:?}) = {a} > {cost} + {b}"
                );
            }
        }
    }
    over
}

#[test]
fn heuristics_keep_their_promises_against_the_true_cost_to_go() {
    let nodes = showcase_nodes(0.2);
    let goal = nodes
        .lattice()
        .cell_at(&Pose::new(-1.2, 1.0, FRAC_PI_2))
        .unwrap();
    let mut paper_overestimates = 0;
    for cost in [
        covariant(CostRule::LeftPoint),
        covariant(CostRule::Trapezoid),
        covariant(CostRule::JointChord),
        EdgeCost::Euclidean { heading_scale: 0.5 },
    ] {
        let mut metric = ArmMetric::new(&nodes, cost).unwrap();
        let exact = cost_to_go(nodes.lattice(), &mut metric, goal);
        assert!(exact.iter().filter(|c| c.is_finite()).count() > 100);
        let label = format!("{cost:?}");
        let lattice = nodes.lattice();
        let mut bound = CertifiedBound::new(&metric, goal);
        check_claim(
            lattice,
            &mut metric,
            &mut bound,
            &exact,
            &format!("bound, {label}"),
        );
        let mut joint = JointDistance::new(&metric, goal).unwrap();
        check_claim(
            lattice,
            &mut metric,
            &mut joint,
            &exact,
            &format!("joint, {label}"),
        );
        let mut paper = StraightLine::new(&metric, goal);
        paper_overestimates += check_claim(
            lattice,
            &mut metric,
            &mut paper,
            &exact,
            &format!("paper, {label}"),
        );
    }
    // Labelled inadmissible, and rightly so (reference study: h > h* on about half the nodes).
    assert!(paper_overestimates > 100, "{paper_overestimates}");
}

#[test]
fn four_link_joint_distance_is_admissible_with_chord_costs() {
    let (arm, sigma) = four_link([1.0; 4]);
    let lattice = Se2Lattice::around_base(arm.reach(), 0.5, 4).unwrap();
    let start = Pose::new(2.0, 1.0, FRAC_PI_2);
    let nodes = canonical_nodes(arm, sigma, lattice, four_link_start(&arm, &start));
    let goal = nodes
        .lattice()
        .cell_at(&Pose::new(-2.0, 1.0, FRAC_PI_2))
        .unwrap();
    let mut metric = ArmMetric::new(&nodes, covariant(CostRule::JointChord)).unwrap();
    let exact = cost_to_go(nodes.lattice(), &mut metric, goal);
    let mut joint = JointDistance::new(&metric, goal).unwrap();
    assert_eq!(joint.admissibility(), Admissibility::Admissible);
    assert!(
        joint.margin() > 0.0 && joint.margin() < 0.2,
        "{}",
        joint.margin()
    );
    check_claim(
        nodes.lattice(),
        &mut metric,
        &mut joint,
        &exact,
        "4-link joint distance",
    );
    // Informative, not the zero heuristic in disguise.
    let start = nodes.lattice().cell_at(&start).unwrap();
    assert!(joint.estimate(&start) > 0.5 * exact[start.0 as usize]);
}

#[test]
fn estimates_never_exceed_true_costs() {
    let nodes = showcase_nodes(0.3);
    let mut evaluated = 0;
    for tensor in [Tensor::InversePullback, Tensor::Submersion] {
        for rule in RULES {
            let mut metric = ArmMetric::new(&nodes, EdgeCost::Covariant { tensor, rule }).unwrap();
            for (from, to, step) in edges(nodes.lattice()) {
                if let Some(cost) = metric.cost(&from, &to, step) {
                    evaluated += 1;
                    let estimate = metric.estimate(&from, &to, step);
                    assert!(
                        estimate > 0.0 && estimate <= cost,
                        "{rule:?}: {estimate} > {cost}"
                    );
                }
            }
        }
    }
    assert!(evaluated > 1000);
}

/// Among obstacles a lazy search should defer the collision test, so the estimate of an edge is
/// its cost without that test: equal to the true cost on free edges, below it (finite against
/// `None`) on colliding ones; rules with points inside the edge keep the certified bound, which
/// solves no inverse kinematics.
#[test]
fn among_obstacles_estimates_are_collision_free_costs() {
    let wall = Obstacle::Box {
        center: [0.0, 1.6],
        size: [0.6, 0.4],
        angle: 0.3,
    };
    let workspace = Workspace::new(vec![wall]).unwrap();
    let nodes = showcase_nodes(0.3).with_workspace(workspace);
    for rule in RULES {
        let mut metric = ArmMetric::new(&nodes, covariant(rule)).unwrap();
        assert_eq!(metric.estimates_free_space(), !rule.has_interior_points());
        let (c, r) = metric.bound();
        let (mut free, mut blocked, mut deferred) = (0, 0, 0);
        for (from, to, step) in edges(nodes.lattice()) {
            let estimate = metric.estimate(&from, &to, step);
            let certified =
                c * weighted_length(&nodes.lattice().moves()[usize::from(step)].increment, r);
            match metric.cost(&from, &to, step) {
                Some(cost) if metric.estimates_free_space() => {
                    free += 1;
                    assert_eq!(
                        estimate, cost,
                        "{rule:?}: a free edge's estimate is its cost"
                    );
                }
                Some(cost) => {
                    free += 1;
                    assert_eq!(estimate, certified);
                    assert!(estimate <= cost);
                }
                None => {
                    blocked += 1;
                    // Infinite where the edge is certain to be blocked without its collision
                    // test (a branch jump, an unusable end); finite where only that test
                    // blocks it, which the estimate defers.
                    assert!(estimate >= certified * (1.0 - 1e-12));
                    deferred += usize::from(estimate.is_finite());
                }
            }
        }
        assert!(
            free > 1000 && blocked > 100 && deferred > 20,
            "{rule:?}: {free} free, {blocked} blocked, {deferred} of them deferred"
        );
        assert!(nodes.stats().colliding_edges > 0);
    }
}

/// Without obstacles too the estimate is the edge's cost without its collision test: exact on
/// every edge that passes the branch-jump test, infinite on those that do not (lazy searches drop
/// them unevaluated); under seeded IK, whose nodes depend on the route, the certified bound.
#[test]
fn without_obstacles_estimates_are_costs_without_the_tests() {
    let nodes = showcase_nodes(0.3);
    let mut metric = ArmMetric::new(&nodes, covariant(CostRule::Trapezoid)).unwrap();
    assert!(metric.estimates_free_space());
    let (c, r) = metric.bound();
    let (mut exact, mut jumps) = (0, 0);
    for (from, to, step) in edges(nodes.lattice()) {
        let estimate = metric.estimate(&from, &to, step);
        let certified =
            c * weighted_length(&nodes.lattice().moves()[usize::from(step)].increment, r);
        if let Some(cost) = metric.cost(&from, &to, step) {
            exact += 1;
            assert_eq!(estimate, cost);
            assert!(cost >= certified * (1.0 - 1e-12));
        } else {
            jumps += 1;
            assert_eq!(estimate, f64::INFINITY);
        }
    }
    assert!(exact > 1000 && jumps > 10, "{exact} exact, {jumps} jumps");

    let (arm, sigma) = three_link();
    let lattice = Se2Lattice::around_base(arm.reach(), 0.3, 4).unwrap();
    let policy = IkPolicy::Seeded {
        start: showcase_start(&arm, &sigma),
    };
    let seeded = ArmNodes::new(arm, sigma, lattice, policy, IkSettings::default()).unwrap();
    let metric = ArmMetric::new(&seeded, covariant(CostRule::Trapezoid)).unwrap();
    assert!(!metric.estimates_free_space());
}

#[test]
fn canonical_edges_between_elbow_branches_are_rejected() {
    let (arm, sigma) = three_link();
    // A reference on the other elbow than the showcase start: the canonical rule then switches
    // branch somewhere between start and goal (the nearest elbow changes).
    let reference = arm
        .solve_canonical(
            &SHOWCASE.0,
            &Joints::from([1.0, -1.0, 0.0]),
            &sigma,
            &IkSettings::default(),
        )
        .unwrap();
    assert!(reference[1] < 0.0);
    let lattice = Se2Lattice::around_base(arm.reach(), 0.2, 4).unwrap();
    let nodes = canonical_nodes(arm, sigma, lattice, reference);
    let mut metric = ArmMetric::new(&nodes, covariant(CostRule::Trapezoid)).unwrap();
    let (mut across, mut within) = (0, 0);
    for (from, to, step) in edges(nodes.lattice()) {
        let (Ok(a), Ok(b)) = (nodes.node(from), nodes.node(to)) else {
            continue;
        };
        if a.q[1].signum() != b.q[1].signum() {
            across += 1;
            assert_eq!(
                metric.cost(&from, &to, step),
                None,
                "{from:?} -> {to:?} jumps elbows"
            );
        } else if metric.cost(&from, &to, step).is_some() {
            within += 1;
        }
    }
    assert!(
        across > 0 && within > 1000,
        "{across} across, {within} within"
    );
}

#[test]
fn the_node_table_caches_and_counts() {
    let nodes = showcase_nodes(0.1);
    let (start, goal) = nodes.query(&SHOWCASE.0, &SHOWCASE.1).unwrap();
    let metric = ArmMetric::new(&nodes, covariant(CostRule::Trapezoid)).unwrap();
    let before = nodes.stats();
    let first = Dijkstra::new(nodes.lattice(), metric)
        .search(&start, GoalState(goal))
        .unwrap();
    let work = first.stats.metric;
    assert_eq!(nodes.stats().since(&before).metric, work);
    assert_eq!(work.edge_computations, first.stats.edge_evaluations);
    assert!(work.node_computations > 100 && work.node_cache_hits > work.node_computations);
    assert_eq!(
        nodes.stats().since(&before).ik_calls,
        work.node_computations,
        "trapezoid solves no interior points"
    );
    let again = Dijkstra::new(nodes.lattice(), metric)
        .search(&start, GoalState(goal))
        .unwrap();
    assert_eq!(again.cost, first.cost);
    assert_eq!(
        again.stats.metric.node_computations, 0,
        "every node was cached"
    );

    let midpoint = ArmMetric::new(&nodes, covariant(CostRule::Midpoint)).unwrap();
    let mut cached = EdgeCache::new(midpoint);
    let before = nodes.stats();
    let path = Dijkstra::new(nodes.lattice(), &mut cached)
        .search(&start, GoalState(goal))
        .unwrap();
    // Interior points are solved on top of the nodes, at most one per edge computed.
    let work = path.stats.metric;
    let ik_calls = nodes.stats().since(&before).ik_calls;
    assert!(ik_calls > work.node_computations);
    assert!(ik_calls <= work.node_computations + work.edge_computations);
    let before = nodes.stats();
    let repeat = Dijkstra::new(nodes.lattice(), &mut cached)
        .search(&start, GoalState(goal))
        .unwrap();
    assert_eq!(repeat.cost, path.cost);
    assert_eq!(repeat.stats.metric.edge_computations, 0);
    assert_eq!(nodes.stats().since(&before).ik_calls, 0);
    assert_eq!(
        repeat.stats.metric.edge_cache_hits,
        repeat.stats.edge_evaluations
    );
}

/// The configuration reached by chaining seeded IK along `route` from `q`.
fn chain(
    arm: &PlanarArm<4>,
    lattice: &Se2Lattice,
    route: &[Se2Cell],
    mut q: Joints<4>,
) -> Joints<4> {
    for cell in route {
        q = arm
            .solve_seeded(&lattice.pose(*cell), &q, &IkSettings::default())
            .unwrap();
    }
    q
}

#[test]
fn seeded_configurations_depend_on_the_route() {
    let (arm, sigma) = four_link([1.0; 4]);
    let (lattice, start, goal) = paper_query(&arm, 0.2);
    let q_start = four_link_start(&arm, &start);
    let cell = |pose: &Pose| lattice.cell_at(pose).unwrap();
    let at = |dx: f64, dy: f64| cell(&Pose::new(start.x + dx, start.y + dy, FRAC_PI_2));
    // Two L-shaped routes of ten steps to the same node (reference study: 0.02–0.04 rad apart).
    let across_then_up: Vec<Se2Cell> = (1..=5)
        .map(|i| at(-0.2 * f64::from(i), 0.0))
        .chain((1..=5).map(|i| at(-1.0, 0.2 * f64::from(i))))
        .collect();
    let up_then_across: Vec<Se2Cell> = (1..=5)
        .map(|i| at(0.0, 0.2 * f64::from(i)))
        .chain((1..=5).map(|i| at(-0.2 * f64::from(i), 1.0)))
        .collect();
    let first = chain(&arm, &lattice, &across_then_up, q_start);
    let second = chain(&arm, &lattice, &up_then_across, q_start);
    let apart = (first - second).amax();
    assert!(apart > 1e-3, "same node, two routes, {apart} rad apart");

    // The seeded metric says so; a search settles nodes along the way and reports a path
    // whose cost is the sum of its edges with configurations chained along it.
    let nodes = ArmNodes::new(
        arm,
        sigma,
        lattice.clone(),
        IkPolicy::Seeded { start: q_start },
        IkSettings::default(),
    )
    .unwrap();
    let (start, goal) = nodes.query(&start, &goal).unwrap();
    let rule = CostRule::LeftPoint;
    let metric = ArmMetric::new(&nodes, covariant(rule)).unwrap();
    assert!(metric.route_dependent());
    let path = Dijkstra::new(nodes.lattice(), metric)
        .search(&start, GoalState(goal))
        .unwrap();
    let mut q = arm
        .solve_seeded(&lattice.pose(start), &q_start, &IkSettings::default())
        .unwrap();
    let mut total = 0.0;
    for pair in path.states.windows(2) {
        let next = chain(&arm, &lattice, &pair[1..], q);
        let (jacobian, _) = arm.configure(&q, &IkSettings::default()).unwrap();
        let m = covplan::metric::inverse_pullback(&jacobian, &sigma).unwrap();
        let d = lattice.pose(pair[0]).difference(&lattice.pose(pair[1]));
        total += covplan::metric::tensor_length(&m, &d);
        q = next;
    }
    assert!(
        (total - path.cost).abs() < 1e-9 * path.cost,
        "{total} vs {}",
        path.cost
    );
    // Never cached: each call recomputes.
    let mut cached = EdgeCache::new(ArmMetric::new(&nodes, covariant(rule)).unwrap());
    let again = Dijkstra::new(nodes.lattice(), &mut cached)
        .search(&start, GoalState(goal))
        .unwrap();
    assert_eq!(again.stats.metric.edge_cache_hits, 0);
    assert!((again.cost - path.cost).abs() < 1e-12);
}

#[test]
fn seeding_from_a_node_reaches_what_seeding_from_its_joints_does() {
    // `solve_from` starts Newton–Raphson from the node's Jacobian instead of evaluating it again:
    // the same iteration up to rounding, so the same configuration to far below the tolerance.
    let (arm, sigma) = four_link([1.0; 4]);
    let (lattice, start, _) = paper_query(&arm, 0.2);
    let q0 = four_link_start(&arm, &start);
    let policy = IkPolicy::Seeded { start: q0 };
    let nodes = ArmNodes::new(arm, sigma, lattice.clone(), policy, IkSettings::default()).unwrap();
    let (mut compared, mut successors) = (0, Vec::new());
    for cell in (0..lattice.len()).step_by(11).map(|i| Se2Cell(i as u32)) {
        let Ok(node) = nodes.solve(&lattice.pose(cell), &q0) else {
            continue;
        };
        // The node's own pose: nothing to do, the node comes back.
        let same = nodes.solve_from(&lattice.pose(cell), &node).unwrap();
        assert_eq!(same.q, node.q);
        successors.clear();
        lattice.successors(&cell, &mut successors);
        for &(to, _) in &successors {
            let pose = lattice.pose(to);
            match (nodes.solve_from(&pose, &node), nodes.solve(&pose, &node.q)) {
                (Ok(a), Ok(b)) => {
                    let gap = wrap_joints(&(a.q - b.q)).amax();
                    assert!(
                        gap < 1e-9,
                        "{cell:?} -> {to:?}: {:?} against {:?}",
                        a.q,
                        b.q
                    );
                    let reached = arm.pose(&a.q).difference(&pose);
                    assert!(reached.iter().all(|e| e.abs() < 1e-9), "{reached:?}");
                    compared += 1;
                }
                (Err(a), Err(b)) => assert_eq!(
                    std::mem::discriminant(&a),
                    std::mem::discriminant(&b),
                    "{a} against {b}"
                ),
                (a, b) => panic!("{cell:?} -> {to:?}: {a:?} against {b:?}"),
            }
        }
    }
    assert!(compared > 1000, "only {compared} edges compared");
}

#[test]
fn joint_limits_make_nodes_unusable_and_change_the_plan() {
    let (arm, sigma) = four_link([1.0; 4]);
    let limit = 160_f64.to_radians();
    let limited = arm.with_limits(JointLimits::symmetric([PI, limit, limit, limit]).unwrap());
    let (lattice, start, goal) = paper_query(&arm, 0.2);
    let q_start = four_link_start(&arm, &start);
    let euclidean = EdgeCost::Euclidean { heading_scale: 1.0 };
    let plan = |arm: PlanarArm<4>| {
        let nodes = ArmNodes::new(
            arm,
            sigma,
            lattice.clone(),
            IkPolicy::Seeded { start: q_start },
            IkSettings::default(),
        )
        .unwrap();
        let (s, g) = nodes.query(&start, &goal).unwrap();
        let metric = ArmMetric::new(&nodes, euclidean).unwrap();
        let path = AStar::new(nodes.lattice(), metric, CertifiedBound::new(&metric, g))
            .search(&s, GoalState(g))
            .unwrap();
        for cell in &path.states {
            let q = nodes.node(*cell).unwrap().q;
            arm.check_limits(&q).unwrap();
        }
        path.cost
    };
    // Without limits the straight line is feasible (reference study: it folds an elbow through π);
    // with |q2..q4| ≤ 160° the Euclidean path must detour.
    let free = plan(arm);
    let bounded = plan(limited);
    assert!((free - (start.x - goal.x)).abs() < 1e-9, "{free}");
    assert!(bounded > free + 0.1, "{bounded} vs {free}");
}

#[test]
fn queries_report_what_is_wrong_with_an_endpoint() {
    let nodes = showcase_nodes(0.1);
    let error = nodes
        .query(&Pose::new(1.25, 1.0, FRAC_PI_2), &SHOWCASE.1)
        .unwrap_err();
    assert!(matches!(
        error,
        QueryError::NotOnLattice {
            endpoint: Endpoint::Start,
            error: Se2Error::OffLattice { .. }
        }
    ));
    assert!(error.to_string().contains("start") && error.to_string().contains("nearest"));
    let error = nodes
        .query(&SHOWCASE.0, &Pose::new(9.0, 0.0, 0.0))
        .unwrap_err();
    assert!(matches!(
        error,
        QueryError::NotOnLattice {
            endpoint: Endpoint::Goal,
            error: Se2Error::OutsideLattice { .. }
        }
    ));
    let error = nodes
        .query(&SHOWCASE.0, &Pose::new(2.3, 2.3, 0.0))
        .unwrap_err();
    assert!(matches!(
        error,
        QueryError::Unusable {
            endpoint: Endpoint::Goal,
            reason: Unusable::Unreachable { .. },
            ..
        }
    ));
    assert!(error.to_string().contains("out of reach"), "{error}");
    assert!(matches!(
        ArmMetric::new(&nodes, EdgeCost::Euclidean { heading_scale: 0.0 }),
        Err(covplan::metric::MetricError::InvalidHeadingScale { .. })
    ));
    let bad = ArmNodes::new(
        *nodes.arm(),
        *nodes.sigma(),
        Se2Lattice::around_base(2.4, 0.1, 4).unwrap(),
        IkPolicy::Canonical {
            reference: Joints::from([0.0, f64::NAN, 0.0]),
        },
        IkSettings::default(),
    );
    assert!(bad.is_err());
}

#[test]
fn foreign_cells_and_bad_settings_are_errors_not_panics() {
    let (arm, sigma) = three_link();
    let reference = showcase_start(&arm, &sigma);
    let lattice = Se2Lattice::around_base(arm.reach(), 0.2, 4).unwrap();
    let cells = lattice.len();
    let nodes = canonical_nodes(arm, sigma, lattice.clone(), reference);
    let foreign = Se2Cell(cells as u32 + 5);
    assert!(matches!(
        nodes.node(foreign),
        Err(Unusable::NotACell { cells: c, .. }) if c == cells
    ));
    let mut metric = ArmMetric::new(&nodes, covariant(CostRule::Trapezoid)).unwrap();
    assert_eq!(metric.cost(&Se2Cell(0), &foreign, 0), None);
    assert_eq!(metric.cost(&foreign, &Se2Cell(0), 0), None);
    let mut settings = IkSettings::default();
    settings.min_singular_value = f64::NAN;
    let error = ArmNodes::new(
        arm,
        sigma,
        lattice,
        IkPolicy::Canonical { reference },
        settings,
    )
    .unwrap_err();
    assert!(error.to_string().contains("min_singular_value"), "{error}");
}
