"""``lipc preview`` in a real browser, for the tests and the screenshots of docs/preview.md:
a server on a free loopback port (:class:`Served`, stopped on exit) and the system's
headless Chromium driven by Selenium with the system's chromedriver (:class:`Page`; the
driver's path is given, so Selenium Manager never runs and nothing is downloaded).

    python tests/tools/preview_page.py SCRIPT OUT.png [--time T] [--view V]

takes a screenshot of the page at instant T.
"""

from __future__ import annotations

import base64
import io
import sys
import threading
import time
from pathlib import Path

#: Where Debian's chromium-driver and chromium put them.
CHROMEDRIVER = "/usr/bin/chromedriver"
CHROMIUM = "/usr/bin/chromium"
#: The page's window, CSS pixels.
WINDOW = (1280, 900)


def browser_missing() -> str | None:
    """Why the browser tests cannot run here (None: they can)."""
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install '.[test]')"
    if not (Path(CHROMEDRIVER).is_file() and Path(CHROMIUM).is_file()):
        return "chromium and chromium-driver are not installed (.ci/run installs them)"
    return None


class Served:
    """A preview server of ``script`` on a free loopback port, on a thread; a context
    manager (stopped, and its socket closed, on exit)."""

    def __init__(self, script, host: str = "127.0.0.1"):
        from lipscript.preview.server import Preview, PreviewServer

        self.preview = Preview(script)
        self.server = PreviewServer(self.preview, host, 0)
        self.thread = threading.Thread(target=self.server.serve_forever, kwargs={"poll_interval": 0.1},
                                       daemon=True)

    @property
    def url(self) -> str:
        return self.server.url

    @property
    def base(self) -> str:
        return self.server.url.split("?")[0]

    def __enter__(self) -> "Served":
        self.preview.start()
        self.thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.server.shutdown()
        self.server.close()
        self.thread.join(timeout=10)


class Page:
    """The page of ``url`` in headless Chromium; a context manager (the browser quits)."""

    def __init__(self, url: str, timeout: float = 90.0):
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service

        options = webdriver.ChromeOptions()
        options.binary_location = CHROMIUM
        # Headless Chromium's own choice on a machine without a GPU: WebGL in SwiftShader,
        # the page composited and rasterised in software. (--use-angle=swiftshader would
        # make SwiftShader the "GPU" for compositing and raster too: the whole 1280x900
        # page through it every frame, less than half the frame rate.)
        for argument in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                         f"--window-size={WINDOW[0]},{WINDOW[1]}", "--hide-scrollbars",
                         "--autoplay-policy=no-user-gesture-required",
                         "--enable-unsafe-swiftshader",
                         "--disable-background-timer-throttling", "--mute-audio"):
            options.add_argument(argument)
        self.driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
        self.driver.set_page_load_timeout(timeout)
        self.driver.set_script_timeout(timeout)
        self.timeout = timeout
        self.driver.get(url)
        self.wait_for("return !!(window.lipc && window.lipc.ready)")

    def __enter__(self) -> "Page":
        return self

    def __exit__(self, *exc) -> None:
        self.driver.quit()

    def run(self, script: str, *args):
        return self.driver.execute_script(script, *args)

    def wait_for(self, condition: str, timeout: float | None = None, *args):
        """Poll the JavaScript ``condition`` (a function body returning a value) until it
        is truthy; its value, or AssertionError after ``timeout`` s."""
        limit = time.monotonic() + (timeout or self.timeout)
        while True:
            value = self.run(condition, *args)
            if value:
                return value
            if time.monotonic() > limit:
                raise AssertionError(f"timed out waiting for: {condition}")
            time.sleep(0.05)

    def snapshot(self, at: float, view: str = "front", playing: bool = False):
        """(H, W, 3) uint8: the face drawn by the page at ``at`` s in ``view``: the still
        frame, or (``playing``) the lighter one playback draws."""
        import numpy as np
        from PIL import Image

        url = self.run("return window.lipc.snapshot(arguments[0], arguments[1], arguments[2]);",
                       at, view, playing)
        data = base64.b64decode(url.split(",", 1)[1])
        return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))

    def screenshot(self, path) -> Path:
        """The whole page as a PNG at ``path``."""
        self.driver.save_screenshot(str(path))
        return Path(path)


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("script")
    parser.add_argument("output")
    parser.add_argument("--time", type=float, default=0.0)
    parser.add_argument("--view", default="front")
    args = parser.parse_args(argv)
    with Served(args.script) as served, Page(served.url) as page:
        page.run("window.lipc.snapshot(arguments[0], arguments[1]);", args.time, args.view)
        page.screenshot(args.output)
    print(args.output)
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
    sys.exit(main())
