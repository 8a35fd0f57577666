"""Observer synthesis under measurement noise and disturbance: the design ``observer-robust`` (beyond the paper;
the proposition and its proof: :mod:`theorems.noise_iss`).

The certified envelope of the basic observer (K = 0) is

    ||e(t)||_P <= exp(-nu t) ||e(0+)||_P + (gamma_v v_max + gamma_d d_max) (1 - exp(-nu t)) / nu,

so the error it leaves per unit noise is gamma_v / nu (with P >= I, in the Euclidean norm too).  For a fixed nu
the least gamma_v is an SDP (:func:`workbench.synthesis.lmi.solve_noise_gain_lmi`); over nu the asymptote is
not convex, so nu is swept on a grid of fractions of the largest rate of LMI (30) and refined around the best
point.  The winner is rounded like every observer (P projected exactly onto G^T P = H, L rounded), its gains
gamma_v, gamma_d taken as short rationals above the float sqrt(lambda_max(L^T P L)) (and of Bd^T P Bd), and the
kernel decides.

Route ``bounded-range`` (a map whose components all have bounded range: relays, Coulomb friction,
saturations): the extended observer, K free, with the envelope (N3) of :mod:`theorems.noise_iss`,

    ||e(t)||_P^2 <= exp(-nu t) ||e(0)||_P^2 + (g^2 / nu + 2 kappa delta v_max) (1 - exp(-nu t)) / nu,

kappa >= ||K||_2 and delta >= the diameter of rho's range.  The same sweep over nu, with K and kappa in the SDP
(kappa weighted by 2 nu delta v_max); K is projected exactly like the extended observer's
(:func:`workbench.synthesis.observer.rounded_candidate`), kappa is a short rational above ||K||_2, and delta one
above sqrt(sum of the squared range widths), which the kernel recomputes from the map.  Without a route asked
for, both routes run where the map allows and the smaller proved asymptote wins.
"""
from __future__ import annotations

import time
from fractions import Fraction

import numpy as np

from certificates import exact
from certificates.canonical import range_widths
from certificates.checks import lyapunov_q

from ..model.numbers import float_view
from ..model.systems import System
from ..progress import phase
from . import lmi
from .certificate import Certificate, margins_of
from .feedback import not_applicable
from .infeasibility import observer_infeasibility
from .rounding import project_symmetric_product, projected_storage, rational_above, round_matrix

__all__ = ["certify_observer_robust", "envelope_limit", "certified_asymptote", "gain_bound", "range_bound",
           "robust_certificate", "UNBOUNDED"]

DIGITS = (4, 6, 8, 10, 12)
FRACTIONS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.97)
EXTENDED_FRACTIONS = tuple(0.97 * 10 ** (-k / 3) for k in range(15, -1, -1))     # 1e-5 .. 0.97 of the top
RATE_CAP = 1e3


def envelope_limit(g: float, nu: float, s: float | None = None) -> float:
    """The limit of the proved envelope as t -> infinity: g / nu for (N2) (the basic route, ``s`` None),
    sqrt(g^2 / nu^2 + 2 s / nu) for (N3) (the route bounded-range, s = kappa delta v_max).

    Parameters
    ----------
    g : float
        gamma_v v_max + gamma_d d_max.
    nu : float
        The rate.
    s : float, optional
        kappa delta v_max.

    Returns
    -------
    float
    """
    if nu <= 0:
        return float("inf")
    return g / nu if s is None else float(np.sqrt(g * g / nu ** 2 + 2 * s / nu))


def certify_observer_robust(system: System, design: str = "observer-robust", *, digits=DIGITS,
                            solvers=("CLARABEL", "SCS"), maximize_rate: bool = False, nu=None,
                            route: str | None = None) -> Certificate:
    """The observer with the least certified asymptotic error under noise (and disturbance), proved exactly.

    Parameters
    ----------
    system : System
        The plant (its ``Bd``, ``v_max``, ``d_max`` when stated; per unit otherwise).
    design : str
        ``observer-robust``.
    digits : sequence of int
        Rounding grids, coarsest first.
    solvers : sequence of str
        cvxpy solver names.
    maximize_rate : bool
        Ignored (the rate is part of the search; kept for the common signature).
    nu : float, optional
        A fixed rate instead of the sweep.
    route : {None, "basic", "bounded-range"}
        The basic observer (K = 0, envelope (N2)), the extended observer for a map of bounded range (envelope
        (N3)), or None: the basic route, and where rho has a bounded range also the other, the smaller proved
        asymptote kept.

    Returns
    -------
    Certificate
        ``verified`` (gamma_v, gamma_d, nu, and on the route bounded-range kappa and delta proved),
        ``infeasible`` (LMI (30) with K = 0 has no solution: a Farkas certificate), ``not-applicable`` (D != 0,
        or the route bounded-range asked for a map of unbounded range), ``unverified`` or
        ``infeasible-numerical``.
    """
    if route not in (None, "basic", "bounded-range"):
        raise ValueError(f"route={route!r} is not 'basic' or 'bounded-range'")
    if system.D is not None and not exact.is_zero(system.D):
        return not_applicable(system, design, "the noise gain is proved for LMI (30); with D != 0 the observer "
                                              "design is Remark 5's (43), for which theorems/noise_iss.py has no "
                                              "argument", route or "")
    widths = range_widths(system.canonical)
    if route == "bounded-range" and widths is None:
        return not_applicable(system, design, UNBOUNDED, "bounded-range")
    routes = [r for r in ("basic", "bounded-range") if route in (None, r)]
    if widths is None:
        routes = ["basic"]
    found = {r: _certify_route(system, design, r, widths, digits=digits, solvers=solvers, nu=nu) for r in routes}
    done = [c for c in found.values() if c.verified and c.status == "verified"]
    best = min(done, key=certified_asymptote) if done else found[routes[0]]
    if len(found) > 1:
        best.provenance = {**best.provenance, "routes": {
            r: {"status": c.status, **({"asymptote": certified_asymptote(c)} if c in done else
                                       {"why": "LMI (30) with K = 0 has no solution (an exact Farkas certificate)"}
                                       if c.status == "infeasible" else {})}
            for r, c in found.items()}}
    return best


