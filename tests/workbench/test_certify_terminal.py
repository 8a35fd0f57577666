"""What certify prints for a user's large system: the gains summarized (shape, norm, largest entry, the file) unless
--show-gains; the solver's and the whole command's seconds in --json (issue 21)."""
import json

import pytest

from certificates import exact
from workbench.cli import main
from workbench.strategies.users_data import users_problem

pytestmark = pytest.mark.cli


def _system_file(tmp_path, case):
    s = case.system
    rec = s.record()
    mats = {k: rec[k] for k in ("A", "B", "C", "G", "H", "E") if k in rec}
    mats["F"] = [r[0] for r in rec["F"]]
    f = tmp_path / "users.json"
    f.write_text(json.dumps({"form": s.form, "name": "users", "matrices": mats}))
    return f


def test_large_gains_are_summarized_unless_asked(tmp_path, capsys):
    case = users_problem(16, design="observer-basic", l_dim=2, p=4, seed=2)
    f = _system_file(tmp_path, case)
    cert = tmp_path / "c.json"
    assert main(["certify", str(f), "--design", "observer-basic", "-o", str(cert)]) == 0
    out = capsys.readouterr().out
    assert "L: 16 x 4, ||L||_2 = " in out and f"exact values in {cert}" in out and "--show-gains" in out
    assert "[[" not in out.split("L: 16 x 4")[1].split("K =")[0]              # L: no entries (K, 2 x 4, is small)
    assert main(["certify", str(f), "--design", "observer-basic", "--show-gains"]) == 0
    full = capsys.readouterr().out
    assert "L = [[" in full and "L: 16 x 4" not in full
    # a small gain (Section 6: 2 x 1) is printed in full
    from workbench.shipped import example_path
    assert main(["certify", str(example_path("section6.toml")), "--design", "observer-basic"]) == 0
    assert "L = [[19.6" in capsys.readouterr().out


def test_json_reports_solver_and_command_seconds(capsys):
    from workbench.shipped import example_path
    assert main(["certify", str(example_path("section6.toml")), "--design", "observer-basic", "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert 0 < obj["seconds"]["solve"] <= obj["seconds"]["certify"]
