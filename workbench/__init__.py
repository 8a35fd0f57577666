"""The untrusted engine: system data, LMI synthesis, rounding, the command line.

It proposes; the kernel (:mod:`certificates`) disposes.
"""
from .certify import Certificate, certify, verify
from .errors import InputError, SolverError, StepError, WorkbenchError
from .systems import System, load_system, system_from_arrays, system_from_statespace

__all__ = ["Certificate", "certify", "verify", "InputError", "SolverError", "StepError", "WorkbenchError",
           "System", "load_system", "system_from_arrays", "system_from_statespace"]
