//! LRA\* against Dijkstra on true costs, on random graphs whose edges cost their estimate, more
//! than it, or are blocked; its evaluation counts and determinism; and on the covariant lattice.

#![cfg(feature = "arm")]

mod common;

use std::cell::RefCell;
use std::collections::HashSet;

use covplan::search::{
    AStar, Admissibility, Dijkstra, FnHeuristic, GoalState, INFINITE_LOOKAHEAD, Lattice, LazySp,
    LraStar, Metric, SearchError, Zero,
};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use common::lazy::{Costs, Graph};

const LOOKAHEADS: [u32; 5] = [1, 2, 4, 8, INFINITE_LOOKAHEAD];

/// PartConn (Dellin & Srinivasa): `n` vertices, each pair an edge with probability `p`; an
/// edge is blocked with probability 1/2, else costs U[1, 2]; every estimate is 1.
fn part_conn(n: u32, p: f64, rng: &mut StdRng) -> Graph {
    let mut graph = Graph::new(n as usize);
    for u in 0..n {
        for v in u + 1..n {
            if rng.random_bool(p) {
                let cost = (!rng.random_bool(0.5)).then(|| rng.random_range(1.0..2.0));
                graph.connect(u, v, 1.0, cost);
            }
        }
    }
    graph
}

/// A random graph whose edges cost exactly their estimates, U[1, 5].
fn exact(n: u32, p: f64, rng: &mut StdRng) -> Graph {
    let mut graph = Graph::new(n as usize);
    for u in 0..n {
        for v in u + 1..n {
            if rng.random_bool(p) {
                let cost = rng.random_range(1.0..5.0);
                graph.connect(u, v, cost, Some(cost));
            }
        }
    }
    graph
}

/// A `side × side` 8-connected grid (estimate = length) whose middle column is blocked except
/// at `gap` (no gap: `None`); some other edges cost up to twice their length.
fn corridor(side: u32, gap: Option<u32>, rng: &mut StdRng) -> Graph {
    let id = |x: u32, y: u32| y * side + x;
    let mut graph = Graph::new((side * side) as usize);
    let wall = side / 2;
    for y in 0..side {
        for x in 0..side {
            for (dx, dy) in [(1, 0), (0, 1), (1, 1), (1, -1_i32)] {
                let nx = x + dx;
                let Some(ny) = y
                    .checked_add_signed(dy)
                    .filter(|&ny| ny < side && nx < side)
                else {
                    continue;
                };
                let length = if dx + dy.unsigned_abs() == 2 {
                    2_f64.sqrt()
                } else {
                    1.0
                };
                let crosses = (x < wall) != (nx < wall) || x == wall || nx == wall;
                let open = gap.is_some_and(|g| y == g && ny == g);
                let cost = if crosses && !open {
                    None
                } else if rng.random_bool(0.3) {
                    Some(length * rng.random_range(1.0..2.0))
                } else {
                    Some(length)
                };
                graph.connect(id(x, y), id(nx, ny), length, cost);
            }
        }
    }
    graph
}

