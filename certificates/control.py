"""Exact checks for Section 5: state feedback (Theorem 6), the separation route of the
certainty-equivalence loop (Theorems 7-9) and the direct route (Theorem 6 applied to (55)).

Every hypothesis on the system is checked on its canonical form (:mod:`certificates.canonical`): E below is
the constraint's input feedthrough as a translation of z (for a polyhedral map S(u) = {z : M z + N u + F >= 0},
the E with N = M E; the claim ``S(u) = S(0) - E u`` says one exists), and ``F >= 0`` is 0 in S(0) (for a
product of intervals lo <= F <= hi; for any other map 0 in rho(F) is an assumption of the proposition).

Theorem 6, witness Px, M (and optionally Qx), with the loop's own triple (A + BM, G, H + EM)
(u = M x makes z = (H + E M) x + F):
  ``D == 0``, ``S(u) = S(0) - E u`` (polyhedral maps), ``F >= 0`` (when the kernel can decide it),
  ``G full column rank``, ``Px == Px^T``,
  ``Px positive definite``, ``G^T Px == H + E M``, (stored) ``Qx == ...``, ``Qx positive definite``,
  margins of (Px, Qx).
Theorem 6, infeasibility (``dual`` of kind ``state-feedback-farkas``), multipliers W1, W2, Y (l x n):
  with X = Px^{-1}, Y_M = M X the design is  X > 0,  -(A X + X A^T + B Y_M + Y_M^T B^T) > 0,
  H X + E Y_M = G^T.  The identity  <W1, X> + <W2, -(A X + X A^T + B Y_M + Y_M^T B^T)> = <Y, H X + E Y_M>
  holds for every symmetric X and every Y_M iff
      W1 - (A^T W2 + W2 A) = (H^T Y + Y^T H)/2   and   2 B^T W2 + E^T Y = 0;
  with W1, W2 >= 0 and <Y, G^T> < 0 (or <= 0 with (W1, W2) != 0) no X, Y_M exists (as for (30)).
  With E = 0 this is the Farkas certificate of (30) on the transposed data (A^T, H^T, G^T, B^T).

Closed loop, separation route (Theorems 7-9), witness Px, M, Pe, L, K, beta (optional Qx, Qe, Pbar,
H_cl_G_cl and the constants of Theorem 7):
  ``D == 0``, ``E == 0`` (the canonical input feedthrough, E and N together: Theorems 7-9 need z = H x; with
  E != 0 the loop is (58)), ``F >= 0``,
  ``G full column rank``; both triples (Px, Qx) of (A + BM, G, H) and (Pe, Qe) of (A - LC, G, H - KC);
  ``beta > 0`` and ``Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]] positive definite``: with
  V = x^T Px x + beta e^T Pe e, dV/dt <= -xi^T Q_sep xi (theorems/theorem7.py), so V decays and
  decay_rate_lower = nu is proved by Q_sep - 2 nu W >= 0, W = diag(Px, beta Pe);
  well-posedness: the LCS (M = I, Theorem 9) ``H_cl G_cl is a P-matrix``; any other map (Theorem 8)
  ``rho = N(S; .) with S a polyhedron`` (when the certificate states its map), ``K == 0`` and Pbar with
  ``Pbar == Pbar^T``, ``Pbar positive definite``, ``Pbar G_cl == H_cl^T (57)`` (without Pbar the claim
  ``Pbar given`` is false: the evidence is required);
  Theorem 7's constants, when stored (all or none), each proved:
  alpha <= lambda_min(Qx), delta <= lambda_min(Qe), gamma >= ||Px B M||_2, alpha beta delta > gamma^2,
  pi <= lambda_min([[alpha, -gamma], [-gamma, beta delta]]), px_lo, px_hi, pe_lo, pe_hi eigenvalue bounds,
  c_max = max(px_hi, beta pe_hi), c_min = min(px_lo, beta pe_lo), sigma^2 >= c_max / c_min, mu == pi / (2 c_max):
  then |(x, e)(t)| <= sigma |(x, e)(0)| exp(-mu t).
Closed loop, direct route (witness route = "direct", M, L, K, Pcl, optional Qcl): with
  A_cl = [[A+BM, -BM], [0, A-LC]], G_cl = [[G, 0], [G, -G]], H_cl = [[H+EM, -EM], [H+EM, -(H-KC+EM)]]:
  ``D == 0``, ``S(u) = S(0) - E u`` (polyhedral maps), ``F >= 0``, ``G full column rank``, ``Pcl == Pcl^T``,
  ``Pcl positive definite``,
  ``G_cl^T Pcl == H_cl``, (stored) ``Qcl == ...``, ``Qcl positive definite``, margins of (Pcl, Qcl).
"""
from __future__ import annotations

