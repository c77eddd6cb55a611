"""The explorer's controls (Bokeh widgets), built from :mod:`halfcar.explore.limits`.

Each slider's range is its control's (:class:`~halfcar.explore.limits.Control`),
so the page cannot leave it; the design checks every value again
(:meth:`~halfcar.explore.state.Design.check`) whatever sent it. Each widget
has the name of its design field (``speed_kmh``, ``damper_kind``, ...) and
a CSS class ``hc-<name>``, by which the page's scripts and the browser test
find it.
"""

from bokeh.models import Button, Checkbox, CustomJS, Div, Select, Slider

from halfcar.explore.limits import BY_FIELD, CONTROLS, DAMPER_KINDS, ROAD_KINDS

#: Number formats of the sliders' shown values (numbro), by field.
_FORMATS = {"stiffness_ratio": "0.0000", "front_frequency": "0.00",
            "front_damping_ratio": "0.00", "rear_damping_ratio": "0.00",
            "compression_ratio": "0.00", "dynamic_index": "0.00", "road_height": "0.0",
            "road_length": "0.0", "duration": "0.0", "speed_kmh": "0.0"}

#: Which fields' sliders only matter for some choices: field -> (choice, values).
DEPENDS = {"compression_ratio": ("damper_kind", ("bilinear",)),
           "wheel_mass": ("wheels", (True,)), "tyre_stiffness": ("wheels", (True,)),
           "road_length": ("road_kind", ("ramp", "bump"))}

#: The page's script that saves the scenario text as a file.
_DOWNLOAD_JS = """
const blob = new Blob([toml.text], {type: "application/toml"});
const url = URL.createObjectURL(blob);
const link = document.createElement("a");
link.href = url;
link.download = toml.tags[0];
document.body.appendChild(link);
link.click();
link.remove();
setTimeout(() => URL.revokeObjectURL(url), 10000);
"""


class Controls:
    """The widgets of one page, set from a design.

    Parameters
    ----------
    design : Design
        The starting values.
    toml : bokeh.models.PreText
        The scenario text the download button saves (its ``tags[0]``: the
        file name).
    """

    def __init__(self, design, toml):
        self.sliders = {}
        for c in CONTROLS:
            start, end = c.widget_range
            self.sliders[c.field] = Slider(
                title=c.label, start=start, end=end, step=c.step,
                value=c.to_widget(getattr(design, c.field)), format=_FORMATS.get(c.field, "0"),
                **_named(c.field), width=300)
        self.damper_kind = Select(title="damper", value=design.damper_kind,
                                  options=list(DAMPER_KINDS), **_named("damper_kind"), width=300)
        self.road_kind = Select(title="road", value=design.road_kind, options=list(ROAD_KINDS),
                                **_named("road_kind"), width=300)
        self.wheels = Checkbox(label="wheels on tyres (the 4-DOF car)", active=design.wheels,
                               **_named("wheels"))
        self.chart_k = Button(label="chart's k", button_type="primary", **_named("chart_k"),
                              width=145)
        self.olley = Button(label="Olley 0.8", **_named("olley"), width=145)
        self.download = Button(label="download scenario (TOML)", button_type="success",
                               **_named("download"), width=300)
        self.download.js_on_click(CustomJS(args={"toml": toml}, code=_DOWNLOAD_JS))
        self.message = Div(**_named("message"), width=300)
        self.car = Div(**_named("car"), width=300)
        self.enable(design)

    def enable(self, design):
        """Grey out the sliders the design's choices leave unused."""
        for field, (choice, values) in DEPENDS.items():
            self.sliders[field].disabled = getattr(design, choice) not in values

    def set_slider(self, field, value):
        """Move a slider to a field value (its on-change callbacks run)."""
        self.sliders[field].value = BY_FIELD[field].to_widget(value)


def _named(name):
    """A widget's ``name`` and CSS class ``hc-<name>``."""
    return {"name": name, "css_classes": [f"hc-{name}"]}
