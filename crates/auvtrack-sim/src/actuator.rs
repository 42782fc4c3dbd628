//! Actuator effects between the controller's command and the plant (issue
//! 4), per input τu, τq, τr: magnitude limit, rate limit, first-order lag
//! and a fault schedule. All off by default; modelled here in the
//! simulation layer, never inside a controller.
//!
//! Each control period k the chain is, for one input:
//! 1. `limited` = the command clipped to ±`limit`, then moved at most
//!    `rate_limit`·h from the previous limited value;
//! 2. the lag: `lagged[k] = lagged[k−1] + (1 − e^(−h/T)) (limited[k] − lagged[k−1])`
//!    (the exact zero-order-hold discretisation of `T ẏ + y = u`; the
//!    actuator output is then held over the period like any input);
//! 3. the faults active at t_k, in list order: loss of effectiveness
//!    multiplies by `factor`, stuck replaces by `value`, bias adds `value`.
//!
//! At the first sample the rate limiter and the lag start *on* their input
//! (the actuator is in steady state on its first command), so a limiter
//! does not add a start-up transient of its own.
//!
//! **What the observers see** ([`ObserverInput`]): the RLESO estimates
//! D = ν̇ − f^n − b^n τ for the τ it is given. Fed the input that really
//! reaches the vehicle, D̂ holds only true disturbances; fed a value the
//! plant does not receive, the difference b^n(τ_applied − τ_assumed) becomes
//! part of D and is estimated and compensated like any disturbance. The
//! default, `limited`, feeds the command after the magnitude and rate limits
//! the controller's own software applies (it knows them), so saturation is
//! not mistaken for a disturbance, while the actuator dynamics and faults it
//! cannot know (lag, loss of effectiveness, stuck, bias) are absorbed by D̂ —
//! the disturbance-rejection idea. `commanded` feeds the raw command (then
//! saturation, too, lands in D̂, and the ADRC's compensation winds up
//! against the limit); `lagged` feeds the limited command through the lag
//! the controller knows from the actuator's datasheet (step 2, no faults;
//! REMUS 100: its fins' and propeller's lags, `docs/remus100.md` §6.4);
//! `applied` is an oracle that knows every fault.

use auvtrack_core::key_table::KeyTable;
use serde::{Deserialize, Serialize};

use auvtrack_core::Command;

/// A fault of one actuator, active for `start ≤ t < end`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fault {
    /// Output × `factor` (remaining effectiveness; 0.6 = 40 % loss).
    LossOfEffectiveness {
        /// Start time of the fault \[s\].
        start: f64,
        /// End time \[s\]; omitted = until the end of the run.
        end: Option<f64>,
        /// Remaining effectiveness in \[0, 1\].
        factor: f64,
    },
    /// Output stuck at `value`.
    Stuck {
        /// Start time of the fault \[s\].
        start: f64,
        /// End time \[s\]; omitted = until the end of the run.
        end: Option<f64>,
        /// Stuck output \[N or N·m\].
        value: f64,
    },
    /// `value` added to the output.
    Bias {
        /// Start time of the fault \[s\].
        start: f64,
        /// End time \[s\]; omitted = until the end of the run.
        end: Option<f64>,
        /// Added output \[N or N·m\].
        value: f64,
    },
}

impl Fault {
    /// (start, end) of the active window.
    pub fn window(&self) -> (f64, Option<f64>) {
        match *self {
            Fault::LossOfEffectiveness { start, end, .. }
            | Fault::Stuck { start, end, .. }
            | Fault::Bias { start, end, .. } => (start, end),
        }
    }

    /// Short description for figure annotations.
    pub fn label(&self) -> String {
        match *self {
            Fault::LossOfEffectiveness { factor, .. } => format!("loss of effectiveness ×{factor}"),
            Fault::Stuck { value, .. } => format!("stuck at {value}"),
            Fault::Bias { value, .. } => format!("bias {value:+}"),
        }
    }

