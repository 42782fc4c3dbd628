//! Control allocation (`docs/remus100.md` §6): the 5-DOF laws' (τu, τq, τr)
//! to the REMUS commands (δ_r, δ_s, n) at the measured speed, by inverting
//! the thrust and fin-force laws of §4.4 and §4.10 within the allocation
//! limits; and the forward map, the τ that given actuator values produce.

use super::constants::N_MAX;
use super::dynamics::{FlowSpeeds, Remus100};
use crate::math::{exp, sqrt};
use crate::model::Command;

/// The propeller speeds the allocator commands for REMUS 100 \[rpm\]:
/// forward only, 0 to 1525 (the model itself accepts ±1525); another
/// vehicle's are 0 to its `rpm_limit` ([`Remus100::allocated_rpm`]).
pub const ALLOCATED_RPM: (f64, f64) = (0.0, N_MAX);

/// The fin angle that makes `demand` with `authority` (force or moment per
/// radian, ≥ 0), clipped to ±`limit` (REMUS 100: 15°). A demand at or
/// beyond the limit, and any non-zero demand without authority, gives the
/// limit with its sign; zero demand gives 0. No division by a zero
/// authority happens.
#[inline]
fn fin_angle(demand: f64, authority: f64, limit: f64) -> f64 {
    if demand.abs() >= authority * limit {
        crate::math::sign(demand) * limit
    } else {
        demand / authority
    }
}

impl Remus100 {
    /// The propeller speeds the allocator commands \[rpm\]: 0 to the
    /// vehicle's `rpm_limit` ([`ALLOCATED_RPM`] for REMUS 100).
    pub fn allocated_rpm(&self) -> (f64, f64) {
        (0.0, self.params().rpm_limit)
    }

    /// The rpm in [`Self::allocated_rpm`] whose open-water thrust X_prop at ground
    /// speed `ground_speed` is `thrust` \[N\] (`docs/remus100.md` §6.1).
    ///
    /// The forward law X(n_s) = cT2 n_s² + cTV V_a n_s (n_s > 0) is a
    /// parabola with its vertex at n_v = −cTV V_a / (2 cT2) ≥ 0 and minimum
    /// −(cTV V_a)²/(4 cT2) ≤ 0; the inverse is its increasing branch
    /// n_s = (−cTV V_a + sqrt((cTV V_a)² + 4 cT2 X)) / (2 cT2), a sum of
    /// non-negative terms (no cancellation). Below the minimum the answer
    /// is n_v, above the limit 1525 rpm.
    pub fn rpm_for_thrust(&self, thrust: f64, ground_speed: f64) -> f64 {
        let c = self.constants();
        let b = c.c_tv * c.params.wake_factor * ground_speed;
        let a = c.c_t2;
        let discriminant = b * b + 4.0 * a * thrust;
        let n_s = if discriminant <= 0.0 {
            -b / (2.0 * a)
        } else {
            (-b + sqrt(discriminant)) / (2.0 * a)
        };
        let (lo, hi) = self.allocated_rpm();
        (60.0 * n_s).clamp(lo, hi)
    }

    /// Allocate the 5-DOF command `tau` = (τu, τq, τr) to the REMUS
    /// commands (δ_r, δ_s, n) at the flow speeds `speeds`
    /// (`docs/remus100.md` §6): the fins first,
    /// δ_r = τr / (−x_r k_r U_rh²) and δ_s = −τq / (−x_s k_s U_rv²), each
    /// clipped to ±15°; then the propeller makes the surge force left after
    /// the two fins' drag, (1 − t) X_prop = τu − X_r − X_s, within
    /// 0–1525 rpm ([`Self::rpm_for_thrust`]). Inside the limits,
    /// [`Self::generalized_forces`] of the result returns `tau`.
    pub fn allocate(&self, tau: &Command, speeds: &FlowSpeeds) -> [f64; 3] {
        let c = self.constants();
        let rudder = c.k_r * speeds.horizontal_sq;
        let stern = c.k_s * speeds.vertical_sq;
        // τr = x_r Y_r = −x_r k_r U_rh² δ_r; τq = −x_s Z_s = x_s k_s U_rv² δ_s.
        let limit = c.params.fin_limit;
        let delta_r = fin_angle(tau.tau_r, -c.x_fin * rudder, limit);
        let delta_s = fin_angle(-tau.tau_q, -c.x_fin * stern, limit);
        let fin_drag = -rudder * delta_r * delta_r - stern * delta_s * delta_s;
        let thrust = (tau.tau_u - fin_drag) / (1.0 - c.params.thrust_deduction);
        [delta_r, delta_s, self.rpm_for_thrust(thrust, speeds.ground)]
    }

