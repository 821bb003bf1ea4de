"""The DAE path (sdsm.assembly.nonlinear, sdsm.solve.dae): planar rigid bodies in large
rotation on revolute joints, integrated on the null space of the conditions' Jacobian with a
projection after every step.

- a bar pendulum released at 90 degrees against the exact period 4 K(1/2) / omega_0 (complete
  elliptic integral, scipy.special.ellipk) and the exact pivot force at the bottom; energy to the
  integrator's tolerance;
- the residual of the conditions over 10^4 steps, while the unprojected drift is far larger;
- a parallelogram four-bar with a third crank (one redundant condition) against the 1-DOF
  Lagrange equation of the crank angle integrated by scipy, and a general crank-rocker
  four-bar (large coupler and rocker rotations) against its own;
- conditions that are all linear give the numbers of the linear path
  (sdsm.assembly.constraints.eliminate, the reduced ODE through sdsm's own kernel);
- conditions not met at the start, and a singular configuration reached during the run.
"""
import numpy as np
import pytest
import scipy.integrate
from scipy.special import ellipk

from sdsm.assembly.nonlinear import (
    HubPoint, LinearCondition, LinearForces, PlanarBody, Revolute, planar_system,
)
from sdsm.case.schema import Solver
from sdsm.errors import BuildError, PhysicsError
from sdsm.solve import integrators
from sdsm.solve.dae import Factor, ProjectedRK45, align
from sdsm.solve.integrate import run_system

G = 9.81


def _solver(end, step, rtol=1e-10, **kw):
    return Solver(end_time=end, output_step=step, method="dae_RK45", rtol=rtol,
                  atol=rtol * 1e-2, **kw)


def _pendulum(L=1.0, m=2.0):
    bar = PlanarBody("bar", m, m * L * L / 12, {"pivot": (-L / 2, 0.0)})
    pin = Revolute("pin", ("bar", "pivot"), ("ground", (0.0, 0.0)))
    return planar_system([bar], [pin], gravity=(0.0, -G))


def test_dae_RK45_is_registered():
    assert integrators.registry()["dae_RK45"].reference is ProjectedRK45


# --------------------------------------------------------------------------- pendulum
@pytest.mark.parametrize("rtol", [1e-8, 1e-10])
def test_pendulum_released_at_90_degrees_has_the_exact_period(rtol):
    """A uniform bar (L = 1 m, m = 2 kg) pinned at one end, released from rest horizontal.
    ``omega_0^2 = m g (L/2) / (m L^2 / 3) = 3 g / (2 L)`` and the period of release from 90
    degrees is ``T = 4 K(k^2 = sin^2 45 deg) / omega_0``. After exactly ``T`` the bar is back
    at rest horizontal; the period error is ``theta'(T) / theta''(0)`` (``theta''(0) = -omega_0^2``).
    The energy stays within 10 ``rtol`` of ``m g L`` and the conditions within 1e-9 m."""
    L, m = 1.0, 2.0
    system = _pendulum(L, m)
    w0 = np.sqrt(3 * G / (2 * L))
    T = 4 * ellipk(0.5) / w0
    res = run_system(system, _solver(T, T / 8, rtol), [L / 2, 0.0, 0.0], np.zeros(3))
    theta, rate = res.q[:, 2], res.qd[:, 2]
    assert abs(rate[-1]) / w0 ** 2 / T < 1e-8  # period error, relative
    assert abs(theta[-1]) < 1e-8
    # at T/2 it is at rest at the other side, at T/4 and 3T/4 hanging straight down
    assert abs(theta[4] + np.pi) < 1e-8 and abs(rate[4]) < 1e-8 * w0
    np.testing.assert_allclose(theta[[2, 6]], -np.pi / 2, rtol=0, atol=1e-8)
    # at the bottom the pivot carries the weight plus the centripetal force, 2.5 m g
    # (omega^2 = 2 m g d / I_O, m d omega^2 = 1.5 m g); the force on the bar is -lam
    np.testing.assert_allclose(-res.lam[2], [0.0, 2.5 * m * G], rtol=0, atol=1e-6)
    drift = np.abs(res.energy - res.energy[0]).max() / (m * G * L)
    assert drift <= 10 * rtol, drift
    assert res.residual.max() < 1e-9 and res.stats["residual_max"] < 1e-9
    assert res.stats["rank"] == 2 and res.stats["n_independent"] == 1


