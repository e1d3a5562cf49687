"""Importers: files written from each format's documentation become the scripts they mean,
and malformed files give positioned errors naming the file, the line and the label."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest

from lipscript.cli import main
from lipscript.errors import ScriptError, VisemeError
from lipscript.interchange import detect_format, import_file
from lipscript.interchange.maps import (is_arpabet, load_arkit_map, load_ipa_map,
                                        load_shape_map, pose_names, token_pose)
from lipscript.language import load_table
from lipscript.timeline import plan

DATA = Path(__file__).parent / "data" / "interchange"


def keyframes(script):
    """(token, viseme, state, time) of every keyframe of the planned script."""
    return [(k.token, k.viseme, k.state, k.time) for k in plan(script).keyframes]


def body(text: str) -> list:
    """The script's lines after the header and directives."""
    lines = text.splitlines()
    return lines[lines.index("") + 1:]


def errors(path, **options) -> str:
    with pytest.raises(ScriptError) as error:
        import_file(path, **options)
    return str(error.value)


def first_error_of(path, text: str) -> str:
    """Write ``text`` to ``path``: the first line of the error importing it must raise."""
    path.write_text(text)
    return errors(path).splitlines()[0]


def messages(path, **options) -> list:
    """The first line of each diagnostic (``FILE:LINE:COL: error: ...``)."""
    return [line for line in errors(path, **options).splitlines() if ": error: " in line]


def messages_of(path, text: str) -> list:
    """Write ``text`` to ``path``: :func:`messages` of importing it."""
    path.write_text(text)
    return messages(path)


# -- Praat TextGrid ------------------------------------------------------------------------


def test_an_mfa_arpabet_textgrid_becomes_words_with_exact_times():
    imported = import_file(DATA / "hello_arpabet.TextGrid")
    assert body(imported.text) == [
        "_(0.25)",
        "# hello",
        "HH(0.06) AH0(0.05) L(0.07) OW1(0.12) |",
        "_(0.05)",
        "# world",
        "W(0.06) ER1(0.12) L(0.08) D(0.14) |",
        "_(0.3)",
    ]
    assert "@fps 30" in imported.text.splitlines()
    timeline = plan(imported.script)
    # Each phone's keyframe is at the TextGrid's xmin, exactly; the last pause is the hold.
    times = [k.time for k in timeline.keyframes]
    assert times == [Fraction(s) for s in
                     "0 0.25 0.31 0.36 0.43 0.55 0.6 0.66 0.78 0.86 1".split()]
    assert timeline.duration == Fraction("1.3") and timeline.frame_rate == 30
    assert timeline.frame_count == 39  # 1.3 s at 30 fps, ending in a hold


def test_the_short_form_and_praatio_read_the_same_intervals(tmp_path):
    textgrid = pytest.importorskip("praatio.textgrid")
    reference = textgrid.openTextgrid(str(DATA / "hello_arpabet.TextGrid"), includeEmptyIntervals=True)
    short = tmp_path / "short.TextGrid"
    reference.save(str(short), format="short_textgrid", includeBlankSpaces=True)
    long_form = import_file(DATA / "hello_arpabet.TextGrid")
    short_form = import_file(short)
    assert body(short_form.text) == body(long_form.text)
    phones = [(Fraction(str(e.start)), Fraction(str(e.end)), e.label)
              for e in reference.getTier("phones").entries]
    mine = [(s.start, s.end, s.label) for s in long_form.timing.segments]
    assert [p for p in phones if p[2] not in ("", "sp")] == \
        [m for m in mine if m[2] not in ("", "sp")]


def test_a_utf16_textgrid_as_praat_writes_non_ascii_reads_the_same(tmp_path):
    utf16 = tmp_path / "hello.TextGrid"
    utf16.write_bytes((DATA / "hello_arpabet.TextGrid").read_text().encode("utf-16"))
    assert body(import_file(utf16).text) == body(import_file(DATA / "hello_arpabet.TextGrid").text)


def test_an_ipa_textgrid_with_speaker_tiers_maps_through_the_ipa_table():
    imported = import_file(DATA / "mama_ipa.TextGrid")
    assert imported.timing.details[0] == ("phones from tier 'speaker1 - phones', words from "
                                          "tier 'speaker1 - words'")
    assert body(imported.text) == [
        "_(0.1)",
        '# mama "papa"',
        "M(0.07) AA(0.16) M(0.07) AX(0.12) P(0.0525) AA(0.1275) P(0.09) AX(0.1225) |",
        "_(0.13)",
    ]
    ks = keyframes(imported.script)
    # A bare plosive keeps the language's rule: the release is 40 ms, the closure the rest.
    assert ("P(0.0525)", "PP", "start", Fraction("0.52")) in ks
    assert ("P(0.0525)", "PP", "end", Fraction("0.5325")) in ks


