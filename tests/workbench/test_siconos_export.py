"""``workbench export --siconos``: the exported script runs in Siconos 4.4 (/usr/bin/python3) and computes
what the workbench's integrator computes.

The scheme is the same on both sides (EulerMoreauOSI with the input's step average in b, as in
:mod:`tests.workbench.test_siconos_crosscheck`), so on continuous inputs with breakpoints on the grid from
an admissible state the plant and observer agree to roundoff: the bound is that test's (1000 eps per step
on |x|, 200 steps).  A negative control exports the observer with another K and must differ.
"""
import csv
import subprocess
from fractions import Fraction as Fr
from pathlib import Path

import numpy as np
import pytest

from workbench.cli import main
from workbench.crosscheck import siconos_bridge
from workbench.crosscheck.siconos_export import siconos_script, stacked_lcs
from workbench.model.signals import piecewise_linear
from workbench.model.systems import load_system, system_from_arrays
from workbench.simulation import simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
needs_siconos = pytest.mark.skipif(not siconos_bridge.available(),
                                   reason=f"needs Siconos under /usr/bin/python3: {siconos_bridge.why_unavailable()}")
ROUNDOFF = 1000 * np.finfo(float).eps


def _run(script_text, tmp_path):
    script, out = tmp_path / "run.py", tmp_path / "traj.csv"
    script.write_text(script_text)
    r = subprocess.run([siconos_bridge.SYSTEM_PYTHON, str(script), str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with open(out) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def _system():
    # a strictly passive LCS: P = I, A + A^T = -Q < 0, H = G^T P; E and F present, l = 2 != m = 1 != p = 1
    A = [[-1, 2, 0], [-2, -1, 1], [0, -1, -2]]
    G = [[1, 0], [0, 1], [0, 0]]
    return system_from_arrays(A, G, [[1, 0, 0], [0, 1, 0]], [[1, 1, 0]], B=[[1], [0], [1]], E=[[1], [2]],
                              F=[1, 1], form="lcs")


@needs_siconos
@pytest.mark.parametrize("K", [None, [[Fr(1, 2)], [Fr(-1, 3)]]], ids=["K=0", "K!=0"])
def test_exported_observer_runs_the_workbench_scheme(tmp_path, K):
    s = _system()
    L = [[Fr(1, 2)], [Fr(1, 4)], [Fr(-1, 2)]]
    u = piecewise_linear([0, Fr(1, 2), 2], [0, -3, 1])
    x0, xhat0 = [Fr(1, 2), 0, 1], [0, 0, 0]
    header, theirs = _run(siconos_script(s, u, t_end=2, h=Fr(1, 100), L=L, K=K, x0=x0, xhat0=xhat0), tmp_path)
    assert header == ["t", "x1", "x2", "x3", "xh1", "xh2", "xh3", "e1", "e2", "e3"]
    ours = simulate(s, u, 2, Fr(1, 100), x0=x0, xhat0=xhat0, observer=(L, K))
    keep = ~ours.post_jump
    mine = np.hstack([ours.tf[keep, None], ours.x[keep], ours.xhat[keep]])
    assert mine.shape == theirs[:, :7].shape
    scale = 1 + np.max(np.abs(theirs))
    assert np.max(np.abs(mine - theirs[:, :7])) <= ROUNDOFF * 200 * scale
    assert np.array_equal(theirs[:, 7:], theirs[:, 1:4] - theirs[:, 4:7])
    # negative control: another K is another observer, and the comparison sees it
    other = [[Fr(3)], [Fr(3)]]
    _, wrong = _run(siconos_script(s, u, t_end=2, h=Fr(1, 100), L=L, K=other, x0=x0, xhat0=xhat0), tmp_path)
    assert np.max(np.abs(mine - wrong[:, :7])) > 1e-3


def test_stacked_lcs_is_the_observer_written_into_the_map():
    s = _system()
    L, K = [[Fr(1)], [Fr(2)], [Fr(3)]], [[Fr(5)], [Fr(7)]]
    lcs = stacked_lcs(s, L, K)
    H, C = np.array([[1, 0, 0], [0, 1, 0]]), np.array([[1, 1, 0]])
    Kn = np.array([[5], [7]])
    assert np.array_equal(np.array(lcs["H"], dtype=float), np.block([[H, np.zeros((2, 3))], [Kn @ C, H - Kn @ C]]))
    A, Ln = s.num("A"), np.array([[1], [2], [3]])
    assert np.array_equal(np.array(lcs["A"], dtype=float), np.block([[A, np.zeros((3, 3))], [Ln @ C, A - Ln @ C]]))
    assert [float(v) for v in lcs["F"]] == [1, 1, 1, 1]


@pytest.mark.parametrize("spelling", ["lure, complementarity", "normal cone M = 1, N = 1", "normal cone, E in plant"])
def test_every_spelling_exports_the_same_lcs(tmp_path, spelling):
    # Section 6 written with E in the plant or as N of a polyhedral normal cone is one system: one script
    base = (EXAMPLES / "section6.toml").read_text()
    lure = base.replace('form = "lcs"', 'form = "lure"')
    text = {"lure, complementarity": lure,
            "normal cone M = 1, N = 1": lure.replace("E = [[1]]\n", "").replace("F = [0]\n", "").replace(
                'kind = "complementarity"', 'kind = "normal-cone"\nM = [[1]]\nN = [[1]]\nF = [0]'),
            "normal cone, E in plant": lure.replace('kind = "complementarity"', 'kind = "normal-cone"\nM = [[1]]')
            }[spelling]
    (tmp_path / "s.toml").write_text(text)
    want = stacked_lcs(load_system(EXAMPLES / "section6.toml"))
    got = stacked_lcs(load_system(tmp_path / "s.toml"))
    assert got == want and want["E"] == [[1]]


def test_cli_export_refuses_what_siconos_cannot_hold(tmp_path, capsys):
    out = tmp_path / "x.py"
    assert main(["export", "--siconos", str(EXAMPLES / "relay_oscillator.json"), "--t-end", "1", "--h", "1/10",
                 "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "mapping" in err[0] and "LCS" in err[0]
    assert not out.exists()
    assert main(["export", "--siconos", str(EXAMPLES / "section6.toml"), "--t-end", "1", "--h", "1/10",
                 "-o", str(tmp_path / "x.txt")]) == 2
    assert main(["export", "--siconos", str(EXAMPLES / "remark5_feedthrough.toml"), "--t-end", "1", "--h", "1/10",
                 "-o", str(out)]) == 2
    assert not out.exists()


@needs_siconos
def test_cli_export_of_section6_runs(tmp_path):
    out = tmp_path / "s6.py"
    assert main(["export", "--siconos", str(EXAMPLES / "section6.toml"), "--observer",
                 str(EXAMPLES / "section6.paper-witness.cert.json"), "--input", "section6", "--t-end", "3",
                 "--h", "1/1000", "-o", str(out), "-q"]) == 0
    assert out.stat().st_mode & 0o044      # readable like any file the user writes (umask permitting)
    r = subprocess.run([siconos_bridge.SYSTEM_PYTHON, str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = list(csv.reader(r.stdout.splitlines()))
    assert rows[0] == ["t", "x1", "x2", "xh1", "xh2", "e1", "e2"] and len(rows) == 3002
