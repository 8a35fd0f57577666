"""Theorem 9 (Section 5.3): separation principle for linear complementarity systems.

Statement.  For the closed-loop LCS (59) with (A + BM, G, H) and (A - LC, G, H - KC) strictly passive
and G of full column rank, (59) has locally AC solutions on [0, inf) for every (x0, e0) with
H_cl (x0, e0) >= 0, and is globally exponentially stable.
Proof: H_cl G_cl = [[H G, 0], [K C G, (H - KC) G]] is a P-matrix (H G and (H - KC) G are symmetric
positive definite: G^T Px G and G^T Pe G), which gives well-posedness [40]; stability by Theorem 7.
(The proof's case split has a typo: "In case v_1 != 0" should read "In case v_1 = 0".  And (60) writes the (2,1)
block of M_JJ as H_{J2.} C G_{.J1}, where K_{J2.} C G_{.J1} is meant: H_cl G_cl = [[H G, 0], [K C G, (H - K C) G]],
as the proof itself states; the argument uses only this block triangular form.  FINDINGS.md #12.)

Hypotheses (exact): both triples, the constants of Theorem 7, and "H_cl G_cl is a P-matrix" by the
kernel's exact Tsatsomeros-Li test, with the structural evidence (H G, (H - KC) G s.p.d.).
Conclusion: every closed-loop step uniquely solvable and the discrete decay of Theorem 7.
Negative control: K' = K + c (C G)^T, making (H - K' C) G indefinite, so H_cl G_cl is not a P-matrix.
"""
from __future__ import annotations

from . import loop_instances
from .loop_instances import closed_loop_instances, decay_check, decay_conclusion
from .campaigns import campaign_for

NAME = "theorem9"
NEGATIVE = "K making H_cl G_cl not a P-matrix"


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    return closed_loop_instances(form="lcs", broken="not P" if negative else "")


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
