"""The explorer's figures and tables (Bokeh), and how a :class:`Frame` fills them.

Four figures, each with Bokeh's save tool (PNG): the front and rear heave
with the road under each axle and the third peaks marked; the pitch with
its metric windows; the design chart ``k(tau)`` with the design's point and
its flat speed; the residual pitch RMS against speed. Beside them the
metrics table (simulated, and the chart's prediction) and the design as a
scenario file. Every data source and text has a ``name``, by which the
page's script (and the browser test) finds it.
"""

import html
import math

import numpy as np
from bokeh.models import (BoxAnnotation, ColumnDataSource, Div, HoverTool, PreText, SaveTool,
                          Span)
from bokeh.plotting import figure
from bokeh.transform import factor_cmap

from halfcar.explore.data import CHART_K_MAX

#: The metrics table's rows: (name, label, unit, format).
ROWS = (
    ("sync_height_error", "sync |x1 - x2| / h at the front's 3rd peak", "-", ".3g"),
    ("sync_time_error", "sync dt: front minus rear 3rd peak", "s", ".4g"),
    ("third_peak_time", "front 3rd peak", "s", ".6g"),
    ("rear_third_peak_time", "rear 3rd peak", "s", ".6g"),
    ("residual_pitch_rms", "residual pitch RMS / (h/l)", "-", ".5g"),
    ("event_pitch_rms", "event pitch RMS / (h/l)", "-", ".5g"),
    ("event_pitch_peak", "event pitch peak / (h/l)", "-", ".5g"),
    ("switches", "switches (dampers, tyres)", "", "d"),
    ("stiffness_ratio", "k2/k1 (chart: the flat one at this speed)", "-", ".6g"),
    ("flat_speed_kmh", "speed (chart: where this k2/k1 is flat)", "km/h", ".5g"),
)

_TOOLS = "pan,wheel_zoom,box_zoom,reset,save"


def _figure(name, title, x_label, y_label, **kwargs):
    fig = figure(name=f"{name}_figure", title=title, x_axis_label=x_label, y_axis_label=y_label,
                 tools=_TOOLS, width=560, height=300, **kwargs)
    fig.select_one(SaveTool).filename = f"explore-{name}"
    fig.toolbar.logo = None
    return fig


def _fmt(value, spec):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    return format(int(value), "d") if spec == "d" else format(value, spec)


