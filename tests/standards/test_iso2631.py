"""ISO 2631-1 weightings, r.m.s., VDV and comfort bands against the standard.

Tabulated weighting factors (x 1000) at the nominal one-third-octave
frequencies: ISO 2631-1:1997 Table 3 (Wk, Wd) and Table 4 (We), as
transcribed in public code found through the search corpus (two independent
transcriptions agree to the digit on every entry used here; one of them, and a
third, give the Wk values from 100 to 400 Hz). The table prints three
significant figures (two for a few of the smallest values), so a rounding of
at most 0.65 %: the tolerance is 1 %. Reference values at 100 rad/s
(Wd 0.1261, We 0.06287, four figures, ISO 8041 Table 1): zetlab.com,
"Frequency weighting functions".
"""

import math

import numpy as np
import pytest
from scipy import signal

from halfcar.standards import iso2631
from halfcar.standards.iso2631 import (comfort_band, vdv, weighted_acceleration,
                             weighted_rms, weighting_filter, weighting_response)

NOMINAL = [0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0,
           1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0,
           20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0,
           200.0, 250.0, 315.0, 400.0]

# ISO 2631-1 Table 3, Wk, 0.1 ... 400 Hz (x 1000).
TABLE_WK = [31.2, 48.6, 79.0, 121, 182, 263, 352, 418, 459, 477, 482, 484,
            494, 531, 631, 804, 967, 1039, 1054, 1036, 988, 902, 768, 636,
            513, 405, 314, 246, 186, 132, 88.7, 54.0, 28.5, 15.2, 7.9, 3.98,
            1.95]
# ISO 2631-1 Table 3, Wd, 0.1 ... 80 Hz (x 1000). 10 Hz: see below.
TABLE_WD = [62.4, 97.3, 158, 243, 365, 530, 713, 853, 944, 992, 1011, 1008,
            968, 890, 776, 642, 512, 409, 323, 253, None, 161, 125, 100,
            80.0, 63.2, 49.4, 38.8, 29.5, 21.1]
# ISO 2631-1 Table 4, We, 0.1 ... 80 Hz (x 1000).
TABLE_WE = [62.5, 97.5, 159, 245, 368, 536, 723, 862, 939, 941, 880, 772,
            632, 512, 409, 323, 253, 202, 160, 125, 100, 80.1, 62.5, 50.0,
            39.9, 31.6, 24.7, 19.4, 14.8, 10.5]

TABLES = {"Wk": TABLE_WK, "Wd": TABLE_WD, "We": TABLE_WE}
NAMES = ("Wk", "Wd", "We")


def _rows(name):
    return [(f, v) for f, v in zip(NOMINAL, TABLES[name]) if v is not None]


# ---------------------------------------------------------------- analog weighting
@pytest.mark.parametrize("name", NAMES)
def test_weighting_matches_the_tabulated_factors(name):
    """|W| at the nominal band centres within 1 % (the table's rounding)."""
    f, table = np.array(_rows(name)).T
    got = np.abs(weighting_response(name, f)) * 1000
    np.testing.assert_allclose(got, table, rtol=0.01)


def test_wd_at_10_hz():
    """Two transcriptions of Table 3 give 212 for Wd at 10 Hz, a third 202.

    212 breaks the table's own 1/f fall of Wd (253 at 8 Hz, 161 at 12.5 Hz:
    253 * 8/10 = 202) and the Annex A definition, so it is taken to be a
    misprint; the definition gives 201.7. Tolerance 1 %.
    """
    assert abs(weighting_response("Wd", 10.0)) * 1000 == pytest.approx(202, rel=0.01)


@pytest.mark.parametrize("name,value", [("Wd", 0.1261), ("We", 0.06287)])
def test_weighting_at_100_rad_per_s(name, value):
    """ISO 8041 reference values (four figures): tolerance 0.05 %."""
    f = 100 / (2 * math.pi)
    assert abs(weighting_response(name, f)) == pytest.approx(value, rel=5e-4)


