"""Remark 5 (Section 4.1.2): systems with a feedthrough D, w in rho(H x - D w + E u)  (41), observer (42).

Statement.  If (41) and the observer (42) have locally AC solutions, rho is monotone and the
quadruple (A - LC, G, H - KC, D) is strictly passive in the sense of (43),
    [[-(A-LC)^T P - P(A-LC) - Q,  -P G + (H-KC)^T], [-G^T P + (H-KC),  D + D^T]] >= 0,  P, Q > 0,
then x_hat - x -> 0 "by a similar reasoning as in the proof of Theorem 4".

The reasoning, made explicit (continuous time; the implicit scheme is identical with e_{k+1}):
with dw = w - w_hat and z - z_hat = (H - KC) e - D dw, the quadratic form of (43) at (e, -dw) gives
    2 e^T P (A - LC) e - 2 e^T P G dw <= -e^T Q e - 2 (z - z_hat)^T dw <= -e^T Q e,
the last step by monotonicity; so V = e^T P e decays as in (36) and, for the scheme,
||e_{k+1}||_P <= ||e_k||_P / (1 + h mu) exactly as in theorems/theorem4.py.

Here: D with D + D^T = 2 d I > 0 (plus a skew part), witness (P0, L0, K0) with G^T P0 = H - K0 C
and Q = Q0, so (43) holds; the kernel checks (43) exactly.  Well-posedness: the one-step matrix
H W G + D / h has a positive definite symmetric part, so every step has a unique solution.
Conclusion checked: the discrete bound on every step.
Negative control: the observer ignores D (uses rho((H-KC) x_hat + K y + E u)): then
z - z_hat = (H - KC) e - D w carries the plant's multiplier and e does not decay as certified.
"""
from __future__ import annotations

from certificates import Claim, exact

from .campaigns import campaign_for
from .instances import ObserverInstance, observer_instances
from .conclusions import decay_outcome, decay_conclusion

NAME = "remark5"
NEGATIVE = "an observer that ignores D in (42)"


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    return observer_instances(form="lure", extended=True, jumps=False, maps="monotone", with_D=True,
                              broken="D ignored" if negative else "")


def hypotheses(inst: ObserverInstance):
    """The result's hypotheses as claims (the exact ones from the kernel's verdict)."""
    s = inst.system
    claims = list(inst.certificate.verdict.claims)      # the kernel's verdict on (43) (D != 0)
    claims.append(Claim("rho monotone (declared)", inst.rho.monotone))
    claims.append(Claim("D != 0", not exact.is_zero(s.D)))
    return claims


def check(inst: ObserverInstance):
    """Produce the evidence (simulate, certify, solve), then the conclusion."""
    return decay_outcome(inst, hypotheses(inst))


def conclusion(trajectory, instance):
    """The numerical conclusion on a given trajectory (tolerance: theorems.bounds)."""
    return decay_conclusion(trajectory, instance, hypotheses(instance))


campaign = campaign_for(NAME, instances, check)
