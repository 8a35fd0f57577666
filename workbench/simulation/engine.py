"""The reference Moreau time-stepping integrator (theta-method) for plant and observer.

Internally every system is in Lur'e form (13)/(14): x' = A x - G w + B v, w in rho(z),
z = H x + E v + F, with rho separable piecewise linear (:mod:`workbench.mappings`).  An LCS
(21) is the case rho = N(R_+^l; .) with w = -w_lcs (paper (22)-(24)); a polyhedral sweeping
process (16) with S(t) = {z : M z + N u + F >= 0} is the LCS with G M^T, M H, N (Lemma 1).

One step on [t_k, t_{k+1}], length h, theta in [1/2, 1], in impulse form p = h w:

    x_{k+1} = x_k + h (A x_{k+theta} + B v_{k+theta}) - G p,
    x_{k+theta} = theta x_{k+1} + (1 - theta) x_k,
    u_{k+theta} = (u(t_k+) + u(t_{k+1}-)) / 2,   y_{k+theta} = theta y_{k+1} + (1 - theta) y_k,
    p in h rho(z_{k+1}),   z_{k+1} = H x_{k+1} + E v(t_{k+1}-) + F,

where v = u for the plant and v = (u, y) for the observer.  The exogenous input enters by its exact step
average: u is affine on every step (the grid contains every breakpoint), so (u(t_k+) + u(t_{k+1}-)) / 2 =
(1/h) int_{t_k}^{t_{k+1}} u, and h B u_{k+theta} is exactly the input's contribution int B u to the
increment.  Consistency: for the exact solution, x(t_{k+1}) - x(t_k) = int (A x - G w + B u); the A x term
is the theta-rule quadrature (error O(h^2) on a step where x is smooth, O(h) on the steps containing an
event, of which there are finitely many), the B u term is exact, and the G w term is the impulse p of the
step, so the local error is O(h^2) away from events and the global error O(h) (the orders measured against
the exact event-driven reference in tests/simulation/test_accuracy.py).  Weighting u like the state
(theta = 1: u(t_{k+1}-)) would add h^2 B u'/2 per step, a same-sign bias on every tooth of a sawtooth
input (Section 6), which is why the average is used.  The constraint keeps u(t_{k+1}-): z_{k+1} is the
right-end value, which the one-step inclusion must hold at.

i.e. with W = (I - h theta A)^{-1}, x_free = W ((I + h (1 - theta) A) x_k + h B v_{k+theta}):
    x_{k+1} = x_free - W G p,   p in h rho(q - M p),   q = H x_free + E v(t_{k+1}-) + F,   M = H W G.
The one-step problem is solved exactly to roundoff by enumerating the pieces of the graphs
(warm-started from the previous step); M + M^T > 0 and monotone rho make the solution
unique, otherwise every piece combination is tried and a non-unique state raises StepError.

Jumps (h = 0 in the same problem): at an input breakpoint where v jumps, and at t = 0 when
the initial state is not admissible,
    x(t+) = x(t-) - G p,   p in rho(H x(t+) + E v(t+) + F)  (cones only),
(a move below JUMP_TOL (1 + |x_i|) in every component, and a z admissible to the roundoff of its terms, 1 + |H||x| + |E||v| + |F|
per component, are no jump: a state of 2e3 sliding on z = 0 has z ~ 1e-12 from roundoff alone),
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

import contextlib
import contextvars
import math
from fractions import Fraction
from typing import Sequence

import numpy as np

from ..blas import single_blas_thread
from ..errors import InputError, NonFiniteTrajectory, StepError
from ..model.mappings import SeparableMap
from ..model.grid import Grid, build_grid
from ..model.signals import PiecewiseAffine
from ..model.systems import System
from .parts import observer_of, plant_of
from .stepper import Stepper
from .trajectory import Jump, Stage, StepFailure, Trajectory

__all__ = ["simulate", "simulate_loop", "compiled_loop_preferred", "MAX_STEPS", "MAX_VALUES", "MAX_GRID_BITS"]

# A run's size, checked before anything is allocated (raise them with max_steps= / simulate --max-steps):
MAX_STEPS = 10_000_000          # steps of the grid (k h and the input's breakpoints)
AUTO_FAST_STEPS = 500           # engine="auto": the compiled loop from this many grid steps on
# engine="auto" inside ``compiled_loop_preferred()`` (the campaigns): the compiled loop for every run, whatever its
# length, so that a process that runs thousands of short runs pays numba's load once, and the choice of loop, hence
# every float, does not depend on what the process ran before (--workers 2 gives the one-process result)
_PREFER_COMPILED = contextvars.ContextVar("prefer_compiled", default=False)


@contextlib.contextmanager
def compiled_loop_preferred():
    """Within this block ``engine="auto"`` runs the compiled loop whatever the run's length (where numba is
    installed and the system has no D): for processes that simulate many short runs (the campaigns).

    Yields
    ------
    None
    """
    token = _PREFER_COMPILED.set(True)
    try:
        yield
    finally:
        _PREFER_COMPILED.reset(token)
MAX_VALUES = 250_000_000        # numbers in the trajectory's rows (2 GB of doubles)
MAX_GRID_BITS = 8192            # bits of the grid's common denominator (the exact times are integers over it)


class _Rows:
    """Collects trajectory rows (per row on the reference path, in bulk on the fast path)."""

    def __init__(self, with_observer: bool):
        self.obs = with_observer
        self.t, self.u, self.x, self.xh, self.p, self.ph, self.post = [], [], [], [], [], [], []
        self.k = []          # per row: the multiple of h its time is, -1 where not known (model/grid.py)

    def __call__(self, t_int, uu, xx, xhh, pp, php, post, k=-1):
        self.k.append((k,))
        self.t.append(t_int); self.u.append(np.atleast_2d(uu)); self.x.append(np.atleast_2d(xx))
        self.p.append(np.atleast_2d(pp)); self.post.append(np.atleast_1d(post))
        if self.obs:
            self.xh.append(np.atleast_2d(xhh)); self.ph.append(np.atleast_2d(php))

    def bulk(self, t_ints, uu, xx, xhh, pp, php, post, k):
        self.k.append(k)
        self.t.extend(t_ints); self.u.append(uu); self.x.append(xx); self.p.append(pp); self.post.append(post)
        if self.obs:
            self.xh.append(xhh); self.ph.append(php)

    def arrays(self):
        cat = lambda parts: np.concatenate(parts) if parts else None
        return (self.t, cat(self.u), cat(self.x), cat(self.xh) if self.obs else None, cat(self.p),
                cat(self.ph) if self.obs else None, cat(self.post).astype(bool), cat(self.k).astype(np.int64))


def _grid(t_end: Fraction, h: Fraction, breakpoints: Sequence[Fraction], starts=()) -> Grid:
    """The step grid {k h} U breakpoints U {t_end}, as integers over a common denominator D (so that sorting and
    searching are integer operations), with each row's multiple of h beside them (:mod:`.grid`)."""
    D = math.lcm(h.denominator, t_end.denominator)
    for b in (*breakpoints, *starts):
        D = math.lcm(D, b.denominator)
        if D.bit_length() > MAX_GRID_BITS:
            raise InputError(f"the exact grid's common denominator (of h, t_end and the input's breakpoints) exceeds "
                             f"{MAX_GRID_BITS} bits (limit MAX_GRID_BITS): write the breakpoints with smaller "
                             "denominators", key="input")
    return build_grid(t_end, h, breakpoints, D)


