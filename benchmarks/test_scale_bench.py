"""Benchmarks of issue 12 (scale), each figure printed beside its goal; run with
``python -m pytest benchmarks/test_scale_bench.py --benchmark-only -s``.

Every case is built the way users' data look (decimal entries, dense matrices), and every ratio is measured
in the same run as what it compares.  Goals (2-core machine): certify n = 60 extended < 30 s and n = 100 basic
< 120 s, peak memory < 2 GB; verify n = 200 < 2 s and n = 400 < 15 s; the 48-pair LCS >= 5x Siconos's time
loop and within 1e-8 of it; ``workbench simulate`` on Section 6 (h = 1e-3, T = 150, writing the file)
>= 10x Siconos's loop; ``workbench theorem theorem5 --workers 2`` >= 1.8x ``--workers 1`` on 1000 examples (a
campaign with the exact-reference checks, about 0.16 s per example), same result.
"""
import json
import subprocess
import sys
import time
from decimal import Decimal
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest

from workbench.crosscheck import siconos_bridge

ROOT = Path(__file__).resolve().parents[1]


def report(name, value, goal, unit, ok):
    print(f"\n  {name}: {value:.3g} {unit} (goal {goal}) {'MET' if ok else 'NOT MET'}")


CERTIFY = """
import resource, sys, time
from workbench import certify
from workbench.strategies import decimal_observer_problem
n, design = int(sys.argv[1]), sys.argv[2]
s = decimal_observer_problem(n, extended=design == "observer-extended", seed=n)
t = time.perf_counter()
c = certify(s, design)
print(c.status, time.perf_counter() - t, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


@pytest.mark.parametrize("n,design,goal", [(60, "observer-extended", 30), (100, "observer-basic", 120)])
def test_certify_users_data(benchmark, n, design, goal):
    def run():
        out = subprocess.run([sys.executable, "-c", CERTIFY, str(n), design], capture_output=True, text=True,
                             check=True).stdout.split()
        return out[0], float(out[1]), int(out[2]) / 1024
    status, seconds, mb = benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info.update(status=status, seconds=seconds, peak_mb=mb)
    assert status == "verified"
    report(f"certify n={n} {design} (decimal data)", seconds, f"< {goal} s", "s", seconds < goal)
    report(f"certify n={n} {design} peak memory", mb, "< 2048 MB", "MB", mb < 2048)


@pytest.mark.parametrize("n,goal", [(200, 2), (400, 15)])
def test_verify_at_scale(benchmark, n, goal):
    from certificates import exact, verify_certificate
    from certificates.checks import lyapunov_q
    from workbench.strategies import grid_observer_problem
    from workbench.synthesis.certificate import Certificate

    system, p0, l0 = grid_observer_problem(n, seed=100 + n)
    q = lyapunov_q(system.A - l0 * system.C, p0)
    cert = Certificate(design="observer-basic", status="verified", system=system,
                       witness={"P": p0, "L": l0, "K": exact.zeros(system.l, system.p), "Q": q})
    data = json.loads(json.dumps(cert.to_json()), parse_float=Decimal)
    verdict = benchmark.pedantic(verify_certificate, args=(data,), rounds=1, iterations=1)
    assert verdict.holds
    seconds = benchmark.stats.stats.median
    report(f"verify n={n}", seconds, f"< {goal} s", "s", seconds < goal)


def test_48_pair_lcs_against_siconos(benchmark):
    if not siconos_bridge.available():
        pytest.skip(siconos_bridge.why_unavailable())
    from workbench.simulation import simulate
    from workbench.strategies import many_contact_lcs

    s, x0, u = many_contact_lcs()
    h, T = F(1, 1000), 2
    simulate(s, u, F(1, 100), h, x0=x0)                      # numba's cache loaded
    tr = benchmark.pedantic(simulate, args=(s, u, T, h), kwargs={"x0": x0}, rounds=3, iterations=1)
    ours = benchmark.stats.stats.median
    res = siconos_bridge.run_lcs(s.num("A"), s.num("B"), s.num("G"), s.num("H"), s.num("E"), s.num("F"),
                                 [float(v) for v in x0], u, h=h, t_end=T)
    theirs = np.array(res["x"])
    rel = float(np.max(np.abs(tr.x[~tr.post_jump] - theirs)) / np.max(np.abs(theirs)))
    ratio = res["seconds"] / ours
    benchmark.extra_info.update(ours_s=ours, siconos_loop_s=res["seconds"], ratio=ratio, rel_diff=rel)
    report("48-pair LCS: Siconos loop time / ours (whole simulate)", ratio, ">= 5", "x", ratio >= 5)
    report("48-pair LCS: max |x - x_siconos| / max |x|", rel, "<= 1e-8", "", rel <= 1e-8)
    assert rel <= 1e-8


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_simulate_end_to_end_against_siconos(benchmark, suffix, tmp_path):
    if not siconos_bridge.available():
        pytest.skip(siconos_bridge.why_unavailable())
    ex = ROOT / "examples"
    cmd = ["workbench", "simulate", str(ex / "section6.toml"), "--input", "section6", "--t-end", "150", "--h",
           "1/1000", "--observer", str(ex / "section6.paper-witness.cert.json"), "-o", str(tmp_path / f"t{suffix}"),
           "-q"]

    def run():
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        return time.perf_counter() - t
    ours = benchmark.pedantic(run, rounds=3, iterations=1)
    ours = benchmark.stats.stats.median
    one_step = cmd[:cmd.index("--t-end") + 1] + ["1/1000"] + cmd[cmd.index("--t-end") + 2:]
    t = time.perf_counter()
    subprocess.run(one_step, check=True, capture_output=True)
    fixed = time.perf_counter() - t
    res = siconos_bridge.run_section6(F(1, 1000), 150, 1, 100)
    ratio = res["seconds"] / ours
    benchmark.extra_info.update(ours_s=ours, one_step_s=fixed, siconos_loop_s=res["seconds"], ratio=ratio)
    print(f"\n  ours {ours:.2f} s (of which {fixed:.2f} s is the same command for one step: interpreter, imports of "
          f"numpy, sympy and numba, numba's cached loop, the kernel's check), Siconos's loop {res['seconds']:.2f} s")
    report(f"simulate Section 6 T=150 h=1e-3 -> {suffix}: Siconos loop time / our whole command", ratio, ">= 10",
           "x", ratio >= 10)


def test_campaign_workers(benchmark):
    def run(workers):
        t = time.perf_counter()
        out = subprocess.run(["workbench", "theorem", "theorem5", "--examples", "1000", "--seed", "1", "--json",
                              "--workers", str(workers)], check=True, capture_output=True, text=True).stdout
        return time.perf_counter() - t, out
    one, out1 = run(1)
    two, out2 = benchmark.pedantic(run, args=(2,), rounds=1, iterations=1)
    ratio = one / two
    benchmark.extra_info.update(one_s=one, two_s=two, ratio=ratio, identical=out1 == out2)
    assert out1 == out2
    report("theorem5, 1000 examples: --workers 1 time / --workers 2 time (identical results)", ratio, ">= 1.8",
           "x", ratio >= 1.8)
