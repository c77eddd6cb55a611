"""Scenario files (TOML): read, validate, resolve into runnable cases.

The format is documented key by key in ``scenarios/README.md``. Every error
is a :class:`ScenarioError` whose message reads
``FILE: key.path: what is wrong (got VALUE UNIT, allowed ...)``.
"""

import copy
import csv
import difflib
import io
import math
import numbers
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from halfcar.base import validate
from halfcar.analysis.chart import stiffness_ratio as chart_stiffness_ratio
from halfcar.model.damper import Damper, MultiSlopeDamper
from halfcar.analysis.flat_ride import EVENT_WINDOW, PEAK_BAND, RESIDUAL_WINDOW
from halfcar.model.road import Bump, Profile, Ramp, Step
from halfcar.io.textfiles import TextFileError, read_text
from halfcar.model.suspension import Suspension, critical_damping
from halfcar.model.vehicle import Vehicle, corner_masses
from halfcar.model.bump_stop import BumpStop
from halfcar.model.wheel import Wheel


class ScenarioError(ValueError):
    """A scenario file is unreadable or invalid (the message says where)."""


# ---- the schema ------------------------------------------------------------
# A key spec: ("number", unit, bounds) | ("string", choices) | ("table", spec)
# | ("ratio",) for stiffness_ratio (a number or "chart").

def _num(unit, **bounds):
    return ("number", unit, bounds)


def _str(*choices):
    return ("string", choices)


_DAMPER = {
    "extension": _num("N s/m", ge=0.0), "compression": _num("N s/m", ge=0.0),
    "kind": _str("linear", "ideal", "bilinear", "multi-slope"),
    "damping_ratio": _num("", ge=0.0), "compression_ratio": _num("", ge=0.0),
    "extension_slopes": ("array",), "extension_knees": ("array",),
    "compression_slopes": ("array",), "compression_knees": ("array",),
}
_WHEEL = {"mass": _num("kg", gt=0.0), "tyre_stiffness": _num("N/m", gt=0.0),
          "tyre_damping": _num("N s/m", ge=0.0)}
_BUMP_STOP = {"compression_travel": _num("m", gt=0.0), "stiffness": _num("N/m", gt=0.0),
              "extension_travel": _num("m", gt=0.0), "extension_stiffness": _num("N/m", gt=0.0)}
_SUSPENSION = {
    "stiffness": _num("N/m", gt=0.0), "frequency": _num("Hz", gt=0.0),
    "stiffness_ratio": ("ratio",), "damper": ("table", _DAMPER),
    "wheel": ("table", _WHEEL), "bump_stop": ("table", _BUMP_STOP),
}
_VEHICLE = {
    "mass": _num("kg", gt=0.0), "a1": _num("m", gt=0.0), "a2": _num("m", gt=0.0),
    "dynamic_index": _num("", gt=0.0), "pitch_radius": _num("m", gt=0.0),
    "pitch_inertia": _num("kg m^2", gt=0.0),
    "front": ("table", _SUSPENSION), "rear": ("table", _SUSPENSION),
}
_ROAD = {
    "type": _str("step", "ramp", "bump", "profile", "iso8608"),
    "height": _num("m"), "length": _num("m", gt=0.0), "at": _num("m"),
    "segments": ("integer", 2), "file": _str(),
    "class": _str("A", "B", "C", "D", "E", "F", "G", "H"), "seed": ("integer", 0),
    "spacing": _num("m", gt=0.0), "band": ("array",),
}
_COMFORT = {"seat_position": _num("m")}
_RUN = {
    "speed": _num("m/s", gt=0.0), "speed_kmh": _num("km/h", gt=0.0),
    "duration": _num("s", gt=0.0), "dt": _num("s", gt=0.0),
}
_METRICS = {"residual_window": _num("s", gt=0.0), "event_window": _num("s", gt=0.0),
            "peak_band": _num("(fraction of h)", ge=0.0)}
_BODY = {
    "vehicle": ("table", _VEHICLE), "road": ("table", _ROAD),
    "run": ("table", _RUN), "metrics": ("table", _METRICS),
    "comfort": ("table", _COMFORT),
}
_RANGE = {"start": _num("", gt=0.0), "stop": _num("", gt=0.0), "num": ("integer", 1)}
_THIRD = {"name": _str("dynamic_index", "zeta", "epsilon"), "values": ("array",),
          "start": _num("", gt=0.0), "stop": _num("", gt=0.0), "num": ("integer", 1)}
_SWEEP = {"speed_kmh": ("table", _RANGE), "speed": ("table", _RANGE),
          "stiffness_ratio": ("table", _RANGE), "third": ("table", _THIRD),
          "keep_damping_ratio": ("boolean",)}
