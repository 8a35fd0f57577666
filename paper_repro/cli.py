"""``workbench repro section6 --out DIR [--h H] [--t-end T] [--theta TH]`` (contract)."""
from __future__ import annotations


from certificates.rationals import RationalParseError, parse_rational

__all__ = ["register"]


def cmd_repro(args) -> int:
    from workbench.errors import InputError

    from . import section6

    try:
        h, t_end, theta = (parse_rational(v) for v in (args.h, args.t_end, args.theta))
    except RationalParseError as exc:
        raise InputError(str(exc), key="--h/--t-end/--theta") from None
    from rich.console import Console
    con = Console(stderr=True, highlight=False)
    with con.status("reproducing Section 6") as status:
        report = section6.run(args.out, h=h, t_end=t_end, theta=theta,
                              progress=lambda msg: status.update(msg))
    for c in report["claims"]:
        mark = "holds" if c["holds"] else "FAILS"
        print(f"[{mark}] {c['claim']}: {c['reproduced']}")
    print(f"figures: {args.out}/fig4.png {args.out}/fig5.png; report: {args.out}/report.md, {args.out}/report.json")
    return 0 if report["all_claims_hold"] else 1


def register(sub) -> None:
    """Add the ``repro`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    r = sub.add_parser("repro", help="reproduce the paper's numerical example")
    r.add_argument("example", choices=["section6"])
    r.add_argument("--out", required=True)
    r.add_argument("--h", default="1/1000")
    r.add_argument("--t-end", default="15")
    r.add_argument("--theta", default="1")
    r.set_defaults(func=cmd_repro)
