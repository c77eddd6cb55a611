"""Sweeps of uncoupled cars on a step in closed form (halfcar.analysis.uncoupled).

Oracles: the general sweep kernel (the integrator, ``method="integrator"``):
the same flags, statuses and undefined metrics exactly, and every metric to
1e-12 absolute (the metrics are normalised by h, the times in s; measured
differences are some 5e-15); and the generic solve_ivp oracle's dense
solution (tests/oracles/pitch_plane.py), as in tests/analysis/test_flat_ride.py,
to 1e-9 relative. (The RMS columns are compared squared: see assert_same.) Designs from hypothesis: any frequencies, damping ratios
below 0.97, compression ratios, step heights up or down, step distances,
speeds, durations and peak bands.
"""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import halfcar as hc
from halfcar.analysis.sweep import run_designs, sweep, sweep_kernels
from halfcar.analysis.uncoupled import closed_form_reason

from ..oracles.pitch_plane import Corner, DamperLaw, pitch_square_integral, simulate_oracle

MASS, A1, A2 = 1500.0, 1.144, 1.456
H = 0.05


def car(f1=1.0, f2=1.2, zeta1=0.5, zeta2=0.5, ratio1=0.0, ratio2=0.0, dynamic_index=1.0):
    mf, mr = MASS * A2 / (A1 + A2), MASS * A1 / (A1 + A2)
    return hc.Vehicle(MASS, A1, A2, hc.Suspension.from_ride(f1, zeta1, mf, ratio1),
                      hc.Suspension.from_ride(f2, zeta2, mr, ratio2),
                      dynamic_index=dynamic_index)


def both(cars, road, speeds, duration, peak_band=0.0):
    grid = np.broadcast_to(np.asarray(speeds, float), (len(cars), len(speeds)))
    closed = run_designs(cars, road, grid, duration, peak_band=peak_band, method="closed-form")
    general = run_designs(cars, road, grid, duration, peak_band=peak_band,
                          method="integrator")
    return closed, general


RMS = [2, 3]  # residual and event pitch RMS: compared squared (below)


def assert_same(closed, general, atol=1e-12):
    (out_c, status_c, flags_c), (out_g, status_g, flags_g) = closed, general
    np.testing.assert_array_equal(status_c, status_g)
    np.testing.assert_array_equal(flags_c, flags_g)
    np.testing.assert_array_equal(np.isnan(out_c), np.isnan(out_g))
    other = [c for c in range(out_c.shape[-1]) if c not in RMS]
    np.testing.assert_allclose(out_c[..., other], out_g[..., other], rtol=0.0, atol=atol)
    # An RMS is the root of int d^2, each method's round-off is that of the
    # integral (of the terms of d^2, some (x / h)^2 ~ 1): near a flat ride
    # the root magnifies it (a residual RMS of 1.1e-6 differed by 2e-12,
    # and the closed form was the one within 1e-10 of the oracle run at
    # atol 1e-20). So the squares are held to 1e-14 (and 1e-12 of their size).
    np.testing.assert_allclose(out_c[..., RMS] ** 2, out_g[..., RMS] ** 2, rtol=1e-12,
                               atol=1e-14)


NAMED = {
    "chart sedan, ideal": (car(), hc.Step(H)),
    "linear dampers": (car(ratio1=1.0, ratio2=1.0, zeta1=0.3, zeta2=0.35), hc.Step(H)),
    "bilinear, step down": (car(ratio1=0.4, ratio2=0.25), hc.Step(-0.03)),
    "undamped": (car(zeta1=0.0, zeta2=0.0), hc.Step(H)),
    "heavily damped": (car(zeta1=0.9, zeta2=0.85), hc.Step(H)),
    "equal frequencies, step ahead": (car(f1=1.1, f2=1.1), hc.Step(H, at=2.0)),
    "stiff rear": (car(f2=3.0), hc.Step(H)),
}


@pytest.mark.parametrize("name", sorted(NAMED))
def test_named_cars_equal_the_integrator(name):
    vehicle, road = NAMED[name]
    ratios = [0.7, 1.0, 1.44, 2.5]
    from halfcar.analysis.sweep import design
    cars = [design(vehicle, k) for k in ratios]
    # Speeds from a rear input after the end (flags) to the highway.
    closed, general = both(cars, road, np.array([3.0, 20.0, 50.0, 120.0]) / 3.6, 5.0)
    assert np.all(closed[1] == 0)
    assert_same(closed, general)


def test_flags_where_windows_pass_the_end():
    # Short runs: no third peak, windows past the end, a rear input past it.
    cars = [car(), car(f2=1.5)]
    for duration in (0.4, 1.5, 2.8):
        closed, general = both(cars, hc.Step(H, at=1.0), np.array([2.0, 8.0, 30.0]), duration)
        assert closed[2].any()
        assert_same(closed, general)


def test_a_peak_band():
    cars = [car(), car(zeta1=0.2, zeta2=0.2)]
    closed, general = both(cars, hc.Step(H), np.array([10.0, 25.0]), 6.0, peak_band=0.02)
    assert_same(closed, general)


