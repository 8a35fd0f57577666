"""The kernel's exact checks: every claim a certificate makes, proved or refuted.

The public list (HOL Light style: everything that can say "verified" is here):

Observer designs (paper Section 4, LMI (30)), witness P, L, K (and optionally Q):
  * ``G full column rank``                       (standing hypothesis of Sections 3-4)
  * ``P == P^T``, ``P positive definite``
  * ``K == 0``                                   (basic observer (17) only)
  * ``G^T P == H - K C``                         ((30), third line; (5b))
  * ``Q == -(A-LC)^T P - P(A-LC)``               (only when Q is stored)
  * ``Q positive definite``                      ((30), first line; (5a))
  * margins, each proved by a semidefinite test:
    ``lambda_min(P) >= lambda_min_P_lower > 0``  (P - lower I >= 0),
    ``lambda_max(P) <= lambda_max_P_upper``      (upper I - P >= 0),
    ``lambda_min(Q) >= lambda_min_Q_lower > 0``  (Q - lower I >= 0),
    ``decay_rate_lower == lambda_min_Q_lower / (2 lambda_max_P_upper)``, the rate of (36)/(50).

Remark 5, the quadruple (A - LC, G, H - KC, D) of (43), witness P, Q:
  * ``P == P^T``, ``P positive definite``, ``Q == Q^T``, ``Q positive definite``
  * ``(43) >= 0``: [[-(A-LC)^T P - P(A-LC) - Q, -P G + (H-KC)^T], [-G^T P + (H-KC), D + D^T]] >= 0

Infeasibility of (30) (``dual`` of kind ``lmi30-farkas``), multipliers W1, W2, Y:
  For every symmetric P and every Z = P L, K the identity
      <W1, P> + <W2, Q(P, Z)> = <Y, G^T P + K C>,   Q(P, Z) = -A^T P - P A + C^T Z^T + Z C,
  holds iff  W1 - (A W2 + W2 A^T) = (G Y + Y^T G^T)/2,  W2 C^T = 0  and (K free) Y C^T = 0.
  If moreover W1, W2 >= 0 and either <Y, H> < 0, or <Y, H> <= 0 with (W1, W2) != 0, then no
  P > 0, Q > 0 satisfies (30): a feasible point would make the left side > 0 (or the identity
  0 = <Y, H> < 0) while the right side is <Y, H> <= 0.  With W1 = W2 = 0 the certificate
  proves that the equality G^T P + K C = H alone has no symmetric solution.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

from sympy.polys.matrices import DomainMatrix

from . import exact
from .exact import equal, identity, is_positive_definite, is_positive_semidefinite, is_symmetric, is_zero, qq, rank

__all__ = ["Claim", "Verdict", "check_observer", "check_observer_infeasible", "check_quadruple_43",
           "OBSERVER_DESIGNS"]

OBSERVER_DESIGNS = ("observer-basic", "observer-extended")


@dataclass(frozen=True)
class Claim:
    name: str
    holds: bool
    detail: str = ""

    def to_json(self) -> dict:
        out = {"name": self.name, "holds": self.holds}
        if self.detail:
            out["detail"] = self.detail
        return out


@dataclass
class Verdict:
    """The kernel's answer: every claim it checked, each true or false."""

    claims: list[Claim] = field(default_factory=list)

    def add(self, name: str, holds: bool, detail: str = "") -> bool:
        self.claims.append(Claim(name, bool(holds), detail))
        return bool(holds)

    @property
    def holds(self) -> bool:
        return bool(self.claims) and all(c.holds for c in self.claims)

    @property
    def failed(self) -> list[Claim]:
        return [c for c in self.claims if not c.holds]


def lyapunov_q(a_l: DomainMatrix, p: DomainMatrix) -> DomainMatrix:
    """Q := -(A_L)^T P - P A_L, the matrix of (5a)/(30)."""
    return -(a_l.transpose() * p) - p * a_l


def check_observer(system: dict, witness: dict, margins: dict, design: str) -> Verdict:
    """Exact check of an observer certificate for LMI (30) (K = 0 for the basic design); when the
    system has D != 0 (form (41)), for the quadruple (43) of Remark 5 instead (Q then a witness)."""
    a, g, h, c = system["A"], system["G"], system["H"], system["C"]
    p, l_gain, k = witness["P"], witness["L"], witness["K"]
    d = system.get("D")
    if d is not None and not is_zero(d):
        return _check_observer_43(system, witness, margins, design)
    v = Verdict()
    v.add("G full column rank", rank(g) == g.shape[1], f"rank {rank(g)} of {g.shape[1]} columns")
    sym = v.add("P == P^T", is_symmetric(p))
    pd = v.add("P positive definite", sym and is_positive_definite(p))
    if design == "observer-basic":
        v.add("K == 0", is_zero(k))
    v.add("G^T P == H - K C", equal(g.transpose() * p, h - k * c))
    q = lyapunov_q(a - l_gain * c, p)
    if "Q" in witness:
        v.add("Q == -(A-LC)^T P - P(A-LC)", equal(witness["Q"], q))
    v.add("Q positive definite", is_positive_definite(q))
    _check_margins(v, p, q, margins, pd)
    return v


