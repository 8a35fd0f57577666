"""The exact event-driven reference (the oracle of the integrator's accuracy tests and of the campaigns'
continuous bounds).  It shares no code with :mod:`workbench.simulation`: a wrong step, a wrong projection
or a wrong input timing in the integrator cannot reappear here.

System (the internal Lur'e form, written here again from the paper rather than imported):

    x' = A x - G w + B u,   z = H x + E u + F,   w in rho(z),   rho separable, each component a maximal
    monotone piecewise-linear graph made of Line pieces (w = a z + b on [z_lo, z_hi]) and Wall pieces
    (z = z0, w in [w_lo, w_hi]), built by the oracle's own reading of the ``[mapping]`` table
    (:mod:`workbench.oracle.reading`: the engine's map constructors are not used).

An LCS (21), x' = A x + G lam + B u, 0 <= lam _|_ z >= 0, is this with w = -lam and rho = N(R_+; .);
a polyhedral normal cone N(S(t); .) at z = H x + E u + F, S(t) = {z : M z + N u + F_S >= 0}, is complementarity
on M H x + (M E + N) u + M F + F_S with G M^T (Lemma 1).  On each piece [t_i, t_{i+1}) the input is
u = U xi with xi' = Ae xi (:meth:`~workbench.oracle.reading.OracleInput.exosystem`: xi = (sine pairs, tau, 1),
so affine pieces and sine terms alike), read by the oracle from the input's data.

A mode chooses one piece per component.  With S the slope components and V the vertical ones, the mode's
dynamics are linear: w_S = a_S z_S + b_S, and z_V = z0_V for all time in the mode, so
H_V x' + E_V u' = 0 fixes w_V = (H_V G_V)^-1 (H_V (A1 x + c1(u)) + E_V u') with A1 = A - G_S diag(a_S) H_S and
c1(u) = B u - G_S (diag(a_S)(E_S u + F_S) + b_S); then x' = Pi (A1 x + c1(u)) - G_V (H_V G_V)^-1 E_V u' with
Pi = I - G_V (H_V G_V)^-1 H_V.  (H_V G_V must be invertible: true when H G is positive definite, as for every
strictly passive triple, G^T P = H.)  With u = U xi (u' = U Ae xi) the mode is the linear system in
X = (x, xi), solved exactly: X(tau) = expm(Aaug tau) X(0).

Events: a slope component's z leaves [z_lo, z_hi], or a vertical component's w leaves [w_lo, w_hi].  Each is an
affine function of X(tau); its crossings are bracketed on a grid fine enough for the mode's time scale and
located by Brent's method to 1e-13 in tau, its values inside a grid cell from the cell's Taylor polynomial
(:func:`_on_cell`, to below roundoff).  A constraint that leaves its bound and comes back between two grid points
(a shallow dip: the z of a released component, FINDINGS 26) is found in the cells where its derivative changes
sign towards the bound (:func:`_dip`).  At an event (and at every piece start) the next mode is decided
by the one-step problem of a tiny implicit Euler step (h = 1e-9 of the time scale), solved by the oracle's own
enumeration; a mode must also be valid at once (every constraint satisfied, or on its boundary and moving
inward).  At an input jump (and at t = 0) the state jumps by the projection x+ = x- - G p with
p in N(dom rho; z+), z+ = H x+ + E u(t+) + F (paper (10)-(11)), found by enumeration of the active faces of
dom rho.

Observer and loop: :func:`observer_data` stacks the plant and the observer (18)/(19) into one Lur'e system in
(x, x_hat) with 2l multipliers (y = C x is internal, so the observer's jump uses y(t+), as Lemma 6 requires);
:func:`loop_data` the certainty-equivalence loop u = M x_hat.

Limits: few multiplier components (the enumeration is exponential), D = 0, and no accumulation of events
(a Zeno trajectory raises :class:`OracleError` after ``max_events``).
"""
from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from ..blas import single_blas_thread
from .reading import Line, OracleInput, graph_of_pieces, graph_of_table, graphs_of_table

__all__ = ["LureData", "ExactTrajectory", "OracleError", "exact_trajectory", "lure_data", "observer_data",
           "loop_data", "EVENT_TOL"]

# the most piece combinations the enumerations try (the one-step problem enumerates every one, as one batched
# solve of combinations x (n + l)^2 numbers; the modes those of the pieces holding z, _pieces_holding_z): beyond these (e.g. an observer of l = 11
# complementarity pairs, 2^22 combinations) the oracle declines rather than run for hours or take gigabytes
MAX_COMBINATIONS = 65536
MAX_BATCH_ENTRIES = 30_000_000
EVENT_TOL = 1e-13          # events located to this (absolute, in time), and constraint slack
_FEAS = 1e-10              # relative slack of the mode and jump enumerations
SERIES_RHO = 0.5           # a cell's ||Aaug||_1 (b - a) up to which X(tau) on it is its Taylor polynomial
SERIES_REL = 1e-17         # the polynomial's truncation bound, relative to ||c|| ||X(a)|| (below roundoff)


class OracleError(RuntimeError):
    """The oracle cannot integrate this case (singular H_V G_V, no consistent mode, Zeno, too many pairs)."""


@dataclass
class LureData:
    """x' = A x - G w + B u, z = H x + E u + F, w in rho(z) componentwise (float data)."""
    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    H: np.ndarray
    E: np.ndarray
    F: np.ndarray
    graphs: tuple

    @property
    def n(self) -> int:
        """States."""
        return self.A.shape[0]

    @property
    def l(self) -> int:  # noqa: E743
        """Multiplier components."""
        return self.G.shape[1]


def _f(m) -> np.ndarray:
    from certificates import exact
    return np.array([[float(v) for v in row] for row in exact.rows_of(m)], dtype=float)


