"""Every public function and class has a numpydoc docstring: a summary line, a Parameters section when it
takes parameters, a Returns section when it returns something.  Public: top-level names in a module's
``__all__`` (or not starting with ``_``), and their public methods.

Reasoned skip-list:
* the Result-protocol functions of a theorem module (``instances``, ``hypotheses``, ``conclusion``,
  ``check``): their parameters and returns are documented once, in theorems/result.py; each has a summary;
* properties: a summary line (they take no parameters and return what the summary names);
* the Siconos script (run by /usr/bin/python3, not importable by the project) and ``__main__`` modules.
"""
import ast
from pathlib import Path

import pytest
from numpydoc.docscrape import NumpyDocString

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("certificates", "workbench", "theorems", "paper_repro")
PROTOCOL = {"instances", "hypotheses", "conclusion", "check"}
RESULT_MODULES = {"example1", "lemma1", "lemma2", "lemma3", "theorem4", "lemma6", "theorem5", "remark5", "theorem6",
                  "theorem7", "theorem8", "theorem9", "direct_loop"}


def problems_of(path: Path, tree: ast.Module) -> list[str]:
    names = None
    for n in tree.body:
        if isinstance(n, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in n.targets):
            names = set(ast.literal_eval(n.value))
    protocol = path.parent.name == "theorems" and path.stem in RESULT_MODULES
    out = []

    def check(node, qual):
        doc = ast.get_docstring(node)
        if not doc:
            out.append(f"{qual}: no docstring")
            return
        if not doc.strip().split("\n")[0].strip():
            out.append(f"{qual}: no summary line")
        if not isinstance(node, ast.FunctionDef):
            return
        if any(isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list):
            return
        if protocol and node.name in PROTOCOL:
            return
        d = NumpyDocString(doc)
        args = [a.arg for a in node.args.args + node.args.kwonlyargs if a.arg not in ("self", "cls", "draw")]
        if args and not d["Parameters"]:
            out.append(f"{qual}: no Parameters section")
        ret = node.returns
        if ret is not None and not (isinstance(ret, ast.Constant) and ret.value is None) and not d["Returns"]:
            out.append(f"{qual}: no Returns section")

    for n in tree.body:
        if isinstance(n, (ast.FunctionDef, ast.ClassDef)) and not n.name.startswith("_") and \
                (names is None or n.name in names):
            check(n, f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path.name}:{n.name}")
            if isinstance(n, ast.ClassDef):
                for m in n.body:
                    if isinstance(m, ast.FunctionDef) and not m.name.startswith("_"):
                        check(m, f"{path.name}:{n.name}.{m.name}")
    return out


FILES = [f for pkg in PACKAGES for f in sorted((ROOT / pkg).rglob("*.py"))
         if f.name != "__main__.py" and f.name != "siconos_script.py"]


@pytest.mark.parametrize("path", FILES, ids=[str(f.relative_to(ROOT)) for f in FILES])
def test_public_definitions_have_numpydoc_docstrings(path):
    tree = ast.parse(path.read_text())
    assert ast.get_docstring(tree), "no module docstring"
    assert problems_of(path, tree) == []


def test_the_docstring_check_has_teeth(tmp_path):
    f = tmp_path / "m.py"
    f.write_text('"""m."""\n__all__ = ["f", "g", "C"]\n\ndef f(x) -> int:\n    """Only a summary."""\n    return 1\n\n'
                 'def g():\n    return 2\n\nclass C:\n    def h(self, y):\n        """Summary.\n\n        Parameters\n'
                 '        ----------\n        y : int\n            A number.\n        """\n')
    assert problems_of(f, ast.parse(f.read_text())) == [
        "m.py:f: no Parameters section", "m.py:f: no Returns section", "m.py:g: no docstring", "m.py:C: no docstring"]
