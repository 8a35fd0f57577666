"""Section 5: state feedback, closed-loop certificates, the P-matrix test, the paper's plant."""
import json
import subprocess
import sys
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from certificates import exact, read_certificate, verify_certificate
from workbench import load_system, system_from_arrays
from workbench.model.loops import closed_loop_system
from workbench.synthesis.feedback import certify_state_feedback
from workbench.synthesis.loop import certify_closed_loop, certify_separation
from workbench.simulation import simulate
from workbench.model.signals import constant

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
L_PAPER = [[F(1, 10)], [F(1, 10)]]


@pytest.mark.theorem6
def test_section6_state_feedback_is_certified_and_verifies(tmp_path):
    out = tmp_path / "sf.json"
    r = subprocess.run([sys.executable, "-m", "workbench.cli", "certify", str(EXAMPLES / "section6.toml"),
                        "--design", "state-feedback", "-o", str(out), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert verify_certificate(read_certificate(out)).holds


@pytest.mark.theorem9
def test_section6_loop_is_outside_the_separation_route_because_E_is_1():
    """u = M x_hat with E = 1 makes z = H x + E M x_hat: the loop (58), which the paper leaves open.  The
    separation route says it does not apply and why (the constraint depends on u), as the auto route does; a
    certificate forged for it is refuted by the kernel (tests/workbench/test_canonical_system.py)."""
    from workbench.synthesis.loop import certify_separation
    cert = certify_separation(load_system(EXAMPLES / "section6.toml"))
    assert cert.status == "not-applicable" and cert.route == "separation"
    assert "(58)" in cert.provenance["why"] and "--route direct" in cert.provenance["why"]


@pytest.mark.theorem9
def test_section6_plant_with_E0_closed_loop_certified_simulated_decaying():
    s6 = load_system(EXAMPLES / "section6.toml")
    s0 = system_from_arrays(exact.rows_of(s6.A), exact.rows_of(s6.G), exact.rows_of(s6.H), exact.rows_of(s6.C),
                            B=exact.rows_of(s6.B), form="lcs", name="Section 6, E = 0")
    cert = certify_separation(s0, observer=(L_PAPER, [[0]]), observer_P=[[1, 0], [0, 1]], sharp=False)
    assert cert.status == "verified", [c.name for c in cert.verdict.failed]
    c = cert.constants
    tr = simulate(closed_loop_system(s0, cert.exact("M"), L_PAPER), constant([0]), 20, "1/1000", x0=[10, 0, 10, 0])
    norms = np.linalg.norm(tr.x, axis=1)
    bound = float(c["sigma"]) * norms[0] * np.exp(-float(c["mu"]) * tr.tf)
    assert np.all(norms <= bound) and norms[-1] < norms[0] / 5
    # the paper's own loop (E = 1): not certified, but it decays in simulation too
    tr1 = simulate(closed_loop_system(s6, cert.exact("M"), L_PAPER), constant([0]), 20, "1/1000", x0=[10, 0, 10, 0])
    assert np.linalg.norm(tr1.x[-1]) < np.linalg.norm(tr1.x[0]) / 5


@pytest.mark.theorem7
@settings(max_examples=8, deadline=None)
@given(st.data())
def test_random_closed_loop_problems_certify(data):
    """Problems with both triples strictly passive by construction: certify closed-loop succeeds."""
    from theorems.loop_instances import closed_loop_instances
    inst = data.draw(closed_loop_instances(form="lcs"))
    rows = exact.rows_of
    d = inst.sysd
    s = system_from_arrays(rows(d["A"]), rows(d["G"]), rows(d["H"]), rows(d["C"]), B=rows(d["B"]), form="lcs")
    cert = certify_closed_loop(s)
    assert cert.status == "verified", (cert.provenance, [c.name for c in cert.verdict.failed] if cert.verdict else None)
    from workbench import verify
    assert verify(cert).holds


@pytest.mark.theorem7
def test_closed_loop_constants_boundary_pair():
    """A certified closed-loop certificate; one rational step past mu's value it fails."""
    s6 = load_system(EXAMPLES / "section6.toml")
    s0 = system_from_arrays(exact.rows_of(s6.A), exact.rows_of(s6.G), exact.rows_of(s6.H), exact.rows_of(s6.C),
                            B=exact.rows_of(s6.B), form="lcs")
    cert = certify_separation(s0, observer=(L_PAPER, [[0]]), observer_P=[[1, 0], [0, 1]], sharp=False)
    data = json.loads(json.dumps(cert.to_json()))
    assert verify_certificate(data).holds
    data["witness"]["mu"] = str(F(data["witness"]["mu"]) + F(1, 10 ** 30))
    assert [c.name for c in verify_certificate(data).failed] == ["mu == pi / (2 c_max)"]
    data = json.loads(json.dumps(cert.to_json()))
    data["witness"]["sigma"] = "1"
    assert "sigma^2 >= c_max / c_min, sigma >= 0" in [c.name for c in verify_certificate(data).failed]


@pytest.mark.theorem6
def test_no_state_feedback_gets_an_exact_dual_certificate(tmp_path):
    """The dual of Example 1: H X = G^T forces X_11 = 0; the transposed Farkas certificate proves it."""
    out = tmp_path / "nsf.json"
    r = subprocess.run([sys.executable, "-m", "workbench.cli", "certify", str(EXAMPLES / "no_state_feedback.toml"),
                        "--design", "state-feedback", "-o", str(out), "--json"], capture_output=True, text=True)
    assert r.returncode == 1 and json.loads(r.stdout)["status"] == "infeasible"
    data = read_certificate(out)
    assert data["dual"]["kind"] == "state-feedback-farkas" and verify_certificate(data).holds
    data["dual"]["Y"] = [["1", "1"]]
    assert not verify_certificate(data).holds


@pytest.mark.theorem6
def test_state_feedback_synthesis_uses_the_loops_triple_with_E():
    """The review's divergence, from the engine's side: for the plant whose E-blind feedback M = [[0, 0], [0, 1]]
    admits the exact solution x(t) = e^t (1, -1), certify finds a feedback verified for (A + BM, G, H + EM), and
    the loop it defines decays in simulation from that very state."""
    s = system_from_arrays([[-1, 2], [-2, -2]], [[1], [0]], [[1, 0]], [[1, 0]], B=[[1, 0], [0, 1]], E=[[0, 1]],
                           F=[0], form="lcs", name="E-blind feedback diverges")
    cert = certify_state_feedback(s)
    assert cert.status == "verified", [c.name for c in cert.verdict.failed]
    m = cert.witness["M"]
    assert exact.equal(s.G.transpose() * cert.witness["Px"], s.H + s.E * m)
    loop = system_from_arrays(exact.rows_of(s.A + s.B * m), exact.rows_of(s.G), exact.rows_of(s.H + s.E * m),
                              exact.rows_of(s.C), form="lcs")
    tr = simulate(loop, constant([0]), 5, "1/200", x0=[1, -1])
    nu = float(cert.margins["decay_rate_lower"])
    px = cert.float("Px")
    v = np.sqrt(np.einsum("ij,jk,ik->i", tr.x, px, tr.x))
    assert v[-1] <= v[0] * np.exp(-nu * 5) * (1 + 1e-9)          # ||x(t)||_Px <= exp(-nu t) ||x(0)||_Px (implicit Euler)


@pytest.mark.theorem6
def test_diode_circuit_state_feedback_is_proved_impossible(tmp_path):
    """l = 2 != m = 1 (the Farkas multiplier is l x n); and FINDINGS.md 9: no M makes (27) strictly passive."""
    out = tmp_path / "sf.json"
    r = subprocess.run([sys.executable, "-m", "workbench.cli", "certify", str(EXAMPLES / "diode_circuit.toml"),
                        "--design", "state-feedback", "-o", str(out), "--json"], capture_output=True, text=True)
    assert r.returncode == 1 and json.loads(r.stdout)["status"] == "infeasible", r.stdout + r.stderr
    data = read_certificate(out)
    v = verify_certificate(data)
    assert v.holds and v.status == "infeasible" and len(data["dual"]["Y"]) == 2