def _polyhedron(system):
    spec = dict(system.mapping)
    if system.form != "lure" or spec.get("kind") != "normal-cone":
        return None
    from ..model.numbers import exact_number
    from certificates import parse_rational

    def mat(key, rows, cols, default):
        if key not in spec:
            return default
        val = spec[key]
        if key == "F" and val and not isinstance(val[0], list):
            val = [[v] for v in val]
        return np.array([[float(parse_rational(exact_number(v))) for v in r] for r in val], dtype=float)

    M = mat("M", None, None, None)
    r = M.shape[0]
    N = mat("N", r, system.m, np.zeros((r, system.m)))
    Fm = mat("F", r, 1, np.zeros((r, 1))).reshape(-1)
    return M, N, Fm


def _system_map(rho):
    """None for a polyhedral ``[mapping]`` table (``normal-cone``, a matrix M): that map is the system's own, read
    by :func:`_polyhedron`; any other map as given."""
    return None if isinstance(rho, dict) and rho.get("kind") == "normal-cone" else rho


def _graphs_of(system, rho):
    """The oracle's own pieces of the map (:mod:`workbench.oracle.reading`): from a ``[mapping]`` table (the
    campaigns pass the table they drew), from each engine graph's table, or, for a graph built without one (a
    negative control's), from its pieces read as data."""
    from ..model.mappings import mapping_parameters

    if isinstance(rho, dict):
        return graphs_of_table(rho, system.l)
    if rho is not None:
        out = []
        for g in rho.graphs:
            if g.spec is not None:
                out.append(graph_of_table(*mapping_parameters(g.spec)))
            else:
                out.append(graph_of_pieces(g.pieces))
        return tuple(out)
    if system.form == "lcs":
        return tuple(graph_of_table("complementarity", {}) for _ in range(system.l))
    return graphs_of_table(dict(system.mapping), system.l, source=system.source)


def lure_data(system, rho=None) -> LureData:
    """The plant in the internal Lur'e form (module docstring), from the exact data.

    Parameters
    ----------
    system : workbench.System
        The plant (D = 0).
    rho : SeparableMap, optional
        The map (default: the system's).

    Returns
    -------
    LureData

    Raises
    ------
    OracleError
        For D != 0.
    """
    rho = _system_map(rho)
    if system.D is not None and np.any(_f(system.D)):
        raise OracleError("the oracle does not model D != 0")
    A, B, G, H, E, F = (_f(getattr(system, k)) for k in ("A", "B", "G", "H", "E", "F"))
    F = F.reshape(-1)
    poly = _polyhedron(system) if rho is None else None
    if poly is not None:    # z = H x + E u + F in S = {M z + N u + Fm >= 0}: the file's E and F enter through M
        M, N, Fm = poly
        return LureData(A, B, G @ M.T, M @ H, M @ E + N, M @ F + Fm,
                        tuple(graph_of_table("complementarity", {}) for _ in range(M.shape[0])))
    return LureData(A, B, G, H, E, F, _graphs_of(system, rho))


def observer_data(system, L, K=None, rho=None,
                  observer_rho=None) -> LureData:
    """Plant and observer (18)/(19) stacked in (x, x_hat): x_hat' = (A - LC) x_hat - G w_hat + B u + L C x,
    z_hat = (H - KC) x_hat + K C x + E u + F (and the polyhedral case through M as in :func:`lure_data`).

    Parameters
    ----------
    system : workbench.System
        The plant.
    L, K : array_like
        The observer's gains (K None: 0).
    rho : SeparableMap, optional
        The map.
    observer_rho : SeparableMap, optional
        The observer's map when it differs from the plant's (a negative control's).

    Returns
    -------
    LureData
        2n states, 2l' multipliers (plant's first).
    """
    rho = _system_map(rho)
    p = lure_data(system, rho)
    ograph = p.graphs if observer_rho is None else _graphs_of(system, observer_rho)
    n = system.n
    C = _f(system.C)
    Lf = np.array([[float(Fraction(v)) for v in row] for row in L], dtype=float).reshape(n, -1)
    Kf = (np.zeros((system.l, C.shape[0])) if K is None else
          np.array([[float(Fraction(v)) for v in row] for row in K], dtype=float).reshape(system.l, -1))
    poly = _polyhedron(system) if rho is None else None
    H0, G0 = _f(system.H), _f(system.G)
    if poly is not None:
        M = poly[0]
        Ho, KCo = M @ (H0 - Kf @ C), M @ (Kf @ C)
    else:
        Ho, KCo = H0 - Kf @ C, Kf @ C
    Z = np.zeros((n, n))
    A = np.block([[p.A, Z], [Lf @ C, p.A - Lf @ C]])
    G = np.block([[p.G, np.zeros_like(p.G)], [np.zeros_like(p.G), p.G]])
    H = np.block([[p.H, np.zeros_like(p.H)], [KCo, Ho]])
    return LureData(A, np.vstack([p.B, p.B]), G, H, np.vstack([p.E, p.E]), np.concatenate([p.F, p.F]),
                    p.graphs + ograph)


def loop_data(system, M, L, K=None, rho=None) -> LureData:
    """The certainty-equivalence loop u = M x_hat in (x, x_hat): the stacked plant and observer with the input
    fed back (no exogenous input left: B = 0, one zero input column).

    Parameters
    ----------
    system : workbench.System
        The plant.
    M, L, K : array_like
        Feedback and observer gains.
    rho : SeparableMap, optional
        The map.

    Returns
    -------
    LureData
    """
    d = observer_data(system, L, K, rho)
    n = system.n
    Mf = np.array([[float(Fraction(v)) for v in row] for row in M], dtype=float).reshape(system.m, n)
    fb = np.hstack([np.zeros((system.m, n)), Mf])             # u = [0, M] (x, x_hat)
    A = d.A + d.B @ fb
    H = d.H + d.E @ fb
    return LureData(A, np.zeros((2 * n, 1)), d.G, H, np.zeros((d.H.shape[0], 1)), d.F, d.graphs)