def _check_size(system: System, u, t_end: Fraction, h: Fraction, with_observer: bool, max_steps: int | None) -> None:
    """Refuse a run beyond MAX_STEPS steps or MAX_VALUES numbers, and a sine the grid aliases, before allocating."""
    from ..model.signals import SineInput

    limit = MAX_STEPS if max_steps is None else int(max_steps)
    steps = t_end / h
    n_bps = len(u.starts) if hasattr(u, "starts") else 0
    if steps + n_bps > limit:
        raise InputError(f"t_end / h = {float(steps):.3g} steps (and {n_bps} breakpoints) are beyond the limit "
                         f"MAX_STEPS = {limit}: a larger h or a shorter horizon, or raise the limit (simulate "
                         "--max-steps N, simulate(..., max_steps=N))", key="t_end")
    width = 2 + system.m + system.n * (3 if with_observer else 1) + 2 * system.l * (2 if with_observer else 1)
    if (steps + 2 * n_bps) * width > MAX_VALUES * max(1, limit // MAX_STEPS):
        raise InputError(f"{float(steps):.3g} rows of {width} numbers are beyond the limit MAX_VALUES = {MAX_VALUES} "
                         "(2 GB of doubles): a larger h or a shorter horizon", key="t_end")
    if isinstance(u, SineInput):
        for i, (_, omega, _) in enumerate(u.channels):
            if abs(float(omega) * float(h)) > math.pi / 2:
                raise InputError(f"channel {i}: omega h = {abs(float(omega) * float(h)):.3g} > pi/2: fewer than four "
                                 f"steps per period, so the grid aliases the sine (take h < {math.pi / 2 / abs(float(omega)):.3g})",
                                 key="h")


def _first_nonfinite(*arrays) -> int | None:
    """The first row holding inf or NaN in any of the arrays, or None."""
    bad = None
    for a in arrays:
        if a is None or not a.size:
            continue
        with np.errstate(over="ignore", invalid="ignore"):
            if np.isfinite(a.sum()):      # a sum is finite only if every term is (one that overflows: the rows below)
                continue
        rows = np.flatnonzero(~np.isfinite(a.reshape(a.shape[0], -1)).all(axis=1))
        if rows.size and (bad is None or rows[0] < bad):
            bad = int(rows[0])
    return bad


@single_blas_thread
def simulate(system: System, u: PiecewiseAffine, t_end, h, *, theta=1, x0=None, observer=None,
             xhat0=None, rho: SeparableMap | None = None, observer_rho: SeparableMap | None = None,
             y_at_jumps: str = "post", engine: str = "auto", observer_uses_D: bool = True,
             max_steps: int | None = None, noise: PiecewiseAffine | None = None,
             disturbance: PiecewiseAffine | None = None) -> Trajectory:
    """Simulate the plant (and, with ``observer=(L, K)``, the observer) on the exact grid (module docstring).

    Parameters
    ----------
    system : System
        The plant.
    u : PiecewiseAffine
        The input.
    t_end, h : rational
        Horizon and step; the grid is {k h} with every input breakpoint added (exact).
    theta : rational
        The theta of the scheme, in [1/2, 1].
    x0, xhat0 : sequence of numbers, optional
        Initial states (default: the system file's, else 0).
    observer : tuple, optional
        (L, K) of the observer; K may be None (basic observer).
    rho, observer_rho : SeparableMap, optional
        The maps (default: the system's).
    y_at_jumps : {"post", "pre"}
        Which output the observer uses at a jump ("pre" is a negative control of Lemma 6).
    engine : {"auto", "fast", "reference"}
        The compiled loop or the Python reference loop (its specification); auto: the reference loop up to
        ``AUTO_FAST_STEPS`` grid steps (where loading the compiled loop costs more than it saves), else the
        compiled one; inside :func:`compiled_loop_preferred` always the compiled one.
    observer_uses_D : bool
        False builds an observer that ignores D (a negative control of Remark 5).
    max_steps : int, optional
        The most grid steps allowed (default ``MAX_STEPS``; the trajectory's size limit ``MAX_VALUES`` grows with it).
    noise : PiecewiseAffine, optional
        Measurement noise v (p components): the observer reads y = C x + v (also in its constraint, through K).
    disturbance : PiecewiseAffine, optional
        The plant's disturbance d: x' = ... + Bd d (the system's ``Bd``); the observer does not see it.

    Returns
    -------
    Trajectory

    Raises
    ------
    InputError
        For bad parameters (naming them), and a run beyond ``MAX_STEPS``/``MAX_VALUES`` or a sine the grid aliases
        (omega h > pi/2), refused before anything is allocated.
    StepError
        When a one-step problem has no solution or solutions giving different states.
    NonFiniteTrajectory
        When the state leaves the doubles (inf or NaN); its ``trajectory`` keeps the rows before.

    References
    ----------
    Brogliato & Heemels, Section 6 (Moreau's time-stepping, [1], [30]).
    """
    t_end, h = Fraction(t_end), Fraction(h)
    if h <= 0 or t_end <= 0:
        raise InputError(f"h={h} and t_end={t_end} must be > 0", key="h")
    if not Fraction(1, 2) <= Fraction(theta) <= 1:
        raise InputError(f"theta={theta} must be in [1/2, 1]", key="theta")
    theta_f = float(Fraction(theta))
    if u.dim != system.m:
        raise InputError(f"the input has {u.dim} components, the system has m = {system.m}", key="u")
    _check_size(system, u, t_end, h, observer is not None, max_steps)
    x0 = np.array([float(v) for v in (x0 if x0 is not None else (system.x0 or [0] * system.n))], dtype=float)
    if x0.shape != (system.n,):
        raise InputError(f"x0 has {x0.size} entries, expected n = {system.n}", key="x0")
    plant_part = plant_of(system, rho)
    obs_part = None
    if observer is not None:
        L, K = observer
        obs_part = observer_of(system, L, K, observer_rho or rho, use_D=observer_uses_D)
    m_user = system.m
    if noise is not None or disturbance is not None:
        u, plant_part, obs_part = _perturbed(system, u, t_end, noise, disturbance, plant_part, obs_part)
    plant = Stepper(plant_part, theta_f, n_avg=u.dim)
    C = system.num("C")
    obs, xh = None, None
    if observer is not None:
        obs = Stepper(obs_part, theta_f, n_avg=u.dim)
        xh = np.array([float(v) for v in (xhat0 if xhat0 is not None else (system.xhat0 or [0] * system.n))])
        if xh.shape != (system.n,):
            raise InputError(f"xhat0 has {xh.size} entries, expected n = {system.n}", key="xhat0")
    bps = u.breakpoints(t_end)
    grid = _grid(t_end, h, bps, u.starts)
    grid_ints, denom = grid.ints, grid.D
    jump_times = set(u.jumps(t_end))
    jumps: list[Jump] = []
    m_l = plant.part.G.shape[1]          # multipliers of the internal form (r rows for a polyhedron)
    record = _Rows(obs is not None)

    def v_obs(uu, xx):
        return np.concatenate([uu, C @ xx])

    # t = 0: project an inadmissible initial state and log the jump (never absorb it into a step)
    u0p = u.float_right(Fraction(0))
    x = x0
    record(0, u0p, x, xh if obs else None, np.zeros(m_l), np.zeros(m_l), False, 0)
    x_new, pj = plant.jump(x, u0p)
    xh_new, pjh = None, np.zeros(m_l)
    if obs is not None:
        xh_new, pjh = obs.jump(xh, v_obs(u0p, x_new))
    if np.any(x_new != x) or (obs is not None and np.any(xh_new != xh)):
        jumps.append(Jump(Fraction(0), x, x_new, xh if obs else None, xh_new))
        x = x_new
        if obs is not None:
            xh = xh_new
        record(0, u0p, x, xh if obs else None, pj, pjh, True, 0)
    if engine not in ("auto", "fast", "reference"):
        raise InputError(f"engine={engine!r} must be auto, fast or reference", key="engine")
    # auto: short runs stay in Python (loading numba and its cached loop costs about 0.6 s, 2000 reference steps)
    use_fast = engine == "fast" or (engine == "auto" and (len(grid_ints) > AUTO_FAST_STEPS or _PREFER_COMPILED.get())
                                    and _numba_available())
    if use_fast:
        _fast_loop(plant, obs, grid, jump_times, u, x, xh, C, theta_f, y_at_jumps == "post", record, jumps)
    else:
        if len(grid_ints) > 20_000:
            from ..progress import note
            note(f"simulating {len(grid_ints) - 1} steps in the Python reference loop")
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
                xh_post, pjh = xh, np.zeros(m_l)
                if obs is not None:
                    y_used = x_post if y_at_jumps == "post" else x
                    xh_post, pjh = obs.jump(xh, v_obs(upl, y_used))
                if np.any(x_post != x) or (obs is not None and np.any(xh_post != xh)):
                    jumps.append(Jump(t_next, x, x_post, xh if obs else None, xh_post))
                    x = x_post
                    if obs is not None:
                        xh = xh_post
                    record(i_next, upl, x, xh if obs else None, pj, pjh, True)
    below = sum(1 for a, b in zip(bps, bps[1:]) if float(a) == float(b))
    T, U, X, XH, P, PH, POST, KS = record.arrays()
    q_dim = 0 if disturbance is None else disturbance.dim
    traj = Trajectory(t_int=T, denom=denom, u=U[:, :m_user], x=X, xhat=XH, p=P, phat=PH, post_jump=POST, jumps=jumps,
                      h=float(h), theta=theta_f,
                      residual=max(plant.residual, obs.residual if obs else 0.0), breakpoints_below_double=below,
                      d=U[:, m_user:m_user + q_dim] if disturbance is not None else None,
                      v=U[:, m_user + q_dim:] if noise is not None else None, grid_k=KS, grid_h=h)
    bad = _first_nonfinite(X, XH, P, PH, U)
    if bad is not None:
        kept = traj.head(bad)
        raise NonFiniteTrajectory(
            f"the trajectory leaves the doubles (inf or NaN) at row {bad}, t = {Fraction(T[bad], denom)} (step "
            f"{bad}): the state overflowed (an unstable plant over a long horizon, or data too large); the "
            f"{bad} rows before it are kept", kept)
    return traj


def _exogenous(system: System, noise, disturbance) -> tuple[list, int]:
    """The perturbation's inputs, checked against the system: ([d] when a disturbance is given, then v, zeros
    without noise) and q, the disturbance's columns (0 without one).  The observer's widened input
    (:func:`_perturbed`) and the loop's (:func:`simulate_loop`) both put them in this order.

    Raises
    ------
    InputError
        A disturbance without the system's Bd, or a signal of the wrong dimension.
    """
    from ..model.signals import constant

    if disturbance is not None and system.Bd is None:
        raise InputError("a disturbance needs the system's disturbance channel Bd ([disturbance] Bd)", key="disturbance")
    q = 0 if disturbance is None else system.Bd.shape[1]
    if disturbance is not None and disturbance.dim != q:
        raise InputError(f"the disturbance has {disturbance.dim} components, Bd has {q} columns", key="disturbance")
    if noise is not None and noise.dim != system.p:
        raise InputError(f"the noise has {noise.dim} components, the output has p = {system.p}", key="noise")
    parts = [] if disturbance is None else [disturbance]
    return parts + [noise if noise is not None else constant([0] * system.p)], q


def _perturbed(system: System, u, t_end, noise, disturbance, plant_part, obs_part):
    """The input (u, d, v) and both parts with their input matrices widened for it: the plant gets Bd d and
    ignores v, the observer reads v beside y (B_o = [B, 0, L, L], E_o = [E, 0, K', K'] on (u, d, v, y), K' the
    constraint's K), so x_hat' = A x_hat + B u + L (C x + v - C x_hat) and z_hat reads K (C x + v)."""
    from dataclasses import replace

    from ..model.signals import stacked

    n, m, p = system.n, system.m, system.p
    parts, q = _exogenous(system, noise, disturbance)
    wide = stacked(u, *parts)
    Bd = system.num("Bd") if q else np.zeros((n, 0))
    r = plant_part.E.shape[0]
    plant_part = replace(plant_part, B=np.hstack([plant_part.B, Bd, np.zeros((n, p))]),
                         E=np.hstack([plant_part.E, np.zeros((r, q + p))]))
    if obs_part is not None:
        B, Ly = obs_part.B[:, :m], obs_part.B[:, m:]
        E, Ky = obs_part.E[:, :m], obs_part.E[:, m:]
        ro = E.shape[0]
        obs_part = replace(obs_part, B=np.hstack([B, np.zeros((n, q)), Ly, Ly]),
                           E=np.hstack([E, np.zeros((ro, q)), Ky, Ky]))
    return wide, plant_part, obs_part


def _numba_available() -> bool:
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def _fast_loop(plant, obs, grid: Grid, jump_times, u, x, xh, C, theta, y_post, record, jumps):
    """Run the compiled loop over ``grid`` and append its rows through ``record``."""
    from .fastloop import PartTables, Schedule, is_lcp, pack_pieces, run_loop

    grid_ints, D = grid.ints, grid.D
    K = len(grid_ints) - 1
    if K == 0:
        return
    step_idx, order = grid.steps()           # in int64 through the rows' multiples of h (model/grid.py)

    def tables(st, l_dim, nv):
        data = st.tables_for(order)
        M0 = st.part.H @ st.part.G
        pd = bool(np.all(np.linalg.eigvalsh(M0 + M0.T) > 0)) if M0.size else True
        ptype, pv, npieces = pack_pieces(st.part.rho)
        return PartTables(np.array([d[1] for d in data]), np.array([d[2] for d in data]),
                          np.array([d[3] for d in data]), np.array([d[4] for d in data]), np.array([d[5] for d in data]),
                          st.part.H, st.part.E, st.part.F, st.part.G, M0, pd and st.monotone, ptype, pv, npieces,
                          is_lcp(st.part.rho), st.may_jump)

    right, left = u.floats_on_grid(grid_ints, D, grid.k, grid.h)
    u_plus, u_minus = right[:-1], left[1:]
    jump_after = grid.rows_at(jump_times)[1:]
    u_jump = np.where(jump_after[:, None], right[1:], 0.0)
    n, l_dim = x.shape[0], plant.part.G.shape[1]
    hs = np.array([float(h) for h in order])
    pt = tables(plant, l_dim, u.dim)
    if obs is not None:
        ob, xh0 = tables(obs, l_dim, u.dim + C.shape[0]), xh
    else:      # a stand-in of the right types (numba compiles one signature); never used
        ob, xh0 = pt._replace(E=np.zeros((l_dim, u.dim + C.shape[0]))), np.zeros(n)
    from ..progress import phase
    cold = "" if run_loop.signatures else " (loading the compiled loop; its very first run compiles it, about 45 s)"
    with phase(f"simulating {K} steps{cold}"):
        X, XJ, P, PJ, XH, XHJ, PH, PHJ, jumped, status, res = run_loop(
            np.asarray(x, float), np.asarray(xh0, float), Schedule(step_idx, hs, jump_after, u_plus, u_minus, u_jump),
            pt, ob, obs is not None, C, y_post, float(theta))
    if status[0]:
        failure, stage, k = StepFailure(int(status[0])), Stage(int(status[1])), int(status[2])
        raise StepError(f"the {stage.problem} problem of the {stage.who} at t = {Fraction(grid_ints[k + 1], D)} "
                        f"{failure.describe()}")
    plant.residual = max(plant.residual, float(res[0]))   # measured by the compiled solver, like the reference
    has_obs = obs is not None
    # rows: the pre-jump row of every step, then a post-jump row where a jump happened
    ks = np.flatnonzero(jumped)
    pos = np.arange(K) + np.searchsorted(ks, np.arange(K), side="left")   # pre rows after earlier jumps
    post_pos = pos[ks] + 1
    total = K + len(ks)
    def merged(pre, postv):
        return interleaved_rows(pre, postv, ks, pos, post_pos)
    t_rows, prev = [], 1                      # the grid's list with each jump time repeated: slices, no row loop
    for k in ks:
        t_rows.extend(grid_ints[prev:k + 2])
        t_rows.append(grid_ints[k + 1])
        prev = k + 2
    t_rows.extend(grid_ints[prev:])
    rows_k = np.empty(total, dtype=np.int64)
    rows_k[pos] = grid.k[1:]
    rows_k[post_pos] = grid.k[1:][ks]
    for k in ks:
        jt = Fraction(grid_ints[k + 1], D)
        jumps.append(Jump(jt, X[k], XJ[k], XH[k] if has_obs else None, XHJ[k] if has_obs else None))
    flags = np.zeros(total, bool)
    flags[post_pos] = True
    record.bulk(t_rows, merged(u_minus, u_jump), merged(X, XJ), merged(XH, XHJ) if has_obs else None,
                merged(P, PJ), merged(PH, PHJ) if has_obs else None, flags, rows_k)


SLICED_JUMPS = 64       # interleaved_rows copies slices while jumps are at most 1 step in SLICED_JUMPS


def interleaved_rows(pre: np.ndarray, post: np.ndarray, ks: np.ndarray, pos: np.ndarray,
                     post_pos: np.ndarray) -> np.ndarray:
    """The rows of every step, with the post-jump row of each jumping step after its pre-jump row.

    Parameters
    ----------
    pre, post : numpy.ndarray
        Per step (rows), the pre-jump and the post-jump values.
    ks : numpy.ndarray
        The jumping steps, increasing.
    pos, post_pos : numpy.ndarray
        Where each step's pre-jump row and each jump's post-jump row go (``pos[i] = i + #{ks < i}``,
        ``post_pos = pos[ks] + 1``).

    Returns
    -------
    numpy.ndarray
        ``len(pre) + len(ks)`` rows.  Between jumps the rows are contiguous slices, copied as such when jumps
        are rare (Section 6 at h = 1e-4, 1.5M rows and 3 jumps: 21 ms a call against 31 ms for the scatter by
        ``pos``, cProfile of the command's 5 calls); with many jumps the scatter, which costs no Python per jump.
    """
    out = np.empty((len(pre) + len(ks),) + pre.shape[1:], dtype=pre.dtype)
    if len(ks) * SLICED_JUMPS > len(pre):
        out[pos] = pre
        out[post_pos] = post[ks]
        return out
    prev = 0
    for shift, k in enumerate(ks.tolist()):
        out[prev + shift:k + 1 + shift] = pre[prev:k + 1]
        out[k + 1 + shift] = post[k]
        prev = k + 1
    out[prev + len(ks):] = pre[prev:]
    return out


@single_blas_thread
def simulate_loop(system: System, M, L, K, t_end, h, *, theta=1, x0=None, xhat0=None,
                  rho: SeparableMap | None = None, engine: str = "auto", max_steps: int | None = None,
                  noise=None, disturbance=None) -> Trajectory:
    """Simulate the certainty-equivalence loop u = M x_hat: the plant and its observer (gains L, K) coupled
    through the feedback, as one system in xi = (x, e) (:func:`workbench.model.loops.closed_loop_system`, the
    E M terms kept).  The implicit step then uses u_{k+1} = M x_hat_{k+1}: the scheme of the discrete bound
    of theorems/direct_loop.py and theorems/theorem7.py.

    Parameters
    ----------
    system : System
        The plant.
    M, L, K : array_like or DomainMatrix
        Feedback and observer gains (K None: 0).
    t_end, h : rational
        Horizon and step.
    theta : rational
        The scheme's theta.
    x0, xhat0 : sequence of numbers, optional
        Initial states (default: the system file's, else 0).
    rho : SeparableMap, optional
        The plant's map (default: the system's); the loop runs it on w and on w_hat.
    engine : {"auto", "fast", "reference"}
        As in :func:`simulate`.
    max_steps : int, optional
        As in :func:`simulate`.
    noise, disturbance : PiecewiseAffine, optional
        Measurement noise v (the observer reads y = C x + v) and a disturbance d (x' = ... + B_d d), as in
        :func:`simulate` (the loop's exogenous input (d, v), :func:`workbench.model.loops.closed_loop_system`).

    Returns
    -------
    Trajectory
        Rows of x, x_hat = x - e, u = M x_hat, and the impulses of w (p) and of w_hat (p_hat).
    """
    from certificates import exact
    from ..model.loops import closed_loop_system
    from ..model.numbers import float_view
    from ..model.signals import constant
    from .parts import mapping_of

    m = exact.matrix(M) if isinstance(M, list) else M
    if noise is None and disturbance is None:
        loop, exogenous = closed_loop_system(system, M, L, K), constant([0])
    else:
        from ..model.signals import stacked
        parts, q = _exogenous(system, noise, disturbance)
        loop, exogenous = closed_loop_system(system, M, L, K, perturbed=True, disturbance=q > 0), stacked(*parts)
    base = rho or mapping_of(system)         # r complementarity rows for a polyhedral map, else the graphs
    x0 = [float(v) for v in (x0 if x0 is not None else (system.x0 or [0] * system.n))]
    xh0 = [float(v) for v in (xhat0 if xhat0 is not None else (system.xhat0 or [0] * system.n))]
    if len(x0) != system.n or len(xh0) != system.n:
        raise InputError(f"x0 and xhat0 need n = {system.n} entries", key="x0")
    xi0 = x0 + [a - b for a, b in zip(x0, xh0)]
    try:
        tr = simulate(loop, exogenous, t_end, h, theta=theta, x0=xi0, rho=SeparableMap(base.graphs + base.graphs),
                      engine=engine, max_steps=max_steps)
    except NonFiniteTrajectory as exc:
        raise NonFiniteTrajectory(str(exc), _loop_rows(exc.trajectory, system, m, len(base.graphs))) from None
    return _loop_rows(tr, system, m, len(base.graphs))


def _loop_rows(tr: Trajectory, system: System, m, l_dim: int) -> Trajectory:
    """The loop's trajectory in the plant's terms: x, x_hat = x - e, u = M x_hat, p and p_hat."""
    from ..model.numbers import float_view
    n = system.n
    x, e = tr.x[:, :n], tr.x[:, n:]
    xh = x - e
    u = xh @ float_view(m).T
    jumps = [Jump(j.t, j.x_pre[:n], j.x_post[:n], j.x_pre[:n] - j.x_pre[n:], j.x_post[:n] - j.x_post[n:])
             for j in tr.jumps]
    return Trajectory(t_int=tr.t_int, denom=tr.denom, u=u, x=x, xhat=xh, p=tr.p[:, :l_dim], phat=tr.p[:, l_dim:],
                      post_jump=tr.post_jump, jumps=jumps, h=tr.h, theta=tr.theta, residual=tr.residual,
                      breakpoints_below_double=0, grid_k=tr.grid_k, grid_h=tr.grid_h)
