"""Lemma 6 (Section 4.2.2): the jumps of the observation error.

Statement.  Assume (A - LC, G, H - KC) strictly passive and the conditions of Lemma 4 (system (16),
S(t) polyhedral (12), u locally pAC).  At the atoms of de,
    e(t+) = R^{-1} prox[S'(t+); R x(t-)] - R^{-1} prox[S'(t+); R x_hat(t-)]        (46)
with R = P^{1/2}, S'(t) = {xi : (H - KC) R^{-1} xi + K y(t) in S(t)}, and
    e(t+)^T P e(t+) <= e(t-)^T P e(t-).                                            (47)

Here: LCS (21) with E != 0 (so S(t) = {z : z + E u(t) + F >= 0} jumps with u), pAC inputs with
jumps.  The integrator's jump is x(t+) = x(t-) - G p, p in N(R_+; z(t+)) (Lur'e sign), the
projection (10)-(11) in the metric P (G^T P = H - KC); the observer jumps with the plant's
post-jump output y(t+).  Then ||e(t-)||_P^2 = ||e(t+)||_P^2 + 2 ((H-KC) e(t+))^T (p - p_hat)
+ ||G (p - p_hat)||_P^2 >= ||e(t+)||_P^2, which is (47).
Conclusion checked: (47) at every jump, to the derived allowance.
Negative control: an extended observer (K != 0) that uses y(t-) at jumps: then
z(t+) - z_hat(t+) = (H - KC) e(t+) + K C (x(t+) - x(t-)) and the argument breaks.
"""
from __future__ import annotations

from .campaigns import campaign_for
from .instances import THETAS, ObserverInstance, hypotheses_of_observer, observer_instances
from .conclusions import jump_outcome, jump_conclusion

NAME = "lemma6"
# one instance in WIDE_SHARE has l in 11..24 (the engine's pivoting LCP path; the oracle declines it)
WIDE_SHARE = 10
NEGATIVE = "an observer that uses y(t-) instead of y(t+) at jumps"


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    return observer_instances(form="lcs", extended=True, jumps=True, broken="y(t-)" if negative else "", thetas=THETAS,
                              wide_share=WIDE_SHARE)


def hypotheses(inst: ObserverInstance):
    """The result's hypotheses as claims (the exact ones from the kernel's verdict)."""
    return hypotheses_of_observer(inst)


def check(inst: ObserverInstance):
    """Produce the evidence (simulate, certify, solve), then the conclusion."""
    return jump_outcome(inst)


def conclusion(trajectory, instance):
    """The numerical conclusion on a given trajectory (tolerance: theorems.bounds)."""
    return jump_conclusion(trajectory, instance, hypotheses(instance))


# at most 25% of the instances may pass without a jump at t > 0 that changes e (they would check nothing of the
# result); measured at 300 examples, seeds 1-3: 12% to 16% (both sliding on the constraint pins e to null(H - K C),
# or the jump's active components are those where z = z_hat)
campaign = campaign_for(NAME, instances, check, max_vacuous_share=0.25)
