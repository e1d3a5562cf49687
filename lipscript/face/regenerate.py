"""Regenerate the default face's shipped half meshes: ``python -m lipscript.face.regenerate``.

A development step (it needs Shewchuk's Triangle, the ``triangle`` package, which is not a
runtime dependency): run it after changing the anatomy's outline, lids, lip chains or the
gradings, look at the face, and commit the new ``data/half-*.npz`` files.
"""

from .plane_mesh import RESOLUTIONS, write_half


def main() -> None:
    for resolution in RESOLUTIONS:
        print(write_half(resolution))


if __name__ == "__main__":
    main()
