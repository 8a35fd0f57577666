"""Exact rational matrices (sympy ``DomainMatrix`` over QQ, FLINT-backed when python-flint is
installed) and the exact matrix facts the kernel proves.

Positive (semi)definiteness of a symmetric rational X of size n <= SCHUR_MAX is decided by exact symmetric
elimination (:func:`_schur_verdict`, the proof in its docstring).  A larger X is decided in three exact steps,
each of which either settles the question or hands it on (:func:`is_positive_definite`,
:func:`is_positive_semidefinite`):

1. *A proof.*  A fixed-point Cholesky factor L (integers) of a scaled, shifted copy of X, found by any
   means (:func:`rounded_cholesky`: row by row up to 48 rows, by blocks of exact integer products
   beyond), and the exact fact that X - L L^T / 2^e is diagonally dominant with a nonnegative diagonal
   (:func:`residual_dominates` holds the proof) show X > 0.  A power-of-two congruence D X D first
   removes bad scaling (exact: D X D > 0 iff X > 0), and the precision rises (28, 60, 240, ... bits)
   while the work n^3 bits stays within ``limits.MAX_FAST_WORK``.  It settles every positive definite
   X whose condition number is below about 2^bits / (7 n): 0.7 s at n = 200, 2.8 s at n = 400, about
   4 s for each 1024 x 1024 matrix of a loop certificate at n = 512.
2. *A refutation.*  When the rounded factorization breaks down (a pivot <= 0), it offers a direction
   x; the exact value x^T X x < 0 proves X is not positive semidefinite (and <= 0 with x != 0 that it
   is not positive definite).  A breakdown alone proves nothing: the direction is checked exactly.
3. *An exact decision.*  A singular X is settled by its rank (FLINT's multimodular rank): it is not
   positive definite, and it is positive semidefinite iff its principal submatrix on the pivot columns
   of its echelon form is positive definite (proof in :func:`_definite`).  A nonsingular X left open is
   decided by its characteristic polynomial det(lambda I - X) = lambda^n + c_1 lambda^(n-1) + ... + c_n:
   the roots are real (X symmetric), and they are all > 0 iff (-1)^k c_k > 0 for every k, all >= 0 iff
   (-1)^k c_k >= 0 for every k (Descartes' rule of signs for a real-rooted polynomial) - on each
   irreducible block, within ``limits.MAX_EXACT_WORK``; beyond it the test refuses (``LimitError``,
   exit 2) rather than run for minutes.

P-matrices (every principal minor > 0) are decided by :func:`is_p_matrix`: a polynomial path
(strongly connected blocks of the zero pattern, then a positive definite symmetric part per
block) and, for a block the polynomial path cannot decide, the exponential Tsatsomeros-Li
recursion up to ``limits.MAX_P_MATRIX``; beyond it the test refuses (``LimitError``).
"""
from __future__ import annotations

import re
from fractions import Fraction
from math import isqrt
from operator import mul
from typing import Sequence

from sympy import QQ, ZZ
from sympy.polys.matrices import DomainMatrix

from .errors import LimitError, MatrixShapeError, RationalParseError
from .limits import MAX_P_MATRIX
from .rationals import parse_rational_pair

__all__ = [
    "Matrix", "matrix", "rows_of", "text_rows", "identity", "zeros", "blocks", "is_symmetric", "symmetric_part",
    "is_positive_definite", "is_positive_semidefinite", "rank", "inner", "scalar", "MatrixShapeError", "equal",
    "is_zero", "qq", "is_p_matrix", "dominance_proves_positive_definite", "residual_dominates",
    "rounded_cholesky", "principal_minors_positive", "entrywise_nonnegative", "SCHUR_MAX",
]

Matrix = DomainMatrix


def qq(x) -> object:
    """A rational as an element of sympy's QQ.

    Parameters
    ----------
    x : int or fractions.Fraction
        The number.

    Returns
    -------
    sympy.polys.domains.PythonMPQ or flint.fmpq
        The same number in QQ (for scaling matrices).
    """
    x = Fraction(x)
    return QQ(x.numerator, x.denominator)


def matrix(rows: Sequence[Sequence[object]]) -> DomainMatrix:
    """An exact matrix from a non-empty list of rows of exactly parseable entries.

    Parameters
    ----------
    rows : sequence of sequence
        Entries as ints, Fractions, Decimals or strings (:func:`certificates.parse_rational`; never floats).

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
        Over QQ, dense.

    Raises
    ------
    MatrixShapeError
        For an empty matrix, a row that is not a list, an empty row or rows of unequal length.
    RationalParseError
        For an entry that is not an exact number (the message names the entry).
    """
    if not isinstance(rows, (list, tuple)) or not rows:
        raise MatrixShapeError("a matrix must be a non-empty list of rows")
    ncols = None
    out = []
    for i, row in enumerate(rows):
        if not isinstance(row, (list, tuple)):
            raise MatrixShapeError(f"row {i} is not a list")
        if ncols is None:
            ncols = len(row)
            if ncols == 0:
                raise MatrixShapeError("row 0 is empty")
        if len(row) != ncols:
            raise MatrixShapeError(f"row {i} has {len(row)} entries, expected {ncols}")
        new = _plain_row(row)
        if new is None:
            new = []
            for j, v in enumerate(row):
                try:
                    new.append(QQ.dtype(*parse_rational_pair(v)))
                except RationalParseError as exc:
                    raise type(exc)(f"entry ({i}, {j}): {exc}") from None
        out.append(new)
    return DomainMatrix(out, (len(out), ncols), QQ).to_dense()