# ----------------------------------------------------------------------------------------------------------
# modes

def _piece_kind(pc) -> str:
    return "slope" if isinstance(pc, Line) else "vertical"


@dataclass
class _Mode:
    """The linear dynamics of one mode on one input piece, X = (x, xi) with xi the input's exosystem state
    (sine pairs, tau, 1; :meth:`OracleInput.exosystem`), and its constraints as rows c of X."""
    combo: tuple
    Aaug: np.ndarray
    cons: list            # (row c, lower, upper): lower <= c^T X <= upper
    wrow: np.ndarray      # rows giving w (l x (n + len(xi))) as functions of X


def _mode(d: LureData, combo: tuple, Ae: np.ndarray, U: np.ndarray) -> _Mode:
    """Mode ``combo`` with the input u = U xi, xi' = Ae xi (so u' = U Ae xi; module docstring's formulas with
    u0 + s tau replaced by U xi and s by U Ae xi)."""
    n, l_dim = d.n, d.l
    ne = Ae.shape[0]
    one = np.zeros(ne)
    one[-1] = 1.0                               # the exosystem's constant component
    pcs = [d.graphs[i][k] for i, k in enumerate(combo)]
    S = [i for i, pc in enumerate(pcs) if isinstance(pc, Line)]
    V = [i for i, pc in enumerate(pcs) if not isinstance(pc, Line)]
    a = np.array([pcs[i].a for i in S]); b = np.array([pcs[i].b for i in S])
    GS, GV, HS, HV = d.G[:, S], d.G[:, V], d.H[S], d.H[V]
    ES, EV, FS = d.E[S], d.E[V], d.F[S]
    A1 = d.A - GS @ (a[:, None] * HS)
    # c1(u) = B u - GS (a (ES u + FS) + b) = C1 u + c10, as rows of xi: C1 U + c10 one^T
    C1 = d.B - GS @ (a[:, None] * ES)
    c10 = -GS @ (a * FS + b)
    Cxi = C1 @ U + np.outer(c10, one)
    UAe = U @ Ae                                # u' as rows of xi
    if V:
        HG = HV @ GV
        if abs(np.linalg.det(HG)) < 1e-12 * max(1.0, np.max(np.abs(HG))) ** len(V):
            raise OracleError(f"H_V G_V is singular for the vertical components {V}")
        R = np.linalg.solve(HG, np.eye(len(V)))
        Pi = np.eye(n) - GV @ R @ HV
    else:
        R = np.zeros((0, 0)); Pi = np.eye(n)
    Aaug = np.zeros((n + ne, n + ne))
    Aaug[:n, :n] = Pi @ A1
    Aaug[:n, n:] = Pi @ Cxi - (GV @ R @ (EV @ UAe) if V else 0.0)
    Aaug[n:, n:] = Ae
    zrow = _z_rows(d, U, ne)
    wrow = np.zeros((l_dim, n + ne))
    for j, i in enumerate(S):
        wrow[i] = a[j] * zrow[i]
        wrow[i, n:] += b[j] * one
    if V:
        # w_V = R (H_V (A1 x + C1 u + c10) + E_V u')
        base = np.zeros((len(V), n + ne))
        base[:, :n] = HV @ A1
        base[:, n:] = HV @ Cxi + EV @ UAe
        wv = R @ base
        for j, i in enumerate(V):
            wrow[i] = wv[j]
    cons = []
    for i, pc in enumerate(pcs):
        if isinstance(pc, Line):
            cons.append((zrow[i], pc.z_lo, pc.z_hi))
        else:     # on a vertical piece z stays at z0 (the mode's dynamics keep it) and w must stay in range
            cons.append((zrow[i], pc.z0, pc.z0))
            cons.append((wrow[i], pc.w_lo, pc.w_hi))
    return _Mode(combo, Aaug, cons, wrow)


def _z_rows(d: LureData, U: np.ndarray, ne: int) -> np.ndarray:
    """z as rows of X = (x, xi): z_i = H_i x + E_i U xi + F_i, xi's last component the constant 1 (l x (n + ne));
    the same in every mode."""
    one = np.zeros(ne)
    one[-1] = 1.0
    return np.hstack([d.H, d.E @ U + np.outer(d.F, one)])


def _valid(mode: _Mode, X: np.ndarray, scale: float) -> bool:
    """Every constraint holds at X, and a constraint on its boundary does not leave at once (first derivative,
    then second when the first vanishes).  Each test's tolerance is _FEAS times the size of the terms that make
    the value (|c| |X|, |c| |Aaug| |X|, ...), so that a derivative that vanishes by cancellation of large terms
    is read as zero."""
    aA, aX = np.abs(mode.Aaug), np.abs(X)
    dX = mode.Aaug @ X
    ddX = mode.Aaug @ dX
    s1, s2 = aA @ aX, aA @ (aA @ aX)
    for c, lo, hi in mode.cons:
        ac = np.abs(c)
        g, dg, ddg = float(c @ X), float(c @ dX), float(c @ ddX)
        t0, t1, t2 = (_FEAS * (1.0 + float(ac @ v)) for v in (aX, s1, s2))
        for bound, sign in ((lo, 1.0), (hi, -1.0)):
            if not np.isfinite(bound):
                continue
            slack = sign * (g - bound)
            if slack < -t0:
                return False
            if slack <= t0:
                rate = sign * dg
                if rate < -t1:
                    return False
                if abs(rate) <= t1 and sign * ddg < -t2:
                    return False
    return True


