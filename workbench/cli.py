"""The ``workbench`` command line (contract: ``../shared/contract.md``).

Exit codes: 0 success / claim holds; 1 no certificate or a claim is false; 2 bad input
(one line on stderr naming file, key and problem, never a traceback).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from certificates import KernelError

from .errors import InputError, WorkbenchError

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2 (argparse's own convention too)
        self.exit(2, f"{self.prog}: error: {message}\n")


def _console():
    from rich.console import Console
    # markup=False: names, paths, statuses and claim names are user text (or contain brackets), never markup
    return Console(highlight=False, soft_wrap=True, markup=False)


def _free_path(path: Path) -> Path:
    """``path``, or ``path`` with -1, -2, ... so that no existing file is overwritten."""
    if not path.exists():
        return path
    for i in range(1, 10_000):
        cand = path.with_name(f"{path.stem}-{i}{path.suffix}")
        if not cand.exists():
            return cand
    raise InputError("no free file name", file=str(path))


def _claims_table(title: str, claims, margins: dict | None = None):
    from rich.table import Table
    from rich.text import Text
    table = Table(title=Text(title), show_lines=False)
    table.add_column("claim")
    table.add_column("holds", justify="center")
    for c in claims:
        table.add_row(Text(c.name), Text("yes", style="green") if c.holds else Text("NO", style="bold red"))
    if margins:
        for k, v in margins.items():
            table.add_row(Text(f"{k} = {v}"), Text(f"~{float(v):.6g}"))
    return table


def _print_proposition(con, verdict) -> None:
    from rich.text import Text
    prop = verdict.proposition
    con.print(Text(f"proposition: {prop.title}", style="bold"))
    con.print(Text(prop.statement))
    for a in prop.assumptions:
        con.print(Text(f"  assumed (not data in the certificate): {a}"))


def cmd_certify(args) -> int:
    from certificates import format_rational
    from .certify import certify
    from .systems import load_system

    system = load_system(args.system)
    cert = certify(system, args.design)
    out = Path(args.output) if args.output else _free_path(Path(f"{Path(args.system).stem}.{args.design}.cert.json"))
    cert.save(out)
    ok = cert.verified
    if args.json:
        obj = {"status": cert.status, "design": cert.design, "system": str(args.system), "certificate": str(out),
               "claims": [c.to_json() for c in (cert.verdict.claims if cert.verdict else [])],
               "margins": {k: format_rational(v) for k, v in cert.margins.items()},
               "margins_float": {k: float(v) for k, v in cert.margins.items()},
               "provenance": cert.provenance}
        if cert.verdict is not None:
            obj["proposition"] = cert.verdict.proposition.to_json()
        if cert.route:
            obj["route"] = cert.route
        if cert.witness:
            obj["gains"] = {k: [[format_rational(x) for x in r] for r in cert.exact(k)]
                            for k in ("L", "K", "M") if k in cert.witness}
        if cert.constants and ok:
            obj["constants"] = {k: format_rational(v) for k, v in cert.constants.items()}
        print(json.dumps(obj))
    else:
        con = _console()
        con.print(f"{system.summary()}  design={cert.design}")
        if cert.verdict is not None:
            _print_proposition(con, cert.verdict)
            con.print(_claims_table(f"kernel verdict: {cert.status}", cert.verdict.claims, cert.margins))
        else:
            con.print(f"status: {cert.status} (no exact certificate of either kind was found)")
        if cert.witness:
            con.print("   ".join(f"{k} = {cert.float(k).tolist()}" for k in ("L", "K", "M") if k in cert.witness))
        if ok and cert.constants.get("mu") is not None:
            c = cert.constants
            con.print(f"closed loop (Theorem 7): |(x, e)(t)| <= {c['sigma']} |(x, e)(0)| exp(-{c['mu']} t)  "
                      f"(sigma ~{float(c['sigma']):.4g}, mu ~{float(c['mu']):.4g}), beta = {c['beta']}")
        nu = cert.margins.get("decay_rate_lower")
        if ok and nu is not None:
            norm = {"state-feedback": "||x(t)||_Px", "closed-loop": "||xi(t)||_W" if cert.route != "direct"
                    else "||xi(t)||_Pcl"}.get(cert.design, "||e(t)||_P")
            con.print(f"proved: {norm} <= exp(-nu t) {norm.replace('(t)', '(0)')} with nu = {nu} (~{float(nu):.6g})")
        con.print(f"wrote {out}")
    return 0 if (ok and cert.status == "verified") else 1


def cmd_verify(args) -> int:
    from certificates import read_certificate, verify_certificate

    try:
        data = read_certificate(args.certificate)
        verdict = verify_certificate(data)
    except KernelError as exc:
        raise InputError(str(exc), file=args.certificate) from None
    if args.json:
        print(json.dumps({**verdict.to_json(), "certificate": str(args.certificate)}))
    else:
        con = _console()
        _print_proposition(con, verdict)
        con.print(_claims_table(f"{args.certificate}: {verdict.design}, kernel verdict {verdict.status}",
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


def build_parser() -> argparse.ArgumentParser:
    from certificates import DESIGN_NAMES as DESIGNS

    p = _Parser(prog="workbench", description="Observers and certainty-equivalence control for "
                "set-valued Lur'e systems (Brogliato & Heemels), with exact certificates.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    c = sub.add_parser("certify", help="synthesize and exactly verify a certificate")
    c.add_argument("system")
    c.add_argument("--design", required=True, choices=DESIGNS)
    c.add_argument("-o", "--output")
    c.add_argument("--json", action="store_true")
    c.set_defaults(func=cmd_certify)
    v = sub.add_parser("verify", help="recheck a certificate file exactly")
    v.add_argument("certificate")
    v.add_argument("--json", action="store_true")
    v.set_defaults(func=cmd_verify)
    _extra_commands(sub)
    return p


def _extra_commands(sub) -> None:
    """simulate / theorem / repro live in their own modules (registered when present)."""
    for modname in ("workbench.cli_simulate", "workbench.cli_theorem", "paper_repro.cli"):
        try:
            mod = __import__(modname, fromlist=["register"])
        except ModuleNotFoundError as exc:
            if exc.name == modname:
                continue
            raise
        mod.register(sub)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.func(args)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        # the reader went away (``workbench verify --json X | head``): stop quietly, as cat does
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except (InputError, KernelError) as exc:
        print(f"workbench {args.command}: {_one_line(str(exc))}", file=sys.stderr)
        return 2
    except WorkbenchError as exc:
        print(f"workbench {args.command}: {_one_line(str(exc))}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("workbench: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # an internal error still gets one line, not a traceback
        if os.environ.get("WORKBENCH_DEBUG"):
            raise
        print(f"workbench {args.command}: internal error: {type(exc).__name__}: {exc} "
              "(set WORKBENCH_DEBUG=1 for the traceback)", file=sys.stderr)
        return 3


def _one_line(text: str) -> str:
    return " ".join(text.split())


if __name__ == "__main__":
    sys.exit(main())
