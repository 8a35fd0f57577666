"""Every way a certificate file can be malformed, one row per refusal in certificates/files.py, with the key
the message must name; and the limits as boundary pairs (accepted on the limit, refused one past it)."""
import copy
import json

import pytest

from certificates import (CertificateFormatError, LimitError, exact, parse_certificate, parse_json, read_certificate,
                          verify_certificate)
from certificates.errors import KernelError, MatrixShapeError, RationalParseError
from certificates.limits import MAX_CHANNELS, MAX_DEPTH, MAX_DIGITS, MAX_MULTIPLIERS, MAX_STATES

from corpus import (direct_lcs, example1_basic_infeasible, relay_robust_extended, remark5_feedthrough, section6_basic,
                    section6_robust, separation_lcs, state_feedback_with_E)

pytestmark = pytest.mark.kernel


def _set(path, value):
    def mutate(c):
        obj = c
        for k in path[:-1]:
            obj = obj[k]
        obj[path[-1]] = value
    return mutate


def _pop(*path):
    def mutate(c):
        obj = c
        for k in path[:-1]:
            obj = obj[k]
        obj.pop(path[-1])
    return mutate


def _lure(mapping, **extra):
    """Section 6's plant as a lure system without B and E, with ``mapping`` (and ``extra`` system keys)."""
    c = section6_basic()
    c["system"] = {**{k: v for k, v in c["system"].items() if k not in ("B", "E", "F")}, "form": "lure",
                   "mapping": mapping, **extra}
    return c


def _zeros(r, c):
    return [["0"] * c for _ in range(r)]


