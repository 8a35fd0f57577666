"""Every result's campaign: 0 violations with its hypotheses, and a violation found (and shrunk)
when exactly one hypothesis is broken.  Sizes follow the hypothesis profile (``thorough``: 2000)."""
import math

import numpy as np
from fractions import Fraction

import pytest
from hypothesis import settings

from theorems import module

OBSERVER_RESULTS = ["example1", "lemma1", "lemma2", "lemma3", "theorem4", "lemma6", "theorem5", "remark5",
                    "theorem6", "theorem7", "theorem8", "theorem9", "direct_loop", "noise_iss", "noise_extended"]


def _examples() -> int:
    return max(100, settings().max_examples)


def _param(name):
    return pytest.param(name, marks=getattr(pytest.mark, name), id=name)


# hypothesis's check that no strategy uses the global random (filtered on dask workers only, where another thread
# trips it: theorems.parallel), as an error
NO_GLOBAL_RANDOM = pytest.mark.filterwarnings("error::hypothesis.errors.HypothesisDeprecationWarning")


@NO_GLOBAL_RANDOM
@pytest.mark.parametrize("name", [_param(n) for n in OBSERVER_RESULTS])
def test_campaign_finds_no_violation(name):
    res = module(name).campaign(examples=_examples(), seed=1)
    assert res.hypothesis_failures == 0, res.to_json()
    assert res.violations == 0, res.to_json()
    for ratio in (res.worst_ratio, res.worst_continuous_over_allowance):      # None: the result has no bound
        assert ratio is None or ratio <= 1.0, res.to_json()
    assert res.passed


@NO_GLOBAL_RANDOM
def test_a_strategy_using_the_global_random_is_an_error():
    """Negative control of NO_GLOBAL_RANDOM: a campaign whose strategy draws from the global random fails."""
    import random

    from hypothesis import strategies as st
    from hypothesis.errors import HypothesisDeprecationWarning

    from theorems.campaigns import run_campaign

    uses_random = st.integers(0, 3).map(lambda k: k + random.random())
    with pytest.raises(HypothesisDeprecationWarning, match="random"):
        run_campaign("toy", uses_random, lambda inst: None, examples=3, seed=1)


@pytest.mark.parametrize("name", [_param(n) for n in OBSERVER_RESULTS])
def test_negative_control_is_caught(name):
    """Teeth: the same campaign with one hypothesis broken must find a violation."""
    res = module(name).campaign(examples=500, seed=1, negative_control=True)
    assert res.violations == 1 and res.counterexample, res.to_json()
    assert res.passed


@pytest.mark.example1
def test_example1_paper_claims():
    from theorems.example1 import paper_claims
    claims = paper_claims()
    assert all(c.holds for c in claims), [c for c in claims if not c.holds]


@pytest.mark.theorem4
def test_continuous_ratio_tends_to_at_most_one_as_h_decreases():
    """On a fixed instance the ratio ||e(t)|| / bound (36) of the discrete trajectory exceeds 1 by at
    most exp(mu^2 h t / 2) and falls toward <= 1 as h -> 0."""
    from theorems.bounds import continuous_ratio, observer_bound
    from theorems.instances import ObserverInstance, observer_certificate
    from workbench.model.mappings import SeparableMap, dead_zone
    from workbench.model.signals import constant
    from workbench.model.systems import system_from_arrays
    # A - L C = -I, P = I, Q = 2 I, mu = 1; a dead zone that never activates: e_k = (1 + h)^-k e_0 exactly
    s = system_from_arrays([[-1, 0], [0, -1]], [[0], [1]], [[0, 1]], [[1, 0]], form="lure")
    cert = observer_certificate(s, [[1, 0], [0, 1]], [[0], [0]], [[0]], "observer-basic")
    assert cert.verdict.holds and cert.margins["decay_rate_lower"] == 1
    ratios = []
    for h in (Fraction(1, 10), Fraction(1, 100), Fraction(1, 1000)):
        inst = ObserverInstance(system=s, rho=SeparableMap((dead_zone(100, 1),)), certificate=cert,
                                u=constant([0]), x0=[1.0, 1.0], xhat0=[0.0, 0.0], h=h, t_end=Fraction(3))
        tr = inst.simulate()
        ratios.append(continuous_ratio(tr, 1.0, 1.0, 1.0))
        assert ratios[-1] <= math.exp(float(h) * 3 / 2) * (1 + 1e-12)          # exp(mu^2 h t / 2)
        bound = observer_bound(tr, np.eye(2), 1.0, 1.0, s.num("H"))
        assert bound.holds and bound.worst <= 1.0
        assert continuous_ratio(tr, 1.0, 1.0, 1.0, tolerances=bound.tolerances) <= 1.0
    assert ratios[0] > ratios[1] > ratios[2] > 1 and ratios[2] - 1 < 2e-3, ratios


