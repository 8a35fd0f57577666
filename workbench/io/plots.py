"""Pictures of trajectories and campaigns (matplotlib figures made outside pyplot: files, and notebooks inline).

:func:`plot_trajectory` draws the states (and estimates), the input, and with an observer ||e(t)|| on a log
scale, with a certified bound when one is given; :func:`plot_campaign` the distribution of a campaign's
per-example ratio over its allowance (1 is the bound's edge).  Both return the figure; ``save_figure``
writes it in the formats asked for.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_trajectory", "plot_campaign", "save_figure", "FIGURE_FORMATS"]

FIGURE_FORMATS = ("png", "pdf", "svg")


def _figure(**kw):
    """A figure outside pyplot: no global backend state is touched.  In IPython/Jupyter the figure's PNG
    formatter is registered (as the inline backend does once pyplot is imported), so returning it displays it."""
    from matplotlib.figure import Figure
    _register_notebook_display(Figure)
    return Figure(**kw)


def _register_notebook_display(figure_class) -> None:
    try:
        from IPython import get_ipython
    except ImportError:
        return
    shell = get_ipython()
    if shell is None or not hasattr(shell, "display_formatter"):
        return
    png = shell.display_formatter.formatters.get("image/png")
    if png is None:
        return
    try:
        png.lookup_by_type(figure_class)
        return                                   # already registered
    except KeyError:
        pass
    from matplotlib_inline.backend_inline import select_figure_formats
    select_figure_formats(shell, {"png"})


def plot_trajectory(traj, *, bound=None, title: str = "", loop_bound=None):
    """States, estimates, input and (with an observer) ||e(t)||, jumps marked.

    Labels are typeset ($x_1$, $\\hat x_1$), legends sit beside the axes (never on the data), and the jumps are
    dotted vertical lines with their own legend entry.  An error that is 0 on every row (the observer started on
    the state) is said, not drawn on a log axis.

    Parameters
    ----------
    traj : workbench.simulation.Trajectory
        The trajectory.
    bound : tuple, optional
        (P, nu): draw sqrt(e^T P e) and the certified exp(-nu t) ||e(0+)||_P.
    title : str
        The figure's title.
    loop_bound : tuple, optional
        (Pcl, nu) of a direct-route loop certificate: draw ||xi(t)||_Pcl, xi = (x, e), against the certified
        exp(-nu t) ||xi(0+)||_Pcl.

    Returns
    -------
    matplotlib.figure.Figure
    """
    has_obs = traj.xhat is not None
    rows = 3 if has_obs else 2
    fig = _figure(figsize=(10, 2.6 * rows + 0.6))
    axes = fig.subplots(rows, 1, sharex=True)
    t = np.asarray(traj.tf)
    for i in range(traj.x.shape[1]):
        line, = axes[0].plot(t, traj.x[:, i], lw=1.0, label=f"$x_{{{i + 1}}}$")
        if has_obs:
            axes[0].plot(t, traj.xhat[:, i], lw=1.0, ls="--", color=line.get_color(), label=f"$\\hat x_{{{i + 1}}}$")
    for k, j in enumerate(traj.jumps):
        axes[0].axvline(float(j.t), color="0.6", lw=0.6, ls=":", label="a jump of the state" if k == 0 else None)
    axes[0].set_ylabel("state")
    for i in range(traj.u.shape[1]):
        axes[1].plot(t, traj.u[:, i], lw=0.9, label=f"$u_{{{i + 1}}}$")
    axes[1].set_ylabel("input $u$")
    if has_obs:
        e = traj.x - traj.xhat
        start = 1 if len(traj.post_jump) > 1 and traj.post_jump[1] else 0
        if loop_bound is not None:
            P, nu = np.asarray(loop_bound[0], dtype=float), float(loop_bound[1])
            xi = np.hstack([traj.x, e])
            norm = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", xi, P, xi), 0.0))
            what, bound_label = "$\\|\\xi(t)\\|_{P_{cl}}$", f"certified $e^{{-{nu:.4g} t}}\\|\\xi(0^+)\\|_{{P_{{cl}}}}$"
        elif bound is not None:
            P, nu = np.asarray(bound[0], dtype=float), float(bound[1])
            forcing = float(bound[2]) if len(bound) > 2 else 0.0      # observer-robust: the envelope (N2)
            spread = float(bound[3]) if len(bound) > 3 else None      # its route bounded-range: (N3)
            norm = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", e, P, e), 0.0))
            what, bound_label = "$\\|e(t)\\|_P$", f"certified $e^{{-{nu:.4g} t}}\\|e(0^+)\\|_P$"
            if spread is not None:
                bound_label = (f"certified (N3): $\\sqrt{{e^{{-{nu:.4g} t}}\\|e(0)\\|_P^2 + ({forcing:.3g}^2/{nu:.4g} + "
                               f"2 \\cdot {spread:.3g})(1 - e^{{-{nu:.4g} t}})/{nu:.4g}}}$")
            elif forcing:
                bound_label += f" $+ {forcing:.3g}(1 - e^{{-{nu:.4g} t}})/{nu:.4g}$"
        else:
            norm, nu = np.linalg.norm(e, axis=1), None
            what, bound_label = "$\\|e(t)\\|$", None
        if loop_bound is not None or bound is None:
            forcing, spread = 0.0, None
        keep = norm > 0
        if keep.any():
            axes[2].semilogy(t[keep], norm[keep], lw=1.0, label=what)
            if nu is not None and (norm[start] > 0 or forcing):
                decay = np.exp(-nu * (t[start:] - t[start]))
                env = (norm[start] * decay + forcing * (1 - decay) / nu if spread is None else
                       np.sqrt(decay * norm[start] ** 2 + (forcing ** 2 / nu + 2 * spread) * (1 - decay) / nu))
                axes[2].semilogy(t[start:], env, color="k", ls=(0, (5, 3)), lw=1.3, label=bound_label)
            axes[2].set_ylabel("error (log)")
        else:
            axes[2].text(0.5, 0.5, "e(t) = 0 on every row (the observer started on the state)", ha="center",
                         va="center", transform=axes[2].transAxes, fontsize=9)
            axes[2].set_yticks([])
            axes[2].set_ylabel("error")
    for ax in axes:
        handles, _ = ax.get_legend_handles_labels()
        if handles:
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    axes[-1].set_xlabel("$t$")
    if title:
        axes[0].set_title(title)
    fig.tight_layout()
    return fig


def plot_campaign(ratios, *, title: str = "", counterexample=None, counterexample_times=None):
    """The distribution of a campaign's ratio over allowance (<= 1: the bound holds), and a counterexample's
    per-row ratio when there is one.

    Parameters
    ----------
    ratios : sequence of float
        One ratio per example.
    title : str
        The figure's title.
    counterexample : sequence of float, optional
        The shrunk counterexample's per-row ratios.
    counterexample_times : sequence of float, optional
        Their times (the axis is t when given, the row otherwise).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.ticker import MaxNLocator

    cols = 2 if counterexample is not None else 1
    fig = _figure(figsize=(5.5 * cols, 3.8))
    axes = fig.subplots(1, cols, squeeze=False)
    ax = axes[0, 0]
    r = np.asarray([v for v in ratios if np.isfinite(v)], dtype=float)
    if r.size:
        ax.hist(r, bins=min(40, max(5, r.size // 5)), color="C0", alpha=0.8)
    ax.axvline(1.0, color="r", lw=1.2, label="allowance (ratio 1)")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("worst ratio over allowance, per example")
    ax.set_ylabel("examples")
    ax.legend(loc="upper left", fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    if counterexample is not None:
        ax2 = axes[0, 1]
        y = np.asarray(counterexample, dtype=float)
        x = np.asarray(counterexample_times, dtype=float) if counterexample_times is not None else np.arange(y.size)
        ax2.plot(x, y, lw=1.0)
        ax2.axhline(1.0, color="r", lw=1.2)
        ax2.set_xlabel("$t$" if counterexample_times is not None else "row of the counterexample's replay")
        ax2.set_ylabel("ratio over allowance")
        ax2.set_title("shrunk counterexample", fontsize=10)
    fig.tight_layout()
    return fig


def save_figure(fig, stem, formats=("png",), dpi: int = 110) -> list[Path]:
    """Write ``fig`` as ``stem.FORMAT`` for each format.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    stem : str or pathlib.Path
        The path without suffix (a suffix in FIGURE_FORMATS is replaced).
    formats : sequence of str
        Among png, pdf, svg.
    dpi : int
        Resolution of raster formats.

    Returns
    -------
    list of pathlib.Path
    """
    stem = Path(stem)
    if stem.suffix.lstrip(".").lower() in FIGURE_FORMATS:
        stem = stem.with_suffix("")
    out = []
    for fmt in formats:
        path = stem.with_name(f"{stem.name}.{fmt}")
        fig.savefig(path, dpi=dpi)
        out.append(path)
    return out
