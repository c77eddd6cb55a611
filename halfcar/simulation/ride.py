"""Ride metrics as data: weighting filters as coordinates, outputs as rows.

The ISO 2631-1 weightings are linear systems driven by an acceleration of
the body: ``w' = A w + B a``, weighted output ``c . w`` (no feedthrough;
the caller passes them in, from
:func:`halfcar.standards.iso2631.weighting_state_space`). :func:`ride_setup`
appends each filter to the car as coordinates ``p`` with ``p' = w``: unit
dampers on ``p`` (``F_p = -p'``) and a mass-matrix inverse whose ``p`` rows
are ``[B s M^-1, -A]`` (``s``: the body acceleration the filter hears, as a
row over the body coordinates) give ``p'' = A p' + B (s . q'')`` exactly, so
the integrator propagates car and filters together with the same exact maps,
and a road jump's damper impulse moves the filter by ``B (s . dq')``, the
response to the Dirac pulse of acceleration. Nothing pushes back on the car.

The outputs (:mod:`halfcar.core.ride`) are then rows of the augmented state:
the weighted accelerations, the suspension travel of each axle (extrema
located) and the dynamic tyre load while in contact; time gates count the
time a tyre carries no load.
"""

import dataclasses
from dataclasses import dataclass

import numpy as np

from halfcar.core import ride as core_ride
from halfcar.simulation.assembly import metric_observers
from halfcar.simulation.elements import N_ROAD, TYRE_CONTACT

#: The ride metrics, with their units and what they are.
RIDE_METRICS = {
    "seat_wk_rms": ("m/s^2", "Wk-weighted RMS vertical acceleration at the seat"),
    "seat_wk_vdv": ("m/s^1.75", "Wk-weighted vibration dose value at the seat"),
    "pitch_we_rms": ("rad/s^2", "We-weighted RMS pitch acceleration"),
    "travel_max_front": ("m", "largest |suspension travel| from static, front"),
    "travel_max_rear": ("m", "largest |suspension travel| from static, rear"),
    "tyre_load_rms_front": ("N", "RMS dynamic tyre load, front (4-DOF)"),
    "tyre_load_rms_rear": ("N", "RMS dynamic tyre load, rear (4-DOF)"),
    "airborne_time_front": ("s", "time the front tyre carries no load (4-DOF)"),
    "airborne_time_rear": ("s", "time the rear tyre carries no load (4-DOF)"),
}
_AXLES = ("front", "rear")


@dataclass(frozen=True)
class RideSetup:
    """What a ride metrics run adds to a car.

    Attributes
    ----------
    assembly : Assembly
        The car with the filters' coordinates appended.
    observers : (ndarray, ndarray)
        Rate and value rows, shape (3 + R, N): the flat ride's three, then
        the ride outputs.
    params : ndarray, shape (P,)
        :mod:`halfcar.core.ride` parameters.
    n_acc : int
        Length of the ride accumulator.
    columns : tuple of (str, str, int, float)
        Per metric asked: its name, how it is read (``"rms"``, ``"vdv"``,
        ``"peak"``, ``"tyre"``, ``"time"``), the output or gate index and the
        static tyre load (N, for ``"tyre"``).
    """

    assembly: object
    observers: tuple
    params: np.ndarray
    n_acc: int
    columns: tuple


def _moved(row, nq, n_new, nr):
    """A row over ``[q, q', y, y', 1]`` with ``n_new`` coordinates appended
    after the ``nq`` of the car (their entries zero)."""
    out = np.zeros(2 * (nq + n_new) + 2 * nr + 1)
    out[:nq] = row[:nq]
    out[nq + n_new:2 * nq + n_new] = row[nq:2 * nq]
    out[2 * (nq + n_new):] = row[2 * nq:]
    return out


