"""A false alarm of the harness's scheme check, found by the 1000-example theorem4 campaign at seed 1 (example 505):
an unstable plant reaches |x1| ~ 1e5 while x2 cancels to ~1e-12 from terms of 1e5 (x_free and W G p), and the
complementarity component z1 = 2 x2 reads -1.8e-12.  The check scaled z's roundoff by |H| |x_{k+1}| ~ 1e-12 and
reported (z, p) off the graph by 56.6 x its tolerance; z's roundoff is that of the terms x_{k+1} is summed from.
The check now scales by them (theorems/scheme.py) and passes this run, while the zoo's scheme bugs still fail it."""
from fractions import Fraction as Fr

import numpy as np
import pytest

from theorems.scheme import scheme_check
from workbench.model.mappings import SeparableMap, complementarity, monotone_piecewise_linear
from workbench.model.signals import Piece, PiecewiseAffine
from workbench.model.systems import system_from_arrays
from workbench.oracle import observer_data
from workbench.simulation import simulate

pytestmark = pytest.mark.theorem4


def _case():
    s = system_from_arrays([["203/24", "-1/24"], ["23/4", "-4"]], [[0, 1], [1, 0]], [[0, 2], [12, 0]], [[3, 0]],
                           B=[[1], [3]], form="lure", x0=[0.41666666666666663, 3.75],
                           xhat0=[-0.20833333333333331, 5.0])
    rho = SeparableMap((complementarity(), monotone_piecewise_linear([2.0], [0.0, 1.0], [2.0], 1.0)))
    u = PiecewiseAffine([Piece(Fr(0), (Fr(-2),), (Fr(0),)), Piece(Fr(5, 32), (Fr(-2),), (Fr(1),)),
                         Piece(Fr(13, 16), (Fr(-43, 32),), (Fr(-2),)), Piece(Fr(15, 16), (Fr(-51, 32),), (Fr(2),))])
    return s, rho, u, [[Fr(3)], [Fr(3)]]


def test_cancelling_state_is_not_a_scheme_violation():
    s, rho, u, L = _case()
    tr = simulate(s, u, 2, Fr(1, 100), rho=rho, observer=(L, None))
    assert abs(tr.x[:, 0]).max() > 1e4 and abs(tr.x[159, 1]) < 1e-11        # the cancellation is there
    sc = scheme_check(tr, observer_data(s, L, rho=rho), u, 1)
    assert sc.graph <= 1 and sc.dynamics <= 1 and not sc.first_bad, (sc.graph, sc.first_bad)


def test_a_wrong_theta_on_the_same_run_still_fails():
    """Negative control: the same run checked against theta = 1/2 (the scheme it was not run with)."""
    s, rho, u, L = _case()
    tr = simulate(s, u, 2, Fr(1, 100), rho=rho, observer=(L, None))
    assert scheme_check(tr, observer_data(s, L, rho=rho), u, Fr(1, 2)).dynamics > 1


# The same kind of false alarm at a jump row, found by the 10,000-example theorem5 campaign at seed 3 (on a dask
# cluster; the counterexample files it wrote): an unstable plant reaches |x| ~ 1e9 at t = 47/32, where u jumps and
# the plant's state jumps (p = -4.9e-4) but the observer's does not.  The observer's z_hat(t+) = -0.26 is its z
# after the step before, within that step's roundoff (terms of 4.3e11); the jump row's check scaled it by
# |H| |x(t+)| = 2.1e11 and reported a jump residual of 1.2 x its tolerance.
def _jump_case():
    s = system_from_arrays([["-5051/984", "-2111/328", "-1939/656"], ["-1799/328", "3051/328", "2339/656"],
                            ["184/123", "337/41", "-391/164"]], [[-3], [1], [-3]], [[-99, 41, -144]],
                           [[-1, 3, -1], [0, -3, -3]], B=[[0], [-1], [-1]], E=[[3]], F=[1],
                           x0=[-2.3097468511309165, -2.654626509735486, 0.7869809122417077],
                           xhat0=[-0.28504536223770205, 0.0809388065613228, -0.3167170691530022])
    starts = ["0", "3/32", "1/8", "17/32", "13/16", "7/8", "29/32", "5/4", "11/8", "23/16", "47/32", "95/64",
              "191/128", "383/256", "767/512", "1535/1024"]
    values = ["0", "-177/32", "2", "5", "-5", "1", "3", "-3", "5", "-3", "-3", "1", "-2", "3", "-5", "1"]
    slopes = ["5", "0", "2", "1", "5", "1", "-5", "0", "0", "4", "-4", "-1", "-2", "1", "1", "3"]
    u = PiecewiseAffine([Piece(Fr(a), (Fr(v),), (Fr(w),)) for a, v, w in zip(starts, values, slopes)])
    L = [[Fr(0), Fr(1)], [Fr(2), Fr(-2)], [Fr(2), Fr(0)]]
    K = [[Fr(18), Fr(12)]]
    tr = simulate(s, u, 2, Fr(1, 100), theta=1, observer=(L, K))
    return s, u, L, K, tr


