"""The harness's check of the integrator itself: every row of a simulated trajectory is recomputed from the
documented scheme, with the harness's own data conversion (:mod:`workbench.oracle`) and its own tolerances.

The scheme (the integrator's specification, :mod:`workbench.simulation.engine`): on a step [t_k, t_{k+1}] of
length h, in the internal Lur'e form x' = A x - G w + B u, w in rho(z),

    x_{k+1} = x_k + h A (theta x_{k+1} + (1 - theta) x_k) + h B ubar_k - G p_k,      ubar_k = (u(t_k+) + u(t_{k+1}-)) / 2,
    p_k in h rho(z_{k+1}),   z_{k+1} = H x_{k+1} + E u(t_{k+1}-) + F,

(ubar_k is the exact average of the affine input over the step), and at a time t where u jumps, and at
t = 0: x(t+) = x(t-) - G p with p in N(dom rho; z(t+)), z(t+) = H x(t+) + E u(t+) + F; a jump row appears
exactly when x(t-) is not admissible for u(t+).  For an observer the plant and observer are stacked
(:func:`workbench.oracle.observer_data`; y = C x enters through A), for the loop u = M x_hat
(:func:`workbench.oracle.loop_data`).

Tolerances, derived here and fixed (nothing is imported from the integrator):

* ``ACCEPTANCE`` (theorems.bounds, 1e-12): how far the harness accepts (z, p) from the graph of h rho,
  relative to the size of z's terms 1 + |H| T + |E| |u| + |F|, T = |x_k| + |x_{k+1}| + h |A| |x| + h |B| |ubar| +
  |G| |p| the size of the terms x_{k+1} is summed from (a small z may carry the roundoff of large terms: a state
  of 2e3 sliding on z = 0, or a component of x that cancels to ~0 from terms of 1e5);
* the dynamics residual of a step is roundoff of O(n) products of size
  S = 1 + |x_k| + |x_{k+1}| + h |A| |x| + h |B| |ubar| + |G| |p|, and of the solve with (I - h theta A) whose
  condition number is at most (1 + h theta |A|) / (1 - h theta |A|) for h theta |A| < 1: the harness allows
  (4 n^2 + 64) eps S kappa;
* a jump is required when z(t+) at x(t-) leaves dom rho by more than what the scheme allows it to leave there:
  the scheme drops a jump that moves every component by less than 1e-12 (1 + |x_i|) (the engine's documented
  rule), which leaves z off dom rho by up to ACCEPTANCE |H| (1 + |x(t-)|), plus 10 ACCEPTANCE times z's roundoff
  scale (the terms x(t-) was summed from, as above).  With |x(t-)| alone as the scale, a row sum of |H| above 10
  made a legitimately dropped jump of 9e-13 a "missing jump" (FINDINGS 25).

A wrong input time (u(t_k+) for u(t_{k+1}-)), a wrong theta, a looser one-step solver, a Euclidean
projection at jumps (x+ - x- not in range G), or a jump absorbed into a step each leave a residual far above
these (tests/workbench/test_bug_zoo.py).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from workbench.oracle.reading import OracleInput

from .bounds import ACCEPTANCE, EPS

__all__ = ["SchemeCheck", "scheme_check", "graph_distance", "graph_distances"]


@dataclass
class SchemeCheck:
    """The worst residuals over their tolerances (<= 1 passes) and the rows that fail."""
    dynamics: float = 0.0
    graph: float = 0.0
    jump: float = 0.0
    missing_jumps: list = field(default_factory=list)
    spurious_jumps: list = field(default_factory=list)
    first_bad: str = ""

    @property
    def holds(self) -> bool:
        """Every row satisfies the scheme to the harness's tolerances."""
        return (self.dynamics <= 1.0 and self.graph <= 1.0 and self.jump <= 1.0 and not self.missing_jumps
                and not self.spurious_jumps)

    @property
    def worst(self) -> float:
        """The worst of the three ratios."""
        return max(self.dynamics, self.graph, self.jump)

    def detail(self) -> str:
        """One line for the campaign's report.

        Returns
        -------
        str
        """
        if self.holds:
            return f"scheme residuals within tolerance (worst ratio {self.worst:.3g})"
        parts = []
        if self.dynamics > 1:
            parts.append(f"dynamics residual {self.dynamics:.3g} x tolerance")
        if self.graph > 1:
            parts.append(f"(z, p) off the graph of h rho by {self.graph:.3g} x tolerance")
        if self.jump > 1:
            parts.append(f"jump residual {self.jump:.3g} x tolerance")
        if self.missing_jumps:
            parts.append(f"no jump at t = {self.missing_jumps[0]} where x(t-) is not admissible")
        if self.spurious_jumps:
            parts.append(f"a jump at t = {self.spurious_jumps[0]} where u does not jump")
        return "integrator: " + "; ".join(parts) + (f" (first at {self.first_bad})" if self.first_bad else "")


