//! Physical and numerical rules a scenario must satisfy before it runs
//! ([`Scenario::validate`]), and the rules of its `[montecarlo]` table
//! ([`campaign`]).

mod campaign;

use std::f64::consts::TAU;
use std::fmt;

use auvtrack_core::barrier::BarrierBound;
use auvtrack_core::linear::{REMUS100_INPUTS, TAU_NAMES};
use auvtrack_core::{InvalidParameter, Rule};
use auvtrack_core::{State, Trajectory, TrueFactors, VehicleParams};

use crate::actuator::Fault;
use crate::error::Problem;
use crate::keypath::{KeyPath, MAX_LIST_LEN, Segment, magnitude_limit, path_text};
use crate::scenario::{ModelSection, Scenario, TrajectorySpec, VehicleKind, controller_key};
use auvtrack_core::remus100::NOMINAL_CRUISE_SPEED;
use auvtrack_core::remus100::constants::TorpedoParams;

pub use campaign::Parameter;
pub(crate) use campaign::{campaign, read_back, read_back_any, unknown_key};

/// Horizontal reference speed below which ψd counts as undefined \[m/s\].
const MIN_HORIZONTAL_SPEED: f64 = 1e-3;
/// Largest accepted |θ(0)| \[deg\].
const MAX_INITIAL_PITCH_DEG: f64 = 80.0;
/// Most control periods a run may have (duration / step).
const MAX_SAMPLES: f64 = 1e9;
/// Longest scenario name \[bytes\]: its output folders' names
/// (`<name>-mc-shard-K-of-M`) must fit [`crate::folder::MAX_FOLDER_NAME`].
pub const MAX_NAME_BYTES: usize = crate::folder::MAX_FOLDER_NAME - 32;
/// Most plant RK4 steps per control period.
const MAX_SUBSTEPS: u32 = 1000;

impl Scenario {
    /// Every physical and numerical rule the scenario must satisfy before it
    /// is run; all problems are collected, each with its key path.
    pub fn validate(&self) -> Result<(), Vec<Problem>> {
        let mut problems = Vec::new();
        unusable_numbers(self, &mut problems);
        if problems.is_empty() {
            self.validate_finite(true)
        } else {
            Err(problems)
        }
    }

    /// The rules of [`Self::validate`] other than finiteness, for a
    /// scenario already known to hold only finite numbers (a Monte Carlo
    /// draw, checked on its TOML tree before it was read); the trajectory's
    /// rules only with `trajectory` (a draw that keeps a checked scenario's
    /// trajectory and duration keeps their verdict).
    pub(crate) fn validate_finite(&self, trajectory: bool) -> Result<(), Vec<Problem>> {
        let mut problems = Vec::new();
        physical_rules(self, trajectory, &mut problems);
        if problems.is_empty() && !self.montecarlo.is_empty() {
            if let Err(campaign) = campaign(self) {
                problems.extend(campaign);
            }
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems)
        }
    }
}

/// Report every list or table longer than [`MAX_LIST_LEN`], every NaN or
/// infinite number, and every number above its
/// magnitude limit ([`crate::keypath::MAX_MAGNITUDE`], [`crate::keypath::MAX_TIME`]
/// for times), with its key path.
pub(crate) fn unusable_numbers(scenario: &Scenario, problems: &mut Vec<Problem>) {
    match toml::Value::try_from(scenario) {
        Ok(value) => unusable_numbers_in_tree(&value, problems),
        Err(e) => problems.push(Problem::new("", "?", format!("cannot be represented: {e}"))),
    }
}

fn too_long(steps: &[Segment], len: usize) -> Problem {
    Problem::new(
        path_text(steps),
        format!("{len} entries"),
        format!("may hold at most {MAX_LIST_LEN} entries"),
    )
}

/// [`unusable_numbers`] of a scenario already held as a TOML tree (a
/// Monte Carlo draw is one, so it is not serialized again).
pub(crate) fn unusable_numbers_in_tree(tree: &toml::Value, problems: &mut Vec<Problem>) {
    fn walk(value: &toml::Value, steps: &mut Vec<Segment>, problems: &mut Vec<Problem>) {
        match value {
            toml::Value::Float(x) => problems.extend(unusable_number(steps, *x)),
            toml::Value::Table(table) if table.len() > MAX_LIST_LEN => {
                problems.push(too_long(steps, table.len()));
            }
            toml::Value::Array(items) if items.len() > MAX_LIST_LEN => {
                problems.push(too_long(steps, items.len()));
            }
            toml::Value::Table(table) => {
                for (k, v) in table {
                    steps.push(Segment::Key(k.clone()));
                    walk(v, steps, problems);
                    steps.pop();
                }
            }
            toml::Value::Array(items) => {
                for (i, v) in items.iter().enumerate() {
                    steps.push(Segment::Index(i));
                    walk(v, steps, problems);
                    steps.pop();
                }
            }
            _ => {}
        }
    }
    walk(tree, &mut Vec::new(), problems);
}

