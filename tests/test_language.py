"""Parsing: the AST, directives, the phoneme table."""

from fractions import Fraction as F

import pytest

from lipscript.diagnostics import Span
from lipscript.errors import LipscriptError, ScriptError
from lipscript.language import Directives, PoseToken, WordBoundary, load_table, parse
from lipscript.language.phonemes import load_table as load_table_uncached

CONTRACT_CLASSES = ("sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "ll", "RR", "ww",
                    "aa", "E", "ih", "oh", "ou")
LETTERS = "a e i o u b d f g h j k l m n p r s t v w y z th sh ch zh ng".split()
ARPABET = ("AA AE AH AO AW AY EH ER EY IH IY OW OY UH UW B CH D DH F G HH JH K L M N NG P R "
           "S SH T TH V W Y Z ZH").split()


def test_tokens_carry_their_modifiers_and_spans():
    script = parse("l(0.3) u~(200ms)\n  | p.start p.end _(1s)", "w.lips")
    first, transition, boundary, start, end, rest = script.tokens
    assert first == PoseToken("l(0.3)", "l", load_table().lookup("l"), False, None, F(3, 10),
                              Span(1, 1, 1, 7))
    assert (transition.transition, transition.duration, transition.text) == (
        True, F(1, 5), "u~(200ms)")
    assert boundary == WordBoundary(Span(2, 3, 2, 4))
    assert (start.state, end.state, start.duration) == ("start", "end", None)
    assert (rest.phoneme.symbol, rest.phoneme.viseme, rest.duration) == ("_", "sil", F(1))
    assert script.filename == "w.lips" and script.source.startswith("l(0.3)")
    assert len(script.poses) == 5


def test_whitespace_and_comments_are_free():
    script = parse("# title\n\n  l   # the tongue tip up\n\tu~ (0.2)\n")
    assert [t.text for t in script.poses] == ["l", "u~(0.2)"]


def test_directives():
    script = parse("@fps 29.97\n@default 80ms\n@view side\n@size 640x480\n"
                   "@face faces/mine.obj\n@interp smooth\na e")
    assert script.directives == Directives(F(2997, 100), F(2, 25), "side", (640, 480),
                                           "faces/mine.obj", "smooth")
    assert parse("a e").directives == Directives()


@pytest.mark.parametrize(
    "line, message",
    [
        ("@fps 0", "invalid frame rate '0': a number above 0 and up to 1000 is needed"),
        ("@fps fast", "invalid frame rate 'fast': a number above 0 and up to 1000 is needed"),
        ("@default 0", "zero duration '0' in '@default'"),
        ("@size 0x10", "invalid size '0x10': WIDTHxHEIGHT in pixels, each from 2 to 8192, is "
                       "needed"),
        ("@interp 3d", "invalid interpolation name '3d'"),
        ("@fsp 30", "unknown directive '@fsp'"),
        ("@view", "'@view' needs a value"),
    ],
)
def test_directive_errors(line, message):
    with pytest.raises(ScriptError) as caught:
        parse(f"{line}\na e")
    assert [d.message for d in caught.value.diagnostics] == [message]


def test_table_covers_the_letters_and_arpabet():
    table = load_table()
    for symbol in LETTERS + ARPABET:
        phoneme = table.lookup(symbol)
        assert phoneme.viseme in CONTRACT_CLASSES, symbol
        # Defaults on a 10 ms grid, so default-only scripts plan at <= 100 fps.
        assert (phoneme.duration * 100).denominator == 1, symbol
    assert table.viseme_classes() == CONTRACT_CLASSES
    assert table.plosives() == ("b", "m", "p")
    assert (table.plosive_start, table.plosive_end) == (F(5, 100), F(4, 100))
    assert table is load_table()


@pytest.mark.parametrize(
    "symbol, viseme, ms",
    [("p", "PP", 90), ("B", "PP", 90), ("m", "PP", 70), ("f", "FF", 100), ("th", "TH", 90),
     ("DH", "TH", 50), ("t", "DD", 80), ("ng", "kk", 100), ("sh", "CH", 110), ("j", "CH", 70),
     ("s", "SS", 110), ("n", "nn", 60), ("l", "ll", 80), ("r", "RR", 80), ("w", "ww", 80),
     ("AA", "aa", 240), ("a", "aa", 240), ("EH", "E", 150), ("IH", "ih", 140),
     ("i", "ih", 160), ("o", "oh", 220), ("u", "ou", 210), ("UW1", "ou", 210),
     ("_", "sil", 200)],
)
def test_table_entries(symbol, viseme, ms):
    phoneme = load_table().lookup(symbol)
    assert (phoneme.viseme, phoneme.duration) == (viseme, F(ms, 1000))


def test_lookup_ignores_case_and_stress_on_vowels_only():
    table = load_table()
    assert table.lookup("AA1") is table.lookup("aa") is table.lookup("Aa")
    assert table.get("P1") is None and table.get("AA3") is None
    with pytest.raises(KeyError):
        table.lookup("qq")
    assert table.closest("shh") == ["sh", "HH"]
    assert table.closest("AH3") == ["AH"]


def test_a_table_edit_adds_a_phoneme(tmp_path):
    original = load_table().path.read_text(encoding="utf-8")
    path = tmp_path / "phonemes.yaml"
    path.write_text(original + "  x: {viseme: kk, ms: 120, example: \"lo-ch\"}\n",
                    encoding="utf-8")
    table = load_table_uncached(path)
    assert table.lookup("X").duration == F(12, 100)
    script = parse("l o x", table=table)
    assert script.poses[2].phoneme.viseme == "kk"


@pytest.mark.parametrize(
    "edit, message",
    [
        ("  q: {viseme: QQ, ms: 100}\n", "phonemes.q.viseme: unknown viseme class 'QQ'"),
        ("  q: {viseme: kk, ms: 0.1}\n", "phonemes.q.ms: must be a positive whole number"),
        ("  q: {like: nothing}\n", "phonemes.q.like: 'nothing' is not an entry"),
        ("  P: {viseme: PP, ms: 90}\n", "phonemes.P: repeats 'p' (symbols ignore case)"),
        ("  q: {viseme: kk, ms: 80, colour: red}\n", "phonemes.q.colour: unknown field"),
    ],
)
def test_invalid_tables_name_file_and_key(tmp_path, edit, message):
    path = tmp_path / "phonemes.yaml"
    path.write_text(load_table().path.read_text(encoding="utf-8") + edit, encoding="utf-8")
    with pytest.raises(LipscriptError) as caught:
        load_table_uncached(path)
    assert str(caught.value).startswith(f"{path}: error: {message}")


def test_top_level_api():
    import lipscript

    timeline = lipscript.plan(lipscript.parse("l(1.0) i(0.3) p.start(0.5) p.end"))
    assert timeline.frame_count == 19
