//! `auvtrack fmu`: the archive it writes (with a stand-in library named by
//! `AUVTRACK_FMU_LIBRARY`, so that packing is tested without the cdylib)
//! and the scenarios it refuses. The FMUs themselves are tested with FMPy
//! (`python/tests/test_fmu.py`).

use std::io::Read;
use std::process::{Command, Output};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `auvtrack fmu args` with `library` as the FMU library.
fn fmu(args: &[&str], dir: &std::path::Path, library: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .arg("fmu")
        .args(args)
        .env("AUVTRACK_FMU_LIBRARY", library)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

#[test]
fn the_archive_holds_the_description_the_library_and_the_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let library = dir.path().join("stand-in.so");
    std::fs::write(&library, b"not really a library").unwrap();
    let o = fmu(
        &[
            "remus100-helix",
            "--part",
            "controller",
            "--controller",
            "smc",
            "--out",
            "c.fmu",
        ],
        dir.path(),
        library.to_str().unwrap(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let file = std::fs::File::open(dir.path().join("c.fmu")).unwrap();
    let mut archive = zip::ZipArchive::new(file).unwrap();
    let mut names: Vec<String> = archive.file_names().map(str::to_string).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "binaries/linux64/auvtrack_fmu.so",
            "modelDescription.xml",
            "resources/part.toml",
            "resources/scenario.toml",
        ]
    );
    let read = |archive: &mut zip::ZipArchive<std::fs::File>, name: &str| {
        let mut text = String::new();
        archive
            .by_name(name)
            .unwrap()
            .read_to_string(&mut text)
            .unwrap();
        text
    };
    assert_eq!(
        read(&mut archive, "binaries/linux64/auvtrack_fmu.so"),
        "not really a library"
    );
    assert_eq!(
        read(&mut archive, "resources/part.toml"),
        "part = \"controller\"\ncontroller = \"smc\"\n"
    );
    let description = read(&mut archive, "modelDescription.xml");
    for needle in [
        r#"fmiVersion="2.0""#,
        r#"variableNamingConvention="structured""#,
        r#"canGetAndSetFMUstate="false""#,
        r#"<DefaultExperiment startTime="0.0" stopTime="200.0" stepSize="0.01"/>"#,
        r#"name="controller.smc.eta_u""#,
        r#"name="delta_r_cmd""#,
        r#"unit="rpm""#,
    ] {
        assert!(description.contains(needle), "{needle} in\n{description}");
    }
    let scenario = read(&mut archive, "resources/scenario.toml");
    assert!(scenario.contains("kind = \"remus100\""), "{scenario}");
}

#[test]
fn split_parts_refuse_sensors_and_the_applied_observer_input() {
    let dir = tempfile::tempdir().unwrap();
    let applied = dir.path().join("applied.toml");
    std::fs::write(&applied, "[actuators]\nobserver_input = \"applied\"\n").unwrap();
    for part in ["controller", "plant"] {
        let o = fmu(
            &["sensor-noise", "--part", part, "--out", "x.fmu"],
            dir.path(),
            "none",
        );
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("[sensors]"), "{}", stderr(&o));
        let o = fmu(
            &[applied.to_str().unwrap(), "--part", part, "--out", "x.fmu"],
            dir.path(),
            "none",
        );
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("observer_input = \"applied\""),
            "{}",
            stderr(&o)
        );
    }
    assert!(!dir.path().join("x.fmu").exists());
}

#[test]
fn a_missing_library_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let o = fmu(
        &["paper", "--part", "closed-loop", "--out", "x.fmu"],
        dir.path(),
        "/nonexistent/libauvtrack_fmu.so",
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the FMU library /nonexistent/libauvtrack_fmu.so is missing"),
        "{}",
        stderr(&o)
    );
}
