//! The reference of every scenario key: [`KEYS`] documents each leaf key
//! (unit and meaning), [`leaf_keys`] lists the leaf keys a scenario really
//! serializes to, and [`reference_markdown`] renders the key table of the book
//! with the defaults read from the serialized defaults.
//!
//! Keys that repeat are written as patterns: `disturbance.<ch>.…` stands for
//! the five channels `u`, `v`, `w`, `q`, `r`, and `[i]` for any index of a
//! list of tables (`terms[i]`, `waypoints[i]`). The test `tests/keys.rs`
//! checks that [`KEYS`] and the serialized scenarios name the same keys and
//! that the book (`docs/book/src/reference/scenario-keys.md`) holds the current table.

use auvtrack_core::StraightLine;

use crate::keypath::{KeyPath, Segment};
use crate::scenario::{Scenario, TrajectorySpec};

/// Documentation of one leaf key (or key pattern) of a scenario file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KeyDoc {
    /// Dotted key path, possibly a pattern with `<ch>` and `[i]`.
    pub key: &'static str,
    /// SI unit in brackets, `-` for dimensionless numbers, counts and text.
    pub unit: &'static str,
    /// What the value means.
    pub meaning: &'static str,
}

const fn doc(key: &'static str, unit: &'static str, meaning: &'static str) -> KeyDoc {
    KeyDoc { key, unit, meaning }
}

/// Unit of a per-channel disturbance force or moment.
const FORCE_OR_MOMENT: &str = "[N] (u, v, w), [N·m] (q, r)";

