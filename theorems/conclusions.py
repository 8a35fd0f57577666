"""The numerical conclusions shared by the observer results: the discrete analogues of (36), (47), (50)
along a simulated trajectory (tolerances: :mod:`theorems.bounds`)."""
from __future__ import annotations

from fractions import Fraction

import numpy as np

from workbench.errors import StepError

from .bounds import continuous_ratio, observer_bound, p_norm, step_allowance
from .campaigns import Outcome
from .instances import ObserverInstance, hypotheses_of_observer

__all__ = ["simulate_or_outcome", "decay_outcome", "decay_conclusion", "jump_outcome", "jump_conclusion",
           "with_integrator_checks", "error_changing_jumps", "E_CHANGE_TOL"]


def simulate_or_outcome(inst: ObserverInstance, hyps):
    """(trajectory, None), or (None, a failed Outcome) when a step has no unique solution.

    Parameters
    ----------
    inst : theorems.instances.ObserverInstance
        The instance.
    hyps : list of certificates.Claim
        The hypotheses to report with the outcome.

    Returns
    -------
    tuple
    """
    try:
        return inst.simulate(), None
    except StepError as exc:
        return None, Outcome(False, float("inf"), float("inf"), f"no unique solution of a step: {exc}", hyps)


def decay_outcome(inst: ObserverInstance, hyps=None, *, jumps_expected: bool = False) -> Outcome:
    """Simulate, then :func:`decay_conclusion`.

    Parameters
    ----------
    inst : theorems.instances.ObserverInstance
        The instance.
    hyps : list of certificates.Claim, optional
        The hypotheses (default: the observer's).
    jumps_expected : bool
        The result is about jumps (an instance without a jump at t > 0 is vacuous).

    Returns
    -------
    theorems.campaigns.Outcome
    """
    hyps = hyps if hyps is not None else hypotheses_of_observer(inst)
    traj, fail = simulate_or_outcome(inst, hyps)
    if fail:
        return fail
    return with_integrator_checks(decay_conclusion(traj, inst, hyps), traj, inst, jumps_expected=jumps_expected)


def with_integrator_checks(out: Outcome, traj, inst: ObserverInstance, *, jumps_expected: bool = False) -> Outcome:
    """The theorem's outcome with the harness's checks of the integrator added
    (:func:`theorems.integrator_checks.observer_integrator_check`): the scheme row by row, the accuracy against the
    exact reference, the continuous bound on the exact trajectory; and the jumps checked (an instance of a
    result about jumps with no jump at t > 0 is vacuous).

    Parameters
    ----------
    out : theorems.campaigns.Outcome
        The theorem's conclusion on ``traj``.
    traj : workbench.simulation.Trajectory
        The campaign's trajectory.
    inst : theorems.instances.ObserverInstance
        The instance.
    jumps_expected : bool
        The result is about jumps (Lemma 6, Theorem 5): no jump at t > 0 makes the instance vacuous.

    Returns
    -------
    theorems.campaigns.Outcome
    """
    from .integrator_checks import observer_integrator_check

    ic = observer_integrator_check(traj, inst)
    out.jumps = sum(1 for j in traj.jumps if j.t > 0)
    # a jump that moves x and x_hat by the same vector leaves ||e||_P as it was and checks nothing of (47): only
    # jumps that change e make an instance of a result about jumps non-vacuous (issue 24; the campaigns draw their
    # paths evenly and without hypothesis's targeted phase, which had made this share swing from 5% to 50%)
    out.jumps_changing_e = error_changing_jumps(traj)
    out.vacuous = jumps_expected and out.jumps_changing_e == 0
    out.accuracy, out.exact_bound, out.scheme = ic.accuracy, ic.exact_bound, ic.scheme.worst
    if not ic.holds:
        out.holds = False
        out.detail = f"{out.detail}; {ic.detail()}" if out.detail else ic.detail()
    return out


# a jump whose e moves by less than this (relative to 1 + |x|) leaves e as it was: the integrator's own jump threshold
# (workbench.simulation.stepper.JUMP_TOL = 1e-12) times 1000 for the roundoff of the two projections
E_CHANGE_TOL = 1e-9


def error_changing_jumps(traj) -> int:
    """The jumps at t > 0 that change e = x - x_hat (the ones a result about jumps speaks of).

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        Plant and observer rows.

    Returns
    -------
    int
    """
    count = 0
    for j in traj.jumps:
        if j.t > 0 and j.error_pre is not None:
            scale = 1.0 + float(np.max(np.abs(j.x_pre)))
            if float(np.max(np.abs(j.error_post - j.error_pre))) > E_CHANGE_TOL * scale:
                count += 1
    return count


