"""Every result module has the Result protocol's shape and reads like the paper."""
import inspect

import pytest

from theorems import RESULTS, module
from theorems.result import Result

TITLES = {"example1": "Example 1", "lemma1": "Lemma 1", "lemma2": "Lemma 2", "lemma3": "Lemma 3",
          "theorem4": "Theorem 4", "lemma6": "Lemma 6", "theorem5": "Theorem 5", "remark5": "Remark 5",
          "theorem6": "Theorem 6", "theorem7": "Theorem 7", "theorem8": "Theorem 8", "theorem9": "Theorem 9",
          "direct_loop": "Theorem 6 applied to", "noise_iss": "Beyond the paper: the basic observer under",
          "noise_extended": "Beyond the paper: the extended observer under"}


@pytest.mark.parametrize("name", RESULTS)
def test_result_module_has_the_protocols_shape(name):
    mod = module(name)
    assert isinstance(mod, Result), [a for a in ("NAME", "NEGATIVE", "instances", "hypotheses", "conclusion", "check",
                                                  "campaign") if not hasattr(mod, a)]
    assert mod.NAME == name and mod.NEGATIVE
    doc = inspect.getdoc(mod)
    assert doc.startswith(TITLES[name]) and "Statement" in doc and "egative control" in doc
    assert list(inspect.signature(mod.conclusion).parameters)[:2] in (["trajectory", "instance"],
                                                                      ["evidence", "inst"], ["traj", "inst"],
                                                                      ["certificate", "system"])


def test_the_protocol_has_teeth():
    import types
    fake = types.ModuleType("fake")
    fake.NAME, fake.NEGATIVE = "fake", "x"
    fake.instances = fake.hypotheses = fake.check = fake.campaign = lambda *a, **k: None
    assert not isinstance(fake, Result)          # no conclusion
    fake.conclusion = lambda evidence, instance: None
    assert isinstance(fake, Result)
