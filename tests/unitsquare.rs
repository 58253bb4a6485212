//! Dellin's UnitSquare instance, reproduced: the thesis roadmap from our generator, the example
//! problem's evaluation counts for each LazySP selector (`LazySp`, and `LraStar` at infinite
//! lookahead for Forward), the box placement his data shows, and every selector's cost against
//! Dijkstra's on random graphs.
//!
//! The data are in `tests/fixtures/dellin-unitsquare.json`, taken from C. Dellin's doctoral
//! thesis repository (CMU 2016, `siddhss5/phdthesis-dellin`, commit 676650d); its `source` field
//! and each part's `files` say which files.

#![cfg(feature = "sweep")]

mod common;

use std::cell::RefCell;
use std::collections::BTreeSet;

use covplan::search::{
    Dijkstra, GoalState, INFINITE_LOOKAHEAD, LazySp, LraStar, Metric, SearchError, Selector, Zero,
};
use covplan::sweep::families::{
    Box2, BoxPlacement, RoadmapGraph, StraightLineTo, unit_square, unit_square_boxes,
};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde_json::Value;

use common::lazy::{Costs, Graph};

const SELECTORS: [Selector; 4] = [
    Selector::Forward,
    Selector::Reverse,
    Selector::Alternate,
    Selector::Expand,
];

fn fixture() -> Value {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/dellin-unitsquare.json"
    ))
    .expect("the fixture");
    serde_json::from_str(&text).expect("valid JSON")
}

fn boxes(value: &Value) -> Vec<Box2> {
    value
        .as_array()
        .expect("a list of boxes")
        .iter()
        .map(|b| {
            let corner = |k: usize| {
                let c = &b[k];
                [c[0].as_f64().unwrap(), c[1].as_f64().unwrap()]
            };
            (corner(0), corner(1))
        })
        .collect()
}

fn count(value: &Value) -> u64 {
    value.as_u64().expect("a count")
}

/// The example problem: its roadmap, start and goal.
fn example() -> (Value, RoadmapGraph, u32, u32) {
    let data = fixture();
    let problem = &data["example_problem"];
    let graph = unit_square(&boxes(&problem["boxes"]));
    let (start, goal) = (
        count(&problem["start"]) as u32,
        count(&problem["goal"]) as u32,
    );
    (data, graph, start, goal)
}

/// The undirected edges `(u, v)`, `u < v`, that the graph's metric was asked about, read back
/// from the edge numbering of `RoadmapGraph::connect` (undirected edge `k` is directed `2k`
/// and `2k + 1`).
struct Logged<'g> {
    inner: covplan::sweep::families::RoadmapCosts<'g>,
    edges: RefCell<BTreeSet<(u32, u32)>>,
}

impl<'g> Logged<'g> {
    fn new(graph: &'g RoadmapGraph) -> Self {
        Self {
            inner: graph.costs(),
            edges: RefCell::new(BTreeSet::new()),
        }
    }
}

impl Metric<u32, u32> for &Logged<'_> {
    fn cost(&mut self, from: &u32, to: &u32, edge: u32) -> Option<f64> {
        self.edges
            .borrow_mut()
            .insert((*from.min(to), *from.max(to)));
        (&self.inner).cost(from, to, edge)
    }
    fn estimate(&self, from: &u32, to: &u32, edge: u32) -> f64 {
        (&self.inner).estimate(from, to, edge)
    }
}

fn pairs(value: &Value) -> BTreeSet<(u32, u32)> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (count(&p[0]) as u32, count(&p[1]) as u32))
        .collect()
}

#[test]
fn the_thesis_roadmap_has_100_vertices_and_291_edges() {
    let data = fixture();
    let graph = unit_square(&[]);
    assert_eq!(graph.len() as u64, count(&data["roadmap"]["vertices"]));
    assert_eq!(graph.edge_count() as u64, count(&data["roadmap"]["edges"]));
    assert_eq!((graph.len(), graph.edge_count()), (100, 291));
    // Vertex v is Halton index v + 1: the thesis draws its start, vertex 22, at (0.90625, 0.85185).
    let [x, y] = graph.points()[22];
    assert!((x - 0.90625).abs() < 1e-15);
    assert!((y - 23.0 / 27.0).abs() < 1e-15);
}

