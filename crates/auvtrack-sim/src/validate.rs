//! Physical and numerical rules a scenario must satisfy before it runs.

use auvtrack_core::barrier::BarrierBound;
use auvtrack_core::{Trajectory, TrueFactors, VehicleParams};

use crate::error::Problem;
use crate::scenario::{Scenario, controller_key};

/// Samples of the reference checked for a vanishing horizontal speed.
const SPEED_SAMPLES: u32 = 2000;
/// Horizontal reference speed below which ψd counts as undefined \[m/s\].
const MIN_HORIZONTAL_SPEED: f64 = 1e-3;
/// Largest accepted |θ(0)| \[deg\].
const MAX_INITIAL_PITCH_DEG: f64 = 80.0;

/// Report every NaN or infinite number with its key path.
pub(crate) fn non_finite_numbers(scenario: &Scenario, problems: &mut Vec<Problem>) {
    fn walk(value: &toml::Value, path: &str, problems: &mut Vec<Problem>) {
        match value {
            toml::Value::Float(x) if !x.is_finite() => {
                problems.push(Problem::new(path, x, "must be a finite number"));
            }
            toml::Value::Table(table) => {
                for (k, v) in table {
                    let p = if path.is_empty() {
                        k.clone()
                    } else {
                        format!("{path}.{k}")
                    };
                    walk(v, &p, problems);
                }
            }
            toml::Value::Array(items) => {
                for (i, v) in items.iter().enumerate() {
                    walk(v, &format!("{path}[{i}]"), problems);
                }
            }
            _ => {}
        }
    }
    match toml::Value::try_from(scenario) {
        Ok(value) => walk(&value, "", problems),
        Err(e) => problems.push(Problem::new("", "?", format!("cannot be represented: {e}"))),
    }
}

/// All rules other than finiteness (which is checked first).
pub(crate) fn physical_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    let sim = &s.simulation;
    let mut positive = |key: &str, value: f64| {
        if value <= 0.0 {
            problems.push(Problem::new(key, value, "must be positive"));
        }
    };
    positive("simulation.step", sim.step);
    positive("simulation.duration", sim.duration);
    for (name, value) in VehicleParams::FIELDS.iter().zip(s.model.nominal.to_array()) {
        if *name != "gm" {
            positive(&format!("model.nominal.{name}"), value);
        }
    }
    for (name, value) in TrueFactors::FIELDS
        .iter()
        .zip(s.model.true_factors.to_array())
    {
        positive(&format!("model.true_factors.{name}"), value);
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
    if sim.pitch_limit_deg.is_nan() || sim.pitch_limit_deg <= 0.0 || sim.pitch_limit_deg >= 90.0 {
        problems.push(Problem::new(
            "simulation.pitch_limit_deg",
            sim.pitch_limit_deg,
            "must lie in (0, 90) degrees",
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
    {
        problems.push(Problem::new(controller_key(&p), p.value, p.reason));
    }
    initial_state_rules(s, problems);
    trajectory_rules(s, problems);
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
                "the initial position error |e(0)| = {err:.4} m must be strictly inside the barrier kb(0) = controller.barrier.kb0 = {} m (the BLF is undefined outside)",
                bound.kb0
            ),
        ));
    }
}

fn trajectory_rules(s: &Scenario, problems: &mut Vec<Problem>) {
    let t_end = s.simulation.duration.max(0.0);
    let slowest = (0..=SPEED_SAMPLES)
        .map(|i| {
            let t = t_end * f64::from(i) / f64::from(SPEED_SAMPLES);
            (t, s.trajectory.sample(t).horizontal_speed())
        })
        .min_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((t, speed)) = slowest {
        if speed.is_nan() || speed < MIN_HORIZONTAL_SPEED {
            problems.push(Problem::new(
                "trajectory",
                format!("horizontal speed {speed:.3e} m/s at t = {t:.2} s"),
                format!("the reference must move horizontally (≥ {MIN_HORIZONTAL_SPEED} m/s) at all times: the desired yaw atan2(ẏd, ẋd) is undefined where it stops"),
            ));
        }
    }
}
