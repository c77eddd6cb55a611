"""Results files (HDF5, via h5py): documented layout, atomic writes.

Layout (all SI; every dataset of a physical quantity has a ``units``
attribute; codes and names say what they are in the layout below)::

    /                         attrs: kind ("runs" or "sweep"), scenario (TOML text), scenario_name,
                              halfcar_version, created (ISO 8601), numpy_version,
                              scipy_version, numba_version, h5py_version,
                              python_version, format (= "halfcar-results/1")
    /cases/<name>/            attrs: every resolved parameter (SI), metrics
        t, front, rear, bounce, pitch, road_front, road_rear,
        front_velocity, rear_velocity, road_front_rate, road_rear_rate,
        front_acceleration, rear_acceleration, bounce_acceleration,
        pitch_acceleration                        (T,)
        damper_velocity, damper_force, suspension_deflection   (T, 2) [front, rear]
        damper_branch                              (T, 2) int
        events/time (s), events/axle (0 front, 1 rear), events/branch (str),
        events/element (str: damper, tyre, bump stop)
        extrema/front/{time, value, kind}, extrema/rear/{...}  (kind +1 max, -1 min)
        road_profile/distance, road_profile/height   the road's points (m)
        axle                                       (2,) str ["front", "rear"]

Dimension scales (HDF5, as netCDF-4 uses them): in each case group ``t``
is the scale of dim 0 of every (T,) and (T, 2) dataset and ``axle`` that
of dim 1 of the (T, 2) ones, so that
``xarray.open_dataset(path, group="cases/<name>", engine="h5netcdf")``
gives the dimensions ``t`` and ``axle`` with ``t`` (s) as the time
coordinate. The ``cases`` group tracks creation order: its cases read back
(h5py, :func:`read_results`) in the scenario's order, not alphabetically.
"""

import contextlib
import json
import math
import platform
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

FORMAT = "halfcar-results/1"

_SERIES = {
    "t": "s", "front": "m", "rear": "m", "bounce": "m", "pitch": "rad",
    "road_front": "m", "road_rear": "m", "front_velocity": "m/s",
    "rear_velocity": "m/s", "road_front_rate": "m/s", "road_rear_rate": "m/s",
    "front_acceleration": "m/s^2", "rear_acceleration": "m/s^2",
    "bounce_acceleration": "m/s^2", "pitch_acceleration": "rad/s^2",
    "damper_velocity": "m/s", "damper_force": "N", "suspension_deflection": "m",
}


def provenance():
    """What made a result: package and dependency versions (dict of str)."""
    import h5py
    import numba
    import scipy

    from halfcar._version import __version__

    return {
        "halfcar_version": __version__, "numpy_version": np.__version__,
        "scipy_version": scipy.__version__, "numba_version": numba.__version__,
        "h5py_version": h5py.__version__, "python_version": platform.python_version(),
    }


def run_parameters(vehicle, road, speed, duration, dt):
    """Every resolved parameter of a run, SI, as stored in a results file."""
    from halfcar.model.road import Profile

    if isinstance(road, Profile):
        road_p = {"type": "profile", "points": len(road.distance)}
    else:
        road_p = {"type": type(road).__name__.lower()}
        for key in ("height", "length", "at", "segments"):
            if hasattr(road, key):
                road_p[key] = getattr(road, key)
    extra = {}
    for axle, susp in (("front", vehicle.front), ("rear", vehicle.rear)):
        if susp.wheel is not None:
            extra[f"{axle}_wheel"] = {"mass": susp.wheel.mass,
                                      "tyre_stiffness": susp.wheel.tyre_stiffness,
                                      "tyre_damping": susp.wheel.tyre_damping}
        if susp.bump_stop is not None:
            b = susp.bump_stop
            extra[f"{axle}_bump_stop"] = {
                "compression_travel": b.compression_travel, "stiffness": b.stiffness,
                "extension_travel": b.extension_travel,
                "extension_stiffness": b.extension_stiffness}
        if susp.damper.kind == "multi-slope":
            d = susp.damper
            extra[f"{axle}_damper"] = {
                "extension_slopes": d.extension_slopes, "extension_knees": d.extension_knees,
                "compression_slopes": d.compression_slopes,
                "compression_knees": d.compression_knees}
    return {
        **extra,
        "mass": vehicle.mass, "a1": vehicle.a1, "a2": vehicle.a2,
        "dynamic_index": vehicle.dynamic_index, "pitch_radius": vehicle.pitch_radius,
        "front_stiffness": vehicle.front.stiffness, "rear_stiffness": vehicle.rear.stiffness,
        "front_extension": vehicle.front.damper.extension,
        "front_compression": vehicle.front.damper.compression,
        "rear_extension": vehicle.rear.damper.extension,
        "rear_compression": vehicle.rear.damper.compression,
        "speed": speed, "duration": duration, "dt": dt, "road": road_p,
    }


