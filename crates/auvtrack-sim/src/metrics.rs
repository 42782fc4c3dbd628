//! Run metrics of docs/model.md §19, accumulated sample by sample (every control
//! step, not only the recorded rows), under the names of the reference
//! `metrics.txt`.

use auvtrack_core::columns;
use auvtrack_core::control::alos::SegmentPath;
use auvtrack_core::remus100::constants::DELTA_MAX;
use serde::Serialize;

use crate::runner::ControllerKind;
use crate::scenario::{MetricWindows, TrajectorySpec};
use crate::simulation::{Frame, Layout, Recorder};

/// Root mean square from a running sum of squares (NaN for an empty window).
#[derive(Clone, Copy, Debug, Default)]
struct Rms {
    sum_sq: f64,
    n: u64,
}

impl Rms {
    fn add(&mut self, x: f64) {
        self.sum_sq += x * x;
        self.n += 1;
    }
    fn value(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            (self.sum_sq / self.n as f64).sqrt()
        }
    }
}

fn max_abs(acc: &mut f64, x: f64) {
    *acc = acc.max(x.abs());
}

/// The metric table: each entry `field: Kind = "name", "label", "unit",
/// Window, "meaning";` (after the field's doc comment) defines the
/// [`Metrics`] field, its place in [`Metrics::entries`] (and so in
/// `metrics.json`), how [`Metrics::from_entries`] reads it back, and its
/// [`MetricDoc`]: adding a metric is one entry here and its computation in
/// [`MetricsRecorder::metrics`]. Kinds: `Num` (f64, NaN for an empty
/// window), `Opt` (`Option<f64>` written as a number, `null` when `None`),
/// `Flag` (`Option<bool>`), `Time` (`Option<f64>`, a time that may not
/// happen).
macro_rules! metric_table {
    ($($(#[$doc:meta])* $field:ident: $kind:ident = $name:literal, $label:literal,
        $unit:literal, $window:ident, $meaning:literal;)*) => {
        /// Metrics of one run (docs/model.md §19). A window without samples gives NaN, written
        /// as `null` in JSON.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct Metrics {
            $($(#[$doc])* pub $field: metric_table!(@type $kind),)*
        }

        /// The number of metrics.
        pub const METRIC_COUNT: usize = [$($name),*].len();

        impl Metrics {
            /// Every metric under its published name (the names of the reference
            /// `metrics.txt` and of the issues), in a fixed order: JSON and tables
            /// are written from it.
            pub fn entries(&self) -> [(&'static str, MetricValue); METRIC_COUNT] {
                [$(($name, metric_table!(@value $kind, self.$field))),*]
            }

            /// The metrics whose [`Self::entries`] are `values` (every metric once,
            /// of its kind; a value read back from `metrics.json` or a pickle).
            pub fn from_entries(values: &[(&str, MetricValue)]) -> Result<Self, String> {
                let mut m = Self::default();
                let mut seen = [false; METRIC_COUNT];
                for &(name, value) in values {
                    let index = METRIC_DOCS.iter().position(|d| d.name == name);
                    let read = match name {
                        $($name => metric_table!(@read $kind, value).map(|v| m.$field = v),)*
                        _ => None,
                    };
                    let (Some(i), Some(())) = (index, read) else {
                        return Err(format!("metric `{name}`: unknown, or not a value of its kind"));
                    };
                    if std::mem::replace(&mut seen[i], true) {
                        return Err(format!("metric `{name}` given twice"));
                    }
                }
                match seen.iter().position(|s| !s) {
                    Some(i) => Err(format!("metric `{}` missing", METRIC_DOCS[i].name)),
                    None => Ok(m),
                }
            }
        }

        /// The documentation of every metric, in [`Metrics::entries`] order. Errors
        /// are those of the true state unless the name says `measured`; "earth"
        /// errors are x − xd, y − yd, z − zd in the North–East–Down frame, the
        /// body-frame error e = (xe, ye, ze) is that vector rotated into the body
        /// frame (`docs/model.md` §11), |e| its norm.
        pub const METRIC_DOCS: [MetricDoc; METRIC_COUNT] = [$(MetricDoc {
            name: $name,
            label: $label,
            unit: $unit,
            window: Window::$window,
            meaning: $meaning,
        }),*];
    };
    (@type Num) => { f64 };
    (@type Opt) => { Option<f64> };
    (@type Flag) => { Option<bool> };
    (@type Time) => { Option<f64> };
    (@value Num, $x:expr) => { MetricValue::Number($x) };
    (@value Opt, $x:expr) => { MetricValue::Number($x.unwrap_or(f64::NAN)) };
    (@value Flag, $x:expr) => { MetricValue::Flag($x) };
    (@value Time, $x:expr) => { MetricValue::Time($x) };
    (@read Num, $v:expr) => { match $v { MetricValue::Number(x) => Some(x), _ => None } };
    (@read Opt, $v:expr) => {
        match $v { MetricValue::Number(x) => Some((!x.is_nan()).then_some(x)), _ => None }
    };
    (@read Flag, $v:expr) => { match $v { MetricValue::Flag(b) => Some(b), _ => None } };
    (@read Time, $v:expr) => { match $v { MetricValue::Time(t) => Some(t), _ => None } };
}

metric_table! {
    /// RMSE of the earth-frame error x − xd over t ≥ steady_after \[m\]
    rmse_x: Num = "rmse_x", "RMSE x − xd [m]", "m", Steady,
        "RMS of the true north error x − xd";
    /// RMSE of y − yd \[m\]
    rmse_y: Num = "rmse_y", "RMSE y − yd [m]", "m", Steady,
        "RMS of the true east error y − yd";
    /// RMSE of z − zd \[m\]
    rmse_z: Num = "rmse_z", "RMSE z − zd [m]", "m", Steady,
        "RMS of the true depth error z − zd";
    /// RMSE of the body-frame error xe \[m\]
    rmse_xe: Num = "rmse_xe", "RMSE xe [m]", "m", Steady,
        "RMS of the true body-frame error xe";
    /// RMSE of ye \[m\]
    rmse_ye: Num = "rmse_ye", "RMSE ye [m]", "m", Steady,
        "RMS of the true body-frame error ye";
    /// RMSE of ze \[m\]
    rmse_ze: Num = "rmse_ze", "RMSE ze [m]", "m", Steady,
        "RMS of the true body-frame error ze";
    /// RMSE of |e| \[m\]
    rmse_norm: Num = "rmse_norm", "RMSE |e| [m]", "m", Steady,
        "RMS of the true position-error norm |e|";
    /// max |x − xd| over the whole run \[m\]
    max_abs_x: Num = "max_abs_x", "max |x − xd| [m]", "m", WholeRun,
        "largest |x − xd| (true north error), transient included";
    /// max |y − yd| over the whole run \[m\]
    max_abs_y: Num = "max_abs_y", "max |y − yd| [m]", "m", WholeRun,
        "largest |y − yd|, transient included";
    /// max |z − zd| over the whole run \[m\]
    max_abs_z: Num = "max_abs_z", "max |z − zd| [m]", "m", WholeRun,
        "largest |z − zd|, transient included";
    /// max |x − xd| over t ≥ steady_after \[m\]
    max_abs_x_ss: Num = "max_abs_x_ss", "max |x − xd| after transient [m]", "m", Steady,
        "largest |x − xd| after the transient";
    /// max |y − yd| over t ≥ steady_after \[m\]
    max_abs_y_ss: Num = "max_abs_y_ss", "max |y − yd| after transient [m]", "m", Steady,
        "largest |y − yd| after the transient";
    /// max |z − zd| over t ≥ steady_after \[m\]
    max_abs_z_ss: Num = "max_abs_z_ss", "max |z − zd| after transient [m]", "m", Steady,
        "largest |z − zd| after the transient";
    /// max over samples of |e|/kb(t) (< 1 while the constraint holds)
    max_norm_over_kb: Num = "max_norm_over_kb", "max |e|/kb", "-", WholeRun,
        "largest |e|/kb(t) of the true error (< 1 while the constraint holds)";
    /// max over samples and body axes of |e_i|/kb(t)
    max_axis_over_kb: Num = "max_axis_over_kb", "max |e_i|/kb", "-", WholeRun,
        "largest |e_i|/kb(t) over the body axes, true error";
    /// ∫|τu| dt ≈ h Σ|τu,k| \[N·s\]
    iabs_tau_u: Num = "iabs_tau_u", "∫|τu| dt [N·s]", "N·s", WholeRun,
        "∫|τu| dt of the applied surge force (h Σ|τu|)";
    /// ∫|τq| dt \[N·m·s\]
    iabs_tau_q: Num = "iabs_tau_q", "∫|τq| dt [N·m·s]", "N·m·s", WholeRun,
        "∫|τq| dt of the applied pitch moment";
    /// ∫|τr| dt \[N·m·s\]
    iabs_tau_r: Num = "iabs_tau_r", "∫|τr| dt [N·m·s]", "N·m·s", WholeRun,
        "∫|τr| dt of the applied yaw moment";
    /// max |τu| \[N\]
    max_abs_tau_u: Num = "max_abs_tau_u", "peak |τu| [N]", "N", WholeRun,
        "largest applied |τu|";
    /// max |τq| \[N·m\]
    max_abs_tau_q: Num = "max_abs_tau_q", "peak |τq| [N·m]", "N·m", WholeRun,
        "largest applied |τq|";
    /// max |τr| \[N·m\]
    max_abs_tau_r: Num = "max_abs_tau_r", "peak |τr| [N·m]", "N·m", WholeRun,
        "largest applied |τr|";
    /// RMSE of D̂u − Du over t ≥ observer_after \[m/s²\]
    eso_rmse_du: Num = "eso_rmse_Du", "RLESO RMSE D̂u − Du [m/s²]", "m/s²", Observer,
        "RMS of the estimation error D̂u − Du";
    /// RMS of Du over t ≥ observer_after \[m/s²\]
    du_rms: Num = "Du_rms", "RMS of Du [m/s²]", "m/s²", Observer,
        "RMS of the actual lumped disturbance Du";
    /// RMSE of D̂v − Dv \[m/s²\]
    eso_rmse_dv: Num = "eso_rmse_Dv", "RLESO RMSE D̂v − Dv [m/s²]", "m/s²", Observer,
        "RMS of D̂v − Dv";
    /// RMS of Dv \[m/s²\]
    dv_rms: Num = "Dv_rms", "RMS of Dv [m/s²]", "m/s²", Observer,
        "RMS of Dv";
    /// RMSE of D̂w − Dw \[m/s²\]
    eso_rmse_dw: Num = "eso_rmse_Dw", "RLESO RMSE D̂w − Dw [m/s²]", "m/s²", Observer,
        "RMS of D̂w − Dw";
    /// RMS of Dw \[m/s²\]
    dw_rms: Num = "Dw_rms", "RMS of Dw [m/s²]", "m/s²", Observer,
        "RMS of Dw";
    /// RMSE of D̂q − Dq \[rad/s²\]
    eso_rmse_dq: Num = "eso_rmse_Dq", "RLESO RMSE D̂q − Dq [rad/s²]", "rad/s²", Observer,
        "RMS of D̂q − Dq";
    /// RMS of Dq \[rad/s²\]
    dq_rms: Num = "Dq_rms", "RMS of Dq [rad/s²]", "rad/s²", Observer,
        "RMS of Dq";
    /// RMSE of D̂r − Dr \[rad/s²\]
    eso_rmse_dr: Num = "eso_rmse_Dr", "RLESO RMSE D̂r − Dr [rad/s²]", "rad/s²", Observer,
        "RMS of D̂r − Dr";
    /// RMS of Dr \[rad/s²\]
    dr_rms: Num = "Dr_rms", "RMS of Dr [rad/s²]", "rad/s²", Observer,
        "RMS of Dr";
    /// Time the surge command spent at or beyond its magnitude limit \[s\] (0 without a limit)
    sat_time_tau_u: Num = "sat_time_tau_u", "time τu at its limit [s]", "s", WholeRun,
        "time the commanded |τu| was at or beyond its limit (0 without a limit; each sample but the last counts its period h, so at most the run's length)";
    /// Time the pitch command spent at or beyond its magnitude limit \[s\]
    sat_time_tau_q: Num = "sat_time_tau_q", "time τq at its limit [s]", "s", WholeRun,
        "time the commanded |τq| was at or beyond its limit";
    /// Time the yaw command spent at or beyond its magnitude limit \[s\]
    sat_time_tau_r: Num = "sat_time_tau_r", "time τr at its limit [s]", "s", WholeRun,
        "time the commanded |τr| was at or beyond its limit";
    /// Time REMUS 100's rudder command was at its ±15° stop \[s\] (0 for WL-II)
    sat_time_delta_r: Num = "sat_time_delta_r", "time rudder at its stop [s]", "s", WholeRun,
        "time REMUS 100's rudder command was at its ±15° stop (allocated or the autopilot's; each sample but the last counts its period h); 0 for WL-II";
    /// Time REMUS 100's stern-plane command was at its ±15° stop \[s\]
    sat_time_delta_s: Num = "sat_time_delta_s", "time stern plane at its stop [s]", "s", WholeRun,
        "time REMUS 100's stern-plane command was at its ±15° stop; 0 for WL-II";
    /// RMS of dτu/dt of the applied input (backward differences) \[N/s\]
    rate_rms_tau_u: Num = "rate_rms_tau_u", "RMS dτu/dt [N/s]", "N/s", WholeRun,
        "RMS of dτu/dt of the applied input (backward differences)";
    /// RMS of dτq/dt of the applied input \[N·m/s\]
    rate_rms_tau_q: Num = "rate_rms_tau_q", "RMS dτq/dt [N·m/s]", "N·m/s", WholeRun,
        "RMS of dτq/dt of the applied input";
    /// RMS of dτr/dt of the applied input \[N·m/s\]
    rate_rms_tau_r: Num = "rate_rms_tau_r", "RMS dτr/dt [N·m/s]", "N·m/s", WholeRun,
        "RMS of dτr/dt of the applied input";
    /// Whether the true |e| ≥ kb(t) at any sample; `None` (written `null`)
    /// for a run that tracks no reference (open loop).
    barrier_violated: Flag = "barrier_violated", "barrier crossed (|e| ≥ kb)", "-", WholeRun,
        "whether the true |e| ≥ kb(t) at some sample";
    /// First time |e| ≥ kb(t) \[s\], `null` if never.
    barrier_violation_time: Time = "barrier_violation_time", "first barrier crossing [s]", "s", WholeRun,
        "first time the true |e| ≥ kb(t), null if never";
    /// max over samples of |e|/kb(t) with e computed from the *measured*
    /// state, as the controller saw it (the ADRC's barrier test); equals
    /// `max_norm_over_kb` without sensor noise, bias or delay.
    max_measured_norm_over_kb: Num = "max_measured_norm_over_kb", "max |e|/kb, measured error", "-", WholeRun,
        "largest |e|/kb(t) of the error computed from the measured state, as the controller saw it (the ADRC stops with barrier_lost when it reaches 1); equals max_norm_over_kb without sensor noise, bias or delay";
    /// max over the run of the yaw loop gain G_ψ = ∂r_d/∂r (`docs/model.md`
    /// §13.3); `None` (written `null`) unless the controller reports the
    /// `loop_gain_psi` channel (it does when guidance options are set)
    max_loop_gain_psi: Opt = "max_loop_gain_psi", "peak yaw loop gain ∂r_d/∂r", "-", WholeRun,
        "largest yaw loop gain G_ψ = ∂r_d/∂r of the law in use (docs/model.md §13.3; ≥ 1 means the heading target runs away); null unless guidance options are set";
    /// max over the run of the pitch loop gain G_θ = ∂q_d/∂q (as `max_loop_gain_psi`)
    max_loop_gain_theta: Opt = "max_loop_gain_theta", "peak pitch loop gain ∂q_d/∂q", "-", WholeRun,
        "largest pitch loop gain G_θ = ∂q_d/∂q (as max_loop_gain_psi)";
    /// Time the ADRC's kinematic steps spent in the barrier fallback \[s\] (§13.5)
    barrier_fallback_time: Num = "barrier_fallback_time", "time in the barrier fallback [s]", "s", WholeRun,
        "time the ADRC steered with the quadratic fallback terms (on_loss = \"quadratic\", docs/model.md §13.5); a crossing still counts in barrier_violated";
    /// RMS of the cross-track error y_e to the active segment of the
    /// waypoint path over t ≥ steady_after \[m\]; `None` (written `null`)
    /// without a waypoint path
    path_cross_rms: Opt = "path_cross_rms", "RMS cross-track error [m]", "m", Steady,
        "RMS of the cross-track error y_e to the active segment of the waypoint path (MSS's ALOS3D definition; the next segment becomes active inside the switching sphere or once past the segment's end, docs/remus100.md §11); null without a waypoint path";
    /// RMS of the vertical-track error z_e to the active segment \[m\]
    path_vertical_rms: Opt = "path_vertical_rms", "RMS vertical-track error [m]", "m", Steady,
        "RMS of the vertical-track error z_e to the active segment; null without a waypoint path";
    /// max sqrt(y_e² + z_e²) over t ≥ steady_after \[m\]
    path_max: Opt = "path_max", "max path error [m]", "m", Steady,
        "largest sqrt(y_e² + z_e²) to the active segment; null without a waypoint path";
}

/// One metric value: a number, a flag or an optional time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MetricValue {
    /// A number (NaN when its window held no sample).
    Number(f64),
    /// A yes/no outcome, `None` where it does not apply.
    Flag(Option<bool>),
    /// A time that may not have happened.
    Time(Option<f64>),
}

impl MetricValue {
    /// As a number: flags as 0/1, a missing flag or time as NaN.
    pub fn as_f64(&self) -> f64 {
        match *self {
            Self::Number(x) => x,
            Self::Flag(b) => b.map_or(f64::NAN, |b| f64::from(u8::from(b))),
            Self::Time(t) => t.unwrap_or(f64::NAN),
        }
    }
}

impl Serialize for MetricValue {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        match *self {
            Self::Flag(Some(b)) => ser.serialize_bool(b),
            Self::Number(x) | Self::Time(Some(x)) if x.is_finite() => ser.serialize_f64(x),
            _ => ser.serialize_none(),
        }
    }
}

impl Metrics {
    /// The value of the metric called `name`.
    pub fn get(&self, name: &str) -> Option<MetricValue> {
        self.entries()
            .into_iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v)
    }
}