/// Dijkstra's cost on the true costs (`None`: no path).
fn optimum(graph: &Graph, start: u32, goal: u32) -> Option<f64> {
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

/// Runs LRA* and checks its path: a chain of edges whose true costs sum to the reported cost,
/// every one evaluated, and no edge evaluated twice. Returns the cost and the evaluations.
fn lazy_search(graph: &Graph, start: u32, goal: u32, alpha: u32) -> (Option<f64>, Vec<usize>) {
    let costs = Costs::new(graph);
    let result = LraStar::new(graph, &costs, Zero)
        .lookahead(alpha)
        .search(&start, GoalState(goal));
    let evaluations = costs.evaluations();
    let unique: HashSet<usize> = evaluations.iter().copied().collect();
    assert_eq!(
        unique.len(),
        evaluations.len(),
        "α = {alpha}: an edge evaluated twice"
    );
    match result {
        Ok(path) => {
            let mut total = 0.0;
            for pair in path.states.windows(2) {
                let (_, edge) = graph.adjacency[pair[0] as usize]
                    .iter()
                    .copied()
                    .filter(|&(v, e)| v == pair[1] && unique.contains(&e))
                    .min_by(|a, b| graph.costs[a.1].partial_cmp(&graph.costs[b.1]).unwrap())
                    .expect("every edge of the path evaluated");
                total += graph.costs[edge].expect("no blocked edge on the path");
            }
            assert!((total - path.cost).abs() <= 1e-9 * total.max(1.0));
            assert_eq!(path.stats.edge_evaluations as usize, evaluations.len());
            (Some(path.cost), evaluations)
        }
        Err(SearchError::NoPath { .. }) => (None, evaluations),
        Err(error) => panic!("α = {alpha}: {error}"),
    }
}

fn assert_same(found: Option<f64>, expected: Option<f64>, what: &str) {
    match (found, expected) {
        (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-9 * b.max(1.0), "{what}: {a} vs {b}"),
        (None, None) => {}
        _ => panic!("{what}: LRA* {found:?}, Dijkstra {expected:?}"),
    }
}

#[test]
fn every_lookahead_finds_dijkstras_cost_on_part_conn_graphs() {
    let mut rng = StdRng::seed_from_u64(1);
    for instance in 0..60 {
        let graph = part_conn(40, 0.12, &mut rng);
        let expected = optimum(&graph, 0, 39);
        for alpha in LOOKAHEADS {
            let (found, _) = lazy_search(&graph, 0, 39, alpha);
            assert_same(
                found,
                expected,
                &format!("PartConn #{instance}, α = {alpha}"),
            );
        }
    }
}

/// An infinite estimate says an edge is known to be blocked: LRA\* (every lookahead) and LazySP
/// drop it unevaluated and still find Dijkstra's cost; every other edge is evaluated at most
/// once, as before.
#[test]
fn infinite_estimates_are_blocked_edges_never_evaluated() {
    let mut rng = StdRng::seed_from_u64(7);
    for instance in 0..40 {
        let mut graph = part_conn(40, 0.12, &mut rng);
        // Half the blocked edges are known to be: a pair's two directed edges alike.
        for edge in (0..graph.costs.len()).step_by(2) {
            if graph.costs[edge].is_none() && rng.random_bool(0.5) {
                graph.estimates[edge] = f64::INFINITY;
                graph.estimates[edge + 1] = f64::INFINITY;
            }
        }
        let known: HashSet<usize> = (0..graph.estimates.len())
            .filter(|&e| graph.estimates[e].is_infinite())
            .collect();
        let expected = optimum(&graph, 0, 39);
        for alpha in LOOKAHEADS {
            let (found, evaluated) = lazy_search(&graph, 0, 39, alpha);
            let what = format!("#{instance}, α = {alpha}");
            assert_same(found, expected, &what);
            assert!(evaluated.iter().all(|e| !known.contains(e)), "{what}");
        }
        for undirected in [false, true] {
            let costs = Costs::new(&graph);
            let found = LazySp::new(&graph, &costs, Zero)
                .undirected(undirected)
                .search(&0, GoalState(39))
                .ok()
                .map(|path| path.cost);
            let what = format!("#{instance}, LazySP, undirected {undirected}");
            assert_same(found, expected, &what);
            assert!(
                costs.evaluations().iter().all(|e| !known.contains(e)),
                "{what}"
            );
        }
    }
}

#[test]
fn exact_estimates_with_infinite_lookahead_evaluate_only_the_path() {
    let mut rng = StdRng::seed_from_u64(2);
    for instance in 0..40 {
        let graph = exact(50, 0.1, &mut rng);
        let expected = optimum(&graph, 0, 49);
        for alpha in LOOKAHEADS {
            let (found, evaluations) = lazy_search(&graph, 0, 49, alpha);
            assert_same(found, expected, &format!("exact #{instance}, α = {alpha}"));
            if alpha == INFINITE_LOOKAHEAD
                && let Some(cost) = found
            {
                let path = LraStar::new(&graph, &Costs::new(&graph), Zero)
                    .lookahead(alpha)
                    .search(&0, GoalState(49))
                    .unwrap();
                assert!((path.cost - cost).abs() < 1e-12);
                assert_eq!(evaluations.len(), path.states.len() - 1, "#{instance}");
            }
        }
    }
}

#[test]
fn blocked_corridors_reroute_or_report_no_path() {
    let mut rng = StdRng::seed_from_u64(3);
    for gap in [Some(7), Some(0), None] {
        let graph = corridor(15, gap, &mut rng);
        let (start, goal) = (15 * 7, 15 * 7 + 14);
        let expected = optimum(&graph, start, goal);
        assert_eq!(expected.is_some(), gap.is_some());
        for alpha in LOOKAHEADS {
            let (found, _) = lazy_search(&graph, start, goal, alpha);
            assert_same(
                found,
                expected,
                &format!("corridor gap {gap:?}, α = {alpha}"),
            );
        }
    }
}

#[test]
fn inflated_estimates_cost_at_most_epsilon_times_the_optimum() {
    let mut rng = StdRng::seed_from_u64(4);
    let epsilon = 1.5;
    for _ in 0..30 {
        let mut graph = exact(40, 0.12, &mut rng);
        for (estimate, cost) in graph.estimates.iter_mut().zip(&graph.costs) {
            *estimate = cost.unwrap() * rng.random_range(1.0..epsilon);
        }
        let Some(expected) = optimum(&graph, 0, 39) else {
            continue;
        };
        for alpha in LOOKAHEADS {
            let (found, _) = lazy_search(&graph, 0, 39, alpha);
            let found = found.unwrap();
            assert!(
                found <= epsilon * expected + 1e-9,
                "α = {alpha}: {found} > ε·{expected}"
            );
        }
    }
}

#[test]
fn estimates_above_and_below_the_costs_stay_within_epsilon() {
    // Edges cheaper and costlier than their estimates, and blocked ones, in one graph: the repair
    // keeps some cuts expanded and expands others again, and the tree checks (debug builds) run
    // after every iteration.
    let mut rng = StdRng::seed_from_u64(8);
    let epsilon = 1.5;
    let mut checked = 0;
    for _ in 0..40 {
        let mut graph = exact(40, 0.15, &mut rng);
        for (estimate, cost) in graph.estimates.iter_mut().zip(graph.costs.iter_mut()) {
            *estimate = cost.unwrap() * rng.random_range(1.0 / epsilon..epsilon);
            if rng.random_bool(0.2) {
                *cost = None;
            }
        }
        let expected = optimum(&graph, 0, 39);
        for alpha in LOOKAHEADS {
            let (found, _) = lazy_search(&graph, 0, 39, alpha);
            match (found, expected) {
                (Some(found), Some(expected)) => assert!(
                    found <= epsilon * expected + 1e-9 && found >= expected - 1e-9,
                    "α = {alpha}: {found} outside [1, ε]·{expected}"
                ),
                (None, None) => {}
                _ => panic!("α = {alpha}: LRA* {found:?}, Dijkstra {expected:?}"),
            }
        }
        checked += usize::from(expected.is_some());
    }
    assert!(checked > 20, "only {checked} graphs with a path");
}

/// LazySP with the forward selector, written independently of LRA\*: Dijkstra on the lazy
/// weights (true costs where evaluated, estimates elsewhere, each directed edge on its own),
/// then evaluate the first unevaluated edge of the path; until the path is evaluated or there
/// is none. Returns the evaluated edges in order.
fn lazy_sp_forward(graph: &Graph, start: u32, goal: u32) -> Vec<usize> {
    let n = graph.adjacency.len();
    let mut known: Vec<Option<Option<f64>>> = vec![None; graph.costs.len()];
    let mut order = Vec::new();
    loop {
        let mut distance = vec![f64::INFINITY; n];
        let mut via = vec![usize::MAX; n];
        let mut done = vec![false; n];
        distance[start as usize] = 0.0;
        while let Some(u) = (0..n)
            .filter(|&v| !done[v] && distance[v] < f64::INFINITY)
            .min_by(|&a, &b| distance[a].total_cmp(&distance[b]))
        {
            done[u] = true;
            for &(v, edge) in &graph.adjacency[u] {
                let weight = match known[edge] {
                    Some(Some(cost)) => cost,
                    Some(None) => continue,
                    None => graph.estimates[edge],
                };
                if distance[u] + weight < distance[v as usize] {
                    distance[v as usize] = distance[u] + weight;
                    via[v as usize] = edge;
                }
            }
        }
        if distance[goal as usize] == f64::INFINITY {
            return order;
        }
        let mut path = Vec::new();
        let mut v = goal as usize;
        while v != start as usize {
            let edge = via[v];
            path.push(edge);
            v = (0..n)
                .find(|&u| {
                    graph.adjacency[u]
                        .iter()
                        .any(|&(w, e)| e == edge && w as usize == v)
                })
                .unwrap();
        }
        let Some(&first) = path.iter().rev().find(|&&edge| known[edge].is_none()) else {
            return order;
        };
        known[first] = Some(graph.costs[first]);
        order.push(first);
    }
}

#[test]
fn infinite_lookahead_evaluates_the_edges_lazy_sp_evaluates_in_its_order() {
    // Continuous random weights leave no ties, so both must pick the same edges. Edges free at
    // their estimates exercise evaluating a goal's path edge after edge, and the heuristic (a
    // fraction of the distance to the goal on estimates: consistent) the A* order.
    let mut rng = StdRng::seed_from_u64(7);
    for instance in 0..40 {
        let n = 40;
        let goal = n as u32 - 1;
        let mut graph = Graph::new(n);
        for u in 0..n as u32 {
            for v in u + 1..n as u32 {
                if rng.random_bool(0.12) {
                    for (a, b) in [(u, v), (v, u)] {
                        let estimate = rng.random_range(1.0..2.0);
                        let cost = match rng.random_range(0..10) {
                            0..3 => None,
                            3..7 => Some(estimate),
                            _ => Some(estimate * rng.random_range(1.0..2.0)),
                        };
                        graph.add(a, b, estimate, cost);
                    }
                }
            }
        }
        let to_goal = estimated_distances_to(&graph, goal);
        let heuristic = FnHeuristic::declared(
            |v: &u32| 0.9 * to_goal[*v as usize],
            Admissibility::Consistent,
        );
        let costs = Costs::new(&graph);
        let _ = LraStar::new(&graph, &costs, heuristic)
            .lookahead(INFINITE_LOOKAHEAD)
            .search(&0, GoalState(goal));
        assert_eq!(
            costs.evaluations(),
            lazy_sp_forward(&graph, 0, goal),
            "graph #{instance}"
        );
    }
}

/// LRA\* rebuilt from scratch after every evaluation, written independently of `LraStar` (no
/// tree upkeep, no repair): a best-first search on the lazy weights, where a vertex whose path
/// carries `alpha` unevaluated edges (or a goal) waits on the frontier, runs until the
/// frontier's best key is no larger than every vertex left to extend; the frontier's best then
/// has the first unevaluated edge of its path evaluated (a goal's every one in turn, until one
/// costs other than its estimate). Keys are `(g + h, vertex)`. Returns the evaluated edges in
/// order.
fn lra_from_scratch(
    graph: &Graph,
    start: u32,
    goal: u32,
    alpha: u32,
    heuristic: &[f64],
) -> Vec<usize> {
    let count = graph.adjacency.len();
    let mut known: Vec<Option<Option<f64>>> = vec![None; graph.costs.len()];
    let mut order = Vec::new();
    loop {
        let mut cost = vec![f64::INFINITY; count];
        let mut budget = vec![0_u32; count];
        let mut via = vec![(usize::MAX, u32::MAX); count];
        let mut expanded = vec![false; count];
        cost[start as usize] = 0.0;
        let waits = |v: usize, budget: &[u32]| v == goal as usize || budget[v] >= alpha;
        let best = |waiting: bool, cost: &[f64], budget: &[u32], expanded: &[bool]| {
            let key = |v: usize| cost[v] + heuristic[v];
            (0..count)
                .filter(|&v| cost[v] < f64::INFINITY && heuristic[v] < f64::INFINITY)
                .filter(|&v| !expanded[v] && waits(v, budget) == waiting)
                .min_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)))
        };
        while let Some(u) = best(false, &cost, &budget, &expanded) {
            let key = |v: usize| cost[v] + heuristic[v];
            if best(true, &cost, &budget, &expanded).is_some_and(|x| key(u) >= key(x)) {
                break;
            }
            expanded[u] = true;
            for &(v, edge) in &graph.adjacency[u] {
                let (weight, pending) = match known[edge] {
                    Some(Some(evaluated)) => (evaluated, 0),
                    Some(None) => continue,
                    None => (graph.estimates[edge], 1),
                };
                let v = v as usize;
                if cost[u] + weight < cost[v] && heuristic[v] < f64::INFINITY {
                    cost[v] = cost[u] + weight;
                    budget[v] = budget[u] + pending;
                    via[v] = (edge, u as u32);
                    expanded[v] = false;
                }
            }
        }
        let Some(x) = best(true, &cost, &budget, &expanded) else {
            return order;
        };
        let mut pending = Vec::new();
        let mut v = x;
        while v != start as usize {
            let (edge, parent) = via[v];
            if known[edge].is_none() {
                pending.push(edge);
            }
            v = parent as usize;
        }
        if pending.is_empty() {
            return order;
        }
        for &edge in pending.iter().rev() {
            known[edge] = Some(graph.costs[edge]);
            order.push(edge);
            if x != goal as usize || graph.costs[edge] != Some(graph.estimates[edge]) {
                break;
            }
        }
    }
}

