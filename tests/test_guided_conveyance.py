"""A rigid conveyance between two guide ropes (GitHub issue 13, item 6): frozen frequencies
against the exact solution from the string spans' dynamic stiffness
(:mod:`sdsm.reference.guided`), joined rigidly in either layout or through shoes, with equal and
different guide tensions; the two ways of writing a rigid guide joint give one model."""
import functools
import re
from pathlib import Path

import numpy as np
import pytest

import sdsm
from sdsm.errors import BuildError
from sdsm.reference.guided import GuideRope, HungRope, guided_conveyance_frequencies

CASES = Path(__file__).resolve().parents[1] / "cases"
MASS, INERTIA, RHO, DEPTH = 8000.0, 2.0e4, 4.0, 60.0
ABOVE = (10.2, 13.8)  # upper span lengths of guide ropes A and B [m]
HOIST = dict(length=12.0, tension=8.5e4, linear_density=5.0, offset=-2.0)
COUNT, TOL = 8, 1e-6

GEOMETRIES = {  # (tension A, tension B [N], axial offsets of guide points A, B [m])
    "equal": (1.0e5, 1.0e5, -1.8, 1.8),
    "tension_difference": (1.0e5, 1.2e5, -1.8, 1.8),
    "points_0.9": (1.0e5, 1.2e5, -0.9, 0.9),
}


def conveyance(layout, tension_a, tension_b, offset_a, offset_b, *, shoe=None, hoist=False,
               trials=None):
    """The conveyance on guide ropes A and B (constant tension, stationary material, fixed at
    the shaft's top and bottom, 60 m apart). ``layout``: ``split`` (the spans' ends joined to
    each other, the upper end joined to the conveyance point: the layout of
    cases/mine_conveyance.yaml), ``both`` (both span ends joined to the point) or ``shoe`` (the
    split rope on a lateral spring of stiffness ``shoe`` [N/m]); ``hoist``: a hoisting rope
    hung at the hitch."""
    tr = "" if trials is None else f", trials: {trials}"
    comps = [f"  - {{id: conv, type: rigid_body, mass: {MASS}, inertia: {INERTIA}, points: "
             f"{{a: [-0.9, {offset_a}], b: [0.9, {offset_b}], hitch: [0.0, {HOIST['offset']}]}}}}"]
    itfs = []
    for g, tension, above in (("a", tension_a, ABOVE[0]), ("b", tension_b, ABOVE[1])):
        for span, length, orientation in ((f"{g}_up", above, "down"),
                                          (f"{g}_lo", DEPTH - above, "up")):
            comps.append(f"  - {{id: {span}, type: string, length: {length}, material_speed: "
                         f"zero, linear_density: {RHO}, tension: {{type: constant, value: "
                         f"{tension}}}, orientation: {orientation}{tr}}}")
            itfs.append(f"  - {{type: fixed, point: {span}.start}}")
        if layout == "shoe":
            comps.append(f"  - {{id: shoe_{g}, type: spring, stiffness: {shoe}, direction: "
                         f"lateral, ends: [conv.{g}, {g}_up.end]}}")
            itfs.append(f"  - {{type: join, points: [{g}_up.end, {g}_lo.end]}}")
        elif layout == "split":
            itfs.append(f"  - {{type: join, points: [{g}_up.end, {g}_lo.end]}}")
            itfs.append(f"  - {{type: join, points: [{g}_up.end, conv.{g}]}}")
        else:
            itfs.append(f"  - {{type: join, points: [{g}_up.end, conv.{g}]}}")
            itfs.append(f"  - {{type: join, points: [{g}_lo.end, conv.{g}]}}")
    if hoist:
        comps.append(f"  - {{id: hoist, type: string, length: {HOIST['length']}, linear_density: "
                     f"{HOIST['linear_density']}, tension: {{type: constant, value: "
                     f"{HOIST['tension']}}}, orientation: down{tr}}}")
        itfs += ["  - {type: fixed, point: hoist.start}",
                 "  - {type: join, points: [hoist.end, conv.hitch], directions: [lateral]}"]
    return sdsm.case_from_text(
        "name: guided\ngravity: 9.81\ncomponents:\n" + "\n".join(comps) + "\ninterfaces:\n"
        + "\n".join(itfs) + f"\nsolver: {{end_time: 1.0, output_step: 0.1}}\nmodes: {{count: {COUNT}}}\n")


