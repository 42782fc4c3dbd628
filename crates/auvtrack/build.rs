//! In a release build (`cargo build --release`, `cargo install --path
//! crates/auvtrack`) build the FMU library of `auvtrack-fmu` for the same
//! target and hand its path to the CLI, which embeds it, so that an
//! installed `auvtrack fmu` needs no file beside it. A nested `cargo build`
//! with its own target folder (Cargo has no stable way to depend on another
//! package's cdylib). Debug builds (tests, clippy, docs) skip it: their CLI
//! packs the library beside its executable. If the nested build fails, the
//! CLI is built without the library (a warning says so) and looks beside
//! itself.

use std::env;
use std::path::PathBuf;
use std::process::Command;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(embedded_fmu)");
    if env::var("PROFILE").as_deref() != Ok("release") {
        return;
    }
    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let workspace = manifest.join("..").join("..");
    for input in [
        "crates/auvtrack-core",
        "crates/auvtrack-sim",
        "crates/auvtrack-fmu",
        "Cargo.toml",
        "Cargo.lock",
    ] {
        println!(
            "cargo::rerun-if-changed={}",
            workspace.join(input).display()
        );
    }
    let target = env::var("TARGET").expect("set by cargo");
    let folder = PathBuf::from(env::var_os("OUT_DIR").expect("set by cargo")).join("fmu");
    let cargo = env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .args([
            "build",
            "--release",
            "--offline",
            "-p",
            "auvtrack-fmu",
            "--target",
        ])
        .arg(&target)
        .arg("--manifest-path")
        .arg(workspace.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&folder)
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET_DIR")
        // The FMU's library without whole-program LTO: a second fat-LTO
        // build of the core and its dependencies cost more CPU time than
        // the CLI's own (issue 27, the book's performance page); the loop
        // it runs is the same code, at the same floating-point results.
        .env("CARGO_PROFILE_RELEASE_LTO", "false")
        .env("CARGO_PROFILE_RELEASE_CODEGEN_UNITS", "16")
        .status();
    let (prefix, suffix) = match env::var("CARGO_CFG_TARGET_OS").as_deref() {
        Ok("windows") => ("", ".dll"),
        Ok("macos") => ("lib", ".dylib"),
        _ => ("lib", ".so"),
    };
    let library = folder
        .join(&target)
        .join("release")
        .join(format!("{prefix}auvtrack_fmu{suffix}"));
    match status {
        Ok(s) if s.success() && library.is_file() => {
            println!(
                "cargo::rustc-env=AUVTRACK_FMU_EMBEDDED={}",
                library.display()
            );
            println!("cargo::rustc-cfg=embedded_fmu");
        }
        other => println!(
            "cargo::warning=the FMU library was not built ({other:?}): `auvtrack fmu` will look for it beside the executable"
        ),
    }
}
