//! What a lattice node and an edge cost on the arm: inverse kinematics plus both tensors for a
//! new node (canonical and seeded policy), and an edge whose end nodes are cached.
//!
//! ```text
//! cargo bench --bench kinematics
//! ```
//!
//! For arms of 3, 4 and 7 links, on the lattice of resolution 0.2 (4 headings) around the base:
//! - `node/canonical-N`: a usable cell's pose solved from scratch by canonical IK (cycling over
//!   all usable cells, so each call is a different pose);
//! - `node/seeded-N`: a successor's pose solved by Newton–Raphson seeded with its parent's
//!   configuration and Jacobian, as the paper's planner does on every edge it generates;
//! - `edge/trapezoid-N`: the covariant cost of an edge under the default rule (trapezoid, `M`),
//!   both end nodes cached; `edge/chord-N` the same with the joint-chord rule.
//!
//! Targets: ≤ 2 µs per new node in canonical mode and ≤ 50 ns per cached edge; seeded nodes
//! are measured without a target (docs/results/performance.md).

use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;
use std::time::Duration;

use covplan::kinematics::{Covariance, IkSettings, Joints, PlanarArm, Pose};
use covplan::lattice::{Se2Cell, Se2Lattice};
use covplan::metric::{ArmMetric, ArmNodes, CostRule, EdgeCost, IkPolicy, Node, Tensor};
use covplan::search::{Lattice, Metric};
use criterion::{Criterion, criterion_group, criterion_main};

/// One arm and everything the benchmarks cycle over.
struct Arm<const N: usize> {
    name: String,
    nodes: ArmNodes<N>,
    /// Poses of usable cells.
    poses: Vec<Pose>,
    /// The nodes of usable cells, parents of the seeded solves.
    parents: Vec<Node<N>>,
    /// (parent, successor pose) of usable edges, grouped by parent as a search generates them.
    seeded: Vec<(usize, Pose)>,
    /// Usable edges (from, to, move).
    edges: Vec<(Se2Cell, Se2Cell, u8)>,
}

impl<const N: usize> Arm<N> {
    fn new(links: [f64; N], std_devs: [f64; N]) -> Self {
        let arm = PlanarArm::new(links).expect("arm");
        let sigma = Covariance::from_std_devs(std_devs).expect("sigma");
        let lattice = Se2Lattice::around_base(arm.reach(), 0.2, 4).expect("lattice");
        let reach = arm.reach();
        let start = Pose::new(0.55 * reach, 0.3 * reach, FRAC_PI_2);
        let bent = Joints::<N>::from_fn(|j, _| if j == 0 { 0.0 } else { 0.8 });
        let reference = arm
            .solve_seeded(&start, &bent, &IkSettings::default())
            .expect("start configuration");
        let nodes = ArmNodes::new(
            arm,
            sigma,
            lattice,
            IkPolicy::Canonical { reference },
            IkSettings::default(),
        )
        .expect("nodes");
        let lattice = nodes.lattice();
        let usable: Vec<(Se2Cell, Node<N>)> = (0..lattice.len())
            .map(|i| Se2Cell(i as u32))
            .filter_map(|cell| nodes.node(cell).ok().map(|node| (cell, node)))
            .collect();
        let mut metric = ArmMetric::new(&nodes, EdgeCost::default()).expect("metric");
        let mut successors = Vec::new();
        let (mut seeded, mut edges) = (Vec::new(), Vec::new());
        for (parent, (cell, _)) in usable.iter().enumerate() {
            successors.clear();
            lattice.successors(cell, &mut successors);
            for &(to, step) in &successors {
                if metric.cost(cell, &to, step).is_some() {
                    seeded.push((parent, lattice.pose(to)));
                    edges.push((*cell, to, step));
                }
            }
        }
        let poses = usable.iter().map(|(cell, _)| lattice.pose(*cell)).collect();
        let parents = usable.into_iter().map(|(_, node)| node).collect();
        Self {
            name: format!("{N}"),
            nodes,
            poses,
            parents,
            seeded,
            edges,
        }
    }

    fn bench(&self, c: &mut Criterion) {
        let settings = *self.nodes.settings();
        let arm = *self.nodes.arm();
        let sigma = *self.nodes.sigma();
        let lattice = self.nodes.lattice().clone();
        let seeded_nodes = ArmNodes::new(
            arm,
            sigma,
            lattice,
            IkPolicy::Seeded {
                start: *self.nodes.policy().joints(),
            },
            settings,
        )
        .expect("seeded nodes");
        let mut group = c.benchmark_group("node");
        group.measurement_time(Duration::from_secs(3));
        // Cycling iterators, not `(next + 1) % len`: the bench should not time a 64-bit division
        // (tens of cycles) beside an edge of tens of nanoseconds.
        let mut poses = self.poses.iter().cycle();
        group.bench_function(format!("canonical-{}", self.name), |b| {
            b.iter(|| {
                let pose = poses.next().expect("usable cells");
                black_box(self.nodes.solve(pose, &Joints::zeros()).ok())
            });
        });
        let mut seeded = self.seeded.iter().cycle();
        group.bench_function(format!("seeded-{}", self.name), |b| {
            b.iter(|| {
                let (parent, pose) = seeded.next().expect("usable edges");
                black_box(seeded_nodes.solve_from(pose, &self.parents[*parent]).ok())
            });
        });
        group.finish();

        let mut group = c.benchmark_group("edge");
        group.measurement_time(Duration::from_secs(3));
        for (label, rule) in [
            ("trapezoid", CostRule::Trapezoid),
            ("chord", CostRule::JointChord),
        ] {
            let cost = EdgeCost::Covariant {
                tensor: Tensor::InversePullback,
                rule,
            };
            let mut metric = ArmMetric::new(&self.nodes, cost).expect("metric");
            let mut edges = self.edges.iter().cycle();
            group.bench_function(format!("{label}-{}", self.name), |b| {
                b.iter(|| {
                    let (from, to, step) = edges.next().expect("usable edges");
                    black_box(metric.cost(from, to, *step))
                });
            });
        }
        group.finish();
        eprintln!(
            "{}-link arm: {} usable nodes, {} usable edges",
            N,
            self.poses.len(),
            self.edges.len()
        );
    }
}

fn benches(c: &mut Criterion) {
    Arm::new([1.0, 0.8, 0.6], [1.0, 0.5, 0.25]).bench(c);
    Arm::new([1.0; 4], [1.0, 0.5, 0.25, 0.125]).bench(c);
    Arm::new([0.5; 7], [1.0, 0.7, 0.5, 0.35, 0.25, 0.18, 0.125]).bench(c);
}

criterion_group!(kinematics, benches);
criterion_main!(kinematics);
