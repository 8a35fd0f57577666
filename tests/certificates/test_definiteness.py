"""How the kernel decides definiteness at scale and with big entries (issue 19): a proof (the blocked rounded
factor and ``residual_dominates``), a refutation (a direction x with x^T m x < 0, or <= 0 for definiteness,
checked exactly), and the characteristic polynomial only within ``MAX_EXACT_WORK``.

What is tested: every answer agrees with an independent exact decision (sympy's eigenvalue-free tests) on
matrices a hair from singular on either side, the blocked path (n > 48) included; a breakdown of the rounded
factor alone never refutes (a positive definite matrix too ill-conditioned for the working precision is not
called indefinite); a matrix neither fast test settles is refused beyond the work limit, decided within it;
certificate files are bounded before they are parsed; the row parser and the FLINT rank say what the slow
paths say.
"""
import json
import random
from fractions import Fraction as Fr

import numpy as np
import pytest
import sympy
from hypothesis import given, settings, strategies as st

from certificates import exact, parse_json
from certificates.errors import LimitError
from certificates.rationals import parse_rational_pair

pytestmark = pytest.mark.kernel


def _sym(n, seed, *, rank=None):
    rng = random.Random(seed)
    r = [[rng.randint(-3, 3) for _ in range(rank or n)] for _ in range(n)]
    return [[sum(r[i][k] * r[j][k] for k in range(rank or n)) for j in range(n)] for i in range(n)]


def _shifted(rows, c):
    return [[Fr(x) - (c if i == j else 0) for j, x in enumerate(row)] for i, row in enumerate(rows)]


def _lambda_min(rows):
    return float(np.linalg.eigvalsh(np.array(rows, dtype=float))[0])


@pytest.mark.parametrize("n", [5, 47, 49, 97])
@pytest.mark.parametrize("side", [-1, 1])
def test_near_singular_matrices_are_decided_right_on_both_sides(n, side):
    """R R^T - c I with c = lambda_min +- 1e-6: the fast tests decide, and the answer is the true one (sympy's
    exact LDL-free check on the small cases, the eigenvalue's side otherwise, far beyond its float error)."""
    base = _sym(n, n)
    lam = _lambda_min(base)
    c = Fr(lam + side * 1e-6)
    m = exact.matrix(_shifted(base, c))
    assert exact._fast_verdict(m, True, 2 ** 37) is (side < 0)
    assert exact.is_positive_definite(m) is (side < 0) and exact.is_positive_semidefinite(m) is (side < 0)
    if n <= 5:
        sm = sympy.Matrix([[sympy.Rational(x.numerator, x.denominator) for x in row] for row in _shifted(base, c)])
        assert sm.is_positive_definite is (side < 0)


def test_a_breakdown_alone_never_refutes():
    """diag(1, 2^-100) is positive definite with condition 2^100: at 60 bits the factor breaks down, the direction
    it offers has x^T m x > 0, and the kernel does not call the matrix indefinite (it proves it at a higher
    precision)."""
    m = exact.matrix([[1, 1], [1, 1 + Fr(1, 2 ** 100)]])
    found = exact._rounded_factor(m, 60)
    assert not isinstance(found[1], list)                      # the factor broke down
    x = found[1].y
    assert exact.quadratic_form(m, x) > 0                      # and its direction is no refutation
    assert exact.is_positive_definite(m)


def test_the_blocked_factor_proves_what_it_should():
    for n in (60, 130):
        m = exact.matrix([[x + (n if i == j else 0) for j, x in enumerate(row)] for i, row in enumerate(_sym(n, 3))])
        found = exact.rounded_cholesky(m)
        assert found is not None and len(found[1]) == n and exact.residual_dominates(m, *found)
        # control: the same factor does not prove a matrix that is not positive definite
        bad = exact.matrix([[x - (10 ** 6 if i == j == n - 1 else 0) for j, x in enumerate(row)]
                            for i, row in enumerate(exact.rows_of(m))])
        assert not exact.residual_dominates(bad, *found)


