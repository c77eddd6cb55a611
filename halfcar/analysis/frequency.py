"""Frequency response of the linear(ised) car to a road of one wavelength.

The road ``h(s) = Y exp(i 2 pi s / lambda)`` reaches the front at ``t`` and the
rear ``tau = l / v`` later, so the input is ``y = Y [1, exp(-i w tau)]
exp(i w t)``: the wheelbase filter. Each switching element is replaced by a
linear one (dampers: ``damping="extension"`` coefficient or the ``"mean"`` of
extension and compression; tyres in contact; bump stops free).
"""

import numpy as np

from halfcar.base import validate
from halfcar.simulation.assembly import assemble


def _linear_tables(asm, damping):
    every = np.arange(asm.n_elements)
    k = asm.br_k[every, asm.nominal_branch]
    c = asm.br_c[every, asm.nominal_branch].copy()
    if damping == "mean":
        for e in asm.dampers:
            c[e] = 0.5 * (asm.br_c[e, 0] + asm.br_c[e, asm.n_branch[e] - 1])
    return k, c


def frequency_response(vehicle: "Vehicle", frequency, speed: float,
                       seat_position: float | None = None,
                       damping: str = "extension") -> dict:
    """Transmissibility of road height to body motion.

    Parameters
    ----------
    vehicle : Vehicle
    frequency : array_like, shape (F,)
        Excitation frequencies (Hz), > 0.
    speed : float
        Forward speed (m/s), > 0 (sets the wheelbase delay).
    seat_position : float, optional
        Distance behind the front axle (m) for the seat acceleration
        (default: the centre of gravity).
    damping : {"extension", "mean"}
        How a bilinear damper is linearised.

    Returns
    -------
    dict of str to ndarray, shape (F,), complex
        ``front``, ``rear``, ``bounce`` (m per m of road), ``pitch`` (rad per
        m), ``seat_acceleration`` (m/s^2 per m), and with wheels ``wheel_front``,
        ``wheel_rear``.
    """
    f = validate.real_array("frequency", np.atleast_1d(frequency), "Hz")
    if np.any(f <= 0.0):
        raise ValueError("frequency: must be > 0 (Hz)")
    speed = validate.real("speed", speed, "m/s", gt=0.0)
    if damping not in ("extension", "mean"):
        raise ValueError(f"damping = {damping!r}: allowed 'extension', 'mean'")
    asm = assemble(vehicle)
    k, c = _linear_tables(asm, damping)
    a, b = asm.elem_a, asm.elem_b
    K = (a.T * k) @ a
    C = (a.T * c) @ a
    Ky = (a.T * k) @ b
    Cy = (a.T * c) @ b
    M = np.linalg.inv(asm.minv)
    l = vehicle.wheelbase
    p = vehicle.a1 if seat_position is None else validate.real("seat_position", seat_position, "m")
    out = {key: np.empty(f.size, dtype=complex) for key in
           ("front", "rear", "bounce", "pitch", "seat_acceleration")}
    if asm.has_wheels:
        out["wheel_front"] = np.empty(f.size, dtype=complex)
        out["wheel_rear"] = np.empty(f.size, dtype=complex)
    for i, fi in enumerate(f):
        w = 2 * np.pi * fi
        y = np.array([1.0, np.exp(-1j * w * l / speed)])
        # (-w^2 M + i w C + K) q = -(K_y + i w C_y) y
        q = np.linalg.solve(-w * w * M + 1j * w * C + K, -(Ky + 1j * w * Cy) @ y)
        out["front"][i], out["rear"][i] = q[0], q[1]
        out["bounce"][i] = (vehicle.a2 * q[0] + vehicle.a1 * q[1]) / l
        out["pitch"][i] = (q[1] - q[0]) / l
        out["seat_acceleration"][i] = -w * w * (q[0] + p / l * (q[1] - q[0]))
        if asm.has_wheels:
            out["wheel_front"][i], out["wheel_rear"][i] = q[2], q[3]
    return out
