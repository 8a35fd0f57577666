"""``workbench simulate`` (contract): the reference Moreau integrator from the command line."""
from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

from ..errors import InputError
from ..text import printable
from .common import Verbosity, common_flags, input_path, write_output

__all__ = ["register", "rational_option", "vector_option", "observer_gains_from_certificate", "controller_from_certificate", "require_same_system"]


def rational_option(text: str, key: str) -> Fraction:
    """An exact option value (``15``, ``1/2``, ``1e-3``) within the doubles' range.

    Parameters
    ----------
    text : str
        The option's text.
    key : str
        The option (named by the error).

    Returns
    -------
    fractions.Fraction

    Raises
    ------
    InputError
        For text that is no rational or leaves the doubles' range.
    """
    from certificates.rationals import RationalParseError, parse_rational

    from ..model.numbers import float_problem
    try:
        q = parse_rational(text)
    except RationalParseError as exc:
        raise InputError(str(exc), key=key) from None
    why = float_problem(q)
    if why:
        raise InputError(why, key=key)
    return q


def _checked_gains(w: dict, keys, path: str) -> None:
    """The gains the integrator will read as doubles are within the numerics' range (exit 2 naming the key)."""
    from ..model.numbers import check_float_range
    for key in keys:
        if key in w:
            check_float_range(w[key], key=f"witness.{key}", file=path)


def vector_option(text: str, key: str) -> list[Fraction]:
    """A comma-separated exact vector option (``--x0 1,1/2``).

    Parameters
    ----------
    text : str
        The option's text.
    key : str
        The option (named by the error).

    Returns
    -------
    list of fractions.Fraction
    """
    return [rational_option(v, key) for v in text.split(",")]


def require_same_system(cert: dict, system, path: str) -> None:
    """Refuse a certificate whose system is not the given one as a canonical system (contract v1.2): every
    matrix, D, the map and the constraint's E and F (the spelling may differ, the system may not).

    Parameters
    ----------
    cert : dict
        The parsed certificate (:func:`certificates.parse_certificate`).
    system : System
        The system given beside it.
    path : str
        The certificate file (for the message).

    Raises
    ------
    InputError
        Naming the first difference.
    """
    from certificates.canonical import differences

    diffs = differences(cert["system"], system.parsed)
    if diffs:
        raise InputError(f"is a certificate for another system: {diffs[0]} differs from {system.source or 'the system'}"
                         f"{' (and ' + str(len(diffs) - 1) + ' more)' if len(diffs) > 1 else ''}; certify this "
                         "system (workbench certify)", file=path, key="system")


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
    from certificates import CertificateFormatError, exact, parse_certificate, read_certificate, verify_certificate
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
    require_same_system(cert, system, path)
    _checked_gains(cert["witness"], ("L", "K"), path)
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
    from certificates import CertificateFormatError, parse_certificate, read_certificate, verify_certificate
    try:
        data = read_certificate(path)
        cert = parse_certificate(data)
    except CertificateFormatError as exc:
        raise InputError(str(exc), file=path) from None
    if cert["design"] != "closed-loop" or cert["witness"] is None:
        raise InputError(f"design {cert['design']!r} (status {cert['status']!r}) carries no controller; give a "
                         "closed-loop certificate with a witness (M, L, K)", file=path, key="design")
    require_same_system(cert, system, path)
    w = cert["witness"]
    _checked_gains(w, ("M", "L", "K"), path)
    return w["M"], w["L"], w["K"], verify_certificate(data)


def _loop_bound(path):
    """(Pcl, nu) of a verified direct-route loop certificate, for the plot (None for the separation route, whose
    storage W is in other coordinates)."""
    from certificates import read_certificate
    data = read_certificate(path)
    w, nu = data.get("witness", {}), data.get("margins", {}).get("decay_rate_lower")
    if w.get("route") != "direct" or nu is None or "Pcl" not in w:
        return None
    return [[float(Fraction(x)) for x in row] for row in w["Pcl"]], float(Fraction(nu))


def _write(traj, args, what: str, bound=None, loop_bound=None) -> int:
    """Write the trajectory (``-o -``: CSV on standard output), the plot if asked, and the summary line."""
    from ..io.trajectories import write_csv, write_trajectory
    from ..progress import phase

    with phase(f"writing {len(traj.t_int)} rows to {printable(args.output)}"):
        where = write_output(args.output, lambda f: write_trajectory(traj, f) if not hasattr(f, "write")
                             else write_csv(traj, f))
    msg = (f"{len(traj.t_int)} rows, {len(traj.jumps)} jumps{what}, largest one-step residual {traj.residual:.2e}; "
           f"wrote {printable(where)}")
    if args.plot:
        from ..io.plots import save_figure
        stem = Path(args.plot)
        formats = [stem.suffix.lstrip(".").lower() or "png"]
        if formats[0] not in ("png", "pdf", "svg"):
            raise InputError(f"{args.plot!r}: the plot's suffix must be .png, .pdf or .svg", key="--plot")
        with phase(f"drawing {printable(args.plot)}"):
            files = save_figure(traj.plot(bound=bound, loop_bound=loop_bound, title=what.strip(" ()") or "simulation"),
                                stem, formats)
        msg += f"; plot {printable(files[0])}"
    if Verbosity.of(args) >= Verbosity.QUIET:
        print(msg, file=sys.stderr if args.output == "-" else sys.stdout)
    return 0


