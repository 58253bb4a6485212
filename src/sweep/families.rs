//! Synthetic problem families with expensive edges: Dellin & Srinivasa's UnitSquare and PartConn
//! (the LazySP benchmarks), on explicit graphs whose edges carry an estimate and a true cost.

use std::cell::{Cell, RefCell};
use std::time::{Duration, Instant};

use rand::{Rng, RngExt};
use rustc_hash::FxHashSet;

use crate::search::{Admissibility, Heuristic, Lattice, Metric};

/// An undirected graph stored as directed edges, each with an estimate and a true cost (`None`
/// for a blocked edge), and optionally a point per vertex.
#[derive(Clone, Debug, Default)]
pub struct RoadmapGraph {
    adjacency: Vec<Vec<(u32, u32)>>,
    estimates: Vec<f64>,
    costs: Vec<Option<f64>>,
    points: Vec<[f64; 2]>,
}

impl RoadmapGraph {
    /// A graph of `vertices` vertices and no edges.
    pub fn new(vertices: usize) -> Self {
        Self {
            adjacency: vec![Vec::new(); vertices],
            ..Self::default()
        }
    }

    /// Adds `u ↔ v`: directed edges `2k` and `2k + 1` for undirected edge `k`.
    ///
    /// # Panics
    ///
    /// If `u` or `v` is not a vertex.
    pub fn connect(&mut self, u: u32, v: u32, estimate: f64, cost: Option<f64>) {
        for (a, b) in [(u, v), (v, u)] {
            self.adjacency[a as usize].push((b, self.estimates.len() as u32));
            self.estimates.push(estimate);
            self.costs.push(cost);
        }
    }

    /// The vertices.
    pub fn len(&self) -> usize {
        self.adjacency.len()
    }

    /// Whether there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.adjacency.is_empty()
    }

    /// The undirected edges.
    pub fn edge_count(&self) -> usize {
        self.estimates.len() / 2
    }

    /// The vertices' points (UnitSquare), empty if the graph has none.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// The graph's metric, counting the distinct undirected edges it evaluates.
    pub fn costs(&self) -> RoadmapCosts<'_> {
        RoadmapCosts {
            graph: self,
            evaluated: RefCell::new(FxHashSet::default()),
            time: Cell::new(Duration::ZERO),
        }
    }
}

impl Lattice for RoadmapGraph {
    type State = u32;
    type Edge = u32;

    fn successors(&self, state: &u32, out: &mut Vec<(u32, u32)>) {
        if let Some(edges) = self.adjacency.get(*state as usize) {
            out.extend_from_slice(edges);
        }
    }

    fn index_count(&self) -> Option<usize> {
        Some(self.adjacency.len())
    }

    fn index_of(&self, state: &u32) -> Option<usize> {
        ((*state as usize) < self.adjacency.len()).then_some(*state as usize)
    }

    fn state_at(&self, index: usize) -> Option<u32> {
        (index < self.adjacency.len()).then_some(index as u32)
    }
}

/// The costs of a [`RoadmapGraph`]: the true cost on evaluation, the stored estimate otherwise.
/// Use it by reference (`&costs`) to read its counters after a search.
#[derive(Debug)]
pub struct RoadmapCosts<'g> {
    graph: &'g RoadmapGraph,
    evaluated: RefCell<FxHashSet<u32>>,
    time: Cell<Duration>,
}

impl RoadmapCosts<'_> {
    /// The distinct undirected edges evaluated so far (an edge evaluated from both ends counts
    /// once, as the LazySP papers count).
    pub fn evaluated(&self) -> usize {
        self.evaluated.borrow().len()
    }

    /// The time spent in evaluations.
    pub fn time(&self) -> Duration {
        self.time.get()
    }
}

impl Metric<u32, u32> for &RoadmapCosts<'_> {
    fn cost(&mut self, _: &u32, _: &u32, edge: u32) -> Option<f64> {
        let started = Instant::now();
        self.evaluated.borrow_mut().insert(edge / 2);
        let cost = self.graph.costs.get(edge as usize).copied().flatten();
        self.time.set(self.time.get() + started.elapsed());
        cost
    }

    fn estimate(&self, _: &u32, _: &u32, edge: u32) -> f64 {
        self.graph
            .estimates
            .get(edge as usize)
            .copied()
            .unwrap_or(0.0)
    }
}