def ride_setup(asm, vehicle, metrics, weightings, seat_position=None, skip=0.0):
    """The ride run of ``vehicle`` (assembled as ``asm``) for ``metrics``.

    Parameters
    ----------
    asm : Assembly
    vehicle : Vehicle
    metrics : sequence of str
        Names from :data:`RIDE_METRICS`.
    weightings : mapping of str to (ndarray, ndarray, ndarray)
        ``"Wk"`` (for ``seat_wk_*``) and ``"We"`` (for ``pitch_we_rms``):
        each weighting's ``(A, B, c)``, as
        :func:`halfcar.standards.iso2631.weighting_state_space` gives them.
    seat_position : float, optional
        Behind the front axle (m); default the centre of gravity (``a1``).
    skip : float
        Seconds left out at the start (s).

    Returns
    -------
    RideSetup
    """
    nq, nr = asm.minv.shape[0], N_ROAD
    l = vehicle.wheelbase
    p = vehicle.a1 if seat_position is None else seat_position
    # Body accelerations the filters hear, as rows over the coordinates.
    heard = {}
    if any(m.startswith("seat_wk") for m in metrics):
        s = np.zeros(nq)
        s[0], s[1] = 1.0 - p / l, p / l
        heard["Wk"] = s
    if "pitch_we_rms" in metrics:
        s = np.zeros(nq)
        s[0], s[1] = -1.0 / l, 1.0 / l
        heard["We"] = s
    filters = {name: weightings[name] for name in heard}
    n_new = sum(f[0].shape[0] for f in filters.values())
    nq_new = nq + n_new
    size = 2 * nq_new + 2 * nr + 1
    minv = np.zeros((nq_new, nq_new))
    minv[:nq, :nq] = asm.minv
    first = {}
    at = nq
    for name, (a, b, c) in filters.items():
        n = a.shape[0]
        minv[at:at + n, :nq] = np.outer(b, heard[name] @ asm.minv)
        minv[at:at + n, at:at + n] = -a
        first[name] = at
        at += n
    ne = asm.elem_a.shape[0]
    nb = asm.br_k.shape[1]
    elem_a = np.zeros((ne + n_new, nq_new))
    elem_a[:ne, :nq] = asm.elem_a
    elem_a[ne:, nq:] = np.eye(n_new)
    elem_b = np.zeros((ne + n_new, nr))
    elem_b[:ne] = asm.elem_b

    def grown(table, fill=0.0):
        out = np.full((ne + n_new,) + table.shape[1:], fill, dtype=table.dtype)
        out[:ne] = table
        return out

    br_c = grown(asm.br_c)
    br_c[ne:, 0] = 1.0  # F_p = -p'
    guard_rows = np.zeros((ne + n_new, nb, 2, size))
    for e in range(ne):
        for j in range(nb):
            for side in range(2):
                guard_rows[e, j, side] = _moved(asm.br_guard_row[e, j, side], nq, n_new, nr)
    offset = np.zeros((nq_new, nr))
    offset[:nq] = asm.offset
    n_branch = grown(asm.n_branch)
    n_branch[ne:] = 1
    augmented = dataclasses.replace(
        asm, minv=minv, elem_a=elem_a, elem_b=elem_b, n_branch=n_branch,
        br_k=grown(asm.br_k), br_c=br_c, br_f0=grown(asm.br_f0), br_imp=grown(asm.br_imp),
        br_has_guard=grown(asm.br_has_guard, False), br_guard_row=guard_rows,
        obs_row=np.array([_moved(r, nq, n_new, nr) for r in asm.obs_row]),
        obs_value_row=np.array([_moved(r, nq, n_new, nr) for r in asm.obs_value_row]),
        offset=offset, element_names=asm.element_names + ("filter",) * n_new,
        branch_names=asm.branch_names + (("linear",),) * n_new,
        element_kinds=asm.element_kinds + ("filter",) * n_new,
        nominal_branch=grown(asm.nominal_branch))
    rate3, value3 = metric_observers(asm)
    rates = [_moved(r, nq, n_new, nr) for r in rate3]
    values = [_moved(r, nq, n_new, nr) for r in value3]
    outputs = []   # (powers integrated: 0, 2 or 4; gate element, gate branch, wants peak)
    gates = []     # (element, branch)
    columns = []

    def output(rate, value, gate=(-1, -1), peak=False, powers=2):
        rates.append(rate)
        values.append(value)
        outputs.append((float(powers), gate[0], gate[1], 1.0 if peak else 0.0))
        return len(outputs) - 1

    def state_row(block_start, weights, derivative):
        row = np.zeros(size)
        start = nq_new if derivative else 0
        row[start + block_start:start + block_start + weights.size] = weights
        return row

    weighted = {}
    for name, (a, b, c) in filters.items():
        weighted[name] = output(np.zeros(size), state_row(first[name], c, True),
                                powers=4 if name == "Wk" and "seat_wk_vdv" in metrics else 2)

    def coordinate_rows(e):
        """Rows of element ``e``'s relative coordinate and of its rate."""
        value = np.zeros(size)
        rate = np.zeros(size)
        value[:nq] = asm.elem_a[e]
        value[2 * nq_new:2 * nq_new + nr] = asm.elem_b[e]
        rate[nq_new:nq_new + nq] = asm.elem_a[e]
        rate[2 * nq_new + nr:2 * nq_new + 2 * nr] = asm.elem_b[e]
        return value, rate

    tyre_outputs = {}
    for name in metrics:
        if name not in RIDE_METRICS:
            raise ValueError(f"metrics: unknown ride metric {name!r}; allowed: "
                             f"{', '.join(RIDE_METRICS)}")
        if name == "seat_wk_rms":
            columns.append((name, "rms", weighted["Wk"], 0.0))
        elif name == "seat_wk_vdv":
            columns.append((name, "vdv", weighted["Wk"], 0.0))
        elif name == "pitch_we_rms":
            columns.append((name, "rms", weighted["We"], 0.0))
        elif name.startswith("travel_max_"):
            e = int(asm.dampers[_AXLES.index(name.rsplit("_", 1)[1])])
            value, rate = coordinate_rows(e)
            columns.append((name, "peak", output(rate, value, peak=True, powers=0), 0.0))
        else:
            axle = _AXLES.index(name.rsplit("_", 1)[1])
            if not asm.has_wheels:
                raise ValueError(f"metrics: {name} needs the car with wheels (4-DOF)")
            e = int(asm.tyres[axle])
            if axle not in tyre_outputs:
                value, rate = coordinate_rows(e)
                kt, ct = asm.br_k[e, TYRE_CONTACT], asm.br_c[e, TYRE_CONTACT]
                # Relative to static, in contact: -(kt e + ct e'); without load: -P.
                gates.append((e, TYRE_CONTACT))
                tyre_outputs[axle] = (output(np.zeros(size), -(kt * value + ct * rate),
                                             gate=(e, TYRE_CONTACT)), len(gates) - 1)
            out_index, gate_index = tyre_outputs[axle]
            if name.startswith("tyre_load"):
                columns.append((name, "tyre", out_index, float(asm.tyre_loads[axle])))
            else:
                columns.append((name, "time", gate_index, 0.0))
    params = [len(outputs), float(skip), len(gates)]
    for powers, ge, gb, peak in outputs:
        params += [powers, ge, gb, peak]
    for e, b in gates:
        params += [e, b]
    n_acc = core_ride.ACC_FIELDS * len(outputs) + len(gates)
    return RideSetup(augmented, (np.array(rates), np.array(values)), np.array(params, float),
                     n_acc, tuple(columns))


