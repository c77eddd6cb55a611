"""halfcar.base.validate against hand-worked cases.

The module's contract (its docstring): every check returns the value in its
plain type, and every refusal names the parameter, the value as the user
wrote it, its unit and what is allowed. The cases below are worked by hand:
bounds exactly at and just past their edge, the suggested grid steps of a
``dt`` that does not divide the duration, and the name rule's edge lengths.
"""

import math

import numpy as np
import pytest

from halfcar.base import validate


# --- plain ---------------------------------------------------------------

def test_plain_shows_numbers_as_written():
    assert validate.plain(np.float64(1.5)) == "1.5"
    assert validate.plain(np.int64(3)) == "3"
    assert validate.plain(2.0) == "2.0"
    assert validate.plain("abc") == "'abc'"
    assert validate.plain(None) == "None"


# --- real ----------------------------------------------------------------

def test_real_returns_a_float():
    for v in (3, np.int32(3), np.float32(3.0), 3.0):
        x = validate.real("x", v, "m")
        assert type(x) is float and x == 3.0


@pytest.mark.parametrize("bad, got", [(True, "bool"), ("3", "str"), (None, "NoneType"),
                                      (1 + 2j, "complex")])
def test_real_refuses_what_is_not_a_real_number(bad, got):
    with pytest.raises(ValueError) as e:
        validate.real("Thing.size", bad, "m", gt=0.0)
    msg = str(e.value)
    assert msg.startswith(f"Thing.size = {bad!r}: must be a finite number > 0 (m)")
    assert msg.endswith(f"got a {got}")


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, np.float64("nan")])
def test_real_refuses_what_is_not_finite(bad):
    with pytest.raises(ValueError, match=r"^x = (nan|inf|-inf) kg: must be a finite number \(kg\)$"):
        validate.real("x", bad, "kg")


# Each bound exactly at its edge and one ulp inside or outside.
@pytest.mark.parametrize("bound, edge_ok", [("gt", False), ("ge", True), ("lt", False),
                                            ("le", True)])
def test_each_bound_at_its_edge(bound, edge_ok):
    edge = 2.0
    inside = math.nextafter(edge, math.inf if bound in ("gt", "ge") else -math.inf)
    outside = math.nextafter(edge, -math.inf if bound in ("gt", "ge") else math.inf)
    assert validate.real("x", inside, "m", **{bound: edge}) == inside
    with pytest.raises(ValueError):
        validate.real("x", outside, "m", **{bound: edge})
    if edge_ok:
        assert validate.real("x", edge, "m", **{bound: edge}) == edge
    else:
        with pytest.raises(ValueError):
            validate.real("x", edge, "m", **{bound: edge})


def test_real_without_bounds_takes_any_finite_number():
    for v in (-1e300, -1.0, 0.0, 1e-300, 1e300):
        assert validate.real("x", v, "") == v


def test_real_message_names_value_unit_and_every_bound():
    with pytest.raises(ValueError) as e:
        validate.real("Car.length", 7.5, "m", gt=1.0, ge=1.5, lt=7.0, le=6.5)
    assert str(e.value) == ("Car.length = 7.5 m: must be a finite number > 1 and >= 1.5 "
                            "and < 7 and <= 6.5 (m)")


def test_real_message_of_a_dimensionless_value_has_no_unit():
    with pytest.raises(ValueError) as e:
        validate.real("ratio", -0.25, "", ge=0.0)
    assert str(e.value) == "ratio = -0.25: must be a finite number >= 0"
    with pytest.raises(ValueError) as e:
        validate.real("ratio", math.inf, "", lt=1.0)
    assert str(e.value) == "ratio = inf: must be a finite number < 1"


# --- integer -------------------------------------------------------------

def test_integer_returns_an_int():
    for v in (5, np.int64(5), np.uint8(5)):
        n = validate.integer("n", v, ge=5)
        assert type(n) is int and n == 5
    assert validate.integer("n", -7) == -7


@pytest.mark.parametrize("bad", [True, 2.0, "2", None, np.float64(2.0)])
def test_integer_refuses_non_integers(bad):
    with pytest.raises(ValueError) as e:
        validate.integer("Bump.segments", bad, ge=2)
    assert str(e.value) == f"Bump.segments = {validate.plain(bad)}: must be an integer >= 2"
    with pytest.raises(ValueError) as e:
        validate.integer("n", bad)
    assert str(e.value) == f"n = {validate.plain(bad)}: must be an integer"


def test_integer_lower_bound_is_inclusive():
    assert validate.integer("n", 2, ge=2) == 2
    with pytest.raises(ValueError) as e:
        validate.integer("n", 1, ge=2)
    assert str(e.value) == "n = 1: must be an integer >= 2"


# --- instance ------------------------------------------------------------

def test_instance_returns_the_value_and_names_the_classes():
    v = [1]
    assert validate.instance("x", v, list) is v
    assert validate.instance("x", 3, (str, int)) == 3
    with pytest.raises(ValueError) as e:
        validate.instance("Car.front", 3.0, int)
    assert str(e.value) == "Car.front = 3.0: must be a int"
    with pytest.raises(ValueError) as e:
        validate.instance("Car.front", 3.0, (int, str))
    assert str(e.value) == "Car.front = 3.0: must be a int or str"


