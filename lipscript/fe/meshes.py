"""Meshes of the classical verification problems (plates, patches, and MacNeal & Harder's
shell obstacle course: the Scordelis–Lo roof, the pinched cylinder, the pinched hemisphere).

Each generator returns ``(vertices (n, 3), triangles (m, 3))`` with triangles wound
counter-clockwise about +z (plates) or the outward normal (cylinders, spheres).
"""

from __future__ import annotations

import numpy as np


def rectangle_mesh(length_x: float, length_y: float, nx: int, ny: int):
    """Structured plate on [0, lx] x [0, ly] in the z = 0 plane.

    Every cell is split along alternating diagonals (a "union-jack"-like pattern) so the
    mesh has the symmetries of the square when nx = ny is even.
    """
    xs = np.linspace(0.0, length_x, nx + 1)
    ys = np.linspace(0.0, length_y, ny + 1)
    gx, gy = np.meshgrid(xs, ys, indexing="xy")
    vertices = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    i, j = i.ravel(), j.ravel()
    a = j * (nx + 1) + i  # lower-left
    b = a + 1  # lower-right
    c = a + nx + 1  # upper-left
    d = c + 1  # upper-right
    even = (i + j) % 2 == 0
    first = np.where(even[:, None], np.column_stack([a, b, d]), np.column_stack([a, b, c]))
    second = np.where(even[:, None], np.column_stack([a, d, c]), np.column_stack([b, d, c]))
    return vertices, np.concatenate([first, second]).astype(np.int64)


def macneal_harder_patch():
    """The MacNeal–Harder (1985) distorted patch: a 0.24 x 0.12 rectangle, 4 inner nodes.

    Returns vertices (8, 3), triangles (10, 3) and the boundary node indices (4,).
    """
    vertices = np.array(
        [
            [0.0, 0.0, 0.0],
            [0.24, 0.0, 0.0],
            [0.24, 0.12, 0.0],
            [0.0, 0.12, 0.0],
            [0.04, 0.02, 0.0],
            [0.18, 0.03, 0.0],
            [0.16, 0.08, 0.0],
            [0.08, 0.08, 0.0],
        ]
    )
    quads = np.array([[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7], [4, 5, 6, 7]])
    triangles = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    return vertices, triangles, np.arange(4)


def cylindrical_panel(radius: float, length: float, half_angle: float, n_axial: int, n_arc: int):
    """Quarter of a cylindrical roof: axis along x, x ∈ [0, length], arc φ ∈ [0, half_angle].

    A point at (x, φ) sits at (x, R sin φ, R cos φ): φ = 0 is the crown (symmetry line),
    φ = half_angle the free edge. Angles in radians.
    """
    flat, triangles = rectangle_mesh(length, half_angle, n_axial, n_arc)
    x, phi = flat[:, 0], flat[:, 1]
    vertices = np.column_stack([x, radius * np.sin(phi), radius * np.cos(phi)])
    # Winding: the (x, φ) orientation maps to the outward normal (+r) direction reversed,
    # so flip to keep normals pointing away from the axis.
    return vertices, triangles[:, [0, 2, 1]]


def hemisphere_quarter(radius: float, hole_angle: float, n_azimuth: int, n_latitude: int):
    """A quarter of a hemisphere with a polar hole: azimuth φ ∈ [0, π/2] from +x toward +y,
    latitude λ ∈ [0, π/2 − hole_angle] from the equator (z = 0) up to the hole's rim.

    A point at (φ, λ) sits at R (cos λ cos φ, cos λ sin φ, sin λ); the mesh is the
    structured (φ, λ) grid of :func:`rectangle_mesh`, so nodes lie exactly on the planes
    x = 0 and y = 0 and on the equator. MacNeal & Harder's pinched hemisphere has an 18°
    hole (``hole_angle = radians(18)``). Angles in radians.
    """
    flat, triangles = rectangle_mesh(0.5 * np.pi, 0.5 * np.pi - hole_angle, n_azimuth, n_latitude)
    phi, latitude = flat[:, 0], flat[:, 1]
    vertices = radius * np.column_stack(
        [np.cos(latitude) * np.cos(phi), np.cos(latitude) * np.sin(phi), np.sin(latitude)]
    )
    vertices[np.isclose(phi, 0.5 * np.pi), 0] = 0.0  # exactly on x = 0 (cos(π/2) ≠ 0)
    # (∂/∂φ) × (∂/∂λ) points away from the centre: the (φ, λ) winding is already outward.
    return vertices, triangles


def lumped_surface_load(vertices, triangles, traction) -> np.ndarray:
    """Nodal forces (n, 6) of a uniform traction (3,) per unit area, a third of each
    triangle's share to each of its vertices (consistent for the CST, standard for DKT)."""
    v = np.asarray(vertices, dtype=float)
    t = np.asarray(triangles)
    area = 0.5 * np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1)
    loads = np.zeros((v.shape[0], 6))
    share = np.repeat(area / 3.0, 3)
    np.add.at(loads[:, :3], t.ravel(), share[:, None] * np.asarray(traction, dtype=float))
    return loads


def graded_dome(divisions: int, radius: float = 10.0, half_width: float = 6.0, grading: float = 1.6):
    """A face-like curved shell: a spherical cap over [−w, w]², graded denser at the centre.

    Parameter lines follow x = w·sign(s)|s|^grading for s uniform in [−1, 1], so elements
    near the centre (where a face has its mouth) are smaller. z = 0 at the centre, the cap
    bulging toward +z like a face toward the viewer. Returns vertices (n, 3), triangles (m, 3).
    """
    flat, triangles = rectangle_mesh(2.0, 2.0, divisions, divisions)
    s = flat[:, :2] - 1.0
    xy = half_width * np.sign(s) * np.abs(s) ** grading
    z = np.sqrt(radius**2 - np.sum(xy**2, axis=1)) - radius
    return np.column_stack([xy, z]), triangles
