"""``halfcar sweep --dask ADDRESS [--resume]``: the command line's side of
sweeps on a Dask cluster (:mod:`halfcar.analysis.cluster_sweep`).

The options are checked before anything runs (exit 2 naming the option and
the value: a bad address, ``--resume`` without ``--dask``, no dask
installed, a chunk store already there without ``--resume``); the chunk
store is ``<output>.chunks/`` beside the results file; it is removed only
once the result set is published, so a sweep stopped at any point, even
while its results are being written, resumes with ``--resume``.
"""

import contextlib

from halfcar.cli.commands import BadInput

#: The options' help, shared with docs/cluster.md.
DASK_HELP = ("run the designs on a Dask cluster: local:N (N worker processes on this "
             "machine), tcp://HOST:PORT (a running scheduler) or a scheduler file (.json); "
             "needs pip install 'halfcar[dask]' (docs/cluster.md)")


def add_dask_options(cmd):
    """Add ``--dask``, ``--resume``, ``--chunk-size`` and ``--chunk-writer``
    to a command's parser."""
    cmd.add_argument("--dask", metavar="ADDRESS", help=DASK_HELP)
    cmd.add_argument("--resume", action="store_true",
                     help="with --dask: continue a stopped sweep from its chunk store "
                          "(<output>.chunks/ beside the results file); without it an "
                          "existing store is refused")
    cmd.add_argument("--chunk-size", type=int, metavar="N",
                     help="with --dask: designs per task (default about 32 tasks per "
                          "worker, whole rows of speeds; a resumed store keeps its own)")
    cmd.add_argument("--chunk-writer", choices=("workers", "client"),
                     help="with --dask: who writes the chunk files: the workers (default; "
                          "they must see the output folder) or this client (a cluster "
                          "without a shared file system)")


class DaskRun:
    """What ``--dask`` asks of one sweep, checked up front.

    Parameters
    ----------
    args : argparse.Namespace
    results : Path
        The results file (the chunk store goes beside it).

    Raises
    ------
    BadInput
        A bad option value, a combination without ``--dask``, no dask, or a
        chunk store there without ``--resume``.
    """

    def __init__(self, args, results):
        self.address = getattr(args, "dask", None)
        self.resume = bool(getattr(args, "resume", False))
        self.chunk_size = getattr(args, "chunk_size", None)
        writer = getattr(args, "chunk_writer", None)
        self.store = None
        if self.address is None:
            given = [name for name, value in (("--resume", self.resume),
                                              ("--chunk-size", self.chunk_size is not None),
                                              ("--chunk-writer", writer is not None)) if value]
            if given:
                raise BadInput(f"{', '.join(given)}: only with --dask ADDRESS (a sweep on a "
                               "Dask cluster)")
            return
        from halfcar.analysis import distributed as dist

        if self.chunk_size is not None and self.chunk_size < 1:
            raise BadInput(f"--chunk-size {self.chunk_size}: must be a whole number >= 1 "
                           "(designs per task)")
        try:
            dist.parse_address(self.address, "--dask")
            dist.require_dask("--dask")
            self.store = dist.ChunkStore(dist.store_path(results), writer=writer or "workers",
                                         keep=True)
            self.store.check_free(self.resume)
        except dist.ClusterError as err:
            raise BadInput(str(err)) from None

    @contextlib.contextmanager
    def sweep_options(self):
        """The keyword arguments for :func:`halfcar.sweep` (a connected
        client, the store, ``resume``, ``chunk_size``), the cluster open
        while inside; empty without ``--dask``. Cluster and store problems
        become :class:`BadInput`."""
        if self.address is None:
            yield {}
            return
        from halfcar.analysis import distributed as dist

        try:
            with dist.connect(self.address, "--dask") as client:
                yield {"client": client, "store": self.store, "resume": self.resume,
                       "chunk_size": self.chunk_size}
        except dist.ClusterError as err:
            raise BadInput(str(err)) from None

    def summary(self):
        """One line on the run (chunks, workers, resumed, warm-up), or None."""
        s = self.store
        if s is None:
            return None
        taken = f", {s.resumed} taken up from {s.path}" if s.resumed else ""
        return (f"dask {self.address}: {s.chunks} chunks of {s.chunk_size} designs on "
                f"{s.workers} workers{taken}; warm-up {s.warm_seconds:.2f} s")

    def finish(self):
        """Remove the chunk store (once the result set is published)."""
        if self.store is not None:
            self.store.remove()
