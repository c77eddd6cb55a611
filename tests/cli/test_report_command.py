"""halfcar report: the paper check written as one set (document and figures,
the document bit for bit the one shipped in docs/: the report has no
timestamps), refused over an existing set without --force. --force over a
set: tests/io/test_report.py. The document's content: tests/io/test_report.py
(through the API, which the command calls)."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def run(*args):
    return subprocess.run([sys.executable, "-m", "halfcar", "report", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT)


@pytest.mark.slow  # the whole paper check, some 8 s
def test_report_writes_the_document_and_its_figures(tmp_path):
    out = tmp_path / "pc"
    first = run("-o", out)
    assert first.returncode == 0, first.stderr
    doc = (out / "paper-check.md").read_text(encoding="utf-8")
    figures = sorted(p.name for p in out.glob("*.png"))
    assert len(figures) == 9 and all(f"]({name})" in doc for name in figures)
    assert first.stdout.splitlines() == [f"wrote {out / name}" for name in figures] + [
        f"wrote {out / 'paper-check.md'}"]
    shipped = (ROOT / "docs" / "paper-check" / "paper-check.md").read_text(encoding="utf-8")
    assert doc == shipped


def test_report_refuses_an_existing_set_without_force(tmp_path):
    out = tmp_path / "pc"
    out.mkdir()
    (out / "paper-check.md").write_text("an earlier set\n", encoding="utf-8")
    again = run("-o", out)
    assert again.returncode == 2 and "exists" in again.stderr and "--force" in again.stderr
    assert "Traceback" not in again.stderr
    assert (out / "paper-check.md").read_text(encoding="utf-8") == "an earlier set\n"
    assert sorted(p.name for p in out.iterdir()) == ["paper-check.md"]
