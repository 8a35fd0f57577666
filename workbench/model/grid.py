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
from typing import Iterator, Sequence

import numpy as np

__all__ = ["Grid", "build_grid", "float_times", "time_strings", "time_string_blocks", "INT53"]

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
    reading = _int64_reading(ints, D, k, h)
    if reading is None:
        return [_fraction_text(i, D) for i in ints]
    num, den, off = reading
    out = _int64_fractions(num, den)
    for i in off:                                     # off the multiples of h: Python's integers
        out[i] = _fraction_text(ints[i], D)
    return out


def _int64_reading(ints, D: int, k, h):
    """(numerators, denominators in lowest terms, rows off the multiples of h) in int64, read from the integers
    over D when they fit, else from the multiples (k, h) when those fit; None when neither does.  Off-multiple
    rows (k < 0) hold 0 there and are spelled from ``ints`` by the caller."""
    if _ints_below(ints, D, 2 ** 62):
        return (*_lowest(np.asarray(ints, dtype=np.int64), np.int64(D)), [])
    if _multiples_below(k, h, 2 ** 62):
        return (*_lowest(np.maximum(k, 0) * np.int64(h.numerator), np.int64(h.denominator)),
                np.flatnonzero(k < 0).tolist())
    return None


def time_string_blocks(ints: Sequence[int], D: int, k: np.ndarray | None = None, h: Fraction | None = None,
                       rows: int = 65536) -> tuple[int, Iterator[np.ndarray]]:
    """:func:`time_strings` as numpy's fixed-width unicode holds them: the width (the longest string) and blocks of
    ``rows`` rows, each a uint32 array (rows x width) of code points, zero after each string's end, so that a
    block's bytes are those of ``numpy.array(strings, dtype=f"<U{width}")`` on a little-endian machine.

    Where the times have an int64 reading (as in :func:`time_strings`), the digits are written by numpy from the
    int64 numerators and denominators in lowest terms, with no Python string per row: on Section 6 at h = 1e-4
    (1.5M rows, width 63) the strings, their width and their unicode array took about 0.9 s, the blocks take
    0.35 s, the int64 gcd 0.10 s of it.  Rows off the multiples of h (breakpoints) are spelled by Python's
    integers as before.

    Parameters
    ----------
    ints, D, k, h
        As for :func:`time_strings`.
    rows : int
        Rows per block.

    Returns
    -------
    tuple
        (width, iterator of uint32 arrays).
    """
    pair = _int64_reading(ints, D, k, h)
    if pair is not None and len(pair[0]) and int(pair[0].min()) < 0:
        pair = None                       # a negative time: its "-" is spelled by the strings' path
    if pair is None:
        strings = time_strings(ints, D, k, h)
        width = max(1, max(map(len, strings), default=1))
        return width, (np.array(strings[a:a + rows], dtype=f"<U{width}").view("<u4").reshape(-1, width)
                       for a in range(0, len(strings), rows))
    num, den, off = pair
    n_num = _digits(num)
    n_den = np.where(den != 1, _digits(den), 0)                 # 0: no "/q"
    off_text = {i: _fraction_text(ints[i], D) for i in off}
    width = max(1, int((n_num + n_den + (n_den > 0)).max(initial=0)), max(map(len, off_text.values()), default=0))
    return width, (_code_points(num[a:a + rows], den[a:a + rows], n_num[a:a + rows], n_den[a:a + rows], width,
                                {i - a: t for i, t in off_text.items() if a <= i < a + rows})
                   for a in range(0, len(num), rows))


_POW10 = 10 ** np.arange(19, dtype=np.int64)


def _digits(x: np.ndarray) -> np.ndarray:
    """The number of decimal digits of each x >= 0 (1 for 0)."""
    return 1 + np.searchsorted(_POW10[1:], x, side="right")


def _code_points(num, den, n_num, n_den, width: int, texts: dict) -> np.ndarray:
    """Rows x width code points of ``num`` (then ``/den`` where ``n_den``, den's digits, is not 0), zero padded;
    the rows in ``texts`` spelled by their text instead.  Rows are taken in groups of one layout (digits of num,
    digits of den), whose characters sit in the same columns: each digit column is one vectorized division of the
    group."""
    out = np.zeros((len(num), width), "<u4")     # numpy's <U: little-endian UCS-4
    layout = n_num * 32 + n_den
    for key in np.flatnonzero(np.bincount(layout)).tolist():      # the layouts present (np.unique sorts)
        rows = np.flatnonzero(layout == key)
        a, b = divmod(key, 32)
        chars = np.empty((len(rows), a + (b + 1 if b else 0)), "<u4")
        v = num[rows]
        for c in range(a - 1, -1, -1):     # v // 10 by a scalar is numpy's fast division (divmod is 6x slower)
            q = v // 10
            chars[:, c] = v - q * 10 + 48
            v = q
        if b:
            chars[:, a] = ord("/")
            v = den[rows]
            for c in range(a + b, a, -1):
                q = v // 10
                chars[:, c] = v - q * 10 + 48
                v = q
        out[rows, :chars.shape[1]] = chars
    for i, text in texts.items():
        out[i] = 0
        out[i, :len(text)] = np.frombuffer(text.encode("utf-32-le"), "<u4")
    return out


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
