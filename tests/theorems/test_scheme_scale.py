"""A false alarm of the harness's scheme check, found by the 1000-example theorem4 campaign at seed 1 (example 505):
an unstable plant reaches |x1| ~ 1e5 while x2 cancels to ~1e-12 from terms of 1e5 (x_free and W G p), and the
complementarity component z1 = 2 x2 reads -1.8e-12.  The check scaled z's roundoff by |H| |x_{k+1}| ~ 1e-12 and
reported (z, p) off the graph by 56.6 x its tolerance; z's roundoff is that of the terms x_{k+1} is summed from.
The check now scales by them (theorems/scheme.py) and passes this run, while the zoo's scheme bugs still fail it."""
from fractions import Fraction as Fr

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
