"""Frames drawn in two processes: a second renderer in a child process of its own.

moderngl holds the GIL during a GL call, and llvmpipe's every wait drains its queue, so one
process draws one frame at a time whatever its threads (docs/render.md "Frames in flight").
:class:`TwoProcessRenderer` keeps a :class:`~lipscript.render.Renderer` in this process and
another in a child (``python -m lipscript.render.worker``, its own GL context), hands each
frame's weight and rigid rows to whichever is free, and yields the frames in order.
Both renderers are the same code on the same face, basis and settings, so a frame is the
same pixels whichever drew it (``tests/test_render_worker.py`` compares them bit for bit).

The child is started early (:func:`start_worker`: its imports and GL driver load while this
process plans and poses the script), is told the face and settings (``setup``) and the pose
columns (``basis``) and then takes rows (``frame``) and sends back each frame's bytes. It
ignores Ctrl-C (the parent stops it), dies with its parent (``PR_SET_PDEATHSIG``) and with
its socket's end, and never prints: an error there is a message to the parent, which then
draws the child's frames itself (a frame that cannot be drawn fails here with its own
error). The protocol is :mod:`multiprocessing.connection`'s pickled messages over a socket
pair; a frame travels as its raw bytes.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from collections import deque

import numpy as np

from ..atomic import uninterrupted

#: Environment variable: ``1`` draws every frame in this process, ``2`` uses the child
#: whatever the length; unset, the child is used on a machine with :data:`MIN_CORES` or
#: more cores for work of :data:`MIN_SECONDS` or more.
PROCESSES_VARIABLE = "LIPSCRIPT_RENDER_PROCESSES"

#: The single-process drawing time (estimated, s) below which a compile draws in one
#: process: the child's start-up (about two seconds of CPU: imports, the scene, the pose
#: columns, on the core the parent's own start-up leaves idle) pays only over longer work.
MIN_SECONDS = 4.0

#: The cores a machine needs before a compile draws in two processes by itself. On two
#: idle cores the child bought nothing (640x480, four interleaved pairs: 12.3 s of wall
#: either way for 10 s of video, with 10-20 % more CPU: llvmpipe's threads and the encoder
#: already fill both cores); with more cores one process leaves them idle behind its
#: calling thread.
MIN_CORES = 4


def estimated_seconds(frame_count: int, size) -> float:
    """Seconds one process spends drawing ``frame_count`` frames of ``size`` (width,
    height) at ``normal`` on llvmpipe: about 8 ms a frame of triangles and 40 ms per
    640x480 of pixels (docs/render.md "Where a frame's CPU goes")."""
    width, height = size
    return frame_count * (0.008 + 0.040 * width * height / (640 * 480))


#: Rows the child holds at most (being drawn and queued), and frames waiting in order.
_AHEAD = 2
_MAX_PENDING = 6

#: llvmpipe's rasteriser threads in the child (``LP_NUM_THREADS``): the two processes
#: already fill two cores, and threads of its own only add hand-offs.
CHILD_RASTER_THREADS = "0"


def processes_wanted(frame_count, size) -> int:
    """1 or 2: how many processes draw ``frame_count`` frames of ``size``
    (:data:`PROCESSES_VARIABLE`, else two on :data:`MIN_CORES` or more cores when one would take
    :data:`MIN_SECONDS` or more, :func:`estimated_seconds`). ``frame_count`` may be a
    function that counts them (a plan of the script), called only where the cores allow
    two processes."""
    chosen = os.environ.get(PROCESSES_VARIABLE, "").strip()
    if chosen in ("1", "2"):
        return int(chosen)
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    if cores < MIN_CORES or os.name != "posix":
        return 1
    frames = frame_count() if callable(frame_count) else frame_count
    return 2 if estimated_seconds(frames, size) >= MIN_SECONDS else 1


class Worker:
    """The child process and its end of the socket pair."""

    def __init__(self):
        from multiprocessing.connection import Connection

        ours, theirs = socket.socketpair()
        env = dict(os.environ, LP_NUM_THREADS=CHILD_RASTER_THREADS)
        env.pop(PROCESSES_VARIABLE, None)
        try:
            # A signal waits until the child is running: one interrupted while it is being
            # spawned would outlive the clean-up.
            with uninterrupted():
                self._process = subprocess.Popen(
                    [sys.executable, "-m", "lipscript.render.worker", str(theirs.fileno())],
                    pass_fds=(theirs.fileno(),), stdin=subprocess.DEVNULL,
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        finally:
            theirs.close()
        self._socket = ours
        self._connection = Connection(os.dup(ours.fileno()))
        ours.close()
        self.ready = False
        self.alive = True
        self.outstanding = 0
        self._setup = None  # the thread sending the set-up messages

    def send_setup(self, messages: list) -> None:
        """Send the set-up messages (face, settings, pose columns: megabytes, pickled) from
        a thread of their own: the child reads them only once its imports are done, and
        this process draws meanwhile. No frame is sent before the child's ``ready``, which
        comes after it has read them all."""
        import threading

        def send():
            for message in messages:
                if not self.send(message):
                    return

        self._setup = threading.Thread(target=send, name="lipscript-worker-setup", daemon=True)
        self._setup.start()

    def send(self, message) -> bool:
        """Send a message; False (and the worker stopped) when the child is gone."""
        if not self.alive:
            return False
        try:
            self._connection.send(message)
            return True
        except Exception:  # gone, or a face that cannot be pickled: drawn here alone
            self.stop()
            return False

    def check_ready(self) -> bool:
        """Whether the child has its pose columns (reads its ``ready`` without waiting)."""
        if self.alive and not self.ready:
            try:
                if self._connection.poll():
                    self.ready = self._connection.recv_bytes() == b"R"
                    if not self.ready:  # its error: this process draws instead
                        self.stop()
            except (OSError, EOFError):
                self.stop()
        return self.alive and self.ready

    def has_frame(self) -> bool:
        try:
            return self.alive and self._connection.poll()
        except (OSError, EOFError):
            return False

    def receive(self) -> bytes | None:
        """The next frame's bytes (waits), or None when the child failed (then stopped)."""
        if not self.alive:
            return None
        try:
            data = self._connection.recv_bytes()
        except (OSError, EOFError):
            self.stop()
            return None
        if data[:1] == b"E":  # an error message instead of a frame
            self.stop()
            return None
        self.outstanding -= 1
        return memoryview(data)[1:]

    def stop(self) -> None:
        """End the child and reap it (idempotent)."""
        if self._process is None:
            return
        self.alive = False
        try:
            self._connection.close()
        except OSError:
            pass
        process, self._process = self._process, None
        try:
            process.wait(timeout=2)  # its socket closed: it leaves at once
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        except BaseException:
            process.kill()
            process.wait()
            raise


