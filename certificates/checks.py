"""The kernel's exact checks for the observer designs (Section 4), and the pieces shared by every
design.  Every claim is computed from the data on its own (no claim is skipped because another
failed), so each one can be the only false claim of some certificate.

Quadratic-form claims ("X positive definite", the margins) are about x^T X x, i.e. the symmetric
part of X: the paper's definition (Section 2.1) of a positive definite, not necessarily symmetric,
matrix.  Symmetry is its own claim ("X == X^T").

Observer designs, D = 0 (LMI (30)), witness P, L, K (and optionally Q):
  ``G full column rank``, ``P == P^T``, ``P positive definite``, ``K == 0`` (basic design),
  ``G^T P == H - K C`` ((30) third line, (5b)), ``Q == -(A-LC)^T P - P(A-LC)`` (if Q is stored),
  ``Q positive definite`` ((30) first line, (5a)), and the margins (below).
Observer designs, D != 0 (Remark 5, (43)), witness P, L, K, Q:
  ``G full column rank``, ``K == 0`` (basic), ``P == P^T``, ``P positive definite``, ``Q == Q^T``,
  ``Q positive definite``, ``(43) >= 0``, margins.
Observer under noise and disturbance (``observer-robust``; its proposition and proof:
:mod:`theorems.noise_iss`), witness P, L (K = 0), gamma_v (and gamma_d when the system has Bd):
  every claim of the basic design, ``D == 0``, ``decay_rate_lower stated`` (the envelope's nu), and
  ``gamma_v >= 0, gamma_v^2 I - L^T P L >= 0``    then |P^(1/2) L v| <= gamma_v |v| for every v,
  ``gamma_d >= 0, gamma_d^2 I - Bd^T P Bd >= 0``  then |P^(1/2) Bd d| <= gamma_d |d| for every d.
  On the route ``bounded-range`` (the extended observer, K free, witness also kappa and delta), ``K == 0`` is
  not claimed and two claims are added:
  ``kappa >= 0, kappa^2 I - K^T K >= 0``  then |K v| <= kappa |v| for every v;
  ``rho has bounded range: delta >= 0, delta^2 >= sum of its components' squared range widths``  the widths
  from the map the file states (:func:`certificates.canonical.range_widths`: None, so false, for
  complementarity, a normal cone, a sloped dead zone or an unstated map); then |w - w_hat| <= delta for any
  two values of rho, componentwise |w_i - w_hat_i| <= width_i.
Margins of a pair (P, Q), each proved by an exact semidefinite test (contract v1.1):
  ``lambda_min(P) >= lambda_min_P_lower > 0``   P - lower I >= 0,
  ``lambda_max(P) <= lambda_max_P_upper``       upper I - P >= 0,
  ``lambda_min(Q) >= lambda_min_Q_lower > 0``   Q - lower I >= 0,
  ``decay_rate_lower = nu > 0 with Q - 2 nu P >= 0``: then d/dt e^T P e <= -e^T Q e <= -2 nu e^T P e,
  so ||e(t)||_P <= exp(-nu t) ||e(0)||_P.  Since Q >= lambda_min(Q) I >= (lambda_min(Q)/lambda_max(P)) P,
  nu = lambda_min(Q) / (2 lambda_max(P)) (the rate of (36)/(50)) always qualifies.

Infeasibility of (30) (``dual`` of kind ``lmi30-farkas``), multipliers W1, W2, Y:
  For every symmetric P and every Z = P L, K the identity
      <W1, P> + <W2, Q(P, Z)> = <Y, G^T P + K C>,   Q(P, Z) = -A^T P - P A + C^T Z^T + Z C,
  holds iff  W1 - (A W2 + W2 A^T) = (G Y + Y^T G^T)/2,  W2 C^T = 0  and (K free) Y C^T = 0.
  If moreover W1, W2 >= 0 and either <Y, H> < 0, or <Y, H> <= 0 with (W1, W2) != 0, then no
  P > 0, Q > 0 satisfies (30): a feasible point would make the left side > 0 (or the identity
  0 = <Y, H> < 0) while the right side is <Y, H> <= 0.  With W1 = W2 = 0 the certificate
  proves that the equality G^T P + K C = H alone has no symmetric solution.  It proves the
  design's proposition only when D = 0 (claim ``D == 0``): with D != 0 the design is (43).
"""
from __future__ import annotations

from fractions import Fraction

from sympy.polys.matrices import DomainMatrix

from . import exact
from .canonical import range_widths
from .exact import (equal, identity, is_positive_definite, is_positive_semidefinite, is_symmetric, is_zero, qq,
                    rank, symmetric_part)
from .verdict import Ledger

__all__ = ["lyapunov_q", "check_observer", "check_noise_gains", "check_observer_infeasible", "check_margins", "check_triple",
           "full_column_rank", "matrix_43"]