impl Serialize for Metrics {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let entries = self.entries();
        let mut map = ser.serialize_map(Some(entries.len()))?;
        for (name, value) in entries {
            map.serialize_entry(name, &value)?;
        }
        map.end()
    }
}

/// The time window a metric is computed over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Window {
    /// Every sample of the run.
    WholeRun,
    /// Samples with t ≥ `metrics.steady_after`.
    Steady,
    /// Samples with t ≥ `metrics.observer_after`.
    Observer,
}

/// Label, unit, window and meaning of one metric, for the outputs' README,
/// the printed table and the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MetricDoc {
    /// The metric's name (as in [`Metrics::entries`]).
    pub name: &'static str,
    /// A short label for tables, with the unit in brackets (`RMSE |e| [m]`).
    pub label: &'static str,
    /// SI unit, `-` for ratios, flags and counts.
    pub unit: &'static str,
    /// The samples it is computed over.
    pub window: Window,
    /// What it is.
    pub meaning: &'static str,
}

impl MetricDoc {
    /// The documentation of the metric `name`, if it is one.
    pub fn of(name: &str) -> Option<&'static MetricDoc> {
        METRIC_DOCS.iter().find(|d| d.name == name)
    }
}

/// Accumulates [`Metrics`] over every sample of a run.
#[derive(Clone, Debug)]
pub struct MetricsRecorder {
    /// False for a run that tracks no reference (open loop, a path follower): its tracking
    /// metrics (errors, |e|/kb, the barrier) are NaN / `None`, written `null`.
    tracking: bool,
    windows: MetricWindows,
    h: f64,
    /// 1/h, for the input rates (a multiplication per sample, not a division).
    inv_h: f64,
    earth: [Rms; 3],
    body: [Rms; 3],
    norm: Rms,
    max_earth: [f64; 3],
    max_earth_ss: [f64; 3],
    max_norm_ratio: f64,
    max_axis_ratio: f64,
    max_measured_ratio: f64,
    iabs_tau: [f64; 3],
    max_tau: [f64; 3],
    eso: [Rms; 5],
    dist: [Rms; 5],
    violation: Option<f64>,
    limits: [Option<f64>; 3],
    saturated: [u64; 3],
    /// Whether the last sample added counted in `saturated`,
    /// `fin_saturated`: its hold \[t, t + h) is not yet run time.
    last_saturated: [bool; 5],
    rate: [Rms; 3],
    previous_applied: Option<[f64; 3]>,
    /// Index of the controller's D̂ channels (`Du_hat` … `Dr_hat`) among its
    /// channels, learnt when the run starts.
    d_hat: [Option<usize>; 5],
    /// max G_ψ, max G_θ (NaN before the first sample).
    max_loop_gain: [f64; 2],
    /// Index of the `loop_gain_psi`, `loop_gain_theta` channels, if any.
    loop_gain: [Option<usize>; 2],
    /// Samples in the barrier fallback.
    fallback: u64,
    /// Index of the `barrier_fallback` channel, if any.
    fallback_channel: Option<usize>,
    /// Index of the plant inputs `delta_r_cmd`, `delta_s_cmd`, if any.
    fin_inputs: [Option<usize>; 2],
    /// The fin limit the `sat_time_delta_*` count against \[rad\].
    fin_limit: f64,
    /// Samples with the rudder, stern-plane command at the fin stop.
    fin_saturated: [u64; 2],
    /// The waypoint path's segments with their active one, if the run is on one.
    path: Option<SegmentPath>,
    /// RMS of y_e, z_e and the largest sqrt(y_e² + z_e²) (steady window).
    path_errors: [Rms; 2],
    path_max: f64,
}

