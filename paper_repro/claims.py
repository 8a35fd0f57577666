"""Section 6, the claims: each of the paper's statements about its example, recomputed from the files of
the data step (trajectory.csv, certificate.json rechecked by the kernel, data.json), with the verdict and
what the paper does not say (report.json, report.md).

    python -m paper_repro.claims OUT

The discrete analogue of (50) is the harness's own bound (:func:`theorems.bounds.observer_bound`, its
tolerances derived there); the continuous bound (50) is reported over the implicit scheme's allowance
exp(nu^2 h t / 2), which tends to 1 as h -> 0.
"""
from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from theorems.bounds import observer_bound

from .inputs import checked_certificate, data, margins, trajectory

__all__ = ["Claim", "claims", "main"]


@dataclass
class Claim:
    """One of the paper's statements about its example: what the paper says, what the reproduction found, and whether it holds."""
    name: str
    paper: str
    reproduced: str
    holds: bool

    def row(self):
        """The claim as a report row.

        Returns
        -------
        dict
        """
        return {"claim": self.name, "paper": self.paper, "reproduced": self.reproduced, "holds": bool(self.holds)}


def _jumps(tr, P):
    rows = []
    for k in np.flatnonzero(tr.post_jump):
        em, ep = tr.e[k - 1], tr.e[k]
        vm, vp = float(em @ P @ em), float(ep @ P @ ep)
        rows.append({"t": float(tr.tf[k]), "t_exact": str(tr.t_exact[k]), "V_pre": vm, "V_post": vp,
                     "non_increasing": bool(vp <= vm), "x_pre": tr.x[k - 1].tolist(), "x_post": tr.x[k].tolist()})
    return rows


def claims(out, tr=None) -> dict:
    """The report of the reproduction (module docstring); also written as report.json and report.md.

    Parameters
    ----------
    out : str or pathlib.Path
        The reproduction's folder.
    tr : types.SimpleNamespace, optional
        ``out``'s trajectory.csv as :func:`paper_repro.inputs.trajectory` reads it (read here if not given).

    Returns
    -------
    dict

    Raises
    ------
    RuntimeError
        When the kernel does not verify certificate.json.
    """
    cert, verdict = checked_certificate(out)
    tr = trajectory(out) if tr is None else tr
    meta = data(out)
    m = margins(cert)
    mu = float(m["decay_rate_lower"])
    kappa = float(m["lambda_max_P_upper"] / m["lambda_min_P_lower"])
    P = np.array([[float(Fraction(x)) for x in r] for r in cert["witness"]["P"]])
    t, e, post = tr.tf, tr.e, tr.post_jump
    start = 1 if post[1] else 0                          # e(0+) row
    e0m, e0p = np.linalg.norm(e[0]), np.linalg.norm(e[start])
    bound = observer_bound(tr, P, mu, float(m["lambda_max_P_upper"]), np.array(meta["H"]), start=start)
    normp = bound.norms
    pure = max((normp[k] / (normp[k - 1] if post[k] else normp[k - 1] / (1 + (t[k] - t[k - 1]) * mu))
                for k in range(start + 1, len(t))), default=0.0)
    r_plus = np.linalg.norm(e[start:], axis=1) / (math.sqrt(kappa) * e0p * np.exp(-mu * t[start:]))
    r_minus = np.linalg.norm(e, axis=1) / (math.sqrt(kappa) * e0m * np.exp(-mu * t))
    jumps = _jumps(tr, P)
    h, t_end = Fraction(meta["h"]), Fraction(meta["t_end"])
    hx0 = float((np.array(meta["H"]) @ np.array(meta["x0"]))[0])
    e_end = float(np.linalg.norm(e[-1]))
    tail = t > 5
    slope = -np.polyfit(t[tail], np.log(np.linalg.norm(e[tail], axis=1)), 1)[0]
    allowance = math.exp(mu ** 2 * float(h) * float(t_end) / 2)
    gtp = next(c.holds for c in verdict.claims if c.name == "G^T P == H - K C")
    cl = [
        Claim("(A-LC, G, H) strictly passive with P = I, Q = 0.2 I (exact)", "yes",
              "kernel: " + ("all claims hold" if verdict.holds else "; ".join(c.name for c in verdict.failed)),
              verdict.holds),
        Claim("G^T P = H (exact)", "yes", str(gtp), gtp),
        Claim("decay rate lambda_min(Q) / (2 lambda_max(P))", "1/10 (implied)", str(m["decay_rate_lower"]),
              m["decay_rate_lower"] == Fraction(1, 10)),
        Claim("discrete analogue of (50) from e(0+) on every step and jump", "(50) holds",
              f"worst step ratio {pure:.12f} (with the derived tolerance {bound.worst:.12f}), "
              f"{len(bound.violations)} violations", bound.holds),
        Claim("continuous bound (50) from e(0+): worst ratio ||e(t)|| / bound", "<= 1",
              f"{float(np.max(r_plus)):.8f} (discretization allowance exp(mu^2 h t/2) = {allowance:.8f})",
              float(np.max(r_plus)) <= allowance * (1 + 1e-9)),
        Claim("e^T P e non-increasing at every jump (47)", "yes",
              f"{len(jumps)} jumps at t = {', '.join(j['t_exact'] for j in jumps)}",
              all(j["V_post"] <= j["V_pre"] + float(bound.tolerances[k]) for j, k in
                  zip(jumps, np.flatnonzero(post)))),
        Claim("x_hat converges to x", "exponentially", f"||e(15)|| = {e_end:.4g} from ||e(0+)|| = {e0p:.4g}; "
              f"fitted rate on t > 5: {slope:.4f} >= 1/10", slope >= 0.1 * (1 - 1e-3)),
    ]
    report = {
        "h": meta["h"], "t_end": meta["t_end"], "theta": meta["theta"], "N": meta["N"], "rows": meta["rows"],
        "steps": meta["steps"], "claims": [c.row() for c in cl], "all_claims_hold": bool(all(c.holds for c in cl)),
        "initial_state": {"x0": meta["x0"], "H_x0": hx0, "admissible": bool(hx0 >= 0), "x0_plus": tr.x[start].tolist(),
                          "e0_minus_norm": float(e0m), "e0_plus_norm": float(e0p),
                          "continuous_ratio_from_e0_minus": float(np.max(r_minus))},
        "jumps": jumps, "breakpoints": meta["breakpoints"], "one_step_residual": meta["one_step_residual"],
        "decay_rate": str(m["decay_rate_lower"]), "kappa_P": kappa, "siconos": meta["siconos"],
    }
    if "convergence" in meta:
        report["convergence"] = meta["convergence"]
    (Path(out) / "report.json").write_text(json.dumps(report, indent=2) + "\n")
    (Path(out) / "report.md").write_text(_markdown(report))
    return report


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


def main(out) -> int:
    """Write the report.

    Parameters
    ----------
    out : str or pathlib.Path
        The reproduction's folder.

    Returns
    -------
    int
        0 when every claim holds, else 1.
    """
    return 0 if claims(out)["all_claims_hold"] else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
