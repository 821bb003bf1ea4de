"""The Python API: ``load_case -> build -> run -> write``, the same calls the CLI makes.

Example (from a notebook)::

    import sdsm
    doc = sdsm.load_case("cases/travel_lateral.yaml", overrides=["solver.end_time=20"])
    model = sdsm.build(doc)
    result = sdsm.run(model)
    path = sdsm.write(result, doc)            # -> outputs/<name>.h5 (or output.path)
    frequencies = sdsm.modes(model, at=10.0).frequency
    shapes = sdsm.mode_shapes(model, sdsm.modes(model, at=10.0))  # displacement against x [m]

    # what `sdsm run` does: SIGTERM-safe, checkpoint on interruption, partial result on failure
    path, result = sdsm.run_case(doc)              # ... resume=True continues a checkpoint

A controller in the loop (the case's ``actuators`` are the inputs, held over each step)::

    sim = sdsm.Simulation(model)
    while sim.t < sim.end_time - 1e-9:
        sim.step(0.01, inputs={"damper": -2.0e3 * sim["car.velocity.lateral"]})
    sdsm.write(sim.result(), doc)

Each stage is a pure function of the previous stage's frozen output and fails with a typed
error from :mod:`sdsm.errors`. Plausibility warnings (values far outside typical elevator
ranges, a stiff model under an explicit method: :mod:`sdsm.assembly.plausibility`) are
``model.warnings`` of :func:`build` (and what :func:`validate` returns): frozen
:class:`~sdsm.case.plausibility.CaseWarning` records with a ``key`` path and a ``message``;
:func:`run_case` takes ``strict=True`` to refuse them and ``warn=`` to report them, and the
result file records them (root attribute ``warnings``).
"""
from sdsm.assembly.build import build
from sdsm.case import CaseDocument, case_from_text, load_case
from sdsm.runner import run_case
from sdsm.post.mode_shapes import ModeShapes, mode_shapes
from sdsm.solve.modal import Modes, modes
from sdsm.solve.timeline import check_configuration, output_times
from sdsm.validation import validate


def run(model, solver=None, **kwargs):
    """Integrate ``model`` (see :func:`sdsm.solve.integrate.run`; imported on first use, so
    loading and validating cases never imports the integrators)."""
    from sdsm.solve.integrate import run as _run

    return _run(model, solver, **kwargs)


def write(result, doc, path=None, **kwargs):
    """Write ``result`` of the case ``doc`` to HDF5 (see :func:`sdsm.output.hdf5.write_result`)."""
    from sdsm.case.locate import located
    from sdsm.output.hdf5 import write_result

    with located(doc):
        return write_result(result, doc, path, **kwargs)


def check(doc) -> None:
    """Build the case and check its configuration over the whole run (lengths positive,
    strings taut) without integrating; returns the model (:func:`validate` checks the same
    without assembling)."""
    from sdsm.case.budget import check_budget
    from sdsm.case.locate import located

    from sdsm.solve.integrate import check_steps

    with located(doc):
        check_budget(doc.case)
    model = build(doc)
    settings = model.meta.solver
    with located(doc):
        check_configuration(model, output_times(settings.start_time, settings.end_time,
                                                settings.output_step))
        check_steps(model, settings)
    return model


def __getattr__(name: str):
    """``Simulation`` (step by step, :mod:`sdsm.solve.stepper`) is imported on first use: it
    loads the integrators, which loading and validating cases never need."""
    if name == "Simulation":
        from sdsm.solve.stepper import Simulation

        return Simulation
    raise AttributeError(f"module 'sdsm.api' has no attribute {name!r}")


__all__ = ["CaseDocument", "ModeShapes", "Modes", "Simulation", "build", "case_from_text", "check",
           "load_case", "mode_shapes", "modes", "run", "run_case", "validate", "write"]
