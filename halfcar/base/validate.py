"""Checks of user input, with messages that name the parameter, its value,
its unit and what is allowed. Every public constructor goes through these."""

import math
import numbers
import re

import numpy as np


def plain(value):
    """A value as a user wrote it: numbers plainly (``1.0``, not
    ``np.float64(1.0)``), anything else by its repr."""
    if isinstance(value, np.generic):
        value = value.item()
    return repr(value)


def _show(value, unit):
    return f"{plain(value)} {unit}".rstrip()


def real(name, value, unit, *, gt=None, ge=None, lt=None, le=None):
    """Return ``value`` as a float after checking it is finite and in range.

    Parameters
    ----------
    name : str
        The parameter as the user wrote it (``"Vehicle.mass"``).
    value : object
        What the user passed.
    unit : str
        Its unit, for the message (``"kg"``; ``""`` if dimensionless).
    gt, ge, lt, le : float, optional
        Bounds: greater than, at least, less than, at most.

    Raises
    ------
    ValueError
        Naming the parameter, the value and unit, and the allowed range.
    """
    bounds = []
    if gt is not None:
        bounds.append(f"> {gt:g}")
    if ge is not None:
        bounds.append(f">= {ge:g}")
    if lt is not None:
        bounds.append(f"< {lt:g}")
    if le is not None:
        bounds.append(f"<= {le:g}")
    allowed = "a finite number" + (" " + " and ".join(bounds) if bounds else "")
    if unit:
        allowed += f" ({unit})"
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(
            f"{name} = {plain(value)}: must be {allowed}, got a {type(value).__name__}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} = {_show(x, unit)}: must be {allowed}")
    ok = ((gt is None or x > gt) and (ge is None or x >= ge)
          and (lt is None or x < lt) and (le is None or x <= le))
    if not ok:
        raise ValueError(f"{name} = {_show(x, unit)}: must be {allowed}")
    return x


def integer(name, value, *, ge=None):
    """Return ``value`` as an int after checking its type and lower bound."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} = {plain(value)}: must be an integer"
                         + (f" >= {ge}" if ge is not None else ""))
    if ge is not None and value < ge:
        raise ValueError(f"{name} = {plain(value)}: must be an integer >= {ge}")
    return int(value)


def instance(name, value, kind):
    """Check that ``value`` is a ``kind`` (a class or tuple of classes)."""
    if not isinstance(value, kind):
        names = (" or ".join(k.__name__ for k in kind) if isinstance(kind, tuple)
                 else kind.__name__)
        raise ValueError(f"{name} = {value!r}: must be a {names}")
    return value


def real_array(name, value, unit):
    """A 1-D float array with only finite entries (read-only copy)."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a 1-D array of numbers ({unit})") from None
    if arr.ndim != 1:
        raise ValueError(f"{name}: must be a 1-D array ({unit}), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}[{i}] = {plain(arr[i])} {unit}: must be finite")
    arr.setflags(write=False)
    return arr


#: Most output steps of one run (far above any memory; guards the arithmetic).
MAX_STEPS = 1e12


def grid_steps(duration, dt, where=""):
    """The number of output steps ``duration / dt`` (s / s), refusing a
    ``dt`` that does not divide ``duration``: the output grid must end at
    the run's end. ``where`` prefixes the parameter names in the message.

    Raises
    ------
    ValueError
        Naming both, with the nearest steps that do divide the duration.
    """
    if not (dt > 0.0 and duration > 0.0):
        raise ValueError(f"{where}duration = {plain(duration)} s, {where}dt = {plain(dt)} s: "
                         "both must be numbers > 0 (s)")
    ratio = duration / dt
    if not ratio <= MAX_STEPS:
        raise ValueError(
            f"{where}duration = {plain(duration)} s / {where}dt = {plain(dt)} s is "
            f"{ratio:.3g} output steps: more than {MAX_STEPS:.0e}, which no run could hold; "
            "use a larger dt or a shorter duration")
    steps = round(ratio)
    if steps < 1 or abs(ratio - steps) > 1e-9 * ratio:
        below, above = max(math.floor(ratio), 1), math.ceil(ratio)
        raise ValueError(
            f"{where}dt = {plain(dt)} s does not divide {where}duration = {plain(duration)} s "
            f"({ratio:.6g} steps): the output grid must end at the run's end; use "
            f"dt = duration / N, e.g. {duration / above:.12g} s ({above} steps) or "
            f"{duration / below:.12g} s ({below} steps)")
    return steps


#: What a name may be: it becomes a file, a folder or an HDF5 group name.
NAME_RULE = ("letters, digits, '-', '_' and '.', 1 to 64 of them, not starting with "
             "'.' or '-'")
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}")


def name(key, value, what="a name"):
    """A plain name (:data:`NAME_RULE`), never a path: returned as given.

    Raises
    ------
    ValueError
        Naming ``key`` and the rule.
    """
    if not isinstance(value, str):
        raise ValueError(f"{key} = {plain(value)}: must be a string ({what}), got a "
                         f"{type(value).__name__}")
    if not _NAME.fullmatch(value):
        raise ValueError(f"{key} = {value!r}: not a plain name ({what}): allowed {NAME_RULE}")
    return value