FLAGS = {"h": "--h", "t_end": "--t-end", "theta": "--theta", "u": "--input", "x0": "--x0", "xhat0": "--xhat0",
         "max_steps": "--max-steps"}


def cmd_simulate(args) -> int:
    """``workbench simulate``: the API's parameter names become the flags in messages.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
    """
    import gc

    # One simulation makes few objects and no garbage cycles to speak of (its rows are numpy arrays); Python's cyclic
    # collector still ran full collections while the command imported sympy and numba, 0.17 to 0.35 s of every
    # command on Section 6 (gc.callbacks, 3 full collections).  Paused for the command, restored after it.
    collecting = gc.isenabled()
    gc.disable()
    try:
        return _simulate(args)
    except InputError as exc:
        raise exc.renamed(FLAGS) from None
    finally:
        if collecting:
            gc.enable()


def _simulate(args) -> int:
    from ..io.trajectories import WRITERS
    from ..model.signals import parse_input_spec

    suffix = Path(args.output).suffix.lower() if args.output != "-" else ""
    if suffix and suffix not in WRITERS:
        raise InputError(f"the suffix {suffix!r} names no trajectory format: .csv, .npz or .parquet (no suffix: CSV)",
                         key="-o")
    from ..model.systems import load_system
    from ..simulation import simulate

    system = load_system(input_path(args.system))
    t_end = rational_option(args.t_end, "--t-end")
    h = rational_option(args.h, "--h")
    theta = rational_option(args.theta, "--theta")
    x0 = vector_option(args.x0, "--x0") if args.x0 else None
    xhat0 = vector_option(args.xhat0, "--xhat0") if args.xhat0 else None
    from ..model.signals import noise_from_spec
    noise = noise_from_spec(args.noise, t_end=t_end, dim=system.p) if args.noise else None
    if args.disturbance and system.Bd is None:
        raise InputError("the system has no disturbance channel: add [disturbance] Bd and d_max to its file",
                         key="--disturbance")
    dist = noise_from_spec(args.disturbance, t_end=t_end, dim=system.Bd.shape[1]) if args.disturbance else None
    for key, sig, bound in (("--noise", noise, system.v_max), ("--disturbance", dist, system.d_max)):
        if sig is not None and bound is not None:
            from ..model.signals import sup_norm
            if sup_norm(sig, t_end) > bound * (1 + Fraction(1, 10 ** 5)):
                print(f"workbench simulate: warning: {key} reaches |.| = {float(sup_norm(sig, t_end)):.6g} above the "
                      f"file's bound {float(bound):.6g}: a certified envelope does not cover this run", file=sys.stderr)
    if args.controller:
        if args.observer or (args.input not in (None, "zero")):
            raise InputError("the loop u = M x_hat has no exogenous input and its own observer: give --controller "
                             "without --input and --observer", key="--controller")
        from ..simulation import simulate_loop
        M, L, K, verdict = controller_from_certificate(args.controller, system)
        if not verdict.holds:
            print(f"workbench simulate: warning: {printable(args.controller)} does not verify "
                  f"({'; '.join(c.name for c in verdict.failed)}); simulating anyway", file=sys.stderr)
        perturbed = noise is not None or dist is not None
        what = " (loop u = M x_hat" + (", with noise/disturbance)" if perturbed else ")")
        traj = _kept_on_overflow(lambda: simulate_loop(system, M, L, K, t_end, h, theta=theta, x0=x0, xhat0=xhat0,
                                                       max_steps=args.max_steps, noise=noise, disturbance=dist),
                                 args, what)
        if perturbed and verdict.holds:
            print("workbench simulate: note: the certificate's loop bound is for the unperturbed loop; it is not "
                  "drawn under noise or a disturbance", file=sys.stderr)
        return _write(traj, args, what, loop_bound=_loop_bound(args.controller) if verdict.holds and not perturbed
                      else None)
    if args.input is None:
        raise InputError("--input is required (without --controller)", key="--input")
    u = parse_input_spec(args.input, t_end=t_end, dim=system.m)
    observer, bound = None, None
    if args.observer:
        L, K, verdict = observer_gains_from_certificate(args.observer, system)
        if not verdict.holds:
            print(f"workbench simulate: warning: {printable(args.observer)} does not verify "
                  f"({'; '.join(c.name for c in verdict.failed)}); simulating anyway", file=sys.stderr)
        observer = (L, K)
        bound = _observer_bound(args.observer, system, bool(args.noise or args.disturbance)) if verdict.holds else None
    what = " (plant and observer)" if observer else " (plant)"
    traj = _kept_on_overflow(lambda: simulate(system, u, t_end, h, theta=theta, x0=x0, observer=observer,
                                              xhat0=xhat0, max_steps=args.max_steps, noise=noise,
                                              disturbance=dist), args, what)
    return _write(traj, args, what, bound)


