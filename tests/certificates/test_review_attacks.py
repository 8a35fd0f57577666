"""The attacks of the outside review of the first kernel (issue 9), rebuilt from its description, pinned as
regressions.  Each certificate below verified under the first kernel while its proposition was false."""
import copy
import json
import time
from fractions import Fraction

import pytest

from certificates import CertificateFormatError, KernelError, LimitError, exact, read_certificate, verify_certificate
from certificates.errors import RationalParseError

from corpus import example1_basic_infeasible, remark5_feedthrough, separation_lcs, state_feedback_with_E

pytestmark = pytest.mark.kernel
FORMAT = "passivity-workbench/certificate/v1"


def diverging_feedback_ignoring_e():
    """A state feedback certified as if E were 0.  LCS, B = I, G = e1, H = e1^T, E = (0, 1), M = [[0, 0], [0, 1]],
    A = [[-1, 2], [-2, -2]]: A + BM = [[-1, 2], [-2, -1]], and (A + BM, G, H) is strictly passive with Px = I,
    Qx = 2 I.  But u = M x makes z = (H + E M) x = x1 + x2, and x(t) = e^t (1, -1), w(t) = 4 e^t >= 0, z = 0 is an
    exact solution of the loop: (A + BM)(1, -1) + 4 e1 = (1, -1) = x'(0)/e^0."""
    m = lambda rows: [[str(x) for x in r] for r in rows]
    return {"format": FORMAT, "design": "state-feedback", "status": "verified",
            "system": {"form": "lcs", "A": m([[-1, 2], [-2, -2]]), "B": m([[1, 0], [0, 1]]), "G": m([[1], [0]]),
                       "H": m([[1, 0]]), "C": m([[1, 0]]), "E": m([[0, 1]]), "F": m([[0]])},
            "witness": {"Px": m([[1, 0], [0, 1]]), "M": m([[0, 0], [0, 1]]), "Qx": m([[2, 0], [0, 2]])},
            "margins": {"lambda_min_P_lower": "1", "lambda_max_P_upper": "1", "lambda_min_Q_lower": "2",
                        "decay_rate_lower": "1"}}


def test_the_diverging_solution_is_exact():
    c = diverging_feedback_ignoring_e()
    s = {k: exact.matrix(v) for k, v in c["system"].items() if k != "form"}
    mm = exact.matrix(c["witness"]["M"])
    x = exact.matrix([[1], [-1]])
    a_bm = s["A"] + s["B"] * mm
    assert exact.equal(a_bm * x + s["G"] * exact.matrix([[4]]), x)          # x' = x: x(t) = e^t (1, -1)
    assert exact.is_zero((s["H"] + s["E"] * mm) * x)                          # z = 0 along it, w = 4 e^t >= 0


def test_state_feedback_must_use_the_loops_triple_with_E():
    v = verify_certificate(diverging_feedback_ignoring_e())
    assert [c.name for c in v.failed] == ["G^T Px == H + E M"] and not v.holds


@pytest.mark.parametrize("form", ["LCS", "Lure", None, "", "lcs ", 1])
def test_form_is_exactly_lcs_or_lure(form):
    c = separation_lcs()
    if form is None:
        c["system"].pop("form")
    else:
        c["system"]["form"] = form
    with pytest.raises(CertificateFormatError, match="system.form"):
        verify_certificate(c)


@pytest.mark.parametrize("form", ["lcs", "lure"])
def test_separation_route_refuses_E_in_every_form(form):
    """The Section 6 loop (E = 1) was refused only when form == "lcs" exactly; a lure spelling verified it."""
    c = separation_lcs()
    c["system"]["form"] = form
    c["system"]["B"] = [["1", "0"]]
    c["system"]["E"] = [["0", "1"]]
    c["witness"]["M"] = [["-2"], ["0"]]
    c["witness"].pop("H_cl_G_cl")
    v = verify_certificate(c)
    assert "E == 0 (Theorems 7-9 need z = H x; with E != 0 the loop is (58))" in [x.name for x in v.failed]


def test_closed_loop_margins_are_checked():
    c = separation_lcs()
    c["margins"] = {"decay_rate_lower": "1000"}
    assert [x.name for x in verify_certificate(c).failed] == ["decay_rate_lower = nu > 0 with Q_sep - 2 nu W >= 0"]


@pytest.mark.parametrize("base", [state_feedback_with_E, separation_lcs])
def test_negative_F_makes_the_origin_inadmissible(base):
    c = base()
    c["system"]["F"] = [["-1"]]
    assert [x.name for x in verify_certificate(c).failed] == ["F >= 0 (the origin is admissible: 0 <= w _|_ F >= 0)"]