def test_ipa_labels_lose_diacritics_length_and_aspiration_but_keep_their_sounds():
    ipa = load_ipa_map()
    assert ipa.phonemes("tʰ") == ["T"] and ipa.phonemes("t͡ʃ") == ["CH"]
    assert ipa.phonemes("iː") == ["IY"] and ipa.phonemes("ɫ̩") == ["L"]
    assert ipa.phonemes("ç") == ["HH"]  # not c with a cedilla
    assert ipa.phonemes("aj") == ["AY"] and ipa.phonemes("dʒ") == ["JH"]
    assert ipa.phonemes("q") is None


def test_a_short_plosive_and_a_final_plosive_are_written_as_their_two_states(tmp_path,
                                                                              import_text):
    imported = import_text(tmp_path / "up.TextGrid",
                           'File type = "ooTextFile"\nObject class = "TextGrid"\n0\n0.4\n'
                           '<exists>\n1\n"IntervalTier"\n"phones"\n0\n0.4\n3\n0\n0.2\n"AH1"\n'
                           '0.2\n0.23\n"P"\n0.23\n0.4\n"P"\n')
    assert body(imported.text) == ["AH1(0.2) P.start(0.015) P.end(0.015) P.start(0.13) P.end(0.04)"]
    assert plan(imported.script).duration == Fraction("0.4")


def test_a_truncated_textgrid_says_where_it_ends(tmp_path):
    truncated = tmp_path / "cut.TextGrid"
    truncated.write_text((DATA / "hello_arpabet.TextGrid").read_text()[:700])
    assert errors(truncated) == (
        f"{truncated}:33:21: error: the file ends where the label of interval 5 of 5 in tier "
        "'words' should be (truncated?)\n"
        "            xmax = 1.\n"
        "                    ^")


def test_a_textgrid_with_wrong_types_overlaps_and_unknown_labels_reports_them_all(tmp_path):
    text = (DATA / "hello_arpabet.TextGrid").read_text()
    bad = tmp_path / "bad.TextGrid"
    bad.write_text(text.replace('"AH0"', '"AHX1"').replace("xmin = 0.36 ", "xmin = 0.34 "))
    assert errors(bad) == (
        f"{bad}:52:20: error: unknown phone label 'AHX1' in tier 'phones' (an ARPAbet tier)\n"
        '            text = "AHX1" \n'
        "                   ^~~~~~\n"
        "  hint: did you mean 'AH' or 'AX'?\n"
        f"{bad}:56:20: error: overlapping intervals: this one starts at 0.34 s, before the "
        "previous one ends (0.36 s)\n"
        '            text = "L" \n'
        "                   ^~~")
    typed = tmp_path / "typed.TextGrid"
    assert first_error_of(typed, text.replace("xmax = 0.25 ", 'xmax = "a" ', 1)) == (
        f"{typed}:17:20: error: expected the end time of interval 1 of 5 in tier 'words', "
        'found the text "a"')


def test_unsorted_intervals_and_a_missing_phones_tier(tmp_path):
    unsorted = tmp_path / "unsorted.TextGrid"
    assert first_error_of(unsorted, '"ooTextFile"\n"TextGrid"\n0 1 <exists> 1\n"IntervalTier" '
                                    '"phones" 0 1 2\n0.5 1 "AA"\n0 0.5 "M"\n') == (
        f"{unsorted}:6:7: error: intervals are not in time order: this one starts at 0 s, the "
        "previous one at 0.5 s")
    no_phones = tmp_path / "tiers.TextGrid"
    no_phones.write_text('"ooTextFile"\n"TextGrid"\n0 1 <exists> 2\n"IntervalTier" "a" 0 1 1\n'
                         '0 1 "AA"\n"IntervalTier" "b" 0 1 1\n0 1 "AA"\n')
    assert errors(no_phones) == (f"{no_phones}: error: no phones tier (the tiers: 'a', 'b')\n"
                                 "  hint: name the tier with --tier NAME, or call it 'phones'")
    assert body(import_file(no_phones, tier="b").text) == ["AA(1)"]