def exact(tension_a, tension_b, offset_a, offset_b, *, shoe=None, hoist=False):
    return _exact(tension_a, tension_b, offset_a, offset_b, shoe, hoist).copy()


@functools.lru_cache(maxsize=None)
def _exact(tension_a, tension_b, offset_a, offset_b, shoe, hoist):
    """The exact frequencies, computed once per geometry (several tests share a geometry)."""
    guides = [GuideRope(offset_a, ABOVE[0], DEPTH - ABOVE[0], tension_a, RHO, shoe),
              GuideRope(offset_b, ABOVE[1], DEPTH - ABOVE[1], tension_b, RHO, shoe)]
    hung = [HungRope(HOIST["offset"], HOIST["length"], HOIST["tension"],
                     HOIST["linear_density"])] if hoist else []
    return guided_conveyance_frequencies(mass=MASS, inertia=INERTIA, guides=guides, hung=hung,
                                         count=COUNT, omega_max=60.0)


def frozen(case):
    return sdsm.modes(sdsm.build(case), transport="frozen").omega


@pytest.mark.parametrize("layout", ["split", "both", "shoe"])
@pytest.mark.parametrize("geometry", GEOMETRIES)
def test_frozen_frequencies_match_the_exact_guided_conveyance(geometry, layout):
    """The first 8 frequencies (the conveyance's lateral and rotation modes and the guide spans'
    modes up to 35 rad/s) at the default 10 trials per span, relative tolerance 1e-6. Measured:
    rigid joins, either layout, <= 2.2e-11; shoes (2e5 N/m) <= 5.7e-9 (5.0e-11 at 20 trials).
    Counting the guide ropes' pull on the body as a hung rope's would make the ``split``
    layout's first frequency 18 % low at the 20 % tension difference and 81 % low with guide
    points at +-0.9 m."""
    args = GEOMETRIES[geometry]
    shoe = 2.0e5 if layout == "shoe" else None
    omega = frozen(conveyance(layout, *args, shoe=shoe))
    ref = exact(*args, shoe=shoe)
    np.testing.assert_allclose(omega, ref, rtol=TOL, atol=0.0)


def test_the_reference_has_the_two_body_modes_first():
    """The exact solution is the conveyance's, not the fixed ropes': the first two frequencies
    (1.68 and 1.91 rad/s at the tension difference) lie far below the guide spans' own first
    frequencies (pi / l sqrt(T / rho): 3.2 rad/s for the 49.8 m span, 10.3 for 46.2 m at
    1.2e5 N), and with equal tensions the body frequencies are those of the rigid body on the
    two ropes' static stiffnesses T (1/a + 1/b) to within 3 % (the ropes' mass lowers them)."""
    ref = exact(*GEOMETRIES["tension_difference"])
    assert ref[:2] == pytest.approx([1.68061022, 1.91131168], rel=1e-8)
    k = [1.0e5 * (1.0 / a + 1.0 / (DEPTH - a)) for a in ABOVE]
    e = (-1.8, 1.8)
    K = np.array([[sum(k), -sum(ki * ei for ki, ei in zip(k, e))],
                  [-sum(ki * ei for ki, ei in zip(k, e)), sum(ki * ei**2 for ki, ei in zip(k, e))]])
    static = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(np.diag([MASS, INERTIA]), K)).real))
    equal = exact(*GEOMETRIES["equal"])
    assert np.all(equal[:2] < static) and np.all(equal[:2] > 0.97 * static)


@pytest.mark.parametrize("layout", ["split", "both"])
def test_a_rope_hung_on_the_conveyance_keeps_its_pendulum_stiffness(layout):
    """A hoisting rope hung at the hitch 2 m above the centre (8.5e4 N) does pull the
    conveyance up: its pendulum stiffness 2 m * 8.5e4 N stays, the guide ropes' pulls do not
    enter (tolerance 1e-6; measured 6.7e-11). Without the hoisting rope's pendulum term the
    second frequency would be 35 % low."""
    args = GEOMETRIES["tension_difference"]
    omega = frozen(conveyance(layout, *args, hoist=True))
    ref = exact(*args, hoist=True)
    np.testing.assert_allclose(omega, ref, rtol=TOL, atol=0.0)