@pytest.mark.theorem4
@pytest.mark.parametrize("start", [0, 1, 5])
def test_row_allowances_are_the_step_allowance_of_each_step_bit_for_bit(start):
    """The per-row tolerance tol_k is that of step k's two rows (the larger scale of rows k - 1 and k), 0 up to
    the bound's first row; computed for all rows at once, each is the number the row-by-row formula gives."""
    from theorems.bounds import row_allowances, step_allowance
    rng = np.random.default_rng(start)
    scale, zq, dp = (10.0 ** rng.uniform(-3, 3, 40) for _ in range(3))
    want = np.zeros(40)
    for k in range(start + 1, 40):
        want[k] = step_allowance(3, 2.5, max(scale[k], scale[k - 1]), max(zq[k], zq[k - 1]), dp[k])
    got = row_allowances(3, 2.5, scale, zq, dp, start=start)
    assert np.array_equal(got, want)
    assert not np.array_equal(row_allowances(3, 2.5, scale, zq, dp, start=start + 1), want)   # the start matters


@pytest.mark.theorem4
def test_harness_tolerance_is_not_slack():
    """The per-step allowance is roundoff-sized: far below what the negative controls violate by."""
    from theorems.bounds import step_allowance
    assert float(step_allowance(4, 1.0, 1.0, 1.0, 0.0)) < 1e-11      # no multiplier difference: ~ 1e-12
    assert float(step_allowance(4, 1.0, 1.0, 1.0, 1e-3)) < 1e-7      # a typical impulse difference h |dw|


@pytest.mark.theorem4
def test_hard_instances_find_no_violation():
    """cond(P) up to ~2e5, certified rates down to ~1e-11, l = n: the derived tolerance still holds."""
    from theorems import theorem4
    from theorems.campaigns import run_campaign
    from theorems.instances import observer_instances
    res = run_campaign("theorem4-hard", observer_instances(form="lure", hard=True), theorem4.check,
                       examples=_examples(), seed=4)
    assert res.violations == 0 and res.hypothesis_failures == 0 and res.worst_ratio <= 1.0, res.to_json()


@pytest.mark.noise_iss
def test_noise_envelope_is_tight_at_the_start_and_its_asymptote_is_right():
    """Section 6 with the paper's witness (P = I, L = (1/10, 1/10), nu = 1/10) and constant noise v = v_max from
    e(0) = 0: e grows at |P^(1/2) L v| = gamma_v v_max at first, so the envelope (N2) is tight to O(h) on the first
    step; the steady error e* = (A - LC)^(-1) L v = (0, -1) v has ||e*||_P = v_max, below the asymptote
    gamma_v v_max / nu = sqrt(2) v_max (Cauchy-Schwarz is not tight there)."""
    from workbench.model.signals import constant
    from workbench.model.systems import system_from_arrays
    from workbench.simulation import simulate
    from theorems.noise_iss import envelope, robust_certificate
    s = system_from_arrays([["1/10", "1/10"], ["3/10", "1/10"]], [[-1], [1]], [[-1, 1]], [[2, 2]], B=[[1], [2]],
                           E=[[1]], F=[0], form="lcs", v_max="1/10")
    cert = robust_certificate(s, [[1, 0], [0, 1]], [["1/10"], ["1/10"]])
    assert cert.verdict.holds and cert.margins["decay_rate_lower"] == Fraction(1, 10)
    gv = float(cert.constants["gamma_v"])
    assert abs(gv - math.sqrt(2) / 10) < 1e-9
    x0 = [1, 2]                                                  # H x0 = 1 >= 0: admissible, no jump
    # T = 40: the unstable plant reaches |x| ~ 1e5, so e = x - x_hat keeps 11 digits (at T = 100, |x| ~ 1e12 and
    # e is roundoff: it then "exceeds" the envelope by 2%, an artifact the campaign's tolerance accounts for)
    tr = simulate(s, constant([0]), 40, Fraction(1, 100), x0=x0, xhat0=x0, observer=([[Fraction(1, 10)], [Fraction(1, 10)]], None),
                  noise=constant([Fraction(1, 10)]))
    norms = np.linalg.norm(tr.e, axis=1)
    env = envelope(tr.tf, 0.0, 0.1, gv * 0.1)
    assert np.all(norms <= env * (1 + 1e-9) + 1e-15)
    assert norms[1] / env[1] > 0.99                             # tight on the first step
    assert abs(norms[-1] - 0.1) < 1e-2 and abs(tr.e[-1, 1] + 0.1) < 1e-2       # -> ||e*|| = v_max (rate 1/10)
    # negative control: half the gain is violated within the first step
    assert norms[1] > envelope(tr.tf, 0.0, 0.1, gv * 0.05)[1]