def test_a_binary_praat_file_is_refused_with_the_fix(tmp_path):
    binary = tmp_path / "grid.TextGrid"
    binary.write_text('"ooBinaryFile"\n')
    assert errors(binary).splitlines()[::3] == [
        f'{binary}:1:1: error: not a Praat text file: the file type is "ooBinaryFile"',
        "  hint: save it in Praat as a text file (Save as text file...)"]


# -- Gentle --------------------------------------------------------------------------------


def test_gentle_words_become_phones_with_positions_stripped_and_unknown_words_noted():
    imported = import_file(DATA / "hello_gentle.json")
    assert imported.format == "gentle"
    assert imported.timing.details == ("not found in the audio, left out: 'again'",
                                       "not in Gentle's dictionary, shown as AX: 'zorblax'")
    assert body(imported.text) == [
        "_(0.25)", "# Hello", "HH(0.06) AH(0.05) L(0.07) OW(0.12) |", "_(0.05)",
        "# world", "W(0.06) ER(0.12) L(0.08) D(0.14) |", "_(0.2)", "# zorblax", "AX(0.3) |"]


def test_malformed_gentle_json_names_the_json_path_at_the_value(tmp_path):
    bad = tmp_path / "gentle.json"
    bad.write_text('{"words": [{"word": "a", "case": "success", "start": "0", "end": 1,\n'
                   ' "phones": [{"phone": "qq_S", "duration": 0.1}, {"phone": "m_B"}]}]}\n')
    assert errors(bad) == (
        f'{bad}:1:54: error: $.words[0].start: expected a number, found a string\n'
        '{"words": [{"word": "a", "case": "success", "start": "0", "end": 1,\n'
        "                                                     ^~~")
    bad.write_text('{"words": [{"word": "a", "case": "success", "start": 0, "end": 1,\n'
                   ' "phones": [{"phone": "qq_S", "duration": 0.1}, {"phone": "m_B"}]}]}\n')
    assert messages(bad) == [
        f"{bad}:2:23: error: $.words[0].phones[0].phone: unknown phone 'qq_S' (Gentle's phones "
        "are ARPAbet, e.g. 'hh_B')",
        f"{bad}:2:49: error: $.words[0].phones[1]: missing member 'duration'"]


def test_gentle_words_that_overlap_and_a_truncated_file(tmp_path):
    bad = tmp_path / "gentle.json"
    bad.write_text('{"words": [\n'
                   '{"word": "a", "case": "success", "start": 0, "end": 0.3, "phones": '
                   '[{"phone": "ah_S", "duration": 0.3}]},\n'
                   '{"word": "b", "case": "success", "start": 0.2, "end": 0.4, "phones": '
                   '[{"phone": "b_S", "duration": 0.2}]}]}\n')
    assert messages(bad) == [f"{bad}:3:81: error: overlapping phones: this one starts at "
                             "0.2 s, before the previous one ends (0.3 s)"]
    bad.write_text('{"words": [{"word": "a", "case": "success", "start": 0, "end": 0.3, "pho')
    assert messages(bad) == [f"{bad}:1:69: error: invalid JSON: a string is not closed "
                             "(truncated?)"]
    bad.write_text('{"words": [{"word": "a", "case": "success", "start": 0, "end": 0.3')
    assert messages(bad) == [f"{bad}:1:67: error: invalid JSON: the file ends inside an "
                             "object (truncated?)"]


# -- Rhubarb -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["hello_rhubarb.tsv", "hello_rhubarb.json", "hello_rhubarb.xml"])
def test_rhubarb_cues_in_each_format_map_to_their_shapes(name):
    imported = import_file(DATA / name)
    assert imported.format == "rhubarb"
    tokens = body(imported.text)[0].split()
    assert tokens[:9] == ["_(0.05)", "AA(0.22)", "EH(0.04)", "s(0.12)", "_(0.04)",
                          "p.start(0.15)", "UW(0.13)", "f(0.15)", "l(0.15)"]
    # The TSV's last line is the end (a final rest pose); JSON and XML give ends instead.
    assert tokens[9:] == (["_"] if name.endswith(".tsv") else [])
    assert ("# audio: hello.wav" in imported.text or "@audio hello.wav" in imported.text) \
        == (not name.endswith(".tsv"))


