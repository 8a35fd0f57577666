"""The exact grid and its int64 readings (workbench.model.grid) against the definitions they replace: the
grid as the sorted set {k h} U breakpoints U {t_end} over D, the float times as ``int / int``, the strings as
gcd-reduced fractions, the step lengths as exact differences, the input's values on the grid as its pieces define them.
Breakpoints with denominators 2^40 .. 2^100 put D beyond int64, the case the readings exist for."""
import math
from fractions import Fraction as F

import numpy as np
from hypothesis import given, settings, strategies as st

from workbench.model.signals import Piece, PiecewiseAffine, section6_input
from workbench.model.grid import build_grid, float_times, time_string_blocks, time_strings

steps = st.sampled_from([F(1, 1000), F(1, 300), F(1, 7), F(3, 20), F(1, 2)])
horizons = st.fractions(F(1, 2), F(12), max_denominator=40)
breakpoint_sets = st.lists(st.one_of(st.fractions(F(0), F(13), max_denominator=1000),
                                     st.builds(lambda a, e: F(a, 2 ** e), st.integers(1, 12 * 2 ** 10),
                                               st.integers(40, 100))), max_size=12)


def _definition(t_end, h, bps):
    D = math.lcm(h.denominator, t_end.denominator, *(b.denominator for b in bps))
    pts = set(range(0, int(t_end * D) + 1, int(h * D))) | {int(b * D) for b in bps if 0 < b <= t_end} | {int(t_end * D)}
    return sorted(pts), D


@settings(max_examples=150, deadline=None)
@given(horizons, steps, breakpoint_sets)
def test_the_grid_is_the_sorted_union_and_k_names_the_multiples(t_end, h, bps):
    ints, D = _definition(t_end, h, bps)
    g = build_grid(t_end, h, bps, D)
    assert g.ints == ints
    for i, k in zip(g.ints, g.k.tolist()):
        assert (k >= 0) == ((F(i, D) / h).denominator == 1)
        assert k < 0 or i == k * int(h * D)
    idx, order = g.steps()
    assert [order[j] for j in idx.tolist()] == [F(b - a, D) for a, b in zip(ints, ints[1:])]


