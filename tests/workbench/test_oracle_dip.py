"""An event the exact reference used to miss, found by the 100,000-example theorem5 campaign at seed 3 on a dask
cluster (example 13975; the files in data/oracle_dip are the counterexample it wrote; FINDINGS 26).  On the
stacked plant and observer, the observer's second complementarity component is released at t = 0.41385 with
z_hat2 = 0.011 and dips below 0 from t = 0.41485 to 0.4261 (at most 1.2e-3 deep), entirely inside one cell of the
oracle's event grid (0.013 s: 8 points per unit of the mode's time scale).  The grid saw z_hat2 > 0 at both ends,
the oracle kept the mode, and its "exact" trajectory had z_hat2 = -0.0078 < 0 at t = 0.4155; the integrator,
which was right, then looked as if it did not converge (e = 4.0e-4 at h = 1/500 and 4.0e-4 at h/1024).  The
oracle now also searches the cells where z's derivative changes sign towards a bound."""
import json
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest

import workbench.oracle.eventdriven as eventdriven
from theorems.integrator_checks import _exact_error
from workbench import load_system, simulate
from workbench.model.signals import parse_input_spec
from workbench.oracle import exact_trajectory, observer_data
from workbench.oracle.reading import OracleInput

pytestmark = pytest.mark.theorem5

DATA = Path(__file__).resolve().parent / "data" / "oracle_dip"


def _case():
    s = load_system(DATA / "system.toml")
    witness = json.loads((DATA / "observer.cert.json").read_text())["witness"]
    L, K = ([[F(v) for v in row] for row in witness[k]] for k in ("L", "K"))
    u = parse_input_spec(str(DATA / "input.toml"), t_end=2, dim=1)
    x0 = np.array([float(v) for v in (*s.x0, *s.xhat0)])
    return s, u, L, K, observer_data(s, L, K), x0


def _lowest_z(ex, data, u, a, b, points=2001) -> float:
    """min over t in [a, b] (a grid of exact times) of every complementarity component's z(t) on the reference."""
    denom = 10 ** 7
    ints = [int(a * denom) + (int((b - a) * denom) * i) // (points - 1) for i in range(points)]
    _, left = OracleInput.of(u).on_grid(ints, denom)
    return min(float(np.min(data.H @ ex.state(F(t, denom)) + data.E @ v + data.F)) for t, v in zip(ints, left))


def test_the_dip_inside_one_grid_cell_is_an_event():
    s, u, L, K, data, x0 = _case()
    ex = exact_trajectory(data, u, 2, x0)
    assert _lowest_z(ex, data, u, F(41, 100), F(46, 100)) > -1e-9         # 0 <= z on the reference
    coarse = simulate(s, u, 2, F(1, 500), theta=F(1, 2), observer=(L, K))
    fine = simulate(s, u, 2, F(1, 8000), theta=F(1, 2), observer=(L, K))
    e_h, e_f = _exact_error(ex, coarse), _exact_error(ex, fine, on=coarse)
    assert e_f < e_h / 16 * 1.5, (e_h, e_f)                           # first order: e(h/16) ~ e(h) / 16


def test_without_the_search_in_the_cells_the_reference_leaves_the_cone(monkeypatch):
    """Negative control: the grid alone (the search disabled) gives the old reference, with z_hat2 < 0 by more
    than 1e-3, and the integrator's error against it does not shrink with h."""
    s, u, L, K, data, x0 = _case()
    monkeypatch.setattr(eventdriven, "_dip", lambda *args, **kwargs: None)
    ex = exact_trajectory(data, u, 2, x0)
    assert _lowest_z(ex, data, u, F(41, 100), F(46, 100)) < -1e-3
    coarse = simulate(s, u, 2, F(1, 500), theta=F(1, 2), observer=(L, K))
    fine = simulate(s, u, 2, F(1, 8000), theta=F(1, 2), observer=(L, K))
    assert _exact_error(ex, fine, on=coarse) > _exact_error(ex, coarse) / 2


# Both sides of the search, on a mode built by hand: x1 = cos(tau - 3.1875) on tau in [0, 7] (a harmonic
# oscillator, |Aaug| = 1, so the grid has 56 cells of 0.125).  Its peak sits in the middle of the cell
# [3.125, 3.25], where x1 = cos(0.0625) = 0.99805 at both ends: a bound x1 <= 0.9985 (or -x1 >= -0.9985) is left
# for 0.11 in between and holds at every grid point.
PEAK, BOUND = 3.1875, 0.9985


def _oscillator(side):
    aaug = np.zeros((4, 4))
    aaug[0, 1], aaug[1, 0] = 1.0, -1.0                   # x1' = x2, x2' = -x1; the exosystem (last two) is constant
    row = np.array([1.0, 0.0, 0.0, 0.0]) if side == "upper" else np.array([-1.0, 0.0, 0.0, 0.0])
    con = (row, -np.inf, BOUND) if side == "upper" else (row, -BOUND, np.inf)
    mode = eventdriven._Mode((0,), aaug, [con], np.zeros((1, 4)))
    return mode, np.array([np.cos(PEAK), np.sin(PEAK), 0.0, 1.0])


@pytest.mark.parametrize("side", ["upper", "lower"])
def test_a_bound_left_between_two_grid_points_is_crossed(side):
    mode, x0 = _oscillator(side)
    tau = eventdriven._crossing(mode, x0, 7.0, 1.0)
    assert tau is not None and abs(tau - (PEAK - np.arccos(BOUND))) < 1e-9, tau


@pytest.mark.parametrize("side", ["upper", "lower"])
def test_the_grid_alone_does_not_see_it(side, monkeypatch):
    """Negative control: the case is one the grid misses (the search disabled, no crossing is reported)."""
    mode, x0 = _oscillator(side)
    monkeypatch.setattr(eventdriven, "_dip", lambda *args, **kwargs: None)
    assert eventdriven._crossing(mode, x0, 7.0, 1.0) is None
