"""Section 6, the data: the paper's certificate checked by the kernel and copied, the plant and basic
observer simulated (trajectory.csv), a run at 10 h for the convergence check, the Siconos cross-check
(siconos.csv), and what the figures and claims need to know (data.json).

    python -m paper_repro.data OUT [--h 1/1000] [--t-end 15] [--theta 1] [--N 100]
"""
from __future__ import annotations

import bisect
import json
import shutil
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np

from certificates import read_certificate, verify_certificate
from workbench.shipped import example_path

__all__ = ["make", "SYSTEM_FILE", "PAPER_CERTIFICATE", "siconos_crosscheck"]

SYSTEM_FILE = example_path("section6.toml")
PAPER_CERTIFICATE = example_path("section6.paper-witness.cert.json")


def make(out, *, h="1/1000", t_end=15, theta=1, N=100, compare=True, progress=None) -> dict:
    """Make the data files of the reproduction in ``out``; returns the contents of data.json.

    Parameters
    ----------
    out : str or pathlib.Path
        The output folder (created).
    h, t_end, theta : rational
        Step, horizon and theta of the Moreau scheme.
    N : int
        The number of sawtooth pieces of the paper's input (100 in the paper).
    compare : bool
        Also simulate at 10 h (the convergence check).
    progress : callable, optional
        Called with a message before each long step.

    Returns
    -------
    dict
        What data.json holds.

    Raises
    ------
    RuntimeError
        If the kernel does not verify the paper's certificate (nothing is simulated then).
    """
    from workbench import load_system
    from workbench.simulation import simulate
    from workbench.model.signals import section6_input

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    h, t_end, theta = Fraction(h), Fraction(t_end), Fraction(theta)
    verdict = verify_certificate(read_certificate(PAPER_CERTIFICATE))
    if not verdict.holds:
        raise RuntimeError("the paper's certificate does not verify: " + "; ".join(c.name for c in verdict.failed))
    shutil.copyfile(PAPER_CERTIFICATE, out / "certificate.json")
    system = load_system(SYSTEM_FILE)
    cert = read_certificate(PAPER_CERTIFICATE)
    L = [[Fraction(x) for x in r] for r in cert["witness"]["L"]]
    u = section6_input(N, t_end=t_end)
    if progress:
        progress(f"simulating h = {h}, T = {t_end}, theta = {theta}")
    traj = simulate(system, u, t_end, h, theta=theta, observer=(L, None))
    traj.to_csv(out / "trajectory.csv")
    data = {"h": str(h), "t_end": str(t_end), "theta": str(theta), "N": N, "rows": len(traj.t),
            "steps": int(np.sum(~traj.post_jump)) - 1, "one_step_residual": traj.residual,
            "breakpoints": {"total": len(u.breakpoints(t_end)), "below_double_precision": traj.breakpoints_below_double},
            "x0": [float(v) for v in system.x0], "H": system.num("H").tolist()}
    if compare:
        if progress:
            progress(f"simulating h = {10 * h} for the convergence check")
        coarse = simulate(system, u, t_end, 10 * h, theta=theta, observer=(L, None))
        data["convergence"] = _difference(traj, coarse)
    sic = siconos_crosscheck(h, t_end, theta, N, traj, progress=progress)
    data["siconos"] = {k: v for k, v in sic.items() if k not in ("t", "diff", "rel")}
    if sic.get("available"):
        np.savetxt(out / "siconos.csv", np.column_stack([sic["t"], sic["diff"], sic["rel"]]), delimiter=",",
                   header="t,max_abs_difference,relative_difference", comments="")
    (out / "data.json").write_text(json.dumps(data, indent=2) + "\n")
    return data


def _difference(fine, coarse) -> dict:
    """max |x_fine - x_coarse| over the coarse grid's (exact) times, pre-jump rows."""
    i, j = _matched_rows(coarse, fine)
    e_fine, e_coarse = fine.e, coarse.e          # Trajectory.e is x - x_hat, computed on each reading
    d = np.max(np.abs(fine.x[j] - coarse.x[i]), axis=1) if len(i) else np.zeros(0)
    rel = d / np.maximum(1.0, np.max(np.abs(fine.x[j]), axis=1)) if len(i) else d
    de = np.max(np.abs(e_fine[j] - e_coarse[i]), axis=1) if len(i) else d
    top = lambda a: float(np.max(a)) if len(a) else 0.0
    return {"h_fine": fine.h, "h_coarse": coarse.h, "max_state_difference": top(d),
            "max_relative_state_difference": top(rel), "max_error_difference": top(de)}


def _multiples(traj, h: Fraction) -> np.ndarray:
    """Per row, the integer k with t = k h exactly, or -1 where t is no multiple of h.

    The compiled loop records each row's multiple of its own step (``grid_k``; -1 where it does not know: the
    input's breakpoints, and every row of the Python reference loop); a multiple of that step is one of h when
    the step is an integer multiple of h, so only the rows it does not know cost a Fraction.
    """
    k = np.full(len(traj.t_int), -1, np.int64)
    known = np.zeros(len(k), bool)
    if traj.grid_k is not None and traj.grid_h is not None and (traj.grid_h / h).denominator == 1:
        known = traj.grid_k >= 0
        k[known] = traj.grid_k[known] * int(traj.grid_h / h)
    for i in np.flatnonzero(~known).tolist():
        q = Fraction(traj.t_int[i], traj.denom) / h
        if q.denominator == 1:
            k[i] = int(q)
    return k


