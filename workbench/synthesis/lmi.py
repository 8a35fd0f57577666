"""The one module that talks to cvxpy (and through it to Clarabel or SCS).

Nothing here is trusted: it proposes floating-point candidates that
:mod:`workbench.certify` rounds, projects and hands to the kernel.

Solver statuses are mapped into a small vocabulary (cvxpy style):
``optimal``, ``optimal-inaccurate``, ``infeasible``, ``error`` (anything else).

Primal, LMI (30) homogenized.  The equality G^T P + K C = H fixes the scale of P, so a
normalization such as trace(P) <= n can cut off every solution.  We solve instead, in
(P, Z = P L, K, s, t),

    maximize t  s.t.  P - t I >= 0,  Q - t I >= 0,  G^T P + K C = s H,  trace P = 1,  s >= t,
    Q = -A^T P - P A + C^T Z^T + Z C,

which is scale free: (30) is feasible iff the optimum t* > 0, and then (P, Z, K)/s solves (30).
The equality is eliminated in orthogonal coordinates T (G = T [R; 0]): there G^T P = s H - K C fixes the first
l rows of T^T P T (affinely in s and K) and leaves its trailing block free (:func:`_equality_basis`), so the
interior-point solver sees no equality for the basic observer and only the l (l - 1) / 2 symmetry conditions on K
for the extended one, and the LMI stays sparse.  Clarabel gets a static regularization of 1e-6 (its default
1e-8 stops it with NumericalError at the first iteration on 6 of 9 users'-data extended problems at n = 40,
measured; with 1e-6 all 18 basic and extended problems solve to the same margins, to 3 digits).
Data are first scaled to unit spectral norm (A, G, H, C separately), an exact change of variables.

The gain eliminated (for Clarabel and the other interior-point solvers, where l <= p < n; SCS keeps the form
above).  Let N and Rc be orthonormal bases of ker C and of range C^T, so [N Rc] is orthogonal, and
M = -(A^T P + P A) - 2 nu P.  Then Q - 2 nu P = M + C^T Z^T + Z C, and

* for every Z, N^T (M + C^T Z^T + Z C) N = N^T M N (C N = 0), so lambda_min(Q - 2 nu P) <= lambda_min(N^T M N)
  (the smallest eigenvalue of a compression by orthonormal columns is at least the matrix's);
* the Z of :func:`output_injection` attains it: with W = Z C Rc (Z = W (C Rc)^-1, C Rc = the invertible
  p x p block of C in these coordinates) one has Z C [N Rc] = [0 W], hence
  [N Rc]^T (M + C^T Z^T + Z C) [N Rc] = [[M11, M12 + N^T W], [M12^T + W^T N, M22 + Rc^T W + W^T Rc]] with
  Mij the blocks of M; W = -N M12 + Rc (sigma I - M22) / 2 makes it diag(M11, sigma I), whose smallest
  eigenvalue is lambda_min(M11) for sigma = lambda_min(M11).

So max over Z of lambda_min(Q - 2 nu P) = lambda_min(N^T M N): the LMI in (P, Z) and the LMI N^T M N - t I >= 0 in
P alone have the same optimal margin t for each P, and (30) is feasible iff the second is.  The equality
G^T P + K C = s H with K free says exactly that the rows of G^T P - s H vanish on ker C (the row space of C is
the annihilator of ker C), i.e. G^T P N = s H N, after which K = (s H - G^T P) C^+ is exact.  In the coordinates
x = S x', S = [Q_G, W, N] (G = Q_G R; W an orthonormal basis of the complement of range G + ker C, which is
direct when l <= p and G, C are in general position), P' = S^T P S has G^T P N = R^T P'[:l, p:] and
N^T M N = (S^T M S)[p:, p:] = -(A'^T P' + P' A')[p:, p:] - 2 nu P'[p:, p:], A' = S^-1 A S: the equality fixes a
block of P' (the basic observer's G^T P = s H its first l rows, R^T P'[:l, :] = s H S), and the reduced LMI keeps
the sparsity of the coordinate form (each entry depends on O(n) unknowns; a dense basis N would make every entry
depend on all of them).  P' - t I >= 0 and trace P' = 1 replace P - t I >= 0 and trace P = 1 (any positive
normalization fixes the homogenization's scale; the kernel judges the rounded P, L, K in the plant's
coordinates).  The solver sees n - p fewer rows in the second cone, no Z and no equality: on the users'-data
extended observer at n = 60 (l = p = 6) one Clarabel solve took 18 s instead of 30 s (docs/benchmarks.md).

Dual (theorem of alternatives, see :mod:`certificates.checks`): W1, W2 >= 0, Y with
W1 = A W2 + W2 A^T + (G Y + Y^T G^T)/2, W2 C^T = 0, (K free) Y C^T = 0,
trace(W1 + W2) = 1, minimizing <Y, H>.
"""
from __future__ import annotations

import threading
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["LmiResult", "DualResult", "FeedbackResult", "solve_observer_lmi", "solve_observer_dual", "map_status",
           "solve_state_feedback_lmi", "solve_state_feedback_dual", "solve_observer_lmi_43", "LoopStep",
           "loop_storage_step", "loop_gain_step", "maximize_rate", "NoiseGainResult", "solve_noise_gain_lmi",
           "kernel_coordinates", "output_injection", "balancing", "scaled_plant", "plant_candidate",
           "margin_unresolved", "solve_record", "TIGHT_RETRY_BELOW", "TIGHT_CLARABEL", "TIGHT_FEEDBACK_CLARABEL"]

_STATUS = {
    "optimal": "optimal",
    "optimal_inaccurate": "optimal-inaccurate",
    "infeasible": "infeasible",
    "infeasible_inaccurate": "infeasible",
}


# The synthesis of an n-state certificate solves SDPs whose memory grows like n^4 in the interior-point
# solvers (Clarabel: about 4 GB at n = 100, MEASUREMENTS.md); beyond this size certify refuses at once
# rather than exhaust the machine.  verify has the kernel's own, larger limits.
MAX_SYNTHESIS_STATES = 160


def check_synthesis_size(n: int, tried: str = "") -> None:
    """Refuse an SDP beyond MAX_SYNTHESIS_STATES (InputError on ``matrices.A``); ``tried`` says what was tried first."""
    from ..errors import InputError
    if n > MAX_SYNTHESIS_STATES:
        raise InputError(f"n = {n} exceeds the synthesis limit MAX_SYNTHESIS_STATES = {MAX_SYNTHESIS_STATES} "
                         "(the LMI solvers' memory grows like n^4)" + (f"; {tried}" if tried else "") +
                         "; verify accepts certificates up to n = 512", key="matrices.A")


def map_status(cvxpy_status: str | None) -> str:
    """cvxpy's status in the workbench's vocabulary; unknown (unbounded, user_limit, None, ...) is ``error``.

    Parameters
    ----------
    cvxpy_status : str or None
        ``problem.status``.

    Returns
    -------
    str
        ``optimal``, ``optimal-inaccurate``, ``infeasible`` or ``error``.
    """
    return _STATUS.get(cvxpy_status or "", "error")


@dataclass
class LmiResult:
    """A float candidate of LMI (30) or (43): the solver's status and margin, and P, L, K (and Q for (43))."""
    status: str          # our vocabulary
    margin: float        # t* of the homogenized problem (> 0 means (30) looks feasible)
    P: np.ndarray | None = None
    L: np.ndarray | None = None
    K: np.ndarray | None = None
    solver: str = ""
    formulation: str = ""   # "P and L" or, the gain eliminated (module docstring), "P alone, L explicit"
    # L is the explicit injection P^-1 Z of a designed Z: the rounding then solves for L again with the rounded,
    # projected P (workbench.synthesis.observer.rounded_candidate), which keeps P L = Z where P is ill-conditioned
    refit_gain: bool = False


@dataclass
class DualResult:
    """Float multipliers of an alternative (W1, W2, Y) and the value of <Y, H> (or <Y, G^T>)."""
    status: str
    value: float         # <Y, H> at the optimum (<= 0 suggests infeasibility of (30))
    W1: np.ndarray | None = None
    W2: np.ndarray | None = None
    Y: np.ndarray | None = None
    solver: str = ""


