"""Imported timing files and batch manifests are read safely: numbers, nesting, escapes,
sizes and file kinds are bounded and every mistake is a positioned diagnostic naming the
file; a sound file outside the imported file's folder is not used; no slow path is
quadratic. Each test is one case of the audit (issue 28)."""

from __future__ import annotations

import io
import os
import random
from pathlib import Path

import pytest

from lipscript.batch.manifest import ManifestError, read_manifests
from lipscript.cli import main
from lipscript.commands import load_checked
from lipscript.compiler import audio_of, read_script
from lipscript.errors import LipscriptError, ScriptError
from lipscript.interchange import import_file, located, textgrid
from lipscript.timeline import plan

DATA = Path(__file__).parent / "data" / "interchange"
HUGE = "1e200000000"  # Fraction(HUGE) is a 200-million-digit integer: hours of a core


def first_error(path, **options) -> str:
    """The first diagnostic's first line, ``FILE:LINE:COL: error: ...``."""
    with pytest.raises(ScriptError) as caught:
        import_file(path, **options)
    return caught.value.diagnostics[0].render().splitlines()[0]


def manifest_errors(*paths) -> list:
    with pytest.raises(ManifestError) as caught:
        read_manifests([str(p) for p in paths])
    return [d.render().splitlines()[0] for d in caught.value.diagnostics]


def textgrid_text(intervals, words=()) -> str:
    """A short-form TextGrid: a phones tier of ``intervals`` ((start, end, label) with
    times as text) and, when given, a words tier."""
    def tier(name, items):
        end = items[-1][1] if items else "0"
        return ['"IntervalTier"', f'"{name}"', "0", end, str(len(items)),
                *(f'{a}\n{b}\n"{label}"' for a, b, label in items)]

    end = intervals[-1][1] if intervals else "0"
    tiers = [tier("phones", intervals)] + ([tier("words", words)] if words else [])
    lines = ['File type = "ooTextFile"', 'Object class = "TextGrid"', "", "0", end,
             "<exists>", str(len(tiers))] + [line for t in tiers for line in t]
    return "\n".join(lines) + "\n"


# -- a few bytes hang a core: numbers bounded where they are parsed -----------------------


def test_a_huge_exponent_in_a_rhubarb_tsv_is_a_positioned_error(tmp_path):
    path = tmp_path / "e.tsv"
    path.write_text(f"0.00\tX\n{HUGE}\tA\n")
    assert first_error(path) == (
        f"{path}:2:1: error: expected a time in seconds, found '{HUGE}': the exponent "
        "200000000 is out of range (at most ±100)")


def test_a_huge_exponent_in_a_textgrid_is_a_positioned_error(tmp_path):
    path = tmp_path / "e.TextGrid"
    path.write_text(textgrid_text([("0", HUGE, "AH0")]))
    assert first_error(path) == (
        f"{path}:5:1: error: the grid's end time (xmax): the exponent 200000000 is out of "
        "range (at most ±100)")


@pytest.mark.parametrize("name, text, column, where", [
    ("azure.json", '[{"AudioOffset": 0, "VisemeId": 0}, {"AudioOffset": %s, "VisemeId": 1}]',
     53, "$[1].AudioOffset"),
    ("rhubarb.json", '{"mouthCues": [{"start": 0, "end": %s, "value": "A"}]}', 36,
     "$.mouthCues[0].end"),
    ("polly.marks", '{"time": %s, "type": "viseme", "value": "p"}', 10, "$.time"),
    ("gentle.json", '{"words": [{"word": "a", "case": "success", "start": 0, "end": 1, '
     '"phones": [{"phone": "ah_S", "duration": %s}]}]}', 108, "$.words[0].phones[0].duration"),
])
def test_a_huge_exponent_in_a_json_import_is_an_error_at_the_number(tmp_path, name, text,
                                                                     column, where):
    path = tmp_path / name
    path.write_text(text % HUGE)
    assert first_error(path) == (f"{path}:1:{column}: error: {where}: the exponent 200000000 "
                                 "is out of range (at most ±100)")


def test_a_number_of_5000_digits_is_refused_before_int_reads_it(tmp_path):
    path = tmp_path / "azure.json"
    path.write_text('[{"AudioOffset": %s, "VisemeId": 0}]' % ("1" * 5000))
    assert first_error(path) == (f"{path}:1:18: error: $[0].AudioOffset: a number of 5,000 "
                                 "characters (at most 100 are read)")
    dat = tmp_path / "f.dat"
    dat.write_text("MohoSwitch1\n1 rest\n%s etc\n" % ("9" * 5000))
    assert first_error(dat).startswith(f"{dat}:3:1: error: expected FRAME SHAPE (a frame "
                                       "number from 1 and a shape), found '99999")
    pgo = tmp_path / "f.pgo"
    pgo.write_text((DATA / "hello.pgo").read_text().replace("\n24\n", "\n%s\n" % ("9" * 5000), 1))
    assert first_error(pgo).startswith(f"{pgo}:3:1: error: expected the frame rate, found '999")


