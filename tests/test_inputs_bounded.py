"""Inputs read safely: scripts and lexicons that are devices, FIFOs or huge; numbers past
their limits; clock times and dates in words; linear-time paths (issues 28 and 22)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from lipscript.cli import main
from lipscript.errors import LipscriptError, ScriptError
from lipscript.language import load_script, parse
from lipscript.speech import durations as model
from lipscript.speech.arpabet import parse_phones
from lipscript.speech.lexicon import LexiconError, UserLexicon
from lipscript.speech.numbers import number_words

HUGE = "1" + "0" * 5000


# -- files that are no regular files ------------------------------------------------------


def test_a_device_or_a_fifo_as_the_script_is_refused_naming_it(tmp_path):
    with pytest.raises(ScriptError) as error:
        load_script("/dev/zero")
    assert str(error.value) == ("/dev/zero: error: is a device, not a regular file (only "
                                "files are read)")
    fifo = tmp_path / "pipe.lips"
    os.mkfifo(fifo)
    with pytest.raises(ScriptError) as error:   # refused before opening: never blocks
        load_script(fifo)
    assert str(error.value) == f"{fifo}: error: is a FIFO, not a regular file (only files are read)"


def test_check_and_plan_refuse_dev_zero(capsys):
    assert main(["check", "/dev/zero"]) == 1
    assert "/dev/zero: error: is a device, not a regular file" in capsys.readouterr().err
    assert main(["plan", "/dev/zero"]) == 1
    assert "/dev/zero: error: is a device" in capsys.readouterr().err


def test_a_device_as_a_lexicon_is_refused(tmp_path, capsys):
    with pytest.raises(LexiconError) as error:
        UserLexicon.load("/dev/zero")
    assert str(error.value.diagnostics[0].render()) == (
        "/dev/zero: error: is a device, not a regular file (only files are read)")
    assert main(["lexicon", "hello", "--lexicon", "/dev/zero"]) == 1
    assert "/dev/zero: error: is a device" in capsys.readouterr().err
    script = tmp_path / "s.lips"
    script.write_text('@lexicon /dev/zero\n"hello"\n')
    with pytest.raises(ScriptError) as error:
        load_script(script)
    assert str(error.value).startswith(
        f"{script}:1:10: error: lexicon '/dev/zero' is a device, not a regular file")


# -- numbers past their limits ------------------------------------------------------------


@pytest.mark.parametrize("text, message", [
    (f"l({HUGE})", "1:2: error: the duration '100000000000...' is too long a number (5,001 "
                   "characters; at most 24)"),
    ("l(1e999999999)", "1:2: error: cannot read the duration '1e999999999'"),
    ("l(86401)", "1:2: error: the duration '86401' is over the limit of 86400 s (24 h)"),
    ("@default 1e99999\nl", "1:10: error: cannot read the duration '1e99999' in '@default'"),
    ("@default 99999999999999999999\nl l",
     "1:10: error: the duration '99999999999999999999' is over the limit of 86400 s (24 h) "
     "in '@default'"),
    ("@fps 1e200000000\nl", "1:6: error: invalid frame rate '1e200000000': a number above 0 "
                            "and up to 1000 is needed"),
    (f"@fps {HUGE}\nl", "1:6: error: invalid frame rate '100000000000...': a number above 0 "
                        "and up to 1000 is needed"),
    (f"@size {HUGE}x5\nl", "1:7: error: invalid size '100000000000...': WIDTHxHEIGHT in pixels, "
                           "each from 2 to 8192, is needed"),
    (f"@rate {HUGE}\nl", "1:7: error: invalid rate '100000000000...': too long a number (5,001 "
                         "characters; at most 24)"),
    (f'"{HUGE}"', "1:2: error: '100000000000...' is too large to spell out (the largest is "
                  "999,999,999,999,999)"),
    (f'"3.{HUGE}"', "1:2: error: '3.1000000000...' has too many decimals to read (5,001; at "
                    "most 15)"),
])
def test_huge_numbers_are_one_positioned_error_naming_the_limit(text, message):
    with pytest.raises(ScriptError) as error:
        parse(text, "t.lips")
    assert len(error.value.diagnostics) == 1
    assert str(error.value).splitlines()[0] == f"t.lips:{message}"


def test_fps_from_the_command_line_is_bounded(tmp_path, capsys):
    script = tmp_path / "t.lips"
    script.write_text("@default 0.1\nl a\n")
    for fps in ("1e200000000", HUGE):
        with pytest.raises(SystemExit):
            main(["plan", str(script), "--fps", fps])
        assert "at most 24 characters and no exponent over 99" in capsys.readouterr().err
    assert main(["plan", str(script), "--fps", "2.5e1"]) == 0


# -- clock times and dates ----------------------------------------------------------------


@pytest.mark.parametrize("text, words", [
    ("7:30", "seven thirty"), ("7:05", "seven oh five"), ("7:00", "seven o'clock"),
    ("14:45", "fourteen forty five"),
    ("3/14/2024", "march fourteenth twenty twenty four"),
    ("12/25/1999", "december twenty fifth nineteen ninety nine"),
    ("1/1/2000", "january first two thousand"), ("7/4/76", "july fourth seventy six"),
])
def test_clock_times_and_dates_are_read_as_said(text, words):
    assert " ".join(number_words(text)) == words


def test_a_clock_time_in_a_string_has_no_pause_and_a_date_is_no_error():
    script = parse('@fps 30\n"at 7:30 on 3/14/2024"', "t.lips")
    assert not any(t.symbol == "_" for t in script.tokens if hasattr(t, "symbol"))
    words = [t.word for t in script.tokens if getattr(t, "word", None)]
    assert sorted(set(words), key=words.index) == ["at", "7:30", "on", "3/14/2024"]
    phones = " ".join(t.symbol for t in script.tokens
                      if getattr(t, "word", None) == "7:30" and t.state != "end")
    assert phones == "S EH1 V AH0 N TH ER1 D IY2"
    with pytest.raises(ScriptError) as error:
        parse('"2/30/2024"', "t.lips")
    assert str(error.value).splitlines()[0] == ("t.lips:1:2: error: '2/30/2024': February has "
                                                "no day 30")


# -- linear paths: results unchanged ------------------------------------------------------


def _phrase_final_naive(items):
    """The phrase-final flags as the old quadratic scan found them (the reference)."""
    segments, owners = model._segments(items)
    expected = [False] * len(segments)
    phrase = []
    for index, item in enumerate([*items, model.Pause("long")]):
        if isinstance(item, (model.Pause, model.Silence)):
            for word in reversed(phrase):
                mine = [k for k, o in enumerate(owners) if o == word]
                if not mine:
                    continue
                last = segments[mine[0]].syllables - 1
                for k in mine:
                    expected[k] = expected[k] or segments[k].syllable == last
                break
            phrase = []
        elif isinstance(item, model.Word):
            phrase.append(index)
    return [s.phrase_final for s in segments], expected


def test_phrase_ends_are_marked_as_by_the_full_scan():
    word = lambda text: model.Word(parse_phones(text.split()))
    items = [word("HH AH0 L OW1"), word("W ER1 L D"), model.Pause("short"), word("AY1"),
             model.Word((), False), model.Silence(), word("B AH1 T ER0"), model.Break(),
             word("K AE1 T S"), model.Pause("long"), model.Pause("long"), word("OW1")] * 20
    found, expected = _phrase_final_naive(items)
    assert found == expected and sum(found) > 40


def test_many_errors_on_one_line_are_all_reported_with_their_excerpt():
    with pytest.raises(ScriptError) as error:
        parse("l " + "qq " * 2000, "t.lips")
    assert len(error.value.diagnostics) == 2000
    last = error.value.diagnostics[-1].render().splitlines()
    assert last[0] == "t.lips:1:6000: error: unknown phoneme 'qq'"
    assert last[1].startswith("...") and len(last[1]) == 103 and last[2].strip() == "^~"


# -- YAML values a sidecar or viseme file cannot hold ------------------------------------


@pytest.mark.parametrize("value, message", [
    ("2001-02-30", "2:10: error: poisson: must be a number, got '2001-02-30'"),
    ("2001-13-01", "2:10: error: poisson: must be a number, got '2001-13-01'"),
    ("x", "2:10: error: poisson: must be a number, got 'x'"),
    (".inf{}", "2:10: error: poisson: must be a number, got '.inf{}'"),
    (".inf", "2:10: error: poisson: must be a number, got inf"),
    ("!!float x", "2:10: error: poisson: invalid YAML: cannot read the value 'x' as "
                  "tag:yaml.org,2002:float: could not convert string to float: 'x'"),
    ("1" + "0" * 400, "2:10: error: poisson: must be a number, got "
                      "1000000000000000000000000000000000000..."),
    ("[" * 100 + "]" * 100, "2:74: error: the YAML is nested more than 64 levels deep"),
])
def test_sidecar_values_are_errors_at_their_key(tmp_path, value, message):
    from lipscript.errors import FaceError
    from lipscript.face import sidecar as S

    path = tmp_path / "face.yaml"
    path.write_text(f"format: lipscript-face 1\npoisson: {value}\n")
    with pytest.raises(FaceError) as error:
        S.SidecarReader(path, S.read_sidecar(path)).number("poisson", 0.3)
    assert str(error.value) == f"{path}:{message}"


def test_a_sidecar_or_viseme_file_that_is_no_file_or_not_utf8(tmp_path):
    from lipscript.errors import FaceError, VisemeError
    from lipscript.face import sidecar as S
    from lipscript.viseme.format import load_viseme

    with pytest.raises(FaceError) as error:
        S.read_sidecar(Path("/dev/zero"))
    assert str(error.value) == ("/dev/zero: error: the sidecar is a device, not a regular file "
                                "(only files are read)")
    with pytest.raises(VisemeError) as error:
        load_viseme("/dev/zero")
    assert str(error.value) == "/dev/zero: error: is a device, not a regular file (only files are read)"
    path = tmp_path / "aa.yaml"
    path.write_bytes(b"name: aa\nphonemes: [\xff]\n")
    with pytest.raises(VisemeError) as error:
        load_viseme(path)
    assert str(error.value) == f"{path}:2:12: error: the file is not UTF-8 text (byte 0xff at offset 20)"
    path.write_bytes(b"name: aa\ndescription: !!float x\n")
    with pytest.raises(VisemeError) as error:
        load_viseme(path)
    assert str(error.value).startswith(f"{path}:2:14: error: description: not valid YAML: "
                                       "cannot read the value 'x'")
