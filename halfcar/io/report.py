"""The paper check as a report: ``paper-check.md`` and its figures.

:func:`write_report` runs every check of :mod:`halfcar.analysis.paper_check`
(the paper's five claims and the four questions it leaves open) and writes
one markdown document with a section per claim: a paragraph on what the
paper claims, what was run and what the numbers show, a table of the
simulator's numbers, a figure, and the commands that reproduce it.

The document is reproducible bit for bit: it holds no date or path, only the
halfcar version, and the numbers come from deterministic runs. Figures are
built on :class:`matplotlib.figure.Figure` with an Agg canvas (never pyplot,
never ``matplotlib.use``) and written by :func:`halfcar.io.plots.save_figure`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from halfcar._version import __version__
from halfcar.analysis import paper_check as pc
from halfcar.io.plots import LOG_FLOOR, ROUND_OFF, save_figure

#: The document's file name in the report folder.
DOCUMENT = "paper-check.md"

_PY = 'python -c "from halfcar.analysis import paper_check as pc; print(pc.{}().summary())"'


# ---------------------------------------------------------------- formatting

def _g(x, digits=4):
    """A number in ``digits`` significant digits; NaN as an em dash."""
    x = float(x)
    return "—" if not math.isfinite(x) else format(x, f".{digits}g")


def _e(x, digits=1):
    """A small number in exponent form (``0`` for an exact zero)."""
    x = float(x)
    if not math.isfinite(x):
        return "—"
    return "0" if x == 0.0 else format(x, f".{digits}e")


def _kmh(v):
    return format(float(v) * 3.6, ".0f")


def _pct(x):
    return format(100.0 * float(x), ".1f") + " %"


def _table(header, rows, text_columns=(0,)):
    """A markdown table: a header row, an alignment row (numbers right,
    the ``text_columns`` left), the rows."""
    lines = ["| " + " | ".join(header) + " |",
             "|" + "|".join(" --- " if i in text_columns else " ---: "
                            for i in range(len(header))) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _reproduce(*commands):
    return "Reproduce:\n\n```bash\n" + "\n".join(commands) + "\n```"


# ---------------------------------------------------------------- figures

def _figure(ncols=2, width=10.5, height=4.0):
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, ncols, squeeze=False)[0]
    return fig, axes


def _log(values):
    """``|values|`` floored at :data:`LOG_FLOOR` for a log axis (exact zeros)."""
    return np.maximum(np.abs(np.asarray(values, dtype=float)), LOG_FLOOR)


def _round_off(ax):
    """Shade the round-off band of a log axis of sync errors."""
    ax.axhspan(LOG_FLOOR / 2, ROUND_OFF, color="0.9", zorder=0)
    ax.text(0.01, ROUND_OFF / 8, "round-off", transform=ax.get_yaxis_transform(),
            fontsize=7, color="0.35", va="top")
    ax.set_yscale("log")
    ax.set_ylim(LOG_FLOOR / 2, None)


def _grouped_bars(ax, labels, series, ylabel):
    """Bars of ``series`` (name -> values) grouped by ``labels``."""
    n = len(series)
    x = np.arange(len(labels))
    width = 0.8 / n
    for i, (name, values) in enumerate(series.items()):
        ax.bar(x + (i - (n - 1) / 2) * width, values, width, label=name, color=f"C{i}")
    ax.set_xticks(x, labels, fontsize=7.5)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7.5, frameon=False)


@dataclass(frozen=True)
class Section:
    """One section of the report: its heading, body (markdown, figure
    reference included) and figure."""

    heading: str
    summary: str
    body: str
    figure: str
    fig: Figure


def _section(heading, summary, paragraph, table, figure_name, fig, caption, commands):
    body = "\n\n".join([paragraph, table, f"![{caption}]({figure_name})", _reproduce(*commands)])
    return Section(heading, summary, body, figure_name, fig)


# ---------------------------------------------------------------- claim 1

def _claim_linear(r: pc.LinearDampers) -> Section:
    lin, ide = r.meeting["linear"], r.meeting["ideal"]
    i28 = int(np.argmin(np.abs(r.speeds - r.scan_speed)))
    best_lin, best_ide = r.best_sync_error("linear"), r.best_sync_error("ideal")
    formula_gap = float(np.max(np.abs(lin["ratio"] / r.linear_formula_ratio - 1.0)))
    ideal_gap = float(np.max(np.abs(ide["ratio"] / r.chart_ratio - 1.0)))
    chart_miss = np.abs(r.at_chart["linear"]["sync_time_error"])
    meets = best_lin < 1e-12
    verdict = ("The simulator does not bear this out as a statement about the third peaks. "
               if meets else "The simulator bears this out. ")
    less = lin["residual_pitch_rms"][i28] < ide["residual_pitch_rms"][i28]
    paragraph = (
        "**Claim (paper §4).** No linear suspension gives a flat ride: for the rear to catch "
        "the front and then move with it, its frequency and damping would have to change "
        "after the meeting, which a linear suspension cannot do. **Run.** The reference "
        "sedan over the step with linear dampers and, for comparison, ideal dampers of the "
        "same extension coefficients (the rear's damping ratio kept equal to the front's), "
        f"at {', '.join(_kmh(v) for v in r.speeds)} km/h. At each speed the simulator "
        "searches the stiffness ratio k for the value where the third peaks come together "
        "in time (a root of the simulated sync time error, found without the chart), and "
        "reports both sync errors there and at the chart's k. **Result.** " + verdict +
        "The ideal damper meets at the chart's k (the simulated meeting k is the chart's to "
        f"{_e(ideal_gap)}; worst sync error {_e(best_ide)}). The "
        "linear car misses at the chart's k (its third peaks "
        f"{_g(chart_miss.min(), 2)} to {_g(chart_miss.max(), 2)} s apart), but "
        + ("it meets just as exactly at a k of its own "
           f"({_g(lin['ratio'][i28], 5)} at {_kmh(r.scan_speed)} km/h against the chart's "
           f"{_g(r.chart_ratio[i28], 5)}; worst sync error {_e(best_lin)}). A linear corner's "
           "step response is one curve in w t whatever its stiffness, so two linear corners "
           "of equal damping ratio can be timed to meet at any peak; the simulated k agrees "
           f"with that closed form (`paper_check.linear_chart_ratio`) to {_e(formula_gap)}. "
           if meets else
           f"no k makes it meet (worst sync error at the best k {_e(best_lin)}). ")
        + "Neither car then moves with the front: after the meeting the rear, still the "
        f"faster, drifts away, leaving a residual pitch RMS of "
        f"{_g(ide['residual_pitch_rms'][i28], 3)} (ideal) and "
        f"{_g(lin['residual_pitch_rms'][i28], 3)} (linear) at {_kmh(r.scan_speed)} km/h"
        + (" — the linear car, damped both ways, pitches less. " if less else ". ")
        + ("What holds of the claim is that the chart belongs to the ideal damper, and that "
           "no damper keeps front and rear together after the meeting; the meeting itself "
           "is open to linear dampers too." if meets else ""))
    rows = []
    for j, v in enumerate(r.speeds):
        rows.append([_kmh(v), _g(r.chart_ratio[j], 5),
                     _e(max(ide["sync_height_error"][j], abs(ide["sync_time_error"][j]))),
                     _g(lin["ratio"][j], 5), _g(r.linear_formula_ratio[j], 5),
                     _e(max(lin["sync_height_error"][j], abs(lin["sync_time_error"][j]))),
                     _e(r.at_chart["linear"]["sync_time_error"][j], 2),
                     _e(r.at_chart["linear"]["sync_height_error"][j], 2),
                     _g(ide["residual_pitch_rms"][j], 3), _g(lin["residual_pitch_rms"][j], 3)])
    table = _table(["km/h", "k chart", "ideal: sync error",
                    "linear: meeting k", "linear: closed form", "linear: sync error",
                    "linear at chart k: dt (s)", "linear at chart k: abs(dx)/h",
                    "residual, ideal", "residual, linear"], rows)
    table += ("\n\nIdeal: sync error at its simulated meeting k (the chart's). "
              "Sync error: the larger of the sync height error abs(x1 - x2)/h at the "
              "front's third peak and the sync time error abs(t3f - t3r) in s, at the "
              "meeting k; residual: pitch RMS/(h/l) over the 2 s after the front's third "
              "peak, at the meeting k.")
    fig, (a, b) = _figure()
    for i, (name, color) in enumerate((("ideal", "C0"), ("linear", "C3"))):
        a.plot(r.scan_ratios, _log(r.scan[name]["sync_time_error"]), color=color,
               label=f"{name}: abs(sync time error) (s)")
        a.plot(r.scan_ratios, _log(r.scan[name]["sync_height_error"]), color=color, ls="--",
               label=f"{name}: sync height error abs(dx)/h")
    a.axvline(r.chart_ratio[i28], color="C0", lw=0.8, ls=":")
    a.axvline(lin["ratio"][i28], color="C3", lw=0.8, ls=":")
    _round_off(a)
    a.set_xlabel("stiffness ratio k = k2/k1")
    a.set_ylabel("sync error")
    a.set_title(f"sync errors over k at {_kmh(r.scan_speed)} km/h (grid of "
                f"{r.scan_ratios.size}; dotted: meeting k)", fontsize=9)
    a.legend(fontsize=7, frameon=False, loc="lower left")
    kmh = r.speeds * 3.6
    b.plot(kmh, ide["residual_pitch_rms"], "o-", color="C0", label="ideal, at its meeting k")
    b.plot(kmh, lin["residual_pitch_rms"], "s-", color="C3", label="linear, at its meeting k")
    b.set_yscale("log")
    b.set_xlabel("speed (km/h)")
    b.set_ylabel("residual pitch RMS / (h/l)")
    b.set_title("pitch left after the meeting", fontsize=9)
    b.legend(fontsize=7.5, frameon=False)
    summary = ("Linear dampers meet at the third peak too, at a k of their own "
               f"({_g(lin['ratio'][i28], 4)} "
               f"against the chart's {_g(r.chart_ratio[i28], 4)} at {_kmh(r.scan_speed)} km/h; "
               f"sync error {_e(best_lin)} against {_e(best_ide)} for the ideal damper); "
               "the chart itself is the ideal damper's." if meets else
               f"Linear dampers never meet (best sync error {_e(best_lin)} against "
               f"{_e(best_ide)} for the ideal damper).")
    return _section("Claim 1: no linear suspension gives a flat ride", summary, paragraph, table,
                    "claim-1-linear-dampers.png", fig,
                    "Sync errors over k for linear and ideal dampers; residual pitch at the "
                    "meeting",
                    ["halfcar run scenarios/paper-linear-dampers.toml --force",
                     _PY.format("linear_dampers")])


# ---------------------------------------------------------------- claim 2

def _claim_chart(r: pc.ChartFlatRide) -> Section:
    dh = float(np.max(r.sync_height_error))
    dt = float(np.max(np.abs(r.sync_time_error)))
    t_dev = float(np.max(np.abs(r.third_peak_time - r.closed_form_time)))
    h_dev = float(np.max(np.abs(r.third_peak_height - r.closed_form_height)))
    ok = dh < 1e-12 and dt < 1e-12
    paragraph = (
        "**Claim (paper §6).** With the ideal damper (damping in extension only) and the "
        "rear damping ratio equal to the front's, front and rear reach their third peak at "
        "the same time and height when the stiffness ratio follows the chart, "
        "k = eps/(1 - eps)/(1 - tau w1/C)^2 with C = pi (1 + 2/sqrt(1 - zeta^2)) and "
        "tau = l/v. **Run.** The reference sedan with the chart's k over the step at "
        f"{len(r.speeds)} speeds from {_kmh(r.speeds.min())} to {_kmh(r.speeds.max())} km/h; "
        "the sync errors at the front's third peak, and that peak's time and height against "
        "the closed form (C/w1 and 1 + V^2, V = exp(-pi zeta/sqrt(1 - zeta^2))). "
        "**Result.** " + ("Confirmed. " if ok else "Not confirmed. ") +
        f"The largest sync height error is {_e(dh)} and the largest sync time error "
        f"{_e(dt)} s: round-off, at every speed. The front's third peak comes at "
        f"{_g(r.closed_form_time[0], 6)} s and {_g(r.closed_form_height[0], 6)} of the step, "
        f"as the closed form says (largest deviations {_e(t_dev)} s and {_e(h_dev)}).")
    rows = [[_kmh(v), _g(r.tau[j], 4), _g(r.chart_ratio[j], 5), _g(r.rear_frequency[j], 4),
             _g(r.third_peak_time[j], 6), _g(r.third_peak_height[j], 6),
             _e(r.sync_height_error[j]), _e(r.sync_time_error[j])]
            for j, v in enumerate(r.speeds)]
    table = _table(["km/h", "tau (s)", "k chart", "f2 (Hz)", "front t3 (s)",
                    "front x3 / h", "sync abs(dx)/h", "sync dt (s)"], rows)
    fig, (a, b) = _figure()
    res = r.response
    a.plot(res["t"], res["road_front"] * 100, color="0.6", lw=0.8, label="road, front")
    a.plot(res["t"], res["road_rear"] * 100, color="0.6", lw=0.8, ls="--", label="road, rear")
    a.plot(res["t"], res["front"] * 100, color="C0", label="front heave")
    a.plot(res["t"], res["rear"] * 100, color="C1", label="rear heave")
    for axle, color in ((0, "C0"), (1, "C1")):
        p = res["peaks"][axle]
        a.plot(p[:, 0], p[:, 1] * 100, "o", color=color, ms=4)
    a.annotate("third peaks meet", (res["peaks"][0, 2, 0], res["peaks"][0, 2, 1] * 100),
               xytext=(20, 18), textcoords="offset points", fontsize=8,
               arrowprops={"arrowstyle": "->", "lw": 0.8})
    a.set_xlabel("time (s)")
    a.set_ylabel("heave (cm)")
    a.set_title(f"the chart's k at {_kmh(r.response_speed)} km/h, 5 cm step", fontsize=9)
    a.legend(fontsize=7, frameon=False, loc="lower right")
    kmh = r.speeds * 3.6
    b.plot(kmh, _log(r.sync_height_error), "o-", label="sync height error abs(dx)/h")
    b.plot(kmh, _log(r.sync_time_error), "s--", label="abs(sync time error) (s)")
    _round_off(b)
    b.set_ylim(LOG_FLOOR / 2, 1e-1)
    b.set_xlabel("speed (km/h)")
    b.set_ylabel("sync error at the chart's k")
    b.set_title("at every speed (exact zeros drawn at 1e-17)", fontsize=9)
    b.legend(fontsize=7.5, frameon=False)
    summary = (("Confirmed" if ok else "Not confirmed") + f": sync errors at most {_e(dh)} "
               f"(height) and {_e(dt)} s (time) at {len(r.speeds)} speeds, "
               f"{_kmh(r.speeds.min())}-{_kmh(r.speeds.max())} km/h.")
    return _section("Claim 2: the ideal damper and the chart give a flat ride", summary,
                    paragraph,
                    table, "claim-2-chart-flat-ride.png", fig,
                    "Front and rear meet at the third peak; sync errors at round-off",
                    ["halfcar run scenarios/sedan-step.toml --force",
                     "halfcar run scenarios/paper-chart-speeds.toml --force",
                     _PY.format("chart_flat_ride")])


# ---------------------------------------------------------------- claim 3

def _claim_tau(r: pc.StiffnessAgainstTau) -> Section:
    s = r.summary()
    ok = r.chart_increasing and r.simulated_increasing and s["max_relative_gap"] < 1e-12
    paragraph = (
        "**Claim (paper §6, Figures 4-5).** The stiffness ratio for a flat ride rises with "
        "tau = l/v for every mass distribution eps: the slower the car, the later the rear "
        "is excited and the faster it must be to catch the front by its third peak. "
        f"**Run.** A sweep (`halfcar.sweep`) over {r.taus.size} values of tau from "
        f"{_g(r.taus.min(), 3)} to {_g(r.taus.max(), 3)} s (speeds {_kmh(r.speeds.min())} to "
        f"{_kmh(r.speeds.max())} km/h) x {r.sweep_ratios.size} stiffness ratios from "
        f"{_g(r.sweep_ratios.min(), 3)} to {_g(r.sweep_ratios.max(), 3)}; at each tau the k "
        "where the simulated third peaks meet, read off the grid (the sign change of the "
        "sync time error, interpolated) and then refined to round-off, against the chart. "
        "**Result.** " + ("Confirmed. " if ok else "Not confirmed. ") +
        f"The chart rises with tau for every eps from {_g(r.epsilons.min(), 2)} to "
        f"{_g(r.epsilons.max(), 2)}"
        + ("" if r.chart_increasing else " (it does not: see the figure)")
        + ", and so does the simulated optimum, from "
        f"{_g(r.simulated_ratio[0], 4)} at tau = {_g(r.taus[0], 3)} s to "
        f"{_g(r.simulated_ratio[-1], 4)} at {_g(r.taus[-1], 3)} s; it matches the chart to "
        f"{_e(s['max_relative_gap'])} (relative), the grid's estimate to "
        f"{_e(s['max_grid_relative_gap'])}.")
    rows = [[_g(t, 4), _kmh(v), _g(r.chart_ratio[j], 6), _g(r.grid_ratio[j], 6),
             _g(r.simulated_ratio[j], 6),
             _e(abs(r.simulated_ratio[j] / r.chart_ratio[j] - 1.0))]
            for j, (t, v) in enumerate(zip(r.taus, r.speeds))]
    table = _table(["tau (s)", "km/h", "k chart", "k sweep grid", "k simulated",
                    "relative gap"], rows)
    fig, (a, b) = _figure()
    for i, eps in enumerate(r.epsilons):
        a.plot(r.curve_taus, r.curves[i], color=colormaps["viridis"](i / max(len(r.epsilons)
                                                                               - 1, 1)),
               label=f"eps = {eps:.2f}")
    eps = f"eps = {pc.A1 / (pc.A1 + pc.A2):.2f}"
    a.plot(r.taus, r.simulated_ratio, "kx", ms=6, label=f"simulated, {eps}")
    a.set_xlabel("tau = l/v (s)")
    a.set_ylabel("k = k2/k1 for a flat ride")
    a.set_title("the chart (zeta = 0.5, f1 = 1 Hz) and the simulated optimum", fontsize=9)
    a.set_ylim(0, 6)
    a.legend(fontsize=7, frameon=False, ncol=2)
    grid = np.log10(_log(r.sweep_sync_time))
    mesh = b.pcolormesh(r.taus, r.sweep_ratios, grid, shading="nearest",
                        cmap=colormaps["magma"], vmin=-6, vmax=0)
    fig.colorbar(mesh, ax=b, label="log10 abs(sync time error) (s)")
    b.plot(r.curve_taus, r.sedan_curve, color="w", lw=1.5, label=f"chart, {eps}")
    b.plot(r.taus, r.simulated_ratio, "c.", ms=7, label="simulated optimum")
    b.set_ylim(r.sweep_ratios.min(), r.sweep_ratios.max())
    b.set_xlabel("tau = l/v (s)")
    b.set_ylabel("k = k2/k1")
    b.set_title("the sweep: sync time error over (tau, k)", fontsize=9)
    b.legend(fontsize=7, frameon=False, loc="upper left")
    summary = (("Confirmed" if ok else "Not confirmed") + ": the chart and the simulated "
               f"optimum both rise with tau ({_g(r.simulated_ratio[0], 3)} to "
               f"{_g(r.simulated_ratio[-1], 3)} over tau = {_g(r.taus[0], 2)}-"
               f"{_g(r.taus[-1], 3)} s) and agree to {_e(s['max_relative_gap'])}.")
    return _section("Claim 3: k rises with tau", summary, paragraph, table, "claim-3-k-tau.png",
                    fig,
                    "The chart k(tau) and the simulated optimum of a sweep",
                    ["halfcar sweep scenarios/chart-check.toml --force",
                     "halfcar chart scenarios/paper-charts.toml --force",
                     _PY.format("stiffness_against_tau")])


# ---------------------------------------------------------------- claim 4

def _claim_passive(r: pc.PassiveOneSpeed) -> Section:
    gap = np.abs(r.simulated_flat_speed / r.chart_flat_speed - 1.0)
    below = 1.0 - r.residual_min_speed / r.simulated_flat_speed
    ok = bool(np.all(gap < 1e-9))
    dt = np.abs(r.curves["sync_time_error"])
    paragraph = (
        "**Claim (paper §7).** A passive suspension gives a flat ride at one speed only, set "
        "by its geometry and springs. **Run.** Passive cars, each with the chart's k for "
        f"one design speed ({', '.join(_kmh(v) for v in r.design_speeds)} km/h), over the "
        f"step at every speed from {_kmh(r.speeds.min())} to {_kmh(r.speeds.max())} km/h; "
        "for each, the speed where its simulated third peaks meet (a root of the sync time "
        "error over speed) and the speed of least residual pitch. **Result.** "
        + ("Confirmed. " if ok else "Not confirmed. ")
        + "Each car's third peaks meet at one speed, its design speed ("
        + ", ".join(_g(v * 3.6, 8) for v in r.simulated_flat_speed)
        + f" km/h; the chart's inverse to {_e(gap.max())}); away from it the peaks part "
        f"steadily (sync time error up to {_g(np.nanmax(dt), 2)} s on the grid). The "
        "residual pitch, though, is least at a lower speed, "
        + ", ".join(_g(v * 3.6, 3) for v in r.residual_min_speed)
        + f" km/h ({_pct(below.min())} to {_pct(below.max())} below the flat speed): the "
        "flat speed is where the peaks meet, not where the pitch that follows is least "
        "(open question (a)).")
    rows = [[_kmh(r.design_speeds[j]), _g(r.ratios[j], 5), _g(r.chart_flat_speed[j] * 3.6, 8),
             _g(r.simulated_flat_speed[j] * 3.6, 8), _g(r.residual_min_speed[j] * 3.6, 4),
             _g(r.residual_at_flat[j], 3), _g(r.residual_min[j], 3)]
            for j in range(r.design_speeds.size)]
    table = _table(["design km/h", "k (fixed)", "chart's flat speed (km/h)",
                    "simulated flat speed (km/h)", "least residual at (km/h)",
                    "residual at flat speed", "least residual"], rows)
    fig, (a, b) = _figure()
    kmh = r.speeds * 3.6
    for i in range(r.design_speeds.size):
        label = f"k = {r.ratios[i]:.4f} (chart at {_kmh(r.design_speeds[i])} km/h)"
        a.plot(kmh, r.curves["residual_pitch_rms"][i], color=f"C{i}", label=label)
        a.axvline(r.simulated_flat_speed[i] * 3.6, color=f"C{i}", ls=":", lw=0.9)
        a.plot(r.residual_min_speed[i] * 3.6, r.residual_min[i], "v", color=f"C{i}", ms=5)
        b.plot(kmh, _log(r.curves["sync_time_error"][i]), color=f"C{i}", label=label)
        b.plot(kmh, _log(r.curves["sync_height_error"][i]), color=f"C{i}", ls="--", lw=0.9)
    a.set_yscale("log")
    a.set_xlabel("speed (km/h)")
    a.set_ylabel("residual pitch RMS / (h/l)")
    a.set_title("residual pitch (dotted: flat speed; triangle: least)", fontsize=9)
    a.legend(fontsize=7, frameon=False)
    _round_off(b)
    b.set_xlabel("speed (km/h)")
    b.set_ylabel("abs(sync dt) (s), solid; abs(dx)/h, dashed")
    b.set_title("sync errors: zero at one speed per car", fontsize=9)
    summary = (("Confirmed" if ok else "Not confirmed") + ": each passive k meets at its "
               f"design speed only (to {_e(gap.max())}); its residual pitch is least "
               f"{_pct(below.min())}-{_pct(below.max())} below that speed.")
    return _section("Claim 4: a passive car is flat at one speed only", summary, paragraph,
                    table,
                    "claim-4-passive-speed.png", fig,
                    "Residual pitch and sync errors of passive cars against speed",
                    ["halfcar run scenarios/paper-passive-speeds.toml --force",
                     _PY.format("passive_one_speed")])


# ---------------------------------------------------------------- claim 5

_CAR_LABEL = {"smart": "smart", "passive-chart": "passive chart", "passive-olley":
              "passive Olley"}


def _winner(r, road, metric):
    means = {car: r.mean(road, car, metric) for car in r.cars}
    return min(means, key=means.get), means


def _claim_smart(r: pc.SmartDrive) -> Section:
    labels = [f"{h * 100:.0f} cm x {length:g} m @ {_kmh(v)}" for h, length, v in r.bumps]
    win = {(road, m): _winner(r, road, m) for road in ("bump", "step")
           for m in ("residual_pitch_rms", "event_pitch_rms")}

    def said(road, metric):
        best, means = win[(road, metric)]
        others = [c for c in r.cars if c != "smart"]
        text = (f"mean {_g(means['smart'], 4)} against {_g(means[others[0]], 4)} for the "
                f"{_CAR_LABEL[others[0]]} car and {_g(means[others[1]], 4)} for the "
                f"{_CAR_LABEL[others[1]]} car")
        return best == "smart", text

    res_b, res_b_text = said("bump", "residual_pitch_rms")
    res_s, res_s_text = said("step", "residual_pitch_rms")
    ev_b, ev_b_text = said("bump", "event_pitch_rms")
    ev_s, ev_s_text = said("step", "event_pitch_rms")
    smart_sync = r.bump["smart"]["sync_height_error"]
    paragraph = (
        "**Claim (paper §6-7).** A smart suspension that sets the rear stiffness from the "
        "chart at each speed gives a flat ride at every speed, where a passive one is flat "
        "at one. **Run.** The drive of `scenarios/smart-drive.toml` "
        f"(`halfcar.analysis.drive`): {len(labels)} half-cosine bumps, each crossed at its "
        f"own speed ({_kmh(r.bumps[:, 2].min())} to {_kmh(r.bumps[:, 2].max())} km/h), the "
        "smart car against a passive car with the chart's k for "
        f"{_kmh(r.design_speed)} km/h and one on Olley's rule (front frequency 0.8 of the "
        "rear's); and the same three cars over the 5 cm step at the same speeds, the road "
        "the chart is made for. **Result.** On the residual pitch (after the front's third "
        "peak) the smart car "
        + ("wins" if res_b else "does not win") + f" over the bumps ({res_b_text}) and "
        + ("wins" if res_s else "does not win") + f" over the steps ({res_s_text}). On the "
        "event pitch (the 2 s after the rear input) it "
        + ("wins" if ev_b else "does not win") + f" over the bumps ({ev_b_text}) and "
        + ("wins" if ev_s else "does not win") + f" over the steps ({ev_s_text})"
        + ("" if ev_b and ev_s else ": the chart aims at the meeting at the third peak, not "
           "at the first swing after the rear input")
        + ". On bumps the chart's "
        "k does not make the peaks meet (the smart car's sync height error "
        f"{_g(smart_sync.min(), 2)} to {_g(smart_sync.max(), 2)}): the chart is derived for "
        "a step.")
    rows = []
    for road in ("bump", "step"):
        d = getattr(r, road)
        for j, label in enumerate(labels):
            row = [label if road == "bump" else f"5 cm step @ {_kmh(r.bumps[j, 2])}"]
            row += [_g(r.ratios[car][j], 4) for car in r.cars]
            row += [_g(d[car]["residual_pitch_rms"][j], 3) for car in r.cars]
            row += [_g(d[car]["event_pitch_rms"][j], 3) for car in r.cars]
            rows.append(row)
        rows.append([f"**mean, {road}s**", "", "", ""]
                    + [f"**{_g(r.mean(road, car, 'residual_pitch_rms'), 3)}**" for car in r.cars]
                    + [f"**{_g(r.mean(road, car, 'event_pitch_rms'), 3)}**" for car in r.cars])
    header = (["road @ km/h"] + [f"k, {_CAR_LABEL[c]}" for c in r.cars]
              + [f"residual, {_CAR_LABEL[c]}" for c in r.cars]
              + [f"event, {_CAR_LABEL[c]}" for c in r.cars])
    table = _table(header, rows)
    fig, (a, b) = _figure()
    short = [f"{_kmh(v)} km/h" for v in r.bumps[:, 2]]
    _grouped_bars(a, short, {_CAR_LABEL[c]: r.bump[c]["residual_pitch_rms"] for c in r.cars},
                  "residual pitch RMS / (h/l)")
    a.set_title("over the drive's bumps", fontsize=9)
    _grouped_bars(b, short, {_CAR_LABEL[c]: r.step[c]["residual_pitch_rms"] for c in r.cars},
                  "residual pitch RMS / (h/l)")
    b.set_title("over a 5 cm step at the same speeds", fontsize=9)
    summary = ("On the residual pitch the smart car " + ("wins" if res_b and res_s else
               "does not win everywhere") + f" (bumps: {res_b_text}); on the event pitch it "
               + ("wins" if ev_b and ev_s else "does not") + ".")
    return _section("Claim 5: the smart suspension beats passive ones over a drive", summary,
                    paragraph,
                    table, "claim-5-smart-drive.png", fig,
                    "Residual pitch per bump of the smart and two passive cars",
                    ["halfcar drive scenarios/smart-drive.toml --force",
                     _PY.format("smart_drive")])


# ---------------------------------------------------------------- open (a)

def _open_residual(r: pc.ResidualMinimum) -> Section:
    rel = r.gap / r.chart_ratio
    ratio = r.residual_at_chart / r.residual_at_best
    below = bool(np.all(r.gap < 0))
    paragraph = (
        "**Question.** The paper takes the meeting at the third peak as the flat ride; it "
        "does not ask whether that meeting minimises the pitch that follows. **Run.** The "
        "residual pitch RMS (the 2 s after the front's third peak) against k from 0.5 to 1.5 "
        f"times the chart's k at {', '.join(_kmh(v) for v in r.speeds)} km/h, and its "
        "minimum located by grid refinement. **Result.** "
        + ("No: the minimum lies below the chart's k at every speed, "
           if below else "Not at the chart's k: ")
        + f"k* - k = {_g(r.gap[0], 3)} at {_kmh(r.speeds[0])} km/h to {_g(r.gap[-1], 3)} at "
        f"{_kmh(r.speeds[-1])} km/h ({_pct(rel[0])} to {_pct(rel[-1])} of the chart's k), "
        f"and the chart's k leaves {_g(ratio.min(), 3)} to {_g(ratio.max(), 3)} times the "
        "least residual pitch. A slightly softer rear, whose third peak comes a little after "
        "the front's, gives up the exact meeting for less pitch over the window that "
        "follows" + ("; the gap closes as the speed rises and the rear needs less catching up."
                     if np.all(np.diff(np.abs(r.gap)) < 0) else "."))
    rows = [[_kmh(v), _g(r.chart_ratio[j], 5), _g(r.best_ratio[j], 5), _g(r.gap[j], 3),
             _pct(rel[j]), _g(r.residual_at_chart[j], 3), _g(r.residual_at_best[j], 3),
             _g(ratio[j], 3)] for j, v in enumerate(r.speeds)]
    table = _table(["km/h", "k chart", "k* (least residual)", "k* - k chart", "relative",
                    "residual at chart k", "least residual", "ratio"], rows)
    fig, (a,) = _figure(1, 6.5, 4.2)
    for i, v in enumerate(r.speeds):
        a.plot(r.relative_ratios, r.curves[i], color=f"C{i}", label=f"{_kmh(v)} km/h")
        a.plot(r.best_ratio[i] / r.chart_ratio[i], r.residual_at_best[i], "v", color=f"C{i}")
    a.axvline(1.0, color="k", lw=0.8, ls=":")
    a.set_yscale("log")
    a.set_xlabel("k / k chart")
    a.set_ylabel("residual pitch RMS / (h/l)")
    a.set_title("residual pitch against k (triangles: least; dotted: the chart)", fontsize=9)
    a.legend(fontsize=7.5, frameon=False)
    summary = (("No" if below else "Not at the chart's k") + f": the residual pitch is least "
               f"at a k {_pct(-rel.max())}-{_pct(-rel.min())} below the chart's, which leaves "
               f"{_g(ratio.min(), 3)}-{_g(ratio.max(), 3)} times that least pitch.")
    return _section("Open question (a): does meeting at the third peak minimise the pitch "
                    "that follows?", summary, paragraph, table, "open-a-residual-minimum.png", fig,
                    "Residual pitch against k relative to the chart's",
                    ["halfcar sweep scenarios/chart-check.toml --force",
                     _PY.format("residual_minimum")])


# ---------------------------------------------------------------- open (b)

def _open_di(r: pc.DynamicIndexCheck) -> Section:
    coupled = np.abs(r.dynamic_indices - 1.0) > 1e-12
    dh = r.at_chart["sync_height_error"][coupled]
    dt = np.abs(r.at_chart["sync_time_error"][coupled])
    apart = r.at_time_ratio["sync_height_error"][coupled]
    one = r.at_chart["sync_height_error"][~coupled]
    one_t = np.abs(r.at_chart["sync_time_error"][~coupled])
    others = " and ".join(f"{d:.1f}" for d in r.dynamic_indices[coupled])
    paragraph = (
        "**Question.** The chart assumes the decoupled car, r^2 = a1 a2 (dynamic index "
        "DI = 1), where front and rear are two independent corners; real cars are "
        "near, not at, DI = 1. **Run.** The chart's k on cars of DI "
        f"{', '.join(f'{d:.1f}' for d in r.dynamic_indices)} at "
        f"{', '.join(_kmh(v) for v in r.speeds)} km/h; and on each, the k that makes the "
        "simulated third peaks simultaneous (a root of the sync time error), with the "
        "height between them there. **Result.** At DI = 1 the sync errors are round-off "
        f"(at most {_e(max(one.max(), one_t.max()))}). At DI = {others} the chart's k "
        f"misses by {_g(dh.min(), 2)} to {_g(dh.max(), 2)} of the step in height and "
        f"{_g(dt.min(), 2)} to {_g(dt.max(), 2)} s in time; retuning k to make the peaks "
        f"simultaneous still leaves them {_g(apart.min(), 2)} to {_g(apart.max(), 2)} of the "
        "step apart: on these coupled cars no stiffness ratio meets in time and height at "
        "once, and the k that times the peaks can lie far from the chart's (table).")
    rows = []
    for i, d in enumerate(r.dynamic_indices):
        for j, v in enumerate(r.speeds):
            rows.append([f"{d:.1f}", _kmh(v), _g(r.chart_ratio[j], 5),
                         _e(r.at_chart["sync_height_error"][i, j], 2),
                         _e(r.at_chart["sync_time_error"][i, j], 2),
                         _g(r.at_chart["residual_pitch_rms"][i, j], 3),
                         _g(r.time_ratio[i, j], 5),
                         _e(r.at_time_ratio["sync_height_error"][i, j], 2)])
    table = _table(["DI", "km/h", "k chart", "abs(dx)/h at chart k", "dt at chart k (s)",
                    "residual at chart k", "k of simultaneous peaks",
                    "abs(dx)/h there"], rows)
    fig, (a, b) = _figure()
    kmh = r.curve_speeds * 3.6
    for i, d in enumerate(r.dynamic_indices):
        a.plot(kmh, _log(r.curves["sync_height_error"][i]), "o-", ms=3, color=f"C{i}",
               label=f"DI = {d:.1f}")
        b.plot(kmh, _log(r.curves["sync_time_error"][i]), "o-", ms=3, color=f"C{i}",
               label=f"DI = {d:.1f}")
    for ax, what in ((a, "sync height error abs(dx)/h"), (b, "abs(sync time error) (s)")):
        _round_off(ax)
        ax.set_xlabel("speed (km/h)")
        ax.set_ylabel(what)
        ax.set_title(f"{what.split(' (')[0]} at the chart's k", fontsize=9)
        ax.legend(fontsize=7.5, frameon=False)
    summary = (f"Round-off at DI = 1; at DI = {others} the chart's k misses by up to "
               f"{_g(dh.max(), 2)} of the step and {_g(dt.max(), 2)} s, and no k meets in "
               "time and height at once.")
    return _section("Open question (b): the chart when DI != 1", summary, paragraph, table,
                    "open-b-dynamic-index.png", fig,
                    "Sync errors at the chart's k for DI 0.8, 1.0 and 1.2",
                    ["halfcar run scenarios/coupled-dynamic-index.toml --force",
                     "halfcar sweep scenarios/chart-dynamic-index.toml --force",
                     _PY.format("dynamic_index")])


# ---------------------------------------------------------------- open (c)

def _open_wheels(r: pc.WheelsCheck) -> Section:
    four, two = r.four, r.two
    factor = four["residual_pitch_rms"] / two["residual_pitch_rms"]
    k_gap = np.abs(r.time_ratio / r.chart_ratio - 1.0)
    apart = r.at_time_ratio["sync_height_error"]
    i28 = int(np.argmin(np.abs(r.speeds - r.response_speed)))
    car = pc.reference_sedan(float(r.chart_ratio[i28]), wheels=True)
    hop = [s.wheel.hop_frequency(s.stiffness) for s in (car.front, car.rear)]
    paragraph = (
        "**Question.** The paper's car has no wheels: the road moves the suspension's lower "
        "end directly. **Run.** The 4-DOF car (40 and 45 kg wheels on 200 kN/m push-only "
        f"tyres, no tyre damping; wheel hop {hop[0]:.1f} and {hop[1]:.1f} Hz) with the "
        "chart's k over the step at "
        f"{', '.join(_kmh(v) for v in r.speeds)} km/h, against the 2-DOF car; and the k that "
        "makes the 4-DOF car's third peaks simultaneous. **Result.** The wheels break the "
        "exact meeting: at the chart's k the sync time error is "
        f"{_g(np.abs(four['sync_time_error']).min(), 2)} to "
        f"{_g(np.abs(four['sync_time_error']).max(), 2)} s and the height error "
        f"{_g(four['sync_height_error'].min(), 2)} to {_g(four['sync_height_error'].max(), 2)} "
        "of the step (round-off on the 2-DOF car), and the residual pitch is "
        f"{_g(factor.min(), 3)} to {_g(factor.max(), 3)} times the 2-DOF car's. The k of "
        f"simultaneous peaks is within {_pct(k_gap.max())} of the chart's, but the peaks are "
        f"then still {_g(apart.min(), 2)} to {_g(apart.max(), 2)} of the step apart. The "
        "tyre turns the step into a rise over the wheel's hop and the hop rides on the "
        "body, so the clean half-cycles the chart counts are no longer exact.")
    rows = [[_kmh(v), _g(r.chart_ratio[j], 5), _e(two["sync_height_error"][j]),
             _e(two["sync_time_error"][j]), _e(four["sync_height_error"][j], 2),
             _e(four["sync_time_error"][j], 2), _g(two["residual_pitch_rms"][j], 3),
             _g(four["residual_pitch_rms"][j], 3), _g(r.time_ratio[j], 5),
             _e(apart[j], 2)] for j, v in enumerate(r.speeds)]
    table = _table(["km/h", "k chart", "2-DOF abs(dx)/h", "2-DOF dt (s)", "4-DOF abs(dx)/h",
                    "4-DOF dt (s)", "2-DOF residual", "4-DOF residual",
                    "4-DOF k of simultaneous peaks", "abs(dx)/h there"], rows)
    fig, (a, b) = _figure()
    res = r.response
    a.plot(res["t"], res["front2"] * 100, color="C0", label="front, 2-DOF")
    a.plot(res["t"], res["rear2"] * 100, color="C1", label="rear, 2-DOF")
    a.plot(res["t"], res["front4"] * 100, color="C0", ls="--", label="front, 4-DOF")
    a.plot(res["t"], res["rear4"] * 100, color="C1", ls="--", label="rear, 4-DOF")
    for key, style in (("third_peak_time2", "-"), ("third_peak_time4", "--")):
        a.axvline(res[key], color="0.4", lw=0.8, ls=style)
    a.set_xlim(0.0, 3.0)
    a.set_xlabel("time (s)")
    a.set_ylabel("body heave (cm)")
    a.set_title(f"the chart's k at {_kmh(r.response_speed)} km/h (grey: front's third peak)",
                fontsize=9)
    a.legend(fontsize=7, frameon=False, loc="lower right")
    kmh = r.speeds * 3.6
    b.plot(kmh, two["residual_pitch_rms"], "o-", label="2-DOF")
    b.plot(kmh, four["residual_pitch_rms"], "s--", label="4-DOF")
    b.set_yscale("log")
    b.set_xlabel("speed (km/h)")
    b.set_ylabel("residual pitch RMS / (h/l)")
    b.set_title("residual pitch at the chart's k", fontsize=9)
    b.legend(fontsize=7.5, frameon=False)
    summary = (f"The meeting is lost (sync time error up to "
               f"{_g(np.abs(four['sync_time_error']).max(), 2)} s, height up to "
               f"{_g(four['sync_height_error'].max(), 2)}); residual pitch "
               f"{_g(factor.min(), 3)}-{_g(factor.max(), 3)} times the 2-DOF car's.")
    return _section("Open question (c): what wheels and tyres change", summary, paragraph,
                    table,
                    "open-c-wheels.png", fig, "The 2-DOF and the 4-DOF car at the chart's k",
                    ["halfcar run scenarios/paper-wheels.toml --force", _PY.format("wheels")])


# ---------------------------------------------------------------- open (d)

def _open_comfort(r: pc.ComfortCheck) -> Section:
    ide, lin = r.comfort["ideal"], r.comfort["linear"]
    vert_better = bool(np.all(ide["vertical_rms"] < lin["vertical_rms"]))
    pitch_better = [lab for j, lab in enumerate(r.roads)
                    if ide["pitch_rms"][j] < lin["pitch_rms"][j]]
    pitch_worse = [lab for lab in r.roads if lab not in pitch_better]
    vert = "; ".join(f"{_g(ide['vertical_rms'][j], 3)} against {_g(lin['vertical_rms'][j], 3)} "
                     f"m/s² on {lab}" for j, lab in enumerate(r.roads))
    paragraph = (
        "**Question.** The paper argues for the ideal damper on flat-ride grounds; ride "
        "comfort it does not measure. **Run.** ISO 2631-1 at the driver's seat "
        f"({_g(r.seat_position, 2)} m behind the front axle): the Wk-weighted RMS vertical "
        "acceleration a_w, its vibration dose value and the We-weighted pitch acceleration, "
        "with ideal and linear dampers of the same extension coefficients, over a 7 cm, "
        "0.9 m half-cosine bump at 28 km/h (2-DOF and 4-DOF car, the chart's k) and over "
        "300 m of an ISO 8608 class C road at 80 km/h (4-DOF, `scenarios/random-road.toml`). "
        "**Result.** "
        + ("The ideal damper gives the lower vertical acceleration on every road: "
           if vert_better else "Vertical acceleration, ideal against linear: ")
        + vert + ". A linear damper also damps in compression, where the road pushes up: it "
        "passes the road's rate into the body as force. Pitch acceleration is "
        + (("lower with the ideal damper on " + " and ".join(pitch_better)) if pitch_better
           else "")
        + (", and " if pitch_better and pitch_worse else "")
        + (("lower with linear dampers on " + " and ".join(pitch_worse)) if pitch_worse
           else "")
        + "." + (" On these roads the ideal damper is the more comfortable in the vertical "
                 "direction, which carries the comfort rating (a_w and its Annex C band)."
                 if vert_better else ""))
    rows = [[lab.removeprefix("the "), _kmh(r.speeds[j]), _g(r.ratios[j], 5),
             _g(ide["vertical_rms"][j], 4),
             _g(lin["vertical_rms"][j], 4), _g(ide["vertical_vdv"][j], 4),
             _g(lin["vertical_vdv"][j], 4), _g(ide["pitch_rms"][j], 4),
             _g(lin["pitch_rms"][j], 4), r.bands["ideal"][j], r.bands["linear"][j]]
            for j, lab in enumerate(r.roads)]
    table = _table(["road, car", "km/h", "k", "a_w ideal (m/s²)", "a_w linear",
                    "VDV ideal (m/s^1.75)", "VDV linear", "pitch We ideal (rad/s²)",
                    "pitch We linear", "ISO 2631-1 Annex C, ideal", "linear"], rows,
                   text_columns=(0, 9, 10))
    fig, (a, b) = _figure()
    labels = [lab.removeprefix("the ").replace(" (", "\n(") for lab in r.roads]
    _grouped_bars(a, labels, {"ideal": ide["vertical_rms"], "linear": lin["vertical_rms"]},
                  "a_w, Wk-weighted RMS (m/s²)")
    a.set_title("vertical acceleration at the seat", fontsize=9)
    _grouped_bars(b, labels, {"ideal": ide["pitch_rms"], "linear": lin["pitch_rms"]},
                  "We-weighted RMS pitch acceleration (rad/s²)")
    b.set_title("pitch acceleration", fontsize=9)
    pitch_text = ("pitch acceleration is mixed" if pitch_better and pitch_worse else
                  "pitch acceleration follows it" if pitch_better else
                  "pitch acceleration is lower with linear dampers")
    summary = (("The ideal damper gives the lower Wk-weighted vertical acceleration on every "
                "road" if vert_better else "Mixed on vertical acceleration")
               + f" ({_g(ide['vertical_rms'].min(), 3)}-{_g(ide['vertical_rms'].max(), 3)} "
               f"against {_g(lin['vertical_rms'].min(), 3)}-{_g(lin['vertical_rms'].max(), 3)} "
               f"m/s²); {pitch_text}.")
    return _section("Open question (d): linear against ideal dampers on comfort", summary,
                    paragraph,
                    table, "open-d-comfort.png", fig,
                    "ISO 2631-1 comfort with ideal and linear dampers",
                    ["halfcar run scenarios/paper-comfort-bump.toml --force",
                     "halfcar run scenarios/random-road.toml --force",
                     _PY.format("comfort_dampers")])


# ---------------------------------------------------------------- the document

#: The sections in order: (what is computed, how it is written).
SECTIONS = (
    (pc.linear_dampers, _claim_linear),
    (pc.chart_flat_ride, _claim_chart),
    (pc.stiffness_against_tau, _claim_tau),
    (pc.passive_one_speed, _claim_passive),
    (pc.smart_drive, _claim_smart),
    (pc.residual_minimum, _open_residual),
    (pc.dynamic_index, _open_di),
    (pc.wheels, _open_wheels),
    (pc.comfort_dampers, _open_comfort),
)

_INTRO = """\
What halfcar's exact simulation finds for each claim of Marzbani, Simic, Fard
and Jazar, *Sustainable Flat Ride Suspension Design*, and for four questions
the paper leaves open. Each section says what the paper claims, what was run
and what the numbers show, gives the numbers, a figure and the commands that
reproduce them (the `python -c` line prints the section's headline numbers;
the scenario files show the same runs through the command line).

