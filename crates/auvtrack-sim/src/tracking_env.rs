//! The tracking task as a reinforcement-learning environment, one vehicle
//! ([`TrackingEnv`]) or many stepped together over the cores
//! ([`TrackingEnvs`]), on the stepped simulation of a scenario
//! (docs/model.md §15).
//!
//! - **Episodes.** Episode j after a reset with seed s is the scenario's
//!   [`Scenario::draw`]`(s, j)` (its `[montecarlo]` draws and sensor seed;
//!   the nominal scenario with that run's sensor seed when it has none);
//!   before any seeded reset the stream starts at seed 0. Env i of a
//!   [`TrackingEnvs`] reset with seed s is a [`TrackingEnv`] reset with s + i.
//! - **Observation** ([`observation_components`]): built from what the
//!   controller can know at the present sample — the measured state, the
//!   reference and kb(t) — each raw value divided by its scale, then
//!   clipped to ±[`OBSERVATION_BOUND`] (a non-finite value reads 0).
//! - **Action** a ∈ \[−1, 1\]³ ([`action_names`]): in direct mode the
//!   vehicle's inputs, WL-II (τu, τq, τr) = a ⊙ range (the scenario's
//!   actuator limits where set, else [`WL2_ACTION_RANGE`]), REMUS 100
//!   δ_r = a₀ · 15°, δ_s = a₁ · 15°, n = (a₂ + 1)/2 · 1525 rpm (the
//!   allocation bypassed); in residual mode ([`EnvConfig::base`]) a ⊙
//!   residual scale added to the built-in law's command in the same units
//!   (REMUS 100: to its allocated inputs, before the limits). Either way
//!   through the scenario's actuator models.
//! - **Reward** of a period, at the sample it leads to, with ρ = |e|/kb(t)
//!   of the *true* error: `r = w_tracking (1 − ρ²) − w_effort |a|²/3 −
//!   w_terminal [failed]`, the tracking term 0 on a failure
//!   ([`RewardWeights`]).
//! - **Ends.** Failed (terminated) when ρ reaches 1, when the simulation
//!   ends early (the pitch limit, a non-finite state, or in residual mode
//!   the built-in law stopping the run); truncated at the scenario's
//!   duration. The metrics of the episode are then [`TrackingEnv::metrics`].

use std::sync::Arc;

use auvtrack_core::columns;
use auvtrack_core::remus100::constants::{DELTA_MAX, N_MAX};
use auvtrack_core::{Command, PlantInputs};
use rayon::prelude::*;

use crate::error::Problem;
use crate::montecarlo::{Campaign, DrawError};
use crate::runner::{ControllerKind, EndReason, RunError, ScenarioSimulation, scenario_simulation};
use crate::scenario::{Scenario, VehicleKind};
use crate::simulation::{Outcome, StepError, StepInput};
use crate::{Metrics, MetricsRecorder};

/// Every observation component lies in ±this after scaling and clipping.
pub const OBSERVATION_BOUND: f64 = 10.0;

/// WL-II action ranges (τu \[N\], τq \[N·m\], τr \[N·m\]) for an input
/// without an actuator limit in the scenario.
pub const WL2_ACTION_RANGE: [f64; 3] = [800.0, 150.0, 200.0];

/// Default residual scales of WL-II (τu \[N\], τq \[N·m\], τr \[N·m\]):
/// a tenth of [`WL2_ACTION_RANGE`].
pub const WL2_RESIDUAL_SCALE: [f64; 3] = [80.0, 15.0, 20.0];

/// Default residual scales of REMUS 100 (δ_r, δ_s \[rad\], n \[rpm\]):
/// 2°, 2°, 100 rpm.
pub const REMUS100_RESIDUAL_SCALE: [f64; 3] = [DEGREES_2, DEGREES_2, 100.0];

/// 2° \[rad\].
const DEGREES_2: f64 = 2.0 * (std::f64::consts::PI / 180.0);

