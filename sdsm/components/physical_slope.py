"""Physical end-slope coordinates of a beam: the shape function carries the factor ``l(t)``.

The beam basis (:mod:`sdsm.basis.hermite`) has the end slopes ``dw/dxi = l w_x`` as
coordinates, so every shape function depends on ``xi`` alone. A slope that follows a body
rotation, ``w_x(end) = -theta`` (a rope clamped into the car), would then be the condition
``Q_slope = -l(t) theta``, whose coefficient changes in time, while the elimination of the
matching conditions (:mod:`sdsm.assembly.constraints`) needs constant coefficients. Instead the
coupled ends get the physical slope ``S = w_x`` [-] as coordinate:

    w(xi, t) = sum_k a_k(t) N_k(xi) S_k(t),   a_k = l(t) for a physical slope, 1 otherwise,

i.e. ``Q = A(t) S`` with ``A = E_R + l E_P`` (``E_P`` the diagonal projector on the physical
slopes, ``E_R = I - E_P``), ``A' = l' E_P``, ``A'' = l'' E_P``. With ``Q' = A S' + A' S`` and
``Q'' = A S'' + 2 A' S' + A'' S`` in ``M Q'' + G Q' + K Q = F``, and the Galerkin test functions
``a_i N_i`` (virtual displacements ``dQ = A dS``, i.e. premultiplying by ``A^T = A``):

    M_S = A M A
    G_S = A G A + 2 A M A'
    K_S = A K A + A M A'' + A G A'
    F_S = A F.

Every product is a constant block times a power of ``l`` times ``l'`` or ``l''``:
``A X A = X_RR + l (X_RP + X_PR) + l^2 X_PP`` and ``A X A' = l' (X_RP + l X_PP)`` with
``X_RP = E_R X E_P`` etc., so each block of the beam becomes a few constant blocks with scalar
factors, and the Eulerian Galerkin form of The method §4 (README) keeps its structure (short linear
combinations of cached integrals). This is an exact change of coordinates of the same Galerkin
approximation: with the slopes free, the solution ``w(xi, t)`` is the same with either choice
(``tests/test_beam_slope_join.py`` checks it on a moving beam). The end moment and shear of
the integrations by parts still cancel against the body's equations, now through the constant
condition ``S = -theta``.
"""
from __future__ import annotations

import numpy as np


def _parts(mask: np.ndarray):
    er, ep = 1.0 - mask, mask

    def rr(x):
        return er[:, None] * x * er[None, :]

    def cross(x):
        return er[:, None] * x * ep[None, :] + ep[:, None] * x * er[None, :]

    def pp(x):
        return ep[:, None] * x * ep[None, :]

    def rp(x):
        return er[:, None] * x * ep[None, :]

    return rr, cross, pp, rp, er, ep


def transform_blocks(blocks, size: int, physical: tuple[int, ...]):
    """The constant blocks ``(M, G, K, F)`` in physical-slope coordinates (order matching
    :func:`transform_coefficients`)."""
    M, G, K, F = blocks
    mask = np.zeros(size)
    mask[list(physical)] = 1.0
    rr, cross, pp, rp, er, ep = _parts(mask)
    tri = lambda xs: tuple(f(x) for x in xs for f in (rr, cross, pp))  # noqa: E731
    pair = lambda xs: tuple(f(x) for x in xs for f in (rp, pp))  # noqa: E731
    return (tri(M), tri(G) + pair(M), tri(K) + pair(M) + pair(G),
            tuple(v * f for v in F for f in (er, ep)))


def transform_coefficients(c: np.ndarray, sizes: tuple[int, int, int, int], l, dl, ddl):
    """Factors of :func:`transform_blocks` from the beam's factors ``c`` (``cM + cG + cK + cF``
    of ``sizes``, shape ``(count,) + shape(t)``) and ``l``, ``l'``, ``l''`` at the same times;
    one array in the same layout."""
    cM, cG, cK, cF = np.split(c, np.cumsum(sizes)[:-1])

    def tri(x):
        return np.stack([x, x * l, x * l * l], axis=1).reshape((-1,) + x.shape[1:])

    def pair(x):
        return np.stack([x, x * l], axis=1).reshape((-1,) + x.shape[1:])

    return np.concatenate([tri(cM), tri(cG), pair(2.0 * dl * cM), tri(cK), pair(ddl * cM),
                           pair(dl * cG), pair(cF)])


def scales(size: int, physical: tuple[int, ...], l, dl):
    """``(a, a')`` per coordinate at the times of ``l`` (shape ``(nt, size)``), so that
    ``Q = a S`` and ``Q' = a S' + a' S``."""
    l = np.atleast_1d(np.asarray(l, dtype=float))
    dl = np.broadcast_to(np.asarray(dl, dtype=float), l.shape)
    a = np.ones((l.size, size))
    da = np.zeros((l.size, size))
    for k in physical:
        a[:, k] = l
        da[:, k] = dl
    return a, da
