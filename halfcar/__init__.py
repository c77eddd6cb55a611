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

__all__ = [
    "__version__", "Bump", "BumpStop", "Damper", "MultiSlopeDamper", "Wheel", "chart", "Extrema", "Mode", "Profile", "Ramp",
    "Road", "SimulationError", "SimulationResult", "Step", "Suspension",
    "Simulator", "SwitchEvent", "Vehicle", "corner_masses", "simulate",
]