def test_malformed_rhubarb_files(tmp_path):
    tsv = tmp_path / "bad.tsv"
    tsv.write_text("0.00\tX\n0.05\tD\n0.02\tQ\n0.31 B\n")
    assert errors(tsv) == (
        f"{tsv}:3:1: error: cues are not in time order: this one starts at 0.02 s, the previous "
        "one at 0.05 s\n0.02\tQ\n^~~~~~\n  hint: sort them by start time\n"
        f"{tsv}:3:6: error: unknown mouth shape 'Q'\n0.02\tQ\n    \t^\n"
        "  hint: Rhubarb's shapes are A B C D E F G H X\n"
        f"{tsv}:4:1: error: expected a time and a shape separated by a tab, found 1 field\n"
        "0.31 B\n^~~~~~\n  hint: a Rhubarb TSV line is START<tab>SHAPE, e.g. 0.05\tD")
    json_file = tmp_path / "bad.json"
    cue = '{"mouthCues": [{"start": 0.1, "end": 0.05, "value": "A"}'
    assert first_error_of(json_file, cue) == (
        f"{json_file}:1:57: error: invalid JSON: the file ends inside an array (truncated?)")
    assert first_error_of(json_file, cue + "]}") == (
        f"{json_file}:1:16: error: empty or reversed cue: it ends at 0.05 s, not after its "
        "start 0.1 s")
    xml = tmp_path / "bad.xml"
    assert messages_of(xml, '<rhubarbResult><mouthCues>\n<mouthCue start="0.1">Z</mouthCue>\n'
                            '</mouthCues></rhubarbResult>\n') == [
        f"{xml}:2:1: error: <mouthCue> has no 'end' attribute",
        f"{xml}:2:1: error: unknown mouth shape 'Z'"]
    truncated = '<rhubarbResult><mouthCues>\n<mouthCue start="0.1" end="0.2">A</mouthCue>\n'
    assert first_error_of(xml, truncated) == f"{xml}:3:1: error: invalid XML: no element found"


# -- Azure and Polly -----------------------------------------------------------------------


def test_azure_ticks_are_exact_and_ids_map_through_the_table():
    imported = import_file(DATA / "hello_azure.json")
    assert imported.format == "azure"
    assert body(imported.text) == [
        "_(0.1) HH(0.0625) EH(0.075) l(0.075) OW(0.1875) UW(0.075) ER(0.125) l(0.075) t(0.075) _"]
    assert keyframes(imported.script)[1][3] == Fraction(1000000, 10_000_000)


def test_azure_camel_case_and_bad_events(tmp_path):
    camel = tmp_path / "camel.json"
    camel.write_text('{"visemes": [{"audioOffset": 0, "visemeId": 21}, '
                     '{"audioOffset": 1000000, "visemeId": 2}]}')
    assert body(import_file(camel).text) == ["p.start(0.1) AA"]
    bad = tmp_path / "bad.json"
    assert messages_of(bad, '[{"AudioOffset": 500000, "VisemeId": 22},\n'
                            ' {"AudioOffset": -1, "VisemeId": 3},\n'
                            ' {"AudioOffset": 100, "VisemeId": "x"}]') == [
        f"{bad}:1:38: error: $[0].VisemeId: unknown viseme ID 22",
        f"{bad}:2:18: error: $[1].AudioOffset: an audio offset cannot be negative, found -1",
        f"{bad}:3:35: error: $[2].VisemeId: expected a number, found a string"]


def test_polly_speech_marks_keep_words_and_milliseconds():
    imported = import_file(DATA / "mary_polly.marks")
    assert imported.format == "polly"
    assert body(imported.text) == [
        "_(0.006)",
        "# Mary", "p.start(0.067) EH(0.107) r(0.112) IY(0.081) |",
        "# had", "k(0.087) AA(0.061) t(0.083) |",
        "# a", "AX(0.039) |",
        "# little", "t(0.096) IY(0.03) t(0.03) t(0.083) |",
        "# lamb", "t(0.082) AA(0.118) p.start(0.118) |",
        "_"]
    ks = plan(imported.script).keyframes
    assert ks[-1].time == Fraction("1.2") and ks[-1].viseme == "sil"


