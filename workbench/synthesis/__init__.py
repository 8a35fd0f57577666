"""Synthesis: gains and witnesses by LMI, rounded to exact rationals and judged by the kernel.

:func:`certify` dispatches on the design through the kernel's registry (:mod:`certificates.designs`):
one synthesis function per design name, checked at import.  Layers: :mod:`.lmi` (the one module that
talks to cvxpy), :mod:`.rounding` (floats to rationals), :mod:`.certificate`, :mod:`.observer`,
:mod:`.feedback`, :mod:`.loop`, :mod:`.infeasibility`, :mod:`.zero_dynamics` (large observers without an SDP).
"""
from __future__ import annotations

from fractions import Fraction

from certificates import DESIGN_NAMES, exact
from certificates.limits import MAX_STATES

from ..errors import InputError
from ..model.systems import System
from . import lmi
from .certificate import Certificate, margins_of, verify
from .feedback import certify_state_feedback
from .loop import certify_closed_loop
from .observer import certify_observer, certify_observer_zero_dynamics
from .robust import certify_observer_robust
from .solvers import SolverChoice, solver_choice

__all__ = ["certify", "Certificate", "verify", "margins_of", "SYNTHESIS", "SolverChoice", "solver_choice",
           "SCS_FIRST_STATES", "CLARABEL_MAX_STATES", "ZERO_DYNAMICS_FIRST_STATES"]

# From this many states the observers are tried with SCS first (certify's docstring); measured on decimal
# data at n = 100: SCS 36 s and 0.5 GB, Clarabel 96 s and 3.3 GB (benchmarks/test_scale_bench.py).  Clarabel's
# cost grows like n^6 (its KKT system holds two dense n(n+1)/2-square blocks): from CLARABEL_MAX_STATES on it is
# not the fallback either (at n = 200 those blocks alone are 6.5 GB); a user can still ask for it by name.
SCS_FIRST_STATES = 80
# From this many states the observers (default solvers, D = 0, no rate search) first try the construction of
# workbench.synthesis.zero_dynamics (a Lyapunov equation, no SDP; users' data with a measured map input at
# n = 100: 0.4 s and a 2 to 8 s kernel check, where SCS takes 30 s or more, docs/benchmarks.md); smaller observers
# keep the SDP's largest margin.  Where the zero dynamics are not Hurwitz and l = p, the same reduction leaves an SDP
# in Y alone, solved in A_kk's modal coordinates (one SCS solve with an almost diagonal linear system: users' data,
# basic, n = 100: 8 s where the SDP in (P, L) takes 40 s)
ZERO_DYNAMICS_FIRST_STATES = SCS_FIRST_STATES
CLARABEL_MAX_STATES = 100
SCS_LOOSE_EPS = 1e-6

SYNTHESIS = {
    "observer-basic": certify_observer,
    "observer-extended": certify_observer,
    "observer-robust": certify_observer_robust,
    "state-feedback": lambda system, design, **kw: certify_state_feedback(system, **kw),
    "closed-loop": lambda system, design, route=None, **kw: certify_closed_loop(system, route=route, **kw),
}
assert tuple(SYNTHESIS) == DESIGN_NAMES, "every design of the registry needs exactly one synthesis"


def certify(system: System, design: str = "observer-basic", *, solvers=None, solver_options: dict | None = None,
            maximize_rate: bool = False, route: str | None = None) -> Certificate:
    """Synthesize and exactly verify a certificate for one design.

    Parameters
    ----------
    system : System
        The plant (exact data).
    design : str
        A design of the registry: ``observer-basic``, ``observer-extended``, ``state-feedback`` or
        ``closed-loop`` (``certificates.DESIGN_NAMES``).
    solvers : sequence of str, optional
        cvxpy solver names (any case), tried in order; default CLARABEL then SCS (for the observers with
        n >= SCS_FIRST_STATES: SCS alone first, then, below CLARABEL_MAX_STATES, the default order unless its
        candidate verifies or proves infeasibility).  Each must be installed.
    solver_options : dict, optional
        Keyword arguments for the solver (cvxpy's names: ``{"max_iter": 500}``), or ``{NAME: {...}}`` per
        solver.  The certificate's ``provenance.solvers`` records them, the versions and every solve's status.
        With neither given, observers (D = 0) from ZERO_DYNAMICS_FIRST_STATES states on first try the construction
        of :mod:`workbench.synthesis.zero_dynamics` (no SDP; it applies when the zero dynamics of (A, G, C) are
        Hurwitz), also beyond the synthesis limit MAX_SYNTHESIS_STATES, up to the kernel's MAX_STATES.
    maximize_rate : bool
        The largest certified P-norm rate nu (bisection or, for the loop, a longer search) instead of the
        largest margin.
    route : {None, "separation", "direct", "basic", "bounded-range"}
        For ``closed-loop`` (separation, direct) and ``observer-robust`` (basic: K = 0; bounded-range: the
        extended observer for a map of bounded range): one route (None: every route that applies, the sharper
        certificate kept).

    Returns
    -------
    Certificate
        Judged by the kernel; ``cert.verdict`` carries the proposition it proves.

    Raises
    ------
    InputError
        For an unknown design, a system beyond the synthesis size limit, a solver that is not installed or an
        option it rejects.  A system outside the design's theorem (e.g. D != 0 for state feedback) is not an
        error: its certificate has status ``not-applicable`` and says why.
    """
    if design not in SYNTHESIS:
        raise InputError(f"design={design!r} must be one of {', '.join(DESIGN_NAMES)}", key="--design")
    if maximize_rate:
        # the rate search certifies at a margin below its sup and can land under the default solve's rate (Section 6:
        # 0.0999766 against 0.0999999): both are computed and the larger proved rate is kept
        best = _certify(system, design, solvers, solver_options, True, route)
        base = _certify(system, design, solvers, solver_options, False, route)
        rate = lambda c: c.margins.get("decay_rate_lower", Fraction(-1)) if c.verified else Fraction(-2)
        if rate(base) > rate(best):
            base.provenance = {**base.provenance, "maximize_rate": "the default solve's rate was the larger"}
            return base
        return best
    return _certify(system, design, solvers, solver_options, False, route)


