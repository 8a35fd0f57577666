"""Observer synthesis: LMI (30) (Section 4) and Remark 5's quadruple (43) for systems with D.

Pipeline (each a named step; only the kernel's verdict may say ``verified``):

1. :func:`workbench.synthesis.lmi.solve_observer_lmi` - a float candidate (P, L, K) with a margin;
2. :func:`rounded_candidate` - round to a decimal grid (:mod:`workbench.synthesis.rounding`), then
   project exactly: K onto {(H - K C) G symmetric} (the solvability condition of G^T P = H - K C for
   symmetric P when G has full column rank), P onto {G^T P = H - K C}
   (:func:`workbench.synthesis.rounding.projected_storage`); L is rounded directly (small denominators);
3. rational margins (:func:`workbench.synthesis.certificate.margins_of`), each proved by the kernel;
4. :func:`certificates.verify_certificate` - the verdict; on failure a finer grid is tried.

For large observers ``certify`` first tries :func:`certify_observer_zero_dynamics`: step 1 replaced by the
construction of :mod:`workbench.synthesis.zero_dynamics` (no SDP), steps 2-4 the same.

When no candidate verifies, :func:`workbench.synthesis.infeasibility.observer_infeasibility` looks for
an exact proof that (30) has no solution.  Without one, the status is ``infeasible-numerical`` (never
``infeasible``), or ``unverified`` if the solver had a candidate that no rounding made exact.
"""
from __future__ import annotations

import time
from fractions import Fraction

import numpy as np

from certificates import exact
from certificates.checks import lyapunov_q
from certificates.errors import LimitError

from ..model.numbers import float_view
from ..model.systems import System
from ..progress import phase
from . import lmi
from .certificate import Certificate, margins_of, plainly_indefinite
from .infeasibility import observer_infeasibility
from .rounding import project_symmetric_product, projected_storage, round_matrix

__all__ = ["certify_observer", "certify_observer_zero_dynamics", "rounded_candidate", "hopeful_digits", "DIGITS"]

DIGITS = (4, 6, 8, 10, 12, 14, 16)


def certify_observer(system: System, design: str, *, digits=DIGITS, solvers=("CLARABEL", "SCS"),
                     maximize_rate: bool = False) -> Certificate:
    """Synthesize and exactly verify an observer certificate (module docstring).

    Parameters
    ----------
    system : System
        The plant; with D != 0 the design is Remark 5's (43).
    design : {"observer-basic", "observer-extended"}
        K = 0 (basic observer (17)/(19)) or K free (extended observer (18)/(19)).
    digits : sequence of int
        The rounding grids to try, coarsest first.
    solvers : sequence of str
        cvxpy solver names, tried in order.
    maximize_rate : bool
        Find the largest rate nu of (30) with Q - 2 nu P >= 0 (bisection), and certify at 95% of it.

    Returns
    -------
    Certificate
        Judged by the kernel: ``verified``, ``infeasible`` (an exact Farkas certificate of (30)),
        ``unverified`` or ``infeasible-numerical``.

    References
    ----------
    Brogliato & Heemels, LMI (30), Theorems 4 and 5, Remark 5 (43).
    """
    extended = design == "observer-extended"
    if system.D is not None and not exact.is_zero(system.D):
        return _certify_43(system, design, digits=digits, solvers=solvers)
    t0 = time.perf_counter()
    data = (system.num("A"), system.num("G"), system.num("H"), system.num("C"))
    rate = 0.0
    if maximize_rate:
        best = lmi.maximize_rate(lambda nu: lmi.solve_observer_lmi(*data, extended=extended, solvers=solvers, rate=nu,
                                                                   reuse=True))
        rate = 0.95 * best
    num = lmi.solve_observer_lmi(*data, extended=extended, solvers=solvers, rate=rate)
    prov = {"solver": num.solver, "solver_status": num.status, "homogenized_margin": num.margin,
            "formulation": num.formulation, "solve_seconds": round(time.perf_counter() - t0, 4)}
    if maximize_rate:
        prov["rate_asked"] = rate

    def verified_from(num: lmi.LmiResult, rescaled: str) -> tuple[Certificate | None, Certificate | None]:
        """(the first rounding the kernel verifies or None, the last candidate tried or None).  The candidate is
        rounded at once; only when no rounding of it verifies is the problem solved again, once, scaled by that
        candidate's P (a badly scaled P leaves the solver's tolerance large against its margin), recorded in the
        provenance under ``rescaled``."""
        last = None
        for attempt in range(2):
            if num.P is not None:
                for d in digits:
                    with phase(f"rounding the solver's candidate to {d} digits"):
                        cand = rounded_candidate(system, design, num, d)
                    if cand is None:
                        continue
                    cand.provenance = {**prov, "digits": d}
                    last = cand
                    if cand.verdict is not None and cand.verdict.holds:
                        return cand, last
            if attempt or num.P is None:
                break
            t1 = time.perf_counter()
            again = lmi.solve_observer_lmi(*data, extended=extended, solvers=solvers, rate=rate, like=num)
            prov[rescaled] = lmi.solve_record(again, t1)
            if again.P is None:
                break
            num = again
        return None, last

    found, last = verified_from(num, "rescaled_solve")
    if found is not None:
        return found
    with phase("no candidate verified: looking for an exact infeasibility certificate (Farkas)"):
        infeasible = observer_infeasibility(system, design, solvers=solvers)
    if infeasible is not None:
        infeasible.provenance = {**prov, **infeasible.provenance}
        return infeasible
    # nothing verified and a margin the first solve cannot tell from 0: once more, unbalanced and at tight tolerances
    # (lmi.TIGHT_RETRY_BELOW), after the Farkas search (an infeasible design at the boundary, Example 1's, has
    # t ~ 0 too, and the search proves it)
    if lmi.margin_unresolved(num):
        t1 = time.perf_counter()
        retry = lmi.solve_observer_lmi(*data, extended=extended, solvers=solvers, rate=rate, tight=True,
                                       balanced=False)
        prov["unresolved_retry"] = {**lmi.solve_record(retry, t1), "balanced": False}
        found, last_retry = verified_from(retry, "unresolved_retry_rescaled")
        if found is not None:
            return found
        last = last_retry or last
    if last is not None and last.verdict is None:
        last.judged()                         # the candidate reported carries the kernel's verdict, screened or not
    status = "unverified" if last is not None else "infeasible-numerical"
    cert = last if last is not None else Certificate(design=design, status=status, system=system)
    cert.status = status
    cert.provenance = {**prov, **cert.provenance}
    return cert


