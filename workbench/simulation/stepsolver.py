"""The one-step problem of a Moreau step, p in h rho(q - M p), for separable piecewise-linear rho,
solved exactly to roundoff by enumerating the pieces of the graphs (warm-started from the previous step);
above ENUMERATION_MAX components, complementarity maps go to the pivoting LCP solver
(:mod:`workbench.simulation.lcp`).

M + M^T > 0 and monotone rho make the solution unique; otherwise every piece combination is tried and a
non-unique state raises :class:`~workbench.errors.StepError`.
"""
from __future__ import annotations

import itertools

import numpy as np

from ..errors import StepError
from ..model.mappings import SeparableMap, Slope
from .trajectory import ENUMERATION_MAX

__all__ = ["StepSolver", "SOLVER_TOL", "PIVOT_TOL", "scaled_piece"]

# Acceptance tolerance of the piece enumeration, relative to 1 + |q|: a piece combination is the
# solution when its linear system's solution satisfies the piece bounds to within this.  The
# linear solve itself is accurate to ~ n eps cond; 1e-12 (~4500 eps) leaves room for cond ~ 1e3.
SOLVER_TOL = 1e-12
# A piece combination whose linear system has a pivot below PIVOT_TOL times its largest entry is singular
# (dependent active constraints of a polyhedral S, for example) and is skipped: the subsets of its active
# set that are regular reach the same state, while roundoff would turn the singular system's "solution"
# into entries of order 1e16 that can pass the bound checks.
PIVOT_TOL = 1e-12



def scaled_piece(piece, h: float):
    """A piece of the graph of h rho (the impulse form of a step).

    Parameters
    ----------
    piece : Slope or Vertical
        A piece of rho's graph.
    h : float
        The step (0 for a jump).

    Returns
    -------
    tuple
    """
    if isinstance(piece, Slope):
        return ("slope", h * piece.a, h * piece.b, piece.z_lo, piece.z_hi)
    return ("vertical", piece.z0, h * piece.w_lo if piece.w_lo > -np.inf else -np.inf,
            h * piece.w_hi if piece.w_hi < np.inf else np.inf)


