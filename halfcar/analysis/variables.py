"""Design variables named by the dotted keys of scenario files.

``"vehicle.rear.stiffness_ratio"``, ``"vehicle.front.damper.damping_ratio"``,
``"run.speed_kmh"`` ... mean what they mean in a scenario file
(scenarios/README.md), applied to a base :class:`~halfcar.Vehicle`:
:func:`apply` builds the car of one design from the base and a mapping of
keys to numbers. The rules, in the order they are applied:

1. body: ``vehicle.mass``, ``vehicle.a1``, ``vehicle.a2`` (the pitch
   parameter given, else the dynamic index, is kept), then one of
   ``vehicle.dynamic_index``, ``vehicle.pitch_radius``, ``vehicle.pitch_inertia``;
2. springs, front first: ``stiffness`` (N/m) or ``frequency`` (Hz, on the
   new corner mass); the rear also ``stiffness_ratio`` (``k2/k1`` on the
   new front stiffness);
3. dampers: ``damper.extension``, ``damper.compression`` (N s/m),
   ``damper.damping_ratio`` (the compression/extension ratio kept),
   ``damper.compression_ratio``. A suspension whose stiffness or corner mass
   changed and whose damper coefficients are not variables keeps its damping
   ratio (``keep_damping_ratio``, as the sweeps do);
4. wheels: ``wheel.mass``, ``wheel.tyre_stiffness``, ``wheel.tyre_damping``
   (the car must have wheels).

``run.speed_kmh`` (km/h) and ``run.speed`` (m/s) set the design's speed
(:func:`speed_of`).
"""

import dataclasses
import math

from halfcar.base import validate
from halfcar.model.damper import Damper
from halfcar.model.suspension import critical_damping

_AXLE_KEYS = ("stiffness", "frequency", "stiffness_ratio", "damper.extension",
              "damper.compression", "damper.damping_ratio", "damper.compression_ratio",
              "wheel.mass", "wheel.tyre_stiffness", "wheel.tyre_damping")
_BODY_KEYS = ("mass", "a1", "a2", "dynamic_index", "pitch_radius", "pitch_inertia")
#: Every key a design variable may have, with its unit.
UNITS = {
    **{f"vehicle.{k}": u for k, u in zip(_BODY_KEYS, ("kg", "m", "m", "-", "m", "kg m^2"))},
    **{f"vehicle.{axle}.{k}": u for axle in ("front", "rear")
       for k, u in zip(_AXLE_KEYS, ("N/m", "Hz", "-", "N s/m", "N s/m", "-", "-", "kg",
                                    "N/m", "N s/m"))
       if not (axle == "front" and k == "stiffness_ratio")},
    "run.speed_kmh": "km/h",
    "run.speed": "m/s",
}
KEYS = tuple(UNITS)


def check_keys(keys):
    """Refuse unknown keys and combinations a scenario file refuses too
    (``ValueError`` naming the key and what is allowed)."""
    keys = list(keys)
    for key in keys:
        if key not in UNITS:
            raise ValueError(f"variables: unknown key {key!r}; allowed: {', '.join(KEYS)}")
    groups = [("run.speed_kmh", "run.speed"),
              ("vehicle.dynamic_index", "vehicle.pitch_radius", "vehicle.pitch_inertia")]
    for axle in ("front", "rear"):
        groups.append(tuple(f"vehicle.{axle}.{k}" for k in ("stiffness", "frequency",
                                                            "stiffness_ratio")))
        groups.append((f"vehicle.{axle}.damper.damping_ratio",
                       f"vehicle.{axle}.damper.extension"))
    for group in groups:
        given = [k for k in group if k in keys]
        if len(given) > 1:
            raise ValueError(f"variables: give at most one of {', '.join(given)}")


def speed_of(assignment, default):
    """The design's speed (m/s): ``run.speed`` or ``run.speed_kmh / 3.6``,
    else ``default``."""
    if "run.speed" in assignment:
        return float(assignment["run.speed"])
    if "run.speed_kmh" in assignment:
        return float(assignment["run.speed_kmh"]) / 3.6
    return float(default)


