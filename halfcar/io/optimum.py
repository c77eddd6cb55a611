"""Optimisation results files (HDF5): the optimum and every design evaluated.

Layout (SI; datasets of physical quantities carry a ``units`` attribute)::

    /                 attrs: as halfcar.io.hdf5.write_results (format, scenario,
                      scenario_name, created, versions), kind = "optimize",
                      seconds, base_<parameter> (the base car and road, as a
                      sweep file's), speed (m/s), duration, skip, event_window,
                      residual_window (s), seat_position (m; NaN: each design's
                      centre of gravity), peak_band, keep_damping_ratio,
                      maxiter, popsize, tol, polish
    /road_profile/distance, /road_profile/height      the road's points (m)
    /optimum          attrs: each variable under its dotted key (its unit in
                      variable_units), objective (float; for several
                      objectives, one value each), objective_name (str; several:
                      a JSON list), objective_units, constraints (JSON list of
                      {metric, min, max}), constraint_<metric> (the metric at
                      the optimum), method, seed, index (row in /designs, -1:
                      none feasible), success, polished, message,
                      variable_units (JSON {key: unit}), bounds (JSON {key: [min, max]})
    /designs/variables/<dotted key>   (N,) every design evaluated, in order
    /designs/metrics/<metric>         (N,) the objectives and constrained metrics
    /designs/status (N,) int (0 ran), /designs/feasible (N,) bool,
    /designs/batch (N,) int (the evaluate call)
    /history/phase (B,) str ("initial", "generation", "polish"),
    /history/best  (B, K) the best feasible objective(s) after each batch
    /front/index   (P,) rows of the Pareto front in /designs (several objectives)

:func:`read_optimum` rebuilds the :class:`~halfcar.analysis.optimize.OptimizationResult`.
"""

import json
import math
from pathlib import Path

import numpy as np

from halfcar.io.hdf5 import FORMAT, _atomic_file, _attr, _plain, _read_road, _suspension
from halfcar.io.hdf5 import _write_road, run_parameters

KIND = "optimize"


def write_optimum(path, scenario_text, scenario_name, result, vehicle, road, force=False):
    """Write an optimisation atomically (same rules as
    :func:`halfcar.io.hdf5.write_results`; layout in the module docstring).

    Parameters
    ----------
    path : path-like
        Destination ``.h5``.
    scenario_text, scenario_name : str
    result : OptimizationResult
    vehicle : Vehicle
        The base car.
    road : Road
    force : bool
        Replace an existing file.
    """
    from halfcar.analysis.evaluate import UNITS as METRIC_UNITS
    from halfcar.analysis.variables import UNITS as VARIABLE_UNITS

    s = result.settings
    with _atomic_file(path, force, scenario_text, scenario_name, kind=KIND) as f:
        f.attrs["seconds"] = result.seconds
        for key, value in run_parameters(vehicle, road, math.nan, s["duration"],
                                         math.nan).items():
            if key not in ("speed", "dt"):
                f.attrs["base_" + key] = _attr(value)
        for key in ("speed", "duration", "skip", "event_window", "residual_window",
                    "peak_band", "keep_damping_ratio", "maxiter", "popsize", "tol", "polish"):
            f.attrs[key] = s[key]
        seat = s.get("seat_position")
        f.attrs["seat_position"] = math.nan if seat is None else float(seat)
        _write_road(f, road)
        opt = f.create_group("optimum")
        for key, value in result.variables.items():
            opt.attrs[key] = value
        several = len(result.objectives) > 1
        opt.attrs["objective"] = np.atleast_1d(result.objective) if several else result.objective
        opt.attrs["objective_name"] = (json.dumps(list(result.objectives)) if several
                                       else result.objectives[0])
        opt.attrs["objective_units"] = json.dumps([METRIC_UNITS[m] for m in result.objectives])
        opt.attrs["constraints"] = json.dumps([c.as_dict() for c in result.constraints])
        for metric, value in result.constraint_values.items():
            opt.attrs["constraint_" + metric] = value
        opt.attrs["method"] = result.method
        opt.attrs["seed"] = result.seed
        opt.attrs["index"] = result.index
        opt.attrs["success"] = result.success
        opt.attrs["polished"] = result.polished
        opt.attrs["message"] = result.message
        opt.attrs["variable_units"] = json.dumps({k: VARIABLE_UNITS[k] for k in result.keys})
        opt.attrs["bounds"] = json.dumps({k: list(b) for k, b in result.bounds.items()})
        designs = f.create_group("designs")
        var = designs.create_group("variables", track_order=True)
        for j, key in enumerate(result.keys):
            var.create_dataset(key, data=result.designs[:, j]).attrs["units"] = \
                VARIABLE_UNITS[key]
        met = designs.create_group("metrics", track_order=True)
        for j, metric in enumerate(result.metrics):
            met.create_dataset(metric, data=result.values[:, j]).attrs["units"] = \
                METRIC_UNITS[metric]
        designs.create_dataset("status", data=result.status)
        designs.create_dataset("feasible", data=result.feasible)
        designs.create_dataset("batch", data=result.batch)
        hist = f.create_group("history")
        hist.create_dataset("phase", data=np.array(result.phases, dtype="S"))
        hist.create_dataset("best", data=result.convergence)
        f.create_group("front").create_dataset("index", data=result.front)
    return path


