"""The reference Moreau integrator: exact cases, order, invariants, and Siconos."""
from fractions import Fraction as Fr
from pathlib import Path

import numpy as np
import pytest
from certificates import exact
from hypothesis import given, settings, strategies as st

from workbench.model import mappings as mp
from workbench.errors import StepError
from workbench.simulation import StepFailure, simulate
from workbench.model.mappings import SeparableMap
from workbench.model.signals import constant, piecewise_linear, section6_input, step
from workbench.model.systems import load_system, system_from_arrays

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
# Roundoff allowance for one Moreau step on n <= 4 states: the step is a 4x4 solve, a few
# matrix-vector products and one LCP solve, well under 1000 rounded operations, each with
# relative error eps on quantities of size |x|; residuals are per step (not accumulated).
ROUNDOFF = 1000 * np.finfo(float).eps


def test_example2_diode_jumps_from_0_to_1_at_t_1():
    """Paper Example 2: x' = w, 0 <= z = x + u _|_ w >= 0, u = 0 then -1 at t = 1, x(0) = 0."""
    s = system_from_arrays([[0]], [[1]], [[1]], [[1]], B=[[0]], E=[[1]], form="lcs")
    tr = simulate(s, step(1, -1), 2, "1/10", x0=[0])
    assert len(tr.jumps) == 1 and tr.jumps[0].t == 1
    assert tr.jumps[0].x_pre.tolist() == [0.0] and tr.jumps[0].x_post.tolist() == [1.0]
    t = tr.tf
    assert np.all(tr.x[(t < 1) | ((t == 1) & ~tr.post_jump)] == 0) and np.all(tr.x[t > 1] == 1)


def test_sweeping_in_a_moving_half_line_is_exact():
    """-x' in N(S(t); x), S(t) = {x >= t} (u = -t): x(t) = max(x0, t); implicit Euler is exact here."""
    s = system_from_arrays([[0]], [[1]], [[1]], [[1]], B=[[0]], E=[[1]], form="lcs")
    u = piecewise_linear([0, 10], [0, -10])
    tr = simulate(s, u, 3, "1/8", x0=[Fr(1, 2)])
    expect = np.maximum(0.5, tr.tf)
    assert np.max(np.abs(tr.x[:, 0] - expect)) <= 4 * np.finfo(float).eps * 3


def test_relay_reaches_and_slides_at_zero():
    """x' = -w, w in sign(x), x(0) = 1: x = 1 - t, then sliding on x = 0 with w in (-1, 1)."""
    s = system_from_arrays([[0]], [[1]], [[1]], [[1]], form="lure")
    rho = SeparableMap((mp.sign(),))
    tr = simulate(s, constant([0]), 3, "1/16", x0=[1], rho=rho)
    assert np.max(np.abs(tr.x[:, 0] - np.maximum(1 - tr.tf, 0))) <= 1e-14
    sliding = tr.tf > 1 + 1e-9
    assert np.all(np.abs(tr.p[sliding]) < 1 / 16)                # w = p / h strictly inside (-1, 1)


def _closed_form(t, x0=2.0):
    """-x' - x in N([t, inf); x), x(0) = 2: x = 2 e^-t until 2 e^-t = t, then x = t."""
    from scipy.optimize import brentq
    ts = brentq(lambda s: 2 * np.exp(-s) - s, 0, 2)
    return np.where(t < ts, x0 * np.exp(-t), t)


def test_first_order_convergence_for_theta_1():
    s = system_from_arrays([[-1]], [[1]], [[1]], [[1]], B=[[0]], E=[[1]], form="lcs")
    u = piecewise_linear([0, 10], [0, -10])
    hs = [Fr(1, 2 ** k) for k in range(4, 9)]
    errs = []
    for h in hs:
        tr = simulate(s, u, 2, h, x0=[2])
        errs.append(np.max(np.abs(tr.x[:, 0] - _closed_form(tr.tf))))
    order = np.polyfit(np.log([float(h) for h in hs]), np.log(errs), 1)[0]
    assert 0.9 <= order <= 1.2, (order, errs)


def test_theta_half_is_second_order_on_a_smooth_problem():
    s = system_from_arrays([[-1, 2], [-2, -1]], [[1], [0]], [[1, 0]], [[1, 0]], B=[[1], [0]], form="lcs")
    errs = []
    hs = [Fr(1, 2 ** k) for k in range(3, 7)]
    ref = simulate(s, constant([1]), 1, Fr(1, 2 ** 10), x0=[1, 1], theta=Fr(1, 2)).x[-1]
    for h in hs:
        errs.append(np.max(np.abs(simulate(s, constant([1]), 1, h, x0=[1, 1], theta=Fr(1, 2)).x[-1] - ref)))
    order = np.polyfit(np.log([float(h) for h in hs]), np.log(errs), 1)[0]
    assert order > 1.8, (order, errs)


