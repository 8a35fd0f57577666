"""Which SDP solver cvxpy uses, with which options, and what each solve reported.

A :class:`SolverChoice` travels where a tuple of solver names used to (every synthesis function's
``solvers`` argument accepts either): names are cvxpy's (``CLARABEL``, ``SCS``, ``MOSEK``, ...; any case),
checked against ``cvxpy.installed_solvers()`` before anything is solved, and ``options`` are passed to the
solver as cvxpy keyword arguments (Clarabel's settings, SCS's ``eps_abs``, ...).  A solver option the solver
does not know is an error, not a silent ``infeasible-numerical``.  Each solve is logged (solver, status,
seconds); :meth:`SolverChoice.summary` goes into the certificate's provenance with the versions.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

from ..errors import InputError

__all__ = ["SolverChoice", "solver_choice", "SDP_SOLVERS", "DEFAULT_SOLVERS"]

# cvxpy solvers that accept the semidefinite cones of LMI (30)
SDP_SOLVERS = ("CLARABEL", "SCS", "MOSEK", "CVXOPT", "COPT", "SDPA")
DEFAULT_SOLVERS = ("CLARABEL", "SCS")
# the workbench's own settings for SCS (first-order: it needs tight tolerances and many iterations)
_SCS_DEFAULTS = {"eps": 1e-9, "max_iters": 200_000}
# and for Clarabel: a static regularization above its default 1e-8 (workbench.synthesis.lmi's docstring: the
# default stops at the first iteration on users'-data extended observers)
_CLARABEL_DEFAULTS = {"static_regularization_constant": 1e-6}


@dataclass
class SolverChoice:
    """Solver names tried in order, per-solver options, and the log of every solve."""
    names: tuple[str, ...] = DEFAULT_SOLVERS
    options: dict = field(default_factory=dict)       # {NAME: {option: value}}
    log: list = field(default_factory=list)           # [(name, status, seconds)]

    def options_for(self, name: str, problem: dict | None = None) -> dict:
        """The keyword arguments for one solver: the workbench's SCS and Clarabel defaults, under a problem's own
        settings, under the user's options.

        Parameters
        ----------
        name : str
            A solver name.
        problem : dict, optional
            A problem's own settings, {NAME: {option: value}} (a retry's tight tolerances, say).

        Returns
        -------
        dict
        """
        base = dict({"SCS": _SCS_DEFAULTS, "CLARABEL": _CLARABEL_DEFAULTS}.get(name, {}))
        base.update((problem or {}).get(name, {}))
        base.update(self.options.get(name, {}))
        return base

    def summary(self) -> dict:
        """What the certificate's provenance records: solvers, options, versions, solves and time.

        Returns
        -------
        dict
        """
        import cvxpy

        versions = {"cvxpy": cvxpy.__version__}
        for name in self.names:
            mod = {"CLARABEL": "clarabel", "SCS": "scs", "MOSEK": "mosek", "CVXOPT": "cvxopt"}.get(name)
            if mod:
                try:
                    versions[mod] = __import__(mod).__version__
                except (ImportError, AttributeError):
                    pass
        out = {"tried": list(self.names), "versions": versions, "solves": len(self.log),
               "solve_seconds": round(sum(s for _, _, s in self.log), 4)}
        if self.options:
            out["options"] = self.options
        if self.log:
            out["last"] = {"solver": self.log[-1][0], "status": self.log[-1][1]}
        return out


@lru_cache(maxsize=1)
def _installed_solvers() -> frozenset:
    """cvxpy's installed solvers, asked once per process: cvxpy tries to import every solver it knows on each
    call (0.9 ms), and a campaign of SDPs chooses its solvers several times per example (6% of example1's)."""
    import cvxpy
    return frozenset(cvxpy.installed_solvers())


def solver_choice(solvers=None, options: dict | None = None) -> SolverChoice:
    """A checked :class:`SolverChoice` from names (any case) and options.

    Parameters
    ----------
    solvers : sequence of str or SolverChoice, optional
        cvxpy solver names in the order to try (default CLARABEL then SCS).
    options : dict, optional
        ``{option: value}`` for a single solver, or ``{NAME: {option: value}}``.

    Returns
    -------
    SolverChoice

    Raises
    ------
    InputError
        For a solver that is unknown, not installed or not able to solve SDPs.
    """
    if isinstance(solvers, SolverChoice):
        return solvers
    names = tuple(str(n).upper() for n in (solvers or DEFAULT_SOLVERS))
    if isinstance(solvers, str):
        names = (solvers.upper(),)
    installed = _installed_solvers()
    usable = [s for s in SDP_SOLVERS if s in installed]
    for name in names:
        if name not in SDP_SOLVERS:
            raise InputError(f"{name!r} is not an SDP solver cvxpy knows (SDP solvers: {', '.join(SDP_SOLVERS)}; "
                             f"installed here: {', '.join(usable)})", key="--solver")
        if name not in installed:
            raise InputError(f"{name} is not installed (installed SDP solvers: {', '.join(usable)})", key="--solver")
    opts: dict = {}
    if options:
        if all(isinstance(v, dict) for v in options.values()) and all(k.upper() in SDP_SOLVERS for k in options):
            opts = {k.upper(): dict(v) for k, v in options.items()}
        else:
            opts = {name: dict(options) for name in names}
    return SolverChoice(names=names, options=opts)
