"""The plant and the observer in the integrator's internal Lur'e form (13)/(14).

Internally every system is x' = A x - G w + B v, w in rho(z), z = H x + E v + F, with rho separable
piecewise linear (:mod:`workbench.model.mappings`).  An LCS (21) is the case rho = N(R_+^l; .) with
w = -w_lcs (paper (22)-(24)); a polyhedral sweeping process (16) with S(t) = {z : M z + N u + F >= 0}
is the LCS with G M^T, M H, N (Lemma 1).  The observer (basic (17), extended (18)/(19), (42) with D) is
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
    """The separable map rho of a system file's ``[mapping]`` table (complementarity for an LCS).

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
    if system.form == "lcs":
        return SeparableMap(tuple(complementarity() for _ in range(system.l)))
    spec = dict(system.mapping)
    if not spec:
        raise InputError("a lure system needs a [mapping] table (kind = ...)", file=system.source, key="mapping")
    if spec.get("kind") == "normal-cone":
        poly = polyhedron_of(system)
        return SeparableMap(tuple(complementarity() for _ in range(poly[0].shape[0])))
    return mapping_from_spec(spec, system.l, source=system.source)


def polyhedron_of(system: System):
    """(M, N, F) of a ``normal-cone`` mapping: rho = N(S(t); .), S(t) = {z : M z + N u + F >= 0} (12).

    Parameters
    ----------
    system : System
        A lure system.

    Returns
    -------
    tuple of numpy.ndarray or None
        None when the mapping is not a polyhedral normal cone.
    """
    spec = dict(system.mapping)
    if spec.get("kind") != "normal-cone" or system.form != "lure":
        return None
    from certificates.exact import MatrixShapeError
    from certificates.rationals import RationalParseError
    from certificates import exact as ex
    src = system.source

    def mat(key, shape, default=None):
        if key not in spec:
            if default is not None:
                return default
            raise InputError("missing (normal-cone needs M, and optionally N and F)", file=src, key=f"mapping.{key}")
        val = spec[key]
        if key == "F" and isinstance(val, list) and val and not isinstance(val[0], list):
            val = [[v] for v in val]
        try:
            m = ex.matrix(val)
        except (RationalParseError, MatrixShapeError, TypeError) as exc:
            raise InputError(str(exc), file=src, key=f"mapping.{key}") from None
        if shape[1] is not None and m.shape[1] != shape[1] or shape[0] is not None and m.shape[0] != shape[0]:
            raise InputError(f"shape {m.shape[0]}x{m.shape[1]} does not fit", file=src, key=f"mapping.{key}")
        return m

    M = mat("M", (None, system.l))
    r = M.shape[0]
    N = mat("N", (r, system.m), ex.zeros(r, system.m))
    F = mat("F", (r, 1), ex.zeros(r, 1))
    return float_view(M), float_view(N), float_view(F).reshape(-1)


def plant_of(system: System, rho: SeparableMap | None = None) -> LurePart:
    """The plant (13)/(21) in internal Lur'e form (for an LCS the sign of w flips, G does not).

    A polyhedral normal cone rho = N(S(t); .) (12) becomes complementarity on M H x + N u + F with G M^T
    (Lemma 1: N(S; z) = -M^T {mu >= 0 _|_ M z + N u + F}).

    Parameters
    ----------
    system : System
        The plant.
    rho : SeparableMap, optional
        The map (default: the system's).

    Returns
    -------
    LurePart
    """
    poly = polyhedron_of(system) if rho is None else None
    if poly is not None:
        M, N, F = poly
        comp = SeparableMap(tuple(complementarity() for _ in range(M.shape[0])))
        return LurePart(system.num("A"), system.num("B"), system.num("G") @ M.T, M @ system.num("H"), N, F, comp,
                        "plant")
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
        The map (default: the system's).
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
    if poly is not None:           # z_hat = (H - KC) x_hat + K y in S(t): M (H - KC) x_hat + [N, M K] (u, y) + F >= 0
        M, N, F = poly
        comp = SeparableMap(tuple(complementarity() for _ in range(M.shape[0])))
        return LurePart(A - L @ C, np.hstack([B, L]), system.num("G") @ M.T, M @ (system.num("H") - K @ C),
                        np.hstack([N, M @ K]), F, comp, "observer")
    return LurePart(A - L @ C, np.hstack([B, L]), system.num("G"), system.num("H") - K @ C,
                    np.hstack([system.num("E"), K]), system.num("F").reshape(-1), rho or mapping_of(system),
                    "observer", system.num("D") if (system.D is not None and use_D) else None)
