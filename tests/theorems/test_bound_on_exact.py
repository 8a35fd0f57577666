"""The continuous bound on the exact trajectory (theorems.integrator_checks._bound_on_exact): what it accepts and
what it refuses, on trajectories made by hand so that the truth is known.

The check is ||e(t)||_P <= exp(-nu t) ||e(0+)||_P to a relative CONTINUOUS_RTOL, above an absolute roundoff floor
BOUND_FLOOR sqrt(lambda_max(P)) (1 + max |x|).  The floor is in ||.||_P's units: the campaign's theorem4 run with
seed 1 drew x_hat(0) = x(0), the oracle's stacked trajectory then carries ||e||_P = 4.2e-14 of roundoff with
lambda_max(P) = 28, and a floor in Euclidean units (the earlier 1e-14 (1 + max |x|)) called that a violation.
"""
from types import SimpleNamespace

import numpy as np
import pytest

from theorems.integrator_checks import CONTINUOUS_RTOL, _bound_on_exact

pytestmark = [pytest.mark.theorem4, pytest.mark.theorem5]

N = 2
P = np.diag([28.0, 1.0])       # lambda_max(P) = 28, as in the campaign's instance
NU = 0.5


def _trajectory(e_of_t, x_scale=1.0, jumps=()):
    """A fake exact trajectory: plant x(t) = x_scale (1, 1), observer x(t) - e(t), sampled at 41 times in [0, 2]."""
    ts = np.linspace(0.0, 2.0, 41)
    x = np.full((len(ts), N), x_scale)
    e = np.array([e_of_t(t) for t in ts])
    xs = np.hstack([x, x - e])
    return SimpleNamespace(sample=lambda per_segment: (ts, xs), jumps=list(jumps))


def test_decay_at_the_rate_passes_and_slower_decay_fails():
    e0 = np.array([1e-3, 2e-3])
    at_rate = _trajectory(lambda t: e0 * np.exp(-NU * t))
    assert _bound_on_exact(at_rate, N, P, NU) <= 1.0
    slower = _trajectory(lambda t: e0 * np.exp(-0.9 * NU * t))     # the rate missed by 10%
    assert _bound_on_exact(slower, N, P, NU) > 1.0


def test_roundoff_from_a_zero_initial_error_is_not_a_violation():
    # e(0) = 0 exactly, then e of 1e-14 |x| along the first (largest-weight) axis: ||e||_P = sqrt(28) 1e-14,
    # below the floor sqrt(28) 1e-12 (1 + 1); the earlier floor 1e-14 (1 + 1) would call it a violation
    tiny = _trajectory(lambda t: np.array([1e-14 * min(t, 1.0), 0.0]))
    assert _bound_on_exact(tiny, N, P, NU) <= 1.0


def test_a_real_error_from_a_zero_initial_error_is_a_violation():
    # e(0) = 0 and e grows to 1e-9 |x|: three orders above the floor, an observer that drifts from the plant
    drift = _trajectory(lambda t: np.array([1e-9 * t, 0.0]))
    assert _bound_on_exact(drift, N, P, NU) > 100.0


def test_the_floor_scales_with_the_state():
    # the same absolute error passes beside a large state and fails beside a small one
    err = lambda t: np.array([1e-10 * min(t, 1.0), 0.0])
    assert _bound_on_exact(_trajectory(err, x_scale=1e3), N, P, NU) <= 1.0
    assert _bound_on_exact(_trajectory(err, x_scale=1.0), N, P, NU) > 1.0


def test_a_jump_that_raises_the_error_fails_and_one_that_keeps_it_passes():
    e0 = np.array([1e-3, 0.0])
    x = np.ones(N)
    keep = (1.0, np.concatenate([x, x - e0]), np.concatenate([x, x - e0]))
    raise_ = (1.0, np.concatenate([x, x - e0]), np.concatenate([x, x - e0 * (1 + 1e3 * CONTINUOUS_RTOL)]))
    flat = lambda t: e0 * np.exp(-NU * t)
    assert _bound_on_exact(_trajectory(flat, jumps=[keep]), N, P, NU) <= 1.0
    assert _bound_on_exact(_trajectory(flat, jumps=[raise_]), N, P, NU) > 1.0
