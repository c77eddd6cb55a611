"""Short reprs and notebook tables (the issue measured a 5 000-character
repr of a 5 s result)."""

import numpy as np

import halfcar as hc
from halfcar.base.display import html_table


def _car(wheels=False):
    w = hc.Wheel(40.0, 2e5) if wheels else None
    return hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension(3e4, hc.Damper(2400.0, 800.0), wheel=w),
                      hc.Suspension(3.6e4, hc.Damper(2100.0, 700.0), wheel=w),
                      dynamic_index=1.2)


def test_reprs_are_short_and_say_the_key_numbers():
    car = _car(wheels=True)
    res = hc.simulate(car, hc.Step(0.05), 7.0, 5.0, 1e-3)
    sweep = hc.sweep(_car(), hc.Step(0.05), np.array([10.0, 20.0]), np.array([1.0, 1.5, 2.0]),
                     duration=4.0, progress=False)
    for obj, must in ((car, ["1500 kg", "DI = 1.2", "30 kN/m", "wheel 40 kg"]),
                      (res, ["Step", "7 m/s", "5 s", "with wheels"]),
                      (sweep, ["6 (2 speeds x 3 ratios)", "36 .. 72 km/h"])):
        text = repr(obj)
        assert len(text) < 300, text
        for piece in must:
            assert piece in text, (piece, text)
        table = obj._repr_html_()
        assert table.startswith("<table>") and table.count("<tr>") >= 5


def test_html_table_escapes():
    out = html_table("a<b", [("x & y", "<script>")])
    assert "<script>" not in out and "&lt;script&gt;" in out and "a&lt;b" in out
