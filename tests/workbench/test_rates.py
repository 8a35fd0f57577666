"""Sharp rates (issue 10.3): the P-norm rate nu a certificate states is proved exactly (Q - 2 nu P >= 0, the kernel's
claim), is never below lambda_min(Q) / (2 lambda_max(P)), and is within 1e-3 of the sharp value
lambda_min(P^-1 Q) / 2 (the generalized eigenvalue; the proposer shrinks its float guess by at most 1e-3 before the
exact check)."""
from fractions import Fraction

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, strategies as st

from certificates import exact
from workbench.synthesis import certify, margins_of
from workbench import load_system
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _spd(draw, n):
    m = np.array([[draw(st.integers(-5, 5)) for _ in range(n)] for _ in range(n)])
    return m @ m.T + draw(st.integers(1, 4)) * np.eye(n, dtype=int)


@st.composite
def pairs(draw):
    n = draw(st.integers(1, 4))
    p, q = _spd(draw, n), _spd(draw, n)
    scale = draw(st.sampled_from([1, 10, 100]))          # badly scaled P: the crude bound is far from sharp
    d = np.diag([scale] + [1] * (n - 1))
    return d @ p @ d, q


def _sharp(p, q) -> float:
    return 0.5 * float(scipy.linalg.eigh(q.astype(float), p.astype(float), eigvals_only=True)[0])


def _crude(p, q) -> float:
    return float(np.linalg.eigvalsh(q.astype(float))[0] / (2 * np.linalg.eigvalsh(p.astype(float))[-1]))


def _check_rate(nu: Fraction, p, q) -> None:
    P, Q = exact.matrix(p.tolist()), exact.matrix(q.tolist())
    assert exact.is_positive_semidefinite(Q - P * exact.qq(2 * nu))          # what the kernel proves
    assert float(nu) >= _crude(p, q) * (1 - 1e-9)
    assert float(nu) >= _sharp(p, q) * (1 - 1e-3)


@given(pairs())
def test_margins_state_a_sharp_exact_rate(pq):
    p, q = pq
    nu = margins_of(exact.matrix(p.tolist()), exact.matrix(q.tolist()))["decay_rate_lower"]
    _check_rate(nu, p, q)


def test_negative_control_the_crude_rate_is_not_sharp():
    """Teeth: with P = diag(100, 1), Q = diag(200, 2) the sharp rate is 1 and the crude one 1/100; a proposer that
    stopped at the crude bound fails the check above."""
    p, q = np.diag([100, 1]), np.diag([200, 2])
    with pytest.raises(AssertionError):
        _check_rate(Fraction(1, 100), p, q)
    _check_rate(margins_of(exact.matrix(p.tolist()), exact.matrix(q.tolist()))["decay_rate_lower"], p, q)


@pytest.mark.parametrize("design, storage, dissipation", [
    ("observer-basic", "P", "Q"), ("observer-extended", "P", "Q"), ("state-feedback", "Px", "Qx"),
    ("closed-loop", "Pcl", "Qcl")])
def test_every_design_states_a_sharp_rate_on_section6(design, storage, dissipation):
    cert = certify(load_system(EXAMPLES / "section6.toml"), design)
    assert cert.verified, cert.status
    p, q = (np.array([[Fraction(x) for x in row] for row in exact.rows_of(cert.witness[k])]) for k in
            (storage, dissipation))
    _check_rate(cert.margins["decay_rate_lower"], p, q)


@pytest.mark.parametrize("design", ["observer-basic", "state-feedback", "closed-loop"])
def test_maximize_rate_is_at_least_the_default(design):
    system = load_system(EXAMPLES / "section6.toml")
    default, best = certify(system, design), certify(system, design, maximize_rate=True)
    assert best.verified and best.margins["decay_rate_lower"] >= default.margins["decay_rate_lower"] * Fraction(99, 100)


def test_maximize_rate_is_never_below_the_default():
    """--maximize-rate certifies at a margin below the sup of its search and could land under the default solve
    (Section 6: 0.0999766 against 0.0999999); certify keeps the larger proved rate (issue 22)."""
    from workbench import certify
    s6 = Path(__file__).resolve().parents[2] / "examples" / "section6.toml"
    base = certify(s6, "observer-basic")
    best = certify(s6, "observer-basic", maximize_rate=True)
    assert best.verified and best.decay_rate >= base.decay_rate


