"""Problems that look like users' data: dense integer structure, a storage P0 with a chosen condition number,
skew parts, several multipliers and outputs, E and F present, and A written to a few decimals.

The project's earlier benchmark cases (:func:`~workbench.strategies.grid_observer_problem`: A = -c I + small
noise, l = p = 2) are kind to the solvers; a user's plant is not.  The recipe here (issue 21) is the one a
user's data was measured with: for integer matrices R, R2 with entries in [-2, 2], an integer skew S and
dense integer G (n x l), C (p x n), L0 (n x p), K0 (l x p), B (n x m), E (l x m), M0 (m x n),

    P0 = R R^T + c I        (c > 0 chosen so that cond(P0) is about ``cond``; c a short decimal),
    Q0 = R2 R2^T + q I      (q >= 1, raised when needed to absorb the rounding of A, below),
    A_s = P0^-1 (-Q0/2 + S),     so that   A_s^T P0 + P0 A_s = -Q0 < 0,

and, per design (every one has the exact witness that proves it feasible *before* A is rounded):

* ``observer-basic``:    A = A_s + L0 C,            H = G^T P0               (K0 = 0);
* ``observer-extended``: A = A_s + L0 C,            H = G^T P0 + K0 C;
* either observer with ``measured_input=True``: the set-valued map's input is measured, C = [H; C2] (H = G^T P0,
  K0 = 0, C2 integer, p >= l), A = A_s + L0 C: the class of the zero-dynamics construction
  (:mod:`workbench.synthesis.zero_dynamics`; for p = l the witness forces the zero dynamics of (A, G, C) to be
  Hurwitz, so that construction applies to every such problem);
* ``state-feedback``:    A = A_s - B M0,            H = G^T P0 - E M0        (Theorem 6 with P0, M0);
* ``closed-loop``:       A = A_s + B C (m = p),     H = G^T P0, E = 0 (written out): the observer (L0 = B,
  K0 = 0) and the feedback M0 = -C both leave (A_s, G, G^T P0), so both triples are strictly passive with P0 and
  the separation route of Theorems 7-9 applies (it needs E = 0; with E != 0 only the direct route, Theorem 6 on
  (55), is left, and no recipe of this kind guarantees that its storage exists).

A is computed in floats and written to ``digits`` decimals: A_r = A + dA with |dA_ij| <= 10^-digits (half a
unit of rounding plus the float error of the solve, which is far below the other half: relative 1e-12 at
cond(P0) = 1e4).  **The witness survives the rounding**: the Lyapunov matrix of the rounded plant with the
same gains is Q0 - (dA^T P0 + P0 dA), and ||dA^T P0 + P0 dA||_2 <= 2 ||P0||_2 ||dA||_F <= 2 ||P0||_2 n 10^-digits,
so q >= 2 ||P0||_2 n 10^-digits + 1 keeps lambda_min(Q_r) >= 1 > 0 (||P0||_2 computed in floats and doubled:
float error in an eigenvalue of a matrix of integers and a short decimal is far below that factor).
G^T P0 = H - K0 C (or H + E M0) is untouched by the rounding, exactly.  So every problem is feasible for its
design, whatever the solver makes of it; :func:`users_witness_holds` lets a test check that claim exactly.

B, E, F, x0 are present in every design (E = 0 for the closed loop): for the observers they are the plant's
input path.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

from certificates import exact

from ..model.systems import System, system_from_arrays

__all__ = ["UsersCase", "users_problem", "users_problems", "users_witness_holds", "USERS_DESIGNS"]

USERS_DESIGNS = ("observer-basic", "observer-extended", "state-feedback", "closed-loop")


@dataclass
class UsersCase:
    """A users'-data problem: the system, the witness it was built from (exact), and what it was asked to be."""
    system: System
    design: str
    witness: dict = field(default_factory=dict)    # P0, and L0, K0 or M0 (DomainMatrix)
    cond: float = 0.0                              # cond(P0) measured (floats)
    asked: dict = field(default_factory=dict)


def _decimal(x: float, digits: int) -> Fraction:
    return Fraction(round(x * 10 ** digits), 10 ** digits)


