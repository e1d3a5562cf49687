"""The exceptions lipscript raises for problems in the user's input.

Every error a user can cause derives from :class:`LipscriptError`; its ``str()`` is the
complete message the command line prints (exit status 1). Anything else escaping to the
command line is a bug in lipscript.
"""

from __future__ import annotations


class LipscriptError(Exception):
    """A problem with the user's input, files or environment, with a user-facing message."""


class ScriptError(LipscriptError):
    """A ``.lips`` script has errors; ``diagnostics`` holds them in source order.

    ``diagnostics`` are the errors only; ``warnings`` are printed with them.
    ``script``, when the loader raises it, is the part of the script that did check (the
    tokens without errors), so that the planner can add its own errors in the same run
    (:func:`lipscript.timeline.with_stage_errors`); otherwise None.
    """

    def __init__(self, diagnostics, script=None, warnings=()):
        self.diagnostics = tuple(diagnostics)
        self.script = script
        #: Warnings found in the same run (shown with the errors, in source order).
        self.warnings = tuple(warnings)
        shown = sorted((*self.diagnostics, *self.warnings),
                       key=lambda d: (0, 0) if d.span is None else (d.span.line, d.span.column))
        super().__init__("\n".join(d.render() for d in shown))


class FaceError(LipscriptError):
    """A face mesh or its YAML sidecar is invalid (the message names the file and the key)."""


class VisemeError(LipscriptError):
    """A viseme file is invalid or its constraints cannot be met (names file, key, landmarks)."""


class SolverError(LipscriptError):
    """A finite-element system is singular or a deformation target is invalid."""


class RenderError(LipscriptError):
    """No OpenGL context could be created, or a frame could not be drawn or written."""
