"""The direct route (Theorem 6 on the loop (55), E M terms kept): Section 6's loop, which Theorems 7-9 do not
cover (E = 1), certified, rechecked independently of the kernel, and simulated within its bound."""
import json
import subprocess
import sys
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest
import sympy

from certificates import read_certificate, verify_certificate

pytestmark = pytest.mark.direct_loop
ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "workbench", *map(str, args)], capture_output=True, text=True)


@pytest.fixture(scope="module")
def section6_loop(tmp_path_factory):
    out = tmp_path_factory.mktemp("loop") / "cl.json"
    r = _cli("certify", EXAMPLES / "section6.toml", "--design", "closed-loop", "-o", out, "--json")
    return r, out


def test_section6_loop_is_certified_by_the_direct_route(section6_loop):
    r, out = section6_loop
    assert r.returncode == 0, r.stdout + r.stderr
    obj = json.loads(r.stdout)
    assert obj["route"] == "direct" and obj["status"] == "verified"
    routes = obj["provenance"]["routes"]
    assert routes["separation"]["status"] == "not applicable" and routes["direct"]["status"] == "verified"
    assert F(obj["margins"]["decay_rate_lower"]) >= F(1, 25)


def _m(rows):
    return sympy.Matrix([[sympy.Rational(str(x)) for x in r] for r in rows])


def test_an_independent_exact_recheck_of_the_contracts_claims(section6_loop):
    """The contract's claims rebuilt with sympy.Matrix from the file alone (not through the kernel): Pcl = Pcl^T > 0,
    Qcl := -(A_cl^T Pcl + Pcl A_cl) > 0, G_cl^T Pcl = H_cl, G of full column rank, F >= 0, Qcl - 2 nu Pcl >= 0."""
    _, out = section6_loop
    d = json.loads(out.read_text())
    s, w = d["system"], d["witness"]
    A, B, C, G, H, E, Fv = (_m(s[k]) for k in ("A", "B", "C", "G", "H", "E", "F"))
    M, L, K, P = (_m(w[k]) for k in ("M", "L", "K", "Pcl"))
    n, l = A.shape[0], G.shape[1]
    Z = sympy.zeros
    Acl = sympy.BlockMatrix([[A + B * M, -B * M], [Z(n, n), A - L * C]]).as_explicit()
    Gcl = sympy.BlockMatrix([[G, Z(n, l)], [G, -G]]).as_explicit()
    Hcl = sympy.BlockMatrix([[H + E * M, -E * M], [H + E * M, -(H - K * C + E * M)]]).as_explicit()
    Q = -(Acl.T * P + P * Acl)
    nu = sympy.Rational(d["margins"]["decay_rate_lower"])
    assert P == P.T and P.is_positive_definite
    assert Q.is_positive_definite and (Q - 2 * nu * P).is_positive_semidefinite
    assert Gcl.T * P == Hcl and G.rank() == l and all(x >= 0 for x in Fv)


