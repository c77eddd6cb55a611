"""Regimes: the linear system in force while every switching element keeps
its branch, and the per-regime cache of exact maps and series rows.

Layout of the augmented state (``nq`` coordinates, ``nr`` road inputs)::

    z = [q (nq), q' (nq), y (nr), y' (nr), 1]     N = 2 nq + 2 nr + 1

Element ``e`` acts on the relative coordinate ``d_e = a_e . q + b_e . y`` with
the force ``f_e = k d_e + c d'_e + f0`` of its current branch, and pushes back
on the coordinates with ``-a_e f_e``; so in a regime
``q'' = -M^-1 sum_e a_e (k_e d_e + c_e d'_e + f0_e)``, and ``z' = Z z``.

The kernel works in coordinates relative to the road,
``q~ = q - E y`` (``E`` maps road heights to the static coordinates), i.e.
``z~ = T z``: the body then carries no large common offset, so a 1 m step
leaves round-off at the size of the motion, not of the step.
"""

import numpy as np

from .buffers import cut, cut2, cut3, cut4, section_length
from .expm import expm
from .jit import jit
from . import status as st
from .series import ROW_STRIDE, row_series, series_order
from .steps import step_powers, used_columns
from .tables import NO_REGIME, NO_SLOT, RegimeCache

#: Longest bracket in output steps: the step-power block of a regime holds
#: this many outputs.
MAX_BRACKET_STEPS = 64

# Columns of a slot's ``slot_cols`` row: how many leading entries of ``z``
# each cached product needs (the rest of its rows are exactly zero).
COLS_STEPS, COLS_GENERATOR, COLS_MAPS = 0, 1, 2
#: ``slot_cols[slot, COLS_GUARD0 + g]``: guard ``g``'s rows (value, rate, series).
COLS_GUARD0 = 3
# Columns of ``slot_order``: the series order over a bracket, and over at
# most one output step (the short steps to and from a switch).
ORDER_BRACKET, ORDER_SHORT = 0, 1


@jit(always_inline=True)
def regime_index(branch, n_branch):
    """Mixed-radix number of a branch vector (the regime's id)."""
    index = 0
    for e in range(branch.shape[0]):
        index = index * n_branch[e] + branch[e]
    return index


@jit
def assemble_generator(minv, elem_a, elem_b, offset, branch, br_k, br_c, br_f0,
                       out):
    """Fill ``out`` with the augmented generator ``Z~`` of a regime.

    In relative coordinates ``q~ = q - E y``: element ``e`` sees
    ``d = a . q~ + (a E + b) . y``, and ``y'' = 0`` within a road segment,
    so ``q~'' = q''``.

    Parameters
    ----------
    minv : ndarray, shape (nq, nq)
        Inverse mass matrix (1/kg, or 1/(kg m^2) for rotations).
    elem_a : ndarray, shape (ne, nq)
        Coordinate part of each element's relative coordinate.
    elem_b : ndarray, shape (ne, nr)
        Road part of each element's relative coordinate.
    offset : ndarray, shape (nq, nr)
        ``E``, the road offset of the relative coordinates.
    branch : ndarray of int, shape (ne,)
        Active branch of each element.
    br_k, br_c, br_f0 : ndarray, shape (ne, B)
        Stiffness (N/m), damping (N s/m) and force offset (N) per branch.
    out : ndarray, shape (N, N)
        Written in place.
    """
    nq = minv.shape[0]
    nr = elem_b.shape[1]
    ne = elem_a.shape[0]
    size = out.shape[0]
    out[:, :] = 0.0
    for i in range(nq):
        out[i, nq + i] = 1.0
    for i in range(nr):
        out[2 * nq + i, 2 * nq + nr + i] = 1.0
    # Generalised force per unit of each state entry: F = -sum_e a_e f_e.
    force = np.zeros((nq, size))
    road = np.empty(nr)
    for e in range(ne):
        b = branch[e]
        k = br_k[e, b]
        c = br_c[e, b]
        f0 = br_f0[e, b]
        for j in range(nr):
            acc = elem_b[e, j]
            for m in range(nq):
                acc += elem_a[e, m] * offset[m, j]
            road[j] = acc
        for i in range(nq):
            ai = elem_a[e, i]
            if ai == 0.0:
                continue
            for j in range(nq):
                force[i, j] -= ai * k * elem_a[e, j]
                force[i, nq + j] -= ai * c * elem_a[e, j]
            for j in range(nr):
                force[i, 2 * nq + j] -= ai * k * road[j]
                force[i, 2 * nq + nr + j] -= ai * c * road[j]
            force[i, size - 1] -= ai * f0
    for i in range(nq):
        for col in range(size):
            acc = 0.0
            for j in range(nq):
                acc += minv[i, j] * force[j, col]
            out[nq + i, col] = acc


