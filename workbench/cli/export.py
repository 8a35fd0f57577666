"""``workbench export --siconos SYSTEM [--observer CERT] --input SPEC --t-end T --h H -o SCRIPT.py``: the
system (and its observer) as a runnable Siconos 4.4 script (:mod:`workbench.crosscheck.siconos_export`)."""
from __future__ import annotations

import sys

from ..errors import InputError
from ..text import printable
from .common import input_path, write_output
from .simulate import observer_gains_from_certificate, rational_option, vector_option

__all__ = ["register"]


def cmd_export(args) -> int:
    from ..crosscheck.siconos_export import siconos_script
    from ..model.signals import parse_input_spec
    from ..model.systems import load_system

    if not args.output.endswith(".py") and args.output != "-":
        raise InputError("the Siconos export is a Python script: give a file name ending in .py (or -)", key="-o")
    system = load_system(input_path(args.system))
    t_end, h, theta = rational_option(args.t_end, "--t-end"), rational_option(args.h, "--h"), rational_option(args.theta, "--theta")
    if not 0 < h <= t_end:
        raise InputError(f"h = {h} must satisfy 0 < h <= T = {t_end}", key="--h")
    u = parse_input_spec(args.input, t_end=t_end, dim=system.m)
    L = K = None
    if args.observer:
        L, K, verdict = observer_gains_from_certificate(args.observer, system)
        if not verdict.holds:
            print(f"workbench export: warning: {printable(args.observer)} does not verify "
                  f"({'; '.join(c.name for c in verdict.failed)}); exporting its gains anyway", file=sys.stderr)
    x0 = vector_option(args.x0, "--x0") if args.x0 else None
    xhat0 = vector_option(args.xhat0, "--xhat0") if args.xhat0 else None
    for key, v in (("--x0", x0), ("--xhat0", xhat0)):
        if v is not None and len(v) != system.n:
            raise InputError(f"has {len(v)} entries; the system has n = {system.n}", key=key)
    text = siconos_script(system, u, t_end=t_end, h=h, theta=theta, x0=x0, L=L, K=K, xhat0=xhat0,
                          source=args.system)

    def write(target):
        if hasattr(target, "write"):
            target.write(text)
        else:
            with open(target, "w") as f:
                f.write(text)

    where = write_output(args.output, write)
    if args.output != "-" and not args.quiet:
        print(f"wrote {where}: {int(round(t_end / h))} Siconos steps of "
              f"{'the plant and observer' if L is not None else 'the plant'}; run it with /usr/bin/python3 {where}",
              file=sys.stderr)
    return 0


def register(sub) -> None:
    """Add the ``export`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    e = sub.add_parser("export", help="write the system (and its observer) as a runnable Siconos script",
                       description="Write an LCS (and, with --observer, its basic observer) as a Python script "
                                   "for Siconos 4.4, the tool the paper's simulations used: the exact data, the "
                                   "input's pieces, and the theta-method time stepping (EulerMoreauOSI).  Run the "
                                   "script with an interpreter that imports siconos (Debian: /usr/bin/python3); it "
                                   "writes the trajectory as CSV.  Exit 0: written; 2: bad input (a map other than "
                                   "complementarity, a D, a malformed file).")
    e.add_argument("system", help="system file (TOML or JSON; - reads standard input)")
    e.add_argument("--siconos", action="store_true", required=True,
                   help="the target (Siconos 4.4; the only one so far, required so later targets stay explicit)")
    e.add_argument("--input", default="zero", help="the input SPEC, as for simulate (default zero)")
    e.add_argument("--t-end", required=True, help="horizon T (exact)")
    e.add_argument("--h", required=True, help="step h (exact)")
    e.add_argument("--theta", default="1", help="theta of EulerMoreauOSI (default 1)")
    e.add_argument("--observer", metavar="CERT.json", help="a certificate holding L (and K): export the observer too")
    e.add_argument("--x0", help="initial plant state, comma-separated (default: the file's [initial] x0)")
    e.add_argument("--xhat0", help="initial observer state, comma-separated (default: [initial] xhat0)")
    e.add_argument("-o", "--output", required=True, metavar="SCRIPT.py", help="the script to write (- for stdout)")
    e.add_argument("-q", "--quiet", action="store_true", help="no summary line on stderr")
    e.set_defaults(func=cmd_export)