def test_times_past_a_million_seconds_are_errors_at_their_cue(tmp_path):
    path = tmp_path / "far.tsv"
    path.write_text("0.00\tX\n2000000\tA\n2000001\tX\n")
    with pytest.raises(ScriptError) as caught:
        import_file(path)
    assert [d.render().splitlines()[0] for d in caught.value.diagnostics] == [
        f"{path}:{line}:1: error: this cue lasts past 1,000,000 s, the latest time an import "
        "holds (11.6 days)" for line in (2, 3)]


def test_a_huge_fps_in_a_manifest_is_an_error_at_its_cell(tmp_path):
    csv = tmp_path / "m.csv"
    csv.write_text(f"script,fps\na.lips,{HUGE}\n")
    jsonl = tmp_path / "m.jsonl"
    jsonl.write_text('{"script": "a.lips", "fps": "%s"}\n{"script": "b.lips", "fps": %s}\n'
                     % (HUGE, HUGE))
    assert manifest_errors(csv, jsonl) == [
        f"{csv}:2:8: error: invalid frame rate '{HUGE}': at most 24 characters and no "
        "exponent over 99 (e.g. 30 or 29.97)",
        f"{jsonl}:1:22: error: invalid frame rate '{HUGE}': at most 24 characters and no "
        "exponent over 99 (e.g. 30 or 29.97)",
        f"{jsonl}:2:29: error: $.fps: the exponent 200000000 is out of range (at most ±100)"]


# -- an imported timing file picks any sound on the machine ------------------------------


def rhubarb_json(sound: str) -> str:
    return ('{"metadata": {"soundFile": "%s", "duration": 1}, "mouthCues": '
            '[{"start": 0, "end": 0.5, "value": "A"}, {"start": 0.5, "end": 1, "value": "X"}]}'
            % sound)


@pytest.fixture
def outside_sound(tmp_path):
    """A real sound file outside the folder ``tmp_path / 'cues'`` of the imported files."""
    (tmp_path / "cues" / "sub").mkdir(parents=True)
    sound = tmp_path / "secret.wav"
    sound.write_bytes(b"RIFF" + bytes(40))
    return sound


@pytest.mark.parametrize("named", ["absolute", "../secret.wav"])
def test_a_rhubarb_sound_file_outside_its_folder_is_a_warning_and_no_audio(tmp_path,
                                                                          outside_sound, named,
                                                                          import_text):
    sound = str(outside_sound) if named == "absolute" else named
    path = tmp_path / "cues" / "cues.json"
    imported = import_text(path, rhubarb_json(sound))
    assert imported.script.directives.audio is None
    assert f"# audio: {sound} (named by the source; outside the source's folder; not used)" \
        in imported.text.splitlines()
    rendered = [w.render().splitlines() for w in imported.script.warnings]
    assert [(lines[0], lines[-1]) for lines in rendered] == [(
        f"{path}:1:28: warning: $.metadata.soundFile: the sound file '{sound}' is outside "
        "this file's folder; it is not used",
        "  hint: give the sound on the command line to use it: --audio FILE")]
    # What lipc compile reads: no sound unless named on its command line.
    script = read_script(path)
    assert audio_of(script) is None
    assert audio_of(script, str(outside_sound)) == outside_sound
    err = io.StringIO()
    load_checked(str(path), err)
    assert "warning: $.metadata.soundFile: the sound file" in err.getvalue()


def test_an_xml_and_a_papagayo_sound_outside_the_folder_are_not_used(tmp_path, outside_sound):
    xml = tmp_path / "cues" / "cues.xml"
    xml.write_text((DATA / "hello_rhubarb.xml").read_text().replace(
        "<soundFile>", f"<soundFile>{outside_sound}", 1).replace(
        f"{outside_sound}hello.wav", str(outside_sound)))
    pgo = tmp_path / "cues" / "hello.pgo"
    lines = (DATA / "hello.pgo").read_text().split("\n")
    lines[1] = "../secret.wav"
    pgo.write_text("\n".join(lines))
    for path, where in ((xml, "<soundFile>"), (pgo, "the sound file")):
        imported = import_file(path)
        assert imported.script.directives.audio is None
        assert [w.message for w in imported.script.warnings] == [
            f"{where}: the sound file '{imported.timing.audio}' is outside this file's "
            "folder; it is not used"]


