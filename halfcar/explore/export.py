"""The explorer's design as a scenario file that ``halfcar run`` reproduces
to the last digit.

The file gives what the explorer built, not what it was built from: each
spring as its stiffness (N/m) and each damper as its two coefficients
(N s/m), every float written with ``repr`` (the shortest text that reads
back as the same double). Reading it (:func:`halfcar.io.scenario.load_scenario`)
therefore builds a car equal, field for field, to the explorer's, on the
same road at the same speed: every result and metric is bit-identical. The
quantities the controls show (frequencies, damping ratios, the ratio k2/k1)
are written as comments.
"""

from halfcar._version import __version__
from halfcar.explore.state import Design


def _f(value):
    """A float as TOML: ``repr`` (always with a ``.`` or an exponent)."""
    return repr(float(value))


def _wheel(design):
    return (f"wheel = {{ mass = {_f(design.wheel_mass)}, tyre_stiffness = "
            f"{_f(design.tyre_stiffness)}, tyre_damping = {_f(design.tyre_damping)} }}\n")


def _axle(name, suspension, design, note):
    damper = suspension.damper
    text = (f"[vehicle.{name}]\n"
            f"stiffness = {_f(suspension.stiffness)}   # N/m; {note}\n"
            f"damper = {{ extension = {_f(damper.extension)}, compression = "
            f"{_f(damper.compression)} }}   # N s/m\n")
    return text + (_wheel(design) if design.wheels else "")


def _road(design):
    lines = [f'type = "{design.road_kind}"', f"height = {_f(design.road_height)}   # m"]
    if design.road_kind != "step":
        lines.append(f"length = {_f(design.road_length)}   # m")
    lines.append(f"at = {_f(design.road_at)}   # m")
    if design.road_kind == "bump":
        lines.append(f"segments = {int(design.bump_segments)}")
    return "\n".join(lines) + "\n"


def scenario_toml(design: Design, model=None) -> str:
    """The scenario file (TOML text) of a design.

    Parameters
    ----------
    design : Design
        Checked first (:meth:`Design.check`), unless ``model`` is given.
    model : halfcar.explore.state.Model, optional
        ``design.check()``, when the caller has it already.

    Returns
    -------
    str
        A scenario with one case named ``design``; ``halfcar run`` on it
        gives the explorer's results and metrics to the last digit.

    Raises
    ------
    DesignError
        The design has a bad value (nothing is exported).
    """
    v = (design.check() if model is None else model).vehicle
    dampers = f"{design.damper_kind} dampers" + (
        f" (compression/extension {design.compression_ratio:.6g})"
        if design.damper_kind == "bilinear" else "")
    return (
        f"# Exported by halfcar explore (halfcar {__version__}): one design, exact.\n"
        "# Springs and dampers are given as their coefficients, every number as\n"
        "# Python's repr, so that `halfcar run` reproduces the explorer's results\n"
        "# and metrics to the last digit.\n"
        f'name = "{design.name}"\n'
        f'description = "halfcar explore design: {design.speed_kmh:.6g} km/h, k2/k1 = '
        f'{design.stiffness_ratio:.6g}, f1 = {design.front_frequency:.6g} Hz, {dampers}, '
        f'DI = {design.dynamic_index:.6g}{", wheels" if design.wheels else ""}, '
        f'{design.road_kind} road"\n\n'
        "[vehicle]\n"
        f"mass = {_f(design.mass)}   # kg\n"
        f"a1 = {_f(design.a1)}   # m\n"
        f"a2 = {_f(design.a2)}   # m\n"
        f"dynamic_index = {_f(design.dynamic_index)}\n\n"
        + _axle("front", v.front, design,
                f"f1 = {design.front_frequency:.6g} Hz; zeta1 = {design.front_damping_ratio:.6g} "
                f"({design.damper_kind})")
        + "\n"
        + _axle("rear", v.rear, design,
                f"k2/k1 = {design.stiffness_ratio:.6g}; zeta2 = {design.rear_damping_ratio:.6g} "
                f"({design.damper_kind})")
        + "\n[road]\n" + _road(design)
        + "\n[run]\n"
        f"speed_kmh = {_f(design.speed_kmh)}\n"
        f"duration = {_f(design.duration)}   # s\n"
        f"dt = {_f(design.dt)}   # s\n"
        "\n[metrics]\n"
        f"residual_window = {_f(design.residual_window)}   # s\n"
        f"event_window = {_f(design.event_window)}   # s\n"
        f"peak_band = {_f(design.peak_band)}\n"
        '\n[[case]]\nname = "design"\n')
