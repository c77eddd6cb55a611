"""Results files: every dataset and every attribute, written and read back.

Runs (``write_results`` / ``read_results``) with a 4-DOF car carrying wheels,
bump stops and a multi-slope damper over a pothole (so that the wheel, tyre,
contact and bump-stop datasets exist and every kind of event happens), and a
2-DOF car over a bump; sweeps (``write_sweep`` / ``read_sweep``) over a Bump
and over a Profile with non-default metric windows, peak band, damping rule
and a third axis. The expected contents are written out here (dataset names,
units, parameter attributes from the cars' plain numbers, the package
versions from the packages themselves) and every value is compared with the
in-memory result exactly (``array_equal``, NaN equal to NaN); no tolerance.
"""

import dataclasses
import json
import math
import platform
from datetime import datetime, timedelta, timezone

import h5py
import numba
import numpy as np
import pytest
import scipy

import halfcar as hc
from halfcar._version import __version__ as HALFCAR_VERSION
from halfcar.analysis.chart_check import check_chart
from halfcar.analysis.sweep import sweep
from halfcar.io.hdf5 import read_results, read_sweep, write_results, write_sweep

SCENARIO = "# a scenario's text, stored verbatim\n[run]\nduration = 1.5\n"
MASS, A1, A2, DI = 1500.0, 1.144, 1.456, 1.1
POTHOLE = ([0.0, 2.0, 2.0, 2.6, 2.6, 20.0], [0.0, 0.0, -0.12, -0.12, 0.0, 0.0])

SERIES_UNITS = {
    "t": "s", "front": "m", "rear": "m", "bounce": "m", "pitch": "rad",
    "road_front": "m", "road_rear": "m", "front_velocity": "m/s", "rear_velocity": "m/s",
    "road_front_rate": "m/s", "road_rear_rate": "m/s", "front_acceleration": "m/s^2",
    "rear_acceleration": "m/s^2", "bounce_acceleration": "m/s^2",
    "pitch_acceleration": "rad/s^2", "damper_velocity": "m/s", "damper_force": "N",
    "suspension_deflection": "m",
}
WHEEL_UNITS = {"wheel": "m", "wheel_velocity": "m/s", "tyre_force": "N", "contact": "bool",
               "bump_stop_force": "N"}
#: Every documented attribute of a SimulationResult (halfcar/simulation/result.py).
RESULT_FIELDS = (
    "t", "front", "rear", "front_velocity", "rear_velocity", "front_acceleration",
    "rear_acceleration", "road_front", "road_rear", "road_front_rate", "road_rear_rate",
    "damper_velocity", "damper_force", "damper_branch", "events", "extrema", "vehicle", "road",
    "speed", "duration", "dt", "branch_names", "wheel", "wheel_velocity", "tyre_force",
    "contact", "bump_stop_force")
ROOT_ATTRS = {"format", "kind", "scenario", "scenario_name", "created", "halfcar_version",
              "numpy_version", "scipy_version", "numba_version", "h5py_version",
              "python_version"}


def four_dof_car():
    stop = dict(compression_travel=0.04, stiffness=2.0e5, extension_travel=0.03,
                extension_stiffness=1.0e5)
    front = hc.Suspension(32000.0, hc.MultiSlopeDamper((2600.0, 900.0), (0.2,),
                                                       (1000.0, 500.0), (0.15,)),
                          wheel=hc.Wheel(40.0, 2.0e5, 300.0), bump_stop=hc.BumpStop(**stop))
    rear = hc.Suspension(38000.0, hc.Damper(2400.0, 900.0), wheel=hc.Wheel(45.0, 2.2e5, 250.0),
                         bump_stop=hc.BumpStop(**stop))
    return hc.Vehicle(MASS, A1, A2, front, rear, dynamic_index=DI), stop


def two_dof_car():
    return hc.Vehicle(MASS, A1, A2, hc.Suspension(30000.0, hc.Damper.ideal(2200.0)),
                      hc.Suspension(36000.0, hc.Damper(2000.0, 600.0)), dynamic_index=0.9)