def ride_values(setup, acc, duration, skip, loads=None):
    """The ride metrics of finished runs from their accumulators.

    Parameters
    ----------
    setup : RideSetup
    acc : ndarray, shape (..., n_acc)
    duration, skip : float
        s: the metrics are over ``[skip, duration]``.
    loads : ndarray, shape (..., len(setup.columns)), optional
        Static tyre loads (N) per column where they differ between runs
        (default those of ``setup``).

    Returns
    -------
    ndarray, shape (..., len(setup.columns))
    """
    span = duration - skip
    n_out = int(setup.params[0])
    f = core_ride.ACC_FIELDS
    cols = []
    for c, (name, how, index, load) in enumerate(setup.columns):
        if loads is not None:
            load = loads[..., c]
        if how == "rms":
            cols.append(np.sqrt(np.maximum(acc[..., f * index + core_ride.SQUARE], 0.0) / span))
        elif how == "vdv":
            cols.append(np.maximum(acc[..., f * index + core_ride.FOURTH], 0.0) ** 0.25)
        elif how == "peak":
            cols.append(acc[..., f * index + core_ride.PEAK])
        elif how == "time":
            cols.append(acc[..., f * n_out + index])
        else:  # tyre: in contact from the integral, without load -P throughout
            free = acc[..., f * n_out + _tyre_gate(setup, index)]
            sq = acc[..., f * index + core_ride.SQUARE] + load * load * free
            cols.append(np.sqrt(np.maximum(sq, 0.0) / span))
    return np.stack(cols, axis=-1) if cols else np.zeros(acc.shape[:-1] + (0,))


def _tyre_gate(setup, output):
    """The time gate that goes with a tyre-load output."""
    n_out = int(setup.params[0])
    base = 3 + core_ride.OUTPUT_FIELDS * output
    element = setup.params[base + 1]
    gate_base = 3 + core_ride.OUTPUT_FIELDS * n_out
    for g in range(int(setup.params[2])):
        if setup.params[gate_base + core_ride.GATE_FIELDS * g] == element:
            return g
    raise AssertionError("a tyre-load output without its gate")
