"""Reproduction of the paper's Section 6: the LCS observed by the basic observer, Figures 4 and 5.

Data (paper, Section 6): A = [[0.1, 0.1], [0.3, 0.1]], G = (-1, 1)^T, B = (1, 2)^T, H = (-1, 1),
C = (2, 2), E = 1, F = 0, L = (0.1, 0.1)^T, P = I, x(0) = (10, 0), x_hat(0) = (0, 0), the input u
with N = 100.  Simulated with the reference Moreau integrator (theta = 1 by default).

What the paper does not say, and this reproduction reports:
* H x(0) = -10 < 0, so x(0) is not in S(0) = {x : H x + E u(0) + F >= 0}: the hypothesis
  "H x(0) in S(0)" of Lemma 4 / Theorem 5 fails at t = 0.  The integrator projects the state
  (x(0+) = (5, 5), the jump along G of (10)-(11)) and logs the jump; the bound (50) is checked
  from e(0+) (where Theorem 5 applies) and reported from e(0-) too.
* Near t = 3 the input's breakpoints 3 - 2^-n (n <= N = 100) are closer than double precision
  can resolve (for n >~ 52 they all round to 3.0); the grid visits them as exact fractions.
* The bound is tight for this example: A - L C = -0.1 I + 0.1 J is a damped rotation with
  (A - LC) + (A - LC)^T = -0.2 I, so away from active constraints ||e(t)|| decays at exactly the
  certified rate 1/10.  The implicit scheme decays by 1/(1 + h mu) per step, slightly slower than
  exp(-mu h): the continuous-time ratio exceeds 1 by about exp(mu^2 h t / 2) - 1 (7.5e-5 at
  h = 1e-3, t = 15), which vanishes as h -> 0.  The discrete bound holds to roundoff.
"""
from __future__ import annotations

import json
import math
import shutil
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from certificates import read_certificate, verify_certificate

__all__ = ["run", "figure4", "figure5", "discrete_bound_check", "PAPER_CERTIFICATE", "SYSTEM_FILE"]

ROOT = Path(__file__).resolve().parents[1]
SYSTEM_FILE = ROOT / "examples" / "section6.toml"
PAPER_CERTIFICATE = ROOT / "examples" / "section6.paper-witness.cert.json"
EPS = np.finfo(float).eps
FLOPS_PER_STEP = 32   # an upper count of the rounded operations in one 2-state step of e


def discrete_bound_check(t: np.ndarray, e: np.ndarray, post: np.ndarray, P: np.ndarray, mu: float,
                         start: int) -> dict:
    """Check the implicit-scheme analogue of (50) along rows t[start:], exactly as derived in
    ``theorems/theorem4.py``:  ||e_{k+1}||_P <= ||e_k||_P / (1 + h_k mu) on steps, and
    ||e(t+)||_P <= ||e(t-)||_P at jumps (47).  The tolerance is roundoff only: a relative
    FLOPS_PER_STEP * eps per row (a standard forward-error count), accumulated over the rows."""
    normp = np.sqrt(np.einsum("ij,jk,ik->i", e, P, e))
    worst = 0.0
    bound = normp[start]
    violations = []
    for k in range(start + 1, len(t)):
        if post[k]:
            allowed = normp[k - 1]
        else:
            allowed = normp[k - 1] / (1.0 + (t[k] - t[k - 1]) * mu)
        tol = FLOPS_PER_STEP * EPS * (normp[k - 1] + 1e-300)
        ratio = normp[k] / allowed if allowed > 0 else (0.0 if normp[k] == 0 else math.inf)
        worst = max(worst, ratio)
        if normp[k] > allowed + tol:
            violations.append(float(t[k]))
    # the accumulated discrete bound from ``start`` (for the report)
    steps = np.where(post[start + 1:], 0.0, np.diff(t[start:]))
    acc = bound / np.cumprod(1.0 + steps * mu)
    return {"worst_step_ratio": worst, "violations": violations, "accumulated_bound": acc}


def _ratio_continuous(t, e, e0_norm, kappa, mu):
    bound = math.sqrt(kappa) * e0_norm * np.exp(-mu * t)
    return np.linalg.norm(e, axis=1) / bound