def _norm(x: np.ndarray) -> float:
    v = float(np.linalg.norm(x, 2)) if x.size else 0.0
    return v if v > 0 else 1.0


def _solve(problem, solvers, defaults: dict | None = None) -> tuple[str, str]:
    """Solve with each solver in turn until one gives a status other than ``error``; log every solve.

    ``defaults`` ({NAME: {option: value}}) are this problem's own settings, under the user's options.

    A solver failure (cvxpy's SolverError: a numerical breakdown) is not evidence of anything and the next
    solver is tried; an option the solver rejects (TypeError / ValueError) is the user's error."""
    import time

    import cvxpy as cp

    from .solvers import solver_choice

    from ..progress import phase

    choice = solver_choice(solvers)
    last = "error"
    size = sum(v.size for v in problem.variables())
    for name in choice.names:
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings(), phase(f"solving an SDP with {name} ({size} unknowns)"):
                warnings.simplefilter("ignore")
                # warm_start=False: a problem solved again (the alternation's, with new parameters) gets a fresh
                # solver, so its answer does not depend on what it solved before
                problem.solve(solver=name, warm_start=False, **choice.options_for(name, defaults))
        except (TypeError, ValueError) as exc:
            if "setting" in str(exc) or "keyword" in str(exc) or "option" in str(exc):
                raise InputError(f"{name}: {exc}", key="--solver-opt") from None
            choice.log.append((name, "error", time.perf_counter() - t0))
            continue
        except cp.error.SolverError:
            choice.log.append((name, "error", time.perf_counter() - t0))
            continue
        last = map_status(problem.status)
        choice.log.append((name, last, time.perf_counter() - t0))
        if last != "error":          # an inaccurate Clarabel point is still better than SCS's (MEASUREMENTS.md)
            return last, name
    return last, choice.names[-1]


def solve_observer_lmi(A, G, H, C, *, extended: bool, solvers=("CLARABEL", "SCS"), rate: float = 0.0,
                       like: "LmiResult | None" = None, reuse: bool = False, eliminate_gain: bool = True,
                       tight: bool = False, balanced: bool = True) -> LmiResult:
    """Search (30) for P > 0, L and (extended) K, maximizing the homogenized margin (module docstring): one solve.

    ``like`` is a previous candidate whose rounding did not verify: the data are then scaled by its Jacobi
    scaling x = diag(P)^{-1/2} x' (an exact similarity, like the balancing), so that the new P is near the
    identity's scale and the solver's tolerance is small against its margin.

    Parameters
    ----------
    A, G, H, C : array_like
        The plant (floats).
    extended : bool
        K free (extended observer) or K = 0.
    solvers : sequence of str
        cvxpy solver names.
    rate : float
        The rate nu asked for (Q - 2 nu P >= t I).
    like : LmiResult, optional
        A previous candidate to scale by.
    reuse : bool
        Keep the problem compiled for this plant and re-solve it at the new rate (the rate a cvxpy Parameter):
        for :func:`maximize_rate`'s many solves of one plant (Section 6: 4.2 s -> 3.1 s, docs/benchmarks.md).
    eliminate_gain : bool
        Solve for P alone where that applies (module docstring, "The gain eliminated"; L then from
        :func:`output_injection`).  False keeps Z = P L an unknown of the solve: the direct route starts its
        alternation from that L, the interior point's, which is the better start there (on the 3-state
        users'-data loops of its tests the first storage step has t = 0.30 and -31 from it, -61 and -254 from the
        explicit L).
    tight : bool
        Ask Clarabel for TIGHT_CLARABEL's tolerances (under the user's options): for a margin the default solve
        could not tell from zero (:func:`margin_unresolved`).
    balanced : bool
        Scale the data by :func:`balancing` first (without ``like``).  False solves in the plant's own coordinates:
        a balancing that stretches one state by 2^11 leaves the normalization trace P' = 1 on that state and the
        margin near zero (TIGHT_RETRY_BELOW's comment).

    Returns
    -------
    LmiResult
    """
    d = None if balanced else np.ones(np.shape(A)[0])
    if like is not None and like.P is not None:
        d = 1.0 / np.sqrt(np.clip(np.diag(like.P), 1e-300, None))
    return _solve_observer_lmi(A, G, H, C, extended=extended, solvers=solvers, d=d, rate=rate, reuse=reuse,
                               eliminate_gain=eliminate_gain, first=like is None, tight=tight)


def solve_record(result: "LmiResult | FeedbackResult", since: float) -> dict:
    """What a certificate's provenance records of a further solve (rescaled, or a retry): solver, status, margin and
    the seconds since ``since`` (a ``time.perf_counter()`` reading taken before it).

    Parameters
    ----------
    result : LmiResult or FeedbackResult
    since : float

    Returns
    -------
    dict
    """
    import time

    return {"solver": result.solver, "solver_status": result.status, "homogenized_margin": result.margin,
            "seconds": round(time.perf_counter() - since, 4)}


def margin_unresolved(result: "LmiResult") -> bool:
    """True when a solve's margin t is within TIGHT_RETRY_BELOW of zero: below what Clarabel's default tolerances
    (1e-8 on feasibility and gap) can tell from 0 (the constant's comment), whether or not it gave a candidate.

    Parameters
    ----------
    result : LmiResult

    Returns
    -------
    bool
    """
    return -TIGHT_RETRY_BELOW < result.margin < TIGHT_RETRY_BELOW


def _solve_observer_lmi(A, G, H, C, *, extended: bool, solvers, d=None, rate: float = 0.0,
                        reuse: bool = False, eliminate_gain: bool = True, first: bool = True,
                        tight: bool = False) -> LmiResult:
    import cvxpy as cp

    A, G, H, C = (np.asarray(x, dtype=float) for x in (A, G, H, C))
    n, l_dim, p = A.shape[0], G.shape[1], C.shape[0]
    d = balancing(A) if d is None else d
    (As, Gs, Hs, Cs), norms = scaled_plant(A, G, H, C, d)
    na = norms[0]
    from .solvers import solver_choice

    # the coordinates of ker C (below) for an interior-point solver; SCS, first-order, converges more slowly in
    # them (non-orthogonal coordinates: 7.5 s against 3.4 s on the users'-data basic observer at n = 40)
    coords = (kernel_coordinates(Gs, Cs, Hs, extended=extended)
              if eliminate_gain and solver_choice(solvers).names[0] != "SCS" else None)
    if coords is not None:
        formulation = "P alone, L explicit"
        build = lambda nu: _kernel_problem(As, Gs, Hs, Cs, extended, nu, coords)
    else:
        formulation = "P and L"
        build = lambda nu: _observer_problem(As, Gs, Hs, Cs, extended, nu)
    if reuse:      # the same problem at many rates (maximize_rate): built once, the rate a cvxpy Parameter
        prob, rate_par, t, s, candidate = _step_problem(
            f"observer-{extended}-{formulation}", (As, Gs, Hs, Cs), lambda: build(cp.Parameter(nonneg=True)))
        rate_par.value = rate / na
    else:
        prob, _, t, s, candidate = build(rate / na)
    loose = coords is not None and first and n >= LOOSE_TOLERANCE_STATES
    defaults = TIGHT_CLARABEL if tight else _FIRST_SOLVE_CLARABEL if loose else None
    status, solver = _solve(prob, solvers, defaults=defaults)

    def no_candidate(margin: float) -> LmiResult:
        return LmiResult(status=status, margin=margin, solver=solver, formulation=formulation)

    if status not in ("optimal", "optimal-inaccurate") or t.value is None:
        return no_candidate(float("nan"))
    tv, sv = float(t.value), float(s.value)
    if tv <= 0 or sv <= 0:
        return no_candidate(tv)
    try:
        with np.errstate(all="ignore"):
            P0, Z0, K0 = candidate()
    except np.linalg.LinAlgError:
        return no_candidate(tv)
    back = plant_candidate(P0, Z0, K0, sv, d, norms, (l_dim, p))
    if back is None:
        return no_candidate(tv)               # s ~ 0: the margin is roundoff, not a P
    Pv, Lv, Kv = back
    return LmiResult(status=status, margin=tv, P=Pv, L=Lv, K=Kv, solver=solver, formulation=formulation)