UNBOUNDED = ("the route bounded-range needs a map of bounded range (relay, sign, Coulomb, saturation, relay with "
             "dead zone, a piecewise-linear graph with flat ends); with K != 0 and an unbounded map (complementarity, "
             "a normal cone, a dead zone with a slope, an unstated map) the term 2 v^T K^T (w - w_hat) has no bound "
             "from the passivity argument, so no noise gain follows (theorems/noise_iss.py, 'The extended "
             "observer'); the basic route (K = 0) applies")


def certified_asymptote(cert: Certificate) -> float:
    """The proved envelope's limit for the system's v_max, d_max (1 where unstated): g / nu for the basic route
    ((N2)), sqrt(g^2 / nu^2 + 2 kappa delta v_max / nu) for the bounded-range route ((N3)), g = gamma_v v_max +
    gamma_d d_max.

    Parameters
    ----------
    cert : Certificate
        A verified observer-robust certificate.

    Returns
    -------
    float
    """
    s, k = cert.system, cert.constants
    v, d = float(s.v_max) if s.v_max else 1.0, float(s.d_max) if s.d_max else 1.0
    nu = float(cert.margins["decay_rate_lower"])
    g = float(k["gamma_v"]) * v + float(k.get("gamma_d", 0)) * d
    return envelope_limit(g, nu, float(k["kappa"]) * float(k["delta"]) * v if cert.route == "bounded-range" else None)


def _certify_route(system: System, design: str, route: str, widths, *, digits, solvers, nu) -> Certificate:
    t0 = time.perf_counter()
    extended = route == "bounded-range"
    A, G, H, C = (system.num(k) for k in ("A", "G", "H", "C"))
    Bd = system.num("Bd") if system.Bd is not None else None
    w = (float(system.v_max) if system.v_max else 1.0,
         (float(system.d_max) if system.d_max else 1.0) if Bd is not None else 0.0)
    weights = (w[0] ** 2, w[1] ** 2)
    delta = range_bound(widths) if extended else None
    with phase(f"the largest rate of LMI (30){'' if extended else ' with K = 0'}"):
        top = lmi.maximize_rate(lambda r: lmi.solve_observer_lmi(A, G, H, C, extended=extended, solvers=solvers,
                                                                 rate=r, reuse=True),
                                **({"cap": RATE_CAP} if extended else {}))
    best = None
    if top > 0:
        # with K free the rate is often unbounded (K C moves P's action on range G) while the gains it takes grow:
        # the asymptote's minimum is at rates far below the top, so that grid is logarithmic
        shares = EXTENDED_FRACTIONS if extended else FRACTIONS
        rates = [float(nu)] if nu is not None else [f * top for f in shares]
        tried = {}

        def at(r):
            if r not in tried:
                with phase(f"least noise gain at nu = {r:.4g}{' (K free)' if extended else ''}"):
                    tried[r] = lmi.solve_noise_gain_lmi(
                        A, G, H, C, Bd, nu=r, weights=weights, solvers=solvers,
                        kappa_weight=2 * r * float(delta) * w[0] if extended else None)
            return tried[r]

        def score(res):
            if res.P is None:
                return np.inf
            g = np.sqrt(res.gv2) * w[0] + np.sqrt(res.gd2) * w[1]
            return envelope_limit(g, res.nu, res.kappa * float(delta) * w[0] if extended else None)

        for r in rates:
            at(r)
        if nu is None:                          # refine around the best grid point (golden-section steps)
            cand = min(tried.values(), key=score)
            grid = sorted(tried)
            i = grid.index(cand.nu)
            lo = grid[i - 1] if i else 0.5 * grid[0]
            hi = grid[i + 1] if i + 1 < len(grid) else top
            for _ in range(8):
                a, b = lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo)
                if score(at(a)) <= score(at(b)):
                    hi = b
                else:
                    lo = a
        best = min(tried.values(), key=score)
        if best.P is None:
            best = None
        else:
            best_score = score(best)
    prov = {"solve_seconds": round(time.perf_counter() - t0, 4), "rate_of_30": top,
            "weights": {"v_max": w[0], "d_max": w[1]}}
    last = None
    if best is not None:
        prov.update(solver=best.solver, solver_status=best.status, nu_asked=best.nu, float_asymptote=best_score)
        for d in digits:
            with phase(f"rounding the solver's candidate to {d} digits"):
                cand = _rounded(system, design, best, d, delta)
            if cand is None:
                continue
            cand.provenance = {**prov, "digits": d}
            last = cand
            if cand.verdict.holds:
                return cand
    if not extended:
        with phase("no candidate verified: looking for an exact infeasibility certificate (Farkas)"):
            infeasible = observer_infeasibility(system, "observer-basic", solvers=solvers)
        if infeasible is not None:
            cert = Certificate(design=design, status="infeasible", system=system, dual=infeasible.dual,
                               provenance={**prov, **infeasible.provenance})
            return cert.judged()
    status = "unverified" if last is not None else "infeasible-numerical"
    cert = last if last is not None else Certificate(design=design, status=status, system=system,
                                                     route=route if extended else "")
    cert.status = status
    cert.provenance = {**prov, **cert.provenance}
    return cert


