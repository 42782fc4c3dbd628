//! Every named quantity a run records, defined once (docs/model.md §21):
//! the per-step CSV's columns, the backstepping controllers' channels and
//! the vehicles' states and inputs. Each [`Column`] carries its name (the
//! CSV header, the reference CSVs' spelling), unit, axes, origin and
//! meaning; the lists below ([`SAMPLE`], [`COMMANDED`], [`TELEMETRY`], …)
//! are made of these constants, so a name is spelled once in the source.

/// The axes a recorded quantity is expressed in (`docs/model.md` §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axes {
    /// Time, not a vector component.
    Time,
    /// Earth frame, North–East–Down (x north, y east, z down).
    Earth,
    /// Body frame (x forward, y starboard, z down).
    Body,
    /// An attitude angle or a scalar that belongs to no frame.
    Scalar,
}

impl Axes {
    /// The word used in the column reference.
    pub fn name(self) -> &'static str {
        match self {
            Self::Time => "time",
            Self::Earth => "earth (NED)",
            Self::Body => "body",
            Self::Scalar => "-",
        }
    }
}

/// Whether a recorded value is of the true plant or of what the controller
/// measured (they differ only with sensor noise, bias or delay,
/// `docs/model.md` §17).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// The simulated (true) plant, or an input.
    True,
    /// Computed by the controller from the measured state.
    Measured,
    /// The reference, or a controller intermediate that depends on nothing measured.
    Reference,
}

impl Origin {
    /// The word used in the column reference.
    pub fn name(self) -> &'static str {
        match self {
            Self::True => "true",
            Self::Measured => "measured",
            Self::Reference => "reference",
        }
    }
}

/// One recorded quantity: name, unit, axes, whether true, measured or
/// reference, and meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Column {
    /// Header name (that of the reference CSVs).
    pub name: &'static str,
    /// SI unit (rpm for a propeller speed), `-` for none.
    pub unit: &'static str,
    /// Axes of the quantity.
    pub axes: Axes,
    /// True plant, measured, or reference.
    pub origin: Origin,
    /// What the value is.
    pub meaning: &'static str,
}

/// The names of `columns`, in order.
pub const fn names<const N: usize>(columns: [Column; N]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = columns[i].name;
        i += 1;
    }
    out
}

/// The table: `IDENT: "name", "unit", Axes, Origin, "meaning";` defines the
/// constant `IDENT` and lists it in [`ALL`].
macro_rules! column_table {
    ($($id:ident: $name:literal, $unit:literal, $axes:ident, $origin:ident, $meaning:literal;)*) => {
        $(
            #[doc = concat!("`", $name, "` \\[", $unit, "\\]: ", $meaning, ".")]
            pub const $id: Column = Column {
                name: $name,
                unit: $unit,
                axes: Axes::$axes,
                origin: Origin::$origin,
                meaning: $meaning,
            };
        )*

        /// Every column of the table, in table order.
        pub const ALL: &[Column] = &[$($id),*];
    };
}

