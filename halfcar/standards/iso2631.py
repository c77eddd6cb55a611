"""Whole-body vibration evaluation after ISO 2631-1:1997.

Frequency weightings Wk (vertical, seated/standing/recumbent), Wd
(horizontal) and We (rotational), their digital realisation, the weighted
r.m.s. acceleration (ISO 2631-1 6.1, eq. 1), the vibration dose value
(6.3.2, eq. 5) and the comfort reactions of Annex C.

Sources of the numbers
----------------------
* Weighting definition and parameters: ISO 2631-1:1997 Annex A (Tables A.1,
  A.2; the same as ISO 8041 Table 3), as reproduced in the Larson Davis HVM200
  Reference Manual, Table 3.1 "Parameters and transfer functions of the
  frequency weightings (source: ISO 8041)", together with its reference code
  for the four filter stages (manual page 30):

  ====  ===  ===  ====  ====  ====  ====  ====  ====  ====
        f1   f2   f3    f4    Q4    f5    Q5    f6    Q6
  ====  ===  ===  ====  ====  ====  ====  ====  ====  ====
  Wk    0.4  100  12.5  12.5  0.63  2.37  0.91  3.35  0.91
  Wd    0.4  100  2     2     0.63  inf   -     inf   -
  We    0.4  100  1     1     0.63  inf   -     inf   -
  ====  ===  ===  ====  ====  ====  ====  ====  ====  ====

  (Hz; Q1 = Q2 = 1/sqrt(2); gain K = 1 for all three.)
* The transfer function is checked against the one-third-octave weighting
  factors of ISO 2631-1 Table 3 (Wk, Wd) and Table 4 (We); see
  ``tests/standards/test_iso2631.py``.
* Comfort reactions: ISO 2631-1 Annex C (C.2.3).
"""

import math

import numpy as np
from scipy import signal

from halfcar.base import validate

#: ISO 2631-1 Table A.1 / ISO 8041 Table 3 (Hz and -). ``None``: no upward step.
WEIGHTINGS = {
    "Wk": dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, Q4=0.63,
               f5=2.37, Q5=0.91, f6=3.35, Q6=0.91),
    "Wd": dict(f1=0.4, f2=100.0, f3=2.0, f4=2.0, Q4=0.63,
               f5=None, Q5=None, f6=None, Q6=None),
    "We": dict(f1=0.4, f2=100.0, f3=1.0, f4=1.0, Q4=0.63,
               f5=None, Q5=None, f6=None, Q6=None),
}

_Q_BUTTERWORTH = 1 / math.sqrt(2)   # Q1 = Q2 of the band limiting

#: ISO 2631-1 Annex C.2.3: (label, lower, upper) in m/s^2. ``None`` marks an
#: open end, whose other bound is strict ("less than 0.315", "greater than
#: 2"); closed ranges ("0.315 to 0.63") include both ends. They overlap.
COMFORT_BANDS = (
    ("not uncomfortable", None, 0.315),
    ("a little uncomfortable", 0.315, 0.63),
    ("fairly uncomfortable", 0.5, 1.0),
    ("uncomfortable", 0.8, 1.6),
    ("very uncomfortable", 1.25, 2.5),
    ("extremely uncomfortable", 2.0, None),
)


def _params(name):
    if not isinstance(name, str) or name not in WEIGHTINGS:
        allowed = ", ".join(repr(k) for k in WEIGHTINGS)
        raise ValueError(f"name = {name!r}: must be one of {allowed}")
    return WEIGHTINGS[name]


def _stages(name, omega):
    """The analog stages of ``name`` as ``(b, a)`` in descending powers of s.

    ``omega(f)`` turns a characteristic frequency (Hz) into the angular
    frequency (rad/s) used in the stage: ``2 pi f`` for the analog weighting,
    the prewarped value for the digital one.
    """
    p = _params(name)
    q = _Q_BUTTERWORTH
    w1, w2, w3, w4 = (omega(p[k]) for k in ("f1", "f2", "f3", "f4"))
    stages = [
        ([1.0, 0.0, 0.0], [1.0, w1 / q, w1 * w1]),            # high-pass f1
        ([0.0, 0.0, w2 * w2], [1.0, w2 / q, w2 * w2]),        # low-pass f2
        # a-v transition (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
        ([0.0, w4 * w4 / w3, w4 * w4], [1.0, w4 / p["Q4"], w4 * w4]),
    ]
    if p["f5"] is not None:
        # upward step (s^2 + w5 s/Q5 + w5^2) / (s^2 + w6 s/Q6 + w6^2): gain
        # (f5/f6)^2 at low, 1 at high frequency, as in the HVM200 reference
        # code; this is what reproduces Table 3 (Wk = 0.482 at 1 Hz).
        w5, w6 = omega(p["f5"]), omega(p["f6"])
        stages.append(([1.0, w5 / p["Q5"], w5 * w5],
                       [1.0, w6 / p["Q6"], w6 * w6]))
    return stages


