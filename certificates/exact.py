"""Exact rational matrices (sympy ``DomainMatrix`` over QQ, FLINT-backed when
python-flint is installed) and the exact matrix facts the kernel proves.

Positive (semi)definiteness of a symmetric rational X is decided from its
characteristic polynomial det(lambda I - X) = lambda^n + c_1 lambda^(n-1) + ... + c_n:
the roots are real (X symmetric), and they are all > 0 iff (-1)^k c_k > 0 for every k,
all >= 0 iff (-1)^k c_k >= 0 for every k (Descartes' rule of signs for a real-rooted
polynomial).  This is exact and, on FLINT, fast: about 0.1 s at n = 100.
"""
from __future__ import annotations

from fractions import Fraction
from typing import Iterable, Sequence

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from .rationals import RationalParseError, format_rational, parse_rational

__all__ = [
    "Matrix", "matrix", "rows_of", "text_rows", "identity", "zeros", "is_symmetric",
    "is_positive_definite", "is_positive_semidefinite", "rank", "inner", "scalar",
    "MatrixShapeError", "equal", "is_zero", "qq",
]

Matrix = DomainMatrix


class MatrixShapeError(ValueError):
    """Rows of unequal length, an empty matrix where one is needed, mismatched shapes."""


def _qq(q: Fraction):
    return QQ(q.numerator, q.denominator)


def matrix(rows: Sequence[Sequence[object]], shape: tuple[int, int] | None = None) -> DomainMatrix:
    """An exact matrix from a list of rows of exactly parseable entries (see ``parse_rational``)."""
    if not isinstance(rows, (list, tuple)):
        raise MatrixShapeError("a matrix must be a list of rows")
    rows = list(rows)
    if shape is None:
        if not rows:
            raise MatrixShapeError("a matrix must have at least one row (give its shape for empty ones)")
    ncols = shape[1] if shape is not None else None
    out = []
    for i, row in enumerate(rows):
        if not isinstance(row, (list, tuple)):
            raise MatrixShapeError(f"row {i} is not a list")
        if ncols is None:
            ncols = len(row)
        if len(row) != ncols:
            raise MatrixShapeError(f"row {i} has {len(row)} entries, expected {ncols}")
        new = []
        for j, v in enumerate(row):
            try:
                new.append(_qq(parse_rational(v)))
            except RationalParseError as exc:
                raise RationalParseError(f"entry ({i}, {j}): {exc}") from None
        out.append(new)
    if shape is not None and len(out) != shape[0]:
        raise MatrixShapeError(f"{len(out)} rows, expected {shape[0]}")
    return DomainMatrix(out, (len(out), ncols or 0), QQ).to_dense()


def rows_of(m: DomainMatrix) -> list[list[Fraction]]:
    return [[Fraction(int(x.numerator), int(x.denominator)) for x in row] for row in m.to_list()]


def text_rows(m: DomainMatrix) -> list[list[str]]:
    """The contract's form of a matrix: a list of rows of strings ``"p/q"``."""
    return [[format_rational(x) for x in row] for row in rows_of(m)]


def scalar(m: DomainMatrix) -> Fraction:
    (row,) = rows_of(m)
    (x,) = row
    return x


def identity(n: int) -> DomainMatrix:
    return DomainMatrix.eye(n, QQ).to_dense()


def zeros(r: int, c: int) -> DomainMatrix:
    return DomainMatrix.zeros((r, c), QQ).to_dense()


def equal(a: DomainMatrix, b: DomainMatrix) -> bool:
    """Exact equality of values (DomainMatrix ``==`` also compares the internal format)."""
    return a.shape == b.shape and (a.shape[0] == 0 or a.shape[1] == 0 or (a - b).is_zero_matrix)


def is_zero(m: DomainMatrix) -> bool:
    return 0 in m.shape or m.is_zero_matrix


def qq(x: Fraction):
    """A rational as an element of sympy's QQ (for scaling matrices)."""
    x = Fraction(x)
    return QQ(x.numerator, x.denominator)


def is_symmetric(m: DomainMatrix) -> bool:
    r, c = m.shape
    return r == c and equal(m, m.transpose())


def _alternation(m: DomainMatrix) -> list[int]:
    """Signs of (-1)^k c_k for the characteristic polynomial of square m."""
    coeffs = m.charpoly()
    return [(1 if (-1) ** k * c > 0 else (0 if c == 0 else -1)) for k, c in enumerate(coeffs)]


def is_positive_definite(m: DomainMatrix) -> bool:
    """True iff m is symmetric and x^T m x > 0 for all x != 0 (exact)."""
    if not is_symmetric(m) or m.shape[0] == 0:
        return False
    return all(s > 0 for s in _alternation(m))


def is_positive_semidefinite(m: DomainMatrix) -> bool:
    """True iff m is symmetric and x^T m x >= 0 for all x (exact)."""
    if not is_symmetric(m):
        return False
    if m.shape[0] == 0:
        return True
    return all(s >= 0 for s in _alternation(m))


def rank(m: DomainMatrix) -> int:
    if 0 in m.shape:
        return 0
    return m.rank()


def inner(a: DomainMatrix, b: DomainMatrix) -> Fraction:
    """The Frobenius inner product <a, b> = trace(a^T b)."""
    if a.shape != b.shape:
        raise MatrixShapeError(f"inner product of {a.shape} and {b.shape} matrices")
    total = Fraction(0)
    for ra, rb in zip(rows_of(a), rows_of(b)):
        total += sum((x * y for x, y in zip(ra, rb)), Fraction(0))
    return total


def from_fractions(rows: Iterable[Iterable[Fraction]]) -> DomainMatrix:
    return matrix([list(r) for r in rows])


def is_p_matrix(m: DomainMatrix) -> bool:
    """Exact P-matrix test (every principal minor > 0), by the Tsatsomeros-Li recursion:
    A is a P-matrix iff a_11 > 0, A(1) (first row and column deleted) is one, and the Schur
    complement A / a_11 = A(1) - A[2:, 1] A[1, 2:] / a_11 is one.  Exact over QQ."""
    r, c = m.shape
    if r != c:
        return False
    rows = rows_of(m)

    def rec(a: list[list[Fraction]]) -> bool:
        n = len(a)
        if n == 0:
            return True
        if a[0][0] <= 0:
            return False
        if n == 1:
            return True
        sub = [row[1:] for row in a[1:]]
        schur = [[sub[i][j] - a[i + 1][0] * a[0][j + 1] / a[0][0] for j in range(n - 1)] for i in range(n - 1)]
        return rec(sub) and rec(schur)

    return rec(rows)


def principal_minors_positive(m: DomainMatrix) -> bool:
    """Brute force: every principal minor > 0 (2^n determinants; the reference for is_p_matrix)."""
    from itertools import combinations

    n = m.shape[0]
    rows = m.to_list()
    for k in range(1, n + 1):
        for idx in combinations(range(n), k):
            sub = DomainMatrix([[rows[i][j] for j in idx] for i in idx], (k, k), m.domain)
            if not sub.det() > 0:
                return False
    return True