#[test]
fn every_lookahead_evaluates_what_lra_rebuilt_from_scratch_evaluates() {
    // The repair keeps the tree's work across evaluations; rebuilding the tree after each one
    // must pick the same edges in the same order. Continuous random weights leave no ties; edges
    // cost their estimate, less, more (up to twenty times, as on the covariant lattice) or are
    // blocked; the heuristic is zero or a fraction of the distance on the estimates.
    let mut rng = StdRng::seed_from_u64(11);
    let mut evaluated = 0;
    for instance in 0..60 {
        let n = 30;
        let goal = n as u32 - 1;
        let mut graph = Graph::new(n);
        let rise = if instance % 2 == 0 { 2.0 } else { 20.0 };
        for u in 0..n as u32 {
            for v in u + 1..n as u32 {
                if rng.random_bool(0.15) {
                    for (a, b) in [(u, v), (v, u)] {
                        let estimate = rng.random_range(1.0..2.0);
                        let cost = match rng.random_range(0..10) {
                            0..2 => None,
                            2..4 => Some(estimate),
                            _ => Some(estimate * rng.random_range(0.5..rise)),
                        };
                        graph.add(a, b, estimate, cost);
                    }
                }
            }
        }
        let to_goal = estimated_distances_to(&graph, goal);
        let guided: Vec<f64> = to_goal.iter().map(|d| 0.9 * d).collect();
        let blind: Vec<f64> = to_goal
            .iter()
            .map(|d| if d.is_finite() { 0.0 } else { f64::INFINITY })
            .collect();
        for values in [&guided, &blind] {
            let heuristic =
                FnHeuristic::declared(|v: &u32| values[*v as usize], Admissibility::Consistent);
            for alpha in [1, 2, 3, 5, INFINITE_LOOKAHEAD] {
                let costs = Costs::new(&graph);
                let _ = LraStar::new(&graph, &costs, heuristic)
                    .lookahead(alpha)
                    .search(&0, GoalState(goal));
                let expected = lra_from_scratch(&graph, 0, goal, alpha, values);
                evaluated += expected.len();
                assert_eq!(
                    costs.evaluations(),
                    expected,
                    "graph #{instance}, α = {alpha}"
                );
            }
        }
    }
    assert!(evaluated > 1000, "only {evaluated} evaluations compared");
}

