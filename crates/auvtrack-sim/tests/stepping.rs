//! The stepped simulation: stepping a scenario to its end is its run, bit
//! for bit; replayed commands reproduce a run; the refusals; and a drawn
//! scenario run alone is its campaign's row.

use std::sync::atomic::AtomicBool;

use auvtrack_core::{Command, PlantInputs};
use auvtrack_sim::montecarlo::{Campaign, Entrant, Plan, Shard, execute, scenario_with_values};
use auvtrack_sim::record::{ColumnRecorder, Columns, CsvRecorder};
use auvtrack_sim::runner::{builtin_controller, scenario_simulation};
use auvtrack_sim::{
    ControllerKind, EndReason, MetricsRecorder, Outcome, Recorder, Scenario, ScenarioSimulation,
    StepError, StepInput,
};

fn scenario(name: &str, values: &[(&str, f64)]) -> Scenario {
    let s = Scenario::load(name).expect("a built-in scenario");
    scenario_with_values(&s, values).expect("valid values")
}

/// The built-in scenario `name` cut to `duration` seconds (metric windows
/// within it), with `values` set.
fn short(name: &str, duration: f64, values: &[(&str, f64)]) -> Scenario {
    let mut all = vec![
        ("simulation.duration", duration),
        ("metrics.steady_after", duration / 2.0),
        ("metrics.observer_after", 0.0),
    ];
    all.extend_from_slice(values);
    scenario(name, &all)
}

