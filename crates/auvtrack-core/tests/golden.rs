//! Golden closed-loop test (docs/model.md §20 check 5): the paper scenario
//! simulated for 150 s with each controller agrees with the reference run
//! at every row, in every one of the 46 columns, to the precision the
//! reference files are printed with (10 significant digits; see
//! [`tolerance`]).
//!
//! The golden data, `tests/data/adrc_ref.csv` and `smc_ref.csv` (one row
//! every 0.1 s, t = 0 … 150 s, the 46 columns of docs/model.md §21) and
//! `tests/data/metrics.txt` (the run's metrics to 6 digits, read by
//! `auvtrack-sim`'s `paper_scenario` test), are the output of the project's
//! independent NumPy implementation of its specification of the paper
//! study. Neither that program nor the specification is part of this
//! repository (docs/model.md restates the specification); the files were
//! copied in unchanged with the first version of the core. The largest
//! deviations measured are half a unit of the 10th digit (e.g. 5.0e-9 m in
//! x, y, z of about 10 m, 5.0e-10 in ψ, 5.0e-8 N in τu of a few hundred
//! newtons): the two implementations agree to the files' print precision.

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

/// The reference files print every value to 10 significant digits, so a
/// value that agrees to the last bit is within half a unit of the 10th digit
/// of the printed one, ≤ 5e-10·|value|. Every column (states, controls and
/// intermediates alike) is held to twice that plus 1e-11 absolute: beyond
/// the print rounding the two implementations differ by at most 6.4e-12
/// (in τr; about 1e-12 in the TD derivatives, whose values are ~1e-4),
/// the rounding of their own arithmetic.
fn tolerance(reference: f64) -> f64 {
    1e-9 * reference.abs() + 1e-11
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
                diff <= tolerance(row[name]),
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
