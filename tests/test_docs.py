"""The documentation site builds with warnings as errors, its notebooks execute (myst-nb, fresh kernel), and the
generated pages carry what the code says: every command and option, every mapping kind, every design."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.docs


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("docs")
    r = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-b", "html", "-q",
                        "-d", str(out / "doctrees"), str(ROOT / "docs"), str(out / "html")],
                       capture_output=True, text=True, timeout=1200)
    warnings = [line for line in r.stderr.splitlines() if "WARNING" in line and "IPKernelApp" not in line
                or "ERROR" in line]
    assert r.returncode == 0 and not warnings, "\n".join(warnings) or r.stderr[-3000:]
    return out / "html"


def _text(path: Path) -> str:
    import html
    return html.unescape(re.sub(r"<[^>]+>", " ", path.read_text()))


def test_notebooks_executed_with_their_figures(site):
    s6 = _text(site / "notebooks" / "section6.html")
    assert "every one holds exactly" in s6 and "'direct'" in s6
    diode = _text(site / "notebooks" / "diode_circuit.html")
    assert "'infeasible'" in diode and "Farkas certificate" in diode and "'verified'" in diode
    assert len(list((site / "_images").glob("*.png"))) >= 3


def test_cli_reference_has_every_command_and_option(site):
    from workbench.cli import build_parser
    text = _text(site / "_generated" / "cli.html")
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, p in sub.choices.items():
        assert f"workbench {name}" in text
        for action in p._actions:
            for opt in action.option_strings:
                assert opt in text, (name, opt)


def test_formats_page_lists_every_mapping_kind_and_design(site):
    from certificates import DESIGN_NAMES
    from workbench.model.mappings import MAPPING_KINDS
    text = _text(site / "formats.html")
    assert all(kind in text for kind in MAPPING_KINDS) and "normal-cone" in text
    assert all(d in text for d in DESIGN_NAMES) and "not-applicable" in text and "MAX_STATES" in text
