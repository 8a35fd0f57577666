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
           "project_affine", "pinv_left", "float_matrix"]


def to_exact(rows) -> DomainMatrix:
    """Exact matrix from rows of Fractions/ints."""
    return exact.matrix([[Fraction(x) for x in r] for r in rows])


def float_matrix(m: DomainMatrix) -> np.ndarray:
    return np.array([[float(x) for x in r] for r in exact.rows_of(m)], dtype=float).reshape(m.shape)


def round_matrix(x: np.ndarray, digits: int) -> DomainMatrix:
    """Round to ``digits`` significant decimal digits of the matrix's largest entry."""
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
    """Nearest rationals with denominators <= max_den (entrywise)."""
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return to_exact([[Fraction(v).limit_denominator(max_den) for v in r] for r in x])


def rational_below(v: float, sig: int = 6) -> Fraction:
    """A short rational <= v (a candidate lower bound; the kernel decides if it is one)."""
    if v == 0:
        return Fraction(0)
    e = math.floor(math.log10(abs(v))) + 1 - sig
    q = Fraction(10) ** e
    return math.floor(Fraction(v) / q) * q


def rational_above(v: float, sig: int = 6) -> Fraction:
    return -rational_below(-v, sig)


def _independent_rows(m: DomainMatrix) -> list[int]:
    _, pivots = m.transpose().rref()
    return list(pivots)


def project_affine(m: DomainMatrix, b: DomainMatrix, x: DomainMatrix) -> DomainMatrix | None:
    """Exact orthogonal projection of column x onto {x : m x = b}; None if that set is empty."""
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
    """(G^T G)^{-1} G^T, exact, for G of full column rank."""
    gt = g.transpose()
    return (gt * g).inv() * gt
