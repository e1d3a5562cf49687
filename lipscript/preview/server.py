"""The preview's HTTP server: one script, one folder, one token.

Every request must carry the token the URL was printed with (``?token=`` or the
``X-Lipc-Token`` header), else 403; a file is served only from inside the script's folder
(the page's own files from the package), else 403. The server binds 127.0.0.1 unless told
otherwise. Endpoints (docs/preview.md):

``GET /``                    the page
``GET /static/NAME``         the page's scripts (three.js, the app)
``GET /api/version``         the current version: the last good one's curves and plan, and
                             the diagnostics of a broken edit after it (JSON)
``GET /api/face.glb?key=K``  the face's morph targets (a ``.glb``, sent once per key)
``GET /api/curves?number=N`` the good version N's curves (float32, laid out in its JSON)
``GET /api/cameras``         the renderer's camera of each view at the script's size
``GET /api/events``          Server-Sent Events: ``data: N`` for every new version N
``GET /files/PATH``          a file of the script's folder (the ``@audio``)
``POST /api/playhead``       the page's play head (a long script's edit is posed there first)
``POST /api/retime``         a phone's new duration written into the script
``POST /api/export``         ``lipc frame`` / ``lipc compile`` of the script, run as a child
"""

from __future__ import annotations

import hmac
import json
import mimetypes
import secrets
import subprocess
import sys
import threading
import time
from http import HTTPStatus
from http.cookies import CookieError, SimpleCookie
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import parse_qs, unquote, urlsplit

from ..errors import LipscriptError
from .build import Version, camera_matrices, diagnostics_text, draw_blocks, glb_key, good_payload
from .watch import Watcher, script_inputs

#: The package's static files (the page).
STATIC = Path(__file__).resolve().parent / "static"
#: Loopback hosts: no warning.
LOOPBACK = ("127.0.0.1", "localhost", "::1")
#: Seconds between two keep-alive comments on an idle event stream.
HEARTBEAT_SECONDS = 10.0
#: The longest request body read (a retime or export request is a few numbers).
MAX_BODY = 64 * 1024