/// The channels of the loop gains G_ψ, G_θ (docs/model.md §13.3).
const LOOP_GAIN_CHANNELS: [&str; 2] =
    columns::names([columns::LOOP_GAIN_PSI, columns::LOOP_GAIN_THETA]);
/// REMUS 100's fin commands among the plant inputs (docs/remus100.md §10).
const FIN_INPUTS: [&str; 2] = columns::names([columns::DELTA_R_CMD, columns::DELTA_S_CMD]);
/// The channel that is 1 while the barrier fallback is engaged (§13.5).
const FALLBACK_CHANNEL: &str = columns::BARRIER_FALLBACK.name;

/// The channels holding the observer estimates D̂ the `eso_rmse_*` metrics compare with D.
const D_HAT_CHANNELS: [&str; 5] = columns::names(columns::D_HAT);

impl MetricsRecorder {
    /// The recorder for a run of `scenario` (its windows, step and actuator
    /// limits, and its waypoint path for the path metrics) by a trajectory
    /// tracker.
    pub fn for_scenario(scenario: &crate::Scenario) -> Self {
        let path = match &scenario.trajectory {
            TrajectorySpec::Waypoints(w) => {
                let radius = scenario
                    .controller
                    .alos
                    .unwrap_or_default()
                    .switching_radius;
                SegmentPath::new(w.waypoints().iter().map(|p| p.position()).collect(), radius)
                    .ok()
                    .map(SegmentPath::switching_past_the_end)
            }
            _ => None,
        };
        Self {
            tracking: !scenario.is_open_loop(),
            path,
            fin_limit: scenario.vehicle.torpedo.fin_limit,
            ..Self::new(scenario.metrics, scenario.simulation.step)
                .with_limits(scenario.actuators.limits())
        }
    }

