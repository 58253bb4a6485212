//! Grids: successor counts and lists against brute force, obstacles, the exactness, consistency
//! and admissibility of `GridDistance`, hashed multipliers, grid errors, cells of another grid,
//! and a comparison with the `pathfinding` crate as a second independent oracle.
//!
//! Every expected value here is either derived by hand (the comment next to it says how) or
//! computed by an independent route (the `pathfinding` crate, a brute-force neighbour list).

#![allow(
    clippy::float_cmp,
    reason = "costs compared exactly are sums of exactly representable values, derived by hand"
)]

mod common;

use std::collections::BTreeSet;

use approx::assert_relative_eq;
use covplan::lattice::{Cell, Grid, GridDistance, GridError, Neighbourhood};
use covplan::search::{
    AStar, Dijkstra, GoalState, Heuristic, Lattice, Metric, QueueKind, SearchError,
};
use ordered_float::OrderedFloat;

use common::search::QUEUES;

// ---------------------------------------------------------------------------------------------
// Grids

fn successor_count<const D: usize>(grid: &Grid<D>, coords: [u32; D]) -> usize {
    let mut out = Vec::new();
    grid.successors(&grid.cell(coords).unwrap(), &mut out);
    out.len()
}

#[test]
fn grid_successor_counts() {
    // 2-D, 8-connected: all 8 around an interior cell, 3 at a corner, 5 on an edge.
    let full = Grid::new([5, 6], Neighbourhood::Full).unwrap();
    assert_eq!(successor_count(&full, [2, 3]), 8);
    for corner in [[0, 0], [4, 0], [0, 5], [4, 5]] {
        assert_eq!(successor_count(&full, corner), 3, "corner {corner:?}");
    }
    for edge in [[0, 2], [4, 3], [2, 0], [1, 5]] {
        assert_eq!(successor_count(&full, edge), 5, "edge {edge:?}");
    }
    // 2-D, 4-connected: 4 inside, 2 at a corner, 3 on an edge.
    let orth = Grid::new([5, 6], Neighbourhood::Orthogonal).unwrap();
    assert_eq!(successor_count(&orth, [2, 3]), 4);
    for corner in [[0, 0], [4, 0], [0, 5], [4, 5]] {
        assert_eq!(successor_count(&orth, corner), 2, "corner {corner:?}");
    }
    assert_eq!(successor_count(&orth, [0, 2]), 3);
    // 3-D, 26-connected: 26 inside, 7 at a corner (2³ − 1), 17 on a face (3² · 2 − 1), 11 on an
    // edge (3 · 2 · 2 − 1).
    let full3 = Grid::new([4, 4, 4], Neighbourhood::Full).unwrap();
    assert_eq!(successor_count(&full3, [1, 2, 1]), 26);
    for corner in [[0, 0, 0], [3, 3, 3], [0, 3, 0], [3, 0, 3]] {
        assert_eq!(successor_count(&full3, corner), 7, "corner {corner:?}");
    }
    assert_eq!(successor_count(&full3, [0, 1, 2]), 17);
    assert_eq!(successor_count(&full3, [0, 0, 2]), 11);
    // 3-D, 6-connected.
    let orth3 = Grid::new([4, 4, 4], Neighbourhood::Orthogonal).unwrap();
    assert_eq!(successor_count(&orth3, [1, 2, 1]), 6);
    assert_eq!(successor_count(&orth3, [0, 0, 0]), 3);
    // Steps: 3^D − 1 and 2·D of them.
    assert_eq!(full3.steps().len(), 26);
    assert_eq!(orth3.steps().len(), 6);
    // A single cell has no successors; an axis of length 1 is flat.
    let single = Grid::new([1, 1], Neighbourhood::Full).unwrap();
    assert_eq!(successor_count(&single, [0, 0]), 0);
    let flat = Grid::new([1, 5], Neighbourhood::Full).unwrap();
    assert_eq!(successor_count(&flat, [0, 2]), 2);
}