def test_inadmissible_initial_state_is_projected_and_logged():
    s = load_system(EXAMPLES / "section6.toml")
    tr = simulate(s, section6_input(5, t_end=1), 1, "1/100")
    assert tr.jumps[0].t == 0 and tr.jumps[0].x_post.tolist() == [5.0, 5.0]
    assert tr.post_jump[1] and not tr.post_jump[0]


@st.composite
def passive_lcs_runs(draw):
    from workbench.strategies import observer_problems
    prob = draw(observer_problems(min_dim=2, max_dim=4, max_multipliers=2))
    s = prob.system
    A = np.array(prob.L0, dtype=float) @ s.num("C")        # A - L0 C is the strictly passive part
    sysA = s.num("A") - A
    from workbench.model.systems import system_from_arrays as sfa
    lcs = sfa(sysA.tolist(), s.num("G").tolist(), s.num("H").tolist(), s.num("C").tolist(), form="lcs")
    x0 = np.array([draw(st.integers(-3, 3)) for _ in range(s.n)], dtype=float)
    h = draw(st.sampled_from([Fr(1, 20), Fr(1, 50), Fr(1, 100)]))
    return lcs, np.array(prob.P0, dtype=float), x0, h


@settings(max_examples=20)
@given(passive_lcs_runs())
def test_invariants_on_strictly_passive_lcs(run):
    """Domain (z >= 0), complementarity of the impulses, and the dissipation inequality
    V(x_{k+1}) <= V(x_k) for u = 0 (strict passivity, Section 2.1), to roundoff."""
    s, P, x0, h = run
    tr = simulate(s, constant([0]), 2, h, x0=x0)
    H = s.num("H")
    z = tr.x @ H.T
    scale = 1 + np.max(np.abs(tr.x))
    pre_jump = np.r_[tr.post_jump[1:], False]   # x(t-) rows before a logged jump may be inadmissible
    assert np.all(z[~pre_jump] >= -ROUNDOFF * scale)
    w = -tr.p                                   # LCS multiplier impulse (Lur'e sign flipped)
    assert np.all(w >= -ROUNDOFF * scale) and np.all(np.abs(w * z)[1:] <= ROUNDOFF * scale ** 2)
    V = np.einsum("ij,jk,ik->i", tr.x, P, tr.x)
    assert np.all(np.diff(V) <= ROUNDOFF * np.max(np.abs(P)) * scale ** 2)


def test_dissipation_check_has_teeth():
    """Negative control: with A + A^T not negative definite in any P the storage grows."""
    s = system_from_arrays([[1, 0], [0, 1]], [[1], [0]], [[1, 0]], [[1, 0]], form="lcs")
    tr = simulate(s, constant([0]), 1, "1/50", x0=[1, 1])
    V = np.einsum("ij,ij->i", tr.x, tr.x)
    assert np.any(np.diff(V) > ROUNDOFF * (1 + V[:-1]))


MAPS = [mp.complementarity, mp.sign, lambda: mp.saturation(2, 1), lambda: mp.dead_zone(1, 1),
        lambda: mp.normal_cone_interval(-1, 1), lambda: mp.relay_with_dead_zone(0.5, 1)]


@settings(max_examples=15, deadline=None)
@given(st.data())
def test_fast_engine_is_the_reference_loop(data):
    """The compiled loop (workbench.fastloop) reproduces the reference Python loop to roundoff, plant and
    observer, on every kind of map, with jumps, ramps (piecewise-affine inputs with slopes), E != 0,
    theta in {1/2, 1} and G not parallel to H^T (H = G^T P0 + K0 C with P0 generic: issue 14)."""
    from workbench.strategies import observer_problems, pac_inputs
    prob = data.draw(observer_problems(min_dim=1, max_dim=4, max_multipliers=2))
    s = prob.system
    if data.draw(st.booleans()):
        E = [[data.draw(st.integers(-2, 2))] for _ in range(s.l)]
        rows = [exact.rows_of(getattr(s, k)) for k in "AGHCB"]
        s = system_from_arrays(*rows[:4], B=rows[4], E=E, form="lure")
    make = data.draw(st.sampled_from(MAPS))
    rho = SeparableMap(tuple(make() for _ in range(s.l)))
    u = data.draw(pac_inputs(dim=1, t_end=1, max_pieces=4, jumps=data.draw(st.booleans()), max_amplitude=3))
    theta = data.draw(st.sampled_from([Fr(1, 2), 1]))
    x0 = [data.draw(st.integers(-2, 2)) for _ in range(s.n)]
    kw = dict(x0=x0, rho=rho, observer=(prob.L0, None), xhat0=[0] * s.n, theta=theta)
    ref = simulate(s, u, 1, "1/40", engine="reference", **kw)
    fast = simulate(s, u, 1, "1/40", engine="fast", **kw)
    assert ref.t == fast.t and (ref.post_jump == fast.post_jump).all()
    scale = 1 + np.max(np.abs(ref.x)) + np.max(np.abs(ref.xhat))
    assert np.max(np.abs(ref.x - fast.x)) <= ROUNDOFF * 40 * scale
    assert np.max(np.abs(ref.xhat - fast.xhat)) <= ROUNDOFF * 40 * scale


