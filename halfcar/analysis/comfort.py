"""Ride comfort of a run (ISO 2631-1): weighted RMS, VDV and comfort band.

Vertical acceleration at a seat position along the wheelbase is weighted by
Wk, pitch acceleration by We (:mod:`halfcar.iso2631`); the result's output
step sets the sample rate (it must be above 200 Hz).
"""

from dataclasses import asdict, dataclass

from halfcar.base import validate
from halfcar.standards.iso2631 import comfort_band, vdv, weighted_rms


@dataclass(frozen=True)
class Comfort:
    """ISO 2631-1 figures of one run.

    Attributes
    ----------
    seat_position : float
        Behind the front axle (m).
    vertical_rms : float
        Wk-weighted RMS vertical acceleration at the seat (m/s^2).
    vertical_vdv : float
        Wk-weighted vibration dose value (m/s^1.75).
    pitch_rms : float
        We-weighted RMS pitch acceleration (rad/s^2).
    band : str
        ISO 2631-1 Annex C reaction(s) to ``vertical_rms`` (bands overlap).
    """

    seat_position: float
    vertical_rms: float
    vertical_vdv: float
    pitch_rms: float
    band: str

    def as_dict(self):
        return asdict(self)


def comfort(result: "SimulationResult", seat_position: float | None = None,
            skip: float = 0.0) -> "Comfort":
    """ISO 2631-1 comfort of a :class:`~halfcar.SimulationResult`.

    Parameters
    ----------
    seat_position : float, optional
        Distance behind the front axle (m); default the centre of gravity.
    skip : float, optional
        Seconds left out at the start (filter settling), s.
    """
    v = result.vehicle
    l = v.wheelbase
    p = v.a1 if seat_position is None else validate.real("seat_position", seat_position, "m",
                                                      ge=-l, le=2.0 * l)
    fs = 1.0 / result.dt
    seat = result.front_acceleration + p / v.wheelbase * (
        result.rear_acceleration - result.front_acceleration)
    rms = float(weighted_rms(seat, fs, "Wk", skip=skip))
    return Comfort(seat_position=p, vertical_rms=rms,
                   vertical_vdv=float(vdv(seat, fs, "Wk", skip=skip)),
                   pitch_rms=float(weighted_rms(result.pitch_acceleration, fs, "We", skip=skip)),
                   band=" / ".join(comfort_band(rms)))