def _observer_problem(As, Gs, Hs, Cs, extended: bool, rate):
    """The homogenized (30) of the module docstring on scaled data, at ``rate`` (a float, or a cvxpy Parameter
    when the problem is re-solved at many rates): (problem, rate, t, s, candidate), candidate() the solution's
    (P, Z, K) in the scaled data's coordinates (K None for the basic observer), back from the orthogonal
    coordinates the equality was eliminated in."""
    import cvxpy as cp

    n, l_dim, p = As.shape[0], Gs.shape[1], Cs.shape[0]
    Z = cp.Variable((n, p))
    t = cp.Variable()
    s = cp.Variable()
    K = cp.Variable((l_dim, p)) if extended else None
    basis = _equality_basis(Gs, Hs, extended=extended)
    T = None
    if basis is None:
        P = cp.Variable((n, n), symmetric=True)
        eqs = [Gs.T @ P + (K @ Cs if extended else 0) == s * Hs]
    else:                                     # G^T P = s H - K C solved exactly, in orthogonal coordinates (below)
        T, fixed, rt_inv = basis
        As, Cs = T.T @ As @ T, Cs @ T
        top = s * fixed if not extended else s * fixed - rt_inv @ K @ Cs     # the first l rows of T^T P T
        corner = top[:, :l_dim]
        eqs = []
        if extended and l_dim > 1:            # (s H - K C) G symmetric: the equality's solvability, linear in K
            eqs = [cp.upper_tri(corner) == cp.upper_tri(corner.T)]
        corner = (corner + corner.T) / 2
        free = n - l_dim
        X = cp.Variable((free, free), symmetric=True) if free else None
        P = corner if X is None else cp.bmat([[corner, top[:, l_dim:]], [top[:, l_dim:].T, X]])
    Qx = -(As.T @ P + P @ As) + Cs.T @ Z.T + Z @ Cs
    Q = (Qx + Qx.T) / 2
    Ps = (P + P.T) / 2
    cons = [Ps - t * np.eye(n) >> 0, Q - 2 * rate * Ps - t * np.eye(n) >> 0, *eqs, cp.trace(P) == 1,
            s >= t, t <= 1]

    def candidate():
        Pv, Zv = np.asarray(P.value, dtype=float), Z.value
        if T is not None:                     # back from the orthogonal coordinates: P = T P' T^T, Z = T Z'
            Pv, Zv = T @ Pv @ T.T, T @ Zv
        return Pv, Zv, None if K is None else K.value

    return cp.Problem(cp.Maximize(t), cons), rate, t, s, candidate


def _equality_basis(G: np.ndarray, H: np.ndarray, *, extended: bool = False):
    """Orthogonal coordinates in which G^T P = H (- K C) fixes the first l rows of P, or None when G lacks full
    column rank or (basic) H G is not symmetric (then no symmetric P solves it, or the general equality constraint
    is kept).

    Extended (K free): the same coordinates give P'[:l, :] = R^-T (s H' - K C'), C' = C T, affine in (s, K); the
    l x l corner must be symmetric, l (l - 1) / 2 linear equations in K (the solvability of G^T P = s H - K C), which
    stay as equality constraints: at n = 60 with l = p = 6 that is 15 equations instead of 360.

    With the complete QR factorization G = T [R; 0] (T orthogonal, R l x l invertible), P' = T^T P T and
    H' = H T, the equality reads R^T P'[:l, :] = H', i.e. P'[:l, :] = R^-T H' (returned as ``fixed``, l x n),
    whose l x l block R^-T H T[:, :l] = R^-T (H G) R^-1 is symmetric exactly when H G is; the rest of P',
    the (n - l) x (n - l) block X, is free.  T being orthogonal, P' - t I >= 0 and T^T Q T - t I >= 0 are
    P - t I >= 0 and Q - t I >= 0, trace P' = trace P, and (30) in the primed data A' = T^T A T, C' = C T,
    Z' = T^T Z is (30) itself.  Eliminating the equality leaves the interior-point solver a strictly feasible
    problem in fewer variables (for l = n, P is fixed up to scale), where keeping it made Clarabel stop
    "optimal-inaccurate" on margins near 1e-6; and in these coordinates every entry of the LMI still depends
    on O(n) variables (a dense null-space basis V in P = P0 + V X V^T made every entry depend on all of X:
    at n = 50 one Clarabel solve took 101 s instead of a few).

    Returns
    -------
    tuple of numpy.ndarray or None
        (T, fixed = R^-T H T, R^-T).
    """
    l_dim = G.shape[1]
    if np.linalg.matrix_rank(G) < l_dim:
        return None
    hg = H @ G
    if not extended and np.linalg.norm(hg - hg.T) > 1e-12 * max(1.0, np.linalg.norm(hg)):
        return None
    T, R = np.linalg.qr(G, mode="complete")
    rt_inv = np.linalg.inv(R[:l_dim, :].T)
    fixed = rt_inv @ (H @ T)
    if not extended:
        corner = fixed[:, :l_dim]
        fixed[:, :l_dim] = (corner + corner.T) / 2
    return T, fixed, rt_inv


# the coordinates of ker C are used while cond(S) stays below this: P' = S^T P S, and the solver's tolerance on P'
# is at most cond(S)^2 times larger on P (the measured users' data: cond(S) = 20 to 90 at n = 20 to 100)
KERNEL_COORDINATES_MAX_COND = 1e3

# The first solve of (30) in P alone from LOOSE_TOLERANCE_STATES states on asks Clarabel for 1e-7 instead of its
# default 1e-8 (feasibility and gap): its last iterations only refine a point already accurate to a small fraction
# of the margin t (about 1e-5 on the users' data there), and the kernel judges the rounded candidate whatever the
# tolerance.  A candidate that does not verify is solved again, rescaled, at Clarabel's defaults.  Users'-data
# extended observer, n = 60 (2026-12-22, whole process, old and new clones, medians of 3): 23.0 s -> 19.7 s, 18 -> 16
# iterations; the same digits and statuses at n = 20, 40 (8 systems), 60 (docs/benchmarks.md).
LOOSE_TOLERANCE_STATES = 40
_FIRST_SOLVE_CLARABEL = {"CLARABEL": {"tol_feas": 1e-7, "tol_gap_abs": 1e-7, "tol_gap_rel": 1e-7}}

# A first solve of (30) whose margin t is within TIGHT_RETRY_BELOW (10x Clarabel's default tolerances of 1e-8) of
# zero, and whose candidate (if any) no rounding made exact, has not decided anything.  Where the Farkas search does
# not prove it infeasible (Example 1's family has t ~ 0 too, and is proved so), certify_observer solves it once more,
# in the plant's own coordinates (no balancing) at TIGHT_CLARABEL's 1e-11.  Found by test_hard_problems_certify under
# random seeds (its three plants are tests of the retry):
# * C = 0, the slowest mode decaying at 6.7e-8, witness eig(Q0) >= 1e-8 against eig(P0) <= 4, the balancing
#   stretching x1 by 2048 (its row in A of order 1, its column of order 1e-7, so that trace P' = 1 sits on
#   p'11 = 2048^2 p11): t = -1.6e-10 balanced at the defaults, 2.3e-11 balanced at 1e-11, 2.6e-10 unbalanced at the
#   defaults, 4.6e-10 unbalanced at 1e-11;
# * C = 0, witness eig(Q0) = 1e-6 against eig(P0) <= 3 (the margin the strategy's docstring names), x1 stretched by
#   2048 too: t = -2.4e-12 balanced at the defaults, -1.1e-15 balanced at 1e-11, 7.1e-8 unbalanced at either (the
#   plain LMI's optimum: 1.4e-7);
# * C != 0: t = 8.6e-9 with a candidate, and 1.1e-7 with the rescaled solve's, that no rounding made exact up to 16
#   digits; the retry's candidate (t = 3.8e-11 unbalanced) verifies at 8.
TIGHT_RETRY_BELOW = 1e-7
TIGHT_CLARABEL = {"CLARABEL": {"tol_feas": 1e-11, "tol_gap_abs": 1e-11, "tol_gap_rel": 1e-11}}