/// Every leaf key of a scenario file, in file order.
pub const KEYS: &[KeyDoc] = &[
    doc(
        "name",
        "-",
        "short name (used for the default output folder `runs/<name>`); a folder name, no `/`",
    ),
    doc("description", "-", "one-line description"),
    // simulation
    doc(
        "simulation.step",
        "[s]",
        "controller period h (also the TD and RLESO step)",
    ),
    doc(
        "simulation.duration",
        "[s]",
        "duration T; samples k = 0 … round(T/h)",
    ),
    doc(
        "simulation.substeps",
        "-",
        "plant RK4 steps per control period (≥ 1); the input is held over the period; at most 1000",
    ),
    doc(
        "simulation.decimation",
        "-",
        "write one CSV row every this many samples (≥ 1)",
    ),
    doc(
        "simulation.pitch_limit",
        "[rad]",
        "A run stops when |θ| reaches this angle (the kinematics are singular at 90°); in (0, π/2)",
    ),
    doc(
        "simulation.pitch_limit_deg",
        "[deg]",
        "the same limit in degrees, read into `pitch_limit` (which `scenario.toml` holds); give one of the two",
    ),
    // model.nominal
    doc(
        "model.nominal.m11",
        "[kg]",
        "surge inertia m − X_u̇ known to the controllers",
    ),
    doc("model.nominal.m22", "[kg]", "sway inertia m − Y_v̇"),
    doc("model.nominal.m33", "[kg]", "heave inertia m − Z_ẇ"),
    doc("model.nominal.m55", "[kg·m²]", "pitch inertia I_y − M_q̇"),
    doc("model.nominal.m66", "[kg·m²]", "yaw inertia I_z − N_ṙ"),
    doc("model.nominal.d11", "[kg/s]", "−X_u, linear surge damping"),
    doc("model.nominal.d22", "[kg/s]", "−Y_v, linear sway damping"),
    doc("model.nominal.d33", "[kg/s]", "−Z_w, linear heave damping"),
    doc(
        "model.nominal.d55",
        "[kg·m²/s]",
        "−M_q, linear pitch damping",
    ),
    doc("model.nominal.d66", "[kg·m²/s]", "−N_r, linear yaw damping"),
    doc(
        "model.nominal.du2",
        "[kg/m]",
        "−X_u|u|, quadratic surge damping",
    ),
    doc(
        "model.nominal.dv2",
        "[kg/m]",
        "−Y_v|v|, quadratic sway damping",
    ),
    doc(
        "model.nominal.dw2",
        "[kg/m]",
        "−Z_w|w|, quadratic heave damping",
    ),
    doc(
        "model.nominal.dq2",
        "[kg·m²]",
        "−M_q|q|, quadratic pitch damping",
    ),
    doc(
        "model.nominal.dr2",
        "[kg·m²]",
        "−N_r|r|, quadratic yaw damping",
    ),
    doc(
        "model.nominal.gm",
        "[N·m]",
        "ρ g ∇ GM_L, pitch restoring coefficient (≥ 0)",
    ),
    // model.true_factors
    doc(
        "model.true_factors.m11",
        "-",
        "factor on m11: the simulated plant's m11 = factor × nominal m11",
    ),
    doc("model.true_factors.m22", "-", "factor on m22"),
    doc("model.true_factors.m33", "-", "factor on m33"),
    doc("model.true_factors.m55", "-", "factor on m55"),
    doc("model.true_factors.m66", "-", "factor on m66"),
    doc("model.true_factors.d11", "-", "factor on d11"),
    doc("model.true_factors.d22", "-", "factor on d22"),
    doc("model.true_factors.d33", "-", "factor on d33"),
    doc("model.true_factors.d55", "-", "factor on d55"),
    doc("model.true_factors.d66", "-", "factor on d66"),
    doc("model.true_factors.du2", "-", "factor on du2"),
    doc("model.true_factors.dv2", "-", "factor on dv2"),
    doc("model.true_factors.dw2", "-", "factor on dw2"),
    doc("model.true_factors.dq2", "-", "factor on dq2"),
    doc("model.true_factors.dr2", "-", "factor on dr2"),
    doc("model.true_factors.gm", "-", "factor on gm"),
    // disturbance
    doc(
        "disturbance.<ch>.offset",
        FORCE_OR_MOMENT,
        "constant part of the channel's external force or moment; a REMUS 100 scenario takes none: what its file omits of `[disturbance]` is zero, and a non-zero value is refused",
    ),
    doc(
        "disturbance.<ch>.terms[i].amplitude",
        FORCE_OR_MOMENT,
        "amplitude of sinusoid i of the channel",
    ),
    doc(
        "disturbance.<ch>.terms[i].omega",
        "[rad/s]",
        "angular frequency of sinusoid i",
    ),
    doc(
        "disturbance.<ch>.terms[i].phase",
        "[rad]",
        "phase of sinusoid i (may be omitted: 0); radians, |value| ≤ 2π (more is refused as likely degrees)",
    ),
    doc(
        "disturbance.<ch>.terms[i].kind",
        "-",
        "`sin` or `cos`: amplitude · sin|cos(omega t + phase), written `\"sin\"` or `\"cos\"`",
    ),
    // trajectory
    doc(
        "trajectory.kind",
        "-",
        "reference kind: helix, line or waypoints; needed in any `[trajectory]` table",
    ),
    doc("trajectory.radius", "[m]", "(helix) radius R > 0"),
    doc(
        "trajectory.omega",
        "[rad/s]",
        "(helix) angular rate ω (positive: clockwise seen from above, i.e. turning from north to east)",
    ),
    doc(
        "trajectory.descent_rate",
        "[m/s]",
        "(helix) descent rate ż (positive: downwards)",
    ),
    doc(
        "trajectory.center",
        "[m]",
        "(helix) centre (c_x, c_y, c_z); c_z is the depth at t = 0, written [c_x, c_y, c_z]",
    ),
    doc(
        "trajectory.start",
        "[m]",
        "(line) position (x0, y0, z0) at t = 0, written [x0, y0, z0]",
    ),
    doc(
        "trajectory.heading",
        "[rad]",
        "(line) horizontal course χ, measured from north towards east; radians, |value| ≤ 2π (more is refused as likely degrees)",
    ),
    doc(
        "trajectory.speed",
        "[m/s]",
        "(line) horizontal speed V = ρd, must be positive; (waypoints) constant speed along the path that times the waypoints, exclusive with their `t` (> 0): straight legs at V, each corner blended by a C² quintic (docs/remus100.md §12), `interpolation` then does not apply; none by default (timed by `t`)",
    ),
    doc(
        "trajectory.depth_rate",
        "[m/s]",
        "(line) depth rate ż (positive: downwards)",
    ),
    doc(
        "trajectory.interpolation",
        "-",
        "(waypoints) how timed waypoints are joined: `bounded_hermite` (default) or `natural_spline`, written `\"bounded_hermite\"` (C² quintic pieces that leave the waypoints' bounding box by at most 10 % of the shortest leg and keep moving through corners) or `\"natural_spline\"` (C² cubic spline per axis, which overshoots corners)",
    ),
    doc(
        "trajectory.corner_radius",
        "[m]",
        "(waypoints, with `speed`) corner radius of a speed-timed path (0 when omitted): each corner is cut at the tangent distance min(R tan(α/2), half of either leg) for the turning angle α (≥ 0; 0 gives sharp corners)",
    ),
    doc(
        "trajectory.waypoints[i].t",
        "[s]",
        "(waypoints) time the reference passes the waypoint (omitted with `speed`); at least two, strictly increasing",
    ),
    doc(
        "trajectory.waypoints[i].x",
        "[m]",
        "(waypoints) north position of waypoint i",
    ),
    doc(
        "trajectory.waypoints[i].y",
        "[m]",
        "(waypoints) east position of waypoint i",
    ),
    doc(
        "trajectory.waypoints[i].z",
        "[m]",
        "(waypoints) depth of waypoint i, positive down",
    ),
    // initial
    doc(
        "vehicle.kind",
        "-",
        "`wl2` (default) or `remus100`: the paper's 5-DOF model or the 6-DOF REMUS 100 with propeller, rudder and stern planes (docs/remus100.md)",
    ),
    doc(
        "vehicle.nominal_speed",
        "[m/s]",
        "REMUS 100: the design speed U0 of the controllers' nominal 5-DOF model (`Remus100::nominal_params`, docs/remus100.md §7)",
    ),
    doc(
        "vehicle.torpedo.length",
        "[m]",
        "hull length L (REMUS-type vehicle) (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.diameter",
        "[m]",
        "hull diameter (< length: a prolate spheroid) (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.z_g",
        "[m]",
        "centre of gravity below the body origin z_g (> 0: stable in roll and pitch) (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.cd_hull",
        "-",
        "hull drag coefficient on the frontal area (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.fin_x",
        "[m]",
        "x of the rudder and stern planes (behind the origin: < 0, on the hull: ≥ −L/2); the fins must lie behind the centre (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.fin_area",
        "[m²]",
        "area of one fin (two fins make the rudder, two the stern plane) (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.cl_delta_r",
        "[1/rad]",
        "rudder lift slope (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.cl_delta_s",
        "[1/rad]",
        "stern-plane lift slope (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.t_surge",
        "[s]",
        "surge linear-damping time constant (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.t_sway",
        "[s]",
        "sway (and heave) linear-damping time constant (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.t_yaw",
        "[s]",
        "yaw linear-damping time constant (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.zeta_roll",
        "-",
        "relative damping ratio of roll (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.zeta_pitch",
        "-",
        "relative damping ratio of pitch (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.fin_limit",
        "[rad]",
        "fin amplitude limit (< π/2) (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.rpm_limit",
        "[rpm]",
        "propeller speed limit (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.fin_time_constant",
        "[s]",
        "fin actuator time constant (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.rpm_time_constant",
        "[s]",
        "propeller actuator time constant (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.prop_diameter",
        "[m]",
        "propeller diameter (< diameter) (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.thrust_deduction",
        "-",
        "thrust-deduction number t, 0 ≤ t < 1 (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.wake_factor",
        "-",
        "advance-speed factor 1 − w (V_a = factor · U) (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.ja_max",
        "-",
        "advance number at which `kt_max` and `kq_max` hold (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.kt_0",
        "-",
        "thrust coefficient at J = 0 (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.kt_max",
        "-",
        "thrust coefficient at J = `ja_max` (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.kq_0",
        "-",
        "torque coefficient at J = 0 (docs/remus100.md §2.1)",
    ),
    doc(
        "vehicle.torpedo.kq_max",
        "-",
        "torque coefficient at J = `ja_max` (docs/remus100.md §2.1)",
    ),
    doc("initial.x", "[m]", "initial north position"),
    doc("initial.y", "[m]", "initial east position"),
    doc("initial.z", "[m]", "initial depth, positive down"),
    doc(
        "initial.theta",
        "[rad]",
        "pitch angle, positive nose up; radians, |value| ≤ 2π (more is refused as likely degrees)",
    ),
    doc(
        "initial.psi",
        "[rad]",
        "yaw angle (unwrapped), from north towards east; radians, |value| ≤ 2π (more is refused as likely degrees)",
    ),
    doc("initial.u", "[m/s]", "initial surge velocity"),
    doc("initial.v", "[m/s]", "initial sway velocity"),
    doc("initial.w", "[m/s]", "initial heave velocity"),
    doc("initial.q", "[rad/s]", "initial pitch rate"),
    doc("initial.r", "[rad/s]", "initial yaw rate"),
    doc("initial.phi", "[rad]", "roll angle (REMUS 100)"),
    doc("initial.p", "[rad/s]", "roll rate (REMUS 100)"),
    doc(
        "initial.delta_r",
        "[rad]",
        "rudder state (REMUS 100), within ±15°",
    ),
    doc(
        "initial.delta_s",
        "[rad]",
        "stern-plane state (REMUS 100), within ±15°",
    ),
    doc(
        "initial.n",
        "[rpm]",
        "propeller state (REMUS 100), within ±1525 rpm",
    ),
    doc(
        "controller.kind",
        "-",
        "the backstepping ADRC/SMC pair (default) or an open-loop schedule: `backstepping` or `open_loop` (the schedule, no feedback; no barrier rule)",
    ),
    doc(
        "controller.schedule[i].t",
        "[s]",
        "open loop: time from which the row applies (from the first sample at or after t; rows in time order)",
    ),
    doc(
        "controller.schedule[i].tau_u",
        "[N]",
        "open loop: surge force (WL-II) of the row",
    ),
    doc(
        "controller.schedule[i].tau_q",
        "[N·m]",
        "open loop: pitch moment (WL-II) of the row",
    ),
    doc(
        "controller.schedule[i].tau_r",
        "[N·m]",
        "open loop: yaw moment (WL-II) of the row",
    ),
    doc(
        "controller.schedule[i].delta_r",
        "[rad]",
        "open loop: rudder command (REMUS 100) of the row (bypasses the allocation)",
    ),
    doc(
        "controller.schedule[i].delta_s",
        "[rad]",
        "open loop: stern-plane command (REMUS 100) of the row",
    ),
    doc(
        "controller.schedule[i].n",
        "[rpm]",
        "open loop: propeller command (REMUS 100) of the row",
    ),
    // controller.gains
    doc(
        "controller.gains.k1",
        "[1/s]",
        "x-channel (surge virtual control) gain",
    ),
    doc(
        "controller.gains.k2",
        "[1/s]",
        "y-channel (desired yaw error) gain",
    ),
    doc(
        "controller.gains.k3",
        "[1/s]",
        "z-channel (desired pitch) gain",
    ),
    doc("controller.gains.k4", "[1/s]", "pitch virtual-error gain"),
    doc("controller.gains.k5", "[1/s]", "yaw virtual-error gain"),
    doc("controller.gains.k6", "[1/s]", "surge velocity-error gain"),
    doc("controller.gains.k7", "[1/s]", "pitch-rate error gain"),
    doc("controller.gains.k8", "[1/s]", "yaw-rate error gain"),
    doc(
        "controller.gains.beta",
        "[1/s²]",
        "β in k̄ = sqrt((k̇b/kb)² + β)",
    ),
    doc(
        "controller.gains.sigma_max",
        "-",
        "clip on the two asin arguments, in (0, 1)",
    ),
    // controller.td
    doc(
        "controller.td.r1",
        "[m/s³]",
        "TD acceleration factor: R1 for u_d (surge)",
    ),
    doc(
        "controller.td.r2",
        "[rad/s³]",
        "TD acceleration factor: R2 for q_d (pitch rate)",
    ),
    doc(
        "controller.td.r3",
        "[rad/s³]",
        "TD acceleration factor: R3 for r_d (yaw rate)",
    ),
    doc(
        "controller.td.h0",
        "[s]",
        "TD filter factor h0, ≥ h; left out (`None`): h0 = h, the controller step (`simulation.step`)",
    ),
    // controller.observer
    doc(
        "controller.observer.u",
        "[rad/s]",
        "RLESO bandwidth of the surge channel, ω_u (ω·h < 2)",
    ),
    doc(
        "controller.observer.v",
        "[rad/s]",
        "RLESO bandwidth of the sway channel, ω_v",
    ),
    doc(
        "controller.observer.w",
        "[rad/s]",
        "RLESO bandwidth of the heave channel, ω_w",
    ),
    doc(
        "controller.observer.q",
        "[rad/s]",
        "RLESO bandwidth of the pitch-rate channel, ω_q",
    ),
    doc(
        "controller.observer.r",
        "[rad/s]",
        "RLESO bandwidth of the yaw-rate channel, ω_r",
    ),
    // controller.barrier
    doc(
        "controller.barrier.kb0",
        "[m]",
        "position-error bound kb(0)",
    ),
    doc(
        "controller.barrier.kb_inf",
        "[m]",
        "kb(∞); also the BLF weight kc (docs/model.md §16)",
    ),
    doc(
        "controller.barrier.lambda",
        "[1/s]",
        "decay rate λ of kb(t) = (kb0 − kb_inf) e^(−λt) + kb_inf",
    ),
    doc(
        "controller.barrier.on_loss",
        "-",
        "what the ADRC does when |e| approaches kb (`docs/model.md` §13.5): `\"stop\"`: the run ends when |e| reaches kb; `\"quadratic\"`: quadratic Lyapunov terms from |e| ≥ 0.9 kb until |e| ≤ 0.7 kb, the run continues",
    ),
    // controller.smc
    doc(
        "controller.smc.eta_u",
        "[m/s²]",
        "(SMC) switching gain η_u, surge",
    ),
    doc(
        "controller.smc.eta_q",
        "[rad/s²]",
        "(SMC) switching gain η_q, pitch",
    ),
    doc(
        "controller.smc.eta_r",
        "[rad/s²]",
        "(SMC) switching gain η_r, yaw",
    ),
    doc(
        "controller.smc.phi_u",
        "[m/s]",
        "(SMC) boundary-layer width Φ_u",
    ),
    doc(
        "controller.smc.phi_q",
        "[rad/s]",
        "(SMC) boundary-layer width Φ_q",
    ),
    doc(
        "controller.smc.phi_r",
        "[rad/s]",
        "(SMC) boundary-layer width Φ_r",
    ),
    // controller.guidance
    doc(
        "controller.guidance.asin_saturation",
        "-",
        "saturation of σy and μ (the asin arguments): `\"clip\"` (the paper's), `\"tanh\"` or `\"soft\"` (identity up to soft_linear, tanh knee beyond; docs/model.md §13.1)",
    ),
    doc(
        "controller.guidance.soft_linear",
        "-",
        "σ_l: end of the identity part of the `soft` saturation, in (0, σmax) with σmax = `gains.sigma_max`",
    ),
    doc(
        "controller.guidance.lateral_kbar",
        "-",
        "whether k̄ is added to k2, k3 (κ2 = k2 + k̄, κ3 = k3 + k̄) as in the paper: `true` (the paper's) or `false` (κ2 = k2, κ3 = k3; §13.2)",
    ),
    doc(
        "controller.guidance.derivative",
        "-",
        "source of ψ̇e*, θ̇*: `\"analytic\"` (the paper's), `\"td\"` (tracking differentiators on ψe*, θ*) or `\"limited\"` (analytic with the loop gains ∂r_d/∂r, ∂q_d/∂q held below a scheduled limit; §13.3–13.4)",
    ),
    doc(
        "controller.guidance.max_loop_gain",
        "-",
        "loop-gain limit G_max while the position error is large (`limited` only): while |e| ≥ loop_gain_error, > 0",
    ),
    doc(
        "controller.guidance.relaxed_loop_gain",
        "-",
        "loop-gain limit at zero position error (`limited` only), ≥ `max_loop_gain`; at zero attitude error too, linear in between",
    ),
    doc(
        "controller.guidance.loop_gain_error",
        "[m]",
        "|e| at and above which the limit is `max_loop_gain` (`limited` only), > 0",
    ),
    doc(
        "controller.guidance.loop_gain_angle",
        "[rad]",
        "attitude error max(|θ̃|, |ψ̃|) at and above which the limit is `max_loop_gain` (`limited` only), > 0",
    ),
    doc(
        "controller.guidance.angle_td_r",
        "[rad/s²]",
        "speed factor R of the two TDs on ψe*, θ* (`td` only; their h0 is the controller's)",
    ),
    // controller.alos
    doc(
        "controller.alos.look_ahead_h",
        "[m]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) horizontal look-ahead distance Δ_h (> 0); ψ_ref = π_h − β̂ − atan(y_e/Δ_h)",
    ),
    doc(
        "controller.alos.look_ahead_v",
        "[m]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) vertical look-ahead distance Δ_v (> 0); θ_ref = π_v + α̂ + atan(z_e/Δ_v)",
    ),
    doc(
        "controller.alos.gamma_h",
        "-",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) adaptation gain γ_h of the horizontal crab-angle estimate (≥ 0)",
    ),
    doc(
        "controller.alos.gamma_v",
        "-",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) adaptation gain γ_v of the vertical crab-angle estimate (≥ 0)",
    ),
    doc(
        "controller.alos.crab_limit",
        "[rad]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) bound M_θ of the crab-angle estimates (> 0)",
    ),
    doc(
        "controller.alos.switching_radius",
        "[m]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) radius of the sphere around the next waypoint that makes it active (> 0); also the switching of the path metrics",
    ),
    doc(
        "controller.alos.observer_gain",
        "[1/s]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) LOS observer gain K_f (> 0)",
    ),
    doc(
        "controller.alos.yaw_rate_limit",
        "[rad/s]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) limit on the desired yaw rate r_d (> 0)",
    ),
    doc(
        "controller.alos.pitch_frequency",
        "[rad/s]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) pitch loop natural frequency ω_θ (> 0); K_p = M55 ω², K_d = 2 ζ ω M55, K_i = K_p ω/10",
    ),
    doc(
        "controller.alos.pitch_damping",
        "-",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) pitch loop damping ratio ζ_θ (≥ 0)",
    ),
    doc(
        "controller.alos.heading_lambda",
        "[1/s]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) sliding-surface constant λ of the heading autopilot (> 0)",
    ),
    doc(
        "controller.alos.heading_k_d",
        "[1/s]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) heading PID gain K_d on the sliding variable (≥ 0)",
    ),
    doc(
        "controller.alos.heading_k_sigma",
        "[rad/s²]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) heading sliding-mode gain K_σ (≥ 0)",
    ),
    doc(
        "controller.alos.heading_boundary",
        "[rad/s]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) boundary-layer thickness φ_b of the heading autopilot (> 0)",
    ),
    doc(
        "controller.alos.nomoto_gain",
        "[1/s]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) Nomoto gain K (yaw rate per rudder angle) (> 0); the heading model ṙ + r/T = (K/T) δ_r",
    ),
    doc(
        "controller.alos.nomoto_time_constant",
        "[s]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) Nomoto time constant T (> 0)",
    ),
    doc(
        "controller.alos.fin_limit",
        "[rad]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) limit of the rudder and stern-plane commands (> 0)",
    ),
    doc(
        "controller.alos.rpm",
        "[rpm]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) commanded propeller speed n_d (0 … 1525)",
    ),
    doc(
        "controller.alos.rpm_rate",
        "[rpm/s]",
        "(ALOS, REMUS 100 on a waypoint path; the table adds the ALOS run) rate at which the propeller command moves towards n_d (> 0)",
    ),
    // metrics
    doc(
        "metrics.steady_after",
        "[s]",
        "tracking metrics \"after the transient\" use samples with t ≥ this",
    ),
    doc(
        "metrics.observer_after",
        "[s]",
        "observer metrics use samples with t ≥ this",
    ),
    doc(
        "actuators.observer_input",
        "-",
        "which input the RLESOs are fed: `limited` (after the magnitude and rate limits), `commanded`, `lagged` (the limited command through the actuator lags the controller knows: the `time_constant`s here, for REMUS 100 its fin and propeller lags; no faults; docs/remus100.md §6.4) or `applied` (the actuators' output, faults included; REMUS 100: the actuator states)",
    ),
    doc(
        "actuators.<input>.limit",
        "[N] (tau_u), [N·m] (tau_q, tau_r)",
        "magnitude limit |τ| ≤ limit; omitted = none; <input> is tau_u, tau_q or tau_r",
    ),
    doc(
        "actuators.<input>.rate_limit",
        "[N/s] (tau_u), [N·m/s] (tau_q, tau_r)",
        "rate limit |dτ/dt| ≤ rate_limit; omitted = none",
    ),
    doc(
        "actuators.<input>.time_constant",
        "[s]",
        "first-order lag time constant T; omitted = none",
    ),
    doc(
        "actuators.<input>.faults[i].kind",
        "-",
        "`loss_of_effectiveness`, `stuck` or `bias`",
    ),
    doc(
        "actuators.<input>.faults[i].start",
        "[s]",
        "start time of the fault",
    ),
    doc(
        "actuators.<input>.faults[i].end",
        "[s]",
        "end time; omitted = until the end of the run",
    ),
    doc(
        "actuators.<input>.faults[i].factor",
        "-",
        "(loss_of_effectiveness) remaining effectiveness in [0, 1]",
    ),
    doc(
        "actuators.<input>.faults[i].value",
        "[N] or [N·m]",
        "(stuck) the stuck output; (bias) the added output",
    ),
    doc(
        "sensors.seed",
        "-",
        "seed of the noise stream (ChaCha8) of the sensors",
    ),
    doc(
        "sensors.<state>.sigma",
        "unit of the state",
        "standard deviation of the white noise (unit of the state); <state> is x, y, z, theta, psi, u, v, w, q or r",
    ),
    doc(
        "sensors.<state>.bias",
        "unit of the state",
        "constant bias (unit of the state) of the measurement",
    ),
    doc(
        "sensors.<state>.delay",
        "control periods",
        "delay in control periods of the measurement",
    ),
    doc(
        "current.speed.mean",
        "[m/s]",
        "horizontal current speed V0: the constant part",
    ),
    doc(
        "current.speed.amplitude",
        "[m/s]",
        "current speed: amplitude of the sinusoidal variation, V1",
    ),
    doc(
        "current.speed.omega",
        "[rad/s]",
        "angular frequency of the speed variation",
    ),
    doc(
        "current.speed.phase",
        "[rad]",
        "phase of the speed variation; radians, |value| ≤ 2π (more is refused as likely degrees)",
    ),
    doc(
        "current.direction.mean",
        "[rad]",
        "direction β0 the water flows towards, from north towards east: the constant part; radians, |value| ≤ 2π (more is refused as likely degrees)",
    ),
    doc(
        "current.direction.amplitude",
        "[rad]",
        "current direction: amplitude of the sinusoidal variation; radians, |value| ≤ 2π (more is refused as likely degrees)",
    ),
    doc(
        "current.direction.omega",
        "[rad/s]",
        "angular frequency of the direction variation",
    ),
    doc(
        "current.direction.phase",
        "[rad]",
        "phase of the direction variation; radians, |value| ≤ 2π (more is refused as likely degrees)",
    ),
    doc(
        "current.vertical.mean",
        "[m/s]",
        "vertical current w0, positive down: the constant part",
    ),
    doc(
        "current.vertical.amplitude",
        "[m/s]",
        "vertical current: amplitude of the sinusoidal variation",
    ),
    doc(
        "current.vertical.omega",
        "[rad/s]",
        "angular frequency of the vertical variation",
    ),
    doc(
        "current.vertical.phase",
        "[rad]",
        "phase of the vertical variation; radians, |value| ≤ 2π (more is refused as likely degrees)",
    ),
    doc(
        "current.speed.change.t0",
        "[s]",
        "first-order change of the speed's constant part: time the change starts, t0 (≥ 0)",
    ),
    doc(
        "current.speed.change.target",
        "[m/s]",
        "first-order change: value the constant part tends to (unit of the variation): mean + (target − mean)(1 − exp(−(t − t0)/τ)) for t > t0",
    ),
    doc(
        "current.speed.change.time_constant",
        "[s]",
        "first-order change: time constant τ (> 0)",
    ),
    doc(
        "current.direction.change.t0",
        "[s]",
        "first-order change of the direction's constant part: time the change starts, t0 (≥ 0)",
    ),
    doc(
        "current.direction.change.target",
        "[rad]",
        "first-order change: value the constant part tends to (unit of the variation): mean + (target − mean)(1 − exp(−(t − t0)/τ)) for t > t0",
    ),
    doc(
        "current.direction.change.time_constant",
        "[s]",
        "first-order change: time constant τ (> 0)",
    ),
    doc(
        "current.vertical.change.t0",
        "[s]",
        "first-order change of the vertical's constant part: time the change starts, t0 (≥ 0)",
    ),
    doc(
        "current.vertical.change.target",
        "[m/s]",
        "first-order change: value the constant part tends to (unit of the variation): mean + (target − mean)(1 − exp(−(t − t0)/τ)) for t > t0",
    ),
    doc(
        "current.vertical.change.time_constant",
        "[s]",
        "first-order change: time constant τ (> 0)",
    ),
    // montecarlo; <key> is a quoted key path such as "model.true_factors.m11"
    doc(
        "montecarlo.<key>.uniform",
        "unit of the key",
        "`[lo, hi]`: `auvtrack mc` draws the value at key path `<key>` (quoted, e.g. `\"disturbance.u.terms[0].amplitude\"`) uniformly in [lo, hi]",
    ),
    doc(
        "montecarlo.<key>.normal.mean",
        "unit of the key",
        "mean of the untruncated normal distribution of the value at `<key>`",
    ),
    doc(
        "montecarlo.<key>.normal.sd",
        "unit of the key",
        "standard deviation of the untruncated normal (> 0)",
    ),
    doc(
        "montecarlo.<key>.normal.min",
        "unit of the key",
        "lower truncation bound of the normal (optional)",
    ),
    doc(
        "montecarlo.<key>.normal.max",
        "unit of the key",
        "upper truncation bound of the normal (optional); a key with a range limit needs both",
    ),
    doc(
        "montecarlo.<key>.choice",
        "unit of the key",
        "`[a, b, …]`: one of the values, each equally likely (the only form for whole-number keys)",
    ),
];