@pytest.mark.parametrize("design", ["observer-basic", "state-feedback"])
def test_the_rate_search_reuses_one_compiled_problem_per_plant_with_fresh_answers(design):
    """maximize_rate's solves (``reuse=True``) keep one compiled problem per plant with the rate a Parameter:
    calls interleaved over two plants and several rates give exactly what a freshly built problem gives (the
    controls: the plants' margins differ and so do a plant's margins at two rates, so a problem kept for the
    wrong plant or at a stale rate would show)."""
    from workbench.strategies.users_data import users_problem
    from workbench.synthesis import lmi

    plants = [users_problem(6, design=design, seed=k).system for k in (1, 2)]

    def solve(s, rate):
        if design == "state-feedback":
            r = lmi.solve_state_feedback_lmi(*(s.num(k) for k in ("A", "B", "G", "H", "effective_E")), rate=rate,
                                             reuse=True)
            return r.margin, None if r.X is None else r.X.tobytes()
        r = lmi.solve_observer_lmi(*(s.num(k) for k in "AGHC"), extended=False, rate=rate, reuse=True)
        return r.margin, None if r.P is None else r.P.tobytes()

    def margins(i, fresh):
        out = []
        for rate in (0.0, 0.05):
            if fresh:
                lmi._STEP_CACHE.__dict__.clear()
            out.append(solve(plants[i], rate))
        return out

    fresh = [margins(0, True), margins(1, True)]
    lmi._STEP_CACHE.__dict__.clear()
    assert [margins(0, False), margins(1, False), margins(0, False)] == [fresh[0], fresh[1], fresh[0]]
    assert fresh[0] != fresh[1] and fresh[0][0] != fresh[0][1]
    assert all(np.isfinite(m) for m, _ in fresh[0] + fresh[1])


def _holds(margins: dict, p, q) -> bool:
    """Every margin stated holds exactly (the kernel's claims, certificates.checks)."""
    P, Q = exact.matrix(p.tolist()), exact.matrix(q.tolist())
    eye = exact.identity(P.shape[0])
    tests = {"lambda_min_P_lower": lambda v: v > 0 and exact.is_positive_semidefinite(P - eye * exact.qq(v)),
             "lambda_max_P_upper": lambda v: exact.is_positive_semidefinite(eye * exact.qq(v) - P),
             "lambda_min_Q_lower": lambda v: v > 0 and exact.is_positive_semidefinite(Q - eye * exact.qq(v)),
             "decay_rate_lower": lambda v: v > 0 and exact.is_positive_semidefinite(Q - P * exact.qq(2 * v))}
    return all(tests[k](v) for k, v in margins.items())


@given(pairs())
def test_untested_margins_that_hold_are_the_proved_ones(pq):
    """margins_of(proved=False) proposes each search's first candidate: where they all hold they are what the
    tested search returns, so a certificate the kernel verifies with them states the proved margins."""
    p, q = pq
    P, Q = exact.matrix(p.tolist()), exact.matrix(q.tolist())
    untested = margins_of(P, Q, proved=False)
    if _holds(untested, p, q):
        assert untested == margins_of(P, Q)


def test_an_untested_candidate_can_be_false():
    """The case the kernel's check (and theorems.instances.observer_certificate's second judgement) is for:
    lambda_min(P) = 1/3 - 10^-14 makes 1/3, the simple rational within 1e-12 of the float eigenvalue, the first
    candidate, and it is above lambda_min(P)."""
    a = Fraction(1, 3) - Fraction(1, 10 ** 14)
    p = np.array([[a, 0], [0, Fraction(2)]], dtype=object)
    P = exact.matrix(p.tolist())
    untested, proved = margins_of(P, P, proved=False), margins_of(P, P)
    assert untested["lambda_min_P_lower"] == Fraction(1, 3) and not _holds(untested, p, p)
    assert proved["lambda_min_P_lower"] <= a and _holds(proved, p, p)
