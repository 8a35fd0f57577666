"""The certainty-equivalence loop as a plain system, for the integrator (paper (54), (55), (58), (59)).

In xi = (x, e), e = x - x_hat, u = M x_hat, the plant and its observer with gains L, K are one Lur'e
system / LCS with the matrices of :func:`certificates.control.closed_loop_matrices` (the E M terms of
(58) kept) and F_cl = (F, F), on the system's canonical data.
"""
from __future__ import annotations

from certificates import exact
from certificates.control import closed_loop_matrices

from .systems import System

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
    return {**{key: getattr(system, key) for key in ("A", "B", "C", "G", "H", "F")}, "E": system.effective_E}


def closed_loop_system(system: System, M, L, K=None, *, perturbed: bool = False, disturbance: bool = False) -> System:
    """The closed loop of the plant and its observer under u = M x_hat, in (x, e), as a plain system.

    On the canonical data (:mod:`certificates.canonical`).  A polyhedral map (the LCS included) is the LCS on
    its r rows, G' = G M_S^T, H' = M_S H, E' = N, F' = F, with the observer's K' = M_S K: the plant's rows
    M_S H x + N M x_hat + F >= 0 and the observer's M_S ((H - K C) x_hat + K y) + N M x_hat + F >= 0, so
    z = H' x + E' M x_hat + F and z_hat = (H' - K' C) x_hat + K' y + E' M x_hat + F, the matrices of
    :func:`certificates.control.closed_loop_matrices` on the reduced data (with E = 0 this is (54)/(59); with
    E != 0 it is the loop (58)).  A separable map runs on w and on w_hat (the ``[mapping]`` tables twice).
    The result is an internal system: G' need not have full column rank here (a triangle has r = 3 > n = 2
    rows), which the integrator does not need.

    Parameters
    ----------
    system : System
        The plant.
    M, L : array_like or DomainMatrix
        The feedback and observer gains.
    K : array_like or DomainMatrix, optional
        The extended observer's gain (0 by default).
    perturbed : bool
        Give the loop the exogenous input (d, v): a disturbance x' = ... + B_d d (the file's [disturbance] Bd;
        none without it) and measurement noise y = C x + v read by the observer.  In (x, e), e = x - x_hat:
        x' gets B_d d; e' = (A - L C) e - G (w - w_hat) + B_d d - L v; z_hat = (H - K C) x_hat + K (C x + v) + ...
        gets K v (M_S K v for a polyhedral map).  So B = [[B_d, 0], [B_d, -L]] and E = [[0, 0], [0, K']] on (d, v).
    disturbance : bool
        With ``perturbed``: include the d columns (the system's Bd); without, the input is v alone.

    Returns
    -------
    System
        States (x, e), 2 r (or 2 l) multipliers, F = (F, F).

    Raises
    ------
    InputError
        For D != 0 (the loop of (41) is outside Theorems 6-9 and is not simulated).
    """
    from ..errors import InputError

    m = exact.matrix(M) if isinstance(M, list) else M
    l_gain = exact.matrix(L) if isinstance(L, list) else L
    k = exact.zeros(system.l, system.p) if K is None else (exact.matrix(K) if isinstance(K, list) else K)
    canon = system.canonical
    if canon.D is not None:
        raise InputError("the loop u = M x_hat of a system with D != 0 (41) is outside Theorems 6-9; it is not "
                         "simulated", file=system.source, key="matrices.D")
    data = {key: getattr(system, key) for key in ("A", "B", "C", "G", "H")}
    mapping: dict = {}
    if canon.kind == "polyhedral":
        ms = canon.M
        data.update(G=system.G * ms.transpose(), H=ms * system.H, E=canon.N)
        k, f, form = ms * k, canon.F, "lcs"
    else:
        data["E"] = system.E
        f, form = system.F, system.form
        spec = dict(system.mapping)
        if spec:
            from .mappings import component_specs
            comps = [dict(c) for c in component_specs(spec, system.l, source=system.source)]
            mapping = {"component": comps + comps}
    a_cl, g_cl, h_cl = closed_loop_matrices(data, l_gain, k, m)
    n, n2, rows = system.n, 2 * system.n, g_cl.shape[1] // 2
    b, e = exact.zeros(n2, 1), exact.zeros(g_cl.shape[1], 1)
    if perturbed:                             # columns (d, v): the disturbance's first, when there is one
        p = system.p
        top_b, low_b = [exact.zeros(n, p)], [-l_gain]
        top_e, low_e = [exact.zeros(rows, p)], [k]
        if disturbance:
            q = system.Bd.shape[1]
            top_b, low_b = [system.Bd] + top_b, [system.Bd] + low_b
            top_e, low_e = [exact.zeros(rows, q)] + top_e, [exact.zeros(rows, q)] + low_e
        b, e = exact.blocks([top_b, low_b]), exact.blocks([top_e, low_e])
    return System(form=form, A=a_cl, G=g_cl, H=h_cl, C=exact.zeros(1, n2), B=b, E=e, F=exact.blocks([[f], [f]]),
                  name=f"closed loop of {system.name}", mapping=mapping, source=system.source)
