"""Benchmarks of issue 2 (pytest-benchmark; run with ``python -m pytest benchmarks --benchmark-only``).

Goals (2-core machine): verify of an n = 100 certificate < 1 s; certify at n = 50 < 30 s.
"""
import json
from decimal import Decimal

import pytest

from certificates import verify_certificate
from workbench import certify
from certificates.checks import lyapunov_q
from workbench.synthesis.certificate import Certificate
from workbench.strategies import grid_observer_problem


@pytest.mark.parametrize("n", [2, 10, 20, 50])
def test_certify(benchmark, n):
    system, _, _ = grid_observer_problem(n, seed=n)
    cert = benchmark.pedantic(certify, args=(system, "observer-basic"), rounds=1 if n >= 20 else 3, iterations=1)
    assert cert.status == "verified"
    benchmark.extra_info["digits"] = cert.provenance.get("digits")


@pytest.mark.parametrize("n", [10, 50, 100])
def test_verify(benchmark, n):
    system, p0, l0 = grid_observer_problem(n, seed=100 + n)
    from certificates import exact
    k = exact.zeros(system.l, system.p)
    q = lyapunov_q(system.A - l0 * system.C, p0)
    cert = Certificate(design="observer-basic", status="verified", system=system,
                       witness={"P": p0, "L": l0, "K": k, "Q": q})
    data = json.loads(json.dumps(cert.to_json()), parse_float=Decimal)
    verdict = benchmark.pedantic(verify_certificate, args=(data,), rounds=3, iterations=1)
    assert verdict.holds, verdict.failed
