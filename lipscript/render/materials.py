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
    "lip": (0.28, 32.0, 0.35, 0.35),
    "eye": (0.45, 160.0, 0.05, 0.15),
    "iris": (0.90, 160.0, 0.05, 0.05),
    "teeth": (0.30, 40.0, 0.15, 0.05),
    "tongue": (0.35, 36.0, 0.30, 0.05),
    "cavity": (0.10, 24.0, 0.50, 0.00),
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
#: light falls from 1 where the eyeball faces forward to this share where it faces sideways.
EYE_SOCKET_EXPOSURE = 0.4
_EYE_MATERIALS = ("eye", "iris")


def static_attributes(scene: Scene) -> np.ndarray:
    """(V, 10) float32 of every drawn vertex: sRGB colour (3), shading parameters (4), the
    skin colour map's coordinates (2) and the sRGB tint of its material's exposure (1)."""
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
    colors = scene.colors * tint[:, None]
    shading[:, 0] *= exposure  # shadowed highlights ...
    shading[:, 3] *= exposure  # ... and rims too
    uvs = scene.uvs if scene.uvs is not None else np.full((scene.vertex_count, 2), -1.0)
    return np.hstack([colors, shading, uvs, tint[:, None]]).astype(np.float32)
