//! The MovingAI benchmarks: the arena map's 160 scenarios solved to the optimal lengths its
//! `.scen` file gives (octile, no corner cutting), by A* and Dijkstra alike; the corner rule on
//! small maps; the octile heuristic exact on an open map; malformed files refused by line.

use covplan::lattice::movingai::{self, MovingAiError};
use covplan::lattice::{CornerRule, Grid, GridDistance, Neighbourhood};
use covplan::search::{AStar, Dijkstra, GoalState, Heuristic};

use covplan::lattice::movingai::{ARENA_MAP as ARENA, ARENA_SCENARIOS};

#[test]
fn every_arena_scenario_is_solved_to_its_optimal_length() {
    let grid = movingai::parse_map(ARENA).unwrap();
    assert_eq!(grid.dims(), [49, 49]);
    let scenarios = movingai::parse_scenarios(ARENA_SCENARIOS).unwrap();
    assert_eq!(scenarios.len(), 160);
    for (i, scenario) in scenarios.iter().enumerate() {
        assert_eq!(scenario.size, grid.dims(), "scenario {i}");
        let start = scenario.start_cell(&grid).unwrap();
        let goal = scenario.goal_cell(&grid).unwrap();
        assert!(grid.passable(start) && grid.passable(goal), "scenario {i}");
        let astar = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
            .search(&start, GoalState(goal))
            .unwrap();
        assert!(
            (astar.cost - scenario.optimal).abs() <= scenario.tolerance,
            "scenario {i}: A* {} against the file's {}",
            astar.cost,
            scenario.optimal
        );
        let dijkstra = Dijkstra::new(&grid, grid.metric())
            .search(&start, GoalState(goal))
            .unwrap();
        assert!((dijkstra.cost - astar.cost).abs() <= 1e-9, "scenario {i}");
        // The path never cuts a blocked corner.
        for pair in astar.states.windows(2) {
            let ([ax, ay], [bx, by]) = (grid.coords(pair[0]), grid.coords(pair[1]));
            if ax != bx && ay != by {
                assert!(grid.passable(grid.cell([bx, ay]).unwrap()), "scenario {i}");
                assert!(grid.passable(grid.cell([ax, by]).unwrap()), "scenario {i}");
            }
        }
    }
}

#[test]
fn cutting_corners_is_never_longer_and_sometimes_shorter() {
    let strict = movingai::parse_map(ARENA).unwrap();
    let loose = strict.clone().with_corner_rule(CornerRule::CutCorners);
    let scenarios = movingai::parse_scenarios(ARENA_SCENARIOS).unwrap();
    let mut shorter = 0;
    for scenario in &scenarios {
        let (start, goal) = (
            scenario.start_cell(&loose).unwrap(),
            scenario.goal_cell(&loose).unwrap(),
        );
        let cut = Dijkstra::new(&loose, loose.metric())
            .search(&start, GoalState(goal))
            .unwrap()
            .cost;
        assert!(cut <= scenario.optimal + scenario.tolerance);
        shorter += usize::from(cut < scenario.optimal - scenario.tolerance);
    }
    assert!(shorter > 0, "no arena query gains from cutting corners");
}

