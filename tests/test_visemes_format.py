"""The viseme file format: parsing, state inheritance, and every validation message."""

import re
import textwrap

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from lipscript.errors import VisemeError
from lipscript.face.model import Body, Face
from lipscript.viseme import load_library, load_viseme, pose_constraints


def _body(landmarks, mirror_pairs=(), fixed=()):
    """A stand-in body: only landmarks, mirror and fixed matter to constraint binding."""
    count = 1 + max(landmarks.values())
    for a, b in mirror_pairs:
        count = max(count, a + 1, b + 1)
    mirror = np.arange(count)
    for a, b in mirror_pairs:
        mirror[a], mirror[b] = b, a
    held = np.zeros((count, 6), dtype=bool)
    for node, dof in fixed:
        held[node, dof] = True
    return Body(vertices=np.zeros((count, 3)), triangles=np.zeros((0, 3), dtype=int),
                young=np.zeros(0), poisson=0.3, thickness=0.1, fixed=held,
                landmarks=landmarks, chains={}, regions={}, colors=np.zeros((count, 3)),
                mirror=mirror)


@pytest.fixture
def face():
    # Skin: outer.0 (midline, node 0), outer.1 (node 1, mirror 11), outer.5 (node 2, mirror
    # 12), inner.7 (node 3, mirror 13), chin.0 (midline, node 4), jaw.0 (node 5, mirror 15,
    # its w held fixed), and outer.2 deliberately on node 2 too (a face where two landmarks
    # share a node).
    skin = _body({"outer.0": 0, "outer.1": 1, "outer.5": 2, "outer.2": 2, "inner.7": 3,
                  "chin.0": 4, "jaw.0": 5},
                 mirror_pairs=[(1, 11), (2, 12), (3, 13), (5, 15)], fixed=[(5, 2)])
    tongue = _body({"tongue.tip": 0, "tongue.blade": 1}, fixed=[(1, 1)])
    return Face(skin=skin, tongue=tongue)


def _write(tmp_path, name, text):
    path = tmp_path / f"{name}.yaml"
    path.write_text(textwrap.dedent(text))
    return path


HEADER = """\
name: {name}
phonemes: []
description: a test viseme
source: chosen
"""


def _viseme(tmp_path, body, name="vv"):
    return _write(tmp_path, name, HEADER.format(name=name) + textwrap.dedent(body))


def test_stages_lists_and_mappings_with_free_axes(tmp_path, face):
    path = _viseme(tmp_path, """\
        stages:
          outer:
            outer.0: [~, -0.2, 0.1]
            outer.5: {x: -0.4}
          tongue:
            tongue.tip: [0, 0.3, 0.2]
        """)
    viseme = load_viseme(path)
    assert viseme.method == "min-force" and viseme.mirror and viseme.transition_fraction == 0.5
    targets = viseme.pose().targets
    assert [(t.landmark, t.values) for t in targets] == [
        ("outer.0", (None, -0.2, 0.1)), ("outer.5", (-0.4, None, None)),
        ("tongue.tip", (0.0, 0.3, 0.2))]
    bound = pose_constraints(viseme, None, face)
    skin = bound["skin"]
    # outer.0 is on the midline: y, z once; outer.5 (node 2) and its mirror (node 12) in x
    # with opposite signs.
    assert skin.nodes.tolist() == [0, 0, 2, 12]
    assert skin.dofs.tolist() == [1, 2, 0, 0]
    assert skin.values.tolist() == [-0.2, 0.1, -0.4, 0.4]
    tongue = bound["tongue"]
    assert tongue.nodes.tolist() == [0, 0, 0] and tongue.values.tolist() == [0.0, 0.3, 0.2]


def test_states_inherit_and_override_per_landmark(tmp_path):
    path = _viseme(tmp_path, """\
        stages:
          outer:
            outer.0: [0, -0.1, 0.05]
            outer.5: [0, 0, 0.05]
        states:
          start:
            stages: {}
          end:
            description: release
            stages:
              outer:
                outer.0: [~, 0.1, ~]
                outer.5: ~
        transition: {fraction: 0.25}
        """)
    viseme = load_viseme(path)
    assert viseme.states == ("start", "end") and viseme.transition_fraction == 0.25
    assert viseme.pose("start").label == "vv.start"
    assert [t.values for t in viseme.pose("start").targets] == [(0.0, -0.1, 0.05),
                                                                (0.0, 0.0, 0.05)]
    assert [(t.landmark, t.values) for t in viseme.pose("end").targets] == [
        ("outer.0", (None, 0.1, None))]