/// Why the number `x` at `steps` is unusable: NaN or infinite, or above
/// the magnitude limit of its kind of key ([`magnitude_limit`]).
pub(crate) fn unusable_number(steps: &[Segment], x: f64) -> Option<Problem> {
    if !x.is_finite() {
        return Some(Problem::new(path_text(steps), x, "must be a finite number"));
    }
    let limit = magnitude_limit(steps).filter(|l| x.abs() > *l)?;
    Some(Problem::new(
        path_text(steps),
        x,
        format!(
            "must be at most {limit:e} in magnitude (auvtrack's limit for every key of this kind)"
        ),
    ))
}

/// All rules other than finiteness (which is checked first).
pub(crate) fn physical_rules(s: &Scenario, trajectory: bool, problems: &mut Vec<Problem>) {
    let sim = &s.simulation;
    // The key is formatted only for a problem (a campaign validates every
    // draw, nearly always valid).
    let mut positive = |key: fmt::Arguments, value: f64| {
        if value <= 0.0 {
            problems.push(Problem::new(key.to_string(), value, "must be positive"));
        }
    };
    positive(format_args!("simulation.step"), sim.step);
    positive(format_args!("simulation.duration"), sim.duration);
    for (name, value) in VehicleParams::FIELDS.iter().zip(s.model.nominal.to_array()) {
        if *name != "gm" {
            positive(format_args!("model.nominal.{name}"), value);
        }
    }
    for (name, value) in TrueFactors::FIELDS
        .iter()
        .zip(s.model.true_factors.to_array())
    {
        positive(format_args!("model.true_factors.{name}"), value);
    }
    if s.model.nominal.gm < 0.0 {
        problems.push(Problem::new(
            "model.nominal.gm",
            s.model.nominal.gm,
            "must be ≥ 0 (a negative restoring coefficient makes pitch statically unstable)",
        ));
    }
    if sim.substeps == 0 {
        problems.push(Problem::new("simulation.substeps", 0, "must be at least 1"));
    }
    if sim.decimation == 0 {
        problems.push(Problem::new(
            "simulation.decimation",
            0,
            "must be at least 1",
        ));
    }
    let limit = sim.pitch_limit;
    if limit.is_nan() || limit <= 0.0 || limit >= core::f64::consts::FRAC_PI_2 {
        problems.push(Problem::new(
            "simulation.pitch_limit",
            format!("{limit} rad ({}°)", limit.to_degrees()),
            "must lie in (0, π/2) rad, i.e. (0°, 90°) (`pitch_limit_deg` is read into it)",
        ));
    }
    if sim.step > 0.0 && sim.duration > 0.0 && sim.step > sim.duration {
        problems.push(Problem::new(
            "simulation.step",
            sim.step,
            "must not exceed simulation.duration",
        ));
    }
    for (key, value) in [
        ("metrics.steady_after", s.metrics.steady_after),
        ("metrics.observer_after", s.metrics.observer_after),
    ] {
        if value.is_nan() || value < 0.0 || value >= sim.duration {
            problems.push(Problem::new(
                key,
                value,
                format!(
                    "must lie in [0, simulation.duration = {}) so the window holds samples",
                    sim.duration
                ),
            ));
        }
    }
    let config = s.controller_config();
    for p in config
        .problems()
        .into_iter()
        .chain(s.controller.smc.problems())
        .chain(s.controller.alos.and_then(|a| a.problem()))
    {
        let key = controller_key(&p);
        if key == "controller.td.h0" && s.controller.td.h0.is_none() {
            // An omitted h0 is the step: a bad step is reported as such.
            continue;
        }
        let problem = Problem::new(key, p.value, controller_reason(&p));
        if !problems.contains(&problem) {
            problems.push(problem);
        }
    }
    angle_rules(s, problems);
    initial_state_rules(s, problems);
    if trajectory {
        trajectory_rules(s, problems);
    }
    run_size_rules(s, problems);
    actuator_rules(s, problems);
    sensor_rules(s, problems);
    vehicle_rules(s, problems);
    schedule_rules(s, problems);
    current_rules(s, problems);
    path_following_rules(s, problems);
}