/// The straight-line distance to a vertex's point: consistent on a graph whose edges cost at
/// least their length (UnitSquare).
#[derive(Clone, Copy, Debug)]
pub struct StraightLineTo<'g> {
    points: &'g [[f64; 2]],
    target: [f64; 2],
}

impl<'g> StraightLineTo<'g> {
    /// The distance to `goal`'s point in `graph`.
    ///
    /// # Panics
    ///
    /// If the graph has no point for `goal`.
    pub fn new(graph: &'g RoadmapGraph, goal: u32) -> Self {
        Self {
            points: graph.points(),
            target: graph.points()[goal as usize],
        }
    }
}

impl Heuristic<u32> for StraightLineTo<'_> {
    fn estimate(&mut self, state: &u32) -> f64 {
        self.points.get(*state as usize).map_or(0.0, |p| {
            (p[0] - self.target[0]).hypot(p[1] - self.target[1])
        })
    }

    fn admissibility(&self) -> Admissibility {
        Admissibility::Consistent
    }
}

/// The radical inverse of `i` in `base`: the Halton sequence.
fn halton(mut i: u32, base: u32) -> f64 {
    let (mut value, mut scale) = (0.0, 1.0);
    while i > 0 {
        scale /= f64::from(base);
        value += f64::from(i % base) * scale;
        i /= base;
    }
    value
}

/// Whether the segment `a → b` meets the box `[lo, hi]` (Liang–Barsky clipping).
fn hits(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> bool {
    let (mut enter, mut leave) = (0.0_f64, 1.0_f64);
    for axis in 0..2 {
        let delta = b[axis] - a[axis];
        for (p, q) in [(-delta, a[axis] - lo[axis]), (delta, hi[axis] - a[axis])] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else if p < 0.0 {
                enter = enter.max(q / p);
            } else {
                leave = leave.min(q / p);
            }
        }
    }
    enter <= leave
}

/// A box `(lower corner, upper corner)` in the unit square.
pub type Box2 = ([f64; 2], [f64; 2]);

/// Where the boxes of a UnitSquare field go. Dellin & Srinivasa's papers give only "10 random
/// boxes with sides in [0.1, 0.3]", and the evaluation counts depend on the reading (see
/// docs/results/lazy.md).
///
/// The default is [`Inside`](BoxPlacement::Inside) because Dellin's own instance data says so:
/// the 60 boxes his thesis repository holds (four distribution samples, the example problem
/// `prob-box2d00-halton-roots16` and a partition figure's field; C. Dellin, doctoral thesis,
/// CMU 2016, repository `siddhss5/phdthesis-dellin`) all lie wholly inside the unit square. Under
/// [`LowerCorner`](BoxPlacement::LowerCorner) a box stays inside with probability
/// `E[1 - side]² = 0.8² = 0.64`, so all 60 would with probability `0.64⁶⁰ ≈ 2e-12`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum BoxPlacement {
    /// Lower corners uniform in the unit square, so boxes may reach past its edges.
    LowerCorner,
    /// Centres uniform in the unit square.
    Centre,
    /// Wholly inside the unit square: sides first, then the lower corner uniform where the box
    /// fits. The reading of Dellin's instance data, and the default.
    #[default]
    Inside,
}

/// The 10 boxes of one UnitSquare field, with sides uniform in [0.1, 0.3].
pub fn unit_square_boxes<R: Rng>(rng: &mut R, placement: BoxPlacement) -> Vec<Box2> {
    let side = |rng: &mut R| [rng.random_range(0.1..0.3), rng.random_range(0.1..0.3)];
    (0..10)
        .map(|_| {
            let (lo, side) = match placement {
                BoxPlacement::LowerCorner => {
                    let lo = [rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)];
                    (lo, side(rng))
                }
                BoxPlacement::Centre => {
                    let centre = [rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)];
                    let side = side(rng);
                    ([centre[0] - side[0] / 2.0, centre[1] - side[1] / 2.0], side)
                }
                BoxPlacement::Inside => {
                    let side = side(rng);
                    let lo = [
                        rng.random_range(0.0..1.0 - side[0]),
                        rng.random_range(0.0..1.0 - side[1]),
                    ];
                    (lo, side)
                }
            };
            (lo, [lo[0] + side[0], lo[1] + side[1]])
        })
        .collect()
}

