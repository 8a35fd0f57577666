"""tools/zoo_checks.py: the per-check table of the bug zoo.  Its summary counts what it says, and end to end on
one campaign a bug the scheme residual catches is flagged by that check, while the clean copy is flagged by none
(the table's negative control)."""
from tool_modules import load_tool

zc = load_tool("zoo_checks")


def test_summary_counts_flags_and_sole_flags():
    s = zc.summary([[], ["scheme"], ["scheme", "accuracy"], ["accuracy"], ["conclusion"]])
    assert s["examples"] == 5 and s["flagged"] == 4
    assert (s["scheme"], s["scheme alone"]) == (2, 1)
    assert (s["accuracy"], s["accuracy alone"]) == (2, 1)
    assert (s["conclusion"], s["conclusion alone"]) == (1, 1)
    assert (s["exact bound"], s["step"], s["error"]) == (0, 0, 0)


def test_a_scheme_bug_is_flagged_by_the_scheme_check_and_the_clean_copy_by_none():
    zoo = zc._zoo()
    bug = next(b for b in zoo.BUGS if b.name == "theta-half")
    flagged = zc.flags_of(zoo, bug, "theorem4", 12)
    clean = zc.flags_of(zoo, None, "theorem4", 12)
    assert len(flagged) >= 12 and len(clean) >= 12
    assert any("scheme" in f for f in flagged), flagged
    assert not any(clean), clean
