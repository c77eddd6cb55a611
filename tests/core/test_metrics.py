"""The in-kernel metric accumulator against the trajectory metrics.

Oracle: :func:`halfcar.metrics.window_rms` and :func:`window_peak` (numpy
trapezoid over the whole sampled record, window ends interpolated), on the
same samples. The accumulator sees them the way the integrator feeds them: in
batches of any size, some skipped when :func:`relevant` says no window is
reached, and the residual window known only once the integrator has passed
the front's third peak. Tolerance 1e-12 relative (the sums are associated
differently).
"""

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from halfcar.core import metrics as mt
from halfcar.metrics import window_peak, window_rms

DT = 1e-3
N = 3001  # 3 s of samples


def feed(p, batches, params, t3f):
    """Feed ``p`` in the given batch sizes like the integrator does."""
    acc = mt.new_metric_acc()
    k = 0
    for size in batches:
        size = min(size, N - k)
        if size <= 0:
            break
        if (k + size - 1) * DT >= t3f:
            acc[mt.T3F] = t3f  # located before this batch's outputs are fed
        if mt.relevant_batch(k, k + size, DT, params, acc):
            mt.accumulate(k, size, DT, p[k:k + size].copy(), params[mt.EVENT_START],
                          params[mt.EVENT_STOP], params[mt.RESIDUAL_LENGTH], acc)
        else:
            mt.skip(k + size - 1, DT, p[k + size - 1], acc)
        k += size
    return acc


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), batch=st.lists(st.integers(1, 64), min_size=1, max_size=8),
       ev0=st.floats(0.0, 1.0), ev_len=st.floats(0.0005, 1.9),
       t3f=st.floats(0.001, 0.99), res_len=st.floats(0.0005, 2.0))
# A window opening exactly on a sample: its peak includes that sample.
@example(seed=0, batch=[1], ev0=0.0, ev_len=0.001024, t3f=0.5, res_len=1.0)
@example(seed=1, batch=[64], ev0=0.25, ev_len=0.5, t3f=0.5, res_len=1.0)
def test_accumulator_equals_trajectory_metrics(seed, batch, ev0, ev_len, t3f, res_len):
    rng = np.random.default_rng(seed)
    t = np.arange(N) * DT
    p = np.cumsum(rng.normal(size=N)) * 0.1 + np.sin(7.0 * t)
    batches = (batch * (N // len(batch) + 1))[:N]
    params = np.array([0.0, 0.2, ev0, ev0 + ev_len, res_len, 1.0])
    acc = feed(p, batches, params, t3f)

    ev_rms = np.sqrt(acc[mt.EV_SUM] / acc[mt.EV_COVER])
    assert np.isclose(ev_rms, window_rms(t, p, ev0, ev0 + ev_len), rtol=1e-12, atol=0)
    assert np.isclose(acc[mt.EV_COVER], ev_len, rtol=1e-12)
    assert np.isclose(acc[mt.EV_PEAK], window_peak(t, p, ev0, ev0 + ev_len), rtol=1e-12)
    res_rms = np.sqrt(acc[mt.RES_SUM] / acc[mt.RES_COVER])
    assert np.isclose(res_rms, window_rms(t, p, t3f, t3f + res_len), rtol=1e-12, atol=0)
    assert np.isclose(acc[mt.RES_COVER], res_len, rtol=1e-12)


def test_batches_do_not_change_the_sums():
    """One batch per sample and the longest batches give the same metrics."""
    rng = np.random.default_rng(3)
    p = rng.normal(size=N)
    params = np.array([0.0, 0.2, 0.31, 1.77, 1.5, 1.0])
    single = feed(p, [1] * N, params, 0.42)
    long = feed(p, [64] * N, params, 0.42)
    for i in (mt.EV_SUM, mt.EV_PEAK, mt.RES_SUM, mt.EV_COVER, mt.RES_COVER):
        assert np.isclose(single[i], long[i], rtol=1e-12)


def test_third_peak_counts_from_each_input():
    acc = mt.new_metric_acc()
    params = np.array([0.5, 1.0, 1.0, 3.0, 2.0, 1.0])
    assert not mt.third_peak(acc, params, 0, 0.4, 1.0)  # before the front input
    assert not mt.third_peak(acc, params, 0, 0.6, 1.0)
    assert not mt.third_peak(acc, params, 0, 0.9, -1.0)
    assert mt.third_peak(acc, params, 0, 1.2, 0.7)
    assert acc[mt.T3F] == 1.2 and acc[mt.X1] == 0.7
    for time in (0.9, 1.1, 1.3, 1.6):  # the first is before the rear input
        mt.third_peak(acc, params, 1, time, 0.0)
    assert acc[mt.T3R] == 1.6