/// One component of the observation: its name (also its key in the raw
/// values), unit, the scale it is divided by and what it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObservationComponent {
    /// Name.
    pub name: &'static str,
    /// Unit of the raw value.
    pub unit: &'static str,
    /// The raw value is divided by this.
    pub scale: f64,
    /// What it is.
    pub doc: &'static str,
}

const fn component(
    name: &'static str,
    unit: &'static str,
    scale: f64,
    doc: &'static str,
) -> ObservationComponent {
    ObservationComponent {
        name,
        unit,
        scale,
        doc,
    }
}

/// The components of every vehicle, in order.
const COMMON: [ObservationComponent; 18] = [
    component(
        columns::XE.name,
        columns::XE.unit,
        1.0,
        "body-frame position error, x (measured)",
    ),
    component(
        columns::YE.name,
        columns::YE.unit,
        1.0,
        "body-frame position error, y (measured)",
    ),
    component(
        columns::ZE.name,
        columns::ZE.unit,
        1.0,
        "body-frame position error, z (measured)",
    ),
    component("theta_e", "rad", 1.0, "pitch error θ − θd (measured)"),
    component(
        "psi_e",
        "rad",
        1.0,
        "yaw error ψ − ψd wrapped to (−π, π] (measured)",
    ),
    component(
        columns::U.name,
        columns::U.unit,
        1.0,
        "surge velocity (measured)",
    ),
    component(
        columns::V.name,
        columns::V.unit,
        1.0,
        "sway velocity (measured)",
    ),
    component(
        columns::W.name,
        columns::W.unit,
        1.0,
        "heave velocity (measured)",
    ),
    component(
        columns::Q.name,
        columns::Q.unit,
        1.0,
        "pitch rate (measured)",
    ),
    component(columns::R.name, columns::R.unit, 1.0, "yaw rate (measured)"),
    component("ud", "m/s", 1.0, "reference speed Ud = |ṗd|"),
    component("dud", "m/s²", 0.1, "reference acceleration U̇d"),
    component("dpsi_d", "rad/s", 0.1, "reference turn rate ψ̇d"),
    component("dtheta_d", "rad/s", 0.1, "reference pitch rate θ̇d"),
    component("xe_over_kb", "1", 1.0, "xe / kb(t)"),
    component("ye_over_kb", "1", 1.0, "ye / kb(t)"),
    component("ze_over_kb", "1", 1.0, "ze / kb(t)"),
    component(
        columns::KB.name,
        columns::KB.unit,
        1.0,
        "barrier bound kb(t)",
    ),
];

/// REMUS 100's components after [`COMMON`]: roll, roll rate (true: the
/// sensors measure the five-DOF states) and the actuator states.
const REMUS100: [ObservationComponent; 5] = [
    component(columns::PHI.name, columns::PHI.unit, 1.0, "roll angle"),
    component(columns::P.name, columns::P.unit, 1.0, "roll rate"),
    component(
        columns::DELTA_R.name,
        columns::DELTA_R.unit,
        DELTA_MAX,
        "rudder angle (actuator state)",
    ),
    component(
        columns::DELTA_S.name,
        columns::DELTA_S.unit,
        DELTA_MAX,
        "stern-plane angle (actuator state)",
    ),
    component(
        columns::N.name,
        columns::N.unit,
        N_MAX,
        "propeller speed (actuator state)",
    ),
];

/// The observation components of `vehicle`, in order.
pub fn observation_components(vehicle: VehicleKind) -> Vec<ObservationComponent> {
    let extra: &[ObservationComponent] = match vehicle {
        VehicleKind::Wl2 => &[],
        VehicleKind::Remus100 => &REMUS100,
    };
    COMMON.iter().chain(extra).copied().collect()
}

