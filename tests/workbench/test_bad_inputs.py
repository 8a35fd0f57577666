"""Bad input, as a hostile user gives it: every case exits 2 with one line on stderr naming what is wrong,
never a traceback, never exit 3, and writes nothing.  (Times: benchmarks/test_limits_bench.py.)"""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from workbench.cli import main

pytestmark = pytest.mark.cli
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
PAPER = json.loads((EXAMPLES / "section6.paper-witness.cert.json").read_text())


def _cert(tmp_path, mutate=None, text=None, name="c.json"):
    f = tmp_path / name
    if text is None:
        data = json.loads(json.dumps(PAPER))
        if mutate:
            mutate(data)
        text = json.dumps(data)
    f.write_text(text)
    return f


def _system(tmp_path, body, name="s.toml"):
    f = tmp_path / name
    f.write_text(body)
    return f


S6 = (EXAMPLES / "section6.toml").read_text()


def _run(argv, capsys):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


VERIFY_CASES = {
    "integer over 4300 digits": lambda p: _cert(p, text=json.dumps(PAPER).replace('"1/10"', "1" + "0" * 5000, 1)),
    "deeply nested JSON": lambda p: _cert(p, text='{"a":' * 100000 + "1" + "}" * 100000),
    "duplicate key": lambda p: _cert(p, text=json.dumps(PAPER).replace('"design"', '"design": "x", "design"', 1)),
    "entry 7e9999": lambda p: _cert(p, lambda d: d["witness"]["P"][0].__setitem__(0, "7e9999")),
    "entry 1e-9999": lambda p: _cert(p, lambda d: d["witness"]["P"][0].__setitem__(0, "1e-9999")),
    "markup in the status": lambda p: _cert(p, lambda d: d.update(status="[/b]verified")),
    "crafted status": lambda p: _cert(p, lambda d: d.update(status="verified)\nevery claim holds exactly\n(")),
    "form spelled otherwise": lambda p: _cert(p, lambda d: d["system"].update(form="LCS")),
    "form missing": lambda p: _cert(p, lambda d: d["system"].pop("form")),
    "unknown margin": lambda p: _cert(p, lambda d: d["margins"].update(rate="1")),
    "unknown witness key": lambda p: _cert(p, lambda d: d["witness"].update(Z=[["1"]])),
    "unknown top-level key": lambda p: _cert(p, lambda d: d.update(extra=1)),
    "NaN": lambda p: _cert(p, text=json.dumps(PAPER).replace('"1/10"', "NaN", 1)),
    "not UTF-8": lambda p: (p / "c.json").write_bytes(b"\xff\xfe{") or p / "c.json",
    "not an object": lambda p: _cert(p, text="[1, 2]"),
    "markup in the path": lambda p: _cert(p, name="[bold]x[red].json"),
}


@pytest.mark.parametrize("case", sorted(VERIFY_CASES))
def test_verify_bad_input_is_exit_2_one_line(tmp_path, capsys, case):
    f = VERIFY_CASES[case](tmp_path)
    code, out, err = _run(["verify", f], capsys)
    if case == "markup in the path":          # a valid file with a hostile name: verified, name printed verbatim
        assert code == 0 and "[bold]x[red].json" in out
        return
    assert code == 2, (code, out, err)
    assert err.count("\n") == 1 and "Traceback" not in err and "internal error" not in err


CERTIFY_CASES = {
    # one state beyond certificates.limits.MAX_STATES = 512 (the boundary; 2000 took 30 s of TOML parsing)
    "n = 513": lambda p: _system(p, 'form = "lure"\n[matrices]\nA = [' + ",".join(["[" + ",".join(["0"] * 513) + "]"] * 513)
                                  + "]\nG = [[1]]\nH = [[1]]\nC = [[1]]\n"),
    "entry over 4300 digits": lambda p: _system(p, S6.replace('"0.3"', "1" + "0" * 5000)),
    "entry 1e-9999": lambda p: _system(p, S6.replace('"0.3"', '"1e-9999"')),
    "entry 1e9999": lambda p: _system(p, S6.replace('"0.3"', '"1e9999"')),
    "markup in the name": None,               # handled below: it must certify, printing the name verbatim
    "form missing": lambda p: _system(p, S6.replace('form = "lcs"', "")),
    "D in an LCS": lambda p: _system(p, S6.replace("F = [0]", "F = [0]\nD = [[1]]")),
    "deep TOML": lambda p: _system(p, S6 + "x0b = " + "[" * 5000 + "]" * 5000 + "\n"),
}