#[test]
fn the_thesis_example_takes_34_forward_evaluations() {
    let (data, graph, start, goal) = example();
    let published = &data["example_problem"]["distinct_evaluations"];
    assert_eq!(count(&published["fwd"]), 34);
    let expected = pairs(&data["example_problem"]["evaluated_edges"]["fwd"]);

    // LRA* at infinite lookahead is LazySP with the forward selector.
    let costs = Logged::new(&graph);
    let lra = LraStar::new(&graph, &costs, StraightLineTo::new(&graph, goal))
        .lookahead(INFINITE_LOOKAHEAD)
        .search(&start, GoalState(goal))
        .unwrap();
    assert_eq!(costs.inner.evaluated(), 34);
    assert_eq!(*costs.edges.borrow(), expected);

    for undirected in [false, true] {
        let costs = Logged::new(&graph);
        let lazy = LazySp::new(&graph, &costs, StraightLineTo::new(&graph, goal))
            .undirected(undirected)
            .search(&start, GoalState(goal))
            .unwrap();
        assert_eq!(costs.inner.evaluated(), 34, "undirected: {undirected}");
        assert_eq!(lazy.stats.edge_evaluations, 34);
        assert_eq!(lazy.stats.lazy.cache_hits, 0);
        assert_eq!(*costs.edges.borrow(), expected);
        assert!((lazy.cost - lra.cost).abs() < 1e-12);
        assert_eq!(lazy.states, lra.states);
    }
}

#[test]
fn every_selector_reproduces_the_thesis_counts_and_edges() {
    // The thesis counts `eval_edge` log lines; Dellin's Expand selector logs every out-edge of
    // the frontier vertex, evaluated before or not, so its published 77 counts re-evaluations,
    // and its figure shows 58 distinct edges.
    let (data, graph, start, goal) = example();
    let problem = &data["example_problem"];
    let published = &problem["readme_counts"];
    let expected = [
        (Selector::Forward, "fwd", "fwd", 34, 34),
        (Selector::Reverse, "rev", "rev", 24, 24),
        (Selector::Alternate, "alt", "alt", 23, 23),
        (Selector::Expand, "fwdexpand", "expand", 77, 58),
    ];
    for (selector, readme, name, logged, distinct) in expected {
        assert_eq!(count(&published[readme]), logged);
        assert_eq!(count(&problem["distinct_evaluations"][name]), distinct);
        let evaluated = pairs(&problem["evaluated_edges"][name]);
        assert_eq!(evaluated.len() as u64, distinct);
        // Dijkstra inside, as in Dellin's code, and A* with the straight-line heuristic: on this
        // instance the lazy shortest paths have no ties, so both pick the same paths.
        for with_heuristic in [false, true] {
            let costs = Logged::new(&graph);
            let path = if with_heuristic {
                LazySp::new(&graph, &costs, StraightLineTo::new(&graph, goal))
                    .selector(selector)
                    .undirected(true)
                    .search(&start, GoalState(goal))
            } else {
                LazySp::new(&graph, &costs, Zero)
                    .selector(selector)
                    .undirected(true)
                    .search(&start, GoalState(goal))
            }
            .unwrap();
            let what = format!("{selector:?}, heuristic {with_heuristic}");
            let selected = path.stats.edge_evaluations + path.stats.lazy.cache_hits;
            assert_eq!(selected, logged, "{what}");
            assert_eq!(path.stats.edge_evaluations, distinct, "{what}");
            assert_eq!(costs.inner.evaluated() as u64, distinct, "{what}");
            assert_eq!(*costs.edges.borrow(), evaluated, "{what}");
            assert_eq!(path.states.first(), Some(&start));
            assert_eq!(path.states.last(), Some(&goal));
        }
    }
}

