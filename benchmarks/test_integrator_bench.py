"""Integrator speed (issue 3): steps per second beside Siconos 4.4, measured in the same run.

Goal: >= 5x Siconos's steps/s on the Section 6 plant + basic observer (4 states, 2 complementarity
pairs, h = 1e-3, T = 15) with the same scheme.  Our figure is the whole ``simulate`` call (grid,
exact breakpoints, input evaluation, loop, rows); Siconos's is its time loop alone (its model
set-up is excluded), so the ratio is conservative.  Siconos runs plant and observer as one
4-state LCS, which is the same number of steps.
"""
from fractions import Fraction as Fr
from pathlib import Path

import numpy as np
import pytest

from workbench.crosscheck import siconos_bridge
from workbench.simulation import simulate
from workbench.model.signals import piecewise_linear, section6_input
from workbench.model.systems import load_system, system_from_arrays

ROOT = Path(__file__).resolve().parents[1]
RESULTS = {}


def _section6():
    s = load_system(ROOT / "examples" / "section6.toml")
    return s, section6_input(100, t_end=15)


@pytest.mark.parametrize("engine", ["fast", "reference"])
def test_section6_plant_and_observer(benchmark, engine):
    s, u = _section6()
    simulate(s, u, 1, "1/1000", observer=([[Fr(1, 10)], [Fr(1, 10)]], None), engine=engine)  # warm (numba cache)
    tr = benchmark.pedantic(simulate, args=(s, u, 15, "1/1000"),
                            kwargs={"observer": ([[Fr(1, 10)], [Fr(1, 10)]], None), "engine": engine},
                            rounds=5 if engine == "fast" else 1, iterations=1)
    steps = int(np.sum(~tr.post_jump)) - 1
    rate = steps / benchmark.stats.stats.median
    RESULTS[f"section6-{engine}"] = rate
    benchmark.extra_info["steps_per_second"] = rate


def test_section6_siconos(benchmark):
    if not siconos_bridge.available():
        pytest.skip(f"Siconos unavailable: {siconos_bridge.why_unavailable()}")
    res = benchmark.pedantic(siconos_bridge.run_section6, args=(Fr(1, 1000), 15, 1, 100), rounds=3, iterations=1)
    rate = res["steps"] / res["seconds"]
    RESULTS["section6-siconos"] = rate
    benchmark.extra_info["steps_per_second_loop_only"] = rate
    if "section6-fast" in RESULTS:
        benchmark.extra_info["ratio_fast_over_siconos"] = RESULTS["section6-fast"] / rate
        print(f"\nSection 6: ours {RESULTS['section6-fast']:.0f} steps/s, Siconos {rate:.0f} steps/s, "
              f"ratio {RESULTS['section6-fast'] / rate:.2f}")


def _lcs20():
    rng = np.random.default_rng(20)
    n, l_dim = 20, 5
    Mx = rng.normal(size=(n, n)); P = Mx @ Mx.T / n + np.eye(n)
    Qx = rng.normal(size=(n, n)); Q = Qx @ Qx.T / n + np.eye(n)
    S = rng.normal(size=(n, n)); S = S - S.T
    A = np.linalg.solve(P, -Q / 2 + S)
    G = rng.normal(size=(n, l_dim))
    s = system_from_arrays(A.round(6).tolist(), G.round(6).tolist(), (G.round(6).T @ P).tolist(),
                           [[1.0] + [0.0] * (n - 1)], B=rng.normal(size=(n, 1)).round(3).tolist(),
                           E=np.ones((l_dim, 1)).tolist(), F=[1.0] * l_dim, form="lcs")
    u = piecewise_linear([0, 2, 5, 10], [0, -3, 2, -2])
    return s, u


def test_lcs20_ours(benchmark):
    s, u = _lcs20()
    simulate(s, u, Fr(1, 100), "1/1000")
    tr = benchmark.pedantic(simulate, args=(s, u, 10, "1/1000"), rounds=3, iterations=1)
    RESULTS["lcs20-fast"] = (int(np.sum(~tr.post_jump)) - 1) / benchmark.stats.stats.median
    benchmark.extra_info["steps_per_second"] = RESULTS["lcs20-fast"]


def test_lcs20_siconos(benchmark):
    if not siconos_bridge.available():
        pytest.skip(f"Siconos unavailable: {siconos_bridge.why_unavailable()}")
    s, u = _lcs20()
    res = benchmark.pedantic(siconos_bridge.run_lcs, args=(s.num("A"), s.num("B"), s.num("G"), s.num("H"),
                                                           s.num("E"), s.num("F"), [0] * 20, u),
                             kwargs={"h": Fr(1, 1000), "t_end": 10}, rounds=2, iterations=1)
    rate = res["steps"] / res["seconds"]
    benchmark.extra_info["steps_per_second_loop_only"] = rate
    if "lcs20-fast" in RESULTS:
        benchmark.extra_info["ratio_fast_over_siconos"] = RESULTS["lcs20-fast"] / rate
        print(f"\n20-state LCS: ours {RESULTS['lcs20-fast']:.0f} steps/s, Siconos {rate:.0f} steps/s, "
              f"ratio {RESULTS['lcs20-fast'] / rate:.2f}")
