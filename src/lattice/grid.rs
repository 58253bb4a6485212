//! N-dimensional grids with per-cell cost multipliers.

use std::ops::Range;

use crate::search::{Admissibility, Heuristic, Lattice, Metric, Predecessors};

/// A cell of a [`Grid`]: its index, in which the first axis varies fastest.
///
/// Convert with [`Grid::cell`] and [`Grid::coords`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Cell(pub u32);

/// Which neighbours of a cell are its successors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Neighbourhood {
    /// The 2·D cells one step along an axis: 4-connected in 2-D, 6-connected in 3-D.
    Orthogonal,
    /// All 3^D − 1 cells that differ by at most one in every coordinate: 8-connected in 2-D,
    /// 26-connected in 3-D.
    Full,
}

/// Whether a diagonal step may pass the corner of a blocked cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum CornerRule {
    /// A step into a passable cell is allowed whatever it passes.
    #[default]
    CutCorners,
    /// A step that changes several coordinates is allowed only when every cell it passes the
    /// corner of (each cell reached by changing only some of those coordinates) is passable:
    /// in 2-D, a diagonal step needs both orthogonal neighbours free. The rule of the MovingAI
    /// benchmarks (Sturtevant 2012).
    NoCornerCutting,
}

/// One of a grid's moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step<const D: usize> {
    /// The change of each coordinate, −1, 0 or 1.
    pub delta: [i8; D],
    /// The Euclidean length of the move, `sqrt(number of axes changed)`.
    pub length: f64,
    /// The change of the cell index.
    offset: i64,
}

/// Why a grid could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GridError {
    /// An axis has length zero.
    #[error("grid axis {axis} has length zero; every axis needs at least one cell")]
    EmptyAxis {
        /// The axis.
        axis: usize,
    },
    /// The grid has no axes.
    #[error("a grid needs at least one axis")]
    NoAxes,
    /// More cells than a `u32` index can address.
    #[error("grid of {cells} cells is too large: at most 2^32 - 2 cells")]
    TooLarge {
        /// The number of cells asked for.
        cells: u128,
    },
    /// A full neighbourhood in so many dimensions has too many steps.
    #[error(
        "a full neighbourhood in {dimensions} dimensions has 3^D - 1 steps; use at most 10 dimensions"
    )]
    TooManyDimensions {
        /// D.
        dimensions: usize,
    },
    /// The multipliers do not match the grid.
    #[error("{given} multipliers given for a grid of {cells} cells")]
    MultiplierCount {
        /// The number of cells.
        cells: usize,
        /// The number of multipliers.
        given: usize,
    },
    /// A multiplier is NaN or negative.
    #[error(
        "multiplier {value} of cell {cell} is invalid: multipliers must be non-negative, or \
         infinite for a cell that cannot be entered"
    )]
    InvalidMultiplier {
        /// The cell's index.
        cell: usize,
        /// The value.
        value: f64,
    },
    /// The passability map does not match the grid.
    #[error("{given} passability flags given for a grid of {cells} cells")]
    BitmapSize {
        /// The number of cells.
        cells: usize,
        /// The number of flags.
        given: usize,
    },
    /// A cell index beyond the grid.
    #[error("cell {cell} is outside the grid of {cells} cells")]
    CellOutside {
        /// The cell's index.
        cell: usize,
        /// The number of cells.
        cells: usize,
    },
    /// A range of multipliers is empty or not finite and non-negative.
    #[error("multiplier range {start}..{end} is invalid: it needs 0 <= start < end < infinity")]
    InvalidRange {
        /// Its start.
        start: f64,
        /// Its end.
        end: f64,
    },
}

