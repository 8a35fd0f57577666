"""The plant and the observer in the integrator's internal Lur'e form (13)/(14).

Internally every system is x' = A x - G w + B v, w in rho(z), z = H x + E v + F, with rho separable
piecewise linear (:mod:`workbench.model.mappings`).  An LCS (21) is the case rho = N(R_+^l; .) with
w = -w_lcs (paper (22)-(24)); a polyhedral sweeping process (16) with S(t) = {z : M z + N u + F >= 0}
is the LCS with G M^T, M H, N (Lemma 1).  Both come from the system's canonical form
(:mod:`certificates.canonical`): the file's E and F are folded into the polyhedron once, so every spelling
of one system runs the same numbers.  The observer (basic (17), extended (18)/(19), (42) with D) is
the same kind of system with A - L C, inputs v = (u, y), B_o = [B  L], H_o = H - K C, E_o = [E  K].
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..model.mappings import SeparableMap, complementarity, mapping_from_spec
from ..model.numbers import float_view
from ..model.systems import System

__all__ = ["LurePart", "mapping_of", "polyhedron_of", "plant_of", "observer_of"]


@dataclass
class LurePart:
    """x' = A x - G w + B v, z = H x + E v + F, w in rho(z) (float data for the numerics)."""

    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    H: np.ndarray
    E: np.ndarray
    F: np.ndarray
    rho: SeparableMap
    name: str = ""
    D: np.ndarray | None = None     # z = H x - D w + E v + F (paper (41)); impulse form adds D / h to M


def mapping_of(system: System) -> SeparableMap:
    """The separable map rho the integrator runs for a system: complementarity on the r rows of a polyhedral
    canonical map (the LCS included), else the ``[mapping]`` table's graphs.

    Parameters
    ----------
    system : System
        The system.

    Returns
    -------
    SeparableMap

    Raises
    ------
    InputError
        A lure system without a [mapping] table, or a bad one.
    """
    canon = system.canonical
    if canon.kind == "polyhedral":
        return SeparableMap(tuple(complementarity() for _ in range(canon.M.shape[0])))
    spec = dict(system.mapping)
    if not spec:
        raise InputError("a lure system needs a [mapping] table (kind = ...)", file=system.source, key="mapping")
    return mapping_from_spec(spec, system.l, source=system.source)


def polyhedron_of(system: System):
    """(M, N, F) of the canonical polyhedral map S(u) = {z : M z + N u + F >= 0} on z = H x, the file's E and F
    folded in (:mod:`certificates.canonical`), as floats; None when the canonical map is not polyhedral.

    Parameters
    ----------
    system : System
        The system.

    Returns
    -------
    tuple of numpy.ndarray or None
    """
    canon = system.canonical
    if canon.kind != "polyhedral":
        return None
    r = canon.M.shape[0]
    N = float_view(canon.N) if canon.N is not None else np.zeros((r, system.m))
    return float_view(canon.M), N, float_view(canon.F).reshape(-1)


def _reduced(system: System, M, H, G):
    """G M^T and M H, skipping the product when M = I (the LCS: the same floats as before the reduction)."""
    if system.canonical.is_complementarity():
        return G, H
    return G @ M.T, M @ H


def plant_of(system: System, rho: SeparableMap | None = None) -> LurePart:
    """The plant (13)/(21) in internal Lur'e form (for an LCS the sign of w flips, G does not).

    A polyhedral canonical map rho = N(S(u); .) (12), the LCS included, becomes complementarity on
    M H x + N u + F with G M^T (Lemma 1: N(S; z) = -M^T {mu >= 0 _|_ M z + N u + F}).  An explicit ``rho``
    replaces the system's map (separable, on z = H x - D w + E u + F).

    Parameters
    ----------
    system : System
        The plant.
    rho : SeparableMap, optional
        The map (default: the system's canonical map).

    Returns
    -------
    LurePart
    """
    poly = polyhedron_of(system) if rho is None else None
    if poly is not None:
        M, N, F = poly
        G, H = _reduced(system, M, system.num("H"), system.num("G"))
        return LurePart(system.num("A"), system.num("B"), G, H, N, F, mapping_of(system), "plant")
    return LurePart(system.num("A"), system.num("B"), system.num("G"), system.num("H"), system.num("E"),
                    system.num("F").reshape(-1), rho or mapping_of(system), "plant",
                    system.num("D") if system.D is not None else None)


def observer_of(system: System, L, K=None, rho: SeparableMap | None = None, *, use_D: bool = True) -> LurePart:
    """The observer (17) (K = 0), (18)/(19), or (42) when the system has D: inputs v = (u, y).

    Parameters
    ----------
    system : System
        The plant.
    L, K : array_like
        The gains (K None: 0).
    rho : SeparableMap, optional
        The map (default: the system's canonical map).
    use_D : bool
        False builds an observer that ignores D (a negative control for Remark 5).

    Returns
    -------
    LurePart
    """
    A, B, C = system.num("A"), system.num("B"), system.num("C")
    L = np.asarray(L, dtype=float).reshape(system.n, system.p)
    K = np.zeros((system.l, system.p)) if K is None else np.asarray(K, dtype=float).reshape(system.l, system.p)
    poly = polyhedron_of(system) if rho is None else None
    if poly is not None:           # z_hat = (H - KC) x_hat + K y in S(u): M (H - KC) x_hat + [N, M K] (u, y) + F >= 0
        M, N, F = poly
        G, HK = _reduced(system, M, system.num("H") - K @ C, system.num("G"))
        MK = K if system.canonical.is_complementarity() else M @ K
        return LurePart(A - L @ C, np.hstack([B, L]), G, HK, np.hstack([N, MK]), F, mapping_of(system), "observer")
    return LurePart(A - L @ C, np.hstack([B, L]), system.num("G"), system.num("H") - K @ C,
                    np.hstack([system.num("E"), K]), system.num("F").reshape(-1), rho or mapping_of(system),
                    "observer", system.num("D") if (system.D is not None and use_D) else None)