column_table! {
    T: "t", "s", Time, True, "time t = k h";
    X: "x", "m", Earth, True, "north position";
    Y: "y", "m", Earth, True, "east position";
    Z: "z", "m", Earth, True, "depth, positive down";
    THETA: "theta", "rad", Scalar, True, "pitch θ, positive nose up";
    PSI: "psi", "rad", Scalar, True, "yaw ψ, continuous (never wrapped)";
    U: "u", "m/s", Body, True, "surge velocity";
    V: "v", "m/s", Body, True, "sway velocity";
    W: "w", "m/s", Body, True, "heave velocity";
    Q: "q", "rad/s", Body, True, "pitch rate";
    R: "r", "rad/s", Body, True, "yaw rate";
    XD: "xd", "m", Earth, Reference, "reference north position";
    YD: "yd", "m", Earth, Reference, "reference east position";
    ZD: "zd", "m", Earth, Reference, "reference depth";
    THETA_D: "theta_d", "rad", Scalar, Reference, "desired pitch θd of the reference tangent";
    PSI_D: "psi_d", "rad", Scalar, Reference, "desired yaw ψd of the reference tangent, continuous: unwrapped from the branch nearest ψ(0) (the control law uses it wrapped to [−π, π))";
    TAU_U: "tau_u", "N", Body, True, "surge force applied over [t, t + h)";
    TAU_Q: "tau_q", "N·m", Body, True, "pitch moment applied";
    TAU_R: "tau_r", "N·m", Body, True, "yaw moment applied";
    DU_HAT: "Du_hat", "m/s²", Body, Measured, "RLESO estimate D̂u of the lumped disturbance";
    DV_HAT: "Dv_hat", "m/s²", Body, Measured, "RLESO estimate D̂v";
    DW_HAT: "Dw_hat", "m/s²", Body, Measured, "RLESO estimate D̂w";
    DQ_HAT: "Dq_hat", "rad/s²", Body, Measured, "RLESO estimate D̂q";
    DR_HAT: "Dr_hat", "rad/s²", Body, Measured, "RLESO estimate D̂r";
    DU: "Du", "m/s²", Body, True, "actual lumped disturbance Du (docs/model.md §7)";
    DV: "Dv", "m/s²", Body, True, "actual lumped disturbance Dv";
    DW: "Dw", "m/s²", Body, True, "actual lumped disturbance Dw";
    DQ: "Dq", "rad/s²", Body, True, "actual lumped disturbance Dq";
    DR: "Dr", "rad/s²", Body, True, "actual lumped disturbance Dr";
    XE: "xe", "m", Body, True, "position error along body x of the true state (docs/model.md §11), computed by the loop for every controller; the controller's own error, from the measured state, is what its law uses";
    YE: "ye", "m", Body, True, "position error along body y of the true state";
    ZE: "ze", "m", Body, True, "position error along body z of the true state";
    KB: "kb", "m", Scalar, Reference, "barrier kb(t) (docs/model.md §12)";
    UD: "ud", "m/s", Body, Measured, "virtual surge control u_d";
    QD: "qd", "rad/s", Body, Measured, "virtual pitch rate q_d";
    RD: "rd", "rad/s", Body, Measured, "virtual yaw rate r_d";
    UD_TD: "ud_td", "m/s", Body, Measured, "tracking-differentiator output of u_d";
    QD_TD: "qd_td", "rad/s", Body, Measured, "TD output of q_d";
    RD_TD: "rd_td", "rad/s", Body, Measured, "TD output of r_d";
    DUD_TD: "dud_td", "m/s²", Body, Measured, "TD derivative of u_d";
    DQD_TD: "dqd_td", "rad/s²", Body, Measured, "TD derivative of q_d";
    DRD_TD: "drd_td", "rad/s²", Body, Measured, "TD derivative of r_d";
    THETA_STAR: "theta_star", "rad", Scalar, Measured, "virtual pitch θ* (docs/model.md §13)";
    PSIE_STAR: "psie_star", "rad", Scalar, Measured, "virtual yaw error ψe*";
    DTHETA_STAR: "dtheta_star", "rad/s", Scalar, Measured, "rate of θ*";
    DPSIE_STAR: "dpsie_star", "rad/s", Scalar, Measured, "rate of ψe*";
    TAU_U_CMD: "tau_u_cmd", "N", Body, Measured, "surge force the controller commanded";
    TAU_Q_CMD: "tau_q_cmd", "N·m", Body, Measured, "pitch moment commanded";
    TAU_R_CMD: "tau_r_cmd", "N·m", Body, Measured, "yaw moment commanded";
    PHI: "phi", "rad", Scalar, True, "roll φ (REMUS 100)";
    P: "p", "rad/s", Body, True, "roll rate (REMUS 100)";
    DELTA_R: "delta_r", "rad", Scalar, True, "rudder angle, the actuator's state (REMUS 100)";
    DELTA_S: "delta_s", "rad", Scalar, True, "stern-plane angle, the actuator's state (REMUS 100)";
    N: "n", "rpm", Scalar, True, "propeller speed, the actuator's state (REMUS 100)";
    DELTA_R_CMD: "delta_r_cmd", "rad", Scalar, Measured, "rudder angle commanded (REMUS 100)";
    DELTA_S_CMD: "delta_s_cmd", "rad", Scalar, Measured, "stern-plane angle commanded (REMUS 100)";
    N_CMD: "n_cmd", "rpm", Scalar, Measured, "propeller speed commanded (REMUS 100)";
    LOOP_GAIN_PSI: "loop_gain_psi", "-", Scalar, Measured, "yaw loop gain G_ψ = ∂r_d/∂r of the guidance options (docs/model.md §13.3)";
    LOOP_GAIN_THETA: "loop_gain_theta", "-", Scalar, Measured, "pitch loop gain G_θ = ∂q_d/∂q (docs/model.md §13.3)";
    BARRIER_FALLBACK: "barrier_fallback", "-", Scalar, Measured, "1 while the ADRC's kinematic steps use the quadratic fallback terms, else 0 (docs/model.md §13.5)";
}

/// `parts` one after the other (their lengths add up to `N`).
const fn concat<const N: usize>(parts: &[&[Column]]) -> [Column; N] {
    let mut out = [T; N];
    let (mut n, mut p) = (0, 0);
    while p < parts.len() {
        let mut i = 0;
        while i < parts[p].len() {
            out[n] = parts[p][i];
            n += 1;
            i += 1;
        }
        p += 1;
    }
    assert!(n == N, "the parts' lengths add up to another length");
    out
}