/// What a run leaves: its CSV bytes, its columns, its metrics (as bits)
/// and its outcome without the wall time.
struct Record {
    csv: Vec<u8>,
    columns: Columns,
    metrics: Vec<(&'static str, u64)>,
    outcome: Outcome,
}

fn metric_bits(m: &MetricsRecorder) -> Vec<(&'static str, u64)> {
    m.metrics()
        .entries()
        .iter()
        .map(|(name, v)| (*name, v.as_f64().to_bits()))
        .collect()
}

/// Run or step `scenario`: `drive` gets the fresh recorders.
fn record(
    scenario: &Scenario,
    tag: &str,
    drive: impl FnOnce(&mut [&mut dyn Recorder]) -> Outcome,
) -> Record {
    let dir = std::env::temp_dir().join(format!("auvtrack-stepping-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.csv");
    let mut csv = CsvRecorder::for_scenario(&path, scenario).unwrap();
    let mut columns = ColumnRecorder::for_scenario(scenario);
    let mut metrics = MetricsRecorder::for_scenario(scenario);
    let outcome = drive(&mut [&mut csv, &mut columns, &mut metrics]);
    drop(csv);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    Record {
        csv: bytes,
        columns: columns.columns,
        metrics: metric_bits(&metrics),
        outcome: Outcome {
            wall_seconds: 0.0,
            ..outcome
        },
    }
}

fn ran(scenario: &Scenario, kind: ControllerKind, tag: &str) -> Record {
    record(scenario, tag, |recorders| {
        auvtrack_sim::run(scenario, kind, recorders, &AtomicBool::new(false))
            .unwrap()
            .outcome
    })
}

/// Step `sim` to its end with `input(sample)`, checking the present
/// sample's time after each step.
fn step_to_end(
    sim: &mut ScenarioSimulation,
    recorders: &mut [&mut dyn Recorder],
    mut input: impl FnMut(u64) -> StepInput,
) -> Outcome {
    sim.start(recorders).unwrap();
    let h = sim.h();
    let mut n = 0;
    while !sim.is_done() {
        sim.step(input(n), recorders).unwrap();
        n += 1;
        assert_eq!(sim.sample(), n);
        assert_eq!(sim.time(), n as f64 * h);
    }
    sim.finish(recorders).unwrap()
}

fn stepped(scenario: &Scenario, kind: ControllerKind, tag: &str) -> Record {
    record(scenario, tag, |recorders| {
        let mut sim = scenario_simulation(scenario, Some(kind)).unwrap();
        step_to_end(&mut sim, recorders, |_| StepInput::Controller)
    })
}

fn assert_same(a: &Record, b: &Record, what: &str) {
    assert!(a.csv == b.csv, "{what}: the CSV bytes differ");
    assert_eq!(a.columns.names, b.columns.names, "{what}");
    for (name, (x, y)) in a
        .columns
        .names
        .iter()
        .zip(a.columns.values.iter().zip(&b.columns.values))
    {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(x), bits(y), "{what}: column {name}");
    }
    assert_eq!(a.metrics, b.metrics, "{what}: metrics");
    assert_eq!(a.outcome, b.outcome, "{what}: outcome");
}

#[test]
fn stepping_to_the_end_is_the_run_bit_for_bit() {
    let cases = [
        (
            "paper",
            ControllerKind::Adrc,
            vec![("simulation.duration", 40.0)],
        ),
        (
            "paper",
            ControllerKind::Smc,
            vec![("simulation.duration", 40.0)],
        ),
        (
            "sensor-noise",
            ControllerKind::Adrc,
            vec![("simulation.duration", 40.0)],
        ),
        (
            "saturation",
            ControllerKind::Adrc,
            vec![("simulation.duration", 40.0)],
        ),
        (
            "remus100-helix",
            ControllerKind::Adrc,
            vec![("simulation.duration", 40.0)],
        ),
        ("remus100-step", ControllerKind::OpenLoop, vec![]),
        // Ends early: |θ| reaches the pitch limit.
        (
            "paper",
            ControllerKind::Smc,
            vec![("simulation.pitch_limit", 0.5_f64.to_radians())],
        ),
    ];
    for (i, (name, kind, values)) in cases.iter().enumerate() {
        let s = scenario(name, values);
        let what = format!("{name} {}", kind.name());
        let a = ran(&s, *kind, &format!("run{i}"));
        let b = stepped(&s, *kind, &format!("step{i}"));
        assert_same(&a, &b, &what);
        if i == cases.len() - 1 {
            assert!(a.outcome.end.is_early(), "{what}: {:?}", a.outcome.end);
        }
    }
}

#[test]
fn after_n_steps_the_present_sample_is_row_n() {
    let s = short("sensor-noise", 2.0, &[("simulation.decimation", 1.0)]);
    let mut columns = ColumnRecorder::for_scenario(&s);
    let mut sim = scenario_simulation(&s, Some(ControllerKind::Adrc)).unwrap();
    let mut seen = Vec::new();
    {
        let recorders: &mut [&mut dyn Recorder] = &mut [&mut columns];
        sim.start(recorders).unwrap();
        while !sim.is_done() {
            seen.push((
                sim.time(),
                *sim.state(),
                *sim.measured(),
                sim.errors().e,
                sim.barrier_terms().kb,
                sim.reference().p,
            ));
            sim.step(StepInput::Controller, recorders).unwrap();
        }
        sim.finish(recorders).unwrap();
    }
    let c = &columns.columns;
    let col = |n: &str| c.get(n).unwrap();
    assert_eq!(seen.len(), col("t").len());
    for (k, (t, state, measured, e, kb, p)) in seen.iter().enumerate() {
        assert_eq!(*t, col("t")[k]);
        assert_eq!(
            state.to_array()[..],
            auvtrack_core::State::FIELDS.map(|f| col(f)[k])[..]
        );
        assert_eq!(*e, [col("xe")[k], col("ye")[k], col("ze")[k]]);
        assert_eq!(*kb, col("kb")[k]);
        assert_eq!(*p, [col("xd")[k], col("yd")[k], col("zd")[k]]);
        assert_ne!(measured, state, "noisy sensors");
    }
    assert_eq!(sim.end(), Some(EndReason::Finished));
    assert!(sim.end_detail().is_some_and(str::is_empty));
}

/// Replaying a run's commanded inputs, with no controller, reproduces every
/// column the loop writes (the plant sees exactly the command; the
/// controller's own channels are not there).
#[test]
fn replayed_commands_reproduce_the_run() {
    for name in ["paper", "saturation", "remus100-helix"] {
        let s = short(name, 30.0, &[("simulation.decimation", 1.0)]);
        let original = ran(&s, ControllerKind::Adrc, &format!("orig-{name}"));
        let cols = &original.columns;
        let pick = |a: &str, b: &str| cols.get(a).or_else(|| cols.get(b)).unwrap().to_vec();
        let (u, q, r) = (
            pick("tau_u_cmd", "tau_u"),
            pick("tau_q_cmd", "tau_q"),
            pick("tau_r_cmd", "tau_r"),
        );
        let replay = record(&s, &format!("replay-{name}"), |recorders| {
            let mut sim = scenario_simulation(&s, None).unwrap();
            assert!(sim.needs_commands());
            step_to_end(&mut sim, recorders, |k| {
                let k = k as usize;
                StepInput::Command(Command {
                    tau_u: u[k],
                    tau_q: q[k],
                    tau_r: r[k],
                })
            })
        });
        assert_eq!(replay.outcome, original.outcome, "{name}");
        for (n, values) in replay.columns.names.iter().zip(&replay.columns.values) {
            let theirs = cols
                .get(n)
                .unwrap_or_else(|| panic!("{name}: no column {n}"));
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(values), bits(theirs), "{name}: column {n}");
        }
        for loop_column in ["x", "xd", "tau_u", "Du", "xe", "kb"] {
            assert!(
                replay.columns.get(loop_column).is_some(),
                "{name}: {loop_column}"
            );
        }
        assert!(cols.get("Du_hat").is_some() && replay.columns.get("Du_hat").is_none());
    }
}

