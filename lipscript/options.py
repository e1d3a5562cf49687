"""The choices and bounds of lipscript's options, one definition each.

The engine (camera, renderer, sinks, planner, solver, validator) and the command line's
argparse choices and ``type=`` checks all read them from here. Importing this module loads
only the standard library and :mod:`lipscript.errors`, so ``lipc check`` and ``lipc
--help`` start without numpy or the renderer.
"""

from __future__ import annotations

import re
from fractions import Fraction

from .errors import LipscriptError, RenderError

#: Camera views (docs/render.md "Views"), and the view of a script without ``@view``.
VIEWS = ("front", "side", "both", "three-quarter")
DEFAULT_VIEW = "front"

#: Interpolation models (``@interp``, ``lipc compile --interp``): eq. 24, its C¹ monotone
#: variant, and the coarticulation model with articulatory constraints (docs/motion.md).
INTERPOLATIONS = ("linear", "smooth", "speech")
#: The model a script without ``@interp`` gets.
DEFAULT_INTERPOLATION = "speech"

#: Blinks (``@blink on|off``): the eyes blink on a fixed schedule unless turned off.
BLINKS = ("on", "off")
DEFAULT_BLINK = "on"

#: Head motion (``@head natural|still``, ``--head``): the head sways, nods and tilts with
#: the speech (:mod:`lipscript.motion.head`), or holds still.
HEADS = ("natural", "still")
DEFAULT_HEAD = "natural"
#: Gaze (``@gaze camera|still``, ``--gaze``): the eyes keep looking into the camera as the
#: head turns (and follow the gaze model where there is one), or hold straight ahead in
#: the head.
GAZES = ("camera", "still")
DEFAULT_GAZE = "camera"
#: Brows (``@brows on|off``, ``--brows``): the brows rise on pitch accents, or stay.
BROWS = ("on", "off")
DEFAULT_BROWS = "on"

#: Deformation-control solve methods (a viseme file's ``method``, ``lipc solve --method``).
SOLVE_METHODS = ("min-force", "min-energy")

#: A viseme's jaw (``jaw: {angle, opening, glide}`` in a viseme file): the rotation about
#: the temporomandibular axis in degrees (positive opens; speech stays within about 10°,
#: a yawn reaches 25°), the lower incisors' drop in cm, the condyles' forward glide in cm.
JAW_ANGLE_RANGE = (-3.0, 25.0)
JAW_OPENING_RANGE = (-0.5, 4.0)
JAW_GLIDE_RANGE = (-0.5, 0.5)

#: The six DOFs per finite-element node, in the engine's order: translations along x, y,
#: z (``u v w``) and rotations about them (``rx ry rz``, θx θy θz in docs/fe.md).
DOF_NAMES = ("u", "v", "w", "rx", "ry", "rz")
#: The translations only (what viseme targets prescribe).
TRANSLATION_DOF_NAMES = DOF_NAMES[:3]

#: Render quality presets (``lipc compile --quality``): how edges are anti-aliased
#: (docs/render.md "Quality"); :mod:`lipscript.render.quality` says what each one draws.
RENDER_QUALITIES = ("draft", "normal", "best")
DEFAULT_RENDER_QUALITY = "normal"

#: The layouts a frame can travel in from the renderer to an ffmpeg sink
#: (:meth:`lipscript.render.Renderer.use_pixel_format`, :class:`lipscript.video.FfmpegSink`).
PIXEL_FORMATS = ("rgb24", "yuv420p")

#: Frame sides, pixels, for every renderer, sink, ``@size`` and ``--size``; the size of a
#: script without ``@size``.
MIN_SIDE = 2
MAX_SIDE = 8192
DEFAULT_SIZE = (640, 480)

#: The background of a render without ``--background``.
DEFAULT_BACKGROUND = "#2b2d33"

#: The fastest fixed frame rate (``@fps``, ``--fps``).
MAX_FPS = 1000
#: The longest number text read (a frame rate, a rate, a size, a duration), characters:
#: a longer one is a mistake, and Fraction() or int() of it is slow or a ValueError.
MAX_NUMBER_TEXT = 24

#: Quoted words: the duration model's phone durations are rounded to this grid (s), the
#: phoneme table's, so that a script of words plans at its exact period (at most 100 fps).
WORD_TIME_STEP = Fraction(1, 100)
#: ``@rate`` / ``lipc text --rate``: a factor on the speaking rate (1.2 is 20 % faster), or
#: words per minute.
MIN_RATE, MAX_RATE = Fraction(1, 4), Fraction(4)
MIN_WPM, MAX_WPM = 40, 600

#: Encoder quality (CRF, ``--crf``; not the render ``--quality`` preset) per ffmpeg output
#: suffix: (best, worst, default).
CRF_RANGES = {".mp4": (0, 51, 17), ".webm": (0, 63, 32)}
QUALITY_RANGES = CRF_RANGES  # the older name