def test_fast_and_reference_comparison_has_teeth():
    """Negative control: the two loops with theta 1 against 1/2 differ by far more than the allowance."""
    s = system_from_arrays([[-1, 1], [0, -2]], [[1], [0]], [[1, 0]], [[1, 0]], B=[[1], [1]], form="lure")
    u = piecewise_linear([0, 1], [0, 3])
    rho = SeparableMap((mp.complementarity(),))
    ref = simulate(s, u, 1, "1/40", engine="reference", x0=[1, 1], rho=rho)
    fast = simulate(s, u, 1, "1/40", engine="fast", x0=[1, 1], theta=Fr(1, 2), rho=rho)
    assert np.max(np.abs(ref.x - fast.x)) > ROUNDOFF * 40 * (1 + np.max(np.abs(ref.x)))


def test_polyhedral_sweeping_process_stays_in_the_moving_set():
    """(16) with S(t) = {z : M z + N u + F >= 0} (a triangle that moves with u): every state after a
    step or a jump lies in S(t), and the jumps are projections (their normals are in -N(S))."""
    s = load_system(EXAMPLES / "sweeping_polyhedron.toml")
    u = piecewise_linear([0, 1, 2], [0, 1, 0]) + step(Fr(5, 2), 1)
    tr = simulate(s, u, 3, "1/100")
    M = np.array([[1, 0], [0, 1], [-1, -1]], float); N = np.array([[-1], [0], [1]], float); F = np.array([0, 0, 2.])
    pre_jump = np.r_[tr.post_jump[1:], False]
    slack = tr.x @ M.T + tr.u @ N.T + F
    assert np.all(slack[~pre_jump] >= -ROUNDOFF * (1 + np.abs(tr.x).max()))
    assert len(tr.jumps) == 1 and tr.jumps[0].t == Fr(5, 2)
    j = tr.jumps[0]
    from scipy.optimize import nnls
    d = j.x_post - j.x_pre            # x+ - x- = G M^T mu, mu >= 0, supported on the constraints active at x+
    s_post = M @ j.x_post + N @ np.array([float(v) for v in u.right(j.t)]) + F
    active = np.abs(s_post) <= ROUNDOFF * 10
    mu, resid = nnls(M[active].T, d)
    assert active.any() and resid <= ROUNDOFF * 10


def test_compiled_loop_uses_the_reference_tolerance():
    """numba needs its own module constant: it must stay the reference loop's SOLVER_TOL."""
    from workbench.simulation import fastloop, stepsolver as integrate
    assert fastloop.SOLVER_TOL == integrate.SOLVER_TOL
    assert fastloop.JUMP_WITH_D == StepFailure.JUMP_WITH_D


@settings(max_examples=10, deadline=None)
@given(st.data())
def test_fast_engine_is_the_reference_loop_with_feedthrough_D(data):
    """Remark 5's systems (D != 0 in (41), observer (42), and the observer that ignores D): the compiled loop
    gives the reference trajectory to roundoff (its one-step matrix H W G + D / h comes from the same step
    tables)."""
    from theorems import remark5
    inst = data.draw(remark5.instances(negative=data.draw(st.booleans())))
    assert inst.system.D is not None
    kw = dict(theta=inst.theta, x0=inst.x0, xhat0=inst.xhat0, rho=inst.rho, observer=inst.used_gains,
              observer_rho=inst.observer_rho, y_at_jumps=inst.y_at_jumps, observer_uses_D=inst.observer_uses_D)
    ref = simulate(inst.system, inst.u, inst.t_end, inst.h, engine="reference", **kw)
    fast = simulate(inst.system, inst.u, inst.t_end, inst.h, engine="fast", **kw)
    assert ref.t == fast.t and (ref.post_jump == fast.post_jump).all()
    steps = len(ref.t)
    scale = 1 + np.max(np.abs(ref.x)) + np.max(np.abs(ref.xhat))
    assert np.max(np.abs(ref.x - fast.x)) <= ROUNDOFF * steps * scale
    assert np.max(np.abs(ref.xhat - fast.xhat)) <= ROUNDOFF * steps * scale


@pytest.mark.parametrize("engine", ["reference", "fast"])
def test_a_state_jump_with_D_is_refused_by_both_loops(engine):
    """With D != 0 a jump is outside (41)'s framework (Remark 5): u stepping to -5 makes z = x + u < 0
    inadmissible for the complementarity map, and both loops stop with Remark 5 in the message; the step
    to +5 stays admissible and runs (the control that the refusal is about the jump)."""
    s = system_from_arrays([[-1]], [[1]], [[1]], [[1]], B=[[0]], E=[[1]], D=[["1"]], form="lure")
    rho = SeparableMap((mp.complementarity(),))
    assert simulate(s, step("1/2", 5), 1, "1/10", engine=engine, x0=[0], rho=rho).jumps == []
    with pytest.raises(StepError, match=r"D != 0 in \(41\).*Remark 5"):
        simulate(s, step("1/2", -5), 1, "1/10", engine=engine, x0=[0], rho=rho)