def _both_ends_joined(text: str) -> str:
    """The shipped tension-difference case with each guide rope's lower span joined to the
    conveyance point instead of to the upper span's end."""
    out = text
    for g, point in (("a", "top_shoe"), ("b", "bottom_shoe")):
        old = (f"  - {{type: join, id: split_{g}, points: [guide_{g}_upper.end, "
               f"guide_{g}_lower.end]}}\n")
        assert old in out
        out = out.replace(old, f"  - {{type: join, id: low_{g}, points: [guide_{g}_lower.end, "
                               f"conv.{point}], directions: [lateral]}}\n")
    return out


def test_the_shipped_tension_difference_case_is_the_same_model_in_both_layouts():
    """cases/mine_conveyance_tension_difference.yaml (gravity tensions, a hoisting rope, 20 %
    more tension on guide B, rigid joins): its frozen frequencies at the start and at 6 s
    (moving, mid trip) are the same, to 1e-9, whichever way the guide joints are written.
    Counting the guide ropes' pull as a hung rope's would give the shipped layout a second
    frequency of 3.363 instead of 3.606 rad/s at the start (6.7 % low)."""
    text = (CASES / "mine_conveyance_tension_difference.yaml").read_text(encoding="utf-8")
    shipped = sdsm.build(sdsm.case_from_text(text))
    both = sdsm.build(sdsm.case_from_text(_both_ends_joined(text)))
    for at in (0.0, 6.0):
        a = sdsm.modes(shipped, at=at, transport="frozen").omega
        b = sdsm.modes(both, at=at, transport="frozen").omega
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=0.0)
    assert sdsm.modes(shipped, transport="frozen").omega[1] == pytest.approx(3.60597046, rel=1e-7)


def test_the_shipped_trip_is_the_same_in_both_layouts():
    """The first 3 s of the shipped tension-difference trip (the descent starts at 1 s): the
    conveyance's lateral displacement and rotation in the two layouts agree to 1e-9 of their
    peaks (measured 1.8e-13 over 3 s, 7e-13 over 6 s; peaks 1.2e-4 m and 1.3e-4 rad, reached
    by 3 s): the moving spans' transport terms
    are the same too, not only the frozen stiffness (the false pendulum of the guide ropes'
    pull would make the rotations differ by 47 % of the peak, the lateral displacements by
    7.8 %)."""
    text = (CASES / "mine_conveyance_tension_difference.yaml").read_text(encoding="utf-8")
    text = text.replace("end_time: 12.0", "end_time: 3.0")
    runs = [sdsm.run(sdsm.build(sdsm.case_from_text(t))).bodies()["conv"]
            for t in (text, _both_ends_joined(text))]
    for direction in ("lateral", "rotation"):
        a, b = (r[direction]["displacement"] for r in runs)
        peak = np.abs(a).max()
        assert peak > 1e-5
        assert np.abs(a - b).max() < 1e-9 * peak, direction


def test_guide_points_close_to_the_centre_give_one_model():
    """The shipped tension-difference case with the guide points 0.9 m above and below the
    centre (the guide spans shortened or lengthened by 0.9 m to match): the same frozen
    frequencies in both layouts, to 1e-9 (the false pendulum of the guide ropes' pull would
    make the shipped layout's first frequency 1.8915 instead of 1.8995 rad/s, the second
    4.2 % low)."""
    text = (CASES / "mine_conveyance_tension_difference.yaml").read_text(encoding="utf-8")
    text = text.replace("top_shoe: [-0.9, -1.8], bottom_shoe: [0.9, 1.8]",
                        "top_shoe: [-0.9, -0.9], bottom_shoe: [0.9, 0.9]")
    text = text.replace("offset: 10.2,", "offset: 11.1,").replace("offset: 49.8,", "offset: 48.9,")
    text = text.replace("offset: 13.8,", "offset: 12.9,").replace("offset: 46.2,", "offset: 47.1,")
    a = sdsm.modes(sdsm.build(sdsm.case_from_text(text)), transport="frozen").omega
    b = sdsm.modes(sdsm.build(sdsm.case_from_text(_both_ends_joined(text))),
                   transport="frozen").omega
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=0.0)


