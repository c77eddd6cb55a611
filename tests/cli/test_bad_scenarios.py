"""Bad scenarios, table-driven: exit 2 naming the key, nothing written, and
``halfcar check`` refusing the same file with the same key.

Each case edits the shared base scenario (tests/io/test_scenario.py ``BASE``)
in one way; the command is the one that reads the edited part.
"""

import pytest

from halfcar import cli
from halfcar.io.publish import TEMP_PREFIX

from ..io.test_scenario import BASE

SWEEP = '\n[sweep]\nspeed_kmh = { start = 20.0, stop = 60.0, num = 3 }\n' \
        'stiffness_ratio = { start = 0.9, stop = 1.5, num = 3 }\n'
DRIVE = '\n[drive]\ndesign_speed_kmh = 40.0\nbumps = [{ height = 0.05, length = 0.5, ' \
        'speed_kmh = 30.0 }]\n'


def replace(old, new):
    def edit(text):
        assert old in text, old
        return text.replace(old, new, 1)
    return edit


def append(extra):
    return lambda text: text + extra


CSV_BAD_ROW = "0.0,0.0\n1.0,abc\n"

#: (label, edit of BASE, command, words the message must hold, extra files)
CASES = [
    ("escaping name", replace('name = "t"', 'name = "../../escaped"'), "run", ["name", "not a plain name"], {}),
    ("absolute name", replace('name = "t"', 'name = "/tmp/x"'), "run", ["name", "plain name"], {}),
    ("dot-dot name", replace('name = "t"', 'name = ".."'), "run", ["name"], {}),
    ("empty name", replace('name = "t"', 'name = ""'), "run", ["name"], {}),
    ("hidden name", replace('name = "t"', 'name = ".t"'), "run", ["name"], {}),
    ("long name", replace('name = "t"', 'name = "' + "a" * 65 + '"'), "run", ["name", "64"], {}),
    ("name not a string", replace('name = "t"', 'name = 5'), "run", ["name", "must be a string"], {}),
    ("case name a path", append('[[case]]\nname = "/x"\n'), "run", ["case[0].name"], {}),
    ("case name with a slash", append('[[case]]\nname = "a/b"\n'), "run", ["case[0].name"], {}),
    ("case name an integer", append('[[case]]\nname = 5\n'), "run", ["case[0].name", "string", "integer 5"], {}),
    ("case without a name", append('[[case]]\nvehicle.mass = 1400.0\n'), "run", ["case[0].name", "missing"], {}),
    ("duplicate case names", append('[[case]]\nname = "a"\n[[case]]\nname = "a"\n'), "run", ["case[a].name", "duplicate"], {}),
    ("zero-height step", replace("height = 0.05", "height = 0.0"), "run", ["road.height", "no height"], {}),
    ("comfort at 100 Hz", lambda t: t.replace("dt = 0.001", "dt = 0.01") + "[comfort]\nseat_position = 0.9\n", "run", ["run.dt", "200 Hz"], {}),
    ("huge duration", replace("duration = 2.0", "duration = 1e6"), "run", ["run.duration", "too large", "--max-gb"], {}),
    ("infinite steps", replace("duration = 2.0", "duration = 1e308"), "run", ["run.dt", "output steps"], {}),
    ("tiny dt", replace("dt = 0.001", "dt = 1e-300"), "run", ["run.dt", "output steps"], {}),
    ("a1 out of proportion", replace("a1 = 1.144", "a1 = 1e300"), "run", ["vehicle", "a1 = 1e+300 m", "proportion"], {}),
    ("mass too small", replace("mass = 1500.0", "mass = 1e-300"), "run", ["vehicle", "mass = 1e-300 kg"], {}),
    ("a wheel on one axle", replace("[vehicle.rear]", "wheel = { mass = 40.0, tyre_stiffness = 2e5 }\n[vehicle.rear]"), "run", ["vehicle", "Wheel on both"], {}),
    ("dt not dividing", replace("dt = 0.001", "dt = 0.3"), "run", ["run.dt", "does not divide"], {}),
    ("dt above duration", replace("dt = 0.001", "dt = 3.0"), "run", ["run.dt", "<= run.duration"], {}),
    ("negative mass", replace("mass = 1500.0", "mass = -1.0"), "run", ["vehicle.mass", "out of range"], {}),
    ("mass a string", replace("mass = 1500.0", 'mass = "heavy"'), "run", ["vehicle.mass", "must be a number"], {}),
    ("mass infinite", replace("mass = 1500.0", "mass = inf"), "run", ["vehicle.mass", "finite"], {}),
    ("mass nan", replace("mass = 1500.0", "mass = nan"), "run", ["vehicle.mass", "finite"], {}),
    ("misspelt key", replace("damper = { kind", "dampr = { kind"), "run", ["vehicle.front.dampr", "did you mean 'damper'"], {}),
    ("unknown road type", replace('type = "step"', 'type = "stepp"'), "run", ["road.type", "did you mean 'step'"], {}),
    ("profile file missing", replace('type = "step"\nheight = 0.05', 'type = "profile"\nfile = "none.csv"'), "run", ["road.file", "cannot read profile CSV"], {}),
    ("profile row not numbers", replace('type = "step"\nheight = 0.05', 'type = "profile"\nfile = "r.csv"'), "run", ["road.file", "data row 2"], {"r.csv": CSV_BAD_ROW.encode()}),
    ("profile in UTF-16", replace('type = "step"\nheight = 0.05', 'type = "profile"\nfile = "r.csv"'), "run", ["road.file", "UTF-16"], {"r.csv": "0,0\n1,0.05\n".encode("utf-16")}),
    ("stiffness given twice", replace("frequency = 1.0", "frequency = 1.0\nstiffness = 30000.0"), "run", ["vehicle.front", "at most one of stiffness, frequency"], {}),
    ("two speeds", replace("speed_kmh = 28.0", "speed_kmh = 28.0\nspeed = 7.0"), "run", ["run", "speed, speed_kmh"], {}),
    ("chart below its speed", lambda t: t.replace("stiffness_ratio = 1.234", 'stiffness_ratio = "chart"').replace("speed_kmh = 28.0", "speed_kmh = 3.0"), "run", ["vehicle.rear.stiffness_ratio", "no flat ride"], {}),
    ("front by stiffness ratio", replace("frequency = 1.0", "stiffness_ratio = 1.0"), "run", ["vehicle.front.stiffness_ratio", "only the rear"], {}),
    ("bilinear without its ratio", replace('[vehicle.rear]\nstiffness_ratio = 1.234\ndamper = { kind = "ideal", damping_ratio = 0.5 }', '[vehicle.rear]\nstiffness_ratio = 1.234\ndamper = { kind = "bilinear", damping_ratio = 0.5 }'), "run", ["vehicle.rear.damper.compression_ratio", "missing"], {}),
    ("knees not increasing", replace('[vehicle.rear]\nstiffness_ratio = 1.234\ndamper = { kind = "ideal", damping_ratio = 0.5 }', '[vehicle.rear]\nstiffness_ratio = 1.234\ndamper = { kind = "multi-slope", extension_slopes = [3000.0, 2000.0, 1000.0], extension_knees = [0.3, 0.1] , compression_slopes = [1000.0] }'), "run", ["vehicle.rear.damper", "must increase"], {}),
    ("negative damping ratio", replace("kind = \"ideal\", damping_ratio = 0.5 }\n[vehicle.rear]", "kind = \"ideal\", damping_ratio = -0.5 }\n[vehicle.rear]"), "run", ["vehicle.front.damper.damping_ratio", "out of range"], {}),
    ("bump of one segment", replace('type = "step"\nheight = 0.05', 'type = "bump"\nheight = 0.05\nlength = 1.0\nsegments = 1'), "run", ["road.segments", ">= 2"], {}),
    ("ISO class Z", replace('type = "step"\nheight = 0.05', 'type = "iso8608"\nclass = "Z"\nlength = 50.0\nseed = 1'), "run", ["road.class", "allowed A"], {}),
    ("absurdly stiff", replace("frequency = 1.0", "frequency = 1e9"), "run", ["vehicle", "integration steps"], {}),
    ("residual window zero", append("[metrics]\nresidual_window = 0.0\n"), "run", ["metrics.residual_window", "> 0"], {}),
    ("negative peak band", append("[metrics]\npeak_band = -0.1\n"), "run", ["metrics.peak_band", ">= 0"], {}),
    ("seat position a string", append('[comfort]\nseat_position = "front"\n'), "run", ["comfort.seat_position", "number"], {}),
    ("not TOML", append("this is [not toml\n"), "run", ["not valid TOML"], {}),
    ("two pitch parameters", replace("dynamic_index = 1.0", "dynamic_index = 1.0\npitch_radius = 1.2"), "run", ["vehicle", "at most one of dynamic_index"], {}),
    ("tyre of zero stiffness", lambda t: t.replace("[vehicle.rear]", "wheel = { mass = 40.0, tyre_stiffness = 0.0 }\n[vehicle.rear]").replace('stiffness_ratio = 1.234\n', 'stiffness_ratio = 1.234\nwheel = { mass = 45.0, tyre_stiffness = 2e5 }\n'), "run", ["vehicle.front.wheel.tyre_stiffness", "> 0"], {}),
    ("bump stop travel negative", replace("[vehicle.rear]", "bump_stop = { compression_travel = -0.02, stiffness = 1e5 }\n[vehicle.rear]"), "run", ["vehicle.front.bump_stop.compression_travel", "> 0"], {}),
    ("sweep range backwards", append(SWEEP.replace("stop = 60.0", "stop = 10.0")), "sweep", ["sweep.speed_kmh.stop", "start"], {}),
    ("sweep third values and range", append(SWEEP + 'third = { name = "dynamic_index", values = [0.9, 1.1], start = 0.8 }\n'), "sweep", ["sweep.third", "values, start"], {}),
    ("sweep third zeta over 1", append(SWEEP + 'third = { name = "zeta", values = [0.5, 1.2] }\n'), "sweep", ["sweep.third.values", "underdamped"], {}),
    ("sweep third value no car", append(SWEEP + 'third = { name = "dynamic_index", values = [1e308, 1.0] }\n'), "sweep", ["sweep.third.values", "no valid car", "dynamic_index = 1e+308"], {}),
    ("sweep ratio no car", append(SWEEP.replace("stop = 1.5", "stop = 1e308")), "sweep", ["sweep.stiffness_ratio", "no valid car"], {}),
    ("sweep without a table", lambda t: t, "sweep", ["sweep", "missing"], {}),
    ("drive's unused settle", append(DRIVE + "settle = 2.0\n"), "drive", ["drive.settle", "unknown key"], {}),
    ("drive bump too slow", append(DRIVE.replace("speed_kmh = 30.0", "speed_kmh = 2.0")), "drive", ["drive.bumps[0].speed_kmh", "no flat ride"], {}),
    ("drive bump of no height", append(DRIVE.replace("height = 0.05", "height = 0.0")), "drive", ["drive.bumps[0].height", "0 m"], {}),
    ("chart zeta over 1", append("[chart]\nzetas = [0.5, 1.2]\n"), "chart", ["chart.zetas", "< 1"], {}),
    ("chart epsilon over 1", append("[chart]\nepsilons = [0.4, 1.5]\n"), "chart", ["chart.epsilons", "< 1"], {}),
]


