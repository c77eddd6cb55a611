"""The flat-ride explorer (``halfcar explore``): a design moved by controls in
the browser, simulated exactly on every change.

The rooms: the controls' ranges (:mod:`.limits`), the design and its
validation (:mod:`.state`), what the views show, computed from a design
(:mod:`.data`), the design as a scenario file (:mod:`.export`), and the
Bokeh page (:mod:`.views`, :mod:`.controls`, :mod:`.app`) and its server
(:mod:`.server`). Only the last three import Bokeh (the ``explore`` extra:
``pip install 'halfcar[explore]'``); the rest is plain Python, importable
and testable without it.
"""

from halfcar.explore.state import Design, DesignError

__all__ = ["Design", "DesignError"]
