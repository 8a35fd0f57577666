"""Pivoting solvers of the linear complementarity problem for steps with many contacts.

LCP(q, M): find lam >= 0 with z = q + M lam >= 0 and lam^T z = 0.  The one-step problem of a map whose every
component is the complementarity graph N(R_+; .) (an LCS), p in h N(R_+^l; q - M p), is LCP(q, M) in lam = -p
(the Lur'e impulse p = h w is <= 0).  The piece enumeration of :mod:`workbench.simulation.stepsolver` tries up
to 2^l active sets, fine to l ~ 10; these solvers pivot instead:

* :func:`murty` - Murty's least-index principal pivoting (K. G. Murty, *Linear Complementarity, Linear and
  Nonlinear Programming*, 1988, ch. 4): from a guessed active set S (the previous step's: warm start), solve
  M_SS lam_S = -q_S, and flip the least index that is infeasible (lam_i < 0 in S, z_i < 0 outside).  For a
  P-matrix (M + M^T > 0 implies it) it terminates from any start with the unique solution; in time stepping
  the active set rarely changes, so a step costs one solve of |S| equations and the check.
* :func:`lemke` - Lemke's complementary pivoting with the covering vector (1, ..., 1) (Cottle, Pang & Stone,
  *The Linear Complementarity Problem*, 1992, 4.4), the fallback when a principal system is singular to the
  pivot tolerance or Murty's iteration cap is reached; its answer is polished by :func:`murty` from its
  active set.  Lemke's method terminates with a solution for copositive-plus M (every positive
  semidefinite M) when one exists.

Both run compiled (numba) and are called by the compiled loop and by the reference loop alike.  The
acceptance test is the same as the enumeration's: every component within SOLVER_TOL (1 + |q|) of the graph.
"""
from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["murty", "lemke", "solve_lcp", "lcp_residual", "is_lcp", "gauss_solve", "MURTY_MAX_ITER"]

PIVOT_TOL = 1e-12    # = workbench.simulation.stepsolver.PIVOT_TOL
MURTY_MAX_ITER = 2000


# _nrt=False: compiled without reference counting (it allocates nothing), as are the compiled loop's per-step
# solves that call it (workbench.simulation.fastloop, the comment above _solve).
@nb.njit(cache=True, _nrt=False)
def gauss_solve(A, b, out):
    """Solve A out = b by Gaussian elimination with partial pivoting, in place (A and b are overwritten).

    Used by the pivoting solvers here and by the compiled loop's piece enumeration.  A pivot below
    PIVOT_TOL times the largest entry means singular (a rank-deficient active set: roundoff would make its
    "solution" ~1e16 and it could pass the bound checks).

    Parameters
    ----------
    A : numpy.ndarray
        Square matrix (overwritten).
    b : numpy.ndarray
        Right-hand side (overwritten).
    out : numpy.ndarray
        The solution.

    Returns
    -------
    bool
        False when singular.
    """
    m = A.shape[0]
    big = 0.0
    for i in range(m):
        for j in range(m):
            if abs(A[i, j]) > big:
                big = abs(A[i, j])
    for c in range(m):
        piv = c
        best = abs(A[c, c])
        for i in range(c + 1, m):
            if abs(A[i, c]) > best:
                best = abs(A[i, c])
                piv = i
        if best <= PIVOT_TOL * big or best == 0.0:
            return False
        if piv != c:
            for j in range(m):
                t = A[c, j]
                A[c, j] = A[piv, j]
                A[piv, j] = t
            t = b[c]
            b[c] = b[piv]
            b[piv] = t
        for i in range(c + 1, m):
            f = A[i, c] / A[c, c]
            if f != 0.0:
                for j in range(c, m):
                    A[i, j] -= f * A[c, j]
                b[i] -= f * b[c]
    for i in range(m - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, m):
            s -= A[i, j] * out[j]
        out[i] = s / A[i, i]
    return True


@nb.njit(cache=True)
def lcp_residual(M, q, lam):
    """The largest distance of a component (z_i, lam_i) from the complementarity graph, z = q + M lam.

    Parameters
    ----------
    M : numpy.ndarray
        The matrix.
    q : numpy.ndarray
        The vector.
    lam : numpy.ndarray
        A candidate.

    Returns
    -------
    float
    """
    worst = 0.0
    for i in range(q.shape[0]):
        z = q[i]
        for j in range(q.shape[0]):
            z += M[i, j] * lam[j]
        on_active = abs(z) + max(-lam[i], 0.0)        # the piece z = 0, lam >= 0
        on_free = abs(lam[i]) + max(-z, 0.0)          # the piece lam = 0, z >= 0
        d = min(on_active, on_free)
        if d > worst:
            worst = d
    return worst