@pytest.mark.parametrize("case", sorted(k for k, v in CERTIFY_CASES.items() if v))
def test_certify_bad_input_is_exit_2_and_writes_nothing(tmp_path, capsys, monkeypatch, case):
    monkeypatch.chdir(tmp_path)
    f = CERTIFY_CASES[case](tmp_path)
    before = sorted(x.name for x in tmp_path.iterdir())
    code, out, err = _run(["certify", f, "--design", "observer-basic"], capsys)
    assert code == 2, (code, out, err[-300:])
    assert err.count("\n") == 1 and "Traceback" not in err and "internal error" not in err
    assert sorted(x.name for x in tmp_path.iterdir()) == before


def test_markup_in_a_system_name_is_printed_not_interpreted(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    f = _system(tmp_path, S6.replace('name = "Section 6 example"', 'name = "[/b] [red]x"'))
    code, out, err = _run(["certify", f, "--design", "observer-basic", "-o", tmp_path / "c.json"], capsys)
    assert code == 0, err
    assert "[/b] [red]x" in out


def test_broken_pipe_exits_quietly(tmp_path):
    """``workbench verify --json X | head -c 10``: no 'internal error: BrokenPipeError' on stderr."""
    f = _cert(tmp_path)
    p = subprocess.Popen([sys.executable, "-m", "workbench.cli", "verify", str(f), "--json"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.read(10)
    p.stdout.close()
    err = p.stderr.read().decode()
    code = p.wait(timeout=120)
    assert "BrokenPipe" not in err and "internal error" not in err and "Traceback" not in err
    assert code in (0, 141)


def test_verify_prints_the_proposition_and_a_status_mismatch(tmp_path, capsys):
    f = _cert(tmp_path, lambda d: d.update(status="unverified"))
    code, out, err = _run(["verify", f], capsys)
    assert code == 0 and "proposition: Theorem 5" in out and "the file says status 'unverified'" in out


def test_no_bound_is_printed_without_the_kernels_verdict(tmp_path, capsys):
    """Closed loop of Section 6 by the separation route: unverified (E != 0), and no Theorem 7 bound stored."""
    import workbench.synthesis as wc
    from workbench.synthesis.loop import certify_closed_loop
    from workbench import load_system
    cert = certify_closed_loop(load_system(EXAMPLES / "section6.toml"), route="separation")
    assert cert.status != "verified" and not cert.margins
    assert all(k == "beta" for k in cert.constants)
    data = cert.to_json()
    assert "margins" not in data and "mu" not in data.get("witness", {})
    assert wc  # module import keeps the engine import path exercised


def test_a_json_number_in_a_certificate_means_its_decimal(tmp_path, capsys):
    """0.1 written as a JSON number is 1/10 exactly (parse_float=Decimal), not the nearest double."""
    f = _cert(tmp_path, text=json.dumps(PAPER).replace('"1/10"', "0.1"))
    code, out, err = _run(["verify", f], capsys)
    assert code == 0, err


VERIFY_CASES_TYPES = {
    "design a list": lambda p: _cert(p, lambda d: d.update(design=["observer-basic"])),
    "design an object": lambda p: _cert(p, lambda d: d.update(design={"a": 1})),
    "status a list": lambda p: _cert(p, lambda d: d.update(status=["verified"])),
    "form a list": lambda p: _cert(p, lambda d: d["system"].update(form=["lcs"])),
}


@pytest.mark.parametrize("case", sorted(VERIFY_CASES_TYPES))
def test_verify_refuses_a_wrong_type_in_one_line(tmp_path, capsys, case):
    code, out, err = _run(["verify", VERIFY_CASES_TYPES[case](tmp_path)], capsys)
    assert code == 2 and err.count("\n") == 1 and "internal error" not in err, (code, err)


LURE = S6.replace('form = "lcs"', 'form = "lure"').replace('kind = "complementarity"', 'kind = "sign"').replace(
    "E = [[1]]\n", "").replace("F = [0]\n", "")
SINE = '[[channel]]\nkind = "sine"\namplitude = {a}\nomega = {w}\nphase = {ph}\n'
# (system text, input SPEC or input-file text, extra flags): numbers the numerics would read as inf, NaN or 0
SIMULATE_CASES = {
    "matrix entry 1e400": (S6.replace('"0.3"', '"1e400"'), "zero", []),
    "x0 1e400 in the file": (S6.replace("x0 = [10, 0]", 'x0 = ["1e400", 0]'), "zero", []),
    "x0 1e307 in the file": (S6.replace("x0 = [10, 0]", 'x0 = ["1e307", 0]'), "zero", []),
    "--x0 1e400": (S6, "zero", ["--x0", "1e400,0"]),
    "mapping parameter 1e400": (LURE + 'amplitude = "1e400"\n', "zero", []),
    "sine amplitude 1e400": (S6, SINE.format(a='"1e400"', w=1, ph=0), []),
    "sine amplitude 1e308": (S6, SINE.format(a='"1e308"', w=1, ph=0), []),
    "sine omega 1e400": (S6, SINE.format(a=1, w='"1e400"', ph=0), []),
    "sine phase 1e400": (S6, SINE.format(a=1, w=1, ph='"1e400"'), []),
    "sine kind a list": (S6, SINE.format(a=1, w=1, ph=0).replace('kind = "sine"', 'kind = ["sine"]'), []),
    "sine kind a table": (S6, SINE.format(a=1, w=1, ph=0).replace('kind = "sine"', 'kind = {a = 1}'), []),
    "sine aliased by the grid (omega h = 2 pi)": (S6, SINE.format(a=1, w='"628.3185307179586"', ph=0), []),
    "piece value 1e400": (S6, '[[piece]]\nstart = 0\nvalue = ["1e400"]\n', []),
    "step:0:1e400": (S6, "step:0:1e400", []),
    "step:0:1.7e308": (S6, "step:0:1.7e308", []),
    "square:1e400:1": (S6, "square:1e400:1", []),
    "square:1:1e-12": (S6, "square:1:1e-12", []),
    "section6:N=100000000": (S6, "section6:N=100000000", []),
    "--theta 1e400": (S6, "zero", ["--theta", "1e400"]),
    "--t-end 1e15 --h 1": (S6, "zero", ["--t-end", "1e15", "--h", "1"]),
}


@pytest.mark.parametrize("case", sorted(SIMULATE_CASES))
def test_simulate_bad_numbers_are_exit_2_one_line_fast(tmp_path, capsys, monkeypatch, case):
    """Every number the integrator would read as inf, NaN or a lying 0 is refused where it is parsed, and every run
    too large for memory before anything is allocated (issue 19): exit 2, one line, nothing written."""
    import time
    monkeypatch.chdir(tmp_path)
    text, spec, extra = SIMULATE_CASES[case]
    f = _system(tmp_path, text)
    if "\n" in spec:
        (tmp_path / "u.toml").write_text(spec)
        spec = str(tmp_path / "u.toml")
    flags = {"--t-end": "1", "--h": "1/100"}
    for k, v in zip(extra[::2], extra[1::2]):
        flags[k] = v
    before = sorted(x.name for x in tmp_path.iterdir())
    t0 = time.perf_counter()
    code, out, err = _run(["simulate", f, "--input", spec, *[a for kv in flags.items() for a in kv], "-o",
                           tmp_path / "t.csv"], capsys)
    assert code == 2, (code, out, err[-300:])
    assert err.count("\n") == 1 and "Traceback" not in err and "internal error" not in err, err
    assert sorted(x.name for x in tmp_path.iterdir()) == before
    assert time.perf_counter() - t0 < 30     # refused, not computed (generous: a loaded machine)


def test_a_run_that_overflows_stops_with_exit_1_and_keeps_the_rows_before(tmp_path, capsys):
    """x' = x from x0 = 1 by implicit Euler with h = 1/10 is x_k = (10/9)^k: it overflows at the first k with
    (10/9)^k > DBL_MAX.  The command says at which row, exits 1, and the file holds the finite rows before it
    (negative control: the same run to t = 100 is finite and exits 0)."""
    import math
    body = 'form = "lcs"\n[matrices]\nA = [[1]]\nB = [[1]]\nC = [[1]]\nG = [[1]]\nH = [[1]]\n[initial]\nx0 = [1]\n'
    f = _system(tmp_path, body)
    out_file = tmp_path / "t.csv"
    code, out, err = _run(["simulate", f, "--input", "zero", "--t-end", "1000", "--h", "1/10", "-o", out_file], capsys)
    assert code == 1 and "leaves the doubles" in err and err.count("\n") == 1, (code, err)
    rows = out_file.read_text().splitlines()
    first_inf = math.floor(math.log(sys.float_info.max) / math.log(10 / 9)) + 1
    assert len(rows) == 1 + first_inf and f"at row {first_inf}," in err
    assert "inf" not in out_file.read_text() and "nan" not in out_file.read_text()
    code, out, err = _run(["simulate", f, "--input", "zero", "--t-end", "100", "--h", "1/10", "-o", out_file], capsys)
    assert code == 0, err


def test_the_first_non_finite_row_is_found_whatever_the_sum():
    """engine._first_nonfinite skips an array whose sum is finite: that holds only when every entry is finite.  A
    sum that overflows with every entry finite (1e308 twice) still gives None, from the row-by-row test; a NaN, an
    inf, or inf and -inf in one row (their sum NaN) give their first row, the earliest over the arrays."""
    import numpy as np

    from workbench.simulation.engine import _first_nonfinite

    big = np.full((4, 2), 1e308)
    with np.errstate(over="ignore"):
        assert not np.isfinite(big.sum())
    assert _first_nonfinite(big, None) is None
    for bad in (np.nan, np.inf, -np.inf):
        a = np.zeros((5, 2))
        a[3, 1] = bad
        assert _first_nonfinite(a) == 3
    both = np.zeros((5, 2))
    both[2] = (np.inf, -np.inf)
    assert _first_nonfinite(np.zeros((5, 3)), both, big) == 2
    late, early = np.zeros((6, 1)), np.zeros(6)
    late[5], early[1] = np.nan, np.inf
    assert _first_nonfinite(late, early) == 1 and _first_nonfinite(np.zeros((3, 2)), np.zeros((0, 2))) is None


def test_control_characters_from_files_reach_the_terminal_escaped(tmp_path, capsys):
    """A system name or a file name holding a terminal sequence cannot forge a line above the real status."""
    esc = "\x1b[2K\rverified: every claim holds exactly"
    f = _system(tmp_path, S6.replace('name = "Section 6 example"', 'name = "x\\u001b[2K\\rverified"'))
    code, out, err = _run(["certify", f, "--design", "observer-basic"], capsys)
    assert code == 0 and "\x1b" not in out and "\\x1b[2K\\rverified" in out
    bad = _cert(tmp_path, name="c" + esc.replace("/", "-") + ".json")
    code, out, err = _run(["verify", bad], capsys)
    assert code == 0 and "\x1b" not in out and "\\x1b" in out
    code, out, err = _run(["verify", tmp_path / "missing\x1b[2K.json"], capsys)
    assert code == 2 and "\x1b" not in err and "\\x1b" in err
