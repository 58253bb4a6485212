//! Bidirectional Dijkstra and NBA\* against an independent brute force (Floyd–Warshall) on random
//! directed multigraphs, and against A\* on grids; the `Predecessors` contract of every lattice
//! that has it.

use covplan::lattice::{CornerRule, Grid, GridDistance, Neighbourhood};
use covplan::search::{
    AStar, Admissibility, Bidirectional, Dijkstra, FnHeuristic, GoalState, Lattice,
    PredecessorMismatch, Predecessors, SearchError, SearchSpace, check_predecessors,
};
use proptest::prelude::*;

mod common;
use common::graphs::{Adjacency, Weights, floyd_warshall};

const TOL: f64 = 1e-9;

fn weight() -> impl Strategy<Value = f64> {
    prop_oneof![
        2 => Just(0.0),
        2 => (0u8..=10).prop_map(f64::from),
        4 => 0.0..=10.0f64,
    ]
}

type Graph = (usize, Vec<(usize, usize, f64)>, usize, usize, f64, f64);

fn graph() -> impl Strategy<Value = Graph> {
    (1usize..=30).prop_flat_map(|n| {
        (
            Just(n),
            prop::collection::vec((0..n, 0..n, weight()), 0..=4 * n),
            0..n,
            0..n,
            0.0..=1.0f64,
            0.0..=1.0f64,
        )
    })
}

