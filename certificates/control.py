"""Exact checks for Section 5: state feedback (Theorem 6), closed-loop stability (Theorem 7),
the separation principles (Theorems 8, 9).

Theorem 6, witness Px, M (and optionally Qx):
  ``Px == Px^T``, ``Px positive definite``, ``G^T Px == H``,
  ``Qx == -(A+BM)^T Px - Px(A+BM)`` (if stored), ``Qx positive definite``, rank G = l.

Theorem 6, infeasibility (``dual`` of kind ``state-feedback-farkas``): with X = Px^{-1}, Y = M X the LMI
  A X + X A^T + B Y + Y^T B^T < 0, H X = G^T, X > 0 is LMI (30) (K = 0) for the transposed data
  A' = A^T, G' = H^T, H' = G^T, C' = B^T in P = X, Z = -Y^T (so L' = -M^T): the Farkas certificate of
  :func:`certificates.checks.check_observer_infeasible` on the transposed data proves that no M
  renders (A + BM, G, H) strictly passive.  Its claims are named in the transposed symbols.

Theorem 7 (the constants the paper only proves exist), with Qe of the observer triple:
  alpha <= lambda_min(Qx)         proved by Qx - alpha I >= 0, alpha > 0
  delta <= lambda_min(Qe)         proved by Qe - delta I >= 0, delta > 0
  gamma >= ||Px B M||_2           proved by gamma^2 I - (Px B M)^T (Px B M) >= 0, gamma >= 0
  alpha beta delta > gamma^2,  beta > 0
  pi <= lambda_min([[alpha, -gamma], [-gamma, beta delta]])   proved by that matrix - pi I >= 0, pi > 0
  px_lo <= lambda_min(Px), px_hi >= lambda_max(Px), pe_lo, pe_hi likewise (PSD tests)
  c_max = max(px_hi, beta pe_hi), c_min = min(px_lo, beta pe_lo) > 0
  sigma >= 0 with sigma^2 >= c_max / c_min,   mu == pi / (2 c_max).
Then with V = x^T Px x + beta e^T Pe e (derivation in theorems/theorem7.py):
  dV/dt <= -alpha |x|^2 + 2 gamma |x| |e| - beta delta |e|^2 <= -pi |(x, e)|^2 <= -(pi / c_max) V,
  so |(x, e)(t)| <= sigma |(x, e)(0)| exp(-mu t).
Theorem 8 (K = 0, rho = N(S; .)): ``Pbar == [[2P, -P], [-P, P]]`` for P in {Px, Pe},
  ``Pbar G_cl == H_cl^T`` (57), ``Pbar positive definite``.
Theorem 9 (LCS): ``H_cl G_cl is a P-matrix`` (exact), with the structural evidence
  ``H G symmetric positive definite`` and ``(H - K C) G symmetric positive definite``; when the
  system has E: ``E == 0`` (with E != 0 the loop is the state-dependent sweeping process (58),
  which the paper leaves open, so Theorems 7 and 9 do not apply) and the P-matrix property of the
  loop's own matrix H_cl,E G_cl, H_cl,E = [[H + EM, -EM], [H + EM, -(H + EM) + KC]].
"""
from __future__ import annotations

from fractions import Fraction

from sympy.polys.matrices import DomainMatrix

from . import exact
from .checks import Verdict, _blocks, lyapunov_q
from .exact import equal, identity, is_p_matrix, is_positive_definite, is_positive_semidefinite, is_symmetric, qq, rank

__all__ = ["check_state_feedback", "check_state_feedback_infeasible", "check_closed_loop", "closed_loop_matrices",
           "CLOSED_LOOP_CONSTANTS", "transposed_system"]

CLOSED_LOOP_CONSTANTS = ("alpha", "delta", "gamma", "beta", "pi", "px_lo", "px_hi", "pe_lo", "pe_hi", "sigma", "mu")


