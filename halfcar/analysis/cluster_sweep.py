"""Sweeps on a Dask cluster: ``halfcar.sweep(..., client=...)`` and
``halfcar sweep --dask``.

The designs of a sweep are indexed ``0 .. N-1`` over the flattened grid
(third axis, stiffness ratio, speed), speed varying fastest: design ``i`` is
row ``i // S`` (the car of third value ``row // K`` and ratio ``row % K``) at
speed ``i % S``. A task is an index range; its worker rebuilds the cars of
the range from the base vehicle, road and axes (:class:`SweepChunks`, a few
hundred bytes to a few kB) with :func:`halfcar.analysis.sweep.design` and
runs them with :func:`halfcar.analysis.sweep.run_designs`, exactly as the
local sweep does. The chunks go through :func:`halfcar.analysis.distributed.map_chunks`
(store, resume, retries, progress) and merge into the usual
:class:`~halfcar.analysis.sweep.SweepResult`, bit-identical to the local
run (each design's metrics depend on that design alone: the default chunks
are whole rows of speeds, run in the local order; other chunk sizes split a
row, which the tests check gives the same bits).
"""

import time
from dataclasses import dataclass

import numpy as np

from halfcar import _version
from halfcar.analysis.distributed import (ChunkStore, default_chunk_size, fingerprint, map_chunks,
                                          require_dask)
from halfcar.analysis.sweep import METRICS, SweepResult, design, run_designs
from halfcar.model.road import Road
from halfcar.model.vehicle import Vehicle


@dataclass(frozen=True, eq=False)
class SweepChunks:
    """The task function of a sweep: designs ``[lo, hi)`` rebuilt from the
    sweep's parameters and run.

    Attributes
    ----------
    vehicle : Vehicle
    road : Road
    speeds : ndarray, shape (S,)
    ratios : ndarray, shape (K,)
    third_name : str or None
    third_values : ndarray, shape (N3,)
    duration, event_window, residual_window : float
    peak_band : float
    keep_damping_ratio : bool
    """

    vehicle: Vehicle
    road: Road
    speeds: np.ndarray
    ratios: np.ndarray
    third_name: object
    third_values: np.ndarray
    duration: float
    event_window: float
    residual_window: float
    peak_band: float
    keep_damping_ratio: bool

    @property
    def n_designs(self):
        return self.third_values.size * self.ratios.size * self.speeds.size

    def car(self, row):
        """The car of grid row ``row`` (third index ``row // K``, ratio ``row % K``)."""
        i3, ik = divmod(int(row), self.ratios.size)
        return design(self.vehicle, self.ratios[ik], self.third_name, self.third_values[i3],
                      self.keep_damping_ratio)

    def blocks(self, lo, hi):
        """``[lo, hi)`` as rectangles ``(row_lo, row_hi, speed_lo, speed_hi)``
        of the (rows, speeds) grid, in index order: a partial first row,
        whole rows, a partial last row."""
        s = self.speeds.size
        out = []
        r, j = divmod(lo, s)
        if j:
            end = min(s, j + hi - lo)
            out.append((r, r + 1, j, end))
            lo += end - j
            r += 1
        full = (hi - lo) // s
        if full:
            out.append((r, r + full, 0, s))
            r += full
        tail = hi - lo - full * s
        if tail:
            out.append((r, r + 1, 0, tail))
        return out

    def __call__(self, lo, hi):
        metrics, status, flags = [], [], []
        for r0, r1, j0, j1 in self.blocks(lo, hi):
            cars = [self.car(r) for r in range(r0, r1)]
            grid = np.broadcast_to(self.speeds[j0:j1], (len(cars), j1 - j0))
            out, st, fl = run_designs(cars, self.road, grid, self.duration, self.event_window,
                                      self.residual_window, self.peak_band, progress=False)
            metrics.append(out.reshape(-1, out.shape[-1]))
            status.append(st.reshape(-1))
            flags.append(fl.reshape(-1))
        return {"metrics": np.concatenate(metrics), "status": np.concatenate(status),
                "flags": np.concatenate(flags)}


def sweep_fingerprint(chunks):
    """The fingerprint of a sweep (:func:`~halfcar.analysis.distributed.fingerprint`
    of its parameters and halfcar's version): a resume takes up only the
    chunks of the same sweep computed by the same halfcar."""
    return fingerprint(("halfcar-sweep", _version.__version__, chunks))


def sweep_on_cluster(client, vehicle, road, speeds, ratios, third_name, third_values,
                     duration, event_window, residual_window, peak_band, keep_damping_ratio,
                     progress=None, store=None, resume=False, chunk_size=None):
    """Run a validated sweep on a Dask cluster (``halfcar.sweep(..., client=...)``).

    Parameters
    ----------
    client : dask.distributed.Client
    vehicle, road, speeds, ratios, third_name, third_values, duration, event_window,
    residual_window, peak_band, keep_damping_ratio
        As :func:`halfcar.analysis.sweep.sweep` has validated them.
    progress : bool, callable or None
        As :func:`~halfcar.analysis.sweep.sweep` (None: a bar on stderr for
        more than 20 000 designs).
    store : ChunkStore, path-like or None
        The chunk store (None: a temporary one, no resume).
    resume : bool
    chunk_size : int or None
        Designs per task (None: :func:`~halfcar.analysis.distributed.default_chunk_size`,
        whole rows of speeds).

    Returns
    -------
    SweepResult
    """
    require_dask("halfcar.sweep(client=...)")
    chunks = SweepChunks(vehicle, road, np.asarray(speeds, dtype=float),
                         np.asarray(ratios, dtype=float), third_name,
                         np.asarray(third_values, dtype=float), duration, event_window,
                         residual_window, peak_band, keep_damping_ratio)
    n = chunks.n_designs
    if progress is None:
        progress = n > 20000
    if store is not None and not isinstance(store, ChunkStore):
        store = ChunkStore(store)
    if chunk_size is None:
        chunk_size = default_chunk_size(n, sum(client.nthreads().values()), chunks.speeds.size)
    else:
        chunk_size = int(chunk_size)
        if chunk_size < 1:
            raise ValueError(f"chunk_size = {chunk_size}: must be an integer >= 1 (designs)")
    t0 = time.perf_counter()
    merged = map_chunks(client, chunks, n, chunk_size, store, sweep_fingerprint(chunks),
                        resume=resume, progress=progress, what="sweep")
    seconds = time.perf_counter() - t0
    shape = (chunks.third_values.size, chunks.ratios.size, chunks.speeds.size)
    out = merged["metrics"]
    metrics = {m: out[:, i].reshape(shape) for i, m in enumerate(METRICS)}
    return SweepResult(chunks.speeds, chunks.ratios, third_name, chunks.third_values, metrics,
                       merged["status"].reshape(shape), merged["flags"].reshape(shape),
                       vehicle, road, duration, event_window, residual_window, peak_band,
                       keep_damping_ratio, seconds)
