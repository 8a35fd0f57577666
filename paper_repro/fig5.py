"""Figure 5 of the paper: the observation errors, with the certified bound (50) drawn over ||e(t)|| and
their ratio, and the relative difference from Siconos.

    python -m paper_repro.fig5 OUT      (reads OUT/trajectory.csv after the kernel rechecks OUT/certificate.json)
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from .inputs import checked_certificate, margins, trajectory

__all__ = ["figure5", "bounds_50", "main"]


def figure5(t, e, bounds: dict, siconos: dict | None = None):
    """Figure 5: the observation errors, ||e(t)|| against the bound (50), and (with ``siconos``) the relative
    difference from Siconos's trajectory.

    Parameters
    ----------
    t : numpy.ndarray
        Times.
    e : numpy.ndarray
        The errors, one row per time.
    bounds : dict
        name -> (times, values) of bounds to draw over ||e(t)||.
    siconos : dict, optional
        ``t`` and ``rel`` (relative difference max |x - x_siconos| / max(1, |x|)) per compared time.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = 4 if siconos else 3
    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.9 * rows), sharex=True)
    axes[0].plot(t, e[:, 0], lw=1.0, label="e1")
    axes[0].plot(t, e[:, 1], lw=1.0, label="e2")
    axes[0].axhline(0, color="gray", lw=0.5)
    axes[0].set_ylabel("e(t) = x - xhat")
    axes[0].set_title("Figure 5: observation errors")
    axes[0].legend(loc="upper right")
    norm = np.linalg.norm(e, axis=1)
    axes[1].semilogy(t, norm, lw=0.9, color="C0", label="||e(t)||", zorder=2)
    styles = [dict(color="k", ls=(0, (5, 3)), lw=1.6), dict(color="C3", ls=":", lw=1.4)]
    for (name, (tb, vb)), style in zip(bounds.items(), styles):
        axes[1].semilogy(tb, vb, label=name, zorder=3, **style)        # drawn over ||e||: the bound is tight
    axes[1].set_ylabel("||e(t)|| (log)")
    axes[1].legend(loc="upper right")
    first = next(iter(bounds.values()), None)
    if first is not None:
        tb, vb = first
        ratio = np.interp(tb, t, norm) / vb
        axes[2].plot(tb, ratio, lw=0.9, color="C0", label=f"||e(t)|| / {next(iter(bounds))}")
        axes[2].axhline(1.0, color="k", lw=0.8, ls="--")
        axes[2].set_ylabel("ratio to the bound")
        axes[2].legend(loc="lower left")
    if siconos:
        keep = np.asarray(siconos["rel"]) > 0          # t = 0: the same initial state, difference 0
        axes[3].semilogy(np.asarray(siconos["t"])[keep], np.asarray(siconos["rel"])[keep], lw=0.8,
                         label="max |x - x_siconos| / max(1, |x|)")
        axes[3].set_ylabel("relative difference")
        axes[3].legend(loc="upper right")
    axes[-1].set_xlabel("t")
    fig.tight_layout()
    return fig


def bounds_50(tr, cert: dict) -> dict:
    """The bound (50), sqrt(kappa) ||e(t0)|| exp(-nu (t - t0)), from e(0+) and from e(0-).

    Parameters
    ----------
    tr : types.SimpleNamespace
        The trajectory's arrays (:func:`paper_repro.inputs.trajectory`).
    cert : dict
        The certificate's data.

    Returns
    -------
    dict
        name -> (times, values).
    """
    m = margins(cert)
    mu = float(m["decay_rate_lower"])
    kappa = float(m["lambda_max_P_upper"] / m["lambda_min_P_lower"])
    t, e = tr.tf, tr.e
    start = 1 if tr.post_jump[1] else 0
    e0p, e0m = np.linalg.norm(e[start]), np.linalg.norm(e[0])
    return {"bound (50) from e(0+)": (t[start:], math.sqrt(kappa) * e0p * np.exp(-mu * t[start:])),
            "bound (50) from e(0-)": (t, math.sqrt(kappa) * e0m * np.exp(-mu * t))}


def main(out, formats=("png",), tr=None) -> list[Path]:
    """Draw Figure 5 from the data in ``out`` (after the kernel rechecks certificate.json).

    Parameters
    ----------
    out : str or pathlib.Path
        The reproduction's folder.
    formats : sequence of str
        File formats.
    tr : types.SimpleNamespace, optional
        ``out``'s trajectory.csv as :func:`paper_repro.inputs.trajectory` reads it (read here if not given).

    Returns
    -------
    list of pathlib.Path
    """
    cert, _ = checked_certificate(out)
    tr = trajectory(out) if tr is None else tr
    sic = None
    f = Path(out) / "siconos.csv"
    if f.exists():
        arr = np.loadtxt(f, delimiter=",", skiprows=1, ndmin=2)
        sic = {"t": arr[:, 0], "diff": arr[:, 1], "rel": arr[:, 2]}
    fig = figure5(tr.tf, tr.e, bounds_50(tr, cert), sic)
    paths = [Path(out) / f"fig5.{fmt}" for fmt in formats]
    for p in paths:
        fig.savefig(p, dpi=110)
    return paths


if __name__ == "__main__":
    main(sys.argv[1])
