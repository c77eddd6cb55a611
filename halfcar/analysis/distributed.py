"""Index-range tasks on a Dask cluster, written to a resumable chunk store.

The generic layer under ``halfcar.sweep(..., client=...)`` and ``halfcar
sweep --dask`` (:mod:`halfcar.analysis.cluster_sweep`), made to be reused by
any computation over N independent items (the coming batch evaluator and
optimiser): items are indexed ``0 .. N-1``, a task is an index range
``[lo, hi)``, and a *task function* ``task_fn(lo, hi)`` returns a dict of
arrays whose first axis has ``hi - lo`` entries. :func:`map_chunks` runs the
ranges on a :class:`dask.distributed.Client`, stores each result as one file
of a :class:`ChunkStore` and merges them in index order. A caller writes
only its task function::

    from halfcar.analysis.distributed import ChunkStore, fingerprint, map_chunks

    class Evaluate:                       # picklable: small parameters, no big arrays
        def __init__(self, base, table):
            self.base, self.table = base, table
        def __call__(self, lo, hi):       # rebuild items lo..hi-1 from the parameters
            return {"cost": np.array([...]), "status": np.array([...])}

    task = Evaluate(base, table)
    arrays = map_chunks(client, task, n_items, chunk_size=20_000,
                        store=ChunkStore("results/run.chunks"),
                        fingerprint=fingerprint(("evaluate", base, table)),
                        resume=True, progress=progress)

and takes the same ``client=`` argument as :func:`halfcar.sweep` (a
``dask.distributed.Client`` the user opened, or :func:`connect`'s for a
``--dask`` value).

What the layer guarantees:

* **No large pickles.** The task function is scattered to the workers once;
  a task carries only its range.
* **One process per core, numba on one thread.** Every task sets
  ``numba.set_num_threads(1)`` (thread-local in numba, so in the task's own
  thread); :func:`connect` starts a local cluster with one single-threaded
  process per worker. (``NUMBA_NUM_THREADS=1`` in the environment of a
  worker's shell saves numba's idle threads; passed as a ``LocalCluster``
  or ``Nanny`` ``env`` it can come after numba's import, and numba then
  refuses to compile.)
* **Warmed once.** A worker plugin runs the task function on item 0 once
  per worker process (numba's cache load or compile), on every worker
  present and on every worker that joins later (a replacement for a lost
  one), before its first task; :attr:`ChunkStore.warm_seconds` says how long.
* **Resumable.** Each task writes its chunk atomically (a temporary file,
  then ``os.replace``) as ``chunk-<fingerprint>-<lo>-<hi>.npz`` in the store
  folder, beside ``store.json`` (the fingerprint, N and the chunk size). A
  chunk already there is not run again when ``resume`` is true, so a run
  killed at any moment (client or workers) continues where it stopped. A
  store never mixes runs: a store of another fingerprint is refused, and
  without ``resume`` any existing store is refused (it is never cleared
  behind the user's back: remove it, or resume it).
* **Retried.** Tasks are submitted with ``retries``; a task whose worker
  dies is rerun elsewhere by Dask (up to the scheduler's
  ``allowed-failures``).
* **Identical results.** The merge reads every chunk from the store and
  places it at its range: the merged arrays equal, bit for bit, what one
  call ``task_fn(0, N)`` would give whenever each item's result depends on
  that item alone.
* **Removed when done.** After a successful merge the store folder is
  removed (unless :attr:`ChunkStore.keep`: the command line removes it only
  once the results file is published).

Workers must see the store's folder (a shared file system: a SLURM or PBS
cluster's home or scratch, one machine). Where they do not (a cloud
cluster), ``ChunkStore(path, writer="client")`` has the tasks return their
arrays and the client write the chunks.

Dask (``dask`` and ``distributed``) is an optional dependency, imported only
here and only when used: ``pip install 'halfcar[dask]'``.
"""

import asyncio
import contextlib
import dataclasses
import hashlib
import json
import math
import os
import re
import secrets
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

