"""The kernel's canonical form (certificates/canonical.py), each property at its edges: what a polyhedron, a
product of intervals, a separable map and an unspecified map are; the origin's admissibility on both sides of
each bound; the translation E with N = M E (exact, inconsistent, rank deficient); input-freeness; and every
branch of ``differences`` (the binding of a certificate to its system)."""
import dataclasses
from fractions import Fraction as Fr

import pytest

from certificates import exact
from certificates.canonical import Canonical, canonical_of, differences, translation
from certificates.files import parse_system

pytestmark = pytest.mark.kernel

M = exact.matrix
Z = exact.zeros


def poly(m, n, f):
    return canonical_of("lure", len(m[0]), None, Z(len(m[0]), 1), None,
                        {"kind": "normal-cone", "M": M(m), "N": None if n is None else M(n), "F": M(f)})


def comps(*specs, e=None, f=None, d=None):
    l_dim = len(specs)
    return canonical_of("lure", l_dim, e, f if f is not None else Z(l_dim, 1), d, {"components": tuple(specs)})


INTERVAL = ("normal-cone-interval", (("lo", Fr(-1)), ("hi", Fr(2))))
COMPL = ("complementarity", ())
SIGN = ("sign", (("amplitude", Fr(1)),))


def test_kinds_of_map():
    assert poly([[1]], None, [[0]]).kind == "polyhedral"
    assert canonical_of("lcs", 2, None, Z(2, 1), None, None).is_complementarity()
    assert canonical_of("lure", 1, None, Z(1, 1), None, None).kind == "unspecified"
    assert canonical_of("lure", 1, None, Z(1, 1), None, None).is_normal_cone() is None
    # complementarity without D is the LCS; with D it stays separable (the sweeping process has no D)
    assert comps(COMPL, COMPL).kind == "polyhedral"
    with_d = comps(COMPL, d=M([[1]]))
    assert with_d.kind == "separable" and with_d.is_normal_cone() is True and not with_d.is_complementarity()
    assert comps(COMPL, INTERVAL, d=M([[1, 0], [0, 1]])).is_normal_cone() is True
    assert comps(INTERVAL).is_normal_cone() is True and comps(INTERVAL).kind == "separable"
    assert comps(SIGN).is_normal_cone() is False and comps(INTERVAL, SIGN).is_normal_cone() is False


def test_what_is_the_lcs():
    assert poly([[1, 0], [0, 1]], None, [[0], [0]]).is_complementarity()
    assert not poly([[2, 0], [0, 1]], None, [[0], [0]]).is_complementarity()
    assert not poly([[0, 1], [1, 0]], None, [[0], [0]]).is_complementarity()      # a permutation is not I
    assert not poly([[1], [1]], None, [[0], [0]]).is_complementarity()            # r != l
    assert not comps(SIGN).is_complementarity()


@pytest.mark.parametrize("f, ok", [(0, True), (Fr(1, 10 ** 9), True), (Fr(-1, 10 ** 9), False)])
def test_origin_of_a_polyhedron(f, ok):
    assert poly([[1], [-1]], None, [[f], [1]]).origin_admissible() is ok


@pytest.mark.parametrize("f, ok", [(-1, True), (2, True), (0, True), (Fr(-1) - Fr(1, 10 ** 9), False),
                                   (Fr(2) + Fr(1, 10 ** 9), False)])
def test_origin_of_an_interval_at_both_ends(f, ok):
    assert comps(INTERVAL, f=M([[f]])).origin_admissible() is ok


@pytest.mark.parametrize("f, ok", [(0, True), (5, True), (-1, False)])
def test_origin_of_complementarity_components_with_d(f, ok):
    assert comps(COMPL, f=M([[f]]), d=M([[1]])).origin_admissible() is ok


def test_origin_is_undecided_for_other_maps():
    assert comps(SIGN).origin_admissible() is None
    assert comps(INTERVAL, SIGN).origin_admissible() is None
    assert canonical_of("lure", 1, None, Z(1, 1), None, None).origin_admissible() is None
    # the second component decides: the first holds, the second fails
    assert comps(INTERVAL, INTERVAL, f=M([[0], [3]])).origin_admissible() is False


def test_translation():
    ident = M([[1, 0], [0, 1]])
    n = M([[3], [4]])
    assert exact.equal(translation(ident, n), n)
    assert exact.equal(translation(M([[2, 0], [0, 4]]), n), M([[Fr(3, 2)], [1]]))
    assert exact.is_zero(translation(M([[1, 2], [3, 4]]), Z(2, 1)))
    assert translation(M([[1], [1]]), M([[1], [0]])) is None                    # inconsistent
    e = translation(M([[1, 1], [2, 2]]), M([[3], [6]]))                          # rank 1: free unknown 0
    assert exact.rows_of(e) == [[3], [0]]
    e2 = translation(M([[0, 1]]), M([[5]]))                                      # the pivot is the second unknown
    assert exact.rows_of(e2) == [[0], [5]]


def test_input_free():
    assert poly([[1]], None, [[0]]).input_free()
    assert poly([[1]], [[0]], [[0]]).input_free()
    p = canonical_of("lure", 1, M([[0]]), Z(1, 1), None, {"kind": "normal-cone", "M": M([[1]]), "N": M([[2]]),
                                                            "F": M([[0]])})
    assert not p.input_free() and exact.equal(p.E, M([[2]]))
    assert comps(SIGN, e=M([[0, 0]])).input_free() and not comps(SIGN, e=M([[0, 1]])).input_free()
    assert comps(SIGN).input_free()