def _kept_on_overflow(run, args, what: str):
    """Run the simulation; when its state leaves the doubles, write the rows before (as the output would have
    been) and re-raise, so that the command says where and exits 1."""
    from ..errors import NonFiniteTrajectory
    try:
        return run()
    except NonFiniteTrajectory as exc:
        if exc.trajectory is not None and len(exc.trajectory.t_int):
            args_kept = type(args)(**{**vars(args), "plot": None, "quiet": True})
            _write(exc.trajectory, args_kept, what)
        raise


def _observer_bound(path, system=None, noisy: bool = False):
    """(P, nu) of a verified observer certificate, for the plot; (P, nu, c) for a noisy run of an observer-robust
    one, c = gamma_v v_max + gamma_d d_max with the system file's bounds (the envelope (N2)), and (P, nu, c, s) on
    its route bounded-range, s = kappa delta v_max (the envelope (N3) of theorems/noise_extended.py)."""
    from certificates import read_certificate
    data = read_certificate(path)
    nu = data.get("margins", {}).get("decay_rate_lower")
    w = data.get("witness", {})
    P = w.get("P")
    if nu is None or P is None:
        return None
    out = ([[float(Fraction(x)) for x in row] for row in P], float(Fraction(nu)))
    if noisy and data.get("design") == "observer-robust" and system is not None:
        c = Fraction(w["gamma_v"]) * (system.v_max or 0) + Fraction(w.get("gamma_d", "0")) * (system.d_max or 0)
        out = out + (float(c),)
        if w.get("route") == "bounded-range":
            out = out + (float(Fraction(w["kappa"]) * Fraction(w["delta"]) * (system.v_max or 0)),)
    return out


def register(sub) -> None:
    """Add the ``simulate`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    s = sub.add_parser("simulate", parents=[common_flags()],
                       help="run the reference Moreau integrator (plant, observer, or the loop)",
                       description="Simulate the plant (and an observer, or the certainty-equivalence loop) with "
                                   "the theta-method Moreau scheme on an exact time grid.  The output's suffix picks "
                                   "its format: .csv (default), .npz, .parquet.  Exit 0: ok; 2: bad input.")
    s.add_argument("system", help="system file (TOML or JSON; - reads standard input)")
    s.add_argument("--input", help="section6[:N=K] | zero | step:T0:AMP | square:AMP:PERIOD | FILE of [[piece]] "
                                   "tables (required without --controller)")
    s.add_argument("--t-end", required=True, help="horizon T (exact: 15, 1/2, 0.25)")
    s.add_argument("--h", required=True, help="step h (exact: 1/1000, 1e-3 means 1/1000)")
    s.add_argument("--observer", metavar="CERT.json", help="certificate holding L (and K): simulate the observer too")
    s.add_argument("--controller", metavar="CERT.json",
                   help="closed-loop certificate: simulate the loop u = M x_hat with its observer")
    s.add_argument("--noise", metavar="SPEC",
                   help="measurement noise v (y = C x + v): random:BOUND[:DWELL[:SEED]] (seeded piecewise-constant, "
                        "|v| <= BOUND) or an input SPEC of p components")
    s.add_argument("--disturbance", metavar="SPEC",
                   help="plant disturbance d (x' = ... + Bd d, the file's [disturbance] Bd), as --noise")
    s.add_argument("--theta", default="1", help="theta of the scheme, in [1/2, 1] (default 1, implicit Euler)")
    s.add_argument("--x0", help="initial plant state, comma-separated (default: the file's [initial] x0)")
    s.add_argument("--xhat0", help="initial observer state, comma-separated (default: [initial] xhat0)")
    s.add_argument("-o", "--output", required=True, metavar="TRAJ.csv",
                   help="trajectory file (.csv, .npz, .parquet; - writes CSV to standard output)")
    s.add_argument("--max-steps", type=int, default=None, metavar="N",
                   help="the most grid steps allowed (default 10,000,000; the trajectory's size limit grows with it)")
    s.add_argument("--plot", metavar="FILE.png",
                   help="also draw the trajectory (.png, .pdf or .svg): states, input, and ||e|| against the "
                        "certified bound when the observer's certificate verifies")
    s.set_defaults(func=cmd_simulate)
