//! The SE(2) lattice with several configurations a cell: states `(cell, class)`, each class the
//! canonical inverse kinematics of its cells from one reference posture.

use std::cell::Cell;

use super::{ArmMetric, ArmNodes, ArmStats, IkPolicy, Node};
use crate::kinematics::{Joints, KinematicsError, wrap_angle};
use crate::lattice::{Se2Cell, Se2Lattice};
use crate::search::{Heuristic, Lattice, Metric, MetricStats};

/// Most classes a lattice takes.
pub const MOST_CLASSES: usize = 16;

/// Configurations whose joints all agree to this (radians, wrapped) are one.
const SAME_CONFIGURATION: f64 = 1e-9;

/// Why a [`ClassNodes`] lattice cannot be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClassError {
    /// A number of classes outside `1..=16`.
    #[error("classes = {classes}: 1 to {MOST_CLASSES} are allowed")]
    Count {
        /// The number asked for.
        classes: usize,
    },
    /// The first class's table is seeded: classes are canonical tables.
    #[error("configuration classes need a table with canonical IK, not seeded")]
    Seeded,
    /// A class's table cannot be built.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}

/// A state of a [`ClassNodes`] lattice: a cell, and the class its configuration comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ClassCell {
    /// The lattice cell.
    pub cell: Se2Cell,
    /// The class: which reference posture its configuration was solved from.
    pub class: u8,
}

/// Node tables of one lattice, one per class, and the lattice of `(cell, class)` states over
/// them.
///
/// A canonical table fixes one configuration per cell, so a search on it never leaves the IK
/// branch (elbow up or down, the mirror image of the arm's shape) that its reference posture
/// picks, however much shorter the motion on another branch would be. Here each class is such a
/// table, from its own reference: the start configuration, then the same shape with the signs of
/// its bends flipped (all of them, the mirror image, first). A state is a cell and a class; an
/// edge joins any class at a cell to any class at a neighbouring cell, priced and tested as
/// [`ArmMetric`] prices an edge between two nodes: so an edge that changes class is an edge
/// whose end configurations are continuous with each other (it passes the branch-jump test), and
/// a path may change branch wherever the two branches' configurations come close.
///
/// Every state's configuration is a function of its cell and class, whatever the route to it,
/// so costs are **route-independent** and Dijkstra, A\* and LRA\* agree. A class whose
/// configuration at a cell equals a lower class's there (to 1e-9 rad in every joint) is the same
/// state twice and is not usable at that cell, so the lattice holds each configuration once.
/// The goal is the goal cell in any class. Measured in `docs/results/joint-space.md`.
#[derive(Debug)]
pub struct ClassNodes<'a, const N: usize> {
    /// The first class's table, given; it counts the edges evaluated (and records them, if it
    /// records).
    first: &'a ArmNodes<N>,
    /// The other classes' tables.
    others: Vec<ArmNodes<N>>,
    /// Per state (`cell × classes + class`): 0 not checked yet, 1 usable, 2 not (unusable, or a
    /// lower class's configuration again).
    usable: Vec<Cell<u8>>,
}

impl<'a, const N: usize> ClassNodes<'a, N> {
    /// `classes` classes on `first`'s lattice: `first` itself, a canonical table whose
    /// reference posture starts the [`references`](Self::references), then canonical tables
    /// from the other references that differ, with `first`'s arm, Σ, IK settings and obstacles.
    ///
    /// # Errors
    ///
    /// [`ClassError::Count`] for `classes` outside `1..=16`, [`ClassError::Seeded`] for a seeded
    /// `first`, [`ClassError::Kinematics`] as [`ArmNodes::new`] gives it.
    pub fn new(first: &'a ArmNodes<N>, classes: usize) -> Result<Self, ClassError> {
        if !(1..=MOST_CLASSES).contains(&classes) {
            return Err(ClassError::Count { classes });
        }
        if first.is_seeded() {
            return Err(ClassError::Seeded);
        }
        let others = Self::references(first.policy().joints(), classes)
            .into_iter()
            .skip(1)
            .map(|reference| {
                let table = ArmNodes::new(
                    *first.arm(),
                    *first.sigma(),
                    first.lattice().clone(),
                    IkPolicy::Canonical { reference },
                    *first.settings(),
                )?;
                Ok(match first.workspace() {
                    Some(workspace) => table.with_workspace(workspace.clone()),
                    None => table,
                })
            })
            .collect::<Result<Vec<_>, KinematicsError>>()?;
        let states = first.lattice().len() * (1 + others.len());
        Ok(Self {
            first,
            others,
            usable: (0..states).map(|_| Cell::new(0)).collect(),
        })
    }

