"""FMI 2.0 co-simulation FMUs written by `auvtrack fmu`, imported with
FMPy: valid, with units, equal to the CLI's runs (closed loop; controller
and plant co-simulated), parameters that act as scenario keys, and every
refused call refused without a crash (docs/fmu.md)."""

from __future__ import annotations

import math
import pathlib

import pytest

fmpy = pytest.importorskip("fmpy")

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import (  # noqa: E402
    FMU2Slave,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.validation import validate_fmu  # noqa: E402

from conftest import read_csv  # noqa: E402

PARTS = ("closed-loop", "controller", "plant")
SCENARIOS = ("paper", "remus100-helix")


@pytest.fixture(scope="module")
def fmus(cli, tmp_path_factory):
    """Build (and cache) the FMU of (scenario, part, controller, extra keys)."""
    import subprocess

    folder = tmp_path_factory.mktemp("fmus")
    made = {}

    def build(scenario: str, part: str, controller: str = "adrc") -> pathlib.Path:
        key = (scenario, part, controller)
        if key not in made:
            name = pathlib.Path(scenario).stem
            out = folder / f"{name}-{part}-{controller}.fmu"
            # A plant FMU has no controller: the CLI refuses --controller for it.
            law = [] if part == "plant" else ["--controller", controller]
            p = subprocess.run(
                [cli, "fmu", scenario, "--part", part, *law, "--out", str(out), "--quiet"],
                capture_output=True,
                text=True,
            )
            assert p.returncode == 0, p.stderr
            made[key] = out
        return made[key]

    return build


@pytest.fixture(scope="module")
def runs(cli, tmp_path_factory):
    """The CLI's per-step CSV of a scenario's controller run, as
    {column: [values]} (cached)."""
    import subprocess

    folder = tmp_path_factory.mktemp("runs")
    done = {}

    def csv(scenario: str, controller: str = "adrc") -> dict:
        key = (scenario, controller)
        if key not in done:
            out = folder / f"{pathlib.Path(scenario).stem}-{controller}"
            p = subprocess.run(
                [cli, "run", scenario, "--controller", controller, "--no-plots", "--quiet", "--out", str(out)],
                capture_output=True,
                text=True,
            )
            assert p.returncode in (0, 1), p.stderr
            header, rows = read_csv(out / f"{controller}.csv")
            done[key] = {name: [float(r[i]) for r in rows] for i, name in enumerate(header)}
        return done[key]

    return csv


class Slave:
    """One FMU instance driven by FMPy's FMU2Slave, its log kept."""

    def __init__(self, path: pathlib.Path, name: str = "instance", unzipped: str | None = None):
        self.md = read_model_description(str(path))
        self.dir = unzipped or extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.h = float(self.md.defaultExperiment.stepSize)
        self.log: list[str] = []

        def logger(_env, _name, status, _category, message):
            self.log.append(message.decode("utf-8"))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        from fmpy.logging import addLoggerProxy
        from ctypes import byref

        addLoggerProxy(byref(self.callbacks))
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=True)
        self.k = 0

    def init(self, **parameters: float) -> None:
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for key, value in parameters.items():
            self.set(key.replace("__", "."), value)
        self.fmu.exitInitializationMode()

    def set(self, name: str, value: float) -> None:
        self.fmu.setReal([self.vr[name]], [value])

    def get(self, names) -> list[float]:
        return self.fmu.getReal([self.vr[n] for n in names])

    def end_code(self) -> int:
        return self.fmu.getInteger([self.vr["end_code"]])[0]

    def step(self, periods: int = 1) -> None:
        self.fmu.doStep(currentCommunicationPoint=self.k * self.h, communicationStepSize=periods * self.h)
        self.k += periods

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


STATES = ["x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r"]


def recorded_samples(run: dict, h: float) -> dict[int, int]:
    """{sample k: CSV row} of a run's recorded rows."""
    return {round(t / h): i for i, t in enumerate(run["t"])}


def assert_states(run: dict, row: int, got: list[float], tolerance: float, what: str) -> None:
    for name, value in zip(STATES, got):
        want = run[name][row]
        assert abs(value - want) <= tolerance * max(1.0, abs(want)), (
            f"{what}: {name} at t = {run['t'][row]}: FMU {value!r}, CLI {want!r}"
        )