#: What to install for the Dask features.
INSTALL_HINT = "pip install 'halfcar[dask]'"
#: Format tag of a chunk store's ``store.json``.
STORE_FORMAT = "halfcar-chunks/1"
#: Characters of the fingerprint in chunk file names.
NAME_DIGITS = 16
_TEMP_PREFIX = ".tmp-"


class ClusterError(Exception):
    """A problem with the cluster option or the environment (no dask, a
    scheduler that cannot be reached, a bad address): the command line
    prints it and exits 2."""


class ChunkStoreError(ClusterError):
    """The chunk store cannot be used as asked (another run's store, a store
    there without ``resume``, a damaged chunk)."""


def require_dask(what="the Dask cluster option"):
    """Import ``dask.distributed``, or raise :class:`ClusterError` saying
    what to install.

    Parameters
    ----------
    what : str
        What needs it, for the message (e.g. ``"--dask"``).

    Returns
    -------
    module
        ``distributed``.
    """
    try:
        import dask  # noqa: F401
        import distributed
    except ImportError as err:
        raise ClusterError(f"{what} needs dask and distributed ({err}): "
                           f"{INSTALL_HINT}") from None
    return distributed


# ---------------------------------------------------------------- fingerprint

def _canonical(obj, out):
    """Append a canonical byte encoding of ``obj`` to ``out`` (a list)."""
    if obj is None or isinstance(obj, bool):
        out.append(repr(obj).encode())
    elif isinstance(obj, (int, np.integer)):
        out.append(b"i%d;" % int(obj))
    elif isinstance(obj, (float, np.floating)):
        out.append(b"f" + float(obj).hex().encode() + b";")
    elif isinstance(obj, str):
        data = obj.encode()
        out.append(b"s%d:" % len(data) + data)
    elif isinstance(obj, bytes):
        out.append(b"b%d:" % len(obj) + obj)
    elif isinstance(obj, np.ndarray):
        arr = np.ascontiguousarray(obj)
        out.append(f"a{arr.dtype.str}{arr.shape}:".encode()
                   + hashlib.sha256(arr.tobytes()).digest())
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out.append(f"d{type(obj).__module__}.{type(obj).__qualname__}(".encode())
        for f in dataclasses.fields(obj):
            out.append(f.name.encode() + b"=")
            _canonical(getattr(obj, f.name), out)
        out.append(b")")
    elif isinstance(obj, (tuple, list)):
        out.append(b"l(")
        for item in obj:
            _canonical(item, out)
        out.append(b")")
    elif isinstance(obj, dict):
        out.append(b"m(")
        for key in sorted(obj, key=repr):
            _canonical(key, out)
            _canonical(obj[key], out)
        out.append(b")")
    else:
        raise TypeError(f"fingerprint: cannot encode a {type(obj).__name__} "
                        "(numbers, strings, arrays, dataclasses, tuples, lists, dicts)")


def fingerprint(obj):
    """A hash of a run's parameters, the same in every process and session.

    Parameters
    ----------
    obj : object
        Numbers (floats exactly, by their hex form), strings, None, arrays
        (dtype, shape and bytes), dataclasses (type and fields: a
        :class:`~halfcar.Vehicle`, a road), and tuples, lists and dicts of
        them.

    Returns
    -------
    str
        64 hex digits (SHA-256).
    """
    parts = []
    _canonical(obj, parts)
    return hashlib.sha256(b"".join(parts)).hexdigest()


# ---------------------------------------------------------------- chunk store

def store_path(results):
    """The chunk store beside a results file: ``<stem>.chunks/`` (for
    ``results/x.h5``, ``results/x.chunks``)."""
    results = Path(results)
    return results.with_name(results.stem + ".chunks")


