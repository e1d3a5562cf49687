"""The IPA phone inventory (visemes/phonemes.yaml's ipa: section, lipscript.speech.ipa):
espeak-ng's phones for 20 languages mapped, IPA in scripts, its diagnostics."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from lipscript.language import load_table, parse
from lipscript.speech.ipa import load_inventory, phones_from_espeak, unmapped

LANGUAGES = "en de fr es it pt nl sv pl cs ru tr fi el hi ar cmn ja ko vi".split()
DATA = Path(__file__).resolve().parent / "data" / "languages"


def test_each_language_has_a_paragraph_of_fifty_words_and_its_phones():
    coverage = yaml.safe_load((DATA / "phones.yaml").read_text(encoding="utf-8"))
    assert sorted(coverage) == sorted(LANGUAGES)
    for lang in LANGUAGES:
        assert (DATA / f"{lang}.txt").is_file()
        assert coverage[lang]["words"] >= 50, lang   # espeak-ng's WORD events


@pytest.mark.parametrize("lang", LANGUAGES)
def test_every_phone_espeak_emits_for_the_language_is_mapped(lang):
    coverage = yaml.safe_load((DATA / "phones.yaml").read_text(encoding="utf-8"))[lang]
    names = coverage["events"] + coverage["letter_to_sound"]
    assert unmapped(names, lang) == []


def test_every_inventory_phone_has_a_class_a_duration_and_a_reason():
    table = load_table()
    for key, entry in load_inventory().entries.items():
        phoneme = table.get(f"/{key}/")
        assert phoneme is not None, key
        assert phoneme.viseme in table.viseme_classes() and phoneme.duration > 0
        assert entry.why.strip()


@pytest.mark.parametrize("ipa, lang, expected", [
    ("ˈy", "fr", ["/ˈy/"]), ("ʁ", "fr", ["/ʁ/"]), ("ə-", "fr", ["AX"]),
    ("ˈɑ̃", "fr", ["AA1"]), ("ˈyː", "de", ["/ˈyː/"]), ("ʏ", "de", ["/ʏ/"]),
    ("tɕh", "cmn", ["/tɕ/"]), ("ts.h", "cmn", ["/ts/"]), ("ˈiou", "cmn", ["IY1", "OW", "UW"]),
    ("ˈaiɜ", "cmn", ["AA1", "IY"]), ("ʲ", "pl", []), ("(en)", "ja", []),
    ("r̝̊", "cs", ["/r/"]), ("ɯᵝ", "ja", ["/ɯ/"]), ("dʲ", "ru", ["D"]), ("kʰ", "hi", ["K"]),
    ("m_ˈa_m_a", "it", ["M", "AA1", "M", "AA"]), ("b_ˈɛ_ɾ_ɔ", "es", ["B", "EH1", "/ɾ/", "AO"]),
])
def test_espeak_phones_become_script_phones(ipa, lang, expected):
    assert [p.text for p in phones_from_espeak(ipa, lang)] == expected


def test_english_keeps_its_arpabet_table():
    """English voices go through data/ipa_arpabet.yaml first: unstressed vowels 0, the
    r-coloured vowel and its r one phone, as before."""
    assert [p.text for p in phones_from_espeak("h_ə_l_ˈoʊ w_ˈɜː_l_d", "en-us")] == \
        ["HH", "AH0", "L", "OW1", "W", "ER1", "L", "D"]
    assert [p.text for p in phones_from_espeak("f_ˈɑːɹ_ɹ", "en")] == ["F", "AA1", "R"]


def test_ipa_phones_in_a_script():
    script = parse("/ˈy/(0.12) /yː/ /ʁ/ /p/ /β/ /ɑ̃/ /p/.start AA1")
    poses = script.poses
    assert [p.phoneme.viseme for p in poses] == ["ww", "ww", "kk", "PP", "PP", "aa", "PP", "aa"]
    assert poses[0].duration == pytest.approx(0.12)
    assert float(poses[1].phoneme.duration) == 0.24        # /y/ 160 ms, long: 1.5 x
    assert poses[3].phoneme.plosive and poses[3].is_bare_plosive
    assert poses[4].state == "end" and not poses[4].phoneme.plosive   # lips nearly closed
    assert poses[5].phoneme is not None and poses[5].phoneme.viseme == "aa"


def test_aliases_mean_what_the_arpabet_symbols_mean():
    table = load_table()
    for key, entry in load_inventory().entries.items():
        if entry.alias is not None:
            ipa, plain = table.get(f"/{key}/"), table.get(entry.alias)
            assert (ipa.viseme, ipa.plosive, ipa.duration) == \
                (plain.viseme, plain.plosive, plain.duration), key


@pytest.mark.parametrize("source, message", [
    ("/Y/", "<string>:1:1: error: unknown IPA phone '/Y/'\n/Y/\n^~~\n"
            "  hint: the IPA inventory (the phoneme table's ipa: section) has no 'Y' "
            "(latin capital letter y)\n  hint: did you mean 'Y', '/j/' or '/y/'?"),
    ("/sh/", "<string>:1:1: error: unknown IPA phone '/sh/'\n/sh/\n^~~~\n"
             "  hint: '/sh/' is 2 phones (/s/ /h/): write one phone between slashes\n"
             "  hint: did you mean 'sh', '/ʃ/' or '/s/'?"),
    ("/ʘ/", "<string>:1:1: error: unknown IPA phone '/ʘ/'\n/ʘ/\n^~~\n"
            "  hint: the IPA inventory (the phoneme table's ipa: section) has no 'ʘ' "
            "(latin letter bilabial click)"),
])
def test_unknown_ipa_phones_are_diagnostics_with_did_you_mean(source, message):
    from lipscript.errors import ScriptError

    with pytest.raises(ScriptError) as error:
        parse(source)
    assert str(error.value).startswith(message)
