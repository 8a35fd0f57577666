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

from workbench.oracle.eventdriven import (LureData, OracleError, _FEAS, _choose_mode, _mode, _pieces_holding_z,
                                         _small_step_combo,
                                         _step_problem, _valid)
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
def steps(draw, graphs=GRAPHS):
    n = draw(st.integers(1, 3))
    l_dim = draw(st.integers(1, 3))
    mat = lambda r, c: np.array(draw(st.lists(st.integers(-3, 3), min_size=r * c, max_size=r * c)),
                                float).reshape(r, c)
    kinds = [draw(st.sampled_from(sorted(graphs))) for _ in range(l_dim)]
    d = LureData(mat(n, n), mat(n, 1), mat(n, l_dim), mat(l_dim, n), np.zeros((l_dim, 1)),
                 np.array(draw(st.lists(st.integers(-2, 2), min_size=l_dim, max_size=l_dim)), float) / 2,
                 tuple(graphs[k] for k in kinds))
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
    # the trajectory's route: the problem's x- and u-independent parts built once for (d, h), then used at other
    # states and inputs (here: first at 0, then at the drawn x and u)
    problem = _step_problem(d, h)
    _small_step_combo(d, np.zeros_like(x), np.zeros_like(u), h, scale, problem)
    via_problem = _small_step_combo(d, x, u, h, scale, problem)
    if want is None:
        assert got is None and via_problem is None
        return
    assert via_problem[0] == want[1]
    np.testing.assert_array_equal(via_problem[1], got[1])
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


def _valid_combos(d, X, U, Ae, scale):
    """Every combination whose mode is valid at X, by the full enumeration the filter replaces."""
    out = []
    for combo in itertools.product(*(range(len(g)) for g in d.graphs)):
        try:
            m = _mode(d, combo, Ae, U)
        except OracleError:
            continue
        if _valid(m, X, scale):
            out.append(combo)
    return out


def _missed(keep, valid):
    return [c for c in valid if any(k not in ks for k, ks in zip(c, keep))]


@settings(max_examples=300, deadline=None)
@given(steps())
def test_the_z_filter_keeps_every_valid_combination(case):
    """_choose_mode enumerates only the pieces _pieces_holding_z keeps: no valid mode may be among those it drops
    (x on a quarter grid and F in halves put z on the maps' kinks often, where the vertical pieces are valid)."""
    d, x, u, _h = case
    X, U, Ae = np.concatenate([x, [1.0]]), u.reshape(-1, 1), np.zeros((1, 1))
    scale = 1.0 + float(np.max(np.abs(x)))
    keep = _pieces_holding_z(d, X, U, 1)
    assert _missed(keep, _valid_combos(d, X, U, Ae, scale)) == []


def test_the_z_filter_drops_the_pieces_z_is_not_on_and_a_stricter_one_would_miss_a_mode():
    """A relay (pieces: w = -a on z <= 0, the vertical z = 0, w = a on z >= 0) at z = 1/2 keeps only the upper
    piece; at z = 0 it keeps all three.  Negative control of the property above: at z = 0 at rest the vertical
    piece is the valid mode, and a filter asking z strictly inside a piece (dropping the pieces z is on the end
    of) misses it."""
    relay = GRAPHS["relay"]
    d = LureData(np.zeros((1, 1)), np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
                 np.zeros(1), (relay,))
    U, Ae = np.zeros((1, 1)), np.zeros((1, 1))
    upper = [k for k, pc in enumerate(relay) if isinstance(pc, Line) and pc.z_lo == 0.0]
    assert _pieces_holding_z(d, np.array([0.5, 1.0]), U, 1) == [upper]
    assert _pieces_holding_z(d, np.array([0.0, 1.0]), U, 1) == [list(range(len(relay)))]
    valid = _valid_combos(d, np.array([0.0, 1.0]), U, Ae, 1.0)
    vertical = [k for k, pc in enumerate(relay) if not isinstance(pc, Line)]
    assert valid == [tuple(vertical)]
    strict = [[k for k, pc in enumerate(relay) if isinstance(pc, Line) and pc.z_lo < 0.0 < pc.z_hi]]
    assert _missed(strict, valid) == valid


