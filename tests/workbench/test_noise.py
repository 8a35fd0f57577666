"""Noise and disturbance (issue 23): the [noise]/[disturbance] tables read strictly, the seeded noise within its
bound exactly, the simulation's noise reaching the observer only, the observer-robust design end to end."""
from fractions import Fraction as Fr
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from workbench import load_system
from workbench.cli import main
from workbench.model.signals import bounded_noise, constant, noise_from_spec, section6_input, sup_norm
from workbench.simulation import simulate

pytestmark = pytest.mark.noise_iss

BASE = """name = "Section 6 with noise"
form = "lcs"
[matrices]
A = [["0.1", "0.1"], ["0.3", "0.1"]]
B = [[1], [2]]
C = [[2, 2]]
G = [[-1], [1]]
H = [[-1, 1]]
E = [[1]]
F = [0]
[initial]
x0 = [10, 0]
xhat0 = [0, 0]
"""
NOISE = '[noise]\nv_max = "0.1"\n[disturbance]\nBd = [[1], [0]]\nd_max = "1/20"\n'


@pytest.fixture
def noisy(tmp_path):
    f = tmp_path / "s6n.toml"
    f.write_text(BASE + NOISE)
    return f


@settings(max_examples=50, deadline=None)
@given(st.fractions(Fr(1, 100), 10), st.integers(1, 4), st.integers(0, 10 ** 6), st.sampled_from([Fr(1, 10), Fr(1, 3)]))
def test_bounded_noise_stays_within_its_bound_exactly(bound, dim, seed, dwell):
    v = bounded_noise(bound, dim, 2, dwell=dwell, seed=seed)
    assert max(sum(x * x for x in p.value) for p in v.pieces) <= bound * bound       # exact, every piece
    assert sup_norm(v, 2) >= max(sum(x * x for x in p.value) for p in v.pieces) ** 0.5 * (1 - 1e-12)
    # negative control: the same noise scaled by 1.01 breaks the bound on some seed-independent piece
    big = v.scale(Fr(101, 100) * bound / max(sup_norm(v, 2), Fr(1, 10 ** 9)))
    assert sup_norm(big, 2) > bound


def test_noise_tables_are_read_exactly_and_strictly(noisy, tmp_path):
    s = load_system(noisy)
    assert s.v_max == Fr(1, 10) and s.d_max == Fr(1, 20) and s.Bd.shape == (2, 1)
    assert s.record()["Bd"] == [["1"], ["0"]]
    for bad, key in ((NOISE.replace("v_max", "vmax"), "noise.vmax"), (NOISE.replace('d_max = "1/20"\n', ""),
                      "disturbance.d_max"), (NOISE.replace("Bd = [[1], [0]]", "Bd = [[1]]"), "disturbance.Bd"),
                     (NOISE.replace('"0.1"', '"-1"'), "noise.v_max")):
        f = tmp_path / "bad.toml"
        f.write_text(BASE + bad)
        from workbench.errors import InputError
        with pytest.raises(InputError, match=key.replace(".", r"\.")):
            load_system(f)


def test_noise_moves_the_observer_and_not_the_plant(noisy):
    s = load_system(noisy)
    u, L = section6_input(100, t_end=3), ([[Fr(1, 10)], [Fr(1, 10)]], None)
    clean = simulate(s, u, 3, Fr(1, 100), observer=L)
    zero = simulate(s, u, 3, Fr(1, 100), observer=L, noise=constant([0]), disturbance=constant([0]))
    # zero noise: the same run up to the summation order of the widened products (roundoff: 1e-15 measured)
    assert np.array_equal(clean.x, zero.x)
    assert np.max(np.abs(clean.xhat - zero.xhat)) <= 1e-12 * (1 + np.max(np.abs(clean.xhat)))
    noisy_run = simulate(s, u, 3, Fr(1, 100), observer=L, noise=constant([Fr(1, 10)]))
    assert np.array_equal(noisy_run.x, clean.x) and not np.allclose(noisy_run.xhat, clean.xhat)
    assert np.all(noisy_run.v == 0.1) and noisy_run.u.shape == clean.u.shape
    pushed = simulate(s, u, 3, Fr(1, 100), observer=L, disturbance=constant([1]))
    assert abs(pushed.x[-1] - clean.x[-1]).max() > 1e-3


def test_certify_robust_verify_and_simulate_end_to_end(noisy, tmp_path, capsys):
    cert = tmp_path / "rob.json"
    assert main(["certify", str(noisy), "--design", "observer-robust", "-o", str(cert), "-q"]) == 0
    assert main(["verify", str(cert), "-q"]) == 0
    out = tmp_path / "n.csv"
    assert main(["simulate", str(noisy), "--input", "zero", "--x0", "1,2", "--observer", str(cert), "--noise",
                 "random:0.1:1/10:3", "--disturbance", "random:0.05", "--t-end", "5", "--h", "1/100", "-o", str(out),
                 "-q"]) == 0
    # the stored gains: a certificate for this system only (the one without Bd differs)
    plain = tmp_path / "plain.toml"
    plain.write_text(BASE)
    assert main(["simulate", str(plain), "--input", "zero", "--observer", str(cert), "--t-end", "1", "--h", "1/10",
                 "-o", str(tmp_path / "x.csv"), "-q"]) == 2
    assert "Bd" in capsys.readouterr().err
    # a disturbance on a system without Bd, and a malformed noise SPEC: one line, exit 2
    assert main(["simulate", str(plain), "--input", "zero", "--disturbance", "random:1", "--t-end", "1", "--h",
                 "1/10", "-o", str(tmp_path / "y.csv"), "-q"]) == 2
    assert main(["simulate", str(noisy), "--input", "zero", "--noise", "random:x", "--t-end", "1", "--h",
                 "1/10", "-o", str(tmp_path / "y.csv"), "-q"]) == 2
    assert not (tmp_path / "y.csv").exists()