from fractions import Fraction

from sympy.polys.matrices import DomainMatrix

from . import exact
from .checks import check_margins, check_triple, full_column_rank, positive_form
from .exact import (entrywise_nonnegative, equal, identity, is_p_matrix, is_positive_semidefinite, is_symmetric,
                    is_zero, qq, symmetric_part)
from .verdict import Ledger

__all__ = ["closed_loop_matrices", "canonical_matrices", "check_state_feedback", "check_state_feedback_infeasible",
           "check_closed_loop"]


def closed_loop_matrices(system: dict, l_gain: DomainMatrix, k: DomainMatrix, m: DomainMatrix):
    """A_cl, G_cl, H_cl of the loop in (x, e), with the E M terms kept (contract v1.1; (54) when E = 0).

    Parameters
    ----------
    system : dict
        The exact A, B, C, G, H and E, the constraint's input feedthrough as a translation of z (the
        canonical E, :mod:`certificates.canonical`).
    l_gain, k, m : sympy.polys.matrices.DomainMatrix
        L, K, M.

    Returns
    -------
    tuple of sympy.polys.matrices.DomainMatrix
        A_cl = [[A+BM, -BM], [0, A-LC]], G_cl = [[G, 0], [G, -G]], H_cl = [[H+EM, -EM], [H+EM, -(H-KC+EM)]].
    """
    a, b, c, g, h, e = (system[key] for key in ("A", "B", "C", "G", "H", "E"))
    n, l_dim = a.shape[0], g.shape[1]
    z = exact.zeros
    em = e * m
    a_cl = exact.blocks([[a + b * m, -(b * m)], [z(n, n), a - l_gain * c]])
    g_cl = exact.blocks([[g, z(n, l_dim)], [g, -g]])
    h_cl = exact.blocks([[h + em, -em], [h + em, -(h - k * c + em)]])
    return a_cl, g_cl, h_cl


def canonical_matrices(s: dict) -> dict | None:
    """A, B, C, G, H of a parsed system with E the canonical translation.

    Parameters
    ----------
    s : dict
        A parsed system (:func:`certificates.files.parse_system`).

    Returns
    -------
    dict or None
        None when the constraint does not move with u by a translation of z, so that u = M x gives no loop of
        the form (52).
    """
    e = s["canonical"].E
    if e is None:
        return None
    return {**{key: s[key] for key in ("A", "B", "C", "G", "H")}, "E": e}


def _data_hypotheses(v: Ledger, s: dict, *, need_e_zero: bool) -> dict:
    """The claims on the system data that Theorems 6-9 need, on the canonical data; returns the matrices with
    the canonical E (the plant's E standing in when there is none, the translation claim being false then)."""
    c = s["canonical"]
    v.add("D == 0 (Theorems 6-9 are for (13) without feedthrough)", not s["has_d"])
    if need_e_zero:
        v.add("E == 0 (Theorems 7-9 need z = H x; with E != 0 the loop is (58))", c.input_free(),
              "on the canonical system: E of the plant and the input part N of a normal-cone map together")
    elif c.kind == "polyhedral":
        v.add("S(u) = S(0) - E u (N = M E for some E: u = M x moves z by a translation)", c.E is not None)
    admissible = c.origin_admissible()
    if admissible is not None:
        v.add("F >= 0 (the origin is admissible: 0 <= w _|_ F >= 0)", admissible,
              "on the canonical system: 0 in S(0) = {z : M z + F >= 0}, the plant's F and the map's F together")
    full_column_rank(v, s["G"])
    mats = canonical_matrices(s)
    return mats if mats is not None else s