/// A first-order change of the current needs a time constant > 0 and a
/// start time ≥ 0.
fn current_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    let c = &s.current;
    for (name, variation) in [
        ("speed", &c.speed),
        ("direction", &c.direction),
        ("vertical", &c.vertical),
    ] {
        let Some(change) = variation.change else {
            continue;
        };
        if change.time_constant.is_nan() || change.time_constant <= 0.0 {
            problems.push(Problem::new(
                format!("current.{name}.change.time_constant"),
                change.time_constant,
                "must be positive",
            ));
        }
        if change.t0.is_nan() || change.t0 < 0.0 {
            problems.push(Problem::new(
                format!("current.{name}.change.t0"),
                change.t0,
                "must be ≥ 0",
            ));
        }
    }
}

/// `[controller.alos]` flies REMUS 100 along a waypoint path
/// (docs/remus100.md §11); its own rules are checked with the controller's.
fn path_following_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    if s.controller.alos.is_none() {
        return;
    }
    if s.vehicle.kind != VehicleKind::Remus100 {
        problems.push(Problem::new(
            "controller.alos",
            "present",
            "the ALOS autopilot commands REMUS 100's fins and propeller: it needs vehicle.kind = \"remus100\"",
        ));
    }
    if !matches!(s.trajectory, TrajectorySpec::Waypoints(_)) {
        problems.push(Problem::new(
            "controller.alos",
            "present",
            "the ALOS autopilot follows the waypoints of trajectory.kind = \"waypoints\" (at least 2)",
        ));
    }
    if s.is_open_loop() {
        problems.push(Problem::new(
            "controller.alos",
            "present",
            "an open-loop scenario runs only its schedule: omit [controller.alos]",
        ));
    }
}

/// The keys of one vehicle are refused for the other; REMUS 100 takes its
/// own actuators and nominal model
/// (docs/remus100.md §10), and its actuator states start inside their box.
fn vehicle_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    let i = &s.initial;
    let remus_initial = [
        ("initial.phi", i.phi),
        ("initial.p", i.p),
        ("initial.delta_r", i.delta_r),
        ("initial.delta_s", i.delta_s),
        ("initial.n", i.n),
    ];
    match s.vehicle.kind {
        VehicleKind::Wl2 => {
            for (key, value) in remus_initial {
                if value != 0.0 {
                    problems.push(Problem::new(
                        key,
                        value,
                        "applies to vehicle.kind = \"remus100\" only (the 5-DOF model has no roll or actuator states); omit it",
                    ));
                }
            }
            if s.vehicle.nominal_speed != NOMINAL_CRUISE_SPEED {
                problems.push(Problem::new(
                    "vehicle.nominal_speed",
                    s.vehicle.nominal_speed,
                    "applies to vehicle.kind = \"remus100\" only (the WL-II controllers use model.nominal); omit it",
                ));
            }
            if s.vehicle.torpedo != TorpedoParams::default() {
                problems.push(Problem::new(
                    "vehicle.torpedo",
                    "not the default",
                    "applies to vehicle.kind = \"remus100\" only (the torpedo vehicle's physical parameters); omit [vehicle.torpedo]",
                ));
            }
        }
        VehicleKind::Remus100 => remus100_rules(s, problems),
    }
}

/// The largest plant step over an actuator lag's time constant, h/T, the
/// scenario accepts (docs/remus100.md §5): one classical RK4 step of the
/// linear lag multiplies the distance to the command by
/// 1 − x + x²/2 − x³/6 + x⁴/24 (x = h/T), which is below 1 in magnitude
/// only for x < 2.785…; beyond it the state runs away from its command
/// (to the actuator's stop). 2 keeps a margin (the factor is 1/3 there).
const MAX_STEP_OVER_LAG: f64 = 2.0;

