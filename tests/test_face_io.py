"""Bring your own face: export, the YAML sidecar, load_face validation, ``lipc face``."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml

from lipscript.cli import main
from lipscript.errors import FaceError
from lipscript.face import default_face, export_face, load_face, region_colors
from lipscript.face.sidecar import REQUIRED_LANDMARKS
from lipscript.fe import ShellModel


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The coarse default face written as OBJ + tongue + sidecar."""
    folder = tmp_path_factory.mktemp("face")
    face = default_face("coarse")
    written = export_face(face, folder / "face.obj", sidecar=True)
    return face, folder, written


def _copy(exported, tmp_path) -> tuple[Path, dict]:
    _, folder, _ = exported
    for path in folder.iterdir():
        shutil.copy(path, tmp_path / path.name)
    return tmp_path / "face.obj", yaml.safe_load((tmp_path / "face.yaml").read_text())


def _write(tmp_path, data) -> Path:
    (tmp_path / "face.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    return tmp_path / "face.obj"


@pytest.mark.parametrize("suffix", [".obj", ".ply", ".glb"])
def test_sidecar_round_trip(tmp_path, suffix):
    face = default_face("coarse")
    written = export_face(face, tmp_path / f"face{suffix}", sidecar=True)
    assert [p.name for p in written] == [f"face{suffix}", f"face.tongue{suffix}", "face.yaml"]
    loaded = load_face(tmp_path / f"face{suffix}")
    # OBJ keeps doubles' digits; PLY and GLB store float32.
    tolerance = 1e-7 if suffix == ".obj" else 1e-5
    np.testing.assert_allclose(loaded.vertices, face.vertices, atol=tolerance)
    np.testing.assert_array_equal(loaded.triangles, face.triangles)
    np.testing.assert_array_equal(loaded.fixed, face.fixed)
    np.testing.assert_array_equal(loaded.young, face.young)
    np.testing.assert_array_equal(loaded.mirror, face.mirror)
    assert loaded.landmarks == face.landmarks and loaded.skin.chains == face.skin.chains
    assert loaded.poisson == face.poisson and loaded.thickness == face.thickness
    np.testing.assert_allclose(loaded.tongue.vertices, face.tongue.vertices, atol=tolerance)
    np.testing.assert_array_equal(loaded.tongue.fixed, face.tongue.fixed)
    assert loaded.tongue.landmarks == face.tongue.landmarks
    assert loaded.reference_node == face.reference_node
    assert [p.name for p in loaded.parts] == [p.name for p in face.parts]
    for mine, theirs in zip(loaded.parts, face.parts):
        np.testing.assert_allclose(mine.vertices, theirs.vertices, atol=1e-4)
    np.testing.assert_allclose(loaded.skin.colors, face.skin.colors, atol=1 / 255)


def test_plain_export_has_region_colours_and_every_part(tmp_path, leftovers):
    face = default_face("coarse")
    export_face(face, tmp_path / "face.ply")
    mesh = trimesh.load(tmp_path / "face.ply", process=False)
    expected = face.skin.node_count + face.tongue.node_count + sum(len(p.vertices) for p in face.parts)
    assert len(mesh.vertices) == expected
    colors = np.asarray(mesh.visual.vertex_colors)[: face.skin.node_count, :3] / 255.0
    np.testing.assert_allclose(colors, region_colors(face.skin), atol=1 / 255)
    chin = face.triangles[np.asarray(face.skin.regions["chin"])].ravel()
    gill = face.triangles[np.asarray(face.skin.regions["gill"])].ravel()
    assert np.linalg.norm(colors[chin].mean(axis=0) - colors[gill].mean(axis=0)) > 0.2
    export_face(face, tmp_path / "face.glb")
    scene = trimesh.load(tmp_path / "face.glb", process=False)
    assert set(scene.geometry) >= {"skin", "tongue", "teeth.upper", "mouth.cavity", "eye.left"}
    assert leftovers(tmp_path) == []  # written atomically


def test_export_never_overwrites_the_faces_own_inputs(exported, tmp_path):
    mesh, _ = _copy(exported, tmp_path)
    face = load_face(mesh)
    before = mesh.read_bytes()
    with pytest.raises(FaceError) as error:
        export_face(face, mesh)
    assert str(error.value) == (f"{mesh}: error: refusing to overwrite the input {mesh.resolve()}; "
                                "write to another name")
    with pytest.raises(FaceError) as error:  # face.ply with a sidecar would write face.yaml
        export_face(face, tmp_path / "face.ply", sidecar=True)
    sidecar = tmp_path / "face.yaml"
    assert str(error.value) == (f"{sidecar}: error: refusing to overwrite the input {sidecar.resolve()}; "
                                "write to another name")
    assert mesh.read_bytes() == before
    export_face(face, tmp_path / "copy.obj", sidecar=True)  # another name is fine
    assert load_face(tmp_path / "copy.obj").skin.node_count == face.skin.node_count


def test_export_rejects_unknown_format(tmp_path):
    with pytest.raises(FaceError) as error:
        export_face(default_face("coarse"), tmp_path / "face.stl")
    assert str(error.value) == f"{tmp_path / 'face.stl'}: unsupported export format '.stl' (use .obj, .ply, .glb)"


def _small_face(tmp_path) -> Path:
    """A hand-made face: a symmetric 9 x 7 grid, its sidecar written from scratch."""
    columns, rows = 9, 7
    x = np.linspace(-4.0, 4.0, columns)
    y = np.linspace(-3.0, 3.0, rows)
    xx, yy = np.meshgrid(x, y)
    vertices = np.column_stack([xx.ravel(), yy.ravel(), -0.05 * xx.ravel() ** 2])
    index = np.arange(columns * rows).reshape(rows, columns)
    a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]
    left = np.arange(columns - 1) < (columns - 1) // 2  # mirrored diagonals keep symmetry
    tris = []
    for r in range(rows - 1):
        for k in range(columns - 1):
            if left[k]:
                tris += [[a[r, k], b[r, k], d[r, k]], [b[r, k], c[r, k], d[r, k]]]
            else:
                tris += [[a[r, k], b[r, k], c[r, k]], [a[r, k], c[r, k], d[r, k]]]
    trimesh.Trimesh(vertices, np.array(tris), process=False).export(tmp_path / "small.obj")
    mirror = index[:, ::-1].ravel()
    centre = columns // 2
    node = lambda r, k: int(index[r, centre + k])  # k columns right of the midline
    landmarks = {f"outer.{k}": node(4, min(k, 10 - k, 4)) for k in range(11)}
    landmarks.update({f"inner.{k}": node(3, min(k, 11 - k, 4)) for k in range(12)})
    landmarks.update({f"chin.{k}": node(2 - k // 3, 0) for k in range(6)})
    landmarks.update({f"jaw.{k}": node(k % 3, 4) for k in range(6)})
    landmarks["nose.tip"] = node(5, 0)
    sidecar = {
        "format": "lipscript-face 1",
        "thickness": 0.5,
        "regions": {"chin": {"young": 1000, "triangles": [0, 1, 2, 3]}},
        "landmarks": landmarks,
        "supports": {"all": index[-1].tolist(), "w": index[0].tolist()},
        "mirror": mirror.tolist(),
    }
    (tmp_path / "small.yaml").write_text(yaml.safe_dump(sidecar, sort_keys=False))
    return tmp_path / "small.obj"


def test_a_small_hand_made_face_loads_and_solves(tmp_path):
    face = load_face(_small_face(tmp_path))
    assert face.skin.node_count == 63 and face.tongue.node_count == 0
    assert [p.name for p in face.parts] == ["teeth.upper", "gum.upper", "teeth.lower", "gum.lower",
                                            "mouth.cavity", "mouth.palate"]  # no eye rims, no lip chains
    assert face.jaw is not None and len(face.jaw.nodes) > 0  # a user face gets a jaw too
    assert face.thickness == 0.5 and set(face.skin.regions) == {"chin", "skin"}
    assert sorted(set(face.young.tolist())) == [100.0, 1000.0]
    model = ShellModel(face.vertices, face.triangles, face.thickness, face.young, face.poisson)
    corner = face.landmarks["outer.5"]
    result = model.control([corner, corner], ["u", "v"], [-0.3, -0.2], face.fixed)
    assert result.residual < 1e-9


def _unpositioned(message: str) -> str:
    """A sidecar error without the key's line:col and 'error:' (the positions are tested in
    tests/test_fuzz_inputs.py; here, the key and the message)."""
    return re.sub(r"\.yaml:\d+:\d+: error: ", ".yaml: ", message)


def _expect_error(path, message):
    with pytest.raises(FaceError) as error:
        load_face(path)
    assert _unpositioned(str(error.value)) == message


def test_unknown_landmark_with_a_suggestion(exported, tmp_path):
    mesh, data = _copy(exported, tmp_path)
    data["landmarks"]["outr.3"] = data["landmarks"].pop("outer.3")
    _expect_error(_write(tmp_path, data), f"{tmp_path / 'face.yaml'}: landmarks.outr.3: unknown landmark (did you mean 'outer.3'?)")


def test_missing_required_landmark(exported, tmp_path):
    mesh, data = _copy(exported, tmp_path)
    del data["landmarks"]["chin.5"], data["landmarks"]["jaw.0"]
    _expect_error(_write(tmp_path, data),
                  f"{tmp_path / 'face.yaml'}: landmarks: missing required landmark 'chin.5' (and 1 more)")
    assert "chin.5" in REQUIRED_LANDMARKS


def test_landmark_index_out_of_range(exported, tmp_path):
    mesh, data = _copy(exported, tmp_path)
    count = len(data["mirror"])
    data["landmarks"]["nose.tip"] = count
    _expect_error(_write(tmp_path, data), f"{tmp_path / 'face.yaml'}: landmarks.nose.tip: node index {count} is out "
                  f"of range (the mesh has {count} nodes)")


def test_support_with_unknown_dof_and_bad_index(exported, tmp_path):
    mesh, data = _copy(exported, tmp_path)
    data["supports"]["w q"] = [1]
    _expect_error(_write(tmp_path, data),
                  f"{tmp_path / 'face.yaml'}: supports.w q: unknown DOF 'q' (use all, xyz or u, v, w, rx, ry, rz)")
    del data["supports"]["w q"]
    data["supports"]["xyz"] = [0, 1.5]
    _expect_error(_write(tmp_path, data), f"{tmp_path / 'face.yaml'}: supports.xyz[1]: node index must be an integer, got 1.5")
    data["supports"]["xyz"] = [0, -1]
    _expect_error(_write(tmp_path, data), f"{tmp_path / 'face.yaml'}: supports.xyz[1]: node index -1 is out of range "
                  f"(the mesh has {len(data['mirror'])} nodes)")


def test_asymmetric_mirror_map(exported, tmp_path):
    mesh, data = _copy(exported, tmp_path)
    a, b = 5, 7
    data["mirror"][a] = b
    partner = data["mirror"][b]
    _expect_error(_write(tmp_path, data), f"{tmp_path / 'face.yaml'}: mirror[{a}]: asymmetric mirror map: node {a} -> "
                  f"{b} but node {b} -> {partner}")


def test_mirror_map_that_does_not_match_the_geometry(exported, tmp_path):
    face, _, _ = exported
    mesh, data = _copy(exported, tmp_path)
    i, j = 30, 31  # two off-midline nodes that are not each other's images
    mi, mj = data["mirror"][i], data["mirror"][j]
    data["mirror"][i], data["mirror"][mj] = mj, i
    data["mirror"][j], data["mirror"][mi] = mi, j
    with pytest.raises(FaceError) as error:
        load_face(_write(tmp_path, data))
    assert _unpositioned(str(error.value)).startswith(f"{tmp_path / 'face.yaml'}: mirror[")
    assert "is not the mirror image of node" in str(error.value) and str(error.value).endswith("about x = 0")


def test_midline_landmark_must_be_its_own_mirror(exported, tmp_path):
    face, _, _ = exported
    mesh, data = _copy(exported, tmp_path)
    data["landmarks"]["chin.2"] = data["landmarks"]["jaw.2"]
    node = data["landmarks"]["jaw.2"]
    _expect_error(_write(tmp_path, data), f"{tmp_path / 'face.yaml'}: landmarks.chin.2: a midline landmark must be its "
                  f"own mirror (node {node} mirrors to {int(face.mirror[node])})")


def test_region_triangle_in_two_regions(exported, tmp_path):
    mesh, data = _copy(exported, tmp_path)
    first = data["regions"]["chin"]["triangles"][0]
    data["regions"]["gill"]["triangles"].append(first)
    _expect_error(_write(tmp_path, data), f"{tmp_path / 'face.yaml'}: regions.gill.triangles: triangle {first} is "
                  "already in region 'chin'")


def test_unknown_key_and_format(exported, tmp_path):
    mesh, data = _copy(exported, tmp_path)
    data["landmark"] = {}
    _expect_error(_write(tmp_path, data), f"{tmp_path / 'face.yaml'}: landmark: unknown key (did you mean 'landmarks'?)")
    del data["landmark"]
    data["format"] = "lipscript-face 9"
    _expect_error(_write(tmp_path, data),
                  f"{tmp_path / 'face.yaml'}: format: unsupported format 'lipscript-face 9' (expected 'lipscript-face 1')")


def test_non_manifold_mesh(exported, tmp_path):
    face, _, _ = exported
    mesh, _ = _copy(exported, tmp_path)
    a, b = face.triangles[0, :2]
    third = np.array([[a, b, 200]])  # a third triangle on the edge (a, b)
    trimesh.Trimesh(face.vertices, np.vstack([face.triangles, third]), process=False).export(mesh)
    low, high = sorted((int(a), int(b)))
    _expect_error(mesh, f"{mesh}: the mesh is not manifold: edge ({low}, {high}) is shared by 3 triangles")


def test_inconsistent_orientation(exported, tmp_path):
    face, _, _ = exported
    mesh, _ = _copy(exported, tmp_path)
    triangles = face.triangles.copy()
    triangles[10] = triangles[10, [0, 2, 1]]
    trimesh.Trimesh(face.vertices, triangles, process=False).export(mesh)
    with pytest.raises(FaceError) as error:
        load_face(mesh)
    assert str(error.value).startswith(f"{mesh}: inconsistent triangle orientation across edge (")


def test_missing_files_and_bad_yaml(exported, tmp_path):
    mesh, data = _copy(exported, tmp_path)
    # A missing mesh is reported as the mesh, not as its (also missing) sidecar.
    _expect_error(tmp_path / "none.obj", f"{tmp_path / 'none.obj'}: no such mesh file")
    (tmp_path / "bare.obj").write_bytes(mesh.read_bytes())
    _expect_error(tmp_path / "bare.obj", f"{tmp_path / 'bare.yaml'}: error: the face's sidecar file is missing (it "
                  "names the landmarks, supports and mirror map; see docs/face.md)")
    (tmp_path / "face.yaml").write_text("landmarks: [1, 2\n")
    with pytest.raises(FaceError) as error:
        load_face(mesh)
    assert str(error.value).startswith(f"{tmp_path / 'face.yaml'}:2:1: error: invalid YAML:")
    _write(tmp_path, data)
    mesh.unlink()
    _expect_error(mesh, f"{mesh}: no such mesh file")
    (tmp_path / "face.stl").write_text("solid x\nendsolid x\n")
    _expect_error(tmp_path / "face.stl", f"{tmp_path / 'face.stl'}: unsupported mesh format '.stl' (use .obj, .ply, .glb)")


def test_tongue_mesh_is_validated_too(exported, tmp_path):
    mesh, data = _copy(exported, tmp_path)
    data["tongue"]["landmarks"]["tongue.tipp"] = data["tongue"]["landmarks"].pop("tongue.tip")
    _expect_error(_write(tmp_path, data),
                  f"{tmp_path / 'face.yaml'}: tongue.landmarks.tongue.tipp: unknown landmark (did you mean 'tongue.tip'?)")


def test_lipc_face_exports_and_reads_back(tmp_path, capsys):
    assert main(["face", "-o", str(tmp_path / "f.obj"), "--resolution", "coarse", "--sidecar"]) == 0
    assert capsys.readouterr().out.split() == [str(tmp_path / n) for n in ("f.obj", "f.tongue.obj", "f.yaml")]
    assert main(["face", "--face", str(tmp_path / "f.obj"), "-o", str(tmp_path / "g.glb")]) == 0
    assert (tmp_path / "g.glb").stat().st_size > 0
    capsys.readouterr()
    assert main(["face", "-o", str(tmp_path / "f.stl"), "--resolution", "coarse"]) == 1
    assert capsys.readouterr().err.strip() == f"{tmp_path / 'f.stl'}: unsupported export format '.stl' (use .obj, .ply, .glb)"


def test_lipc_face_png_goes_to_the_renderer(tmp_path, capsys):
    pytest.importorskip("lipscript.render.still")
    assert main(["face", "-o", str(tmp_path / "f.png"), "--resolution", "coarse", "--size", "160x120"]) == 0
    data = (tmp_path / "f.png").read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_failed_write_is_a_face_error_and_leaves_nothing(monkeypatch, tmp_path):
    import os

    from lipscript import atomic
    from lipscript.errors import FaceError
    from lipscript.face import files

    def full_disk(source, target):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", full_disk)
    target = tmp_path / "face.obj"
    with pytest.raises(FaceError, match=r"face\.obj: error: cannot write: No space left on device"):
        files.write_atomically(target, b"v 0 0 0\n")
    assert os.listdir(tmp_path) == []
