"""Issue 20: theorem campaigns with every check (scheme residual, accuracy against the exact reference at h/16,
the continuous bound on the exact trajectory, jumps), each figure printed beside its goal.

* examples per CPU second for theorem4, theorem5, lemma6 at 1000 examples on one worker, the median of 5 runs
  (goal: 30), and for every other campaign at 200 examples (reported);
* the same campaign beside a process that keeps one core busy (a shared machine): wall time within 1.5x of the
  quiet run (the campaign runs its small dense algebra on one BLAS thread, workbench.blas).

    python -m pytest benchmarks/test_campaign_speed_bench.py --benchmark-only -s
"""
import json
import resource
import statistics
import subprocess
import sys
import time

import pytest

GOAL = 30.0
# runs of each goal campaign; the goal is judged on their median.  5 since 2026-12-24, late night: two benchmark
# runs of the same code twelve minutes apart gave theorem5 medians of 38.9 and 29.1 (its six runs 26.0 to 39.2)
ROUNDS = 5


def _campaign(name: str, examples: int, seed: int = 1) -> dict:
    """Run ``workbench theorem NAME`` as a user would; wall and CPU seconds of the child, and its JSON."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "workbench.cli", "theorem", name, "--examples", str(examples), "--seed",
                        str(seed), "--json"], capture_output=True, text=True, timeout=3600)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    out = json.loads(r.stdout)
    return {"wall": wall, "cpu": cpu, "result": out, "code": r.returncode}


def _additions_seconds() -> float:
    """The machine's speed at this moment: CPU seconds of a module-level loop of 10^7 additions in a child
    interpreter, as the closing notes measure it (0.51 s to 1.19 s on the same 2-core machine within one day)."""
    code = ("import time\nt = time.process_time()\ns = 0\nfor i in range(10 ** 7):\n    s += i\n"
            "print(time.process_time() - t)")
    loop = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    return float(loop.stdout)


def _context(before: float, after: float) -> str:
    """What the figure depends on beside the code: hypothesis's version (a version draws its own examples for a
    seed: theorem5 at 1000 examples, seed 1, had 143 wide instances under hypothesis 6.155.2 and 77 under 6.177.3)
    and the machine's speed before and after the runs (:func:`_additions_seconds`: a figure taken while the
    machine was slower than usual shows there)."""
    import hypothesis

    return (f"hypothesis {hypothesis.__version__}, 10^7 additions in {before:.2f} CPU s before the runs, "
            f"{after:.2f} after")


@pytest.mark.parametrize("name", ["theorem4", "theorem5", "lemma6"])
def test_campaign_examples_per_core_second(benchmark, name):
    """The goal is judged on the median of ROUNDS runs: one run's figure is not the code's on this machine, where
    the same command (theorem5, 1000 examples, seed 1, byte-identical output) took 29.7, 39.5 and 58.3 CPU s
    within half an hour on 2026-12-24 (docs/benchmarks.md); min and max are printed beside it."""
    runs = []
    before = _additions_seconds()
    benchmark.pedantic(lambda: runs.append(_campaign(name, 1000)), rounds=ROUNDS, iterations=1)
    res = runs[0]["result"]
    rates = sorted(r["result"]["examples"] / r["cpu"] for r in runs)
    rate = statistics.median(rates)
    context = _context(before, _additions_seconds())
    benchmark.extra_info.update(examples=res["examples"], cpu_s=[r["cpu"] for r in runs], rates=rates, rate=rate,
                                context=context, wide=res["paths"].get("l>10 (pivoting)", 0))
    print(f"\n  {name}: {res['examples']} examples, {len(runs)} runs: {rate:.1f} examples per CPU second, the median "
          f"(min {rates[0]:.1f}, max {rates[-1]:.1f}; goal {GOAL:g}) {'MET' if rate >= GOAL else 'NOT MET'}; "
          f"accuracy checked on {res['accuracy_checked']}, jumps {res['jumps_checked']}, vacuous {res['vacuous']}, "
          f"wide instances {res['paths'].get('l>10 (pivoting)', 0)}; {context}")
    assert all(r["code"] == 0 and r["result"]["passed"] for r in runs)
    assert all(r["result"] == res for r in runs)            # the same seed: the same campaign, run after run


@pytest.mark.parametrize("name", ["example1", "lemma1", "lemma2", "lemma3", "remark5", "theorem6", "theorem7",
                                  "theorem8", "theorem9", "direct_loop"])
def test_other_campaigns(benchmark, name):
    run = benchmark.pedantic(_campaign, args=(name, 200), rounds=1, iterations=1)
    res = run["result"]
    rate = res["examples"] / run["cpu"]
    print(f"\n  {name}: {res['examples']} examples, {rate:.1f} examples per CPU second")
    assert run["code"] == 0 and res["passed"]


def test_a_busy_core_beside_the_campaign(benchmark):
    """theorem5 at 300 examples, quiet and beside a process spinning on one core: wall time ratio (goal <= 1.5).
    A short run first loads (or, in a fresh clone, compiles) numba's cached loop, which would otherwise be charged
    to the quiet run alone (measured: 36.4 s quiet against 18.7 s loaded in a fresh clone)."""
    _campaign("theorem5", 5)
    quiet = _campaign("theorem5", 300)
    burner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        loaded = benchmark.pedantic(_campaign, args=("theorem5", 300), rounds=1, iterations=1)
    finally:
        burner.kill()
        burner.wait()
    ratio = loaded["wall"] / quiet["wall"]
    print(f"\n  theorem5, 300 examples: quiet {quiet['wall']:.1f} s, beside a busy core {loaded['wall']:.1f} s: "
          f"{ratio:.2f}x (goal <= 1.5) {'MET' if ratio <= 1.5 else 'NOT MET'}")
    assert loaded["result"] == quiet["result"]          # the same seed: the same campaign, loaded or not


HARD = """
import json, resource, sys, time
from theorems import theorem4
from theorems.campaigns import run_campaign
from theorems.instances import observer_instances
t = time.process_time()
res = run_campaign("theorem4-hard", observer_instances(form="lure", hard=True), theorem4.check,
                   examples=int(sys.argv[1]), seed=4)
