//! Redraw the figures of a run folder from its CSV files (`adrc.csv`,
//! `smc.csv`, whichever exist), e.g. to preview figure changes without
//! re-simulating:
//!
//! `cargo run -p auvtrack-plot --example from_csv -- RUN_DIR OUT_DIR
//!  [--event T=LABEL]... [--waypoint X,Y,Z]... [--end LABEL=T=REASON]...`

use std::path::PathBuf;

use auvtrack_plot::{FigureOptions, Trace, write_figures_with};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (Some(run), Some(out)) = (args.next(), args.next()) else {
        return Err("usage: from_csv RUN_DIR OUT_DIR [--event T=LABEL] [--waypoint X,Y,Z] [--end LABEL=T=REASON]".into());
    };
    let mut options = FigureOptions::default();
    let mut ends: Vec<(String, f64, String)> = Vec::new();
    while let (Some(flag), Some(value)) = (args.next(), args.next()) {
        match flag.as_str() {
            "--event" => {
                let (t, label) = value.split_once('=').ok_or("--event T=LABEL")?;
                options.events.push((t.parse()?, label.to_string()));
            }
            "--waypoint" => {
                let p: Vec<f64> = value.split(',').map(str::parse).collect::<Result<_, _>>()?;
                options.waypoints.push([p[0], p[1], p[2]]);
            }
            "--end" => {
                let mut parts = value.splitn(3, '=');
                let label = parts.next().ok_or("--end LABEL=T=REASON")?.to_string();
                let t = parts.next().ok_or("--end LABEL=T=REASON")?.parse()?;
                let reason = parts.next().unwrap_or("").to_string();
                ends.push((label, t, reason));
            }
            other => return Err(format!("unknown flag {other}").into()),
        }
    }
    let mut runs = Vec::new();
    for (file, label) in [("adrc.csv", "ADRC"), ("smc.csv", "SMC")] {
        let path = PathBuf::from(&run).join(file);
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let mut lines = text.lines();
        let names: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| {
                l.split(',')
                    .map(|v| v.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        let mut trace = Trace::from_rows(label, &names, rows)?;
        if let Some((_, t, reason)) = ends.iter().find(|(l, _, _)| l == label) {
            trace = trace.ended_early(*t, reason.clone());
        }
        runs.push(trace);
    }
    for path in write_figures_with(&PathBuf::from(out), &runs, &options)? {
        println!("{}", path.display());
    }
    Ok(())
}