_DRIVE = {"design_speed_kmh": _num("km/h", gt=0.0), "bumps": ("array",)}
_CHART = {"f1": _num("Hz", gt=0.0), "zetas": ("array",), "epsilons": ("array",),
          "tau_min": _num("s", ge=0.0), "tau_max": _num("s", gt=0.0),
          "wheelbase": _num("m", gt=0.0), "example_speed_kmh": _num("km/h", gt=0.0),
          "example_epsilon": _num("", gt=0.0)}
_OPTIMIZE = {"objective": _str(), "objectives": ("array",), "variables": ("table", None),
             "constraints": ("array",), "method": _str("differential_evolution", "nsga2"),
             "seed": ("integer", 0), "maxiter": ("integer", 1), "popsize": ("integer", 1),
             "tol": _num("", ge=0.0), "polish": ("boolean",), "seat_position": _num("m"),
             "skip": _num("s", ge=0.0)}
_TOP = dict(_BODY, name=_str(), description=_str(), case=("cases",),
            sweep=("table", _SWEEP), drive=("table", _DRIVE), chart=("table", _CHART),
            optimize=("table", _OPTIMIZE))

#: Sets of keys of which at most one may be given (per table).
_EXCLUSIVE = [
    ("dynamic_index", "pitch_radius", "pitch_inertia"),
    ("stiffness", "frequency", "stiffness_ratio"),
    ("speed", "speed_kmh"),
    ("values", "start"), ("values", "stop"), ("values", "num"),
    ("objective", "objectives"),
]
#: Tables a case replaces whole instead of merging into.
_REPLACED = ("damper",)

DEFAULT_DURATION = 5.0
DEFAULT_DT = 1e-3


@dataclass(frozen=True)
class Case:
    """One runnable case of a scenario (everything resolved, SI units)."""

    name: str
    vehicle: Vehicle
    road: object
    speed: float
    duration: float
    dt: float
    residual_window: float
    event_window: float
    seat_position: object = None
    peak_band: float = 0.0


@dataclass(frozen=True)
class Scenario:
    """A validated scenario file.

    Attributes
    ----------
    name, description : str
    path : Path
    text : str
        The file's text as read (recorded in the results).
    cases : tuple of Case
    sweep : dict or None
        The raw ``[sweep]`` table, if any (see :func:`sweep_spec`).
    extras : dict
        The raw ``[drive]``, ``[chart]`` and ``[optimize]`` tables, if any
        (see :func:`drive_spec`, :func:`chart_spec`, :func:`optimize_spec`).
    data : dict
        The parsed base table (without cases).
    """

    name: str
    description: str
    path: Path
    text: str
    cases: tuple
    sweep: object
    data: dict = field(repr=False)
    extras: dict = field(default_factory=dict, repr=False)


class _Reader:
    """Validation helpers that know the file name for messages."""

    def __init__(self, path):
        self.path = path

    def fail(self, key, message):
        raise ScenarioError(f"{self.path}: {key}: {message}")

    def check_keys(self, table, spec, prefix):
        for key, value in table.items():
            where = f"{prefix}{key}"
            if key not in spec:
                close = difflib.get_close_matches(key, list(spec), n=1)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                self.fail(where, f"unknown key (allowed: {', '.join(sorted(spec))}){hint}")
            kind = spec[key]
            if kind[0] == "table":
                if not isinstance(value, dict):
                    self.fail(where, f"must be a table, got {_type(value)} {value!r}")
                if kind[1] is not None:
                    self.check_keys(value, kind[1], where + ".")
            elif kind[0] == "cases":
                continue
            else:
                self.check_value(where, value, kind)
        for group in _EXCLUSIVE:
            given = [k for k in group if k in table]
            if len(given) > 1:
                self.fail(prefix.rstrip(".") or "(top level)",
                          f"give at most one of {', '.join(group)}; got {', '.join(given)}")

    def check_value(self, where, value, kind):
        if kind[0] == "number":
            unit, bounds = kind[1], kind[2]
            shown = f"{value!r} {unit}".rstrip()
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                self.fail(where, f"must be a number ({unit or 'dimensionless'}), "
                          f"got {_type(value)} {value!r}")
            if not math.isfinite(value):
                self.fail(where, f"must be finite (got {shown})")
            for name, limit in bounds.items():
                ok = {"gt": value > limit, "ge": value >= limit}[name]
                if not ok:
                    sign = {"gt": ">", "ge": ">="}[name]
                    self.fail(where, f"out of range (got {shown}, allowed {sign} "
                              f"{limit:g} {unit})".rstrip())
        elif kind[0] == "string":
            if not isinstance(value, str):
                self.fail(where, f"must be a string, got {_type(value)} {value!r}")
            if kind[1] and value not in kind[1]:
                close = difflib.get_close_matches(value, kind[1], n=1)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                self.fail(where, f"got {value!r}, allowed {', '.join(kind[1])}{hint}")
        elif kind[0] == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                self.fail(where, f"must be an integer, got {_type(value)} {value!r}")
            if value < kind[1]:
                self.fail(where, f"out of range (got {value}, allowed >= {kind[1]})")
        elif kind[0] == "ratio":
            if value == "chart":
                return
            self.check_value(where, value, _num("", gt=0.0))
        elif kind[0] == "boolean":
            if not isinstance(value, bool):
                self.fail(where, f"must be true or false, got {_type(value)} {value!r}")
        elif kind[0] == "array":
            if not isinstance(value, list) or not value:
                self.fail(where, f"must be a non-empty array, got {_type(value)} {value!r}")

    def require(self, table, key, prefix):
        if key not in table:
            self.fail(f"{prefix}{key}", "missing (required)")
        return table[key]


