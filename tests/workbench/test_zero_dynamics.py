"""The zero-dynamics construction (workbench.synthesis.zero_dynamics): a candidate of LMI (30) without an SDP when
the zero dynamics of (A, G, C) are Hurwitz.  Tested as propositions against independent judges: the users'-data
generator's exact witness says the problem is feasible, the kernel says whether the rounded candidate proves it;
negative controls break the construction or its hypothesis and must be refused."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import workbench.synthesis as syn
from workbench.errors import InputError
from workbench.strategies.users_data import users_problem, users_witness_holds
from workbench.synthesis import lmi, zero_dynamics
from workbench.synthesis.observer import certify_observer_zero_dynamics
from workbench.synthesis.zero_dynamics import zero_dynamics_abscissa, zero_dynamics_candidates

FEW = settings(max_examples=10, deadline=None, suppress_health_check=list(HealthCheck), database=None,
               derandomize=True)
OBSERVERS = ["observer-basic", "observer-extended"]


def _data(system):
    return tuple(system.num(k) for k in "AGHC")


@pytest.mark.parametrize("design", OBSERVERS)
@FEW
@given(n=st.integers(4, 12), l_dim=st.integers(1, 3), seed=st.integers(0, 2 ** 31),
       cond=st.floats(10, 1e4), digits=st.integers(4, 8))
def test_a_measured_map_input_makes_the_zero_dynamics_hurwitz_and_the_construction_verifies(design, n, l_dim, seed,
                                                                                         cond, digits):
    """H = G^T P0 measured (C = H, l = p): the witness makes (30) feasible, which forces the zero dynamics of
    (A, G, C) to be Hurwitz (the converse in the module docstring); the construction's rounded candidate is then
    verified by the kernel."""
    case = users_problem(n, design=design, l_dim=l_dim, p=l_dim, cond=cond, digits=digits, seed=seed,
                         measured_input=True)
    assert users_witness_holds(case)
    assert zero_dynamics_abscissa(*_data(case.system), extended=design == "observer-extended") < 0
    cert = certify_observer_zero_dynamics(case.system, design)
    assert cert is not None and cert.status == "verified" and cert.verdict.holds
    assert cert.provenance["solver"] == "none (zero dynamics)"


@pytest.mark.parametrize("design", OBSERVERS)
@FEW
@given(n=st.integers(5, 14), l_dim=st.integers(1, 3), extra=st.integers(1, 2), seed=st.integers(0, 2 ** 31))
def test_with_more_outputs_than_multipliers_hurwitz_zero_dynamics_suffice(design, n, l_dim, extra, seed):
    """C = [H; C2] with p > l: the condition is sufficient (module docstring); where A_kk is Hurwitz in one of the
    coordinates tried (H G = G^T P0 G > 0 here), the kernel verifies the construction's certificate."""
    case = users_problem(n, design=design, l_dim=l_dim, p=min(l_dim + extra, n - 1), seed=seed, measured_input=True)
    abscissa = zero_dynamics_abscissa(*_data(case.system), extended=design == "observer-extended")
    cert = certify_observer_zero_dynamics(case.system, design)
    if abscissa is not None and abscissa < 0:
        assert cert is not None and cert.verdict.holds
    else:
        assert cert is None


@pytest.mark.parametrize("design", OBSERVERS)
def test_negative_control_unstable_zero_dynamics_give_no_candidate(design):
    """Users' data whose zero dynamics are unstable (seed 1: abscissa 6.9) are outside the construction."""
    s = users_problem(8, design=design, l_dim=2, p=2, seed=1).system
    assert zero_dynamics_abscissa(*_data(s), extended=design == "observer-extended") > 0
    assert list(zero_dynamics_candidates(*_data(s), extended=design == "observer-extended")) == []
    assert certify_observer_zero_dynamics(s, design) is None


def test_negative_control_a_broken_construction_is_refused_by_the_kernel(monkeypatch):
    """The same pipeline with the gain dropped (L = 0 instead of the explicit injection) must not verify: the
    property test above can fail."""
    s = users_problem(8, design="observer-basic", l_dim=2, p=2, seed=3, measured_input=True).system
    assert certify_observer_zero_dynamics(s, "observer-basic") is not None
    monkeypatch.setattr(zero_dynamics, "output_injection", lambda M, C, N, Rc: np.zeros((C.shape[1], C.shape[0])))
    assert certify_observer_zero_dynamics(s, "observer-basic") is None


def test_the_construction_is_used_for_large_observers_without_an_sdp(monkeypatch):
    """From ZERO_DYNAMICS_FIRST_STATES on, certify takes the construction's certificate and solves no SDP; where it
    does not apply, the SDP path runs as before."""
    monkeypatch.setattr(syn, "ZERO_DYNAMICS_FIRST_STATES", 5)
    real = syn.SYNTHESIS["observer-basic"]
    calls = []

    def spy(system, design, **kw):
        calls.append(design)
        return real(system, design, **kw)

    monkeypatch.setitem(syn.SYNTHESIS, "observer-basic", spy)
    good = users_problem(8, design="observer-basic", l_dim=2, p=2, seed=3, measured_input=True).system
    cert = syn.certify(good, "observer-basic")
    assert cert.status == "verified" and cert.provenance["solver"] == "none (zero dynamics)" and calls == []
    assert cert.provenance["solvers"]["tried"] == [] and cert.provenance["solvers"]["solves"] == 0
    bad = users_problem(8, design="observer-basic", l_dim=2, p=2, seed=1).system
    cert = syn.certify(bad, "observer-basic")
    assert cert.status == "verified" and calls == ["observer-basic"]
    assert cert.provenance["solver"] != "none (zero dynamics)"


def test_beyond_the_synthesis_limit_only_the_construction_runs(monkeypatch):
    """Above MAX_SYNTHESIS_STATES the SDP is refused, the construction is not: it certifies where it applies, and
    elsewhere the refusal says it was tried."""
    monkeypatch.setattr(syn, "ZERO_DYNAMICS_FIRST_STATES", 5)
    monkeypatch.setattr(lmi, "MAX_SYNTHESIS_STATES", 6)
    good = users_problem(8, design="observer-extended", l_dim=2, p=2, seed=3, measured_input=True).system
    assert syn.certify(good, "observer-extended").status == "verified"
    bad = users_problem(8, design="observer-extended", l_dim=2, p=2, seed=1).system
    with pytest.raises(InputError, match="zero-dynamics construction"):
        syn.certify(bad, "observer-extended")
    with pytest.raises(InputError, match="synthesis limit"):       # the rate search needs the SDP
        syn.certify(good, "observer-extended", maximize_rate=True)
