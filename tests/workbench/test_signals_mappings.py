"""Inputs with exact breakpoints, and the set-valued maps."""
from fractions import Fraction as Fr

import numpy as np
import pytest
from hypothesis import given, strategies as st

from workbench.model import mappings as mp
from workbench.model.signals import PiecewiseAffine, Piece, constant, parse_input_spec, section6_input, square_wave, step


def test_section6_input_values_and_limits():
    u = section6_input(100, t_end=15)
    assert u.right(0) == (0,) and u.left(1) == (0,) and u.right(1) == (-5,)
    assert u.left(2) == (5,) and u.right(2) == (-5,)            # sawtooth from -5 to 5 on [1, 2)
    assert u.right(Fr(5, 2)) == (-5,) and u.left(Fr(5, 2)) == (5,)
    assert u.right(3) == (5,) and u.right(4) == (-5,) and u.right(5) == (5,)
    assert u.right(3 - Fr(1, 2 ** 100)) == (0,)
    bps = u.breakpoints(15)
    assert bps == sorted(bps) and len(set(bps)) == len(bps)
    near3 = [b for b in bps if 2 < b < 3]
    assert len(near3) == 100                                    # 3 - 2^-n, n = 1..100 (incl. 3 - 2^-N)
    assert sum(1 for a, b in zip(near3, near3[1:]) if float(a) == float(b)) >= 45


def test_algebra_keeps_breakpoints_exact():
    a = step(Fr(1, 3), 2)
    b = square_wave(1, 1, 3)
    s = a + b
    assert s.right(Fr(1, 3)) == (Fr(3),) and s.left(Fr(1, 3)) == (Fr(1),)
    assert s.scale(2).right(Fr(1, 2)) == (Fr(2),)
    c = a.then(constant(7), 2)
    assert c.right(2) == (7,) and c.left(2) == (2,)


@given(st.lists(st.fractions(min_value=0, max_value=10), min_size=1, max_size=8, unique=True),
       st.data())
def test_right_continuity_and_left_limits(starts, data):
    starts = sorted(set(starts) | {Fr(0)})
    pieces = [Piece(s, (data.draw(st.fractions(-5, 5)),), (data.draw(st.fractions(-5, 5)),)) for s in starts]
    u = PiecewiseAffine(pieces)
    for p in u.pieces:
        assert u.right(p.start) == p.value
    for a, b in zip(u.pieces, u.pieces[1:]):
        assert u.left(b.start) == a.at(b.start)


@given(st.lists(st.integers(0, 12), min_size=1, max_size=8, unique=True), st.data())
def test_jumps_are_the_breakpoints_where_the_limits_differ(starts, data):
    """u.jumps(t_end) against its definition, {b in breakpoints(t_end) : u(b-) != u(b+)}: each piece starts either
    where the previous one ends (continuous there, a slope change) or elsewhere, over two channels, the horizon
    drawn among the breakpoints and between them (a jumps() that lists every breakpoint fails it: tried)."""
    starts = sorted(set(Fr(s, 4) for s in starts) | {Fr(0)})
    pieces = []
    for s in starts:
        slope = tuple(data.draw(st.fractions(-2, 2, max_denominator=3)) for _ in range(2))
        if pieces and data.draw(st.booleans()):
            value = pieces[-1].at(s)                  # continuous at s, in both channels
            if data.draw(st.booleans()):              # or in one channel only
                value = (value[0], value[1] + data.draw(st.sampled_from([-1, 1])))
        else:
            value = tuple(data.draw(st.fractions(-2, 2, max_denominator=3)) for _ in range(2))
        pieces.append(Piece(s, value, slope))
    u = PiecewiseAffine(pieces)
    for t_end in (None, Fr(data.draw(st.integers(0, 13)), 4), Fr(data.draw(st.integers(0, 13)) * 2 + 1, 8)):
        want = [b for b in u.breakpoints(t_end) if u.left(b) != u.right(b)]
        assert u.jumps(t_end) == want


def test_jumps_tell_a_kink_from_a_jump():
    """Negative control of the property above, by hand: a kink at 1 (continuous, slope changes) is not a jump,
    a drop at 2 is, and one at 3 is beyond t_end = 5/2."""
    u = PiecewiseAffine([Piece(Fr(0), (Fr(0),), (Fr(1),)), Piece(Fr(1), (Fr(1),), (Fr(-1),)),
                         Piece(Fr(2), (Fr(5),), (Fr(0),)), Piece(Fr(3), (Fr(0),), (Fr(0),))])
    assert u.breakpoints() == [1, 2, 3]
    assert u.jumps() == [2, 3] and u.jumps(Fr(5, 2)) == [2]


def test_input_spec_errors():
    from workbench import InputError
    for bad in ["nope", "step:1", "square:a:1", "section6:M=3"]:
        with pytest.raises(InputError):
            parse_input_spec(bad, t_end=1)


@pytest.mark.parametrize("g", [mp.complementarity(), mp.sign(), mp.saturation(2, 1), mp.dead_zone(1, 2),
                               mp.normal_cone_interval(-1, 2), mp.relay_with_dead_zone(1, 3), mp.coulomb(0.5),
                               mp.monotone_piecewise_linear([-1, 0, 2], [0, 1, 0.5, 2], [1, 0, 3])])
def test_monotone_graphs_are_monotone_and_resolvents_land_in_the_graph(g):
    assert g.monotone and mp.is_monotone_graph(g)
    for x in np.linspace(-7, 7, 29):
        z = g.resolvent(float(x), 0.7)
        assert g.contains(z, (x - z) / 0.7, tol=1e-9)


@pytest.mark.parametrize("g", [mp.non_monotone_negative_slope(), mp.non_monotone_backwards_relay()])
def test_negative_controls_are_not_monotone(g):
    assert not g.monotone and not mp.is_monotone_graph(g)