def check_name(reader, key, value, what):
    """A scenario, case or output name: a plain name (``_validate.NAME_RULE``),
    never a path (it is used to name files, folders and HDF5 groups)."""
    if not isinstance(value, str):
        reader.fail(key, f"must be a string ({what}), got {_type(value)} {value!r}")
    try:
        return validate.name(key, value, what)
    except ValueError:
        reader.fail(key, f"{value!r} is not a plain name ({what}): allowed {validate.NAME_RULE}")


def _type(value):
    return {bool: "boolean", str: "string", int: "integer", float: "number",
            dict: "table", list: "array"}.get(type(value), type(value).__name__)


def _merge(base, override):
    """Deep merge of a case's overrides into a copy of the base table."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict) \
                and key not in _REPLACED:
            out[key] = _merge(out[key], value)
        else:
            for group in _EXCLUSIVE:
                if key in group:
                    for other in group:
                        out.pop(other, None)
            out[key] = copy.deepcopy(value)
    return out


def load_scenario(path):
    """Read and validate a scenario file; resolve every case.

    Raises
    ------
    ScenarioError
        With ``FILE: key.path: what is wrong``.
    """
    path = Path(path)
    reader = _Reader(path)
    try:
        text = read_text(path)
    except TextFileError as err:
        raise ScenarioError(str(err)) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{path}: not valid TOML: {err}") from None
    reader.check_keys(data, _TOP, "")
    raw_cases = data.pop("case", None)
    sweep = data.pop("sweep", None)
    extras = {key: data.pop(key) for key in ("drive", "chart", "optimize") if key in data}
    if "name" in data:
        name = check_name(reader, "name", data.pop("name"), "the scenario name")
    else:
        name = check_name(reader, "name", path.stem, "the scenario name (from the file name; "
                          "give name = \"...\" to choose another)")
    description = data.pop("description", "")
    cases = []
    if raw_cases is None:
        raw_cases = [{"name": "base"}]
    if "vehicle" not in data and not raw_cases[1:] and "chart" in extras:
        # A chart-only scenario: the analytic chart needs no car.
        return Scenario(name=name, description=description, path=path, text=text,
                        cases=(), sweep=sweep, data=data, extras=extras)
    if not isinstance(raw_cases, list) or not all(isinstance(c, dict) for c in raw_cases):
        reader.fail("case", "must be an array of tables ([[case]])")
    seen = set()
    for i, raw in enumerate(raw_cases):
        raw = dict(raw)
        if "name" not in raw:
            reader.fail(f"case[{i}].name", "missing (required: a name for the case)")
        case_name = check_name(reader, f"case[{i}].name", raw.pop("name"), "a case name")
        if case_name in seen:
            reader.fail(f"case[{case_name}].name", "duplicate case name")
        seen.add(case_name)
        prefix = f"case[{case_name}]."
        reader.check_keys(raw, _BODY, prefix)
        merged = _merge(data, raw)
        cases.append(_resolve(reader, case_name, merged, prefix if raw else "",
                              path.parent))
    return Scenario(name=name, description=description, path=path, text=text,
                    cases=tuple(cases), sweep=sweep, data=data, extras=extras)


def _resolve(reader, case_name, data, prefix, folder):
    """Build the model objects of one (merged) case."""
    try:
        return _build(reader, case_name, data, prefix, folder)
    except ArithmeticError as err:
        # The numbers of the case left float64 on the way (an overflow, a
        # product underflowing to zero): an input problem, not a bug.
        reader.fail(prefix + "vehicle", f"the numbers are out of proportion: deriving the "
                    f"model from them failed ({type(err).__name__}: {err})")


def _build(reader, case_name, data, prefix, folder):
    vehicle = reader.require(data, "vehicle", prefix)
    mass = reader.require(vehicle, "mass", prefix + "vehicle.")
    a1 = reader.require(vehicle, "a1", prefix + "vehicle.")
    a2 = reader.require(vehicle, "a2", prefix + "vehicle.")
    pitch = {k: vehicle[k] for k in ("dynamic_index", "pitch_radius", "pitch_inertia")
             if k in vehicle}
    if not pitch:
        reader.fail(prefix + "vehicle", "missing one of dynamic_index, pitch_radius, "
                    "pitch_inertia (required)")
    try:
        m_front, m_rear = corner_masses(mass, a1, a2)
    except ValueError as err:
        reader.fail(prefix + "vehicle", str(err))
    run = reader.require(data, "run", prefix)
    if "speed" in run:
        speed = float(run["speed"])
    elif "speed_kmh" in run:
        speed = float(run["speed_kmh"]) / 3.6
    else:
        reader.fail(prefix + "run", "missing one of speed (m/s), speed_kmh (km/h) (required)")
    duration = float(run.get("duration", DEFAULT_DURATION))
    dt = float(run.get("dt", DEFAULT_DT))
    if dt > duration:
        reader.fail(prefix + "run.dt", f"out of range (got {dt!r} s, allowed <= "
                    f"run.duration = {duration!r} s)")
    try:
        validate.grid_steps(duration, dt, "run.")
    except ValueError as err:
        reader.fail(prefix + "run.dt", str(err))
    front_table = reader.require(vehicle, "front", prefix + "vehicle.")
    rear_table = reader.require(vehicle, "rear", prefix + "vehicle.")
    front, k1 = _suspension(reader, front_table, m_front, None,
                            prefix + "vehicle.front.", None)
    chart_args = dict(tau=(a1 + a2) / speed, epsilon=a1 / (a1 + a2),
                      zeta=front.damping_ratio(m_front),
                      f1=front.frequency(m_front))
    rear, _ = _suspension(reader, rear_table, m_rear, k1, prefix + "vehicle.rear.",
                          chart_args)
    try:
        car = Vehicle(mass, a1, a2, front, rear, **pitch)
    except ValueError as err:
        reader.fail(prefix + "vehicle", str(err))
    road = _road(reader, reader.require(data, "road", prefix), prefix + "road.", folder)
    metrics = data.get("metrics", {})
    comfort = data.get("comfort")
    seat = None if comfort is None else float(comfort.get("seat_position", a1))
    if seat is not None and not -(a1 + a2) <= seat <= 2.0 * (a1 + a2):
        reader.fail(prefix + "comfort.seat_position",
                    f"out of range (got {seat!r} m behind the front axle, allowed on the body: "
                    f"from -l = {-(a1 + a2):g} m to 2 l = {2 * (a1 + a2):g} m)")
    return Case(name=case_name, vehicle=car, road=road, speed=speed,
                duration=duration, dt=dt,
                residual_window=float(metrics.get("residual_window", RESIDUAL_WINDOW)),
                event_window=float(metrics.get("event_window", EVENT_WINDOW)),
                seat_position=seat,
                peak_band=float(metrics.get("peak_band", PEAK_BAND)))


def _suspension(reader, table, corner_mass, front_stiffness, prefix, chart_args):
    """A suspension from its table; returns it and its stiffness (N/m)."""
    given = [k for k in ("stiffness", "frequency", "stiffness_ratio") if k in table]
    if not given:
        allowed = "stiffness (N/m), frequency (Hz)" + (
            ", stiffness_ratio" if front_stiffness is not None else "")
        reader.fail(prefix.rstrip("."), f"missing one of {allowed} (required)")
    key = given[0]
    if key == "stiffness":
        k = float(table["stiffness"])
    elif key == "frequency":
        k = corner_mass * (2.0 * math.pi * float(table["frequency"])) ** 2
    else:
        if front_stiffness is None:
            reader.fail(prefix + "stiffness_ratio", "only the rear suspension can be "
                        "set by stiffness_ratio (k2/k1)")
        ratio = table["stiffness_ratio"]
        if ratio == "chart":
            try:
                ratio = float(chart_stiffness_ratio(**chart_args))
            except ValueError as err:
                reader.fail(prefix + "stiffness_ratio", f"\"chart\" needs {err}")
            if not math.isfinite(ratio):
                reader.fail(prefix + "stiffness_ratio",
                            "\"chart\": no flat ride exists at this speed (tau = "
                            f"{chart_args['tau']:.4g} s is past C(zeta)/w1); "
                            "drive faster or give a number")
        k = front_stiffness * float(ratio)
    damper_table = reader.require(table, "damper", prefix)
    damper = _damper(reader, damper_table, k, corner_mass, prefix + "damper.")
    wheel = stop = None
    if "wheel" in table:
        w = table["wheel"]
        wheel = Wheel(reader.require(w, "mass", prefix + "wheel."),
                      reader.require(w, "tyre_stiffness", prefix + "wheel."),
                      w.get("tyre_damping", 0.0))
    if "bump_stop" in table:
        b = table["bump_stop"]
        stop = BumpStop(reader.require(b, "compression_travel", prefix + "bump_stop."),
                        reader.require(b, "stiffness", prefix + "bump_stop."),
                        b.get("extension_travel"), b.get("extension_stiffness"))
    return Suspension(k, damper, wheel=wheel, bump_stop=stop), k


def _damper(reader, table, stiffness, corner_mass, prefix):
    if table.get("kind") == "multi-slope":
        args = {}
        for key in ("extension_slopes", "extension_knees", "compression_slopes",
                    "compression_knees"):
            values = table.get(key, [])
            if key.endswith("slopes") and not values:
                reader.fail(prefix + key, "missing (required for kind = \"multi-slope\": "
                            "slopes in N s/m from w = 0 outwards)")
            for i, x in enumerate(values):
                reader.check_value(f"{prefix}{key}[{i}]", x, _num("m/s" if "knees" in key
                                                                   else "N s/m", ge=0.0))
            args[key] = values
        try:
            return MultiSlopeDamper(**args)
        except ValueError as err:
            reader.fail(prefix.rstrip("."), str(err))
    for key in ("extension_slopes", "extension_knees", "compression_slopes", "compression_knees"):
        if key in table:
            reader.fail(prefix + key, "only for kind = \"multi-slope\"")
    explicit = [k for k in ("extension", "compression") if k in table]
    by_ratio = [k for k in ("damping_ratio", "kind", "compression_ratio") if k in table]
    if explicit and by_ratio:
        reader.fail(prefix.rstrip("."), "give either extension and compression (N s/m) "
                    f"or damping_ratio with kind; got {', '.join(explicit + by_ratio)}")
    if explicit:
        ext = reader.require(table, "extension", prefix)
        comp = reader.require(table, "compression", prefix)
        return Damper(ext, comp)
    zeta = reader.require(table, "damping_ratio", prefix)
    kind = table.get("kind", "linear")
    c = zeta * critical_damping(stiffness, corner_mass)
    if kind == "linear":
        ratio = 1.0
    elif kind == "ideal":
        ratio = 0.0
    else:
        ratio = reader.require(table, "compression_ratio", prefix)
    if kind != "bilinear" and "compression_ratio" in table:
        reader.fail(prefix + "compression_ratio", f"only for kind = \"bilinear\" "
                    f"(got kind = {kind!r})")
    return Damper(c, ratio * c)


def _road(reader, table, prefix, folder):
    kind = reader.require(table, "type", prefix)
    allowed = {"step": {"height", "at"}, "ramp": {"height", "length", "at"},
               "bump": {"height", "length", "at", "segments"}, "profile": {"file"},
               "iso8608": {"class", "length", "seed", "spacing", "band"}}[kind]
    for key in table:
        if key != "type" and key not in allowed:
            reader.fail(prefix + key, f"not a key of a {kind} road (allowed: "
                        f"{', '.join(sorted(allowed))})")
    if kind == "profile":
        return _profile(reader, reader.require(table, "file", prefix), prefix + "file",
                        folder)
    if kind == "iso8608":
        from halfcar.standards.iso8608 import BAND, random_profile

        band = table.get("band", list(BAND))
        if len(band) != 2:
            reader.fail(prefix + "band", f"must be [low, high] in cycles/m, got {band!r}")
        try:
            return random_profile(reader.require(table, "class", prefix),
                                  float(reader.require(table, "length", prefix)),
                                  reader.require(table, "seed", prefix),
                                  spacing=float(table.get("spacing", 0.05)),
                                  band=(float(band[0]), float(band[1])))
        except ValueError as err:
            reader.fail(prefix.rstrip("."), str(err))
    args = {k: reader.require(table, k, prefix) for k in sorted(allowed - {"at", "segments"})}
    args.update({k: table[k] for k in ("at", "segments") if k in table})
    make = {"step": Step, "ramp": Ramp, "bump": Bump}[kind]
    try:
        return make(**args)
    except ValueError as err:
        reader.fail(prefix.rstrip("."), str(err))


def _profile(reader, name, key, folder):
    path = (folder / name) if not Path(name).is_absolute() else Path(name)
    try:
        text = read_text(path)
    except TextFileError as err:
        reader.fail(key, f"cannot read profile CSV {str(path)!r}: "
                    f"{err.reason.removeprefix('cannot read: ')}")
    rows = [r for r in csv.reader(io.StringIO(text, newline=""))
            if r and not r[0].lstrip().startswith("#")]
    if rows and not _is_number(rows[0][0]):
        rows = rows[1:]  # a header line
    if not rows:
        reader.fail(key, f"profile CSV {str(path)!r} has no data rows "
                    "(expected: distance (m), height (m))")
    values = []
    for line, row in enumerate(rows, start=1):
        if len(row) < 2 or not (_is_number(row[0]) and _is_number(row[1])):
            reader.fail(key, f"profile CSV {str(path)!r}, data row {line}: expected two "
                        f"numbers (distance m, height m), got {row!r}")
        values.append((float(row[0]), float(row[1])))
    arr = np.array(values)
    try:
        return Profile(arr[:, 0], arr[:, 1])
    except ValueError as err:
        reader.fail(key, f"profile CSV {str(path)!r}: {err}")


def _is_number(text):
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


@dataclass(frozen=True)
class SweepSpec:
    """A validated ``[sweep]`` table (SI)."""

    speeds: np.ndarray
    stiffness_ratios: np.ndarray
    third: object
    keep_damping_ratio: bool


def _axis(reader, table, key, scale=1.0):
    spec = reader.require(table, key, "sweep.")
    for part in ("start", "stop", "num"):
        reader.require(spec, part, f"sweep.{key}.")
    if spec["stop"] < spec["start"]:
        reader.fail(f"sweep.{key}.stop", f"out of range (got {spec['stop']!r}, allowed >= "
                    f"start = {spec['start']!r})")
    return np.linspace(spec["start"], spec["stop"], spec["num"]) * scale


def sweep_spec(scenario):
    """The scenario's ``[sweep]`` table, validated (:class:`SweepSpec`)."""
    reader = _Reader(scenario.path)
    table = scenario.sweep
    if table is None:
        reader.fail("sweep", "missing (required by halfcar sweep): a [sweep] table with "
                    "speed_kmh and stiffness_ratio ranges {start, stop, num}")
    if ("speed" in table) == ("speed_kmh" in table):
        reader.fail("sweep", "give exactly one of speed_kmh (km/h), speed (m/s) "
                    "as {start, stop, num}")
    speeds = (_axis(reader, table, "speed_kmh", 1 / 3.6) if "speed_kmh" in table
              else _axis(reader, table, "speed"))
    ratios = _axis(reader, table, "stiffness_ratio")
    third = None
    if "third" in table:
        spec = table["third"]
        name = reader.require(spec, "name", "sweep.third.")
        if "values" in spec:
            values = spec["values"]
            for i, x in enumerate(values):
                reader.check_value(f"sweep.third.values[{i}]", x, _num("", gt=0.0))
            values = np.array(values, dtype=float)
        else:
            values = _axis(reader, {"third": spec}, "third")
        if name == "epsilon" and np.any(values >= 1.0):
            reader.fail("sweep.third.values", "epsilon = a1/l must be < 1")
        third = (name, values)
    return SweepSpec(speeds, ratios, third, table.get("keep_damping_ratio", True))