#[test]
fn the_corner_rule_forbids_only_diagonals_past_blocked_cells() {
    // y
    // 2  . . .
    // 1  . # .
    // 0  . . .
    //    0 1 2  x
    let mut passable = [true; 9];
    passable[4] = false;
    let grid = Grid::from_bitmap([3, 3], Neighbourhood::Full, &passable)
        .unwrap()
        .with_corner_rule(CornerRule::NoCornerCutting);
    let at = |x, y| grid.cell([x, y]).unwrap();
    let step = |dx: i8, dy: i8| {
        grid.steps()
            .iter()
            .position(|s| s.delta == [dx, dy])
            .unwrap()
    };
    // (0,0) → (1,... ) can't go diagonally to (1,1) (blocked itself); (1,0) → (2,1) passes the
    // corner of (1,1): refused; (0,0) → (1,0) along an axis: allowed.
    assert_eq!(grid.move_cost(at(1, 0), step(1, 1), at(2, 1)), None);
    assert_eq!(grid.move_cost(at(0, 1), step(1, -1), at(1, 0)), None);
    assert_eq!(grid.move_cost(at(0, 0), step(1, 0), at(1, 0)), Some(1.0));
    // Far from the block a diagonal is free.
    let open = Grid::from_bitmap([3, 3], Neighbourhood::Full, &[true; 9])
        .unwrap()
        .with_corner_rule(CornerRule::NoCornerCutting);
    let diagonal = open.move_cost(
        open.cell([0, 0]).unwrap(),
        step(1, 1),
        open.cell([1, 1]).unwrap(),
    );
    assert_eq!(diagonal, Some(std::f64::consts::SQRT_2));
    // Cutting corners allowed, the same move costs its length.
    let cutting = grid.clone().with_corner_rule(CornerRule::CutCorners);
    assert_eq!(
        cutting.move_cost(at(1, 0), step(1, 1), at(2, 1)),
        Some(std::f64::consts::SQRT_2)
    );
    // Around the block the shortest way from (0,0) to (2,2) is then 4 steps along the axes.
    let around = Dijkstra::new(&grid, grid.metric())
        .search(&at(0, 0), GoalState(at(2, 2)))
        .unwrap();
    assert!((around.cost - 4.0).abs() < 1e-12, "{}", around.cost);
}

#[test]
fn the_octile_heuristic_is_exact_on_an_open_map() {
    let grid = Grid::from_bitmap([40, 30], Neighbourhood::Full, &[true; 1200])
        .unwrap()
        .with_corner_rule(CornerRule::NoCornerCutting);
    let start = grid.cell([3, 7]).unwrap();
    for goal in [[39, 29], [3, 8], [20, 2], [0, 0], [39, 7]] {
        let goal = grid.cell(goal).unwrap();
        let exact = Dijkstra::new(&grid, grid.metric())
            .search(&start, GoalState(goal))
            .unwrap()
            .cost;
        let mut h = GridDistance::new(&grid, goal);
        assert!((h.estimate(&start) - exact).abs() < 1e-9, "{exact}");
    }
}

#[test]
fn malformed_files_are_refused_by_line() {
    let cases = [
        ("", 0, "type"),
        ("type octile\nheight x\n", 2, "whole number"),
        (
            "type octile\nheight 2\nwidth 2\nmap\n..\n.\n",
            6,
            "a row of 1 characters",
        ),
        (
            "type octile\nheight 2\nwidth 2\nmap\n..\n.x\n",
            6,
            "`x` is not a map character",
        ),
        (
            "type octile\nheight 3\nwidth 2\nmap\n..\n..\n",
            0,
            "2 rows of a map 3 high",
        ),
        ("type octile\nwidth 2\n", 2, "expected `height`"),
    ];
    for (text, line, words) in cases {
        let error = movingai::parse_map(text).unwrap_err();
        let MovingAiError::Format { line: at, message } = &error else {
            panic!("{text:?}: {error}");
        };
        assert_eq!(*at, line, "{text:?}: {error}");
        assert!(message.contains(words), "{text:?}: {error}");
    }
    assert!(matches!(
        movingai::parse_map("type octile\nheight 0\nwidth 2\nmap\n"),
        Err(MovingAiError::Grid(_))
    ));
    let bad_scenarios = [
        ("", 0),
        ("1\n", 1),
        ("version 1\n0 m 49 49 1 1 2\n", 2),
        ("version 1\n0 m 49 49 1 1 2 2 -1\n", 2),
        ("version 1\n0 m 49 49 1 1 2 y 1.5\n", 2),
    ];
    for (text, line) in bad_scenarios {
        let error = movingai::parse_scenarios(text).unwrap_err();
        assert!(
            matches!(error, MovingAiError::Format { line: at, .. } if at == line),
            "{text:?}: {error}"
        );
    }
    let missing = movingai::load_map("data/movingai/no-such.map").unwrap_err();
    assert!(missing.to_string().contains("no-such.map"), "{missing}");
}

#[test]
fn scenario_tolerances_follow_the_digits_written() {
    let scenarios =
        movingai::parse_scenarios("version 1\n0 m 4 4 0 0 1 1 1.41421\n0 m 4 4 0 0 1 0 1\n")
            .unwrap();
    assert!((scenarios[0].tolerance - 5e-6).abs() < 1e-8);
    assert!((scenarios[1].tolerance - 0.5).abs() < 1e-8);
}
