"""What ``sdsm validate`` checks, importing only what it needs (no solver, writer or scipy).

:func:`validate` is :func:`sdsm.api.validate`; it lives here so that the command line reaches
it without importing the rest of :mod:`sdsm.api` (the runner, checkpoints, modal analysis).
"""
from __future__ import annotations

from sdsm.assembly.build import check_build
from sdsm.case.budget import check_budget
from sdsm.case.locate import located
from sdsm.solve.timeline import check_configuration, output_times


def validate(doc) -> tuple:
    """What ``sdsm validate`` checks: the errors of :func:`sdsm.api.check` (building and the
    configuration over the run) without assembling the reduced matrices, so without scipy;
    first the run's size (:func:`sdsm.case.budget.check_budget`).

    Returns the case's plausibility warnings (:class:`sdsm.case.plausibility.CaseWarning`,
    the same as ``sdsm.build(doc).warnings``; ``w.located(doc)`` gives ``file:line: ...``)."""
    with located(doc):
        check_budget(doc.case)
    checked = check_build(doc)
    settings = checked.meta.solver
    with located(doc):
        check_configuration(checked, output_times(settings.start_time, settings.end_time,
                                                  settings.output_step))
    return checked.warnings

