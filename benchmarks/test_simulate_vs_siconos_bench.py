"""Issue 21, item 5: ``workbench simulate`` (the whole command, as a user runs it) against Siconos 4.4's time
loop, each ratio printed beside its goal of 10x:

* Section 6 (plant and the paper's observer, h = 1e-3): the variable part, the command at T = 150 minus the
  command at T = 15 (the median of 5 differences, each of two runs in turn), writing CSV and writing NPZ, against
  the same difference of Siconos's loop;
* Section 6 at h = 1e-4, T = 150 (1.5M steps), writing NPZ: the whole command against Siconos's loop;
* the 64-state LCS with 48 complementarity pairs at T = 20, h = 1e-3 (20,000 steps), written as a user's system
  file (its decimal entries as exact fractions): the whole command writing NPZ against Siconos's loop given the same step average
  of the input (``input_average``), and the two trajectories' largest difference.

Siconos's figure is its time loop alone (its model set-up excluded), so every ratio is conservative.  Each of our
other figures is the median of three runs; with the command's start-up (interpreter, numpy, sympy, numba's cached
loop) printed beside it, the one-step command, which no loop speed removes.

    python -m pytest benchmarks/test_simulate_vs_siconos_bench.py --benchmark-only -s
"""
import statistics
import subprocess
import sys
import time
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest

from workbench.crosscheck import siconos_bridge

ROOT = Path(__file__).resolve().parents[1]
EX = ROOT / "examples"
GOAL = 10.0

pytestmark = pytest.mark.skipif(not siconos_bridge.available(), reason=siconos_bridge.why_unavailable())


def report(name, value, goal, unit, ok):
    print(f"\n  {name}: {value:.3g} {unit} (goal {goal}) {'MET' if ok else 'NOT MET'}")


def _command(args, rounds=3) -> float:
    """Median wall seconds of ``workbench ARGS`` run as a user would (a fresh process each time)."""
    times = []
    for _ in range(rounds):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "workbench", *args], check=True, capture_output=True)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _section6(t_end, h, out) -> list[str]:
    return ["simulate", str(EX / "section6.toml"), "--input", "section6", "--t-end", str(t_end), "--h", h,
            "--observer", str(EX / "section6.paper-witness.cert.json"), "-o", str(out), "-q"]


def _variable_part(long_args, short_args, pairs=5) -> tuple[float, float, float]:
    """(median paired difference, median long, median short) of ``pairs`` runs of the long and the short command
    in turn: each difference is taken between two runs a few seconds apart, so that the machine's drift between
    a block of long runs and a block of short ones (seen here: 0.4 s one hour, 0.7 s the next) does not enter."""
    longs, shorts = [], []
    for _ in range(pairs):
        longs.append(_command(long_args, rounds=1))
        shorts.append(_command(short_args, rounds=1))
    diffs = [a - b for a, b in zip(longs, shorts)]
    return statistics.median(diffs), statistics.median(longs), statistics.median(shorts)


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_section6_variable_part(benchmark, suffix, tmp_path):
    out = tmp_path / f"t{suffix}"
    _command(_section6(15, "1/1000", out), rounds=1)               # numba's cache loaded once
    diff, long, short = benchmark.pedantic(_variable_part, args=(_section6(150, "1/1000", out),
                                                                  _section6(15, "1/1000", out)), rounds=1,
                                           iterations=1)
    one = _command(_section6("1/1000", "1/1000", out))
    s_long = siconos_bridge.run_section6(F(1, 1000), 150, 1, 100)["seconds"]
    s_short = siconos_bridge.run_section6(F(1, 1000), 15, 1, 100)["seconds"]
    ratio = (s_long - s_short) / diff
    benchmark.extra_info.update(ours_150=long, ours_15=short, ours_difference=diff, one_step=one,
                                siconos_150=s_long, siconos_15=s_short, ratio=ratio)
    print(f"\n  ours: T = 150 {long:.2f} s, T = 15 {short:.2f} s (medians of 5 in turn; the median difference "
          f"{diff:.2f} s), one step {one:.2f} s; Siconos's loop: T = 150 {s_long:.2f} s, T = 15 {s_short:.2f} s")
    report(f"Section 6, h = 1e-3, (T = 150) - (T = 15), {suffix}: Siconos's loop / our command", ratio,
           f">= {GOAL:g}", "x", ratio >= GOAL)