def _matched_rows(a, b) -> tuple[np.ndarray, np.ndarray]:
    """(i, j): the rows i of trajectory ``a`` that ``b`` has at the same exact time with the same jump flag,
    and j, the last such row of ``b``.

    Exact without a Fraction per row: rows at multiples k of b's step are matched by the integer key
    2 k + post (:func:`_multiples`), the few others (the input's breakpoints) by their exact times.
    """
    h = b.grid_h
    post_a, post_b = a.post_jump.astype(np.int64), b.post_jump.astype(np.int64)
    ka, kb = _multiples(a, h), _multiples(b, h)
    on_b = np.flatnonzero(kb >= 0)
    keys_b = 2 * kb[on_b] + post_b[on_b]          # nondecreasing: rows are sorted by time, pre before post
    on_a = np.flatnonzero(ka >= 0)
    keys_a = 2 * ka[on_a] + post_a[on_a]
    pos = np.searchsorted(keys_b, keys_a, side="right") - 1
    hit = (pos >= 0) & (keys_b[np.maximum(pos, 0)] == keys_a)
    pairs = dict(zip(on_a[hit].tolist(), on_b[pos[hit]].tolist()))
    for i in np.flatnonzero(ka < 0).tolist():         # at no multiple of h: b holds such a time only off its grid
        t = Fraction(a.t_int[i], a.denom) * b.denom
        if t.denominator != 1:
            continue
        lo, hi = bisect.bisect_left(b.t_int, int(t)), bisect.bisect_right(b.t_int, int(t))
        same = [r for r in range(lo, hi) if post_b[r] == post_a[i]]
        if same:
            pairs[i] = same[-1]
    i = np.array(sorted(pairs), dtype=np.int64)
    return i, np.array([pairs[r] for r in i.tolist()], dtype=np.int64)


def siconos_crosscheck(h, t_end, theta, N, traj, progress=None) -> dict:
    """The same plant and observer through Siconos (Debian python3-siconos, /usr/bin/python3), compared with
    our rows at the exact times k h (our post-jump row at a jump time: Siconos's state already holds the jump).

    Parameters
    ----------
    h, t_end, theta : rational
        Step, horizon, theta.
    N : int
        Pieces of the sawtooth input.
    traj : workbench.simulation.Trajectory
        Our trajectory.
    progress : callable, optional
        Called with a message.

    Returns
    -------
    dict
        ``available`` and, when it is, the compared times, absolute and relative differences and their maxima.
    """
    from workbench.crosscheck import siconos_bridge

    if not siconos_bridge.available():
        return {"available": False, "why": siconos_bridge.why_unavailable()}
    if progress:
        progress("cross-checking with Siconos")
    res = siconos_bridge.run_section6(h, t_end, theta, N)
    if not res.get("available"):
        return res
    xs = np.asarray(res["x"])
    # compare at the uniform grid times k h (Siconos' grid).  At a jump time Siconos's state already
    # contains the jump (it uses u(t_k) = u(t_k+) in the step ending at t_k), so it is compared
    # with our post-jump row: the last row we hold at that time.
    # At t = 0 Siconos holds the unprojected x(0), our first row.  Rows are matched by exact time:
    # Siconos's row k is t = k h.
    # Rows are matched through their multiples k of h (exact, see _multiples): our row at k h is the last one
    # at that multiple, except at k = 0 (the first).
    k_rows = _multiples(traj, Fraction(h))
    on = np.flatnonzero(k_rows >= 0)
    ks = k_rows[on]
    last = np.flatnonzero(np.append(ks[1:] != ks[:-1], True))    # the last row of each multiple
    ours = dict(zip(ks[last].tolist(), on[last].tolist()))
    ours[0] = 0
    k_sic = [k for k in range(len(xs)) if k in ours]
    rows = np.array([ours[k] for k in k_sic], dtype=np.int64)
    sx = xs[k_sic, :2] if k_sic else np.zeros((0, 2))
    d = np.max(np.abs(traj.x[rows] - sx), axis=1) if k_sic else np.zeros(0)
    diffs = d.tolist()
    rels = (d / np.maximum(1.0, np.max(np.abs(sx), axis=1))).tolist() if k_sic else []
    tt = traj.tf[rows].tolist()                  # the correctly rounded k h, as float(k * h) gives
    return {"available": True, "t": tt, "diff": np.array(diffs), "rel": np.array(rels),
            "max_difference": float(max(diffs)) if diffs else None,
            "max_relative_difference": float(max(rels)) if rels else None,
            "compared_points": len(diffs), "seconds": res.get("seconds")}


if __name__ == "__main__":
    import argparse
    ap = argparse.ArgumentParser(description="Section 6 reproduction: make the data")
    ap.add_argument("out")
    ap.add_argument("--h", default="1/1000")
    ap.add_argument("--t-end", default="15")
    ap.add_argument("--theta", default="1")
    ap.add_argument("--N", type=int, default=100)
    a = ap.parse_args()
    make(a.out, h=a.h, t_end=a.t_end, theta=a.theta, N=a.N)
    sys.exit(0)
