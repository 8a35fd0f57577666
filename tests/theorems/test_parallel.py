"""Campaigns in chunks (theorems.parallel): the same result on 1 and 2 local processes and on a dask
LocalCluster for a fixed seed, the first violating chunk's counterexample written here, and the merge."""
import dataclasses
import random
import sys
import threading
import warnings

import pytest

from theorems.campaigns import CampaignResult
from theorems.parallel import (DASK_RANDOM_FALSE_ALARM, chunk_seed, chunk_sizes, merge, run_chunk, run_chunk_on_dask,
                               run_parallel)

pytestmark = pytest.mark.theorem6


def _same(a: CampaignResult, b: CampaignResult):
    da, db = dataclasses.asdict(a), dataclasses.asdict(b)
    for d in (da, db):        # where the files went differs by design
        if d["counterexample"]:
            d["counterexample"].pop("files", None)
    assert da == db


def test_chunks_and_seeds():
    assert chunk_sizes(250, 100) == [100, 100, 50] and chunk_sizes(100, 100) == [100]
    assert chunk_seed(7, 0) == 7 and chunk_seed(7, 1) != chunk_seed(7, 2) != chunk_seed(8, 1)


def test_two_workers_give_the_one_process_result():
    one = run_parallel("theorem6", examples=12, seed=3, workers=1, chunk=4)
    two = run_parallel("theorem6", examples=12, seed=3, workers=2, chunk=4)
    assert one.examples == 12 and len(one.ratios) == 12 and one.passed
    _same(one, two)


def test_a_different_seed_gives_a_different_campaign():
    """Negative control of the identity test: the comparison sees a change of the instances."""
    a = run_parallel("theorem6", examples=8, seed=3, workers=1, chunk=4)
    b = run_parallel("theorem6", examples=8, seed=4, workers=1, chunk=4)
    assert a.ratios != b.ratios


def test_negative_control_stops_at_the_first_violating_chunk_and_writes_its_files(tmp_path):
    one = run_parallel("theorem6", examples=12, seed=1, workers=1, negative_control=True, chunk=4,
                       counterexample_dir=tmp_path / "one")
    two = run_parallel("theorem6", examples=12, seed=1, workers=2, negative_control=True, chunk=4,
                       counterexample_dir=tmp_path / "two")
    assert one.passed and one.violations == 1
    _same(one, two)
    for where in ("one", "two"):
        files = one.counterexample.get("files") if where == "one" else two.counterexample.get("files")
        if files:
            assert all(str(tmp_path / where) in str(v) for v in files.values() if "/" in str(v))


def test_merge_sums_counts_and_keeps_the_worst():
    a = CampaignResult("t", 3, 0, 0.5, None, 1, False, ratios=[0.1, 0.5, 0.2], jumps_checked=2, asked=3)
    b = CampaignResult("t", 2, 1, 0.9, None, 9, False, ratios=[0.9, 0.3], jumps_checked=1, asked=2,
                       counterexample={"detail": "x"})
    m = merge([a, b], seed=1, asked=5)
    assert (m.examples, m.violations, m.worst_ratio, m.jumps_checked, m.seed) == (5, 1, 0.9, 3, 1)
    assert m.ratios == [0.1, 0.5, 0.2, 0.9, 0.3] and m.counterexample == {"detail": "x"}


def test_a_dask_local_cluster_gives_the_one_process_result():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        on_cluster = run_parallel("theorem6", examples=12, seed=3, scheduler=cl.scheduler_address, chunk=4)
    _same(run_parallel("theorem6", examples=12, seed=3, workers=1, chunk=4), on_cluster)


def test_the_command_line_refuses_zero_workers(capsys):
    from workbench.cli import main
    assert main(["theorem", "theorem6", "--examples", "5", "--workers", "0"]) == 2
    assert "--workers" in capsys.readouterr().err


def _interrupting_check(after: int):
    from theorems.campaigns import Outcome
    seen = [0]

    def check(x):
        seen[0] += 1
        if seen[0] > after:
            raise KeyboardInterrupt
        return Outcome(True, discrete_ratio=0.5)
    return check


def test_ctrl_c_keeps_the_finished_examples_and_the_campaign_has_not_passed():
    from hypothesis import strategies as st

    from theorems.campaigns import run_campaign
    res = run_campaign("t", st.integers(), _interrupting_check(3), examples=20, seed=1)
    assert res.interrupted and (res.examples, res.violations) == (3, 0) and not res.passed
    assert res.to_json()["interrupted"] is True and res.to_json()["passed"] is False
    whole = run_campaign("t", st.integers(), _interrupting_check(10 ** 6), examples=20, seed=1)
    assert not whole.interrupted and whole.examples == 20 and whole.passed      # control: same check, no Ctrl-C


