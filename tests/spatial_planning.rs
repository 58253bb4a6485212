//! The 6-D covariant metric, the SO(3) grids, the SE(3) lattice and planning on it: the generic
//! tensors against the planar closed forms, the tensors' algebra and invariances, the certified
//! bound, the lattice's indices and moves, Dijkstra = A\* = LRA\* on spatial queries, one
//! generic node table and metric for planar and spatial arms, and the seeded policy in space.

#![cfg(feature = "spatial")]

use std::f64::consts::PI;

use covplan::kinematics::spatial::{models, twist_between};
use covplan::kinematics::{Covariance, IkSettings, Joints, Kinematics, PlanarArm, Pose};
use covplan::lattice::{Orientations, Se2Lattice, Se3Lattice};
use covplan::metric::{
    ArmMetric, ArmNodes, CertifiedBound, CostRule, EdgeCost, Endpoint, IkPolicy, QueryError,
    SpatialMetric, SpatialNodes, TaskArm, TaskLattice, Tensor, certified_constant,
    covariant_tensors, inverse_pullback, length_under, scaled_length, submersion,
};
use covplan::planner::{Algorithm, HeuristicKind, MetricKind, PlannerSettings, plan_spatial};
use covplan::search::{AStar, Dijkstra, GoalState, Heuristic, Lattice, LraStar, Metric};
use nalgebra::{Isometry3, SMatrix, SVector, SymmetricEigen, UnitQuaternion};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn correlated<const N: usize>(rng: &mut StdRng) -> Covariance<N> {
    let a = SMatrix::<f64, N, N>::from_fn(|_, _| rng.random_range(-0.5..0.5));
    Covariance::new(a * a.transpose() + SMatrix::<f64, N, N>::identity() * 0.1).unwrap()
}

#[test]
fn generic_tensors_equal_the_planar_closed_forms() {
    let mut rng = StdRng::seed_from_u64(31);
    let arm = PlanarArm::new([1.0, 0.8, 0.6, 0.4, 0.3]).unwrap();
    for round in 0..100 {
        let q = Joints::<5>::from_fn(|_, _| rng.random_range(-PI..PI));
        let jacobian = arm.jacobian(&q);
        let sigma = if round % 2 == 0 {
            Covariance::from_std_devs(std::array::from_fn(|_| rng.random_range(0.1..1.0))).unwrap()
        } else {
            correlated(&mut rng)
        };
        let (Some(m), Some(m_star)) = (
            inverse_pullback(&jacobian, &sigma),
            submersion(&jacobian, &sigma),
        ) else {
            continue;
        };
        let general = covariant_tensors(&jacobian, &sigma).unwrap();
        assert!((general.m - m).amax() <= 1e-9 * m.amax(), "{round}");
        assert!(
            (general.m_star - m_star).amax() <= 1e-9 * m_star.amax(),
            "{round}"
        );
    }
}

fn smallest_eigenvalue(m: &SMatrix<f64, 6, 6>) -> f64 {
    SymmetricEigen::new(*m).eigenvalues.min()
}

