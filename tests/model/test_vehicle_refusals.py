"""Every refusal of a Vehicle and of corner_masses, at and just past each
limit, with the message naming what is wrong (found by mutation testing:
no test reached these paths; docs/testing.md).

Expected values are hand-worked: corner masses m a2 / l and m a1 / l, the
dynamic index r^2 / (a1 a2) and I / (m a1 a2), the static tyre deflection
g (m_corner + mu) / kt.
"""

import math

import pytest

import halfcar as hc

G = 9.80665


def susp(k=3e4, wheel=None):
    return hc.Suspension(k, hc.Damper(2000.0, 700.0), wheel=wheel)


def car(**kw):
    args = dict(mass=1500.0, a1=1.2, a2=1.4, front=susp(), rear=susp(), dynamic_index=1.0)
    args.update(kw)
    return hc.Vehicle(**args)


# ---- corner_masses ----

def test_corner_masses_by_hand():
    assert hc.corner_masses(1300.0, 1.0, 1.6) == (1300.0 * 1.6 / 2.6, 1300.0 * 1.0 / 2.6)
    assert hc.corner_masses(2.0, 3.0, 1.0) == (0.5, 1.5)


@pytest.mark.parametrize("name, unit", [("mass", "kg"), ("a1", "m"), ("a2", "m")])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_corner_masses_refuse_each_input(name, unit, bad):
    args = dict(mass=1500.0, a1=1.2, a2=1.4)
    args[name] = bad
    with pytest.raises(ValueError) as err:
        hc.corner_masses(**args)
    assert str(err.value).startswith(f"{name} = ") and unit in str(err.value)


def test_corner_masses_proportion_limits():
    hc.corner_masses(1.0, 1e12, 1.0)        # the limits themselves are allowed
    hc.corner_masses(1.0, 1.0, 1e12)
    for a1, a2 in ((1.01e12, 1.0), (1.0, 1.01e12)):
        with pytest.raises(ValueError) as err:
            hc.corner_masses(1.0, a1, a2)
        text = str(err.value)
        assert text.startswith(f"a1 = ") and "out of proportion" in text
        assert "allowed a1 / a2 between 1e-12 and 1e12" in text


def test_corner_masses_that_leave_float64():
    with pytest.raises(ValueError, match="the corner masses leave float64") as err:
        hc.corner_masses(1e-290, 1.0, 1e11)  # the rear share is 1e-301 kg
    assert str(err.value).startswith("mass = 1e-290 kg, a1 = 1.0 m, a2 = 100000000000.0 m")
    hc.corner_masses(1e-280, 1.0, 1e11)      # 1e-291 kg is still a number


# ---- the constructor ----

@pytest.mark.parametrize("name, unit", [("mass", "kg"), ("a1", "m"), ("a2", "m")])
def test_each_number_is_named_with_its_unit(name, unit):
    with pytest.raises(ValueError) as err:
        car(**{name: -2.0})
    assert str(err.value).startswith(f"Vehicle.{name} = -2") and unit in str(err.value)


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_a_suspension_must_be_a_suspension(axle):
    with pytest.raises(ValueError, match=rf"^Vehicle\.{axle} = 3: must be a Suspension$"):
        car(**{axle: 3})


def test_exactly_one_pitch_parameter():
    base = dict(mass=1500.0, a1=1.2, a2=1.4, front=susp(), rear=susp())
    with pytest.raises(ValueError) as err:
        hc.Vehicle(**base)
    assert str(err.value) == ("Vehicle: give exactly one of pitch_radius (m), pitch_inertia "
                              "(kg m^2), dynamic_index (-); got 0")
    with pytest.raises(ValueError) as err:
        hc.Vehicle(**base, pitch_radius=1.3, dynamic_index=1.0)
    assert str(err.value).endswith("; got 2 (pitch_radius, dynamic_index)")
    with pytest.raises(ValueError) as err:
        hc.Vehicle(**base, pitch_radius=1.3, pitch_inertia=2000.0, dynamic_index=1.0)
    assert str(err.value).endswith("; got 3 (pitch_radius, pitch_inertia, dynamic_index)")


