"""The trajectory writers: the chunked CSV writer is, byte for byte, the per-row definition of the format
(repr of the float time, the exact time in lowest terms, %.17g values, the jump flag), on small and on
huge exact denominators (Section 6's accumulating breakpoints); its floats read back exactly."""
import io
from fractions import Fraction as F
from math import gcd
from pathlib import Path

import numpy as np

from workbench import load_system, simulate
from workbench.io.trajectories import csv_columns, exact_time_strings, read_csv, write_csv
from workbench.model.signals import section6_input, step

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _by_definition(traj) -> str:
    blocks = [traj.u, traj.x] + ([traj.xhat, traj.e] if traj.xhat is not None else []) + [traj.p] + \
             ([traj.phat] if traj.xhat is not None else [])
    arr = np.hstack(blocks)
    out = [",".join(csv_columns(traj))]
    for ti, row, post in zip(traj.t_int, arr, traj.post_jump):
        g = gcd(ti, traj.denom)
        num, den = ti // g, traj.denom // g
        out.append(",".join([repr(ti / traj.denom), f"{num}" if den == 1 else f"{num}/{den}"]
                            + ["%.17g" % v for v in row] + [str(int(post))]))
    return "\n".join(out) + "\n"


def _written(traj) -> str:
    buf = io.StringIO()
    write_csv(traj, buf)
    return buf.getvalue()


def test_csv_is_the_format_definition_on_a_plain_grid(tmp_path):
    s = load_system(EXAMPLES / "section6.toml")
    tr = simulate(s, step(F(1, 2), 1), 5, "1/1000", observer=([[F(1, 10)], [F(1, 10)]], None))
    assert len(tr.t_int) > 4096                     # more than one chunk
    assert _written(tr) == _by_definition(tr)
    write_csv(tr, tmp_path / "t.csv")
    back = read_csv(tmp_path / "t.csv")
    assert back["t_exact"] == tr.t and np.array_equal(back["x1"], tr.x[:, 0]) and np.array_equal(back["t"], tr.tf)


def test_csv_with_denominators_beyond_int64(tmp_path):
    s = load_system(EXAMPLES / "section6.toml")
    tr = simulate(s, section6_input(100, 4), 4, "1/100")
    assert tr.denom > 2 ** 64
    assert _written(tr) == _by_definition(tr)
    buf = io.StringIO(_written(tr))
    path = tmp_path / "t.csv"
    path.write_text(buf.getvalue())
    back = read_csv(path)
    assert back["t_exact"] == tr.t and np.array_equal(back["t"], tr.tf) and np.array_equal(back["x2"], tr.x[:, 1])
    assert np.array_equal(back["jump"], tr.post_jump.astype(bool))


def test_read_csv_reads_each_time_exactly_however_it_is_spelled(tmp_path):
    """t_exact in lowest terms whatever the file holds (2/4, -6/8, a decimal): what Fraction reads, exactly."""
    path = tmp_path / "t.csv"
    path.write_text("t,t_exact,x1,jump\n0.5,2/4,1.5,0\n-0.75,-6/8,-2,1\n3,3,0.1,0\n0.5,0.5,1e-300,0\n\n")
    back = read_csv(path)
    assert back["t_exact"] == [F(1, 2), F(-3, 4), F(3), F(1, 2)]
    assert [(x.numerator, x.denominator) for x in back["t_exact"][:2]] == [(1, 2), (-3, 4)]
    assert back["x1"].tolist() == [1.5, -2.0, 0.1, 1e-300] and back["jump"].tolist() == [False, True, False, False]


def test_exact_time_strings_in_lowest_terms():
    assert exact_time_strings([0, 2, 3, 8], 4) == ["0", "1/2", "3/4", "2"]
    big = 2 ** 70
    assert exact_time_strings([big // 2, 3], big) == ["1/2", f"3/{big}"]
