"""Synthesis + exact recheck: the paper's cases and observer problems feasible by construction."""
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from certificates import read_certificate, verify_certificate
from workbench import certify, verify
from workbench.strategies import infeasible_observer_problems, observer_problems

pytestmark = pytest.mark.synthesis
MAX_DIM = 20 if settings.default.max_examples >= 1000 else 8     # thorough profile: n up to 20
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "workbench.cli", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd)


@pytest.mark.example1
def test_example1_basic_is_infeasible_exactly(tmp_path):
    out = tmp_path / "c.json"
    r = _cli("certify", EXAMPLES / "example1.toml", "--design", "observer-basic", "-o", out, "--json")
    assert r.returncode == 1, r.stderr
    assert json.loads(r.stdout)["status"] == "infeasible"
    data = read_certificate(out)
    assert data["status"] == "infeasible" and "dual" in data
    assert verify_certificate(data).holds
    assert _cli("verify", out).returncode == 0


@pytest.mark.example1
def test_example1_extended_is_certified(tmp_path):
    out = tmp_path / "c.json"
    r = _cli("certify", EXAMPLES / "example1.toml", "--design", "observer-extended", "-o", out)
    assert r.returncode == 0, r.stdout + r.stderr
    assert _cli("verify", out, "--json").returncode == 0


def test_section6_basic_is_certified(tmp_path):
    out = tmp_path / "c.json"
    r = _cli("certify", EXAMPLES / "section6.toml", "--design", "observer-basic", "-o", out, "--json")
    assert r.returncode == 0, r.stderr
    obj = json.loads(r.stdout)
    assert obj["status"] == "verified" and all(c["holds"] for c in obj["claims"])


def test_verify_names_the_false_claim(tmp_path):
    data = json.loads((EXAMPLES / "section6.paper-witness.cert.json").read_text())
    data["witness"]["P"] = [["1", "0"], ["0", "-1"]]
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(data))
    r = _cli("verify", f, "--json")
    assert r.returncode == 1
    assert "P positive definite" in json.loads(r.stdout)["failed"]


@pytest.mark.parametrize("content", ["{", '{"format": "x"}', "[]", ""])
def test_verify_bad_file_is_exit_2_one_line(tmp_path, content):
    f = tmp_path / "bad.json"
    f.write_text(content)
    r = _cli("verify", f)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr and str(f) in r.stderr


