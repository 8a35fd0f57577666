"""The direct route for the certainty-equivalence loop: Theorem 6 applied to the whole loop (55), with the
E M terms of (58) kept (the route the paper names and does not carry out; theorems/direct_loop.py proves it).

In xi = (x, e), e = x - x_hat, u = M x_hat:

    A_cl = [[A+BM, -BM], [0, A-LC]],   G_cl = [[G, 0], [G, -G]],   H_cl = [[H+EM, -EM], [H+EM, -(H-KC+EM)]],

and the certificate is Pcl = Pcl^T > 0 with Qcl = -(A_cl^T Pcl + Pcl A_cl) > 0 and G_cl^T Pcl = H_cl.

The synthesis problem is bilinear in (M, L, K, Pcl): Pcl A_cl holds the products Pcl B M and Pcl L C.  Its
structure gives two convex subproblems:

* gains fixed (M, L): an LMI in (Pcl, K), because K enters only the equality, linearly
  (:func:`workbench.synthesis.lmi.loop_storage_step`);
* storage fixed (Pcl): an LMI in (M, L, K), because Pcl A_cl is then linear in (M, L)
  (:func:`workbench.synthesis.lmi.loop_gain_step`).

:func:`direct_candidate` alternates between them from a few starting gains: phase 1 raises the margin t of
Qcl - 2 nu Pcl >= t I until it is positive, phase 2 raises the rate nu while keeping half the margin.  Every
step keeps the previous point feasible, so the margin and then the rate never decrease.  With Pcl fixed the
equality pins M through E (G^T P11 = 2 (H + E M)), so M moves only where E has a null space; the starting
feedbacks therefore come from an outer search: the Theorem 6 feedback of (A + BM, G, H + EM) projected onto
the solvability set below, and its multiples by 2, 1/2, 1/4, 1/8.

Exactness.  G_cl^T Pcl = H_cl has a symmetric solution iff H_cl G_cl = G_cl^T Pcl G_cl is symmetric, and

    H_cl G_cl = [[H G, E M G], [K C G, (H - K C + E M) G]],

so the gains must satisfy H G symmetric (data), E M G = (K C G)^T and (H - K C + E M) G symmetric: linear
in (M, K).  After rounding, (M, K) is projected exactly onto that set (:func:`solvable_gains`), L is rounded,
Pcl is projected exactly onto {G_cl^T Pcl = H_cl} (:func:`workbench.synthesis.rounding.projected_storage`),
Qcl is computed exactly, and the kernel judges.  When no candidate verifies the status is
``infeasible-numerical``: the alternation is a local method, and its failure proves nothing about the design.
"""
from __future__ import annotations

import time
from fractions import Fraction

import numpy as np
from sympy.polys.matrices import DomainMatrix

from certificates import exact
from certificates.checks import lyapunov_q
from certificates.control import closed_loop_matrices

from ..model.loops import system_matrices
from ..model.systems import System
from ..progress import note, phase
from . import lmi
from .certificate import Certificate, margins_of
from .rounding import project_affine, projected_storage, round_matrix

__all__ = ["certify_direct", "direct_candidate", "solvable_gains", "solvability_rows"]

DIGITS = (4, 6, 8, 10, 12)
SCALES = (1.0, 0.5, 0.25, 0.125, 2.0)


def solvability_rows(system: System) -> tuple[list[list[Fraction]], list[Fraction]]:
    """The linear conditions on theta = (vec M, vec K) for H_cl G_cl to be symmetric (module docstring).

    Parameters
    ----------
    system : System
        The plant.

    Returns
    -------
    tuple
        (rows, right sides), exact: E M G - (K C G)^T = 0 and the antisymmetric part of (H - K C + E M) G
        equal to 0, in theta = (M row by row, then K row by row).
    """
    e, g, h, c = (exact.rows_of(getattr(system, k)) for k in ("effective_E", "G", "H", "C"))
    n, l_dim, p, m = system.n, system.l, system.p, system.m
    cg = exact.rows_of(system.C * system.G)
    hg = exact.rows_of(system.H * system.G)
    nm = m * n

    def emg(i, j):          # coefficients of (E M G)_ij over vec M
        row = [Fraction(0)] * (nm + l_dim * p)
        for a in range(m):
            for b in range(n):
                row[a * n + b] += e[i][a] * g[b][j]
        return row

    def kcg(i, j):          # coefficients of (K C G)_ij over vec K
        row = [Fraction(0)] * (nm + l_dim * p)
        for cc in range(p):
            row[nm + i * p + cc] += cg[cc][j]
        return row

    rows, rhs = [], []
    for i in range(l_dim):
        for j in range(l_dim):
            rows.append([x - y for x, y in zip(emg(i, j), kcg(j, i))])
            rhs.append(Fraction(0))
    for i in range(l_dim):
        for j in range(i + 1, l_dim):
            r = [a - b - c_ + d for a, b, c_, d in zip(emg(i, j), emg(j, i), kcg(i, j), kcg(j, i))]
            rows.append(r)
            rhs.append(hg[j][i] - hg[i][j])
    return rows, rhs


