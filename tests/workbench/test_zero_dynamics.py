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
from workbench.synthesis.solvers import solver_choice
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
    """From ZERO_DYNAMICS_FIRST_STATES on, certify takes the construction's certificate and solves no SDP; where the
    zero dynamics are unstable and l = p, the reduced SDP in modal coordinates (one SCS solve, recorded); where
    neither applies (l < p, unstable zero dynamics), the SDP path runs as before."""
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
    unstable = users_problem(8, design="observer-basic", l_dim=2, p=2, seed=1).system
    cert = syn.certify(unstable, "observer-basic")
    assert cert.status == "verified" and calls == [] and "modal" in cert.provenance["formulation"]
    assert cert.provenance["solvers"]["tried"] == ["SCS"] and cert.provenance["solvers"]["solves"] == 1
    outside = users_problem(8, design="observer-basic", l_dim=2, p=3, seed=6).system      # abscissa 0.108
    cert = syn.certify(outside, "observer-basic")
    assert cert.status == "verified" and calls == ["observer-basic"]
    assert cert.provenance["solver"] != "none (zero dynamics)" and "modal" not in cert.provenance["formulation"]


def test_beyond_the_synthesis_limit_only_the_construction_runs(monkeypatch):
    """Above MAX_SYNTHESIS_STATES the SDP in (P, L) is refused, the construction and the modal SDP are not: they
    certify where they apply, and elsewhere the refusal says they were tried."""
    monkeypatch.setattr(syn, "ZERO_DYNAMICS_FIRST_STATES", 5)
    monkeypatch.setattr(lmi, "MAX_SYNTHESIS_STATES", 6)
    good = users_problem(8, design="observer-extended", l_dim=2, p=2, seed=3, measured_input=True).system
    assert syn.certify(good, "observer-extended").status == "verified"
    unstable = users_problem(8, design="observer-extended", l_dim=2, p=2, seed=1).system
    assert syn.certify(unstable, "observer-extended").status == "verified"           # the modal SDP
    outside = users_problem(8, design="observer-extended", l_dim=2, p=3, seed=6).system
    with pytest.raises(InputError, match="zero-dynamics construction"):
        syn.certify(outside, "observer-extended")
    with pytest.raises(InputError, match="synthesis limit"):       # the rate search needs the SDP
        syn.certify(good, "observer-extended", maximize_rate=True)


@pytest.mark.parametrize("design", OBSERVERS)
@FEW
@given(n=st.integers(5, 14), l_dim=st.integers(1, 3), seed=st.integers(0, 2 ** 31), cond=st.floats(10, 1e3))
def test_where_the_zero_dynamics_are_unstable_the_modal_sdp_verifies(design, n, l_dim, seed, cond):
    """Users' data with l = p (feasible by the generator's exact witness, whatever the zero dynamics): wherever the
    kernel coordinates exist, the construction (Hurwitz A_kk) or the reduced SDP in modal coordinates (otherwise)
    gives a certificate the kernel verifies; for the basic observer the reduction is exact (module docstring), so
    a feasible problem must not be lost there."""
    case = users_problem(n, design=design, l_dim=l_dim, p=l_dim, cond=cond, seed=seed)
    assert users_witness_holds(case)
    abscissa = zero_dynamics_abscissa(*_data(case.system), extended=design == "observer-extended")
    cert = certify_observer_zero_dynamics(case.system, design, sdp=solver_choice(("SCS",)))
    if abscissa is None:
        assert cert is None
        return
    assert cert is not None and cert.status == "verified" and cert.verdict.holds
    assert ("modal" in cert.provenance["formulation"]) == (abscissa >= 0)


@pytest.mark.parametrize("mutant", ["no Y", "lam transposed"])
def test_negative_control_a_broken_modal_sdp_is_refused(monkeypatch, mutant):
    """The modal SDP's candidate with Y dropped from P' (P' = P0), or solved for the transposed Lyapunov operator
    (lam Yh + Yh lam^T, the convention slip of scipy's solve_continuous_lyapunov), must not verify: the property
    test above can fail.  (On the 8-state seed-1 system the transposed operator happens to give a feasible
    candidate too: the 12-state seed-1 system has less slack.)"""
    s = users_problem(12, design="observer-basic", l_dim=2, p=2, seed=1).system
    choice = lambda: solver_choice(("SCS",))
    assert certify_observer_zero_dynamics(s, "observer-basic", sdp=choice()) is not None
    real = lmi.modal_lyapunov_lmi
    if mutant == "no Y":
        mutated = lambda lam, m0, **kw: (lambda r: (0 * r[0], *r[1:]))(real(lam, m0, **kw))
    else:
        mutated = lambda lam, m0, **kw: real(lam.T, m0, **kw)
    monkeypatch.setattr(zero_dynamics, "modal_lyapunov_lmi", mutated)
    assert certify_observer_zero_dynamics(s, "observer-basic", sdp=choice()) is None


def _block_sizes(lam):
    sizes, i, m = [], 0, lam.shape[0]
    while i < m:
        j = i + 1
        while j < m and (np.any(lam[i:j, j:] != 0) or np.any(lam[j:, i:j] != 0)):
            j += 1
        sizes.append(j - i)
        i = j
    return sizes


