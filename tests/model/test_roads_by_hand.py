"""Road profiles against hand-worked heights, edges and refusals.

Every value here is worked by hand from the definitions in
halfcar/model/road.py's docstrings: piecewise-linear heights, a repeated
distance is a jump taking the later height (right-continuous), constant
before the first point and after the last.
"""

import math

import numpy as np
import pytest

import halfcar as hc
from halfcar.model import road as rd


# --- heights ---------------------------------------------------------------

def test_height_at_a_jump_at_the_last_point_takes_the_later_height():
    p = hc.Profile([0.0, 1.0, 1.0], [0.0, 0.1, 0.3])
    np.testing.assert_array_equal(p.height_at([0.5, 1.0, 2.0]), [0.05, 0.3, 0.3])
    p = hc.Profile([0.0, 1.0, 1.0, 2.0, 2.0], [0.0, 0.1, 0.3, 0.3, 0.5])
    np.testing.assert_array_equal(p.height_at([1.0, 1.5, 2.0, 2.5]), [0.3, 0.3, 0.5, 0.5])


def test_height_at_a_jump_at_the_first_point_and_before_it():
    p = hc.Profile([1.0, 1.0, 2.0], [0.0, 0.3, 0.3])
    np.testing.assert_array_equal(p.height_at([0.0, 1.0, 1.5, 3.0]), [0.0, 0.3, 0.3, 0.3])
    step = hc.Step(0.1, at=2.0)
    np.testing.assert_array_equal(step.height_at([1.0, 2.0, 3.0]), [0.0, 0.1, 0.1])


def test_height_at_any_shape_and_integers():
    ramp = hc.Ramp(0.2, 2.0, at=1.0)
    assert ramp.height_at(2) == pytest.approx(0.1, rel=1e-15)
    assert np.shape(ramp.height_at(2.0)) == ()
    got = ramp.height_at([[0, 1], [2, 3]])
    np.testing.assert_allclose(got, [[0.0, 0.0], [0.1, 0.2]], rtol=1e-15)


def test_reference_final_height_and_start():
    p = hc.Profile([0.0, 1.0, 2.0, 3.0], [0.5, 0.5, -0.7, 0.2])
    assert p.reference_height == 0.7
    assert p.final_height == 0.2
    assert p.start == 1.0            # last point at the start height
    assert hc.Step(-0.1, at=2.0).start == 2.0
    assert hc.Step(-0.1, at=2.0).reference_height == 0.1
    assert hc.Ramp(0.1, 1.0, at=3.0).start == 3.0
    assert hc.Bump(0.1, 1.0, at=4.0).start == 4.0
    assert hc.Profile([2.0, 3.0], [0.1, 0.1]).start == 2.0   # flat: no change
    assert hc.Profile([2.0, 3.0], [0.1, 0.2]).start == 2.0   # changes at once
    assert hc.Bump(0.1, 1.0).final_height == 0.0


# --- the shapes --------------------------------------------------------------

def test_step_ramp_and_bump_hold_floats():
    step = hc.Step(np.float32(0.25), at=1)
    ramp = hc.Ramp(1, 2, at=np.int64(3))
    bump = hc.Bump(1, 2, at=3, segments=np.int64(4))
    for obj, fields in ((step, ("height", "at")), (ramp, ("height", "length", "at")),
                        (bump, ("height", "length", "at"))):
        for f in fields:
            assert type(getattr(obj, f)) is float, (obj, f)
    assert type(bump.segments) is int
    s, h = ramp.points()
    np.testing.assert_array_equal(s, [3.0, 5.0])
    np.testing.assert_array_equal(h, [0.0, 1.0])
    s, h = step.points()
    np.testing.assert_array_equal(s, [1.0, 1.0])
    np.testing.assert_array_equal(h, [0.0, 0.25])


def test_bump_points_by_hand():
    # Four chords: x = 0, 1/4, 1/2, 3/4, 1; h (1 - cos 2 pi x) / 2 = 0, h/2, h, h/2, 0.
    s, h = hc.Bump(0.2, 2.0, at=1.0, segments=4).points()
    np.testing.assert_allclose(s, [1.0, 1.5, 2.0, 2.5, 3.0], rtol=1e-15)
    np.testing.assert_allclose(h, [0.0, 0.1, 0.2, 0.1, 0.0], rtol=1e-15, atol=1e-18)
    assert h[0] == 0.0 and h[-1] == 0.0
    assert hc.Bump(0.2, 2.0, segments=2).points()[1].tolist() == [0.0, 0.2, 0.0]


def test_step_height_allowed_up_to_1e4():
    assert hc.Step(1e4).height == 1e4
    assert hc.Step(-1e4).height == -1e4
    for bad in (1e4 * (1 + 1e-15), -1e4 * (1 + 1e-15)):
        with pytest.raises(ValueError) as e:
            hc.Step(bad)
        assert str(e.value).startswith(f"Step.height = {bad!r} m: must be a finite number")
        assert ">= -10000 and <= 10000 (m)" in str(e.value)


