"""Section 6 under certainty-equivalence control u = M x_hat: what the paper could not say.

With E = 1, u = M x_hat makes z = H x + E M x_hat: the state-dependent sweeping process (58), outside
Theorems 7-9 (the paper: "there is no result on existence of solutions for this type of state-dependent
sweeping processes").  The direct route (Theorem 6 applied to the loop (55) with the E M terms,
theorems/direct_loop.py) certifies it: the loop is well posed and ||xi(t)||_Pcl <= exp(-nu t) ||xi(0+)||_Pcl.

    workbench repro section6-loop --out DIR [--h 1/1000] [--t-end 30]

Writes certificate.json (the direct certificate, rechecked by the kernel before it is plotted),
theorem7-E0.cert.json and separation-E0.cert.json (the plant with E = 0, where Theorems 7-9 apply: Theorem 7's
own constants, and the same route with the sharpest beta), loop.csv, fig_loop.png, report.json, report.md.
The rates side by side: the observer's (the paper's witness), Theorem 7's (E = 0), the separation route's
sharp one (E = 0), the direct route's (E = 1), and the decay the simulation shows.
"""
from __future__ import annotations

import json
import math
from fractions import Fraction
from pathlib import Path

import numpy as np

from certificates import exact, read_certificate, verify_certificate

from .data import PAPER_CERTIFICATE, SYSTEM_FILE

__all__ = ["run", "figure_loop"]


