"""Mutation testing of the trusted kernel (``certificates/``): how much of the kernel do its tests pin?

    python tools/mutate_kernel.py [--workers 2] [--only FILE [--lines A-B]] [--extended] [--report out/mutation.json]

Each mutant changes one thing in one kernel file; the kernel's own tests (``tests/certificates``) run
against it and must fail ("killed").  Operators (the set of the issue-9 review, plus --extended):

* ``compare``  a comparison flipped at its boundary or negated: < <=, > >=, == !=, is / is not, in / not in;
* ``boolop``   ``and`` <-> ``or``;  ``not`` dropped;
* ``constant`` an integer constant 0 -> 1, 1 -> 0, c -> c + 1; True <-> False;
* ``force``    a claim forced to hold: ``v.add(name, condition)`` -> ``v.add(name, True)``;
* ``delete``   a claim deleted: the ``v.add(...)`` statement removed;
* ``raise``    a ``raise`` statement removed;
* ``arith`` (--extended) ``+`` <-> ``-``, ``*`` <-> ``/``.

``--only FILE --lines A-B`` runs the mutants whose node starts on lines A to B of that file: after a change to a
few lines, or to re-run mutants a run may have judged on a copy taken mid-edit (2026-12-25).

A mutant runs in a scratch folder holding the mutated copy of ``certificates/`` and a link to ``tests/``,
with ``python -m pytest tests/certificates -x``; the scratch folder comes first on ``sys.path`` (the
editable install's finder sits after the path finder), so the tests import the mutant.  A run that
times out counts as killed (the tests noticed).  Survivors are listed with file, line and what changed;
the ones judged equivalent (no test can tell them apart) are explained in ``tools/equivalent_mutants.md``.

Why not mutmut: mutmut 3 rewrites every function into a trampoline and runs the tests inside its own
``mutants/`` tree; its operator set is not the review's (it has no forced or deleted claims), and the
kernel is 1000 lines: an AST pass with the review's operators is short, exact and reproducible.
"""
from __future__ import annotations

import argparse
import ast
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
KERNEL = ROOT / "certificates"

_FLIP = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt, ast.Eq: ast.NotEq, ast.NotEq: ast.Eq,
         ast.Is: ast.IsNot, ast.IsNot: ast.Is, ast.In: ast.NotIn, ast.NotIn: ast.In}
_ARITH = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult}


@dataclass
class Mutant:
    file: str
    index: int
    line: int
    operator: str
    what: str
    killed: bool | None = None
    seconds: float = 0.0


def _is_docstring(node, parent) -> bool:
    return (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str))


def _is_claim_call(node) -> bool:
    return (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "add"
            and len(node.args) >= 2)


class _Sites(ast.NodeVisitor):
    """Enumerate mutation sites in a fixed order (the same order the applier uses)."""

    def __init__(self, extended: bool):
        self.extended = extended
        self.sites: list[tuple[ast.AST, str, str, object]] = []   # (node, operator, description, payload)
        self._skip: set[int] = set()

    def generic_visit(self, node):
        for field, value in ast.iter_fields(node):
            if isinstance(value, list):
                for item in value:
                    if isinstance(item, ast.AST):
                        self.visit(item)
            elif isinstance(value, ast.AST):
                self.visit(value)

    def visit_Assign(self, node):
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            return
        self.generic_visit(node)

    def visit_ImportFrom(self, node):
        return

    def visit_Import(self, node):
        return

    def visit_arg(self, node):
        return

    def visit_Expr(self, node):
        if _is_docstring(node, None):
            return
        if _is_claim_call(node.value):
            self.sites.append((node, "delete", f"delete claim {ast.unparse(node.value.args[0])[:60]}", None))
        self.generic_visit(node)

    def visit_Call(self, node):
        if _is_claim_call(node):
            self.sites.append((node, "force", f"force claim {ast.unparse(node.args[0])[:60]} to hold", None))
        self.generic_visit(node)

    def visit_Raise(self, node):
        self.sites.append((node, "raise", "delete raise", None))
        self.generic_visit(node)

    def visit_Compare(self, node):
        for k, op in enumerate(node.ops):
            new = _FLIP.get(type(op))
            if new is not None:
                self.sites.append((node, "compare", f"{type(op).__name__} -> {new.__name__}", (k, new)))
        self.generic_visit(node)

    def visit_BoolOp(self, node):
        new = ast.Or if isinstance(node.op, ast.And) else ast.And
        self.sites.append((node, "boolop", f"{type(node.op).__name__} -> {new.__name__}", new))
        self.generic_visit(node)

    def visit_UnaryOp(self, node):
        if isinstance(node.op, ast.Not):
            self.sites.append((node, "boolop", "drop not", None))
        self.generic_visit(node)

    def visit_BinOp(self, node):
        if self.extended and type(node.op) in _ARITH:
            new = _ARITH[type(node.op)]
            self.sites.append((node, "arith", f"{type(node.op).__name__} -> {new.__name__}", new))
        self.generic_visit(node)

    def visit_JoinedStr(self, node):
        return                                                    # f-strings are messages, not logic

    def visit_Constant(self, node):
        v = node.value
        if isinstance(v, bool):
            self.sites.append((node, "constant", f"{v} -> {not v}", not v))
        elif isinstance(v, int):
            new = 1 if v == 0 else (0 if v == 1 else v + 1)
            self.sites.append((node, "constant", f"{v} -> {new}", new))