/// The unit of angle keys: every key in [`KEYS`] with it also accepts a
/// string with its unit (`"30 deg"`, `"30°"`, `"0.5 rad"`).
pub const ANGLE_UNIT: &str = "[rad]";

/// The entry of [`KEYS`] that documents the concrete key path `path`
/// (`disturbance.u.terms[0].phase` → `disturbance.<ch>.terms[i].phase`),
/// if any.
pub fn doc_of(path: &str) -> Option<&'static KeyDoc> {
    let path = KeyPath::parse(path).ok()?;
    let mut pattern = String::new();
    let mut parent: Option<&str> = None;
    for segment in path.segments() {
        match segment {
            Segment::Key(k) => {
                let shown = parent
                    .and_then(repeated)
                    .filter(|(_, members)| members.contains(&k.as_str()))
                    .map_or(k.as_str(), |(ph, _)| ph);
                if !pattern.is_empty() {
                    pattern.push('.');
                }
                pattern.push_str(shown);
                parent = if parent.is_none() { Some(k) } else { Some("") };
            }
            Segment::Index(_) => pattern.push_str("[i]"),
        }
    }
    KEYS.iter().find(|doc| doc.key == pattern)
}

/// True when `path` is an angle key (unit [`ANGLE_UNIT`]).
pub fn is_angle(path: &str) -> bool {
    doc_of(path).is_some_and(|doc| doc.unit == ANGLE_UNIT)
}

