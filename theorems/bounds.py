"""Discrete analogues of the paper's decay bounds, checked row by row with derived tolerances: one
implementation for the observers (36)/(47)/(50), the loops (53)/Theorem 7 and the Section 6 reproduction.

The implicit scheme's analogue (derived in theorems/theorem4.py and theorems/theorem7.py): with a storage
V = ||v||_W^2 and a certified P-norm rate nu (Q - 2 nu W >= 0),
    ||v_{k+1}||_W <= ||v_k||_W / (1 + h_k nu)   on a step of length h_k,
    ||v(t+)||_W <= ||v(t-)||_W                    at a jump ((47)),
each up to a per-row tolerance tol_k, which :func:`discrete_bound` returns with its verdict.

Tolerances (the harness's own, derived and fixed; never imported from the integrator):
* the harness assumes the one-step problems were solved to ``ACCEPTANCE`` = 1e-12 relative to 1 + |q|
  (a pair (z, p) within that distance of its graph piece); the linear algebra of a step on n states adds
  ``(4 n^2 + 64) eps`` relative to the largest state entry;
* a pair accepted within ACCEPTANCE of the graph perturbs the monotonicity term (z - z_hat)^T (p - p_hat)
  >= 0 of the proofs by at most 2 ACCEPTANCE (1 + |q|) |p - p_hat|, and ||e||^2 <= a ||e|| + b implies
  ||e|| <= a + sqrt(b); hence the per-step allowance
      tol_k = sqrt(lambda_max(W)) [ (ACCEPTANCE + (4 n^2 + 64) eps) S_k + sqrt(2 ACCEPTANCE Q_k |dp_k|) ]
  with S_k the largest state entry at t_k, t_{k+1} (plus 1) and Q_k = 1 + max |z|, |z_hat|.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ACCEPTANCE", "EPS", "DiscreteBound", "step_allowance", "row_allowances", "discrete_bound", "observer_bound",
           "continuous_ratio", "p_norm"]

EPS = float(np.finfo(float).eps)
ACCEPTANCE = 1e-12


def step_allowance(n: int, lam_max: float, states_scale, q_scale, dp):
    """The per-row tolerance tol_k of the module docstring.

    Parameters
    ----------
    n : int
        Number of states of the stored vector.
    lam_max : float
        An upper bound of lambda_max(W).
    states_scale, q_scale, dp : float or numpy.ndarray
        S_k, Q_k and |dp_k| of the module docstring, per row.

    Returns
    -------
    float or numpy.ndarray
        tol_k, per row.
    """
    lin = ACCEPTANCE + (4 * n * n + 64) * EPS
    return math.sqrt(lam_max) * (lin * states_scale + np.sqrt(2 * ACCEPTANCE * q_scale * dp))


def row_allowances(n: int, lam_max: float, states_scale: np.ndarray, q_scale: np.ndarray, dp: np.ndarray, *,
                   start: int = 0) -> np.ndarray:
    """tol_k of every row k > ``start`` (0 up to it), with S_k and Q_k the larger of the step's two rows.

    Parameters
    ----------
    n, lam_max : int and float
        As for :func:`step_allowance`.
    states_scale, q_scale, dp : numpy.ndarray
        Per row: the states' scale, Q and |dp| (S_k = max(states_scale[k], states_scale[k - 1]), the same for Q).
    start : int
        The first row of the bound.

    Returns
    -------
    numpy.ndarray
        tol_k per row, as :func:`step_allowance` gives it row by row (the same floating-point operations).
    """
    tols = np.zeros(len(states_scale))
    k = np.arange(start + 1, len(states_scale))
    if k.size:
        tols[k] = step_allowance(n, lam_max, np.maximum(states_scale[k], states_scale[k - 1]),
                                 np.maximum(q_scale[k], q_scale[k - 1]), dp[k])
    return tols


@dataclass(frozen=True)
class DiscreteBound:
    """The verdict of :func:`discrete_bound`: the worst ratio ||v_{k+1}||_W / (allowed_k + tol_k) (<= 1
    exactly when every row passes), the times of the rows that violate it, the norms and the tolerances."""

    worst: float
    violations: tuple
    norms: np.ndarray
    tolerances: np.ndarray
    ratios: np.ndarray | None = None      # per row (0 before ``start``)

    @property
    def holds(self) -> bool:
        """True when no row violates the bound."""
        return not self.violations


def discrete_bound(t: np.ndarray, norms: np.ndarray, post_jump: np.ndarray, rate: float, tolerances: np.ndarray,
                   *, start: int = 0, forcing: float = 0.0, theta: float = 1.0, growth: float = 0.0,
                   spread: float = 0.0) -> DiscreteBound:
    """Check ||v_{k+1}||_W <= (||v_k||_W (1 + h_k (1 - theta) a) + h_k c) / (1 + h_k theta nu) + tol_k on steps and
    ||v(t+)||_W <= ||v(t-)||_W + tol_k at jumps, for the rows after ``start`` (c = ``forcing``: 0 for the paper's
    bounds, gamma_v v_max + gamma_d d_max under noise, theorems/noise_iss.py; a = ``growth``, the W-norm of the
    error dynamics, which enters only for theta < 1: theorems/theorem4.py derives the bound).

    With ``spread`` s > 0 (the extended observer under noise, theorems/noise_extended.py: s = kappa delta v_max)
    a step satisfies (1 + h theta nu) x^2 <= beta x + h s with x = ||v_{k+1}||_W and beta the numerator above, so
    the bound is the quadratic's positive root (beta + sqrt(beta^2 + 4 (1 + h theta nu) h s)) / (2 (1 + h theta
    nu)); at s = 0 it is the bound above (computed as before, so s = 0 changes no float).

    Parameters
    ----------
    t : numpy.ndarray
        Row times (a jump time appears twice).
    norms : numpy.ndarray
        ||v||_W per row.
    post_jump : numpy.ndarray of bool
        True on the post-jump row of a jump.
    rate : float
        The certified P-norm rate nu.
    tolerances : numpy.ndarray
        tol_k per row (:func:`step_allowance`).
    start : int
        The first row the bound starts from (e.g. the post-jump row of an inadmissible initial state).
    forcing : float
        c, the bound on the forcing term's P-norm.
    theta : float
        The scheme's theta (1: the implicit scheme of the paper's analogue).
    growth : float
        a, an upper bound of ||A_L||_W (used only when theta < 1).
    spread : float
        s, the constant term of the extended observer's step inequality (0 otherwise).

    Returns
    -------
    DiscreteBound
    """
    t, norms, tolerances = (np.asarray(a, dtype=float) for a in (t, norms, tolerances))
    post = np.asarray(post_jump, dtype=bool)
    ratios = np.zeros(len(t))
    if len(t) > start + 1:
        k = np.arange(start + 1, len(t))
        dt = np.where(post[k], 0.0, t[k] - t[k - 1])
        beta = norms[k - 1] * (1.0 + dt * (1.0 - theta) * growth) + dt * forcing
        denom = 1.0 + dt * theta * rate
        allowed = beta / denom if spread <= 0 else (beta + np.sqrt(beta * beta + 4 * denom * dt * spread)) / (2 * denom)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = norms[k] / (allowed + tolerances[k])
        r = np.where(np.isnan(r), 0.0, r)
        ratios[k] = r
        bad = tuple(float(x) for x in t[k][norms[k] > allowed + tolerances[k]])
    else:
        bad = ()
    worst = float(np.max(ratios)) if len(ratios) else 0.0
    return DiscreteBound(worst, bad, norms, tolerances, ratios)


def observer_bound(traj, P: np.ndarray, rate: float, lam_max: float, H: np.ndarray, *, start: int = 0,
                   forcing: float = 0.0, theta: float = 1.0, growth: float = 0.0, spread: float = 0.0) -> DiscreteBound:
    """The discrete analogue of (36)/(50) for the error e = x - x_hat of a trajectory with an observer.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        Plant and observer rows, with their impulses p and p_hat.
    P : numpy.ndarray
        The certified storage of the error (float view).
    rate : float
        The certified rate nu (Q - 2 nu P >= 0).
    lam_max : float
        An upper bound of lambda_max(P).
    H : numpy.ndarray
        The plant's H (the scale of z in the tolerance).
    start : int
        First row of the bound.
    forcing : float
        c of :func:`discrete_bound` (0 without noise).
    theta, growth : float
        The scheme's theta and a bound of ||A_L||_P (:func:`discrete_bound`, :func:`p_norm`).
    spread : float
        s of :func:`discrete_bound` (0 but for the extended observer under noise).

    Returns
    -------
    DiscreteBound

    References
    ----------
    Brogliato & Heemels, (36), (47), (50); the discrete analogue is derived in theorems/theorem4.py.
    """
    e = traj.e
    norms = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", e, P, e), 0.0))
    scale_x = np.maximum(np.max(np.abs(traj.x), axis=1), np.max(np.abs(traj.xhat), axis=1))
    zq = 1 + np.maximum(np.max(np.abs(traj.x @ H.T), axis=1), np.max(np.abs(traj.xhat @ H.T), axis=1))
    dp = np.max(np.abs(traj.p - traj.phat), axis=1)
    tols = row_allowances(e.shape[1], lam_max, scale_x + 1.0, zq, dp, start=start)
    return discrete_bound(traj.tf, norms, traj.post_jump, rate, tols, start=start, forcing=forcing, theta=theta,
                          growth=growth, spread=spread)


# a float spectral norm is within a few ulps of the true one (LAPACK's SVD is backward stable); 1e-10 of room
# covers that and the Cholesky factor's rounding with a margin, and loosens the bound by 1e-10 h |e| only
P_NORM_ROOM = 1e-10


def p_norm(A: np.ndarray, P: np.ndarray) -> float:
    """An upper bound of ||A||_P = max ||A v||_P / ||v||_P = ||R A R^-1||_2 with P = R^T R.

    Parameters
    ----------
    A, P : numpy.ndarray
        The matrix and the (positive definite) storage.

    Returns
    -------
    float
    """
    R = np.linalg.cholesky(P).T
    M = R @ A @ np.linalg.inv(R)
    return float(np.linalg.norm(M, 2)) * (1.0 + P_NORM_ROOM)


def continuous_ratio(traj, rate: float, kappa: float, lam_min: float, *, start: int = 0,
                     tolerances: np.ndarray | None = None) -> float:
    """max ||e(t)|| / (sqrt(kappa) ||e(0)|| exp(-nu t)), the bound (36)/(50) with certified constants.

    A discrete trajectory decays by prod (1 + h_k nu)^{-1} >= exp(-nu t), so its ratio may exceed 1 by the
    allowance exp(nu t_k) prod_{j <= k} (1 + h_j nu)^{-1} (<= exp(nu^2 h t / 2)), which tends to 1 as h -> 0.
    With ``tolerances`` (of :func:`observer_bound`) the ratio is taken over that allowance plus the
    accumulated tolerances and the float error of evaluating the bound ((k + 8) eps): it is then <= 1 when
    the discrete bound holds.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The trajectory (with an observer).
    rate : float
        nu.
    kappa : float
        lambda_max(P) / lambda_min(P) (upper bound).
    lam_min : float
        A lower bound of lambda_min(P).
    start : int
        First row.
    tolerances : numpy.ndarray, optional
        The per-row tolerances of the discrete bound.

    Returns
    -------
    float
    """
    e = traj.e[start:]
    t = traj.tf[start:]
    e0 = float(np.linalg.norm(e[0]))
    if e0 == 0:
        return 0.0
    norms = np.linalg.norm(e, axis=1)
    if tolerances is not None:
        steps = np.where(traj.post_jump[start:], 0.0, np.r_[0.0, np.diff(t)])
        bound = math.sqrt(kappa) * e0 * np.cumprod(1.0 / (1.0 + steps * rate))
        bound = bound + np.cumsum(tolerances[start:]) / math.sqrt(lam_min)
        fl = 1.0 + (np.arange(len(bound)) + 8) * EPS
        return float(np.max(norms / (bound * fl)))
    log_bound = np.log(math.sqrt(kappa) * e0) - rate * t
    with np.errstate(divide="ignore"):
        return float(np.max(np.exp(np.log(norms) - log_bound)))
