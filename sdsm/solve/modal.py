"""Natural frequencies and mode shapes of the system at one instant.

Two readings of "the system at ``t``" (``transport``):

``full`` (the default)
    The equations of motion ``M z'' + G z' + K z = f`` with their coefficients at ``t`` held
    (a frozen-coefficient analysis): the material speed ``v`` and the length rate enter as they
    do in the run, through the transport (convective) terms of ``D/Dt = d/dt + beta d/dxi``
    (:mod:`sdsm.components.distributed`): the Coriolis term ``2 rho v w_xt`` in ``G``, the
    convective stiffness ``rho v^2 w_xx`` in ``K``, and the damping in ``G``. The free
    vibration ``z = x e^{lambda t}`` solves the quadratic eigenproblem

        (lambda^2 M + lambda G + K) x = 0,

    which the first-order (companion) form on the state ``[z, z']`` makes a linear one of
    twice the size,

        [[0, I], [-K, -G]] y = lambda [[I, 0], [0, M]] y,      y = [x, lambda x],

    solved by QZ (``scipy.linalg.eig``): it takes any ``G`` and ``K`` (a moving boundary makes
    ``K`` unsymmetric and the length rate gives ``G`` a symmetric part). The reported
    ``omega = |Im lambda|`` [rad/s] is the damped frequency, ``damping_ratio = -Re lambda /
    |lambda|`` (negative where the frozen coefficients feed energy in: a shortening rope), the
    modes by ascending ``omega`` (any overdamped ones, a real ``lambda``, first with ``omega =
    0``, by ``|lambda|``); the shape is the displacement half ``x`` of ``y``, complex
    (a travelling wave: the parts of the string do not pass their rest line together).

    When the system is gyroscopic and conservative (``G`` skew-symmetric, ``K`` symmetric
    positive definite: a fixed length, a constant material speed, no damping, like a belt
    span) the structure-preserving form is used instead: on ``y = [lambda x, x]``

        lambda [[M, 0], [0, K]] y + [[G, K], [-K, 0]] y = 0,

    a symmetric positive definite ``B = L L^T`` and a skew-symmetric ``A``, so
    ``i L^-1 A L^-T`` is Hermitian and ``eigh`` gives ``lambda = i omega`` purely imaginary to
    round-off (no spurious real parts; frequencies to ~1e-14, QZ rounds to ~1e-11), as
    Lagrange's theorem has them for ``K > 0``.

    When ``M`` and the symmetric ``K`` are positive definite but ``G`` has a symmetric part
    (damping), the same factors ``M = Lm Lm^T``, ``K = Lk Lk^T`` scale the state to
    ``u = [Lm^T z', Lk^T z]``, and the standard eigenproblem of

        u' = [[-Lm^-1 G Lm^-T, -Lm^-1 Lk], [Lk^T Lm^-T, 0]] u

    gives ``lambda`` with ``z = Lk^-T u_2``. The pencil of the companion form carries the
    conditioning of ``M`` itself (1e12 on a beam's curvature coordinates), and QZ then returns
    well-separated conjugate pairs of high modes as two spurious real eigenvalues of either
    sign, on some BLAS builds; the scaled matrix holds only the frequencies.

``frozen``
    The configuration at ``t`` held still: the lengths fixed, no length rate, no material
    speed, no accelerations (tensions static), no damping. ``G`` then holds only the damping,
    which is dropped, and what is left is ``K phi = omega^2 M phi`` with both matrices
    symmetric, ``M`` positive definite (``eigh``). This drops the Coriolis and convective
    terms of the transport: on an axially moving string it returns the stationary frequency
    ``n pi c / l`` at every speed, where the full form gives ``n pi c (1 - v^2/c^2) / l``
    (33 % lower at ``v/c = 0.5``). It is the quasi-static view of the frequencies of a
    travelling system (``frequency_map`` along a trip) and the stationary reference.

Both agree where the system is at rest at ``t``, unaccelerated and undamped (the full form then
has ``G = 0`` and the same ``K`` and solves the same ``eigh``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sdsm.assembly.model import Model
from sdsm.assembly.nonlinear import NonlinearSystem
from sdsm.errors import BuildError, InputError

TRANSPORT = ("full", "frozen")
"""The values of ``transport`` (:func:`modes`, ``sdsm modes --transport``)."""

_SYMMETRY = 1e-10
"""Relative size of ``G + G^T`` and ``K - K^T`` below which the structure-preserving form is
used (the assembled matrices of a conservative gyroscopic system meet it to ~1e-14)."""


@dataclass(frozen=True)
class Modes:
    """``omega`` [rad/s] and ``frequency`` [Hz] ascending (``transport='full'``: the damped
    frequencies ``|Im lambda|``, any overdamped modes first with ``omega = 0``); ``shapes``
    ``(count, n_Q)`` are the mode shapes in every component's generalized coordinates
    (mass-normalised in ``z``, ``x^H M x = 1``; complex where the transport or damping makes
    them travelling waves, their largest coordinate real and positive)."""

    time: float
    omega: np.ndarray
    shapes: np.ndarray
    labels: tuple[str, ...]
    units: tuple[str, ...] = ()
    """Unit of each coordinate (``m``, ``rad`` or ``1``: see :mod:`sdsm.assembly.coordinates`)."""
    damping_ratio: np.ndarray | None = None
    """``-Re lambda / |lambda|`` [-] of each mode (zero for ``frozen`` and a conservative
    system; negative where the frozen coefficients feed energy in)."""
    eigenvalues: np.ndarray | None = None
    """``lambda`` [1/s] of each mode (``Im lambda >= 0``; ``i omega`` for ``frozen``)."""
    transport: str = "frozen"
    """How the transport terms were taken: ``full`` or ``frozen`` (see the module)."""

    def __post_init__(self):
        if self.damping_ratio is None:
            object.__setattr__(self, "damping_ratio", np.zeros_like(self.omega))
        if self.eigenvalues is None:
            object.__setattr__(self, "eigenvalues", 1j * np.asarray(self.omega))

    @property
    def frequency(self) -> np.ndarray:
        return self.omega / (2.0 * np.pi)


def modes(model: Model, at: float | None = None, count: int | None = None,
          transport: str = "full") -> Modes:
    """Modal analysis at time ``at`` (default the start time); ``count`` default from the case;
    ``transport`` ``full`` (the quadratic eigenproblem of the equations of motion at ``at``)
    or ``frozen`` (the configuration held still, undamped): see the module.

    Raises :class:`BuildError` when the system has an unrestrained rigid-body motion (a zero
    eigenvalue) or is unstable (a negative ``omega^2``; ``full``: a real positive
    ``lambda``), naming the coordinate the mode moves most, and :class:`InputError` for a
    ``transport`` that is not one of :data:`TRANSPORT`.
    """
    if transport not in TRANSPORT:
        raise InputError(f"transport {transport!r}: expected one of "
                         f"{', '.join(TRANSPORT)}")
    if isinstance(model, NonlinearSystem):
        raise BuildError("modal analysis of planar bodies in large motion is not available: "
                         "their equations are not linear about the motion (the DAE path, "
                         "dae_RK45); run the case instead")
    if model.plates:  # dense and a few hundred wide: threads only contend
        from sdsm.blas import one_blas_thread

        with one_blas_thread():
            return _modes(model, at, count, transport)
    return _modes(model, at, count, transport)


def _modes(model: Model, at, count, transport) -> Modes:
    t = model.t_span[0] if at is None else float(at)
    count = count or model.meta.modes.count
    if transport == "full":
        return _full(model, t, count)
    M, _, K, _ = model.matrices(t, frozen=True)
    K = 0.5 * (K + K.T)
    import scipy.linalg  # on first use: loading and validating cases do not need it

    w2, phi = scipy.linalg.eigh(K, 0.5 * (M + M.T))
    scale = max(np.abs(w2).max(), 1e-300)
    if w2[0] <= 1e-10 * scale:
        q = model.reduction.T @ phi[:, 0]
        if abs(w2[0]) <= 1e-10 * scale:
            _check_pinned_rotation(model, q, t)
            _check_free_plate(model, q, t)
        worst = model.labels[int(np.argmax(np.abs(q)))]
        kind = "an unrestrained rigid-body motion" if w2[0] > -1e-10 * scale else "an unstable mode"
        raise BuildError(f"modal analysis at t = {t:g} s: the system has {kind} "
                         f"(omega^2 = {w2[0]:.3g}), mostly in coordinate '{worst}'; "
                         "restrain it with a spring, support or fixed interface")
    count = min(count, w2.size)
    shapes = (model.reduction.T @ phi[:, :count]).T
    from sdsm.assembly.coordinates import coordinate_units

    return Modes(time=t, omega=np.sqrt(w2[:count]), shapes=shapes, labels=model.labels,
                 units=coordinate_units(model), transport="frozen")


def _full(model: Model, t: float, count: int) -> Modes:
    """:func:`modes` with ``transport='full'``: the quadratic eigenproblem of ``M, G, K`` at
    ``t`` (the structure-preserving form when it applies, else the companion form)."""
    M, G, K, _ = model.matrices(t)
    M = 0.5 * (M + M.T)
    solved = _conservative(M, G, K)
    if solved is None:
        solved = _scaled(M, G, K)
    lam, x = solved if solved is not None else _companion(M, G, K)
    size = np.abs(lam)
    scale = max(size.max(), 1e-300)
    bad, low = None, int(np.argmin(size))
    if size[low] <= 1e-5 * scale:  # the omega^2 <= 1e-10 of the frozen test, on |lambda|
        bad, kind = low, "an unrestrained rigid-body motion"
        _check_pinned_rotation(model, np.abs(model.reduction.T @ x[:, low]), t)
        _check_free_plate(model, model.reduction.T @ x[:, low], t)
    else:
        rising = np.flatnonzero((lam.real > 0.0) & (np.abs(lam.imag) <= 1e-8 * size))
        if rising.size:
            bad, kind = int(rising[0]), "an unstable mode"
    if bad is not None:
        q = np.abs(model.reduction.T @ x[:, bad])
        worst = model.labels[int(np.argmax(q))]
        raise BuildError(f"modal analysis at t = {t:g} s: the system has {kind} "
                         f"(lambda = {lam[bad].real:.3g} 1/s), mostly in coordinate "
                         f"'{worst}'; restrain it with a spring, support or fixed interface")
    order = np.lexsort((size, np.abs(lam.imag)))[:count]  # overdamped (omega = 0) first
    lam, x = lam[order], _normalised(x[:, order], M)
    shapes = (model.reduction.T @ x).T
    from sdsm.assembly.coordinates import coordinate_units

    return Modes(time=t, omega=np.abs(lam.imag), shapes=shapes, labels=model.labels,
                 units=coordinate_units(model), damping_ratio=-lam.real / np.abs(lam),
                 eigenvalues=lam, transport="full")


def _factors(M, G, K):
    """``(Lk, Lm^-1 Lk, Lm^-1 G Lm^-T)`` with ``M = Lm Lm^T`` and the symmetric part of ``K``
    ``= Lk Lk^T``, the blocks of both scaled first-order forms (:func:`_conservative`,
    :func:`_scaled`); None when either factor does not exist."""
    import scipy.linalg

    try:
        Lm = np.linalg.cholesky(M)
        Lk = np.linalg.cholesky(0.5 * (K + K.T))
    except np.linalg.LinAlgError:
        return None
    C = scipy.linalg.solve_triangular(Lm, Lk, lower=True)
    Gt = scipy.linalg.solve_triangular(Lm, scipy.linalg.solve_triangular(
        Lm, G, lower=True).T, lower=True).T
    return Lk, C, Gt


def _conservative(M, G, K):
    """``(lambda, x)`` by the structure-preserving form of the module (``lambda = i omega``,
    ``omega`` ascending, ``x`` the displacement parts as columns), or None when ``G`` is not
    skew-symmetric or ``K`` not symmetric positive definite.

    With ``M = Lm Lm^T`` and ``K = Lk Lk^T``, ``L^-1 A L^-T`` of ``B = diag(M, K)`` is
    ``[[Lm^-1 G Lm^-T, Lm^-1 Lk], [-(Lm^-1 Lk)^T, 0]]``: formed from the factors, never from
    ``K`` and ``M`` of very different size."""
    import scipy.linalg

    g, k = np.abs(G).max(initial=0.0), np.abs(K).max(initial=0.0)
    if (np.abs(G + G.T).max(initial=0.0) > _SYMMETRY * g
            or np.abs(K - K.T).max(initial=0.0) > _SYMMETRY * k):
        return None
    if g == 0.0:  # no transport and no damping: the eigh of the frozen form
        w2, phi = scipy.linalg.eigh(0.5 * (K + K.T), M)
        return (1j * np.sqrt(w2), phi) if w2[0] > 1e-10 * max(w2[-1], 1e-300) else None
    factors = _factors(M, 0.5 * (G - G.T), K)
    if factors is None:
        return None
    Lk, C, Gt = factors
    n = M.shape[0]
    S = np.block([[Gt, C], [-C.T, np.zeros((n, n))]])
    S = 0.5 * (S - S.T)
    w, u = scipy.linalg.eigh(1j * S)  # S u = -i w u: lambda = i w, in +-w pairs
    x = scipy.linalg.solve_triangular(Lk.T, u[n:, n:], lower=False)
    return 1j * w[n:], x


def _scaled(M, G, K):
    """``(lambda, x)`` of the scaled first-order form of the module (``M`` and the symmetric
    ``K`` positive definite, any ``G``), ordered as :func:`_companion` orders them; None when
    ``K`` is not symmetric or either factor does not exist."""
    import scipy.linalg

    k = np.abs(K).max(initial=0.0)
    if np.abs(K - K.T).max(initial=0.0) > _SYMMETRY * k:
        return None
    factors = _factors(M, G, K)
    if factors is None:
        return None
    Lk, C, Gt = factors
    n = M.shape[0]
    lam, u = scipy.linalg.eig(np.block([[-Gt, -C], [C.T, np.zeros((n, n))]]))
    keep = np.flatnonzero(lam.imag >= 0.0)
    keep = keep[np.argsort(np.abs(lam[keep]), kind="stable")]
    return lam[keep], scipy.linalg.solve_triangular(Lk.T, u[n:, keep], lower=False)


def _companion(M, G, K):
    """``(lambda, x)`` of the companion form of the module: every ``lambda`` with
    ``Im lambda >= 0`` (both of a real pair), ordered by ``|lambda|``; ``x`` the displacement
    parts as columns. QZ of a real pencil returns a real eigenvalue with an imaginary part of
    exactly zero and the others in exact conjugate pairs."""
    import scipy.linalg

    n = M.shape[0]
    eye, zero = np.eye(n), np.zeros((n, n))
    lam, v = scipy.linalg.eig(np.block([[zero, eye], [-K, -G]]),
                              np.block([[eye, zero], [zero, M]]))
    keep = np.flatnonzero(lam.imag >= 0.0)
    keep = keep[np.argsort(np.abs(lam[keep]), kind="stable")]
    return lam[keep], v[:n, keep]


def _normalised(x: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Columns scaled to ``x^H M x = 1`` and turned so that the largest coordinate is real and
    positive; real when no column has an imaginary part above 1e-12 of its size (a standing
    wave)."""
    x = x / np.sqrt(np.einsum("ik,ij,jk->k", x.conj(), M, x).real)
    top = x[np.argmax(np.abs(x), axis=0), np.arange(x.shape[1])]
    x = x * (np.abs(top) / top)
    if np.abs(x.imag).max(initial=0.0) <= 1e-12 * np.abs(x).max(initial=0.0):
        return np.ascontiguousarray(x.real)
    return x


