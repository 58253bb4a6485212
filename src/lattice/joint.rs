//! The joint lattice: a grid on the torus of an arm's joint angles, clipped by its joint limits.

use std::f64::consts::{PI, TAU};

use crate::kinematics::{JointLimits, Joints, wrap_angle};
use crate::search::{Lattice, Predecessors};

/// A cell of a [`JointLattice`]: its dense index, joint 1's step fastest.
///
/// Convert with [`JointLattice::cell`], [`JointLattice::coords`] and [`JointLattice::joints`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct JointCell(pub u32);

/// One of the lattice's moves: an index into [`JointLattice::offsets`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct JointStep(pub u16);

/// Why a joint lattice could not be built.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum JointLatticeError {
    /// Fewer than four steps a turn: a step back and a step forward would meet.
    #[error("{steps} steps a turn is too few: give at least 4")]
    TooFewSteps {
        /// The value given.
        steps: u32,
    },
    /// An anchor angle that is NaN or infinite.
    #[error("joint {} of the anchor is {value}: give finite angles", joint + 1)]
    NonFiniteAnchor {
        /// The joint, from 0.
        joint: usize,
        /// The value given.
        value: f64,
    },
    /// The anchor lies outside the joint limits, so no cell would hold it.
    #[error(
        "joint {} of the anchor, {:.4}°, lies outside its limits [{:.4}°, {:.4}°]",
        joint + 1, angle.to_degrees(), lower.to_degrees(), upper.to_degrees()
    )]
    AnchorOutsideLimits {
        /// The joint, from 0.
        joint: usize,
        /// The anchor's wrapped angle, radians.
        angle: f64,
        /// Its lower limit.
        lower: f64,
        /// Its upper limit.
        upper: f64,
    },
    /// More cells than a `u32` index can address.
    #[error(
        "a joint lattice of {cells} cells is too large: at most 2^32 - 2; use fewer steps a turn"
    )]
    TooLarge {
        /// The number of cells asked for.
        cells: u128,
    },
    /// More joints than the lattice's moves can number.
    #[error(
        "a joint lattice of {joints} joints has 3^{joints} - 1 moves, too many: at most 10 joints"
    )]
    TooManyJoints {
        /// The number of joints.
        joints: usize,
    },
}

/// A grid of step `h = 2π/K` over the joint angles of an `N`-joint arm, anchored at a
/// configuration (the query's start, so that it is a cell exactly), and as successors of a cell
/// the other `3ᴺ − 1` cells of the `3 × … × 3` block around it.
///
/// A joint without limits (or with limits spanning a whole turn) takes all `K` angles
/// `anchor + k·h` and wraps around. A limited joint takes the angles `anchor + k·h` within its
/// limits and does not wrap: its cells at a limit have no successors beyond it, so a path never
/// turns through the forbidden range. Every straight step between neighbours stays within the
/// limits, since the limits are an interval of wrapped angles.
///
/// # Example
///
/// ```
/// use covplan::kinematics::Joints;
/// use covplan::lattice::JointLattice;
/// use covplan::search::Lattice;
///
/// let lattice = JointLattice::new(16, Joints::from([0.0, 0.5, -0.5]), None)?;
/// assert_eq!(lattice.size(), [16, 16, 16]);
/// let start = lattice.cell_of(&Joints::from([0.0, 0.5, -0.5])).expect("the anchor is a cell");
/// let mut successors = Vec::new();
/// lattice.successors(&start, &mut successors);
/// assert_eq!(successors.len(), 26);
/// # Ok::<(), covplan::lattice::JointLatticeError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct JointLattice<const N: usize> {
    steps: u32,
    step: f64,
    /// The anchor's angles (wrapped) and coordinates: joint `j` at coordinate `c` is at
    /// `anchor_angles[j] + (c − anchor_coords[j])·h`, exact at the anchor.
    anchor_angles: [f64; N],
    anchor_coords: [u32; N],
    anchor: JointCell,
    size: [u32; N],
    wraps: [bool; N],
    strides: [u32; N],
    offsets: Vec<[i8; N]>,
}

/// Most joints a lattice takes: `3¹⁰ − 1` moves still fit a [`JointStep`].
const MOST_JOINTS: usize = 10;