fn remus100_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    let torpedo = &s.vehicle.torpedo;
    if let Err(p) = torpedo.validate() {
        problems.push(Problem::new(
            format!("vehicle.torpedo.{}", p.key),
            p.value,
            p.rule.to_string(),
        ));
    } else if s.simulation.substeps > 0 && s.simulation.step.is_finite() && s.simulation.step > 0.0
    {
        let sim = &s.simulation;
        let hp = sim.step / f64::from(sim.substeps);
        for (key, t) in [
            ("fin_time_constant", torpedo.fin_time_constant),
            ("rpm_time_constant", torpedo.rpm_time_constant),
        ] {
            if hp / t > MAX_STEP_OVER_LAG {
                problems.push(Problem::new(
                    format!("vehicle.torpedo.{key}"),
                    t,
                    format!(
                        "is too short for the plant step simulation.step / simulation.substeps = {} / {} = {hp} s: \
                         the RK4 integration of the actuator lag is stable only for step / time constant < 2.785 \
                         and the scenario takes step / time constant ≤ {MAX_STEP_OVER_LAG} (here {:.4}); \
                         use a time constant ≥ {} s or simulation.substeps ≥ {}",
                        sim.step,
                        sim.substeps,
                        hp / t,
                        hp / MAX_STEP_OVER_LAG,
                        (sim.step / (MAX_STEP_OVER_LAG * t)).ceil(),
                    ),
                ));
            }
        }
    }
    let c = &s.current;
    if c.speed.mean < 0.0 {
        problems.push(Problem::new(
            "current.speed.mean",
            c.speed.mean,
            "must be ≥ 0 (the direction is current.direction.mean)",
        ));
    }
    for (name, spec) in s.actuators.inputs() {
        if !spec.is_ideal() {
            problems.push(Problem::new(
                format!("actuators.{name}"),
                "a limit, rate limit, lag or fault",
                "REMUS 100 has its own actuators (fins ±15°, 0–1525 rpm, lags 0.1 s and 1 s, docs/remus100.md §6): the [actuators.tau_*] tables are refused for it (actuators.observer_input applies)",
            ));
        }
    }
    let d = &s.disturbance;
    let forced: Vec<&str> = ["u", "v", "w", "q", "r"]
        .into_iter()
        .zip(d.channels())
        .filter(|(_, c)| c.offset != 0.0 || c.terms.iter().any(|t| t.amplitude != 0.0))
        .map(|(name, _)| name)
        .collect();
    if !forced.is_empty() {
        problems.push(Problem::new(
            "disturbance",
            format!("non-zero in channel {}", forced.join(", ")),
            "REMUS 100 takes no external forces (its disturbances are the current and the model mismatch): omit [disturbance], which is none for REMUS 100",
        ));
    }
    if s.model != ModelSection::default() {
        problems.push(Problem::new(
            "model",
            "not the default",
            "applies to vehicle.kind = \"wl2\" only (REMUS 100's controllers use Remus100::nominal_params at vehicle.nominal_speed); omit [model]",
        ));
    }
    let u0 = s.vehicle.nominal_speed;
    if u0 < 0.0 {
        problems.push(Problem::new(
            "vehicle.nominal_speed",
            u0,
            "must be a speed ≥ 0 m/s",
        ));
    }
    let i = &s.initial;
    for (key, value) in [
        ("initial.delta_r", i.delta_r),
        ("initial.delta_s", i.delta_s),
    ] {
        if value.abs() > torpedo.fin_limit {
            problems.push(Problem::new(
                key,
                value,
                format!(
                    "must lie in the fin box ±{} rad (vehicle.torpedo.fin_limit)",
                    torpedo.fin_limit
                ),
            ));
        }
    }
    if i.n.abs() > torpedo.rpm_limit {
        problems.push(Problem::new(
            "initial.n",
            i.n,
            format!(
                "must lie in the propeller box ±{} rpm (vehicle.torpedo.rpm_limit)",
                torpedo.rpm_limit
            ),
        ));
    }
    if i.phi.abs() >= core::f64::consts::FRAC_PI_2 {
        problems.push(Problem::new(
            "initial.phi",
            i.phi,
            "|φ(0)| must be below 90° (π/2 rad)",
        ));
    }
}

/// An open-loop scenario needs a schedule in time order whose rows hold
/// the inputs of its vehicle; a schedule is refused without `kind = "open_loop"`.
fn schedule_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    let schedule = &s.controller.schedule;
    if !s.is_open_loop() {
        if !schedule.is_empty() {
            problems.push(Problem::new(
                "controller.schedule",
                format!("{} rows", schedule.len()),
                "applies to controller.kind = \"open_loop\" only",
            ));
        }
        return;
    }
    if schedule.is_empty() {
        problems.push(Problem::new(
            "controller.schedule",
            "[]",
            "controller.kind = \"open_loop\" needs at least one row, e.g. { t = 0.0, tau_u = 100.0, tau_q = 0.0, tau_r = 0.0 }",
        ));
    }
    if !s.montecarlo.is_empty() {
        problems.push(Problem::new(
            "controller.kind",
            "\"open_loop\"",
            "a [montecarlo] campaign runs the ADRC and the SMC: use controller.kind = \"backstepping\"",
        ));
    }
    let remus = s.vehicle.kind == VehicleKind::Remus100;
    let wanted = if remus { REMUS100_INPUTS } else { TAU_NAMES };
    let vehicle = if remus { "remus100" } else { "wl2" };
    let mut previous: Option<f64> = None;
    for (i, row) in schedule.iter().enumerate() {
        let key = |field: &str| format!("controller.schedule[{i}].{field}");
        if row.t < 0.0 {
            problems.push(Problem::new(key("t"), row.t, "must be ≥ 0"));
        }
        if let Some(p) = previous.filter(|p| row.t <= *p) {
            problems.push(Problem::new(
                key("t"),
                row.t,
                format!("must be after the previous row's t = {p} (rows in time order)"),
            ));
        }
        previous = Some(row.t);
        let tau = TAU_NAMES.into_iter().zip([row.tau_u, row.tau_q, row.tau_r]);
        let fins = REMUS100_INPUTS
            .into_iter()
            .zip([row.delta_r, row.delta_s, row.n]);
        let (own, other): (Vec<_>, Vec<_>) = if remus {
            (fins.collect(), tau.collect())
        } else {
            (tau.collect(), fins.collect())
        };
        for (f, _) in own.into_iter().filter(|(_, v)| v.is_none()) {
            problems.push(Problem::new(
                key(f),
                "missing",
                format!(
                    "every row of a vehicle.kind = \"{vehicle}\" schedule holds {}",
                    wanted.join(", ")
                ),
            ));
        }
        for (f, v) in other {
            if let Some(v) = v {
                problems.push(Problem::new(
                    key(f),
                    v,
                    format!(
                        "a vehicle.kind = \"{vehicle}\" schedule holds {} only",
                        wanted.join(", ")
                    ),
                ));
            }
        }
    }
}

