//! The paper scenario's closed-loop runs, recorded like the CSV writer does
//! (shared by the tests and the `paper_figures` example).

use auvtrack_core::paper;
use auvtrack_core::{BacksteppingTelemetry, Controller, Plant, Trajectory};
use auvtrack_core::{ClosedLoop, Sample};
use auvtrack_plot::Trace;

/// Samples k = 0 … T/h of `closed_loop`, keeping every `every`-th.
fn record<C: Controller + BacksteppingTelemetry, T: Trajectory>(
    mut closed_loop: ClosedLoop<Plant, C, T>,
    every: usize,
) -> Vec<Sample> {
    let last = (paper::DURATION / paper::STEP).round() as usize;
    (0..=last)
        .filter_map(|k| {
            let sample = closed_loop.step();
            (k % every == 0).then_some(sample)
        })
        .collect()
}

/// (ADRC, SMC) samples of the paper scenario, every `every`-th step.
pub fn paper_runs(every: usize) -> (Vec<Sample>, Vec<Sample>) {
    (
        record(paper::adrc_loop(), every),
        record(paper::smc_loop(), every),
    )
}

/// The run `samples` under `label`, with the CSV's columns.
pub fn labelled(label: &str, samples: &[Sample]) -> Trace {
    Trace::from_rows(label, &Sample::COLUMNS, samples.iter().map(Sample::row))
        .expect("Sample::COLUMNS and row() agree")
}
