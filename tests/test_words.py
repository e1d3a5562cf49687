"""Quoted words in scripts: pronunciation, timing, punctuation, directives, positions of
errors inside strings, the plan's word field, and lipc text / lipc check on words."""

from __future__ import annotations

import json
from fractions import Fraction as F

import pytest

import lipscript.language.words as words_module
from lipscript.cli import main
from lipscript.errors import ScriptError
from lipscript.language import parse
from lipscript.timeline import plan


@pytest.fixture
def no_guesser(monkeypatch):
    """As without the speech extra: no letter-to-sound fallback."""
    monkeypatch.setattr(words_module, "letter_to_sound", lambda: None)


class FixedGuesser:
    name = "test-guesser"

    def guess(self, word):
        from lipscript.speech.arpabet import parse_phones

        return parse_phones("L IH1 P S K R IH2 P T".split())


@pytest.fixture
def fixed_guesser(monkeypatch):
    monkeypatch.setattr(words_module, "letter_to_sound", lambda: FixedGuesser())


def planned(text: str, **kwargs):
    return plan(parse(text, filename="w.lips"), **kwargs)


def errors_of(text: str) -> str:
    with pytest.raises(ScriptError) as caught:
        parse(text, filename="w.lips")
    return str(caught.value)


def test_hello_world_is_the_dictionary_phones_with_their_words():
    timeline = planned('"hello world"')
    assert [k.phoneme for k in timeline.keyframes] == ["HH", "AH", "l", "OW", "w", "ER", "l", "d"]
    assert [k.word for k in timeline.keyframes] == ["hello"] * 4 + ["world"] * 4
    assert [k.word_index for k in timeline.keyframes] == [0] * 4 + [1] * 4
    # Each phone points at its word inside the string.
    assert {(k.line, k.column) for k in timeline.keyframes[:4]} == {(1, 2)}
    assert {(k.line, k.column) for k in timeline.keyframes[4:]} == {(1, 8)}
    # Durations are on the 10 ms grid: the exact period is 1/100 s or coarser.
    assert timeline.frame_period is not None and timeline.frame_period >= F(1, 100)


def test_plan_json_keyframes_carry_the_word_or_null(capsys, tmp_path):
    path = tmp_path / "w.lips"
    path.write_text('_(0.2) "the quick" b.start(0.08) "rown fox" _\n', encoding="utf-8")
    assert main(["plan", str(path), "--json"]) == 0
    keyframes = json.loads(capsys.readouterr().out)["keyframes"]
    assert keyframes[0]["word"] is None and keyframes[-1]["word"] is None  # pauses
    by_word = {}
    for k in keyframes:
        by_word.setdefault(k["word"], []).append(k["phoneme"])
    assert by_word["the"] == ["DH", "AH"]
    assert by_word["quick"] == ["k", "w", "IH", "k"]
    assert by_word[None] == ["_", "b", "_"]  # the hand-written b.start and the rests
    assert by_word["rown"] == ["r", "OW", "n"]  # in the dictionary as R OW1 N
    assert by_word["fox"] == ["f", "AA", "k", "s"]
    b = next(k for k in keyframes if k["token"] == "b.start(0.08)")
    assert b["duration"] == 0.08 and b["word"] is None


def test_a_duration_on_a_string_or_a_word_is_met_exactly():
    timeline = planned('"hello"(0.45) _')
    assert timeline.keyframes[-1].time == F(45, 100)
    timeline = planned('"hello(0.3) world" _')
    hello = [k for k in timeline.keyframes if k.word == "hello"]
    assert sum(k.duration for k in hello) == F(3, 10)
    # Scaling keeps the model's proportions: OW is the longest phone of "hello".
    assert max(hello, key=lambda k: k.duration).phoneme == "OW"
    free = planned('"hello world" _')
    world = [k.duration for k in timeline.keyframes if k.word == "world"]
    assert world == [k.duration for k in free.keyframes if k.word == "world"]


def test_punctuation_is_a_pause_and_lengthens_the_phrase_end():
    timeline = planned('"go, go go."')
    rests = [k for k in timeline.keyframes if k.phoneme == "_"]
    assert [k.duration for k in rests] == [F(2, 10), F(4, 10)]  # comma, full stop
    assert all(k.word is None for k in rests)
    ow = [k.duration for k in timeline.keyframes if k.phoneme == "OW"]
    # Before a pause the vowel is lengthened (Klatt's rule 2); inside a phrase it is not.
    assert ow[0] > ow[1] and ow[2] > ow[1]
    assert timeline.hold == F(4, 10)  # the final pause holds the rest pose


