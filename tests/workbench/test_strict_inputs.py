"""Strict inputs (issue 11.3): unknown keys, kinds and parameters are errors that name the key and list what
is allowed; the mapping tables users write (per-component, piecewise-linear) build the maps they say."""
import subprocess
import sys
import warnings

import numpy as np
import pytest

from workbench.errors import InputError
from workbench.model.systems import load_system

BASE = 'form = "lure"\n[matrices]\nA = [[-1]]\nG = [[1]]\nH = [[1]]\nC = [[1]]\n'


def _load(tmp_path, text):
    f = tmp_path / "s.toml"
    f.write_text(text)
    return load_system(f)


@pytest.mark.parametrize("extra, key, needle", [
    ('[mapping]\nkind = "coulomb"\nforce = 2\n', "mapping.force", "coulomb takes mu"),
    ('[mapping]\nkind = "banana"\n', "mapping.kind", "complementarity, coulomb"),
    ('[mapping]\nkind = "sign"\namplitude = -1\n', "mapping.amplitude", "must be > 0"),
    ('[mapping]\nkind = "saturation"\nslope = "abc"\n', "mapping.slope", ""),
    ('[mapping]\nkind = "normal-cone-interval"\nlo = 2\nhi = 1\n', "mapping.lo", "empty"),
    ('[mapping]\nkind = "complementarity"\nmu = 1\n', "mapping.mu", "takes no parameters"),
    ('[initial]\nx0 = [1]\nxhat_0 = [0]\n', "initial.xhat_0", "known: x0, xhat0"),
    ('[mapping]\nkind = "normal-cone"\nM = [[1]]\nQ = [[1]]\n', "mapping.Q", "takes M, N, F"),
    ('[mapping]\nkind = "normal-cone"\nM = [[1, 2]]\n', "mapping.M", "expected l = 1"),
    ('[mapping]\nkind = "piecewise-linear"\nbreaks = [1, 0]\nslopes = [0, 0, 0]\njumps = [0, 0]\n',
     "mapping.breaks", "strictly increasing"),
    ('[mapping]\nkind = "piecewise-linear"\nbreaks = [0]\nslopes = [0, -1]\njumps = [1]\n', "mapping.slopes[1]",
     ">= 0"),
    ('[[mapping.component]]\nkind = "sign"\n[[mapping.component]]\nkind = "sign"\n', "mapping.component",
     "expected l = 1"),
])
def test_bad_mapping_and_initial_tables_name_the_key(tmp_path, extra, key, needle):
    with pytest.raises(InputError) as err:
        _load(tmp_path, BASE + extra)
    assert err.value.key == key and needle in str(err.value)


def test_lcs_with_another_kind_is_refused(tmp_path):
    text = BASE.replace('"lure"', '"lcs"') + '[mapping]\nkind = "sign"\n'
    with pytest.raises(InputError, match="lcs form"):
        _load(tmp_path, text)