def certify_observer_zero_dynamics(system: System, design: str, *, digits=DIGITS,
                                    sdp=None) -> Certificate | None:
    """The kernel-verified certificate of the zero-dynamics construction
    (:func:`workbench.synthesis.zero_dynamics.zero_dynamics_candidates`), or None where the construction does not
    apply or no rounding of its candidate verifies (then the SDP decides).

    Parameters
    ----------
    system : System
        The plant, D = 0.
    design : {"observer-basic", "observer-extended"}
    digits : sequence of int
        The rounding grids to try, coarsest first.
    sdp : SolverChoice, optional
        Given (naming SCS), then, where the construction gives nothing, the reduced SDP in modal coordinates
        (l = p; one SCS solve per observer form, logged in the choice).

    Returns
    -------
    workbench.synthesis.Certificate or None
        Verified, or None.
    """
    from .zero_dynamics import zero_dynamics_candidates

    t0 = time.perf_counter()
    data = (system.num("A"), system.num("G"), system.num("H"), system.num("C"))
    candidates = zero_dynamics_candidates(*data, extended=design == "observer-extended", sdp=sdp)
    label = "the zero dynamics' construction" + (" (no SDP)" if sdp is None else ", then their modal SDP (SCS)")
    while True:
        with phase(label):          # the progress line names the SCS solve that next() may run
            num = next(candidates, None)
        if num is None:
            return None
        prov = {"solver": num.solver, "solver_status": num.status, "float_margin": num.margin,
                "formulation": num.formulation, "solve_seconds": round(time.perf_counter() - t0, 4)}
        for d in hopeful_digits(digits, num.margin):
            with phase(f"rounding the construction's candidate to {d} digits"):
                try:
                    cand = rounded_candidate(system, design, num, d)
                except LimitError:            # the exact projection's numbers beyond the kernel's limits
                    continue
            if cand is not None and cand.verdict is not None and cand.verdict.holds:
                cand.provenance = {**prov, "digits": d}
                return cand