@pytest.mark.parametrize("body, message", [
    ("stages:\n  outer:\n    outer.0: [0, 'up', 0]\n",
     "stages.outer.outer.0.y: expected a number (cm) or ~ (free), got the text 'up'"),
    ("stages:\n  outer:\n    outer.0: [0, .nan, 0]\n",
     "stages.outer.outer.0.y: expected a finite number (cm), got nan"),
    ("stages:\n  outer:\n    outer.0: [0, true, 0]\n",
     "stages.outer.outer.0.y: expected a number (cm) or ~ (free), got a boolean (true)"),
    ("stages:\n  outer:\n    outer.0: [0, 1]\n",
     "stages.outer.outer.0: expected [x, y, z] (3 values, ~ for a free axis), got 2 values"),
    ("stages:\n  outer:\n    outer.0: {x: 0, w: 1}\n",
     "stages.outer.outer.0.w: unknown axis 'w'; expected one of x, y, z"),
    ("stages:\n  outer:\n    outer.0: [~, ~, ~]\n",
     "stages.outer.outer.0: gives no displacement; give at least one of x, y, z"),
    ("stages:\n  outer:\n    outer.0: ~\n",
     "stages.outer.outer.0: gives no displacement; give [x, y, z] (any of them ~) or "
     "remove the line"),
    ("stages:\n  outter:\n    outer.0: [0, 0, 0]\n",
     "stages.outter: unknown stage 'outter' (did you mean 'outer'?); expected one of outer, "
     "inner, chin, face, tongue"),
    ("stages:\n  outer:\n    inner.3: [0, 0, 0]\n",
     "stages.outer.inner.3: landmark 'inner.3' belongs in stage 'inner', not 'outer'"),
    ("stages:\n  face:\n    chin.1: [0, 0, 0]\n",
     "stages.face.chin.1: landmark 'chin.1' belongs in stage 'chin'"),
    ("stages:\n  outer:\n    outer.0: [0, 0, 1]\n    outer.0: [0, 0, 2]\n",
     "8:5: error: key 'outer.0' is given twice (first on line 7)"),
    ("stages:\n  outer:\n    ? [1, 2]\n    : [0, 0, 0]\n",
     "7:7: error: not valid YAML: found unhashable key"),
    ("method: least-squares\nstages: {}\n",
     "method: unknown method the text 'least-squares'; expected one of min-force, "
     "min-energy"),
    ("mirror: 1\nstages: {}\n", "mirror: expected true or false, got int 1"),
    ("stage: {}\n", "stage: unknown key 'stage' (did you mean 'stages', 'states'?); expected "
     "one of name, phonemes, description, source, mirror, method, jaw, stages, states, transition"),
    ("transition: {fraction: 1.5}\nstages: {}\n",
     "transition.fraction: must lie strictly between 0 and 1, got 1.5"),
    ("states:\n  begin: {stages: {}}\nstages: {}\n",
     "states.begin: unknown state 'begin'; expected one of start, end"),
])
def test_file_errors_name_the_file_and_the_key(tmp_path, body, message):
    path = _viseme(tmp_path, body)
    with pytest.raises(VisemeError) as error:
        load_viseme(path)
    # Every message gives the line and column of the key's value (or of the YAML error).
    positioned = re.escape(message) if message[0].isdigit() else rf"\d+:\d+: error: {re.escape(message)}"
    assert re.match(rf"{re.escape(str(path))}:{positioned}", str(error.value))


def test_missing_keys_and_name_mismatch(tmp_path):
    path = _write(tmp_path, "ww", "name: ww\nphonemes: []\nsource: chosen\nstages: {}\n")
    with pytest.raises(VisemeError, match=r"ww.yaml:1:1: error: description: missing"):
        load_viseme(path)
    path = _write(tmp_path, "xx", HEADER.format(name="yy") + "stages: {}\n")
    with pytest.raises(VisemeError) as error:
        load_viseme(path)
    assert str(error.value) == f"{path}:1:7: error: name: 'yy' differs from the file name 'xx'"