def weighting_response(name, f):
    """Complex frequency response ``W(j 2 pi f)`` of an ISO 2631-1 weighting.

    Parameters
    ----------
    name : {"Wk", "Wd", "We"}
        The weighting (ISO 2631-1 Table 1/2; Annex A).
    f : float or array_like
        Frequencies (Hz), finite and >= 0; any shape.

    Returns
    -------
    complex or ndarray of complex
        ``W`` (-), the shape of ``f``. ``abs(W)`` is the weighting factor of
        ISO 2631-1 Tables 3 and 4 (for We: rad/s^2 in, rad/s^2 out).
    """
    _params(name)
    try:
        freq = np.asarray(f, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"f = {f!r}: must be frequencies (Hz), finite and >= 0") from None
    bad = ~np.isfinite(freq) | (freq < 0)
    if bad.any():
        raise ValueError(f"f = {float(freq[bad].flat[0])!r} Hz: "
                         "must be finite and >= 0 (Hz)")
    s = 2j * np.pi * freq
    out = np.ones_like(s)
    for b, a in _stages(name, lambda fc: 2 * math.pi * fc):
        out = out * np.polyval(b, s) / np.polyval(a, s)
    return complex(out) if out.ndim == 0 else out


def weighting_state_space(name):
    """A continuous state-space realisation of an ISO 2631-1 weighting.

    The analog stages (the transfer function of :func:`weighting_response`)
    in cascade, each second-order stage ``(b2 s^2 + b1 s + b0) / (s^2 +
    (w/Q) s + w^2)`` in the scaled form ``x1' = w x2``, ``x2' = -w x1 -
    (w/Q) x2 + u`` (states of the size of their input over ``w``, not
    ``w^2``: no state is many orders smaller than another). The cascade has
    no direct feedthrough (the band-limiting low-pass has none), so a Dirac
    pulse of the input moves the state by a finite jump.

    Parameters
    ----------
    name : {"Wk", "Wd", "We"}

    Returns
    -------
    a : ndarray, shape (n, n)
        1/s.
    b : ndarray, shape (n,)
        Input vector (the weighted quantity's unit per unit input, times 1/s).
    c : ndarray, shape (n,)
        Output row: ``y = c . x``.
    """
    stages = _stages(name, lambda fc: 2 * math.pi * fc)
    n = 2 * len(stages)
    a = np.zeros((n, n))
    b = np.zeros(n)
    # Each stage's input is the previous stage's output c_prev . x + d_prev u.
    c_prev = np.zeros(n)
    d_prev = 1.0
    for i, (num, den) in enumerate(stages):
        w = math.sqrt(den[2])
        two_zeta_w = den[1]
        b2, b1, b0 = num
        j = 2 * i
        a[j, j + 1] = w
        a[j + 1, j] = -w
        a[j + 1, j + 1] = -two_zeta_w
        a[j + 1, :] += c_prev       # input row: the previous output
        b[j + 1] = d_prev
        # y = b2 u + (b1 - b2 a1) x' + (b0 - b2 a0) x, x = x1 / w, x' = x2.
        c = c_prev * b2
        c[j] += (b0 - b2 * den[2]) / w
        c[j + 1] += b1 - b2 * two_zeta_w
        c_prev, d_prev = c, d_prev * b2
    if d_prev != 0.0:
        raise AssertionError("an ISO 2631-1 weighting has no direct feedthrough")
    return a, b, c_prev


def _sample_rate(name, fs):
    f2 = _params(name)["f2"]
    return validate.real("fs", fs, "Hz", gt=2 * f2)


def weighting_filter(name, fs):
    """Digital ISO 2631-1 weighting filter for sample rate ``fs``.

    Each analog stage (high-pass, low-pass, a-v transition, upward step) is
    mapped by the bilinear transform with every characteristic frequency
    prewarped, ``omega -> 2 fs tan(omega / (2 fs))``, so the digital stage
    matches the analog one exactly at its corner frequencies. What is left
    is the bilinear frequency warping: a relative magnitude error of about
    ``|n| (pi f / fs)^2 / 3``, ``n`` the local log-log slope of ``|W|``
    (-1 between the a-v transition and 100 Hz, -3 above). Measured for fs
    from 250 Hz to 5 kHz: <= 0.8 % up to ``fs/30``; <= 0.9 % up to ``fs/20``
    for fs <= 2 kHz; at ``fs/10`` about 3.3 % for fs <= 1 kHz (9.4 % at
    fs = 5 kHz, where ``|W|`` <= 0.001). Sample at least 20 times the highest
    frequency that matters for 1 % accuracy.

    Parameters
    ----------
    name : {"Wk", "Wd", "We"}
        The weighting.
    fs : float
        Sample rate (Hz), > 200 (the 100 Hz band limit must lie below the
        Nyquist frequency).

    Returns
    -------
    ndarray, shape (n_sections, 6)
        Second-order sections for :func:`scipy.signal.sosfilt` (one per stage).
    """
    fs = _sample_rate(name, fs)

    def prewarp(fc):
        return 2 * fs * math.tan(math.pi * fc / fs)

    rows = []
    for b, a in _stages(name, prewarp):
        bz, az = signal.bilinear(b, a, fs)
        rows.append(np.concatenate([bz, az]) / az[0])
    return np.array(rows)


