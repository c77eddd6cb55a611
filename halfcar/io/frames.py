"""Data out: results as pandas DataFrames, xarray Datasets and CSV files.

pandas and xarray are an optional extra (``pip install 'halfcar[data]'``),
imported only inside :func:`result_to_pandas`, :func:`result_to_xarray` and
:func:`sweep_to_xarray`; the CSV writers (``halfcar export``) need neither.

Every table holds the same outputs, named and in the units of the results
file (:mod:`halfcar.io.hdf5`), SI throughout:

* a run (:class:`~halfcar.simulation.result.SimulationResult`), per output
  time ``t`` (s): the body (``front``, ``rear``, ``bounce``, ``pitch``, their
  velocities and accelerations), the road (``road_front``, ``road_rear`` and
  their rates), and per axle the dampers (``damper_velocity``,
  ``damper_force``, ``damper_branch``), the suspension
  (``suspension_deflection``, ``spring_force``) and, where the car has them,
  ``wheel``, ``wheel_velocity``, ``tyre_force``, ``contact`` and
  ``bump_stop_force``. A per-axle output is one (T, 2) variable on the
  ``axle`` dimension in xarray, and two columns ``<name>_front`` and
  ``<name>_rear`` in pandas and CSV;
* its exact switching events (time, axle, branch, element) and extrema
  (axle, time, value, kind) as separate tables;
* a sweep (:class:`~halfcar.analysis.sweep.SweepResult`): each metric grid,
  ``status`` and ``flags`` over (third axis, stiffness ratio, speed).

xarray layout of a run (:func:`result_to_xarray`)::

    dims    t (T), axle (2: "front", "rear"), event (E), extremum (X)
    coords  t (s), axle; event_axle (event); extremum_axle (extremum)
    vars    front, rear, ... (t); damper_velocity, ... (t, axle)
            event_time (s), event_branch, event_element        (event)
            extremum_time (s), extremum_value (m), extremum_kind (extremum)
    attrs   the run's resolved parameters, as the case group's attributes
            of the results file (nested ones as JSON text), branch_names (JSON)

The extrema of both axles share one ``extremum`` dimension (the two axles
have different numbers of extrema): the front's in time order, then the
rear's, told apart by the ``extremum_axle`` coordinate, e.g.
``ds.extremum_time.where(ds.extremum_axle == "rear", drop=True)``. Every
variable and coordinate has a ``units`` attribute (``"-"`` for labels and
plain numbers) and a ``long_name``.
"""

import csv
import importlib
import json
import math
from pathlib import Path

import numpy as np

AXLES = ("front", "rear")

#: Per-time outputs of a run: name -> (units, long name).
SERIES = {
    "front": ("m", "body heave at the front axle (up, from static equilibrium)"),
    "rear": ("m", "body heave at the rear axle (up, from static equilibrium)"),
    "bounce": ("m", "body heave at the centre of gravity"),
    "pitch": ("rad", "body pitch (x2 - x1) / l, positive nose down"),
    "road_front": ("m", "road height under the front wheel"),
    "road_rear": ("m", "road height under the rear wheel"),
    "front_velocity": ("m/s", "body heave rate at the front axle"),
    "rear_velocity": ("m/s", "body heave rate at the rear axle"),
    "road_front_rate": ("m/s", "road height rate under the front wheel (after a jump)"),
    "road_rear_rate": ("m/s", "road height rate under the rear wheel (after a jump)"),
    "front_acceleration": ("m/s^2", "body heave acceleration at the front axle"),
    "rear_acceleration": ("m/s^2", "body heave acceleration at the rear axle"),
    "bounce_acceleration": ("m/s^2", "body heave acceleration at the centre of gravity"),
    "pitch_acceleration": ("rad/s^2", "body pitch acceleration"),
}
#: Per-axle outputs, (T, 2) [front, rear]: name -> (units, long name).
#: Those from ``wheel`` on exist only where the car has the part.
PAIRS = {
    "damper_velocity": ("m/s", "damper velocity x' - y', > 0 in extension"),
    "damper_force": ("N", "damper force, > 0 in extension"),
    "damper_branch": ("index into branch_names", "active damper branch"),
    "suspension_deflection": ("m", "body minus wheel (or road), > 0 extended from static"),
    "spring_force": ("N", "spring force change from static"),
    "wheel": ("m", "wheel heave"),
    "wheel_velocity": ("m/s", "wheel heave rate"),
    "tyre_force": ("N", "total tyre force, compressive > 0, static load included"),
    "contact": ("bool", "whether the tyre touches the road"),
    "bump_stop_force": ("N", "bump-stop force, along the deflection"),
}
#: Units of the sweep metrics (:data:`halfcar.analysis.sweep.METRICS`) and
#: their long names; a metric not listed here gets ``"-"``.
SWEEP_METRICS = {
    "sync_height_error": ("-", "|x1 - x2| / h at the front's third peak"),
    "sync_time_error": ("s", "front third peak time minus the rear's (t3f - t3r)"),
    "residual_pitch_rms": ("-", "RMS of pitch / (h / l) after the front's third peak"),
    "event_pitch_rms": ("-", "RMS of |pitch| / (h / l) after the rear input"),
    "event_pitch_peak": ("-", "peak of |pitch| / (h / l) after the rear input"),
    "third_peak_time": ("s", "time of the front's third peak"),
}
#: The sweep's third axes, their units and long names.
THIRD_AXES = {
    "dynamic_index": ("-", "dynamic index r^2 / (a1 a2)"),
    "zeta": ("-", "damping ratio of both dampers (extension)"),
    "epsilon": ("-", "a1 / l"),
}
EXTREMUM_KIND_UNITS = "+1 max, -1 min"