@dataclass(frozen=True)
class ChartSpec:
    """A validated ``[chart]`` table: the paper's Figures 4-7."""

    f1: float
    zetas: tuple
    epsilons: tuple
    tau_min: float
    tau_max: float
    wheelbase: float
    example_speed: float
    example_epsilon: float


def _numbers(reader, key, values, **bounds):
    for i, x in enumerate(values):
        reader.check_value(f"{key}[{i}]", x, _num("", **bounds))
    return tuple(float(x) for x in values)


def chart_spec(scenario):
    """The scenario's ``[chart]`` table (defaults: the paper's Figures 4-7)."""
    reader = _Reader(scenario.path)
    t = scenario.extras.get("chart", {})
    zetas = _numbers(reader, "chart.zetas", t.get("zetas", [0.5, 0.4, 0.3, 0.2, 0.1]), gt=0.0)
    if any(z >= 1.0 for z in zetas):
        reader.fail("chart.zetas", "each must be < 1 (no peaks otherwise)")
    eps = _numbers(reader, "chart.epsilons",
                   t.get("epsilons", [0.40, 0.44, 0.48, 0.52, 0.56, 0.60]), gt=0.0)
    if any(e >= 1.0 for e in eps):
        reader.fail("chart.epsilons", "each must be < 1 (a1 / l)")
    tau_min, tau_max = t.get("tau_min", 0.1), t.get("tau_max", 0.875)
    if tau_max <= tau_min:
        reader.fail("chart.tau_max", f"out of range (got {tau_max!r} s, allowed > tau_min)")
    if not t.get("example_epsilon", 0.44) < 1.0:
        reader.fail("chart.example_epsilon", f"out of range (got {t['example_epsilon']!r}, "
                    "allowed < 1: a1 / l)")
    spec = ChartSpec(t.get("f1", 1.0), zetas, eps, tau_min, tau_max, t.get("wheelbase", 2.6),
                     t.get("example_speed_kmh", 28.0) / 3.6, t.get("example_epsilon", 0.44))
    # The chart must be computable with these numbers (no overflow on the way).
    try:
        with np.errstate(over="raise"):
            taus = np.linspace(spec.tau_min, spec.tau_max, 5)
            for zeta in spec.zetas:
                chart_stiffness_ratio(taus, np.array(spec.epsilons)[:, None], zeta, spec.f1)
            chart_stiffness_ratio(spec.wheelbase / spec.example_speed, spec.example_epsilon,
                                  spec.zetas[0], spec.f1)
    except (FloatingPointError, ValueError) as err:
        reader.fail("chart", f"the numbers are out of range for the chart ({err})")
    return spec