def range_bound(widths) -> Fraction:
    """A short rational delta with delta^2 >= sum of the squared range widths (exactly).

    Parameters
    ----------
    widths : list of fractions.Fraction
        :func:`certificates.canonical.range_widths`.

    Returns
    -------
    fractions.Fraction
    """
    total = sum((Fraction(x) ** 2 for x in widths), Fraction(0))
    delta = rational_above(float(np.sqrt(float(total))) * (1 + 1e-12) + 1e-300, sig=12)
    while delta * delta < total:
        delta *= Fraction(1000001, 1000000)
    return delta


def robust_certificate(system: System, p, l_gain, k=None, *, delta: Fraction | None = None,
                       design: str = "observer-robust", failed_status: str = "unverified") -> Certificate:
    """The observer-robust certificate of an exact witness, judged by the kernel: Q, the margins, and short
    rational gains gamma_v above sqrt(lambda_max(L^T P L)), gamma_d (with Bd) above sqrt(lambda_max(Bd^T P Bd));
    with ``k`` (the route bounded-range) kappa above ||K||_2 and ``delta`` (default: from the system's map).

    Parameters
    ----------
    system : System
        The plant (with Bd when it has a disturbance channel).
    p, l_gain : DomainMatrix
        P and L.
    k : DomainMatrix, optional
        K (route bounded-range); None: the basic route, K = 0.
    delta : fractions.Fraction, optional
        The range bound; default :func:`range_bound` of the map's widths.
    design : str
        The design name.
    failed_status : str
        The status when the kernel refutes it.

    Returns
    -------
    Certificate
    """
    extended = k is not None
    k = k if extended else exact.zeros(system.l, system.p)
    q = lyapunov_q(system.A - l_gain * system.C, p)
    constants = {"gamma_v": gain_bound(l_gain.transpose() * p * l_gain)}
    if system.Bd is not None:
        constants["gamma_d"] = gain_bound(system.Bd.transpose() * p * system.Bd)
    if extended:
        widths = range_widths(system.canonical)
        constants["kappa"] = gain_bound(k.transpose() * k)
        constants["delta"] = delta if delta is not None else range_bound(widths if widths is not None else [])
    cert = Certificate(design=design, status="verified", system=system, route="bounded-range" if extended else "",
                       witness={"P": p, "L": l_gain, "K": k, "Q": q}, margins=margins_of(p, q), constants=constants)
    return cert.judged(failed_status=failed_status)


def gain_bound(m) -> Fraction:
    """A short rational gamma with gamma^2 I - m >= 0 (exactly), from the float sqrt(lambda_max(m)) pushed up.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A symmetric positive semidefinite matrix (L^T P L, Bd^T P Bd).

    Returns
    -------
    fractions.Fraction
    """
    mf = float_view(m)
    lam = max(float(np.max(np.linalg.eigvalsh((mf + mf.T) / 2))), 0.0)
    slack = 1e-9
    for _ in range(8):
        g = rational_above(np.sqrt(lam) * (1 + slack) + 1e-300, sig=12)
        if exact.is_positive_semidefinite(exact.identity(m.shape[0]) * exact.qq(g * g) - m):
            return g
        slack *= 100
    return rational_above(np.sqrt(lam) * 2 + 1, sig=12)


def _rounded(system: System, design: str, num, d: int, delta) -> Certificate | None:
    k = None
    if delta is not None:
        k = project_symmetric_product(system.H * system.G, -exact.identity(system.l), system.C * system.G,
                                      round_matrix(num.K, d))
        if k is None:
            return None
    target = system.H if k is None else system.H - k * system.C
    p = projected_storage(system.G, target, round_matrix(num.P, d))
    return robust_certificate(system, p, round_matrix(num.L, d), k, delta=delta, design=design)
