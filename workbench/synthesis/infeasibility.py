"""Exact infeasibility certificates: the Farkas alternatives of LMI (30) (observers) and of Theorem 6's
LMI (state feedback), found exactly where the structure allows and by rounding dual SDP multipliers
otherwise.  The kernel's checks are in :mod:`certificates.checks` and :mod:`certificates.control`.

(a) an exact Y with W1 = W2 = 0 when the equality alone (G^T P + K C = H, resp. H X + E Y = G^T) has no
    symmetric solution; (a') W1 = e_i e_i^T, W2 = 0 when the equality forces a diagonal entry <= 0
    (Example 1 and its dual); (b) rounded multipliers of the dual SDP, projected exactly onto the linear
    conditions of the alternative.
"""
from __future__ import annotations

from fractions import Fraction

from sympy.polys.matrices import DomainMatrix

from certificates import exact

from ..model.systems import System
from . import lmi
from .certificate import Certificate, verify
from .rounding import project_affine, round_matrix, snap_matrix

__all__ = ["exact_alternative", "null_projector", "observer_infeasibility", "state_feedback_infeasibility"]


def exact_alternative(gm: DomainMatrix, hm: DomainMatrix, extra: list[list[Fraction]], *, diag: int | None = None,
                      target: int = -1) -> DomainMatrix | None:
    """An exact Y (r x n) with (gm Y + Y^T gm^T)/2 = W1, the linear conditions ``extra`` and <Y, hm> = target.

    Observers (:mod:`certificates.checks`): gm = G, hm = H, extra = {Y C^T = 0} for the extended design.
    State feedback (:mod:`certificates.control`): gm = H^T, hm = G^T, extra = {E^T Y = 0}.  W1 = 0: the
    equality alone has no symmetric solution; W1 = e_i e_i^T: it forces P_ii <= 0.

    Parameters
    ----------
    gm, hm : sympy.polys.matrices.DomainMatrix
        As above.
    extra : list of list of fractions.Fraction
        Rows over vec(Y), each with right side 0.
    diag : int, optional
        i for W1 = e_i e_i^T (None: W1 = 0).
    target : int
        <Y, hm>.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix or None
    """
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
    """The exact orthogonal projector onto null(C).

    Parameters
    ----------
    c : sympy.polys.matrices.DomainMatrix
        Any matrix (its rows are made independent first).

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    n = c.shape[1]
    _, pivots = c.transpose().rref()
    if not pivots:
        return exact.identity(n)
    cr = exact.matrix([exact.rows_of(c)[i] for i in pivots])
    return exact.identity(n) - cr.transpose() * (cr * cr.transpose()).inv() * cr


def observer_infeasibility(system: System, design: str, *, solvers=("CLARABEL", "SCS")) -> Certificate | None:
    """An exactly verified proof that LMI (30) has no solution, or None (module docstring).

    Parameters
    ----------
    system : System
        The plant (D = 0).
    design : {"observer-basic", "observer-extended"}
        K = 0 or K free.
    solvers : sequence of str
        cvxpy solver names.

    Returns
    -------
    workbench.synthesis.Certificate or None
        Status ``infeasible`` with a ``lmi30-farkas`` dual the kernel verifies.
    """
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


def state_feedback_infeasibility(system: System, solvers=("CLARABEL", "SCS")) -> Certificate | None:
    """An exactly verified proof that no M makes (A + BM, G, H + EM) strictly passive, or None.

    Parameters
    ----------
    system : System
        The plant.
    solvers : sequence of str
        cvxpy solver names.

    Returns
    -------
    workbench.synthesis.Certificate or None
        Status ``infeasible`` with a ``state-feedback-farkas`` dual the kernel verifies.
    """
    n = system.n
    a, b, g, h, e = system.A, system.B, system.G, system.H, system.effective_E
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
                                      system.num("effective_E"), solvers=solvers)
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