/// Each vertex's distance to `goal` on the estimates (infinite where there is no path).
fn estimated_distances_to(graph: &Graph, goal: u32) -> Vec<f64> {
    let n = graph.adjacency.len();
    let mut distance = vec![f64::INFINITY; n];
    distance[goal as usize] = 0.0;
    // Bellman–Ford: small graphs.
    for _ in 0..n {
        for u in 0..n {
            for &(v, edge) in &graph.adjacency[u] {
                let through = graph.estimates[edge] + distance[v as usize];
                if through < distance[u] {
                    distance[u] = through;
                }
            }
        }
    }
    distance
}

/// A graph that counts how often each state's successors are listed (once per expansion),
/// and, if `fickle`, lists them in reverse from the second time on.
struct Watched {
    graph: Graph,
    fickle: bool,
    listings: RefCell<Vec<u32>>,
}

impl Watched {
    fn new(graph: Graph, fickle: bool) -> Self {
        let listings = RefCell::new(vec![0; graph.adjacency.len()]);
        Self {
            graph,
            fickle,
            listings,
        }
    }
}

impl Lattice for Watched {
    type State = u32;
    type Edge = usize;
    fn successors(&self, state: &u32, out: &mut Vec<(u32, usize)>) {
        let mut listings = self.listings.borrow_mut();
        let start = out.len();
        self.graph.successors(state, out);
        if self.fickle && listings[*state as usize] > 0 {
            out[start..].reverse();
        }
        listings[*state as usize] += 1;
    }
    fn index_count(&self) -> Option<usize> {
        self.graph.index_count()
    }
    fn index_of(&self, state: &u32) -> Option<usize> {
        self.graph.index_of(state)
    }
    fn state_at(&self, index: usize) -> Option<u32> {
        self.graph.state_at(index)
    }
}

