//! `auvtrack fmu`: an FMI 2.0 co-simulation FMU of a scenario, written as
//! a zip archive of `modelDescription.xml`, the shared library of
//! `auvtrack-fmu` under `binaries/<platform>/` and the scenario under
//! `resources/` (docs/fmu.md).

use std::borrow::Cow;
use std::io::Write;
use std::path::{Path, PathBuf};

use auvtrack_fmu::{Fmu, MODEL_IDENTIFIER, PART_RESOURCE, Part, SCENARIO_RESOURCE};
use auvtrack_sim::ControllerKind;
use zip::write::SimpleFileOptions;

use crate::failure::Failure;
use crate::out_file;

/// The environment variable naming the FMU library to pack instead of
/// the one beside the executable.
const LIBRARY_VARIABLE: &str = "AUVTRACK_FMU_LIBRARY";

/// The file `fmu --out` writes: replaced only when it is an FMU auvtrack
/// wrote.
const FMU: out_file::Kind = out_file::Kind {
    name: "an FMU auvtrack wrote",
    is_ours: is_fmu,
};

/// Whether the file at `path` is an FMU auvtrack wrote: a zip archive
/// whose `modelDescription.xml` names auvtrack as its `generationTool`
/// (in the head of the file, where `auvtrack_fmu::model_description`
/// writes it).
fn is_fmu(path: &Path) -> bool {
    use std::io::Read;
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let Ok(mut zip) = zip::ZipArchive::new(file) else {
        return false;
    };
    let Ok(description) = zip.by_name("modelDescription.xml") else {
        return false;
    };
    let mut head = Vec::new();
    if description.take(4096).read_to_end(&mut head).is_err() {
        return false;
    }
    String::from_utf8_lossy(&head).contains(" generationTool=\"auvtrack ")
}

/// Write the FMU of `part` of `scenario` with `controller` to `out`
/// (replacing only an FMU auvtrack wrote: [`out_file::check`]).
pub fn command(
    scenario: &str,
    part: Part,
    controller: ControllerKind,
    out: &Path,
    quiet: bool,
) -> Result<u8, Failure> {
    let loaded = crate::load_scenario(scenario)?;
    let fmu = Fmu::new(loaded, part, controller).map_err(Failure::input)?;
    out_file::check(out, &FMU, None)?;
    let (platform, binary) = library()?;
    let archive = archive(&fmu, platform, &binary)
        .map_err(|e| Failure::input(format!("cannot build the FMU archive: {e}")))?;
    std::fs::write(out, archive)
        .map_err(|e| Failure::input(format!("cannot write {}: {e}", out.display())))?;
    if !quiet {
        println!(
            "wrote {} ({} FMU of scenario `{}`, FMI 2.0 co-simulation, {platform}, h = {} s)",
            out.display(),
            part.name(),
            fmu.scenario.name,
            fmu.scenario.simulation.step
        );
    }
    Ok(0)
}

/// The FMU library of a release build, embedded (crates/auvtrack/build.rs).
#[cfg(embedded_fmu)]
const EMBEDDED: Option<&[u8]> = Some(include_bytes!(env!("AUVTRACK_FMU_EMBEDDED")));
#[cfg(not(embedded_fmu))]
const EMBEDDED: Option<&[u8]> = None;

/// The FMI platform folder of this build and the FMU library:
/// `$AUVTRACK_FMU_LIBRARY`, else the one embedded in a release build, else
/// the one beside the executable (`cargo build` puts both in
/// `target/<profile>/`).
fn library() -> Result<(&'static str, Cow<'static, [u8]>), Failure> {
    use std::env::consts::{ARCH, DLL_PREFIX, DLL_SUFFIX, OS};
    let platform = match (OS, ARCH) {
        ("linux", "x86_64") => "linux64",
        ("windows", "x86_64") => "win64",
        ("macos", _) => "darwin64",
        _ => {
            return Err(Failure::input(format!(
                "FMI 2.0 names no platform folder for {OS} on {ARCH}"
            )));
        }
    };
    let named = std::env::var_os(LIBRARY_VARIABLE).filter(|p| !p.is_empty());
    let path = match (named, EMBEDDED) {
        (Some(p), _) => PathBuf::from(p),
        (None, Some(bytes)) => return Ok((platform, Cow::Borrowed(bytes))),
        (None, None) => std::env::current_exe()
            .map_err(|e| Failure::input(format!("cannot locate the auvtrack executable: {e}")))?
            .with_file_name(format!("{DLL_PREFIX}{MODEL_IDENTIFIER}{DLL_SUFFIX}")),
    };
    if !path.is_file() {
        return Err(Failure::input(format!(
            "the FMU library {} is missing: build it with `cargo build` (it goes beside target/<profile>/auvtrack), or name it in {LIBRARY_VARIABLE} (docs/fmu.md)",
            path.display()
        )));
    }
    let binary = std::fs::read(&path).map_err(|e| {
        Failure::input(format!(
            "cannot read the FMU library {}: {e}",
            path.display()
        ))
    })?;
    Ok((platform, Cow::Owned(binary)))
}

/// The `.fmu` archive of `fmu` with the library `binary` for `platform`.
fn archive(fmu: &Fmu, platform: &str, binary: &[u8]) -> zip::result::ZipResult<Vec<u8>> {
    let suffix = std::env::consts::DLL_SUFFIX;
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let (description, scenario, part) = (
        auvtrack_fmu::model_description(fmu),
        fmu.scenario_resource(),
        fmu.part_resource(),
    );
    let files: [(String, &[u8]); 4] = [
        ("modelDescription.xml".to_string(), description.as_bytes()),
        (
            format!("binaries/{platform}/{MODEL_IDENTIFIER}{suffix}"),
            binary,
        ),
        (
            format!("resources/{SCENARIO_RESOURCE}"),
            scenario.as_bytes(),
        ),
        (format!("resources/{PART_RESOURCE}"), part.as_bytes()),
    ];
    for (name, bytes) in files {
        zip.start_file(name, options)?;
        zip.write_all(bytes)?;
    }
    Ok(zip.finish()?.into_inner())
}
