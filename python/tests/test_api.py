"""The API's names, scenario handling and errors."""

from __future__ import annotations

import hashlib
import json
import math
import pathlib
import pickle
import re
import subprocess

import numpy as np
import pytest

import auvtrack as at
from conftest import read_csv


def test_version_and_builtins(root):
    cargo = (root / "Cargo.toml").read_text()
    assert f'version = "{at.__version__}"' in cargo
    names = at.builtin_scenarios()
    assert names[:3] == ["paper", "paper-mc", "line"]
    assert set(names) == {p.stem for p in (root / "scenarios").glob("*.toml")} & set(names)
    for n in names:
        assert at.Scenario.builtin(n).name == n


def test_scenario_constructors(tmp_path):
    sc = at.Scenario.builtin("paper")
    assert sc.name == "paper" and sc["controller.gains.k1"] == sc.to_dict()["controller"]["gains"]["k1"]
    assert sc["simulation.substeps"] == 1 and isinstance(sc["simulation.substeps"], int)
    assert sc["disturbance.u.terms[0].amplitude"] == sc.to_dict()["disturbance"]["u"]["terms"][0]["amplitude"]
    assert at.Scenario.from_toml(sc.to_toml()) == sc
    p = tmp_path / "s.toml"
    p.write_text(sc.to_toml())
    assert at.Scenario.from_file(p) == sc and at.Scenario.from_file(str(p)) == sc
    assert at.Scenario.from_toml("").name == "scenario"
    assert at.Scenario.from_toml('name = "mine"').name == "mine"
    with pytest.raises(KeyError, match="no such key"):
        sc["controller.gains.k99"]
    with pytest.raises(KeyError):
        sc["a..b"]


def test_with_values_is_validated_like_a_file():
    sc = at.Scenario.builtin("paper")
    sc2 = sc.with_values({"controller.gains.k1": 0.5, "initial.x": 0.2})
    assert sc2["controller.gains.k1"] == 0.5 and sc2["initial.x"] == 0.2
    assert sc["controller.gains.k1"] != 0.5, "the original is unchanged"
    assert sc.with_values({"simulation.substeps": 2})["simulation.substeps"] == 2
    with pytest.raises(at.ScenarioError, match=r"`controller\.gains\.k1` = -1: .*positive"):
        sc.with_values({"controller.gains.k1": -1.0})
    with pytest.raises(at.ScenarioError, match="controller.gains.k9.*is not a scenario key.*unknown field `k9`"):
        sc.with_values({"controller.gains.k9": 1.0})
    with pytest.raises(at.ScenarioError, match="simulation.substeps.*whole number"):
        sc.with_values({"simulation.substeps": 1.5})
    with pytest.raises(at.ScenarioError, match="out of range"):
        sc.with_values({"disturbance.u.terms[9].amplitude": 1.0})
    with pytest.raises(at.ScenarioError, match="name.*`x` is not a number"):
        sc.with_values({"name": "x"})
    with pytest.raises(TypeError, match="numbers"):
        sc.with_values({"initial.x": [1.0]})
    with pytest.raises(TypeError):
        sc.with_values([("initial.x", 0.1)])
    assert isinstance(at.ScenarioError("x"), ValueError)


def test_with_values_takes_angles_with_their_unit():
    sc = at.Scenario.builtin("paper")
    assert sc.with_values({"initial.psi": "30 deg"})["initial.psi"] == math.radians(30)
    assert sc.with_values({"initial.psi": "-5°", "initial.theta": "0.1 rad"})["initial.theta"] == 0.1
    assert sc.with_values({"initial.psi": 0.25})["initial.psi"] == 0.25, "a plain number is radians"
    assert "deg" not in sc.with_values({"initial.psi": "30 deg"}).to_toml()
    with pytest.raises(at.ScenarioError, match=r'initial\.psi.*"30 deg", "30°" or "0\.5 rad"'):
        sc.with_values({"initial.psi": "30 degrees"})
    with pytest.raises(at.ScenarioError, match=r"initial\.x.*angle keys"):
        sc.with_values({"initial.x": "3 deg"})


