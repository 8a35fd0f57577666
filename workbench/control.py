"""Certainty-equivalence control (Section 5): state-feedback synthesis (Theorem 6) and the exact
closed-loop certificate of Theorems 7-9.  Untrusted: every claim goes to the kernel.

State feedback, with the loop's own triple (A + BM, G, H + EM) (u = M x makes z = (H + EM) x + F):
solve :func:`workbench.lmi.solve_state_feedback_lmi` for X = Px^{-1} and M; round M and project it
exactly onto {M : (H + E M) G symmetric} (the solvability condition of G^T Px = H + E M), round
Px = X^{-1} and project it exactly onto {Px = Px^T : G^T Px = H + E M}
(:func:`workbench.rounding.projected_storage`); Qx = -(A+BM)^T Px - Px (A+BM) exactly.
Infeasibility: the exact alternatives of :func:`workbench.certify.exact_alternative` on
(gm, hm) = (H^T, G^T) with E^T Y = 0, then rounded multipliers of the dual SDP
(:func:`workbench.lmi.solve_state_feedback_dual`), projected exactly onto 2 B^T W2 + E^T Y = 0.

Closed loop, separation route (E = 0): both triples, then beta and the constants of Theorem 7
(certificates/control.py): alpha, delta from the triples' margins, gamma >= ||Px B M||_2,
beta > gamma^2 / (alpha delta) chosen on a log grid to maximize the resulting mu,
pi <= lambda_min of the 2 x 2 matrix, c_max, c_min from the eigenvalue bounds,
sigma >= sqrt(c_max / c_min), mu = pi / (2 c_max); the margins of (W, Q_sep),
W = diag(Px, beta Pe), Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]], whose P-norm rate is the sharp
one (Q_sep - 2 nu W >= 0); Pbar of (57) (K = 0) for the lure form; H_cl G_cl for an LCS.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from certificates import exact
from certificates.checks import lyapunov_q
from certificates.control import closed_loop_matrices

from . import lmi
from .certify import Certificate, certify, exact_alternative, margins_of, null_projector, verify
from .errors import InputError
from sympy.polys.matrices import DomainMatrix

from .rounding import (float_matrix, project_affine, project_symmetric_product, projected_storage, rational_above,
                       rational_below, round_matrix, snap_matrix)
from .systems import System

__all__ = ["certify_state_feedback", "certify_closed_loop", "closed_loop_constants", "closed_loop_system",
           "system_matrices", "pbar_of"]

DIGITS = (4, 6, 8, 10, 12, 14)


def system_matrices(system: System) -> dict:
    """The exact matrices of a system as the kernel's functions take them."""
    return {k: getattr(system, k) for k in ("A", "B", "C", "G", "H", "E", "F")}


def _refuse_outside_theorem6(system: System, design: str) -> None:
    if system.D is not None and not exact.is_zero(system.D):
        raise InputError(f"design {design}: D != 0 is outside Theorems 6-9, which are for (13) without feedthrough",
                         file=system.source or None, key="matrices.D")
    if system.form == "lcs" and not exact.entrywise_nonnegative(system.F):
        raise InputError(f"design {design}: F has a negative entry, so the origin is not admissible "
                         "(0 <= w _|_ F >= 0 fails) and no loop can decay to it", file=system.source or None,
                         key="matrices.F")


def certify_state_feedback(system: System, *, solvers=("CLARABEL", "SCS")) -> Certificate:
    _refuse_outside_theorem6(system, "state-feedback")
    a, b, g, h, e = system.A, system.B, system.G, system.H, system.E
    num = lmi.solve_state_feedback_lmi(system.num("A"), system.num("B"), system.num("G"), system.num("H"),
                                       system.num("E"), solvers=solvers)
    prov = {"solver": num.solver, "solver_status": num.status, "homogenized_margin": num.margin}
    last = None
    if num.X is not None:
        px_float = np.linalg.inv(num.X)
        px_float = (px_float + px_float.T) / 2
        for d in DIGITS:
            m = project_symmetric_product(h * g, e, g, round_matrix(num.M, d))
            if m is None:
                continue
            px = projected_storage(g, h + e * m, round_matrix(px_float, d))
            qx = lyapunov_q(a + b * m, px)
            cert = Certificate(design="state-feedback", status="verified", system=system,
                               witness={"Px": px, "M": m, "Qx": qx}, margins=margins_of(px, qx),
                               provenance={**prov, "digits": d})
            last = cert.judged()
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


def _rows_et_y(e: DomainMatrix, n: int) -> list[list[Fraction]]:
    """The conditions (E^T Y)_ab = sum_i E_ia Y_ib = 0 over vec(Y), Y of shape l x n."""
    er = exact.rows_of(e)
    l_dim, m = len(er), len(er[0])
    out = []
    for a in range(m):
        for b in range(n):
            row = [Fraction(0)] * (l_dim * n)
            for i in range(l_dim):
                row[i * n + b] = er[i][a]
            if any(row):
                out.append(row)
    return out


