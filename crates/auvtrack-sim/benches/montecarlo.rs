//! Cost of a Monte Carlo campaign (`cargo bench -p auvtrack-sim --bench montecarlo`).
//!
//! * `draw`: drawing one run of the built-in `paper-mc` campaign (38
//!   parameters written into the sections of the scenario's tree they lie
//!   in, those read back and the scenario validated):
//!   the per-run overhead of the campaign engine.
//! * `campaign::paper_mc_runs`: a small `paper-mc` campaign (both
//!   controllers, 150 s each, metrics and |e|/kb samples only) on one
//!   thread and on every core; divide by the runs for the cost of one run.
//!   `auvtrack mc paper-mc --runs 1000` costs about 1000/runs times this,
//!   plus writing the files and figures.

use std::sync::atomic::AtomicBool;

use auvtrack_sim::Scenario;
use auvtrack_sim::montecarlo::{Campaign, Plan, Shard, execute};
use divan::{Bencher, black_box};

fn main() {
    divan::main();
}

fn paper_mc() -> Campaign {
    let scenario = Scenario::load("paper-mc").expect("the built-in campaign loads");
    Campaign::new(&scenario).expect("the built-in campaign is valid")
}

#[divan::bench(sample_count = 50)]
fn draw(bencher: Bencher) {
    let campaign = paper_mc();
    let mut run = 0;
    bencher.bench_local(|| {
        run += 1;
        black_box(campaign.draw(1, run).expect("valid draw"))
    });
}

#[divan::bench_group(sample_count = 3, sample_size = 1)]
mod campaign {
    use super::*;

    /// Runs per campaign.
    const RUNS: u64 = 8;

    #[divan::bench(args = [1, 0])]
    fn paper_mc_runs(bencher: Bencher, jobs: usize) {
        let campaign = paper_mc();
        let plan = Plan {
            seed: 1,
            runs: RUNS,
            shard: Shard::WHOLE,
            jobs,
            keep_traces: 0,
        };
        let stop = AtomicBool::new(false);
        bencher.bench_local(|| {
            black_box(execute(&campaign, &plan, None, &stop, &|| {}).expect("the campaign runs"))
        });
    }
}
