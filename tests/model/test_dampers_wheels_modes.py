"""Dampers, wheels, bump stops and mode bookkeeping against hand-worked values.

A two-slope damper, extension 3000 N s/m to a knee at 0.1 m/s then
1000 N s/m; compression 1500 N s/m to a knee at 0.2 m/s then 500 N s/m:
F(0.1) = 300 N, F(0.3) = 300 + 1000 * 0.2 = 500 N, F(-0.2) = -300 N,
F(-0.5) = -300 - 500 * 0.3 = -450 N. The outer segments' offsets follow:
500 w + f through (-0.2, -300) gives f = -200 N; 1000 w + f through
(0.1, 300) gives f = 200 N.
"""

import math

import numpy as np
import pytest

import halfcar as hc
from halfcar.model.damper import Damper, MultiSlopeDamper
from halfcar.model.modes import Mode

from ..conftest import SEDAN_A1, SEDAN_A2, SEDAN_MASS, corner_car


def two_slope():
    return MultiSlopeDamper((3000.0, 1000.0), (0.1,), (1500.0, 500.0), (0.2,))


# --- Damper ------------------------------------------------------------------

def test_bilinear_force_by_hand_on_both_sides_of_zero():
    d = Damper(300.0, 100.0)
    np.testing.assert_array_equal(d.force([-0.5, -0.25, 0.25, 0.5, 2.0]),
                                  [-50.0, -25.0, 75.0, 150.0, 600.0])
    assert d.force(0.0) == 0.0
    assert d.force(3) == 900.0


def test_damper_kinds_and_segments():
    assert Damper.linear(5.0).kind == "linear" and Damper.linear(5.0).is_linear
    assert Damper.ideal(5.0).kind == "ideal" and not Damper.ideal(5.0).is_linear
    assert Damper.bilinear(5.0, 2.0).kind == "bilinear"
    assert Damper(0.0, 0.0).kind == "linear"
    assert Damper.linear(5.0).segments() == ((), (5.0,), (0.0,))
    assert Damper(5.0, 2.0).segments() == ((0.0,), (2.0, 5.0), (0.0, 0.0))


def test_damper_coefficients_may_be_zero_or_fractional():
    for make in (Damper.linear, Damper.ideal):
        assert make(0.0).extension == 0.0
        assert make(0.5).extension == 0.5
    d = Damper.ideal(2)
    assert type(d.extension) is float and d.compression == 0.0


@pytest.mark.parametrize("make, text", [
    (lambda: Damper.ideal(-5.0), "Damper.ideal(c) = -5.0 N s/m: must be a finite number >= 0 (N s/m)"),
    (lambda: Damper.linear(-1.0), "Damper.linear(c) = -1.0 N s/m: must be a finite number >= 0 (N s/m)"),
    (lambda: Damper(1.0, -1.0), "Damper.compression = -1.0 N s/m: must be a finite number >= 0 (N s/m)"),
])
def test_damper_refusals(make, text):
    with pytest.raises(ValueError) as e:
        make()
    assert str(e.value) == text


# --- MultiSlopeDamper ----------------------------------------------------------

def test_multi_slope_force_by_hand():
    d = two_slope()
    w = [-0.5, -0.2, -0.1, 0.0, 0.05, 0.1, 0.3]
    np.testing.assert_allclose(d.force(w), [-450.0, -300.0, -150.0, 0.0, 150.0, 300.0, 500.0],
                               rtol=1e-14, atol=1e-12)
    assert np.shape(d.force(0.3)) == ()


def test_multi_slope_segments_by_hand():
    knees, slopes, offsets = two_slope().segments()
    assert knees == (-0.2, 0.0, 0.1)
    assert slopes == (500.0, 1500.0, 3000.0, 1000.0)
    np.testing.assert_allclose(offsets, (-200.0, 0.0, 0.0, 200.0), rtol=1e-14, atol=1e-12)


def test_three_slopes_in_extension_one_in_compression():
    # 4000 to 0.05 m/s (200 N), 2000 to 0.25 (600 N), then 500: F(1) = 975 N.
    d = MultiSlopeDamper([4000, 2000, 500], [0.05, 0.25], [800], [])
    np.testing.assert_allclose(d.force([-1.0, 0.05, 0.25, 1.0]), [-800.0, 200.0, 600.0, 975.0],
                               rtol=1e-14)
    assert d.extension_slopes == (4000.0, 2000.0, 500.0)
    assert all(type(c) is float for c in d.extension_slopes + d.extension_knees)
    assert d.compression_knees == () and d.compression_slopes == (800.0,)
    assert d.extension == 4000.0 and d.compression == 800.0
    assert d.kind == "multi-slope" and d.is_linear is False


def test_multi_slope_accepts_zero_and_fractional_slopes():
    d = MultiSlopeDamper((0.5, 0.0), (0.1,), (0.0,), ())
    assert d.force(1.0) == pytest.approx(0.05, rel=1e-14)


