"""Synthesis of observer certificates for LMI (30), and their exact recheck by the kernel.

Pipeline (each a named step; only the kernel's verdict may say ``verified``):

1. :func:`workbench.lmi.solve_observer_lmi` - a float candidate (P, L, K) with a margin;
2. :func:`rounded_candidate` - round to a decimal grid (:mod:`workbench.rounding`), then
   project exactly: K onto {(H - K C) G symmetric} (the solvability condition of
   G^T P = H - K C for symmetric P when G has full column rank), P onto {G^T P = H - K C} by
       P = P~ + G+^T R + R^T G+ - G+^T (R G) G+,   R = H - K C - G^T P~,   G+ = (G^T G)^{-1} G^T,
   which is exact because R G is symmetric;  L is rounded directly (small denominators);
3. rational margins, each proved by the kernel's semidefinite test;
4. :func:`certificates.verify_certificate` - the verdict; on failure a finer grid is tried.

When no candidate verifies, :func:`infeasibility_certificate` looks for an exact proof that
(30) has no solution: (a) an exact solution Y of the alternative with W1 = W2 = 0 when the
equality G^T P + K C = H has no symmetric solution; (a') W1 = e_i e_i^T, W2 = 0 when the
equality forces P_ii <= 0 (Example 1), Y solved exactly; (b) rounded multipliers of the dual SDP
(:func:`workbench.lmi.solve_observer_dual`).  Without one, the status is
``infeasible-numerical`` (never ``infeasible``), or ``unverified`` if the solver had a
candidate that no rounding made exact.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import numpy as np
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from certificates import FORMAT, Verdict, exact, format_rational, verify_certificate
from certificates.checks import lyapunov_q  # noqa: F401 (re-exported for benchmarks)

from . import lmi
from .errors import InputError
from .rounding import (float_matrix, pinv_left, project_affine, rational_above, rational_below,
                       round_matrix, snap_matrix)
from .systems import System

__all__ = ["Certificate", "certify", "verify", "DESIGNS", "OBSERVER_DESIGNS"]

OBSERVER_DESIGNS = ("observer-basic", "observer-extended")
DESIGNS = OBSERVER_DESIGNS + ("state-feedback", "closed-loop")
DIGITS = (4, 6, 8, 10, 12, 14, 16)


@dataclass
class Certificate:
    """A certificate with exact witness, exact margins and the kernel's claims."""

    design: str
    status: str                      # verified | infeasible | infeasible-numerical | unverified
    system: System
    witness: dict[str, DomainMatrix] = field(default_factory=dict)
    margins: dict[str, Fraction] = field(default_factory=dict)
    dual: dict | None = None
    verdict: Verdict | None = None
    provenance: dict = field(default_factory=dict)
    constants: dict[str, Fraction] = field(default_factory=dict)   # closed-loop constants (Theorem 7)

    @property
    def verified(self) -> bool:
        return self.status in ("verified", "infeasible") and self.verdict is not None and self.verdict.holds

    def exact(self, key: str) -> list[list[Fraction]]:
        """Witness matrix ``key`` as rows of Fractions."""
        return exact.rows_of(self.witness[key])

    def float(self, key: str) -> np.ndarray:
        """Witness matrix ``key`` as floats (for simulation and plots)."""
        return float_matrix(self.witness[key])

    @property
    def L(self) -> np.ndarray:
        return self.float("L")

    @property
    def K(self) -> np.ndarray:
        return self.float("K")

    @property
    def decay_rate(self) -> Fraction | None:
        return self.margins.get("decay_rate_lower")

    def to_json(self) -> dict:
        s = self.system
        out: dict = {
            "format": FORMAT, "design": self.design, "status": self.status,
            "system": {"form": s.form, "name": s.name,
                       **{k: exact.text_rows(getattr(s, k)) for k in ("A", "G", "H", "C", "B", "E", "F")},
                       **({"D": exact.text_rows(s.D)} if s.D is not None else {})},
        }
        if self.witness:
            out["witness"] = {k: exact.text_rows(v) for k, v in self.witness.items()}
            out["witness"].update({k: format_rational(v) for k, v in self.constants.items()})
        if self.margins:
            out["margins"] = {k: format_rational(v) for k, v in self.margins.items()}
        if self.dual is not None:
            kind = "state-feedback-farkas" if self.design == "state-feedback" else "lmi30-farkas"
            out["dual"] = {"kind": kind, **{k: exact.text_rows(v) for k, v in self.dual.items() if k != "kind"}}
        if self.verdict is not None:
            out["claims"] = [c.to_json() for c in self.verdict.claims]
        if self.provenance:
            out["provenance"] = self.provenance
        return out

    def judged(self, *, failed_status: str = "unverified") -> "Certificate":
        """Ask the kernel; ``status`` becomes "verified" only on its verdict (else ``failed_status``)."""
        self.verdict = verify(self)
        self.status = "verified" if self.verdict.holds else failed_status
        return self

    def save(self, path: str | Path) -> None:
        from certificates import write_certificate
        write_certificate(path, self.to_json())


