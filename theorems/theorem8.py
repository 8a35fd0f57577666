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

from .loop_instances import closed_loop_instances, decay_check, hypotheses  # noqa: F401
from .campaigns import campaign_for

NAME = "theorem8"
NEGATIVE = "a gain M that breaks strict passivity of (A + BM, G, H)"


def instances(*, negative: bool = False):
    return closed_loop_instances(form="lure", basic=True, maps="polyhedral", broken="M" if negative else "")


def check(inst):
    return decay_check(inst)


campaign = campaign_for(NAME, instances, check, replayable=False)