@pytest.mark.parametrize("args, text", [
    (((1.0, -1.0), (0.1,), (1.0,), ()),
     "MultiSlopeDamper.extension_slopes[1] = -1.0 N s/m: must be a finite number >= 0 (N s/m)"),
    (((1.0,), (), (1.0, 2.0), (0.0,)),
     "MultiSlopeDamper.compression_knees[0] = 0.0 m/s: must be a finite number > 0 (m/s)"),
    (((1.0,), (), (), ()),
     "MultiSlopeDamper.compression_slopes: needs at least one slope (N s/m)"),
    (((1.0, 2.0), (), (1.0,), ()),
     "MultiSlopeDamper.extension_knees: 0 knees for 2 slopes; give one fewer knee (m/s) than slopes"),
    (((1.0,), (), (1.0, 2.0, 3.0), (0.2, 0.2)),
     "MultiSlopeDamper.compression_knees = (0.2, 0.2): must increase (m/s)"),
    (((1.0, 2.0, 3.0), (0.3, 0.2), (1.0,), ()),
     "MultiSlopeDamper.extension_knees = (0.3, 0.2): must increase (m/s)"),
])
def test_multi_slope_refusals(args, text):
    with pytest.raises(ValueError) as e:
        MultiSlopeDamper(*args)
    assert str(e.value) == text


# --- wheels, bump stops, suspensions -------------------------------------------

def test_hop_frequency_by_hand():
    # (k + kt) / mu = (2 pi 10 Hz)^2: a 10 Hz hop.
    mu, k = 40.0, 30000.0
    kt = mu * (2 * math.pi * 10.0) ** 2 - k
    assert hc.Wheel(mu, kt).hop_frequency(k) == pytest.approx(10.0, rel=1e-14)
    assert hc.Wheel(4 * mu, kt).hop_frequency(k) == pytest.approx(5.0, rel=1e-14)


def test_wheel_and_bump_stop_hold_floats_and_defaults():
    w = hc.Wheel(40, 200000)
    assert type(w.mass) is float and type(w.tyre_stiffness) is float and w.tyre_damping == 0.0
    w = hc.Wheel(np.float32(40), np.int64(200000), 150)
    assert all(type(v) is float for v in (w.mass, w.tyre_stiffness, w.tyre_damping))
    assert w.tyre_damping == 150.0
    b = hc.BumpStop(0.05, 1e5)
    assert b.extension_travel is None and b.extension_stiffness is None
    b = hc.BumpStop(0.05, 1e5, extension_travel=0.08)
    assert b.extension_travel == 0.08 and b.extension_stiffness == 1e5
    b = hc.BumpStop(0.05, 1e5, 0.08, 2e5)
    assert b.extension_stiffness == 2e5


def test_critical_damping_and_suspension_rates_by_hand():
    from halfcar.model.suspension import critical_damping
    assert critical_damping(4.0, 9.0) == 12.0
    s = hc.Suspension(40000.0, Damper(1000.0, 500.0))
    # sqrt(40000 / 400) = 10 rad/s; c / (2 sqrt(k m)) = 1000 / 8000.
    assert s.frequency(400.0) == pytest.approx(10 / (2 * math.pi), rel=1e-15)
    assert s.damping_ratio(400.0) == pytest.approx(0.125, rel=1e-15)


# --- modes -----------------------------------------------------------------------

def test_mode_shapes_have_largest_entry_one():
    for car in (corner_car(dynamic_index=0.8), corner_car(dynamic_index=1.3)):
        for mode in car.modes:
            i = int(np.argmax(np.abs(mode.shape)))
            assert mode.shape[i] == 1.0
            assert np.max(np.abs(mode.shape)) == 1.0


def test_decoupled_car_has_two_corner_modes_with_axle_nodes():
    car = corner_car()    # DI = 1: front 1.0 Hz, rear 1.2 Hz, each corner alone
    front, rear = car.modes
    assert (front.kind, rear.kind) == ("corner", "corner")
    assert front.node == car.wheelbase and rear.node == 0.0
    assert front.node_text(car) == "at the rear axle (the front corner alone)"
    assert rear.node_text(car) == "at the front axle (the rear corner alone)"


def test_node_text_of_each_place():
    car = corner_car()
    l = car.wheelbase
    assert Mode(1.0, np.ones(2), 0.0, "pitch").node_text(car) == "at the front axle"
    assert Mode(1.0, np.ones(2), l, "pitch").node_text(car) == "at the rear axle"
    assert Mode(1.0, np.ones(2), 1.23456, "pitch").node_text(car) == "1.235 m behind the front axle"
    assert Mode(1.0, np.ones(2), -3.0, "bounce").node_text(car) == "-3 m behind the front axle"
    assert Mode(1.0, np.ones(2), math.inf, "bounce").node_text(car) == "at infinity (pure bounce)"
    assert math.isnan(Mode(1.0, np.ones(2), 0.5, "pitch").damping_ratio)


