"""Smooth inputs (contract v1.1): ``[[channel]]`` tables with kind = "sine"; the integrator converges at first
order to the closed-form response, a contact driven by a sine opens and closes, and malformed tables are
refused with the file and key named (exit 2 from the command line)."""
from fractions import Fraction as F
from math import cos, exp, sin

import numpy as np
import pytest

from workbench.cli import main
from workbench.errors import InputError
from workbench.model.signals import SineInput, parse_input_spec
from workbench.model.systems import system_from_arrays
from workbench.simulation import simulate


def _closed_form(t, a, w):
    """x' = -x + a sin(w t), x(0) = 0: x = a (sin(w t) - w cos(w t) + w e^-t) / (1 + w^2)."""
    return a * (sin(w * t) - w * cos(w * t) + w * exp(-t)) / (1 + w * w)


def test_first_order_against_the_closed_form():
    # z = x + 10 >= 0 stays inactive (|x| <= 2): the linear response
    s = system_from_arrays([[-1]], [[1]], [[1]], [[1]], B=[[1]], F=[[10]], form="lcs")
    u = SineInput([(2, 3, 0)])
    errs = []
    for h in (F(1, 100), F(1, 1000)):
        tr = simulate(s, u, 5, h, x0=[0])
        exact = np.array([_closed_form(t, 2.0, 3.0) for t in tr.tf])
        errs.append(float(np.max(np.abs(tr.x[:, 0] - exact))))
    assert errs[1] <= 2e-3 and np.log10(errs[0] / errs[1]) >= 0.9, errs


def test_a_sine_sweeps_a_contact_open_closed_open():
    """The sweeping process x' = w, 0 <= w _|_ x + sin t >= 0, x(0) = 0: x = max(0, max_{s <= t} -sin s), i.e.
    0 until pi, -sin t on [pi, 3 pi / 2] (the contact pushes), 1 after (released).  Implicit Euler with the
    constraint at t_{k+1} is exact here on the grid (the projection onto {x >= -sin t_{k+1}})."""
    s = system_from_arrays([[0]], [[1]], [[1]], [[1]], B=[[0]], E=[[1]], form="lcs")
    tr = simulate(s, SineInput([(1, 1, 0)]), 10, F(1, 1000), x0=[0])
    t = tr.tf
    exact = np.where(t < np.pi, 0.0, np.where(t <= 1.5 * np.pi, -np.sin(t), 1.0))
    assert np.max(np.abs(tr.x[:, 0] - exact)) <= 1e-3       # the grid misses 3 pi / 2 by up to h
    active = np.abs(tr.x[:, 0] + np.sin(t)) <= 1e-12
    assert 0.1 < active.mean() < 0.2


def test_a_wrong_channel_is_refused_with_its_key(tmp_path):
    f = tmp_path / "in.toml"
    f.write_text('[[channel]]\nkind = "sine"\namplitude = 1\nomega = 2\n')
    with pytest.raises(InputError, match=r"channel\[0\]\.phase"):
        parse_input_spec(str(f), t_end=1)
    f.write_text('[[channel]]\nkind = "cosine"\namplitude = 1\nomega = 2\nphase = 0\n')
    with pytest.raises(InputError, match=r"channel\[0\]\.kind"):
        parse_input_spec(str(f), t_end=1)
    f.write_text('[[channel]]\nkind = "sine"\namplitude = 1\nomega = 2\nphase = 0\nfreq = 3\n')
    with pytest.raises(InputError, match=r"channel\[0\]\.freq"):
        parse_input_spec(str(f), t_end=1)
    f.write_text('[[channel]]\nkind = "sine"\namplitude = 1\nomega = 2\nphase = 0\n')
    with pytest.raises(InputError, match="expected one per input"):
        parse_input_spec(str(f), t_end=1, dim=2)
    assert isinstance(parse_input_spec(str(f), t_end=1), SineInput)


def test_simulate_reads_a_sine_file(tmp_path, capsys):
    sysf = tmp_path / "s.toml"
    sysf.write_text('form = "lcs"\n[matrices]\nA = [[-1]]\nB = [[1]]\nC = [[1]]\nG = [[1]]\nH = [[1]]\n'
                    'E = [[0]]\nF = ["10"]\n[initial]\nx0 = [0]\n')
    inp = tmp_path / "in.toml"
    inp.write_text('[[channel]]\nkind = "sine"\namplitude = "2"\nomega = "3"\nphase = "0"\n')
    out = tmp_path / "t.csv"
    assert main(["simulate", str(sysf), "--input", str(inp), "--t-end", "1", "--h", "1/100", "-o", str(out), "-q"]) == 0
    assert out.exists()
    bad = tmp_path / "bad.toml"
    bad.write_text('[[channel]]\nkind = "sine"\namplitude = "2"\n')
    assert main(["simulate", str(sysf), "--input", str(bad), "--t-end", "1", "--h", "1/100", "-o",
                 str(tmp_path / "u.csv"), "-q"]) == 2
    assert "channel[0].omega" in capsys.readouterr().err and not (tmp_path / "u.csv").exists()