def _attr(value):
    if isinstance(value, dict):
        return json.dumps(value, sort_keys=True)
    return value


def write_results(path, scenario_text, scenario_name, runs, force=False):
    """Write a results file atomically.

    Parameters
    ----------
    path : path-like
        Destination ``.h5``.
    scenario_text : str
        The scenario file's text as read.
    scenario_name : str
    runs : list of (str, SimulationResult, FlatRideMetrics or None)
        Per case: name, result, metrics. The resolved parameters (SI) are
        stored from the result's own vehicle, road and run settings.
    force : bool
        Replace an existing file; otherwise refuse with ``FileExistsError``.

    The file is written aside and published whole when complete
    (:mod:`halfcar.publish`): a failure leaves no partial file and never
    touches an existing one; of two writers of one path one wins, the
    other gets :class:`~halfcar.publish.OutputExists`.
    """
    from halfcar.base import validate

    for name, *_ in runs:
        validate.name("case name", name, "an HDF5 group name")
    with _atomic_file(path, force, scenario_text, scenario_name) as f:
        cases = f.create_group("cases", track_order=True)  # the scenario's order
        for name, res, metrics in runs:
            params = run_parameters(res.vehicle, res.road, res.speed, res.duration, res.dt)
            _write_case(cases.create_group(name), res, params, metrics)
    return path


