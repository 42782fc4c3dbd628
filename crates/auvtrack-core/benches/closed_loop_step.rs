//! Cost of the closed loop of docs/model.md §15 (`cargo bench -p auvtrack-core`).
//!
//! * `step::{adrc, smc}`: one `ClosedLoop::step` (controller, observer
//!   update, lumped-disturbance log, one RK4 step of the true plant) starting
//!   from the paper loop advanced 1000 steps (t = 10 s, past the transient),
//!   so the TDs, observers and barrier are in their running regime. Every
//!   iteration starts from a fresh clone of that loop; cloning is not timed.
//! * `parts::*`: the pieces of one step on the same state, to see where the
//!   time goes: the controller alone, and the plant's period alone.
//! * `paper_run::{adrc, smc}`: the whole 150 s paper scenario, 15001 samples
//!   (building the loop is not timed).

use auvtrack_core::{
    BacksteppingTelemetry, ClosedLoop, Command, Controller, Helix, Plant, PlantModel, Tracking,
    Trajectory, paper,
};
use divan::{Bencher, black_box};

fn main() {
    divan::main();
}

/// Samples advanced before a single step is timed.
const WARM_UP_STEPS: usize = 1000;
/// Samples k = 0 … T/h of the paper run.
const PAPER_SAMPLES: usize = 15_001;

fn advanced<C: Controller + BacksteppingTelemetry, T: Trajectory>(
    mut lp: ClosedLoop<Plant, C, T>,
) -> ClosedLoop<Plant, C, T> {
    for _ in 0..WARM_UP_STEPS {
        lp.step();
    }
    lp
}

fn run<C: Controller + BacksteppingTelemetry>(lp: &mut ClosedLoop<Plant, C, Helix>) -> f64 {
    let mut acc = 0.0;
    for _ in 0..PAPER_SAMPLES {
        let s = lp.step();
        acc += s.applied.tau_u;
    }
    acc
}

#[divan::bench_group(sample_size = 16)]
mod step {
    use super::*;

    #[divan::bench]
    fn adrc(bencher: Bencher) {
        let template = advanced(paper::adrc_loop());
        bencher
            .with_inputs(|| template.clone())
            .bench_local_refs(|lp| black_box(lp).step());
    }

    #[divan::bench]
    fn smc(bencher: Bencher) {
        let template = advanced(paper::smc_loop());
        bencher
            .with_inputs(|| template.clone())
            .bench_local_refs(|lp| black_box(lp).step());
    }
}

#[divan::bench_group(sample_size = 64)]
mod parts {
    use super::*;

    /// `Controller::step` only (RLESO output, steps 1–6, TDs): what
    /// `ClosedLoop::command` costs without the tracking.
    #[divan::bench]
    fn adrc_controller(bencher: Bencher) {
        controller_step(bencher, paper::adrc_loop());
    }

    /// `Controller::step` of the SMC.
    #[divan::bench]
    fn smc_controller(bencher: Bencher) {
        controller_step(bencher, paper::smc_loop());
    }

    fn controller_step<C: Controller + BacksteppingTelemetry + Clone>(
        bencher: Bencher,
        lp: ClosedLoop<Plant, C, Helix>,
    ) {
        let template = advanced(lp);
        let t = template.time();
        let state = *template.state();
        let reference = template.trajectory.sample(t);
        bencher
            .with_inputs(|| template.controller.clone())
            .bench_local_refs(|c| {
                // The tracking is made inside, as the loop makes it per period.
                let tracking = Tracking::new(black_box(&state), black_box(reference));
                black_box(c).step(black_box(t), &state, &[], &tracking)
            });
    }

    /// One control period of the true plant with the input held (one RK4
    /// step: four evaluations of the dynamics, τd from its clock).
    #[divan::bench]
    fn plant_period(bencher: Bencher) {
        let template = advanced(paper::adrc_loop());
        let k = template.k();
        let x = *template.state();
        let command = Command {
            tau_u: 170.0,
            tau_q: 5.0,
            tau_r: -3.0,
        };
        bencher
            .with_inputs(|| template.plant.clone())
            .bench_local_refs(|plant| {
                black_box(plant).step(black_box(k), black_box(&x), black_box(&command))
            });
    }

    /// One plain evaluation of the external disturbance τd(t) (eight sinusoids).
    #[divan::bench]
    fn external_disturbance(bencher: Bencher) {
        let plant = paper::plant();
        let t = 10.0;
        bencher.bench_local(|| black_box(&plant).external_disturbance(black_box(t)));
    }
}

#[divan::bench_group(sample_count = 30)]
mod paper_run {
    use super::*;

    /// The 150 s paper scenario with the ADRC: 15001 samples.
    #[divan::bench]
    fn adrc(bencher: Bencher) {
        bencher
            .with_inputs(paper::adrc_loop)
            .bench_local_refs(|lp| run(black_box(lp)));
    }

    /// The 150 s paper scenario with the SMC: 15001 samples.
    #[divan::bench]
    fn smc(bencher: Bencher) {
        bencher
            .with_inputs(paper::smc_loop)
            .bench_local_refs(|lp| run(black_box(lp)));
    }
}
