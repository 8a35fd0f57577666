"""The package as a user installs it (issue 11.1, 11.9): a wheel built from this checkout, installed without
-e into a fresh virtual environment, run from an empty folder.  Every shipped example gets a real answer
(exit 0 or 1) for every design, every verified observer simulates, and the Section 6 job runs.

The new venv sees the dependencies of the interpreter the tests run in (its site-packages folders, listed in
a .pth file of the new venv: a plain path, so that no .pth of theirs, an editable install's finder included,
runs there) but not this checkout: the test checks that ``workbench`` is imported from the new venv's
site-packages.  (``--system-site-packages`` would give the base interpreter's packages, not the running venv's:
inside a venv the dependencies were then missing.)"""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.installed

MATRIX = r'''
import contextlib, io, json, sys
from pathlib import Path
import workbench
from workbench.cli import main
from workbench.shipped import example_names, example_path
from certificates import DESIGN_NAMES
assert "site-packages" in workbench.__file__, workbench.__file__
rows = []
for name in example_names():
    if name.endswith(".cert.json"):
        continue
    for design in DESIGN_NAMES:
        out = Path(f"{name}.{design}.json")
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
            code = main(["certify", str(example_path(name)), "--design", design, "-o", str(out), "-q"])
        status = json.loads(out.read_text())["status"] if out.exists() else None
        sim = None
        if status == "verified" and design.startswith("observer"):
            buf2 = io.StringIO()
            with contextlib.redirect_stdout(buf2), contextlib.redirect_stderr(buf2):
                sim = main(["simulate", str(example_path(name)), "--input", "zero", "--t-end", "2", "--h", "1/100",
                            "--observer", str(out), "-o", f"{name}.{design}.csv", "-q"])
            if sim != 0:
                sim = (sim, buf2.getvalue()[-300:])
        rows.append({"example": name, "design": design, "exit": code, "status": status, "simulate": sim,
                     "said": buf.getvalue()[-300:]})
print(json.dumps(rows))
'''


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    base = tmp_path_factory.mktemp("installed")
    wheels = base / "wheels"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", str(ROOT), "-w", str(wheels)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    env_dir = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(env_dir)], check=True, timeout=300)
    py = env_dir / "bin" / "python"
    import site
    ours = [p for p in site.getsitepackages() + [site.getusersitepackages()] if Path(p).is_dir()]
    purelib = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    (Path(purelib) / "running-interpreter-packages.pth").write_text("".join(f"{p}\n" for p in ours))
    wheel = next(wheels.glob("passivity_workbench-*.whl"))
    # without PYTHONPATH, as the runs below: with PYTHONPATH naming this checkout (PYTHONPATH=. pytest) pip said
    # "passivity-workbench is already installed with the same version" and installed nothing into the venv
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", str(wheel)], capture_output=True,
                       text=True, timeout=600, env=_without_pythonpath())
    assert r.returncode == 0, r.stderr[-2000:]
    _copy_compiled_loop(Path(purelib) / "workbench" / "simulation" / "__pycache__")
    empty = base / "empty"
    empty.mkdir()
    return env_dir, empty


def _copy_compiled_loop(dest: Path) -> None:
    """numba's cache of the compiled loop, copied from this checkout into the installed package.

    numba 0.68 keys a cached function on the sha256 of its source file's bytes (numba.core.caching's
    ``_hash_source_file``), and the wheel's ``fastloop.py`` and ``lcp.py`` are this checkout's files: the installed
    package loads the copy (about 0.6 s) where it compiled the loop again (40 s, 65 s beside the other tests).
    What these tests check is the installed files, entry points and answers; compiling the loop is checked by
    every simulation test of the suite.  Without a cache here (a run of this module alone) the installed package
    compiles, as before."""
    cache = ROOT / "workbench" / "simulation" / "__pycache__"
    if not cache.is_dir():
        return
    dest.mkdir(parents=True, exist_ok=True)
    for f in cache.iterdir():
        if f.suffix in (".nbi", ".nbc") or f.name == "fastloop.sources.sha256":
            shutil.copy2(f, dest / f.name)


def _without_pythonpath() -> dict:
    """The environment without PYTHONPATH: the new venv sees what its .pth file lists, not this checkout."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}


def _run(venv, *args, timeout=600):
    env_dir, empty = venv
    env = _without_pythonpath()
    return subprocess.run([*map(str, args)], capture_output=True, text=True, cwd=empty, timeout=timeout, env=env)


def test_version_help_and_examples_from_an_empty_folder(venv):
    env_dir, _ = venv
    r = _run(venv, env_dir / "bin" / "workbench", "--version")
    assert r.returncode == 0 and r.stdout.startswith("workbench ")
    r = _run(venv, env_dir / "bin" / "python", "-m", "workbench", "--help")
    assert r.returncode == 0 and "certify" in r.stdout
    r = _run(venv, env_dir / "bin" / "workbench", "examples")
    assert r.returncode == 0 and "site-packages" in r.stdout and "section6.toml" in r.stdout


def test_every_example_gets_a_real_answer_for_every_design(venv):
    env_dir, empty = venv
    r = _run(venv, env_dir / "bin" / "python", "-c", MATRIX)
    assert r.returncode == 0, r.stderr[-3000:]
    rows = json.loads(r.stdout)
    bad = [x for x in rows if x["exit"] not in (0, 1) or x["status"] is None]
    assert not bad, bad
    unsimulated = [x for x in rows if x["simulate"] not in (None, 0)]
    assert not unsimulated, unsimulated
    verified = {(x["example"], x["design"]) for x in rows if x["status"] == "verified"}
    assert ("section6.toml", "closed-loop") in verified and ("example1.toml", "observer-extended") in verified
    assert sum(1 for x in rows if x["simulate"] == 0) >= 8


def test_the_main_job_runs_installed(venv):
    env_dir, empty = venv
    r = _run(venv, env_dir / "bin" / "workbench", "repro", "section6", "--out", "o", timeout=900)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert (empty / "o" / "fig4.png").exists() and (empty / "o" / "fig5.png").exists()