def start_worker(frame_count, size) -> Worker | None:
    """A child renderer process when :func:`processes_wanted` says two, else None (also
    when it cannot be started: this process then draws every frame)."""
    if processes_wanted(frame_count, size) < 2:
        return None
    try:
        return Worker()
    except OSError:
        return None


class TwoProcessRenderer:
    """A :class:`~lipscript.render.Renderer` here and another in ``worker``'s child: the
    interface :func:`lipscript.compiler.render` uses (``use_basis``,
    ``render_weights``, ``render_weights_sequence``). ``face_spec`` is what the child
    resolves the face from (as :func:`lipscript.compiler.resolve_face` does: None for the
    default face, a mesh path, or the Face itself, pickled)."""

    renders_rigid = True

    def __init__(self, face, face_spec, worker: Worker, size, view, background, quality):
        from .renderer import Renderer

        self._local = Renderer(face, size=size, view=view, background=background,
                               quality=quality)
        self.size = self._local.size
        self._worker = worker
        #: Frames the child drew so far (for checks and benchmarks).
        self.child_frames = 0
        self._setup = [("setup", face_spec, self.size, view, background, quality)]

    def __getattr__(self, name):
        if name == "_local":
            raise AttributeError(name)
        return getattr(self._local, name)  # the rest of the Renderer's interface

    def use_basis(self, basis) -> None:
        self._local.use_basis(basis)
        if self._setup is not None:  # the child's set-up, sent once it has the columns
            self._worker.send_setup([*self._setup, ("basis", basis)])
            self._setup = None
        else:
            self._worker.send(("basis", basis))

    def use_pixel_format(self, pixel_format: str) -> None:
        """Frames from now on in ``pixel_format`` (:meth:`Renderer.use_pixel_format`), in
        both processes."""
        self._local.use_pixel_format(pixel_format)
        if self._setup is not None:
            self._setup.append(("format", pixel_format))
        else:
            self._worker.send(("format", pixel_format))

    def render_weights(self, weights, timings=None, rigid=None) -> np.ndarray:
        return self._local.render_weights(weights, timings=timings, rigid=rigid)

    def render_weights_sequence(self, weights, rigid=None):
        """Frames of the rows, in order: each row goes to the child when it is ready and
        holds fewer than :data:`_AHEAD` rows, else it is drawn here; a frame of the child's
        is waited for only when nothing else can be drawn meanwhile."""
        rows = zip(weights, rigid) if rigid is not None else ((w, None) for w in weights)
        pending = deque()  # [image or None (the child's), row, turn], in frame order
        worker = self._worker
        for row, turn in rows:
            if worker.check_ready() and worker.outstanding < _AHEAD and worker.send(
                    ("frame", np.asarray(row, dtype=float), turn)):
                worker.outstanding += 1
                pending.append([None, row, turn])
            else:
                pending.append([self._local.render_weights(row, rigid=turn), row, turn])
            while pending and (pending[0][0] is not None or len(pending) >= _MAX_PENDING
                               or worker.has_frame() or not worker.alive):
                yield self._finished(pending.popleft())
        while pending:
            yield self._finished(pending.popleft())

    def _finished(self, item) -> np.ndarray:
        image, row, turn = item
        if image is not None:
            return image
        data = self._worker.receive()
        if data is None:  # the child failed: draw its frame here
            return self._local.render_weights(row, rigid=turn)
        self.child_frames += 1
        return np.frombuffer(data, dtype=np.uint8).reshape(self._local.frame_shape)

    def release(self) -> None:
        self._worker.stop()
        self._local.release()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.release()