def solvable_gains(system: System, m0, k0) -> tuple[DomainMatrix, DomainMatrix] | None:
    """The exact (M, K) nearest to (m0, k0) with H_cl G_cl symmetric, or None.

    Parameters
    ----------
    system : System
        The plant.
    m0, k0 : DomainMatrix
        Rounded gains.

    Returns
    -------
    tuple of DomainMatrix or None
        None when no gains make H_cl G_cl symmetric (H G not symmetric).
    """
    rows, rhs = solvability_rows(system)
    n, l_dim, p, m = system.n, system.l, system.p, system.m
    x0 = [[v] for r in exact.rows_of(m0) for v in r] + [[v] for r in exact.rows_of(k0) for v in r]
    if not rows:
        return m0, k0
    out = project_affine(exact.matrix(rows), exact.matrix([[b] for b in rhs]), exact.matrix(x0))
    if out is None:
        return None
    flat = [r[0] for r in exact.rows_of(out)]
    mm = exact.matrix([flat[a * n:(a + 1) * n] for a in range(m)])
    kk = exact.matrix([flat[m * n + i * p:m * n + (i + 1) * p] for i in range(l_dim)])
    return mm, kk


def _float_solvable(system: System, m0: np.ndarray, k0: np.ndarray):
    rows, rhs = solvability_rows(system)
    if not rows:
        return m0, k0
    a = np.array([[float(x) for x in r] for r in rows])
    b = np.array([float(x) for x in rhs])
    x0 = np.concatenate([m0.ravel(), k0.ravel()])
    dx, *_ = np.linalg.lstsq(a, b - a @ x0, rcond=None)
    x = x0 + dx
    nm = system.m * system.n
    return x[:nm].reshape(system.m, system.n), x[nm:].reshape(system.l, system.p)