    /// Up to `classes` distinct reference postures from `start`: `start` itself, then `start`
    /// with the signs of its bends (joints 2 to N) flipped, all of them first (the mirror image
    /// of the arm's shape), then by fewer flips. A bend of 0 flips to itself, so fewer postures
    /// than asked can come back.
    pub fn references(start: &Joints<N>, classes: usize) -> Vec<Joints<N>> {
        let bends = N.saturating_sub(1);
        let all = (1_usize << bends) - 1;
        let mut patterns: Vec<usize> = (0..=all).collect();
        // None flipped, all flipped, then by the number of flips, fewest first.
        patterns.sort_by_key(|&p| match p {
            0 => (0, 0),
            p if p == all => (1, 0),
            p => (2, p.count_ones()),
        });
        let mut references: Vec<Joints<N>> = Vec::new();
        for pattern in patterns {
            if references.len() == classes {
                break;
            }
            let mut q = *start;
            for bend in 0..bends {
                if pattern & (1 << bend) != 0 {
                    q[bend + 1] = -q[bend + 1];
                }
            }
            if !references.iter().any(|r| same(r, &q)) {
                references.push(q);
            }
        }
        references
    }

    /// The number of classes.
    pub fn classes(&self) -> usize {
        1 + self.others.len()
    }

    /// The table of class `class`.
    pub fn table(&self, class: usize) -> Option<&ArmNodes<N>> {
        match class {
            0 => Some(self.first),
            _ => self.others.get(class - 1),
        }
    }

    /// The tables, class by class.
    fn tables(&self) -> impl Iterator<Item = &ArmNodes<N>> {
        std::iter::once(self.first).chain(&self.others)
    }

    /// The lattice of cells.
    pub fn lattice(&self) -> &Se2Lattice {
        self.first.lattice()
    }

    /// The node of `state`: its class's canonical node, `None` when that is unusable or a lower
    /// class's configuration again.
    pub fn node(&self, state: ClassCell) -> Option<&Node<N>> {
        let index = self.index(state)?;
        let class = usize::from(state.class);
        let node = self.table(class)?.canonical(state.cell).as_ref().ok();
        match self.usable[index].get() {
            1 => node,
            2 => None,
            _ => {
                let distinct = node.filter(|node| {
                    self.tables()
                        .take(class)
                        .filter_map(|lower| lower.canonical(state.cell).as_ref().ok())
                        .all(|lower| !same(&lower.q, &node.q))
                });
                self.usable[index].set(if distinct.is_some() { 1 } else { 2 });
                distinct
            }
        }
    }

    fn index(&self, state: ClassCell) -> Option<usize> {
        let classes = self.classes();
        let cell = state.cell.0 as usize;
        (cell < self.lattice().len() && usize::from(state.class) < classes)
            .then(|| cell * classes + usize::from(state.class))
    }

    /// The work of all the tables so far.
    pub fn stats(&self) -> ArmStats {
        self.tables()
            .map(ArmNodes::stats)
            .fold(ArmStats::default(), |total, table| total.plus(&table))
    }
}

