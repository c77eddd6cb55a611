"""The paper's flat ride: reference sedan, ideal dampers, rear tuned by the
analytic chart at 28 km/h; front and rear meet at their third peak.

The reference sedan (m = 1500 kg, a1 = 1.144 m, a2 = 1.456 m, DI = 1,
f1 = 1.0 Hz, zeta = 0.5) is an assumption: the paper's Table 1 is lost.
"""

import math

import halfcar as hc

mass, a1, a2 = 1500.0, 1.144, 1.456
speed = 28.0 / 3.6
front_mass, rear_mass = hc.corner_masses(mass, a1, a2)
zeta, f1 = 0.5, 1.0
tau = (a1 + a2) / speed
c_zeta = math.pi * (1 + 2 / math.sqrt(1 - zeta ** 2))
w1 = 2 * math.pi * f1
w2 = 1 / (1 / w1 - tau / c_zeta)          # docs/metrics.md §5: equal third-peak times
front = hc.Suspension.from_ride(f1, zeta, front_mass, compression_ratio=0.0)
rear = hc.Suspension.from_ride(w2 / (2 * math.pi), zeta, rear_mass, compression_ratio=0.0)
car = hc.Vehicle(mass, a1, a2, front, rear, dynamic_index=1.0)

res = hc.simulate(car, hc.Step(0.05), speed, 5.0, 1e-3)
t3f, x3f, _ = res.peak("front", 3)
t3r, x3r, _ = res.peak("rear", 3)
print(f"stiffness ratio k2/k1 = {car.stiffness_ratio:.4f}, tau = {tau:.4f} s")
print(f"front third peak: t = {t3f:.12f} s, x = {x3f:.12f} m")
print(f"rear  third peak: t = {t3r:.12f} s, x = {x3r:.12f} m")
print(f"sync error: |x1 - x2|/h = {abs(x3f - x3r) / 0.05:.1e}, "
      f"time = {t3f - t3r:.1e} s")