def test_stressed_vowels_are_longer_than_unstressed_ones():
    timeline = planned('"the banana"')
    vowels = [(k.token, k.duration) for k in timeline.keyframes if k.token[-1:] in "012"]
    assert vowels[0][0] == "AH0"  # "the": a function word
    stressed = [d for t, d in vowels if t.endswith("1")]
    unstressed = [d for t, d in vowels if t.endswith("0")]
    assert min(stressed) > max(unstressed)


def test_the_dictionary_index_picks_a_pronunciation():
    assert [k.token for k in planned('"read"').keyframes] == ["R", "EH1", "D"]
    assert [k.token for k in planned('"read(2)"').keyframes] == ["R", "IY1", "D"]
    assert [k.token for k in planned('"read(2)(0.4)"').keyframes] == ["R", "IY1", "D"]
    assert errors_of('"read(3)"') == (
        "w.lips:1:2: error: 'read' has 2 pronunciations in the dictionary: (3) is not one of "
        "them\n"
        '"read(3)"\n'
        " ^~~~\n"
        "  hint: read is R EH1 D, read(2) is R IY1 D")


def test_bilabials_close_then_release_into_the_next_phone():
    keyframes = planned('"mama"').keyframes
    assert [k.token for k in keyframes[:3]] == ["M.start", "M.end", "AA1"]
    assert [k.state for k in keyframes[:2]] == ["start", "end"]
    assert keyframes[1].duration == F(2, 100)  # M's release (a choice: 20 ms)
    # Before another bilabial the lips stay closed: no release between P and M.
    tokens = [k.token for k in planned('"top man"').keyframes]
    assert tokens[:5] == ["T", "AA1", "P.start", "M.start", "M.end"]


def test_rate_scales_the_model_durations():
    normal = planned('"the quick brown fox jumps over the lazy dog."')
    fast = planned('@rate 2\n"the quick brown fox jumps over the lazy dog."')
    assert abs(fast.duration - normal.duration / 2) < F(5, 100)
    per_minute = planned('@rate 120wpm\n"the quick brown fox jumps over the lazy dog."')
    assert abs(float(per_minute.duration) - 9 / 120 * 60) < 0.05  # 9 words, 4.5 s


def test_numbers_and_abbreviations_are_spelled_out():
    keyframes = planned('"Dr. Who is 42%"').keyframes
    assert {k.word for k in keyframes} >= {"Dr.", "42%"}
    number = [k.token for k in keyframes if k.word == "42%"]
    assert number == ["F", "AO1", "R", "T", "IY0", "T", "UW1",
                      "P.start", "P.end", "ER0", "S", "EH1", "N", "T"]
    assert [k.token for k in keyframes if k.word == "Dr."][:2] == ["D", "AA1"]
    # An abbreviation that is also a word is the word: "in." ends a sentence here.
    keyframes = planned('"It sat in. Go 5 km."').keyframes
    assert [k.token for k in keyframes if k.word == "in"] == ["IH0", "N"]
    assert keyframes[[k.word for k in keyframes].index("in") + 2].token == "_"
    assert [k.token for k in keyframes if k.word == "km"][:3] == ["K", "AH0", "L"]


def test_every_unknown_word_is_an_error_pointing_inside_its_string(no_guesser):
    assert errors_of('_(0.2) "hello wrold"\n"glorp" l') == (
        "w.lips:1:15: error: unknown word 'wrold': it is not in the pronouncing dictionary\n"
        '_(0.2) "hello wrold"\n'
        "              ^~~~~\n"
        "  hint: did you mean 'wold' or 'world'?\n"
        "  hint: give its pronunciation at the top of the script, in ARPAbet: @pron wrold = "
        "PHONEMES (e.g. @pron tomato = T AH0 M EY1 T OW2)\n"
        "  hint: or install the letter-to-sound fallback to guess it: pip install "
        "'lipscript[speech]'\n"
        "w.lips:2:2: error: unknown word 'glorp': it is not in the pronouncing dictionary\n"
        '"glorp" l\n'
        " ^~~~~\n"
        "  hint: did you mean 'glop', 'glor' or 'glore'?\n"
        "  hint: give its pronunciation at the top of the script, in ARPAbet: @pron glorp = "
        "PHONEMES (e.g. @pron tomato = T AH0 M EY1 T OW2)\n"
        "  hint: or install the letter-to-sound fallback to guess it: pip install "
        "'lipscript[speech]'")


