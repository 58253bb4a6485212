//! A [`SearchSpace`] kept between searches gives every search the result a fresh one gives, bit
//! for bit: Dijkstra, A\* and LRA\* interleaved on one space, on grids with blocked cells and
//! terrain and on random graphs, including after searches that stopped at a limit.

use std::time::Duration;

use covplan::lattice::{Cell, CornerRule, Grid, GridDistance, Neighbourhood};
use covplan::search::{
    AStar, Dijkstra, GoalState, Lattice, LraStar, Path, SearchError, SearchSpace, Stats,
};
use proptest::prelude::*;

/// The statistics without their clock readings.
fn untimed(mut stats: Stats) -> Stats {
    stats.elapsed = Duration::ZERO;
    stats.lazy.evaluation_time = Duration::ZERO;
    stats.metric.evaluation_time = Duration::ZERO;
    stats
}

/// A result with its clock readings removed, comparable between runs.
fn comparable(
    found: Result<Path<Cell>, SearchError<Cell>>,
) -> Result<(Vec<Cell>, u64, Stats), String> {
    match found {
        Ok(path) => Ok((path.states, path.cost.to_bits(), untimed(path.stats))),
        Err(error) => Err(format!(
            "{:?} {:?}",
            std::mem::discriminant(&error),
            error.stats().map(|s| untimed(*s))
        )),
    }
}

/// A `side × side` 8-connected grid with about a quarter of the cells blocked and terrain in
/// [1, 3), from `seed`.
fn terrain(side: u32, seed: u64, corners: CornerRule) -> Grid<2> {
    let cells = (side * side) as usize;
    let mut state = seed | 1;
    let passable: Vec<bool> = (0..cells)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            !state.is_multiple_of(4)
        })
        .collect();
    let blocked = Grid::from_bitmap([side, side], Neighbourhood::Full, &passable).unwrap();
    let terrain = Grid::new([side, side], Neighbourhood::Full)
        .unwrap()
        .with_hashed_multipliers(seed, 1.0..3.0)
        .unwrap();
    let multipliers = (0..cells as u32)
        .map(|i| {
            let cell = Cell(i);
            if blocked.is_blocked(cell) {
                f64::INFINITY
            } else {
                terrain.multiplier(cell).unwrap()
            }
        })
        .collect();
    blocked
        .with_multipliers(multipliers)
        .unwrap()
        .with_corner_rule(corners)
}

/// The searches compared, each run fresh and in a space.
const KINDS: [&str; 4] = ["dijkstra", "astar", "limited astar", "lra"];

/// The search `kind` from `start` to `goal`, in `space` if given.
fn run(
    kind: &str,
    grid: &Grid<2>,
    (start, goal): (Cell, Cell),
    limit: u64,
    space: Option<&mut SearchSpace>,
) -> Result<Path<Cell>, SearchError<Cell>> {
    let h = GridDistance::new(grid, goal);
    let target = GoalState(goal);
    match (kind, space) {
        ("dijkstra", Some(space)) => {
            Dijkstra::new(grid, grid.metric()).search_in(space, &start, target)
        }
        ("dijkstra", None) => Dijkstra::new(grid, grid.metric()).search(&start, target),
        ("astar", Some(space)) => {
            AStar::new(grid, grid.metric(), h).search_in(space, &start, target)
        }
        ("astar", None) => AStar::new(grid, grid.metric(), h).search(&start, target),
        ("limited astar", Some(space)) => AStar::new(grid, grid.metric(), h)
            .max_expansions(limit)
            .search_in(space, &start, target),
        ("limited astar", None) => AStar::new(grid, grid.metric(), h)
            .max_expansions(limit)
            .search(&start, target),
        (_, Some(space)) => LraStar::new(grid, grid.metric(), h)
            .lookahead(2)
            .search_in(space, &start, target),
        (_, None) => LraStar::new(grid, grid.metric(), h)
            .lookahead(2)
            .search(&start, target),
    }
}

/// Runs the queries with a fresh search each and with one space for all, interleaving the
/// three algorithms and a limited search, and compares.
fn check_grid(grid: &Grid<2>, queries: &[([u32; 2], [u32; 2])]) {
    let mut space = SearchSpace::new();
    for (round, &(from, to)) in queries.iter().enumerate() {
        let ends = (grid.cell(from).unwrap(), grid.cell(to).unwrap());
        let limit = 1 + (round as u64 % 7) * 3;
        for kind in KINDS {
            let fresh = comparable(run(kind, grid, ends, limit, None));
            let reused = comparable(run(kind, grid, ends, limit, Some(&mut space)));
            assert_eq!(reused, fresh, "query {round} ({from:?} -> {to:?}), {kind}");
        }
    }
}

