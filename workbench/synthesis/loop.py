"""The certainty-equivalence loop u = M x_hat (Section 5): the separation route of Theorems 7-9.

Both triples, then beta and the constants of Theorem 7 (certificates/control.py): alpha, delta from the
triples' margins, gamma >= ||Px B M||_2, beta > gamma^2 / (alpha delta) chosen on a log grid to maximize
the resulting mu, pi <= lambda_min of the 2 x 2 matrix, c_max, c_min from the eigenvalue bounds,
sigma >= sqrt(c_max / c_min), mu = pi / (2 c_max); the margins of (W, Q_sep), W = diag(Px, beta Pe),
Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]], whose P-norm rate is the sharp one (Q_sep - 2 nu W >= 0);
Pbar of (57) (K = 0) for the lure form; H_cl G_cl for an LCS.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from certificates import exact
from certificates.checks import lyapunov_q
from certificates.control import closed_loop_matrices

from ..model.loops import system_matrices
from ..model.numbers import float_view
from ..model.systems import System
from .certificate import Certificate, margins_of
from .feedback import certify_state_feedback, not_applicable, theorem6_scope
from .observer import certify_observer
from .rounding import rational_above, rational_below

__all__ = ["certify_closed_loop", "closed_loop_constants", "separation_matrices", "pbar_of"]


def closed_loop_constants(system: System, px, m, qx, pe, qe, beta: Fraction | None = None) -> dict[str, Fraction]:
    """Rational beta and constants of Theorem 7 that the kernel's checks accept (module docstring).

    Parameters
    ----------
    system : System
        The plant.
    px, m, qx, pe, qe : sympy.polys.matrices.DomainMatrix
        Both triples' witnesses and the feedback.
    beta : fractions.Fraction, optional
        The weight to use (default: the one that maximizes Theorem 7's mu).

    Returns
    -------
    dict
        alpha, delta, gamma, beta, pi, px_lo, px_hi, pe_lo, pe_hi, sigma, mu; only beta when
        alpha beta delta > gamma^2 fails at the given beta.
    """
    mx, me = margins_of(px, qx), margins_of(pe, qe)
    alpha, delta = mx["lambda_min_Q_lower"], me["lambda_min_Q_lower"]
    n = system.n
    eye = exact.identity(n)
    pbm = px * system.B * m
    gamma = rational_above(float(np.linalg.norm(float_view(pbm), 2)) * (1 + 1e-9) + 1e-12)
    while not exact.is_positive_semidefinite(eye * exact.qq(gamma * gamma) - pbm.transpose() * pbm):
        gamma = gamma * Fraction(11, 10) + Fraction(1, 10 ** 9)
    if beta is None:
        beta = _best_beta(alpha, delta, gamma, mx["lambda_max_P_upper"], me["lambda_max_P_upper"])
    elif not alpha * beta * delta > gamma * gamma:
        return {"beta": beta}
    two = np.array([[float(alpha), -float(gamma)], [-float(gamma), float(beta * delta)]])
    pi = rational_below(float(np.linalg.eigvalsh(two)[0]) * (1 - 1e-9))
    while not exact.is_positive_semidefinite(exact.matrix([[alpha - pi, -gamma], [-gamma, beta * delta - pi]])):
        pi = pi * Fraction(9, 10)
    c = {"alpha": alpha, "delta": delta, "gamma": gamma, "beta": beta, "pi": pi,
         "px_lo": mx["lambda_min_P_lower"], "px_hi": mx["lambda_max_P_upper"],
         "pe_lo": me["lambda_min_P_lower"], "pe_hi": me["lambda_max_P_upper"]}
    c_max = max(c["px_hi"], beta * c["pe_hi"])
    c_min = min(c["px_lo"], beta * c["pe_lo"])
    sigma = rational_above(math.sqrt(float(c_max / c_min)) * (1 + 1e-9))
    while sigma * sigma < c_max / c_min:
        sigma = sigma * Fraction(101, 100)
    c["sigma"] = sigma
    c["mu"] = pi / (2 * c_max)
    return c


def _best_beta(alpha, delta, gamma, px_hi, pe_hi) -> Fraction:
    """beta > gamma^2 / (alpha delta) maximizing mu = lambda_min([[a, -g], [-g, b d]]) / (2 max(px_hi, b pe_hi))
    on a log grid (floats only choose; the kernel checks what is chosen)."""
    a, d, g = float(alpha), float(delta), float(gamma)
    b0 = g * g / (a * d) if g > 0 else 0.0
    best, best_mu = None, -1.0
    for s in np.linspace(-4, 4, 161):
        b = b0 * (1 + 10.0 ** s) if b0 > 0 else 10.0 ** s
        lam = np.linalg.eigvalsh(np.array([[a, -g], [-g, b * d]]))[0]
        mu = lam / (2 * max(float(px_hi), b * float(pe_hi)))
        if mu > best_mu:
            best, best_mu = b, mu
    beta = Fraction(best).limit_denominator(10 ** 6)
    return beta if alpha * beta * delta > gamma * gamma else (alpha * alpha + 2 * gamma * gamma) / (alpha * delta)


def separation_matrices(system: System, px, m, qx, qe, pe, beta):
    """(W, Q_sep) of the separation route: V = xi^T W xi, dV/dt <= -xi^T Q_sep xi (theorems/theorem7.py).

    Parameters
    ----------
    system : System
        The plant.
    px, m, qx, qe, pe : sympy.polys.matrices.DomainMatrix
        The witnesses.
    beta : fractions.Fraction
        The weight of the error's storage.

    Returns
    -------
    tuple of sympy.polys.matrices.DomainMatrix
    """
    n = system.n
    pbm = px * system.B * m
    zero = exact.zeros(n, n)
    w = exact.blocks([[px, zero], [zero, pe * exact.qq(beta)]])
    q_sep = exact.blocks([[qx, pbm], [pbm.transpose(), qe * exact.qq(beta)]])
    return w, q_sep


def pbar_of(p):
    """(57): Pbar = [[2P, -P], [-P, P]] with P G = H^T satisfies Pbar G_cl = H_cl^T when K = 0.

    Parameters
    ----------
    p : sympy.polys.matrices.DomainMatrix
        Px or Pe.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    return exact.blocks([[p * exact.qq(2), -p], [-p, p]])


def sharp_beta(system: System, px, m, qx, qe, pe, beta0: Fraction) -> Fraction:
    """The weight beta that maximizes the separation route's P-norm rate, the smallest generalized eigenvalue
    of (Q_sep(beta), W(beta)) over 2, on a log grid above the smallest beta with Q_sep > 0 (floats choose; the
    kernel proves what is chosen).

    Parameters
    ----------
    system : System
        The plant.
    px, m, qx, qe, pe : DomainMatrix
        Both triples' witnesses and the feedback.
    beta0 : fractions.Fraction
        Theorem 7's beta (kept when nothing on the grid is better).

    Returns
    -------
    fractions.Fraction
    """
    from scipy.linalg import eigh
    pxf, qxf, qef, pef = (float_view(x) for x in (px, qx, qe, pe))
    pbm = float_view(px * system.B * m)
    n = system.n

    def rate(beta):
        w = np.block([[pxf, np.zeros((n, n))], [np.zeros((n, n)), beta * pef]])
        q = np.block([[qxf, pbm], [pbm.T, beta * qef]])
        try:
            return 0.5 * float(eigh((q + q.T) / 2, (w + w.T) / 2, eigvals_only=True)[0])
        except (np.linalg.LinAlgError, ValueError):
            return -np.inf
    lo = float(np.max(np.linalg.eigvalsh(np.linalg.solve(qef, pbm.T @ np.linalg.solve(qxf, pbm))))) if pbm.any() else 1e-6
    grid = [lo * 10 ** s for s in np.linspace(0.001, 4, 200)] + [float(beta0)]
    best = max(grid, key=rate)
    return Fraction(best).limit_denominator(10 ** 6) if rate(best) > rate(float(beta0)) else beta0


def certify_separation(system: System, *, observer: tuple | None = None, observer_P=None, sharp: bool = True,
                       solvers=("CLARABEL", "SCS"), maximize_rate: bool = False,
                       feedback: Certificate | None = None) -> Certificate:
    """The separation route (Theorems 7-9): a state feedback M (synthesized), an observer (synthesized, or
    ``observer=(L, K)`` with ``observer_P``), beta chosen for the sharpest rate, Theorem 7's constants when they
    hold at that beta, and the exact well-posedness evidence.

    Parameters
    ----------
    system : System
        The plant (E = 0 for the route to apply).
    observer : tuple, optional
        (L, K) to use instead of synthesizing.
    observer_P : array_like, optional
        The observer's storage Pe for the given gains.
    sharp : bool
        Choose beta for the sharpest rate of (Q_sep, W) (else Theorem 7's beta, which maximizes its mu).
    solvers : sequence of str
        cvxpy solver names.
    maximize_rate : bool
        Synthesize both triples rate-optimal (``--maximize-rate``).
    feedback : Certificate, optional
        A state-feedback certificate already computed for this system (reused unless ``maximize_rate``).

    Returns
    -------
    Certificate
        Route ``separation``.

    References
    ----------
    Brogliato & Heemels, Theorems 7-9, (54)-(59).
    """
    why = theorem6_scope(system, "closed-loop") or (
        None if system.canonical.input_free() else
        "route separation: the constraint depends on u (E of the plant, or the input part N of a normal-cone map, "
        "is nonzero): u = M x_hat makes z = H x + E M x_hat, the loop (58) that Theorems 7-9 do not cover; the "
        "direct route (--route direct) does")
    if why:
        return not_applicable(system, "closed-loop", why, "separation")
    sf = feedback if feedback is not None and not maximize_rate else \
        certify_state_feedback(system, solvers=solvers, maximize_rate=maximize_rate)
    if sf.status != "verified":
        return Certificate(design="closed-loop", status="infeasible-numerical" if sf.status != "unverified"
                           else "unverified", system=system, route="separation",
                           provenance={"state_feedback": sf.status, **sf.provenance})
    if observer is None:
        ob = certify_observer(system, "observer-basic", solvers=solvers, maximize_rate=maximize_rate)
        if ob.status != "verified" and system.canonical.is_complementarity():
            ob = certify_observer(system, "observer-extended", solvers=solvers, maximize_rate=maximize_rate)
        if ob.status != "verified":
            return Certificate(design="closed-loop", status="infeasible-numerical" if ob.status != "unverified"
                               else "unverified", system=system, route="separation", provenance={"observer": ob.status})
        pe, l_gain, k = ob.witness["P"], ob.witness["L"], ob.witness["K"]
    else:
        l_gain, k = exact.matrix(observer[0]), exact.matrix(observer[1])
        pe = exact.matrix(observer_P)
    px, m, qx = sf.witness["Px"], sf.witness["M"], sf.witness["Qx"]
    qe = lyapunov_q(system.A - l_gain * system.C, pe)
    consts = closed_loop_constants(system, px, m, qx, pe, qe)
    beta = sharp_beta(system, px, m, qx, qe, pe, consts["beta"]) if sharp else consts["beta"]
    if beta != consts["beta"]:     # Theorem 7's constants at the sharper beta (only beta if they do not hold there)
        consts = closed_loop_constants(system, px, m, qx, pe, qe, beta=beta)
    witness = {"Px": px, "M": m, "Qx": qx, "Pe": pe, "L": l_gain, "K": k, "Qe": qe}
    if exact.is_zero(k):
        witness["Pbar"] = pbar_of(pe)
    _, g_cl, h_cl = closed_loop_matrices(system_matrices(system), l_gain, k, m)
    if system.canonical.is_complementarity():
        witness["H_cl_G_cl"] = h_cl * g_cl
    w, q_sep = separation_matrices(system, px, m, qx, qe, pe, consts["beta"])
    cert = Certificate(design="closed-loop", status="verified", system=system, witness=witness,
                       margins=margins_of(w, q_sep), provenance=dict(sf.provenance), constants=consts,
                       route="separation")
    return cert.judged()


def certify_closed_loop(system: System, *, observer: tuple | None = None, observer_P=None, route: str | None = None,
                        solvers=("CLARABEL", "SCS"), maximize_rate: bool = False) -> Certificate:
    """The certainty-equivalence loop u = M x_hat: the separation route (Theorems 7-9) where it applies (E = 0)
    and the direct route (Theorem 6 on (55), :mod:`workbench.synthesis.direct`); the verified certificate with
    the larger proved rate is returned, and its provenance says what each route proved.

    Parameters
    ----------
    system : System
        The plant.
    observer, observer_P : optional
        Observer gains (L, K) and storage for the separation route (instead of synthesizing them).
    route : {None, "separation", "direct"}
        Only this route (None: both where they apply).
    solvers : sequence of str
        cvxpy solver names.
    maximize_rate : bool
        Rate-optimal parts for the separation route, a longer search for the direct route.

    Returns
    -------
    Certificate

    Raises
    ------
    InputError
        For an unknown route (a system outside Theorems 6-9 gets status ``not-applicable``).
    """
    from ..errors import InputError
    from .direct import certify_direct

    if route not in (None, "separation", "direct"):
        raise InputError(f"route={route!r} must be separation or direct", key="--route")
    why = theorem6_scope(system, "closed-loop")
    if why:
        return not_applicable(system, "closed-loop", why, route or "")
    # no state feedback means no loop certificate by either route (theorems/direct_loop.py): one small SDP decides
    # it, exactly when its Farkas certificate verifies, before the direct route's search (minutes at n = 20)
    sf = certify_state_feedback(system, solvers=solvers)
    if sf.status == "infeasible":
        cert = Certificate(design="closed-loop", status="infeasible", system=system, dual=sf.dual,
                           provenance={**sf.provenance, "routes": {
                               r: {"status": "infeasible", "why": "no state feedback M exists (Farkas certificate)"}
                               for r in ("separation", "direct")}})
        return cert.judged()
    results = {}
    if route in (None, "separation"):
        if system.canonical.input_free() or route == "separation":
            results["separation"] = certify_separation(system, observer=observer, observer_P=observer_P, solvers=solvers,
                                                       maximize_rate=maximize_rate, feedback=sf)
    if route in (None, "direct"):
        results["direct"] = certify_direct(system, solvers=solvers, iterations=120 if maximize_rate else 40)
    summary = {}
    for name, cert in results.items():
        rate = cert.margins.get("decay_rate_lower") if cert.verified else None
        summary[name] = {"status": cert.status, "decay_rate_lower": None if rate is None else str(rate),
                         "decay_rate_float": None if rate is None else float(rate)}
    if "separation" not in results:
        summary["separation"] = ({"status": "not run", "why": "route=direct was asked"} if route == "direct" else
                                 {"status": "not applicable",
                                  "why": "E != 0: u = M x_hat makes z = H x + E M x_hat, the loop (58) of the paper"})
    verified = [c for c in results.values() if c.verified]
    if verified:
        best = max(verified, key=lambda c: c.margins.get("decay_rate_lower", Fraction(0)))
    else:
        best = results.get("direct") or results["separation"]
    best.provenance = {**best.provenance, "routes": summary}
    return best
