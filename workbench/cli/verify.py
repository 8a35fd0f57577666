"""``workbench verify CERT.json [--json]``: recheck any certificate file exactly, whoever wrote it."""
from __future__ import annotations

import json

from ..errors import InputError
from .common import Verbosity, claims_table, common_flags, console, input_path, print_proposition

__all__ = ["register", "cmd_verify"]


def cmd_verify(args) -> int:
    """``workbench verify``: the kernel's verdict on a certificate file.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        0 every claim holds, 1 some claim is false or the file makes none.
    """
    from certificates import KernelError, read_certificate, verify_certificate

    try:
        data = read_certificate(input_path(args.certificate, ".json"))
        verdict = verify_certificate(data)
    except KernelError as exc:
        raise InputError(str(exc), file=args.certificate) from None
    if args.json:
        print(json.dumps({**verdict.to_json(), "certificate": str(args.certificate)}))
    else:
        con = console()
        if Verbosity.of(args) >= Verbosity.NORMAL:
            print_proposition(con, verdict)
            con.print(claims_table(f"{args.certificate}: {verdict.design}, kernel verdict {verdict.status}",
                                   verdict.claims))
            if verdict.status_mismatch:
                con.print(f"note: {verdict.status_mismatch}")
        if verdict.holds:
            con.print(f"{verdict.status}: every claim holds exactly")
        elif verdict.kind == "none":
            con.print(f"no claim: the file records that no certificate was found (or that the design does not apply); "
                      f"its status {verdict.stored_status!r} is the file's own word, which the kernel does not check")
        else:
            con.print("FALSE: " + "; ".join(c.name for c in verdict.failed))
    if verdict.holds and args.expect != "any" and verdict.status != args.expect:
        if not args.json:
            console().print(f"expected {args.expect}, but the file is {verdict.status} (--expect): exit 1")
        return 1
    return 0 if verdict.holds else 1


def register(sub) -> None:
    """Add the ``verify`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    v = sub.add_parser("verify", parents=[common_flags()], help="recheck a certificate file exactly",
                       description="Recheck a certificate file with the exact kernel (rational arithmetic only), "
                                   "whoever wrote it.  Exit 0: every claim holds; 1: a claim is false (named) or the "
                                   "file makes none; 2: unreadable or malformed.")
    v.add_argument("certificate", help="certificate file (JSON; - reads standard input)")
    v.add_argument("--json", action="store_true", help="print the verdict as one JSON object")
    v.add_argument("--expect", choices=("any", "verified", "infeasible"), default="any",
                   help="exit 0 only for this kind of verdict: an infeasibility certificate that holds is exit 0 by "
                        "default (every claim holds); 'verify --expect verified X && deploy' refuses it")
    v.set_defaults(func=cmd_verify)