/// Every key that holds an angle in radians, with its value.
pub(crate) fn angle_keys(s: &Scenario) -> Vec<(String, f64)> {
    let mut keys = vec![
        ("initial.theta".to_string(), s.initial.theta),
        ("initial.psi".to_string(), s.initial.psi),
    ];
    if let TrajectorySpec::Line(line) = &s.trajectory {
        keys.push(("trajectory.heading".into(), line.heading));
    }
    for (ch, channel) in ["u", "v", "w", "q", "r"]
        .iter()
        .zip(s.disturbance.channels())
    {
        for (i, term) in channel.terms.iter().enumerate() {
            keys.push((format!("disturbance.{ch}.terms[{i}].phase"), term.phase));
        }
    }
    let c = &s.current;
    keys.push(("current.direction.mean".into(), c.direction.mean));
    keys.push(("current.direction.amplitude".into(), c.direction.amplitude));
    if let Some(change) = c.direction.change {
        keys.push(("current.direction.change.target".into(), change.target));
    }
    for (name, variation) in [
        ("speed", &c.speed),
        ("direction", &c.direction),
        ("vertical", &c.vertical),
    ] {
        keys.push((format!("current.{name}.phase"), variation.phase));
    }
    keys
}

/// Angles are in radians: a magnitude above 2π is almost surely a value in
/// degrees, and is refused rather than run.
fn angle_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    problems.extend(
        angle_keys(s)
            .into_iter()
            .filter_map(|(key, value)| angle_range_problem(key, value, None)),
    );
}

/// The problem of an angle beyond ±2π, if it is one. `written` is the
/// value as a file wrote it with its unit (`"400 deg"`): the message then
/// shows it, gives the range in that unit and suggests no other unit.
fn angle_range_problem(key: String, value: f64, written: Option<&str>) -> Option<Problem> {
    if value.abs() <= TAU {
        return None;
    }
    Some(match written {
        None => {
            let degrees = if value.abs() <= 360.0 {
                format!(
                    " (if {value} was meant in degrees, write {:.6} or \"{value} deg\")",
                    value.to_radians()
                )
            } else {
                String::new()
            };
            Problem::new(
                key,
                value,
                format!(
                    "an angle in radians must lie in [−2π, 2π] = [−{TAU:.4}, {TAU:.4}]{degrees}"
                ),
            )
        }
        Some(text) => {
            let range = if text.trim_end().ends_with("rad") {
                format!("[−{TAU:.4} rad, {TAU:.4} rad] (±2π)")
            } else {
                "[−360°, 360°]".to_string()
            };
            Problem::new(
                key,
                format!("\"{text}\""),
                format!("an angle must lie in {range}"),
            )
        }
    })
}

/// Rewrite the angle-range problems of `s` (from [`Scenario::validate`])
/// whose angle the file text `written` gave with a unit, in that unit.
pub(crate) fn angles_as_written(s: &Scenario, written: &toml::Value, problems: &mut [Problem]) {
    angles_as_given(
        s,
        |key| match KeyPath::parse(key).ok()?.get(written).ok().flatten()? {
            toml::Value::String(text) => Some(text.clone()),
            _ => None,
        },
        problems,
    );
}