@jit
def spectral_radius(generator, n):
    """Largest eigenvalue modulus of the mechanical block ``Z[:n, :n]`` (1/s)."""
    values = np.linalg.eigvals(generator[:n, :n].astype(np.complex128))
    rho = 0.0
    for v in values:
        if abs(v) > rho:
            rho = abs(v)
    return rho


@jit
def _store_rows(dest, slot, phi):
    """``dest[slot] = phi[:rows]`` (the mechanical rows of a map), in loops:
    a slice assignment would compile numba's shape-mismatch message."""
    for i in range(dest.shape[1]):
        for j in range(dest.shape[2]):
            dest[slot, i, j] = phi[i, j]


@jit
def fill_slot(slot, branch, minv, elem_a, elem_b, offset, br_k, br_c, br_f0,
              br_has_guard, br_guard_row, obs_row, obs_value_row,
              dt, bracket_fraction, gram_observer, cache):
    """Compute everything a regime needs and store it in cache slot ``slot``.

    All rows and the generator are in relative coordinates (guard and
    observer rows already transformed by ``T^-1``). ``cache`` is the tuple
    of :func:`cache_views`.

    The bracket, the longest interval over which guards are tested only at
    its ends, is ``h_max = bracket_fraction * 2 pi / rho`` (``rho`` the
    spectral radius): no sign change can hide inside it, whatever the
    output step. Where ``dt <= h_max`` the exact maps over one output step
    and over a bracket of ``mb = floor(h_max / dt)`` output steps are
    cached, with the step powers for the outputs inside a bracket; otherwise
    (``mb = 0``) the map over a whole sub-step ``h_max`` is, for the
    sub-steps that no output or breakpoint cuts short (the others take
    series steps).

    With ``gram_observer >= 0`` the Gram matrix of that observer's value
    over a whole bracket (or sub-step) of length ``L`` is cached too:
    ``W = S^T H S``, ``S`` its series rows, ``H_ij = L^(i+j+1) / (i+j+1)``,
    so that ``int_0^L v(tau)^2 dtau = z^T W z`` (the metrics' window
    integrals over a whole interval, :mod:`halfcar.core.metrics`).
    Returns a status code.
    """
    (_, _, _, slot_z, slot_phi_dt, slot_phi_br, slot_mb, slot_hmax,
     slot_order, slot_ng, slot_gelem, slot_gtarget, slot_grow, slot_gdrow,
     slot_gdabs, slot_gser, slot_vser, slot_steps, slot_gram, slot_cols) = cache
    nq = minv.shape[0]
    n = 2 * nq
    ne = elem_a.shape[0]
    n_obs = obs_row.shape[0]
    z_mat = slot_z[slot]
    assemble_generator(minv, elem_a, elem_b, offset, branch, br_k, br_c, br_f0,
                       z_mat)
    rho = spectral_radius(z_mat, n)
    h_max = np.inf
    if rho > 0.0:
        h_max = bracket_fraction * 2.0 * np.pi / rho
    mb = 0
    if dt <= h_max:
        # Capped: the step-power block holds MAX_BRACKET_STEPS outputs; a
        # shorter bracket is still exact.
        mb = int(min(h_max / dt, float(MAX_BRACKET_STEPS)))
    h_series = min(h_max, dt) if mb == 0 else mb * dt
    order = series_order(rho * h_series)
    if order + 1 > slot_gser.shape[3]:
        return st.SERIES_TOO_LONG
    slot_mb[slot] = mb
    slot_hmax[slot] = h_max
    # Columns the mechanical rows use: the products skip the rest.
    slot_cols[slot, COLS_GENERATOR] = used_columns(z_mat, n)
    slot_order[slot, ORDER_BRACKET] = order
    # Off the grid (after a switch) a series step ends at the next output,
    # at most dt on; with mb = 0 it is a whole sub-step, the order above.
    slot_order[slot, ORDER_SHORT] = order if mb == 0 else series_order(rho * dt)
    if mb > 0:
        phi = expm(z_mat * dt)
        _store_rows(slot_phi_dt, slot, phi)
        # The outputs inside a bracket; its end comes from the bracket map.
        step_powers(phi, n, mb - 1, slot_steps[slot])
        slot_cols[slot, COLS_STEPS] = used_columns(slot_steps[slot].T, n * (mb - 1))
        phi = expm(z_mat * (mb * dt))
        _store_rows(slot_phi_br, slot, phi)
        slot_cols[slot, COLS_MAPS] = max(used_columns(slot_phi_dt[slot], n),
                                         used_columns(slot_phi_br[slot], n))
    elif h_max < np.inf:
        # No grid inside a sub-step: the map over a whole one.
        phi = expm(z_mat * h_max)
        _store_rows(slot_phi_br, slot, phi)
        slot_cols[slot, COLS_MAPS] = used_columns(slot_phi_br[slot], n)
    # Active guards: the branch boundaries of every element, then observers.
    size = z_mat.shape[0]
    g = 0
    for e in range(ne):
        b = branch[e]
        for side in range(2):
            if br_has_guard[e, b, side]:
                slot_gelem[slot, g] = e
                slot_gtarget[slot, g] = b - 1 if side == 0 else b + 1
                for c in range(size):
                    slot_grow[slot, g, c] = br_guard_row[e, b, side, c]
                g += 1
    for o in range(n_obs):
        slot_gelem[slot, g] = -1 - o
        slot_gtarget[slot, g] = -1
        for c in range(size):
            slot_grow[slot, g, c] = obs_row[o, c]
        g += 1
    slot_ng[slot] = g
    for i in range(g):
        for col in range(size):
            acc = 0.0
            big = 0.0
            for j in range(size):
                acc += slot_grow[slot, i, j] * z_mat[j, col]
                big += abs(slot_grow[slot, i, j]) * abs(z_mat[j, col])
            slot_gdrow[slot, i, col] = acc
            slot_gdabs[slot, i, col] = big
        row_series(slot_grow[slot, i], z_mat, order, slot_gser[slot, i])
        # A damper's rate row needs the mechanical state only; an observer's
        # (absolute heave) also the road rates.
        slot_cols[slot, COLS_GUARD0 + i] = max(
            used_columns(slot_grow[slot, i:i + 1], 1),
            used_columns(slot_gdrow[slot, i:i + 1], 1),
            used_columns(slot_gser[slot, i].T, order + 1))
    for o in range(n_obs):
        row_series(obs_value_row[o], z_mat, order, slot_vser[slot, o])
    # The mechanical state entries themselves, for the short series steps.
    unit = np.zeros(size)
    for i in range(n):
        unit[:] = 0.0
        unit[i] = 1.0
        row_series(unit, z_mat, order, slot_vser[slot, n_obs + i])
    length = mb * dt if mb > 0 else h_max
    if gram_observer >= 0 and length < np.inf:
        gram(slot_vser, slot, gram_observer, order, length, slot_gram[slot])
    return st.OK