#[test]
fn dellins_boxes_all_lie_wholly_inside_the_square() {
    // Why `BoxPlacement::Inside` is the default: all 60 boxes of the thesis data lie inside the
    // unit square with sides in [0.1, 0.3]. With lower corners uniform in the square a box
    // stays inside with probability 0.8² = 0.64, all 60 with probability 0.64⁶⁰ ≈ 2e-12.
    let data = fixture();
    let mut all = boxes(&data["example_problem"]["boxes"]);
    all.extend(boxes(&data["partition_figure_field"]["boxes"]));
    for field in data["distribution_samples"]["fields"].as_array().unwrap() {
        let field = boxes(field);
        assert_eq!(field.len(), 10);
        all.extend(field);
    }
    assert_eq!(all.len(), 60);
    for (lo, hi) in &all {
        for k in 0..2 {
            assert!(0.0 <= lo[k] && hi[k] <= 1.0, "{lo:?}–{hi:?} reaches out");
            assert!((0.1..=0.3).contains(&(hi[k] - lo[k])), "{lo:?}–{hi:?}");
        }
    }
    assert!(0.64_f64.powi(60) < 3e-12);
    assert_eq!(BoxPlacement::default(), BoxPlacement::Inside);
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..100 {
        for (lo, hi) in unit_square_boxes(&mut rng, BoxPlacement::default()) {
            assert!((0..2).all(|k| 0.0 <= lo[k] && hi[k] <= 1.0));
        }
    }
}

/// `n` vertices, each ordered pair an edge with probability `p`, estimated U[1, 2]; a third
/// blocked, some at their estimate, the rest up to twice it.
fn random_directed(n: u32, p: f64, rng: &mut StdRng) -> Graph {
    let mut graph = Graph::new(n as usize);
    for u in 0..n {
        for v in 0..n {
            if u != v && rng.random_bool(p) {
                let estimate = rng.random_range(1.0..2.0);
                let cost = match rng.random_range(0..10) {
                    0..3 => None,
                    3..7 => Some(estimate),
                    _ => Some(estimate * rng.random_range(1.0..2.0)),
                };
                graph.add(u, v, estimate, cost);
            }
        }
    }
    graph
}

fn dijkstra(graph: &Graph, start: u32, goal: u32) -> Option<f64> {
    struct True<'g>(&'g Graph);
    impl Metric<u32, usize> for True<'_> {
        fn cost(&mut self, _: &u32, _: &u32, edge: usize) -> Option<f64> {
            self.0.costs[edge]
        }
    }
    Dijkstra::new(graph, True(graph))
        .search(&start, GoalState(goal))
        .ok()
        .map(|path| path.cost)
}

#[test]
fn every_selector_finds_dijkstras_cost_on_random_graphs() {
    let mut rng = StdRng::seed_from_u64(11);
    let mut solved = 0;
    for instance in 0..60 {
        let graph = random_directed(40, 0.1, &mut rng);
        let expected = dijkstra(&graph, 0, 39);
        solved += usize::from(expected.is_some());
        for selector in SELECTORS {
            let costs = Costs::new(&graph);
            let result = LazySp::new(&graph, &costs, Zero)
                .selector(selector)
                .search(&0, GoalState(39));
            let log = costs.log.borrow();
            let distinct: BTreeSet<usize> = log.iter().copied().collect();
            assert_eq!(
                distinct.len(),
                log.len(),
                "#{instance} {selector:?}: re-evaluated"
            );
            match (result, expected) {
                (Ok(path), Some(cost)) => {
                    assert!(
                        (path.cost - cost).abs() <= 1e-9 * cost,
                        "#{instance} {selector:?}: {} vs {cost}",
                        path.cost
                    );
                    let mut total = 0.0;
                    for pair in path.states.windows(2) {
                        total += graph.adjacency[pair[0] as usize]
                            .iter()
                            .filter(|&&(v, e)| v == pair[1] && distinct.contains(&e))
                            .filter_map(|&(_, e)| graph.costs[e])
                            .fold(f64::INFINITY, f64::min);
                    }
                    assert!((total - path.cost).abs() <= 1e-9 * cost, "#{instance}");
                    assert_eq!(path.stats.edge_evaluations as usize, log.len());
                }
                (Err(SearchError::NoPath { stats }), None) => {
                    assert_eq!(stats.edge_evaluations as usize, log.len());
                }
                (found, _) => panic!("#{instance} {selector:?}: {found:?}, Dijkstra {expected:?}"),
            }
        }
    }
    assert!(solved > 20, "only {solved} instances with a path");
}

