"""The numerical conclusions shared by the observer results (bounds (36), (47), (50))."""
from __future__ import annotations

import numpy as np

from workbench.integrate import StepError

from ._harness import (ObserverInstance, Outcome, check_discrete_bound, continuous_ratio, hypotheses_of_observer,
                       step_allowance)


def simulate_or_outcome(inst: ObserverInstance, hyps):
    try:
        return inst.simulate(), None
    except StepError as exc:
        return None, Outcome(False, float("inf"), float("inf"), f"no unique solution of a step: {exc}", hyps)


def decay_outcome(inst: ObserverInstance, hyps=None) -> Outcome:
    """Simulate, then :func:`decay_conclusion`."""
    hyps = hyps if hyps is not None else hypotheses_of_observer(inst)
    traj, fail = simulate_or_outcome(inst, hyps)
    if fail:
        return fail
    return decay_conclusion(traj, inst, hyps)


def decay_conclusion(traj, inst: ObserverInstance, hyps=()) -> Outcome:
    """Discrete analogue of (36)/(50) along a trajectory (steps and jumps), with the certificate's P, mu."""
    start = 1 if len(traj.post_jump) > 1 and traj.post_jump[1] else 0
    worst, bad, _ = check_discrete_bound(traj, inst, start=start)
    cr = continuous_ratio(traj, inst, start=start)
    cra = continuous_ratio(traj, inst, start=start, over_allowance=True)
    detail = f"{len(bad)} rows violate the discrete bound (first at t = {bad[0]})" if bad else "bound holds"
    return Outcome(not bad, worst, cr, detail, hyps, steps=int(np.sum(~traj.post_jump)), continuous_over_allowance=cra)


def jump_outcome(inst: ObserverInstance, hyps=None) -> Outcome:
    """Simulate, then :func:`jump_conclusion`."""
    hyps = hyps if hyps is not None else hypotheses_of_observer(inst)
    traj, fail = simulate_or_outcome(inst, hyps)
    if fail:
        return fail
    return jump_conclusion(traj, inst, hyps)


def jump_conclusion(traj, inst: ObserverInstance, hyps=()) -> Outcome:
    """(47): e^T P e does not increase across any jump of the trajectory."""
    P = inst.certificate.float("P")
    lam = float(inst.certificate.margins["lambda_max_P_upper"])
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
    return Outcome(not bad, worst, continuous_ratio(traj, inst), detail, hyps, steps=int(np.sum(~traj.post_jump)))