/// Whether `point` lies in (or on) one of `boxes`.
pub fn in_boxes(boxes: &[Box2], point: [f64; 2]) -> bool {
    boxes
        .iter()
        .any(|(lo, hi)| (0..2).all(|k| lo[k] <= point[k] && point[k] <= hi[k]))
}

/// One UnitSquare field: the (2,3)-Halton roadmap of 100 points, radius 0.15, each edge
/// estimated at its length and blocked if it crosses any of `boxes`.
pub fn unit_square(boxes: &[Box2]) -> RoadmapGraph {
    let points: Vec<[f64; 2]> = (1..=100).map(|i| [halton(i, 2), halton(i, 3)]).collect();
    let mut graph = RoadmapGraph::new(points.len());
    for u in 0..points.len() {
        for v in u + 1..points.len() {
            let (a, b) = (points[u], points[v]);
            let length = (a[0] - b[0]).hypot(a[1] - b[1]);
            if length <= 0.15 {
                let blocked = boxes.iter().any(|&(lo, hi)| hits(a, b, lo, hi));
                graph.connect(u as u32, v as u32, length, (!blocked).then_some(length));
            }
        }
    }
    graph.points = points;
    graph
}

/// PartConn: 100 vertices, each pair an edge with probability 0.05, blocked with probability
/// 1/2, else costing U[1, 2]; every estimate 1. Plan from vertex 0 to vertex 99.
pub fn part_conn(rng: &mut impl Rng) -> RoadmapGraph {
    let mut graph = RoadmapGraph::new(100);
    for u in 0..100 {
        for v in u + 1..100 {
            if rng.random_bool(0.05) {
                let cost = (!rng.random_bool(0.5)).then(|| rng.random_range(1.0..2.0));
                graph.connect(u, v, 1.0, cost);
            }
        }
    }
    graph
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_meet_boxes_as_drawn() {
        let (lo, hi) = ([0.4, 0.4], [0.6, 0.6]);
        assert!(hits([0.0, 0.5], [1.0, 0.5], lo, hi));
        assert!(!hits([0.0, 0.0], [1.0, 0.2], lo, hi));
        assert!(hits([0.5, 0.5], [0.55, 0.55], lo, hi));
        assert!(!hits([0.0, 0.7], [0.3, 1.0], lo, hi));
    }

    #[test]
    fn the_halton_sequence_starts_as_published() {
        let firsts: Vec<f64> = (1..=4).map(|i| halton(i, 2)).collect();
        assert_eq!(firsts, [0.5, 0.25, 0.75, 0.125]);
        assert!((halton(1, 3) - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn boxes_are_placed_as_their_reading_says() {
        use rand::SeedableRng;
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let mut reaches_out = false;
        for placement in [
            BoxPlacement::LowerCorner,
            BoxPlacement::Centre,
            BoxPlacement::Inside,
        ] {
            for _ in 0..50 {
                let boxes = unit_square_boxes(&mut rng, placement);
                assert_eq!(boxes.len(), 10);
                for &(lo, hi) in &boxes {
                    let centre = [lo[0].midpoint(hi[0]), lo[1].midpoint(hi[1])];
                    for k in 0..2 {
                        assert!((0.1..0.3).contains(&(hi[k] - lo[k])));
                        match placement {
                            BoxPlacement::LowerCorner => assert!((0.0..1.0).contains(&lo[k])),
                            BoxPlacement::Centre => assert!((0.0..1.0).contains(&centre[k])),
                            BoxPlacement::Inside => assert!(lo[k] >= 0.0 && hi[k] <= 1.0),
                        }
                        reaches_out |= hi[k] > 1.0;
                    }
                }
            }
        }
        assert!(reaches_out, "no box reached past the square");
        let square = [([0.2, 0.2], [0.4, 0.4])];
        assert!(in_boxes(&square, [0.3, 0.4]) && in_boxes(&square, [0.2, 0.25]));
        assert!(!in_boxes(&square, [0.5, 0.3]) && !in_boxes(&square, [0.3, 0.41]));
    }
}
