//! Monte Carlo execution against its first-order prediction, on the planned paths of the
//! paper's scenarios; common random numbers, independence from the thread count, bad input.

#![cfg(feature = "arm")]

use covplan::kinematics::{Covariance, Joints, PlanarArm, wrap_joints};
use covplan::metric::{ArmNodes, IkPolicy};
use covplan::paper::Scenario;
use covplan::planner::{PlannerSettings, plan_with};
use covplan::uncertainty::{NoiseModel, UncertaintyError, predicted_covariance, simulate};

/// The joint path Covariant A* plans for `scenario`.
fn covariant_path<const N: usize>(scenario: &Scenario<N>) -> Vec<Joints<N>> {
    let start = scenario.start_joints().unwrap();
    let (lattice, goal) = scenario.lattice().unwrap();
    let nodes = ArmNodes::new(
        scenario.arm,
        scenario.sigma,
        lattice,
        IkPolicy::Canonical { reference: start },
        covplan::kinematics::IkSettings::default(),
    )
    .unwrap();
    plan_with(&nodes, &PlannerSettings::default(), &scenario.start, &goal)
        .unwrap()
        .joints
}

/// The five models with `κ` set so that the predicted RMS position error is 1 cm (the
/// small-noise regime), 200 ticks for the ticked ones.
fn models<const N: usize>(
    arm: &PlanarArm<N>,
    sigma: &Covariance<N>,
    path: &[Joints<N>],
) -> Vec<NoiseModel> {
    [
        NoiseModel::RateIndependent { kappa: 1.0 },
        NoiseModel::JointGain {
            kappa: 1.0,
            ticks: 200,
        },
        NoiseModel::TravelDiffusion { kappa: 1.0 },
        NoiseModel::SpeedLimited {
            kappa: 1.0,
            tick: 0.01,
        },
        NoiseModel::Jitter {
            kappa: 1.0,
            ticks: 200,
        },
    ]
    .into_iter()
    .map(|model| {
        let c = predicted_covariance(arm, sigma, path, model).unwrap();
        model.with_kappa(1e-4 / (c[(0, 0)] + c[(1, 1)]))
    })
    .collect()
}

/// Simulated / predicted position trace for every model; at n = 5000 the trace's relative
/// standard error is about 2 %, so 6.5 % here is 3 % at the n = 20 000 of the results page.
fn check_against_prediction<const N: usize>(scenario: &Scenario<N>) {
    let path = covariant_path(scenario);
    assert!(path.len() > 10);
    for model in models(&scenario.arm, &scenario.sigma, &path) {
        let run = simulate(&scenario.arm, &scenario.sigma, &path, model, 5000, 11).unwrap();
        let ratio = run.simulated.position_trace() / run.predicted.position_trace();
        assert!(
            (ratio - 1.0).abs() < 0.065,
            "{}, model {}: simulated / predicted trace = {ratio}",
            scenario.name,
            model.letter()
        );
        let heading = run.simulated.heading_variance() / run.predicted.heading_variance();
        assert!(
            (heading - 1.0).abs() < 0.065,
            "{} {}: heading {heading}",
            scenario.name,
            model.letter()
        );
        assert!(
            run.simulated.bias() < 0.002,
            "bias {}",
            run.simulated.bias()
        );
    }
}

#[test]
fn simulation_matches_the_first_order_prediction_on_the_papers_scenarios() {
    for limited in [false, true] {
        check_against_prediction(&Scenario::arm1(limited).unwrap());
        check_against_prediction(&Scenario::arm2(limited).unwrap());
    }
    check_against_prediction(&Scenario::three_link().unwrap());
}

#[test]
fn rate_independent_noise_scales_with_the_covariant_length() {
    let scenario = Scenario::three_link().unwrap();
    let path = covariant_path(&scenario);
    let length: f64 = path
        .windows(2)
        .map(|w| scenario.sigma.norm(&wrap_joints(&(w[1] - w[0]))))
        .sum();
    let kappa = 1e-5;
    let predicted = predicted_covariance(
        &scenario.arm,
        &scenario.sigma,
        &path,
        NoiseModel::RateIndependent { kappa },
    )
    .unwrap();
    let j = scenario.arm.jacobian(path.last().unwrap());
    let expected = j * scenario.sigma.matrix() * j.transpose() * (kappa * length);
    assert!(
        (predicted - expected).amax() < 1e-15,
        "{predicted} vs {expected}"
    );
}

