//! The SE(3) lattice: positions on a cubic grid times a finite set of orientations.

use nalgebra::{Isometry3, Translation3, Vector3};

use super::Orientations;
use crate::kinematics::spatial::Twist;
use crate::search::Lattice;

/// A cell of an [`Se3Lattice`]: its dense index, orientation fastest, then z, y, x.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Se3Cell(pub u32);

/// Why an SE(3) lattice could not be built, or a pose has no cell.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Se3Error {
    /// The step must be finite and positive.
    #[error("lattice step {step} is invalid: it must be finite and positive (metres)")]
    InvalidStep {
        /// The value given.
        step: f64,
    },
    /// Bounds that are not finite, or with a maximum below the minimum.
    #[error(
        "lattice bounds {min:?} to {max:?} hold no lattice point: give finite bounds with min ≤ max"
    )]
    EmptyBounds {
        /// The lower corner.
        min: [f64; 3],
        /// The upper corner.
        max: [f64; 3],
    },
    /// More cells than a `u32` index can address.
    #[error("a lattice of {cells} cells is too large: at most 2^32 - 2; coarsen the step")]
    TooLarge {
        /// The number of cells asked for.
        cells: u128,
    },
    /// A pose outside the lattice's bounds, or not finite.
    #[error("position {position:?} lies outside the lattice, which spans {min:?} to {max:?}")]
    OutsideLattice {
        /// The pose's position.
        position: [f64; 3],
        /// The lattice's lower corner.
        min: [f64; 3],
        /// The lattice's upper corner.
        max: [f64; 3],
    },
    /// A pose that is not a lattice pose: farther than 1e-9 of a step from the nearest grid
    /// point, or 1e-9 rad from the nearest orientation.
    #[error(
        "pose is not on the lattice: {distance:.3e} m from the nearest lattice position and \
         {angle:.3e} rad from the nearest orientation; use `nearest` to snap it"
    )]
    OffLattice {
        /// Distance to the nearest lattice position.
        distance: f64,
        /// Angle to the nearest orientation.
        angle: f64,
    },
}

/// The 27 translations `(dx, dy, dz) ∈ {−1, 0, 1}³` in the order of their code `9(dx+1) +
/// 3(dy+1) + (dz+1)`; code 13 is no translation.
const TRANSLATIONS: usize = 27;
const STAY: usize = 13;

fn translation_of(code: usize) -> [i32; 3] {
    let code = code as u8;
    [code / 9, (code / 3) % 3, code % 3].map(|digit| i32::from(digit) - 1)
}

/// Positions on a cubic grid of step `h` times an [`Orientations`] set.
///
/// A cell's successors are the 26 translations to the neighbouring grid points, each either
/// keeping the orientation or changing it to one of its neighbours, and the orientation
/// changes in place: `27 · (1 + n_k) − 1` successors for an orientation with `n_k` neighbours
/// (80 for a yaw-only set, where `n_k = 2`), fewer at the bounds. An edge is numbered
/// `t · (m + 1) + s` with `t` the translation's code, `s` 0 for the same orientation or
/// `1 + ` the neighbour's slot, and `m` the set's [`most_neighbours`](Orientations::most_neighbours).
///
/// # Example
///
/// ```
/// use covplan::lattice::{Orientations, Se3Lattice};
/// use covplan::search::Lattice;
///
/// let lattice = Se3Lattice::new([-0.5; 3], [0.5; 3], 0.1, Orientations::yaw_only(8)?)?;
/// assert_eq!(lattice.size(), [11, 11, 11, 8]);
/// let centre = lattice.cell([5, 5, 5, 0]).ok_or("no cell")?;
/// let mut successors = Vec::new();
/// lattice.successors(&centre, &mut successors);
/// assert_eq!(successors.len(), 80);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Se3Lattice {
    min: Vector3<f64>,
    step: f64,
    size: [u32; 3],
    orientations: Orientations,
    /// `m + 1`, the edge numbers' stride per translation.
    stride: u32,
    /// The number of cells, `nx·ny·nz·K` (asked on every node lookup).
    cells: usize,
}

