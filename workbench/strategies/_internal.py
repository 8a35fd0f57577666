"""Implementations of :mod:`workbench.strategies` (its public names are re-exported there).

Hypothesis strategies for the paper's objects, built valid by construction (never filtered).

* :func:`observer_problems` - systems for which LMI (30) is feasible by construction:
  pick P0 > 0, Q0 > 0, skew S, set A_L = P0^{-1}(-Q0/2 + S), so that
  A_L^T P0 + P0 A_L = -Q0 (5a); pick C, L0, K0 (K0 = 0 for the basic design) and G of full
  column rank; then A = A_L + L0 C and H = G^T P0 + K0 C give (A - L0 C, G, H - K0 C) strictly
  passive with the witness (P0, L0, K0).  ``scale`` applies a state scaling x -> T x with
  T = diag(10^k), an exact similarity that keeps feasibility but makes the data badly scaled.
* :func:`infeasible_observer_problems` - the negative control: systems with H G not symmetric,
  for which G^T P = H has no symmetric solution (basic design), so no certificate may verify.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

from hypothesis import strategies as st

from certificates import exact

from ..model.systems import System, system_from_arrays

__all__ = ["cached_strategy", "cached_integers", "cached_sampled_from", "integer_rows", "full_column_rank_rows",
           "positive_definite_matrix", "ObserverProblem", "observer_problems", "infeasible_observer_problems",
           "strictly_passive_triples", "monotone_graphs", "monotone_maps", "non_monotone_maps", "pac_inputs",
           "step_sizes", "pac_input_pieces", "sine_channels", "monotone_map_tables", "MAP_TABLE_KINDS",
           "grid_observer_problem", "decimal_observer_problem", "many_contact_lcs", "admissible_state",
           "domain_points"]


@dataclass(frozen=True)
class ObserverProblem:
    """A system for which LMI (30) is feasible by construction, with the exact witness (P0, L0, K0) it was built from."""
    system: System
    P0: list[list[Fraction]]
    L0: list[list[Fraction]]
    K0: list[list[Fraction]]
    extended: bool


def integer_rows(draw, rows: int, cols: int, lo: int = -3, hi: int = 3):
    """Rows of integers in [lo, hi], drawn with ``draw`` (a helper for composite strategies).

    Parameters
    ----------
    draw : callable
        Hypothesis's draw.
    rows, cols : int
        The shape.
    lo, hi : int
        The range.

    Returns
    -------
    list of list of int
    """
    entry = cached_integers(lo, hi)
    return [[draw(entry) for _ in range(cols)] for _ in range(rows)]


@lru_cache(maxsize=4096)
def cached_strategy(factory, *args, **kwargs):
    """``factory(*args, **kwargs)`` (a hypothesis strategy), built once per arguments and unwrapped: the same
    draws and spans (a draw's span takes the unwrapped strategy's label either way), without hypothesis's
    per-draw strategy lookup and unwrapping, nor its validation of a new strategy object at its first draw (a
    campaign draws a few hundred matrix entries per example, 1500 for its wide instances; validation was 4.3% of
    theorem5's campaign).

    Parameters
    ----------
    factory : callable
        A strategy constructor (``st.integers``, a composite, ...).
    *args, **kwargs
        Its arguments (hashable).

    Returns
    -------
    hypothesis.strategies.SearchStrategy
    """
    strategy = factory(*args, **kwargs)
    return getattr(strategy, "wrapped_strategy", strategy)


def cached_integers(lo: int, hi: int):
    """``st.integers(lo, hi)`` built once (:func:`cached_strategy`).

    Parameters
    ----------
    lo, hi : int
        The range.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of int
    """
    return cached_strategy(st.integers, lo, hi)


def cached_sampled_from(options):
    """``st.sampled_from(options)`` built once (:func:`cached_strategy`); hypothesis reads a list as the tuple
    of its items, so pass that tuple (a range stays a range).

    Parameters
    ----------
    options : tuple or range
        The values.

    Returns
    -------
    hypothesis.strategies.SearchStrategy
    """
    return cached_strategy(st.sampled_from, options)


def full_column_rank_rows(draw, n: int, l_dim: int):
    """Rows of an n x l integer matrix of full column rank, drawn with ``draw``: [I_l ; R] with its rows
    permuted (rank l by construction).

    Parameters
    ----------
    draw : callable
        Hypothesis's draw.
    n, l_dim : int
        The shape (l <= n).

    Returns
    -------
    list of list of fractions.Fraction
    """
    r = integer_rows(draw, n - l_dim, l_dim)
    g = [[Fraction(int(i == j)) for j in range(l_dim)] for i in range(l_dim)] + [[Fraction(x) for x in row] for row in r]
    perm = draw(cached_strategy(st.permutations, tuple(range(n))))   # a list is read as this tuple
    return [g[i] for i in perm]


def positive_definite_matrix(draw, n: int):
    """An exact symmetric positive definite n x n matrix M M^T + c I (c in 1..4), drawn with ``draw``.

    Parameters
    ----------
    draw : callable
        Hypothesis's draw.
    n : int
        The size.

    Returns
    -------
    sympy.polys.matrices.DomainMatrix
    """
    m = exact.matrix(integer_rows(draw, n, n))
    return m * m.transpose() + exact.identity(n) * exact.qq(Fraction(draw(cached_integers(1, 4))))


@st.composite
def observer_problems(draw, *, min_dim: int = 1, max_dim: int = 4, extended: bool = False,
                      max_outputs: int = 2, max_multipliers: int = 2, max_scale_exponent: int = 0,
                      nonzero_k: bool = False, nonzero_c: bool = False, tiny_margin_exponent: int = 0,
                      min_multipliers: int = 1):
    """Observer problems with LMI (30) feasible by construction (module docstring).

    Parameters
    ----------
    min_dim, max_dim : int
        Bounds on n.
    extended : bool
        K0 != 0 allowed (the extended observer).
    max_outputs, max_multipliers : int
        Bounds on p and l.
    min_multipliers : int
        Lower bound on l (<= min(min_dim, max_multipliers)).
    max_scale_exponent : int
        State scaling x -> diag(10^k) x with |k| <= this (cond(P) up to ~10^(4 e) cond(P0)).
    nonzero_k, nonzero_c : bool
        K0[0][0] != 0 and C[0][0] != 0.
    tiny_margin_exponent : int
        Q0 scaled by 10^-j, j <= this (margins down to 10^-k).

    Returns
    -------
    hypothesis.strategies.SearchStrategy of ObserverProblem

    Raises
    ------
    ValueError
        For inconsistent bounds.
    """
    if not 1 <= min_dim <= max_dim:
        raise ValueError(f"min_dim={min_dim}, max_dim={max_dim} must satisfy 1 <= min_dim <= max_dim")
    if max_outputs < 1 or max_multipliers < 1 or max_scale_exponent < 0:
        raise ValueError("max_outputs and max_multipliers must be >= 1, max_scale_exponent >= 0")
    # sampled_from draws evenly; st.integers favours the lower end (60 of 100 theorem4 examples had n = 1)
    n = draw(cached_sampled_from(range(min_dim, max_dim + 1)))
    l_dim = draw(cached_sampled_from(range(min(min_multipliers, n), min(n, max_multipliers) + 1)))
    p = draw(cached_integers(1, min(n, max_outputs)))
    p0 = positive_definite_matrix(draw, n)
    q0 = positive_definite_matrix(draw, n)
    if tiny_margin_exponent:
        q0 = q0 * exact.qq(Fraction(1, 10 ** draw(cached_integers(0, tiny_margin_exponent))))
    s_up = integer_rows(draw, n, n)
    s = exact.matrix([[Fraction(s_up[i][j] if i < j else (-s_up[j][i] if i > j else 0)) for j in range(n)]
                      for i in range(n)])
    half = exact.qq(Fraction(1, 2))
    a_l = p0.inv() * (s - q0 * half)
    c_rows = integer_rows(draw, p, n)
    if nonzero_c:
        c_rows[0][0] = draw(cached_sampled_from((-2, -1, 1, 2)))
    c = exact.matrix(c_rows)
    l0 = exact.matrix(integer_rows(draw, n, p))
    k_rows = integer_rows(draw, l_dim, p)
    if nonzero_k:
        k_rows[0][0] = draw(cached_sampled_from((-2, -1, 1, 2)))
    k0 = exact.matrix(k_rows) if extended else exact.zeros(l_dim, p)
    g = exact.matrix(full_column_rank_rows(draw, n, l_dim))
    a = a_l + l0 * c
    h = g.transpose() * p0 + k0 * c
    b = exact.matrix(integer_rows(draw, n, 1))
    if max_scale_exponent:
        ks = [draw(cached_integers(-max_scale_exponent, max_scale_exponent)) for _ in range(n)]
        t = exact.matrix([[Fraction(10) ** ks[i] if i == j else 0 for j in range(n)] for i in range(n)])
        ti = exact.matrix([[Fraction(10) ** -ks[i] if i == j else 0 for j in range(n)] for i in range(n)])
        a, g, h, c, b = t * a * ti, t * g, h * ti, c * ti, t * b
        p0, l0 = ti.transpose() * p0 * ti, t * l0
    rows = exact.rows_of
    system = system_from_arrays(a, g, h, c, B=b, form="lure", name=f"constructed n={n} l={l_dim} p={p}")
    return ObserverProblem(system=system, P0=rows(p0), L0=rows(l0), K0=rows(k0), extended=extended)


@st.composite
def strictly_passive_triples(draw, *, min_dim: int = 1, max_dim: int = 4, max_multipliers: int = 2):
    """(A, G, H, P, Q) exact, with (A, G, H) strictly passive (5): A = P^{-1}(-Q/2 + S), H = G^T P.

    Parameters
    ----------
    min_dim, max_dim : int
        Bounds on n.
    max_multipliers : int
        Bound on l.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of tuple
    """
    prob = draw(observer_problems(min_dim=min_dim, max_dim=max_dim, max_multipliers=max_multipliers))
    s = prob.system
    a = s.A - exact.matrix(prob.L0) * s.C
    p = exact.matrix(prob.P0)
    q = -(a.transpose() * p) - p * a
    return a, s.G, s.H, p, q


@st.composite
def infeasible_observer_problems(draw, *, min_dim: int = 2, max_dim: int = 4):
    """Basic-observer problems with H G not symmetric: no symmetric P has G^T P = H (a negative control).

    Parameters
    ----------
    min_dim, max_dim : int
        Bounds on n (>= 2).

    Returns
    -------
    hypothesis.strategies.SearchStrategy of System

    Raises
    ------
    ValueError
        For min_dim < 2 or min_dim > max_dim.
    """
    if not 2 <= min_dim <= max_dim:
        raise ValueError(f"min_dim={min_dim}, max_dim={max_dim} must satisfy 2 <= min_dim <= max_dim")
    n = draw(st.integers(min_dim, max_dim))
    l_dim = 2
    g = exact.matrix(full_column_rank_rows(draw, n, l_dim))
    p0 = positive_definite_matrix(draw, n)
    h = g.transpose() * p0
    # break the symmetry of H G by adding a multiple of a row orthogonal to nothing in particular:
    # H' = H + e_1 v^T with v^T G e_2 != 0 makes (H' G)_{12} - (H' G)_{21} = v^T G e_2 != 0.
    gt = exact.rows_of(g.transpose())
    v = [Fraction(x) for x in gt[1]]          # v = G e_2, so v^T G e_2 = |G e_2|^2 > 0
    hr = exact.rows_of(h)
    hr[0] = [x + y for x, y in zip(hr[0], v)]
    a = exact.matrix(integer_rows(draw, n, n))
    c = exact.matrix(integer_rows(draw, 1, n))
    system = system_from_arrays(exact.rows_of(a), exact.rows_of(g), hr, exact.rows_of(c), form="lure",
                                name=f"HG not symmetric n={n}")
    return system


def grid_observer_problem(n: int, *, l_dim: int = 1, p: int = 1, seed: int = 0, digits: int = 6):
    """A deterministic observer problem on a decimal grid, feasible by construction (benchmarks).

    A_L = -c I + E with E random on the 10^-digits grid and c large enough that
    Q0 = -(A_L^T P0 + P0 A_L) = 2 c P0 - (E^T P0 + P0 E) > 0 for the grid matrix P0 = I + F F^T / n; then
    A = A_L + L0 C, H = G^T P0.

    Parameters
    ----------
    n : int
        States.
    l_dim, p : int
        Multipliers and outputs.
    seed : int
        numpy's seed.
    digits : int
        Decimal digits of the data.

    Returns
    -------
    tuple
        (system, P0, L0), exact.
    """
    import numpy as np

    rng = np.random.default_rng(seed)
    scale = 10 ** digits

    def grid(rows, cols, amp=1.0):
        return [[Fraction(int(round(rng.uniform(-amp, amp) * scale)), scale) for _ in range(cols)]
                for _ in range(rows)]

    f = exact.matrix(grid(n, n))
    p0 = exact.identity(n) + f * f.transpose() * exact.qq(Fraction(1, n))
    e = exact.matrix(grid(n, n, 0.5))
    # lambda_min(2 c P0) >= 2 c and ||E^T P0 + P0 E||_2 <= 2 ||E||_F ||P0||_F, so c > ||E||_F ||P0||_F
    # gives Q0 > 0 (the +1 dwarfs any float error in the norms)
    fro = lambda m: float(np.linalg.norm(np.array([[float(x) for x in r] for r in exact.rows_of(m)])))
    c_shift = Fraction(int(fro(e) * fro(p0)) + 1)
    a_l = e - exact.identity(n) * exact.qq(c_shift)
    c = exact.matrix(grid(p, n))
    l0 = exact.matrix(grid(n, p))
    g = exact.matrix([[Fraction(int(i == j)) for j in range(l_dim)] for i in range(l_dim)] + grid(n - l_dim, l_dim))
    a = a_l + l0 * c
    h = g.transpose() * p0
    rows = exact.rows_of
    system = system_from_arrays(rows(a), rows(g), rows(h), rows(c), form="lure", name=f"grid n={n} seed={seed}")
    return system, p0, l0


# --- maps, inputs, states, steps (issue 4) -----------------------------------------------------

def decimal_observer_problem(n: int, *, extended: bool, l_dim: int = 2, p: int = 2, seed: int = 0, digits: int = 6):
    """An observer problem as users' files have it: :func:`grid_observer_problem`'s plant with A written to
    ``digits`` decimals (and, for the extended observer, H too), so that the constructed P0, L0 no longer
    solve (30) exactly and the synthesis must find its own (the benchmarks' "users' data" cases).

    For the basic observer H stays G^T P0: rounding it would make H G non-symmetric, and then no symmetric P
    has G^T P = H (the kernel proves that infeasibility exactly).

    Parameters
    ----------
    n : int
        States.
    extended : bool
        Round H as well (K absorbs the change).
    l_dim, p : int
        Multipliers and outputs.
    seed : int
        numpy's seed.
    digits : int
        Decimals kept.

    Returns
    -------
    System
    """
    system, _, _ = grid_observer_problem(n, l_dim=l_dim, p=p, seed=seed)
    dec = lambda m: [[f"{float(x):.{digits}f}" for x in row] for row in exact.rows_of(m)]
    rows = exact.rows_of
    return system_from_arrays(dec(system.A), rows(system.G), dec(system.H) if extended else rows(system.H),
                              rows(system.C), form="lure", name=f"decimal n={n} seed={seed}")


def many_contact_lcs(n: int = 64, l_dim: int = 48, *, seed: int = 0, digits: int = 6):
    """A strictly passive LCS with many complementarity pairs, with decimal data as users' files have it: the
    size of a small mechanical or power-electronic model (64 states, 48 contacts).

    A = S - Q / 2 with S skew and Q = 0.2 I + X X^T / n, G random, H = G^T (so P = I certifies (A, G, H)
    strictly passive and H W G + (H W G)^T > 0 for every step), B and E random, one input u = 1, all
    rounded to ``digits`` decimals (A + A^T < 0 survives the rounding: Q's smallest eigenvalue 0.2 is far
    above the rounding's 10^-digits n); x0 random and F chosen so that z(0) = H x0 + E + F has entries in
    [0.05, 0.15] (admissible: no jump at t = 0, Siconos's convention).

    Parameters
    ----------
    n, l_dim : int
        States and complementarity pairs.
    seed : int
        The generator's seed.
    digits : int
        Decimals kept.

    Returns
    -------
    tuple
        (System, x0 as a list of Fractions, the input u = 1 as a PiecewiseAffine).
    """
    import numpy as np

    from ..model.signals import constant

    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, n))
    Q = 0.2 * np.eye(n) + X @ X.T / n
    S = rng.normal(size=(n, n))
    S = S - S.T
    A = S - Q / 2
    G = rng.normal(size=(n, l_dim)) / np.sqrt(n)
    B = rng.normal(size=(n, 1))
    E = rng.normal(size=(l_dim, 1))
    x0 = rng.normal(size=n)
    F = 0.05 + 0.1 * rng.random(l_dim) - (G.T @ x0 + E[:, 0])
    dec = lambda M: [[f"{v:.{digits}f}" for v in row] for row in np.atleast_2d(M)]
    Gd = dec(G)
    Hd = [[Gd[i][j] for i in range(n)] for j in range(l_dim)]
    system = system_from_arrays(dec(A), Gd, Hd, [["1"] + ["0"] * (n - 1)], B=dec(B), E=dec(E),
                                F=[[f"{v:.{digits}f}"] for v in F], form="lcs",
                                name=f"many-contact LCS n={n} l={l_dim} (seed {seed})")
    return system, [Fraction(f"{v:.{digits}f}") for v in x0], constant([1])


@st.composite
def monotone_graphs(draw, *, kinds: tuple[str, ...] = ("complementarity", "sign", "saturation", "dead_zone",
                                                        "normal_cone_interval", "relay_dead_zone", "pwl")):
    """One maximal monotone scalar graph of the library, with random parameters.

    Parameters
    ----------
    kinds : tuple of str
        The kinds to draw from.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of ScalarGraph

    Raises
    ------
    ValueError
        For an empty or unknown kind.
    """
    from ..model import mappings as mp

    if not kinds:
        raise ValueError("kinds must name at least one graph kind")
    kind = draw(st.sampled_from(kinds))
    pos = st.integers(1, 4)
    if kind == "complementarity":
        return mp.complementarity()
    if kind == "sign":
        return mp.sign(draw(pos))
    if kind == "saturation":
        return mp.saturation(draw(pos), draw(pos))
    if kind == "dead_zone":
        return mp.dead_zone(draw(pos) / 2, draw(pos))
    if kind == "normal_cone_interval":
        lo = -draw(pos) / 2
        return mp.normal_cone_interval(lo, lo + draw(pos))
    if kind == "relay_dead_zone":
        return mp.relay_with_dead_zone(draw(pos) / 2, draw(pos))
    if kind == "pwl":
        k = draw(st.integers(1, 3))
        breaks = sorted(set(draw(st.lists(st.integers(-4, 4), min_size=k, max_size=k, unique=True))))
        slopes = [draw(st.integers(0, 3)) / 2 for _ in range(len(breaks) + 1)]
        jumps = [draw(st.integers(0, 2)) for _ in breaks]
        return mp.monotone_piecewise_linear([float(b) for b in breaks], slopes, jumps, w0=draw(st.integers(-2, 2)))
    raise ValueError(f"kind={kind!r} is not a known graph kind")


@st.composite
def monotone_maps(draw, dim: int, *, kinds=None, contains_zero: bool = False):
    """Separable maximal monotone maps rho: R^dim -> R^dim.

    Parameters
    ----------
    dim : int
        l (>= 1).
    kinds : tuple of str, optional
        The graph kinds.
    contains_zero : bool
        Every component has 0 in rho(0) (Theorems 6, 7).

    Returns
    -------
    hypothesis.strategies.SearchStrategy of SeparableMap
    """
    from ..model.mappings import SeparableMap

    if dim < 1:
        raise ValueError(f"dim={dim} must be >= 1")
    kw = {} if kinds is None else {"kinds": kinds}
    graphs = []
    for _ in range(dim):
        g = draw(monotone_graphs(**kw))
        if contains_zero and not g.contains(0.0, 0.0):
            from ..model import mappings as mp
            g = mp.complementarity()
        graphs.append(g)
    return SeparableMap(tuple(graphs))


@st.composite
def non_monotone_maps(draw, dim: int):
    """Negative controls: separable maps with at least one non-monotone component.

    Parameters
    ----------
    dim : int
        l.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of SeparableMap
    """
    from ..model import mappings as mp
    from ..model.mappings import SeparableMap

    graphs = [draw(monotone_graphs()) for _ in range(dim)]
    i = draw(st.integers(0, dim - 1))
    graphs[i] = draw(st.sampled_from([mp.non_monotone_negative_slope(draw(st.integers(1, 4))),
                                      mp.non_monotone_backwards_relay(draw(st.integers(1, 4)))]))
    return SeparableMap(tuple(graphs))


@st.composite
def pac_input_pieces(draw, *, dim: int = 1, t_end=2, min_pieces: int = 1, max_pieces: int = 6,
               jumps: bool = True, accumulating: bool = False, max_amplitude: int = 5):
    """The data of a locally piecewise-AC input on [0, t_end]: random exact breakpoints, values and slopes, as
    (start, value, slope) tuples (what :func:`pac_inputs` builds its input from; the oracle reads this data by
    its own code).

    Parameters
    ----------
    dim : int
        m.
    t_end : rational
        Horizon.
    min_pieces, max_pieces : int
        Number of pieces.
    jumps : bool
        Discontinuous at the breakpoints (else continuous).
    accumulating : bool
        Add breakpoints 3/4 t_end - 2^-n accumulating like the Section 6 input.
    max_amplitude : int
        Bound on values and slopes.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of list
        (start, value, slope) per piece, Fractions.
    """
    from ..model.signals import Piece

    if min_pieces < 1 or max_pieces < min_pieces:
        raise ValueError(f"min_pieces={min_pieces}, max_pieces={max_pieces} must satisfy 1 <= min <= max")
    t_end = Fraction(t_end)
    k = draw(cached_integers(min_pieces, max_pieces))
    starts = sorted({Fraction(0)} | {t_end * Fraction(draw(cached_integers(1, 63)), 64) for _ in range(k - 1)})
    if accumulating:
        acc = t_end * Fraction(3, 4)
        more = range(1, draw(cached_integers(2, 30)))
        starts = sorted(set(starts) | {acc - Fraction(1, 2 ** j) * t_end / 4 for j in more})
    amp = cached_integers(-max_amplitude, max_amplitude)
    pieces = []
    prev = None
    for s in starts:
        slope = tuple(Fraction(draw(amp)) for _ in range(dim))
        if jumps or prev is None:
            value = tuple(Fraction(draw(amp)) for _ in range(dim))
        else:
            value = prev.at(s)
        prev = Piece(s, value, slope)
        pieces.append((s, value, slope))
    return pieces


@st.composite
def pac_inputs(draw, *, dim: int = 1, t_end=2, min_pieces: int = 1, max_pieces: int = 6,
               jumps: bool = True, accumulating: bool = False, max_amplitude: int = 5):
    """Locally piecewise-AC inputs on [0, t_end] with random exact breakpoints, values and slopes
    (:func:`pac_input_pieces`, built).

    Parameters
    ----------
    dim, t_end, min_pieces, max_pieces, jumps, accumulating, max_amplitude
        As :func:`pac_input_pieces`.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of PiecewiseAffine
    """
    from ..model.signals import Piece, PiecewiseAffine

    data = draw(pac_input_pieces(dim=dim, t_end=t_end, min_pieces=min_pieces, max_pieces=max_pieces, jumps=jumps,
                                 accumulating=accumulating, max_amplitude=max_amplitude))
    return PiecewiseAffine([Piece(*p) for p in data])


@st.composite
def sine_channels(draw, *, dim: int = 1, max_amplitude: int = 3):
    """Sine inputs' channels (amplitude, omega, phase), exact rationals (contract v1.1 ``[[channel]]``).

    Parameters
    ----------
    dim : int
        m.
    max_amplitude : int
        Bound on the amplitude.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of list
    """
    return [(Fraction(draw(st.integers(1, max_amplitude))), Fraction(draw(st.sampled_from([1, 2, 3, 5]))),
             Fraction(draw(st.integers(0, 7)), 4)) for _ in range(dim)]


# every scalar [mapping] kind of the formats (docs/formats.md), drawn evenly by monotone_map_tables
MAP_TABLE_KINDS = ("complementarity", "sign", "relay", "coulomb", "saturation", "dead-zone", "normal-cone-interval",
                   "relay-dead-zone", "piecewise-linear")


@st.composite
def monotone_map_tables(draw, dim: int, *, kinds: tuple = MAP_TABLE_KINDS, component_kinds=None):
    """A ``[mapping]`` table with one ``[[mapping.component]]`` per multiplier, each of a kind drawn evenly
    (``sampled_from``) with random parameters (halves, exact as decimals): what a user writes in a file.

    Parameters
    ----------
    dim : int
        l.
    kinds : tuple of str
        The kinds.
    component_kinds : sequence of str, optional
        The kind of each component, chosen by the caller (e.g. evenly by a seeded random: hypothesis's own
        draws favour the first choices); the parameters are still drawn.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of dict
    """
    if component_kinds is not None and len(component_kinds) != dim:
        raise ValueError(f"component_kinds has {len(component_kinds)} entries, expected dim={dim}")
    if dim < 1 or not kinds:
        raise ValueError(f"dim={dim} must be >= 1 and kinds non-empty")
    pos = st.integers(1, 4)
    comps = []
    for i in range(dim):
        kind = draw(st.sampled_from(kinds)) if component_kinds is None else component_kinds[i]
        if kind in ("sign", "relay"):
            c = {"amplitude": draw(pos)}
        elif kind == "coulomb":
            c = {"mu": draw(pos)}
        elif kind == "saturation":
            c = {"slope": draw(pos), "limit": draw(pos)}
        elif kind == "dead-zone":
            c = {"width": draw(pos) / 2, "slope": draw(pos)}
        elif kind == "normal-cone-interval":
            lo = -draw(pos) / 2
            c = {"lo": lo, "hi": lo + draw(pos)}
        elif kind == "relay-dead-zone":
            c = {"width": draw(pos) / 2, "amplitude": draw(pos)}
        elif kind == "piecewise-linear":
            k = draw(st.integers(1, 3))
            breaks = sorted(set(draw(st.lists(st.integers(-4, 4), min_size=k, max_size=k, unique=True))))
            c = {"breaks": breaks, "slopes": [draw(st.integers(0, 3)) / 2 for _ in range(len(breaks) + 1)],
                 "jumps": [draw(st.integers(0, 2)) for _ in breaks], "w0": draw(st.integers(-2, 2))}
        elif kind == "complementarity":
            c = {}
        else:
            raise ValueError(f"kind={kind!r} is not a scalar [mapping] kind")
        comps.append({"kind": kind, **c})
    return {"component": comps}


def domain_points(rho, fractions):
    """A point of dom rho: component i at fraction r_i of its domain (a 10-wide window if unbounded).

    Parameters
    ----------
    rho : SeparableMap
        The map.
    fractions : sequence of float
        r_i in [0, 1].

    Returns
    -------
    numpy.ndarray
    """
    import numpy as np

    z0 = []
    for g, r in zip(rho.graphs, fractions):
        lo, hi = g.domain()
        lo_f = lo if lo > -np.inf else -5.0
        hi_f = hi if hi < np.inf else lo_f + 10.0
        z0.append(lo_f + (hi_f - lo_f) * r)
    return np.array(z0)


def admissible_state(system, rho, u, rng_values) -> list[float]:
    """x with H x + E u(0) + F in dom rho, built directly (least norm): z0 in the domain, H x = z0 - E u(0) - F.

    Parameters
    ----------
    system : System
        The plant.
    rho : SeparableMap
        The map.
    u : PiecewiseAffine
        The input.
    rng_values : sequence of float
        Where in the domain (:func:`domain_points`).

    Returns
    -------
    list of float
    """
    import numpy as np

    H, E, F = system.num("H"), system.num("E"), system.num("F").reshape(-1)
    u0 = np.array([float(v) for v in u.right(0)])
    rhs = domain_points(rho, rng_values) - E @ u0 - F
    x, *_ = np.linalg.lstsq(H, rhs, rcond=None)
    return x.tolist()


@st.composite
def step_sizes(draw, *, choices=(Fraction(1, 100), Fraction(1, 200), Fraction(1, 500))):
    """Exact step lengths for campaigns.

    Parameters
    ----------
    choices : tuple of fractions.Fraction
        The steps to draw from.

    Returns
    -------
    hypothesis.strategies.SearchStrategy of fractions.Fraction
    """
    return draw(cached_sampled_from(tuple(choices)))
