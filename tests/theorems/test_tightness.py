"""Tightness controls (issue 24): the bound each campaign checks is as strong as the theorem's.

On constructed instances where the theorem's bound is attained, the campaign's own conclusion holds at the
certified rate and fails when the rate is raised by a factor 1 + delta: a harness that checked a weaker bound (the
rate halved, a factor on the jump inequality) passes the raised rate and fails these tests.

* Theorem 4 / Theorem 5 steps: A - LC = -nu I with P = I and a map that never activates, so the implicit scheme
  gives ||e_{k+1}|| = ||e_k|| / (1 + h nu) exactly: the discrete bound is attained on every step.
* Jumps (Lemma 6, (47)): the check ||e(t+)||_P <= ||e(t-)||_P has no slack; a synthetic jump row that raises
  ||e||_P by the factor 1 + delta must be a violation, one that keeps it must not.
* Noise (N2): from e(0) = 0 under constant noise the first step attains (||e_k|| + h c) / (1 + h nu) to O(h), so
  the campaign's check at c / (1 + delta) fails (tests/theorems/test_campaigns.py has the Section 6 case).
"""
import copy
from fractions import Fraction

import numpy as np
import pytest

from theorems.bounds import discrete_bound
from theorems.conclusions import decay_conclusion
from theorems.instances import ObserverInstance, observer_certificate
from workbench.model.mappings import SeparableMap, dead_zone
from workbench.model.signals import constant
from workbench.model.systems import system_from_arrays

DELTA = 1e-3        # far above the harness's roundoff allowance (~1e-12 relative), far below any real slack


def _attained(nu=Fraction(1, 2), h=Fraction(1, 50)):
    s = system_from_arrays([[-nu, 0], [0, -nu]], [[0], [1]], [[0, 1]], [[1, 0]], form="lure")
    cert = observer_certificate(s, [[1, 0], [0, 1]], [[0], [0]], [[0]], "observer-basic")
    assert cert.verdict.holds and cert.margins["decay_rate_lower"] == nu
    inst = ObserverInstance(system=s, rho=SeparableMap((dead_zone(100, 1),)), certificate=cert, u=constant([0]),
                            x0=[1.0, 1.0], xhat0=[0.0, 0.0], h=h, t_end=Fraction(2))
    return inst, inst.simulate()


@pytest.mark.theorem4
def test_step_bound_attained_holds_and_a_raised_rate_fails():
    inst, traj = _attained()
    out = decay_conclusion(traj, inst)
    assert out.holds and out.discrete_ratio > 1 - 1e-9          # attained: every step at the bound
    raised = copy.copy(inst)
    raised.certificate = copy.copy(inst.certificate)
    raised.certificate.margins = {**inst.certificate.margins,
                                  "decay_rate_lower": inst.certificate.margins["decay_rate_lower"] * Fraction(1 + DELTA)}
    bad = decay_conclusion(traj, raised)
    assert not bad.holds and bad.discrete_ratio > 1


@pytest.mark.lemma6
@pytest.mark.parametrize("factor, holds", [(1.0, True), (1 + DELTA, False)])
def test_jump_inequality_has_no_slack(factor, holds):
    t = np.array([0.0, 0.5, 0.5, 1.0])
    post = np.array([False, False, True, False])
    norms = np.array([1.0, 0.9, 0.9 * factor, 0.9 * factor / 1.1])
    res = discrete_bound(t, norms, post, rate=0.2, tolerances=np.zeros(4))
    assert res.holds is holds


@pytest.mark.noise_iss
def test_noise_step_bound_attained_and_a_smaller_forcing_fails():
    t = np.array([0.0, 0.1])
    c, nu, h = 2.0, 0.5, 0.1
    norms = np.array([0.0, h * c / (1 + h * nu)])
    assert discrete_bound(t, norms, np.array([False, False]), rate=nu, tolerances=np.zeros(2), forcing=c).holds
    assert not discrete_bound(t, norms, np.array([False, False]), rate=nu, tolerances=np.zeros(2),
                              forcing=c / (1 + DELTA)).holds


@pytest.mark.noise_iss
def test_noise_campaign_claims_exactly_the_proved_forcing():
    """The campaign's c is gamma_v v_max + gamma_d d_max with the certificate's proved gains (and half of it only
    for the negative control): a harness with a smaller c would check a false envelope."""
    from dataclasses import replace as dc_replace

    from certificates import exact
    from theorems.noise_iss import NoiseInstance, robust_certificate

    s = system_from_arrays([["1/10", "1/10"], ["3/10", "1/10"]], [[-1], [1]], [[-1, 1]], [[2, 2]], B=[[1], [2]],
                           E=[[1]], F=[0], form="lcs")
    s = dc_replace(s, Bd=exact.matrix([[1], [0]]))
    cert = robust_certificate(s, [[1, 0], [0, 1]], [[Fraction(1, 10)], [Fraction(1, 10)]])
    assert cert.verdict.holds
    gv, gd = cert.constants["gamma_v"], cert.constants["gamma_d"]
    assert gv ** 2 >= Fraction(1, 50) > (gv * Fraction(999, 1000)) ** 2 and gd ** 2 >= 1 > (gd * Fraction(999, 1000)) ** 2
    inst = NoiseInstance(None, cert, constant([0]), constant([0]), Fraction(1, 10), Fraction(1, 20))
    assert inst.forcing() == float(gv / 10 + gd / 20)
    assert NoiseInstance(None, cert, constant([0]), constant([0]), Fraction(1, 10), Fraction(1, 20),
                         Fraction(1, 2)).forcing() == float((gv / 10 + gd / 20) / 2)