def graph_distance(graph, z: float, p: float, h: float) -> float:
    """Distance of (z, p) from the graph of h rho_i (h = 0: the normal cone of dom rho_i), in the max norm.

    Parameters
    ----------
    graph : tuple of pieces (workbench.oracle.reading) or workbench.model.mappings.ScalarGraph
        rho_i.
    z, p : float
        The pair.
    h : float
        The step (0 for a jump).

    Returns
    -------
    float
    """
    pieces = _pieces(graph)
    best = np.inf
    if h == 0.0:
        los = [pc.z0 if _wall(pc) else pc.z_lo for pc in pieces]
        his = [pc.z0 if _wall(pc) else pc.z_hi for pc in pieces]
        lo, hi = min(los), max(his)
        # graph of N([lo, hi]; .): {(z, 0): lo <= z <= hi} U {(lo, p <= 0)} U {(hi, p >= 0)}
        cands = [max(max(lo - z, z - hi, 0.0), abs(p))]
        if np.isfinite(lo):
            cands.append(max(abs(z - lo), max(p, 0.0)))
        if np.isfinite(hi):
            cands.append(max(abs(z - hi), max(-p, 0.0)))
        return min(cands)
    for pc in pieces:
        if not _wall(pc):
            # nearest point of the segment {(zz, h (a zz + b)) : zz in [z_lo, z_hi]} in the max norm: checked at the
            # clamp of z and at the clamp of the z that matches p
            pts = [min(max(z, pc.z_lo), pc.z_hi)]
            if pc.a != 0:
                pts.append(min(max((p / h - pc.b) / pc.a, pc.z_lo), pc.z_hi))
            for zz in pts:
                best = min(best, max(abs(z - zz), abs(p - h * (pc.a * zz + pc.b))))
        else:
            lo = h * pc.w_lo if pc.w_lo > -np.inf else -np.inf
            hi = h * pc.w_hi if pc.w_hi < np.inf else np.inf
            best = min(best, max(abs(z - pc.z0), max(lo - p, p - hi, 0.0)))
    return best


def graph_distances(graph, z: np.ndarray, p: np.ndarray, h: np.ndarray) -> np.ndarray:
    """:func:`graph_distance` for arrays of pairs and steps (every h > 0), piece by piece in numpy.

    Parameters
    ----------
    graph : tuple of pieces (workbench.oracle.reading) or workbench.model.mappings.ScalarGraph
        rho_i.
    z, p, h : numpy.ndarray
        The pairs and the steps, one per row.

    Returns
    -------
    numpy.ndarray
    """
    best = np.full(z.shape, np.inf)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for pc in _pieces(graph):
            if not _wall(pc):
                cands = [np.clip(z, pc.z_lo, pc.z_hi)]
                if pc.a != 0:
                    cands.append(np.clip((p / h - pc.b) / pc.a, pc.z_lo, pc.z_hi))
                for zz in cands:
                    best = np.minimum(best, np.maximum(np.abs(z - zz), np.abs(p - h * (pc.a * zz + pc.b))))
            else:
                lo = h * pc.w_lo if pc.w_lo > -np.inf else np.full(z.shape, -np.inf)
                hi = h * pc.w_hi if pc.w_hi < np.inf else np.full(z.shape, np.inf)
                best = np.minimum(best, np.maximum(np.abs(z - pc.z0), np.maximum(np.maximum(lo - p, p - hi), 0.0)))
    return best


