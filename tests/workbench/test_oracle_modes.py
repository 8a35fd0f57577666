"""The oracle's small-step mode choice (workbench.oracle.eventdriven._small_step_combo) against its definition:
among the piece combinations whose one implicit Euler step x1 = x + h (A x1 - G w + B u), with w on the
combination's pieces, lands inside those pieces' ranges (to the relative slack _FEAS), the one with the least
violation, the first in product order on ties; None when there is none.  The definition is written here as a
plain loop over the combinations, each solved alone; the oracle tests them all at once.  And the proposition
behind it: the step it returns solves the step's equations and its w lies on the pieces."""
import itertools

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from workbench.oracle.eventdriven import LureData, _FEAS, _small_step_combo
from workbench.oracle.reading import Line, graph_of_table

pytestmark = [pytest.mark.theorem4, pytest.mark.theorem5]

GRAPHS = {
    "complementarity": graph_of_table("complementarity", {}),
    "relay": graph_of_table("relay", {"amplitude": 1.5}),
    "saturation": graph_of_table("saturation", {"slope": 2.0, "limit": 1.0}),
    "dead-zone": graph_of_table("dead-zone", {"width": 0.5, "slope": 1.0}),
}


def _definition(d, x, u, h, scale):
    n = d.n
    best = None
    for combo in itertools.product(*(range(len(g)) for g in d.graphs)):
        M = np.zeros((n + d.l, n + d.l))
        b = np.zeros(n + d.l)
        M[:n, :n] = np.eye(n) - h * d.A          # x1 - h A x1 + h G w = x + h B u
        M[:n, n:] = h * d.G
        b[:n] = x + h * d.B @ u
        for i, k in enumerate(combo):
            pc = d.graphs[i][k]
            if isinstance(pc, Line):              # w_i = a z_i + b on the piece
                M[n + i, n + i] = 1.0
                M[n + i, :n] = -pc.a * d.H[i]
                b[n + i] = pc.a * (d.E[i] @ u + d.F[i]) + pc.b
            else:                                 # z_i = z0 on a vertical piece
                M[n + i, :n] = d.H[i]
                b[n + i] = pc.z0 - d.E[i] @ u - d.F[i]
        try:
            sol = np.linalg.solve(M, b)
        except np.linalg.LinAlgError:
            continue
        if not np.all(np.isfinite(sol)) or np.max(np.abs(sol)) > 1e12 * scale:
            continue
        x1, w = sol[:n], sol[n:]
        z = d.H @ x1 + d.E @ u + d.F
        worst = 0.0
        for i, k in enumerate(combo):
            pc = d.graphs[i][k]
            v, lo, hi = (z[i], pc.z_lo, pc.z_hi) if isinstance(pc, Line) else (w[i], pc.w_lo, pc.w_hi)
            worst = max(worst, lo - v if np.isfinite(lo) else 0.0, v - hi if np.isfinite(hi) else 0.0)
        if worst <= _FEAS * (scale + float(np.max(np.abs(sol)))) and (best is None or worst < best[0]):
            best = (worst, combo, x1, w)
    return best


@st.composite
def steps(draw):
    n = draw(st.integers(1, 3))
    l_dim = draw(st.integers(1, 3))
    mat = lambda r, c: np.array(draw(st.lists(st.integers(-3, 3), min_size=r * c, max_size=r * c)),
                                float).reshape(r, c)
    kinds = [draw(st.sampled_from(sorted(GRAPHS))) for _ in range(l_dim)]
    d = LureData(mat(n, n), mat(n, 1), mat(n, l_dim), mat(l_dim, n), np.zeros((l_dim, 1)),
                 np.array(draw(st.lists(st.integers(-2, 2), min_size=l_dim, max_size=l_dim)), float) / 2,
                 tuple(GRAPHS[k] for k in kinds))
    x = np.array(draw(st.lists(st.integers(-4, 4), min_size=n, max_size=n)), float) / 4
    u = np.array([draw(st.integers(-2, 2))], float)
    h = draw(st.sampled_from([1e-9, 1e-3, 0.1]))
    return d, x, u, h


@settings(max_examples=300, deadline=None)
@given(steps())
def test_the_choice_is_the_definitions(case):
    d, x, u, h = case
    scale = 1.0 + float(np.max(np.abs(x)))
    got = _small_step_combo(d, x, u, h, scale)
    want = _definition(d, x, u, h, scale)
    if want is None:
        assert got is None
        return
    combo, x1 = got
    assert combo == want[1]
    np.testing.assert_allclose(x1, want[2], rtol=1e-13, atol=1e-13 * scale)     # one solve against a batch
    # the step's equations, and w on the chosen pieces
    w = want[3]
    np.testing.assert_allclose(x1 - h * (d.A @ x1 - d.G @ w + d.B @ u), x, atol=1e-12 * scale)


def test_a_step_with_no_feasible_combination_gives_none():
    """Negative control of the None branch: a map whose only piece cannot hold the step (w = z on z in [5, 6],
    from x = 0) has no feasible combination."""
    d = LureData(np.zeros((1, 1)), np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
                 np.zeros(1), ((Line(1.0, 0.0, 5.0, 6.0),),))
    assert _small_step_combo(d, np.zeros(1), np.zeros(1), 1e-3, 1.0) is None
    assert _definition(d, np.zeros(1), np.zeros(1), 1e-3, 1.0) is None


@pytest.mark.parametrize("offset, feasible", [(0.5, True), (3.0, False)])
def test_the_slack_is_feas_relative_to_the_scale(offset, feasible):
    """x1 = x = 0 and z = 0, on a piece that starts offset * _FEAS above z: inside the slack _FEAS (scale + |sol|)
    at 0.5, outside at 3 (a slack ten times too loose would accept both)."""
    d = LureData(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
                 np.zeros(1), ((Line(0.0, 0.0, offset * _FEAS, 1.0),),))
    got = _small_step_combo(d, np.zeros(1), np.zeros(1), 1e-3, 1.0)
    assert (got is not None) == feasible
