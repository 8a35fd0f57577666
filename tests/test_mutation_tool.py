"""tools/mutate_kernel.py's selection of mutants by line (``--only FILE --lines A-B``), used to re-run the mutants
of a few lines after a change instead of the whole hour-long run."""
import pytest
from tool_modules import load_tool

mk = load_tool("mutate_kernel")


def test_a_line_range_is_read_inclusive():
    assert mk.lines_span("260-280") == (260, 280)
    assert mk.lines_span("7") == (7, 7)


@pytest.mark.parametrize("text", ["9-3", "0-2", "x", "3-", "-3"])
def test_a_range_that_is_not_one_is_refused(text):
    with pytest.raises(ValueError):
        mk.lines_span(text)


def test_the_mutants_of_the_lines_and_no_others(tmp_path):
    src = tmp_path / "m.py"
    src.write_text("def f(a, b):\n    if a < b:\n        return 0\n    return a == b\n")
    every = mk.mutants_of(src, False)
    kept = mk.on_lines(every, (2, 3))
    assert {m.line for m, _ in kept} == {2, 3}
    assert len(kept) == sum(1 for m, _ in every if m.line in (2, 3)) and len(kept) < len(every)
    assert all("a == b" in text for _, text in kept)     # line 4 unmutated in every kept source
