"""The bug zoo (tools/bug_zoo.py): every injected integrator bug still applies to the current source, and the
zoo's detectors catch them in a scratch copy.  The whole zoo (24 scratch copies, about 10 minutes on 2 cores)
runs under the ``thorough`` hypothesis profile or with WORKBENCH_BUG_ZOO=1; the default run injects one bug
end to end (theta -> 1/2 in the compiled loop) and checks that the clean copy passes the integrator's tests
(so that a caught bug is not a broken copy).  The reference-loop bug (u at the left end) left the default run
to keep it under ten minutes: it cost 36 s, as the suite runs almost to its end before it fails."""
import os
from pathlib import Path

import pytest
from hypothesis import settings
from tool_modules import load_tool

ROOT = Path(__file__).resolve().parents[2]
zoo = load_tool("bug_zoo")

FULL = settings.default.max_examples >= 1000 or os.environ.get("WORKBENCH_BUG_ZOO") == "1"
DEFAULT = {"theta-half"}


@pytest.mark.parametrize("bug", zoo.BUGS, ids=lambda b: b.name)
def test_every_bug_still_applies(bug, tmp_path):
    """A stale zoo (an edit whose text left the source) would silently test nothing."""
    for rel, old, new in bug.edits:
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text((ROOT / rel).read_text())
    zoo.apply(bug, tmp_path)
    for rel, old, new in bug.edits:
        assert new in (tmp_path / rel).read_text()


def test_a_stale_edit_is_refused(tmp_path):
    """Negative control of the staleness check."""
    bug = zoo.Bug("stale", "text that is not in the source", (("a.py", "no such text", "x"),))
    (tmp_path / "a.py").write_text("print(1)\n")
    with pytest.raises(ValueError, match="occurs 0 times"):
        zoo.apply(bug, tmp_path)


@pytest.mark.parametrize("bug", [b for b in zoo.BUGS if FULL or b.name in DEFAULT], ids=lambda b: b.name)
def test_the_bug_is_caught(bug):
    out = zoo.detect(bug, examples=100)
    assert out.suite_caught, f"{bug.name}: the integrator's tests pass with the bug ({bug.what})"
    if bug.campaigns_apply:
        assert out.campaigns_caught, f"{bug.name}: every campaign passes with the bug ({bug.what})"


def test_the_clean_copy_passes_every_detector():
    """The detectors' own negative control: without a bug nothing fails (the full campaigns, about 4 minutes,
    under the thorough profile; the integrator's tests always)."""
    out = zoo.detect(None, examples=100, campaigns=zoo.CAMPAIGNS if FULL else ())
    assert not out.suite_caught and not out.campaigns_caught, out.failing
