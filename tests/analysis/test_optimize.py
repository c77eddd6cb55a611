"""halfcar.optimize: known optima, reproducibility, constraints that bind,
failed designs, the Pareto front.

The reference answers come from halfcar.evaluate directly (a fine grid and
a bounded scalar refinement on it), never from optimize's own code path.
The car is the reference sedan (an assumption, tests/conftest.py) with
ideal dampers over a 5 cm step at 28 km/h; its flat-ride metrics cost about
a millisecond per design, so each test takes a second or two once the
kernels are compiled.
"""

import math
import sys

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import halfcar as hc
from halfcar.analysis.optimize import Constraint, pareto_front

from ..conftest import corner_car

SPEED = 28 / 3.6
STEP = hc.Step(0.05)
K = "vehicle.rear.stiffness_ratio"
Z = "vehicle.rear.damper.damping_ratio"


@pytest.fixture(scope="module")
def car():
    return corner_car(rear_frequency=1.2)


def _residual(car, ks):
    ev = hc.evaluate(car, STEP, SPEED, {K: np.atleast_1d(ks)}, metrics=["residual_pitch_rms"])
    return ev["residual_pitch_rms"]


def _reference_optimum(car, lo, hi, n=401):
    """The least residual pitch over k2/k1 in [lo, hi]: the best of a fine
    grid, refined by a bounded scalar search between its neighbours."""
    ks = np.linspace(lo, hi, n)
    r = _residual(car, ks)
    i = int(np.nanargmin(r))
    res = minimize_scalar(lambda k: float(_residual(car, k)[0]),
                          bounds=(ks[max(i - 1, 0)], ks[min(i + 1, n - 1)]),
                          method="bounded", options={"xatol": 1e-9})
    return float(res.x), float(res.fun), float(ks[i]), float(r[i])


def test_one_variable_finds_the_optimum_of_a_fine_sweep(car):
    k_ref, r_ref, k_grid, r_grid = _reference_optimum(car, 0.8, 1.6)
    res = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6)}, objective="residual_pitch_rms",
                      seed=1, maxiter=30, popsize=10)
    k = res.variables[K]
    assert res.success and res.index >= 0 and res.feasible[res.index]
    assert abs(k - k_ref) <= 0.005 * k_ref          # the bar: 0.5 % of the variable
    assert abs(k - k_ref) <= 1e-4 * k_ref           # and in fact much closer
    assert res.objective <= r_grid
    assert res.objective == pytest.approx(r_ref, rel=1e-8)
    # The search alone (differential evolution, no polish) gets there too.
    search = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6)}, objective="residual_pitch_rms",
                         seed=1, maxiter=30, popsize=10, polish=False, tol=1e-3)
    assert "polish" not in search.phases
    assert abs(search.variables[K] - k_ref) <= 0.005 * k_ref
    # ... by converging on it: its last generation's trial designs gather there.
    last = search.designs[search.batch == search.batch.max(), 0]
    assert abs(np.median(last) - k_ref) <= 0.005 * k_ref
    # The reported optimum is what the evaluator gives for that design.
    again = _residual(car, k)[0]
    assert again == res.objective
    # Against the analytic chart: the least residual pitch is not at the
    # chart's k (where the third peaks meet exactly) but 9.3 % below it.
    v = car
    k_chart = float(hc.chart.stiffness_ratio(tau=v.wheelbase / SPEED, epsilon=v.epsilon,
                                             zeta=0.5, f1=1.0))
    assert k_chart == pytest.approx(1.2339, abs=1e-4)
    assert k / k_chart == pytest.approx(0.905, abs=0.005)
    sync = hc.evaluate(car, STEP, SPEED, {K: [k_chart, k]}, metrics=["sync_height_error"])
    assert sync.values[0, 0] < 1e-12 < 1e-3 < sync.values[1, 0]


