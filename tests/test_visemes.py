"""The built-in viseme library solved on the default face: targets met, the rest pose, the
phonetic order of the vowels, plosive states, teeth and tongue, the cache, the commands."""

import json
import shutil
from dataclasses import replace

import numpy as np
import pytest

from lipscript.cli import main
from lipscript.face import default_face
from lipscript.fe import ShellModel
from lipscript.measure import lip_shape
from lipscript.viseme import cache, load_library, pose_constraints, solve_library

VOWELS = ("aa", "E", "ih", "oh", "ou")


@pytest.fixture(scope="module", autouse=True)
def isolated_cache(tmp_path_factory):
    with pytest.MonkeyPatch.context() as patch:
        folder = tmp_path_factory.mktemp("viseme-cache")
        patch.setenv(cache.CACHE_ENV, str(folder))
        yield folder


@pytest.fixture(scope="module")
def face():
    return default_face()


@pytest.fixture(scope="module")
def library():
    return load_library()


@pytest.fixture(scope="module")
def solved(face, library):
    return solve_library(face, library)


@pytest.fixture(scope="module")
def shapes(face, solved):
    return {f"{n}.{s}" if s else n: lip_shape(face, solved.positions(n, s))
            for n, s in solved.keys}


def _part(face, name):
    return next(p for p in face.parts if p.name == name)


def _posed_part(face, name, displacement):
    part = _part(face, name)
    if part.binding is None:
        return part.vertices
    return part.vertices + part.binding @ displacement


def test_the_library_covers_every_class_of_the_table(library):
    assert list(library.visemes) == list(library.table.viseme_classes())
    assert len(library.visemes) == 17
    assert library.visemes["PP"].states == ("start", "end")
    assert all(not v.states for name, v in library.visemes.items() if name != "PP")


def test_every_pose_meets_its_targets(face, library, solved):
    for row, (name, state) in enumerate(solved.keys):
        targets = pose_constraints(library.visemes[name], state, face)
        skin, tongue = targets["skin"], targets["tongue"]
        field = solved.displacements[row]
        achieved = np.concatenate([
            field[skin.nodes, skin.dofs],
            field[face.skin.node_count + tongue.nodes, tongue.dofs]])
        wanted = np.concatenate([skin.values, tongue.values])
        assert np.abs(achieved - wanted).max(initial=0.0) < 1e-8, (name, state)
        assert solved.residuals[row] < 1e-8
        assert solved.target_counts[row] == len(wanted)
        assert (len(wanted) == 0) == (name == "sil")


def test_the_rest_pose_is_the_undeformed_face(face, solved):
    assert not solved.displacements[solved.index("sil")].any()
    assert np.array_equal(solved.positions("_"), face.rest_positions())
    assert solved.energies[solved.index("sil")] == 0.0


def test_vowels_keep_the_phonetic_order(shapes):
    opening = {v: shapes[v].opening for v in VOWELS}
    protrusion = {v: shapes[v].protrusion for v in VOWELS}
    width = {v: shapes[v].width for v in VOWELS}
    assert max(opening, key=opening.get) == "aa"
    assert min(protrusion["oh"], protrusion["ou"]) > max(protrusion[v] for v in ("aa", "E", "ih"))
    assert min(width["ih"], width["E"]) > max(width[v] for v in ("aa", "oh", "ou"))
    # Rounded vowels are narrower than the rest face, spread ones wider.
    rest_width = shapes["sil"].width
    assert width["oh"] < rest_width and width["ou"] < rest_width
    assert width["ih"] > rest_width and width["E"] > rest_width


