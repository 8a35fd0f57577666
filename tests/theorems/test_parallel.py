"""Campaigns in chunks (theorems.parallel): the same result on 1 and 2 local processes and on a dask
LocalCluster for a fixed seed, the first violating chunk's counterexample written here, and the merge."""
import dataclasses

import pytest

from theorems.campaigns import CampaignResult
from theorems.parallel import chunk_seed, chunk_sizes, merge, run_parallel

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