@FEW
@given(m=st.integers(2, 14), seed=st.integers(0, 2 ** 31), twins=st.integers(0, 3))
def test_the_block_modal_basis_is_a_similarity_to_a_block_diagonal_form(m, seed, twins):
    """a V = V lam with lam block diagonal (blocks of any size, in diagonal order).  Random dense a, with up to three
    pairs of real eigenvalues 1e-7 apart planted by a similarity (near-defective: the eigenvector basis is then
    ill-conditioned).  Tolerance: Schur and each Sylvester decoupling are backward stable to a few eps ||a||, and each
    of the at most m decouplings multiplies columns of V by a coupling with entries <= MODAL_COUPLING_BOUND = 10, so
    the residual stays below m * 10 * 100 eps ||a|| ||V|| (3e-12 relative at m = 14)."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=m)
    for k in range(min(twins, m // 2)):
        d[2 * k + 1] = d[2 * k] + 1e-7
    core = np.diag(d) + np.triu(rng.normal(size=(m, m)), 1)
    T = rng.normal(size=(m, m)) + m * np.eye(m)
    a = T @ core @ np.linalg.inv(T)
    V, lam = zero_dynamics.modal_basis(a)
    resid = np.linalg.norm(a @ V - V @ lam, 2)
    assert resid <= m * 10 * 100 * np.finfo(float).eps * np.linalg.norm(a, 2) * np.linalg.norm(V, 2)
    assert sum(_block_sizes(lam)) == m and np.linalg.matrix_rank(V) == m


def test_close_eigenvalues_share_a_block_and_keep_the_basis_well_conditioned(monkeypatch):
    """Two real eigenvalues 1e-9 apart with a coupling of 1: their eigenvectors are nearly parallel (cond about
    1e9), the block basis joins them (cond below 100).  Negative control: with the coupling bound lifted, nothing is
    joined and the conditioning comes back."""
    a = np.array([[-1.0, 1.0, 0.3], [0.0, -1.0 - 1e-9, 0.5], [0.0, 0.0, -3.0]])
    V, lam = zero_dynamics.modal_basis(a)
    Vn = V / np.linalg.norm(V, axis=0)
    assert 2 in _block_sizes(lam) and np.linalg.cond(Vn) < 100
    monkeypatch.setattr(zero_dynamics, "MODAL_COUPLING_BOUND", 1e300)
    V, lam = zero_dynamics.modal_basis(a)
    assert _block_sizes(lam) == [1, 1, 1] and np.linalg.cond(V / np.linalg.norm(V, axis=0)) > 1e6


def test_hopeless_grids_are_skipped_and_the_finest_is_always_tried(monkeypatch):
    """A grid whose spacing exceeds HOPELESS_GRID times the float margin is not tried; a candidate without a positive
    margin keeps every grid; one finer than every grid keeps the finest."""
    from workbench.synthesis import observer

    hopeful_digits = observer.hopeful_digits
    monkeypatch.setattr(observer, "HOPELESS_GRID", 10.0)   # the cases below are worked out by hand for this factor
    assert hopeful_digits((4, 6, 8, 10), 2e-7) == [6, 8, 10]
    assert hopeful_digits((4, 6, 8, 10), 1e-3) == [4, 6, 8, 10]
    assert hopeful_digits((4, 6, 8), 1e-20) == [8]
    assert hopeful_digits((4, 6), float("nan")) == [4, 6] and hopeful_digits((4, 6), -1.0) == [4, 6]


# a 5-state observer problem of workbench.strategies.observer_problems(max_scale_exponent=3) (state scaled by
# powers of 10 up to 10^3: cond(P) about 4e13), found by a search over 65 drawn problems with l = p
ILL_CONDITIONED = {
    "A": [
        ["-58349/1000766", "5499373/1000766000000", "218893/12509575000", "318997/38491000000", "-1415681/25019150000"],
        ["-2327121500000/500383", "-1025012/500383", "-14553000/500383", "-211247/38491", "19086270/500383"],
        ["-159542050000/500383", "2928421/10007660", "-1939037/1000766", "195033/769820", "-3731545/1000766"],
        ["-6306101000000/500383", "6734373/1000766", "-11763610/500383", "-12433/76982", "-12690870/500383"],
        ["34111800000/500383", "8608433/10007660", "1011571/500383", "986577/769820", "-11838319/1000766"],
    ],
    "G": [
        ["1/500", "3/1000"],
        ["0", "1000"],
        ["200", "-100"],
        ["-1000", "-2000"],
        ["100", "0"],
    ],
    "H": [
        ["36000", "-1/40", "23/100", "-13/500", "11/100"],
        ["46000", "3/100", "-7/20", "-41/1000", "49/100"],
    ],
    "C": [
        ["3000", "-3/1000", "0", "-1/500", "1/50"],
        ["-2000", "-1/1000", "-1/100", "-3/1000", "1/50"],
    ],
}


def test_the_gain_refitted_to_the_rounded_storage_is_what_verifies_an_ill_conditioned_candidate(monkeypatch):
    """The modal SDP's candidate for ILL_CONDITIONED has float margin 2.5e-14; rounded as the SDP's candidates are
    (L rounded from the float L), no grid up to 16 digits verifies; with L solved again from the rounded, projected
    P (refit_gain, the default for these candidates) the kernel verifies it at 16 digits.  So the refit is tested
    by a case that fails without it (the mutant refit_gain=False)."""
    import dataclasses

    from workbench.model.systems import system_from_arrays

    s = system_from_arrays(*(ILL_CONDITIONED[k] for k in "AGHC"))
    cert = certify_observer_zero_dynamics(s, "observer-basic", sdp=solver_choice(("SCS",)))
    assert cert is not None and cert.verdict.holds and "modal" in cert.provenance["formulation"]
    real = zero_dynamics.zero_dynamics_candidates
    plain = lambda *a, **k: (dataclasses.replace(c, refit_gain=False) for c in real(*a, **k))
    monkeypatch.setattr(zero_dynamics, "zero_dynamics_candidates", plain)
    assert certify_observer_zero_dynamics(s, "observer-basic", sdp=solver_choice(("SCS",))) is None
