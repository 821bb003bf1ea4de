"""ASTM E1049-85 rainflow counting: the standard's worked example and simple signals."""
import numpy as np
import pytest

from sdsm.post.rainflow import rainflow, range_counts, reversals

ASTM = [-2, 1, -3, 5, -1, 3, -4, 4, -2]     # ASTM E1049-85 Fig. 6 (5.4.4)


def test_astm_e1049_worked_example():
    # the standard's table: range 3 -> 0.5, 4 -> 1.5, 6 -> 0.5, 8 -> 1.0, 9 -> 0.5 cycles
    assert range_counts(rainflow(ASTM)) == {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}
    rows = rainflow(ASTM)
    assert rows.tolist() == [[3, -0.5, 0.5], [4, -1, 0.5], [4, 1, 1.0], [8, 1, 0.5],
                             [9, 0.5, 0.5], [8, 0, 0.5], [6, 1, 0.5]]


def test_example_sampled_finely_gives_the_same_count():
    t = np.linspace(0, len(ASTM) - 1, 801)
    x = np.interp(t, np.arange(len(ASTM)), ASTM)
    assert np.array_equal(reversals(x), ASTM)
    assert range_counts(rainflow(x)) == range_counts(rainflow(ASTM))


def test_aggregate_merges_equal_range_and_mean():
    table = rainflow(ASTM, aggregate=True)
    assert table[:, 2].sum() == pytest.approx(rainflow(ASTM)[:, 2].sum())
    assert table.tolist()[:3] == [[3, -0.5, 0.5], [4, -1, 0.5], [4, 1, 1.0]]


def test_constant_amplitude_history_is_its_full_range_cycles():
    t = np.linspace(0, 10, 10001)
    x = 1000.0 + 200.0 * np.cos(2 * np.pi * t)     # a tension history [N], 10 cycles
    counts = range_counts(rainflow(x))
    assert list(counts) == [pytest.approx(400.0)] and sum(counts.values()) == 10.0
    assert np.allclose(rainflow(x)[:, 1], 1000.0)
    y = 1000.0 + 200.0 * np.sin(2 * np.pi * t)     # starts at the mean: two end half-ranges
    rows = rainflow(y)
    assert np.allclose(rows[[0, -1], :2], [[200.0, 1100.0], [200.0, 900.0]])
    assert np.allclose(rows[1:-1, 0], 400.0) and rows[1:-1, 2].sum() == 9.5


def test_small_cycle_inside_a_large_one():
    x = [0, 10, 4, 6, 0]              # 4-6 inner cycle, 0-10-0 outer half cycles
    counts = range_counts(rainflow(x))
    assert counts == {2.0: 1.0, 10.0: 1.0}


def test_degenerate_histories():
    assert rainflow([]).shape == (0, 3)
    assert rainflow([5.0]).shape == (0, 3)
    assert rainflow([1.0, 1.0, 1.0]).shape == (0, 3)
    assert rainflow([0.0, 2.0]).tolist() == [[2.0, 1.0, 0.5]]
    assert reversals([0, 1, 1, 2, 1, 1, 0, 0, 3]).tolist() == [0, 2, 0, 3]
