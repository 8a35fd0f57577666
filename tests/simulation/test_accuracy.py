"""Accuracy of both integration loops against the exact event-driven reference (workbench.oracle), the
oracle itself against closed forms, and the scheme check (theorems.scheme) on what both loops produce.

The three cases of the audit's kind (all with exact references): an LCS that makes contact, slides on z = 0 and
releases; a relay with a sliding mode and its exit (the equivalent control reaches the relay's amplitude); and
an input-forced jump along G with G not parallel to H^T (the projection is in the metric P with G^T P = H, not
Euclidean).  Errors are max over the rows of |x_h - x| at h = 1e-2, 1e-3, 1e-4; the order is
log10(e(1e-2) / e(1e-4)) / 2, required >= 0.9 (first order: 1).  The error ceilings at h = 1e-3 are the
audit's figures for its cases (3.19e-3, 6.37e-3, 2.49e-3); these cases are ours, and the errors measured here
are far below them (the run prints them)."""
from fractions import Fraction as F
from math import exp, sqrt

import numpy as np
import pytest

from workbench import load_system, simulate, system_from_arrays
from workbench.model.mappings import SeparableMap, sign
from workbench.model.signals import Piece, PiecewiseAffine, section6_input
from workbench.oracle import exact_trajectory, lure_data, observer_data
from theorems.scheme import scheme_check

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def contact_slide_release():
    s = system_from_arrays([["-0.1", 1], [-1, "-0.1"]], [[1], [0]], [[1, 0]], [[1, 0]], B=[[0], [1]], form="lcs")
    u = PiecewiseAffine([Piece(F(0), (F(-1, 2),), (F(0),)), Piece(F(4), (F(1),), (F(0),))])
    return s, u, 10, [1, 0], None


def relay_slide_exit():
    s = system_from_arrays([[0, 0], [1, -1]], [[1], [0]], [[1, 0]], [[1, 0]], B=[[1], [0]], form="lure")
    u = PiecewiseAffine([Piece(F(0), (F(0),), (F(1, 2),))])          # u = t / 2: w_eq = u reaches 1 at t = 2
    return s, u, 4, [F(1, 2), 0], SeparableMap((sign(1.0),))


def forced_jump_non_euclidean():
    # G = (1, 1)^T, H = (1, 0): G^T P = H with P = [[1 + a, -a], [-a, a]], a > 0; E = 1 and u jumps to -2 at t = 1
    s = system_from_arrays([[-1, "0.5"], [0, "-0.5"]], [[1], [1]], [[1, 0]], [[1, 0]], B=[[0], [1]], E=[[1]],
                           form="lcs")
    u = PiecewiseAffine([Piece(F(0), (F(0),), (F(0),)), Piece(F(1), (F(-2),), (F(0),)),
                         Piece(F(3), (F(1),), (F(0),))])
    return s, u, 5, [1, 0], None


CASES = {"contact-slide-release": (contact_slide_release, 3.19e-3),
         "relay-slide-exit": (relay_slide_exit, 6.37e-3),
         "forced-jump-G-not-parallel-to-H^T": (forced_jump_non_euclidean, 2.49e-3)}


def _errors(make, engine):
    s, u, T, x0, rho = make()
    ex = exact_trajectory(lure_data(s, rho), u, T, x0)
    out = {}
    for h in (F(1, 100), F(1, 1000), F(1, 10000)):
        tr = simulate(s, u, T, h, x0=x0, rho=rho, engine=engine)
        out[h] = float(np.max(np.abs(tr.x - ex.on_rows(tr))))
        if h == F(1, 1000):
            sc = scheme_check(tr, lure_data(s, rho), u, 1)
            assert sc.holds, sc.detail()
    return out, ex


