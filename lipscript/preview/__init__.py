"""``lipc preview FILE``: a page in the browser that draws, plays and retimes a script while
it is edited (docs/preview.md).

- :mod:`.build`: a version of the script — its plan, its weight curves and rigid rows in
  the order of the face's morph targets, or the compiler's diagnostics of a broken edit;
- :mod:`.watch`: the script's files polled (modification time and size) on a thread;
- :mod:`.retime`: one phone's duration written back into the script, nothing else changed;
- :mod:`.server`: the HTTP server (loopback, a random token, nothing outside the script's
  folder) with its JSON endpoints and the Server-Sent Events that tell the page of a new
  version;
- ``static/``: the page and its JavaScript (three.js from npm, pinned, copied in by
  ``tools/build_preview_static.sh``: the page works offline).

Layered above :mod:`lipscript.compiler` and :mod:`lipscript.talk` (it prepares scripts as
``lipc frame`` does), below the command line.
"""

from __future__ import annotations

__all__ = ["build", "retime", "server", "watch"]