def verify(cert: "Certificate | dict | str | Path") -> Verdict:
    """The kernel's verdict on a certificate object, its JSON data, or a file."""
    from certificates import read_certificate
    if isinstance(cert, Certificate):
        import json
        from decimal import Decimal
        data = json.loads(json.dumps(cert.to_json()), parse_float=Decimal)
        return verify_certificate(data)
    if isinstance(cert, (str, Path)):
        return verify_certificate(read_certificate(cert))
    return verify_certificate(cert)


def certify(system: System, design: str = "observer-basic", *, digits=DIGITS,
            solvers=("CLARABEL", "SCS")) -> Certificate:
    """Synthesize and exactly verify a certificate for ``design`` (see module docstring)."""
    if design not in DESIGNS:
        raise InputError(f"design={design!r} must be one of {', '.join(DESIGNS)}", key="--design")
    if design == "state-feedback":
        from .control import certify_state_feedback
        return certify_state_feedback(system, solvers=solvers)
    if design == "closed-loop":
        from .control import certify_closed_loop
        return certify_closed_loop(system, solvers=solvers)
    extended = design == "observer-extended"
    if system.D is not None and not exact.is_zero(system.D):
        return _certify_43(system, design, digits=digits, solvers=solvers)
    t0 = time.perf_counter()
    num = lmi.solve_observer_lmi(system.num("A"), system.num("G"), system.num("H"), system.num("C"),
                                 extended=extended, solvers=solvers)
    prov = {"solver": num.solver, "solver_status": num.status, "homogenized_margin": num.margin,
            "solve_seconds": round(time.perf_counter() - t0, 4)}
    if num.P is not None:
        for d in digits:
            cand = rounded_candidate(system, design, num, d)
            if cand is None:
                continue
            cand.provenance = {**prov, "digits": d}
            if cand.verdict.holds:
                return cand
        last = cand
    else:
        last = None
    infeasible = infeasibility_certificate(system, design, solvers=solvers)
    if infeasible is not None:
        infeasible.provenance = {**prov, **infeasible.provenance}
        return infeasible
    status = "unverified" if last is not None else "infeasible-numerical"
    cert = last if last is not None else Certificate(design=design, status=status, system=system)
    cert.status = status
    cert.provenance = {**prov, **cert.provenance}
    return cert


def _projected_k(system: System, k_float: np.ndarray, d: int) -> DomainMatrix | None:
    """Round K, then project it onto {K : (H - K C) G symmetric} (exact)."""
    g, h, c = system.G, system.H, system.C
    l_dim, p = system.l, system.p
    kr = round_matrix(k_float, d)
    if l_dim == 1:
        return kr
    x = c * g                                 # p x l
    xr = exact.rows_of(x)
    s0 = exact.rows_of(h * g - (h * g).transpose())
    rows, rhs = [], []
    for i in range(l_dim):
        for j in range(i + 1, l_dim):
            row = [QQ(0)] * (l_dim * p)
            for k in range(p):                # (K X)_ij - (K X)_ji
                row[i * p + k] += QQ(xr[k][j].numerator, xr[k][j].denominator)
                row[j * p + k] -= QQ(xr[k][i].numerator, xr[k][i].denominator)
            rows.append(row)
            rhs.append([exact.qq(s0[i][j])])
    m = DomainMatrix(rows, (len(rows), l_dim * p), QQ).to_dense()
    b = DomainMatrix(rhs, (len(rhs), 1), QQ).to_dense()
    kv = DomainMatrix([[e] for r in kr.to_list() for e in r], (l_dim * p, 1), QQ).to_dense()
    out = project_affine(m, b, kv)
    if out is None:
        return None
    flat = [r[0] for r in out.to_list()]
    return DomainMatrix([flat[i * p:(i + 1) * p] for i in range(l_dim)], (l_dim, p), QQ).to_dense()


def projected_p(system: System, p_tilde: DomainMatrix, k: DomainMatrix) -> DomainMatrix:
    """The exact projection of symmetric P~ onto {P = P^T : G^T P = H - K C} (module docstring)."""
    g = system.G
    gp = pinv_left(g)
    half = exact.qq(Fraction(1, 2))
    pt = (p_tilde + p_tilde.transpose()) * half
    r = system.H - k * system.C - g.transpose() * pt
    rg = r * g
    return pt + gp.transpose() * r + r.transpose() * gp - gp.transpose() * rg * gp


