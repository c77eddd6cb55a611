"""halfcar: exact time-domain half-car (pitch-plane) ride simulator.

Olley's flat ride, the decoupled bicycle car and the ideal nonlinear damper
(Marzbani, Simic, Fard, Jazar), simulated exactly by event-driven
propagation of the piecewise-linear equations of motion.
"""

from halfcar._version import __version__
from halfcar.model.damper import Damper, MultiSlopeDamper
from halfcar.base.errors import SimulationError
from halfcar.simulation.result import Extrema, SimulationResult, SwitchEvent
from halfcar.model.road import Bump, Profile, Ramp, Road, Step
from halfcar.simulation.simulator import Simulator, simulate
from halfcar.model.suspension import Suspension
from halfcar.model.modes import Mode
from halfcar.model.vehicle import Vehicle, corner_masses
from halfcar.model.bump_stop import BumpStop
from halfcar.model.wheel import Wheel
from halfcar.analysis import chart

# Submodules and the analyses, reachable from ``import halfcar`` and imported
# on first use (``hc.sweep(...)``, ``hc.iso8608.random_profile(...)``): the
# package's import stays light for the command line.
_LAZY = {
    "iso8608": ("halfcar.standards.iso8608", None),
    "iso2631": ("halfcar.standards.iso2631", None),
    "frequency": ("halfcar.analysis.frequency", None),
    "frequency_response": ("halfcar.analysis.frequency", "frequency_response"),
    "comfort": ("halfcar.analysis.comfort", "comfort"),
    "Comfort": ("halfcar.analysis.comfort", "Comfort"),
    "sweep": ("halfcar.analysis.sweep", "sweep"),
    "evaluate": ("halfcar.analysis.evaluate", "evaluate"),
    "Evaluation": ("halfcar.analysis.evaluate", "Evaluation"),
    "optimize": ("halfcar.analysis.optimize", "optimize"),
    "OptimizationResult": ("halfcar.analysis.optimize", "OptimizationResult"),
    "SweepResult": ("halfcar.analysis.sweep", "SweepResult"),
    "check_chart": ("halfcar.analysis.chart_check", "check_chart"),
    "ChartCheck": ("halfcar.analysis.chart_check", "ChartCheck"),
    "drive": ("halfcar.analysis.drive", "drive"),
    "DriveResult": ("halfcar.analysis.drive", "DriveResult"),
    "flat_ride_metrics": ("halfcar.analysis.flat_ride", "flat_ride_metrics"),
    "FlatRideMetrics": ("halfcar.analysis.flat_ride", "FlatRideMetrics"),
    "load_scenario": ("halfcar.io.scenario", "load_scenario"),
    "read_results": ("halfcar.io.hdf5", "read_results"),
    "read_sweep": ("halfcar.io.hdf5", "read_sweep"),
    "write_results": ("halfcar.io.hdf5", "write_results"),
}


def __getattr__(name):
    import importlib

    try:
        module, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'halfcar' has no attribute {name!r}") from None
    value = importlib.import_module(module)
    value = value if attr is None else getattr(value, attr)
    globals()[name] = value  # once imported, an ordinary attribute
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "__version__", "Bump", "BumpStop", "Damper", "MultiSlopeDamper", "Wheel", "chart", "Extrema",
    "Mode", "Profile", "Ramp", "Road", "SimulationError", "SimulationResult", "Simulator",
    "Step", "Suspension", "SwitchEvent", "Vehicle", "corner_masses", "simulate",
    *_LAZY,
]
