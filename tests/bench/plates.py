"""Benchmark: the plate of the seed example (``cases/plate_edge_beam.yaml``: SS-SS-SS, an edge
beam on the free edge y = b) by sdsm against a finite-element solution built with scikit-fem
(``pip install scikit-fem``, in the ``[bench]`` extra): degrees of freedom and wall time at
equal accuracy of the first six frequencies and of the edge bending moment.

Accuracy is measured against the exact Levy solution (:mod:`sdsm.reference.plates`):

- ``freq``: the largest relative error of the first six natural frequencies;
- ``moment``: the largest error of the bending moment ``Mx = -D (w_xx + nu w_yy)`` of the first
  mode along the beam edge ``y = b`` (where the beam's bending carries the edge load), after
  scaling the computed mode to the exact one by least squares on a 21 x 21 grid over the
  whole plate, relative to the largest exact ``|Mx|`` there. (Scaled on the edge deflection
  alone it would be round-off for sdsm: its edge relation ``M_y = 0`` makes ``Mx = D (1 -
  nu^2) alpha^2 w`` there exactly.)

FE model: conforming Bogner-Fox-Schmit bicubic Hermite rectangles (``skfem.ElementQuadBFS``,
C1, 4 DOF per node: ``w, w_x, w_y, w_xy``) on an ``n x n`` mesh; the plate's bending energy
``D/2 int w_xx^2 + w_yy^2 + 2 nu w_xx w_yy + 2 (1 - nu) w_xy^2`` and mass ``rho h``; the edge
beam as facet forms on ``y = b`` (``EI w_xx v_xx`` and ``m_b w v``); simply supported edges by
``w = 0`` and the tangential slope zero on them (the moment condition is natural); the lowest
six modes by sparse shift-invert ``eigsh``; the moment from the element Hessians at the facet
quadrature points of the edge. Its DOF are the free ones after the supports.

sdsm: :class:`sdsm.components.plate.Plate` with ``n_x`` x ``n_y`` internal sines (the
independent coordinates after the edge relations are its DOF), dense ``eigh``. Both sides are
timed from the geometry to the frequencies and the edge moment (best of 3, one BLAS thread, the
1-D basis cache cleared for sdsm). For each accuracy target the table gives the smallest model
of each method (in the sweeps below) that meets both the frequency and the moment target.

Run: ``python tests/bench/plates.py`` (about a minute; ``--quick`` for a smaller sweep).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import scipy.linalg
import scipy.sparse.linalg

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from sdsm.case import load_case  # noqa: E402
from sdsm.components import plate as plate_module  # noqa: E402
from sdsm.components.plate import Edge, Plate, flexural_rigidity  # noqa: E402
from sdsm.reference.plates import levy_frequencies, levy_modes  # noqa: E402

COUNT = 6


def problem():
    """The seed example's plate from the shipped case: sides, D, rho h, nu, EI, m_b."""
    comp = load_case(ROOT / "cases" / "plate_edge_beam.yaml").case.components[0]
    beam = comp.edges.yb.beam
    return dict(a=comp.length_x, b=comp.length_y,
                D=flexural_rigidity(comp.youngs_modulus, comp.thickness, comp.poisson_ratio),
                rho_h=comp.density * comp.thickness, nu=comp.poisson_ratio,
                EI=beam.bending_stiffness, m_b=beam.linear_density)


def reference(p):
    omega = levy_frequencies(p["a"], p["b"], p["D"], p["rho_h"], p["nu"], COUNT, p["EI"],
                             p["m_b"])
    mode = levy_modes(p["a"], p["b"], p["D"], p["rho_h"], p["nu"], 1, p["EI"], p["m_b"])[0]
    return omega, mode


GRID = np.linspace(0.0, 1.0, 21)


def edge_moment_error(p, mode, w_grid, x, Mx) -> float:
    """``moment`` of the module: the computed first mode scaled to the exact one by least
    squares on the 21 x 21 grid ``w_grid`` over the whole plate, then its ``Mx`` at the edge
    points ``x`` (y = b)."""
    b, D, nu = p["b"], p["D"], p["nu"]
    w0 = mode.derivative(GRID * p["a"], GRID * p["b"])
    M0 = -D * (mode.derivative(x, [b], 2, 0) + nu * mode.derivative(x, [b], 0, 2))[:, 0]
    scale = np.sum(w0 * w_grid) / np.sum(w_grid * w_grid)
    return float(np.abs(scale * Mx - M0).max() / np.abs(M0).max())