def check_state_feedback(system: dict, witness: dict, v: Verdict | None = None, margins: dict | None = None) -> Verdict:
    """(A + B M, G, H) strictly passive with Px (Theorem 6); margins (of Px, Qx) as for observers."""
    a, b, g, h = system["A"], system["B"], system["G"], system["H"]
    px, m = witness["Px"], witness["M"]
    v = v if v is not None else Verdict()
    v.add("G full column rank", rank(g) == g.shape[1])
    sym = v.add("Px == Px^T", is_symmetric(px))
    v.add("Px positive definite", sym and is_positive_definite(px))
    v.add("G^T Px == H", equal(g.transpose() * px, h))
    qx = lyapunov_q(a + b * m, px)
    if "Qx" in witness:
        v.add("Qx == -(A+BM)^T Px - Px(A+BM)", equal(witness["Qx"], qx))
    v.add("Qx positive definite", is_positive_definite(qx))
    if margins:
        from .checks import _check_margins
        _check_margins(v, px, qx, margins, True)
    return v


def transposed_system(system: dict) -> dict:
    """(A^T, H^T, G^T, B^T) in the roles (A, G, H, C) of LMI (30): the dual of Theorem 6's LMI."""
    return {"A": system["A"].transpose(), "G": system["H"].transpose(), "H": system["G"].transpose(),
            "C": system["B"].transpose()}


def check_state_feedback_infeasible(system: dict, dual: dict) -> Verdict:
    """No M makes (A + BM, G, H) strictly passive: a Farkas certificate for the transposed (30)."""
    from .checks import check_observer_infeasible
    inner = check_observer_infeasible(transposed_system(system), dual, "observer-basic")
    v = Verdict()
    for c in inner.claims:
        v.add("(30) for (A^T, H^T, G^T, B^T): " + c.name, c.holds, c.detail)
    return v


def closed_loop_matrices(system: dict, l_gain: DomainMatrix, k: DomainMatrix, m: DomainMatrix):
    """A_cl, G_cl, H_cl of (54) in the coordinates (x, e)."""
    a, b, c, g, h = (system[key] for key in ("A", "B", "C", "G", "H"))
    n, l_dim = a.shape[0], g.shape[1]
    z = exact.zeros
    a_cl = _blocks([[a + b * m, -(b * m)], [z(n, n), a - l_gain * c]])
    g_cl = _blocks([[g, z(n, l_dim)], [g, -g]])
    h_cl = _blocks([[h, z(l_dim, n)], [h, -h + k * c]])
    return a_cl, g_cl, h_cl


