"""The import graph of the project, read from the source: no cycles between modules (module-level and
function-level imports alike), no private name imported from another module, and each layer importing
only the layers below it (README, "Layers").  A negative control shows the scanner sees each kind."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("certificates", "workbench", "theorems", "paper_repro")
# workbench's layers: a package may import only these (besides itself and the kernel)
ALLOWED = {
    "workbench.errors": set(),
    "workbench.text": set(),
    "workbench.blas": set(),
    "workbench.progress": set(),      # phases of long work: imports nothing, anything may announce one
    "workbench.model": {"workbench.errors", "workbench.text"},
    "workbench.synthesis": {"workbench.errors", "workbench.text", "workbench.model", "workbench.progress"},
    "workbench.simulation": {"workbench.errors", "workbench.text", "workbench.blas", "workbench.model", "workbench.io",
                             "workbench.progress"},
    "workbench.io": {"workbench.errors", "workbench.text", "workbench.model"},
    "workbench.strategies": {"workbench.errors", "workbench.text", "workbench.model"},
    "workbench.crosscheck": {"workbench.errors", "workbench.text", "workbench.model", "workbench.shipped"},
    "workbench.shipped": set(),
    # the exact event-driven oracle is independent of the time-stepping code it judges (issue 14)
    "workbench.oracle": {"workbench.errors", "workbench.text", "workbench.blas", "workbench.model"},
}


def _modules():
    out = {}
    for pkg in PACKAGES:
        for f in (ROOT / pkg).rglob("*.py"):
            parts = list(f.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = f
    return out


MODULES = _modules()


def _imports(name: str, path: Path):
    """(imported module, imported names, line) for every import of ``name``."""
    tree = ast.parse(path.read_text())
    is_pkg = path.name == "__init__.py"
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, [], node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = base[:len(base) - node.level + 1]
                mod = ".".join(anchor + ([node.module] if node.module else []))
            else:
                mod = node.module
            names = [a.name for a in node.names]
            yield mod, names, node.lineno


def _edges():
    edges = {m: set() for m in MODULES}
    for name, path in MODULES.items():
        for mod, names, _ in _imports(name, path):
            targets = [f"{mod}.{n}" for n in names if f"{mod}.{n}" in MODULES] or [mod]
            for t in targets:
                while t and t not in MODULES:
                    t = t.rpartition(".")[0]
                if t and t != name:
                    edges[name].add(t)
    return edges


def _cycles(edges):
    """Strongly connected components with more than one module (Tarjan, recursive: the graph is small)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def _is_package_of(pkg: str, mod: str) -> bool:
    return mod == pkg or mod.startswith(pkg + ".")


def test_no_import_cycles():
    edges = {m: {t for t in ts if not _is_package_of(m, t)} for m, ts in _edges().items()}   # a package may import its own submodules
    assert _cycles(edges) == []


def test_no_private_names_across_modules():
    bad = []
    for name, path in MODULES.items():
        for mod, names, line in _imports(name, path):
            if mod is None or not any(mod == p or mod.startswith(p + ".") for p in PACKAGES):
                continue
            private = [n for n in names if n.startswith("_") and n != "__version__"]
            parts = mod.split(".")
            first = next((i for i, part in enumerate(parts) if part.startswith("_") and part != "__main__"), None)
            # a private module is private to its package: its package's own modules may import it
            private_module = first is not None and not name.startswith(".".join(parts[:first]) + ".") \
                and name != ".".join(parts[:first])
            if (private or private_module) and mod != name:
                bad.append(f"{path.relative_to(ROOT)}:{line} from {mod} import {', '.join(names)}")
    assert bad == []


def test_layers_import_only_what_is_below_them():
    bad = []
    for name, targets in _edges().items():
        layer = next((lay for lay in ALLOWED if _is_package_of(lay, name)), None)
        for t in targets:
            if t.startswith("certificates") or t.split(".")[0] not in PACKAGES:
                continue
            if name.startswith("certificates"):
                bad.append(f"{name} -> {t} (the kernel imports nothing of the project)")
            elif layer is not None and not _is_package_of(layer, t) and not any(_is_package_of(a, t) for a in ALLOWED[layer]):
                bad.append(f"{name} -> {t}")
            elif name.startswith("workbench") and not name.startswith("workbench.cli") and \
                    t.split(".")[0] in ("theorems", "paper_repro"):
                bad.append(f"{name} -> {t} (only the command line sits above theorems and paper_repro)")
            elif name.split(".")[0] in ("theorems", "paper_repro") and t.startswith("workbench.cli"):
                bad.append(f"{name} -> {t}")
    assert bad == []


