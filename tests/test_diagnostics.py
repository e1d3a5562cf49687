"""Compiler-grade diagnostics: exact text, source order, recovery after errors."""

from pathlib import Path

import pytest

from lipscript.diagnostics import Diagnostic, Span
from lipscript.errors import ScriptError
from lipscript.language import load_script, parse, parse_bytes
from lipscript.timeline import plan, with_stage_errors

ERRORS = Path(__file__).resolve().parent.parent / "samples" / "errors"
CATALOGUE = sorted(ERRORS.glob("*.lips"))


def diagnostics_of(text: str, filename: str = "t.lips") -> str:
    with pytest.raises(ScriptError) as caught:
        plan(parse(text, filename))
    return str(caught.value)


def test_the_catalogue_is_there():
    assert len(CATALOGUE) >= 12
    for script in CATALOGUE:
        assert script.with_suffix(".expected").is_file(), script.name


@pytest.mark.parametrize("script", CATALOGUE, ids=lambda p: p.stem)
def test_catalogue_diagnostics_are_exact(script):
    expected = script.with_suffix(".expected").read_text(encoding="utf-8").rstrip("\n")
    with pytest.raises(ScriptError) as caught:
        try:
            parsed = parse_bytes(script.read_bytes(), script.name)
        except ScriptError as error:  # with the planner's errors, as lipc reports them
            raise with_stage_errors(error) from None
        plan(parsed)
    assert str(caught.value) == expected
    # Source order, and each diagnostic renders on its own.
    keys = [d.sort_key for d in caught.value.diagnostics]
    assert keys == sorted(keys)


def test_unknown_phoneme_suggests_the_closest_symbols():
    assert diagnostics_of("l shh u") == (
        "t.lips:1:3: error: unknown phoneme 'shh'\n"
        "l shh u\n"
        "  ^~~\n"
        "  hint: did you mean 'sh' or 'HH'?"
    )


def test_state_on_a_non_plosive_names_the_plosives():
    assert diagnostics_of("a\n  e.end") == (
        "t.lips:2:4: error: '.end' on 'e', which is not a plosive\n"
        "  e.end\n"
        "   ^~~~\n"
        "  hint: only the plosives 'b', 'm' and 'p' have .start and .end states"
    )


@pytest.mark.parametrize(
    "duration, message",
    [
        ("0", "zero duration '0'"),
        ("0ms", "zero duration '0ms'"),
        ("-1", "negative duration '-1'"),
        ("1,5", "cannot read the duration '1,5'"),
        ("", "empty duration"),
        ("1e3", "cannot read the duration '1e3'"),
    ],
)
def test_bad_durations_say_what_is_allowed(duration, message):
    text = diagnostics_of(f"a({duration}) e")
    first, _, caret, hint = text.split("\n")
    assert first == f"t.lips:1:2: error: {message}"
    assert caret == " ^" + "~" * (len(duration) + 1)
    assert hint == ("  hint: a duration is a positive number of seconds, (0.3), or of "
                    "milliseconds, (300ms)")


def test_an_unknown_phoneme_does_not_hide_a_later_bad_duration():
    with pytest.raises(ScriptError) as caught:
        parse("qq a(0) $ e(x)")
    messages = [d.message for d in caught.value.diagnostics]
    assert messages == [
        "unknown phoneme 'qq'",
        "zero duration '0'",
        "unexpected character '$'",
        "cannot read the duration 'x'",
    ]
    assert [d.span.column for d in caught.value.diagnostics] == [1, 5, 9, 12]


def test_tabs_keep_the_caret_aligned():
    text = diagnostics_of("a\tqq e")
    assert text.split("\n")[2] == " \t^~"


def test_caret_is_clipped_to_the_line():
    diagnostic = Diagnostic("f", "m", Span(1, 3, 2, 1), "ab xyz")
    assert diagnostic.render().split("\n")[2] == "  ^~~~"


def test_file_errors_have_no_position(tmp_path):
    missing = tmp_path / "missing.lips"
    with pytest.raises(ScriptError) as caught:
        load_script(missing)
    assert str(caught.value) == f"{missing}: error: cannot read the file: No such file or directory"
    with pytest.raises(ScriptError) as caught:
        load_script(tmp_path)
    assert str(caught.value) == f"{tmp_path}: error: is a directory, not a script"


def test_byte_order_mark_and_crlf_are_accepted():
    script = parse_bytes(b"\xef\xbb\xbfl(0.3)\r\nu p\r\n", "bom.lips")
    assert [t.text for t in script.poses] == ["l(0.3)", "u", "p"]
    assert script.poses[1].span.line == 2


def test_non_utf8_points_at_the_first_bad_byte():
    with pytest.raises(ScriptError) as caught:
        parse_bytes(b"l a\nu \xe9 p\n", "latin1.lips")
    (diagnostic,) = caught.value.diagnostics
    assert (diagnostic.span.line, diagnostic.span.column) == (2, 3)
    assert diagnostic.message == "the file is not UTF-8 text (byte 0xe9 at offset 6)"