def test_the_thesis_o_is_applied_literally(face, solved):
    field = solved.displacement("oh")
    marks = face.landmarks
    outer = [(0, 0.02, 0.23), (-0.0001, -0.007, 0.23), (-0.08, -0.07, 0.23),
             (-0.17, -0.2, 0.2), (-0.32, -0.33, 0.2), (-0.48, -0.48, 0.2),
             (-0.33, -0.61, 0.04), (-0.25, -0.74, -0.06), (-0.14, -0.86, -0.13),
             (-0.08, -0.97, -0.08), (0, -0.98, -0.08)]
    for k, target in enumerate(outer):
        np.testing.assert_allclose(field[marks[f"outer.{k}"]], target, atol=1e-9)
        mirrored = np.array(target) * (-1, 1, 1)
        np.testing.assert_allclose(field[face.mirror[marks[f"outer.{k}"]]], mirrored, atol=1e-9)
    assert field[marks["inner.0"], 2] == pytest.approx(0.27, abs=1e-9)
    np.testing.assert_allclose(field[marks["inner.7"]], (-0.82, -0.48, 0.62), atol=1e-9)
    assert field[marks["chin.0"], 1] == pytest.approx(-0.89, abs=1e-9)
    for k, z in enumerate((-0.08, -0.1, -0.14, -0.27, -0.41), start=1):
        assert field[marks[f"chin.{k}"], 2] == pytest.approx(z, abs=1e-9)
    for k in range(6):
        assert field[marks[f"jaw.{k}"], 0] == pytest.approx(-0.05, abs=1e-9)


def test_every_pose_is_mirror_symmetric(face, solved):
    skin_count = face.skin.node_count
    mirror = np.concatenate([face.skin.mirror, skin_count + face.tongue.mirror])
    for row, key in enumerate(solved.keys):
        field = solved.displacements[row, :, :3]
        np.testing.assert_allclose(field[mirror], field * (-1, 1, 1), atol=1e-9, err_msg=key)


def test_the_lips_never_pass_through_each_other(face, solved):
    """The upper inner edge stays above the lower one across the mouth. At the corners,
    where the two edges meet, strong rounding (the thesis's /o/ pulls the inner corners in
    0.82 cm) may fold the last element over by under 1 mm; that is all it may do."""
    upper = np.array(face.skin.chains["lip.upper_inner"])
    lower = np.array(face.skin.chains["lip.lower_inner"])
    for name, state in solved.keys:
        posed = solved.positions(name, state)
        corner_x = abs(posed[upper[-1], 0])
        order = np.argsort(posed[upper, 0])
        upper_y = np.interp(posed[lower, 0], posed[upper, 0][order], posed[upper, 1][order])
        gap = upper_y - posed[lower, 1]
        away = np.abs(posed[lower, 0]) < corner_x - 0.1
        assert gap[away].min() >= -1e-9, (name, state, gap[away].min())
        assert gap.min() > -0.1, (name, state, gap.min())


def test_plosive_closure_then_release(face, solved, shapes):
    start, end, rest = shapes["PP.start"], shapes["PP.end"], shapes["sil"]
    # Pressed: the slit stays shut as at rest while the jaw drops and the vermilion is
    # squeezed toward it (both outer borders move toward the slit).
    assert start.opening == pytest.approx(rest.opening, abs=1e-9)
    field = solved.displacement("p", "start")
    assert field[face.landmarks["chin.0"], 1] < -0.1
    assert field[face.landmarks["outer.0"], 1] < 0 < field[face.landmarks["outer.10"], 1]
    assert end.opening > rest.opening + 0.25  # released
    assert 0.0 < start.protrusion < 0.15 and 0.0 < end.protrusion < 0.15


def test_rounding_of_w_and_r(shapes):
    rest = shapes["sil"]
    # The width is measured between the mouth corners (outer.5), which are targets: ww.yaml
    # moves each 0.29 cm in (w rounds the lips), RR.yaml leaves their x alone.
    assert shapes["ww"].width == pytest.approx(rest.width - 2 * 0.29, abs=1e-6)
    assert shapes["RR"].width == pytest.approx(rest.width, abs=1e-6)
    assert shapes["ww"].protrusion > shapes["RR"].protrusion > 0.15