@pytest.mark.parametrize("scenario", SCENARIOS)
@pytest.mark.parametrize("part", PARTS)
def test_fmpy_validates_every_part(fmus, scenario, part):
    assert validate_fmu(str(fmus(scenario, part))) == []


def test_units_and_experiment_in_the_model_description(fmus):
    md = read_model_description(str(fmus("paper", "closed-loop")))
    units = {v.name: v.unit for v in md.modelVariables}
    assert md.variableNamingConvention == "structured"
    assert units["x"] == "m" and units["u"] == "m/s" and units["theta"] == "rad"
    assert units["tau_q"] == "N·m" and units["kb"] == "m"
    assert units["controller.gains.k1"] == "1/s"
    assert float(md.defaultExperiment.stepSize) == 0.01
    assert float(md.defaultExperiment.stopTime) == 150.0
    assert not md.coSimulation.canGetAndSetFMUstate
    descriptions = {v.name: v.description for v in md.modelVariables}
    assert "north position" in descriptions["x"]
    remus = read_model_description(str(fmus("remus100-helix", "controller")))
    outputs = [v.name for v in remus.modelVariables if v.causality == "output"]
    assert outputs == ["delta_r_cmd", "delta_s_cmd", "n_cmd"]
    assert {v.name: v.unit for v in remus.modelVariables}["n_cmd"] == "rpm"


def test_simulate_fmu_runs_the_closed_loop_to_the_end(fmus, runs):
    result = fmpy.simulate_fmu(str(fmus("paper", "closed-loop")), output=["x", "y", "z", "end_code"])
    assert result["time"][-1] == pytest.approx(150.0)
    assert result["end_code"][-1] == 0
    run = runs("paper")
    assert result["x"][-1] == pytest.approx(run["x"][-1], abs=1e-12)


def test_a_master_loop_at_h_reproduces_the_cli_run(fmus, runs):
    run = runs("paper")
    s = Slave(fmus("paper", "closed-loop"))
    s.init()
    rows = recorded_samples(run, s.h)
    last = max(rows)
    while True:
        if s.k in rows:
            # The same floats as the CLI (stricter than 1e-12): the FMU
            # steps the very loop that `run` runs.
            assert_states(run, rows[s.k], s.get(STATES), 0.0, "closed loop")
        if s.k == last:
            break
        s.step()
    assert s.end_code() == 0
    # Past the duration the simulation goes on.
    before = s.get(["x"])[0]
    s.step(100)
    assert s.end_code() == 0 and s.get(["x"])[0] != before
    s.close()


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_controller_and_plant_co_simulated_reproduce_the_run(fmus, runs, scenario):
    run = runs(scenario)
    controller = Slave(fmus(scenario, "controller"), "controller")
    plant = Slave(fmus(scenario, "plant"), "plant")
    controller.init()
    plant.init()
    command = [v.name for v in controller.md.modelVariables if v.causality == "output"]
    rows = recorded_samples(run, controller.h)
    last = max(rows)
    while True:
        measured = plant.get(STATES)
        if plant.k in rows:
            # The same floats too (stricter than 1e-9): the controller part
            # computes the loop's controller stage in the loop's order.
            assert_states(run, rows[plant.k], measured, 0.0, f"{scenario} co-simulation")
        if plant.k == last:
            break
        for name, value in zip(STATES, measured):
            controller.set(name, value)
        u = controller.get(command)
        for name, value in zip(command, u):
            plant.set(name, value)
        controller.step()
        plant.step()
    controller.close()
    plant.close()


def test_a_gain_parameter_acts_as_the_scenario_key(fmus, runs, tmp_path):
    changed = tmp_path / "k1.toml"
    changed.write_text("[controller.gains]\nk1 = 0.4\n")
    run = runs(str(changed))
    default = runs("paper")
    s = Slave(fmus("paper", "closed-loop"))
    s.init(controller__gains__k1=0.4)
    rows = recorded_samples(run, s.h)
    for _ in range(3000):
        s.step()
    row = rows[3000]
    assert_states(run, row, s.get(STATES), 1e-12, "k1 = 0.4")
    assert max(abs(run[n][row] - default[n][row]) for n in STATES) > 1e-6, "the gain changes the run"
    s.close()