The car throughout is the reference sedan of the shipped scenarios, an
assumption (the paper's vehicle table did not survive): m = 1500 kg,
a1 = 1.144 m, a2 = 1.456 m (eps = 0.44, wheelbase l = 2.6 m), dynamic index
DI = 1, front corner frequency 1.0 Hz, extension damping ratio 0.5 on both
axles (the rear's kept at 0.5 as its stiffness changes), ideal dampers (no
compression damping) unless said, a 5 cm step unless said. The metrics are
those of `halfcar run` (docs/metrics.md), computed on the exact motion:
the sync height error abs(x1 - x2)/h at the front's third peak, the sync time
error dt = t3f - t3r between the two third peaks (s), the residual pitch RMS
over the 2 s after the front's third peak and the event pitch RMS over the
2 s after the rear input, pitch per h/l."""


def build_sections(progress=None):
    """Compute every check and build its section (no file written).

    Parameters
    ----------
    progress : callable, optional
        Called with one line of text (``"paper check 3/9: ..."``) before each
        check.

    Returns
    -------
    list of Section
    """
    sections = []
    for i, (compute, render) in enumerate(SECTIONS, 1):
        if progress is not None:
            progress(f"paper check {i}/{len(SECTIONS)}: {compute.__name__}")
        sections.append(render(compute()))
    return sections


def _summary_table(sections):
    rows = []
    for s in sections:
        # GitHub's heading anchors: lower case, punctuation dropped, spaces to "-".
        anchor = "".join(c for c in s.heading.lower() if c.isalnum() or c in " -_")
        rows.append([f"[{s.heading}](#{anchor.replace(' ', '-')})", s.summary])
    return _table(["section", "what the simulator says"], rows, text_columns=(0, 1))


def document(sections):
    """The markdown text of the report from its sections."""
    parts = ["# The paper check", f"halfcar {__version__}", _INTRO, _summary_table(sections)]
    parts += [f"## {s.heading}\n\n{s.body}" for s in sections]
    return "\n\n".join(parts) + "\n"


def write_report(folder, progress=None) -> Path:
    """Compute the paper check and write ``folder/paper-check.md`` and its
    figures (PNG, one per section, in ``folder``).

    Parameters
    ----------
    folder : path-like
        Created if missing; files of the same names are replaced.
    progress : callable, optional
        Called with one line of text before each check (:func:`build_sections`).

    Returns
    -------
    Path
        The document's path.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    sections = build_sections(progress)
    for s in sections:
        save_figure(s.fig, folder / s.figure)
    path = folder / DOCUMENT
    tmp = folder / f".{DOCUMENT}.tmp"
    tmp.write_text(document(sections), encoding="utf-8")
    tmp.replace(path)
    return path
