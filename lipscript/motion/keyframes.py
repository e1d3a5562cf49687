"""Keyframe poses as weight vectors over the library's columns (the composition rule).

A keyframe of class X with no state is X's solved shape; ``p.start`` / ``p.end`` are the
plosive class's states; a transition keyframe ``X~`` lies between the previous keyframe's
pose (the rest pose if it is the first) and X's shape, at X's ``transition.fraction``
(docs/visemes.md): ``a_k = (1 − f) a_(k−1) + f e_X``. Each vector sums to 1 (the rest class
``sil`` is a column too).
"""

from __future__ import annotations

import numpy as np

from .basis import PoseBasis, pose_name


def keyframe_weights(timeline, basis: PoseBasis, library) -> np.ndarray:
    """(K, J) weight vector of every keyframe of ``timeline``.

    ``library`` is the :class:`~lipscript.viseme.Library` whose classes the timeline's
    visemes name (for the transition fractions).
    """
    from ..viseme.library import REST_CLASS

    count = len(timeline.keyframes)
    out = np.zeros((count, basis.column_count))
    previous = basis.one_hot(REST_CLASS)
    for k, keyframe in enumerate(timeline.keyframes):
        if keyframe.state == "transition":
            fraction = library.visemes[keyframe.viseme].transition_fraction
            out[k] = (1.0 - fraction) * previous + fraction * basis.one_hot(keyframe.viseme)
        else:
            out[k] = basis.one_hot(pose_name(keyframe.viseme, keyframe.state))
        previous = out[k]
    return out
