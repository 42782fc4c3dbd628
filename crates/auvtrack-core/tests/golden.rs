//! Golden closed-loop test (docs/model.md §20 check 7): the paper scenario
//! simulated for 150 s with each controller agrees with the NumPy reference
//! run (`tests/data/*_ref.csv`, copied from `shared/reference/`, one row every
//! 0.1 s) at every row: states within 1e-6, controls within 1e-3.

use auvtrack_core::Controller;
use auvtrack_core::Sample;
use auvtrack_core::paper;
use std::collections::HashMap;

struct Reference {
    rows: Vec<HashMap<String, f64>>,
}

fn load(name: &str) -> Reference {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let mut reader = csv::Reader::from_path(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let header: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(|h| h.trim().to_string())
        .collect();
    let rows = reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            header
                .iter()
                .cloned()
                .zip(r.iter().map(|v| v.trim().parse::<f64>().unwrap()))
                .collect()
        })
        .collect();
    Reference { rows }
}

fn tolerance(name: &str) -> f64 {
    match name {
        "tau_u" | "tau_q" | "tau_r" => 1e-3,
        "x" | "y" | "z" | "theta" | "psi" | "u" | "v" | "w" | "q" | "r" => 1e-6,
        // Intermediates (virtual controls, TD outputs, D̂, D, …): the issue
        // bounds only states and controls; these are held to the state bound
        // scaled by their typical magnitude.
        _ => 1e-5,
    }
}

fn compare<C: Controller + auvtrack_core::BacksteppingTelemetry>(
    mut lp: auvtrack_core::ClosedLoop<auvtrack_core::Plant, C, auvtrack_core::Helix>,
    file: &str,
) {
    let reference = load(file);
    let n = (paper::DURATION / paper::STEP).round() as u64;
    let mut worst: HashMap<&str, f64> = HashMap::new();
    let mut compared = 0;
    for k in 0..=n {
        let s = lp.step();
        if k % 10 != 0 {
            continue;
        }
        let row = &reference.rows[(k / 10) as usize];
        assert!((row["t"] - s.t).abs() < 1e-9);
        for (name, value) in Sample::COLUMNS.into_iter().zip(s.row()) {
            // The recorded psi_d is continuous (unwrapped from the branch
            // nearest ψ(0)); the reference wraps it to [−π, π): compare
            // modulo 2π.
            let diff = if name == "psi_d" {
                auvtrack_core::math::wrap(value - row[name]).abs()
            } else {
                (value - row[name]).abs()
            };
            let w = worst.entry(name).or_insert(0.0);
            *w = w.max(diff);
            assert!(
                diff <= tolerance(name),
                "{file}: {name} at t = {:.1} s: ours {value}, reference {}, |diff| = {diff:e}",
                s.t,
                row[name]
            );
        }
        compared += 1;
    }
    assert_eq!(
        compared,
        reference.rows.len(),
        "every reference row was compared"
    );
    eprintln!("{file}: worst |diff| per column: {worst:?}");
}

#[test]
fn adrc_matches_reference_run() {
    compare(paper::adrc_loop(), "adrc_ref.csv");
}

#[test]
fn smc_matches_reference_run() {
    compare(paper::smc_loop(), "smc_ref.csv");
}
