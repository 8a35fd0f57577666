"""``workbench repro section6-noise``: three observers of Section 6 under |v| <= 1/10, each within its certified
envelope (N2) on every step and jump; the gain-optimal observer-robust certificate is the paper's witness to four
digits (its asymptote per unit noise within 0.1% of sqrt(2)), and the largest-margin default gain has a certified
asymptote two orders larger."""
import json
import math

import pytest

from workbench.cli import main

pytestmark = pytest.mark.noise_iss


def test_section6_noise_reproduction(tmp_path, capsys):
    assert main(["repro", "section6-noise", "--out", str(tmp_path), "--t-end", "20", "--h", "1/200"]) == 0
    rep = json.loads((tmp_path / "report.json").read_text())
    assert rep["all_claims_hold"] and (tmp_path / "fig_noise.png").stat().st_size > 10_000
    paper, optimum, default = rep["observers"]
    assert paper["L"] == [["1/10"], ["1/10"]] and abs(paper["asymptote_per_unit_noise"] - math.sqrt(2)) < 1e-6
    assert abs(optimum["asymptote_per_unit_noise"] / math.sqrt(2) - 1) < 1e-3
    assert default["asymptote_per_unit_noise"] > 100 * optimum["asymptote_per_unit_noise"]
    for r in rep["observers"]:
        assert r["discrete_envelope_holds"] and r["worst_ratio_to_envelope"] <= 1.0
