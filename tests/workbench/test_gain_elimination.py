"""(30) with the observer gain eliminated (workbench.synthesis.lmi, "The gain eliminated"): the LMI in P alone is
feasible at exactly the rates the LMI in (P, L) is, and the explicit gain attains the margin the proof says.

Tolerances: the eigenvalue identities hold to LAPACK roundoff (about n eps ||M|| cond(C), below 1e-11 relative on
these small integer data), checked at 1e-8 relative; the rates are compared 2% either side of the full LMI's
largest rate, the room the bisection (24 halvings) and the feasibility threshold FEASIBLE_MARGIN = 1e-6 on the
margin t leave (the two problems normalize t differently, trace P against trace S^T P S, so near the largest
rate they cross the threshold at slightly different rates).
"""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from workbench.strategies.users_data import users_problem
from workbench.synthesis import certify, lmi


@st.composite
def injection_data(draw):
    n = draw(st.integers(2, 6))
    p = draw(st.integers(1, n - 1))
    ints = st.integers(-4, 4)
    C = np.array([[draw(ints) for _ in range(n)] for _ in range(p)], dtype=float)
    if np.linalg.matrix_rank(C) < p:
        C[:, :p] += np.eye(p) * 9              # full row rank
    M = np.array([[draw(ints) for _ in range(n)] for _ in range(n)], dtype=float)
    return (M + M.T) / 2, C


def _bases(C):
    vt = np.linalg.svd(C)[2]
    p = C.shape[0]
    return vt[p:].T, vt[:p].T


def _lam(X):
    return float(np.linalg.eigvalsh((X + X.T) / 2)[0])


@given(injection_data(), st.integers(0, 2**32 - 1))
def test_the_explicit_gain_attains_the_kernels_smallest_eigenvalue_and_no_gain_does_better(data, seed):
    M, C = data
    N, Rc = _bases(C)
    best = _lam(N.T @ M @ N)
    Z = lmi.output_injection(M, C, N, Rc)
    tol = 1e-8 * max(1.0, np.abs(M).max())
    assert abs(_lam(M + C.T @ Z.T + Z @ C) - best) <= tol
    other = np.random.default_rng(seed).normal(size=Z.shape) * 10 ** np.random.default_rng(seed).uniform(-2, 2)
    assert _lam(M + C.T @ other.T + other @ C) <= best + tol


def test_negative_control_an_injection_that_forgets_the_coupling_loses_the_margin():
    """Teeth: the check above rejects a Z without its -N M12 term (the coupling between ker C and range C^T)."""
    M = np.array([[2.0, 3.0], [3.0, 1.0]])
    C = np.array([[0.0, 1.0]])
    N, Rc = _bases(C)
    sigma = _lam(N.T @ M @ N)
    forgetful = (Rc @ ((sigma - Rc.T @ M @ Rc) / 2)) @ np.linalg.inv(C @ Rc)
    assert _lam(M + C.T @ lmi.output_injection(M, C, N, Rc).T + lmi.output_injection(M, C, N, Rc) @ C) == \
        pytest.approx(sigma)
    assert _lam(M + C.T @ forgetful.T + forgetful @ C) < sigma - 1


CASES = [(design, seed, dims) for design in ("observer-basic", "observer-extended") for seed in (1, 2)
         for dims in ((1, 1), (1, 2), (2, 2))]


def _feasible_rates_agree(s, extended):
    data = [s.num(k) for k in "AGHC"]
    at = lambda nu, elim: lmi.solve_observer_lmi(*data, extended=extended, rate=nu, eliminate_gain=elim)
    top = lmi.maximize_rate(lambda nu: lmi.solve_observer_lmi(*data, extended=extended, rate=nu, reuse=True,
                                                              eliminate_gain=False))
    assert top > 0
    below, above = at(0.98 * top, True), at(1.02 * top, True)
    assert below.formulation == "P alone, L explicit"
    assert below.margin > lmi.FEASIBLE_MARGIN, (top, below.margin)
    assert not above.margin > lmi.FEASIBLE_MARGIN, (top, above.margin)
    for nu, r in ((0.98 * top, below), (0.0, at(0.0, True))):   # and the candidate is one: (30) at its rate
        P, L, K = r.P, r.L, r.K
        Q = -((data[0] - L @ data[3]).T @ P + P @ (data[0] - L @ data[3]))
        assert _lam(P) > 0 and _lam(Q - 2 * nu * P) > 0
        assert np.abs(data[1].T @ P + K @ data[3] - data[2]).max() <= 1e-8 * np.abs(data[2]).max()