def _check_free_plate(model: Model, q: np.ndarray, t: float) -> None:
    """The dedicated error for a plate or membrane whose edges leave a rigid-body motion (the
    largest coordinate of the mode is one of its coefficients): which motion (a translation,
    or a rotation about its one held edge, fitted as the plane ``w = c0 + cx x + cy y``) and
    what holds it."""
    label = model.labels[int(np.argmax(np.abs(q)))]
    for plate, sl in model.plates:
        if label.startswith(plate.id + ".") and sl.start <= model.labels.index(label) < sl.stop:
            break
    else:
        return
    x = np.linspace(0.0, plate.a, 5)
    y = np.linspace(0.0, plate.b, 5)
    w = np.real(plate.derivative(np.asarray(q[sl]), x, y)).ravel()
    X, Y = np.meshgrid(x / plate.a, y / plate.b, indexing="ij")
    c0, cx, cy = np.linalg.lstsq(np.column_stack([np.ones(w.size), X.ravel(), Y.ravel()]), w,
                                 rcond=None)[0]
    held = [n for n, e in plate.edges.items() if e.kind in ("simply_supported", "clamped",
                                                            "fixed")]
    if max(abs(cx), abs(cy)) < 1e-3 * abs(c0):
        motion = "a translation (w the same everywhere)"
    elif held:
        motion = f"a rotation about its edge {held[0]}"
    else:
        motion = "a rotation (w linear in x and y)"
    need = ("one fixed edge" if plate.kind == "membrane" else
            "one clamped edge, or two simply supported or clamped edges, or grounded springs at "
            "three points not on one line")
    raise BuildError(
        f"modal analysis at t = {t:g} s: {plate.kind} '{plate.id}' has a rigid-body motion, "
        f"{motion}: its edges do not hold it (it needs {need}); support an edge in "
        f"components.{plate.id}.edges", key=("components", plate.id, "edges"))


