"""A named table of exact matrices every definiteness test must agree on (sympy DomainMatrix style):
the kernel, sympy's own (independent, slow) exact test, and - where floating point can tell -
numpy."""
from fractions import Fraction as Fr

import numpy as np
import pytest
import sympy
from hypothesis import given, strategies as st

from certificates import exact

pytestmark = pytest.mark.kernel

TINY = Fr(1, 10 ** 30)
U = Fr(1, 2 ** 52)                    # one ulp at 1.0
# exactly indefinite (det = -U/5 - 4U^2/25 < 0), but rounds to [[1, 1], [1, 1 + U]]: PD in floats
FLOAT_ONLY_PD = [[1, 1 + 2 * U / 5], [1 + 2 * U / 5, 1 + 3 * U / 5]]
TABLE = {
    # name: (rows, positive definite, positive semidefinite)
    "identity": ([[1, 0], [0, 1]], True, True),
    "empty-ish 1x1 zero": ([[0]], False, True),
    "singular psd": ([[1, 1], [1, 1]], False, True),
    "indefinite": ([[1, 2], [2, 1]], False, False),
    "negative definite": ([[-1, 0], [0, -2]], False, False),
    "near singular pd": ([[1, 1], [1, 1 + TINY]], True, True),
    "singular in floating point, indefinite": ([[1, 1], [1, 1 - TINY]], False, False),
    "pd only in floating point": (FLOAT_ONLY_PD, False, False),
    "hilbert 6": ([[Fr(1, i + j + 1) for j in range(6)] for i in range(6)], True, True),
    "not symmetric": ([[1, 1], [0, 1]], False, False),
    "3x3 psd rank 2": ([[2, -1, -1], [-1, 2, -1], [-1, -1, 2]], False, True),
}


@pytest.mark.parametrize("name", sorted(TABLE))
def test_kernel_on_the_table(name):
    rows, pd, psd = TABLE[name]
    m = exact.matrix(rows)
    assert exact.is_positive_definite(m) == pd
    assert exact.is_positive_semidefinite(m) == psd


@pytest.mark.parametrize("name", sorted(TABLE))
def test_sympy_agrees_on_the_table(name):
    rows, pd, psd = TABLE[name]
    sm = sympy.Matrix([[sympy.Rational(x.numerator, x.denominator) if isinstance(x, Fr) else x for x in r]
                       for r in rows])
    if sm.is_symmetric():
        assert sm.is_positive_definite == pd
        assert sm.is_positive_semidefinite == psd


def test_floating_point_is_fooled_where_the_kernel_is_not():
    rows, _, _ = TABLE["pd only in floating point"]
    f = np.array([[float(x) for x in r] for r in rows])
    np.linalg.cholesky(f)                       # numpy factors it: positive definite in floats
    assert np.linalg.eigvalsh(f)[0] > 0
    assert not exact.is_positive_definite(exact.matrix(rows))


@st.composite
def symmetric_far_from_boundary(draw):
    n = draw(st.integers(1, 6))
    m = np.array([[draw(st.integers(-5, 5)) for _ in range(n)] for _ in range(n)], dtype=float)
    s = m + m.T
    shift = draw(st.integers(-20, 20))
    s = s + shift * np.eye(n)
    ev = np.linalg.eigvalsh(s)
    return s, ev


@given(symmetric_far_from_boundary())
def test_kernel_agrees_with_floats_away_from_the_boundary(data):
    s, ev = data
    m = exact.matrix([[int(x) for x in r] for r in s])
    if ev[0] > 1e-6:
        assert exact.is_positive_definite(m)
    elif ev[0] < -1e-6:
        assert not exact.is_positive_definite(m) and not exact.is_positive_semidefinite(m)
    else:
        assert not exact.is_positive_definite(m)   # integer matrix with lambda_min ~ 0 is singular


def test_equality_ignores_internal_format():
    a = exact.zeros(2, 2)
    b = exact.matrix([[0, 0], [0, 0]])
    assert exact.equal(a, b) and exact.is_zero(b)
    assert not exact.equal(b, exact.matrix([[0, 0], [0, Fr(1, 10 ** 40)]]))
