"""The Moreau step loop compiled with numba: the same algorithm as the reference loop of
:mod:`workbench.integrate` (same step tables, same piece enumeration with warm start, same
jump rule), run without the Python interpreter in the way.  Tested to give the reference
trajectory to roundoff; the reference stays the specification.

Kept dependency-light: the step tables (one per distinct exact step length) are built in
Python by :class:`workbench.simulation.stepper.Stepper`; only the loop runs here.  Its inputs are
two records (numba accepts named tuples of arrays): a :data:`Schedule` (the grid's step indices,
step lengths, jump flags and input values) and one :data:`PartTables` per system (plant, observer).
The status it returns is (:class:`~workbench.simulation.trajectory.StepFailure`,
:class:`~workbench.simulation.trajectory.Stage`, step index).
"""
from __future__ import annotations

import hashlib
from collections import namedtuple
from pathlib import Path

import numpy as np
import numba as nb

from .lcp import gauss_solve, is_lcp, solve_lcp

__all__ = ["run_loop", "pack_pieces", "is_lcp", "PartTables", "Schedule"]

SLOPE, VERTICAL = 0, 1
SOLVER_TOL = 1e-12   # = workbench.simulation.stepsolver.SOLVER_TOL (numba needs a global constant)
JUMP_TOL = 1e-12     # = workbench.simulation.stepper.JUMP_TOL
ENUMERATION_MAX = 10  # = workbench.simulation.trajectory.ENUMERATION_MAX

# jump_ok: the part may jump (False with D != 0 in (41): an inadmissible state there is a failure, Stepper.jump)
PartTables = namedtuple("PartTables", ["Phi", "Gam", "WG", "M", "uniq", "H", "E", "F", "G", "M0", "uniq0",
                                       "ptype", "pv", "npieces", "lcp", "jump_ok"])
JUMP_WITH_D = 4      # = StepFailure.JUMP_WITH_D
Schedule = namedtuple("Schedule", ["step_idx", "hs", "jump_after", "u_plus", "u_minus", "u_jump"])


def pack_pieces(rho):
    """The graphs of a SeparableMap as arrays for the compiled loop.

    Parameters
    ----------
    rho : SeparableMap
        The map.

    Returns
    -------
    tuple of numpy.ndarray
        (piece type per component and piece, a/z0, b/w_lo, lo/w_hi, hi values, number of pieces).
    """
    l_dim = rho.dim
    P = max(len(g.pieces) for g in rho.graphs)
    ptype = np.zeros((l_dim, P), np.int64)
    pv = np.zeros((l_dim, P, 4))
    npieces = np.zeros(l_dim, np.int64)
    from ..model.mappings import Slope
    for i, g in enumerate(rho.graphs):
        npieces[i] = len(g.pieces)
        for k, pc in enumerate(g.pieces):
            if isinstance(pc, Slope):
                ptype[i, k] = SLOPE
                pv[i, k] = (pc.a, pc.b, pc.z_lo, pc.z_hi)
            else:
                ptype[i, k] = VERTICAL
                pv[i, k] = (pc.z0, pc.w_lo, pc.w_hi, 0.0)
    return ptype, pv, npieces


@nb.njit(cache=True, _nrt=False)
def _try(M, q, h, combo, ptype, pv, tol, p, S, r, res):
    m = M.shape[0]
    for i in range(m):
        k = combo[i]
        if ptype[i, k] == 0:
            a = h * pv[i, k, 0]
            for j in range(m):
                S[i, j] = a * M[i, j]
            S[i, i] += 1.0
            r[i] = a * q[i] + h * pv[i, k, 1]
        else:
            for j in range(m):
                S[i, j] = M[i, j]
            r[i] = q[i] - pv[i, k, 0]
    if not gauss_solve(S, r, p):
        return False
    worst = 0.0
    for i in range(m):
        k = combo[i]
        z = q[i]
        for j in range(m):
            z -= M[i, j] * p[j]
        if ptype[i, k] == 0:
            if z < pv[i, k, 2] - tol or z > pv[i, k, 3] + tol:
                return False
            off = max(pv[i, k, 2] - z, z - pv[i, k, 3], 0.0) + abs(p[i] - h * (pv[i, k, 0] * z + pv[i, k, 1]))
        else:
            lo = h * pv[i, k, 1] if pv[i, k, 1] > -np.inf else -np.inf
            hi = h * pv[i, k, 2] if pv[i, k, 2] < np.inf else np.inf
            if p[i] < lo - tol or p[i] > hi + tol:
                return False
            off = max(lo - p[i], p[i] - hi, 0.0) + abs(z - pv[i, k, 0])
        if off > worst:
            worst = off
    if worst > res[0]:
        res[0] = worst
    return True


