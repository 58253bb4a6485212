//! Plans across a grid of random terrain with Dijkstra and A\* and prints what each found.
//!
//! ```text
//! cargo run --release --example grid                 # 1000 x 1000, 8-connected, seed 1
//! cargo run --release --example grid -- 300 42       # side 300, seed 42
//! ```
//!
//! The terrain multiplies each step's length by a cost in [1, 2) drawn from a fixed hash of the
//! cell and the seed; the query runs from one corner to the opposite one. The terrain and the
//! three paths are drawn to `target/grid.svg`.

use std::fmt::Write as _;
use std::process::ExitCode;

use covplan::lattice::{Cell, Grid, GridDistance, Neighbourhood};
use covplan::search::{AStar, Dijkstra, GoalState, Path};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parse = |i: usize, default: u64, what: &str| -> Result<u64, String> {
        args.get(i).map_or(Ok(default), |s| {
            s.parse()
                .map_err(|_| format!("{what} must be a whole number, got {s:?}"))
        })
    };
    let (side, seed) = match (parse(0, 1000, "SIDE"), parse(1, 1, "SEED")) {
        (Ok(side), Ok(seed)) => (side, seed),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}\nusage: grid [SIDE] [SEED]");
            return ExitCode::FAILURE;
        }
    };
    match run(side, seed) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(side: u64, seed: u64) -> Result<(), Box<dyn std::error::Error>> {
    let side = u32::try_from(side).map_err(|_| format!("SIDE {side} is too large"))?;
    let grid =
        Grid::new([side, side], Neighbourhood::Full)?.with_hashed_multipliers(seed, 1.0..2.0)?;
    let start = grid.cell([0, 0]).ok_or("empty grid")?;
    let goal = grid.cell([side - 1, side - 1]).ok_or("empty grid")?;
    println!(
        "grid {side} x {side}, 8-connected, step cost = length x multiplier in [1, 2) (seed {seed})"
    );
    println!("from {:?} to {:?}\n", grid.coords(start), grid.coords(goal));

    let dijkstra = Dijkstra::new(&grid, grid.metric()).search(&start, GoalState(goal))?;
    let astar = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .search(&start, GoalState(goal))?;
    let weighted = AStar::new(&grid, grid.metric(), GridDistance::new(&grid, goal))
        .weight(1.5)
        .search(&start, GoalState(goal))?;

    println!(
        "{:<14} {:>6} {:>12} {:>11} {:>11} {:>11} {:>10} {:>10}",
        "algorithm", "steps", "cost", "expansions", "generated", "pushes", "stale", "ms"
    );
    for (name, path) in [
        ("Dijkstra", &dijkstra),
        ("A*", &astar),
        ("A* (eps 1.5)", &weighted),
    ] {
        print_row(name, path);
    }
    println!(
        "\nA* cost = Dijkstra cost: {}; weighted A* cost / optimum = {:.4} (bound 1.5)",
        (astar.cost - dijkstra.cost).abs() <= 1e-9 * dijkstra.cost,
        weighted.cost / dijkstra.cost
    );

    let picture = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/grid.svg");
    let paths = [
        ("Dijkstra", "#1f77b4", &dijkstra.states),
        ("A*", "#d62728", &astar.states),
        ("A* (eps 1.5)", "#2ca02c", &weighted.states),
    ];
    std::fs::create_dir_all(picture.parent().unwrap_or(&picture))
        .and_then(|()| std::fs::write(&picture, svg(&grid, &paths)))
        .map_err(|e| format!("cannot write {}: {e}", picture.display()))?;
    println!("picture: {}", picture.display());
    Ok(())
}

/// The terrain (averaged over blocks, darker = costlier) and the paths, as SVG.
fn svg(grid: &Grid<2>, paths: &[(&str, &str, &Vec<Cell>)]) -> String {
    let [width, height] = grid.dims();
    let block = width.max(height).div_ceil(100).max(1);
    let scale = 800.0 / f64::from(width.max(height));
    let (w, h) = (f64::from(width) * scale, f64::from(height) * scale);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{:.0}\" \
         font-family=\"sans-serif\" font-size=\"14\">\n",
        h + 30.0
    );
    for by in (0..height).step_by(block as usize) {
        for bx in (0..width).step_by(block as usize) {
            let cells: Vec<f64> = (by..(by + block).min(height))
                .flat_map(|y| (bx..(bx + block).min(width)).map(move |x| [x, y]))
                .filter_map(|c| grid.cell(c).and_then(|cell| grid.multiplier(cell)))
                .collect();
            let mean = cells.iter().sum::<f64>() / cells.len() as f64;
            // Multipliers are in [1, 2): 1 is white, 2 would be mid grey.
            let shade = (255.0 - 128.0 * (mean - 1.0).clamp(0.0, 1.0)) as u8;
            let _ = writeln!(
                out,
                "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" \
                 fill=\"rgb({shade},{shade},{shade})\"/>",
                f64::from(bx) * scale,
                f64::from(by) * scale,
                f64::from(block) * scale + 0.5,
                f64::from(block) * scale + 0.5,
            );
        }
    }
    for (i, (name, colour, states)) in paths.iter().enumerate() {
        let points: Vec<String> = states
            .iter()
            .map(|&cell| {
                let [x, y] = grid.coords(cell);
                format!(
                    "{:.1},{:.1}",
                    (f64::from(x) + 0.5) * scale,
                    (f64::from(y) + 0.5) * scale
                )
            })
            .collect();
        let _ = writeln!(
            out,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"{}\"/>",
            points.join(" "),
            // Equal paths overlap: the earlier ones are drawn wider so that they stay visible.
            2 * (paths.len() - i)
        );
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{:.0}\" fill=\"{colour}\">{}</text>",
            10 + 150 * i,
            h + 20.0,
            name
        );
    }
    out.push_str("</svg>\n");
    out
}

fn print_row<S>(name: &str, path: &Path<S>) {
    let s = &path.stats;
    println!(
        "{:<14} {:>6} {:>12.4} {:>11} {:>11} {:>11} {:>10} {:>10.1}",
        name,
        path.states.len() - 1,
        path.cost,
        s.expansions,
        s.generated,
        s.heap_pushes,
        s.stale_pops,
        s.elapsed.as_secs_f64() * 1e3
    );
}
