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


def test_beyond_the_synthesis_limit_the_command_certifies_without_an_sdp(tmp_path, capsys, monkeypatch):
    """A user's observer beyond MAX_SYNTHESIS_STATES (patched down to 6 here) whose map input is measured: certify
    exits 0 with the construction's certificate (no SDP, said in --json), and verify accepts the file it wrote; one
    with unstable zero dynamics and l = p gets the modal SDP's (one SCS solve); a system outside both (l < p,
    unstable zero dynamics) is refused with exit 2 and one line naming them."""
    import workbench.synthesis as syn
    from workbench.synthesis import lmi

    monkeypatch.setattr(syn, "ZERO_DYNAMICS_FIRST_STATES", 5)
    monkeypatch.setattr(lmi, "MAX_SYNTHESIS_STATES", 6)
    f = _system_file(tmp_path, users_problem(8, design="observer-basic", l_dim=2, p=2, seed=3, measured_input=True))
    cert = tmp_path / "c.json"
    assert main(["certify", str(f), "--design", "observer-basic", "--json", "-o", str(cert)]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["status"] == "verified" and obj["provenance"]["solver"] == "none (zero dynamics)"
    assert main(["verify", str(cert)]) == 0
    capsys.readouterr()
    unstable = _system_file(tmp_path, users_problem(8, design="observer-basic", l_dim=2, p=2, seed=1))
    assert main(["certify", str(unstable), "--design", "observer-basic", "--json"]) == 0   # the modal SDP
    obj = json.loads(capsys.readouterr().out)
    assert obj["status"] == "verified" and obj["provenance"]["solvers"]["solves"] == 1
    bad = _system_file(tmp_path, users_problem(8, design="observer-basic", l_dim=2, p=3, seed=6))
    assert main(["certify", str(bad), "--design", "observer-basic"]) == 2
    err = capsys.readouterr().err
    assert "zero-dynamics construction" in err and len(err.strip().splitlines()) == 1