class Preview:
    """The state of one previewed script: its versions, the face's targets, the watcher.

    ``path`` the script; ``overrides`` the command line's settings (``view``, ``size``...).
    Thread-safe: the watcher's thread rebuilds, the request threads read."""

    def __init__(self, path, overrides: dict | None = None):
        self.path = Path(path).resolve()
        self.folder = self.path.parent
        self.overrides = dict(overrides or {})
        self.token = secrets.token_urlsafe(18)
        self._lock = threading.Condition()
        self._number = 0
        self._good: Version | None = None
        self._broken: str | None = None
        self._glbs: dict = {}
        self._cameras: dict = {}
        self._kept = None  # (face, solved) of the default face, kept between versions
        self._children: list = []
        self._inputs = [self.path]
        #: The play head of the page (s), which it reports: a long script's edit is posed
        #: there first.
        self.playhead = 0.0
        self._lengths: dict = {}
        self.rebuild()
        self.watcher = Watcher(lambda: list(self._inputs), self.rebuild)

    # -- versions ------------------------------------------------------------------------

    def rebuild(self) -> None:
        """Read, plan and pose the script as it is on disk now: a new good version, or the
        diagnostics of a broken one (the last good version stays)."""
        from ..compiler import prepare, read_script, settings_of

        try:
            script = read_script(self.path)
            settings = settings_of(script, **self.overrides)
            kept = self._kept if settings.face is None else None
            if kept is not None:
                prepared = prepare(script, settings=settings.updated(face=kept[0]), solved=kept[1])
            else:
                prepared = prepare(script, settings=settings)
                if settings.face is None:
                    self._kept = (prepared.face, prepared.solved)
            audio_length = self._audio_length(settings)
            window = self._window(prepared)
            if window is not None:  # a long script: the play head's curves first
                self._publish(prepared, settings,
                              *good_payload(prepared, settings, audio_length, window))
            payload, names, curves = good_payload(prepared, settings, audio_length)
        except LipscriptError as error:
            with self._lock:
                self._number += 1
                self._broken = diagnostics_text(error)
                self._lock.notify_all()
            return
        self._publish(prepared, settings, payload, names, curves)

    def _window(self, prepared):
        """(a, b) s around the page's play head for a long script's first, quick version;
        None for a short script, or before any page has shown a version."""
        from .build import WINDOW, WINDOW_SAMPLES, page_times

        if self._good is None or len(page_times(prepared.motion)) <= WINDOW_SAMPLES:
            return None
        return (self.playhead - WINDOW[0], self.playhead + WINDOW[1])

    def _audio_length(self, settings):
        """The ``@audio``'s length (s), decoded once per (path, modification time, size)."""
        from .watch import stamp

        audio = settings.audio
        if audio is None or not Path(audio).is_file():
            return None
        key = (str(Path(audio).resolve()), stamp([audio]))
        if key not in self._lengths:
            from ..audio import audio_duration

            self._lengths = {key: round(audio_duration(audio), 6)}
        return self._lengths[key]

    def _publish(self, prepared, settings, payload, names, curves) -> None:
        key = glb_key(names)
        glb = self._glbs.get(key)
        if glb is None:
            from .build import face_targets

            glb = face_targets(prepared.face, prepared.motion)[1]
        size = tuple(settings.size)
        if size not in self._cameras:
            from ..render.scene import build_scene

            scene = build_scene(prepared.face)
            self._cameras[size] = (camera_matrices(prepared.face, size, scene), draw_blocks(scene))
        audio = settings.audio
        cameras, blocks = self._cameras[size]
        payload = {**payload, "glb": key, "cameras": cameras, "blocks": blocks,
                   "audio": self.file_url(audio) if audio else None}
        with self._lock:
            self._glbs[key] = glb
            self._number += 1
            payload["number"] = self._number
            # When it was ready (ms since the epoch, the page's Date.now() clock): the
            # tests split an edit's delay into the server's and the page's share.
            payload["published_ms"] = time.time() * 1000
            self._good = Version(self._number, True, payload, glb, audio, curves=curves)
            self._broken = None
            self._inputs = script_inputs(self.path, prepared.script)
            self._lock.notify_all()

    def file_url(self, path) -> str | None:
        """The URL path of a file of the script's folder, None outside it."""
        try:
            relative = Path(path).resolve().relative_to(self.folder)
        except ValueError:
            return None
        return "/files/" + relative.as_posix()

    def state(self) -> dict:
        """The JSON of ``/api/version``: ``number`` (the newest version), ``good`` (the last
        good version's payload, or None) and ``diagnostics`` (the newest version's, when it
        is broken)."""
        with self._lock:
            return {"number": self._number, "good": self._good.payload if self._good else None,
                    "diagnostics": self._broken}

    def curves(self, number: str) -> bytes | None:
        """The curves (float32) of the good version ``number`` while it is the last good one."""
        with self._lock:
            good = self._good
            return good.curves if good is not None and str(good.number) == number else None

    def glb(self, key: str) -> bytes | None:
        with self._lock:
            return self._glbs.get(key)

    def wait_for(self, seen: int, timeout: float) -> int:
        """The newest version number once it is past ``seen`` (or after ``timeout`` s)."""
        with self._lock:
            self._lock.wait_for(lambda: self._number > seen, timeout=timeout)
            return self._number

    # -- writes --------------------------------------------------------------------------

    def retime(self, request: dict) -> dict:
        """Write one phone's duration (``line``, ``column``, ``token``, ``seconds``) into
        the script, then rebuild at once (the watcher need not see it first)."""
        from .retime import retime_file

        try:
            line, column = int(request["line"]), int(request["column"])
            token, seconds = str(request["token"]), float(request["seconds"])
        except (KeyError, TypeError, ValueError):
            raise LipscriptError("a retime needs line, column, token and seconds") from None
        if not seconds > 0:
            raise LipscriptError("a phone's duration must be positive")
        retime_file(self.path, line, column, token, seconds)
        self.watcher.mark()
        self.rebuild()
        return self.state()

    def export(self, request: dict) -> dict:
        """``lipc frame`` (``kind`` ``still``, at ``time`` s, in ``view``) or ``lipc
        compile`` (``kind`` ``video``) of the script, written beside it; run as a child
        process so that its GL context and encoder are its own."""
        kind = request.get("kind")
        view = request.get("view") or "front"
        if view not in ("front", "side", "three-quarter"):
            raise LipscriptError(f"unknown view {view!r}")
        stem = self.path.stem
        if kind == "still":
            at = float(request.get("time", 0.0))
            output = self.folder / f"{stem}-{view}-{at:.3f}s.png"
            command = ["frame", str(self.path), "--at", f"{at:.6f}", "--view", view,
                       "-o", str(output)]
        elif kind == "video":
            output = self.folder / f"{stem}-{view}.mp4"
            command = ["compile", str(self.path), "--view", view, "--quiet", "-o", str(output)]
        else:
            raise LipscriptError("an export is of kind 'still' or 'video'")
        child = subprocess.Popen([sys.executable, "-m", "lipscript.cli", *command],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self._children.append(child)
        try:
            out, err = child.communicate()
        finally:
            self._children.remove(child)
        return {"ok": child.returncode == 0, "output": output.name if child.returncode == 0 else None,
                "message": (err or out).strip()}

    def start(self) -> "Preview":
        self.watcher.start()
        return self

    def stop(self) -> None:
        """Stop watching and end every export still running (nothing is left behind)."""
        self.watcher.stop()
        for child in list(self._children):
            child.terminate()
            try:
                child.wait(timeout=5)
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()
        with self._lock:
            self._number += 1  # wakes every event stream, which then sees the server closing
            self._lock.notify_all()


class Handler(BaseHTTPRequestHandler):
    """One request; ``server.preview`` is the :class:`Preview`."""

    server_version = "lipc-preview"
    protocol_version = "HTTP/1.1"

    def log_message(self, format, *args) -> None:  # quiet: the terminal shows the URL only
        pass

    @property
    def preview(self) -> Preview:
        return self.server.preview

    @property
    def _cookie(self) -> str:
        """The cookie that carries the token for the page's own module imports (a module's
        relative imports drop the query string); named by port, as cookies are per host."""
        return f"lipc_preview_{self.server.server_address[1]}"

    def _authorised(self, query: dict) -> bool:
        given = (query.get("token") or [self.headers.get("X-Lipc-Token", "")])[0]
        if not given:
            jar = SimpleCookie()
            try:
                jar.load(self.headers.get("Cookie", ""))
            except CookieError:
                pass
            given = jar[self._cookie].value if self._cookie in jar else ""
        return hmac.compare_digest(given.encode(), self.preview.token.encode())

    def _send(self, status: int, body: bytes, kind: str = "text/plain; charset=utf-8") -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        if kind.startswith("text/html"):
            self.send_header("Set-Cookie", f"{self._cookie}={self.preview.token}; Path=/; HttpOnly; "
                                           "SameSite=Strict")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, value, status: int = 200) -> None:
        self._send(status, json.dumps(value).encode(), "application/json")

    def _forbidden(self) -> None:
        self._send(HTTPStatus.FORBIDDEN, b"403 forbidden\n")

    def _route(self):
        """(path, query) of an authorised request, else None (403 sent)."""
        parts = urlsplit(self.path)
        query = parse_qs(parts.query)
        if not self._authorised(query):
            self._forbidden()
            return None
        return unquote(parts.path), query

    def do_GET(self) -> None:
        routed = self._route()
        if routed is None:
            return
        path, query = routed
        if path in ("/", "/index.html"):
            return self._file(STATIC / "index.html", STATIC, "text/html; charset=utf-8")
        if path.startswith("/static/"):
            return self._file(STATIC / path[len("/static/"):], STATIC)
        if path.startswith("/files/"):
            return self._file(self.preview.folder / path[len("/files/"):], self.preview.folder)
        if path == "/api/version":
            return self._json(self.preview.state())
        if path == "/api/face.glb":
            glb = self.preview.glb((query.get("key") or [""])[0])
            if glb is None:
                return self._send(HTTPStatus.NOT_FOUND, b"no such face\n")
            return self._send(200, glb, "model/gltf-binary")
        if path == "/api/curves":
            curves = self.preview.curves((query.get("number") or [""])[0])
            if curves is None:
                return self._send(HTTPStatus.NOT_FOUND, b"no such version\n")
            return self._send(200, curves, "application/octet-stream")
        if path == "/api/events":
            return self._events()
        self._send(HTTPStatus.NOT_FOUND, b"404 not found\n")

    do_HEAD = do_GET

    def _file(self, path: Path, root: Path, kind: str | None = None) -> None:
        """A file under ``root`` (resolved: no ``..``, no link out of it), else 403."""
        try:
            resolved = path.resolve()
            resolved.relative_to(root.resolve())
        except (OSError, ValueError):
            return self._forbidden()
        if not resolved.is_file():
            return self._send(HTTPStatus.NOT_FOUND, b"404 not found\n")
        kind = kind or mimetypes.guess_type(resolved.name)[0] or "application/octet-stream"
        if resolved.suffix in (".js", ".mjs"):
            kind = "text/javascript"
        self._send(200, resolved.read_bytes(), kind)

    def _events(self) -> None:
        """Server-Sent Events: the newest version number now, then each new one."""
        self.send_response(200)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        preview, seen = self.preview, -1
        try:
            while not self.server.closing.is_set():
                number = preview.wait_for(seen, HEARTBEAT_SECONDS)
                message = f"data: {number}\n\n" if number != seen else ": alive\n\n"
                seen = number
                self.wfile.write(message.encode())
                self.wfile.flush()
        except (BrokenPipeError, ConnectionResetError):
            pass
        self.close_connection = True

    def do_POST(self) -> None:
        routed = self._route()
        if routed is None:
            return
        path, _ = routed
        length = int(self.headers.get("Content-Length") or 0)
        if length > MAX_BODY:
            return self._send(HTTPStatus.REQUEST_ENTITY_TOO_LARGE, b"too large\n")
        try:
            request = json.loads(self.rfile.read(length) or b"{}")
            if path == "/api/playhead":
                self.preview.playhead = float(request.get("time", 0.0))
                return self._json({})
            if path == "/api/retime":
                return self._json(self.preview.retime(request))
            if path == "/api/export":
                return self._json(self.preview.export(request))
        except json.JSONDecodeError:
            return self._json({"error": "the request is not JSON"}, 400)
        except LipscriptError as error:
            return self._json({"error": str(error)}, 409)
        self._send(HTTPStatus.NOT_FOUND, b"404 not found\n")