class _Apply(ast.NodeTransformer):
    def __init__(self, target, operator, payload):
        self.target, self.operator, self.payload = target, operator, payload

    def visit(self, node):
        if node is self.target:
            return self._mutate(node)
        return super().visit(node)

    def _mutate(self, node):
        op, pay = self.operator, self.payload
        if op == "delete" or op == "raise":
            return ast.copy_location(ast.Pass(), node)
        if op == "force":
            node.args[1] = ast.copy_location(ast.Constant(True), node.args[1])
            return node
        if op == "compare":
            k, new = pay
            node.ops[k] = new()
            return node
        if op == "boolop":
            if isinstance(node, ast.UnaryOp):
                return node.operand
            node.op = pay()
            return node
        if op == "arith":
            node.op = pay()
            return node
        if op == "constant":
            return ast.copy_location(ast.Constant(pay), node)
        raise ValueError(op)


def mutants_of(path: Path, extended: bool) -> list[tuple[Mutant, str]]:
    """Every mutant of one file: (description, mutated source)."""
    source = path.read_text()
    sites = _Sites(extended)
    sites.visit(ast.parse(source))
    out = []
    for index in range(len(sites.sites)):
        tree = ast.parse(source)
        fresh = _Sites(extended)
        fresh.visit(tree)
        node, operator, what, payload = fresh.sites[index]
        mutated = _Apply(node, operator, payload).visit(tree)
        ast.fix_missing_locations(mutated)
        out.append((Mutant(path.name, index, getattr(node, "lineno", 0), operator, what), ast.unparse(mutated)))
    return out


def lines_span(text: str) -> tuple[int, int]:
    """``"A-B"`` (or ``"A"``) as the inclusive line range (A, B); ValueError for anything else."""
    m = re.fullmatch(r"(\d+)(?:-(\d+))?", text)
    lo = int(m.group(1)) if m else 0
    hi = int(m.group(2) or lo) if m else 0
    if lo < 1 or hi < lo:
        raise ValueError(f"{text!r} is not a line range A-B with 1 <= A <= B")
    return lo, hi


def on_lines(todo: list, span: tuple[int, int]) -> list:
    """The (mutant, source) pairs of ``todo`` whose mutated node starts on a line of ``span`` (inclusive)."""
    lo, hi = span
    return [x for x in todo if lo <= x[0].line <= hi]


def run_mutant(m: Mutant, source: str, timeout: float) -> Mutant:
    with tempfile.TemporaryDirectory(prefix="mutant-") as tmp:
        t = Path(tmp)
        shutil.copytree(KERNEL, t / "certificates", ignore=shutil.ignore_patterns("__pycache__"))
        (t / "certificates" / m.file).write_text(source)
        os.symlink(ROOT / "tests", t / "tests")
        env = {**os.environ, "HYPOTHESIS_PROFILE": "mutation", "PYTHONDONTWRITEBYTECODE": "1"}
        t0 = time.perf_counter()
        try:
            r = subprocess.run([sys.executable, "-m", "pytest", "tests/certificates", "-x", "-q", "-p", "no:cacheprovider",
                                "-p", "no:randomly", "--no-header"], cwd=t, env=env, capture_output=True, text=True,
                               timeout=timeout)
            m.killed = r.returncode != 0
        except subprocess.TimeoutExpired:
            m.killed = True
        m.seconds = round(time.perf_counter() - t0, 2)
    return m


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", help="one kernel file, e.g. control.py")
    ap.add_argument("--lines", help="with --only: the mutants on lines A-B of that file (to re-run some, e.g. 260-280)")
    ap.add_argument("--extended", action="store_true", help="also mutate arithmetic")
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--report", default=str(ROOT / "out" / "mutation.json"))
    args = ap.parse_args(argv)
    span = None
    if args.lines:                  # refused before the mutants are built (all of them take about 20 s)
        if not args.only:
            ap.error("--lines needs --only FILE")
        try:
            span = lines_span(args.lines)
        except ValueError as exc:
            ap.error(f"--lines: {exc}")
    files = [KERNEL / args.only] if args.only else sorted(p for p in KERNEL.glob("*.py"))
    todo = [x for f in files for x in mutants_of(f, args.extended)]
    if span is not None:
        todo = on_lines(todo, span)
    print(f"{len(todo)} mutants of {len(files)} kernel files", flush=True)
    done = []
    with ThreadPoolExecutor(max_workers=args.workers) as pool:
        for k, m in enumerate(pool.map(lambda x: run_mutant(x[0], x[1], args.timeout), todo), 1):
            done.append(m)
            if not m.killed:
                print(f"  survived: {m.file}:{m.line} {m.operator}: {m.what}", flush=True)
            if k % 50 == 0:
                print(f"  {k}/{len(todo)}", flush=True)
    killed = sum(m.killed for m in done)
    by_file = {}
    for m in done:
        f = by_file.setdefault(m.file, [0, 0])
        f[0] += m.killed
        f[1] += 1
    print(f"killed {killed} of {len(done)}: {100 * killed / max(1, len(done)):.1f}%")
    for f, (k, n) in sorted(by_file.items()):
        print(f"  {f}: {k}/{n}")
    Path(args.report).parent.mkdir(parents=True, exist_ok=True)
    Path(args.report).write_text(json.dumps({"killed": killed, "total": len(done), "by_file": by_file,
                                             "survivors": [asdict(m) for m in done if not m.killed]}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