def test_weighting_response_is_vectorised():
    f = np.array([[0.5, 1.0], [8.0, 80.0]])
    w = weighting_response("Wk", f)
    assert w.shape == (2, 2) and np.iscomplexobj(w)
    assert w[1, 0] == pytest.approx(weighting_response("Wk", 8.0), rel=1e-14)
    assert isinstance(weighting_response("Wk", 8.0), complex)
    assert weighting_response("Wd", 0.0) == 0          # the 0.4 Hz high-pass
    assert np.abs(weighting_response("We", [1e-3, 1e4])).max() < 1e-4


# ---------------------------------------------------------------- digital filter
def _digital_error(name, fs, f_max):
    f = np.geomspace(0.05, f_max, 400)
    _, h = signal.sosfreqz(weighting_filter(name, fs), worN=f, fs=fs)
    return np.max(np.abs(np.abs(h) / np.abs(weighting_response(name, f)) - 1))


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("fs", [250.0, 1000.0, 5000.0])
def test_digital_filter_matches_analog_to_fs_over_30(name, fs):
    """Bilinear + prewarping: within 1 % up to fs/30 (measured <= 0.78 %)."""
    assert _digital_error(name, fs, fs / 30) < 0.01


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("fs", [500.0, 2000.0])
def test_digital_filter_matches_analog_to_fs_over_20(name, fs):
    """Within 1 % up to fs/20 for fs <= 2 kHz (measured <= 0.82 %)."""
    assert _digital_error(name, fs, fs / 20) < 0.01


@pytest.mark.parametrize("name", NAMES)
def test_digital_filter_at_fs_over_10_is_the_bilinear_warping(name):
    """At fs/10 the bilinear transform's warping of the 1/f slope shows:
    (pi/10)^2/3 = 3.3 %, not 1 %. Pinned at 3.5 % for fs = 1 kHz."""
    err = _digital_error(name, 1000.0, 100.0)
    assert 0.02 < err < 0.035


def test_filter_is_second_order_sections():
    sos = weighting_filter("Wk", 1000.0)
    assert sos.shape == (4, 6)                   # HP, LP, a-v, upward step
    assert weighting_filter("Wd", 1000.0).shape == (3, 6)
    np.testing.assert_array_equal(sos[:, 3], 1.0)
    assert np.all(np.abs(np.roots(sos[0, 3:])) < 1)   # stable


# ---------------------------------------------------------------- r.m.s. and VDV
FS = 1000.0


def _sine(amplitude, f, duration):
    t = np.arange(round(duration * FS)) / FS
    return amplitude * np.sin(2 * np.pi * f * t)


@pytest.mark.parametrize("name,f", [("Wk", 1.0), ("Wk", 5.0), ("Wk", 16.0),
                                    ("Wk", 50.0), ("Wd", 0.8), ("Wd", 2.0),
                                    ("Wd", 40.0), ("We", 1.0), ("We", 8.0)])
def test_weighted_rms_of_a_sine(name, f):
    """A sin(2 pi f t): a_w = A |W(f)| / sqrt(2) within 1 % once settled
    (10 s skipped, 30 s of whole periods kept)."""
    amplitude = 1.3
    got = weighted_rms(_sine(amplitude, f, 40.0), FS, name, skip=10.0)
    expected = amplitude * abs(weighting_response(name, f)) / math.sqrt(2)
    assert got == pytest.approx(expected, rel=0.01)


def test_weighted_acceleration_is_the_filtered_signal():
    a = _sine(1.0, 5.0, 4.0)
    aw = weighted_acceleration(a, FS, "Wk")
    assert aw.shape == a.shape
    np.testing.assert_allclose(aw, signal.sosfilt(weighting_filter("Wk", FS), a))