@contextlib.contextmanager
def _atomic_file(path, force, scenario_text, scenario_name, kind="runs"):
    """An HDF5 file with the root attributes, written aside and published
    whole (:class:`halfcar.publish.ResultSet`: an existing file is refused
    without ``force``, and never half-written)."""
    import h5py

    from halfcar.io.publish import ResultSet

    with ResultSet(path, force=force, with_figures=False) as out:
        with h5py.File(out.file, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["kind"] = kind
            f.attrs["scenario"] = scenario_text
            f.attrs["scenario_name"] = scenario_name
            f.attrs["created"] = datetime.now(timezone.utc).isoformat(timespec="seconds")
            for key, value in provenance().items():
                f.attrs[key] = value
            yield f
        out.publish()


def _write_road(group, road):
    """The road's points as ``road_profile/{distance, height}`` (m)."""
    s, h = road.points()
    prof = group.create_group("road_profile")
    prof.create_dataset("distance", data=s).attrs["units"] = "m"
    prof.create_dataset("height", data=h).attrs["units"] = "m"


def _read_road(road_params, group):
    """The road rebuilt from its stored parameters (``run_parameters``) and, for
    a profile, its points under ``group["road_profile"]``; None for a profile
    whose points were not stored (a sweep file of an older halfcar)."""
    from halfcar.model.road import Bump, Profile, Ramp, Step

    road_p = dict(road_params)
    kind = road_p.pop("type")
    if kind == "profile":
        if "road_profile" not in group:
            return None
        return Profile(group["road_profile/distance"][()], group["road_profile/height"][()])
    return {"step": Step, "ramp": Ramp, "bump": Bump}[kind](**road_p)


def _write_case(group, res, params, metrics):
    for key, value in params.items():
        group.attrs[key] = _attr(value)
    if metrics is not None:
        for key, value in metrics.as_dict().items():
            group.attrs["metric_" + key] = value
        group.attrs["metric_reasons"] = json.dumps(metrics.reasons, sort_keys=True)
    for key, unit in _SERIES.items():
        ds = group.create_dataset(key, data=np.asarray(getattr(res, key)))
        ds.attrs["units"] = unit
    _write_road(group, res.road)
    for key, unit in (("wheel", "m"), ("wheel_velocity", "m/s"), ("tyre_force", "N"),
                      ("contact", "bool"), ("bump_stop_force", "N")):
        value = getattr(res, key)
        if value is not None:
            group.create_dataset(key, data=value).attrs["units"] = unit
    ds = group.create_dataset("damper_branch", data=res.damper_branch)
    ds.attrs["units"] = "index into branch_names"
    group.attrs["branch_names"] = json.dumps(res.branch_names)
    _dimension_scales(group)
    ev = group.create_group("events")
    ev.create_dataset("time", data=np.array([e.time for e in res.events])).attrs["units"] = "s"
    ev.create_dataset("axle", data=np.array([("front", "rear").index(e.axle)
                                             for e in res.events], dtype=np.int64))
    ev.create_dataset("branch", data=np.array([e.branch for e in res.events], dtype="S"))
    ev.create_dataset("element", data=np.array([e.element for e in res.events], dtype="S"))
    ex = group.create_group("extrema")
    for output, e in res.extrema.items():
        g = ex.create_group(output)
        g.create_dataset("time", data=e.time).attrs["units"] = "s"
        g.create_dataset("value", data=e.value).attrs["units"] = "m"
        g.create_dataset("kind", data=e.kind).attrs["units"] = "+1 max, -1 min"


def _dimension_scales(group):
    """Make ``t`` and a new ``axle`` dataset the dimension scales of the
    case group's (T,) and (T, 2) datasets (module docstring)."""
    import h5py

    t = group["t"]
    t.make_scale("t")
    axle = group.create_dataset("axle", data=np.array(["front", "rear"], dtype=object),
                                dtype=h5py.string_dtype())
    axle.attrs["units"] = "-"
    axle.make_scale("axle")
    n = t.shape[0]
    for name, ds in group.items():
        if name in ("t", "axle") or not isinstance(ds, h5py.Dataset) or ds.ndim not in (1, 2) \
                or ds.shape[0] != n or (ds.ndim == 2 and ds.shape[1] != 2):
            continue
        ds.dims[0].attach_scale(t)
        if ds.ndim == 2:
            ds.dims[1].attach_scale(axle)


@dataclass(frozen=True)
class ResultsFile:
    """A results file read back.

    Attributes
    ----------
    attrs : dict
        Root attributes (scenario text, versions, created).
    cases : dict of str to SimulationResult
    metrics : dict of str to FlatRideMetrics
    parameters : dict of str to dict
        Resolved parameters per case.
    """

    attrs: dict
    cases: dict
    metrics: dict
    parameters: dict

    @property
    def scenario(self):
        return self.attrs["scenario"]


def read_results(path):
    """Read a results file written by :func:`write_results`."""
    import h5py

    from halfcar.analysis.flat_ride import FlatRideMetrics
    from halfcar.simulation.result import Extrema, SimulationResult, SwitchEvent
    from halfcar.model.vehicle import Vehicle

    path = Path(path)
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path}: not a halfcar results file "
                             f"(format {f.attrs.get('format')!r}, expected {FORMAT!r})")
        if f.attrs.get("kind", "runs") != "runs":
            raise ValueError(f"{path}: a {f.attrs.get('kind')} file; read it with read_sweep()")
        attrs = {k: _plain(v) for k, v in f.attrs.items()}
        cases, metrics, parameters = {}, {}, {}
        for name, g in f["cases"].items():
            a = {k: _plain(v) for k, v in g.attrs.items()}
            params = {k: v for k, v in a.items()
                      if not k.startswith("metric_") and k != "branch_names"}
            for key in list(params):
                if key == "road" or key.endswith(("_wheel", "_bump_stop", "_damper")):
                    params[key] = json.loads(params[key])
            parameters[name] = params
            values = {k[7:]: v for k, v in a.items() if k.startswith("metric_")}
            if values:  # a run written without metrics has none
                values["reasons"] = json.loads(values.get("reasons", "{}"))
                metrics[name] = FlatRideMetrics(**values)
            car = Vehicle(params["mass"], params["a1"], params["a2"],
                          _suspension(params, "front"), _suspension(params, "rear"),
                          dynamic_index=params["dynamic_index"])
            road = _read_road(params["road"], g)
            data = {k: g[k][()] for k in _SERIES if k in g}
            for key in ("wheel", "wheel_velocity", "tyre_force", "contact", "bump_stop_force"):
                if key in g:
                    data[key] = g[key][()]
            branch_names = tuple(tuple(b) for b in json.loads(a["branch_names"]))
            n_ev = g["events/time"].shape[0]
            kinds = (g["events/element"][()] if "element" in g["events"]
                     else np.array([b"damper"] * n_ev))
            events = tuple(SwitchEvent(float(t), ("front", "rear")[int(ax)], b.decode(),
                                       kind.decode())
                           for t, ax, b, kind in zip(g["events/time"][()], g["events/axle"][()],
                                                     g["events/branch"][()], kinds))
            extrema = {o: Extrema(g[f"extrema/{o}/time"][()], g[f"extrema/{o}/value"][()],
                                  g[f"extrema/{o}/kind"][()]) for o in g["extrema"]}
            for derived in ("bounce", "pitch", "bounce_acceleration",
                            "pitch_acceleration", "suspension_deflection"):
                data.pop(derived, None)
            cases[name] = SimulationResult(
                **data, damper_branch=g["damper_branch"][()], events=events,
                extrema=extrema, vehicle=car, road=road, speed=params["speed"],
                duration=params["duration"], dt=params["dt"], branch_names=branch_names)
    return ResultsFile(attrs=attrs, cases=cases, metrics=metrics, parameters=parameters)


