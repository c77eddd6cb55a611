"""Data out (halfcar/io/frames.py): pandas and xarray round trips against
the HDF5 results file, the file opened by xarray with named dimensions,
the case order of a file, and the messages without the optional packages.

The runs are those of the HDF5 round trip (a 4-DOF car with wheels, bump
stops and a multi-slope damper over a pothole, so that every optional
output and every element kind is there; a 2-DOF car over a bump), shorter.
Every value is compared with the file's datasets exactly (``array_equal``,
NaN equal to NaN), no tolerance.
"""

import json
import math
import sys

import h5py
import numpy as np
import pytest

import halfcar as hc
from halfcar.analysis.chart_check import check_chart
from halfcar.analysis.sweep import sweep
from halfcar.io import frames
from halfcar.io.frames import result_to_pandas, result_to_xarray, sweep_to_xarray
from halfcar.io.hdf5 import read_results, read_sweep, write_results, write_sweep

from .test_hdf5_round_trip import A1, A2, MASS, POTHOLE, four_dof_car, same, two_dof_car

# The test extra installs them (a missing one is a failure, not a skip).
import h5netcdf  # noqa: E402,F401
import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402

SERIES = ("front", "rear", "bounce", "pitch", "road_front", "road_rear", "front_velocity",
          "rear_velocity", "road_front_rate", "road_rear_rate", "front_acceleration",
          "rear_acceleration", "bounce_acceleration", "pitch_acceleration")
PAIRS_2DOF = ("damper_velocity", "damper_force", "damper_branch", "suspension_deflection",
              "spring_force")
PAIRS_4DOF = PAIRS_2DOF + ("wheel", "wheel_velocity", "tyre_force", "contact",
                           "bump_stop_force")
UNITS = {"front": "m", "rear": "m", "bounce": "m", "pitch": "rad", "road_front": "m",
         "road_rear": "m", "front_velocity": "m/s", "rear_velocity": "m/s",
         "road_front_rate": "m/s", "road_rear_rate": "m/s", "front_acceleration": "m/s^2",
         "rear_acceleration": "m/s^2", "bounce_acceleration": "m/s^2",
         "pitch_acceleration": "rad/s^2", "damper_velocity": "m/s", "damper_force": "N",
         "damper_branch": "index into branch_names", "suspension_deflection": "m",
         "spring_force": "N", "wheel": "m", "wheel_velocity": "m/s", "tyre_force": "N",
         "contact": "bool", "bump_stop_force": "N"}
#: Outputs of a result that the file does not store (derived on reading).
NOT_IN_FILE = {"spring_force"}


@pytest.fixture(scope="module")
def runs():
    car4, _ = four_dof_car()
    pothole = hc.simulate(car4, hc.Profile(*POTHOLE), 30 / 3.6, 1.0, 1e-3)
    bump = hc.simulate(two_dof_car(), hc.Bump(0.05, 0.6, at=0.4, segments=64), 8.0, 1.5, 2e-3)
    return [("pothole", pothole, pothole.metrics()), ("bump", bump, bump.metrics())]


@pytest.fixture(scope="module")
def results_file(runs, tmp_path_factory):
    path = tmp_path_factory.mktemp("frames") / "r.h5"
    write_results(path, "# scenario\n", "frames", runs)
    return path


def pairs_of(name):
    return PAIRS_4DOF if name == "pothole" else PAIRS_2DOF


def test_the_runs_have_every_output(runs):
    pothole, bump = runs[0][1], runs[1][1]
    assert all(getattr(pothole, k) is not None for k in PAIRS_4DOF)
    assert all(getattr(bump, k) is None for k in set(PAIRS_4DOF) - set(PAIRS_2DOF))
    assert {e.element for e in pothole.events} == {"damper", "tyre", "bump stop"}


# ---- pandas ----

@pytest.mark.parametrize("name", ["pothole", "bump"])
def test_pandas_columns_are_the_files_datasets(results_file, runs, name):
    back = read_results(results_file).cases[name]
    df = result_to_pandas(back)
    expected = list(SERIES) + [f"{p}_{a}" for p in pairs_of(name) for a in ("front", "rear")]
    assert list(df.columns) == expected
    assert df.index.name == "t"
    with h5py.File(results_file, "r") as f:
        g = f["cases"][name]
        assert same(df.index.to_numpy(), g["t"][()])
        for key in SERIES:
            assert same(df[key].to_numpy(), g[key][()]), key
            assert df.attrs["units"][key] == g[key].attrs["units"] == UNITS[key]
        for key in pairs_of(name):
            stored = g[key][()] if key not in NOT_IN_FILE else getattr(back, key)
            for i, axle in enumerate(("front", "rear")):
                column = f"{key}_{axle}"
                assert same(df[column].to_numpy(), stored[:, i]), column
                assert df.attrs["units"][column] == UNITS[key]
                if key not in NOT_IN_FILE:
                    assert g[key].attrs["units"] == UNITS[key]
        assert df.attrs["units"]["t"] == "s"
        assert set(df.attrs["units"]) == {"t", *expected}
        for key in ("speed", "duration", "dt"):
            assert df.attrs[key] == g.attrs[key]
        params = read_results(results_file).parameters[name]
        assert df.attrs["road"] == params["road"]
        assert df.attrs["vehicle"] == {k: v for k, v in params.items()
                                       if k not in ("speed", "duration", "dt", "road")}
        assert df.attrs["wheelbase_delay"] == back.wheelbase_delay
        assert df.attrs["branch_names"] == {
            axle: list(b) for axle, b in zip(("front", "rear"),
                                             json.loads(g.attrs["branch_names"]))}
    assert df["damper_branch_front"].dtype.kind == "i"
    if name == "pothole":
        assert df["contact_rear"].dtype == bool and not df["contact_front"].all()