def test_a_guess_is_a_warning_that_shows_how_to_pin_it(fixed_guesser):
    script = parse('"lipscript rocks"', filename="w.lips")
    assert [w.render() for w in script.warnings] == [
        "w.lips:1:2: warning: 'lipscript' is not in the pronouncing dictionary; guessed "
        "L IH1 P S K R IH2 P T (test-guesser)\n"
        '"lipscript rocks"\n'
        " ^~~~~~~~~\n"
        "  hint: if that is wrong, pin it at the top of the script: "
        "@pron lipscript = L IH1 P S K R IH2 P T"]
    pinned = parse('@pron lipscript = L IH1 P S K R IH2 P T\n"lipscript rocks"', "w.lips")
    assert pinned.warnings == ()
    assert [t.symbol for t in pinned.poses[:2]] == ["L", "IH1"]


def test_text_that_is_no_word_is_a_positioned_error():
    assert errors_of('"two # three" "4D" "a (b)"') == (
        "w.lips:1:6: error: unexpected character '#' in a string\n"
        '"two # three" "4D" "a (b)"\n'
        "     ^\n"
        "  hint: a string holds words, numbers and punctuation (, ; : . ? ! and dashes); "
        "write read(2) for a word's second pronunciation and hello(0.4) for its duration\n"
        "w.lips:1:16: error: cannot read '4D' as a number or a word\n"
        '"two # three" "4D" "a (b)"\n'
        "               ^~\n"
        "  hint: write it out in words, e.g. '3D' as 'three D'\n"
        "w.lips:1:23: error: a '(' in a string must follow a word, with no space\n"
        '"two # three" "4D" "a (b)"\n'
        "                      ^~~\n"
        "  hint: a string holds words, numbers and punctuation (, ; : . ? ! and dashes); "
        "write read(2) for a word's second pronunciation and hello(0.4) for its duration")


def test_strings_and_their_durations_are_checked():
    assert errors_of('l "hello\n') == (
        "w.lips:1:3: error: unclosed string: no '\"' ends it on this line\n"
        'l "hello\n'
        "  ^\n"
        '  hint: a string of words is written on one line, "hello world"; write several '
        "strings for a long text")
    assert "w.lips:1:1: error: an empty string: there are no words in it" in errors_of('""')
    assert "a timed string cannot also time its words" in errors_of('"hi(0.2) there"(1)')


@pytest.mark.parametrize("text, start", [
    ('"hello(-1)"', "w.lips:1:7: error: negative duration '-1' after 'hello'\n"),
    ('"hello"(0.02)', "w.lips:1:1: error: 0.02 s is too short for '\"hello\"': its 4 "
                      "keyframes take at least 0.04 s\n"),
    ('@pron lipscript = L IH1 PP S\n"lipscript"',
     "w.lips:1:25: error: 'PP' is not an ARPAbet phoneme\n"
     "@pron lipscript = L IH1 PP S\n"
     "                        ^~\n"),
    ('@pron lipscript L IH1\n"hi"', "w.lips:1:7: error: cannot read '@pron lipscript L IH1'\n"),
    ('@rate fast\n"hi"', "w.lips:1:7: error: invalid rate 'fast': a factor (1.2) or words per "
                         "minute (160wpm) is needed\n"),
])
def test_string_durations_pron_and_rate_directives_are_checked(text, start):
    assert errors_of(text).startswith(start)


def test_a_repeated_pron_directive_is_an_error():
    assert "repeated '@pron hi'" in errors_of('@pron hi = HH AY1\n@pron hi = HH IY1\n"hi"')


def test_lipc_text_writes_a_script_that_plans_like_the_words(tmp_path, capsys):
    text = "Hello, world. Mama made 42 pies!"
    out = tmp_path / "hello.lips"
    assert main(["text", text, "-o", str(out), "--rate", "1.2"]) == 0
    written = out.read_text(encoding="utf-8")
    lines = [line for line in written.splitlines() if not line.startswith("#")]
    # A fixed rate, as lipc say, align and import write (not the 10 ms grid's 100 fps).
    assert lines.pop(0) == "@fps 30"
    assert lines.pop(0).startswith("_(0.3)")  # from rest
    assert len(lines) == 3  # a line per phrase
    assert lines[0].startswith("HH(") and lines[0].endswith("# Hello,")
    assert "M.start(" in lines[2] and lines[2].rstrip().endswith("# Mama made 42 pies!")
    from_text = plan(parse(written, "hello.lips"))
    from_words = plan(parse(f'@rate 1.2\n_(0.3)\n"{text}"', "words.lips"))
    assert [(k.phoneme, k.state, k.time) for k in from_text.keyframes] == \
        [(k.phoneme, k.state, k.time) for k in from_words.keyframes]
    assert from_text.duration == from_words.duration
    assert from_text.frame_rate == 30 and from_text.frame_period is None
    assert "hello.lips: 7 words" in capsys.readouterr().err


