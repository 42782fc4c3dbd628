//! Scenario files: the typed description of one study (every number of
//! docs/model.md §5–§15 is a key). Reading one from TOML, a file or a
//! built-in name is [`Scenario::from_toml`] / [`Scenario::load`]; its rules
//! are [`Scenario::validate`].
//!
//! Every key is optional; an omitted key takes the paper scenario's value,
//! so `Scenario::default()` *is* the paper scenario and an empty file is a
//! valid scenario. Unknown keys are errors.

use std::collections::{BTreeMap, BTreeSet};

use auvtrack_core::control::{BacksteppingConfig, GuidanceOptions, InvalidParameter, SmcGains};
use auvtrack_core::key_table::KeyTable;
use auvtrack_core::remus100::constants::TorpedoParams;
use auvtrack_core::remus100::{
    NOMINAL_CRUISE_SPEED, PathAutopilot, PathAutopilotConfig, Remus100, Remus100Plant,
    Remus100State,
};
use auvtrack_core::{
    BacksteppingGains, BarrierBound, Command, ExternalDisturbance, Helix, ObserverBandwidths,
    OceanCurrent, Plant, ReferencePoint, Schedule, State, StraightLine, TdParams, Trajectory,
    TrueFactors, VehicleParams, WaypointPath,
};
use serde::{Deserialize, Serialize};

use auvtrack_core::angle;

use crate::actuator::Actuators;
use crate::distribution::{Distribution, Written};
use crate::sensor::Sensors;

/// The [`Scenario`] struct, and [`Scenario::replace_section`] made from its
/// fields: a new top-level section is one field here.
macro_rules! scenario_sections {
    ($(#[$meta:meta])* pub struct Scenario {
        $($(#[$field_meta:meta])* pub $field:ident: $ty:ty,)*
    }) => {
        $(#[$meta])*
        pub struct Scenario {
            $($(#[$field_meta])* pub $field: $ty,)*
        }

        impl Scenario {
            /// Replace the top-level section `key` (`model`, `disturbance`, …,
            /// or `name`/`description`) with `section` read as that section:
            /// a Monte Carlo draw reads back only the sections its values are
            /// written into ([`crate::montecarlo`]). `montecarlo` and unknown
            /// keys are refused.
            pub(crate) fn replace_section(
                &mut self,
                key: &str,
                section: toml::Value,
            ) -> Result<(), String> {
                fn read<T: serde::de::DeserializeOwned>(section: toml::Value) -> Result<T, String> {
                    T::deserialize(section).map_err(|e| e.message().trim_end().to_string())
                }
                match key {
                    "montecarlo" => {}
                    $(stringify!($field) => {
                        self.$field = read(section)?;
                        return Ok(());
                    })*
                    _ => {}
                }
                Err(format!("`{key}` is not a section a drawn value can be written into"))
            }
        }
    };
}

scenario_sections! {
/// One complete study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Short name (used for the default output folder `runs/<name>`); a folder name, no `/`.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// Time stepping and recording.
    pub simulation: SimulationSettings,
    /// Nominal model and true-plant factors (docs/model.md §5).
    pub model: ModelSection,
    /// External disturbance per channel (docs/model.md §6).
    pub disturbance: ExternalDisturbance,
    /// Reference trajectory (docs/model.md §10).
    pub trajectory: TrajectorySpec,
    /// The simulated vehicle: the 5-DOF WL-II-type model (default) or REMUS 100.
    #[serde(skip_serializing_if = "VehicleSection::is_default")]
    pub vehicle: VehicleSection,
    /// Initial state (docs/model.md §15).
    pub initial: InitialState,
    /// Controller parameters shared by the ADRC and the SMC.
    pub controller: ControllerSection,
    /// Metric windows (docs/model.md §19).
    pub metrics: MetricWindows,
    /// Actuator limits, lags and faults (off by default).
    pub actuators: Actuators,
    /// Sensor noise, bias and delay (off by default).
    pub sensors: Sensors,
    /// Earth-frame ocean current (none by default).
    pub current: OceanCurrent,
    /// Monte Carlo campaign: distributions over scenario values by key
    /// path (empty, and then not written, by default; see
    /// [`crate::montecarlo`]).
    #[serde(skip_serializing_if = "MonteCarloSpec::is_empty")]
    pub montecarlo: MonteCarloSpec,
}
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "paper".into(),
            description: "Descending helix, WL-II-type model with parameter uncertainty and time-varying disturbances (docs/model.md §5–6, §10, §15)".into(),
            simulation: SimulationSettings::default(),
            model: ModelSection::default(),
            disturbance: ExternalDisturbance::default(),
            trajectory: TrajectorySpec::default(),
            vehicle: VehicleSection::default(),
            initial: InitialState::default(),
            controller: ControllerSection::default(),
            metrics: MetricWindows::default(),
            actuators: Actuators::default(),
            sensors: Sensors::default(),
            current: OceanCurrent::default(),
            montecarlo: MonteCarloSpec::default(),
        }
    }
}

/// The `[montecarlo]` table: key path → distribution. Empty (and then not
/// serialized) unless the scenario declares a campaign.
///
/// A number may be written as a string with an angle unit (`"30 deg"`,
/// `"30°"`, `"0.5 rad"`, read by [`angle::parse`]) and is held in radians;
/// the keys so written are remembered, for the campaign's check that each
/// is an angle key.
#[derive(Clone, Debug, Default, Serialize)]
#[serde(transparent)]
pub struct MonteCarloSpec {
    /// The varied values, by key path, in draw order.
    pub parameters: BTreeMap<String, Distribution>,
    /// The keys whose distribution was written with a unit string.
    #[serde(skip)]
    pub with_units: BTreeSet<String>,
}

/// Equal when the distributions are (however their numbers were written).
impl PartialEq for MonteCarloSpec {
    fn eq(&self, other: &Self) -> bool {
        self.parameters == other.parameters
    }
}

impl<'de> Deserialize<'de> for MonteCarloSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let written = BTreeMap::<String, Distribution<Written>>::deserialize(d)?;
        let mut spec = Self::default();
        for (key, distribution) in written {
            let mut unit = false;
            let resolved = distribution.try_map(|number| match number {
                Written::Number(x) => Ok(x),
                Written::Text(text) => {
                    unit = true;
                    angle::parse(&text).map_err(|e| {
                        serde::de::Error::custom(format!(
                            "\"{key}\": `{text}` is not an angle: {e}"
                        ))
                    })
                }
            })?;
            if unit {
                spec.with_units.insert(key.clone());
            }
            spec.parameters.insert(key, resolved);
        }
        Ok(spec)
    }
}

