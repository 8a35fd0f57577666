"""``workbench verify CERT.json [--json]``: recheck any certificate file exactly, whoever wrote it."""
from __future__ import annotations

import json

from certificates import KernelError

from ..errors import InputError
from .common import claims_table, console, print_proposition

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
    from certificates import read_certificate, verify_certificate

    try:
        data = read_certificate(args.certificate)
        verdict = verify_certificate(data)
    except KernelError as exc:
        raise InputError(str(exc), file=args.certificate) from None
    if args.json:
        print(json.dumps({**verdict.to_json(), "certificate": str(args.certificate)}))
    else:
        con = console()
        print_proposition(con, verdict)
        con.print(claims_table(f"{args.certificate}: {verdict.design}, kernel verdict {verdict.status}",
                                verdict.claims))
        if verdict.status_mismatch:
            con.print(f"note: {verdict.status_mismatch}")
        if verdict.holds:
            con.print("every claim holds exactly")
        elif verdict.kind == "none":
            con.print("no exact claim: the file records that no certificate was found")
        else:
            con.print("FALSE: " + "; ".join(c.name for c in verdict.failed))
    return 0 if verdict.holds else 1


def register(sub) -> None:
    """Add the ``verify`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    v = sub.add_parser("verify", help="recheck a certificate file exactly")
    v.add_argument("certificate")
    v.add_argument("--json", action="store_true")
    v.set_defaults(func=cmd_verify)
