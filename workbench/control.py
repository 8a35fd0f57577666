"""Certainty-equivalence control (Section 5): state-feedback synthesis (Theorem 6) and the exact
closed-loop certificate of Theorems 7-9.  Untrusted: every claim goes to the kernel.

State feedback: solve :func:`workbench.lmi.solve_state_feedback_lmi` for X = Px^{-1} and M; round
X and project it exactly onto {X = X^T : H X = G^T} (the observer projection with G -> H^T,
H -> G^T); Px = X^{-1} exactly, so G^T Px = H holds exactly; M is rounded directly.
Closed loop: both triples, then the constants of Theorem 7 (certificates/control.py):
alpha, delta from the triples' margins, gamma >= ||Px B M||_2, beta > gamma^2 / (alpha delta) chosen on a
log grid to maximize the resulting mu, pi <= lambda_min of the 2 x 2 matrix,
c_max, c_min from the eigenvalue bounds, sigma >= sqrt(c_max / c_min), mu = pi / (2 c_max);
Pbar of (57) when K = 0; H_cl G_cl for an LCS.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from certificates import exact
from certificates.checks import lyapunov_q
from certificates.control import closed_loop_matrices

from . import lmi
from .certify import Certificate, _margins, certify, projected_p, verify
from .rounding import float_matrix, rational_above, rational_below, round_matrix
from .systems import System

__all__ = ["certify_state_feedback", "certify_closed_loop", "closed_loop_constants"]

DIGITS = (4, 6, 8, 10, 12)


class _Transposed:
    """The data of H X = G^T seen as the observer equality G'^T X = H' (G' = H^T, H' = G^T)."""

    def __init__(self, system: System):
        self.G = system.H.transpose()
        self.H = system.G.transpose()
        self.C = exact.zeros(1, system.n)


def certify_state_feedback(system: System, *, solvers=("CLARABEL", "SCS")) -> Certificate:
    num = lmi.solve_state_feedback_lmi(system.num("A"), system.num("B"), system.num("G"), system.num("H"),
                                       solvers=solvers)
    prov = {"solver": num.solver, "solver_status": num.status, "homogenized_margin": num.margin}
    last = None
    if num.X is not None and exact.rank(system.H) == system.l:
        tr = _Transposed(system)
        for d in DIGITS:
            x = projected_p(tr, round_matrix(num.X, d), _zero_k(tr))
            try:
                px = x.inv()
            except Exception:
                continue
            m = round_matrix(num.M, d)
            qx = lyapunov_q(system.A + system.B * m, px)
            cert = Certificate(design="state-feedback", status="unverified", system=system,
                               witness={"Px": px, "M": m, "Qx": qx}, margins=_margins(px, qx),
                               provenance={**prov, "digits": d})
            cert.judged()
            last = cert
            if cert.verdict.holds:
                return cert
    infeasible = _state_feedback_infeasibility(system, solvers)
    if infeasible is not None:
        infeasible.provenance = {**prov, **infeasible.provenance}
        return infeasible
    status = "unverified" if last is not None else "infeasible-numerical"
    cert = last or Certificate(design="state-feedback", status=status, system=system)
    cert.status = status
    cert.provenance = {**prov, **cert.provenance}
    return cert


def _state_feedback_infeasibility(system: System, solvers) -> Certificate | None:
    """An exact proof that no M exists: the observer machinery on the transposed data (kernel docstring)."""
    from .certify import infeasibility_certificate
    from .errors import InputError
    from .systems import system_from_arrays

    rows = exact.rows_of
    try:
        dual_sys = system_from_arrays(rows(system.A.transpose()), rows(system.H.transpose()),
                                      rows(system.G.transpose()), rows(system.B.transpose()), form="lure")
    except InputError:               # H without full row rank: the transposed G is rank deficient
        return None
    found = infeasibility_certificate(dual_sys, "observer-basic", solvers=solvers)
    if found is None:
        return None
    cert = Certificate(design="state-feedback", status="infeasible", system=system, dual=found.dual,
                       provenance={"infeasibility": found.provenance.get("infeasibility", "") + " (transposed data)"})
    cert.verdict = verify(cert)
    return cert if cert.verdict.holds else None


def _zero_k(tr):
    return exact.zeros(tr.H.shape[0], 1)


def closed_loop_constants(system: System, px, m, qx, pe, qe) -> dict[str, Fraction]:
    """Rational constants of Theorem 7 that the kernel's checks accept (module docstring)."""
    mx, me = _margins(px, qx), _margins(pe, qe)
    alpha, delta = mx["lambda_min_Q_lower"], me["lambda_min_Q_lower"]
    nbm = float_matrix(px * system.B * m)
    gamma = rational_above(float(np.linalg.norm(nbm, 2)) * (1 + 1e-9) + 1e-12)
    n = system.n
    eye = exact.identity(n)
    pbm = px * system.B * m
    while not exact.is_positive_semidefinite(eye * exact.qq(gamma * gamma) - pbm.transpose() * pbm):
        gamma = gamma * Fraction(11, 10) + Fraction(1, 10 ** 9)
    beta = _best_beta(alpha, delta, gamma, mx["lambda_max_P_upper"], me["lambda_max_P_upper"])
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