class Views:
    """The figures, their data sources and the tables of one page."""

    def __init__(self):
        self.heave = ColumnDataSource(
            {k: [] for k in ("t", "front", "rear", "road_front", "road_rear", "pitch")},
            name="heave")
        self.peaks = ColumnDataSource({"t": [], "x": [], "what": []}, name="peaks")
        self.chart = ColumnDataSource({"tau": [], "k": []}, name="chart")
        self.points = ColumnDataSource({"tau": [], "k": [], "what": []}, name="chart_points")
        self.curve = ColumnDataSource({"speed_kmh": [], "residual": []}, name="curve")
        self.here = ColumnDataSource({"speed_kmh": [], "residual": []}, name="curve_point")
        self.metrics = ColumnDataSource({"name": [], "simulated": [], "predicted": []},
                                        name="metrics")
        self.table = Div(name="metrics_table", css_classes=["hc-metrics_table"], width=560)
        self.notes = Div(name="notes", width=560)
        self.toml = PreText(name="toml", width=560, height=300,
                            styles={"overflow": "auto", "border": "1px solid #ccc"})
        self.figures = [self._heave_figure(), self._pitch_figure(), self._chart_figure(),
                        self._curve_figure()]

    # ---- the figures ----

    def _heave_figure(self):
        fig = _figure("heave", "Heave at the axles (m) and the road under them", "t (s)",
                      "heave (m)")
        src = self.heave
        fig.line("t", "road_front", source=src, color="#1f77b4", line_dash="dashed",
                 legend_label="road, front")
        fig.line("t", "road_rear", source=src, color="#d62728", line_dash="dashed",
                 legend_label="road, rear")
        fig.line("t", "front", source=src, color="#1f77b4", line_width=2, legend_label="front")
        fig.line("t", "rear", source=src, color="#d62728", line_width=2, legend_label="rear")
        fig.scatter("t", "x", source=self.peaks, size=10, marker="circle", fill_color="white",
                    line_color="black", line_width=2, legend_label="3rd peaks")
        fig.add_tools(HoverTool(tooltips=[("", "@what"), ("t", "@t{0.0000} s"),
                                          ("x", "@x{0.00000} m")],
                                renderers=fig.renderers[-1:]))
        fig.legend.location = "bottom_right"
        fig.legend.click_policy = "hide"
        return fig

    def _pitch_figure(self):
        fig = _figure("pitch", "Pitch / (h/l) = (x2 - x1) / h", "t (s)", "pitch / (h/l)")
        self.event_window = BoxAnnotation(fill_color="#ff7f0e", fill_alpha=0.12)
        self.residual_window = BoxAnnotation(fill_color="#2ca02c", fill_alpha=0.15)
        fig.add_layout(self.event_window)
        fig.add_layout(self.residual_window)
        fig.add_layout(Span(location=0.0, dimension="width", line_color="#888"))
        fig.line("t", "pitch", source=self.heave, color="black", line_width=2)
        return fig

    def _chart_figure(self):
        fig = _figure("chart", "Design chart k2/k1 (tau)", "tau = l / v (s)", "k2/k1",
                      y_range=(0.0, CHART_K_MAX))
        fig.line("tau", "k", source=self.chart, color="#333", line_width=2,
                 legend_label="flat ride (chart)")
        fig.scatter("tau", "k", source=self.points, size=11,
                    color=factor_cmap("what", ["#1f77b4", "#ff7f0e"],
                                      ["this design", "its flat speed"]),
                    marker="circle", legend_field="what")
        fig.add_tools(HoverTool(tooltips=[("", "@what"), ("tau", "@tau{0.0000} s"),
                                          ("k", "@k{0.0000}")], renderers=fig.renderers[-1:]))
        fig.legend.location = "top_left"
        return fig

    def _curve_figure(self):
        fig = _figure("curve", "Residual pitch RMS against speed (this car; dashed: the "
                      "chart's flat speed)", "speed (km/h)",
                      "residual pitch RMS / (h/l)", y_axis_type="log")
        fig.line("speed_kmh", "residual", source=self.curve, color="#2ca02c", line_width=2)
        fig.scatter("speed_kmh", "residual", source=self.here, size=11, color="black",
                    legend_label="this speed")
        self.flat_speed = Span(location=0.0, dimension="height", line_color="#ff7f0e",
                               line_dash="dashed", line_width=2, visible=False)
        fig.add_layout(self.flat_speed)
        fig.legend.location = "top_right"
        return fig

    # ---- filling them ----

    def show(self, frame):
        """Fill every source and table from a :class:`~halfcar.explore.data.Frame`."""
        self.heave.data = {k: np.asarray(v) for k, v in frame.series.items()}
        (tf, xf), (tr, xr) = frame.peaks["front"], frame.peaks["rear"]
        ta, xa = frame.peaks["rear_at_front"]
        self.peaks.data = {"t": np.array([tf, tr, ta]), "x": np.array([xf, xr, xa]),
                           "what": ["front 3rd peak", "rear 3rd peak",
                                    "rear at the front's 3rd peak"]}
        self.chart.data = {"tau": frame.chart["tau"], "k": frame.chart["k"]}
        (tau, k), (tau_flat, k_flat) = frame.chart["point"], frame.chart["flat"]
        self.points.data = {"tau": np.array([tau, tau_flat]), "k": np.array([k, k_flat]),
                            "what": ["this design", "its flat speed"]}
        self.curve.data = {"speed_kmh": frame.curve["speed_kmh"],
                           "residual": frame.curve["residual"]}
        speed = frame.design.speed_kmh
        here = frame.curve["residual"][frame.curve["speed_kmh"] == speed]
        self.here.data = {"speed_kmh": np.array([speed] * len(here)), "residual": here}
        flat = frame.prediction.flat_speed_kmh
        self.flat_speed.visible = math.isfinite(flat)
        self.flat_speed.location = flat if math.isfinite(flat) else 0.0
        self._windows(frame)
        self._metrics(frame)

    def _windows(self, frame):
        d, m = frame.design, frame.metrics
        start = (d.road_at + frame.model.vehicle.wheelbase) / frame.model.speed
        self.event_window.left, self.event_window.right = start, start + d.event_window
        t3f = m.third_peak_time
        finite = math.isfinite(t3f)
        self.residual_window.left = t3f if finite else 0.0
        self.residual_window.right = t3f + d.residual_window if finite else 0.0

    def _metrics(self, frame):
        m, p, d = frame.metrics, frame.prediction, frame.design
        simulated = {**m.as_dict(), "stiffness_ratio": d.stiffness_ratio,
                     "flat_speed_kmh": d.speed_kmh}
        predicted = {name: getattr(p, name, math.nan) for name, *_ in ROWS}
        predicted.update(switches=math.nan, stiffness_ratio=p.chart_ratio,
                         flat_speed_kmh=p.flat_speed_kmh)
        names = [name for name, *_ in ROWS]
        self.metrics.data = {
            "name": names,
            "simulated": np.array([float(simulated[n]) for n in names]),
            "predicted": np.array([float(predicted[n]) for n in names])}
        rows = "".join(
            f"<tr><td>{html.escape(label)}</td><td>{html.escape(unit)}</td>"
            f"<td class='sim' data-name='{name}'>{_fmt(simulated[name], spec)}</td>"
            f"<td class='pred'>{_fmt(predicted[name], spec)}</td></tr>"
            for name, label, unit, spec in ROWS)
        self.table.text = (
            "<table style='border-collapse:collapse;font-size:13px' cellpadding='3'>"
            "<tr style='border-bottom:1px solid #999'><th align='left'>flat-ride metric</th>"
            "<th>unit</th><th>simulated</th><th>chart</th></tr>" + rows + "</table>")
        notes = [f"NaN — {html.escape(name)}: {html.escape(why)}"
                 for name, why in m.reasons.items()]
        if p.departures:
            notes.insert(0, "The chart assumes what this design departs from: "
                         + html.escape("; ".join(p.departures)) + ".")
        notes.append(f"No flat ride below {p.min_speed_kmh:.4g} km/h (the chart's minimum "
                     "speed). Computed in " + ", ".join(
                         f"{name} {1e3 * s:.1f} ms" for name, s in frame.seconds.items()) + ".")
        self.notes.text = "<br>".join(f"<small>{n}</small>" for n in notes)
