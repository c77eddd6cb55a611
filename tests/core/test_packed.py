"""The flat-buffer entry of the integrator and the regime cache's buffers.

Oracles: the arrays packed (a round trip must return them exactly), the
integrator called on the separate arrays (the packed entry must give the
same bits), and the cache's documented shapes and initial values.
"""

import numpy as np

import halfcar as hc
from halfcar.simulation.simulator import Simulator
from halfcar.core.integrator import integrate
from halfcar.core.tables import CarTables, RunTables
from halfcar.core.metrics import ACC_SIZE, N_PARAMS
from halfcar.core.packed import (OUT_INT_HEAD, OUT_REAL_HEAD, integrate_packed, pack_inputs,
                                 unpack_inputs)
from halfcar.core.regime import (COLS_GUARD0, MAX_BRACKET_STEPS, MAX_ORDER, cache_views,
                                 new_cache_buffers)

_NAMES = ("minv", "elem_a", "elem_b", "n_branch", "br_k", "br_c", "br_f0", "br_imp",
          "br_has_guard", "br_guard_row", "obs_row", "obs_value_row", "offset",
          "nominal_branch")


def _car(wheels=False):
    front_wheel = hc.Wheel(40.0, 200000.0) if wheels else None
    rear_wheel = hc.Wheel(45.0, 200000.0) if wheels else None
    front = hc.Suspension(30000.0, hc.Damper(2400.0, 800.0), wheel=front_wheel)
    rear = hc.Suspension(36000.0, hc.Damper(2100.0, 700.0), wheel=rear_wheel)
    return hc.Vehicle(1500.0, 1.144, 1.456, front, rear, dynamic_index=1.2)


def _inputs(vehicle, road, speed=7.5, duration=2.0):
    sim = Simulator(vehicle)
    asm, sched = sim.assembly, sim.schedule(road, speed, duration)
    q0 = asm.equilibrium(sched.initial_height)
    arrays = [getattr(asm, name) for name in _NAMES] + [
        q0, np.zeros_like(q0), sched.initial_height, sched.initial_rate,
        sched.time, sched.axle, sched.height, sched.jump, sched.rate]
    return asm, sched, arrays


def _named(arrays):
    return CarTables(*arrays[:len(_NAMES)]), RunTables(*arrays[len(_NAMES):])


def test_inputs_round_trip_exactly():
    for vehicle in (_car(), _car(wheels=True)):
        _, _, arrays = _inputs(vehicle, hc.Bump(0.05, 0.4, at=1.0))
        car, run = unpack_inputs(*pack_inputs(*_named(arrays)))
        assert car._fields == _NAMES  # the assembly's tables, named alike
        views = tuple(car) + tuple(run)
        assert len(views) == len(arrays)
        for view, array in zip(views, arrays):
            assert view.shape == np.shape(array)
            np.testing.assert_array_equal(view, array)


def test_cache_buffers_shapes_initial_values_and_disjoint_sections():
    n_branch = np.array([2, 3], dtype=np.int64)
    nq, nr, n_guards, n_obs = 2, 2, 6, 2
    real, ints = new_cache_buffers(n_branch, nq, nr, n_guards, n_obs, 32)
    views = cache_views(real, ints)
    n, size, slots = 2 * nq, 2 * nq + 2 * nr + 1, 6  # 2 x 3 regimes < 32 slots
    shapes = [(6,), (slots,), (1,), (slots, size, size), (slots, n, size), (slots, n, size),
              (slots,), (slots,), (slots, 2), (slots,), (slots, n_guards), (slots, n_guards),
              (slots, n_guards, size), (slots, n_guards, size), (slots, n_guards, size),
              (slots, n_guards, size, MAX_ORDER + 1), (slots, n_obs + n, size, MAX_ORDER + 1),
              (slots, size, n * MAX_BRACKET_STEPS), (slots, size, size),
              (slots, COLS_GUARD0 + n_guards)]
    assert [v.shape for v in views] == shapes
    assert views._fields[0] == "slot_of" and views._fields[-1] == "slot_cols"
    assert np.all(views.slot_of == -1) and np.all(views.slot_regime == -1)  # nothing cached
    assert np.all(views.slot_cols == size)
    # Every section is its own memory: writing a distinct value into each
    # leaves all the others as written.
    for i, v in enumerate(views):
        v[...] = i + 1
    for i, v in enumerate(views):
        assert np.all(v == i + 1), i


def test_packed_entry_gives_the_bits_of_the_separate_arrays():
    vehicle, road = _car(), hc.Step(0.05)
    asm, sched, arrays = _inputs(vehicle, road)
    dt, n_out, capacity = 1e-3, 2001, 400
    ne = len(asm.element_names)
    n_obs = len(asm.observer_names)

    def cache():
        return new_cache_buffers(asm.n_branch, asm.n_coordinates, asm.offset.shape[1],
                                 2 * ne + n_obs, n_obs, 32)

    state_a = np.empty((n_out, 2 * asm.n_coordinates))
    out_real = np.empty(OUT_REAL_HEAD + 3 * capacity)
    out_int = np.empty(OUT_INT_HEAD + ne + 4 * capacity, dtype=np.int64)
    real, ints = cache()
    code_a = integrate_packed(*pack_inputs(*_named(arrays)), dt, n_out, 1 / 16, 64, real, ints,
                              state_a, True, np.zeros(N_PARAMS + ACC_SIZE), out_real, out_int)

    state_b = np.empty_like(state_a)
    events, event_ids = np.empty((3, capacity)), np.empty((4, capacity), dtype=np.int64)
    counts, fail_time = np.zeros(3, dtype=np.int64), np.zeros(1)
    branch_start = np.empty(ne, dtype=np.int64)
    real, ints = cache()
    code_b = integrate(*_named(arrays), dt, n_out, 1 / 16, 64, cache_views(real, ints),
                       state_b, True,
                       np.zeros(N_PARAMS), np.zeros(ACC_SIZE), branch_start, events,
                       event_ids, counts, fail_time)
    assert code_a == code_b == 0
    np.testing.assert_array_equal(state_a, state_b)
    n_ev, n_ex = counts[0], counts[1]
    assert out_int[0] == n_ev > 0 and out_int[1] == n_ex > 0
    np.testing.assert_array_equal(out_int[OUT_INT_HEAD:OUT_INT_HEAD + ne], branch_start)
    flat_events = out_real[OUT_REAL_HEAD:].reshape(3, capacity)
    flat_ids = out_int[OUT_INT_HEAD + ne:].reshape(4, capacity)
    np.testing.assert_array_equal(flat_events[0, :n_ev], events[0, :n_ev])
    np.testing.assert_array_equal(flat_events[1:, :n_ex], events[1:, :n_ex])
    np.testing.assert_array_equal(flat_ids[:2, :n_ev], event_ids[:2, :n_ev])
    np.testing.assert_array_equal(flat_ids[2:, :n_ex], event_ids[2:, :n_ex])