@pytest.mark.parametrize("body, message", [
    ("stages:\n  outer:\n    outer.12: [0, 0, 0]\n",
     "stages.outer.outer.12: unknown skin landmark 'outer.12' (did you mean 'outer.2', "
     "'outer.1', 'outer.5'?)"),
    ("stages:\n  tongue:\n    tongue.tp: [0, 0, 0]\n",
     "stages.tongue.tongue.tp: unknown tongue landmark 'tongue.tp' (did you mean "
     "'tongue.tip', 'tongue.blade'?)"),
    ("stages:\n  face:\n    jaw.0: [-0.05, 0, 0.1]\n",
     "stages.face.jaw.0.z: the face holds the z translation (w) of skin node 5 (landmark "
     "'jaw.0') fixed by its boundary conditions; leave that axis ~"),
    ("stages:\n  tongue:\n    tongue.blade: [~, 0.2, ~]\n",
     "stages.tongue.tongue.blade.y: the face holds the y translation (v) of tongue node 1 "
     "(landmark 'tongue.blade') fixed"),
    ("stages:\n  outer:\n    outer.0: [0.1, 0, 0]\n",
     "stages.outer.outer.0.x: 'outer.0' lies on the midline (its own mirror image), so under "
     "'mirror: true' its x displacement must be 0 or ~, got 0.1"),
    ("stages:\n  outer:\n    outer.5: [-0.4, 0, 0]\n    outer.2: [-0.3, ~, ~]\n",
     "stages.outer.outer.2.x: conflicting targets for the x displacement of skin node 2: "
     "-0.3 here, -0.4 from stages.outer.outer.5"),
])
def test_face_errors_name_the_file_key_and_landmark(tmp_path, face, body, message):
    path = _viseme(tmp_path, body)
    viseme = load_viseme(path)
    with pytest.raises(VisemeError) as error:
        pose_constraints(viseme, None, face)
    assert str(error.value).startswith(f"{path}: {message}")


def test_a_mirror_image_conflict_is_reported(tmp_path):
    # Node 1's mirror is node 2 here: constraining both as if they were independent
    # right-half nodes gives node 2 two x values.
    skin = _body({"outer.1": 1, "outer.2": 2}, mirror_pairs=[(1, 2)])
    face = Face(skin=skin, tongue=_body({"tongue.tip": 0}))
    path = _viseme(tmp_path, "stages:\n  outer:\n    outer.1: [0.2, ~, ~]\n"
                             "    outer.2: [0.2, ~, ~]\n")
    with pytest.raises(VisemeError) as error:
        pose_constraints(load_viseme(path), None, face)
    assert str(error.value) == (
        f"{path}: stages.outer.outer.2.x: conflicting targets for the x displacement of skin "
        "node 2: 0.2 here, -0.2 from stages.outer.outer.1 (mirrored)")


def test_a_face_without_a_tongue_ignores_the_tongue_stage(tmp_path, face):
    from lipscript.face.importer import empty_body

    tongueless = Face(skin=face.skin, tongue=empty_body())
    path = _viseme(tmp_path, "stages:\n  outer:\n    outer.5: [-0.4, ~, ~]\n"
                             "  tongue:\n    tongue.tip: [~, 0.9, 0.4]\n")
    bound = pose_constraints(load_viseme(path), None, tongueless)
    assert bound["tongue"].count == 0 and bound["skin"].count == 2


def test_equal_targets_on_one_dof_are_merged(tmp_path, face):
    path = _viseme(tmp_path, "stages:\n  outer:\n    outer.5: [-0.4, ~, ~]\n"
                             "    outer.2: [-0.4, 0.1, ~]\n")
    skin = pose_constraints(load_viseme(path), None, face)["skin"]
    assert list(zip(skin.nodes.tolist(), skin.dofs.tolist())) == [(2, 0), (2, 1), (12, 0),
                                                                  (12, 1)]


# -- the library: files against the phoneme table ---------------------------------------

TABLE = """\
viseme_classes: [sil, PP, aa]
rest: {viseme: sil, ms: 200}
plosive_stages: {start_ms: 50, end_ms: 40}
phonemes:
  AA: {viseme: aa, ms: 240, vowel: true}
  p:  {viseme: PP, ms: 90, plosive: true}
"""

PLOSIVE_STATES = "states:\n  start: {stages: {}}\n  end: {stages: {}}\n"


def _library_dir(tmp_path, files):
    (tmp_path / "phonemes.yaml").write_text(TABLE)
    for name, (phonemes, extra) in files.items():
        text = (HEADER.replace("phonemes: []", f"phonemes: {phonemes}").format(name=name)
                + "stages: {}\n" + extra)
        (tmp_path / f"{name}.yaml").write_text(text)
    return tmp_path


