"""The assembled model and its first-order form."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sdsm.assembly.constraints import Reduction
from sdsm.errors import PhysicsError


def solve_spd(M: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """``M^-1 b`` for the symmetric positive definite mass matrix (LAPACK ``dposv``)."""
    from scipy.linalg.lapack import dposv

    _, x, info = dposv(M, b)
    if info != 0:
        raise PhysicsError(f"mass matrix not positive definite at t = {t:.6g} s "
                           f"(LAPACK dposv info {info})", time=t)
    return x


@dataclass(frozen=True)
class Stack:
    """``sum_a c_a X_a`` for a constant part ``X0`` and stacked parts ``X[a]``, each reduced
    (``T^T X_a T``), with the couplings to the prescribed motions ``XR[a] = T^T X_a R``."""

    X0: np.ndarray
    X: np.ndarray
    XR0: np.ndarray
    XR: np.ndarray



@dataclass(frozen=True)
class RunInfo:
    """What a run takes from the case besides the matrices: the case's settings and the parts
    of the assembled model that the integrators and the results read."""

    solver: Any = None
    """The case's ``solver`` settings (:class:`sdsm.case.schema.Solver`)."""
    output: Any = None
    """The case's ``output`` settings."""
    initial: Any = None
    """The case's ``initial`` state."""
    modes: Any = None
    """The case's ``modes`` settings."""
    n_full: int = 0
    """Coordinates before the matching conditions are eliminated."""
    breakpoints: tuple = ()
    """Times [s] where a law's jerk jumps inside the run: integration segments end there."""
    control: Any = None
    """The actuators' input map (:class:`sdsm.assembly.actuators.Control`), None without."""
    pinned_beam_ends: tuple = ()
    """``(body, point, end, lever)`` of beam ends pinned to a rotating body (modal analysis)."""
    drives: tuple = ()
    """The prescribed sheave rotations whose drive torque is reported."""
    torque_drives: tuple = ()
    """``(sheave, law)`` of the sheaves driven by a given torque."""
    contacts: tuple = ()
    """The guide ropes whose lateral force on their conveyance is reported
    (:class:`sdsm.assembly.reactions.Contact`)."""
    end_moments: tuple = ()
    """The beam ends whose bending moment is recovered from the reaction at the slope
    coordinate (:class:`sdsm.assembly.reactions.EndMoment`)."""


@dataclass(frozen=True)
class Model:
    """An assembled SDSM model on the independent coordinates ``z``:

        M(t) z'' + G(t) z' + K(t) z = f(t),
        f(t) = T^T F(t) - MR(t) lam''(t) - GR(t) lam'(t) - KR(t) lam(t),

    where ``M = T^T M_Q T`` etc. are the system matrices with the matching conditions eliminated
    (:func:`sdsm.assembly.constraints.eliminate`), ``lam(t)`` the prescribed support motions and
    ``Q = R lam(t) + T z`` the map back to every component's generalized coordinates.
    Each matrix is a short linear combination of constant matrices (:class:`Stack`) whose
    scalar coefficients come from the components at each time (``coefficient_fns``, each
    returning its ``coefficient_sizes = (nM, nG, nK, nF)`` factors at one instant or on a table
    of times); every matrix is formed by the fused :attr:`kernel` (:meth:`matrices`).
    """

    name: str
    labels: tuple[str, ...]
    reduction: Reduction
    M: Stack
    G: Stack
    K: Stack
    F0: np.ndarray
    F: np.ndarray
    coefficient_fns: tuple
    prescribed: tuple
    components: tuple
    bodies: tuple
    t_span: tuple[float, float]
    meta: RunInfo = field(default_factory=RunInfo)
    warnings: tuple = ()
    """The case's plausibility warnings (:class:`sdsm.case.plausibility.CaseWarning`)."""
    coefficient_sizes: tuple = ()
    """``(nM, nG, nK, nF)`` per entry of ``coefficient_fns``: how many factors of each kind it
    returns."""
    plates: tuple = ()
    """``(Plate, slice)`` of every plate and membrane (:class:`sdsm.components.plate.Plate`):
    its coefficients ``c_ij`` are ``Q[slice]``."""
    rotating: tuple = ()
    """``(beam, slice)`` of each rotating Timoshenko beam
    (:class:`sdsm.components.timoshenko.TimoshenkoBeam`) and its coordinates in ``Q``."""

    @property
    def n(self) -> int:
        """Number of independent coordinates."""
        return self.reduction.T.shape[1]

    def coefficients(self, t: float, frozen: bool = False):
        """``(cM, cG, cK, cF)``: the factors of each kind at ``t`` (the kernel's coefficient
        vector, :meth:`sdsm.assembly.kernel.Kernel.table`, split by kind)."""
        kernel = self.kernel
        c, _ = kernel.table(float(t), frozen)
        return tuple(c[kernel.pos[k][1:]] for k in "MGKF")

    def prescribed_motion(self, t: float, frozen: bool = False) -> np.ndarray:
        """``(3, n_lam)``: ``lam``, ``lam'``, ``lam''`` at ``t`` (rates zero when frozen)."""
        if not self.prescribed:
            return np.zeros((3, 0))
        rows = np.array([law.rows(float(t))[:3] for law in self.prescribed]).T
        if frozen:
            rows[1:] = 0.0
        return rows

    @property
    def kernel(self):
        """The fused per-step evaluation (:class:`sdsm.assembly.kernel.Kernel`), built once."""
        kernel = self.__dict__.get("_kernel")
        if kernel is None:
            from sdsm.assembly.kernel import Kernel

            kernel = Kernel(self)
            object.__setattr__(self, "_kernel", kernel)
        return kernel

    def matrices(self, t: float, frozen: bool = False):
        """``(M, G, K, f)`` of the reduced system at ``t`` (frozen: the configuration at ``t``
        held still, for modal analysis), formed by the fused :attr:`kernel`
        (:meth:`sdsm.assembly.kernel.Kernel.combine`)."""
        return self.kernel.matrices(float(t), frozen)

    def energy(self, t: float, z: np.ndarray, zdot: np.ndarray) -> float:
        """``z'^T M z' / 2 + z^T K z / 2`` of the frozen system at ``t`` (for checks)."""
        M, _, K, _ = self.matrices(t, frozen=True)
        return 0.5 * zdot @ M @ zdot + 0.5 * z @ K @ z


def first_order(model: Model):
    """The first-order system ``y' = fun(t, y)`` with ``y = [z, z']`` and its Jacobian.

    Returns ``(fun, jac)``; ``jac(t, y) = [[0, I], [-M^-1 K, -M^-1 G]]`` is exact because the
    model is linear in ``y``.
    """
    n = model.n
    fun = model.kernel.rhs  # the model's kernel, built once (a run may make many integrators)

    def jac(t, y):
        M, G, K, _ = model.matrices(t)
        lower = -solve_spd(M, np.hstack([K, G]), t)
        top = np.hstack([np.zeros((n, n)), np.eye(n)])
        return np.vstack([top, lower])

    return fun, jac
