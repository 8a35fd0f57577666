"""Locally piecewise-AC inputs u(t) with exact breakpoints (paper Section 2.1, "pAC").

An input is a finite list of affine pieces: piece i starts at the exact time ``t_i``
(a :class:`Fraction`), and on [t_i, t_{i+1}) has u(t) = v_i + s_i (t - t_i), with v_i, s_i exact
vectors.  Right continuity (RCBV) is built in: u(t_i) = u(t_i+) = v_i, and the left limit
u(t_i-) is the end value of the previous piece.  The last piece extends to +infinity.

Sums, scaling, concatenation in time and periodic extension stay piecewise affine, so every
breakpoint stays exact.  The paper's Section 6 input (sawtooth on [3 - 2^(-n+1), 3 - 2^(-n)),
n = 0..N, accumulating at t = 3, then a +-5 square wave) is :func:`section6_input`.  For
N = 100 its breakpoints near 3 are closer than double precision can resolve; here they stay
distinct and ordered because times are Fractions.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterable, Sequence

import numpy as np

from certificates.rationals import RationalParseError, parse_rational

from ..errors import InputError
from .grid import float_times

__all__ = ["Piece", "PiecewiseAffine", "SineInput", "constant", "step", "square_wave", "section6_input",
           "piecewise_linear", "parse_input_spec", "MAX_BREAKPOINTS", "MAX_SECTION6_N", "check_input_range",
           "input_from_spec", "stacked", "bounded_noise", "noise_from_spec", "sup_norm"]

Vec = tuple[Fraction, ...]

# the most pieces an input may have (a square wave's count is checked before it is built)
MAX_BREAKPOINTS = 1_000_000
# the Section 6 input's N: its breakpoints have denominators 2^N (from N = 53 on they are already closer than
# double precision at t = 3), and the exact grid carries integers of N bits
MAX_SECTION6_N = 1000


@dataclass(frozen=True)
class Piece:
    """One affine piece of an input: from the exact time ``start``, u(t) = value + slope (t - start)."""
    start: Fraction
    value: Vec
    slope: Vec

    def at(self, t: Fraction) -> Vec:
        """u(t) on this piece, exactly.

        Parameters
        ----------
        t : fractions.Fraction
            A time.

        Returns
        -------
        tuple of fractions.Fraction
        """
        dt = t - self.start
        return tuple(v + s * dt for v, s in zip(self.value, self.slope))


def _refuse_beyond_doubles(values) -> None:
    """ValueError for the first exact number the integrator could not read as a double faithfully."""
    from .numbers import float_problem
    for v in values:
        why = float_problem(v)
        if why:
            raise ValueError(why)


class PiecewiseAffine:
    """u(t) for t >= t_0, affine on each [t_i, t_{i+1}) with exact breakpoints."""

    def __init__(self, pieces: Iterable[Piece]):
        ps = sorted(pieces, key=lambda p: p.start)
        if not ps:
            raise ValueError("an input needs at least one piece")
        dims = {len(p.value) for p in ps} | {len(p.slope) for p in ps}
        if len(dims) != 1:
            raise ValueError("all pieces must have the same dimension")
        for a, b in zip(ps, ps[1:]):
            if a.start == b.start:
                raise ValueError(f"two pieces start at t = {a.start}")
        self.pieces: tuple[Piece, ...] = tuple(_merge_continuations(ps))
        self.starts: list[Fraction] = [p.start for p in self.pieces]
        _refuse_beyond_doubles(v for p in self.pieces for v in (p.start, *p.value, *p.slope))
        self._fstarts = np.array([float(s) for s in self.starts])
        self._vals = np.array([[float(v) for v in p.value] for p in self.pieces])
        self._slopes = np.array([[float(s) for s in p.slope] for p in self.pieces])

    def __repr__(self) -> str:
        jumps = len(self.jumps())
        return (f"PiecewiseAffine(m={self.dim}, {len(self.pieces)} pieces from t = {self.t0}"
                f"{f', {jumps} jumps' if jumps else ''})")

    @property
    def dim(self) -> int:
        """The number m of input channels."""
        return len(self.pieces[0].value)

    @property
    def t0(self) -> Fraction:
        """The start time of the first piece."""
        return self.starts[0]

    def _index(self, t: Fraction) -> int:
        """Index of the piece containing t (right-continuous)."""
        i = bisect.bisect_right(self.starts, t) - 1
        if i < 0:
            raise ValueError(f"t = {t} is before the input starts ({self.t0})")
        return i

    def right(self, t) -> Vec:
        """u(t+) = u(t), exactly (right continuous).

        Parameters
        ----------
        t : rational
            A time >= t0.

        Returns
        -------
        tuple of fractions.Fraction
        """
        t = Fraction(t)
        return self.pieces[self._index(t)].at(t)

    __call__ = right

    def left(self, t) -> Vec:
        """u(t-), exactly (for t > t0; u(t0) at t0).

        Parameters
        ----------
        t : rational
            A time.

        Returns
        -------
        tuple of fractions.Fraction
        """
        t = Fraction(t)
        i = bisect.bisect_left(self.starts, t) - 1
        if i < 0:
            return self.right(t)
        return self.pieces[i].at(t)

    def breakpoints(self, t_end=None) -> list[Fraction]:
        """Times where u may jump or change slope (piece starts after t0), up to ``t_end``.

        Parameters
        ----------
        t_end : rational, optional
            Last time.

        Returns
        -------
        list of fractions.Fraction
        """
        out = list(self.starts[1:])
        if t_end is not None:
            out = [b for b in out if b <= Fraction(t_end)]
        return out

    def jumps(self, t_end=None) -> list[Fraction]:
        """The breakpoints where u(t-) != u(t+).

        Parameters
        ----------
        t_end : rational, optional
            Last time.

        Returns
        -------
        list of fractions.Fraction
        """
        # at the start b of piece i, u(b+) = right(b) is that piece's value, u(b-) = left(b) the end of piece i - 1
        end = None if t_end is None else Fraction(t_end)
        return [p.start for q, p in zip(self.pieces, self.pieces[1:])
                if (end is None or p.start <= end) and q.at(p.start) != tuple(p.value)]

    def float_left(self, t_exact: Fraction, t_float: float | None = None) -> np.ndarray:
        """u(t-) as floats (the offset from the piece start is exact, rounded once).

        Parameters
        ----------
        t_exact : fractions.Fraction
            The time.
        t_float : float, optional
            Unused.

        Returns
        -------
        numpy.ndarray
        """
        i = bisect.bisect_left(self.starts, t_exact) - 1
        i = max(i, 0)
        dt = float(t_exact - self.starts[i])
        return self._vals[i] + self._slopes[i] * dt

    def float_right(self, t_exact: Fraction) -> np.ndarray:
        """u(t+) as floats.

        Parameters
        ----------
        t_exact : fractions.Fraction
            The time.

        Returns
        -------
        numpy.ndarray
        """
        i = self._index(t_exact)
        return self._vals[i] + self._slopes[i] * float(t_exact - self.starts[i])

    def floats_on_grid(self, ints: Sequence[int], D: int, k=None, h=None) -> tuple[np.ndarray, np.ndarray]:
        """(u(t+), u(t-)) at the exact sorted times t = ints[i] / D, as float arrays.

        Times are integers over the common denominator D: the piece search is an integer merge, and each offset
        t - t_i is an exact integer that ``int / int`` rounds once.  u(t-) differs from u(t+) only at piece
        starts, where it is the previous piece's end.  With ``k`` (the rows' multiples of ``h``, -1 where none:
        :class:`workbench.model.grid.Grid`) and D beyond the doubles, a row t = k h of a piece whose start
        t_i = a / b has small terms gets its offset (k hn b - a hd) / (hd b) in int64: the same exact rational,
        rounded once.

        Parameters
        ----------
        ints : sequence of int
            Sorted numerators.
        D : int
            A common denominator of the grid and of every breakpoint.
        k : numpy.ndarray, optional
            Per row, the multiple of ``h`` its time is, or -1.
        h : Fraction, optional
            The step.

        Returns
        -------
        tuple of numpy.ndarray

        Raises
        ------
        ValueError
            When D is not a common denominator of the breakpoints.
        """
        starts = [int(s * D) for s in self.starts]
        if any(Fraction(si, D) != s for si, s in zip(starts, self.starts)):
            raise ValueError("D is not a common denominator of the breakpoints")
        if ints and max(abs(int(ints[0])), abs(int(ints[-1]))) < 2 ** 53 and max(map(abs, starts)) < 2 ** 53 \
                and D < 2 ** 53:
            # every time and D exactly a double: the same merge in numpy, each offset one correctly rounded division
            ti = np.asarray(ints, dtype=np.int64)
            st = np.asarray(starts, dtype=np.int64)
            idx = np.searchsorted(st, ti, side="right") - 1
            idx = np.maximum(idx, 0)
            right = self._vals[idx] + self._slopes[idx] * ((ti - st[idx]) / D)[:, None]
            left = right.copy()
            at = np.flatnonzero((ti == st[idx]) & (idx > 0))
            if at.size:
                prev = idx[at] - 1
                left[at] = self._vals[prev] + self._slopes[prev] * ((ti[at] - st[prev]) / D)[:, None]
            return right, left
        known = k is not None and h is not None and len(k) == len(ints)
        return self._on_big_grid(ints, D, starts, np.asarray(k, np.int64) if known else np.full(len(ints), -1),
                                 Fraction(h) if known else None)

    def _on_big_grid(self, ints, D: int, starts: list[int], k: np.ndarray, h: Fraction | None):
        """floats_on_grid beyond the doubles (its docstring): rows that are multiples k h (k >= 0) in int64 where
        their piece's start has small terms, every other row exactly, by a merge over the big integers."""
        idx = np.zeros(len(ints), np.int64)
        off = np.empty(len(ints))
        mult = k >= 0
        exact_rows = np.flatnonzero(~mult).tolist()
        # the piece of a multiple: the last start s_j <= k h, i.e. k >= ceil(s_j / h)
        first_k = [-(-s // h) for s in self.starts] if mult.any() else []
        if mult.any() and all(abs(v) < 2 ** 62 for v in first_k):
            mrows = np.flatnonzero(mult)
            jidx = np.maximum(np.searchsorted(np.asarray(first_k, np.int64), k[mrows], side="right") - 1, 0)
            idx[mrows] = jidx
            hn, hd = h.numerator, h.denominator
            for j, rows in _groups(mrows, jidx):
                a, b = self.starts[j].numerator, self.starts[j].denominator
                if hd * b < 2 ** 53 and int(k[rows].max()) * hn * b < 2 ** 53 and abs(a * hd) < 2 ** 53:
                    off[rows] = (k[rows] * np.int64(hn * b) - np.int64(a * hd)).astype(np.float64) / float(hd * b)
                else:
                    exact_rows.extend(rows.tolist())
        else:
            exact_rows = range(len(ints))
        for r in exact_rows:
            j = max(bisect.bisect_right(starts, ints[r]) - 1, 0)
            idx[r] = j
            off[r] = (ints[r] - starts[j]) / D
        right = self._vals[idx] + self._slopes[idx] * off[:, None]
        left = right.copy()
        for j in range(1, len(starts)):                 # u(t-) at a start on the grid: the previous piece's end
            r = bisect.bisect_left(ints, starts[j])
            while r < len(ints) and ints[r] == starts[j]:
                left[r] = self._vals[j - 1] + self._slopes[j - 1] * ((starts[j] - starts[j - 1]) / D)
                r += 1
        return right, left

    def sample(self, ts: Sequence[float]) -> np.ndarray:
        """Float values u(t) (right continuous) at float times, for plots.

        Parameters
        ----------
        ts : sequence of float
            Times.

        Returns
        -------
        numpy.ndarray
        """
        ts = np.asarray(ts, dtype=float)
        idx = np.clip(np.searchsorted(self._fstarts, ts, side="right") - 1, 0, len(self.pieces) - 1)
        return self._vals[idx] + self._slopes[idx] * (ts - self._fstarts[idx])[:, None]

    # --- algebra ------------------------------------------------------------------------
    def __add__(self, other: "PiecewiseAffine") -> "PiecewiseAffine":
        if other.dim != self.dim:
            raise ValueError("dimensions differ")
        t0 = max(self.t0, other.t0)
        starts = sorted({s for s in self.starts + other.starts if s >= t0} | {t0})
        pieces = []
        for s in starts:
            a, b = self.pieces[self._index(s)], other.pieces[other._index(s)]
            pieces.append(Piece(s, tuple(x + y for x, y in zip(a.at(s), b.at(s))),
                                tuple(x + y for x, y in zip(a.slope, b.slope))))
        return PiecewiseAffine(pieces)

    def scale(self, c) -> "PiecewiseAffine":
        """c u, exactly.

        Parameters
        ----------
        c : rational
            The factor.

        Returns
        -------
        PiecewiseAffine
        """
        c = Fraction(c)
        return PiecewiseAffine(Piece(p.start, tuple(c * v for v in p.value), tuple(c * s for s in p.slope))
                               for p in self.pieces)

    def then(self, other: "PiecewiseAffine", at) -> "PiecewiseAffine":
        """This input on [t0, at), then ``other`` shifted so that its t0 lands on ``at``.

        Parameters
        ----------
        other : PiecewiseAffine
            What follows.
        at : rational
            When it starts.

        Returns
        -------
        PiecewiseAffine
        """
        at = Fraction(at)
        shift = at - other.t0
        mine = [p for p in self.pieces if p.start < at]
        theirs = [Piece(p.start + shift, p.value, p.slope) for p in other.pieces]
        return PiecewiseAffine(mine + theirs)

    def periodic(self, period, t_end) -> "PiecewiseAffine":
        """The pattern on [t0, t0 + period) repeated until ``t_end`` (materialized, exact).

        Parameters
        ----------
        period : rational
            > 0.
        t_end : rational
            Last time.

        Returns
        -------
        PiecewiseAffine

        Raises
        ------
        ValueError
            For period <= 0.
        """
        period, t_end = Fraction(period), Fraction(t_end)
        if period <= 0:
            raise ValueError("period must be > 0")
        base = [p for p in self.pieces if p.start < self.t0 + period]
        count = (t_end - self.t0) / period * len(base)
        if count > MAX_BREAKPOINTS:
            raise ValueError(f"repeating {len(base)} piece(s) every {period} until {t_end} makes about {int(count)} "
                             f"pieces, beyond the limit MAX_BREAKPOINTS = {MAX_BREAKPOINTS} (a longer period or a "
                             "shorter horizon)")
        pieces, k = [], 0
        while self.t0 + k * period <= t_end:
            pieces += [Piece(p.start + k * period, p.value, p.slope) for p in base]
            k += 1
        return PiecewiseAffine(pieces)


class SineInput:
    """Smooth inputs u_i(t) = amplitude_i sin(omega_i t + phase_i) (contract v1.1, ``[[channel]]`` tables).

    Not piecewise affine: it has no breakpoints and no jumps, and its values are floats (sin of a rational is
    irrational).  The integrator reads it through the same interface as :class:`PiecewiseAffine`; its step
    average enters by the trapezoid rule (u(t_k) + u(t_{k+1})) / 2, whose error ``h^2 max |u''| / 12`` per step is
    of the order of the scheme's own local error (the scheme stays first order; engine docstring).  The exact
    event-driven reference integrates sines in closed form (workbench.oracle.reading) and the theorem4 campaign
    draws them.

    Parameters
    ----------
    channels : sequence of (amplitude, omega, phase)
        One triple of rationals per input channel.
    """

    def __init__(self, channels):
        self.channels = tuple((Fraction(a), Fraction(w), Fraction(ph)) for a, w, ph in channels)
        if not self.channels:
            raise ValueError("a sine input needs at least one channel")
        _refuse_beyond_doubles(v for c in self.channels for v in c)
        self._a = np.array([float(c[0]) for c in self.channels])
        self._w = np.array([float(c[1]) for c in self.channels])
        self._ph = np.array([float(c[2]) for c in self.channels])
        self.starts: list[Fraction] = [Fraction(0)]

    @property
    def dim(self) -> int:
        """m, the number of channels."""
        return len(self.channels)

    @property
    def t0(self) -> Fraction:
        """The start time (0)."""
        return Fraction(0)

    def breakpoints(self, t_end=None) -> list[Fraction]:
        """None: the input is smooth.

        Parameters
        ----------
        t_end : rational, optional
            Unused.

        Returns
        -------
        list
        """
        return []

    def jumps(self, t_end=None) -> list[Fraction]:
        """None: the input is continuous.

        Parameters
        ----------
        t_end : rational, optional
            Unused.

        Returns
        -------
        list
        """
        return []

    def sample(self, ts) -> np.ndarray:
        """u at float times.

        Parameters
        ----------
        ts : sequence of float
            Times.

        Returns
        -------
        numpy.ndarray
        """
        ts = np.asarray(ts, dtype=float)
        return self._a * np.sin(np.outer(ts, self._w) + self._ph)

    def float_right(self, t_exact) -> np.ndarray:
        """u(t) (continuous: u(t+) = u(t-)).

        Parameters
        ----------
        t_exact : fractions.Fraction
            The time.

        Returns
        -------
        numpy.ndarray
        """
        return self.sample([float(t_exact)])[0]

    def float_left(self, t_exact, t_float: float | None = None) -> np.ndarray:
        """u(t) (continuous).

        Parameters
        ----------
        t_exact : fractions.Fraction
            The time.
        t_float : float, optional
            Unused.

        Returns
        -------
        numpy.ndarray
        """
        return self.float_right(t_exact)

    def right(self, t):
        """u(t) as floats (no exact value exists).

        Parameters
        ----------
        t : rational
            The time.

        Returns
        -------
        tuple of float
        """
        return tuple(self.float_right(Fraction(t)))

    left = right

    def floats_on_grid(self, ints, D: int, k=None, h=None) -> tuple[np.ndarray, np.ndarray]:
        """(u(t+), u(t-)) at the times ints[i] / D (equal: the input is continuous).

        Parameters
        ----------
        ints : sequence of int
            Numerators.
        D : int
            Common denominator.
        k, h : optional
            The rows' multiples of h (-1 where none), as :meth:`PiecewiseAffine.floats_on_grid`.

        Returns
        -------
        tuple of numpy.ndarray
        """
        v = self.sample(float_times(ints, D, k, Fraction(h) if h is not None else None))
        return v, v.copy()


def _merge_continuations(ps: list[Piece]) -> list[Piece]:
    """Drop piece starts where nothing changes (same affine function continues)."""
    out = [ps[0]]
    for p in ps[1:]:
        prev = out[-1]
        if prev.slope == p.slope and prev.at(p.start) == p.value:
            continue
        out.append(p)
    return out


def _vec(x, dim: int | None = None) -> Vec:
    if isinstance(x, (list, tuple)):
        return tuple(parse_rational(v) for v in x)
    return (parse_rational(x),)


def constant(value, t0=0) -> PiecewiseAffine:
    """A constant input.

    Parameters
    ----------
    value : number or sequence of numbers
        u (exact).
    t0 : rational
        Start time.

    Returns
    -------
    PiecewiseAffine
    """
    v = _vec(value)
    return PiecewiseAffine([Piece(Fraction(t0), v, tuple(Fraction(0) for _ in v))])


def step(t_step, amplitude, t0=0) -> PiecewiseAffine:
    """0 before ``t_step``, ``amplitude`` from ``t_step`` on.

    Parameters
    ----------
    t_step : rational
        The step time.
    amplitude : number or sequence of numbers
        The value after it.
    t0 : rational
        Start time.

    Returns
    -------
    PiecewiseAffine
    """
    t_step = Fraction(t_step)
    a = _vec(amplitude)
    z = tuple(Fraction(0) for _ in a)
    pieces = [Piece(Fraction(t0), z, z)]
    if t_step > Fraction(t0):
        pieces.append(Piece(t_step, a, z))
    else:
        pieces = [Piece(Fraction(t0), a, z)]
    return PiecewiseAffine(pieces)


def square_wave(amplitude, period, t_end, t0=0) -> PiecewiseAffine:
    """+amplitude on the first half period, -amplitude on the second, until ``t_end``.

    Parameters
    ----------
    amplitude : number or sequence of numbers
        The amplitude.
    period : rational
        The period.
    t_end : rational
        Last time.
    t0 : rational
        Start time.

    Returns
    -------
    PiecewiseAffine
    """
    a, period = _vec(amplitude), Fraction(period)
    z = tuple(Fraction(0) for _ in a)
    base = PiecewiseAffine([Piece(Fraction(t0), a, z), Piece(Fraction(t0) + period / 2, tuple(-x for x in a), z)])
    return base.periodic(period, t_end)


def piecewise_linear(times: Sequence, values: Sequence) -> PiecewiseAffine:
    """The continuous piecewise-linear interpolation of (times, values), constant after the last time.

    Parameters
    ----------
    times : sequence of rational
        Increasing times.
    values : sequence of numbers
        Scalar values at those times.

    Returns
    -------
    PiecewiseAffine

    Raises
    ------
    ValueError
        For sequences of different or zero lengths.
    """
    ts = [Fraction(t) for t in times]
    vs = [parse_rational(v) for v in values]
    if len(ts) != len(vs) or len(ts) < 1:
        raise ValueError("times and values must have the same non-zero length")
    pieces = []
    for (t, v), (t2, v2) in zip(zip(ts, vs), zip(ts[1:], vs[1:])):
        pieces.append(Piece(t, (v,), ((v2 - v) / (t2 - t),)))
    pieces.append(Piece(ts[-1], (vs[-1],), (Fraction(0),)))
    return PiecewiseAffine(pieces)


def section6_input(N: int = 100, t_end=15) -> PiecewiseAffine:
    """The input of the paper's Section 6.

    u = 0 on [0, 1); u(t) = 5 * 2^(n+1) t + 5 (1 - 2^(n+1) (3 - 2^-n)) on [3 - 2^(-n+1), 3 - 2^-n),
    n = 0..N (a sawtooth from -5 to 5 on each interval); then 0 on [3 - 2^-N, 3), 5 on [3 + 2n, 4 + 2n),
    -5 on [4 + 2n, 5 + 2n), n >= 0.

    Parameters
    ----------
    N : int
        The number of sawtooth pieces (100 in the paper).
    t_end : rational
        Last time.

    Returns
    -------
    PiecewiseAffine

    Raises
    ------
    ValueError
        For N < 0.

    References
    ----------
    Brogliato & Heemels, Section 6.
    """
    if N < 0:
        raise ValueError(f"N={N} must be >= 0")
    if N > MAX_SECTION6_N:
        raise ValueError(f"N={N} is beyond the limit MAX_SECTION6_N = {MAX_SECTION6_N} (its breakpoints have "
                         f"denominators 2^N; from N = 53 on they are closer than double precision already)")
    F = Fraction
    pieces = [Piece(F(0), (F(0),), (F(0),))]
    for n in range(N + 1):
        a = 3 - F(2) ** (-n + 1)
        slope = 5 * F(2) ** (n + 1)
        value = slope * a + 5 * (1 - F(2) ** (n + 1) * (3 - F(2) ** (-n)))
        pieces.append(Piece(a, (value,), (slope,)))
    pieces.append(Piece(3 - F(2) ** (-N), (F(0),), (F(0),)))
    k = 0
    while 3 + 2 * k <= F(t_end):
        pieces.append(Piece(F(3 + 2 * k), (F(5),), (F(0),)))
        pieces.append(Piece(F(4 + 2 * k), (F(-5),), (F(0),)))
        k += 1
    return PiecewiseAffine(pieces)


def stacked(*inputs: PiecewiseAffine) -> PiecewiseAffine:
    """The inputs side by side: t -> (u_1(t), u_2(t), ...), one piece per breakpoint of any of them (exact).

    Parameters
    ----------
    *inputs : PiecewiseAffine
        Inputs starting at the same time.

    Returns
    -------
    PiecewiseAffine
        Of dimension the sum of theirs.
    """
    t0 = max(u.t0 for u in inputs)
    starts = sorted({s for u in inputs for s in u.starts if s >= t0} | {t0})
    pieces = []
    for s in starts:
        active = [u.pieces[u._index(s)] for u in inputs]
        pieces.append(Piece(s, tuple(v for a in active for v in a.at(s)), tuple(v for a in active for v in a.slope)))
    return PiecewiseAffine(pieces)


def bounded_noise(bound, dim: int, t_end, *, dwell, seed: int = 0) -> PiecewiseAffine:
    """Seeded random piecewise-constant noise with ``|v(t)| <= bound`` (Euclidean norm) for every t, exactly.

    Each component is a rational in [-bound/r, bound/r] held for ``dwell``, where r is a rational upper bound of
    sqrt(dim), so ``|v|^2 <= dim (bound/r)^2 <= bound^2`` holds exactly.

    Parameters
    ----------
    bound : rational
        The bound on the norm of v(t).
    dim : int
        Components.
    t_end : rational
        Horizon (pieces up to it).
    dwell : rational
        Length of each constant piece.
    seed : int
        The random generator's seed (the same seed, the same noise).

    Returns
    -------
    PiecewiseAffine
    """
    import math
    import random

    bound, t_end, dwell = Fraction(bound), Fraction(t_end), Fraction(dwell)
    if bound < 0 or dwell <= 0 or dim < 1:
        raise InputError(f"bound={bound} must be >= 0, dwell={dwell} > 0, dim={dim} >= 1", key="noise")
    if t_end / dwell > 10 ** 6:
        raise InputError(f"t_end / dwell = {float(t_end / dwell):.3g} pieces exceeds 1e6; take a longer dwell",
                         key="noise")
    root = Fraction(math.isqrt(dim * 10 ** 12) + 1, 10 ** 6)          # >= sqrt(dim)
    amp = bound / root
    rng = random.Random(seed)
    pieces, t = [], Fraction(0)
    while t < t_end:
        pieces.append(Piece(t, tuple(amp * Fraction(rng.randint(-1000, 1000), 1000) for _ in range(dim)),
                            (Fraction(0),) * dim))
        t += dwell
    return PiecewiseAffine(pieces)


def noise_from_spec(spec: str, *, t_end, dim: int) -> PiecewiseAffine:
    """The command line's noise or disturbance SPEC: ``random:BOUND[:DWELL[:SEED]]`` (:func:`bounded_noise`, default
    dwell 1/10, seed 0), or any input SPEC (:func:`parse_input_spec`: ``zero``, ``step:T0:AMP``,
    ``square:AMP:PERIOD``, a file).

    Parameters
    ----------
    spec : str
        The SPEC.
    t_end : rational
        Horizon.
    dim : int
        Components (p for the noise, q for the disturbance).

    Returns
    -------
    PiecewiseAffine

    Raises
    ------
    InputError
        For a malformed SPEC.
    """
    if spec.startswith("random:"):
        parts = spec.split(":")[1:]
        if not 1 <= len(parts) <= 3:
            raise InputError(f"{spec!r}: expected random:BOUND[:DWELL[:SEED]]", key="noise")
        try:
            bound = parse_rational(parts[0])
            dwell = parse_rational(parts[1]) if len(parts) > 1 else Fraction(1, 10)
        except RationalParseError as exc:
            raise InputError(f"{spec!r}: {exc}", key="noise") from None
        if len(parts) > 2 and not (parts[2].isdigit() and len(parts[2]) <= 12):
            raise InputError(f"{spec!r}: SEED must be a nonnegative integer of at most 12 digits", key="noise")
        return bounded_noise(bound, dim, t_end, dwell=dwell, seed=int(parts[2]) if len(parts) > 2 else 0)
    return parse_input_spec(spec, t_end=t_end, dim=dim)


def sup_norm(u: PiecewiseAffine, t_end) -> Fraction:
    """An exact upper bound of the sup over [0, t_end] of the Euclidean norm of u(t), from the piece ends (u is
    affine on each piece, so its norm is convex there and the sup is at an end): the max over ends of the squared
    norm, then a rational square root rounded up.

    Parameters
    ----------
    u : PiecewiseAffine
        The signal.
    t_end : rational
        Horizon.

    Returns
    -------
    fractions.Fraction
    """
    import math

    t_end = Fraction(t_end)
    ends = []
    for i, pc in enumerate(u.pieces):
        if pc.start > t_end:
            break
        stop = u.pieces[i + 1].start if i + 1 < len(u.pieces) else t_end
        ends += [pc.at(pc.start), pc.at(min(stop, t_end))]
    sq = max(sum(v * v for v in e) for e in ends)
    r = Fraction(math.isqrt(int(sq * 10 ** 12) + 1) + 1, 10 ** 6)      # r^2 >= sq
    while r * r < sq:
        r += Fraction(1, 10 ** 6)
    return r


def check_input_range(u, *, key: str, file: str | None = None) -> None:
    """Every number of an input that the integrator reads as a double passes the numerics' range check
    (:func:`workbench.model.numbers.float_problem`): piece starts, values and slopes, or a sine's amplitude,
    omega and phase.

    Parameters
    ----------
    u : PiecewiseAffine or SineInput
        The input.
    key : str
        Where it was read (for the message).
    file : str, optional
        Its file.

    Raises
    ------
    InputError
        Naming the piece or channel.
    """
    from .numbers import float_problem

    if isinstance(u, SineInput):
        items = [(f"channel[{i}].{name}", v) for i, c in enumerate(u.channels)
                 for name, v in zip(CHANNEL_KINDS["sine"], c)]
    else:
        items = [(f"piece[{i}].{name}", v) for i, p in enumerate(u.pieces)
                 for name, vals in (("start", (p.start,)), ("value", p.value), ("slope", p.slope)) for v in vals]
    for where, v in items:
        why = float_problem(v)
        if why:
            raise InputError(f"{where}: {why}", file=file, key=key)


def parse_input_spec(spec: str, *, t_end, dim: int = 1) -> PiecewiseAffine:
    """The command line's input SPEC (:func:`input_from_spec`), every number range-checked for the numerics
    (:func:`check_input_range`).

    Parameters
    ----------
    spec : str
        The SPEC.
    t_end : rational
        Last time.
    dim : int
        m, the number of input channels.

    Returns
    -------
    PiecewiseAffine or SineInput

    Raises
    ------
    InputError
        For a malformed SPEC or file (naming the key), or a number beyond the numerics' range.
    """
    u = input_from_spec(spec, t_end=t_end, dim=dim)
    path_like = not (spec in ("zero", "section6") or spec.split(":", 1)[0] in ("section6", "step", "square"))
    check_input_range(u, key="u" if not path_like else "", file=spec if path_like else None)
    return u


def input_from_spec(spec: str, *, t_end, dim: int = 1) -> PiecewiseAffine:
    """The command line's input SPEC: ``section6``, ``section6:N=K``, ``zero``, ``step:T0:AMP``,
    ``square:AMP:PERIOD``, or a TOML/JSON file of ``[[piece]]`` tables (start, value, slope) or of ``[[channel]]``
    tables (``kind = "sine"``, amplitude, omega, phase: a :class:`SineInput`).

    Parameters
    ----------
    spec : str
        The SPEC.
    t_end : rational
        Last time.
    dim : int
        m, the number of input channels.

    Returns
    -------
    PiecewiseAffine

    Raises
    ------
    InputError
        For a malformed SPEC or file (naming the key).
    """
    from pathlib import Path

    def bad(msg):
        return InputError(msg, key="u")

    try:
        if spec == "zero":
            return constant([0] * dim)
        if spec == "section6" or spec.startswith("section6:"):
            n = 100
            if spec != "section6":
                opt = spec.split(":", 1)[1]
                if not opt.startswith("N="):
                    raise bad(f"{spec!r}: expected section6:N=K")
                if not opt[2:].isdigit() or len(opt) > 12:
                    raise bad(f"{spec!r}: N must be a nonnegative integer of at most 10 digits")
                n = int(opt[2:])
            if dim != 1:
                raise bad("the section6 input is scalar (m = 1)")
            return section6_input(n, t_end=t_end)
        if spec.startswith("step:"):
            parts = spec.split(":")
            if len(parts) != 3:
                raise bad(f"{spec!r}: expected step:T0:AMP")
            return step(parse_rational(parts[1]), [parts[2]] * dim)
        if spec.startswith("square:"):
            parts = spec.split(":")
            if len(parts) != 3:
                raise bad(f"{spec!r}: expected square:AMP:PERIOD")
            return square_wave([parts[1]] * dim, parse_rational(parts[2]), t_end)
    except (RationalParseError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise bad(f"{spec!r}: {exc}") from None
    path = Path(spec)
    if not path.exists():
        raise bad(f"{spec!r} is neither a built-in input (section6, zero, step:T0:AMP, square:AMP:PERIOD) "
                  "nor an existing file")
    return _input_from_file(path, dim)


def _input_from_file(path, dim: int) -> PiecewiseAffine:
    from .systems import read_data_file

    src = str(path)
    data = read_data_file(path)
    if not isinstance(data, dict):
        raise InputError("top level must be a table/object", file=src)
    unknown = sorted(set(data) - {"piece", "channel", "name", "description"})
    if unknown:
        raise InputError("unknown key (known: piece, channel, name, description)", file=src, key=unknown[0])
    if "channel" in data:
        if "piece" in data:
            raise InputError("an input file holds [[piece]] tables or [[channel]] tables, not both", file=src,
                             key="channel")
        return _channels_from(data["channel"], dim, src)
    pieces = data.get("piece")
    if not isinstance(pieces, list) or not pieces:
        raise InputError("needs a non-empty list of pieces", file=src, key="piece")
    if len(pieces) > MAX_BREAKPOINTS:
        raise InputError(f"{len(pieces)} pieces are beyond the limit MAX_BREAKPOINTS = {MAX_BREAKPOINTS}", file=src,
                         key="piece")
    out = []
    for i, p in enumerate(pieces):
        key = f"piece[{i}]"
        if not isinstance(p, dict) or "start" not in p or "value" not in p:
            raise InputError("needs start and value (slope optional)", file=src, key=key)
        extra = sorted(set(p) - {"start", "value", "slope"})
        if extra:
            raise InputError("unknown key (known: start, value, slope)", file=src, key=f"{key}.{extra[0]}")
        try:
            start = parse_rational(p["start"])
            value = _vec(p["value"])
            slope = _vec(p.get("slope", [0] * len(value)))
        except RationalParseError as exc:
            raise InputError(str(exc), file=src, key=key) from None
        if len(value) != dim or len(slope) != dim:
            raise InputError(f"value and slope must have {dim} entries (m)", file=src, key=key)
        out.append(Piece(start, value, slope))
    try:
        return PiecewiseAffine(out)
    except ValueError as exc:
        raise InputError(str(exc), file=src, key="piece") from None


CHANNEL_KINDS = {"sine": ("amplitude", "omega", "phase")}


def _channels_from(channels, dim: int, src: str) -> SineInput:
    """``[[channel]]`` tables (contract v1.1): one per input, in order, ``kind = "sine"`` with ``amplitude``,
    ``omega`` and ``phase`` (rationals: decimals, integers or "p/q" strings)."""
    if not isinstance(channels, list) or not channels:
        raise InputError("needs a non-empty list of channels", file=src, key="channel")
    if len(channels) != dim:
        raise InputError(f"has {len(channels)} channel(s), expected one per input (m = {dim})", file=src,
                         key="channel")
    out = []
    for i, c in enumerate(channels):
        key = f"channel[{i}]"
        if not isinstance(c, dict):
            raise InputError("must be a table", file=src, key=key)
        kind = c.get("kind")
        if not isinstance(kind, str) or kind not in CHANNEL_KINDS:
            raise InputError(f"kind must be one of {', '.join(sorted(CHANNEL_KINDS))} (got {kind!r})", file=src,
                             key=f"{key}.kind")
        names = CHANNEL_KINDS[kind]
        extra = sorted(set(c) - {"kind", *names})
        if extra:
            raise InputError(f"unknown key (known: kind, {', '.join(names)})", file=src, key=f"{key}.{extra[0]}")
        missing = [n for n in names if n not in c]
        if missing:
            raise InputError(f"{kind} needs {', '.join(names)}", file=src, key=f"{key}.{missing[0]}")
        vals = []
        for n in names:
            try:
                vals.append(parse_rational(c[n]))
            except RationalParseError as exc:
                raise InputError(str(exc), file=src, key=f"{key}.{n}") from None
        out.append(tuple(vals))
    try:
        return SineInput(out)
    except ValueError as exc:
        raise InputError(str(exc), file=src, key="channel") from None


def _groups(rows: np.ndarray, keys: np.ndarray):
    """(key, its rows) for each distinct key of the sorted ``keys``, as contiguous slices: one pass.  The keys are a
    grid's pieces, sorted because the grid's times are (floats_on_grid's ``ints``, whose left limits are found by
    bisection on the same order)."""
    cuts = np.flatnonzero(keys[1:] != keys[:-1]) + 1
    starts = [0] + cuts.tolist()
    ends = cuts.tolist() + [len(keys)]
    return [(int(keys[a]), rows[a:b]) for a, b in zip(starts, ends) if b > a]
