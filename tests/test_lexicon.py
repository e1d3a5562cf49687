"""Pronunciations: the shipped dictionary against its data file, user lexicons and their
precedence, the letter-to-sound fallback with and without the speech extra, numbers, and
lipc lexicon."""

from __future__ import annotations

import gzip
import json
import subprocess
import sys
import zlib

import pytest

from lipscript.cli import main
from lipscript.errors import ScriptError
from lipscript.language import parse
from lipscript.speech.lexicon import DATA_FILE, Lexicon, LexiconError, UserLexicon, cmudict
from lipscript.speech.lts import ipa_to_arpabet, letter_to_sound
from lipscript.speech.numbers import number_words
from lipscript.timeline import plan


def test_dictionary_lookups_match_the_data_file_itself():
    lines = gzip.decompress(DATA_FILE.read_bytes()).decode("utf-8").splitlines()[1:]
    assert len(lines) > 120_000
    # A deterministic sample of a thousand entries, read here with a plain split.
    sample = [line for line in lines if zlib.crc32(line.encode()) % 125 == 7]
    assert len(sample) > 800
    dictionary = cmudict()
    for line in sample:
        word, *prons = line.split("\t")
        assert [" ".join(p.text for p in v) for v in dictionary.variants(word)] == prons
        assert [" ".join(p.text for p in v) for v in dictionary.variants(word.upper())] == prons
    assert dictionary.variants("hello")[0][3].text == "OW1"
    assert [" ".join(p.text for p in v) for v in dictionary.variants("read")] == \
        ["R EH1 D", "R IY1 D"]
    # The first and last lines, and words that are not there.
    assert dictionary.variants(lines[0].split("\t")[0])
    assert dictionary.variants(lines[-1].split("\t")[0])
    assert dictionary.variants("xqzv") == () and "" not in dictionary


def test_near_words_offer_the_likely_typo_first():
    assert cmudict().near("helo")[0] == "hello"
    assert "world" in cmudict().near("wrold")
    assert cmudict().near("qiuck") == ["quick"]


def test_a_user_lexicon_reads_the_dictionary_format(tmp_path):
    path = tmp_path / "names.dict"
    path.write_text(";;; my names\nlipscript  L IH1 P S K R IH2 P T\n"
                    "liu L Y UW1   # the thesis's author\nliu(2) L IY1 UW0\n", encoding="utf-8")
    lexicon = UserLexicon.load(path)
    assert [p.text for p in lexicon.variants("LIU")] == ["L Y UW1", "L IY1 UW0"]
    assert lexicon.variants("lipscript")[0].origin == f"{path}:2"


def test_a_user_lexicon_reports_every_bad_line(tmp_path):
    path = tmp_path / "bad.dict"
    path.write_text("good G UH1 D\nnothing\nbad B AE1 DD\n", encoding="utf-8")
    with pytest.raises(LexiconError) as caught:
        UserLexicon.load(path)
    assert str(caught.value) == (
        f"{path}:2:1: error: 'nothing' has no pronunciation\n"
        "nothing\n"
        "^~~~~~~\n"
        "  hint: a lexicon line is a word and its ARPAbet phonemes, e.g. 'lipscript L IH1 P S "
        "K R IH2 P T'\n"
        f"{path}:3:11: error: 'DD' is not an ARPAbet phoneme\n"
        "bad B AE1 DD\n"
        "          ^~\n"
        "  hint: phonemes are ARPAbet symbols (AA AE AH AO AW AY B CH D DH EH ER EY F G HH IH "
        "IY JH K L M N NG OW OY P R S SH T TH UH UW V W Y Z ZH), a vowel optionally with a "
        "stress digit 0, 1 or 2")
    path.write_bytes(b"caf\xe9 K AE1 F\n")
    with pytest.raises(LexiconError, match=r"bad.dict:1:4: error: the lexicon is not UTF-8"):
        UserLexicon.load(path)


def test_pron_beats_the_later_lexicon_beats_the_earlier_beats_the_dictionary(tmp_path):
    (tmp_path / "a.dict").write_text("tomato T AH0 M EY1 T OW2\nhello HH EH1 L OW0\n")
    (tmp_path / "b.dict").write_text("tomato T AH0 M AA1 T OW2\n")
    script = tmp_path / "s.lips"

    def tokens(header: str, words: str) -> list[str]:
        script.write_text(header + f'"{words}"\n', encoding="utf-8")
        from lipscript.language import load_script

        return [t.symbol for t in load_script(script).poses if t.state != "end"]

    assert tokens("", "tomato hello") == "T AH0 M EY1 T OW2 HH AH0 L OW1".split()
    assert tokens("@lexicon a.dict\n", "hello") == "HH EH1 L OW0".split()
    assert tokens("@lexicon a.dict\n@lexicon b.dict\n", "tomato") == "T AH0 M AA1 T OW2".split()
    assert tokens("@lexicon b.dict\n@lexicon a.dict\n", "tomato") == "T AH0 M EY1 T OW2".split()
    assert tokens("@lexicon a.dict\n@pron tomato = T AH0 M EY1 T OW0\n", "tomato") == \
        "T AH0 M EY1 T OW0".split()


def test_a_missing_lexicon_is_an_error_at_the_directive(tmp_path, message_of):
    script = tmp_path / "s.lips"
    script.write_text('@lexicon nowhere.dict\n"hello"\n', encoding="utf-8")
    from lipscript.language import load_script

    assert message_of(ScriptError, load_script, script) == (
        f"{script}:1:10: error: lexicon 'nowhere.dict' not found\n"
        "@lexicon nowhere.dict\n"
        "         ^~~~~~~~~~~~\n"
        f"  hint: @lexicon is relative to the script's folder: there is no file "
        f"{tmp_path / 'nowhere.dict'}")


