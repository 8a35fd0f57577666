"""The oracle's values of a constraint inside one grid cell (workbench.oracle.eventdriven._on_cell): the Taylor
polynomial of X(a + s) = expm(Aaug s) X(a) that the event location's root finders evaluate, against its definition.

The docstring's claim: from the computed X(a) (scipy's expm(Aaug a) X0), c X(a + s) is within
SERIES_REL ||c||_inf ||X(a)||_1 of the exact flow for cells with rho = ||Aaug||_1 (b - a) <= SERIES_RHO, plus the
roundoff of evaluating terms at most e^rho times c X(a)'s scale.  The reference is that exact flow, computed by
mpmath at 30 digits from the same X(a).  The tolerance is the claim's: SERIES_REL_CLAIM = 1e-17, plus the roundoff
bound 2 K (n + 1) eps e^rho of K <= TERMS_MAX terms, each a product of n-vectors (k n eps) summed by Horner's rule
(K eps), times ||c||_inf ||X(a)||_1.

(Until 2026-12-24 the reference was scipy's expm at each time, with 1e-13 of the scale: the thorough profile found
A = 2 (all ones, 5 x 5), a = 0.375, where scipy's expm itself is 3e-13 to 5e-13 off the exact value, so the test
failed on scipy's error, not the polynomial's; measured against mpmath, the polynomial's own error there is the
inherited error of X(a).)"""
import math

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st
from hypothesis.extra.numpy import arrays

import workbench.oracle.eventdriven as eventdriven
from workbench.oracle.eventdriven import SERIES_RHO, _constraint_at, _Mode, _on_cell

pytestmark = [pytest.mark.theorem4, pytest.mark.theorem5]

entries = st.floats(-3, 3, allow_nan=False, allow_infinity=False)


def _case(A, a, width):
    """The mode of Aaug = A and a cell [a, b] with rho = ||A||_1 (b - a) = width SERIES_RHO."""
    mode = _Mode((0,), A, [], np.zeros((1, A.shape[0])))
    norm = float(np.abs(A).sum(axis=0).max())
    b = a + width * SERIES_RHO / max(norm, 1e-12)
    return mode, b


SERIES_REL_CLAIM = 1e-17      # the docstring's bound, fixed here: the negative control moves SERIES_REL alone
TERMS_MAX = 20                # rho <= 1/2: rho^(K+1) / (K+1)! e^rho < 1e-17 from K = 13 on


def _worst_error(mode, x0, c, a, b) -> float:
    """The largest error over 9 times of the cell, in units of the claim's tolerance (<= 1 holds)."""
    import mpmath

    g = _on_cell(mode, x0, a, b)(c)
    xa = eventdriven.scipy.linalg.expm(mode.Aaug * a) @ x0          # the X(a) the polynomial starts from
    n = len(x0)
    rho = float(np.abs(mode.Aaug).sum(axis=0).max()) * (b - a)
    eps = np.finfo(float).eps
    tol = float(np.max(np.abs(c))) * float(np.abs(xa).sum()) * (
        SERIES_REL_CLAIM + 2 * TERMS_MAX * (n + 1) * eps * math.exp(rho))
    with mpmath.workdps(30):
        A = mpmath.matrix(mode.Aaug.tolist())
        X = mpmath.matrix(xa.tolist())
        row = mpmath.matrix([c.tolist()])
        exact = [(row * mpmath.expm(A * (mpmath.mpf(float(t)) - mpmath.mpf(a))) * X)[0]
                 for t in np.linspace(a, b, 9)]
    return max(float(abs(mpmath.mpf(g(float(t))) - e)) for t, e in zip(np.linspace(a, b, 9), exact)) / \
        max(tol, 1e-300)


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 6).flatmap(lambda n: st.tuples(arrays(float, (n, n), elements=entries),
                                                      arrays(float, n, elements=entries),
                                                      arrays(float, n, elements=entries))),
       st.floats(0, 0.5), st.floats(0.01, 0.99))
@example((np.full((5, 5), 2.0), np.ones(5), np.ones(5)), 0.375, 0.5)    # scipy's expm 5e-13 off here
def test_the_cell_polynomial_is_the_exponential(data, a, width):
    A, x0, c = data
    mode, b = _case(A, a, width)
    assert _worst_error(mode, x0, c, a, b) <= 1


def test_a_truncated_polynomial_is_seen(monkeypatch):
    """Negative control: SERIES_REL at 1e-6 stops the series after a few terms; the comparison finds it."""
    rng = np.random.default_rng(3)
    A, x0, c = rng.uniform(-3, 3, (4, 4)), rng.uniform(-3, 3, 4), rng.uniform(-3, 3, 4)
    mode, b = _case(A, 0.1, 0.9)
    assert _worst_error(mode, x0, c, 0.1, b) <= 1
    monkeypatch.setattr(eventdriven, "SERIES_REL", 1e-6)
    assert _worst_error(mode, x0, c, 0.1, b) > 1


def test_a_cell_of_a_fast_mode_keeps_the_exponential():
    """rho > SERIES_RHO: every value is _constraint_at's own."""
    rng = np.random.default_rng(4)
    A, x0, c = rng.uniform(-3, 3, (3, 3)), rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3)
    mode, b = _case(A, 0.2, 3.0)
    g = _on_cell(mode, x0, 0.2, b)(c)
    assert all(g(t) == _constraint_at(mode, x0, c, t) for t in np.linspace(0.2, b, 5))
    assert math.isfinite(g(b))