def _check_pinned_rotation(model: Model, q: np.ndarray, t: float) -> None:
    """The dedicated error for an unrestrained mode in which a rigid body turns about a beam
    end pinned to it (joined with its slope free): name the body, the beam end and the fix.
    A body's rotation counts when it moves its pinned point (``|theta| |e_ax|``, at least
    ``|theta|`` x 1 m) by a tenth of the mode's largest coordinate or more."""
    largest = np.abs(q).max()
    for body, point, end, lever in model.meta.pinned_beam_ends:
        label = f"{body}.rotation"
        if label not in model.labels:
            continue
        if abs(q[model.labels.index(label)]) * max(lever, 1.0) >= 0.1 * largest:
            raise BuildError(
                f"modal analysis at t = {t:g} s: rigid body '{body}' turns freely: beam end "
                f"'{end}' is joined to '{point}' with its slope free (a pin) and nothing else "
                f"restrains the rotation; clamp it with {{type: slope_join, point: {end}, "
                f"body: {point}}}, or add a guide shoe (spring) at another offset of '{body}'",
                key=("components", body))


def frequency_map(model: Model, times, count: int | None = None,
                  transport: str = "full") -> np.ndarray:
    """Natural circular frequencies [rad/s] of the system at each of ``times``: an array
    ``(len(times), count)``, row ``k`` equal to ``modes(model, at=times[k], count,
    transport).omega`` (``count`` default from the case). How the frequencies of a travelling
    system drift as its lengths change (a frozen-coefficient view of a time-varying system;
    ``transport='frozen'``: the quasi-static one, the configurations held still). Raises as
    :func:`modes` does at the first time where the system is not restrained."""
    times = np.atleast_1d(np.asarray(times, dtype=float))
    count = count or model.meta.modes.count
    rows = [modes(model, at=float(t), count=count, transport=transport).omega for t in times]
    width = min(len(r) for r in rows) if rows else 0
    return np.array([r[:width] for r in rows]).reshape(len(rows), width)