# The state-feedback LMI's retry (certify_state_feedback, after the Farkas search, when no rounding verified):
# tolerances of 1e-11 and Clarabel's own static regularization of 1e-8 in place of the workbench's 1e-6
# (solvers._CLARABEL_DEFAULTS).  On 1000 plants feasible by construction (a scratch strategy like
# observer_problems': Q0 scaled down to 1e-6, states scaled by 10^+-1, n <= 6), 11 rounded candidates did not verify
# at the defaults, with margins t from 1e-10 to 3.3e-7; the tolerances alone verified 6 of them, the regularization
# alone 8, both together all 11.
TIGHT_FEEDBACK_CLARABEL = {"CLARABEL": {**TIGHT_CLARABEL["CLARABEL"], "static_regularization_constant": 1e-8}}


# SCS's tolerance for the modal Lyapunov form: its stopping test is relative to the data's and the iterate's largest
# entries, and the margin there is about 1e-3 of them (users' data, basic, n = 100: t = 8e-4 with trace Yh = m)
MODAL_EPS = 1e-6


def modal_lyapunov_lmi(lam: np.ndarray, m0: np.ndarray, *, eps: float = MODAL_EPS, solvers=("SCS",)):
    """Maximize t over symmetric Yh and s >= 0 subject to Yh - t I >= 0, s m0 - (lam^T Yh + Yh lam) - t I >= 0,
    trace Yh = m: the homogenized Lyapunov inequality of :mod:`workbench.synthesis.zero_dynamics` (module
    docstring, "the modal SDP") in the block modal coordinates of A_kk (:func:`workbench.synthesis.zero_dynamics.
    modal_basis`), where lam is block diagonal and entry (i, j) of the second cone reads only the entries of Yh in
    the rows of i's block and the columns of j's (four for blocks of size 2).  One SCS solve (its linear system then
    almost diagonal: the cost is the two eigenvalue problems per iteration).

    Parameters
    ----------
    lam : numpy.ndarray
        m x m, block diagonal (a real block modal form).
    m0 : numpy.ndarray
        m x m symmetric, the fixed part of M in the same coordinates (scaled to unit norm by the caller).
    eps : float
        SCS's eps_abs and eps_rel.
    solvers : sequence of str or SolverChoice
        SCS, or a :class:`workbench.synthesis.solvers.SolverChoice` naming it (its log then records the solve).

    Returns
    -------
    tuple or None
        (Yh, s, t, status), or None when SCS gives no solution with t > 0 and s > 0.
    """
    import cvxpy as cp
    import scipy.sparse as sp

    m = lam.shape[0]
    Yh = cp.Variable((m, m), symmetric=True)
    t, s = cp.Variable(), cp.Variable(nonneg=True)
    ls = sp.csr_matrix(lam)
    mx = s * m0 - (ls.T @ Yh + Yh @ ls)
    prob = cp.Problem(cp.Maximize(t), [Yh - t * np.eye(m) >> 0, (mx + mx.T) / 2 - t * np.eye(m) >> 0,
                                       cp.trace(Yh) == m])
    status, _ = _solve(prob, solvers, defaults={"SCS": {"eps_abs": eps, "eps_rel": eps}})
    if status not in ("optimal", "optimal-inaccurate") or t.value is None or s.value is None:
        return None
    if not (float(t.value) > 0 and float(s.value) > 0):
        return None
    return np.asarray(Yh.value, dtype=float), float(s.value), float(t.value), status


def kernel_coordinates(Gs: np.ndarray, Cs: np.ndarray, Hs: np.ndarray, *, extended: bool):
    """S = [Q_G, W, N] of the module docstring (orthonormal bases of range G, of the rest, of ker C) with the
    triangular R of G = Q_G R and an orthonormal basis Rc of range C^T, or None where the formulation does not
    apply: l > p (range G and ker C then meet), p = n (no kernel), C without full row rank, no symmetric P solves
    the basic equality (H G not symmetric, :func:`_equality_basis`), or cond(S) > KERNEL_COORDINATES_MAX_COND.

    Parameters
    ----------
    Gs, Cs, Hs : numpy.ndarray
        The plant's G, C, H (scaled or not: the bases are orthonormal either way).
    extended : bool
        K free (the equality's rows on ker C only) or K = 0.

    Returns
    -------
    tuple of numpy.ndarray or None
        (S, R, N, Rc).
    """
    n, l_dim, p = Gs.shape[0], Gs.shape[1], Cs.shape[0]
    if not l_dim <= p < n or _equality_basis(Gs, Hs, extended=extended) is None:
        return None
    _, sing, vt = np.linalg.svd(Cs)
    if sing[-1] <= 1e-12 * sing[0]:
        return None
    Rc, N = vt[:p].T, vt[p:].T
    QG, R = np.linalg.qr(Gs)
    W = np.linalg.svd(np.hstack([QG, N]))[0][:, l_dim + n - p:]
    S = np.hstack([QG, W, N])
    if not np.linalg.cond(S) <= KERNEL_COORDINATES_MAX_COND:
        return None
    return S, R, N, Rc


def _kernel_problem(As, Gs, Hs, Cs, extended: bool, rate, coords):
    """The homogenized (30) with the observer gain eliminated (module docstring, "The gain eliminated"), in the
    coordinates ``coords`` = :func:`kernel_coordinates` of the same data: the same return as
    :func:`_observer_problem`, with Z of candidate() from :func:`output_injection` and (extended) K from the
    equality.

    The problem is handed to cvxpy as linear maps assembled here (scipy.sparse): vec P' = B z + s b0 with z the
    free entries of P' (one per symmetric pair) and b0 the entries the equality fixes, and vec of the reduced
    LMI = J (-(I (x) A'^T + A'^T (x) I) - 2 rate I) vec P', J the selection of the trailing (n - p) x (n - p)
    block (vec(X Y Z) = (Z^T (x) X) vec Y).  The same problem as written with cvxpy's matrix atoms, whose
    expression trees made cvxpy's compilation most of a small solve: one :func:`solve_observer_lmi` at n = 3,
    l = p = 1 took 63 ms before and takes 28 ms, with the same t to 10 digits (docs/benchmarks.md)."""
    import cvxpy as cp
    import scipy.sparse as sp

    n, l_dim, p = As.shape[0], Gs.shape[1], Cs.shape[0]
    S, R, N, Rc = coords
    Si = np.linalg.inv(S)
    Ap = Si @ As @ S
    rt_inv = np.linalg.inv(R.T)
    t, s = cp.Variable(), cp.Variable()
    b0 = np.zeros((n, n))                     # the entries of P' that s multiplies (column-major below)
    if extended:                              # G^T P N = s H N: the first l rows of P' on ker C; the rest is free
        fixed = rt_inv @ Hs @ N
        b0[:l_dim, p:] = fixed
        b0[p:, :l_dim] = fixed.T
        free = [(i, j) for j in range(p) for i in range(j + 1)]                       # P'[:p, :p]
        free += [(i, p + j) for j in range(n - p) for i in range(l_dim, p)]           # P'[l:p, p:]
        free += [(p + i, p + j) for j in range(n - p) for i in range(j + 1)]          # P'[p:, p:]
    else:                                     # G^T P = s H: the first l rows of P'
        fixed = rt_inv @ Hs @ S
        fixed[:, :l_dim] = (fixed[:, :l_dim] + fixed[:, :l_dim].T) / 2
        b0[:l_dim, :] = fixed
        b0[l_dim:, :l_dim] = fixed[:, l_dim:].T
        free = [(l_dim + i, l_dim + j) for j in range(n - l_dim) for i in range(j + 1)]
    rows = [i + n * j for i, j in free] + [j + n * i for i, j in free if i != j]
    cols = list(range(len(free))) + [k for k, (i, j) in enumerate(free) if i != j]
    B = sp.csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(n * n, len(free)))
    b0 = b0.reshape(-1, order="F")
    m = n - p
    eye = sp.identity(n, format="csc")
    J = sp.csc_matrix(np.eye(n)[:, p:])
    select = sp.kron(J.T, J.T, format="csc")                   # vec Y -> vec Y[p:, p:]
    # N^T (-(A^T P + P A) - 2 rate P) N, the trailing block of S^T (...) S = -(A'^T P' + P' A') - 2 rate P'
    # (symmetric entry for entry: (i, j) and (j, i) sum the same two products per unknown)
    # (format="csc": kron's default BSR format made this product 0.6 s of a 0.64 s build at n = 60)
    at = sp.csc_matrix(Ap.T)
    lyap = select @ -(sp.kron(eye, at, format="csc") + sp.kron(at, eye, format="csc"))
    z = cp.Variable(len(free))
    Pp = cp.reshape(B @ z + s * b0, (n, n), order="F")
    Mk = cp.reshape((lyap @ B) @ z + s * (lyap @ b0) - 2 * rate * ((select @ B) @ z + s * (select @ b0)), (m, m),
                    order="F")
    trace = np.eye(n).reshape(-1, order="F")
    cons = [Pp - t * np.eye(n) >> 0, Mk - t * np.eye(m) >> 0, (trace @ B) @ z + s * (trace @ b0) == 1, s >= t,
            t <= 1]

    def candidate():
        Pv = Si.T @ (B @ np.asarray(z.value, dtype=float) + float(s.value) * b0).reshape((n, n), order="F") @ Si
        Pv = (Pv + Pv.T) / 2
        nu = float(rate.value) if isinstance(rate, cp.Parameter) else float(rate)
        Zv = output_injection(-(As.T @ Pv + Pv @ As) - 2 * nu * Pv, Cs, N, Rc)
        Kv = None
        if extended:                          # K C = s H - G^T P, exact up to roundoff: its rows vanish on ker C
            Kv = np.linalg.lstsq(Cs.T, (float(s.value) * Hs - Gs.T @ Pv).T, rcond=None)[0].T
        return Pv, Zv, Kv

    return cp.Problem(cp.Maximize(t), cons), rate, t, s, candidate


