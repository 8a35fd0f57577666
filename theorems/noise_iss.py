"""Beyond the paper: the basic observer under measurement noise and a plant disturbance (design ``observer-robust``).

Statement.  Let (A - LC, G, H) be strictly passive with P = P^T > 0, Q = -(A-LC)^T P - P(A-LC) > 0, G^T P = H
(LMI (30) with K = 0), G of full column rank, Q - 2 nu P >= 0 with nu > 0, D = 0, and let

    gamma_v^2 I - L^T P L >= 0,        gamma_d^2 I - Bd^T P Bd >= 0.                                      (N1)

Consider the plant x' = A x + B u + Bd d - G w, w in rho(H x + E u + F) (Lur'e sign; the LCS flips w), with
measured output y = C x + v, and the basic observer x_hat' = A x_hat + B u - G w_hat + L (y - C x_hat),
w_hat in rho(H x_hat + E u + F), where v and d are measurable with |v(t)| <= v_max and |d(t)| <= d_max
(Euclidean norms) and rho is monotone (time-independent, or N(S(u(t)); .) with S polyhedral (12)).  Then along
every pair of solutions, with c = gamma_v v_max + gamma_d d_max,

    ||e(t)||_P <= exp(-nu t) ||e(0+)||_P + c (1 - exp(-nu t)) / nu,    e = x - x_hat.                     (N2)

Proof.
1. e' = (A - LC) e - G (w - w_hat) + Bd d - L v almost everywhere (subtract the two equations; y - C x_hat =
   C e + v).
2. With V = e^T P e, V' = e^T (P (A-LC) + (A-LC)^T P) e - 2 e^T P G (w - w_hat) + 2 e^T P (Bd d - L v)
   = -e^T Q e - 2 (H e)^T (w - w_hat) + 2 e^T P (Bd d - L v), using G^T P = H.
3. z - z_hat = H e (K = 0: both maps read H . + E u + F, and v does not enter z_hat), so monotonicity of rho
   gives (H e)^T (w - w_hat) >= 0: the set-valued terms drop out, V' <= -e^T Q e + 2 e^T P (Bd d - L v).
4. Q - 2 nu P >= 0 gives -e^T Q e <= -2 nu V.  Cauchy-Schwarz in the P inner product: e^T P L v =
   (P^(1/2) e)^T (P^(1/2) L v) <= ||e||_P |P^(1/2) L v|, and |P^(1/2) L v|^2 = v^T L^T P L v <= gamma_v^2 |v|^2
   by (N1); likewise for Bd d.  Hence V' <= -2 nu V + 2 sqrt(V) (gamma_v |v| + gamma_d |d|) <= -2 nu V + 2 c sqrt(V).
5. For eps > 0 let W = sqrt(V + eps^2) (absolutely continuous where V is, and W > 0): W' = V' / (2 W) <=
   (-2 nu V + 2 c sqrt(V)) / (2 W) <= -nu V / W + c = -nu W + nu eps^2 / W + c <= -nu W + nu eps + c.
   Gronwall: W(t) <= exp(-nu t) W(0+) + (c + nu eps)(1 - exp(-nu t)) / nu; let eps -> 0: (N2) on every
   interval without jumps.
6. Jumps (the LCS and the sweeping process at a jump of u, and at t = 0 from an inadmissible state): both x and
   x_hat jump to the projection, in the metric of any T = T^T > 0 with G^T T = H (P is one; (10)-(11), (46)), onto
   the same closed convex set {x : H x + E u(t+) + F in dom rho}: the plant's and the observer's constraints
   differ only through K y, and K = 0 (so v does not move the observer's set either).  A projection onto a
   closed convex set is nonexpansive in its metric: ||e(t+)||_P <= ||e(t-)||_P.  The right side of (N2) is
   continuous in t, so (N2) holds across jumps (restart step 5 at every jump time from the smaller value).
   With K != 0 the observer's set reads K (C x + v): it moves with the noise, step 3 leaves 2 (w - w_hat)^T K v,
   bounded only for maps of bounded range (|w - w_hat| <= diam: an additive 2 |K| v_max diam in V' that (N2)
   does not carry); for complementarity (unbounded range) this argument gives no noise gain.  So this route is
   the basic observer only, and its certificate says K == 0; the extended observer for maps of bounded range is
   theorems/noise_extended.py's (N3) (the route bounded-range).
Existence of the solutions with the extra input L v (bounded, measurable) is Lemmas 2-4 with the input B u + L v
(the observer) and B u + Bd d (the plant); the proposition assumes it.

Discrete analogue (the implicit scheme, theta = 1; the step averages v_k, d_k of v, d satisfy |v_k| <= v_max,
|d_k| <= d_max by convexity of the norm):  e_{k+1} = e_k + h (A - LC) e_{k+1} - G (p - p_hat) + h (Bd d_k - L v_k);
multiplying by e_{k+1}^T P as in theorems/theorem4.py,
    ||e_{k+1}||_P^2 <= ||e_{k+1}||_P ||e_k||_P - h nu ||e_{k+1}||_P^2 + h c ||e_{k+1}||_P,
i.e. ||e_{k+1}||_P <= (||e_k||_P + h c) / (1 + h nu), and ||e(t+)||_P <= ||e(t-)||_P at jumps: checked on every
row to the roundoff allowance of theorems.bounds (forcing c).  Its fixed point c / nu is (N2)'s asymptote; its
transient (1 + h nu)^(-k) >= exp(-nu t) may exceed (N2)'s by exp(nu^2 h t / 2), reported as the continuous ratio.

Here: random strictly passive systems (the observer campaigns' construction), the Lur'e form with a random
monotone map or the LCS with forced jumps, a random Bd, bounds v_max, d_max and seeded random piecewise-constant
noise and disturbance within them (sometimes at full amplitude and constant, sometimes from e(0) = 0, where the
envelope is nearly tight: e grows at exactly |P^(1/2) L v| at first).
What is not checked here: the exact event-driven reference and the accuracy check of the noise-free campaigns
(their oracle has no noise input); the bound is checked on the scheme's trajectory only.
Negative control: the envelope claimed with gamma_v / 2 and gamma_d / 2 (a false gain) must be violated.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np
from hypothesis import strategies as st

from certificates import Claim, exact

from workbench.model.signals import PiecewiseAffine, bounded_noise, constant
from workbench.simulation import Trajectory, simulate
from workbench.synthesis.certificate import Certificate

from .bounds import observer_bound
from .campaigns import Outcome, campaign_for
from .conclusions import simulate_or_outcome
from .instances import T_END, ObserverInstance, observer_instances

NAME = "noise_iss"
NEGATIVE = "the envelope claimed with half the proved gains gamma_v, gamma_d"

__all__ = ["NAME", "NEGATIVE", "NoiseInstance", "instances", "hypotheses", "check", "conclusion", "campaign",
           "robust_certificate", "envelope", "noise_parts"]


@dataclass
class NoiseInstance:
    """An observer instance with a disturbance channel, bounds, the noise and disturbance signals, and the exact
    observer-robust certificate of its witness."""

    base: ObserverInstance
    certificate: Certificate
    noise: PiecewiseAffine
    disturbance: PiecewiseAffine
    v_max: Fraction
    d_max: Fraction
    gain_factor: Fraction = Fraction(1)       # the negative control claims gamma / 2

    @property
    def system(self):
        """The plant (with Bd)."""
        return self.certificate.system

    def simulate(self) -> Trajectory:
        """Plant and observer under the noise and disturbance.

        Returns
        -------
        workbench.simulation.Trajectory
        """
        b = self.base
        return simulate(self.system, b.u, b.t_end, b.h, x0=b.x0, xhat0=b.xhat0, rho=b.rho, observer=b.used_gains,
                        noise=self.noise, disturbance=self.disturbance)

    def forcing(self) -> float:
        """c = gamma_v v_max + gamma_d d_max with the gains claimed (halved for the negative control).

        Returns
        -------
        float
        """
        k = self.certificate.constants
        return float(self.gain_factor * (k["gamma_v"] * self.v_max + k.get("gamma_d", Fraction(0)) * self.d_max))

    def spread(self) -> float:
        """The constant term s of the step bound (theorems.bounds.discrete_bound): 0 for the basic observer.

        Returns
        -------
        float
        """
        return 0.0

    def continuous_envelope(self, t, e0: float, nu: float, c: float):
        """The continuous envelope this instance's result states: (N2), :func:`envelope`.

        Parameters
        ----------
        t : numpy.ndarray
            Times from the bound's start.
        e0, nu, c : float
            ||e(0+)||_P, the rate and the forcing bound.

        Returns
        -------
        numpy.ndarray
        """
        return envelope(t, e0, nu, c)


def robust_certificate(system, P, L, K=None) -> Certificate:
    """The observer-robust certificate of a witness (P, L) (with K: the route bounded-range), as the synthesis
    builds it (:func:`workbench.synthesis.robust.robust_certificate`: short rational gains above the float
    norms, delta from the system's map), judged by the kernel, which alone decides.

    Parameters
    ----------
    system : System
        The plant, with Bd.
    P, L : DomainMatrix or list
        The witness.
    K : DomainMatrix or list, optional
        The extended observer's K (route bounded-range).

    Returns
    -------
    workbench.synthesis.Certificate
    """
    from workbench.synthesis.robust import robust_certificate as build

    as_matrix = lambda m: m if m is None or not isinstance(m, list) else exact.matrix(m)
    return build(system, as_matrix(P), as_matrix(L), as_matrix(K), failed_status="refuted")


def envelope(t, e0: float, nu: float, c: float):
    """(N2): exp(-nu t) e0 + c (1 - exp(-nu t)) / nu.

    Parameters
    ----------
    t : numpy.ndarray
        Times from the bound's start.
    e0 : float
        ||e(0+)||_P.
    nu, c : float
        The rate and the forcing bound.

    Returns
    -------
    numpy.ndarray
    """
    decay = np.exp(-nu * np.asarray(t, dtype=float))
    return decay * e0 + c * (1 - decay) / nu


def noise_parts(draw, base: ObserverInstance, *, tight: bool | None = None):
    """The noise side of an instance, drawn after its observer instance: a random Bd (q = 1, 2 columns), bounds
    v_max, d_max, and either (``tight``, drawn when None) x_hat(0) = x(0) with constant noise and no disturbance,
    where the envelopes are nearly tight at first, or seeded random piecewise-constant noise and disturbance
    within the bounds.

    Parameters
    ----------
    draw : callable
        Hypothesis's draw.
    base : ObserverInstance
        The observer instance (its x_hat(0) is set to x(0) when tight).
    tight : bool, optional
        Force the tight case (None: drawn).

    Returns
    -------
    tuple
        (system with Bd, v_max, d_max, noise, disturbance).
    """
    s = base.system
    n, p = s.n, s.p
    q = draw(st.integers(1, 2))
    bd = [[draw(st.integers(-2, 2)) for _ in range(q)] for _ in range(n)]
    system = replace(s, Bd=exact.matrix(bd))
    v_max = Fraction(draw(st.integers(1, 20)), 10)
    d_max = Fraction(draw(st.integers(0, 20)), 10)
    if tight is None:
        tight = draw(st.booleans())
    if tight:   # from e(0) = 0 with constant full-amplitude noise, where (N2) is nearly tight at first
        base.xhat0 = list(base.x0)
        sign = draw(st.sampled_from([-1, 1]))
        noise = constant([sign * v_max / (1 if p == 1 else 2 * p)] * p)
        dist = constant([0] * q)
    else:
        seed = draw(st.integers(0, 2 ** 31))
        dwell = Fraction(1, draw(st.sampled_from([5, 10, 20, 50])))
        noise = bounded_noise(v_max, p, T_END, dwell=dwell, seed=seed)
        dist = bounded_noise(d_max, q, T_END, dwell=dwell, seed=seed + 1)
    return system, v_max, d_max, noise, dist


@st.composite
def _noise_instances(draw, *, negative: bool):
    form = draw(st.sampled_from(["lure", "lcs"]))
    base = draw(observer_instances(form=form, jumps=form == "lcs", max_dim=4))
    system, v_max, d_max, noise, dist = noise_parts(draw, base, tight=True if negative else None)
    c = base.certificate
    cert = robust_certificate(system, c.witness["P"], c.witness["L"])
    return NoiseInstance(base, cert, noise, dist, v_max, d_max, Fraction(1, 2) if negative else Fraction(1))


def instances(*, negative: bool = False):
    """Instances valid by construction (with ``negative``: the envelope claimed with half the gains).

    Parameters
    ----------
    negative : bool
        The negative control.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of NoiseInstance
    """
    return _noise_instances(negative=negative)


def hypotheses(inst: NoiseInstance):
    """The kernel's claims on the observer-robust certificate, and the map's monotonicity (declared).

    Parameters
    ----------
    inst : NoiseInstance
        The instance.

    Returns
    -------
    list of certificates.Claim
    """
    claims = list(inst.certificate.verdict.claims)
    claims.append(Claim("rho maximal monotone (declared; sampled)", inst.base.rho.monotone))
    return claims


def check(inst: NoiseInstance):
    """Simulate under the noise, then :func:`conclusion`.

    Parameters
    ----------
    inst : NoiseInstance
        The instance.

    Returns
    -------
    theorems.campaigns.Outcome
    """
    hyps = hypotheses(inst)
    traj, fail = simulate_or_outcome(inst, hyps)
    return fail if fail else conclusion(traj, inst, hyps)


def conclusion(traj, inst: NoiseInstance, hyps=()):
    """The discrete analogue of the instance's envelope on every step and jump (tolerance: theorems.bounds; the
    forcing c = ``inst.forcing()`` and the constant term ``inst.spread()``, 0 here), and the ratio of ||e(t)||_P to
    its continuous envelope ((N2) here, (N3) for theorems/noise_extended.py's instances) plus the accumulated
    allowance (reported; the scheme's transient may exceed (N2)'s by exp(nu^2 h t / 2)).

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        Plant and observer under the noise.
    inst : NoiseInstance
        The instance.
    hyps : list of certificates.Claim
        The hypotheses to report.

    Returns
    -------
    theorems.campaigns.Outcome
    """
    c = inst.forcing()
    m = inst.certificate.margins
    nu, lam_max = float(m["decay_rate_lower"]), float(m["lambda_max_P_upper"])
    P = inst.certificate.float("P")
    start = 1 if len(traj.post_jump) > 1 and traj.post_jump[1] else 0
    bound = observer_bound(traj, P, nu, lam_max, inst.system.num("H"), start=start, forcing=c, spread=inst.spread())
    norms = bound.norms[start:]
    env = inst.continuous_envelope(traj.tf[start:] - traj.tf[start], norms[0], nu, c)
    tols = np.cumsum(bound.tolerances[start:])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(env + tols > 0, norms / (env + tols), 0.0)
    bad = bound.violations
    detail = (f"{len(bad)} rows violate the discrete envelope (first at t = {bad[0]})" if bad else
              "envelope holds") + f"; c = {c:.4g}, nu = {nu:.4g}"
    # (the first row is the envelope's own start, ratio 1 by definition: the ratio is reported after it)
    out = Outcome(bound.holds, bound.worst, float(np.max(ratio[1:])) if len(ratio) > 1 else 0.0, detail, list(hyps),
                  steps=int(np.sum(~traj.post_jump)), row_ratios=None if bound.holds else bound.ratios)
    out.jumps = sum(1 for j in traj.jumps if j.t > 0)
    # an instance whose roundoff allowance (states of 1e17 from an unstable plant: e = x - x_hat is then
    # roundoff) is above a tenth of the envelope checks nothing of (N2): vacuous, counted and limited
    out.vacuous = bool(np.any(bound.tolerances[start + 1:] > 0.1 * (env[1:] + 1e-300)))
    return out


# at most a quarter of the examples may be vacuous (measured: 19 of 300 at seed 1)
campaign = campaign_for(NAME, instances, check, replayable=False, max_vacuous_share=0.25)
