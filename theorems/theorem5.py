"""Theorem 5 (Section 4.2.2): exponential recovery with state jumps (time-dependent S(t)).

Statement.  Consider (16) with Assumption 2, the extended observer (19) with (A - LC, G, H - KC)
strictly passive (P, Q as in (5)), G of full column rank, S(t) non-empty and polyhedral (12), u
locally pAC, x a locally pAC solution with H x(0) in S(0).  For every x_hat(0) with
(H - KC) x_hat(0) + K y(0) in S(0) the observer has a unique locally pAC solution and

    ||e(t)|| <= sqrt(lambda_max(P) / lambda_min(P)) ||e(0)|| exp(-lambda_min(Q) / (2 lambda_max(P)) t). (50)

Proof structure: (40) almost everywhere and dV <= 0 at the atoms (47).  Discretely: the step
bound of theorems/theorem4.py (the step uses u(t_{k+1}-) in both plant and observer, so
z - z_hat = (H - KC) e_{k+1}) and, at every jump, ||e(t+)||_P <= ||e(t-)||_P (theorems/lemma6.py).

Here: LCS (21) with E != 0, pAC inputs with jumps and, sometimes, breakpoints accumulating like
the paper's Section 6 input; admissible initial states (the paper's own example violates this:
see paper_repro/section6.py).
Conclusion checked: the discrete bound on every step and jump; the continuous ratio is reported.
Negative control: the observer uses y(t-) at jumps (K != 0).
"""
from __future__ import annotations

from hypothesis import strategies as st

from .campaigns import campaign_for
from .instances import THETAS, ObserverInstance, hypotheses_of_observer, observer_instances
from .conclusions import decay_outcome, decay_conclusion

NAME = "theorem5"
# one instance in WIDE_SHARE has l in 11..24 (the engine's pivoting LCP path; the oracle declines it)
WIDE_SHARE = 10
NEGATIVE = "an observer that uses y(t-) instead of y(t+) at jumps"


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    return st.booleans().flatmap(lambda acc: observer_instances(
        form="lcs", extended=True, jumps=True, accumulating=acc, broken="y(t-)" if negative else "", thetas=THETAS,
        wide_share=WIDE_SHARE))


def hypotheses(inst: ObserverInstance):
    """The result's hypotheses as claims (the exact ones from the kernel's verdict)."""
    return hypotheses_of_observer(inst)


def check(inst: ObserverInstance):
    """Produce the evidence (simulate, certify, solve), then the conclusion."""
    return decay_outcome(inst, jumps_expected=True)


def conclusion(trajectory, instance):
    """The numerical conclusion on a given trajectory (tolerance: theorems.bounds)."""
    return decay_conclusion(trajectory, instance, hypotheses(instance))


# at most 25% of the instances may pass without a jump at t > 0 that changes e (they would check nothing of the
# result); measured at 300 examples, seeds 1-3: 12% to 16% (both sliding on the constraint pins e to null(H - K C),
# or the jump's active components are those where z = z_hat)
campaign = campaign_for(NAME, instances, check, max_vacuous_share=0.25)