/// A D-dimensional grid of cells. Entering a cell costs the length of the step times the
/// cell's multiplier (1 unless set); an infinite multiplier makes the cell an obstacle.
///
/// The grid is a [`Lattice`] with a dense index (the cell index), its cost is [`GridCost`] and
/// its heuristic [`GridDistance`].
///
/// # Example
///
/// ```
/// use covplan::lattice::{Grid, Neighbourhood};
///
/// let grid = Grid::new([1000, 1000], Neighbourhood::Full)?.with_hashed_multipliers(7, 1.0..2.0)?;
/// assert_eq!(grid.len(), 1_000_000);
/// assert_eq!(grid.steps().len(), 8);
/// let cell = grid.cell([3, 4]).unwrap();
/// assert_eq!(grid.coords(cell), [3, 4]);
/// assert!((1.0..2.0).contains(&grid.multiplier(cell).unwrap()));
/// # Ok::<(), covplan::lattice::GridError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Grid<const D: usize> {
    dims: [u32; D],
    len: usize,
    neighbourhood: Neighbourhood,
    steps: Vec<Step<D>>,
    multipliers: Vec<f64>,
    /// The smallest finite multiplier (0 if there is none): the heuristics' scale.
    min_multiplier: f64,
    corner_rule: CornerRule,
    /// Per step, the index offsets of the cells whose corner it passes (empty for a step along
    /// one axis).
    corners: Vec<Vec<i64>>,
}

impl<const D: usize> Grid<D> {
    /// A grid with `dims[axis]` cells along each axis, all multipliers 1.
    ///
    /// # Errors
    ///
    /// [`GridError`] for no axes, an empty axis, more than 2^32 − 2 cells, or a full
    /// neighbourhood in more than 10 dimensions.
    pub fn new(dims: [u32; D], neighbourhood: Neighbourhood) -> Result<Self, GridError> {
        if D == 0 {
            return Err(GridError::NoAxes);
        }
        if let Some(axis) = dims.iter().position(|&n| n == 0) {
            return Err(GridError::EmptyAxis { axis });
        }
        let cells: u128 = dims.iter().map(|&n| u128::from(n)).product();
        if cells >= u128::from(u32::MAX) {
            return Err(GridError::TooLarge { cells });
        }
        if neighbourhood == Neighbourhood::Full && D > 10 {
            return Err(GridError::TooManyDimensions { dimensions: D });
        }
        let len = cells as usize;
        let mut grid = Self {
            dims,
            len,
            neighbourhood,
            steps: Vec::new(),
            multipliers: vec![1.0; len],
            min_multiplier: 1.0,
            corner_rule: CornerRule::default(),
            corners: Vec::new(),
        };
        grid.steps = grid.make_steps();
        grid.corners = grid
            .steps
            .iter()
            .map(|step| grid.corner_offsets(step))
            .collect();
        Ok(grid)
    }

    /// A grid whose cells are passable where `passable` (in cell-index order) says so, blocked
    /// elsewhere: a map. Passable cells have multiplier 1.
    ///
    /// # Errors
    ///
    /// As [`new`](Self::new); [`GridError::BitmapSize`] unless there is one flag per cell.
    ///
    /// # Example
    ///
    /// ```
    /// use covplan::lattice::{CornerRule, Grid, Neighbourhood};
    ///
    /// fn main() -> Result<(), Box<dyn std::error::Error>> {
    ///     // . #
    ///     // . .
    ///     let map = [true, false, true, true];
    ///     let grid = Grid::from_bitmap([2, 2], Neighbourhood::Full, &map)?
    ///         .with_corner_rule(CornerRule::NoCornerCutting);
    ///     let corner = grid.cell([1, 0]).ok_or("no cell")?;
    ///     assert!(grid.is_blocked(corner));
    ///     Ok(())
    /// }
    /// ```
    pub fn from_bitmap(
        dims: [u32; D],
        neighbourhood: Neighbourhood,
        passable: &[bool],
    ) -> Result<Self, GridError> {
        let grid = Self::new(dims, neighbourhood)?;
        if passable.len() != grid.len {
            return Err(GridError::BitmapSize {
                cells: grid.len,
                given: passable.len(),
            });
        }
        let multipliers = passable
            .iter()
            .map(|&free| if free { 1.0 } else { f64::INFINITY })
            .collect();
        grid.with_multipliers(multipliers)
    }

    /// The grid with diagonal steps past blocked corners allowed or not.
    #[must_use]
    pub fn with_corner_rule(mut self, rule: CornerRule) -> Self {
        self.corner_rule = rule;
        self
    }

    /// Its corner rule.
    pub fn corner_rule(&self) -> CornerRule {
        self.corner_rule
    }

