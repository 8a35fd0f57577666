"""ExactTrajectory.on_rows (the exact states at a trajectory's rows, walked beside the segments, each row advanced
from the previous one by one cached exponential) against ExactTrajectory.state (each time on its own: the
segment found by bisection, one exponential from the segment's start).

The instance is the theorem5 counterexample kept in tests/theorems/data/event_before_row (an observer over an
LCS with input jumps, many events, state jumps), on the rows of the step h = 1/500, of h/16 and of the grid 9 h/32
that is not nested in h's.  Tolerance: a row is reached from its segment's start by at most as many products
as there are rows (16,003 at h/16), with exponentials of norm about 1, each rounding at about 1e-16, so the two
routes agree to well below 1e-11 (1 + max |x|); measured: 1.3e-14 at h, 1.1e-13 at h/16 (12 segments, 2 jumps at
t > 0).  A row read one grid point off is 2.7e-3 away (the negative control)."""
import json
from fractions import Fraction as F
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from workbench import load_system, simulate
from workbench.model.signals import parse_input_spec
from workbench.oracle import exact_trajectory, observer_data

pytestmark = pytest.mark.theorem5

DATA = Path(__file__).resolve().parents[1] / "theorems" / "data" / "event_before_row"
H, THETA, TOL = F(1, 500), F(1, 2), 1e-11


def _case():
    s = load_system(DATA / "system.toml")
    witness = json.loads((DATA / "observer.cert.json").read_text())["witness"]
    L, K = ([[F(v) for v in row] for row in witness[k]] for k in ("L", "K"))
    u = parse_input_spec(str(DATA / "input.toml"), t_end=2, dim=1)
    ex = exact_trajectory(observer_data(s, L, K), u, 2, np.array([float(v) for v in (*s.x0, *s.xhat0)]))
    return s, u, (L, K), ex


def _by_state(ex, rows) -> np.ndarray:
    D = int(rows.denom)
    return np.array([ex.state(F(int(t), D), "+" if post else "-") for t, post in zip(rows.t_int, rows.post_jump)])


@pytest.mark.parametrize("h", [H, H / 16, H * F(9, 32)])
def test_the_rows_are_the_states_at_their_times(h):
    s, u, gains, ex = _case()
    traj = simulate(s, u, 2, h, theta=THETA, observer=gains)
    assert len(ex.segments) > 10 and any(t > 0 for t, _, _ in ex.jumps)        # events and jumps to walk past
    assert np.any(traj.post_jump)
    got, want = ex.on_rows(traj), _by_state(ex, traj)
    scale = 1.0 + float(np.max(np.abs(want)))
    assert float(np.max(np.abs(got - want))) <= TOL * scale


def test_negative_control_a_row_read_at_the_next_time_is_seen():
    """The same comparison with one row's time moved to the next grid point: that row's state is another one."""
    s, u, gains, ex = _case()
    traj = simulate(s, u, 2, H, theta=THETA, observer=gains)
    k = len(traj.t_int) // 3
    moved = SimpleNamespace(t_int=list(traj.t_int), denom=traj.denom, post_jump=np.asarray(traj.post_jump))
    assert not moved.post_jump[k] and not moved.post_jump[k + 1]
    moved.t_int[k] = traj.t_int[k + 1]
    got, want = ex.on_rows(moved), _by_state(ex, traj)
    scale = 1.0 + float(np.max(np.abs(want)))
    assert float(np.max(np.abs(got - want))) > 1e3 * TOL * scale