    /// The 5-DOF generalized forces (τu, τq, τr) that the actuator values
    /// `actuators` = (δ_r, δ_s, n) produce at `speeds`, after the model's
    /// amplitude saturation (`docs/remus100.md` §4.3, §4.10):
    /// τu = (1 − t) X_prop + X_r + X_s, τq = −x_s Z_s, τr = x_r Y_r.
    ///
    /// For the observer input of the 5-DOF laws (`docs/remus100.md` §6.3):
    /// `limited` is this map of the allocated commands, `applied` this map
    /// of the actuator states.
    pub fn generalized_forces(&self, actuators: &[f64; 3], speeds: &FlowSpeeds) -> Command {
        let forces = self.actuator_forces(&self.saturate(actuators), speeds);
        let tau = self.control_vector(&forces);
        Command {
            tau_u: tau[0],
            tau_q: tau[4],
            tau_r: tau[5],
        }
    }
}

/// The controller's model of the three actuator lags (`docs/remus100.md`
/// §6.4): T δ̇ + δ = δ_c for the rudder and the stern plane (T = 0.1 s) and
/// the propeller (T = 1 s), each command held over the control period h,
/// discretised exactly (zero-order hold):
/// `x[k+1] = c[k] + e^(−h/T) (x[k] − c[k])`, with c the command clipped to
/// the vehicle's box (REMUS 100: ±15°, ±1525 rpm). It knows only the
/// vehicle's datasheet (the time constants and limits), not the actuators'
/// states: what `actuators.observer_input = "lagged"` feeds the observers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorLagModel {
    state: [f64; 3],
    decay: [f64; 3],
}

impl ActuatorLagModel {
    /// The model of `vehicle`'s lags for control period `h` \[s\],
    /// starting at the actuator values `initial` = (δ_r, δ_s, n) (clipped to
    /// the box).
    pub fn new(vehicle: &Remus100, h: f64, initial: &[f64; 3]) -> Self {
        let p = vehicle.params();
        let fin = exp(-h / p.fin_time_constant);
        Self {
            state: vehicle.saturate(initial),
            decay: [fin, fin, exp(-h / p.rpm_time_constant)],
        }
    }

    /// The modelled actuator values at the present sample.
    pub fn state(&self) -> [f64; 3] {
        self.state
    }