def output_injection(M: np.ndarray, C: np.ndarray, N: np.ndarray, Rc: np.ndarray) -> np.ndarray:
    """Z with [N Rc]^T (M + C^T Z^T + Z C) [N Rc] = diag(N^T M N, sigma I), sigma = lambda_min(N^T M N): the smallest
    eigenvalue of M + C^T Z^T + Z C is that of N^T M N, the largest any Z can give (module docstring).

    Parameters
    ----------
    M : numpy.ndarray
        Symmetric n x n (here -(A^T P + P A) - 2 nu P).
    C : numpy.ndarray
        p x n, full row rank.
    N, Rc : numpy.ndarray
        Orthonormal bases of ker C (n x (n - p)) and of range C^T (n x p).

    Returns
    -------
    numpy.ndarray
        Z (n x p).
    """
    M = (M + M.T) / 2
    m11, m12, m22 = N.T @ M @ N, N.T @ M @ Rc, Rc.T @ M @ Rc
    sigma = float(np.linalg.eigvalsh(m11)[0])
    W = -N @ m12 + Rc @ ((sigma * np.eye(C.shape[0]) - m22) / 2)
    return W @ np.linalg.inv(C @ Rc)


def balancing(A: np.ndarray) -> np.ndarray:
    """Diagonal scaling d (powers of 2) with diag(d)^{-1} A diag(d) balanced (LAPACK gebal).

    Parameters
    ----------
    A : numpy.ndarray
        Square.

    Returns
    -------
    numpy.ndarray
        d (ones for a 1 x 1 or diagonal A).
    """
    from scipy.linalg import matrix_balance

    if A.shape[0] == 1 or not np.any(A - np.diag(np.diag(A))):
        return np.ones(A.shape[0])
    _, (scale, _perm) = matrix_balance(A, permute=False, separate=True)
    return np.asarray(scale, dtype=float)


def scaled_plant(A, G, H, C, d: np.ndarray):
    """The data (30) is solved on: the diagonal similarity x = diag(d) x' (exact for (30): P' = D P D, L' = D^-1 L,
    K unchanged), then A, G, H, C each divided by its spectral norm (a zero matrix by 1).

    Parameters
    ----------
    A, G, H, C : array_like
        The plant (floats).
    d : numpy.ndarray
        The similarity's diagonal (:func:`balancing`, or ones).

    Returns
    -------
    tuple
        ((As, Gs, Hs, Cs), (na, ng, nh, nc)): the scaled data and the four norms.
    """
    A, G, H, C = (np.asarray(x, dtype=float) for x in (A, G, H, C))
    A, G, H, C = A * (1 / d)[:, None] * d[None, :], G / d[:, None], H * d[None, :], C * d[None, :]
    norms = (_norm(A), _norm(G), _norm(H), _norm(C))
    return (A / norms[0], G / norms[1], H / norms[2], C / norms[3]), norms


def plant_candidate(P0, Z0, K0, s: float, d: np.ndarray, norms: tuple, k_shape: tuple):
    """(P, L, K) of the plant from a solution (P0, Z0 = P0 L0, K0) of the homogenized (30) on :func:`scaled_plant`'s
    data: divided by s, the norms and the similarity undone (G^T P + K C = H in the original data); K0 None means
    K = 0.  None where anything is not finite or P is singular (s ~ 0: the margin is roundoff, not a P).

    Parameters
    ----------
    P0, Z0 : numpy.ndarray
        P and Z = P L on the scaled data.
    K0 : numpy.ndarray or None
        K on the scaled data (None: the basic observer).
    s : float
        The homogenization's scale (1 for a candidate that is not homogenized).
    d : numpy.ndarray
        The similarity's diagonal.
    norms : tuple of float
        (na, ng, nh, nc) of :func:`scaled_plant`.
    k_shape : tuple of int
        (l, p), the shape of K.

    Returns
    -------
    tuple of numpy.ndarray or None
        (P, L, K).
    """
    na, ng, nh, nc = norms
    scale = s * ng / nh
    with np.errstate(all="ignore"):
        Pv = P0 / scale
        Zv = Z0 * (na / nc) / scale
        Kv = (K0 * ng / nc / scale) if K0 is not None else np.zeros(k_shape)
    Pv = (Pv + Pv.T) / 2
    if not (np.all(np.isfinite(Pv)) and np.all(np.isfinite(Zv)) and np.all(np.isfinite(Kv))):
        return None
    try:
        with np.errstate(all="ignore"):
            Lv = np.linalg.solve(Pv, Zv)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(Lv)):
        return None
    Pv = Pv / d[:, None] / d[None, :]        # back to the original coordinates
    Lv = Lv * d[:, None]
    return (Pv + Pv.T) / 2, Lv, Kv


def solve_observer_dual(A, G, H, C, *, extended: bool, solvers=("CLARABEL", "SCS")) -> DualResult:
    """The alternative of (30): multipliers proving infeasibility when <Y, H> <= 0 is reached.

    Parameters
    ----------
    A, G, H, C : array_like
        The plant.
    extended : bool
        Y C^T = 0 as well (K free).
    solvers : sequence of str
        cvxpy solver names.

    Returns
    -------
    DualResult
    """
    import cvxpy as cp

    A, G, H, C = (np.asarray(x, dtype=float) for x in (A, G, H, C))
    n, l_dim = A.shape[0], G.shape[1]
    W1 = cp.Variable((n, n), symmetric=True)
    W2 = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((l_dim, n))
    GY = G @ Y
    cons = [W1 >> 0, W2 >> 0, W1 == A @ W2 + W2 @ A.T + (GY + GY.T) / 2,
            W2 @ C.T == 0, cp.trace(W1) + cp.trace(W2) == 1]
    if extended:
        cons.append(Y @ C.T == 0)
    cons.append(cp.norm(Y, "fro") <= 1e3)   # keep the problem bounded when <Y, H> can be pushed down
    prob = cp.Problem(cp.Minimize(cp.sum(cp.multiply(Y, H))), cons)
    status, solver = _solve(prob, solvers)
    if status not in ("optimal", "optimal-inaccurate") or Y.value is None:
        return DualResult(status=status, value=float("nan"), solver=solver)
    return DualResult(status=status, value=float(prob.value), W1=W1.value, W2=W2.value, Y=Y.value,
                      solver=solver)


