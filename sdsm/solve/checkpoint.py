"""The state of an interrupted integration, everything :func:`sdsm.solve.integrate.run` needs
to continue it (``resume_from``): what the integrators hand over when a run stops, and take
back. Writing it to a file and reading it back, checked, is the output layer's
(:mod:`sdsm.output.checkpoint`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sdsm.case.methods import METHODS


@dataclass(frozen=True)
class Checkpoint:
    """The state of an interrupted integration.

    ``state`` is ``(z, z')`` for the scipy methods and ``(z, z', a)`` for generalized-alpha;
    ``z``, ``zdot`` are the output rows ``0 .. next_index - 1`` already computed; ``segment``
    the law segment being integrated; ``step`` the integrator's next step size (None: choose);
    ``times`` ``(t0, t1, count)`` of the output grid.
    """

    method: str
    time: float
    state: np.ndarray
    next_index: int
    z: np.ndarray
    zdot: np.ndarray
    segment: int = 0
    step: float | None = None
    counts: dict = field(default_factory=dict)
    wall_time: float = 0.0
    times: tuple = ()
    case_sha256: str = ""
    sdsm_version: str = ""
    inputs_sha256: str = ""
    input_files: str = "[]"


def finished(result) -> Checkpoint:
    """The checkpoint of a completed integration ``result`` (every output row; its state is
    the last row and is never integrated from: resuming only writes the result)."""
    stats = result.stats
    z, zdot = np.asarray(result.z, dtype=float), np.asarray(result.zdot, dtype=float)
    state = [z[-1], zdot[-1]]
    if METHODS[stats["method"]].state_rows == 3:
        state.append(np.zeros_like(z[-1]))  # the (z, z', a) shape of those methods' state
    counts = {k: int(stats[k]) for k in ("nfev", "njev", "nlu", "steps") if k in stats}
    return Checkpoint(method=str(stats.get("method", "")), time=float(result.time[-1]),
                      state=np.concatenate(state), next_index=int(result.time.size), z=z,
                      zdot=zdot, segment=max(0, int(stats.get("segments", 1)) - 1),
                      counts=counts, wall_time=float(stats.get("wall_time", 0.0)),
                      times=(float(result.time[0]), float(result.time[-1]),
                             int(result.time.size)))


__all__ = ["Checkpoint", "finished"]