/// The number `text` gives for the key `path`, as a command line or a
/// Python call writes it: a plain number in the key's unit, or for an angle
/// key also a string with its unit (radians).
pub fn number_text(path: &str, text: &str) -> Result<f64, String> {
    if let Ok(x) = text.trim().parse::<f64>() {
        return Ok(x);
    }
    if is_angle(path) {
        auvtrack_core::angle::parse(text).map_err(|e| format!("`{text}` is not an angle: {e}"))
    } else {
        Err(format!(
            "`{text}` is not a number (a unit string is accepted for the angle keys, unit {ANGLE_UNIT}, only)"
        ))
    }
}

/// Keys a file may give that a scenario never serializes: each is read
/// into another key (`simulation.pitch_limit_deg` into `pitch_limit`).
pub const READ_ONLY: &[&str] = &["simulation.pitch_limit_deg"];

/// Tables whose members share one layout, written with a placeholder in
/// [`KEYS`]: (parent key, placeholder, member names in display order).
const REPEATED: &[(&str, &str, &[&str])] = &[
    ("disturbance", "<ch>", &["u", "v", "w", "q", "r"]),
    ("actuators", "<input>", &auvtrack_core::linear::TAU_NAMES),
    ("sensors", "<state>", &auvtrack_core::State::FIELDS),
];

