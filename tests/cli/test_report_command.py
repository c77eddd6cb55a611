"""halfcar report: the paper check written as one set (document and figures),
refused over an existing folder without --force, and the document shipped
in docs/ matches what the command writes today (bit for bit: the report has
no timestamps)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run(*args):
    return subprocess.run([sys.executable, "-m", "halfcar", "report", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT)


def test_report_writes_the_document_and_refuses_to_clobber(tmp_path):
    out = tmp_path / "pc"
    first = run("-o", out)
    assert first.returncode == 0, first.stderr
    doc = (out / "paper-check.md").read_text(encoding="utf-8")
    figures = sorted(p.name for p in out.glob("*.png"))
    assert len(figures) == 9 and all(f"]({name})" in doc for name in figures)
    again = run("-o", out)
    assert again.returncode == 2 and "exists" in again.stderr
    forced = run("-o", out, "--force")
    assert forced.returncode == 0, forced.stderr
    shipped = (ROOT / "docs" / "paper-check" / "paper-check.md").read_text(encoding="utf-8")
    assert (out / "paper-check.md").read_text(encoding="utf-8") == shipped