def test_singular_matrices_are_decided_by_their_rank_and_a_nonsingular_principal_block():
    """Singular and PSD: no proof, no refutation; the rank refutes definiteness and the pivot block m_JJ (positive
    definite) proves semidefiniteness, with 400-bit entries, without the characteristic
    polynomial (n = 120 on the blocked path).  Control: the rank-2 matrix tilted to an indefinite one is not PSD."""
    small = exact.matrix(_sym(30, 1, rank=29))
    assert exact._fast_verdict(small, False, 2 ** 37) is None
    assert exact.is_positive_semidefinite(small) and not exact.is_positive_definite(small)
    rng = random.Random(4)
    vs = [[Fr(rng.getrandbits(200) + 1, rng.getrandbits(200) | 1) for _ in range(30)] for _ in range(2)]
    big = exact.matrix([[sum(v[i] * v[j] for v in vs) for j in range(30)] for i in range(30)])
    assert exact.is_positive_semidefinite(big) and not exact.is_positive_definite(big)
    tilted = exact.matrix([[sum(v[i] * v[j] for v in vs) - (vs[0][i] * vs[1][j] + vs[1][i] * vs[0][j]) * 2
                            for j in range(30)] for i in range(30)])          # (v0 - v1)(v0 - v1)^T-ish: indefinite
    assert not exact.is_positive_semidefinite(tilted)
    large = exact.matrix(_sym(120, 2, rank=119))
    assert exact.is_positive_semidefinite(large) and not exact.is_positive_definite(large)


def test_a_nonsingular_matrix_the_fast_tests_leave_open_is_refused_beyond_the_work_limit(monkeypatch):
    """Beyond MAX_FAST_WORK's precisions and MAX_EXACT_WORK's polynomial: exit 2 territory (LimitError), never a
    guess.  (Forced here by a fast test that says nothing.)"""
    monkeypatch.setattr(exact, "_fast_verdict", lambda m, strict, work: None)
    rng = random.Random(5)
    rows = [[Fr(rng.getrandbits(300) + 1, rng.getrandbits(300) | 1) for _ in range(20)] for _ in range(20)]
    sym = exact.matrix([[rows[max(i, j)][min(i, j)] + (Fr(10 ** 9) if i == j else 0) for j in range(20)]
                        for i in range(20)])
    with pytest.raises(LimitError, match="MAX_EXACT_WORK"):
        exact.is_positive_definite(sym)
    assert exact.is_positive_definite(exact.matrix([[2, 1], [1, 2]]))      # within the limit: decided


def test_zero_rows_and_diagonal_signs_decide_at_once(monkeypatch):
    from sympy.polys.matrices import DomainMatrix

    def refuse(self):
        raise AssertionError("charpoly computed")
    monkeypatch.setattr(DomainMatrix, "charpoly", refuse)
    assert exact.is_positive_semidefinite(exact.zeros(40, 40))
    assert not exact.is_positive_semidefinite(exact.matrix([[0, 1], [1, 5]]))
    assert not exact.is_positive_definite(exact.matrix([[3, 0], [0, 0]]))
    assert not exact.is_positive_semidefinite(exact.matrix([[3, 0], [0, -1]]))
    # the same beyond SCHUR_MAX, where the fast test's own diagonal rules decide (the small ones go by elimination)
    k = exact.SCHUR_MAX + 1
    diag = lambda *d: [[d[i] if i == j else 0 for j in range(k)] for i in range(k)]
    tied = diag(0, 5, *[1] * (k - 2))
    tied[0][1] = tied[1][0] = 1
    assert not exact.is_positive_semidefinite(exact.matrix(tied))
    assert exact.is_positive_semidefinite(exact.matrix(diag(0, *[1] * (k - 1))))
    assert not exact.is_positive_definite(exact.matrix(diag(0, *[1] * (k - 1))))
    assert not exact.is_positive_semidefinite(exact.matrix(diag(*[3] * (k - 1), -1)))


