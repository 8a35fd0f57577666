"""``workbench certify SYSTEM --design D [-o CERT.json] [--json]``: synthesize, round, recheck exactly."""
from __future__ import annotations

import json
from pathlib import Path

from certificates import DESIGN_NAMES

from .common import claims_table, console, free_path, print_proposition

__all__ = ["register", "cmd_certify"]


def cmd_certify(args) -> int:
    """``workbench certify``: synthesize, round, recheck exactly, write the certificate.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    int
        0 verified, 1 otherwise.
    """
    from certificates import format_rational
    from ..model.systems import load_system
    from ..synthesis import certify

    system = load_system(args.system)
    cert = certify(system, args.design, maximize_rate=args.maximize_rate,
                   route=None if args.route == "auto" else args.route)
    out = Path(args.output) if args.output else free_path(Path(f"{Path(args.system).stem}.{args.design}.cert.json"))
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
        con = console()
        con.print(f"{system.summary()}  design={cert.design}")
        if cert.verdict is not None:
            print_proposition(con, cert.verdict)
            con.print(claims_table(f"kernel verdict: {cert.status}", cert.verdict.claims, cert.margins))
        else:
            con.print(f"status: {cert.status} (no exact certificate of either kind was found)")
        if cert.witness:
            con.print("   ".join(f"{k} = {cert.float(k).tolist()}" for k in ("L", "K", "M") if k in cert.witness))
        if ok and cert.constants.get("mu") is not None:
            c = cert.constants
            con.print(f"closed loop (Theorem 7): |(x, e)(t)| <= {c['sigma']} |(x, e)(0)| exp(-{c['mu']} t)  "
                      f"(sigma ~{float(c['sigma']):.4g}, mu ~{float(c['mu']):.4g}), beta = {c['beta']}")
        for name, r in cert.provenance.get("routes", {}).items():
            what = r.get("why") or (f"rate nu = {r['decay_rate_lower']} (~{r['decay_rate_float']:.4g})"
                                    if r.get("decay_rate_lower") else "no certificate")
            con.print(f"route {name}: {r['status']}: {what}")
        nu = cert.margins.get("decay_rate_lower")
        if ok and nu is not None:
            norm = {"state-feedback": "||x(t)||_Px", "closed-loop": "||xi(t)||_W" if cert.route != "direct"
                    else "||xi(t)||_Pcl"}.get(cert.design, "||e(t)||_P")
            con.print(f"proved: {norm} <= exp(-nu t) {norm.replace('(t)', '(0)')} with nu = {nu} (~{float(nu):.6g})")
        con.print(f"wrote {out}")
    return 0 if (ok and cert.status == "verified") else 1


def register(sub) -> None:
    """Add the ``certify`` command to the parser.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommand parsers.
    """
    c = sub.add_parser("certify", help="synthesize and exactly verify a certificate")
    c.add_argument("system")
    c.add_argument("--design", required=True, choices=DESIGN_NAMES)
    c.add_argument("-o", "--output")
    c.add_argument("--json", action="store_true")
    c.add_argument("--maximize-rate", action="store_true",
                   help="certify the largest P-norm rate nu (Q - 2 nu P >= 0) rather than the largest margin")
    c.add_argument("--route", choices=("auto", "separation", "direct"), default="auto",
                   help="closed-loop only: Theorems 7-9 (separation), Theorem 6 on the loop (direct), or both (auto)")
    c.set_defaults(func=cmd_certify)
