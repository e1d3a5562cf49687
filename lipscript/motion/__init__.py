"""Motion as weight curves over the solved library's pose columns (docs/motion.md).

:func:`pose` turns a planned :class:`~lipscript.timeline.Timeline` and a solved library
into a :class:`Motion`: frame times and an (F × J) weight matrix over a
:class:`PoseBasis`, from which every output (frames, exports, measurements) is made.
"""

from .basis import PoseBasis, library_basis, pose_name
from .curves import KeyframeCurves
from .keyframes import keyframe_weights
from .model import DEFAULT_INTERPOLATION, INTERPOLATIONS, Motion, pose

__all__ = ["DEFAULT_INTERPOLATION", "INTERPOLATIONS", "KeyframeCurves", "Motion", "PoseBasis",
           "keyframe_weights", "library_basis", "pose", "pose_name"]
