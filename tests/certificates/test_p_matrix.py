"""The exact P-matrix test (Theorem 9's well-posedness hypothesis): its polynomial path (strongly connected
blocks, positive definite symmetric parts) and its exponential path agree with brute-force principal minors."""
from fractions import Fraction as F

import pytest
from hypothesis import assume, given, settings, strategies as st

from certificates import exact
from certificates.errors import LimitError

pytestmark = [pytest.mark.kernel, pytest.mark.theorem9]


@st.composite
def p_matrices(draw, max_n=6):
    """P-matrices by construction: positive diagonal, strictly diagonally dominant rows."""
    n = draw(st.integers(1, max_n))
    off = [[draw(st.integers(-3, 3)) if i != j else 0 for j in range(n)] for i in range(n)]
    return exact.matrix([[off[i][j] if i != j else sum(abs(v) for v in off[i]) + draw(st.integers(1, 3))
                          for j in range(n)] for i in range(n)])


@st.composite
def non_p_matrices(draw, max_n=6):
    """Not P by construction: a 2 x 2 principal minor (rows/columns i, j) is made negative."""
    n = draw(st.integers(2, max_n))
    rows = [[F(draw(st.integers(-3, 3))) for _ in range(n)] for _ in range(n)]
    i, j = draw(st.sampled_from([(a, b) for a in range(n) for b in range(n) if a < b]))
    rows[i][i], rows[j][j] = F(1), F(1)
    rows[i][j], rows[j][i] = F(2), F(draw(st.integers(1, 3)))       # minor = 1 - 2 c < 0
    return exact.matrix(rows)


@given(p_matrices())
def test_p_matrices_by_construction_are_accepted(m):
    assert exact.is_p_matrix(m)


@given(non_p_matrices())
def test_non_p_matrices_are_rejected(m):
    assert not exact.is_p_matrix(m)


@settings(max_examples=200)
@given(st.integers(1, 7).flatmap(lambda n: st.lists(st.lists(st.integers(-3, 3), min_size=n, max_size=n),
                                                   min_size=n, max_size=n)), st.integers(0, 6),
       st.booleans())
def test_p_matrix_test_agrees_with_principal_minors(rows, shift, sparse):
    """Random matrices, dense or with a zero pattern that splits them into blocks (sparse)."""
    n = len(rows)
    m = [[rows[i][j] + (shift if i == j else 0) for j in range(n)] for i in range(n)]
    if sparse:
        m = [[m[i][j] if (i <= j or (i + j) % 3 == 0) else 0 for j in range(n)] for i in range(n)]
    mat = exact.matrix(m)
    assert exact.is_p_matrix(mat) == exact.principal_minors_positive(mat)


@settings(max_examples=200)
@given(st.integers(2, 6), st.data())
def test_exponential_path_agrees_with_principal_minors(n, data):
    """max_general large and symmetric part indefinite: the Tsatsomeros-Li recursion decides."""
    rows = [[data.draw(st.integers(-4, 4)) for _ in range(n)] for _ in range(n)]
    for i in range(n):
        rows[i][i] = data.draw(st.integers(1, 6))
    m = exact.matrix(rows)
    assume(not exact.is_positive_definite(exact.symmetric_part(m)))
    assert exact.is_p_matrix(m, max_general=64) == exact.principal_minors_positive(m)


def test_limit_boundary_pair():
    """A block the polynomial path cannot decide: accepted at size max_general, refused one past it."""
    def cycle(n):     # 1 on the diagonal, 3 on the superdiagonal, -3 closing the cycle: det = 1 + 3^n > 0
        rows = [[F(1) if i == j else (F(3) if j == i + 1 else F(0)) for j in range(n)] for i in range(n)]
        rows[n - 1][0] = F(-3)
        m = exact.matrix(rows)
        assert m.det() > 0 and not exact.is_positive_definite(exact.symmetric_part(m))
        return m
    assert exact.is_p_matrix(cycle(4), max_general=4) == exact.principal_minors_positive(cycle(4))
    with pytest.raises(LimitError):
        exact.is_p_matrix(cycle(4), max_general=3)


def test_strong_components_make_the_matrix_block_triangular():
    rows = [[1, 0, 2, 0], [0, 1, 0, 0], [3, 0, 1, 0], [1, 1, 1, 1]]
    comps = exact._strong_components([[x != 0 for x in r] for r in rows])
    assert sorted(map(tuple, comps)) == [(0, 2), (1,), (3,)]
    order = [i for c in comps for i in c]
    pos = {i: k for k, i in enumerate(order)}
    block = {i: k for k, c in enumerate(comps) for i in c}
    for i in range(4):
        for j in range(4):          # Tarjan's order is reverse topological: edges point to earlier blocks
            if rows[i][j] and block[i] != block[j]:
                assert block[j] < block[i]
    assert pos  # the order covers every index


def test_non_square_and_nonpositive_diagonal():
    assert not exact.is_p_matrix(exact.matrix([[1, 2]]))
    assert not exact.is_p_matrix(exact.matrix([[1, 0], [0, 0]]))


def test_small_positive_determinant_is_not_refuted_early():
    """[[1, 2], [-1/8, 1/4]]: minors 1, 1/4, det 1/2, symmetric part indefinite: a P-matrix (det in (0, 1])."""
    m = exact.matrix([[1, 2], [F(-1, 8), F(1, 4)]])
    assert not exact.is_positive_definite(exact.symmetric_part(m)) and exact.is_p_matrix(m)


def test_a_large_singular_block_is_refuted_not_refused():
    """det = 0 decides at once (not a P-matrix) even above MAX_P_MATRIX."""
    from certificates.limits import MAX_P_MATRIX
    n = MAX_P_MATRIX + 4
    rows = [[F(1) if i == j else (F(3) if j == (i + 1) % n else F(0)) for j in range(n)] for i in range(n)]
    rows[n - 2][0] = F(1)                  # close the cycle: one strongly connected block
    rows[n - 1] = list(rows[n - 2])        # two equal rows: singular (the diagonal stays positive)
    m = exact.matrix(rows)
    assert m.det() == 0 and not exact.is_positive_definite(exact.symmetric_part(m))
    assert not exact.is_p_matrix(m)


def test_a_zero_diagonal_is_refuted_before_any_block_is_examined():
    """Every principal 1 x 1 minor must be > 0: a zero diagonal entry decides at once, even in a strongly
    connected block above MAX_P_MATRIX that only the exponential test could otherwise decide."""
    from certificates.limits import MAX_P_MATRIX
    n = MAX_P_MATRIX + 4
    rows = [[F(1) if i == j else (F(3) if j == (i + 1) % n else F(0)) for j in range(n)] for i in range(n)]
    rows[2][2] = F(0)
    rows[n - 1][0] = F(-3)            # det = (-1)^(n-1) * 3^(n-1) * (-3) = 3^n > 0: the determinant decides nothing
    m = exact.matrix(rows)
    assert m.det() > 0 and not exact.is_p_matrix(m)