@dataclass(frozen=True)
class DriveSpec:
    """A validated ``[drive]`` table: bumps, each with its own speed."""

    bumps: tuple          # of (height m, length m, speed m/s)
    design_speed: float   # m/s: the passive chart design's speed


def drive_spec(scenario):
    """The scenario's ``[drive]`` table (:class:`DriveSpec`)."""
    reader = _Reader(scenario.path)
    t = scenario.extras.get("drive")
    if t is None:
        reader.fail("drive", "missing (required by halfcar drive): bumps = [{height, length, "
                    "speed_kmh}, ...] and design_speed_kmh")
    bumps = []
    for i, b in enumerate(reader.require(t, "bumps", "drive.")):
        where = f"drive.bumps[{i}]."
        if not isinstance(b, dict):
            reader.fail(where.rstrip("."), f"must be a table {{height, length, speed_kmh}}, got {b!r}")
        reader.check_keys(b, {"height": _num("m"), "length": _num("m", gt=0.0),
                              "speed_kmh": _num("km/h", gt=0.0)}, where)
        bumps.append((float(reader.require(b, "height", where)),
                      float(reader.require(b, "length", where)),
                      float(reader.require(b, "speed_kmh", where)) / 3.6))
    design = float(reader.require(t, "design_speed_kmh", "drive.")) / 3.6
    return DriveSpec(tuple(bumps), design)