    /// The recorder for the run of `kind` on `scenario`
    /// ([`Self::for_scenario`]; a path follower's tracking metrics are null).
    pub fn for_run(scenario: &crate::Scenario, kind: ControllerKind) -> Self {
        Self {
            tracking: kind != ControllerKind::Alos && !scenario.is_open_loop(),
            ..Self::for_scenario(scenario)
        }
    }

    /// Count time at these magnitude limits (τu, τq, τr) in `sat_time_*`.
    pub fn with_limits(self, limits: [Option<f64>; 3]) -> Self {
        Self { limits, ..self }
    }

    /// A recorder for samples spaced `h` apart, without actuator limits.
    pub fn new(windows: MetricWindows, h: f64) -> Self {
        Self {
            tracking: true,
            windows,
            h,
            inv_h: 1.0 / h,
            earth: [Rms::default(); 3],
            body: [Rms::default(); 3],
            norm: Rms::default(),
            max_earth: [0.0; 3],
            max_earth_ss: [0.0; 3],
            max_norm_ratio: 0.0,
            max_axis_ratio: 0.0,
            max_measured_ratio: 0.0,
            iabs_tau: [0.0; 3],
            max_tau: [0.0; 3],
            eso: [Rms::default(); 5],
            dist: [Rms::default(); 5],
            violation: None,
            limits: [None; 3],
            saturated: [0; 3],
            last_saturated: [false; 5],
            rate: [Rms::default(); 3],
            previous_applied: None,
            d_hat: [None; 5],
            max_loop_gain: [f64::NAN; 2],
            loop_gain: [None; 2],
            fallback: 0,
            fallback_channel: None,
            fin_inputs: [None; 2],
            fin_limit: DELTA_MAX,
            fin_saturated: [0; 2],
            path: None,
            path_errors: [Rms::default(); 2],
            path_max: f64::NAN,
        }
    }