def _sf_infeasible(system: System, dual: dict, how: str) -> Certificate:
    cert = Certificate(design="state-feedback", status="infeasible", system=system, dual=dual,
                       provenance={"infeasibility": how})
    cert.verdict = verify(cert)
    return cert


def _state_feedback_infeasibility(system: System, solvers) -> Certificate | None:
    """An exact proof that no M exists (kernel: certificates/control.py), or None."""
    n = system.n
    a, b, g, h, e = system.A, system.B, system.G, system.H, system.E
    extra = _rows_et_y(e, n)
    zero = exact.zeros(n, n)
    y = exact_alternative(h.transpose(), g.transpose(), extra)
    if y is not None:
        cert = _sf_infeasible(system, {"W1": zero, "W2": zero, "Y": y}, "equality H X + E Y = G^T has no symmetric X")
        if cert.verdict.holds:
            return cert
    for i in range(n):
        for target in (-1, 0):
            y = exact_alternative(h.transpose(), g.transpose(), extra, diag=i, target=target)
            if y is None:
                continue
            w1 = exact.matrix([[Fraction(int(r == c == i)) for c in range(n)] for r in range(n)])
            cert = _sf_infeasible(system, {"W1": w1, "W2": zero, "Y": y},
                                  f"H X + E Y = G^T forces X_{i + 1}{i + 1} <= 0")
            if cert.verdict.holds:
                return cert
    d = lmi.solve_state_feedback_dual(system.num("A"), system.num("B"), system.num("G"), system.num("H"),
                                      system.num("E"), solvers=solvers)
    if d.Y is None or not (d.value <= 1e-6):
        return None
    half = exact.qq(Fraction(1, 2))
    attempts = [("snap", den) for den in (1, 10, 100, 1000, 10 ** 6)] + [("grid", dg) for dg in (4, 8, 12)]
    for how, arg in attempts:
        rnd = snap_matrix if how == "snap" else round_matrix
        w2 = rnd(d.W2, arg)
        w2 = (w2 + w2.transpose()) * half
        yr = rnd(d.Y, arg)
        if exact.is_zero(e):
            proj = null_projector(b.transpose())
            w2 = proj * w2 * proj
        else:
            w2, yr = _project_sf_multipliers(w2, yr, b, e)
            if w2 is None:
                continue
        hy = h.transpose() * yr
        w1 = a.transpose() * w2 + w2 * a + (hy + hy.transpose()) * half
        cert = _sf_infeasible(system, {"W1": w1, "W2": w2, "Y": yr}, f"rounded dual SDP multipliers ({how} {arg})")
        if cert.verdict.holds:
            return cert
    return None


def _project_sf_multipliers(w2, y, b, e):
    """The exact nearest (W2 = W2^T, Y) to the rounded ones with 2 B^T W2 + E^T Y = 0."""
    n, l_dim = w2.shape[0], y.shape[0]
    m = b.shape[1]
    br, er = exact.rows_of(b), exact.rows_of(e)
    upper = [(i, j) for i in range(n) for j in range(i, n)]
    pos = {ij: k for k, ij in enumerate(upper)}
    nv = len(upper) + l_dim * n
    rows = []
    for a_ in range(m):                  # (2 B^T W2 + E^T Y)_{a b} = 2 sum_i B_ia W2_ib + sum_i E_ia Y_ib
        for b_ in range(n):
            row = [Fraction(0)] * nv
            for i in range(n):
                row[pos[(min(i, b_), max(i, b_))]] += 2 * br[i][a_]
            for i in range(l_dim):
                row[len(upper) + i * n + b_] += er[i][a_]
            rows.append(row)
    w2r, yrr = exact.rows_of(w2), exact.rows_of(y)
    x0 = [[w2r[i][j]] for i, j in upper] + [[yrr[i][j]] for i in range(l_dim) for j in range(n)]
    out = project_affine(exact.matrix(rows), exact.zeros(len(rows), 1), exact.matrix(x0))
    if out is None:
        return None, None
    flat = [r[0] for r in exact.rows_of(out)]
    w2n = [[Fraction(0)] * n for _ in range(n)]
    for (i, j), k in pos.items():
        w2n[i][j] = w2n[j][i] = flat[k]
    yn = [flat[len(upper) + i * n:len(upper) + (i + 1) * n] for i in range(l_dim)]
    return exact.matrix(w2n), exact.matrix(yn)


