//! The MovingAI grid benchmarks (N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", *IEEE
//! Transactions on Computational Intelligence and AI in Games* 4(2), 2012): `.map` files as
//! [`Grid`]s and `.scen` files as [`Scenario`]s.
//!
//! A map is `type octile`, `height H`, `width W`, `map`, then `H` rows of `W` characters. `.`
//! and `G` are passable ground, `S` (swamp) is passable too; `@` and `O` (out of bounds), `T`
//! (trees) and `W` (water) are blocked, as the benchmarks' optimal lengths assume. The grid is
//! 8-connected with diagonal steps of length √2 and [no corner cutting](CornerRule), the
//! benchmarks' rule; cell `[x, y]` is column `x` of row `y`.
//!
//! A scenario file is `version 1` and then one query a line: bucket, map, width, height,
//! start x, start y, goal x, goal y and the optimal length, separated by white space.

use std::path::Path;

use super::{Cell, CornerRule, Grid, GridError, Neighbourhood};

/// One query of a `.scen` file.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The bucket (queries of similar length share one).
    pub bucket: u32,
    /// The map's name as the file gives it.
    pub map: String,
    /// The map's width and height.
    pub size: [u32; 2],
    /// The start `[x, y]`.
    pub start: [u32; 2],
    /// The goal `[x, y]`.
    pub goal: [u32; 2],
    /// The optimal length, octile with no corner cutting.
    pub optimal: f64,
    /// Half a unit of the last digit the file writes `optimal` with: how far a computed length
    /// may differ from it and still agree.
    pub tolerance: f64,
}

impl Scenario {
    /// The start's cell on `grid`, if it is one of its cells.
    pub fn start_cell(&self, grid: &Grid<2>) -> Option<Cell> {
        grid.cell(self.start)
    }

    /// The goal's cell on `grid`, if it is one of its cells.
    pub fn goal_cell(&self, grid: &Grid<2>) -> Option<Cell> {
        grid.cell(self.goal)
    }
}

/// What is wrong with a `.map` or `.scen` file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MovingAiError {
    /// The file cannot be read.
    #[error("{file}: cannot read it: {source}")]
    Read {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// A line is not what the format puts there.
    #[error("line {line}: {message}")]
    Format {
        /// The line, from 1.
        line: usize,
        /// What was expected.
        message: String,
    },
    /// The map's size makes no grid.
    #[error("the map: {0}")]
    Grid(#[from] GridError),
}

fn format_error(line: usize, message: impl Into<String>) -> MovingAiError {
    MovingAiError::Format {
        line,
        message: message.into(),
    }
}

/// The grid of a `.map` file's text.
///
/// # Errors
///
/// [`MovingAiError::Format`] naming the line: a missing or malformed header, a row of the wrong
/// length, too few rows, or an unknown character.
///
/// # Example
///
/// ```
/// use covplan::lattice::movingai;
///
/// fn main() -> Result<(), movingai::MovingAiError> {
///     let grid = movingai::parse_map("type octile\nheight 2\nwidth 3\nmap\n..@\n.T.\n")?;
///     assert_eq!(grid.dims(), [3, 2]);
///     assert!(grid.is_blocked(grid.cell([2, 0]).unwrap()));
///     assert!(grid.passable(grid.cell([2, 1]).unwrap()));
///     Ok(())
/// }
/// ```
pub fn parse_map(text: &str) -> Result<Grid<2>, MovingAiError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, line)| (i + 1, line.trim_end()));
    let mut header = |key: &str| -> Result<Option<u32>, MovingAiError> {
        let (number, line) = lines
            .next()
            .ok_or_else(|| format_error(0, format!("the file ends before `{key}`")))?;
        let mut words = line.split_whitespace();
        if words.next() != Some(key) {
            return Err(format_error(
                number,
                format!("expected `{key}`, found `{line}`"),
            ));
        }
        match (key, words.next()) {
            ("type" | "map", _) => Ok(None),
            (_, Some(value)) => value.parse().map(Some).map_err(|_| {
                format_error(
                    number,
                    format!("`{key}` takes a whole number, not `{value}`"),
                )
            }),
            (_, None) => Err(format_error(number, format!("`{key}` without a value"))),
        }
    };
    header("type")?;
    let height = header("height")?.unwrap_or(0);
    let width = header("width")?.unwrap_or(0);
    header("map")?;
    let mut passable = Vec::with_capacity(width as usize * height as usize);
    let mut rows = 0;
    for (number, row) in lines.by_ref().take(height as usize) {
        if row.chars().count() != width as usize {
            return Err(format_error(
                number,
                format!(
                    "a row of {} characters in a map {width} wide",
                    row.chars().count()
                ),
            ));
        }
        for c in row.chars() {
            passable.push(match c {
                '.' | 'G' | 'S' => true,
                '@' | 'O' | 'T' | 'W' => false,
                _ => {
                    return Err(format_error(
                        number,
                        format!("`{c}` is not a map character (. G S @ O T W)"),
                    ));
                }
            });
        }
        rows += 1;
    }
    if rows < height {
        return Err(format_error(
            0,
            format!("{rows} rows of a map {height} high"),
        ));
    }
    Ok(
        Grid::from_bitmap([width, height], Neighbourhood::Full, &passable)?
            .with_corner_rule(CornerRule::NoCornerCutting),
    )
}

