"""The built-in viseme library solved on the default face: targets met, the rest pose, the
phonetic order of the vowels, plosive states, teeth and tongue, the cache, the commands."""

import json
import shutil
from dataclasses import replace

import numpy as np
import pytest
from trimesh.triangles import closest_point

from lipscript.cli import main
from lipscript.face.contact import Contacts, crossings
from lipscript.fe import ShellModel
from lipscript.measure import lip_shape
from lipscript.viseme import cache, load_library, pose_constraints, solve_library

VOWELS = ("aa", "E", "ih", "oh", "ou")


# ``face`` and ``solved`` are conftest's: the default face and its library, solved once a
# session in the session's cache.


@pytest.fixture(scope="module")
def library():
    return load_library()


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


def test_every_pose_is_mirror_symmetric(face, solved):
    skin_count = face.skin.node_count
    mirror = np.concatenate([face.skin.mirror, skin_count + face.tongue.mirror])
    for row, key in enumerate(solved.keys):
        field = solved.displacements[row, :, :3]
        np.testing.assert_allclose(field[mirror], field * (-1, 1, 1), atol=1e-9, err_msg=key)


def test_the_lips_never_pass_through_each_other(face, solved):
    """The upper inner edge stays above the lower one across the whole mouth, the corners
    included (at any x, front view; within 0.02 mm, the contact correction's tolerance)."""
    upper = np.array(face.skin.chains["lip.upper_inner"])
    lower = np.array(face.skin.chains["lip.lower_inner"])
    for name, state in solved.keys:
        posed = solved.positions(name, state)
        x = np.linspace(posed[upper[0], 0], posed[upper[-1], 0], 401)[1:-1]
        upper_low, _ = crossings(posed[upper][:, :2], x)
        _, lower_high = crossings(posed[lower][:, :2], x)
        gap = upper_low - lower_high
        assert np.nanmin(gap) >= -0.002, (name, state, np.nanmin(gap))


def test_plosive_closure_then_release(face, solved, shapes):
    start, end, rest = shapes["PP.start"], shapes["PP.end"], shapes["sil"]
    # Pressed: the slit stays shut as at rest while the jaw turns 2 degrees and each
    # vermilion border moves toward the slit: the lips' height 16 % less.
    assert start.opening == pytest.approx(rest.opening, abs=0.002)
    field = solved.displacement("p", "start")
    assert face.jaw.angle_of(field[: face.skin.node_count]) == pytest.approx(2.0, abs=1e-9)
    assert field[face.landmarks["outer.0"], 1] < 0 < field[face.landmarks["outer.10"], 1]
    assert end.opening > rest.opening + 0.25  # released
    assert 0.0 < start.protrusion < 0.15 and 0.0 < end.protrusion < 0.15


def test_rounding_of_w_and_r(shapes):
    rest = shapes["sil"]
    # /w/ is the most rounded English sound: narrower than /u/ (the corners are targets);
    # /r/ is a little rounded and forward (King & Ferragne 2020).
    assert shapes["ww"].width < shapes["ou"].width < shapes["RR"].width < rest.width
    assert shapes["ww"].protrusion > shapes["RR"].protrusion > 0.15


def test_labiodental_lower_lip_meets_the_upper_incisors(face, solved):
    """f/v: the lower lip's inner edge lies against the upper incisors' edge, within half a
    millimetre of it, inside nothing; at rest it is well in front of them."""
    teeth = _part(face, "teeth.upper")
    triangles = teeth.vertices[teeth.triangles]
    lower_edge = list(face.skin.chains["lip.lower_inner"])[1:-1]
    middle = [n for n in lower_edge if abs(face.vertices[n, 0]) < 0.6]

    def distance(points):
        pts = np.repeat(points, len(triangles), axis=0)
        tri = np.tile(triangles, (len(points), 1, 1))
        return np.linalg.norm(closest_point(tri, pts) - pts, axis=1).reshape(len(points), -1).min(axis=1)

    assert distance(face.rest_positions()[middle]).min() > 0.4
    posed = solved.positions("f")
    assert distance(posed[middle]).min() < 0.05
    assert Contacts(face).penetration(posed)["lip-teeth"] <= 0.002