/// A scaled true distance: consistent for a scale in [0, 1], infinite where the end is out of
/// reach.
fn scaled(scale: f64, distance: f64) -> f64 {
    if distance.is_finite() {
        scale * distance
    } else {
        f64::INFINITY
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn bidirectional_searches_cost_the_optimum((n, edges, start, goal, lambda, mu) in graph()) {
        let dist = floyd_warshall(n, &edges);
        let best = dist[start][goal];
        let lattice = Adjacency::new(n, edges.iter().map(|&(u, v, _)| (u, v)));
        let weights: Vec<f64> = edges.iter().map(|e| e.2).collect();
        prop_assert_eq!(check_predecessors(&lattice), Ok(()));
        let to_goal = FnHeuristic::declared(
            |&v: &usize| scaled(lambda, dist[v][goal]),
            Admissibility::Consistent,
        );
        let to_start = FnHeuristic::declared(
            |&v: &usize| scaled(mu, dist[start][v]),
            Admissibility::Consistent,
        );
        let mut space = SearchSpace::new();
        let results = [
            ("dijkstra", Bidirectional::dijkstra(&lattice, Weights(&weights)).search(&start, &goal)),
            ("nba*", Bidirectional::new(&lattice, Weights(&weights), to_goal, to_start).search(&start, &goal)),
            ("dijkstra in a space", Bidirectional::dijkstra(&lattice, Weights(&weights)).search_in(&mut space, &start, &goal)),
        ];
        let reference = Dijkstra::new(&lattice, Weights(&weights)).search(&start, GoalState(goal));
        for (name, result) in results {
            match result {
                Ok(path) => {
                    prop_assert!(best.is_finite(), "{name}: a path where none is");
                    prop_assert!((path.cost - best).abs() <= TOL * (1.0 + best), "{name}: {} against {best}", path.cost);
                    prop_assert_eq!(path.states.first(), Some(&start));
                    prop_assert_eq!(path.states.last(), Some(&goal));
                    // A real path, no dearer than its cost.
                    let mut sum = 0.0;
                    for pair in path.states.windows(2) {
                        let cheapest = edges.iter().filter(|e| (e.0, e.1) == (pair[0], pair[1]))
                            .map(|e| e.2).fold(f64::INFINITY, f64::min);
                        sum += cheapest;
                    }
                    prop_assert!(sum <= path.cost + TOL * (1.0 + best), "{name}: path costs {sum}");
                    let reference = reference.as_ref().expect("Dijkstra finds it too");
                    prop_assert!((path.cost - reference.cost).abs() <= TOL * (1.0 + best));
                }
                Err(SearchError::NoPath { .. }) => {
                    prop_assert!(best.is_infinite(), "{name}: no path, but the optimum is {best}");
                }
                Err(error) => prop_assert!(false, "{name}: {error}"),
            }
        }
    }
}

/// A 2-D grid with varied costs and walls, as the benchmarks use.
fn walled_grid(side: u32, seed: u64) -> Grid<2> {
    let grid = Grid::new([side, side], Neighbourhood::Full).unwrap();
    let multipliers = (0..grid.len())
        .map(|i| {
            let [x, y] = grid.coords(covplan::lattice::Cell(i as u32));
            if x % 10 == 5 && y % 13 != (seed % 13) as u32 {
                f64::INFINITY
            } else {
                1.0 + ((i as u64 * 2_654_435_761 + seed) % 1000) as f64 / 1000.0
            }
        })
        .collect();
    grid.with_multipliers(multipliers).unwrap()
}

#[test]
fn nba_star_agrees_with_astar_on_grids_and_expands_fewer_where_the_heuristic_is_weak() {
    let grid = walled_grid(120, 3).with_corner_rule(CornerRule::NoCornerCutting);
    let (mut fewer, mut queries) = (0, 0);
    for (a, b) in [
        ([0, 0], [119, 119]),
        ([3, 100], [110, 7]),
        ([60, 0], [61, 119]),
    ] {
        let (start, goal) = (grid.cell(a).unwrap(), grid.cell(b).unwrap());
        let one = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .search(&start, GoalState(goal))
            .unwrap();
        let both = Bidirectional::new(
            &grid,
            grid.metric(),
            GridDistance::new(&grid, goal),
            GridDistance::new(&grid, start),
        )
        .search(&start, &goal)
        .unwrap();
        let dijkstra = Bidirectional::dijkstra(&grid, grid.metric())
            .search(&start, &goal)
            .unwrap();
        for path in [&both, &dijkstra] {
            assert!(
                (path.cost - one.cost).abs() <= TOL * one.cost,
                "{a:?}→{b:?}"
            );
            // Consecutive states are neighbours.
            for pair in path.states.windows(2) {
                let mut next = Vec::new();
                grid.successors(&pair[0], &mut next);
                assert!(next.iter().any(|(s, _)| *s == pair[1]));
            }
        }
        queries += 1;
        fewer += usize::from(both.stats.expansions < one.stats.expansions);
    }
    assert!(
        fewer >= 2,
        "NBA* expanded fewer states than A* on {fewer} of {queries}"
    );
}

#[test]
fn bidirectional_search_refuses_what_it_cannot_search() {
    let grid = Grid::new([5, 5], Neighbourhood::Orthogonal).unwrap();
    let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([4, 4]).unwrap());
    let inconsistent = FnHeuristic::declared(|_: &_| 0.0, Admissibility::Admissible);
    let error = Bidirectional::new(
        &grid,
        grid.metric(),
        GridDistance::new(&grid, goal),
        inconsistent,
    )
    .search(&start, &goal)
    .unwrap_err();
    assert!(matches!(
        error,
        SearchError::HeuristicNotConsistent {
            which: "backward",
            declared: Admissibility::Admissible,
            ..
        }
    ));
    assert!(error.to_string().contains("consistent"), "{error}");
    let outside = covplan::lattice::Cell(25);
    assert!(matches!(
        Bidirectional::dijkstra(&grid, grid.metric()).search(&start, &outside),
        Err(SearchError::GoalNotInLattice { goal }) if goal == outside
    ));
    assert!(matches!(
        Bidirectional::dijkstra(&grid, grid.metric()).search(&outside, &goal),
        Err(SearchError::StartNotInLattice { .. })
    ));
    let limited = Bidirectional::dijkstra(&grid, grid.metric())
        .max_expansions(3)
        .search(&start, &goal);
    assert!(matches!(
        limited,
        Err(SearchError::ExpansionLimit { limit: 3, .. })
    ));
    let same = Bidirectional::dijkstra(&grid, grid.metric())
        .search(&start, &start)
        .unwrap();
    assert_eq!((same.states, same.cost), (vec![start], 0.0));
    let walled =
        Grid::from_bitmap([3, 1], Neighbourhood::Orthogonal, &[true, false, true]).unwrap();
    let (left, right) = (walled.cell([0, 0]).unwrap(), walled.cell([2, 0]).unwrap());
    assert!(matches!(
        Bidirectional::dijkstra(&walled, walled.metric()).search(&left, &right),
        Err(SearchError::NoPath { .. })
    ));
}