# a row of "p" and "p/q" texts, as certificates write them; with at most 1233 digits in each integer (10^1233 <
# 2^4096) every number is within MAX_ENTRY_BITS before and after its reduction
_PLAIN_ROW = re.compile(r"[+-]?[0-9]{1,1233}(?:/[0-9]{1,1233})?(?:,[+-]?[0-9]{1,1233}(?:/[0-9]{1,1233})?)*")


def _plain_row(row) -> list | None:
    """The entries of a row whose every entry is such a text with a nonzero denominator, else None (the caller then
    parses entry by entry, with :func:`certificates.rationals.parse_rational_pair`'s answers and messages: the
    same pair for every text this path accepts)."""
    if not all(type(v) is str for v in row) or not _PLAIN_ROW.fullmatch(",".join(row)):
        return None
    out = []
    for v in row:
        num, slash, den = v.partition("/")
        if not slash:
            out.append(QQ.dtype(int(num)))
            continue
        d = int(den)
        if not d:
            return None
        out.append(QQ.dtype(int(num), d))       # reduced by the ground type, as parse_rational_pair reduces it
    return out


def rows_of(m: DomainMatrix) -> list[list[Fraction]]:
    """The entries of ``m`` as rows of Fractions.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        An exact matrix.

    Returns
    -------
    list of list of fractions.Fraction
    """
    return [[Fraction(int(x.numerator), int(x.denominator)) for x in row] for row in m.to_list()]


def text_rows(m: DomainMatrix) -> list[list[str]]:
    """The file form of a matrix: a list of rows of strings ``"p/q"``.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        An exact matrix.

    Returns
    -------
    list of list of str
    """
    # straight from the ground type's numerator and denominator (flint's fmpq or sympy's PythonMPQ), without a
    # Fraction per entry: the text of format_rational(rows_of(m)) for the canonical form both keep (reduced,
    # denominator > 0), a third of its time on a 24 x 24 matrix; were an entry ever not reduced, its text would
    # still be the same number, which every reader reduces (parse_rational_pair)
    out = []
    for row in m.to_list():
        text = []
        for x in row:
            num, den = int(x.numerator), int(x.denominator)
            text.append(str(num) if den == 1 else f"{num}/{den}")
        out.append(text)
    return out


def scalar(m: DomainMatrix) -> Fraction:
    """The one entry of a 1 x 1 matrix.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A 1 x 1 exact matrix.

    Returns
    -------
    fractions.Fraction
    """
    (row,) = rows_of(m)
    (x,) = row
    return x


def identity(n: int) -> DomainMatrix:
    """The exact n x n identity.

    Parameters
    ----------
    n : int
        The size.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    return DomainMatrix.eye(n, QQ).to_dense()


def zeros(r: int, c: int) -> DomainMatrix:
    """The exact r x c zero matrix.

    Parameters
    ----------
    r, c : int
        The shape.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    return DomainMatrix.zeros((r, c), QQ).to_dense()


def blocks(rows_of_blocks) -> DomainMatrix:
    """An exact block matrix.

    Parameters
    ----------
    rows_of_blocks : sequence of sequence of sympy.polys.matrices.DomainMatrix
        Block rows; the blocks of one row have the same number of rows.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    brows = [brow[0].hstack(*brow[1:]) for brow in rows_of_blocks]
    return brows[0].vstack(*brows[1:]).convert_to(QQ).to_dense()


def equal(a: DomainMatrix, b: DomainMatrix) -> bool:
    """Exact equality of values (``DomainMatrix ==`` also compares the internal format).

    Parameters
    ----------
    a, b : sympy.polys.matrices.DomainMatrix
        Exact matrices.

    Returns
    -------
    bool
        Same shape and same entries.
    """
    if a.shape != b.shape:
        return False
    if type(a.rep) is type(b.rep) and a.domain == b.domain:     # the same representation: compare it (FLINT: in C)
        return a.rep == b.rep
    return (a - b).is_zero_matrix


def is_zero(m: DomainMatrix) -> bool:
    """Every entry of ``m`` is 0.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        An exact matrix.

    Returns
    -------
    bool
    """
    return m.is_zero_matrix


def entrywise_nonnegative(m: DomainMatrix) -> bool:
    """Every entry of ``m`` is >= 0 (e.g. F >= 0: the origin of an LCS is admissible).

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        An exact matrix.

    Returns
    -------
    bool
    """
    return all(x >= 0 for row in m.to_list() for x in row)


def is_symmetric(m: DomainMatrix) -> bool:
    """``m`` is square and equal to its transpose.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        An exact matrix.

    Returns
    -------
    bool
    """
    r, c = m.shape
    return r == c and equal(m, m.transpose())


def symmetric_part(m: DomainMatrix) -> DomainMatrix:
    """(M + M^T) / 2.

    x^T M x = x^T sym(M) x, so M is positive definite in the paper's sense (Section 2.1: x^T M x > 0 for
    x != 0, M not necessarily symmetric) iff sym(M) is.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A square exact matrix.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    return (m + m.transpose()) * qq(Fraction(1, 2))


