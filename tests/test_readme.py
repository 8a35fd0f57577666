"""Every ``workbench`` command line shown in the README runs, from a copy of the examples, with the exit code
the README says (``# exit 1`` in its comment, else 0).  The set-up block holds exactly two commands."""
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _commands():
    lines, out = README.splitlines(), []
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("    workbench "):
            text = line.strip()
            while text.endswith("\\"):
                i += 1
                text = text[:-1].rstrip() + " " + lines[i].strip()
            cmd, _, comment = text.partition("#")
            expect = 1 if re.search(r"exit 1\b", comment) else 0
            out.append((cmd.strip(), expect))
        i += 1
    return out


COMMANDS = [c for c in _commands() if " repro " not in c[0]]      # repro: tests/paper_repro


def test_the_readme_shows_commands():
    assert len(COMMANDS) >= 7


def test_setup_holds_exactly_two_commands():
    setup = README.split("## Set-up", 1)[1].split("\n## ", 1)[0]
    cmds = [line for line in setup.splitlines() if line.startswith("    pip install")]
    assert len(cmds) == 2 and "repro section6" in cmds[0] and "pytest" in cmds[1]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("readme")
    shutil.copytree(ROOT / "examples", d / "examples")
    return d


@pytest.mark.parametrize("cmd, expect", COMMANDS, ids=[c[0][:60] for c in COMMANDS])
def test_readme_command_runs(cmd, expect, workdir):
    args = shlex.split(cmd)
    r = subprocess.run([sys.executable, "-m", "workbench", *args[1:]], cwd=workdir, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == expect, r.stdout[-1500:] + r.stderr[-1500:]


def test_readme_python_snippet_runs(workdir):
    block = README.split("From Python:", 1)[1].split("\n\n", 2)[1]
    code = "\n".join(line[4:] for line in block.splitlines() if line.startswith("    "))
    r = subprocess.run([sys.executable, "-c", code + "\nassert cert.status == 'verified' and verify(cert).holds"],
                       cwd=workdir, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]


def test_ci_runs_the_readmes_commands_in_a_fresh_venv():
    """CI does what a user on a fresh machine does: a new virtual environment, the README's install, the README's
    test command inside it (the installed-package test then builds its own venv from that interpreter)."""
    ci = (ROOT / ".ci" / "run").read_text()
    setup = README.split("## Set-up", 1)[1].split("\n## ", 1)[0]
    test_cmd = [line.strip() for line in setup.splitlines() if line.startswith("    pip install")][1]
    install, _, run = test_cmd.partition(" && ")
    assert "-m venv" in ci and "activate" in ci
    assert install.replace("pip install", "python -m pip install -q") in ci
    assert run.strip() in ci
    assert ci.index("-m venv") < ci.index("pip install") < ci.index(run.strip())


def _stand_in_ci(tmp_path, python3: str):
    """(the environment, its empty TMPDIR) for a run of .ci/run whose ``python3`` (and, in the venv, ``python``) is
    the shell script ``python3``: its ``-m venv DIR`` makes DIR/bin/activate, the rest is the script's."""
    bin_dir, tmp = tmp_path / "bin", tmp_path / "tmp"
    bin_dir.mkdir()
    tmp.mkdir()
    stub = bin_dir / "python3"
    stub.write_text('#!/bin/sh\n[ "$1" = "-m" ] && [ "$2" = "venv" ] && [ -z "$NO_VENV" ] && mkdir -p "$3/bin" '
                    '&& : > "$3/bin/activate" && exit 0\n' + python3)
    stub.chmod(0o755)
    (bin_dir / "python").symlink_to(stub)       # the venv's "python -m pip": the same script
    return {"PATH": f"{bin_dir}:/usr/bin:/bin", "TMPDIR": str(tmp), "HOME": str(tmp_path)}, tmp


@pytest.mark.parametrize("venv_exit", [0, 1])
def test_ci_removes_its_venv_when_it_ends(tmp_path, venv_exit):
    """Each CI run's venv is about 1.5 GB: .ci/run removes the temporary directory it made, whether it ends at
    the first failing step or later (a stand-in ``python3``: one whose ``-m venv`` fails, one whose venv is made
    and whose next step, the pip install, fails).  Fifty-three runs left behind once filled the disk."""
    env, tmp = _stand_in_ci(tmp_path, "exit 1\n")
    if venv_exit:
        env["NO_VENV"] = "1"
    r = subprocess.run(["bash", str(ROOT / ".ci" / "run")], env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode != 0, r.stdout + r.stderr
    assert list(tmp.iterdir()) == [], r.stderr


def test_a_cancelled_ci_removes_its_venv(tmp_path):
    """A CI run cancelled by SIGTERM to its process group (what a runner sends) during a step still removes its
    temporary directory (bash skips an EXIT trap when a signal kills it, so .ci/run turns the signal into an exit)."""
    import os
    import signal
    import time

    env, tmp = _stand_in_ci(tmp_path, "exec sleep 30\n")      # the pip install: a step still running
    p = subprocess.Popen(["bash", str(ROOT / ".ci" / "run")], env=env, start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(100):                        # until the venv exists: the run is inside its pip step
        if any(tmp.glob("*/venv/bin/activate")):
            break
        time.sleep(0.05)
    assert any(tmp.glob("*/venv/bin/activate"))
    os.killpg(p.pid, signal.SIGTERM)
    assert p.wait(timeout=20) == 143
    assert list(tmp.iterdir()) == []