@dataclass
class FeedbackResult:
    """A float candidate of Theorem 6's LMI: status, margin, X = Px^{-1} and M."""
    status: str
    margin: float
    X: np.ndarray | None = None      # X = Px^{-1}
    M: np.ndarray | None = None
    solver: str = ""


def solve_state_feedback_lmi(A, B, G, H, E=None, *, solvers=("CLARABEL", "SCS"), rate: float = 0.0,
                             reuse: bool = False, tight: bool = False) -> FeedbackResult:
    """Theorem 6 with the loop's triple (A + B M, G, H + E M), linear in X = Px^{-1}, Y = M X.

    A X + X A^T + B Y + Y^T B^T < 0, H X + E Y = G^T, X > 0 (G^T Px = H + E M times X on the right),
    homogenized like (30): H X + E Y = s G^T, trace X = 1, maximize t with X >= t I, -(...) >= t I, s >= t.

    Parameters
    ----------
    A, B, G, H : array_like
        The plant.
    E : array_like, optional
        The feedthrough of u into z (0 by default).
    solvers : sequence of str
        cvxpy solver names.
    rate : float
        The rate nu asked for.
    reuse : bool
        Keep the problem compiled for this plant, the rate a cvxpy Parameter (:func:`maximize_rate`'s solves).
    tight : bool
        Ask Clarabel for TIGHT_FEEDBACK_CLARABEL's settings (under the user's options): the retry of
        :func:`workbench.synthesis.feedback.certify_state_feedback` when no rounding verified.

    Returns
    -------
    FeedbackResult
    """
    import cvxpy as cp

    A, B, G, H = (np.asarray(x, dtype=float) for x in (A, B, G, H))
    m = B.shape[1]
    E = np.zeros((G.shape[1], m)) if E is None else np.asarray(E, dtype=float)
    if reuse:
        prob, rate_par, (X, Y, t, s) = _step_problem("state-feedback", (A, B, G, H, E),
                                                     lambda: _feedback_problem(A, B, G, H, E, cp.Parameter()))
        rate_par.value = float(rate)
    else:
        prob, _, (X, Y, t, s) = _feedback_problem(A, B, G, H, E, rate)
    status, solver = _solve(prob, solvers, defaults=TIGHT_FEEDBACK_CLARABEL if tight else None)
    if status not in ("optimal", "optimal-inaccurate") or t.value is None or t.value <= 0 or s.value <= 0:
        return FeedbackResult(status=status, margin=float("nan") if t.value is None else float(t.value), solver=solver)
    Xv = X.value / s.value
    Xv = (Xv + Xv.T) / 2
    Mv = (Y.value / s.value) @ np.linalg.inv(Xv)
    return FeedbackResult(status=status, margin=float(t.value), X=Xv, M=Mv, solver=solver)


def _feedback_problem(A, B, G, H, E, rate):
    """The homogenized Theorem 6 LMI of :func:`solve_state_feedback_lmi` at ``rate`` (a float or a cvxpy
    Parameter): (problem, rate, (X, Y, t, s))."""
    import cvxpy as cp

    n, m = A.shape[0], B.shape[1]
    X = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((m, n))
    t, s = cp.Variable(), cp.Variable()
    Lx = A @ X + X @ A.T + B @ Y + Y.T @ B.T + 2 * rate * X
    Lx = (Lx + Lx.T) / 2
    eq = (H @ X + E @ Y == s * G.T) if np.any(E) else (H @ X == s * G.T)
    cons = [X - t * np.eye(n) >> 0, -Lx - t * np.eye(n) >> 0, eq, cp.trace(X) == 1, s >= t, t <= 1]
    return cp.Problem(cp.Maximize(t), cons), rate, (X, Y, t, s)


def solve_state_feedback_dual(A, B, G, H, E=None, *, solvers=("CLARABEL", "SCS")) -> DualResult:
    """The alternative of Theorem 6's LMI (certificates/control.py).

    W1, W2 >= 0, Y (l x n) with W1 = A^T W2 + W2 A + (H^T Y + Y^T H)/2, 2 B^T W2 + E^T Y = 0,
    trace(W1 + W2) = 1, minimizing <Y, G^T>.

    Parameters
    ----------
    A, B, G, H : array_like
        The plant.
    E : array_like, optional
        The feedthrough of u into z.
    solvers : sequence of str
        cvxpy solver names.

    Returns
    -------
    DualResult
    """
    import cvxpy as cp

    A, B, G, H = (np.asarray(x, dtype=float) for x in (A, B, G, H))
    n, l_dim, m = A.shape[0], G.shape[1], B.shape[1]
    E = np.zeros((l_dim, m)) if E is None else np.asarray(E, dtype=float)
    W1 = cp.Variable((n, n), symmetric=True)
    W2 = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((l_dim, n))
    HY = H.T @ Y
    cons = [W1 >> 0, W2 >> 0, W1 == A.T @ W2 + W2 @ A + (HY + HY.T) / 2, 2 * B.T @ W2 + E.T @ Y == 0,
            cp.trace(W1) + cp.trace(W2) == 1, cp.norm(Y, "fro") <= 1e3]
    prob = cp.Problem(cp.Minimize(cp.sum(cp.multiply(Y, G.T))), cons)
    status, solver = _solve(prob, solvers)
    if status not in ("optimal", "optimal-inaccurate") or Y.value is None:
        return DualResult(status=status, value=float("nan"), solver=solver)
    return DualResult(status=status, value=float(prob.value), W1=W1.value, W2=W2.value, Y=Y.value, solver=solver)


def solve_observer_lmi_43(A, G, H, C, D, *, extended: bool, solvers=("CLARABEL", "SCS")) -> LmiResult:
    """Remark 5: (A - LC, G, H - KC, D) strictly passive in the sense of (43), in P, Z = P L, K, Q.

    [[-A^T P - P A + C^T Z^T + Z C - Q, -P G + H^T - C^T K^T], [., D + D^T]] >= t I, P, Q >= t I; (43) is not
    homogeneous (H is fixed), so P is bounded by trace P <= 1e4 n.  A second stage keeps half the margin and
    takes the smallest gains.

    Parameters
    ----------
    A, G, H, C, D : array_like
        The plant (41).
    extended : bool
        K free.
    solvers : sequence of str
        cvxpy solver names.

    Returns
    -------
    LmiResult
    """
    import cvxpy as cp

    A, G, H, C, D = (np.asarray(x, dtype=float) for x in (A, G, H, C, D))
    n, l_dim, p = A.shape[0], G.shape[1], C.shape[0]
    P = cp.Variable((n, n), symmetric=True)
    Q = cp.Variable((n, n), symmetric=True)
    Z = cp.Variable((n, p))
    K = cp.Variable((l_dim, p)) if extended else np.zeros((l_dim, p))
    t = cp.Variable()
    top = -(A.T @ P + P @ A) + C.T @ Z.T + Z @ C - Q
    top = (top + top.T) / 2
    off = -P @ G + H.T - C.T @ (K.T if extended else K.T)
    big = cp.bmat([[top, off], [off.T, D + D.T]])
    big = (big + big.T) / 2
    cons = [P - t * np.eye(n) >> 0, Q - t * np.eye(n) >> 0, big - t * np.eye(n + l_dim) >> 0,
            cp.trace(P) <= 1e4 * n, t <= 1]
    prob = cp.Problem(cp.Maximize(t), cons)
    status, solver = _solve(prob, solvers)
    if status not in ("optimal", "optimal-inaccurate") or t.value is None or t.value <= 0:
        return LmiResult(status=status, margin=float("nan") if t.value is None else float(t.value), solver=solver)
    # second stage: keep half the margin and take the smallest gains (the margin alone leaves them free)
    t_star = float(t.value)
    reg = cp.norm(Z, "fro") + (cp.norm(K, "fro") if extended else 0)
    prob2 = cp.Problem(cp.Minimize(reg), cons[:-1] + [t >= t_star / 2, t <= 1])
    status2, _ = _solve(prob2, solvers)
    if status2 not in ("optimal", "optimal-inaccurate") or P.value is None:
        _solve(prob, solvers)          # stage 2 failed: restore the stage-1 point
    Pv = (P.value + P.value.T) / 2
    res = LmiResult(status=status, margin=float(t.value), P=Pv, L=np.linalg.solve(Pv, Z.value),
                    K=K.value if extended else np.zeros((l_dim, p)), solver=solver)
    res.Q = (Q.value + Q.value.T) / 2
    return res