@pytest.mark.noise_extended
def test_extended_noise_step_bound_is_the_quadratics_root():
    """(1 + h nu) a^2 <= (b + h g) a + h s: from b = 0 the bound is the positive root, attained, and a smaller s
    fails; s = 0 is the noise_iss bound (b + h g) / (1 + h nu), bit for bit."""
    t, post = np.array([0.0, 0.1]), np.array([False, False])
    g, nu, h, s = 2.0, 0.5, 0.1, 3.0
    root = (h * g + np.sqrt((h * g) ** 2 + 4 * (1 + h * nu) * h * s)) / (2 * (1 + h * nu))
    norms = np.array([0.0, root])
    assert discrete_bound(t, norms, post, rate=nu, tolerances=np.zeros(2), forcing=g, spread=s).holds
    assert not discrete_bound(t, norms, post, rate=nu, tolerances=np.zeros(2), forcing=g, spread=s / (1 + DELTA)).holds
    norms = np.array([1.0, (1.0 + h * g) / (1 + h * nu)])
    assert discrete_bound(t, norms, post, rate=nu, tolerances=np.zeros(2), forcing=g, spread=0.0).ratios[1] == 1.0


@pytest.mark.noise_extended
def test_extended_noise_campaign_claims_the_kappa_delta_term():
    """An instance at rest (x = x_hat = 0, u = 0) with a relay of amplitude 1, K = 1 and constant noise v = 1/10:
    z_hat = K v > 0 switches the observer's relay while the plant's stays at w = 0, so e leaves 0 pushed by G a,
    beyond what the noise alone (g = gamma_v v_max) allows.  The campaign's conclusion holds with s = kappa delta
    v_max and fails without it (a harness that drops the term checks a false envelope)."""
    from dataclasses import replace as dc_replace

    from theorems.instances import ObserverInstance
    from theorems.noise_extended import ExtendedNoiseInstance, check, robust_certificate
    from workbench.model.mappings import mapping_from_spec

    table = {"kind": "relay", "amplitude": 1}
    # A = -1, G = C = 1, P = 1, K = 1: H = 2; L = 1: A - LC = -2, Q = 4, nu = 2
    s = dc_replace(system_from_arrays([[-1]], [[1]], [[2]], [[1]], B=[[1]], form="lure", Bd=[[0]], d_max=0), mapping=table)
    cert = robust_certificate(s, [[1]], [[1]], [[1]])
    assert cert.verdict.holds and cert.route == "bounded-range"
    base = ObserverInstance(system=s, rho=mapping_from_spec(table, 1), certificate=cert, u=constant([0]), x0=[0],
                            xhat0=[0], h=Fraction(1, 100), t_end=Fraction(1), extended=True)
    make = lambda f: ExtendedNoiseInstance(base, cert, constant([Fraction(1, 10)]), constant([0]), Fraction(1, 10),
                                           Fraction(0), spread_factor=f)
    assert make(Fraction(1)).spread() == float(cert.constants["kappa"] * cert.constants["delta"] / 10)
    assert check(make(Fraction(1))).holds
    assert not check(make(Fraction(0))).holds


def _third_minus(eps=Fraction(1, 10 ** 14)):
    """A - LC = -I/2, P = diag(1/3 - eps, 2), G^T P = H: Q = P, and margins_of's first candidate for lambda_min(P)
    and lambda_min(Q), 1/3, is false (tests/workbench/test_rates.py)."""
    a = Fraction(1, 3) - eps
    half = Fraction(1, 2)
    s = system_from_arrays([[-half, 0], [0, -half]], [[0], [1]], [[0, 2]], [[1, 0]], form="lure")
    return s, [[a, 0], [0, Fraction(2)]]


@pytest.mark.theorem4
def test_a_false_untested_margin_is_proposed_again_proved():
    from certificates import exact
    from workbench.synthesis.certificate import margins_of
    s, P = _third_minus()
    cert = observer_certificate(s, P, [[0], [0]], [[0]], "observer-basic")
    assert cert.verdict.holds
    assert cert.margins == margins_of(exact.matrix(P), exact.matrix(P))
    assert cert.margins["lambda_min_P_lower"] < Fraction(1, 3)


@pytest.mark.theorem4
def test_negative_control_without_the_second_judgement_the_instance_is_refuted(monkeypatch):
    """Teeth of the test above: margins that are never tested leave this valid witness refuted."""
    import theorems.instances as instances
    from workbench.synthesis.certificate import margins_of
    monkeypatch.setattr(instances, "margins_of", lambda p, q, proved=True: margins_of(p, q, proved=False))
    s, P = _third_minus()
    cert = observer_certificate(s, P, [[0], [0]], [[0]], "observer-basic")
    assert not cert.verdict.holds and cert.status == "refuted"
