"""Every mapping kind against its definition in docs/formats.md, written here a second time and independently of
workbench.model.mappings (issue 24): the oracle builds its maps with the model's constructors, so a constructor
that computes a wrong but still monotone graph (a relay with dead zone with width and amplitude swapped) would
be invisible to every campaign.  Here each definition is a function z -> the interval {w : (z, w) in graph},
compared with the constructor's graph at points around every breakpoint, through the files' own reader.

The definitions (docs/formats.md, "The kinds and their parameters"):
  complementarity  N(R_+; z): w = 0 for z > 0, w in (-inf, 0] at z = 0, empty for z < 0;
  sign / relay     a sign(z), [-a, a] at 0;            coulomb: mu sign(z), [-mu, mu] at 0;
  saturation       clip(slope z, -limit, limit);
  dead-zone        0 on |z| <= width, slope (|z| - width) sign(z) outside;
  normal-cone-interval  0 inside (lo, hi), (-inf, 0] at lo, [0, inf) at hi, empty outside [lo, hi];
  relay-dead-zone  0 on (-width, width), a sign(z) for |z| > width, [0, a] at width, [-a, 0] at -width;
  piecewise-linear w0 just left of breaks[0], slopes[i] on the i-th interval, a vertical jump jumps[j] at breaks[j].
"""
import math

import pytest
from hypothesis import given, settings, strategies as st

from workbench.model.mappings import mapping_from_spec

INF = math.inf


def definition(kind, p):
    """z -> (lo, hi), the closed interval of w at z (None when z is outside the domain)."""
    if kind == "complementarity":
        return lambda z: (0.0, 0.0) if z > 0 else ((-INF, 0.0) if z == 0 else None)
    if kind in ("sign", "relay", "coulomb"):
        a = p.get("amplitude", p.get("mu", 1.0))
        return lambda z: (a, a) if z > 0 else ((-a, -a) if z < 0 else (-a, a))
    if kind == "saturation":
        s, lim = p["slope"], p["limit"]
        return lambda z: (max(-lim, min(lim, s * z)),) * 2
    if kind == "dead-zone":
        w, s = p["width"], p["slope"]
        return lambda z: (0.0, 0.0) if abs(z) <= w else ((s * (abs(z) - w) * (1 if z > 0 else -1),) * 2)
    if kind == "normal-cone-interval":
        lo, hi = p["lo"], p["hi"]
        def f(z):
            if z < lo or z > hi:
                return None
            if lo == hi:
                return (-INF, INF)
            return (-INF, 0.0) if z == lo else ((0.0, INF) if z == hi else (0.0, 0.0))
        return f
    if kind == "relay-dead-zone":
        w, a = p["width"], p["amplitude"]
        def f(z):
            if abs(z) < w:
                return (0.0, 0.0)
            if z == w:
                return (0.0, a)
            if z == -w:
                return (-a, 0.0)
            return (a, a) if z > 0 else (-a, -a)
        return f
    if kind == "piecewise-linear":
        br, sl, jp, w0 = p["breaks"], p["slopes"], p["jumps"], p["w0"]
        def f(z):
            w = w0            # w just left of breaks[0], then walk right
            if not br:
                return (sl[0] * z + w0,) * 2
            if z < br[0]:
                return (w0 + sl[0] * (z - br[0]),) * 2
            for j, b in enumerate(br):
                if z == b:
                    return (w, w + jp[j])
                w += jp[j]
                nxt = br[j + 1] if j + 1 < len(br) else INF
                if z < nxt:
                    return (w + sl[j + 1] * (z - b),) * 2
                w += sl[j + 1] * (nxt - b)
        return f
    raise KeyError(kind)


def constructor_interval(graph, z):
    """The interval of w at z in the constructor's graph, from its pieces (None: z outside the domain)."""
    lo, hi = INF, -INF
    for pc in graph.pieces:
        if hasattr(pc, "z0"):
            if pc.z0 == z:
                lo, hi = min(lo, pc.w_lo), max(hi, pc.w_hi)
        elif pc.z_lo <= z <= pc.z_hi:
            w = pc.a * z + pc.b
            lo, hi = min(lo, w), max(hi, w)
    return None if lo > hi else (lo, hi)


def _close(a, b):
    if a is None or b is None:
        return a is b
    return all((x == y) or (math.isfinite(x) and math.isfinite(y) and abs(x - y) <= 1e-12 * (1 + abs(x)))
               for x, y in zip(a, b))


quarter = st.integers(1, 12).map(lambda k: k / 4)
SPECS = st.one_of(
    st.just(("complementarity", {})),
    st.builds(lambda a: ("sign", {"amplitude": a}), quarter),
    st.builds(lambda a: ("relay", {"amplitude": a}), quarter),
    st.builds(lambda m: ("coulomb", {"mu": m}), quarter),
    st.builds(lambda s, lim: ("saturation", {"slope": s, "limit": lim}), quarter, quarter),
    st.builds(lambda w, s: ("dead-zone", {"width": w, "slope": s}), quarter, quarter),
    st.builds(lambda lo, d: ("normal-cone-interval", {"lo": -lo, "hi": -lo + d}), quarter, quarter),
    st.builds(lambda w, a: ("relay-dead-zone", {"width": w, "amplitude": a}), quarter, quarter),
    st.builds(lambda b0, d, s, j, w0: ("piecewise-linear", {"breaks": [-b0, -b0 + d], "slopes": s, "jumps": j,
                                                            "w0": w0}),
              quarter, quarter, st.lists(quarter, min_size=3, max_size=3), st.lists(quarter.map(lambda x: x - 0.25),
                                                                                 min_size=2, max_size=2),
              quarter.map(lambda x: x - 1.5)),
)


def _points(p):
    marks = [0.0] + [v for k in ("width", "lo", "hi") if k in p for v in (p[k], -p[k])] + list(p.get("breaks", []))
    return sorted({m + d for m in marks for d in (-0.5, -1e-3, 0.0, 1e-3, 0.5)} | {-7.0, 7.0})


@settings(max_examples=300, deadline=None)
@given(SPECS)
def test_every_kind_is_its_definition(spec):
    kind, params = spec
    graph = mapping_from_spec({"kind": kind, **params}, 1).graphs[0]
    f = definition(kind, params)
    for z in _points(params):
        assert _close(constructor_interval(graph, z), f(z)), (kind, params, z, constructor_interval(graph, z), f(z))


@settings(max_examples=300, deadline=None)
@given(SPECS)
def test_the_oracles_own_reading_is_the_definition(spec):
    """The oracle's second implementation (workbench.oracle.reading) against the same definitions: the engine
    and the oracle agree because each is the definition, not because one is the other."""
    kind, params = spec
    from workbench.model.mappings import mapping_parameters
    from workbench.oracle.reading import graph_of_table

    pieces = graph_of_table(*mapping_parameters({"kind": kind, **params}))
    f = definition(kind, params)
    for z in _points(params):
        got = constructor_interval(type("G", (), {"pieces": pieces}), z)
        assert _close(got, f(z)), (kind, params, z, got, f(z))


def test_the_definitions_can_fail():
    """Negative control: the relay with dead zone built with width and amplitude swapped differs from its
    definition (the bug the campaigns cannot see, being monotone)."""
    params = {"width": 0.5, "amplitude": 2.0}
    swapped = mapping_from_spec({"kind": "relay-dead-zone", "width": 2.0, "amplitude": 0.5}, 1).graphs[0]
    f = definition("relay-dead-zone", params)
    assert any(not _close(constructor_interval(swapped, z), f(z)) for z in _points(params))