@jit
def gram(rows, slot, row, order, length, out):
    """``out = S^T H S`` for the series rows ``S = rows[slot, row]`` (by
    column, as :func:`halfcar.core.series.row_series` stores them) and
    ``H_ij = L^(i+j+1) / (i+j+1)``: ``z^T out z`` is the integral of the
    row's value squared over ``[0, L]`` from state ``z``."""
    size = out.shape[0]
    terms = order + 1
    powers = np.empty(2 * terms)
    p = length
    for k in range(2 * terms):
        powers[k] = p / (k + 1)
        p *= length
    product = np.empty((size, terms))  # S H
    for c in range(size):
        for j in range(terms):
            acc = 0.0
            for i in range(terms):
                acc += rows[slot, row, c, i] * powers[i + j]
            product[c, j] = acc
    for c in range(size):
        for d in range(size):
            acc = 0.0
            for j in range(terms):
                acc += product[c, j] * rows[slot, row, d, j]
            out[c, d] = acc


#: Longest local series a cache slot holds (the bracket keeps it near 20).
MAX_ORDER = 40
# propagate_series keeps each row's coefficients in ROW_STRIDE scratch entries.
assert ROW_STRIDE >= MAX_ORDER + 1


# Header of a regime cache's int64 buffer: its dimensions.
CACHE_HEADER = 6
_N_REGIMES, _N_SLOTS, _N_MECH, _SIZE, _N_GUARDS, _N_OBSERVERS = range(CACHE_HEADER)