#[test]
fn successors_listed_differently_on_a_second_expansion_are_an_error() {
    // 0 → 1 is estimated above its cost, so once it is evaluated vertex 1 (already expanded at
    // lookahead 2) gets a lower cost and is expanded again.
    let mut graph = Graph::new(5);
    graph.connect(0, 1, 5.0, Some(1.0));
    graph.connect(1, 2, 1.0, Some(1.0));
    graph.connect(1, 3, 1.0, Some(1.0));
    graph.connect(2, 4, 1.0, Some(1.0));
    let costs = Costs::new(&graph);
    let fickle = Watched::new(graph.clone(), true);
    let result = LraStar::new(&fickle, &costs, Zero)
        .lookahead(2)
        .search(&0, GoalState(4));
    assert_eq!(result, Err(SearchError::SuccessorsChanged { state: 1 }));
    // The same lattice listing its successors the same way every time is fine.
    let steady = Watched::new(graph.clone(), false);
    let path = LraStar::new(&steady, &costs, Zero)
        .lookahead(2)
        .search(&0, GoalState(4))
        .unwrap();
    assert!((path.cost - 3.0).abs() < 1e-12);
    assert_eq!(
        steady.listings.borrow()[1],
        2,
        "vertex 1 was not expanded again"
    );
    assert_eq!(path.stats.lazy.reexpanded, reexpansions(&steady));
    assert!(path.stats.lazy.reexpanded >= 1);
}

