"""Figures of a scenario's runs (matplotlib, PNG)."""

import math
from pathlib import Path

import numpy as np

_METRICS = [
    ("residual_pitch_rms", "residual pitch RMS\n/(h/l)"),
    ("event_pitch_rms", "event pitch RMS\n/(h/l)"),
    ("event_pitch_peak", "event pitch peak\n/(h/l)"),
    ("sync_height_error", "|x1 - x2|/h at\nfront 3rd peak"),
]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path):
    """Write ``fig`` as PNG at ``path`` (written aside, then renamed); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=110)
    tmp.replace(path)
    return path


def response_figure(cases, metrics, title=""):
    """Front/rear heave with road inputs, and pitch, all cases overlaid.

    Parameters
    ----------
    cases : dict of str to SimulationResult
    metrics : dict of str to FlatRideMetrics
        Third peaks are marked where they exist.
    """
    plt = _pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    # Drawn last-first, so the first case lies on top.
    for i, (name, res) in reversed(list(enumerate(cases.items()))):
        c = colors[i % len(colors)]
        ax1.plot(res.t, res.front * 1e3, color=c, lw=1.6, label=f"{name}: front")
        ax1.plot(res.t, res.rear * 1e3, color=c, lw=1.2, ls="--", label=f"{name}: rear")
        h, l = res.road.reference_height, res.vehicle.wheelbase
        ax2.plot(res.t, res.pitch / (h / l), color=c, lw=1.4, label=name)
        m = metrics.get(name)
        if m is not None and math.isfinite(m.third_peak_time):
            t3 = m.third_peak_time
            ax1.plot([t3], [np.interp(t3, res.t, res.front) * 1e3], "o", color=c, ms=6,
                     mfc="none", mew=1.6)
            ax2.axvline(t3, color=c, lw=0.8, ls=":")
    first_name, first = next(iter(cases.items()))
    m = metrics.get(first_name)
    if m is not None and math.isfinite(m.third_peak_time):
        # Zoom on the first case's third peaks: where a flat ride shows.
        t3 = m.third_peak_time
        inset = ax1.inset_axes([0.55, 0.3, 0.28, 0.4])
        for i, (name, res) in reversed(list(enumerate(cases.items()))):
            c = colors[i % len(colors)]
            near = (res.t > t3 - 0.25) & (res.t < t3 + 0.25)
            inset.plot(res.t[near], res.front[near] * 1e3, color=c, lw=1.6)
            inset.plot(res.t[near], res.rear[near] * 1e3, color=c, lw=1.2, ls="--")
        inset.axvline(t3, color="0.5", lw=0.8, ls=":")
        inset.set_title(f"third peak, {first_name}", fontsize=7)
        inset.tick_params(labelsize=6)
        inset.grid(alpha=0.3)
    ax1.plot(first.t, first.road_front * 1e3, color="0.45", lw=1.0, label="road: front")
    ax1.plot(first.t, first.road_rear * 1e3, color="0.65", lw=1.0, ls="--", label="road: rear")
    ax1.set_ylabel("heave at axle (mm)")
    ax1.legend(fontsize=7, ncol=2, loc="lower right")
    ax1.set_title(title + "  (o: front third peak)")
    ax2.axhline(0.0, color="0.6", lw=0.6)
    ax2.set_ylabel("pitch / (h/l)  (-)")
    ax2.set_xlabel("time (s)")
    ax2.legend(fontsize=8)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def damper_figure(cases):
    """Damper force against velocity, front and rear, all cases."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8), sharey=True)
    for name, res in cases.items():
        for j, ax in enumerate(axes):
            ax.plot(res.damper_velocity[:, j], res.damper_force[:, j], lw=1.2, label=name)
    for j, ax in enumerate(axes):
        ax.set_title(("front", "rear")[j] + " damper")
        ax.set_xlabel("velocity w = x' - y' (m/s), > 0 extension")
        ax.grid(alpha=0.3)
        ax.axhline(0, color="0.6", lw=0.6)
        ax.axvline(0, color="0.6", lw=0.6)
    axes[0].set_ylabel("force (N)")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def metrics_figure(metrics):
    """Bar chart comparing the per-case metrics."""
    plt = _pyplot()
    names = list(metrics)
    fig, axes = plt.subplots(1, len(_METRICS), figsize=(10, 3.6))
    for ax, (key, label) in zip(axes, _METRICS):
        values = [getattr(metrics[n], key) for n in names]
        ax.bar(range(len(names)), [v if math.isfinite(v) else 0.0 for v in values],
               color=[f"C{i}" for i in range(len(names))])
        ax.set_xticks(range(len(names)), names, rotation=30, ha="right", fontsize=8)
        ax.set_title(label, fontsize=9)
        if key == "sync_height_error":
            ax.set_yscale("symlog", linthresh=1e-12)
        ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    return fig