def test_the_conditions_hold_to_1e_9_over_ten_thousand_steps():
    """10^4 steps at rtol 1e-6 (about 40 steps a swing, some 250 swings): the drift a step
    leaves before the projection is far above 1e-9 m, the residual after it below 1e-12 m,
    at every step."""
    system = _pendulum()
    settings = _solver(1e6, 1.0, rtol=1e-6)
    it = ProjectedRK45(system, settings, 0.0, np.array([0.5, 0, 0, 0, 0, 0.0]), 1e6)
    worst = 0.0
    for _ in range(10_000):
        assert it.step() is None
        worst = max(worst, np.abs(system.conditions(it.y[:3], it.t)).max())
    assert it.nsteps == 10_000 and it.t > 200 * 1.93
    assert worst < 1e-12 and it.statistics()["drift_max"] > 1e-8


def test_the_null_space_basis_is_continuous_along_the_motion():
    """The rule of sdsm.solve.dae.align: from step to step the basis turns by a small angle,
    never flips, through a whole swing; the QR decomposition alone gives either sign."""
    system = _pendulum()
    it = ProjectedRK45(system, _solver(2.0, 0.1, rtol=1e-6), 0.0,
                       np.array([0.5, 0, 0, 0, 0, 0.0]), 2.0)
    previous = it.watch.N
    raw_signs = set()
    while it.status == "running":
        it.step()
        N = it.watch.N
        assert float(N[:, 0] @ previous[:, 0]) > 0.99
        raw = Factor.of(system.jacobian(it.y[:3], it.t)).null
        raw_signs.add(np.sign(raw[:, 0] @ N[:, 0]))
        previous = N
    np.testing.assert_allclose(align(-N, N), N, atol=1e-15)


# --------------------------------------------------------------------------- linkages
def _parallelogram(cranks=3, a=0.4, b=0.6, masses=(1.0, 1.5, 2.0), coupler=3.0, phi0=-np.pi / 6):
    """``cranks`` cranks of length ``a`` pinned to the ground at ``x = 0, b, 2b`` and to a
    coupler at its points ``-b, 0, +b`` (two cranks: ground at ``0, b``, coupler points
    ``-b/2, +b/2``); every crank at angle ``phi0``, the coupler level."""
    xs = [0.0, b, 2 * b][:cranks] if cranks == 3 else [0.0, b]
    offsets = [x - np.mean(xs) for x in xs]
    bodies, joints, q = [], [], []
    for i, (x, mass) in enumerate(zip(xs, masses)):
        bodies.append(PlanarBody(f"crank{i}", mass, mass * a * a / 12,
                                 {"base": (-a / 2, 0.0), "tip": (a / 2, 0.0)}))
        joints.append(Revolute(f"ground{i}", (f"crank{i}", "base"), ("ground", (x, 0.0))))
        q += [x + a / 2 * np.cos(phi0), a / 2 * np.sin(phi0), phi0]
    bodies.append(PlanarBody("coupler", coupler, coupler * (2 * b) ** 2 / 12,
                             {f"p{i}": (o, 0.0) for i, o in enumerate(offsets)}))
    for i in range(len(xs)):
        joints.append(Revolute(f"pin{i}", (f"crank{i}", "tip"), ("coupler", f"p{i}")))
    q += [np.mean(xs) + a * np.cos(phi0), a * np.sin(phi0), 0.0]
    return planar_system(bodies, joints, gravity=(0.0, -G)), np.array(q)


def _lagrange(a, masses, coupler, phi0, times):
    """The crank angle of the parallelogram from its 1-DOF Lagrange equation: cranks rotate
    together by ``phi`` and the coupler translates on a circle of radius ``a``,
    ``(sum m_i a^2 / 3 + m_c a^2) phi'' = -g a (sum m_i / 2 + m_c) cos phi``."""
    inertia = sum(masses) * a * a / 3 + coupler * a * a
    moment = G * a * (sum(masses) / 2 + coupler)
    sol = scipy.integrate.solve_ivp(lambda t, y: [y[1], -moment / inertia * np.cos(y[0])],
                                    (times[0], times[-1]), [phi0, 0.0], method="DOP853",
                                    rtol=1e-13, atol=1e-14, t_eval=times)
    return sol.y[0], sol.y[1]


