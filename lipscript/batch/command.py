"""``lipc batch``: manifests -> jobs -> :func:`~lipscript.batch.driver.run_batch`, and what
the command prints (failures as they happen, one summary line)."""

from __future__ import annotations

import os
import sys

from .manifest import JobOptions, read_manifests


def batch_command(sources, outdir, *, options: JobOptions, scheduler=None, workers=None,
                  retries=None, force=False, quiet=False, out=None, err=None) -> int:
    """Read every manifest (all their mistakes at once: exit 1 before anything runs), run
    the batch, print the summary to ``out`` unless ``quiet``. Returns the exit status: 1
    when any job failed, else 0."""
    from ..options import DEFAULT_BATCH_RETRIES
    from .driver import run_batch

    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    if options.face is not None:
        options = JobOptions(**{**options.__dict__, "face": os.path.abspath(options.face)})
    jobs = read_manifests(sources, options)
    report = run_batch(jobs, outdir, scheduler=scheduler, workers=workers,
                       retries=DEFAULT_BATCH_RETRIES if retries is None else retries,
                       force=force, quiet=quiet, err=err)
    if not quiet or report.failed:
        print(report.summary(), file=out)
    return 1 if report.failed else 0
