"""Co-simulate auvtrack's controller FMU with its plant FMU in FMPy.

    auvtrack fmu remus100-helix --part controller --out controller.fmu
    auvtrack fmu remus100-helix --part plant --out plant.fmu
    python examples/fmu/cosimulate.py controller.fmu plant.fmu

The master loop steps both FMUs at the controller period h (the
DefaultExperiment's stepSize): at each communication point it reads the
plant's true state, hands its ten states x … r to the controller as the
measurement, reads the controller's command (tau_u, tau_q, tau_r for
WL-II; delta_r_cmd, delta_s_cmd, n_cmd for REMUS 100) and hands it to the
plant, then steps both. It prints the position every 20 s; the states
are those of the CLI's `auvtrack run` of the same scenario, sample for
sample. An optional third argument stops it after that many seconds.
"""

from __future__ import annotations

import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

STATES = ["x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r"]


def open_fmu(path: str, name: str):
    md = read_model_description(path)
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(path),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    return md, fmu, vr, outputs


def main(controller_path: str, plant_path: str, seconds: float | None = None) -> None:
    md, controller, cvr, command = open_fmu(controller_path, "controller")
    _, plant, pvr, _ = open_fmu(plant_path, "plant")
    h = float(md.defaultExperiment.stepSize)
    stop = seconds if seconds is not None else float(md.defaultExperiment.stopTime)
    steps = round(stop / h)
    for k in range(steps + 1):
        measured = plant.getReal([pvr[n] for n in STATES])
        if k % round(20.0 / h) == 0 or k == steps:
            x, y, z = measured[:3]
            print(f"t = {k * h:6.1f} s: x = {x:8.3f} m, y = {y:8.3f} m, z = {z:7.3f} m")
        if k == steps:
            break
        controller.setReal([cvr[n] for n in STATES], measured)
        u = controller.getReal([cvr[n] for n in command])
        plant.setReal([pvr[n] for n in command], u)
        controller.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        plant.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
    for fmu in (controller, plant):
        fmu.terminate()
        fmu.freeInstance()


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]) if len(sys.argv) == 4 else None)