/// Placeholder of the key path a `[montecarlo]` entry varies.
pub(crate) const KEY_PATH: &str = "<key>";

/// The `[montecarlo]` keys: any key path, quoted, and its distribution.
impl KeyTable for MonteCarloSpec {
    fn visit_keys(visitor: &mut dyn auvtrack_core::key_table::KeyVisitor) {
        visitor.key(&auvtrack_core::key_table::Key {
            name: KEY_PATH,
            doc: "The value at `<key>` \\[unit of the key\\]",
            keys: Distribution::<f64>::visit_keys,
            values: &[],
        });
    }
}

impl MonteCarloSpec {
    /// True when nothing is varied.
    pub fn is_empty(&self) -> bool {
        self.parameters.is_empty()
    }
}

/// Time stepping and recording (docs/model.md §15).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(try_from = "SimulationText")]
#[key_table(also = "SimulationText")]
pub struct SimulationSettings {
    /// Controller period h \[s\] (also the TD and RLESO step).
    pub step: f64,
    /// Duration T \[s\]; samples k = 0 … round(T/h).
    pub duration: f64,
    /// Plant RK4 steps per control period (≥ 1); the input is held over the period; at most
    /// 1000.
    pub substeps: u32,
    /// Write one CSV row every this many samples (≥ 1).
    pub decimation: u32,
    /// A run stops when |θ| reaches this angle \[rad\] (the kinematics are singular at 90°); in
    /// (0, π/2).
    pub pitch_limit: f64,
}

/// The `[simulation]` table as a file writes it: the pitch limit in radians
/// (`pitch_limit`) or in degrees (`pitch_limit_deg`), one of the two.
#[derive(Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
struct SimulationText {
    // The keys of `SimulationSettings`, documented there.
    #[key_table(skip)]
    step: f64,
    #[key_table(skip)]
    duration: f64,
    #[key_table(skip)]
    substeps: u32,
    #[key_table(skip)]
    decimation: u32,
    #[serde(deserialize_with = "angle::deserialize_option")]
    #[key_table(skip)]
    pitch_limit: Option<f64>,
    /// The same limit in degrees \[deg\], read into `pitch_limit` (which `scenario.toml`
    /// holds); give one of the two.
    pitch_limit_deg: Option<f64>,
}

