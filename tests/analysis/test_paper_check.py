"""The paper check's computations against independent expectations.

Every expected value is written here from first principles: the chart's
formula ``k = eps/(1 - eps)/(1 - tau w1/C)^2`` with
``C = pi (1 + 2/sqrt(1 - zeta^2))``, its inverse for the flat speed, the
ideal damper's peak times and heights, the third peak of a linear corner's
step response found numerically (scipy), and runs of cars built here with
the public API (``hc.Vehicle``, ``hc.simulate``, ``hc.comfort``), not read
back from :mod:`halfcar.analysis.paper_check`. Each check runs on a few
speeds only, to stay quick.
"""

import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import halfcar as hc
from halfcar.analysis import paper_check as pc

MASS, A1, A2 = 1500.0, 1.144, 1.456
L = A1 + A2
EPS = A1 / L
F1, ZETA = 1.0, 0.5
W1 = 2 * math.pi * F1
H = 0.05


def chart_k(tau, eps=EPS, zeta=ZETA, f1=F1):
    c = math.pi * (1 + 2 / math.sqrt(1 - zeta ** 2))
    return eps / (1 - eps) / (1 - tau * 2 * math.pi * f1 / c) ** 2


def flat_speed(k, eps=EPS, zeta=ZETA, f1=F1):
    """The chart's inverse: the speed (m/s) at which ratio ``k`` is flat."""
    c = math.pi * (1 + 2 / math.sqrt(1 - zeta ** 2))
    tau = c * (1 - math.sqrt(eps / ((1 - eps) * k))) / (2 * math.pi * f1)
    return L / tau


def linear_third_peak(zeta):
    """``w t`` of the third peak of ``x = 1 - e^{-zeta u}(cos(s u) - zeta/s sin(s u))``,
    ``u = w t``, ``s = sqrt(1 - zeta^2)``: the third zero of its slope after 0,
    found numerically."""
    s = math.sqrt(1 - zeta ** 2)

    def slope(u):
        return math.exp(-zeta * u) * (2 * zeta * math.cos(s * u)
                                      + (s - zeta ** 2 / s) * math.sin(s * u))

    u = np.linspace(1e-9, 4 * math.pi / s, 4001)
    v = np.array([slope(x) for x in u])
    changes = np.flatnonzero(np.sign(v[:-1]) != np.sign(v[1:]))
    return brentq(slope, u[changes[2]], u[changes[2] + 1], xtol=1e-15)


def linear_k(tau, zeta=ZETA):
    return EPS / (1 - EPS) / (1 - tau * W1 / linear_third_peak(zeta)) ** 2


def car(k, compression_ratio=0.0, dynamic_index=1.0, wheels=False):
    """The reference sedan built here from its ride numbers."""
    mf, mr = MASS * A2 / L, MASS * A1 / L
    front = hc.Suspension.from_ride(F1, ZETA, mf, compression_ratio)
    w2 = W1 * math.sqrt(k * mf / mr)
    rear = hc.Suspension.from_ride(w2 / (2 * math.pi), ZETA, mr, compression_ratio)
    if wheels:
        import dataclasses
        front = dataclasses.replace(front, wheel=hc.Wheel(40.0, 200000.0))
        rear = dataclasses.replace(rear, wheel=hc.Wheel(45.0, 200000.0))
    return hc.Vehicle(MASS, A1, A2, front, rear, dynamic_index=dynamic_index)


def third_peak_times(vehicle, speed):
    """Third maxima of front and rear heave from the run's located extrema
    (not from the metrics)."""
    res = hc.simulate(vehicle, hc.Step(H), speed, 5.0, 1e-3)
    return res.peak("front", 3)[0], res.peak("rear", 3)[0]


# ---------------------------------------------------------------- the machinery

def test_reference_sedan():
    c = pc.reference_sedan(1.3)
    assert c.front_frequency == pytest.approx(F1, rel=1e-14)
    assert c.stiffness_ratio == pytest.approx(1.3, rel=1e-14)
    assert c.front_damping_ratio == pytest.approx(ZETA, rel=1e-14)
    assert c.rear_damping_ratio == pytest.approx(ZETA, rel=1e-14)
    assert c.front.damper.compression == 0.0 and c.epsilon == pytest.approx(EPS)
    lin = pc.reference_sedan(1.3, "linear")
    assert lin.front.damper.extension == c.front.damper.extension
    assert lin.rear.damper.compression == lin.rear.damper.extension
    assert pc.with_linear_dampers(c) == lin
    four = pc.reference_sedan(wheels=True)
    assert four.front.wheel.mass == 40.0 and four.rear.wheel.mass == 45.0
    with pytest.raises(ValueError, match="damper"):
        pc.reference_sedan(damper="bilinear")