def expected_parameters(name):
    """The resolved parameters of each case, from the cars' plain numbers."""
    stop = dict(compression_travel=0.04, stiffness=2.0e5, extension_travel=0.03,
                extension_stiffness=1.0e5)
    if name == "pothole":
        return {
            "mass": MASS, "a1": A1, "a2": A2, "dynamic_index": DI,
            "pitch_radius": math.sqrt(DI * A1 * A2),
            "front_stiffness": 32000.0, "rear_stiffness": 38000.0,
            "front_extension": 2600.0, "front_compression": 1000.0,
            "rear_extension": 2400.0, "rear_compression": 900.0,
            "front_damper": {"extension_slopes": [2600.0, 900.0], "extension_knees": [0.2],
                             "compression_slopes": [1000.0, 500.0],
                             "compression_knees": [0.15]},
            "front_wheel": {"mass": 40.0, "tyre_stiffness": 2.0e5, "tyre_damping": 300.0},
            "rear_wheel": {"mass": 45.0, "tyre_stiffness": 2.2e5, "tyre_damping": 250.0},
            "front_bump_stop": stop, "rear_bump_stop": stop,
            "speed": 30 / 3.6, "duration": 1.5, "dt": 1e-3,
            "road": {"type": "profile", "points": 6},
        }
    return {
        "mass": MASS, "a1": A1, "a2": A2, "dynamic_index": 0.9,
        "pitch_radius": math.sqrt(0.9 * A1 * A2),
        "front_stiffness": 30000.0, "rear_stiffness": 36000.0,
        "front_extension": 2200.0, "front_compression": 0.0,
        "rear_extension": 2000.0, "rear_compression": 600.0,
        "speed": 8.0, "duration": 2.5, "dt": 2e-3,
        "road": {"type": "bump", "height": 0.05, "length": 0.6, "at": 0.4, "segments": 64},
    }


@pytest.fixture(scope="module")
def runs():
    car4, _ = four_dof_car()
    pothole = hc.simulate(car4, hc.Profile(*POTHOLE), 30 / 3.6, 1.5, 1e-3)
    bump = hc.simulate(two_dof_car(), hc.Bump(0.05, 0.6, at=0.4, segments=64), 8.0, 2.5, 2e-3)
    return [("pothole", pothole, pothole.metrics()), ("bump", bump, bump.metrics())]