def test_farkas_certificate_of_30_proves_nothing_when_D_is_given():
    """'no basic observer exists' and 'this basic observer works' both verified for one system with D != 0."""
    c = example1_basic_infeasible()
    c["system"]["D"] = [["1"]]
    v = verify_certificate(c)
    assert [x.name for x in v.failed] == ["D == 0 (with D != 0 the design is (43), which (30) does not decide)"]
    # the (43) certificate of a D != 0 system still verifies
    assert verify_certificate(remark5_feedthrough()).holds


def test_closed_loop_with_D_is_refused():
    c = separation_lcs()
    c["system"]["form"] = "lure"
    c["system"]["D"] = [["1"]]
    for k in ("E", "F", "H_cl_G_cl"):
        c["system"].pop(k, None)
        c["witness"].pop(k, None)
    assert "D == 0 (Theorems 6-9 are for (13) without feedthrough)" in [x.name for x in verify_certificate(c).failed]


def test_lure_separation_needs_K_zero_and_pbar():
    c = separation_lcs()
    c["system"]["form"] = "lure"
    for k in ("E", "F"):
        c["system"].pop(k)
    c["witness"].pop("H_cl_G_cl")
    c["witness"].pop("Pbar")
    assert [x.name for x in verify_certificate(c).failed] == ["Pbar given (Theorem 8's well-posedness evidence (57))"]


def test_state_feedback_farkas_multiplier_has_shape_l_by_n():
    """Y of the state-feedback Farkas certificate is l x n (it was read as m x n: every l != m system failed)."""
    m = lambda rows: [[str(x) for x in r] for r in rows]
    # l = 2, m = 1, n = 2: G = I, H = [[0, 1], [0, 0]] (H X = G^T needs a symmetric X = H^T... X = [[0, 0], [1, 0]]?)
    # H X = G^T = I has no solution at all (H is singular): Y with (H^T Y + Y^T H)/2 = 0, <Y, G^T> = -1.
    c = {"format": FORMAT, "design": "state-feedback", "status": "infeasible",
         "system": {"form": "lure", "A": m([[0, 0], [0, 0]]), "B": m([[1], [0]]), "G": m([[1, 0], [0, 1]]),
                    "H": m([[0, 1], [0, 0]]), "C": m([[1, 0]])},
         "dual": {"kind": "state-feedback-farkas", "W1": m([[0, 0], [0, 0]]), "W2": m([[0, 0], [0, 0]]),
                  "Y": m([[0, 0], [0, -1]])}}
    v = verify_certificate(c)
    assert v.holds and v.status == "infeasible", v.failed
    c["dual"]["Y"] = m([[0, 0]])
    with pytest.raises(CertificateFormatError, match="dual.Y: 1 rows, expected 2"):
        verify_certificate(c)


def test_stored_status_is_recomputed_and_a_mismatch_reported():
    c = state_feedback_with_E()
    c["status"] = "unverified"
    v = verify_certificate(c)
    assert v.holds and v.status == "verified" and "unverified" in v.status_mismatch
    c = diverging_feedback_ignoring_e()              # says verified, is refuted
    v = verify_certificate(c)
    assert v.status == "refuted" and "refuted" in v.status_mismatch


@pytest.mark.parametrize("status", ["verified\nevery claim holds exactly", "VERIFIED", "ok", None, 1])
def test_unknown_status_is_refused(status):
    c = state_feedback_with_E()
    c["status"] = status
    with pytest.raises(CertificateFormatError, match="status"):
        verify_certificate(c)


@pytest.mark.parametrize("where, key", [(None, "extra"), ("witness", "Z"), ("margins", "decay_rate"),
                                        ("system", "K"), ("witness", "route")])
def test_unknown_keys_are_refused_naming_the_key(where, key):
    c = state_feedback_with_E()
    (c if where is None else c[where])[key] = "1"
    with pytest.raises(CertificateFormatError, match=key):
        verify_certificate(c)


def test_duplicate_json_keys_are_refused(tmp_path):
    text = json.dumps(state_feedback_with_E())
    text = text.replace('"Px": [["3"]]', '"Px": [["3"]], "Px": [["1"]]')
    f = tmp_path / "dup.json"
    f.write_text(text)
    with pytest.raises(CertificateFormatError, match="duplicate key 'Px'"):
        read_certificate(f)


# --- limits: refused fast, with the limit named --------------------------------------------------------

def _timed(fn):
    t0 = time.perf_counter()
    with pytest.raises(KernelError) as info:
        fn()
    return time.perf_counter() - t0, str(info.value)