def test_noise_spec_forms():
    assert noise_from_spec("zero", t_end=1, dim=2).dim == 2
    v = noise_from_spec("random:1/2:1/4:7", t_end=1, dim=1)
    assert len(v.pieces) == 4 and sup_norm(v, 1) <= Fr(1, 2) + Fr(1, 10 ** 6)
    assert noise_from_spec("random:1/2:1/4:7", t_end=1, dim=1).pieces == v.pieces        # seeded: the same noise


LOOP = """name = "a loop that never touches its constraint"
form = "lcs"
[matrices]
A = [[-1, 1], [0, -2]]
B = [[0], [1]]
C = [[1, 0]]
G = [[1], [0]]
H = [[1, 0]]
E = [[0]]
F = [100]
[initial]
x0 = [1, -1]
xhat0 = [0, 0]
[noise]
v_max = "1/2"
[disturbance]
Bd = [[0], [1]]
d_max = "1/4"
"""


def _loop_equilibrium(s, M, L, d0, v0, noise_sign=1.0):
    """(x*, x_hat*) of the linear loop with constant d and v, from the equations written here: x' = A x + B M x_hat
    + Bd d, x_hat' = A x_hat + B M x_hat + L (C x + noise_sign v - C x_hat) (z = x1 + 100 > 0: no contact)."""
    A, B, C, Bd = s.num("A"), s.num("B"), s.num("C"), s.num("Bd")
    M, L = np.array(M, float), np.array(L, float)
    lhs = np.vstack([np.hstack([A, B @ M]), np.hstack([L @ C, A + B @ M - L @ C])])
    forcing = np.concatenate([Bd @ [d0], noise_sign * (L @ [v0])])
    return np.linalg.solve(lhs, -forcing)


def test_the_loop_reads_noise_and_disturbance(tmp_path):
    """simulate --controller with noise: the loop settles where its equations put it under constant d and v (the
    implicit scheme's fixed point is the continuous one), and noise 0 changes nothing; a negative control with
    the noise's sign flipped is far from the run."""
    from workbench.simulation import simulate_loop

    f = tmp_path / "loop.toml"
    f.write_text(LOOP)
    s = load_system(f)
    M, L = [[Fr(-1), Fr(0)]], [[Fr(1)], [Fr(0)]]
    d0, v0 = Fr(1, 4), Fr(-1, 2)
    tr = simulate_loop(s, M, L, None, 40, Fr(1, 50), noise=constant([v0]), disturbance=constant([d0]))
    got = np.concatenate([tr.x[-1], tr.xhat[-1]])
    want = _loop_equilibrium(s, M, L, float(d0), float(v0))
    assert np.allclose(got, want, atol=1e-9), (got, want)
    assert np.max(np.abs(got - _loop_equilibrium(s, M, L, float(d0), float(v0), noise_sign=-1.0))) > 0.1
    quiet = simulate_loop(s, M, L, None, 2, Fr(1, 50))
    zero = simulate_loop(s, M, L, None, 2, Fr(1, 50), noise=constant([0]), disturbance=constant([0]))
    assert np.array_equal(quiet.x, zero.x) and np.array_equal(quiet.xhat, zero.xhat)


def test_the_loop_noise_is_a_cli_option(noisy, tmp_path, capsys):
    """simulate --controller accepts --noise and --disturbance (it refused them) and says the loop bound is not
    drawn under them."""
    cert = tmp_path / "loop.cert.json"
    assert main(["certify", str(noisy), "--design", "closed-loop", "-o", str(cert)]) == 0
    out = tmp_path / "loop.csv"
    code = main(["simulate", str(noisy), "--controller", str(cert), "--noise", "random:0.1:0.5:3", "--disturbance",
                 "random:0.05:0.5:4", "--t-end", "2", "--h", "1/100", "-o", str(out)])
    assert code == 0 and out.exists()
    assert "not drawn under noise" in capsys.readouterr().err


# Example 1 with a relay of amplitude 1/2 as its map and v_max = 1/10 (shipped with the workbench)
EXAMPLE1_RELAY = (Path(__file__).resolve().parents[2] / "examples" / "example1_relay.toml").read_text()


