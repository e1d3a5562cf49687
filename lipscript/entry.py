"""``lipc``'s entry point: the console script ``lipc = "lipscript.entry:main"``.

Ctrl-C may come at any moment, the first tenth of a second included: while the command
line's modules are imported and its parser is built, before :func:`lipscript.cli.main`
installs its signal handlers. Nothing has been opened or written yet, so an interruption
there is simply ``lipc: interrupted`` and exit status 130, as later, without a traceback.

The console script imports this module before anything else of lipscript (the package's
``__init__`` imports nothing), and it imports nothing itself, so that it reaches the
``try`` below at once: what comes before it is the interpreter's own start-up.
"""

import sys


def main() -> int:
    """Run ``lipc`` (``sys.argv``); returns its exit status."""
    try:
        from .cli import main as run

        return run()
    except KeyboardInterrupt:  # before (or after) the command line's own handlers
        print("lipc: interrupted", file=sys.stderr)
        return 130