@nb.njit(cache=True)
def _zero_solves(q, ptype, pv, npieces, H, x, E, v, F):
    """p = 0 solves the h = 0 problem (the state is admissible), to the solver's tolerance scaled per component
    by the size of z's terms, 1 + |H| |x| + |E| |v| + |F| (as :meth:`Stepper.z_scale`)."""
    for i in range(q.shape[0]):
        scale = 1.0 + abs(F[i])
        for j in range(x.shape[0]):
            scale += abs(H[i, j] * x[j])
        for j in range(v.shape[0]):
            scale += abs(E[i, j] * v[j])
        tol = SOLVER_TOL * scale
        ok = False
        for k in range(npieces[i]):
            if ptype[i, k] == 0:
                if pv[i, k, 2] - tol <= q[i] <= pv[i, k, 3] + tol:
                    ok = True
            else:
                lo = 0.0 if pv[i, k, 1] > -np.inf else -np.inf
                hi = 0.0 if pv[i, k, 2] < np.inf else np.inf
                if abs(q[i] - pv[i, k, 0]) <= tol and lo - tol <= 0.0 <= hi + tol:
                    ok = True
            if ok:
                break
        if not ok:
            return False
    return True


@nb.njit(cache=True, _nrt=True)
def _pivoting(M, q, uniq, last, p, res, lcp, tol):
    """_solve's code for more components than the enumeration takes: the pivoting LCP solver, warm-started from
    the last active set."""
    m = M.shape[0]
    if not (lcp and uniq):
        return 3
    active = np.zeros(m, np.bool_)
    for i in range(m):
        active[i] = last[i] == 1          # the vertical piece (z = 0) of complementarity()
    lam = np.zeros(m)
    if solve_lcp(M, q, active, lam, tol) != 0:
        return 1
    for i in range(m):
        p[i] = -lam[i]
        last[i] = 1 if active[i] else 0
    worst = 0.0
    for i in range(m):
        z = q[i]
        for j in range(m):
            z -= M[i, j] * p[j]
        d = min(abs(z) + max(p[i], 0.0), abs(p[i]) + max(-z, 0.0))
        if d > worst:
            worst = d
    if worst > res[0]:
        res[0] = worst
    return 0


@nb.njit(cache=True, _nrt=True)
def _enumerated(M, q, h, uniq, statemap, ptype, pv, npieces, last, p, S, r, res, tol):
    """_solve's code by enumeration of every piece combination (where the warm start failed or there is none)."""
    m = M.shape[0]
    combo = np.zeros(m, np.int64)
    cand = np.zeros(m)
    found = 0
    ref = np.zeros(statemap.shape[0])
    while True:
        if _try(M, q, h, combo, ptype, pv, tol, cand, S, r, res):
            if uniq:
                p[:] = cand
                last[:] = combo
                return 0
            st = statemap @ cand
            if found == 0:
                p[:] = cand
                last[:] = combo
                ref[:] = st
            else:
                big = 1.0
                for i in range(ref.shape[0]):
                    if abs(ref[i]) + 1.0 > big:
                        big = abs(ref[i]) + 1.0
                for i in range(ref.shape[0]):
                    if abs(st[i] - ref[i]) > 1e-7 * big:
                        return 2
            found += 1
        i = 0
        while i < m:
            combo[i] += 1
            if combo[i] < npieces[i]:
                break
            combo[i] = 0
            i += 1
        if i == m:
            break
    return 0 if found > 0 else 1