def test_labiodental_lower_lip_goes_under_the_upper_teeth(face, solved):
    upper_teeth = _part(face, "teeth.upper").vertices  # fixed to the skull
    lip = solved.positions("f")[face.landmarks["inner.11"]]
    rest_lip = face.rest_positions()[face.landmarks["inner.11"]]
    assert rest_lip[2] > upper_teeth[:, 2].max() + 0.3  # at rest well in front of the teeth
    assert lip[2] < upper_teeth[:, 2].max()  # tucked behind their front face
    assert lip[1] > upper_teeth[:, 1].min()  # and above their edge: the teeth rest on it


def test_sibilants_keep_the_teeth_nearly_closed(face, solved, shapes):
    def bite(name):
        """Vertical gap between the lower incisors' top and the upper incisors' edge, cm
        (negative: the teeth overlap)."""
        lower = _posed_part(face, "teeth.lower", solved.displacement(name))
        upper = _part(face, "teeth.upper").vertices
        return upper[:, 1].min() - lower[:, 1].max()

    assert bite("s") < 0.0 < bite("a")
    assert shapes["SS"].opening < 0.4


def test_the_tongue_tells_l_n_and_th_apart(face, solved):
    tip = face.skin.node_count + face.tongue.landmarks["tongue.tip"]
    l_tip, n_tip, th_tip = (solved.positions(p)[tip] for p in ("l", "n", "th"))
    rest_tip = face.rest_positions()[tip]
    upper_teeth = _part(face, "teeth.upper").vertices
    assert l_tip[1] > n_tip[1] + 0.5  # l: tip up
    assert l_tip[1] > upper_teeth[:, 1].min() + 0.3  # up behind the upper incisors
    assert l_tip[2] < upper_teeth[:, 2].max()
    assert abs(n_tip[1] - rest_tip[1]) < 0.2  # n: flat
    lower_teeth = _posed_part(face, "teeth.lower", solved.displacement("th"))
    assert th_tip[2] > upper_teeth[:, 2].max()  # th: forward past the incisors ...
    # ... passing between them: where the tongue's midline crosses the incisors' plane it
    # lies in the gap between the lower incisors' top and the upper incisors' edge.
    midline = face.skin.node_count + np.array(face.tongue.chains["tongue.midline"])
    posed = solved.positions("th")[midline]
    order = np.argsort(posed[:, 2])
    incisor_plane = upper_teeth[:, 2].max() - 0.1
    crossing = np.interp(incisor_plane, posed[order, 2], posed[order, 1])
    assert lower_teeth[:, 1].max() < crossing < upper_teeth[:, 1].min()


def _strain_energy(body, field):
    """½ dᵀ K d of one body's (n, 6) field, from a stiffness assembled here."""
    model = ShellModel(body.vertices, body.triangles, body.thickness, body.young, body.poisson)
    d = np.asarray(field).ravel()
    return 0.5 * d @ (model.stiffness() @ d)


def test_the_batched_solve_equals_single_solves(face, library, solved):
    model = ShellModel(face.skin.vertices, face.skin.triangles, face.skin.thickness,
                       face.skin.young, face.skin.poisson)
    skin_count = face.skin.node_count
    for name in ("oh", "FF", "ll"):  # ll moves the tongue too
        viseme = library.visemes[name]
        targets = pose_constraints(viseme, None, face)["skin"]
        single = model.control(targets.nodes, targets.dofs, targets.values, face.skin.fixed,
                               method=viseme.method)
        field = solved.displacements[solved.index(name)]
        np.testing.assert_allclose(field[:skin_count], single.displacement, atol=1e-10)
        # The library's energy is the strain energy of both bodies' fields, each ½dᵀKd.
        skin = _strain_energy(face.skin, field[:skin_count])
        tongue = _strain_energy(face.tongue, field[skin_count:])
        assert single.energy == pytest.approx(skin, rel=1e-9)
        assert solved.energies[solved.index(name)] == pytest.approx(skin + tongue, rel=1e-9)
        assert (tongue > 0) == (name == "ll")


