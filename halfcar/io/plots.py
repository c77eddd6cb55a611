"""Figures of halfcar's results (matplotlib, object-oriented).

Every figure is a :class:`matplotlib.figure.Figure` built here, never
through :mod:`matplotlib.pyplot`, and files are written through
:class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`: the library never
calls ``matplotlib.use`` and never touches pyplot's state, so a notebook's
or an application's backend and its open figures are left as they were. A
returned Figure shows in a notebook as a cell's value
(``display(fig)``) or is written with :func:`save_figure`.

Every figure function draws into what it is given and returns the Figure:
``ax=`` (one Axes) for the single-panel figures, ``fig=`` (an empty Figure
or SubFigure) for the multi-panel ones; without it, a new Figure.

===============================  ==========================================
figure                           function
===============================  ==========================================
heave, road, pitch of runs       :func:`response_figure` (``fig=``)
damper force-velocity            :func:`damper_figure` (``fig=``)
flat-ride metrics per case       :func:`metrics_figure` (``fig=``)
wheels and tyre forces (4-DOF)   :func:`wheels_figure` (``fig=``)
sweep grid and the chart         :func:`heatmap_figure` (``ax=``)
designs against speed            :func:`speed_curves_figure` (``fig=``)
the chart, k against tau         :func:`k_tau_figure` (``ax=``)
the design chart over (tau, eps) :func:`design_chart_figure` (``ax=``)
a drive's metrics per bump       :func:`drive_figure` (``fig=``)
a drive's runs, one per bump     :func:`drive_response_figure` (``fig=``)
===============================  ==========================================

The result sets of the command line: ``*_figure_set`` functions build a
command's Figures (dict of file name to Figure), and :func:`scenario_figures`,
:func:`sweep_figures`, :func:`chart_figures`, :func:`drive_figures` and
:func:`results_figures` (``halfcar plot``) write them to a folder and return
the paths.

Cases keep one order and one colour: a case's colour, marker and line width
are fixed by its index in the case order (the scenario's order;
:func:`case_style`), which every figure of a set shares, and ``halfcar
plot`` takes that order from the scenario stored in the results file
(:func:`scenario_order`), not from the file's group order.
"""

import math
import re
import textwrap
from pathlib import Path

import numpy as np
from matplotlib import colormaps, patheffects
from matplotlib.backend_bases import FigureCanvasBase
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle
from matplotlib.ticker import FormatStrFormatter
from matplotlib.transforms import ScaledTranslation

_METRICS = [
    ("residual_pitch_rms", "residual pitch RMS\n/(h/l)"),
    ("event_pitch_rms", "event pitch RMS\n/(h/l)"),
    ("event_pitch_peak", "event pitch peak\n/(h/l)"),
    ("sync_height_error", "|x1 - x2|/h at\nfront 3rd peak"),
]

#: Below this a sync error |x1 - x2|/h is round-off (double precision on
#: heights of order h): the bar is drawn from :data:`LOG_FLOOR` and labelled.
ROUND_OFF = 1e-14
#: The bottom of the log axes of sync errors (an exact 0 is drawn there).
LOG_FLOOR = 1e-17

#: The case colours, by index: tab10, then the light tab20 shades.
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896",
           "#c5b0d5", "#c49c94", "#f7b6d2", "#c7c7c7", "#dbdb8d", "#9edae5")
_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "*")

_DPI = 110


# ---------------------------------------------------------------- helpers

def case_color(index):
    """The colour of the case at ``index`` of the case order."""
    return PALETTE[index % len(PALETTE)]


def case_style(index):
    """Line style of the case at ``index``: colour, marker, line width.

    The first case is drawn widest and underneath, each later one narrower
    on top, with its markers set off along the curve: cases that coincide
    (the chart's ratio and Olley's, a few per mille apart) stay visible as
    a narrow line inside a wider one.
    """
    return {"color": case_color(index), "marker": _MARKERS[index % len(_MARKERS)],
            "lw": max(3.4 - 0.7 * index, 1.0), "ms": 4.5,
            "markevery": ((0.013 * index) % 0.1 + 0.01, 0.1), "zorder": 2 + 0.01 * index}


def _plain_style(index):
    """:func:`case_style` without the markers (lines with many samples)."""
    style = case_style(index)
    for key in ("marker", "ms", "markevery"):
        style.pop(key)
    return style


def _proxy(index, label):
    s = case_style(index)
    return Line2D([], [], color=s["color"], lw=s["lw"], marker=s["marker"], ms=s["ms"],
                  label=label)


def _new_figure(size):
    """A Figure of our own (constrained layout) on an Agg canvas."""
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _figure_for(ax, size):
    """``(fig, ax)``: the given Axes and its figure, or a new Figure and Axes."""
    if ax is None:
        fig = _new_figure(size)
        return fig, fig.add_subplot()
    return ax.figure, ax


def _ordered(names, order=None):
    """``[(index, name)]``: ``names`` in ``order`` (names missing from it after,
    in their own order); the index of each in that full order."""
    names = list(names)
    full = list(dict.fromkeys([n for n in (order or ()) if n is not None] + names))
    present = set(names)
    return [(i, n) for i, n in enumerate(full) if n in present]


def full_order(names, order=None):
    """The case order a figure set shares: ``order`` first (names it lists
    that are present), then the others in their own order."""
    names = list(names)
    return [n for n in dict.fromkeys(list(order or ()) + names) if n in set(names)]


