"""The run's pool of maps for interval lengths that recur, and its index.

Road breakpoints equally spaced in distance give the intervals between the
front's breakpoints, the rear's and the output grid a few hundred lengths,
bit for bit, over and over. The integrator (:mod:`halfcar.core.integrator`)
keeps two rings of keys ``(length, regime)``, each ``capacity`` entries,
oldest out: the lengths seen once, and the lengths seen twice, which get a
map ``exp(Z h)`` of their own (the pool); a later interval of exactly that
length in that regime is then one product with its map, not a series.

Each ring has an index: an open-addressing hash table on the exact length
(its float64 bits) and the regime, at most half full, so a lookup takes a
probe or two. A scan of the ring, as before, cost more than the series it
saved once the ring was large enough to hold a long random road's
recurring lengths (measured: 64 entries was the best a scan allowed; the
index makes any capacity cost the same). The rings make exactly the
decisions a scan would: the same keys found, the same slots filled and
forgotten (``tests/core/test_pool.py`` holds them to a scan).

The pool lives for one run only, so a run's result never depends on the
runs before it.
"""

import math

import numpy as np

from .jit import jit
from .tables import NO_REGIME

#: Index entries: never used, and a removed key (a probe goes on past it).
EMPTY, GONE = -1, -2
#: Entries of a ring's ``state``: the next slot to fill (the oldest), the
#: removed marks in the index.
NEXT, N_GONE = 0, 1
STATE_SIZE = 2

#: Ring capacity: the least, and the most (at 256 the 60 s class C road of
#: ``benchmarks/random_road.py`` keeps every length it sees twice).
MIN_CAPACITY, MAX_CAPACITY = 32, 256
#: Breakpoints per ring entry before the capacity doubles.
BREAKPOINTS_PER_ENTRY = 64


@jit(always_inline=True)
def ring_capacity(n_breakpoints):
    """Entries per ring for a run of ``n_breakpoints`` road breakpoints:
    32 (a step or a bump: the rings then cost what they did at a fixed 32),
    doubled while the schedule has more than 64 breakpoints per entry, up
    to 256."""
    capacity = MIN_CAPACITY
    while capacity < MAX_CAPACITY and BREAKPOINTS_PER_ENTRY * capacity < n_breakpoints:
        capacity *= 2
    return capacity


@jit(always_inline=True)
def index_size(capacity):
    """Entries of a ring's index: the least power of two of at least four
    per ring entry (with the removed marks bounded by the capacity, the
    index stays at most half full, and a probe always meets an empty entry)."""
    size = 4
    while size < 4 * capacity:
        size *= 2
    return size


@jit(always_inline=True)
def _key_hash(length, regime, mask):
    """Index position of the key ``(length, regime)``: from the exact bits of
    ``length > 0`` (mantissa and exponent, by ``frexp``) and the regime."""
    mantissa, exponent = math.frexp(length)
    x = np.int64(mantissa * 9007199254740992.0)  # the 53 bits, exactly
    x = x ^ (np.int64(exponent) << 53) ^ (np.int64(regime) * np.int64(0x9E3779B1))
    x = x ^ (x >> 29)
    x = x ^ (x >> 13)
    return x & mask


@jit(always_inline=True)
def ring_find(keys_h, keys_regime, index, length, regime):
    """The slot holding the key ``(length, regime)``, or -1."""
    mask = index.shape[0] - 1
    i = _key_hash(length, regime, mask)
    found = -1
    probes = 0
    # An index at most half full always has an empty entry: the bound on the
    # probes only keeps a broken index from hanging the kernel.
    while probes <= mask:
        s = index[i]
        if s == EMPTY:
            probes = mask + 1
        elif s >= 0 and keys_h[s] == length and keys_regime[s] == regime:
            found = s
            probes = mask + 1
        else:
            i = (i + 1) & mask
            probes += 1
    return found


@jit(always_inline=True)
def _link(keys_h, keys_regime, index, state, slot):
    """Index the key in ``slot`` (not in the index yet)."""
    mask = index.shape[0] - 1
    i = _key_hash(keys_h[slot], keys_regime[slot], mask)
    probes = 0
    while index[i] >= 0 and probes <= mask:
        i = (i + 1) & mask
        probes += 1
    if index[i] < 0:
        if index[i] == GONE:
            state[N_GONE] -= 1
        index[i] = slot


@jit(always_inline=True)
def _unlink(keys_h, keys_regime, index, state, slot):
    """Remove the key in ``slot`` from the index (it is there)."""
    mask = index.shape[0] - 1
    i = _key_hash(keys_h[slot], keys_regime[slot], mask)
    probes = 0
    while index[i] != slot and probes <= mask:
        i = (i + 1) & mask
        probes += 1
    if index[i] == slot:
        index[i] = GONE
        state[N_GONE] += 1


@jit(always_inline=True)
def _reindex(keys_h, keys_regime, index, state):
    """Build the index afresh from the ring (no removed marks left)."""
    for i in range(index.shape[0]):
        index[i] = EMPTY
    state[N_GONE] = 0
    for slot in range(keys_h.shape[0]):
        if keys_regime[slot] != NO_REGIME:
            _link(keys_h, keys_regime, index, state, slot)


@jit(always_inline=True)
def ring_reset(keys_h, keys_regime, index, state):
    """An empty ring (every slot free, the index empty)."""
    for slot in range(keys_h.shape[0]):
        keys_h[slot] = 0.0
        keys_regime[slot] = NO_REGIME
    for i in range(index.shape[0]):
        index[i] = EMPTY
    for i in range(STATE_SIZE):
        state[i] = 0


@jit(always_inline=True)
def ring_drop(keys_h, keys_regime, index, state, slot):
    """Forget the key in ``slot``; the slot keeps its place in the ring's
    order (it is filled again when its turn comes)."""
    _unlink(keys_h, keys_regime, index, state, slot)
    keys_regime[slot] = NO_REGIME
    if state[N_GONE] > keys_h.shape[0]:
        _reindex(keys_h, keys_regime, index, state)


@jit(always_inline=True)
def ring_put(keys_h, keys_regime, index, state, length, regime):
    """Store the key ``(length, regime)`` (not in the ring) in the ring's
    oldest slot, forgetting what that slot held; returns the slot."""
    slot = state[NEXT]
    state[NEXT] = (slot + 1) % keys_h.shape[0]
    if keys_regime[slot] != NO_REGIME:
        _unlink(keys_h, keys_regime, index, state, slot)
    keys_h[slot] = length
    keys_regime[slot] = regime
    _link(keys_h, keys_regime, index, state, slot)
    if state[N_GONE] > keys_h.shape[0]:
        _reindex(keys_h, keys_regime, index, state)
    return slot
