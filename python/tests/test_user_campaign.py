"""Your own controller in a campaign: `at.mc(..., controller=factory)`.

The factory builds a fresh controller per run from the drawn scenario; the
campaign's statistics, envelope and folder are the CLI's (the same Rust
code); `jobs > 1` runs worker processes, bit-identical to `jobs = 1`.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import auvtrack as at

RUNS, SEED = 4, 7


def adrc_factory(draw):
    """The built-in ADRC as a Python controller, built for each draw."""
    return at.BuiltinController("adrc", draw)


def surge_only(t, measured, reference):
    """A plain-function controller: surge-speed control only."""
    return (200.0 * (reference.ud - measured[5]), 0.0, 0.0)


class SurgeOnly:
    def step(self, t, measured, reference):
        return surge_only(t, measured, reference)


def draws_seen(draw):
    """A factory that records which draw it was given in its controller."""
    ctl = SurgeOnly()
    ctl.seen = (draw.seed, draw.run)
    return ctl


def _rows(result, controller):
    runs = result.runs
    keep = runs["controller"] == controller
    return {name: col[keep] for name, col in runs.items() if name != "controller"}


def _assert_columns_equal(a, b):
    assert list(a) == list(b)
    for name, col in a.items():
        if col.dtype.kind == "f":
            assert np.array_equal(col, b[name], equal_nan=True), name
        else:
            assert list(col) == list(b[name]), name


@pytest.fixture(scope="module")
def builtin():
    return at.mc("paper-mc", runs=RUNS, seed=SEED, jobs=1)


@pytest.fixture(scope="module")
def ours():
    return at.mc("paper-mc", runs=RUNS, seed=SEED, controller=adrc_factory, compare=["adrc"])


def test_a_builtin_controller_campaign_gives_the_builtin_campaigns_rows(builtin, ours):
    assert list(ours.runs["controller"]) == ["python", "adrc"] * RUNS
    _assert_columns_equal(_rows(ours, "python"), _rows(builtin, "adrc"))
    _assert_columns_equal(_rows(ours, "adrc"), _rows(builtin, "adrc"))
    s = ours.summary
    assert list(s["controllers"]) == ["python", "adrc"]
    assert s["controllers"]["python"] == s["controllers"]["adrc"] == builtin.summary["controllers"]["adrc"]
    paired = s["paired"]
    assert paired["only_python_finished"] == paired["only_adrc_finished"] == 0
    rows = _rows(ours, "python")
    for name, rate in paired["python_win_rate"].items():
        if np.isfinite(rows[name]).all():
            assert rate == 0.5, f"{name}: a tie on every run"
    env = ours.envelope
    assert np.array_equal(env["python_median"], builtin.envelope["adrc_median"], equal_nan=True)


def test_the_factory_gets_each_draw_with_its_seed_and_run():
    seen = []

    def factory(draw):
        seen.append((draw.seed, draw.run, draw["sensors.seed"]))
        assert draw == at.Scenario.builtin("paper-mc").draw(SEED, draw.run)
        return surge_only

    at.mc("paper-mc", runs=3, seed=SEED, controller=factory)
    assert [(s, r) for s, r, _ in seen] == [(SEED, 0), (SEED, 1), (SEED, 2)]
    assert len({noise for _, _, noise in seen}) == 3
    assert at.Scenario.builtin("paper").seed is None and at.Scenario.builtin("paper").run is None


def test_the_label_names_the_controller_everywhere(tmp_path):
    c = at.mc("paper-mc", runs=2, seed=1, controller=lambda d: surge_only, label="surge")
    assert list(c.runs["controller"]) == ["surge", "surge"]
    assert list(c.summary["controllers"]) == ["surge"] and "paired" not in c.summary
    assert "surge_median" in c.envelope
    folder = c.save(tmp_path / "mc", plots=False)
    files = sorted(p.name for p in folder.iterdir())
    assert files == sorted(["README.md", "envelope.csv", "manifest.json", "ratio_traces.csv", "runs.csv",
                            "scenario.toml", "summary.json"])
    assert (folder / "summary.json").read_text() == c.summary_json
    assert json.loads((folder / "manifest.json").read_text())["diverged"] == {"surge": c.summary["controllers"]["surge"]["diverged"]}
    for bad, needle in [("adrc", "built-in"), ("my law", "letters"), ("", "letters")]:
        with pytest.raises(ValueError, match=needle):
            at.mc("paper-mc", runs=1, seed=1, controller=lambda d: surge_only, label=bad)


def test_shards_of_a_user_campaign_merge_through_their_folders(tmp_path):
    kw = dict(runs=4, seed=2, controller=lambda d: surge_only, compare=["smc"])
    whole = at.mc("paper-mc", **kw)
    folders = [at.mc("paper-mc", shard=(k, 2), **kw).save(tmp_path / f"s{k}") for k in (1, 2)]
    merged = at.merge_mc(folders)
    assert merged.summary_json == whole.summary_json


def test_plain_functions_are_controllers():
    a = at.run("paper", controller=surge_only)
    b = at.run("paper", controller=SurgeOnly())
    # Labelled by the function's name and the class's name.
    assert (a.controller, b.controller) == ("surge_only", "SurgeOnly")
    assert np.array_equal(a["x"], b["x"])
    assert json.dumps(a.metrics) == json.dumps(b.metrics)
    stepped = [at.Simulation("paper", controller=ctl) for ctl in (surge_only, SurgeOnly())]
    for sim in stepped:
        for _ in range(50):
            sim.step()
    assert np.array_equal(stepped[0].state, stepped[1].state)
    c = at.mc("paper-mc", runs=2, seed=1, controller=lambda d: surge_only)
    d = at.mc("paper-mc", runs=2, seed=1, controller=lambda d: SurgeOnly())
    assert c.summary_json == d.summary_json


def test_bad_factories_and_lineups_say_what_is_wrong():
    with pytest.raises(TypeError, match="factory"):
        at.mc("paper-mc", runs=1, seed=1, controller=SurgeOnly())
    with pytest.raises(ValueError, match="not a built-in controller"):
        at.mc("paper-mc", runs=1, seed=1, controller=adrc_factory, compare=["lqr"])
    with pytest.raises(ValueError, match="twice"):
        at.mc("paper-mc", runs=1, seed=1, compare=["adrc", "adrc"])

    def broken(draw):
        raise RuntimeError("no controller for you")

    with pytest.raises(RuntimeError, match="no controller for you"):
        at.mc("paper-mc", runs=2, seed=1, controller=broken)

    class Fails:
        def step(self, t, measured, reference):
            if t > 1.0:
                raise ZeroDivisionError("step fails")
            return (0.0, 0.0, 0.0)

    with pytest.raises(ZeroDivisionError, match="step fails"):
        at.mc("paper-mc", runs=3, seed=1, controller=lambda d: Fails())


def test_jobs_2_equals_jobs_1_bit_for_bit(ours):
    two = at.mc("paper-mc", runs=RUNS, seed=SEED, jobs=2, controller=adrc_factory, compare=["adrc"])
    assert two.summary_json == ours.summary_json
    _assert_columns_equal(two.runs, ours.runs)
    _assert_columns_equal(two.envelope, ours.envelope)
    assert two.runs_completed == RUNS and two.samples == ours.samples


def test_jobs_2_of_a_shard_is_that_shard():
    one = at.mc("paper-mc", runs=5, seed=1, shard=(2, 2), controller=draws_seen)
    two = at.mc("paper-mc", runs=5, seed=1, shard=(2, 2), jobs=2, controller=draws_seen)
    assert two.shard == (2, 2) and list(two.runs["run"]) == [1, 3]
    assert two.summary_json == one.summary_json


SHORT = at.Scenario.builtin("paper-mc").with_values(
    {"simulation.duration": 2.0, "metrics.steady_after": 1.0, "metrics.observer_after": 1.0}
)


@pytest.mark.parametrize("runs, jobs", [(1, 2), (3, 4)])
def test_more_worker_processes_than_runs_equal_jobs_1(runs, jobs):
    one = at.mc(SHORT, runs=runs, seed=1, controller=draws_seen)
    many = at.mc(SHORT, runs=runs, seed=1, jobs=jobs, controller=draws_seen)
    assert many.summary_json == one.summary_json and many.runs_completed == runs
    _assert_columns_equal(many.runs, one.runs)


@pytest.mark.parametrize("jobs", [None, 2])
def test_a_bad_shard_is_named_as_given(jobs):
    rule = r'must be \(k, m\) or "k/m" with whole numbers 1 ≤ k ≤ m'
    for shard, message in [
        ((0, 2), r"shard = \(0, 2\): " + rule),
        ((3, 2), r"shard = \(3, 2\): " + rule),
        ("x/2", r"shard = 'x/2': " + rule),
        ((2**64, 2), r"shard = \(18446744073709551616, 2\): " + rule),
    ]:
        with pytest.raises(ValueError, match=message):
            at.mc(SHORT, runs=4, seed=1, shard=shard, controller=draws_seen, jobs=jobs)
    with pytest.raises(TypeError, match=r"shard = \('a', 2\): " + rule):
        at.mc(SHORT, runs=4, seed=1, shard=("a", 2), controller=draws_seen, jobs=jobs)
    with pytest.raises(ValueError, match=r"shard = \(2, 2\): shard 2/2 holds no run of a campaign of 1 run"):
        at.mc(SHORT, runs=1, seed=1, shard=(2, 2), controller=draws_seen, jobs=jobs)


def test_worker_process_counts_are_checked():
    for jobs in (0, -1, 100_000):
        with pytest.raises(ValueError, match="worker processes"):
            at.mc("paper-mc", runs=2, seed=1, jobs=jobs, controller=adrc_factory)


def test_a_factory_that_does_not_pickle_is_refused_for_worker_processes():
    with pytest.raises(TypeError, match="cannot be pickled.*module level"):
        at.mc("paper-mc", runs=2, seed=1, jobs=2, controller=lambda d: surge_only)


SCRIPT = textwrap.dedent(
    """
    import os, sys, time
    import auvtrack as at

    MARKERS = os.environ["USERMC_MARKERS"]

    class Slow:
        def __init__(self):
            self.started = False

        def step(self, t, measured, reference):
            if not self.started:
                self.started = True
                open(os.path.join(MARKERS, str(os.getpid())), "w").close()
            time.sleep(0.01)  # outlasts the test: the run never ends on its own
            return (0.0, 0.0, 0.0)

    def factory(draw):
        return Slow()

    if __name__ == "__main__":
        try:
            at.mc("paper-mc", runs=8, seed=1, jobs=2, controller=factory)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(130)
        print("finished", flush=True)
    """
)


def test_ctrl_c_stops_every_worker(tmp_path):
    script = tmp_path / "campaign.py"
    script.write_text(SCRIPT)
    markers = tmp_path / "markers"
    markers.mkdir()
    env = dict(os.environ, USERMC_MARKERS=str(markers))
    proc = subprocess.Popen([sys.executable, str(script)], env=env, stdout=subprocess.PIPE, text=True)
    try:
        # Wait for the event: both workers are inside a controller's step().
        deadline = time.monotonic() + 300
        while len(list(markers.iterdir())) < 2:
            assert proc.poll() is None, "the campaign ended before both workers started"
            assert time.monotonic() < deadline, "the workers never started"
            time.sleep(0.05)
        workers = [int(p.name) for p in markers.iterdir()]
        assert os.getpid() not in workers and proc.pid not in workers
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130 and out.strip() == "interrupted"
    for pid in workers:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
