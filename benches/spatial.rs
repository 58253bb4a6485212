//! What a node and an edge cost for spatial arms: canonical IK plus both 6-D tensors for a new
//! node of the SE(3) lattice, an edge whose end nodes are cached, forward kinematics with the
//! Jacobian, and one collision test of a configuration.
//!
//! ```text
//! cargo bench --bench spatial
//! ```
//!
//! For the Panda, the iiwa 14 and the UR5 on a lattice of step 0.05 m with 8 top-down
//! orientations in front of the arm, obstacles of `scenarios/spatial/panda-shelf.toml`:
//! - `spatial-node/canonical-MODEL`: a usable cell solved from scratch (cycling over them);
//! - `spatial-edge/trapezoid-MODEL`: an edge's covariant cost (trapezoid, `M`) between two
//!   cached nodes, without its collision test, cycling over edges of the whole table (about
//!   10 MB of nodes, so most reads miss the cache);
//! - `spatial-edge/trapezoid-in-cache-MODEL`: the same over 300 edges whose nodes stay in cache;
//! - `spatial-kinematics/fk-jacobian-MODEL`: the pose and the `6 × N` Jacobian;
//! - `spatial-collision/configuration-MODEL`: one configuration among two boxes.
//!
//! Targets: Panda canonical node ≤ 5 µs, cached edge ≤ 100 ns (docs/results/spatial.md).

use std::hint::black_box;
use std::time::Duration;

use covplan::collision::{Solid, SpatialWorkspace};
use covplan::kinematics::spatial::{SpatialArm, models};
use covplan::kinematics::{Covariance, IkSettings, Joints};
use covplan::lattice::{Orientations, Se3Cell, Se3Lattice};
use covplan::metric::{CostRule, EdgeCost, IkPolicy, SpatialMetric, SpatialNodes, Tensor};
use covplan::search::{Lattice, Metric};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, UnitQuaternion};

/// The edges of `spatial-edge/trapezoid-in-cache-MODEL`: the successors of a dozen cells, whose
/// nodes (about 300 KB) stay in cache, as a search's neighbourhood does.
const IN_CACHE: usize = 300;

fn divider() -> SpatialWorkspace {
    let boxed = |centre: [f64; 3], size: [f64; 3]| Solid::Box {
        pose: Isometry3::from_parts(centre.into(), UnitQuaternion::identity()),
        half_extents: size.map(|s| s / 2.0),
    };
    SpatialWorkspace::new(
        vec![
            boxed([0.55, 0.0, 0.25], [0.5, 0.02, 0.5]),
            boxed([0.55, 0.0, -0.01], [0.8, 1.2, 0.02]),
        ],
        0.05,
    )
    .expect("workspace")
}

fn bench_arm<const N: usize>(
    c: &mut Criterion,
    name: &str,
    arm: SpatialArm<N>,
    reference: [f64; N],
) {
    let lattice = Se3Lattice::new(
        [0.25, -0.4, 0.2],
        [0.65, 0.4, 0.6],
        0.05,
        Orientations::yaw_only(8).expect("orientations"),
    )
    .expect("lattice");
    let sigma =
        Covariance::from_std_devs(std::array::from_fn(|j| 0.02 - 0.001 * j as f64)).expect("sigma");
    let settings = IkSettings::default();
    let nodes = SpatialNodes::new(
        arm,
        sigma,
        lattice,
        IkPolicy::Canonical {
            reference: Joints::from(reference),
        },
        settings,
    )
    .expect("nodes");
    let lattice = nodes.lattice();
    let usable: Vec<Se3Cell> = (0..lattice.len())
        .filter_map(|index| lattice.state_at(index))
        .filter(|&cell| nodes.node(cell).is_ok())
        .collect();
    let mut successors = Vec::new();
    let mut edges = Vec::new();
    let metric = SpatialMetric::new(
        &nodes,
        EdgeCost::Covariant {
            tensor: Tensor::InversePullback,
            rule: CostRule::Trapezoid,
        },
    )
    .expect("metric");
    for &cell in usable.iter().step_by(7) {
        successors.clear();
        lattice.successors(&cell, &mut successors);
        for &(next, edge) in &successors {
            if metric.estimate(&cell, &next, edge).is_finite() {
                edges.push((cell, next, edge));
            }
        }
    }
    eprintln!(
        "{name}: {} of {} cells usable, {} usable edges sampled",
        usable.len(),
        lattice.len(),
        edges.len()
    );
    let poses: Vec<Isometry3<f64>> = usable.iter().map(|&cell| lattice.pose(cell)).collect();

    let mut group = c.benchmark_group("spatial-node");
    group.measurement_time(Duration::from_secs(3));
    let mut cycle = poses.iter().cycle();
    group.bench_function(format!("canonical-{name}"), |b| {
        b.iter(|| {
            black_box(
                nodes
                    .solve(cycle.next().expect("usable cells"), nodes.policy().joints())
                    .ok(),
            )
        });
    });
    group.finish();

    let mut group = c.benchmark_group("spatial-edge");
    group.measurement_time(Duration::from_secs(3));
    for (kind, sample) in [
        ("", &edges[..]),
        ("in-cache-", &edges[..IN_CACHE.min(edges.len())]),
    ] {
        let mut cycle = sample.iter().cycle();
        group.bench_function(format!("trapezoid-{kind}{name}"), |b| {
            b.iter(|| {
                let (from, to, edge) = cycle.next().expect("usable edges");
                black_box(metric.estimate(from, to, *edge))
            });
        });
    }
    group.finish();

    let configurations: Vec<Joints<N>> = usable
        .iter()
        .filter_map(|&cell| nodes.node(cell).ok().map(|node| node.q))
        .collect();
    let mut group = c.benchmark_group("spatial-kinematics");
    let mut cycle = configurations.iter().cycle();
    group.bench_function(format!("fk-jacobian-{name}"), |b| {
        b.iter(|| black_box(arm.pose_and_jacobian(cycle.next().expect("configurations"))));
    });
    group.finish();

    let workspace = divider();
    let mut group = c.benchmark_group("spatial-collision");
    let mut cycle = configurations.iter().cycle();
    group.bench_function(format!("configuration-{name}"), |b| {
        b.iter(|| black_box(workspace.collision(&arm, cycle.next().expect("configurations"))));
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_arm(c, "panda", models::panda(), models::PANDA_READY);
    bench_arm(c, "iiwa14", models::iiwa14(), models::IIWA_READY);
    bench_arm(c, "ur5", models::ur5(), models::UR5_HOME);
}

criterion_group!(spatial, benches);
criterion_main!(spatial);