def read_optimum(path):
    """Read a file written by :func:`write_optimum`.

    Returns
    -------
    result : OptimizationResult
    vehicle : Vehicle
        The base car.
    road : Road or None
    attrs : dict
        The root attributes (scenario text, versions, settings).
    """
    import h5py

    from halfcar.analysis.optimize import Constraint, OptimizationResult
    from halfcar.model.vehicle import Vehicle

    path = Path(path)
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT or _plain(f.attrs.get("kind")) != KIND:
            raise ValueError(f"{path}: not a halfcar optimisation file (kind "
                             f"{_plain(f.attrs.get('kind'))!r}, expected {KIND!r})")
        attrs = {k: _plain(v) for k, v in f.attrs.items()}
        base = {k[5:]: v for k, v in attrs.items() if k.startswith("base_")}
        for key in list(base):
            if key == "road" or key.endswith(("_wheel", "_bump_stop", "_damper")):
                base[key] = json.loads(base[key])
        vehicle = Vehicle(base["mass"], base["a1"], base["a2"], _suspension(base, "front"),
                          _suspension(base, "rear"), dynamic_index=base["dynamic_index"])
        road = _read_road(base["road"], f)
        o = {k: _plain(v) for k, v in f["optimum"].attrs.items()}
        bounds = {k: tuple(b) for k, b in json.loads(o["bounds"]).items()}
        keys = tuple(bounds)
        name = o["objective_name"]
        objectives = tuple(json.loads(name)) if name.startswith("[") else (name,)
        constraints = tuple(Constraint(c["metric"], c.get("min", -math.inf),
                                       c.get("max", math.inf))
                            for c in json.loads(o["constraints"]))
        metrics = tuple(f["designs/metrics"])
        designs = np.column_stack([f["designs/variables"][k][()] for k in keys]) \
            if keys else np.zeros((0, 0))
        values = np.column_stack([f["designs/metrics"][m][()] for m in metrics])
        objective = o["objective"]
        objective = np.asarray(objective, dtype=float) if len(objectives) > 1 else float(objective)
        settings = {k: attrs[k] for k in ("speed", "duration", "skip", "event_window",
                                          "residual_window", "peak_band",
                                          "keep_damping_ratio", "maxiter", "popsize", "tol",
                                          "polish")}
        seat = attrs["seat_position"]
        settings["seat_position"] = None if not math.isfinite(seat) else seat
        result = OptimizationResult(
            variables={k: float(o[k]) for k in keys}, objective=objective,
            objectives=objectives, constraints=constraints,
            constraint_values={c.metric: float(o["constraint_" + c.metric])
                               for c in constraints},
            bounds=bounds, method=o["method"], seed=int(o["seed"]), designs=designs,
            metrics=metrics, values=values, status=f["designs/status"][()],
            feasible=f["designs/feasible"][()].astype(bool), batch=f["designs/batch"][()],
            phases=tuple(p.decode() for p in f["history/phase"][()]),
            convergence=f["history/best"][()], index=int(o["index"]),
            front=f["front/index"][()].astype(np.int64), polished=bool(o["polished"]),
            success=bool(o["success"]), message=o["message"],
            seconds=float(attrs.get("seconds", math.nan)), settings=settings)
    return result, vehicle, road, attrs