def test_verify_accepts_a_direct_certificate_written_by_someone_else(tmp_path):
    """A direct certificate written by hand (tests/certificates/corpus.py: direct_lcs) verifies through the
    command line; changing one entry of Pcl names the false claim."""
    sys.path.insert(0, str(ROOT / "tests" / "certificates"))
    from corpus import direct_lcs
    f = tmp_path / "direct.json"
    f.write_text(json.dumps(direct_lcs()))
    r = _cli("verify", f, "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["proposition"]["key"] == "closed-loop/direct"
    bad = direct_lcs()
    bad["witness"]["Pcl"][1][1] = "2"
    f.write_text(json.dumps(bad))
    r = _cli("verify", f, "--json")
    assert r.returncode == 1
    failed = json.loads(r.stdout)["failed"]
    assert "G_cl^T Pcl == H_cl" in failed


def test_the_section6_loop_stays_within_its_certified_bound(section6_loop, tmp_path):
    """simulate --controller: plant and observer coupled through u = M x_hat from the paper's initial state; the
    discrete analogue ||xi_{k+1}||_Pcl <= ||xi_k||_Pcl / (1 + h nu) holds on every step and at the initial jump,
    read back from the CSV the command wrote."""
    import numpy as np
    from types import SimpleNamespace

    from certificates import exact
    from theorems.direct_loop import DirectLoopInstance, conclusion
    from workbench import load_system
    from workbench.io.trajectories import read_csv
    from workbench.model.mappings import SeparableMap, complementarity
    from workbench.synthesis.certificate import Certificate

    _, cert_file = section6_loop
    traj_file = tmp_path / "loop.csv"
    r = _cli("simulate", EXAMPLES / "section6.toml", "--controller", cert_file, "--t-end", "30", "--h", "1/1000",
             "-o", traj_file)
    assert r.returncode == 0, r.stderr
    c = read_csv(traj_file)

    def stack(prefix, k):
        return np.stack([c[f"{prefix}{i + 1}"] for i in range(k)], 1)

    tr = SimpleNamespace(x=stack("x", 2), xhat=stack("xh", 2), p=stack("p", 1), phat=stack("ph", 1), tf=c["t"],
                         post_jump=c["jump"])
    system = load_system(EXAMPLES / "section6.toml")
    data = read_certificate(cert_file)
    cert = Certificate(design="closed-loop", status="verified", system=system, route="direct",
                       witness={k: exact.matrix(data["witness"][k]) for k in ("M", "L", "K", "Pcl")},
                       margins={k: F(v) for k, v in data["margins"].items()})
    assert cert.judged().verdict.holds
    inst = DirectLoopInstance(cert, system, SeparableMap((complementarity(),)), [10, 0], [0, 0], F(1, 1000))
    out = conclusion(tr, inst)
    assert out.holds and out.discrete_ratio <= 1.0, out.detail
    assert c["jump"][1] and np.linalg.norm(tr.x[-1]) < 1e-3 * np.linalg.norm(tr.x[0])


def test_direct_loop_campaign_at_300_examples():
    """The issue's acceptance size: 300 random loops with E != 0, direct certificate by construction, simulated
    through u = M x_hat; 0 violations of the discrete P-norm bound (the negative control is in test_campaigns)."""
    from theorems import module
    res = module("direct_loop").campaign(examples=300, seed=3)
    assert res.examples == 300 and res.hypothesis_failures == 0 and res.violations == 0, res.to_json()


def test_controller_needs_a_closed_loop_certificate(tmp_path):
    r = _cli("simulate", EXAMPLES / "section6.toml", "--controller", EXAMPLES / "section6.paper-witness.cert.json",
             "--t-end", "1", "--h", "1/10", "-o", tmp_path / "t.csv")
    assert r.returncode == 2 and "closed-loop" in r.stderr and r.stderr.count("\n") == 1


def test_asking_for_the_direct_route_does_not_call_separation_inapplicable():
    """E = 0 (the separation route applies): with route="direct" the provenance says it was not run, not that
    E != 0 (the old wording was false for this system)."""
    from workbench.strategies.users_data import users_problem
    from workbench.synthesis import certify
    s = users_problem(3, design="closed-loop", l_dim=1, p=1, seed=2).system
    assert s.canonical.input_free()
    routes = certify(s, "closed-loop", route="direct").provenance["routes"]
    assert routes["separation"] == {"status": "not run", "why": "route=direct was asked"}
    assert certify(s, "closed-loop").provenance["routes"]["separation"]["status"] == "verified"


def _floats(dm):
    return np.array([[float(v) for v in row] for row in dm.to_Matrix().tolist()], dtype=float)


def test_the_storage_step_solves_the_loops_equality_and_keeps_a_certified_point():
    """At the gains of Section 6's verified direct certificate the storage step (its Clarabel stopped at a primal
    residual of 1e-6) finds Pcl > 0 with a positive margin, and G_cl^T Pcl = H_cl(M, K) holds for its K (it fails
    when K is returned without undoing the homogenization)."""
    from workbench import certify, load_system
    from workbench.synthesis import lmi

    s = load_system(EXAMPLES / "section6.toml")
    cert = certify(s, "closed-loop", route="direct")
    assert cert.status == "verified"
    A, B, C, G, H, E = (s.num(k) for k in ("A", "B", "C", "G", "H", "effective_E"))
    M, L = _floats(cert.witness["M"]), _floats(cert.witness["L"])
    st = lmi.loop_storage_step(A, B, C, G, H, E, M, L, 0.0)
    assert st.status in ("optimal", "optimal-inaccurate") and st.t > 0
    assert np.linalg.eigvalsh(st.Pcl)[0] > 0
    _, g_cl, h_cl = lmi._loop_blocks(A, B, C, G, H, E, M, L, st.K)
    assert np.linalg.norm(g_cl.T @ st.Pcl - h_cl) <= 1e-6 * np.linalg.norm(h_cl)


def test_a_storage_step_at_gains_that_admit_no_storage_says_so():
    """Users' data (n = 10) at the starting gains of the outer search: the homogenized optimum has t* <= 0 with s
    at its floor, reported as ``no-storage`` without a Pcl (a Pcl divided by s ~ 0 is noise), where the test
    above (gains that admit one) gets a Pcl."""
    from workbench.strategies.users_data import users_problem
    from workbench.synthesis import lmi

    s = users_problem(10, design="closed-loop", seed=10).system
    A, B, C, G, H, E = (s.num(k) for k in ("A", "B", "C", "G", "H", "effective_E"))
    sf = lmi.solve_state_feedback_lmi(A, B, G, H, E)
    ob = lmi.solve_observer_lmi(A, G, H, C, extended=True, eliminate_gain=False)     # the route's start
    st = lmi.loop_storage_step(A, B, C, G, H, E, sf.M, ob.L, 0.0)
    assert st.status == "no-storage" and st.Pcl is None and st.t < 0


def test_the_alternations_cached_problems_answer_as_fresh_ones():
    """The storage and gain steps keep one compiled problem per plant (cvxpy Parameters) and only substitute the
    numbers: calls interleaved over two plants of the same shapes, each step asked twice with other numbers, give
    exactly what a freshly built problem gives (the controls: the two plants' answers differ, and so do a step's
    two answers, so a problem kept for the wrong plant or with stale numbers would show)."""
    from workbench.strategies.users_data import users_problem
    from workbench.synthesis import lmi

    plants = [users_problem(3, design="closed-loop", l_dim=1, p=1, seed=k).system for k in (2, 3)]

    def steps(s, fresh):
        A, B, C, G, H, E = (s.num(k) for k in ("A", "B", "C", "G", "H", "effective_E"))
        M = lmi.solve_state_feedback_lmi(A, B, G, H, E).M
        L = lmi.solve_observer_lmi(A, G, H, C, extended=True, eliminate_gain=False).L
        out = []
        for scale in (1.0, 0.5):
            if fresh:
                lmi._STEP_CACHE.__dict__.clear()
            st = lmi.loop_storage_step(A, B, C, G, H, E, scale * M, L, 0.0)
            if fresh:
                lmi._STEP_CACHE.__dict__.clear()
            by_rate = lmi.loop_gain_step(A, B, C, G, H, E, st.Pcl, margin=st.t / 2)
            if fresh:
                lmi._STEP_CACHE.__dict__.clear()
            by_margin = lmi.loop_gain_step(A, B, C, G, H, E, st.Pcl, nu=by_rate.nu / 2)
            out.append((st.t, by_rate.nu, by_margin.t))
        return out

    fresh = [steps(s, True) for s in plants]
    lmi._STEP_CACHE.__dict__.clear()
    assert [steps(plants[0], False), steps(plants[1], False), steps(plants[0], False)] == [fresh[0], fresh[1], fresh[0]]
    assert np.all(np.isfinite(fresh[0])) and fresh[0] != fresh[1]
    assert all(a != b for a, b in zip(*fresh[0]))
