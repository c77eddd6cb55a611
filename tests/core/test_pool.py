"""The run's pool of maps (halfcar.core.pool): its rings decide as a scan would.

Oracle: the integrator's policy written out in plain Python over two rings
scanned entry by entry (as the integrator did before the rings had an
index): a key found in the map ring is a hit; one found in the seen ring is
moved to the map ring's oldest slot; any other is put in the seen ring's
oldest slot. The indexed rings must give the same kind of step and the same
slot at every step, for every capacity, with many evictions and rebuilds of
the index; exact equality, no tolerance.
"""

import numba
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from halfcar.core.pool import (MAX_CAPACITY, MIN_CAPACITY, N_GONE, STATE_SIZE, index_size,
                               ring_capacity, ring_drop, ring_find, ring_put, ring_reset)

HIT, PROMOTED, NEW = 0, 1, 2


@numba.njit(cache=False)  # never cached: numba would not see a change to halfcar.core.pool
def _indexed(lengths, regimes, capacity, kind, slot, live):
    """The policy on the indexed rings: per step its kind and slot, the
    keys live in each ring's index afterwards, and the most removed marks
    left in either index."""
    pool_h = np.empty(capacity)
    pool_r = np.empty(capacity, dtype=np.int64)
    pool_i = np.empty(index_size(capacity), dtype=np.int64)
    pool_s = np.empty(STATE_SIZE, dtype=np.int64)
    seen_h = np.empty(capacity)
    seen_r = np.empty(capacity, dtype=np.int64)
    seen_i = np.empty(index_size(capacity), dtype=np.int64)
    seen_s = np.empty(STATE_SIZE, dtype=np.int64)
    ring_reset(pool_h, pool_r, pool_i, pool_s)
    ring_reset(seen_h, seen_r, seen_i, seen_s)
    for k in range(lengths.shape[0]):
        h = lengths[k]
        reg = regimes[k]
        kind[k] = HIT
        hit = ring_find(pool_h, pool_r, pool_i, h, reg)
        if hit < 0:
            seen = ring_find(seen_h, seen_r, seen_i, h, reg)
            if seen >= 0:
                kind[k] = PROMOTED
                hit = ring_put(pool_h, pool_r, pool_i, pool_s, h, reg)
                ring_drop(seen_h, seen_r, seen_i, seen_s, seen)
            else:
                kind[k] = NEW
                hit = ring_put(seen_h, seen_r, seen_i, seen_s, h, reg)
        slot[k] = hit
        live[k, 0] = np.count_nonzero(pool_i >= 0)  # the keys the index holds
        live[k, 1] = np.count_nonzero(seen_i >= 0)
        live[k, 2] = max(pool_s[N_GONE], seen_s[N_GONE])


def scanned(lengths, regimes, capacity):
    """The policy on two scanned rings, in plain Python (the oracle)."""
    pool_h, pool_r, pool_next = [0.0] * capacity, [-1] * capacity, 0
    seen_h, seen_r, seen_next = [0.0] * capacity, [-1] * capacity, 0
    kinds, slots, live = [], [], []
    for h, reg in zip(lengths.tolist(), regimes.tolist()):
        hit = next((p for p in range(capacity) if pool_h[p] == h and pool_r[p] == reg), -1)
        kind = HIT
        if hit < 0:
            seen = next((p for p in range(capacity) if seen_h[p] == h and seen_r[p] == reg), -1)
            if seen >= 0:
                kind, hit = PROMOTED, pool_next
                pool_next = (pool_next + 1) % capacity
                pool_h[hit], pool_r[hit] = h, reg
                seen_r[seen] = -1
            else:
                kind, hit = NEW, seen_next
                seen_next = (seen_next + 1) % capacity
                seen_h[hit], seen_r[hit] = h, reg
        kinds.append(kind)
        slots.append(hit)
        live.append((sum(r >= 0 for r in pool_r), sum(r >= 0 for r in seen_r)))
    return np.array(kinds), np.array(slots), np.array(live)


def check(lengths, regimes, capacity):
    lengths = np.asarray(lengths, dtype=np.float64)
    regimes = np.asarray(regimes, dtype=np.int64)
    n = lengths.size
    kind, slot = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    live = np.empty((n, 3), dtype=np.int64)
    _indexed(lengths, regimes, capacity, kind, slot, live)
    ref_kind, ref_slot, ref_live = scanned(lengths, regimes, capacity)
    np.testing.assert_array_equal(kind, ref_kind)
    np.testing.assert_array_equal(slot, ref_slot)
    np.testing.assert_array_equal(live[:, :2], ref_live)
    # The index is rebuilt before its removed marks pass the capacity: with
    # the live keys it stays at most half full, so a probe meets an empty entry.
    assert live[:, 2].max() <= capacity
    return kind


# Lengths that recur, some a float apart (the rings compare exact bits), and
# fresh ones; a few regimes.
_RECURRING = [1e-3, np.nextafter(1e-3, 1.0), np.nextafter(1e-3, 0.0), 2.5e-4, 7.5e-4,
              0.052, 1.0, 3.0e-7]
KEYS = st.tuples(st.one_of(st.sampled_from(_RECURRING),
                           st.floats(1e-9, 1.0, allow_nan=False, allow_infinity=False)),
                 st.integers(0, 3))


@settings(max_examples=60, deadline=None)
@given(keys=st.lists(KEYS, min_size=1, max_size=300),
       capacity=st.sampled_from([1, 2, 3, 5, 8, 32]))
def test_the_rings_decide_as_a_scan_would(keys, capacity):
    lengths, regimes = zip(*keys)
    check(lengths, regimes, capacity)


def test_a_long_churn_rebuilds_the_index_and_still_agrees():
    # 20 000 steps over 24 keys at capacity 8: the rings evict all the time,
    # the removed marks pass the capacity again and again (the index is
    # rebuilt), and every kind of step happens thousands of times.
    rng = np.random.default_rng(8608)
    lengths = rng.choice(rng.uniform(1e-4, 1e-3, 12), 20_000)
    regimes = rng.integers(0, 2, 20_000)
    kind = check(lengths, regimes, 8)
    assert np.all(np.bincount(kind, minlength=3) > 2000), np.bincount(kind)


def test_capacity_grows_with_the_schedule():
    # 32 for a step or a bump (as before the rings had an index), doubled per
    # 64 breakpoints an entry would hold, at most 256.
    assert [ring_capacity(n) for n in (0, 2, 2048)] == [MIN_CAPACITY] * 3
    assert [ring_capacity(n) for n in (2049, 4096, 4097, 8193, 53_734)] == [64, 64, 128, 256,
                                                                           MAX_CAPACITY]
    for capacity in (1, 2, 3, 32, 33, 256):
        size = index_size(capacity)
        assert size >= 4 * capacity and size & (size - 1) == 0
