"""One small call of each command's kernels: what a first run compiles.

``first_calls("simulate")`` runs what ``halfcar run`` calls (a run, a
derived output, its flat-ride metrics), ``first_calls("sweep")`` a two by
two sweep in the integrator, ``first_calls("closed-form sweep")`` one of an
uncoupled car in closed form, each on a small car in well under a second
once compiled. Used
to fill numba's cache (the test suite before its workers start) and to
record the argument types a command compiles its kernels for
(:mod:`halfcar.simulation.parallel_compile`).
"""

import numpy as np

from halfcar.analysis.flat_ride import flat_ride_metrics
from halfcar.analysis.sweep import sweep
from halfcar.model.damper import Damper
from halfcar.model.road import Step
from halfcar.model.suspension import Suspension
from halfcar.model.vehicle import Vehicle
from halfcar.simulation.simulator import simulate

COMMANDS = ("simulate", "sweep", "closed-form sweep")


def first_calls(command):
    """Call the kernels of ``command`` (one of :data:`COMMANDS`) once."""
    car = Vehicle(1500.0, 1.144, 1.456, Suspension(3e4, Damper(2e3, 6e2)),
                  Suspension(3.3e4, Damper.ideal(2.2e3)), dynamic_index=1.1)
    if command == "simulate":
        res = simulate(car, Step(0.05), 10.0, 2.0, 1e-3)
        res.front_acceleration  # noqa: B018 -- the derived outputs' kernel
        flat_ride_metrics(res, 1.0, 1.0, 0.0)
    elif command == "sweep":
        sweep(car, Step(0.05), np.array([8.0, 9.0]), np.array([1.0, 1.2]), duration=2.0,
              progress=False, method="integrator")
    elif command == "closed-form sweep":
        sweep(car.replace(dynamic_index=1.0), Step(0.05), np.array([8.0, 9.0]),
              np.array([1.0, 1.2]), duration=2.0, progress=False, method="closed-form")
    else:
        raise ValueError(f"command = {command!r}: must be one of {', '.join(COMMANDS)}")