#[test]
fn the_six_dimensional_tensors_obey_their_algebra_and_invariances() {
    let mut rng = StdRng::seed_from_u64(32);
    let ur5 = models::ur5();
    let panda = models::panda();
    for _ in 0..50 {
        // Six joints: J is square, M = M* = J⁻ᵀΣJ⁻¹.
        let q6 = Joints::<6>::from_fn(|_, _| rng.random_range(-PI..PI));
        let sigma6 = correlated::<6>(&mut rng);
        if let Some(t) = covariant_tensors(&ur5.jacobian(&q6), &sigma6) {
            assert!((t.m - t.m_star).amax() <= 1e-7 * t.m.amax());
        }
        // Seven joints: M ⪰ M*, and M − M* has rank one (the one-dimensional self-motion).
        let q7 = Joints::<7>::from_fn(|_, _| rng.random_range(-PI..PI));
        let sigma = correlated::<7>(&mut rng);
        let (pose, world) = panda.pose_and_jacobian(&q7);
        let Some(tensors) = covariant_tensors(&world, &sigma) else {
            continue;
        };
        let difference = tensors.m - tensors.m_star;
        let eigenvalues = SymmetricEigen::new(difference).eigenvalues;
        let largest = tensors.m.amax();
        assert!(eigenvalues.min() >= -1e-8 * largest, "{eigenvalues}");
        let mut sorted: Vec<f64> = eigenvalues.iter().copied().collect();
        sorted.sort_by(f64::total_cmp);
        assert!(
            sorted[4].abs() <= 1e-7 * largest,
            "rank above one: {sorted:?}"
        );
        // World and body frame price a task increment alike: d_b = blockdiag(Rᵀ, Rᵀ) d.
        let body = covariant_tensors(&panda.body_jacobian(&q7), &sigma).unwrap();
        let increment = SVector::<f64, 6>::from_fn(|_, _| rng.random_range(-0.1..0.1));
        let rotation = pose.rotation.to_rotation_matrix().into_inner().transpose();
        let mut d_body = increment;
        d_body
            .fixed_rows_mut::<3>(0)
            .copy_from(&(rotation * increment.fixed_rows::<3>(0)));
        d_body
            .fixed_rows_mut::<3>(3)
            .copy_from(&(rotation * increment.fixed_rows::<3>(3)));
        for tensor in [Tensor::InversePullback, Tensor::Submersion] {
            let world_length = length_under(tensors.get(tensor), &increment);
            let body_length = length_under(body.get(tensor), &d_body);
            assert!(
                (world_length - body_length).abs() <= 1e-8 * world_length,
                "{tensor:?}"
            );
        }
        // Units: rotations counted in centimetres (W J) and increments scaled to match.
        let scale =
            SMatrix::<f64, 6, 6>::from_diagonal(&SVector::from([1.0, 1.0, 1.0, 0.01, 0.01, 0.01]));
        let scaled = covariant_tensors(&(scale * world), &sigma).unwrap();
        let plain = length_under(&tensors.m, &increment);
        let rescaled = length_under(&scaled.m, &(scale * increment));
        assert!(
            (plain - rescaled).abs() <= 1e-7 * plain,
            "{plain} vs {rescaled}"
        );
        assert!(smallest_eigenvalue(&tensors.m_star) > 0.0);
    }
}

#[test]
fn the_certified_bound_holds_for_every_configuration_and_increment() {
    let mut rng = StdRng::seed_from_u64(33);
    let panda = models::panda();
    let sigma = correlated::<7>(&mut rng);
    let c = certified_constant(&panda, &sigma, 1.0);
    assert!(c > 0.0);
    let mut checked = 0;
    for _ in 0..500 {
        let q = Joints::<7>::from_fn(|_, _| rng.random_range(-PI..PI));
        let Some(t) = covariant_tensors(&panda.jacobian(&q), &sigma) else {
            continue;
        };
        let d = SVector::<f64, 6>::from_fn(|_, _| rng.random_range(-1.0..1.0));
        for tensor in [Tensor::InversePullback, Tensor::Submersion] {
            assert!(c * scaled_length(&d, 1.0) <= length_under(t.get(tensor), &d) * (1.0 + 1e-9));
        }
        checked += 1;
    }
    assert!(checked > 400);
    // The Frobenius bound holds at random configurations.
    for _ in 0..200 {
        let q = Joints::<7>::from_fn(|_, _| rng.random_range(-PI..PI));
        let frobenius = panda.jacobian(&q).norm_squared();
        assert!(frobenius <= panda.jacobian_frobenius_bound(1.0));
    }
}