#: Output formats of ``lipc batch`` (a manifest's ``format``, ``--format``) and the suffix
#: each gives its outputs (``png``: a folder of numbered PNGs, no suffix).
BATCH_FORMATS = {"mp4": ".mp4", "webm": ".webm", "gif": ".gif", "png": ""}
#: The format of a batch job whose row and command line name none.
DEFAULT_BATCH_FORMAT = "mp4"
#: How often a batch job is run again after an unexpected error or its worker's death.
DEFAULT_BATCH_RETRIES = 2
#: The most retries ``--retries`` allows, and the most local workers ``--jobs`` starts.
MAX_BATCH_RETRIES = 20
MAX_BATCH_JOBS = 256
#: Seconds ``lipc batch --scheduler`` waits to reach the scheduler and for a first worker.
SCHEDULER_TIMEOUT_S = 30
#: Seconds between rewrites of ``OUTDIR/batch.json`` while a batch runs (and at its end).
BATCH_RECORD_INTERVAL_S = 2.0

_SIZE_TEXT = re.compile(r"^\s*([0-9]{1,9})\s*[xX]\s*([0-9]{1,9})\s*$")


def size_in_bounds(width: int, height: int) -> bool:
    """Whether a frame of ``width`` x ``height`` pixels is allowed."""
    return MIN_SIDE <= width <= MAX_SIDE and MIN_SIDE <= height <= MAX_SIDE


def check_size(size) -> tuple:
    """(width, height) ints within :data:`MIN_SIDE`..:data:`MAX_SIDE`; RenderError otherwise."""
    try:
        width, height = (int(s) for s in size)
    except (TypeError, ValueError):
        raise RenderError(f"frame size {size!r} must be two integers (width, height)") from None
    if not size_in_bounds(width, height):
        raise RenderError(f"frame size {width}x{height} must be between {MIN_SIDE}x{MIN_SIDE} "
                          f"and {MAX_SIDE}x{MAX_SIDE} pixels")
    return width, height


def check_view(view) -> str:
    """``view`` if it is one of :data:`VIEWS`; RenderError otherwise."""
    if view not in VIEWS:
        raise RenderError(f"unknown view {view!r}: choose one of {', '.join(VIEWS)}")
    return view


def parse_size(text) -> tuple:
    """(width, height) from ``"WxH"`` text such as ``"640x480"``, checked by :func:`check_size`."""
    match = _SIZE_TEXT.match(str(text))
    if not match:
        raise RenderError(f"frame size {text!r} is not of the form WxH (e.g. 640x480)")
    return check_size((int(match.group(1)), int(match.group(2))))


def parse_color(color, what: str = "background") -> tuple:
    """An (r, g, b) float tuple in [0, 1] from ``"#rrggbb"`` or three floats in [0, 1]."""
    if isinstance(color, str):
        text = color.strip()
        digits = text[1:] if text.startswith("#") else text
        if len(digits) == 6:
            try:
                return tuple(int(digits[i:i + 2], 16) / 255.0 for i in (0, 2, 4))
            except ValueError:
                pass
        raise RenderError(f"{what} colour {color!r} is not of the form #rrggbb (e.g. #202020)")
    try:
        values = tuple(float(c) for c in color)
    except (TypeError, ValueError):
        values = ()
    if len(values) != 3 or not all(0.0 <= c <= 1.0 for c in values):
        raise RenderError(f"{what} colour {color!r} must be '#rrggbb' or three floats in [0, 1]")
    return values


def check_fps(fps) -> Fraction:
    """The one reader of a fixed frame rate (``--fps``, ``@fps``, a manifest's ``fps``,
    ``fps=`` in Python, a sink's rate): an int, Fraction, float or text (``"29.97"``,
    ``"25/2"``) as an exact Fraction above 0 and at most :data:`MAX_FPS`; LipscriptError
    otherwise.

    Text is read exactly (``"29.97"`` is 2997/100). A float is read as the simplest
    fraction within 1e-9 of it, so that ``100 / 3`` is 100/3 and ``29.97`` is 2997/100
    (its decimal text would make 100/3 a fraction of 10**15)."""
    if isinstance(fps, str) and (len(fps.strip()) > MAX_NUMBER_TEXT
                                 or re.search(r"[eE][-+]?0*[0-9]{3}", fps)):
        # Before Fraction(): '1e200000000' would be computed (minutes, gigabytes) and
        # 5,000 digits are a ValueError; no frame rate needs more than 24 characters.
        shown = fps if len(fps) <= MAX_NUMBER_TEXT else fps[:12] + "..."
        raise LipscriptError(f"invalid frame rate '{shown}': at most {MAX_NUMBER_TEXT} "
                             "characters and no exponent over 99 (e.g. 30 or 29.97)")
    try:
        if isinstance(fps, bool):
            raise TypeError
        if isinstance(fps, float):
            rate = Fraction(fps).limit_denominator(1_000_000)
            if abs(float(rate) - fps) > 1e-9 * abs(fps):
                rate = Fraction(fps)
        else:
            rate = Fraction(fps.strip() if isinstance(fps, str) else fps)
    except (ValueError, TypeError, ZeroDivisionError, OverflowError):
        raise LipscriptError(f"invalid frame rate {fps!r}: a number is needed") from None
    if not 0 < rate <= MAX_FPS:
        raise LipscriptError(f"invalid frame rate {fps}: it must be above 0 and at most "
                             f"{MAX_FPS} frames per second")
    return rate