@dataclass
class _StepProblem:
    """The parts of the one-step problem of :func:`_small_step_combo` that depend on the system and h only (not
    on x, u): the combinations, the stacked matrices of the batched solve, each combination's bounds, and per
    piece what its right-hand side needs from u."""
    combos: list
    idx: np.ndarray
    mats: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    on_w: np.ndarray
    pieces: list          # per piece: (component i, the piece)


def _step_problem(d: LureData, h: float) -> _StepProblem:
    """The x- and u-independent parts of one implicit Euler step of length h (:func:`_small_step_combo`)."""
    n, l_dim = d.n, d.l
    top = np.hstack([np.eye(n) - h * d.A, h * d.G])
    rows, lo, hi, on_w, first, pieces = [], [], [], [], [], []     # per piece, all components' pieces in one list
    for i, g in enumerate(d.graphs):
        first.append(len(rows))
        for pc in g:
            row = np.zeros(n + l_dim)
            if isinstance(pc, Line):        # w_i - a H_i x1 = a (E_i u + F_i) + b
                row[n + i] = 1.0
                row[:n] = -pc.a * d.H[i]
                lo.append(pc.z_lo), hi.append(pc.z_hi), on_w.append(False)
            else:                            # H_i x1 = z0 - E_i u - F_i
                row[:n] = d.H[i]
                lo.append(pc.w_lo), hi.append(pc.w_hi), on_w.append(True)
            rows.append(row)
            pieces.append((i, pc))
    combos = list(itertools.product(*(range(len(g)) for g in d.graphs)))
    idx = np.array(combos, dtype=np.intp).reshape(len(combos), l_dim) + np.array(first, dtype=np.intp)
    rows = np.array(rows).reshape(-1, n + l_dim)
    mats = np.empty((len(combos), n + l_dim, n + l_dim))
    mats[:, :n] = top
    mats[:, n:] = rows[idx]
    return _StepProblem(combos, idx, mats, np.array(lo, float)[idx], np.array(hi, float)[idx],
                        np.array(on_w, bool)[idx], pieces)


def _small_step_combo(d: LureData, x: np.ndarray, u: np.ndarray, h: float, scale: float,
                      problem: _StepProblem | None = None):
    """The pieces active in the solution of one implicit Euler step of length h (the oracle's own enumeration):
    x1 = x + h (A x1 - G w + B u), w in rho(H x1 + E u + F).  Each component's row of the linear system and its
    feasibility test are built once per piece; a piece combination stacks its rows, every combination is solved
    in one batched solve and tested at once (the least violation wins, the first in product order on ties).
    ``problem``: :func:`_step_problem` of (d, h), built here when not given (a trajectory builds it once)."""
    n, l_dim = d.n, d.l
    pb = _step_problem(d, h) if problem is None else problem
    combos, idx, mats = pb.combos, pb.idx, pb.mats
    rhs_top = x + h * d.B @ u
    rhs = np.array([pc.a * (d.E[i] @ u + d.F[i]) + pc.b if isinstance(pc, Line) else pc.z0 - d.E[i] @ u - d.F[i]
                    for i, pc in pb.pieces], dtype=float)
    rhss = np.empty((len(combos), n + l_dim))
    rhss[:, :n] = rhs_top
    rhss[:, n:] = rhs[idx]
    try:                                 # every combination in one batched solve
        sols = np.linalg.solve(mats, rhss[:, :, None])[:, :, 0]
    except np.linalg.LinAlgError:        # some combination is singular: one by one, skipping those (NaN rows)
        sols = np.full((len(combos), n + l_dim), np.nan)
        for j, (Mtx, b) in enumerate(zip(mats, rhss)):
            try:
                sols[j] = np.linalg.solve(Mtx, b)
            except np.linalg.LinAlgError:
                pass
    with np.errstate(invalid="ignore"):
        size = np.max(np.abs(sols), axis=1)
        usable = np.all(np.isfinite(sols), axis=1) & ~(size > 1e12 * scale)
    sols_ok = np.where(usable[:, None], sols, 0.0)
    # z row by row, as one product per combination was before: a batched product may round differently, and a
    # changed rounding could change a tie and the campaigns' examples' verdicts (E u, the same in every
    # combination, is computed once: the same sum (H x1 + E u) + F, term for term)
    eu = d.E @ u
    z = np.array([d.H @ s[:n] + eu + d.F for s in sols_ok]).reshape(len(combos), l_dim)
    lo_c, hi_c, w_c = pb.lo, pb.hi, pb.on_w
    v = np.where(w_c, sols_ok[:, n:], z)
    below = np.where(np.isfinite(lo_c), lo_c - v, 0.0)
    above = np.where(np.isfinite(hi_c), v - hi_c, 0.0)
    worst = np.maximum(0.0, np.maximum(below, above).max(axis=1, initial=0.0))
    feasible = usable & (worst <= _FEAS * (scale + size))
    if not feasible.any():
        return None
    j = int(np.argmin(np.where(feasible, worst, np.inf)))
    return combos[j], sols[j, :n]


def _pieces_holding_z(d: LureData, X: np.ndarray, U: np.ndarray, ne: int) -> list[list[int]]:
    """Per component, the pieces whose own z-constraint holds at X: z_i in [z_lo, z_hi] for a slope, z_i = z0 for
    a vertical piece.  That test does not depend on the other components' pieces (z = H x + E u + F is the same
    in every mode), so a combination with a piece failing it is not valid, whatever the rest: :func:`_valid`
    rejects it on that very constraint.  The filter's slack is twice :func:`_valid`'s, so that a rounding
    difference can only keep a piece, never drop one; :func:`_valid` stays the judge of what is kept.  This turns
    the enumeration of every combination (3^8 for four relays in plant and observer) into that of the few
    combinations at X."""
    zrow = _z_rows(d, U, ne)
    g, t0 = zrow @ X, 2 * _FEAS * (1.0 + np.abs(zrow) @ np.abs(X))
    keep = []
    for i, graph in enumerate(d.graphs):
        ok = []
        for k, pc in enumerate(graph):
            lo, hi = (pc.z_lo, pc.z_hi) if isinstance(pc, Line) else (pc.z0, pc.z0)
            if not (np.isfinite(lo) and g[i] - lo < -t0[i]) and not (np.isfinite(hi) and hi - g[i] < -t0[i]):
                ok.append(k)
        keep.append(ok)
    return keep


