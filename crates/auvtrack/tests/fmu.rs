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

#[cfg(unix)]
#[test]
fn out_replaces_only_an_fmu_auvtrack_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let library = dir.path().join("stand-in.so");
    std::fs::write(&library, b"not really a library").unwrap();
    let library = library.to_str().unwrap();
    let write = |out: &str| {
        fmu(
            &["paper", "--part", "plant", "--out", out],
            dir.path(),
            library,
        )
    };
    // An FMU auvtrack wrote is replaced.
    for _ in 0..2 {
        let o = write("p.fmu");
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let refused = |out: &str, why: &str| {
        let o = write(out);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(&format!("--out {out}: {why}")), "{err}");
    };
    // A user's file, and an FMU another tool generated.
    std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
    refused("notes.txt", "exists and is not an FMU auvtrack wrote");
    let mut other = zip::ZipWriter::new(std::fs::File::create(dir.path().join("o.fmu")).unwrap());
    other
        .start_file(
            "modelDescription.xml",
            zip::write::SimpleFileOptions::default(),
        )
        .unwrap();
    std::io::Write::write_all(
        &mut other,
        br#"<fmiModelDescription fmiVersion="2.0" generationTool="OpenModelica">"#,
    )
    .unwrap();
    other.finish().unwrap();
    let theirs = std::fs::read(dir.path().join("o.fmu")).unwrap();
    refused("o.fmu", "exists and is not an FMU auvtrack wrote");
    // A symbolic link (its target is never written).
    std::fs::create_dir(dir.path().join("elsewhere")).unwrap();
    std::fs::write(dir.path().join("elsewhere/p2.txt"), "theirs").unwrap();
    std::os::unix::fs::symlink("elsewhere/p2.txt", dir.path().join("link.fmu")).unwrap();
    refused("link.fmu", "exists and is not a regular file");
    // A file of an auvtrack output folder.
    std::fs::write(
        dir.path().join("short.toml"),
        "[simulation]\nduration = 1.0\n[metrics]\nsteady_after = 0.5\nobserver_after = 0.5\n",
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_auvtrack"))
        .args(["run", "short.toml", "--out", "r2", "--no-plots", "--quiet"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read(dir.path().join("r2/adrc.csv")).unwrap();
    refused("r2/adrc.csv", "is a file of the auvtrack output folder r2");
    let read = |p: &str| std::fs::read(dir.path().join(p)).unwrap();
    assert_eq!(read("notes.txt"), b"mine");
    assert_eq!(read("o.fmu"), theirs);
    assert_eq!(read("elsewhere/p2.txt"), b"theirs");
    assert_eq!(read("r2/adrc.csv"), csv);
}

#[test]
fn a_plant_fmu_refuses_a_controller() {
    let dir = tempfile::tempdir().unwrap();
    for law in ["adrc", "smc"] {
        let o = fmu(
            &[
                "paper",
                "--part",
                "plant",
                "--controller",
                law,
                "--out",
                "p.fmu",
            ],
            dir.path(),
            "none",
        );
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains(&format!(
                "--controller {law}: the plant FMU has no controller"
            )),
            "{err}"
        );
    }
    assert!(!dir.path().join("p.fmu").exists());
}
