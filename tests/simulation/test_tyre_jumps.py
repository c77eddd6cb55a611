"""Damped push-only tyres over road jumps (steps up and down).

Rule (coded by each oracle itself): the tyre damping passes an impulse only
over the part of an upward jump where the tyre is compressed, ``mu du' =
ct (max(0, c + h) - max(0, c))`` with ``c`` its compression before the
jump; a downward jump passes none (the tyre would have to pull).

Oracles: tests/oracles/scipy_reference_4dof.py and the generic
tests/oracles/pitch_plane.py (both solve_ivp DOP853 at rtol 1e-12).
Tolerance: 1e-8 of the step on body and wheel heave; the wheel velocity
jump at the step against the rule itself to 1e-12 relative.
"""

import numpy as np
import pytest

import halfcar as hc

from ..oracles.pitch_plane import Corner, DamperLaw, simulate_oracle
from ..oracles.scipy_reference_4dof import simulate_reference_4dof, static_tyre_loads

M, A1, A2, DI = 1500.0, 1.144, 1.456, 1.1
MU, KT, CT = (40.0, 45.0), 2.0e5, 400.0
K, EXT, COMP = (32000.0, 38000.0), (2600.0, 2400.0), (1000.0, 900.0)


def car():
    return hc.Vehicle(M, A1, A2, *(hc.Suspension(K[i], hc.Damper(EXT[i], COMP[i]),
                                                 wheel=hc.Wheel(MU[i], KT, CT))
                                   for i in range(2)), dynamic_index=DI)


def run_both(distance, height, speed, duration=1.5, dt=5e-4):
    res = hc.simulate(car(), hc.Profile(distance, height), speed, duration, dt)
    l = A1 + A2
    s, h = np.asarray(distance, float), np.asarray(height, float)
    ref4 = simulate_reference_4dof(M, A1, A2, np.sqrt(DI * A1 * A2), MU, K, EXT, COMP,
                                   [KT, KT], [CT, CT], [s / speed, (s + l) / speed], [h, h],
                                   res.t)
    corners = [Corner(K[i], DamperLaw.bilinear(EXT[i], COMP[i]), (MU[i], KT, CT))
               for i in range(2)]
    ref = simulate_oracle(M, A1, A2, DI * A1 * A2, *corners, s, h, speed, res.t)
    scale = np.max(np.abs(h))
    body = np.column_stack([res.front, res.rear])
    for oracle in (ref4, ref):
        assert np.max(np.abs(body - oracle["x"])) <= 1e-8 * scale
        assert np.max(np.abs(res.wheel - oracle["u"])) <= 1e-8 * scale
    return res


def velocity_jump(res, time):
    """Front wheel velocity just after minus just before ``time`` (an output)."""
    k = int(np.argmin(np.abs(res.t - time)))
    assert res.t[k] == pytest.approx(time, abs=1e-12)
    return res.wheel_velocity[k, 0] - res.wheel_velocity[k - 1, 0], k


def test_upward_step_in_contact_passes_ct_h():
    speed, at, h = 10.0, 1.0, 0.02
    res = run_both([0.0, at, at, 30.0], [0.0, 0.0, h, h], speed)
    # The step lands on an output: the wheel velocity there is after the jump.
    jump, k = velocity_jump(res, at / speed)
    # One output step before it the wheel was at rest; after, ct h / mu plus
    # what the tyre spring did in one step (small): bounded tightly.
    assert res.wheel_velocity[k, 0] == pytest.approx(CT * h / MU[0], rel=1e-12)
    assert res.contact[k, 0]


def test_downward_step_in_contact_passes_nothing():
    speed, at, h = 10.0, 1.0, -0.02  # less than the static deflection: stays in contact
    deflection = static_tyre_loads(M, A1, A2, MU)[0] / KT
    assert abs(h) < deflection
    res = run_both([0.0, at, at, 30.0], [0.0, 0.0, h, h], speed)
    k = int(np.argmin(np.abs(res.t - at / speed)))
    assert res.wheel_velocity[k, 0] == 0.0  # no pulling impulse
    assert res.contact[k, 0]


def test_downward_step_beyond_the_deflection_lifts_off_at_once():
    speed, at, h = 10.0, 1.0, -0.06
    deflection = static_tyre_loads(M, A1, A2, MU)[0] / KT
    assert abs(h) > deflection
    res = run_both([0.0, at, at, 30.0], [0.0, 0.0, h, h], speed)
    k = int(np.argmin(np.abs(res.t - at / speed)))
    assert not res.contact[k, 0] and res.tyre_force[k, 0] == 0.0
    assert res.wheel_velocity[k, 0] == 0.0
    lift = [e for e in res.events if e.element == "tyre" and e.axle == "front"]
    assert lift[0].time == at / speed and lift[0].branch == "airborne"


def test_airborne_wheel_hit_by_a_step_gets_the_overlap_only():
    # A deep short pothole: the front wheel drops in (airborne), and the
    # far edge hits it before it lands; the impulse is ct times the overlap.
    speed, depth = 12.0, 0.08
    s = [0.0, 1.0, 1.0, 1.08, 1.08, 30.0]
    h = [0.0, 0.0, -depth, -depth, 0.0, 0.0]
    res = run_both(s, h, speed, duration=1.2, dt=1e-4)
    t_edge = 1.08 / speed  # = 0.09 s, an output time (after the jump)
    k = int(round(t_edge / 1e-4))
    assert res.t[k] == pytest.approx(t_edge, abs=1e-15)
    assert not res.contact[k - 1, 0]  # in the air just before the edge
    assert res.contact[k, 0]          # the road came up into the tyre
    # The oracles agree (run_both); here the rule itself on halfcar's output:
    # the compression just before the edge, from the wheel (continuous) and
    # the road in the hole.
    load = static_tyre_loads(M, A1, A2, MU)[0]
    compression = load / KT - (res.wheel[k, 0] + depth)
    overlap = max(0.0, compression + depth) - max(0.0, compression)
    assert 0.0 < overlap < depth
    # The free flight's velocity at the edge, extrapolated from the two
    # outputs before it (error ~ dt^2 times the jerk: far below 1e-3 of it).
    v_before = 2.0 * res.wheel_velocity[k - 1, 0] - res.wheel_velocity[k - 2, 0]
    assert res.wheel_velocity[k, 0] - v_before == pytest.approx(CT * overlap / MU[0], rel=1e-3)