/// The expansions of `watched`'s vertices beyond the first of each.
fn reexpansions(watched: &Watched) -> u64 {
    let listings = watched.listings.borrow();
    listings
        .iter()
        .map(|&k| u64::from(k.saturating_sub(1)))
        .sum()
}

#[test]
fn re_expansions_are_counted() {
    // Estimates above and below the costs make the tree's costs fall as well as rise, so some
    // vertices are expanded again; the count equals the listings beyond each vertex's first.
    let mut rng = StdRng::seed_from_u64(12);
    let mut total = 0;
    for _ in 0..30 {
        let n = 60;
        let mut graph = Graph::new(n);
        for _ in 0..240 {
            let (u, v) = (rng.random_range(0..n as u32), rng.random_range(0..n as u32));
            let cost = rng.random_range(1.0..5.0);
            graph.connect(u, v, cost * rng.random_range(0.5..2.0), Some(cost));
        }
        for alpha in LOOKAHEADS {
            let costs = Costs::new(&graph);
            let watched = Watched::new(graph.clone(), false);
            let found = LraStar::new(&watched, &costs, Zero)
                .lookahead(alpha)
                .search(&0, GoalState(n as u32 - 1));
            let stats = match found {
                Ok(path) => path.stats,
                Err(SearchError::NoPath { stats }) => stats,
                Err(error) => panic!("{error}"),
            };
            assert_eq!(stats.lazy.reexpanded, reexpansions(&watched), "α = {alpha}");
            total += stats.lazy.reexpanded;
        }
    }
    assert!(total > 0, "no instance expanded a vertex again");
}

#[test]
fn costlier_edges_keep_the_expanded_vertices_expanded() {
    // On a tree every vertex has one route, so a costlier edge only raises the costs below it:
    // the repair keeps those vertices expanded, and none is expanded twice.
    let mut rng = StdRng::seed_from_u64(6);
    for instance in 0..20 {
        let n = 200;
        let mut graph = Graph::new(n);
        for v in 1..n as u32 {
            let estimate = rng.random_range(1.0..5.0);
            let cost = estimate * rng.random_range(1.0..3.0);
            graph.connect(rng.random_range(0..v), v, estimate, Some(cost));
        }
        let goal = n as u32 - 1;
        let expected = optimum(&graph, 0, goal);
        for alpha in LOOKAHEADS {
            let costs = Costs::new(&graph);
            let watched = Watched::new(graph.clone(), false);
            let path = LraStar::new(&watched, &costs, Zero)
                .lookahead(alpha)
                .search(&0, GoalState(goal))
                .unwrap();
            assert_same(Some(path.cost), expected, &format!("tree #{instance}"));
            let listings = watched.listings.borrow();
            let most = listings.iter().max().copied().unwrap_or(0);
            assert_eq!(
                most, 1,
                "tree #{instance}, α = {alpha}: a vertex expanded {most} times"
            );
            assert_eq!(
                path.stats.expansions,
                listings.iter().map(|&k| u64::from(k)).sum::<u64>()
            );
            assert_eq!(path.stats.lazy.reexpanded, 0);
        }
    }
}