def test_two_variables_as_the_shipped_flat_ride_scenario(car):
    res = hc.optimize(car, STEP, SPEED, {K: (0.6, 2.0), Z: (0.1, 1.0)},
                      objective="residual_pitch_rms", seed=1, maxiter=60, popsize=10)
    assert res.variables[K] == pytest.approx(1.1189, rel=1e-3)
    assert res.variables[Z] == pytest.approx(0.5032, rel=2e-3)
    # A local check around the optimum (through the evaluator): no neighbour
    # on a small grid does better.
    dk, dz = np.meshgrid(np.linspace(-0.01, 0.01, 5), np.linspace(-0.01, 0.01, 5))
    ev = hc.evaluate(car, STEP, SPEED, {K: res.variables[K] + dk.ravel(),
                                         Z: res.variables[Z] + dz.ravel()},
                     metrics=["residual_pitch_rms"])
    assert np.nanmin(ev["residual_pitch_rms"]) >= res.objective * (1 - 1e-9)


def test_the_polish_goes_through_the_evaluator_and_improves(car):
    res = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6)}, objective="residual_pitch_rms",
                      seed=2, maxiter=3, popsize=5)
    phases = np.array(res.phases)
    assert phases[0] == "initial" and "polish" in phases
    assert res.polished and phases[res.batch[res.index]] == "polish"
    search_best = np.min(res.column("residual_pitch_rms")[phases[res.batch] != "polish"])
    assert res.objective < search_best
    # The convergence record is the best feasible objective after each batch.
    assert res.convergence.shape == (len(res.phases), 1)
    assert np.all(np.diff(res.convergence[:, 0]) <= 0)
    assert res.convergence[-1, 0] == res.objective
    assert np.bincount(res.batch).tolist() == [int((res.batch == b).sum())
                                                for b in range(len(res.phases))]
    unpolished = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6)},
                             objective="residual_pitch_rms", seed=2, maxiter=3, popsize=5,
                             polish=False)
    assert "polish" not in unpolished.phases and not unpolished.polished
    assert unpolished.objective == search_best


def test_the_same_seed_gives_the_same_designs_bit_for_bit(car):
    kwargs = dict(objective="residual_pitch_rms", maxiter=6, popsize=6,
                  constraints=[{"metric": "sync_height_error", "max": 0.01}])
    a = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6), Z: (0.2, 0.8)}, seed=7, **kwargs)
    b = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6), Z: (0.2, 0.8)}, seed=7, **kwargs)
    assert a.designs.tobytes() == b.designs.tobytes()
    assert a.values.tobytes() == b.values.tobytes()
    assert a.variables == b.variables and a.objective == b.objective
    assert a.phases == b.phases and a.seed == b.seed == 7
    c = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6), Z: (0.2, 0.8)}, seed=8, **kwargs)
    assert c.designs[:10].tobytes() != a.designs[:10].tobytes()
    # Without a seed one is drawn and recorded: it reproduces the run.
    d = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6)}, objective="residual_pitch_rms",
                    maxiter=2, popsize=5, polish=False)
    e = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6)}, objective="residual_pitch_rms",
                    maxiter=2, popsize=5, polish=False, seed=d.seed)
    assert d.designs.tobytes() == e.designs.tobytes()


def test_a_binding_constraint_binds(car):
    free = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6)}, objective="residual_pitch_rms",
                       seed=3, maxiter=20, popsize=10,
                       constraints=[{"metric": "sync_height_error", "max": 0.05}])
    limit = 1e-3
    bound = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6)}, objective="residual_pitch_rms",
                        seed=3, maxiter=20, popsize=10,
                        constraints=[{"metric": "sync_height_error", "max": limit}])
    (c_free,), (c_bound,) = free.constraints, bound.constraints
    # The loose limit leaves the free optimum (sync error 0.004 there) ...
    assert not free.active(c_free)
    assert free.constraint_values["sync_height_error"] == pytest.approx(0.00395, rel=0.01)
    # ... the tight one moves the optimum onto the constraint.
    assert bound.active(c_bound)
    assert bound.constraint_values["sync_height_error"] <= limit
    assert bound.constraint_values["sync_height_error"] == pytest.approx(limit, rel=1e-6)
    assert bound.variables[K] - free.variables[K] > 0.05
    assert bound.objective > free.objective
    # Against a fine grid: the best feasible grid design is next to it.
    ks = np.linspace(0.8, 1.6, 801)
    ev = hc.evaluate(car, STEP, SPEED, {K: ks},
                     metrics=["residual_pitch_rms", "sync_height_error"])
    ok = ev["sync_height_error"] <= limit
    best = ks[ok][np.argmin(ev["residual_pitch_rms"][ok])]
    assert abs(bound.variables[K] - best) <= 1.5 * (ks[1] - ks[0])
    assert bound.objective <= np.min(ev["residual_pitch_rms"][ok])
    # Every design it calls feasible meets the limit; every other one does not.
    s = bound.column("sync_height_error")
    assert np.all(s[bound.feasible] <= limit)
    assert np.all(~(s[~bound.feasible] <= limit) | (bound.status[~bound.feasible] != 0))


