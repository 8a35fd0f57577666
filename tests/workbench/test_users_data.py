"""The users'-data generator (workbench.strategies.users_data): every problem it draws is feasible for its design
by construction (checked exactly: the construction's own witness survives the rounding of A), and certify
proves it; negative controls break one hypothesis and must be refused."""
from fractions import Fraction as F

import pytest
from hypothesis import HealthCheck, given, settings

from certificates import exact
from workbench.strategies.users_data import USERS_DESIGNS, users_problem, users_problems, users_witness_holds
from workbench.model.systems import system_from_arrays
from workbench.synthesis import certify

def _with(system, **mats):
    """The same plant with some matrices replaced (exact), rebuilt through the public constructor."""
    rows = {k: exact.rows_of(mats.get(k, getattr(system, k))) for k in ("A", "G", "H", "C", "B", "E")}
    return system_from_arrays(rows["A"], rows["G"], rows["H"], rows["C"], B=rows["B"], E=rows["E"],
                              F=[r[0] for r in exact.rows_of(system.F)], form=system.form)


FEW = settings(max_examples=8, deadline=None, suppress_health_check=list(HealthCheck), database=None)


@pytest.mark.parametrize("design", USERS_DESIGNS)
@FEW
@given(data=__import__("hypothesis").strategies.data())
def test_the_construction_witness_survives_rounding(design, data):
    case = data.draw(users_problems(design=design, min_dim=3, max_dim=10))
    assert users_witness_holds(case)
    s = case.system
    assert s.B is not None and s.E is not None and s.F is not None and s.x0 is not None     # a user's plant
    assert all(F(x).denominator <= 10 ** case.asked["digits"] for row in exact.rows_of(s.A) for x in row)


@pytest.mark.parametrize("design", ["observer-basic", "observer-extended"])
@FEW
@given(data=__import__("hypothesis").strategies.data())
def test_a_measured_input_puts_the_maps_input_among_the_outputs(design, data):
    case = data.draw(users_problems(design=design, min_dim=4, max_dim=16, measured_input=True))
    assert users_witness_holds(case)
    s = case.system
    assert exact.equal(exact.matrix(exact.rows_of(s.C)[:s.l]), s.H)          # C = [H; C2]
    assert case.asked["measured_input"] and s.p >= s.l


def test_measured_input_needs_an_observer_and_p_at_least_l():
    with pytest.raises(ValueError, match="measured_input"):
        users_problem(8, design="state-feedback", measured_input=True)
    with pytest.raises(ValueError, match="measured_input"):
        users_problem(8, design="observer-basic", l_dim=3, p=2, measured_input=True)


def test_negative_control_a_destabilized_plant_breaks_the_witness():
    case = users_problem(6, design="observer-basic", l_dim=2, p=2, seed=3)
    assert users_witness_holds(case)
    bad = _with(case.system, A=case.system.A + exact.identity(6) * exact.qq(10 ** 4))
    case.system = bad
    assert not users_witness_holds(case)


@pytest.mark.parametrize("design", ["observer-basic", "observer-extended", "state-feedback"])
@settings(max_examples=6, deadline=None, suppress_health_check=list(HealthCheck), database=None)
@given(data=__import__("hypothesis").strategies.data())
def test_certify_proves_every_users_problem(design, data):
    case = data.draw(users_problems(design=design, min_dim=3, max_dim=8))
    cert = certify(case.system, design)
    assert cert.status == "verified", (case.asked, cert.provenance)


def test_negative_control_an_asymmetric_H_G_has_no_basic_observer():
    """H G not symmetric: no symmetric P has G^T P = H (K = 0), so certify must not say verified."""
    case = users_problem(6, design="observer-basic", l_dim=2, p=2, seed=1)
    s = case.system
    h = exact.rows_of(s.H)
    h[0][0] += 1                                  # H G changes in its first row only (G's first row is nonzero)
    g0 = exact.rows_of(s.G)[0]
    assert any(g0), "the control needs G's first row nonzero"
    broken = _with(s, H=exact.matrix(h))
    hg = broken.H * broken.G
    if exact.is_symmetric(hg):                    # the change happened to keep H G symmetric: break it elsewhere
        h[0][1] += 1
        broken = _with(s, H=exact.matrix(h))
    assert not exact.is_symmetric(broken.H * broken.G)
    assert certify(broken, "observer-basic").status != "verified"
