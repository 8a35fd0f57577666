"""Beyond the paper: the extended observer under measurement noise, for a map of bounded range (design
``observer-robust``, route ``bounded-range``).

Statement.  Let (A - LC, G, H - KC) be strictly passive with P = P^T > 0, Q = -(A-LC)^T P - P(A-LC) > 0,
G^T P = H - KC (LMI (30)), G of full column rank, D = 0, Q - 2 nu P >= 0 with nu > 0, and let

    gamma_v^2 I - L^T P L >= 0,   gamma_d^2 I - Bd^T P Bd >= 0,   kappa^2 I - K^T K >= 0,   delta^2 >= sum_i r_i^2,

where r_i is the length of the range of the i-th component of rho (a relay or sign of amplitude a: 2 a; Coulomb
friction mu: 2 mu; a saturation at +-c: 2 c; a relay with dead zone: 2 a; certificates.canonical.range_widths).
Consider the plant x' = A x + B u + Bd d - G w, w in rho(H x + E u + F) (Lur'e sign), y = C x + v, and the
extended observer (18) x_hat' = A x_hat + B u - G w_hat + L (y - C x_hat), w_hat in rho(H x_hat + K (y - C x_hat)
+ E u + F), with v, d measurable, |v(t)| <= v_max, |d(t)| <= d_max, and rho maximal monotone, componentwise,
time-independent.  Then along every pair of solutions, with g = gamma_v v_max + gamma_d d_max,

    ||e(t)||_P^2 <= exp(-nu t) ||e(0)||_P^2 + (g^2 / nu + 2 kappa delta v_max) (1 - exp(-nu t)) / nu.         (N3)

Proof.
1. z - z_hat = H e - K (C e + v) = (H - KC) e - K v, and e' = (A - LC) e - G (w - w_hat) + Bd d - L v a.e.
2. With V = e^T P e and G^T P = H - KC: V' = -e^T Q e - 2 ((H - KC) e)^T (w - w_hat) + 2 e^T P (Bd d - L v)
   = -e^T Q e - 2 (z - z_hat)^T (w - w_hat) - 2 (K v)^T (w - w_hat) + 2 e^T P (Bd d - L v)        (by step 1).
3. Monotonicity: (z - z_hat)^T (w - w_hat) >= 0.  Bounded range: |w - w_hat|^2 = sum_i (w_i - w_hat_i)^2 <=
   sum_i r_i^2 <= delta^2, and |K v| <= kappa |v| <= kappa v_max, so -2 (K v)^T (w - w_hat) <= 2 kappa delta v_max.
4. As in theorems/noise_iss.py (step 4): -e^T Q e <= -2 nu V and 2 e^T P (Bd d - L v) <= 2 g sqrt(V).  Hence
   V' <= -2 nu V + 2 g sqrt(V) + 2 kappa delta v_max, and 2 g sqrt(V) <= nu V + g^2 / nu (AM-GM), so
   V' <= -nu V + g^2 / nu + 2 kappa delta v_max.
5. Gronwall on the linear inequality: V(t) <= exp(-nu t) V(0) + (g^2 / nu + 2 kappa delta v_max)(1 - exp(-nu t))
   / nu, which is (N3).
6. No jumps: a maximal monotone map of bounded range has full domain (its inverse is maximal monotone with
   bounded domain, and the range of a maximal monotone operator with bounded domain is all of R), so every
   state is admissible and x, x_hat are absolutely continuous.  For K = 0 the sharper (N2) of noise_iss holds;
   (N3) with kappa = 0 is weaker (the AM-GM step halves the rate) but still true.
For maps of unbounded range (complementarity, normal cones) step 3 fails: -2 (K v)^T (w - w_hat) is not bounded
by anything the data give, and the observer's constraint set moves with K v (so Lemma 6's nonexpansive projection
does not apply either).  The design then says ``not-applicable`` for this route; the basic route (K = 0) applies.
Existence of the solutions with the extra inputs is assumed, not asserted (the proposition says so).

Discrete analogue (the implicit scheme, theta = 1, as the integrator runs it): e_{k+1} = e_k + h (A - LC)
e_{k+1} - G (p - p_hat) + h (Bd d_k - L v_k) with p in h rho(z_{k+1}), p_hat in h rho(z_hat_{k+1}) and z_hat_{k+1}
reading v at t_{k+1}- (|v| <= v_max there too: the noise is bounded at every t).  Multiplying by e_{k+1}^T P:
-e_{k+1}^T P G (p - p_hat) = -(z_{k+1} - z_hat_{k+1})^T (p - p_hat) - (K v)^T (p - p_hat) <= h kappa delta v_max
(|p - p_hat| <= h delta), so with a = ||e_{k+1}||_P, b = ||e_k||_P and s = kappa delta v_max,
    (1 + h nu) a^2 <= (b + h g) a + h s,   i.e.   a <= (b + h g + sqrt((b + h g)^2 + 4 (1 + h nu) h s)) / (2 (1 + h nu)),
checked on every row to the roundoff allowance of theorems.bounds (theorems.bounds.discrete_bound, ``spread``).
Its fixed point (g + sqrt(g^2 + 4 nu s)) / (2 nu) lies below (N3)'s asymptote sqrt(g^2 / nu^2 + 2 s / nu).

Here: random strictly passive systems with K = kappa (C G)^T (kappa in 0..2, the observer campaigns'
construction), maps whose components are relays, signs, Coulomb friction, saturations or relays with dead
zone (stated in the system, where the kernel reads their ranges), a random Bd, bounds v_max, d_max and seeded
random noise and disturbance within them, or e(0) = 0 with constant noise; the observer-robust certificate of
the constructed witness on the route bounded-range, judged by the kernel.  What is not checked here: the exact
event-driven reference and the accuracy check of the noise-free campaigns (their oracle has no noise input).
Negative control: the envelope claimed without the kappa delta v_max term (s = 0, (N2)'s discrete analogue:
what the basic observer's argument would give).  Its instances start at x = x_hat = 0 with u = 0 (0 in rho(0):
the plant stays at rest) and constant noise v = v_max e_j on a column j where K is not zero, so z_hat = K v
moves the relays of the observer's map: w_hat jumps to +-a while w = 0, and e leaves 0 faster than the noise
alone allows.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np
from hypothesis import strategies as st

from workbench.model.signals import constant

from .campaigns import campaign_for
from .instances import observer_instances
from .noise_iss import NoiseInstance, check, conclusion, hypotheses, noise_parts, robust_certificate

NAME = "noise_extended"
NEGATIVE = "the envelope claimed without the kappa delta v_max term (the noise read by the observer's map ignored)"

__all__ = ["NAME", "NEGATIVE", "ExtendedNoiseInstance", "instances", "hypotheses", "check", "conclusion",
           "campaign", "envelope", "BOUNDED_KINDS"]

# the [mapping] kinds of bounded range the campaign draws (the piecewise-linear kind is bounded only with flat
# ends, which its generator does not ensure: its range is tested in tests/certificates/test_range_widths.py)
BOUNDED_KINDS = ("sign", "relay", "coulomb", "saturation", "relay-dead-zone")
RELAY_KINDS = ("sign", "relay", "coulomb")


@dataclass
class ExtendedNoiseInstance(NoiseInstance):
    """A noise instance of the extended observer: its certificate is on the route bounded-range; the negative
    control claims the envelope with ``spread_factor`` 0."""

    spread_factor: Fraction = Fraction(1)

    def spread(self) -> float:
        """s = kappa delta v_max (0 for the negative control).

        Returns
        -------
        float
        """
        k = self.certificate.constants
        return float(self.spread_factor * k["kappa"] * k["delta"] * self.v_max)

    def continuous_envelope(self, t, e0: float, nu: float, c: float):
        """(N3), :func:`envelope` with s = :meth:`spread`.

        Parameters
        ----------
        t : numpy.ndarray
            Times from the bound's start.
        e0, nu, c : float
            ||e(0)||_P, the rate and the forcing bound g.

        Returns
        -------
        numpy.ndarray
        """
        return envelope(t, e0, nu, c, self.spread())


def envelope(t, e0: float, nu: float, c: float, s: float):
    """(N3): sqrt(exp(-nu t) e0^2 + (c^2 / nu + 2 s)(1 - exp(-nu t)) / nu).

    Parameters
    ----------
    t : numpy.ndarray
        Times from the bound's start.
    e0 : float
        ||e(0)||_P.
    nu, c, s : float
        The rate, the forcing bound g and kappa delta v_max.

    Returns
    -------
    numpy.ndarray
    """
    decay = np.exp(-nu * np.asarray(t, dtype=float))
    return np.sqrt(decay * e0 * e0 + (c * c / nu + 2 * s) * (1 - decay) / nu)


@st.composite
def _instances(draw, *, negative: bool):
    base = draw(observer_instances(form="lure", extended=True, max_dim=4,
                                   map_kinds=RELAY_KINDS if negative else BOUNDED_KINDS))
    system, v_max, d_max, noise, dist = noise_parts(draw, base, tight=True if negative else None)
    system = replace(system, mapping=base.rho_table)      # the map in the system: the kernel reads its range there
    c = base.certificate
    k = c.exact("K")
    if negative:
        base.x0 = base.xhat0 = [0] * system.n
        base.u = constant([0] * system.m)
        cols = [j for j in range(system.p) if any(row[j] != 0 for row in k)]
        j = cols[0] if cols else 0
        noise = constant([v_max if i == j else 0 for i in range(system.p)])
    cert = robust_certificate(system, c.witness["P"], c.witness["L"], k)
    return ExtendedNoiseInstance(base, cert, noise, dist, v_max, d_max, spread_factor=Fraction(0 if negative else 1))


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: the envelope claimed without the kappa delta term).

    Parameters
    ----------
    negative : bool
        The negative control.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of ExtendedNoiseInstance
    """
    return _instances(negative=negative)


# an instance is vacuous when its roundoff allowance exceeds a tenth of the envelope (theorems/noise_iss.py)
campaign = campaign_for(NAME, instances, check, replayable=False, max_vacuous_share=0.25)