/// A lattice whose predecessors are its successors: wrong on any directed step.
struct Wrong(Grid<1>);
impl Lattice for Wrong {
    type State = covplan::lattice::Cell;
    type Edge = u32;
    fn successors(&self, s: &Self::State, out: &mut Vec<(Self::State, u32)>) {
        self.0.successors(s, out);
    }
    fn index_count(&self) -> Option<usize> {
        self.0.index_count()
    }
    fn state_at(&self, index: usize) -> Option<Self::State> {
        self.0.state_at(index)
    }
    fn index_of(&self, s: &Self::State) -> Option<usize> {
        self.0.index_of(s)
    }
}
impl Predecessors for Wrong {
    fn predecessors(&self, s: &Self::State, out: &mut Vec<(Self::State, u32)>) {
        self.0.successors(s, out); // the edges out, not in
    }
}

fn assert_contract<L>(name: &str, lattice: &L)
where
    L: Predecessors,
    L::Edge: PartialEq + std::fmt::Debug,
{
    let result: Result<(), PredecessorMismatch<L::State>> = check_predecessors(lattice);
    assert_eq!(result, Ok(()), "{name}");
}

#[test]
fn every_lattice_with_predecessors_keeps_the_contract() {
    assert_contract("line", &Grid::new([7], Neighbourhood::Full).unwrap());
    assert_contract(
        "2-D 4",
        &Grid::new([6, 5], Neighbourhood::Orthogonal).unwrap(),
    );
    assert_contract("2-D 8", &Grid::new([6, 5], Neighbourhood::Full).unwrap());
    assert_contract(
        "3-D 26",
        &Grid::new([4, 5, 3], Neighbourhood::Full).unwrap(),
    );
    assert_contract("thin", &Grid::new([1, 4, 2], Neighbourhood::Full).unwrap());
    // A lattice whose predecessors are wrong is caught.
    assert!(check_predecessors(&Wrong(Grid::new([3], Neighbourhood::Full).unwrap())).is_err());
}

#[cfg(feature = "arm")]
#[test]
fn arm_lattices_keep_the_predecessor_contract() {
    use covplan::kinematics::{JointLimits, Joints};
    use covplan::lattice::{JointLattice, Se2Lattice};
    for headings in [1, 2, 3, 8] {
        let lattice = Se2Lattice::new(0.1, headings, [0.0, 0.0], [4, 3]).unwrap();
        assert_contract(&format!("SE(2), {headings} headings"), &lattice);
    }
    assert_contract(
        "joints, free",
        &JointLattice::new(5, Joints::from([0.1, 0.2, 0.3]), None).unwrap(),
    );
    let limits = JointLimits::new([-1.0, -3.0], [1.0, 0.5]).unwrap();
    assert_contract(
        "joints, limited",
        &JointLattice::new(6, Joints::from([0.0, 0.0]), Some(&limits)).unwrap(),
    );
}