def test_a_sound_in_the_files_folder_or_below_is_used_and_a_link_out_is_not(tmp_path,
                                                                            outside_sound,
                                                                            import_text):
    inside = tmp_path / "cues" / "sub" / "hello.wav"
    inside.write_bytes(b"RIFF" + bytes(40))
    path = tmp_path / "cues" / "cues.json"
    imported = import_text(path, rhubarb_json("sub/hello.wav"))
    assert imported.script.directives.audio == "sub/hello.wav"
    assert imported.script.warnings == ()
    link = tmp_path / "cues" / "link.wav"
    link.symlink_to(outside_sound)
    path.write_text(rhubarb_json("link.wav"))
    assert import_file(path).script.directives.audio is None


def test_a_sound_name_with_a_nul_or_a_line_break_is_a_comment_and_no_traceback(tmp_path):
    path = tmp_path / "cues.json"
    for escaped, shown in (("\\u0000", "\\x00"), ("\\n@fps 1", "\\n@fps 1")):
        path.write_text(rhubarb_json(f"a{escaped}.wav"))
        imported = import_file(path)
        assert imported.script.directives.audio is None
        assert f"# audio: a{shown}.wav (named by the source; not found)" in imported.text
    pgo = tmp_path / "hello.pgo"
    lines = (DATA / "hello.pgo").read_text().split("\n")
    lines[1] = "a\0b.wav"
    pgo.write_text("\n".join(lines))
    assert "# audio: a\\x00b.wav (named by the source; not found)" in import_file(pgo).text


def test_a_word_with_a_line_break_stays_in_its_comment(tmp_path, import_text):
    imported = import_text(tmp_path / "gentle.json",
                           '{"words": [{"word": "hi\\nAA(9)", "case": "success", "start": 0, '
                           '"end": 0.2, "phones": [{"phone": "hh_B", "duration": 0.1}, '
                           '{"phone": "ay_E", "duration": 0.1}]}]}')
    assert "# hi\\nAA(9)" in imported.text.splitlines()
    assert [k.token for k in plan(imported.script).keyframes if k.token != "_"] == ["HH(0.1)", "AY(0.1)"]


def test_lipc_import_prints_the_sound_warning(tmp_path, outside_sound, capsys):
    path = tmp_path / "cues" / "cues.json"
    path.write_text(rhubarb_json(str(outside_sound)))
    assert main(["import", str(path)]) == 0
    assert f"{path}:1:28: warning: $.metadata.soundFile" in capsys.readouterr().err


# -- tracebacks instead of diagnostics ----------------------------------------------------


@pytest.mark.parametrize("name", ["gentle.json", "rhubarb.json", "azure.json", "polly.marks"])
def test_json_nested_a_thousand_deep_is_a_positioned_error(tmp_path, name):
    path = tmp_path / name
    path.write_text('{"a": ' + "[" * 1000 + "]" * 1000 + "}")
    fmt = {"gentle.json": "gentle", "rhubarb.json": "rhubarb", "azure.json": "azure",
           "polly.marks": "polly"}[name]
    # The object and 63 arrays are 64 levels: the 64th array is one too many.
    assert first_error(path, format=fmt) == (
        f"{path}:1:70: error: the JSON is nested more than 64 levels deep (the limit read)")


def test_json_nested_64_deep_is_read(tmp_path):
    path = tmp_path / "azure.json"
    path.write_text("[" * 64 + "]" * 64)
    assert first_error(path, format="azure") == (
        f"{path}:1:2: error: $[0]: expected an object, found an array")


def test_a_deep_or_surrogate_or_long_jsonl_manifest_line_is_a_positioned_error(tmp_path):
    path = tmp_path / "m.jsonl"
    path.write_text('{"script": "a' + "\\ud800" + '.lips"}\n'
                    + "[" * 1000 + "]" * 1000 + "\n"
                    + '{"script": "b.lips", "crf": %s}\n' % ("2" * 5000)
                    + '{"script": "c' + "\\ud83d\\ude00" + '.lips"}\n')
    assert manifest_errors(path) == [
        f"{path}:1:14: error: invalid JSON: a lone surrogate escape \\ud800 (half of a "
        "character pair) in a string",
        f"{path}:2:65: error: the JSON is nested more than 64 levels deep (the limit read)",
        f"{path}:3:29: error: $.crf: a number of 5,000 characters (at most 100 are read)"]