    fn active(&self, t: f64) -> bool {
        let (start, end) = self.window();
        t >= start && end.is_none_or(|e| t < e)
    }

    fn apply(&self, x: f64) -> f64 {
        match *self {
            Fault::LossOfEffectiveness { factor, .. } => x * factor,
            Fault::Stuck { value, .. } => value,
            Fault::Bias { value, .. } => x + value,
        }
    }
}

/// The model of one actuator; `Default` is ideal.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Magnitude limit |τ| ≤ limit \[N or N·m\]; omitted = none; `<input>` is `tau_u`, `tau_q`
    /// or `tau_r`.
    pub limit: Option<f64>,
    /// Rate limit |dτ/dt| ≤ rate_limit \[N/s or N·m/s\]; omitted = none.
    pub rate_limit: Option<f64>,
    /// First-order lag time constant T \[s\]; omitted = none.
    pub time_constant: Option<f64>,
    /// Fault schedule.
    pub faults: Vec<Fault>,
}

impl ActuatorSpec {
    /// True when the actuator passes the command through unchanged.
    pub fn is_ideal(&self) -> bool {
        self.limit.is_none()
            && self.rate_limit.is_none()
            && self.time_constant.is_none()
            && self.faults.is_empty()
    }
}

/// Which input the RLESOs are fed (see the module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, KeyTable)]
#[serde(rename_all = "snake_case")]
pub enum ObserverInput {
    /// The controller's raw command.
    Commanded,
    /// The command after the magnitude and rate limits (default).
    #[default]
    Limited,
    /// The limited command through the model of the actuator lags the
    /// controller knows (the `[actuators.tau_*] time_constant`s; for REMUS
    /// 100 the fins' and propeller's, `docs/remus100.md` §6.4), no faults.
    Lagged,
    /// What the plant receives, faults included (an oracle).
    Applied,
}

/// Actuators of the three inputs and the observer feed; `Default` is ideal.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
pub struct Actuators {
    /// Which input the RLESOs are fed: `limited` (after the magnitude and rate limits),
    /// `commanded`, `lagged` (the limited command through the actuator lags the controller
    /// knows: the `time_constant`s here, for REMUS 100 its fin and propeller lags; no faults;
    /// docs/remus100.md §6.4) or `applied` (the actuators' output, faults included; REMUS 100:
    /// the actuator states).
    pub observer_input: ObserverInput,
    /// Surge thruster.
    pub tau_u: ActuatorSpec,
    /// Pitch moment actuator.
    pub tau_q: ActuatorSpec,
    /// Yaw moment actuator.
    pub tau_r: ActuatorSpec,
}

impl Actuators {
    /// The three specs in input order (τu, τq, τr) with their names.
    pub fn inputs(&self) -> [(&'static str, &ActuatorSpec); 3] {
        let [u, q, r] = auvtrack_core::linear::TAU_NAMES;
        [(u, &self.tau_u), (q, &self.tau_q), (r, &self.tau_r)]
    }

    /// True when every actuator is ideal (the paper scenario).
    pub fn is_ideal(&self) -> bool {
        self.inputs().iter().all(|(_, a)| a.is_ideal())
    }

    /// Magnitude limits per input.
    pub fn limits(&self) -> [Option<f64>; 3] {
        self.inputs().map(|(_, a)| a.limit)
    }

    /// Fault start/end times with a label, for figures.
    pub fn events(&self) -> Vec<(f64, String)> {
        let mut events = Vec::new();
        for (name, spec) in self.inputs() {
            for fault in &spec.faults {
                let (start, end) = fault.window();
                events.push((start, format!("{name}: {}", fault.label())));
                if let Some(end) = end {
                    events.push((end, format!("{name}: fault cleared")));
                }
            }
        }
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        events
    }
}

/// What one control period's actuator chain produced.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorOutput {
    /// After the magnitude and rate limits.
    pub limited: Command,
    /// After the limits and the lag, before the faults.
    pub lagged: Command,
    /// What the plant receives.
    pub applied: Command,
}