# A grid of d digits is skipped when its spacing 10^-d exceeds HOPELESS_GRID times the candidate's float margin
# min(lambda_min / lambda_max) of P and Q: the rounding then moves P by more than its margin allows.  Over 58
# certified users' problems (n = 5 to 16, both observers, the construction and the modal SDP) the largest 10^-d /
# margin that still verified was 1.25; at n = 200 each failed rounding of the extended observer costs about 20 s.
HOPELESS_GRID = 10.0


def hopeful_digits(digits, margin: float) -> list:
    """The grids of ``digits`` worth rounding a candidate of float margin ``margin`` to (all of them when the
    margin is not a positive number; the finest always).

    Parameters
    ----------
    digits : sequence of int
        Coarsest first.
    margin : float
        min(lambda_min(P) / lambda_max(P), lambda_min(Q) / lambda_max(Q)) of the float candidate.

    Returns
    -------
    list of int
    """
    digits = list(digits)
    if not margin > 0:
        return digits
    return [d for d in digits if 10.0 ** -d <= HOPELESS_GRID * margin] or digits[-1:]


def rounded_candidate(system: System, design: str, num: lmi.LmiResult, d: int) -> Certificate | None:
    """Round the float solution to ``d`` digits, project exactly, add margins, let the kernel judge.

    Parameters
    ----------
    system : System
        The plant.
    design : str
        observer-basic or observer-extended.
    num : LmiResult
        The float candidate.
    d : int
        Significant digits of the rounding grid.

    Returns
    -------
    workbench.synthesis.Certificate or None
        None when K cannot be projected exactly; unjudged (``verdict`` None, status ``unverified``) when P or Q
        is plainly indefinite in floating point (:func:`~workbench.synthesis.certificate.plainly_indefinite`:
        the kernel would refute it).
    """
    if design == "observer-extended":
        k = project_symmetric_product(system.H * system.G, -exact.identity(system.l), system.C * system.G,
                                      round_matrix(num.K, d))
        if k is None:
            return None
    else:
        k = exact.zeros(system.l, system.p)
    p = projected_storage(system.G, system.H - k * system.C, round_matrix(num.P, d))
    l_gain = None
    if num.refit_gain:
        # L = P^-1 Z for the rounded, projected P rather than the float one: where cond(P) is large (1e9 on users'
        # data at n = 200) P L then stays the designed Z, which the rounding of P alone would move by about
        # 10^-d cond(P) ||Z||
        try:
            l_gain = round_matrix(np.linalg.solve(float_view(p), num.P @ num.L), d)
        except (np.linalg.LinAlgError, ValueError):
            pass
    if l_gain is None:
        l_gain = round_matrix(num.L, d)
    q = lyapunov_q(system.A - l_gain * system.C, p)
    witness = {"P": p, "L": l_gain, "K": k, "Q": q}
    if plainly_indefinite(p, q):
        return Certificate(design=design, status="unverified", system=system, witness=witness)
    cert = Certificate(design=design, status="verified", system=system, witness=witness, margins=margins_of(p, q))
    return cert.judged()


def _certify_43(system: System, design: str, *, digits, solvers) -> Certificate:
    """Remark 5 (systems with D): round (P, L, K, Q) of :func:`workbench.lmi.solve_observer_lmi_43`;
    Q is shrunk by 1% before rounding (slack for the exact (43) test); no equality to project on."""
    num = lmi.solve_observer_lmi_43(system.num("A"), system.num("G"), system.num("H"), system.num("C"),
                                    system.num("D"), extended=design == "observer-extended", solvers=solvers)
    prov = {"solver": num.solver, "solver_status": num.status, "margin": num.margin, "lmi": "(43)"}
    last = None
    if num.P is not None:
        for d in digits:
            p = round_matrix(num.P, d)
            p = (p + p.transpose()) * exact.qq(Fraction(1, 2))
            k = round_matrix(num.K, d) if design == "observer-extended" else exact.zeros(system.l, system.p)
            q = round_matrix(num.Q * 0.99, d)
            q = (q + q.transpose()) * exact.qq(Fraction(1, 2))
            cert = Certificate(design=design, status="verified", system=system,
                               witness={"P": p, "L": round_matrix(num.L, d), "K": k, "Q": q}, margins=margins_of(p, q),
                               provenance={**prov, "digits": d})
            last = cert.judged()
            if cert.verdict.holds:
                return cert
    cert = last or Certificate(design=design, status="infeasible-numerical", system=system, provenance=prov)
    if last is None:
        cert.status = "infeasible-numerical"
    return cert
