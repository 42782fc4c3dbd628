//! REMUS 100 in scenario-driven runs (docs/remus100.md §10): the open-loop
//! step scenario against the core's RK4 run, the closed loop on the helix,
//! and the validation rules of the vehicle and of open-loop schedules.

use std::sync::atomic::AtomicBool;

use auvtrack_core::remus100::constants::{DELTA_MAX, N_MAX};
use auvtrack_core::remus100::{Remus100, Remus100State, WaterCurrent, step_input};
use auvtrack_sim::scenario::VehicleKind;
use auvtrack_sim::{ControllerKind, EndReason, Frame, Layout, Recorder, Scenario, run};

/// Keeps the full state vector of every sample.
#[derive(Default)]
struct Full {
    names: Vec<String>,
    inputs: Vec<String>,
    rows: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Recorder for Full {
    fn start(&mut self, layout: &Layout<'_>) -> std::io::Result<()> {
        self.names = layout.state.to_vec();
        self.inputs = layout.inputs.to_vec();
        Ok(())
    }
    fn record(&mut self, frame: &Frame) -> std::io::Result<()> {
        self.rows.push((frame.full.clone(), frame.inputs.clone()));
        Ok(())
    }
}

fn builtin(name: &str) -> Scenario {
    Scenario::load(name).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// `remus100-step` through the runner is the core's open-loop step run
/// (docs/remus100.md §5): the same states at every sample, bit for bit,
/// and so the reference figures at 200 s.
#[test]
fn the_step_scenario_is_the_core_step_run() {
    let scenario = builtin("remus100-step");
    let mut full = Full::default();
    let outcome = run(
        &scenario,
        ControllerKind::OpenLoop,
        &mut [&mut full],
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(outcome.end, EndReason::Finished);
    assert_eq!(full.names, Remus100State::FIELDS.to_vec());
    assert_eq!(full.inputs, ["delta_r_cmd", "delta_s_cmd", "n_cmd"]);
    assert_eq!(full.rows.len(), 20_001);
    let vehicle = Remus100::new();
    let mut s = Remus100State::default();
    for (k, (row, input)) in full.rows.iter().enumerate() {
        let t = k as f64 * 0.01;
        assert_eq!(row.as_slice(), s.to_array().as_slice(), "state at k = {k}");
        assert_eq!(
            input.as_slice(),
            step_input(t).as_slice(),
            "command at k = {k}"
        );
        s = vehicle.rk4_step(&s, &step_input(t), &WaterCurrent::default(), 0.01);
    }
    let last = &full.rows[20_000].0;
    // The reference figures (docs/remus100.md §5), to the printed digits.
    for (got, want, half_unit) in [
        (last[0], 257.66, 0.005),
        (last[1], 17.64, 0.005),
        (last[2], -39.55, 0.005),
        (last[3].to_degrees(), 1.019, 0.0005),
        (last[5].to_degrees(), 366.3, 0.05),
        (last[6], 2.55364, 0.000005),
    ] {
        assert!((got - want).abs() <= half_unit, "{got} vs {want}");
    }
}

/// Both controllers fly the helix to the end, inside the barrier, with the
/// fins inside their box and a small heel.
#[test]
fn adrc_and_smc_fly_the_helix() {
    let scenario = builtin("remus100-helix");
    assert_eq!(scenario.vehicle.kind, VehicleKind::Remus100);
    for kind in ControllerKind::BOTH {
        let mut full = Full::default();
        let mut metrics = auvtrack_sim::MetricsRecorder::for_scenario(&scenario);
        let outcome = run(
            &scenario,
            kind,
            &mut [&mut full, &mut metrics],
            &AtomicBool::new(false),
        )
        .unwrap();
        assert_eq!(
            outcome.end,
            EndReason::Finished,
            "{kind:?}: {}",
            outcome.detail
        );
        let m = metrics.metrics();
        assert!(m.max_norm_over_kb < 1.0, "{kind:?}: {}", m.max_norm_over_kb);
        assert!(m.rmse_norm < 0.5, "{kind:?}: RMSE {}", m.rmse_norm);
        let limit = 15f64.to_radians();
        for (row, input) in &full.rows {
            assert!(row.iter().all(|x| x.is_finite()));
            assert!(row[3].abs() < 5f64.to_radians(), "{kind:?}: φ = {}", row[3]);
            assert!(input[0].abs() <= limit && input[1].abs() <= limit);
            assert!((0.0..=1525.0).contains(&input[2]));
        }
    }
}

/// Every problem names its key, and the rule says why.
fn problems(toml: &str) -> Vec<(String, String)> {
    match Scenario::from_toml(toml, "test.toml") {
        Ok(_) => Vec::new(),
        Err(auvtrack_sim::ScenarioError::Invalid { problems, .. }) => problems
            .into_iter()
            .map(|p| (p.key.clone(), format!("{} {}", p.value, p.reason)))
            .collect(),
        Err(e) => panic!("not a validation error: {e}"),
    }
}

const REMUS: &str = "[vehicle]\nkind = \"remus100\"\n";

fn has(problems: &[(String, String)], key: &str, words: &str) -> bool {
    problems
        .iter()
        .any(|(k, text)| k == key && text.contains(words))
}

#[test]
fn remus_refuses_what_it_does_not_model() {
    assert!(problems(REMUS).is_empty(), "{:?}", problems(REMUS));
    let p = problems(&format!(
        "{REMUS}[current.speed]\nmean = 0.2\namplitude = 0.05\n[current.vertical]\nmean = 0.01\n[actuators.tau_r]\nlimit = 1.0\n[initial]\ndelta_r = 0.5\nn = 2000.0\n"
    ));
    // REMUS takes the whole current model: time-varying terms and w_c.
    assert!(!p.iter().any(|(k, _)| k.starts_with("current.")), "{p:?}");
    assert!(has(&p, "actuators.tau_r", "refused"), "{p:?}");
    assert!(has(&p, "initial.delta_r", "fin box"), "{p:?}");
    assert!(has(&p, "initial.n", "propeller box"), "{p:?}");
    // A changed [model] is refused.
    let p = problems(&format!("{REMUS}[model.true_factors]\nm11 = 1.2\n"));
    assert!(has(&p, "model", "wl2"), "{p:?}");
}

#[test]
fn a_remus_file_without_disturbance_has_none_and_a_forced_one_gets_one_message() {
    let s = Scenario::from_toml(REMUS, "test.toml").unwrap();
    assert_eq!(s.disturbance, auvtrack_core::ExternalDisturbance::none());
    // A partial table is read over no disturbance, not over the paper's.
    let s = Scenario::from_toml(
        &format!("{REMUS}[disturbance.u]\nterms = []\n"),
        "test.toml",
    )
    .unwrap();
    assert_eq!(s.disturbance, auvtrack_core::ExternalDisturbance::none());
    // A WL-II file without the table keeps the paper's.
    let wl2 = Scenario::from_toml("", "test.toml").unwrap();
    assert_eq!(
        wl2.disturbance,
        auvtrack_core::ExternalDisturbance::default()
    );
    let p = problems(&format!(
        "{REMUS}[disturbance]\nu = {{ offset = 5.0 }}\nr = {{ terms = [{{ amplitude = 1.0, omega = 0.1, kind = \"sin\" }}] }}\n"
    ));
    assert_eq!(p.len(), 1, "one message: {p:?}");
    assert!(has(&p, "disturbance", "channel u, r"), "{p:?}");
    assert!(has(&p, "disturbance", "no external forces"), "{p:?}");
    assert!(has(&p, "disturbance", "omit [disturbance]"), "{p:?}");
}

#[test]
fn wl2_refuses_the_remus_keys() {
    let p = problems("[initial]\nphi = 0.1\ndelta_s = 0.1\n[vehicle]\nnominal_speed = 2.0\n");
    assert!(has(&p, "initial.phi", "remus100"), "{p:?}");
    assert!(has(&p, "initial.delta_s", "remus100"), "{p:?}");
    assert!(has(&p, "vehicle.nominal_speed", "remus100"), "{p:?}");
}

#[test]
fn open_loop_schedules_are_checked() {
    let p = problems(
        "[controller]\nkind = \"open_loop\"\nschedule = [{ t = 1.0, tau_u = 1.0, tau_q = 0.0, tau_r = 0.0 }, { t = 0.5, tau_u = 2.0, tau_q = 0.0, delta_r = 0.1 }]\n",
    );
    assert!(has(&p, "controller.schedule[1].t", "time order"), "{p:?}");
    assert!(has(&p, "controller.schedule[1].tau_r", "missing"), "{p:?}");
    assert!(
        has(
            &p,
            "controller.schedule[1].delta_r",
            "tau_u, tau_q, tau_r only"
        ),
        "{p:?}"
    );
    let p = problems(&format!(
        "{REMUS}[controller]\nkind = \"open_loop\"\nschedule = [{{ t = 0.0, tau_u = 1.0, delta_r = 0.0, delta_s = 0.0 }}]\n"
    ));
    assert!(has(&p, "controller.schedule[0].n", "missing"), "{p:?}");
    assert!(
        has(
            &p,
            "controller.schedule[0].tau_u",
            "delta_r, delta_s, n only"
        ),
        "{p:?}"
    );
    let p = problems("[controller]\nkind = \"open_loop\"\n");
    assert!(has(&p, "controller.schedule", "at least one row"), "{p:?}");
    let p =
        problems("[controller]\nschedule = [{ t = 0.0, tau_u = 1.0, tau_q = 0.0, tau_r = 0.0 }]\n");
    assert!(has(&p, "controller.schedule", "open_loop"), "{p:?}");
    // The barrier rule does not apply to an open-loop run: 30 m off is fine.
    let far = "[controller]\nkind = \"open_loop\"\nschedule = [{ t = 0.0, tau_u = 100.0, tau_q = 0.0, tau_r = 0.0 }]\n[initial]\nx = 30.0\n";
    assert!(problems(far).is_empty(), "{:?}", problems(far));
    assert!(has(
        &problems("[initial]\nx = 30.0\n"),
        "initial",
        "barrier"
    ));
}

/// A WL-II open-loop run applies its rows from the first sample at or after their t.
#[test]
fn a_wl2_open_loop_run_applies_its_rows() {
    let s = Scenario::from_toml(
        "[simulation]\nduration = 2.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0\n[controller]\nkind = \"open_loop\"\nschedule = [{ t = 0.0, tau_u = 100.0, tau_q = 0.0, tau_r = 0.0 }, { t = 1.005, tau_u = -50.0, tau_q = 1.0, tau_r = 2.0 }]\n",
        "t.toml",
    )
    .unwrap();
    struct Applied(Vec<(f64, f64)>);
    impl Recorder for Applied {
        fn record(&mut self, f: &Frame) -> std::io::Result<()> {
            self.0.push((f.t, f.applied.tau_u));
            Ok(())
        }
    }
    let mut rec = Applied(Vec::new());
    run(
        &s,
        ControllerKind::OpenLoop,
        &mut [&mut rec],
        &AtomicBool::new(false),
    )
    .unwrap();
    for (t, tau_u) in rec.0 {
        assert_eq!(tau_u, if t >= 1.005 { -50.0 } else { 100.0 }, "t = {t}");
    }
    // And a backstepping controller is refused for it.
    assert!(run(&s, ControllerKind::Adrc, &mut [], &AtomicBool::new(false)).is_err());
}

/// The paper scenario's resolved TOML gains no new keys.
#[test]
fn the_paper_scenario_file_is_unchanged() {
    let text = Scenario::default().to_toml();
    for key in [
        "[vehicle]",
        "\nphi =",
        "\np =",
        "delta_r =",
        "schedule",
        "backstepping",
        "nominal_speed",
    ] {
        assert!(!text.contains(key), "`{key}` in\n{text}");
    }
}

/// REMUS 100's physical parameters (docs/remus100.md §2), written out as
/// `[vehicle.torpedo]` keys (fin_limit = 15° = 0.2617993877991494 rad).
const REMUS_TORPEDO: &str = "
[vehicle.torpedo]
length = 1.6
diameter = 0.19
z_g = 0.02
cd_hull = 0.42
fin_x = -0.8
fin_area = 0.00665
cl_delta_r = 0.5
cl_delta_s = 0.7
t_surge = 20.0
t_sway = 20.0
t_yaw = 1.0
zeta_roll = 0.3
zeta_pitch = 0.8
fin_limit = 0.2617993877991494
rpm_limit = 1525.0
fin_time_constant = 0.1
rpm_time_constant = 1.0
prop_diameter = 0.14
thrust_deduction = 0.1
wake_factor = 0.944
ja_max = 0.6632
kt_0 = 0.4566
kt_max = 0.1798
kq_0 = 0.07
kq_max = 0.0312
";

/// Every full state and input of a run of `scenario` with `kind`.
fn trace(scenario: &Scenario, kind: ControllerKind) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut full = Full::default();
    run(scenario, kind, &mut [&mut full], &AtomicBool::new(false)).unwrap();
    full.rows
}

#[test]
fn the_torpedo_keys_with_remus_values_reproduce_remus100_helix_bit_for_bit() {
    let text = include_str!("../../../scenarios/remus100-helix.toml");
    // The keys go into the [vehicle] table of the file.
    let written = text.replacen(
        "nominal_speed = 1.5",
        &format!("nominal_speed = 1.5\n{REMUS_TORPEDO}"),
        1,
    );
    assert_ne!(written, text);
    let explicit = Scenario::from_toml(&written, "explicit.toml").unwrap();
    let builtin = builtin("remus100-helix");
    assert_eq!(explicit.vehicle, builtin.vehicle);
    for kind in ControllerKind::BOTH {
        let (a, b) = (trace(&explicit, kind), trace(&builtin, kind));
        assert_eq!(a.len(), b.len());
        for ((sa, ia), (sb, ib)) in a.iter().zip(&b) {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(sa), bits(sb), "{kind:?}");
            assert_eq!(bits(ia), bits(ib), "{kind:?}");
        }
    }
}

#[test]
fn bad_torpedo_geometry_is_refused_with_the_key_named() {
    for (table, key, words) in [
        ("length = -1.0", "vehicle.torpedo.length", "positive"),
        ("diameter = 0.0", "vehicle.torpedo.diameter", "positive"),
        ("diameter = 2.0", "vehicle.torpedo.diameter", "length"),
        ("fin_x = 0.3", "vehicle.torpedo.fin_x", "behind the centre"),
        ("fin_x = -0.9", "vehicle.torpedo.fin_x", "on the hull"),
        ("fin_area = -0.01", "vehicle.torpedo.fin_area", "positive"),
        (
            "prop_diameter = 0.3",
            "vehicle.torpedo.prop_diameter",
            "diameter",
        ),
        ("fin_limit = 2.0", "vehicle.torpedo.fin_limit", "π/2"),
        (
            "thrust_deduction = 1.0",
            "vehicle.torpedo.thrust_deduction",
            "0 ≤ t < 1",
        ),
        (
            "rpm_time_constant = 0.0",
            "vehicle.torpedo.rpm_time_constant",
            "positive",
        ),
    ] {
        let p = problems(&format!("{REMUS}[vehicle.torpedo]\n{table}\n"));
        assert!(has(&p, key, words), "{table}: {p:?}");
    }
    // An unknown key says so; the WL-II takes none of them.
    assert!(
        Scenario::from_toml(
            &format!("{REMUS}[vehicle.torpedo]\nlenght = 2.0\n"),
            "t.toml"
        )
        .is_err()
    );
    let p = problems("[vehicle.torpedo]\nlength = 2.0\n");
    assert!(has(&p, "vehicle.torpedo", "remus100"), "{p:?}");
}

/// An actuator lag much shorter than the plant step makes the RK4
/// integration of the lag unstable (docs/remus100.md §5): h/T above 2 is
/// refused, naming the key, the value, the plant step and the bound.
#[test]
fn a_lag_too_short_for_the_plant_step_is_refused() {
    for (table, key) in [
        (
            "rpm_time_constant = 0.003",
            "vehicle.torpedo.rpm_time_constant",
        ),
        (
            "fin_time_constant = 1e-9",
            "vehicle.torpedo.fin_time_constant",
        ),
        (
            "fin_time_constant = 0.0049",
            "vehicle.torpedo.fin_time_constant",
        ),
    ] {
        let p = problems(&format!("{REMUS}[vehicle.torpedo]\n{table}\n"));
        assert_eq!(p.len(), 1, "{table}: {p:?}");
        for words in [
            "simulation.step / simulation.substeps = 0.01 / 1 = 0.01 s",
            "≤ 2",
            "2.785",
        ] {
            assert!(has(&p, key, words), "{table}: {p:?}");
        }
    }
    // The bound itself, and substeps that bring the plant step under it.
    for toml in [
        "[vehicle.torpedo]\nfin_time_constant = 0.005\n",
        "[vehicle.torpedo]\nrpm_time_constant = 0.003\n[simulation]\nsubsteps = 2\n",
    ] {
        let p = problems(&format!("{REMUS}{toml}"));
        assert!(p.is_empty(), "{toml}: {p:?}");
    }
    let p = problems(&format!(
        "{REMUS}[vehicle.torpedo]\nrpm_time_constant = 0.003\n[simulation]\nstep = 0.05\n"
    ));
    assert!(
        has(&p, "vehicle.torpedo.rpm_time_constant", "substeps ≥ 9"),
        "{p:?}"
    );
}

#[test]
fn the_larger_torpedo_flies_its_helix() {
    let scenario = builtin("torpedo-large-helix");
    assert_eq!(scenario.vehicle.torpedo.length, 2.0);
    // The mass follows the displaced volume: 1.25³ times REMUS 100's.
    let (big, remus) = (scenario.remus100(), Remus100::new());
    let ratio = big.constants().m / remus.constants().m;
    assert!((ratio - 1.953125).abs() < 1e-12, "{ratio}");
    let mut metrics = auvtrack_sim::MetricsRecorder::for_scenario(&scenario);
    let outcome = run(
        &scenario,
        ControllerKind::Adrc,
        &mut [&mut metrics],
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(outcome.end, EndReason::Finished, "{}", outcome.detail);
    assert!(
        metrics.metrics().rmse_norm < 0.5,
        "{}",
        metrics.metrics().rmse_norm
    );
}

/// An actuator-level controller ([`Controller::plant_inputs`]): the
/// (δ_r, δ_s, n) of the last schedule row at or before t, τ = 0.
struct Replay {
    rows: Vec<(f64, [f64; 3])>,
    now: [f64; 3],
}

impl auvtrack_core::Controller for Replay {
    fn name(&self) -> &str {
        "replay"
    }
    fn step(
        &mut self,
        t: f64,
        _measured: &auvtrack_core::State,
        _full: &[f64],
        _tracking: &auvtrack_core::Tracking,
    ) -> auvtrack_core::Command {
        self.now = self.rows.iter().rev().find(|(t0, _)| t >= *t0).unwrap().1;
        auvtrack_core::Command::default()
    }
    fn observe(&mut self, _applied: &auvtrack_core::Command) {}
    fn plant_inputs(&self) -> Option<[f64; 3]> {
        Some(self.now)
    }
}

#[test]
fn an_actuator_level_controller_replays_the_step_schedule_bit_for_bit() {
    let open_loop = builtin("remus100-step");
    let mut reference = Full::default();
    run(
        &open_loop,
        ControllerKind::OpenLoop,
        &mut [&mut reference],
        &AtomicBool::new(false),
    )
    .unwrap();
    let rows = open_loop
        .controller
        .schedule
        .iter()
        .map(|row| (row.t, row.actuators()))
        .collect();
    let mut closed = open_loop.clone();
    closed.controller.kind = auvtrack_sim::scenario::ControllerMode::Backstepping;
    closed.controller.schedule.clear();
    let controller = Replay {
        rows,
        now: [0.0; 3],
    };
    let mut replayed = Full::default();
    let outcome = auvtrack_sim::ScenarioSimulation::new(&closed, controller)
        .run(&mut [&mut replayed], &AtomicBool::new(false))
        .unwrap();
    assert_eq!(outcome.end, EndReason::Finished);
    assert_eq!(reference.names, replayed.names);
    assert_eq!(reference.rows.len(), replayed.rows.len());
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for ((sa, ia), (sb, ib)) in reference.rows.iter().zip(&replayed.rows) {
        assert_eq!(bits(sa), bits(sb));
        assert_eq!(bits(ia), bits(ib));
    }
}

#[test]
fn the_thrust_deduction_rule_is_its_own() {
    let with = |t: &str| {
        Scenario::from_toml(
            &format!("[vehicle]\nkind = \"remus100\"\n[vehicle.torpedo]\nthrust_deduction = {t}\n"),
            "t.toml",
        )
    };
    for t in ["1.0", "1.5"] {
        let e = with(t).unwrap_err().to_string();
        assert!(
            e.contains("vehicle.torpedo.thrust_deduction") && e.contains("0 ≤ t < 1"),
            "{e}"
        );
        assert!(
            !e.contains("asin") && !e.contains("strictly between"),
            "{e}"
        );
    }
    with("0.0").expect("t = 0 is allowed");
}

/// Commands beyond the actuators' box (a 10 rad rudder, 1e6 rpm, then
/// −10 rad and −2000 rpm): the recorded actuator states, the `delta_r`,
/// `delta_s`, `n` columns, never leave ±fin_limit, ±rpm_limit and sit at
/// the stop once they reach it (docs/remus100.md §5), while the commands
/// are recorded as given.
#[test]
fn the_recorded_actuator_states_stay_inside_their_box() {
    let text = include_str!("../../../scenarios/remus100-step.toml");
    let start = text.find("schedule = [").unwrap();
    let end = start + text[start..].find("]\n").unwrap() + 2;
    let rows = "schedule = [{ t = 0.0, delta_r = 10.0, delta_s = -10.0, n = 1e6 }, \
                { t = 2.0, delta_r = -10.0, delta_s = 10.0, n = -2000.0 }]\n";
    let written = format!("{}{rows}{}", &text[..start], &text[end..]).replace(
        "duration = 200.0",
        "duration = 6.0\n[metrics]\nsteady_after = 1.0\nobserver_after = 1.0",
    );
    let scenario = Scenario::from_toml(&written, "beyond.toml").unwrap();
    let mut full = Full::default();
    let outcome = run(
        &scenario,
        ControllerKind::OpenLoop,
        &mut [&mut full],
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(outcome.end, EndReason::Finished);
    let (fin, rpm) = (DELTA_MAX, N_MAX);
    let mut at_stop = [false; 3];
    for (row, input) in &full.rows {
        let state = &row[12..15];
        assert!(state[0].abs() <= fin && state[1].abs() <= fin, "{state:?}");
        assert!(state[2].abs() <= rpm, "{state:?}");
        for (i, limit) in [fin, fin, rpm].into_iter().enumerate() {
            at_stop[i] |= state[i].abs() == limit;
        }
        assert!(input[0].abs() == 10.0 && input[2].abs() >= 2000.0);
    }
    assert_eq!(at_stop, [true; 3]);
    let last = &full.rows.last().unwrap().0;
    assert_eq!(last[12..15], [-fin, fin, -rpm]);
}