#[test]
fn an_offset_adds_to_the_controller_command() {
    let s = short("paper", 5.0, &[]);
    let zero = record(&s, "offset0", |recorders| {
        let mut sim = scenario_simulation(&s, Some(ControllerKind::Adrc)).unwrap();
        step_to_end(&mut sim, recorders, |_| {
            StepInput::Offset(Command::default())
        })
    });
    assert_same(
        &ran(&s, ControllerKind::Adrc, "offset-run"),
        &zero,
        "zero offset",
    );
    let push = Command {
        tau_u: 50.0,
        ..Command::default()
    };
    let mut columns = ColumnRecorder::for_scenario(&s);
    let mut sim = scenario_simulation(&s, Some(ControllerKind::Adrc)).unwrap();
    let recorders: &mut [&mut dyn Recorder] = &mut [&mut columns];
    sim.start(recorders).unwrap();
    sim.step(StepInput::Offset(push), recorders).unwrap();
    sim.finish(recorders).unwrap();
    let own = zero.columns.get("tau_u").unwrap()[0];
    assert_eq!(columns.columns.get("tau_u").unwrap()[0], own + 50.0);
}

#[test]
fn actuator_level_inputs_replay_an_open_loop_schedule_bit_for_bit() {
    let s = short("remus100-step", 60.0, &[]);
    let rows: Vec<(f64, [f64; 3])> = s
        .controller
        .schedule
        .iter()
        .map(|row| (row.t, row.actuators()))
        .collect();
    let at = |k: u64| {
        let t = k as f64 * s.simulation.step;
        rows.iter()
            .rev()
            .find(|(t0, _)| t >= *t0)
            .map_or([0.0; 3], |r| r.1)
    };
    let replay = record(&s, "inputs-replay", |recorders| {
        let mut sim = scenario_simulation(&s, None).unwrap();
        step_to_end(&mut sim, recorders, |k| {
            StepInput::Inputs(PlantInputs::Replace(at(k)))
        })
    });
    assert_same(
        &ran(&s, ControllerKind::OpenLoop, "inputs-run"),
        &replay,
        "replayed schedule",
    );
}

