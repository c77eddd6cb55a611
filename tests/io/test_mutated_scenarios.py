"""Mutated shipped scenarios never crash halfcar (hypothesis).

Each example takes a shipped scenario, mutates it once (a key dropped or
renamed, a value of another type, an extreme or non-finite number, an odd
name, another encoding), and runs ``halfcar check`` and the command the
scenario is for. Property: every exit is 0 or 2, never 1 or a traceback;
after an exit 2 nothing is written.
"""

import json
import math
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from halfcar import cli
from halfcar.io.publish import TEMP_PREFIX

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))
#: The command each shipped scenario is for (besides check).
COMMAND = {"chart-check": "sweep", "chart-dynamic-index": "sweep", "smart-drive": "drive",
           "paper-charts": "chart"}


def to_toml(data):
    """A small TOML writer for what scenarios hold (tables, arrays of tables,
    inline tables, numbers, strings, booleans, arrays)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            if math.isnan(v):
                return "nan"
            if math.isinf(v):
                return "inf" if v > 0 else "-inf"
            return repr(v)
        if isinstance(v, int):
            return str(v)
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{json.dumps(k)} = {value(x)}" for k, x in v.items()) + " }"
        raise TypeError(type(v))

    lines, tables, arrays = [], [], []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            arrays.append((k, v))
        else:
            lines.append(f"{json.dumps(k)} = {value(v)}")
    for k, v in tables:
        lines.append(f"[{json.dumps(k)}]")
        lines += [f"{json.dumps(a)} = {value(b)}" for a, b in v.items()]
    for k, items in arrays:
        for item in items:
            lines.append(f"[[{json.dumps(k)}]]")
            lines += [f"{json.dumps(a)} = {value(b)}" for a, b in item.items()]
    return "\n".join(lines) + "\n"


def paths(data, prefix=()):
    """Every (path, value) of the nested structure."""
    for k, v in (data.items() if isinstance(data, dict) else enumerate(data)):
        yield prefix + (k,), v
        if isinstance(v, (dict, list)):
            yield from paths(v, prefix + (k,))


def at(data, path):
    for k in path[:-1]:
        data = data[k]
    return data


NUMBERS = [0.0, -1.0, 1e308, -1e308, 1e-308, math.inf, -math.inf, math.nan, 1e20, 3, -7]
NAMES = ["../x", "", "a/b", "ü", "x" * 100, ".h", "/abs", "a b", 5]
OTHERS = ["text", 1.5, True, [1.0], {"a": 1.0}, []]


@st.composite
def mutated(draw):
    source = draw(st.sampled_from(SCENARIOS))
    text = source.read_text()
    kind = draw(st.sampled_from(["drop", "rename", "type", "number", "name", "encoding"]))
    data = tomllib.loads(text)
    everything = list(paths(data))
    path, old = draw(st.sampled_from(everything))
    parent = at(data, path)
    key = path[-1]
    if kind == "drop" and isinstance(parent, dict):
        del parent[key]
    elif kind == "rename" and isinstance(parent, dict):
        parent[str(key) + draw(st.sampled_from(["x", "_", "s"]))] = parent.pop(key)
    elif kind == "type":
        parent[key] = draw(st.sampled_from(OTHERS))
    elif kind == "number":
        numeric = [(p, v) for p, v in everything if isinstance(v, (int, float))
                   and not isinstance(v, bool)]
        if numeric:
            path, _ = draw(st.sampled_from(numeric))
            at(data, path)[path[-1]] = draw(st.sampled_from(NUMBERS))
    elif kind == "name":
        names = [p for p, v in everything if p[-1] == "name"] or [("name",)]
        target = draw(st.sampled_from(names))
        at(data, target)[target[-1]] = draw(st.sampled_from(NAMES))
    body = to_toml(data)
    if kind == "encoding":
        encoded = draw(st.sampled_from([
            body.encode("utf-16"), body.encode("utf-8-sig"),
            (body + "# nämé\n").encode("latin-1"), b"\x00" + body.encode(), body.encode()]))
    else:
        encoded = body.encode()
    return source, kind, encoded


def written(folder):
    return [p for p in folder.rglob("*") if p.name not in ("s.toml", "pothole.csv")]


@pytest.mark.slow
@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(case=mutated())
def test_mutated_scenarios_exit_0_or_2_and_write_nothing_on_2(tmp_path_factory, case):
    source, kind, encoded = case
    folder = tmp_path_factory.mktemp("m")
    (folder / "pothole.csv").write_bytes((ROOT / "scenarios" / "pothole.csv").read_bytes())
    path = folder / "s.toml"
    path.write_bytes(encoded)
    command = COMMAND.get(source.stem, "run")
    for args in (["check", str(path)],
                 [command, str(path), "-o", str(folder / ("out" if command == "chart"
                                                          else "out/r.h5"))]):
        import contextlib
        import io

        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = cli.main(args)
        message = err.getvalue()
        assert code in (0, 2), (source.name, kind, args[0], message)
        assert "Traceback" not in message and "internal error" not in message, message
        if code == 2:
            assert not written(folder), (source.name, kind, written(folder))
            assert not list(folder.rglob(TEMP_PREFIX + "*"))
        if args[0] == "check" and code == 2:
            break  # the command refuses it too (tests/cli/test_bad_scenarios.py)
