"""Sphinx configuration of the passivity-workbench documentation.

Built in the test suite with warnings as errors (tests/test_docs.py):

    python -m sphinx -W --keep-going -b html docs out/docs

Pages generated from the code so they cannot drift: the CLI reference (from the argument parser), the
mapping kinds (from workbench.model.mappings.MAPPING_KINDS), the design registry (certificates.designs)
and the kernel's limits (certificates.limits).  The notebooks are executed on every build (myst-nb).
"""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

project = "passivity-workbench"
author = "passivity-workbench developers"
copyright = "2026, passivity-workbench developers"

extensions = ["sphinx.ext.autodoc", "numpydoc", "myst_nb"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints"]
html_theme = "alabaster"
html_static_path: list[str] = []
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks = set()
autodoc_default_options = {"members": True, "undoc-members": False}
autodoc_typehints = "none"
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 600
nb_execution_in_temp = True
nb_merge_streams = True
suppress_warnings = ["myst.header"]


def _write(name: str, text: str) -> None:
    out = Path(__file__).with_name("_generated")
    out.mkdir(exist_ok=True)
    path = out / name
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def _cli_reference() -> str:
    from workbench.cli import build_parser
    parser = build_parser()
    parser.prog = "workbench"
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    parts = ["# Command-line reference\n", "Generated from the argument parser (`workbench COMMAND --help` prints the "
             "same).\n", "```text", parser.format_help().rstrip(), "```\n"]
    for name, p in sub.choices.items():
        p.prog = f"workbench {name}"
        parts += [f"## workbench {name}\n", "```text", p.format_help().rstrip(), "```\n"]
    return "\n".join(parts)


def _mapping_kinds() -> str:
    from workbench.model.mappings import MAPPING_KINDS
    rows = ["| kind | graph of rho (each component) | parameters (default, condition) |", "| --- | --- | --- |"]
    for kind, k in MAPPING_KINDS.items():
        params = "; ".join(f"`{n}` ({p.default!r}{', ' + p.condition if p.condition else ''}): {p.meaning}"
                           for n, p in k.params.items()) or "none"
        rows.append(f"| `{kind}` | {k.graph} | {params} |")
    rows.append("| `normal-cone` | rho = N(S(t); .), S(t) = {z : M z + N u(t) + F >= 0} (paper (12)), lure form "
                "only | `M` (r x l, required), `N` (r x m, default 0), `F` (r, default 0) |")
    return "\n".join(rows) + "\n"


def _designs() -> str:
    from certificates.designs import DESIGNS
    rows = ["| design | what it certifies | witness keys (required; optional) | infeasibility certificate |",
            "| --- | --- | --- | --- |"]
    for name, d in DESIGNS.items():
        keys = "<br>".join(f"{'route ' + r + ': ' if r else ''}{', '.join(d.witness_required[r])}; "
                           f"{', '.join(d.witness_optional[r]) or '-'}" for r in d.witness_required)
        rows.append(f"| `{name}` | {d.summary} | {keys} | {d.dual_kind or 'none'} |")
    return "\n".join(rows) + "\n"


def _limits() -> str:
    import certificates.limits as lim
    rows = ["| limit | value |", "| --- | --- |"]
    for name in lim.__all__:
        rows.append(f"| `{name}` | {getattr(lim, name)} |")
    return "\n".join(rows) + "\n"


_write("cli.md", _cli_reference())
_write("mapping_kinds.md", _mapping_kinds())
_write("designs.md", _designs())
_write("limits.md", _limits())


def setup(app):
    """myst-nb writes its executed notebooks to jupyter_execute/ beside the output folder (a fixed path of its own);
    the pages carry copies of their outputs, so the folder is removed after the build unless it was there before."""
    import shutil

    beside = Path(app.outdir).parent / "jupyter_execute"
    existed = beside.exists()

    def tidy(app, exception):
        if exception is None and not existed and beside.exists():
            shutil.rmtree(beside, ignore_errors=True)
    app.connect("build-finished", tidy)
    return {"parallel_read_safe": True}