def apply(vehicle, assignment, keep_damping_ratio=True):
    """The car of one design: ``vehicle`` with the keys of ``assignment`` set.

    Parameters
    ----------
    vehicle : Vehicle
        The base car.
    assignment : mapping of str to float
        Dotted keys (:data:`KEYS`) to values in the units of :data:`UNITS`.
    keep_damping_ratio : bool
        Keep a suspension's damping ratio when its stiffness or corner mass
        changes and its damper is not a variable.

    Returns
    -------
    Vehicle

    Raises
    ------
    ValueError
        A value the car refuses (named by the model's own validation).
    """
    get = assignment.get
    body = {k: float(get(f"vehicle.{k}")) for k in ("mass", "a1", "a2")
            if f"vehicle.{k}" in assignment}
    pitch = {k: float(get(f"vehicle.{k}")) for k in ("dynamic_index", "pitch_radius",
                                                     "pitch_inertia")
             if f"vehicle.{k}" in assignment}
    v = vehicle.replace(**body, **pitch) if body or pitch else vehicle
    masses = {"front": v.front_mass, "rear": v.rear_mass}
    old_masses = {"front": vehicle.front_mass, "rear": vehicle.rear_mass}
    suspensions = {}
    for axle in ("front", "rear"):
        susp = getattr(v, axle)
        key = f"vehicle.{axle}."
        zeta = susp.damping_ratio(old_masses[axle])
        k = susp.stiffness
        if key + "stiffness" in assignment:
            k = float(assignment[key + "stiffness"])
        elif key + "frequency" in assignment:
            k = masses[axle] * (2.0 * math.pi * float(assignment[key + "frequency"])) ** 2
        elif key + "stiffness_ratio" in assignment:
            k = float(assignment[key + "stiffness_ratio"]) * suspensions["front"].stiffness
        # Checked before it sets a damper (a critical damping of k < 0 is no number).
        k = validate.real(f"{key}stiffness", k, "N/m", gt=0.0)
        damper = susp.damper
        damper_keys = [d for d in ("extension", "compression", "damping_ratio",
                                   "compression_ratio") if key + "damper." + d in assignment]
        changed = k != susp.stiffness or masses[axle] != old_masses[axle]
        if damper_keys or (changed and keep_damping_ratio):
            if damper.kind == "multi-slope":
                raise ValueError(f"{key}damper: a multi-slope damper has no single "
                                 "damping ratio or coefficient to set")
            ext, comp = damper.extension, damper.compression
            ratio = comp / ext if ext > 0 else (1.0 if damper.is_linear else 0.0)
            c_crit = critical_damping(k, masses[axle])
            if key + "damper.damping_ratio" in assignment:
                ext = float(assignment[key + "damper.damping_ratio"]) * c_crit
            elif key + "damper.extension" in assignment:
                ext = float(assignment[key + "damper.extension"])
            elif changed and keep_damping_ratio:
                ext = zeta * c_crit
            if key + "damper.compression_ratio" in assignment:
                ratio = float(assignment[key + "damper.compression_ratio"])
            comp = (float(assignment[key + "damper.compression"])
                    if key + "damper.compression" in assignment else ratio * ext)
            damper = Damper(ext, comp)
        wheel = susp.wheel
        wheel_keys = {w: float(assignment[key + "wheel." + w])
                      for w in ("mass", "tyre_stiffness", "tyre_damping")
                      if key + "wheel." + w in assignment}
        if wheel_keys:
            if wheel is None:
                raise ValueError(f"{key}wheel: the base car has no wheels (a 2-DOF car)")
            wheel = dataclasses.replace(wheel, **wheel_keys)
        suspensions[axle] = dataclasses.replace(susp, stiffness=k, damper=damper, wheel=wheel)
    return v.replace(front=suspensions["front"], rear=suspensions["rear"])