def _need(module, method):
    """Import an optional package, or say which extra provides it."""
    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise ImportError(f"halfcar: {method} needs {module}: "
                          f"pip install 'halfcar[data]'") from err


# ---- what a run holds, without pandas or xarray ----

def result_outputs(res):
    """The per-time outputs of ``res``: ``(series, pairs)``, dicts of name
    to array, (T,) and (T, 2), in the order of :data:`SERIES` and
    :data:`PAIRS` (outputs the car does not have are left out)."""
    series = {name: np.asarray(getattr(res, name)) for name in SERIES}
    pairs = {}
    for name in PAIRS:
        value = getattr(res, name)
        if value is not None:
            pairs[name] = np.asarray(value)
    return series, pairs


def result_columns(res):
    """The per-time outputs as flat columns: dict of column name to
    ``(units, array (T,))``, the index ``t`` first; a per-axle output gives
    ``<name>_front`` and ``<name>_rear``."""
    series, pairs = result_outputs(res)
    columns = {"t": ("s", np.asarray(res.t))}
    for name, value in series.items():
        columns[name] = (SERIES[name][0], value)
    for name, value in pairs.items():
        for i, axle in enumerate(AXLES):
            columns[f"{name}_{axle}"] = (PAIRS[name][0], value[:, i])
    return columns


def _parameters(res):
    """The run's resolved parameters, as :func:`halfcar.io.hdf5.run_parameters`."""
    from halfcar.io.hdf5 import run_parameters

    return run_parameters(res.vehicle, res.road, res.speed, res.duration, res.dt)


def _branch_names(res):
    return {axle: list(res.branch_names[i]) for i, axle in enumerate(AXLES)}


def _extrema_order(res):
    """The outputs with extrema: front, rear, then any other (file order)."""
    return [o for o in AXLES if o in res.extrema] + [o for o in res.extrema if o not in AXLES]


# ---- pandas ----

def result_to_pandas(res):
    """A run as a pandas DataFrame, one row per output time.

    Parameters
    ----------
    res : SimulationResult

    Returns
    -------
    pandas.DataFrame
        Index ``t`` (s); columns as :func:`result_columns` (SI; per-axle
        outputs as ``<name>_front`` and ``<name>_rear``, e.g.
        ``damper_velocity_front``; ``damper_branch_*`` int, ``contact_*``
        bool). ``df.attrs``: ``units`` (column, and ``t``, to units),
        ``speed`` (m/s), ``duration`` (s), ``dt`` (s), ``wheelbase_delay``
        (s), ``road`` (dict of its parameters), ``vehicle`` (dict of the
        car's resolved parameters, SI, as the results file stores them),
        ``branch_names`` (``{"front": [...], "rear": [...]}``: the names of
        the ``damper_branch`` indices). The events and extrema are not rows
        of this table: see ``res.events``, ``res.extrema`` or
        :func:`result_to_xarray`.

    Raises
    ------
    ImportError
        Without pandas (``pip install 'halfcar[data]'``).
    """
    pd = _need("pandas", "to_pandas()")
    columns = result_columns(res)
    t_units, t = columns.pop("t")
    df = pd.DataFrame({name: value for name, (_, value) in columns.items()},
                      index=pd.Index(t, name="t"))
    params = json.loads(json.dumps(_parameters(res)))  # plain lists and dicts, as read back
    road = params.pop("road")
    inputs = {key: params.pop(key) for key in ("speed", "duration", "dt")}
    df.attrs.update({
        "units": {"t": t_units, **{name: unit for name, (unit, _) in columns.items()}},
        **inputs, "wheelbase_delay": res.wheelbase_delay, "road": road, "vehicle": params,
        "branch_names": _branch_names(res)})
    return df