/// Placeholder of the key path a `[montecarlo]` entry varies.
const KEY_PATH: &str = "<key>";

/// The placeholder and member list of `parent`, if its members repeat.
fn repeated(parent: &str) -> Option<(&'static str, &'static [&'static str])> {
    REPEATED
        .iter()
        .find(|(p, _, _)| *p == parent)
        .map(|(_, ph, members)| (*ph, *members))
}

/// One serialized leaf: its pattern key, the channel it belongs to (for
/// `disturbance.<ch>.…`) and its value as TOML text.
struct Leaf {
    key: String,
    channel: Option<String>,
    value: String,
}

/// Every leaf of `scenario` as serialized: (pattern key, value as TOML text),
/// in the order of the serialized tables (list elements in list order), one
/// entry per leaf, so a pattern key appears once per channel or element.
///
/// Tables are descended; a list of tables is descended element by element
/// with the index written `[i]` (an empty list of tables has no leaves); any
/// other list, such as `trajectory.center`, is one leaf. The channel tables
/// `disturbance.u` … `disturbance.r` are written `disturbance.<ch>`. Keys
/// whose value is absent (`controller.td.h0` by default) do not appear.
pub fn leaf_keys(scenario: &Scenario) -> Vec<(String, String)> {
    leaves(scenario)
        .into_iter()
        .map(|leaf| (leaf.key, leaf.value))
        .collect()
}

fn leaves(scenario: &Scenario) -> Vec<Leaf> {
    let value = toml::Value::try_from(scenario).expect("a scenario always serializes to TOML");
    let mut out = Vec::new();
    collect(&value, "", None, &mut out);
    out
}

fn collect(value: &toml::Value, key: &str, channel: Option<&str>, out: &mut Vec<Leaf>) {
    match value {
        toml::Value::Table(table) => {
            for (name, child) in table {
                let placeholder = repeated(key)
                    .filter(|(_, members)| members.contains(&name.as_str()))
                    .map(|(ph, _)| ph)
                    .or((key == "montecarlo").then_some(KEY_PATH));
                let (child_key, child_channel) = match (key, placeholder) {
                    (_, Some(ph)) => (format!("{key}.{ph}"), Some(name.as_str())),
                    ("", None) => (name.clone(), channel),
                    (_, None) => (format!("{key}.{name}"), channel),
                };
                collect(child, &child_key, child_channel, out);
            }
        }
        toml::Value::Array(items) if items.iter().all(toml::Value::is_table) => {
            for item in items {
                collect(item, &format!("{key}[i]"), channel, out);
            }
        }
        leaf => out.push(Leaf {
            key: key.to_string(),
            channel: channel.map(str::to_string),
            value: leaf.to_string(),
        }),
    }
}

/// Default text of keys that have no serialized default.
fn unserialized_default(key: &str) -> Option<&'static str> {
    match key {
        "controller.td.h0" => Some("= `simulation.step`"),
        "vehicle.kind" => Some("`\"wl2\"`"),
        "vehicle.nominal_speed" => Some("`1.5`"),
        k if k.starts_with("vehicle.torpedo.") => Some("REMUS 100's (docs/remus100.md §2.1)"),
        "initial.phi" | "initial.p" | "initial.delta_r" | "initial.delta_s" | "initial.n" => {
            Some("`0.0`")
        }
        "controller.kind" => Some("`\"backstepping\"`"),
        k if READ_ONLY.contains(&k) => Some("none (read only)"),
        k if k.starts_with("controller.schedule[i].") => Some("no schedule"),
        "actuators.<input>.limit"
        | "actuators.<input>.rate_limit"
        | "actuators.<input>.time_constant" => Some("none"),
        k if k.starts_with("actuators.<input>.faults[i].") => Some("no faults"),
        k if k.starts_with("trajectory.waypoints[i].") => Some("required"),
        "trajectory.corner_radius" => Some("none (timed by `t`)"),
        k if k.starts_with("current.") && k.contains(".change.") => Some("no change"),
        "trajectory.interpolation" => Some("`\"bounded_hermite\"`"),
        k if k.starts_with("montecarlo.") => Some("no campaign"),
        _ => None,
    }
}