impl<const N: usize> JointLattice<N> {
    /// A lattice of `steps` angles a turn per joint, through `anchor`, clipped by `limits`.
    ///
    /// # Errors
    ///
    /// [`JointLatticeError`] for fewer than 4 steps, an anchor that is not finite or outside the
    /// limits, more than 10 joints, or more cells than a `u32` can index.
    pub fn new(
        steps: u32,
        anchor: Joints<N>,
        limits: Option<&JointLimits<N>>,
    ) -> Result<Self, JointLatticeError> {
        if steps < 4 {
            return Err(JointLatticeError::TooFewSteps { steps });
        }
        if N > MOST_JOINTS {
            return Err(JointLatticeError::TooManyJoints { joints: N });
        }
        let step = TAU / f64::from(steps);
        let mut anchor_angles = [0.0; N];
        let mut anchor_coords = [0; N];
        let mut size = [steps; N];
        let mut wraps = [true; N];
        for joint in 0..N {
            let value = anchor[joint];
            if !value.is_finite() {
                return Err(JointLatticeError::NonFiniteAnchor { joint, value });
            }
            let angle = wrap_angle(value);
            anchor_angles[joint] = angle;
            let Some(limits) = limits else { continue };
            let (lower, upper) = (limits.lower()[joint], limits.upper()[joint]);
            if lower <= -PI && upper >= PI {
                continue;
            }
            if angle < lower || angle > upper {
                return Err(JointLatticeError::AnchorOutsideLimits {
                    joint,
                    angle,
                    lower,
                    upper,
                });
            }
            // The steps below and above the anchor that stay within the limits and within the
            // wrapped angles (−π, π], which a limited joint does not leave.
            let (lowest, highest) = (lower.max(-PI), upper.min(PI));
            let at = |k: f64| angle + k * step;
            let mut below = ((angle - lowest) / step)
                .floor()
                .clamp(0.0, f64::from(steps));
            while below > 0.0 && (at(-below) < lowest || at(-below) <= -PI) {
                below -= 1.0;
            }
            let mut above = ((highest - angle) / step)
                .floor()
                .clamp(0.0, f64::from(steps));
            while above > 0.0 && at(above) > highest {
                above -= 1.0;
            }
            anchor_coords[joint] = below as u32;
            size[joint] = ((below + above) as u32 + 1).min(steps);
            wraps[joint] = false;
        }
        let cells: u128 = size.iter().map(|&n| u128::from(n)).product();
        if cells > u128::from(u32::MAX - 1) {
            return Err(JointLatticeError::TooLarge { cells });
        }
        let mut strides = [1; N];
        for joint in 1..N {
            strides[joint] = strides[joint - 1] * size[joint - 1];
        }
        let anchor = JointCell((0..N).map(|j| anchor_coords[j] * strides[j]).sum());
        Ok(Self {
            steps,
            step,
            anchor_angles,
            anchor_coords,
            anchor,
            size,
            wraps,
            strides,
            offsets: offsets(),
        })
    }

    /// Angles a turn, `K`.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// The cell of the anchor, whose configuration is the anchor's (wrapped).
    pub fn anchor(&self) -> JointCell {
        self.anchor
    }

    /// The step `h = 2π/K`, radians.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The number of angles each joint takes.
    pub fn size(&self) -> [u32; N] {
        self.size
    }

    /// The number of cells.
    pub fn len(&self) -> usize {
        self.size.iter().map(|&n| n as usize).product()
    }

    /// Never: a lattice has at least its anchor.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Whether joint `joint` wraps around (it has no limits short of a whole turn).
    pub fn wraps(&self, joint: usize) -> bool {
        self.wraps[joint]
    }

    /// The moves, `3ᴺ − 1` offsets of −1, 0 or 1 step a joint; a [`JointStep`] indexes them.
    pub fn offsets(&self) -> &[[i8; N]] {
        &self.offsets
    }

    /// The joint motion a step makes: its offset times `h`.
    pub fn increment(&self, step: JointStep) -> Joints<N> {
        let offset = &self.offsets[usize::from(step.0)];
        Joints::from_fn(|joint, _| f64::from(offset[joint]) * self.step)
    }

    /// The cell at `coords`, if every coordinate is within the lattice's size.
    pub fn cell(&self, coords: [u32; N]) -> Option<JointCell> {
        let mut index = 0;
        for (joint, &coord) in coords.iter().enumerate() {
            if coord >= self.size[joint] {
                return None;
            }
            index += coord * self.strides[joint];
        }
        Some(JointCell(index))
    }

    /// The coordinates of `cell`.
    pub fn coords(&self, cell: JointCell) -> [u32; N] {
        let mut rest = cell.0;
        let mut coords = [0; N];
        for (coord, &size) in coords.iter_mut().zip(&self.size) {
            *coord = rest % size;
            rest /= size;
        }
        coords
    }

    /// The configuration of `cell`, each angle wrapped to (−π, π].
    pub fn joints(&self, cell: JointCell) -> Joints<N> {
        let coords = self.coords(cell);
        Joints::from_fn(|joint, _| self.angle(joint, coords[joint]))
    }