BAD = {
    "unknown_key": "[controller.gains]\nk1 = 0.3\nk9 = 1.0\n",
    "wrong_type": '[simulation]\nduration = "long"\n',
    "broken_rule": "[controller.gains]\nk1 = -0.3\n",
    "syntax": "[simulation\nduration = 3\n",
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_files_raise_the_cli_message(case, cli, tmp_path):
    path = tmp_path / f"{case}.toml"
    path.write_text(BAD[case])
    p = subprocess.run([cli, "validate", str(path)], capture_output=True, text=True)
    assert p.returncode == 2
    with pytest.raises(at.ScenarioError) as e:
        at.Scenario.from_file(path)
    assert p.stderr.strip() == f"error: {e.value}".strip()
    # The same message through run() and mc(), which take a path too.
    with pytest.raises(at.ScenarioError) as e2:
        at.run(str(path))
    assert str(e2.value) == str(e.value)
    with pytest.raises(at.ScenarioError):
        at.mc(path, runs=1, seed=1)


def test_unknown_names_and_missing_tables():
    with pytest.raises(at.ScenarioError, match="no built-in scenario `nope`"):
        at.Scenario.builtin("nope")
    with pytest.raises(at.ScenarioError, match="no scenario file or built-in scenario named `nope`"):
        at.run("nope")
    with pytest.raises(at.ScenarioError, match="cannot read"):
        at.Scenario.from_file("/nonexistent/s.toml")
    with pytest.raises(at.ScenarioError, match=r"no \[montecarlo\] table"):
        at.mc("paper", runs=2, seed=1)


def test_wrong_argument_types_raise_type_error():
    for call in [
        lambda: at.run(42),
        lambda: at.run(None),
        lambda: at.run("paper", controller=3),
        lambda: at.run("paper", decimation="10"),
        lambda: at.run("paper", decimation=2.5),
        lambda: at.run("paper", decimation=True),
        lambda: at.mc("paper-mc", runs="10", seed=1),
        lambda: at.mc("paper-mc", runs=2, seed=1.5),
        lambda: at.mc("paper-mc", runs=2, seed=1, jobs="2"),
        lambda: at.mc("paper-mc", runs=2, seed=1, shard=[1]),
        lambda: at.Scenario.from_toml(3),
        lambda: at.Scenario.builtin(None),
        lambda: at.merge_mc(3),
        lambda: at.merge_mc([3]),
    ]:
        with pytest.raises(TypeError):
            call()


def test_an_angle_beyond_a_turn_given_with_a_unit_is_named_as_written():
    sc = at.Scenario.builtin("paper")
    with pytest.raises(at.ScenarioError, match=r'`current\.direction\.mean` = "720 deg": an angle must lie in \[−360°, 360°\]') as caught:
        sc.with_values({"current.direction.mean": "720 deg"})
    assert "12.566" not in str(caught.value)
    with pytest.raises(at.ScenarioError, match=r"an angle in radians must lie in"):
        sc.with_values({"current.direction.mean": 12.6})


def test_bad_argument_values_raise_value_error():
    for call in [
        lambda: at.run("paper", controller="pid"),
        lambda: at.run("paper", decimation=0),
        lambda: at.mc("paper-mc", runs=0, seed=1),
        lambda: at.mc("paper-mc", runs=2, seed=-1),
        lambda: at.mc("paper-mc", runs=2, seed=1, jobs=0),
        lambda: at.mc("paper-mc", runs=2, seed=1, shard=(3, 2)),
        lambda: at.mc("paper-mc", runs=2, seed=1, shard="x"),
        lambda: at.merge_mc([]),
    ]:
        with pytest.raises(ValueError):
            call()


def test_run_result_contents():
    r = at.run("line", controller="smc", decimation=50)
    assert r.controller == "smc" and r.end == "finished"
    assert r.end_time == pytest.approx(r.scenario["simulation.duration"])
    assert r.t[0] == 0.0 and r.t[-1] == r.end_time
    assert np.all(np.diff(r.t) > 0)
    d = r.to_dict()
    assert list(d) == r.columns and all(v.dtype == np.float64 for v in d.values())
    assert "x" in r and "nope" not in r
    with pytest.raises(KeyError):
        r["nope"]
    a = r["x"]
    a[0] = 99.0
    assert r["x"][0] != 99.0, "each call returns a fresh array"
    assert isinstance(r.metrics["barrier_violated"], bool)
    assert math.isfinite(r.metrics["rmse_norm"])


def test_an_early_end_is_a_result(tmp_path):
    sc = at.Scenario.builtin("paper").with_values({"controller.gains.k1": 1e6})
    r = at.run(sc, controller="adrc")
    assert r.end in {"non_finite", "pitch_limit", "barrier_lost"}
    assert r.end_time < 150.0 and r.detail


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    r = at.run("paper", controller="adrc", decimation=100)
    df = r.to_pandas()
    assert list(df.columns) == r.columns and len(df) == len(r)
    assert (df["x"].to_numpy() == r["x"]).all()
    c = at.mc("paper-mc", runs=2, seed=1)
    runs = c.to_pandas()
    assert list(runs.columns) == list(c.runs) and len(runs) == 4
    assert isinstance(pd.DataFrame, type)


def test_to_pandas_without_pandas_names_it(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas":
            raise ImportError("No module named 'pandas'")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    monkeypatch.delitem(__import__("sys").modules, "pandas", raising=False)
    r = at.run("paper", controller="adrc", decimation=1000)
    with pytest.raises(ImportError, match="pandas"):
        r.to_pandas()


def test_pickling_round_trips():
    sc = at.Scenario.builtin("paper-mc").with_values({"initial.x": 0.1})
    assert pickle.loads(pickle.dumps(sc)) == sc
    r = at.run(sc, controller="adrc", decimation=100)
    r2 = pickle.loads(pickle.dumps(r))
    assert r2.columns == r.columns and r2.metrics == r.metrics or all(
        (a == b) or (a != a and b != b) for a, b in zip(r.metrics.values(), r2.metrics.values())
    )
    assert all(np.array_equal(r[c], r2[c], equal_nan=True) for c in r.columns)
    assert (r2.end, r2.end_time, r2.scenario) == (r.end, r.end_time, r.scenario)
    c = at.mc("paper-mc", runs=3, seed=2)
    c2 = pickle.loads(pickle.dumps(c))
    assert c2.summary_json == c.summary_json and c2.shard == c.shard
    assert all(np.array_equal(c.runs[k], c2.runs[k]) or c.runs[k].dtype.kind == "f" and np.array_equal(c.runs[k], c2.runs[k], equal_nan=True) for k in c.runs)


def test_a_drawn_scenario_keeps_its_seed_and_run_when_pickled_or_copied():
    import copy

    d = at.Scenario.builtin("paper-mc").draw(3, 4)
    plain = at.Scenario.builtin("paper")
    for again in (pickle.loads(pickle.dumps(d)), copy.copy(d), copy.deepcopy(d)):
        assert (again, again.seed, again.run) == (d, 3, 4)
    assert (pickle.loads(pickle.dumps(plain)).seed, copy.copy(plain).run) == (None, None)
    r = at.run(d, controller="adrc", decimation=1000)
    assert (pickle.loads(pickle.dumps(r)).scenario.seed, r.scenario.run) == (3, 4)
    # A pickle of the older (source, TOML) state still loads, undrawn.
    old = at.Scenario._from_state(d._state()[:2])
    assert (old, old.seed, old.run) == (d, None, None)


def _shard(k: int, m: int):
    import auvtrack

    return auvtrack.mc("paper-mc", runs=4, seed=5, shard=(k, m))


def test_shards_travel_between_processes():
    import concurrent.futures as cf
    import multiprocessing as mp

    with cf.ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context("spawn")) as pool:
        shards = list(pool.map(_shard, [1, 2], [2, 2]))
    assert at.merge_mc(shards).summary_json == at.mc("paper-mc", runs=4, seed=5).summary_json


def test_help_teaches():
    for obj in [at.run, at.mc, at.merge_mc, at.Scenario, at.Scenario.with_values, at.RunResult.save, at.McResult]:
        assert obj.__doc__ and len(obj.__doc__) > 40, obj
    assert "decimation" in at.run.__doc__ and "KeyboardInterrupt" in at.run.__doc__


def test_an_unknown_key_in_with_values_gets_did_you_mean():
    with pytest.raises(at.ScenarioError, match="did you mean `k1`"):
        at.Scenario.builtin("paper").with_values({"controller.gains.kk1": 1.0})


# --- Saved folders are the command line's -----------------------------------

#: The manifest's timing fields: the only ones two writes of the same
#: results may differ in (with the hash of report.html, which shows the folder).
RUN_TIMINGS = ("wall_seconds", "steps_per_second")
CAMPAIGN_TIMINGS = ("wall_seconds", "runs_per_second", "steps_per_second")
#: The row of report.html that shows the folder's path.
FOLDER_ROW = re.compile(r"<tr><th>folder</th><td>[^<]*</td></tr>")


def _files(dir: pathlib.Path) -> list:
    return sorted(str(p.relative_to(dir)) for p in dir.rglob("*") if p.is_file())


def _masked_manifest(dir: pathlib.Path) -> dict:
    """manifest.json without its timings; the hash it records of
    report.html checked against the file and taken out."""
    m = json.loads((dir / "manifest.json").read_text())
    for entry in m.get("runs", {}).values():
        for key in RUN_TIMINGS:
            del entry[key]
    if "campaign" in m:
        for key in CAMPAIGN_TIMINGS:
            del m[key]
    del m["figures_seconds"]
    if "report.html" in m["sha256"]:
        digest = hashlib.sha256((dir / "report.html").read_bytes()).hexdigest()
        assert m["sha256"].pop("report.html") == digest
    return m


def _masked_report(dir: pathlib.Path) -> str:
    text = (dir / "report.html").read_text()
    assert len(FOLDER_ROW.findall(text)) == 1, "the report shows its folder once"
    return FOLDER_ROW.sub("<tr><th>folder</th><td>FOLDER</td></tr>", text)


def assert_same_folder(ours: pathlib.Path, theirs: pathlib.Path) -> None:
    """The same files with the same bytes, but for the manifest's timings
    and the folder's path shown in report.html."""
    files = _files(ours)
    assert files == _files(theirs)
    for name in files:
        if name == "manifest.json":
            assert _masked_manifest(ours) == _masked_manifest(theirs)
        elif name == "report.html":
            assert _masked_report(ours) == _masked_report(theirs)
        else:
            assert (ours / name).read_bytes() == (theirs / name).read_bytes(), name


def _short_paper(tmp_path: pathlib.Path) -> pathlib.Path:
    """The paper scenario cut to 30 s, as a file (its metric windows inside)."""
    path = tmp_path / "short.toml"
    path.write_text('name = "paper-short"\n\n[simulation]\nduration = 30.0\n')
    return path


@pytest.mark.parametrize(
    "flags,options",
    [([], {}), (["--no-report"], {"report": False}), (["--no-plots"], {"plots": False})],
)
def test_a_saved_study_is_the_folder_of_auvtrack_run(run_cli, tmp_path, flags, options):
    scenario = str(_short_paper(tmp_path))
    run_cli("run", scenario, "--controller", "adrc", "--quiet", "--out", "cli", *flags)
    ours = at.run(scenario, controller="adrc").save(tmp_path / "py", **options)
    files = _files(ours)
    assert ("figures/trajectory_3d.png" in files) == ("plots" not in options)
    assert ("report.html" in files) == (not options)
    assert "README.md" in files and "adrc.csv" in files
    assert_same_folder(ours, tmp_path / "cli")


def test_a_pickled_result_saves_the_same_folder(tmp_path):
    r = at.run(str(_short_paper(tmp_path)), controller="smc")
    a = r.save(tmp_path / "a", plots=False)
    b = pickle.loads(pickle.dumps(r)).save(tmp_path / "b", plots=False)
    assert _files(a) == _files(b)
    for name in _files(a):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


class _Named:
    """The built-in ADRC behind a controller object of one's own, named."""

    def __init__(self, scenario, name):
        self.inner = at.BuiltinController("adrc", scenario)
        self.name = name

    def step(self, t, measured, reference):
        return self.inner.step(t, measured, reference)

    def observe(self, applied):
        self.inner.observe(applied)


def test_a_user_controllers_folder_opens_in_the_report_beside_a_builtin_run(run_cli, tmp_path):
    path = _short_paper(tmp_path)
    sc = at.Scenario.from_file(path)
    r = at.run(path, controller=_Named(sc, "mine"))
    assert r.controller == "mine"
    out = r.save(tmp_path / "mine")
    files = _files(out)
    assert "mine.csv" in files and "report.html" in files and "figures/trajectory_3d.png" in files
    assert "`mine.csv`" in (out / "README.md").read_text()
    assert list(json.loads((out / "metrics.json").read_text())) == ["mine"]
    run_cli("run", str(path), "--controller", "adrc", "--quiet", "--out", "builtin")
    p = run_cli("report", str(out), "builtin", "--out", "compare.html")
    assert p.returncode == 0, p.stderr
    page = (tmp_path / "compare.html").read_text()
    assert "mine" in page and "ADRC" in page
    # The wrapped ADRC is the built-in one: the same recorded numbers (in
    # the columns the loop records for both; the built-in's own channels
    # are its telemetry).
    header, rows = read_csv(tmp_path / "builtin" / "adrc.csv")
    ours_header, ours_rows = read_csv(out / "mine.csv")
    assert set(ours_header) <= set(header) and {"x", "tau_q", "xe"} <= set(ours_header)
    assert len(ours_rows) == len(rows)
    for j, name in enumerate(ours_header):
        i = header.index(name)
        assert [r[j] for r in ours_rows] == [r[i] for r in rows], name


def test_a_user_controllers_name_is_checked(tmp_path):
    sc = at.Scenario.from_file(_short_paper(tmp_path))
    with pytest.raises(ValueError, match="built-in controller's name"):
        at.run(sc, controller=_Named(sc, "adrc"))
    with pytest.raises(ValueError, match="controller.name"):
        at.run(sc, controller=_Named(sc, "my controller"))
    with pytest.raises(TypeError, match="controller.name: expected a str"):
        at.run(sc, controller=_Named(sc, 3))


def test_a_saved_campaign_is_the_folder_of_auvtrack_mc(run_cli, tmp_path):
    run_cli("mc", "paper-mc", "--runs", "4", "--seed", "7", "--quiet", "--out", "cli")
    ours = at.mc("paper-mc", runs=4, seed=7).save(tmp_path / "py")
    files = _files(ours)
    assert {"figures/mc_metrics.png", "figures/mc_envelope.svg", "report.html", "README.md"} <= set(files)
    assert_same_folder(ours, tmp_path / "cli")


def test_an_unnamed_controller_is_labelled_by_its_class_or_function_name(tmp_path):
    sc = at.Scenario.from_file(_short_paper(tmp_path))

    class Pid_Depth2:
        def step(self, t, measured, reference):
            return (0.0, 0.0, 0.0)

    def my_law(t, measured, reference):
        return (0.0, 0.0, 0.0)

    assert at.run(sc, controller=Pid_Depth2()).controller == "Pid_Depth2"
    assert at.run(sc, controller=my_law).controller == "my_law"
    assert at.run(sc, controller=lambda t, m, r: (0.0, 0.0, 0.0)).controller == "lambda"
    # A class with a built-in's name falls back to "python".
    adrc = type("adrc", (Pid_Depth2,), {})
    assert at.run(sc, controller=adrc()).controller == "python"
    sim = at.Simulation(sc, my_law)
    sim.step()
    assert sim.result().controller == "my_law"