#[test]
fn a_space_gives_the_results_of_fresh_searches_on_grids() {
    for (seed, corners) in [
        (1, CornerRule::NoCornerCutting),
        (7, CornerRule::CutCorners),
    ] {
        let grid = terrain(24, seed, corners);
        let mut queries = Vec::new();
        let mut state = seed * 0x9E37_79B9 + 11;
        for _ in 0..40 {
            let mut next = || {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1);
                ((state >> 33) % 24) as u32
            };
            queries.push(([next(), next()], [next(), next()]));
        }
        check_grid(&grid, &queries);
    }
}

#[test]
fn a_space_follows_the_lattice_it_is_used_on() {
    // One space for two grids of different sizes, back and forth.
    let (small, large) = (
        terrain(8, 3, CornerRule::NoCornerCutting),
        terrain(30, 5, CornerRule::NoCornerCutting),
    );
    let mut space = SearchSpace::new();
    for _ in 0..3 {
        for grid in [&small, &large] {
            let (start, goal) = (grid.cell([0, 0]).unwrap(), grid.cell([7, 7]).unwrap());
            let fresh =
                comparable(Dijkstra::new(grid, grid.metric()).search(&start, GoalState(goal)));
            let reused = comparable(Dijkstra::new(grid, grid.metric()).search_in(
                &mut space,
                &start,
                GoalState(goal),
            ));
            assert_eq!(reused, fresh);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn a_space_gives_the_results_of_fresh_searches_on_random_grids(
        side in 2u32..14,
        seed in 1u64..u64::MAX,
        queries in proptest::collection::vec(((0u32..14, 0u32..14), (0u32..14, 0u32..14)), 1..12),
    ) {
        let grid = terrain(side, seed, CornerRule::NoCornerCutting);
        let queries: Vec<_> = queries
            .into_iter()
            .map(|((a, b), (c, d))| ([a % side, b % side], [c % side, d % side]))
            .collect();
        check_grid(&grid, &queries);
    }
}

/// A grid seen without its dense index: searches on it keep their records in a hash map.
struct Unindexed<'g>(&'g Grid<2>);

impl Lattice for Unindexed<'_> {
    type State = Cell;
    type Edge = u32;

    fn successors(&self, state: &Cell, out: &mut Vec<(Cell, u32)>) {
        self.0.successors(state, out);
    }
}

#[test]
fn searches_beyond_the_dense_limit_equal_searches_without_an_index() {
    // 2100 × 2100 = 4.41 million cells, past the 2^22 up to which a one-off search allocates
    // a record for every cell: both kinds of search then keep pages as they reach them.
    let grid = terrain(2100, 9, CornerRule::NoCornerCutting);
    let unindexed = Unindexed(&grid);
    let mut space = SearchSpace::new();
    for (from, to) in [
        ([0, 0], [40, 37]),
        ([2099, 2099], [2050, 2080]),
        ([1000, 5], [1070, 60]),
    ] {
        let (start, goal) = (grid.cell(from).unwrap(), grid.cell(to).unwrap());
        let h = || GridDistance::new(&grid, goal);
        let reference = Dijkstra::new(&unindexed, grid.metric())
            .search(&start, GoalState(goal))
            .map(|path| path.cost);
        let one_off = AStar::new(&grid, grid.metric(), h()).search(&start, GoalState(goal));
        let dijkstra = Dijkstra::new(&grid, grid.metric()).search(&start, GoalState(goal));
        let in_space =
            AStar::new(&grid, grid.metric(), h()).search_in(&mut space, &start, GoalState(goal));
        for (name, found) in [("A*", &one_off), ("Dijkstra", &dijkstra)] {
            match (&reference, found) {
                (Ok(cost), Ok(path)) => {
                    assert!((path.cost - cost).abs() <= 1e-9 * cost, "{name} {from:?}");
                }
                (Err(_), Err(SearchError::NoPath { .. })) => {}
                (expected, found) => panic!("{name} {from:?}: {found:?} against {expected:?}"),
            }
        }
        assert_eq!(comparable(in_space), comparable(one_off), "{from:?}");
    }
}