impl Se3Lattice {
    /// The lattice with grid points `min + h·(i, j, k)` up to `max` (inclusive, to rounding).
    ///
    /// # Errors
    ///
    /// [`Se3Error::InvalidStep`], [`Se3Error::EmptyBounds`] or [`Se3Error::TooLarge`].
    pub fn new(
        min: [f64; 3],
        max: [f64; 3],
        step: f64,
        orientations: Orientations,
    ) -> Result<Self, Se3Error> {
        if !(step.is_finite() && step > 0.0) {
            return Err(Se3Error::InvalidStep { step });
        }
        let mut size = [0u32; 3];
        let mut cells = orientations.len() as u128;
        for axis in 0..3 {
            let span = max[axis] - min[axis];
            if !(min[axis].is_finite() && max[axis].is_finite() && span >= 0.0) {
                return Err(Se3Error::EmptyBounds { min, max });
            }
            let points = (span / step + 1e-9).floor() + 1.0;
            if points > f64::from(u32::MAX) {
                return Err(Se3Error::TooLarge {
                    cells: (points * orientations.len() as f64) as u128,
                });
            }
            size[axis] = points as u32;
            cells *= u128::from(size[axis]);
        }
        if cells > u128::from(u32::MAX - 1) {
            return Err(Se3Error::TooLarge { cells });
        }
        let stride = orientations.most_neighbours() as u32 + 1;
        Ok(Self {
            min: Vector3::from(min),
            step,
            size,
            orientations,
            stride,
            cells: cells as usize,
        })
    }

    /// The lattice on the cube of half-width `reach` about `centre`, with a grid point at the
    /// centre.
    ///
    /// # Errors
    ///
    /// As [`new`](Self::new).
    pub fn around(
        centre: [f64; 3],
        reach: f64,
        step: f64,
        orientations: Orientations,
    ) -> Result<Self, Se3Error> {
        if !(step.is_finite() && step > 0.0) {
            return Err(Se3Error::InvalidStep { step });
        }
        let half = (reach / step).ceil() * step;
        Self::new(
            centre.map(|c| c - half),
            centre.map(|c| c + half),
            step,
            orientations,
        )
    }

    /// The grid step `h`, metres.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// `[nx, ny, nz, K]`.
    pub fn size(&self) -> [u32; 4] {
        [
            self.size[0],
            self.size[1],
            self.size[2],
            self.orientations.len() as u32,
        ]
    }

    /// The number of cells.
    pub fn len(&self) -> usize {
        self.cells
    }

    /// Whether the lattice has no cells (never, once built).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The orientation set.
    pub fn orientations(&self) -> &Orientations {
        &self.orientations
    }

    /// The cell of grid point `(i, j, k)` with orientation `o`, if in range.
    pub fn cell(&self, [i, j, k, o]: [u32; 4]) -> Option<Se3Cell> {
        let [nx, ny, nz, no] = self.size();
        (i < nx && j < ny && k < nz && o < no).then(|| Se3Cell(((i * ny + j) * nz + k) * no + o))
    }

    /// `[i, j, k, o]` of a cell.
    pub fn coords(&self, cell: Se3Cell) -> [u32; 4] {
        let [_, ny, nz, no] = self.size();
        let o = cell.0 % no;
        let rest = cell.0 / no;
        [rest / (ny * nz), (rest / nz) % ny, rest % nz, o]
    }

    /// The pose of a cell.
    pub fn pose(&self, cell: Se3Cell) -> Isometry3<f64> {
        let [i, j, k, o] = self.coords(cell);
        let position =
            self.min + Vector3::new(f64::from(i), f64::from(j), f64::from(k)) * self.step;
        Isometry3::from_parts(
            Translation3::from(position),
            self.orientations.rotations()[o as usize],
        )
    }