def _note(ax, text, width=34):
    """A centred note in an Axes that has nothing to show."""
    wrapped = "\n".join(textwrap.fill(line, width) for line in text.split("\n"))
    return ax.text(0.5, 0.5, wrapped, transform=ax.transAxes, ha="center", va="center",
                   fontsize=8, color="0.25", zorder=10,
                   bbox={"boxstyle": "round", "fc": "white", "ec": "0.7"})


def _undefined_text(reasons, what="every case"):
    """The note of an all-NaN panel from ``{name: reason}``: the reason, once
    if the cases share it (up to the numbers in it), else one line each."""
    given = {n: r for n, r in reasons.items() if r}
    if not given:
        return f"undefined for {what}"
    kinds = {}
    for name, reason in given.items():
        kinds.setdefault(re.sub(r"[-+]?\d[\d.e+-]*", "#", reason), []).append((name, reason))
    if len(kinds) == 1:
        (name, reason), *others = next(iter(kinds.values()))
        more = f" ({name}; the others alike)" if others else ""
        return f"undefined: {reason}{more}"
    lines = [f"{group[0][0]}: {group[0][1]}" for group in list(kinds.values())[:3]]
    return f"undefined for {what}:\n" + "\n".join(lines)


def _below(ax, points):
    """A transform placing a point ``points`` below the Axes' bottom edge
    (axes x, axes y = 0 minus a fixed offset): clear of the tick labels and
    the axis label whatever the Axes' size."""
    return ax.transAxes + ScaledTranslation(0, -points / 72, ax.figure.dpi_scale_trans)


def _key_axes(ax, sections):
    """An Axes turned into a key (outside the data): one legend, its
    sections ``(title, handles)`` one under the other."""
    ax.set_axis_off()
    handles = []
    for k, (title, items) in enumerate(sections):
        if k:
            handles.append(Line2D([], [], ls="none", label=" "))
            handles.append(Line2D([], [], ls="none", label=title))
        handles.extend(items)
    n = sum(len(items) for _, items in sections)
    leg = ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, 1.0),
                    fontsize=7.5 if n <= 16 else 6.5, title=sections[0][0] if sections else None,
                    title_fontsize=8, frameon=False, ncol=1 if n <= 24 else 2,
                    borderaxespad=0.0, alignment="left")
    for text, handle in zip(leg.get_texts(), handles):
        if handle.get_linestyle() == "None" and handle.get_marker() in (None, "None", ""):
            text.set_fontsize(8)  # a section title
    return leg