    /// Learn where the controller's D̂ channels are.
    pub fn start(&mut self, layout: &Layout<'_>) {
        let find = |name: &str| layout.channels.iter().position(|c| c == name);
        self.d_hat = D_HAT_CHANNELS.map(find);
        self.loop_gain = LOOP_GAIN_CHANNELS.map(find);
        self.fallback_channel = find(FALLBACK_CHANNEL);
        self.fin_inputs = FIN_INPUTS.map(|name| layout.inputs.iter().position(|c| c == name));
    }

    /// Add one sample. Errors and kb(t) are the loop's, from the true state.
    pub fn add(&mut self, s: &Frame) {
        let p = s.state.position();
        let steady = s.t >= self.windows.steady_after;
        let errors = &s.errors;
        let e = errors.e;
        let kb = s.barrier.kb;
        let inv_kb = 1.0 / kb;
        for i in 0..3 {
            let earth = p[i] - s.reference.p[i];
            max_abs(&mut self.max_earth[i], earth);
            if steady {
                self.earth[i].add(earth);
                self.body[i].add(e[i]);
                max_abs(&mut self.max_earth_ss[i], earth);
            }
            self.max_axis_ratio = self.max_axis_ratio.max(e[i].abs() * inv_kb);
        }
        let norm = errors.norm_sq().sqrt();
        if steady {
            self.norm.add(norm);
        }
        self.max_norm_ratio = self.max_norm_ratio.max(norm * inv_kb);
        // The controller's view: its error of the measured state.
        let measured_norm = s.measured_errors.norm_sq().sqrt();
        self.max_measured_ratio = self.max_measured_ratio.max(measured_norm * inv_kb);
        if norm >= kb && self.violation.is_none() {
            self.violation = Some(s.t);
        }
        let tau = s.applied.to_array();
        let commanded = s.commanded.to_array();
        for (i, (tau_i, limit)) in tau.into_iter().zip(self.limits).enumerate() {
            self.iabs_tau[i] += self.h * tau_i.abs();
            max_abs(&mut self.max_tau[i], tau_i);
            if let Some(prev) = self.previous_applied {
                self.rate[i].add((tau_i - prev[i]) * self.inv_h);
            }
            let at_limit = limit.is_some_and(|l| commanded[i].abs() >= l);
            self.saturated[i] += u64::from(at_limit);
            self.last_saturated[i] = at_limit;
        }
        self.previous_applied = Some(tau);
        // f64::max skips NaN: the first finite gain replaces the initial NaN.
        for (max, channel) in self.max_loop_gain.iter_mut().zip(self.loop_gain) {
            if let Some(j) = channel {
                *max = max.max(s.channels[j]);
            }
        }
        if let Some(j) = self.fallback_channel {
            self.fallback += u64::from(s.channels[j] != 0.0);
        }
        for (i, (count, input)) in self
            .fin_saturated
            .iter_mut()
            .zip(self.fin_inputs)
            .enumerate()
        {
            let at_stop = input.is_some_and(|j| s.inputs[j].abs() >= self.fin_limit);
            *count += u64::from(at_stop);
            self.last_saturated[3 + i] = at_stop;
        }
        if let Some(path) = &mut self.path {
            // Every sample moves the active segment on; the steady ones count.
            let e = path.update(p);
            if steady {
                self.path_errors[0].add(e.cross);
                self.path_errors[1].add(e.vertical);
                self.path_max = self.path_max.max(e.cross.hypot(e.vertical));
            }
        }
        if s.t >= self.windows.observer_after {
            for i in 0..5 {
                let d_hat = self.d_hat[i].map_or(f64::NAN, |j| s.channels[j]);
                self.eso[i].add(d_hat - s.lumped[i]);
                self.dist[i].add(s.lumped[i]);
            }
        }
    }

