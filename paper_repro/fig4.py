"""Figure 4 of the paper: the input, the plant's states and the observer's states.

    python -m paper_repro.fig4 OUT      (reads OUT/trajectory.csv after the kernel rechecks OUT/certificate.json)
"""
from __future__ import annotations

import sys
from pathlib import Path

from .inputs import checked_certificate, trajectory

__all__ = ["figure4", "main"]


def figure4(t, u, x, xh, early=5.0):
    """Figure 4: the input, and each plant state with its estimate; an inset shows the first ``early`` seconds,
    where the observer's transient is (at the scale of the whole run, 0 to about 480, it cannot be seen).

    Parameters
    ----------
    t : numpy.ndarray
        Times.
    u, x, xh : numpy.ndarray
        Input, states and estimates, one row per time.
    early : float
        The inset's time span (0 draws none).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    axes[0].plot(t, u[:, 0], color="k", lw=0.8, label="u")
    axes[0].set_ylabel("u(t)")
    axes[0].set_title("Figure 4: input, process and observer states")
    first = t <= early
    for i, ax in enumerate(axes[1:]):
        ax.plot(t, x[:, i], lw=1.0, label=f"$x_{i + 1}$")
        ax.plot(t, xh[:, i], lw=1.0, ls="--", label=rf"$\hat x_{i + 1}$")
        ax.set_ylabel(rf"$x_{i + 1}$, $\hat x_{i + 1}$")
        ax.legend(loc="lower right")
        if early and first.sum() > 1:
            ins = ax.inset_axes([0.06, 0.34, 0.36, 0.5])
            ins.plot(t[first], x[first, i], lw=1.0)
            ins.plot(t[first], xh[first, i], lw=1.0, ls="--")
            ins.set_title(f"the first {early:g} s", fontsize=8, pad=2)
            ins.tick_params(labelsize=7)
    axes[-1].set_xlabel("t")
    axes[0].legend(loc="upper right")
    fig.tight_layout()
    return fig


def main(out, formats=("png",), tr=None) -> list[Path]:
    """Draw Figure 4 from the data in ``out`` (after the kernel rechecks certificate.json).

    Parameters
    ----------
    out : str or pathlib.Path
        The reproduction's folder.
    formats : sequence of str
        File formats (png, pdf, svg).
    tr : types.SimpleNamespace, optional
        ``out``'s trajectory.csv as :func:`paper_repro.inputs.trajectory` reads it (read here if not given).

    Returns
    -------
    list of pathlib.Path
    """
    checked_certificate(out)
    tr = trajectory(out) if tr is None else tr
    fig = figure4(tr.tf, tr.u, tr.x, tr.xhat)
    paths = [Path(out) / f"fig4.{fmt}" for fmt in formats]
    for p in paths:
        fig.savefig(p, dpi=110)
    return paths


if __name__ == "__main__":
    main(sys.argv[1])
