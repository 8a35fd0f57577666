"""The oracle's own reading of inputs (workbench.oracle.reading.OracleInput, issue 24): pieces used as given, the
one-sided values on a grid by exact comparison, and the sine exosystem's closed form.  Each value is compared
with a direct evaluation of the drawn data written here (not with the engine's PiecewiseAffine)."""
import math
from fractions import Fraction as F

import numpy as np
import scipy.linalg
from hypothesis import given, settings, strategies as st

from workbench.oracle.reading import OracleInput


def _direct(pieces, t, side):
    """u(t+) or u(t-) from the raw pieces (sorted by start; the last piece starting at or before t, or before
    t for the left value at a start)."""
    ps = sorted(pieces, key=lambda p: p[0])
    cands = [p for p in ps if (p[0] <= t if side == "+" else p[0] < t)] or ps[:1]
    s, v, k = cands[-1]
    return [float(vi + ki * (t - s)) for vi, ki in zip(v, k)]


piece_data = st.lists(st.tuples(st.integers(1, 63), st.integers(-5, 5), st.integers(-3, 3)), min_size=0,
                      max_size=6, unique_by=lambda x: x[0])


@settings(max_examples=200, deadline=None)
@given(piece_data, st.integers(-5, 5), st.integers(-3, 3), st.sampled_from([64, 128, 96]))
def test_values_on_the_grid_are_the_pieces_as_drawn(rest, v0, k0, D):
    pieces = [(F(0), (F(v0),), (F(k0),))] + [(F(a, 32), (F(v),), (F(k),)) for a, v, k in rest]
    u = OracleInput(pieces)
    ints = list(range(0, 2 * D + 1))
    right, left = u.on_grid(ints, D)
    times = [F(t, D) for t in ints]            # every row at once (np.allclose on the stack is the rows' and)
    assert np.allclose(right, [_direct(pieces, tt, "+") for tt in times], rtol=1e-15, atol=1e-15)
    assert np.allclose(left, [_direct(pieces, tt, "-") for tt in times], rtol=1e-15, atol=1e-15)
    assert np.allclose(right, [u.right(tt) for tt in times]) and np.allclose(left, [u.left(tt) for tt in times])


@settings(max_examples=100, deadline=None)
@given(piece_data, st.integers(-5, 5), st.integers(-3, 3), st.sampled_from([64, 96, 3 * 10 ** 17]))
def test_rows_at_once_and_row_by_row_are_the_same_numbers(rest, v0, k0, D):
    """The grid's rows are done at once while every integer stays below 2^53 (D = 64, 96), row by row beyond
    (D = 3e17, where the offsets' integers are too large to be exact doubles): the same numbers either way, bit for
    bit, and the pieces as drawn."""
    pieces = [(F(0), (F(v0),), (F(k0),))] + [(F(a, 32), (F(v),), (F(k),)) for a, v, k in rest]
    u = OracleInput(pieces)
    ints = [D * j // 64 for j in range(0, 129)] + [D * a // 32 for a, _, _ in rest]
    ints.sort()
    got = u.on_grid(ints, D)
    starts = [(s.numerator * D, s.denominator) for s in u.starts]
    assert all(np.array_equal(a, b) for a, b in zip(got, u._on_grid_row_by_row(ints, D, starts)))
    times = [F(t, D) for t in ints]
    assert np.allclose(got[1], [_direct(pieces, tt, "-") for tt in times], rtol=1e-15, atol=1e-15)


def test_a_jump_between_pieces_of_equal_slope_is_kept():
    """The class of bug the engine's merge of continuing pieces could hide: equal slopes, a jump in value."""
    u = OracleInput([(F(0), (F(1),), (F(0),)), (F(1), (F(-2),), (F(0),)), (F(3, 2), (F(-2),), (F(0),))])
    assert u.jumps(2) == [F(1)]                      # the piece at 3/2 continues: no jump there
    assert u.left(1)[0] == 1 and u.right(1)[0] == -2


def test_the_sine_exosystem_is_the_closed_form():
    u = OracleInput([(F(0), (F(1, 2), F(0)), (F(1), F(0)))], sines=[(1, 3.0, 2.0, 0.25), (0, 0.5, 7.0, -1.0)])
    a = F(3, 10)
    Ae, U, xi0 = u.exosystem(a)
    for tau in (0.0, 0.1, 1.7):
        got = U @ (scipy.linalg.expm(Ae * tau) @ xi0)
        t = float(a) + tau
        want = [0.5 + t + 0.5 * math.sin(7.0 * t - 1.0), 3.0 * math.sin(2.0 * t + 0.25)]
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12)


def test_the_closed_form_check_can_fail():
    """Negative control: a phase off by 1e-6 is seen."""
    u = OracleInput(sines=[(0, 1.0, 2.0, 1e-6)], dim=1)
    Ae, U, xi0 = u.exosystem(F(0))
    assert not np.allclose(U @ (scipy.linalg.expm(Ae * 1.0) @ xi0), [math.sin(2.0)], rtol=1e-12, atol=1e-12)