/// The names of the action's components of `vehicle` (the inputs they
/// drive, or correct in residual mode).
pub fn action_names(vehicle: VehicleKind) -> [&'static str; 3] {
    match vehicle {
        VehicleKind::Wl2 => auvtrack_core::linear::TAU_NAMES,
        VehicleKind::Remus100 => auvtrack_core::linear::REMUS100_INPUTS,
    }
}

/// The weights of the reward (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardWeights {
    /// w_tracking, of 1 − (|e|/kb)².
    pub tracking: f64,
    /// w_effort, of |a|²/3.
    pub effort: f64,
    /// w_terminal, the penalty of a failed episode.
    pub terminal: f64,
}

impl Default for RewardWeights {
    /// w_tracking = 1, w_effort = 0.1, w_terminal = 100.
    fn default() -> Self {
        Self {
            tracking: 1.0,
            effort: 0.1,
            terminal: 100.0,
        }
    }
}

/// How an environment drives its vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnvConfig {
    /// `None`: direct mode, the action is the vehicle's input; a built-in
    /// law (ADRC or SMC): residual mode, the action corrects its command.
    pub base: Option<ControllerKind>,
    /// Residual mode's scale per action component, in the action's units
    /// (`None`: [`WL2_RESIDUAL_SCALE`] or [`REMUS100_RESIDUAL_SCALE`]).
    pub residual_scale: Option<[f64; 3]>,
    /// The reward's weights.
    pub weights: RewardWeights,
}

/// Why an environment cannot be made or stepped.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// The scenario or its `[montecarlo]` table is invalid.
    #[error(
        "the scenario cannot be drawn:\n{}",
        .0.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n")
    )]
    Scenario(Vec<Problem>),
    /// A draw makes an invalid scenario.
    #[error(transparent)]
    Draw(#[from] Box<DrawError>),
    /// The configuration is refused (the reason in words).
    #[error("{0}")]
    Config(String),
    /// The built-in law cannot run the scenario.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The episode has ended (or never started): reset first.
    #[error("the episode has ended: reset the environment")]
    ResetNeeded,
    /// The simulation refused the period.
    #[error(transparent)]
    Step(#[from] StepError),
}

/// What the drawn episodes share: the campaign they are drawn from and how
/// actions become inputs.
#[derive(Debug)]
struct Task {
    campaign: Campaign,
    vehicle: VehicleKind,
    base: Option<ControllerKind>,
    /// Direct mode: input = a ⊙ gain + offset; residual mode: offset = a ⊙ gain.
    gain: [f64; 3],
    offset: [f64; 3],
    weights: RewardWeights,
    /// The scale of each observation component.
    scales: Vec<f64>,
}

impl Task {
    fn new(scenario: &Scenario, config: &EnvConfig) -> Result<Self, EnvError> {
        if scenario.is_open_loop() {
            return Err(EnvError::Config(format!(
                "scenario `{}` is open loop (controller.kind = \"open_loop\"): it has no tracking task to learn",
                scenario.name
            )));
        }
        let vehicle = scenario.vehicle.kind;
        let (gain, offset) = match (config.base, config.residual_scale) {
            (None, Some(_)) => {
                return Err(EnvError::Config(
                    "residual_scale is for residual mode: give base=\"adrc\" or \"smc\" too".into(),
                ));
            }
            (Some(ControllerKind::OpenLoop), _) => {
                return Err(EnvError::Config(
                    "base must be \"adrc\" or \"smc\" (or none for direct mode)".into(),
                ));
            }
            (Some(_), scale) => {
                let scale = scale.unwrap_or(match vehicle {
                    VehicleKind::Wl2 => WL2_RESIDUAL_SCALE,
                    VehicleKind::Remus100 => REMUS100_RESIDUAL_SCALE,
                });
                if let Some(bad) = scale.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
                    return Err(EnvError::Config(format!(
                        "residual_scale {scale:?}: every component must be finite and > 0, not {bad}"
                    )));
                }
                (scale, [0.0; 3])
            }
            (None, None) => match vehicle {
                VehicleKind::Wl2 => {
                    let limits = scenario.actuators.limits();
                    let range = std::array::from_fn(|i| limits[i].unwrap_or(WL2_ACTION_RANGE[i]));
                    (range, [0.0; 3])
                }
                VehicleKind::Remus100 => {
                    ([DELTA_MAX, DELTA_MAX, N_MAX / 2.0], [0.0, 0.0, N_MAX / 2.0])
                }
            },
        };
        let campaign = Campaign::new(scenario).map_err(EnvError::Scenario)?;
        Ok(Self {
            campaign,
            vehicle,
            base: config.base,
            gain,
            offset,
            weights: config.weights,
            scales: observation_components(vehicle)
                .iter()
                .map(|c| c.scale)
                .collect(),
        })
    }

    /// What the action `a` drives for a period.
    fn input(&self, a: &[f64; 3]) -> StepInput {
        let v: [f64; 3] = std::array::from_fn(|i| a[i] * self.gain[i] + self.offset[i]);
        let tau = || Command {
            tau_u: v[0],
            tau_q: v[1],
            tau_r: v[2],
        };
        match (self.base, self.vehicle) {
            (None, VehicleKind::Wl2) => StepInput::Command(tau()),
            (None, VehicleKind::Remus100) => StepInput::Inputs(PlantInputs::Replace(v)),
            (Some(_), VehicleKind::Wl2) => StepInput::Offset(tau()),
            (Some(_), VehicleKind::Remus100) => StepInput::Inputs(PlantInputs::Offset(v)),
        }
    }
}