#[test]
fn identical_inputs_give_identical_evaluation_sequences() {
    let mut rng = StdRng::seed_from_u64(5);
    let graph = part_conn(60, 0.1, &mut rng);
    for alpha in LOOKAHEADS {
        let (a, first) = lazy_search(&graph, 0, 59, alpha);
        let (b, second) = lazy_search(&graph, 0, 59, alpha);
        assert_eq!(a, b);
        assert_eq!(first, second, "α = {alpha}");
    }
}

#[test]
fn lookahead_trades_evaluations_for_upkeep_on_average() {
    let mut rng = StdRng::seed_from_u64(6);
    let mut evaluations = [0usize; 5];
    for _ in 0..40 {
        let graph = part_conn(60, 0.1, &mut rng);
        for (i, alpha) in LOOKAHEADS.into_iter().enumerate() {
            evaluations[i] += lazy_search(&graph, 0, 59, alpha).1.len();
        }
    }
    // Soft: larger lookahead, fewer evaluations (LRA*'s authors say "typically"), compared on totals.
    assert!(evaluations[4] <= evaluations[0], "{evaluations:?}");
}

#[test]
fn trivial_and_invalid_inputs() {
    let mut rng = StdRng::seed_from_u64(7);
    let graph = exact(10, 0.5, &mut rng);
    let costs = Costs::new(&graph);
    let path = LraStar::new(&graph, &costs, Zero)
        .search(&3, GoalState(3))
        .unwrap();
    assert_eq!(
        (path.states, path.cost, path.stats.edge_evaluations),
        (vec![3], 0.0, 0)
    );
    assert!(matches!(
        LraStar::new(&graph, &costs, Zero)
            .lookahead(0)
            .search(&0, GoalState(9)),
        Err(SearchError::InvalidLookahead)
    ));
    let mut negative = graph.clone();
    negative.estimates[0] = -1.0;
    let start = negative
        .adjacency
        .iter()
        .position(|a| a.iter().any(|&(_, e)| e == 0))
        .unwrap();
    assert!(matches!(
        LraStar::new(&negative, &Costs::new(&negative), Zero)
            .search(&(start as u32), GoalState(99)),
        Err(SearchError::InvalidEstimate { .. })
    ));
    let mut isolated = Graph::new(3);
    isolated.connect(0, 1, 1.0, Some(1.0));
    for alpha in LOOKAHEADS {
        assert!(matches!(
            LraStar::new(&isolated, &Costs::new(&isolated), Zero)
                .lookahead(alpha)
                .search(&0, GoalState(2)),
            Err(SearchError::NoPath { .. })
        ));
    }
}

#[test]
fn an_admissible_heuristic_keeps_lra_optimal() {
    // Grid corridor with a heuristic: straight-line distance in the grid (admissible: every
    // cost is at least the length).
    let mut rng = StdRng::seed_from_u64(8);
    let side = 15;
    let graph = corridor(side, Some(3), &mut rng);
    let (start, goal) = (side * 7, side * 7 + 14);
    let expected = optimum(&graph, start, goal);
    let h = |v: &u32| {
        let (x, y) = (f64::from(v % side), f64::from(v / side));
        let (gx, gy) = (f64::from(goal % side), f64::from(goal / side));
        (x - gx).hypot(y - gy)
    };
    for alpha in LOOKAHEADS {
        let costs = Costs::new(&graph);
        let heuristic = FnHeuristic::declared(h, Admissibility::Consistent);
        let found = LraStar::new(&graph, &costs, heuristic)
            .lookahead(alpha)
            .search(&start, GoalState(goal))
            .map(|p| p.cost)
            .ok();
        assert_same(found, expected, &format!("α = {alpha} with h"));
        let astar = AStar::new(&graph, &Costs::new(&graph), FnHeuristic::new(h))
            .search(&start, GoalState(goal))
            .unwrap();
        assert!(costs.evaluations().len() <= astar.stats.edge_evaluations as usize);
    }
}

