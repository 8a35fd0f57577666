"""The step tables of the theta-method (workbench.simulation.stepper.Stepper): every table, whether its length is
computed alone (``step_tables``) or beside the run's other lengths (``tables_for``, the compiled loop's route), is
the scheme's formula for that length evaluated on one matrix at a time, to the bit (numpy's stacked inv, matmul
and eigvalsh run the same LAPACK/BLAS routine on every matrix of the stack: its implementation, checked here)."""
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


def _formula(part, theta, h_exact):
    """The step's tables for one length on single matrices: W = (I - h theta A)^-1, Phi = W (I + h (1 - theta) A),
    Gam = h W B, W G, M = H W G (+ D / h), and sym(M) > 0 (the map is monotone here)."""
    h = float(h_exact)
    n = part.A.shape[0]
    W = np.linalg.inv(np.eye(n) - h * theta * part.A)
    M = part.H @ (W @ part.G)
    if part.D is not None:
        M = M + part.D / h
    pd = bool(np.all(np.linalg.eigvalsh(M + M.T) > 0)) if M.size else True
    return (h, W @ (np.eye(n) + h * (1 - theta) * part.A), h * W @ part.B, W @ part.G, M, pd)


@given(parts_and_lengths())
def test_every_table_is_its_lengths_formula_to_the_bit(case):
    part, lengths, theta = case
    together = Stepper(part, theta).tables_for(lengths)
    alone = Stepper(part, theta)
    assert len(together) == len(lengths)
    for h, t in zip(lengths, together):
        expected = _formula(part, theta, h)
        assert _same(t, expected), h
        assert _same(alone.step_tables(h), expected), h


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
