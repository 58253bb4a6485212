//! The SE(2) lattice: positions on a square grid times a ring of headings.

use std::f64::consts::TAU;

use crate::kinematics::{Pose, wrap_angle};
use crate::search::{Lattice, Predecessors};

/// A cell of an [`Se2Lattice`]: its dense index, position index `i` fastest, heading slowest.
///
/// Convert with [`Se2Lattice::cell`] and [`Se2Lattice::coords`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Se2Cell(pub u32);

/// One of the lattice's moves: a change of cell and the task-space increment it makes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se2Move {
    /// `(di, dj, dk)`, each −1, 0 or 1.
    pub delta: [i8; 3],
    /// `[Δx, Δy, Δφ] = [di·h, dj·h, dk·2π/K]`: the straight segment in `(x, y, φ)` the move
    /// stands for (`Δφ` is the turn made, not wrapped).
    pub increment: [f64; 3],
}

/// Why an SE(2) lattice could not be built, or a pose has no cell.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Se2Error {
    /// The resolution must be finite and positive.
    #[error("lattice resolution {resolution} is invalid: it must be finite and positive")]
    InvalidResolution {
        /// The value given.
        resolution: f64,
    },
    /// At least one heading.
    #[error("a lattice needs at least one heading, got 0")]
    NoHeadings,
    /// Empty bounds, or bounds that are not finite.
    #[error(
        "lattice bounds x [{}, {}], y [{}, {}] hold no lattice point; give finite bounds with min ≤ max \
         at least one resolution step wide",
        x[0], x[1], y[0], y[1]
    )]
    EmptyBounds {
        /// x range.
        x: [f64; 2],
        /// y range.
        y: [f64; 2],
    },
    /// More cells than a `u32` index can address.
    #[error("a lattice of {cells} cells is too large: at most 2^32 - 2; coarsen the resolution")]
    TooLarge {
        /// The number of cells asked for.
        cells: u128,
    },
    /// A pose outside the lattice's bounds.
    #[error(
        "pose ({:.6}, {:.6}) lies outside the lattice, which spans x [{:.6}, {:.6}], y [{:.6}, {:.6}]",
        pose.x, pose.y, x[0], x[1], y[0], y[1]
    )]
    OutsideLattice {
        /// The pose.
        pose: Pose,
        /// The lattice's x range.
        x: [f64; 2],
        /// The lattice's y range.
        y: [f64; 2],
    },
    /// A pose that is not on a lattice point.
    #[error(
        "pose ({:.6}, {:.6}, {:.6} rad) is not a lattice point: the nearest is ({:.6}, {:.6}, {:.6} rad); \
         move the pose or anchor the lattice at it",
        pose.x, pose.y, pose.phi, nearest.x, nearest.y, nearest.phi
    )]
    OffLattice {
        /// The pose.
        pose: Pose,
        /// The nearest lattice point.
        nearest: Pose,
    },
    /// A pose with a NaN or infinite coordinate.
    #[error("pose ({}, {}, {}) is not finite", pose.x, pose.y, pose.phi)]
    NonFinite {
        /// The pose.
        pose: Pose,
    },
}

/// The paper's lattice over SE(2): cells `(i, j, k)` at position `origin + (i, j)·h` with heading
/// `k · 2π/K`, and as successors the other 26 cells of the 3 × 3 × 3 block around a cell.
///
/// The paper counts "27 neighbours": 9 position offsets times 3 heading changes (−1, 0, +1 step
/// of 2π/K, wrapping around) include the cell itself, so there are **26 real successors**, among
/// them two turns in place. Cells at the edge of the bounds have fewer. With `K = 2` the turns
/// +1 and −1 reach the same heading and only +1 is kept; with `K = 1` there are no turns.
///
/// # Example
///
/// ```
/// use covplan::kinematics::Pose;
/// use covplan::lattice::Se2Lattice;
/// use covplan::search::Lattice;
///
/// let lattice = Se2Lattice::covering(0.5, 4, [0.0, 0.0], [-1.0, 1.0], [-1.0, 1.0])?;
/// assert_eq!(lattice.size(), [5, 5, 4]);
/// let centre = lattice.cell_at(&Pose::new(0.0, 0.0, std::f64::consts::FRAC_PI_2))?;
/// assert_eq!(lattice.coords(centre), [2, 2, 1]);
/// let mut successors = Vec::new();
/// lattice.successors(&centre, &mut successors);
/// assert_eq!(successors.len(), 26);
/// # Ok::<(), covplan::lattice::Se2Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Se2Lattice {
    resolution: f64,
    headings: u32,
    origin: [f64; 2],
    size: [u32; 2],
    moves: Vec<Se2Move>,
}

