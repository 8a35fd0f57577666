"""State feedback u = M x (Theorem 6), with the loop's own triple (A + BM, G, H + EM).

Solve :func:`workbench.synthesis.lmi.solve_state_feedback_lmi` for X = Px^{-1} and M; round M and project
it exactly onto {M : (H + E M) G symmetric} (the solvability condition of G^T Px = H + E M), round
Px = X^{-1} and project it exactly onto {Px = Px^T : G^T Px = H + E M}
(:func:`workbench.synthesis.rounding.projected_storage`); Qx = -(A+BM)^T Px - Px (A+BM) exactly.
Without a verified candidate, :func:`workbench.synthesis.infeasibility.state_feedback_infeasibility`
looks for an exact proof that no M exists.
"""
from __future__ import annotations

import time

import numpy as np

from certificates import exact
from certificates.checks import lyapunov_q

from ..errors import InputError
from ..model.systems import System
from . import lmi
from .certificate import Certificate, margins_of, plainly_indefinite
from .infeasibility import state_feedback_infeasibility
from .rounding import project_symmetric_product, projected_storage, round_matrix

__all__ = ["certify_state_feedback", "theorem6_scope", "not_applicable", "DIGITS"]

DIGITS = (4, 6, 8, 10, 12, 14)


def theorem6_scope(system: System, design: str) -> str | None:
    """Why a system is outside Theorems 6-9, or None: D != 0 (they are for (13)), an origin that is not admissible
    (the canonical F: 0 not in S(0)), or a polyhedral map whose set does not move by a translation of z.

    Parameters
    ----------
    system : System
        The plant.
    design : str
        The design asked for (for the message).

    Returns
    -------
    str or None
        The reason, naming matrices.D or matrices.F.
    """
    if system.D is not None and not exact.is_zero(system.D):
        return (f"design {design}: matrices.D != 0 is outside Theorems 6-9, which are for (13) without feedthrough "
                "(observers with D: observer-basic / observer-extended use (43), Remark 5)")
    canon = system.canonical
    if canon.origin_admissible() is False:
        return (f"design {design}: the origin is not admissible (0 is not in S(0): matrices.F, with the map's F, has a "
                "negative entry; 0 <= w _|_ F >= 0 fails) and no loop can decay to it")
    if canon.E is None:
        return (f"design {design}: the normal-cone map's set S(u) = {{z : M z + N u + F >= 0}} does not move by a "
                "translation of z (no E with N = M E), so u = M x gives no loop of the form (52)")
    return None


def not_applicable(system: System, design: str, why: str, route: str = "") -> Certificate:
    """The answer for a system outside the design's theorem: status ``not-applicable``, the reason in provenance.

    Parameters
    ----------
    system : System
        The plant.
    design : str
        The design.
    why : str
        The reason (:func:`theorem6_scope`).
    route : str
        The closed-loop route, if any.

    Returns
    -------
    Certificate
    """
    return Certificate(design=design, status="not-applicable", system=system, route=route, provenance={"why": why})


def certify_state_feedback(system: System, *, solvers=("CLARABEL", "SCS"), maximize_rate: bool = False) -> Certificate:
    """Synthesize and exactly verify a state feedback (module docstring).

    Parameters
    ----------
    system : System
        The plant.
    solvers : sequence of str
        cvxpy solver names, tried in order.
    maximize_rate : bool
        Find the largest rate nu with Qx - 2 nu Px >= 0 (bisection) and certify at 95% of it.

    Returns
    -------
    workbench.synthesis.Certificate
        ``verified``, ``infeasible`` (an exact Farkas certificate), ``unverified`` or ``infeasible-numerical``.

    Raises
    ------
    InputError
        For a system outside Theorem 6 (:func:`theorem6_scope`), status ``not-applicable``.

    References
    ----------
    Brogliato & Heemels, Theorem 6, (51)-(53).
    """
    why = theorem6_scope(system, "state-feedback")
    if why:
        return not_applicable(system, "state-feedback", why)
    a, b, g, h, e = system.A, system.B, system.G, system.H, system.effective_E
    data = (system.num("A"), system.num("B"), system.num("G"), system.num("H"), system.num("effective_E"))
    rate = 0.0
    if maximize_rate:
        rate = 0.95 * lmi.maximize_rate(lambda nu: lmi.solve_state_feedback_lmi(*data, solvers=solvers, rate=nu,
                                                                                reuse=True))
    num = lmi.solve_state_feedback_lmi(*data, solvers=solvers, rate=rate)
    prov = {"solver": num.solver, "solver_status": num.status, "homogenized_margin": num.margin}
    if maximize_rate:
        prov["rate_asked"] = rate

    def verified_from(num) -> tuple[Certificate | None, Certificate | None]:
        """(the first rounding of the candidate the kernel verifies or None, the last candidate tried or None)."""
        last = None
        if num.X is None:
            return None, None
        px_float = np.linalg.inv(num.X)
        px_float = (px_float + px_float.T) / 2
        for d in DIGITS:
            m = project_symmetric_product(h * g, e, g, round_matrix(num.M, d))
            if m is None:
                continue
            px = projected_storage(g, h + e * m, round_matrix(px_float, d))
            qx = lyapunov_q(a + b * m, px)
            witness = {"Px": px, "M": m, "Qx": qx}
            if plainly_indefinite(px, qx):    # the kernel would refute it: not sent (judged below if it is the last)
                last = Certificate(design="state-feedback", status="unverified", system=system, witness=witness,
                                   provenance={**prov, "digits": d})
                continue
            cert = Certificate(design="state-feedback", status="verified", system=system, witness=witness,
                               margins=margins_of(px, qx), provenance={**prov, "digits": d})
            last = cert.judged()
            if cert.verdict.holds:
                return cert, last
        return None, last

    found, last = verified_from(num)
    if found is not None:
        return found
    infeasible = state_feedback_infeasibility(system, solvers)
    if infeasible is not None:
        infeasible.provenance = {**prov, **infeasible.provenance}
        return infeasible
    # nothing verified and no proof of infeasibility: once more at tight settings (lmi.TIGHT_FEEDBACK_CLARABEL),
    # whatever the margin (unlike the observer's retry, lmi.margin_unresolved: two of the measured candidates that
    # did not verify had t = 3.3e-7, above TIGHT_RETRY_BELOW)
    t1 = time.perf_counter()
    retry = lmi.solve_state_feedback_lmi(*data, solvers=solvers, rate=rate, tight=True)
    prov["unresolved_retry"] = lmi.solve_record(retry, t1)
    found, last_retry = verified_from(retry)
    if found is not None:
        return found
    last = last_retry or last
    if last is not None and last.verdict is None:
        last.judged()                         # the candidate reported carries the kernel's verdict
    status = "unverified" if last is not None else "infeasible-numerical"
    cert = last or Certificate(design="state-feedback", status=status, system=system)
    cert.status = status
    cert.provenance = {**prov, **cert.provenance}
    return cert