def _choose_mode(d: LureData, x: np.ndarray, xi: np.ndarray, Ae: np.ndarray, U: np.ndarray, tscale: float,
                 scale: float, modes: dict | None = None, problems: dict | None = None) -> _Mode:
    """The mode the solution takes from x: the one combination whose pieces hold z at x when it is the only one
    and its mode is valid (the solution's mode at x is among those combinations, :func:`_pieces_holding_z`);
    else the small implicit step's pieces when that mode is valid at x, else the valid mode whose velocity is
    nearest the small step's.  The first rule picks what the other two would (the small step's pieces, when
    valid, are that one combination; when not, it is the only valid candidate) without the small step, at
    about half the calls of theorem5's trajectories; where the small step's pieces are a combination with
    singular H_V G_V that does not hold z at x, it gives the mode where they raised.  ``modes`` caches the modes
    of one input piece (a mode depends on its pieces, Ae and U only; a combination with singular H_V G_V keeps
    its error), ``problems`` the small step's :func:`_step_problem` by step length (it depends on d and h
    only)."""
    modes = {} if modes is None else modes
    problems = {} if problems is None else problems

    def mode_of(combo):
        if combo not in modes:
            try:
                modes[combo] = _mode(d, combo, Ae, U)
            except OracleError as exc:
                modes[combo] = exc
        return modes[combo]

    X = np.concatenate([x, xi])
    holding = _pieces_holding_z(d, X, U, Ae.shape[0])
    if all(len(ks) == 1 for ks in holding):
        # one combination holds its z-constraints at X: when its mode is valid it is the only consistent one
        # (every valid combination is among those held, _pieces_holding_z), so whatever the small step's guess,
        # the rules below return it: the guess valid is this mode, the guess invalid leaves it the only candidate
        only = mode_of(tuple(ks[0] for ks in holding))
        if not isinstance(only, OracleError) and _valid(only, X, scale):
            return only
    h = 1e-9 * tscale
    if h not in problems:
        problems[h] = _step_problem(d, h)
    guess = _small_step_combo(d, x, U @ (xi + h * (Ae @ xi)), h, scale, problems[h])
    tried = set()
    if guess is not None:
        m = mode_of(guess[0])
        if isinstance(m, OracleError):
            raise m
        tried.add(guess[0])
        if _valid(m, X, scale):
            return m
    candidates = []
    for combo in itertools.product(*holding):
        if combo in tried:
            continue
        m = mode_of(combo)
        if not isinstance(m, OracleError) and _valid(m, X, scale):
            candidates.append(m)
    if not candidates:
        raise OracleError(f"no consistent mode at x = {x.tolist()}")
    if guess is None or len(candidates) == 1:
        return candidates[0]
    v_step = (guess[1] - x) / h
    return min(candidates, key=lambda m: float(np.linalg.norm(m.Aaug[:d.n] @ X - v_step)))


def _jump(d: LureData, x: np.ndarray, u: np.ndarray, scale: float):
    """x+ = x - G p, p in N(dom rho; z+), z+ = H x+ + E u + F: the projection (10)-(11), by enumeration of the
    faces of dom rho (each component: interior, its lower end, its upper end)."""
    z = d.H @ x + d.E @ u + d.F
    doms = []
    for g in d.graphs:
        los = [pc.z_lo if isinstance(pc, Line) else pc.z0 for pc in g]
        his = [pc.z_hi if isinstance(pc, Line) else pc.z0 for pc in g]
        doms.append((min(los), max(his)))
    tol = _FEAS * (scale + float(np.max(np.abs(z))) if z.size else scale)
    if all(lo - tol <= zi <= hi + tol for zi, (lo, hi) in zip(z, doms)):
        return x, np.zeros(d.l)
    l_dim, n = d.l, d.n
    for faces in itertools.product(*(("in", "lo", "hi") for _ in range(l_dim))):
        act = [i for i, f in enumerate(faces) if f != "in"]
        if any((faces[i] == "lo" and not np.isfinite(doms[i][0])) or (faces[i] == "hi" and not np.isfinite(doms[i][1]))
               for i in act):
            continue
        p = np.zeros(l_dim)
        if act:
            Ga, Ha = d.G[:, act], d.H[act]
            target = np.array([doms[i][0] if faces[i] == "lo" else doms[i][1] for i in act])
            # H_a (x - G_a p_a) + E_a u + F_a = target
            try:
                pa = np.linalg.solve(Ha @ Ga, Ha @ x + d.E[act] @ u + d.F[act] - target)
            except np.linalg.LinAlgError:
                continue
            p[act] = pa
        xp = x - d.G @ p
        zp = d.H @ xp + d.E @ u + d.F
        ok = True
        for i, f in enumerate(faces):
            lo, hi = doms[i]
            if f == "in" and not (lo - tol <= zp[i] <= hi + tol):
                ok = False
            if f == "lo" and p[i] > tol:          # N([lo, .]; lo) = (-inf, 0]
                ok = False
            if f == "hi" and p[i] < -tol:
                ok = False
        if ok:
            return xp, p
    raise OracleError(f"no projection found at x = {x.tolist()}")


# ----------------------------------------------------------------------------------------------------------
# the trajectory

@dataclass
class _Segment:
    start: Fraction       # exact start of the input piece
    tau0: float           # offset of the segment in the piece
    tau1: float
    Aaug: np.ndarray
    X0: np.ndarray        # X at tau0
    combo: tuple