/// Rewrite the angle-range problems of `s` (from [`Scenario::validate`])
/// whose angle was given as a text with a unit (`text_of(key)`, e.g.
/// `"720 deg"`), in that unit, as a scenario file's are: the value as
/// written and the range in its unit. Any path that takes values with a
/// unit (a file, `with_values`) says it the same way.
pub fn angles_as_given(
    s: &Scenario,
    text_of: impl Fn(&str) -> Option<String>,
    problems: &mut [Problem],
) {
    for (key, value) in angle_keys(s) {
        let Some(text) = text_of(&key) else {
            continue;
        };
        let Some(plain) = angle_range_problem(key.clone(), value, None) else {
            continue;
        };
        if let Some(p) = problems.iter_mut().find(|p| **p == plain) {
            *p = angle_range_problem(key, value, Some(&text)).expect("out of range");
        }
    }
}

fn initial_state_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    let theta_deg = s.initial.theta.to_degrees();
    if theta_deg.abs() >= MAX_INITIAL_PITCH_DEG {
        problems.push(Problem::new(
            "initial.theta",
            s.initial.theta,
            format!("|θ(0)| = {:.1}° must be below {MAX_INITIAL_PITCH_DEG}° (the kinematics are singular at 90°)", theta_deg.abs()),
        ));
    }
    if s.is_open_loop() {
        // Without the ADRC there is no barrier to start inside.
        return;
    }
    let bound: &BarrierBound = &s.controller.barrier;
    let rp = s.trajectory.sample(0.0);
    let p = s.initial.position();
    let err =
        ((p[0] - rp.p[0]).powi(2) + (p[1] - rp.p[1]).powi(2) + (p[2] - rp.p[2]).powi(2)).sqrt();
    if bound.kb0 > 0.0 && err >= bound.kb0 {
        problems.push(Problem::new(
            "initial",
            format!("({}, {}, {})", p[0], p[1], p[2]),
            format!(
                "the initial position error |e(0)| = {err:.4} m to the reference's start p_d(0) = ({}, {}, {}) of [trajectory] must be strictly inside the barrier kb(0) = controller.barrier.kb0 = {} m (the BLF is undefined outside): move `initial` or the trajectory's start, or widen kb0",
                rp.p[0],
                rp.p[1],
                rp.p[2],
                bound.kb0
            ),
        ));
    }
}

fn trajectory_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    match &s.trajectory {
        TrajectorySpec::Line(line) => {
            if let Err(p) = line.validate() {
                problems.push(Problem::new(
                    format!("trajectory.{}", p.key),
                    p.value,
                    p.rule.to_string(),
                ));
            }
        }
        TrajectorySpec::Helix(helix) if helix.radius <= 0.0 => problems.push(Problem::new(
            "trajectory.radius",
            helix.radius,
            "must be positive (the sign of trajectory.omega sets the turn direction)",
        )),
        _ => {}
    }
    let (t, speed) = s
        .trajectory
        .min_horizontal_speed(s.simulation.duration.max(0.0));
    if speed.is_nan() || speed < MIN_HORIZONTAL_SPEED {
        problems.push(Problem::new(
            "trajectory",
            format!("horizontal speed {speed:.3e} m/s at t = {t:.2} s"),
            format!("the reference must move horizontally (≥ {MIN_HORIZONTAL_SPEED} m/s) at all times: the desired yaw atan2(ẏd, ẋd) is undefined where it stops"),
        ));
    }
}

/// Actuator limits and lags must be positive; faults need a window that
/// starts at t ≥ 0 and ends after it starts, and a loss factor in [0, 1].
fn actuator_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    for (name, spec) in s.actuators.inputs() {
        let key = |field: &str| format!("actuators.{name}.{field}");
        for (field, value) in [
            ("limit", spec.limit),
            ("rate_limit", spec.rate_limit),
            ("time_constant", spec.time_constant),
        ] {
            if let Some(v) = value.filter(|v| *v <= 0.0) {
                problems.push(Problem::new(
                    key(field),
                    v,
                    "must be positive (omit the key for none)",
                ));
            }
        }
        for (i, fault) in spec.faults.iter().enumerate() {
            let fkey = |field: &str| format!("actuators.{name}.faults[{i}].{field}");
            let (start, end) = fault.window();
            if start < 0.0 {
                problems.push(Problem::new(fkey("start"), start, "must be ≥ 0"));
            }
            if let Some(end) = end.filter(|e| *e <= start) {
                problems.push(Problem::new(
                    fkey("end"),
                    end,
                    format!("must be after start = {start}"),
                ));
            }
            if let Fault::LossOfEffectiveness { factor, .. } = fault {
                if !(0.0..=1.0).contains(factor) {
                    problems.push(Problem::new(
                        fkey("factor"),
                        factor,
                        "must lie in [0, 1] (the remaining effectiveness)",
                    ));
                }
            }
        }
    }
}

