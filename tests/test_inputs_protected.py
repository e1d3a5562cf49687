"""The one input-protection rule (lipscript.atomic.refuse_input): no command that writes
ever writes over a file it reads: the script, its @lexicon or @audio, --lexicon,
--text-file, the file imported. Each case runs the command line in process and checks
the refusal, the exit status and that the input is unchanged."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from lipscript.atomic import is_input, refuse_input
from lipscript.cli import main
from lipscript.errors import LipscriptError

DATA = Path(__file__).resolve().parent / "data" / "interchange"
LEXICON = "liu L IY1 UW0\n"


def _files(folder: Path, lexicon_name: str) -> dict:
    (folder / lexicon_name).write_text(LEXICON)
    (folder / "s.lips").write_text(f"@lexicon {lexicon_name}\n\"hello liu\"\n")
    (folder / "words.txt").write_text("hello\n")
    (folder / "cues.tsv").write_text((DATA / "hello_rhubarb.tsv").read_text())
    return {p.name: p.read_bytes() for p in folder.iterdir()}


#: (command line with {d} for the folder, the input it must not write over)
CASES = [
    ('text "hello liu" --lexicon {d}/names.dict -o {d}/names.dict', "names.dict"),
    ('text "hello liu" --lexicon {d}/names.dict -o {d}/./names.dict', "names.dict"),
    ('text "hello liu" --lexicon {d}/names.dict -o {d}/hard.dict', "names.dict"),
    ("import {d}/cues.tsv -o {d}/cues.tsv", "cues.tsv"),
    ("export {d}/s.lips -o {d}/names.tsv", "names.tsv"),
    ("export {d}/cues.tsv -o {d}/cues.tsv", "cues.tsv"),
    ("compile {d}/s.lips -o {d}/names.mp4", "names.mp4"),
    ("compile {d}/s.lips -o {d}/s.lips", "s.lips"),
    ("align {d}/cues.tsv --text-file {d}/words.txt -o {d}/words.txt", "words.txt"),
    ("sync {d}/cues.tsv --text-file {d}/words.txt -o {d}/out.mp4 --lips {d}/words.txt",
     "words.txt"),
    ('say "hello" -o {d}/out.mp4 --lips {d}/out.mp4', None),
]


@pytest.mark.parametrize("command, protected", CASES)
def test_no_command_writes_over_its_input(tmp_path, capsys, command, protected):
    lexicon = {"names.tsv": "names.tsv", "names.mp4": "names.mp4"}.get(protected, "names.dict")
    before = _files(tmp_path, lexicon)
    if "hard.dict" in command:
        os.link(tmp_path / "names.dict", tmp_path / "hard.dict")  # a second name of it
    argv = [part.replace("{d}", str(tmp_path)) for part in _split(command)]
    assert main(argv) != 0
    err = capsys.readouterr().err
    assert ": error: refusing to overwrite the input " in err, err
    assert "Traceback" not in err
    for name, data in before.items():
        assert (tmp_path / name).read_bytes() == data, name


def _split(command: str) -> list[str]:
    import shlex

    return shlex.split(command)


def test_the_rule_itself(tmp_path):
    target = tmp_path / "a.dict"
    target.write_text("x")
    with pytest.raises(LipscriptError) as error:
        refuse_input(tmp_path / "." / "a.dict", [None, "-", target])
    assert str(error.value) == (f"{tmp_path / '.' / 'a.dict'}: error: refusing to overwrite the "
                                f"input {target.resolve()}; write to another name")
    refuse_input(tmp_path / "b.dict", [target])   # another file: allowed
    refuse_input("-", [target])                   # standard output
    assert is_input(tmp_path, target)             # a folder output holding an input
    link = tmp_path / "link.dict"
    link.symlink_to(target)
    assert is_input(link, target) and is_input(target, link)


def test_text_still_writes_its_script_beside_the_lexicon(tmp_path, capsys):
    (tmp_path / "names.dict").write_text(LEXICON)
    out = tmp_path / "names.lips"
    assert main(["text", "hello liu", "--lexicon", str(tmp_path / "names.dict"),
                 "-o", str(out)]) == 0
    assert "L(0.08) IY1" in out.read_text() and (tmp_path / "names.dict").read_text() == LEXICON
