"""Section 6, the data: the paper's certificate checked by the kernel and copied, the plant and basic
observer simulated (trajectory.csv), a run at 10 h for the convergence check, the Siconos cross-check
(siconos.csv), and what the figures and claims need to know (data.json).

    python -m paper_repro.data OUT [--h 1/1000] [--t-end 15] [--theta 1] [--N 100]
"""
from __future__ import annotations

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
    idx = {}
    for i, (t, post) in enumerate(zip(fine.t, fine.post_jump)):
        idx[(t, bool(post))] = i
    dx, de, rel = 0.0, 0.0, 0.0
    e_fine, e_coarse = fine.e, coarse.e          # Trajectory.e is x - x_hat, computed on each reading
    for i, (t, post) in enumerate(zip(coarse.t, coarse.post_jump)):
        j = idx.get((t, bool(post)))
        if j is None:
            continue
        d = float(np.max(np.abs(fine.x[j] - coarse.x[i])))
        dx = max(dx, d)
        rel = max(rel, d / max(1.0, float(np.max(np.abs(fine.x[j])))))
        de = max(de, float(np.max(np.abs(e_fine[j] - e_coarse[i]))))
    return {"h_fine": fine.h, "h_coarse": coarse.h, "max_state_difference": dx,
            "max_relative_state_difference": rel, "max_error_difference": de}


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
    ours = {t: traj.x[i] for i, t in enumerate(traj.t)}
    ours[Fraction(0)] = traj.x[0]
    diffs, rels, tt = [], [], []
    for k, x in enumerate(xs):
        t = k * Fraction(h)
        if t in ours:
            d = float(np.max(np.abs(ours[t] - x[:2])))
            diffs.append(d)
            rels.append(d / max(1.0, float(np.max(np.abs(x[:2])))))
            tt.append(float(t))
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
