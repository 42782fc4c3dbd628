//! A user's controller in a campaign (`montecarlo::execute_with`): built
//! per run by a factory, labelled by the user, aggregated by the same
//! statistics and files as the built-in campaign.

use std::sync::atomic::AtomicBool;

use auvtrack_core::Controller;
use auvtrack_sim::montecarlo::{
    Campaign, CampaignError, CampaignId, ControllerFactory, Draw, Entrant, Plan, Shard, Summary,
    execute, execute_with,
};
use auvtrack_sim::runner::builtin_controller;
use auvtrack_sim::{ControllerKind, RunError, Scenario};

fn plan(runs: u64) -> Plan {
    Plan {
        seed: 5,
        runs,
        shard: Shard::WHOLE,
        jobs: 1,
        keep_traces: 0,
    }
}

fn id(runs: u64) -> CampaignId {
    CampaignId {
        scenario_sha256: "test".into(),
        seed: 5,
        runs,
        shard: Shard::WHOLE,
    }
}

/// The paper's ADRC, rebuilt for each draw as a user's controller would be.
fn adrc_factory(draw: &Draw) -> Result<Box<dyn Controller + Send>, RunError> {
    Ok(Box::new(builtin_controller(
        &draw.scenario,
        ControllerKind::Adrc,
    )?))
}

fn short_campaign() -> Campaign {
    let mut s = Scenario::load("paper-mc").unwrap();
    s.simulation.duration = 20.0;
    s.metrics.steady_after = 10.0;
    Campaign::new(&s).unwrap()
}

#[test]
fn a_factory_of_the_adrc_gives_the_builtin_adrc_rows_under_its_label() {
    let builtin = short_campaign();
    let ours = builtin
        .clone()
        .with_lineup(vec![
            Entrant::User("mine".into()),
            Entrant::Builtin(ControllerKind::Adrc),
        ])
        .unwrap();
    let stop = AtomicBool::new(false);
    let factory: &dyn ControllerFactory = &adrc_factory;
    let a = execute(&builtin, &plan(3), None, &stop, &|| {}).unwrap();
    let b = execute_with(&ours, &[factory], &plan(3), None, &stop, &|| {}).unwrap();
    assert_eq!(b.records.len(), 3);
    for (ra, rb) in a.records.iter().zip(&b.records) {
        assert_eq!(ra.values, rb.values);
        let (adrc, mine, adrc_again) = (&ra.controllers[0], &rb.controllers[0], &rb.controllers[1]);
        assert_eq!(mine.controller, Entrant::User("mine".into()));
        for c in [mine, adrc_again] {
            assert_eq!((c.end, c.end_time), (adrc.end, adrc.end_time));
            let bits = |m: &[auvtrack_sim::MetricValue]| -> Vec<u64> {
                m.iter().map(|v| v.as_f64().to_bits()).collect()
            };
            assert_eq!(bits(&c.metrics), bits(&adrc.metrics), "run {}", ra.run);
            assert_eq!(c.ratio, adrc.ratio);
        }
    }
    // The summary is the built-in one's, keyed by the lineup's names; the
    // pair is (mine, adrc), tied on every run.
    let summary = Summary::compute(&ours, &id(3), &b.records);
    let json = serde_json::to_value(&summary).unwrap();
    let text = serde_json::to_string(&summary).unwrap();
    assert!(text.contains("\"controllers\":{\"mine\":"), "{text}");
    assert_eq!(json["controllers"].as_object().unwrap().len(), 2);
    assert_eq!(json["controllers"]["mine"], json["controllers"]["adrc"]);
    let paired = &json["paired"];
    assert_eq!(paired["only_mine_finished"], 0);
    assert_eq!(
        paired["mine_win_rate"]["rmse_norm"], 0.5,
        "a tie on each run"
    );
    assert!(paired.get("adrc_win_rate").is_none());
}

#[test]
fn a_built_in_campaign_keeps_its_summary_keys_and_one_controller_has_no_pair() {
    let builtin = short_campaign();
    let stop = AtomicBool::new(false);
    let a = execute(&builtin, &plan(2), None, &stop, &|| {}).unwrap();
    let summary = Summary::compute(&builtin, &id(2), &a.records);
    let paired = serde_json::to_string(&summary.paired).unwrap();
    let positions: Vec<usize> = [
        "runs",
        "both_finished",
        "only_adrc_finished",
        "only_smc_finished",
        "neither_finished",
        "compared",
        "adrc_win_rate",
        "adrc_win_rate_both_finished",
    ]
    .iter()
    .map(|k| paired.find(&format!("\"{k}\":")).expect(k))
    .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{paired}");
    let alone = builtin
        .with_lineup(vec![Entrant::User("mine".into())])
        .unwrap();
    let factory: &dyn ControllerFactory = &adrc_factory;
    let b = execute_with(&alone, &[factory], &plan(2), None, &stop, &|| {}).unwrap();
    let json = serde_json::to_value(Summary::compute(&alone, &id(2), &b.records)).unwrap();
    assert!(json.get("paired").is_none(), "one controller: no pair");
    assert_eq!(json["controllers"]["mine"]["runs"], 2);
}

#[test]
fn bad_lineups_and_missing_factories_are_refused() {
    let c = short_campaign();
    for (lineup, needle) in [
        (vec![], "at least one"),
        (
            vec![Entrant::User("adrc".into())],
            "built-in controller's name",
        ),
        (vec![Entrant::User("my ctl".into())], "letters, digits"),
        (
            vec![Entrant::User("a".into()), Entrant::User("a".into())],
            "twice",
        ),
        (
            vec![Entrant::Builtin(ControllerKind::Alos)],
            "does not run the built-in controller `alos`",
        ),
    ] {
        let e = c.clone().with_lineup(lineup).unwrap_err();
        assert!(e.contains(needle), "{e}");
    }
    let mine = c.with_lineup(vec![Entrant::User("mine".into())]).unwrap();
    let e = execute(&mine, &plan(1), None, &AtomicBool::new(false), &|| {}).unwrap_err();
    assert!(
        matches!(e, CampaignError::Lineup(ref m) if m.contains("1 user controller(s) but 0 factories")),
        "{e}"
    );
}
