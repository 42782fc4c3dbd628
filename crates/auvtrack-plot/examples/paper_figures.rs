//! Simulate the paper scenario with both controllers and write the figure
//! set into the directory given as the first argument (default
//! `target/paper-figures`), keeping every N-th sample (second argument,
//! default 10 as the CSV recorder does), and report the time the figures
//! took.
//!
//! `cargo run --release -p auvtrack-plot --example paper_figures -- DIR [N]`

#[path = "../tests/support/mod.rs"]
mod support;

use std::path::PathBuf;
use std::time::Instant;

use auvtrack_plot::write_figures;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from("target/paper-figures"), PathBuf::from);
    let every = match std::env::args().nth(2) {
        Some(n) => n.parse::<usize>()?.max(1),
        None => 10,
    };
    let (adrc, smc) = support::paper_runs(every);
    let runs = [
        support::labelled("ADRC", &adrc),
        support::labelled("SMC", &smc),
    ];
    write_figures(&dir, &runs)?; // warm-up: font registration, page cache
    let repeats = 5;
    let start = Instant::now();
    let mut written = Vec::new();
    for _ in 0..repeats {
        written = write_figures(&dir, &runs)?;
    }
    let per_set = start.elapsed() / repeats;
    for path in &written {
        println!("{}", path.display());
    }
    println!(
        "{} files for 2 runs of {} samples: {:.1} ms per figure set (mean of {repeats})",
        written.len(),
        adrc.len(),
        per_set.as_secs_f64() * 1e3
    );
    Ok(())
}
