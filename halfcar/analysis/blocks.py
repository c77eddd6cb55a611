"""Blocks of designs on parallel threads: the one runner of the sweeps.

A sweep kernel runs a block of designs without the GIL; the blocks go to as
many Python threads as numba's thread count (``NUMBA_NUM_THREADS``,
``numba.set_num_threads``: one in a Dask task). Designs differ in cost, so
the threads take small blocks as they finish, not fixed shares.
"""

import concurrent.futures

import numba


def block_ranges(n, per_block):
    """``[(lo, hi), ...]`` covering ``range(n)`` in blocks of ``per_block``."""
    return [(lo, min(lo + per_block, n)) for lo in range(0, n, per_block)]


def thread_count(n):
    """Threads for ``n`` designs: numba's thread count, at most ``n``."""
    return min(numba.get_num_threads(), n)


def run_blocks(run_block, ranges, n_threads):
    """Call ``run_block(lo, hi)`` for each range on ``n_threads`` threads;
    yields each call's return value in the order the blocks finish."""
    if n_threads <= 1:
        for lo, hi in ranges:
            yield run_block(lo, hi)
        return
    with concurrent.futures.ThreadPoolExecutor(n_threads, "halfcar-sweep") as pool:
        futures = [pool.submit(run_block, lo, hi) for lo, hi in ranges]
        try:
            for future in concurrent.futures.as_completed(futures):
                yield future.result()
        finally:
            # Interrupted (Ctrl-C, an error, the caller stops): the blocks
            # not started are dropped; the running ones finish (a kernel
            # cannot be stopped) within a block's time.
            for future in futures:
                future.cancel()