@pytest.mark.parametrize("name", ["pothole", "bump"])
def test_pandas_of_the_run_and_of_the_file_are_identical(results_file, runs, name):
    res = dict((n, r) for n, r, _ in runs)[name]
    mine = result_to_pandas(res)
    theirs = result_to_pandas(read_results(results_file).cases[name])
    pd.testing.assert_frame_equal(mine, theirs, check_exact=True)
    assert mine.attrs == theirs.attrs


def test_pandas_frame_does_not_alias_the_result(runs):
    res = runs[1][1]
    df = result_to_pandas(res)
    before = res.front.copy()
    df.loc[df.index[0], "front"] = 123.0
    assert same(res.front, before)


# ---- xarray: the results file itself ----

@pytest.mark.parametrize("name", ["pothole", "bump"])
def test_xarray_opens_a_case_with_named_dimensions(results_file, runs, name):
    res = dict((n, r) for n, r, _ in runs)[name]
    with xr.open_dataset(results_file, group=f"cases/{name}", engine="h5netcdf") as ds:
        assert dict(ds.sizes) == {"t": res.t.size, "axle": 2}
        assert "t" in ds.coords and ds.indexes["t"].equals(pd.Index(res.t, name="t"))
        assert ds["t"].attrs["units"] == "s"
        assert list(ds["axle"].values) == ["front", "rear"] and "axle" in ds.coords
        expected = {*SERIES, *pairs_of(name)} - NOT_IN_FILE
        assert set(ds.data_vars) == expected
        for key in SERIES:
            assert ds[key].dims == ("t",), key
            assert same(ds[key].values, getattr(res, key)), key
            assert ds[key].attrs["units"] == UNITS[key]
        for key in set(pairs_of(name)) - NOT_IN_FILE:
            assert ds[key].dims == ("t", "axle"), key
            assert same(ds[key].values, np.asarray(getattr(res, key))), key
            assert ds[key].attrs["units"] == UNITS[key]
        assert same(ds["damper_force"].sel(axle="rear").values, res.damper_force[:, 1])
        # The case's parameters and metrics come as the dataset's attributes.
        assert ds.attrs["speed"] == res.speed and "metric_residual_pitch_rms" in ds.attrs


def test_file_scales_attach_to_every_time_series(results_file):
    with h5py.File(results_file, "r") as f:
        for name in ("pothole", "bump"):
            g = f["cases"][name]
            assert g["t"].is_scale and g["axle"].is_scale
            assert [s.decode() if isinstance(s, bytes) else s for s in g["axle"][()]] == \
                ["front", "rear"]
            n = g["t"].shape[0]
            for key, ds in g.items():
                if not isinstance(ds, h5py.Dataset) or key in ("t", "axle"):
                    continue
                assert ds.shape[0] == n, key
                assert ds.dims[0][0] == g["t"], key
                if ds.ndim == 2:
                    assert ds.dims[1][0] == g["axle"], key


def test_the_cases_keep_the_scenario_order(runs, tmp_path):
    """h5py lists a group's members alphabetically unless the group tracks
    creation order; the cases group does."""
    order = ["zeta", "alpha", "mid"]
    named = [(n, r, m) for n, (_, r, m) in zip(order, runs + runs[:1])]
    path = write_results(tmp_path / "o.h5", "", "order", named)
    assert list(read_results(path).cases) == order
    assert list(read_results(path).metrics) == order
    with h5py.File(path, "r") as f:
        assert list(f["cases"]) == order


# ---- xarray: from a result ----

