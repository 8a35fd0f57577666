"""The kernel's boundary, enforced at the import line (STYLE.md: a small trusted kernel)."""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.kernel
KERNEL = Path(__file__).resolve().parents[2] / "certificates"
ALLOWED_ROOTS = {"sympy", "__future__", "dataclasses", "decimal", "fractions", "json", "pathlib", "re",
                 "typing", "collections", "itertools", "functools", "math", "operator"}
FORBIDDEN = ("numpy", "scipy", "cvxpy", "clarabel", "scs", "control", "workbench", "theorems", "paper_repro")


def _imports(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name.split(".")[0], node.lineno
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            yield node.module.split(".")[0], node.lineno


def test_kernel_imports_only_stdlib_and_sympy():
    files = sorted(KERNEL.glob("*.py"))
    assert files, "kernel files not found"
    bad = [(f.name, mod, line) for f in files for mod, line in _imports(f) if mod not in ALLOWED_ROOTS]
    assert not bad, f"kernel imports outside its boundary: {bad}"


def test_kernel_calls_no_eval():
    for f in KERNEL.glob("*.py"):
        tree = ast.parse(f.read_text())
        names = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
        attrs = {n.func.attr for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)}
        assert not ({"eval", "exec", "sympify", "S"} & (names | attrs)), f.name


def test_importing_the_kernel_loads_no_numerical_package():
    code = ("import sys, certificates, certificates.checks, certificates.files;"
            f"bad=[m for m in {FORBIDDEN!r} if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_boundary_check_has_teeth(tmp_path):
    """Negative control: the scanner does flag a forbidden import."""
    f = tmp_path / "bad.py"
    f.write_text("import numpy as np\nfrom workbench import lmi\n")
    assert {m for m, _ in _imports(f)} - ALLOWED_ROOTS == {"numpy", "workbench"}
