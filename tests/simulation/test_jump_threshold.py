"""A jump the integrator used to drop, found by the 10,000-example theorem5 campaign at seed 3 (FINDINGS 24; the
files in data/missed_jump are the counterexample it wrote).  On an unstable plant x1 reaches 1.5e6 while x2 slides
on z2 = 11 x2 + 3 u = 0 at 0.27; at t = 100663295/67108864 the input jumps by 3e-8 and x2 must jump by 8e-9.
The jump's move was compared with JUMP_TOL (1 + max |x|) = 1.5e-6 and treated as roundoff, which left z2(t+) =
-8.9e-8, far outside the roundoff of its terms (about 7e-12).  The move is now compared per component."""
import json
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest

from theorems.scheme import scheme_check
from workbench import load_system, simulate
from workbench.model.signals import parse_input_spec
from workbench.oracle import observer_data

pytestmark = pytest.mark.theorem5

DATA = Path(__file__).resolve().parent / "data" / "missed_jump"
T_JUMP = F(100663295, 67108864)


def _run(engine="fast"):
    s = load_system(DATA / "system.toml")
    witness = json.loads((DATA / "observer.cert.json").read_text())["witness"]
    L, K = ([[F(v) for v in row] for row in witness[k]] for k in ("L", "K"))
    u = parse_input_spec(str(DATA / "input.toml"), t_end=2, dim=1)
    return s, u, L, K, simulate(s, u, 2, F(1, 500), theta=1, observer=(L, K), engine=engine)


@pytest.mark.parametrize("engine", ["fast", "reference"])
def test_the_small_jump_beside_a_large_state_is_made(engine):
    s, u, L, K, tr = _run(engine)
    rows = [i for i, t in enumerate(tr.t) if t == T_JUMP]
    assert len(rows) == 2 and tr.post_jump[rows[1]], rows              # the pre- and the post-jump row
    k = rows[1]
    assert abs(tr.x[k - 1, 0]) > 1e6 and 0 < tr.x[k, 1] - tr.x[k - 1, 1] < 1e-7
    assert 11 * tr.x[k, 1] + 3 * -1 >= -1e-11                           # z2(t+) admissible to roundoff
    assert scheme_check(tr, observer_data(s, L, K), u, 1).holds


def test_without_the_jump_row_the_check_reports_the_missing_jump():
    """Negative control of the harness on the same run: the post-jump row deleted (as the old rule left it)."""
    s, u, L, K, tr = _run()
    k = [i for i, t in enumerate(tr.t) if t == T_JUMP][1]
    keep = np.ones(len(tr.t), bool)
    keep[k] = False
    for name in ("x", "xhat", "p", "phat", "post_jump"):
        setattr(tr, name, getattr(tr, name)[keep])
    tr.t_int = [t for t, kept in zip(tr.t_int, keep) if kept]
    sc = scheme_check(tr, observer_data(s, L, K), u, 1)
    assert not sc.holds and sc.missing_jumps == [T_JUMP], sc.detail()