def test_an_interrupted_chunk_ends_the_run_with_the_examples_before_it(monkeypatch):
    import theorems.parallel as parallel
    real = parallel.run_chunk
    calls = [0]

    def chunk(*args, **kw):
        calls[0] += 1
        res, files, where = real(*args, **kw)
        if calls[0] == 2:
            res = dataclasses.replace(res, interrupted=True)
        return res, files, where
    monkeypatch.setattr(parallel, "run_chunk", chunk)
    res = parallel.run_parallel("theorem6", examples=12, seed=3, workers=1, chunk=4)
    assert calls[0] == 2 and res.examples == 8 and res.interrupted and not res.passed


def test_the_command_line_reports_an_interrupted_campaign_with_exit_130(monkeypatch, capsys):
    import json

    import theorems.parallel as parallel
    from workbench.cli import main
    real = parallel.run_parallel

    def stopped(*args, **kw):
        return dataclasses.replace(real(*args, **kw), interrupted=True)
    monkeypatch.setattr(parallel, "run_parallel", stopped)
    assert main(["theorem", "theorem6", "--examples", "4"]) == 130
    assert "INTERRUPTED after 4 examples" in capsys.readouterr().out
    assert main(["theorem", "theorem6", "--examples", "4", "--json"]) == 130
    assert json.loads(capsys.readouterr().out)["interrupted"] is True
    monkeypatch.setattr(parallel, "run_parallel", real)      # control: the same run, not interrupted
    assert main(["theorem", "theorem6", "--examples", "4"]) == 0


@pytest.mark.theorem5
def test_merged_counts_add_up_over_chunks():
    """The merged result of a chunked campaign sums every count of its chunks once (jumps_changing_e was kept
    from the first chunk only, and counted twice after a first fix): two chunks run alone, merged, and the same
    campaign run chunked give the same counts."""
    from theorems.parallel import chunk_seed, merge, run_chunk
    parts = [run_chunk("theorem5", 4, chunk_seed(1, c), False)[0] for c in range(2)]
    merged = merge(parts, 1, 8)
    for key in ("jumps_checked", "jumps_changing_e", "vacuous", "examples"):
        assert getattr(merged, key) == sum(getattr(p, key) for p in parts), key
    assert sum(p.jumps_changing_e for p in parts) > max(p.jumps_changing_e for p in parts) > 0
    whole = run_parallel("theorem5", examples=8, seed=1, workers=1, chunk=4)
    assert (whole.jumps_checked, whole.jumps_changing_e) == (merged.jumps_checked, merged.jumps_changing_e)


def _alarms(caught) -> int:
    return sum(DASK_RANDOM_FALSE_ALARM in str(w.message) for w in caught)


def test_on_dask_another_threads_use_of_random_is_filtered_and_nothing_else():
    """A dask worker's event-loop thread uses the global random while a chunk draws (theorems.parallel): a thread
    doing the same here makes hypothesis warn on the plain chunk (the control: the race is real), and not on the
    chunk run as dask runs it, whose result is the same.

    The race needs the other thread to run inside a draw's window: in rounds of one plain and one dask-style chunk
    (at most ROUNDS, each pair as exposed as the other) until the plain chunk has warned; with a switch interval of
    0.1 ms the threads interleave often (with Python's 5 ms, one round of 4 examples missed it now and then in the
    full test run on a fast machine)."""
    stop = threading.Event()

    def other_thread():
        while not stop.wait(0.001):      # not a spin: that would hold the GIL the chunk needs
            random.random()

    rounds, plain_alarms, dask_alarms = 0, 0, 0
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    t = threading.Thread(target=other_thread, daemon=True)
    t.start()
    try:
        while rounds < ROUNDS and not plain_alarms:
            rounds += 1
            with warnings.catch_warnings(record=True) as plain:
                warnings.simplefilter("always")
                a = run_chunk("theorem6", 4, 3, False)
            with warnings.catch_warnings(record=True) as on_dask:      # restores the filter run_chunk_on_dask adds
                warnings.simplefilter("always")
                b = run_chunk_on_dask("theorem6", 4, 3, False)
            plain_alarms += _alarms(plain)
            dask_alarms += _alarms(on_dask)
            _same(a[0], b[0])
    finally:
        stop.set()
        t.join()
        sys.setswitchinterval(interval)
    assert plain_alarms >= 1, f"no race in {rounds} rounds"
    assert dask_alarms == 0


ROUNDS = 10


