"""ISO 8608 random road profiles: generation, PSD estimate and classification.

ISO 8608 describes road roughness by the one-sided displacement power
spectral density (PSD) in spatial frequency ``n`` (cycles/m)::

    Gd(n) = Gd(n0) (n / n0)^(-w),    n0 = 0.1 cycles/m,  w = 2,

with classes A..H whose geometric-mean ``Gd(n0)`` grows by a factor 4 per
class (:data:`CLASSES`). A class spans a factor 2 either side of its mean:
class ``k`` holds ``Gd(n0)`` in ``[mean / 2, 2 mean)`` (A has no lower limit,
H no upper one).

Profiles are built by the sum of harmonics at the frequencies ``k / length``
with seeded random phases, and returned as a :class:`halfcar.Profile`.
"""

import math

import numpy as np
from scipy import signal

from halfcar.base import validate
from halfcar.model.road import Profile

N0 = 0.1
"""Reference spatial frequency ``n0`` (cycles/m)."""

BAND = (0.011, 2.83)
"""The standard's spatial-frequency band (cycles/m)."""

CLASSES = {
    "A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6,
    "E": 4096e-6, "F": 16384e-6, "G": 65536e-6, "H": 262144e-6,
}
"""Geometric-mean ``Gd(n0)`` (m^3) of each ISO 8608 class."""

_CHUNK = 1 << 20  # basis entries per block (16 MiB of complex128)


def _road_class(road_class):
    if not isinstance(road_class, str) or road_class.upper() not in CLASSES:
        raise ValueError(f"road_class = {road_class!r}: must be one of "
                         + ", ".join(CLASSES))
    return road_class.upper()


def _band(band, nyquist=None):
    try:
        lo, hi = band
    except (TypeError, ValueError):
        raise ValueError(f"band = {band!r}: must be a pair (lo, hi) of spatial "
                         "frequencies (cycles/m)") from None
    lo = validate.real("band[0]", lo, "cycles/m", gt=0.0)
    hi = validate.real("band[1]", hi, "cycles/m", gt=lo,
                    lt=nyquist if nyquist is not None else None)
    return lo, hi


def class_psd(road_class, n, waviness=2.0):
    """ISO 8608 displacement PSD of a class's geometric mean.

    Parameters
    ----------
    road_class : str
        ``"A"`` .. ``"H"`` (case-insensitive).
    n : array_like
        Spatial frequency (cycles/m), > 0, any shape.
    waviness : float, optional
        Exponent ``w`` (dimensionless), > 0; the standard's is 2.

    Returns
    -------
    ndarray or float
        ``Gd(n) = Gd(n0) (n / n0)^(-w)`` (m^3), shaped like ``n``.
    """
    gd0 = CLASSES[_road_class(road_class)]
    w = validate.real("waviness", waviness, "", gt=0.0)
    n = np.asarray(n, dtype=float)
    if not np.all(np.isfinite(n) & (n > 0.0)):
        raise ValueError("n: spatial frequencies must be finite and > 0 (cycles/m)")
    g = gd0 * (n / N0) ** (-w)
    return float(g) if g.ndim == 0 else g


def _power(gd0, w, a, b):
    """Integral of ``gd0 (n / n0)^(-w)`` over ``a <= n <= b`` (m^2), vectorised."""
    if w == 1.0:
        return gd0 * N0 * np.log(b / a)
    return gd0 * N0 ** w * (b ** (1.0 - w) - a ** (1.0 - w)) / (1.0 - w)


def band_rms(road_class, band=BAND, waviness=2.0):
    """RMS height (m) of a class-mean road restricted to ``band`` (cycles/m).

    ``sqrt(integral of Gd(n) dn over the band)``: the RMS of an infinitely
    long :func:`random_profile` (a finite one omits ``n < 1 / (2 length)``).
    """
    gd0 = CLASSES[_road_class(road_class)]
    w = validate.real("waviness", waviness, "", gt=0.0)
    lo, hi = _band(band)
    return math.sqrt(_power(gd0, w, lo, hi))


