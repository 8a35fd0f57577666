"""Issue 19: the kernel's work bounded by its limits.  ``workbench verify`` on each hostile file of
``benchmarks/kernel_attacks.py`` (big entries, a big-entry rank, a dense indefinite n = 512 Q, loop certificates
at n = 400 and 512, valid and indefinite, a 48 MiB padded provenance), whole command, each figure printed beside
its goal: under 10 s, and the exit code the file deserves (0 valid, 1 false, 2 beyond a limit).

    python -m pytest benchmarks/test_kernel_work_bench.py --benchmark-only -s
"""
import subprocess
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from kernel_attacks import CASES, write_cases  # noqa: E402

EXPECTED_EXIT = {
    "big-entries-n16-1024bit": 1, "big-entries-n12-4096bit": 1, "rank-12x12-4096bit": 0,
    "dense-indefinite-Q-n512": 1, "direct-n400": 0, "direct-n512": 0, "direct-n512-indefinite": 1,
    "padded-provenance-64MiB": 2,
}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    return write_cases(tmp_path_factory.mktemp("kernel-attacks"))


@pytest.mark.parametrize("name", sorted(CASES))
def test_verify_is_bounded(benchmark, files, name):
    def run():
        t = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "workbench.cli", "verify", "--json", str(files[name])],
                           capture_output=True, text=True, timeout=600)
        return r.returncode, time.perf_counter() - t
    code, seconds = benchmark.pedantic(run, rounds=1, iterations=1)
    print(f"\n  verify {name}: {seconds:.2f} s, exit {code} (goal < 10 s, exit {EXPECTED_EXIT[name]}) "
          f"{'MET' if seconds < 10 and code == EXPECTED_EXIT[name] else 'NOT MET'}")
    assert code == EXPECTED_EXIT[name]