def test_polly_letters_are_case_sensitive_and_lines_are_checked_one_by_one(tmp_path):
    bad = tmp_path / "bad.marks"
    assert messages_of(bad, '{"time":6,"type":"viseme","value":"P"}\n'
                            '{"time":3,"type":"viseme","value":"a"}\n'
                            '{"time":"7","type":"viseme","value":"a"}\nnot json\n') == [
        f"{bad}:1:35: error: $.value: unknown viseme 'P' (did you mean 'p'?)",
        f"{bad}:2:1: error: viseme marks are not in time order: this one starts at 0.003 s, "
        "the previous one at 0.006 s",
        f"{bad}:3:9: error: $.time: expected a number, found a string",
        f"{bad}:4:1: error: invalid JSON: expected a value, found 'n'"]
    assert "  hint: Polly's viseme letters are p t S T f k i r s u @ a e E o O sil (case " \
        "matters)" in errors(bad)


# -- Papagayo and Moho ---------------------------------------------------------------------


def test_a_papagayo_project_keeps_its_rate_audio_and_words():
    imported = import_file(DATA / "hello.pgo")
    assert imported.format == "papagayo" and imported.script.directives.fps == 24
    assert body(imported.text) == [
        "_(0.125)", "# hello", "s(0.083333) EH(0.083333) l(0.083334) OW(0.166666) |",
        "_(0.041667)", "# world", "w(0.125) EH(0.125) l(0.083333) s(0.083334) |"]
    assert "rounded down to the microsecond" in imported.text
    # Frame times are k/24 s rounded down to the microsecond: every frame still shows the
    # phoneme whose frame it is.
    timeline = plan(imported.script)
    assert timeline.unshown_keyframes() == ()
    starts = [round(k.time * 24, 3) for k in timeline.keyframes]
    assert starts == [0, 3, 5, 7, 9, 13, 14, 17, 20, 22]


def test_moho_switch_data_counts_frames_from_one_at_the_given_rate():
    imported = import_file(DATA / "hello.dat")
    assert [round(k.time * 24) for k in plan(imported.script).keyframes] == \
        [0, 3, 5, 7, 9, 12, 14, 17, 20, 22, 24]
    at_30 = import_file(DATA / "hello.dat", fps=30)
    assert plan(at_30.script).keyframes[1].time == Fraction(3, 30)


def test_malformed_pgo_and_dat(tmp_path):
    pgo = tmp_path / "bad.pgo"
    head = "lipsync version 1\nhello.wav\n24\n30\n1\n\tVoice 1\n\thello\n\t1\n"
    assert messages_of(pgo, head + "\t\thello\n\t\t3\n\t\t12\n\t\t1\n\t\t\thello 3 12 2\n"
                                   "\t\t\t\t3 etc\n\t\t\t\t14 Q\n") == [
        f"{pgo}:15:5: error: phoneme at frame 14 lies outside its word 'hello' (frames 3 to 12)",
        f"{pgo}:15:5: error: unknown mouth shape 'Q' (did you mean 'WQ'?)"]
    assert first_error_of(pgo, head) == (
        f"{pgo}:8:2: error: the file ends where a phrase's text should be (truncated?)")
    dat = tmp_path / "bad.dat"
    assert messages_of(dat, "MohoSwitch1\n1 rest\nfive AI\n4 XYZ\n") == [
        f"{dat}:3:1: error: expected FRAME SHAPE (a frame number from 1 and a shape), found "
        "'five AI'",
        f"{dat}:4:1: error: unknown mouth shape 'XYZ'"]


# -- detection, the command line, the data files --------------------------------------------


def test_formats_are_told_by_suffix_or_content():
    assert [detect_format(DATA / n) for n in (
        "hello_arpabet.TextGrid", "hello_gentle.json", "hello_rhubarb.json", "hello_azure.json",
        "mary_polly.marks", "hello.pgo", "hello.dat", "hello_rhubarb.tsv")] == [
        "textgrid", "gentle", "rhubarb", "azure", "polly", "papagayo", "moho", "rhubarb"]


def test_lipc_import_writes_the_script_and_says_how(tmp_path, capsys):
    out = tmp_path / "hello.lips"
    assert main(["import", str(DATA / "hello_rhubarb.json"), "-o", str(out)]) == 0
    assert capsys.readouterr().err == (
        f"lipc: {out}: 9 poses from {DATA / 'hello_rhubarb.json'} (Rhubarb Lip Sync cues "
        "(JSON)); @fps 30 (the source names none), since exact times would make the frame "
        "period absurdly fine\n")
    text = out.read_text()
    assert text.startswith(f"# hello.lips: Rhubarb Lip Sync cues (JSON) from {DATA / 'hello_rhubarb.json'}")
    # The source names hello.wav, which is not there: a comment, so the script still checks.
    assert "# audio: hello.wav (named by the source; not found)" in text
    assert main(["check", str(out)]) == 0