    /// The metrics of the samples seen so far.
    pub fn metrics(&self) -> Metrics {
        let [ex, ey, ez] = self.earth.map(|r| r.value());
        let [bx, by, bz] = self.body.map(|r| r.value());
        let [mx, my, mz] = self.max_earth;
        let steady_seen = self.earth[0].n > 0;
        let ss = |x: f64| if steady_seen { x } else { f64::NAN };
        // A tracking metric: NaN for a run without a reference.
        let tr = |x: f64| if self.tracking { x } else { f64::NAN };
        let [eu, ev, ew, eq, er] = self.eso.map(|r| r.value());
        let [du, dv, dw, dq, dr] = self.dist.map(|r| r.value());
        // Each sample at the limit counts its hold h, but the last one's
        // lies past the run: at most the run's length.
        let sat_time =
            |i: usize, count: u64| (count - u64::from(self.last_saturated[i])) as f64 * self.h;
        Metrics {
            rmse_x: tr(ex),
            rmse_y: tr(ey),
            rmse_z: tr(ez),
            rmse_xe: tr(bx),
            rmse_ye: tr(by),
            rmse_ze: tr(bz),
            rmse_norm: tr(self.norm.value()),
            max_abs_x: tr(mx),
            max_abs_y: tr(my),
            max_abs_z: tr(mz),
            max_abs_x_ss: tr(ss(self.max_earth_ss[0])),
            max_abs_y_ss: tr(ss(self.max_earth_ss[1])),
            max_abs_z_ss: tr(ss(self.max_earth_ss[2])),
            max_norm_over_kb: tr(self.max_norm_ratio),
            max_axis_over_kb: tr(self.max_axis_ratio),
            iabs_tau_u: self.iabs_tau[0],
            iabs_tau_q: self.iabs_tau[1],
            iabs_tau_r: self.iabs_tau[2],
            max_abs_tau_u: self.max_tau[0],
            max_abs_tau_q: self.max_tau[1],
            max_abs_tau_r: self.max_tau[2],
            eso_rmse_du: eu,
            du_rms: du,
            eso_rmse_dv: ev,
            dv_rms: dv,
            eso_rmse_dw: ew,
            dw_rms: dw,
            eso_rmse_dq: eq,
            dq_rms: dq,
            eso_rmse_dr: er,
            dr_rms: dr,
            sat_time_tau_u: sat_time(0, self.saturated[0]),
            sat_time_tau_q: sat_time(1, self.saturated[1]),
            sat_time_tau_r: sat_time(2, self.saturated[2]),
            sat_time_delta_r: sat_time(3, self.fin_saturated[0]),
            sat_time_delta_s: sat_time(4, self.fin_saturated[1]),
            rate_rms_tau_u: self.rate[0].value(),
            rate_rms_tau_q: self.rate[1].value(),
            rate_rms_tau_r: self.rate[2].value(),
            barrier_violated: self.tracking.then_some(self.violation.is_some()),
            barrier_violation_time: self.violation.filter(|_| self.tracking),
            max_measured_norm_over_kb: tr(self.max_measured_ratio),
            max_loop_gain_psi: self.loop_gain[0].map(|_| self.max_loop_gain[0]),
            max_loop_gain_theta: self.loop_gain[1].map(|_| self.max_loop_gain[1]),
            barrier_fallback_time: self.fallback as f64 * self.h,
            path_cross_rms: self.path.as_ref().map(|_| self.path_errors[0].value()),
            path_vertical_rms: self.path.as_ref().map(|_| self.path_errors[1].value()),
            path_max: self.path.as_ref().map(|_| self.path_max),
        }
    }
}

