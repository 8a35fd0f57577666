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
from .api import certify, simulate
from .errors import InputError, NonFiniteTrajectory, SolverError, StepError, WorkbenchError
from .model import System, load_system, system_from_arrays, system_from_statespace
from .synthesis import Certificate, verify

__all__ = ["Certificate", "certify", "verify", "simulate", "InputError", "NonFiniteTrajectory", "SolverError",
           "StepError", "WorkbenchError", "System", "load_system", "system_from_arrays", "system_from_statespace"]