def _certify(system: System, design: str, solvers, solver_options, maximize_rate: bool, route) -> Certificate:
    observer = design in ("observer-basic", "observer-extended") and (system.D is None or exact.is_zero(system.D))
    if observer and solvers is None and not solver_options and not maximize_rate and \
            system.n >= ZERO_DYNAMICS_FIRST_STATES:
        # large observers: the construction without an SDP first (workbench.synthesis.zero_dynamics); it needs no
        # solver, so it also runs beyond the synthesis limit, up to the kernel's
        if system.n <= MAX_STATES:
            modal = solver_choice(("SCS",))
            cert = certify_observer_zero_dynamics(system, design, sdp=modal)
            if cert is not None:              # the modal SDP logs its SCS solves; the construction solves nothing
                solvers = ({**modal.summary(), "construction": "the zero dynamics' Lyapunov inequality in modal "
                                                               "coordinates"} if modal.log else
                           {"tried": [], "solves": 0, "construction": "zero dynamics, no SDP"})
                cert.provenance = {**cert.provenance, "solvers": solvers}
                return cert
        lmi.check_synthesis_size(system.n, tried="neither the zero-dynamics construction (no SDP) nor its Lyapunov "
                                                 "inequality in modal coordinates gave a verified certificate")
    lmi.check_synthesis_size(system.n)
    extra = {"route": route} if design in ("closed-loop", "observer-robust") else {}
    allowed = {"closed-loop": ("separation", "direct"), "observer-robust": ("basic", "bounded-range")}
    if route is not None and route not in allowed.get(design, ()):
        raise InputError(f"route={route!r} does not apply to {design}" + (
            f" (its routes: {', '.join(allowed[design])})" if design in allowed else
            " (routes exist for closed-loop and observer-robust)"), key="--route")
    if solvers is None and not solver_options and design in ("observer-basic", "observer-extended") and \
            system.n >= SCS_FIRST_STATES and (system.D is None or exact.is_zero(system.D)):
        # large observers: SCS first (its equality residual does not matter here, the equality is eliminated
        # exactly; Clarabel's KKT system for two n x n PSD cones needs 3.3 GB at n = 100), the default order
        # when its candidate does not verify, below CLARABEL_MAX_STATES
        # SCS at eps = SCS_LOOSE_EPS first: the rounding needs 4 to 8 digits, not 9, and SCS's iterations grow
        # like log(1/eps) with a large constant (users' data, n = 100 basic: 80 s at 1e-6 against 334 s at 1e-9,
        # both verified); only when no rounding of that candidate verifies is the tight solve paid
        loose = solver_choice(("SCS",), {"eps": SCS_LOOSE_EPS})
        cert = SYNTHESIS[design](system, design, solvers=loose, maximize_rate=maximize_rate)
        if cert.status in ("verified", "infeasible"):
            cert.provenance = {**cert.provenance, "solvers": loose.summary()}
            return cert
        scs = solver_choice(("SCS",))
        cert = SYNTHESIS[design](system, design, solvers=scs, maximize_rate=maximize_rate)
        if cert.status in ("verified", "infeasible") or system.n >= CLARABEL_MAX_STATES:
            cert.provenance = {**cert.provenance, "solvers": scs.summary(), "loose_scs": "no rounding verified"}
            return cert
    choice = solver_choice(solvers, solver_options)
    cert = SYNTHESIS[design](system, design, solvers=choice, maximize_rate=maximize_rate, **extra)
    cert.provenance = {**cert.provenance, "solvers": choice.summary()}
    return cert