def test_a_pitch_node_near_the_front_axle_is_pitch():
    # Stiff rear, soft front, DI < 1: the pitch mode turns about a point
    # near the front axle (here < 1 m behind it, > 0).
    front = hc.Suspension(15000.0, Damper.linear(500.0))
    rear = hc.Suspension(60000.0, Damper.linear(500.0))
    car = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, front, rear, dynamic_index=0.9)
    pitch = [m for m in car.modes if 0.0 < m.node < car.wheelbase]
    assert len(pitch) == 1 and pitch[0].kind == "pitch"
    assert 0.0 < pitch[0].node < 1.0


@pytest.mark.parametrize("front_zeta, rear_zeta", [(2.0, 0.3), (1.5, 3.0)])
def test_overdamped_corners_keep_their_damping_ratio(front_zeta, rear_zeta):
    # A decoupled overdamped corner: real roots a, b with a b = w^2 and
    # a + b = -2 zeta w, so -(a + b) / (2 sqrt(a b)) = zeta.
    car = corner_car(front_zeta=front_zeta, rear_zeta=rear_zeta, compression_ratio=1.0)
    front, rear = car.modes     # 1.0 Hz front, 1.2 Hz rear
    assert front.damping_ratio == pytest.approx(front_zeta, rel=1e-9)
    assert rear.damping_ratio == pytest.approx(rear_zeta, rel=1e-9)


@pytest.mark.parametrize("make, text", [
    (lambda: hc.Wheel(0.0, 2e5), "Wheel.mass = 0.0 kg: must be a finite number > 0 (kg)"),
    (lambda: hc.Wheel(40.0, -1.0), "Wheel.tyre_stiffness = -1.0 N/m: must be a finite number > 0 (N/m)"),
    (lambda: hc.Wheel(40.0, 2e5, -0.5),
     "Wheel.tyre_damping = -0.5 N s/m: must be a finite number >= 0 (N s/m)"),
    (lambda: hc.BumpStop(0.0, 1e5),
     "BumpStop.compression_travel = 0.0 m: must be a finite number > 0 (m)"),
    (lambda: hc.BumpStop(0.05, 0.0), "BumpStop.stiffness = 0.0 N/m: must be a finite number > 0 (N/m)"),
    (lambda: hc.BumpStop(0.05, 1e5, 0.0),
     "BumpStop.extension_travel = 0.0 m: must be a finite number > 0 (m)"),
    (lambda: hc.BumpStop(0.05, 1e5, 0.08, -2.0),
     "BumpStop.extension_stiffness = -2.0 N/m: must be a finite number > 0 (N/m)"),
    (lambda: hc.Suspension(3e4, Damper.linear(1.0), wheel=3.0), "Suspension.wheel = 3.0: must be a Wheel"),
    (lambda: hc.Suspension(3e4, Damper.linear(1.0), bump_stop="x"),
     "Suspension.bump_stop = 'x': must be a BumpStop"),
    (lambda: hc.Suspension(3e4, 1.0), "Suspension.damper = 1.0: must be a Damper or MultiSlopeDamper"),
])
def test_wheel_bump_stop_and_suspension_refusals(make, text):
    with pytest.raises(ValueError) as e:
        make()
    assert str(e.value) == text


def test_wheel_bump_stop_accept_their_edges():
    assert hc.Wheel(1e-3, 1e-3, 0.0).tyre_damping == 0.0
    b = hc.BumpStop(1e-6, 1e-6, 1e-6, 1e-6)
    assert (b.compression_travel, b.stiffness, b.extension_travel, b.extension_stiffness) == (
        1e-6, 1e-6, 1e-6, 1e-6)
    b = hc.BumpStop(np.float32(0.5), 3, np.int64(1))
    assert all(type(v) is float for v in (b.compression_travel, b.stiffness,
                                          b.extension_travel, b.extension_stiffness))
    s = hc.Suspension(3e4, Damper.linear(1.0), wheel=hc.Wheel(40.0, 2e5), bump_stop=b)
    assert s.bump_stop is b and s.wheel.mass == 40.0


def test_two_knees_in_compression_by_hand():
    # 2000 to -0.1 m/s (-200 N), 1000 to -0.3 m/s (-400 N), then 250:
    # F(-0.7) = -400 - 250 * 0.4 = -500 N; offsets 0, -100 N, -325 N.
    d = MultiSlopeDamper((1000.0,), (), (2000.0, 1000.0, 250.0), (0.1, 0.3))
    np.testing.assert_allclose(d.force([-0.7, -0.3, -0.2, -0.1, 0.2]),
                               [-500.0, -400.0, -300.0, -200.0, 200.0], rtol=1e-14)
    knees, slopes, offsets = d.segments()
    assert knees == (-0.3, -0.1, 0.0) and slopes == (250.0, 1000.0, 2000.0, 1000.0)
    np.testing.assert_allclose(offsets, (-325.0, -100.0, 0.0, 0.0), rtol=1e-14, atol=1e-12)
