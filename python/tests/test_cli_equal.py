"""The Python results are the command line's: same floats in the run
columns, the same metrics, the same campaign rows and summary bytes, and
folders that the CLI reads (merge)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import auvtrack as at
from conftest import read_csv


def same(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or a == b


@pytest.fixture(scope="module")
def paper_adrc():
    return at.run("paper", controller="adrc")


@pytest.fixture
def cli_paper(run_cli, tmp_path):
    run_cli("run", "paper", "--controller", "both", "--no-plots", "--quiet", "--out", "cli")
    return tmp_path / "cli"


def test_run_columns_equal_the_cli_csv_exactly(paper_adrc, cli_paper):
    header, rows = read_csv(cli_paper / "adrc.csv")
    assert paper_adrc.columns == header
    assert len(paper_adrc) == len(rows)
    for j, name in enumerate(header):
        ours = paper_adrc[name]
        assert ours.dtype == np.float64
        theirs = np.array([float(r[j]) for r in rows])
        assert np.array_equal(ours, theirs, equal_nan=True), name
    assert np.array_equal(paper_adrc.t, paper_adrc["t"])


def test_metrics_equal_metrics_json(paper_adrc, cli_paper):
    theirs = json.loads((cli_paper / "metrics.json").read_text())["adrc"]
    ours = paper_adrc.metrics
    assert list(ours) != [] and set(ours) == set(theirs)
    for name, value in theirs.items():
        mine = ours[name]
        if value is None:  # NaN or a time that never happened
            assert mine is None or math.isnan(mine), name
        else:
            assert mine == value, name


def test_both_gives_a_dict_equal_to_single_runs(paper_adrc, cli_paper):
    both = at.run("paper", controller="both")
    assert sorted(both) == ["adrc", "smc"]
    assert np.array_equal(both["adrc"]["x"], paper_adrc["x"])
    header, rows = read_csv(cli_paper / "smc.csv")
    j = header.index("tau_q")
    assert np.array_equal(both["smc"]["tau_q"], [float(r[j]) for r in rows])


def test_saved_run_folder_is_byte_identical_to_the_cli(paper_adrc, run_cli, tmp_path):
    run_cli("run", "paper", "--controller", "adrc", "--no-plots", "--quiet", "--out", "cli1")
    out = paper_adrc.save(tmp_path / "py", plots=False)
    for name in ["adrc.csv", "metrics.json", "scenario.toml"]:
        assert (out / name).read_bytes() == (tmp_path / "cli1" / name).read_bytes(), name
    manifest = json.loads((out / "manifest.json").read_text())
    cli_manifest = json.loads((tmp_path / "cli1" / "manifest.json").read_text())
    assert manifest["scenario_sha256"] == cli_manifest["scenario_sha256"]
    assert manifest["format_version"] == cli_manifest["format_version"]
    assert set(manifest) <= set(cli_manifest) and manifest["command"] == "run"
    assert manifest["runs"]["adrc"]["end"] == "finished"
    # Saving again replaces an earlier run; a foreign folder is refused.
    paper_adrc.save(tmp_path / "py", plots=False)
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "notes.txt").write_text("mine")
    with pytest.raises(OSError, match="not an auvtrack output"):
        paper_adrc.save(tmp_path / "foreign")


def test_decimation_and_actuator_columns(tmp_path, run_cli):
    r = at.run("paper", controller="smc", decimation=1)
    assert len(r) == 15001 and r.t[1] == 0.01
    sat = at.run("saturation", controller="adrc")
    run_cli("run", "saturation", "--controller", "adrc", "--no-plots", "--quiet", "--out", "sat")
    header, rows = read_csv(tmp_path / "sat" / "adrc.csv")
    assert sat.columns == header and "tau_u_cmd" in header
    j = header.index("tau_r_cmd")
    assert np.array_equal(sat["tau_r_cmd"], [float(r[j]) for r in rows])


MC_RUNS = 6


@pytest.fixture(scope="module")
def campaign():
    return at.mc("paper-mc", runs=MC_RUNS, seed=7, jobs=2)


def test_mc_equals_the_cli_runs_csv(campaign, run_cli, tmp_path):
    run_cli("mc", "paper-mc", "--runs", str(MC_RUNS), "--seed", "7", "--no-plots", "--quiet", "--out", "mc")
    header, rows = read_csv(tmp_path / "mc" / "runs.csv")
    runs = campaign.runs
    assert list(runs) == header
    assert len(runs["run"]) == len(rows) == 2 * MC_RUNS
    for j, name in enumerate(header):
        col = runs[name]
        for i, text in enumerate(r[j] for r in rows):
            v = col[i]
            if name in ("controller", "end", "detail"):
                assert v == text, (name, i)
            elif col.dtype == bool:
                assert text == ("true" if v else "false"), (name, i)
            else:
                assert same(float(v), float(text) if text else math.nan), (name, i, v, text)
    assert campaign.summary_json == (tmp_path / "mc" / "summary.json").read_text()
    assert campaign.summary == json.loads(campaign.summary_json)
    header, rows = read_csv(tmp_path / "mc" / "envelope.csv")
    env = campaign.envelope
    assert list(env) == header
    for j, name in enumerate(header):
        assert all(
            same(float(a), float(b) if b else math.nan) for a, b in zip(env[name], (r[j] for r in rows))
        ), name


def test_shards_merge_like_the_cli(campaign, run_cli, tmp_path):
    shards = [at.mc("paper-mc", runs=MC_RUNS, seed=7, shard=(k, 3)) for k in (1, 2, 3)]
    assert [s.runs_completed for s in shards] == [2, 2, 2]
    merged = at.merge_mc(shards)
    assert merged.summary_json == campaign.summary_json
    # The saved shard folders merge with the CLI, byte-identically.
    dirs = [str(s.save(tmp_path / f"s{k}", plots=False)) for k, s in enumerate(shards)]
    run_cli("mc", "merge", "--out", "merged", "--no-plots", "--quiet", *dirs)
    assert (tmp_path / "merged" / "summary.json").read_text() == campaign.summary_json
    assert at.merge_mc(dirs).summary_json == campaign.summary_json
    # And the CLI's shard folders merge in Python.
    for k in (1, 2):
        run_cli("mc", "paper-mc", "--runs", "4", "--seed", "3", "--shard", f"{k}/2", "--no-plots", "--quiet", "--out", f"c{k}")
    whole = at.mc("paper-mc", runs=4, seed=3)
    assert at.merge_mc([tmp_path / "c1", tmp_path / "c2"]).summary_json == whole.summary_json
    with pytest.raises(ValueError, match="missing"):
        at.merge_mc(shards[:2])
    with pytest.raises(ValueError, match="more than one shard"):
        at.merge_mc([shards[0], shards[0], shards[1], shards[2]])


def test_saved_campaign_folder_matches_the_cli(campaign, run_cli, tmp_path):
    run_cli("mc", "paper-mc", "--runs", str(MC_RUNS), "--seed", "7", "--no-plots", "--quiet", "--out", "mc")
    out = campaign.save(tmp_path / "py", plots=False)
    for name in ["runs.csv", "ratio_traces.csv", "envelope.csv", "summary.json", "scenario.toml"]:
        assert (out / name).read_bytes() == (tmp_path / "mc" / name).read_bytes(), name
    ours = json.loads((out / "manifest.json").read_text())
    theirs = json.loads((tmp_path / "mc" / "manifest.json").read_text())
    assert set(ours) <= set(theirs)
    for key in ["format_version", "command", "campaign", "status", "runs_planned", "runs_completed", "diverged"]:
        assert ours[key] == theirs[key], key