@pytest.mark.parametrize("layout", ["split", "both"])
@pytest.mark.parametrize("trip, message", [
    (("distance: 50.0", "end_time: 22.0", None),
     r"^components\.guide_b_lower\.length: conveyance 'conv' leaves its guiding rope "
     r"'guide_b_upper' \+ 'guide_b_lower' at t = 18\.1636 s: its point 'conv\.bottom_shoe' "
     r"reaches 63\.8 m along the rope from 'guide_b_upper\.start' at t = 21\.175 s, outside "
     r"the rope's extent \[0, 60\] m \(shorten the trip or lengthen the rope\)$"),
    (("distance: -20.0", "end_time: 12.0", "offset: 30.0, terms: [{law: travel}]}"),
     r"^components\.guide_a_upper\.length: conveyance 'conv' leaves its guiding rope "
     r"'guide_a_upper' \+ 'guide_a_lower' at t = 6\.15 s: its point 'conv\.top_shoe' reaches "
     r"-9\.8 m along the rope"),
])
def test_a_guide_point_outside_its_rope_is_one_line_naming_the_span_in_both_layouts(
        layout, trip, message):
    """A trip that takes a guide point beyond the bottom (50 m down) or above the top (20 m up
    from 10.2 m below the top anchor) of its guide rope: a one-line build error keyed on the
    span that runs out, the same whichever way the rigid guide joint is written (both span
    ends joined to the conveyance point are one rope, as the spans joined to each other)."""
    distance, end_time, hoist = trip
    text = (CASES / "mine_conveyance_tension_difference.yaml").read_text(encoding="utf-8")
    text = text.replace("distance: 20.0", distance).replace("end_time: 12.0", end_time)
    if hoist is not None:
        text = text.replace("offset: 10.0, terms: [{law: travel}]}", hoist)
    if layout == "both":
        text = _both_ends_joined(text)
    with pytest.raises(BuildError) as info:
        sdsm.build(sdsm.case_from_text(text))
    assert "\n" not in str(info.value)
    assert re.match(message, str(info.value)), str(info.value)


def _finite_difference(tension_a, tension_b, offset_a, offset_b, segments):
    """Frequencies of the rigid-joined conveyance with every guide span a chain of
    ``segments`` equal string segments (lumped masses): independent of the dynamic stiffness,
    second order in the segment length."""
    import scipy.linalg

    spans = [(offset_a, tension_a, ABOVE[0]), (offset_a, tension_a, DEPTH - ABOVE[0]),
             (offset_b, tension_b, ABOVE[1]), (offset_b, tension_b, DEPTH - ABOVE[1])]
    n = 2 + len(spans) * (segments - 1)
    M, K = np.zeros((n, n)), np.zeros((n, n))
    M[0, 0], M[1, 1] = MASS, INERTIA
    for s, (e, tension, length) in enumerate(spans):
        h = length / segments
        first = 2 + s * (segments - 1)
        # node 0 at the guide point (u - e theta), nodes 1..segments-1 inside, the last fixed
        nodes = [({0: 1.0, 1: -e})] + [{first + k: 1.0} for k in range(segments - 1)] + [{}]
        for k in range(segments):
            d = dict(nodes[k + 1])
            for i, c in nodes[k].items():
                d[i] = d.get(i, 0.0) - c
            for i, ci in d.items():
                for j, cj in d.items():
                    K[i, j] += tension / h * ci * cj
        for k, node in enumerate(nodes[:-1]):
            for i, ci in node.items():
                for j, cj in node.items():
                    M[i, j] += RHO * h * (0.5 if k == 0 else 1.0) * ci * cj
    return np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True, subset_by_index=[0, COUNT - 1]))


def test_the_reference_matches_a_fine_finite_difference_chain():
    """Independent check of :mod:`sdsm.reference.guided`: the guide spans as chains of 100 and
    200 lumped-mass segments, Richardson-extrapolated (second order), agree with the exact
    frequencies to 1e-6 (measured 1.0e-8; 200 segments alone 9.3e-5)."""
    args = GEOMETRIES["tension_difference"]
    coarse, fine = (_finite_difference(*args, n) for n in (100, 200))
    extrapolated = fine + (fine - coarse) / 3.0
    np.testing.assert_allclose(extrapolated, exact(*args), rtol=1e-6, atol=0.0)