impl Se2Lattice {
    /// The paper's number of headings: 0°, 90°, 180°, 270°.
    pub const PAPER_HEADINGS: u32 = 4;

    /// A lattice of `size[0] × size[1]` positions from `origin` in steps of `resolution`, each
    /// with `headings` headings.
    ///
    /// # Errors
    ///
    /// [`Se2Error`] for a resolution that is not finite and positive, no headings, an empty size
    /// or a non-finite origin, or more cells than a `u32` can index.
    pub fn new(
        resolution: f64,
        headings: u32,
        origin: [f64; 2],
        size: [u32; 2],
    ) -> Result<Self, Se2Error> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(Se2Error::InvalidResolution { resolution });
        }
        if headings == 0 {
            return Err(Se2Error::NoHeadings);
        }
        if size.contains(&0) || !origin.iter().all(|o| o.is_finite()) {
            let far = |o: f64, n: u32| [o, o + f64::from(n.saturating_sub(1)) * resolution];
            return Err(Se2Error::EmptyBounds {
                x: far(origin[0], size[0]),
                y: far(origin[1], size[1]),
            });
        }
        let cells = u128::from(size[0]) * u128::from(size[1]) * u128::from(headings);
        if cells >= u128::from(u32::MAX) {
            return Err(Se2Error::TooLarge { cells });
        }
        Ok(Self {
            resolution,
            headings,
            origin,
            size,
            moves: moves(resolution, headings),
        })
    }

    /// The lattice of all points `anchor + (i, j)·h` (integers `i`, `j`) inside the box
    /// `x × y`, with `headings` headings. Anchor it at the start pose to put the start on a
    /// lattice point.
    ///
    /// # Errors
    ///
    /// As [`new`](Self::new); [`Se2Error::EmptyBounds`] when the box holds no such point.
    pub fn covering(
        resolution: f64,
        headings: u32,
        anchor: [f64; 2],
        x: [f64; 2],
        y: [f64; 2],
    ) -> Result<Self, Se2Error> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(Se2Error::InvalidResolution { resolution });
        }
        let empty = Se2Error::EmptyBounds { x, y };
        let axis = |range: [f64; 2], anchor: f64| -> Result<(f64, u32), Se2Error> {
            // A relative slack, so that a bound meant as a multiple of the step (2.4 at 0.1) is
            // not lost to rounding (23.999…).
            let first = ((range[0] - anchor) / resolution - 1e-9).ceil();
            let last = ((range[1] - anchor) / resolution + 1e-9).floor();
            if !(first.is_finite() && last.is_finite() && anchor.is_finite()) || last < first {
                return Err(empty);
            }
            let count = last - first + 1.0;
            if count >= f64::from(u32::MAX) {
                return Err(Se2Error::TooLarge {
                    cells: count as u128,
                });
            }
            Ok((anchor + first * resolution, count as u32))
        };
        let (x0, nx) = axis(x, anchor[0])?;
        let (y0, ny) = axis(y, anchor[1])?;
        Self::new(resolution, headings, [x0, y0], [nx, ny])
    }

    /// The lattice that covers the square `[−reach, reach]²` around an arm's base, at multiples
    /// of the resolution.
    ///
    /// # Errors
    ///
    /// As [`covering`](Self::covering).
    pub fn around_base(reach: f64, resolution: f64, headings: u32) -> Result<Self, Se2Error> {
        Self::covering(
            resolution,
            headings,
            [0.0, 0.0],
            [-reach, reach],
            [-reach, reach],
        )
    }

    /// The grid step `h`.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The number of headings `K`.
    pub fn headings(&self) -> u32 {
        self.headings
    }

    /// `[positions along x, positions along y, headings]`.
    pub fn size(&self) -> [u32; 3] {
        [self.size[0], self.size[1], self.headings]
    }

    /// The number of cells.
    pub fn len(&self) -> usize {
        self.size[0] as usize * self.size[1] as usize * self.headings as usize
    }

    /// Whether the lattice has no cells (never: construction rejects that).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The x and y ranges covered by lattice points.
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        let end =
            |axis: usize| self.origin[axis] + f64::from(self.size[axis] - 1) * self.resolution;
        ([self.origin[0], end(0)], [self.origin[1], end(1)])
    }

    /// Calls `visit` with each neighbour of `cell` and the index of its move in
    /// [`moves`](Self::moves): the successors of [`Lattice::successors`], without a buffer.
    pub fn for_each_successor(&self, cell: Se2Cell, visit: impl FnMut(Se2Cell, u8)) {
        self.for_each_neighbour(cell, 1, visit);
    }

    /// Calls `visit` with each state `from` whose move `edge` leads to `cell` (`direction` −1),
    /// or each state that `cell`'s move `edge` leads to (`direction` 1).
    fn for_each_neighbour(&self, cell: Se2Cell, direction: i8, mut visit: impl FnMut(Se2Cell, u8)) {
        let [nx, ny] = self.size;
        let [i, j, k] = self.coords(cell);
        let k_of = |dk: i8| match dk {
            -1 => (k + self.headings - 1) % self.headings,
            1 => (k + 1) % self.headings,
            _ => k,
        };
        for (index, step) in self.moves.iter().enumerate() {
            let [di, dj, dk] = step.delta.map(|d| d * direction);
            let (Some(ni), Some(nj)) = (
                i.checked_add_signed(i32::from(di)).filter(|&v| v < nx),
                j.checked_add_signed(i32::from(dj)).filter(|&v| v < ny),
            ) else {
                continue;
            };
            visit(Se2Cell((k_of(dk) * ny + nj) * nx + ni), index as u8);
        }
    }

    /// The moves, in the order in which [`successors`](Lattice::successors) lists them; a
    /// successor's edge value is its index here.
    pub fn moves(&self) -> &[Se2Move] {
        &self.moves
    }

    /// The move that takes `from` to `to` (its index in [`moves`](Self::moves)), if `to` is one
    /// of `from`'s successors.
    pub fn move_between(&self, from: Se2Cell, to: Se2Cell) -> Option<u8> {
        let mut successors = Vec::with_capacity(self.moves.len());
        self.successors(&from, &mut successors);
        successors
            .into_iter()
            .find_map(|(next, edge)| (next == to).then_some(edge))
    }

    /// The heading of heading index `k`, wrapped to (−π, π].
    pub fn heading(&self, k: u32) -> f64 {
        wrap_angle(f64::from(k) * TAU / f64::from(self.headings))
    }

    /// The cell with coordinates `(i, j, k)`, if they are in range.
    pub fn cell(&self, [i, j, k]: [u32; 3]) -> Option<Se2Cell> {
        (i < self.size[0] && j < self.size[1] && k < self.headings)
            .then(|| Se2Cell((k * self.size[1] + j) * self.size[0] + i))
    }

    /// The coordinates `(i, j, k)` of a cell (of this lattice).
    pub fn coords(&self, cell: Se2Cell) -> [u32; 3] {
        let [nx, ny] = self.size;
        [cell.0 % nx, (cell.0 / nx) % ny, cell.0 / (nx * ny)]
    }

    /// The pose of a cell.
    pub fn pose(&self, cell: Se2Cell) -> Pose {
        let [i, j, k] = self.coords(cell);
        Pose::new(
            self.origin[0] + f64::from(i) * self.resolution,
            self.origin[1] + f64::from(j) * self.resolution,
            self.heading(k),
        )
    }

    /// The cell nearest `pose` (position rounded to the grid, heading to the nearest of the `K`).
    ///
    /// # Errors
    ///
    /// [`Se2Error::NonFinite`], or [`Se2Error::OutsideLattice`] when the position is more than
    /// half a step beyond the bounds.
    pub fn nearest(&self, pose: &Pose) -> Result<Se2Cell, Se2Error> {
        if !pose.is_finite() {
            return Err(Se2Error::NonFinite { pose: *pose });
        }
        let index = |value: f64, axis: usize| {
            let steps = ((value - self.origin[axis]) / self.resolution).round();
            (steps >= 0.0 && steps < f64::from(self.size[axis])).then_some(steps as u32)
        };
        let (Some(column), Some(row)) = (index(pose.x, 0), index(pose.y, 1)) else {
            let (x, y) = self.bounds();
            return Err(Se2Error::OutsideLattice { pose: *pose, x, y });
        };
        let turns = pose.phi.rem_euclid(TAU) / TAU * f64::from(self.headings);
        let heading = (turns.round() as u32) % self.headings;
        Ok(Se2Cell(
            (heading * self.size[1] + row) * self.size[0] + column,
        ))
    }

    /// The cell nearest `pose` with its position clamped to the bounds first: a cell for any
    /// finite pose, as for labelling configurations that are not on the lattice; `None` for a
    /// pose that is not finite.
    pub fn nearest_clamped(&self, pose: &Pose) -> Option<Se2Cell> {
        let (x, y) = self.bounds();
        let clamped = Pose::new(pose.x.clamp(x[0], x[1]), pose.y.clamp(y[0], y[1]), pose.phi);
        self.nearest(&clamped).ok()
    }

    /// The cell at `pose`, which must be a lattice point (to a relative 1e-9 of the resolution,
    /// and 1e-9 rad).
    ///
    /// # Errors
    ///
    /// As [`nearest`](Self::nearest), and [`Se2Error::OffLattice`] naming the nearest lattice
    /// point when `pose` is not one.
    pub fn cell_at(&self, pose: &Pose) -> Result<Se2Cell, Se2Error> {
        let cell = self.nearest(pose)?;
        let nearest = self.pose(cell);
        let [dx, dy, dphi] = nearest.difference(pose);
        if dx.hypot(dy) > 1e-9 * self.resolution || dphi.abs() > 1e-9 {
            return Err(Se2Error::OffLattice {
                pose: *pose,
                nearest,
            });
        }
        Ok(cell)
    }
}

