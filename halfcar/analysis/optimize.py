"""Design optimisation on the batch evaluator.

:func:`optimize` searches the design variables of a car (dotted scenario
keys, :mod:`halfcar.analysis.variables`) within bounds for the least value
of a metric (:data:`halfcar.analysis.evaluate.METRICS`), under limits on
other metrics, or for the Pareto front of several metrics. Every design it
tries is evaluated by :func:`halfcar.analysis.evaluate.evaluate`, one call
per generation, so that a generation runs in parallel in the kernel and
every number is the exact solution's.

Methods
-------
``"differential_evolution"`` (one objective; the default)
    :func:`scipy.optimize.differential_evolution` with ``vectorized=True``
    and ``updating="deferred"``: the whole trial population of a generation
    is one batch. Constraints are a vectorised
    :class:`scipy.optimize.NonlinearConstraint` (Lampinen's feasibility
    rules: a feasible design beats an infeasible one; of two infeasible ones
    the one with no larger violation of any constraint wins). Then a local
    polish (:func:`scipy.optimize.minimize`, SLSQP within the bounds and the
    constraints, in coordinates scaled to the bounds) from the best feasible
    design, its gradients by central differences whose ``2 n + 1`` designs
    are one batch too.
``"nsga2"`` (several objectives; the default for several)
    NSGA-II from pymoo (the optional ``optimize`` extra:
    ``pip install 'halfcar[optimize]'``), one batch per generation; the
    constraints are its inequality constraints.

A design that cannot be built or run (:attr:`Evaluation.status` != 0), or
whose objective or a constrained metric is undefined (NaN), is infeasible:
it never wins and never raises. The optimum is the best feasible design of
all those evaluated (the search's and the polish's); the Pareto front is
the set of feasible designs evaluated that no other feasible design
evaluated dominates.

Reproducible: the same ``seed`` gives the same designs, bit for bit (the
evaluator is deterministic, and the seed is the only randomness). Without a
seed one is drawn and recorded in the result.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from halfcar.analysis import variables as design_variables
from halfcar.analysis.evaluate import METRICS, UNITS, evaluate
from halfcar.analysis.flat_ride import EVENT_WINDOW, PEAK_BAND, RESIDUAL_WINDOW
from halfcar.base import validate
from halfcar.model.road import Road
from halfcar.model.vehicle import Vehicle

#: The search methods.
METHODS = ("differential_evolution", "nsga2")
#: Default generations (after the initial population).
DEFAULT_MAXITER = 50
#: Default population per generation, as a multiple of the number of
#: variables (scipy's meaning of ``popsize``; at least 5 designs for
#: differential evolution, 8 for NSGA-II).
DEFAULT_POPSIZE = 10
#: Default relative tolerance of differential evolution's convergence test
#: (scipy's: the population's objective spread below ``tol`` times its mean).
DEFAULT_TOL = 0.01
#: Central-difference step of the polish, as a fraction of each variable's
#: range (the metrics are exact to round-off, so the gradient is good to
#: about 1e-9 relative).
FD_STEP = 1e-6
#: Most SLSQP iterations of the polish.
POLISH_MAXITER = 40
#: Margin by which the polish keeps inside each constraint, relative to the
#: constraint's scale (so that its last iterate is feasible by the strict test).
POLISH_MARGIN = 1e-9
#: A constraint is reported as active (binding) when the optimum's value is
#: within this fraction of its limit's scale.
ACTIVE_TOL = 1e-3
#: Smallest population of NSGA-II.
MIN_NSGA2_POPULATION = 8


@dataclass(frozen=True)
class Constraint:
    """A limit on one metric: ``min <= value <= max`` (either may be infinite).

    Attributes
    ----------
    metric : str
        A name from :data:`halfcar.analysis.evaluate.METRICS`.
    min, max : float
        In the metric's unit (:data:`halfcar.analysis.evaluate.UNITS`).
    """

    metric: str
    min: float = -math.inf
    max: float = math.inf

    @property
    def scale(self):
        """The scale of the violation (the metric's unit): the largest
        finite |limit|, or 1 where the limits are 0."""
        s = max((abs(x) for x in (self.min, self.max) if math.isfinite(x)), default=1.0)
        return s if s > 0.0 else 1.0

    def violation(self, values):
        """How far ``values`` exceed the limits (0 inside; +inf for NaN), in
        units of :attr:`scale`; same shape as ``values``."""
        v = np.asarray(values, dtype=float)
        with np.errstate(invalid="ignore"):
            out = (np.maximum(self.min - v, 0.0) + np.maximum(v - self.max, 0.0)) / self.scale
        return np.where(np.isnan(v), np.inf, out)

    def text(self):
        """``"metric <= max unit"`` (and/or ``>= min``)."""
        unit = UNITS[self.metric]
        parts = []
        if math.isfinite(self.min):
            parts.append(f">= {self.min:.6g} {unit}")
        if math.isfinite(self.max):
            parts.append(f"<= {self.max:.6g} {unit}")
        return f"{self.metric} " + " and ".join(parts)

    def as_dict(self):
        """``{"metric": ..., "min": ..., "max": ...}`` with the finite limits."""
        out = {"metric": self.metric}
        if math.isfinite(self.min):
            out["min"] = self.min
        if math.isfinite(self.max):
            out["max"] = self.max
        return out


@dataclass(frozen=True, eq=False)
class OptimizationResult:
    """An optimisation and every design it evaluated.

    Attributes
    ----------
    variables : dict of str to float
        The optimum: each variable's value (its unit in
        :data:`halfcar.analysis.variables.UNITS`); NaN if no design was feasible.
    objective : float or ndarray
        The objective at the optimum (for several objectives, shape (K,):
        the front's compromise design, see :func:`optimize`).
    objectives : tuple of str
        The objectives' names (length K).
    constraints : tuple of Constraint
    constraint_values : dict of str to float
        Each constrained metric at the optimum.
    bounds : dict of str to (float, float)
        Each variable's (min, max).
    method : str
    seed : int
        The seed used (drawn when none was given).
    designs : ndarray, shape (N, V)
        Every design evaluated, in order, one column per variable (the order
        of ``bounds``).
    metrics : tuple of str
        The columns of ``values``: the objectives, then the other
        constrained metrics.
    values : ndarray, shape (N, M)
        Their values (NaN where undefined or the design failed).
    status : ndarray of int, shape (N,)
        The evaluator's status (0 ran; see :class:`~halfcar.analysis.evaluate.Evaluation`).
    feasible : ndarray of bool, shape (N,)
        Ran, objectives finite, every constraint met.
    batch : ndarray of int, shape (N,)
        The evaluate call (batch) that evaluated each design.
    phases : tuple of str, length B
        What each batch was: ``"initial"`` (the first population),
        ``"generation"``, ``"polish"``.
    convergence : ndarray, shape (B, K)
        After each batch, the best feasible value of each objective so far
        (NaN until a design is feasible): for one objective, the best
        objective per generation.
    index : int
        Row of the optimum in ``designs`` (-1: none feasible).
    front : ndarray of int
        Rows of the Pareto front in ``designs``, by the first objective
        (several objectives; empty for one).
    polished : bool
        Whether the polish found a better design than the search.
    success : bool
        A feasible design was found (and, for differential evolution, the
        search converged within ``maxiter``).
    message : str
    seconds : float
        Wall time (s).
    settings : dict
        The evaluation's settings (speed, duration, windows, ...) and the
        search's (maxiter, popsize, tol, polish).
    """

    variables: dict
    objective: object
    objectives: tuple
    constraints: tuple
    constraint_values: dict
    bounds: dict
    method: str
    seed: int
    designs: np.ndarray
    metrics: tuple
    values: np.ndarray
    status: np.ndarray
    feasible: np.ndarray
    batch: np.ndarray
    phases: tuple
    convergence: np.ndarray
    index: int
    front: np.ndarray
    polished: bool
    success: bool
    message: str
    seconds: float = math.nan
    settings: dict = field(default_factory=dict)

    @property
    def keys(self):
        """The variables' dotted keys, in column order."""
        return tuple(self.bounds)

    @property
    def evaluations(self):
        """Designs evaluated."""
        return int(self.status.size)

    @property
    def generations(self):
        """Batches of the search (the initial population and each generation)."""
        return sum(p != "polish" for p in self.phases)

    def column(self, metric):
        """Metric ``metric`` of every design evaluated, shape (N,)."""
        try:
            return self.values[:, self.metrics.index(metric)]
        except ValueError:
            raise KeyError(f"{metric!r}: not evaluated (metrics: "
                           f"{', '.join(self.metrics)})") from None

    def variable(self, key):
        """Variable ``key`` of every design evaluated, shape (N,)."""
        try:
            return self.designs[:, self.keys.index(key)]
        except ValueError:
            raise KeyError(f"{key!r}: not a variable (variables: "
                           f"{', '.join(self.keys)})") from None

    def active(self, constraint):
        """Whether ``constraint`` binds at the optimum (its value within
        :data:`ACTIVE_TOL` of a limit, relative to the limit's scale)."""
        v = self.constraint_values.get(constraint.metric, math.nan)
        return any(math.isfinite(lim) and abs(v - lim) <= ACTIVE_TOL * constraint.scale
                   for lim in (constraint.min, constraint.max))

    def __repr__(self):
        opt = ", ".join(f"{k} = {v:.6g}" for k, v in self.variables.items())
        obj = np.atleast_1d(self.objective)
        objs = ", ".join(f"{n} = {v:.6g}" for n, v in zip(self.objectives, obj))
        return (f"<OptimizationResult {self.method} (seed {self.seed}): {opt}; {objs}; "
                f"{self.evaluations} designs, {self.feasible.sum()} feasible>")


# ---------------------------------------------------------------- arguments

def _bounds(variables):
    if not hasattr(variables, "items") or not variables:
        raise ValueError("variables: give a mapping of dotted keys to (min, max) bounds, "
                         f"got {variables!r}")
    design_variables.check_keys(variables)
    out = {}
    for key, pair in variables.items():
        unit = design_variables.UNITS[key]
        if hasattr(pair, "items"):
            if set(pair) != {"min", "max"}:
                raise ValueError(f"variables[{key!r}]: give min and max (got keys "
                                 f"{', '.join(map(str, pair))})")
            pair = (pair["min"], pair["max"])
        try:
            lo, hi = pair
        except (TypeError, ValueError):
            raise ValueError(f"variables[{key!r}]: must be (min, max) in {unit}, got "
                             f"{pair!r}") from None
        lo = validate.real(f"variables[{key!r}] min", lo, unit)
        hi = validate.real(f"variables[{key!r}] max", hi, unit)
        if not lo < hi:
            raise ValueError(f"variables[{key!r}]: min = {lo!r} {unit} must be below max = "
                             f"{hi!r} {unit}")
        out[key] = (lo, hi)
    return out


def _metric(where, name):
    if name not in UNITS:
        raise ValueError(f"{where}: unknown metric {name!r}; allowed: {', '.join(METRICS)}")
    return name


def _objectives(objective, objectives):
    if (objective is None) == (objectives is None):
        raise ValueError("objective, objectives: give exactly one (a metric name, or a "
                         "sequence of metric names for a Pareto front)")
    if objective is not None:
        if not isinstance(objective, str):
            raise ValueError(f"objective: must be a metric name, got {objective!r}")
        return (_metric("objective", objective),)
    if isinstance(objectives, str) or not objectives:
        raise ValueError(f"objectives: must be a non-empty sequence of metric names, got "
                         f"{objectives!r}")
    names = tuple(_metric(f"objectives[{i}]", n) for i, n in enumerate(objectives))
    if len(set(names)) != len(names):
        raise ValueError(f"objectives: a metric is named twice ({', '.join(names)})")
    return names


def _constraints(constraints):
    out = []
    for i, c in enumerate(constraints or ()):
        where = f"constraints[{i}]"
        if isinstance(c, Constraint):
            c = c.as_dict()
        if not hasattr(c, "items"):
            raise ValueError(f"{where}: must be a mapping {{'metric': ..., 'max': ...}} "
                             f"(and/or 'min'), got {c!r}")
        extra = set(c) - {"metric", "min", "max"}
        if extra:
            raise ValueError(f"{where}: unknown keys {', '.join(sorted(map(str, extra)))} "
                             "(allowed: metric, min, max)")
        if "metric" not in c:
            raise ValueError(f"{where}.metric: missing (required)")
        metric = _metric(f"{where}.metric", c["metric"])
        unit = UNITS[metric]
        if "min" not in c and "max" not in c:
            raise ValueError(f"{where}: give min or max (or both), in {unit}")
        lo = validate.real(f"{where}.min", c["min"], unit) if "min" in c else -math.inf
        hi = validate.real(f"{where}.max", c["max"], unit) if "max" in c else math.inf
        if not lo <= hi:
            raise ValueError(f"{where}: min = {lo!r} {unit} must not exceed max = {hi!r} {unit}")
        out.append(Constraint(metric, lo, hi))
    return tuple(out)


def _count(name, value, default, least):
    if value is None:
        return default
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least:
        raise ValueError(f"{name} = {value!r}: must be an integer >= {least}")
    return int(value)


# ---------------------------------------------------------------- the archive

class _Archive:
    """Every design evaluated, each once: :meth:`lookup` evaluates the rows
    it has not seen in one :func:`evaluate` call (a batch) and returns the
    rows' indices."""

    def __init__(self, run, keys, objectives, constraints, metrics, progress, total):
        self.run, self.keys = run, keys
        self.objectives, self.constraints, self.metrics = objectives, constraints, metrics
        self.obj_cols = [metrics.index(m) for m in objectives]
        self.con_cols = [metrics.index(c.metric) for c in constraints]
        self.index = {}
        self.designs, self.values, self.status, self.batch = [], [], [], []
        self.phases, self.convergence = [], []
        self.best = np.full(len(objectives), np.nan)
        self.progress, self.total = progress, total

    def lookup(self, x, phase):
        """Indices of the designs ``x`` (S, V) (physical units), evaluating
        those not seen before as one batch labelled ``phase``."""
        x = np.ascontiguousarray(x, dtype=float).reshape(-1, len(self.keys))
        new, seen = [], {}
        for row in x:
            key = row.tobytes()
            if key not in self.index and key not in seen:
                seen[key] = len(new)
                new.append(row)
        if new:
            rows = np.array(new)
            ev = self.run({k: rows[:, j] for j, k in enumerate(self.keys)})
            b = len(self.phases)
            start = len(self.designs)
            for i, row in enumerate(rows):
                self.index[row.tobytes()] = start + i
            self.designs.extend(rows)
            self.values.extend(ev.values)
            self.status.extend(ev.status)
            self.batch.extend([b] * len(rows))
            ok = self.feasible(ev.values, ev.status)
            if ok.any():
                batch_best = np.min(ev.values[ok][:, self.obj_cols], axis=0)
                self.best = np.fmin(self.best, batch_best)
            self.phases.append(phase)
            self.convergence.append(self.best.copy())
            if self.progress:
                self.progress(min(len(self.phases), self.total), self.total,
                              f"{phase} {b}" if phase != "polish" else "polish")
        return np.array([self.index[row.tobytes()] for row in x], dtype=np.int64)

    def feasible(self, values, status):
        """Ran, objectives finite, every constraint met (strictly)."""
        values = np.atleast_2d(values)
        ok = (np.asarray(status) == 0) & np.all(np.isfinite(values[:, self.obj_cols]), axis=1)
        for c, j in zip(self.constraints, self.con_cols):
            ok &= c.violation(values[:, j]) == 0.0
        return ok

    def arrays(self):
        n, m = len(self.designs), len(self.metrics)
        designs = np.array(self.designs).reshape(n, len(self.keys))
        values = np.array(self.values).reshape(n, m)
        status = np.array(self.status, dtype=np.int64)
        conv = np.array(self.convergence).reshape(len(self.phases), len(self.objectives))
        return designs, values, status, np.array(self.batch, dtype=np.int64), conv


# ---------------------------------------------------------------- the methods

def _differential_evolution(archive, lo, hi, maxiter, popsize, tol, seed):
    from scipy.optimize import NonlinearConstraint, differential_evolution

    obj = archive.obj_cols[0]

    def phase():
        return "initial" if not archive.phases else "generation"

    def fun(x):  # x: (V, S) -> (S,)
        idx = archive.lookup(x.T, phase())
        f = np.array([archive.values[i][obj] for i in idx], dtype=float)
        ok = np.array([archive.status[i] == 0 for i in idx], dtype=bool)
        return np.where(ok & np.isfinite(f), f, np.inf)

    constraints = ()
    if archive.constraints:
        lb = np.array([c.min for c in archive.constraints])
        ub = np.array([c.max for c in archive.constraints])
        # The value a failed design (or an undefined metric) reports: outside
        # every limit, so that its violation is infinite.
        failed = np.where(np.isfinite(ub), np.inf, -np.inf)

        def cfun(x):  # x: (V, S) -> (M, S)
            idx = archive.lookup(np.asarray(x).T, phase())
            v = np.array([[archive.values[i][j] for j in archive.con_cols] for i in idx],
                         dtype=float).reshape(len(idx), len(archive.con_cols))
            ran = np.array([archive.status[i] == 0 for i in idx], dtype=bool)
            v = np.where(ran[:, None] & np.isfinite(v), v, failed)
            return v.T

        constraints = (NonlinearConstraint(cfun, lb, ub),)

    with np.errstate(invalid="ignore", over="ignore"):
        res = differential_evolution(
            fun, list(zip(lo, hi)), maxiter=maxiter, popsize=popsize, tol=tol, rng=seed,
            polish=False, updating="deferred", vectorized=True, constraints=constraints,
            init="latinhypercube")
    return bool(res.success), str(res.message)


def _polish(archive, lo, hi, x0):
    """SLSQP from ``x0`` within the bounds and constraints, in coordinates
    scaled to the bounds; its gradients by central differences, each
    stencil one batch. Returns the SLSQP message."""
    from scipy.optimize import minimize

    n = lo.size
    span = hi - lo
    obj = archive.obj_cols[0]
    i0 = archive.lookup(x0[None, :], "polish")[0]
    f0 = archive.values[i0][obj]
    scale = abs(f0) if f0 != 0.0 else 1.0
    # A design that fails inside the polish: this much worse than the start
    # (in units of the start), so that the line search backs off.
    bad = 1e3

    def values(idx):
        f = np.array([archive.values[i][obj] for i in idx], dtype=float)
        ran = np.array([archive.status[i] == 0 for i in idx], dtype=bool)
        f = np.where(ran & np.isfinite(f), f / scale, bad + abs(f0) / scale)
        g = []
        for c, j in zip(archive.constraints, archive.con_cols):
            v = np.array([archive.values[i][j] for i in idx], dtype=float)
            ok = ran & np.isfinite(v)
            if math.isfinite(c.max):
                g.append(np.where(ok, (c.max - v) / c.scale - POLISH_MARGIN, -bad))
            if math.isfinite(c.min):
                g.append(np.where(ok, (v - c.min) / c.scale - POLISH_MARGIN, -bad))
        return f, np.array(g).reshape(len(g), len(idx))

    def physical(u):
        return lo + np.clip(u, 0.0, 1.0) * span

    cache = {}

    def at(u, with_gradient):
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        key = u.tobytes()
        if key in cache and (cache[key][2] is not None or not with_gradient):
            return cache[key]
        if not with_gradient:
            f, g = values(archive.lookup(physical(u)[None, :], "polish"))
            cache[key] = (f[0], g[:, 0], None, None)
            return cache[key]
        up = np.minimum(u + FD_STEP, 1.0)
        down = np.maximum(u - FD_STEP, 0.0)
        points = [u]
        for i in range(n):
            p, q = u.copy(), u.copy()
            p[i], q[i] = up[i], down[i]
            points += [p, q]
        f, g = values(archive.lookup(np.array([physical(p) for p in points]), "polish"))
        width = up - down
        df = np.array([(f[1 + 2 * i] - f[2 + 2 * i]) / width[i] for i in range(n)])
        dg = np.array([(g[:, 1 + 2 * i] - g[:, 2 + 2 * i]) / width[i]
                       for i in range(n)]).T.reshape(g.shape[0], n)
        df = np.where(np.isfinite(df), df, 0.0)
        dg = np.where(np.isfinite(dg), dg, 0.0)
        cache[key] = (f[0], g[:, 0], df, dg)
        return cache[key]

    constraints = []
    if archive.constraints:
        constraints = [{"type": "ineq", "fun": lambda u: at(u, False)[1],
                        "jac": lambda u: at(u, True)[3]}]
    u0 = (x0 - lo) / span
    with np.errstate(invalid="ignore", over="ignore"):
        res = minimize(lambda u: at(u, False)[0], u0, jac=lambda u: at(u, True)[2],
                       method="SLSQP", bounds=[(0.0, 1.0)] * n, constraints=constraints,
                       options={"maxiter": POLISH_MAXITER, "ftol": 1e-12})
    # The last iterate (the archive keeps every design; the best feasible wins).
    archive.lookup(physical(res.x)[None, :], "polish")
    return str(res.message)


def _nsga2(archive, lo, hi, maxiter, popsize, seed):
    try:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.problem import Problem
        from pymoo.optimize import minimize
    except ImportError:
        raise ImportError("method = 'nsga2' (a Pareto front of several objectives) needs "
                          "pymoo, the optional 'optimize' extra: pip install "
                          "'halfcar[optimize]'") from None

    k = len(archive.objectives)
    n_con = sum(math.isfinite(c.min) + math.isfinite(c.max) for c in archive.constraints) + 1

    class _Problem(Problem):
        def __init__(self):
            super().__init__(n_var=lo.size, n_obj=k, n_ieq_constr=n_con, xl=lo, xu=hi)

        def _evaluate(self, x, out, *args, **kwargs):
            idx = archive.lookup(x, "initial" if not archive.phases else "generation")
            vals = np.array([archive.values[i] for i in idx]).reshape(len(idx), -1)
            ran = np.array([archive.status[i] == 0 for i in idx], dtype=bool)
            f = vals[:, archive.obj_cols]
            good = ran & np.all(np.isfinite(f), axis=1)
            # A failed design is infeasible with an infinite violation (as in
            # differential evolution: any design that ran beats it); its F is
            # never compared with a feasible one's, but must be finite for
            # pymoo's bookkeeping.
            f = np.where(good[:, None], f, 0.0)
            g = [np.where(good, 0.0, np.inf)]
            for c, j in zip(archive.constraints, archive.con_cols):
                v = vals[:, j]
                ok = good & np.isfinite(v)
                if math.isfinite(c.max):
                    g.append(np.where(ok, (v - c.max) / c.scale, np.inf))
                if math.isfinite(c.min):
                    g.append(np.where(ok, (c.min - v) / c.scale, np.inf))
            out["F"] = f
            out["G"] = np.column_stack(g)

    size = max(popsize * lo.size, MIN_NSGA2_POPULATION)
    minimize(_Problem(), NSGA2(pop_size=size), ("n_gen", maxiter + 1), seed=seed,
             verbose=False)
    return True, f"NSGA-II: {maxiter + 1} generations of {size} designs"


# ---------------------------------------------------------------- the front

def pareto_front(f):
    """Rows of ``f`` (N, K) that no other row dominates (no worse in every
    column and better in one); minimisation, NaN rows excluded.

    Returns
    -------
    ndarray of int
        Indices into ``f``, sorted by the first column.
    """
    f = np.atleast_2d(np.asarray(f, dtype=float))
    rows = np.flatnonzero(np.all(np.isfinite(f), axis=1))
    keep = []
    g = f[rows]
    for a, i in enumerate(rows):
        no_worse = np.all(g <= g[a], axis=1)
        better = np.any(g < g[a], axis=1)
        if not np.any(no_worse & better):
            keep.append(i)
    keep = np.array(keep, dtype=np.int64)
    return keep[np.lexsort(f[keep].T[::-1])] if keep.size else keep


def compromise(f):
    """Row of ``f`` (P, K) nearest the ideal point once each column is
    scaled to [0, 1] over the rows (the front's compromise design)."""
    f = np.atleast_2d(np.asarray(f, dtype=float))
    lo, hi = f.min(axis=0), f.max(axis=0)
    width = np.where(hi > lo, hi - lo, 1.0)
    return int(np.argmin(np.sum(((f - lo) / width) ** 2, axis=1)))


# ---------------------------------------------------------------- optimize

def optimize(vehicle: Vehicle, road: Road, speed=None, variables=None, objective=None,
             objectives=None, constraints=(), method=None, seed=None, maxiter=None,
             popsize=None, polish=True, tol=DEFAULT_TOL, duration: float = 5.0,
             seat_position=None, skip: float = 0.0, event_window: float = EVENT_WINDOW,
             residual_window: float = RESIDUAL_WINDOW, peak_band: float = PEAK_BAND,
             keep_damping_ratio: bool = True, progress=None, client=None) -> OptimizationResult:
    """The design that minimises a metric (or the Pareto front of several).

    Parameters
    ----------
    vehicle : Vehicle
        The base car (every variable not searched keeps its value).
    road : Road
    speed : float, optional
        Forward speed (m/s), > 0; required unless ``run.speed`` or
        ``run.speed_kmh`` is a variable.
    variables : mapping of str to (float, float)
        Dotted keys (:data:`halfcar.analysis.variables.KEYS`) to their
        bounds ``(min, max)`` (or ``{"min": ..., "max": ...}``) in the key's
        unit (:data:`halfcar.analysis.variables.UNITS`), min < max. A bound
        may reach values the car refuses: those designs are infeasible.
    objective : str
        The metric to minimise (:data:`halfcar.analysis.evaluate.METRICS`).
    objectives : sequence of str
        Instead of ``objective``: several metrics, for a Pareto front.
    constraints : sequence of mapping or Constraint
        Each ``{"metric": name, "max": value}`` and/or ``"min"``, in the
        metric's unit (:data:`halfcar.analysis.evaluate.UNITS`).
    method : {"differential_evolution", "nsga2"}, optional
        Default: differential evolution for one objective, NSGA-II (needs
        pymoo) for several.
    seed : int >= 0, optional
        The search's seed; without one a seed is drawn (and recorded).
    maxiter : int >= 1, optional
        Generations after the initial population (default
        :data:`DEFAULT_MAXITER`); differential evolution may stop earlier,
        once converged (``tol``).
    popsize : int >= 1, optional
        Designs per generation as a multiple of the number of variables
        (default :data:`DEFAULT_POPSIZE`).
    polish : bool
        One objective: refine the search's best feasible design locally
        (SLSQP, module docstring). Ignored for several objectives.
    tol : float >= 0
        Differential evolution's relative convergence tolerance.
    duration, seat_position, skip, event_window, residual_window, peak_band, keep_damping_ratio
        As for :func:`halfcar.analysis.evaluate.evaluate` (s, m, s, s, s,
        fraction of h, -).
    progress : callable, optional
        Called as ``progress(batches done, batches expected, what)`` after
        each batch (the command line's :class:`halfcar.cli.progress.Progress`).
    client : dask.distributed.Client, optional
        Evaluate each batch on that Dask cluster (:func:`halfcar.evaluate`'s
        ``client``): the same designs, the same result, bit for bit.

    Returns
    -------
    OptimizationResult
        For several objectives ``variables`` and ``objective`` are the
        front's compromise design: the front point nearest the ideal point
        once each objective is scaled to [0, 1] over the front.

    Raises
    ------
    ValueError
        For a malformed request (unknown key or metric, bounds out of order,
        a missing speed, several objectives with differential evolution);
        never for a design that cannot be built or run.
    ImportError
        ``method = "nsga2"`` without pymoo (the message says how to install it).
    """
    start = time.perf_counter()
    validate.instance("vehicle", vehicle, Vehicle)
    validate.instance("road", road, Road)
    bounds = _bounds(variables)
    names = _objectives(objective, objectives)
    cons = _constraints(constraints)
    if method is None:
        method = METHODS[0] if len(names) == 1 else "nsga2"
    if method not in METHODS:
        raise ValueError(f"method = {method!r}: allowed {', '.join(METHODS)}")
    if method == "differential_evolution" and len(names) > 1:
        raise ValueError(f"method = 'differential_evolution' minimises one objective (got "
                         f"{len(names)}: {', '.join(names)}); for a Pareto front use "
                         "method = 'nsga2'")
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % (2 ** 32))
    seed = _count("seed", seed, None, 0)
    maxiter = _count("maxiter", maxiter, DEFAULT_MAXITER, 1)
    popsize = _count("popsize", popsize, DEFAULT_POPSIZE, 1)
    tol = validate.real("tol", tol, "(relative)", ge=0.0)
    if progress is not None and progress is not False and not callable(progress):
        raise ValueError(f"progress: must be a callable (done, total, what) or None, got "
                         f"{progress!r}")
    metrics = tuple(dict.fromkeys(list(names) + [c.metric for c in cons]))
    keys = tuple(bounds)
    settings = dict(duration=duration,
                    seat_position=seat_position, skip=skip, event_window=event_window,
                    residual_window=residual_window, peak_band=peak_band,
                    keep_damping_ratio=keep_damping_ratio, client=client)

    def run(assignment):
        return evaluate(vehicle, road, speed, assignment, metrics, **settings, progress=False)

    # The request as evaluate will see it, checked once up front (no design run).
    run({k: np.empty(0) for k in keys})
    lo = np.array([b[0] for b in bounds.values()])
    hi = np.array([b[1] for b in bounds.values()])
    total = maxiter + 1 + (1 if polish and len(names) == 1 else 0)
    archive = _Archive(run, keys, names, cons, metrics, progress or None, total)
    if method == "differential_evolution":
        converged, message = _differential_evolution(archive, lo, hi, maxiter, popsize, tol,
                                                     seed)
    else:
        converged, message = _nsga2(archive, lo, hi, maxiter, popsize, seed)
    designs, values, status, batch, _ = archive.arrays()
    feasible = archive.feasible(values, status)
    polished = False
    if len(names) == 1 and polish and feasible.any():
        f = np.where(feasible, values[:, archive.obj_cols[0]], np.inf)
        before = float(f.min())
        message += "; polish: " + _polish(archive, lo, hi, designs[int(np.argmin(f))])
        designs, values, status, batch, _ = archive.arrays()
        feasible = archive.feasible(values, status)
        polished = bool(np.min(np.where(feasible, values[:, archive.obj_cols[0]], np.inf))
                        < before)
    designs, values, status, batch, conv = archive.arrays()
    front = np.zeros(0, dtype=np.int64)
    obj_cols = archive.obj_cols
    if not feasible.any():
        index = -1
        message += "; no feasible design among those evaluated"
    elif len(names) == 1:
        index = int(np.argmin(np.where(feasible, values[:, obj_cols[0]], np.inf)))
    else:
        rows = np.flatnonzero(feasible)
        front = rows[pareto_front(values[rows][:, obj_cols])]
        index = int(front[compromise(values[front][:, obj_cols])])
    if index >= 0:
        optimum = {k: float(designs[index, j]) for j, k in enumerate(keys)}
        obj = values[index, obj_cols]
        cvals = {c.metric: float(values[index, metrics.index(c.metric)]) for c in cons}
    else:
        optimum = {k: math.nan for k in keys}
        obj = np.full(len(names), np.nan)
        cvals = {c.metric: math.nan for c in cons}
    settings.update(speed=math.nan if speed is None else float(speed), maxiter=maxiter,
                    popsize=popsize, tol=tol, polish=bool(polish))
    return OptimizationResult(
        variables=optimum, objective=float(obj[0]) if len(names) == 1 else obj,
        objectives=names, constraints=cons, constraint_values=cvals, bounds=dict(bounds),
        method=method, seed=seed, designs=designs, metrics=metrics, values=values,
        status=status, feasible=feasible, batch=batch, phases=tuple(archive.phases),
        convergence=conv, index=index, front=front, polished=polished,
        success=bool(index >= 0 and converged), message=message,
        seconds=time.perf_counter() - start, settings=settings)