/// The equal 4-link arm, its Σ, and two joint paths between the same configurations: a straight
/// line in 20 steps and a detour in 30.
fn two_paths() -> (PlanarArm<4>, Covariance<4>, Vec<Joints<4>>, Vec<Joints<4>>) {
    let arm = PlanarArm::new([1.0, 1.0, 1.0, 1.0]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25, 0.125]).unwrap();
    let (start, end) = (
        Joints::from([0.2, 0.9, 0.4, 0.3]),
        Joints::from([1.4, 0.6, 0.9, -0.2]),
    );
    let straight: Vec<Joints<4>> = (0..=20)
        .map(|i| start + (end - start) * (f64::from(i) / 20.0))
        .collect();
    let detour: Vec<Joints<4>> = (0..=30)
        .map(|i| {
            let t = f64::from(i) / 30.0;
            start
                + (end - start) * t
                + Joints::from([0.0, 0.8, -0.5, 0.3]) * (std::f64::consts::PI * t).sin()
        })
        .collect();
    (arm, sigma, straight, detour)
}

/// Under S a step of largest joint motion `m` runs in `n = ⌈m / tick⌉` ticks of gain noise, so
/// its joint covariance is `κ DΣD / n`: the same step taken at a slower limit (a smaller tick)
/// is less noisy, and one step or the same step in two halves differ only by the rounding of
/// `n`.
#[test]
fn speed_limited_noise_is_the_gain_noise_of_ticks_at_the_limit() {
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let (start, step) = (
        Joints::from([0.1, 1.0, 0.2]),
        Joints::from([0.5, -0.2, 0.1]),
    );
    let path = vec![start, start + step];
    let kappa = 1e-4;
    let model = |tick| NoiseModel::SpeedLimited { kappa, tick };
    let j = arm.jacobian(&(start + step));
    let d = nalgebra::Matrix3::from_diagonal(&step);
    for (tick, ticks) in [(0.125, 4.0), (0.03, 17.0), (1.0, 1.0)] {
        let predicted = predicted_covariance(&arm, &sigma, &path, model(tick)).unwrap();
        let expected = j * (d * sigma.matrix() * d) * j.transpose() * (kappa / ticks);
        assert!((predicted - expected).amax() < 1e-15, "tick {tick}");
    }
    let halves = vec![start, start + step * 0.5, start + step];
    let one = predicted_covariance(&arm, &sigma, &path, model(0.05)).unwrap();
    let two = predicted_covariance(&arm, &sigma, &halves, model(0.05)).unwrap();
    assert!((one - two).amax() < 1e-15 * one.amax().max(1.0) + 1e-18);
    assert_eq!(
        simulate(&arm, &sigma, &path, model(0.0), 10, 1),
        Err(UncertaintyError::InvalidTick { value: 0.0 })
    );
    assert!(matches!(
        simulate(&arm, &sigma, &path, model(f64::NAN), 10, 1),
        Err(UncertaintyError::InvalidTick { .. })
    ));
}

#[test]
fn jitter_is_the_same_for_every_path_to_the_same_configuration() {
    let (arm, sigma, straight, detour) = two_paths();
    let model = NoiseModel::Jitter {
        kappa: 1e-6,
        ticks: 200,
    };
    let a = simulate(&arm, &sigma, &straight, model, 3000, 5).unwrap();
    let b = simulate(&arm, &sigma, &detour, model, 3000, 5).unwrap();
    // Common random numbers: the same streams and the same 200 ticks give the same errors (up
    // to the rounding in the detour's final configuration).
    for (x, y) in a.errors.iter().zip(&b.errors) {
        assert!(
            (0..3).all(|i| (x[i] - y[i]).abs() < 1e-12),
            "{x:?} vs {y:?}"
        );
    }
    let ratio = a.simulated.position_trace() / b.simulated.position_trace();
    assert!((ratio - 1.0).abs() < 1e-9, "{ratio}");
    // Under motion-proportional noise the detour costs more.
    let rate = NoiseModel::RateIndependent { kappa: 1e-6 };
    let a = predicted_covariance(&arm, &sigma, &straight, rate).unwrap();
    let b = predicted_covariance(&arm, &sigma, &detour, rate).unwrap();
    assert!(b.trace() > 1.2 * a.trace());
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let scenario = Scenario::three_link().unwrap();
    let path = covariant_path(&scenario);
    let model = NoiseModel::JointGain {
        kappa: 1e-5,
        ticks: 50,
    };
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| simulate(&scenario.arm, &scenario.sigma, &path, model, 2000, 3).unwrap())
    };
    assert_eq!(run(1).errors, run(3).errors);
}