#[test]
fn on_the_canonical_covariant_lattice_every_lookahead_finds_astars_cost() {
    use covplan::kinematics::{Covariance, IkSettings, Joints, PlanarArm, Pose};
    use covplan::lattice::Se2Lattice;
    use covplan::metric::{ArmMetric, ArmNodes, CertifiedBound, EdgeCost, IkPolicy};
    use std::f64::consts::FRAC_PI_2;

    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let (start, goal) = (
        Pose::new(1.2, 1.0, FRAC_PI_2),
        Pose::new(-1.2, 1.0, FRAC_PI_2),
    );
    let reference = arm
        .solve_canonical(
            &start,
            &Joints::from([0.0, 1.0, 0.0]),
            &sigma,
            &IkSettings::default(),
        )
        .unwrap();
    // Coarse (h = 0.3), so that the debug build's tree checks after every iteration stay quick.
    let lattice = Se2Lattice::covering(0.3, 4, [1.2, 1.0], [-2.4, 2.4], [-2.4, 2.4]).unwrap();
    let nodes = ArmNodes::new(
        arm,
        sigma,
        lattice,
        IkPolicy::Canonical { reference },
        IkSettings::default(),
    )
    .unwrap();
    let (s, g) = nodes.query(&start, &goal).unwrap();
    let metric = ArmMetric::new(&nodes, EdgeCost::default()).unwrap();
    let astar = AStar::new(nodes.lattice(), metric, CertifiedBound::new(&metric, g))
        .search(&s, GoalState(g))
        .unwrap();
    for alpha in LOOKAHEADS {
        let lazy = LraStar::new(nodes.lattice(), metric, CertifiedBound::new(&metric, g))
            .lookahead(alpha)
            .search(&s, GoalState(g))
            .unwrap();
        assert!(
            (lazy.cost - astar.cost).abs() <= 1e-9 * astar.cost,
            "α = {alpha}: {} vs A* {}",
            lazy.cost,
            astar.cost
        );
        assert!(lazy.stats.edge_evaluations < astar.stats.edge_evaluations);
    }
}

#[test]
fn an_inconsistent_admissible_heuristic_keeps_lra_optimal() {
    // h = the exact cost to go on true costs scaled by a random factor in [0, 1] per vertex:
    // admissible but not consistent, so LRA* meets cheaper lazy paths to vertices it has already
    // expanded and must re-open them without losing their successors' edges.
    let mut rng = StdRng::seed_from_u64(9);
    let mut reopened = 0;
    for instance in 0..80 {
        let graph = if instance % 2 == 0 {
            exact(40, 0.15, &mut rng)
        } else {
            part_conn(40, 0.12, &mut rng)
        };
        let to_go: Vec<f64> = (0..40)
            .map(|v| {
                optimum(&graph, v, 39).map_or(f64::INFINITY, |c| c * rng.random_range(0.0..1.0))
            })
            .collect();
        let expected = optimum(&graph, 0, 39);
        for alpha in LOOKAHEADS {
            let heuristic =
                FnHeuristic::declared(|v: &u32| to_go[*v as usize], Admissibility::Admissible);
            let costs = Costs::new(&graph);
            let result = LraStar::new(&graph, &costs, heuristic)
                .lookahead(alpha)
                .search(&0, GoalState(39));
            if let Ok(path) = &result {
                reopened += path.stats.reopened;
            }
            let found = result.map(|path| path.cost).ok();
            assert_same(
                found,
                expected,
                &format!("#{instance}, α = {alpha}, exact h"),
            );
        }
    }
    assert!(
        reopened > 0,
        "the heuristic never made LRA* re-open a vertex"
    );
}

#[test]
fn route_dependent_metrics_are_refused() {
    struct RouteDependent;
    impl Metric<u32, usize> for RouteDependent {
        fn cost(&mut self, _: &u32, _: &u32, _: usize) -> Option<f64> {
            Some(1.0)
        }
        fn route_dependent(&self) -> bool {
            true
        }
    }
    let mut graph = Graph::new(2);
    graph.connect(0, 1, 1.0, Some(1.0));
    assert!(matches!(
        LraStar::new(&graph, RouteDependent, Zero).search(&0, GoalState(1)),
        Err(SearchError::RouteDependentMetric)
    ));
}