def test_sibilants_keep_the_teeth_nearly_closed(face, solved, shapes):
    def bite(name):
        """Vertical gap between the lower incisors' top and the upper incisors' edge, cm
        (negative: the teeth overlap)."""
        lower = _posed_part(face, "teeth.lower", solved.displacement(name))
        upper = _part(face, "teeth.upper").vertices
        middle = lambda v: v[np.abs(v[:, 0]) < 0.4]  # noqa: E731  (the central incisors)
        return middle(upper)[:, 1].min() - middle(lower)[:, 1].max()

    assert bite("s") < 0.0 < bite("a")
    assert shapes["SS"].opening < 0.4


def test_the_tongue_tells_l_n_and_th_apart(face, solved):
    """/l/ shows its raised tip between the teeth in the front view, /n/ hides it behind
    the upper incisors, /th/ puts it between the incisors' edges (thesis §5)."""
    contacts = Contacts(face)
    tip = face.skin.node_count + face.tongue.landmarks["tongue.tip"]
    l_tip, n_tip = (solved.positions(p)[tip] for p in ("l", "n"))
    rest_tip = face.rest_positions()[tip]
    assert contacts.tongue_tip_visible(solved.positions("l"))
    assert not contacts.tongue_tip_visible(solved.positions("n"))
    assert not contacts.tongue_tip_visible(face.rest_positions())
    # Both tips rise well above where the jaw alone carries the tongue.
    for symbol, posed_tip in (("l", l_tip), ("n", n_tip)):
        angle = face.jaw.angle_of(solved.displacement(symbol)[: face.skin.node_count])
        carried = rest_tip + face.jaw.motion(rest_tip[None], angle)[0]
        assert posed_tip[1] > carried[1] + 0.5, symbol
    upper = _part(face, "teeth.upper").vertices
    incisors = upper[np.abs(upper[:, 0]) < 0.4]
    assert n_tip[1] > incisors[:, 1].min() + 0.2  # n: above the upper incisors' edge
    th = solved.positions("th")
    lower = _posed_part(face, "teeth.lower", solved.displacement("th"))
    lower_incisors = lower[np.abs(lower[:, 0]) < 0.4]
    assert contacts.tongue_tip_visible(th)
    assert lower_incisors[:, 1].max() < th[tip, 1] < incisors[:, 1].min()  # between the edges
    assert th[tip, 2] > lower_incisors[:, 2].max()  # forward of the lower incisors


def _strain_energy(body, field):
    """½ dᵀ K d of one body's (n, 6) field, from a stiffness assembled here."""
    model = ShellModel(body.vertices, body.triangles, body.thickness, body.young, body.poisson)
    d = np.asarray(field).ravel()
    return 0.5 * d @ (model.stiffness() @ d)


@pytest.mark.slow
def test_the_library_is_the_least_energy_field_of_all_its_targets(face, library, solved):
    """The library solves the jaw's carried DOFs as Dirichlet conditions and the file's
    targets on top (lipscript.viseme.fields); that must be the minimum-energy field meeting
    every target at once, solved here in one go by the FE engine with the jaw's release of
    the rim's z support, and its energy the strain energy ½dᵀKd of both bodies (the
    tongue's relative to its ride on the jaw)."""
    model = ShellModel(face.skin.vertices, face.skin.triangles, face.skin.thickness,
                       face.skin.young, face.skin.poisson)
    skin_count = face.skin.node_count
    for name in ("oh", "FF", "ll"):  # ll moves the tongue too
        row = solved.index(name)
        viseme = library.visemes[name]
        targets = pose_constraints(viseme, None, face)
        skin = targets["skin"]
        extra = solved.corrections[row]["skin"]
        nodes = np.concatenate([skin.nodes, [k[0] for k in extra]]).astype(int)
        dofs = np.concatenate([skin.dofs, [k[1] for k in extra]]).astype(int)
        values = np.concatenate([skin.values, list(extra.values())])
        fixed = np.array(face.skin.fixed)
        fixed[face.jaw.released, 2] = False
        single = model.control(nodes, dofs, values, fixed, method="min-energy")
        field = solved.displacements[row]
        np.testing.assert_allclose(field[:skin_count], single.displacement, atol=1e-9)
        ride = face.jaw.motion(face.tongue.vertices, targets["jaw"].angle)
        relative = np.array(field[skin_count:])
        relative[:, :3] -= ride
        relative[:, 3:] -= np.radians(targets["jaw"].angle) * face.jaw.axis
        skin_energy = _strain_energy(face.skin, field[:skin_count])
        tongue_energy = _strain_energy(face.tongue, relative)
        assert single.energy == pytest.approx(skin_energy, rel=1e-9)
        assert solved.energies[row] == pytest.approx(skin_energy + tongue_energy, rel=1e-9)
        assert (tongue_energy > 0) == (name == "ll")