/// The successors of every cell are exactly the in-grid cells at Chebyshev (full) or Manhattan
/// (orthogonal) distance 1, each once, with edge costs `sqrt(axes changed) × multiplier`.
fn check_neighbours_brute_force<const D: usize>(dims: [u32; D], neighbourhood: Neighbourhood) {
    let grid = Grid::new(dims, neighbourhood)
        .unwrap()
        .with_hashed_multipliers(3, 0.5..2.0)
        .unwrap();
    let mut metric = grid.metric();
    let mut out = Vec::new();
    for index in 0..grid.len() as u32 {
        let cell = Cell(index);
        let here = grid.coords(cell);
        assert_eq!(grid.cell(here), Some(cell));
        out.clear();
        grid.successors(&cell, &mut out);
        let got: Vec<_> = out.iter().map(|&(c, _)| c).collect();
        let unique: BTreeSet<_> = got.iter().copied().collect();
        assert_eq!(unique.len(), got.len(), "duplicate successor of {here:?}");
        let expected: BTreeSet<_> = (0..grid.len() as u32)
            .map(Cell)
            .filter(|&other| {
                let there = grid.coords(other);
                let diffs: Vec<u32> = (0..D).map(|a| here[a].abs_diff(there[a])).collect();
                let changed = diffs.iter().filter(|&&d| d > 0).count();
                match neighbourhood {
                    Neighbourhood::Full => changed > 0 && diffs.iter().all(|&d| d <= 1),
                    _ => diffs.iter().sum::<u32>() == 1,
                }
            })
            .collect();
        assert_eq!(unique, expected, "successors of {here:?} in {dims:?}");
        for &(next, step) in &out {
            let there = grid.coords(next);
            let changed = (0..D).filter(|&a| here[a] != there[a]).count();
            let cost = metric.cost(&cell, &next, step).unwrap();
            assert_relative_eq!(
                cost,
                (changed as f64).sqrt() * grid.multiplier(next).unwrap(),
                max_relative = 1e-15
            );
            // The metric's estimate is a lower bound.
            assert!(metric.estimate(&cell, &next, step) <= cost);
        }
    }
}

#[test]
fn grid_successors_match_brute_force() {
    check_neighbours_brute_force([7], Neighbourhood::Full);
    check_neighbours_brute_force([7], Neighbourhood::Orthogonal);
    check_neighbours_brute_force([5, 4], Neighbourhood::Full);
    check_neighbours_brute_force([5, 4], Neighbourhood::Orthogonal);
    check_neighbours_brute_force([1, 4], Neighbourhood::Full);
    check_neighbours_brute_force([4, 3, 3], Neighbourhood::Full);
    check_neighbours_brute_force([4, 3, 3], Neighbourhood::Orthogonal);
    check_neighbours_brute_force([3, 2, 2, 3], Neighbourhood::Full);
}