@pytest.mark.parametrize("engine", ["fast", "reference"])
@pytest.mark.parametrize("name", list(CASES))
def test_first_order_against_the_exact_reference(name, engine, capsys):
    make, ceiling = CASES[name]
    if engine == "reference":        # the Python loop at h = 1e-4 is slow; its two coarser errors suffice
        s, u, T, x0, rho = make()
        ex = exact_trajectory(lure_data(s, rho), u, T, x0)
        e = {h: float(np.max(np.abs((tr := simulate(s, u, T, h, x0=x0, rho=rho, engine="reference")).x
                                    - ex.on_rows(tr)))) for h in (F(1, 100), F(1, 1000))}
        order = np.log10(e[F(1, 100)] / e[F(1, 1000)])
    else:
        e, _ = _errors(make, engine)
        order = np.log10(e[F(1, 100)] / e[F(1, 10000)]) / 2
    with capsys.disabled():
        print(f"\n  {name} ({engine}): " + ", ".join(f"h={h}: {v:.3e}" for h, v in e.items()) + f"; order {order:.3f}")
    assert e[F(1, 1000)] <= ceiling and order >= 0.9


def test_the_oracle_against_closed_forms():
    """Relay: x = 1/2 - t + t^2/4 reaches 0 at 2 - sqrt 2, slides while |u| = t/2 <= 1, leaves at t = 2, then
    x' = t/2 - 1 gives x(4) = 1.  Forced jump: x(1-) = (e^-1, 0), x(1+) = x(1-) + (2 - e^-1)(1, 1)."""
    s, u, T, x0, rho = relay_slide_exit()
    ex = exact_trajectory(lure_data(s, rho), u, T, x0)
    times = [float(t) for t, _ in ex.events]
    assert abs(times[0] - (2 - sqrt(2))) < 1e-12 and abs(times[1] - 2) < 1e-12
    assert abs(ex.state(F(4))[0] - 1) < 1e-12 and abs(ex.state(F(1))[0]) < 1e-12
    s, u, T, x0, _ = forced_jump_non_euclidean()
    ex = exact_trajectory(lure_data(s), u, T, x0)
    (tj, xm, xp), = ex.jumps
    assert tj == 1 and np.allclose(xm, [exp(-1), 0], atol=1e-13)
    assert np.allclose(xp, xm + (2 - exp(-1)) * np.ones(2), atol=1e-13)


def test_negative_control_the_accuracy_test_sees_a_wrong_projection(monkeypatch):
    """Teeth: a Euclidean projection at jumps (along H^T instead of G) leaves an O(1) error that does not
    shrink with h, and the scheme check names the jump."""
    import workbench.simulation.stepper as stp
    s, u, T, x0, _ = forced_jump_non_euclidean()
    ex = exact_trajectory(lure_data(s), u, T, x0)
    orig = stp.Stepper.jump

    def euclidean(self, x_minus, v_plus):
        xp, p = orig(self, x_minus, v_plus)
        if not np.any(p):
            return xp, p
        H = self.part.H
        z = H @ x_minus + self.part.E @ v_plus + self.part.F
        lam = np.linalg.solve(H @ H.T, -np.minimum(z, 0))
        return x_minus + H.T @ lam, p

    monkeypatch.setattr(stp.Stepper, "jump", euclidean)
    errs = []
    for h in (F(1, 100), F(1, 1000)):
        tr = simulate(s, u, T, h, x0=x0, engine="reference")
        errs.append(float(np.max(np.abs(tr.x - ex.on_rows(tr)))))
    assert errs[1] > 0.5 * errs[0] > 0.1
    assert not scheme_check(tr, lure_data(s), u, 1).holds


def test_section6_within_1_5e_3_of_the_exact_solution():
    """The paper's example, plant and observer, h = 1e-3: max |(x, x_hat) - exact| / max |exact| <= 1.5e-3 (the
    exact step average of B u; with B u read at t_{k+1}- the error was 7.2e-3)."""
    s = load_system(EXAMPLES / "section6.toml")
    L, K = [[F(1, 10)], [F(1, 10)]], [[0]]
    u = section6_input(100, 15)
    ex = exact_trajectory(observer_data(s, L, K), u, 15, [10, 0, 0, 0])
    tr = simulate(s, u, 15, F(1, 1000), observer=(L, K))
    rows = ex.on_rows(tr)
    rel = float(np.max(np.abs(np.hstack([tr.x, tr.xhat]) - rows)) / np.max(np.abs(rows)))
    assert rel <= 1.5e-3, rel
    assert scheme_check(tr, observer_data(s, L, K), u, 1).holds