#[test]
fn forward_evaluates_what_lra_star_evaluates_in_its_order() {
    // Continuous random weights leave no ties, so the forward selector and LRA* at infinite
    // lookahead must evaluate the same edges in the same order.
    let mut rng = StdRng::seed_from_u64(12);
    for instance in 0..40 {
        let graph = random_directed(40, 0.1, &mut rng);
        let log = |lazy: bool| {
            let costs = Costs::new(&graph);
            let _ = if lazy {
                LazySp::new(&graph, &costs, Zero).search(&0, GoalState(39))
            } else {
                LraStar::new(&graph, &costs, Zero)
                    .lookahead(INFINITE_LOOKAHEAD)
                    .search(&0, GoalState(39))
            };
            costs.log.take()
        };
        assert_eq!(log(true), log(false), "graph #{instance}");
    }
}

#[test]
fn undirected_evaluation_shares_an_edge_between_its_directions() {
    // On UnitSquare fields every selector finds A*'s cost, directed or undirected, and
    // undirected never evaluates more distinct edges than the metric counts.
    let mut rng = StdRng::seed_from_u64(13);
    for _ in 0..10 {
        let graph = unit_square(&unit_square_boxes(&mut rng, BoxPlacement::default()));
        let (start, goal) = (rng.random_range(0..100), rng.random_range(0..100));
        let reference = Dijkstra::new(&graph, &graph.costs())
            .search(&start, GoalState(goal))
            .ok()
            .map(|p| p.cost);
        for selector in SELECTORS {
            for undirected in [false, true] {
                let costs = graph.costs();
                let found = LazySp::new(&graph, &costs, StraightLineTo::new(&graph, goal))
                    .selector(selector)
                    .undirected(undirected)
                    .search(&start, GoalState(goal));
                let stats = match &found {
                    Ok(path) => path.stats,
                    Err(error) => *error.stats().unwrap(),
                };
                let found = found.ok().map(|p| p.cost);
                match (found, reference) {
                    (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-9),
                    (None, None) => {}
                    _ => panic!("{selector:?}: {found:?} vs {reference:?}"),
                }
                if undirected {
                    assert_eq!(stats.edge_evaluations as usize, costs.evaluated());
                } else {
                    assert!(stats.edge_evaluations as usize >= costs.evaluated());
                }
            }
        }
    }
}

#[test]
fn bad_inputs_are_errors() {
    struct RouteDependent;
    impl Metric<u32, usize> for RouteDependent {
        fn cost(&mut self, _: &u32, _: &u32, _: usize) -> Option<f64> {
            Some(1.0)
        }
        fn route_dependent(&self) -> bool {
            true
        }
    }
    let mut graph = Graph::new(3);
    graph.add(0, 1, 1.0, Some(1.0));
    graph.add(1, 2, -1.0, Some(1.0));
    let costs = Costs::new(&graph);
    assert!(matches!(
        LazySp::new(&graph, &costs, Zero).search(&0, GoalState(2)),
        Err(SearchError::InvalidEstimate { from: 1, to: 2, .. })
    ));
    assert!(matches!(
        LazySp::new(&graph, &costs, Zero).search(&7, GoalState(2)),
        Err(SearchError::StartNotInLattice { start: 7 })
    ));
    assert!(matches!(
        LazySp::new(&graph, &costs, Zero).search(&2, GoalState(0)),
        Err(SearchError::NoPath { .. })
    ));
    assert!(matches!(
        LazySp::new(&graph, &costs, Zero)
            .max_expansions(0)
            .search(&0, GoalState(2)),
        Err(SearchError::InvalidLimit { .. })
    ));
    assert!(matches!(
        LazySp::new(&graph, &costs, Zero)
            .max_expansions(1)
            .search(&0, GoalState(2)),
        Err(SearchError::ExpansionLimit { limit: 1, .. })
    ));
    let trivial = LazySp::new(&graph, &costs, Zero)
        .search(&1, GoalState(1))
        .unwrap();
    assert_eq!((trivial.states, trivial.cost), (vec![1], 0.0));
    graph.costs[0] = Some(f64::NAN);
    let costs = Costs::new(&graph);
    assert!(matches!(
        LazySp::new(&graph, &costs, Zero).search(&0, GoalState(1)),
        Err(SearchError::InvalidCost { .. })
    ));
    assert!(matches!(
        LazySp::new(&graph, RouteDependent, Zero).search(&0, GoalState(1)),
        Err(SearchError::RouteDependentMetric)
    ));
}