#[test]
fn obstacles_force_a_detour() {
    // A 5 × 5 grid with a wall at x = 2, y = 0..=3 (infinite multipliers); the only way from
    // (0, 0) to (4, 0) is through the gap at (2, 4).
    let wall = |x: u32, y: u32| x == 2 && y <= 3;
    for (neighbourhood, expected) in [
        // 4-connected: (0,0) → (2,4) is 2 + 4 = 6 steps, (2,4) → (4,0) another 6.
        (Neighbourhood::Orthogonal, 12.0),
        // 8-connected: each half has coordinate differences (2, 4): 2 diagonal and 2 straight
        // steps, so 2·(2√2 + 2).
        (Neighbourhood::Full, 4.0 * 2f64.sqrt() + 4.0),
    ] {
        let plain = Grid::new([5, 5], neighbourhood).unwrap();
        let multipliers = (0..plain.len() as u32)
            .map(|i| {
                let [x, y] = plain.coords(Cell(i));
                if wall(x, y) { f64::INFINITY } else { 1.0 }
            })
            .collect();
        let grid = plain.with_multipliers(multipliers).unwrap();
        let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([4, 0]).unwrap());
        for queue in QUEUES {
            let dijkstra = Dijkstra::new(&grid, grid.metric())
                .queue(queue)
                .search(&start, GoalState(goal))
                .unwrap();
            let astar = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
                .queue(queue)
                .search(&start, GoalState(goal))
                .unwrap();
            for path in [dijkstra, astar] {
                assert_relative_eq!(path.cost, expected, max_relative = 1e-12);
                assert!(path.states.contains(&grid.cell([2, 4]).unwrap()));
                for &cell in &path.states {
                    let [x, y] = grid.coords(cell);
                    assert!(!wall(x, y), "path through the obstacle at ({x}, {y})");
                }
            }
        }
        // Without the wall the straight line costs 4.
        let open = Grid::new([5, 5], neighbourhood).unwrap();
        assert_eq!(dijkstra_cost(&open, start, goal), 4.0);
    }
    // A goal walled in on all sides is unreachable.
    let plain = Grid::new([5, 5], Neighbourhood::Full).unwrap();
    let multipliers = (0..plain.len() as u32)
        .map(|i| {
            let [x, y] = plain.coords(Cell(i));
            let ring = x.abs_diff(3) <= 1 && y.abs_diff(3) <= 1 && (x, y) != (3, 3);
            if ring { f64::INFINITY } else { 1.0 }
        })
        .collect();
    let grid = plain.with_multipliers(multipliers).unwrap();
    let goal = grid.cell([3, 3]).unwrap();
    let result = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .search(&grid.cell([0, 0]).unwrap(), GoalState(goal));
    assert!(
        matches!(result, Err(SearchError::NoPath { .. })),
        "{result:?}"
    );
}

fn dijkstra_cost<const D: usize>(grid: &Grid<D>, start: Cell, goal: Cell) -> f64 {
    Dijkstra::new(grid, grid.metric())
        .search(&start, GoalState(goal))
        .unwrap()
        .cost
}

/// Some cells of `grid`: its corners, its centre and a few others.
fn sample_cells<const D: usize>(grid: &Grid<D>) -> Vec<Cell> {
    let dims = grid.dims();
    let mut cells = Vec::new();
    for corner in 0..1u32 << D {
        let coords = std::array::from_fn(|a| {
            if (corner >> a) & 1 == 1 {
                dims[a] - 1
            } else {
                0
            }
        });
        cells.push(grid.cell(coords).unwrap());
    }
    cells.push(grid.cell(std::array::from_fn(|a| dims[a] / 2)).unwrap());
    cells.push(
        grid.cell(std::array::from_fn(|a| (a as u32 * 7 + 1) % dims[a]))
            .unwrap(),
    );
    cells.push(
        grid.cell(std::array::from_fn(|a| (a as u32 * 3 + 2) % dims[a]))
            .unwrap(),
    );
    cells
}

/// `integral`: every cost is a whole number (unit multipliers, orthogonal moves).
fn check_exact<const D: usize>(grid: &Grid<D>, integral: bool) {
    let cells = sample_cells(grid);
    for &start in &cells {
        for &goal in &cells {
            let mut h = GridDistance::new(grid, goal);
            let cost = dijkstra_cost(grid, start, goal);
            assert_relative_eq!(
                h.estimate(&start),
                cost,
                epsilon = 1e-12,
                max_relative = 1e-12
            );
            let path = AStar::new(grid, grid.metric(), h)
                .search(&start, GoalState(goal))
                .unwrap();
            assert_relative_eq!(path.cost, cost, epsilon = 1e-12, max_relative = 1e-12);
            if integral {
                // Exact in integers, so f is the same along every optimal path, and A* (which
                // breaks ties toward the larger g) expands only the path it returns.
                assert_eq!(path.stats.expansions as usize, path.states.len() - 1);
            }
        }
    }
}

