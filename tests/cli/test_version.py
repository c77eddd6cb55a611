"""One version everywhere: the command, the installed metadata, the citation
file and the changelog's latest entry (a release that bumps one and not the
others fails here)."""

import importlib.metadata
import re
import subprocess
import sys
from pathlib import Path

import halfcar as hc

ROOT = Path(__file__).resolve().parents[2]


def test_version_is_one_everywhere():
    out = subprocess.run([sys.executable, "-m", "halfcar", "--version"], capture_output=True,
                         text=True, check=True, cwd=ROOT)
    printed = out.stdout.strip()
    assert printed == f"halfcar {hc.__version__}"
    assert importlib.metadata.version("halfcar") == hc.__version__
    citation = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    assert re.search(r"^version: (\S+)$", citation, re.M).group(1) == hc.__version__
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert re.search(r"^## (\S+)", changelog, re.M).group(1) == hc.__version__


def test_the_licence_ships():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License") and "WITHOUT WARRANTY" in text
