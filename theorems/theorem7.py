"""Theorem 7 (Section 5.2.1): closed-loop stability of certainty-equivalence control.

Statement.  Consider (54) with (A + BM, G, H) and (A - LC, G, H - KC) strictly passive, G of full
column rank, 0 in rho(0), and assume (54) has a locally AC solution for every initial state in
dom(phi o H_cl).  Then (54) is globally exponentially stable.

The proof, derived cleanly (the paper's (56) has typos: a spurious factor 2 beta multiplies
G(w - w_hat) inside the parenthesis, and "<" should be "<="):
with V = x^T Px x + beta e^T Pe e and x' = (A+BM) x - BM e - G w, e' = (A-LC) e - G (w - w_hat),
  dV/dt = -x^T Qx x - 2 x^T Px B M e - 2 (H x)^T w - beta e^T Qe e - 2 beta ((H-KC) e)^T (w - w_hat)
        <= -alpha |x|^2 + 2 gamma |x| |e| - beta delta |e|^2,
using G^T Px = H, G^T Pe = H - KC, (H x)^T w >= 0 (monotone, 0 in rho(0)), ((H-KC) e)^T (w - w_hat) >= 0
(w_hat in rho(H x - (H - KC) e)), alpha <= lambda_min(Qx), delta <= lambda_min(Qe), gamma >= ||Px B M||.
With alpha beta delta > gamma^2 the 2 x 2 matrix [[alpha, -gamma], [-gamma, beta delta]] is positive
definite; pi <= its lambda_min gives dV/dt <= -pi |(x, e)|^2 <= -(pi / c_max) V with
c_min |xi|^2 <= V <= c_max |xi|^2, c_max = max(lambda_max(Px), beta lambda_max(Pe)),
c_min = min(lambda_min(Px), beta lambda_min(Pe)); so |xi(t)| <= sigma |xi(0)| exp(-mu t) with
sigma = sqrt(c_max / c_min), mu = pi / (2 c_max).  All constants are certified rationals
(certificates/control.py).  Implicit scheme: the same three lines with xi_{k+1} give
||xi_{k+1}||_W <= ||xi_k||_W / (1 + h mu), W = diag(Px, beta Pe).

Here: rho any maximal monotone separable map with 0 in rho(0); extended observer (K from R >= 0).
Negative control: a gain M that breaks strict passivity of (A + BM, G, H).
"""
from __future__ import annotations

from . import loop_instances
from .loop_instances import closed_loop_instances, decay_check, decay_conclusion
from .campaigns import campaign_for

NAME = "theorem7"
NEGATIVE = "a gain M that breaks strict passivity of (A + BM, G, H)"


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    return closed_loop_instances(form="lure", broken="M" if negative else "")


def hypotheses(inst):
    """The kernel's claims on the certificate of the gains run (existence of solutions assumed, as Theorem 7 does)."""
    return loop_instances.hypotheses(inst, existence_assumed=True)


def conclusion(trajectory, instance):
    """The discrete decay along the loop's trajectory (tolerance: theorems.bounds)."""
    return decay_conclusion(trajectory, instance, hypotheses(instance))


def check(inst):
    """Simulate the loop and check the conclusion."""
    return decay_check(inst, existence_assumed=True)


campaign = campaign_for(NAME, instances, check, replayable=False)