#[test]
fn grid_distance_is_exact_on_uniform_grids() {
    check_exact(
        &Grid::new([12, 9], Neighbourhood::Orthogonal).unwrap(),
        true,
    );
    check_exact(&Grid::new([12, 9], Neighbourhood::Full).unwrap(), false);
    check_exact(&Grid::new([6, 5, 4], Neighbourhood::Full).unwrap(), false);
    check_exact(
        &Grid::new([6, 5, 4], Neighbourhood::Orthogonal).unwrap(),
        true,
    );
    // All multipliers equal but not 1: still exact.
    let grid = Grid::new([7, 6, 5], Neighbourhood::Full).unwrap();
    let scaled = grid.with_multipliers(vec![2.5; 7 * 6 * 5]).unwrap();
    check_exact(&scaled, false);
    // A hand-derived value: (0,0,0) → (5,3,1) has sorted differences 5 ≥ 3 ≥ 1, so 1 triple
    // diagonal, 2 double diagonals and 2 straight steps: √3 + 2√2 + 2.
    let grid = Grid::new([6, 5, 4], Neighbourhood::Full).unwrap();
    let (a, b) = (grid.cell([0, 0, 0]).unwrap(), grid.cell([5, 3, 1]).unwrap());
    let expected = 3f64.sqrt() + 2.0 * 2f64.sqrt() + 2.0;
    assert_relative_eq!(grid.lattice_distance(a, b), expected, max_relative = 1e-15);
    assert_relative_eq!(dijkstra_cost(&grid, a, b), expected, max_relative = 1e-12);
}

fn check_consistent<const D: usize>(grid: &Grid<D>) {
    let mut metric = grid.metric();
    let mut out = Vec::new();
    for goal in sample_cells(grid) {
        let mut h = GridDistance::new(grid, goal);
        assert!(h.admissibility().is_consistent());
        assert_eq!(h.estimate(&goal), 0.0);
        for index in 0..grid.len() as u32 {
            let u = Cell(index);
            out.clear();
            grid.successors(&u, &mut out);
            for &(v, step) in &out {
                let Some(cost) = metric.cost(&u, &v, step) else {
                    continue;
                };
                let (hu, hv) = (h.estimate(&u), h.estimate(&v));
                assert!(
                    hu <= cost + hv + 1e-12,
                    "inconsistent at {:?} -> {:?}: {hu} > {cost} + {hv}",
                    grid.coords(u),
                    grid.coords(v)
                );
            }
        }
        for start in sample_cells(grid) {
            let cost = dijkstra_cost(grid, start, goal);
            assert!(
                h.estimate(&start) <= cost + 1e-12,
                "inadmissible at {start:?}"
            );
            // So A* is optimal there.
            let path = AStar::new(grid, grid.metric(), h)
                .search(&start, GoalState(goal))
                .unwrap();
            assert_relative_eq!(path.cost, cost, epsilon = 1e-12, max_relative = 1e-12);
        }
    }
}

#[test]
fn grid_distance_is_consistent_and_admissible_on_hashed_terrain() {
    for seed in [1, 2] {
        for neighbourhood in [Neighbourhood::Full, Neighbourhood::Orthogonal] {
            let grid = Grid::new([6, 5, 4], neighbourhood)
                .unwrap()
                .with_hashed_multipliers(seed, 0.25..3.0)
                .unwrap();
            check_consistent(&grid);
            let grid = Grid::new([15, 11], neighbourhood)
                .unwrap()
                .with_hashed_multipliers(seed, 1.0..2.0)
                .unwrap();
            check_consistent(&grid);
        }
    }
}