/// The columns of a backstepping run's per-step CSV (`adrc.csv`,
/// `smc.csv`), in file order (the order of the reference CSVs). With
/// actuators modelled, [`COMMANDED`] follow `tau_r`.
pub const SAMPLE: [Column; 46] = concat(&[
    &[T],
    &STATE,
    &REFERENCE,
    &[THETA_D, PSI_D],
    &APPLIED,
    &D_HAT,
    &LUMPED,
    &ERRORS,
    &[KB],
    &VIRTUALS,
]);

/// The five-DOF state x = (x, y, z, θ, ψ, u, v, w, q, r) (docs/model.md §2).
pub const STATE: [Column; 10] = [X, Y, Z, THETA, PSI, U, V, W, Q, R];

/// The reference position p_d = (x_d, y_d, z_d).
pub const REFERENCE: [Column; 3] = [XD, YD, ZD];

/// The body forces τ = (τu, τq, τr) applied.
pub const APPLIED: [Column; 3] = [TAU_U, TAU_Q, TAU_R];

/// The body forces the controller commanded, written right after the
/// applied `tau_r` when actuators are modelled (`docs/model.md` §17).
pub const COMMANDED: [Column; 3] = [TAU_U_CMD, TAU_Q_CMD, TAU_R_CMD];

/// The RLESO estimates D̂ of the five channels (docs/model.md §8).
pub const D_HAT: [Column; 5] = [DU_HAT, DV_HAT, DW_HAT, DQ_HAT, DR_HAT];

/// The actual lumped disturbance D of the five channels (docs/model.md §7).
pub const LUMPED: [Column; 5] = [DU, DV, DW, DQ, DR];

/// The body-frame tracking error e = (xe, ye, ze) of the true state (docs/model.md §11).
pub const ERRORS: [Column; 3] = [XE, YE, ZE];

/// The virtual controls, their TD outputs and rates, and the virtual
/// attitude of steps 1–5 (docs/model.md §13).
pub const VIRTUALS: [Column; 13] = [
    UD,
    QD,
    RD,
    UD_TD,
    QD_TD,
    RD_TD,
    DUD_TD,
    DQD_TD,
    DRD_TD,
    THETA_STAR,
    PSIE_STAR,
    DTHETA_STAR,
    DPSIE_STAR,
];

/// The channels a backstepping controller reports (docs/model.md §15).
pub const TELEMETRY: [Column; 20] = concat(&[&[THETA_D, PSI_D], &D_HAT, &VIRTUALS]);

/// The channels of the guidance options (docs/model.md §13.3, §13.5),
/// after [`TELEMETRY`].
pub const GUIDANCE: [Column; 3] = [LOOP_GAIN_PSI, LOOP_GAIN_THETA, BARRIER_FALLBACK];

/// REMUS 100's fifteen states (η, ν, actuator states) (docs/model.md §2).
pub const REMUS100_STATE: [Column; 15] = [
    X, Y, Z, PHI, THETA, PSI, U, V, W, P, Q, R, DELTA_R, DELTA_S, N,
];

/// REMUS 100's own inputs (δr, δs, n), the actuators' states.
pub const REMUS100_INPUTS: [Column; 3] = [DELTA_R, DELTA_S, N];

/// REMUS 100's commanded inputs, before its actuators' lags and limits.
pub const REMUS100_COMMANDED: [Column; 3] = [DELTA_R_CMD, DELTA_S_CMD, N_CMD];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_is_defined_once() {
        for (i, a) in ALL.iter().enumerate() {
            assert!(
                ALL[i + 1..].iter().all(|b| b.name != a.name),
                "{} twice",
                a.name
            );
        }
    }

    #[test]
    fn the_lists_are_made_of_table_entries() {
        let lists: [&[Column]; 12] = [
            &SAMPLE,
            &VIRTUALS,
            &STATE,
            &REFERENCE,
            &APPLIED,
            &COMMANDED,
            &D_HAT,
            &LUMPED,
            &ERRORS,
            &TELEMETRY,
            &GUIDANCE,
            &REMUS100_STATE,
        ];
        for c in lists.into_iter().flatten() {
            assert!(ALL.contains(c), "{}", c.name);
        }
        assert_eq!(&SAMPLE[19..24], &D_HAT);
        assert_eq!(&SAMPLE[24..29], &LUMPED);
        assert_eq!(&SAMPLE[33..], &VIRTUALS);
        assert_eq!(&TELEMETRY[..2], &SAMPLE[14..16]);
        assert_eq!(&TELEMETRY[7..], &VIRTUALS);
    }
}