impl Recorder for MetricsRecorder {
    fn start(&mut self, layout: &Layout<'_>) -> std::io::Result<()> {
        MetricsRecorder::start(self, layout);
        Ok(())
    }

    fn record(&mut self, frame: &Frame) -> std::io::Result<()> {
        self.add(frame);
        Ok(())
    }
}

#[cfg(test)]
mod doc_tests {
    use super::*;
    use auvtrack_core::BodyErrors;

    #[test]
    fn labels_end_with_the_unit_and_are_distinct() {
        for d in METRIC_DOCS {
            let bracket = d
                .label
                .rsplit_once(" [")
                .map(|(_, u)| u.trim_end_matches(']'));
            match d.unit {
                "-" => assert_eq!(bracket, None, "{}: {:?} has a unit", d.name, d.label),
                unit => assert_eq!(bracket, Some(unit), "{}: {:?}", d.name, d.label),
            }
            assert_eq!(MetricDoc::of(d.name), Some(&d));
        }
        let mut labels: Vec<&str> = METRIC_DOCS.iter().map(|d| d.label).collect();
        labels.sort_unstable();
        labels.dedup();
        assert_eq!(labels.len(), METRIC_DOCS.len(), "two metrics share a label");
        assert_eq!(MetricDoc::of("rmse_w"), None);
    }

