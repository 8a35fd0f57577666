"""The pivoting LCP solvers (workbench.simulation.lcp): Murty and Lemke agree with the enumeration of active
sets where both run (a property test), Lemke solves degenerate positive semidefinite problems, an infeasible
problem is reported, and the loops use the pivoting solver above ENUMERATION_MAX components (64 states and 48
contacts: the compiled and the reference loop agree, and with Siconos when it is installed)."""
import itertools
from fractions import Fraction as F

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from workbench.errors import StepError
from workbench.model.mappings import SeparableMap, sign
from workbench.model.signals import constant
from workbench.model.systems import system_from_arrays
from workbench.simulation import simulate
from workbench.simulation.lcp import lcp_residual, lemke, murty, solve_lcp
from workbench.simulation.trajectory import ENUMERATION_MAX
from workbench.strategies import many_contact_lcs

TOL = 1e-12


def _enumerated(M, q):
    """All solutions of LCP(q, M) by trying every active set (the definition)."""
    out = []
    m = len(q)
    for S in itertools.product([False, True], repeat=m):
        S = np.array(S, bool)
        lam = np.zeros(m)
        if S.any():
            sub = M[np.ix_(S, S)]
            if abs(np.linalg.det(sub)) < 1e-12:
                continue
            lam[S] = np.linalg.solve(sub, -q[S])
        z = q + M @ lam
        if np.all(lam >= -1e-10) and np.all(z >= -1e-10):
            out.append(lam)
    return out


@st.composite
def p_matrix_lcps(draw):
    m = draw(st.integers(1, 7))
    seed = draw(st.integers(0, 2 ** 32 - 1))
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(m, m))
    K = rng.normal(size=(m, m))
    M = X @ X.T / m + 0.05 * np.eye(m) + (K - K.T)         # M + M^T > 0: a P-matrix, one solution
    q = rng.normal(size=m) * draw(st.sampled_from([1e-3, 1.0, 1e3]))
    start = np.array([draw(st.booleans()) for _ in range(m)], bool)
    return M, q, start


@settings(max_examples=60, deadline=None)
@given(p_matrix_lcps())
def test_pivoting_agrees_with_enumeration(problem):
    M, q, start = problem
    (expected,) = _enumerated(M, q)
    tol = TOL * (1 + np.max(np.abs(q)))
    lam = np.zeros(len(q))
    assert solve_lcp(M, q, start.copy(), lam, tol) == 0
    scale = 1 + np.max(np.abs(expected))
    assert np.max(np.abs(lam - expected)) <= 1e-9 * scale
    lam_l = np.zeros(len(q))
    assert lemke(M, q, lam_l, 1000) >= 0 and np.max(np.abs(lam_l - expected)) <= 1e-8 * scale
    lam_m = np.zeros(len(q))
    assert murty(M, q, start.copy(), lam_m, tol, 2000) >= 0 and np.max(np.abs(lam_m - expected)) <= 1e-9 * scale


def test_lemke_on_a_degenerate_positive_semidefinite_problem():
    """M = G^T G with G of rank 1 (three contacts on one direction: non-unique multipliers, unique z)."""
    g = np.array([[1.0, 1.0, 1.0]])
    M = g.T @ g
    q = np.array([-1.0, -2.0, 0.5])
    lam = np.zeros(3)
    assert solve_lcp(M, q, np.zeros(3, bool), lam, 1e-12) == 0
    z = q + M @ lam
    assert lcp_residual(M, q, lam) <= 1e-12 and abs(z[1]) <= 1e-12 and np.all(lam >= 0)


def test_an_infeasible_problem_is_reported():
    """Negative control: z = -1 - lam < 0 for every lam >= 0."""
    lam = np.zeros(1)
    assert lemke(np.array([[-1.0]]), np.array([-1.0]), lam, 100) == -1
    assert solve_lcp(np.array([[-1.0]]), np.array([-1.0]), np.zeros(1, bool), lam, 1e-12) == 1


def test_the_residual_sees_a_wrong_answer():
    """Negative control of the acceptance test: a perturbed solution is rejected."""
    M, q = np.array([[2.0, 0.0], [0.0, 1.0]]), np.array([-2.0, 1.0])
    assert lcp_residual(M, q, np.array([1.0, 0.0])) == 0.0
    assert lcp_residual(M, q, np.array([1.0 + 1e-6, 0.0])) > 1e-7


def test_many_contacts_fast_and_reference_agree_and_use_pivoting():
    s, x0, u = many_contact_lcs()
    assert s.l > ENUMERATION_MAX
    fast = simulate(s, u, F(1, 5), F(1, 1000), x0=x0, engine="fast")
    ref = simulate(s, u, F(1, 5), F(1, 1000), x0=x0, engine="reference")
    active = np.sum(fast.p < 0, axis=1)
    assert active.max() >= 5 and len(set(active.tolist())) > 3        # contacts open and close
    assert np.max(np.abs(fast.x - ref.x)) <= 1e-11 * (1 + np.max(np.abs(ref.x)))


def test_many_components_without_a_pivoting_solver_are_refused():
    """12 relay components: no pivoting solver (not complementarity) and 2^12 pieces: a clear StepError."""
    n = 12
    eye = np.eye(n).tolist()
    s = system_from_arrays((-np.eye(n)).tolist(), eye, eye, [[1] + [0] * (n - 1)], B=[[1]] * n, form="lure")
    rho = SeparableMap(tuple(sign() for _ in range(n)))
    for engine in ("fast", "reference"):
        with pytest.raises(StepError, match="more than 10 components"):
            simulate(s, constant([1]), F(1, 10), F(1, 100), x0=[F(1, 2)] * n, rho=rho, engine=engine)


def test_48_pairs_agree_with_siconos():
    from workbench.crosscheck import siconos_bridge
    if not siconos_bridge.available():
        pytest.skip("the 48-pair cross-check runs Siconos 4.4, i.e. Debian's python3-siconos imported by "
                    f"/usr/bin/python3 (.ci/run installs it when it can): {siconos_bridge.why_unavailable()}")
    s, x0, u = many_contact_lcs()
    h, T = F(1, 1000), 1
    ours = simulate(s, u, T, h, x0=x0)
    res = siconos_bridge.run_lcs(s.num("A"), s.num("B"), s.num("G"), s.num("H"), s.num("E"), s.num("F"),
                                 [float(v) for v in x0], u, h=h, t_end=T)
    theirs = np.array(res["x"])
    mine = ours.x[~ours.post_jump]
    assert mine.shape == theirs.shape
    assert np.max(np.abs(mine - theirs)) <= 1e-8 * np.max(np.abs(theirs))
