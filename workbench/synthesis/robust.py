"""Observer synthesis under measurement noise and disturbance: the design ``observer-robust`` (beyond the paper;
the proposition and its proof: :mod:`theorems.noise_iss`).

The certified envelope of the basic observer (K = 0) is

    ||e(t)||_P <= exp(-nu t) ||e(0+)||_P + (gamma_v v_max + gamma_d d_max) (1 - exp(-nu t)) / nu,

so the error it leaves per unit noise is gamma_v / nu (with P >= I, in the Euclidean norm too).  For a fixed nu
the least gamma_v is an SDP (:func:`workbench.synthesis.lmi.solve_noise_gain_lmi`); over nu the asymptote is
not convex, so nu is swept on a grid of fractions of the largest rate of LMI (30) and refined around the best
point.  The winner is rounded like every observer (P projected exactly onto G^T P = H, L rounded), its gains
gamma_v, gamma_d taken as short rationals above the float sqrt(lambda_max(L^T P L)) (and of Bd^T P Bd), and the
kernel decides.
"""
from __future__ import annotations

import time
from fractions import Fraction

import numpy as np

from certificates import exact
from certificates.checks import lyapunov_q

from ..model.numbers import float_view
from ..model.systems import System
from ..progress import phase
from . import lmi
from .certificate import Certificate, margins_of
from .feedback import not_applicable
from .infeasibility import observer_infeasibility
from .rounding import projected_storage, rational_above, round_matrix

__all__ = ["certify_observer_robust", "asymptotic_gain", "gain_bound"]

DIGITS = (4, 6, 8, 10, 12)
FRACTIONS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.97)


def asymptotic_gain(gv: float, gd: float, nu: float, weights) -> float:
    """The envelope's asymptote (gamma_v w_v + gamma_d w_d) / nu.

    Parameters
    ----------
    gv, gd : float
        The gains.
    nu : float
        The rate.
    weights : tuple of float
        (v_max, d_max), or (1, 1) per unit.

    Returns
    -------
    float
    """
    return (gv * weights[0] + gd * weights[1]) / nu if nu > 0 else float("inf")