def _alternation(m: DomainMatrix) -> list[int]:
    """Signs of (-1)^k c_k for the characteristic polynomial of square m."""
    coeffs = m.charpoly()
    return [(1 if (-1) ** k * c > 0 else (0 if c == 0 else -1)) for k, c in enumerate(coeffs)]


def _scaled_floor(m_rows, e: int) -> list[list[int]]:
    """F_ij = floor(2^e x_ij) for every entry (e of either sign)."""
    up, down = 1 << max(e, 0), 1 << max(-e, 0)
    return [[(int(x.numerator) * up) // (int(x.denominator) * down) for x in row] for row in m_rows]


def residual_dominates(m: DomainMatrix, e: int, factor: Sequence[Sequence[int]]) -> bool:
    """m - L L^T / 2^e is diagonally dominant with a nonnegative diagonal, for the lower triangular
    integer L given by rows ``factor`` (row i holds L_i0 .. L_ii) with L_ii >= 1: then a symmetric
    ``m`` is positive definite, whoever found L.

    Proof.  Let X = m (symmetric), D = 2^e, F_ij = floor(D X_ij), S = L L^T, E = X - S / D and
    R_ij = F_ij - S_ij.  D E_ij = D X_ij - S_ij lies in [R_ij, R_ij + 1), so D E_ii >= R_ii and
    |D E_ij| <= |R_ij| + 1.  If R_ii >= sum_{j != i} (|R_ij| + 1) for every i, E is diagonally
    dominant with a nonnegative diagonal, hence E >= 0 (Gershgorin: every eigenvalue lies in some
    interval [E_ii - sum_{j != i} |E_ij|, ...], whose left end is >= 0).  L is triangular with a
    positive diagonal, so it is nonsingular and L L^T / D > 0.  So X = L L^T / D + E > 0.  Every
    inequality checked is between integers.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        An exact n x n matrix (False when it is not symmetric: positive definite means symmetric here).
    e : int
        The scale D = 2^e.
    factor : sequence of sequence of int
        n rows, row i of length i + 1.

    Returns
    -------
    bool
    """
    n = m.shape[0]
    if not is_symmetric(m) or len(factor) != n or any(len(row) != i + 1 or row[i] < 1 for i, row in enumerate(factor)):
        return False
    f = _scaled_floor([row[:i + 1] for i, row in enumerate(m.to_list())], e)
    s = _lower_gram(factor)
    slack = [0] * n            # sum over j != i of (|R_ij| + 1); R is symmetric, so its lower triangle tells all
    for i in range(n):
        fi, si = f[i], s[i]
        for j in range(i):
            a = abs(fi[j] - si[j]) + 1
            slack[i] += a
            slack[j] += a
    return all(f[i][i] - s[i][i] >= slack[i] for i in range(n))


def _lower_gram(factor: Sequence[Sequence[int]]) -> list[list[int]]:
    """The lower triangle of S = L L^T (row i holds S_i0 .. S_ii) for the lower triangular integer L given by
    rows, computed exactly by blocks of ``_NB`` (S_ij = sum over k <= j of L_ik L_jk^T, integer products)."""
    n = len(factor)
    if n <= _BASE:
        return [[sum(map(mul, factor[i][:j + 1], factor[j][:j + 1])) for j in range(i + 1)] for i in range(n)]
    cuts = list(range(0, n, 4 * _NB)) + [n]
    nbk = len(cuts) - 1
    zero = ZZ(0)
    lb = {(i, k): _zz([list(row[cuts[k]:cuts[k + 1]]) + [zero] * (cuts[k + 1] - cuts[k] - len(row[cuts[k]:cuts[k + 1]]))
                       for row in factor[cuts[i]:cuts[i + 1]]])
          for i in range(nbk) for k in range(i + 1)}
    out: list[list[int]] = []
    for i in range(nbk):
        parts = []
        for j in range(i + 1):
            acc = lb[i, 0] * lb[j, 0].transpose()
            for k in range(1, j + 1):
                acc = acc + lb[i, k] * lb[j, k].transpose()
            parts.append(acc.to_list())
        for r in range(cuts[i + 1] - cuts[i]):
            row = [int(x) for part in parts for x in part[r]]
            out.append(row[:cuts[i] + r + 1])
    return out


_BASE = 48      # blocks up to this size are factored by the scalar loop (rounding errors compensated row by row)


class _Breakdown(Exception):
    """A pivot <= 0 in a rounded factorization; ``y`` an integer direction (in the block's coordinates) along
    which the factored matrix looks indefinite or singular: a heuristic, checked exactly by the caller."""

    def __init__(self, y: list[int]):
        super().__init__("pivot <= 0")
        self.y = y


def _zz(rows) -> DomainMatrix:
    """Integer rows as a dense DomainMatrix over ZZ (FLINT's fmpz_mat when python-flint is installed)."""
    return DomainMatrix([list(row) for row in rows], (len(rows), len(rows[0])), ZZ).to_dense()


def _round_shift(m: DomainMatrix, s: int) -> list[list[int]]:
    """Every entry x of an integer matrix rounded to the nearest integer of x / 2^s, as rows."""
    half = 1 << (s - 1)
    return [[(x + half) >> s for x in row] for row in m.to_list()]


def _scalar_factor(a: list[list[int]], sigma: int, s: int | None):
    """Rows of the rounded Cholesky factor L of a - sigma I (integers, row by row; ``rounded_cholesky``) and, when
    ``s`` is given, W = round(2^s L^-1) by forward substitution.  A pivot <= 0 raises :class:`_Breakdown` with
    y = 2^64 (-(L_<i)^-T l_i, 1, 0, ...), the direction that exposes it."""
    n = len(a)
    factor: list[list[int]] = []
    for i in range(n):
        li, ai = [0] * (i + 1), a[i]
        for j in range(i):
            lj = factor[j]
            li[j] = (2 * (ai[j] - sum(map(mul, li[:j], lj[:j]))) + lj[j]) // (2 * lj[j])
        pivot = ai[i] - sigma - sum(map(mul, li[:i], li[:i]))
        if pivot <= 0:
            g = 1 << 64
            y = [0] * n
            y[i] = g
            for j in range(i - 1, -1, -1):
                acc = -li[j] * g - sum(factor[q][j] * y[q] for q in range(j + 1, i))
                y[j] = (2 * acc + factor[j][j]) // (2 * factor[j][j])
            raise _Breakdown(y)
        li[i] = isqrt(pivot)
        factor.append(li)
    if s is None:
        return factor, None
    cols = []                 # column c of W, from row c down
    for c in range(n):
        col = [((1 << (s + 1)) + factor[c][c]) // (2 * factor[c][c])]
        for r in range(c + 1, n):
            acc = -sum(map(mul, factor[r][c:r], col))
            col.append((2 * acc + factor[r][r]) // (2 * factor[r][r]))
        cols.append(col)
    return factor, [[cols[c][r - c] if c <= r else 0 for c in range(n)] for r in range(n)]


_NB = 32        # block size of the blocked factorization


def _blocked_factor(f: list[list[int]], sigma: int, s: int) -> list[list[int]]:
    """Rows of an integer lower triangular L with L L^T close to f - sigma I (f symmetric, its lower triangle is
    read), by blocks of ``_NB``: each diagonal block by the scalar loop (with W_kk = round(2^s L_kk^-1)), each block
    below it by L_ik = round(A_ik W_kk^T / 2^s), and the trailing blocks by the exact Schur update
    A_ij -= L_ik L_jk^T (integer products).  Every rounding error stays in the residual that
    :func:`residual_dominates` bounds.  A pivot <= 0 raises :class:`_Breakdown` with the direction lifted to f's
    coordinates (x_prev = -L_prev^-T L_k,prev^T y, by block back substitution with the W_jj)."""
    n = len(f)
    cuts = list(range(0, n, _NB)) + [n]
    nbk = len(cuts) - 1
    blk = {(i, j): _zz([row[cuts[j]:cuts[j + 1]] for row in f[cuts[i]:cuts[i + 1]]])
           for i in range(nbk) for j in range(i + 1)}
    low: dict = {}
    winv: dict = {}
    for k in range(nbk):
        try:
            lkk, wkk = _scalar_factor([[int(x) for x in row] for row in blk[k, k].to_list()], sigma, s)
        except _Breakdown as exc:
            raise _Breakdown(_lift(exc.y, k, low, winv, cuts, s) + [0] * (n - cuts[k + 1])) from None
        size = cuts[k + 1] - cuts[k]
        low[k, k] = _zz([row + [0] * (size - 1 - i) for i, row in enumerate(lkk)])
        winv[k] = _zz(wkk)
        wt = winv[k].transpose()
        for i in range(k + 1, nbk):
            low[i, k] = _zz(_round_shift(blk[i, k] * wt, s))
        for i in range(k + 1, nbk):
            for j in range(k + 1, i + 1):
                blk[i, j] = blk[i, j] - low[i, k] * low[j, k].transpose()
    rows: list[list[int]] = []
    for i in range(nbk):
        parts = [low[i, j].to_list() for j in range(i + 1)]
        for r in range(cuts[i + 1] - cuts[i]):
            row = [x for part in parts for x in part[r]]
            rows.append(row[:cuts[i] + r + 1])
    return rows


def _lift(y: list[int], k: int, low: dict, winv: dict, cuts: list[int], s: int) -> list[int]:
    """(x_0, ..., x_{k-1}, y) with x_prev = -L_prev^-T L_k,prev^T y: the direction y of block k's Schur complement
    in the coordinates of the blocks before it (x^T f x = y^T S y up to rounding)."""
    yv = _zz([[v] for v in y])
    xs: dict = {}
    for j in range(k - 1, -1, -1):
        r = low[k, j].transpose() * yv
        for i in range(j + 1, k):
            r = r + low[i, j].transpose() * xs[i]
        xs[j] = _zz([[-v for v in row] for row in _round_shift(winv[j].transpose() * r, s)])
    return [int(row[0]) for j in range(k) for row in xs[j].to_list()] + list(y)


def _scale_exponent(m_rows, bits: int) -> int | None:
    n = len(m_rows)
    top = max(m_rows[i][i] for i in range(n))
    if top <= 0:
        return None
    return 2 * bits - (int(top.numerator).bit_length() - int(top.denominator).bit_length())


def rounded_cholesky(m: DomainMatrix, bits: int = 64) -> tuple[int, list[list[int]]] | None:
    """A scale e and integer rows L for :func:`residual_dominates`, or None: a heuristic, trusted for
    nothing.

    e makes 2^e max_i m_ii about 2^(2 bits); with F = floor(2^e m) and the shift sigma, L is the
    rounded Cholesky factor of F - sigma I.  Up to ``_BASE`` rows it is computed row by row (L_ij
    rounded to the nearest integer, L_ii the integer square root of the pivot; a pivot <= 0 gives
    None), with sigma = n (isqrt(max_i F_ii) + 2): rounding leaves |R_ij| <= L_jj / 2 <= isqrt(max F_ii) / 2
    off the diagonal and R_ii >= sigma on it, so the residual dominates whenever the factorization
    finishes, which it does when lambda_min(m) / max_i m_ii is above about n 2^(-bits).  Larger
    matrices go by blocks (:func:`_blocked_factor`), the O(n^3) work in exact integer products; a block
    below the diagonal is rounded as a whole, |R_ij| <= (sum over the block's columns k of |L_jk|) / 2 <=
    sqrt(_NB) isqrt(F_jj) / 2, so sigma grows by sqrt(_NB) + 1 and matrices with a condition number up to
    about 2^bits / (7 n) settle.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A symmetric exact matrix (its lower triangle is read).
    bits : int
        Working precision (2^bits is about the largest condition number it settles).

    Returns
    -------
    tuple (int, list of list of int) or None
    """
    found = _rounded_factor(m, bits)
    return found if found is None or isinstance(found[1], list) else None


def _rounded_factor(m: DomainMatrix, bits: int, rows=None):
    """(e, rows) of :func:`rounded_cholesky`, (e, _Breakdown) when a pivot failed, or None (no positive
    diagonal); ``rows`` the entries of m when the caller has them."""
    n = m.shape[0]
    rows = m.to_list() if rows is None else rows
    e = _scale_exponent(rows, bits)
    if e is None:
        return None
    if n <= _BASE:
        f = _scaled_floor([row[:i + 1] for i, row in enumerate(rows)], e)
    else:        # in the ground type's integers (FLINT's fmpz), from which its matrices are built fastest
        up, down = 1 << max(e, 0), 1 << max(-e, 0)
        f = [[(x.numerator * up) // (x.denominator * down) for x in row[:i + 1]] for i, row in enumerate(rows)]
    top = isqrt(int(max(f[i][i] for i in range(n)))) + 2
    sigma = n * top if n <= _BASE else n * (isqrt(_NB) + 1) * top
    try:
        if n <= _BASE:
            low, _ = _scalar_factor(f, sigma, None)
            return e, low
        zero = ZZ(0)
        return e, _blocked_factor([row + [zero] * (n - 1 - i) for i, row in enumerate(f)], sigma, 2 * bits + 16)
    except _Breakdown as exc:
        return e, exc


def dominance_proves_positive_definite(m: DomainMatrix, bits: int = 64) -> bool:
    """True only if the symmetric ``m`` is positive definite: the factor of :func:`rounded_cholesky`
    passes :func:`residual_dominates` (False: not proved this way; the caller decides otherwise).

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A symmetric exact matrix.
    bits : int
        Working precision of the factor.

    Returns
    -------
    bool
    """
    found = rounded_cholesky(m, bits)
    return found is not None and residual_dominates(m, *found)


def quadratic_form(m: DomainMatrix, x: Sequence[int]) -> Fraction:
    """x^T m x, exactly.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A square exact matrix.
    x : sequence of int
        The vector.

    Returns
    -------
    fractions.Fraction
    """
    v = DomainMatrix([[QQ(int(t))] for t in x], (len(x), 1), QQ).to_dense()
    return scalar(v.transpose() * m * v)


def _fast_verdict(m: DomainMatrix, strict: bool, max_work: int) -> bool | None:
    """True when m (symmetric) is proved positive definite; False when a direction x with x^T m x < 0 (or <= 0,
    ``strict``: the question is definiteness) is found and checked exactly; None when neither happens within
    the precisions whose work n^3 bits stays below ``max_work``.

    Before factoring, a power-of-two congruence D m D (D = diag(2^k_i), k_i making every diagonal entry about
    1) removes bad scaling exactly: m is positive (semi)definite iff D m D is, and a direction x for D m D is
    D x for m."""
    n = m.shape[0]
    rows = m.to_list()
    diag = [rows[i][i] for i in range(n)]
    for i, d in enumerate(diag):
        if d < 0 or (d == 0 and strict):
            return False
    keep = [i for i in range(n) if diag[i] != 0]
    if len(keep) < n:                 # a zero diagonal entry: its row must vanish for m >= 0, and then drops out
        if any(rows[i][j] != 0 for i in range(n) if diag[i] == 0 for j in range(n)):
            return False
        if not keep:
            return True
        return _fast_verdict(m.extract(keep, keep), strict, max_work)
    shift = [(int(d.denominator).bit_length() - int(d.numerator).bit_length()) // 2 for d in diag]
    base = min(shift)
    shift = [k - base for k in shift]          # a common factor changes nothing: the factorization scales itself
    if any(shift):
        pw = [QQ(1 << k) for k in shift]
        drows = [[x * pw[i] * pw[j] for j, x in enumerate(row)] for i, row in enumerate(rows)]
        dm = DomainMatrix(drows, (n, n), QQ).to_dense()
    else:
        drows, dm = rows, m
    # precisions: 28 bits keeps every integer of the factor in one machine word (FLINT's fastest products) and
    # settles condition numbers up to about 2^28 / (7 n); then 60 bits (factor entries below 2^62), then 4x
    for step, bits in enumerate((28, 60, 240, 960, 3840, 15360)):
        if step > 1 and n ** 3 * bits > max_work:
            break
        found = _rounded_factor(dm, bits, drows)
        if found is not None and isinstance(found[1], list):
            if residual_dominates(dm, *found):
                return True
        elif found is not None:
            y = found[1].y
            x = [t << shift[i] for i, t in enumerate(y)]      # D y, up to the common positive factor
            q = quadratic_form(m, x)
            if q < 0 or (q == 0 and strict and any(x)):
                return False
            if step >= 1 and rank(m) < n:   # singular: no precision proves it definite; its rank decides (_definite)
                return None
    return None


def _exact_verdict(m: DomainMatrix, strict: bool) -> bool:
    """The characteristic polynomial's sign alternation (module docstring) on each irreducible block of m (a
    symmetric matrix is the direct sum of the blocks of its connected components), when its estimated work is
    within ``limits.MAX_EXACT_WORK``."""
    from .limits import MAX_EXACT_WORK
    rows = rows_of(m)
    n = len(rows)
    for comp in _strong_components([[x != 0 for x in row] for row in rows]):
        if len(comp) == 1:
            d = rows[comp[0]][comp[0]]
            if d < 0 or (strict and d == 0):
                return False
            continue
        block = _principal(rows, comp)
        dens = {x.denominator for row in block for x in row}
        bits = sum(d.bit_length() for d in dens) + max(abs(x.numerator).bit_length() for row in block for x in row)
        k = len(comp)
        # FLINT's multimodular charpoly: about k bits / 60 primes, each O(k^3) and a reduction of k^2 entries
        if k ** 4 * bits + k ** 3 * bits * bits // 64 > MAX_EXACT_WORK:
            raise LimitError(f"the definiteness of a {n} x {n} matrix: neither the fast proof nor a refuting direction "
                             f"settles it, and the exact test of its {k} x {k} block (entries of about {bits} bits "
                             f"over a common denominator) exceeds the limit MAX_EXACT_WORK = {MAX_EXACT_WORK}")
        bm = DomainMatrix([[qq(x) for x in row] for row in block], (k, k), QQ).to_dense()
        signs = _alternation(bm)
        if not all(sg > 0 if strict else sg >= 0 for sg in signs):
            return False
    return True


def _pivot_columns(m: DomainMatrix) -> list[int]:
    """The pivot columns of m's reduced row echelon form (exact; FLINT's multimodular rref when available)."""
    rep = getattr(m.rep, "rep", None)
    if rep is not None and hasattr(rep, "rref"):
        red, r = rep.rref()
        rows = red.tolist()
        return [next(j for j, x in enumerate(rows[i]) if x != 0) for i in range(int(r))]
    return list(m.rref()[1])


# up to this size definiteness is decided by exact elimination: over FLINT's rationals 10 us (n = 1) to 272 us
# (n = 6) against 90 us to 703 us for the proof by a rounded factor; at n = 12 the elimination is the slower
SCHUR_MAX = 6


def _schur_verdict(rows: list, strict: bool) -> bool:
    """Definiteness (``strict``) or semidefiniteness of a symmetric matrix given by its rows, by exact symmetric
    elimination.  Write S = [[a, b^T], [b, C]] (a its first diagonal entry):

    * a < 0: S is not positive semidefinite (e_1^T S e_1 = a).
    * a = 0: S is not positive definite (e_1^T S e_1 = 0 with e_1 != 0).  If some b_j != 0, S is not positive
      semidefinite either: x = t e_1 + e_(j+1) with t = -(C_jj + 1) / (2 b_j) gives x^T S x = 2 t b_j + C_jj
      = -1.  If b = 0, S = diag(0, C), and S is positive semidefinite iff C is.
    * a > 0: S = L diag(a, T) L^T with T = C - b b^T / a and L = [[1, 0], [b / a, I]] (multiply out), and L is
      invertible, so x^T S x = y^T diag(a, T) y with y = L^T x taking every value as x does: S is positive
      (semi)definite iff T is (a > 0).

    Each case leaves a smaller symmetric matrix with the same answer, or the answer; the empty matrix is
    positive definite (vacuously).  Every entry is an exact rational."""
    s = [list(row) for row in rows]
    while s:
        a, b = s[0][0], s[0][1:]
        rest = [row[1:] for row in s[1:]]
        if a < 0 or (a == 0 and (strict or any(x != 0 for x in b))):
            return False
        s = rest if a == 0 else [[x - bi * bj / a for x, bj in zip(row, b)] for row, bi in zip(rest, b)]
    return True


def _definite(m: DomainMatrix, strict: bool) -> bool:
    """Exact definiteness of a square m (``strict``: positive definite; else semidefinite).

    After the fast tests (:func:`_fast_verdict`), a singular m is settled by its rank: it is not positive
    definite, and it is positive semidefinite iff m_JJ is positive definite for the set J of pivot columns of
    its row echelon form (|J| = rank m).  Proof: the columns J span the column space, so m = m_:J C for an
    r x n matrix C; the rows J give m_J: = m_JJ C, and m_J: = (m_:J)^T has rank r, so m_JJ (r x r) is
    nonsingular.  Then C = m_JJ^-1 m_J: and m = m_:J m_JJ^-1 m_J: = C^T m_JJ C (m_:J = C^T m_JJ by symmetry),
    so x^T m x = (Cx)^T m_JJ (Cx) >= 0 when m_JJ > 0; conversely m >= 0 makes its principal submatrix m_JJ
    >= 0, and a nonsingular one > 0.  A nonsingular m the fast tests leave open goes to the characteristic
    polynomial within its work limit (:func:`_exact_verdict`).  A matrix of size n <= SCHUR_MAX is decided by
    exact elimination (:func:`_schur_verdict`) instead."""
    from .limits import MAX_FAST_WORK
    if not is_symmetric(m):
        return False
    n = m.shape[0]
    if n == 0:                   # the empty form: x^T m x > 0 for every x != 0 holds vacuously
        return True
    if n <= SCHUR_MAX:
        return _schur_verdict(m.to_list(), strict)
    fast = _fast_verdict(m, strict, MAX_FAST_WORK)
    if fast is not None:
        return fast
    piv = _pivot_columns(m)
    if len(piv) < n:
        return False if strict else (not piv or _definite(m.extract(piv, piv), True))
    return _exact_verdict(m, strict)


def is_positive_definite(m: DomainMatrix) -> bool:
    """``m`` is symmetric and x^T m x > 0 for every x != 0 (exact).

    Proved by the fast test (a rounded factor and :func:`residual_dominates`) when it can, refuted by an exact
    direction x with x^T m x <= 0 when one is found, else decided by the sign alternation of the characteristic
    polynomial within its work limit (module docstring).

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A square exact matrix.

    Returns
    -------
    bool

    Raises
    ------
    LimitError
        When only the exact test could decide and it is beyond ``limits.MAX_EXACT_WORK``.
    """
    return _definite(m, strict=True)


def is_positive_semidefinite(m: DomainMatrix) -> bool:
    """``m`` is symmetric and x^T m x >= 0 for every x (exact).

    As :func:`is_positive_definite`: a proof of positive definiteness, an exact direction with x^T m x < 0, or
    the characteristic polynomial within its work limit (module docstring).

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A square exact matrix.

    Returns
    -------
    bool

    Raises
    ------
    LimitError
        When only the exact test could decide and it is beyond ``limits.MAX_EXACT_WORK``.
    """
    return _definite(m, strict=False)


def rank(m: DomainMatrix) -> int:
    """The exact rank of ``m``.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        An exact matrix.

    Returns
    -------
    int
    """
    rep = getattr(m.rep, "rep", None)         # FLINT's fmpq_mat under sympy's DFM: a multimodular rank
    if rep is not None and hasattr(rep, "rank"):
        return int(rep.rank())
    return m.rank()


def inner(a: DomainMatrix, b: DomainMatrix) -> Fraction:
    """The Frobenius inner product <a, b> = trace(a^T b).

    Parameters
    ----------
    a, b : sympy.polys.matrices.DomainMatrix
        Exact matrices of the same shape.

    Returns
    -------
    fractions.Fraction

    Raises
    ------
    MatrixShapeError
        For different shapes.
    """
    if a.shape != b.shape:
        raise MatrixShapeError(f"inner product of {a.shape} and {b.shape} matrices")
    total = Fraction(0)
    for ra, rb in zip(rows_of(a), rows_of(b)):
        total += sum((x * y for x, y in zip(ra, rb)), Fraction(0))
    return total


# --- P-matrices ------------------------------------------------------------------------------

def _strong_components(nonzero: list[list[bool]]) -> list[list[int]]:
    """Strongly connected components of the digraph i -> j (i != j, entry (i, j) nonzero),
    in an order that makes the matrix block triangular (Tarjan, iterative)."""
    n = len(nonzero)
    index, low, on, stack, comps, counter = [None] * n, [0] * n, [False] * n, [], [], [0]
    for root in range(n):
        if index[root] is not None:
            continue
        work = [(root, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = counter[0]
                counter[0] += 1
                stack.append(v)
                on[v] = True
            recurse = False
            for j in range(i, n):
                if j == v or not nonzero[v][j]:
                    continue
                if index[j] is None:
                    work.append((v, j + 1))
                    work.append((j, 0))
                    recurse = True
                    break
                if on[j]:
                    low[v] = min(low[v], index[j])
            if recurse:
                continue
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on[w] = False
                    comp.append(w)
                    if w == v:
                        break
                comps.append(sorted(comp))
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[v])
    return comps


def _principal(rows: list[list[Fraction]], idx: list[int]) -> list[list[Fraction]]:
    return [[rows[i][j] for j in idx] for i in idx]


def _tsatsomeros_li(a: list[list[Fraction]]) -> bool:
    """A is a P-matrix iff a_11 > 0, A(1) (first row and column deleted) is one, and the Schur
    complement A / a_11 = A(1) - A[2:, 1] A[1, 2:] / a_11 is one (2^n leaves)."""
    n = len(a)
    if n == 0:
        return True
    if a[0][0] <= 0:
        return False
    sub = [row[1:] for row in a[1:]]
    schur = [[sub[i][j] - a[i + 1][0] * a[0][j + 1] / a[0][0] for j in range(n - 1)] for i in range(n - 1)]
    return _tsatsomeros_li(sub) and _tsatsomeros_li(schur)


def is_p_matrix(m: DomainMatrix, *, max_general: int = MAX_P_MATRIX) -> bool:
    """Exact P-matrix test: every principal minor > 0 (Theorem 9's well-posedness hypothesis).

    A principal submatrix of a block triangular matrix is block triangular with principal submatrices of
    the diagonal blocks on its diagonal, so M is a P-matrix iff every diagonal block of its
    strongly-connected-component form is.  A block whose symmetric part is positive definite is a
    P-matrix (its principal submatrices have positive definite symmetric parts, hence eigenvalues with
    positive real parts, hence positive determinants).  The other blocks go through the Tsatsomeros-Li
    recursion, which needs 2^k leaves for a k x k block.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A square exact matrix.
    max_general : int
        The largest block the exponential recursion may decide (``limits.MAX_P_MATRIX``).

    Returns
    -------
    bool

    Raises
    ------
    LimitError
        When a block above ``max_general`` is left to the recursion.

    References
    ----------
    Cottle, Pang, Stone, The Linear Complementarity Problem, Def. 3.3.1; Tsatsomeros and Li, A recursive
    test for P-matrices, BIT 40 (2000).
    """
    r, c = m.shape
    if r != c:
        return False
    rows = rows_of(m)
    if any(rows[i][i] <= 0 for i in range(r)):
        return False
    nonzero = [[x != 0 for x in row] for row in rows]
    for comp in _strong_components(nonzero):
        block = _principal(rows, comp)
        bm = DomainMatrix([[qq(x) for x in row] for row in block], (len(comp), len(comp)), QQ).to_dense()
        if is_positive_definite(symmetric_part(bm)):
            continue
        if bm.det() <= 0:
            return False
        if len(comp) > max_general:
            raise LimitError(f"a {len(comp)} x {len(comp)} block of the P-matrix test is neither positive "
                             f"definite in its symmetric part nor within the exponential test's limit "
                             f"MAX_P_MATRIX = {max_general}")
        if not _tsatsomeros_li(block):
            return False
    return True


def principal_minors_positive(m: DomainMatrix) -> bool:
    """Every principal minor > 0, by brute force (2^n determinants): the reference for
    :func:`is_p_matrix` in the tests.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A square exact matrix.

    Returns
    -------
    bool
    """
    from itertools import combinations

    n = m.shape[0]
    rows = m.to_list()
    for k in range(1, n + 1):
        for idx in combinations(range(n), k):
            sub = DomainMatrix([[rows[i][j] for j in idx] for i in idx], (k, k), m.domain)
            if not sub.det() > 0:
                return False
    return True