/// The default shown for `key`: the serialized default of the first source
/// that has it (per channel for `disturbance.<ch>` keys).
fn default_text(key: &str, sources: &[Vec<Leaf>]) -> String {
    if key.contains(".terms[i].") {
        return "see `auvtrack scenario show paper`".to_string();
    }
    for leaves in sources {
        let found: Vec<&Leaf> = leaves.iter().filter(|leaf| leaf.key == key).collect();
        match found.as_slice() {
            [] => continue,
            [leaf] if leaf.channel.is_none() => return format!("`{}`", leaf.value),
            per_channel => {
                let mut per_channel = per_channel.to_vec();
                if per_channel
                    .iter()
                    .all(|leaf| leaf.value == per_channel[0].value)
                {
                    return format!("`{}` for each", per_channel[0].value);
                }
                per_channel.sort_by_key(|leaf| member_index(key, leaf.channel.as_deref()));
                let parts: Vec<String> = per_channel
                    .iter()
                    .map(|leaf| {
                        format!("{}: {}", leaf.channel.as_deref().unwrap_or("?"), leaf.value)
                    })
                    .collect();
                return format!("`{}`", parts.join(", "));
            }
        }
    }
    unserialized_default(key)
        .unwrap_or_else(|| panic!("scenario key `{key}` has no serialized or stated default"))
        .to_string()
}