/// The moves of the 3 × 3 × 3 block, the null move left out.
fn moves(resolution: f64, headings: u32) -> Vec<Se2Move> {
    let turns: &[i8] = match headings {
        1 => &[0],
        2 => &[0, 1],
        _ => &[-1, 0, 1],
    };
    let turn = TAU / f64::from(headings);
    let mut moves = Vec::with_capacity(26);
    for &dk in turns {
        for dj in -1..=1_i8 {
            for di in -1..=1_i8 {
                if (di, dj, dk) != (0, 0, 0) {
                    moves.push(Se2Move {
                        delta: [di, dj, dk],
                        increment: [
                            f64::from(di) * resolution,
                            f64::from(dj) * resolution,
                            f64::from(dk) * turn,
                        ],
                    });
                }
            }
        }
    }
    moves
}

impl Lattice for Se2Lattice {
    type State = Se2Cell;
    /// The index of the move in [`Se2Lattice::moves`].
    type Edge = u8;

    fn successors(&self, cell: &Se2Cell, out: &mut Vec<(Se2Cell, u8)>) {
        self.for_each_successor(*cell, |next, edge| out.push((next, edge)));
    }

    fn contains(&self, cell: &Se2Cell) -> bool {
        (cell.0 as usize) < self.len()
    }

