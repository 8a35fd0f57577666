"""Lemma 3 (Section 4.1.1): well-posedness of the extended observer for rho = N(S; .), S a polyhedron.

Statement.  Consider (13) and the extended observer (18) with rho = N(S; .), S = {z : M z + F >= 0}
non-empty (12) with N = 0, Assumption 1, a symmetric P > 0 with G^T P = H - K C and G of full
column rank.  For a locally AC input and a locally AC solution x with H x(0) in S, (18) has a
unique locally AC solution for every x_hat(0) with (H - K C) x_hat(0) + K y(0) in S.
(Only G^T P = H - KC with P > 0 is needed, not Q > 0.)

Here S is a box / product of intervals (M = [I; -I]), so that rho is separable.
Hypotheses (exact): P = P^T > 0, G^T P = H - K C, rank G = l (kernel).
Conclusion checked: every observer step uniquely solvable and (H - KC) x_hat + K y + E u + F in S
at every grid point (to the harness's ACCEPTANCE, theorems.bounds).
Negative control: a gain K' = K + c (C G)^T for which no P > 0 has G^T P = H - K' C
((H - K' C) G is no longer positive definite), so the observer's one-step problems lose existence
or uniqueness.
"""
from __future__ import annotations

import numpy as np

from .campaigns import Outcome, campaign_for
from .instances import ObserverInstance, hypotheses_of_observer, observer_instances
from .conclusions import simulate_or_outcome
from .lemma2 import in_domain

NAME = "lemma3"
NEGATIVE = "K with no P > 0 satisfying G^T P = H - K C"


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    return observer_instances(form="lure", extended=True, jumps=False, maps="polyhedral",
                              broken="K" if negative else "")


def hypotheses(inst: ObserverInstance):
    """The result's hypotheses as claims (the exact ones from the kernel's verdict)."""
    names = ("P == P^T", "P positive definite", "G^T P == H - K C", "G full column rank")
    return [c for c in hypotheses_of_observer(inst) if c.name in names]


def check(inst: ObserverInstance) -> Outcome:
    """Simulate plant and observer (a step without a unique solution fails), then :func:`conclusion`."""
    hyps = hypotheses(inst)
    traj, fail = simulate_or_outcome(inst, hyps)
    return fail or conclusion(traj, inst, hyps)


def conclusion(traj, inst: ObserverInstance, hyps=None) -> Outcome:
    """(H - KC) x_hat + K y + E u + F in S at every row of ``traj``."""
    hyps = hypotheses(inst) if hyps is None else hyps
    s = inst.system
    L, K = inst.used_gains
    Kf = np.array([[float(v) for v in r] for r in K])
    H, C, E, F = s.num("H"), s.num("C"), s.num("E"), s.num("F").reshape(-1)
    HK, KC = H - Kf @ C, Kf @ C
    nHK, nKC = float(np.abs(HK).sum(axis=1).max()), float(np.abs(KC).sum(axis=1).max())
    for k in range(len(traj.tf)):
        zhat = HK @ traj.xhat[k] + KC @ traj.x[k] + E @ traj.u[k] + F
        scale = nHK * float(np.abs(traj.xhat[k]).max()) + nKC * float(np.abs(traj.x[k]).max())
        if not in_domain(inst.rho, zhat, scale):
            return Outcome(False, detail=f"(H - KC) x_hat + K y leaves S at t = {traj.tf[k]}", hypotheses=hyps)
    return Outcome(True, None, None, "extended observer well posed, stays in S", hyps)


campaign = campaign_for(NAME, instances, check)
