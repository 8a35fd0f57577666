"""System files: exact reading and one clear error per bad input."""
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from workbench import InputError, load_system, system_from_arrays, system_from_statespace

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
GOOD = """name = "t"
form = "lcs"
[matrices]
A = [["0.1", 0.1], [3, "2/7"]]
G = [[-1], [1]]
H = [[-1, 1]]
C = [[2, 2]]
"""


def test_decimals_are_exact(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(GOOD)
    s = load_system(f)
    from certificates import exact
    assert exact.rows_of(s.A) == [[Fraction(1, 10), Fraction(1, 10)], [Fraction(3), Fraction(2, 7)]]


@pytest.mark.parametrize("name", ["section6.toml", "example1.toml", "diode_circuit.toml", "relay_oscillator.json",
                                  "example1_relay.toml"])
def test_examples_load(name):
    s = load_system(EXAMPLES / name)
    assert s.n >= 2 and s.l >= 1


@pytest.mark.parametrize("edit, key", [
    (lambda t: t.replace('["0.1", 0.1]', '["__import__(\'os\')", 0.1]'), "matrices.A"),
    (lambda t: t.replace('["0.1", 0.1]', '[nan, 0.1]'), "matrices.A"),
    (lambda t: t.replace('["0.1", 0.1]', '[inf, 0.1]'), "matrices.A"),
    (lambda t: t.replace('H = [[-1, 1]]', 'H = [[-1, 1, 3]]'), "matrices.H"),
    (lambda t: t.replace('G = [[-1], [1]]', 'G = [[-1], [1], [2]]'), "matrices.G"),
    (lambda t: t.replace('G = [[-1], [1]]', 'G = [[0], [0]]'), "matrices.G"),
    (lambda t: t.replace('C = [[2, 2]]', ''), "matrices.C"),
    (lambda t: t.replace('form = "lcs"', 'form = "xyz"'), "form"),
    (lambda t: t + "[initail]\nx0 = [1, 2]\n", "initail"),
    (lambda t: t + "[initial]\nx0 = [1, 2, 3]\n", "initial.x0"),
    (lambda t: t.replace("[matrices]", "[matrices\n"), None),
])
def test_bad_input_names_the_key(tmp_path, edit, key):
    f = tmp_path / "s.toml"
    f.write_text(edit(GOOD))
    with pytest.raises(InputError) as info:
        load_system(f)
    msg = str(info.value)
    assert str(f) in msg and "\n" not in msg
    if key:
        assert key in msg


def test_malformed_json(tmp_path):
    f = tmp_path / "s.json"
    f.write_text('{"matrices": {"A": [[1]]')
    with pytest.raises(InputError, match="malformed JSON"):
        load_system(f)


def test_from_arrays_and_statespace_agree():
    control = pytest.importorskip("control")
    A = np.array([[0.1, 0.1], [0.3, 0.1]]); B = np.array([[1.0], [2.0]]); C = np.array([[2.0, 2.0]])
    G = [[-1], [1]]; H = [[-1, 1]]
    s1 = system_from_arrays(A, G, H, C, B=B)
    s2 = system_from_statespace(control.ss(A, B, C, 0), G, H)
    from certificates import exact
    assert exact.rows_of(s1.A) == exact.rows_of(s2.A) == [[Fraction(1, 10), Fraction(1, 10)],
                                                          [Fraction(3, 10), Fraction(1, 10)]]


@pytest.mark.parametrize("name", ["section6.toml", "remark5_feedthrough.toml"])
def test_the_matrices_table_a_counterexample_writes_reads_back_exactly(name, tmp_path):
    """workbench.io.counterexamples.matrices_toml (counterexample files, the benchmarks' users' files): the
    [matrices] table it writes reads back as the same exact matrices, D included where the system has one."""
    from workbench.io.counterexamples import matrices_toml

    s = load_system(EXAMPLES / name)
    form = f'form = "{s.form}"'
    mapping = '[mapping]\nkind = "saturation"' if s.form == "lure" else ""
    path = tmp_path / "again.toml"
    path.write_text("\n".join([form, ""] + matrices_toml(s) + ["", mapping, ""]))
    again = load_system(path)
    for key in ("A", "B", "C", "G", "H", "E", "F", "D"):
        assert (getattr(again, key) is None) == (getattr(s, key) is None), key
        if getattr(s, key) is not None:
            assert getattr(again, key) == getattr(s, key), key


def test_float_views_are_each_entry_rounded_once_and_fresh_arrays():
    """System.num: every entry the nearest double of the exact one (Python's correctly rounded int division, here
    on entries whose double is known), each call a new array, so that writing to one leaves the next alone."""
    from fractions import Fraction as Fr

    from workbench import system_from_arrays
    third = Fr(1, 3)
    s = system_from_arrays([[third, Fr(-2, 7)], [Fr(10) ** 30 + 1, Fr(1, 10 ** 20)]], [[1], [0]], [[1, 0]], [[0, 1]])
    a = s.num("A")
    assert a.tolist() == [[1 / 3, -2 / 7], [1e30, 1e-20]] and a.shape == (2, 2) and s.num("E").shape == (1, 1)
    a[0, 0] = 99.0
    assert s.num("A")[0, 0] == 1 / 3
    assert s.num("A") is not s.num("A")


def _rational_rows(draw, r, c):
    from hypothesis import strategies as st
    return [[Fraction(draw(st.integers(-9, 9)), draw(st.integers(1, 9))) for _ in range(c)] for _ in range(r)]


def test_exact_matrices_give_the_system_their_rows_give():
    """system_from_arrays takes DomainMatrix arguments as they are (the campaigns build their systems from them):
    the same System as from their rows, E and F included, on drawn shapes and entries."""
    from hypothesis import given, strategies as st
    from certificates import exact

    @given(st.data())
    def check(data):
        n, l_dim, p, m = (data.draw(st.integers(1, 4)) for _ in range(4))
        l_dim = min(l_dim, n)
        rows = {"A": _rational_rows(data.draw, n, n), "H": _rational_rows(data.draw, l_dim, n),
                "C": _rational_rows(data.draw, p, n), "B": _rational_rows(data.draw, n, m),
                "E": _rational_rows(data.draw, l_dim, m), "F": _rational_rows(data.draw, l_dim, 1)}
        rows["G"] = [[Fraction(int(i == j)) for j in range(l_dim)] for i in range(n)]      # full column rank
        form = data.draw(st.sampled_from(["lcs", "lure"]))
        kw = {k: rows[k] for k in ("B", "E")}
        from_rows = system_from_arrays(rows["A"], rows["G"], rows["H"], rows["C"], F=[r[0] for r in rows["F"]],
                                       form=form, **kw)
        mats = {k: exact.matrix(v) for k, v in rows.items()}
        from_exact = system_from_arrays(mats["A"], mats["G"], mats["H"], mats["C"], B=mats["B"], E=mats["E"],
                                        F=mats["F"], form=form)
        assert from_exact == from_rows
    check()


def test_exact_matrices_pass_the_file_checks():
    """The checks a system file's matrices pass apply to DomainMatrix arguments too: G's column rank, the float
    range of every entry, the shapes, the domain (negative controls of the pass-through)."""
    from sympy import RR, ZZ
    from sympy.polys.matrices import DomainMatrix
    from certificates import exact
    A, H, C = exact.matrix([[1, 0], [0, 1]]), exact.matrix([[1, 1]]), exact.matrix([[1, 0]])
    with pytest.raises(InputError, match="full column rank"):
        system_from_arrays(A, exact.matrix([[0], [0]]), H, C)
    with pytest.raises(InputError, match=r"matrices\.A.*entry \(0, 0\)"):
        system_from_arrays(exact.matrix([[Fraction(10) ** 400, 0], [0, 1]]), exact.matrix([[1], [0]]), H, C)
    with pytest.raises(InputError, match=r"matrices\.H.*expected 1x2"):
        system_from_arrays(A, exact.matrix([[1], [0]]), exact.matrix([[1, 1, 1]]), C)
    with pytest.raises(InputError, match=r"matrices\.A.*not over QQ"):
        system_from_arrays(DomainMatrix([[RR(1), RR(0)], [RR(0), RR(1)]], (2, 2), RR), exact.matrix([[1], [0]]), H, C)
    ints = DomainMatrix([[ZZ(1), ZZ(0)], [ZZ(0), ZZ(1)]], (2, 2), ZZ)          # integers are rationals
    assert system_from_arrays(ints, exact.matrix([[1], [0]]), H, C).A == A
    assert system_from_arrays(A.to_sparse(), exact.matrix([[1], [0]]), H, C).A.rep.fmt == "dense"   # as exact.matrix
