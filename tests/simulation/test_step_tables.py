"""The step tables of the compiled loop's runs (workbench.simulation.stepper.Stepper.tables_for): all the step
lengths of a run computed together, each table the one ``step_tables`` computes for its length alone, to the bit
(numpy's stacked inv, matmul and eigvalsh run the same LAPACK/BLAS routine on every matrix of the stack)."""
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, strategies as st

from workbench.model.mappings import SeparableMap, dead_zone
from workbench.simulation.parts import LurePart
from workbench.simulation.stepper import Stepper

pytestmark = pytest.mark.theorem5


@st.composite
def parts_and_lengths(draw):
    n, l_dim, m = draw(st.sampled_from([1, 2, 3, 4, 8, 16, 24])), draw(st.integers(0, 4)), draw(st.integers(1, 3))
    floats = st.floats(-3, 3, allow_nan=False, allow_infinity=False)

    def mat(r, c):
        return np.array([[draw(floats) for _ in range(c)] for _ in range(r)], dtype=float).reshape(r, c)
    with_d = l_dim > 0 and draw(st.booleans())
    part = LurePart(mat(n, n), mat(n, m), mat(n, l_dim), mat(l_dim, n), mat(l_dim, m), np.zeros(l_dim),
                    SeparableMap(tuple(dead_zone(1, 1) for _ in range(l_dim))), "plant",
                    mat(l_dim, l_dim) + 4 * np.eye(l_dim) if with_d else None)
    lengths = draw(st.lists(st.fractions(Fraction(1, 10 ** 6), Fraction(1, 10), max_denominator=10 ** 6),
                            min_size=1, max_size=30))
    theta = draw(st.sampled_from([0.5, 0.75, 1.0]))
    return part, lengths + lengths[:3], theta          # repeated lengths: cached once


def _same(a, b):
    return all(type(x) is type(y) and (np.array_equal(x, y) and x.dtype == y.dtype if isinstance(x, np.ndarray)
                                       else x == y) for x, y in zip(a, b, strict=True))


@given(parts_and_lengths())
def test_the_tables_together_are_each_length_alone_to_the_bit(case):
    part, lengths, theta = case
    together = Stepper(part, theta).tables_for(lengths)
    alone = Stepper(part, theta)
    assert len(together) == len(lengths)
    for h, t in zip(lengths, together):
        assert _same(t, alone.step_tables(h)), h


def test_negative_control_one_rounding_apart_is_told_apart():
    """Teeth: the comparison sees a difference of one unit in the last place of one entry, and a wrong flag."""
    part = LurePart(np.array([[-1.0, 0.3], [0.2, -2.0]]), np.ones((2, 1)), np.array([[1.0], [0.0]]),
                    np.array([[1.0, 1.0]]), np.zeros((1, 1)), np.zeros(1), SeparableMap((dead_zone(1, 1),)), "plant")
    t = Stepper(part, 1.0).step_tables(Fraction(1, 100))
    phi = t[1].copy()
    phi[0, 0] = np.nextafter(phi[0, 0], 1.0)
    assert _same(t, t)
    assert not _same(t, (t[0], phi, *t[2:]))
    assert not _same(t, (*t[:5], not t[5]))