/// One episode being stepped.
struct Episode {
    sim: ScenarioSimulation,
    metrics: MetricsRecorder,
    /// How its simulation went, once the episode has ended.
    outcome: Option<Outcome>,
    /// Why the episode ended (the true error reaching kb(t) is
    /// [`EndReason::BarrierLost`] whatever the simulation's end).
    end: Option<EndReason>,
}

/// What one step of an environment gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// The period's reward.
    pub reward: f64,
    /// The episode failed (see the module doc).
    pub terminated: bool,
    /// The episode reached the scenario's duration.
    pub truncated: bool,
}

/// One vehicle's environment (see the module doc).
pub struct TrackingEnv {
    task: Arc<Task>,
    seed: u64,
    next_run: u64,
    episode: Option<Episode>,
}

impl TrackingEnv {
    /// The environment of `scenario` driven as `config` says. Refused: an
    /// open-loop scenario, a `[montecarlo]` table that does not check, a
    /// residual scale that is not finite and positive, a residual scale
    /// without a base law, the open-loop "law" as the base.
    pub fn new(scenario: &Scenario, config: &EnvConfig) -> Result<Self, EnvError> {
        Ok(Self::of(Arc::new(Task::new(scenario, config)?)))
    }

    fn of(task: Arc<Task>) -> Self {
        Self {
            task,
            seed: 0,
            next_run: 0,
            episode: None,
        }
    }

    /// Which vehicle.
    pub fn vehicle(&self) -> VehicleKind {
        self.task.vehicle
    }