def rounded_candidate(system: System, design: str, num: lmi.LmiResult, d: int) -> Certificate | None:
    """Round the float solution to ``d`` digits, project exactly, add margins, let the kernel judge."""
    if design == "observer-extended":
        k = _projected_k(system, num.K, d)
        if k is None:
            return None
    else:
        k = exact.zeros(system.l, system.p)
    p = projected_p(system, round_matrix(num.P, d), k)
    l_gain = round_matrix(num.L, d)
    q = lyapunov_q(system.A - l_gain * system.C, p)
    witness = {"P": p, "L": l_gain, "K": k, "Q": q}
    cert = Certificate(design=design, status="unverified", system=system, witness=witness,
                       margins=_margins(p, q))
    cert.judged()
    return cert


def _bound(mat: DomainMatrix, guess: float, lower: bool) -> Fraction | None:
    """A short rational bound on an extreme eigenvalue that the kernel's PSD test accepts."""
    n = mat.shape[0]
    eye = exact.identity(n)
    simple = Fraction(guess).limit_denominator(1000)   # exact when the eigenvalue is a simple rational
    if abs(float(simple) - guess) <= 1e-12 * max(1.0, abs(guess)):
        shifted = mat - eye * exact.qq(simple) if lower else eye * exact.qq(simple) - mat
        if exact.is_positive_semidefinite(shifted):
            return simple
    slack = 1e-9 * max(1.0, abs(guess))
    for attempt in range(12):
        if lower:
            q = rational_below(guess - slack)
            ok = exact.is_positive_semidefinite(mat - eye * exact.qq(q))
        else:
            q = rational_above(guess + slack)
            ok = exact.is_positive_semidefinite(eye * exact.qq(q) - mat)
        if ok:
            return q
        slack = slack * 100 + 1e-12
    return None


def _margins(p: DomainMatrix, q: DomainMatrix) -> dict[str, Fraction]:
    ev_p = np.linalg.eigvalsh(float_matrix(p))
    ev_q = np.linalg.eigvalsh(float_matrix(q))
    out: dict[str, Fraction] = {}
    if ev_p[0] <= 0 or ev_q[0] <= 0:
        return out
    lo_p, hi_p = _bound(p, ev_p[0], True), _bound(p, ev_p[-1], False)
    lo_q = _bound(q, ev_q[0], True)
    if lo_p is not None and lo_p > 0:
        out["lambda_min_P_lower"] = lo_p
    if hi_p is not None:
        out["lambda_max_P_upper"] = hi_p
    if lo_q is not None and lo_q > 0:
        out["lambda_min_Q_lower"] = lo_q
    if "lambda_min_Q_lower" in out and "lambda_max_P_upper" in out:
        out["decay_rate_lower"] = out["lambda_min_Q_lower"] / (2 * out["lambda_max_P_upper"])
    return out


def _certify_43(system: System, design: str, *, digits, solvers) -> Certificate:
    """Remark 5 (systems with D): round (P, L, K, Q) of :func:`workbench.lmi.solve_observer_lmi_43`;
    Q is shrunk by 1% before rounding (slack for the exact (43) test); no equality to project on."""
    num = lmi.solve_observer_lmi_43(system.num("A"), system.num("G"), system.num("H"), system.num("C"),
                                    system.num("D"), extended=design == "observer-extended", solvers=solvers)
    prov = {"solver": num.solver, "solver_status": num.status, "margin": num.margin, "lmi": "(43)"}
    last = None
    if num.P is not None:
        for d in digits:
            p = round_matrix(num.P, d)
            p = (p + p.transpose()) * exact.qq(Fraction(1, 2))
            k = round_matrix(num.K, d) if design == "observer-extended" else exact.zeros(system.l, system.p)
            q = round_matrix(num.Q * 0.99, d)
            q = (q + q.transpose()) * exact.qq(Fraction(1, 2))
            cert = Certificate(design=design, status="unverified", system=system,
                               witness={"P": p, "L": round_matrix(num.L, d), "K": k, "Q": q}, margins=_margins(p, q),
                               provenance={**prov, "digits": d})
            cert.judged()
            last = cert
            if cert.verdict.holds:
                return cert
    cert = last or Certificate(design=design, status="infeasible-numerical", system=system, provenance=prov)
    if last is None:
        cert.status = "infeasible-numerical"
    return cert


# --- infeasibility -------------------------------------------------------------------------

