"""One canonical system behind every verdict and every run (contract v1.2, issue 19).

Section 6 can be written four ways the formats allow: the LCS (21) with E = 1; the Lur'e form with the
complementarity map and E = 1; the Lur'e form with a normal-cone map S(t) = {z : z + u >= 0} (M = 1, N = 1) and
no E; the same map with N left out and E = 1 in the plant.  They are one system: the kernel's verdicts must be
the same, both integrator loops must run the same numbers, and a certificate for one spelling is a certificate
for the others.  A spelling that looks like E = 0 (the normal-cone one) must never be certified by the separation
route of Theorems 7-9, which needs a constraint on H x alone (the attack of the review: it was "verified").
"""
import copy
import json
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest

from certificates import verify_certificate
from certificates.canonical import canonical_of, differences, translation
from certificates import exact
from workbench import load_system
from workbench.model.signals import parse_input_spec
from workbench.simulation import simulate, simulate_loop

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "workbench" / "examples"

pytestmark = pytest.mark.cli

BASE = (EXAMPLES / "section6.toml").read_text()


def _lure(text):
    return text.replace('form = "lcs"', 'form = "lure"')


SPELLINGS = {
    "lcs, E in the plant": BASE,
    "lure, complementarity, E in the plant": _lure(BASE),
    "lure, normal cone M = 1, N = 1": _lure(BASE).replace("E = [[1]]\n", "").replace("F = [0]\n", "").replace(
        'kind = "complementarity"', 'kind = "normal-cone"\nM = [[1]]\nN = [[1]]\nF = [0]'),
    "lure, normal cone M = 1, E in the plant": _lure(BASE).replace('kind = "complementarity"',
                                                                    'kind = "normal-cone"\nM = [[1]]'),
}
SCALED = _lure(BASE).replace("E = [[1]]\n", "").replace('kind = "complementarity"',
                                                         'kind = "normal-cone"\nM = [[2]]\nN = [[2]]')


@pytest.fixture(scope="module")
def spelled(tmp_path_factory):
    d = tmp_path_factory.mktemp("spellings")
    out = {}
    for i, (name, text) in enumerate({**SPELLINGS, "scaled rows": SCALED}.items()):
        (d / f"s{i}.toml").write_text(text)
        out[name] = d / f"s{i}.toml"
    return out


@pytest.fixture(scope="module")
def certificates_of_s1():
    from workbench.synthesis import certify
    s1 = load_system(EXAMPLES / "section6.toml")
    return {d: certify(s1, d).to_json() for d in ("observer-basic", "observer-extended", "closed-loop")}


def _kept(tr):
    """The rows a trajectory must keep admissible: every row but a pre-jump one (the row before a post-jump row)."""
    return ~np.r_[tr.post_jump[1:], False]


def _with_system(cert, system):
    c = copy.deepcopy(cert)
    c["system"] = system.record()
    return c


def test_every_spelling_reduces_to_the_same_canonical_system(spelled):
    systems = {k: load_system(p) for k, p in spelled.items()}
    ref = systems["lcs, E in the plant"]
    for name, s in systems.items():
        assert differences(ref.parsed, s.parsed) == [], name
        c = s.canonical
        assert c.kind == "polyhedral" and not c.input_free() and c.origin_admissible() is True, name
        assert exact.equal(c.E, exact.matrix([[1]])), name           # the translation: N = M E
    # negative control: another E, another F, another map are other systems
    other = load_system(spelled["lcs, E in the plant"]).parsed
    for text, what in ((BASE.replace("E = [[1]]", "E = [[2]]"), "constraint set"),
                       (BASE.replace("F = [0]", "F = [1]"), "constraint set"),
                       (_lure(BASE).replace('kind = "complementarity"', 'kind = "sign"'), "set-valued map")):
        p = spelled["lcs, E in the plant"].parent / "other.toml"
        p.write_text(text)
        diffs = differences(other, load_system(p).parsed)
        assert diffs and what in diffs[0], (text, diffs)


def test_every_spelling_gets_the_same_verdicts(spelled, certificates_of_s1):
    for design, cert in certificates_of_s1.items():
        ref = verify_certificate(cert)
        assert ref.holds, design
        for name, path in spelled.items():
            v = verify_certificate(_with_system(cert, load_system(path)))
            assert (v.status, v.proposition.key, [(c.name, c.holds) for c in v.claims]) == \
                (ref.status, ref.proposition.key, [(c.name, c.holds) for c in ref.claims]), (design, name)


