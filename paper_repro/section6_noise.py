"""Section 6 with measurement noise (beyond the paper): ``workbench repro section6-noise --out DIR``.

The paper's plant and input, the output read as y = C x + v with |v| <= v_max = 1/10 (seeded random
piecewise-constant noise, dwell 1/10), and three basic observers side by side:

* the paper's witness, L = (1/10, 1/10) with P = I;
* the gain-optimal one: ``certify --design observer-robust``, the least asymptote gamma_v v_max / nu over nu and
  P >= I (:mod:`workbench.synthesis.robust`);
* the workbench's default ``observer-basic`` certificate (the largest LMI margin), to show what a design that
  ignores noise leaves.

For each, the kernel proves gamma_v, nu (observer-robust claims, :mod:`theorems.noise_iss`); the run checks the
discrete envelope on every step and jump and reports the worst ratio of ||e(t)||_P to the continuous envelope
(N2), and the asymptotic error per unit noise gamma_v / (nu sqrt(lambda_min(P))) (Euclidean, so that observers
with different P compare).  Figure: ||e(t)||_P of each with its envelope.
"""
from __future__ import annotations

import json
import math
from fractions import Fraction
from pathlib import Path

import numpy as np

__all__ = ["run", "V_MAX", "SEED"]

V_MAX = Fraction(1, 10)
SEED = 6
DWELL = Fraction(1, 10)


def _observers(system, progress):
    from workbench.synthesis import certify

    from certificates import exact
    from theorems.noise_iss import robust_certificate

    out = {"paper's witness L = (1/10, 1/10)": robust_certificate(
        system, [[1, 0], [0, 1]], [[Fraction(1, 10)], [Fraction(1, 10)]])}
    if progress:
        progress("certifying the gain-optimal observer (observer-robust)")
    opt = certify(system, "observer-robust")
    out["gain-optimal (observer-robust)"] = opt
    if progress:
        progress("certifying the default observer-basic (largest margin)")
    basic = certify(system, "observer-basic")
    out["default observer-basic (largest margin)"] = robust_certificate(system, basic.witness["P"],
                                                                        basic.witness["L"])
    for name, c in out.items():
        if not c.verified:
            raise RuntimeError(f"{name}: the kernel did not verify its observer-robust certificate")
        assert exact.is_zero(c.witness["K"])
    return out


def run(out, *, h="1/1000", t_end=60, formats=("png",), progress=None) -> dict:
    """Run the noisy Section 6 into ``out`` (module docstring).

    Parameters
    ----------
    out : str or pathlib.Path
        The output folder.
    h, t_end : rational
        Step and horizon.
    formats : sequence of str
        Figure formats.
    progress : callable, optional
        Called with a message before each long step.

    Returns
    -------
    dict
        The report (also report.json and report.md).
    """
    from dataclasses import replace

    from theorems.noise_iss import NoiseInstance, conclusion, envelope
    from workbench import load_system
    from workbench.model.signals import bounded_noise, constant, section6_input
    from workbench.shipped import example_path
    from workbench.simulation import simulate

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    h, t_end = Fraction(h), Fraction(t_end)
    system = replace(load_system(example_path("section6.toml")), v_max=V_MAX)
    observers = _observers(system, progress)
    u = section6_input(100, t_end=t_end)
    v = bounded_noise(V_MAX, 1, t_end, dwell=DWELL, seed=SEED)
    rows, runs = [], {}
    for name, cert in observers.items():
        if progress:
            progress(f"simulating {name}")
        tr = simulate(system, u, t_end, h, observer=(cert.exact("L"), None), noise=v)
        inst = NoiseInstance(None, cert, v, constant([0]), V_MAX, Fraction(0))
        res = conclusion(tr, inst)
        m = cert.margins
        nu, gv = m["decay_rate_lower"], cert.constants["gamma_v"]
        per_unit = float(gv) / (float(nu) * math.sqrt(float(m["lambda_min_P_lower"])))
        e = tr.e
        P = cert.float("P")
        norms = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", e, P, e), 0.0))
        start = 1 if tr.post_jump[1] else 0
        env = envelope(tr.tf[start:] - tr.tf[start], norms[start], float(nu), inst.forcing())
        runs[name] = (tr.tf[start:], norms[start:], env)
        tail = tr.tf >= float(t_end) - 5          # the last 5 s: the noise floor (the transient is e^-6 by t = 60)
        rows.append({"observer": name, "L": [[str(x) for x in r] for r in cert.exact("L")],
                     "L_float": cert.float("L").round(6).tolist(), "nu": str(nu), "gamma_v": str(gv),
                     "asymptote_per_unit_noise": per_unit, "asymptote_at_v_max": per_unit * float(V_MAX),
                     "discrete_envelope_holds": bool(res.holds), "worst_discrete_ratio": res.discrete_ratio,
                     "worst_ratio_to_envelope": res.continuous_ratio,
                     "error_last_5s_max": float(np.max(np.linalg.norm(e[tail], axis=1)))})
    paths = _figure(out, runs, formats)
    claims = [{"claim": f"{r['observer']}: ||e(t)||_P within the certified envelope (N2) on every step and jump",
               "holds": r["discrete_envelope_holds"],
               "reproduced": f"worst ratio {r['worst_ratio_to_envelope']:.6f}; nu = {float(Fraction(r['nu'])):.6g}, "
                             f"gamma_v = {float(Fraction(r['gamma_v'])):.6g}, asymptote per unit noise "
                             f"{r['asymptote_per_unit_noise']:.4g}, |e| over the last 5 s <= {r['error_last_5s_max']:.4g}"}
              for r in rows]
    report = {"v_max": str(V_MAX), "noise": f"random:{V_MAX}:{DWELL}:{SEED}", "h": str(h), "t_end": str(t_end),
              "observers": rows, "claims": claims, "all_claims_hold": all(c["holds"] for c in claims),
              "figures": [p.name for p in paths]}
    (out / "report.json").write_text(json.dumps(report, indent=1))
    lines = ["# Section 6 under measurement noise |v| <= 1/10", "",
             "| observer | L | nu | gamma_v | error per unit noise | worst ratio to (N2) | max |e|, last 5 s |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    lines += [f"| {r['observer']} | {r['L_float']} | {float(Fraction(r['nu'])):.6g} | "
              f"{float(Fraction(r['gamma_v'])):.6g} | {r['asymptote_per_unit_noise']:.4g} | "
              f"{r['worst_ratio_to_envelope']:.4f} | {r['error_last_5s_max']:.4g} |" for r in rows]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    return report


def _figure(out: Path, runs: dict, formats) -> list[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(12, 5))
    for (name, (t, norms, env)), color in zip(runs.items(), ("C0", "C1", "C3")):
        keep = norms > 0
        ax.semilogy(t[keep], norms[keep], color=color, lw=1.0, label=f"{name}: $\\|e(t)\\|_P$")
        ax.semilogy(t, env, color=color, lw=1.2, ls=(0, (5, 3)), label="its certified envelope (N2)")
    ax.set_xlabel("$t$")
    ax.set_ylabel("$\\|e(t)\\|_P$ (log)")
    ax.set_title("Section 6 under measurement noise $|v| \\leq 0.1$: error and certified envelope")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.tight_layout()
    paths = [out / f"fig_noise.{f}" for f in formats]
    for p in paths:
        fig.savefig(p, dpi=110)
    plt.close(fig)
    return paths
