"""The compiled loop's on-disk cache follows lcp.py (workbench.simulation.fastloop.flush_stale_cache).

numba keys a cached function on its own file only; run_loop compiles lcp.py's solvers into itself, so an edit
of lcp.py alone kept the old compiled loop running (the bug zoo's stale warm start never reached the campaigns).  In a
scratch copy of the packages, with numba's cache copied along: importing the loop flushes nothing while the
sources are those the cache was written from, flushes once after lcp.py changes, and not again after that.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PROBE = "from workbench.simulation import fastloop; print(fastloop.FLUSHED_AT_IMPORT, fastloop.__file__)"


def _flushed(where: Path) -> bool:
    env = dict(os.environ, PYTHONPATH=str(where))
    r = subprocess.run([sys.executable, "-c", PROBE], cwd=where, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    flushed, path = r.stdout.split()
    assert Path(path).resolve().is_relative_to(where.resolve())      # the copy's own loop, not the project's
    return flushed == "True"


def test_an_edit_of_lcp_flushes_the_compiled_loop_once(tmp_path):
    _flushed(ROOT)                        # the project's own cache carries its stamp
    for pkg in ("workbench", "certificates"):
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("*.pyc"))
    assert not _flushed(tmp_path)         # copied sources and cache agree
    lcp = tmp_path / "workbench" / "simulation" / "lcp.py"
    lcp.write_text(lcp.read_text() + "\n# an edit\n")
    assert _flushed(tmp_path)             # lcp.py changed: the loop's cache is dropped
    assert not _flushed(tmp_path)         # and the new stamp kept
