"""Road profiles and their schedule in time (rear delayed by l / v)."""

import numpy as np
import pytest

import halfcar as hc
from halfcar.model.road import schedule


def test_step_schedule_delays_rear_by_wheelbase_over_speed():
    s = schedule(hc.Step(0.05, at=1.0), 10.0, 2.6, 5.0)
    np.testing.assert_allclose(s.time, [0.1, 0.36], rtol=1e-15)
    np.testing.assert_array_equal(s.axle, [0, 1])
    np.testing.assert_array_equal(s.jump, [0.05, 0.05])
    np.testing.assert_array_equal(s.initial_height, [0.0, 0.0])


def test_ramp_schedule_rates():
    s = schedule(hc.Ramp(0.1, 2.0), 5.0, 2.5, 10.0)
    np.testing.assert_allclose(s.time, [0.0, 0.4, 0.5, 0.9], rtol=1e-15)
    np.testing.assert_array_equal(s.axle, [0, 0, 1, 1])
    # 0.1 m over 2 m at 5 m/s: 0.25 m/s while on the ramp, 0 after.
    np.testing.assert_allclose(s.rate, [0.25, 0.0, 0.25, 0.0], rtol=1e-15)
    np.testing.assert_array_equal(s.jump, [0.0, 0.0, 0.0, 0.0])


def test_road_already_under_the_car_at_start():
    s = schedule(hc.Ramp(0.1, 2.0, at=-2.0), 10.0, 2.6, 5.0)
    # Front at the top of the ramp (still climbing at 0-), rear before it.
    np.testing.assert_allclose(s.initial_height, [0.1, 0.0])
    np.testing.assert_allclose(s.initial_rate, [0.5, 0.0])
    np.testing.assert_allclose(s.time, [0.0, 0.06, 0.26], atol=1e-15)
    np.testing.assert_array_equal(s.axle, [0, 1, 1])


def test_schedule_drops_breakpoints_after_duration():
    s = schedule(hc.Step(1.0, at=100.0), 10.0, 2.6, 5.0)
    assert s.time.size == 0


def test_bump_is_half_cosine():
    bump = hc.Bump(0.08, 0.5, at=1.0)
    s, h = bump.points()
    x = np.linspace(1.0, 1.5, 1001)
    exact = 0.04 * (1.0 - np.cos(2 * np.pi * (x - 1.0) / 0.5))
    # Chord error bound h (pi/n)^2 / 2 at n = 256 segments.
    assert np.max(np.abs(bump.height_at(x) - exact)) <= 0.08 * (np.pi / 256) ** 2 / 2
    assert h[0] == 0.0 and h[-1] == 0.0 and h.max() == pytest.approx(0.08)


def test_profile_interpolation_and_jump():
    p = hc.Profile([0.0, 1.0, 1.0, 2.0], [0.0, 0.1, 0.3, 0.3])
    np.testing.assert_allclose(p.height_at([-1.0, 0.5, 1.0, 1.5, 9.0]),
                               [0.0, 0.05, 0.3, 0.3, 0.3])
    s = schedule(p, 1.0, 0.5, 10.0)
    front = s.axle == 0
    np.testing.assert_allclose(s.jump[front], [0.0, 0.2, 0.0])


@pytest.mark.parametrize("make, words", [
    (lambda: hc.Step(float("nan")), ["Step.height", "nan", "m"]),
    (lambda: hc.Ramp(0.1, 0.0), ["Ramp.length", "0.0", "m", "> 0"]),
    (lambda: hc.Bump(0.1, -1.0), ["Bump.length", "-1.0"]),
    (lambda: hc.Bump(0.1, 1.0, segments=1), ["Bump.segments", ">= 2"]),
    (lambda: hc.Profile([0.0, 2.0, 1.0], [0, 0, 0]), ["Profile.distance[2]", "nondecreasing"]),
    (lambda: hc.Profile([0.0, 1.0], [0.0]), ["2 points", "height has 1"]),
    (lambda: hc.Profile([0.0, 1.0], [0.0, float("nan")]), ["Profile.height[1]", "nan"]),
    (lambda: hc.Profile([0.0, 1.0, 1.0, 1.0], [0, 0, 1, 2]), ["repeat only once"]),
    (lambda: hc.Profile([], []), ["at least one point"]),
])
def test_bad_roads(make, words):
    with pytest.raises(ValueError) as err:
        make()
    for word in words:
        assert word in str(err.value)