    fn index_count(&self) -> Option<usize> {
        Some(self.len())
    }

    fn index_of(&self, cell: &Se2Cell) -> Option<usize> {
        self.contains(cell).then_some(cell.0 as usize)
    }

    fn state_at(&self, index: usize) -> Option<Se2Cell> {
        (index < self.len()).then_some(Se2Cell(index as u32))
    }
}

impl Predecessors for Se2Lattice {
    fn predecessors(&self, cell: &Se2Cell, out: &mut Vec<(Se2Cell, u8)>) {
        self.for_each_neighbour(*cell, -1, |before, edge| out.push((before, edge)));
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    #[test]
    #[expect(clippy::float_cmp, reason = "values that wrapping must leave exact")]
    fn wrap_angle_lands_in_half_open_interval() {
        assert!(wrap_angle(PI) == PI && wrap_angle(-PI) == PI);
        assert!(wrap_angle(0.25) == 0.25);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-3.5 * PI) - 0.5 * PI).abs() < 1e-12);
        for k in -50..50 {
            let a = f64::from(k) * 0.37;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            let turns = (a - w) / TAU;
            assert!((turns - turns.round()).abs() < 1e-9, "{a} -> {w}");
        }
    }

    #[test]
    fn successors_are_the_26_neighbours_with_wrapped_headings() {
        let lattice = Se2Lattice::new(0.1, 4, [0.0, 0.0], [5, 5]).unwrap();
        let cell = lattice.cell([2, 2, 0]).unwrap();
        let mut out = Vec::new();
        lattice.successors(&cell, &mut out);
        assert_eq!(out.len(), 26);
        let mut seen: Vec<[u32; 3]> = out.iter().map(|(c, _)| lattice.coords(*c)).collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 26);
        assert!(seen.contains(&[2, 2, 3]) && seen.contains(&[2, 2, 1]));
        assert!(!seen.contains(&[2, 2, 0]));
        for (next, mv) in &out {
            let step = lattice.moves()[*mv as usize];
            let [dx, dy, dphi] = lattice.pose(cell).difference(&lattice.pose(*next));
            assert!((dx - step.increment[0]).abs() < 1e-12);
            assert!((dy - step.increment[1]).abs() < 1e-12);
            assert!((dphi - step.increment[2]).abs() < 1e-12);
        }
        let corner = lattice.cell([0, 0, 0]).unwrap();
        out.clear();
        lattice.successors(&corner, &mut out);
        assert_eq!(out.len(), 3 * 4 - 1);
    }

    #[test]
    fn few_headings_have_no_duplicate_successors() {
        for (headings, expected) in [(1, 8), (2, 17), (3, 26)] {
            let lattice = Se2Lattice::new(1.0, headings, [0.0, 0.0], [3, 3]).unwrap();
            let mut out = Vec::new();
            lattice.successors(&lattice.cell([1, 1, 0]).unwrap(), &mut out);
            assert_eq!(out.len(), expected, "K = {headings}");
        }
    }

    #[test]
    fn poses_and_cells_round_trip() {
        let lattice = Se2Lattice::covering(0.2, 4, [0.1, 0.0], [-1.0, 1.0], [-0.5, 0.5]).unwrap();
        assert_eq!(lattice.size(), [10, 5, 4]);
        for index in 0..lattice.len() {
            let cell = Se2Cell(index as u32);
            assert_eq!(lattice.cell_at(&lattice.pose(cell)), Ok(cell));
            assert_eq!(lattice.cell(lattice.coords(cell)), Some(cell));
        }
        assert!(matches!(
            lattice.cell_at(&Pose::new(0.15, 0.0, 0.0)),
            Err(Se2Error::OffLattice { .. })
        ));
        assert!(matches!(
            lattice.nearest(&Pose::new(5.0, 0.0, 0.0)),
            Err(Se2Error::OutsideLattice { .. })
        ));
        assert!(matches!(
            lattice.nearest(&Pose::new(f64::NAN, 0.0, 0.0)),
            Err(Se2Error::NonFinite { .. })
        ));
        assert_eq!(
            lattice.coords(lattice.nearest(&Pose::new(0.1, 0.0, -PI / 2.0)).unwrap())[2],
            3
        );
    }

    #[test]
    fn construction_errors() {
        assert!(matches!(
            Se2Lattice::new(0.0, 4, [0.0, 0.0], [1, 1]),
            Err(Se2Error::InvalidResolution { .. })
        ));
        assert_eq!(
            Se2Lattice::new(1.0, 0, [0.0, 0.0], [1, 1]),
            Err(Se2Error::NoHeadings)
        );
        assert!(matches!(
            Se2Lattice::new(1.0, 4, [0.0, 0.0], [0, 1]),
            Err(Se2Error::EmptyBounds { .. })
        ));
        assert!(matches!(
            Se2Lattice::covering(1.0, 4, [0.0, 0.0], [0.2, 0.8], [0.0, 1.0]),
            Err(Se2Error::EmptyBounds { .. })
        ));
        assert!(matches!(
            Se2Lattice::new(1.0, 1 << 20, [0.0, 0.0], [1 << 10, 1 << 10]),
            Err(Se2Error::TooLarge { .. })
        ));
    }
}