# -- the child ---------------------------------------------------------------------------


def _die_with_parent() -> None:
    """Linux: SIGKILL this process when its parent dies (nothing to clean up here)."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass  # the socket's end stops it too


def _face_of(spec):
    """The face the parent compiles (as :func:`lipscript.compiler.resolve_face` finds it
    from the settings' face): the Face itself, a mesh path, or None for the default face
    (read from the cache folder the parent has just filled)."""
    from ..face.model import Face

    if isinstance(spec, Face):
        return spec
    if spec is None:
        from ..face_cache import default_face

        return default_face()
    from ..face import load_face

    return load_face(spec)


def _serve(connection) -> None:
    """The child's loop: ``setup``, ``basis``, then ``frame`` rows until the socket ends."""
    renderer = None
    try:
        while True:
            try:
                message = connection.recv()
            except (EOFError, OSError):
                return
            kind = message[0]
            if kind == "setup":
                from .renderer import Renderer

                _, face_spec, size, view, background, quality = message
                renderer = Renderer(_face_of(face_spec), size=size, view=view,
                                    background=background, quality=quality)
            elif kind == "format":
                renderer.use_pixel_format(message[1])
            elif kind == "basis":
                renderer.use_basis(message[1])
                connection.send_bytes(b"R")
            elif kind == "frame":
                _, row, turn = message
                image = renderer.render_weights(row, rigid=turn)
                connection.send_bytes(b"F" + image.tobytes())
    except Exception as error:  # told to the parent, which draws the frames itself
        try:
            connection.send_bytes(b"E" + str(error).encode())
        except OSError:
            pass
    finally:
        if renderer is not None:
            renderer.release()


def main(argv=None) -> int:
    from multiprocessing.connection import Connection

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the parent, which stops us
    _die_with_parent()
    argv = sys.argv[1:] if argv is None else argv
    connection = Connection(int(argv[0]))
    # The driver and the renderer's modules load while the parent plans the script.
    from .context import create_context
    from . import renderer  # noqa: F401

    try:
        create_context().release()
    except Exception:
        pass  # the setup reports it
    _serve(connection)
    return 0


if __name__ == "__main__":
    sys.exit(main())