impl Default for SimulationText {
    fn default() -> Self {
        let d = SimulationSettings::default();
        Self {
            step: d.step,
            duration: d.duration,
            substeps: d.substeps,
            decimation: d.decimation,
            pitch_limit: None,
            pitch_limit_deg: None,
        }
    }
}

impl TryFrom<SimulationText> for SimulationSettings {
    type Error = &'static str;

    fn try_from(t: SimulationText) -> Result<Self, Self::Error> {
        let pitch_limit = match (t.pitch_limit, t.pitch_limit_deg) {
            (Some(_), Some(_)) => {
                return Err(
                    "give the pitch limit once: `pitch_limit` [rad] or `pitch_limit_deg` [deg], not both",
                );
            }
            (Some(rad), None) => rad,
            (None, Some(deg)) => deg.to_radians(),
            (None, None) => SimulationSettings::default().pitch_limit,
        };
        Ok(Self {
            step: t.step,
            duration: t.duration,
            substeps: t.substeps,
            decimation: t.decimation,
            pitch_limit,
        })
    }
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            step: 0.01,
            duration: 150.0,
            substeps: 1,
            decimation: 10,
            pitch_limit: 85f64.to_radians(),
        }
    }
}

impl SimulationSettings {
    /// Index of the last sample N = round(T/h).
    pub fn last_sample(&self) -> u64 {
        (self.duration / self.step).round() as u64
    }
}

/// Vehicle model (docs/model.md §5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
pub struct ModelSection {
    /// Nominal coefficients: what the controllers know.
    pub nominal: VehicleParams,
    /// Factors giving the simulated plant: true = factor × nominal.
    pub true_factors: TrueFactors,
}

/// Reference trajectory, chosen by `kind` (needed in any `[trajectory]` table).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TrajectorySpec {
    /// Descending helix (docs/model.md §10).
    Helix(Helix),
    /// Straight line at constant horizontal speed and depth rate.
    Line(StraightLine),
    /// Timed waypoints joined by an [`auvtrack_core::reference::Interpolation`].
    Waypoints(WaypointPath),
}

impl Default for TrajectorySpec {
    fn default() -> Self {
        Self::Helix(Helix::default())
    }
}

impl TrajectorySpec {
    /// The slowest point of the horizontal speed on \[0, `t_end`\]:
    /// `(t, ρd(t))`. The helix and the line move at a constant speed; a
    /// waypoint path's minimum is exact
    /// ([`WaypointPath::min_horizontal_speed`]).
    pub fn min_horizontal_speed(&self, t_end: f64) -> (f64, f64) {
        match self {
            Self::Helix(h) => (0.0, h.sample(0.0).horizontal_speed()),
            Self::Line(l) => (0.0, l.sample(0.0).horizontal_speed()),
            Self::Waypoints(w) => w.min_horizontal_speed(0.0, t_end),
        }
    }
}

impl Trajectory for TrajectorySpec {
    fn sample(&self, t: f64) -> ReferencePoint {
        match self {
            Self::Helix(h) => h.sample(t),
            Self::Line(l) => l.sample(t),
            Self::Waypoints(w) => w.sample(t),
        }
    }

    fn jerk(&self, t: f64) -> [f64; 3] {
        match self {
            Self::Helix(h) => h.jerk(t),
            Self::Line(l) => l.jerk(t),
            Self::Waypoints(w) => w.jerk(t),
        }
    }
}

/// Controller parameters (docs/model.md §8, §12, §13, §9, §14, §15).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerSection {
    /// The backstepping ADRC/SMC pair (default) or an open-loop schedule: `backstepping` or
    /// `open_loop` (the schedule, no feedback; no barrier rule).
    #[serde(skip_serializing_if = "ControllerMode::is_default")]
    pub kind: ControllerMode,
    /// The open-loop command schedule (`kind = "open_loop"` only).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub schedule: Vec<ScheduleRow>,
    /// Backstepping gains k1..k8, β, σmax.
    pub gains: BacksteppingGains,
    /// Tracking differentiators R1..R3, h0.
    pub td: TdParams,
    /// RLESO bandwidths per channel.
    pub observer: ObserverBandwidths,
    /// Time-varying bound kb(t) (ADRC constraint, reported for both).
    pub barrier: BarrierBound,
    /// Sliding-mode switching gains and boundary layers (SMC only).
    pub smc: SmcGains,
    /// Options of the kinematic steps shared by both laws (`docs/model.md` §13.1–13.4).
    pub guidance: GuidanceOptions,
    /// The ALOS path-following autopilot (REMUS 100 on a waypoint path,
    /// `docs/remus100.md` §11): when present the scenario also runs it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alos: Option<PathAutopilotConfig>,
}