@pytest.mark.parametrize("name,f", [("Wk", 4.0), ("Wd", 1.0), ("We", 10.0)])
def test_vdv_of_a_sine(name, f):
    """VDV of B sin over T (whole periods) = B (3 T / 8)^(1/4), B = A |W(f)|;
    the whole record, start-up transient included: within 1 %."""
    amplitude, duration = 2.0, 60.0
    b = amplitude * abs(weighting_response(name, f))
    got = vdv(_sine(amplitude, f, duration), FS, name)
    assert got == pytest.approx(b * (3 * duration / 8) ** 0.25, rel=0.01)


def test_vdv_skip_and_units_of_time():
    a = _sine(1.0, 4.0, 40.0)
    b = abs(weighting_response("Wk", 4.0))
    assert vdv(a, FS, "Wk", skip=8.0) == pytest.approx(b * (3 * 32 / 8) ** 0.25, rel=0.005)


# ---------------------------------------------------------------- comfort
NU, ALU, FU, U, VU, EU = (band[0] for band in iso2631.COMFORT_BANDS)


@pytest.mark.parametrize("x,labels", [
    (0.0, [NU]), (0.3149, [NU]), (0.315, [ALU]), (0.4999, [ALU]),
    (0.5, [ALU, FU]), (0.63, [ALU, FU]), (0.6301, [FU]), (0.7999, [FU]),
    (0.8, [FU, U]), (1.0, [FU, U]), (1.0001, [U]), (1.25, [U, VU]),
    (1.6, [U, VU]), (1.6001, [VU]), (2.0, [VU]), (2.0001, [VU, EU]),
    (2.5, [VU, EU]), (2.5001, [EU]), (10, [EU]),
])
def test_comfort_band_edges(x, labels):
    """ISO 2631-1 Annex C.2.3; exact at the edges (no tolerance)."""
    assert comfort_band(x) == labels


def test_every_level_has_a_comfort_label():
    assert all(1 <= len(comfort_band(x)) <= 2 for x in np.linspace(0, 4, 4001))


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("call,match", [
    (lambda: weighting_response("Wx", 1.0), r"name = 'Wx'.*'Wk', 'Wd', 'We'"),
    (lambda: weighting_response(None, 1.0), r"name = None"),
    (lambda: weighting_response("Wk", -1.0), r"f = -1.0 Hz.*>= 0"),
    (lambda: weighting_response("Wk", [1.0, np.nan]), r"f = nan Hz.*finite"),
    (lambda: weighting_response("Wk", "ten"), r"f = 'ten'.*Hz"),
    (lambda: weighting_filter("Wk", 200.0), r"fs = 200.0 Hz.*> 200 \(Hz\)"),
    (lambda: weighting_filter("Wk", math.inf), r"fs = inf Hz"),
    (lambda: weighting_filter("Wk", "1000"), r"fs = '1000'.*Hz"),
    (lambda: weighting_filter("Wk", True), r"fs = True"),
    (lambda: weighting_filter("wk", 1000.0), r"name = 'wk'"),
    (lambda: weighted_rms([0.0, np.nan], FS, "Wk"), r"a\[1\] = .*nan.* m/s\^2: must be finite"),
    (lambda: weighted_rms([[0.0]], FS, "Wd"), r"a: must be a 1-D array \(m/s\^2\)"),
    (lambda: weighted_rms([], FS, "We"), r"a: must have at least one sample \(rad/s\^2\)"),
    (lambda: weighted_rms([1.0] * 10, FS, "Wk", skip=-1), r"skip = -1.0 s.*>= 0"),
    (lambda: vdv([1.0] * 10, FS, "Wk", skip=0.01), r"skip = 0.01 s.*shorter than the record"),
    (lambda: vdv([1.0] * 10, 100.0, "Wk"), r"fs = 100.0 Hz"),
    (lambda: comfort_band(-0.1), r"a_w_rms = -0.1 m/s\^2.*>= 0"),
    (lambda: comfort_band(math.nan), r"a_w_rms = nan m/s\^2"),
    (lambda: comfort_band("0.5"), r"a_w_rms = '0.5'"),
])
def test_bad_input_raises(call, match):
    with pytest.raises(ValueError, match=match):
        call()