@pytest.mark.parametrize("design, seed, dims", CASES)
def test_the_lmi_in_p_alone_is_feasible_at_the_rates_the_full_lmi_is(design, seed, dims):
    s = users_problem(7, design=design, seed=seed, l_dim=dims[0], p=dims[1]).system
    _feasible_rates_agree(s, design == "observer-extended")


def test_negative_control_an_elimination_that_drops_the_rate_is_caught(monkeypatch):
    """Teeth: a P-alone problem that ignores the rate asked is feasible above the full LMI's largest rate, and the
    comparison above fails on it."""
    s = users_problem(7, design="observer-basic", seed=1, l_dim=1, p=2).system
    real = lmi._kernel_problem
    monkeypatch.setattr(lmi, "_kernel_problem",
                        lambda As, Gs, Hs, Cs, ext, rate, coords: real(As, Gs, Hs, Cs, ext, 0.0, coords))
    with pytest.raises(AssertionError):
        _feasible_rates_agree(s, False)


@settings(max_examples=6, deadline=None)
@given(st.sampled_from(["observer-basic", "observer-extended"]), st.integers(1, 10**6), st.integers(6, 12))
def test_certificates_through_the_lmi_in_p_alone_verify(design, seed, n):
    """Users' data: verified, through the LMI in P alone wherever range G and ker C are apart (C G invertible; 74 of
    78 users' cases at n = 6 to 12 in a probe), and through the LMI in (P, L) where they meet (no coordinates S)."""
    s = users_problem(n, design=design, seed=seed).system
    c = certify(s, design)
    assert c.status == "verified" and c.verdict.holds
    meets = np.linalg.matrix_rank(s.num("C") @ s.num("G")) < s.l
    assert c.provenance["formulation"] == ("P and L" if meets else "P alone, L explicit")


def test_where_the_elimination_does_not_apply_the_full_lmi_is_solved():
    """l > p (range G meets ker C), or SCS first (a first-order solver converges more slowly in non-orthogonal
    coordinates): the LMI in (P, L) as before."""
    s = users_problem(7, design="observer-extended", seed=1, l_dim=2, p=1).system
    data = [s.num(k) for k in "AGHC"]
    assert lmi.solve_observer_lmi(*data, extended=True).formulation == "P and L"
    s = users_problem(7, design="observer-extended", seed=1, l_dim=1, p=1).system
    data = [s.num(k) for k in "AGHC"]
    assert lmi.solve_observer_lmi(*data, extended=True, solvers=("SCS",)).formulation == "P and L"
    assert lmi.solve_observer_lmi(*data, extended=True).formulation == "P alone, L explicit"


def test_the_first_solve_from_loose_tolerance_states_on_is_loose_and_the_rescaled_one_is_not(monkeypatch):
    """LOOSE_TOLERANCE_STATES (lowered here to 8 to keep the test small): Clarabel at 1e-7 on the first solve of the
    LMI in P alone from that many states on; Clarabel's defaults below it, in the (P, L) form, and in the rescaled
    solve that follows a candidate that did not verify.  The loose first solve still gives a verified certificate."""
    seen = []
    real = lmi._solve
    monkeypatch.setattr(lmi, "_solve", lambda prob, solvers, defaults=None: seen.append(defaults) or
                        real(prob, solvers, defaults))
    monkeypatch.setattr(lmi, "LOOSE_TOLERANCE_STATES", 8)
    at = users_problem(8, design="observer-extended", seed=3).system
    first = lmi.solve_observer_lmi(*[at.num(k) for k in "AGHC"], extended=True)
    lmi.solve_observer_lmi(*[at.num(k) for k in "AGHC"], extended=True, like=first)
    below = users_problem(7, design="observer-extended", seed=3).system
    lmi.solve_observer_lmi(*[below.num(k) for k in "AGHC"], extended=True)
    meets = users_problem(8, design="observer-extended", seed=1, l_dim=2, p=1).system     # l > p: (P, L)
    lmi.solve_observer_lmi(*[meets.num(k) for k in "AGHC"], extended=True)
    assert seen == [lmi._FIRST_SOLVE_CLARABEL, None, None, None]
    assert certify(at, "observer-extended").verdict.holds