def test_parallelogram_with_a_redundant_crank_follows_its_lagrange_equation():
    """Three equal cranks make twelve conditions of rank eleven on twelve coordinates: one
    degree of freedom, one redundant condition (the classical example of the null-space
    literature; without the third crank the linkage could fold into an anti-parallelogram at
    the aligned position). Released at rest at -30 degrees it swings to -150 degrees and back,
    never reaching the aligned (singular) positions; every crank angle and the coupler's
    position and angle against the Lagrange solution to 1e-7."""
    a, b, masses, coupler, phi0 = 0.4, 0.6, (1.0, 1.5, 2.0), 3.0, -np.pi / 6
    system, q0 = _parallelogram(3, a, b, masses, coupler, phi0)
    assert np.linalg.matrix_rank(system.jacobian(q0, 0.0)) == 11 == system.m - 1
    res = run_system(system, _solver(2.0, 0.05), q0, np.zeros(12))
    phi, rate = _lagrange(a, masses, coupler, phi0, res.time)
    assert phi.min() < -2.5  # it swings through the bottom (-pi/2) to the far side
    for i in range(3):
        np.testing.assert_allclose(res.q[:, 3 * i + 2], phi, rtol=0, atol=1e-7)
        np.testing.assert_allclose(res.qd[:, 3 * i + 2], rate, rtol=0, atol=1e-6)
    np.testing.assert_allclose(res.q[:, 9], b + a * np.cos(phi), rtol=0, atol=1e-7)
    np.testing.assert_allclose(res.q[:, 10], a * np.sin(phi), rtol=0, atol=1e-7)
    np.testing.assert_allclose(res.q[:, 11], 0.0, rtol=0, atol=1e-9)
    assert res.stats["rank"] == 11 and res.stats["n_independent"] == 1
    assert res.residual.max() < 1e-9
    # the reactions balance every body: M q'' = Q - J^T lam at each output
    for k in range(0, res.time.size, 10):
        J = system.jacobian(res.q[k], res.time[k])
        Q = system.applied(res.time[k], res.q[k], res.qd[k])
        np.testing.assert_allclose(system.M @ res.qdd[k], Q - J.T @ res.lam[k], atol=1e-8)


