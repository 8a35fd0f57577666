"""The certainty-equivalence loop as a plain system, for the integrator (paper (54), (55), (58), (59)).

In xi = (x, e), e = x - x_hat, u = M x_hat, the plant and its observer with gains L, K are one Lur'e
system / LCS with the matrices of :func:`certificates.control.closed_loop_matrices` (the E M terms of
(58) kept) and F_cl = (F, F).
"""
from __future__ import annotations

from certificates import exact
from certificates.control import closed_loop_matrices

from .systems import System, system_from_arrays

__all__ = ["system_matrices", "closed_loop_system"]


def system_matrices(system: System) -> dict:
    """The exact matrices of a system, as the kernel's functions take them.

    Parameters
    ----------
    system : System
        The plant.

    Returns
    -------
    dict
        ``A, B, C, G, H, E, F`` as exact ``DomainMatrix`` objects.
    """
    return {key: getattr(system, key) for key in ("A", "B", "C", "G", "H", "E", "F")}


def closed_loop_system(system: System, M, L, K=None) -> System:
    """The closed loop of the plant and its observer under u = M x_hat, in (x, e), as a plain system.

    For an LCS z = H x + E M x_hat + F, z_hat = (H - KC) x_hat + K y + E M x_hat + F.  With E = 0 this is
    (54)/(59); with E != 0 it is the loop (58).

    Parameters
    ----------
    system : System
        The plant.
    M, L : array_like or DomainMatrix
        The feedback and observer gains.
    K : array_like or DomainMatrix, optional
        The extended observer's gain (0 by default).

    Returns
    -------
    System
        States (x, e), l' = 2 l multipliers, F = (F, F).
    """
    m = exact.matrix(M) if isinstance(M, list) else M
    l_gain = exact.matrix(L) if isinstance(L, list) else L
    k = exact.zeros(system.l, system.p) if K is None else (exact.matrix(K) if isinstance(K, list) else K)
    a_cl, g_cl, h_cl = closed_loop_matrices(system_matrices(system), l_gain, k, m)
    f2 = exact.rows_of(system.F) * 2
    rows = exact.rows_of
    return system_from_arrays(rows(a_cl), rows(g_cl), rows(h_cl), [[0] * (2 * system.n)],
                              F=[r[0] for r in f2], form=system.form, name=f"closed loop of {system.name}",
                              x0=None)
