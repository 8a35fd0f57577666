"""Synthesis of observer certificates for LMI (30), and their exact recheck by the kernel.

Pipeline (each a named step; only the kernel's verdict may say ``verified``):

1. :func:`workbench.lmi.solve_observer_lmi` - a float candidate (P, L, K) with a margin;
2. :func:`rounded_candidate` - round to a decimal grid (:mod:`workbench.rounding`), then
   project exactly: K onto {(H - K C) G symmetric} (the solvability condition of
   G^T P = H - K C for symmetric P when G has full column rank), P onto {G^T P = H - K C}
   (:func:`workbench.rounding.projected_storage`); L is rounded directly (small denominators);
3. rational margins (:func:`margins_of`), each proved by the kernel's semidefinite test,
   among them the P-norm rate nu with Q - 2 nu P >= 0 (contract v1.1), the largest the
   generalized eigenvalues allow and never below lambda_min(Q) / (2 lambda_max(P));
4. :func:`certificates.verify_certificate` - the verdict; on failure a finer grid is tried.

When no candidate verifies, :func:`infeasibility_certificate` looks for an exact proof that
(30) has no solution: (a) an exact solution Y of the alternative with W1 = W2 = 0 when the
equality G^T P + K C = H has no symmetric solution; (a') W1 = e_i e_i^T, W2 = 0 when the
equality forces P_ii <= 0 (Example 1), Y solved exactly; (b) rounded multipliers of the dual SDP
(:func:`workbench.lmi.solve_observer_dual`).  Without one, the status is
``infeasible-numerical`` (never ``infeasible``), or ``unverified`` if the solver had a
candidate that no rounding made exact.  A certificate that the kernel does not verify keeps its
witness (for inspection) but no margins: the engine never stores a bound the kernel did not prove.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import numpy as np
from sympy.polys.matrices import DomainMatrix

from certificates import DESIGN_NAMES, DESIGNS, FORMAT, Verdict, exact, format_rational, verify_certificate
from certificates.checks import lyapunov_q

from . import lmi
from .errors import InputError
from .rounding import (float_matrix, project_affine, project_symmetric_product, projected_storage, rational_above,
                       rational_below, round_matrix, snap_matrix)
from .systems import System

__all__ = ["Certificate", "certify", "verify", "DESIGNS", "OBSERVER_DESIGNS", "margins_of", "lyapunov_q",
           "exact_alternative", "null_projector"]

OBSERVER_DESIGNS = ("observer-basic", "observer-extended")
DIGITS = (4, 6, 8, 10, 12, 14, 16)


@dataclass
class Certificate:
    """A certificate with exact witness, exact margins and the kernel's verdict."""

    design: str
    status: str                      # verified | infeasible | infeasible-numerical | unverified | refuted
    system: System
    witness: dict[str, DomainMatrix] = field(default_factory=dict)
    margins: dict[str, Fraction] = field(default_factory=dict)
    dual: dict | None = None
    verdict: Verdict | None = None
    provenance: dict = field(default_factory=dict)
    constants: dict[str, Fraction] = field(default_factory=dict)   # witness scalars: beta, Theorem 7's constants
    route: str = ""                  # closed loop: "separation" or "direct"

    @property
    def verified(self) -> bool:
        return self.verdict is not None and self.verdict.holds and self.status in ("verified", "infeasible")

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
        system = {"form": s.form, "name": s.name,
                  **{k: exact.text_rows(getattr(s, k)) for k in ("A", "G", "H", "C", "B", "E", "F")}}
        if s.D is not None:
            system["D"] = exact.text_rows(s.D)
        out: dict = {"format": FORMAT, "design": self.design, "status": self.status, "system": system}
        if self.witness:
            wit = {k: exact.text_rows(v) for k, v in self.witness.items()}
            wit.update({k: format_rational(v) for k, v in self.constants.items()})
            if self.route:
                wit["route"] = self.route
            out["witness"] = wit
        if self.margins:
            out["margins"] = {k: format_rational(v) for k, v in self.margins.items()}
        if self.dual is not None:
            out["dual"] = {"kind": DESIGNS[self.design].dual_kind,
                           **{k: exact.text_rows(v) for k, v in self.dual.items() if k != "kind"}}
        if self.verdict is not None:
            out["proposition"] = self.verdict.proposition.to_json()
            out["claims"] = [c.to_json() for c in self.verdict.claims]
        if self.provenance:
            out["provenance"] = self.provenance
        return out

    def judged(self, *, failed_status: str = "unverified") -> "Certificate":
        """Ask the kernel.  ``status`` becomes the kernel's ("verified" or "infeasible") only on its
        verdict, else ``failed_status``; an unverified certificate loses its margins and constants."""
        claimed = self.status
        if self.status not in ("infeasible",):
            self.status = "verified"          # what is being claimed; the kernel decides
        self.verdict = verify(self)
        if self.verdict.holds:
            self.status = self.verdict.status
        else:
            self.status = failed_status if claimed != "infeasible" else "unverified"
            self.margins = {}
            self.constants = {k: v for k, v in self.constants.items() if k == "beta"}
        return self

    def save(self, path: str | Path) -> None:
        """Write the certificate file (format ``passivity-workbench/certificate/v1``)."""
        import json
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_json(), indent=2) + "\n", encoding="utf-8")