def test_roots_and_minima_on_known_functions():
    c = np.array([0.3, 1.7, -2.0])
    x = pc.roots(lambda i, x: x - c[i, None], [0.0, 0.0, -5.0], [1.0, 2.0, 0.0])
    np.testing.assert_allclose(x, c, rtol=0, atol=4e-16 * 2)
    # A jump is no root, and a bracket without a sign change gives none.
    jump = pc.roots(lambda i, x: np.where(x < 0.5, -1.0, 1.0), [0.0], [1.0])
    assert np.isnan(jump[0])
    none = pc.roots(lambda i, x: x + 1.0, [0.0], [1.0])
    assert np.isnan(none[0])
    xm, fm = pc.minima(lambda i, x: (x - c[i, None]) ** 2 + 1.0, c - 0.9, c + 1.3)
    np.testing.assert_allclose(xm, c, atol=1e-7)
    np.testing.assert_allclose(fm, 1.0, rtol=1e-14)


def test_linear_chart_ratio_is_the_third_peak_of_a_linear_corner():
    for zeta in (0.1, 0.3, 0.5, 0.8):
        tau = 0.3
        expect = EPS / (1 - EPS) / (1 - tau * W1 / linear_third_peak(zeta)) ** 2
        assert pc.linear_chart_ratio(tau, EPS, zeta, F1) == pytest.approx(expect, rel=1e-12)


def test_summaries_are_plain_numbers():
    r = pc.chart_flat_ride(speeds_kmh=(28.0,))
    json.dumps(r.summary())


# ---------------------------------------------------------------- claim 1

@pytest.fixture(scope="module")
def linear():
    return pc.linear_dampers(speeds_kmh=(20.0, 80.0), scan_ratios=np.linspace(1.0, 1.5, 26))


def test_claim1_ideal_meets_at_the_chart(linear):
    for v, k in zip(linear.speeds, linear.meeting["ideal"]["ratio"]):
        assert k == pytest.approx(chart_k(L / v), rel=1e-12)
    assert linear.best_sync_error("ideal") < 1e-12


def test_claim1_linear_misses_at_the_chart_but_meets_at_its_own_k(linear):
    # The paper: no linear suspension meets. The simulator: it misses at the
    # chart's k (made for the ideal damper) ...
    assert np.all(np.abs(linear.at_chart["linear"]["sync_time_error"]) > 1e-3)
    assert np.all(linear.at_chart["linear"]["sync_height_error"] > 1e-7)
    # ... but meets at the k of a linear corner's own third peak.
    for v, k in zip(linear.speeds, linear.meeting["linear"]["ratio"]):
        assert k == pytest.approx(linear_k(L / v), rel=1e-10)
        t_front, t_rear = third_peak_times(car(k, compression_ratio=1.0), v)
        assert abs(t_front - t_rear) < 1e-9
    assert linear.best_sync_error("linear") < 1e-12
    # After the meeting the linear car, damped both ways, pitches less.
    assert np.all(linear.meeting["linear"]["residual_pitch_rms"]
                  < linear.meeting["ideal"]["residual_pitch_rms"])


def test_claim1_scan(linear):
    assert linear.scan["linear"]["sync_time_error"].shape == (26,)
    # The scan's sign change brackets the linear meeting k at the scan speed.
    f = linear.scan["linear"]["sync_time_error"]
    j = np.flatnonzero((f[:-1] < 0) & (f[1:] >= 0))[0]
    k = linear_k(L / linear.scan_speed)
    assert linear.scan_ratios[j] <= k <= linear.scan_ratios[j + 1]


# ---------------------------------------------------------------- claim 2

def test_claim2_chart_flat_ride_at_several_speeds():
    r = pc.chart_flat_ride(speeds_kmh=(15.0, 28.0, 120.0))
    wd = W1 * math.sqrt(1 - ZETA ** 2)
    v_ = math.exp(-math.pi * ZETA / math.sqrt(1 - ZETA ** 2))
    for j, v in enumerate(r.speeds):
        assert r.chart_ratio[j] == pytest.approx(chart_k(L / v), rel=1e-14)
        assert r.sync_height_error[j] < 1e-12
        assert abs(r.sync_time_error[j]) < 1e-12
        assert r.third_peak_time[j] == pytest.approx(2 * math.pi / wd + math.pi / W1, rel=1e-12)
        assert r.third_peak_height[j] == pytest.approx(1 + v_ ** 2, rel=1e-12)
    p = r.response["peaks"]
    assert p[0, 2, 0] == pytest.approx(p[1, 2, 0], abs=1e-9)   # third peaks together
    assert p[0, 2, 1] == pytest.approx(p[1, 2, 1], abs=1e-12)