# -- sdsm --------------------------------------------------------------------------------------

EDGE_X = np.linspace(0.0, 1.0, 41)


def sdsm_solve(p, nx: int, ny: int):
    """``(dof, omega, w_grid, x, Mx)`` of the sdsm plate (timed by the caller)."""
    edges = {"x0": Edge("simply_supported"), "xa": Edge("simply_supported"),
             "y0": Edge("simply_supported"), "yb": Edge("beam", p["EI"], p["m_b"])}
    plate = Plate(a=p["a"], b=p["b"], edges=edges, nx=nx, ny=ny, stiffness=p["D"],
                  mass_per_area=p["rho_h"], poisson=p["nu"])
    omega, shapes = plate.modes(COUNT)
    x = EDGE_X * p["a"]
    w_grid = plate.derivative(shapes[0], GRID * p["a"], GRID * p["b"])
    Mx = plate.resultants(shapes[0], x, [p["b"]])["Mx"][:, 0]
    return plate.reduction.shape[1], omega, w_grid, x, Mx


# -- scikit-fem ----------------------------------------------------------------------------------

def fe_solve(p, n: int):
    """``(dof, omega, w_grid, x, Mx)`` of the BFS finite-element plate on an ``n x n``
    mesh."""
    from skfem import Basis, BilinearForm, ElementQuadBFS, FacetBasis, MeshQuad, asm
    from skfem.helpers import dd, ddot

    a, b, D, nu, rho_h = p["a"], p["b"], p["D"], p["nu"], p["rho_h"]
    mesh = MeshQuad.init_tensor(np.linspace(0.0, a, n + 1), np.linspace(0.0, b, n + 1))
    mesh = mesh.with_boundaries({"x0": lambda x: np.isclose(x[0], 0.0),
                                 "xa": lambda x: np.isclose(x[0], a),
                                 "y0": lambda x: np.isclose(x[1], 0.0),
                                 "yb": lambda x: np.isclose(x[1], b)})
    element = ElementQuadBFS()
    basis = Basis(mesh, element, intorder=6)

    @BilinearForm
    def bending(u, v, _):
        Hu, Hv = dd(u), dd(v)
        tr_u, tr_v = Hu[0, 0] + Hu[1, 1], Hv[0, 0] + Hv[1, 1]
        return D * ((1.0 - nu) * ddot(Hu, Hv) + nu * tr_u * tr_v)

    @BilinearForm
    def mass(u, v, _):
        return rho_h * u * v

    edge = FacetBasis(mesh, element, facets=mesh.boundaries["yb"], intorder=6)

    @BilinearForm
    def beam_bending(u, v, _):
        return p["EI"] * dd(u)[0, 0] * dd(v)[0, 0]

    @BilinearForm
    def beam_mass(u, v, _):
        return p["m_b"] * u * v

    K = asm(bending, basis) + asm(beam_bending, edge)
    M = asm(mass, basis) + asm(beam_mass, edge)
    dofs = basis.get_dofs
    fixed = np.concatenate([
        dofs("x0").nodal["u"], dofs("x0").nodal["u_y"],
        dofs("xa").nodal["u"], dofs("xa").nodal["u_y"],
        dofs("y0").nodal["u"], dofs("y0").nodal["u_x"],
    ])
    fixed = np.unique(fixed)
    free = np.setdiff1d(np.arange(K.shape[0]), fixed)
    Kc, Mc = K[free][:, free], M[free][:, free]
    w2, vec = scipy.sparse.linalg.eigsh(Kc, COUNT, Mc, sigma=0.0, which="LM")
    order = np.argsort(w2)
    w2, vec = w2[order], vec[:, order]
    u = np.zeros(K.shape[0])
    u[free] = vec[:, 0]
    field = edge.interpolate(u)
    xq = edge.global_coordinates().value[0].ravel()
    H = field.hess
    Mx = (-D * (H[0, 0] + nu * H[1, 1])).ravel()
    X, Y = np.meshgrid(GRID * a, GRID * b, indexing="ij")
    w_grid = (basis.probes(np.vstack([X.ravel(), Y.ravel()])) @ u).reshape(X.shape)
    return free.size, np.sqrt(w2), w_grid, xq, Mx