def _pieces(graph):
    """The pieces of a graph: the oracle's tuple (workbench.oracle.reading) or an engine graph's ``pieces``."""
    return graph.pieces if hasattr(graph, "pieces") else graph


def _wall(pc) -> bool:
    """A vertical piece (z = z0, w in [w_lo, w_hi]) of either reading."""
    return hasattr(pc, "z0")


def scheme_check(traj, data, u, theta, *, states=None, impulses=None) -> SchemeCheck:
    """Recompute every row of ``traj`` from the scheme (module docstring): the step rows together (numpy, the
    input's one-sided values on the rows' exact times), the jump rows and the rows where a jump is due one by one.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        Rows with exact times (``t_int`` over ``denom``) and post-jump flags.
    data : workbench.oracle.LureData
        The system as the harness reads it (plant, stacked plant and observer, or the loop).
    u : workbench.oracle.reading.OracleInput or an engine input
        The input the integrator was given (for the loop: its zero channel), as the harness reads it.
    theta : rational
        The theta that was asked for (not the trajectory's own report).
    states, impulses : numpy.ndarray, optional
        The rows' states and impulses in ``data``'s coordinates (default: traj.x, traj.p; with an observer
        (x, x_hat) and (p, p_hat)).

    Returns
    -------
    SchemeCheck
    """
    th = float(Fraction(theta))
    if states is None:
        states = traj.x if traj.xhat is None else np.hstack([traj.x, traj.xhat])
    if impulses is None:
        impulses = traj.p if traj.phat is None else np.hstack([traj.p, traj.phat])
    X, Pm = np.asarray(states, float), np.asarray(impulses, float)
    A, B, G, H, E, F = data.A, data.B, data.G, data.H, data.E, data.F
    n = A.shape[0]
    aA, aB, aG, aH, aE, aF = (np.abs(m) for m in (A, B, G, H, E, F))
    lin = (4 * n * n + 64) * EPS
    normA = float(np.max(np.sum(aA, axis=1))) if n else 0.0
    out = SchemeCheck()
    D = int(traj.denom)
    ints = [int(t) for t in traj.t_int]
    post = np.asarray(traj.post_jump, bool)
    jump_ints = {0}
    u = OracleInput.of(u)           # the harness's own reading of the input (its data, in closed form)
    for tj in u.jumps(Fraction(ints[-1], D)):
        if (tj.numerator * D) % tj.denominator == 0:
            jump_ints.add(tj.numerator * D // tj.denominator)
    right, left = u.on_grid(ints, D)

    def note(kind, k):
        if not out.first_bad:
            out.first_bad = f"{kind}, row {k}, t = {Fraction(ints[k], D)}"

    # the step rows, all at once
    steps = np.flatnonzero(~post[1:]) + 1
    # per row, the size of the terms its state is summed from (a step row's below; row 0 and jump rows: the state)
    summed_from = np.abs(X)
    if steps.size:
        h = np.array([(ints[k] - ints[k - 1]) / D for k in steps])
        x0, x1, p = X[steps - 1], X[steps], Pm[steps]
        um, ubar = left[steps], 0.5 * (left[steps] + right[steps - 1])
        xth = th * x1 + (1 - th) * x0
        res = x1 - x0 - h[:, None] * (xth @ A.T) - h[:, None] * (ubar @ B.T) + p @ G.T
        size = (1.0 + np.max(np.abs(x0), axis=1) + np.max(np.abs(x1), axis=1)
                + h * np.max(np.abs(xth) @ aA.T, axis=1) + h * np.max(np.abs(ubar) @ aB.T, axis=1)
                + np.max(np.abs(p) @ aG.T, axis=1))
        eta = h * th * normA
        with np.errstate(divide="ignore"):
            kappa = np.where(eta < 0.5, (1 + eta) / (1 - np.minimum(eta, 0.5)),
                             3.0 + 1.0 / np.maximum(1e-300, 1 - np.minimum(eta, 0.999)))
        r = np.max(np.abs(res), axis=1) / (lin * size * kappa) if n else np.zeros(steps.size)
        z = x1 @ H.T + um @ E.T + F
        # z inherits the absolute roundoff of x_{k+1}, which is that of the terms summed to get it (x_k, h A x,
        # h B u, G p), not of x_{k+1} itself: a component that reads a state which cancels to ~0 from terms of
        # 1e5 (an unstable plant, theorem4 seed 1, example 505 of 1000) carries 1e-11 of roundoff
        terms = (np.abs(x0) + np.abs(x1) + h[:, None] * (np.abs(xth) @ aA.T) + h[:, None] * (np.abs(ubar) @ aB.T)
                 + np.abs(p) @ aG.T)
        summed_from[steps] = terms
        sc = 1.0 + terms @ aH.T + np.abs(um) @ aE.T + aF
        rg = np.zeros(steps.size)
        for i, g in enumerate(data.graphs):
            rg = np.maximum(rg, graph_distances(g, z[:, i], p[:, i], h) / ((ACCEPTANCE + lin) * sc[:, i]))
        out.dynamics, out.graph = float(np.max(r)), float(np.max(rg))
        for kind, ratios in (("step", r), ("graph", rg)):
            bad = np.flatnonzero(ratios > 1)
            if bad.size:
                note(kind, int(steps[bad[0]]))
    # a jump is due after a step row when u jumps at its time and x(t-) is not admissible for u(t+)
    for k in steps:
        if ints[k] not in jump_ints or (k + 1 < len(ints) and post[k + 1]):
            continue
        x1, up = X[k], right[k]
        zp = H @ x1 + E @ up + F
        # what the scheme leaves of a jump it may drop: a move of at most ACCEPTANCE (1 + |x_i|) per component,
        # i.e. z off dom rho by |H| ACCEPTANCE (1 + |x|); and z's roundoff, that of the terms x(t-) is summed from
        dropped = ACCEPTANCE * (aH @ (1.0 + np.abs(x1)))
        scp = 1.0 + aH @ summed_from[k] + aE @ np.abs(up) + aF
        for i, g in enumerate(data.graphs):
            if graph_distance(g, zp[i], 0.0, 0.0) > dropped[i] + (ACCEPTANCE + lin) * scp[i] * 10:
                out.missing_jumps.append(Fraction(ints[k], D))
                break
    # the jump rows: x(t+) = x(t-) - G p, p in N(dom rho; z+)
    for k in np.flatnonzero(post[1:]) + 1:
        if ints[k] not in jump_ints:
            out.spurious_jumps.append(Fraction(ints[k], D))
        up = right[k]
        xm, xp, p = X[k - 1], X[k], Pm[k]
        res = np.max(np.abs(xp - (xm - G @ p))) if n else 0.0
        tol = lin * (1.0 + np.max(np.abs(xm)) + np.max(np.abs(xp)) + np.max(aG @ np.abs(p)))
        r = res / tol
        z = H @ xp + E @ up + F
        # x(t+) = x(t-) - G p, and x(t-) carries the roundoff of the terms the step before summed it from: a
        # component that did not jump keeps that step's z, which the step check scaled by those terms (theorem5,
        # seed 3, 10,000 examples: an observer state of 1e9 not moved by the plant's jump, z_hat = -0.26 against
        # |H| |x(t+)| = 2.1e11 but terms of 4.3e11; tests/theorems/test_scheme_scale.py)
        sc = 1.0 + aH @ (summed_from[k - 1] + aG @ np.abs(p)) + aE @ np.abs(up) + aF
        for i, g in enumerate(data.graphs):
            r = max(r, graph_distance(g, z[i], p[i], 0.0) / (ACCEPTANCE * sc[i] + lin * sc[i]))
        out.jump = max(out.jump, r)
        if r > 1:
            note("jump", int(k))
    return out