def test_the_sources_audio_is_named_relative_to_the_script(tmp_path, capsys):
    source = tmp_path / "cues"
    source.mkdir()
    (source / "hello.json").write_text((DATA / "hello_rhubarb.json").read_text())
    (source / "hello.wav").write_bytes(b"RIFF" + bytes(40))
    (tmp_path / "scripts").mkdir()
    out = tmp_path / "scripts" / "hello.lips"
    assert main(["import", str(source / "hello.json"), "-o", str(out)]) == 0
    assert "@audio ../cues/hello.wav" in out.read_text().splitlines()
    script = import_file(source / "hello.json").script  # named by the source: beside it
    assert script.directives.audio == "hello.wav"


def test_lipc_import_errors_exit_1_without_output(tmp_path, capsys):
    bad = tmp_path / "bad.tsv"
    bad.write_text("0.00\tQ\n")
    assert main(["import", str(bad), "-o", str(tmp_path / "x.lips")]) == 1
    assert capsys.readouterr().err.startswith(f"{bad}:1:6: error: unknown mouth shape 'Q'")
    assert not list(tmp_path.glob("*.lips")) and not list(tmp_path.glob(".*"))
    unknown = tmp_path / "what.json"
    unknown.write_text("[1, 2]")
    assert main(["import", str(unknown)]) == 1
    assert capsys.readouterr().err == (f"{unknown}: error: cannot tell the format of this file\n"
                                       "  hint: give it with --from: textgrid, gentle, rhubarb, "
                                       "azure, polly, papagayo, moho\n")


def test_lipc_plan_reads_a_textgrid_directly(capsys):
    assert main(["plan", str(DATA / "hello_arpabet.TextGrid")]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == (
        "fixed rate 30 fps, 39 frames, duration 1.3 s, final hold 0.3 s")


def test_every_label_of_every_shape_set_is_a_valid_token_and_every_pose_exports():
    table = load_table()
    poses = pose_names(table)
    for name in ("rhubarb", "preston_blair", "azure", "polly"):
        shapes = load_shape_map(name)
        for token in shapes.labels.values():
            assert token_pose(token, table) in poses
        if shapes.from_poses:
            assert set(shapes.from_poses) == set(poses)
            # A pose's shape imports back as a token whose pose exports as the same shape.
            for pose, label in shapes.from_poses.items():
                assert shapes.label_of(token_pose(shapes.token(label), table)) == label
    assert len(load_shape_map("azure").labels) == 22 and load_arkit_map().names[0] == "jawOpen"
    assert all(is_arpabet(s) for s in load_ipa_map().symbols.values())


def test_a_bad_map_file_names_the_file_and_key(tmp_path, monkeypatch):
    import lipscript.interchange.maps as maps

    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "rhubarb.yaml").write_text("labels: {A: qq}\n")
    monkeypatch.setattr(maps, "maps_dir", lambda: tmp_path / "maps")
    maps.load_shape_map.cache_clear()
    try:
        with pytest.raises(VisemeError) as error:
            maps.load_shape_map("rhubarb")
        assert str(error.value) == f"{tmp_path / 'maps' / 'rhubarb.yaml'}: labels.A: unknown phoneme 'qq'"
    finally:
        maps.load_shape_map.cache_clear()


@pytest.mark.slow
def test_a_still_of_a_textgrid_is_the_frame_of_its_imported_script(tmp_path, cache_dir):
    """`frame_png` reads another tool's timing as `compile` does: the still at 0.3 s of the
    TextGrid is the still of the script it imports to, pixel for pixel."""
    from PIL import Image

    from lipscript.compiler import frame_png

    grid = DATA / "hello_arpabet.TextGrid"
    script = tmp_path / "imported.lips"
    script.write_text(import_file(grid).text)
    from_grid = frame_png(grid, tmp_path / "grid.png", at=0.3, size=(160, 120))
    from_script = frame_png(script, tmp_path / "script.png", at=0.3, size=(160, 120))
    assert (Image.open(from_grid).tobytes() == Image.open(from_script).tobytes())
    with pytest.raises(Exception, match=r"time 99 s is outside the script's timeline"):
        frame_png(grid, tmp_path / "late.png", at=99.0)
