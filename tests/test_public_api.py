"""What ``import halfcar`` offers: every advertised name resolves, and every
``hc.X`` / ``halfcar.X`` the README names exists."""

import re
import subprocess
import sys
from pathlib import Path

import halfcar as hc

ROOT = Path(__file__).resolve().parents[1]


def test_every_name_in_all_resolves():
    for name in hc.__all__:
        assert getattr(hc, name) is not None, name
    assert set(hc.__all__) <= set(dir(hc))


def test_the_names_the_readme_uses_exist():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    names = set(re.findall(r"\b(?:hc|halfcar)\.([A-Za-z_][A-Za-z_0-9]*)", text))
    assert {"simulate", "Simulator", "iso8608", "comfort", "frequency"} <= names
    missing = [n for n in sorted(names) if not hasattr(hc, n)]
    assert not missing, missing


def test_an_unknown_name_is_an_attribute_error():
    try:
        hc.no_such_thing
    except AttributeError as err:
        assert "no_such_thing" in str(err)
    else:
        raise AssertionError("no AttributeError")


def test_the_analyses_are_imported_on_first_use_only():
    code = ("import sys, halfcar; "
            "print('halfcar.analysis.sweep' in sys.modules, 'halfcar.io.hdf5' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    assert out.stdout.split() == ["False", "False"]
