"""workbench.collector: the cyclic collector's first threshold raised while a command or a campaign runs, and restored
after."""
import gc

import pytest
from hypothesis import strategies as st

from workbench.collector import FIRST_GENERATION, rare_collections


@pytest.fixture
def thresholds():
    """The test sets the collector's thresholds itself; the process's are put back after it."""
    saved, enabled = gc.get_threshold(), gc.isenabled()
    yield
    gc.set_threshold(*saved)
    (gc.enable if enabled else gc.disable)()


def test_the_first_threshold_is_raised_inside_and_restored_after(thresholds):
    gc.set_threshold(700, 11, 12)
    with rare_collections:
        assert gc.get_threshold() == (FIRST_GENERATION, 11, 12)
    assert gc.get_threshold() == (700, 11, 12)


def test_the_thresholds_are_restored_when_the_work_raises(thresholds):
    gc.set_threshold(500, 10, 10)

    @rare_collections
    def failing():
        assert gc.get_threshold()[0] == FIRST_GENERATION
        raise ValueError("inside")

    with pytest.raises(ValueError, match="inside"):
        failing()
    assert gc.get_threshold() == (500, 10, 10)


def test_nested_entries_restore_only_at_the_outermost(thresholds):
    gc.set_threshold(700, 10, 10)
    with rare_collections:
        with rare_collections:
            pass
        assert gc.get_threshold()[0] == FIRST_GENERATION
    assert gc.get_threshold() == (700, 10, 10)


@pytest.mark.parametrize("first", [0, FIRST_GENERATION * 5])
def test_a_disabled_collector_or_a_higher_threshold_is_left_as_the_user_set_it(thresholds, first):
    gc.set_threshold(first, 10, 10)
    with rare_collections:
        assert gc.get_threshold() == (first, 10, 10)
    assert gc.get_threshold() == (first, 10, 10)


def test_a_campaigns_checks_run_with_the_raised_threshold(thresholds):
    """run_campaign (each chunk of a --workers or --scheduler run calls it in its worker) checks every example
    under the raised threshold, and gives the process's back when it returns."""
    from theorems.campaigns import Outcome, run_campaign

    gc.set_threshold(700, 10, 10)
    seen = []

    def check(inst):
        seen.append(gc.get_threshold()[0])
        return Outcome(holds=True)

    res = run_campaign("toy", st.integers(), check, examples=5, seed=1)
    assert res.examples == 5 and seen and set(seen) == {FIRST_GENERATION}
    assert gc.get_threshold() == (700, 10, 10)


def test_the_theorem_command_runs_with_the_raised_threshold(thresholds, monkeypatch, capsys):
    """``workbench theorem``, its imports included (where the collector ran full collections over sympy's and
    numba's new objects), runs under the raised threshold (workbench.cli.main)."""
    import theorems.parallel as parallel

    from workbench import cli

    gc.set_threshold(700, 10, 10)
    seen = []
    real = parallel.run_parallel

    def watched(*args, **kwargs):
        seen.append(gc.get_threshold()[0])
        return real(*args, **kwargs)

    monkeypatch.setattr(parallel, "run_parallel", watched)
    assert cli.main(["theorem", "lemma1", "--examples", "2", "--seed", "1", "--json"]) == 0
    capsys.readouterr()
    assert seen == [FIRST_GENERATION]
    assert gc.get_threshold() == (700, 10, 10)


@pytest.mark.parametrize("command, module, func", [("examples", "workbench.cli.examples", "cmd_examples"),
                                                   ("repro", "paper_repro.cli", "cmd_repro")])
def test_every_command_runs_with_the_raised_threshold(thresholds, monkeypatch, tmp_path, command, module, func):
    """Every command runs inside it (``repro section6``, the main job, spent 0.68 of its 4.05 CPU s in
    collections at CPython's thresholds): the command's function, replaced by one that records the threshold,
    sees the raised one, and the process's comes back after, also when the command fails."""
    import importlib

    from workbench import cli

    gc.set_threshold(700, 10, 10)
    seen = []

    def recording(args):
        seen.append(gc.get_threshold()[0])
        raise KeyboardInterrupt

    monkeypatch.setattr(importlib.import_module(module), func, recording)
    argv = [command] if command == "examples" else [command, "section6", "--out", str(tmp_path / "out")]
    assert cli.main(argv) == 130
    assert seen == [FIRST_GENERATION]
    assert gc.get_threshold() == (700, 10, 10)
