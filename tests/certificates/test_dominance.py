"""The kernel's fast positive-definiteness proof (issue 12, verify at scale): a fixed-point Cholesky
factor, found by any means, and exact diagonal dominance of the residual (``exact.residual_dominates``).

What is tested: the check is sound whoever supplies the factor (adversarial factors, low precision,
matrices a hair from singular on either side), it is useful (it settles the matrices certificates
hold, so the characteristic polynomial is not computed), and every part of the check matters (each
named case below is accepted by a checker missing that part, though the matrix is not positive
definite).
"""
from fractions import Fraction as Fr

import pytest
import sympy
from hypothesis import find, given, settings, strategies as st
from sympy.polys.matrices import DomainMatrix

from certificates import exact

pytestmark = pytest.mark.kernel


def truly_pd(rows) -> bool:
    """sympy's own exact test (independent of the kernel's)."""
    return sympy.Matrix([[sympy.Rational(x.numerator, x.denominator) for x in map(Fr, r)] for r in rows]
                        ).is_positive_definite


@st.composite
def symmetric_near_boundary(draw):
    """B B^T + t v v^T + s I: smallest eigenvalue anywhere from clearly negative to 2^-60 either side
    of 0, entries with small denominators."""
    n = draw(st.integers(1, 4))
    b = [[draw(st.integers(-3, 3)) for _ in range(n)] for _ in range(n)]
    v = [draw(st.integers(-2, 2)) for _ in range(n)]
    t = Fr(draw(st.sampled_from([-1, 1])), draw(st.sampled_from([1, 2 ** 4, 2 ** 20, 2 ** 60])))
    s = Fr(draw(st.integers(-4, 4)), draw(st.sampled_from([1, 64, 2 ** 30])))
    return [[sum(Fr(b[i][k] * b[j][k]) for k in range(n)) + t * v[i] * v[j] + (s if i == j else 0)
             for j in range(n)] for i in range(n)]


@st.composite
def any_factor(draw, n):
    return [[draw(st.integers(-4, 4)) for _ in range(i)] + [draw(st.integers(0, 4))] for i in range(n)]


@given(symmetric_near_boundary(), st.data(), st.integers(-2, 8))
def test_residual_dominates_only_positive_definite_matrices_whatever_the_factor(rows, data, e):
    m = exact.matrix(rows)
    factor = data.draw(st.one_of(any_factor(len(rows)),
                                 st.just((exact.rounded_cholesky(m, bits=max(e, 0)) or (0, None))[1])))
    if factor is not None and exact.residual_dominates(m, e, factor):
        assert truly_pd(rows)


def test_negative_control_the_property_finds_a_checker_that_ignores_the_residual():
    def triangular_only(m, e, factor):          # what is left of the check without the residual
        return all(row[i] >= 1 for i, row in enumerate(factor))
    rows, factor = find(st.tuples(symmetric_near_boundary(), any_factor(2)).filter(lambda t: len(t[0]) == 2),
                        lambda t: triangular_only(exact.matrix(t[0]), 0, t[1]) and not truly_pd(t[0]),
                        settings=settings(database=None, max_examples=2000))
    assert not exact.residual_dominates(exact.matrix(rows), 0, factor)


@given(symmetric_near_boundary(), st.integers(0, 70))
def test_the_fast_proof_is_sound_at_every_precision(rows, bits):
    if exact.dominance_proves_positive_definite(exact.matrix(rows), bits):
        assert truly_pd(rows)


# Each case: not positive definite, yet accepted by a checker that leaves out one part of the proof.
MISSING_PART = {
    # floor(2 X) = L L^T exactly; only the "+ 1" (D X_ij is not an integer) tells X from L L^T / 2
    "the fractional part of D X_ij": ([[Fr(1, 2), Fr(3, 4)], [Fr(3, 4), 1]], 1, [[1], [1, 1]]),
    # a zero diagonal in L: L L^T is only semidefinite
    "L_ii >= 1": ([[0]], 2, [[0]]),
    # the residual's off-diagonal entries: X = [[1, 2], [2, 1]] with L = I
    "the off-diagonal residual": ([[1, 2], [2, 1]], 0, [[1], [0, 1]]),
    # a factor of the wrong size
    "one row per row of X": ([[1, 0], [0, -1]], 0, [[1]]),
    # a factor row longer than i + 1 hides an entry above the diagonal
    "L lower triangular": ([[1, 0], [0, -1]], 0, [[1, 5], [0, 1]]),
    # rows of [[3, 1], [0, 3]] - I are dominant, but the kernel's positive definite matrices are symmetric
    "X symmetric": ([[3, 1], [0, 3]], 0, [[1], [0, 1]]),
}


@pytest.mark.parametrize("part", sorted(MISSING_PART))
def test_every_part_of_the_check_matters(part):
    rows, e, factor = MISSING_PART[part]
    assert not (rows == [list(c) for c in zip(*rows)] and truly_pd(rows))
    assert not exact.residual_dominates(exact.matrix(rows), e, factor)
    assert not exact.is_positive_definite(exact.matrix(rows))


