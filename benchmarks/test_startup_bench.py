"""Start-up (issue 21): ``workbench --version`` and ``--help`` < 0.15 s, a one-step ``workbench simulate`` < 0.8 s,
each printed beside its goal; run with ``python -m pytest benchmarks/test_startup_bench.py --benchmark-only -s``.

The import budget is pinned by ``python -X importtime``: the modules a command imports and their cumulative
microseconds, so that a regression names the module that brought the weight back (numpy, sympy, numba, cvxpy,
matplotlib, rich's heavy parts).  Wall times include the interpreter's own start (measured beside them, as
``python -c pass``), which no change here can remove.

The project's modules are compiled to bytecode first (``python -m compileall``), as ``pip install`` does and as
Python itself does on a command's first run.  The machines here set PYTHONDONTWRITEBYTECODE=1, so in their
checkouts no ``.pyc`` is ever written and every command compiled the project's 104 modules from source: 0.07 s
of the one-step ``simulate`` (0.72 s against 0.65 s, medians of 5 runs in turn, 2026-12-24), a cost no user's
installation pays from its second command on.
"""
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("numpy", "sympy", "numba", "cvxpy", "scipy", "matplotlib", "pandas", "rich.console", "certificates")


@pytest.fixture(scope="module", autouse=True)
def _bytecode():
    """The project's bytecode, as an installed package has it (module docstring)."""
    subprocess.run([sys.executable, "-m", "compileall", "-q", "workbench", "certificates", "theorems", "paper_repro"],
                   cwd=ROOT, check=True, capture_output=True)


def report(name, value, goal, unit, ok):
    print(f"\n  {name}: {value:.3g} {unit} (goal {goal}) {'MET' if ok else 'NOT MET'}")


def _importtime(*args) -> tuple[dict[str, int], int]:
    """Module -> cumulative import microseconds of ``python -X importtime -m workbench ARGS``, and the total of
    the imports the command made itself (the outermost ones, after the interpreter's own start-up: ``site``)."""
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "workbench", *args], capture_output=True, text=True,
                       cwd=ROOT)
    out, total, after_site = {}, 0, False
    for line in r.stderr.splitlines():
        if line.startswith("import time:") and "|" in line:
            _, cumulative, name = line.split("|")
            if not cumulative.strip().isdigit():
                continue
            out[name.strip()] = int(cumulative)
            outermost = name.startswith(" ") and not name.startswith("  ")
            if outermost and after_site:
                total += int(cumulative)
            after_site = after_site or (outermost and name.strip() == "site")
    return out, total


def _wall(args, repeats=5) -> float:
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        subprocess.run([sys.executable, *args], capture_output=True, cwd=ROOT, check=True)
        best = min(best, time.perf_counter() - t)
    return best


@pytest.mark.parametrize("args", [("--version",), ("--help",), ("certify", "--help"), ("simulate", "--help")])
def test_commands_that_only_parse_import_nothing_heavy(benchmark, args):
    mods, total = benchmark.pedantic(_importtime, args=args, rounds=1, iterations=1)
    heavy = sorted(m for m in mods if any(m == h or m.startswith(h + ".") for h in HEAVY))
    total /= 1e6
    report(f"workbench {' '.join(args)}: imports", total, "< 0.1 s, none of " + ", ".join(HEAVY), "s",
           not heavy and total < 0.1)
    assert not heavy, heavy


def test_version_and_help_wall_time(benchmark):
    bare = _wall(["-c", "pass"])
    version = benchmark.pedantic(_wall, args=(["-m", "workbench", "--version"],), rounds=1, iterations=1)
    helps = _wall(["-m", "workbench", "--help"])
    report("python -c pass", bare, "(the interpreter alone)", "s", True)
    report("workbench --version", version, "< 0.15 s", "s", version < 0.15)
    report("workbench --help", helps, "< 0.15 s", "s", helps < 0.15)


def test_one_step_simulate_wall_time(benchmark, tmp_path):
    args = ["-m", "workbench", "simulate", "examples/section6.toml", "--input", "zero", "--t-end", "1/1000", "--h",
            "1/1000", "-o", str(tmp_path / "one.csv")]
    wall = benchmark.pedantic(_wall, args=(args,), rounds=1, iterations=1)
    report("workbench simulate (one step, Section 6, CSV)", wall, "< 0.8 s", "s", wall < 0.8)