# --------------------------------------------------------------------------- contact forces
@pytest.mark.parametrize("layout", ["split", "both", "shoe"])
def test_guide_forces_and_the_push_move_the_conveyance_by_newtons_law(layout):
    """A harmonic lateral push (1 kN, 0.7 Hz) on the centre of the conveyance, 1.5 s (just over
    one period; the peak guide force is reached by then): the guide
    forces ``lateral.guide_force_a``, ``_b`` (the forces the guide ropes exert on it, through
    the rigid joins or the shoes) satisfy ``m u'' = push + f_a + f_b`` and
    ``J theta'' = -e_a f_a - e_b f_b`` at every output time, to 1e-9 of the peak force
    (measured 2e-14 rigid, 2e-14 shoes; peak guide force about 290 N)."""
    tension_a, tension_b, offset_a, offset_b = GEOMETRIES["tension_difference"]
    case = conveyance(layout, tension_a, tension_b, offset_a, offset_b,
                      shoe=2.0e5 if layout == "shoe" else None)
    text = case.text.replace(
        "solver: {end_time: 1.0, output_step: 0.1}",
        "laws:\n  push: {type: harmonic, amplitude: 1000.0, frequency: 0.7}\nexcitations:\n"
        "  - {type: force, point: conv, direction: lateral, force: push}\n"
        "solver: {end_time: 1.5, output_step: 0.01, rtol: 1.0e-10, atol: 1.0e-12}")
    result = sdsm.run(sdsm.build(sdsm.case_from_text(text)))
    body = result.bodies()["conv"]
    fa, fb = body["lateral"]["guide_force_a"], body["lateral"]["guide_force_b"]
    push = 1000.0 * np.sin(2.0 * np.pi * 0.7 * result.time)
    peak = max(np.abs(fa).max(), np.abs(fb).max())
    assert 100.0 < peak < 1000.0
    lateral = MASS * body["lateral"]["acceleration"] - (push + fa + fb)
    rotation = INERTIA * body["rotation"]["acceleration"] + offset_a * fa + offset_b * fb
    assert np.abs(lateral).max() < 1e-9 * peak
    assert np.abs(rotation).max() < 1e-9 * peak


def test_shoe_forces_of_the_shipped_case_are_the_spring_and_damper_forces(tmp_path):
    """cases/mine_conveyance.yaml, first 1.5 s: the guide force at each shoe is
    ``k (q_e - y) + c (q_e' - y')`` (``q_e`` the rope end coordinate, ``y = u - e_ax theta``
    the shoe point), to 1e-9 of its peak (measured 1e-14 of 2.7 N, reached by 1.5 s; 0.57 N at
    the bottom shoe), and is written to the
    result file as ``bodies/conv/lateral/guide_force_<point>`` in N."""
    from sdsm.output.hdf5 import write_result

    doc = sdsm.load_case(CASES / "mine_conveyance.yaml", overrides=["solver.end_time=1.5"])
    model = sdsm.build(doc)
    result = sdsm.run(model)
    body = result.bodies()["conv"]
    q, qd, _ = result.coordinates()
    for point, rope, offset in (("top_shoe", "guide_a_upper", -1.8),
                                ("bottom_shoe", "guide_b_upper", 1.8)):
        i = model.labels.index(f"{rope}.end")
        y = body["lateral"]["displacement"] - offset * body["rotation"]["displacement"]
        yd = body["lateral"]["velocity"] - offset * body["rotation"]["velocity"]
        expected = 2.0e5 * (q[:, i] - y) + 2.0e3 * (qd[:, i] - yd)
        got = body["lateral"][f"guide_force_{point}"]
        assert np.abs(expected).max() > 0.1
        assert np.abs(got - expected).max() < 1e-9 * np.abs(expected).max()
    import h5py

    with h5py.File(write_result(result, doc, tmp_path / "m.h5"), "r") as f:
        ds = f["bodies/conv/lateral/guide_force_top_shoe"]
        assert ds.attrs["units"] == "N"
        assert "guide rope" in ds.attrs["description"]
        np.testing.assert_array_equal(ds[:], body["lateral"]["guide_force_top_shoe"])
