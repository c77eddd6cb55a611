"""The explorer's controls: what each sets, its label, unit and range.

One table serves both sides: the page's widgets take their ranges from it
(a slider cannot leave them), and :meth:`halfcar.explore.state.Design.check`
refuses any value outside them, whatever sent it. A control shows its value
in a display unit (km/h, cm, kN/m) and the design holds it in the unit of
its field; :meth:`Control.to_field` and :meth:`Control.to_widget` convert,
by one multiplication or division each (``7 cm -> 7 / 100 m`` is the double
nearest 0.07 m, as a user means it).
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Control:
    """A slider of the page and the design field it sets.

    Attributes
    ----------
    field : str
        The :class:`~halfcar.explore.state.Design` field.
    label : str
        What the page calls it, with its display unit.
    unit : str
        The field's unit (``""`` if dimensionless).
    low, high : float
        The allowed range, in the field's unit (both ends allowed).
    step : float
        The slider's step, in the display unit.
    multiply, divide : float
        Field value = display value ``* multiply / divide`` (one of them 1).
    """

    field: str
    label: str
    unit: str
    low: float
    high: float
    step: float
    multiply: float = 1.0
    divide: float = 1.0

    def to_field(self, shown):
        """The field's value for a display value."""
        return shown * self.multiply / self.divide

    def to_widget(self, value):
        """The display value of a field's value."""
        return value * self.divide / self.multiply

    @property
    def widget_range(self):
        """``(start, end)`` of the slider, in the display unit."""
        return self.to_widget(self.low), self.to_widget(self.high)


#: The sliders, in the page's order.
CONTROLS = (
    Control("speed_kmh", "speed (km/h)", "km/h", 5.0, 200.0, 0.5),
    Control("stiffness_ratio", "rear/front stiffness ratio k2/k1", "", 0.2, 5.0, 0.001),
    Control("front_frequency", "front frequency f1 (Hz)", "Hz", 0.5, 3.0, 0.01),
    Control("front_damping_ratio", "front damping ratio zeta1", "", 0.05, 0.95, 0.01),
    Control("rear_damping_ratio", "rear damping ratio zeta2", "", 0.05, 0.95, 0.01),
    Control("compression_ratio", "bilinear compression/extension ratio", "", 0.0, 2.0, 0.05),
    Control("dynamic_index", "dynamic index r^2/(a1 a2)", "", 0.5, 2.0, 0.01),
    Control("wheel_mass", "wheel mass (kg, each)", "kg", 10.0, 150.0, 1.0),
    Control("tyre_stiffness", "tyre stiffness (kN/m)", "N/m", 5e4, 5e5, 5.0, multiply=1000.0),
    Control("road_height", "road height (cm)", "m", -0.2, 0.2, 0.5, divide=100.0),
    Control("road_length", "ramp / bump length (m)", "m", 0.1, 20.0, 0.1),
    Control("duration", "duration (s)", "s", 1.0, 20.0, 0.5),
)

BY_FIELD = {c.field: c for c in CONTROLS}

#: The choices of the selects.
DAMPER_KINDS = ("ideal", "bilinear", "linear")
ROAD_KINDS = ("step", "ramp", "bump")

#: Most output points of one run the page draws (a slider move sends them all).
MAX_POINTS = 200_001

#: Speeds of the residual-pitch curve (km/h): this many across the speed range.
CURVE_SPEEDS = 40