impl ActuatorOutput {
    /// The input the observers are fed.
    pub fn observed(&self, commanded: &Command, which: ObserverInput) -> Command {
        match which {
            ObserverInput::Commanded => *commanded,
            ObserverInput::Limited => self.limited,
            ObserverInput::Lagged => self.lagged,
            ObserverInput::Applied => self.applied,
        }
    }
}

/// The running actuator chain (state of the rate limiter and lag).
#[derive(Clone, Debug)]
pub struct ActuatorChain {
    specs: [ActuatorSpec; 3],
    h: f64,
    alpha: [f64; 3],
    previous: Option<([f64; 3], [f64; 3])>,
}

impl ActuatorChain {
    /// A chain for control period `h`.
    pub fn new(actuators: &Actuators, h: f64) -> Self {
        let specs = [
            actuators.tau_u.clone(),
            actuators.tau_q.clone(),
            actuators.tau_r.clone(),
        ];
        let alpha = core::array::from_fn(|i| {
            specs[i]
                .time_constant
                .map_or(0.0, |tc| 1.0 - (-h / tc).exp())
        });
        Self {
            specs,
            h,
            alpha,
            previous: None,
        }
    }

    /// Run the chain for the command of the sample at time `t`.
    pub fn step(&mut self, t: f64, command: &Command) -> ActuatorOutput {
        let c = command.to_array();
        let mut limited = [0.0; 3];
        let mut lagged = [0.0; 3];
        let mut applied = [0.0; 3];
        for i in 0..3 {
            let spec = &self.specs[i];
            let mut x = spec.limit.map_or(c[i], |l| c[i].clamp(-l, l));
            if let (Some(rate), Some((prev, _))) = (spec.rate_limit, self.previous) {
                let step = rate * self.h;
                x = x.clamp(prev[i] - step, prev[i] + step);
            }
            limited[i] = x;
            lagged[i] = match (spec.time_constant, self.previous) {
                (Some(_), Some((_, prev))) => prev[i] + self.alpha[i] * (x - prev[i]),
                _ => x,
            };
            applied[i] = spec
                .faults
                .iter()
                .filter(|f| f.active(t))
                .fold(lagged[i], |y, f| f.apply(y));
        }
        self.previous = Some((limited, lagged));
        let cmd = |a: [f64; 3]| Command {
            tau_u: a[0],
            tau_q: a[1],
            tau_r: a[2],
        };
        ActuatorOutput {
            limited: cmd(limited),
            lagged: cmd(lagged),
            applied: cmd(applied),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn surge(spec: ActuatorSpec) -> ActuatorChain {
        ActuatorChain::new(
            &Actuators {
                tau_u: spec,
                ..Actuators::default()
            },
            0.01,
        )
    }

    fn cmd(u: f64) -> Command {
        Command {
            tau_u: u,
            tau_q: 0.0,
            tau_r: 0.0,
        }
    }

    #[test]
    fn ideal_chain_passes_the_command() {
        let mut chain = ActuatorChain::new(&Actuators::default(), 0.01);
        let c = Command {
            tau_u: 593.0,
            tau_q: -106.0,
            tau_r: 12.5,
        };
        for k in 0..5 {
            let out = chain.step(k as f64 * 0.01, &c);
            assert_eq!(out.applied, c);
            assert_eq!(out.limited, c);
        }
    }

    #[test]
    fn magnitude_and_rate_limits_hold() {
        let mut chain = surge(ActuatorSpec {
            limit: Some(300.0),
            rate_limit: Some(1000.0),
            ..ActuatorSpec::default()
        });
        assert_eq!(chain.step(0.0, &cmd(-50.0)).applied.tau_u, -50.0);
        // +1000 N/s at h = 0.01 s: 10 N per period, capped at 300 N.
        let mut last = -50.0;
        for k in 1..100 {
            let u = chain.step(k as f64 * 0.01, &cmd(900.0)).applied.tau_u;
            assert!(u <= 300.0 && (u - last) <= 10.0 + 1e-9);
            last = u;
        }
        assert_eq!(last, 300.0);
    }

    #[test]
    fn lag_reaches_63_percent_after_one_time_constant() {
        let mut chain = surge(ActuatorSpec {
            time_constant: Some(0.5),
            ..ActuatorSpec::default()
        });
        chain.step(0.0, &cmd(0.0));
        let mut u = 0.0;
        for k in 1..=50 {
            u = chain.step(k as f64 * 0.01, &cmd(100.0)).applied.tau_u;
        }
        assert!((u - 100.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-9, "{u}");
    }

    #[test]
    fn faults_follow_their_schedule() {
        let faults = vec![
            Fault::LossOfEffectiveness {
                start: 1.0,
                end: Some(2.0),
                factor: 0.5,
            },
            Fault::Bias {
                start: 1.5,
                end: None,
                value: 10.0,
            },
            Fault::Stuck {
                start: 3.0,
                end: Some(3.5),
                value: -7.0,
            },
        ];
        let mut chain = surge(ActuatorSpec {
            faults,
            ..ActuatorSpec::default()
        });
        let at = |chain: &mut ActuatorChain, t: f64| chain.step(t, &cmd(100.0)).applied.tau_u;
        assert_eq!(at(&mut chain, 0.5), 100.0);
        assert_eq!(at(&mut chain, 1.2), 50.0);
        assert_eq!(at(&mut chain, 1.7), 60.0);
        assert_eq!(
            at(&mut chain, 2.0),
            110.0,
            "the loss ends at t = 2 (end is exclusive)"
        );
        assert_eq!(at(&mut chain, 3.2), -7.0, "biased, then stuck: list order");
        assert_eq!(at(&mut chain, 4.0), 110.0);
    }

    /// `lagged` is the lag's output before the faults: with a 50 % loss of
    /// effectiveness from t = 0 the applied value is half of it; the chain
    /// starts on its first command (0), then moves towards the clipped 10
    /// as y[k] = 10 (1 − ρ^k) with ρ = e^(−h/T).
    #[test]
    fn lagged_is_the_lag_output_without_the_faults() {
        let (h, tc) = (0.01, 0.5);
        let mut chain = surge(ActuatorSpec {
            limit: Some(10.0),
            time_constant: Some(tc),
            faults: vec![Fault::LossOfEffectiveness {
                start: 0.0,
                end: None,
                factor: 0.5,
            }],
            ..ActuatorSpec::default()
        });
        assert_eq!(chain.step(0.0, &cmd(0.0)).lagged, cmd(0.0));
        let rho: f64 = (-h / tc).exp();
        for k in 1..100 {
            let out = chain.step(k as f64 * h, &cmd(25.0));
            let want = 10.0 * (1.0 - rho.powi(k));
            assert!((out.lagged.tau_u - want).abs() < 1e-12, "k={k}");
            assert_eq!(out.applied.tau_u, 0.5 * out.lagged.tau_u);
            assert_eq!(out.limited.tau_u, 10.0);
        }
    }

    #[test]
    fn observer_feed_choices() {
        let out = ActuatorOutput {
            limited: cmd(1.0),
            lagged: cmd(1.5),
            applied: cmd(2.0),
        };
        assert_eq!(out.observed(&cmd(3.0), ObserverInput::Commanded), cmd(3.0));
        assert_eq!(out.observed(&cmd(3.0), ObserverInput::Limited), cmd(1.0));
        assert_eq!(out.observed(&cmd(3.0), ObserverInput::Lagged), cmd(1.5));
        assert_eq!(out.observed(&cmd(3.0), ObserverInput::Applied), cmd(2.0));
    }
}
