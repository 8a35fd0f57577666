"""Section 6 reproduction: the claims of report.json recomputed from trajectory.csv and
certificate.json (not from the code that wrote them), and the figures inspected."""
import json
import math
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from certificates import read_certificate, verify_certificate

EPS = np.finfo(float).eps


def _run(out: Path, *extra):
    return subprocess.run([sys.executable, "-m", "workbench.cli", "repro", "section6", "--out", str(out), *extra],
                          capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def repro(tmp_path_factory):
    out = tmp_path_factory.mktemp("section6")
    r = _run(out)
    assert r.returncode == 0, r.stdout + r.stderr
    return out, r


def _csv(path):
    """The CSV's numeric columns (all but t_exact, which holds exact times "p/q"), read independently."""
    with open(path) as fh:
        header = fh.readline().strip().split(",")
    cols = [i for i, name in enumerate(header) if name != "t_exact"]
    data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=cols)
    return {header[i]: data[:, j] for j, i in enumerate(cols)}


def test_outputs_exist_and_cli_says_where(repro):
    out, r = repro
    for name in ("fig4.png", "fig5.png", "trajectory.csv", "certificate.json", "report.md", "report.json"):
        assert (out / name).stat().st_size > 0, name
    assert "fig4.png" in r.stdout and "report.md" in r.stdout


def test_certificate_is_the_papers_and_verifies_exactly(repro):
    out, _ = repro
    data = read_certificate(out / "certificate.json")
    assert verify_certificate(data).holds
    assert data["witness"]["L"] == [["1/10"], ["1/10"]] and data["witness"]["P"] == [["1", "0"], ["0", "1"]]
    assert Fraction(data["margins"]["decay_rate_lower"]) == Fraction(1, 10)
    assert data["witness"]["Q"] == [["1/5", "0"], ["0", "1/5"]]


def test_claims_recomputed_from_the_data(repro):
    out, _ = repro
    report = json.loads((out / "report.json").read_text())
    cert = read_certificate(out / "certificate.json")
    P = np.array([[float(Fraction(x)) for x in r] for r in cert["witness"]["P"]])
    mu = float(Fraction(cert["margins"]["decay_rate_lower"]))
    d = _csv(out / "trajectory.csv")
    t, post = d["t"], d["jump"].astype(bool)
    e = np.stack([d["e1"], d["e2"]], axis=1)
    x = np.stack([d["x1"], d["x2"]], axis=1)
    assert np.allclose(e, x - np.stack([d["xh1"], d["xh2"]], axis=1), rtol=0, atol=8 * EPS * np.max(np.abs(x)))
    # the initial state: H x(0) = -10 is projected to x(0+) = (5, 5) and the jump is logged
    assert post[1] and t[1] == 0 and x[0].tolist() == [10, 0] and x[1].tolist() == [5, 5]
    assert report["initial_state"]["H_x0"] == -10 and report["initial_state"]["admissible"] is False
    # discrete analogue of (50) on every step, (47) at every jump (roundoff tolerance: 32 flops/row)
    nP = np.sqrt(np.einsum("ij,jk,ik->i", e, P, e))
    worst = 0.0
    for k in range(2, len(t)):
        allowed = nP[k - 1] if post[k] else nP[k - 1] / (1 + (t[k] - t[k - 1]) * mu)
        worst = max(worst, nP[k] / allowed)
        assert nP[k] <= allowed * (1 + 32 * EPS) + 1e-300, (t[k], nP[k], allowed)
    claims = {c["claim"]: c for c in report["claims"]}
    disc = claims["discrete analogue of (50) from e(0+) on every step and jump"]
    assert disc["holds"] and f"{worst:.12f}" in disc["reproduced"]
    # the continuous bound (50) from e(0+), ratio within the implicit scheme's allowance
    ratio = np.linalg.norm(e[1:], axis=1) / (np.linalg.norm(e[1]) * np.exp(-mu * t[1:]))
    h = 1e-3
    assert ratio.max() <= math.exp(mu ** 2 * h * 15 / 2) * (1 + 1e-9)
    # jumps: e^T P e non-increasing, and the same jump times as the report
    jt = t[post]
    assert len(jt) == len(report["jumps"]) == 3 and list(jt) == [0.0, 1.0, 2.0]
    for k in np.flatnonzero(post):
        assert nP[k] <= nP[k - 1] * (1 + 32 * EPS)
    assert report["all_claims_hold"] is True and all(c["holds"] for c in report["claims"])
    assert report["breakpoints"]["below_double_precision"] >= 45