# ---- xarray ----

def _attrs_flat(params):
    """Parameters as netCDF-safe attributes: nested ones as JSON text (as
    in the results file)."""
    return {k: (json.dumps(v, sort_keys=True) if isinstance(v, dict) else v)
            for k, v in params.items()}


def _strings(values):
    return np.array(list(values), dtype=str) if len(values) else np.array([], dtype="<U1")


def result_to_xarray(res):
    """A run as an xarray Dataset (layout in the module docstring).

    Parameters
    ----------
    res : SimulationResult

    Returns
    -------
    xarray.Dataset
        Dimensions ``t``, ``axle`` (``["front", "rear"]``), ``event`` and
        ``extremum``; every output as a variable, (t) or (t, axle), with
        ``units`` and ``long_name`` attributes; the run's parameters as
        dataset attributes. The per-time variables, their units and the
        parameters are those of the case group of a results file, which
        ``xarray.open_dataset(path, group="cases/<name>", engine="h5netcdf")``
        opens with the same dimensions (``spring_force``, the events and
        the extrema are only here). ``ds.to_netcdf(path, engine="h5netcdf")``
        writes it.

    Raises
    ------
    ImportError
        Without xarray (``pip install 'halfcar[data]'``).
    """
    xr = _need("xarray", "to_xarray()")
    series, pairs = result_outputs(res)
    data = {}
    for name, value in series.items():
        unit, long = SERIES[name]
        data[name] = (("t",), value, {"units": unit, "long_name": long})
    for name, value in pairs.items():
        unit, long = PAIRS[name]
        attrs = {"units": unit, "long_name": long}
        if name == "damper_branch":
            attrs["branch_names"] = json.dumps(_branch_names(res))
        data[name] = (("t", "axle"), value, attrs)
    events = res.events
    data["event_time"] = (("event",), np.array([e.time for e in events], dtype=float),
                          {"units": "s", "long_name": "exact switching time"})
    data["event_branch"] = (("event",), _strings([e.branch for e in events]),
                            {"units": "-", "long_name": "branch entered"})
    data["event_element"] = (("event",), _strings([e.element for e in events]),
                             {"units": "-", "long_name": "switching element (damper, "
                              "tyre, bump stop)"})
    outputs = _extrema_order(res)
    ex = [res.extrema[o] for o in outputs]
    cat = lambda part, dtype: (np.concatenate([np.asarray(getattr(e, part)) for e in ex])
                               if ex else np.array([], dtype=dtype))
    data["extremum_time"] = (("extremum",), cat("time", float),
                             {"units": "s", "long_name": "exact extremum time"})
    data["extremum_value"] = (("extremum",), cat("value", float),
                              {"units": "m", "long_name": "heave at the extremum"})
    data["extremum_kind"] = (("extremum",), cat("kind", np.int64),
                             {"units": EXTREMUM_KIND_UNITS, "long_name": "maximum or minimum"})
    coords = {
        "t": (("t",), np.asarray(res.t), {"units": "s", "long_name": "output time"}),
        "axle": (("axle",), np.array(AXLES), {"units": "-", "long_name": "axle"}),
        "event_axle": (("event",), _strings([e.axle for e in events]),
                       {"units": "-", "long_name": "axle of the switching element"}),
        "extremum_axle": (("extremum",), _strings([o for o, e in zip(outputs, ex)
                                                   for _ in range(len(e))]),
                          {"units": "-", "long_name": "output of the extremum"}),
    }
    attrs = _attrs_flat(_parameters(res))
    attrs["branch_names"] = json.dumps(res.branch_names)
    return xr.Dataset(data, coords=coords, attrs=attrs)