def test_the_bounded_range_route_where_no_basic_observer_exists(tmp_path, capsys):
    """Example 1 with a relay: LMI (30) with K = 0 is infeasible (the paper's Example 1), the extended observer
    with K = -1 exists, and the map's range is [-1/2, 1/2]: observer-robust proves (N3) on the route bounded-range,
    with delta >= 1 and kappa >= ||K|| recomputed by the kernel from the file."""
    import json

    f = tmp_path / "ex1r.toml"
    f.write_text(EXAMPLE1_RELAY)
    cert = tmp_path / "c.json"
    assert main(["certify", str(f), "--design", "observer-robust", "-o", str(cert)]) == 0
    out = capsys.readouterr().out
    assert "route basic: infeasible" in out and "kappa delta v_max" in out
    data = json.loads(cert.read_text())
    assert data["witness"]["route"] == "bounded-range" and data["proposition"]["key"] == "observer-robust/bounded-range"
    assert Fr(data["witness"]["delta"]) ** 2 >= 1 and Fr(data["witness"]["delta"]) < Fr(101, 100)
    assert main(["verify", str(cert), "-q"]) == 0
    # simulate under noise draws (N3), not (N2): the plot's bound carries s = kappa delta v_max
    from workbench.cli.simulate import _observer_bound
    bound = _observer_bound(cert, load_system(f), noisy=True)
    w = data["witness"]
    assert len(bound) == 4 and bound[3] == float(Fr(w["kappa"]) * Fr(w["delta"]) / 10)
    assert main(["simulate", str(f), "--input", "zero", "--t-end", "2", "--h", "1/100", "--observer", str(cert),
                 "--noise", "random:0.1", "-o", str(tmp_path / "r.csv"), "--plot", str(tmp_path / "r.png"), "-q"]) == 0
    # the same file with a map of twice the range: the stored delta no longer bounds it
    wide = tmp_path / "wide.toml"
    wide.write_text(EXAMPLE1_RELAY.replace('amplitude = "0.5"', 'amplitude = "1"'))
    data["system"]["mapping"]["amplitude"] = "1"
    (tmp_path / "wide.json").write_text(json.dumps(data))
    assert main(["verify", str(tmp_path / "wide.json"), "-q"]) == 1


def test_the_bounded_range_route_is_not_applicable_to_complementarity(noisy, capsys):
    assert main(["certify", str(noisy), "--design", "observer-robust", "--route", "bounded-range"]) == 1
    out = capsys.readouterr().out
    assert "not-applicable" in out and "2 v^T K^T (w - w_hat)" in out
    assert main(["certify", str(noisy), "--design", "state-feedback", "--route", "bounded-range", "-q"]) == 2


def test_the_extended_observers_map_reads_the_noise_once():
    """The scheme's observer constraint is z_hat_{k+1} = H x_hat_{k+1} + K (C x_{k+1} + v - C x_hat_{k+1}) (the
    documented scheme with y = C x + v): on a saturation in its linear part p_hat_k / h = z_hat_{k+1}, checked
    row by row from the trajectory's own states and noise.  A constraint that reads the noise twice (or not at
    all) moves z_hat by K v and fails; the envelope (N3) has room for that, so only this test sees it."""
    from workbench.model.mappings import SeparableMap, saturation
    from workbench.model.systems import system_from_arrays

    # n = l = p = 1: P = 1, K = 1, H = G^T P + K C = 2; L = 2; w = sat(z) with limit 100 (linear for |z| < 100)
    s = system_from_arrays([[-1]], [[1]], [[2]], [[1]], B=[[1]], form="lure")
    rho = SeparableMap((saturation(1.0, 100.0),))
    v = 0.1
    traj = simulate(s, constant([0]), Fr(1), Fr(1, 20), x0=[1], xhat0=[0], rho=rho, observer=([[2]], [[1]]),
                    noise=constant([Fr(1, 10)]))
    h = 1 / 20
    z_hat = 2 * traj.xhat[1:, 0] + 1 * (traj.x[1:, 0] + v - traj.xhat[1:, 0])
    # the states are O(1) and z_hat is a sum of three of them: a few ulps of roundoff, so 1e-12 is room, not slack;
    # a constraint reading K v twice or not at all is off by |K v| = 1/10 on every row, eleven orders above it
    gap = np.abs(traj.phat[1:, 0] / h - z_hat)
    assert np.max(np.abs(traj.x[1:]) + np.abs(traj.xhat[1:])) < 10 and np.max(gap) < 1e-12


def test_an_unverified_bounded_range_certificate_can_be_read_again(tmp_path):
    """A refuted witness keeps the scalars its file needs (kappa, delta: required on the route bounded-range), so
    the file it writes is read again and refuted by verify (exit 1), not refused as malformed (exit 2)."""
    from theorems.noise_iss import robust_certificate

    f = tmp_path / "ex1r.toml"
    f.write_text(EXAMPLE1_RELAY)
    s = load_system(f)
    cert = robust_certificate(s, [[1, 0], [0, 1]], [[2], [0]], [[-1]])     # P = I: G^T P = (1, 0) != H - K C
    assert cert.status == "refuted" and "kappa" in cert.constants
    cert.save(tmp_path / "bad.json")
    assert main(["verify", str(tmp_path / "bad.json"), "-q"]) == 1