def test_claim2_is_deterministic():
    a = pc.chart_flat_ride(speeds_kmh=(40.0,))
    b = pc.chart_flat_ride(speeds_kmh=(40.0,))
    assert a.sync_time_error.tobytes() == b.sync_time_error.tobytes()
    assert a.response["front"].tobytes() == b.response["front"].tobytes()


# ---------------------------------------------------------------- claim 3

def test_claim3_k_rises_with_tau():
    taus = np.linspace(0.1, 0.875, 5)
    r = pc.stiffness_against_tau(taus=taus, sweep_ratios=np.linspace(0.7, 4.0, 67))
    assert r.chart_increasing and r.simulated_increasing
    assert np.all(np.diff(r.simulated_ratio) > 0)
    for j, tau in enumerate(taus):
        assert r.simulated_ratio[j] == pytest.approx(chart_k(tau), rel=1e-12)
        assert r.grid_ratio[j] == pytest.approx(chart_k(tau), rel=1e-2)
    for i, eps in enumerate(r.epsilons):
        np.testing.assert_allclose(r.curves[i], [chart_k(t, eps) for t in r.curve_taus],
                                   rtol=1e-13)
    np.testing.assert_allclose(r.sedan_curve, [chart_k(t) for t in r.curve_taus], rtol=1e-13)
    assert r.sweep_sync_time.shape == (67, 5)


# ---------------------------------------------------------------- claim 4

def test_claim4_passive_car_is_flat_at_its_design_speed_only():
    r = pc.passive_one_speed(design_speeds_kmh=(28.0, 80.0),
                             speeds_kmh=np.arange(10.0, 121.0, 2.0))
    for j, v_design in enumerate(r.design_speeds):
        k = chart_k(L / v_design)
        assert r.ratios[j] == pytest.approx(k, rel=1e-14)
        assert r.simulated_flat_speed[j] == pytest.approx(flat_speed(k), rel=1e-9)
        assert r.simulated_flat_speed[j] == pytest.approx(v_design, rel=1e-9)
        # The sync errors are least at the grid speed nearest the flat speed.
        dt = np.abs(r.curves["sync_time_error"][j])
        nearest = np.argmin(np.abs(r.speeds - v_design))
        assert np.nanargmin(dt) == nearest
        # Away from it the third peaks part: one flat speed only.
        far = np.abs(r.speeds - v_design) > 0.1 * v_design
        assert np.all(dt[far] > 1e-3)
        # The residual pitch is least somewhat below the flat speed.
        assert 0.6 * v_design < r.residual_min_speed[j] < v_design
        assert r.residual_min[j] <= np.nanmin(r.curves["residual_pitch_rms"][j])


# ---------------------------------------------------------------- claim 5

@pytest.fixture(scope="module")
def drive():
    return pc.smart_drive()


def test_claim5_the_cars(drive):
    v = drive.bumps[:, 2]
    np.testing.assert_allclose(drive.ratios["smart"], [chart_k(L / s) for s in v], rtol=1e-14)
    np.testing.assert_allclose(drive.ratios["passive-chart"], chart_k(L / (50 / 3.6)),
                               rtol=1e-14)
    np.testing.assert_allclose(drive.ratios["passive-olley"], EPS / (1 - EPS) / 0.8 ** 2,
                               rtol=1e-14)
    # Over steps the smart car is the chart's: flat to round-off.
    assert np.all(drive.step["smart"]["sync_height_error"] < 1e-12)


def test_claim5_bump_metrics_are_those_of_a_plain_run(drive):
    h, length, v = drive.bumps[1]
    res = hc.simulate(car(drive.ratios["smart"][1]), hc.Bump(h, length, at=1.0), v, 6.0, 1e-3)
    m = res.metrics()
    assert drive.bump["smart"]["residual_pitch_rms"][1] == pytest.approx(
        m.residual_pitch_rms, rel=1e-9)


def test_claim5_smart_wins_the_residual_pitch(drive):
    for road in ("bump", "step"):
        smart = drive.mean(road, "smart", "residual_pitch_rms")
        assert smart < drive.mean(road, "passive-chart", "residual_pitch_rms")
        assert smart < drive.mean(road, "passive-olley", "residual_pitch_rms")