@given(st.lists(st.lists(st.one_of(st.integers(-10 ** 30, 10 ** 30).map(str),
                                   st.tuples(st.integers(-10 ** 9, 10 ** 9), st.integers(0, 10 ** 9))
                                   .map(lambda t: f"{t[0]}/{t[1]}"),
                                   st.sampled_from(["+5", "-0", "0/7", "1/0", "1e3", " 1", "1_0", "", "+", "\u0663"])),
                         min_size=3, max_size=3), min_size=1, max_size=3))
@settings(max_examples=300)
def test_the_row_parser_gives_the_entry_parsers_answers(rows):
    def slow(v):
        try:
            return Fr(*parse_rational_pair(v))
        except Exception as exc:
            return type(exc).__name__
    try:
        got = exact.rows_of(exact.matrix(rows))
    except Exception as exc:
        got = type(exc).__name__
    want = [[slow(v) for v in row] for row in rows]
    bad = [w for row in want for w in row if isinstance(w, str)]
    assert got == (bad[0] if bad else want)


@given(st.integers(1, 6), st.integers(1, 6), st.integers(0, 3), st.randoms(use_true_random=False))
def test_the_flint_rank_is_the_rank(r, c, k, rng):
    base = [[Fr(rng.randint(-5, 5), rng.randint(1, 4)) for _ in range(c)] for _ in range(k)] or [[Fr(0)] * c]
    rows = [[sum(Fr(rng.randint(-2, 2)) * b[j] for b in base) for j in range(c)] for _ in range(r)]
    assert exact.rank(exact.matrix(rows)) == sympy.Matrix(rows).rank()


@given(st.integers(1, 6), st.integers(1, 6), st.integers(0, 3), st.randoms(use_true_random=False))
def test_rank_and_pivots_without_flint_are_the_same(r, c, k, rng):
    """The pure-sympy path (a matrix whose representation has no FLINT matrix under it, as on a machine
    without python-flint) gives the rank and the pivot columns of sympy's own rref."""
    base = [[Fr(rng.randint(-5, 5), rng.randint(1, 4)) for _ in range(c)] for _ in range(k)] or [[Fr(0)] * c]
    rows = [[sum(Fr(rng.randint(-2, 2)) * b[j] for b in base) for j in range(c)] for _ in range(r)]
    sparse = exact.matrix(rows).to_sparse()
    assert getattr(sparse.rep, "rep", None) is None          # the fallback path is the one taken
    _, pivots = sympy.Matrix(rows).rref()
    assert exact.rank(sparse) == len(pivots)
    assert exact._pivot_columns(sparse) == list(pivots) == exact._pivot_columns(exact.matrix(rows))


BOUNDED = {"MAX_CONTAINERS": lambda: "[" + "[]," * 100_001 + "[]]",
           "MAX_VALUES": lambda: "[" + '"0",' * 4_000_001 + '"0"]',
           "MAX_DEPTH": lambda: "[" * 33 + "]" * 33}


@pytest.mark.parametrize("limit", sorted(BOUNDED))
def test_files_are_bounded_before_they_are_parsed(limit):
    with pytest.raises(LimitError, match=limit):
        parse_json(BOUNDED[limit]())
    # control: one less is within the limit
    ok = {"MAX_CONTAINERS": "[" + "[]," * 99_998 + "[]]", "MAX_VALUES": "[" + '"0",' * 3_999_999 + '"0"]',
          "MAX_DEPTH": "[" * 32 + "]" * 32}[limit]
    parse_json(ok)


def test_the_prescan_reads_brackets_and_commas_inside_strings_as_text():
    """Strings may hold brackets, commas, quotes and backslashes: none of them counts."""
    text = json.dumps({"a": ["[[[[,,,,\\\"" * 20_000, "x\\", "]]]"], "b": [[1, 2]]})
    assert parse_json(text)["b"] == [[1, 2]]


