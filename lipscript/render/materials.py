"""How each material is shaded: the static per-vertex attributes the shaders read.

Per vertex the renderer uploads once: sRGB colour, four shading parameters (specular
strength, Blinn-Phong shininess, diffuse wrap, rim strength) and the skin colour map's
coordinates and the tint its material's exposure gives (1 when fully lit): the skin's
triangles over the map's detail (:attr:`DrawBlock.mapped`) are coloured per pixel by the
map times that tint, the others by their vertex colours (the map at the vertices). Materials are
named by :data:`lipscript.render.scene.MATERIALS`.
"""

from __future__ import annotations

import numpy as np

from .scene import MATERIALS, Scene

#: Per-material shading: specular strength, Blinn-Phong shininess, diffuse wrap (soft
#: subsurface look), rim strength. Lips are redder (their colour) and glossier than skin;
#: eyes carry a sharp highlight (the sclera a dimmer one than the iris's wet cornea: its
#: broad facets toward the corners would otherwise streak white); the cavity stays dark.
MATERIAL_SHADING = {
    "skin": (0.10, 14.0, 0.45, 0.45),
    "lip": (0.14, 40.0, 0.35, 0.35),
    "eye": (0.45, 160.0, 0.05, 0.15),
    "iris": (0.90, 160.0, 0.05, 0.05),
    "teeth": (0.30, 40.0, 0.15, 0.05),
    "tongue": (0.35, 36.0, 0.30, 0.05),
    "cavity": (0.06, 24.0, 2.00, 0.00),
    # Hair strands: shaded as the skin they grow from (thin ribbons, drawn with coverage).
    "lash": (0.10, 14.0, 0.45, 0.45),
    # The hair cap: dark and soft, a broad dim sheen (no strands to glint) and a soft rim
    # that lifts its outline off a dark background.
    "hair": (0.12, 10.0, 0.30, 0.35),
}

#: Share of the light reaching each material (linear): the inside of the mouth is shadowed
#: by the lips and cheeks, which a local lighting model does not know, so the tongue is
#: darkened and an open mouth reads as a dark opening rather than a lit pink surface.
MATERIAL_EXPOSURE = {"tongue": 0.35, "teeth": 0.85}

#: Eyeballs (fixed to the skull) are shadowed where the lids and the socket cover them:
#: light falls from 1 where the eyeball faces forward to this share where it faces sideways
#: (no lower: in profile the sclera seen is the part facing sideways, and it reads white).
EYE_SOCKET_EXPOSURE = 0.8
_EYE_MATERIALS = ("eye", "iris")


def eye_blocks(scene: Scene) -> dict:
    """{block index: (3,) cm the cornea's apex looking ahead} of the eyeballs whose iris the
    eye shader draws (docs/face.md "Gaze"): the ``eye.*`` blocks of :mod:`lipscript.face.parts`'
    eyeballs, found by their pupil's colour (the apex is the pupil's front point). Other
    eye meshes (a user face's own) keep their vertex colours and are drawn plainly."""
    from ..face.parts import PUPIL

    rest = scene.rest_vertices
    found = {}
    for index, block in enumerate(scene.blocks):
        if not block.name.startswith("eye.") or not block.count:
            continue
        vertices = rest[block.vertices]
        pupil = np.abs(scene.colors[block.vertices] - PUPIL).max(axis=1) < 1e-3
        if pupil.any():
            found[index] = vertices[np.flatnonzero(pupil)[np.argmax(vertices[pupil, 2])]]
    return found if len(found) <= 2 else {}


def eye_uniforms(poles) -> dict:
    """The eye shader's fixed uniforms (face.frag ``EYE``) for the cornea apexes ``poles``
    (one or two (3,) cm): sizes, cm, and the iris's colours, linear."""
    from ..face import parts

    poles = [np.asarray(p, dtype=float) for p in poles]
    poles = poles + poles[:1] * (2 - len(poles))
    linear = lambda c: tuple(float(x) for x in np.asarray(c, dtype=float) ** 2.2)  # noqa: E731
    return {
        "u_eye_pole": b"".join(np.asarray(p, np.float32).tobytes() for p in poles),
        "u_eye_size": (0.5 * parts.IRIS_DIAMETER, 0.5 * parts.PUPIL_DIAMETER, parts.EYE_TURN_RADIUS,
                       parts.EYEBALL_RADIUS),
        "u_cornea_radius": parts.CORNEA_RADIUS,
        "u_ball_front": float(parts.cornea_bulge(0.0)),
        # The iris's plane: the limbus's, under the cornea's apex.
        "u_iris_depth": float(parts.CORNEA_RADIUS - np.sqrt(parts.CORNEA_RADIUS**2 - (0.5 * parts.CORNEA_DIAMETER)**2)),
        "u_iris_colors": b"".join(np.asarray(linear(c), np.float32).tobytes()
                                  for c in (parts.PUPIL, parts.IRIS_INNER, parts.IRIS, parts.IRIS_RIM)),
        "u_eye_specular": MATERIAL_SHADING["eye"][0],
    }


def _sclera_under_iris(scene: Scene, colors: np.ndarray) -> np.ndarray:
    """``colors`` (V, 3) with the drawn eyeballs' iris and pupil vertices turned to the
    sclera's colour: the eye shader paints the iris where the gaze puts it."""
    from ..face.parts import IRIS, IRIS_RIM, PUPIL, SCLERA

    colors = colors.copy()
    for index in eye_blocks(scene):
        span = scene.blocks[index].vertices
        dark = np.array([IRIS, IRIS_RIM, PUPIL])
        iris = (np.abs(colors[span][:, None, :] - dark[None]).max(axis=2) < 1e-3).any(axis=1)
        colors[np.arange(span.start, span.stop)[iris]] = SCLERA
    return colors


def static_attributes(scene: Scene) -> np.ndarray:
    """(V, 10) float32 of every drawn vertex: linear colour (3), shading parameters (4), the
    skin colour map's coordinates (2) and the linear tint of its material's exposure (1).

    The colours are converted from sRGB here, once, rather than in the vertex shader of
    every frame (``pow`` of three channels per vertex on the draw's front end)."""
    material = scene.materials.astype(np.int64)
    shading = np.array([MATERIAL_SHADING[name] for name in MATERIALS])[material]
    exposure = np.array([MATERIAL_EXPOSURE.get(name, 1.0) for name in MATERIALS])[material]

    eye = np.isin(material, [MATERIALS.index(name) for name in _EYE_MATERIALS])
    if eye.any():
        rest = scene.vertex_positions(scene.rest_positions)
        facing = scene.vertex_normals(rest)[eye, 2]  # +Z: toward the viewer
        cover = np.clip((0.97 - facing) / 0.3, 0.0, 1.0)
        cover = cover * cover * (3 - 2 * cover)  # smoothstep: soft edge of the shadow
        exposure[eye] *= 1.0 - (1.0 - EYE_SOCKET_EXPOSURE) * cover

    tint = exposure ** (1 / 2.2)  # sRGB: scaling linear light by e scales sRGB by e^(1/2.2)
    colors = _sclera_under_iris(scene, scene.colors) * tint[:, None]
    shading[:, 0] *= exposure  # shadowed highlights ...
    shading[:, 3] *= exposure  # ... and rims too
    uvs = scene.uvs if scene.uvs is not None else np.full((scene.vertex_count, 2), -1.0)
    linear = np.asarray(colors, dtype=np.float64) ** 2.2
    return np.hstack([linear, shading, uvs, exposure[:, None]]).astype(np.float32)
