"""Exact rational matrices (sympy ``DomainMatrix`` over QQ, FLINT-backed when python-flint is
installed) and the exact matrix facts the kernel proves.

Positive (semi)definiteness of a symmetric rational X is decided from its characteristic
polynomial det(lambda I - X) = lambda^n + c_1 lambda^(n-1) + ... + c_n: the roots are real
(X symmetric), and they are all > 0 iff (-1)^k c_k > 0 for every k, all >= 0 iff
(-1)^k c_k >= 0 for every k (Descartes' rule of signs for a real-rooted polynomial).  This is
exact and, on FLINT, fast at moderate size: about 0.1 s at n = 100, but 2.4 s at n = 200 and 40 s at
n = 400.  Before it, :func:`dominance_proves_positive_definite` tries a cheaper sufficient test, also
exact: a fixed-point Cholesky factor L (integers) of a scaled, shifted copy of X, found by any
means, and the exact fact that X - L L^T / D is diagonally dominant (:func:`residual_dominates`
holds the proof).  It settles every
positive definite X whose condition number is below about 2^bits / n (0.2 s at n = 200, 1.4 s at
n = 400) and says nothing otherwise; the characteristic polynomial then decides.

P-matrices (every principal minor > 0) are decided by :func:`is_p_matrix`: a polynomial path
(strongly connected blocks of the zero pattern, then a positive definite symmetric part per
block) and, for a block the polynomial path cannot decide, the exponential Tsatsomeros-Li
recursion up to ``limits.MAX_P_MATRIX``; beyond it the test refuses (``LimitError``).
"""
from __future__ import annotations

from fractions import Fraction
from math import isqrt
from operator import mul
from typing import Sequence

from sympy import QQ, ZZ
from sympy.polys.matrices import DomainMatrix

from .errors import LimitError, MatrixShapeError, RationalParseError
from .limits import MAX_P_MATRIX
from .rationals import format_rational, parse_rational_pair

__all__ = [
    "Matrix", "matrix", "rows_of", "text_rows", "identity", "zeros", "blocks", "is_symmetric", "symmetric_part",
    "is_positive_definite", "is_positive_semidefinite", "rank", "inner", "scalar", "MatrixShapeError", "equal",
    "is_zero", "qq", "is_p_matrix", "dominance_proves_positive_definite", "residual_dominates",
    "rounded_cholesky", "principal_minors_positive", "entrywise_nonnegative",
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
        new = []
        for j, v in enumerate(row):
            try:
                new.append(QQ.dtype(*parse_rational_pair(v)))
            except RationalParseError as exc:
                raise type(exc)(f"entry ({i}, {j}): {exc}") from None
        out.append(new)
    return DomainMatrix(out, (len(out), ncols), QQ).to_dense()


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
    return [[format_rational(x) for x in row] for row in rows_of(m)]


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
    out = []
    for brow in rows_of_blocks:
        lists = [b.to_list() for b in brow]
        for i in range(brow[0].shape[0]):
            out.append([x for lst in lists for x in lst[i]])
    return DomainMatrix(out, (len(out), len(out[0])), QQ).to_dense()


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
    return a.shape == b.shape and (a - b).is_zero_matrix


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
    lower = DomainMatrix([[ZZ(x) for x in row] + [ZZ(0)] * (n - 1 - i) for i, row in enumerate(factor)],
                         (n, n), ZZ).to_dense()
    s = (lower * lower.transpose()).to_list()
    f = _scaled_floor(m.to_list(), e)
    for i in range(n):
        r = [f[i][j] - int(s[i][j]) for j in range(n)]
        if r[i] < sum(abs(r[j]) + 1 for j in range(n) if j != i):
            return False
    return True


def rounded_cholesky(m: DomainMatrix, bits: int = 64) -> tuple[int, list[list[int]]] | None:
    """A scale e and integer rows L for :func:`residual_dominates`, or None: a heuristic, trusted for
    nothing.

    e makes 2^e max_i m_ii about 2^(2 bits); with F = floor(2^e m) and the shift
    sigma = n (isqrt(max_i F_ii) + 2), L is the rounded Cholesky factor of F - sigma I, row by row
    (L_ij rounded to the nearest integer, L_ii the integer square root of the pivot; a pivot <= 0
    gives None).  Rounding leaves |R_ij| <= L_jj / 2 <= isqrt(max F_ii) / 2 off the diagonal and
    R_ii >= sigma on it, so the residual dominates whenever the factorization finishes, which it
    does when lambda_min(m) / max_i m_ii is above about n 2^(-bits).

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
    n = m.shape[0]
    rows = m.to_list()
    top = max(rows[i][i] for i in range(n))
    if top <= 0:
        return None
    e = 2 * bits - (int(top.numerator).bit_length() - int(top.denominator).bit_length())
    f = _scaled_floor([row[:i + 1] for i, row in enumerate(rows)], e)
    sigma = n * (isqrt(max(f[i][i] for i in range(n))) + 2)
    factor: list[list[int]] = []
    for i in range(n):
        li, fi = [0] * (i + 1), f[i]
        for j in range(i):
            lj = factor[j]
            li[j] = (2 * (fi[j] - sum(map(mul, li[:j], lj[:j]))) + lj[j]) // (2 * lj[j])
        pivot = fi[i] - sigma - sum(map(mul, li[:i], li[:i]))
        if pivot <= 0:
            return None
        li[i] = isqrt(pivot)
        factor.append(li)
    return e, factor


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


def is_positive_definite(m: DomainMatrix) -> bool:
    """``m`` is symmetric and x^T m x > 0 for every x != 0 (exact).

    Proved by :func:`dominance_proves_positive_definite` when it can, else decided by the sign alternation
    of the characteristic polynomial (module docstring).

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A square exact matrix.

    Returns
    -------
    bool
    """
    if not is_symmetric(m):
        return False
    if m.shape[0] == 0:          # the empty form: x^T m x > 0 for every x != 0 holds vacuously
        return True
    if dominance_proves_positive_definite(m):
        return True
    return all(s > 0 for s in _alternation(m))


def is_positive_semidefinite(m: DomainMatrix) -> bool:
    """``m`` is symmetric and x^T m x >= 0 for every x (exact).

    A positive definite ``m`` proved so by :func:`dominance_proves_positive_definite` is positive
    semidefinite; every other case is decided by the characteristic polynomial (module docstring).

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A square exact matrix.

    Returns
    -------
    bool
    """
    if not is_symmetric(m):
        return False
    if m.shape[0] == 0:
        return True
    if dominance_proves_positive_definite(m):
        return True
    return all(s >= 0 for s in _alternation(m))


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
