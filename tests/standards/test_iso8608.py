"""ISO 8608 random roads: reproducibility, spectrum, RMS, classification."""

import math

import numpy as np
import pytest
from scipy import integrate

import halfcar as hc
from halfcar.standards import iso8608 as iso

from ..conftest import corner_car


def test_class_psd_values_and_shape():
    # Exact by definition (rel 1e-15): Gd(n0) is the class mean, slope -2.
    assert iso.class_psd("A", 0.1) == pytest.approx(16e-6, rel=1e-15)
    assert iso.class_psd("h", 0.1) == pytest.approx(262144e-6, rel=1e-15)
    n = np.array([[0.01, 0.1], [1.0, 2.0]])
    g = iso.class_psd("C", n)
    assert g.shape == (2, 2)
    np.testing.assert_allclose(g, 256e-6 * (n / 0.1) ** -2.0, rtol=1e-15)
    np.testing.assert_allclose(iso.class_psd("C", n, waviness=3.0),
                               256e-6 * (n / 0.1) ** -3.0, rtol=1e-15)
    means = list(iso.CLASSES.values())
    np.testing.assert_allclose(np.diff(np.log(means)), math.log(4.0), rtol=1e-12)


@pytest.mark.parametrize("w", [1.0, 2.0, 2.5])
def test_band_rms_is_the_band_integral_of_the_psd(w):
    # Closed form against adaptive quadrature, rel 1e-8.
    exact = integrate.quad(lambda n: iso.class_psd("D", n, w), 0.011, 2.83,
                           points=[0.1], limit=200, epsabs=0.0, epsrel=1e-12)[0]
    assert iso.band_rms("D", waviness=w) == pytest.approx(math.sqrt(exact), rel=1e-8)


def test_same_seed_same_profile_other_seed_other_profile():
    a = iso.random_profile("C", 200.0, seed=7)
    b = iso.random_profile("C", 200.0, seed=7)
    c = iso.random_profile("C", 200.0, seed=8)
    assert a == b  # bit for bit
    assert np.max(np.abs(a.height - c.height)) > 0.1 * np.std(a.height)


def test_heights_are_the_documented_sum_of_harmonics():
    # Oracle: the docstring's formula summed directly with np.cos at a few
    # points; agreement to 1e-10 of the RMS (round-off only).
    length, spacing, band = 50.0, 0.1, (0.05, 2.0)
    p = iso.random_profile("B", length, seed=3, spacing=spacing, band=band,
                           start=10.0)
    dn = 1.0 / length
    k = np.arange(math.ceil(band[0] / dn - 0.5), math.floor(band[1] / dn + 0.5) + 1)
    lo = np.maximum((k - 0.5) * dn, band[0])
    hi = np.minimum((k + 0.5) * dn, band[1])
    k, lo, hi = k[hi > lo], lo[hi > lo], hi[hi > lo]  # empty bins hold no harmonic
    power = 64e-6 * 0.1 ** 2 * (1.0 / lo - 1.0 / hi)  # integral of Gd, w = 2
    phase = np.random.Generator(np.random.PCG64(3)).uniform(0, 2 * np.pi, k.size)
    j = np.array([0, 1, 17, 250, 499, 500])
    s = j * spacing
    direct = np.cos(2 * np.pi * np.outer(s, k * dn) + phase) @ np.sqrt(2 * power)
    np.testing.assert_allclose(p.height[j], direct,
                               atol=1e-10 * np.std(p.height), rtol=0)
    np.testing.assert_allclose(p.distance[j], 10.0 + s, rtol=1e-15)
    assert p.distance.size == 501


def test_start_shifts_the_road_without_changing_it():
    a = iso.random_profile("D", 30.0, seed=1)
    b = iso.random_profile("D", 30.0, seed=1, start=-5.0)
    np.testing.assert_array_equal(a.height, b.height)
    np.testing.assert_allclose(b.distance, a.distance - 5.0, rtol=0, atol=1e-12)
    assert b.distance[0] == -5.0


@pytest.mark.parametrize("road_class", ["A", "C", "E"])
def test_welch_psd_matches_the_class_psd(road_class):
    # 8 seeds x 400 m, Welch 50 m segments: mean |log10(G / Gd)| < 0.15 over
    # the band interior 0.05..2 cycles/m (observed ~0.012), worst bin < 0.3.
    gs = []
    for seed in range(8):
        n, g = iso.profile_psd(iso.random_profile(road_class, 400.0, seed))
        gs.append(g)
    interior = (n >= 0.05) & (n <= 2.0)
    ratio = np.log10(np.mean(gs, axis=0) / iso.class_psd(road_class, n))[interior]
    assert np.mean(np.abs(ratio)) < 0.15
    assert np.max(np.abs(ratio)) < 0.3


def test_psd_is_band_limited():
    # Above the band the PSD is leakage only: < 1e-3 of Gd (observed ~1e-6).
    p = iso.random_profile("C", 200.0, seed=2, spacing=0.05, band=(0.05, 1.0))
    n, g = iso.profile_psd(p)
    above = n > 1.5
    assert np.all(g[above] < 1e-3 * iso.class_psd("C", n[above]))


