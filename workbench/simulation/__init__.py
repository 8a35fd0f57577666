"""Simulation: the reference Moreau time-stepping integrator (:mod:`.engine`), its one-step solver
(:mod:`.stepsolver`), the theta-method step (:mod:`.stepper`), the plant and observer in internal Lur'e
form (:mod:`.parts`), the compiled loop (:mod:`.fastloop`) and trajectories (:mod:`.trajectory`)."""
from .engine import simulate, simulate_loop
from .parts import LurePart, observer_of, plant_of
from .stepper import Stepper
from .stepsolver import SOLVER_TOL, StepSolver
from .trajectory import Jump, Stage, StepFailure, Trajectory

__all__ = ["simulate", "simulate_loop", "LurePart", "observer_of", "plant_of", "Stepper", "SOLVER_TOL", "StepSolver", "Jump", "Stage",
           "StepFailure", "Trajectory"]
