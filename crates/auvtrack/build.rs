//! In a release build (`cargo build --release`, `cargo run --release`,
//! `cargo install --path crates/auvtrack`) hand the CLI the path of the FMU
//! library that this same build makes, which the CLI embeds, so that an
//! installed `auvtrack fmu` needs no file beside it.
//!
//! `auvtrack-fmu` is a dependency of the CLI whose crate types are `cdylib`
//! and `rlib`: Cargo compiles both in one rustc call, the shared library into
//! `<target>/<profile>/deps/` (not uplifted beside the executable when only
//! the CLI is built), and starts compiling a binary only when its
//! dependencies are complete (a binary links: no pipelining on metadata).
//! So the library exists when `include_bytes!` in `src/fmu.rs` reads it,
//! without a second build of the core (Cargo has no stable way to depend on
//! another package's cdylib; a nested `cargo build` cost more CPU time than
//! the CLI's own build). Debug builds (tests, clippy, docs) do not embed it:
//! their CLI packs the library beside its executable.

use std::env;
use std::path::PathBuf;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(embedded_fmu)");
    println!("cargo::rerun-if-changed=build.rs");
    if env::var("PROFILE").as_deref() != Ok("release") {
        return;
    }
    // OUT_DIR is <target>/<profile>/build/auvtrack-<hash>/out.
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("set by cargo"));
    let Some(profile) = out.ancestors().nth(3) else {
        println!(
            "cargo::warning=unexpected OUT_DIR {}: `auvtrack fmu` will look for the FMU library beside the executable",
            out.display()
        );
        return;
    };
    let (prefix, suffix) = match env::var("CARGO_CFG_TARGET_OS").as_deref() {
        Ok("windows") => ("", ".dll"),
        Ok("macos") => ("lib", ".dylib"),
        _ => ("lib", ".so"),
    };
    let library = profile
        .join("deps")
        .join(format!("{prefix}auvtrack_fmu{suffix}"));
    println!(
        "cargo::rustc-env=AUVTRACK_FMU_EMBEDDED={}",
        library.display()
    );
    println!("cargo::rustc-cfg=embedded_fmu");
}