def test_section6_fine_step_npz(benchmark, tmp_path):
    out = tmp_path / "t.npz"
    _command(_section6("1/1000", "1/1000", out), rounds=1)
    ours = benchmark.pedantic(_command, args=(_section6(150, "1/10000", out), 1), rounds=1, iterations=1)
    one = _command(_section6("1/10000", "1/10000", out))
    theirs = siconos_bridge.run_section6(F(1, 10000), 150, 1, 100)["seconds"]
    ratio = theirs / ours
    benchmark.extra_info.update(ours=ours, one_step=one, siconos=theirs, ratio=ratio)
    print(f"\n  ours {ours:.2f} s (one step: {one:.2f} s), Siconos's loop {theirs:.2f} s")
    report("Section 6, h = 1e-4, T = 150 (1.5M steps), NPZ: Siconos's loop / our whole command", ratio,
           f">= {GOAL:g}", "x", ratio >= GOAL)


def _lcs_files(tmp_path):
    """The 48-pair LCS as a user's system file (its decimals as exact p/q strings) and its input file (u = 1)."""
    from workbench.io.counterexamples import matrices_toml
    from workbench.strategies import many_contact_lcs

    s, x0, u = many_contact_lcs()
    text = ['name = "64 states, 48 contacts"', 'form = "lcs"', ""] + matrices_toml(s)
    text += ["", "[initial]", "x0 = [" + ", ".join(f'"{v}"' for v in x0) + "]", "", "[mapping]",
             'kind = "complementarity"', ""]
    system = tmp_path / "lcs48.toml"
    system.write_text("\n".join(text))
    inp = tmp_path / "u.toml"
    inp.write_text("[[piece]]\nstart = 0\nvalue = [1]\n")
    return s, x0, u, system, inp


def test_48_pair_lcs_whole_command(benchmark, tmp_path):
    s, x0, u, system, inp = _lcs_files(tmp_path)
    out, scratch = tmp_path / "lcs.npz", tmp_path / "one.npz"
    args = lambda T, o: ["simulate", str(system), "--input", str(inp), "--t-end", str(T), "--h", "1/1000", "-o",
                         str(o), "-q"]
    _command(args("1/1000", scratch), rounds=1)
    ours = benchmark.pedantic(_command, args=(args(20, out),), rounds=1, iterations=1)
    one = _command(args("1/1000", scratch))
    res = siconos_bridge.run_lcs(s.num("A"), s.num("B"), s.num("G"), s.num("H"), s.num("E"), s.num("F"),
                                 [float(v) for v in x0], u, h=F(1, 1000), t_end=20, input_average=True)
    with np.load(out) as z:
        ours_x = np.column_stack([z[f"x{i + 1}"] for i in range(s.n)])[z["jump"] == 0]
    theirs = np.array(res["x"])
    rel = float(np.max(np.abs(ours_x - theirs)) / np.max(np.abs(theirs)))
    ratio = res["seconds"] / ours
    benchmark.extra_info.update(ours=ours, one_step=one, siconos=res["seconds"], ratio=ratio, rel_diff=rel)
    print(f"\n  ours {ours:.2f} s (one step: {one:.2f} s), Siconos's loop {res['seconds']:.2f} s, "
          f"max |x - x_siconos| / max |x| = {rel:.2g}")
    report("48-pair LCS, T = 20, h = 1e-3, NPZ: Siconos's loop / our whole command", ratio, f">= {GOAL:g}", "x",
           ratio >= GOAL)
    assert rel <= 1e-8