    /// Start the next episode: with `seed`, episode 0 of that seed;
    /// without, the next episode of the current seed (see the module doc).
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        if let Some(seed) = seed {
            self.seed = seed;
            self.next_run = 0;
        }
        let run = self.next_run;
        self.episode = None;
        let draw = self.task.campaign.draw(self.seed, run).map_err(Box::new)?;
        self.next_run += 1;
        let scenario = &draw.scenario;
        let mut sim = scenario_simulation(scenario, self.task.base)?;
        let mut metrics = MetricsRecorder::for_scenario(scenario);
        sim.start(&mut [&mut metrics])
            .map_err(|e| EnvError::Step(StepError::Io(e)))?;
        self.episode = Some(Episode {
            sim,
            metrics,
            outcome: None,
            end: None,
        });
        Ok(())
    }

    /// Step one control period with the action `a` (each in \[−1, 1\]; not
    /// checked here). Refused after the episode's end or before a reset
    /// ([`EnvError::ResetNeeded`]).
    pub fn step(&mut self, a: &[f64; 3]) -> Result<Transition, EnvError> {
        let ep = match &mut self.episode {
            Some(ep) if ep.outcome.is_none() => ep,
            _ => return Err(EnvError::ResetNeeded),
        };
        let task = &self.task;
        ep.sim.step(task.input(a), &mut [&mut ep.metrics])?;
        let ratio = ep.sim.barrier_terms().ratio;
        let end = ep.sim.end();
        let failed = match end {
            None => ratio >= 1.0 || ratio.is_nan(),
            Some(reason) => reason != EndReason::Finished,
        };
        let truncated = !failed && end.is_some();
        if failed || truncated {
            let outcome = ep
                .sim
                .finish(&mut [&mut ep.metrics])
                .map_err(|e| EnvError::Step(StepError::Io(e)))?;
            ep.end = Some(end.unwrap_or(EndReason::BarrierLost));
            ep.outcome = Some(outcome);
        }
        let w = &task.weights;
        let effort = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) / 3.0;
        let reward = if failed {
            -w.effort * effort - w.terminal
        } else {
            w.tracking * (1.0 - ratio * ratio) - w.effort * effort
        };
        Ok(Transition {
            reward,
            terminated: failed,
            truncated,
        })
    }

    /// Whether the episode has ended (or none has started).
    pub fn is_over(&self) -> bool {
        self.episode.as_ref().is_none_or(|e| e.outcome.is_some())
    }

    /// The raw (unscaled) observation values of the present sample, in the
    /// order of [`observation_components`].
    pub fn raw(&self, out: &mut [f64]) {
        let Some(ep) = &self.episode else {
            out.fill(0.0);
            return;
        };
        let sim = &ep.sim;
        let m = sim.measured();
        let e = sim.measured_errors();
        let d = sim.desired();
        let kb = sim.barrier_terms().kb;
        let common = [
            e.e[0],
            e.e[1],
            e.e[2],
            e.theta_e,
            e.psi_e,
            m.u,
            m.v,
            m.w,
            m.q,
            m.r,
            d.ud,
            d.dud,
            d.dpsi_d,
            d.dtheta_d,
            e.e[0] / kb,
            e.e[1] / kb,
            e.e[2] / kb,
            kb,
        ];
        out[..COMMON.len()].copy_from_slice(&common);
        if self.task.vehicle == VehicleKind::Remus100 {
            // Remus100State order: x y z φ θ ψ u v w p q r δ_r δ_s n.
            let full = sim.full_state();
            let extra = [full[3], full[9], full[12], full[13], full[14]];
            out[COMMON.len()..].copy_from_slice(&extra);
        }
    }

    /// The observation of the present sample (see the module doc), as many
    /// values as [`observation_components`].
    pub fn observe(&self, out: &mut [f64]) {
        self.raw(out);
        for (x, scale) in out.iter_mut().zip(&self.task.scales) {
            let v = *x / scale;
            *x = if v.is_nan() {
                0.0
            } else {
                v.clamp(-OBSERVATION_BOUND, OBSERVATION_BOUND)
            };
        }
    }

    /// The metrics of the episode, once it has ended (`metrics.json`'s).
    pub fn metrics(&self) -> Option<Metrics> {
        self.episode
            .as_ref()
            .filter(|e| e.outcome.is_some())
            .map(|e| e.metrics.metrics())
    }

    /// How the episode's simulation went, once the episode has ended (an
    /// episode failed on ρ ≥ 1 alone ends its simulation as interrupted).
    pub fn outcome(&self) -> Option<&Outcome> {
        self.episode.as_ref().and_then(|e| e.outcome.as_ref())
    }

    /// Why the episode ended, once it has: the simulation's end, or
    /// [`EndReason::BarrierLost`] when the true error reached kb(t) first.
    pub fn end(&self) -> Option<EndReason> {
        self.episode.as_ref().and_then(|e| e.end)
    }

    /// The episode's simulation (between two steps).
    pub fn simulation(&self) -> Option<&ScenarioSimulation> {
        self.episode.as_ref().map(|e| &e.sim)
    }
}