/// Whether two configurations are one.
fn same<const N: usize>(a: &Joints<N>, b: &Joints<N>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| wrap_angle(x - y).abs() <= SAME_CONFIGURATION)
}

impl<const N: usize> Lattice for ClassNodes<'_, N> {
    type State = ClassCell;
    type Edge = u8;

    fn successors(&self, state: &ClassCell, out: &mut Vec<(ClassCell, u8)>) {
        let classes = self.classes() as u8;
        self.lattice().for_each_successor(state.cell, |cell, edge| {
            for class in 0..classes {
                out.push((ClassCell { cell, class }, edge));
            }
        });
    }

    fn index_count(&self) -> Option<usize> {
        Some(self.usable.len())
    }

    fn index_of(&self, state: &ClassCell) -> Option<usize> {
        self.index(*state)
    }

    fn state_at(&self, index: usize) -> Option<ClassCell> {
        let classes = self.classes();
        (index < self.usable.len()).then(|| ClassCell {
            cell: Se2Cell((index / classes) as u32),
            class: (index % classes) as u8,
        })
    }
}

/// The [`Metric`] of a [`ClassNodes`] lattice: an edge between two states is priced and tested as
/// [`ArmMetric`] prices and tests an edge between their nodes (cost rule, branch jumps,
/// collisions), and is not traversable when either state is not usable. Its estimate is
/// [`ArmMetric`]'s between the same nodes.
#[derive(Clone, Copy, Debug)]
pub struct ClassMetric<'n, const N: usize> {
    nodes: &'n ClassNodes<'n, N>,
    /// The first class's metric, which prices nodes of any class (all share the lattice, the
    /// arm, Σ and the obstacles).
    metric: ArmMetric<'n, N>,
}

impl<'n, const N: usize> ClassMetric<'n, N> {
    /// The metric `cost` over `nodes`.
    ///
    /// # Errors
    ///
    /// As [`ArmMetric::new`].
    pub fn new(
        nodes: &'n ClassNodes<'n, N>,
        cost: super::EdgeCost,
    ) -> Result<Self, super::MetricError> {
        Ok(Self {
            nodes,
            metric: ArmMetric::new(nodes.first, cost)?,
        })
    }

    /// The metric that prices the edges between nodes.
    pub fn arm_metric(&self) -> &ArmMetric<'n, N> {
        &self.metric
    }
}

impl<const N: usize> Metric<ClassCell, u8> for ClassMetric<'_, N> {
    fn cost(&mut self, from: &ClassCell, to: &ClassCell, edge: u8) -> Option<f64> {
        let cost = match (self.nodes.node(*from), self.nodes.node(*to)) {
            (Some(a), Some(b)) => self.metric.cost_between(from.cell, edge, a, b),
            _ => None,
        };
        self.nodes.first.count_edge(from.cell, to.cell, cost);
        cost
    }

    fn estimate(&self, from: &ClassCell, to: &ClassCell, edge: u8) -> f64 {
        if !self.metric.estimates_free_space() {
            return self.metric.certified_estimate(from.cell, edge);
        }
        self.metric.estimate_between(
            from.cell,
            edge,
            self.nodes.node(*from),
            self.nodes.node(*to),
        )
    }

    fn stats(&self) -> MetricStats {
        self.nodes.stats().metric
    }
}

/// A heuristic on cells as a heuristic on `(cell, class)` states: the class does not change a
/// bound that holds for every configuration, such as [`CertifiedBound`](super::CertifiedBound).
#[derive(Clone, Copy, Debug)]
pub struct AnyClass<H>(pub H);

impl<H: Heuristic<Se2Cell>> Heuristic<ClassCell> for AnyClass<H> {
    fn estimate(&mut self, state: &ClassCell) -> f64 {
        self.0.estimate(&state.cell)
    }

    fn admissibility(&self) -> crate::search::Admissibility {
        self.0.admissibility()
    }
}