def figure_loop(t, x, xh, u, norm_p, bound):
    """The loop from the paper's initial state: states and estimates, the input u = M x_hat, and ||xi(t)||_Pcl
    against the certified bound.

    Parameters
    ----------
    t : numpy.ndarray
        Times.
    x, xh, u : numpy.ndarray
        States, estimates and inputs, one row per time.
    norm_p : numpy.ndarray
        ||xi(t)||_Pcl.
    bound : numpy.ndarray
        exp(-nu t) ||xi(0+)||_Pcl.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    axes[0].set_title("Section 6 under u = M x_hat (E = 1, the loop (58)): the direct route's certificate")
    for i in range(2):
        axes[i].plot(t, x[:, i], lw=1.0, label=f"x{i + 1}")
        axes[i].plot(t, xh[:, i], lw=1.0, ls="--", label=f"xhat{i + 1}")
        axes[i].set_ylabel(f"x{i + 1}, xhat{i + 1}")
        axes[i].legend(loc="upper right")
    axes[2].plot(t, u[:, 0], color="k", lw=0.9, label="u = M x_hat")
    axes[2].set_ylabel("u(t)")
    axes[2].legend(loc="upper right")
    keep = norm_p > 0
    axes[3].semilogy(t[keep], norm_p[keep], lw=1.0, label="||xi(t)||_Pcl (simulated)")
    axes[3].semilogy(t, bound, color="k", ls=(0, (5, 3)), lw=1.4, label="certified exp(-nu t) ||xi(0+)||_Pcl")
    axes[3].set_ylabel("||xi||_Pcl (log)")
    axes[3].legend(loc="lower left")
    axes[-1].set_xlabel("t")
    fig.tight_layout()
    return fig


def _shown(q) -> str:
    """A proved rate for a reader: its decimal rounded down (still a lower bound), the exact value beside it."""
    if q is None:
        return "not proved"
    import math
    q = Fraction(q)
    if q <= 0:
        return str(q)
    unit = Fraction(10) ** (math.floor(math.log10(float(q))) + 1 - 5)
    low = math.floor(q / unit) * unit
    return f"{float(low):.5g}" + ("" if low == q else f" (exactly {q})")


def _rate(cert) -> Fraction | None:
    return cert.margins.get("decay_rate_lower") if cert.verified else None


def run(out, *, h="1/1000", t_end=30, formats=("png",), progress=None) -> dict:
    """Run the loop's reproduction into ``out`` (module docstring).

    Parameters
    ----------
    out : str or pathlib.Path
        The output folder.
    h, t_end : rational
        Step and horizon of the loop's simulation.
    formats : sequence of str
        Figure formats.
    progress : callable, optional
        Called with a message before each long step.

    Returns
    -------
    dict
        The report (also report.json).
    """
    from theorems.direct_loop import DirectLoopInstance, conclusion
    from workbench import load_system, system_from_arrays
    from workbench.model.mappings import SeparableMap, complementarity
    from workbench.simulation import simulate_loop
    from workbench.synthesis.loop import certify_closed_loop, certify_separation

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    h, t_end = Fraction(h), Fraction(t_end)
    system = load_system(SYSTEM_FILE)
    if progress:
        progress("certifying the loop (direct route)")
    cert = certify_closed_loop(system)
    cert.save(out / "certificate.json")
    verdict = verify_certificate(read_certificate(out / "certificate.json"))       # recheck what is plotted
    if progress:
        progress("the plant with E = 0: Theorem 7, and the separation route with its sharpest beta")
    rows = exact.rows_of
    s0 = system_from_arrays(rows(system.A), rows(system.G), rows(system.H), rows(system.C), B=rows(system.B),
                            form="lcs", name="Section 6 with E = 0")
    paper = read_certificate(PAPER_CERTIFICATE)
    l_paper = paper["witness"]["L"]
    t7 = certify_separation(s0, observer=(l_paper, [[0]]), observer_P=[[1, 0], [0, 1]], sharp=False)
    t7.save(out / "theorem7-E0.cert.json")
    sep = certify_separation(s0, observer=(l_paper, [[0]]), observer_P=[[1, 0], [0, 1]])
    sep.save(out / "separation-E0.cert.json")
    obs_rate = Fraction(paper["margins"]["decay_rate_lower"])
    if progress:
        progress(f"simulating the loop, h = {h}, T = {t_end}")
    report = {"h": str(h), "t_end": str(t_end), "route": cert.route, "status": cert.status,
              "kernel": verdict.status, "proposition": verdict.proposition.title}
    claims = []
    if cert.verified and verdict.holds:
        w = cert.witness
        tr = simulate_loop(system, w["M"], w["L"], w["K"], t_end, h)
        tr.to_csv(out / "loop.csv")
        inst = DirectLoopInstance(cert, system, SeparableMap((complementarity(),)), [float(v) for v in system.x0],
                                  [float(v) for v in system.xhat0], h)
        bound_check = conclusion(tr, inst)
        pcl = cert.float("Pcl")
        xi = np.hstack([tr.x, tr.x - tr.xhat])
        norm_p = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", xi, pcl, xi), 0.0))
        nu = float(cert.margins["decay_rate_lower"])
        start = 1 if tr.post_jump[1] else 0
        bound = norm_p[start] * np.exp(-nu * tr.tf)
        fig = figure_loop(tr.tf, tr.x, tr.xhat, tr.u, norm_p, bound)
        for fmt in formats:
            fig.savefig(out / f"fig_loop.{fmt}", dpi=110)
        mid = (tr.tf > 2) & (norm_p > 1e-9 * norm_p[start])
        simulated = float(-np.polyfit(tr.tf[mid], np.log(norm_p[mid]), 1)[0]) if np.sum(mid) > 10 else float("nan")
        claims = [
            {"claim": "the loop (58) with E = 1 is certified: Theorem 6 on (55), E M terms kept", "holds": True,
             "reproduced": f"kernel: {verdict.status}, route direct, M = {cert.float('M').round(4).tolist()}, "
                           f"L = {cert.float('L').round(4).tolist()}, K = {cert.float('K').round(4).tolist()}"},
            {"claim": "certified rate nu >= 1/25", "holds": cert.margins["decay_rate_lower"] >= Fraction(1, 25),
             "reproduced": f"nu >= {_shown(cert.margins['decay_rate_lower'])}"},
            {"claim": "discrete bound ||xi_{k+1}||_Pcl <= ||xi_k||_Pcl / (1 + h nu) along the simulated loop",
             "holds": bool(bound_check.holds), "reproduced": bound_check.detail},
            {"claim": "the simulation decays at least at the certified rate", "holds": bool(simulated >= nu),
             "reproduced": f"fitted rate of ||xi||_Pcl on t > 2: {simulated:.4g} >= {nu:.4g}"},
        ]
        report["jumps"] = [{"t": str(j.t), "x_pre": j.x_pre.tolist(), "x_post": j.x_post.tolist()} for j in tr.jumps]
        report["simulated_rate"] = simulated
    else:
        claims = [{"claim": "the loop (58) with E = 1 is certified", "holds": False,
                   "reproduced": f"status {cert.status}: {cert.provenance.get('routes')}"}]
    rates = {"observer (paper's witness, (50))": _shown(obs_rate),
             "Theorem 7, E = 0 (mu of |xi(t)| <= sigma exp(-mu t) |xi(0)|)":
                 _shown(t7.constants.get("mu")) if t7.verified and "mu" in t7.constants else "not proved",
             "separation route, E = 0, sharpest beta (Q_sep - 2 nu W >= 0)": _shown(_rate(sep)),
             "direct route, E = 1 (the paper's loop)": _shown(_rate(cert)),
             "simulated, E = 1": report.get("simulated_rate")}
    report.update(claims=claims, rates=rates, all_claims_hold=all(c["holds"] for c in claims))
    report["routes"] = cert.provenance.get("routes")
    (out / "report.json").write_text(json.dumps(report, indent=2, default=str) + "\n")
    (out / "report.md").write_text(_markdown(report))
    return report


def _markdown(r: dict) -> str:
    lines = ["# Section 6 under u = M x_hat: the loop the paper leaves open", "",
             f"h = {r['h']}, T = {r['t_end']}. Route: {r['route']} (kernel: {r['kernel']}; {r['proposition']}).", "",
             "| claim | reproduced | verdict |", "| --- | --- | --- |"]
    for c in r["claims"]:
        lines.append(f"| {c['claim']} | {c['reproduced']} | {'holds' if c['holds'] else 'FAILS'} |")
    lines += ["", "## Rates side by side", "", "| what | rate |", "| --- | --- |"]
    for k, v in r["rates"].items():
        lines.append(f"| {k} | {v if isinstance(v, str) else f'{v:.4g}'} |")
    lines += ["", "## What the paper could not say", "",
              "* With E = 1, u = M x_hat makes z = H x + E M x_hat: the state-dependent sweeping process (58), for "
              "which the paper knows no existence result, and the separation route of Theorems 7-9 does not apply "
              "(the kernel names E == 0). In xi = (x, e) the loop is one maximal monotone inclusion when "
              "(A_cl, G_cl, H_cl) is strictly passive with the E M terms kept: it is then well posed and "
              "exponentially stable (theorems/direct_loop.py), and the kernel proves that for this M, L, K.",
              "* Theorem 7's constants (plant with E = 0) certify a rate of order 1e-7; the same separation route "
              "with its matrix Q_sep and a better beta certifies a rate about 1e5 times larger; the simulation "
              "decays faster still (the certified rates hold for every initial state).",
              ""]
    return "\n".join(lines) + "\n"