@pytest.mark.parametrize("make, start", [
    (lambda: hc.Step(0.1, at=math.nan), "Step.at = nan m: must be a finite number (m)"),
    (lambda: hc.Ramp("x", 1.0), "Ramp.height = 'x': must be a finite number (m), got a str"),
    (lambda: hc.Ramp(0.1, 0.0), "Ramp.length = 0.0 m: must be a finite number > 0 (m)"),
    (lambda: hc.Ramp(0.1, 1.0, at=math.inf), "Ramp.at = inf m: must be a finite number (m)"),
    (lambda: hc.Bump(math.nan, 1.0), "Bump.height = nan m: must be a finite number (m)"),
    (lambda: hc.Bump(0.1, 0.0), "Bump.length = 0.0 m: must be a finite number > 0 (m)"),
    (lambda: hc.Bump(0.1, 1.0, at=math.nan), "Bump.at = nan m: must be a finite number (m)"),
    (lambda: hc.Bump(0.1, 1.0, segments=2.0), "Bump.segments = 2.0: must be an integer >= 2"),
])
def test_shape_refusals_name_parameter_value_and_unit(make, start):
    with pytest.raises(ValueError) as e:
        make()
    assert str(e.value) == start


def test_ramp_and_bump_steeper_than_1e6_are_refused():
    # A rise of 1 m over 1e-7 m: slope 1e7.
    with pytest.raises(ValueError) as e:
        hc.Ramp(1.0, 1e-7, at=2.0)
    assert str(e.value).startswith("Ramp: a rise of 1 m over 1e-07 m at distance 2 m: "
                                   "steeper than 1e+06 m/m")
    with pytest.raises(ValueError, match=r"^Bump: a rise of"):
        hc.Bump(1.0, 1e-6)
    assert hc.Ramp(1.0, 1e-6).length == 1e-6     # slope 1e6: allowed


def test_check_slopes_edges():
    # Slope exactly 1e6 and height exactly 1e4 are allowed.
    rd.check_slopes("P", np.array([0.0, 1e-3]), np.array([0.0, 1e3]))
    rd.check_slopes("P", np.array([0.0, 1.0]), np.array([1e4, -1e4]))
    with pytest.raises(ValueError) as e:
        rd.check_slopes("P", np.array([0.0, 1.0, 2.0]), np.array([0.0, 1e4, 2e4]))
    assert str(e.value) == ("P: height 20000 m at distance 2 m: allowed within +-10000 m")
    with pytest.raises(ValueError) as e:
        rd.check_slopes("P", np.array([0.0, 1.0, 1.0 + 1e-4]), np.array([0.0, 0.0, 101.0]))
    assert str(e.value).startswith("P: a rise of 101 m over 0.0001 m at distance 1 m: "
                                   "steeper than 1e+06 m/m")
    # A jump (zero run) is no slope at all.
    rd.check_slopes("P", np.array([0.0, 1.0, 1.0]), np.array([0.0, 0.0, 1e4]))


def test_profile_breakpoints_by_hand():
    keys, left, right, after, before = rd.profile_breakpoints(
        np.array([0.0, 1.0, 1.0, 3.0]), np.array([0.0, 0.1, 0.3, 0.7]))
    np.testing.assert_array_equal(keys, [0.0, 1.0, 3.0])
    np.testing.assert_array_equal(left, [0.0, 0.1, 0.7])
    np.testing.assert_array_equal(right, [0.0, 0.3, 0.7])
    np.testing.assert_allclose(after, [0.1, 0.2, 0.0], rtol=1e-15)
    np.testing.assert_allclose(before, [0.0, 0.1, 0.2], rtol=1e-15)
    keys, left, right, after, before = rd.profile_breakpoints(np.array([2.0, 2.0]),
                                                              np.array([0.0, 0.5]))
    assert keys.tolist() == [2.0] and left.tolist() == [0.0] and right.tolist() == [0.5]
    assert after.tolist() == [0.0] and before.tolist() == [0.0]


# --- profile equality ----------------------------------------------------------

def test_profile_equality_is_by_value():
    a = hc.Profile([0.0, 1.0], [0.0, 0.1])
    assert a == hc.Profile([0, 1], [0.0, 0.1]) and hash(a) == hash(hc.Profile([0, 1], [0.0, 0.1]))
    assert a != hc.Profile([0.0, 1.0], [0.0, 0.2])    # same distances, other heights
    assert a != hc.Profile([0.0, 2.0], [0.0, 0.1])    # same heights, other distances
    assert a != hc.Ramp(0.1, 1.0)                      # same points, another kind
    assert len({a, hc.Profile([0.0, 1.0], [0.0, 0.1])}) == 1


def test_profile_arrays_are_read_only_floats():
    p = hc.Profile([0, 1, 2], [0, 1, 0])
    assert p.distance.dtype == np.float64 and p.height.dtype == np.float64
    with pytest.raises(ValueError):
        p.height[0] = 1.0


# --- the schedule's refusals -------------------------------------------------

def test_schedule_refuses_a_speed_whose_times_leave_float64():
    with pytest.raises(ValueError) as e:
        rd.schedule(hc.Step(0.1, at=1e300), 1e-10, 2.6, 1.0)
    assert str(e.value).startswith("speed = 1e-10 m/s: the road's rates or times at this "
                                   "speed leave float64")


def test_schedule_refuses_segments_crossed_below_the_time_resolution():
    # A 1 mm segment at 1e9 m/s: 1e-12 s, and a 10 s run resolves 1e-11 s.
    road = hc.Profile([0.0, 1.0, 1.001], [0.0, 0.0, 0.001])
    with pytest.raises(ValueError) as e:
        rd.schedule(road, 1e9, 2.6, 10.0)
    msg = str(e.value)
    assert msg.startswith("speed = 1000000000.0 m/s: the road's shortest segment (0.001 m) "
                          "is crossed in 1e-12 s, below the time resolution of a 10 s run")
    # Slower, or a run short enough to resolve it: accepted.
    rd.schedule(road, 1e9, 2.6, 0.5)
    rd.schedule(road, 1e7, 2.6, 10.0)
