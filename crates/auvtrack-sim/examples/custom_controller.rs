//! A controller written outside auvtrack, run through the public loop
//! against the paper's plant and disturbances (docs/model.md §5, §6, §15),
//! beside the built-in ADRC on the same helix, and prints the RMSE |e| of
//! each over the window `auvtrack run` prints it for (t ≥
//! `metrics.steady_after`, 20 s of the 150 s run):
//!
//! ```text
//! cargo run -p auvtrack-sim --example custom_controller
//! ```
//!
//! The law is a plain PD design: a look-ahead heading to a point ahead on
//! the reference, a pitch that follows the depth error, a surge speed that
//! closes the along-track gap, each held by a PD loop on the nominal
//! model's inertia with its damping and restoring moment compensated. It
//! knows nothing of the disturbance, so it is expected to track worse than
//! the ADRC, which estimates and cancels it.

use std::sync::atomic::AtomicBool;

use auvtrack_core::math::wrap;
use auvtrack_core::{
    BacksteppingAdrc, BacksteppingConfig, Command, Controller, State, Tracking, VehicleParams,
    paper,
};
use auvtrack_sim::{MetricsRecorder, Scenario, simulation_for};

/// PD depth-and-heading law with a look-ahead point.
struct DepthHeadingPd {
    /// The model the law compensates (the paper's nominal one).
    model: VehicleParams,
    /// Look-ahead time along the reference \[s\].
    look_ahead: f64,
    /// Heading error from the last step \[rad\], recorded as a channel.
    heading_error: f64,
}

impl Controller for DepthHeadingPd {
    fn name(&self) -> &str {
        "depth-heading-pd"
    }

    fn step(&mut self, _t: f64, s: &State, _full: &[f64], tracking: &Tracking) -> Command {
        let rp = &tracking.reference;
        let m = &self.model;
        let ahead = |i: usize| rp.p[i] + self.look_ahead * rp.dp[i];
        // Heading: towards the look-ahead point.
        let psi_d = (ahead(1) - s.y).atan2(ahead(0) - s.x);
        self.heading_error = wrap(psi_d - s.psi);
        let r_cmd = 0.5 * self.heading_error;
        let tau_r = m.m66 * 2.0 * (r_cmd - s.r) + m.d66 * s.r + m.dr2 * s.r.abs() * s.r;
        // Depth: nose down (θ < 0) to go deeper (z positive down).
        let theta_d = (-0.3 * (rp.p[2] - s.z) - rp.dp[2]).clamp(-0.5, 0.5);
        let tau_q = m.m55 * (2.0 * (theta_d - s.theta) - 3.0 * s.q) + m.gm * s.theta.sin();
        // Surge: the reference speed plus a pull on the along-track gap.
        let (c, sn) = (s.psi.cos(), s.psi.sin());
        let gap = (rp.p[0] - s.x) * c + (rp.p[1] - s.y) * sn;
        let u_d = rp.horizontal_speed() + 0.3 * gap;
        let tau_u = m.m11 * 1.0 * (u_d - s.u) + m.d11 * s.u + m.du2 * s.u.abs() * s.u;
        Command {
            tau_u,
            tau_q,
            tau_r,
        }
    }

    fn observe(&mut self, _applied: &Command) {}

    fn channel_names(&self) -> Vec<String> {
        vec!["heading_error".into()]
    }

    fn channels(&self, out: &mut [f64]) {
        out[0] = self.heading_error;
    }
}

/// The RMSE |e| of `controller` on the paper scenario, over the window the
/// CLI's table uses for it (t ≥ `metrics.steady_after`), from the CLI's own
/// metric recorder.
fn rmse(scenario: &Scenario, controller: impl Controller) -> std::io::Result<f64> {
    let mut metrics = MetricsRecorder::for_scenario(scenario);
    let outcome =
        simulation_for(scenario, controller).run(&mut [&mut metrics], &AtomicBool::new(false))?;
    if outcome.end.is_early() {
        eprintln!("the run ended early: {}", outcome.detail);
    }
    Ok(metrics.metrics().rmse_norm)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Scenario::default();
    let nominal = scenario.model.nominal;
    let custom = DepthHeadingPd {
        model: nominal,
        look_ahead: 3.0,
        heading_error: 0.0,
    };
    let adrc = BacksteppingAdrc::new(nominal, BacksteppingConfig::paper(paper::STEP))?;
    let (custom, adrc) = (rmse(&scenario, custom)?, rmse(&scenario, adrc)?);
    println!(
        "RMSE |e| over t ≥ {} s (metrics.steady_after, the window of `auvtrack run`'s table): custom {custom:.3e} m, ADRC {adrc:.3e} m",
        scenario.metrics.steady_after
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use auvtrack_sim::ControllerKind;

    /// The ADRC's value is the one `auvtrack run paper` prints as RMSE |e|.
    #[test]
    fn the_adrc_rmse_is_the_clis() {
        let scenario = Scenario::default();
        let mut cli = MetricsRecorder::for_scenario(&scenario);
        auvtrack_sim::run(
            &scenario,
            ControllerKind::Adrc,
            &mut [&mut cli],
            &AtomicBool::new(false),
        )
        .unwrap();
        let adrc = BacksteppingAdrc::new(
            scenario.model.nominal,
            BacksteppingConfig::paper(paper::STEP),
        )
        .unwrap();
        assert_eq!(rmse(&scenario, adrc).unwrap(), cli.metrics().rmse_norm);
    }
}