@dataclass
class LoopStep:
    """One convex step of the direct route's alternation: the margin t of Qcl - 2 nu Pcl >= t I (and
    Pcl >= t I), the rate nu, and the float Pcl, M, L, K."""

    status: str
    t: float
    nu: float
    Pcl: np.ndarray | None = None
    M: np.ndarray | None = None
    L: np.ndarray | None = None
    K: np.ndarray | None = None


def _g_cl(G):
    """The loop's G_cl = [[G, 0], [G, -G]]."""
    return np.block([[G, np.zeros_like(G)], [G, -G]])


def _loop_blocks(A, B, C, G, H, E, M, L, K, zeros=np.zeros):
    n = A.shape[0]
    import cvxpy as cp
    bm = cp.bmat if any(isinstance(x, cp.Expression) for x in (M, L, K)) else np.block
    a_cl = bm([[A + B @ M, -(B @ M)], [zeros((n, n)), A - L @ C]])
    g_cl = _g_cl(G)
    h_cl = bm([[H + E @ M, -(E @ M)], [H + E @ M, -(H - K @ C + E @ M)]])
    return a_cl, g_cl, h_cl


# The alternation's steps are local moves whose points the kernel never sees unrounded: Clarabel stops them at a
# primal residual of 1e-6 (its default 1e-8 made a storage step at gains that admit no Pcl, where the homogenized
# optimum sits at t* <= 0 with s at its floor, run 125 to 200 iterations of 0.15 s with the residual stalled near
# 1e-7: 20 to 30 s per step on a users'-data loop at n = 20, measured).
_ALTERNATION_CLARABEL = {"CLARABEL": {"tol_feas": 1e-6}}


def loop_storage_step(A, B, C, G, H, E, M, L, nu, *, solvers=("CLARABEL", "SCS")) -> LoopStep:
    """The direct route, gains M, L fixed: maximize t over (Pcl, K) with Pcl >= t I, Qcl - 2 nu Pcl >= t I and
    G_cl^T Pcl = H_cl(M, K), homogenized like (30) (G_cl^T Pcl = s H_cl(M, 0) + [[0, 0], [0, K~ C]], trace Pcl = 1,
    K = K~ / s), so that the scale of Pcl is free.  Convex: K enters the equality only, linearly.

    At gains that admit no Pcl the homogenized optimum has t* <= 0 with s at its floor; the step then reports
    ``no-storage`` (a Pcl = P / s with s ~ 0 would be noise).  (Eliminating the equality in G_cl's orthogonal
    coordinates, as the observer's is, was tried: no faster at n = 20, and twice as slow on Section 6, where
    cvxpy's compilation of the eliminated form dominates; FINDINGS 19.)

    Parameters
    ----------
    A, B, C, G, H, E : array_like
        The plant (floats).
    M, L : numpy.ndarray
        The feedback and observer gains.
    nu : float
        The rate asked for.
    solvers : sequence of str
        cvxpy solver names.

    Returns
    -------
    LoopStep
        Pcl and K rescaled so that G_cl^T Pcl = H_cl(M, K) holds.
    """
    A, B, C, G, H, E = (np.asarray(x, dtype=float) for x in (A, B, C, G, H, E))
    n, l_dim, p = A.shape[0], G.shape[1], C.shape[0]
    a_cl, _, h0 = _loop_blocks(A, B, C, G, H, E, M, L, np.zeros((l_dim, p)))     # h0 = H_cl(M, K = 0)
    prob, par, (P, Kt, s, t) = _step_problem("storage", (C, G), lambda: _storage_problem(C, G))
    par["a_cl"].value, par["h0"].value, par["nu"].value = a_cl, h0, float(nu)
    status, _ = _solve(prob, solvers, defaults=_ALTERNATION_CLARABEL)
    if status not in ("optimal", "optimal-inaccurate") or t.value is None or s.value is None:
        return LoopStep(status, float("nan"), nu)
    sv, tv = float(s.value), float(t.value)
    if sv < 1e-6 and (tv <= 0 or sv <= 0):    # s at its floor 1e-9 (to the solver's tolerance): no Pcl at these gains
        return LoopStep("no-storage", tv / 1e-9, nu)
    Pv = P.value / sv
    return LoopStep(status, float(t.value) / sv, nu, (Pv + Pv.T) / 2, np.asarray(M, float), np.asarray(L, float),
                    Kt.value / sv)


def loop_gain_step(A, B, C, G, H, E, P, *, nu=None, margin=0.0, bound=1e3, solvers=("CLARABEL", "SCS")) -> LoopStep:
    """The direct route, storage Pcl fixed: over (M, L, K), maximize nu with Qcl - 2 nu Pcl >= margin I
    (``nu`` None), or maximize t with Qcl - 2 nu Pcl >= t I (``nu`` given); G_cl^T Pcl = H_cl(M, K).
    Convex: Pcl A_cl is linear in (M, L) once Pcl is fixed.

    Parameters
    ----------
    A, B, C, G, H, E : array_like
        The plant.
    P : numpy.ndarray
        Pcl.
    nu : float, optional
        The rate (None: maximize it).
    margin : float
        The margin kept when maximizing nu.
    bound : float
        A bound on ||M||, ||L||, ||K|| (keeps the problem bounded).
    solvers : sequence of str
        cvxpy solver names.

    Returns
    -------
    LoopStep
    """
    A, B, C, G, H, E, P = (np.asarray(x, dtype=float) for x in (A, B, C, G, H, E, P))
    form = "rate" if nu is None else "margin"
    prob, par, (M, L, K, x) = _step_problem(f"gain-{form}", (A, B, C, G, H, E),
                                            lambda: _gain_problem(A, B, C, G, H, E, form))
    P = (P + P.T) / 2                         # the parameter is declared symmetric (so is Qcl's expression)
    par["P"].value, par["bound"].value = P, float(bound)
    if nu is None:
        nuv = x
        par["margin"].value = float(margin)
    else:
        t = x
        par["twonuP"].value = 2 * float(nu) * P
    status, _ = _solve(prob, solvers)
    if status not in ("optimal", "optimal-inaccurate") or M.value is None:
        return LoopStep(status, float("nan"), float("nan") if nu is None else nu)
    return LoopStep(status, margin if nu is None else float(t.value), float(nuv.value) if nu is None else nu, P,
                    M.value, L.value, K.value)


# The alternation solves the same two problems up to 80 times per start with new numbers: they are built once per
# plant with cvxpy Parameters (DPP), so that cvxpy compiles each once and then only substitutes the numbers (on a
# 3-state users'-data loop its compilation was most of the 403 solves: the direct route took 22.2 s, now 6.7 s,
# docs/benchmarks.md).  One cache per thread: a Problem holds its parameters' values.  The rate searches of the
# observer and state-feedback LMIs (maximize_rate) use the same cache.
_STEP_CACHE = threading.local()


def _step_problem(kind: str, plant: tuple, build):
    """(problem, parameters, variables) of ``kind`` for this plant, built by ``build`` on first use."""
    key = (kind,) + tuple((x.shape, x.tobytes()) for x in plant)
    cache = _STEP_CACHE.__dict__.setdefault("problems", {})
    if key not in cache:
        if len(cache) >= 8:
            cache.clear()
        cache[key] = build()
    return cache[key]