def lyapunov_q(a_l: DomainMatrix, p: DomainMatrix) -> DomainMatrix:
    """Q := -(A_L)^T P - P A_L, the matrix of (5a)/(30).

    Parameters
    ----------
    a_l, p : sympy.polys.matrices.DomainMatrix
        The closed-loop matrix (A - LC, A + BM, A_cl) and the storage.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    pa = p * a_l
    if is_symmetric(p):       # A^T P = (P A)^T: one product instead of two
        return -(pa + pa.transpose())
    return -(a_l.transpose() * p) - pa


def full_column_rank(v: Ledger, g: DomainMatrix) -> None:
    """The claim ``G full column rank`` (the standing hypothesis of Sections 3-5).

    Parameters
    ----------
    v : Ledger
        Where the claims go.
    g : sympy.polys.matrices.DomainMatrix
        G.
    """
    v.add("G full column rank", rank(g) == g.shape[1], f"rank {rank(g)} of {g.shape[1]} columns")


def positive_form(m: DomainMatrix) -> bool:
    """x^T m x > 0 for every x != 0 (the symmetric part is positive definite)."""
    return is_positive_definite(m if is_symmetric(m) else symmetric_part(m))


def check_triple(v: Ledger, p_name: str, q_name: str, a_closed: DomainMatrix, g: DomainMatrix,
                 h_target: DomainMatrix, h_text: str, p: DomainMatrix, q_stored: DomainMatrix | None,
                 a_text: str) -> DomainMatrix:
    """The claims of strict passivity (5) of (a_closed, G, h_target) with storage p: ``p == p^T``,
    ``p positive definite``, ``G^T p == h_text``, (stored) ``q == ...``, ``q positive definite``.

    Parameters
    ----------
    v : Ledger
        Where the claims go.
    p_name, q_name : str
        The symbols in the claims' names (P, Px, Pe, ...).
    a_closed, g, h_target : sympy.polys.matrices.DomainMatrix
        The triple.
    h_text : str
        h_target in the claim's name.
    p : sympy.polys.matrices.DomainMatrix
        The storage.
    q_stored : sympy.polys.matrices.DomainMatrix or None
        Q as stored in the file, checked against the computed one.
    a_text : str
        a_closed in the claim's name.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
        q = -(a_closed)^T p - p a_closed.
    """
    v.add(f"{p_name} == {p_name}^T", is_symmetric(p))
    v.add(f"{p_name} positive definite", positive_form(p))
    v.add(f"G^T {p_name} == {h_text}", equal(g.transpose() * p, h_target))
    q = lyapunov_q(a_closed, p)
    if q_stored is not None:
        v.add(f"{q_name} == -({a_text})^T {p_name} - {p_name}({a_text})", equal(q_stored, q))
    v.add(f"{q_name} positive definite", positive_form(q))
    return q


def check_margins(v: Ledger, p: DomainMatrix, q: DomainMatrix, margins: dict, p_name: str = "P",
                  q_name: str = "Q") -> None:
    """Every stored margin of the pair (p, q), proved by exact semidefinite tests (module docstring).

    Parameters
    ----------
    v : Ledger
        Where the claims go.
    p, q : sympy.polys.matrices.DomainMatrix
        The storage and its dissipation.
    margins : dict
        The file's margins (Fractions).
    p_name, q_name : str
        The symbols in the claims' names.
    """
    n = p.shape[0]
    eye = identity(n)
    ps, qs = symmetric_part(p), symmetric_part(q)
    if "lambda_min_P_lower" in margins:
        lo = margins["lambda_min_P_lower"]
        v.add(f"lambda_min({p_name}) >= lambda_min_P_lower > 0", lo > 0 and is_positive_semidefinite(ps - eye * qq(lo)))
    if "lambda_max_P_upper" in margins:
        hi = margins["lambda_max_P_upper"]
        v.add(f"lambda_max({p_name}) <= lambda_max_P_upper", is_positive_semidefinite(eye * qq(hi) - ps))
    if "lambda_min_Q_lower" in margins:
        lo = margins["lambda_min_Q_lower"]
        v.add(f"lambda_min({q_name}) >= lambda_min_Q_lower > 0", lo > 0 and is_positive_semidefinite(qs - eye * qq(lo)))
    if "decay_rate_lower" in margins:
        nu = margins["decay_rate_lower"]
        v.add(f"decay_rate_lower = nu > 0 with {q_name} - 2 nu {p_name} >= 0",
              nu > 0 and is_positive_semidefinite(qs - ps * qq(2 * nu)), f"nu = {nu}")


def matrix_43(a_l, g, h_kc, d, p, q) -> DomainMatrix:
    """The matrix of (43): [[-(A-LC)^T P - P(A-LC) - Q, -P G + (H-KC)^T], [-G^T P + (H-KC), D + D^T]].

    Parameters
    ----------
    a_l, g, h_kc, d, p, q : sympy.polys.matrices.DomainMatrix
        A - LC, G, H - KC, D, P, Q.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    off = -(p * g) + h_kc.transpose()
    return exact.blocks([[lyapunov_q(a_l, p) - q, off], [-(g.transpose() * p) + h_kc, d + d.transpose()]])