#[test]
fn hashed_multipliers_are_reproducible_and_in_range() {
    let make = |seed| {
        Grid::new([20, 20], Neighbourhood::Full)
            .unwrap()
            .with_hashed_multipliers(seed, 1.5..4.0)
            .unwrap()
    };
    let (a, b, c) = (make(9), make(9), make(10));
    let cells = || (0..400).map(Cell);
    assert_eq!(a.multiplier(Cell(400)), None, "outside the grid");
    assert!(cells().all(|cell| (1.5..4.0).contains(&a.multiplier(cell).unwrap())));
    assert!(cells().all(|cell| a.multiplier(cell) == b.multiplier(cell)));
    assert!(cells().any(|cell| a.multiplier(cell) != c.multiplier(cell)));
    let min = cells()
        .map(|cell| a.multiplier(cell).unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(a.min_multiplier(), min);
}

#[test]
fn grid_errors() {
    assert_eq!(
        Grid::new([0, 5], Neighbourhood::Full).unwrap_err(),
        GridError::EmptyAxis { axis: 0 }
    );
    assert_eq!(
        Grid::new([5, 4, 0], Neighbourhood::Orthogonal).unwrap_err(),
        GridError::EmptyAxis { axis: 2 }
    );
    assert_eq!(
        Grid::<0>::new([], Neighbourhood::Full).unwrap_err(),
        GridError::NoAxes
    );
    // 2^16 · 2^16 = 2^32 cells, more than the 2^32 − 2 allowed.
    assert_eq!(
        Grid::new([65_536, 65_536], Neighbourhood::Orthogonal).unwrap_err(),
        GridError::TooLarge { cells: 1 << 32 }
    );
    assert_eq!(
        Grid::new([1; 11], Neighbourhood::Full).unwrap_err(),
        GridError::TooManyDimensions { dimensions: 11 }
    );
    assert!(Grid::new([1; 11], Neighbourhood::Orthogonal).is_ok());

    let grid = || Grid::new([5, 5], Neighbourhood::Full).unwrap();
    assert_eq!(
        grid().with_multipliers(vec![1.0; 24]).unwrap_err(),
        GridError::MultiplierCount {
            cells: 25,
            given: 24
        }
    );
    assert_eq!(
        grid().with_multipliers(vec![1.0; 26]).unwrap_err(),
        GridError::MultiplierCount {
            cells: 25,
            given: 26
        }
    );
    let mut multipliers = vec![1.0; 25];
    multipliers[7] = f64::NAN;
    let err = grid().with_multipliers(multipliers).unwrap_err();
    assert!(
        matches!(err, GridError::InvalidMultiplier { cell: 7, value } if value.is_nan()),
        "{err:?}"
    );
    let mut multipliers = vec![1.0; 25];
    multipliers[24] = -0.5;
    assert_eq!(
        grid().with_multipliers(multipliers).unwrap_err(),
        GridError::InvalidMultiplier {
            cell: 24,
            value: -0.5
        }
    );
    // Zero and infinite multipliers are allowed (free cells and obstacles).
    let mut multipliers = vec![0.0; 25];
    multipliers[3] = f64::INFINITY;
    assert!(grid().with_multipliers(multipliers).is_ok());

    for (start, end) in [
        (2.0, 1.0),
        (1.0, 1.0),
        (-1.0, 1.0),
        (0.0, f64::INFINITY),
        (f64::NAN, 1.0),
        (0.0, f64::NAN),
    ] {
        let err = grid().with_hashed_multipliers(1, start..end).unwrap_err();
        assert!(
            matches!(err, GridError::InvalidRange { start: s, end: e }
                if s.to_bits() == start.to_bits() && e.to_bits() == end.to_bits()),
            "{start}..{end}: {err:?}"
        );
    }
    assert!(grid().with_hashed_multipliers(1, 0.0..1e-9).is_ok());
}

// ---------------------------------------------------------------------------------------------
// The pathfinding crate as a second oracle

type PfCost = OrderedFloat<f64>;

fn pf_successors<const D: usize>(grid: &Grid<D>, cell: Cell) -> Vec<(Cell, PfCost)> {
    let mut out = Vec::new();
    grid.successors(&cell, &mut out);
    out.into_iter()
        .filter_map(|(next, step)| {
            grid.step_cost(step as usize, next)
                .map(|cost| (next, OrderedFloat(cost)))
        })
        .collect()
}

fn check_against_pathfinding<const D: usize>(grid: &Grid<D>, pairs: &[([u32; D], [u32; D])]) {
    for &(from, to) in pairs {
        let (start, goal) = (grid.cell(from).unwrap(), grid.cell(to).unwrap());
        let pf_dijkstra =
            pathfinding::prelude::dijkstra(&start, |&c| pf_successors(grid, c), |&c| c == goal);
        let pf_astar = pathfinding::prelude::astar(
            &start,
            |&c| pf_successors(grid, c),
            |c| OrderedFloat(GridDistance::new(grid, goal).estimate(c)),
            |&c| c == goal,
        );
        let ours = [
            Dijkstra::new(grid, grid.metric()).search(&start, GoalState(goal)),
            AStar::new(grid, grid.metric(), GridDistance::new(grid, goal))
                .queue(QueueKind::DecreaseKey)
                .search(&start, GoalState(goal)),
        ];
        for result in ours {
            match (&pf_dijkstra, result) {
                (Some((_, expected)), Ok(path)) => {
                    assert_relative_eq!(path.cost, expected.0, max_relative = 1e-12);
                    let (_, astar_cost) = pf_astar.as_ref().unwrap();
                    assert_relative_eq!(path.cost, astar_cost.0, max_relative = 1e-12);
                }
                (None, Err(SearchError::NoPath { .. })) => assert!(pf_astar.is_none()),
                (expected, got) => {
                    panic!("{from:?} -> {to:?}: pathfinding {expected:?}, covplan {got:?}")
                }
            }
        }
    }
}

#[test]
fn pathfinding_crate_agrees_on_grids() {
    let grid = Grid::new([40, 30], Neighbourhood::Full)
        .unwrap()
        .with_hashed_multipliers(11, 1.0..3.0)
        .unwrap();
    check_against_pathfinding(
        &grid,
        &[
            ([0, 0], [39, 29]),
            ([39, 0], [0, 29]),
            ([5, 17], [33, 2]),
            ([20, 15], [20, 15]),
        ],
    );
    // 4-connected with random obstacles (about a quarter of the cells).
    let plain = Grid::new([30, 30], Neighbourhood::Orthogonal).unwrap();
    let hashed = plain.clone().with_hashed_multipliers(4, 0.0..4.0).unwrap();
    let multipliers = (0..plain.len() as u32)
        .map(|i| {
            let m = hashed.multiplier(Cell(i)).unwrap();
            if m < 1.0 && i != 0 && i != 899 {
                f64::INFINITY
            } else {
                m
            }
        })
        .collect();
    let grid = plain.with_multipliers(multipliers).unwrap();
    check_against_pathfinding(
        &grid,
        &[([0, 0], [29, 29]), ([3, 25], [26, 4]), ([14, 0], [14, 29])],
    );
    // 3-D, 26-connected.
    let grid = Grid::new([10, 9, 8], Neighbourhood::Full)
        .unwrap()
        .with_hashed_multipliers(2, 0.5..2.0)
        .unwrap();
    check_against_pathfinding(&grid, &[([0, 0, 0], [9, 8, 7]), ([9, 0, 3], [1, 8, 0])]);
}

// ---------------------------------------------------------------------------------------------
// Cells and steps of another grid

#[test]
fn cells_and_steps_of_another_grid_are_not_priced() {
    // A metric of a 3 x 3 grid asked about a cell and a step that only a larger grid has: no
    // panic, and the edge cannot be traversed.
    let small = Grid::new([3, 3], Neighbourhood::Full).unwrap();
    let outside = Cell(9);
    assert_eq!(small.multiplier(outside), None);
    assert_eq!(small.step_cost(0, outside), None);
    assert_eq!(
        small.step_cost(8, Cell(4)),
        None,
        "the full 2-D neighbourhood has 8 steps"
    );
    let mut metric = small.metric();
    assert_eq!(metric.cost(&Cell(0), &outside, 0), None);
    assert_eq!(metric.estimate(&Cell(0), &Cell(1), 99), 0.0);
    // Successors of a cell outside the grid do not panic either.
    let mut out = Vec::new();
    small.successors(&Cell(u32::MAX), &mut out);
}