ROWS = [
    # (base, mutation, error class, the message must contain)
    (section6_basic, _set(["format"], "other/v0"), CertificateFormatError, "format: expected"),
    (section6_basic, _set(["design"], "nope"), CertificateFormatError, "design: 'nope'"),
    (section6_basic, _set(["status"], "ok"), CertificateFormatError, "status: 'ok'"),
    (section6_basic, _set(["claims"], {}), CertificateFormatError, "claims: must be a JSON array"),
    (section6_basic, _set(["provenance"], []), CertificateFormatError, "provenance: must be a JSON object"),
    (section6_basic, _set(["system"], 1), CertificateFormatError, "system: missing or not an object"),
    (section6_basic, _pop("system"), CertificateFormatError, "system: missing or not an object"),
    (section6_basic, _set(["system", "name"], 7), CertificateFormatError, "system.name"),
    (section6_basic, _set(["system", "name"], "x" * 10_001), CertificateFormatError, "system.name"),
    (section6_basic, _pop("system", "A"), CertificateFormatError, "system.A: missing"),
    (section6_basic, _set(["system", "A"], "1"), CertificateFormatError, "system.A: must be a non-empty list of rows"),
    (section6_basic, _set(["system", "A"], []), CertificateFormatError, "system.A: must be a non-empty list of rows"),
    (section6_basic, _set(["system", "A"], ["1", "2"]), CertificateFormatError, "system.A: must be a non-empty list"),
    (section6_basic, _set(["system", "A"], [["1", "2", "3"]]), CertificateFormatError, "system.A: shape 1x3"),
    (section6_basic, _set(["system", "A"], [["1", "2"], ["3"]]), CertificateFormatError, "system.A: row 1 has 1"),
    (section6_basic, _set(["system", "A"], [["1", "2"], "3"]), CertificateFormatError, "system.A: row 1 is not a list"),
    (section6_basic, _set(["system", "A"], [[], []]), CertificateFormatError, "system.A: row 0 is empty"),
    (section6_basic, _set(["system", "G"], [["1"]]), CertificateFormatError, "system.G: 1 rows, expected 2"),
    (section6_basic, _set(["system", "H"], [["1"]]), CertificateFormatError, "system.H: 1 columns, expected 2"),
    (section6_basic, _set(["system", "C"], [["1", "2", "3"]]), CertificateFormatError, "system.C: 3 columns"),
    (section6_basic, lambda c: [c["system"].pop(k) for k in ("B", "E")], None, None),   # B optional for observers
    (state_feedback_with_E, _pop("system", "B"), CertificateFormatError, "system.B: missing"),
    (section6_basic, lambda c: [c["system"].pop("B")], CertificateFormatError, "system.E: given without B"),
    (section6_basic, _set(["system", "E"], [["1", "2"]]), CertificateFormatError, "system.E: 2 columns, expected 1"),
    (section6_basic, _set(["system", "F"], ["0"]), None, None),                       # F as a flat list is a column
    (section6_basic, _set(["system", "F"], ["0", "1"]), CertificateFormatError, "system.F: 2 rows, expected 1"),
    (section6_basic, _set(["system", "D"], [["1"]]), CertificateFormatError, "system.D: the lcs form"),
    (section6_basic, _set(["system", "A"], [["1/0", "0"], ["0", "0"]]), CertificateFormatError, "system.A: entry (0, 0)"),
    (section6_robust, _pop("witness", "gamma_v"), CertificateFormatError, "witness.gamma_v: missing"),
    (section6_robust, _pop("witness", "gamma_d"), CertificateFormatError, "witness.gamma_d: missing (the system has"),
    (section6_robust, _pop("system", "Bd"), CertificateFormatError, "witness.gamma_d: given, but the system has no"),
    (section6_robust, _set(["system", "Bd"], [["1"]]), CertificateFormatError, "system.Bd: 1 rows, expected 2"),
    (section6_robust, _set(["witness", "gamma_v"], "x"), CertificateFormatError, "witness.gamma_v"),
    (section6_basic, _set(["witness", "gamma_v"], "1"), CertificateFormatError, "witness.gamma_v: unknown key"),
    (section6_basic, _set(["witness"], [1]), CertificateFormatError, "witness: missing or not an object"),
    (section6_basic, _pop("witness"), CertificateFormatError, "witness: missing or not an object"),
    (section6_basic, _pop("witness", "L"), CertificateFormatError, "witness.L: missing (required by observer-basic"),
    (section6_basic, _set(["witness", "P"], ["1", "0"]), CertificateFormatError, "witness.P: must be a non-empty list"),
    (section6_basic, _set(["witness", "L"], [["1", "2"]]), CertificateFormatError, "witness.L: 1 rows, expected 2"),
    (section6_basic, _set(["margins"], []), CertificateFormatError, "margins: not an object"),
    (section6_basic, _set(["margins", "decay_rate_lower"], "abc"), CertificateFormatError, "margins.decay_rate_lower"),
    (section6_basic, _set(["margins", "decay_rate_lower"], "1e9999"), LimitError, "margins.decay_rate_lower"),
    (section6_basic, _set(["dual"], {}), CertificateFormatError, "dual: a certificate with status 'verified'"),
    (remark5_feedthrough, _pop("witness", "Q"), CertificateFormatError, "witness.Q: missing (with D != 0"),
    (separation_lcs, _set(["witness", "route"], "both"), CertificateFormatError, "witness.route: 'both'"),
    (section6_basic, _set(["witness", "route"], "basic"), CertificateFormatError,
     "witness.route: 'basic' is not allowed for observer-basic"),
    (section6_robust, _set(["witness", "route"], "extended"), CertificateFormatError,
     "witness.route: 'extended' is not 'basic' or 'bounded-range'"),
    (relay_robust_extended, _pop("witness", "kappa"), CertificateFormatError,
     "witness.kappa: missing (required by observer-robust route bounded-range"),
    (relay_robust_extended, _set(["witness", "delta"], "1/0"), CertificateFormatError, "witness.delta"),
    (separation_lcs, _pop("witness", "mu"), CertificateFormatError, "witness.mu: missing (Theorem 7's constants"),
    (separation_lcs, _pop("witness", "beta"), CertificateFormatError, "witness.beta: missing"),
    (separation_lcs, _set(["witness", "beta"], "x"), CertificateFormatError, "witness.beta"),
    # closed-loop has an exact infeasibility certificate now (the state-feedback Farkas one): a witness is refused
    (separation_lcs, _set(["status"], "infeasible"), CertificateFormatError, "witness: an infeasibility certificate has a dual"),
    (direct_lcs, _pop("witness", "Pcl"), CertificateFormatError, "witness.Pcl: missing (required by closed-loop route direct"),
    (direct_lcs, _set(["witness", "Pe"], [["1"]]), CertificateFormatError, "witness.Pe: unknown key"),
    (example1_basic_infeasible, _set(["dual"], 3), CertificateFormatError, "dual: missing or not an object"),
    (example1_basic_infeasible, _set(["dual", "kind"], "state-feedback-farkas"), CertificateFormatError, "dual.kind"),
    (example1_basic_infeasible, _set(["dual", "Z"], [["1"]]), CertificateFormatError, "dual.Z: unknown key"),
    (example1_basic_infeasible, _pop("dual", "W2"), CertificateFormatError, "dual.W2: missing"),
    (example1_basic_infeasible, _set(["witness"], {}), CertificateFormatError, "witness: an infeasibility certificate"),
    (example1_basic_infeasible, _set(["margins"], {}), CertificateFormatError, "margins: an infeasibility certificate"),
    (section6_basic, lambda c: c.update(status="infeasible-numerical"), CertificateFormatError,
     "witness: a certificate with status infeasible-numerical"),
    # --- system.mapping (contract v1.2) -----------------------------------------------------------------------
    (section6_basic, _set(["system", "mapping"], {"kind": "complementarity"}), None, None),
    (section6_basic, _set(["system", "mapping"], {"kind": "sign", "amplitude": "1"}), CertificateFormatError,
     "system.mapping: the lcs form (21) is complementarity"),
    (section6_basic, _set(["system", "mapping"], []), CertificateFormatError, "system.mapping: not an object"),
    (lambda: _lure({"kind": "sign", "amplitude": "1"}), lambda c: None, None, None),
    (lambda: _lure({"kind": "sign"}), lambda c: None, CertificateFormatError,
     "system.mapping.amplitude: missing (a certificate states every parameter)"),
    (lambda: _lure({"kind": "spring", "k": "1"}), lambda c: None, CertificateFormatError,
     "system.mapping.kind: 'spring' is not one of"),
    (lambda: _lure({"kind": 3}), lambda c: None, CertificateFormatError, "system.mapping.kind: '3' is not one of"),
    (lambda: _lure({"component": [{"kind": "sign", "amplitude": "1"}]}), lambda c: None, None, None),
    (lambda: _lure({"component": [{"kind": "sign", "amplitude": "1"}] * 2}), lambda c: None, CertificateFormatError,
     "system.mapping.component: must be a list of l = 1 tables"),
    (lambda: _lure({"component": {"kind": "sign", "amplitude": "1"}}), lambda c: None, CertificateFormatError,
     "system.mapping.component: must be a list of l = 1 tables"),
    (lambda: _lure({"component": ["sign"]}), lambda c: None, CertificateFormatError,
     "system.mapping.component[0]: not an object"),
    (lambda: _lure({"kind": "piecewise-linear", "breaks": [], "slopes": ["1"], "jumps": [], "w0": "0"}),
     lambda c: None, None, None),
    (lambda: _lure({"kind": "piecewise-linear", "breaks": "0", "slopes": ["1"], "jumps": [], "w0": "0"}),
     lambda c: None, CertificateFormatError, "system.mapping.breaks: must be a list of at most"),
    (lambda: _lure({"kind": "normal-cone", "M": [["1"]]}), lambda c: None, None, None),     # no B, no N, no F
    (lambda: _lure({"kind": "normal-cone", "M": [["1"]], "N": [["1"]]}), lambda c: None, CertificateFormatError,
     "system.mapping.N: given without B"),
    (lambda: _lure({"kind": "normal-cone", "M": [["1"]]}, D=[["1"]]), lambda c: None, CertificateFormatError,
     "system.D: a normal-cone map (the sweeping process (16)) has no feedthrough D"),
    (lambda: _lure({"kind": "normal-cone", "M": [["1"]]}, D=[["0"]]), lambda c: None, None, None),
]


