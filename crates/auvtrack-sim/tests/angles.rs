//! Angles in scenario files: a plain number is radians, a string carries
//! its unit (`"30 deg"`, `"30°"`, `"0.5 rad"`), in every angle key (the
//! keys of unit [rad] in the key reference), in `[montecarlo]` supports and
//! in `simulation.pitch_limit`; the resolved scenario is written in radians.

use auvtrack_sim::Scenario;
use auvtrack_sim::keys::{KEYS, is_angle};
use auvtrack_sim::montecarlo::{Campaign, Distribution};

const SPELLINGS: &str = "\"30 deg\", \"30°\" or \"0.5 rad\"";

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn error(text: &str) -> String {
    Scenario::from_toml(text, "angles.toml")
        .expect_err("refused")
        .to_string()
}

#[test]
fn every_angle_key_takes_a_unit_string() {
    let wl2 = Scenario::from_toml(
        "[initial]\ntheta = \"2 deg\"\npsi = \"-3°\"\n\
         [[disturbance.u.terms]]\namplitude = 1.0\nomega = 0.1\nphase = \"90 deg\"\nkind = \"sin\"\n\
         [current.speed]\nmean = 0.1\nphase = \"0.5 rad\"\n\
         [current.direction]\nmean = \"45 deg\"\namplitude = \"5 deg\"\nomega = 0.01\nphase = \"180°\"\n\
         [current.vertical]\nphase = \"10 deg\"\n\
         [controller.guidance]\nderivative = \"limited\"\nloop_gain_angle = \"3 deg\"\n\
         [simulation]\npitch_limit = \"80 deg\"\n",
        "angles.toml",
    )
    .unwrap();
    assert_eq!(wl2.initial.theta, deg(2.0));
    assert_eq!(wl2.initial.psi, deg(-3.0));
    assert_eq!(wl2.disturbance.u.terms[0].phase, deg(90.0));
    assert_eq!(wl2.current.speed.phase, 0.5);
    assert_eq!(wl2.current.direction.mean, deg(45.0));
    assert_eq!(wl2.current.direction.amplitude, deg(5.0));
    assert_eq!(wl2.current.direction.phase, std::f64::consts::PI);
    assert_eq!(wl2.current.vertical.phase, deg(10.0));
    assert_eq!(wl2.controller.guidance.loop_gain_angle, deg(3.0));
    assert_eq!(wl2.simulation.pitch_limit, deg(80.0));

    let line = Scenario::from_toml(
        "[trajectory]\nkind = \"line\"\nheading = \"30 deg\"\n[initial]\nx = 0.0\ny = 0.0\nz = 0.0\n",
        "angles.toml",
    )
    .unwrap();
    let auvtrack_sim::scenario::TrajectorySpec::Line(l) = &line.trajectory else {
        panic!("a line")
    };
    assert_eq!(l.heading, deg(30.0));

    let remus = Scenario::from_toml(
        "[vehicle]\nkind = \"remus100\"\n[initial]\nphi = \"1 deg\"\ndelta_r = \"5 deg\"\ndelta_s = \"-5°\"\n\
         [controller]\nkind = \"open_loop\"\nschedule = [{ t = 0.0, delta_r = \"5 deg\", delta_s = \"-5 deg\", n = 1525.0 }]\n",
        "angles.toml",
    )
    .unwrap();
    assert_eq!(remus.initial.phi, deg(1.0));
    assert_eq!(remus.initial.delta_r, deg(5.0));
    assert_eq!(remus.initial.delta_s, deg(-5.0));
    assert_eq!(remus.controller.schedule[0].delta_r, Some(deg(5.0)));
    assert_eq!(remus.controller.schedule[0].delta_s, Some(deg(-5.0)));
}

#[test]
fn a_plain_number_stays_radians_and_the_resolved_file_is_in_radians() {
    let s = Scenario::from_toml("[initial]\npsi = 0.1\ntheta = \"1 deg\"\n", "a.toml").unwrap();
    assert_eq!(s.initial.psi, 0.1);
    let written = s.to_toml();
    assert!(!written.contains("deg"), "{written}");
    assert!(
        written.contains(&format!("theta = {}", deg(1.0))),
        "{written}"
    );
    assert!(
        written.contains(&format!("pitch_limit = {}", deg(85.0))),
        "{written}"
    );
    assert_eq!(Scenario::from_toml(&written, "again").unwrap(), s);
}

