"""The reproduction's row matching (paper_repro.data._matched_rows), which the convergence check (h against 10 h)
and the Siconos cross-check use: the grid multiples give the same pairs as matching every row by its exact time
(a Fraction per row) and its jump flag."""
from fractions import Fraction

import numpy as np
from hypothesis import given, settings, strategies as st

from paper_repro.data import SYSTEM_FILE, _matched_rows
from workbench import load_system
from workbench.model.signals import Piece, PiecewiseAffine
from workbench.simulation import simulate
from workbench.strategies import pac_inputs

SYSTEM = load_system(SYSTEM_FILE)
L = ([[Fraction(1, 10)], [Fraction(1, 10)]], None)
ENGINES = [("fast", "fast"), ("fast", "reference"), ("reference", "fast"), ("reference", "reference")]


def _by_exact_times(a, b):
    """The definition: for every row of a, the last row of b with the same exact time and jump flag."""
    last = {(t, bool(p)): j for j, (t, p) in enumerate(zip(b.t, b.post_jump))}
    pairs = [(i, last.get((t, bool(p)))) for i, (t, p) in enumerate(zip(a.t, a.post_jump))]
    return [i for i, j in pairs if j is not None], [j for i, j in pairs if j is not None]


@settings(max_examples=30, deadline=None)
@given(u=pac_inputs(dim=1, t_end=1, max_pieces=5, jumps=True, max_amplitude=3),
       n=st.integers(5, 40), ratio=st.integers(1, 10), engines=st.sampled_from(ENGINES))
def test_matching_by_grid_multiples_is_matching_by_exact_times(u, n, ratio, engines):
    """Random inputs (breakpoints off both grids, on the fine grid only, and jumps that move the state):
    coarse step ratio / n against fine step 1 / n, each from the compiled loop (which records the rows'
    multiples) or the reference loop (which does not)."""
    fine = simulate(SYSTEM, u, 1, Fraction(1, n), x0=[1, -1], observer=L, xhat0=[0, 0], engine=engines[0])
    coarse = simulate(SYSTEM, u, 1, Fraction(ratio, n), x0=[1, -1], observer=L, xhat0=[0, 0], engine=engines[1])
    i, j = _matched_rows(coarse, fine)
    want_i, want_j = _by_exact_times(coarse, fine)
    assert i.tolist() == want_i and j.tolist() == want_j


def test_a_jump_row_meets_the_row_with_its_flag_and_a_breakpoint_its_exact_time():
    """A hand case (and the control that the flag and the off-grid rows matter): u drops from 0 to -3 at
    t = 1/2 (a jump of the LCS) and has a kink at t = 1/7, on neither grid; h = 1/10 against 1/20."""
    F = Fraction
    u = PiecewiseAffine([Piece(F(0), (F(0),), (F(7),)), Piece(F(1, 7), (F(1),), (F(-14, 5),)),
                         Piece(F(1, 2), (F(-3),), (F(0),))])
    fine = simulate(SYSTEM, u, 1, Fraction(1, 20), x0=[1, -1], observer=L, xhat0=[0, 0], engine="fast")
    coarse = simulate(SYSTEM, u, 1, Fraction(1, 10), x0=[1, -1], observer=L, xhat0=[0, 0], engine="fast")
    assert any(j.t == Fraction(1, 2) for j in coarse.jumps)
    assert (coarse.grid_k < 0).sum() == 1 and (fine.grid_k < 0).sum() == 1   # the compiled loop knows k but at 1/7
    i, j = _matched_rows(coarse, fine)
    pairs = dict(zip(i.tolist(), j.tolist()))
    for a in np.flatnonzero(np.array(coarse.t) == Fraction(1, 2)).tolist():
        assert fine.t[pairs[a]] == Fraction(1, 2) and fine.post_jump[pairs[a]] == coarse.post_jump[a]
    kink = coarse.t.index(Fraction(1, 7))
    assert coarse.grid_k[kink] < 0 and fine.t[pairs[kink]] == Fraction(1, 7)
    assert len(pairs) == len(coarse.t)            # every coarse time is on the fine grid (1/10 = 2/20)
