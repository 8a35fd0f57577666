"""``workbench repro EXAMPLE --out DIR [--h H] [--t-end T] [--theta TH]`` (contract).

``section6`` reproduces the paper's Figures 4 and 5; ``section6-loop`` goes where the paper stops:
the same plant under u = M x_hat, certified by the direct route (:mod:`paper_repro.section6_loop`).
"""
from __future__ import annotations

__all__ = ["register"]

DEFAULT_T_END = {"section6": "15", "section6-loop": "30", "section6-noise": "60"}


def cmd_repro(args) -> int:
    from certificates.rationals import RationalParseError, parse_rational
    from workbench.errors import InputError

    from . import section6, section6_loop, section6_noise

    t_end_text = args.t_end if args.t_end is not None else DEFAULT_T_END[args.example]
    formats = [f.strip().lower() for f in args.format.split(",") if f.strip()]
    bad = [f for f in formats if f not in ("png", "pdf", "svg")]
    if bad or not formats:
        raise InputError(f"{args.format!r}: formats are png, pdf, svg (comma-separated)", key="--format")
    try:
        h, t_end, theta = (parse_rational(v) for v in (args.h, t_end_text, args.theta))
    except RationalParseError as exc:
        raise InputError(str(exc), key="--h/--t-end/--theta") from None
    from rich.console import Console
    con = Console(stderr=True, highlight=False)
    with con.status(f"reproducing {args.example}") as status:
        if args.example == "section6":
            report = section6.run(args.out, h=h, t_end=t_end, theta=theta,
                                  progress=lambda msg: status.update(msg), formats=formats)
            files = [f"fig{k}.{f}" for k in (4, 5) for f in formats]
        elif args.example == "section6-noise":
            report = section6_noise.run(args.out, h=h, t_end=t_end, progress=lambda msg: status.update(msg),
                                        formats=formats)
            files = [f"fig_noise.{f}" for f in formats]
        else:
            report = section6_loop.run(args.out, h=h, t_end=t_end, progress=lambda msg: status.update(msg),
                                       formats=formats)
            files = [f"fig_loop.{f}" for f in formats] + ["certificate.json"]
    for c in report["claims"]:
        mark = "holds" if c["holds"] else "FAILS"
        print(f"[{mark}] {c['claim']}: {c['reproduced']}")
    if "rates" in report:
        for what, value in report["rates"].items():
            print(f"  rate, {what}: {value}")
    shown = " ".join(f"{args.out}/{f}" for f in files)
    print(f"figures: {shown}; report: {args.out}/report.md, {args.out}/report.json")
    return 0 if report["all_claims_hold"] else 1


def register(sub) -> None:
    """Add the ``repro`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    r = sub.add_parser("repro", help="reproduce the paper's numerical example",
                       description="section6: the paper's Section 6 (Figures 4 and 5, data, exact certificate, "
                                   "claims report).  section6-loop: the same plant under u = M x_hat, which the "
                                   "paper leaves open, certified by the direct route.  section6-noise: the plant "
                                   "with measurement noise |v| <= 1/10, three observers against their certified "
                                   "envelopes (observer-robust).  Exit 0: every checked claim "
                                   "holds; 1: a claim failed; 2: bad input.")
    r.add_argument("example", choices=["section6", "section6-loop", "section6-noise"],
                   help="section6, section6-loop or section6-noise")
    r.add_argument("--out", required=True, metavar="DIR", help="output folder (created; its files are replaced)")
    r.add_argument("--h", default="1/1000", help="step (exact; default 1/1000)")
    r.add_argument("--t-end", default=None, help="horizon (default 15 for section6, 30 for section6-loop, 60 for section6-noise)")
    r.add_argument("--theta", default="1", help="theta of the scheme (section6 only; default 1)")
    r.add_argument("--format", default="png", help="figure formats, comma-separated: png, pdf, svg (default png)")
    r.set_defaults(func=cmd_repro)