def check_state_feedback(v: Ledger, cert: dict) -> None:
    """The claims of Theorem 6 with the loop's triple (A + BM, G, H + EM) (module docstring).

    Parameters
    ----------
    v : Ledger
        Where the claims go.
    cert : dict
        A certificate as :func:`certificates.parse_certificate` returns it.
    """
    s, w = cert["system"], cert["witness"]
    d = _data_hypotheses(v, s, need_e_zero=False)
    px, m = w["Px"], w["M"]
    qx = check_triple(v, "Px", "Qx", d["A"] + d["B"] * m, d["G"], d["H"] + d["E"] * m, "H + E M", px, w.get("Qx"),
                      "A+BM")
    check_margins(v, px, qx, cert["margins"], "Px", "Qx")


def check_state_feedback_infeasible(v: Ledger, cert: dict) -> None:
    """The claims of a Farkas certificate that no M makes (A + BM, G, H + EM) strictly passive.

    Parameters
    ----------
    v : Ledger
        Where the claims go.
    cert : dict
        A certificate as :func:`certificates.parse_certificate` returns it.
    """
    s, dual = cert["system"], cert["dual"]
    c = s["canonical"]
    e = c.E if c.E is not None else s["E"]
    a, b, g, h = s["A"], s["B"], s["G"], s["H"]
    w1, w2, y = dual["W1"], dual["W2"], dual["Y"]
    v.add("D == 0 (Theorems 6-9 are for (13) without feedthrough)", not s["has_d"])
    if c.kind == "polyhedral":
        v.add("S(u) = S(0) - E u (N = M E for some E: u = M x moves z by a translation)", c.E is not None)
    v.add("W1 >= 0", is_positive_semidefinite(w1))
    v.add("W2 >= 0", is_positive_semidefinite(w2))
    v.add("2 B^T W2 + E^T Y == 0", is_zero(b.transpose() * w2 * qq(2) + e.transpose() * y))
    hy = h.transpose() * y
    v.add("W1 - (A^T W2 + W2 A) == (H^T Y + Y^T H)/2",
          equal(w1 - (a.transpose() * w2 + w2 * a), (hy + hy.transpose()) * qq(Fraction(1, 2))))
    yg = exact.inner(y, g.transpose())
    nonzero = not (is_zero(w1) and is_zero(w2))
    v.add("<Y, G^T> < 0, or <Y, G^T> <= 0 with (W1, W2) != 0", yg < 0 or (yg <= 0 and nonzero), f"<Y, G^T> = {yg}")


def check_closed_loop(v: Ledger, cert: dict) -> None:
    """The claims of a closed-loop certificate: the separation route (Theorems 7-9) or the direct route
    (Theorem 6 on (55)), by ``cert["route"]`` (module docstring).

    Parameters
    ----------
    v : Ledger
        Where the claims go.
    cert : dict
        A certificate as :func:`certificates.parse_certificate` returns it.
    """
    s, w = cert["system"], cert["witness"]
    if cert["route"] == "direct":
        _check_direct(v, cert)
        return
    d = _data_hypotheses(v, s, need_e_zero=True)
    a, b, c, g, h, e = (d[key] for key in ("A", "B", "C", "G", "H", "E"))
    px, m, pe, l_gain, k, beta = w["Px"], w["M"], w["Pe"], w["L"], w["K"], w["beta"]
    qx = check_triple(v, "Px", "Qx", a + b * m, g, h + e * m, "H + E M", px, w.get("Qx"), "A+BM")
    qe = check_triple(v, "Pe", "Qe", a - l_gain * c, g, h - k * c, "H - K C", pe, w.get("Qe"), "A-LC")
    n = a.shape[0]
    pbm = px * b * m
    q_sep = exact.blocks([[symmetric_part(qx), pbm], [pbm.transpose(), symmetric_part(qe) * qq(beta)]])
    v.add("beta > 0", beta > 0)
    v.add("Q_sep = [[Qx, Px B M], [(Px B M)^T, beta Qe]] positive definite", positive_form(q_sep))
    if w.get("constants"):
        _check_theorem7_constants(v, w["constants"], beta, px, pe, qx, qe, pbm, n)
    a_cl, g_cl, h_cl = closed_loop_matrices(d, l_gain, k, m)
    canon = s["canonical"]
    lcs = canon.is_complementarity()
    if not lcs:
        if canon.is_normal_cone() is not None:
            v.add("rho = N(S; .) with S a polyhedron (Theorem 8)", canon.is_normal_cone())
        v.add("K == 0 (Theorem 8: the basic observer)", is_zero(k))
        if "Pbar" not in w:
            v.add("Pbar given (Theorem 8's well-posedness evidence (57))", False)
    if "Pbar" in w:
        pbar = w["Pbar"]
        v.add("Pbar == Pbar^T", is_symmetric(pbar))
        v.add("Pbar positive definite", positive_form(pbar))
        v.add("Pbar G_cl == H_cl^T (57)", equal(pbar * g_cl, h_cl.transpose()))
    if lcs:
        v.add("H_cl G_cl is a P-matrix (Theorem 9)", is_p_matrix(h_cl * g_cl))
    if "H_cl_G_cl" in w:
        v.add("stored H_cl_G_cl == H_cl G_cl", equal(w["H_cl_G_cl"], h_cl * g_cl))
    zero = exact.zeros(n, n)
    weight = exact.blocks([[symmetric_part(px), zero], [zero, symmetric_part(pe) * qq(beta)]])
    check_margins(v, weight, q_sep, cert["margins"], "W", "Q_sep")