def verify(cert: "Certificate | dict | str | Path") -> Verdict:
    """The kernel's verdict on a certificate object, its JSON data, or a file."""
    from certificates import parse_json, read_certificate
    if isinstance(cert, Certificate):
        import json
        return verify_certificate(parse_json(json.dumps(cert.to_json())))
    if isinstance(cert, (str, Path)):
        return verify_certificate(read_certificate(cert))
    return verify_certificate(cert)


def certify(system: System, design: str = "observer-basic", *, digits=DIGITS,
            solvers=("CLARABEL", "SCS")) -> Certificate:
    """Synthesize and exactly verify a certificate for ``design`` (see module docstring)."""
    if design not in DESIGN_NAMES:
        raise InputError(f"design={design!r} must be one of {', '.join(DESIGN_NAMES)}", key="--design")
    lmi.check_synthesis_size(system.n)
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
    last = None
    if num.P is not None:
        for d in digits:
            cand = rounded_candidate(system, design, num, d)
            if cand is None:
                continue
            cand.provenance = {**prov, "digits": d}
            last = cand
            if cand.verdict.holds:
                return cand
    infeasible = infeasibility_certificate(system, design, solvers=solvers)
    if infeasible is not None:
        infeasible.provenance = {**prov, **infeasible.provenance}
        return infeasible
    status = "unverified" if last is not None else "infeasible-numerical"
    cert = last if last is not None else Certificate(design=design, status=status, system=system)
    cert.status = status
    cert.provenance = {**prov, **cert.provenance}
    return cert


def rounded_candidate(system: System, design: str, num: lmi.LmiResult, d: int) -> Certificate | None:
    """Round the float solution to ``d`` digits, project exactly, add margins, let the kernel judge."""
    if design == "observer-extended":
        k = project_symmetric_product(system.H * system.G, -exact.identity(system.l), system.C * system.G,
                                      round_matrix(num.K, d))
        if k is None:
            return None
    else:
        k = exact.zeros(system.l, system.p)
    p = projected_storage(system.G, system.H - k * system.C, round_matrix(num.P, d))
    l_gain = round_matrix(num.L, d)
    q = lyapunov_q(system.A - l_gain * system.C, p)
    cert = Certificate(design=design, status="verified", system=system, witness={"P": p, "L": l_gain, "K": k, "Q": q},
                       margins=margins_of(p, q))
    return cert.judged()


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
    for _ in range(12):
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


def _rate(p: DomainMatrix, q: DomainMatrix, base: Fraction) -> Fraction:
    """The P-norm rate: the largest short rational nu with Q - 2 nu P >= 0 (exact), at least ``base``."""
    from scipy.linalg import eigh
    pf, qf = float_matrix(p), float_matrix(q)
    try:
        guess = 0.5 * float(eigh(qf, pf, eigvals_only=True)[0])
    except (ValueError, np.linalg.LinAlgError):
        return base
    for shrink in (1e-9, 1e-6, 1e-3):
        nu = rational_below(guess * (1 - shrink))
        if nu <= base:
            return base
        if exact.is_positive_semidefinite(q - p * exact.qq(2 * nu)):
            return nu
    return base


def margins_of(p: DomainMatrix, q: DomainMatrix) -> dict[str, Fraction]:
    """Rational margins of the pair (P, Q) for the kernel to prove (module docstring, step 3)."""
    ev_p = np.linalg.eigvalsh(float_matrix(p))
    ev_q = np.linalg.eigvalsh(float_matrix(q))
    out: dict[str, Fraction] = {}
    if ev_p[0] <= 0 or ev_q[0] <= 0 or not exact.is_symmetric(p) or not exact.is_symmetric(q):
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
        out["decay_rate_lower"] = _rate(p, q, out["lambda_min_Q_lower"] / (2 * out["lambda_max_P_upper"]))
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
            cert = Certificate(design=design, status="verified", system=system,
                               witness={"P": p, "L": round_matrix(num.L, d), "K": k, "Q": q}, margins=margins_of(p, q),
                               provenance={**prov, "digits": d})
            last = cert.judged()
            if cert.verdict.holds:
                return cert
    cert = last or Certificate(design=design, status="infeasible-numerical", system=system, provenance=prov)
    if last is None:
        cert.status = "infeasible-numerical"
    return cert