/// The largest angle from a random rotation to its nearest orientation of the set: a sampled
/// estimate of the set's dispersion (from below).
fn sampled_dispersion(set: &Orientations, rng: &mut StdRng, samples: usize) -> f64 {
    (0..samples)
        .map(|_| {
            // Uniform on SO(3): a normalised Gaussian quaternion.
            let mut normal = || -> f64 {
                let (u, v): (f64, f64) = (rng.random_range(1e-12..1.0), rng.random_range(0.0..1.0));
                (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
            };
            let mut coords = [0.0; 4];
            for c in &mut coords {
                *c = normal();
            }
            let rotation = UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
                coords[0], coords[1], coords[2], coords[3],
            ));
            set.nearest(&rotation).1
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_hopf_grids_are_near_uniform_and_their_neighbours_symmetric() {
    let mut rng = StdRng::seed_from_u64(34);
    let coarse = Orientations::hopf(0).unwrap();
    let fine = Orientations::hopf(1).unwrap();
    assert_eq!((coarse.len(), fine.len()), (72, 576));
    for set in [&coarse, &fine] {
        for k in 0..set.len() as u32 {
            for &n in set.neighbours(k) {
                assert!(set.neighbours(n).contains(&k), "{k} -> {n} not mutual");
                let angle = set.rotations()[k as usize].angle_to(&set.rotations()[n as usize]);
                assert!(angle <= 1.5 * set.spacing() + 1e-12);
                let turn = set.turn(k, set.neighbours(k).iter().position(|&m| m == n).unwrap());
                let moved = UnitQuaternion::from_scaled_axis(turn) * set.rotations()[k as usize];
                assert!(moved.angle_to(&set.rotations()[n as usize]) < 1e-12);
            }
            assert!(!set.neighbours(k).is_empty());
        }
        // Distinct rotations (q and −q are one rotation).
        assert!(set.spacing() > 0.0);
    }
    // Dispersion: the refined grid halves it, as a resolution-doubling grid should.
    let (d0, d1) = (
        sampled_dispersion(&coarse, &mut rng, 3000),
        sampled_dispersion(&fine, &mut rng, 3000),
    );
    assert!(d0 < 1.0 && d1 < 0.6 * d0, "dispersions {d0} {d1}");
}

#[test]
fn the_se3_lattice_indexes_densely_and_its_moves_are_inverse_pairs() {
    let lattice = Se3Lattice::new(
        [0.0; 3],
        [0.3, 0.2, 0.1],
        0.1,
        Orientations::hopf(0).unwrap(),
    )
    .unwrap();
    assert_eq!(lattice.size(), [4, 3, 2, 72]);
    let mut out = Vec::new();
    for index in 0..lattice.len() {
        let cell = lattice.state_at(index).unwrap();
        assert_eq!(lattice.index_of(&cell), Some(index));
        assert_eq!(lattice.cell(lattice.coords(cell)), Some(cell));
        assert_eq!(lattice.nearest(&lattice.pose(cell)), Ok(cell));
        out.clear();
        lattice.successors(&cell, &mut out);
        for &(next, edge) in &out {
            assert!(lattice.index_of(&next).is_some());
            assert!(
                lattice.edge_between(next, cell).is_some(),
                "no inverse move"
            );
            let d = lattice
                .increment(cell, edge)
                .expect("a successor's edge has an increment");
            let exact = twist_between(&lattice.pose(cell), &lattice.pose(next));
            assert!((d - exact).amax() < 1e-12);
        }
    }
    // An interior cell of a yaw-only lattice has 27 · 3 − 1 successors.
    let yaw = Se3Lattice::new([0.0; 3], [0.2; 3], 0.1, Orientations::yaw_only(6).unwrap()).unwrap();
    out.clear();
    yaw.successors(&yaw.cell([1, 1, 1, 3]).unwrap(), &mut out);
    assert_eq!(out.len(), 80);
    let off = Isometry3::translation(0.05, 0.0, 0.0);
    assert!(yaw.cell_at(&off).is_err());
    assert!(yaw.nearest(&Isometry3::translation(1.0, 0.0, 0.0)).is_err());
    assert!(Se3Lattice::new([0.0; 3], [1.0; 3], 0.0, Orientations::yaw_only(6).unwrap()).is_err());
    assert!(Se3Lattice::new([0.0; 3], [-1.0; 3], 0.1, Orientations::yaw_only(6).unwrap()).is_err());
}

fn panda_nodes(orientations: Orientations) -> SpatialNodes<7> {
    let lattice =
        Se3Lattice::new([0.35, -0.15, 0.25], [0.55, 0.15, 0.45], 0.05, orientations).unwrap();
    let sigma = Covariance::from_std_devs([0.02, 0.02, 0.02, 0.015, 0.01, 0.01, 0.01]).unwrap();
    SpatialNodes::new(
        models::panda(),
        sigma,
        lattice,
        IkPolicy::Canonical {
            reference: Joints::from(models::PANDA_READY),
        },
        IkSettings::default(),
    )
    .unwrap()
}

fn settings(algorithm: Algorithm, metric: MetricKind) -> PlannerSettings {
    PlannerSettings {
        algorithm,
        metric,
        heading_scale: 0.1,
        ..PlannerSettings::default()
    }
}

#[test]
fn dijkstra_astar_and_lra_agree_on_spatial_queries() {
    let nodes = panda_nodes(Orientations::yaw_only(8).unwrap());
    let lattice = nodes.lattice();
    let start = lattice.pose(lattice.cell([0, 0, 1, 0]).unwrap());
    let goal = lattice.pose(lattice.cell([4, 6, 3, 3]).unwrap());
    for metric in [MetricKind::Covariant, MetricKind::Euclidean] {
        let optimal = plan_spatial(
            &nodes,
            &settings(Algorithm::Dijkstra, metric),
            &start,
            &goal,
        )
        .unwrap();
        for algorithm in [
            Algorithm::AStar,
            Algorithm::Lra(1),
            Algorithm::Lra(u32::MAX),
        ] {
            let plan = plan_spatial(&nodes, &settings(algorithm, metric), &start, &goal).unwrap();
            assert!(
                (plan.cost - optimal.cost).abs() <= 1e-9 * optimal.cost,
                "{algorithm:?} {metric:?}: {} vs {}",
                plan.cost,
                optimal.cost
            );
            if algorithm == Algorithm::AStar {
                assert!(plan.stats.expansions <= optimal.stats.expansions);
            }
        }
        // The path's configurations reach its poses.
        for (pose, q) in optimal.poses.iter().zip(&optimal.joints) {
            assert!(twist_between(&nodes.arm().pose(q), pose).amax() < 1e-9);
        }
    }
    // Lazy search solves fewer nodes than A*.
    let astar = plan_spatial(
        &nodes,
        &settings(Algorithm::AStar, MetricKind::Covariant),
        &start,
        &goal,
    )
    .unwrap();
    let fresh = panda_nodes(Orientations::yaw_only(8).unwrap());
    let lazy = plan_spatial(
        &fresh,
        &settings(Algorithm::Lra(1), MetricKind::Covariant),
        &start,
        &goal,
    )
    .unwrap();
    assert!(lazy.stats.edge_evaluations <= astar.stats.edge_evaluations);
}

/// Every edge priced under every rule: the estimate never exceeds the cost, and on a lattice of
/// short edges (8 cm, 11° turns) the quadrature rules agree to a few percent.
fn check_rules(nodes: &SpatialNodes<7>, stride: usize, agreement: Option<f64>) -> usize {
    let lattice = nodes.lattice();
    let rules = [
        CostRule::LeftPoint,
        CostRule::Trapezoid,
        CostRule::Midpoint,
        CostRule::GaussLegendre2,
        CostRule::JointChord,
    ];
    let mut out = Vec::new();
    let mut priced = 0;
    for index in (0..lattice.len()).step_by(stride) {
        let cell = lattice.state_at(index).unwrap();
        out.clear();
        lattice.successors(&cell, &mut out);
        for &(next, edge) in out.iter().step_by(7) {
            let mut costs = Vec::new();
            for rule in rules {
                let tensor = Tensor::InversePullback;
                let cost = EdgeCost::Covariant { tensor, rule };
                let mut metric = SpatialMetric::new(nodes, cost).unwrap();
                let estimate = metric.estimate(&cell, &next, edge);
                if let Some(cost) = metric.cost(&cell, &next, edge) {
                    assert!(
                        estimate <= cost * (1.0 + 1e-12),
                        "{rule:?}: {estimate} > {cost}"
                    );
                    costs.push(cost);
                }
            }
            if let (Some(tolerance), true) = (agreement, costs.len() == rules.len()) {
                priced += 1;
                let (trapezoid, midpoint, gauss) = (costs[1], costs[2], costs[3]);
                for other in [midpoint, gauss] {
                    assert!(
                        (other - trapezoid).abs() <= tolerance * trapezoid,
                        "{costs:?}"
                    );
                }
            }
        }
    }
    priced
}

#[test]
fn estimates_never_exceed_costs_and_rules_converge() {
    check_rules(&panda_nodes(Orientations::hopf(0).unwrap()), 397, None);
    let priced = check_rules(
        &panda_nodes(Orientations::yaw_only(32).unwrap()),
        131,
        Some(0.05),
    );
    assert!(priced > 20, "only {priced} edges priced under every rule");
}

#[test]
fn spatial_settings_that_do_not_apply_are_refused() {
    let nodes = panda_nodes(Orientations::yaw_only(8).unwrap());
    let lattice = nodes.lattice();
    let start = lattice.pose(lattice.cell([0, 0, 1, 0]).unwrap());
    let goal = lattice.pose(lattice.cell([2, 2, 1, 0]).unwrap());
    let mut bad = PlannerSettings {
        heuristic: HeuristicKind::StraightLine,
        ..PlannerSettings::default()
    };
    assert!(plan_spatial(&nodes, &bad, &start, &goal).is_err());
    bad.heuristic = HeuristicKind::CertifiedBound;
    bad.space = covplan::planner::Space::Joint;
    assert!(plan_spatial(&nodes, &bad, &start, &goal).is_err());
    let outside = Isometry3::translation(2.0, 0.0, 0.0);
    assert!(plan_spatial(&nodes, &PlannerSettings::default(), &outside, &goal).is_err());
}

fn shelf() -> covplan::collision::SpatialWorkspace {
    use covplan::collision::{Solid, SpatialWorkspace};
    let board = Solid::Box {
        pose: Isometry3::translation(0.55, 0.0, 0.45),
        half_extents: [0.15, 0.3, 0.01],
    };
    let post = Solid::Capsule {
        a: [0.45, 0.05, 0.0],
        b: [0.45, 0.05, 0.9],
        radius: 0.03,
    };
    SpatialWorkspace::new(vec![board, post], 0.04).unwrap()
}

#[test]
fn roadmap_searches_agree_and_respect_the_bounds() {
    use covplan::lattice::Roadmap;
    use covplan::planner::{RoadmapSettings, plan_spatial_joint_space};
    let panda = models::panda();
    let workspace = shelf();
    let start = Joints::from(models::PANDA_READY);
    let mut goal_q = start;
    goal_q[0] = 0.9;
    goal_q[3] = -1.6;
    let goal = panda.pose(&goal_q);
    let roadmap = RoadmapSettings {
        samples: 300,
        ..RoadmapSettings::default()
    };
    for sigma in [
        Covariance::from_std_devs([0.02, 0.02, 0.02, 0.015, 0.01, 0.01, 0.01]).unwrap(),
        correlated::<7>(&mut StdRng::seed_from_u64(35)),
    ] {
        let plan = |algorithm| {
            let settings = PlannerSettings {
                algorithm,
                ..PlannerSettings::default()
            };
            plan_spatial_joint_space(
                &panda,
                &sigma,
                Some(&workspace),
                &start,
                &goal,
                &settings,
                &roadmap,
            )
            .unwrap()
        };
        let optimal = plan(Algorithm::Dijkstra);
        assert!(optimal.cost >= optimal.least_found * (1.0 - 1e-12));
        assert!(optimal.least_found >= optimal.certified_lower);
        let last = optimal.joints.last().unwrap();
        assert!(twist_between(&panda.pose(last), &goal).amax() < 1e-9);
        for algorithm in [
            Algorithm::AStar,
            Algorithm::Lra(1),
            Algorithm::Lra(u32::MAX),
        ] {
            let other = plan(algorithm);
            assert!(
                (other.cost - optimal.cost).abs() <= 1e-9 * optimal.cost,
                "{algorithm:?}: {} vs {}",
                other.cost,
                optimal.cost
            );
            assert!(other.stats.edge_evaluations <= optimal.stats.edge_evaluations);
        }
        // Every step of the path is free and stays within the joint limits all along.
        for pair in optimal.joints.windows(2) {
            let (contact, _) = workspace.motion_collision(&panda, &pair[0], &pair[1]);
            assert!(contact.is_none());
            let step = panda.step(&pair[0], &pair[1]);
            for k in 0..=20 {
                let q = pair[0] + step * (f64::from(k) / 20.0);
                assert!(panda.check_limits(&q).is_ok(), "{q} leaves the limits");
            }
        }
    }
    // The roadmap itself: symmetric neighbours within the radius.
    let ranges: [(f64, f64); 7] = std::array::from_fn(|j| panda.sampling_range(j).unwrap());
    let wraps = std::array::from_fn(|j| panda.turns_freely(j));
    let built = Roadmap::halton(&ranges, 200, 1.5, wraps, |_| true).unwrap();
    let mut out = Vec::new();
    for index in 0..built.len() {
        let node = built.state_at(index).unwrap();
        out.clear();
        built.successors(&node, &mut out);
        for &(next, ()) in &out {
            assert!(built.distance(built.configuration(node), built.configuration(next)) <= 1.5);
            let mut back = Vec::new();
            built.successors(&next, &mut back);
            assert!(back.iter().any(|&(n, ())| n == node));
        }
    }
}

#[test]
fn monte_carlo_on_a_spatial_path_matches_its_first_order_prediction() {
    use covplan::uncertainty::{NoiseModel, simulate_errors};
    let panda = models::panda();
    let sigma = Covariance::from_std_devs([0.02, 0.02, 0.02, 0.015, 0.01, 0.01, 0.01]).unwrap();
    let ready = Joints::from(models::PANDA_READY);
    let path: Vec<Joints<7>> = (0..=20)
        .map(|i| {
            let mut q = ready;
            q[0] += 0.04 * f64::from(i);
            q[3] += 0.02 * f64::from(i);
            q
        })
        .collect();
    for model in [
        NoiseModel::RateIndependent { kappa: 1e-4 },
        NoiseModel::JointGain {
            kappa: 1e-3,
            ticks: 50,
        },
    ] {
        let (errors, predicted) = simulate_errors(&panda, &sigma, &path, model, 4000, 11).unwrap();
        let count = errors.len() as f64;
        let mean = errors.iter().sum::<SVector<f64, 6>>() / count;
        let covariance = errors
            .iter()
            .map(|e| (e - mean) * (e - mean).transpose())
            .sum::<SMatrix<f64, 6, 6>>()
            / (count - 1.0);
        let position = |m: &SMatrix<f64, 6, 6>| m[(0, 0)] + m[(1, 1)] + m[(2, 2)];
        let rotation = |m: &SMatrix<f64, 6, 6>| m[(3, 3)] + m[(4, 4)] + m[(5, 5)];
        for (what, ratio) in [
            ("position", position(&covariance) / position(&predicted)),
            ("rotation", rotation(&covariance) / rotation(&predicted)),
        ] {
            assert!((ratio - 1.0).abs() < 0.1, "{model:?} {what}: {ratio}");
        }
    }
}

/// Solves a pose both ways through the trait alone and checks that the arm reaches it.
fn solve_through_the_trait<K, const N: usize, const D: usize>(
    arm: &K,
    q: Joints<N>,
    sigma: &Covariance<N>,
) where
    K: Kinematics<N, D>,
{
    let settings = IkSettings::default();
    let target = arm.pose_at(&q);
    let seed = q + Joints::<N>::repeat(0.05);
    for found in [
        arm.seeded_ik(&target, &seed, &settings).unwrap(),
        arm.canonical_ik(&target, &q, sigma, &settings).unwrap(),
    ] {
        assert!(K::increment(&target, &arm.pose_at(&found)).amax() < 1e-9);
        assert!(arm.within_limits(&found).is_ok());
        assert!(arm.usable_jacobian(&found, &settings).is_ok());
        assert!(arm.step(&q, &found).amax() < PI);
    }
}

#[test]
fn planar_and_spatial_arms_answer_the_same_trait() {
    let planar = PlanarArm::new([1.0, 0.8, 0.6, 0.4]).unwrap();
    let sigma4 = Covariance::from_std_devs([1.0, 0.5, 0.25, 0.125]).unwrap();
    solve_through_the_trait(&planar, Joints::from([0.3, 0.8, -0.4, 0.6]), &sigma4);
    let sigma7 = Covariance::from_std_devs([0.02, 0.02, 0.02, 0.015, 0.01, 0.01, 0.01]).unwrap();
    solve_through_the_trait(&models::panda(), Joints::from(models::PANDA_READY), &sigma7);
}

/// Dijkstra, A\* with the certified bound, and LRA\* at lookaheads 1 and ∞, run through the one
/// generic node table and metric: the costs agree and the bound never exceeds a cost to go.
fn searches_agree_on<A, const N: usize, const D: usize>(
    nodes: &ArmNodes<N, A, D>,
    start: <A::Lattice as Lattice>::State,
    goal: <A::Lattice as Lattice>::State,
) -> f64
where
    A: TaskArm<N, D>,
{
    let metric = ArmMetric::new(nodes, EdgeCost::default()).unwrap();
    let optimal = Dijkstra::new(nodes.lattice(), metric)
        .search(&start, GoalState(goal))
        .unwrap();
    let mut bound = CertifiedBound::new(&metric, goal);
    let mut to_go = optimal.cost;
    for (i, state) in optimal.states.iter().enumerate() {
        assert!(bound.estimate(state) <= to_go * (1.0 + 1e-12) + 1e-12);
        if let Some(next) = optimal.states.get(i + 1) {
            let edge = nodes.lattice().edge_between(*state, *next).unwrap();
            to_go -= ArmMetric::new(nodes, EdgeCost::default())
                .unwrap()
                .cost(state, next, edge)
                .unwrap();
        }
    }
    let costs = [
        AStar::new(nodes.lattice(), metric, bound)
            .search(&start, GoalState(goal))
            .unwrap()
            .cost,
        LraStar::new(nodes.lattice(), metric, bound)
            .lookahead(1)
            .search(&start, GoalState(goal))
            .unwrap()
            .cost,
        LraStar::new(nodes.lattice(), metric, bound)
            .lookahead(u32::MAX)
            .search(&start, GoalState(goal))
            .unwrap()
            .cost,
    ];
    for cost in costs {
        assert!(
            (cost - optimal.cost).abs() <= 1e-9 * optimal.cost,
            "{cost} against Dijkstra's {}",
            optimal.cost
        );
    }
    optimal.cost
}

#[test]
fn one_generic_core_plans_planar_and_spatial_arms() {
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let lattice = Se2Lattice::around_base(arm.reach(), 0.2, 4).unwrap();
    let policy = IkPolicy::Canonical {
        reference: Joints::from([0.5, 1.0, 0.0]),
    };
    let planar = ArmNodes::new(arm, sigma, lattice, policy, IkSettings::default()).unwrap();
    let up = std::f64::consts::FRAC_PI_2;
    let (start, goal) = planar
        .query(&Pose::new(1.2, 1.0, up), &Pose::new(-1.2, 1.0, up))
        .unwrap();
    assert!(searches_agree_on(&planar, start, goal) > 0.0);

    let spatial = panda_nodes(Orientations::yaw_only(8).unwrap());
    let lattice = spatial.lattice();
    let (start, goal) = spatial
        .query(
            &lattice.pose(lattice.cell([0, 0, 1, 0]).unwrap()),
            &lattice.pose(lattice.cell([3, 5, 3, 2]).unwrap()),
        )
        .unwrap();
    assert!(searches_agree_on(&spatial, start, goal) > 0.0);
}

#[test]
fn a_seeded_spatial_table_plans_and_replays_its_path() {
    let canonical = panda_nodes(Orientations::yaw_only(8).unwrap());
    let lattice = canonical.lattice();
    let start = lattice.pose(lattice.cell([0, 0, 1, 0]).unwrap());
    let goal = lattice.pose(lattice.cell([4, 6, 3, 3]).unwrap());
    let q0 = canonical.node(lattice.cell_at(&start).unwrap()).unwrap().q;
    let seeded = SpatialNodes::new(
        models::panda(),
        *canonical.sigma(),
        lattice.clone(),
        IkPolicy::Seeded { start: q0 },
        IkSettings::default(),
    )
    .unwrap();
    assert!(seeded.is_seeded());
    let settings = PlannerSettings {
        ik: covplan::planner::PolicyKind::Seeded,
        ..PlannerSettings::default()
    };
    let plan = plan_spatial(&seeded, &settings, &start, &goal).unwrap();
    // Each configuration reaches its pose, and each is seeded IK from the one before it.
    assert!(plan.joints[0].relative_eq(&q0, 1e-9, 1e-9));
    let arm = models::panda();
    let settings_ik = IkSettings::default();
    for (i, (pose, q)) in plan.poses.iter().zip(&plan.joints).enumerate() {
        assert!(twist_between(&arm.pose(q), pose).amax() < 1e-9);
        if i > 0 {
            let chained = arm
                .seeded_ik(pose, &plan.joints[i - 1], &settings_ik)
                .unwrap();
            assert!(arm.step(&chained, q).amax() < 1e-9, "node {i}");
        }
    }
    // Its cost is what its edges cost between those configurations, at least the certified
    // bound, and close to the canonical plan's.
    let metric = SpatialMetric::new(&seeded, EdgeCost::default()).unwrap();
    let (c, r) = metric.bound();
    assert!(plan.cost >= c * scaled_length(&twist_between(&start, &goal), r));
    let best = plan_spatial(&canonical, &PlannerSettings::default(), &start, &goal).unwrap();
    assert!(
        (plan.cost - best.cost).abs() < 0.1 * best.cost,
        "{} {}",
        plan.cost,
        best.cost
    );
}

#[test]
fn a_spatial_query_error_names_the_endpoint_and_its_pose() {
    let nodes = panda_nodes(Orientations::yaw_only(8).unwrap());
    let lattice = nodes.lattice();
    let start = lattice.pose(lattice.cell([0, 0, 1, 0]).unwrap());
    let far = Isometry3::translation(2.0, 0.0, 0.0);
    let error = nodes.query(&start, &far).unwrap_err();
    let message = error.to_string();
    assert!(
        message.contains("goal") && message.contains("lattice"),
        "{message}"
    );
    assert!(matches!(
        error,
        QueryError::NotOnLattice {
            endpoint: Endpoint::Goal,
            ..
        }
    ));
}

#[test]
fn too_few_joints_and_foreign_edges_are_refused() {
    use covplan::kinematics::KinematicsError;
    use covplan::kinematics::spatial::{ChainJoint, SpatialArm};
    let link = |z: f64| ChainJoint::revolute_z(Isometry3::translation(0.0, 0.0, z));
    let five = SpatialArm::new(
        [link(0.3), link(0.3), link(0.3), link(0.3), link(0.3)],
        Isometry3::identity(),
    )
    .unwrap();
    let lattice = Se3Lattice::new(
        [0.2, -0.2, 0.2],
        [0.4, 0.2, 0.4],
        0.1,
        Orientations::yaw_only(4).unwrap(),
    )
    .unwrap();
    let policy = IkPolicy::Canonical {
        reference: Joints::from_element(0.3),
    };
    let sigma = Covariance::from_std_devs([0.01; 5]).unwrap();
    let refused =
        SpatialNodes::new(five, sigma, lattice.clone(), policy, IkSettings::default()).unwrap_err();
    assert!(matches!(
        refused,
        KinematicsError::TooFewJointsForPoses {
            joints: 5,
            coordinates: 6
        }
    ));
    assert!(
        refused.to_string().contains("at least 6 joints"),
        "{refused}"
    );
    // Every edge the lattice gives has an increment; staying put in place is not an edge.
    let cell = lattice.cell([1, 2, 1, 0]).unwrap();
    let mut successors = Vec::new();
    lattice.successors(&cell, &mut successors);
    for &(_, edge) in &successors {
        assert!(TaskLattice::increment(&lattice, cell, edge).is_some());
    }
    // Edge numbers are `code·(m + 1) + slot` for translation codes 0..27 (13 stays put) and
    // orientation slots 0..=m; yaw-only sets have m = 2 neighbours.
    let stride = successors.iter().map(|&(_, e)| e).max().unwrap() / 26;
    assert_eq!(stride, 3);
    assert!(TaskLattice::increment(&lattice, cell, 13 * stride).is_none());
}
