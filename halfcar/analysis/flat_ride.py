"""Flat-ride metrics of a run, on the exact solution.

Pitch is normalised by ``h / l`` (``h`` the road's reference height, ``l``
the wheelbase): dimensionless. Every metric is a property of the exact
motion, computed by the kernel in a run of its own with no output grid
(:mod:`halfcar.core.metrics`), so none depends on the output step ``dt``:
peaks are located extrema, the rear heave at the front's third peak is the
exact state there, window RMS values are exact integrals.

Peaks. The paper's peaks are the overshoots of a step response about its
final level (``1 + V``, ``1 - V``, ``1 + V^2`` times ``h``). So a peak is the
extreme of a *lobe* of the heave about the road's final height: lobes
alternate above and below that level; the lobe the heave starts in (at its
axle's input) is not a peak; within a lobe the peak is the crest above the
level or the trough below it, the furthest out. An extremum that does not
cross the level is no peak: with wheels, the wheel-hop ripples on the body
and the impact wiggle before the body first reaches the level (3.5 % of
``h`` for a sedan with 40 kg wheels on 200 kN/m tyres, up to a third of
``h`` across 300 random cars with wheels). A rule measured from the last
peak (a prominence) cannot tell those from real peaks, whose swings go
down to 5 % of ``h`` on the same cars; the level rule agreed with the peaks
of the low-passed motion on all 600 axles. The same rule runs in
:func:`flat_ride_metrics` and in sweeps. ``peak_band`` (a fraction of
``h``, default :data:`PEAK_BAND` = 0) adds a hysteresis: an extremum counts
only that far beyond the level (for rough roads whose ripples straddle it).

A metric that cannot exist (no third peak before the end, a window past the
end, a road of zero height) is NaN, and :attr:`FlatRideMetrics.reasons`
says why.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from halfcar.base import validate
from halfcar.core import metrics as kernel

#: Default length of the residual-pitch window after the front's third peak (s).
RESIDUAL_WINDOW = 2.0
#: Default length of the event-pitch window after the rear input (s).
EVENT_WINDOW = 2.0
#: Default hysteresis of the peak count, as a fraction of ``h``.
PEAK_BAND = 0.0

#: The metrics, in the order of :class:`FlatRideMetrics`.
NAMES = ("third_peak_time", "rear_third_peak_time", "sync_height_error",
         "sync_time_error", "residual_pitch_rms", "event_pitch_rms", "event_pitch_peak",
         "switches")


@dataclass(frozen=True)
class FlatRideMetrics:
    """The flat-ride figures of one run (NaN where undefined).

    Attributes
    ----------
    third_peak_time : float
        Front third peak ``t3f`` (s).
    rear_third_peak_time : float
        Rear third peak ``t3r`` (s, absolute; ``tau`` after the rear input).
    sync_height_error : float
        ``|x1 - x2| / h`` at ``t3f``, from the exact state there (-).
    sync_time_error : float
        ``t3f - t3r`` (s): the paper's ``t_p1 - (tau + t_p2)``.
    residual_pitch_rms : float
        RMS of ``pitch / (h / l)`` over ``[t3f, t3f + residual_window]`` (-).
    event_pitch_rms, event_pitch_peak : float
        RMS and peak ``|pitch| / (h / l)`` over ``[tau, tau + event_window]``
        after the rear input (-).
    switches : int
        Number of switching events of the run (dampers, tyres, bump stops).
    reasons : dict of str to str
        Why each NaN metric is undefined (empty when all are defined).
    """

    third_peak_time: float
    rear_third_peak_time: float
    sync_height_error: float
    sync_time_error: float
    residual_pitch_rms: float
    event_pitch_rms: float
    event_pitch_peak: float
    switches: int
    reasons: dict = field(default_factory=dict)

    def as_dict(self):
        """The metrics (numbers only), by name."""
        return {name: getattr(self, name) for name in NAMES}

    def reason(self, name):
        """Why metric ``name`` is NaN ("" if it is defined)."""
        if name not in NAMES:
            raise ValueError(f"metric = {name!r}: allowed {', '.join(NAMES)}")
        return self.reasons.get(name, "")


def _reasons(flags, acc, params, band_fraction, height):
    """Per NaN metric, why (from the kernel's flags)."""
    t_end = acc[kernel.T_END]
    rule = (f", band {band_fraction * 100:g} % of h" if band_fraction > 0 else "")
    out = {}

    def add(names, text):
        for name in names:
            out.setdefault(name, text)

    if height == 0.0:
        add(("sync_height_error", "residual_pitch_rms", "event_pitch_rms",
             "event_pitch_peak"), "the road has no height to normalise by (its "
            "reference height is 0 m)")
    if flags & kernel.REAR_INPUT_PAST_END:
        text = (f"the rear input (t = {params[kernel.REAR_INPUT]:.4g} s) comes after "
                f"the end of the run ({t_end:g} s)")
        add(("rear_third_peak_time", "sync_time_error", "event_pitch_rms",
             "event_pitch_peak"), text)
    if flags & kernel.NO_FRONT_THIRD_PEAK:
        n = int(acc[kernel.N_FRONT])
        add(("third_peak_time", "sync_height_error", "sync_time_error",
             "residual_pitch_rms"),
            f"no third peak of the front heave before {t_end:g} s ({n} peak"
            f"{'' if n == 1 else 's'} about the final level after the front input{rule})")
    if flags & kernel.NO_REAR_THIRD_PEAK:
        n = int(acc[kernel.N_REAR])
        add(("rear_third_peak_time", "sync_time_error"),
            f"no third peak of the rear heave before {t_end:g} s ({n} peak"
            f"{'' if n == 1 else 's'} about the final level after the rear input{rule})")
    if flags & kernel.RESIDUAL_PAST_END:
        t3f = acc[kernel.T3F]
        add(("residual_pitch_rms",),
            f"the residual window [{t3f:.4g}, {t3f + params[kernel.RESIDUAL_LENGTH]:.4g}] s "
            f"ends after the run ({t_end:g} s)")
    if flags & kernel.EVENT_PAST_END:
        add(("event_pitch_rms", "event_pitch_peak"),
            f"the event window [{params[kernel.EVENT_START]:.4g}, "
            f"{params[kernel.EVENT_STOP]:.4g}] s ends after the run ({t_end:g} s)")
    return out


def flat_ride_metrics(result: "SimulationResult", residual_window: float = RESIDUAL_WINDOW,
                      event_window: float = EVENT_WINDOW,
                      peak_band: float = PEAK_BAND) -> "FlatRideMetrics":
    """The flat-ride metrics of a :class:`~halfcar.SimulationResult`.

    Computed by the kernel on the exact motion of the result's car, road and
    speed (module docstring): the same at any output step, and the same as a
    sweep's.

    Parameters
    ----------
    result : SimulationResult
    residual_window : float, optional
        Length ``T`` (s) of the residual-pitch window after ``t3f``, > 0.
    event_window : float, optional
        Length (s) of the event-pitch window after the rear input, > 0.
    peak_band : float, optional
        Hysteresis of the peak count as a fraction of ``h`` (-), >= 0
        (module docstring).
    """
    from halfcar.simulation.simulator import run_metrics

    residual_window = validate.real("residual_window", residual_window, "s", gt=0.0)
    event_window = validate.real("event_window", event_window, "s", gt=0.0)
    peak_band = validate.real("peak_band", peak_band, "(fraction of h)", ge=0.0)
    h = result.road.reference_height
    params, acc = run_metrics(result.vehicle, result.road, result.speed, result.duration,
                              residual_window, event_window, peak_band * h)
    finished = np.zeros(kernel.N_FINISHED)
    # A road of zero height leaves the normalised metrics NaN (0 / 0).
    flags = kernel.finish(acc, params, h if h > 0.0 else math.nan, finished)
    values = [float(v) for v in finished]
    t3r = float(acc[kernel.T3R]) if acc[kernel.N_REAR] >= 3 else math.nan
    return FlatRideMetrics(
        third_peak_time=values[kernel.THIRD_PEAK],
        rear_third_peak_time=t3r,
        sync_height_error=values[kernel.SYNC_HEIGHT],
        sync_time_error=values[kernel.SYNC_TIME],
        residual_pitch_rms=values[kernel.RESIDUAL_RMS],
        event_pitch_rms=values[kernel.EVENT_RMS],
        event_pitch_peak=values[kernel.EVENT_PEAK],
        switches=len(result.events),
        reasons=_reasons(flags, acc, params, peak_band, h),
    )
