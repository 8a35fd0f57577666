"""The oracle's own reading of a system's map and input: a second, deliberately simple implementation of the
formats' definitions (docs/systems.md, ``[mapping]`` kinds; docs/formats.md, inputs), so that a wrong
constructor in :mod:`workbench.model` (a relay with its width and amplitude swapped, an input whose pieces are
merged across a jump) makes the engine and the oracle disagree instead of computing the same wrong system.

What is shared with the engine is the file parser only: :func:`workbench.model.mappings.mapping_parameters`
(which checks a ``[mapping]`` table and returns its numbers) and :func:`~workbench.model.mappings.component_specs`
(which splits ``[[mapping.component]]`` tables).  The graphs are built here from the definitions, the inputs
from their data (pieces as drawn, sine channels as written) in closed form; tests/test_architecture.py keeps
the import boundary.

Graphs: a tuple of pieces, :class:`Line` (w = a z + b on [z_lo, z_hi]) and :class:`Wall` (z = z0, w in
[w_lo, w_hi]).  A graph given as an engine object without a table (a negative control's hand-written
non-monotone graph) is read as data, piece by piece (:func:`graph_of_pieces`): there is no definition to
read it from.

Inputs: :class:`OracleInput` on each piece [t_i, t_{i+1}) is u(t) = u_i + s_i (t - t_i) + sum_j a_j sin(w_j t +
phi_j) e_{c_j}: the affine part from the pieces exactly as given (no merging), the sine part of each channel
written as the exosystem xi = (sin(w t + phi), cos(w t + phi)), xi' = [[0, w], [-w, 0]] xi, so that the
oracle's closed form (one matrix exponential per mode) covers smooth inputs too.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..model.mappings import component_specs, mapping_parameters

__all__ = ["Line", "Wall", "graph_of_table", "graphs_of_table", "graph_of_pieces", "OracleInput"]

INF = math.inf


@dataclass(frozen=True)
class Line:
    """w = a z + b for z in [z_lo, z_hi]."""
    a: float
    b: float
    z_lo: float
    z_hi: float


@dataclass(frozen=True)
class Wall:
    """z = z0, w in [w_lo, w_hi]."""
    z0: float
    w_lo: float
    w_hi: float


def _relay(a: float) -> tuple:
    # w = a sign(z): -a on z < 0, [-a, a] at 0, a on z > 0
    return (Line(0.0, -a, -INF, 0.0), Wall(0.0, -a, a), Line(0.0, a, 0.0, INF))


def _piecewise_linear(breaks, slopes, jumps, w0) -> tuple:
    # slopes[i] on the i-th interval, a jump jumps[j] at breaks[j], w = w0 just left of breaks[0]
    if not breaks:
        return (Line(slopes[0], w0, -INF, INF),)
    out = [Line(slopes[0], w0 - slopes[0] * breaks[0], -INF, breaks[0])]
    w_before = w0                          # w just left of the current break
    for j, z in enumerate(breaks):
        w_after = w_before + jumps[j]
        if jumps[j] > 0:
            out.append(Wall(z, w_before, w_after))
        z_next = breaks[j + 1] if j + 1 < len(breaks) else INF
        out.append(Line(slopes[j + 1], w_after - slopes[j + 1] * z, z, z_next))
        if z_next < INF:
            w_before = w_after + slopes[j + 1] * (z_next - z)
    return tuple(out)


def graph_of_table(kind: str, p: dict) -> tuple:
    """The pieces of one scalar map from its kind and parameters, by the definitions of docs/systems.md.

    Parameters
    ----------
    kind : str
        A ``[mapping]`` kind.
    p : dict
        Its parameters (as :func:`~workbench.model.mappings.mapping_parameters` returns them).

    Returns
    -------
    tuple of Line and Wall
    """
    if kind == "complementarity":          # N(R_+; z)
        return (Line(0.0, 0.0, 0.0, INF), Wall(0.0, -INF, 0.0))
    if kind in ("sign", "relay"):
        return _relay(p["amplitude"])
    if kind == "coulomb":
        return _relay(p["mu"])
    if kind == "saturation":               # clip(slope z, -limit, limit)
        k, c = p["slope"], p["limit"]
        return (Line(0.0, -c, -INF, -c / k), Line(k, 0.0, -c / k, c / k), Line(0.0, c, c / k, INF))
    if kind == "dead-zone":                # 0 on |z| <= width, slope (|z| - width) sign(z) outside
        d, k = p["width"], p["slope"]
        if d == 0:
            return (Line(k, 0.0, -INF, INF),)
        return (Line(k, k * d, -INF, -d), Line(0.0, 0.0, -d, d), Line(k, -k * d, d, INF))
    if kind == "normal-cone-interval":     # N([lo, hi]; z)
        lo, hi = p["lo"], p["hi"]
        if lo == hi:
            return (Wall(lo, -INF, INF),)
        return (Wall(lo, -INF, 0.0), Line(0.0, 0.0, lo, hi), Wall(hi, 0.0, INF))
    if kind == "relay-dead-zone":          # 0 on (-width, width), amplitude sign(z) beyond, walls at +-width
        d, a = p["width"], p["amplitude"]
        return (Line(0.0, -a, -INF, -d), Wall(-d, -a, 0.0), Line(0.0, 0.0, -d, d), Wall(d, 0.0, a),
                Line(0.0, a, d, INF))
    if kind == "piecewise-linear":
        return _piecewise_linear([float(v) for v in p["breaks"]], [float(v) for v in p["slopes"]],
                                 [float(v) for v in p["jumps"]], float(p["w0"]))
    raise ValueError(f"the oracle has no definition of the map kind {kind!r}")


def graphs_of_table(table: dict, dim: int, *, source: str = "") -> tuple:
    """Every component's pieces from a ``[mapping]`` table (one kind, or ``[[mapping.component]]`` tables).

    Parameters
    ----------
    table : dict
        The table.
    dim : int
        l.
    source : str
        The file (for the parser's messages).

    Returns
    -------
    tuple of tuple
    """
    out = []
    for i, comp in enumerate(component_specs(table, dim, source=source)):
        prefix = "mapping" if "component" not in table else f"mapping.component[{i}]"
        kind, values = mapping_parameters(comp, source=source, prefix=prefix)
        out.append(graph_of_table(kind, values))
    return tuple(out)


def graph_of_pieces(pieces) -> tuple:
    """A graph given as pieces (objects with a, b, z_lo, z_hi or z0, w_lo, w_hi), read as data.

    Parameters
    ----------
    pieces : iterable
        The pieces.

    Returns
    -------
    tuple of Line and Wall
    """
    out = []
    for pc in pieces:
        if hasattr(pc, "z0"):
            out.append(Wall(float(pc.z0), float(pc.w_lo), float(pc.w_hi)))
        else:
            out.append(Line(float(pc.a), float(pc.b), float(pc.z_lo), float(pc.z_hi)))
    return tuple(out)


class OracleInput:
    """u(t) = u_i + s_i (t - t_i) + sum_j a_j sin(w_j t + phi_j) e_{c_j} on [t_i, t_{i+1}) (module docstring).

    Parameters
    ----------
    pieces : sequence of (start, value, slope)
        Exact starts (the first at 0) and value and slope vectors, used as given (equal consecutive pieces are
        harmless: a breakpoint where nothing changes).
    sines : sequence of (channel, amplitude, omega, phase), optional
        Sine terms added to the affine part.
    dim : int, optional
        m (needed when there are no pieces: a pure sine input).
    """

    def __init__(self, pieces=(), sines=(), dim: int | None = None):
        ps = sorted(((Fraction(s), tuple(Fraction(v) for v in val), tuple(Fraction(v) for v in sl))
                     for s, val, sl in pieces), key=lambda p: p[0])
        if not ps:
            if dim is None:
                raise ValueError("an input without pieces needs its dimension")
            zero = tuple(Fraction(0) for _ in range(dim))
            ps = [(Fraction(0), zero, zero)]
        if ps[0][0] != 0:
            raise ValueError("the first piece must start at t = 0")
        self.dim = len(ps[0][1])
        self.starts = [p[0] for p in ps]
        self.values = [p[1] for p in ps]
        self.slopes = [p[2] for p in ps]
        self._fvalues = [[float(v) for v in val] for val in self.values]      # on_grid's per-row floats, once
        self._fslopes = [[float(k) for k in sl] for sl in self.slopes]
        self.sines = tuple((int(c), float(a), float(w), float(ph)) for c, a, w, ph in sines)
        if any(not 0 <= c < self.dim for c, _, _, _ in self.sines):
            raise ValueError("a sine term names a channel the input does not have")

    @classmethod
    def of(cls, u) -> "OracleInput":
        """Read an engine input object as data (its pieces or its channels).  The campaigns hand the oracle the
        data they drew instead (:class:`OracleInput` directly); this is for callers that hold only the object.

        Parameters
        ----------
        u : PiecewiseAffine or SineInput or OracleInput

        Returns
        -------
        OracleInput
        """
        if isinstance(u, OracleInput):
            return u
        if hasattr(u, "channels"):
            return cls(sines=[(i, a, w, ph) for i, (a, w, ph) in enumerate(u.channels)], dim=len(u.channels))
        return cls([(p.start, p.value, p.slope) for p in u.pieces])

    # --- exact affine part -------------------------------------------------------------------------------
    def _index(self, t: Fraction) -> int:
        return bisect.bisect_right(self.starts, t) - 1

    def breakpoints(self, t_end) -> list:
        """Piece starts in (0, t_end).

        Parameters
        ----------
        t_end : rational

        Returns
        -------
        list of Fraction
        """
        t_end = Fraction(t_end)
        return [s for s in self.starts if 0 < s < t_end]

    def jumps(self, t_end) -> list:
        """Piece starts in (0, t_end] where the affine part is discontinuous (the sine part never is).

        Parameters
        ----------
        t_end : rational

        Returns
        -------
        list of Fraction
        """
        t_end = Fraction(t_end)
        out = []
        for i in range(1, len(self.starts)):
            s = self.starts[i]
            if 0 < s <= t_end:
                dt = s - self.starts[i - 1]
                before = tuple(v + k * dt for v, k in zip(self.values[i - 1], self.slopes[i - 1]))
                if before != self.values[i]:
                    out.append(s)
        return out

    def _sine(self, t: float) -> np.ndarray:
        out = np.zeros(self.dim)
        for c, a, w, ph in self.sines:
            out[c] += a * math.sin(w * t + ph)
        return out

    def _value(self, t: Fraction, i: int) -> np.ndarray:
        """u(t) on piece i (exact affine part, then floats) plus the sines."""
        dt = t - self.starts[i]
        aff = np.array([float(v + k * dt) for v, k in zip(self.values[i], self.slopes[i])])
        return aff + self._sine(float(t))

    def right(self, t) -> np.ndarray:
        """u(t+) as floats.

        Parameters
        ----------
        t : rational

        Returns
        -------
        numpy.ndarray
        """
        t = Fraction(t)
        return self._value(t, self._index(t))

    def left(self, t) -> np.ndarray:
        """u(t-) as floats (u(0-) = u(0)).

        Parameters
        ----------
        t : rational

        Returns
        -------
        numpy.ndarray
        """
        t = Fraction(t)
        i = self._index(t)
        return self._value(t, i - 1 if i > 0 and self.starts[i] == t else i)

    def on_grid(self, ints, D: int) -> tuple[np.ndarray, np.ndarray]:
        """(u(t+), u(t-)) at the times ints[k] / D: the piece of each row by exact integer comparison, the
        offset in it one correctly rounded division.

        Row t = ti / D is on piece i, the last whose start p / q has ti q >= p D, that is ti >= ceil(p D / q);
        u(t-) takes piece i - 1 where t is piece i's start itself.  The offset (ti q - p D) / (D q) is an integer
        quotient: correctly rounded by Python's int division, and by numpy's float64 one where both integers
        are below 2^53 (then exact as doubles), which is when the rows are done all at once.

        Parameters
        ----------
        ints : sequence of int
        D : int

        Returns
        -------
        tuple of numpy.ndarray
        """
        ints = [int(t) for t in ints]
        starts = [(s.numerator * D, s.denominator) for s in self.starts]   # t >= s  iff  i * q >= p * D
        firsts = [-(-p // q) for p, q in starts]                           # the first row time of each piece
        q_max = max(q for _, q in starts)
        top = max(ints, default=0) * q_max + max(abs(p) for p, _ in starts)
        if ints and min(ints) >= 0 and top < 2 ** 53 and D * q_max < 2 ** 53:
            right, left = self._on_grid_at_once(np.asarray(ints, dtype=np.int64), D, starts, firsts)
        else:
            right, left = self._on_grid_row_by_row(ints, D, starts)
        if self.sines:
            tf = np.array([ti / D for ti in ints])
            for c, a, w, ph in self.sines:
                v = a * np.sin(w * tf + ph)
                right[:, c] += v
                left[:, c] += v
        return right, left

    def _on_grid_at_once(self, t: np.ndarray, D: int, starts: list, firsts: list):
        first = np.asarray(firsts, dtype=np.int64)
        i = np.searchsorted(first, t, side="right") - 1
        exact = np.array([p % q == 0 for p, q in starts])
        j = np.where((i > 0) & exact[i] & (t == first[i]), i - 1, i)
        p = np.array([p for p, _ in starts], dtype=np.int64)
        q = np.array([q for _, q in starts], dtype=np.int64)
        values, slopes = np.array(self._fvalues, float), np.array(self._fslopes, float)
        out = []
        for idx in (i, j):
            off = (t * q[idx] - p[idx]).astype(float) / (D * q[idx]).astype(float)
            out.append(values[idx] + slopes[idx] * off[:, None])
        return out[0], out[1]

    def _on_grid_row_by_row(self, ints: list, D: int, starts: list):
        right = np.empty((len(ints), self.dim))
        left = np.empty((len(ints), self.dim))
        i = 0
        for k, ti in enumerate(ints):
            while i > 0 and ti * starts[i][1] < starts[i][0]:
                i -= 1
            while i + 1 < len(starts) and ti * starts[i + 1][1] >= starts[i + 1][0]:
                i += 1
            j = i - 1 if (i > 0 and ti * starts[i][1] == starts[i][0]) else i
            for out, idx in ((right, i), (left, j)):
                p, q = starts[idx]
                off = (ti * q - p) / (D * q)
                out[k] = [v + s * off for v, s in zip(self._fvalues[idx], self._fslopes[idx])]
        return right, left

    # --- the exosystem of a piece: u = U xi, xi' = Ae xi ---------------------------------------------------
    def exosystem(self, a: Fraction):
        """The piece starting at (or containing) ``a`` as a linear exosystem: xi = (sines' (sin, cos) pairs,
        tau, 1) with tau the time since ``a``; u = U xi, xi' = Ae xi, and xi at tau = 0.

        Parameters
        ----------
        a : rational
            A time in the piece.

        Returns
        -------
        tuple
            (Ae, U, xi0).
        """
        a = Fraction(a)
        i = self._index(a)
        dt = a - self.starts[i]
        u0 = np.array([float(v + k * dt) for v, k in zip(self.values[i], self.slopes[i])])
        s = np.array([float(k) for k in self.slopes[i]])
        ns = len(self.sines)
        size = 2 * ns + 2
        Ae = np.zeros((size, size))
        U = np.zeros((self.dim, size))
        xi0 = np.zeros(size)
        ta = float(a)
        for j, (c, amp, w, ph) in enumerate(self.sines):
            Ae[2 * j, 2 * j + 1] = w              # (sin)' = w cos
            Ae[2 * j + 1, 2 * j] = -w             # (cos)' = -w sin
            U[c, 2 * j] += amp
            xi0[2 * j], xi0[2 * j + 1] = math.sin(w * ta + ph), math.cos(w * ta + ph)
        Ae[size - 2, size - 1] = 1.0              # tau' = 1
        U[:, size - 2] = s
        U[:, size - 1] = u0
        xi0[size - 1] = 1.0
        return Ae, U, xi0