/// `n` environments of one scenario stepped together over the cores
/// (rayon), each reset when its episode ended at the step before (the next
/// step's action of that environment is not applied: it only resets).
pub struct TrackingEnvs {
    envs: Vec<TrackingEnv>,
}

impl TrackingEnvs {
    /// `n` ≥ 1 environments of `scenario` (as [`TrackingEnv::new`]).
    pub fn new(scenario: &Scenario, config: &EnvConfig, n: usize) -> Result<Self, EnvError> {
        if n < 1 {
            return Err(EnvError::Config(format!(
                "num_envs = {n}: there must be at least one environment"
            )));
        }
        let task = Arc::new(Task::new(scenario, config)?);
        Ok(Self {
            envs: (0..n).map(|_| TrackingEnv::of(task.clone())).collect(),
        })
    }

    /// The environments.
    pub fn envs(&self) -> &[TrackingEnv] {
        &self.envs
    }

    /// Reset every environment: env i with `seed + i`, or each with its
    /// next episode.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), EnvError> {
        self.reset_with(|i| seed.map(|s| s.wrapping_add(i as u64)))
    }

    /// Reset env i with `seeds[i]` ([`TrackingEnv::reset`]: `None` is its
    /// next episode); one seed per environment.
    pub fn reset_each(&mut self, seeds: &[Option<u64>]) -> Result<(), EnvError> {
        if seeds.len() != self.envs.len() {
            return Err(EnvError::Config(format!(
                "reset(): {} seeds for {} environments: give one per environment",
                seeds.len(),
                self.envs.len()
            )));
        }
        self.reset_with(|i| seeds[i])
    }

    fn reset_with(
        &mut self,
        seed_of: impl Fn(usize) -> Option<u64> + Sync,
    ) -> Result<(), EnvError> {
        self.envs
            .par_iter_mut()
            .enumerate()
            .try_for_each(|(i, env)| env.reset(seed_of(i)))
    }

    /// Step every environment with its row of `actions`; write each one's
    /// observation row into `obs` and its reward and flags. An environment
    /// whose episode ended at the previous step is reset instead (reward 0,
    /// flags false). Refused before the first reset.
    pub fn step(
        &mut self,
        actions: &[[f64; 3]],
        obs: &mut [f64],
        rewards: &mut [f64],
        terminated: &mut [bool],
        truncated: &mut [bool],
    ) -> Result<(), EnvError> {
        let width = obs.len() / self.envs.len();
        self.envs
            .par_iter_mut()
            .zip(actions)
            .zip(obs.par_chunks_mut(width))
            .zip(rewards.par_iter_mut())
            .zip(terminated.par_iter_mut().zip(truncated.par_iter_mut()))
            .try_for_each(|((((env, a), o), r), (term, trunc))| {
                let t = if env.is_over() {
                    if env.episode.is_none() {
                        return Err(EnvError::ResetNeeded);
                    }
                    env.reset(None)?;
                    Transition {
                        reward: 0.0,
                        terminated: false,
                        truncated: false,
                    }
                } else {
                    env.step(a)?
                };
                env.observe(o);
                *r = t.reward;
                *term = t.terminated;
                *trunc = t.truncated;
                Ok(())
            })
    }

    /// Write every environment's observation into `obs` (rows of
    /// [`observation_components`]).
    pub fn observe(&self, obs: &mut [f64]) {
        let width = obs.len() / self.envs.len();
        for (env, o) in self.envs.iter().zip(obs.chunks_mut(width)) {
            env.observe(o);
        }
    }
}