    /// The lower and upper corners of the lattice's positions.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let max =
            std::array::from_fn(|axis| self.min[axis] + f64::from(self.size[axis] - 1) * self.step);
        ([self.min.x, self.min.y, self.min.z], max)
    }

    /// The cell nearest a pose: the nearest grid point and the nearest orientation.
    ///
    /// # Errors
    ///
    /// [`Se3Error::OutsideLattice`] for a position beyond the bounds by more than half a step,
    /// or a pose that is not finite.
    pub fn nearest(&self, pose: &Isometry3<f64>) -> Result<Se3Cell, Se3Error> {
        let position = pose.translation.vector;
        let (min, max) = self.bounds();
        let outside = Se3Error::OutsideLattice {
            position: [position.x, position.y, position.z],
            min,
            max,
        };
        if !pose.rotation.coords.iter().all(|x| x.is_finite()) {
            return Err(outside);
        }
        let mut index = [0u32; 3];
        for axis in 0..3 {
            let t = ((position[axis] - self.min[axis]) / self.step).round();
            if !(t >= 0.0 && t < f64::from(self.size[axis])) {
                return Err(outside);
            }
            index[axis] = t as u32;
        }
        let (o, _) = self.orientations.nearest(&pose.rotation);
        self.cell([index[0], index[1], index[2], o]).ok_or(outside)
    }

    /// The cell whose pose `pose` is, to 1e-9 of a step and 1e-9 rad.
    ///
    /// # Errors
    ///
    /// As [`nearest`](Self::nearest), and [`Se3Error::OffLattice`] for a pose between cells.
    pub fn cell_at(&self, pose: &Isometry3<f64>) -> Result<Se3Cell, Se3Error> {
        let cell = self.nearest(pose)?;
        let on = self.pose(cell);
        let distance = (on.translation.vector - pose.translation.vector).norm();
        let angle = on.rotation.angle_to(&pose.rotation);
        if !(distance <= 1e-9 * self.step && angle <= 1e-9) {
            return Err(Se3Error::OffLattice { distance, angle });
        }
        Ok(cell)
    }

    /// The successors of a cell with their edge numbers, in a fixed order: translations by code,
    /// then same orientation before neighbours.
    pub fn for_each_successor(&self, cell: Se3Cell, mut visit: impl FnMut(Se3Cell, u32)) {
        let [x, y, z, orientation] = self.coords(cell);
        let neighbours = self.orientations.neighbours(orientation);
        for code in 0..TRANSLATIONS {
            let delta = translation_of(code);
            let mut position = [0; 3];
            let inside = (0..3).all(
                |axis| match [x, y, z][axis].checked_add_signed(delta[axis]) {
                    Some(value) if value < self.size[axis] => {
                        position[axis] = value;
                        true
                    }
                    _ => false,
                },
            );
            if !inside {
                continue;
            }
            let [px, py, pz] = position;
            let base = code as u32 * self.stride;
            if code != STAY
                && let Some(next) = self.cell([px, py, pz, orientation])
            {
                visit(next, base);
            }
            for (slot, &to) in neighbours.iter().enumerate() {
                if let Some(next) = self.cell([px, py, pz, to]) {
                    visit(next, base + 1 + slot as u32);
                }
            }
        }
    }

    /// The edge number of the move `from → to`, if `to` is a successor of `from`.
    pub fn edge_between(&self, from: Se3Cell, to: Se3Cell) -> Option<u32> {
        let mut found = None;
        self.for_each_successor(from, |next, edge| {
            if next == to && found.is_none() {
                found = Some(edge);
            }
        });
        found
    }

    /// The task increment of an edge out of `from`: the translation and the world-frame
    /// rotation vector `log(R_to R_fromᵀ)`, as [`twist_between`](crate::kinematics::spatial::twist_between)
    /// gives it for the two cells' poses, from tables (no trigonometry). `None` unless `edge` is
    /// an edge number for the orientation of `from`: its translation code and orientation slot
    /// exist, and it is not the move that stays put (the target may lie outside the grid).
    pub fn increment(&self, from: Se3Cell, edge: u32) -> Option<Twist> {
        // One division for the code and one for the orientation: this is on every edge's path.
        let code = edge / self.stride;
        let slot = (edge - code * self.stride) as usize;
        let code = code as usize;
        if code >= TRANSLATIONS {
            return None;
        }
        let turn = match slot {
            0 if code == STAY => return None,
            0 => Vector3::zeros(),
            _ => {
                let orientation = from.0 % self.orientations.len() as u32;
                if slot > self.orientations.neighbours(orientation).len() {
                    return None;
                }
                self.orientations.turn(orientation, slot - 1)
            }
        };
        let [dx, dy, dz] = translation_of(code);
        let h = self.step;
        Some(Twist::new(
            f64::from(dx) * h,
            f64::from(dy) * h,
            f64::from(dz) * h,
            turn.x,
            turn.y,
            turn.z,
        ))
    }

    /// The translation `(dx, dy, dz)` (in steps) of an edge number.
    pub fn translation(&self, edge: u32) -> [i32; 3] {
        translation_of((edge / self.stride) as usize)
    }
}

impl Lattice for Se3Lattice {
    type State = Se3Cell;
    type Edge = u32;

    fn successors(&self, state: &Se3Cell, out: &mut Vec<(Se3Cell, u32)>) {
        if (state.0 as usize) < self.len() {
            self.for_each_successor(*state, |next, edge| out.push((next, edge)));
        }
    }

    fn index_count(&self) -> Option<usize> {
        Some(self.len())
    }

    fn index_of(&self, state: &Se3Cell) -> Option<usize> {
        ((state.0 as usize) < self.len()).then_some(state.0 as usize)
    }

    fn state_at(&self, index: usize) -> Option<Se3Cell> {
        (index < self.len()).then_some(Se3Cell(index as u32))
    }
}