def test_a_lower_limit_binds_too(car):
    res = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6)}, objective="residual_pitch_rms",
                      seed=4, maxiter=20, popsize=10,
                      constraints=[Constraint("event_pitch_rms", min=0.30)])
    assert res.constraint_values["event_pitch_rms"] == pytest.approx(0.30, rel=1e-6)
    assert res.constraint_values["event_pitch_rms"] >= 0.30
    assert res.variables[K] < 1.0  # event pitch falls with k2/k1 (0.30 near k = 0.99)


def test_failed_designs_are_infeasible_and_never_raise(car):
    # k2/k1 <= 0 cannot be built: about a third of the range fails.
    res = hc.optimize(car, STEP, SPEED, {K: (-0.8, 1.6)}, objective="residual_pitch_rms",
                      seed=5, maxiter=10, popsize=10)
    failed = res.status != 0
    assert failed.any() and not res.feasible[failed].any()
    assert np.all(np.isnan(res.values[failed]))
    assert res.index >= 0 and res.status[res.index] == 0
    assert res.variables[K] == pytest.approx(1.117, rel=1e-3)
    # Nothing runs at all: a result saying so, no exception.
    none = hc.optimize(car, STEP, SPEED, {Z: (-2.0, -1.0)}, objective="residual_pitch_rms",
                       seed=5, maxiter=3, popsize=5)
    assert none.index == -1 and not none.success and not none.feasible.any()
    assert math.isnan(none.variables[Z]) and math.isnan(none.objective)
    assert "no feasible design" in none.message
    assert np.all(none.status == -1)


def test_an_undefined_objective_is_infeasible(car):
    # Front damping ratio >= 1: no third peak, so no residual pitch (NaN).
    res = hc.optimize(car, STEP, SPEED, {"vehicle.front.damper.damping_ratio": (0.3, 1.5)},
                      objective="residual_pitch_rms", seed=6, maxiter=5, popsize=6)
    zeta = res.variable("vehicle.front.damper.damping_ratio")
    r = res.column("residual_pitch_rms")
    assert np.any(np.isnan(r) & (res.status == 0))
    assert not np.any(res.feasible & np.isnan(r))
    assert res.feasible[res.index] and zeta[res.index] < 1.0


def test_pareto_front_is_non_dominated_among_the_evaluated_designs(car):
    pytest.importorskip("pymoo")
    names = ["residual_pitch_rms", "event_pitch_rms"]
    res = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6), Z: (0.2, 0.8)}, objectives=names,
                      seed=11, maxiter=8, popsize=8)
    assert res.method == "nsga2" and res.front.size >= 5
    f = res.values[:, [res.metrics.index(m) for m in names]]
    feasible = np.flatnonzero(res.feasible)
    for i in res.front:  # brute force, independent of pareto_front()
        others = f[feasible]
        dominated = np.all(others <= f[i], axis=1) & np.any(others < f[i], axis=1)
        assert not dominated.any()
    rest = np.setdiff1d(feasible, res.front)
    for i in rest:  # and every other feasible design is dominated by a front point
        assert np.any(np.all(f[res.front] <= f[i], axis=1) & np.any(f[res.front] < f[i], axis=1))
    assert res.index in res.front
    np.testing.assert_array_equal(res.objective, f[res.index])
    # The two objectives conflict: along the front one falls as the other rises.
    order = res.front[np.argsort(f[res.front, 0])]
    assert np.all(np.diff(f[order, 1]) <= 0)
    again = hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6), Z: (0.2, 0.8)}, objectives=names,
                        seed=11, maxiter=8, popsize=8)
    assert again.designs.tobytes() == res.designs.tobytes()


