"""lipscript: compile phoneme scripts into video of a talking finite-element face.

The public API (see docs/ and the README):

- :func:`parse` (text -> Script), :func:`plan` (Script -> Timeline),
- :func:`compile_file` (a ``.lips`` file -> a video, a GIF or a folder of PNGs),
  :func:`compile_script` (a Script -> the same, or into an injected sink), both taking
  their options as keyword arguments or as one :class:`Settings` (``settings=``),
- :mod:`lipscript.fe` (the shell finite-element engine), :mod:`lipscript.face` (faces).

Imports are lazy so that ``lipc check`` does not pay for the renderer or the FE engine.
The module imports nothing at all (not even ``__future__``): the console script imports it
before :mod:`lipscript.entry` can catch a Ctrl-C, so it must run in no time.
"""

__version__ = "0.1.0"

_LAZY = {
    "parse": ("lipscript.language", "parse"),
    "plan": ("lipscript.timeline", "plan"),
    "compile_file": ("lipscript.compiler", "compile_file"),
    "compile_script": ("lipscript.compiler", "compile_script"),
    "Settings": ("lipscript.settings", "Settings"),
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        import importlib

        module_name, attribute = _LAZY[name]
        return getattr(importlib.import_module(module_name), attribute)
    raise AttributeError(f"module 'lipscript' has no attribute {name!r}")