class PreviewServer(ThreadingHTTPServer):
    """The threading server of one :class:`Preview` (request threads are daemons: an open
    event stream never keeps the process alive)."""

    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, preview: Preview, host: str = "127.0.0.1", port: int = 0):
        if ":" in host:
            self.address_family = __import__("socket").AF_INET6
        super().__init__((host, port), Handler)
        self.preview = preview
        self.closing = threading.Event()

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        shown = f"[{host}]" if ":" in host else host
        return f"http://{shown}:{port}/?token={self.preview.token}"

    def close(self) -> None:
        """Stop serving (from another thread than :meth:`serve_forever`'s) and release
        everything: the socket, the watcher, the children."""
        self.closing.set()
        self.preview.stop()
        self.server_close()


def serve(path, host: str = "127.0.0.1", port: int = 0, open_browser: bool = True,
          overrides: dict | None = None, out=None, err=None) -> int:
    """``lipc preview``: serve the page of the script at ``path`` until Ctrl-C or SIGTERM
    (the command line turns both into exceptions that end :meth:`serve_forever`)."""
    out = out or sys.stdout
    err = err or sys.stderr
    if host not in LOOPBACK:
        print(f"lipc preview: warning: serving on {host}, not the loopback address: anyone who "
              "can reach it and has the URL can read the script's folder and rewrite the script",
              file=err)
    if not Path(path).is_file():
        raise LipscriptError(f"{path}: error: no such script file")
    preview = Preview(path, overrides)
    try:
        server = PreviewServer(preview, host, port)
    except OSError as error:
        raise LipscriptError(f"lipc preview: error: cannot listen on {host}:{port}: "
                             f"{error.strerror or error}") from None
    preview.start()
    print(f"lipc preview: {preview.path.name} at {server.url}  (Ctrl-C stops)", file=out, flush=True)
    if open_browser:
        import webbrowser

        webbrowser.open(server.url)
    try:
        server.serve_forever(poll_interval=0.2)
    finally:
        server.closing.set()
        preview.stop()
        server.server_close()
    return 0


__all__ = ["Handler", "Preview", "PreviewServer", "serve"]