def _check_theorem7_constants(v: Ledger, k_: dict, beta, px, pe, qx, qe, pbm, n: int) -> None:
    eye = identity(n)
    psd = is_positive_semidefinite
    pxs, pes, qxs, qes = (symmetric_part(x) for x in (px, pe, qx, qe))
    al, de, ga, pi = k_["alpha"], k_["delta"], k_["gamma"], k_["pi"]
    v.add("alpha <= lambda_min(Qx), alpha > 0", al > 0 and psd(qxs - eye * qq(al)))
    v.add("delta <= lambda_min(Qe), delta > 0", de > 0 and psd(qes - eye * qq(de)))
    v.add("gamma >= ||Px B M||_2, gamma >= 0", ga >= 0 and psd(eye * qq(ga * ga) - pbm.transpose() * pbm))
    v.add("alpha beta delta > gamma^2", al * beta * de > ga * ga)
    two = exact.matrix([[al - pi, -ga], [-ga, beta * de - pi]])
    v.add("pi <= lambda_min([[alpha, -gamma], [-gamma, beta delta]]), pi > 0", pi > 0 and psd(two))
    v.add("px_lo <= lambda_min(Px) <= lambda_max(Px) <= px_hi, px_lo > 0",
          k_["px_lo"] > 0 and psd(pxs - eye * qq(k_["px_lo"])) and psd(eye * qq(k_["px_hi"]) - pxs))
    v.add("pe_lo <= lambda_min(Pe) <= lambda_max(Pe) <= pe_hi, pe_lo > 0",
          k_["pe_lo"] > 0 and psd(pes - eye * qq(k_["pe_lo"])) and psd(eye * qq(k_["pe_hi"]) - pes))
    c_max = max(k_["px_hi"], beta * k_["pe_hi"])
    c_min = min(k_["px_lo"], beta * k_["pe_lo"])
    v.add("sigma^2 >= c_max / c_min, sigma >= 0", c_min > 0 and k_["sigma"] >= 0 and k_["sigma"] ** 2 >= c_max / c_min)
    v.add("mu == pi / (2 c_max)", c_max > 0 and k_["mu"] == pi / (2 * c_max))


def _check_direct(v: Ledger, cert: dict) -> None:
    s, w = cert["system"], cert["witness"]
    d = _data_hypotheses(v, s, need_e_zero=False)
    a_cl, g_cl, h_cl = closed_loop_matrices(d, w["L"], w["K"], w["M"])
    pcl = w["Pcl"]
    v.add("Pcl == Pcl^T", is_symmetric(pcl))
    v.add("Pcl positive definite", positive_form(pcl))
    v.add("G_cl^T Pcl == H_cl", equal(g_cl.transpose() * pcl, h_cl))
    from .checks import lyapunov_q
    qcl = lyapunov_q(a_cl, pcl)
    if "Qcl" in w:
        v.add("Qcl == -A_cl^T Pcl - Pcl A_cl", equal(w["Qcl"], qcl))
    v.add("Qcl positive definite", positive_form(qcl))
    check_margins(v, pcl, qcl, cert["margins"], "Pcl", "Qcl")
