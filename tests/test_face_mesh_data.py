"""The default face's shipped half meshes are exactly what the generator makes.

Triangle (the quality mesher) is a development tool, not a runtime dependency: the face
loads its triangulations from ``lipscript/face/data``. If the anatomy or the gradings
change, this test fails until the data is regenerated (``python -m lipscript.face.regenerate``).
"""

import numpy as np
import pytest

from lipscript.face import plane_mesh


@pytest.mark.parametrize("resolution", sorted(plane_mesh.RESOLUTIONS))
def test_shipped_half_mesh_is_what_the_generator_makes(resolution):
    points, triangles, sets = plane_mesh.triangulate_half(plane_mesh.RESOLUTIONS[resolution])
    shipped_points, shipped_triangles, shipped_sets = plane_mesh.load_half(resolution)
    np.testing.assert_allclose(shipped_points, points, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(shipped_triangles, triangles)
    assert sorted(shipped_sets) == sorted(sets)
    for name, nodes in sets.items():
        np.testing.assert_array_equal(shipped_sets[name], np.asarray(nodes), err_msg=name)


def test_the_runtime_does_not_need_the_mesher():
    import sys

    plane_mesh.canonical_mesh.cache_clear()
    blocked = sys.modules.get("triangle")
    sys.modules["triangle"] = None  # any import of it now raises ImportError
    try:
        mesh = plane_mesh.canonical_mesh("coarse")
    finally:
        if blocked is None:
            del sys.modules["triangle"]
        else:
            sys.modules["triangle"] = blocked
        plane_mesh.canonical_mesh.cache_clear()
    assert mesh.points.shape[0] > 1000


def test_unreadable_mesh_data_is_a_face_error(tmp_path, monkeypatch):
    from lipscript.errors import FaceError

    (tmp_path / "half-coarse.npz").write_bytes(b"not a zip file")
    monkeypatch.setattr(plane_mesh, "_DATA", tmp_path)
    with pytest.raises(FaceError, match=r"default face: cannot read its mesh data half-coarse\.npz"):
        plane_mesh.load_half("coarse")