    /// The index offsets of the cells whose corner `step` passes: every nonzero proper subset of
    /// its changed coordinates.
    fn corner_offsets(&self, step: &Step<D>) -> Vec<i64> {
        let mut strides = [0i64; D];
        let mut stride = 1i64;
        for (axis, &n) in self.dims.iter().enumerate() {
            strides[axis] = stride;
            stride *= i64::from(n);
        }
        let changed: Vec<usize> = (0..D).filter(|&axis| step.delta[axis] != 0).collect();
        let full = (1u32 << changed.len()) - 1;
        (1..full)
            .map(|subset| {
                changed
                    .iter()
                    .enumerate()
                    .filter(|&(bit, _)| subset & (1 << bit) != 0)
                    .map(|(_, &axis)| i64::from(step.delta[axis]) * strides[axis])
                    .sum()
            })
            .collect()
    }

    fn make_steps(&self) -> Vec<Step<D>> {
        let mut strides = [0i64; D];
        let mut stride = 1i64;
        for (axis, &n) in self.dims.iter().enumerate() {
            strides[axis] = stride;
            stride *= i64::from(n);
        }
        let mut deltas: Vec<[i8; D]> = Vec::new();
        match self.neighbourhood {
            Neighbourhood::Orthogonal => {
                for axis in 0..D {
                    for sign in [-1, 1] {
                        let mut delta = [0; D];
                        delta[axis] = sign;
                        deltas.push(delta);
                    }
                }
            }
            Neighbourhood::Full => {
                // Every vector of {-1, 0, 1}^D but zero, in base-3 counting order.
                for code in 0..3usize.pow(D as u32) {
                    let mut delta = [0; D];
                    let mut rest = code;
                    for d in &mut delta {
                        *d = (rest % 3) as i8 - 1;
                        rest /= 3;
                    }
                    if delta.iter().any(|&d| d != 0) {
                        deltas.push(delta);
                    }
                }
            }
        }
        deltas
            .into_iter()
            .map(|delta| {
                let changed = delta.iter().filter(|&&d| d != 0).count();
                let offset = delta
                    .iter()
                    .zip(strides)
                    .map(|(&d, s)| i64::from(d) * s)
                    .sum();
                Step {
                    delta,
                    length: (changed as f64).sqrt(),
                    offset,
                }
            })
            .collect()
    }

    /// Sets the multiplier of every cell, in cell-index order.
    ///
    /// # Errors
    ///
    /// [`GridError::MultiplierCount`] if there is not one per cell,
    /// [`GridError::InvalidMultiplier`] for a NaN or negative one.
    pub fn with_multipliers(mut self, multipliers: Vec<f64>) -> Result<Self, GridError> {
        if multipliers.len() != self.len {
            return Err(GridError::MultiplierCount {
                cells: self.len,
                given: multipliers.len(),
            });
        }
        if let Some((cell, &value)) = multipliers
            .iter()
            .enumerate()
            .find(|&(_, &m)| m.is_nan() || m < 0.0)
        {
            return Err(GridError::InvalidMultiplier { cell, value });
        }
        self.min_multiplier = multipliers
            .iter()
            .copied()
            .filter(|m| m.is_finite())
            .reduce(f64::min)
            .unwrap_or(0.0);
        self.multipliers = multipliers;
        Ok(self)
    }

    /// Sets each cell's multiplier to a fixed pseudo-random value in `range`, from a hash
    /// (`SplitMix64`) of `seed` and the cell index: reproducible terrain for tests and benchmarks.
    ///
    /// # Errors
    ///
    /// [`GridError::InvalidRange`] unless `0 ≤ range.start < range.end < ∞`.
    pub fn with_hashed_multipliers(self, seed: u64, range: Range<f64>) -> Result<Self, GridError> {
        let Range { start, end } = range;
        if !(start >= 0.0 && start < end && end.is_finite()) {
            return Err(GridError::InvalidRange { start, end });
        }
        let multipliers = (0..self.len as u64)
            .map(|cell| {
                let unit = (splitmix64(seed ^ cell) >> 11) as f64 / (1u64 << 53) as f64;
                start + (end - start) * unit
            })
            .collect();
        self.with_multipliers(multipliers)
    }

