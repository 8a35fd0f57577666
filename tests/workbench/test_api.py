"""workbench.simulate / workbench.certify (workbench.api): what a notebook user has at hand (paths, SPEC text,
numbers in any exact spelling, certificates or their files or the gains) gives the same run as the typed call,
and a wrong argument names the parameter."""
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest

import workbench
from workbench.errors import InputError
from workbench.model.signals import section6_input
from workbench.simulation import simulate as typed_simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def s6():
    return workbench.load_system(EXAMPLES / "section6.toml")


@pytest.fixture(scope="module")
def cert(s6):
    return workbench.certify(EXAMPLES / "section6.toml")


def test_paths_spec_text_and_decimal_steps_give_the_typed_run(s6, cert):
    typed = typed_simulate(s6, section6_input(1, 5), 1, F(1, 100), observer=(cert.exact("L"), cert.exact("K")))
    easy = workbench.simulate(EXAMPLES / "section6.toml", "section6", "1", 0.01, observer=cert)
    assert easy.t == typed.t and np.array_equal(easy.x, typed.x) and np.array_equal(easy.xhat, typed.xhat)
    gains = workbench.simulate(s6, "section6", 1, "1/100", observer=(cert.exact("L"), cert.exact("K")))
    assert np.array_equal(gains.xhat, typed.xhat)


def test_a_certificate_file_is_read_and_bound_to_the_system(s6, cert, tmp_path):
    path = tmp_path / "c.json"
    cert.save(path)
    tr = workbench.simulate(s6, 0, F(1, 10), F(1, 100), observer=path)
    assert tr.xhat is not None and tr.t[-1] == F(1, 10)


def test_a_certificate_for_another_system_is_refused_naming_the_parameter(cert):
    other = workbench.load_system(EXAMPLES / "diode_circuit.toml")
    with pytest.raises(InputError) as err:
        workbench.simulate(other, 0, 1, F(1, 10), observer=cert)
    assert err.value.key == "observer" and "another system" in str(err.value)


@pytest.mark.parametrize("kw, key", [
    (dict(t_end=None, h="1/10"), "t_end"),
    (dict(t_end=1, h=None), "h"),
    (dict(t_end=1, h="one tenth"), "h"),
    (dict(t_end="1e400", h="1/10"), "t_end"),
    (dict(t_end=1, h="1/10", u=[1, 2, 3]), "u"),
    (dict(t_end=1, h="1/10", observer=("L",)), "observer"),
    (dict(t_end=1, h="1/10", observer=3), "observer"),
])
def test_bad_arguments_name_their_parameter(s6, kw, key):
    with pytest.raises(InputError) as err:
        workbench.simulate(s6, **kw)
    assert err.value.key == key


def test_a_system_that_is_not_a_system_is_refused():
    with pytest.raises(InputError) as err:
        workbench.simulate(42, 0, 1, "1/10")
    assert err.value.key == "system"


def test_certify_takes_a_path_and_gives_the_typed_certificate(s6, cert):
    typed = workbench.synthesis.certify(s6, "observer-basic")
    assert cert.verified and cert.exact("L") == typed.exact("L")
