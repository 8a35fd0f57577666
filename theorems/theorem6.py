"""Theorem 6 (Section 5.1): state feedback.

Statement.  Consider (52), x' = (A + BM) x - G w, w in rho(H x), with 0 in rho(0) and rho maximal
monotone.  If (A + BM, G, H) is strictly passive and G has full column rank, then (52) has a
unique locally AC solution for every x(0) in dom(rho o H) and is globally exponentially stable
(Definition 3, (53)).

Discrete analogue (implicit scheme): x_{k+1} = x_k + h (A + BM) x_{k+1} - G p, p in h rho(H x_{k+1});
x_{k+1}^T Px (x_{k+1} - x_k) = -(h/2) x^T Qx x - (H x_{k+1})^T p <= -(h/2) x^T Qx x, because
(H x - 0)^T (p - 0) >= 0 by monotonicity and 0 in rho(0); hence ||x_{k+1}||_Px <= ||x_k||_Px / (1 + h mu_x),
mu_x = lambda_min(Qx) / (2 lambda_max(Px)) - the rate in (53) with sigma = sqrt(kappa(Px)).
Hypotheses (exact, kernel): Px > 0, Qx > 0, G^T Px = H, rank G; 0 in rho(0) (checked on the graph).
Negative control: a gain M' with A + B M' = A + B M + c I (c = 2..6): no longer strictly passive.
"""
from __future__ import annotations

from . import loop_instances
from .loop_instances import closed_loop_instances, decay_check, decay_conclusion
from .campaigns import campaign_for

NAME = "theorem6"
NEGATIVE = "a gain M that breaks strict passivity of (A + BM, G, H)"


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    return closed_loop_instances(feedback_only=True, broken="M" if negative else "")


def hypotheses(inst):
    """The kernel's claims on the certificate of the gains run."""
    return loop_instances.hypotheses(inst)


def conclusion(trajectory, instance):
    """The discrete decay along the loop's trajectory (tolerance: theorems.bounds)."""
    return decay_conclusion(trajectory, instance, hypotheses(instance))


def check(inst):
    """Simulate the loop and check the conclusion."""
    return decay_check(inst)


campaign = campaign_for(NAME, instances, check, replayable=False)