    /// Changes the multiplier of one cell: `f64::INFINITY` blocks it, a finite value opens it.
    ///
    /// The grid's smallest multiplier, the heuristics' scale, is lowered if need be but never
    /// raised, so that a [`GridDistance`] stays admissible. An incremental search
    /// ([`Lpa`](crate::search::Lpa)) needs to be told which edges changed:
    /// [`edges_through`](Self::edges_through) lists them. It also keeps the heuristic values it
    /// computed, which a lowered minimum can make overestimate: after lowering the smallest
    /// multiplier, start a new `Lpa`.
    ///
    /// # Errors
    ///
    /// [`GridError::CellOutside`], or [`GridError::InvalidMultiplier`] for NaN or a negative
    /// value; the grid is unchanged.
    pub fn set_multiplier(&mut self, cell: Cell, multiplier: f64) -> Result<(), GridError> {
        let index = cell.0 as usize;
        if index >= self.len {
            return Err(GridError::CellOutside {
                cell: index,
                cells: self.len,
            });
        }
        if multiplier.is_nan() || multiplier < 0.0 {
            return Err(GridError::InvalidMultiplier {
                cell: index,
                value: multiplier,
            });
        }
        if multiplier < self.min_multiplier {
            self.min_multiplier = multiplier;
        }
        self.multipliers[index] = multiplier;
        Ok(())
    }

    /// The edges whose cost depends on `cell`'s multiplier, as `(from, to)`: the edges into it,
    /// and under [`CornerRule::NoCornerCutting`] also every edge into its neighbours (a superset
    /// of the diagonal steps past its corners). What to report to an incremental search after
    /// [`set_multiplier`](Self::set_multiplier).
    /// Empty for a cell outside the grid.
    pub fn edges_through(&self, cell: Cell) -> Vec<(Cell, Cell)> {
        if cell.0 as usize >= self.len {
            return Vec::new();
        }
        let mut into = Vec::new();
        let mut edges = Vec::new();
        let mut add_into = |target: Cell, edges: &mut Vec<(Cell, Cell)>| {
            into.clear();
            self.predecessors(&target, &mut into);
            edges.extend(into.iter().map(|&(from, _)| (from, target)));
        };
        add_into(cell, &mut edges);
        if self.corner_rule == CornerRule::NoCornerCutting {
            for (next, _) in self.neighbours(cell) {
                add_into(next, &mut edges);
            }
        }
        edges
    }

    /// The number of cells along each axis.
    pub fn dims(&self) -> [u32; D] {
        self.dims
    }

    /// The number of cells.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always `false`: a grid has at least one cell.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The neighbourhood.
    pub fn neighbourhood(&self) -> Neighbourhood {
        self.neighbourhood
    }

    /// The moves; a successor's edge is its index in this slice.
    pub fn steps(&self) -> &[Step<D>] {
        &self.steps
    }

    /// The cell at `coords`, if it is inside the grid.
    pub fn cell(&self, coords: [u32; D]) -> Option<Cell> {
        let mut index = 0u64;
        for axis in (0..D).rev() {
            if coords[axis] >= self.dims[axis] {
                return None;
            }
            index = index * u64::from(self.dims[axis]) + u64::from(coords[axis]);
        }
        Some(Cell(index as u32))
    }

    /// The coordinates of `cell`.
    #[inline]
    pub fn coords(&self, cell: Cell) -> [u32; D] {
        let mut coords = [0; D];
        let mut rest = cell.0;
        for (coord, &n) in coords.iter_mut().zip(&self.dims[..D - 1]) {
            *coord = rest % n;
            rest /= n;
        }
        // What is left is the last coordinate: one division fewer than a loop over all axes.
        coords[D - 1] = rest;
        coords
    }

