"""An exact event-driven reference for the integrator's tests: independent of the time-stepping code.

:func:`exact_trajectory` integrates a Lur'e system (and its observer, or the certainty-equivalence loop) with
piecewise-affine inputs and separable piecewise-linear maps exactly between events (matrix exponentials),
locates events to 1e-12 and projects at jumps (see :mod:`workbench.oracle.eventdriven`).
"""
from .eventdriven import ExactTrajectory, LureData, OracleError, exact_trajectory, loop_data, lure_data, observer_data

__all__ = ["exact_trajectory", "ExactTrajectory", "LureData", "OracleError", "lure_data", "observer_data",
           "loop_data"]