# The per-step solve (_solve, _try and lcp.gauss_solve) is compiled with _nrt=False, without numba's reference
# counting: it allocates nothing (the rare paths that do, _pivoting and _enumerated, are calls of their own, with
# _nrt=True set, since a callee inherits its caller's setting).  With it, the arrays passed in were increfed and
# decrefed on every call (atomic operations, 18 a call of _try, which numba's pruning pass does not remove where
# the counts sit in different blocks: numba/numba#2350), 290 ns a 1 x 1 solve against 47 ns without, and 0.65 us
# a step of theorem5's runs against 0.36 us, the same doubles (docs/benchmarks.md).  Inlined into the loop
# (inline="always", as before) the body takes the loop's own counting, so the solve is a call.
@nb.njit(cache=True, _nrt=False)
def _solve(M, q, h, uniq, statemap, ptype, pv, npieces, last, p, S, r, res, lcp):
    """0: solved (p filled, last updated); 1: no solution; 2: solutions with different states; 3: too many
    components to enumerate and no pivoting solver for them.  Without reference counting (the comment above)."""
    m = M.shape[0]
    scale = 1.0
    for i in range(m):
        if abs(q[i]) + 1.0 > scale:
            scale = abs(q[i]) + 1.0
    tol = SOLVER_TOL * scale
    code = 0
    if m > ENUMERATION_MAX:
        code = _pivoting(M, q, uniq, last, p, res, lcp, tol)
    else:
        warm = False
        if uniq and last[0] >= 0:
            warm = _try(M, q, h, last, ptype, pv, tol, p, S, r, res)
        if not warm:
            code = _enumerated(M, q, h, uniq, statemap, ptype, pv, npieces, last, p, S, r, res, tol)
    return code


@nb.njit(cache=True, inline="always")
def _affine(out, A, x, B, v, c):
    """out = A x + B v + c (c may be empty)."""
    for i in range(A.shape[0]):
        s = c[i] if c.shape[0] else 0.0
        for j in range(A.shape[1]):
            s += A[i, j] * x[j]
        for j in range(B.shape[1]):
            s += B[i, j] * v[j]
        out[i] = s


@nb.njit(cache=True, inline="always")
def _minus_product(out, c, A, v):
    """out = c - A v: the doubles of ``_affine(out, A, -v, ..., c)`` (a (-b) = -(a b) and s + (-t) = s - t
    exactly) without allocating -v every step."""
    for i in range(A.shape[0]):
        s = c[i]
        for j in range(A.shape[1]):
            s -= A[i, j] * v[j]
        out[i] = s