def test_nsga2_keeps_failed_designs_and_violations_off_the_front(car):
    pytest.importorskip("pymoo")
    names = ["residual_pitch_rms", "event_pitch_rms"]
    res = hc.optimize(car, STEP, SPEED, {K: (-0.5, 1.6)}, objectives=names, seed=12,
                      maxiter=6, popsize=10,
                      constraints=[{"metric": "event_pitch_peak", "max": 0.94}])
    failed = res.status != 0
    assert failed.any() and not res.feasible[failed].any()
    peak = res.column("event_pitch_peak")
    assert np.any(peak > 0.94)  # some designs that ran violate the limit ...
    assert np.all(peak[res.front] <= 0.94)  # ... none of them is on the front
    assert np.all(res.status[res.front] == 0) and np.all(res.variable(K)[res.front] > 0)


def test_pareto_front_by_hand():
    f = np.array([[1.0, 5.0], [2.0, 3.0], [3.0, 4.0], [4.0, 1.0], [2.0, 3.0], [np.nan, 0.0],
                  [5.0, 5.0]])
    assert pareto_front(f).tolist() == [0, 1, 4, 3]


def test_without_pymoo_the_message_says_how_to_install_it(car, monkeypatch):
    for name in ("pymoo", "pymoo.algorithms.moo.nsga2", "pymoo.core.problem",
                 "pymoo.optimize"):
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(ImportError, match=r"pip install 'halfcar\[optimize\]'"):
        hc.optimize(car, STEP, SPEED, {K: (0.8, 1.6)},
                    objectives=["residual_pitch_rms", "event_pitch_rms"], maxiter=1)


@pytest.mark.parametrize("kwargs, match", [
    (dict(variables={"vehicle.rear.stiffnes": (1, 2)}), "unknown key 'vehicle.rear.stiffnes'"),
    (dict(variables={K: (1.6, 0.8)}), r"min = 1.6 - must be below max = 0.8 -"),
    (dict(variables={K: (0.8, math.inf)}), r"max"),
    (dict(variables={K: 1.2}), r"must be \(min, max\)"),
    (dict(variables={}), "variables: give a mapping"),
    (dict(objective="comfort"), "objective: unknown metric 'comfort'; allowed: "),
    (dict(objective=None), "give exactly one"),
    (dict(objectives=["residual_pitch_rms", "event_pitch_rms"],
          method="differential_evolution"), "minimises one objective"),
    (dict(method="bfgs"), "method = 'bfgs': allowed differential_evolution, nsga2"),
    (dict(constraints=[{"metric": "sync_height_error"}]), r"constraints\[0\]: give min or max"),
    (dict(constraints=[{"metric": "x", "max": 1}]), r"constraints\[0\].metric: unknown metric"),
    (dict(constraints=[{"metric": "sync_height_error", "min": 2, "max": 1}]),
     "must not exceed max"),
    (dict(seed=-1), "seed = -1: must be an integer >= 0"),
    (dict(maxiter=0), "maxiter = 0: must be an integer >= 1"),
    (dict(duration=-1.0), "duration"),
    (dict(speed=None), "speed: give a speed"),
])
def test_malformed_requests_are_refused_with_the_parameter_named(car, kwargs, match):
    args = dict(variables={K: (0.8, 1.6)}, objective="residual_pitch_rms", speed=SPEED)
    if "objectives" in kwargs:
        args.pop("objective")
    args.update(kwargs)
    speed = args.pop("speed")
    with pytest.raises(ValueError, match=match):
        hc.optimize(car, STEP, speed, **args)