def check_observer(v: Ledger, cert: dict) -> None:
    """The claims of an observer certificate: LMI (30) when D = 0, Remark 5's (43) when D != 0.

    Parameters
    ----------
    v : Ledger
        Where the claims go.
    cert : dict
        A certificate as :func:`certificates.parse_certificate` returns it.
    """
    s, w, design = cert["system"], cert["witness"], cert["design"]
    a, g, h, c = s["A"], s["G"], s["H"], s["C"]
    p, l_gain, k = w["P"], w["L"], w["K"]
    full_column_rank(v, g)
    if design == "observer-basic" or (design == "observer-robust" and cert["route"] == "basic"):
        v.add("K == 0", is_zero(k))
    if design == "observer-robust":
        check_noise_gains(v, s, w, cert["margins"], cert["route"])
    if s["has_d"]:
        q = w["Q"]
        v.add("P == P^T", is_symmetric(p))
        v.add("P positive definite", positive_form(p))
        v.add("Q == Q^T", is_symmetric(q))
        v.add("Q positive definite", positive_form(q))
        v.add("(43) >= 0", is_positive_semidefinite(symmetric_part(matrix_43(a - l_gain * c, g, h - k * c, s["D"], p,
                                                                                q))))
    else:
        q = check_triple(v, "P", "Q", a - l_gain * c, g, h - k * c, "H - K C", p, w.get("Q"), "A-LC")
    check_margins(v, p, q, cert["margins"])


def check_noise_gains(v: Ledger, s: dict, w: dict, margins: dict, route: str = "basic") -> None:
    """The claims of ``observer-robust`` beyond the basic design's (module docstring): the noise and disturbance
    gains, the rate and the D the envelope needs, and on the route ``bounded-range`` kappa and delta.

    Parameters
    ----------
    v : Ledger
        Where the claims go.
    s, w, margins : dict
        The parsed system, witness and margins.
    route : {"basic", "bounded-range"}
        The certificate's route.
    """
    p, l_gain, gv = w["P"], w["L"], w["gamma_v"]
    v.add("D == 0 (the noise gain is proved for LMI (30), not for (43))", not s["has_d"])
    v.add("decay_rate_lower stated (the envelope's nu)", "decay_rate_lower" in margins)
    p_dim = l_gain.shape[1]
    v.add("gamma_v >= 0, gamma_v^2 I - L^T P L >= 0", gv >= 0 and is_positive_semidefinite(
        identity(p_dim) * qq(gv * gv) - symmetric_part(l_gain.transpose() * p * l_gain)), f"gamma_v = {gv}")
    if "Bd" in s:
        bd, gd = s["Bd"], w["gamma_d"]
        v.add("gamma_d >= 0, gamma_d^2 I - Bd^T P Bd >= 0", gd >= 0 and is_positive_semidefinite(
            identity(bd.shape[1]) * qq(gd * gd) - symmetric_part(bd.transpose() * p * bd)), f"gamma_d = {gd}")
    if route == "bounded-range":
        k, kappa, delta = w["K"], w["kappa"], w["delta"]
        v.add("kappa >= 0, kappa^2 I - K^T K >= 0", kappa >= 0 and is_positive_semidefinite(
            identity(p_dim) * qq(kappa * kappa) - k.transpose() * k), f"kappa = {kappa}")
        widths = range_widths(s["canonical"])
        v.add("rho has bounded range: delta >= 0, delta^2 >= sum of its components' squared range widths",
              widths is not None and delta >= 0 and delta * delta >= sum(x * x for x in widths),
              f"delta = {delta}; " + ("rho's range is unbounded or not stated (complementarity, a normal cone, a "
                                       "dead zone with a slope, an unstated map)" if widths is None else
                                       f"squared widths sum to {sum(x * x for x in widths)}"))


def check_observer_infeasible(v: Ledger, cert: dict) -> None:
    """The claims of a Farkas certificate that LMI (30) has no solution (module docstring).

    Parameters
    ----------
    v : Ledger
        Where the claims go.
    cert : dict
        A certificate as :func:`certificates.parse_certificate` returns it.
    """
    s, dual, design = cert["system"], cert["dual"], cert["design"]
    a, g, h, c = s["A"], s["G"], s["H"], s["C"]
    w1, w2, y = dual["W1"], dual["W2"], dual["Y"]
    v.add("D == 0 (with D != 0 the design is (43), which (30) does not decide)", not s["has_d"])
    v.add("W1 >= 0", is_positive_semidefinite(w1))
    v.add("W2 >= 0", is_positive_semidefinite(w2))
    v.add("W2 C^T == 0", is_zero(w2 * c.transpose()))
    if design == "observer-extended":
        v.add("Y C^T == 0", is_zero(y * c.transpose()))
    gy = g * y
    v.add("W1 - (A W2 + W2 A^T) == (G Y + Y^T G^T)/2",
          equal(w1 - (a * w2 + w2 * a.transpose()), (gy + gy.transpose()) * qq(Fraction(1, 2))))
    yh = exact.inner(y, h)
    nonzero = not (is_zero(w1) and is_zero(w2))
    v.add("<Y, H> < 0, or <Y, H> <= 0 with (W1, W2) != 0", yh < 0 or (yh <= 0 and nonzero), f"<Y, H> = {yh}")