@pytest.mark.slow
def test_the_cache_is_used_rebuilt_and_keyed_by_the_files(face, library, solved, tmp_path,
                                                          monkeypatch):
    from lipscript.viseme import library_key

    # This test damages the entry: it works on its own copy of the session's.
    key = library_key(face, library)
    session_entry = cache.entry_path(key)
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path / "own-cache"))
    cache.entry_path(key).parent.mkdir()
    shutil.copyfile(session_entry, cache.entry_path(key))
    again = solve_library(face, library)
    assert again.from_cache
    assert np.array_equal(again.displacements, solved.displacements)

    cache.entry_path(key).write_bytes(b"not an npz")
    rebuilt = solve_library(face, library)
    assert not rebuilt.from_cache
    # Solved here; the session's may have been solved in a lipc child process.
    np.testing.assert_allclose(rebuilt.displacements, solved.displacements, rtol=0,
                               atol=1e-12 * np.abs(solved.displacements).max())
    assert cache.load(key) is not None  # rewritten

    copy = tmp_path / "visemes"
    copy.mkdir()
    for path in library.directory.glob("*.yaml"):
        (copy / path.name).write_bytes(path.read_bytes())
    text = (copy / "aa.yaml").read_text()
    assert "jaw: {angle: 7}" in text
    (copy / "aa.yaml").write_text(text.replace("jaw: {angle: 7}", "jaw: {angle: 6.5}"))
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
    assert {"residual", "energy", "opening", "width", "protrusion", "jaw", "aperture",
            "penetration", "tongue_tip_visible"} <= set(report)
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
    # Both meet the jaw's rigid motion and the lip targets; min-force (thesis eq. 4) pays
    # for its spread of loads with strain energy.
    assert energy["energy"] < 0.5 * force["energy"]
    assert force["jaw"] == pytest.approx(energy["jaw"], abs=1e-9)
    # The targets fix the mouth corners, so both methods give the same width.
    assert force["width"] == pytest.approx(energy["width"], abs=1e-9)


def test_lipc_solve_names_an_unknown_viseme(capsys):
    assert main(["solve", "pp"]) == 1
    assert capsys.readouterr().err.startswith("lipc solve: error: unknown viseme or phoneme 'pp' "
                                                "(did you mean")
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


@pytest.mark.slow
def test_a_method_for_the_whole_library_is_seen_in_frames(face, library, solved, tmp_path):
    """``lipc frame/compile --method``: every viseme solved with the thesis's eq. 4 instead
    of its file's min-energy, cached apart, the same targets met, a different face."""
    from lipscript.images import read_png
    from lipscript.viseme import library_key

    force = solve_library(face, library, method="min-force")
    assert library_key(face, library, "min-force") != library_key(face, library)
    row = force.index("aa")
    assert force.residuals[row] < 1e-8
    assert force.energies[row] > 2 * solved.energies[row]
    np.testing.assert_allclose(force.displacement("aa")[face.landmarks["outer.0"]],
                               solved.displacement("aa")[face.landmarks["outer.0"]], atol=1e-9)
    script = tmp_path / "a.lips"
    # Linear interpolation: the frame shows the library's own "aa" pose, solved either way;
    # the speech model would add its tongue-contact columns, solved afresh for each
    # method's library (some 10 s of CPU a method) without telling the methods apart more.
    script.write_text("@interp linear\na(0.3)\n")
    images = {}
    for method in ("min-force", "min-energy"):
        assert main(["frame", str(script), "--at", "0.1", "-o", str(tmp_path / f"{method}.png"),
                     "--size", "160x120", "--method", method]) == 0
        images[method] = read_png(tmp_path / f"{method}.png").astype(int)
    assert np.abs(images["min-force"] - images["min-energy"]).max() > 20
    with pytest.raises(SystemExit):
        main(["frame", str(script), "--at", "0.1", "-o", str(tmp_path / "x.png"), "--method", "least"])