def wheels_figure(cases, title=""):
    """The 4-DOF car: wheel heave and tyre force (zero while airborne)."""
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
    for name, res in cases.items():
        if res.wheel is None:
            continue
        for j in range(2):
            axes[0, j].plot(res.t, res.wheel[:, j] * 1e3, lw=1.2, label=name)
            axes[1, j].plot(res.t, res.tyre_force[:, j] / 1e3, lw=1.2, label=name)
    for j, axle in enumerate(("front", "rear")):
        axes[0, j].set_title(f"{axle} wheel", fontsize=10)
        axes[0, j].set_ylabel("wheel heave (mm)")
        axes[1, j].set_ylabel("tyre force (kN), 0 = airborne")
        axes[1, j].set_xlabel("time (s)")
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def scenario_figures(folder, cases, metrics, title=""):
    """Write ``response.png``, ``dampers.png``, ``metrics.png`` (and for cars
    with wheels ``wheels.png``) to ``folder``."""
    plt = _pyplot()
    folder = Path(folder)
    out = []
    figures = [("response.png", response_figure(cases, metrics, title)),
               ("dampers.png", damper_figure(cases)),
               ("metrics.png", metrics_figure(metrics))]
    if any(res.wheel is not None for res in cases.values()):
        figures.append(("wheels.png", wheels_figure(cases, title)))
    for name, fig in figures:
        out.append(save_figure(fig, folder / name))
        plt.close(fig)
    return out


def sweep_figures(folder, result, check, title=""):
    """``heatmap[-<i>].png`` (residual pitch over speed x k, chart curve and
    numerical optimum) and ``speed-curves.png`` (metrics of the designs
    against speed) for a sweep and its chart check."""
    plt = _pyplot()
    folder = Path(folder)
    out = []
    kmh = result.speeds * 3.6
    n3 = result.third_values.size
    for a in range(n3):
        fig, ax = plt.subplots(figsize=(7.5, 5))
        grid = result.metrics["residual_pitch_rms"][a]
        with np.errstate(divide="ignore"):
            mesh = ax.pcolormesh(kmh, result.stiffness_ratios, np.log10(grid), shading="auto",
                                 cmap="viridis")
        fig.colorbar(mesh, ax=ax, label="log10 residual pitch RMS / (h/l)")
        ax.plot(kmh, check.chart_ratio[a], "w-", lw=2.0, label="analytic chart")
        ax.plot(kmh, check.best_residual_ratio[a], "r--", lw=1.5,
                label="simulated optimum (residual pitch)")
        ax.set_xlabel("speed (km/h)")
        ax.set_ylabel("stiffness ratio k2/k1")
        label = (f", {result.third_name} = {result.third_values[a]:g}"
                 if result.third_name else "")
        ax.set_title(f"{title}{label}", fontsize=10)
        ax.set_ylim(result.stiffness_ratios[0], result.stiffness_ratios[-1])
        ax.legend(fontsize=8, loc="upper right")
        fig.tight_layout()
        name = "heatmap.png" if n3 == 1 else f"heatmap-{a}.png"
        out.append(save_figure(fig, folder / name))
        plt.close(fig)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    labels = {"chart": "chart", "olley": "Olley 0.8", "equal": "equal frequencies",
              "chart_linear": "chart, linear dampers"}
    for a in range(n3):
        suffix = f" ({result.third_name} {result.third_values[a]:g})" if result.third_name else ""
        for design, label in labels.items():
            if n3 > 1 and design != "chart":
                continue
            d = check.designs[design]
            axes[0].semilogy(kmh, np.maximum(d["sync_height_error"][a], 1e-17), label=label + suffix)
            axes[1].plot(kmh, d["residual_pitch_rms"][a], label=label + suffix)
            axes[2].plot(kmh, d["event_pitch_rms"][a], label=label + suffix)
    for ax, name in zip(axes, ("sync |x1 - x2|/h at front 3rd peak", "residual pitch RMS / (h/l)",
                               "event pitch RMS / (h/l)")):
        ax.set_xlabel("speed (km/h)")
        ax.set_title(name, fontsize=10)
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    out.append(save_figure(fig, folder / "speed-curves.png"))
    plt.close(fig)
    return out