@dataclass
class ExactTrajectory:
    """The exact solution: segments of constant mode (x(t) = expm(Aaug (tau - tau0)) X0 on each), the jumps
    (t, x(t-), x(t+)), and the events (t, old mode, new mode)."""
    data: LureData
    segments: list
    jumps: list = field(default_factory=list)
    events: list = field(default_factory=list)
    t_end: Fraction = Fraction(0)

    def _segment(self, t: Fraction) -> _Segment:
        keys = self.__dict__.get("_keys")
        if keys is None or len(keys) != len(self.segments):
            keys = self.__dict__["_keys"] = [(s.start, s.tau0) for s in self.segments]
        i = bisect.bisect_right(keys, (t, float("inf"))) - 1
        # the last segment of the piece containing t that starts at or before t's offset
        while i > 0 and float(t - self.segments[i].start) < self.segments[i].tau0 - EVENT_TOL:
            i -= 1
        return self.segments[max(i, 0)]

    def state(self, t, side: str = "-") -> np.ndarray:
        """x(t-) (``side="-"``) or x(t+) at an exact time.

        Parameters
        ----------
        t : rational
            The time.
        side : {"-", "+"}
            Before or after a jump at t.

        Returns
        -------
        numpy.ndarray
        """
        t = Fraction(t)
        if side == "+":
            for tj, _, xp in self.jumps:
                if tj == t:
                    return xp.copy()
        if side == "-":
            for tj, xm, _ in self.jumps:
                if tj == t:
                    return xm.copy()
        seg = self._segment(t)
        tau = float(t - seg.start)
        X = scipy.linalg.expm(seg.Aaug * (tau - seg.tau0)) @ seg.X0
        return X[:self.data.n]

    @single_blas_thread
    def on_rows(self, traj) -> np.ndarray:
        """The exact states at a simulated trajectory's rows (x(t-) on step rows, x(t+) on post-jump rows).

        Rows are walked in time order beside the segments: each row's piece is found by exact integer
        comparison of its time (``t_int / denom``) with the pieces' starts, its offset in the piece is one
        correctly rounded division, and inside a segment the state advances from the previous row by
        expm(Aaug d) for the gap d, computed once per segment and gap (uniform rows: one exponential per
        segment), so a row costs a matrix-vector product.

        Parameters
        ----------
        traj : workbench.simulation.Trajectory
            Rows with exact times (``t_int``, ``denom``) and post-jump flags.

        Returns
        -------
        numpy.ndarray
        """
        n, D = self.data.n, int(traj.denom)
        ints = [int(t) for t in traj.t_int]
        post = np.asarray(traj.post_jump, bool)
        jumps = {}
        for tj, xm, xp in self.jumps:
            if (tj.numerator * D) % tj.denominator == 0:
                jumps[tj.numerator * D // tj.denominator] = (xm, xp)
        segs = self.segments
        # per segment, its piece's start as integers (Fraction's numerator and denominator are properties: read
        # once here, not per row) and its tau0
        starts = [(s.start.numerator, s.start.denominator) for s in segs]
        tau0s = [s.tau0 for s in segs]

        def offset(j: int, ti: int) -> float:
            """float(t - start of segment j's piece) for t = ti / D: one correctly rounded integer division."""
            sn, sd = starts[j]
            return (ti * sd - sn * D) / (D * sd)

        out = np.empty((len(ints), n))
        i = 0                                  # the current segment
        cache: dict = {}
        last = {}                              # segment index -> (tau, X) of its last evaluated row
        nseg = len(segs)
        for k, (ti, pk) in enumerate(zip(ints, post)):
            jump = jumps.get(ti)
            if jump is not None:
                out[k] = jump[1] if pk else jump[0]
                continue
            # advance to the last segment whose piece starts at or before t and whose tau0 <= tau (+ tolerance)
            while i + 1 < nseg:
                sn, sd = starts[i + 1]
                if sn * D > ti * sd or offset(i + 1, ti) < tau0s[i + 1] - EVENT_TOL:
                    break
                i += 1
            tau = offset(i, ti)
            while i > 0 and tau < tau0s[i] - EVENT_TOL and starts[i - 1] == starts[i]:
                i -= 1
            seg = segs[i]
            t_prev, X_prev = last.get(i, (seg.tau0, seg.X0))
            d = tau - t_prev
            if d < 0:                           # out of order (should not happen): from the segment's start
                t_prev, X_prev, d = seg.tau0, seg.X0, tau - seg.tau0
            key = (i, d)
            E = cache.get(key)
            if E is None:
                E = cache[key] = scipy.linalg.expm(seg.Aaug * d)
            X = E @ X_prev
            last[i] = (tau, X)
            out[k] = X[:n]
        return out

    @single_blas_thread
    def sample(self, per_segment: int = 8):
        """Times (floats) and states on every segment (its ends and ``per_segment`` interior points).

        Parameters
        ----------
        per_segment : int
            Interior points per segment.

        Returns
        -------
        tuple of numpy.ndarray
        """
        ts, xs = [], []
        for seg in self.segments:
            length = seg.tau1 - seg.tau0
            step = length / (per_segment + 1)
            E = scipy.linalg.expm(seg.Aaug * step)
            X = seg.X0
            for j in range(per_segment + 2):
                if j:
                    X = E @ X
                ts.append(float(seg.start) + seg.tau0 + j * step)
                xs.append(X[:self.data.n])
        return np.array(ts), np.array(xs)


def _crossing(mode: _Mode, X0: np.ndarray, length: float, scale: float):
    """The first tau in (0, length] where a constraint of the mode is violated, or None: the closed form
    X(j dt) = expm(Aaug dt)^j X0 on a grid fine for the mode's time scale (the powers by doubling, every
    constraint at every grid point at once), the first violated cell then located by :func:`_locate`."""
    if length <= 0:
        return None
    # the spectral norm as numpy.linalg.norm(., 2) computes it (the largest singular value), without its wrapping
    norm = float(np.linalg.svd(mode.Aaug[:-2, :-2], compute_uv=False).max()) if mode.Aaug.shape[0] > 2 else 0.0
    k = int(min(4096, max(32, math.ceil(8 * norm * length))))
    dt = length / k
    E = scipy.linalg.expm(mode.Aaug * dt)
    Xs = np.empty((k + 1, X0.size))
    Xs[0] = X0
    done, P = 1, E                         # Xs[:done] known; P = E^done
    while done <= k:
        m = min(done, k + 1 - done)
        Xs[done:done + m] = Xs[:m] @ P.T
        done += m
        P = P @ P
    C = np.array([c for c, _, _ in mode.cons])
    lo = np.array([lo for _, lo, _ in mode.cons])
    hi = np.array([hi for _, _, hi in mode.cons])
    gs = Xs @ C.T                          # every constraint at every grid point, tau = 0 included
    g = gs[1:]
    tol = _FEAS * (scale + np.abs(g))
    with np.errstate(invalid="ignore"):
        bad = (g < lo - tol) | (g > hi + tol)
    rows = np.flatnonzero(bad.any(axis=1))
    last = int(rows[0]) + 1 if rows.size else k          # the grid's first violated point, or the segment's end
    dip = _dip(mode, X0, Xs[:last + 1], gs[:last], C, lo, hi, dt, scale)
    if dip is not None:
        return _locate(mode, X0, dip[0], dip[1], scale)
    if not rows.size:
        return None
    return _locate(mode, X0, (last - 1) * dt, last * dt, scale)


def _dip(mode: _Mode, X0: np.ndarray, Xs: np.ndarray, g: np.ndarray, C: np.ndarray, lo: np.ndarray, hi: np.ndarray,
         dt: float, scale: float):
    """The first grid cell [a, b] in which a constraint holds at both ends but leaves its bound in between, as
    (a, tau) with the constraint violated at tau; or None.  ``Xs`` are the grid's states up to the cell's end,
    ``g`` the constraints at the cells' starts (``Xs[:-1] @ C.T``, already computed by :func:`_crossing`).

    A constraint that comes back before the next grid point is invisible on the grid: z of a released component
    dipping 1.2e-3 below 0 for 0.011 s, inside one cell of 0.013 s (theorem5, seed 3, example 13975 of 100,000;
    FINDINGS 26).  Such a dip is an interior extremum, so the derivative g' = c Aaug X changes sign across the
    cell (towards the bound at a, away from it at b); with g' monotone in a cell (cells are 1/8 of the mode's
    time scale), g falls below its value at a by at most |g'(a)| dt, so only cells where that could reach the
    bound are searched, by minimizing the exact g over the cell."""
    from scipy.optimize import minimize_scalar

    dg = Xs @ (C @ mode.Aaug).T
    d0, d1 = dg[:-1], dg[1:]
    reach = np.abs(d0) * dt
    tol = _FEAS * (scale + np.abs(g))
    moving = lo < hi                  # a vertical piece's z = z0 is kept by the mode's dynamics: its g' is roundoff
    with np.errstate(invalid="ignore"):
        low = (d0 < 0) & (d1 > 0) & (g - reach < lo + tol) & np.isfinite(lo) & moving
        high = (d0 > 0) & (d1 < 0) & (g + reach > hi - tol) & np.isfinite(hi) & moving
    for j in np.flatnonzero((low | high).any(axis=1)):
        a, b = j * dt, (j + 1) * dt
        cell = _on_cell(mode, X0, a, b)
        for i in np.flatnonzero(low[j] | high[j]):
            sign = 1.0 if low[j, i] else -1.0
            bound = lo[i] if low[j, i] else hi[i]
            g_of = cell(C[i])
            r = minimize_scalar(lambda tau, g_of=g_of, sign=sign: sign * g_of(tau), bounds=(a, b),
                                method="bounded", options={"xatol": EVENT_TOL * 1e3})
            if r.fun - sign * bound < -_FEAS * (scale + abs(bound)):      # sign (g - bound) < -tol at r.x
                return a, float(r.x)
    return None


def _constraint_at(mode: _Mode, X0: np.ndarray, c: np.ndarray, tau: float) -> float:
    """c X(tau) on the mode's exact solution X(tau) = expm(Aaug tau) X0."""
    return float(c @ (scipy.linalg.expm(mode.Aaug * tau) @ X0))


def _on_cell(mode: _Mode, X0: np.ndarray, a: float, b: float):
    """c -> (tau -> c X(tau)) for tau in a cell [a, b] of the mode's exact solution: the Taylor polynomial of
    X(a + s) = expm(Aaug s) X(a) = sum_k s^k Aaug^k X(a) / k!, X(a) = expm(Aaug a) X0, so that a root finder's
    evaluations cost a polynomial in s, not an exponential each.

    With rho = ||Aaug||_1 (b - a) (the induced 1-norm), the terms after the K-th sum to at most
    rho^(K+1) / (K+1)! e^rho ||X(a)||_1 for 0 <= s <= b - a, so K is taken where that is below SERIES_REL ||X(a)||_1:
    c X(tau) is then within SERIES_REL ||c||_inf ||X(a)||_1 of the exact flow from the computed X(a) (whose own
    error is scipy's expm's at a, 5e-13 relative on some cells: tests/workbench/test_oracle_cells.py), below the roundoff of
    c X(a) itself, and the polynomial's terms are at most e^rho (<= 1.65) times c X(a)'s scale, so its
    evaluation adds only that much roundoff.  Cells with rho > SERIES_RHO (fast modes, large inputs) keep one
    exponential per evaluation (:func:`_constraint_at`)."""
    rho = float(np.abs(mode.Aaug).sum(axis=0).max()) * (b - a) if mode.Aaug.size else 0.0
    if not rho <= SERIES_RHO:
        return lambda c: (lambda tau: _constraint_at(mode, X0, c, tau))
    terms = [scipy.linalg.expm(mode.Aaug * a) @ X0]
    k, tail = 0, rho * math.exp(rho)
    while tail > SERIES_REL:
        k += 1
        terms.append(mode.Aaug @ terms[-1] / k)
        tail *= rho / (k + 1)
    V = np.array(terms)

    def of(c: np.ndarray):
        coef = (V @ c)[::-1].tolist()

        def g(tau: float) -> float:
            s, acc = tau - a, 0.0
            for x in coef:
                acc = acc * s + x
            return acc
        return g
    return of


def _locate(mode: _Mode, X0: np.ndarray, a: float, b: float, scale: float) -> float:
    """The first crossing in [a, b]: for each constraint violated at b, Brent's method on g + tol (bracketed:
    g + tol > 0 at a, where the constraint held within tol, and < 0 at b), then on g itself from a point where
    g > 0 (the crossing to 1e-13 in time); a constraint that only grazes its bound within tol is left at the
    first root of g + tol."""
    cell = _on_cell(mode, X0, a, b)          # every value below from the one function the root finder uses
    first = b
    for c, lo, hi in mode.cons:
        c_at = cell(c)
        for bound, sign in ((lo, 1.0), (hi, -1.0)):
            if not np.isfinite(bound):
                continue
            tol = _FEAS * (scale + abs(bound))

            def g(tau, c_at=c_at, bound=bound, sign=sign):
                return sign * (c_at(tau) - bound)

            if g(b) >= -tol:
                continue
            if g(a) + tol <= 0:          # violated at a already: leave at once
                first = min(first, a)
                continue
            coarse = brentq(lambda tau: g(tau) + tol, a, b, xtol=EVENT_TOL, rtol=4 * np.finfo(float).eps,
                            maxiter=200)
            start = a if g(a) > 0 else None
            if start is None:
                for tau in np.linspace(a, coarse, 17)[1:-1]:
                    if g(tau) > 0:
                        start = tau
                        break
            root = coarse
            if start is not None and g(coarse) < 0:
                root = brentq(g, start, coarse, xtol=EVENT_TOL, rtol=4 * np.finfo(float).eps, maxiter=200)
            first = min(first, root)
    return first


@single_blas_thread
def exact_trajectory(data: LureData, u, t_end, x0, *, max_events: int = 20000) -> ExactTrajectory:
    """The exact solution of ``data`` with input ``u`` from ``x0`` on [0, t_end] (module docstring).

    Parameters
    ----------
    data : LureData
        The system (:func:`lure_data`, :func:`observer_data`, :func:`loop_data`).
    u : OracleInput or PiecewiseAffine or SineInput
        The input (its dimension must match data.B; the loop's is one zero channel): the oracle's own
        :class:`~workbench.oracle.reading.OracleInput` built from the data that made it, or an engine input
        object read as data.
    t_end : rational
        The horizon.
    x0 : array_like
        The initial state (an inadmissible one jumps at t = 0).
    max_events : int
        Mode changes allowed before the oracle gives up (Zeno behaviour).

    Returns
    -------
    ExactTrajectory

    Raises
    ------
    OracleError
        When a mode or a projection cannot be found, or events accumulate.
    """
    u = OracleInput.of(u)
    combos = math.prod(len(g) for g in data.graphs)
    if combos > MAX_COMBINATIONS or combos * (data.n + data.l) ** 2 > MAX_BATCH_ENTRIES or 3 ** data.l > MAX_COMBINATIONS:
        raise OracleError(f"too many pairs for the oracle's enumeration ({data.l} components, {combos} piece "
                          f"combinations; at most {MAX_COMBINATIONS})")
    t_end = Fraction(t_end)
    n = data.n
    x = np.asarray(x0, dtype=float).reshape(-1).copy()
    starts = [Fraction(0)] + u.breakpoints(t_end) + [t_end]
    segs: list[_Segment] = []
    out = ExactTrajectory(data, segs, t_end=t_end)
    scale = 1.0 + float(np.max(np.abs(x))) if x.size else 1.0
    tscale = float(t_end)
    nevents = 0
    problems: dict = {}                 # the small step's problem, the same on every piece
    for a, b in zip(starts, starts[1:]):
        Ae, U, xi = u.exosystem(a)
        modes: dict = {}                # the modes of this input piece, built as the events need them
        scale = max(scale, 1.0 + float(np.max(np.abs(x))))
        xp, p = _jump(data, x, U @ xi, scale)
        if np.any(np.abs(xp - x) > 1e-14 * scale):
            out.jumps.append((a, x.copy(), xp.copy()))
            x = xp
        length = float(b - a)
        tau = 0.0
        guard = 0
        while tau < length:
            mode = _choose_mode(data, x, xi, Ae, U, tscale, scale, modes, problems)
            X0 = np.concatenate([x, xi])
            hit = _crossing(mode, X0, length - tau, scale)
            tau1 = length if hit is None else tau + max(hit, 0.0)
            segs.append(_Segment(a, tau, tau1, mode.Aaug, X0, mode.combo))
            X1 = scipy.linalg.expm(mode.Aaug * (tau1 - tau)) @ X0
            x, xi = X1[:n], X1[n:]
            scale = max(scale, 1.0 + float(np.max(np.abs(x))))
            if hit is not None:
                nevents += 1
                guard = guard + 1 if hit <= EVENT_TOL * 10 else 0
                out.events.append((a + Fraction(tau1), mode.combo))
                if nevents > max_events or guard > 50:
                    raise OracleError(f"events accumulate near t = {float(a) + tau1:.6g} (Zeno?)")
            tau = tau1
    return out
