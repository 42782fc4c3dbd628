//! Helpers shared by the CLI tests: run the built binary, read JSON outputs.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

/// Run `auvtrack args` in `cwd` and collect its output.
pub fn auvtrack(args: &[&str], cwd: &Path) -> Output {
    auvtrack_with_env(args, cwd, &[])
}

/// [`auvtrack`] with extra environment variables.
pub fn auvtrack_with_env(args: &[&str], cwd: &Path, env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .args(args)
        .envs(env.iter().copied())
        .current_dir(cwd)
        .output()
        .expect("the binary runs")
}

/// Wait until the file `progress` (the `AUVTRACK_TEST_PROGRESS` of a
/// debug build) records `n` completed runs or evaluations: an event, not a
/// guessed time. Fails after a minute.
#[allow(dead_code)] // used by the campaign and tuning tests, not every test binary
pub fn wait_for_progress(progress: &Path, n: usize) {
    let started = std::time::Instant::now();
    while std::fs::read_to_string(progress).map_or(0, |t| t.lines().count()) < n {
        assert!(
            started.elapsed() < std::time::Duration::from_secs(60),
            "no progress recorded in {}",
            progress.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// Names in `dir`, sorted.
#[allow(dead_code)] // used by the safety and failure tests, not every test binary
pub fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A JSON file's content.
pub fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}
