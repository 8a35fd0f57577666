"""Theorem 4 (Section 4.1.2): exponential recovery of the state, time-independent rho.

Statement.  Consider the system (13) and the basic observer (17) or the extended observer (18),
with (A - LC, G, H) resp. (A - LC, G, H - KC) strictly passive with P = P^T > 0, Q = Q^T > 0
satisfying (5) [i.e. LMI (30)], the conditions of Lemma 2 resp. Lemma 3, x(.) a locally AC solution
of (13) for x(0) in dom(rho o H) and u locally AC.  Then the observer has a unique locally AC
solution and e = x - x_hat satisfies (36):

    ||e(t)|| <= sqrt(lambda_max(P) / lambda_min(P)) ||e(0)|| exp(-lambda_min(Q) / (2 lambda_max(P)) t).

Hypotheses (exact, by the kernel): P = P^T > 0; Q := -(A-LC)^T P - P(A-LC) > 0; G^T P = H - K C;
G of full column rank; K = 0 for the basic observer; rho maximal monotone (by construction, and
sampled); x(0), x_hat(0) admissible (by construction).

Discrete analogue (what a time-stepping trajectory satisfies).  For the implicit scheme
(theta = 1) of workbench.integrate, with A_L = A - LC, impulses p in h rho(z_{k+1}),
p_hat in h rho(z_hat_{k+1}), and z_{k+1} - z_hat_{k+1} = (H - KC) e_{k+1} (both use u(t_{k+1}-), and
the observer uses y_{k+1} = C x_{k+1}):

    e_{k+1} = e_k + h A_L e_{k+1} - G (p - p_hat).

Multiply by e_{k+1}^T P and use G^T P = H - KC and P A_L + A_L^T P = -Q:
    ||e_{k+1}||_P^2 = e_{k+1}^T P e_k - (h/2) e_{k+1}^T Q e_{k+1} - (z_{k+1} - z_hat_{k+1})^T (p - p_hat).
Monotonicity of rho makes the last product >= 0; Cauchy-Schwarz in the P inner product and
e^T Q e >= (lambda_min(Q) / lambda_max(P)) ||e||_P^2 = 2 mu ||e||_P^2 give
    (1 + h mu) ||e_{k+1}||_P^2 <= ||e_{k+1}||_P ||e_k||_P,   i.e.   ||e_{k+1}||_P <= ||e_k||_P / (1 + h mu),
mu = lambda_min(Q) / (2 lambda_max(P)); the certified decay_rate_lower is a lower bound of mu.
Since prod (1 + h mu)^{-1} <= exp(-mu t + mu^2 h t / 2), the continuous-time ratio
||e(t)|| / bound (36) of a discrete trajectory is at most exp(mu^2 h t / 2), which tends to 1
as h -> 0; the campaign reports it.

The theta-scheme (theta in [1/2, 1), issue 24).  With x_{k+theta} = theta x_{k+1} + (1 - theta) x_k in the
linear part (the observer reads y the same way) and the impulses still at z_{k+1},
    e_{k+1} = e_k + h A_L (theta e_{k+1} + (1 - theta) e_k) - G (p - p_hat).
The same product with e_{k+1}^T P now leaves the cross term h (1 - theta) e_{k+1}^T P A_L e_k, bounded by
Cauchy-Schwarz in the P inner product by h (1 - theta) a ||e_{k+1}||_P ||e_k||_P with a = ||A_L||_P
(= ||R A_L R^-1||_2, P = R^T R); with -e_{k+1}^T P A_L e_{k+1} = e_{k+1}^T Q e_{k+1} / 2 >= mu ||e_{k+1}||_P^2:
    (1 + h theta mu) ||e_{k+1}||_P <= (1 + h (1 - theta) a) ||e_k||_P.
At theta = 1 this is the bound above; for theta < 1 it need not decay (a can exceed mu), but it is what the
scheme guarantees, and a trajectory whose state and observer use different thetas breaks it.

Conclusion checked: the discrete bound on every step, to the derived roundoff allowance of
theorems.bounds (no hand-picked slack).
Negative control: an observer gain L - c C^T (c = 2..6) that no longer renders the triple
strictly passive, while the bound is claimed with the original P and mu.
"""
from __future__ import annotations

from .campaigns import campaign_for
from .instances import THETAS, ObserverInstance, hypotheses_of_observer, observer_instances
from .conclusions import decay_outcome, decay_conclusion

NAME = "theorem4"
# one instance in WIDE_SHARE has l in 11..24 (the engine's pivoting LCP path; the oracle declines it)
WIDE_SHARE = 10
# one instance in POLYHEDRAL_SHARE of the others has a polyhedral normal cone N_S (the normal-cone kind, a matrix M)
POLYHEDRAL_SHARE = 10
NEGATIVE = "an L that does not render (A - LC, G, H) strictly passive"


def instances(*, negative: bool = False, extended: bool = False, max_dim: int = 4):
    """Instances valid by construction (with ``negative``: breaking the hypothesis named in NEGATIVE)."""
    return observer_instances(form="lure", extended=extended, jumps=False, maps="monotone", max_dim=max_dim,
                              broken="L" if negative else "", thetas=THETAS, smooth_inputs=True, wide_share=WIDE_SHARE,
                              polyhedral_share=POLYHEDRAL_SHARE)


def hypotheses(inst: ObserverInstance):
    """The result's hypotheses as claims (the exact ones from the kernel's verdict)."""
    return hypotheses_of_observer(inst)


def check(inst: ObserverInstance):
    """Produce the evidence (simulate, certify, solve), then the conclusion."""
    return decay_outcome(inst)


def conclusion(trajectory, instance):
    """The numerical conclusion on a given trajectory (tolerance: theorems.bounds)."""
    return decay_conclusion(trajectory, instance, hypotheses(instance))


campaign = campaign_for(NAME, instances, check)
