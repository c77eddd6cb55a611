"""Figures of an optimisation (matplotlib, object-oriented, as :mod:`halfcar.io.plots`).

Every figure is a :class:`matplotlib.figure.Figure` built here on an Agg
canvas, never through pyplot; each function draws into ``fig=`` (an empty
Figure or SubFigure) or a new Figure, and returns it.

==================================  ========================================
figure                              function
==================================  ========================================
best objective per generation       :func:`convergence_figure`
objective over each variable        :func:`variables_figure`
the Pareto front (several)          :func:`front_figure`
==================================  ========================================

:func:`optimize_figure_set` gives a command's figures (``convergence.png``,
``variables.png``, and ``front.png`` for several objectives);
:func:`optimize_figures` writes them to a folder.
"""

import numpy as np
from matplotlib import colormaps
from matplotlib.lines import Line2D

from halfcar.io.plots import _new_figure, _note, _save_all

#: How the designs are drawn: feasible ones coloured by batch, infeasible
#: ones (a constraint violated) as grey crosses, the optimum as a red star.
_INFEASIBLE = {"marker": "x", "color": "0.6", "s": 10, "lw": 0.7, "zorder": 1}
_OPTIMUM = {"marker": "*", "color": "red", "s": 160, "edgecolors": "k", "linewidths": 0.7,
            "zorder": 5}


def _units():
    from halfcar.analysis.evaluate import UNITS as METRIC_UNITS
    from halfcar.analysis.variables import UNITS as VARIABLE_UNITS

    return METRIC_UNITS, VARIABLE_UNITS


def _label(name, unit):
    return f"{name} ({unit})" if unit and unit != "-" else name


def _title(fig, result, title, what):
    seed = f", seed {result.seed}"
    fig.suptitle(f"{title + ': ' if title else ''}{what} ({result.method}{seed}, "
                 f"{result.evaluations} designs)", fontsize=10)


def _fig(fig, size):
    return _new_figure(size) if fig is None else fig