# -- the benchmark ---------------------------------------------------------------------------------

def timed(fn, *args, repeat: int = 3, clear=None):
    best = np.inf
    for _ in range(repeat):
        if clear is not None:
            clear()
        t0 = time.perf_counter()
        out = fn(*args)
        best = min(best, time.perf_counter() - t0)
    return best, out


def sweep(p, omega_ref, mode, quick: bool):
    rows = []
    sdsm_sizes = [(1, 2), (2, 2), (2, 4), (3, 6), (4, 8)] if quick else \
        [(1, 2), (2, 2), (2, 4), (3, 4), (3, 6), (4, 8), (6, 12)]
    fe_sizes = [4, 8, 16, 32] if quick else [4, 8, 12, 16, 24, 32, 48, 64]
    for nx, ny in sdsm_sizes:
        seconds, (dof, omega, wg, x, Mx) = timed(sdsm_solve, p, nx, ny,
                                                 clear=plate_module.lidstone_basis.cache_clear)
        rows.append(("sdsm", f"{nx} x {ny} sines", dof, seconds,
                     float(np.abs(omega / omega_ref - 1.0).max()),
                     edge_moment_error(p, mode, wg, x, Mx)))
    for n in fe_sizes:
        seconds, (dof, omega, wg, x, Mx) = timed(fe_solve, p, n, repeat=1 if n >= 48 else 3)
        rows.append(("scikit-fem BFS", f"{n} x {n} elements", dof, seconds,
                     float(np.abs(omega / omega_ref - 1.0).max()),
                     edge_moment_error(p, mode, wg, x, Mx)))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    from threadpoolctl import threadpool_limits

    p = problem()
    omega_ref, mode = reference(p)
    with threadpool_limits(limits=1, user_api="blas"):
        rows = sweep(p, omega_ref, mode, args.quick)
    print(f"plate {p['a']} m x {p['b']} m, D = {p['D']:.4g} N m, rho h = {p['rho_h']:.4g} "
          f"kg/m^2, nu = {p['nu']}, edge beam EI = {p['EI']:.4g} N m^2, m_b = {p['m_b']} kg/m")
    print(f"exact f1..f6 [Hz]: {', '.join(f'{w / (2 * np.pi):.6f}' for w in omega_ref)}\n")
    print(f"{'method':16} {'model':22} {'DOF':>7} {'time [s]':>10} {'freq err':>10} "
          f"{'moment err':>11}")
    for method, model, dof, seconds, ef, em in rows:
        print(f"{method:16} {model:22} {dof:7d} {seconds:10.4f} {ef:10.2e} {em:11.2e}")
    print()
    print(f"{'target (freq, moment)':24} {'sdsm DOF':>9} {'FE DOF':>9} {'DOF ratio':>10} "
          f"{'sdsm s':>9} {'FE s':>9} {'time ratio':>11}")
    for target in ((1e-3, 3e-2), (1e-4, 1e-2), (1e-5, 3e-3), (1e-6, 1e-3)):
        best = {}
        for method, model, dof, seconds, ef, em in rows:
            if ef <= target[0] and em <= target[1] and method not in best:
                best[method] = (dof, seconds)
        s, f = best.get("sdsm"), best.get("scikit-fem BFS")
        label = f"{target[0]:.0e}, {target[1]:.0e}"
        if s is None or f is None:
            print(f"{label:24} {'-' if s is None else s[0]:>9} {'-' if f is None else f[0]:>9}"
                  "   (not reached in the sweep)")
            continue
        print(f"{label:24} {s[0]:9d} {f[0]:9d} {f[0] / s[0]:10.1f} {s[1]:9.4f} {f[1]:9.4f} "
              f"{f[1] / s[1]:11.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