def save_figure(fig, path, dpi=_DPI):
    """Write ``fig`` as PNG at ``path`` (written aside, then renamed); returns the path.

    Written through an Agg canvas: a Figure of this module has one; a
    Figure with another canvas (a notebook's) is printed through Agg for
    this file only, its own canvas kept. The backend is never changed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.png")
    if type(fig.canvas) is FigureCanvasBase:  # a bare Figure(): give it the Agg canvas
        FigureCanvasAgg(fig)
    # An Agg canvas prints itself; another canvas switches to Agg for this
    # print only (Figure.savefig), and keeps its own.
    fig.savefig(tmp, format="png", dpi=dpi)
    tmp.replace(path)
    return path


def _save_all(folder, figures):
    folder = Path(folder)
    return [save_figure(fig, folder / name) for name, fig in figures.items()]


def _finite(values):
    return [v for v in values if v is not None and math.isfinite(v)]


# ---------------------------------------------------------------- runs

def response_figure(cases, metrics, title="", *, fig=None, order=None):
    """Front/rear heave with the road, pitch, and a zoom on the third peaks.

    Parameters
    ----------
    cases : dict of str to SimulationResult
    metrics : dict of str to FlatRideMetrics
        Third peaks are marked where they exist.
    title : str
    fig : Figure or SubFigure, optional
        An empty figure to draw into (default: a new Figure).
    order : sequence of str, optional
        The case order (colours by index in it; default: ``cases``' order).

    Returns
    -------
    matplotlib.figure.Figure
        Panels ``heave`` (mm) and ``pitch`` (/(h/l)), ``zoom`` (the first
        case's third peak) and ``key`` (the legends, outside the data).
    """
    fig = fig if fig is not None else _new_figure((11.5, 6.8))
    ax = fig.subplot_mosaic([["heave", "zoom"], ["pitch", "key"]], width_ratios=[3.2, 1.0])
    heave, zoom, pitch, key = ax["heave"], ax["zoom"], ax["pitch"], ax["key"]
    pitch.sharex(heave)
    runs = [(i, n, cases[n]) for i, n in _ordered(cases, order)]
    heights = [res.road.reference_height for _, _, res in runs]
    normalised = all(h != 0.0 for h in heights)
    if not runs:
        for a in (heave, pitch, zoom):
            _note(a, "no runs")
    else:
        first_i, first_name, first = runs[0]
        same_road = all(res.t.shape == first.t.shape and np.array_equal(res.t, first.t)
                        and np.array_equal(res.road_front, first.road_front)
                        and np.array_equal(res.road_rear, first.road_rear)
                        for _, _, res in runs)
        road = "road" if same_road else f"road ({first_name})"
        heave.plot(first.t, first.road_front * 1e3, color="0.45", lw=1.0, zorder=1,
                   label=f"{road}: front")
        heave.plot(first.t, first.road_rear * 1e3, color="0.65", lw=1.0, ls="--", zorder=1,
                   label=f"{road}: rear")
        for i, name, res in runs:
            s = case_style(i)
            heave.plot(res.t, res.front * 1e3, label=f"{name}: front", **s)
            heave.plot(res.t, res.rear * 1e3, ls="--", label=f"{name}: rear", **_plain_style(i))
            scale = res.vehicle.wheelbase / res.road.reference_height if normalised else 1.0
            pitch.plot(res.t, res.pitch * scale, label=name, **s)
            m = metrics.get(name)
            if m is not None and math.isfinite(m.third_peak_time):
                t3 = m.third_peak_time
                heave.plot([t3], [np.interp(t3, res.t, res.front) * 1e3], "o", color=s["color"],
                           ms=8, mfc="none", mew=1.6, zorder=5)
                pitch.axvline(t3, color=s["color"], lw=0.8, ls=":", zorder=1)
        m = metrics.get(first_name)
        if m is not None and math.isfinite(m.third_peak_time):
            t3 = m.third_peak_time
            for i, name, res in runs:
                s = _plain_style(i)
                near = (res.t > t3 - 0.25) & (res.t < t3 + 0.25)
                zoom.plot(res.t[near], res.front[near] * 1e3, **s)
                zoom.plot(res.t[near], res.rear[near] * 1e3, ls="--", **s)
            zoom.axvline(t3, color="0.5", lw=0.8, ls=":")
            zoom.set_xlabel("time (s)", fontsize=8)
            zoom.tick_params(labelsize=7)
            zoom.grid(alpha=0.3)
        else:
            reason = m.reason("third_peak_time") if m is not None else "no metrics"
            _note(zoom, f"no third peak: {reason}" if reason else "no third peak", width=26)
            zoom.set_xticks([])
            zoom.set_yticks([])
        zoom.set_title(f"zoom: third peak, {first_name}", fontsize=8)
    cases_key = [_proxy(i, name) for i, name, _ in runs]
    lines_key = [Line2D([], [], color="k", lw=1.6, label="front heave"),
                 Line2D([], [], color="k", lw=1.2, ls="--", label="rear heave"),
                 Line2D([], [], color="k", marker="o", ms=8, mfc="none", ls="none",
                        label="front third peak"),
                 Line2D([], [], color="k", lw=0.8, ls=":", label="its time (pitch)")]
    if runs:
        lines_key += [Line2D([], [], color="0.45", lw=1.0, label=f"{road}: front"),
                      Line2D([], [], color="0.65", lw=1.0, ls="--", label=f"{road}: rear")]
    _key_axes(key, [("cases", cases_key), ("lines", lines_key)])
    heave.set_ylabel("heave at axle (mm)")
    pitch.axhline(0.0, color="0.6", lw=0.6, zorder=1)
    pitch.set_ylabel("pitch / (h/l)  (-)" if normalised else "pitch (rad)")
    pitch.set_xlabel("time (s)")
    for a in (heave, pitch):
        a.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def damper_figure(cases, *, fig=None, order=None, title=""):
    """Damper force against velocity, front and rear, all cases.

    ``fig``: an empty figure to draw into; ``order``: the case order
    (:func:`response_figure`). Returns the Figure (panels ``front``,
    ``rear``, ``key``).
    """
    fig = fig if fig is not None else _new_figure((11, 4.0))
    ax = fig.subplot_mosaic([["front", "rear", "key"]], width_ratios=[1, 1, 0.42])
    ax["rear"].sharey(ax["front"])
    ordered = _ordered(cases, order)
    for j, axle in enumerate(("front", "rear")):
        a = ax[axle]
        for i, name in ordered:
            res = cases[name]
            a.plot(res.damper_velocity[:, j], res.damper_force[:, j], label=name,
                   **_plain_style(i))
        a.set_title(f"{axle} damper", fontsize=10)
        a.set_xlabel("velocity w = x' - y' (m/s), > 0 extension")
        a.grid(alpha=0.3)
        a.axhline(0, color="0.6", lw=0.6, zorder=1)
        a.axvline(0, color="0.6", lw=0.6, zorder=1)
        if not ordered:
            _note(a, "no runs")
    ax["front"].set_ylabel("force (N)")
    _key_axes(ax["key"], [("cases", [Line2D([], [], **{**_plain_style(i), "label": n})
                                     for i, n in ordered])])
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def _value_text(v, key):
    if not math.isfinite(v):
        return ""
    if key == "sync_height_error" and v < ROUND_OFF:
        return "0 (round-off)" if v == 0.0 else f"{v:.1e}\n(round-off)"
    return f"{v:.2e}" if key == "sync_height_error" else f"{v:.3g}"


def metrics_figure(metrics, *, fig=None, order=None, title=""):
    """Bar chart comparing the per-case metrics, each value printed.

    The sync error's panel has a log axis from :data:`LOG_FLOOR` (an exact
    zero sits on it), the round-off band below :data:`ROUND_OFF` shaded and
    such values labelled "round-off"; an undefined (NaN) value has no bar
    but a label, and a panel with no value at all a note with the reason.

    ``fig``: an empty figure to draw into; ``order``: the case order (colours
    by index in it; default ``metrics``' order). Returns the Figure.
    """
    fig = fig if fig is not None else _new_figure((11, 4.0))
    axes = fig.subplots(1, len(_METRICS))
    ordered = _ordered(metrics, order)
    x = np.arange(len(ordered))
    names = [n for _, n in ordered]
    colors = [case_color(i) for i, _ in ordered]
    for ax, (key, label) in zip(axes, _METRICS):
        values = np.array([getattr(metrics[n], key) for n in names], dtype=float)
        finite = np.isfinite(values)
        log = key == "sync_height_error"
        if log:
            ax.set_yscale("log")
            ax.axhspan(LOG_FLOOR, ROUND_OFF, color="0.9", zorder=0)
            ax.set_ylabel(f"shaded: round-off (< {ROUND_OFF:.0e})", fontsize=7, color="0.35")
            shown = np.where(finite, np.maximum(values, LOG_FLOOR), LOG_FLOOR)
            bars = ax.bar(x, shown - LOG_FLOOR, bottom=LOG_FLOOR, color=colors, zorder=2)
        else:
            bars = ax.bar(x, np.where(finite, values, 0.0), color=colors, zorder=2)
        ax.bar_label(bars, [_value_text(v, key) for v in values], fontsize=6.5, padding=2)
        bottom = LOG_FLOOR if log else 0.0
        for xi, ok in zip(x, finite):
            if not ok:
                ax.text(xi, bottom, " undefined", rotation=90, ha="center", va="bottom",
                        fontsize=7, color="0.35", zorder=3)
        if log:
            top = max(_finite(values) + [ROUND_OFF])
            ax.set_ylim(LOG_FLOOR, top * 300)
        elif finite.any() and np.nanmax(np.abs(values)) > 0:
            ax.set_ylim(0.0, np.nanmax(values[finite]) * 1.2)
        ax.set_xticks(x, names, rotation=30, ha="right", fontsize=8)
        ax.set_title(label, fontsize=9)
        ax.grid(alpha=0.3, axis="y")
        if names and not finite.any():
            for t in ax.texts[:]:
                if t.get_text() == " undefined":
                    t.remove()
            ax.set_yticks([])
            _note(ax, _undefined_text({n: metrics[n].reason(key) for n in names}), width=26)
        elif not names:
            _note(ax, "no metrics")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def wheels_figure(cases, title="", *, fig=None, order=None):
    """The 4-DOF car: wheel heave and tyre force (zero while airborne).

    Cases without wheels are left out (their colours kept: by index in the
    case order). ``fig``: an empty figure to draw into. Returns the Figure.
    """
    fig = fig if fig is not None else _new_figure((12, 6.2))
    ax = fig.subplot_mosaic([["fw", "rw", "key"], ["ft", "rt", "key"]],
                            width_ratios=[1, 1, 0.4])
    for name in ("rw", "ft", "rt"):
        ax[name].sharex(ax["fw"])
    ordered = [(i, n) for i, n in _ordered(cases, order) if cases[n].wheel is not None]
    for j, axle in enumerate(("front", "rear")):
        wheel, tyre = ax[axle[0] + "w"], ax[axle[0] + "t"]
        for i, name in ordered:
            res = cases[name]
            s = _plain_style(i)
            wheel.plot(res.t, res.wheel[:, j] * 1e3, label=name, **s)
            tyre.plot(res.t, res.tyre_force[:, j] / 1e3, label=name, **s)
        wheel.set_title(f"{axle} wheel", fontsize=10)
        wheel.set_ylabel("wheel heave (mm)")
        tyre.set_ylabel("tyre force (kN), 0 = airborne")
        tyre.set_xlabel("time (s)")
        for a in (wheel, tyre):
            a.grid(alpha=0.3)
            if not ordered:
                _note(a, "no case has wheels (2-DOF cars)")
    _key_axes(ax["key"], [("cases", [Line2D([], [], **{**_plain_style(i), "label": n})
                                     for i, n in ordered])])
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def scenario_figure_set(cases, metrics, title="", order=None):
    """The figures of a scenario's runs: dict of file name (``response.png``,
    ``dampers.png``, ``metrics.png``, and ``wheels.png`` for cars with
    wheels) to Figure, all in one case order (``order``, then ``cases``')."""
    order = full_order(list(cases) + [n for n in metrics if n not in cases], order)
    figures = {"response.png": response_figure(cases, metrics, title, order=order),
               "dampers.png": damper_figure(cases, order=order, title=title),
               "metrics.png": metrics_figure(metrics, order=order, title=title)}
    if any(res.wheel is not None for res in cases.values()):
        figures["wheels.png"] = wheels_figure(cases, title, order=order)
    return figures


def scenario_figures(folder, cases, metrics, title="", order=None):
    """Write :func:`scenario_figure_set` to ``folder``; returns the paths."""
    return _save_all(folder, scenario_figure_set(cases, metrics, title, order))


# ---------------------------------------------------------------- sweeps

def _third_label(result, a):
    return f"{result.third_name} = {result.third_values[a]:g}" if result.third_name else ""


def _sweep_reasons(result, a, key):
    """``{"k=..": reason}`` for the designs of third-axis value ``a`` (distinct reasons)."""
    out = {}
    for k in range(result.stiffness_ratios.size):
        for s in range(result.speeds.size):
            reason = result.reasons((a, k, s)).get(key, "")
            if reason and reason not in out.values():
                out[f"k = {result.stiffness_ratios[k]:g}, {result.speeds[s] * 3.6:g} km/h"] = reason
    return out


def heatmap_figure(result, check=None, third_index=0, title="", *, ax=None):
    """Residual pitch over speed x stiffness ratio, with the chart's curve
    and the simulated optimum.

    Parameters
    ----------
    result : SweepResult
    check : ChartCheck or None
        Its analytic chart curve and the grid's optimum are drawn; None:
        the grid alone.
    third_index : int
        Which value of the sweep's third axis.
    title : str
    ax : Axes, optional
        Drawn into (a colour bar beside it); default: a new Figure.

    Returns
    -------
    matplotlib.figure.Figure
        Undefined designs are grey; the legend is below the axes.
    """
    n3 = result.third_values.size
    if not 0 <= third_index < n3:
        raise ValueError(f"third_index = {third_index}: allowed 0 .. {n3 - 1}")
    fig, ax = _figure_for(ax, (8, 5.8))
    a = third_index
    kmh = result.speeds * 3.6
    grid = np.asarray(result.metrics["residual_pitch_rms"][a], dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        logs = np.where(grid > 0, np.log10(np.where(grid > 0, grid, 1.0)), np.nan)
    cmap = colormaps["viridis"].with_extremes(bad="0.8")
    handles = []
    if np.isfinite(logs).any():
        mesh = ax.pcolormesh(kmh, result.stiffness_ratios, np.ma.masked_invalid(logs),
                             shading="auto", cmap=cmap)
        fig.colorbar(mesh, ax=ax, label="log10 residual pitch RMS / (h/l)")
        if not np.isfinite(logs).all():
            handles.append(Patch(color="0.8", label="undefined"))
    else:
        ax.set_xlim(kmh[0], kmh[-1])
        _note(ax, _undefined_text(_sweep_reasons(result, a, "residual_pitch_rms"),
                                  "every design"), width=50)
    if check is not None:
        halo = [patheffects.withStroke(linewidth=3.5, foreground="k", alpha=0.6)]
        (line,) = ax.plot(kmh, check.chart_ratio[a], color="w", lw=2.0, zorder=3,
                          path_effects=halo, label="analytic chart")
        handles.insert(0, line)
        (line,) = ax.plot(kmh, check.best_residual_ratio[a], color="r", ls="--", lw=1.5,
                          marker="o", ms=3, zorder=4, label="simulated optimum (residual pitch)")
        handles.insert(1, line)
    ax.set_xlabel("speed (km/h)")
    ax.set_ylabel("stiffness ratio k2/k1")
    label = _third_label(result, a)
    ax.set_title(f"{title}, {label}" if title and label else (title or label), fontsize=10)
    if result.stiffness_ratios[-1] != result.stiffness_ratios[0]:
        ax.set_ylim(result.stiffness_ratios[0], result.stiffness_ratios[-1])
    if handles:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0),
                  bbox_transform=_below(ax, 34), ncol=len(handles), fontsize=8, frameon=False)
    return fig


#: The designs of a chart check, and how each is drawn (the chart widest,
#: underneath; the others on top, dashed, with markers).
_DESIGN_STYLE = {
    "chart": ("chart", {"color": "C0", "lw": 2.8, "zorder": 2}),
    "olley": ("Olley 0.8", {"color": "C1", "lw": 1.6, "ls": "--", "marker": "o", "ms": 3.5,
                            "zorder": 4}),
    "equal": ("equal frequencies", {"color": "C2", "lw": 1.4, "ls": "-.", "marker": "s",
                                    "ms": 3, "zorder": 3}),
    "chart_linear": ("chart, linear dampers", {"color": "C3", "lw": 1.4, "ls": ":",
                                               "marker": "^", "ms": 3.5, "zorder": 3}),
}


def speed_curves_figure(result, check, title="", *, fig=None):
    """Sync error, residual and event pitch of the check's designs against speed.

    One curve per design (chart, Olley 0.8, equal frequencies, the chart
    with linear dampers), or with a third axis one chart curve per value.
    The sync error's axis is log from :data:`LOG_FLOOR`, the round-off band
    shaded; a panel with no defined value gets a note. ``fig``: an empty
    figure to draw into. Returns the Figure (panels ``sync``, ``residual``,
    ``event``, ``key``).
    """
    fig = fig if fig is not None else _new_figure((14, 4.4))
    ax = fig.subplot_mosaic([["sync", "residual", "event", "key"]],
                            width_ratios=[1, 1, 1, 0.45])
    kmh = result.speeds * 3.6
    n3 = result.third_values.size
    handles = []
    drawn = {"sync": False, "residual": False, "event": False}
    for a in range(n3):
        for design, (label, style) in _DESIGN_STYLE.items():
            if n3 > 1 and design != "chart":
                continue
            style = dict(style)
            if n3 > 1:
                style.update(color=case_color(a), marker=_MARKERS[a % len(_MARKERS)], ms=3.5,
                             lw=max(2.8 - 0.4 * a, 1.0))
                label = f"chart ({_third_label(result, a)})"
            d = check.designs[design]
            sync = np.asarray(d["sync_height_error"][a], dtype=float)
            line = None
            for panel, values in (("sync", np.where(np.isfinite(sync),
                                                    np.maximum(sync, LOG_FLOOR), np.nan)),
                                  ("residual", d["residual_pitch_rms"][a]),
                                  ("event", d["event_pitch_rms"][a])):
                values = np.asarray(values, dtype=float)
                drawn[panel] |= bool(np.isfinite(values).any())
                (line,) = ax[panel].plot(kmh, values, label=label, **style)
            handles.append(line)
    ax["sync"].set_yscale("log")
    ax["sync"].axhspan(LOG_FLOOR, ROUND_OFF, color="0.9", zorder=0)
    handles.append(Patch(color="0.9", label=f"round-off (< {ROUND_OFF:.0e}; sync)"))
    ax["sync"].set_ylim(bottom=LOG_FLOOR / 2)
    for panel, name in (("sync", "sync |x1 - x2|/h at front 3rd peak"),
                        ("residual", "residual pitch RMS / (h/l)"),
                        ("event", "event pitch RMS / (h/l)")):
        a = ax[panel]
        a.set_xlabel("speed (km/h)")
        a.set_title(name, fontsize=10)
        a.grid(alpha=0.3)
        if not drawn[panel]:
            if kmh.size > 1:
                a.set_xlim(kmh[0], kmh[-1])
            _note(a, "undefined at every speed" + (
                f": {r}" if (r := _one_reason(result, panel)) else ""), width=30)
    _key_axes(ax["key"], [("designs", handles)])
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def _one_reason(result, panel):
    key = {"sync": "sync_height_error", "residual": "residual_pitch_rms",
           "event": "event_pitch_rms"}[panel]
    reasons = list(dict.fromkeys(r for a in range(result.third_values.size)
                                 for r in _sweep_reasons(result, a, key).values()))
    return reasons[0] if len(reasons) == 1 else ""


def sweep_figure_set(result, check, title=""):
    """A sweep's figures: ``heatmap.png`` (``heatmap-<i>.png`` per third-axis
    value) and ``speed-curves.png`` (dict of file name to Figure)."""
    n3 = result.third_values.size
    figures = {("heatmap.png" if n3 == 1 else f"heatmap-{a}.png"):
               heatmap_figure(result, check, a, title) for a in range(n3)}
    figures["speed-curves.png"] = speed_curves_figure(result, check, title)
    return figures


def sweep_figures(folder, result, check, title=""):
    """Write :func:`sweep_figure_set` to ``folder``; returns the paths."""
    return _save_all(folder, sweep_figure_set(result, check, title))


# ---------------------------------------------------------------- the chart

def _chart_note(ax, note, points=38):
    if note:
        ax.annotate(note, xy=(0.0, 0.0), xycoords=_below(ax, points), ha="left", va="top",
                    fontsize=6, color="0.35", annotation_clip=False)


def k_tau_figure(spec, zeta, note="", *, ax=None):
    """The chart's ``k`` against ``tau`` for each ``epsilon`` of ``spec`` at
    damping ratio ``zeta`` (the paper's Figures 4-6).

    ``ax``: drawn into (default: a new Figure). The legend is outside the
    axes, on the right; where no flat ride exists in the range, a note.
    Returns the Figure.
    """
    from halfcar.analysis.chart import min_speed, stiffness_ratio

    fig, ax = _figure_for(ax, (7.5, 4.8))
    tau = np.linspace(spec.tau_min, spec.tau_max, 400)
    tau_limit = spec.wheelbase / min_speed(spec.wheelbase, zeta, spec.f1)
    any_defined = False
    for i, eps in enumerate(spec.epsilons):
        k = stiffness_ratio(tau, eps, zeta, spec.f1)
        any_defined |= bool(np.isfinite(k).any())
        ax.plot(tau, k, color=case_color(i), lw=1.6, label=f"eps = {eps:.2f}")
    if tau_limit <= spec.tau_max:
        ax.axvline(tau_limit, color="0.4", ls=":", lw=1,
                   label=f"no flat ride past\ntau = {tau_limit:.3f} s")
    ax.set_xlabel("tau = l / v (s)")
    ax.set_ylabel("k = k2 / k1")
    ax.set_title(f"flat-ride stiffness ratio, ideal damper, zeta1 = {zeta:g}, "
                 f"f1 = {spec.f1:g} Hz", fontsize=9)
    if any_defined:
        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
        ax.yaxis.set_minor_formatter(FormatStrFormatter("%g"))
        ax.tick_params(axis="y", which="minor", labelsize=7)
    else:
        ax.set_xlim(spec.tau_min, spec.tau_max)
        _note(ax, f"no flat ride in this range: tau > {tau_limit:.3f} s "
                  f"(below {spec.wheelbase / tau_limit * 3.6:.3g} km/h)", width=40)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    _chart_note(ax, note)
    return fig


def _nice_levels(grid):
    nice = np.array([0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.6, 1.8, 2.0, 2.5,
                     3.0, 4.0, 5.0, 7.0, 10.0, 20.0, 50.0])
    lo, hi = np.nanmin(grid), np.nanmax(grid)
    levels = nice[(nice >= lo * 0.9) & (nice <= hi * 1.1)]
    return levels if levels.size >= 2 else np.linspace(lo, hi if hi > lo else lo * 1.01 + 1e-9, 5)


def design_chart_figure(spec, note="", *, ax=None):
    """The design chart: ``k`` over ``(tau, eps)`` at the first damping ratio
    of ``spec``, with the street-car box and the passive example (the
    paper's Figure 7).

    Contour labels are white with a dark halo (legible on dark and light
    fills); the legend is below the axes. ``ax``: drawn into (a colour bar
    beside it; default: a new Figure). Returns the Figure.
    """
    from halfcar.analysis.chart import stiffness_ratio

    fig, ax = _figure_for(ax, (7.5, 6.0))
    zeta = spec.zetas[0]
    t = np.linspace(spec.tau_min, spec.tau_max, 300)
    # Around the chart's epsilons, inside (0, 1) where the chart exists.
    e = np.linspace(max(min(spec.epsilons) - 0.05, 0.005),
                    min(max(spec.epsilons) + 0.05, 0.995), 200)
    grid = stiffness_ratio(t[None, :], e[:, None], zeta, spec.f1)
    halo = [patheffects.withStroke(linewidth=2.2, foreground="k")]
    if np.isfinite(grid).any():
        levels = _nice_levels(grid)
        cs = ax.contourf(t, e, grid, levels=levels, cmap="viridis", extend="both")
        lines = ax.contour(t, e, grid, levels=levels, colors="w", linewidths=0.6, alpha=0.7)
        for label in ax.clabel(lines, fmt="%g", fontsize=7.5, colors="w"):
            label.set_path_effects(halo)
        fig.colorbar(cs, ax=ax, label="k = k2 / k1", format="%g")
    else:
        _note(ax, "no flat ride in this range (tau past C(zeta)/w1 everywhere)", width=40)
    box = Rectangle((0.1, 0.4), 0.875 - 0.1, 0.2, fill=False, ec="w", lw=2, ls="--",
                    path_effects=[patheffects.withStroke(linewidth=3.5, foreground="0.2",
                                                         alpha=0.5)])
    ax.add_patch(box)
    box_key = Patch(fill=False, ec="0.2", lw=1.5, ls="--",
                    label="street cars: 0.1 < tau < 0.875 s, 0.4 < eps < 0.6")
    tau_ex = spec.wheelbase / spec.example_speed
    k_ex = float(stiffness_ratio(tau_ex, spec.example_epsilon, zeta, spec.f1))
    (star,) = ax.plot([tau_ex], [spec.example_epsilon], "r*", ms=14, mec="w", mew=0.8, zorder=5,
            label=f"passive example: l = {spec.wheelbase:g} m, "
                  f"{spec.example_speed * 3.6:g} km/h, k = {k_ex:.3f}")
    ax.set_xlim(spec.tau_min, spec.tau_max)
    ax.set_ylim(e[0], e[-1])
    ax.set_xlabel("tau = l / v (s)")
    ax.set_ylabel("eps = a1 / l")
    ax.set_title(f"design chart, ideal damper, zeta1 = {zeta:g}, f1 = {spec.f1:g} Hz",
                 fontsize=9)
    ax.legend(handles=[box_key, star], fontsize=8, loc="upper left", bbox_to_anchor=(0.0, 0.0),
              bbox_transform=_below(ax, 34), frameon=False, borderaxespad=0.0)
    _chart_note(ax, note, points=74)
    return fig


def chart_figure_set(spec, note=""):
    """The paper's Figures 4-7 from the analytic chart: one
    ``k-vs-tau-zeta-<z>.png`` per damping ratio and ``design-chart.png``
    (dict of file name to Figure)."""
    figures = {f"k-vs-tau-zeta-{zeta:g}.png": k_tau_figure(spec, zeta, note)
               for zeta in spec.zetas}
    figures["design-chart.png"] = design_chart_figure(spec, note)
    return figures


def chart_figures(folder, spec, note):
    """Write :func:`chart_figure_set` to ``folder``; returns the paths."""
    return _save_all(folder, chart_figure_set(spec, note))


# ---------------------------------------------------------------- drives

def _bump_label(bump, sep=" / "):
    h, length, v = bump
    return f"{h * 100:.0f} cm x {length:g} m{sep}{v * 3.6:.0f} km/h"


def drive_figure(result, title="", *, fig=None):
    """Residual and event pitch per bump for each car of a drive.

    One colour and one legend entry per car (with its mean), the legend
    outside the bars; an undefined value is labelled. ``fig``: an empty
    figure to draw into. Returns the Figure.
    """
    fig = fig if fig is not None else _new_figure((12.5, 4.4))
    ax = fig.subplot_mosaic([["residual", "event", "key"]], width_ratios=[1, 1, 0.42])
    cars = list(result.metrics)
    n = len(result.bumps)
    width = 0.8 / max(len(cars), 1)
    labels = [_bump_label(b, "\n") for b in result.bumps]
    means = {car: [] for car in cars}
    for panel, key, name in (("residual", "residual_pitch_rms", "residual pitch RMS / (h/l)"),
                             ("event", "event_pitch_rms", "event pitch RMS / (h/l)")):
        a = ax[panel]
        for c, car in enumerate(cars):
            values = np.array([getattr(m, key) for m in result.metrics[car]], dtype=float)
            x = np.arange(n) + (c - (len(cars) - 1) / 2) * width
            a.bar(x, np.where(np.isfinite(values), values, 0.0), width, color=case_color(c),
                  zorder=2)
            for xi, v in zip(x, values):
                if not math.isfinite(v):
                    a.text(xi, 0.0, " undefined", rotation=90, ha="center", va="bottom",
                           fontsize=6.5, color="0.35", zorder=3)
            means[car].append(f"{panel} {_fmt(np.mean(values)) if values.size else '—'}")
        a.set_xticks(range(n), labels, fontsize=7.5)
        a.set_title(name, fontsize=10)
        a.grid(alpha=0.3, axis="y")
        if n and not any(math.isfinite(getattr(m, key)) for car in cars
                         for m in result.metrics[car]):
            _note(a, _undefined_text({car: result.metrics[car][0].reason(key)
                                      for car in cars}, "every car"), width=30)
    key_handles = [Patch(color=case_color(c), label=f"{car}\n  mean: " + ", ".join(means[car]))
                   for c, car in enumerate(cars)]
    _key_axes(ax["key"], [("cars", key_handles)])
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def _fmt(x):
    return "—" if not math.isfinite(x) else f"{x:.4f}"


def drive_response_figure(result, title="", *, fig=None, columns=5):
    """Each bump's runs of a drive: front and rear heave (mm) above pitch
    (/(h/l)), one panel pair per bump (titled with the bump), one colour
    and one legend entry per car.

    ``fig``: an empty figure to draw into; ``columns``: bumps per row.
    Returns the Figure.
    """
    cars = list(result.runs)
    n = len(result.bumps)
    ncol = max(1, min(columns, n))
    nrow = max(1, math.ceil(n / ncol))
    fig = fig if fig is not None else _new_figure((2.9 * ncol + 2.2, 4.2 * nrow + 0.4))
    gs = fig.add_gridspec(2 * nrow, ncol + 1, width_ratios=[1] * ncol + [0.55])
    first_heave = first_pitch = None
    for b, bump in enumerate(result.bumps):
        r, c = divmod(b, ncol)
        heave = fig.add_subplot(gs[2 * r, c], sharey=first_heave)
        pitch = fig.add_subplot(gs[2 * r + 1, c], sharex=heave, sharey=first_pitch)
        first_heave, first_pitch = first_heave or heave, first_pitch or pitch
        for i, car in enumerate(cars):
            res = result.runs[car][b]
            s = _plain_style(i)
            heave.plot(res.t, res.front * 1e3, label=f"{car}: front", **s)
            heave.plot(res.t, res.rear * 1e3, ls="--", label=f"{car}: rear",
                       **{**s, "lw": max(s["lw"] - 0.6, 0.9)})
            h = res.road.reference_height
            pitch.plot(res.t, res.pitch * (res.vehicle.wheelbase / h if h else 1.0), label=car,
                       **s)
            m = result.metrics[car][b]
            if math.isfinite(m.third_peak_time):
                t3 = m.third_peak_time
                heave.plot([t3], [np.interp(t3, res.t, res.front) * 1e3], "o", mfc="none",
                           color=s["color"], ms=7, mew=1.4, zorder=5)
        res0 = result.runs[cars[0]][b] if cars else None
        if res0 is not None:
            heave.plot(res0.t, res0.road_front * 1e3, color="0.45", lw=0.9, zorder=1)
        heave.set_title(f"bump {b}: " + _bump_label(bump, "\n"), fontsize=8)
        pitch.axhline(0.0, color="0.6", lw=0.6, zorder=1)
        pitch.set_xlabel("time (s)", fontsize=8)
        for a in (heave, pitch):
            a.grid(alpha=0.3)
            a.tick_params(labelsize=7)
        if c == 0:
            heave.set_ylabel("heave (mm)", fontsize=8)
            pitch.set_ylabel("pitch / (h/l)", fontsize=8)
        heave.tick_params(labelbottom=False)
    key = fig.add_subplot(gs[:, ncol])
    _key_axes(key, [("cars", [Line2D([], [], **{**_plain_style(i), "label": car})
                              for i, car in enumerate(cars)]),
                    ("lines", [Line2D([], [], color="k", lw=1.6, label="front heave"),
                               Line2D([], [], color="k", lw=1.0, ls="--", label="rear heave"),
                               Line2D([], [], color="0.45", lw=0.9, label="road: front"),
                               Line2D([], [], color="k", marker="o", mfc="none", ls="none",
                                      label="front third peak")])])
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def drive_figure_set(result, title=""):
    """A drive's figures: ``drive.png`` (metrics per bump) and
    ``drive-response.png`` (the runs per bump), dict of file name to Figure."""
    return {"drive.png": drive_figure(result, title),
            "drive-response.png": drive_response_figure(result, title)}


def drive_figures(folder, result, title=""):
    """Write :func:`drive_figure_set` to ``folder``; returns the paths."""
    return _save_all(folder, drive_figure_set(result, title))


# ---------------------------------------------------------------- results files

def scenario_order(text):
    """The case names of a scenario's TOML text, in the file's order
    (``["base"]`` with no ``[[case]]``); None if the text is not a scenario."""
    import tomllib

    try:
        data = tomllib.loads(text or "")
    except (tomllib.TOMLDecodeError, TypeError):
        return None
    if not data:
        return None
    raw = data.get("case")
    if raw is None:
        return ["base"]
    if not isinstance(raw, list):
        return None
    return [c.get("name") for c in raw if isinstance(c, dict) and isinstance(c.get("name"), str)]


_DRIVE_CASE = re.compile(r"^(?P<car>.+)-bump(?P<bump>\d+)$")


def drive_from_results(data):
    """The :class:`~halfcar.analysis.drive.DriveResult` of a results file
    written by ``halfcar drive`` (cases ``<car>-bump<i>`` for each car of
    :data:`~halfcar.analysis.drive.CARS` and each bump, and a ``[drive]``
    table in its scenario); None for any other file."""
    import tomllib

    from halfcar.analysis.drive import CARS, DriveResult
    from halfcar.model.road import Bump

    try:
        if "drive" not in tomllib.loads(data.attrs.get("scenario", "") or ""):
            return None
    except (tomllib.TOMLDecodeError, TypeError):
        return None
    found = {}
    for name in data.cases:
        m = _DRIVE_CASE.match(name)
        if m is None or m["car"] not in CARS:
            return None
        found[(m["car"], int(m["bump"]))] = name
    n = len(found) // len(CARS)
    if n == 0 or set(found) != {(car, i) for car in CARS for i in range(n)}:
        return None
    runs = {car: [data.cases[found[car, i]] for i in range(n)] for car in CARS}
    if any(not isinstance(res.road, Bump) for rs in runs.values() for res in rs):
        return None
    metrics = {car: [data.metrics.get(found[car, i]) for i in range(n)] for car in CARS}
    if any(m is None for ms in metrics.values() for m in ms):
        return None
    bumps = tuple((float(r.road.height), float(r.road.length), float(r.speed))
                  for r in runs[CARS[0]])
    ratios = {car: np.array([r.vehicle.stiffness_ratio for r in runs[car]]) for car in CARS}
    return DriveResult(bumps, ratios, runs, metrics)


def results_figure_set(data, title=""):
    """The figures of a results file read back (:func:`~halfcar.io.hdf5.read_results`):
    those its command wrote (a drive's :func:`drive_figure_set`, or
    :func:`scenario_figure_set` in the order of the stored scenario's cases)."""
    drive = drive_from_results(data)
    if drive is not None:
        return drive_figure_set(drive, title)
    order = scenario_order(data.attrs.get("scenario", ""))
    return scenario_figure_set(data.cases, data.metrics, title, order=order)


def results_figures(folder, data, title=""):
    """Write :func:`results_figure_set` to ``folder`` (``halfcar plot``); returns the paths."""
    return _save_all(folder, results_figure_set(data, title))