def test_the_polyhedral_fold_of_the_plants_e_and_f():
    """z = H x + E u + F in S = {M z + N0 u + F0 >= 0}: N = M E + N0, F = M F_plant + F0."""
    c = canonical_of("lure", 1, M([[2]]), M([[3]]), None,
                     {"kind": "normal-cone", "M": M([[1], [-1]]), "N": M([[1], [0]]), "F": M([[0], [5]])})
    assert exact.rows_of(c.N) == [[3], [-2]] and exact.rows_of(c.F) == [[3], [2]]
    assert c.E is None                      # (3, -2) is not M E for any E: 1 E = 3 and -E = -2 disagree


def test_canonical_data_is_frozen():
    c = poly([[1]], None, [[0]])
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.kind = "separable"
    assert isinstance(c, Canonical)


SYS = {"form": "lcs", "A": [["1"]], "B": [["1"]], "C": [["1"]], "G": [["1"]], "H": [["1"]], "E": [["1"]],
       "F": [["0"]]}


def _diff(a, b):
    return differences(parse_system(a), parse_system(b))


def test_differences_of_every_kind():
    assert _diff(SYS, SYS) == []
    assert _diff(SYS, {**SYS, "A": [["2"]]}) == ["A"]
    assert _diff(SYS, {**SYS, "C": [["2"]]}) == ["C"]
    assert _diff(SYS, {**SYS, "B": [["2"]]}) == ["B"]
    no_input = {k: v for k, v in SYS.items() if k not in ("B", "E")}
    zero_input = {**SYS, "B": [["0"]], "E": [["0"]]}
    assert _diff(no_input, zero_input) == [] and _diff(zero_input, no_input) == []
    assert _diff(no_input, SYS) != []
    # the same polyhedron written with the map's N instead of the plant's E, and with rows scaled
    as_n = {**SYS, "form": "lure", "E": [["0"]], "mapping": {"kind": "normal-cone", "M": [["2"]], "N": [["2"]],
                                                            "F": ["0"]}}
    assert _diff(SYS, as_n) == []
    other_f = {**as_n, "mapping": {"kind": "normal-cone", "M": [["2"]], "N": [["2"]], "F": ["1"]}}
    assert "constraint set" in _diff(SYS, other_f)[0]
    sign = {**SYS, "form": "lure", "mapping": {"kind": "sign", "amplitude": "1"}}
    assert "set-valued map" in _diff(SYS, sign)[0]
    assert _diff(sign, {**sign, "mapping": {"kind": "sign", "amplitude": "2"}}) == [
        "the set-valued map's kind or parameters"]
    assert _diff(sign, {**sign, "E": [["2"]]}) == ["E (the constraint's input feedthrough)"]
    assert _diff(sign, {**sign, "F": [["1"]]}) == ["F"]
    with_d = {**sign, "D": [["1"]]}
    assert _diff(sign, with_d) == ["D (the feedthrough of (41))"]
    assert _diff(with_d, {**sign, "D": [["0"]]}) == ["D (the feedthrough of (41))"]
    assert _diff(sign, {**sign, "D": [["0"]]}) == []          # D = 0 is no D
    unspecified = {k: v for k, v in sign.items() if k != "mapping"}
    assert "unspecified" in _diff(sign, unspecified)[0]
    # a matrix that differs hides nothing else: the first difference is reported first
    assert _diff(SYS, {**SYS, "A": [["2"]], "G": [["2"]], "H": [["2"]]}) == ["A", "G", "H"]


def test_shapes_where_the_polyhedron_has_more_rows_than_multipliers():
    """r = 2 half-spaces on l = 1 multiplier and k = 3 inputs: every shape the fold and the translation make is
    read off the right dimension (r, l and k all differ)."""
    assert translation(M([[1], [1]]), Z(2, 3)).shape == (1, 3)          # E is l x k, not l x r
    c = canonical_of("lure", 1, M([[1, 0, 2]]), Z(1, 1), None,        # plant E (l x m = 1 x 3), map without N
                     {"kind": "normal-cone", "M": M([[1], [2]]), "N": None, "F": M([[0], [0]])})
    assert c.N.shape == (2, 3) and exact.rows_of(c.N) == [[1, 0, 2], [2, 0, 4]] and c.E.shape == (1, 3)


def test_a_polyhedron_is_compared_row_by_row_past_the_first_rows():
    """Two maps with r = 3 half-spaces on l = 1 that agree on their first row only are different systems."""
    base = {"form": "lure", "A": [["1"]], "B": [["1"]], "C": [["1"]], "G": [["1"]], "H": [["1"]]}
    a = {**base, "mapping": {"kind": "normal-cone", "M": [["1"], ["-1"], ["1"]], "F": ["0", "1", "2"]}}
    b = {**base, "mapping": {"kind": "normal-cone", "M": [["1"], ["-1"], ["1"]], "F": ["0", "2", "2"]}}
    assert _diff(a, a) == [] and _diff(a, b) == [
        "the constraint set S(u) = {z : M z + N u + F >= 0} (mapping M, N, F with E and F)"]