/// Position of a repeated table's member (a channel, input or state) in
/// its display order.
fn member_index(key: &str, member: Option<&str>) -> Option<usize> {
    let parent = key.split('.').next()?;
    let (_, members) = repeated(parent)?;
    members.iter().position(|m| Some(*m) == member)
}

/// A table cell: `|` escaped so it does not end the cell, and `<` outside
/// code spans written `&lt;`, so a placeholder such as `<state>` is text,
/// not an HTML tag.
fn cell(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for (i, part) in text.replace('|', "\\|").split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        if i % 2 == 0 {
            out.push_str(&part.replace('<', "&lt;"));
        } else {
            out.push_str(part);
        }
    }
    out
}

/// The Markdown table `| key | unit | default | meaning |` of every entry of
/// [`KEYS`], as held in the book's key reference between `<!-- keys:begin -->` and
/// `<!-- keys:end -->`.
///
/// Defaults are read from the serialized [`Scenario::default()`], and for the
/// keys of the `line` trajectory from a scenario with the line's default;
/// the waypoint list has no default ("required") and an omitted `h0` is the
/// step.
///
/// # Panics
///
/// If an entry of [`KEYS`] has no default in any of these sources and no
/// stated one (a stale or misspelled entry).
pub fn reference_markdown() -> String {
    let line = Scenario {
        trajectory: TrajectorySpec::Line(StraightLine::default()),
        ..Scenario::default()
    };
    let alos = Scenario {
        controller: crate::scenario::ControllerSection {
            alos: Some(Default::default()),
            ..Default::default()
        },
        ..Scenario::default()
    };
    let sources = [leaves(&Scenario::default()), leaves(&line), leaves(&alos)];
    let mut out = String::from("| key | unit | default | meaning |\n|---|---|---|---|\n");
    for entry in KEYS {
        out.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            entry.key,
            cell(entry.unit),
            cell(&default_text(entry.key, &sources)),
            cell(entry.meaning),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn concrete_paths_find_their_entry_and_angles_take_units() {
        assert_eq!(
            doc_of("disturbance.q.terms[1].phase").map(|d| d.key),
            Some("disturbance.<ch>.terms[i].phase")
        );
        assert_eq!(
            doc_of("sensors.psi.sigma").map(|d| d.key),
            Some("sensors.<state>.sigma")
        );
        assert!(doc_of("initial.nope").is_none());
        for angle in [
            "initial.psi",
            "trajectory.heading",
            "current.direction.mean",
            "controller.schedule[0].delta_r",
            "simulation.pitch_limit",
        ] {
            assert!(is_angle(angle), "{angle}");
        }
        for other in [
            "initial.x",
            "current.speed.mean",
            "simulation.pitch_limit_deg",
        ] {
            assert!(!is_angle(other), "{other}");
        }
        assert_eq!(number_text("initial.psi", "0.25"), Ok(0.25));
        assert_eq!(number_text("initial.psi", "90 deg"), Ok(90f64.to_radians()));
        let bad = number_text("initial.psi", "90 degs").unwrap_err();
        assert!(bad.contains("\"30 deg\", \"30°\" or \"0.5 rad\""), "{bad}");
        let not_angle = number_text("initial.x", "3 deg").unwrap_err();
        assert!(not_angle.contains("angle keys"), "{not_angle}");
    }
}
