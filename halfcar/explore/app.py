"""One explorer page (a Bokeh document): its controls wired to its views.

Each browser tab gets its own :class:`Session` (the server calls
:func:`build_document` per tab). Every change of a control replaces one
field of the session's :class:`~halfcar.explore.state.Design` and
recomputes the views (:func:`halfcar.explore.data.compute`); a design that
does not check shows its message in the page, runs nothing, and cannot be
downloaded until it is put right.
"""

import html
import sys
import traceback

from bokeh.layouts import column, row
from bokeh.models import Div

from halfcar.explore.controls import Controls
from halfcar.explore.data import compute
from halfcar.explore.export import scenario_toml
from halfcar.explore.limits import BY_FIELD
from halfcar.explore.state import DesignError
from halfcar.explore.views import Views

_TITLE = ("<b style='font-size:18px'>halfcar explore</b><br><small>the exact half-car over a "
          "road: move the design, watch front and rear meet at their third peak</small>")


class Session:
    """The design, controls and views of one page.

    Parameters
    ----------
    design : Design
        The starting design.
    """

    def __init__(self, design):
        self.design = design
        self.frame = None
        self.note = ""
        self.views = Views()
        self.controls = Controls(design, self.views.toml)
        c = self.controls
        for field, slider in c.sliders.items():
            slider.on_change("value", self._on_slider(field))
        c.damper_kind.on_change("value", lambda attr, old, new: self.change(damper_kind=new))
        c.road_kind.on_change("value", lambda attr, old, new: self.change(road_kind=new))
        c.wheels.on_change("active", lambda attr, old, new: self.change(wheels=bool(new)))
        c.chart_k.on_click(lambda: self._set_ratio(self.design.chart_ratio, "the chart's"))
        c.olley.on_click(lambda: self._set_ratio(self.design.olley_ratio,
                                                 "Olley's (front/rear frequency 0.8)"))
        self.refresh()

    def _on_slider(self, field):
        control = BY_FIELD[field]

        def changed(attr, old, new):
            if new == control.to_widget(getattr(self.design, field)):
                return  # the slider shows the design's own value: no change
            self.change(**{field: control.to_field(new)})
        return changed

    def change(self, **changes):
        """Replace design fields and recompute the views."""
        self.design = self.design.replace(**changes)
        self.controls.enable(self.design)
        self.refresh()

    def _set_ratio(self, ratio_of, whose):
        try:
            k = ratio_of()
        except DesignError as err:
            self._message(str(err), error=True)
            return
        self.note = f"k2/k1 set to {whose}: {k!r}"
        if k == self.design.stiffness_ratio:
            self.refresh()
        else:
            self.controls.set_slider("stiffness_ratio", k)

    def refresh(self):
        """Compute the design's views, or say why it cannot run."""
        d = self.design
        self.controls.car.text = (
            f"<small>car: m = {d.mass:g} kg, a1 = {d.a1:g} m, a2 = {d.a2:g} m "
            f"(eps = a1/l = {d.epsilon:.4g}); dt = {d.dt:g} s</small>")
        try:
            frame = compute(d)
            text = scenario_toml(d, frame.model)
        except DesignError as err:
            self._refuse(str(err))
            return
        except Exception as err:  # a bug: say so in the page and on the console
            traceback.print_exc(file=sys.stderr)
            self._refuse(f"internal error: {type(err).__name__}: {err} (a bug in halfcar; "
                         "please report it with the design)")
            return
        self.frame = frame
        self.views.show(frame)
        toml = self.views.toml
        toml.tags = [f"{d.name}.toml"]
        toml.text = text
        self.controls.download.disabled = False
        self._message(self.note)
        self.note = ""

    def _refuse(self, message):
        self.frame = None
        self.note = ""
        self.controls.download.disabled = True
        self.views.toml.text = "# no scenario: the design has a bad value\n# " + message
        self._message(f"Not simulated: {message}", error=True)

    def _message(self, text, error=False):
        colour = "#b00020" if error else "#1b5e20"
        text = html.escape(text, quote=False)
        self.controls.message.text = f"<div style='color:{colour}'>{text}</div>" if text else ""

    def layout(self):
        """The page's layout: the controls, then the figures and tables."""
        c, v = self.controls, self.views
        s = c.sliders
        controls = column(
            Div(text=_TITLE, width=300), c.car, s["speed_kmh"], s["stiffness_ratio"],
            row(c.chart_k, c.olley), s["front_frequency"], s["front_damping_ratio"],
            s["rear_damping_ratio"], c.damper_kind, s["compression_ratio"],
            s["dynamic_index"], c.wheels, s["wheel_mass"], s["tyre_stiffness"], c.road_kind,
            s["road_height"], s["road_length"], s["duration"], c.download, c.message)
        heave, pitch, chart, curve = v.figures
        return row(controls, column(row(heave, pitch), row(chart, curve),
                                    row(column(v.table, v.notes), v.toml)))


def build_document(doc, design):
    """Fill a Bokeh document with an explorer page starting at ``design``."""
    session = Session(design)
    doc.title = "halfcar explore"
    doc.add_root(session.layout())
    # The exact metrics, drawn by no renderer: a root, so that the page has them.
    doc.add_root(session.views.metrics)
    return session
