"""Near-grazing switches: two crossings inside one output step are both found.

On an ISO 8608 class C road the rear damper velocity of this 4-DOF car rises
to +9e-5 m/s and falls back within 0.55 ms around t = 0.98 s. scipy's
solve_ivp (end-of-step sign test) misses that pair; halfcar's bracket tests
the derivative too and locates both, whatever the output step.
"""

import numpy as np

import halfcar as hc
from halfcar.standards.iso8608 import random_profile


def car():
    mf, mr = hc.corner_masses(1500.0, 1.144, 1.456)
    f = hc.Suspension.from_ride(1.0, 0.4, mf, 1 / 3)
    r = hc.Suspension.from_ride(1.2, 0.4, mr, 1 / 3)
    return hc.Vehicle(1500.0, 1.144, 1.456,
                      hc.Suspension(f.stiffness, f.damper, wheel=hc.Wheel(40.0, 2.0e5)),
                      hc.Suspension(r.stiffness, r.damper, wheel=hc.Wheel(45.0, 2.0e5)),
                      dynamic_index=1.0)


def pair(res):
    return [e for e in res.events if e.axle == "rear" and e.element == "damper"
            and 0.975 < e.time < 0.985]


def test_double_crossing_inside_one_output_step_is_found_for_any_dt():
    road = random_profile("C", 100.0, seed=8608, spacing=0.05)
    runs = [hc.simulate(car(), road, 80 / 3.6, 1.0, dt) for dt in (1e-3, 1e-2, 0.1)]
    found = [pair(r) for r in runs]
    for p in found:
        assert [e.branch for e in p] == ["extension", "compression"]
        assert p[1].time - p[0].time < 1e-3          # both inside one 1 ms step
    for p in found[1:]:
        np.testing.assert_allclose([e.time for e in p], [e.time for e in found[0]],
                                   rtol=0, atol=1e-12)
    # And the motion at common times does not depend on dt.
    assert np.max(np.abs(runs[0].rear[::100] - runs[2].rear)) <= 1e-13