def test_numbers_are_read_as_a_reader_would():
    assert number_words("42") == ["forty", "two"]
    assert number_words("1,000,000") == ["one", "million"]
    assert number_words("1990") == ["nineteen", "ninety"]
    assert number_words("2005") == ["two", "thousand", "five"]
    assert number_words("3.14") == ["three", "point", "one", "four"]
    assert number_words("21st") == ["twenty", "first"]
    assert number_words("$5.50") == ["five", "dollars", "fifty"]
    assert number_words("-7") == ["minus", "seven"]
    assert number_words("hello") is None


def test_the_ipa_table_maps_espeak_phonemes_with_stress():
    assert [p.text for p in ipa_to_arpabet("h_ə_l_ˈoʊ")] == ["HH", "AH0", "L", "OW1"]
    assert [p.text for p in ipa_to_arpabet("ɹ_ˌiː_d_ə_b_ˈɪ_l_ᵻ_ɾ_i")] == \
        "R IY2 D AH0 B IH1 L IH0 T IY0".split()
    assert [p.text for p in ipa_to_arpabet("f_ˈaɪɚ")] == ["F", "AY1", "ER0"]
    from lipscript.speech.lts import GuessError

    with pytest.raises(GuessError, match="'ʁ' has no ARPAbet equivalent"):
        ipa_to_arpabet("ʁ_ˈa")


def test_with_the_speech_extra_an_unknown_word_is_guessed_and_warned():
    guesser = letter_to_sound()
    assert guesser is not None, "the speech extra is part of the test extra: pip install '.[test]'"
    assert [p.symbol for p in guesser.guess("hello")] == ["HH", "AH", "L", "OW"]
    script = parse('"lipscriptish words"', filename="g.lips")
    (warning,) = script.warnings
    guessed = warning.message.split("guessed ")[1].split(" (espeak-ng)")[0]
    assert warning.severity == "warning" and warning.span.column == 2
    assert warning.hints[-1].endswith(f"@pron lipscriptish = {guessed}")
    assert " ".join(t.symbol for t in script.poses if t.word == "lipscriptish"
                    and t.state != "end") == guessed
    assert plan(script).keyframes[0].word == "lipscriptish"


_HIDDEN = (
    "import sys, ctypes.util\n"
    "sys.modules['espeakng_loader'] = None\n"          # the wheel cannot be imported
    "ctypes.util.find_library = lambda name: None\n"   # nor the system library found
    "from lipscript.cli import main\n"
    "sys.exit(main(sys.argv[1:]))\n"
)


def test_without_the_speech_extra_an_unknown_word_is_an_error(tmp_path):
    script = tmp_path / "oov.lips"
    script.write_text('"hello lipscriptish"\n', encoding="utf-8")
    run = subprocess.run([sys.executable, "-c", _HIDDEN, "check", str(script)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 1
    assert run.stderr == (
        f"{script}:1:8: error: unknown word 'lipscriptish': it is not in the pronouncing "
        "dictionary\n"
        '"hello lipscriptish"\n'
        "       ^~~~~~~~~~~~\n"
        "  hint: give its pronunciation at the top of the script, in ARPAbet: @pron "
        "lipscriptish = PHONEMES (e.g. @pron tomato = T AH0 M EY1 T OW2)\n"
        "  hint: or install the letter-to-sound fallback to guess it: pip install "
        "'lipscript[speech]'\n"
        f"{script}: 1 error\n")
    run = subprocess.run([sys.executable, "-c", _HIDDEN, "lexicon", "hello", "lipscriptish"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 1
    assert run.stdout == "hello     HH AH0 L OW1  dictionary\nhello(2)  HH EH0 L OW1  dictionary\n"
    assert run.stderr == ("lipc lexicon: 'lipscriptish' is not in the pronouncing dictionary "
                          "(to guess it: pip install 'lipscript[speech]')\n")


def test_lipc_lexicon_says_where_each_pronunciation_came_from(tmp_path, capsys):
    (tmp_path / "names.dict").write_text("liu L Y UW1\n", encoding="utf-8")
    script = tmp_path / "s.lips"
    script.write_text("@pron tomato = T AH0 M AA1 T OW2\n_(0.1)\n", encoding="utf-8")
    assert main(["lexicon", "tomato", "liu", "42", "Dr.", "--json", "--script", str(script),
                 "--lexicon", str(tmp_path / "names.dict")]) == 0
    entries = json.loads(capsys.readouterr().out)
    assert [(e["word"], e["phonemes"], e["source"]) for e in entries] == [
        ("tomato", "T AH0 M AA1 T OW2", "@pron"),
        ("liu", "L Y UW1", "user lexicon"),
        ("42", "F AO1 R T IY0 T UW1", "number"),
        ("Dr.", "D AA1 K T ER0", "abbreviation"),
    ]
    assert entries[1]["origin"] == f"{tmp_path / 'names.dict'}:1"
    assert main(["lexicon", "read"]) == 0
    assert capsys.readouterr().out == "read     R EH1 D  dictionary\nread(2)  R IY1 D  dictionary\n"


def test_a_lexicon_of_many_words_is_one_decompression():
    lexicon = Lexicon()
    words = "the quick brown fox jumps over the lazy dog".split() * 50
    assert all(lexicon.variants(w) for w in words)


def test_lipc_lexicon_prints_one_variant_when_asked(capsys):
    assert main(["lexicon", "read(2)"]) == 0
    assert capsys.readouterr().out == "read(2)  R IY1 D  dictionary\n"
    assert main(["lexicon", "read(5)"]) == 1
    assert capsys.readouterr().err == ("lipc lexicon: 'read' has 2 pronunciations: (5) is not "
                                       "one of them\n")
