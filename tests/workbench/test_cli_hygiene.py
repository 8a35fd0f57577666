"""The command line as a user meets it: help on every option, --version, standard streams, nothing written
unasked, solver choice and its errors, decimals on screen with exact values in files, honest campaign lines."""
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from workbench.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def _cli(*args, cwd=None, stdin=None):
    return subprocess.run([sys.executable, "-m", "workbench", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, input=stdin)


def _subparsers():
    parser = build_parser()
    action = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return action.choices


@pytest.mark.parametrize("command", sorted(_subparsers()))
def test_every_option_has_help(command):
    sub = _subparsers()[command]
    missing = [a.dest for a in sub._actions if a.dest != "help" and not a.help]
    assert not missing, f"{command}: options without help: {missing}"


def test_negative_control_the_help_check_sees_a_missing_help():
    import argparse
    p = argparse.ArgumentParser()
    p.add_argument("--x")
    assert [a.dest for a in p._actions if a.dest != "help" and not a.help] == ["x"]


def test_version_and_module_entry_point():
    r = _cli("--version")
    assert r.returncode == 0 and re.match(r"workbench \d+\.\d+", r.stdout)
    r = _cli("--help")
    assert r.returncode == 0 and "certify" in r.stdout and "examples" in r.stdout


def test_the_parsers_design_choices_are_the_kernels_and_help_imports_no_kernel():
    """certify's --design choices are spelled in the CLI (workbench.cli.certify.DESIGN_CHOICES) so that the parser
    does not import the kernel; they must be the kernel's registry, in its order.  And --help, in a fresh
    interpreter, imports nothing of the kernel; a KernelError raised by a command is still bad input (exit 2)."""
    from certificates import DESIGN_NAMES
    from workbench.cli.certify import DESIGN_CHOICES

    assert DESIGN_CHOICES == DESIGN_NAMES
    probe = ("import sys; from workbench.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
             "print(sorted(m for m in sys.modules if m == 'certificates' or m.startswith('certificates.')))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"


def test_a_kernel_error_from_a_command_is_bad_input(monkeypatch, capsys):
    """main() matches the kernel's KernelError without importing the kernel up front (workbench.cli._kernel_error)."""
    from certificates import KernelError
    from workbench import cli
    from workbench.cli import verify

    def raises(args):
        raise KernelError("a malformed certificate")

    monkeypatch.setattr(verify, "cmd_verify", raises)
    assert cli.main(["verify", "x.json"]) == 2
    assert "a malformed certificate" in capsys.readouterr().err


def test_theorem_help_lists_every_result():
    from theorems import RESULTS
    r = _cli("theorem", "--help")
    assert all(name in r.stdout for name in RESULTS)


def test_stdin_for_systems_and_certificates(tmp_path):
    text = (EXAMPLES / "section6.toml").read_text()
    r = _cli("certify", "-", "--design", "observer-basic", "-o", "-", "-q", stdin=text, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    cert = r.stdout
    assert json.loads(cert)["status"] == "verified" and not list(tmp_path.iterdir())
    r = _cli("verify", "-", stdin=cert)
    assert r.returncode == 0 and "every claim holds" in r.stdout


def test_simulate_to_stdout_and_binary_formats(tmp_path):
    r = _cli("simulate", EXAMPLES / "section6.toml", "--input", "zero", "--t-end", "1", "--h", "1/10", "-o", "-")
    assert r.returncode == 0 and r.stdout.startswith("t,t_exact,u1,x1,x2") and "wrote <stdout>" in r.stderr
    from workbench.io.trajectories import read_trajectory
    for suffix in (".npz", ".parquet"):
        out = tmp_path / f"t{suffix}"
        r = _cli("simulate", EXAMPLES / "section6.toml", "--input", "zero", "--t-end", "1", "--h", "1/10", "-o", out)
        assert r.returncode == 0, r.stderr
        data = read_trajectory(out)
        assert len(data["t"]) == 12 and data["jump"][1] and data["t_exact"][-1] == 1


def test_quiet_prints_one_line_and_verbose_shows_the_solvers():
    r = _cli("certify", EXAMPLES / "section6.toml", "--design", "observer-basic", "-q")
    assert r.returncode == 0 and r.stdout.count("\n") == 1
    r = _cli("certify", EXAMPLES / "section6.toml", "--design", "observer-basic", "-v")
    assert "solvers:" in r.stdout and "clarabel" in r.stdout


@pytest.mark.parametrize("args, needle", [
    (["--solver", "MOSEK"], "MOSEK is not installed"),
    (["--solver", "BANANA"], "not an SDP solver"),
    (["--solver-opt", "bogus=1"], "bogus"),
    (["--solver-opt", "noequals"], "KEY=VALUE"),
])
def test_solver_errors_are_one_line_exit_2(args, needle, tmp_path):
    r = _cli("certify", EXAMPLES / "section6.toml", "--design", "observer-basic", *args, "-o", tmp_path / "c.json")
    assert r.returncode == 2 and needle in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert not (tmp_path / "c.json").exists()


def test_solver_choice_is_recorded(tmp_path):
    out = tmp_path / "c.json"
    r = _cli("certify", EXAMPLES / "section6.toml", "--design", "observer-basic", "--solver", "scs",
             "--solver-opt", "max_iters=50000", "-o", out)
    assert r.returncode == 0, r.stdout + r.stderr
    sol = json.loads(out.read_text())["provenance"]["solvers"]
    assert sol["tried"] == ["SCS"] and sol["options"] == {"SCS": {"max_iters": 50000}}
    assert "scs" in sol["versions"] and sol["solves"] >= 1 and sol["last"]["solver"] == "SCS"


def test_screen_shows_decimals_and_the_file_exact_values(tmp_path):
    out = tmp_path / "c.json"
    r = _cli("certify", EXAMPLES / "section6.toml", "--design", "closed-loop", "-o", out)
    assert r.returncode == 0
    assert not re.search(r"\d{9,}/\d{9,}", r.stdout), "long exact rationals on screen"
    nu = json.loads(out.read_text())["margins"]["decay_rate_lower"]
    assert "/" in nu


def test_decimal_rounds_bounds_in_their_safe_direction():
    from fractions import Fraction
    from workbench.cli.common import decimal, margin_text
    v = Fraction(999999994, 10 ** 10)          # 0.0999999994
    assert decimal(v, rounding="down") == "~0.0999999" and decimal(v, rounding="up") == "~0.1"
    assert margin_text("lambda_min_Q_lower", v) == "~0.0999999" and margin_text("lambda_max_P_upper", v) == "~0.1"
    assert decimal(Fraction(1, 10)) == "0.1" and decimal(Fraction(1, 3)) == "~0.333333"


def test_campaign_lines_say_n_a_without_a_bound_and_count_honestly(tmp_path):
    r = _cli("theorem", "lemma2", "--examples", "5", "--seed", "1", cwd=tmp_path)
    assert r.returncode == 0 and "discrete bound n/a" in r.stdout
    r = _cli("theorem", "theorem4", "--examples", "50", "--seed", "1", "--negative-control", "--json", cwd=tmp_path)
    res = json.loads(r.stdout)
    assert r.returncode == 0 and res["violations"] == 1 and res["examples"] <= res["asked"] == 50
    assert [p.name for p in tmp_path.iterdir()] == ["counterexample-theorem4-seed1-negative"]


def test_examples_command_lists_and_copies(tmp_path):
    r = _cli("examples")
    assert r.returncode == 0 and "section6.toml" in r.stdout
    assert _cli("examples", "--copy", tmp_path / "ex").returncode == 0
    assert (tmp_path / "ex" / "section6.toml").exists()
    r = _cli("examples", "--copy", tmp_path / "ex")
    assert r.returncode == 2 and "--force" in r.stderr
    assert _cli("examples", "--copy", tmp_path / "ex", "--force").returncode == 0


def test_not_applicable_is_a_real_answer(tmp_path):
    out = tmp_path / "c.json"
    r = _cli("certify", EXAMPLES / "remark5_feedthrough.toml", "--design", "state-feedback", "-o", out)
    assert r.returncode == 1 and "not-applicable" in r.stdout and "matrices.D" in r.stdout
    assert json.loads(out.read_text())["status"] == "not-applicable"
    r = _cli("verify", out)
    assert r.returncode == 1 and "no claim" in r.stdout


@pytest.mark.parametrize("args", [["--version"], ["--help"], ["certify", "--help"], ["simulate", "--help"],
                                  ["theorem", "--help"], ["repro", "--help"]])
def test_parsing_commands_load_no_numerics(args):
    """What only parses its arguments loads none of numpy, sympy, numba, cvxpy, scipy, matplotlib (their import is
    most of a command's start-up; benchmarks/test_startup_bench.py times it).  Control: a real command loads them."""
    import subprocess
    import sys
    probe = ("import runpy, sys; sys.argv = ['workbench'] + sys.argv[1:]\n"
             "try:\n    runpy.run_module('workbench', run_name='__main__')\nexcept SystemExit:\n    pass\n"
             "heavy = sorted(m for m in ('numpy', 'sympy', 'numba', 'cvxpy', 'scipy', 'matplotlib') if m in sys.modules)\n"
             "print('HEAVY', ' '.join(heavy), file=sys.stderr)")
    r = subprocess.run([sys.executable, "-c", probe, *args], capture_output=True, text=True)
    assert "HEAVY \n" in r.stderr or r.stderr.rstrip().endswith("HEAVY"), r.stderr[-300:]
    if args == ["--version"]:
        r = subprocess.run([sys.executable, "-c", probe, "verify", "examples/section6.paper-witness.cert.json"],
                           capture_output=True, text=True, cwd=str(__import__("pathlib").Path(__file__).parents[2]))
        assert "sympy" in r.stderr.splitlines()[-1]


@pytest.mark.parametrize("good", [True, False])
def test_simulate_pauses_the_cyclic_collector_and_restores_it(good, tmp_path, monkeypatch, capsys):
    """The collector is off while the command runs (workbench.cli.simulate.cmd_simulate) and on again after it,
    whether the command succeeded or failed on bad input; where it was off before, it stays off."""
    import gc

    from workbench import cli
    from workbench.cli import simulate as sim

    seen = []
    real = sim._simulate

    def watched(args):
        seen.append(gc.isenabled())
        return real(args)

    monkeypatch.setattr(sim, "_simulate", watched)
    args = ["simulate", str(EXAMPLES / "section6.toml"), "--input", "section6", "--t-end",
            "1/100" if good else "-1", "--h", "1/1000", "-o", str(tmp_path / "t.csv"), "-q"]
    assert gc.isenabled()
    assert cli.main(args) == (0 if good else 2)
    assert seen == [False] and gc.isenabled()
    gc.disable()
    try:
        cli.main(args)
        assert not gc.isenabled()
    finally:
        gc.enable()