/// The scenarios of a `.scen` file's text.
///
/// # Errors
///
/// [`MovingAiError::Format`] naming the line: a missing `version` line or a query line without
/// its nine fields.
pub fn parse_scenarios(text: &str) -> Result<Vec<Scenario>, MovingAiError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, line)| (i + 1, line.trim()));
    match lines.next() {
        Some((_, line)) if line.starts_with("version") => {}
        Some((number, line)) => {
            return Err(format_error(
                number,
                format!("expected `version 1`, found `{line}`"),
            ));
        }
        None => return Err(format_error(0, "an empty file; expected `version 1`")),
    }
    lines
        .filter(|(_, line)| !line.is_empty())
        .map(|(number, line)| parse_scenario(number, line))
        .collect()
}

fn parse_scenario(number: usize, line: &str) -> Result<Scenario, MovingAiError> {
    let fields: Vec<&str> = line.split_whitespace().collect();
    let [bucket, map, width, height, sx, sy, gx, gy, optimal] = fields[..] else {
        return Err(format_error(
            number,
            format!(
                "{} fields; a query has 9 (bucket, map, width, height, start x y, goal x y, length)",
                fields.len()
            ),
        ));
    };
    let whole = |field: &str, what: &str| {
        field
            .parse::<u32>()
            .map_err(|_| format_error(number, format!("{what} `{field}` is not a whole number")))
    };
    let length = optimal
        .parse::<f64>()
        .ok()
        .filter(|l| l.is_finite() && *l >= 0.0)
        .ok_or_else(|| format_error(number, format!("length `{optimal}` is not a number >= 0")))?;
    let decimals = optimal
        .split_once('.')
        .map_or(0, |(_, fraction)| fraction.len());
    Ok(Scenario {
        bucket: whole(bucket, "bucket")?,
        map: map.to_owned(),
        size: [whole(width, "width")?, whole(height, "height")?],
        start: [whole(sx, "start x")?, whole(sy, "start y")?],
        goal: [whole(gx, "goal x")?, whole(gy, "goal y")?],
        optimal: length,
        tolerance: 0.5 * 10f64.powi(-i32::try_from(decimals).unwrap_or(i32::MAX)) + 1e-9,
    })
}

/// The text of the `arena` map (49 × 49, Dragon Age: Origins set), embedded: the default map of
/// the benchmarks and examples. From the MovingAI benchmarks as the `pathfinding` crate 4.16
/// (MIT or Apache-2.0) distributes them.
pub const ARENA_MAP: &str = include_str!("../../data/movingai/arena.map");

/// The text of the arena map's 160 scenarios, embedded (see [`ARENA_MAP`]).
pub const ARENA_SCENARIOS: &str = include_str!("../../data/movingai/arena.map.scen");

/// The embedded arena map and its 160 scenarios, parsed.
///
/// # Errors
///
/// None in practice (the files are checked by the test suite); the type is that of the parsers.
pub fn arena() -> Result<(Grid<2>, Vec<Scenario>), MovingAiError> {
    Ok((parse_map(ARENA_MAP)?, parse_scenarios(ARENA_SCENARIOS)?))
}

/// [`parse_map`] of the file at `path`.
///
/// # Errors
///
/// [`MovingAiError::Read`], or as [`parse_map`].
pub fn load_map(path: impl AsRef<Path>) -> Result<Grid<2>, MovingAiError> {
    parse_map(&read(path.as_ref())?)
}

/// [`parse_scenarios`] of the file at `path`.
///
/// # Errors
///
/// [`MovingAiError::Read`], or as [`parse_scenarios`].
pub fn load_scenarios(path: impl AsRef<Path>) -> Result<Vec<Scenario>, MovingAiError> {
    parse_scenarios(&read(path.as_ref())?)
}

fn read(path: &Path) -> Result<String, MovingAiError> {
    std::fs::read_to_string(path).map_err(|source| MovingAiError::Read {
        file: path.display().to_string(),
        source,
    })
}