# ---------------------------------------------------------------- open (a)

def test_open_a_residual_minimum_lies_below_the_chart():
    r = pc.residual_minimum(speeds_kmh=(28.0, 80.0))
    for j, v in enumerate(r.speeds):
        k = chart_k(L / v)
        assert r.chart_ratio[j] == pytest.approx(k, rel=1e-14)
        assert r.best_ratio[j] < k
        assert r.residual_at_best[j] < r.residual_at_chart[j]
        # A minimum: plain runs on either side leave more pitch.
        for f in (0.99, 1.01):
            m = hc.simulate(car(r.best_ratio[j] * f), hc.Step(H), v, 6.0, 1e-3).metrics()
            assert m.residual_pitch_rms > r.residual_at_best[j]
        m = hc.simulate(car(k), hc.Step(H), v, 6.0, 1e-3).metrics()
        assert r.residual_at_chart[j] == pytest.approx(m.residual_pitch_rms, rel=1e-9)
    assert -0.2 < r.gap[0] < -0.05     # 28 km/h: about -0.12


# ---------------------------------------------------------------- open (b)

def test_open_b_dynamic_index():
    r = pc.dynamic_index(speeds_kmh=(28.0, 80.0), curve_speeds_kmh=(20.0, 60.0))
    for j, v in enumerate(r.speeds):
        assert r.chart_ratio[j] == pytest.approx(chart_k(L / v), rel=1e-14)
    one = list(r.dynamic_indices).index(1.0)
    assert np.all(r.at_chart["sync_height_error"][one] < 1e-12)
    assert np.all(np.abs(r.at_chart["sync_time_error"][one]) < 1e-12)
    for i, di in enumerate(r.dynamic_indices):
        if i == one:
            continue
        assert np.all(r.at_chart["sync_height_error"][i] > 1e-5)
        assert np.all(np.abs(r.at_chart["sync_time_error"][i]) > 1e-3)
        # Simultaneous peaks are possible, but not at one height.
        assert np.all(np.abs(r.at_time_ratio["sync_time_error"][i]) < 1e-9)
        assert np.all(r.at_time_ratio["sync_height_error"][i] > 1e-4)
        m = hc.simulate(car(r.chart_ratio[0], dynamic_index=di), hc.Step(H), r.speeds[0], 6.0,
                        1e-3).metrics()
        assert r.at_chart["sync_height_error"][i, 0] == pytest.approx(m.sync_height_error,
                                                                     rel=1e-9)
    assert r.curves["sync_height_error"].shape == (3, 2)


# ---------------------------------------------------------------- open (c)

def test_open_c_wheels():
    r = pc.wheels(speeds_kmh=(28.0, 80.0))
    assert np.all(r.two["sync_height_error"] < 1e-12)
    assert np.all(r.four["sync_height_error"] > 1e-4)
    assert np.all(np.abs(r.four["sync_time_error"]) > 1e-3)
    assert np.all(r.four["residual_pitch_rms"] > r.two["residual_pitch_rms"])
    m = hc.simulate(car(chart_k(L / r.speeds[0]), wheels=True), hc.Step(H), r.speeds[0], 6.0,
                    1e-3).metrics()
    assert r.four["sync_time_error"][0] == pytest.approx(m.sync_time_error, rel=1e-9)
    assert np.all(np.abs(r.at_time_ratio["sync_time_error"]) < 1e-9)


# ---------------------------------------------------------------- open (d)

def test_open_d_comfort():
    r = pc.comfort_dampers()
    assert len(r.roads) == 3
    road = hc.iso8608.random_profile("C", 300.0, 8608, spacing=0.05)
    for j, ratio in ((2, 0.9098),):
        for name, cr in (("ideal", 0.0), ("linear", 1.0)):
            res = hc.simulate(car(ratio, cr, wheels=True), road, 80 / 3.6, 12.0, 1e-3)
            c = hc.comfort(res, 0.9)
            assert r.comfort[name]["vertical_rms"][j] == pytest.approx(c.vertical_rms, rel=1e-9)
            assert r.comfort[name]["pitch_rms"][j] == pytest.approx(c.pitch_rms, rel=1e-9)
    # What the report says: the ideal damper is the gentler vertically.
    assert np.all(r.comfort["ideal"]["vertical_rms"] < r.comfort["linear"]["vertical_rms"])
