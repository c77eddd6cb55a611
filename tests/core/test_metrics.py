"""The in-kernel metric pieces against independent references.

* The lobe rule for peaks against a reference written here from the rule's
  definition (split the extrema into lobes at the level crossings, take each
  lobe's extreme), on random extremum sequences.
* The window integrals against numpy's polynomial algebra (square, integrate,
  evaluate): the same polynomial, another implementation; 1e-13 relative.
* The end-of-run flags and NaNs of ``finish``.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from halfcar.core import metrics as mt


def reference_lobes(values, kinds, ref, level, band):
    """Peaks by definition: lobes of the sequence about ``level``.

    Each extremum beyond the band on its own side (a crest above, a trough
    below) belongs to the lobe of that side; consecutive such extrema on one
    side form one lobe; the first lobe is dropped when it is on the side the
    sequence starts on (``ref``). Returns the index of each lobe's extreme.
    """
    start = 0 if abs(ref - level) <= band else int(np.sign(ref - level))
    lobes = []  # (side, [indices])
    for i, (v, k) in enumerate(zip(values, kinds)):
        side = 1 if (k > 0 and v - level > band) else (-1 if (k < 0 and v - level < -band)
                                                        else 0)
        if side == 0:
            continue
        if lobes and lobes[-1][0] == side:
            lobes[-1][1].append(i)
        else:
            lobes.append((side, [i]))
    if lobes and lobes[0][0] == start:
        lobes = lobes[1:]
    return [max(idx, key=lambda j: side * values[j]) for side, idx in lobes]


def kernel_peaks(values, kinds, ref, level, band):
    params = np.zeros(mt.N_PARAMS)
    mt.set_params(params, 0.0, 0.0, 1.0, 1.0, level, band)
    acc = mt.new_metric_acc()
    mt.references(acc, params, 0.0, ref, ref)
    peaks = []
    for i, (v, k) in enumerate(zip(values, kinds)):
        before = acc[mt.N_FRONT]
        mt.count_peak(acc, params, mt.OBS_FRONT, float(i), v, k)
        if acc[mt.N_FRONT] > before:
            peaks.append(i)
        elif acc[mt.N_FRONT] > 0 and acc[mt.F_LAST] == v:
            peaks[-1] = i
    return peaks, acc


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(0, 40), band=st.sampled_from([0.0, 0.05]),
       ref=st.sampled_from([0.0, 1.0, -0.3]))
def test_lobe_rule_against_its_definition(seed, n, band, ref):
    rng = np.random.default_rng(seed)
    # Alternating extrema (as a smooth motion has), around a level of 1.
    kinds = np.where(np.arange(n) % 2 == 0, 1, -1) * rng.choice([1, -1])
    values = np.cumsum(kinds * rng.uniform(0.0, 0.6, n)) + rng.uniform(0.5, 1.5)
    level = 1.0
    peaks, acc = kernel_peaks(values, kinds, ref, level, band)
    assert peaks == reference_lobes(values, kinds, ref, level, band)
    if len(peaks) >= 3:
        assert acc[mt.T3F] == float(peaks[2]) and acc[mt.X1] == values[peaks[2]]
    else:
        assert math.isnan(acc[mt.T3F])


def test_ripples_and_the_impact_wiggle_are_no_peaks():
    # A step of 1 with wheels (the sedan, values / h): a wiggle up and
    # below zero, then the body's overshoots about the final level 1.
    values = [0.0347, -0.0279, 1.2458, 1.2401, 1.2449, 0.754, 1.0592, 0.9408]
    kinds = [1, -1, 1, -1, 1, -1, 1, -1]
    peaks, acc = kernel_peaks(values, kinds, 0.0, 1.0, 0.0)
    assert peaks == [2, 5, 6, 7]  # the crest at 1.2458 (not the ripple after it)
    assert acc[mt.N_FRONT] == 4.0 and acc[mt.T3F] == 6.0


def test_extrema_before_the_input_are_not_counted():
    params = np.zeros(mt.N_PARAMS)
    mt.set_params(params, 0.5, 1.0, 2.0, 2.0, 1.0, 0.0)
    acc = mt.new_metric_acc()
    mt.references(acc, params, 0.0, 0.0, 0.0)  # before both inputs: nothing recorded
    assert math.isnan(acc[mt.F_REF]) and math.isnan(acc[mt.R_REF])
    mt.references(acc, params, 0.5, 0.0, 0.0)
    assert acc[mt.F_REF] == 0.0 and math.isnan(acc[mt.R_REF])
    assert not mt.count_peak(acc, params, mt.OBS_FRONT, 0.4, 2.0, 1)  # before the input
    assert acc[mt.N_FRONT] == 0.0
    for time, value, kind in ((0.6, 1.5, 1), (0.9, 0.5, -1)):
        mt.count_peak(acc, params, mt.OBS_FRONT, time, value, kind)
    assert mt.count_peak(acc, params, mt.OBS_FRONT, 1.2, 1.1, 1)
    # The rear counts from its own input, after its reference.
    mt.count_peak(acc, params, mt.OBS_REAR, 1.1, 1.5, 1)
    assert acc[mt.N_REAR] == 0.0
    mt.references(acc, params, 1.0, 0.0, 0.0)
    for time, value, kind in ((1.1, 1.5, 1), (1.3, 0.6, -1), (1.6, 1.2, 1)):
        mt.count_peak(acc, params, mt.OBS_REAR, time, value, kind)
    assert acc[mt.T3R] == 1.6


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**31), order=st.integers(0, 20),
       t=st.floats(0.0, 3.0), h=st.floats(1e-4, 0.2),
       ev0=st.floats(0.0, 3.0), ev_len=st.floats(1e-3, 2.0),
       t3f=st.one_of(st.just(math.nan), st.floats(0.0, 3.0)), res_len=st.floats(1e-3, 2.0))
def test_window_integrals_against_numpy(seed, order, t, h, ev0, ev_len, t3f, res_len):
    rng = np.random.default_rng(seed)
    coef = rng.normal(size=order + 1) / np.arange(1, order + 2) ** 2
    params = np.zeros(mt.N_PARAMS)
    mt.set_params(params, 0.0, ev0, ev_len, res_len, 0.0, 0.0)
    acc = mt.new_metric_acc()
    acc[mt.T3F] = t3f
    square = np.zeros(2 * order + 2)
    mt.interval_integrals(acc, params, t, h, coef, order, 2 * order, square)

    p = np.polynomial.Polynomial(coef)
    antiderivative = (p * p).integ()

    def part(w0, w1):
        a, b = max(t, w0) - t, min(t + h, w1) - t
        return float(antiderivative(b) - antiderivative(a)) if b > a else 0.0

    scale = float(antiderivative(h)) + 1e-300
    assert acc[mt.EV_SUM] == pytest.approx(part(ev0, ev0 + ev_len), rel=1e-12,
                                           abs=1e-13 * scale)
    expected = part(t3f, t3f + res_len) if t3f == t3f else 0.0
    assert acc[mt.RES_SUM] == pytest.approx(expected, rel=1e-12, abs=1e-13 * scale)
    ends = [abs(p(w - t)) for w in (ev0, ev0 + ev_len) if t <= w <= t + h]
    assert acc[mt.EV_PEAK] == pytest.approx(max(ends, default=0.0), rel=1e-13)


def test_finish_flags_and_nans():
    params = np.zeros(mt.N_PARAMS)
    mt.set_params(params, 0.0, 0.3, 2.0, 2.0, 0.05, 0.0)
    out = np.zeros(mt.N_FINISHED)
    acc = mt.new_metric_acc()
    acc[mt.T_END] = 1.0  # a short run: no peaks, windows past the end
    flags = mt.finish(acc, params, 0.05, out)
    assert flags == (mt.NO_FRONT_THIRD_PEAK | mt.NO_REAR_THIRD_PEAK | mt.EVENT_PAST_END)
    assert np.all(np.isnan(out))
    acc[mt.T_END] = 5.0
    acc[mt.N_FRONT], acc[mt.T3F], acc[mt.X1], acc[mt.X2] = 3.0, 4.0, 0.06, 0.055
    acc[mt.EV_SUM], acc[mt.EV_PEAK] = 8e-4, 0.02
    flags = mt.finish(acc, params, 0.05, out)
    assert flags == mt.NO_REAR_THIRD_PEAK | mt.RESIDUAL_PAST_END
    assert out[mt.SYNC_HEIGHT] == pytest.approx(0.1, rel=1e-14)
    assert out[mt.EVENT_RMS] == pytest.approx(math.sqrt(8e-4 / 2.0) / 0.05, rel=1e-14)
    assert out[mt.EVENT_PEAK] == pytest.approx(0.4, rel=1e-14)
    assert math.isnan(out[mt.RESIDUAL_RMS]) and math.isnan(out[mt.SYNC_TIME])
    acc[mt.T_END] = 0.2  # the rear input after the end
    assert mt.finish(acc, params, 0.05, out) & mt.REAR_INPUT_PAST_END