@settings(max_examples=150, deadline=None)
@given(horizons, steps, breakpoint_sets)
def test_float_times_and_strings_are_the_exact_values(t_end, h, bps):
    ints, D = _definition(t_end, h, bps)
    g = build_grid(t_end, h, bps, D)
    assert float_times(g.ints, D, g.k, h).tolist() == [i / D for i in ints]
    want = [str(F(i, D)) for i in ints]
    assert time_strings(g.ints, D, g.k, h) == want
    assert time_strings(g.ints, D) == want


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 2 ** 61), max_size=30), st.integers(1, 2 ** 61))
def test_strings_of_int64_times_are_the_fractions(ints, D):
    """The bulk (orjson) spelling against str(Fraction): numerators and denominators of every length, q = 1 and
    q = 11 (whose "/11" must not be read as "/1"), zero, and times up to 2^61."""
    assert time_strings(ints + [0, D, 11 * D, D // 11 or 1], D) == [str(F(i, D)) for i in ints + [0, D, 11 * D,
                                                                                                D // 11 or 1]]


def _values_by_definition(u, ints, D):
    """u(t+), u(t-) at t = ints / D from the pieces: the piece of t by an exact search, its offset rounded once."""
    import bisect

    vals = [np.array([float(v) for v in p.value]) for p in u.pieces]
    slopes = [np.array([float(v) for v in p.slope]) for p in u.pieces]
    right, left = [], []
    for i in ints:
        t = F(i, D)
        j = max(bisect.bisect_right(u.starts, t) - 1, 0)
        right.append(vals[j] + slopes[j] * float(t - u.starts[j]))
        left.append(vals[j - 1] + slopes[j - 1] * float(t - u.starts[j - 1]) if j > 0 and t == u.starts[j]
                    else right[-1])
    return np.array(right), np.array(left)


@settings(max_examples=100, deadline=None)
@given(horizons, steps, breakpoint_sets, st.lists(st.integers(-9, 9), min_size=2, max_size=26))
def test_the_inputs_values_on_the_grid_are_its_pieces(t_end, h, bps, coefs):
    """With and without the rows' multiples (the int64 and the exact readings), as the pieces define them."""
    starts = sorted({F(0)} | set(bps))
    pieces = [Piece(s, (F(coefs[i % len(coefs)], 3),), (F(coefs[(i + 1) % len(coefs)], 7),))
              for i, s in enumerate(starts)]
    u = PiecewiseAffine(pieces)
    ints, D = _definition(t_end, h, u.starts)
    g = build_grid(t_end, h, u.starts, D)
    want = _values_by_definition(u, g.ints, D)
    for got in (u.floats_on_grid(g.ints, D), u.floats_on_grid(g.ints, D, g.k, h)):
        assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


def test_section6s_grid_beyond_int64_and_a_wrong_k_is_seen():
    """Section 6 (D = lcm(1000, 2^100)): the readings agree with the definitions; the negative control, k off by one
    on the rows after t = 3, changes the float times, the strings and the input's values."""
    u = section6_input(100, t_end=20)
    h = F(1, 1000)
    ints, D = _definition(F(20), h, u.starts)
    assert D.bit_length() > 64
    g = build_grid(F(20), h, u.starts, D)
    assert g.ints == ints
    assert float_times(g.ints, D, g.k, h).tolist() == [i / D for i in ints]
    assert time_strings(g.ints, D, g.k, h) == [str(F(i, D)) for i in ints]
    want = _values_by_definition(u, g.ints, D)
    assert all(np.array_equal(a, b) for a, b in zip(u.floats_on_grid(g.ints, D, g.k, h), want))
    bad = g.k.copy()
    late = np.flatnonzero(bad > 3000)
    bad[late] += 1
    assert float_times(g.ints, D, bad, h).tolist() != [i / D for i in ints]
    assert time_strings(g.ints, D, bad, h) != [str(F(i, D)) for i in ints]
    assert not np.array_equal(u.floats_on_grid(g.ints, D, bad, h)[0], want[0])


@settings(max_examples=100, deadline=None)
@given(st.lists(st.integers(0, 5), max_size=40))
def test_groups_are_each_keys_rows_in_order(keys):
    """The input's pieces on the grid (signals._groups): contiguous slices of the sorted keys, the same groups as
    a mask per key by definition."""
    from workbench.model.signals import _groups

    keys = np.array(sorted(keys), dtype=np.int64)
    rows = np.arange(100, 100 + len(keys)) * 3
    want = [(int(j), rows[keys == j].tolist()) for j in np.unique(keys)]
    assert [(j, r.tolist()) for j, r in _groups(rows, keys)] == want


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 300), st.data())
def test_interleaved_rows_put_each_post_jump_row_after_its_step(steps, data):
    """engine.interleaved_rows, sliced (few jumps) and scattered (many), against the definition: step i's row,
    then its post-jump row where step i jumped."""
    from workbench.simulation import engine

    ks = np.array(sorted(data.draw(st.sets(st.integers(0, steps - 1), max_size=steps))), dtype=np.int64)
    pre = np.arange(steps * 2, dtype=float).reshape(steps, 2)
    post = -pre - 1
    want = []
    for i in range(steps):
        want.append(pre[i])
        if i in set(ks.tolist()):
            want.append(post[i])
    pos = np.arange(steps) + np.searchsorted(ks, np.arange(steps), side="left")
    got = engine.interleaved_rows(pre, post, ks, pos, pos[ks] + 1)
    assert np.array_equal(got, np.array(want).reshape(-1, 2))


def _unicode_bytes(strings):
    width = max(1, max(map(len, strings), default=1))
    return width, np.array(strings, dtype=f"<U{width}").tobytes() if strings else b""


def _block_bytes(ints, D, k=None, h=None, rows=7):
    width, blocks = time_string_blocks(ints, D, k, h, rows)
    blocks = list(blocks)
    assert all(b.shape[1] == width and b.shape[0] <= rows for b in blocks)
    return width, b"".join(b.astype("<u4").tobytes() for b in blocks)


@settings(max_examples=150, deadline=None)
@given(horizons, steps, breakpoint_sets)
def test_time_string_blocks_are_the_fractions_as_numpy_unicode(t_end, h, bps):
    """The NPZ's t_exact built from the int64 times (digits by numpy) against numpy's unicode array of
    str(Fraction): by the multiples (k, h), by the integers, and beyond int64 (D up to 2^100, no k: the strings
    path); blocks of 7 rows, so that off-multiple rows fall inside and at the edges of blocks."""
    ints, D = _definition(t_end, h, bps)
    g = build_grid(t_end, h, bps, D)
    want = _unicode_bytes([str(F(i, D)) for i in ints])
    assert _block_bytes(g.ints, D, g.k, h) == want
    assert _block_bytes(g.ints, D) == want


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(-2 ** 61, 2 ** 61), max_size=30), st.integers(1, 2 ** 61))
def test_time_string_blocks_of_int64_times_of_every_length(ints, D):
    """Numerators and denominators of 1 to 19 digits, q = 1, q = 11, zero, negative times (the strings path)
    and no rows at all."""
    ints = ints + [0, D, 11 * D, D // 11 or 1]
    assert _block_bytes(ints, D, rows=5) == _unicode_bytes([str(F(i, D)) for i in ints])
    assert _block_bytes([], D) == (1, b"")