def _check_observer_43(system: dict, witness: dict, margins: dict, design: str) -> Verdict:
    a, g, h, c, d = system["A"], system["G"], system["H"], system["C"], system["D"]
    p, l_gain, k = witness["P"], witness["L"], witness["K"]
    v = Verdict()
    v.add("G full column rank", rank(g) == g.shape[1], f"rank {rank(g)} of {g.shape[1]} columns")
    if design == "observer-basic":
        v.add("K == 0", is_zero(k))
    if "Q" not in witness:
        v.add("Q given (a witness of (43))", False)
        return v
    q = witness["Q"]
    for claim in check_quadruple_43(a - l_gain * c, g, h - k * c, d, p, q).claims:
        v.add(claim.name, claim.holds, claim.detail)
    _check_margins(v, p, q, margins, True)
    return v


def _check_margins(v: Verdict, p: DomainMatrix, q: DomainMatrix, margins: dict, p_pd: bool) -> None:
    n = p.shape[0]
    eye = identity(n)
    lo_p = margins.get("lambda_min_P_lower")
    hi_p = margins.get("lambda_max_P_upper")
    lo_q = margins.get("lambda_min_Q_lower")
    rate = margins.get("decay_rate_lower")
    if lo_p is not None:
        v.add("lambda_min(P) >= lambda_min_P_lower > 0",
              lo_p > 0 and is_positive_semidefinite(p - eye * qq(lo_p)))
    if hi_p is not None:
        v.add("lambda_max(P) <= lambda_max_P_upper", is_positive_semidefinite(eye * qq(hi_p) - p))
    if lo_q is not None:
        v.add("lambda_min(Q) >= lambda_min_Q_lower > 0",
              lo_q > 0 and is_positive_semidefinite(q - eye * qq(lo_q)))
    if rate is not None:
        ok = lo_q is not None and hi_p is not None and hi_p > 0 and rate == lo_q / (2 * hi_p)
        v.add("decay_rate_lower == lambda_min_Q_lower / (2 lambda_max_P_upper)", ok)


def check_observer_infeasible(system: dict, dual: dict, design: str) -> Verdict:
    """Exact check of a Farkas certificate that LMI (30) has no solution (see module docstring)."""
    a, g, h, c = system["A"], system["G"], system["H"], system["C"]
    w1, w2, y = dual["W1"], dual["W2"], dual["Y"]
    v = Verdict()
    v.add("W1 >= 0", is_positive_semidefinite(w1))
    v.add("W2 >= 0", is_positive_semidefinite(w2))
    v.add("W2 C^T == 0", is_zero(w2 * c.transpose()))
    if design == "observer-extended":
        v.add("Y C^T == 0", is_zero(y * c.transpose()))
    gy = g * y
    half = qq(Fraction(1, 2))
    v.add("W1 - (A W2 + W2 A^T) == (G Y + Y^T G^T)/2",
          equal(w1 - (a * w2 + w2 * a.transpose()), (gy + gy.transpose()) * half))
    yh = exact.inner(y, h)
    nonzero = not (is_zero(w1) and is_zero(w2))
    v.add("<Y, H> < 0, or <Y, H> <= 0 with (W1, W2) != 0",
          yh < 0 or (yh <= 0 and nonzero), f"<Y, H> = {yh}")
    return v


def _blocks(rows_of_blocks) -> DomainMatrix:
    """An exact block matrix from a list of rows of DomainMatrix blocks."""
    out = []
    for brow in rows_of_blocks:
        lists = [b.to_list() for b in brow]
        for i in range(brow[0].shape[0]):
            out.append([x for lst in lists for x in lst[i]])
    return DomainMatrix(out, (len(out), len(out[0])), brow[0].domain).to_dense()


def check_quadruple_43(a_l: DomainMatrix, g: DomainMatrix, h_kc: DomainMatrix, d: DomainMatrix,
                       p: DomainMatrix, q: DomainMatrix) -> Verdict:
    """Exact check that (A - LC, G, H - KC, D) is strictly passive in the sense of (43)."""
    v = Verdict()
    v.add("P == P^T", is_symmetric(p))
    v.add("P positive definite", is_positive_definite(p))
    v.add("Q == Q^T", is_symmetric(q))
    v.add("Q positive definite", is_positive_definite(q))
    off = -(p * g) + h_kc.transpose()
    m43 = _blocks([[lyapunov_q(a_l, p) - q, off], [off.transpose(), d + d.transpose()]])
    v.add("(43) >= 0", is_positive_semidefinite(m43))
    return v
