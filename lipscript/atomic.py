"""Atomic writes, the one implementation: a hidden temporary name beside the target, then
a rename.

Every file or folder lipscript writes (videos, GIFs, PNGs, PNG folders, face meshes and
sidecars, golden images, solve-cache entries) goes through :func:`atomic_path` or
:func:`atomic_folder`. The temporary is ``.<name>.<random>.partial<suffix>`` in the
target's folder, so a rename puts it in place in one step; on any exception
(KeyboardInterrupt and the CLI's termination signals included) it is removed and the
target is left as it was. Failures have one wording, naming the target::

    <target>: error: cannot write: <reason>

Importing this module loads nothing but the standard library and :mod:`lipscript.errors`.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from .errors import LipscriptError

#: What every temporary name ends in (before the suffix).
PARTIAL = ".partial"

_uninterrupted_depth = 0
_pending_interrupt: BaseException | None = None


@contextlib.contextmanager
def uninterrupted():
    """A block that a signal's exception (see :func:`interrupt`) does not cut in half: it is
    raised when the block ends. For steps whose half-done state cannot be undone, such as
    starting ffmpeg (a child process, interrupted while it is being spawned, would outlive
    the clean-up and write the output file after it)."""
    global _uninterrupted_depth, _pending_interrupt
    _uninterrupted_depth += 1
    try:
        yield
    finally:
        _uninterrupted_depth -= 1
        if _uninterrupted_depth == 0 and _pending_interrupt is not None:
            pending, _pending_interrupt = _pending_interrupt, None
            raise pending


def interrupt(exception: BaseException) -> None:
    """Raise ``exception`` (KeyboardInterrupt, the command line's termination) now, or at
    the end of the current :func:`uninterrupted` block. Called by signal handlers."""
    global _pending_interrupt
    if _uninterrupted_depth:
        if _pending_interrupt is None:
            _pending_interrupt = exception
        return
    raise exception


#: How long a killed child may take to be gone, s (SIGKILL: at once, unless the kernel is
#: busy with its I/O).
_REAP_TIMEOUT_S = 30


def reap(process) -> None:
    """Kill ``process`` (a :class:`subprocess.Popen`) unless it has ended, and wait for it,
    a signal's exception held back meanwhile: a killed child that is not waited for stays
    a zombie as long as its parent lives (``subprocess.run`` and imageio-ffmpeg kill their
    child on Ctrl-C without waiting)."""
    import subprocess

    if process is None:
        return
    with uninterrupted():
        if process.poll() is None:
            try:
                process.kill()
            except OSError:  # it ended meanwhile
                pass
        try:
            process.wait(timeout=_REAP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            pass


def current_umask() -> int:
    """The process's file-creation mask."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_error(target, reason, error=LipscriptError) -> LipscriptError:
    """The one message for a failed write: ``<target>: error: cannot write: <reason>``.

    ``reason`` is an OSError (its strerror is used) or text.
    """
    if isinstance(reason, OSError):
        reason = reason.strerror or str(reason)
    return error(f"{target}: error: cannot write: {reason}")


def is_input(target, item) -> bool:
    """Whether writing ``target`` would write over the input ``item``: the same file (by
    resolved path, or by device and inode for a hard link or a second name), or ``target``
    a folder that holds it (a PNG folder output replaces the whole folder)."""
    target, item = Path(target), Path(item)
    resolved, item_resolved = target.resolve(), item.resolve()
    if resolved == item_resolved or resolved in item_resolved.parents:
        return True
    try:
        return os.path.samefile(target, item)
    except OSError:   # one of them does not exist (yet): not the same file
        return False


def refuse_input(target, inputs, error=LipscriptError) -> None:
    """The one input-protection rule of every command that writes: ``target`` (an output)
    must not be any of ``inputs`` (the files the command reads: the script, its
    ``@audio``, ``@lexicon`` and ``@face`` files, ``--lexicon``, ``--text-file``, an
    imported file; None entries are skipped). Raises ``error``: ``<target>: error: refusing
    to overwrite the input <input>; ...``; call it before any work is done."""
    if target is None or str(target) == "-":
        return
    for item in inputs:
        if item is not None and str(item) != "-" and is_input(target, item):
            raise error(f"{target}: error: refusing to overwrite the input {Path(item).resolve()}; "
                        "write to another name")


def check_output_folder(target, error=LipscriptError) -> None:
    """Raise ``error`` (``<target>: error: cannot write: folder ... does not exist``) when
    the folder ``target`` would be written in is missing: called before any work, so that a
    mistyped output folder is said at once, not after a minute of solving."""
    if target is not None and str(target) != "-":
        _folder_of(Path(target), error)


def _folder_of(target: Path, error) -> Path:
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise write_error(target, f"folder {directory} does not exist", error)
    return directory


@contextlib.contextmanager
def atomic_path(target, suffix: str = "", error=LipscriptError):
    """Yield a temporary file path beside ``target``; rename it onto ``target`` on success.

    ``suffix`` ends the temporary name (tools like ffmpeg choose formats by it). ``error``
    is the :class:`LipscriptError` subclass raised when the temporary cannot be made or
    renamed; an exception inside the block passes through unchanged. The output gets the usual permissions (0o666 less the umask),
    not mkstemp's private ones.
    """
    target = Path(target)
    directory = _folder_of(target, error)
    try:
        handle, temporary = tempfile.mkstemp(prefix=f".{target.name}.",
                                             suffix=f"{PARTIAL}{suffix}", dir=directory)
    except OSError as failure:
        raise write_error(target, failure, error) from None
    try:  # from the moment the file exists: a signal here must not leak it either
        os.close(handle)
        temporary = Path(temporary)
        yield temporary
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    try:
        os.chmod(temporary, 0o666 & ~current_umask())
        os.replace(temporary, target)
    except OSError as failure:
        temporary.unlink(missing_ok=True)
        raise write_error(target, failure, error) from None


def write_atomically(target, data: bytes, error=LipscriptError) -> Path:
    """Write ``data`` to ``target`` through :func:`atomic_path`; returns the path."""
    with atomic_path(target, error=error) as temporary:
        try:
            temporary.write_bytes(data)
        except OSError as failure:
            raise write_error(target, failure, error) from None
    return Path(target)


@contextlib.contextmanager
def atomic_folder(target, error=LipscriptError):
    """Yield a temporary folder beside ``target``; swap it in for ``target`` on success.

    An existing ``target`` folder is moved aside to ``.<name>.<random>.old`` first and
    deleted after the swap (callers decide whether it may be replaced). On an exception the
    temporary folder is deleted and ``target`` is untouched.
    """
    target = Path(target)
    directory = _folder_of(target, error)
    try:
        temporary = tempfile.mkdtemp(prefix=f".{target.name}.", suffix=PARTIAL, dir=directory)
    except OSError as failure:
        raise write_error(target, failure, error) from None
    try:
        temporary = Path(temporary)
        yield temporary
    except BaseException:
        shutil.rmtree(temporary, ignore_errors=True)
        raise
    try:
        os.chmod(temporary, 0o777 & ~current_umask())  # mkdtemp makes it private
        old = None
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old",
                                        dir=directory))
            os.replace(target, old / target.name)
        try:
            os.replace(temporary, target)
        except OSError:
            if old is not None:  # put the previous folder back
                os.replace(old / target.name, target)
                old.rmdir()
            raise
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except OSError as failure:
        shutil.rmtree(temporary, ignore_errors=True)
        raise write_error(target, failure, error) from None
