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

/// A JSON file's content.
pub fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}