def check_closed_loop(system: dict, witness: dict, constants: dict, design_form: str) -> Verdict:
    """Theorems 6-9 for the closed loop (54)/(59): both triples, the constants of Theorem 7,
    (57) when K = 0, the P-matrix property when the plant is an LCS."""
    from .checks import check_observer

    v = check_state_feedback(system, witness)
    obs = check_observer(system, {"P": witness["Pe"], "L": witness["L"], "K": witness["K"],
                                  **({"Q": witness["Qe"]} if "Qe" in witness else {})}, {}, "observer-extended")
    for c in obs.claims:
        if c.name != "G full column rank":
            v.add("observer: " + c.name, c.holds, c.detail)
    a, b, c_mat, g, h = (system[key] for key in ("A", "B", "C", "G", "H"))
    px, pe, m, l_gain, k = witness["Px"], witness["Pe"], witness["M"], witness["L"], witness["K"]
    qx = lyapunov_q(a + b * m, px)
    qe = lyapunov_q(a - l_gain * c_mat, pe)
    k_ = {key: constants.get(key) for key in CLOSED_LOOP_CONSTANTS}
    if all(val is not None for val in k_.values()):
        al, de, ga, be, pi = k_["alpha"], k_["delta"], k_["gamma"], k_["beta"], k_["pi"]
        n = a.shape[0]
        eye = identity(n)
        v.add("alpha <= lambda_min(Qx), alpha > 0", al > 0 and is_positive_semidefinite(qx - eye * qq(al)))
        v.add("delta <= lambda_min(Qe), delta > 0", de > 0 and is_positive_semidefinite(qe - eye * qq(de)))
        pbm = px * b * m
        v.add("gamma >= ||Px B M||_2", ga >= 0 and is_positive_semidefinite(eye * qq(ga * ga) - pbm.transpose() * pbm))
        v.add("alpha beta delta > gamma^2, beta > 0", be > 0 and al * be * de > ga * ga)
        two = exact.matrix([[al - pi, -ga], [-ga, be * de - pi]])
        v.add("pi <= lambda_min([[alpha, -gamma], [-gamma, beta delta]]), pi > 0",
              pi > 0 and is_positive_semidefinite(two))
        v.add("px_lo <= lambda_min(Px) <= lambda_max(Px) <= px_hi",
              k_["px_lo"] > 0 and is_positive_semidefinite(px - eye * qq(k_["px_lo"]))
              and is_positive_semidefinite(eye * qq(k_["px_hi"]) - px))
        v.add("pe_lo <= lambda_min(Pe) <= lambda_max(Pe) <= pe_hi",
              k_["pe_lo"] > 0 and is_positive_semidefinite(pe - eye * qq(k_["pe_lo"]))
              and is_positive_semidefinite(eye * qq(k_["pe_hi"]) - pe))
        c_max = max(k_["px_hi"], be * k_["pe_hi"])
        c_min = min(k_["px_lo"], be * k_["pe_lo"])
        v.add("sigma^2 >= c_max / c_min, sigma >= 0", c_min > 0 and k_["sigma"] >= 0
              and k_["sigma"] ** 2 >= c_max / c_min)
        v.add("mu == pi / (2 c_max)", k_["mu"] == pi / (2 * c_max))
    else:
        v.add("closed-loop constants present", False, "need " + ", ".join(CLOSED_LOOP_CONSTANTS))
    a_cl, g_cl, h_cl = closed_loop_matrices(system, l_gain, k, m)
    if exact.is_zero(k) and "Pbar" in witness:
        pbar = witness["Pbar"]
        for name, pp in (("Px", px), ("Pe", pe)):
            shape = _blocks([[pp * qq(Fraction(2)), -pp], [-pp, pp]])
            if equal(pbar, shape):
                v.add(f"Pbar == [[2P, -P], [-P, P]] with P = {name}", True)
                break
        else:
            v.add("Pbar == [[2P, -P], [-P, P]] with P = Px or Pe", False)
        v.add("Pbar G_cl == H_cl^T (57)", equal(pbar * g_cl, h_cl.transpose()))
        v.add("Pbar positive definite", is_positive_definite(pbar))
    if design_form == "lcs":
        mcl = h_cl * g_cl
        v.add("H_cl G_cl is a P-matrix", is_p_matrix(mcl))
        e_mat = system.get("E")
        if e_mat is not None:
            # With E != 0 the loop u = M x_hat makes z = H x + E M x_hat: the state-dependent sweeping
            # process (58), outside Theorems 7 and 9 (their proof needs z = H x).  Well-posedness of
            # that loop still follows from the P-matrix property of its own H_cl,E G_cl.
            v.add("E == 0 (Theorems 7, 9 need z = H x; E != 0 gives (58))", exact.is_zero(e_mat))
            em = e_mat * m
            h_e = _blocks([[h + em, -em], [h + em, -(h + em) + k * c_mat]])
            v.add("H_cl,E G_cl is a P-matrix (well-posedness of the loop with E)", is_p_matrix(h_e * g_cl))
        v.add("H G symmetric positive definite", is_positive_definite(h * g))
        v.add("(H - K C) G symmetric positive definite", is_positive_definite((h - k * c_mat) * g))
    return v
