//! The tracking environments: residual mode with zero actions is the
//! built-in law's run, a vector of environments is that many single ones
//! across an autoreset, and the refusals.

use std::sync::atomic::AtomicBool;

use auvtrack_sim::montecarlo::scenario_with_values;
use auvtrack_sim::tracking_env::{
    EnvConfig, EnvError, TrackingEnv, TrackingEnvs, observation_components,
};
use auvtrack_sim::{ControllerKind, MetricsRecorder, Scenario};

fn short(name: &str, duration: f64) -> Scenario {
    let s = Scenario::load(name).expect("a built-in scenario");
    scenario_with_values(
        &s,
        &[
            ("simulation.duration", duration),
            ("metrics.steady_after", duration / 2.0),
            ("metrics.observer_after", 0.0),
        ],
    )
    .expect("valid values")
}

fn bits(m: &auvtrack_sim::Metrics) -> Vec<(&'static str, u64)> {
    m.entries()
        .iter()
        .map(|(n, v)| (*n, v.as_f64().to_bits()))
        .collect()
}

#[test]
fn zero_residual_actions_are_the_built_in_run() {
    for name in ["paper", "remus100-helix"] {
        let s = short(name, 2.0);
        let config = EnvConfig {
            base: Some(ControllerKind::Adrc),
            ..EnvConfig::default()
        };
        let mut env = TrackingEnv::new(&s, &config).unwrap();
        env.reset(Some(3)).unwrap();
        let drawn = s.draw(3, 0).unwrap();
        let mut metrics = MetricsRecorder::for_scenario(&drawn);
        let run = auvtrack_sim::run(
            &drawn,
            ControllerKind::Adrc,
            &mut [&mut metrics],
            &AtomicBool::new(false),
        )
        .unwrap();
        let mut steps = 0;
        loop {
            let t = env.step(&[0.0; 3]).unwrap();
            steps += 1;
            if t.terminated || t.truncated {
                assert!(t.truncated, "{name}: the run finishes");
                break;
            }
        }
        assert_eq!(steps, run.samples, "{name}");
        let outcome = env.outcome().unwrap();
        assert_eq!(outcome.last_state, run.last_state, "{name}");
        assert_eq!(outcome.end, run.end, "{name}");
        assert_eq!(
            bits(&env.metrics().unwrap()),
            bits(&metrics.metrics()),
            "{name}"
        );
    }
}

#[test]
fn a_vector_of_envs_is_that_many_single_envs_across_an_autoreset() {
    let s = short("paper-mc", 0.3);
    let config = EnvConfig::default();
    let n = 3;
    let width = observation_components(s.vehicle.kind).len();
    let mut vector = TrackingEnvs::new(&s, &config, n).unwrap();
    vector.reset(Some(10)).unwrap();
    let mut singles: Vec<TrackingEnv> = (0..n)
        .map(|i| {
            let mut e = TrackingEnv::new(&s, &config).unwrap();
            e.reset(Some(10 + i as u64)).unwrap();
            e
        })
        .collect();
    let (mut obs, mut one) = (vec![0.0; n * width], vec![0.0; width]);
    let (mut rewards, mut term, mut trunc) = (vec![0.0; n], vec![false; n], vec![false; n]);
    let mut ended = vec![false; n];
    let mut resets = 0;
    for k in 0..80 {
        let actions: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let x = ((k * 7 + i * 3) % 11) as f64 / 5.0 - 1.0;
                [x, -x * 0.5, 0.25]
            })
            .collect();
        vector
            .step(&actions, &mut obs, &mut rewards, &mut term, &mut trunc)
            .unwrap();
        for (i, env) in singles.iter_mut().enumerate() {
            let (reward, t1, t2) = if ended[i] {
                env.reset(None).unwrap();
                resets += 1;
                (0.0, false, false)
            } else {
                let t = env.step(&actions[i]).unwrap();
                (t.reward, t.terminated, t.truncated)
            };
            ended[i] = t1 || t2;
            env.observe(&mut one);
            let row = &obs[i * width..(i + 1) * width];
            assert!(
                row.iter()
                    .zip(&one)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "env {i} at step {k}"
            );
            assert_eq!(
                rewards[i].to_bits(),
                reward.to_bits(),
                "env {i} at step {k}"
            );
            assert_eq!((term[i], trunc[i]), (t1, t2), "env {i} at step {k}");
            if ended[i] {
                let m = env.metrics().unwrap();
                assert_eq!(bits(&vector.envs()[i].metrics().unwrap()), bits(&m));
            }
        }
    }
    assert!(resets >= n, "every env was reset at least once ({resets})");
}

#[test]
fn bad_configurations_are_refused_with_the_reason() {
    let open = Scenario::load("remus100-step").unwrap();
    let e = TrackingEnv::new(&open, &EnvConfig::default())
        .err()
        .unwrap();
    assert!(e.to_string().contains("open loop"), "{e}");
    let paper = Scenario::load("paper").unwrap();
    let e = TrackingEnvs::new(&paper, &EnvConfig::default(), 0)
        .err()
        .unwrap();
    assert!(e.to_string().contains("num_envs = 0"), "{e}");
    for scale in [[1.0, 0.0, 1.0], [1.0, f64::NAN, 1.0], [-1.0, 1.0, 1.0]] {
        let config = EnvConfig {
            base: Some(ControllerKind::Smc),
            residual_scale: Some(scale),
            ..EnvConfig::default()
        };
        let e = TrackingEnv::new(&paper, &config).err().unwrap();
        assert!(e.to_string().contains("residual_scale"), "{e}");
    }
    let mut env = TrackingEnv::new(&paper, &EnvConfig::default()).unwrap();
    assert!(matches!(env.step(&[0.0; 3]), Err(EnvError::ResetNeeded)));
}