def test_figures_are_the_papers(repro):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    from paper_repro.section6 import figure4, figure5

    out, _ = repro
    for name in ("fig4.png", "fig5.png"):
        img = mpimg.imread(out / name)
        assert img.shape[0] >= 600 and img.shape[1] >= 800
    d = _csv(out / "trajectory.csv")
    t = d["t"]
    x = np.stack([d["x1"], d["x2"]], 1); xh = np.stack([d["xh1"], d["xh2"]], 1); u = d["u1"][:, None]
    f4 = figure4(t, u, x, xh)
    panels = f4.axes[:3]
    labels = [[ln.get_label() for ln in ax.get_lines()] for ax in panels]
    assert labels == [["u"], ["$x_1$", r"$\hat x_1$"], ["$x_2$", r"$\hat x_2$"]]
    assert np.array_equal(panels[1].get_lines()[0].get_ydata(), d["x1"])
    # the insets: the observer's transient, t <= 5, of the same data
    insets = [c for ax in panels for c in ax.child_axes]
    assert len(insets) == 2
    first = t <= 5
    for i, ins in enumerate(insets):
        assert np.array_equal(ins.get_lines()[1].get_ydata(), xh[first, i])
        assert max(ins.get_lines()[0].get_xdata()) <= 5
    e = np.stack([d["e1"], d["e2"]], 1)
    f5 = figure5(t, e, {"bound (50) from e(0+)": (t, np.exp(-0.1 * t))})
    assert [ln.get_label() for ln in f5.axes[0].get_lines()][:2] == ["e1", "e2"]
    assert f5.axes[1].get_yscale() == "log"
    assert "bound (50) from e(0+)" in [ln.get_label() for ln in f5.axes[1].get_lines()]


def test_finer_step_also_passes_and_converges(tmp_path, repro):
    """h = 1e-4 passes too, and the trajectory converges: each report compares its run with one
    at 10 h, and the difference drops by more than 3 per decade (first order would be 10)."""
    r = _run(tmp_path, "--h", "1e-4")
    assert r.returncode == 0, r.stdout + r.stderr
    fine = json.loads((tmp_path / "report.json").read_text())
    base = json.loads((repro[0] / "report.json").read_text())
    assert fine["all_claims_hold"]
    d_fine, d_base = fine["convergence"], base["convergence"]
    assert d_fine["h_fine"] == 1e-4 and d_base["h_fine"] == 1e-3
    print("error differences:", d_base["max_error_difference"], "->", d_fine["max_error_difference"],
          "; relative state:", d_base["max_relative_state_difference"], "->", d_fine["max_relative_state_difference"])
    assert d_fine["max_error_difference"] < d_base["max_error_difference"]      # h = 1e-2 is pre-asymptotic for e
    assert d_fine["max_relative_state_difference"] < d_base["max_relative_state_difference"] / 3


def test_observer_error_converges_at_first_order():
    """max |e_h - e_{10h}| on [0, 3] (it peaks at the jump at t = 2) drops by about 10 per decade
    once h <= 1e-3: measured 2.58e-3 (1e-3 vs 1e-4) and 2.58e-4 (1e-4 vs 1e-5)."""
    from workbench import load_system
    from workbench.simulation import simulate
    from workbench.model.signals import section6_input
    from paper_repro.section6 import SYSTEM_FILE
    s = load_system(SYSTEM_FILE)
    u = section6_input(100, t_end=3)
    runs = {h: simulate(s, u, 3, h, observer=([[Fraction(1, 10)], [Fraction(1, 10)]], None))
            for h in (Fraction(1, 1000), Fraction(1, 10000), Fraction(1, 100000))}

    def diff(fine, coarse):
        idx = {(t, bool(p)): i for i, (t, p) in enumerate(zip(fine.t, fine.post_jump))}
        e_fine, e_coarse = fine.e, coarse.e          # Trajectory.e is x - x_hat, computed on each reading
        return max(np.max(np.abs(e_fine[idx[(t, bool(p))]] - e_coarse[i]))
                   for i, (t, p) in enumerate(zip(coarse.t, coarse.post_jump)) if (t, bool(p)) in idx)

    h3, h4, h5 = sorted(runs, reverse=True)
    d1, d2 = diff(runs[h4], runs[h3]), diff(runs[h5], runs[h4])
    order = math.log10(d1 / d2)
    assert 0.8 <= order <= 1.2, (d1, d2, order)


def test_bad_step_is_exit_2(tmp_path):
    r = _run(tmp_path, "--h", "abc")
    assert r.returncode == 2 and "Traceback" not in r.stderr