def _by_the_step(d, x, xi, Ae, U, tscale, scale):
    """The mode choice without its first rule, written plainly: the small step's pieces when their mode is valid,
    else the valid combinations of the full enumeration (the small step's excluded), the one whose velocity is
    nearest the small step's when there are several.  ("singular", None) where the small step's mode is
    singular, as a combination or OracleError otherwise."""
    X = np.concatenate([x, xi])
    h = 1e-9 * tscale
    guess = _small_step_combo(d, x, U @ (xi + h * (Ae @ xi)), h, scale)
    if guess is not None:
        try:
            m = _mode(d, guess[0], Ae, U)
        except OracleError:
            return "singular", None
        if _valid(m, X, scale):
            return m.combo, m
    valid = [c for c in _valid_combos(d, X, U, Ae, scale) if guess is None or c != guess[0]]
    if not valid:
        return OracleError, None
    if guess is None or len(valid) == 1:
        return valid[0], None
    v_step = (guess[1] - x) / h
    return min(valid, key=lambda c: float(np.linalg.norm(_mode(d, c, Ae, U).Aaug[:d.n] @ X - v_step))), None


@st.composite
def at_a_pieces_end(draw):
    """States where one piece combination holds z and component 0 sits at its piece's end: every component's
    graph is one piece that ends (w = z on z <= 0, no wall there), F puts z_0 at 0 and the others inside.  With
    the maps' maximal monotone graphs the one piece holding z is interior, hence valid, and the first rule's
    validity test is never asked; here the held piece is left at once whenever z_0 rises (no consistent mode)."""
    d, x, u, h = draw(steps(graphs={"ending": (Line(1.0, 0.0, -np.inf, 0.0),)}))
    inside = np.array([0.0] + [draw(st.integers(1, 4)) / 2 for _ in range(d.l - 1)])
    return LureData(d.A, d.B, d.G, d.H, d.E, -(d.H @ x) - inside, d.graphs), x, u, h


def _chosen(d, x, xi, Ae, U, tscale, scale, choose=_choose_mode):
    try:
        return choose(d, x, xi, Ae, U, tscale, scale).combo
    except OracleError:
        return OracleError


@settings(max_examples=300, deadline=None)
@given(st.one_of(steps(), at_a_pieces_end()))
def test_the_mode_chosen_is_the_small_steps_rules(case):
    """_choose_mode takes the one combination holding z at x without the small step when its mode is valid; the
    proposition: that is what the small step's rules choose (the first rule only saves their work).  Where the
    small step's own pieces have a singular mode (the rules raise), the choice must still be a valid mode that
    holds z at x, or an OracleError.  A first rule without its validity test fails this (tried: on the states
    at_a_pieces_end draws, where the one held piece is left at once)."""
    d, x, u, _h = case
    xi, Ae, U = np.array([1.0]), np.zeros((1, 1)), u.reshape(-1, 1)
    scale = 1.0 + float(np.max(np.abs(x)))
    want, _ = _by_the_step(d, x, xi, Ae, U, 1.0, scale)
    got = _chosen(d, x, xi, Ae, U, 1.0, scale)
    if want == "singular":
        X = np.concatenate([x, xi])
        assert got is OracleError or (got in _valid_combos(d, X, U, Ae, scale)
                                      and all(k in ks for k, ks in zip(got, _pieces_holding_z(d, X, U, 1))))
        return
    assert got == want