    /// The cells next to `cell` in its neighbourhood, each with the number of its step; the
    /// lattice's successors.
    #[inline]
    pub fn neighbours(&self, cell: Cell) -> impl Iterator<Item = (Cell, u32)> + '_ {
        let coords = self.coords(cell);
        let interior = self.coords_interior(coords);
        let index = i64::from(cell.0);
        self.steps.iter().enumerate().filter_map(move |(k, step)| {
            let inside = interior
                || (0..D).all(|axis| {
                    let c = i64::from(coords[axis]) + i64::from(step.delta[axis]);
                    c >= 0 && c < i64::from(self.dims[axis])
                });
            inside.then_some((Cell((index + step.offset) as u32), k as u32))
        })
    }

    /// Whether no coordinate of `cell` is on the border, so that every step stays inside.
    #[inline]
    fn is_interior(&self, cell: Cell) -> bool {
        self.coords_interior(self.coords(cell))
    }

    #[inline]
    fn coords_interior(&self, coords: [u32; D]) -> bool {
        (0..D).all(|axis| (1..self.dims[axis] - 1).contains(&coords[axis]))
    }

    /// The multiplier of `cell`; `None` for a cell outside the grid.
    #[inline]
    pub fn multiplier(&self, cell: Cell) -> Option<f64> {
        self.multipliers.get(cell.0 as usize).copied()
    }

    /// Whether `cell` cannot be entered (its multiplier is infinite); `true` outside the grid.
    #[inline]
    pub fn is_blocked(&self, cell: Cell) -> bool {
        self.multiplier(cell).is_none_or(|m| m == f64::INFINITY)
    }

    /// Whether `cell` can be entered.
    #[inline]
    pub fn passable(&self, cell: Cell) -> bool {
        !self.is_blocked(cell)
    }

    /// The smallest finite multiplier (0 if every cell is an obstacle).
    pub fn min_multiplier(&self) -> f64 {
        self.min_multiplier
    }

    /// The cost of moving by `step` into `to`: `step.length × multiplier(to)`, or `None` if `to`
    /// is an obstacle (or `step` or `to` is not of this grid). The corner rule is not applied
    /// here: see [`move_cost`](Self::move_cost).
    #[inline]
    pub fn step_cost(&self, step: usize, to: Cell) -> Option<f64> {
        let multiplier = self.multiplier(to)?;
        let step = self.steps.get(step)?;
        (multiplier < f64::INFINITY).then_some(step.length * multiplier)
    }

    /// The cost of the move from `from` by `step` (into `from + step`, which the caller has
    /// inside the grid): [`step_cost`](Self::step_cost), and `None` when the
    /// [corner rule](CornerRule::NoCornerCutting) forbids passing a blocked corner.
    #[inline]
    pub fn move_cost(&self, from: Cell, step: usize, to: Cell) -> Option<f64> {
        let cost = self.step_cost(step, to)?;
        if self.corner_rule == CornerRule::NoCornerCutting {
            let index = i64::from(from.0);
            // Each corner cell takes one coordinate from `from` and the rest from `to`, so it
            // is inside the grid whenever both ends are.
            let blocked = self
                .corners
                .get(step)?
                .iter()
                .any(|&offset| self.multipliers[(index + offset) as usize] == f64::INFINITY);
            if blocked {
                return None;
            }
        }
        Some(cost)
    }

    /// The edge costs of this grid.
    pub fn metric(&self) -> GridCost<'_, D> {
        GridCost { grid: self }
    }

    /// The length of a shortest path between two cells on the grid with all multipliers 1.
    ///
    /// With the differences `a₁ ≥ a₂ ≥ … ≥ a_D` of the coordinates sorted: `Σ aᵢ` for the
    /// orthogonal neighbourhood, `Σ (aᵢ − aᵢ₊₁)·√i` (with `a_{D+1} = 0`) for the full one.
    pub fn lattice_distance(&self, a: Cell, b: Cell) -> f64 {
        self.coords_distance(self.coords(a), self.coords(b))
    }

    #[inline]
    fn coords_distance(&self, a: [u32; D], b: [u32; D]) -> f64 {
        let mut diffs = [0u32; D];
        for axis in 0..D {
            diffs[axis] = a[axis].abs_diff(b[axis]);
        }
        match self.neighbourhood {
            Neighbourhood::Orthogonal => diffs.iter().map(|&d| f64::from(d)).sum(),
            Neighbourhood::Full => {
                diffs.sort_unstable_by(|x, y| y.cmp(x));
                (0..D)
                    .map(|i| {
                        let next = if i + 1 < D { diffs[i + 1] } else { 0 };
                        f64::from(diffs[i] - next) * ((i + 1) as f64).sqrt()
                    })
                    .sum()
            }
        }
    }
}