class _FourBar:
    """The crank-rocker four-bar in its one coordinate, the crank angle ``phi``: ground pivots
    at 0 and ``d``, crank ``a``, coupler ``b``, rocker ``c`` (uniform bars, masses ``m``), the
    loop ``a e^{i phi} + b e^{i t3} - c e^{i t4} - d = 0`` closed in the open branch; the
    derivatives of ``t3, t4`` with respect to ``phi`` from the loop differentiated once and
    twice (2 x 2 real systems)."""

    def __init__(self, a=0.2, b=0.6, c=0.45, d=0.5, m=(1.0, 2.0, 1.5)):
        self.a, self.b, self.c, self.d, self.m = a, b, c, d, m
        self.I = [mk * L * L / 12 for mk, L in zip(m, (a, b, c))]

    def angles(self, phi):
        a, b, c, d = self.a, self.b, self.c, self.d
        A = a * np.exp(1j * phi)
        D = d - A
        cos_alpha = (b * b + abs(D) ** 2 - c * c) / (2 * b * abs(D))
        t3 = np.angle(D) + np.arccos(cos_alpha)
        B = A + b * np.exp(1j * t3)
        return np.array([phi, t3, np.angle(B - d)])

    def rates(self, t):
        """``t' = dt/dphi`` and ``t'' = d2t/dphi2`` of the three angles."""
        e = np.exp(1j * t)
        L = np.array([self.a, self.b, -self.c])  # loop: sum L_k e^{i t_k} = d
        # sum i L e t' = 0 and sum (i L e t'' - L e t'^2) = 0, t_1' = 1, t_1'' = 0
        K = np.array([[(1j * L[k] * e[k]).real for k in (1, 2)],
                      [(1j * L[k] * e[k]).imag for k in (1, 2)]])
        r = -(1j * L[0] * e[0])
        t1 = np.concatenate([[1.0], np.linalg.solve(K, [r.real, r.imag])])
        r = np.sum(L * e * t1 ** 2)
        t2 = np.concatenate([[0.0], np.linalg.solve(K, [r.real, r.imag])])
        return t1, t2

    def centres(self, t, t1, t2):
        """Centres ``r_k``, ``dr_k/dphi``, ``d2r_k/dphi2`` (complex) of crank, coupler, rocker."""
        a, b, c, d = self.a, self.b, self.c, self.d
        e = np.exp(1j * t)
        r = np.array([a / 2 * e[0], a * e[0] + b / 2 * e[1], d + c / 2 * e[2]])
        lever = [[a / 2, 0, 0], [a, b / 2, 0], [0, 0, c / 2]]
        r1 = np.array([sum(1j * lever[k][j] * e[j] * t1[j] for j in range(3))
                       for k in range(3)])
        r2 = np.array([sum(lever[k][j] * e[j] * (1j * t2[j] - t1[j] ** 2) for j in range(3))
                       for k in range(3)])
        return r, r1, r2

    def rhs(self, _, y):
        """Lagrange's equation ``d/dt dT/dphi' - dT/dphi = Q``: ``mu(phi) phi'' +
        phi'^2 sum (m r'.r'' + I t' t'') = -g sum m Im r'``, ``mu = sum m |r'|^2 + I t'^2``."""
        phi, w = y
        t = self.angles(phi)
        t1, t2 = self.rates(t)
        _, r1, r2 = self.centres(t, t1, t2)
        m, I = np.array(self.m), np.array(self.I)
        mu = np.sum(m * abs(r1) ** 2 + I * t1 ** 2)
        coriolis = np.sum(m * (r1.conj() * r2).real + I * t1 * t2)
        force = -G * np.sum(m * r1.imag)
        return [w, (force - coriolis * w * w) / mu]

    def system(self):
        a, b, c, d = self.a, self.b, self.c, self.d
        bodies = [PlanarBody(name, mk, Ik, {"p": (-L / 2, 0.0), "q": (L / 2, 0.0)})
                  for name, mk, Ik, L in zip(("crank", "coupler", "rocker"), self.m, self.I,
                                             (a, b, c))]
        joints = [Revolute("O2", ("crank", "p"), ("ground", (0.0, 0.0))),
                  Revolute("A", ("crank", "q"), ("coupler", "p")),
                  Revolute("B", ("coupler", "q"), ("rocker", "q")),
                  Revolute("O4", ("rocker", "p"), ("ground", (d, 0.0)))]
        return planar_system(bodies, joints, gravity=(0.0, -G))

    def state(self, phi, w):
        """``(q, q')`` of the three bodies at crank angle ``phi`` and rate ``w``."""
        t = self.angles(phi)
        t1, t2 = self.rates(t)
        r, r1, _ = self.centres(t, t1, t2)
        q = np.ravel([[r[k].real, r[k].imag, t[k]] for k in range(3)])
        qd = np.ravel([[r1[k].real * w, r1[k].imag * w, t1[k] * w] for k in range(3)])
        return q, qd


def test_crank_rocker_four_bar_follows_its_lagrange_equation():
    """A Grashof crank-rocker (crank 0.2 m, coupler 0.6 m, rocker 0.45 m, ground 0.5 m;
    nine coordinates, eight conditions, one degree of freedom) started with the crank at 0 and
    8 rad/s: under gravity the crank turns full circles while the coupler and rocker swing
    with large, nonlinear angles. Against the crank-angle equation integrated by scipy's
    DOP853 at rtol 1e-13 (closed-form loop closure, no multipliers): the three angles to
    1e-8 rad and the crank rate to 1e-7 rad/s (measured: 2e-10 and 2e-9 at rtol 1e-10)."""
    fb = _FourBar()
    system = fb.system()
    q0, qd0 = fb.state(0.0, 8.0)
    assert np.abs(system.conditions(q0, 0.0)).max() < 1e-14
    res = run_system(system, _solver(1.0, 0.05), q0, qd0)
    ref = scipy.integrate.solve_ivp(fb.rhs, (0.0, 1.0), [0.0, 8.0], method="DOP853",
                                    rtol=1e-13, atol=1e-14, t_eval=res.time)
    angles = np.array([fb.angles(phi) for phi in ref.y[0]])
    assert ref.y[0, -1] > 2 * np.pi  # at least one full turn of the crank
    assert np.ptp(angles[:, 2]) > 0.5  # the rocker swings through a large angle
    np.testing.assert_allclose(res.q[:, [2, 5, 8]], angles, rtol=0, atol=1e-8)
    np.testing.assert_allclose(res.qd[:, 2], ref.y[1], rtol=0, atol=1e-7)
    assert res.stats["rank"] == 8 and res.stats["n_independent"] == 1
    assert res.residual.max() < 1e-9


