"""The oracle's values of a constraint inside one grid cell (workbench.oracle.eventdriven._on_cell): the Taylor
polynomial of X(a + s) = expm(Aaug s) X(a) that the event location's root finders evaluate, against its definition,
c expm(Aaug tau) X0 with one exponential per time (scipy's expm, _constraint_at).

The docstring's claim: within SERIES_REL ||c||_inf ||X(a)||_1 of the exact value for cells with
rho = ||Aaug||_1 (b - a) <= SERIES_RHO.  The comparison's tolerance adds what the two sides round: scipy's expm is
backward stable to a few ulps of ||Aaug tau|| (here at most a few units), times ||X0||; 1e-13 of the scale
||c||_inf max(||X(a)||_1, ||X0||_1) covers both with a factor of about 100 and is far below what a truncated
polynomial gives (the negative control: the series stopped at a bound of 1e-6)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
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


def _worst_error(mode, x0, c, a, b) -> float:
    g = _on_cell(mode, x0, a, b)(c)
    xa = np.abs(eventdriven.scipy.linalg.expm(mode.Aaug * a) @ x0).sum()
    scale = max(float(np.max(np.abs(c))) * max(xa, float(np.abs(x0).sum())), 1e-300)
    return max(abs(g(tau) - _constraint_at(mode, x0, c, tau)) / scale for tau in np.linspace(a, b, 9))


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 6).flatmap(lambda n: st.tuples(arrays(float, (n, n), elements=entries),
                                                      arrays(float, n, elements=entries),
                                                      arrays(float, n, elements=entries))),
       st.floats(0, 0.5), st.floats(0.01, 0.99))
def test_the_cell_polynomial_is_the_exponential(data, a, width):
    A, x0, c = data
    mode, b = _case(A, a, width)
    assert _worst_error(mode, x0, c, a, b) <= 1e-13


def test_a_truncated_polynomial_is_seen(monkeypatch):
    """Negative control: SERIES_REL at 1e-6 stops the series after a few terms; the comparison finds it."""
    rng = np.random.default_rng(3)
    A, x0, c = rng.uniform(-3, 3, (4, 4)), rng.uniform(-3, 3, 4), rng.uniform(-3, 3, 4)
    mode, b = _case(A, 0.1, 0.9)
    assert _worst_error(mode, x0, c, 0.1, b) <= 1e-13
    monkeypatch.setattr(eventdriven, "SERIES_REL", 1e-6)
    assert _worst_error(mode, x0, c, 0.1, b) > 1e-13


def test_a_cell_of_a_fast_mode_keeps_the_exponential():
    """rho > SERIES_RHO: every value is _constraint_at's own."""
    rng = np.random.default_rng(4)
    A, x0, c = rng.uniform(-3, 3, (3, 3)), rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3)
    mode, b = _case(A, 0.2, 3.0)
    g = _on_cell(mode, x0, 0.2, b)(c)
    assert all(g(t) == _constraint_at(mode, x0, c, t) for t in np.linspace(0.2, b, 5))
    assert math.isfinite(g(b))