def direct_candidate(system: System, *, solvers=("CLARABEL", "SCS"), iterations: int = 40, starts=None) -> dict | None:
    """A float direct-route candidate (module docstring): the best (largest rate with a positive margin).

    Parameters
    ----------
    system : System
        The plant.
    solvers : sequence of str
        cvxpy solver names.
    iterations : int
        Alternation steps per start.
    starts : sequence of tuple, optional
        (M, L) starting gains (default: the outer search of the module docstring).

    Returns
    -------
    dict or None
        ``M, L, K, Pcl, nu, t`` (floats) and ``start``, or None when no start reached a positive margin.
    """
    mats = [system.num(k) for k in ("A", "B", "C", "G", "H", "effective_E")]
    A, B, C, G, H, E = mats
    n, l_dim, p = system.n, system.l, system.p
    if starts is None:
        sf = lmi.solve_state_feedback_lmi(A, B, G, H, E, solvers=solvers)
        ob = lmi.solve_observer_lmi(A, G, H, C, extended=True, solvers=solvers, eliminate_gain=False)
        m_base = sf.M if sf.M is not None else np.zeros((system.m, n))
        l_base = ob.L if ob.L is not None else np.zeros((n, p))
        starts = [(alpha * m_base, l_base) for alpha in SCALES]
    best = None
    for k_start, (m0, l0) in enumerate(starts):
        M, K = _float_solvable(system, np.asarray(m0, float), np.zeros((l_dim, p)))
        L = np.asarray(l0, float)
        nu, got = 0.0, None
        for step_no in range(iterations):
            note(f"direct route: start {k_start + 1} of {len(starts)}, alternation step {step_no + 1} of at most "
                 f"{iterations}")
            st = lmi.loop_storage_step(A, B, C, G, H, E, M, L, nu, solvers=solvers)
            if st.Pcl is None:
                break
            # the gain step's box must hold the current gains, or the point it should keep is cut off
            bound = max(1e3, 2 * max(np.linalg.norm(M), np.linalg.norm(L), np.linalg.norm(st.K)))
            if st.t > 1e-9:
                step = lmi.loop_gain_step(A, B, C, G, H, E, st.Pcl, margin=st.t / 2, bound=bound,
                                          solvers=solvers)
                if step.M is None or not np.isfinite(step.nu):
                    got = {"M": M, "L": L, "K": st.K, "Pcl": st.Pcl, "nu": nu, "t": st.t}
                    break
                cand = {"M": step.M, "L": step.L, "K": step.K, "Pcl": st.Pcl, "nu": step.nu, "t": st.t / 2}
                improved = got is None or step.nu > got["nu"] * (1 + 1e-3) + 1e-7
                got = cand if (got is None or step.nu > got["nu"]) else got
                if not improved:
                    break
                M, L, nu = step.M, step.L, 0.99 * step.nu
            else:                      # phase 1: raise the margin
                step = lmi.loop_gain_step(A, B, C, G, H, E, st.Pcl, nu=nu, bound=bound, solvers=solvers)
                if step.M is None or not (step.t > st.t + 1e-9):
                    break
                M, L = step.M, step.L
        if got is not None and got["nu"] > 0 and (best is None or got["nu"] > best["nu"]):
            best = {**got, "start": k_start}
    return best


def certify_direct(system: System, *, solvers=("CLARABEL", "SCS"), digits=DIGITS, starts=None,
                   iterations: int = 40) -> Certificate:
    """Synthesize and exactly verify a direct-route certificate of the loop (module docstring).

    Parameters
    ----------
    system : System
        The plant (inside Theorem 6's scope: D = 0, F admissible).
    solvers : sequence of str
        cvxpy solver names.
    digits : sequence of int
        Rounding grids, coarsest first.
    starts : sequence of tuple, optional
        (M, L) starting gains for :func:`direct_candidate`.
    iterations : int
        Alternation steps per start.

    Returns
    -------
    Certificate
        ``verified`` (route direct) or ``infeasible-numerical`` / ``unverified``.
    """
    t0 = time.perf_counter()
    with phase("direct route: searching gains and storage (alternating SDPs)"):
        cand = direct_candidate(system, solvers=solvers, starts=starts, iterations=iterations)
    prov = {"route": "direct", "search_seconds": round(time.perf_counter() - t0, 3)}
    if cand is None:
        return Certificate(design="closed-loop", status="infeasible-numerical", system=system, route="direct",
                           provenance={**prov, "why": "no start of the alternation reached a positive margin"})
    prov.update(float_rate=cand["nu"], float_margin=cand["t"], start=cand["start"])
    last = None
    sysd = system_matrices(system)
    for d in digits:
        gains = solvable_gains(system, round_matrix(cand["M"], d), round_matrix(cand["K"], d))
        if gains is None:
            break
        m, k = gains
        l_gain = round_matrix(cand["L"], d)
        a_cl, g_cl, h_cl = closed_loop_matrices(sysd, l_gain, k, m)
        pcl = projected_storage(g_cl, h_cl, round_matrix(cand["Pcl"], d))
        qcl = lyapunov_q(a_cl, pcl)
        cert = Certificate(design="closed-loop", status="verified", system=system, route="direct",
                           witness={"M": m, "L": l_gain, "K": k, "Pcl": pcl, "Qcl": qcl}, margins=margins_of(pcl, qcl),
                           provenance={**prov, "digits": d})
        last = cert.judged()
        if cert.verdict.holds:
            return cert
    if last is None:
        return Certificate(design="closed-loop", status="infeasible-numerical", system=system, route="direct",
                           provenance={**prov, "why": "H G is not symmetric: no gains solve G_cl^T Pcl = H_cl"})
    return last
