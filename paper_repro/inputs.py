"""What the figure and claims scripts read: the data folder's files, the certificate rechecked by the kernel
before anything is drawn or claimed from it."""
from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from certificates import read_certificate, verify_certificate

__all__ = ["checked_certificate", "trajectory", "data"]


def checked_certificate(out) -> tuple[dict, object]:
    """(certificate data, the kernel's verdict) of out/certificate.json; refuses an unverified one.

    Parameters
    ----------
    out : str or pathlib.Path
        The reproduction's folder.

    Returns
    -------
    tuple

    Raises
    ------
    RuntimeError
        If the kernel does not verify the certificate.
    """
    cert = read_certificate(Path(out) / "certificate.json")
    verdict = verify_certificate(cert)
    if not verdict.holds:
        raise RuntimeError("certificate.json does not verify: " + "; ".join(c.name for c in verdict.failed))
    return cert, verdict


def trajectory(out) -> SimpleNamespace:
    """out/trajectory.csv as arrays named like a Trajectory's: tf, t_exact, u, x, xhat, e, p, phat, post_jump.

    Parameters
    ----------
    out : str or pathlib.Path
        The reproduction's folder.

    Returns
    -------
    types.SimpleNamespace
    """
    from workbench.io.trajectories import read_csv
    c = read_csv(Path(out) / "trajectory.csv")
    stack = lambda prefix: np.stack([c[k] for k in sorted((k for k in c if k[:len(prefix)] == prefix
                                                            and k[len(prefix):].isdigit()), key=lambda k: int(k[len(prefix):]))], 1)
    return SimpleNamespace(tf=c["t"], t_exact=c["t_exact"], u=stack("u"), x=stack("x"), xhat=stack("xh"), e=stack("e"),
                           p=stack("p"), phat=stack("ph"), post_jump=c["jump"])


def data(out) -> dict:
    """out/data.json.

    Parameters
    ----------
    out : str or pathlib.Path
        The reproduction's folder.

    Returns
    -------
    dict
    """
    return json.loads((Path(out) / "data.json").read_text())


def margins(cert: dict) -> dict:
    """The certificate's margins as Fractions."""
    return {k: Fraction(v) for k, v in cert["margins"].items()}