def _write_atomic(path, write):
    """Write a file by ``write(file object)`` into a temporary beside
    ``path``, then put it in place with ``os.replace`` (never half there)."""
    path = Path(path)
    tmp = path.with_name(f"{_TEMP_PREFIX}{os.getpid()}-{secrets.token_hex(6)}-{path.name}")
    try:
        with open(tmp, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


class ChunkStore:
    """A folder of chunk files: one ``.npz`` per index range of a run.

    Parameters
    ----------
    path : path-like
        The folder (created by :meth:`open`). On a cluster, a path every
        worker sees at the same name (shared file system), unless
        ``writer="client"``.
    writer : {"workers", "client"}
        Who writes the chunks: each task on its worker (default: the store
        must be shared), or the client as results arrive (any cluster; the
        arrays travel back to the client).
    keep : bool
        Leave the store in place after a successful merge (the caller
        removes it, :meth:`remove`, once it has saved the result).

    Attributes
    ----------
    fingerprint : str or None
        The run's fingerprint (set by :meth:`open`).
    n_items, chunk_size : int
        Set by :meth:`open` (on resume, the store's own chunk size).
    chunks, resumed : int
        Set by :func:`map_chunks`: chunks in all, and those found complete.
    warm_seconds : float
        Set by :func:`map_chunks`: wall time of warming the workers (s).
    task_seconds : float
        Set by :func:`map_chunks`: the task functions' time, summed over the
        tasks run (s; against workers x wall time, the workers' utilisation).
    task_cpu_seconds : float
        The same in CPU time of the tasks' threads (s).
    workers : int
        Set by :func:`map_chunks`: worker threads when it started.
    """

    def __init__(self, path, writer="workers", keep=False):
        if writer not in ("workers", "client"):
            raise ValueError(f"ChunkStore.writer = {writer!r}: allowed 'workers', 'client'")
        self.path = Path(path)
        self.writer = writer
        self.keep = bool(keep)
        self.fingerprint = None
        self.n_items = self.chunk_size = 0
        self.chunks = self.resumed = self.workers = 0
        self.warm_seconds = self.task_seconds = self.task_cpu_seconds = math.nan

    def __repr__(self):
        return (f"ChunkStore({str(self.path)!r}, writer={self.writer!r}, keep={self.keep}"
                f"{', fingerprint ' + self.fingerprint[:NAME_DIGITS] if self.fingerprint else ''})")

    def __getstate__(self):
        # What a worker needs: where (absolute: a worker's working folder is
        # its own) and under which name to write.
        return {"path": self.path.absolute(), "writer": self.writer, "keep": self.keep,
                "fingerprint": self.fingerprint, "n_items": self.n_items,
                "chunk_size": self.chunk_size}

    def __setstate__(self, state):
        self.__init__(state["path"], state["writer"], state["keep"])
        self.fingerprint = state["fingerprint"]
        self.n_items, self.chunk_size = state["n_items"], state["chunk_size"]

    @property
    def manifest(self):
        return self.path / "store.json"

    def read_manifest(self):
        """The store's ``store.json`` as a dict, or None if there is none.
        Raises :class:`ChunkStoreError` for an unreadable one."""
        try:
            data = json.loads(self.manifest.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as err:
            raise ChunkStoreError(f"{self.manifest}: not a readable chunk store manifest "
                                  f"({err}); remove {self.path} to start afresh") from None
        if not isinstance(data, dict) or data.get("format") != STORE_FORMAT:
            raise ChunkStoreError(f"{self.manifest}: not a halfcar chunk store "
                                  f"(format {data.get('format') if isinstance(data, dict) else data!r}, "
                                  f"expected {STORE_FORMAT}); remove {self.path} to start afresh")
        return data

    def check_free(self, resume):
        """Refuse early a store that is there without ``resume`` (before a
        cluster is started for nothing)."""
        if not resume and self._exists_nonempty():
            raise ChunkStoreError(
                f"{self.path}: the chunk store of an unfinished run is there; continue it "
                "with --resume (resume=True), or remove the folder to start afresh")

    def _exists_nonempty(self):
        if self.path.is_dir():
            return any(self.path.iterdir())
        return self.path.exists() or self.path.is_symlink()

    def open(self, fingerprint, n_items, chunk_size, resume=False):
        """Create the store, or take up an existing one to resume.

        Parameters
        ----------
        fingerprint : str
            The run's :func:`fingerprint`.
        n_items : int
        chunk_size : int
            Items per chunk for a new store (a resumed store keeps its own).
        resume : bool
            Take up an existing store of the same fingerprint.

        Returns
        -------
        int
            The chunk size in force.

        Raises
        ------
        ChunkStoreError
            A store is there and ``resume`` is false; or it belongs to another
            run (fingerprint, N); or the path is not a folder.
        """
        self.fingerprint = str(fingerprint)
        manifest = None
        if self.path.exists() or self.path.is_symlink():
            if not self.path.is_dir():
                raise ChunkStoreError(f"{self.path}: exists and is not a folder (the chunk "
                                      "store goes there)")
            manifest = self.read_manifest()
            if manifest is None and any(p.name != "store.json" and not p.name.startswith(_TEMP_PREFIX)
                                        for p in self.path.iterdir()):
                raise ChunkStoreError(f"{self.path}: a folder without store.json is there (not "
                                      "a halfcar chunk store); remove it or choose another "
                                      "output")
        if manifest is not None:
            if not resume:
                raise ChunkStoreError(
                    f"{self.path}: the chunk store of an unfinished run is there "
                    f"({'the same' if manifest.get('fingerprint') == self.fingerprint else 'a different'}"
                    " run); continue it with --resume (resume=True), or remove the folder to "
                    "start afresh")
            if manifest.get("fingerprint") != self.fingerprint or \
                    manifest.get("n_items") != int(n_items):
                raise ChunkStoreError(
                    f"{self.path}: holds the chunks of a different run (fingerprint "
                    f"{str(manifest.get('fingerprint'))[:NAME_DIGITS]}, {manifest.get('n_items')} "
                    f"items; this one {self.fingerprint[:NAME_DIGITS]}, {int(n_items)} items: the "
                    "scenario or halfcar changed since); nothing is mixed: remove the folder "
                    "to start this run afresh")
            self.chunk_size = int(manifest["chunk_size"])
        else:
            chunk_size = int(chunk_size)
            if chunk_size < 1:
                raise ValueError(f"chunk_size = {chunk_size}: must be an integer >= 1 (items)")
            try:
                self.path.mkdir(parents=True, exist_ok=True)
            except OSError as err:
                raise ChunkStoreError(f"{self.path}: cannot create the chunk store: "
                                      f"{err.strerror or err}") from None
            data = {"format": STORE_FORMAT, "fingerprint": self.fingerprint,
                    "n_items": int(n_items), "chunk_size": chunk_size}
            _write_atomic(self.manifest,
                          lambda f: f.write(json.dumps(data, indent=1).encode()))
            self.chunk_size = chunk_size
        self.n_items = int(n_items)
        return self.chunk_size

    def ranges(self):
        """The chunks' index ranges ``(lo, hi)``, in order."""
        c = self.chunk_size
        return [(lo, min(lo + c, self.n_items)) for lo in range(0, self.n_items, c)]

    def chunk_path(self, lo, hi):
        return self.path / f"chunk-{self.fingerprint[:NAME_DIGITS]}-{lo:012d}-{hi:012d}.npz"

    def has(self, lo, hi):
        """Whether the chunk ``[lo, hi)`` is complete in the store."""
        return self.chunk_path(lo, hi).is_file()

    def write(self, lo, hi, arrays):
        """Write the chunk ``[lo, hi)`` atomically."""
        payload = {k: np.asarray(v) for k, v in arrays.items()}
        payload.update(__fingerprint__=np.array(self.fingerprint),
                       __lo__=np.array(lo, dtype=np.int64), __hi__=np.array(hi, dtype=np.int64))
        _write_atomic(self.chunk_path(lo, hi), lambda f: np.savez(f, **payload))

    def read(self, lo, hi):
        """The arrays of the chunk ``[lo, hi)``, checked (its fingerprint,
        range, every array ``hi - lo`` long). Raises :class:`ChunkStoreError`."""
        path = self.chunk_path(lo, hi)
        try:
            with np.load(path, allow_pickle=False) as z:
                data = {k: z[k] for k in z.files}
        except FileNotFoundError:
            raise ChunkStoreError(f"{path}: missing (a task reported it written: do the "
                                  "workers see this folder? use writer='client' / "
                                  "--chunk-writer client where they do not)") from None
        except (OSError, ValueError) as err:
            raise ChunkStoreError(f"{path}: damaged chunk ({err}); remove it and resume") from None
        if (str(data.pop("__fingerprint__", "")) != self.fingerprint
                or int(data.pop("__lo__", -1)) != lo or int(data.pop("__hi__", -1)) != hi):
            raise ChunkStoreError(f"{path}: holds another run's or range's chunk; remove it "
                                  "and resume")
        for key, arr in data.items():
            if arr.ndim == 0 or arr.shape[0] != hi - lo:
                raise ChunkStoreError(f"{path}: {key} has shape {arr.shape}, expected "
                                      f"({hi - lo}, ...)")
        return data

    def remove(self):
        """Remove the store folder (after a successful merge)."""
        shutil.rmtree(self.path, ignore_errors=True)


# ---------------------------------------------------------------- workers

#: Per worker process: the fingerprints already warmed.
_warmed = set()


def _single_threaded():
    import numba

    if numba.get_num_threads() != 1:
        numba.set_num_threads(1)  # thread-local: in the thread that runs the kernels


def _warm(task_fn, key):
    """Run ``task_fn`` on item 0 once per process and key; return seconds
    spent (0 when already warm)."""
    if key in _warmed:
        return 0.0
    _single_threaded()
    t0 = time.perf_counter()
    task_fn(0, 1)
    _warmed.add(key)
    return time.perf_counter() - t0


class _WarmPlugin:
    """Worker plugin (made a ``WorkerPlugin`` subclass on first use): warm a
    worker in its task thread pool, so that its event loop stays free."""

    def __init__(self, task_fn, key):
        self.task_fn, self.key = task_fn, key
        self.seconds = math.nan

    async def setup(self, worker):
        loop = asyncio.get_running_loop()
        executor = worker.executors.get("default")
        self.seconds = await loop.run_in_executor(executor, _warm, self.task_fn, self.key)


def _plugin(task_fn, key):
    from distributed.diagnostics.plugin import WorkerPlugin

    cls = type("HalfcarWarmPlugin", (_WarmPlugin, WorkerPlugin), {"__module__": __name__})
    return cls(task_fn, key)


def _check_arrays(arrays, lo, hi):
    if not isinstance(arrays, dict) or not arrays:
        raise TypeError(f"task function returned {type(arrays).__name__} for [{lo}, {hi}): "
                        "expected a non-empty dict of arrays")
    out = {}
    for key, arr in arrays.items():
        if not isinstance(key, str) or key.startswith("__"):
            raise ValueError(f"task function: array name {key!r}: a plain string without "
                             "leading '__'")
        arr = np.asarray(arr)
        if arr.ndim == 0 or arr.shape[0] != hi - lo:
            raise ValueError(f"task function: {key} has shape {arr.shape} for [{lo}, {hi}), "
                             f"expected ({hi - lo}, ...)")
        out[key] = arr
    return out


def run_chunk(task_fn, store, lo, hi, warm=True):
    """One task on a worker: run ``task_fn(lo, hi)`` single-threaded (warmed
    first if this process is new and ``warm``), write the chunk if the
    workers write.

    Returns
    -------
    dict
        ``lo``, ``hi``, ``seconds`` and ``cpu_seconds`` (the task
        function's wall and CPU time, s) and ``arrays`` (for the client to write; None when the worker wrote).
    """
    if warm:
        _warm(task_fn, store.fingerprint)
    _single_threaded()
    t0, c0 = time.perf_counter(), time.thread_time()
    arrays = _check_arrays(task_fn(lo, hi), lo, hi)
    seconds, cpu = time.perf_counter() - t0, time.thread_time() - c0
    if store.writer == "workers":
        store.write(lo, hi, arrays)
        arrays = None
    return {"lo": lo, "hi": hi, "seconds": seconds, "cpu_seconds": cpu, "arrays": arrays}


def _default_bar(done, total, what):
    frac = done / total if total else 1.0
    print(f"\r{what} [{'#' * int(30 * frac):<30}] {100 * frac:5.1f} %  {done}/{total}",
          end="" if done < total else "\n", file=sys.stderr, flush=True)


def map_chunks(client, task_fn, n_items, chunk_size, store, fingerprint, resume=False,
               progress=None, retries=3, warm=True, what="chunks"):
    """Run ``task_fn`` over the index ranges of ``0 .. n_items-1`` on a Dask
    cluster, chunk by chunk into a store, and merge.

    Parameters
    ----------
    client : dask.distributed.Client
    task_fn : callable
        ``task_fn(lo, hi) -> dict of str to ndarray``, each array's first
        axis ``hi - lo`` long; picklable and small (it is sent to each worker
        once; it rebuilds its items from its parameters and the indices).
        It must give each item's result independently of the range it is
        run in (then the merge equals one ``task_fn(0, n_items)``).
    n_items : int
        >= 1.
    chunk_size : int
        Items per task (a resumed store keeps its own).
    store : ChunkStore or path-like or None
        Where the chunks go. None: a temporary folder written by the client
        and removed in any case (no resume).
    fingerprint : str
        The run's :func:`fingerprint`: names the chunks, and a store of
        another fingerprint is refused.
    resume : bool
        Take up an existing store of this fingerprint: its complete chunks
        are not run again.
    progress : callable, bool or None
        ``progress(items done, items in all, what)`` as chunks complete
        (``halfcar.cli.progress.Progress``); True: a bar on stderr; None or
        False: nothing.
    retries : int
        Dask retries of a task that raised (a lost worker's task is rerun
        by the scheduler in any case).
    warm : bool
        Warm every worker once (``task_fn(0, 1)``, numba's cache load or
        compile) before it runs its first task.
    what : str
        The progress label.

    Returns
    -------
    dict of str to ndarray
        Each array ``n_items`` long on its first axis, in index order.
        ``store.chunks``, ``store.resumed``, ``store.warm_seconds`` and
        ``store.workers`` say what was run.

    Raises
    ------
    ChunkStoreError
        The store cannot be used (see :meth:`ChunkStore.open`).
    Exception
        A task's own error, after its retries; the chunks done so far stay
        in the store, for a resume.
    """
    distributed = require_dask("map_chunks")
    n_items = int(n_items)
    if n_items < 1:
        raise ValueError(f"n_items = {n_items}: must be >= 1")
    temporary = store is None
    if temporary:
        if resume:
            raise ValueError("resume=True needs a store (a ChunkStore or a folder path)")
        store = ChunkStore(tempfile.mkdtemp(prefix="halfcar-chunks-"), writer="client")
    elif not isinstance(store, ChunkStore):
        store = ChunkStore(store)
    if callable(progress):
        report = progress
    elif progress:
        report = _default_bar
    else:
        report = None
    try:
        store.open(fingerprint, n_items, chunk_size, resume)
        ranges = store.ranges()
        todo = [(lo, hi) for lo, hi in ranges if not (resume and store.has(lo, hi))]
        store.chunks, store.resumed = len(ranges), len(ranges) - len(todo)
        store.workers = sum(client.nthreads().values())
        done = sum(hi - lo for lo, hi in ranges) - sum(hi - lo for lo, hi in todo)
        if report:
            report(done, n_items, what)
        plugin_name = f"halfcar-warm-{store.fingerprint[:NAME_DIGITS]}"
        store.warm_seconds = store.task_seconds = store.task_cpu_seconds = 0.0
        if todo:
            [task_ref] = client.scatter([task_fn], broadcast=True, hash=False)
            if warm:
                t0 = time.perf_counter()
                client.register_plugin(_plugin(task_fn, store.fingerprint), name=plugin_name)
                store.warm_seconds = time.perf_counter() - t0
            try:
                _run_all(distributed, client, task_ref, store, todo, retries, warm, report,
                         done, n_items, what)
            finally:
                if warm:
                    with contextlib.suppress(Exception):
                        client.unregister_worker_plugin(plugin_name)
        merged = _merge(store, ranges)
        if not store.keep or temporary:
            store.remove()
        return merged
    except BaseException:
        if temporary:
            store.remove()
        raise


def _run_all(distributed, client, task_ref, store, todo, retries, warm, report, done, total,
             what):
    token = secrets.token_hex(4)
    futures = {}
    for lo, hi in todo:
        key = f"halfcar-chunk-{store.fingerprint[:NAME_DIGITS]}-{lo}-{hi}-{token}"
        futures[key] = client.submit(run_chunk, task_ref, store, lo, hi, warm, key=key,
                                     retries=retries, pure=False)
    try:
        for future in distributed.as_completed(list(futures.values())):
            result = future.result()  # a task's own error is raised here
            fut_key = future.key
            lo, hi = result["lo"], result["hi"]
            store.task_seconds += result["seconds"]
            store.task_cpu_seconds += result["cpu_seconds"]
            if store.writer == "client":
                store.write(lo, hi, result["arrays"])
            elif not store.has(lo, hi):
                raise ChunkStoreError(
                    f"{store.chunk_path(lo, hi)}: a worker wrote it but it is not here: the "
                    "workers do not share this folder; use writer='client' (--chunk-writer "
                    "client) or a store on a shared file system")
            del futures[fut_key]
            done += hi - lo
            if report:
                report(done, total, what)
    finally:
        if futures:
            client.cancel(list(futures.values()))


def _merge(store, ranges):
    """The chunks read back and placed at their ranges."""
    merged = None
    for lo, hi in ranges:
        data = store.read(lo, hi)
        if merged is None:
            merged = {k: np.empty((store.n_items,) + a.shape[1:], dtype=a.dtype)
                      for k, a in data.items()}
        if set(data) != set(merged):
            raise ChunkStoreError(f"{store.chunk_path(lo, hi)}: holds {sorted(data)}, the "
                                  f"others {sorted(merged)}")
        for k, a in data.items():
            merged[k][lo:hi] = a
    return merged


# ---------------------------------------------------------------- clusters

def default_chunk_size(n_items, workers, row=1, per_worker=32, smallest=2000, largest=50000,
                       per_worker_floor=25):
    """Items per task: about ``per_worker`` tasks per worker thread, within
    ``[smallest, largest]``, rounded to whole rows of ``row`` items when a
    chunk holds one or more.

    Dask's scheduler spends about a millisecond on each task, so that it
    keeps up only while a task lasts longer than about a millisecond per
    worker: the floor grows to ``per_worker_floor`` items per worker (at
    ~40 us an item, 1 ms per worker), and the cap with it.

    Parameters
    ----------
    n_items, workers, row : int
    per_worker : int
        Tasks per worker aimed at (a short tail: the last tasks end close together).
    smallest, largest : int
        Bounds for a small cluster.
    per_worker_floor : int
        Items per worker below which no task goes.

    Returns
    -------
    int
    """
    workers = max(int(workers), 1)
    floor = max(smallest, per_worker_floor * workers)
    size = math.ceil(n_items / (workers * per_worker))
    size = min(max(size, floor), max(largest, floor), n_items)
    if size >= row:
        size = max(1, round(size / row)) * row
    return int(min(max(size, 1), n_items))


def parse_address(value, option="--dask"):
    """Read a cluster address.

    Parameters
    ----------
    value : str
        ``local`` (one worker process per core here), ``local:N`` (N worker
        processes), ``tcp://HOST:PORT`` (or ``tls://``, ``ucx://``, ``inproc://``:
        a running scheduler), or the path of a scheduler file (``*.json``,
        as ``dask scheduler --scheduler-file`` and dask-jobqueue write it).
    option : str
        The option's name, for messages.

    Returns
    -------
    (str, object)
        ``("local", N)``, ``("address", value)`` or ``("scheduler_file", path)``.

    Raises
    ------
    ClusterError
        Naming the option and the value.
    """
    allowed = "allowed local, local:N (N >= 1 worker processes), tcp://HOST:PORT or a " \
              "scheduler file (.json)"
    text = str(value).strip()
    if text == "local":
        return "local", os.cpu_count() or 1
    if text.startswith("local:"):
        n = text[len("local:"):]
        if not n.isdigit() or int(n) < 1:
            raise ClusterError(f"{option} {value!r}: N must be a whole number >= 1 ({allowed})")
        return "local", int(n)
    match = re.match(r"^(tcp|tls|ucx|inproc)://(.+)$", text)
    if match:
        if match.group(1) in ("tcp", "tls") and not re.match(r"^\[?[^\s/]+\]?:\d+$",
                                                              match.group(2)):
            raise ClusterError(f"{option} {value!r}: expected {match.group(1)}://HOST:PORT "
                               f"({allowed})")
        return "address", text
    if text.endswith(".json"):
        path = Path(text)
        if not path.is_file():
            raise ClusterError(f"{option} {value!r}: no scheduler file there ({allowed})")
        return "scheduler_file", path
    raise ClusterError(f"{option} {value!r}: not a cluster address ({allowed})")


@contextlib.contextmanager
def connect(value, option="--dask", timeout=None):
    """A :class:`dask.distributed.Client` for a cluster address, closed on exit.

    Parameters
    ----------
    value : str
        See :func:`parse_address`. ``local:N`` starts a ``LocalCluster`` of
        N worker processes of one thread each (closed with the client); the
        tasks run numba on one thread.
    option : str
        For messages.
    timeout : str or float, optional
        Connection timeout (default Dask's ``distributed.comm.timeouts.connect``,
        30 s; set by ``DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT``).

    Yields
    ------
    dask.distributed.Client

    Raises
    ------
    ClusterError
        No dask, a bad address, or a scheduler that cannot be reached.
    """
    kind, target = parse_address(value, option)
    distributed = require_dask(option)
    extra = {} if timeout is None else {"timeout": timeout}
    with contextlib.ExitStack() as stack:
        try:
            if kind == "local":
                # No NUMBA_NUM_THREADS in the workers' environment: a spawned
                # worker may import numba (re-importing the main module) before
                # the Nanny sets it, and numba then refuses to compile with the
                # variable changed under it. The tasks set numba's threads to 1
                # (OMP, MKL and OpenBLAS get 1 thread from Dask's defaults).
                cluster = stack.enter_context(distributed.LocalCluster(
                    n_workers=target, threads_per_worker=1, processes=True,
                    dashboard_address=":0", scheduler_kwargs={"dashboard": False}))
                client = distributed.Client(cluster, **extra)
            elif kind == "scheduler_file":
                client = distributed.Client(scheduler_file=str(target), **extra)
            else:
                client = distributed.Client(target, **extra)
        except (OSError, TimeoutError, asyncio.TimeoutError) as err:
            what = "cannot start the local cluster" if kind == "local" else \
                "cannot reach the scheduler"
            raise ClusterError(f"{option} {value}: {what}: {err}") from None
        except RuntimeError as err:  # a local cluster's worker that would not start
            if kind != "local":
                raise
            cause = f" ({err.__cause__})" if err.__cause__ else ""
            raise ClusterError(f"{option} {value}: cannot start the local cluster: "
                               f"{err}{cause}") from None
        stack.enter_context(client)
        yield client