def test_after_a_utf8_bom_the_bad_byte_is_named_at_its_offset_and_column(tmp_path):
    for name in ("e.tsv", "e.dat", "e.pgo", "e.xml", "e.TextGrid", "e.marks"):
        path = tmp_path / name
        path.write_bytes(b"\xef\xbb\xbfab\n0.5\tA\xff\n")
        assert first_error(path) == (f"{path}:2:6: error: the file is not UTF-8 text (byte "
                                     "0xff at offset 11)")  # 3 + 3 + 5 bytes before it
    manifest = tmp_path / "m.csv"
    manifest.write_bytes(b"\xef\xbb\xbfscript\n\xffa.lips\n")
    assert manifest_errors(manifest) == [
        f"{manifest}:2:1: error: the manifest is not UTF-8 text (byte 0xff at offset 10)"]


# -- quadratic slow paths ---------------------------------------------------------------


def test_the_line_index_places_every_offset_as_counting_from_the_start_does():
    rng = random.Random(28)
    text = "".join(rng.choice("ab\n\t") for _ in range(5000))
    for _ in range(500):
        start = rng.randrange(len(text) + 1)
        end = rng.randrange(start, len(text) + 1)
        line = text.count("\n", 0, start) + 1
        column = start - (text.rfind("\n", 0, start) + 1) + 1
        end_line = text.count("\n", 0, end) + 1
        end_column = end - (text.rfind("\n", 0, end) + 1) + 1
        span = located.span_of(text, start, end)
        assert (span.line, span.column, span.end_line, span.end_column) == (
            line, column, end_line, end_column)


def long_grid(count: int) -> str:
    phones = [(f"{k * 0.05:.2f}", f"{(k + 1) * 0.05:.2f}", ("HH", "AH0", "L", "OW1")[k % 4])
              for k in range(count)]
    words = [(f"{k * 0.05:.2f}", f"{(k + 4) * 0.05:.2f}", f"w{k}") for k in range(0, count, 4)]
    return textgrid_text(phones, words)


def test_a_long_textgrid_places_an_error_at_its_last_interval(tmp_path):
    path = tmp_path / "long.TextGrid"
    text = long_grid(2000)
    head, _, tail = text.rpartition('"OW1"')  # the phones tier's last label
    path.write_text(head + '"QQ"' + tail)
    line = (head.count("\n") + 1)
    assert first_error(path).startswith(f"{path}:{line}:1: error: unknown phone label 'QQ'")


@pytest.mark.slow
def test_a_textgrid_of_20000_intervals_reads_every_interval_and_word(tmp_path):
    """(benchmarks/imports.py times it: <= 5 s, from 25-51 s.)"""
    path = tmp_path / "long.TextGrid"
    path.write_text(long_grid(20_000))
    timing = textgrid.read(path)
    assert len(timing.segments) == 20_000 and len(timing.words) == 5_000
    assert [s.word for s in timing.segments[-4:]] == [4_999] * 4


# -- low: one cue, batch.json, /dev/zero and FIFOs ---------------------------------------


@pytest.mark.parametrize("name, text, line", [
    ("one.tsv", "0.00\tA\n", "0.00\tA"),
    ("one.dat", "MohoSwitch1\n1 MBP\n", "1 MBP"),
    ("one.marks", '{"time": 0, "type": "viseme", "value": "p"}\n', None),
    ("one_azure.json", '[{"AudioOffset": 0, "VisemeId": 21}]', None),
])
def test_a_single_event_with_no_end_is_an_import_error(tmp_path, name, text, line):
    path = tmp_path / name
    path.write_text(text)
    what = {"one.tsv": "cue", "one.dat": "switch", "one.marks": "viseme mark",
            "one_azure.json": "viseme event"}[name]
    column = 2 if name.endswith(".json") else 1
    assert first_error(path) == (f"{path}:{1 if line is None or name == 'one.tsv' else 2}:"
                                 f"{column}: error: the file has one {what} and no end time: "
                                 "nothing says how long it lasts")


def test_a_single_cue_after_a_pause_is_refused_as_well_and_two_cues_check(tmp_path, capsys):
    path = tmp_path / "late.tsv"
    path.write_text("0.5\tA\n")
    assert first_error(path) == (f"{path}:1:1: error: the file has one cue and no end time: "
                                 "nothing says how long it lasts")
    path.write_text("0.00\tA\n0.35\tX\n")
    assert main(["check", str(path)]) == 0