# --- real_array ----------------------------------------------------------

def test_real_array_is_a_read_only_float_copy():
    src = [1, 2, 3]
    arr = validate.real_array("d", src, "m")
    assert arr.dtype == np.float64 and arr.tolist() == [1.0, 2.0, 3.0]
    assert not arr.flags.writeable
    given = np.array([1.0, 2.0])
    arr = validate.real_array("d", given, "m")
    given[0] = 9.0
    assert arr[0] == 1.0
    assert validate.real_array("d", [], "m").shape == (0,)


def test_real_array_refusals_name_the_parameter():
    with pytest.raises(ValueError) as e:
        validate.real_array("Profile.height", ["a", "b"], "m")
    assert str(e.value) == "Profile.height: must be a 1-D array of numbers (m)"
    with pytest.raises(ValueError) as e:
        validate.real_array("Profile.height", [[1.0, 2.0]], "m")
    assert str(e.value) == "Profile.height: must be a 1-D array (m), got shape (1, 2)"
    with pytest.raises(ValueError) as e:
        validate.real_array("Profile.height", 1.0, "m")
    assert "got shape ()" in str(e.value)
    with pytest.raises(ValueError) as e:
        validate.real_array("Profile.height", [0.0, 1.0, math.inf, math.nan], "m")
    assert str(e.value) == "Profile.height[2] = inf m: must be finite"


# --- grid_steps ----------------------------------------------------------

@pytest.mark.parametrize("duration, dt, steps", [(1.0, 0.1, 10), (2.0, 0.001, 2000),
                                                 (1.0, 1.0, 1), (3.0, 1.5, 2),
                                                 (0.3, 0.1, 3)])
def test_grid_steps_of_dividing_steps(duration, dt, steps):
    n = validate.grid_steps(duration, dt)
    assert type(n) is int and n == steps


def test_grid_steps_tolerance_is_1e9_relative():
    # 1e-9 of the ratio is round-off; more is a dt that does not divide.
    assert validate.grid_steps(1.0, 1.0 / (1000 * (1 + 4e-10))) == 1000
    assert validate.grid_steps(1.0, 1.0 / (1000 * (1 - 4e-10))) == 1000
    for rel in (3e-9, -3e-9):
        with pytest.raises(ValueError, match="does not divide"):
            validate.grid_steps(1.0, 1.0 / (1000 * (1 + rel)))


def test_grid_steps_suggests_the_nearest_dividing_steps():
    # 1 / 0.3 = 3.33 steps: 4 steps of 0.25 s or 3 of 1/3 s.
    with pytest.raises(ValueError) as e:
        validate.grid_steps(1.0, 0.3, where="run.")
    msg = str(e.value)
    assert msg.startswith("run.dt = 0.3 s does not divide run.duration = 1.0 s (3.33333 steps)")
    assert msg.endswith("e.g. 0.25 s (4 steps) or 0.333333333333 s (3 steps)")


def test_grid_steps_refuses_a_dt_longer_than_the_run():
    # 0.25 steps: at least one step, so both suggestions are the whole run.
    with pytest.raises(ValueError) as e:
        validate.grid_steps(1.0, 4.0)
    assert str(e.value).endswith("e.g. 1 s (1 steps) or 1 s (1 steps)")
    # 0.6 steps rounds to 1 but is not 1 step.
    with pytest.raises(ValueError, match="does not divide"):
        validate.grid_steps(0.6, 1.0)


def test_grid_steps_refuses_more_than_1e12_steps():
    assert validate.grid_steps(1e12, 1.0) == 10 ** 12
    for duration in (1e12 + 1.0, 1e13, math.inf):
        with pytest.raises(ValueError) as e:
            validate.grid_steps(duration, 1.0, where="a.")
        msg = str(e.value)
        assert msg.startswith(f"a.duration = {duration!r} s / a.dt = 1.0 s is ")
        assert "more than 1e+12, which no run could hold" in msg


# --- name ----------------------------------------------------------------

@pytest.mark.parametrize("good", ["a", "Z", "0", "_", "sedan-1.0_run", "ABC.def-9",
                                  "a" * 64, "x-", "x."])
def test_names_allowed(good):
    assert validate.name("name", good) is good


@pytest.mark.parametrize("bad", ["", ".hidden", "-flag", "a" * 65, "a/b", "a b", "a\\b",
                                 "..", "é", "a\n"])
def test_names_refused(bad):
    with pytest.raises(ValueError) as e:
        validate.name("scenario.name", bad, "a file name")
    assert str(e.value) == (f"scenario.name = {bad!r}: not a plain name (a file name): "
                            f"allowed {validate.NAME_RULE}")


def test_name_refuses_a_non_string():
    with pytest.raises(ValueError) as e:
        validate.name("scenario.name", 12)
    assert str(e.value) == "scenario.name = 12: must be a string (a name), got a int"


@pytest.mark.parametrize("duration, dt", [(1.0, 0.0), (1.0, -0.1), (0.0, 0.1), (1.0, math.nan)])
def test_grid_steps_refuses_a_step_or_duration_not_above_zero(duration, dt):
    with pytest.raises(ValueError, match="both must be numbers > 0"):
        validate.grid_steps(duration, dt)
