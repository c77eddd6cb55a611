"""ISO 8608 and ISO 2631 helpers at their edges, against hand-worked values.

* A sum of harmonics sampled uniformly over whole periods has a mean square
  of exactly sum(A_k^2 / 2): for random_profile that is the band integral
  of Gd (its docstring), bin by bin, whatever the seed.
* The weighting falls as f^-3 far above its 100 Hz band limit (the
  second-order low-pass times the -1 slope of the a-v transition).
"""

import math

import numpy as np
import pytest

import halfcar as hc
from halfcar.standards import iso2631, iso8608


# --- ISO 8608 ----------------------------------------------------------------

def mean_square_over_one_period(p, spacing, length):
    n = int(round(length / spacing))
    return float(np.mean(p.height[:n] ** 2))


@pytest.mark.parametrize("band", [(0.5, 2.83), (0.011, 2.83), (0.123, 0.457)])
def test_mean_square_is_the_band_integral_bin_by_bin(band):
    # dn = 0.01 cycles/m: band edges fall inside bins, clipped on both sides.
    p = iso8608.random_profile("C", 100.0, 7, spacing=0.05, band=band)
    expect = iso8608.band_rms("C", band=band) ** 2
    assert mean_square_over_one_period(p, 0.05, 100.0) == pytest.approx(expect, rel=1e-9)


def test_band_integral_by_hand():
    # w = 2: integral gd0 n0^2 n^-2 dn from a to b = gd0 n0^2 (1/a - 1/b).
    gd0 = iso8608.CLASSES["B"]
    assert iso8608.band_rms("B", band=(0.05, 0.2)) == pytest.approx(
        math.sqrt(gd0 * 0.01 * (20.0 - 5.0)), rel=1e-14)
    # w = 1: gd0 n0 ln(b / a).
    assert iso8608.band_rms("b", band=(0.05, 0.2), waviness=1.0) == pytest.approx(
        math.sqrt(gd0 * 0.1 * math.log(4.0)), rel=1e-14)


def test_class_psd_by_hand_and_scalar_out():
    g = iso8608.class_psd("a", 0.1)
    assert type(g) is float and g == 16e-6
    assert iso8608.class_psd("D", 0.2) == pytest.approx(1024e-6 / 4, rel=1e-15)
    assert iso8608.class_psd("D", [0.05, 0.2], waviness=1.0) == pytest.approx(
        [2048e-6, 512e-6], rel=1e-15)


@pytest.mark.parametrize("call, text", [
    (lambda: iso8608.class_psd("A", 0.1, waviness=0.0), "waviness = 0.0: must be a finite number > 0"),
    (lambda: iso8608.band_rms("A", waviness=-1.0), "waviness = -1.0: must be a finite number > 0"),
    (lambda: iso8608.random_profile("A", 10.0, 0, waviness=0.0),
     "waviness = 0.0: must be a finite number > 0"),
    (lambda: iso8608.class_psd("A", [0.1, 0.0]),
     "n: spatial frequencies must be finite and > 0 (cycles/m)"),
    (lambda: iso8608.random_profile("A", 0.0, 0), "length = 0.0 m: must be a finite number > 0 (m)"),
    (lambda: iso8608.random_profile("A", 10.0, -1), "seed = -1: must be an integer >= 0"),
    (lambda: iso8608.random_profile("A", 10.0, 0, spacing=20.0),
     "spacing = 20.0 m: must be a finite number > 0 and <= 10 (m)"),
    (lambda: iso8608.random_profile("A", 10.0, 0, start=math.nan),
     "start = nan m: must be a finite number (m)"),
    (lambda: iso8608.random_profile("A", 10.0, 0, band=(0.0, 1.0)),
     "band[0] = 0.0 cycles/m: must be a finite number > 0 (cycles/m)"),
    (lambda: iso8608.random_profile("A", 10.0, 0, band=(0.1, 20.0)),
     "band[1] = 20.0 cycles/m: must be a finite number > 0.1 and < 10 (cycles/m)"),
    (lambda: iso8608.band_rms("A", band=3),
     "band = 3: must be a pair (lo, hi) of spatial frequencies (cycles/m)"),
    # 0.1 m of road holds no harmonic up to 2.83 cycles/m: needs 0.5 / 2.83 m.
    (lambda: iso8608.random_profile("A", 0.1, 0, spacing=0.05),
     "length = 0.1 m: too short for band (0.011, 2.83) cycles/m; needs length >= 0.176678 m"),
])
def test_iso8608_refusals(call, text):
    with pytest.raises(ValueError) as e:
        call()
    assert str(e.value) == text


def uniform_profile(points, ds=0.1, seed=1):
    h = np.random.default_rng(seed).normal(size=points) * 1e-3
    return hc.Profile(ds * np.arange(points), h)


def test_profile_psd_needs_16_uniform_points():
    iso8608.profile_psd(uniform_profile(16))
    text = "profile: needs at least 16 points at one uniform spacing > 0 (m)"
    with pytest.raises(ValueError) as e:
        iso8608.profile_psd(uniform_profile(15))
    assert str(e.value) == text
    s = 0.1 * np.arange(32)
    for bad_step in (1e-7, 0.5):            # beyond rtol 1e-9, atol 0
        d = s.copy()
        d[10:] += bad_step * 0.1
        with pytest.raises(ValueError) as e:
            iso8608.profile_psd(hc.Profile(d, np.zeros(32)))
        assert str(e.value) == text


