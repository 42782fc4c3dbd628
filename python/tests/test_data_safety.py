"""Nothing a user keeps is lost from Python either, and bad input is refused
with a clear error: saved folders follow the CLI's rules, counts are bounded
before anything is allocated, and a controller's odd answers are not taken
for numbers."""

import os
import sys

import pytest

import auvtrack as at


def short(name="paper", duration=2.0):
    return at.Scenario.builtin(name).with_values(
        {
            "simulation.duration": duration,
            "metrics.steady_after": duration / 2,
            "metrics.observer_after": 0.0,
        }
    )


class Hold:
    def step(self, t, measured, reference):
        return (100.0, 0.0, 0.0)


def test_save_never_deletes_a_users_file_even_with_force(tmp_path):
    thesis = tmp_path / "thesis"
    thesis.mkdir()
    (thesis / "thesis.tex").write_text("precious")
    r = at.run(short(), controller="adrc")
    for force in (False, True):
        with pytest.raises(OSError, match="thesis.tex"):
            r.save(thesis, force=force)
    assert (thesis / "thesis.tex").read_text() == "precious"
    # Its own folder is replaced, with every file hashed in the manifest.
    out = r.save(tmp_path / "mine")
    r.save(out)
    import json

    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["format_version"] == 4
    assert set(manifest["sha256"]) == set(manifest["files"]) - {"manifest.json"}


def test_counts_and_threads_are_bounded():
    with pytest.raises(ValueError, match="runs"):
        at.mc("paper-mc", runs=10**9, seed=1)
    with pytest.raises(ValueError, match="per core"):
        at.mc("paper-mc", runs=2, seed=1, jobs=100_000)


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX device files")
def test_scenario_files_are_read_only_when_regular():
    with pytest.raises(at.ScenarioError, match="not a regular file"):
        at.run("/dev/zero")
    with pytest.raises(at.ScenarioError, match="not a regular file"):
        at.Scenario.from_file("/dev/zero")


def test_a_controller_is_refused_for_an_open_loop_scenario():
    with pytest.raises(ValueError, match="open loop"):
        at.run(short("remus100-step"), controller=Hold())


def test_bytes_are_not_a_command():
    class Bytes:
        def step(self, t, measured, reference):
            return b"abc"

    with pytest.raises(TypeError, match="3 floats"):
        at.run(short(), controller=Bytes())


def test_a_telemetry_key_first_seen_mid_run_is_an_error():
    class Late(Hold):
        n = 0

        def telemetry(self):
            self.n += 1
            return {"a": 1.0} if self.n < 5 else {"a": 1.0, "b": 2.0}

    with pytest.raises(ValueError, match="`b`"):
        at.run(short(), controller=Late())


def test_merge_mc_refuses_one_path_and_names_shards_as_the_caller_knows_them():
    with pytest.raises(TypeError, match="not one path"):
        at.merge_mc("abc")
    a = at.mc(short("paper-mc"), runs=4, seed=1, shard=(1, 2))
    b = at.mc(short("paper-mc"), runs=4, seed=2, shard=(2, 2))
    with pytest.raises(ValueError) as e:
        at.merge_mc([a, b])
    assert "McResult of shard" in str(e.value)
    assert os.sep + "tmp" not in str(e.value) and "shard-1" not in str(e.value)


def test_in_memory_shards_merge_without_a_scratch_folder(tmp_path, monkeypatch):
    a = at.mc(short("paper-mc"), runs=4, seed=3, shard=(1, 2))
    b = at.mc(short("paper-mc"), runs=4, seed=3, shard=(2, 2))
    whole = at.mc(short("paper-mc"), runs=4, seed=3)
    b.save(tmp_path / "b", plots=False, report=False)
    # No temporary folder can be made: the merge reads what it holds.
    monkeypatch.setenv("TMPDIR", str(tmp_path / "absent"))
    assert at.merge_mc([a, b]).summary_json == whole.summary_json
    mixed = at.merge_mc([a, tmp_path / "b"])
    assert mixed.summary_json == whole.summary_json
    with pytest.raises(ValueError, match=r"item 1 \(McResult of shard 1/2\)"):
        at.merge_mc([a, a])


def test_a_run_too_large_for_memory_raises_memory_error_before_it_starts():
    huge = at.Scenario.builtin("paper").with_values({"simulation.duration": 5e6})
    with pytest.raises(MemoryError, match="decimation"):
        at.run(huge, controller="adrc", decimation=1)
    with pytest.raises(MemoryError, match="decimation"):
        at.Simulation(huge.with_values({"simulation.decimation": 1}), controller="adrc")


def test_numbers_beyond_what_a_key_takes_are_refused_not_saturated():
    sc = at.Scenario.builtin("paper")
    with pytest.raises(at.ScenarioError, match="sensors.seed.*whole number from"):
        sc.with_values({"sensors.seed": 2**64})
    with pytest.raises(at.ScenarioError, match="controller.gains.k1.*at most 1e6"):
        sc.with_values({"controller.gains.k1": 2**1000})
