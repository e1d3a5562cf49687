"""Headless OpenGL contexts (EGL) with errors a user can act on.

Rendering runs without a display: moderngl creates a standalone context through EGL, which
Mesa provides (llvmpipe renders on the CPU where no GPU is present). When that fails the
user gets a :class:`~lipscript.errors.RenderError` saying what is missing and how to install
it, never a traceback.
"""

from __future__ import annotations

import threading

import moderngl

from ..errors import RenderError

#: OpenGL core version the shaders need (``#version 330``).
REQUIRED_GL_VERSION = 330

INSTALL_HINT = (
    "lipscript renders headless through EGL and needs an OpenGL 3.3 driver. "
    "On Debian/Ubuntu install Mesa's EGL and GL drivers with "
    "'apt-get install libegl1 libgl1-mesa-dri libegl-mesa0' "
    "(on Fedora: 'dnf install mesa-libEGL mesa-dri-drivers'); "
    "run 'lipc doctor' to check"
)


def create_context() -> moderngl.Context:
    """A standalone moderngl context on the EGL backend.

    Raises
    ------
    RenderError
        When EGL or a GL 3.3 driver is missing, with installation advice.
    """
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=REQUIRED_GL_VERSION)
    except Exception as error:  # moderngl raises plain Exception subclasses from C
        raise RenderError(
            f"cannot create an OpenGL context: {_first_line(error)}. {INSTALL_HINT}"
        ) from error
    return ctx


def load_driver_in_background() -> threading.Thread:
    """Start loading the GL driver (EGL, Mesa, LLVM: about 0.1 s the first time in a
    process) on a thread of its own, so that it overlaps work before the first renderer;
    ``join()`` it before creating one. A failure is ignored here: creating the renderer
    reports it. The thread is not a daemon: a process that stops early (an error in the
    script) waits for it rather than exiting in the middle of the driver's set-up."""

    def load():
        try:
            ctx = create_context()
            thread.renderer = ctx.info.get("GL_RENDERER", "")
            ctx.release()
        except Exception:  # reported, with its fix, when the renderer is created
            pass

    thread = threading.Thread(target=load, name="lipscript-gl-load")
    #: ``GL_RENDERER`` once loaded ("" if no context could be made).
    thread.renderer = ""
    thread.start()
    return thread


#: Drivers that rasterise on the CPU (``GL_RENDERER`` contains one of these).
SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast", "lavapipe")


def is_software(renderer: str) -> bool:
    """Whether the ``GL_RENDERER`` string names a CPU rasteriser (Mesa's llvmpipe...)."""
    return not renderer or any(name in renderer.lower() for name in SOFTWARE_RENDERERS)


def gl_info(ctx: moderngl.Context) -> dict:
    """The context's ``GL_VENDOR``, ``GL_RENDERER`` and ``GL_VERSION`` strings."""
    return {key: ctx.info[key] for key in ("GL_VENDOR", "GL_RENDERER", "GL_VERSION")}


def probe_gl() -> dict:
    """Create a context, report :func:`gl_info` and the multisampling limit, release it."""
    ctx = create_context()
    try:
        info = gl_info(ctx)
        info["GL_MAX_SAMPLES"] = int(ctx.max_samples)
        return info
    finally:
        ctx.release()


def _first_line(error: BaseException) -> str:
    text = str(error).strip() or type(error).__name__
    return text.splitlines()[0].rstrip(".")