def _storage_problem(C, G):
    """The storage step's problem (:func:`loop_storage_step`) with A_cl, H_cl(M, 0) and nu as parameters."""
    import cvxpy as cp

    n, l_dim, p = G.shape[0], G.shape[1], C.shape[0]
    a_cl = cp.Parameter((2 * n, 2 * n))
    h0 = cp.Parameter((2 * l_dim, 2 * n))
    nu = cp.Parameter()
    P = cp.Variable((2 * n, 2 * n), symmetric=True)
    Kt = cp.Variable((l_dim, p))
    s, t = cp.Variable(), cp.Variable()
    g_cl = _g_cl(G)
    Q = -(a_cl.T @ P + P @ a_cl)
    Q = (Q + Q.T) / 2
    z = np.zeros((l_dim, n))
    eq = g_cl.T @ P == s * h0 + cp.bmat([[z, z], [z, Kt @ C]])
    cons = [P - t * np.eye(2 * n) >> 0, Q - 2 * nu * P - t * np.eye(2 * n) >> 0, eq, cp.trace(P) == 1, s >= 1e-9,
            t <= 1]
    return cp.Problem(cp.Maximize(t), cons), {"a_cl": a_cl, "h0": h0, "nu": nu}, (P, Kt, s, t)


def _gain_problem(A, B, C, G, H, E, form: str):
    """The gain step's problem (:func:`loop_gain_step`) with Pcl, the bound and the margin (``rate``: nu is
    maximized) or 2 nu Pcl (``margin``: t is) as parameters."""
    import cvxpy as cp

    n, l_dim, p, m = A.shape[0], G.shape[1], C.shape[0], B.shape[1]
    P = cp.Parameter((2 * n, 2 * n), symmetric=True)
    bound = cp.Parameter(nonneg=True)
    M, L, K = cp.Variable((m, n)), cp.Variable((n, p)), cp.Variable((l_dim, p))
    a_cl, g_cl, h_cl = _loop_blocks(A, B, C, G, H, E, M, L, K)
    Q = -(a_cl.T @ P + P @ a_cl)
    Q = (Q + Q.T) / 2
    box = [cp.norm(M, "fro") <= bound, cp.norm(L, "fro") <= bound, cp.norm(K, "fro") <= bound]
    if form == "rate":
        nuv, margin = cp.Variable(), cp.Parameter()
        prob = cp.Problem(cp.Maximize(nuv), [Q - 2 * nuv * P - margin * np.eye(2 * n) >> 0, g_cl.T @ P == h_cl] + box)
        return prob, {"P": P, "bound": bound, "margin": margin}, (M, L, K, nuv)
    t, twonuP = cp.Variable(), cp.Parameter((2 * n, 2 * n), symmetric=True)
    prob = cp.Problem(cp.Maximize(t), [Q - twonuP - t * np.eye(2 * n) >> 0, g_cl.T @ P == h_cl, t <= 1] + box)
    return prob, {"P": P, "bound": bound, "twonuP": twonuP}, (M, L, K, t)


# A homogenized problem (trace P = 1, t <= 1) reports margins relative to its normalization: below this the
# solvers' answers are numerical zeros (measured: +-1e-10 with gains ~1e6 past the supremum of the rate).
FEASIBLE_MARGIN = 1e-6


def maximize_rate(solve_at, *, hi: float = 1.0, iterations: int = 24, cap: float = 1e6) -> float:
    """The largest rate nu at which ``solve_at(nu).margin > FEASIBLE_MARGIN``, by doubling then bisection (the
    problem is quasi-convex: feasible rates form an interval [0, nu*)).

    Parameters
    ----------
    solve_at : callable
        nu -> a result with a ``margin`` (> 0: feasible at nu).
    hi : float
        A first guess of an infeasible rate (doubled until infeasible).
    iterations : int
        Bisection steps.
    cap : float
        The doubling stops above this rate (the answer is then at least cap / 2).

    Returns
    -------
    float
        A feasible rate (0 when even nu = 0 is not).
    """
    def ok(nu):
        r = solve_at(nu)
        return r is not None and np.isfinite(r.margin) and r.margin > FEASIBLE_MARGIN
    if not ok(0.0):
        return 0.0
    lo = 0.0
    while ok(hi) and hi < cap:
        lo, hi = hi, 2 * hi
    for _ in range(iterations):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


@dataclass
class NoiseGainResult:
    """A float candidate of the noise-gain LMI: P, L, the squared gains and the rate they were asked at."""
    status: str
    nu: float
    gv2: float = float("inf")
    gd2: float = 0.0
    P: np.ndarray | None = None
    L: np.ndarray | None = None
    solver: str = ""
    K: np.ndarray | None = None         # route bounded-range: the extended observer's K, and kappa >= ||K||
    kappa: float = 0.0


def solve_noise_gain_lmi(A, G, H, C, Bd, *, nu: float, weights=(1.0, 1.0), solvers=("CLARABEL", "SCS"),
                         margin: float = 1e-7, kappa_weight: float | None = None) -> NoiseGainResult:
    """The basic observer with the least noise gain at the rate nu (observer-robust, theorems/noise_iss.py):
    in (P, Y = P L, g_v, g_d),

        minimize  w_v g_v + w_d g_d   s.t.  P >= I,  A^T P + P A - C^T Y^T - Y C + 2 nu P <= -margin I,  G^T P = H,
                  [[g_v I, Y^T], [Y, P]] >= 0,  [[g_d I, Bd^T P], [P Bd, P]] >= 0,

    the Schur complements of g_v I - L^T P L >= 0 and g_d I - Bd^T P Bd >= 0 (P > 0), linear in the unknowns.
    P >= I makes |e| <= ||e||_P, so the envelope's asymptote (gamma_v v_max + gamma_d d_max) / nu bounds the
    Euclidean error too and gains of different P compare.

    With ``kappa_weight`` (the route bounded-range, the extended observer of theorems/noise_iss.py's (N3)):
    K is free, the equality is G^T P = H - K C, [[kappa I, K^T], [K, kappa I]] >= 0 (kappa >= ||K||_2) and
    the objective adds kappa_weight kappa: (N3)'s squared asymptote times nu^2 is g^2 + 2 nu kappa delta v_max,
    so the caller passes 2 nu delta v_max (a convex surrogate: g^2 is weighted by its squared parts).

    Parameters
    ----------
    A, G, H, C : array_like
        The plant (floats).
    Bd : array_like or None
        The disturbance channel (None: no g_d).
    nu : float
        The rate asked for.
    weights : tuple of float
        (w_v, w_d), e.g. (v_max^2, d_max^2).
    solvers : sequence of str
        cvxpy solver names.
    margin : float
        Strictness of the decay inequality.

    Returns
    -------
    NoiseGainResult
    """
    import cvxpy as cp

    A, G, H, C = (np.asarray(x, dtype=float) for x in (A, G, H, C))
    n, p = A.shape[0], C.shape[0]
    P = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((n, p))
    gv = cp.Variable(nonneg=True)
    lyap = A.T @ P + P @ A - C.T @ Y.T - Y @ C + 2 * nu * P
    K = kappa = None
    if kappa_weight is None:
        equality = G.T @ P == H
    else:
        K, kappa = cp.Variable((G.shape[1], p)), cp.Variable(nonneg=True)
        equality = G.T @ P == H - K @ C
    cons = [P >> np.eye(n), -(lyap + lyap.T) / 2 >> margin * np.eye(n), equality,
            cp.bmat([[gv * np.eye(p), Y.T], [Y, P]]) >> 0]
    objective = weights[0] * gv
    if K is not None:
        cons.append(cp.bmat([[kappa * np.eye(p), K.T], [K, kappa * np.eye(G.shape[1])]]) >> 0)
        objective = objective + kappa_weight * kappa
    gd = None
    if Bd is not None:
        Bd = np.asarray(Bd, dtype=float)
        gd = cp.Variable(nonneg=True)
        PB = P @ Bd
        cons.append(cp.bmat([[gd * np.eye(Bd.shape[1]), PB.T], [PB, P]]) >> 0)
        objective = objective + weights[1] * gd
    problem = cp.Problem(cp.Minimize(objective), cons)
    status, name = _solve(problem, solvers)
    if status not in ("optimal", "optimal-inaccurate") or P.value is None:
        return NoiseGainResult(status, nu, solver=name)
    Pv = (P.value + P.value.T) / 2
    return NoiseGainResult(status, nu, float(gv.value), float(gd.value) if gd is not None else 0.0, Pv,
                           np.linalg.solve(Pv, Y.value), name, None if K is None else np.asarray(K.value),
                           0.0 if kappa is None else float(kappa.value))
