"""``lipc batch``: render a corpus of scripts on Dask (a local cluster, or a scheduler).

- :mod:`~lipscript.batch.manifest`: folders, globs, scripts, CSV and JSONL manifests ->
  :class:`Job` s, every mistake a positioned diagnostic before anything runs;
- :mod:`~lipscript.batch.driver`: :func:`run_batch`, the cluster, progress, Ctrl-C;
- :mod:`~lipscript.batch.worker`: one job on a worker (cached faces and renderers);
- :mod:`~lipscript.batch.record`: ``OUTDIR/batch.json`` and what a rerun skips;
- :mod:`~lipscript.batch.digest`: the content hashes; :mod:`~lipscript.batch.outputs`:
  atomic writes into OUTDIR.

Importing this package loads neither Dask nor the renderer (``lipc --help`` stays quick).
"""

from .manifest import Job, JobOptions, ManifestError, read_manifests

__all__ = ["Job", "JobOptions", "ManifestError", "read_manifests", "run_batch"]


def run_batch(*args, **kwargs):
    """See :func:`lipscript.batch.driver.run_batch`."""
    from .driver import run_batch as run

    return run(*args, **kwargs)
