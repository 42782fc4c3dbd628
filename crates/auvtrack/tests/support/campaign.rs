//! The short campaign shared by the `mc` and `tune` CLI tests (included
//! with `#[path]` by the test files that use it).

use std::path::{Path, PathBuf};

/// A short campaign (a 3-s variant of the paper scenario) with every
/// distribution form, fast enough for debug builds.
pub const SHORT_CAMPAIGN: &str = r#"
name = "short-mc"
[simulation]
duration = 3.0
[metrics]
steady_after = 1.0
observer_after = 0.5
[montecarlo]
"model.true_factors.m11" = { uniform = [0.88, 1.32] }
"model.true_factors.d55" = { normal = { mean = 0.8, sd = 0.05, min = 0.6, max = 1.0 } }
"disturbance.u.terms[0].amplitude" = { uniform = [5.0, 15.0] }
"disturbance.u.terms[0].phase" = { uniform = [0.0, 6.283185307179586] }
"initial.psi" = { normal = { mean = 0.0, sd = 0.05, min = -0.3, max = 0.3 } }
"controller.observer.u" = { choice = [8.0, 10.0, 12.0] }
"#;

/// Write [`SHORT_CAMPAIGN`] into `dir` as `short-mc.toml` and return its path.
pub fn short_campaign(dir: &Path) -> PathBuf {
    let path = dir.join("short-mc.toml");
    std::fs::write(&path, SHORT_CAMPAIGN).unwrap();
    path
}