@pytest.mark.parametrize("base, mutate, error, message", ROWS, ids=[f"{i}:{r[3]}" for i, r in enumerate(ROWS)])
def test_malformed_certificate_is_refused_naming_the_key(base, mutate, error, message):
    c = copy.deepcopy(base())
    mutate(c)
    if error is None:
        verify_certificate(c)           # accepted (the claims may or may not hold)
        return
    with pytest.raises(error) as info:
        verify_certificate(c)
    assert message in str(info.value)


def test_top_level_must_be_an_object():
    with pytest.raises(CertificateFormatError, match="top level must be a JSON object"):
        parse_certificate([1])


@pytest.mark.parametrize("key, rows, cols, dims, limit", [
    ("A", MAX_STATES + 1, MAX_STATES + 1, "n", "MAX_STATES"),
    ("C", MAX_CHANNELS + 1, 1, "p", "MAX_CHANNELS"),
])
def test_dimension_limits_name_the_limit(key, rows, cols, dims, limit):
    c = section6_basic()
    c["system"][key] = _zeros(rows, cols)
    with pytest.raises(LimitError, match=f"system.{key}: {dims} = {rows} exceeds the limit {limit}"):
        verify_certificate(c)


def test_multiplier_and_input_limits():
    c = state_feedback_with_E()
    c["system"]["G"] = [["1"] * (MAX_MULTIPLIERS + 1)]
    with pytest.raises(LimitError, match="system.G: l = 129 exceeds the limit MAX_MULTIPLIERS"):
        verify_certificate(c)
    c = state_feedback_with_E()
    c["system"]["B"] = [["1"] * (MAX_CHANNELS + 1)]
    with pytest.raises(LimitError, match="system.B: m = 513 exceeds the limit MAX_CHANNELS"):
        verify_certificate(c)