# --- infeasibility -------------------------------------------------------------------------

def exact_alternative(gm: DomainMatrix, hm: DomainMatrix, extra: list[list[Fraction]], *, diag: int | None = None,
                      target: int = -1) -> DomainMatrix | None:
    """An exact Y (r x n) with (gm Y + Y^T gm^T)/2 = W1, the linear conditions ``extra`` (rows over
    vec(Y), right side 0) and <Y, hm> = target, if one exists; W1 = 0 (``diag`` None) or e_i e_i^T.

    Observers (:mod:`certificates.checks`): gm = G, hm = H, extra = {Y C^T = 0} for the extended
    design.  State feedback (:mod:`certificates.control`): gm = H^T, hm = G^T, extra = {E^T Y = 0}.
    W1 = 0: the equality alone has no symmetric solution; W1 = e_i e_i^T: it forces P_ii <= 0."""
    g, h = exact.rows_of(gm), exact.rows_of(hm)
    n, r = gm.shape
    nv = r * n                          # unknown Y[a][b] at index a*n + b
    rows, rhs = [], []
    for i in range(n):                  # (gm Y)_ij + (gm Y)_ji = 2 (W1)_ij for i <= j
        for j in range(i, n):
            row = [Fraction(0)] * nv
            for a in range(r):
                row[a * n + j] += g[i][a]
                row[a * n + i] += g[j][a]
            rows.append(row)
            rhs.append(Fraction(2) if (diag is not None and i == j == diag) else Fraction(0))
    for row in extra:
        rows.append(list(row))
        rhs.append(Fraction(0))
    rows.append([h[a][b] for a in range(r) for b in range(n)])
    rhs.append(Fraction(target))
    m = exact.matrix(rows)
    if exact.rank(m) != exact.rank(exact.matrix([r_ + [b] for r_, b in zip(rows, rhs)])):
        return None
    sol = project_affine(m, exact.matrix([[b] for b in rhs]), exact.zeros(nv, 1))
    if sol is None:
        return None
    flat = [row[0] for row in exact.rows_of(sol)]
    return exact.matrix([flat[a * n:(a + 1) * n] for a in range(r)])


def _rows_y_ct(c: DomainMatrix, r: int, n: int) -> list[list[Fraction]]:
    """The conditions (Y C^T)_ak = sum_b Y_ab C_kb = 0 over vec(Y), Y of shape r x n."""
    cr = exact.rows_of(c)
    out = []
    for a in range(r):
        for k in range(len(cr)):
            row = [Fraction(0)] * (r * n)
            for b in range(n):
                row[a * n + b] = cr[k][b]
            out.append(row)
    return out


def null_projector(c: DomainMatrix) -> DomainMatrix:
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
    n, l_dim = system.n, system.l
    extra = _rows_y_ct(system.C, l_dim, n) if extended else []
    y = exact_alternative(system.G, system.H, extra)
    if y is not None:
        cert = _infeasible_cert(system, design, {"W1": exact.zeros(n, n), "W2": exact.zeros(n, n), "Y": y},
                                "equality G^T P + K C = H has no symmetric solution")
        if cert.verdict.holds:
            return cert
    for i in range(n):                  # a diagonal entry of P forced to be <= 0 (Example 1)
        for target in (-1, 0):
            y = exact_alternative(system.G, system.H, extra, diag=i, target=target)
            if y is None:
                continue
            w1 = exact.matrix([[Fraction(int(a == b == i)) for b in range(n)] for a in range(n)])
            cert = _infeasible_cert(system, design, {"W1": w1, "W2": exact.zeros(n, n), "Y": y},
                                    f"G^T P + K C = H forces P_{i + 1}{i + 1} <= 0")
            if cert.verdict.holds:
                return cert
    d = lmi.solve_observer_dual(system.num("A"), system.num("G"), system.num("H"), system.num("C"),
                                extended=extended, solvers=solvers)
    if d.Y is None or not (d.value <= 1e-6):
        return None
    proj = null_projector(system.C)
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