@pytest.mark.parametrize("road_class", list("ABCDEF"))
def test_classify_recovers_the_class(road_class):
    # One 300 m road per class; the fitted Gd(n0) is within ~5 % of the
    # class mean (a class spans a factor 2 either side).
    p = iso.random_profile(road_class, 300.0, seed=11)
    assert iso.classify(p) == road_class
    gd0, w = iso.fit_psd(*iso.profile_psd(p))
    assert abs(math.log10(gd0 / iso.CLASSES[road_class])) < 0.1
    assert w == pytest.approx(2.0, abs=0.1)


def test_class_limits_are_a_factor_two_about_the_mean():
    # Scaling a class-C road's PSD by 1.6 keeps it C, by 2.5 makes it D, by
    # 1 / 2.5 makes it B (the fitted Gd(n0) of the seed is within 5 %).
    p = iso.random_profile("C", 300.0, seed=5)
    scaled = [hc.Profile(p.distance, math.sqrt(f) * p.height) for f in (1.6, 2.5, 0.4)]
    assert [iso.classify(q) for q in scaled] == ["C", "D", "B"]
    tiny = hc.Profile(p.distance, 1e-3 * p.height)
    huge = hc.Profile(p.distance, 1e3 * p.height)
    assert (iso.classify(tiny), iso.classify(huge)) == ("A", "H")


def test_rms_equals_the_band_integral():
    # Harmonics at k / length are orthogonal over the period, so the mean
    # square over one period is exactly the sum of A_k^2 / 2 = the band
    # integral of Gd (required within 10 %; observed rel ~1e-15).
    p = iso.random_profile("E", 500.0, seed=4)
    rms = math.sqrt(np.mean(p.height[:-1] ** 2))
    assert rms == pytest.approx(iso.band_rms("E"), rel=0.10)
    assert rms == pytest.approx(iso.band_rms("E"), rel=1e-9)


def test_short_road_omits_frequencies_it_cannot_hold():
    # 20 m: nothing below 1 / (2 x 20) = 0.025 cycles/m, so the mean square
    # is the integral over 0.025..2.83 only (rel 1e-9).
    p = iso.random_profile("C", 20.0, seed=4)
    rms = math.sqrt(np.mean(p.height[:-1] ** 2))
    assert rms == pytest.approx(iso.band_rms("C", band=(0.025, 2.83)), rel=1e-9)
    assert rms < 0.8 * iso.band_rms("C")


def test_simulate_starts_at_rest_on_the_first_height():
    # The profile's first height is not zero; the car starts in equilibrium
    # on it (bounce at t = 0 equals it to 1e-12 m).
    p = iso.random_profile("C", 100.0, seed=3)
    assert p.height[0] != 0.0
    r = hc.simulate(corner_car(), p, 20.0, 2.0, 0.01)
    assert r.bounce[0] == pytest.approx(p.height[0], abs=1e-12)
    assert np.all(np.isfinite(r.bounce))


@pytest.mark.parametrize("kwargs, words", [
    (dict(road_class="I"), ["road_class", "'I'", "A, B, C, D, E, F, G, H"]),
    (dict(road_class=3), ["road_class"]),
    (dict(length=0.0), ["length", "0.0 m", "> 0"]),
    (dict(length=float("nan")), ["length", "m"]),
    (dict(spacing=-0.1), ["spacing", "-0.1 m", "> 0"]),
    (dict(spacing=200.0), ["spacing", "200.0 m", "<= 100"]),
    (dict(seed=1.5), ["seed", "1.5", "integer"]),
    (dict(seed=-1), ["seed", "-1", ">= 0"]),
    (dict(band=(0.0, 1.0)), ["band[0]", "0.0 cycles/m", "> 0"]),
    (dict(band=(0.5, 0.1)), ["band[1]", "0.1 cycles/m", "> 0.5"]),
    (dict(band=(0.011, 10.0)), ["band[1]", "10.0 cycles/m", "< 10"]),
    (dict(band=0.1), ["band", "pair"]),
    (dict(waviness=0.0), ["waviness", "> 0"]),
    (dict(start=float("inf")), ["start", "m"]),
    (dict(method="fft"), ["method", "'fft'", "harmonics"]),
    (dict(length=0.1, spacing=0.05, band=(0.011, 2.83)), ["length", "too short"]),
])
def test_bad_inputs_name_the_parameter(kwargs, words):
    args = dict(road_class="C", length=100.0, seed=0) | kwargs
    with pytest.raises(ValueError) as info:
        iso.random_profile(**args)
    for word in words:
        assert word in str(info.value)


def test_bad_psd_inputs():
    with pytest.raises(ValueError, match="road_class"):
        iso.class_psd("Z", 0.1)
    with pytest.raises(ValueError, match="n: .*> 0"):
        iso.class_psd("A", [0.1, 0.0])
    with pytest.raises(ValueError, match="profile: .*uniform"):
        iso.profile_psd(hc.Profile(np.r_[np.arange(20.0), 30.0], np.zeros(21)))
    with pytest.raises(ValueError, match="profile = "):
        iso.profile_psd(hc.Step(0.1))
    p = iso.random_profile("A", 10.0, seed=0)
    with pytest.raises(ValueError, match="segment = 20.0 m"):
        iso.profile_psd(p, segment=20.0)
    with pytest.raises(ValueError, match="band"):
        iso.fit_psd([1.0, 2.0], [1.0, 1.0], band=(3.0, 4.0))
