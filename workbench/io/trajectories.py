"""Trajectory writers.  CSV: columns ``t,u...,x1..xn`` and, with an observer, ``xh1..xhn,e1..en``, then
``jump`` (1 on the post-jump row of a jump time, which appears twice)."""
from __future__ import annotations

import numpy as np

__all__ = ["write_csv"]


def write_csv(traj, path) -> None:
    """Write ``traj`` (a :class:`~workbench.simulation.trajectory.Trajectory`) as CSV to ``path``."""
    n = traj.x.shape[1]
    cols = ["t"] + [f"u{i + 1}" for i in range(traj.u.shape[1])] + [f"x{i + 1}" for i in range(n)]
    data = [traj.tf[:, None], traj.u, traj.x]
    if traj.xhat is not None:
        cols += [f"xh{i + 1}" for i in range(n)] + [f"e{i + 1}" for i in range(n)]
        data += [traj.xhat, traj.e]
    cols.append("jump")
    data.append(traj.post_jump.astype(float)[:, None])
    arr = np.hstack(data)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(",".join(cols) + "\n")
        for row, post in zip(arr, traj.post_jump):
            fh.write(",".join(repr(float(v)) for v in row[:-1]) + f",{int(post)}\n")
