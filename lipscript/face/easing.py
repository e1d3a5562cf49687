"""The easing curve the face's geometry blends with (mesh grading, shape terms, parts)."""

from __future__ import annotations

import numpy as np


def smoothstep(t: np.ndarray) -> np.ndarray:
    """3t² − 2t³ of ``t`` clipped to [0, 1], elementwise: 0 below 0, 1 above 1, C1 between."""
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)
