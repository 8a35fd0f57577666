"""A false alarm of the accuracy check, found by the 100,000-example theorem5 campaign at seed 3 on a dask
cluster (example 41565; the files in data/event_before_row are the counterexample it wrote).  An event of the
exact trajectory lies 1.18e-5 before t = 0.162 = 9 h (h = 1/500), a row of every level the check runs (h,
9 h/32, h/16, h/64), so each level has the same error there (3.2e-6, the velocity's jump times the offset) and
the ratio was 1.42.  The check now runs one more level with a step below a quarter of that offset (h/1024) when
h/64 still fails (theorems/integrator_checks.py's docstring)."""
import json
from fractions import Fraction as F
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from theorems.integrator_checks import _event_before_a_row, _exact_error, _same_rows, observer_integrator_check
from workbench import load_system, simulate
from workbench.model.signals import parse_input_spec
from workbench.oracle import exact_trajectory, observer_data

pytestmark = pytest.mark.theorem5

DATA = Path(__file__).resolve().parent / "data" / "event_before_row"
H, THETA = F(1, 500), F(1, 2)


def _instance(gains=None):
    """The campaign's instance as the check reads it; ``gains`` (L, K) replaces the observer the runs use (the
    exact reference keeps the certificate's)."""
    s = load_system(DATA / "system.toml")
    witness = json.loads((DATA / "observer.cert.json").read_text())["witness"]
    L, K = ([[F(v) for v in row] for row in witness[k]] for k in ("L", "K"))
    u = parse_input_spec(str(DATA / "input.toml"), t_end=2, dim=1)
    run = gains or (L, K)
    inst = SimpleNamespace(system=s, u=u, u_data=None, rho=None, rho_table=None, observer_rho=None, used_gains=(L, K),
                           y_at_jumps="post", observer_uses_D=True, theta=THETA, x0=s.x0, xhat0=s.xhat0, t_end=2,
                           h=H, broken="x", certificate=SimpleNamespace(margins={}))
    inst.simulate_with = lambda *, h: simulate(s, u, 2, h, theta=THETA, observer=run)
    return inst


def test_an_event_just_before_a_row_of_every_level_is_resolved():
    inst = _instance()
    traj = inst.simulate_with(h=H)
    data = observer_data(inst.system, *inst.used_gains)
    ex = exact_trajectory(data, inst.u, 2, np.array([float(v) for v in (*inst.x0, *inst.xhat0)]))
    event = min((t for t, _ in ex.events if t < F(81, 500)), key=lambda t: F(81, 500) - t)
    assert 1e-5 < F(81, 500) - event < 1.5e-5                         # the event just before t = 0.162 = 9 h
    assert _event_before_a_row(ex, inst.simulate_with(h=H / 64), traj) == F(81, 500) - event
    check = observer_integrator_check(traj, inst)
    assert check.accuracy is not None and check.accuracy <= 1, check.accuracy


def test_an_error_that_does_not_shrink_still_fails_with_the_extra_level():
    """Negative control: the runs use L + 1/100 (the reference keeps L), an error no step size removes; every
    level, h/1024 included, keeps it, and the ratio stays above 1."""
    inst = _instance()
    L, K = inst.used_gains
    inst = _instance(([[v + F(1, 100) for v in row] for row in L], K))
    check = observer_integrator_check(inst.simulate_with(h=H), inst)
    assert check.accuracy is not None and check.accuracy > 1, check.accuracy


def test_without_the_extra_level_the_same_run_fails(monkeypatch):
    """The level is what passes it: with no room for its steps the ratio exceeds 1 (the campaign's was 1.42)."""
    import theorems.integrator_checks as checks
    monkeypatch.setattr(checks, "RESOLVE_STEPS", 0)
    inst = _instance()
    check = observer_integrator_check(inst.simulate_with(h=H), inst)
    assert check.accuracy is not None and check.accuracy > 1, check.accuracy


def test_each_level_reuses_the_exact_states_of_the_coarse_rows_only_where_its_rows_are_those():
    """The exact states at h's rows are computed once and reused by a finer level compared on those rows
    (h/16: the same times over another denominator, the same flags); a level whose rows there are not h's own
    (9 h/32 shares only the multiples of 9 h) gets its own, and the reuse never changes an error."""
    inst = _instance()
    traj = inst.simulate_with(h=H)
    data = observer_data(inst.system, *inst.used_gains)
    ex = exact_trajectory(data, inst.u, 2, np.array([float(v) for v in (*inst.x0, *inst.xhat0)]))
    exact_h = ex.on_rows(traj)
    for h in (H / 16, H * F(9, 32)):
        level = inst.simulate_with(h=h)
        assert _exact_error(ex, level, on=traj, on_exact=exact_h) == _exact_error(ex, level, on=traj)
    rows = SimpleNamespace(t_int=[2 * t for t in traj.t_int], denom=2 * traj.denom, post_jump=traj.post_jump)
    assert _same_rows(rows, traj)
    moved = SimpleNamespace(t_int=rows.t_int[:-1] + [rows.t_int[-1] + 1], denom=rows.denom, post_jump=traj.post_jump)
    flags = np.array(traj.post_jump, bool)
    flags[len(flags) // 2] ^= True
    flipped = SimpleNamespace(t_int=rows.t_int, denom=rows.denom, post_jump=flags)
    shorter = SimpleNamespace(t_int=rows.t_int[:-1], denom=rows.denom, post_jump=traj.post_jump[:-1])
    assert not any(_same_rows(r, traj) for r in (moved, flipped, shorter))


def test_an_integrator_checks_failing_parts_make_its_verdict_and_its_line():
    """IntegratorCheck.failing names each failing part (a residual beyond tolerance, a ratio above 1 or NaN; a
    ratio exactly 1, or unchecked, passes); holds is its emptiness and detail says one clause per part."""
    from theorems.integrator_checks import IntegratorCheck
    from theorems.scheme import SchemeCheck

    assert IntegratorCheck(SchemeCheck(), 1.0, 1.0).failing == [] and IntegratorCheck(SchemeCheck()).holds
    bad = IntegratorCheck(SchemeCheck(dynamics=2.0), float("nan"), 1.5)
    assert bad.failing == ["scheme", "accuracy", "exact bound"] and not bad.holds
    line = bad.detail()
    assert "not converging" in line and "ratio 1.5" in line and line.count("; ") == 2
    assert IntegratorCheck(SchemeCheck(), 1.01).failing == ["accuracy"]
    assert IntegratorCheck(SchemeCheck(), None, 1.01).detail() == ("the continuous bound fails on the exact "
                                                                 "trajectory (ratio 1.01)")