@nb.njit(cache=True)
def run_loop(x0, xh0, sched, pt, ob, has_obs, C, y_post, theta):
    """The Moreau loop over the schedule (compiled; the reference loop of :mod:`workbench.simulation.engine` is
    its specification).

    Parameters
    ----------
    x0, xh0 : numpy.ndarray
        Initial plant and observer states.
    sched : Schedule
        Step indices, step lengths, jump flags, input values.
    pt, ob : PartTables
        Plant and observer tables (``ob`` ignored unless ``has_obs``).
    has_obs : bool
        Whether the observer runs.
    C : numpy.ndarray
        The output matrix (y = C x).
    y_post : bool
        The observer uses y(t+) at jumps.
    theta : float
        The scheme's theta.

    Returns
    -------
    tuple
        States, jump states, impulses per step and per jump (plant and observer), jump flags, status
        (StepFailure, Stage, step) and the
        largest one-step residual.
    """
    step_idx, hs, jump_after = sched.step_idx, sched.hs, sched.jump_after
    u_plus, u_minus, u_jump = sched.u_plus, sched.u_minus, sched.u_jump
    K = step_idx.shape[0]
    n = x0.shape[0]
    l_dim = pt.H.shape[0]
    mu = u_plus.shape[1]
    X = np.zeros((K, n)); XJ = np.zeros((K, n)); P = np.zeros((K, l_dim)); PJ = np.zeros((K, l_dim))
    XH = np.zeros((K, n)); XHJ = np.zeros((K, n)); PH = np.zeros((K, l_dim)); PHJ = np.zeros((K, l_dim))
    jumped = np.zeros(K, np.bool_)
    status = np.zeros(3, np.int64)      # (StepFailure, Stage, step) of the first failure
    res = np.zeros(1)                   # largest distance of an accepted (z, p) from its graph piece
    last = -np.ones(l_dim, np.int64)
    olast = -np.ones(l_dim, np.int64)
    x = x0.copy()
    xh = xh0.copy()
    p = np.zeros(l_dim)
    ny = C.shape[0]
    nv = mu + ny
    vp = np.zeros(nv); vm = np.zeros(nv); vth = np.zeros(nv); uth = np.zeros(mu)
    xf = np.zeros(n); xn = np.zeros(n); xhf = np.zeros(n); xp = np.zeros(n); xhp = np.zeros(n)
    q = np.zeros(l_dim); yk = np.zeros(ny); yn = np.zeros(ny)
    S = np.zeros((l_dim, l_dim)); r = np.zeros(l_dim)
    empty = np.zeros(0)
    zero_nv = np.zeros((n, 0))
    for k in range(K):
        d = step_idx[k]
        h = hs[d]
        for i in range(mu):      # the exact step average of the affine input (engine docstring)
            uth[i] = 0.5 * (u_minus[k, i] + u_plus[k, i])
        _affine(xf, pt.Phi[d], x, pt.Gam[d], uth, empty)
        _affine(q, pt.H, xf, pt.E, u_minus[k], pt.F)
        code = _solve(pt.M[d], q, h, pt.uniq[d], pt.WG[d], pt.ptype, pt.pv, pt.npieces, last, p, S, r, res, pt.lcp)
        if code != 0:
            status[0] = code; status[1] = 0; status[2] = k
            return X, XJ, P, PJ, XH, XHJ, PH, PHJ, jumped, status, res
        _minus_product(xn, xf, pt.WG[d], p)
        P[k] = p
        if has_obs:
            _affine(yk, C, x, zero_nv[:ny], empty, empty)
            _affine(yn, C, xn, zero_nv[:ny], empty, empty)
            for i in range(mu):
                vp[i] = u_plus[k, i]; vm[i] = u_minus[k, i]
            for i in range(ny):
                vp[mu + i] = yk[i]; vm[mu + i] = yn[i]
            for i in range(mu):
                vth[i] = 0.5 * (vm[i] + vp[i])
            for i in range(mu, nv):
                vth[i] = theta * vm[i] + (1.0 - theta) * vp[i]
            _affine(xhf, ob.Phi[d], xh, ob.Gam[d], vth, empty)
            _affine(q, ob.H, xhf, ob.E, vm, ob.F)
            code = _solve(ob.M[d], q, h, ob.uniq[d], ob.WG[d], ob.ptype, ob.pv, ob.npieces, olast, p, S, r, res,
                          ob.lcp)
            if code != 0:
                status[0] = code; status[1] = 1; status[2] = k
                return X, XJ, P, PJ, XH, XHJ, PH, PHJ, jumped, status, res
            _minus_product(xh, xhf, ob.WG[d], p)
            PH[k] = p
        x[:] = xn
        X[k] = x
        XH[k] = xh
        if jump_after[k]:
            _affine(q, pt.H, x, pt.E, u_jump[k], pt.F)
            if _zero_solves(q, pt.ptype, pt.pv, pt.npieces, pt.H, x, pt.E, u_jump[k], pt.F):
                code = 0
                p[:] = 0.0
            elif not pt.jump_ok:
                code = JUMP_WITH_D
            else:
                code = _solve(pt.M0, q, 0.0, pt.uniq0, pt.G, pt.ptype, pt.pv, pt.npieces, last, p, S, r, res, pt.lcp)
            if code != 0:
                status[0] = code; status[1] = 2; status[2] = k
                return X, XJ, P, PJ, XH, XHJ, PH, PHJ, jumped, status, res
            _affine(xp, pt.G, -p, zero_nv, empty, x)
            PJ[k] = p
            xhp[:] = xh
            if has_obs:
                for i in range(mu):
                    vp[i] = u_jump[k, i]
                if y_post:
                    _affine(yk, C, xp, zero_nv[:ny], empty, empty)
                else:
                    _affine(yk, C, x, zero_nv[:ny], empty, empty)
                for i in range(ny):
                    vp[mu + i] = yk[i]
                _affine(q, ob.H, xh, ob.E, vp, ob.F)
                if _zero_solves(q, ob.ptype, ob.pv, ob.npieces, ob.H, xh, ob.E, vp, ob.F):
                    code = 0
                    p[:] = 0.0
                elif not ob.jump_ok:
                    code = JUMP_WITH_D
                else:
                    code = _solve(ob.M0, q, 0.0, ob.uniq0, ob.G, ob.ptype, ob.pv, ob.npieces, olast, p, S, r, res,
                                  ob.lcp)
                if code != 0:
                    status[0] = code; status[1] = 3; status[2] = k
                    return X, XJ, P, PJ, XH, XHJ, PH, PHJ, jumped, status, res
                _affine(xhp, ob.G, -p, zero_nv, empty, xh)
                PHJ[k] = p
            # a move below JUMP_TOL (1 + |x_i|) in every component is roundoff, not a jump (Stepper.jump), per part
            moved = False
            movedh = False
            for i in range(n):
                if abs(xp[i] - x[i]) > JUMP_TOL * (1.0 + abs(x[i])):
                    moved = True
                if abs(xhp[i] - xh[i]) > JUMP_TOL * (1.0 + abs(xh[i])):
                    movedh = True
            if not moved:
                PJ[k] = 0.0
            if not movedh:
                PHJ[k] = 0.0
            if moved or movedh:
                jumped[k] = True
                if moved:
                    x[:] = xp
                if movedh:
                    xh[:] = xhp
        XJ[k] = x
        XHJ[k] = xh
    return X, XJ, P, PJ, XH, XHJ, PH, PHJ, jumped, status, res


