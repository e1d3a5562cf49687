"""Boundary conditions of the default face's skin, as the thesis's §3.2.1 gives them.

(a) the nose bridge, the eyeball rims (the eye openings' margins) and the back rim of the
    mask above the mandible: all six DOFs fixed;
(b) the rest of the upper face (eyelids excepted: they stay free) and the back rim below the
    mandible: the Z translation fixed (no bulging in depth);
(c) the eye corners: X, Y, Z fixed (they lie on the eyeball rims, so (a) already holds them).

The lips, cheeks, chin and jaw are free, so the mouth can move. With (a) the skin is
attached along its top rim and the stiffness matrix is non-singular.
"""

from __future__ import annotations

import numpy as np

from . import anatomy as A
from .regions import in_eyelid, in_nose

#: The upper face for support (b) lies above a line this high over the slit (cm) beside the
#: nose, sloping down 0.5 cm per cm toward the ears to 0.3 cm (choice: the cheekbones'
#: lower edge), plus the nose down to the subnasale.
UPPER_FACE = 2.7


def skin_supports(points: np.ndarray, outline: np.ndarray, eye_rims: np.ndarray) -> np.ndarray:
    """(n, 6) bool fixed DOFs from canonical node positions (n, 2).

    ``outline`` and ``eye_rims`` are the node indices of the mask's outer boundary and of
    both eye openings' margins.
    """
    u, v = points[:, 0], points[:, 1]
    n = len(u)
    fixed = np.zeros((n, 6), dtype=bool)
    on_outline = np.zeros(n, dtype=bool)
    on_outline[outline] = True
    on_rim = np.zeros(n, dtype=bool)
    on_rim[eye_rims] = True

    # The upper face ends under the cheekbones, sloping down toward the ears (choice).
    line = np.maximum(UPPER_FACE - 0.5 * np.clip(np.abs(u) - 1.5, 0.0, None), 0.3)
    upper_face = ((v > line) | in_nose(u, v)) & ~in_eyelid(u, v)
    fixed[upper_face | (on_outline & (v <= A.MANDIBLE_TOP)), 2] = True

    bridge = (np.abs(u) < 0.8) & (v > A.EYE_LINE - 1.2) & (v < A.EYE_LINE + 0.9)
    fully = bridge | on_rim | (on_outline & (v > A.MANDIBLE_TOP))
    fixed[fully] = True
    return fixed
