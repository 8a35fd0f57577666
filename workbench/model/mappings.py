"""Set-valued maps of the paper's Figure 2 and Section 3, as separable piecewise-linear graphs.

Each scalar graph is a finite union of pieces in the (z, w) plane:

* ``Slope(a, b, z_lo, z_hi)``:    w = a z + b  for z in [z_lo, z_hi]  (non-vertical);
* ``Vertical(z0, w_lo, w_hi)``:   z = z0,  w in [w_lo, w_hi]           (a vertical segment).

Infinite bounds are allowed.  A maximal monotone scalar graph is a non-decreasing "staircase"
of such pieces with no gaps (Rockafellar-Wets 12.7); :func:`is_monotone_graph` checks
monotonicity on samples, and the negative controls of the theorem harness use the clearly
named ``non_monotone_*`` constructors.

Conventions (Lur'e form (13)): w in rho(z).  The complementarity of an LCS (21),
0 <= w _|_ z >= 0, is rho = N(R_+; .) with the Lur'e multiplier -w (paper (22)): its graph is
{w = 0, z >= 0} U {z = 0, w <= 0}.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

__all__ = ["Slope", "Vertical", "ScalarGraph", "SeparableMap", "complementarity", "sign", "coulomb",
           "saturation", "dead_zone", "normal_cone_interval", "relay_with_dead_zone",
           "monotone_piecewise_linear", "non_monotone_negative_slope", "non_monotone_backwards_relay",
           "non_maximal_relay",
           "is_monotone_graph", "mapping_from_spec", "mapping_parameters", "MAPPING_KINDS", "Param", "Kind",
           "POLYHEDRAL_KIND", "POLYHEDRAL_KEYS", "component_specs", "spec_of", "exact_parameters"]

INF = math.inf


@dataclass(frozen=True)
class Slope:
    """A non-vertical piece of a scalar graph: w = a z + b for z in [z_lo, z_hi] (bounds may be infinite)."""
    a: float
    b: float
    z_lo: float = -INF
    z_hi: float = INF


@dataclass(frozen=True)
class Vertical:
    """A vertical piece of a scalar graph: z = z0, w in [w_lo, w_hi] (bounds may be infinite)."""
    z0: float
    w_lo: float = -INF
    w_hi: float = INF


@dataclass(frozen=True)
class ScalarGraph:
    """The graph of a scalar set-valued map, a finite union of pieces; ``monotone`` and ``maximal`` are as constructed (negative controls say False)."""
    name: str
    pieces: tuple
    monotone: bool = True          # as constructed; negative controls say False
    maximal: bool = True           # as constructed; a graph with a gap is monotone but not maximal
    spec: dict | None = field(default=None, compare=False)   # the [mapping] table that builds it, if any

    def contains(self, z: float, w: float, tol: float = 1e-9) -> bool:
        """Is (z, w) on the graph (to ``tol``)?

        Parameters
        ----------
        z, w : float
            The point.
        tol : float
            Distance allowed (relative to 1 + abs(w) for w).

        Returns
        -------
        bool
        """
        for p in self.pieces:
            if isinstance(p, Slope):
                if p.z_lo - tol <= z <= p.z_hi + tol and abs(w - (p.a * z + p.b)) <= tol * (1 + abs(w)):
                    return True
            elif abs(z - p.z0) <= tol and p.w_lo - tol * (1 + abs(w)) <= w <= p.w_hi + tol * (1 + abs(w)):
                return True
        return False

    def domain(self) -> tuple[float, float]:
        """(inf dom, sup dom) of the map.

        Returns
        -------
        tuple of float
        """
        los = [p.z_lo if isinstance(p, Slope) else p.z0 for p in self.pieces]
        his = [p.z_hi if isinstance(p, Slope) else p.z0 for p in self.pieces]
        return min(los), max(his)

    def samples(self, k: int = 5, span: float = 10.0) -> list[tuple[float, float]]:
        """Points of the graph, ``k`` per piece, unbounded pieces cut at +-``span`` (for checks and plots).

        Parameters
        ----------
        k : int
            Points per piece.
        span : float
            Where unbounded pieces are cut.

        Returns
        -------
        list of tuple of float
        """
        pts = []
        for p in self.pieces:
            if isinstance(p, Slope):
                lo = p.z_lo if p.z_lo > -INF else min(-span, p.z_hi - span)
                hi = p.z_hi if p.z_hi < INF else max(span, p.z_lo + span)
                for z in np.linspace(lo, hi, k):
                    pts.append((float(z), p.a * float(z) + p.b))
            else:
                lo = p.w_lo if p.w_lo > -INF else min(-span, p.w_hi - span)
                hi = p.w_hi if p.w_hi < INF else max(span, p.w_lo + span)
                for w in np.linspace(lo, hi, k):
                    pts.append((p.z0, float(w)))
        return pts

    def resolvent(self, x: float, gamma: float = 1.0) -> float:
        """z = (I + gamma rho)^{-1}(x): the unique z with x - z in gamma rho(z) (maximal monotone graphs).

        Parameters
        ----------
        x : float
            The point.
        gamma : float
            The step (> 0).

        Returns
        -------
        float

        Raises
        ------
        ValueError
            When no piece gives a point (the graph is not maximal monotone).
        """
        for p in self.pieces:
            if isinstance(p, Slope):
                z = (x - gamma * p.b) / (1 + gamma * p.a)
                if p.z_lo - 1e-12 <= z <= p.z_hi + 1e-12:
                    return z
            else:
                w = (x - p.z0) / gamma
                if p.w_lo - 1e-12 <= w <= p.w_hi + 1e-12:
                    return p.z0
        raise ValueError(f"{self.name}: no resolvent point for x = {x} (graph not maximal monotone?)")


def is_monotone_graph(g: ScalarGraph, k: int = 7) -> bool:
    """(z1 - z2)(w1 - w2) >= 0 on samples of the graph: a necessary condition, checked numerically.

    Parameters
    ----------
    g : ScalarGraph
        The graph.
    k : int
        Samples per piece.

    Returns
    -------
    bool
    """
    pts = g.samples(k)
    for z1, w1 in pts:
        for z2, w2 in pts:
            if (z1 - z2) * (w1 - w2) < -1e-12:
                return False
    return True


@dataclass(frozen=True)
class SeparableMap:
    """rho(z) = rho_1(z_1) x ... x rho_l(z_l)."""

    graphs: tuple[ScalarGraph, ...]

    @property
    def dim(self) -> int:
        """The dimension l of z and w."""
        return len(self.graphs)

    @property
    def monotone(self) -> bool:
        """Every component is monotone (as constructed)."""
        return all(g.monotone for g in self.graphs)

    def contains(self, z: Sequence[float], w: Sequence[float], tol: float = 1e-9) -> bool:
        """Is (z, w) on the graph of rho, componentwise (to ``tol``)?

        Parameters
        ----------
        z, w : sequence of float
            The point.
        tol : float
            Distance allowed.

        Returns
        -------
        bool
        """
        return all(g.contains(float(zi), float(wi), tol) for g, zi, wi in zip(self.graphs, z, w))

    def zero_in_image_of_zero(self) -> bool:
        """0 in rho(0): the hypothesis of Theorems 6 and 7.

        Returns
        -------
        bool
        """
        return self.contains([0.0] * self.dim, [0.0] * self.dim)


# --- the maps of Figure 2 and Section 3 --------------------------------------------------------

def complementarity() -> ScalarGraph:
    """N(R_+; z): {w = 0, z >= 0} U {z = 0, w <= 0}, the Lur'e form of 0 <= w _|_ z >= 0.

    Returns
    -------
    ScalarGraph

    References
    ----------
    Brogliato & Heemels, (21)-(24).
    """
    return ScalarGraph("complementarity", (Slope(0.0, 0.0, 0.0, INF), Vertical(0.0, -INF, 0.0)),
                       spec={"kind": "complementarity"})


def sign(amplitude: float = 1.0) -> ScalarGraph:
    """The relay: w = -a for z < 0, w in [-a, a] at z = 0, w = a for z > 0.

    Parameters
    ----------
    amplitude : float
        a > 0.

    Returns
    -------
    ScalarGraph

    References
    ----------
    Brogliato & Heemels, Remark 1.
    """
    a = float(amplitude)
    return ScalarGraph(f"sign({a:g})", (Slope(0.0, -a, -INF, 0.0), Vertical(0.0, -a, a), Slope(0.0, a, 0.0, INF)),
                       spec={"kind": "sign", "amplitude": a})


def coulomb(mu: float = 1.0) -> ScalarGraph:
    """Coulomb friction mu sign(z) (figure 2c).

    Parameters
    ----------
    mu : float
        The friction coefficient.

    Returns
    -------
    ScalarGraph
    """
    g = sign(mu)
    return ScalarGraph(f"coulomb({float(mu):g})", g.pieces, spec={"kind": "coulomb", "mu": float(mu)})


def saturation(slope: float = 1.0, limit: float = 1.0) -> ScalarGraph:
    """w = sat(slope z), saturating at +-limit (single-valued, monotone).

    Parameters
    ----------
    slope, limit : float
        > 0.

    Returns
    -------
    ScalarGraph
    """
    k, c = float(slope), float(limit)
    zc = c / k
    return ScalarGraph(f"saturation({k:g},{c:g})", (Slope(0.0, -c, -INF, -zc), Slope(k, 0.0, -zc, zc),
                                                     Slope(0.0, c, zc, INF)),
                       spec={"kind": "saturation", "slope": k, "limit": c})


def dead_zone(width: float = 1.0, slope: float = 1.0) -> ScalarGraph:
    """w = 0 on abs(z) <= width, slope (abs(z) - width) sign(z) outside.

    Parameters
    ----------
    width, slope : float
        >= 0.

    Returns
    -------
    ScalarGraph
    """
    d, k = float(width), float(slope)
    return ScalarGraph(f"dead_zone({d:g},{k:g})", (Slope(k, k * d, -INF, -d), Slope(0.0, 0.0, -d, d),
                                                    Slope(k, -k * d, d, INF)),
                       spec={"kind": "dead-zone", "width": d, "slope": k})


def normal_cone_interval(lo: float = -1.0, hi: float = 1.0) -> ScalarGraph:
    """N([lo, hi]; z): a dead zone with vertical segments (figure 2d type).

    Parameters
    ----------
    lo, hi : float
        The interval (lo <= hi).

    Returns
    -------
    ScalarGraph
    """
    return ScalarGraph(f"normal_cone[{lo:g},{hi:g}]", (Vertical(lo, -INF, 0.0), Slope(0.0, 0.0, lo, hi),
                                                       Vertical(hi, 0.0, INF)),
                       spec={"kind": "normal-cone-interval", "lo": float(lo), "hi": float(hi)})


def relay_with_dead_zone(width: float = 1.0, amplitude: float = 1.0) -> ScalarGraph:
    """w = 0 on (-width, width), vertical jumps of size amplitude at +-width.

    Parameters
    ----------
    width, amplitude : float
        > 0.

    Returns
    -------
    ScalarGraph
    """
    d, a = float(width), float(amplitude)
    return ScalarGraph(f"relay_dead_zone({d:g},{a:g})", (
        Slope(0.0, -a, -INF, -d), Vertical(-d, -a, 0.0), Slope(0.0, 0.0, -d, d), Vertical(d, 0.0, a),
        Slope(0.0, a, d, INF)),
        spec={"kind": "relay-dead-zone", "width": d, "amplitude": a})


def monotone_piecewise_linear(breaks: Sequence[float], slopes: Sequence[float], jumps: Sequence[float],
                              w0: float = 0.0) -> ScalarGraph:
    """A maximal monotone piecewise-linear graph.

    Parameters
    ----------
    breaks : sequence of float
        Strictly increasing break points.
    slopes : sequence of float
        len(breaks) + 1 slopes >= 0, one per interval.
    jumps : sequence of float
        len(breaks) vertical jumps >= 0, one per break.
    w0 : float
        The value at the first break (from the left).

    Returns
    -------
    ScalarGraph

    Raises
    ------
    ValueError
        For unsorted breaks, wrong lengths or negative slopes or jumps.
    """
    bs = [float(b) for b in breaks]
    if sorted(bs) != bs or len(set(bs)) != len(bs):
        raise ValueError("breaks must be strictly increasing")
    if len(slopes) != len(bs) + 1 or len(jumps) != len(bs):
        raise ValueError("need len(breaks) + 1 slopes and len(breaks) jumps")
    if any(s < 0 for s in slopes) or any(j < 0 for j in jumps):
        raise ValueError("slopes and jumps must be >= 0 for a monotone graph")
    pieces = []
    w_left = float(w0)                       # w at the left end of the current break
    edges = [-INF] + bs + [INF]
    # first interval ends at breaks[0] with value w0
    if bs:
        pieces.append(Slope(float(slopes[0]), w_left - float(slopes[0]) * bs[0], -INF, bs[0]))
        for j, b in enumerate(bs):
            if jumps[j] > 0:
                pieces.append(Vertical(b, w_left, w_left + float(jumps[j])))
            w_right = w_left + float(jumps[j])
            nxt = edges[j + 2]
            pieces.append(Slope(float(slopes[j + 1]), w_right - float(slopes[j + 1]) * b, b, nxt))
            if nxt < INF:
                w_left = w_right + float(slopes[j + 1]) * (nxt - b)
    else:
        pieces.append(Slope(float(slopes[0]), w_left, -INF, INF))
    return ScalarGraph("monotone_pwl", tuple(pieces),
                       spec={"kind": "piecewise-linear", "breaks": bs, "slopes": [float(v) for v in slopes],
                             "jumps": [float(v) for v in jumps], "w0": float(w0)})


# --- negative controls: NOT monotone ----------------------------------------------------------

def non_monotone_negative_slope(slope: float = 1.0) -> ScalarGraph:
    """w = -slope z: decreasing, so not monotone (a negative control).

    Parameters
    ----------
    slope : float
        > 0.

    Returns
    -------
    ScalarGraph
    """
    return ScalarGraph(f"NON-MONOTONE(-{slope:g} z)", (Slope(-float(slope), 0.0),), monotone=False)


def non_monotone_backwards_relay(amplitude: float = 1.0) -> ScalarGraph:
    """-sign(z): a relay pointing the wrong way (a negative control).

    Parameters
    ----------
    amplitude : float
        > 0.

    Returns
    -------
    ScalarGraph
    """
    a = float(amplitude)
    return ScalarGraph("NON-MONOTONE(-sign)", (Slope(0.0, a, -INF, 0.0), Vertical(0.0, -a, a),
                                               Slope(0.0, -a, 0.0, INF)), monotone=False)


def non_maximal_relay(amplitude: float = 1.0) -> ScalarGraph:
    """sign(z) without its vertical segment at 0: monotone, not maximal (Lemma 1's negative control).

    Parameters
    ----------
    amplitude : float
        > 0.

    Returns
    -------
    ScalarGraph
    """
    a = float(amplitude)
    return ScalarGraph(f"NON-MAXIMAL(sign without [-{a:g},{a:g}] at 0)",
                       (Slope(0.0, -a, -INF, 0.0), Slope(0.0, a, 0.0, INF)), maximal=False)


@dataclass(frozen=True)
class Param:
    """One parameter of a ``[mapping]`` kind: its default and the condition it must meet (docs/systems.md);
    ``is_list`` for a list of numbers."""
    default: object
    condition: str            # "> 0", ">= 0" or "" (any real); for lists, of every entry
    meaning: str
    is_list: bool = False

    def check(self, value: float) -> str | None:
        """What is wrong with ``value``, or None.

        Parameters
        ----------
        value : float
            The parameter's value.

        Returns
        -------
        str or None
        """
        if self.condition == "> 0" and not value > 0:
            return f"must be > 0, got {value:g}"
        if self.condition == ">= 0" and not value >= 0:
            return f"must be >= 0, got {value:g}"
        return None


@dataclass(frozen=True)
class Kind:
    """A ``[mapping]`` kind: what it is (the graph of rho, componentwise), its parameters and its builder."""
    graph: str
    params: dict
    build: Callable = field(repr=False)


MAPPING_KINDS: dict[str, Kind] = {
    "complementarity": Kind("N(R_+; z): {w = 0, z >= 0} U {z = 0, w <= 0} (the lure form of 0 <= w _|_ z >= 0)", {},
                            lambda p: complementarity()),
    "sign": Kind("w = amplitude sign(z), w in [-amplitude, amplitude] at z = 0 (a relay)",
                 {"amplitude": Param(1.0, "> 0", "a")}, lambda p: sign(p["amplitude"])),
    "relay": Kind("the same as sign", {"amplitude": Param(1.0, "> 0", "a")}, lambda p: sign(p["amplitude"])),
    "coulomb": Kind("w = mu sign(z), w in [-mu, mu] at z = 0 (Coulomb friction, z the sliding velocity)",
                    {"mu": Param(1.0, "> 0", "friction coefficient")}, lambda p: coulomb(p["mu"])),
    "saturation": Kind("w = slope z clipped to [-limit, limit]",
                       {"slope": Param(1.0, "> 0", "slope at 0"), "limit": Param(1.0, "> 0", "the clip level")},
                       lambda p: saturation(p["slope"], p["limit"])),
    "dead-zone": Kind("w = 0 on abs(z) <= width, slope (abs(z) - width) sign(z) outside",
                      {"width": Param(1.0, ">= 0", "half-width of the dead zone"),
                       "slope": Param(1.0, "> 0", "slope outside it")},
                      lambda p: dead_zone(p["width"], p["slope"])),
    "normal-cone-interval": Kind("N([lo, hi]; z): w = 0 inside, w <= 0 at lo, w >= 0 at hi",
                                 {"lo": Param(-1.0, "", "lower end"), "hi": Param(1.0, "", "upper end (>= lo)")},
                                 lambda p: normal_cone_interval(p["lo"], p["hi"])),
    "relay-dead-zone": Kind("w = 0 on (-width, width), w = amplitude sign(z) beyond, vertical segments at +-width",
                            {"width": Param(1.0, "> 0", "half-width"), "amplitude": Param(1.0, "> 0", "a")},
                            lambda p: relay_with_dead_zone(p["width"], p["amplitude"])),
    "piecewise-linear": Kind("any maximal monotone piecewise-linear graph: slopes[i] on the i-th interval between "
                             "the breaks, a vertical jump jumps[j] >= 0 at breaks[j], w = w0 just left of breaks[0]",
                             {"breaks": Param([], "", "strictly increasing break points", True),
                              "slopes": Param([0.0], ">= 0", "len(breaks) + 1 slopes", True),
                              "jumps": Param([], ">= 0", "len(breaks) jumps", True),
                              "w0": Param(0.0, "", "w at the first break, from the left")},
                             lambda p: monotone_piecewise_linear(p["breaks"], p["slopes"], p["jumps"], p["w0"])),
}
# rho = N(S(t); .) with S(t) = {z : M z + N u(t) + F >= 0} (paper (12)): matrices, not scalars (lure form only)
POLYHEDRAL_KIND = "normal-cone"
POLYHEDRAL_KEYS = ("M", "N", "F")


def _number(raw, key: str, source: str) -> float:
    from ..errors import InputError
    from .numbers import checked_float, exact_number
    from certificates.rationals import RationalParseError, parse_rational

    if isinstance(raw, bool) or isinstance(raw, (list, dict)):
        raise InputError("must be a number", file=source, key=key)
    try:
        q = parse_rational(exact_number(raw))
    except (RationalParseError, TypeError, ValueError) as exc:
        raise InputError(str(exc), file=source, key=key) from None
    return checked_float(q, key=key, file=source)


def mapping_parameters(spec: Mapping, *, source: str = "", prefix: str = "mapping") -> tuple[str, dict]:
    """The kind and parameters of one scalar ``[mapping]`` table, checked strictly: unknown kinds, unknown
    parameters and out-of-range values are errors naming the key and listing what is allowed.

    Parameters
    ----------
    spec : mapping
        The table (``kind`` and the kind's parameters).
    source : str
        The file (for messages).
    prefix : str
        The table's key in the file (for messages: ``mapping`` or ``mapping.component[1]``).

    Returns
    -------
    tuple
        (kind, {parameter: value}) with every default filled in.

    Raises
    ------
    InputError
        Naming ``mapping.kind`` or ``mapping.PARAM``.
    """
    from ..errors import InputError

    kind = spec.get("kind", "complementarity")
    known = sorted([*MAPPING_KINDS, POLYHEDRAL_KIND])
    if not isinstance(kind, str) or kind not in MAPPING_KINDS:
        raise InputError(f"{kind!r} is not one of {', '.join(known)}", file=source, key=f"{prefix}.kind")
    allowed = MAPPING_KINDS[kind].params
    for key in spec:
        if key != "kind" and key not in allowed:
            what = f"{kind} takes {', '.join(allowed)}" if allowed else f"{kind} takes no parameters"
            raise InputError(f"unknown parameter ({what})", file=source, key=f"{prefix}.{key}")
    values: dict = {}
    for name, par in allowed.items():
        raw = spec.get(name, par.default)
        key = f"{prefix}.{name}"
        if par.is_list:
            if not isinstance(raw, list):
                raise InputError("must be a list of numbers", file=source, key=key)
            vals = [_number(v, f"{key}[{i}]", source) for i, v in enumerate(raw)]
            for i, v in enumerate(vals):
                bad = par.check(v)
                if bad:
                    raise InputError(bad, file=source, key=f"{key}[{i}]")
            values[name] = vals
            continue
        v = _number(raw, key, source)
        bad = par.check(v)
        if bad:
            raise InputError(bad, file=source, key=key)
        values[name] = v
    if kind == "normal-cone-interval" and values["lo"] > values["hi"]:
        raise InputError(f"lo = {values['lo']:g} > hi = {values['hi']:g}: the interval is empty", file=source,
                         key=f"{prefix}.lo")
    if kind == "piecewise-linear":
        try:
            monotone_piecewise_linear(values["breaks"], values["slopes"], values["jumps"], values["w0"])
        except ValueError as exc:
            raise InputError(str(exc), file=source, key=f"{prefix}.breaks") from None
    return kind, values


def exact_parameters(spec: Mapping, *, source: str = "") -> tuple[str, dict]:
    """The kind and every parameter of one scalar ``[mapping]`` table as exact text (defaults filled in), for
    certificates: the values :func:`mapping_parameters` checks, written as the kernel reads them.

    Parameters
    ----------
    spec : mapping
        The table (already checked by :func:`mapping_parameters`).
    source : str
        The file (for messages).

    Returns
    -------
    tuple
        (kind, {parameter: "p/q" or a list of them}).
    """
    from fractions import Fraction

    from certificates import format_rational, parse_rational
    from .numbers import exact_number

    kind, _ = mapping_parameters(spec, source=source)
    out = {}
    for name, par in MAPPING_KINDS[kind].params.items():
        raw = spec.get(name, par.default)
        text = lambda v: format_rational(parse_rational(exact_number(v)) if not isinstance(v, float) else Fraction(v))
        out[name] = [text(v) for v in raw] if par.is_list else text(raw)
    return kind, out


def component_specs(spec: Mapping, dim: int, *, source: str = "") -> list[Mapping]:
    """The per-component tables of a ``[mapping]``: ``[[mapping.component]]`` (one table per multiplier, for
    maps that differ by component), or the one table itself repeated ``dim`` times.

    Parameters
    ----------
    spec : mapping
        The ``[mapping]`` table.
    dim : int
        l.
    source : str
        The file (for messages).

    Returns
    -------
    list of mapping

    Raises
    ------
    InputError
        When ``component`` is mixed with other keys or has the wrong length.
    """
    from ..errors import InputError

    if "component" not in spec:
        return [spec] * dim
    comps = spec["component"]
    if set(spec) - {"component"}:
        raise InputError("give either kind (one map for every component) or [[mapping.component]] tables, not "
                         "both", file=source, key=f"mapping.{sorted(set(spec) - {'component'})[0]}")
    if not isinstance(comps, list) or not all(isinstance(c, dict) for c in comps):
        raise InputError("must be a list of tables (one [[mapping.component]] per multiplier)", file=source,
                         key="mapping.component")
    if len(comps) != dim:
        raise InputError(f"has {len(comps)} tables, expected l = {dim} (one per multiplier)", file=source,
                         key="mapping.component")
    return comps


def mapping_from_spec(spec: dict, dim: int, *, source: str = "") -> SeparableMap:
    """The ``[mapping]`` table of a system file as a separable map: ``kind`` (the same for every component)
    and its parameters (:data:`MAPPING_KINDS`).

    Parameters
    ----------
    spec : dict
        The table.
    dim : int
        l.
    source : str
        The file (for messages).

    Returns
    -------
    SeparableMap

    Raises
    ------
    InputError
        For an unknown kind, an unknown parameter or a bad value.
    """
    graphs = []
    for i, comp in enumerate(component_specs(spec, dim, source=source)):
        prefix = "mapping" if "component" not in spec else f"mapping.component[{i}]"
        kind, values = mapping_parameters(comp, source=source, prefix=prefix)
        graphs.append(MAPPING_KINDS[kind].build(values))
    return SeparableMap(tuple(graphs))


def spec_of(rho: SeparableMap) -> dict | None:
    """The ``[mapping]`` table that rebuilds ``rho``: one kind for every component, or ``component`` tables; None
    when some component was not built from a table (a negative control's graph).

    Parameters
    ----------
    rho : SeparableMap
        The map.

    Returns
    -------
    dict or None
    """
    specs = [g.spec for g in rho.graphs]
    if any(sp is None for sp in specs):
        return None
    if all(sp == specs[0] for sp in specs):
        return dict(specs[0])
    return {"component": [dict(sp) for sp in specs]}
