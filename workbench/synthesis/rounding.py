"""Floats become rationals here, and only here (denominator policy below).

Policy: an n x m float matrix is rounded entrywise to the decimal grid
``10^(e - digits)`` where ``10^e`` bounds its largest entry: ``digits`` significant
decimal digits relative to the matrix's scale.  :mod:`workbench.certify` tries
``digits`` = 4, 6, ..., 16 (the smallest denominators first) and keeps the first
rounding the kernel accepts.  Dual multipliers are also tried with small denominators
(``Fraction.limit_denominator``), which recovers the exact certificates of simple
instances such as Example 1.

Also here: exact affine projections used after rounding (Peyrl-Parrilo rounding-projection).
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from certificates import exact

__all__ = ["round_matrix", "snap_matrix", "rational_below", "rational_above", "to_exact",
           "project_affine", "pinv_left", "project_symmetric_product", "projected_storage"]


def to_exact(rows) -> DomainMatrix:
    """An exact matrix from rows of Fractions or ints.

    Parameters
    ----------
    rows : sequence of sequence
        The entries.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    return exact.matrix([[Fraction(x) for x in r] for r in rows])


def round_matrix(x: np.ndarray, digits: int) -> DomainMatrix:
    """Round to ``digits`` significant decimal digits of the matrix's largest entry (module docstring).

    Parameters
    ----------
    x : array_like
        A float matrix.
    digits : int
        Significant digits.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix

    Raises
    ------
    ValueError
        For a non-finite entry.
    """
    x = np.atleast_2d(np.asarray(x, dtype=float))
    if not np.all(np.isfinite(x)):
        raise ValueError("cannot round a non-finite matrix")
    big = float(np.max(np.abs(x))) if x.size else 0.0
    if big == 0.0:
        return exact.zeros(*x.shape)
    e = math.floor(math.log10(big)) + 1 - digits
    if e >= 0:
        step = 10 ** e
        rows = [[Fraction(round(v / step) * step) for v in r] for r in x]
    else:
        den = 10 ** (-e)
        rows = [[Fraction(round(v * den), den) for v in r] for r in x]
    return to_exact(rows)


def snap_matrix(x: np.ndarray, max_den: int) -> DomainMatrix:
    """Nearest rationals with denominators <= ``max_den``, entrywise.

    Parameters
    ----------
    x : array_like
        A float matrix.
    max_den : int
        The largest denominator.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return to_exact([[Fraction(v).limit_denominator(max_den) for v in r] for r in x])


def rational_below(v: float, sig: int = 6) -> Fraction:
    """A short rational <= v (a candidate lower bound; the kernel decides if it is one).

    Parameters
    ----------
    v : float
        The value.
    sig : int
        Significant digits.

    Returns
    -------
    fractions.Fraction
    """
    if v == 0:
        return Fraction(0)
    e = math.floor(math.log10(abs(v))) + 1 - sig
    q = Fraction(10) ** e
    return math.floor(Fraction(v) / q) * q


def rational_above(v: float, sig: int = 6) -> Fraction:
    """A short rational >= v.

    Parameters
    ----------
    v : float
        The value.
    sig : int
        Significant digits.

    Returns
    -------
    fractions.Fraction
    """
    return -rational_below(-v, sig)


def _independent_rows(m: DomainMatrix) -> list[int]:
    _, pivots = m.transpose().rref()
    return list(pivots)


def project_affine(m: DomainMatrix, b: DomainMatrix, x: DomainMatrix) -> DomainMatrix | None:
    """The exact orthogonal projection of a column x onto {x : m x = b}.

    Parameters
    ----------
    m, b, x : sympy.polys.matrices.DomainMatrix
        The constraints and the point.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix or None
        None when the set is empty.
    """
    if m.shape[0] == 0:
        return x
    rows = _independent_rows(m)
    if not rows:
        return x if exact.is_zero(b) else None
    mr = DomainMatrix([m.to_list()[i] for i in rows], (len(rows), m.shape[1]), QQ).to_dense()
    br = DomainMatrix([b.to_list()[i] for i in rows], (len(rows), 1), QQ).to_dense()
    y = (mr * mr.transpose()).lu_solve(br - mr * x)
    out = x + mr.transpose() * y
    return out if exact.equal(m * out, b) else None


def pinv_left(g: DomainMatrix) -> DomainMatrix:
    """(G^T G)^{-1} G^T, exact.

    Parameters
    ----------
    g : sympy.polys.matrices.DomainMatrix
        Of full column rank.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    gt = g.transpose()
    return (gt * g).inv() * gt


def project_symmetric_product(hg: DomainMatrix, u: DomainMatrix, v: DomainMatrix, x0: DomainMatrix) -> DomainMatrix | None:
    """The exact point nearest to x0 (Frobenius) with hg + u X v symmetric, or None.

    This is the solvability condition of G^T P = T for a symmetric P when G has full column rank
    (T G = G^T P G must be symmetric): T = H - K C gives hg = H G, u = -I, v = C G (the gain K);
    T = H + E M gives hg = H G, u = E, v = G (the feedback M).

    Parameters
    ----------
    hg, u, v, x0 : sympy.polys.matrices.DomainMatrix
        As above.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix or None
    """
    r = hg.shape[0]
    rows_u, rows_v = exact.rows_of(u), exact.rows_of(v)
    a_dim, b_dim = x0.shape
    asym = hg - hg.transpose()
    if r == 1:
        return x0
    eqs, rhs = [], []
    s0 = exact.rows_of(asym)
    for i in range(r):
        for j in range(i + 1, r):
            row = [QQ(0)] * (a_dim * b_dim)
            for a in range(a_dim):              # (u X v)_ij - (u X v)_ji = sum_ab (u_ia v_bj - u_ja v_bi) X_ab
                for b in range(b_dim):
                    c = rows_u[i][a] * rows_v[b][j] - rows_u[j][a] * rows_v[b][i]
                    if c:
                        row[a * b_dim + b] += QQ(c.numerator, c.denominator)
            eqs.append(row)
            rhs.append([exact.qq(-s0[i][j])])
    m = DomainMatrix(eqs, (len(eqs), a_dim * b_dim), QQ).to_dense()
    b_vec = DomainMatrix(rhs, (len(rhs), 1), QQ).to_dense()
    xv = DomainMatrix([[e] for row in x0.to_list() for e in row], (a_dim * b_dim, 1), QQ).to_dense()
    out = project_affine(m, b_vec, xv)
    if out is None:
        return None
    flat = [row[0] for row in out.to_list()]
    return DomainMatrix([flat[i * b_dim:(i + 1) * b_dim] for i in range(a_dim)], (a_dim, b_dim), QQ).to_dense()


def projected_storage(g: DomainMatrix, target: DomainMatrix, p_tilde: DomainMatrix) -> DomainMatrix:
    """The exact projection of symmetric P~ onto {P = P^T : G^T P = T} (T G symmetric, G full column rank).

    P = P~ + G+^T R + R^T G+ - G+^T (R G) G+ with R = T - G^T P~, G+ = (G^T G)^{-1} G^T, exact because R G is
    symmetric: G^T P = G^T P~ + R + G^T R^T G+ - R G G+ = T.

    Parameters
    ----------
    g, target, p_tilde : sympy.polys.matrices.DomainMatrix
        G, T and the rounded P~.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    gp = pinv_left(g)
    pt = (p_tilde + p_tilde.transpose()) * exact.qq(Fraction(1, 2))
    r = target - g.transpose() * pt
    return pt + gp.transpose() * r + r.transpose() * gp - gp.transpose() * (r * g) * gp