def test_without_a_terminal_a_long_campaign_logs_plain_progress_lines(monkeypatch, capsys):
    """A batch job's log (stderr not a terminal, so no bar): a line per PLAIN_PROGRESS_SECONDS with the examples
    done of asked, the rate and the time left; -q keeps stderr empty (the control), and so does a run shorter than
    the interval."""
    import workbench.cli.theorem as cli_theorem
    from workbench.cli import main
    monkeypatch.setattr(cli_theorem, "PLAIN_PROGRESS_SECONDS", 0.0)
    assert main(["theorem", "theorem6", "--examples", "3", "--seed", "1", "--json"]) == 0
    lines = capsys.readouterr().err.splitlines()
    assert lines and lines[-1].startswith("theorem6: 3/3 examples, ") and " ex/s, eta 0:00:00" in lines[-1], lines
    assert main(["theorem", "theorem6", "--examples", "3", "--seed", "1", "-q"]) == 0
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(cli_theorem, "PLAIN_PROGRESS_SECONDS", 3600.0)
    assert main(["theorem", "theorem6", "--examples", "3", "--seed", "1"]) == 0
    assert capsys.readouterr().err == ""
    # with workers (or a cluster, which may have none yet) one line at the start says what runs where
    assert main(["theorem", "theorem6", "--examples", "3", "--seed", "1", "--workers", "2"]) == 0
    assert capsys.readouterr().err.splitlines() == [
        "theorem6: 0/3 examples; 1 chunk(s) of 100 running on 2 worker(s), 0/1 done"]


@pytest.mark.theorem5
def test_each_worst_ratio_is_met_again_by_running_the_chunk_it_names_alone():
    """``worst_at`` names the chunk, its seed and size and the example of each worst ratio: that chunk, run as a
    campaign of its own with every example's outcome recorded, has that worst value at that example (the record
    is read from the outcomes, not from the code's own counter).  At least one worst lies past chunk 0 here, so a
    merge that kept chunk 0's numbers (or no chunk number) fails."""
    from theorems import theorem5
    from theorems.campaigns import WORST_FIELDS, run_campaign

    whole = run_parallel("theorem5", examples=12, seed=1, workers=1, chunk=4)
    assert set(whole.worst_at) >= {"worst_ratio", "worst_accuracy", "worst_scheme", "worst_exact_bound"}
    assert any(w["chunk"] > 0 for w in whole.worst_at.values())
    field = dict(WORST_FIELDS)
    outcomes = {}                                     # chunk -> the outcomes of its examples, in order
    for key, w in whole.worst_at.items():
        assert (w["seed"], w["chunk_examples"]) == (chunk_seed(1, w["chunk"]), 4), key
        if w["chunk"] not in outcomes:
            seen = outcomes[w["chunk"]] = []
            run_campaign("theorem5", theorem5.instances(negative=False),
                         lambda inst, seen=seen: seen.append(theorem5.check(inst)) or seen[-1],
                         examples=w["chunk_examples"], seed=w["seed"])
        values = [getattr(o, field[key]) for o in outcomes[w["chunk"]]]
        assert values[w["example"] - 1] == getattr(whole, key), key
        assert all(v is None or v < getattr(whole, key) for v in values[:w["example"] - 1]), key


def test_the_merge_says_where_each_worst_came_from_and_keeps_the_earlier_of_equal_ones():
    def part(ratio, example, seed):
        return CampaignResult("t", 3, 0, ratio, None, seed, False, asked=3,
                              worst_at={"worst_ratio": {"chunk": 0, "example": example, "seed": seed,
                                                        "chunk_examples": 3}})
    m = merge([part(0.5, 2, 1), part(0.9, 3, 11), part(0.9, 1, 12), part(0.2, 1, 13)], seed=1, asked=12)
    assert m.worst_ratio == 0.9
    assert m.worst_at == {"worst_ratio": {"chunk": 1, "example": 3, "seed": 11, "chunk_examples": 3}}
    assert merge([part(0.5, 2, 1)], seed=1, asked=3).worst_at["worst_ratio"]["chunk"] == 0


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:9", "foo:bar"], ids=["unreachable", "not an address"])
def test_a_scheduler_that_cannot_be_used_is_bad_input(address, capsys):
    # exit 2 and one line naming --scheduler (it was exit 3, "internal error", as if a bug of the workbench);
    # port 9 (discard) has nothing listening here: dask retries until its connect timeout, set short
    pytest.importorskip("dask.distributed")
    import dask

    from workbench.cli import main
    with dask.config.set({"distributed.comm.timeouts.connect": "2s"}):
        code = main(["theorem", "theorem6", "--examples", "4", "--scheduler", address])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("workbench theorem: --scheduler: cannot use the dask scheduler")
    assert "internal error" not in err[0]