#[cfg(feature = "arm")]
#[test]
fn searches_with_predecessors_plan_a_planar_arm_at_astars_cost_and_refuse_what_they_cannot() {
    use covplan::kinematics::IkSettings;
    use covplan::metric::{ArmNodes, IkPolicy};
    use covplan::paper::{Planner, Scenario};
    use covplan::planner::{Algorithm, HeuristicKind, PlanError, PolicyKind, plan_with};
    let scenario = Scenario::three_link().unwrap();
    let start_joints = scenario.start_joints().unwrap();
    let (lattice, goal) = scenario.lattice().unwrap();
    let table = |policy| {
        ArmNodes::new(
            scenario.arm,
            scenario.sigma,
            lattice.clone(),
            policy,
            IkSettings::default(),
        )
        .unwrap()
    };
    let canonical = table(IkPolicy::Canonical {
        reference: start_joints,
    });
    let covariant = Planner::Covariant.settings();
    let astar = plan_with(&canonical, &covariant, &scenario.start, &goal).unwrap();
    for (algorithm, heuristic) in [
        (
            Algorithm::BidirectionalDijkstra,
            HeuristicKind::CertifiedBound,
        ),
        (Algorithm::Nba, HeuristicKind::CertifiedBound),
        (Algorithm::Nba, HeuristicKind::Zero),
        (Algorithm::Lpa, HeuristicKind::CertifiedBound),
    ] {
        let settings = covplan::planner::PlannerSettings {
            algorithm,
            heuristic,
            ..covariant
        };
        let plan = plan_with(&canonical, &settings, &scenario.start, &goal).unwrap();
        assert!(
            (plan.cost - astar.cost).abs() <= TOL * astar.cost,
            "{algorithm:?} with {heuristic:?}: {} against A*'s {}",
            plan.cost,
            astar.cost
        );
        assert_eq!(plan.cells.first(), astar.cells.first());
        assert_eq!(plan.cells.last(), astar.cells.last());
    }
    let refusal = |settings: &covplan::planner::PlannerSettings| {
        let nodes = table(settings.ik.policy(start_joints));
        match plan_with(&nodes, settings, &scenario.start, &goal) {
            Err(PlanError::Search(error)) => error,
            other => panic!(
                "{:?}: expected a refusal, got {other:?}",
                settings.algorithm
            ),
        }
    };
    let nba = covplan::planner::PlannerSettings {
        algorithm: Algorithm::Nba,
        ..covariant
    };
    // The paper's heuristic is inadmissible; seeded IK makes costs depend on the route; more
    // than one configuration class makes the goal a set of states.
    let inadmissible = covplan::planner::PlannerSettings {
        heuristic: HeuristicKind::StraightLine,
        ..nba
    };
    assert!(matches!(
        refusal(&inadmissible),
        SearchError::HeuristicNotConsistent { .. }
    ));
    let seeded = covplan::planner::PlannerSettings {
        ik: PolicyKind::Seeded,
        ..nba
    };
    assert!(matches!(
        refusal(&seeded),
        SearchError::RouteDependentMetric
    ));
    let classes = covplan::planner::PlannerSettings { classes: 2, ..nba };
    let message = refusal(&classes).to_string();
    assert!(message.contains("one goal state"), "{message}");
}

#[cfg(feature = "petgraph")]
#[test]
fn petgraph_graphs_keep_the_predecessor_contract_and_search_both_ways() {
    use covplan::lattice::{EdgeWeights, GraphLattice};
    use covplan::petgraph::graph::{DiGraph, UnGraph};
    use covplan::petgraph::stable_graph::StableDiGraph;
    let mut directed = DiGraph::<(), f64>::new();
    let nodes: Vec<_> = (0..6).map(|_| directed.add_node(())).collect();
    for (u, v, w) in [
        (0, 1, 1.0),
        (1, 2, 2.0),
        (0, 2, 4.0),
        (2, 3, 1.0),
        (3, 0, 1.0),
        (2, 2, 1.0),
        (1, 2, 0.5),
        (4, 5, 1.0),
    ] {
        directed.add_edge(nodes[u], nodes[v], w);
    }
    assert_contract("directed", &GraphLattice::new(&directed));
    let path = Bidirectional::dijkstra(&GraphLattice::new(&directed), EdgeWeights)
        .search(&nodes[0], &nodes[3])
        .unwrap();
    assert_eq!(
        (path.states, path.cost),
        (vec![nodes[0], nodes[1], nodes[2], nodes[3]], 2.5)
    );
    let mut undirected = UnGraph::<(), f64>::new_undirected();
    let nodes: Vec<_> = (0..4).map(|_| undirected.add_node(())).collect();
    for (u, v, w) in [(0, 1, 1.0), (1, 2, 2.0), (2, 3, 1.0), (3, 3, 1.0)] {
        undirected.add_edge(nodes[u], nodes[v], w);
    }
    assert_contract("undirected", &GraphLattice::new(&undirected));
    let back = Bidirectional::dijkstra(&GraphLattice::new(&undirected), EdgeWeights)
        .search(&nodes[3], &nodes[0])
        .unwrap();
    assert!((back.cost - 4.0).abs() < 1e-12);
    let mut stable = StableDiGraph::<(), f64>::new();
    let nodes: Vec<_> = (0..4).map(|_| stable.add_node(())).collect();
    stable.add_edge(nodes[0], nodes[2], 1.0);
    stable.add_edge(nodes[2], nodes[3], 1.0);
    stable.remove_node(nodes[1]);
    assert_contract("stable, with a hole", &GraphLattice::new(&stable));
}