@pytest.mark.theorem5
def test_a_state_the_jump_does_not_move_keeps_the_roundoff_of_its_step():
    s, u, L, K, tr = _jump_case()
    k = 160
    assert tr.post_jump[k] and tr.t[k] == Fr(47, 32) and abs(tr.x[k]).max() > 1e8   # the run of the report
    assert tr.phat[k, 0] == 0 and tr.p[k, 0] != 0
    sc = scheme_check(tr, observer_data(s, L, K), u, 1)
    assert sc.holds, sc.detail()


@pytest.mark.theorem5
def test_a_post_jump_state_moved_off_the_admissible_set_still_fails():
    """Negative control on the same run: the observer's post-jump state pushed along -G by an impulse q > 0 that is
    also recorded (so x(t+) = x(t-) - G p still holds exactly): z_hat(t+) then lies 1e3 below dom rho = [0, inf),
    far beyond any roundoff, and the jump row is reported."""
    s, u, L, K, tr = _jump_case()
    data = observer_data(s, L, K)
    k = 160
    X, P = np.hstack([tr.x, tr.xhat]), np.hstack([tr.p, tr.phat])
    g = data.G[:, 1]                                             # the observer's multiplier direction
    hg = float(data.H[1] @ g)
    q = 1e3 / abs(hg)
    direction = 1.0 if hg > 0 else -1.0                          # z_hat(t+) moves by -hg * direction * q = -1e3
    P[k, 1] = direction * q
    X[k] = X[k - 1] - data.G @ P[k]
    assert float(data.H[1] @ X[k] + data.E[1] @ np.array([-3.0]) + data.F[1]) < -999     # u(47/32+) = -3
    sc = scheme_check(tr, data, u, 1, states=X, impulses=P)
    assert sc.jump > 1e3, sc.detail()


# The scheme drops a jump whose move is below 1e-12 (1 + |x_i|) in every component (workbench.simulation.engine):
# on z = 6 x1 + 6 x2 + u with G = (1, 1), x = 0 and an input step of -1.1e-11 the jump would move each component by
# 9.2e-13, so the integrator makes none and the next step absorbs it.  z(t+) at x(t-) is then 1.1e-11 off dom rho,
# beyond the check's old allowance of 10 ACCEPTANCE (1 + |H| |x| + ...) = 1.0e-11 for a row sum of |H| above 10.
def _tiny_step_run(step):
    from workbench.oracle import lure_data
    s = system_from_arrays([[0, 0], [0, 0]], [[1], [1]], [[6, 6]], [[1, 0]], B=[[0], [0]], E=[[1]], F=[0],
                           x0=[0, 0])
    u = PiecewiseAffine([Piece(Fr(0), (Fr(0),), (Fr(0),)), Piece(Fr(1), (step,), (Fr(0),))])
    return s, u, simulate(s, u, 2, Fr(1, 10)), lure_data(s)


def test_a_jump_below_the_schemes_roundoff_rule_may_be_dropped():
    s, u, tr, data = _tiny_step_run(Fr(-11, 10**12))
    assert not tr.post_jump.any() and 0 < tr.x[11, 0] < 1e-12                 # dropped, then absorbed by the step
    sc = scheme_check(tr, data, u, 1)
    assert sc.holds and not sc.missing_jumps, sc.detail()


def test_a_jump_above_the_rule_with_its_row_deleted_is_reported():
    """Negative control: a step 100 x larger moves each component by 9.2e-11, the integrator makes the jump, and
    the run with that jump row deleted (the next step absorbing it, as a dropped jump would) is reported."""
    s, u, tr, data = _tiny_step_run(Fr(-11, 10**10))
    k = int(np.flatnonzero(tr.post_jump)[0])
    assert tr.t[k] == 1 and abs(tr.x[k, 0] - 11 / 12 * 1e-10) < 1e-20
    keep = np.ones(len(tr.t), bool)
    keep[k] = False
    for name in ("x", "p", "post_jump"):
        setattr(tr, name, getattr(tr, name)[keep])
    tr.t_int = [t for t, kept in zip(tr.t_int, keep) if kept]
    sc = scheme_check(tr, data, u, 1)
    assert sc.missing_jumps == [Fr(1)], sc.detail()
