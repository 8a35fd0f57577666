"""Lemma 2 (Section 4.1.1): well-posedness of the basic observer, time-independent rho.

Statement.  Consider (13) and the basic observer (17), with (A - LC, G, H) strictly passive,
G of full column rank and Assumption 1.  For a locally AC input u and a locally AC solution x of
(13) with x(0) in dom(rho o H), the observer (17) has a unique locally AC solution on [0, inf) for
every x_hat(0) in dom(rho o H).  (Proof: xi = P^{1/2} x_hat turns (17) into (33), a maximal
monotone inclusion, Theorem 1.)

Hypotheses (exact): the kernel's verdict on (P, L, K = 0, Q) and rank G; rho maximal monotone.
Conclusion checked: every one-step problem of the observer has a solution giving a unique state
(the step solver enumerates all graph pieces when uniqueness is not guaranteed) and H x_hat stays
in dom rho at every grid point (to the harness's ACCEPTANCE, theorems.bounds).
Negative control: a non-monotone rho (a relay pointing the wrong way, or w = -c z), for which
steps lose uniqueness.
"""
from __future__ import annotations

import numpy as np

from .bounds import ACCEPTANCE

from .campaigns import Outcome, campaign_for
from .instances import ObserverInstance, hypotheses_of_observer, observer_instances
from .conclusions import simulate_or_outcome

NAME = "lemma2"
NEGATIVE = "a non-monotone rho"


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    return observer_instances(form="lure", extended=False, jumps=False,
                              maps="non-monotone" if negative else "monotone", broken="rho" if negative else "")


def hypotheses(inst: ObserverInstance):
    """The result's hypotheses as claims (the exact ones from the kernel's verdict)."""
    return hypotheses_of_observer(inst)


def in_domain(rho, z: np.ndarray, scale: float = 1.0) -> bool:
    """z in dom rho, to the roundoff of forming z from terms of size ``scale`` (e.g. |H| |x|).

    Parameters
    ----------
    rho : SeparableMap
        The map.
    z : numpy.ndarray
        The point.
    scale : float
        The size of the terms z was formed from.

    Returns
    -------
    bool
    """
    from .bounds import EPS
    for zi, g in zip(z, rho.graphs):
        lo, hi = g.domain()
        tol = (ACCEPTANCE + 64 * EPS) * (1 + abs(zi) + scale)
        if not lo - tol <= zi <= hi + tol:
            return False
    return True


def check(inst: ObserverInstance) -> Outcome:
    """Simulate plant and observer (a step without a unique solution fails), then :func:`conclusion`."""
    hyps = hypotheses(inst)
    traj, fail = simulate_or_outcome(inst, hyps)
    return fail or conclusion(traj, inst, hyps)


def conclusion(traj, inst: ObserverInstance, hyps=None) -> Outcome:
    """H x_hat in dom rho at every row of ``traj`` (to the roundoff of forming it)."""
    hyps = hypotheses(inst) if hyps is None else hyps
    H = inst.system.num("H")
    nH = float(np.abs(H).sum(axis=1).max())
    for k, xh in enumerate(traj.xhat):
        if not in_domain(inst.rho, H @ xh, nH * float(np.abs(xh).max())):
            return Outcome(False, detail=f"H x_hat leaves dom rho at t = {traj.tf[k]}", hypotheses=hyps)
    return Outcome(True, None, None, "every observer step uniquely solvable, H x_hat in dom rho", hyps)


campaign = campaign_for(NAME, instances, check)