/// Which controllers a scenario runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, KeyTable)]
#[serde(rename_all = "snake_case")]
pub enum ControllerMode {
    /// The backstepping ADRC and SMC (docs/model.md §13, §14).
    #[default]
    Backstepping,
    /// A piecewise-constant command schedule, no feedback.
    OpenLoop,
}

impl ControllerMode {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// One row of an open-loop schedule: from the first control sample at or
/// after `t`, the 5-DOF inputs (`tau_u, tau_q, tau_r`, WL-II) or the REMUS
/// actuator commands (`delta_r, delta_s, n`), which bypass the allocation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(deny_unknown_fields)]
pub struct ScheduleRow {
    /// Time from which the row applies \[s\] (from the first sample at or after t; rows in
    /// time order).
    pub t: f64,
    /// Surge force \[N\] (WL-II) of the row.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tau_u: Option<f64>,
    /// Pitch moment \[N·m\] (WL-II) of the row.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tau_q: Option<f64>,
    /// Yaw moment \[N·m\] (WL-II) of the row.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tau_r: Option<f64>,
    /// Rudder command \[rad\] (REMUS 100) of the row (bypasses the allocation).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "angle::deserialize_option"
    )]
    pub delta_r: Option<f64>,
    /// Stern-plane command \[rad\] (REMUS 100) of the row.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "angle::deserialize_option"
    )]
    pub delta_s: Option<f64>,
    /// Propeller command \[rpm\] (REMUS 100) of the row.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n: Option<f64>,
}

impl ScheduleRow {
    /// The 5-DOF inputs of the row (a missing one is 0; validation refuses that).
    pub fn command(&self) -> Command {
        Command {
            tau_u: self.tau_u.unwrap_or(0.0),
            tau_q: self.tau_q.unwrap_or(0.0),
            tau_r: self.tau_r.unwrap_or(0.0),
        }
    }

    /// The REMUS commands (δ_r, δ_s, n) of the row (a missing one is 0;
    /// validation refuses that).
    pub fn actuators(&self) -> [f64; 3] {
        [self.delta_r, self.delta_s, self.n].map(|x| x.unwrap_or(0.0))
    }
}

/// Which vehicle is simulated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, KeyTable)]
#[serde(rename_all = "snake_case")]
pub enum VehicleKind {
    /// The paper's 5-DOF WL-II-type model (docs/model.md §2–§7).
    #[default]
    Wl2,
    /// REMUS 100, 6-DOF with propeller, rudder and stern planes (docs/remus100.md).
    Remus100,
}

/// The simulated vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleSection {
    /// `wl2` (default) or `remus100`: the paper's 5-DOF model or the 6-DOF REMUS 100 with
    /// propeller, rudder and stern planes (docs/remus100.md).
    pub kind: VehicleKind,
    /// REMUS 100: the design speed U0 of the controllers' nominal 5-DOF
    /// model (`Remus100::nominal_params`, docs/remus100.md §7) \[m/s\].
    pub nominal_speed: f64,
    /// `kind = "remus100"`: the torpedo vehicle's physical parameters
    /// (`[vehicle.torpedo]`, docs/remus100.md §2.1); REMUS 100's by
    /// default, written to the resolved scenario only when changed.
    #[serde(skip_serializing_if = "is_remus100")]
    pub torpedo: TorpedoParams,
}

fn is_remus100(p: &TorpedoParams) -> bool {
    *p == TorpedoParams::default()
}

impl Default for VehicleSection {
    fn default() -> Self {
        Self {
            kind: VehicleKind::Wl2,
            nominal_speed: NOMINAL_CRUISE_SPEED,
            torpedo: TorpedoParams::default(),
        }
    }
}