#[test]
fn an_input_offset_adds_to_the_allocated_inputs() {
    let s = short("remus100-helix", 2.0, &[]);
    let zero = record(&s, "input-offset0", |recorders| {
        let mut sim = scenario_simulation(&s, Some(ControllerKind::Adrc)).unwrap();
        step_to_end(&mut sim, recorders, |_| {
            StepInput::Inputs(PlantInputs::Offset([0.0; 3]))
        })
    });
    assert_same(
        &ran(&s, ControllerKind::Adrc, "input-offset-run"),
        &zero,
        "zero input offset",
    );
    let mut columns = ColumnRecorder::for_scenario(&s);
    let mut sim = scenario_simulation(&s, Some(ControllerKind::Adrc)).unwrap();
    let recorders: &mut [&mut dyn Recorder] = &mut [&mut columns];
    sim.start(recorders).unwrap();
    let push = PlantInputs::Offset([0.01, -0.02, -100.0]);
    sim.step(StepInput::Inputs(push), recorders).unwrap();
    sim.finish(recorders).unwrap();
    for (i, name) in ["delta_r_cmd", "delta_s_cmd", "n_cmd"].iter().enumerate() {
        let own = zero.columns.get(name).unwrap()[0];
        let got = columns.columns.get(name).unwrap()[0];
        assert_eq!(got, own + push.values()[i], "{name}");
    }
}