def _equality_alternative(system: System, extended: bool, diag: int | None = None,
                          target: int = -1) -> DomainMatrix | None:
    """Exact Y with (G Y + Y^T G^T)/2 = W1, (extended) Y C^T = 0 and <Y, H> = target, if one exists.

    W1 = 0 (``diag`` None): then G^T P + K C = H has no symmetric solution (target -1).
    W1 = e_i e_i^T (``diag`` = i): then the equality forces P_ii <= 0 (target -1 or 0), the
    structure of Example 1 (P_11 = 0)."""
    g, h, c = exact.rows_of(system.G), exact.rows_of(system.H), exact.rows_of(system.C)
    n, l_dim, p = system.n, system.l, system.p
    nv = l_dim * n                      # unknown Y[a][b] at index a*n + b
    rows, rhs = [], []
    for i in range(n):                  # (G Y)_ij + (G Y)_ji = 2 (W1)_ij for i <= j
        for j in range(i, n):
            row = [Fraction(0)] * nv
            for a in range(l_dim):
                row[a * n + j] += g[i][a]
                row[a * n + i] += g[j][a]
            rows.append(row)
            rhs.append(Fraction(2) if (diag is not None and i == j == diag) else Fraction(0))
    if extended:
        for a in range(l_dim):          # (Y C^T)_ak = sum_b Y_ab C_kb = 0
            for k in range(p):
                row = [Fraction(0)] * nv
                for b in range(n):
                    row[a * n + b] += c[k][b]
                rows.append(row)
                rhs.append(Fraction(0))
    rows.append([h[a][b] for a in range(l_dim) for b in range(n)])
    rhs.append(Fraction(target))
    m = exact.matrix(rows)
    aug = exact.matrix([r + [b] for r, b in zip(rows, rhs)])
    if exact.rank(m) != exact.rank(aug):
        return None
    sol = project_affine(m, exact.matrix([[b] for b in rhs]), exact.zeros(nv, 1))
    if sol is None:
        return None
    flat = [r[0] for r in exact.rows_of(sol)]
    return exact.matrix([flat[a * n:(a + 1) * n] for a in range(l_dim)])


def _null_projector(c: DomainMatrix) -> DomainMatrix:
    """Exact orthogonal projector onto null(C) (rows of C made independent first)."""
    n = c.shape[1]
    _, pivots = c.transpose().rref()
    if not pivots:
        return exact.identity(n)
    cr = exact.matrix([exact.rows_of(c)[i] for i in pivots])
    return exact.identity(n) - cr.transpose() * (cr * cr.transpose()).inv() * cr


def infeasibility_certificate(system: System, design: str, *, solvers=("CLARABEL", "SCS")) -> Certificate | None:
    """An exactly verified proof that (30) has no solution, or None (see module docstring)."""
    extended = design == "observer-extended"
    n = system.n
    y = _equality_alternative(system, extended)
    if y is not None:
        dual = {"W1": exact.zeros(n, n), "W2": exact.zeros(n, n), "Y": y}
        cert = _infeasible_cert(system, design, dual, "equality G^T P + K C = H has no symmetric solution")
        if cert.verdict.holds:
            return cert
    for i in range(n):                  # a diagonal entry of P forced to be <= 0 (Example 1)
        for target in (-1, 0):
            y = _equality_alternative(system, extended, diag=i, target=target)
            if y is None:
                continue
            w1 = exact.matrix([[Fraction(int(a == b == i)) for b in range(n)] for a in range(n)])
            dual = {"W1": w1, "W2": exact.zeros(n, n), "Y": y}
            cert = _infeasible_cert(system, design, dual, f"G^T P + K C = H forces P_{i + 1}{i + 1} <= 0")
            if cert.verdict.holds:
                return cert
    d = lmi.solve_observer_dual(system.num("A"), system.num("G"), system.num("H"), system.num("C"),
                                extended=extended, solvers=solvers)
    if d.Y is None or not (d.value <= 1e-6):
        return None
    proj = _null_projector(system.C)
    half = exact.qq(Fraction(1, 2))
    attempts = [("snap", den) for den in (1, 10, 100, 1000, 10 ** 6)] + [("grid", dg) for dg in (4, 8, 12)]
    for how, arg in attempts:
        rnd = snap_matrix if how == "snap" else round_matrix
        w2 = rnd(d.W2, arg)
        w2 = proj * ((w2 + w2.transpose()) * half) * proj
        yr = rnd(d.Y, arg)
        if extended:
            yr = yr * proj
        gy = system.G * yr
        w1 = system.A * w2 + w2 * system.A.transpose() + (gy + gy.transpose()) * half
        cert = _infeasible_cert(system, design, {"W1": w1, "W2": w2, "Y": yr},
                                f"rounded dual SDP multipliers ({how} {arg})")
        if cert.verdict.holds:
            return cert
    return None


def _infeasible_cert(system: System, design: str, dual: dict, how: str) -> Certificate:
    cert = Certificate(design=design, status="infeasible", system=system, dual=dual,
                       provenance={"infeasibility": how})
    cert.verdict = verify(cert)
    return cert