#: Every section of a cache buffer starts on a multiple of this many entries
#: (64 bytes) from the buffer's start.
_ALIGN = 8


@jit
def _pad(count):
    return section_length(count, _ALIGN)


@jit
def _cache_sizes(n_regimes, n_slots, n, size, n_guards, n_observers):
    """Lengths of a regime cache's float64 and int64 buffers: the sections
    of :func:`cache_views`, in its order (it checks the totals)."""
    terms = MAX_ORDER + 1
    n_real = (_pad(n_slots * size * size) + 2 * _pad(n_slots * n * size) + _pad(n_slots)
              + 3 * _pad(n_slots * n_guards * size)
              + _pad(n_slots * n_guards * size * terms)
              + _pad(n_slots * (n_observers + n) * size * terms)
              + _pad(n_slots * size * n * MAX_BRACKET_STEPS)
              + _pad(n_slots * size * size))
    n_int = (_pad(CACHE_HEADER) + _pad(n_regimes) + _pad(n_slots) + _pad(1) + _pad(n_slots)
             + _pad(2 * n_slots) + _pad(n_slots) + 2 * _pad(n_slots * n_guards)
             + _pad(n_slots * (COLS_GUARD0 + n_guards)))
    return n_real, n_int


@jit(entry=True)
def new_cache_buffers(n_branch, n_coordinates, n_road, n_guards, n_observers, max_slots):
    """Allocate a regime cache as two flat buffers, float64 and int64.

    It stays valid for one assembly, output step and bracket fraction, and
    may be reused across runs of that combination (same results, bit for
    bit: a slot holds exactly what a fresh computation would). Two buffers
    cross the boundary from Python at the cost of two arrays, not of
    nineteen; :func:`cache_views` cuts the arrays the integrator uses.

    Returns
    -------
    real : ndarray, shape (n_real,)
    ints : ndarray of int, shape (n_int,)
        Starts with the dimensions (``CACHE_HEADER`` entries).
    """
    n_regimes = 1
    for b in n_branch:
        n_regimes *= b
    n_slots = min(n_regimes, max_slots)
    n = 2 * n_coordinates
    size = n + 2 * n_road + 1
    n_real, n_int = _cache_sizes(n_regimes, n_slots, n, size, n_guards, n_observers)
    # The float buffer is not zeroed: fill_slot writes every entry of a slot
    # that is read later (tests/core/test_regime.py runs on a buffer of NaN,
    # bit for bit). Zeroing it cost a new 4-DOF car 0.2 ms per cache (5 MB).
    real = np.empty(n_real)
    ints = np.zeros(n_int, dtype=np.int64)
    ints[_N_REGIMES] = n_regimes
    ints[_N_SLOTS] = n_slots
    ints[_N_MECH] = n
    ints[_SIZE] = size
    ints[_N_GUARDS] = n_guards
    ints[_N_OBSERVERS] = n_observers
    cache = cache_views(real, ints)
    cache.slot_of[:] = NO_SLOT        # no regime cached
    cache.slot_regime[:] = NO_REGIME  # no slot used
    cache.slot_cols[:, :] = size      # every column until filled
    return real, ints