@pytest.mark.parametrize("text, limit", [
    ('{"a": ' * 5000 + "1" + "}" * 5000, "MAX_DEPTH"),
    ("[" * 100000 + "]" * 100000, "MAX_DEPTH"),
    ('{"x": ' + "1" * 5000 + "}", "MAX_DIGITS"),
])
def test_json_limits(tmp_path, text, limit):
    f = tmp_path / "c.json"
    f.write_text(text)
    elapsed, msg = _timed(lambda: read_certificate(f))
    assert limit in msg


@pytest.mark.parametrize("entry", ["7e9999", "1e-9999", "1" * 5000, "1/" + "7" * 2000])
def test_huge_entries_are_refused(entry):
    c = state_feedback_with_E()
    c["witness"]["Qx"] = [[entry]]
    with pytest.raises(LimitError, match="witness.Qx"):
        verify_certificate(c)


def test_many_huge_entries_are_refused_at_the_first():
    """A 13 KB file of entries like 7e9999 ran for a minute; the first one is refused now."""
    c = state_feedback_with_E()
    c["witness"]["Px"] = [["7e9999"] * 1300 for _ in range(1)]
    with pytest.raises(KernelError):
        verify_certificate(c)


def test_dimension_limit():
    from certificates.limits import MAX_STATES
    n = MAX_STATES + 1
    c = state_feedback_with_E()
    c["system"]["A"] = [["0"] * n for _ in range(n)]
    with pytest.raises(LimitError, match="MAX_STATES"):
        verify_certificate(c)


def test_p_matrix_of_a_big_structured_loop_is_polynomial():
    """H_cl G_cl = [[H G, 0], [K C G, (H - K C) G]] with l = 32 (a 64 x 64 matrix; the recursion needs 2^64 leaves):
    block triangular with symmetric positive definite blocks, decided in polynomial time."""
    l_dim = 32
    hg = [[Fraction(2 if i == j else 1 if abs(i - j) == 1 else 0) for j in range(l_dim)] for i in range(l_dim)]
    kcg = [[Fraction((i * j) % 5 - 2) for j in range(l_dim)] for i in range(l_dim)]
    top = [row + [0] * l_dim for row in hg]
    bottom = [kcg[i] + hg[i] for i in range(l_dim)]
    assert exact.is_p_matrix(exact.matrix(top + bottom))


def test_p_matrix_general_block_beyond_the_limit_is_refused():
    from certificates.limits import MAX_P_MATRIX
    n = MAX_P_MATRIX + 2        # a non-symmetric cycle with a positive determinant: only the recursion decides it
    rows = [[Fraction(1) if i == j else (Fraction(3) if j == (i + 1) % n else Fraction(0)) for j in range(n)]
            for i in range(n)]
    rows[n - 1][0] = Fraction(-3)
    m = exact.matrix(rows)
    if m.det() <= 0:            # keep the refusal path: a negative determinant is refuted at once
        rows[n - 1][0] = Fraction(3)
        m = exact.matrix(rows)
    with pytest.raises(LimitError, match="MAX_P_MATRIX"):
        exact.is_p_matrix(m)


def test_floats_never_reach_the_kernel():
    c = state_feedback_with_E()
    c["witness"]["Px"] = [[3.0]]
    with pytest.raises(CertificateFormatError, match="float"):
        verify_certificate(c)
    with pytest.raises(RationalParseError):
        exact.matrix([[0.5]])


def test_verdicts_are_built_only_by_the_kernel():
    from certificates import Proposition, Verdict
    with pytest.raises(TypeError, match="only by the kernel"):
        Verdict("observer-basic", Proposition("k", "t", "s"), (), "certificate")
    v = verify_certificate(state_feedback_with_E())
    with pytest.raises(Exception):
        v.claims = ()            # frozen


def test_infeasible_numerical_is_no_claim():
    c = {"format": FORMAT, "design": "observer-basic", "status": "infeasible-numerical",
         "system": state_feedback_with_E()["system"]}
    v = verify_certificate(c)
    assert v.status == "no claim" and not v.holds and v.status_mismatch is None
    c["witness"] = {"P": [["1"]], "L": [["0"]]}
    with pytest.raises(CertificateFormatError, match="witness"):
        verify_certificate(c)


def test_verdict_json_carries_the_proposition():
    v = verify_certificate(separation_lcs())
    j = v.to_json()
    assert j["status"] == "verified" and "Theorem 9" in j["proposition"]["title"]
    assert json.loads(json.dumps(j)) == j


def test_limits_are_the_documented_ones():
    """The table in certificates/limits.py is the limits' documentation; the constants must be what it says."""
    import re
    from certificates import limits
    table = re.findall(r"``(MAX_\w+)``\s+(\d+)(\^\d+)?( MiB)?", limits.__doc__)
    assert len(table) == 14
    for name, value, power, mib in table:
        number = int(value) ** int(power[1:]) if power else int(value)
        assert getattr(limits, name) == number * (2 ** 20 if mib else 1), name