@pytest.mark.parametrize("name", ["pothole", "bump"])
def test_xarray_of_a_result_matches_the_file(results_file, runs, name):
    back = read_results(results_file).cases[name]
    ds = result_to_xarray(back)
    res = dict((n, r) for n, r, _ in runs)[name]
    xr.testing.assert_identical(ds, result_to_xarray(res))
    assert dict(ds.sizes) == {"t": back.t.size, "axle": 2, "event": len(back.events),
                              "extremum": len(back.extrema["front"]) + len(back.extrema["rear"])}
    with xr.open_dataset(results_file, group=f"cases/{name}", engine="h5netcdf") as f:
        series = {k for k, v in ds.data_vars.items() if "t" in v.dims}
        assert series == {*SERIES, *pairs_of(name)}
        assert series - NOT_IN_FILE == set(f.data_vars)
        for key in f.data_vars:
            assert ds[key].dims == f[key].dims, key
            assert same(ds[key].values, f[key].values), key
            assert ds[key].attrs["units"] == f[key].attrs["units"], key
        for coord in ("t", "axle"):
            assert same(ds[coord].values, f[coord].values)
            assert ds[coord].attrs["units"] == f[coord].attrs["units"]
        # The run's parameters: the case group's attributes, without the metrics.
        assert set(ds.attrs) == {k for k in f.attrs if not k.startswith("metric_")}
        for key, value in ds.attrs.items():
            assert same(value, f.attrs[key]), key
    for key in ds.variables:
        assert "units" in ds[key].attrs and "long_name" in ds[key].attrs, key
    assert same(ds["spring_force"].values, back.spring_force)
    assert json.loads(ds["damper_branch"].attrs["branch_names"]) == {
        "front": list(back.branch_names[0]), "rear": list(back.branch_names[1])}


@pytest.mark.parametrize("name", ["pothole", "bump"])
def test_xarray_events_and_extrema_match_the_file(results_file, name):
    ds = result_to_xarray(read_results(results_file).cases[name])
    with h5py.File(results_file, "r") as f:
        g = f["cases"][name]
        assert same(ds["event_time"].values, g["events/time"][()])
        assert list(ds["event_axle"].values) == [("front", "rear")[i]
                                                 for i in g["events/axle"][()]]
        assert list(ds["event_branch"].values) == [b.decode() for b in g["events/branch"][()]]
        assert list(ds["event_element"].values) == [b.decode()
                                                    for b in g["events/element"][()]]
        assert ds["event_time"].attrs["units"] == "s"
        for axle in ("front", "rear"):
            pick = ds["extremum_axle"].values == axle
            assert pick.sum() == g[f"extrema/{axle}/time"].shape[0] > 0
            for part in ("time", "value", "kind"):
                assert same(ds[f"extremum_{part}"].values[pick], g[f"extrema/{axle}/{part}"][()])
                assert ds[f"extremum_{part}"].attrs["units"] == \
                    g[f"extrema/{axle}/{part}"].attrs["units"]
        # front's extrema first, then the rear's
        n_front = g["extrema/front/time"].shape[0]
        assert list(ds["extremum_axle"].values[:n_front]) == ["front"] * n_front
    if name == "pothole":
        assert set(ds["event_element"].values) == {"damper", "tyre", "bump stop"}


def test_xarray_dataset_writes_as_netcdf(runs, tmp_path):
    ds = result_to_xarray(runs[0][1])
    ds.to_netcdf(tmp_path / "x.nc", engine="h5netcdf")
    with xr.open_dataset(tmp_path / "x.nc", engine="h5netcdf") as back:
        back.load()
        for key in ds.variables:
            assert same(np.asarray(back[key].values, dtype=ds[key].dtype), ds[key].values), key
            assert back[key].attrs["units"] == ds[key].attrs["units"]
        assert back.attrs == ds.attrs


def test_a_run_without_events_gives_empty_dimensions(tmp_path):
    """Linear dampers never switch, and 0.2 s holds no extremum."""
    car = hc.Vehicle(MASS, A1, A2, hc.Suspension(30000.0, hc.Damper(2000.0, 2000.0)),
                     hc.Suspension(36000.0, hc.Damper(2000.0, 2000.0)), dynamic_index=1.0)
    res = hc.simulate(car, hc.Step(0.05), 8.0, 0.2, 1e-2)
    assert res.events == () and all(len(e) == 0 for e in res.extrema.values())
    ds = result_to_xarray(res)
    assert ds.sizes["event"] == 0 and ds.sizes["extremum"] == 0
    ds.to_netcdf(tmp_path / "empty.nc", engine="h5netcdf")
    paths = frames.write_case_csv(tmp_path, "empty", res)
    assert [p.read_text().count("\n") for p in paths] == [res.t.size + 1, 1, 1]


# ---- sweeps ----