def _constants(inst: ObserverInstance):
    m = inst.certificate.margins
    return (float(m["decay_rate_lower"]), float(m["lambda_max_P_upper"]),
            float(m["lambda_max_P_upper"] / m["lambda_min_P_lower"]), float(m["lambda_min_P_lower"]))


def decay_conclusion(traj, inst: ObserverInstance, hyps=()) -> Outcome:
    """The discrete analogue of (36)/(50) along ``traj`` (steps and jumps), with the certificate's P and rate.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        Plant and observer rows.
    inst : theorems.instances.ObserverInstance
        The instance.
    hyps : list of certificates.Claim
        The hypotheses to report with the outcome.

    Returns
    -------
    theorems.campaigns.Outcome
    """
    start = 1 if len(traj.post_jump) > 1 and traj.post_jump[1] else 0
    rate, lam_max, kappa, lam_min = _constants(inst)
    P = inst.certificate.float("P")
    theta = float(inst.theta)
    growth = 0.0
    if theta < 1:          # the theta-scheme's analogue (theorems/theorem4.py) needs ||A - L C||_P
        L = np.array([[float(Fraction(v)) for v in row] for row in inst.used_gains[0]], dtype=float).reshape(inst.system.n, -1)
        growth = p_norm(inst.system.num("A") - L @ inst.system.num("C"), P)
    bound = observer_bound(traj, P, rate, lam_max, inst.system.num("H"), start=start, theta=theta, growth=growth)
    cr = continuous_ratio(traj, rate, kappa, lam_min, start=start)
    cra = continuous_ratio(traj, rate, kappa, lam_min, start=start, tolerances=bound.tolerances)
    bad = bound.violations
    detail = f"{len(bad)} rows violate the discrete bound (first at t = {bad[0]})" if bad else "bound holds"
    return Outcome(bound.holds, bound.worst, cr, detail, hyps, steps=int(np.sum(~traj.post_jump)),
                   continuous_over_allowance=cra, row_ratios=None if bound.holds else bound.ratios)


def jump_outcome(inst: ObserverInstance, hyps=None) -> Outcome:
    """Simulate, then :func:`jump_conclusion`.

    Parameters
    ----------
    inst : theorems.instances.ObserverInstance
        The instance.
    hyps : list of certificates.Claim, optional
        The hypotheses.

    Returns
    -------
    theorems.campaigns.Outcome
    """
    hyps = hyps if hyps is not None else hypotheses_of_observer(inst)
    traj, fail = simulate_or_outcome(inst, hyps)
    if fail:
        return fail
    return with_integrator_checks(jump_conclusion(traj, inst, hyps), traj, inst, jumps_expected=True)


def jump_conclusion(traj, inst: ObserverInstance, hyps=()) -> Outcome:
    """(47): e^T P e does not increase across any jump of ``traj``.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        Plant and observer rows.
    inst : theorems.instances.ObserverInstance
        The instance.
    hyps : list of certificates.Claim
        The hypotheses to report with the outcome.

    Returns
    -------
    theorems.campaigns.Outcome
    """
    P = inst.certificate.float("P")
    rate, lam, kappa, lam_min = _constants(inst)
    worst, bad = 0.0, []
    H = inst.system.num("H")
    for j in traj.jumps:
        em, ep = j.error_pre, j.error_post
        nm, npost = float(np.sqrt(em @ P @ em)), float(np.sqrt(ep @ P @ ep))
        scale = 1 + max(np.max(np.abs(j.x_pre)), np.max(np.abs(j.xhat_pre)), np.max(np.abs(j.x_post)),
                        np.max(np.abs(j.xhat_post)))
        qs = 1 + max(np.max(np.abs(H @ j.x_post)), np.max(np.abs(H @ j.xhat_post)))
        dp = max(np.max(np.abs(j.x_pre - j.x_post)), np.max(np.abs(j.xhat_pre - j.xhat_post)))
        tol = float(step_allowance(inst.system.n, lam, scale, qs, dp))
        worst = max(worst, npost / (nm + tol))
        if npost > nm + tol:
            bad.append(float(j.t))
    detail = (f"e^T P e increases at {len(bad)} of {len(traj.jumps)} jumps (first at t = {bad[0]})" if bad
              else f"(47) holds at all {len(traj.jumps)} jumps")
    return Outcome(not bad, worst, continuous_ratio(traj, rate, kappa, lam_min), detail, hyps,
                   steps=int(np.sum(~traj.post_jump)))