def test_an_invalid_parameter_is_refused_with_the_cli_message(fmus, cli, tmp_path):
    import subprocess

    bad = tmp_path / "bad.toml"
    bad.write_text("[controller.barrier]\nkb_inf = -1.0\n")
    p = subprocess.run([cli, "validate", str(bad)], capture_output=True, text=True)
    assert p.returncode == 2
    problems = [line.strip()[2:] for line in p.stderr.splitlines() if line.strip().startswith("- ")]
    assert problems and any("kb_inf" in line for line in problems), p.stderr
    s = Slave(fmus("paper", "closed-loop"))
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set("controller.barrier.kb_inf", -1.0)
    with pytest.raises(FMICallException):
        s.fmu.exitInitializationMode()
    text = "\n".join(s.log)
    for line in problems:
        assert line in text, (line, text)
    # Reset: the instance is whole again, with the scenario's values.
    s.fmu.reset()
    s.init()
    s.step()
    s.close()


def test_two_instances_stepped_alternately_are_two_single_runs(fmus):
    path = fmus("paper", "closed-loop")
    single = []
    for k1 in (None, 0.4):
        s = Slave(path)
        s.init(**({} if k1 is None else {"controller__gains__k1": k1}))
        s.step(500)
        single.append(s.get(STATES))
        s.close()
    a, b = Slave(path, "a"), Slave(path, "b", unzipped=None)
    a.init()
    b.init(controller__gains__k1=0.4)
    for _ in range(500):
        a.step()
        b.step()
    assert a.get(STATES) == single[0]
    assert b.get(STATES) == single[1]
    a.close()
    b.close()


def test_wrong_steps_inputs_and_calls_are_refused_without_a_crash(fmus):
    s = Slave(fmus("paper", "controller"))
    # Wrong state: stepping and reading outputs before initialisation.
    with pytest.raises(FMICallException):
        s.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=s.h)
    with pytest.raises(FMICallException):
        s.get(["tau_u"])
    assert any("fmi2DoStep is not allowed in state Instantiated" in m for m in s.log), s.log
    s.init()
    # A NaN input, named.
    with pytest.raises(FMICallException):
        s.set("x", math.nan)
    assert any("`x` = NaN refused" in m for m in s.log), s.log
    # A step that is not a whole multiple of h, and a point off k h.
    with pytest.raises(FMICallException):
        s.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.5 * s.h)
    assert "0.015 s" in s.log[-1] and "h = 0.01 s" in s.log[-1], s.log
    with pytest.raises(FMICallException):
        s.fmu.doStep(currentCommunicationPoint=0.5, communicationStepSize=s.h)
    assert "0.5" in s.log[-1] and "0" in s.log[-1], s.log
    # Parameters are fixed once initialised.
    with pytest.raises(FMICallException):
        s.set("controller.gains.k1", 1.0)
    # Still whole: a good step, within 1e-9 relative of 3 h.
    s.step(1)
    s.fmu.doStep(currentCommunicationPoint=s.h, communicationStepSize=3 * s.h * (1 + 1e-12))
    assert all(math.isfinite(x) for x in s.get(["tau_u", "tau_q", "tau_r"]))
    s.close()


def test_an_early_end_holds_the_last_state_with_status_ok(fmus, tmp_path):
    steep = tmp_path / "steep.toml"
    steep.write_text('name = "steep"\n[simulation]\nduration = 30.0\npitch_limit_deg = 5.0\n')
    s = Slave(fmus(str(steep), "closed-loop"))
    s.init()
    while s.end_code() == 0 and s.k < 3000:
        s.step(10)
    assert s.end_code() == 2, "pitch limit"
    held = s.get(STATES)
    assert abs(held[3]) >= math.radians(5.0)
    s.step(10)
    assert s.get(STATES) == held and s.end_code() == 2
    assert any("pitch_limit" in m for m in s.log), s.log
    s.close()


def test_split_parts_refuse_a_sensor_model(cli):
    import subprocess

    p = subprocess.run(
        [cli, "fmu", "sensor-noise", "--part", "controller", "--out", "/dev/null"],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 2 and "[sensors]" in p.stderr, p.stderr


def test_the_example_co_simulates_the_controller_and_the_plant(fmus, root, tmp_path):
    import subprocess
    import sys

    p = subprocess.run(
        [
            sys.executable,
            str(root / "examples" / "fmu" / "cosimulate.py"),
            str(fmus("remus100-helix", "controller")),
            str(fmus("remus100-helix", "plant")),
            "20",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines()[0].startswith("t =    0.0 s: x =   -1.000 m")
    assert p.stdout.splitlines()[-1].startswith("t =   20.0 s")
