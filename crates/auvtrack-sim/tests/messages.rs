//! Messages name the key a user must change, in the words of a scenario
//! file: the step behind an unstable observer, the trajectory behind an
//! initial error outside the barrier, a distribution given two kinds.

use auvtrack_sim::Scenario;

fn error(text: &str) -> String {
    Scenario::from_toml(text, "test.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn a_step_too_long_for_the_observers_names_the_step() {
    let e = error("[simulation]\nstep = 0.2\n");
    assert!(
        e.contains("controller.observer.u") && e.contains("`simulation.step`"),
        "{e}"
    );
}

#[test]
fn an_initial_error_outside_the_barrier_names_the_trajectory_too() {
    let e = error("[trajectory]\nkind = \"helix\"\nradius = 40.0\n");
    assert!(
        e.contains("`initial`") && e.contains("[trajectory]") && e.contains("p_d(0)"),
        "{e}"
    );
}

#[test]
fn a_distribution_of_two_kinds_is_said_in_scenario_words() {
    let e = error(
        "[montecarlo]\n\"initial.x\" = { uniform = [0.1, 0.2], normal = { mean = 0.0, sd = 1.0 } }\n",
    );
    assert!(
        e.contains("exactly one kind of distribution") && !e.contains("wanted exactly"),
        "{e}"
    );
    let e = error("[montecarlo]\n\"initial.x\" = {}\n");
    assert!(
        !e.contains("wanted exactly") && !e.contains("0 elements"),
        "{e}"
    );
}

#[test]
fn echoed_values_are_short() {
    let e = error(&format!("name = \"{}\"\n", "/".repeat(1_000_000)));
    assert!(e.len() < 2_000, "{} bytes of message", e.len());
}

#[test]
fn a_uniform_of_any_other_length_than_two_is_refused() {
    for list in [
        "[0.9, 1.0, 1.1]",
        "[0.9]",
        "[]",
        "[\"-10 deg\", \"10 deg\", \"20 deg\"]",
    ] {
        let key = if list.contains("deg") {
            "initial.psi"
        } else {
            "model.true_factors.m11"
        };
        let e = error(&format!(
            "[montecarlo]\n\"{key}\" = {{ uniform = {list} }}\n"
        ));
        assert!(
            e.contains("test.toml")
                && e.contains(key)
                && e.contains("expected an array of length 2"),
            "{list}: {e}"
        );
    }
}

/// A reference that stops for an instant only (a held waypoint the path
/// passes and comes back to, a reversal inside one short leg) is refused,
/// however short the stop.
#[test]
fn a_reference_that_stops_anywhere_in_the_run_is_refused() {
    for (interpolation, waypoints) in [
        (
            "bounded_hermite",
            "{t=0,x=0,y=0,z=0}, {t=10,x=10,y=0,z=0}, {t=20,x=10,y=0,z=0}, {t=30,x=20,y=0,z=0}",
        ),
        (
            "natural_spline",
            "{t=0,x=0,y=0,z=0}, {t=10,x=10,y=0,z=0}, {t=20,x=20,y=0,z=0}, {t=21,x=5,y=0,z=0}, {t=30,x=0,y=0,z=0}",
        ),
    ] {
        let text = format!(
            "[simulation]\nduration = 30.0\n[initial]\nx = 0.0\ny = 0.0\nz = 0.0\n\
             [trajectory]\nkind = \"waypoints\"\ninterpolation = \"{interpolation}\"\nwaypoints = [{waypoints}]\n"
        );
        let e = error(&text);
        assert!(
            e.contains("`trajectory`") && e.contains("the reference must move horizontally"),
            "{interpolation}: {e}"
        );
        // Within the run only: the first path stops after t = 10 s.
        if interpolation == "bounded_hermite" {
            let early = text.replace(
                "duration = 30.0",
                "duration = 10.0\n[metrics]\nsteady_after = 5.0",
            );
            Scenario::from_toml(&early, "test.toml").expect("no stop before 10 s");
        }
    }
}

#[test]
fn a_montecarlo_entry_that_is_no_distribution_or_a_value_the_key_refuses_is_said_so() {
    let e = error("[montecarlo]\n\"model.true_factors.m11\" = 1.0\n");
    assert!(
        e.contains("montecarlo.model.true_factors.m11")
            && e.contains("expected a distribution table")
            && e.contains("uniform = [lo, hi]"),
        "{e}"
    );
    let e = error("[montecarlo]\n\"sensors.x.delay\" = { choice = [0, -1] }\n");
    assert!(
        e.contains("sensors.x.delay")
            && e.contains("whole number from 0")
            && !e.contains("is not a scenario key")
            && !e.contains("u32"),
        "{e}"
    );
    // An unknown key is still one.
    let e = error("[montecarlo]\n\"controller.gains.k9\" = { choice = [0.1] }\n");
    assert!(e.contains("k9"), "{e}");
}
