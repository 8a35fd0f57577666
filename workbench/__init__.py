"""The untrusted engine: it proposes, the kernel (:mod:`certificates`) disposes.

Layers (each a package with one job; docs/architecture.md has the map):

* :mod:`workbench.model` - systems, inputs, set-valued maps, the one place numbers change kind;
* :mod:`workbench.synthesis` - LMI synthesis, rounding, certificates, :func:`certify`;
* :mod:`workbench.simulation` - the Moreau integrator and trajectories, :func:`simulate`;
* :mod:`workbench.io` - trajectory writers and counterexample files;
* :mod:`workbench.strategies` - hypothesis strategies for the paper's objects;
* :mod:`workbench.crosscheck` - Siconos;
* :mod:`workbench.cli` - the ``workbench`` command line;
* :mod:`workbench.api` - :func:`simulate` and :func:`certify` as the package exports them: systems, inputs and
  certificates given as files, names, arrays or objects.
"""
from .errors import InputError, NonFiniteTrajectory, SolverError, StepError, WorkbenchError

__all__ = ["Certificate", "certify", "verify", "simulate", "InputError", "NonFiniteTrajectory", "SolverError",
           "StepError", "WorkbenchError", "System", "load_system", "system_from_arrays", "system_from_statespace"]

# The exports below load on first use (numpy, sympy, cvxpy and numba stay unloaded until something needs them:
# ``workbench --version`` starts in a blink, benchmarks/test_startup_bench.py pins it).
_LAZY = {"certify": ".api", "simulate": ".api", "Certificate": ".synthesis", "verify": ".synthesis",
         "System": ".model", "load_system": ".model", "system_from_arrays": ".model",
         "system_from_statespace": ".model"}


def __getattr__(name: str):
    if name in _LAZY:
        from importlib import import_module
        return getattr(import_module(_LAZY[name], __name__), name)
    raise AttributeError(f"module 'workbench' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