def closed_loop_constants(system: System, px, m, qx, pe, qe) -> dict[str, Fraction]:
    """Rational beta and constants of Theorem 7 that the kernel's checks accept (module docstring)."""
    mx, me = margins_of(px, qx), margins_of(pe, qe)
    alpha, delta = mx["lambda_min_Q_lower"], me["lambda_min_Q_lower"]
    n = system.n
    eye = exact.identity(n)
    pbm = px * system.B * m
    gamma = rational_above(float(np.linalg.norm(float_matrix(pbm), 2)) * (1 + 1e-9) + 1e-12)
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


def separation_matrices(system: System, px, m, qx, qe, pe, beta):
    """(W, Q_sep) of the separation route: V = xi^T W xi, dV/dt <= -xi^T Q_sep xi (theorems/theorem7.py)."""
    n = system.n
    pbm = px * system.B * m
    zero = exact.zeros(n, n)
    w = exact.blocks([[px, zero], [zero, pe * exact.qq(beta)]])
    q_sep = exact.blocks([[qx, pbm], [pbm.transpose(), qe * exact.qq(beta)]])
    return w, q_sep


def pbar_of(p):
    """(57): Pbar = [[2P, -P], [-P, P]] with P G = H^T satisfies Pbar G_cl = H_cl^T when K = 0."""
    return exact.blocks([[p * exact.qq(2), -p], [-p, p]])


def certify_closed_loop(system: System, *, observer: tuple | None = None, observer_P=None,
                        solvers=("CLARABEL", "SCS")) -> Certificate:
    """Theorems 7-9 (separation route): state feedback M (synthesized), observer (synthesized, or
    ``observer=(L, K)`` with ``observer_P``), beta and the exact closed-loop evidence."""
    _refuse_outside_theorem6(system, "closed-loop")
    sf = certify_state_feedback(system, solvers=solvers)
    if sf.status != "verified":
        return Certificate(design="closed-loop", status="infeasible-numerical" if sf.status != "unverified"
                           else "unverified", system=system,
                           provenance={"state_feedback": sf.status, **sf.provenance})
    if observer is None:
        ob = certify(system, "observer-basic", solvers=solvers)
        if ob.status != "verified" and system.form == "lcs":
            ob = certify(system, "observer-extended", solvers=solvers)
        if ob.status != "verified":
            return Certificate(design="closed-loop", status="infeasible-numerical" if ob.status != "unverified"
                               else "unverified", system=system, provenance={"observer": ob.status})
        pe, l_gain, k = ob.witness["P"], ob.witness["L"], ob.witness["K"]
    else:
        l_gain, k = exact.matrix(observer[0]), exact.matrix(observer[1])
        pe = exact.matrix(observer_P)
    px, m, qx = sf.witness["Px"], sf.witness["M"], sf.witness["Qx"]
    qe = lyapunov_q(system.A - l_gain * system.C, pe)
    consts = closed_loop_constants(system, px, m, qx, pe, qe)
    witness = {"Px": px, "M": m, "Qx": qx, "Pe": pe, "L": l_gain, "K": k, "Qe": qe}
    if exact.is_zero(k):
        witness["Pbar"] = pbar_of(pe)
    _, g_cl, h_cl = closed_loop_matrices(system_matrices(system), l_gain, k, m)
    if system.form == "lcs":
        witness["H_cl_G_cl"] = h_cl * g_cl
    w, q_sep = separation_matrices(system, px, m, qx, qe, pe, consts["beta"])
    cert = Certificate(design="closed-loop", status="verified", system=system, witness=witness,
                       margins=margins_of(w, q_sep), provenance=sf.provenance, constants=consts, route="separation")
    return cert.judged()


def closed_loop_system(system: System, M, L, K=None) -> System:
    """The closed loop of the plant (13)/(21) and its observer under u = M x_hat, in (x, e), with the input
    terms kept (contract v1.1): for an LCS z = H x + E M x_hat + F, z_hat = (H - KC) x_hat + K y + E M x_hat + F.
    With E = 0 this is (54)/(59); with E != 0 it is the loop (58)."""
    m = exact.matrix(M) if isinstance(M, list) else M
    l_gain = exact.matrix(L) if isinstance(L, list) else L
    k = exact.zeros(system.l, system.p) if K is None else (exact.matrix(K) if isinstance(K, list) else K)
    a_cl, g_cl, h_cl = closed_loop_matrices(system_matrices(system), l_gain, k, m)
    f2 = exact.rows_of(system.F) * 2
    from .systems import system_from_arrays
    rows = exact.rows_of
    return system_from_arrays(rows(a_cl), rows(g_cl), rows(h_cl), [[0] * (2 * system.n)],
                              F=[r[0] for r in f2], form=system.form, name=f"closed loop of {system.name}",
                              x0=None)