@settings(max_examples=30, deadline=None)
@given(f1=st.floats(0.6, 2.5), f2=st.floats(0.6, 2.5), zeta1=st.floats(0.0, 0.97),
       zeta2=st.floats(0.0, 0.97), ratio1=st.floats(0.0, 1.0), ratio2=st.floats(0.0, 1.0),
       h=st.floats(0.005, 0.1) | st.floats(-0.1, -0.005), at=st.floats(0.0, 3.0),
       speed=st.floats(2.0, 40.0), duration=st.floats(1.0, 8.0), band=st.floats(0.0, 0.05))
def test_random_designs_equal_the_integrator(f1, f2, zeta1, zeta2, ratio1, ratio2, h, at,
                                             speed, duration, band):
    vehicle = car(f1, f2, zeta1, zeta2, ratio1, ratio2)
    closed, general = both([vehicle], hc.Step(h, at=at), np.array([speed, 1.7 * speed]),
                           duration, peak_band=band)
    assert_same(closed, general)


def test_against_the_oracles_dense_solution():
    vehicle, speed, duration, at = car(f2=1.253), 28 / 3.6, 5.0, 0.3
    (out, status, flags), _ = both([vehicle], hc.Step(H, at=at), [speed], duration)
    assert status[0, 0] == 0 and flags[0, 0] == 0
    sync_h, sync_t, residual, event, peak, t3 = out[0, 0]

    def corner(s):
        return Corner(s.stiffness, DamperLaw.bilinear(s.damper.extension, s.damper.compression),
                      None)
    ref = simulate_oracle(MASS, A1, A2, A1 * A2, corner(vehicle.front), corner(vehicle.rear),
                          np.array([at, at]), np.array([0.0, H]), speed,
                          np.linspace(0.0, duration, 11))
    l = A1 + A2
    tau0 = (at + l) / speed
    for value, start in ((residual, t3), (event, tau0)):
        rms = math.sqrt(pitch_square_integral(ref, start, start + 2.0) / 2.0) / H
        assert value == pytest.approx(rms, rel=1e-9)
    # The oracle's largest |x2 - x1| over the event window, on a fine grid.
    best = 0.0
    for t0, t1, sol in ref["pieces"]:
        a, b = max(t0, tau0), min(t1, tau0 + 2.0)
        if b > a:
            s = sol(np.linspace(a, b, 4001))
            best = max(best, np.max(np.abs(l * s[1])))
    assert peak == pytest.approx(best / H, rel=1e-7)
    assert peak >= best / H * (1 - 1e-12)


def test_what_does_not_qualify_is_named():
    base = car()
    cases = {
        "Bump": (base, hc.Bump(H, 0.6)),
        "before the start": (base, hc.Step(H, at=-1.0)),
        "not diagonal": (base.replace(dynamic_index=1.2), hc.Step(H)),
        "damping ratio": (car(zeta1=1.0), hc.Step(H)),
        "bump stop": (base.replace(rear=dataclasses.replace(
            base.rear, bump_stop=hc.BumpStop(0.05, 1e5))), hc.Step(H)),
        "multi-slope": (base.replace(front=dataclasses.replace(
            base.front, damper=hc.MultiSlopeDamper([2000.0, 800.0], [0.3], [600.0], []))),
            hc.Step(H)),
    }
    assert closed_form_reason(base, hc.Step(H)) is None
    for words, (vehicle, road) in cases.items():
        reason = closed_form_reason(vehicle, road)
        assert reason is not None and words in reason, (words, reason)
    with pytest.raises(ValueError, match="design 0 cannot run in closed form: .*not diagonal"):
        run_designs([base.replace(dynamic_index=1.2)], hc.Step(H), np.array([[10.0]]), 3.0,
                    method="closed-form")
    with pytest.raises(ValueError, match="method = 'fast': allowed 'auto', 'integrator'"):
        sweep(base, hc.Step(H), [10.0], [1.0], method="fast")


def test_auto_runs_each_design_its_way():
    # A third axis through DI = 1: the uncoupled row in closed form, the
    # others in the integrator; each equals its own method's sweep.
    base = car()
    kw = dict(third=("dynamic_index", [0.9, 1.0, 1.1]), duration=5.0, progress=False)
    speeds, ratios = np.array([15.0, 40.0]) / 3.6, [1.0, 1.4]
    auto = sweep(base, hc.Step(H), speeds, ratios, **kw)
    general = sweep(base, hc.Step(H), speeds, ratios, method="integrator", **kw)
    for name, grid in auto.metrics.items():
        np.testing.assert_array_equal(grid[[0, 2]], general.metrics[name][[0, 2]])
        np.testing.assert_allclose(grid[1], general.metrics[name][1], rtol=0, atol=1e-12)
        assert not np.array_equal(grid[1], general.metrics[name][1]) or name == "third_peak_time"
    assert sweep_kernels(base, hc.Step(H), ratios, kw["third"]) == ("closed-form sweep", "sweep")
    assert sweep_kernels(base, hc.Step(H), ratios) == ("closed-form sweep",)
    assert sweep_kernels(base, hc.Bump(H, 0.6), ratios) == ("sweep",)
    assert sweep_kernels(base, hc.Step(H), ratios, method="integrator") == ("sweep",)
