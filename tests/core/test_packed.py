"""The integrator's flat input buffers and the regime cache's buffers.

Oracles: the arrays packed (a round trip must return them exactly), the
documented layout built with numpy from the arrays themselves, and the
cache's documented shapes and initial values.
"""

import numpy as np
import pytest

import halfcar as hc
from halfcar.simulation.simulator import Simulator
from halfcar.core.tables import CarTables, RunTables
from halfcar.core.packed import pack_inputs, unpack_inputs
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


def test_buffers_follow_the_documented_layout():
    # The oracle: the layout of halfcar.core.packed's docstring, built with
    # numpy from the arrays themselves (header, then each array C-ordered).
    for vehicle in (_car(), _car(wheels=True)):
        asm, sched, arrays = _inputs(vehicle, hc.Bump(0.05, 0.4, at=1.0))
        (minv, elem_a, elem_b, n_branch, br_k, br_c, br_f0, br_imp, has_guard, guard_row,
         obs_row, obs_value_row, offset, nominal, q0, qd0, y0, s0, sch_t, sch_axle,
         sch_height, sch_jump, sch_slope) = arrays
        real, ints = pack_inputs(*_named(arrays))
        nq, nr = offset.shape
        ne, nb = br_k.shape
        header = [nq, nr, ne, nb, obs_row.shape[0], sch_t.shape[0]]
        expected_ints = np.concatenate([header, n_branch, np.ravel(has_guard).astype(int),
                                        nominal, sch_axle]).astype(np.int64)
        expected_real = np.concatenate([np.ravel(a) for a in (
            minv, elem_a, elem_b, br_k, br_c, br_f0, br_imp, guard_row, obs_row,
            obs_value_row, offset, q0, qd0, y0, s0, sch_t, sch_height, sch_jump,
            sch_slope)])
        assert ints.dtype == np.int64 and real.dtype == np.float64
        np.testing.assert_array_equal(ints, expected_ints)
        np.testing.assert_array_equal(real, expected_real)


def test_pack_accepts_any_layout_and_dtype():
    # Fortran-ordered, int32 and float32-representable inputs pack to the
    # same buffers as the assembly's own arrays (one kernel signature).
    _, _, arrays = _inputs(_car(), hc.Step(0.05))
    car, run = _named(arrays)
    odd_car = car._replace(minv=np.asfortranarray(car.minv),
                           n_branch=car.n_branch.astype(np.int32),
                           br_guard_row=np.asfortranarray(car.br_guard_row))
    odd_run = run._replace(sch_axle=run.sch_axle.astype(np.int32))
    for a, b in zip(pack_inputs(car, run), pack_inputs(odd_car, odd_run)):
        np.testing.assert_array_equal(a, b)


def test_sections_are_views_and_a_short_buffer_is_refused():
    from halfcar.core.buffers import cut2, cut3

    buf = np.arange(14.0)
    view, after = cut2(buf, 2, 3, 4, 1)
    assert after == 14 and view.shape == (3, 4) and view.flags.c_contiguous
    np.testing.assert_array_equal(view, np.arange(2.0, 14.0).reshape(3, 4))
    view[1, 2] = -1.0  # a view: written through to the buffer
    assert buf[2 + 1 * 4 + 2] == -1.0
    with pytest.raises(ValueError, match="shorter"):
        cut3(buf, 2, 2, 2, 4, 1)  # 16 entries asked of 12