    /// A frame 0.1 m north of a reference moving north under kb = 1 m,
    /// whose measured north position is `measured_x`.
    fn frame(t: f64, measured_x: f64) -> Frame {
        let mut f = Frame {
            t,
            ..Frame::default()
        };
        f.state.x = 0.1;
        f.reference.dp = [1.0, 0.0, 0.0];
        f.desired = auvtrack_core::DesiredMotion::from_reference(&f.reference);
        f.errors = BodyErrors::new(&f.state, &f.reference, &f.desired);
        f.barrier.kb = 1.0;
        f.measured = f.state;
        f.measured.x = measured_x;
        f.measured_errors = BodyErrors::new(&f.measured, &f.reference, &f.desired);
        f
    }

    /// A run at the limit throughout was there for its length, not for
    /// one period more: the last sample's hold lies past the run.
    #[test]
    fn saturation_time_is_at_most_the_run() {
        let h = crate::Scenario::default().simulation.step;
        let mut m = MetricsRecorder::for_scenario(&crate::Scenario::default()).with_limits([
            Some(1.0),
            None,
            None,
        ]);
        for k in 0..6 {
            let mut f = frame(k as f64 * h, 0.1);
            f.commanded.tau_u = if k == 2 { 0.5 } else { -2.0 };
            m.add(&f);
        }
        // Six samples span 5 h; sample 2 was below the limit.
        assert_eq!(m.metrics().sat_time_tau_u, 4.0 * h);
        let mut f = frame(6.0 * h, 0.1);
        f.commanded.tau_u = 0.0;
        m.add(&f);
        assert_eq!(
            m.metrics().sat_time_tau_u,
            5.0 * h,
            "sample 5's hold is now run time"
        );
        assert_eq!(m.metrics().sat_time_tau_q, 0.0);
    }

    #[test]
    fn the_measured_barrier_ratio_is_its_own_metric() {
        let mut m = MetricsRecorder::for_scenario(&crate::Scenario::default());
        m.add(&frame(0.0, 0.5));
        m.add(&frame(0.01, 0.3));
        let got = m.metrics();
        assert!(
            (got.max_measured_norm_over_kb - 0.5).abs() < 1e-15,
            "{got:?}"
        );
        assert!(
            (got.max_norm_over_kb - 0.1).abs() < 1e-15,
            "true error 0.1 m: {got:?}"
        );
        // Ideal sensors: the controller measured the truth, the two agree.
        let mut ideal = MetricsRecorder::for_scenario(&crate::Scenario::default());
        ideal.add(&frame(0.0, 0.1));
        let got = ideal.metrics();
        assert_eq!(got.max_measured_norm_over_kb, got.max_norm_over_kb);
        assert!((got.max_norm_over_kb - 0.1).abs() < 1e-15);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every metric a different value of its kind.
    fn distinct() -> Vec<(&'static str, MetricValue)> {
        Metrics::default()
            .entries()
            .iter()
            .enumerate()
            .map(|(i, (name, template))| {
                let x = i as f64 + 0.5;
                let value = match template {
                    MetricValue::Number(_) => MetricValue::Number(x),
                    MetricValue::Flag(_) => MetricValue::Flag(Some(i % 2 == 0)),
                    MetricValue::Time(_) => MetricValue::Time(Some(x)),
                };
                (*name, value)
            })
            .collect()
    }

    #[test]
    fn entries_read_back_into_the_same_metrics() {
        let values = distinct();
        let m = Metrics::from_entries(&values).unwrap();
        assert_eq!(m.entries().to_vec(), values);
        assert_eq!(m.rmse_x, 0.5);
        assert_eq!(m.path_max, Some(47.5));
        let missing = Metrics::from_entries(&values[1..]).unwrap_err();
        assert_eq!(missing, "metric `rmse_x` missing");
        let mut twice = values.clone();
        twice[0] = values[1];
        let twice = Metrics::from_entries(&twice).unwrap_err();
        assert_eq!(twice, "metric `rmse_y` given twice");
        let mut unknown = values.clone();
        unknown[3].0 = "rmse_w";
        let unknown = Metrics::from_entries(&unknown).unwrap_err();
        assert!(unknown.contains("metric `rmse_w`: unknown"), "{unknown}");
        let mut wrong = values.clone();
        wrong[0].1 = MetricValue::Flag(Some(true));
        let wrong = Metrics::from_entries(&wrong).unwrap_err();
        assert!(wrong.contains("metric `rmse_x`"), "{wrong}");
    }
}