/// Noise levels cannot be negative, and a delay must be shorter than the run
/// (it is held in memory).
fn sensor_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    let samples = s.simulation.last_sample();
    for (name, spec) in State::FIELDS.iter().zip(s.sensors.specs()) {
        if spec.sigma < 0.0 {
            problems.push(Problem::new(
                format!("sensors.{name}.sigma"),
                spec.sigma,
                "must be ≥ 0",
            ));
        }
        if u64::from(spec.delay) > samples {
            problems.push(Problem::new(
                format!("sensors.{name}.delay"),
                spec.delay,
                format!("must not exceed the run's {samples} control periods"),
            ));
        }
    }
}

/// A run must end in reasonable time, and its name must be usable as the
/// folder `runs/<name>`.
fn run_size_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    let sim = &s.simulation;
    let samples = sim.duration / sim.step;
    if sim.step > 0.0 && sim.duration > 0.0 && samples > MAX_SAMPLES {
        problems.push(Problem::new(
            "simulation.duration",
            sim.duration,
            format!(
                "gives {samples:.3e} control periods of simulation.step = {} s; at most {MAX_SAMPLES:e} are allowed",
                sim.step
            ),
        ));
    }
    if sim.substeps > MAX_SUBSTEPS {
        problems.push(Problem::new(
            "simulation.substeps",
            sim.substeps,
            format!("must be at most {MAX_SUBSTEPS} (finer plant steps add no accuracy)"),
        ));
    }
    let name = s.name.as_str();
    let unusable = name.trim().is_empty()
        || name == "."
        || name == ".."
        || name
            .chars()
            .any(|c| c == '/' || c == '\\' || c.is_control());
    if unusable {
        problems.push(Problem::new(
            "name",
            format!("{name:?}"),
            "must be a non-empty folder name without `/`, `\\` or control characters, and not `.` or `..` (the default output folder is runs/<name>)",
        ));
    }
    if name.len() > MAX_NAME_BYTES {
        problems.push(Problem::new(
            "name",
            format!("{:?}…", name.chars().take(40).collect::<String>()),
            format!(
                "is {} bytes long; at most {MAX_NAME_BYTES} bytes fit in the output folders named after it (runs/<name>-mc-shard-K-of-M and their staging folders)",
                name.len()
            ),
        ));
    }
}