@pytest.fixture(scope="module", params=["dynamic_index", None])
def swept(request, tmp_path_factory):
    mf, mr = MASS * A2 / (A1 + A2), MASS * A1 / (A1 + A2)
    k1, k2 = mf * (2 * math.pi) ** 2, mr * (2 * math.pi * 1.2) ** 2
    car = hc.Vehicle(MASS, A1, A2, hc.Suspension(k1, hc.Damper.ideal(math.sqrt(k1 * mf))),
                     hc.Suspension(k2, hc.Damper.ideal(math.sqrt(k2 * mr))), dynamic_index=1.0)
    third = ("dynamic_index", [0.9, 1.1]) if request.param else None
    result = sweep(car, hc.Bump(0.05, 0.6, at=0.4, segments=64), np.array([20.0, 45.0]) / 3.6,
                   np.array([0.9, 1.2, 1.6]), third=third, duration=6.0, event_window=1.5,
                   residual_window=1.2, peak_band=0.02, keep_damping_ratio=False)
    path = tmp_path_factory.mktemp("sweep") / "s.h5"
    write_sweep(path, "", "sweep", result, check_chart(result))
    return result, path


def test_sweep_dataset_is_the_files_grids(swept):
    result, path = swept
    back, _ = read_sweep(path)
    ds = sweep_to_xarray(back)
    third = result.third_name or "design"
    dims = (third, "stiffness_ratio", "speed")
    assert dict(ds.sizes) == dict(zip(dims, result.status.shape))
    assert set(ds.data_vars) == set(result.metrics) | {"status", "flags"}
    with h5py.File(path, "r") as f:
        for key in result.metrics:
            assert ds[key].dims == dims
            assert same(ds[key].values, f[f"metrics/{key}"][()]), key
        for key in ("status", "flags"):
            assert ds[key].dims == dims and same(ds[key].values, f[key][()]), key
        assert same(ds["speed"].values, f["axes/speed"][()])
        assert same(ds["stiffness_ratio"].values, f["axes/stiffness_ratio"][()])
        assert ds["speed"].attrs["units"] == f["axes/speed"].attrs["units"] == "m/s"
        assert ds["stiffness_ratio"].attrs["units"] == "-"
        if result.third_name:
            assert same(ds[third].values, f["axes/third"][()])
        else:
            assert same(ds["design"].values, np.array([0]))
        for key, value in ds.attrs.items():
            if key.startswith("base_"):
                assert same(value, f.attrs[key]), key
        assert {k for k in f.attrs if k.startswith("base_")} == \
            {k for k in ds.attrs if k.startswith("base_")}
    assert ds.attrs["third_name"] == (result.third_name or "")
    assert (ds.attrs["event_window"], ds.attrs["residual_window"], ds.attrs["peak_band"],
            ds.attrs["keep_damping_ratio"]) == (1.5, 1.2, 0.02, 0)
    units = {"sync_height_error": "-", "sync_time_error": "s", "residual_pitch_rms": "-",
             "event_pitch_rms": "-", "event_pitch_peak": "-", "third_peak_time": "s"}
    for key in ds.variables:
        assert "units" in ds[key].attrs, key
    for key, unit in units.items():
        assert ds[key].attrs["units"] == unit
    assert list(ds["flags"].attrs["flag_masks"]) == [1, 2, 4, 8, 16]
    assert len(ds["flags"].attrs["flag_meanings"].split()) == 5
    xr.testing.assert_identical(ds, sweep_to_xarray(result))
    assert np.isfinite(ds["sync_height_error"]).any()


def test_sweep_dataset_selects_by_coordinates(swept):
    result, _ = swept
    ds = sweep_to_xarray(result)
    got = ds["residual_pitch_rms"].sel(stiffness_ratio=1.2, speed=result.speeds[1])
    assert same(got.values, result.metrics["residual_pitch_rms"][:, 1, 1])


# ---- without the optional packages ----

@pytest.mark.parametrize("missing, call, message", [
    ("pandas", lambda r, s: result_to_pandas(r),
     "halfcar: to_pandas() needs pandas: pip install 'halfcar[data]'"),
    ("xarray", lambda r, s: result_to_xarray(r),
     "halfcar: to_xarray() needs xarray: pip install 'halfcar[data]'"),
    ("xarray", lambda r, s: sweep_to_xarray(s),
     "halfcar: to_xarray() needs xarray: pip install 'halfcar[data]'"),
], ids=["to_pandas", "to_xarray", "sweep to_xarray"])
def test_missing_package_says_which_extra(runs, swept, monkeypatch, missing, call, message):
    monkeypatch.setitem(sys.modules, missing, None)  # import fails as if not installed
    with pytest.raises(ImportError) as err:
        call(runs[1][1], swept[0])
    assert str(err.value) == message


def test_csv_helpers_need_no_pandas(runs, monkeypatch, tmp_path):
    for module in ("pandas", "xarray"):
        monkeypatch.setitem(sys.modules, module, None)
    paths = frames.write_case_csv(tmp_path, "bump", runs[1][1])
    assert [p.name for p in paths] == ["bump.csv", "bump-events.csv", "bump-extrema.csv"]