@jit
def cache_views(real, ints):
    """The arrays of a regime cache, as views of its two buffers.

    Returns
    -------
    tuple
        ``(slot_of, slot_regime, next_slot, slot_z, slot_phi_dt,
        slot_phi_br, slot_mb, slot_hmax, slot_order, slot_ng, slot_gelem,
        slot_gtarget, slot_grow, slot_gdrow, slot_gdabs, slot_gser, slot_vser,
        slot_steps, slot_gram, slot_cols)``: ``slot_gram`` the Gram matrix of
        :func:`fill_slot`, ``slot_gdrow`` each guard's rate row
        ``row Z``, ``slot_gdabs`` the size of its terms ``|row| |Z|``
        (:mod:`halfcar.core.settle`), ``slot_steps`` the step
        powers (:mod:`halfcar.core.steps`), ``slot_vser``
        the series rows of each observer's value, then of each mechanical
        state entry (:func:`halfcar.core.series.propagate_series`), ``slot_cols``
        how many leading columns of the step powers, of the mechanical
        rows of ``slot_z``, of the two maps and of each guard's rows are
        non-zero (``COLS_*``), ``slot_order`` the series orders over a
        bracket and over one output step (``ORDER_*``).
    """
    n_regimes = ints[_N_REGIMES]
    n_slots = ints[_N_SLOTS]
    n = ints[_N_MECH]
    size = ints[_SIZE]
    n_guards = ints[_N_GUARDS]
    n_obs = ints[_N_OBSERVERS]
    terms = MAX_ORDER + 1
    n_v = n_obs + n
    width = n * MAX_BRACKET_STEPS
    at = 0
    slot_z, at = cut3(real, at, n_slots, size, size, _ALIGN)
    slot_phi_dt, at = cut3(real, at, n_slots, n, size, _ALIGN)
    slot_phi_br, at = cut3(real, at, n_slots, n, size, _ALIGN)
    slot_hmax, at = cut(real, at, n_slots, _ALIGN)
    slot_grow, at = cut3(real, at, n_slots, n_guards, size, _ALIGN)
    slot_gdrow, at = cut3(real, at, n_slots, n_guards, size, _ALIGN)
    slot_gdabs, at = cut3(real, at, n_slots, n_guards, size, _ALIGN)
    slot_gser, at = cut4(real, at, n_slots, n_guards, size, terms, _ALIGN)
    slot_vser, at = cut4(real, at, n_slots, n_v, size, terms, _ALIGN)
    slot_steps, at = cut3(real, at, n_slots, size, width, _ALIGN)
    slot_gram, at = cut3(real, at, n_slots, size, size, _ALIGN)
    assert at == real.shape[0]
    at = _pad(CACHE_HEADER)
    slot_of, at = cut(ints, at, n_regimes, _ALIGN)
    slot_regime, at = cut(ints, at, n_slots, _ALIGN)
    next_slot, at = cut(ints, at, 1, _ALIGN)
    slot_mb, at = cut(ints, at, n_slots, _ALIGN)
    slot_order, at = cut2(ints, at, n_slots, 2, _ALIGN)
    slot_ng, at = cut(ints, at, n_slots, _ALIGN)
    slot_gelem, at = cut2(ints, at, n_slots, n_guards, _ALIGN)
    slot_gtarget, at = cut2(ints, at, n_slots, n_guards, _ALIGN)
    slot_cols, at = cut2(ints, at, n_slots, COLS_GUARD0 + n_guards, _ALIGN)
    assert at == ints.shape[0]
    return RegimeCache(slot_of, slot_regime, next_slot, slot_z, slot_phi_dt, slot_phi_br,
                       slot_mb, slot_hmax, slot_order, slot_ng, slot_gelem, slot_gtarget,
                       slot_grow, slot_gdrow, slot_gdabs, slot_gser, slot_vser, slot_steps,
                       slot_gram, slot_cols)