def test_profile_psd_default_and_given_segments():
    # Default segment: an eighth of the points, at least 16: n from 1 / segment
    # to the Nyquist 1 / (2 ds).
    n, g = iso8608.profile_psd(uniform_profile(1000))
    assert n[0] == pytest.approx(1 / 12.5, rel=1e-12) and n[-1] == pytest.approx(62 / 12.5, rel=1e-12)  # 125 points: 62 bins
    n, _ = iso8608.profile_psd(uniform_profile(40))
    assert n[0] == pytest.approx(1 / 1.6, rel=1e-12)
    n, _ = iso8608.profile_psd(uniform_profile(1000), segment=3.2)
    assert n[0] == pytest.approx(1 / 3.2, rel=1e-12)
    # The segment may range from 16 spacings to the whole profile.
    iso8608.profile_psd(uniform_profile(1000), segment=1.6)
    n, _ = iso8608.profile_psd(uniform_profile(1000), segment=100.0)
    assert n[0] == pytest.approx(0.01, rel=1e-12)
    for bad in (1.5, 100.5):
        with pytest.raises(ValueError, match=r"^segment = "):
            iso8608.profile_psd(uniform_profile(1000), segment=bad)


def test_profile_psd_ignores_the_mean_height():
    p = uniform_profile(512)
    _, g = iso8608.profile_psd(p)
    _, g_up = iso8608.profile_psd(hc.Profile(p.distance, p.height + 0.5))
    np.testing.assert_allclose(g_up, g, rtol=1e-6, atol=1e-3 * g.max())


def law(n, gd0=1e-4, w=2.0):
    return gd0 * (np.asarray(n) / iso8608.N0) ** (-w)


def test_fit_psd_band_is_inclusive_and_ignores_empty_bins():
    n = np.array([0.05, 0.1, 0.2, 0.4, 0.8])
    g = law(n)
    g[0] *= 10.0     # outside the band: ignored
    g[-1] *= 10.0
    gd0, w = iso8608.fit_psd(n, g, band=(0.1, 0.4))
    assert gd0 == pytest.approx(1e-4, rel=1e-12) and w == pytest.approx(2.0, rel=1e-12)
    # The band ends are inside: off-law bins at the ends change the fit.
    g2 = law(n)
    g2[1] *= 10.0
    assert iso8608.fit_psd(n, g2, band=(0.1, 0.4))[1] != pytest.approx(2.0, rel=1e-3)
    g3 = law(n)
    g3[3] *= 10.0
    assert iso8608.fit_psd(n, g3, band=(0.1, 0.4))[1] != pytest.approx(2.0, rel=1e-3)
    # A zero bin is no data, not log(0).
    g4 = law(n)
    g4[2] = 0.0
    gd0, w = iso8608.fit_psd(n, g4, band=(0.1, 0.4))
    assert gd0 == pytest.approx(1e-4, rel=1e-12) and w == pytest.approx(2.0, rel=1e-12)


def test_fit_psd_needs_two_bins():
    gd0, w = iso8608.fit_psd([0.1, 0.2], law([0.1, 0.2], 3e-5, 2.5), band=(0.1, 0.2))
    assert gd0 == pytest.approx(3e-5, rel=1e-12) and w == pytest.approx(2.5, rel=1e-12)
    with pytest.raises(ValueError) as e:
        iso8608.fit_psd([0.1, 0.2], law([0.1, 0.2]), band=(0.15, 0.4))
    assert str(e.value) == "band = (0.15, 0.4) cycles/m: fewer than two PSD bins in it to fit"


# --- ISO 2631 -----------------------------------------------------------------

@pytest.mark.parametrize("name", ["Wk", "Wd", "We"])
def test_weighting_falls_as_f_cubed_far_above_100_hz(name):
    ratio = abs(iso2631.weighting_response(name, 20000.0)) / abs(
        iso2631.weighting_response(name, 10000.0))
    assert ratio == pytest.approx(0.125, rel=0.01)


def test_weighting_response_of_a_scalar_is_a_complex():
    assert type(iso2631.weighting_response("Wk", 1.0)) is complex
    assert isinstance(iso2631.weighting_response("Wk", [1.0]), np.ndarray)
    with pytest.raises(ValueError) as e:
        iso2631.weighting_response("Wk", [1.0, -2.0])
    assert str(e.value) == "f = -2.0 Hz: must be finite and >= 0 (Hz)"


def test_skip_drops_whole_samples_before_the_skip_time():
    fs = 500.0
    t = np.arange(2000) / fs
    a = np.sin(2 * np.pi * 4.0 * t) + 0.5 * np.sin(2 * np.pi * 11.0 * t)
    aw = iso2631.weighted_acceleration(a, fs, "Wk")
    # No skip by default; skip = 1 s drops exactly the 500 samples before t = 1 s.
    assert iso2631.weighted_rms(a, fs, "Wk") == pytest.approx(
        math.sqrt(np.mean(aw ** 2)), rel=1e-12)
    assert iso2631.weighted_rms(a, fs, "Wk", skip=1.0) == pytest.approx(
        math.sqrt(np.mean(aw[500:] ** 2)), rel=1e-12)
    assert iso2631.vdv(a, fs, "Wk") == pytest.approx((np.sum(aw ** 4) / fs) ** 0.25, rel=1e-12)
    assert iso2631.vdv(a, fs, "Wk", skip=1.0) == pytest.approx(
        (np.sum(aw[500:] ** 4) / fs) ** 0.25, rel=1e-12)
    with pytest.raises(ValueError) as e:
        iso2631.vdv(a, fs, "Wk", skip=4.0)
    assert str(e.value) == "skip = 4.0 s: must be shorter than the record (4 s)"
