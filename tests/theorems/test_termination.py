"""SIGTERM, what a batch scheduler sends before it kills a job, stops a campaign the way Ctrl-C does: the
finished examples' result is printed and the exit code is 143 (theorems.parallel.termination_as_interrupt).

Real signals to real processes: ``workbench theorem`` runs as a child process, the test waits until its
progress lines (one per example here) show that examples have finished, and sends SIGTERM, to the process
alone or to its whole process group as a scheduler does."""
import json
import os
import re
import signal
import subprocess
import sys

import pytest

pytestmark = pytest.mark.theorem6

# PLAIN_PROGRESS_SECONDS = 0: a progress line on stderr after every example (every chunk with --workers), so
# that the test knows when examples have finished.  "default" puts SIGTERM's default action back: the
# negative control.
DRIVER = """
import contextlib, sys
import workbench.cli.theorem as command
command.PLAIN_PROGRESS_SECONDS = 0.0
if sys.argv[1] == "default":
    import theorems.parallel as parallel
    parallel.termination_as_interrupt = lambda: contextlib.nullcontext([])
from workbench.cli import main
sys.exit(main(sys.argv[2:]))
"""


def _terminated(tmp_path, mode, args, *, after, group=False):
    """(exit code, stdout, the examples the progress had shown when the signal was sent, the most it showed before
    the process ended) of ``workbench theorem ARGS`` sent SIGTERM once its progress shows ``after`` examples done.
    With workers, a chunk can finish, and be reported, between the line read and the signal's arrival."""
    proc = subprocess.Popen([sys.executable, "-c", DRIVER, mode, "theorem", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=tmp_path, start_new_session=True)
    shown = 0
    try:
        for line in proc.stderr:
            m = re.search(r": (\d+)/\d+ examples", line)
            if m and int(m.group(1)) >= after:
                shown = int(m.group(1))
                break
        assert shown, "the campaign ended before its progress showed any example"
        (os.killpg if group else os.kill)(proc.pid, signal.SIGTERM)
        # the pipes close when every process holding them has ended: the workers, too
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    reported = max([shown] + [int(k) for k in re.findall(r": (\d+)/\d+ examples", err)])
    return proc.returncode, out, shown, reported


def test_sigterm_keeps_the_finished_examples_in_one_process(tmp_path):
    code, out, shown, _ = _terminated(tmp_path, "handled", ["theorem6", "--examples", "5000", "--seed", "2",
                                                            "--json"], after=3)
    assert code == 143
    res = json.loads(out)
    assert res["interrupted"] is True and res["terminated_by"] == "SIGTERM" and res["passed"] is False
    assert shown <= res["examples"] < 5000 and res["violations"] == 0


def test_without_the_handler_sigterm_loses_the_result(tmp_path):
    # negative control: the same run with SIGTERM's default action dies by the signal and prints nothing
    code, out, _, _ = _terminated(tmp_path, "default", ["theorem6", "--examples", "5000", "--seed", "2", "--json"],
                                  after=3)
    assert code == -signal.SIGTERM and out == ""


@pytest.mark.parametrize("group", [True, False], ids=["the job", "the client alone"])
def test_sigterm_stops_the_local_workers_and_keeps_the_chunks_done(tmp_path, group):
    # the whole process group, as a scheduler signals a job (the workers die of it), or the client alone
    # (`kill PID`): the result is the chunks in order up to the first that did not finish, not a broken pool; the
    # workers do not outlive the client (its pipes close) and nothing waits for the chunks still running
    code, out, _, reported = _terminated(tmp_path, "handled", ["theorem6", "--examples", "5000", "--seed", "2",
                                                               "--workers", "2"], after=300, group=group)
    assert code == 143
    m = re.search(r"TERMINATED \(SIGTERM\) after (\d+) examples: the summary above is theirs \(exit 143\)", out)
    assert m, out
    # whole chunks, none the progress had not reported: not "<= shown", since a chunk can finish (and be reported)
    # after the line the test read and before the signal lands (CI of 2026-12-24: 400 kept, 300 shown at the signal)
    assert 100 <= int(m.group(1)) <= reported < 5000 and int(m.group(1)) % 100 == 0
    assert "0 violation(s)" in out


def test_sigterm_before_the_first_example_exits_143(monkeypatch, capsys):
    # the signal lands while the workers start (nothing to report yet): exit 143, one line, no traceback
    import theorems.parallel as parallel
    from workbench.cli import main

    def starting(*args, **kw):
        os.kill(os.getpid(), signal.SIGTERM)
        raise AssertionError("SIGTERM was not handled")      # reached only if the handler did not raise
    monkeypatch.setattr(parallel, "run_parallel", starting)
    before = signal.getsignal(signal.SIGTERM)
    assert main(["theorem", "theorem6", "--examples", "4"]) == 143
    out = capsys.readouterr()
    assert "terminated (SIGTERM) before any example finished" in out.err and out.out == ""
    assert signal.getsignal(signal.SIGTERM) is before          # the handler is the caller's again
    # --json still gets its one JSON object on standard output
    assert main(["theorem", "theorem6", "--examples", "4", "--json"]) == 143
    assert json.loads(capsys.readouterr().out) == {"error": "terminated (SIGTERM) before any example finished",
                                                   "exit": 143, "command": "theorem"}


def test_signals_are_noted_while_the_pool_is_waited_on_and_handled_at_the_loops_point():
    # a SIGTERM while the client waits on its workers raises nothing where it lands (inside concurrent.futures'
    # locks, a KeyboardInterrupt there can deadlock the pool's shutdown); deliver() then runs the previous handler:
    # termination_as_interrupt's, which records SIGTERM and raises KeyboardInterrupt
    import theorems.parallel as parallel

    with parallel.termination_as_interrupt() as received:
        with parallel._signals_noted() as noted:
            os.kill(os.getpid(), signal.SIGTERM)
            assert noted == [signal.SIGTERM] and received == []
            with pytest.raises(KeyboardInterrupt):
                noted.deliver()
            assert received == [signal.SIGTERM] and noted == []
        assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL      # termination_as_interrupt's again
    # SIGINT's handler set here as Python sets it at start-up: a process started with SIGINT ignored (a shell's
    # background job, nohup) keeps it ignored, and there a noted SIGINT is rightly dropped (the test below)
    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):               # one noted after the loop's last look is still handled
            with parallel._signals_noted():
                os.kill(os.getpid(), signal.SIGINT)
    finally:
        signal.signal(signal.SIGINT, inherited)


def test_a_noted_signal_whose_handler_was_ignore_is_dropped():
    # SIGINT ignored before the wait (a campaign started as a background job): noted, then delivered to SIG_IGN,
    # which does nothing; the handler is SIG_IGN again after
    import theorems.parallel as parallel

    inherited = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with parallel._signals_noted() as noted:
            os.kill(os.getpid(), signal.SIGINT)
            assert noted == [signal.SIGINT]
        assert noted == [] and signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, inherited)