def test_the_e_alias_is_never_certified_by_the_separation_route(spelled, tmp_path):
    """The review's attack: Section 6 as lure with a normal-cone map whose N = 1 looked like E = 0 and was certified
    by --route separation.  The route is not applicable (exit 1); a separation certificate forged for it is
    refuted by the kernel (exit 1); the auto route certifies it by the direct route, as Section 6 itself."""
    alias = spelled["lure, normal cone M = 1, N = 1"]
    wb = [sys.executable, "-m", "workbench.cli"]
    r = subprocess.run(wb + ["certify", str(alias), "--design", "closed-loop", "--route", "separation", "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 1 and json.loads(r.stdout)["status"] == "not-applicable", r.stdout + r.stderr
    # a genuine separation certificate of Section 6 with E = 0, its system replaced by the alias
    from workbench.synthesis import certify
    e0 = tmp_path / "e0.toml"
    e0.write_text(BASE.replace("E = [[1]]", "E = [[0]]"))
    sep = certify(load_system(e0), "closed-loop", route="separation")
    assert sep.verified and sep.route == "separation"
    forged = _with_system(sep.to_json(), load_system(alias))
    forged["system"]["E"] = [["0"]]
    v = verify_certificate(forged)
    assert v.status == "refuted" and "E == 0 (Theorems 7-9 need z = H x; with E != 0 the loop is (58))" in \
        [c.name for c in v.failed]
    f = tmp_path / "forged.json"
    f.write_text(json.dumps(forged))
    assert subprocess.run(wb + ["verify", str(f)], capture_output=True, text=True).returncode == 1
    # control: the same certificate on its own system verifies
    assert verify_certificate(sep.to_json()).holds


def test_every_spelling_runs_the_same_trajectory(spelled, certificates_of_s1):
    obs = certificates_of_s1["observer-basic"]
    L, K = obs["witness"]["L"], obs["witness"]["K"]
    gains = ([[Fraction(x) for x in r] for r in L], [[Fraction(x) for x in r] for r in K])
    u = parse_input_spec("section6", t_end=Fraction(8), dim=1)
    runs = {name: simulate(load_system(p), u, 8, "1/200", observer=gains) for name, p in spelled.items()
            if name != "scaled rows"}
    ref = runs["lcs, E in the plant"]
    assert len(ref.jumps) >= 2
    for name, tr in runs.items():
        assert np.array_equal(tr.x, ref.x) and np.array_equal(tr.xhat, ref.xhat), name
    # the scaled rows (M = 2, N = 2) are the same constraint: the same trajectory to roundoff
    sc = simulate(load_system(spelled["scaled rows"]), u, 8, "1/200", observer=gains)
    assert np.max(np.abs(sc.x - ref.x)) <= 1e-9 * (1 + np.max(np.abs(ref.x)))


def test_every_spelling_runs_the_same_loop_and_keeps_its_constraint(spelled, certificates_of_s1):
    """The loop u = M x_hat of every spelling enforces the file's constraint H x + E u + F >= 0 (the alias once
    enforced H x >= 0: min(H x + u) reached -16.5)."""
    w = certificates_of_s1["closed-loop"]["witness"]
    M, L, K = ([[Fraction(x) for x in r] for r in w[k]] for k in ("M", "L", "K"))
    runs = {name: simulate_loop(load_system(p), exact.matrix(M), exact.matrix(L), exact.matrix(K), 20, "1/1000")
            for name, p in spelled.items() if name != "scaled rows"}
    ref = runs["lcs, E in the plant"]
    for name, tr in runs.items():
        assert np.array_equal(tr.x, ref.x), name
        keep = _kept(tr)
        z = (-tr.x[:, 0] + tr.x[:, 1] + tr.u[:, 0])[keep]
        assert z.min() >= -1e-9 * (1 + np.abs(tr.x).max()), (name, z.min())
        k = float(K[0][0])                      # z_hat = (H - K C) x_hat + K C x + E u, C = (2, 2)
        y, yh = 2 * tr.x.sum(axis=1), 2 * tr.xhat.sum(axis=1)
        zh = (-tr.xhat[:, 0] + tr.xhat[:, 1] - k * yh + k * y + tr.u[:, 0])[keep]
        assert zh.min() >= -1e-9 * (1 + np.abs(tr.x).max()), (name, zh.min())
    # negative control: the pre-jump row at t = 0 (x0 = (10, 0)) is outside, so the check can fail
    assert (-ref.x[0, 0] + ref.x[0, 1] + ref.u[0, 0]) < 0


def test_sweeping_polyhedron_loop_projects_onto_the_triangle_and_stays_in_it(tmp_path):
    """The loop of examples/sweeping_polyhedron.toml with M = 0 from x0 = (3, 0): the plant and the observer jump to
    the projection (2, 0) onto S = {z1 >= 0, z2 >= 0, z1 + z2 <= 2} and stay in S (the loop once kept x1 ~ 2.985,
    outside S, with no jump)."""
    s = load_system(EXAMPLES / "sweeping_polyhedron.toml")
    tr = simulate_loop(s, exact.matrix([[0, 0]]), exact.matrix([[1], [0]]), None, 10, "1/100", x0=[3, 0],
                       xhat0=[3, 1])
    assert tr.jumps and tr.jumps[0].t == 0
    assert np.allclose(tr.jumps[0].x_post, [2, 0], atol=1e-12)
    assert np.allclose(tr.jumps[0].xhat_post, [2, 0], atol=1e-12)   # (3, 1) projects onto the edge z1 + z2 = 2
    rows = np.array([[1, 0], [0, 1], [-1, -1]], dtype=float)
    keep = _kept(tr)
    for x in (tr.x, tr.xhat):
        slack = x[keep] @ rows.T + np.array([0, 0, 2])
        assert slack.min() >= -1e-12, slack.min()
    # negative control: the pre-jump row (3, 0) is outside S, so the check can fail
    assert (tr.x[0] @ rows.T + np.array([0, 0, 2])).min() < 0


def test_a_certificate_binds_to_its_canonical_system(spelled, certificates_of_s1, tmp_path):
    """simulate --observer/--controller refuse a certificate for another system (exit 2 naming what differs) and
    accept one for another spelling of the same system."""
    wb = [sys.executable, "-m", "workbench.cli"]
    obs, loop = tmp_path / "obs.json", tmp_path / "loop.json"
    obs.write_text(json.dumps(certificates_of_s1["observer-basic"]))
    loop.write_text(json.dumps(certificates_of_s1["closed-loop"]))
    for path in spelled.values():
        r = subprocess.run(wb + ["simulate", str(path), "--input", "zero", "--t-end", "1", "--h", "1/10",
                                 "--observer", str(obs), "-o", str(tmp_path / "t.csv")], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    cases = {"D": _lure(BASE).replace("H = [[-1, 1]]", 'H = [[-1, 1]]\nD = [["-3/2"]]').replace(
                 'kind = "complementarity"', 'kind = "saturation"').replace("E = [[1]]\n", "").replace("F = [0]\n", ""),
             "constraint set": BASE.replace("F = [0]", "F = [-1]"),
             "B": BASE.replace("B = [[1], [2]]", "B = [[1], [3]]")}
    for what, text in cases.items():
        p = tmp_path / "other.toml"
        p.write_text(text)
        for flag, cert in (("--observer", obs), ("--controller", loop)):
            extra = ["--input", "zero"] if flag == "--observer" else []
            r = subprocess.run(wb + ["simulate", str(p), *extra, "--t-end", "1", "--h", "1/10", flag, str(cert),
                                     "-o", str(tmp_path / "t.csv")], capture_output=True, text=True)
            assert r.returncode == 2 and what in r.stderr and r.stderr.count("\n") == 1, (what, flag, r.stderr)


def test_translation_is_exact_and_refuses_what_is_not_one():
    m = exact.matrix([[1, 0], [0, 1], [-1, -1]])
    e = translation(m, exact.matrix([[-1], [0], [1]]))
    assert exact.equal(m * e, exact.matrix([[-1], [0], [1]]))
    assert translation(exact.matrix([[1], [1]]), exact.matrix([[1], [0]])) is None
    # M without full column rank: the free unknown is 0, and M E = N
    m2 = exact.matrix([[1, 1]])
    e2 = translation(m2, exact.matrix([[3]]))
    assert exact.equal(m2 * e2, exact.matrix([[3]])) and exact.rows_of(e2) == [[3], [0]]


def test_lure_normal_cone_with_d_is_refused(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text(_lure(BASE).replace("H = [[-1, 1]]", 'H = [[-1, 1]]\nD = [["1"]]').replace(
        'kind = "complementarity"', 'kind = "normal-cone"\nM = [[1]]'))
    from workbench.errors import InputError
    with pytest.raises(InputError, match="matrices.D"):
        load_system(p)


def test_interval_maps_decide_the_origin_exactly():
    comp = (("normal-cone-interval", (("lo", Fraction(-1)), ("hi", Fraction(2)))),)
    inside = canonical_of("lure", 1, None, exact.matrix([[1]]), None, {"components": comp})
    outside = canonical_of("lure", 1, None, exact.matrix([[3]]), None, {"components": comp})
    assert inside.origin_admissible() is True and outside.origin_admissible() is False
    assert inside.is_normal_cone() and not inside.is_complementarity()


def test_the_oracle_reads_every_spelling_as_one_system(spelled):
    """The exact event-driven reference folds the file's E and F into a normal-cone map as the integrator does
    (its own reading, issue 19): the LCS file and the normal-cone file with E in the plant have the same exact
    solution."""
    from workbench.oracle import exact_trajectory, lure_data
    u = parse_input_spec("section6:N=3", t_end=Fraction(5), dim=1)
    ref = exact_trajectory(lure_data(load_system(spelled["lcs, E in the plant"])), u, 5, [10, 0])
    for name in ("lure, normal cone M = 1, E in the plant", "lure, normal cone M = 1, N = 1"):
        other = exact_trajectory(lure_data(load_system(spelled[name])), u, 5, [10, 0])
        for t in (Fraction(1, 2), Fraction(3), Fraction(9, 2), Fraction(5)):
            assert np.allclose(other.state(t), ref.state(t), rtol=0, atol=1e-9), (name, t)
