"""Issue 21: certify on users' data (:mod:`workbench.strategies.users_data`: cond(P0) in the hundreds, dense skew
parts, A written to 6 decimals, E and F present, l = p = max(2, n/10)), every design, beside the project's own easy
cases (``decimal_observer_problem``: l = p = 2, a grid plant) at the same n.

Goals (2-core machine, printed beside each figure): extended n = 60 < 20 s; basic n = 100 < 30 s; basic and
extended n = 200 < 300 s and < 4 GB; closed-loop n = 20 < 60 s.  Each case runs in its own process (its peak
memory is its own), timed from outside the solve as the whole ``certify`` call.

    python -m pytest benchmarks/test_users_data_bench.py --benchmark-only -s            # n = 20, 60, 100

The same recipe with the map's input measured (``measured_input=True``: C = H, the class of the zero-dynamics
construction, which needs no SDP) is measured at n = 100 and 200 against the same goals; the general users' data
above stay the figures of the SDP path.
    WORKBENCH_BENCH_N200=1 python -m pytest benchmarks/test_users_data_bench.py --benchmark-only -s -k 200
"""
import json
import os
import subprocess
import sys

import pytest

CASE = """
import json, resource, sys, time
from workbench import certify
from workbench.strategies import decimal_observer_problem
from workbench.strategies.users_data import users_problem
n, design, kind = int(sys.argv[1]), sys.argv[2], sys.argv[3]
if kind in ("users", "measured"):
    s = users_problem(n, design=design, seed=n, measured_input=kind == "measured").system
else:
    s = decimal_observer_problem(n, extended=design == "observer-extended", seed=n)
t = time.perf_counter()
c = certify(s, design)
print(json.dumps({"status": c.status, "seconds": time.perf_counter() - t,
                  "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "solve": c.provenance.get("solve_seconds"), "solver": c.provenance.get("solver"), "l": s.l,
                  "p": s.p}))
"""

GOALS = {("observer-extended", 60): 20, ("observer-basic", 100): 30, ("observer-basic", 200): 300,
         ("observer-extended", 200): 300, ("closed-loop", 20): 60}


def _run(n, design, kind):
    r = subprocess.run([sys.executable, "-c", CASE, str(n), design, kind], capture_output=True, text=True,
                       timeout=3600)
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


CASES = [(n, d) for n in (20, 60, 100) for d in ("observer-basic", "observer-extended", "state-feedback")]
CASES += [(20, "closed-loop")]


@pytest.mark.parametrize("n, design", CASES, ids=[f"{d}-n{n}" for n, d in CASES])
def test_users_data_beside_the_easy_case(benchmark, n, design):
    users = benchmark.pedantic(_run, args=(n, design, "users"), rounds=1, iterations=1)
    goal = GOALS.get((design, n))
    line = (f"\n  {design} n = {n} (l = {users['l']}, p = {users['p']}): users' data {users['status']} in "
            f"{users['seconds']:.1f} s ({users['peak_mb']:.0f} MB)")
    if design.startswith("observer"):
        easy = _run(n, design, "easy")
        line += f"; the easy case (l = p = 2) {easy['status']} in {easy['seconds']:.1f} s"
    if goal is not None:
        line += f" (goal < {goal} s) {'MET' if users['seconds'] < goal else 'NOT MET'}"
    print(line)
    benchmark.extra_info.update(users)
    assert users["status"] in ("verified", "infeasible-numerical", "unverified")


@pytest.mark.skipif(not os.environ.get("WORKBENCH_BENCH_N200"), reason="n = 200 takes minutes: set WORKBENCH_BENCH_N200=1")
@pytest.mark.parametrize("design", ["observer-basic", "observer-extended"])
def test_users_data_n200(benchmark, design):
    users = benchmark.pedantic(_run, args=(200, design, "users"), rounds=1, iterations=1)
    ok = users["seconds"] < 300 and users["peak_mb"] < 4096
    print(f"\n  {design} n = 200: {users['status']} in {users['seconds']:.0f} s, {users['peak_mb']:.0f} MB "
          f"(goal < 300 s, < 4 GB) {'MET' if ok else 'NOT MET'}")
    benchmark.extra_info.update(users)


MEASURED = [(100, "observer-basic"), (100, "observer-extended"), (200, "observer-basic"), (200, "observer-extended")]


@pytest.mark.parametrize("n, design", MEASURED, ids=[f"{d}-n{n}-measured-input" for n, d in MEASURED])
def test_users_data_with_a_measured_map_input(benchmark, n, design):
    """The zero-dynamics construction's class (workbench.synthesis.zero_dynamics): no SDP, the kernel's check."""
    case = benchmark.pedantic(_run, args=(n, design, "measured"), rounds=1, iterations=1)
    goal = 30 if n == 100 and design == "observer-basic" else 300 if n == 200 else None
    ok = goal is not None and case["seconds"] < goal and (n < 200 or case["peak_mb"] < 4096)
    line = (f"\n  {design} n = {n}, measured map input (l = p = {case['l']}): {case['status']} in "
            f"{case['seconds']:.1f} s ({case['peak_mb']:.0f} MB, solver: {case['solver']})")
    if goal is not None:
        line += f" (goal < {goal} s{', < 4 GB' if n == 200 else ''}) {'MET' if ok else 'NOT MET'}"
    print(line)
    benchmark.extra_info.update(case)
    assert case["status"] == "verified"