def test_each_pitch_parameter_gives_its_dynamic_index():
    assert car(dynamic_index=None, pitch_radius=1.3).dynamic_index == 1.3 * 1.3 / (1.2 * 1.4)
    assert car(dynamic_index=None, pitch_inertia=2500.0).dynamic_index == \
        2500.0 / (1500.0 * 1.2 * 1.4)
    assert car(dynamic_index=0.8).dynamic_index == 0.8
    for name, unit in (("pitch_radius", "m"), ("pitch_inertia", "kg m^2"),
                       ("dynamic_index", "")):
        with pytest.raises(ValueError) as err:
            car(**{"dynamic_index": None, name: 0.0})
        assert str(err.value).startswith(f"Vehicle.{name} = 0") and unit in str(err.value)


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_wheels_on_both_axles_or_neither(axle):
    wheeled = {axle: susp(wheel=hc.Wheel(40.0, 2e5))}
    with pytest.raises(ValueError) as err:
        car(**wheeled)
    assert str(err.value) == ("Vehicle: give a Wheel on both suspensions (the 4-DOF car) or "
                              f"on neither (the 2-DOF car); got one on the {axle} only")


# ---- proportions ----

def test_a_mass_matrix_out_of_proportion_is_refused_naming_the_inputs():
    car(dynamic_index=1e-9)  # unusual but sound
    with pytest.raises(ValueError) as err:
        car(dynamic_index=1e-14)
    text = str(err.value)
    assert text.startswith("Vehicle: mass = 1500.0 kg, a1 = 1.2 m, a2 = 1.4 m, dynamic index = 1e-14")
    assert "not finite and positive definite in float64" in text
    assert "within 1e12 of one another" in text


def test_wheel_masses_out_of_proportion():
    heavy = dict(front=susp(wheel=hc.Wheel(1e-12, 2e9)), rear=susp(wheel=hc.Wheel(40.0, 2e9)))
    with pytest.raises(ValueError) as err:
        car(**heavy)
    assert str(err.value) == ("Vehicle: wheel masses 1e-12 and 40.0 kg against a body of "
                              "1500.0 kg: out of proportion (allowed within 1e12)")


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_the_static_tyre_deflection_limit(axle):
    mf, mr = hc.corner_masses(1500.0, 1.2, 1.4)
    corner = mf if axle == "front" else mr
    at_limit = G * (corner + 40.0) / 1.0    # kt that compresses exactly 1 m
    ok = {"front": susp(wheel=hc.Wheel(40.0, 2e5)), "rear": susp(wheel=hc.Wheel(40.0, 2e5))}
    car(**dict(ok, **{axle: susp(wheel=hc.Wheel(40.0, at_limit * (1 + 1e-12)))}))
    soft = 0.5 * at_limit
    with pytest.raises(ValueError) as err:
        car(**dict(ok, **{axle: susp(wheel=hc.Wheel(40.0, soft))}))
    text = str(err.value)
    assert text.startswith(f"Vehicle: the {axle} tyre (") and "is compressed 2 m" in text
    assert "allowed up to 1 m" in text


# ---- replace ----

def test_replace_keeps_or_swaps_the_pitch_parameter():
    v = car(dynamic_index=1.2)
    longer = v.replace(a1=1.5)
    assert longer.dynamic_index == 1.2 and longer.a1 == 1.5   # DI kept, r changes
    by_radius = v.replace(pitch_radius=1.0)
    assert by_radius.dynamic_index == 1.0 / (1.2 * 1.4)
    by_inertia = v.replace(pitch_inertia=3000.0)
    assert by_inertia.dynamic_index == 3000.0 / (1500.0 * 1.2 * 1.4)
    with pytest.raises(ValueError, match="got 2"):
        v.replace(pitch_radius=1.0, dynamic_index=1.0)
