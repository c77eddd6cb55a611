"""The smart suspension: a drive over bumps, each crossed at its own speed.

The smart car resets its rear stiffness to the chart's value for each bump's
speed before the bump (its rear damper keeping its damping ratio); the
passive cars keep one rear stiffness: the chart's at a design speed, and
Olley's 0.8 front/rear frequency ratio.
"""

import math
from dataclasses import dataclass

import numpy as np

from halfcar.analysis.chart import stiffness_ratio as chart_ratio
from halfcar.analysis.chart import olley_stiffness_ratio
from halfcar.model.road import Bump
from halfcar.simulation.simulator import simulate
from halfcar.analysis.sweep import design

#: The cars of a drive.
CARS = ("smart", "passive-chart", "passive-olley")
#: Distance of each bump from the start of its run (m).
BUMP_AT = 1.0


@dataclass(frozen=True, eq=False)
class DriveResult:
    """Per car and bump: the run and its metrics.

    Attributes
    ----------
    bumps : tuple of (height m, length m, speed m/s)
    ratios : dict of str to ndarray, shape (B,)
        Rear/front stiffness ratio each car had at each bump.
    runs : dict of str to list of SimulationResult
    metrics : dict of str to list of FlatRideMetrics
    """

    bumps: tuple
    ratios: dict
    runs: dict
    metrics: dict

    def overall(self, car, key):
        """Mean of a metric over the bumps (NaN if any is undefined)."""
        return float(np.mean([getattr(m, key) for m in self.metrics[car]]))


def drive(vehicle: "Vehicle", bumps, design_speed: float, duration: float = 6.0,
          dt: float = 1e-3, at: float = BUMP_AT, residual_window: float = 2.0,
          event_window: float = 2.0) -> "DriveResult":
    """Drive ``vehicle`` (its front and damping ratios) over ``bumps``.

    Parameters
    ----------
    vehicle : Vehicle
        Decoupled car (the chart assumes DI = 1) with ideal dampers.
    bumps : sequence of (height m, length m, speed m/s)
    design_speed : float
        m/s: the speed the passive chart car is tuned for.
    duration, dt : float
        Each bump's run (s).
    at : float
        Distance of each bump from the start of its run (m).
    """
    eps, zeta, f1, l = (vehicle.epsilon, vehicle.front_damping_ratio,
                        vehicle.front_frequency, vehicle.wheelbase)
    passive = float(chart_ratio(l / design_speed, eps, zeta, f1))
    if not math.isfinite(passive):
        raise ValueError(f"design_speed = {design_speed * 3.6:g} km/h: no flat ride exists "
                         "below the chart's minimum speed")
    olley = olley_stiffness_ratio(eps)
    ratios = {car: np.empty(len(bumps)) for car in CARS}
    runs = {car: [] for car in CARS}
    metrics = {car: [] for car in CARS}
    for i, (height, length, speed) in enumerate(bumps):
        k_smart = float(chart_ratio(l / speed, eps, zeta, f1))
        if not math.isfinite(k_smart):
            raise ValueError(f"bump {i}: speed {speed * 3.6:g} km/h is below the chart's "
                             "minimum speed; the smart car has no flat-ride setting there")
        road = Bump(height, length, at=at)
        for car, k in (("smart", k_smart), ("passive-chart", passive), ("passive-olley", olley)):
            res = simulate(design(vehicle, k), road, speed, duration, dt)
            ratios[car][i] = k
            runs[car].append(res)
            metrics[car].append(res.metrics(residual_window, event_window))
    return DriveResult(tuple(bumps), ratios, runs, metrics)