def drive_figure(result, title=""):
    """Residual and event pitch per bump for each car of a drive."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    cars = list(result.metrics)
    n = len(result.bumps)
    width = 0.8 / len(cars)
    labels = [f"{h * 100:.0f} cm / {v * 3.6:.0f} km/h" for h, _, v in result.bumps]
    for ax, key, name in ((axes[0], "residual_pitch_rms", "residual pitch RMS / (h/l)"),
                          (axes[1], "event_pitch_rms", "event pitch RMS / (h/l)")):
        for c, car in enumerate(cars):
            values = [getattr(m, key) for m in result.metrics[car]]
            ax.bar(np.arange(n) + (c - (len(cars) - 1) / 2) * width, values, width,
                   label=f"{car} (mean {np.mean(values):.4f})")
        ax.set_xticks(range(n), labels, rotation=20, ha="right", fontsize=8)
        ax.set_title(name, fontsize=10)
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def chart_figures(folder, spec, note):
    """The paper's Figures 4-7 from the analytic chart.

    One ``k-vs-tau-zeta-<z>.png`` per damping ratio (``k`` against ``tau``
    for each ``epsilon``) and ``design-chart.png`` (``k`` over ``(tau, eps)``
    with the street-car box and the passive example point).
    """
    from halfcar.analysis.chart import min_speed, stiffness_ratio

    plt = _pyplot()
    folder = Path(folder)
    out = []
    tau = np.linspace(spec.tau_min, spec.tau_max, 400)
    for zeta in spec.zetas:
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        for eps in spec.epsilons:
            ax.plot(tau, stiffness_ratio(tau, eps, zeta, spec.f1), label=f"eps = {eps:.2f}")
        tau_limit = spec.wheelbase / min_speed(spec.wheelbase, zeta, spec.f1)
        if tau_limit <= spec.tau_max:
            ax.axvline(tau_limit, color="0.4", ls=":", lw=1,
                       label=f"no flat ride past tau = {tau_limit:.3f} s")
        ax.set_xlabel("tau = l / v (s)")
        ax.set_ylabel("k = k2 / k1")
        ax.set_title(f"flat-ride stiffness ratio, ideal damper, zeta1 = {zeta:g}, "
                     f"f1 = {spec.f1:g} Hz", fontsize=9)
        ax.set_yscale("log")
        from matplotlib.ticker import FormatStrFormatter

        ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
        ax.yaxis.set_minor_formatter(FormatStrFormatter("%g"))
        ax.tick_params(axis="y", which="minor", labelsize=7)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        fig.text(0.01, 0.01, note, fontsize=6, color="0.35")
        fig.tight_layout(rect=(0, 0.03, 1, 1))
        out.append(save_figure(fig, folder / f"k-vs-tau-zeta-{zeta:g}.png"))
        plt.close(fig)
    zeta = spec.zetas[0]
    t = np.linspace(spec.tau_min, spec.tau_max, 300)
    # Around the chart's epsilons, inside (0, 1) where the chart exists.
    e = np.linspace(max(min(spec.epsilons) - 0.05, 0.005),
                    min(max(spec.epsilons) + 0.05, 0.995), 200)
    grid = stiffness_ratio(t[None, :], e[:, None], zeta, spec.f1)
    fig, ax = plt.subplots(figsize=(7, 5))
    nice = np.array([0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.6, 1.8, 2.0, 2.5,
                     3.0, 4.0, 5.0, 7.0, 10.0, 20.0, 50.0])
    levels = nice[(nice >= np.nanmin(grid) * 0.9) & (nice <= np.nanmax(grid) * 1.1)]
    cs = ax.contourf(t, e, grid, levels=levels, cmap="viridis", extend="both")
    lines = ax.contour(t, e, grid, levels=levels, colors="k", linewidths=0.5)
    ax.clabel(lines, fmt="%g", fontsize=7)
    fig.colorbar(cs, ax=ax, label="k = k2 / k1", format="%g")
    ax.add_patch(__import__("matplotlib.patches", fromlist=["Rectangle"]).Rectangle(
        (0.1, 0.4), 0.875 - 0.1, 0.2, fill=False, ec="w", lw=2, ls="--"))
    ax.text(0.12, 0.605, "street cars: 0.1 < tau < 0.875 s, 0.4 < eps < 0.6", color="w",
            fontsize=8)
    tau_ex = spec.wheelbase / spec.example_speed
    k_ex = float(stiffness_ratio(tau_ex, spec.example_epsilon, zeta, spec.f1))
    ax.plot([tau_ex], [spec.example_epsilon], "r*", ms=14,
            label=f"passive example: l = {spec.wheelbase:g} m, {spec.example_speed * 3.6:g} km/h, "
                  f"k = {k_ex:.3f}")
    ax.set_xlabel("tau = l / v (s)")
    ax.set_ylabel("eps = a1 / l")
    ax.set_title(f"design chart, ideal damper, zeta1 = {zeta:g}, f1 = {spec.f1:g} Hz", fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    fig.text(0.01, 0.01, note, fontsize=6, color="0.35")
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    out.append(save_figure(fig, folder / "design-chart.png"))
    plt.close(fig)
    return out
