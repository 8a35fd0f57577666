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