def test_the_cache_is_used_rebuilt_and_keyed_by_the_files(face, library, solved, tmp_path,
                                                          monkeypatch):
    from lipscript.viseme import library_key

    again = solve_library(face, library)
    assert again.from_cache
    assert np.array_equal(again.displacements, solved.displacements)

    key = library_key(face, library)
    cache.entry_path(key).write_bytes(b"not an npz")
    rebuilt = solve_library(face, library)
    assert not rebuilt.from_cache
    assert np.array_equal(rebuilt.displacements, solved.displacements)
    assert cache.load(key) is not None  # rewritten

    copy = tmp_path / "visemes"
    copy.mkdir()
    for path in library.directory.glob("*.yaml"):
        (copy / path.name).write_bytes(path.read_bytes())
    (copy / "aa.yaml").write_text((copy / "aa.yaml").read_text().replace(
        "chin.0: [~, -1.3, ~]", "chin.0: [~, -1.2, ~]"))
    changed = load_library(copy)
    assert library_key(face, changed) != key
    # The key is the files' contents, not their folder, and the face's arrays, not the
    # object: an unchanged copy elsewhere and a rebuilt face give the original key; a face
    # with one node moved by a micrometre does not.
    same = tmp_path / "elsewhere" / "visemes"
    shutil.copytree(library.directory, same)
    assert load_library(same).directory != library.directory
    assert library_key(face, load_library(same)) == key
    rebuilt_face = replace(face, skin=replace(face.skin, vertices=np.array(face.skin.vertices)))
    assert rebuilt_face.skin.vertices is not face.skin.vertices
    assert library_key(rebuilt_face, library) == key
    moved = np.array(face.skin.vertices)
    moved[face.landmarks["nose.tip"], 2] += 1e-4
    assert library_key(replace(face, skin=replace(face.skin, vertices=moved)), library) != key


def test_lipc_solve_reports_the_measures(face, solved, capsys):
    assert main(["solve", "u", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert {"residual", "energy", "opening", "width", "protrusion"} <= set(report)
    assert report["viseme"] == "ou" and report["state"] is None
    shape = lip_shape(face, solved.positions("ou"))
    assert report["opening"] == pytest.approx(shape.opening)
    assert report["width"] == pytest.approx(shape.width)
    assert report["protrusion"] == pytest.approx(shape.protrusion)
    assert report["residual"] < 1e-8 and report["energy"] > 0

    assert main(["solve", "p.end"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("viseme PP.end (for 'p.end'): ")
    assert "opening" in text and "width" in text and "protrusion" in text


def test_min_energy_is_the_least_strain_energy_field_meeting_the_targets(capsys):
    reports = {}
    for method in ("min-force", "min-energy"):
        assert main(["solve", "o", "--json", "--method", method]) == 0
        reports[method] = json.loads(capsys.readouterr().out)
    force, energy = reports["min-force"], reports["min-energy"]
    assert force["method"] == "min-force" and not force["cached"]
    assert force["residual"] < 1e-8 and energy["residual"] < 1e-8
    assert energy["energy"] < force["energy"]
    # The targets fix the mouth corners, so both methods give the same width.
    assert force["width"] == pytest.approx(energy["width"], abs=1e-9)
    # min-force spreads loads everywhere: some untargeted node moves further than any target.
    assert force["largest"] > energy["largest"]


def test_lipc_solve_names_an_unknown_viseme(capsys):
    assert main(["solve", "pp"]) == 1
    assert capsys.readouterr().err.startswith("unknown viseme or phoneme 'pp' (did you mean")
    assert main(["solve", "aa.start"]) == 1
    assert "viseme 'aa' has no state 'start' (its states: none)" in capsys.readouterr().err


def test_lipc_visemes_lists_the_table(capsys):
    assert main(["visemes", "--json"]) == 0
    table = json.loads(capsys.readouterr().out)
    assert [v["name"] for v in table["visemes"]][:3] == ["sil", "PP", "FF"]
    assert table["phonemes"]["p"] == "PP" and table["phonemes"]["UW"] == "ou"
    assert table["phonemes"]["_"] == "sil"
    assert main(["visemes"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["class", "states", "phonemes", "description"]
    assert lines[2].split()[:5] == ["PP", "start", "end", "b", "m"]