/// The rule a controller parameter breaks, worded with the scenario's
/// keys and the values a comparison rule compares against.
fn controller_reason(p: &InvalidParameter) -> String {
    match p.rule {
        Rule::ObserverStable { h } => format!(
            "ω·h = {} × simulation.step {h} = {:.4} must be < 2, or the forward-Euler RLESO is unstable: lower this bandwidth or `simulation.step`",
            p.value,
            p.value * h
        ),
        Rule::LargerThan { other, bound } => {
            format!("must be larger than controller.{other} = {bound}")
        }
        Rule::AtLeastStep { h } => {
            format!("must be ≥ simulation.step = {h} (h0 < h makes fhan chatter)")
        }
        rule => rule.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_schedule_row_holds_its_vehicles_inputs_and_no_others() {
        let wl2 = "[controller]\nkind = \"open_loop\"\n\
                   schedule = [{ t = 0.0, tau_u = 1.0, tau_r = 0.0, delta_r = 0.1 }]\n";
        let text = Scenario::from_toml(wl2, "s.toml").unwrap_err().to_string();
        assert!(text.contains("controller.schedule[0].tau_q"), "{text}");
        assert!(
            text.contains("schedule holds tau_u, tau_q, tau_r"),
            "{text}"
        );
        assert!(text.contains("controller.schedule[0].delta_r"), "{text}");
        assert!(!text.contains("schedule[0].tau_u"), "{text}");
        let remus = "[vehicle]\nkind = \"remus100\"\n[controller]\nkind = \"open_loop\"\n\
                     schedule = [{ t = 0.0, delta_r = 0.0, delta_s = 0.0, n = 1000.0, tau_u = 5.0 }]\n";
        let text = Scenario::from_toml(remus, "s.toml")
            .unwrap_err()
            .to_string();
        assert!(text.contains("controller.schedule[0].tau_u"), "{text}");
        assert!(
            text.contains("schedule holds delta_r, delta_s, n only"),
            "{text}"
        );
        assert!(!text.contains("missing"), "{text}");
    }

    #[test]
    fn a_draw_of_a_trajectory_key_or_the_duration_checks_the_trajectory_again() {
        let base = Scenario::load("paper").unwrap();
        let tree = toml::Value::try_from(&base).unwrap();
        let omega = crate::keypath::KeyPath::parse("trajectory.omega").unwrap();
        let problems = campaign::read_back(&base, &tree, &[(&omega, 0.0)]).unwrap_err();
        assert!(
            problems.iter().any(|p| p.key == "trajectory"),
            "{problems:?}"
        );
        let gain = crate::keypath::KeyPath::parse("controller.gains.k1").unwrap();
        assert!(campaign::read_back(&base, &tree, &[(&gain, 0.5)]).is_ok());
    }

    /// A draw reads back only the sections it writes into and checks only
    /// the numbers it writes: on a validated scenario that must give, refuse
    /// and accept exactly what reading and checking the whole edited tree
    /// does, naming the same key and reason.
    #[test]
    fn a_draw_of_the_written_sections_equals_reading_the_whole_tree() {
        use crate::keypath::KeyPath;
        let checked = campaign(&Scenario::load("paper-mc").unwrap()).unwrap();
        let (base, tree) = (checked.base, checked.tree);
        let keys = [
            "controller.gains.k1",
            "model.true_factors.m11",
            "disturbance.u.terms[0].amplitude",
            "initial.x",
            "metrics.steady_after",
            "sensors.seed",
        ];
        let values = [0.7, -3.0, 2e6, -1.5e9, 5e8, f64::NAN, f64::INFINITY];
        let mut refused = 0;
        for key in keys {
            let path = KeyPath::parse(key).unwrap();
            for value in values {
                let written = campaign::read_back(&base, &tree, &[(&path, value)]);
                let whole = campaign::read_back_any(tree.clone(), &[(&path, value)]);
                match (&written, &whole) {
                    (Ok(a), Ok(b)) => assert_eq!(a, b, "{key} = {value}"),
                    (Err(a), Err(b)) => {
                        assert_eq!(a[0], b[0], "{key} = {value}");
                        refused += 1;
                    }
                    _ => panic!("{key} = {value}: {written:?} against {whole:?}"),
                }
            }
        }
        // NaN, ∞, 2e6 and more are refused for every key: the cases differ.
        assert!(refused >= 3 * keys.len(), "{refused}");
        // Several values at once: each refusal is judged by its own key
        // (an integer key written first does not excuse a number beyond
        // the magnitude limit after it, which no other rule catches).
        let seed = KeyPath::parse("sensors.seed").unwrap();
        let offset = KeyPath::parse("disturbance.u.offset").unwrap();
        let both = [(&seed, 3.0), (&offset, 2e6)];
        let written = campaign::read_back(&base, &tree, &both).unwrap_err();
        let whole = campaign::read_back_any(tree.clone(), &both).unwrap_err();
        assert_eq!(written, whole);
        assert_eq!(written[0].key, "disturbance.u.offset", "{written:?}");
    }

    fn angle_problems(s: &Scenario) -> Vec<Problem> {
        let mut problems = Vec::new();
        angle_rules(s, &mut problems);
        problems
    }

    #[test]
    fn angles_up_to_a_full_turn_pass_and_beyond_it_are_refused() {
        let mut s = Scenario::default();
        s.disturbance.u.terms[0].phase = TAU;
        s.current.direction.mean = -TAU;
        assert!(angle_problems(&s).is_empty(), "±2π itself is an angle");
        s.disturbance.u.terms[0].phase = TAU * (1.0 + f64::EPSILON);
        s.initial.psi = 45.0;
        let problems = angle_problems(&s);
        let keys: Vec<&str> = problems.iter().map(|p| p.key.as_str()).collect();
        assert_eq!(keys, ["initial.psi", "disturbance.u.terms[0].phase"]);
        assert!(problems[0].reason.contains("radians") && problems[0].reason.contains("0.785398"));
    }

    #[test]
    fn every_angle_key_is_checked() {
        let s = Scenario {
            trajectory: TrajectorySpec::Line(auvtrack_core::StraightLine::default()),
            ..Scenario::default()
        };
        let keys: Vec<String> = angle_keys(&s).into_iter().map(|(k, _)| k).collect();
        for key in [
            "initial.theta",
            "initial.psi",
            "trajectory.heading",
            "current.direction.mean",
            "current.direction.amplitude",
            "current.speed.phase",
            "current.direction.phase",
            "current.vertical.phase",
            "disturbance.u.terms[0].phase",
        ] {
            assert!(keys.iter().any(|k| k == key), "{key} missing from {keys:?}");
        }
        let terms: usize = s.disturbance.channels().iter().map(|c| c.terms.len()).sum();
        assert_eq!(keys.len(), 8 + terms, "one per disturbance term");
    }
}
