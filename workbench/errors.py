"""One rooted error hierarchy for the engine (python-control style: subclasses of built-ins)."""
from __future__ import annotations


class WorkbenchError(Exception):
    """Root of every error the workbench raises on purpose."""


class InputError(WorkbenchError, ValueError):
    """Bad user input: the message names the file, the key and what is wrong (CLI exit 2)."""

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None):
        self.file, self.key, self.problem = file, key, message
        where = ": ".join(x for x in (file, key) if x)
        super().__init__(f"{where}: {message}" if where else message)

    def renamed(self, names: dict) -> "InputError":
        """The same error with its key renamed (the command line names a parameter by its flag).

        Parameters
        ----------
        names : dict
            Parameter name -> what to call it.

        Returns
        -------
        InputError
        """
        if self.key not in names:
            return self
        return InputError(self.problem, file=self.file, key=names[self.key])


class SolverError(WorkbenchError, RuntimeError):
    """A numerical solver failed in a way that is not evidence of infeasibility."""


class StepError(WorkbenchError, RuntimeError):
    """A Moreau step whose one-step problem has no unique solution."""


class NonFiniteTrajectory(WorkbenchError, ArithmeticError):
    """A simulation whose state left the doubles (inf or NaN); ``trajectory`` keeps the rows before it (CLI exit 1)."""

    def __init__(self, message: str, trajectory=None):
        self.trajectory = trajectory
        super().__init__(message)