def test_only_the_kernel_builds_verdicts():
    """The Ledger (the one builder of verdicts) and the kernel key are used inside certificates/ only."""
    bad = []
    for name, path in MODULES.items():
        if name.startswith("certificates"):
            continue
        for mod, names, line in _imports(name, path):
            if mod and mod.startswith("certificates") and ({"Ledger", "_KERNEL"} & set(names)):
                bad.append(f"{path.relative_to(ROOT)}:{line}")
        if "Ledger(" in path.read_text() or "Verdict(" in path.read_text():
            bad.append(f"{path.relative_to(ROOT)}: builds a verdict")
    assert bad == []


def test_the_scanner_has_teeth(tmp_path, monkeypatch):
    """Negative control: a two-module cycle and a private import are found."""
    pkg = tmp_path / "workbench" / "model"
    pkg.mkdir(parents=True)
    (pkg / "a.py").write_text("from .b import _hidden\n")
    (pkg / "b.py").write_text("from . import a\nfrom workbench.synthesis import certify\n")
    names = {"workbench.model.a": pkg / "a.py", "workbench.model.b": pkg / "b.py"}
    found = {n: list(_imports(n, p)) for n, p in names.items()}
    assert ("workbench.model.b", ["_hidden"], 1) in found["workbench.model.a"]
    monkeypatch.setattr(__import__(__name__), "MODULES", names)
    edges = _edges()
    assert _cycles(edges) == [["workbench.model.a", "workbench.model.b"]]


INTEGRATOR_PACKAGES = ("workbench.simulation",)


def _integrator_constants(modules):
    """(module, line, name) for every upper-case constant the theorem harness takes from the integrator."""
    out = []
    for name, path in modules.items():
        if not name.startswith("theorems"):
            continue
        for mod, names, line in _imports(name, path):
            if mod and any(_is_package_of(p, mod) for p in INTEGRATOR_PACKAGES):
                out += [(name, line, n) for n in names if n.isupper() or (n.upper() == n and "_" in n)]
    return out


def test_the_harness_tolerances_are_its_own():
    """Issue 14: the campaigns judge the integrator, so no tolerance of theirs may come from it (a looser
    one-step solver would loosen its own check).  Constants from workbench.simulation are refused."""
    assert _integrator_constants(MODULES) == []


def test_the_tolerance_scanner_has_teeth(tmp_path):
    """Negative control: a theorem module importing SOLVER_TOL from the integrator is found."""
    f = tmp_path / "lemma9.py"
    f.write_text("from workbench.simulation.stepsolver import SOLVER_TOL, StepSolver\n")
    assert _integrator_constants({"theorems.lemma9": f}) == [("theorems.lemma9", 1, "SOLVER_TOL")]


# issue 24: the oracle builds maps and inputs by its own code; from the model it may take the file parser only
ORACLE_MAY_TAKE = {"workbench.model.mappings": {"mapping_parameters", "component_specs"},
                   "workbench.model.numbers": {"exact_number"}}


def _oracle_model_imports(modules):
    """(module, line, what) for every name the oracle (and the scheme check) takes from workbench.model beyond
    the parser."""
    out = []
    for name, path in modules.items():
        if not (name.startswith("workbench.oracle") or name == "theorems.scheme"):
            continue
        for mod, names, line in _imports(name, path):
            if not mod or not _is_package_of("workbench.model", mod):
                continue
            allowed = ORACLE_MAY_TAKE.get(mod, set())
            out += [(name, line, f"{mod}.{n}") for n in names if n not in allowed] if names else [(name, line, mod)]
    return out


def test_the_oracle_shares_only_the_parser_with_the_model():
    """A wrong map constructor or input helper must not reach the oracle: its graphs come from the formats'
    definitions (workbench.oracle.reading), its inputs from their data."""
    assert _oracle_model_imports(MODULES) == []


def test_the_oracle_boundary_scanner_has_teeth(tmp_path):
    """Negative control: importing a map constructor into the oracle is found."""
    f = tmp_path / "bad.py"
    f.write_text("from ..model.mappings import sign, mapping_parameters\nimport workbench.model.signals\n")
    found = _oracle_model_imports({"workbench.oracle.bad": f})
    assert sorted(w for _, _, w in found) == ["workbench.model.mappings.sign", "workbench.model.signals"]