impl VehicleSection {
    pub(crate) fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The initial state: the ten states of the 5-DOF laws (omitted ones take
/// the paper's values, docs/model.md §15) and, for REMUS 100, roll, roll rate and the
/// actuator states (0 by default: level and at rest; written to the
/// resolved scenario only when non-zero).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
pub struct InitialState {
    /// Initial north position \[m\].
    pub x: f64,
    /// Initial east position \[m\].
    pub y: f64,
    /// Initial depth, positive down \[m\].
    pub z: f64,
    /// Pitch angle \[rad\], positive nose up; radians, |value| ≤ 2π (more is refused as likely
    /// degrees).
    #[serde(deserialize_with = "angle::deserialize")]
    pub theta: f64,
    /// Yaw angle \[rad\] (unwrapped), from north towards east; radians, |value| ≤ 2π (more is
    /// refused as likely degrees).
    #[serde(deserialize_with = "angle::deserialize")]
    pub psi: f64,
    /// Initial surge velocity \[m/s\].
    pub u: f64,
    /// Initial sway velocity \[m/s\].
    pub v: f64,
    /// Initial heave velocity \[m/s\].
    pub w: f64,
    /// Initial pitch rate \[rad/s\].
    pub q: f64,
    /// Initial yaw rate \[rad/s\].
    pub r: f64,
    /// Roll angle \[rad\] (REMUS 100).
    #[serde(
        skip_serializing_if = "is_zero",
        deserialize_with = "angle::deserialize"
    )]
    pub phi: f64,
    /// Roll rate \[rad/s\] (REMUS 100).
    #[serde(skip_serializing_if = "is_zero")]
    pub p: f64,
    /// Rudder state \[rad\] (REMUS 100), within ±15°.
    #[serde(
        skip_serializing_if = "is_zero",
        deserialize_with = "angle::deserialize"
    )]
    pub delta_r: f64,
    /// Stern-plane state \[rad\] (REMUS 100), within ±15°.
    #[serde(
        skip_serializing_if = "is_zero",
        deserialize_with = "angle::deserialize"
    )]
    pub delta_s: f64,
    /// Propeller state \[rpm\] (REMUS 100), within ±1525 rpm.
    #[serde(skip_serializing_if = "is_zero")]
    pub n: f64,
}

impl Default for InitialState {
    fn default() -> Self {
        Self::from(State::paper_initial())
    }
}

impl From<State> for InitialState {
    fn from(s: State) -> Self {
        Self {
            x: s.x,
            y: s.y,
            z: s.z,
            theta: s.theta,
            psi: s.psi,
            u: s.u,
            v: s.v,
            w: s.w,
            q: s.q,
            r: s.r,
            phi: 0.0,
            p: 0.0,
            delta_r: 0.0,
            delta_s: 0.0,
            n: 0.0,
        }
    }
}

impl InitialState {
    /// The ten states of the 5-DOF model.
    pub fn state(&self) -> State {
        State {
            x: self.x,
            y: self.y,
            z: self.z,
            theta: self.theta,
            psi: self.psi,
            u: self.u,
            v: self.v,
            w: self.w,
            q: self.q,
            r: self.r,
        }
    }

    /// Position (x, y, z) \[m\].
    pub fn position(&self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }

    /// The REMUS 100 state (docs/remus100.md §1).
    pub fn remus100(&self) -> Remus100State {
        Remus100State {
            eta: [self.x, self.y, self.z, self.phi, self.theta, self.psi],
            nu: [self.u, self.v, self.w, self.p, self.q, self.r],
            u_actual: [self.delta_r, self.delta_s, self.n],
        }
    }
}

/// Windows of the metrics (docs/model.md §19).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, KeyTable)]
#[serde(default, deny_unknown_fields)]
pub struct MetricWindows {
    /// Tracking metrics "after the transient" use samples with t ≥ this \[s\].
    pub steady_after: f64,
    /// Observer metrics use samples with t ≥ this \[s\].
    pub observer_after: f64,
}

impl Default for MetricWindows {
    fn default() -> Self {
        Self {
            steady_after: 20.0,
            observer_after: 5.0,
        }
    }
}