#[test]
fn refused_steps_leave_the_simulation_unchanged() {
    let s = short("paper", 0.05, &[]);
    let mut metrics = MetricsRecorder::for_scenario(&s);
    let recorders: &mut [&mut dyn Recorder] = &mut [&mut metrics];
    let mut external = scenario_simulation(&s, None).unwrap();
    external.start(recorders).unwrap();
    let before = (*external.state(), external.time());
    for input in [StepInput::Controller, StepInput::Offset(Command::default())] {
        let e = external.step(input, recorders).unwrap_err();
        assert!(matches!(e, StepError::NoController), "{e}");
    }
    let nan = Command {
        tau_q: f64::NAN,
        ..Command::default()
    };
    let e = external
        .step(StepInput::Command(nan), recorders)
        .unwrap_err();
    assert!(
        matches!(
            e,
            StepError::NonFinite {
                what: "command",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("τq = NaN"), "{e}");
    let inputs = StepInput::Inputs(PlantInputs::Replace([0.0; 3]));
    let e = external.step(inputs, recorders).unwrap_err();
    assert!(matches!(e, StepError::NoPlantInputs), "{e}");
    assert_eq!((*external.state(), external.time()), before);
    let remus = short("remus100-helix", 0.05, &[]);
    let mut sim = scenario_simulation(&remus, None).unwrap();
    let mut remus_metrics = MetricsRecorder::for_scenario(&remus);
    let remus_recorders: &mut [&mut dyn Recorder] = &mut [&mut remus_metrics];
    let nan = StepInput::Inputs(PlantInputs::Replace([0.0, f64::NAN, 0.0]));
    let e = sim.step(nan, remus_recorders).unwrap_err();
    assert!(matches!(e, StepError::NonFiniteInputs { .. }), "{e}");
    let offset = StepInput::Inputs(PlantInputs::Offset([0.0; 3]));
    let e = sim.step(offset, remus_recorders).unwrap_err();
    assert!(matches!(e, StepError::NoController), "{e}");
    assert_eq!(sim.sample(), 0);
    // An early finish: the caller stopped it.
    let outcome = external.finish(recorders).unwrap();
    assert_eq!(outcome.end, EndReason::Interrupted);
    assert_eq!(outcome.samples, 0);
    assert_eq!(
        external.finish(recorders).unwrap(),
        outcome,
        "finishes once"
    );
    let e = external
        .step(StepInput::Command(Command::default()), recorders)
        .unwrap_err();
    assert!(
        matches!(
            e,
            StepError::Ended {
                end: EndReason::Interrupted
            }
        ),
        "{e}"
    );

    let mut sim = scenario_simulation(&s, Some(ControllerKind::Smc)).unwrap();
    sim.start(recorders).unwrap();
    while !sim.is_done() {
        sim.step(StepInput::Controller, recorders).unwrap();
    }
    assert_eq!(sim.sample(), 6, "samples 0 … 5 and the present one");
    let e = sim.step(StepInput::Controller, recorders).unwrap_err();
    assert!(
        matches!(
            e,
            StepError::Ended {
                end: EndReason::Finished
            }
        ),
        "{e}"
    );
    assert_eq!(sim.finish(recorders).unwrap().samples, 6);
    assert!(builtin_controller(&s, ControllerKind::OpenLoop).is_err());
}

/// A drawn scenario run alone gives its row of the campaign, for both
/// vehicles, with sensor noise (whose seed depends on the run and the
/// campaign seed).
#[test]
fn a_draw_run_alone_is_its_campaign_row() {
    let noise = [
        ("simulation.duration", 30.0),
        ("sensors.x.sigma", 0.01),
        ("sensors.psi.sigma", 0.002),
        ("sensors.u.bias", 0.01),
    ];
    for name in ["paper-mc", "remus100-mc"] {
        let s = scenario(name, &noise);
        let campaign = Campaign::new(&s).unwrap();
        let seed = 11;
        let plan = Plan {
            seed,
            runs: 3,
            shard: Shard::WHOLE,
            jobs: 1,
            keep_traces: 0,
        };
        let outcome = execute(&campaign, &plan, None, &AtomicBool::new(false), &|| {}).unwrap();
        assert_eq!(outcome.records.len(), 3);
        let mut sensor_seeds = Vec::new();
        for row in &outcome.records {
            let drawn = s.draw(seed, row.run).unwrap();
            assert!(drawn.montecarlo.is_empty());
            sensor_seeds.push(drawn.sensors.seed);
            for c in &row.controllers {
                let Entrant::Builtin(kind) = c.controller else {
                    panic!("a built-in campaign runs built-in controllers")
                };
                let mut metrics = MetricsRecorder::for_scenario(&drawn);
                let alone =
                    auvtrack_sim::run(&drawn, kind, &mut [&mut metrics], &AtomicBool::new(false))
                        .unwrap();
                assert_eq!(alone.end, c.end, "{name} run {}", row.run);
                assert_eq!(alone.end_time, c.end_time);
                let bits: Vec<u64> = metrics
                    .metrics()
                    .entries()
                    .iter()
                    .map(|(_, v)| v.as_f64().to_bits())
                    .collect();
                let theirs: Vec<u64> = c.metrics.iter().map(|v| v.as_f64().to_bits()).collect();
                assert_eq!(bits, theirs, "{name} run {} {}", row.run, kind.name());
            }
        }
        sensor_seeds.dedup();
        assert_eq!(sensor_seeds.len(), 3, "{name}: a noise realisation per run");
        assert_ne!(
            s.draw(seed + 1, 0).unwrap().sensors.seed,
            s.draw(seed, 0).unwrap().sensors.seed
        );
    }
    // Without a [montecarlo] table: the scenario with the run's sensor seed.
    let plain = scenario("sensor-noise", &[]);
    let d = plain.draw(3, 2).unwrap();
    assert_eq!(
        d.sensors.seed,
        auvtrack_sim::montecarlo::sensor_seed(plain.sensors.seed, 3, 2)
    );
    assert_eq!(
        Scenario {
            sensors: plain.sensors,
            ..d
        },
        plain
    );
}

/// The step that ends a run moves on one period, as every step does; the
/// time of the sample that ended it is the outcome's last recorded one.
#[test]
fn the_end_time_is_the_last_recorded_sample() {
    for (values, early) in [
        (vec![], false),
        (vec![("simulation.pitch_limit", 0.5_f64.to_radians())], true),
    ] {
        let s = short("paper", 2.0, &values);
        let mut sim = scenario_simulation(&s, Some(ControllerKind::Smc)).unwrap();
        let mut metrics = MetricsRecorder::for_scenario(&s);
        assert_eq!(sim.end_time(), None);
        while !sim.is_done() {
            sim.step(StepInput::Controller, &mut [&mut metrics])
                .unwrap();
        }
        let ended = sim.end_time().unwrap();
        assert!(
            (sim.time() - sim.h() - ended).abs() < 1e-12,
            "one period past the end: {ended}, {}",
            sim.time()
        );
        let outcome = sim.finish(&mut [&mut metrics]).unwrap();
        assert_eq!(outcome.end.is_early(), early);
        assert_eq!(ended, outcome.end_time);
    }
}