def test_dimension_limit_boundary_pair_on_the_multipliers():
    """l = MAX_MULTIPLIERS is read (the claims are then judged); l = MAX_MULTIPLIERS + 1 is refused."""
    c = state_feedback_with_E()
    lim = MAX_MULTIPLIERS
    c["system"].update(G=[["1"] * lim], H=[["1"]] * lim, E=[["-1"]] * lim, F=[["0"]] * lim)
    parse_certificate(c)
    c["system"].update(G=[["1"] * (lim + 1)], H=[["1"]] * (lim + 1), E=[["-1"]] * (lim + 1), F=[["0"]] * (lim + 1))
    with pytest.raises(LimitError):
        parse_certificate(c)


def test_name_length_boundary_pair():
    c = section6_basic()
    c["system"]["name"] = "x" * 10_000
    assert verify_certificate(c).holds
    c["system"]["name"] = "x" * 10_001
    with pytest.raises(CertificateFormatError, match="system.name"):
        verify_certificate(c)


def test_depth_boundary_pair():
    assert parse_json("[" * MAX_DEPTH + "]" * MAX_DEPTH) is not None
    with pytest.raises(LimitError, match="MAX_DEPTH"):
        parse_json("[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1))
    deep = {"a": 1}
    for _ in range(MAX_DEPTH):
        deep = {"a": deep}
    with pytest.raises(LimitError, match="MAX_DEPTH"):
        parse_certificate({**section6_basic(), "provenance": deep})
    shallow = {"a": 1}
    for _ in range(MAX_DEPTH - 2):          # the certificate (1) + provenance (MAX_DEPTH - 1 levels): depth MAX_DEPTH
        shallow = {"a": shallow}
    from certificates.files import json_depth
    assert json_depth({**section6_basic(), "provenance": shallow}) == MAX_DEPTH
    parse_certificate({**section6_basic(), "provenance": shallow})


def test_json_integer_digits_boundary_pair():
    """A JSON integer of MAX_DIGITS digits is read (and then refused by the entry-bits limit); one digit more is
    refused by the digit limit itself (it would exceed Python's 4300-digit conversion limit otherwise)."""
    assert parse_json("[" + "1" * MAX_DIGITS + "]")[0] == int("1" * MAX_DIGITS)
    with pytest.raises(LimitError, match="MAX_DIGITS"):
        parse_json("[" + "1" * (MAX_DIGITS + 1) + "]")


def test_nan_and_not_json():
    with pytest.raises(CertificateFormatError, match="NaN is not a finite number"):
        parse_json('{"a": NaN}')
    with pytest.raises(CertificateFormatError, match="malformed JSON: Expecting value at line 1 column 7"):
        parse_json('{"a": }')


def test_read_errors(tmp_path):
    with pytest.raises(CertificateFormatError, match="cannot read: No such file"):
        read_certificate(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_bytes(b"\xff{}")
    with pytest.raises(CertificateFormatError, match="not UTF-8"):
        read_certificate(tmp_path / "bad.json")
    (tmp_path / "list.json").write_text("[]")
    with pytest.raises(CertificateFormatError, match="top level must be a JSON object"):
        read_certificate(tmp_path / "list.json")


def test_file_size_boundary_pair(tmp_path, monkeypatch):
    import certificates.files as files
    text = json.dumps(section6_basic())
    monkeypatch.setattr(files, "MAX_FILE_BYTES", len(text.encode()))
    f = tmp_path / "c.json"
    f.write_text(text)
    assert verify_certificate(read_certificate(f)).holds
    f.write_text(text + " ")
    with pytest.raises(LimitError, match="MAX_FILE_BYTES"):
        read_certificate(f)


# --- exact matrices and numbers ------------------------------------------------------------------------

@pytest.mark.parametrize("rows, message", [
    ([], "non-empty list of rows"), ("12", "non-empty list of rows"), ([1, 2], "row 0 is not a list"),
    ([[]], "row 0 is empty"), ([[1], [1, 2]], "row 1 has 2 entries, expected 1"),
])
def test_exact_matrix_shape_errors(rows, message):
    with pytest.raises(MatrixShapeError, match=message):
        exact.matrix(rows)


def test_inner_product_shapes():
    assert exact.inner(exact.matrix([[1, 2]]), exact.matrix([[3, 4]])) == 11
    with pytest.raises(MatrixShapeError, match="inner product"):
        exact.inner(exact.matrix([[1, 2]]), exact.matrix([[1], [2]]))


@pytest.mark.parametrize("text, error", [
    ("1" * MAX_DIGITS, "MAX_ENTRY_BITS"), ("1" * (MAX_DIGITS + 1), "MAX_DIGITS"),
    ("1e" + str(MAX_DIGITS - 1), "MAX_ENTRY_BITS"), ("1e" + str(MAX_DIGITS), "MAX_DIGITS"),
    ("1/" + "9" * 1233, None), ("1/" + "9" * 1234, "MAX_ENTRY_BITS"), ("", "not an integer"),
])
def test_number_limits_boundary_pairs(text, error):
    from certificates import parse_rational
    if error is None:
        assert parse_rational(text).denominator == int("9" * 1233)
        return
    with pytest.raises(RationalParseError, match=error):
        parse_rational(text)


def test_kernel_errors_share_one_root():
    for cls in (CertificateFormatError, LimitError, MatrixShapeError, RationalParseError):
        assert issubclass(cls, KernelError) and issubclass(cls, ValueError)
    assert issubclass(LimitError, RationalParseError) and issubclass(LimitError, CertificateFormatError)


def test_a_wrong_sized_witness_is_refused_before_its_entries_are_read():
    c = direct_lcs()
    c["witness"]["Pcl"] = [["1e9999"] * 3] * 3       # 3 x 3 for 2n = 2: the shape, not the entries, is reported
    with pytest.raises(CertificateFormatError, match="witness.Pcl: 3 rows, expected 2"):
        verify_certificate(c)


def test_free_form_parts_boundary_pairs(monkeypatch):
    """provenance (and the other parts written for readers): at most MAX_FREE_ITEMS values (the part itself counts
    one), strings of at most MAX_NAME characters."""
    import certificates.files as files
    monkeypatch.setattr(files, "MAX_FREE_ITEMS", 4)
    monkeypatch.setattr(files, "MAX_NAME", 5)
    parse_certificate({**section6_basic(), "provenance": {"a": 1, "b": 2, "c": 3}})          # 4 values
    with pytest.raises(LimitError, match="provenance: more than MAX_FREE_ITEMS = 4"):
        parse_certificate({**section6_basic(), "provenance": {"a": 1, "b": 2, "c": 3, "d": 4}})
    parse_certificate({**section6_basic(), "provenance": {"a": "12345"}})
    with pytest.raises(LimitError, match="provenance: a string longer than 5"):
        parse_certificate({**section6_basic(), "provenance": {"a": "123456"}})


def test_free_form_depth_is_counted_from_the_part(monkeypatch):
    import certificates.files as files
    monkeypatch.setattr(files, "MAX_DEPTH", 2)
    parse_certificate({**section6_basic(), "provenance": {"a": 1}})           # the part (1) and its values (2)
    with pytest.raises(LimitError, match="provenance: nesting deeper than the limit MAX_DEPTH = 2"):
        parse_certificate({**section6_basic(), "provenance": {"a": [1]}})


def test_json_depth_counts_and_stops_one_past_the_limit(monkeypatch):
    import certificates.files as files
    assert files.json_depth(5) == 0 and files.json_depth([]) == 1 and files.json_depth([[1], {"a": []}]) == 3
    monkeypatch.setattr(files, "MAX_DEPTH", 3)
    nest = lambda d: [] if d == 1 else [nest(d - 1)]
    assert files.json_depth(nest(3)) == 3 and files.json_depth(nest(9)) == 4


def test_prescan_values_boundary_pair(monkeypatch):
    import certificates.files as files
    monkeypatch.setattr(files, "MAX_VALUES", 3)
    assert parse_json("[1, 2, 3]") == [1, 2, 3]
    with pytest.raises(LimitError, match="4 values exceed the limit MAX_VALUES = 3"):
        parse_json("[1, 2, 3, 4]")


def test_characters_outside_strings_are_a_format_error_not_a_crash():
    """Any character outside the JSON strings (non-ASCII included) reaches the parser's own refusal: the prescan
    keeps only brackets and commas (it once kept non-ASCII characters and failed with a KeyError)."""
    for text in ['{"a": 1 \u00e9}', "[1, \u0080]", '{"a": [1, 2] \u2028}', "[1, 2]\u00a0x"]:
        with pytest.raises(CertificateFormatError, match="malformed JSON"):
            parse_json(text)
    assert parse_json('{"\u00e9": ["\u2028", 1]}') == {"\u00e9": ["\u2028", 1]}


def test_depth_of_objects_alone_is_bounded():
    """The prescan counts braces as well as brackets (test_depth_boundary_pair nests arrays): a text nested in
    objects only, on the limit and one past it."""
    def nested(depth):
        return '{"a":' * (depth - 1) + "{}" + "}" * (depth - 1)

    assert parse_json(nested(MAX_DEPTH)) is not None
    with pytest.raises(LimitError, match="MAX_DEPTH"):
        parse_json(nested(MAX_DEPTH + 1))


def test_parse_system_refuses_what_is_not_an_object():
    from certificates.files import parse_system

    for bad in (None, 5, [], "system"):
        with pytest.raises(CertificateFormatError, match="system: missing or not an object"):
            parse_system(bad)


def test_map_list_parameters_boundary_pair():
    """A piecewise-linear map's lists: MAX_MAP_PIECES entries are read, one more is refused naming the limit."""
    from certificates.limits import MAX_MAP_PIECES

    def pwl(k):
        return {"kind": "piecewise-linear", "breaks": [str(i) for i in range(k)], "slopes": ["0"] * (k + 1),
                "jumps": ["0"] * k, "w0": "0"}

    ok = pwl(MAX_MAP_PIECES - 1)
    ok["slopes"] = ["0"] * MAX_MAP_PIECES                        # the longest list at the limit
    parse_certificate(_lure(ok))
    with pytest.raises(CertificateFormatError, match=f"at most {MAX_MAP_PIECES}"):
        parse_certificate(_lure(pwl(MAX_MAP_PIECES)))             # slopes has MAX_MAP_PIECES + 1 entries


def test_an_infeasible_status_needs_a_design_with_a_dual(monkeypatch):
    """The guard for a design without an exact infeasibility certificate (none of today's designs: each has a
    dual kind) refuses such a file instead of reading a dual nobody defined."""
    import dataclasses

    from certificates import designs

    c = example1_basic_infeasible()
    monkeypatch.setitem(designs.DESIGNS, c["design"], dataclasses.replace(designs.DESIGNS[c["design"]], dual_kind=None))
    with pytest.raises(CertificateFormatError, match="no exact infeasibility certificate exists"):
        parse_certificate(c)


def test_wide_shallow_texts_are_not_deep():
    """Closing brackets and braces count down: many siblings are not nesting (a 40 x 1 matrix, 40 objects)."""
    assert len(parse_json("[" + "[1], " * 40 + "[1]]")) == 41
    assert len(parse_json("[" + '{"a": 1}, ' * 40 + "{}]")) == 41
