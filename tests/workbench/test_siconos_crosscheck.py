"""Cross-check with Siconos 4.4 (Debian python3-siconos, run by /usr/bin/python3).

On random strictly passive LCS with continuous (AC) inputs from admissible states, Siconos's
EulerMoreauOSI, given the input's step average in b = B u(t_k + h/2) (our scheme's; Siconos's own
convention is B u(t_{k+1})), and our integrator run the same scheme on the same grid (input breakpoints on
multiples of h), so they must agree to roundoff.

On Section 6 they differ at O(h), as they should: Siconos (i) does not project the
inadmissible initial state H x(0) = -10 < 0 but absorbs the jump into the first step,
(ii) absorbs every input jump into the step that contains it instead of projecting at the
breakpoint, and (iii) evaluates u at the right end of each step, so the 100 breakpoints that
accumulate at t = 3 are sampled on the uniform grid instead of visited exactly.  Each of these
moves the trajectory by O(h) and the unstable plant (eigenvalue ~0.27) amplifies the offset by
up to e^(0.27 * 15) ~ 60 by t = 15, so the check is that the difference shrinks with h.
At a jump time Siconos's state already holds the jump, so it is compared with our post-jump
row (comparing with the pre-jump row shows an O(1) artifact of about 1.95 at t = 1 for every h).
Measured here (2026-12-15, with the input's exact step average in our scheme, issue 14): 0.723 at
h = 1e-3, 0.198 at h = 1e-4, a factor 3.6 per decade (observed order ~0.56: the breakpoints near t = 3 that
fall inside one Siconos step cost it more).  Before the step average (B u at t_{k+1}-, Siconos's own
choice) the figures were 3.84 and 0.575.
"""
from fractions import Fraction as Fr

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from workbench.crosscheck import siconos_bridge
from workbench.simulation import simulate
from workbench.model.signals import piecewise_linear
from workbench.model.systems import system_from_arrays

pytestmark = pytest.mark.skipif(
    not siconos_bridge.available(),
    reason="Siconos cross-check needs Debian's python3-siconos importable by /usr/bin/python3 "
           f"(.ci/run installs it with apt when it can): {siconos_bridge.why_unavailable()}")
ROUNDOFF = 1000 * np.finfo(float).eps   # per step, on |x|; accumulated over <= 400 steps below


@st.composite
def passive_lcs(draw):
    n = draw(st.integers(2, 4))
    l_dim = draw(st.integers(1, min(2, n)))
    ints = lambda r, c, lo=-3, hi=3: np.array([[draw(st.integers(lo, hi)) for _ in range(c)] for _ in range(r)], float)
    M = ints(n, n); P = M @ M.T + 2 * np.eye(n)
    Qm = ints(n, n); Q = Qm @ Qm.T + np.eye(n)
    S = ints(n, n); S = S - S.T
    A = np.linalg.solve(P, -Q / 2 + S)
    G = ints(n, l_dim, -2, 2); G[:l_dim, :l_dim] = np.eye(l_dim)
    H = G.T @ P
    B = ints(n, 1, -2, 2)
    E = ints(l_dim, 1, -2, 2)
    E[0, 0] = draw(st.sampled_from([1, 2, 3]))
    s = system_from_arrays(A.tolist(), G.tolist(), H.tolist(), [[1] + [0] * (n - 1)], B=B.tolist(),
                           E=E.tolist(), F=[1] * l_dim, form="lcs")
    k1 = draw(st.integers(10, 100))
    u = piecewise_linear([0, Fr(k1, 100), 2], [0, draw(st.integers(-4, -1)), draw(st.integers(-2, 2))])
    return s, u


@settings(max_examples=10, deadline=None)
@given(passive_lcs())
def test_same_scheme_same_trajectory_on_ac_inputs(case):
    s, u = case
    h = Fr(1, 100)
    ours = simulate(s, u, 2, h, x0=[0] * s.n)
    res = siconos_bridge.run_lcs(s.num("A"), s.num("B"), s.num("G"), s.num("H"), s.num("E"), s.num("F"),
                                 [0] * s.n, u, h=h, t_end=2, input_average=True)
    assert res.get("available"), res
    theirs = np.array(res["x"])
    mine = ours.x[~ours.post_jump]
    assert mine.shape == theirs.shape
    scale = 1 + np.max(np.abs(theirs))
    assert np.max(np.abs(mine - theirs)) <= ROUNDOFF * 200 * scale


def test_section6_difference_is_order_h_and_shrinks():
    from paper_repro.section6 import siconos_crosscheck
    from workbench.model.signals import section6_input
    from workbench.model.systems import load_system
    from pathlib import Path
    s = load_system(Path(__file__).resolve().parents[2] / "examples" / "section6.toml")
    diffs = {}
    for h in (Fr(1, 1000), Fr(1, 10000)):
        tr = simulate(s, section6_input(100, t_end=15), 15, h, observer=([[Fr(1, 10)], [Fr(1, 10)]], None))
        diffs[h] = siconos_crosscheck(h, 15, 1, 100, tr)["max_difference"]
    print("Section 6, max |x - x_siconos|:", {str(k): v for k, v in diffs.items()})
    assert diffs[Fr(1, 10000)] < diffs[Fr(1, 1000)] / 3      # order > log10(3) ~ 0.48 in h