def test_lipc_check_counts_warnings(tmp_path, capsys, fixed_guesser):
    path = tmp_path / "w.lips"
    path.write_text('"lipscript"\n', encoding="utf-8")
    assert main(["check", str(path)]) == 0
    captured = capsys.readouterr()
    assert captured.out == f"{path}: ok (1 warning)\n"
    assert f"{path}:1:2: warning: 'lipscript' is not in the pronouncing dictionary" in captured.err


def test_the_duration_model_reproduces_the_mitalk_example():
    """MITalk's Figure 9-1, "The old man sat in a rocker.", printed durations (ms): the
    model's are within 25 ms of each (about the just-noticeable difference, Klatt 1976), except where the book's parser marks a noun-phrase
    end after "man" (its AE lengthened) and flaps the T of "sat" across the word boundary,
    which a model without syntax does not."""
    from lipscript.speech import durations
    from lipscript.speech.lexicon import Lexicon

    lexicon = Lexicon()
    items = []
    for word in ["the", "old", "man", "sat", "in", "a", "rocker"]:
        phones = lexicon.variants(word)[0].phones
        if word == "the":
            phones = lexicon.variants(word)[2].phones  # DH IY0, as the book has it
        items.append(durations.Word(phones, durations.is_function_word(word)))
    items.append(durations.Pause("long"))
    timed = durations.time_utterance(items)
    book = [[50, 105], [170, 75, 50], [70, None, 55], [100, 175, None], [55, 50], [60],
            [80, 160, 65, 170], 400]
    for ours, theirs in zip(timed, book):
        if isinstance(theirs, int):
            assert ours == theirs
            continue
        for mine, printed in zip(ours, theirs):
            if printed is not None:
                assert abs(mine - printed) <= 25, (ours, theirs)


@pytest.mark.slow
def test_hello_world_compiles_to_a_video_whose_mouth_follows_the_words(tmp_path, capsys):
    from lipscript.compiler import measure

    script = tmp_path / "hello.lips"
    script.write_text('@fps 25\n_(0.3) "hello world" _(0.3)\n', encoding="utf-8")
    assert main(["compile", str(script), "-o", str(tmp_path / "hello.mp4"),
                 "--size", "160x120", "--quiet"]) == 0
    assert (tmp_path / "hello.mp4").stat().st_size > 1000
    timeline = plan(parse(script.read_text(), str(script)))
    report = measure(parse(script.read_text(), str(script)))
    assert len(report["frames"]) == timeline.frame_count
    opening = {round(f["time"], 2): f["opening"] for f in report["frames"]}
    ow = next(k for k in timeline.keyframes if k.phoneme == "OW")
    middle = round(float(ow.time + ow.duration / 2) * 25) / 25
    # The mouth is open on the vowel of "hello" and closed at rest before it.
    assert opening[round(middle, 2)] > opening[0.0] + 0.2


def test_the_readme_tour_shows_words_and_plans():
    from pathlib import Path

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")
    tour = readme.split("## A tour of the language", 1)[1].split("```", 2)[1]
    timeline = plan(parse(tour, filename="tour.lips"))
    assert {"Hello", "world", "read", "it"} <= {k.word for k in timeline.keyframes}
    assert [k.token for k in timeline.keyframes if k.word == "read"] == ["R", "IY1", "D"]
    assert sum(k.duration for k in timeline.keyframes if k.word == "it") == F(3, 10)


def test_lipc_text_points_its_errors_at_the_text_as_given(capsys, no_guesser):
    assert main(["text", "Hello wrold,\nhow are you", "--rate", "1.2"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("<text>:1:7: error: unknown word 'wrold': it is not in the "
                          "pronouncing dictionary\nHello wrold,\n      ^~~~~\n")
    assert main(["text", "  "]) == 1
    assert capsys.readouterr().err.startswith("<text>: error: no text: there are no words\n")