print(json.dumps({"cpu": time.process_time() - t, "examples": res.examples, "passed": res.passed}))
"""


def test_the_hard_observer_instances(benchmark):
    """The test suite's hard theorem4 campaign (l up to n = 4, so up to 8 multipliers in plant and observer): the
    oracle's mode choice enumerates only the pieces whose z-constraint holds at the state, where it enumerated
    every one of up to 3^8 combinations before (the figures before and after: docs/benchmarks.md)."""
    r = benchmark.pedantic(lambda: subprocess.run([sys.executable, "-c", HARD, "100"], capture_output=True,
                                                   text=True, timeout=3600), rounds=1, iterations=1)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    print(f"\n  theorem4, hard instances: {out['examples']} examples in {out['cpu']:.1f} CPU s "
          f"({out['examples'] / out['cpu']:.1f} examples per CPU second)")
    assert out["passed"]


COLLECTOR = """
import gc, json, sys, time
import workbench.collector
workbench.collector.FIRST_GENERATION = int(sys.argv[1])
spent, started = [0.0, 0, 0.0], [0.0]
def timed(phase, info):
    if phase == "start":
        started[0] = time.process_time()
        return
    d = time.process_time() - started[0]
    spent[0] += d
    spent[1] += 1
    spent[2] += d if info["generation"] == 2 else 0.0
gc.callbacks.append(timed)
import contextlib, io
from workbench.cli import main
out = io.StringIO()
with contextlib.redirect_stdout(out):
    main(["theorem", "theorem5", "--examples", sys.argv[2], "--seed", "1", "--json"])
print(json.dumps({"gc": spent[0], "collections": spent[1], "full": spent[2], "cpu": time.process_time(),
                  "result": json.loads(out.getvalue())}))
"""


def test_the_cyclic_collectors_share(benchmark):
    """theorem5 at 1000 examples with the collector's first threshold at CPython's 700 and at the campaigns'
    (workbench.collector): the CPU seconds spent in collections (gc.callbacks) and the campaign's, the same
    JSON from both."""
    def run(first):
        r = subprocess.run([sys.executable, "-c", COLLECTOR, str(first), "1000"], capture_output=True, text=True,
                           timeout=3600)
        assert r.returncode == 0, r.stderr[-2000:]
        return json.loads(r.stdout.strip().splitlines()[-1])

    from workbench.collector import FIRST_GENERATION

    default = run(700)
    raised = benchmark.pedantic(run, args=(FIRST_GENERATION,), rounds=1, iterations=1)
    for label, r in (("700 (CPython)", default), (f"{FIRST_GENERATION} (campaigns)", raised)):
        print(f"\n  first threshold {label}: {r['collections']} collections, {r['gc']:.2f} CPU s "
              f"({r['full']:.2f} s full) of the campaign's {r['cpu']:.1f} s ({100 * r['gc'] / r['cpu']:.1f}%)")
    assert raised["result"] == default["result"]       # when the collector runs changes nothing a campaign finds