/// `SplitMix64` (Steele, Lea, Flood 2014): a fixed, well-mixed hash of a 64-bit value.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl<const D: usize> Lattice for Grid<D> {
    type State = Cell;
    type Edge = u32;

    #[inline]
    fn successors(&self, cell: &Cell, out: &mut Vec<(Cell, u32)>) {
        if self.is_interior(*cell) {
            // Every step stays inside: an exact-size iterator, which the `Vec` extends with one
            // capacity check instead of one per step.
            let index = i64::from(cell.0);
            out.extend(
                self.steps
                    .iter()
                    .enumerate()
                    .map(|(k, step)| (Cell((index + step.offset) as u32), k as u32)),
            );
        } else {
            out.extend(self.neighbours(*cell));
        }
    }

    fn index_count(&self) -> Option<usize> {
        Some(self.len)
    }

    #[inline]
    fn index_of(&self, cell: &Cell) -> Option<usize> {
        let index = cell.0 as usize;
        (index < self.len).then_some(index)
    }

    #[inline]
    fn state_at(&self, index: usize) -> Option<Cell> {
        (index < self.len).then_some(Cell(index as u32))
    }
}

impl<const D: usize> Predecessors for Grid<D> {
    /// Every step is reversible, so the predecessors are the neighbours, each with the step that
    /// leads from it here (the opposite of the step that leads there).
    #[inline]
    fn predecessors(&self, cell: &Cell, out: &mut Vec<(Cell, u32)>) {
        let index = i64::from(cell.0);
        if self.is_interior(*cell) {
            out.extend(
                self.steps
                    .iter()
                    .enumerate()
                    .map(|(k, step)| (Cell((index - step.offset) as u32), k as u32)),
            );
            return;
        }
        let coords = self.coords(*cell);
        out.extend(self.steps.iter().enumerate().filter_map(|(k, step)| {
            let inside = (0..D).all(|axis| {
                let c = i64::from(coords[axis]) - i64::from(step.delta[axis]);
                c >= 0 && c < i64::from(self.dims[axis])
            });
            inside.then_some((Cell((index - step.offset) as u32), k as u32))
        }));
    }
}

/// The edge costs of a [`Grid`]: the step's length times the multiplier of the cell entered.
#[derive(Clone, Copy, Debug)]
pub struct GridCost<'g, const D: usize> {
    grid: &'g Grid<D>,
}

impl<const D: usize> Metric<Cell, u32> for GridCost<'_, D> {
    #[inline]
    fn cost(&mut self, from: &Cell, to: &Cell, step: u32) -> Option<f64> {
        self.grid.move_cost(*from, step as usize, *to)
    }

    #[inline]
    fn estimate(&self, _from: &Cell, _to: &Cell, step: u32) -> f64 {
        self.grid
            .steps
            .get(step as usize)
            .map_or(0.0, |step| step.length * self.grid.min_multiplier)
    }

    /// The shortest step's length times the smallest multiplier: the cost of that step into
    /// that cell, and by the monotonicity of rounding no more than any other step's cost.
    fn min_cost(&self) -> f64 {
        let shortest = self.grid.steps.iter().map(|step| step.length);
        shortest.fold(f64::INFINITY, f64::min) * self.grid.min_multiplier
    }
}

/// The heuristic of a [`Grid`]: [`Grid::lattice_distance`] to the goal times the smallest
/// multiplier (on a 2-D 8-connected grid, the octile distance). Consistent, and exact when all
/// multipliers are equal and nothing is blocked.
#[derive(Clone, Copy, Debug)]
pub struct GridDistance<'g, const D: usize> {
    grid: &'g Grid<D>,
    goal: [u32; D],
}

impl<'g, const D: usize> GridDistance<'g, D> {
    /// The heuristic for reaching `goal` on `grid`.
    pub fn new(grid: &'g Grid<D>, goal: Cell) -> Self {
        Self {
            grid,
            goal: grid.coords(goal),
        }
    }
}

impl<const D: usize> Heuristic<Cell> for GridDistance<'_, D> {
    #[inline]
    fn estimate(&mut self, cell: &Cell) -> f64 {
        self.grid.min_multiplier
            * self
                .grid
                .coords_distance(self.grid.coords(*cell), self.goal)
    }

    fn admissibility(&self) -> Admissibility {
        Admissibility::Consistent
    }
}