def test_a_held_combination_whose_mode_is_not_valid_is_not_chosen():
    """Negative control of the first rule's validity test: one piece, w = z on z in [5, 6], at z = 6 with z
    rising (x' = 1): the piece holds z but its mode leaves at once, so there is no consistent mode.  A first
    rule that took the held combination without asking its validity would choose it."""
    d = LureData(np.zeros((1, 1)), np.ones((1, 1)), np.zeros((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
                 np.zeros(1), ((Line(1.0, 0.0, 5.0, 6.0),),))
    x, xi, Ae, U = np.array([6.0]), np.array([1.0]), np.zeros((1, 1)), np.ones((1, 1))
    assert _pieces_holding_z(d, np.concatenate([x, xi]), U, 1) == [[0]]
    assert _chosen(d, x, xi, Ae, U, 1.0, 7.0) is OracleError
    assert _by_the_step(d, x, xi, Ae, U, 1.0, 7.0)[0] is OracleError

    def unchecked(d, x, xi, Ae, U, tscale, scale):
        holding = _pieces_holding_z(d, np.concatenate([x, xi]), U, Ae.shape[0])
        return _mode(d, tuple(ks[0] for ks in holding), Ae, U)

    assert _chosen(d, x, xi, Ae, U, 1.0, 7.0, choose=unchecked) == (0,)


def _sliding_relay():
    """x' = 40 x - w - 1, z = 10 x, w in Sgn(z), from x(0) = 1/40 (u = 1)."""
    from fractions import Fraction

    from workbench.oracle.reading import OracleInput

    d = LureData(np.array([[40.0]]), np.array([[-1.0]]), np.array([[1.0]]), np.array([[10.0]]), np.zeros((1, 1)),
                 np.zeros(1), (graph_of_table("relay", {"amplitude": 1.0}),))
    return d, OracleInput([(Fraction(0), (Fraction(1),), (Fraction(0),))]), np.array([1 / 40])


def test_an_unstable_sliding_equilibrium_is_held():
    """While x > 0, w = 1 and x = 1/20 - e^(40 t)/40, which reaches 0 at t* = ln 2 / 40; from there the solution
    is x = 0, w = -1 (unique: the inclusion x' in 40 x - 1 - Sgn(10 x) is a monotone one plus a Lipschitz term).
    At x = 0 two modes are valid at once: w = -1 on z <= 0, where x' = 40 x (an unstable equilibrium), and the
    vertical piece, z held at 0 with w = -1 at the end of its range.  The first holds x = 0 only in exact
    arithmetic: the event's roundoff grows like e^(40 (t - t*)), 10^34 by t = 2.  The small step's rule takes
    the vertical piece (found by the campaigns: theorem4, 300 examples, seed 1, hypothesis 6.155.2, example 9,
    a relay at x = 5.6e-17 with x' = 1.9 x there).  Tolerance: the event is located to EVENT_TOL in time and
    |x'| <= 2 before it, so |x(t*)| <= 2e-13 and the vertical piece keeps it; 1e-9 is 5000 times that."""
    import math

    from workbench.oracle.eventdriven import exact_trajectory

    d, u, x0 = _sliding_relay()
    ex = exact_trajectory(d, u, 2, x0)
    t_star = math.log(2) / 40
    for t in (0.005, 0.015):
        assert abs(ex.state(t)[0] - (1 / 20 - math.exp(40 * t) / 40)) <= 1e-12
    assert [s.combo for s in ex.segments] == [(2,), (1,)]
    assert abs(float(ex.segments[1].start) + ex.segments[1].tau0 - t_star) <= 1e-12
    for t in (0.1, 1, 2):
        assert abs(ex.state(t)[0]) <= 1e-9


def test_the_first_valid_held_mode_leaves_the_unstable_equilibrium(monkeypatch):
    """Negative control of the test above: a mode choice that takes the first held combination whenever its mode
    is valid, several being held, picks w = -1 on z <= 0 at x = 0, and the reference leaves the equilibrium."""
    import workbench.oracle.eventdriven as eventdriven

    real = eventdriven._choose_mode

    def first_valid(d, x, xi, Ae, U, tscale, scale, modes=None, problems=None):
        X = np.concatenate([x, xi])
        for combo in itertools.product(*_pieces_holding_z(d, X, U, Ae.shape[0])):
            m = _mode(d, combo, Ae, U)
            if _valid(m, X, scale):
                return m
            break
        return real(d, x, xi, Ae, U, tscale, scale, modes, problems)

    monkeypatch.setattr(eventdriven, "_choose_mode", first_valid)
    d, u, x0 = _sliding_relay()
    ex = eventdriven.exact_trajectory(d, u, 2, x0)
    assert [s.combo for s in ex.segments[:2]] == [(2,), (0,)]       # w = -1 on z <= 0 taken at x = 0
    assert abs(ex.state(2)[0]) > 1e-6                               # and the roundoff grown (-8.6e11 measured)
