"""Figures: object-oriented matplotlib only (the user's backend and pyplot
untouched), drawn into a given Axes or Figure, one colour per case by its
index in the case order, and the figure defects of the issue fixed."""

import dataclasses
import math
import sys

import matplotlib
import numpy as np
import pytest
from matplotlib.backends.backend_svg import FigureCanvasSVG
from matplotlib.colors import to_hex
from matplotlib.figure import Figure

import halfcar as hc
from halfcar.analysis.chart import min_speed
from halfcar.analysis.chart_check import check_chart
from halfcar.analysis.drive import CARS
from halfcar.analysis.flat_ride import FlatRideMetrics
from halfcar.io import plots
from halfcar.io.hdf5 import read_results, write_results
from halfcar.io.scenario import ChartSpec

from ..conftest import corner_car

SPEED = 28 / 3.6
SPEC = ChartSpec(1.0, (0.5, 0.3), (0.40, 0.48, 0.56), 0.1, 0.875, 2.6, 28 / 3.6, 0.44)


@pytest.fixture(autouse=True)
def user_backend(monkeypatch):
    """A notebook-like user: a non-Agg backend chosen; the library must
    neither switch it nor import pyplot (either raises here)."""
    previous = matplotlib.get_backend()
    matplotlib.use("svg")

    def refuse(*args, **kwargs):
        raise AssertionError("the library called matplotlib.use")

    monkeypatch.setattr(matplotlib, "use", refuse)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)  # import fails
    yield "svg"
    monkeypatch.undo()
    assert matplotlib.get_backend() == "svg"
    matplotlib.use(previous)


@pytest.fixture(scope="module")
def runs():
    """Three cases of the reference sedan; the first two (the chart's ratio and
    Olley's, 0.5 % apart) almost coincide."""
    out = {}
    for name, f2 in (("chart", 1.253), ("olley", 1.25), ("equal", 1.0)):
        out[name] = hc.simulate(corner_car(rear_frequency=f2), hc.Step(0.05), SPEED, 4.0, 2e-3)
    return out, {name: res.metrics() for name, res in out.items()}


@pytest.fixture(scope="module")
def wheeled():
    mf, mr = hc.corner_masses(1500.0, 1.144, 1.456)
    sus = [hc.Suspension.from_ride(f, 0.5, m, 0.3) for f, m in ((1.0, mf), (1.2, mr))]
    sus = [dataclasses.replace(s, wheel=hc.Wheel(40.0, 2.0e5)) for s in sus]
    car = hc.Vehicle(1500.0, 1.144, 1.456, sus[0], sus[1], dynamic_index=1.0)
    return hc.simulate(car, hc.Step(0.05), SPEED, 2.0, 2e-3)


@pytest.fixture(scope="module")
def swept():
    result = hc.sweep(corner_car(), hc.Step(0.05), np.array([20.0, 40.0, 60.0]) / 3.6,
                      np.linspace(0.8, 2.0, 7), duration=5.0)
    return result, check_chart(result)


@pytest.fixture(scope="module")
def driven():
    return hc.drive(corner_car(), [(0.05, 0.5, 30 / 3.6), (0.03, 0.4, 50 / 3.6)], 40 / 3.6,
                    duration=4.0, dt=2e-3)


def nan_metrics(reason="no third peak of the front heave before 3 s"):
    nan = math.nan
    keys = ("third_peak_time", "sync_height_error", "sync_time_error", "residual_pitch_rms",
            "event_pitch_rms", "event_pitch_peak", "rear_third_peak_time")
    return FlatRideMetrics(nan, nan, nan, nan, nan, nan, nan, 0, {k: reason for k in keys})


def texts(fig):
    """Every text drawn in a figure (axes texts, titles, legends, notes)."""
    return [t.get_text() for t in fig.findobj(matplotlib.text.Text)]


def colour_of(fig, label):
    lines = [ln for ln in fig.findobj(matplotlib.lines.Line2D) if ln.get_label() == label]
    assert lines, label
    return to_hex(lines[0].get_color())


# ------------------------------------------------ Figures, no backend switch