def test_times_closer_than_a_microsecond_are_errors_at_their_line_of_the_file(tmp_path):
    """The script keeps times to the microsecond: a cue 0.1 µs after another would last 0 s
    there, an error at line 5 of a script the user never saw."""
    path = tmp_path / "tiny.tsv"
    path.write_text("0\tA\n0.0000001\tB\n1\tX\n")
    assert first_error(path) == (f"{path}:2:1: error: this cue starts less than a "
                                 "microsecond after the previous one, the finest time step "
                                 "an import keeps")
    grid = tmp_path / "tiny.TextGrid"
    grid.write_text(textgrid_text([("0", "0.0000001", "AH0"), ("0.0000001", "1", "B")]))
    assert first_error(grid) == (f"{grid}:15:1: error: this interval lasts less than a "
                                 "microsecond, the finest time step an import keeps")


def test_a_manifest_output_named_batch_json_is_refused_at_its_cell(tmp_path):
    csv = tmp_path / "m.csv"
    csv.write_text("script,output,format\na.lips,batch.json,\nb.lips,BATCH.JSON,png\n"
                   "c.lips,batch.json.mp4,\n")
    jsonl = tmp_path / "m.jsonl"
    jsonl.write_text('{"script": "a.lips", "output": "batch.json"}\n')
    message = "is the batch's own record of what it did; name the output otherwise"
    assert manifest_errors(csv, jsonl) == [
        f"{csv}:2:8: error: output 'batch.json' {message}",
        f"{csv}:3:8: error: output 'BATCH.JSON' {message}",
        f"{jsonl}:1:22: error: output 'batch.json' {message}"]


def test_a_manifest_or_import_that_is_a_device_fifo_or_folder_is_refused_unread(tmp_path):
    fifo = tmp_path / "m.csv"
    os.mkfifo(fifo)
    zero = tmp_path / "z.jsonl"
    zero.symlink_to("/dev/zero")
    folder = tmp_path / "d.csv"
    folder.mkdir()
    assert manifest_errors(fifo, zero) == [
        f"{fifo}: error: the manifest is a FIFO, not a regular file (only files are read)",
        f"{zero}: error: the manifest is a device, not a regular file (only files are read)"]
    timing = tmp_path / "cues.tsv"
    os.mkfifo(timing)
    assert first_error(timing) == (f"{timing}: error: is a FIFO, not a regular file (only "
                                   "files are read)")
    cues = tmp_path / "zero.tsv"
    cues.symlink_to("/dev/zero")
    assert first_error(cues) == (f"{cues}: error: is a device, not a regular file (only files "
                                 "are read)")


def test_a_file_of_a_thousand_errors_shows_fifty_and_counts_the_rest(tmp_path):
    path = tmp_path / "bad.tsv"
    path.write_text("".join(f"{k}\tQ\n" for k in range(1000)))
    with pytest.raises(ScriptError) as caught:
        import_file(path)
    shown = caught.value.diagnostics
    assert len(shown) == 51
    assert shown[-1].render() == f"{path}: error: 950 more errors not shown (the first 50 are)"


def test_every_outcome_of_a_bad_import_is_a_lipscript_error(tmp_path):
    path = tmp_path / "x.json"
    path.write_bytes(b"\x00\xff" * 10)
    with pytest.raises(LipscriptError):
        import_file(path, "gentle")


def test_a_file_over_64_mib_is_refused_before_it_is_read(tmp_path):
    import tracemalloc

    timing = tmp_path / "big.tsv"
    manifest = tmp_path / "big.csv"
    for path in (timing, manifest):
        with open(path, "wb") as stream:  # sparse: no disk is used
            stream.truncate(65 * 1024 * 1024)
    tracemalloc.start()
    try:
        message = first_error(timing)
        manifest_message = manifest_errors(manifest)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert message == f"{timing}: error: is too large (65 MiB; the limit is 64 MiB)"
    assert manifest_message == [
        f"{manifest}: error: the manifest is too large (65 MiB; the limit is 64 MiB)"]
    assert peak < 16 * 1024 * 1024


def test_a_manifest_path_with_a_nul_is_an_error_at_its_cell(tmp_path):
    path = tmp_path / "m.jsonl"
    path.write_text('{"script": "a\\u0000.tsv"}\n{"script": "b.lips", "face": "f\\u0000.obj"}\n'
                    '{"script": "c.lips", "output": "c\\u0000.mp4"}\n')
    assert manifest_errors(path) == [
        f"{path}:1:2: error: script must be a path, and a path cannot hold a NUL character",
        f"{path}:2:22: error: face must be a path, and a path cannot hold a NUL character",
        f"{path}:3:22: error: output cannot hold a NUL character"]
