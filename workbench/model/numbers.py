"""Where numbers change kind in the model, and nowhere else.

* :func:`exact_number` - user data given as a binary float becomes the decimal that ``repr`` writes
  (0.1 -> Decimal("0.1") = 1/10, the contract's "a decimal means that decimal"); the kernel refuses
  floats, so every float on its way to an exact matrix passes here.
* :func:`float_view` - an exact matrix as a float array, for the numerics (simulation, LMI solvers,
  plots); the exact matrix stays the reference.

Solver output (floats from an SDP) becomes exact by a different, documented policy: rounding to a
decimal grid and exact projection (:mod:`workbench.synthesis.rounding`).
"""
from __future__ import annotations

from decimal import Decimal

import numpy as np

from ..errors import InputError

__all__ = ["exact_number", "float_view"]


def exact_number(x):
    """The exact number that a value given as data means.

    Parameters
    ----------
    x : object
        A Python or numpy number, a string, a Fraction or a Decimal.

    Returns
    -------
    object
        ``Decimal(repr(x))`` for a binary float (numpy floats included), a Python int for a numpy
        integer, and ``x`` itself otherwise (the kernel's strict parser then reads it).

    Raises
    ------
    InputError
        For ``nan`` and infinities.
    """
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float):
        if x != x or x in (float("inf"), float("-inf")):
            raise InputError(f"{x!r} is not a finite number")
        return Decimal(repr(x))
    return x


def float_view(m) -> np.ndarray:
    """An exact matrix (``DomainMatrix`` over QQ) as a float array of the same shape.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        The exact matrix.

    Returns
    -------
    numpy.ndarray
        Each entry rounded once to the nearest double.
    """
    rows, cols = m.shape
    out = np.empty((rows, cols))
    for i, row in enumerate(m.to_list()):
        for j, x in enumerate(row):
            out[i, j] = int(x.numerator) / int(x.denominator)
    return out