def random_profile(road_class, length, seed, spacing=0.05, band=BAND,
                   waviness=2.0, start=0.0, method="harmonics"):
    """A random road of ISO 8608 class ``road_class``, reproducible from ``seed``.

    Sum of harmonics ``h(s) = sum_k A_k cos(2 pi n_k s + phi_k)`` at the
    frequencies ``n_k = k dn`` with ``dn = 1 / length`` that fall in ``band``.
    Harmonic ``k`` carries the power of its frequency bin
    ``[n_k - dn/2, n_k + dn/2]`` clipped to the band,
    ``A_k^2 / 2 = integral of Gd(n) dn`` (``~ Gd(n_k) dn``); a bin that
    the clipping leaves empty holds no harmonic. The mean square of the road
    over its length (one period) is these integrals summed: exactly the band
    integral of ``Gd`` (:func:`band_rms` squared) when
    ``1 / (2 length) <= band[0]``; frequencies below ``1 / (2 length)``
    cannot be represented and are omitted. Cost ``O(points x harmonics)``
    (about 0.2 s for 1 km at the defaults, growing as ``length^2``). The
    phases ``phi_k`` are uniform on ``[0, 2 pi)``, drawn in order of
    increasing ``k`` from ``numpy.random.Generator(PCG64(seed))``.

    Parameters
    ----------
    road_class : str
        ``"A"`` .. ``"H"`` (case-insensitive); the road has the class's
        geometric-mean ``Gd(n0)``.
    length : float
        Length of road (m), > 0; also the period of the profile.
    seed : int
        Seed (>= 0): the same seed and arguments give the same profile.
    spacing : float, optional
        Distance between points (m), > 0 and <= ``length``. Points lie at
        ``start + j spacing`` for ``0 <= j spacing <= length``.
    band : (float, float), optional
        Spatial-frequency band ``(lo, hi)`` (cycles/m) of the content,
        ``0 < lo < hi < 1 / (2 spacing)``; default the standard's 0.011..2.83.
    waviness : float, optional
        PSD exponent ``w`` (dimensionless), > 0.
    start : float, optional
        Distance of the first point (m); the shape does not depend on it.
    method : {"harmonics"}, optional
        Generation method; only the sum of harmonics.

    Returns
    -------
    Profile
        Heights (m) as generated: zero mean over the period, but the first
        height is generally not zero. :func:`halfcar.simulate` starts the car
        at rest in equilibrium on the road's first height, so no ramp-in is
        needed.

    Raises
    ------
    ValueError
        On an unknown class or method, or a parameter out of range (the
        message names it, its value, unit and allowed range).
    """
    gd0 = CLASSES[_road_class(road_class)]
    length = validate.real("length", length, "m", gt=0.0)
    seed = validate.integer("seed", seed, ge=0)
    spacing = validate.real("spacing", spacing, "m", gt=0.0, le=length)
    lo, hi = _band(band, nyquist=0.5 / spacing)
    w = validate.real("waviness", waviness, "", gt=0.0)
    start = validate.real("start", start, "m")
    if method != "harmonics":
        raise ValueError(f"method = {method!r}: must be 'harmonics'")

    dn = 1.0 / length
    k = np.arange(max(1, math.ceil(lo / dn - 0.5)), math.floor(hi / dn + 0.5) + 1)
    edges_lo = np.maximum((k - 0.5) * dn, lo)
    edges_hi = np.minimum((k + 0.5) * dn, hi)
    keep = edges_hi > edges_lo
    k, edges_lo, edges_hi = k[keep], edges_lo[keep], edges_hi[keep]
    if k.size == 0:
        raise ValueError(f"length = {length!r} m: too short for band "
                         f"({lo:g}, {hi:g}) cycles/m; needs length >= "
                         f"{0.5 / hi:g} m")
    amplitude = np.sqrt(2.0 * _power(gd0, w, edges_lo, edges_hi))
    phase = np.random.Generator(np.random.PCG64(seed)).uniform(
        0.0, 2.0 * math.pi, k.size)

    s = spacing * np.arange(math.floor(length / spacing * (1.0 + 1e-12)) + 1)
    omega = 2.0 * math.pi * k * dn
    # Blocks of rows: h(s_i + x) = Re(sum_k [A_k e^(i(w_k s_i + phi_k))] e^(i w_k x)),
    # one complex basis e^(i w_k x) for all blocks, memory bounded by _CHUNK.
    rows = max(1, min(s.size, _CHUNK // k.size))
    basis = np.exp(1j * np.outer(s[:rows], omega))
    height = np.empty_like(s)
    for i in range(0, s.size, rows):
        coef = amplitude * np.exp(1j * (omega * s[i] + phase))
        m = min(rows, s.size - i)
        height[i:i + m] = (basis[:m] @ coef).real
    return Profile(start + s, height)


def profile_psd(profile, segment=None):
    """One-sided displacement PSD of a uniformly sampled profile (Welch).

    Parameters
    ----------
    profile : Profile
        Points at one uniform spacing ``ds`` (m), no jumps.
    segment : float, optional
        Welch segment length (m), between 16 spacings and the profile
        length; default an eighth of the profile (at least 16 points).
        The frequency resolution is ``1 / segment`` (cycles/m).

    Returns
    -------
    n : ndarray
        Spatial frequencies (cycles/m), from ``1 / segment`` to the Nyquist
        ``1 / (2 ds)``.
    G : ndarray
        PSD (m^3, i.e. m^2 per cycle/m), Hann windows with 50 % overlap,
        mean removed per segment.
    """
    validate.instance("profile", profile, Profile)
    s, h = profile.distance, profile.height
    steps = np.diff(s)
    if s.size < 16 or not np.allclose(steps, steps[0], rtol=1e-9, atol=0.0) \
            or steps[0] <= 0.0:
        raise ValueError("profile: needs at least 16 points at one uniform "
                         "spacing > 0 (m)")
    ds = float(np.mean(steps))
    if segment is None:
        nperseg = max(16, s.size // 8)
    else:
        segment = validate.real("segment", segment, "m", ge=16 * ds,
                             le=s.size * ds)
        nperseg = min(s.size, int(round(segment / ds)))
    n, g = signal.welch(h, fs=1.0 / ds, window="hann", nperseg=nperseg,
                        detrend="constant", scaling="density")
    return n[1:], g[1:]


def fit_psd(n, g, band=BAND):
    """Fit ``log G = log Gd(n0) - w log(n / n0)`` over ``band`` (least squares).

    Parameters
    ----------
    n, g : array_like
        Spatial frequencies (cycles/m) and PSD (m^3), as from
        :func:`profile_psd`; bins outside ``band`` or with ``G <= 0`` are
        ignored.
    band : (float, float), optional
        Fitting band (cycles/m).

    Returns
    -------
    gd0 : float
        Fitted ``Gd(n0)`` (m^3).
    waviness : float
        Fitted ``w`` (dimensionless).
    """
    lo, hi = _band(band)
    n = np.asarray(n, dtype=float)
    g = np.asarray(g, dtype=float)
    use = (n >= lo) & (n <= hi) & (g > 0.0)
    if np.count_nonzero(use) < 2:
        raise ValueError(f"band = ({lo:g}, {hi:g}) cycles/m: fewer than two "
                         "PSD bins in it to fit")
    slope, intercept = np.polyfit(np.log10(n[use] / N0), np.log10(g[use]), 1)
    return float(10.0 ** intercept), float(-slope)


def classify(profile, band=BAND, segment=None):
    """The ISO 8608 class (``"A"`` .. ``"H"``) of a sampled profile.

    Estimates the PSD (:func:`profile_psd`), fits ``Gd(n0)`` and ``w``
    (:func:`fit_psd`) over ``band`` (cycles/m) and returns the class whose
    range ``[mean / 2, 2 mean)`` holds the fitted ``Gd(n0)`` (m^3).
    ``segment`` (m) is passed to :func:`profile_psd`.
    """
    n, g = profile_psd(profile, segment)
    gd0, _ = fit_psd(n, g, band)
    names = list(CLASSES)
    upper = [2.0 * CLASSES[c] for c in names[:-1]]
    return names[int(np.searchsorted(upper, gd0, side="right"))]