def test_dominance_may_hold_with_equality():
    # 1 x 1, X = L L^T: the residual is 0 >= (empty sum) 0
    assert exact.residual_dominates(exact.matrix([[1]]), 0, [[1]])
    # R = I, and each off-diagonal bound is |0| + 1 = 1 = R_ii
    assert exact.residual_dominates(exact.matrix([[5, 0], [0, 2]]), 0, [[2], [0, 1]])


def test_negative_scales_read_the_matrix_at_the_right_size():
    # X = 8 I: at D = 1/4, floor(D X) = 2 I, and L = I leaves R = I, dominant
    assert exact.residual_dominates(exact.matrix([[8, 0], [0, 8]]), -2, [[1], [0, 1]])
    # X = 3 I at D = 1/4: floor(3/4) = 0 < L_ii^2 = 1
    assert not exact.residual_dominates(exact.matrix([[3, 0], [0, 3]]), -2, [[1], [0, 1]])
    # X = 4 I at D = 1/4: floor(1) - 1 = 0 < 1, the off-diagonal bound (at D = 1/2 it would pass)
    assert not exact.residual_dominates(exact.matrix([[4, 0], [0, 4]]), -2, [[1], [0, 1]])
    assert exact.residual_dominates(exact.matrix([[4, 0], [0, 4]]), -1, [[1], [0, 1]])


def test_the_factorization_at_the_edge_of_its_precision():
    # [[5/4]] at bits = 1: e = 2, F = 5, sigma = isqrt(5) + 2 = 4, the pivot 1 gives L = 1, residual 4
    assert exact.rounded_cholesky(exact.matrix([[Fr(5, 4)]]), bits=1) == (2, [[1]])
    assert exact.dominance_proves_positive_definite(exact.matrix([[Fr(5, 4)]]), bits=1)
    # 9 I (3 x 3) at bits = 2: e = 1, F = 18 I, sigma = 3 (isqrt(18) + 2) = 18: the first pivot is 0
    nine = exact.matrix([[9, 0, 0], [0, 9, 0], [0, 0, 9]])
    assert exact.rounded_cholesky(nine, bits=2) is None
    assert not exact.dominance_proves_positive_definite(nine, bits=2)
    assert exact.dominance_proves_positive_definite(nine, bits=3)


USEFUL = {
    "identity 1x1": [[1]],
    "identity 3x3": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
    "large entries": [[10 ** 30, 1], [1, 10 ** 30]],
    "tiny entries": [[Fr(1, 10 ** 30), 0], [0, Fr(2, 10 ** 30)]],
    "hilbert 8 (condition 1.5e10)": [[Fr(1, i + j + 1) for j in range(8)] for i in range(8)],
    "near singular, 2^-40": [[1, 1], [1, 1 + Fr(1, 2 ** 40)]],
    "dense 30x30": [[Fr(60 if i == j else (i * j) % 7 - 3, 7) for j in range(30)] for i in range(30)],
}


@pytest.mark.parametrize("name", sorted(USEFUL))
def test_the_fast_proof_settles_well_conditioned_matrices(name):
    m = exact.matrix(USEFUL[name])
    found = exact.rounded_cholesky(m)
    assert found is not None and exact.residual_dominates(m, *found)
    assert exact.dominance_proves_positive_definite(m)


def test_beyond_its_precision_the_fast_proof_says_nothing_and_the_polynomial_decides():
    m = exact.matrix([[1, 1], [1, 1 + Fr(1, 2 ** 80)]])          # positive definite, condition 2^82
    assert not exact.dominance_proves_positive_definite(m)
    assert exact.is_positive_definite(m) and exact.is_positive_semidefinite(m)
    assert exact.dominance_proves_positive_definite(m, bits=100)


@pytest.mark.parametrize("rows", [[[0]], [[-1, 0], [0, 2]], [[1, 2], [2, 1]], [[1, 1], [1, 1]]])
def test_no_factor_is_found_for_a_matrix_that_is_not_positive_definite(rows):
    assert exact.rounded_cholesky(exact.matrix(rows)) is None


def test_certificate_sized_matrices_never_reach_the_characteristic_polynomial(monkeypatch):
    n = 60
    rows = [[Fr(4 * n if i == j else ((i + 1) * (j + 1)) % 11 - 5, 1000) for j in range(n)] for i in range(n)]
    rows = [[rows[max(i, j)][min(i, j)] for j in range(n)] for i in range(n)]
    m = exact.matrix(rows)

    def refuse(self):
        raise AssertionError("charpoly computed")
    monkeypatch.setattr(DomainMatrix, "charpoly", refuse)
    assert exact.is_positive_definite(m) and exact.is_positive_semidefinite(m)
    # control: a nonsingular matrix the fast tests leave open does reach it (singular ones go by their rank)
    monkeypatch.setattr(exact, "_fast_verdict", lambda m, strict, work: None)
    k = exact.SCHUR_MAX + 1          # smaller matrices are decided by exact elimination, before any of these tests
    with pytest.raises(AssertionError, match="charpoly computed"):
        exact.is_positive_semidefinite(exact.matrix([[2 if i == j else int(abs(i - j) == 1) for j in range(k)]
                                                     for i in range(k)]))
