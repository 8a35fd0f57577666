"""Hypothesis strategies for the paper's objects, built valid by construction (never filtered).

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

from hypothesis import strategies as st

from certificates import exact

from .systems import System, system_from_arrays

__all__ = ["ObserverProblem", "observer_problems", "infeasible_observer_problems"]


@dataclass(frozen=True)
class ObserverProblem:
    system: System
    P0: list[list[Fraction]]
    L0: list[list[Fraction]]
    K0: list[list[Fraction]]
    extended: bool


def _int_matrices(draw, rows: int, cols: int, lo: int = -3, hi: int = 3):
    return [[draw(st.integers(lo, hi)) for _ in range(cols)] for _ in range(rows)]


def _full_column_rank(draw, n: int, l_dim: int):
    """G = [I_l ; R] then rows permuted and mixed by a unimodular shear: rank l by construction."""
    r = _int_matrices(draw, n - l_dim, l_dim)
    g = [[Fraction(int(i == j)) for j in range(l_dim)] for i in range(l_dim)] + [[Fraction(x) for x in row] for row in r]
    perm = draw(st.permutations(list(range(n))))
    return [g[i] for i in perm]


def _spd(draw, n: int):
    m = exact.matrix(_int_matrices(draw, n, n))
    return m * m.transpose() + exact.identity(n) * exact.qq(Fraction(draw(st.integers(1, 4))))


@st.composite
def observer_problems(draw, *, min_dim: int = 1, max_dim: int = 4, extended: bool = False,
                      max_outputs: int = 2, max_multipliers: int = 2, max_scale_exponent: int = 0):
    """Observer problems with (30) feasible by construction (module docstring)."""
    if not 1 <= min_dim <= max_dim:
        raise ValueError(f"min_dim={min_dim}, max_dim={max_dim} must satisfy 1 <= min_dim <= max_dim")
    if max_outputs < 1 or max_multipliers < 1 or max_scale_exponent < 0:
        raise ValueError("max_outputs and max_multipliers must be >= 1, max_scale_exponent >= 0")
    n = draw(st.integers(min_dim, max_dim))
    l_dim = draw(st.integers(1, min(n, max_multipliers)))
    p = draw(st.integers(1, min(n, max_outputs)))
    p0 = _spd(draw, n)
    q0 = _spd(draw, n)
    s_up = _int_matrices(draw, n, n)
    s = exact.matrix([[Fraction(s_up[i][j] if i < j else (-s_up[j][i] if i > j else 0)) for j in range(n)]
                      for i in range(n)])
    half = exact.qq(Fraction(1, 2))
    a_l = p0.inv() * (s - q0 * half)
    c = exact.matrix(_int_matrices(draw, p, n))
    l0 = exact.matrix(_int_matrices(draw, n, p))
    k0 = exact.matrix(_int_matrices(draw, l_dim, p)) if extended else exact.zeros(l_dim, p)
    g = exact.matrix(_full_column_rank(draw, n, l_dim))
    a = a_l + l0 * c
    h = g.transpose() * p0 + k0 * c
    b = exact.matrix(_int_matrices(draw, n, 1))
    if max_scale_exponent:
        ks = [draw(st.integers(-max_scale_exponent, max_scale_exponent)) for _ in range(n)]
        t = exact.matrix([[Fraction(10) ** ks[i] if i == j else 0 for j in range(n)] for i in range(n)])
        ti = exact.matrix([[Fraction(10) ** -ks[i] if i == j else 0 for j in range(n)] for i in range(n)])
        a, g, h, c, b = t * a * ti, t * g, h * ti, c * ti, t * b
        p0, l0 = ti.transpose() * p0 * ti, t * l0
    rows = exact.rows_of
    system = system_from_arrays(rows(a), rows(g), rows(h), rows(c), B=rows(b), form="lure",
                                name=f"constructed n={n} l={l_dim} p={p}")
    return ObserverProblem(system=system, P0=rows(p0), L0=rows(l0), K0=rows(k0), extended=extended)


@st.composite
def infeasible_observer_problems(draw, *, min_dim: int = 2, max_dim: int = 4):
    """Basic-observer problems with H G not symmetric: no symmetric P has G^T P = H."""
    if not 2 <= min_dim <= max_dim:
        raise ValueError(f"min_dim={min_dim}, max_dim={max_dim} must satisfy 2 <= min_dim <= max_dim")
    n = draw(st.integers(min_dim, max_dim))
    l_dim = 2
    g = exact.matrix(_full_column_rank(draw, n, l_dim))
    p0 = _spd(draw, n)
    h = g.transpose() * p0
    # break the symmetry of H G by adding a multiple of a row orthogonal to nothing in particular:
    # H' = H + e_1 v^T with v^T G e_2 != 0 makes (H' G)_{12} - (H' G)_{21} = v^T G e_2 != 0.
    gt = exact.rows_of(g.transpose())
    v = [Fraction(x) for x in gt[1]]          # v = G e_2, so v^T G e_2 = |G e_2|^2 > 0
    hr = exact.rows_of(h)
    hr[0] = [x + y for x, y in zip(hr[0], v)]
    a = exact.matrix(_int_matrices(draw, n, n))
    c = exact.matrix(_int_matrices(draw, 1, n))
    system = system_from_arrays(exact.rows_of(a), exact.rows_of(g), hr, exact.rows_of(c), form="lure",
                                name=f"HG not symmetric n={n}")
    return system


def grid_observer_problem(n: int, *, l_dim: int = 1, p: int = 1, seed: int = 0, digits: int = 6):
    """A deterministic observer problem on a decimal grid, feasible by construction (benchmarks).

    A_L = -c I + E with E random on the 10^-digits grid and c large enough that
    Q0 = -(A_L^T P0 + P0 A_L) = 2 c P0 - (E^T P0 + P0 E) > 0 for the grid matrix
    P0 = I + F F^T / n; then A = A_L + L0 C, H = G^T P0.  Returns (system, P0, L0) exactly.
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
