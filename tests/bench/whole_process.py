"""Whole-process comparison with Exudyn (benchmark (a) of the solve-layer issue): the hanging rope
with car, lateral guide spring and top sway of ``tests/bench/exudyn_rope.py`` (l = 120 m,
rho = 1.2 kg/m, car 1500 kg, guide 2e4 N/m, sway 0.01 m at 0.3 Hz ramped over 4 s, 20 s), each
side in the configuration that reaches 1e-4 of its own converged car displacement there
(benchmark (x) of ``tests/bench/run.py``: sdsm generalized-alpha with 4 trials and h = 1/600 s;
Exudyn generalized-alpha with 5 ANCF cable elements and h = 1/600 s), run as a user runs it:

    python tests/bench/whole_process.py setup DIR     # writes DIR/hanging_sway.yaml
    sdsm run DIR/hanging_sway.yaml -o DIR/out.h5 --force          # sdsm: the whole process
    python tests/bench/whole_process.py exudyn DIR    # Exudyn: imports, build, static, transient,
                                                      # car displacement saved (DIR/exudyn.npy)

Time the two commands side by side as whole processes (e.g. ``/usr/bin/time -v``, or a harness
that runs them in turn). The Exudyn script imports only exudyn and numpy, and writes its result
with numpy, so neither side pays for the other's imports.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

L, RHO, MASS, SPRING, G = 120.0, 1.2, 1500.0, 2.0e4, 9.81
EA, EI = 1.0e9, 1.0
AMP, FREQ, RAMP, END, H = 0.01, 0.3, 4.0, 20.0, 1.0 / 600.0
N_EL, TRIALS, SHIFT = 5, 4, 10.0

CASE = f"""# the hanging rope of tests/bench/exudyn_rope.py, as benchmark (a) runs it
name: hanging_sway
laws:
  sway: {{type: harmonic, amplitude: {AMP}, frequency: {FREQ}, ramp_time: {RAMP}}}
components:
  - {{id: top, type: support}}
  - {{id: rope, type: string, length: {L}, linear_density: {RHO}, tension: {{type: gravity, end_mass: car}}, trials: {TRIALS}}}
  - {{id: car, type: point_mass, mass: {MASS}}}
  - {{id: shoe, type: spring, stiffness: {SPRING}, direction: lateral, ends: [car, ground]}}
interfaces:
  - {{type: join, points: [top, rope.start], directions: [lateral]}}
  - {{type: join, points: [rope.end, car]}}
excitations:
  - {{type: motion, support: top, direction: lateral, displacement: sway}}
solver: {{end_time: {END}, output_step: 0.05, method: generalized_alpha, max_step: {H!r}, spectral_radius: 0.8}}
output: {{store: coordinates}}
"""


def setup(directory: Path) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "hanging_sway.yaml").write_text(CASE, encoding="utf-8")


def exudyn(directory: Path) -> None:
    import exudyn as exu
    import numpy as np
    from exudyn.itemInterface import (
        CoordinateConstraint, CoordinateSpringDamper, Force, Gravity, MarkerBodyMass,
        MarkerNodeCoordinate, MarkerNodePosition, MassPoint2D, NodePoint2D, NodePoint2DSlope1,
        NodePointGround, ObjectANCFCable2D, SensorNode,
    )
    from exudyn.utilities import CreateSymbolicUserFunction

    esym = exu.symbolic
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddMarker(MarkerNodeCoordinate(
        nodeNumber=mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0])), coordinate=0))
    le = L / N_EL
    nodes = [mbs.AddNode(NodePoint2DSlope1(referenceCoordinates=[0.0, -i * le, 0.0, -1.0]))
             for i in range(N_EL + 1)]
    for i in range(N_EL):
        obj = mbs.AddObject(ObjectANCFCable2D(
            physicsLength=le, physicsMassPerLength=RHO, physicsBendingStiffness=EI,
            physicsAxialStiffness=EA, nodeNumbers=[nodes[i], nodes[i + 1]],
            useReducedOrderIntegration=0))
        mbs.AddLoad(Gravity(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=obj)),
                            loadVector=[0.0, -G, 0.0]))
    top = [mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=c)) for c in (0, 1)]

    def offset(mbs_, t, item, l_offset):  # the ramped sway, evaluated in C++ (symbolic)
        tau = t - SHIFT
        u = esym.min(esym.max(tau / RAMP, 0.0), 1.0)
        ramp = u * u * u * u * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u)))
        return AMP * ramp * esym.sin(2.0 * math.pi * FREQ * tau)

    sway = CreateSymbolicUserFunction(mbs, offset, "offsetUserFunction",
                                      itemTypeName="ObjectConnectorCoordinate")
    mbs.AddObject(CoordinateConstraint(markerNumbers=[ground, top[0]], offsetUserFunction=sway))
    mbs.AddObject(CoordinateConstraint(markerNumbers=[ground, top[1]]))
    car = mbs.AddNode(NodePoint2D(referenceCoordinates=[0.0, -L]))
    mbs.AddObject(MassPoint2D(physicsMass=MASS, nodeNumber=car))
    for c in (0, 1):
        mbs.AddObject(CoordinateConstraint(markerNumbers=[
            mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[-1], coordinate=c)),
            mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=car, coordinate=c))]))
    mbs.AddLoad(Force(markerNumber=mbs.AddMarker(MarkerNodePosition(nodeNumber=car)),
                      loadVector=[0.0, -MASS * G, 0.0]))
    mbs.AddObject(CoordinateSpringDamper(markerNumbers=[ground, mbs.AddMarker(
        MarkerNodeCoordinate(nodeNumber=car, coordinate=0))], stiffness=SPRING, damping=0.0))
    sensor = mbs.AddSensor(SensorNode(nodeNumber=car, storeInternal=True,
                                      outputVariableType=exu.OutputVariableType.Displacement))
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.staticSolver.numberOfLoadSteps = 10
    settings.staticSolver.verboseMode = 0
    settings.solutionSettings.writeSolutionToFile = False
    settings.linearSolverType = exu.LinearSolverType.EigenSparse
    mbs.SolveStatic(settings)
    for kind in ("ODE2", "AE"):
        get = getattr(mbs.systemData, f"Get{kind}Coordinates")
        getattr(mbs.systemData, f"Set{kind}Coordinates")(
            get(), configuration=exu.ConfigurationType.Initial)
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps = int(round(END / H))
    settings.timeIntegration.startTime, settings.timeIntegration.endTime = SHIFT, SHIFT + END
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.generalizedAlpha.spectralRadius = 0.8
    settings.timeIntegration.newton.useModifiedNewton = True
    settings.solutionSettings.writeSolutionToFile = False
    settings.solutionSettings.sensorsWritePeriod = 0.05
    settings.linearSolverType = exu.LinearSolverType.EigenSparse
    settings.displayStatistics = settings.displayComputationTime = False
    mbs.SolveDynamic(settings)
    np.save(directory / "exudyn.npy", np.asarray(mbs.GetSensorStoredData(sensor)))


if __name__ == "__main__":
    {"setup": setup, "exudyn": exudyn}[sys.argv[1]](Path(sys.argv[2]))
