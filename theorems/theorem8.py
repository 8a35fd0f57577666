"""Theorem 8 (Section 5.2.2): separation principle with the basic observer and rho = N(S; .).

Statement.  Let (A + BM, G, H) and (A - LC, G, H) be strictly passive and rho = N(S; .) with S of
the form (12), N = 0.  Then (54) with K = 0 has a unique locally AC solution for every initial
state with H_cl (x0, e0) in dom(phi), and is globally exponentially stable.
(Well-posedness: Pbar = [[2P, -P], [-P, P]] with P G = H^T satisfies Pbar G_cl = H_cl^T (57), so the
reasoning of Section 3.4 applies; stability: Theorem 7.)

Hypotheses (exact): both triples (kernel), Pbar G_cl = H_cl^T and Pbar > 0 (kernel), 0 in S.
Here S is a box containing 0.  Conclusion: the discrete decay of Theorem 7 on every step.
Negative control: a gain M that breaks strict passivity of (A + BM, G, H).
"""
from __future__ import annotations

from . import loop_instances
from .loop_instances import closed_loop_instances, decay_check, decay_conclusion
from .campaigns import campaign_for

NAME = "theorem8"
NEGATIVE = "a gain M that breaks strict passivity of (A + BM, G, H)"


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    return closed_loop_instances(form="lure", basic=True, maps="polyhedral", broken="M" if negative else "")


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