def certify_observer_robust(system: System, design: str = "observer-robust", *, digits=DIGITS,
                            solvers=("CLARABEL", "SCS"), maximize_rate: bool = False, nu=None) -> Certificate:
    """The basic observer with the least certified asymptotic error under noise (and disturbance), proved exactly.

    Parameters
    ----------
    system : System
        The plant (its ``Bd``, ``v_max``, ``d_max`` when stated; per unit otherwise).
    design : str
        ``observer-robust``.
    digits : sequence of int
        Rounding grids, coarsest first.
    solvers : sequence of str
        cvxpy solver names.
    maximize_rate : bool
        Ignored (the rate is part of the search; kept for the common signature).
    nu : float, optional
        A fixed rate instead of the sweep.

    Returns
    -------
    Certificate
        ``verified`` (gamma_v, gamma_d, nu proved), ``infeasible`` (LMI (30) with K = 0 has no solution: a Farkas
        certificate), ``not-applicable`` (D != 0), ``unverified`` or ``infeasible-numerical``.
    """
    t0 = time.perf_counter()
    if system.D is not None and not exact.is_zero(system.D):
        return not_applicable(system, design, "the noise gain is proved for LMI (30); with D != 0 the observer "
                                              "design is Remark 5's (43), for which theorems/noise_iss.py has no "
                                              "argument")
    A, G, H, C = (system.num(k) for k in ("A", "G", "H", "C"))
    Bd = system.num("Bd") if system.Bd is not None else None
    w = (float(system.v_max) if system.v_max else 1.0,
         (float(system.d_max) if system.d_max else 1.0) if Bd is not None else 0.0)
    weights = (w[0] ** 2, w[1] ** 2)
    with phase("the largest rate of LMI (30) with K = 0"):
        top = lmi.maximize_rate(lambda r: lmi.solve_observer_lmi(A, G, H, C, extended=False, solvers=solvers, rate=r))
    best = None
    if top > 0:
        rates = [float(nu)] if nu is not None else [f * top for f in FRACTIONS]
        tried = {}

        def at(r):
            if r not in tried:
                with phase(f"least noise gain at nu = {r:.4g}"):
                    tried[r] = lmi.solve_noise_gain_lmi(A, G, H, C, Bd, nu=r, weights=weights, solvers=solvers)
            return tried[r]

        def score(res):
            return asymptotic_gain(np.sqrt(res.gv2), np.sqrt(res.gd2), res.nu, w) if res.P is not None else np.inf

        for r in rates:
            at(r)
        if nu is None:                          # refine around the best grid point (golden-section steps)
            cand = min(tried.values(), key=score)
            grid = sorted(tried)
            i = grid.index(cand.nu)
            lo = grid[i - 1] if i else 0.5 * grid[0]
            hi = grid[i + 1] if i + 1 < len(grid) else top
            for _ in range(8):
                a, b = lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo)
                if score(at(a)) <= score(at(b)):
                    hi = b
                else:
                    lo = a
        best = min(tried.values(), key=score)
        if best.P is None:
            best = None
    prov = {"solve_seconds": round(time.perf_counter() - t0, 4), "rate_of_30": top,
            "weights": {"v_max": w[0], "d_max": w[1]}}
    last = None
    if best is not None:
        prov.update(solver=best.solver, solver_status=best.status, nu_asked=best.nu,
                    float_asymptote=asymptotic_gain(np.sqrt(best.gv2), np.sqrt(best.gd2), best.nu, w))
        for d in digits:
            with phase(f"rounding the solver's candidate to {d} digits"):
                cand = _rounded(system, design, best, d, Bd is not None)
            if cand is None:
                continue
            cand.provenance = {**prov, "digits": d}
            last = cand
            if cand.verdict.holds:
                return cand
    with phase("no candidate verified: looking for an exact infeasibility certificate (Farkas)"):
        infeasible = observer_infeasibility(system, "observer-basic", solvers=solvers)
    if infeasible is not None:
        cert = Certificate(design=design, status="infeasible", system=system, dual=infeasible.dual,
                           provenance={**prov, **infeasible.provenance})
        return cert.judged()
    status = "unverified" if last is not None else "infeasible-numerical"
    cert = last if last is not None else Certificate(design=design, status=status, system=system)
    cert.status = status
    cert.provenance = {**prov, **cert.provenance}
    return cert


def gain_bound(m) -> Fraction:
    """A short rational gamma with gamma^2 I - m >= 0 (exactly), from the float sqrt(lambda_max(m)) pushed up.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        A symmetric positive semidefinite matrix (L^T P L, Bd^T P Bd).

    Returns
    -------
    fractions.Fraction
    """
    mf = float_view(m)
    lam = max(float(np.max(np.linalg.eigvalsh((mf + mf.T) / 2))), 0.0)
    slack = 1e-9
    for _ in range(8):
        g = rational_above(np.sqrt(lam) * (1 + slack) + 1e-300, sig=12)
        if exact.is_positive_semidefinite(exact.identity(m.shape[0]) * exact.qq(g * g) - m):
            return g
        slack *= 100
    return rational_above(np.sqrt(lam) * 2 + 1, sig=12)


def _rounded(system: System, design: str, num, d: int, with_bd: bool) -> Certificate:
    p = projected_storage(system.G, system.H, round_matrix(num.P, d))
    l_gain = round_matrix(num.L, d)
    q = lyapunov_q(system.A - l_gain * system.C, p)
    constants = {"gamma_v": gain_bound(l_gain.transpose() * p * l_gain)}
    if with_bd:
        constants["gamma_d"] = gain_bound(system.Bd.transpose() * p * system.Bd)
    cert = Certificate(design=design, status="verified", system=system,
                       witness={"P": p, "L": l_gain, "K": exact.zeros(system.l, system.p), "Q": q},
                       margins=margins_of(p, q), constants=constants)
    return cert.judged()