def figure_builders(runs, wheeled, swept, driven):
    cases, metrics = runs
    result, check = swept
    with_wheels = {"wheels": wheeled, **cases}
    return {
        "response": lambda: plots.response_figure(cases, metrics, "t"),
        "dampers": lambda: plots.damper_figure(cases),
        "metrics": lambda: plots.metrics_figure(metrics),
        "wheels": lambda: plots.wheels_figure(with_wheels, "t"),
        "heatmap": lambda: plots.heatmap_figure(result, check, 0, "t"),
        "speed-curves": lambda: plots.speed_curves_figure(result, check, "t"),
        "k-tau": lambda: plots.k_tau_figure(SPEC, 0.5, "note"),
        "design-chart": lambda: plots.design_chart_figure(SPEC, "note"),
        "drive": lambda: plots.drive_figure(driven, "t"),
        "drive-response": lambda: plots.drive_response_figure(driven, "t"),
    }


def test_every_figure_function_returns_a_figure_and_leaves_the_backend(
        runs, wheeled, swept, driven, user_backend):
    for name, build in figure_builders(runs, wheeled, swept, driven).items():
        fig = build()
        assert isinstance(fig, Figure), name
        assert fig.axes, name
        assert matplotlib.get_backend() == user_backend, name


def test_result_and_sweep_plot_return_figures_and_leave_the_backend(runs, swept, tmp_path,
                                                                    user_backend):
    res = runs[0]["chart"]
    fig = res.plot(title="one run")
    assert isinstance(fig, Figure) and fig.axes
    assert matplotlib.get_backend() == user_backend
    res.plot(path=tmp_path / "run.png")
    assert (tmp_path / "run.png").stat().st_size > 1000
    result, check = swept
    for fig in (result.plot(), result.plot(check=check), result.plot(check=False)):
        assert isinstance(fig, Figure) and fig.axes[0].collections  # the grid
    assert len(result.plot(check=check).axes[0].lines) == 2  # the chart and the optimum
    assert not result.plot(check=False).axes[0].lines
    result.plot(check=check, path=tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").is_file()
    assert matplotlib.get_backend() == user_backend
    with pytest.raises(ValueError, match="third_index"):
        result.plot(third_index=1, check=False)


def test_the_figure_sets_write_their_files(runs, swept, driven, tmp_path, user_backend):
    cases, metrics = runs
    result, check = swept
    written = (plots.scenario_figures(tmp_path / "runs", cases, metrics, "t")
               + plots.sweep_figures(tmp_path / "sweep", result, check, "t")
               + plots.chart_figures(tmp_path / "chart", SPEC, "note")
               + plots.drive_figures(tmp_path / "drive", driven, "t"))
    names = sorted(p.relative_to(tmp_path).as_posix() for p in written)
    assert names == ["chart/design-chart.png", "chart/k-vs-tau-zeta-0.3.png",
                     "chart/k-vs-tau-zeta-0.5.png", "drive/drive-response.png",
                     "drive/drive.png", "runs/dampers.png", "runs/metrics.png",
                     "runs/response.png", "sweep/heatmap.png", "sweep/speed-curves.png"]
    assert all(p.stat().st_size > 1000 for p in written)
    assert not list(tmp_path.rglob(".*.tmp.png"))
    assert matplotlib.get_backend() == user_backend


def test_save_figure_keeps_a_foreign_canvas(runs, tmp_path):
    fig = Figure()
    canvas = FigureCanvasSVG(fig)  # a figure of the user's, on their canvas
    plots.response_figure(*runs, fig=fig)
    plots.save_figure(fig, tmp_path / "r.png")
    assert (tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert fig.canvas is canvas


# ------------------------------------------------ drawn into what is given

def test_single_panel_functions_draw_into_the_given_axes(swept):
    result, check = swept
    for build in (lambda ax: plots.heatmap_figure(result, check, ax=ax),
                  lambda ax: plots.k_tau_figure(SPEC, 0.5, ax=ax),
                  lambda ax: plots.design_chart_figure(SPEC, ax=ax),
                  lambda ax: result.plot(check=check, ax=ax)):
        fig = Figure()
        ax = fig.add_subplot(1, 2, 2)
        other = fig.add_subplot(1, 2, 1)
        got = build(ax)
        assert got is ax.figure is fig
        assert ax.lines or ax.collections
        assert not other.lines and not other.collections  # nothing drawn elsewhere


def test_multi_panel_functions_draw_into_the_given_figure(runs, wheeled, swept, driven):
    cases, metrics = runs
    result, check = swept
    builds = [lambda f: plots.response_figure(cases, metrics, fig=f),
              lambda f: plots.damper_figure(cases, fig=f),
              lambda f: plots.metrics_figure(metrics, fig=f),
              lambda f: plots.wheels_figure({"w": wheeled}, fig=f),
              lambda f: plots.speed_curves_figure(result, check, fig=f),
              lambda f: plots.drive_figure(driven, fig=f),
              lambda f: plots.drive_response_figure(driven, fig=f)]
    for build in builds:
        fig = Figure()
        assert build(fig) is fig
        assert sum(len(a.lines) + len(a.patches) for a in fig.axes) > 0
    # a SubFigure too: the other half of the figure stays empty
    fig = Figure()
    left, right = fig.subfigures(1, 2)
    assert plots.response_figure(cases, metrics, fig=right) is right
    assert right.axes and not left.axes


# ------------------------------------------------ one colour per case

def test_a_case_keeps_its_colour_whatever_order_the_runs_come_in(runs):
    cases, metrics = runs
    order = list(cases)
    backwards = dict(reversed(list(cases.items())))
    for ordered in (plots.response_figure(cases, metrics),
                    plots.response_figure(backwards, metrics, order=order)):
        for i, name in enumerate(order):
            assert colour_of(ordered, f"{name}: front") == plots.case_color(i)
            assert colour_of(ordered, f"{name}: rear") == plots.case_color(i)
            assert colour_of(ordered, name) == plots.case_color(i)
    # every figure of a set shares the order, bars included
    figures = plots.scenario_figure_set(backwards, metrics, order=order)
    bars = figures["metrics.png"].axes[0].patches
    assert [to_hex(b.get_facecolor()) for b in bars] == [plots.case_color(i) for i in range(3)]
    assert [t.get_text() for t in figures["metrics.png"].axes[0].get_xticklabels()] == order
    for name in order:
        assert colour_of(figures["dampers.png"], name) == plots.case_color(order.index(name))


def test_a_case_without_wheels_keeps_the_colours_of_the_others(runs, wheeled):
    cases = {"no-wheels": runs[0]["chart"], "w": wheeled}
    fig = plots.wheels_figure(cases)
    assert colour_of(fig, "w") == plots.case_color(1)


def test_colours_are_fixed_by_index_and_distinct():
    assert len({plots.case_color(i) for i in range(20)}) == 20
    assert plots.case_color(3) == plots.case_color(23)
    assert plots.case_color(0) == "#1f77b4"


def test_halfcar_plot_takes_the_scenario_order_not_the_files(runs, tmp_path):
    """h5py lists groups alphabetically: the order comes from the stored scenario."""
    cases, metrics = runs
    names = ["zeta", "alpha", "mid"]
    scenario = "".join(f'[[case]]\nname = "{n}"\n' for n in names)
    path = tmp_path / "r.h5"
    write_results(path, scenario, "s", [(n, res, metrics[k])
                                        for n, (k, res) in zip(names, cases.items())])
    data = read_results(path)
    assert plots.scenario_order(data.attrs["scenario"]) == names
    fig = plots.results_figure_set(data)["response.png"]
    for i, name in enumerate(names):
        assert colour_of(fig, f"{name}: front") == plots.case_color(i)
    assert plots.scenario_order("") is None
    assert plots.scenario_order("name = 'x'\n") == ["base"]
    assert plots.scenario_order("not toml [") is None


# ------------------------------------------------ the figure defects

def test_coinciding_cases_stay_visible():
    """Olley's case over the chart's: each later case narrower and on top,
    its markers set off."""
    first, second = plots.case_style(0), plots.case_style(1)
    assert second["lw"] < first["lw"] and second["zorder"] > first["zorder"]
    assert second["marker"] != first["marker"] and second["markevery"] != first["markevery"]


def test_sync_error_at_round_off_is_readable(runs):
    cases, metrics = runs
    tiny = {"chart": dataclasses.replace(metrics["chart"], sync_height_error=2.8e-16),
            "zero": dataclasses.replace(metrics["chart"], sync_height_error=0.0),
            "olley": metrics["olley"]}
    fig = plots.metrics_figure(tiny)
    ax = fig.axes[3]
    assert ax.get_yscale() == "log"
    bottom, top = ax.get_ylim()
    assert bottom <= plots.LOG_FLOOR < 2.8e-16 < top
    bar = ax.containers[0].patches[0]
    assert bar.get_y() + bar.get_height() == pytest.approx(2.8e-16)  # a bar, not invisible
    labels = [t.get_text() for t in ax.texts]
    assert any("2.8e-16" in t and "round-off" in t for t in labels)
    assert any(t.startswith("0 (round-off)") for t in labels)


def test_legends_and_the_zoom_lie_outside_the_data(runs, swept):
    cases, metrics = runs
    result, check = swept
    fig = plots.response_figure(cases, metrics)
    panels = {a.get_label(): a for a in fig.axes}
    for name in ("heave", "pitch", "zoom"):
        assert panels[name].get_legend() is None
    assert not panels["key"].axison and panels["key"].get_legend() is not None
    for fig in (plots.heatmap_figure(result, check), plots.k_tau_figure(SPEC, 0.5),
                plots.design_chart_figure(SPEC)):
        fig.canvas.draw()
        ax = fig.axes[0]
        legend = ax.get_legend().get_window_extent()
        assert not legend.overlaps(ax.get_window_extent())


def test_a_drive_has_one_legend_entry_per_car_and_its_bumps_named(driven):
    for fig in (plots.drive_figure(driven), plots.drive_response_figure(driven)):
        labels = texts(fig)
        for car in CARS:
            assert sum(t.startswith(car) and "bump" not in t for t in labels) == 1, car
        assert not any(t.endswith(": front") and "bump" in t for t in labels)
    titles = [a.get_title() for a in plots.drive_response_figure(driven).axes]
    assert sum("5 cm x 0.5 m" in t and "30 km/h" in t for t in titles) == 1


def test_a_drive_file_is_replotted_as_a_drive(driven, tmp_path):
    runs = [(f"{car}-bump{i}", driven.runs[car][i], driven.metrics[car][i])
            for i in range(len(driven.bumps)) for car in driven.runs]
    path = tmp_path / "d.h5"
    write_results(path, "[drive]\ndesign_speed_kmh = 40.0\n", "d", runs)
    data = read_results(path)
    again = plots.drive_from_results(data)
    np.testing.assert_allclose(again.bumps, driven.bumps)
    np.testing.assert_allclose(again.ratios["smart"], driven.ratios["smart"])
    assert set(plots.results_figure_set(data)) == {"drive.png", "drive-response.png"}
    # the same cases without the [drive] table: an ordinary run set
    write_results(tmp_path / "r.h5", "", "d", runs)
    assert plots.drive_from_results(read_results(tmp_path / "r.h5")) is None


def test_contour_labels_have_a_halo():
    fig = plots.design_chart_figure(SPEC)
    ax = fig.axes[0]
    labels = [t for t in ax.texts if t.get_text().replace(".", "").isdigit()]
    assert labels
    for t in labels:
        assert to_hex(t.get_color()) == "#ffffff" and t.get_path_effects()


def test_an_all_nan_panel_says_why(runs, swept):
    cases, metrics = runs
    undefined = {"a": nan_metrics(), "b": nan_metrics()}
    fig = plots.metrics_figure(undefined)
    notes = [t.get_text().replace("\n", " ") for a in fig.axes for t in a.texts]
    assert sum(n.startswith("undefined: no third peak of the front heave") for n in notes) == 4
    # the zoom on the first case's third peak, when it has none
    fig = plots.response_figure(cases, {"chart": nan_metrics()})
    zoom = [a for a in fig.axes if a.get_label() == "zoom"][0]
    assert any("no third peak" in t.get_text().replace("\n", " ") for t in zoom.texts)
    # a chart range past the last flat-ride speed
    limit = SPEC.wheelbase / min_speed(SPEC.wheelbase, 0.5, SPEC.f1)
    past = dataclasses.replace(SPEC, tau_min=limit * 1.1, tau_max=limit * 1.5)
    for fig in (plots.k_tau_figure(past, 0.5), plots.design_chart_figure(past)):
        assert any("no flat ride in this range" in t.replace("\n", " ") for t in texts(fig))
    # a sweep grid with no defined residual pitch
    result, check = swept
    grid = np.full_like(result.metrics["residual_pitch_rms"], np.nan)
    empty = dataclasses.replace(result, metrics={**result.metrics, "residual_pitch_rms": grid})
    fig = plots.heatmap_figure(empty, None)
    assert any(t.startswith("undefined") for t in texts(fig))


def test_partly_undefined_values_are_labelled_not_drawn_as_zero(runs):
    cases, metrics = runs
    fig = plots.metrics_figure({"chart": metrics["chart"], "none": nan_metrics()})
    ax = fig.axes[0]
    assert any(t.get_text().strip() == "undefined" for t in ax.texts)
    assert not any(t.get_text().startswith("undefined:") for t in ax.texts)  # no panel note
