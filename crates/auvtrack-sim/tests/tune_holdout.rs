//! The tuner's answer holds on draws it never saw: tuned as a new user
//! would (`paper-mc`, k2 and k3, 16 runs, budget 48, seed 5), the values
//! `best.toml` receives finish at least as many of 200 runs of an unseen
//! seed as the starting values.
//!
//! About 1,300 runs of 150 s: run it in release,
//! `cargo test --release -p auvtrack-sim --test tune_holdout -- --ignored`.

use std::sync::atomic::AtomicBool;

use auvtrack_sim::tune::{Objective, TuneSettings, TunedKey, Tuner, written_values};
use auvtrack_sim::{ControllerKind, Scenario};

#[test]
#[ignore = "about 1,300 paper runs: run in release"]
fn the_written_values_finish_as_many_unseen_runs_as_the_start() {
    let scenario = Scenario::load("paper-mc").unwrap();
    let keys: Vec<TunedKey> = [
        "controller.gains.k2=0.05..1.5",
        "controller.gains.k3=0.05..1.5",
    ]
    .iter()
    .map(|k| k.parse().unwrap())
    .collect();
    let tuner = Tuner::new(
        &scenario,
        TuneSettings {
            keys,
            runs: 16,
            seed: 5,
            budget: 48,
            controller: ControllerKind::Adrc,
            objective: Objective::RobustRmse,
            effort_weight: 0.0,
            saturation_weight: 0.0,
            jobs: 0,
            duration: None,
        },
    )
    .unwrap();
    let never = AtomicBool::new(false);
    let outcome = tuner.run(&never, &mut |_, _| {}).unwrap();
    let validation = tuner.validate(&outcome, &never).unwrap().unwrap();
    assert!(validation.runs >= 200);
    let written = written_values(&outcome, Some(&validation)).to_vec();
    // An unseen seed (neither the tuning's 5, the re-evaluation's 7 nor the
    // validation's 6), 200 runs at the full duration.
    let unseen = tuner
        .evaluate_runs(&written, 1000, 200, &never)
        .unwrap()
        .unwrap();
    let start = tuner
        .evaluate_runs(tuner.start(), 1000, 200, &never)
        .unwrap()
        .unwrap();
    eprintln!(
        "written {:?} ({:?}): {}/200 finished; start {:?}: {}/200; validation chosen {}/{} vs start {}/{}",
        written,
        validation.written,
        unseen.finished,
        tuner.start(),
        start.finished,
        validation.best.finished,
        validation.runs,
        validation.start.finished,
        validation.runs
    );
    assert!(
        unseen.finished >= start.finished,
        "written {} < start {}",
        unseen.finished,
        start.finished
    );
}
