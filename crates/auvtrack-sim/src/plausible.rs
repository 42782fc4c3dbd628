//! Inputs a real vehicle could not produce: a run without actuator limits
//! lets its controller command any force, and a peak far past what the
//! vehicle's thruster and fins could give is flagged with a warning naming
//! the key that would bound it.
//!
//! The plausible ranges, per vehicle:
//!
//! * **WL-II** (the 5-DOF vehicle of the paper study): |τu| ≤ 2 kN,
//!   |τq| ≤ 500 N·m, |τr| ≤ 500 N·m, 1.5 to 2.7 times the paper run's
//!   largest peaks (735 N, 280 N·m, 338 N·m, the SMC's) and five to eight
//!   times the `saturation` scenario's limits (400 N, 60 N·m, 80 N·m).
//! * **REMUS 100**: its inputs are always bounded, by its own propeller and
//!   fins (docs/remus100.md §6: at 1.5 m/s a thrust of −3.5 N to 66.6 N and
//!   fin moments of at most 2.25 N·m in pitch and 1.61 N·m in yaw, ∝ U²):
//!   the applied inputs cannot leave that range, so there is nothing to warn
//!   about (the `[actuators.tau_*]` tables are refused for it).

use crate::metrics::Metrics;
use crate::scenario::{Scenario, VehicleKind};

/// The plausible peak |τu| \[N\], |τq| \[N·m\], |τr| \[N·m\] of the WL-II vehicle.
pub const WL2_PLAUSIBLE_PEAKS: [f64; 3] = [2000.0, 500.0, 500.0];

/// The inputs, their symbols and units, in [`Metrics`] order.
const INPUTS: [(&str, &str, &str); 3] = {
    use auvtrack_core::columns::{TAU_Q, TAU_R, TAU_U};
    [
        (TAU_U.name, "τu", TAU_U.unit),
        (TAU_Q.name, "τq", TAU_Q.unit),
        (TAU_R.name, "τr", TAU_R.unit),
    ]
};

/// The ranges the scenario's actuators hold the applied inputs in, as
/// `(CSV column, lo, hi)` in the column's unit: the `[actuators]`
/// magnitude limits of WL-II where set, the fin and propeller limits of
/// REMUS 100 (docs/remus100.md §6: δr, δs ±15°, n ±1525 rpm) always.
pub fn input_limits(scenario: &Scenario) -> Vec<(&'static str, f64, f64)> {
    use auvtrack_core::remus100::constants::{DELTA_MAX, N_MAX};
    match scenario.vehicle.kind {
        VehicleKind::Wl2 => INPUTS
            .iter()
            .zip(scenario.actuators.limits())
            .filter_map(|((column, _, _), limit)| limit.map(|l| (*column, -l, l)))
            .collect(),
        VehicleKind::Remus100 => {
            let [delta_r, delta_s, n] = auvtrack_core::linear::REMUS100_INPUTS;
            vec![
                (delta_r, -DELTA_MAX, DELTA_MAX),
                (delta_s, -DELTA_MAX, DELTA_MAX),
                (n, -N_MAX, N_MAX),
            ]
        }
    }
}

/// The warnings of one run of the controller labelled `label` (`ADRC`, or
/// a user's label): for each input without a magnitude limit whose peak |τ|
/// exceeds the vehicle's plausible range, a sentence with the controller,
/// the peak, the range and the key that would bound it.
pub fn unbounded_inputs(scenario: &Scenario, label: &str, metrics: &Metrics) -> Vec<String> {
    if scenario.vehicle.kind != VehicleKind::Wl2 {
        return Vec::new();
    }
    let peaks = [
        metrics.max_abs_tau_u,
        metrics.max_abs_tau_q,
        metrics.max_abs_tau_r,
    ];
    let limits = scenario.actuators.limits();
    INPUTS
        .into_iter()
        .zip(peaks)
        .zip(limits.into_iter().zip(WL2_PLAUSIBLE_PEAKS))
        .filter(|((_, peak), (limit, plausible))| limit.is_none() && *peak > *plausible)
        .map(|(((key, symbol, unit), peak), (_, plausible))| {
            format!(
                "{label}: peak |{symbol}| = {peak:.3e} {unit}, beyond the {plausible} {unit} a WL-II vehicle could plausibly produce, and no actuator limit bounds it: set `actuators.{key}.limit` [{unit}] to model one"
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::ControllerKind;

    #[test]
    fn only_an_unbounded_input_past_its_range_is_flagged() {
        let mut s = Scenario::default();
        let m = Metrics {
            max_abs_tau_u: 2.98e6,
            max_abs_tau_q: 499.0,
            max_abs_tau_r: 900.0,
            ..Metrics::default()
        };
        let w = unbounded_inputs(&s, ControllerKind::Adrc.label(), &m);
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].starts_with("ADRC: peak |τu| = 2.980e6 N"), "{}", w[0]);
        assert!(w[0].contains("`actuators.tau_u.limit`"), "{}", w[0]);
        assert!(w[1].contains("`actuators.tau_r.limit`"), "{}", w[1]);
        s.actuators.tau_u.limit = Some(400.0);
        let w = unbounded_inputs(&s, ControllerKind::Smc.label(), &m);
        assert_eq!(w.len(), 1, "a limited input is not flagged: {w:?}");
        s.vehicle.kind = VehicleKind::Remus100;
        assert!(unbounded_inputs(&s, ControllerKind::Smc.label(), &m).is_empty());
    }
}