#[test]
fn bad_input_is_an_error() {
    let arm = PlanarArm::new([1.0, 0.8, 0.6]).unwrap();
    let sigma = Covariance::from_std_devs([1.0, 0.5, 0.25]).unwrap();
    let path = vec![Joints::from([0.1, 1.0, 0.2]), Joints::from([0.2, 1.0, 0.2])];
    let rate = NoiseModel::RateIndependent { kappa: 1e-5 };
    assert_eq!(
        simulate(&arm, &sigma, &path, rate, 0, 1),
        Err(UncertaintyError::NoTrials)
    );
    assert!(matches!(
        simulate(&arm, &sigma, &path, rate.with_kappa(-1.0), 10, 1),
        Err(UncertaintyError::InvalidKappa { .. })
    ));
    assert_eq!(
        simulate(
            &arm,
            &sigma,
            &path,
            NoiseModel::Jitter {
                kappa: 1.0,
                ticks: 0
            },
            10,
            1
        ),
        Err(UncertaintyError::NoTicks)
    );
    assert_eq!(
        simulate(&arm, &sigma, &[], rate, 10, 1),
        Err(UncertaintyError::EmptyPath)
    );
    let broken = vec![path[0], Joints::from([f64::NAN, 0.0, 0.0])];
    assert_eq!(
        simulate(&arm, &sigma, &broken, rate, 10, 1),
        Err(UncertaintyError::NonFinitePath { index: 1 })
    );
}

#[test]
fn comparisons_give_ratios_with_intervals() {
    use covplan::uncertainty::compare_paths;
    let (arm, sigma, straight, detour) = two_paths();
    // The null control: same final configuration, ratio 1 inside its interval.
    let jitter = NoiseModel::Jitter {
        kappa: 1e-6,
        ticks: 100,
    };
    let null = compare_paths(&arm, &sigma, &straight, &detour, jitter, 2000, 100, 9).unwrap();
    assert!(
        null.position_trace.contains(1.0),
        "{:?}",
        null.position_trace
    );
    let [a, b] = null.final_spread;
    assert!((a.position_trace - b.position_trace).abs() < 1e-9);
    assert!((a.heading_variance - b.heading_variance).abs() < 1e-9);
    // Motion-proportional noise: the detour is worse, clearly; under joint-gain noise with equal
    // ticks the pairs share their random numbers, and the prediction lies in the interval.
    let rate = NoiseModel::RateIndependent { kappa: 1e-6 };
    let comparison = compare_paths(&arm, &sigma, &straight, &detour, rate, 2000, 100, 9).unwrap();
    assert!(
        comparison.position_trace.high < 1.0,
        "{:?}",
        comparison.position_trace
    );
    let gain = NoiseModel::JointGain {
        kappa: 1e-6,
        ticks: 100,
    };
    let paired = compare_paths(&arm, &sigma, &straight, &detour, gain, 2000, 100, 9).unwrap();
    let predicted = paired.a.predicted.position_trace() / paired.b.predicted.position_trace();
    assert!(
        paired.position_trace.contains(predicted),
        "predicted {predicted}, simulated {:?}",
        paired.position_trace
    );
    assert!(comparison.position_trace.low <= comparison.position_trace.value);
    assert!(comparison.position_trace.value <= comparison.position_trace.high);
    assert_eq!(
        compare_paths(&arm, &sigma, &straight, &detour, rate, 100, 0, 9).unwrap_err(),
        UncertaintyError::NoResamples
    );
}

#[test]
fn a_plan_must_be_a_chain_of_lattice_edges() {
    use covplan::uncertainty::joint_path;
    let scenario = Scenario::three_link().unwrap();
    let start = scenario.start_joints().unwrap();
    let (lattice, goal) = scenario.lattice().unwrap();
    let nodes = ArmNodes::new(
        scenario.arm,
        scenario.sigma,
        lattice.clone(),
        IkPolicy::Canonical { reference: start },
        covplan::kinematics::IkSettings::default(),
    )
    .unwrap();
    let mut found = plan_with(&nodes, &PlannerSettings::default(), &scenario.start, &goal).unwrap();
    assert_eq!(joint_path(&found, &lattice).unwrap(), found.joints);
    found.cells.remove(3);
    found.joints.remove(3);
    assert_eq!(
        joint_path(&found, &lattice),
        Err(UncertaintyError::NotAChain { index: 2 })
    );
}