def sweep_to_xarray(sweep):
    """A sweep's grids as an xarray Dataset.

    Parameters
    ----------
    sweep : SweepResult

    Returns
    -------
    xarray.Dataset
        Dimensions ``(third, "stiffness_ratio", "speed")`` as the sweep
        stores its grids (N3, K, S): the third is named after the third
        axis (``dynamic_index``, ``zeta`` or ``epsilon``, its values as the
        coordinate) or, without one, ``design`` (length 1, coordinate
        ``[0]``). Coordinates ``speed`` (m/s) and ``stiffness_ratio`` (-,
        k2/k1); variables: each metric (units as :data:`SWEEP_METRICS`),
        ``status`` (0: the integrator ran) and ``flags`` (bit mask of what
        could not be evaluated, with CF ``flag_masks`` and
        ``flag_meanings``). Attributes: the base car and road as
        ``base_<parameter>`` (as a sweep file's root), ``duration``,
        ``event_window``, ``residual_window`` (s), ``peak_band``
        (fraction of h), ``keep_damping_ratio`` (0 or 1), ``seconds``
        (wall time) and ``third_name`` (``""`` without a third axis).

    Raises
    ------
    ImportError
        Without xarray (``pip install 'halfcar[data]'``).
    """
    xr = _need("xarray", "to_xarray()")
    from halfcar.core import metrics as core_metrics
    from halfcar.io.hdf5 import run_parameters

    third, third_coord = _third_axis(sweep)
    dims = (third, "stiffness_ratio", "speed")
    data = {}
    for name, grid in sweep.metrics.items():
        unit, long = SWEEP_METRICS.get(name, ("-", name))
        data[name] = (dims, np.asarray(grid), {"units": unit, "long_name": long})
    data["status"] = (dims, np.asarray(sweep.status),
                      {"units": "-", "long_name": "integrator status (0: ran)"})
    bits = ("NO_FRONT_THIRD_PEAK", "NO_REAR_THIRD_PEAK", "RESIDUAL_PAST_END", "EVENT_PAST_END",
            "REAR_INPUT_PAST_END")
    data["flags"] = (dims, np.asarray(sweep.flags), {
        "units": "-", "long_name": "what could not be evaluated (bit mask)",
        "flag_masks": np.array([getattr(core_metrics, b) for b in bits], dtype=np.int64),
        "flag_meanings": " ".join(b.lower() for b in bits)})
    coords = {
        third: third_coord,
        "stiffness_ratio": (("stiffness_ratio",), np.asarray(sweep.stiffness_ratios),
                            {"units": "-", "long_name": "rear / front stiffness k2 / k1"}),
        "speed": (("speed",), np.asarray(sweep.speeds),
                  {"units": "m/s", "long_name": "forward speed"}),
    }
    attrs = {}
    for key, value in run_parameters(sweep.vehicle, sweep.road, math.nan, sweep.duration,
                                     math.nan).items():
        if key not in ("speed", "dt"):
            attrs["base_" + key] = json.dumps(value, sort_keys=True) if isinstance(
                value, dict) else value
    attrs.update(duration=float(sweep.duration), event_window=float(sweep.event_window),
                 residual_window=float(sweep.residual_window),
                 peak_band=float(sweep.peak_band),
                 keep_damping_ratio=int(bool(sweep.keep_damping_ratio)),
                 seconds=float(sweep.seconds), third_name=sweep.third_name or "")
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _third_axis(sweep):
    """The name of the sweep's third dimension and its coordinate."""
    if sweep.third_name:
        unit, long = THIRD_AXES.get(sweep.third_name, ("-", sweep.third_name))
        return sweep.third_name, ((sweep.third_name,), np.asarray(sweep.third_values),
                                  {"units": unit, "long_name": long})
    n = np.asarray(sweep.third_values).size
    return "design", (("design",), np.arange(n, dtype=np.int64),
                      {"units": "-", "long_name": "no third axis"})


# ---- CSV (no pandas) ----

def _cells(array):
    array = np.asarray(array)
    if array.dtype.kind == "b":
        return ["1" if v else "0" for v in array.tolist()]
    if array.dtype.kind in "iu":
        return [str(v) for v in array.tolist()]
    if array.dtype.kind == "f":
        return [repr(v) for v in array.tolist()]
    return [str(v) for v in array.tolist()]


def _write_csv(path, header, columns):
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(zip(*[_cells(c) for c in columns]) if columns else [])


def csv_header(name, unit, res=None):
    """A CSV column header ``name (unit)``; a damper branch lists its
    branches by index, contact says what 1 means."""
    if name.startswith("damper_branch_") and res is not None:
        axle = name[len("damper_branch_"):]
        names = res.branch_names[AXLES.index(axle)]
        return f"{name} (index: " + "; ".join(f"{i} {b}" for i, b in enumerate(names)) + ")"
    if name.startswith("contact_"):
        return f"{name} (1 contact; 0 airborne)"
    return f"{name} ({unit})"