def certify_closed_loop(system: System, *, observer: tuple | None = None, observer_P=None,
                        solvers=("CLARABEL", "SCS")) -> Certificate:
    """Theorems 7-9: state feedback M (synthesized), observer (synthesized, or ``observer=(L, K)``
    with ``observer_P``), and the exact closed-loop constants."""
    sf = certify_state_feedback(system, solvers=solvers)
    if sf.status != "verified":
        sf.design = "closed-loop"
        sf.status = "infeasible-numerical" if sf.status == "infeasible-numerical" else "unverified"
        return sf
    if observer is None:
        ob = certify(system, "observer-basic", solvers=solvers)
        if ob.status != "verified":
            ob = certify(system, "observer-extended", solvers=solvers)
        if ob.status != "verified":
            return Certificate(design="closed-loop", status="infeasible-numerical" if ob.status != "unverified"
                               else "unverified", system=system, provenance={"observer": ob.status})
        pe, l_gain, k = ob.witness["P"], ob.witness["L"], ob.witness["K"]
    else:
        l_gain, k = exact.matrix(observer[0]), exact.matrix(observer[1])
        pe = exact.matrix(observer_P)
    px, m = sf.witness["Px"], sf.witness["M"]
    qx = sf.witness["Qx"]
    qe = lyapunov_q(system.A - l_gain * system.C, pe)
    consts = closed_loop_constants(system, px, m, qx, pe, qe)
    witness = {"Px": px, "M": m, "Qx": qx, "Pe": pe, "L": l_gain, "K": k, "Qe": qe}
    if exact.is_zero(k):
        witness["Pbar"] = _pbar(pe)
    sysd = {"A": system.A, "B": system.B, "C": system.C, "G": system.G, "H": system.H}
    _, g_cl, h_cl = closed_loop_matrices(sysd, l_gain, k, m)
    if system.form == "lcs":
        witness["H_cl_G_cl"] = h_cl * g_cl
    cert = Certificate(design="closed-loop", status="unverified", system=system, witness=witness,
                       margins={"decay_rate_lower": consts["mu"]}, provenance=sf.provenance)
    cert.constants = consts
    cert.judged()
    return cert


def _pbar(p):
    from certificates.checks import _blocks
    return _blocks([[p * exact.qq(Fraction(2)), -p], [-p, p]])


def closed_loop_system(system: System, M, L, K=None) -> System:
    """The closed loop of the plant (13)/(21) and its observer under u = M x_hat, in (x, e), with
    the input terms kept: for an LCS z = H x + E M x_hat + F, z_hat = (H - KC) x_hat + K y + E M x_hat + F.
    With E = 0 this is (54)/(59); with E != 0 it is the loop (58) (outside Theorems 7, 9)."""
    m = exact.matrix(M) if isinstance(M, list) else M
    l_gain = exact.matrix(L) if isinstance(L, list) else L
    k = exact.zeros(system.l, system.p) if K is None else (exact.matrix(K) if isinstance(K, list) else K)
    sysd = {"A": system.A, "B": system.B, "C": system.C, "G": system.G, "H": system.H}
    a_cl, g_cl, _ = closed_loop_matrices(sysd, l_gain, k, m)
    from certificates.checks import _blocks
    em = system.E * m
    h, c = system.H, system.C
    h_cl = _blocks([[h + em, -em], [h + em, -(h + em) + k * c]])
    f2 = exact.rows_of(system.F) * 2
    from .systems import system_from_arrays
    rows = exact.rows_of
    return system_from_arrays(rows(a_cl), rows(g_cl), rows(h_cl), [[0] * (2 * system.n)],
                              F=[r[0] for r in f2], form=system.form, name=f"closed loop of {system.name}",
                              x0=None)