#[test]
fn a_bad_unit_string_is_refused_naming_the_key_and_the_spellings() {
    for (text, key) in [
        ("[initial]\npsi = \"30 degrees\"\n", "initial.psi"),
        (
            "[current.direction]\nmean = \"north\"\n",
            "current.direction.mean",
        ),
        (
            "[simulation]\npitch_limit = \"80\"\n",
            "simulation.pitch_limit",
        ),
    ] {
        let e = error(text);
        assert!(e.contains(key), "{e}");
        assert!(e.contains(SPELLINGS), "{e}");
    }
    // Only angle keys take one.
    let e = error("[initial]\nx = \"3 deg\"\n");
    assert!(e.contains("initial.x"), "{e}");
}

#[test]
fn the_pitch_limit_is_given_in_one_unit_at_a_time() {
    let deg_form = Scenario::from_toml("[simulation]\npitch_limit_deg = 60.0\n", "a.toml").unwrap();
    assert_eq!(deg_form.simulation.pitch_limit, deg(60.0));
    assert!(
        deg_form
            .to_toml()
            .contains(&format!("pitch_limit = {}", deg(60.0)))
    );
    assert!(!deg_form.to_toml().contains("pitch_limit_deg"));
    let e = error("[simulation]\npitch_limit = 1.0\npitch_limit_deg = 60.0\n");
    assert!(e.contains("not both"), "{e}");
    let e = error("[simulation]\npitch_limit_deg = 90.0\n");
    assert!(e.contains("simulation.pitch_limit"), "{e}");
}

#[test]
fn montecarlo_supports_of_angle_keys_take_units_and_others_refuse_them() {
    let s = Scenario::from_toml(
        "[montecarlo]\n\"initial.psi\" = { uniform = [\"-10 deg\", \"10 deg\"] }\n\
         \"disturbance.u.terms[0].phase\" = { normal = { mean = \"0 deg\", sd = \"30°\", min = -1.0, max = 1.0 } }\n\
         \"current.direction.mean\" = { choice = [\"0 deg\", 1.5] }\n",
        "mc.toml",
    )
    .unwrap();
    let p = &s.montecarlo.parameters;
    assert_eq!(
        p["initial.psi"],
        Distribution::Uniform([deg(-10.0), deg(10.0)])
    );
    assert_eq!(
        p["current.direction.mean"],
        Distribution::Choice(vec![0.0, 1.5])
    );
    assert!(Campaign::new(&s).is_ok());
    let written = s.to_toml();
    assert!(
        !written.contains("deg") && !written.contains('°'),
        "{written}"
    );

    let e = error("[montecarlo]\n\"initial.psi\" = { uniform = [\"-10 degs\", 0.1] }\n");
    assert!(e.contains("initial.psi") && e.contains(SPELLINGS), "{e}");
    let e = error("[montecarlo]\n\"model.true_factors.m11\" = { uniform = [\"1 rad\", 1.2] }\n");
    assert!(e.contains("montecarlo.model.true_factors.m11"), "{e}");
    assert!(e.contains("not an angle key"), "{e}");
}

#[test]
fn the_angle_keys_are_the_keys_in_radians() {
    let angles: Vec<&str> = KEYS
        .iter()
        .filter(|k| k.unit == "[rad]")
        .map(|k| k.key.as_str())
        .collect();
    assert!(angles.len() >= 15, "{angles:?}");
    assert!(is_angle("initial.psi") && !is_angle("initial.x"));
}

/// Every angle leaf (unit [rad]) of `value`, by its concrete key path.
fn angle_leaves<'v>(
    value: &'v mut toml::Value,
    path: String,
    out: &mut Vec<(String, &'v mut toml::Value)>,
) {
    match value {
        toml::Value::Table(table) => {
            for (name, child) in table.iter_mut() {
                let key = if path.is_empty() {
                    name.clone()
                } else {
                    format!("{path}.{name}")
                };
                angle_leaves(child, key, out);
            }
        }
        toml::Value::Array(items) => {
            for (i, item) in items.iter_mut().enumerate() {
                angle_leaves(item, format!("{path}[{i}]"), out);
            }
        }
        toml::Value::Float(_) | toml::Value::Integer(_) if is_angle(&path) => {
            out.push((path, value))
        }
        _ => {}
    }
}

