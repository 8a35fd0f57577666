"""The synthesis loops' float pre-screen (workbench.synthesis.certificate.plainly_indefinite): whatever it flags is
not positive semidefinite, exactly (a rational vector with v^T X v < 0 is exhibited), and a screened candidate
is never reported without the kernel's verdict.

Tolerance: none on the exact side; the screen's threshold (-1e-9 relative) is the function's own, checked against
matrices whose exact smallest eigenvalue is 0 (rank-deficient Gram matrices), which roundoff puts at about
n eps ||X|| = 1e-15 relative, on either side of 0.
"""
from fractions import Fraction

import numpy as np
from hypothesis import event, given, strategies as st

from certificates import exact
from workbench.model.numbers import float_view
from workbench.strategies.users_data import users_problem
from workbench.synthesis import certificate, certify, observer


def _exact_quadratic_form(x, v):
    rows = exact.rows_of(x)
    return sum(v[i] * rows[i][j] * v[j] for i in range(len(v)) for j in range(len(v)))


@st.composite
def symmetric_rationals(draw):
    n = draw(st.integers(1, 6))
    k = draw(st.integers(1, n))
    ints = st.integers(-9, 9)
    F = [[Fraction(draw(ints), draw(st.integers(1, 7))) for _ in range(k)] for _ in range(n)]
    shift = Fraction(draw(st.integers(-3, 3)), draw(st.integers(1, 50)))
    rows = [[sum(F[i][r] * F[j][r] for r in range(k)) + (shift if i == j else 0) for j in range(n)]
            for i in range(n)]
    return exact.matrix(rows)


@given(symmetric_rationals())
def test_what_the_screen_flags_has_a_rational_direction_of_negative_curvature(x):
    if not certificate.plainly_indefinite(x):
        event("not flagged")
        return
    event("flagged")
    w, vecs = np.linalg.eigh(float_view(x))
    v = [Fraction(c).limit_denominator(10**12) for c in vecs[:, 0]]
    assert _exact_quadratic_form(x, v) < 0


@given(st.integers(2, 8), st.integers(1, 3), st.integers(0, 2**32 - 1))
def test_the_screen_passes_singular_gram_matrices(n, k, seed):
    """Exactly PSD with smallest eigenvalue exactly 0 (rank k < n): roundoff must not flag them."""
    rng = np.random.default_rng(seed)
    F = [[Fraction(int(a), int(b)) for a, b in zip(r, q)]
         for r, q in zip(rng.integers(-9, 10, (n, k)), rng.integers(1, 8, (n, k)))]
    x = exact.matrix([[sum(F[i][r] * F[j][r] for r in range(k)) for j in range(n)] for i in range(n)])
    assert not certificate.plainly_indefinite(x)


def test_negative_control_a_screen_without_its_margin_would_flag_psd_matrices():
    """Teeth for the test above: roundoff puts an exactly singular Gram matrix's smallest eigenvalue below 0, so a
    screen with its threshold at 0 instead of -1e-9 relative would flag it."""
    x = exact.matrix([[Fraction(1, 3) * i * j for j in range(1, 7)] for i in range(1, 7)])
    ev = np.linalg.eigvalsh(float_view(x))
    assert ev[0] < 0 < ev[-1]
    assert not certificate.plainly_indefinite(x)


def test_the_screen_flags_what_is_plainly_indefinite():
    """The other side: the screen is not a constant False (a P or Q with eigenvalue -1e-6 relative is flagged, in
    any argument position)."""
    good = exact.matrix([[1, 0], [0, 1]])
    bad = exact.matrix([[1, 0], [0, Fraction(-1, 10**6)]])
    assert certificate.plainly_indefinite(bad)
    assert certificate.plainly_indefinite(good, bad) and not certificate.plainly_indefinite(good, good)


def test_a_screened_candidate_is_reported_with_the_kernels_verdict(monkeypatch):
    """Every candidate screened out (forced): certify reports the last one unverified, judged by the kernel, never
    with verdict None; and it does not say verified."""
    s = users_problem(6, design="observer-basic", seed=1).system
    monkeypatch.setattr(observer, "plainly_indefinite", lambda *mats: True)
    c = certify(s, "observer-basic")
    assert c.status == "unverified"
    assert c.verdict is not None


def test_without_the_screen_the_same_system_verifies():
    """The control of the test above: the forced screen, not the system, made it unverified."""
    c = certify(users_problem(6, design="observer-basic", seed=1).system, "observer-basic")
    assert c.status == "verified" and c.verdict.holds