/// Built-in scenarios: (name, TOML text). The paper scenario comes first.
pub const BUILTIN: &[(&str, &str)] = &[
    ("paper", include_str!("../../../scenarios/paper.toml")),
    ("paper-mc", include_str!("../../../scenarios/paper-mc.toml")),
    ("line", include_str!("../../../scenarios/line.toml")),
    (
        "waypoints",
        include_str!("../../../scenarios/waypoints.toml"),
    ),
    (
        "saturation",
        include_str!("../../../scenarios/saturation.toml"),
    ),
    (
        "thruster-fault",
        include_str!("../../../scenarios/thruster-fault.toml"),
    ),
    (
        "sensor-noise",
        include_str!("../../../scenarios/sensor-noise.toml"),
    ),
    ("current", include_str!("../../../scenarios/current.toml")),
    (
        "paper-robust",
        include_str!("../../../scenarios/paper-robust.toml"),
    ),
    (
        "paper-mc-robust",
        include_str!("../../../scenarios/paper-mc-robust.toml"),
    ),
    (
        "heading-mc",
        include_str!("../../../scenarios/heading-mc.toml"),
    ),
    (
        "heading-mc-robust",
        include_str!("../../../scenarios/heading-mc-robust.toml"),
    ),
    (
        "remus100-helix",
        include_str!("../../../scenarios/remus100-helix.toml"),
    ),
    (
        "remus100-step",
        include_str!("../../../scenarios/remus100-step.toml"),
    ),
    (
        "remus100-mc",
        include_str!("../../../scenarios/remus100-mc.toml"),
    ),
    (
        "remus100-mission",
        include_str!("../../../scenarios/remus100-mission.toml"),
    ),
    (
        "remus100-mission-mc",
        include_str!("../../../scenarios/remus100-mission-mc.toml"),
    ),
    (
        "torpedo-large-helix",
        include_str!("../../../scenarios/torpedo-large-helix.toml"),
    ),
];

impl Scenario {
    /// The fully resolved scenario as TOML (re-runnable).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario always serializes to TOML")
    }

    /// The true plant: nominal × factors, with the external disturbance.
    pub fn plant(&self) -> Plant {
        Plant::new(
            self.model.nominal.scaled(&self.model.true_factors),
            self.disturbance.clone(),
        )
        .with_current(self.current)
    }

    /// The simulated REMUS 100 (`vehicle.kind = "remus100"`) in the
    /// scenario's current (docs/remus100.md §10), driven open loop by the
    /// schedule when `controller.kind = "open_loop"`.
    pub fn remus100_plant(&self) -> Remus100Plant {
        let plant = Remus100Plant::new(self.current).with_vehicle(self.remus100());
        if self.is_open_loop() {
            plant.open_loop(Schedule::new(
                self.controller
                    .schedule
                    .iter()
                    .map(|row| (row.t, row.actuators()))
                    .collect(),
            ))
        } else {
            plant
        }
    }

    /// The ALOS autopilot of `[controller.alos]` over the trajectory's
    /// waypoints, starting at the initial heading and propeller speed;
    /// `None` without that table or without a waypoint path. Errors name
    /// the key relative to `controller` (`alos.look_ahead_h`).
    pub fn path_autopilot(&self) -> Option<Result<PathAutopilot, InvalidParameter>> {
        let config = self.controller.alos?;
        let TrajectorySpec::Waypoints(path) = &self.trajectory else {
            return None;
        };
        let points = path.waypoints().iter().map(|w| w.position()).collect();
        Some(PathAutopilot::new(
            config,
            points,
            self.remus100().constants(),
            self.initial.psi,
            self.initial.n,
        ))
    }

    /// The torpedo vehicle of `[vehicle.torpedo]` (REMUS 100 by default;
    /// its parameters are checked when the scenario is validated).
    pub fn remus100(&self) -> Remus100 {
        Remus100::of(&self.vehicle.torpedo)
    }

    /// True for `controller.kind = "open_loop"`.
    pub fn is_open_loop(&self) -> bool {
        self.controller.kind == ControllerMode::OpenLoop
    }

    /// The model the controllers are designed with (and the logged D is
    /// relative to): `model.nominal` for WL-II, `Remus100::nominal_params`
    /// at `vehicle.nominal_speed` for REMUS 100 (docs/remus100.md §7).
    pub fn nominal_model(&self) -> Result<VehicleParams, InvalidParameter> {
        match self.vehicle.kind {
            VehicleKind::Wl2 => Ok(self.model.nominal),
            VehicleKind::Remus100 => self
                .remus100()
                .nominal_params(self.vehicle.nominal_speed)
                .map_err(|p| InvalidParameter {
                    key: "nominal_speed",
                    ..p
                }),
        }
    }

    /// Controller configuration for the core controllers.
    pub fn controller_config(&self) -> BacksteppingConfig {
        let c = &self.controller;
        BacksteppingConfig {
            h: self.simulation.step,
            gains: c.gains,
            td: c.td,
            observer: c.observer,
            barrier: c.barrier,
            guidance: c.guidance,
        }
    }
}

/// Key path in the scenario of a parameter that the core validation named
/// relative to the controller configuration.
pub(crate) fn controller_key(p: &InvalidParameter) -> String {
    match p.key {
        "h" => "simulation.step".to_string(),
        "waypoints" => "trajectory.waypoints".to_string(),
        key => format!("controller.{key}"),
    }
}
