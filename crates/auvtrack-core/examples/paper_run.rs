//! Run the paper scenario once per controller and print the final state:
//! a fixed workload for instruction-count profiling, e.g.
//! `valgrind --tool=callgrind target/release/examples/paper_run adrc`
//! (instructions per closed-loop step = total / 15001).

use auvtrack_core::paper;

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "adrc".into());
    let steps = (paper::DURATION / paper::STEP).round() as u64 + 1;
    let last = match which.as_str() {
        "smc" => {
            let mut lp = paper::smc_loop();
            (0..steps).map(|_| lp.step()).last()
        }
        _ => {
            let mut lp = paper::adrc_loop();
            (0..steps).map(|_| lp.step()).last()
        }
    };
    if let Some(s) = last {
        println!("{which}: t = {} s, state = {:?}", s.t, s.state);
    }
}