def case_csv_names(case):
    """The CSV files of one case: ``(<case>.csv, <case>-events.csv, <case>-extrema.csv)``."""
    return f"{case}.csv", f"{case}-events.csv", f"{case}-extrema.csv"


def write_case_csv(folder, case, res):
    """Write a run's three CSV files into ``folder`` (:func:`case_csv_names`).

    ``<case>.csv``: one row per output time, columns as
    :func:`result_columns` with headers ``name (unit)``, e.g. ``t (s)``,
    ``front (m)``, ``damper_force_rear (N)``; floats written exactly
    (shortest round-trip text), ints as ints, ``contact_*`` as 1/0.
    ``<case>-events.csv``: ``time (s), axle, branch, element``, in time
    order. ``<case>-extrema.csv``: ``axle, time (s), value (m), kind (+1 max;
    -1 min)``, the front's in time order, then the rear's.

    Returns the paths written.
    """
    folder = Path(folder)
    main, events, extrema = (folder / n for n in case_csv_names(case))
    columns = result_columns(res)
    _write_csv(main, [csv_header(n, u, res) for n, (u, _) in columns.items()],
               [v for _, v in columns.values()])
    ev = res.events
    _write_csv(events, ["time (s)", "axle", "branch", "element"],
               [np.array([e.time for e in ev], dtype=float), [e.axle for e in ev],
                [e.branch for e in ev], [e.element for e in ev]])
    outputs = _extrema_order(res)
    axle, time, value, kind = [], [], [], []
    for o in outputs:
        e = res.extrema[o]
        axle += [o] * len(e)
        time += np.asarray(e.time, dtype=float).tolist()
        value += np.asarray(e.value, dtype=float).tolist()
        kind += np.asarray(e.kind).astype(np.int64).tolist()
    _write_csv(extrema, ["axle", "time (s)", "value (m)", "kind (+1 max; -1 min)"],
               [axle, np.array(time, dtype=float), np.array(value, dtype=float),
                np.array(kind, dtype=np.int64)])
    return [main, events, extrema]


def sweep_csv_names(sweep):
    """The CSV files of a sweep: one per metric, then ``status.csv``, ``flags.csv``."""
    return [f"{name}.csv" for name in sweep.metrics] + ["status.csv", "flags.csv"]


def write_sweep_csv(folder, sweep):
    """Write a sweep's grids into ``folder``, one long-form CSV per grid.

    ``<metric>.csv`` for each metric, ``status.csv`` and ``flags.csv``:
    columns ``speed (m/s)``, ``stiffness_ratio (-)``, then the third axis
    (``<name> (-)``; no column without a third axis), then the value
    (``<metric> (<unit>)``); one row per design, in the grids' order (third
    axis slowest, speed fastest).

    Returns the paths written.
    """
    folder = Path(folder)
    n3, k, s = np.asarray(sweep.status).shape
    third, ratio, speed = np.meshgrid(np.arange(n3), np.asarray(sweep.stiffness_ratios),
                                      np.asarray(sweep.speeds), indexing="ij")
    keys = [speed.ravel(), ratio.ravel()]
    head = ["speed (m/s)", "stiffness_ratio (-)"]
    if sweep.third_name:
        keys.append(np.asarray(sweep.third_values, dtype=float)[third.ravel()])
        head.append(f"{sweep.third_name} ({THIRD_AXES.get(sweep.third_name, ('-',))[0]})")
    grids = [(name, SWEEP_METRICS.get(name, ("-",))[0], grid)
             for name, grid in sweep.metrics.items()]
    grids += [("status", "0 ran", sweep.status), ("flags", "bit mask", sweep.flags)]
    paths = []
    for (name, unit, grid), file in zip(grids, sweep_csv_names(sweep)):
        path = folder / file
        _write_csv(path, head + [f"{name} ({unit})"], keys + [np.asarray(grid).ravel()])
        paths.append(path)
    return paths


def evaluation_to_pandas(evaluation):
    """A DataFrame of an :class:`~halfcar.analysis.evaluate.Evaluation`: one
    row per design, its variables, its metrics and its status (needs pandas)."""
    pd = _need("pandas", "Evaluation.to_pandas()")
    columns = {k: np.asarray(v) for k, v in evaluation.variables.items()}
    columns.update({m: evaluation.values[:, j] for j, m in enumerate(evaluation.metrics)})
    columns["status"] = evaluation.status
    return pd.DataFrame(columns)