def _suspension(params, axle):
    """A suspension rebuilt from the stored parameters."""
    from halfcar.model.damper import Damper, MultiSlopeDamper
    from halfcar.model.suspension import Suspension
    from halfcar.model.bump_stop import BumpStop
    from halfcar.model.wheel import Wheel

    if f"{axle}_damper" in params:
        damper = MultiSlopeDamper(**params[f"{axle}_damper"])
    else:
        damper = Damper(params[f"{axle}_extension"], params[f"{axle}_compression"])
    wheel = Wheel(**params[f"{axle}_wheel"]) if f"{axle}_wheel" in params else None
    stop = BumpStop(**params[f"{axle}_bump_stop"]) if f"{axle}_bump_stop" in params else None
    return Suspension(params[f"{axle}_stiffness"], damper, wheel=wheel, bump_stop=stop)


def _plain(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def write_sweep(path, scenario_text, scenario_name, result, check, force=False):
    """Write a sweep and its chart check atomically (same rules as :func:`write_results`).

    Layout::

        /                attrs: as write_results, plus kind = "sweep", seconds,
                         base_<parameter> (the base car and road, as a case's
                         attributes), event_window, residual_window (s),
                         peak_band, keep_damping_ratio
        /road_profile/distance, /road_profile/height   the road's points (m)
        /axes/speed (m/s), /axes/stiffness_ratio (-), /axes/third (attr name)
        /metrics/<name>  (N3, K, S) grids, /status (N3, K, S)
        /check/chart_ratio, best_residual_ratio, best_event_ratio   (N3, S)
        /check/<design>/<metric>   (N3, S), design in chart, olley, equal, chart_linear
    """
    with _atomic_file(path, force, scenario_text, scenario_name, kind="sweep") as f:
        f.attrs["seconds"] = result.seconds
        for key, value in run_parameters(result.vehicle, result.road, math.nan,
                                         result.duration, math.nan).items():
            if key not in ("speed", "dt"):
                f.attrs["base_" + key] = _attr(value)
        for key in ("event_window", "residual_window", "peak_band", "keep_damping_ratio"):
            f.attrs[key] = getattr(result, key)
        _write_road(f, result.road)
        axes = f.create_group("axes")
        axes.create_dataset("speed", data=result.speeds).attrs["units"] = "m/s"
        axes.create_dataset("stiffness_ratio", data=result.stiffness_ratios).attrs["units"] = "-"
        third = axes.create_dataset("third", data=result.third_values)
        third.attrs["name"] = result.third_name or ""
        g = f.create_group("metrics")
        # Byte shuffle before gzip (both standard HDF5 filters): measured on
        # a 10^6-design sweep, 0.6 s and 28 MB against 1.0 s and 35 MB.
        for key, grid in result.metrics.items():
            g.create_dataset(key, data=grid, compression="gzip", shuffle=True)
        f.create_dataset("status", data=result.status, compression="gzip", shuffle=True)
        f.create_dataset("flags", data=result.flags, compression="gzip", shuffle=True)
        c = f.create_group("check")
        for key in ("chart_ratio", "best_residual_ratio", "best_event_ratio"):
            c.create_dataset(key, data=getattr(check, key))
        for design, metrics in check.designs.items():
            d = c.create_group(design)
            for key, arr in metrics.items():
                d.create_dataset(key, data=arr)
    return path


def read_sweep(path):
    """Read a sweep file written by :func:`write_sweep`.

    Returns ``(result, check)``: a :class:`~halfcar.sweep.SweepResult` (its
    ``vehicle`` and ``road`` rebuilt from the base parameters and the road's
    points, its windows, peak band and damping rule from the attributes) and
    a :class:`~halfcar.check.ChartCheck`. A file of an older halfcar that did
    not store a profile road's points gives a flat one-point profile there.
    """
    import h5py

    from halfcar.analysis.chart_check import ChartCheck
    from halfcar.model.road import Profile
    from halfcar.analysis.sweep import SweepResult
    from halfcar.model.vehicle import Vehicle

    path = Path(path)
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT or f.attrs.get("kind") != "sweep":
            raise ValueError(f"{path}: not a halfcar sweep file")
        base = {k[5:]: _plain(v) for k, v in f.attrs.items() if k.startswith("base_")}
        for key in list(base):
            if key == "road" or key.endswith(("_wheel", "_bump_stop", "_damper")):
                base[key] = json.loads(base[key])
        car = Vehicle(base["mass"], base["a1"], base["a2"], _suspension(base, "front"),
                      _suspension(base, "rear"), dynamic_index=base["dynamic_index"])
        road = _read_road(base["road"], f)
        if road is None:
            road = Profile([0.0], [0.0])
        third = f["axes/third"]
        name = _plain(third.attrs["name"]) or None
        metrics = {k: g[()] for k, g in f["metrics"].items()}
        result = SweepResult(
            f["axes/speed"][()], f["axes/stiffness_ratio"][()], name, third[()], metrics,
            f["status"][()], f["flags"][()], car, road, base["duration"],
            float(f.attrs["event_window"]), float(f.attrs["residual_window"]),
            float(f.attrs["peak_band"]), bool(f.attrs["keep_damping_ratio"]),
            float(f.attrs.get("seconds", math.nan)))
        c = f["check"]
        designs = {d: {k: c[d][k][()] for k in c[d]} for d in c if isinstance(c[d], h5py.Group)}
        check = ChartCheck(result.speeds, name, result.third_values, c["chart_ratio"][()],
                           c["best_residual_ratio"][()], c["best_event_ratio"][()], designs)
    return result, check
