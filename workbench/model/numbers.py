"""Where numbers change kind in the model, and nowhere else.

* :func:`exact_number` - user data given as a binary float becomes the decimal that ``repr`` writes
  (0.1 -> Decimal("0.1") = 1/10, the contract's "a decimal means that decimal"); the kernel refuses
  floats, so every float on its way to an exact matrix passes here.
* :func:`float_view` - an exact matrix as a float array, for the numerics (simulation, LMI solvers,
  plots); the exact matrix stays the reference.
* :func:`float_problem`, :func:`checked_float`, :func:`check_float_range` - every exact number that the
  numerics will read as a double is range-checked where it is parsed: its magnitude at most
  ``FLOAT_MAX`` = 1e150 (so that a product of two stays finite) and, when nonzero, at least ``FLOAT_MIN``
  = 1e-300 (above the subnormal doubles, which would change its value).  Beyond that the input is refused
  (exit 2 naming file and key) instead of overflowing to inf, NaN or 0 later.

Solver output (floats from an SDP) becomes exact by a different, documented policy: rounding to a
decimal grid and exact projection (:mod:`workbench.synthesis.rounding`).
"""
from __future__ import annotations

from decimal import Decimal
from fractions import Fraction

import numpy as np

from ..errors import InputError

__all__ = ["exact_number", "float_view", "float_problem", "checked_float", "check_float_range", "FLOAT_MAX",
           "FLOAT_MIN"]

FLOAT_MAX = 10 ** 150
FLOAT_MIN = Fraction(1, 10 ** 300)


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
    values = [int(x.numerator) / int(x.denominator) for row in m.to_list() for x in row]
    return np.array(values, dtype=float).reshape(rows, cols)


def float_problem(q) -> str | None:
    """Why the exact number ``q`` cannot be read as a double faithfully (module docstring), or None.

    Parameters
    ----------
    q : fractions.Fraction, int or a QQ element
        The number.

    Returns
    -------
    str or None
    """
    num, den = int(q.numerator), int(q.denominator)
    if abs(num) > FLOAT_MAX * den:
        return (f"a number of magnitude about 1e{len(str(abs(num) // den)) - 1} is beyond the range the numerics "
                f"read (at most 1e150 in magnitude)")
    if num and abs(num) * FLOAT_MIN.denominator < den:
        return "a nonzero number below 1e-300 in magnitude would become a subnormal or zero double"
    return None


def checked_float(q, *, key: str, file: str | None = None) -> float:
    """``float(q)`` after :func:`float_problem`.

    Parameters
    ----------
    q : fractions.Fraction or int
        The exact number.
    key : str
        Where it was read (for the message).
    file : str, optional
        The file it was read from.

    Returns
    -------
    float

    Raises
    ------
    InputError
        Naming file and key.
    """
    q = Fraction(q)
    why = float_problem(q)
    if why:
        raise InputError(why, file=file, key=key)
    return float(q)


def check_float_range(m, *, key: str, file: str | None = None) -> None:
    """Every entry of the exact matrix ``m`` passes :func:`float_problem`.

    Parameters
    ----------
    m : sympy.polys.matrices.DomainMatrix
        The exact matrix.
    key : str
        Its key (for the message).
    file : str, optional
        Its file.

    Raises
    ------
    InputError
        Naming file, key and entry.
    """
    for i, row in enumerate(m.to_list()):
        for j, x in enumerate(row):
            why = float_problem(x)
            if why:
                raise InputError(f"entry ({i}, {j}): {why}", file=file, key=key)