@dataclass(frozen=True)
class OptimizeSpec:
    """A validated ``[optimize]`` table (SI; the units of each key in
    :data:`halfcar.analysis.variables.UNITS` and of each metric in
    :data:`halfcar.analysis.evaluate.UNITS`)."""

    variables: dict       # dotted key -> (min, max)
    objectives: tuple     # metric names (one: a single objective)
    constraints: tuple    # of {"metric": ..., "min"/"max": ...}
    method: str
    seed: object          # int or None (drawn at run time)
    maxiter: object       # int or None (the default of halfcar.analysis.optimize)
    popsize: object
    tol: object
    polish: bool
    seat_position: object  # m behind the front axle, or None
    skip: float           # s


def _flat_variables(reader, table, prefix, out):
    """``[optimize.variables]`` with its keys quoted (``"vehicle.rear.k" = {...}``)
    or dotted (nested tables): the leaves are the tables with ``min``/``max``."""
    for key, value in table.items():
        where = f"{prefix}{key}"
        if isinstance(value, dict) and value and not ({"min", "max"} & set(value)) \
                and all(isinstance(v, dict) for v in value.values()):
            _flat_variables(reader, value, where + ".", out)
        else:
            out[where] = value


def _variable_kind(key):
    """The schema's spec of a design variable's key (its unit and range as a
    scenario value), or None."""
    parts = key.split(".")
    spec = _BODY
    for part in parts[:-1]:
        kind = spec.get(part)
        if kind is None or kind[0] != "table":
            return None
        spec = kind[1]
    kind = spec.get(parts[-1])
    if kind is not None and kind[0] == "ratio":
        return _num("", gt=0.0)
    return kind