def test_certify_bad_system_is_exit_2_and_writes_nothing(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('form = "lure"\n[matrices]\nA = [["__import__(\'os\').system(\'echo hi\')"]]\nG=[[1]]\nH=[[1]]\nC=[[1]]\n')
    r = _cli("certify", f, "--design", "observer-basic", cwd=tmp_path)
    assert r.returncode == 2 and "matrices.A" in r.stderr and "Traceback" not in r.stderr
    assert "hi" not in r.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_without_output_nothing_is_written(tmp_path):
    """certify without -o writes no file anywhere (it says how to keep the certificate)."""
    existing = tmp_path / "section6.observer-basic.cert.json"
    existing.write_text("mine")
    r = _cli("certify", EXAMPLES / "section6.toml", "--design", "observer-basic", cwd=tmp_path)
    assert r.returncode == 0 and "nothing written" in r.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["section6.observer-basic.cert.json"]
    assert existing.read_text() == "mine"


def test_output_dash_is_stdout_and_o_names_the_file(tmp_path):
    r = _cli("certify", EXAMPLES / "section6.toml", "--design", "observer-basic", "-o", "-", cwd=tmp_path)
    assert r.returncode == 0 and json.loads(r.stdout)["status"] == "verified" and "verified" in r.stderr
    assert not list(tmp_path.iterdir())
    out = tmp_path / "c.json"
    out.write_text("old")
    assert _cli("certify", EXAMPLES / "section6.toml", "--design", "observer-basic", "-o", out).returncode == 0
    assert json.loads(out.read_text())["status"] == "verified"        # -o names it: replaced, as the contract says


@settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(observer_problems(min_dim=1, max_dim=MAX_DIM, extended=False, max_scale_exponent=2))
def test_feasible_basic_problems_always_certify(problem):
    cert = certify(problem.system, "observer-basic")
    assert cert.status == "verified", (cert.provenance, [c.name for c in cert.verdict.failed] if cert.verdict else None)
    assert verify(cert).holds


@settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(observer_problems(min_dim=1, max_dim=MAX_DIM, extended=True, max_scale_exponent=2))
def test_feasible_extended_problems_always_certify(problem):
    cert = certify(problem.system, "observer-extended")
    assert cert.status == "verified", (cert.provenance, [c.name for c in cert.verdict.failed] if cert.verdict else None)


@given(infeasible_observer_problems(min_dim=2, max_dim=5))
def test_negative_control_infeasible_problems_never_verify(system):
    """H G not symmetric: no basic observer exists, and the pipeline must prove it exactly."""
    cert = certify(system, "observer-basic")
    assert cert.status == "infeasible" and cert.verdict.holds
    assert cert.provenance["infeasibility"].startswith("equality")


@pytest.mark.remark5
def test_feedthrough_system_is_certified_for_43(tmp_path):
    """A system with D != 0 (41): the observer designs certify the quadruple (43) (contract: remark5)."""
    out = tmp_path / "r5.json"
    r = _cli("certify", EXAMPLES / "remark5_feedthrough.toml", "--design", "observer-extended", "-o", out, "--json")
    assert r.returncode == 0, r.stdout + r.stderr
    names = [c["name"] for c in json.loads(r.stdout)["claims"]]
    assert "(43) >= 0" in names and "G^T P == H - K C" not in names
    data = read_certificate(out)
    assert verify_certificate(data).holds
    # boundary: a larger Q breaks (43) while Q stays positive definite
    q = [[str(Fraction(x) * 10) for x in row] for row in data["witness"]["Q"]]
    data["witness"]["Q"] = q
    failed = [c.name for c in verify_certificate(data).failed]
    assert "(43) >= 0" in failed and "Q positive definite" not in failed


# The thinnest margin certify promises to resolve: the witness's margin in the homogenized (30) of
# workbench.synthesis.lmi (min(lambda_min P, lambda_min Q, s) / trace P, s = 1), 100x the tolerances of the retry
# (lmi.TIGHT_CLARABEL, 1e-11).  Measured on 8000 draws of the strategy below (seeds 1 and 3): every draw at or above
# it verified; below it 6 of 1085 were not (infeasible-numerical or unverified), all at a witness margin under
# 2.7e-10.
RESOLVED_MARGIN = 1e-9


def _homogenized_margin(P, A_loop) -> float:
    """A witness's margin in the homogenized LMI: min(lambda_min P, lambda_min Q, s = 1) / trace P, Q = -(A^T P + P A)
    (floats: a measure for choosing which draws the test holds to, not a proof)."""
    import numpy as np

    P, A_loop = (np.array([[float(v) for v in row] for row in m], dtype=float) for m in (P, A_loop))
    Q = -(A_loop.T @ P + P @ A_loop)
    return min(np.linalg.eigvalsh(P).min(), np.linalg.eigvalsh(Q).min(), 1.0) / np.trace(P)


def _witness_margin(problem) -> float:
    from certificates import exact

    s = problem.system
    return _homogenized_margin(problem.P0, exact.rows_of(s.A - exact.matrix(problem.L0) * s.C))


def _verified_where_resolvable(cert, witness_margin: float) -> None:
    """The hard tests' rule: verified where the witness's margin is resolvable (RESOLVED_MARGIN); thinner, never a
    false answer (the LMI is feasible by construction, so never "infeasible")."""
    if witness_margin >= RESOLVED_MARGIN:
        assert cert.status == "verified", cert.provenance
    else:
        assert cert.status in ("verified", "infeasible-numerical", "unverified"), cert.provenance


@settings(max_examples=15, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(observer_problems(min_dim=1, max_dim=6, max_multipliers=6, max_scale_exponent=1, tiny_margin_exponent=6))
def test_hard_problems_certify(problem):
    """Hard cases: l up to n, Q0 scaled down to 1e-6, cond(P) up to ~1e5: verified where the witness's margin is
    resolvable (RESOLVED_MARGIN); thinner, never a false answer: (30) is feasible, so never "infeasible"."""
    _verified_where_resolvable(certify(problem.system, "observer-basic"), _witness_margin(problem))


def _plant_with_witness(A, P0, G, H, name, C=None, L0=None, K0=None, B=None):
    """A plant of the hard tests' draws under random seeds, with the witness (P0, L0, K0) of its construction checked
    exactly here: (30) is feasible (G^T P0 = H - K0 C, P0 > 0, Q > 0).  C, L0 and K0 zero, B ones, unless given."""
    from certificates import exact
    from workbench.model.systems import system_from_arrays

    m = lambda rows: exact.matrix([[Fraction(v) for v in row] for row in rows])
    n = len(A)
    Am, Pm, Gm, Hm = m(A), m(P0), m(G), m(H)
    Cm, Lm = m(C or [[0] * n]), m(L0 or [[0]] * n)
    Km = m(K0) if K0 else exact.zeros(Hm.shape[0], Cm.shape[0])
    Acl = Am - Lm * Cm
    assert exact.is_positive_definite(Pm) and Pm * Gm == (Hm - Km * Cm).transpose()
    assert exact.is_positive_definite(-(Acl.transpose() * Pm + Pm * Acl))
    return system_from_arrays(Am, Gm, Hm, Cm, B=m(B or [[1]] * n), form="lure", name=name)


def _nearly_lossless_plant():
    """The slowest mode of A decays at 6.7e-8; eig(Q0) >= 1e-8 against eig(P0) <= 4.03; the balancing stretches x1
    by 2048."""
    F = Fraction
    A = [[F(-113, 84000000), F(5, 42), F(1, 84000000), F(1, 28000000), F(-1, 175000)],
         [0, F(-1, 6000000), 0, F(1, 3), F(20, 3)], [0, 0, F(-1, 500000), 0, F(-1, 600000)],
         [F(13, 28000000), F(1, 42), F(1, 28000000), F(-1, 16800000), F(1, 350000)],
         [F(-43, 840000000), F(-23, 420), F(-13, 840000000), F(1, 280000000), F(-1, 1750000)]]
    P0 = [[F(1, 25), 0, 0, F(3, 100), F(1, 10)], [0, F(3, 100), 0, 0, 0], [0, 0, F(3, 100), 0, 0],
          [F(3, 100), 0, 0, F(3, 25), F(3, 10)], [F(1, 10), 0, 0, F(3, 10), 4]]
    return _plant_with_witness(A, P0, [[0], [10], [10], [10], [0]], [[F(3, 10), F(3, 10), F(3, 10), F(6, 5), 3]],
                               "nearly lossless")


def _stretched_by_balancing_plant():
    """eig(Q0) = 1e-6 against eig(P0) <= 3, the margin the strategy names; x1's row in A is of order 1 and its
    column of order 1e-7, so the balancing stretches x1 by 2048 and trace P' = 1 sits on p'11 = 2048^2 p11."""
    F = Fraction
    A = [[F(-1, 3000000), 0, F(2, 3), 0, F(1, 6000000)], [0, F(-1, 2000000), 0, 0, 0],
         [0, 0, F(-1, 2000000), 0, 2], [0, 0, 0, F(-1, 2000000), 0],
         [F(1, 6000000), 0, F(-4, 3), 0, F(-1, 3000000)]]
    P0 = [[2, 0, 0, 0, 1], [0, 1, 0, 0, 0], [0, 0, 1, 0, 0], [0, 0, 0, 1, 0], [1, 0, 0, 0, 2]]
    return _plant_with_witness(A, P0, [[1], [0], [0], [0], [0]], [[2, 0, 0, 0, 1]], "stretched by balancing")


def _plant_with_a_candidate():
    """The first solve's margin is 8.6e-9 > 0 with candidates that no rounding makes exact (the data file's why)."""
    data = json.loads((Path(__file__).parent / "data" / "thin_margins" / "with_candidate.json").read_text())
    return _plant_with_witness(data["A"], data["P0"], data["G"], data["H"], "a candidate", C=data["C"], L0=data["L0"])


def _extended_plant():
    """An extended design (K0 != 0) whose first solve ends within TIGHT_RETRY_BELOW of zero (the data file's why)."""
    data = json.loads((Path(__file__).parent / "data" / "thin_margins" / "extended.json").read_text())
    return _plant_with_witness(data["A"], data["P0"], data["G"], data["H"], "extended, thin", C=data["C"],
                               L0=data["L0"], K0=data["K0"], B=data["B"])


UNRESOLVED = [(_nearly_lossless_plant, "observer-basic"), (_stretched_by_balancing_plant, "observer-basic"),
              (_plant_with_a_candidate, "observer-basic"), (_extended_plant, "observer-extended")]
UNRESOLVED_IDS = ["nearly lossless", "stretched by balancing", "a candidate", "extended"]


@pytest.mark.parametrize("plant, design", UNRESOLVED, ids=UNRESOLVED_IDS)
def test_a_margin_the_first_solve_cannot_resolve_is_solved_again_unbalanced_and_tightly(plant, design):
    from workbench.synthesis.lmi import TIGHT_RETRY_BELOW

    cert = certify(plant(), design)
    assert cert.status == "verified", cert.provenance
    retry = cert.provenance["unresolved_retry"]
    assert abs(cert.provenance["homogenized_margin"]) < TIGHT_RETRY_BELOW and 0 < retry["homogenized_margin"]
    assert retry["balanced"] is False


@pytest.mark.parametrize("plant, design", UNRESOLVED, ids=UNRESOLVED_IDS)
def test_without_the_retry_these_plants_are_not_certified(monkeypatch, plant, design):
    # negative control of the test above and of the hard property tests (each plant is one of their draws): the
    # first solve alone leaves them infeasible-numerical or unverified (no proof either way)
    from workbench.synthesis import lmi

    monkeypatch.setattr(lmi, "margin_unresolved", lambda result: False)
    cert = certify(plant(), design)
    assert cert.status in ("infeasible-numerical", "unverified") and "unresolved_retry" not in cert.provenance


# Measured on 4500 draws of this strategy (500 of seed 1, 2000 each of seeds 2 and 3; 2026-12-24): every draw
# verified, 7 through the retry (the 6 of seed 2 each infeasible-numerical without it), 255 of seed 2's 2000 at a
# witness margin below RESOLVED_MARGIN.
@settings(max_examples=15, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(observer_problems(min_dim=1, max_dim=6, max_multipliers=6, max_scale_exponent=1, tiny_margin_exponent=6,
                         extended=True))
def test_hard_extended_problems_certify(problem):
    """The hard cases of test_hard_problems_certify for the extended observer (K0 != 0 in H = G^T P0 + K0 C):
    verified where the witness's margin is resolvable; thinner, never a false answer."""
    _verified_where_resolvable(certify(problem.system, "observer-extended"), _witness_margin(problem))


def _state_feedback_plant():
    """Theorem 6's LMI feasible with the witness (Px0, M0) checked exactly here; the first solve's candidate
    (t = 3.3e-7) verifies at no rounding (the data file's why)."""
    from certificates import exact
    from workbench.model.systems import system_from_arrays

    data = json.loads((Path(__file__).parent / "data" / "thin_margins" / "state_feedback.json").read_text())
    A, B, G, H, P, M = (exact.matrix([[Fraction(v) for v in row] for row in data[k]])
                        for k in ("A", "B", "G", "H", "Px0", "M0"))
    Acl = A + B * M
    assert exact.is_positive_definite(P) and P * G == H.transpose()
    assert exact.is_positive_definite(-(Acl.transpose() * P + P * Acl))
    return system_from_arrays(A, G, H, exact.zeros(1, A.shape[0]), B=B, form="lure", name="state feedback")


def test_a_state_feedback_candidate_no_rounding_verifies_is_solved_again_at_tight_settings():
    cert = certify(_state_feedback_plant(), "state-feedback")
    assert cert.status == "verified", cert.provenance
    assert cert.provenance["unresolved_retry"]["homogenized_margin"] > 0


def test_the_state_feedback_retry_at_the_default_settings_does_not_certify_it(monkeypatch):
    # negative control: the same retry without TIGHT_FEEDBACK_CLARABEL's settings is the first solve again
    from workbench.synthesis import lmi

    monkeypatch.setattr(lmi, "TIGHT_FEEDBACK_CLARABEL", None)
    cert = certify(_state_feedback_plant(), "state-feedback")
    assert cert.status == "unverified" and "unresolved_retry" in cert.provenance


@pytest.mark.example1
def test_an_infeasible_design_at_the_boundary_is_proved_before_any_retry():
    # Example 1's family has t ~ 0 too (64 of 100 campaign instances end the first solve unresolved); the Farkas
    # search proves them infeasible first, so they do not pay the retry (before the search, it made the example1
    # campaign 1.5x slower)
    from certificates import exact
    from workbench.model.systems import system_from_arrays
    from workbench.synthesis import lmi

    m = lambda rows: exact.matrix([[Fraction(v) for v in row] for row in rows])
    system = system_from_arrays(m([[1, 1], [1, 1]]), m([[1], [0]]), m([[0, 1]]), m([[1, 2]]), form="lure",
                                name="Example-1 type n=2 j=1")
    first = lmi.solve_observer_lmi(*(system.num(k) for k in "AGHC"), extended=False)
    assert lmi.margin_unresolved(first)
    cert = certify(system, "observer-basic")
    assert cert.status == "infeasible" and cert.verdict.holds and "unresolved_retry" not in cert.provenance


def test_a_margin_is_unresolved_within_the_bound_of_zero_with_or_without_a_candidate():
    import numpy as np

    from workbench.synthesis.lmi import TIGHT_RETRY_BELOW, LmiResult, margin_unresolved

    def res(margin, P=None):
        return LmiResult(status="optimal", margin=margin, P=P)
    assert margin_unresolved(res(0.0)) and margin_unresolved(res(-0.99 * TIGHT_RETRY_BELOW))
    assert margin_unresolved(res(0.99 * TIGHT_RETRY_BELOW)) and margin_unresolved(res(1e-9, P=np.eye(2)))
    assert not margin_unresolved(res(-TIGHT_RETRY_BELOW)) and not margin_unresolved(res(TIGHT_RETRY_BELOW))
    assert not margin_unresolved(res(-1.0)) and not margin_unresolved(res(float("nan")))
    assert not margin_unresolved(res(1e-3, P=np.eye(2)))


def test_simulate_refuses_a_certificate_without_observer_gains(tmp_path):
    out = tmp_path / "sf.json"
    assert _cli("certify", EXAMPLES / "section6.toml", "--design", "state-feedback", "-o", out).returncode == 0
    r = _cli("simulate", EXAMPLES / "section6.toml", "--input", "zero", "--t-end", "1", "--h", "1/10",
             "--observer", out, "-o", tmp_path / "t.csv")
    assert r.returncode == 2 and "witness.L" in r.stderr and r.stderr.count("\n") == 1
    assert not (tmp_path / "t.csv").exists()


@pytest.mark.parametrize("design", ["observer-basic", "observer-extended"])
def test_large_observers_try_scs_first_and_fall_back(monkeypatch, design):
    """From SCS_FIRST_STATES states the observers are solved by SCS first; a candidate that does not verify
    falls back to the default order (here SCS's attempt is made to fail: the certificate comes from Clarabel),
    below CLARABEL_MAX_STATES only (above it Clarabel is not tried unless named)."""
    import workbench.synthesis as syn
    from workbench.strategies.users_data import users_problem

    s = users_problem(6, design=design, l_dim=2, p=2, seed=6).system
    monkeypatch.setattr(syn, "SCS_FIRST_STATES", 5)
    cert = syn.certify(s, design)
    assert cert.status == "verified" and cert.provenance["solvers"]["tried"] == ["SCS"]
    real = syn.SYNTHESIS[design]

    def scs_fails(system, design, *, solvers, **kw):
        if solvers.names == ("SCS",):
            return syn.Certificate(design=design, status="unverified", system=system)
        return real(system, design, solvers=solvers, **kw)

    monkeypatch.setitem(syn.SYNTHESIS, design, scs_fails)
    cert = syn.certify(s, design)
    assert cert.status == "verified" and cert.provenance["solvers"]["tried"][0] == "CLARABEL"
    monkeypatch.setattr(syn, "CLARABEL_MAX_STATES", 6)
    cert = syn.certify(s, design)
    assert cert.status == "unverified" and cert.provenance["solvers"]["tried"] == ["SCS"]


def test_large_observers_pay_the_tight_scs_solve_only_when_the_loose_one_fails(monkeypatch):
    """SCS first at eps = SCS_LOOSE_EPS; a loose candidate that verifies is kept (one solve); when none verifies the
    tight defaults (eps 1e-9) are tried next, then (below CLARABEL_MAX_STATES) the default order."""
    import workbench.synthesis as syn
    from workbench.strategies.users_data import users_problem

    s = users_problem(6, design="observer-basic", l_dim=2, p=2, seed=6).system
    monkeypatch.setattr(syn, "SCS_FIRST_STATES", 5)
    real = syn.SYNTHESIS["observer-basic"]
    calls = []

    def spy(system, design, *, solvers, **kw):
        calls.append((solvers.names, solvers.options_for(solvers.names[0]).get("eps")))
        return real(system, design, solvers=solvers, **kw)

    monkeypatch.setitem(syn.SYNTHESIS, "observer-basic", spy)
    assert syn.certify(s, "observer-basic").status == "verified"
    assert calls == [(("SCS",), syn.SCS_LOOSE_EPS)]

    def loose_fails(system, design, *, solvers, **kw):
        calls.append((solvers.names, solvers.options_for(solvers.names[0]).get("eps")))
        if solvers.options_for(solvers.names[0]).get("eps") == syn.SCS_LOOSE_EPS:
            return syn.Certificate(design=design, status="unverified", system=system)
        return real(system, design, solvers=solvers, **kw)

    calls.clear()
    monkeypatch.setitem(syn.SYNTHESIS, "observer-basic", loose_fails)
    cert = syn.certify(s, "observer-basic")
    assert cert.status == "verified" and calls == [(("SCS",), syn.SCS_LOOSE_EPS), (("SCS",), 1e-9)]


def test_a_problems_own_solver_settings_sit_between_the_workbenchs_and_the_users():
    from workbench.synthesis.lmi import TIGHT_FEEDBACK_CLARABEL
    from workbench.synthesis.solvers import SolverChoice

    plain = SolverChoice().options_for("CLARABEL")
    assert plain == {"static_regularization_constant": 1e-6}
    tight = SolverChoice().options_for("CLARABEL", TIGHT_FEEDBACK_CLARABEL)
    assert tight["static_regularization_constant"] == 1e-8 and tight["tol_feas"] == 1e-11
    user = SolverChoice(options={"CLARABEL": {"tol_feas": 1e-9}}).options_for("CLARABEL", TIGHT_FEEDBACK_CLARABEL)
    assert user["tol_feas"] == 1e-9 and user["static_regularization_constant"] == 1e-8
    assert SolverChoice().options_for("SCS", TIGHT_FEEDBACK_CLARABEL) == {"eps": 1e-9, "max_iters": 200_000}


@st.composite
def _state_feedback_problems(draw):
    """Plants for which Theorem 6's LMI is feasible by construction, as observer_problems builds (30)'s: Px0 > 0,
    Q0 > 0 scaled down to 1e-6, S skew, M0, then A = Px0^-1 (S - Q0 / 2) - B M0 and H = G^T Px0 (E = 0), the states
    scaled by 10^k, |k| <= 1.  Returns (system, Px0, M0)."""
    from certificates import exact
    from workbench.model.systems import system_from_arrays
    from workbench.strategies._internal import full_column_rank_rows, integer_rows, positive_definite_matrix

    n = draw(st.sampled_from(range(1, 7)))
    l_dim, m = draw(st.sampled_from(range(1, n + 1))), draw(st.integers(1, n))
    p0 = positive_definite_matrix(draw, n)
    q0 = positive_definite_matrix(draw, n) * exact.qq(Fraction(1, 10 ** draw(st.integers(0, 6))))
    up = integer_rows(draw, n, n)
    s = exact.matrix([[Fraction(up[i][j] if i < j else (-up[j][i] if i > j else 0)) for j in range(n)]
                      for i in range(n)])
    b, m0 = exact.matrix(integer_rows(draw, n, m)), exact.matrix(integer_rows(draw, m, n))
    g = exact.matrix(full_column_rank_rows(draw, n, l_dim))
    a = p0.inv() * (s - q0 * exact.qq(Fraction(1, 2))) - b * m0
    h = g.transpose() * p0
    k = [draw(st.integers(-1, 1)) for _ in range(n)]
    t = exact.matrix([[Fraction(10) ** k[i] if i == j else 0 for j in range(n)] for i in range(n)])
    ti = exact.matrix([[Fraction(10) ** -k[i] if i == j else 0 for j in range(n)] for i in range(n)])
    system = system_from_arrays(t * a * ti, t * g, h * ti, exact.zeros(1, n), B=t * b, form="lure",
                                name=f"state feedback n={n}")
    return system, ti.transpose() * p0 * ti, m0 * ti


def _feedback_witness_margin(problem) -> float:
    from certificates import exact

    system, px0, m0 = problem
    return _homogenized_margin(exact.rows_of(px0), exact.rows_of(system.A + system.B * m0))


@settings(max_examples=15, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(_state_feedback_problems())
def test_hard_state_feedback_problems_certify(problem):
    """Verified where the witness's margin (in Px, as _witness_margin) is resolvable; thinner, no false answer.
    On 3000 draws (seeds 1 and 2, margins down to 3e-11) all verified, 19 through the retry."""
    _verified_where_resolvable(certify(problem[0], "state-feedback"), _feedback_witness_margin(problem))


def test_negative_control_the_state_feedback_property_finds_a_coarse_rounding(monkeypatch):
    # the property of test_hard_state_feedback_problems_certify can fail: with rounding to 4 digits only and no
    # retry, hypothesis finds a resolvable draw that is not verified
    from hypothesis import Phase, find

    from workbench.synthesis import feedback, lmi

    monkeypatch.setattr(feedback, "DIGITS", (4,))
    monkeypatch.setattr(lmi, "solve_state_feedback_lmi", _without_retry(lmi.solve_state_feedback_lmi))

    def broken(problem):
        return (_feedback_witness_margin(problem) >= RESOLVED_MARGIN
                and certify(problem[0], "state-feedback").status != "verified")
    find(_state_feedback_problems(), broken, settings=settings(max_examples=200, derandomize=True, database=None,
                                                                phases=[Phase.generate],   # found is enough
                                                                suppress_health_check=list(HealthCheck)))


def _without_retry(solve):
    """solve_state_feedback_lmi with its retry's settings ignored (tight=True solves as the first solve did)."""
    def plain(*args, tight=False, **kw):
        return solve(*args, **kw)
    return plain
