"""What a campaign checks of the integrator beside the theorem's bound: the scheme itself row by row
(:mod:`theorems.scheme`), the accuracy of the trajectory against the exact event-driven reference
(:mod:`workbench.oracle`), and the paper's continuous bounds (36)/(47)/(50) on that exact trajectory.

Accuracy, as a convergence check.  The scheme is first order on piecewise-smooth solutions with finitely
many events, so the error against the exact solution at the rows satisfies e(h/16) / e(h) -> 1/16 as
h -> 0, while a defect that does not shrink with h (a missing jump, a wrong projection, a constraint read
at the wrong time) keeps e(h/16) / e(h) near 1.  The campaign runs the instance again at h/16 and requires
    e(h/16) <= e(h) / 2 + floor,   floor = 1e-9 (1 + max |x|),
the geometric middle of the two regimes (1/16 and 1, with room for pre-asymptotic behaviour: trajectories
that graze a kink converge late, measured at e(h/16) / e(h) up to ~0.2 in the campaigns), and the floor the
oracle's own accuracy (events to 1e-13 in time, expm to roundoff).  The ratio reported is
e(h/16) / (e(h) / 2 + floor); <= 1 passes.

When it exceeds 1 the instance runs once more at h' = 9 h / 32, on a grid not nested in h's, and the ratio
becomes e(h/16) / (max(e(h), e(h')) / 2 + floor), with e(h') over all of that run's rows.  The reason: the
error a first-order scheme makes at an event is the event's offset in its step times the jump of the
velocity (the step takes the new piece for the whole step), so on nested grids that share the grid point just
before the event the error is the same at every h larger than the offset.  A theorem4 instance at theta = 1/2
(smooth error O(h^2), so the event dominates): an event 2.44e-5 after t = 0.002, a velocity jump of 3, error
7.3e-5 at h = 1/500, 1/2000, 1/8000 and 1/32000 alike, and 1.3e-5 at h = 1e-5.  Local errors of both signs
can also cancel at one h (e(h), e(h/4), e(h/16) = 0.041, 0.139, 0.040 on another).  If the ratio still exceeds 1
the last level is h/64: e(h/64) / (max(e(h), e(h'), e(h/16)) / 2 + floor), for trajectories that converge late
(theta = 1/2 on a plant growing to |x| = 126 across a jump and eight events: e = 0.0176, 0.0174, 0.0093, 0.0022
at h = 1/100, 9/3200, 1/1600, 1/6400).  A defect that does not shrink with h keeps every level alike, the
shifted grid included, and still fails; the extra levels run only for the few instances that need them.

Every level can share the row just after an event: the levels' grids all contain the multiples of 9 h and the
input's breakpoints.  An event delta before such a row puts the error |dv| delta (dv the velocity's jump) on that
row at every level whose step exceeds delta (theorem5, seed 3, example 41565 of 100,000: an event 1.18e-5 before
t = 0.162 = 9 h, an error of 3.2e-6 at h, 9 h/32, h/16 and h/64 alike, 1.1e-6 at h/256 and 2.4e-8 at h/1024).
So when h/64 still fails, the smallest distance delta from an event of the exact trajectory to the next row of
the h/64 run that is also a row of h's is found, and where delta < h/64 one more level runs at the first h/2^k <= delta/4 (at most
RESOLVE_STEPS steps): there the event's error is at most a quarter of the stalled one, and
e(h/2^k) / (max of the other levels / 2 + floor) is the ratio.  Beyond RESOLVE_STEPS the ratio stays as it was (a
violation, to be looked at, rather than a check skipped).

Continuous bounds on the exact trajectory: ||e(t)||_P <= exp(-nu (t - t0)) ||e(t0+)||_P at every segment end
and 8 interior points per segment, and ||e(t+)||_P <= ||e(t-)||_P at every jump, each to a relative 1e-10
(the oracle's accuracy), with t0 the first time the bound applies (after an inadmissible start's jump), and
an absolute floor for roundoff, BOUND_FLOOR sqrt(lambda_max(P)) (1 + max |x|): the oracle integrates plant and
observer as one stacked state, so e = x - x_hat carries the roundoff of both even when e(0) = 0 exactly and the
bound allows nothing.  The floor is in ||.||_P's units (hence sqrt(lambda_max(P)): ||e||_P <= sqrt(lambda_max) |e|).
Measured: a theorem4 instance with x_hat(0) = x(0) (campaign seed 1, its second chunk) reaches ||e||_P = 4.2e-14
at t = 2 with max |x| = 0.96 and lambda_max(P) = 28, i.e. |e| of about 8e-15 |x|, 36 ulps after four segments;
BOUND_FLOOR = 1e-12 leaves a factor of about 100 above that, and any defect the campaigns are to find moves e
by far more (the bug zoo's smallest is of the order of h).
Where the oracle does not apply (D != 0, singular H_V G_V, Zeno) the accuracy is reported as unchecked.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from workbench.errors import StepError
from workbench.oracle import OracleError, exact_trajectory, observer_data

from .scheme import SchemeCheck, scheme_check

__all__ = ["IntegratorCheck", "observer_integrator_check", "CONTINUOUS_RTOL", "BOUND_FLOOR", "ACCURACY_FLOOR"]

CONTINUOUS_RTOL = 1e-10
BOUND_FLOOR = 1e-12          # roundoff of e = x - x_hat on the oracle's stacked trajectory, relative to 1 + max |x|
ACCURACY_FLOOR = 1e-9
REFINE = 16
MIDDLE = Fraction(9, 32)     # the second level's step, h * 9/32: its grid meets h's only at multiples of 9 h
FINEST = 64                  # the last level, h / 64
RESOLVE_STEPS = 2 ** 21      # the most steps of the level that resolves an event just before a shared row


@dataclass
class IntegratorCheck:
    """The scheme check, the accuracy ratio (None: unchecked) and the continuous-bound ratio on the exact
    trajectory (None: unchecked), with a note when something was not checked."""
    scheme: SchemeCheck
    accuracy: float | None = None
    exact_bound: float | None = None
    note: str = ""

    @property
    def failing(self) -> list[str]:
        """The parts that fail, among "scheme", "accuracy" and "exact bound": a residual beyond tolerance, a ratio
        checked and not <= 1 (a NaN ratio fails).

        Returns
        -------
        list of str
        """
        out = [] if self.scheme.holds else ["scheme"]
        if self.accuracy is not None and not self.accuracy <= 1.0:
            out.append("accuracy")
        if self.exact_bound is not None and not self.exact_bound <= 1.0:
            out.append("exact bound")
        return out

    @property
    def holds(self) -> bool:
        """Scheme residuals within tolerance, accuracy ratio and exact-bound ratio <= 1 where checked."""
        return not self.failing

    def detail(self) -> str:
        """One line.

        Returns
        -------
        str
        """
        said = {"scheme": lambda: self.scheme.detail(),
                "accuracy": lambda: ("integrator: not converging to the exact solution (e(h/16) over e(h)/2 + "
                                     f"floor: {self.accuracy:.3g})"),
                "exact bound": lambda: ("the continuous bound fails on the exact trajectory "
                                        f"(ratio {self.exact_bound:.6g})")}
        return "; ".join(said[part]() for part in self.failing)


def _exact_error(ex, traj, on=None, on_exact=None) -> float:
    """max |x_row - x(t_row)| over the rows (those at the times of the trajectory ``on``, when given: compared
    as exact integers over the two grids' denominators, no Fraction per row).  ``on_exact``, the exact states at
    ``on``'s rows (``ex.on_rows(on)``), is used where the rows kept are ``on``'s own, time for time and post-jump
    flag for flag: the same times give the same exact states, so each level does not evaluate them again."""
    sim = _stacked(traj)
    if on is not None:
        from types import SimpleNamespace
        Dc, Df = int(on.denom), int(traj.denom)
        if Df % Dc == 0 and traj.t_int and traj.t_int[-1] < 2 ** 62:      # the fine grid refines the coarse one
            fine = np.asarray(traj.t_int, dtype=np.int64)
            r = Df // Dc
            idx = np.flatnonzero((fine % r == 0) & np.isin(fine // r, np.asarray(on.t_int, dtype=np.int64)))
        else:
            times = {int(t) for t in on.t_int}
            idx = [k for k, t in enumerate(traj.t_int) if (int(t) * Dc) % Df == 0 and int(t) * Dc // Df in times]
        traj = SimpleNamespace(t_int=[traj.t_int[k] for k in idx], denom=traj.denom,
                               post_jump=np.asarray(traj.post_jump)[idx])
        sim = sim[idx]
        if on_exact is not None and _same_rows(traj, on):
            return float(np.max(np.abs(sim - on_exact)))
    rows = ex.on_rows(traj)
    return float(np.max(np.abs(sim - rows)))


def _stacked(traj) -> np.ndarray:
    """The simulated rows as the oracle's states: x, or (x, x_hat) with an observer."""
    return traj.x if traj.xhat is None else np.hstack([traj.x, traj.xhat])


def _same_rows(rows, on) -> bool:
    """The rows of ``rows`` are those of ``on``: the same exact times (over their own denominators) and the same
    post-jump flags, in the same order."""
    if len(rows.t_int) != len(on.t_int):
        return False
    Dr, Do = int(rows.denom), int(on.denom)
    return (all(int(a) * Do == int(b) * Dr for a, b in zip(rows.t_int, on.t_int))
            and np.array_equal(np.asarray(rows.post_jump, bool), np.asarray(on.post_jump, bool)))


def _event_before_a_row(ex, traj, coarse) -> Fraction | None:
    """The smallest distance from an event of the exact trajectory ``ex`` to the next row of ``traj`` where that row
    is also one of ``coarse`` (so every level nested in between has it), or None (events on a row left out)."""
    import bisect
    ints, D = [int(t) for t in traj.t_int], int(traj.denom)
    shared, Dc = {int(t) for t in coarse.t_int}, int(coarse.denom)
    best = None
    for t, _mode in ex.events:
        x = Fraction(t) * D
        i = bisect.bisect_left(ints, -(-x.numerator // x.denominator))
        if i == len(ints) or ints[i] == x or (ints[i] * Dc) % D or ints[i] * Dc // D not in shared:
            continue
        d = (ints[i] - x) / D
        best = d if best is None or d < best else best
    return best


def _bound_on_exact(ex, n: int, P: np.ndarray, nu: float) -> float:
    """Worst ||e(t)||_P / (exp(-nu (t - t0)) ||e(t0)||_P (1 + rtol) + tiny) on the exact trajectory, and the jumps."""
    ts, xs = ex.sample(8)
    e = xs[:, :n] - xs[:, n:]
    norms = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", e, P, e), 0.0))
    e0 = norms[0]          # the first segment starts at 0+, after an inadmissible start's jump
    scale = BOUND_FLOOR * math.sqrt(max(float(np.linalg.eigvalsh(P)[-1]), 0.0)) * (1.0 + float(np.max(np.abs(xs))))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = norms / (np.exp(-nu * ts) * e0 * (1 + CONTINUOUS_RTOL) + scale)
    worst = float(np.max(ratio)) if len(ratio) else 0.0
    for t, xm, xp in ex.jumps:
        if t == 0:
            continue
        em, ep = xm[:n] - xm[n:], xp[:n] - xp[n:]
        nm, npost = math.sqrt(max(em @ P @ em, 0.0)), math.sqrt(max(ep @ P @ ep, 0.0))
        worst = max(worst, npost / (nm * (1 + CONTINUOUS_RTOL) + scale))
    return worst


def observer_integrator_check(traj, inst, *, accuracy: bool = True) -> IntegratorCheck:
    """The integrator checks of an observer instance (module docstring).

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The campaign's trajectory (plant and observer, step inst.h, theta inst.theta).
    inst : theorems.instances.ObserverInstance
        The instance.
    accuracy : bool
        Also run the oracle and the h/2 simulation.

    Returns
    -------
    IntegratorCheck
    """
    L, K = inst.used_gains
    u_read = inst.u_data if inst.u_data is not None else inst.u      # the input as drawn, read by the harness
    try:
        data = observer_data(inst.system, L, K, rho=inst.rho_table if inst.rho_table is not None else inst.rho,
                             observer_rho=inst.observer_rho)
    except OracleError as exc:
        return IntegratorCheck(SchemeCheck(), note=f"unchecked: {exc}")
    if inst.y_at_jumps != "post" or not inst.observer_uses_D:
        # a negative control's observer is not the stacked system's: check the plant's rows only
        from workbench.oracle import lure_data
        sc = scheme_check(traj, lure_data(inst.system, inst.rho_table if inst.rho_table is not None else inst.rho),
                          u_read, inst.theta, states=traj.x, impulses=traj.p)
        return IntegratorCheck(sc, note="observer unchecked (negative control)")
    sc = scheme_check(traj, data, u_read, inst.theta)
    if not accuracy:
        return IntegratorCheck(sc)
    x0 = np.concatenate([np.asarray(inst.x0, float), np.asarray(inst.xhat0, float)])
    try:
        ex = exact_trajectory(data, u_read, inst.t_end, x0)
    except OracleError as exc:
        return IntegratorCheck(sc, note=f"accuracy unchecked: {exc}")
    try:
        fine = inst.simulate_with(h=Fraction(inst.h) / REFINE)
    except StepError as exc:
        return IntegratorCheck(sc, note=f"accuracy unchecked: {exc}")
    exact_h = ex.on_rows(traj)                                  # the exact states at the coarse rows, once
    e_h = float(np.max(np.abs(_stacked(traj) - exact_h)))
    e_f = _exact_error(ex, fine, on=traj, on_exact=exact_h)      # on the coarse rows' times
    floor = ACCURACY_FLOOR * (1.0 + float(np.max(np.abs(traj.x))))
    acc = e_f / (e_h / 2 + floor)
    if acc > 1:
        # a second coarse level, on a grid that is not nested in h's, then a finer one (module docstring)
        try:
            e_m = _exact_error(ex, inst.simulate_with(h=Fraction(inst.h) * MIDDLE))
            acc = e_f / (max(e_h, e_m) / 2 + floor)
            if acc > 1:
                finest = inst.simulate_with(h=Fraction(inst.h) / FINEST)
                e_ff = _exact_error(ex, finest, on=traj, on_exact=exact_h)
                acc = e_ff / (max(e_h, e_m, e_f) / 2 + floor)
                delta = _event_before_a_row(ex, finest, traj) if acc > 1 else None
                h = Fraction(inst.h)
                if delta is not None and delta < h / FINEST:
                    k = FINEST
                    while h / k > delta / 4:
                        k *= 2
                    if Fraction(inst.t_end) * k / h <= RESOLVE_STEPS:
                        e_r = _exact_error(ex, inst.simulate_with(h=h / k), on=traj, on_exact=exact_h)
                        acc = e_r / (max(e_h, e_m, e_f, e_ff) / 2 + floor)
        except StepError:
            pass
    cert = inst.certificate
    exact_bound = None
    if cert.margins.get("decay_rate_lower") is not None and inst.broken == "":
        exact_bound = _bound_on_exact(ex, inst.system.n, cert.float("P"), float(cert.margins["decay_rate_lower"]))
    return IntegratorCheck(sc, acc, exact_bound)