def test_the_parts_for_readers_are_bounded():
    from certificates import parse_certificate
    from certificates.files import FORMAT
    base = {"format": FORMAT, "design": "observer-basic", "status": "not-applicable",
            "system": {"form": "lcs", "A": [["1"]], "G": [["1"]], "H": [["1"]], "C": [["1"]]}}
    assert parse_certificate({**base, "provenance": {"why": "x" * 100}})["kind"] == "none"
    with pytest.raises(LimitError, match="provenance: more than MAX_FREE_ITEMS"):
        parse_certificate({**base, "provenance": {"pad": [[]] * 100_001}})
    with pytest.raises(LimitError, match="claims: nesting deeper"):
        deep: list = []
        for _ in range(40):
            deep = [deep]
        parse_certificate({**base, "claims": deep})


# --- what the kernel's mutation run found unpinned (issue 19): each test below fails on a named mutant ---------

@pytest.mark.parametrize("n", [3, 49, 130, 200])
def test_the_gram_lower_triangle_is_exact_on_both_paths(n):
    """_lower_gram (S = L L^T, read by residual_dominates: the proof's own arithmetic) against the naive sum, on
    the scalar path (n <= 48) and the blocked one, with 70-bit entries."""
    rng = random.Random(n)
    factor = [[rng.getrandbits(70) - (1 << 69) for _ in range(i)] + [rng.getrandbits(70) | 1] for i in range(n)]
    naive = [[sum(factor[i][k] * factor[j][k] for k in range(j + 1)) for j in range(i + 1)] for i in range(n)]
    assert exact._lower_gram(factor) == naive


def test_equal_compares_values_not_representations():
    from sympy import ZZ
    from sympy.polys.matrices import DomainMatrix
    q = exact.matrix([[1, 2], [3, 4]])
    z = DomainMatrix([[ZZ(1), ZZ(2)], [ZZ(3), ZZ(4)]], (2, 2), ZZ)
    assert exact.equal(q, z) and exact.equal(z, q) and exact.equal(q, q.to_sparse())
    assert not exact.equal(q, exact.matrix([[1, 2], [3, 5]])) and not exact.equal(z, exact.matrix([[1, 2], [3, 5]]))
    assert not exact.equal(exact.zeros(1, 2), exact.zeros(2, 1))          # the same entries, not the same shape


def test_the_empty_matrix_is_positive_definite():
    assert exact.is_positive_definite(exact.zeros(0, 0)) and exact.is_positive_semidefinite(exact.zeros(0, 0))


ILL = [[1, 1], [1, 1 + Fr(1, 2 ** 80)]]          # positive definite, condition about 2^82


def _diag_blocks(*blocks):
    n = sum(len(b) for b in blocks)
    out = [[Fr(0)] * n for _ in range(n)]
    at = 0
    for b in blocks:
        for i, row in enumerate(b):
            for j, x in enumerate(row):
                out[at + i][at + j] = Fr(x)
        at += len(b)
    return exact.matrix(out)


def test_the_characteristic_polynomial_path_on_its_own():
    """_exact_verdict (the last resort) decides alone: strictness on a singular block, a singleton component of
    either sign, an ill-conditioned positive definite block, an indefinite one."""
    ev = exact._exact_verdict
    ones = exact.matrix([[1, 1], [1, 1]])                 # charpoly x^2 - 2x: PSD, not PD
    assert ev(ones, True) is False and ev(ones, False) is True
    assert ev(exact.matrix(ILL), True) is True and ev(exact.matrix(ILL), False) is True
    assert ev(exact.matrix([[1, 2], [2, 1]]), False) is False             # eigenvalues 3, -1
    assert ev(_diag_blocks([[2]], ILL), True) is True                    # a singleton and a block
    assert ev(_diag_blocks([[0]], ILL), True) is False and ev(_diag_blocks([[0]], ILL), False) is True
    assert ev(_diag_blocks(ILL, [[-1]]), False) is False


