"""The reference Moreau time-stepping integrator (theta-method) for plant and observer.

Internally every system is in Lur'e form (13)/(14): x' = A x - G w + B v, w in rho(z),
z = H x + E v + F, with rho separable piecewise linear (:mod:`workbench.mappings`).  An LCS
(21) is the case rho = N(R_+^l; .) with w = -w_lcs (paper (22)-(24)); a polyhedral sweeping
process (16) with S(t) = {z : M z + N u + F >= 0} is the LCS with G M^T, M H, N (Lemma 1).

One step on [t_k, t_{k+1}], length h, theta in [1/2, 1], in impulse form p = h w:

    x_{k+1} = x_k + h (A x_{k+theta} + B v_{k+theta}) - G p,
    x_{k+theta} = theta x_{k+1} + (1 - theta) x_k,   v_{k+theta} = theta v(t_{k+1}-) + (1 - theta) v(t_k+),
    p in h rho(z_{k+1}),   z_{k+1} = H x_{k+1} + E v(t_{k+1}-) + F,

i.e. with W = (I - h theta A)^{-1}, x_free = W ((I + h (1 - theta) A) x_k + h B v_theta):
    x_{k+1} = x_free - W G p,   p in h rho(q - M p),   q = H x_free + E v + F,   M = H W G.
The one-step problem is solved exactly to roundoff by enumerating the pieces of the graphs
(warm-started from the previous step); M + M^T > 0 and monotone rho make the solution
unique, otherwise every piece combination is tried and a non-unique state raises StepError.

Jumps (h = 0 in the same problem): at an input breakpoint where v jumps, and at t = 0 when
the initial state is not admissible,
    x(t+) = x(t-) - G p,   p in rho(H x(t+) + E v(t+) + F)  (cones only),
which is the projection (10)-(11) onto {x : H x + E v(t+) + F in dom rho} in the metric T
with G^T T = H, i.e. (46) in the observer's coordinates.  The grid always contains every
input breakpoint (exact Fractions), so breakpoints closer than double precision near an
accumulation point (Section 6, N = 100) are visited in order; their step lengths are exact
differences of Fractions, converted to floats only as lengths.

The observer (basic (17), extended (18)/(19)) is the same kind of system with
A - L C, inputs v = (u, y), B_o = [B  L], H_o = H - K C, E_o = [E  K]; it runs on the plant's
grid and, at a jump, uses the plant's post-jump output y(t+).
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Sequence

import numpy as np

from .errors import InputError, StepError
from .mappings import SeparableMap, Slope, complementarity, mapping_from_spec
from .signals import PiecewiseAffine
from .systems import System

__all__ = ["LurePart", "Jump", "Trajectory", "simulate", "plant_of", "observer_of", "StepSolver", "SOLVER_TOL"]

# Acceptance tolerance of the piece enumeration, relative to 1 + |q|: a piece combination is the
# solution when its linear system's solution satisfies the piece bounds to within this.  The
# linear solve itself is accurate to ~ n eps cond; 1e-12 (~4500 eps) leaves room for cond ~ 1e3.
SOLVER_TOL = 1e-12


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


def _mapping(system: System) -> SeparableMap:
    if system.form == "lcs":
        return SeparableMap(tuple(complementarity() for _ in range(system.l)))
    spec = dict(system.mapping)
    if not spec:
        raise InputError("a lure system needs a [mapping] table (kind = ...)", file=system.source, key="mapping")
    if spec.get("kind") == "normal-cone":
        poly = _polyhedron(system)
        return SeparableMap(tuple(complementarity() for _ in range(poly[0].shape[0])))
    return mapping_from_spec(spec, system.l, source=system.source)


def _polyhedron(system: System):
    """(M, N, F) of a ``normal-cone`` mapping: rho = N(S(t); .), S(t) = {z : M z + N u + F >= 0} (12)."""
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
    to = lambda m: np.array([[float(x) for x in row] for row in ex.rows_of(m)], dtype=float).reshape(m.shape)
    return to(M), to(N), to(F).reshape(-1)


def plant_of(system: System, rho: SeparableMap | None = None) -> LurePart:
    """The plant (13)/(21) in internal Lur'e form (for an LCS the sign of w flips, G does not).
    A polyhedral normal cone rho = N(S(t); .) (12) becomes complementarity on M H x + N u + F with
    G M^T (Lemma 1: N(S; z) = -M^T {mu >= 0 _|_ M z + N u + F})."""
    poly = _polyhedron(system) if rho is None else None
    if poly is not None:
        M, N, F = poly
        comp = SeparableMap(tuple(complementarity() for _ in range(M.shape[0])))
        return LurePart(system.num("A"), system.num("B"), system.num("G") @ M.T, M @ system.num("H"), N, F, comp,
                        "plant")
    return LurePart(system.num("A"), system.num("B"), system.num("G"), system.num("H"), system.num("E"),
                    system.num("F").reshape(-1), rho or _mapping(system), "plant",
                    system.num("D") if system.D is not None else None)


def observer_of(system: System, L, K=None, rho: SeparableMap | None = None, *, use_D: bool = True) -> LurePart:
    """The observer (17) (K = 0), (18)/(19), or (42) when the system has D: inputs v = (u, y).
    ``use_D=False`` builds an observer that ignores D (a negative control for Remark 5)."""
    A, B, C = system.num("A"), system.num("B"), system.num("C")
    L = np.asarray(L, dtype=float).reshape(system.n, system.p)
    K = np.zeros((system.l, system.p)) if K is None else np.asarray(K, dtype=float).reshape(system.l, system.p)
    poly = _polyhedron(system) if rho is None else None
    if poly is not None:           # z_hat = (H - KC) x_hat + K y in S(t): M (H - KC) x_hat + [N, M K] (u, y) + F >= 0
        M, N, F = poly
        comp = SeparableMap(tuple(complementarity() for _ in range(M.shape[0])))
        return LurePart(A - L @ C, np.hstack([B, L]), system.num("G") @ M.T, M @ (system.num("H") - K @ C),
                        np.hstack([N, M @ K]), F, comp, "observer")
    return LurePart(A - L @ C, np.hstack([B, L]), system.num("G"), system.num("H") - K @ C,
                    np.hstack([system.num("E"), K]), system.num("F").reshape(-1), rho or _mapping(system),
                    "observer", system.num("D") if (system.D is not None and use_D) else None)


def _scaled(piece, h: float):
    """The piece of the graph of h rho (impulse form)."""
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
        graphs = self.rho.graphs
        pieces = [[_scaled(p, h) for p in g.pieces] for g in graphs]
        scale = 1.0 + float(np.max(np.abs(q))) if q.size else 1.0
        tol = self.tol * scale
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

    def zero_solves(self, q: np.ndarray, h: float) -> bool:
        """Does p = 0 solve p in h rho(q - M p)?  For a jump (h = 0): is the state admissible?"""
        scale = 1.0 + float(np.max(np.abs(q))) if q.size else 1.0
        tol = self.tol * scale
        for qi, g in zip(q, self.rho.graphs):
            ok = False
            for pc in (_scaled(x, h) for x in g.pieces):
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
        try:
            p = np.linalg.solve(S, r)
        except np.linalg.LinAlgError:
            return None
        z = q - M @ p
        for i, k in enumerate(combo):
            pc = pieces[i][k]
            if pc[0] == "slope":
                if not (pc[3] - tol <= z[i] <= pc[4] + tol):
                    return None
            elif not (pc[2] - tol <= p[i] <= pc[3] + tol):
                return None
        return p


@dataclass
class Jump:
    t: Fraction
    x_pre: np.ndarray
    x_post: np.ndarray
    xhat_pre: np.ndarray | None = None
    xhat_post: np.ndarray | None = None

    @property
    def error_pre(self):
        return None if self.xhat_pre is None else self.x_pre - self.xhat_pre

    @property
    def error_post(self):
        return None if self.xhat_post is None else self.x_post - self.xhat_post


@dataclass
class Trajectory:
    """Rows in time order; a jump time appears twice (pre-, then post-jump row).

    Times are exact: ``t_int[i] / denom`` (integers over one common denominator, so that
    breakpoints closer than double precision stay distinct); ``t`` gives them as Fractions."""

    t_int: list[int]
    denom: int
    u: np.ndarray
    x: np.ndarray
    xhat: np.ndarray | None
    p: np.ndarray                 # plant impulses over the step ending at each row (Lur'e sign)
    phat: np.ndarray | None
    post_jump: np.ndarray         # True on the second row of a jump time
    jumps: list[Jump] = field(default_factory=list)
    h: float = 0.0
    theta: float = 1.0
    residual: float = 0.0         # largest one-step equation residual seen
    breakpoints_below_double: int = 0

    @property
    def t(self) -> list[Fraction]:
        cached = self.__dict__.get("_t")
        if cached is None:
            cached = self.__dict__["_t"] = [Fraction(i, self.denom) for i in self.t_int]
        return cached

    @property
    def tf(self) -> np.ndarray:
        cached = self.__dict__.get("_tf")
        if cached is None:
            d = self.denom
            cached = self.__dict__["_tf"] = np.array([i / d for i in self.t_int])
        return cached

    @property
    def e(self) -> np.ndarray | None:
        return None if self.xhat is None else self.x - self.xhat

    def to_csv(self, path) -> None:
        n = self.x.shape[1]
        cols = ["t"] + [f"u{i + 1}" for i in range(self.u.shape[1])] + [f"x{i + 1}" for i in range(n)]
        data = [self.tf[:, None], self.u, self.x]
        if self.xhat is not None:
            cols += [f"xh{i + 1}" for i in range(n)] + [f"e{i + 1}" for i in range(n)]
            data += [self.xhat, self.e]
        cols.append("jump")
        data.append(self.post_jump.astype(float)[:, None])
        arr = np.hstack(data)
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(",".join(cols) + "\n")
            for row, post in zip(arr, self.post_jump):
                fh.write(",".join(repr(float(v)) for v in row[:-1]) + f",{int(post)}\n")


class _Stepper:
    """Step data of one LurePart, cached by exact step length."""

    def __init__(self, part: LurePart, theta: float):
        self.part, self.theta = part, theta
        self.n = part.A.shape[0]
        self.cache: dict[Fraction, tuple] = {}
        self.solver = StepSolver(part.rho)
        self.monotone = part.rho.monotone
        self.residual = 0.0

    def _data(self, h_exact: Fraction):
        d = self.cache.get(h_exact)
        if d is None:
            h = float(h_exact)
            A, B, G, H = self.part.A, self.part.B, self.part.G, self.part.H
            W = np.linalg.inv(np.eye(self.n) - h * self.theta * A)
            Phi = W @ (np.eye(self.n) + h * (1 - self.theta) * A)
            Gam = h * W @ B
            WG = W @ G
            M = H @ WG
            if self.part.D is not None:
                M = M + self.part.D / h
            pd = bool(np.all(np.linalg.eigvalsh(M + M.T) > 0)) if M.size else True
            d = (h, Phi, Gam, WG, M, pd and self.monotone)
            if len(self.cache) < 4096:
                self.cache[h_exact] = d
        return d

    def step(self, x, v_plus, v_minus, h_exact: Fraction):
        h, Phi, Gam, WG, M, unique = self._data(h_exact)
        v_theta = self.theta * v_minus + (1 - self.theta) * v_plus
        x_free = Phi @ x + Gam @ v_theta
        q = self.part.H @ x_free + self.part.E @ v_minus + self.part.F
        p = self.solver.solve(M, q, h, unique, state_map=WG)
        self._residual(q - M @ p, p, h)
        return x_free - WG @ p, p

    def jump(self, x_minus, v_plus):
        """The h = 0 problem: projection onto the admissible set for v(t+)."""
        G, H = self.part.G, self.part.H
        if self.part.D is not None and np.any(self.part.D):
            q = H @ x_minus + self.part.E @ v_plus + self.part.F
            if self.solver.zero_solves(q, 0.0):
                return x_minus, np.zeros(q.shape[0])
            raise StepError("a state jump with D != 0 in (41) is outside the paper's framework (Remark 5)")
        M = H @ G
        q = H @ x_minus + self.part.E @ v_plus + self.part.F
        if self.solver.zero_solves(q, 0.0):      # admissible already: the state does not move
            return x_minus, np.zeros(q.shape[0])
        pd = bool(np.all(np.linalg.eigvalsh(M + M.T) > 0)) if M.size else True
        p = self.solver.solve(M, q, 0.0, pd and self.monotone, state_map=G)
        self._residual(q - M @ p, p, 0.0)
        return x_minus - G @ p, p

    def _residual(self, z, p, h):
        """Distance of (z, p) from the graph of h rho, measured per component (roundoff only)."""
        worst = 0.0
        for zi, pi, g in zip(z, p, self.part.rho.graphs):
            best = np.inf
            for pc in (_scaled(x, h) for x in g.pieces):
                if pc[0] == "slope":
                    zc = min(max(zi, pc[3]), pc[4])
                    best = min(best, abs(zi - zc) + abs(pi - (pc[1] * zc + pc[2])))
                else:
                    pcl = min(max(pi, pc[2]), pc[3])
                    best = min(best, abs(zi - pc[1]) + abs(pi - pcl))
            worst = max(worst, best)
        self.residual = max(self.residual, worst)


class _Rows:
    """Collects trajectory rows (per row on the reference path, in bulk on the fast path)."""

    def __init__(self, with_observer: bool):
        self.obs = with_observer
        self.t, self.u, self.x, self.xh, self.p, self.ph, self.post = [], [], [], [], [], [], []

    def __call__(self, t_int, uu, xx, xhh, pp, php, post):
        self.t.append(t_int); self.u.append(np.atleast_2d(uu)); self.x.append(np.atleast_2d(xx))
        self.p.append(np.atleast_2d(pp)); self.post.append(np.atleast_1d(post))
        if self.obs:
            self.xh.append(np.atleast_2d(xhh)); self.ph.append(np.atleast_2d(php))

    def bulk(self, t_ints, uu, xx, xhh, pp, php, post):
        self.t.extend(t_ints); self.u.append(uu); self.x.append(xx); self.p.append(pp); self.post.append(post)
        if self.obs:
            self.xh.append(xhh); self.ph.append(php)

    def arrays(self):
        cat = lambda parts: np.concatenate(parts) if parts else None
        return (self.t, cat(self.u), cat(self.x), cat(self.xh) if self.obs else None, cat(self.p),
                cat(self.ph) if self.obs else None, cat(self.post).astype(bool))


def _grid(t_end: Fraction, h: Fraction, breakpoints: Sequence[Fraction], starts=()) -> tuple[list[int], int]:
    """The step grid {k h} U breakpoints U {t_end}, as integers over a common denominator D
    (so that sorting and searching are integer operations)."""
    import math
    D = math.lcm(h.denominator, t_end.denominator, *(b.denominator for b in breakpoints),
                 *(s.denominator for s in starts))
    hi, ti = int(h * D), int(t_end * D)
    pts = set(range(0, ti + 1, hi)) | {int(b * D) for b in breakpoints if 0 < b <= t_end} | {ti}
    return sorted(pts), D


def simulate(system: System, u: PiecewiseAffine, t_end, h, *, theta=1, x0=None, observer=None,
             xhat0=None, rho: SeparableMap | None = None, observer_rho: SeparableMap | None = None,
             y_at_jumps: str = "post", engine: str = "auto", observer_uses_D: bool = True) -> Trajectory:
    """Simulate the plant (and, with ``observer=(L, K)``, the observer) on the exact grid.

    ``y_at_jumps="pre"`` makes the observer use y(t-) at jumps: a deliberately wrong observer
    for the negative controls of Lemma 6 / Theorem 5.  ``engine``: ``reference`` (the Python
    loop, the specification), ``fast`` (the same loop compiled by numba,
    :mod:`workbench.fastloop`) or ``auto`` (fast when numba is importable).
    """
    t_end, h, theta_f = Fraction(t_end), Fraction(h), float(Fraction(theta))
    if h <= 0 or t_end <= 0:
        raise InputError(f"h={h} and t_end={t_end} must be > 0", key="--h")
    if not Fraction(1, 2) <= Fraction(theta) <= 1:
        raise InputError(f"theta={theta} must be in [1/2, 1]", key="--theta")
    if u.dim != system.m:
        raise InputError(f"the input has {u.dim} components, the system has m = {system.m}", key="--input")
    x0 = np.array([float(v) for v in (x0 if x0 is not None else (system.x0 or [0] * system.n))], dtype=float)
    if x0.shape != (system.n,):
        raise InputError(f"x0 has {x0.size} entries, expected n = {system.n}", key="--x0")
    plant = _Stepper(plant_of(system, rho), theta_f)
    C = system.num("C")
    obs, xh = None, None
    if observer is not None:
        L, K = observer
        obs = _Stepper(observer_of(system, L, K, observer_rho or rho, use_D=observer_uses_D), theta_f)
        xh = np.array([float(v) for v in (xhat0 if xhat0 is not None else (system.xhat0 or [0] * system.n))])
        if xh.shape != (system.n,):
            raise InputError(f"xhat0 has {xh.size} entries, expected n = {system.n}", key="--xhat0")
    bps = u.breakpoints(t_end)
    grid_ints, denom = _grid(t_end, h, bps, u.starts)
    jump_times = set(u.jumps(t_end))
    jumps: list[Jump] = []
    m_l = plant.part.G.shape[1]          # multipliers of the internal form (r rows for a polyhedron)
    record = _Rows(obs is not None)

    def v_obs(uu, xx):
        return np.concatenate([uu, C @ xx])

    # t = 0: project an inadmissible initial state and log the jump (never absorb it into a step)
    u0p = u.float_right(Fraction(0))
    x = x0
    record(0, u0p, x, xh if obs else None, np.zeros(m_l), np.zeros(m_l), False)
    x_new, pj = plant.jump(x, u0p)
    xh_new = None
    if obs is not None:
        xh_new, _ = obs.jump(xh, v_obs(u0p, x_new))
    if np.any(x_new != x) or (obs is not None and np.any(xh_new != xh)):
        jumps.append(Jump(Fraction(0), x, x_new, xh if obs else None, xh_new))
        x = x_new
        if obs is not None:
            xh = xh_new
        record(0, u0p, x, xh if obs else None, pj, np.zeros(m_l), True)
    if engine not in ("auto", "fast", "reference"):
        raise InputError(f"engine={engine!r} must be auto, fast or reference", key="engine")
    has_d = plant.part.D is not None or (obs is not None and obs.part.D is not None)
    # the compiled loop's jump step does not model D (Remark 5): systems with D use the reference loop
    use_fast = (engine == "fast" or (engine == "auto" and _numba_available())) and not has_d
    if use_fast:
        _fast_loop(plant, obs, grid_ints, denom, jump_times, u, x, xh, C, theta_f, y_at_jumps == "post",
                   record, jumps)
    else:
        for i_prev, i_next in zip(grid_ints, grid_ints[1:]):
            t_prev, t_next = Fraction(i_prev, denom), Fraction(i_next, denom)
            up = u.float_right(t_prev)
            um = u.float_left(t_next)
            x_next, p = plant.step(x, up, um, t_next - t_prev)
            ph = None
            if obs is not None:
                xh, ph = obs.step(xh, v_obs(up, x), v_obs(um, x_next), t_next - t_prev)
            x = x_next
            record(i_next, um, x, xh if obs else None, p, ph, False)
            if t_next in jump_times:
                upl = u.float_right(t_next)
                x_post, pj = plant.jump(x, upl)
                xh_post = xh
                if obs is not None:
                    y_used = x_post if y_at_jumps == "post" else x
                    xh_post, _ = obs.jump(xh, v_obs(upl, y_used))
                if np.any(x_post != x) or (obs is not None and np.any(xh_post != xh)):
                    jumps.append(Jump(t_next, x, x_post, xh if obs else None, xh_post))
                    x = x_post
                    if obs is not None:
                        xh = xh_post
                    record(i_next, upl, x, xh if obs else None, pj, np.zeros(m_l), True)
    below = sum(1 for a, b in zip(bps, bps[1:]) if float(a) == float(b))
    T, U, X, XH, P, PH, POST = record.arrays()
    return Trajectory(t_int=T, denom=denom, u=U, x=X, xhat=XH, p=P, phat=PH, post_jump=POST, jumps=jumps,
                      h=float(h), theta=theta_f,
                      residual=max(plant.residual, obs.residual if obs else 0.0), breakpoints_below_double=below)


def _numba_available() -> bool:
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


_STATUS = {1: "has no solution", 2: "has solutions giving different states"}


def _fast_loop(plant, obs, grid_ints, D, jump_times, u, x, xh, C, theta, y_post, record, jumps):
    """Run the compiled loop over ``grid`` and append its rows through ``record``."""
    from .fastloop import pack_pieces, run_loop

    K = len(grid_ints) - 1
    if K == 0:
        return
    uniq_dt = {}
    step_idx = np.fromiter((uniq_dt.setdefault(b - a, len(uniq_dt)) for a, b in zip(grid_ints, grid_ints[1:])),
                           np.int64, K)
    order = [Fraction(dt, D) for dt in sorted(uniq_dt, key=uniq_dt.get)]

    def tables(st):
        data = [st._data(dt) for dt in order]
        return (np.array([d[1] for d in data]), np.array([d[2] for d in data]), np.array([d[3] for d in data]),
                np.array([d[4] for d in data]), np.array([d[0] for d in data]), np.array([d[5] for d in data]))

    def jump_data(st):
        M0 = st.part.H @ st.part.G
        pd = bool(np.all(np.linalg.eigvalsh(M0 + M0.T) > 0)) if M0.size else True
        return M0, pd and st.monotone

    right, left = u.floats_on_grid(grid_ints, D)
    u_plus, u_minus = right[:-1], left[1:]
    jump_ints = {int(t * D) for t in jump_times}
    jump_after = np.array([t in jump_ints for t in grid_ints[1:]], dtype=np.bool_)
    u_jump = np.where(jump_after[:, None], right[1:], 0.0)
    Phi, Gam, WG, M, hs, uniq = tables(plant)
    M0, uniq0 = jump_data(plant)
    ptype, pv, npieces = pack_pieces(plant.part.rho)
    n, l_dim = x.shape[0], plant.part.G.shape[1]
    if obs is not None:
        oPhi, oGam, oWG, oM, _, ouniq = tables(obs)
        oM0, ouniq0 = jump_data(obs)
        optype, opv, onpieces = pack_pieces(obs.part.rho)
        oH, oE, oF, xh0, Cm = obs.part.H, obs.part.E, obs.part.F, xh, C
    else:
        oPhi, oGam, oWG, oM, ouniq = Phi, Gam, WG, M, uniq
        oM0, ouniq0, optype, opv, onpieces = M0, uniq0, ptype, pv, npieces
        oH, oE, oF, xh0 = plant.part.H, np.zeros((l_dim, u.dim + C.shape[0])), plant.part.F, np.zeros(n)
        Cm = C
    X, XJ, P, PJ, XH, XHJ, PH, jumped, status, res = run_loop(
        np.asarray(x, float), step_idx, jump_after, u_plus, u_minus, u_jump,
        Phi, Gam, WG, M, hs, uniq, plant.part.H, plant.part.E, plant.part.F, plant.part.G, M0, uniq0,
        ptype, pv, npieces, obs is not None, np.asarray(xh0, float), oPhi, oGam, oWG, oM, ouniq, oH, oE, oF,
        oM0, ouniq0, Cm, optype, opv, onpieces, y_post, float(theta))
    if status[0]:
        code, k = int(status[0]), int(status[1])
        who = "observer" if code % 20 >= 10 or code >= 30 else "plant"
        raise StepError(f"the {'jump' if code >= 20 else 'one-step'} problem of the {who} at "
                        f"t = {Fraction(grid_ints[k + 1], D)} "
                        f"{_STATUS[code % 10]}")
    plant.residual = max(plant.residual, float(res[0]))   # measured by the compiled solver, like the reference
    has_obs = obs is not None
    # rows: the pre-jump row of every step, then a post-jump row where a jump happened
    ks = np.flatnonzero(jumped)
    pos = np.arange(K) + np.searchsorted(ks, np.arange(K), side="left")   # pre rows after earlier jumps
    post_pos = pos[ks] + 1
    total = K + len(ks)
    def merged(pre, postv):
        out = np.empty((total,) + pre.shape[1:])
        out[pos] = pre
        out[post_pos] = postv[ks]
        return out
    t_rows = [0] * total
    for k, pi in enumerate(pos):
        t_rows[pi] = grid_ints[k + 1]
    for k, pi in zip(ks, post_pos):
        t_rows[pi] = grid_ints[k + 1]
        jt = Fraction(grid_ints[k + 1], D)
        jumps.append(Jump(jt, X[k], XJ[k], XH[k] if has_obs else None, XHJ[k] if has_obs else None))
    flags = np.zeros(total, bool)
    flags[post_pos] = True
    record.bulk(t_rows, merged(u_minus, u_jump), merged(X, XJ), merged(XH, XHJ) if has_obs else None,
                merged(P, PJ), merged(PH, np.zeros_like(PH)) if has_obs else None, flags)