_RATE_TEXT = re.compile(r"^\s*(?P<number>[0-9]+(?:\.[0-9]+)?|\.[0-9]+)\s*(?P<wpm>wpm)?\s*$",
                        re.IGNORECASE)


def parse_rate(text):
    """A speaking rate: ``"1.2"`` -> Fraction(6, 5) (a factor), ``"160wpm"`` -> (160, "wpm");
    LipscriptError outside :data:`MIN_RATE`..:data:`MAX_RATE` or
    :data:`MIN_WPM`..:data:`MAX_WPM`."""
    if len(str(text)) > MAX_NUMBER_TEXT:
        raise LipscriptError(f"invalid rate '{str(text)[:12]}...': at most {MAX_NUMBER_TEXT} "
                             "characters (a factor, 1.2, or words per minute, 160wpm)")
    match = _RATE_TEXT.match(str(text))
    if not match:
        raise LipscriptError(f"invalid rate '{text}': a factor (1.2) or words per minute "
                             "(160wpm) is needed")
    value = Fraction(match.group("number"))
    if match.group("wpm"):
        if not MIN_WPM <= value <= MAX_WPM:
            raise LipscriptError(f"invalid rate '{text}': from {MIN_WPM} to {MAX_WPM} words "
                                 "per minute")
        return (value, "wpm")
    if not MIN_RATE <= value <= MAX_RATE:
        raise LipscriptError(f"invalid rate '{text}': a factor from {float(MIN_RATE):g} "
                             f"to {float(MAX_RATE):g} (1 is the model's own rate)")
    return value


def check_quality(quality, suffix: str | None = None) -> int:
    """A CRF for ``suffix`` (``.mp4``/``.webm``; None: any of them); LipscriptError otherwise.
    (The encoder's quality; :func:`check_crf` is the same check by its clearer name.)"""
    ranges = ({suffix.lower(): QUALITY_RANGES[suffix.lower()]}
              if suffix and suffix.lower() in QUALITY_RANGES else QUALITY_RANGES)
    low = min(r[0] for r in ranges.values())
    high = max(r[1] for r in ranges.values())
    try:
        if isinstance(quality, bool):
            raise ValueError
        value = int(str(quality).strip()) if isinstance(quality, str) else quality
        if not isinstance(value, int) and not (hasattr(value, "__index__")):
            raise ValueError
        value = int(value)
    except (TypeError, ValueError):
        value = None
    if value is None or not low <= value <= high:
        where = "" if len(ranges) != 1 else f" for {next(iter(ranges))}"
        raise LipscriptError(f"quality {quality!r} must be a whole CRF value from {low} (best) "
                             f"to {high}{where}")
    return value


check_crf = check_quality


#: Speech (``lipc say``): espeak-ng's speaking rates in words per minute (its
#: espeakRATE_MINIMUM, _MAXIMUM and _NORMAL), and the voice (American English, as the
#: dictionary and the IPA table are).
SPEECH_MIN_WPM, SPEECH_MAX_WPM, SPEECH_DEFAULT_WPM = 80, 450, 175
SPEECH_DEFAULT_VOICE = "en-us"
#: The frame rate of a script made by ``lipc say``, ``align`` or ``sync`` unless one is
#: given (exact phone times would make the common-divisor period absurdly fine).
SPEECH_DEFAULT_FPS = 30
#: The rest before and after the speech of a generated script (lipc say, sync, text and
#: batch text rows), s: longer than any phone's reach (visemes/coarticulation.yaml), so its
#: video's first and last frames are the rest pose.
SPEECH_REST = 0.3


def parse_wpm(text) -> int:
    """A speaking rate in whole words per minute (``lipc say --rate``)."""
    try:
        if len(str(text)) > MAX_NUMBER_TEXT:
            raise ValueError
        value = int(str(text).strip().removesuffix("wpm"))
    except ValueError:
        shown = text if len(str(text)) <= MAX_NUMBER_TEXT else str(text)[:12] + "..."
        raise LipscriptError(f"invalid rate '{shown}': whole words per minute, e.g. 160"
                             ) from None
    if not SPEECH_MIN_WPM <= value <= SPEECH_MAX_WPM:
        raise LipscriptError(f"invalid rate '{text}': from {SPEECH_MIN_WPM} to "
                             f"{SPEECH_MAX_WPM} words per minute")
    return value