def test_ill_conditioned_matrices_reach_the_polynomial_and_get_the_true_answer(monkeypatch):
    """With the fast test limited to its first two precisions (28 and 60 bits), a condition number of 2^82
    leaves it open, and the public functions answer through the characteristic polynomial."""
    from certificates import limits
    monkeypatch.setattr(limits, "MAX_FAST_WORK", 0)
    m = _diag_blocks([[3]], ILL)
    assert exact._fast_verdict(m, True, 0) is None
    assert exact.is_positive_definite(m) and exact.is_positive_semidefinite(m)
    tilted = _diag_blocks([[3]], [[1, 1], [1, 1 - Fr(1, 2 ** 80)]])        # det < 0: indefinite
    assert not exact.is_positive_definite(tilted) and not exact.is_positive_semidefinite(tilted)


def test_the_polynomial_work_limit_is_the_documented_estimate(monkeypatch):
    """k^4 b + k^3 b^2 / 64 (k the block size, b the bits of its common denominator plus its largest numerator):
    decided at the limit, refused one unit below it."""
    from certificates import limits
    k = 6
    rows = [[Fr(1 if i == j else 0) + Fr(i + j, 7) for j in range(k)] for i in range(k)]
    m = exact.matrix(rows)
    bits = sum(d.bit_length() for d in {x.denominator for r in rows for x in r}) + \
        max(abs(x.numerator).bit_length() for r in rows for x in r)
    work = k ** 4 * bits + k ** 3 * bits * bits // 64
    monkeypatch.setattr(limits, "MAX_EXACT_WORK", work)
    assert exact._exact_verdict(m, True) is bool(np.all(np.linalg.eigvalsh(np.array(rows, dtype=float)) > 0))
    monkeypatch.setattr(limits, "MAX_EXACT_WORK", work - 1)
    with pytest.raises(LimitError, match="MAX_EXACT_WORK"):
        exact._exact_verdict(m, True)


@pytest.mark.parametrize("n", [2, 7, 40, 60])
def test_a_semidefinite_matrix_whose_refuting_direction_is_null_is_not_refuted(n):
    """The all-ones matrix (rank 1, PSD): the factor breaks down on a direction x with x^T m x = 0 exactly, which
    refutes definiteness but not semidefiniteness; and a tiny positive definite matrix (entries 2^-300) whose
    breakdown directions have 0 < x^T m x < 1 is not refuted either."""
    ones = exact.matrix([[1] * n for _ in range(n)])
    assert exact.is_positive_semidefinite(ones) and not exact.is_positive_definite(ones)
    tiny = exact.matrix([[Fr(x, 2 ** 300) for x in row] for row in ILL])
    assert exact.is_positive_definite(tiny)


def test_a_direction_refutes_by_its_exact_value_only(monkeypatch):
    """The factor's direction is untrusted: the kernel refutes only on its exact value.  Crafted directions for
    the all-ones matrix (PSD, singular): a null direction refutes definiteness and not semidefiniteness, the zero
    vector refutes nothing, and a direction with 0 < x^T m x refutes nothing."""
    ones = exact.matrix([[1, 1], [1, 1]])

    def offering(y):
        monkeypatch.setattr(exact, "_rounded_factor", lambda m, bits, rows=None: (0, exact._Breakdown(list(y))))
    offering([1, -1])
    assert exact._fast_verdict(ones, True, 2 ** 37) is False
    assert exact._fast_verdict(ones, False, 2 ** 37) is not False
    offering([0, 0])
    assert exact._fast_verdict(ones, True, 2 ** 37) is not False
    offering([1, 0])
    assert exact._fast_verdict(ones, True, 2 ** 37) is not False
    offering([1, -2])                                    # x^T m x = 1 > 0: no refutation either
    assert exact._fast_verdict(exact.matrix([[1, 1], [1, 2]]), True, 2 ** 37) is not False


# --- exact elimination for n <= SCHUR_MAX ---------------------------------------------------------------------