    /// Joint `joint`'s angle at coordinate `coord`, wrapped to (−π, π].
    pub fn angle(&self, joint: usize, coord: u32) -> f64 {
        let steps = f64::from(coord) - f64::from(self.anchor_coords[joint]);
        wrap_angle(self.anchor_angles[joint] + steps * self.step)
    }

    /// The motion of joint `joint` from the angle `from` to the angle `to` within the lattice:
    /// the shorter way round for a joint that wraps, within the limits (no wrap) for one that
    /// does not.
    pub fn difference(&self, joint: usize, from: f64, to: f64) -> f64 {
        if self.wraps[joint] {
            wrap_angle(to - from)
        } else {
            wrap_angle(to) - wrap_angle(from)
        }
    }

    /// Where `angle` falls along joint `joint`'s coordinates, in steps from coordinate 0: in
    /// `[0, K)` for a joint that wraps; for a limited joint, negative below its first angle
    /// (the angle is wrapped first, and compared as limits are).
    pub fn position(&self, joint: usize, angle: f64) -> f64 {
        let from = self.anchor_angles[joint];
        let offset = self.difference(joint, from, angle) / self.step;
        if self.wraps[joint] {
            offset.rem_euclid(f64::from(self.steps))
        } else {
            offset + f64::from(self.anchor_coords[joint])
        }
    }

    /// The cell whose configuration is within `1e-9` rad of `q` in every joint (angles wrapped),
    /// if there is one.
    pub fn cell_of(&self, q: &Joints<N>) -> Option<JointCell> {
        let mut coords = [0; N];
        for joint in 0..N {
            let steps = self.position(joint, q[joint]);
            let nearest = steps.round();
            if !((steps - nearest).abs() * self.step <= 1e-9 && nearest >= 0.0) {
                return None;
            }
            // Just below a whole turn rounds up to it, which is coordinate 0.
            coords[joint] = match nearest as u32 {
                whole if whole == self.steps && self.wraps[joint] => 0,
                coord => coord,
            };
        }
        self.cell(coords)
    }

    /// Calls `visit` with each successor of `cell` and the step to it, in the order of
    /// [`offsets`](Self::offsets): what [`Lattice::successors`] lists, for lattices built on
    /// this one.
    pub fn for_each_successor(&self, cell: JointCell, visit: impl FnMut(JointCell, JointStep)) {
        self.for_each_neighbour(cell, 1, visit);
    }

    /// Calls `visit` with each cell that `cell`'s step leads to (`direction` 1), or each cell
    /// whose step leads to `cell` (`direction` −1), with that step.
    fn for_each_neighbour(
        &self,
        cell: JointCell,
        direction: i8,
        mut visit: impl FnMut(JointCell, JointStep),
    ) {
        let coords = self.coords(cell);
        'moves: for (number, offset) in self.offsets.iter().enumerate() {
            let mut index = 0;
            for joint in 0..N {
                let size = self.size[joint];
                let coord = match (offset[joint] * direction, coords[joint]) {
                    (0, c) => c,
                    (1, c) if c + 1 < size => c + 1,
                    (-1, c) if c > 0 => c - 1,
                    (1, _) if self.wraps[joint] => 0,
                    (-1, _) if self.wraps[joint] => size - 1,
                    _ => continue 'moves,
                };
                index += coord * self.strides[joint];
            }
            visit(JointCell(index), JointStep(number as u16));
        }
    }
}

/// The `3ᴺ − 1` offsets of the block around a cell, in the order of their base-3 digits.
fn offsets<const N: usize>() -> Vec<[i8; N]> {
    let count = 3_usize.pow(N as u32);
    (0..count)
        .map(|mut code| {
            let mut offset = [0; N];
            for digit in &mut offset {
                *digit = (code % 3) as i8 - 1;
                code /= 3;
            }
            offset
        })
        .filter(|offset| offset.iter().any(|&d| d != 0))
        .collect()
}

impl<const N: usize> Lattice for JointLattice<N> {
    type State = JointCell;
    type Edge = JointStep;

    fn successors(&self, state: &JointCell, out: &mut Vec<(JointCell, JointStep)>) {
        self.for_each_successor(*state, |cell, step| out.push((cell, step)));
    }

    fn index_count(&self) -> Option<usize> {
        Some(self.len())
    }

    fn index_of(&self, state: &JointCell) -> Option<usize> {
        ((state.0 as usize) < self.len()).then_some(state.0 as usize)
    }

    fn state_at(&self, index: usize) -> Option<JointCell> {
        (index < self.len()).then_some(JointCell(index as u32))
    }
}

impl<const N: usize> Predecessors for JointLattice<N> {
    fn predecessors(&self, state: &JointCell, out: &mut Vec<(JointCell, JointStep)>) {
        self.for_each_neighbour(*state, -1, |cell, step| out.push((cell, step)));
    }
}