def optimize_spec(scenario):
    """The scenario's ``[optimize]`` table, validated (:class:`OptimizeSpec`).

    Every error names the key: ``FILE: optimize.variables.KEY.min: ...``.
    """
    from halfcar.analysis import variables as design_variables
    from halfcar.analysis.evaluate import METRICS, UNITS

    reader = _Reader(scenario.path)
    t = scenario.extras.get("optimize")
    if t is None:
        reader.fail("optimize", "missing (required by halfcar optimize): an [optimize] table "
                    "with objective = \"<metric>\" and [optimize.variables] mapping dotted "
                    "keys to { min = ..., max = ... }")

    def metric(where, name):
        if not isinstance(name, str):
            reader.fail(where, f"must be a metric name (string), got {_type(name)} {name!r}")
        if name not in UNITS:
            close = difflib.get_close_matches(name, METRICS, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            reader.fail(where, f"unknown metric {name!r} (allowed: {', '.join(METRICS)}){hint}")
        return name

    if "objective" in t:
        objectives = (metric("optimize.objective", t["objective"]),)
    elif "objectives" in t:
        objectives = tuple(metric(f"optimize.objectives[{i}]", n)
                           for i, n in enumerate(t["objectives"]))
        if len(set(objectives)) != len(objectives):
            reader.fail("optimize.objectives", f"a metric is named twice (got "
                        f"{', '.join(objectives)})")
    else:
        reader.fail("optimize", "missing one of objective (a metric), objectives (several, "
                    "for a Pareto front) (required)")
    method = t.get("method", "differential_evolution" if len(objectives) == 1 else "nsga2")
    if method == "differential_evolution" and len(objectives) > 1:
        reader.fail("optimize.method", f"\"differential_evolution\" minimises one objective "
                    f"(got {len(objectives)} objectives); for a Pareto front give "
                    "method = \"nsga2\"")
    if "variables" not in t or not t["variables"]:
        reader.fail("optimize.variables", "missing (required): a table mapping dotted keys "
                    "to { min = ..., max = ... }, e.g. \"vehicle.rear.stiffness_ratio\" = "
                    "{ min = 0.8, max = 1.6 }")
    flat = {}
    _flat_variables(reader, t["variables"], "", flat)
    variables = {}
    for key, bounds in flat.items():
        where = f"optimize.variables.{key}"
        if key not in design_variables.UNITS:
            close = difflib.get_close_matches(key, design_variables.KEYS, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            reader.fail(where, f"not a design variable (allowed: "
                        f"{', '.join(design_variables.KEYS)}){hint}")
        unit = design_variables.UNITS[key]
        if not isinstance(bounds, dict):
            reader.fail(where, f"must be a table {{ min = ..., max = ... }} ({unit}), got "
                        f"{_type(bounds)} {bounds!r}")
        for part in bounds:
            if part not in ("min", "max"):
                reader.fail(f"{where}.{part}", "unknown key (allowed: max, min)")
        kind = _variable_kind(key)
        for part in ("min", "max"):
            value = reader.require(bounds, part, where + ".")
            reader.check_value(f"{where}.{part}", value,
                               kind if kind is not None and kind[0] == "number"
                               else _num(unit))
        lo, hi = float(bounds["min"]), float(bounds["max"])
        if not lo < hi:
            reader.fail(f"{where}.max", f"out of range (got {bounds['max']!r} {unit}, allowed "
                        f"> min = {bounds['min']!r} {unit})")
        variables[key] = (lo, hi)
    try:
        design_variables.check_keys(variables)
    except ValueError as err:
        reader.fail("optimize.variables", str(err).removeprefix("variables: "))
    constraints = []
    for i, c in enumerate(t.get("constraints", [])):
        where = f"optimize.constraints[{i}]"
        if not isinstance(c, dict):
            reader.fail(where, f"must be a table {{ metric = \"...\", max = ... }}, got "
                        f"{_type(c)} {c!r}")
        for part in c:
            if part not in ("metric", "min", "max"):
                reader.fail(f"{where}.{part}", "unknown key (allowed: max, metric, min)")
        name = metric(f"{where}.metric", reader.require(c, "metric", where + "."))
        if "min" not in c and "max" not in c:
            reader.fail(where, f"give max and/or min (in {UNITS[name]})")
        limits = {}
        for part in ("min", "max"):
            if part in c:
                reader.check_value(f"{where}.{part}", c[part], _num(UNITS[name]))
                limits[part] = float(c[part])
        if limits.get("min", -math.inf) > limits.get("max", math.inf):
            reader.fail(f"{where}.max", f"out of range (got {c['max']!r} {UNITS[name]}, "
                        f"allowed >= min = {c['min']!r} {UNITS[name]})")
        constraints.append({"metric": name, **limits})
    return OptimizeSpec(variables, objectives, tuple(constraints), method, t.get("seed"),
                        t.get("maxiter"), t.get("popsize"), t.get("tol"),
                        t.get("polish", True), t.get("seat_position"),
                        float(t.get("skip", 0.0)))