def test_certify_refuses_an_unknown_kind_on_the_command_line(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(BASE + '[mapping]\nkind = "banana"\n')
    r = subprocess.run([sys.executable, "-m", "workbench", "certify", str(f), "--design", "observer-basic"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "mapping.kind" in r.stderr and r.stderr.count("\n") == 1


def test_unknown_keys_in_an_input_file(tmp_path):
    from workbench.model.signals import parse_input_spec
    f = tmp_path / "u.toml"
    f.write_text('[[piece]]\nstart = 0\nvalue = [1]\nslpoe = [0]\n')
    with pytest.raises(InputError) as err:
        parse_input_spec(str(f), t_end=1)
    assert err.value.key == "piece[0].slpoe" and "start, value, slope" in str(err.value)
    f.write_text('peice = []\n')
    with pytest.raises(InputError, match="unknown key"):
        parse_input_spec(str(f), t_end=1)


def test_per_component_maps_and_piecewise_linear_build_what_they_say(tmp_path):
    from workbench.model.mappings import coulomb, monotone_piecewise_linear, spec_of
    from workbench.simulation.parts import mapping_of as map_of
    text = ('form = "lure"\n[matrices]\nA = [[-1, 0], [0, -1]]\nG = [[1, 0], [0, 1]]\nH = [[1, 0], [0, 1]]\n'
            'C = [[1, 0]]\n[[mapping.component]]\nkind = "coulomb"\nmu = "0.3"\n[[mapping.component]]\n'
            'kind = "piecewise-linear"\nbreaks = [0]\nslopes = [0, 2]\njumps = [1]\nw0 = -1\n')
    s = _load(tmp_path, text)
    rho = map_of(s)
    assert rho.graphs[0].pieces == coulomb(0.3).pieces
    assert rho.graphs[1].pieces == monotone_piecewise_linear([0], [0, 2], [1], -1).pieces
    spec = spec_of(rho)
    assert spec["component"][0] == {"kind": "coulomb", "mu": 0.3}


def test_statespace_refuses_discrete_time_feedthrough_and_other_objects():
    import control
    from workbench.model.systems import system_from_statespace
    with pytest.raises(InputError, match="discrete-time"):
        system_from_statespace(control.ss(-1, 1, 1, 0, dt=0.1), [[1]], [[1]])
    with pytest.raises(InputError, match="ss.D"):
        system_from_statespace(control.ss(-1, 1, 1, 2), [[1]], [[1]])
    with pytest.raises(InputError, match="StateSpace"):
        system_from_statespace([[1]], [[1]], [[1]])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        s = system_from_statespace(control.tf([1], [1, 2, 1]), [[1], [0]], [[1, 0]], form="lure")
    assert s.n == 2 and any("transfer function" in str(x.message) for x in w)
    s = system_from_statespace(control.ss(-1, 1, 1, 0), [[1]], [[1]], form="lure", D=[[1]])
    assert s.D is not None and s.numeric.D[0, 0] == 1.0


def test_certificates_give_statespace_objects_of_the_linear_parts():
    from workbench import load_system
    from workbench.synthesis import certify
    from pathlib import Path
    s = load_system(Path(__file__).resolve().parents[2] / "examples" / "section6.toml")
    obs = certify(s, "observer-basic")
    ss = obs.observer_statespace()
    assert np.allclose(ss.A, s.numeric.A - obs.L @ s.numeric.C) and ss.B.shape == (2, 2)
    loop = certify(s, "closed-loop")
    lss = loop.loop_statespace()
    assert lss.A.shape == (4, 4) and np.all(np.real(lss.poles()) < 0)
    assert s.to_statespace().A.shape == (2, 2)


def test_named_signals_connect_plant_and_observer_by_name_and_trajectories_view_as_python_control():
    """python-control conventions: the plant's u1, y1 feed the observer's inputs of the same names, so
    control.interconnect builds plant + observer without an index; the loop has no dummy input; a trajectory
    is a TimeResponseData with states as (n, T)."""
    from fractions import Fraction as Fr
    from pathlib import Path

    import control

    from workbench import load_system
    from workbench.model.signals import section6_input
    from workbench.simulation import simulate
    from workbench.synthesis import certify
    s = load_system(Path(__file__).resolve().parents[2] / "examples" / "section6.toml")
    obs = certify(s, "observer-basic")
    plant, ob = s.to_statespace(), obs.observer_statespace()
    assert plant.input_labels == ["u1"] and plant.output_labels == ["y1"] and ob.input_labels == ["u1", "y1"]
    both = control.interconnect([plant, ob], inplist=["u1"], outlist=["y1", "xhat1", "xhat2"])
    L, C = obs.L, s.numeric.C
    assert np.allclose(both.A[2:, :2], L @ C) and np.allclose(both.A[2:, 2:], s.numeric.A - L @ C)
    assert certify(s, "closed-loop").loop_statespace().ninputs == 0
    tr = simulate(s, section6_input(100, 1), 1, Fr(1, 100), observer=(obs.exact("L"), obs.exact("K")))
    r = tr.to_control(s)
    assert r.states.shape == (2, len(tr.t_int)) and r.output_labels == ["y1", "xhat1", "xhat2"]
    assert np.allclose(r.outputs[0], tr.x @ C[0]) and np.array_equal(r.time, tr.tf)