def _observer_across_a_jump(engine, h, y_at_jumps="post"):
    """The forced-jump plant with an extended observer (K != 0, so the observer's jump reads y(t+))."""
    s, u, T, x0, _ = forced_jump_non_euclidean()
    L, K = [[1], [F(1, 2)]], [[F(1, 2)]]
    xh0 = [F(1, 2), F(1, 4)]
    ex = exact_trajectory(observer_data(s, L, K), u, T, list(x0) + xh0)
    tr = simulate(s, u, T, h, x0=x0, observer=(L, K), xhat0=xh0, engine=engine, y_at_jumps=y_at_jumps)
    return float(np.max(np.abs(np.hstack([tr.x, tr.xhat]) - ex.on_rows(tr)))), tr, ex


@pytest.mark.parametrize("engine", ["fast", "reference"])
def test_the_observer_across_a_plant_jump(engine):
    """Plant and observer jump together at t = 1; the observer's constraint (H - K C) x_hat + E u + K y holds
    with the plant's output after its jump, y(t+) = C x(t+) (the joint projection of the stacked system, which
    the exact reference computes).  First order, and the jump rows agree with the exact jump to O(h)."""
    e2, _, _ = _observer_across_a_jump(engine, F(1, 100))
    e3, tr, ex = _observer_across_a_jump(engine, F(1, 1000))
    assert e3 <= 2e-3 and np.log10(e2 / e3) >= 0.9, (e2, e3)
    assert len(tr.jumps) == 1 and tr.jumps[0].xhat_post is not None


def test_negative_control_the_observer_reading_y_before_the_jump_is_seen():
    """Teeth: the observer's jump with y(t-) instead of y(t+) leaves an O(1) error that does not shrink."""
    e2, _, _ = _observer_across_a_jump("fast", F(1, 100), y_at_jumps="pre")
    e3, _, _ = _observer_across_a_jump("fast", F(1, 1000), y_at_jumps="pre")
    assert e3 > 0.5 * e2 > 1e-2, (e2, e3)


def test_the_piece_systems_lu_solves_like_lapack():
    """stepsolver's own LU with partial pivoting (scipy no longer loaded for it): on random systems of the
    sizes the enumeration meets (m <= 16, condition below 1e4) the solution agrees with LAPACK's to 1e-9
    relative (the forward error bound cond * m * eps is below 4e-11), and its U diagonal is LAPACK's
    (the pivot test reads it)."""
    import scipy.linalg

    from workbench.simulation import stepsolver
    rng = np.random.default_rng(7)
    for m in (1, 2, 3, 5, 8, 16):
        for _ in range(20):
            S = rng.normal(size=(m, m)) + 3 * np.eye(m)
            if np.linalg.cond(S) > 1e4:
                continue
            r = rng.normal(size=m)
            lu, order = stepsolver._lu(S)
            p = stepsolver._lu_solve(lu, order, r)
            ref_lu, _ = scipy.linalg.lu_factor(S)
            assert np.allclose(p, np.linalg.solve(S, r), rtol=1e-9, atol=1e-12)
            assert np.allclose(np.abs(np.diag(lu)), np.abs(np.diag(ref_lu)), rtol=1e-9)


def test_a_sine_input_against_the_exact_reference():
    """A sine-forced LCS that makes and breaks contact: both loops converge to the oracle's closed form (the
    oracle integrates the sine as an exosystem, workbench.oracle.reading) at first order, and every row satisfies
    the documented scheme with the trapezoid step average as the harness reads the input itself."""
    from workbench.model.signals import SineInput

    s = system_from_arrays([["-0.1", 1], [-1, "-0.1"]], [[1], [0]], [[1, 0]], [[1, 0]], B=[[0], [1]], E=[[1]],
                           form="lcs")
    u = SineInput([(F(3, 2), F(2), F(1, 3))])
    ex = exact_trajectory(lure_data(s), u, 6, [1, 0])
    assert len(ex.events) >= 2                                  # contact made and broken
    for engine in ("fast", "reference"):
        e = {}
        for h in (F(1, 100), F(1, 1000)):
            tr = simulate(s, u, 6, h, x0=[1, 0], engine=engine)
            e[h] = float(np.max(np.abs(tr.x - ex.on_rows(tr))))
            sc = scheme_check(tr, lure_data(s), u, 1)
            assert sc.holds, (engine, h, sc.detail())
        assert np.log10(e[F(1, 100)] / e[F(1, 1000)]) >= 0.9, (engine, e)