def figure4(t, u, x, xh):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    axes[0].plot(t, u[:, 0], color="k", lw=0.8, label="u")
    axes[0].set_ylabel("u(t)")
    axes[0].set_title("Figure 4: input, process and observer states")
    for i, ax in enumerate(axes[1:]):
        ax.plot(t, x[:, i], lw=1.0, label=f"x{i + 1}")
        ax.plot(t, xh[:, i], lw=1.0, ls="--", label=f"xhat{i + 1}")
        ax.set_ylabel(f"x{i + 1}, xhat{i + 1}")
        ax.legend(loc="upper left")
    axes[-1].set_xlabel("t")
    axes[0].legend(loc="upper left")
    fig.tight_layout()
    return fig


def figure5(t, e, bounds: dict, siconos: dict | None = None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = 3 if siconos else 2
    fig, axes = plt.subplots(rows, 1, figsize=(9, 3.2 * rows), sharex=True)
    axes[0].plot(t, e[:, 0], lw=1.0, label="e1")
    axes[0].plot(t, e[:, 1], lw=1.0, label="e2")
    axes[0].axhline(0, color="gray", lw=0.5)
    axes[0].set_ylabel("e(t) = x - xhat")
    axes[0].set_title("Figure 5: observation errors")
    axes[0].legend(loc="upper right")
    axes[1].semilogy(t, np.linalg.norm(e, axis=1), lw=1.0, label="||e(t)||")
    for name, (tb, vb) in bounds.items():
        axes[1].semilogy(tb, vb, lw=1.0, ls="--", label=name)
    axes[1].set_ylabel("||e(t)|| (log)")
    axes[1].legend(loc="upper right")
    if siconos:
        axes[2].semilogy(siconos["t"], np.maximum(siconos["diff"], 1e-18), lw=0.8, label="|x - x_siconos|")
        axes[2].set_ylabel("difference")
        axes[2].legend(loc="upper right")
    axes[-1].set_xlabel("t")
    fig.tight_layout()
    return fig


@dataclass
class Claim:
    name: str
    paper: str
    reproduced: str
    holds: bool

    def row(self):
        return {"claim": self.name, "paper": self.paper, "reproduced": self.reproduced, "holds": bool(self.holds)}


def run(out: str | Path, *, h="1/1000", t_end=15, theta=1, N=100, compare=True, progress=None) -> dict:
    """Run the reproduction into ``out``; returns the report (also written as report.json)."""
    from workbench import load_system
    from workbench.simulation import simulate
    from workbench.model.signals import section6_input

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    h, t_end, theta = Fraction(h), Fraction(t_end), Fraction(theta)
    system = load_system(SYSTEM_FILE)
    cert_data = read_certificate(PAPER_CERTIFICATE)
    verdict = verify_certificate(cert_data)            # recheck before drawing anything
    shutil.copyfile(PAPER_CERTIFICATE, out / "certificate.json")
    margins = {k: Fraction(v) for k, v in cert_data["margins"].items()}
    mu = float(margins["decay_rate_lower"])
    kappa = float(margins["lambda_max_P_upper"] / margins["lambda_min_P_lower"])
    L = [[Fraction(x) for x in r] for r in cert_data["witness"]["L"]]
    P = np.array([[float(Fraction(x)) for x in r] for r in cert_data["witness"]["P"]])
    u = section6_input(N, t_end=t_end)
    if progress:
        progress(f"simulating h = {h}, T = {t_end}, theta = {theta}")
    traj = simulate(system, u, t_end, h, theta=theta, observer=(L, None))
    traj.to_csv(out / "trajectory.csv")
    t, e, post = traj.tf, traj.e, traj.post_jump
    start = 1 if post[1] else 0                          # e(0+) row
    e0m, e0p = np.linalg.norm(e[0]), np.linalg.norm(e[start])
    disc = discrete_bound_check(t, e, post, P, mu, start)
    r_plus = _ratio_continuous(t[start:], e[start:], e0p, kappa, mu)
    r_minus = _ratio_continuous(t, e, e0m, kappa, mu)
    jumps = traj.jumps
    jump_rows = []
    vjump_ok = True
    for j in jumps:
        vm = float(j.error_pre @ P @ j.error_pre)
        vp = float(j.error_post @ P @ j.error_post)
        ok = bool(vp <= vm * (1 + FLOPS_PER_STEP * EPS) + 1e-300)
        vjump_ok &= ok
        jump_rows.append({"t": float(j.t), "t_exact": str(j.t), "V_pre": vm, "V_post": vp, "non_increasing": ok,
                          "x_pre": j.x_pre.tolist(), "x_post": j.x_post.tolist()})
    hx0 = float((system.num("H") @ np.array([float(v) for v in system.x0]))[0])
    e_end = float(np.linalg.norm(e[-1]))
    tail = t > 5
    slope = -np.polyfit(t[tail], np.log(np.linalg.norm(e[tail], axis=1)), 1)[0]
    claims = [
        Claim("(A-LC, G, H) strictly passive with P = I, Q = 0.2 I (exact)", "yes",
              "kernel: " + ("all claims hold" if verdict.holds else "; ".join(c.name for c in verdict.failed)),
              verdict.holds),
        Claim("G^T P = H (exact)", "yes", str(next(c.holds for c in verdict.claims if c.name == "G^T P == H - K C")),
              next(c.holds for c in verdict.claims if c.name == "G^T P == H - K C")),
        Claim("decay rate lambda_min(Q) / (2 lambda_max(P))", "1/10 (implied)", str(margins["decay_rate_lower"]),
              margins["decay_rate_lower"] == Fraction(1, 10)),
        Claim("discrete analogue of (50) from e(0+) on every step and jump", "(50) holds",
              f"worst step ratio {disc['worst_step_ratio']:.12f}, {len(disc['violations'])} violations",
              not disc["violations"]),
        Claim("continuous bound (50) from e(0+): worst ratio ||e(t)|| / bound", "<= 1",
              f"{float(np.max(r_plus)):.8f} (discretization allowance exp(mu^2 h t/2) = "
              f"{math.exp(mu ** 2 * float(h) * float(t_end) / 2):.8f})",
              float(np.max(r_plus)) <= math.exp(mu ** 2 * float(h) * float(t_end) / 2) * (1 + 1e-9)),
        Claim("e^T P e non-increasing at every jump (47)", "yes",
              f"{len(jumps)} jumps at t = {', '.join(f'{j.t}' for j in jumps)}", vjump_ok),
        Claim("x_hat converges to x", "exponentially", f"||e(15)|| = {e_end:.4g} from ||e(0+)|| = {e0p:.4g}; "
              f"fitted rate on t > 5: {slope:.4f} >= 1/10", slope >= 0.1 * (1 - 1e-3)),
    ]
    report = {
        "h": str(h), "t_end": str(t_end), "theta": str(theta), "N": N, "rows": len(t), "steps": int(np.sum(~post)) - 1,
        "claims": [c.row() for c in claims],
        "all_claims_hold": bool(all(c.holds for c in claims)),
        "initial_state": {"x0": [float(v) for v in system.x0], "H_x0": hx0, "admissible": bool(hx0 >= 0),
                          "x0_plus": traj.x[start].tolist(), "e0_minus_norm": float(e0m), "e0_plus_norm": float(e0p),
                          "continuous_ratio_from_e0_minus": float(np.max(r_minus))},
        "jumps": jump_rows,
        "breakpoints": {"total": len(u.breakpoints(t_end)), "below_double_precision": traj.breakpoints_below_double},
        "one_step_residual": traj.residual,
        "decay_rate": str(margins["decay_rate_lower"]), "kappa_P": kappa,
    }
    bounds = {"bound (50) from e(0+)": (t[start:], math.sqrt(kappa) * e0p * np.exp(-mu * t[start:])),
              "bound (50) from e(0-)": (t, math.sqrt(kappa) * e0m * np.exp(-mu * t))}
    if compare:
        if progress:
            progress(f"simulating h = {10 * h} for the convergence check")
        coarse = simulate(system, u, t_end, 10 * h, theta=theta, observer=(L, None))
        report["convergence"] = _difference(traj, coarse)
    sic = siconos_crosscheck(h, t_end, theta, N, traj, progress=progress)
    report["siconos"] = {k: v for k, v in sic.items() if k not in ("t", "diff")}
    fig4 = figure4(t, traj.u, traj.x, traj.xhat)
    fig4.savefig(out / "fig4.png", dpi=110)
    fig5 = figure5(t, e, bounds, sic if sic.get("available") else None)
    fig5.savefig(out / "fig5.png", dpi=110)
    (out / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    (out / "report.md").write_text(_markdown(report))
    return report


def _difference(fine, coarse) -> dict:
    """max |x_fine - x_coarse| over the coarse grid's (exact) times, pre-jump rows."""
    idx = {}
    for i, (t, post) in enumerate(zip(fine.t, fine.post_jump)):
        idx[(t, bool(post))] = i
    dx, de, rel = 0.0, 0.0, 0.0
    for i, (t, post) in enumerate(zip(coarse.t, coarse.post_jump)):
        j = idx.get((t, bool(post)))
        if j is None:
            continue
        d = float(np.max(np.abs(fine.x[j] - coarse.x[i])))
        dx = max(dx, d)
        rel = max(rel, d / max(1.0, float(np.max(np.abs(fine.x[j])))))
        de = max(de, float(np.max(np.abs(fine.e[j] - coarse.e[i]))))
    return {"h_fine": fine.h, "h_coarse": coarse.h, "max_state_difference": dx,
            "max_relative_state_difference": rel, "max_error_difference": de}


def siconos_crosscheck(h, t_end, theta, N, traj, progress=None) -> dict:
    """The same plant + observer through Siconos (Debian python3-siconos, /usr/bin/python3)."""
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
    return {"available": True, "t": tt, "diff": np.array(diffs), "max_difference": float(max(diffs)) if diffs else None,
            "max_relative_difference": float(max(rels)) if rels else None,
            "compared_points": len(diffs), "seconds": res.get("seconds")}


def _markdown(r: dict) -> str:
    lines = ["# Section 6 reproduction", "",
             f"h = {r['h']}, T = {r['t_end']}, theta = {r['theta']}, N = {r['N']}; {r['steps']} steps, {r['rows']} rows.", "",
             "| claim | paper | reproduced | verdict |", "| --- | --- | --- | --- |"]
    for c in r["claims"]:
        lines.append(f"| {c['claim']} | {c['paper']} | {c['reproduced']} | {'holds' if c['holds'] else 'FAILS'} |")
    ini = r["initial_state"]
    lines += ["", "## What the paper does not say", "",
              f"* H x(0) = {ini['H_x0']:g} < 0: x(0) = {ini['x0']} is outside S(0), so the hypothesis H x(0) in S(0) "
              f"of Lemma 4 / Theorem 5 fails at t = 0. The integrator projects it (x(0+) = {ini['x0_plus']}) and logs "
              f"the jump. From e(0+) (norm {ini['e0_plus_norm']:.4g}) the bound is checked; from e(0-) (norm "
              f"{ini['e0_minus_norm']:.4g}) the worst continuous ratio is {ini['continuous_ratio_from_e0_minus']:.4g}.",
              f"* {r['breakpoints']['below_double_precision']} of the input's {r['breakpoints']['total']} breakpoints on "
              f"[0, {r['t_end']}] (all of them near t = 3) cannot be told apart in double precision; the grid visits "
              "every breakpoint as an exact fraction.",
              "* The bound (50) is tight here: A - LC = -0.1 I + 0.1 J decays at exactly the certified rate 1/10 "
              "while no constraint is active, so ||e(15)|| is close to the bound, not near zero.",
              f"* Jumps: {len(r['jumps'])} (t = {', '.join(j['t_exact'] for j in r['jumps'])}).", ""]
    if "convergence" in r:
        c = r["convergence"]
        lines.append(f"* Convergence in h: max |x(h={c['h_fine']:g}) - x(h={c['h_coarse']:g})| = "
                     f"{c['max_state_difference']:.3g} (relative to max(1, |x|): {c['max_relative_state_difference']:.3g}; "
                     f"the plant is unstable and |x| reaches ~480), on e: {c['max_error_difference']:.3g} (largest at the jump "
                     "at t = 2; first order once h <= 1e-3, see tests/paper_repro).")
    s = r["siconos"]
    if s.get("available"):
        lines.append(f"* Siconos cross-check: max |x - x_siconos| = {s['max_difference']:.3g} (relative "
                     f"{s['max_relative_difference']:.3g}) over "
                     f"{s['compared_points']} grid points (expected O(h): Siconos absorbs the initial and input "
                     "jumps into the steps that contain them).")
    else:
        lines.append(f"* Siconos cross-check not run: {s.get('why', 'unavailable')}.")
    lines += ["", "Figures: fig4.png, fig5.png. Data: trajectory.csv (column `jump` = 1 on post-jump rows), "
              "certificate.json (the paper's witness, verified exactly)."]
    return "\n".join(lines) + "\n"
