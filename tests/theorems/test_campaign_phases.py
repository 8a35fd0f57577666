"""tools/campaign_phases.py, the breakdown of a campaign's time by part (issue 20): run as a user runs it, every
part of an observer campaign's example is timed (each with its calls), and no part exceeds the whole."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.theorem4


def test_every_part_of_an_observer_example_is_timed():
    r = subprocess.run([sys.executable, str(ROOT / "tools" / "campaign_phases.py"), "theorem4", "--examples", "6",
                        "--seed", "1"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    head, *rows = r.stdout.strip().splitlines()
    total = float(re.match(r"theorem4: 6 examples in ([0-9.]+) s", head).group(1))
    parts = {}
    for row in rows:
        m = re.match(r"\s+([0-9.]+) s\s+[0-9.]+ ms/example\s+([0-9]+) calls\s+(.+)$", row)
        parts[m.group(3).strip()] = (float(m.group(1)), int(m.group(2)))
    for label in ("drawing the matrix entries (hypothesis)", "the kernel's certificate of the drawn witness",
                  "the runs at h and at the finer levels", "the exact reference", "the scheme check",
                  "the discrete bound"):
        assert parts[label][1] >= 6, (label, parts)           # every example passes through it at least once
    assert all(s <= total for s, _ in parts.values()), (total, parts)
