"""The explorer's starting design from a scenario file's first case.

The scenario is read and validated as every command reads it
(:mod:`halfcar.io.scenario`; the command line runs
:func:`halfcar.cli.preflight.prepare` first); what the explorer cannot show
(a multi-slope damper, bump stops, different laws or wheels front and rear,
a measured or random road) and values outside the controls' ranges are
refused as a :class:`~halfcar.io.scenario.ScenarioError`
``FILE: key: what is wrong``, as the other commands refuse a bad file.
The file's other cases and its ``[comfort]``, ``[sweep]``, ``[drive]`` and
``[chart]`` tables are validated but not used.
"""

from halfcar.base import validate
from halfcar.explore.state import Design, DesignError
from halfcar.io.scenario import ScenarioError
from halfcar.model.damper import Damper
from halfcar.model.road import Bump, Ramp, Step

#: The scenario key of each design field, for messages.
SCENARIO_KEYS = {
    "speed_kmh": "run.speed_kmh", "stiffness_ratio": "vehicle.rear.stiffness",
    "front_frequency": "vehicle.front.frequency",
    "front_damping_ratio": "vehicle.front.damper", "rear_damping_ratio": "vehicle.rear.damper",
    "compression_ratio": "vehicle.front.damper.compression_ratio",
    "dynamic_index": "vehicle.dynamic_index", "wheel_mass": "vehicle.front.wheel.mass",
    "tyre_stiffness": "vehicle.front.wheel.tyre_stiffness",
    "tyre_damping": "vehicle.front.wheel.tyre_damping", "road_height": "road.height",
    "road_length": "road.length", "road_at": "road.at", "bump_segments": "road.segments",
    "duration": "run.duration", "dt": "run.dt", "mass": "vehicle.mass", "a1": "vehicle.a1",
    "a2": "vehicle.a2", "residual_window": "metrics.residual_window",
    "event_window": "metrics.event_window", "peak_band": "metrics.peak_band",
    "vehicle": "vehicle", "road_kind": "road.type", "name": "name",
}


def _fail(scenario, key, message):
    raise ScenarioError(f"{scenario.path}: {key}: {message}")


def _damper_law(scenario, prefix, vehicle):
    """The one damper law of both axles: ``(kind, compression ratio)``."""
    laws = []
    for axle in ("front", "rear"):
        damper = getattr(vehicle, axle).damper
        key = f"{prefix}vehicle.{axle}.damper"
        if not isinstance(damper, Damper):
            _fail(scenario, key, "a multi-slope damper: the explorer has linear, bilinear "
                  "and ideal dampers only")
        if damper.extension <= 0.0:
            _fail(scenario, key, f"no extension damping ({validate.plain(damper.extension)} "
                  "N s/m): the explorer sets dampers by their damping ratio, allowed 0.05 to "
                  "0.95")
        laws.append((damper.kind, damper.compression / damper.extension))
    (kind, ratio), (rear_kind, rear_ratio) = laws
    if kind != rear_kind or (kind == "bilinear" and ratio != rear_ratio):
        _fail(scenario, f"{prefix}vehicle.rear.damper", f"the explorer gives both dampers one "
              f"law; the front's is {kind} (compression/extension {ratio:.6g}), the rear's "
              f"{rear_kind} ({rear_ratio:.6g})")
    return kind, ratio


def _wheels(scenario, prefix, vehicle):
    front, rear = vehicle.front, vehicle.rear
    for axle, s in (("front", front), ("rear", rear)):
        if s.bump_stop is not None:
            _fail(scenario, f"{prefix}vehicle.{axle}.bump_stop", "bump stops are not in the "
                  "explorer (remove them to explore this car)")
    if front.wheel is None:
        return {"wheels": False}
    if front.wheel != rear.wheel:
        _fail(scenario, f"{prefix}vehicle.rear.wheel", f"the explorer gives both axles one "
              f"wheel; front {front.wheel}, rear {rear.wheel}")
    w = front.wheel
    return {"wheels": True, "wheel_mass": w.mass, "tyre_stiffness": w.tyre_stiffness,
            "tyre_damping": w.tyre_damping}


def _road(scenario, prefix, road):
    if isinstance(road, Step):
        return {"road_kind": "step", "road_height": road.height, "road_at": road.at}
    if isinstance(road, Ramp):
        return {"road_kind": "ramp", "road_height": road.height, "road_length": road.length,
                "road_at": road.at}
    if isinstance(road, Bump):
        return {"road_kind": "bump", "road_height": road.height, "road_length": road.length,
                "road_at": road.at, "bump_segments": road.segments}
    _fail(scenario, f"{prefix}road.type", f"a {type(road).__name__} road: the explorer has "
          "step, ramp and bump roads only")


def _speed_kmh(speed):
    """km/h of ``speed`` (m/s): the short decimal a file gave, when ``/ 3.6``
    of it gives the speed back exactly."""
    kmh = speed * 3.6
    short = round(kmh, 9)
    return short if short / 3.6 == speed else kmh


def _name(scenario):
    name = f"{scenario.name}-explore"
    try:
        return validate.name("name", name)
    except ValueError:
        return "explore"


def design_from_scenario(scenario):
    """The starting :class:`Design` of a loaded scenario (its first case).

    Parameters
    ----------
    scenario : halfcar.io.scenario.Scenario

    Raises
    ------
    ScenarioError
        ``FILE: key: what is wrong`` for what the explorer cannot show.
    """
    if not scenario.cases:
        _fail(scenario, "vehicle", "missing (required: the explorer starts from the "
              "scenario's first case)")
    case = scenario.cases[0]
    prefix = "" if len(scenario.cases) <= 1 and case.name == "base" else f"case[{case.name}]."
    v = case.vehicle
    kind, ratio = _damper_law(scenario, prefix, v)
    fields = dict(
        mass=v.mass, a1=v.a1, a2=v.a2, dynamic_index=v.dynamic_index,
        speed_kmh=_speed_kmh(case.speed), stiffness_ratio=v.stiffness_ratio,
        front_frequency=v.front_frequency, front_damping_ratio=v.front_damping_ratio,
        rear_damping_ratio=v.rear_damping_ratio, damper_kind=kind,
        duration=case.duration, dt=case.dt, residual_window=case.residual_window,
        event_window=case.event_window, peak_band=case.peak_band, name=_name(scenario),
        **_wheels(scenario, prefix, v), **_road(scenario, prefix, case.road))
    if kind == "bilinear":
        fields["compression_ratio"] = ratio
    design = Design(**fields)
    try:
        design.check()
    except DesignError as err:
        key = SCENARIO_KEYS.get(err.field, err.field)
        _fail(scenario, prefix + key, f"outside what the explorer allows: {err}")
    return design