class StepSolver:
    """Solves p in h rho(q - M p) for separable piecewise-linear rho by piece enumeration."""

    def __init__(self, rho: SeparableMap, tol: float = SOLVER_TOL):
        self.rho = rho
        self.tol = tol
        self.last: tuple | None = None
        self.m = rho.dim

    def solve(self, M: np.ndarray, q: np.ndarray, h: float, unique_by_theory: bool,
              state_map: np.ndarray | None = None) -> np.ndarray:
        """Solve p in h rho(q - M p) by piece enumeration (warm start first when the solution is unique).

        Parameters
        ----------
        M : numpy.ndarray
            The step matrix H W G (+ D / h).
        q : numpy.ndarray
            The free z.
        h : float
            The step.
        unique_by_theory : bool
            M + M^T > 0 and rho monotone: the first solution found is the solution.
        state_map : numpy.ndarray, optional
            The map p -> state change, for deciding whether several solutions give one state.

        Returns
        -------
        numpy.ndarray
            p.

        Raises
        ------
        StepError
            When there is no solution, or solutions giving different states.
        """
        graphs = self.rho.graphs
        scale = 1.0 + float(np.max(np.abs(q))) if q.size else 1.0
        tol = self.tol * scale
        if self.m > ENUMERATION_MAX:
            return self._pivot(M, q, unique_by_theory, tol)
        pieces = [[scaled_piece(p, h) for p in g.pieces] for g in graphs]
        if self.last is not None and unique_by_theory:
            p = self._try(M, q, pieces, self.last, tol)
            if p is not None:
                return p
        found = []
        for combo in itertools.product(*(range(len(ps)) for ps in pieces)):
            p = self._try(M, q, pieces, combo, tol)
            if p is None:
                continue
            if unique_by_theory:
                self.last = combo
                return p
            found.append((combo, p))
        if not found:
            raise StepError(f"the one-step problem has no solution (|q| = {scale - 1:.3g}; "
                            "is the map maximal monotone and H W G + (H W G)^T > 0?)")
        sm = state_map if state_map is not None else np.eye(self.m)
        ref = sm @ found[0][1]
        for _, p in found[1:]:
            if np.max(np.abs(sm @ p - ref)) > 1e-7 * (1 + np.max(np.abs(ref))):
                raise StepError(f"the one-step problem has {len(found)} solutions giving different states "
                                "(H W G + (H W G)^T is not positive definite and rho does not fix them)")
        self.last = found[0][0]
        return found[0][1]

    def _pivot(self, M, q, unique_by_theory, tol):
        """The pivoting LCP solver (workbench.simulation.lcp) for many complementarity components."""
        from .lcp import is_lcp, solve_lcp
        from .trajectory import StepFailure

        if not (unique_by_theory and is_lcp(self.rho)):
            raise StepError(f"the one-step problem {StepFailure.TOO_MANY_PIECES.describe()}")
        active = np.array([k == 1 for k in self.last], bool) if self.last is not None else np.zeros(self.m, bool)
        lam = np.zeros(self.m)
        if solve_lcp(np.ascontiguousarray(M, float), np.ascontiguousarray(q, float), active, lam, tol) != 0:
            raise StepError(f"the one-step problem has no solution (|q| = {float(np.max(np.abs(q))):.3g}; "
                            "pivoting LCP solver)")
        self.last = tuple(1 if a else 0 for a in active)
        return -lam

    def zero_solves(self, q: np.ndarray, h: float, scale: np.ndarray | None = None) -> bool:
        """Does p = 0 solve p in h rho(q - M p)?  For a jump (h = 0): is the state admissible?

        Parameters
        ----------
        q : numpy.ndarray
            z at p = 0.
        h : float
            The step.
        scale : numpy.ndarray, optional
            Per component, the size of z's terms (1 + |H| |x| + |E| |v| + |F|); default 1 + max |q|.

        Returns
        -------
        bool
        """
        if scale is None:
            scale = np.full(q.shape, 1.0 + float(np.max(np.abs(q))) if q.size else 1.0)
        for qi, g, sc in zip(q, self.rho.graphs, scale):
            tol = self.tol * sc
            ok = False
            for pc in (scaled_piece(x, h) for x in g.pieces):
                if pc[0] == "slope":
                    ok = pc[3] - tol <= qi <= pc[4] + tol and abs(pc[1] * qi + pc[2]) <= tol
                else:
                    ok = abs(qi - pc[1]) <= tol and pc[2] - tol <= 0.0 <= pc[3] + tol
                if ok:
                    break
            if not ok:
                return False
        return True

    @staticmethod
    def _try(M, q, pieces, combo, tol):
        m = len(combo)
        S = np.empty((m, m))
        r = np.empty(m)
        for i, k in enumerate(combo):
            pc = pieces[i][k]
            if pc[0] == "slope":      # p_i = a (q - M p)_i + b
                S[i] = pc[1] * M[i]
                S[i, i] += 1.0
                r[i] = pc[1] * q[i] + pc[2]
            else:                     # (q - M p)_i = z0
                S[i] = M[i]
                r[i] = q[i] - pc[1]
        lu, piv = _lu(S)
        if m and np.min(np.abs(np.diag(lu))) <= PIVOT_TOL * np.max(np.abs(S)):
            return None                 # a singular piece combination
        p = _lu_solve(lu, piv, r)
        z = q - M @ p
        for i, k in enumerate(combo):
            pc = pieces[i][k]
            if pc[0] == "slope":
                if not (pc[3] - tol <= z[i] <= pc[4] + tol):
                    return None
            elif not (pc[2] - tol <= p[i] <= pc[3] + tol):
                return None
        return p


def _lu(S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """LU with partial pivoting (LAPACK getrf's algorithm): L below the diagonal (unit), U on and above, and the
    row order.  The piece systems are m x m with m <= ENUMERATION_MAX: numpy rows are enough, and scipy (0.3 s of
    import) is not needed for a short run."""
    a = np.array(S, dtype=float)
    m = a.shape[0]
    order = np.arange(m)
    for k in range(m):
        i = k + int(np.argmax(np.abs(a[k:, k])))
        if i != k:
            a[[k, i]] = a[[i, k]]
            order[[k, i]] = order[[i, k]]
        if a[k, k] != 0.0:
            a[k + 1:, k] /= a[k, k]
            a[k + 1:, k + 1:] -= np.outer(a[k + 1:, k], a[k, k + 1:])
    return a, order


def _lu_solve(lu: np.ndarray, order: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Solve S p = r from :func:`_lu` (forward then back substitution)."""
    y = np.array(r, dtype=float)[order]
    m = len(y)
    for k in range(m):
        y[k] -= lu[k, :k] @ y[:k]
    for k in range(m - 1, -1, -1):
        y[k] = (y[k] - lu[k, k + 1:] @ y[k + 1:]) / lu[k, k]
    return y
