"""``workbench repro section6-loop``: the loop the paper leaves open, recomputed from the files it writes
(certificate.json rechecked by the kernel, loop.csv read back independently), not from its report."""
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from certificates import read_certificate, verify_certificate

pytestmark = pytest.mark.direct_loop


@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    out = tmp_path_factory.mktemp("section6-loop")
    r = subprocess.run([sys.executable, "-m", "workbench", "repro", "section6-loop", "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return out, r


def test_files_and_the_rates_side_by_side(loop):
    out, r = loop
    for name in ("certificate.json", "theorem7-E0.cert.json", "separation-E0.cert.json", "loop.csv",
                 "fig_loop.png", "report.json", "report.md"):
        assert (out / name).stat().st_size > 0, name
    report = json.loads((out / "report.json").read_text())
    rates = report["rates"]
    assert len(rates) == 5 and "rate, direct route" in r.stdout
    assert "Rates side by side" in (out / "report.md").read_text()


def test_the_certificate_plotted_is_the_kernels_and_its_rate_is_at_least_1_25(loop):
    out, _ = loop
    v = verify_certificate(read_certificate(out / "certificate.json"))
    assert v.holds and v.proposition.key == "closed-loop/direct"
    cert = read_certificate(out / "certificate.json")
    assert Fraction(cert["margins"]["decay_rate_lower"]) >= Fraction(1, 25)


def test_separation_rates_on_the_E0_variant(loop):
    """Theorem 7's mu is proved by the kernel and is tiny; the same route with Q_sep - 2 nu W >= 0 is sharper."""
    out, _ = loop
    t7, sep = (read_certificate(out / f) for f in ("theorem7-E0.cert.json", "separation-E0.cert.json"))
    assert verify_certificate(t7).holds and verify_certificate(sep).holds
    mu = Fraction(t7["witness"]["mu"])
    nu = Fraction(sep["margins"]["decay_rate_lower"])
    assert 0 < mu < Fraction(1, 10 ** 5) and nu > 1000 * mu


def test_the_csv_decays_within_the_certified_bound(loop):
    """||xi(t)||_Pcl from loop.csv never exceeds ||xi(0+)||_Pcl exp(-nu t) times the implicit scheme's allowance
    (1 + h nu)^-k >= exp(-nu t_k) fails only by O(h nu^2 t): checked on the discrete bound, ratio <= 1 + 1e-9
    (roundoff of the float CSV)."""
    out, _ = loop
    cert = read_certificate(out / "certificate.json")
    pcl = np.array([[float(Fraction(x)) for x in row] for row in cert["witness"]["Pcl"]])
    nu = float(Fraction(cert["margins"]["decay_rate_lower"]))
    with open(out / "loop.csv") as fh:
        header = fh.readline().strip().split(",")
    cols = [i for i, name in enumerate(header) if name != "t_exact"]
    data = np.loadtxt(out / "loop.csv", delimiter=",", skiprows=1, usecols=cols)
    c = {header[i]: data[:, j] for j, i in enumerate(cols)}
    x = np.stack([c["x1"], c["x2"]], 1)
    xi = np.hstack([x, x - np.stack([c["xh1"], c["xh2"]], 1)])
    norm = np.sqrt(np.einsum("ij,jk,ik->i", xi, pcl, xi))
    h = float(c["t"][2] - c["t"][1])
    k = np.arange(len(norm)) - 1
    assert c["jump"][1] == 1
    ratio = norm[1:] / (norm[1] * (1 + h * nu) ** -k[1:])
    assert ratio.max() <= 1 + 1e-9