def same(a, b):
    """Exactly equal values: arrays element by element (NaN equal to NaN) and
    of the same kind, else ``==``."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
            return False
        return bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def datasets(group):
    """Every dataset under ``group`` by its relative path."""
    found = {}
    group.visititems(lambda name, obj: found.__setitem__(name, obj)
                     if isinstance(obj, h5py.Dataset) else None)
    return found


def expected_datasets(res):
    """What a case group must hold, from the in-memory result."""
    out = {key: np.asarray(getattr(res, key)) for key in SERIES_UNITS}
    out["damper_branch"] = res.damper_branch
    out["axle"] = np.array([b"front", b"rear"], dtype=object)  # dimension scale of dim 1
    for key in WHEEL_UNITS:
        if getattr(res, key) is not None:
            out[key] = getattr(res, key)
    s, h = res.road.points()
    out["road_profile/distance"], out["road_profile/height"] = s, h
    out["events/time"] = np.array([e.time for e in res.events])
    out["events/axle"] = np.array([("front", "rear").index(e.axle) for e in res.events])
    out["events/branch"] = np.array([e.branch.encode() for e in res.events])
    out["events/element"] = np.array([e.element.encode() for e in res.events])
    for output in ("front", "rear"):
        ex = res.extrema[output]
        out[f"extrema/{output}/time"] = ex.time
        out[f"extrema/{output}/value"] = ex.value
        out[f"extrema/{output}/kind"] = ex.kind
    return out


def test_the_cases_exercise_every_dataset(runs):
    """The round trip below is only as good as its data: both axles differ,
    both have extrema, and every element kind switches."""
    pothole = runs[0][1]
    for _, res, _ in runs:
        assert not np.array_equal(res.front_velocity, res.rear_velocity)
        assert not np.array_equal(res.front, res.rear)
        assert len(res.extrema["front"]) and len(res.extrema["rear"])
        assert not np.array_equal(res.extrema["front"].time, res.extrema["rear"].time[
            :len(res.extrema["front"])])
    assert {e.element for e in pothole.events} == {"damper", "tyre", "bump stop"}
    assert not pothole.contact.all() and np.any(pothole.bump_stop_force != 0.0)
    assert not np.array_equal(pothole.wheel[:, 0], pothole.wheel[:, 1])


def test_results_file_holds_every_dataset_exactly(runs, tmp_path):
    path = write_results(tmp_path / "r.h5", SCENARIO, "trip", runs)
    with h5py.File(path, "r") as f:
        assert set(f) == {"cases"} and set(f["cases"]) == {"pothole", "bump"}
        for name, res, _ in runs:
            g = f["cases"][name]
            expected = expected_datasets(res)
            found = datasets(g)
            assert set(found) == set(expected), name
            for key, value in expected.items():
                assert same(found[key][()], np.asarray(value)), f"{name}/{key}"
            for key, unit in {**SERIES_UNITS, **WHEEL_UNITS}.items():
                if key in found:
                    assert found[key].attrs["units"] == unit, key
            for key in ("road_profile/distance", "road_profile/height", "extrema/front/value",
                        "extrema/rear/value"):
                assert found[key].attrs["units"] == "m"
            assert found["events/time"].attrs["units"] == "s"
            assert found["extrema/rear/time"].attrs["units"] == "s"


def test_results_file_holds_every_attribute(runs, tmp_path):
    before = datetime.now(timezone.utc).replace(microsecond=0)
    path = write_results(tmp_path / "r.h5", SCENARIO, "trip", runs)
    after = datetime.now(timezone.utc)
    with h5py.File(path, "r") as f:
        root = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        assert set(root) == ROOT_ATTRS
        assert root["format"] == "halfcar-results/1" and root["kind"] == "runs"
        assert root["scenario"] == SCENARIO and root["scenario_name"] == "trip"
        # Provenance: the versions of the packages that made the file.
        assert root["halfcar_version"] == HALFCAR_VERSION
        assert root["numpy_version"] == np.__version__
        assert root["scipy_version"] == scipy.__version__
        assert root["numba_version"] == numba.__version__
        assert root["h5py_version"] == h5py.__version__
        assert root["python_version"] == platform.python_version()
        created = datetime.fromisoformat(root["created"])
        assert created.utcoffset() == timedelta(0) and before <= created <= after
        for name, res, metrics in runs:
            attrs = dict(f["cases"][name].attrs)
            params = expected_parameters(name)
            metric_keys = {"metric_" + k for k in metrics.as_dict()}
            assert set(attrs) == set(params) | metric_keys | {"metric_reasons", "branch_names"}
            for key, value in params.items():
                stored = attrs[key]
                if isinstance(value, dict):
                    assert json.loads(stored) == value, key
                elif key == "pitch_radius":
                    assert stored == pytest.approx(value, rel=1e-15)
                else:
                    assert stored == value, key
            for key, value in metrics.as_dict().items():
                assert same(float(attrs["metric_" + key]), float(value)), key
            assert json.loads(attrs["metric_reasons"]) == metrics.reasons
            assert [tuple(b) for b in json.loads(attrs["branch_names"])] == \
                [tuple(b) for b in res.branch_names]


def test_read_results_gives_back_the_results(runs, tmp_path):
    path = write_results(tmp_path / "r.h5", SCENARIO, "trip", runs)
    data = read_results(path)
    assert data.scenario == SCENARIO and data.attrs["scenario_name"] == "trip"
    assert set(data.cases) == {"pothole", "bump"}
    for name, res, metrics in runs:
        back = data.cases[name]
        for field in RESULT_FIELDS:
            mine, theirs = getattr(res, field), getattr(back, field)
            if field == "extrema":
                assert set(theirs) == set(mine) == {"front", "rear"}
                for output in mine:
                    for part in ("time", "value", "kind"):
                        assert same(getattr(theirs[output], part), getattr(mine[output], part))
            elif field in ("branch_names", "events"):
                assert tuple(map(tuple, theirs)) == tuple(map(tuple, mine)), field
            else:
                assert same(theirs, mine), field
        for derived in ("bounce", "pitch", "bounce_acceleration", "pitch_acceleration",
                        "suspension_deflection", "spring_force"):
            assert same(getattr(back, derived), getattr(res, derived)), derived
        got = data.metrics[name]
        for key, value in metrics.as_dict().items():
            assert same(float(getattr(got, key)), float(value)), key
        assert got.reasons == metrics.reasons
        params = expected_parameters(name)
        assert set(data.parameters[name]) == set(params)
        for key, value in params.items():
            if key == "pitch_radius":
                assert data.parameters[name][key] == pytest.approx(value, rel=1e-15)
            else:
                assert json.loads(json.dumps(data.parameters[name][key])) == \
                    json.loads(json.dumps(value)), key


# ---- sweeps ----

SWEEP_ROADS = {
    "bump": (hc.Bump(0.05, 0.6, at=0.4, segments=64),
             {"type": "bump", "height": 0.05, "length": 0.6, "at": 0.4, "segments": 64}),
    "profile": (hc.Profile([0.0, 0.5, 0.5, 1.1, 1.1, 3.0], [0.0, 0.0, 0.03, 0.03, 0.0, 0.0]),
                {"type": "profile", "points": 6}),
}


@pytest.fixture(scope="module", params=sorted(SWEEP_ROADS))
def swept(request):
    road, road_params = SWEEP_ROADS[request.param]
    mf, mr = MASS * A2 / (A1 + A2), MASS * A1 / (A1 + A2)
    k1, k2 = mf * (2 * math.pi) ** 2, mr * (2 * math.pi * 1.2) ** 2
    car = hc.Vehicle(MASS, A1, A2, hc.Suspension(k1, hc.Damper.ideal(math.sqrt(k1 * mf))),
                     hc.Suspension(k2, hc.Damper.ideal(math.sqrt(k2 * mr))), dynamic_index=1.0)
    result = sweep(car, road, np.array([20.0, 45.0]) / 3.6, np.array([0.9, 1.2, 1.6]),
                   third=("dynamic_index", [0.9, 1.1]), duration=6.0, event_window=1.5,
                   residual_window=1.2, peak_band=0.02, keep_damping_ratio=False)
    return result, check_chart(result), road_params


def test_sweep_file_round_trip(swept, tmp_path):
    """read_sweep gives back every field of the sweep and of its check, the
    road and the windows included; the file holds what write_sweep documents."""
    result, check, road_params = swept
    # Non-default settings, so a reader that fills in defaults is caught.
    assert (result.event_window, result.residual_window, result.peak_band,
            result.keep_damping_ratio) == (1.5, 1.2, 0.02, False)
    path = write_sweep(tmp_path / "s.h5", SCENARIO, "sweep-trip", result, check)
    back, back_check = read_sweep(path)
    for field in dataclasses.fields(result):
        mine, theirs = getattr(result, field.name), getattr(back, field.name)
        if field.name == "metrics":
            assert set(theirs) == set(mine)
            for key in mine:
                assert same(theirs[key], mine[key]), key
        else:
            assert same(theirs, mine), field.name
    assert type(back.road) is type(result.road) and back.road == result.road
    assert same(back.road.points()[0], result.road.points()[0])
    assert same(back.road.points()[1], result.road.points()[1])
    for field in dataclasses.fields(check):
        mine, theirs = getattr(check, field.name), getattr(back_check, field.name)
        if field.name == "designs":
            assert set(theirs) == set(mine) == {"chart", "olley", "equal", "chart_linear"}
            for design in mine:
                assert set(theirs[design]) == set(mine[design])
                for key in mine[design]:
                    assert same(theirs[design][key], mine[design][key]), (design, key)
        else:
            assert same(theirs, mine), field.name
    with h5py.File(path, "r") as f:
        assert set(f.attrs) >= ROOT_ATTRS | {"seconds", "event_window", "residual_window",
                                             "peak_band", "keep_damping_ratio"}
        assert f.attrs["kind"] == "sweep" and f.attrs["halfcar_version"] == HALFCAR_VERSION
        assert json.loads(f.attrs["base_road"]) == road_params
        assert f.attrs["base_mass"] == MASS and f.attrs["base_dynamic_index"] == 1.0
        found = datasets(f)
        expected = ({"axes/speed", "axes/stiffness_ratio", "axes/third", "status", "flags",
                     "road_profile/distance", "road_profile/height",
                     "check/chart_ratio", "check/best_residual_ratio", "check/best_event_ratio"}
                    | {f"metrics/{k}" for k in result.metrics}
                    | {f"check/{d}/{k}" for d in check.designs for k in check.designs[d]})
        assert set(found) == expected
        assert found["axes/third"].attrs["name"] == "dynamic_index"
        assert same(found["road_profile/height"][()], result.road.points()[1])
        # The grids: byte shuffle, then gzip (standard filters, lossless).
        for key in [f"metrics/{k}" for k in result.metrics] + ["status", "flags"]:
            assert (found[key].compression, found[key].shuffle) == ("gzip", True), key


def test_a_run_written_without_metrics_reads_back_without_them(tmp_path):
    from halfcar.io.hdf5 import read_results, write_results

    car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension(3e4, hc.Damper(2400.0, 800.0)),
                     hc.Suspension(3.6e4, hc.Damper(2100.0, 700.0)), dynamic_index=1.2)
    res = hc.simulate(car, hc.Step(0.05), 10.0, 2.0, 1e-2)
    write_results(tmp_path / "m.h5", "", "m", [("a", res, None)])
    back = read_results(tmp_path / "m.h5")
    assert "a" not in back.metrics
    np.testing.assert_array_equal(back.cases["a"].front, res.front)