/// Each built-in scenario (and one REMUS 100 start that writes the keys
/// the built-ins leave at zero), resolved, with every angle written in
/// degrees reads back to the same angles; together they hold every angle
/// key of the key table, so a new angle key that refuses a unit fails here.
#[test]
fn every_angle_key_of_the_key_table_takes_a_unit_string() {
    let mut covered = std::collections::BTreeSet::new();
    let remus_start =
        "[vehicle]\nkind = \"remus100\"\n[initial]\nphi = 0.1\ndelta_r = 0.1\ndelta_s = -0.1\n";
    let scenarios = auvtrack_sim::scenario::BUILTIN
        .iter()
        .copied()
        .chain([("remus-start", remus_start)]);
    for (name, text) in scenarios {
        let resolved = Scenario::from_toml(text, name).unwrap().to_toml();
        let mut tree: toml::Value = toml::from_str(&resolved).unwrap();
        let mut leaves = Vec::new();
        angle_leaves(&mut tree, String::new(), &mut leaves);
        let mut expected = Vec::new();
        for (path, leaf) in leaves {
            let radians = leaf
                .as_float()
                .unwrap_or_else(|| leaf.as_integer().unwrap() as f64);
            *leaf = toml::Value::String(format!("{} deg", radians.to_degrees()));
            covered.insert(auvtrack_sim::keys::doc_of(&path).unwrap().key.clone());
            expected.push((path, radians));
        }
        let text = toml::to_string(&tree).unwrap();
        let again = Scenario::from_toml(&text, name)
            .unwrap_or_else(|e| panic!("{name} with its angles in degrees: {e}"));
        let mut back: toml::Value = toml::from_str(&again.to_toml()).unwrap();
        let mut leaves = Vec::new();
        angle_leaves(&mut back, String::new(), &mut leaves);
        let read: std::collections::BTreeMap<String, f64> = leaves
            .into_iter()
            .map(|(path, leaf)| (path, leaf.as_float().unwrap_or_default()))
            .collect();
        for (path, radians) in expected {
            let got = read[&path];
            assert!(
                (got - radians).abs() <= 1e-12 * radians.abs().max(1.0),
                "{name}: {path} = {got}, want {radians}"
            );
        }
    }
    let missing: Vec<&str> = KEYS
        .iter()
        .filter(|k| k.unit == "[rad]" && !covered.contains(&k.key))
        .map(|k| k.key.as_str())
        .collect();
    assert!(
        missing.is_empty(),
        "no built-in scenario writes the angle keys {missing:?}: add them to this test's scenarios"
    );
}

#[test]
fn an_angle_out_of_range_is_named_as_written() {
    for (text, key, written) in [
        (
            "[initial]\npsi = \"400 deg\"\n",
            "initial.psi",
            "\"400 deg\"",
        ),
        (
            "[current.direction]\nmean = \"720°\"\n",
            "current.direction.mean",
            "\"720°\"",
        ),
        (
            "[[disturbance.u.terms]]\namplitude = 1.0\nomega = 0.1\nphase = \"400 deg\"\nkind = \"sin\"\n",
            "disturbance.u.terms[0].phase",
            "\"400 deg\"",
        ),
    ] {
        let e = error(text);
        assert!(
            e.contains(&format!("`{key}` = {written}")) && e.contains("[−360°, 360°]"),
            "{e}"
        );
        assert!(!e.contains("meant in degrees"), "{e}");
    }
    let e = error("[initial]\npsi = \"7 rad\"\n");
    assert!(e.contains("= \"7 rad\"") && e.contains("6.2832 rad"), "{e}");
    // A plain number is radians, and may have been meant in degrees.
    let e = error("[initial]\npsi = 40.0\n");
    assert!(
        e.contains("`initial.psi` = 40") && e.contains("if 40 was meant in degrees"),
        "{e}"
    );
}