def test_a_consistent_library_loads(tmp_path):
    directory = _library_dir(tmp_path, {"sil": ("[]", ""), "PP": ("[p]", PLOSIVE_STATES),
                                        "aa": ("[AA]", "")})
    library = load_library(directory)
    assert list(library.visemes) == ["sil", "PP", "aa"]
    assert library.pose_keys() == [("sil", None), ("PP", None), ("PP", "start"),
                                   ("PP", "end"), ("aa", None)]
    assert library.resolve("p.start")[1] == "start"
    assert library.resolve("AA1")[0].name == "aa"
    with pytest.raises(VisemeError, match=r"unknown viseme or phoneme 'a' \(did you mean"):
        library.resolve("a")
    with pytest.raises(VisemeError, match="viseme 'aa' has no state 'end' \\(its states: none\\)"):
        library.resolve("aa.end")


@pytest.mark.parametrize("files, message", [
    ({"sil": ("[]", ""), "PP": ("[p]", PLOSIVE_STATES)},
     "{dir}/phonemes.yaml: viseme class 'aa' has no file {dir}/aa.yaml"),
    ({"sil": ("[]", ""), "PP": ("[p]", PLOSIVE_STATES), "aa": ("[AA]", ""), "oh": ("[]", "")},
     "{dir}/oh.yaml: viseme class 'oh' is not used by any phoneme of {dir}/phonemes.yaml"),
    ({"sil": ("[]", ""), "PP": ("[p, AA]", PLOSIVE_STATES), "aa": ("[]", "")},
     "{dir}/PP.yaml: phonemes[1]: phoneme 'AA' is listed here, but {dir}/phonemes.yaml maps "
     "it to viseme class 'aa'"),
    ({"sil": ("[]", ""), "PP": ("[p, q]", PLOSIVE_STATES), "aa": ("[AA]", "")},
     "{dir}/PP.yaml: phonemes[1]: phoneme 'q' is not in {dir}/phonemes.yaml"),
    ({"sil": ("[]", ""), "PP": ("[p]", ""), "aa": ("[AA]", "")},
     "{dir}/PP.yaml: states: the plosive 'p' of {dir}/phonemes.yaml uses this class, so it "
     "needs the state(s) 'start', 'end'"),
    ({"sil": ("[]", ""), "PP": ("[p]", PLOSIVE_STATES), "aa": ("[AA]", PLOSIVE_STATES)},
     "{dir}/aa.yaml: states: no plosive of {dir}/phonemes.yaml uses this class"),
])
def test_library_errors_name_both_files(tmp_path, files, message):
    directory = _library_dir(tmp_path, files)
    with pytest.raises(VisemeError) as error:
        load_library(directory)
    assert str(error.value).startswith(message.format(dir=directory))


def test_a_phoneme_listed_by_two_files_is_mapped_twice(tmp_path):
    directory = _library_dir(tmp_path, {"sil": ("[]", ""), "PP": ("[p]", PLOSIVE_STATES),
                                        "aa": ("[AA, aa]", "")})
    with pytest.raises(VisemeError) as error:
        load_library(directory)
    assert str(error.value) == (f"{directory}/aa.yaml: phonemes[1]: phoneme 'aa' is listed "
                                "twice (as 'AA' too)")


# -- no input makes the loader crash ---------------------------------------------------

_SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-5, 5), st.floats(allow_nan=True),
                     st.sampled_from(["outer.0", "outer.5", "inner.7", "tongue.tip", "x", "y",
                                      "stages", "outer", "start", "~", ""]))
_VALUES = st.recursive(_SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.sampled_from(["outer", "inner", "chin", "face", "tongue", "outer.0",
                                     "outer.5", "jaw.0", "tongue.blade", "x", "z", "start",
                                     "end", "stages", "fraction"]), inner, max_size=4)),
    max_leaves=12)


@settings(max_examples=150, deadline=None)
@given(body=st.dictionaries(st.sampled_from(["stages", "states", "mirror", "method",
                                             "transition", "phonemes", "extra"]),
                            _VALUES, max_size=4))
def test_any_document_loads_or_raises_a_viseme_error(tmp_path_factory, body):
    document = {"name": "vv", "phonemes": [], "description": "d", "source": "chosen", **body}
    path = tmp_path_factory.mktemp("fuzz") / "vv.yaml"
    path.write_text(yaml.safe_dump(document))
    skin = _body({"outer.0": 0, "outer.5": 2, "inner.7": 3, "jaw.0": 5},
                 mirror_pairs=[(2, 12), (3, 13), (5, 15)], fixed=[(5, 2)])
    face = Face(skin=skin, tongue=_body({"tongue.tip": 0, "tongue.blade": 1}))
    try:
        viseme = load_viseme(path)
        for state in (None, *viseme.states):
            pose_constraints(viseme, state, face)
    except VisemeError as error:
        assert re.match(rf"{re.escape(str(path))}:(\d+:\d+: error: |  ?)", str(error))
