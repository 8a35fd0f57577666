"""Hypothesis profiles: ``dev`` (default), ``ci`` (default under CI=true: derandomized, fast),
``thorough`` (thousands of examples).  Choose with HYPOTHESIS_PROFILE.

Under pytest-xdist the controller also compiles the simulation loop once while the workers start
(:func:`pytest_configure`)."""
import os

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile("dev", max_examples=25, deadline=None)
settings.register_profile("ci", max_examples=25, deadline=None, derandomize=True, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("mutation", max_examples=10, deadline=None, derandomize=True, database=None,
                          suppress_health_check=list(HealthCheck))
settings.register_profile("thorough", max_examples=2000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))

_WARMING: dict = {}


def pytest_sessionstart(session):
    """Every test process runs with the cyclic collector's first threshold raised, as the workbench's commands
    and campaigns do (workbench.collector): in the default run the collector took 15.1 of the workers' 194 CPU s
    at CPython's threshold (13,873 collections), and 4.8 s in 799 with the raised one (2026-12-25)."""
    import gc

    from workbench.collector import raised_thresholds

    # set, not entered as rare_collections: its own tests need it unentered (tests/workbench/test_collector.py)
    gc.set_threshold(*raised_thresholds(gc.get_threshold()))


def pytest_configure(config):
    """Under pytest-xdist, the controller compiles the simulation loop once, while the workers start.

    numba writes the compiled loop to its on-disk cache, keyed on the source file's hash; every later process
    loads it (about 0.6 s) instead of compiling it (about 40 s, 60 s beside other work).  Without this, each of
    the two workers compiled it at the start of the run, and so did every command the tests ran in a subprocess
    before the first compilation had been written (the overflow test's ``workbench simulate``, the notebooks'
    kernels): three or four compilations at once on two cores.  One short ``workbench simulate`` (Section 6, plant
    and observer, 1000 steps: beyond AUTO_FAST_STEPS, so the compiled loop runs) reaches the whole loop; with a
    warm cache it costs about a second.  It runs beside the workers' collection (about 10 s each), and the
    controller hands out the first tests once it has ended (:func:`pytest_xdist_node_collection_finished`).  Its
    failure is not the tests' to report: the tests that simulate say what is wrong."""
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    import subprocess
    import sys
    import tempfile
    from pathlib import Path
    root = Path(__file__).resolve().parent.parent
    tmp = tempfile.TemporaryDirectory()
    _WARMING["tmp"] = tmp
    _WARMING["proc"] = subprocess.Popen(
        [sys.executable, "-m", "workbench", "simulate", str(root / "examples" / "section6.toml"),
         "--input", "section6", "--t-end", "1", "--h", "1/1000",
         "--observer", str(root / "examples" / "section6.paper-witness.cert.json"),
         "-o", str(Path(tmp.name) / "warm.npz"), "-q"],
        cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_node_collection_finished(node, ids):
    """The controller waits for the loop's compilation before it schedules tests (:func:`pytest_configure`)."""
    proc = _WARMING.get("proc")
    if proc is not None:
        try:
            proc.wait(timeout=900)
        except Exception:          # a compilation that hangs: the tests that simulate will say so
            proc.kill()


def pytest_unconfigure(config):
    """An interrupted run does not leave the compilation behind."""
    proc = _WARMING.pop("proc", None)
    if proc is not None and proc.poll() is None:
        proc.kill()
        proc.wait()
    tmp = _WARMING.pop("tmp", None)
    if tmp is not None:
        tmp.cleanup()