def nothing_written(folder):
    left = sorted(p.name for p in folder.rglob("*")
                  if p.name not in ("s.toml", "r.csv") and not p.name.startswith("."))
    temps = [p for p in folder.rglob(TEMP_PREFIX + "*")]
    return not left and not temps, left + [str(t) for t in temps]


@pytest.mark.parametrize("label, edit, command, words, files", CASES, ids=[c[0] for c in CASES])
def test_bad_scenario_is_exit_2_naming_the_key_and_writes_nothing(
        tmp_path, capsys, label, edit, command, words, files, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    scenario = tmp_path / "s.toml"
    scenario.write_text(edit(BASE))
    args = [command, str(scenario)]
    if command != "chart":
        args += ["-o", str(tmp_path / "out" / "t.h5")]
    else:
        args += ["-o", str(tmp_path / "out")]
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    for word in words:
        assert word in err, (label, word, err)
    assert "Traceback" not in err and "internal error" not in err
    ok, left = nothing_written(tmp_path)
    assert ok, left
    # check refuses it too, naming the same key.
    assert cli.main(["check", str(scenario)]) == 2 or command in ("sweep", "drive", "chart") \
        and "missing" in " ".join(words)
    check_err = capsys.readouterr().err
    if command in ("run",) or "missing" not in " ".join(words):
        assert words[0] in check_err, (label, check_err)


def test_table_has_forty_cases():
    assert len(CASES) >= 40