def _signal(a, fs, name, unit):
    """Validated (signal, fs) pair; ``a`` must have at least one sample."""
    fs = _sample_rate(name, fs)
    arr = validate.real_array("a", a, unit)
    if arr.size == 0:
        raise ValueError(f"a: must have at least one sample ({unit}), got none")
    return arr, fs


def _unit(name):
    return "rad/s^2" if name == "We" else "m/s^2"


def _skip(skip, a, fs):
    """Index of the first sample kept after discarding ``skip`` seconds."""
    skip = validate.real("skip", skip, "s", ge=0)
    start = int(math.ceil(skip * fs - 1e-9))
    if start >= a.size:
        raise ValueError(f"skip = {skip!r} s: must be shorter than the record "
                         f"({a.size / fs:g} s)")
    return start


def weighted_acceleration(a, fs, name):
    """Frequency-weighted acceleration ``a_w(t)`` (ISO 2631-1 6.4).

    Parameters
    ----------
    a : array_like, 1-D
        Acceleration samples at rate ``fs`` (m/s^2; rad/s^2 for ``"We"``),
        starting from rest (zero filter state).
    fs : float
        Sample rate (Hz), > 200.
    name : {"Wk", "Wd", "We"}
        The weighting.

    Returns
    -------
    ndarray
        ``a_w`` (same unit as ``a``), one value per sample.
    """
    _params(name)
    arr, fs = _signal(a, fs, name, _unit(name))
    return signal.sosfilt(weighting_filter(name, fs), arr)


def weighted_rms(a, fs, name, *, skip=0.0):
    """Weighted r.m.s. acceleration ``a_w`` (ISO 2631-1 6.1, eq. 1).

    ``a_w = [(1/T) integral a_w(t)^2 dt]^(1/2)``, the integral a sum over
    samples divided by ``fs``.

    Parameters
    ----------
    a, fs, name
        As for :func:`weighted_acceleration`.
    skip : float, optional
        Time (s) discarded at the start, e.g. for the filter to settle; the
        0.4 Hz band limit settles in a few seconds. Default 0.

    Returns
    -------
    float
        ``a_w`` (m/s^2; rad/s^2 for ``"We"``).
    """
    aw = weighted_acceleration(a, fs, name)
    aw = aw[_skip(skip, aw, fs):]
    return float(np.sqrt(np.mean(aw * aw)))


def vdv(a, fs, name, *, skip=0.0):
    """Vibration dose value (ISO 2631-1 6.3.2, eq. 5).

    ``VDV = [integral a_w(t)^4 dt]^(1/4)``, the integral a sum over samples
    divided by ``fs``.

    Parameters
    ----------
    a, fs, name
        As for :func:`weighted_acceleration`.
    skip : float, optional
        Time (s) discarded at the start. Default 0.

    Returns
    -------
    float
        VDV (m/s^1.75; rad/s^1.75 for ``"We"``).
    """
    aw = weighted_acceleration(a, fs, name)
    aw = aw[_skip(skip, aw, fs):]
    return float(np.sum(aw ** 4) / fs) ** 0.25


def comfort_band(a_w_rms):
    """Likely comfort reactions to a weighted r.m.s. acceleration.

    ISO 2631-1 Annex C.2.3 (public transport): less than 0.315 m/s^2 not
    uncomfortable; 0.315 to 0.63 a little uncomfortable; 0.5 to 1 fairly
    uncomfortable; 0.8 to 1.6 uncomfortable; 1.25 to 2.5 very uncomfortable;
    greater than 2 extremely uncomfortable. The ranges overlap, so every
    label whose range holds ``a_w_rms`` is returned (range ends inclusive,
    except the strict "< 0.315" and "> 2"); e.g. 0.55 m/s^2 gives
    ``["a little uncomfortable", "fairly uncomfortable"]``.

    Parameters
    ----------
    a_w_rms : float
        Weighted r.m.s. (or vibration total value) acceleration (m/s^2), >= 0.

    Returns
    -------
    list of str
        The matching labels, from least to most uncomfortable (one or two).
    """
    x = validate.real("a_w_rms", a_w_rms, "m/s^2", ge=0)
    labels = []
    for label, lower, upper in COMFORT_BANDS:
        if lower is None:
            inside = x < upper
        elif upper is None:
            inside = x > lower
        else:
            inside = lower <= x <= upper
        if inside:
            labels.append(label)
    return labels


__all__ = ["COMFORT_BANDS", "WEIGHTINGS", "comfort_band", "vdv",
           "weighted_acceleration", "weighted_rms", "weighting_filter",
           "weighting_response"]
