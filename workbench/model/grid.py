"""The exact step grid {k h} U breakpoints U {t_end}, built and read without per-row big-integer work.

Times are integers over one common denominator D (``Trajectory.t_int / denom``), so that breakpoints closer
than double precision stay distinct.  Section 6's input puts D beyond int64 (its breakpoints 3 - 2^-n, n <= 100,
need 2^100), and then every per-row operation on those integers is a Python big-integer operation: 0.1 to 0.5 us
each, and a simulation of 150 000 steps did five to ten of them per row.  Almost every row, though, is a plain
multiple k h of the step: what this module keeps beside the integers is ``k`` (int64, -1 for a row that is not a
multiple: a breakpoint between two steps, or t_end), and every reading of the grid that has a vectorized
form in k uses it:

* the float times k hn / hd (one correctly rounded division of two exact doubles, the value
  ``t_int / denom`` rounds to);
* the exact ``p/q`` strings (an int64 gcd of k hn and hd);
* the step lengths (k_{i+1} - k_i) h between two multiples.

Rows that are not multiples (few: the input's breakpoints) take the exact path.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence

import numpy as np

__all__ = ["Grid", "build_grid", "float_times", "time_strings", "INT53"]

INT53 = 2 ** 53          # integers below this are exact doubles


@dataclass(frozen=True)
class Grid:
    """Sorted exact times ``ints[i] / D``; ``k[i]`` is the multiple of ``h`` the time is, or -1."""
    ints: list[int]
    D: int
    k: np.ndarray
    h: Fraction

    def __len__(self) -> int:
        return len(self.ints)

    def steps(self) -> tuple[np.ndarray, list[Fraction]]:
        """(index of each step's length in ``order``, ``order``: the distinct lengths, exact).

        Returns
        -------
        tuple
        """
        k = self.k
        both = (k[:-1] >= 0) & (k[1:] >= 0)
        dk = np.where(both, np.diff(k), 0)
        lengths: dict[Fraction, int] = {}
        idx = np.empty(len(k) - 1, np.int64)
        uniq, inv = np.unique(dk[both], return_inverse=True)
        slots = [lengths.setdefault(int(d) * self.h, len(lengths)) for d in uniq]
        idx[both] = np.asarray(slots, np.int64)[inv] if len(slots) else np.zeros(0, np.int64)
        for i in np.flatnonzero(~both):
            idx[i] = lengths.setdefault(Fraction(self.ints[i + 1] - self.ints[i], self.D), len(lengths))
        return idx, list(lengths)

    def rows_at(self, times: Sequence[Fraction]) -> np.ndarray:
        """A boolean mask of the rows whose time is one of ``times`` (exact).

        Parameters
        ----------
        times : sequence of Fraction
            Times (those off the grid are ignored).

        Returns
        -------
        numpy.ndarray
        """
        mask = np.zeros(len(self.ints), bool)
        for t in times:
            ti = t * self.D
            if ti.denominator != 1:
                continue
            i = bisect.bisect_left(self.ints, int(ti))
            if i < len(self.ints) and self.ints[i] == ti:
                mask[i] = True
        return mask


def build_grid(t_end: Fraction, h: Fraction, breakpoints: Sequence[Fraction], D: int) -> Grid:
    """The grid {k h : k h <= t_end} U {b in breakpoints : 0 < b <= t_end} U {t_end} over the common denominator D.

    Parameters
    ----------
    t_end, h : Fraction
        Horizon and step.
    breakpoints : sequence of Fraction
        The input's breakpoints.
    D : int
        A common denominator of h, t_end and the breakpoints.

    Returns
    -------
    Grid
    """
    hi = int(h * D)
    last = t_end // h                                   # the last multiple of h at or before t_end
    extra = sorted({b for b in breakpoints if 0 < b <= t_end and (b / h).denominator != 1} |
                   ({t_end} if (t_end / h).denominator != 1 else set()))
    ints = list(range(0, int(last) * hi + 1, hi))       # C-speed: no per-row Python arithmetic
    k = np.arange(last + 1, dtype=np.int64)
    if extra:
        after = [int(b // h) for b in extra]            # b lies strictly between multiples after[j] and after[j] + 1
        pos = np.asarray(after, np.int64) + 1
        k = np.insert(k, pos, -1)
        out, prev = [], 0
        for p, b in zip(after, extra):
            out.extend(ints[prev:p + 1])
            out.append(int(b * D))
            prev = p + 1
        out.extend(ints[prev:])
        ints = out
    return Grid(ints, D, k, h)


def float_times(ints: Sequence[int], D: int, k: np.ndarray | None = None, h: Fraction | None = None) -> np.ndarray:
    """The times ``ints / D`` as doubles (each the correctly rounded value), vectorized where it can be.

    Parameters
    ----------
    ints : sequence of int
        Numerators.
    D : int
        Denominator.
    k, h : optional
        The rows' multiples of h (-1 where none), from :class:`Grid`.

    Returns
    -------
    numpy.ndarray
    """
    if _ints_below(ints, D, INT53):
        return np.asarray(ints, dtype=np.float64) / D
    if _multiples_below(k, h, INT53):
        out = (np.maximum(k, 0) * np.int64(h.numerator)).astype(np.float64) / h.denominator   # exact / exact: one rounding
        for i in np.flatnonzero(k < 0):
            out[i] = ints[i] / D
        return out
    return np.array([i / D for i in ints], dtype=np.float64)


def time_strings(ints: Sequence[int], D: int, k: np.ndarray | None = None, h: Fraction | None = None) -> list[str]:
    """The exact times ``ints / D`` in lowest terms as ``p/q`` strings (``p`` when q = 1).

    Parameters
    ----------
    ints : sequence of int
        Numerators over ``D``.
    D : int
        The common denominator.
    k, h : numpy.ndarray and Fraction, optional
        As for :func:`float_times`.

    Returns
    -------
    list of str
    """
    if _ints_below(ints, D, 2 ** 62):
        return _int64_fractions(*_lowest(np.asarray(ints, dtype=np.int64), np.int64(D)))
    if _multiples_below(k, h, 2 ** 62):
        out = _int64_fractions(*_lowest(np.maximum(k, 0) * np.int64(h.numerator), np.int64(h.denominator)))
        for i in np.flatnonzero(k < 0).tolist():      # off the multiples of h: Python's integers
            out[i] = _fraction_text(ints[i], D)
        return out
    return [_fraction_text(i, D) for i in ints]


def _fraction_text(i: int, D: int) -> str:
    g = math.gcd(i, D)
    return f"{i // g}" if D == g else f"{i // g}/{D // g}"


def _int64_fractions(num: np.ndarray, den: np.ndarray) -> list[str]:
    """``p/q`` (``p`` where q = 1) for int64 numerators and denominators q >= 1, the digits written in C by
    orjson: the table [[p, q], ...] as JSON is ``[[p,q],[p,q]]``, whose separators become ``/`` and a newline;
    a row ``p/1`` is the one where ``/1`` is followed by the newline (each row has one ``/``).  The 1.5M
    multiples of 1/10000 take 0.91 s in :func:`time_strings` against 1.20 s with an f-string per row
    (docs/benchmarks.md)."""
    if not len(num):
        return []
    import orjson

    text = orjson.dumps(np.column_stack([num, den]), option=orjson.OPT_SERIALIZE_NUMPY)[2:-2].decode("ascii")
    text = text.replace("],[", "\n").replace(",", "/") + "\n"
    return text.replace("/1\n", "\n").split("\n")[:-1]


def _ints_below(ints, D: int, bound: int) -> bool:
    return D < bound and (not len(ints) or max(abs(min(ints)), abs(max(ints))) < bound)


def _multiples_below(k, h, bound: int) -> bool:
    return k is not None and h is not None and h.denominator < bound and len(k) > 0 and \
        int(k.max()) * h.numerator < bound


def _lowest(num: np.ndarray, den: np.int64) -> tuple[np.ndarray, np.ndarray]:
    g = np.gcd(num, den)
    return num // g, den // g