@nb.njit(cache=True)
def murty(M, q, active, lam, tol, max_iter):
    """Murty's least-index principal pivoting from the active set ``active`` (updated in place).

    Parameters
    ----------
    M, q : numpy.ndarray
        The LCP.
    active : numpy.ndarray of bool
        The starting active set (lam_i free, z_i = 0); the solution's on return.
    lam : numpy.ndarray
        Output: the solution.
    tol : float
        Feasibility tolerance (absolute).
    max_iter : int
        Pivot cap.

    Returns
    -------
    int
        Pivots used (>= 0), -1 for a singular principal system, -2 when the cap is reached.
    """
    m = q.shape[0]
    idx = np.empty(m, np.int64)
    A = np.empty((m, m))
    b = np.empty(m)
    out = np.empty(m)
    for it in range(max_iter + 1):
        k = 0
        for i in range(m):
            if active[i]:
                idx[k] = i
                k += 1
        for a in range(k):
            for c in range(k):
                A[a, c] = M[idx[a], idx[c]]
            b[a] = -q[idx[a]]
        lam[:] = 0.0
        if k:
            if not gauss_solve(A[:k, :k], b[:k], out[:k]):
                return -1
            for a in range(k):
                lam[idx[a]] = out[a]
        flip = -1
        for i in range(m):
            if active[i]:
                if lam[i] < -tol:
                    flip = i
                    break
            else:
                z = q[i]
                for j in range(k):
                    z += M[i, idx[j]] * out[j]
                if z < -tol:
                    flip = i
                    break
        if flip < 0:
            return it
        if it == max_iter:
            return -2
        active[flip] = not active[flip]
    return -2


@nb.njit(cache=True)
def lemke(M, q, lam, max_iter):
    """Lemke's complementary pivoting with covering vector e = (1, ..., 1).

    Parameters
    ----------
    M, q : numpy.ndarray
        The LCP.
    lam : numpy.ndarray
        Output: the solution.
    max_iter : int
        Pivot cap.

    Returns
    -------
    int
        Pivots used (>= 0), -1 on ray termination (no solution found), -2 when the cap is reached.
    """
    n = q.shape[0]
    lam[:] = 0.0
    r = 0
    for i in range(n):
        if q[i] < q[r]:
            r = i
    if n == 0 or q[r] >= 0.0:
        return 0
    # tableau of w - M lam - e z0 = q; variables: w_i (i), lam_i (n + i), z0 (2 n); last column: the values
    T = np.zeros((n, 2 * n + 2))
    for i in range(n):
        T[i, i] = 1.0
        for j in range(n):
            T[i, n + j] = -M[i, j]
        T[i, 2 * n] = -1.0
        T[i, 2 * n + 1] = q[i]
    basis = np.arange(n)
    entering = 2 * n
    for it in range(max_iter):
        if it > 0:
            best = np.inf
            r = -1
            for i in range(n):
                c = T[i, entering]
                if c > 1e-12:
                    ratio = T[i, 2 * n + 1] / c
                    # ties: leave with z0 first (termination), then the least index
                    if ratio < best - 1e-12 or (abs(ratio - best) <= 1e-12 and basis[i] == 2 * n):
                        best = ratio
                        r = i
            if r < 0:
                return -1
        piv = T[r, entering]
        for j in range(2 * n + 2):
            T[r, j] /= piv
        for i in range(n):
            if i != r and T[i, entering] != 0.0:
                f = T[i, entering]
                for j in range(2 * n + 2):
                    T[i, j] -= f * T[r, j]
        leaving = basis[r]
        basis[r] = entering
        if it == 0:
            # z0 entered in place of w_r; next the complement of w_r enters
            entering = n + leaving
            continue
        if leaving == 2 * n:
            for i in range(n):
                if basis[i] >= n and basis[i] < 2 * n:
                    lam[basis[i] - n] = T[i, 2 * n + 1]
            return it
        entering = leaving + n if leaving < n else leaving - n
    return -2


@nb.njit(cache=True)
def solve_lcp(M, q, active, lam, tol):
    """Solve LCP(q, M): Murty from ``active`` (warm start), Lemke as the fallback, polished by Murty.

    Parameters
    ----------
    M, q : numpy.ndarray
        The LCP.
    active : numpy.ndarray of bool
        The warm-start active set; the solution's on return.
    lam : numpy.ndarray
        Output: the solution.
    tol : float
        Acceptance tolerance (absolute): the residual of :func:`lcp_residual`.

    Returns
    -------
    int
        0 solved, 1 no solution found.
    """
    code = murty(M, q, active, lam, tol, MURTY_MAX_ITER)
    if code >= 0 and lcp_residual(M, q, lam) <= tol:
        return 0
    code = lemke(M, q, lam, 50 * (q.shape[0] + 1))
    if code < 0:
        return 1
    for i in range(q.shape[0]):
        active[i] = lam[i] > tol
    polished = lam.copy()
    if murty(M, q, active, polished, tol, MURTY_MAX_ITER) >= 0 and lcp_residual(M, q, polished) <= tol:
        lam[:] = polished
        return 0
    for i in range(q.shape[0]):
        active[i] = lam[i] > tol
    return 0 if lcp_residual(M, q, lam) <= tol else 1


def is_lcp(rho) -> bool:
    """Every component of ``rho`` is the complementarity graph N(R_+; .) (slope piece first, vertical second):
    its one-step problem is an LCP, for the pivoting solver.

    Parameters
    ----------
    rho : SeparableMap
        The map.

    Returns
    -------
    bool
    """
    from ..model.mappings import complementarity
    ref = complementarity().pieces
    return all(tuple(g.pieces) == tuple(ref) for g in rho.graphs)