    /// Advance one period with `command` held over it (`vehicle` is the
    /// one the model was made for: its box).
    pub fn advance(&mut self, vehicle: &Remus100, command: &[f64; 3]) {
        let c = vehicle.saturate(command);
        for ((x, c), rho) in self.state.iter_mut().zip(c).zip(self.decay) {
            *x = c + rho * (*x - c);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remus100::constants::{DELTA_MAX, T_PROP, WAKE_FACTOR};
    use proptest::prelude::*;

    fn rel_close(got: f64, want: f64, scale: f64) -> bool {
        (got - want).abs() <= 1e-12 * scale.max(1.0)
    }

    /// From rest under a constant command c inside the box the model is
    /// c (1 − e^(−k h / T)) at sample k, per actuator; a command beyond the
    /// box drives it towards the limit instead.
    #[test]
    fn the_lag_model_is_the_exact_first_order_response() {
        let h = 0.01;
        let c = [0.1, -0.2, 1000.0];
        let v = Remus100::new();
        let mut m = ActuatorLagModel::new(&v, h, &[0.0; 3]);
        for k in 0..=300 {
            let t = k as f64 * h;
            let want = [
                c[0] * (1.0 - (-t / 0.1).exp()),
                c[1] * (1.0 - (-t / 0.1).exp()),
                c[2] * (1.0 - (-t / 1.0).exp()),
            ];
            for i in 0..3 {
                assert!(
                    (m.state()[i] - want[i]).abs() <= 1e-12 * c[i].abs(),
                    "k={k}, actuator {i}: {} vs {}",
                    m.state()[i],
                    want[i]
                );
            }
            m.advance(&v, &c);
        }
        let mut beyond = ActuatorLagModel::new(&v, h, &[1.0, 0.0, 9000.0]);
        assert_eq!(beyond.state(), [DELTA_MAX, 0.0, N_MAX]);
        for _ in 0..2000 {
            beyond.advance(&v, &[1.0, -1.0, 9000.0]);
        }
        assert_eq!(beyond.state()[0], DELTA_MAX);
        assert!((beyond.state()[1] + DELTA_MAX).abs() < 1e-12);
    }

    #[test]
    fn signs_follow_the_fin_conventions() {
        // docs/remus100.md §4.10: δ_r > 0 turns to starboard (τr > 0),
        // δ_s > 0 pitches nose down (τq < 0).
        let v = Remus100::new();
        let speeds = FlowSpeeds::from_velocity(1.5, 0.0, 0.0);
        let tau = v.generalized_forces(&[0.1, 0.0, 0.0], &speeds);
        assert!(tau.tau_r > 0.0 && tau.tau_q == 0.0 && tau.tau_u < 0.0);
        let tau = v.generalized_forces(&[0.0, 0.1, 0.0], &speeds);
        assert!(tau.tau_q < 0.0 && tau.tau_r == 0.0 && tau.tau_u < 0.0);
        // Hand values at 1.5 m/s: τr = 0.8 k_r U² δ, τq = −0.8 k_s U² δ.
        let c = v.constants();
        let tau = v.generalized_forces(&[0.1, -0.05, 0.0], &speeds);
        assert!((tau.tau_r - 0.8 * c.k_r * 2.25 * 0.1).abs() < 1e-14);
        assert!((tau.tau_q - 0.8 * c.k_s * 2.25 * 0.05).abs() < 1e-14);
        let drag = -c.k_r * 2.25 * 0.01 - c.k_s * 2.25 * 0.0025;
        assert!((tau.tau_u - drag).abs() < 1e-14);
    }

    #[test]
    fn allocation_saturates_at_the_box() {
        let v = Remus100::new();
        let speeds = FlowSpeeds::from_velocity(1.5, 0.1, -0.05);
        let big = Command {
            tau_u: 1e6,
            tau_q: 1e6,
            tau_r: -1e6,
        };
        assert_eq!(v.allocate(&big, &speeds), [-DELTA_MAX, -DELTA_MAX, N_MAX]);
        let tau = v.generalized_forces(&[-DELTA_MAX, -DELTA_MAX, N_MAX], &speeds);
        // The most the box gives at this speed, by hand.
        let c = v.constants();
        let u_h2 = 1.5 * 1.5 + 0.01;
        let u_v2 = 1.5 * 1.5 + 0.0025;
        assert!((tau.tau_r + 0.8 * c.k_r * u_h2 * DELTA_MAX).abs() < 1e-13);
        assert!((tau.tau_q - 0.8 * c.k_s * u_v2 * DELTA_MAX).abs() < 1e-13);
        // Less than the braking minimum: the rpm of that minimum, n_v.
        let low = v.allocate(
            &Command {
                tau_u: -1e6,
                ..Command::default()
            },
            &speeds,
        );
        let n_v = -c.c_tv * WAKE_FACTOR * speeds.ground / (2.0 * c.c_t2) * 60.0;
        assert!(
            (low[2] - n_v).abs() < 1e-9 && low[2] > 0.0,
            "{low:?} vs {n_v}"
        );
        // States beyond the box produce what the box edge produces.
        assert_eq!(
            v.generalized_forces(&[1.0, -1.0, 3000.0], &speeds),
            v.generalized_forces(&[DELTA_MAX, -DELTA_MAX, N_MAX], &speeds)
        );
    }

    #[test]
    fn at_rest_the_fins_have_no_authority() {
        // docs/remus100.md §6.2: U = 0 gives zero fin authority. A non-zero
        // moment demand goes to the limit (and produces nothing), zero
        // demand to 0; thrust follows the bollard law (1 − t) cT2 n_s².
        let v = Remus100::new();
        let rest = FlowSpeeds::default();
        let a = v.allocate(
            &Command {
                tau_u: 10.0,
                tau_q: 1.0,
                tau_r: -1.0,
            },
            &rest,
        );
        assert_eq!([a[0], a[1]], [-DELTA_MAX, -DELTA_MAX]);
        let c = v.constants();
        let n_hand = 60.0 * (10.0 / (1.0 - T_PROP) / c.c_t2).sqrt();
        assert!((a[2] - n_hand).abs() < 1e-9, "{} vs {n_hand}", a[2]);
        let tau = v.generalized_forces(&a, &rest);
        assert!((tau.tau_u - 10.0).abs() < 1e-12 && tau.tau_q == 0.0 && tau.tau_r == 0.0);
        assert_eq!(v.allocate(&Command::default(), &rest), [0.0, 0.0, 0.0]);
    }

    #[test]
    fn thrust_inverse_at_cruise_by_hand() {
        // At 1.5 m/s, zero thrust needs the rpm where J = KT_0 Ja_max/(KT_0 − KT_max):
        // n_s = −cTV V_a / cT2.
        let v = Remus100::new();
        let c = v.constants();
        let n0 = -c.c_tv * WAKE_FACTOR * 1.5 / c.c_t2 * 60.0;
        assert!((v.rpm_for_thrust(0.0, 1.5) - n0).abs() < 1e-9);
        let j = WAKE_FACTOR * 1.5 / (n0 / 60.0 * 0.14);
        assert!(
            (j - 0.4566 * 0.6632 / (0.4566 - 0.1798)).abs() < 1e-12,
            "J = {j}"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

        /// Inside the limits, allocation then the forward force law is the
        /// identity, and the forward law of an allocation-range actuator
        /// vector on the increasing thrust branch allocates back to it.
        #[test]
        fn allocation_round_trips_inside_the_limits(
            u in 0.2f64..3.0, v in -0.5f64..0.5, w in -0.5f64..0.5,
            dr in -1.0f64..1.0, ds in -1.0f64..1.0, n_frac in 0.0f64..1.0,
        ) {
            let vehicle = Remus100::new();
            let speeds = FlowSpeeds::from_velocity(u, v, w);
            let c = vehicle.constants();
            let n_v = (-c.c_tv * WAKE_FACTOR * speeds.ground / (2.0 * c.c_t2) * 60.0).min(N_MAX);
            let actuators = [dr * DELTA_MAX * 0.999, ds * DELTA_MAX * 0.999, n_v + n_frac * (N_MAX - n_v)];
            let tau = vehicle.generalized_forces(&actuators, &speeds);
            let back = vehicle.allocate(&tau, &speeds);
            prop_assert!((back[0] - actuators[0]).abs() < 1e-12);
            prop_assert!((back[1] - actuators[1]).abs() < 1e-12);
            // The thrust branch is flat at its vertex, so compare forces, not rpm there.
            let again = vehicle.generalized_forces(&back, &speeds);
            prop_assert!(rel_close(again.tau_u, tau.tau_u, tau.tau_u.abs()), "{:?} vs {:?}", again, tau);
            prop_assert!(rel_close(again.tau_q, tau.tau_q, tau.tau_q.abs()));
            prop_assert!(rel_close(again.tau_r, tau.tau_r, tau.tau_r.abs()));
            if n_frac > 0.01 {
                prop_assert!((back[2] - actuators[2]).abs() < 1e-8 * N_MAX, "{:?} vs {:?}", back, actuators);
            }
        }

        /// Any finite demand at any finite speed allocates to finite values
        /// inside the allocation box.
        #[test]
        fn allocation_stays_in_the_box(
            u in -3.0f64..3.0, v in -1.0f64..1.0, w in -1.0f64..1.0,
            tu in -1e4f64..1e4, tq in -1e3f64..1e3, tr in -1e3f64..1e3,
        ) {
            let vehicle = Remus100::new();
            let a = vehicle.allocate(&Command { tau_u: tu, tau_q: tq, tau_r: tr }, &FlowSpeeds::from_velocity(u, v, w));
            prop_assert!(a.iter().all(|x| x.is_finite()));
            prop_assert!(a[0].abs() <= DELTA_MAX && a[1].abs() <= DELTA_MAX);
            prop_assert!((ALLOCATED_RPM.0..=ALLOCATED_RPM.1).contains(&a[2]));
        }
    }
}