@st.composite
def _small_symmetric(draw):
    """R diag(d) R^T / q for R an integer n x k matrix and d in {-1, 0, 1, 2}^k, n <= SCHUR_MAX + 1: every inertia
    (definite, semidefinite and singular, indefinite), zero rows and columns, zero leading entries."""
    n = draw(st.integers(1, exact.SCHUR_MAX + 1))
    k = draw(st.integers(1, n + 1))
    r = [[draw(st.integers(-2, 2)) for _ in range(k)] for _ in range(n)]
    d = [draw(st.sampled_from([-1, 0, 1, 2])) for _ in range(k)]
    q = draw(st.integers(1, 7))
    return [[Fr(sum(r[i][t] * d[t] * r[j][t] for t in range(k)), q) for j in range(n)] for i in range(n)]


def _sympy_verdicts(rows):
    sm = sympy.Matrix([[sympy.Rational(x.numerator, x.denominator) for x in row] for row in rows])
    return bool(sm.is_positive_definite), bool(sm.is_positive_semidefinite)


@given(_small_symmetric())
@settings(max_examples=400)
def test_small_matrices_are_decided_as_sympy_decides_them(rows):
    """The kernel's answers on n <= SCHUR_MAX + 1 (elimination up to SCHUR_MAX, the factor's path beyond) and the
    elimination's own on every size drawn are sympy's (its exact tests, an independent implementation)."""
    pd, psd = _sympy_verdicts(rows)
    m = exact.matrix(rows)
    assert (exact.is_positive_definite(m), exact.is_positive_semidefinite(m)) == (pd, psd)
    assert (exact._schur_verdict(m.to_list(), True), exact._schur_verdict(m.to_list(), False)) == (pd, psd)


def test_the_factor_path_decides_the_same_small_matrices(monkeypatch):
    """With SCHUR_MAX = 0, small matrices of every inertia (60 drawn as the elimination's test draws them) take
    the rounded factor's path and get sympy's answers too: the two paths agree on them."""
    monkeypatch.setattr(exact, "SCHUR_MAX", 0)
    rng = random.Random(11)
    for _ in range(60):
        n, k = rng.randint(1, 6), rng.randint(1, 7)
        r = [[rng.randint(-2, 2) for _ in range(k)] for _ in range(n)]
        d = [rng.choice([-1, 0, 1, 2]) for _ in range(k)]
        rows = [[Fr(sum(r[i][t] * d[t] * r[j][t] for t in range(k)), 3) for j in range(n)] for i in range(n)]
        m = exact.matrix(rows)
        assert (exact.is_positive_definite(m), exact.is_positive_semidefinite(m)) == _sympy_verdicts(rows)


def _no_row_check(rows, strict):
    """A wrong elimination (the negative control): a zero pivot skipped without looking at its row."""
    s = [list(row) for row in rows]
    while s:
        a, b = s[0][0], s[0][1:]
        rest = [row[1:] for row in s[1:]]
        if a < 0 or (a == 0 and strict):
            return False
        s = rest if a == 0 else [[x - bi * bj / a for x, bj in zip(row, b)] for row, bi in zip(rest, b)]
    return True


def test_the_elimination_test_finds_a_wrong_elimination():
    """The negative control: the property test's generator and oracle catch an elimination that skips a zero
    pivot's row ([[0, 1], [1, 5]] is indefinite), and one that confuses the strict and the weak question."""
    from hypothesis import find
    wrong = find(_small_symmetric(), lambda rows: _no_row_check(rows, False) != _sympy_verdicts(rows)[1])
    assert not _sympy_verdicts(wrong)[1]
    weak = find(_small_symmetric(), lambda rows: exact._schur_verdict(rows, False) != _sympy_verdicts(rows)[0])
    assert _sympy_verdicts(weak) == (False, True)
    assert not exact._schur_verdict([[Fr(0), Fr(1)], [Fr(1), Fr(5)]], False)