class _SpinUp:
    """``phi = w0 t + alpha t^2 / 2`` as a law's rows ``phi, phi', phi''``."""

    def __init__(self, w0, alpha):
        self.w0, self.alpha = w0, alpha

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        return np.array([self.w0 * t + 0.5 * self.alpha * t * t, self.w0 + self.alpha * t,
                         np.full_like(t, self.alpha)])


def test_a_bar_hung_from_a_spinning_hub_follows_its_equation():
    """A rheonomic condition: the bar (L = 1 m, m = 2 kg) pinned at its end to a point of a
    hub of radius 0.3 m spun up from 2 rad/s at 1.5 rad/s^2 (HubPoint). The hub point
    ``p(t)`` moves the pivot; the bar angle obeys ``(I + m d^2) theta'' = m d Re(i
    e^{-i theta} p'') - m g d cos theta`` (d = L/2). Against it integrated by scipy's DOP853
    at rtol 1e-13: theta to 1e-8 rad over 2 s, the pivot on the hub point to 2e-12 m (the
    projection holds each component to 1e-12 m)."""
    L, m, R = 1.0, 2.0, 0.3
    hub = HubPoint((0.0, 0.0), R, _SpinUp(2.0, 1.5))
    bar = PlanarBody("bar", m, m * L * L / 12, {"pivot": (-L / 2, 0.0)})
    system = planar_system([bar], [Revolute("hub", ("bar", "pivot"), ("ground", hub))],
                           gravity=(0.0, -G))
    d, I = L / 2, m * L * L / 12
    p0, v0, _ = hub.motion(0.0)
    theta0 = -np.pi / 2
    q0 = np.array([p0.real, p0.imag - d, theta0])
    qd0 = np.array([v0.real, v0.imag, 0.0])
    res = run_system(system, _solver(2.0, 0.05), q0, qd0)

    def rhs(t, y):
        a = hub.motion(t)[2]
        return [y[1], (m * d * (1j * np.exp(-1j * y[0]) * a).real
                       - m * G * d * np.cos(y[0])) / (I + m * d * d)]

    ref = scipy.integrate.solve_ivp(rhs, (0.0, 2.0), [theta0, 0.0], method="DOP853",
                                    rtol=1e-13, atol=1e-14, t_eval=res.time)
    assert np.ptp(ref.y[0]) > 1.0  # the hub drives a large swing
    np.testing.assert_allclose(res.q[:, 2], ref.y[0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(res.qd[:, 2], ref.y[1], rtol=0, atol=1e-7)
    pivots = [system.point(q, "bar", "pivot") for q in res.q]
    hubs = [hub.motion(t)[0] for t in res.time]
    np.testing.assert_allclose([complex(*p) for p in pivots], hubs, rtol=0, atol=2e-12)


# --------------------------------------------------------------------------- linear path
def test_linear_conditions_give_the_numbers_of_the_linear_path():
    """Two planar bodies on springs along their coordinates (2 kg, 0.1 kg m^2 and 3 kg,
    0.2 kg m^2; 100 to 500 N/m, 5 and 8 N m/rad), a constant load, and two linear conditions
    ``x_a - x_b = 0`` and ``theta_a + theta_b = 0``. The linear path eliminates them
    (sdsm.assembly.constraints.eliminate: ``Q = T z``) and integrates the reduced ODE by
    scipy's DOP853 through sdsm.assembly.model.first_order of a Model built on those
    matrices; the DAE path integrates all six coordinates with the projection. Same numbers
    to 1e-9."""
    from sdsm.assembly.constraints import eliminate
    from sdsm.assembly.model import Model, Stack, first_order

    bodies = [PlanarBody("a", 2.0, 0.1), PlanarBody("b", 3.0, 0.2)]
    K = np.diag([100.0, 200.0, 5.0, 300.0, 500.0, 8.0])
    F = np.array([1.0, -2.0, 0.1, 0.0, 3.0, 0.0])
    A = np.array([[1.0, 0, 0, -1, 0, 0], [0, 0, 1, 0, 0, 1]])
    system = planar_system(bodies, [], linear=[LinearCondition("tie", A, np.zeros(2))],
                           forces=LinearForces(K, np.zeros((6, 6)), F))
    q0 = np.array([0.02, 0.01, 0.05, 0.02, -0.03, -0.05])
    res = run_system(system, _solver(1.0, 0.01, rtol=1e-11), q0, np.zeros(6))

    red = eliminate(A, np.zeros((2, 0)))
    T = red.T
    nz = T.shape[1]
    empty = np.zeros((0, nz, nz))

    def stack(X):
        return Stack(T.T @ X @ T, empty, np.zeros((nz, 0)), np.zeros((0, nz, 0)))

    model = Model(name="linear", labels=tuple(system.labels), reduction=red, M=stack(system.M),
                  G=stack(np.zeros((6, 6))), K=stack(K), F0=T.T @ F, F=np.zeros((0, nz)),
                  coefficient_fns=(), prescribed=(), components=(), bodies=(), t_span=(0, 1))
    fun, jac = first_order(model)
    sol = scipy.integrate.solve_ivp(fun, (0, 1), np.concatenate([T.T @ q0, np.zeros(nz)]),
                                    method="DOP853", rtol=1e-13, atol=1e-15, t_eval=res.time)
    np.testing.assert_allclose(res.q, sol.y[:nz].T @ T.T, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.qd, sol.y[nz:].T @ T.T, rtol=0, atol=1e-8)
    assert np.abs(res.q).max() > 0.01  # it moved
    # the same integrator on the eliminated model (no conditions: plain Dormand-Prince)
    it = integrators.create(model, _solver(1.0, 0.01, rtol=1e-11), 0.0,
                            np.concatenate([T.T @ q0, np.zeros(nz)]), 1.0)
    while it.status == "running":
        it.step()
    np.testing.assert_allclose(T @ it.y[:nz], res.q[-1], rtol=0, atol=1e-9)


# --------------------------------------------------------------------------- bad input
def test_conditions_not_met_at_the_start_name_the_joints_and_the_residual():
    system, q0 = _parallelogram(3)
    q0[9] += 0.01  # coupler 1 cm to the right: its three pins are off
    with pytest.raises(BuildError) as err:
        run_system(system, _solver(1.0, 0.1), q0, np.zeros(12))
    msg = str(err.value)
    assert "\n" not in msg and "cannot be satisfied at the start" in msg
    for name in ("pin0", "pin1", "pin2"):
        assert f"{name} (residual 0.01 m)" in msg
    assert "ground0" not in msg


def test_a_singular_configuration_stops_the_run_with_its_time_and_bodies():
    """Two cranks only: released at +30 degrees the parallelogram falls through the aligned
    position (cranks along the coupler, the conditions lose rank) at the time the Lagrange
    equation gives for phi = 0."""
    a, b, masses, coupler = 0.4, 0.6, (1.0, 1.5), 3.0
    system, q0 = _parallelogram(2, a, b, masses, coupler, phi0=np.pi / 6)
    times = np.linspace(0.0, 1.0, 20001)
    phi, _ = _lagrange(a, masses, coupler, np.pi / 6, times)
    t_cross = times[np.nonzero(phi < 0)[0][0]]
    with pytest.raises(PhysicsError) as err:
        run_system(system, _solver(1.0, 0.05), q0, np.zeros(9))
    exc = err.value
    assert "\n" not in str(exc) and "singular configuration" in str(exc)
    assert abs(exc.time - t_cross) < 1e-4
    assert set(exc.bodies) == {"crank0", "crank1", "coupler"}