def _compiled_here() -> list:
    """This module's cached numba functions."""
    return [f for f in globals().values() if isinstance(f, nb.core.registry.CPUDispatcher) and f.__module__ == __name__]


def _dependency_stamp() -> str:
    """A hash of the sources compiled into this module's functions: its own file and the files of the solvers it
    calls (lcp.py), found from the functions themselves."""
    files = {Path(__file__)} | {Path(f.py_func.__code__.co_filename) for f in (gauss_solve, solve_lcp)}
    digest = hashlib.sha256()
    for path in sorted(files):
        digest.update(path.read_bytes())
    return digest.hexdigest()


def flush_stale_cache() -> bool:
    """Flush the compiled loop's on-disk cache when lcp.py changed since it was written.

    numba keys a function's cache on its own file only ("cache invalidation fails to recognize changes in
    functions defined in a different file", numba's documentation; numba/numba#1833), and run_loop compiles
    lcp.py's solvers into itself: an edit of lcp.py alone kept running the old compiled loop (the bug zoo's stale
    warm start was invisible to the campaigns for that reason: the scratch copy's cache still held the correct
    solver).
    The stamp of the sources is stored beside numba's cache; a different stamp flushes this module's cached
    functions, which then compile again.

    Returns
    -------
    bool
        Whether a cache was flushed.
    """
    where = getattr(getattr(run_loop, "_cache", None), "_cache_path", None)
    if where is None:
        return False
    stamp_file = Path(where) / "fastloop.sources.sha256"
    stamp = _dependency_stamp()
    try:
        if stamp_file.is_file() and stamp_file.read_text().strip() == stamp:
            return False
        for fn in _compiled_here():
            fn._cache.flush()
        Path(where).mkdir(parents=True, exist_ok=True)
        stamp_file.write_text(stamp + "\n")
    except OSError:             # a read-only install: numba then cannot write its cache there either
        return False
    return True


FLUSHED_AT_IMPORT = flush_stale_cache()