def users_problem(n: int, *, design: str = "observer-basic", l_dim: int | None = None, p: int | None = None,
                  m: int = 2, cond: float = 300.0, digits: int = 6, seed: int = 0,
                  measured_input: bool = False) -> UsersCase:
    """A feasible problem for ``design`` built by the module's recipe.

    Parameters
    ----------
    n : int
        States (>= 2).
    design : str
        One of :data:`USERS_DESIGNS`.
    l_dim, p : int, optional
        Multipliers and outputs (default max(2, n // 10)); 1 <= l_dim <= n, 1 <= p <= n.
    m : int
        Inputs (the closed-loop design uses m = p).
    cond : float
        The condition number asked of P0 (>= 2; capped at what R R^T allows).
    digits : int
        Decimals A is written to (the other data are exact integers or short decimals).
    seed : int
        numpy's seed.
    measured_input : bool
        Observers only: the map's input H x is among the outputs, C = [H; C2] (module docstring); needs p >= l.

    Returns
    -------
    UsersCase
    """
    import numpy as np

    if design not in USERS_DESIGNS:
        raise ValueError(f"design={design!r} must be one of {', '.join(USERS_DESIGNS)}")
    if n < 2 or digits < 1 or cond < 2:
        raise ValueError("users_problem needs n >= 2, digits >= 1 and cond >= 2")
    l_dim = max(2, n // 10) if l_dim is None else l_dim
    p = max(2, n // 10) if p is None else p
    if not (1 <= l_dim <= n and 1 <= p <= n and m >= 1):
        raise ValueError(f"users_problem needs 1 <= l_dim, p <= n and m >= 1 (got l={l_dim}, p={p}, m={m})")
    if measured_input and (not design.startswith("observer") or p < l_dim):
        raise ValueError("measured_input needs an observer design and p >= l_dim")
    if design == "closed-loop":
        m = p
    rng = np.random.default_rng(seed)
    ints = lambda r, c: rng.integers(-2, 3, size=(r, c))
    R, R2 = ints(n, n), ints(n, n)
    upper = np.triu(ints(n, n), 1)
    S = upper - upper.T
    G = ints(n, l_dim)
    while np.linalg.matrix_rank(G) < l_dim:       # full column rank (G^T P = H then pins P on range G)
        G = ints(n, l_dim)
    C, L0, K0 = ints(p, n), ints(n, p), ints(l_dim, p)
    B, E, M0 = ints(n, m), ints(l_dim, m), ints(m, n)

    rr = (R @ R.T).astype(float)
    ev = np.linalg.eigvalsh(rr)
    lo, hi = max(ev[0], 0.0), ev[-1]
    c = max(_decimal(max((hi - cond * lo) / (cond - 1), 1e-3 * max(hi, 1.0)), 3), Fraction(1, 1000))
    p0_norm = 2 * (hi + float(c))                 # >= ||P0||_2, doubled (module docstring)
    q = Fraction(int(np.ceil(2 * p0_norm * n / 10 ** digits)) + 1)
    P0 = exact.matrix((R @ R.T).tolist()) + exact.identity(n) * exact.qq(c)
    q0 = (R2 @ R2.T).astype(float) + float(q) * np.eye(n)
    A_s = np.linalg.solve(rr + float(c) * np.eye(n), S - q0 / 2)

    gtp = exact.matrix(G.T.tolist()) * P0
    mat = lambda x: exact.matrix(np.asarray(x).tolist())
    witness = {"P0": P0}
    c_rows = C.tolist()
    if measured_input:                        # C = [H; C2]: the first l outputs are the map's input
        C = np.vstack([np.array([[float(x) for x in r] for r in exact.rows_of(gtp)]), C[:p - l_dim]])
        c_rows = exact.rows_of(gtp) + C[l_dim:].astype(int).tolist()
        K0 = np.zeros_like(K0)
    if design == "observer-basic":
        A, H = A_s + L0 @ C, gtp
        witness.update(L0=mat(L0), K0=exact.zeros(l_dim, p))
    elif design == "observer-extended":
        A, H = A_s + L0 @ C, (gtp if measured_input else gtp + mat(K0 @ C))
        witness.update(L0=mat(L0), K0=mat(K0))
    elif design == "state-feedback":
        A, H = A_s - B @ M0, gtp - mat(E @ M0)
        witness.update(M0=mat(M0))
    else:
        E = np.zeros_like(E)
        A, H = A_s + B @ C, gtp
        witness.update(L0=mat(B), K0=exact.zeros(l_dim, p), M0=mat(-C))
    a_rows = [[_decimal(x, digits) for x in row] for row in A.tolist()]
    F = [_decimal(v, 3) for v in rng.uniform(0.05, 0.15, size=l_dim)]
    x0 = [_decimal(v, 3) for v in rng.uniform(-1, 1, size=n)]
    system = system_from_arrays(a_rows, G.tolist(), exact.rows_of(H), c_rows, B=B.tolist(), E=E.tolist(),
                                F=F, form="lure", x0=x0, xhat0=[0] * n,
                                name=f"users' data {design} n={n} l={l_dim} p={p} cond={cond:g} "
                                     f"digits={digits} seed={seed}" + (" measured input" if measured_input else ""))
    measured = float((hi + float(c)) / (lo + float(c)))
    return UsersCase(system, design, witness, measured,
                     {"n": n, "l": l_dim, "p": p, "m": m, "cond": cond, "digits": digits, "seed": seed,
                      "measured_input": measured_input})


def users_witness_holds(case: UsersCase) -> bool:
    """Exactly (kernel arithmetic): does the construction's witness still prove the design after the rounding?

    For the observers (A - L0 C, G, H - K0 C) and for the feedback (A + B M0, G, H + E M0) must be strictly
    passive with P0: P0 > 0, the Lyapunov matrix > 0 and G^T P0 = the output matrix.

    Parameters
    ----------
    case : UsersCase

    Returns
    -------
    bool
    """
    from certificates.checks import lyapunov_q

    s, w = case.system, case.witness
    P0 = w["P0"]
    triples = []
    if "L0" in w:
        triples.append((s.A - w["L0"] * s.C, s.H - w["K0"] * s.C))
    if "M0" in w:
        triples.append((s.A + s.B * w["M0"], s.H + s.E * w["M0"]))
    return exact.is_positive_definite(P0) and all(
        exact.is_positive_definite(lyapunov_q(a, P0)) and exact.equal(s.G.transpose() * P0, h) for a, h in triples)


def users_problems(*, design: str = "observer-basic", min_dim: int = 4, max_dim: int = 12,
                   min_cond: float = 10.0, max_cond: float = 1e4, min_digits: int = 3, max_digits: int = 8,
                   measured_input: bool = False):
    """Hypothesis strategy: :func:`users_problem` over n, l and p in 2..max(2, n // 8), cond(P0) log-uniform in
    [min_cond, max_cond], digits and seed.

    Parameters
    ----------
    design : str
        One of :data:`USERS_DESIGNS`.
    min_dim, max_dim : int
        Bounds on n (>= 2).
    min_cond, max_cond : float
        Bounds on cond(P0).
    min_digits, max_digits : int
        Bounds on the decimals of A.
    measured_input : bool
        Observers only: C = [H; C2] (:func:`users_problem`), with p drawn in l..max(2, n // 8).

    Returns
    -------
    hypothesis.strategies.SearchStrategy
        Of :class:`UsersCase`.
    """
    from hypothesis import strategies as st

    if not (2 <= min_dim <= max_dim and 2 <= min_cond <= max_cond and 1 <= min_digits <= max_digits):
        raise ValueError("users_problems needs 2 <= min_dim <= max_dim, 2 <= min_cond <= max_cond and "
                         "1 <= min_digits <= max_digits")

    @st.composite
    def draw(draw):
        n = draw(st.integers(min_dim, max_dim))
        top = max(2, n // 8)
        l_dim = draw(st.integers(2, top))
        p = draw(st.integers(l_dim if measured_input else 2, top))
        log_cond = draw(st.floats(float(np.log10(min_cond)), float(np.log10(max_cond))))
        return users_problem(n, design=design, l_dim=min(l_dim, n), p=min(p, n), cond=10 ** log_cond,
                             digits=draw(st.integers(min_digits, max_digits)), seed=draw(st.integers(0, 2 ** 31)),
                             measured_input=measured_input)

    import numpy as np
    return draw()