def _log_scale(ax, values, axis="y"):
    """A log axis where the values are positive and span a factor over 30."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size and v.min() > 0 and v.max() / v.min() > 30:
        (ax.set_yscale if axis == "y" else ax.set_xscale)("log")


def convergence_figure(result, title="", *, fig=None):
    """The best feasible objective after each batch: the initial population,
    each generation, then the polish (one objective); for several, the best
    of each objective and the number of front designs.

    Parameters
    ----------
    result : OptimizationResult
    title : str
    fig : Figure or SubFigure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    metric_units, _ = _units()
    k = len(result.objectives)
    several = k > 1
    fig = _fig(fig, (7.5, 3.2 + (1.8 * k if several else 1.2)))
    axes = fig.subplots(k + several, 1, sharex=True, squeeze=False)[:, 0]
    phases = np.array(result.phases)
    batches = np.arange(phases.size)
    counts = np.bincount(result.batch, minlength=phases.size) if result.batch.size else \
        np.zeros(phases.size, int)
    designs = np.cumsum(counts)
    search = phases != "polish"
    for i, name in enumerate(result.objectives):
        ax = axes[i]
        best = result.convergence[:, i] if result.convergence.size else np.zeros(0)
        obj = result.column(name)
        batch_best = np.full(phases.size, np.nan)
        for b in batches:
            rows = (result.batch == b) & result.feasible
            if rows.any():
                batch_best[b] = np.min(obj[rows])
        if not np.isfinite(best).any():
            _note(ax, "no feasible design was evaluated", width=60)
            continue
        ax.plot(designs[search], batch_best[search], ls="none", marker="o", ms=3.5,
                color="C0", alpha=0.45, label="best of the generation")
        ax.step(designs[search], best[search], where="post", color="C0", lw=1.8,
                label="best so far (search)")
        if (~search).any():
            first = np.flatnonzero(~search)[0]
            span = np.r_[first - 1, np.flatnonzero(~search)] if first else \
                np.flatnonzero(~search)
            ax.step(designs[span], best[span], where="post", color="C3", lw=1.8,
                    label="best so far (polish)")
        if result.index >= 0 and not several:
            ax.axhline(result.objective, color="red", lw=0.8, ls=":",
                       label=f"optimum {result.objective:.6g}")
        _log_scale(ax, np.r_[best, batch_best])
        ax.set_ylabel(_label(name, metric_units[name]), fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    if several:
        ax = axes[-1]
        sizes = []
        obj = result.values[:, [result.metrics.index(m) for m in result.objectives]]
        from halfcar.analysis.optimize import pareto_front

        for b in batches:
            rows = np.flatnonzero((result.batch <= b) & result.feasible)
            sizes.append(pareto_front(obj[rows]).size if rows.size else 0)
        ax.step(designs, sizes, where="post", color="C2", lw=1.6)
        ax.set_ylabel("designs on the\nfront so far", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("designs evaluated (each marker: one generation, one evaluate batch)")
    _title(fig, result, title, "convergence")
    return fig


def variables_figure(result, title="", *, fig=None):
    """Each objective over each variable: every design evaluated (feasible
    ones coloured by generation, infeasible ones grey), the optimum starred,
    the bounds dashed.

    Parameters
    ----------
    result : OptimizationResult
    title : str
    fig : Figure or SubFigure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    metric_units, variable_units = _units()
    keys, k = result.keys, len(result.objectives)
    ncol = (2 if len(keys) == 4 else min(len(keys), 3)) if k == 1 else len(keys)
    nrow = -(-len(keys) // ncol) if k == 1 else k
    fig = _fig(fig, (3.6 * ncol + 1.2, 3.0 * nrow + 0.9))
    axes = fig.subplots(nrow, ncol, squeeze=False)
    cmap = colormaps["viridis"]
    n_batch = max(len(result.phases), 1)
    ran = result.status == 0
    feasible = result.feasible
    failed = int((~ran).sum())
    mappable = None
    for i, name in enumerate(result.objectives):
        obj = result.column(name)
        for j, key in enumerate(keys):
            ax = axes.flat[j] if k == 1 else axes[i, j]
            x = result.variable(key)
            bad = ran & ~feasible & np.isfinite(obj)
            ax.scatter(x[bad], obj[bad], **_INFEASIBLE)
            mappable = ax.scatter(x[feasible], obj[feasible], c=result.batch[feasible],
                                  cmap=cmap, vmin=0, vmax=n_batch - 1, s=12, lw=0, zorder=2)
            if result.index >= 0:
                ax.scatter([result.designs[result.index, j]], [obj[result.index]], **_OPTIMUM)
            for bound in result.bounds[key]:
                ax.axvline(bound, color="0.4", ls="--", lw=0.8)
            _log_scale(ax, obj[feasible])
            ax.set_xlabel(_label(key, variable_units[key]), fontsize=8)
            if j == 0 or k == 1:
                ax.set_ylabel(_label(name, metric_units[name]), fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            if not feasible.any():
                _note(ax, "no feasible design was evaluated")
    for ax in list(axes.flat)[len(keys) if k == 1 else axes.size:]:
        ax.set_axis_off()
    handles = [Line2D([], [], ls="none", marker="o", color=cmap(0.6), label="feasible "
                      "(colour: batch)"),
               Line2D([], [], ls="none", marker="x", color="0.6",
                      label="infeasible (a constraint violated)"),
               Line2D([], [], ls="none", marker="*", color="red", mec="k", ms=11,
                      label="optimum" if k == 1 else "front's compromise")]
    note = f"; {failed} designs failed to run (not shown)" if failed else ""
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=7, frameon=False,
               title=f"{result.evaluations} designs{note}", title_fontsize=7)
    if mappable is not None and feasible.any():
        fig.colorbar(mappable, ax=axes, label="batch (0: initial population)", shrink=0.8)
    engine = fig.get_layout_engine() if hasattr(fig, "get_layout_engine") else None
    if engine is not None:
        engine.set(rect=(0, 0.06, 1, 0.94))  # room for the legend below
    _title(fig, result, title, "objective over each variable")
    return fig


def front_figure(result, title="", *, fig=None):
    """The Pareto front of several objectives: every feasible design, the
    front (its points joined, for two objectives) and the compromise design;
    one panel per pair of objectives.

    Parameters
    ----------
    result : OptimizationResult
        With at least two objectives.
    title : str
    fig : Figure or SubFigure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    metric_units, _ = _units()
    names = result.objectives
    if len(names) < 2:
        raise ValueError(f"result: a front needs two or more objectives, got {len(names)}")
    pairs = [(a, b) for a in range(len(names)) for b in range(a + 1, len(names))]
    ncol = min(len(pairs), 3)
    nrow = -(-len(pairs) // ncol)
    fig = _fig(fig, (4.6 * ncol + 0.6, 4.0 * nrow + 0.8))
    axes = fig.subplots(nrow, ncol, squeeze=False)
    obj = result.values[:, [result.metrics.index(m) for m in names]]
    feasible = result.feasible
    front = result.front
    for p, (a, b) in enumerate(pairs):
        ax = axes.flat[p]
        ax.scatter(obj[feasible, a], obj[feasible, b], s=8, color="0.7", lw=0, zorder=1,
                   label="feasible designs")
        if front.size:
            order = front[np.argsort(obj[front, a], kind="stable")]
            ax.plot(obj[order, a], obj[order, b], color="C0", lw=1.0,
                    marker="o", ms=3.5, zorder=3,
                    label=f"Pareto front ({front.size} designs)" if len(names) == 2
                    else f"Pareto front ({front.size} designs, all objectives)")
        if result.index >= 0:
            ax.scatter([obj[result.index, a]], [obj[result.index, b]], **_OPTIMUM,
                       label="compromise (nearest the ideal point)")
        if not feasible.any():
            _note(ax, "no feasible design was evaluated")
        ax.set_xlabel(_label(names[a], metric_units[names[a]]), fontsize=8)
        ax.set_ylabel(_label(names[b], metric_units[names[b]]), fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    for ax in list(axes.flat)[len(pairs):]:
        ax.set_axis_off()
    _title(fig, result, title, "Pareto front")
    return fig


def optimize_figure_set(result, title=""):
    """An optimisation's figures (dict of file name to Figure):
    ``convergence.png``, ``variables.png``, and ``front.png`` for several
    objectives."""
    figures = {"convergence.png": convergence_figure(result, title),
               "variables.png": variables_figure(result, title)}
    if len(result.objectives) > 1:
        figures["front.png"] = front_figure(result, title)
    return figures


def optimize_figures(folder, result, title=""):
    """Write :func:`optimize_figure_set` to ``folder``; returns the paths."""
    return _save_all(folder, optimize_figure_set(result, title))
