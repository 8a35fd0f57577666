"""``workbench simulate`` (contract): the reference Moreau integrator from the command line."""
from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

from certificates import CertificateFormatError, exact, parse_certificate, read_certificate, verify_certificate
from certificates.rationals import RationalParseError, parse_rational

from ..errors import InputError

__all__ = ["register", "observer_gains_from_certificate", "controller_from_certificate"]


def _rational(text: str, key: str) -> Fraction:
    try:
        return parse_rational(text)
    except RationalParseError as exc:
        raise InputError(str(exc), key=key) from None


def _vector(text: str, key: str) -> list[Fraction]:
    return [_rational(v, key) for v in text.split(",")]


def observer_gains_from_certificate(path: str, system) -> tuple[list, list, object]:
    """L and K of a certificate file, after checking that it is for this system; and the kernel's verdict.

    Parameters
    ----------
    path : str
        The certificate file.
    system : System
        The system being simulated.

    Returns
    -------
    tuple
        (L rows, K rows, verdict).

    Raises
    ------
    InputError
        For a malformed file, a certificate without observer gains, or another system.
    """
    try:
        data = read_certificate(path)
        cert = parse_certificate(data)
    except CertificateFormatError as exc:
        raise InputError(str(exc), file=path) from None
    if cert["witness"] is None:
        raise InputError(f"status {cert['status']!r} carries no observer gains", file=path, key="witness")
    if "L" not in cert["witness"]:
        raise InputError(f"design {cert['design']!r} carries no observer gains (L, K); give an observer or "
                         "closed-loop certificate", file=path, key="witness.L")
    for key in ("A", "G", "H", "C"):
        if not exact.equal(cert["system"][key], getattr(system, key)):
            raise InputError(f"differs from the system file's {key}", file=path, key=f"system.{key}")
    verdict = verify_certificate(data)
    w = cert["witness"]
    return exact.rows_of(w["L"]), exact.rows_of(w["K"]), verdict


def controller_from_certificate(path: str, system) -> tuple:
    """M, L and K of a closed-loop certificate file for this system, and the kernel's verdict.

    Parameters
    ----------
    path : str
        The certificate file (design closed-loop).
    system : System
        The plant being simulated.

    Returns
    -------
    tuple
        (M, L, K, verdict), the gains exact.

    Raises
    ------
    InputError
        For a malformed file, another design, or another system.
    """
    try:
        data = read_certificate(path)
        cert = parse_certificate(data)
    except CertificateFormatError as exc:
        raise InputError(str(exc), file=path) from None
    if cert["design"] != "closed-loop" or cert["witness"] is None:
        raise InputError(f"design {cert['design']!r} (status {cert['status']!r}) carries no controller; give a "
                         "closed-loop certificate with a witness (M, L, K)", file=path, key="design")
    for key in ("A", "B", "G", "H", "C", "E"):
        if not exact.equal(cert["system"][key], getattr(system, key)):
            raise InputError(f"differs from the system file's {key}", file=path, key=f"system.{key}")
    w = cert["witness"]
    return w["M"], w["L"], w["K"], verify_certificate(data)


def cmd_simulate(args) -> int:
    from ..model.signals import parse_input_spec
    from ..model.systems import load_system
    from ..simulation import simulate

    system = load_system(args.system)
    t_end = _rational(args.t_end, "--t-end")
    h = _rational(args.h, "--h")
    theta = _rational(args.theta, "--theta")
    x0 = _vector(args.x0, "--x0") if args.x0 else None
    xhat0 = _vector(args.xhat0, "--xhat0") if args.xhat0 else None
    if args.controller:
        if args.observer or (args.input not in (None, "zero")):
            raise InputError("the loop u = M x_hat has no exogenous input and its own observer: give --controller "
                             "without --input and --observer", key="--controller")
        from ..simulation import simulate_loop
        M, L, K, verdict = controller_from_certificate(args.controller, system)
        if not verdict.holds:
            print(f"workbench simulate: warning: {args.controller} does not verify "
                  f"({'; '.join(c.name for c in verdict.failed)}); simulating anyway", file=sys.stderr)
        traj = simulate_loop(system, M, L, K, t_end, h, theta=theta, x0=x0, xhat0=xhat0)
        out = Path(args.output)
        traj.to_csv(out)
        print(f"{len(traj.t)} rows, {len(traj.jumps)} jumps (loop u = M x_hat), largest one-step residual "
              f"{traj.residual:.2e}; wrote {out}")
        return 0
    if args.input is None:
        raise InputError("--input is required (without --controller)", key="--input")
    u = parse_input_spec(args.input, t_end=t_end, dim=system.m)
    observer = None
    if args.observer:
        L, K, verdict = observer_gains_from_certificate(args.observer, system)
        if not verdict.holds:
            print(f"workbench simulate: warning: {args.observer} does not verify "
                  f"({'; '.join(c.name for c in verdict.failed)}); simulating anyway", file=sys.stderr)
        observer = (L, K)
    traj = simulate(system, u, t_end, h, theta=theta, x0=x0, observer=observer, xhat0=xhat0)
    out = Path(args.output)
    traj.to_csv(out)
    print(f"{len(traj.t)} rows, {len(traj.jumps)} jumps, largest one-step residual {traj.residual:.2e}; "
          f"wrote {out}")
    return 0


def register(sub) -> None:
    """Add the ``simulate`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    s = sub.add_parser("simulate", help="run the reference Moreau integrator (plant, and observer)")
    s.add_argument("system")
    s.add_argument("--input", help="section6[:N=K] | zero | step:T0:AMP | square:AMP:PERIOD | FILE")
    s.add_argument("--t-end", required=True)
    s.add_argument("--h", required=True)
    s.add_argument("--observer", help="certificate file holding L (and K)")
    s.add_argument("--controller", help="closed-loop certificate: simulate the loop u = M x_hat with its observer")
    s.add_argument("--theta", default="1")
    s.add_argument("--x0")
    s.add_argument("--xhat0")
    s.add_argument("-o", "--output", required=True)
    s.set_defaults(func=cmd_simulate)
