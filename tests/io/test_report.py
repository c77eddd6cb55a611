"""The paper-check report: one section per claim and open question, each with
a paragraph, a table, a figure that exists and commands that reproduce it;
the scenario files it names exist and hold the report's cars."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

import halfcar as hc
from halfcar.analysis import paper_check as pc
from halfcar.io import report
from halfcar.io.scenario import chart_spec, drive_spec, load_scenario, sweep_spec

ROOT = Path(__file__).resolve().parents[2]
# One worker takes the module: the report is written once (the fixture), not
# once per worker (pyproject: --dist loadgroup).
pytestmark = pytest.mark.xdist_group("paper-check")

HEADINGS = [
    "Claim 1", "Claim 2", "Claim 3", "Claim 4", "Claim 5",
    "Open question (a)", "Open question (b)", "Open question (c)", "Open question (d)",
]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report") / "out"   # created by write_report
    lines = []
    path = report.write_report(folder, progress=lines.append)
    return path, path.read_text(encoding="utf-8"), lines


def sections(text):
    """``{heading: body}`` of the ``## `` sections, in order."""
    parts = re.split(r"^## ", text, flags=re.M)[1:]
    return {p.split("\n", 1)[0]: p.split("\n", 1)[1] for p in parts}


def test_document_and_progress(written):
    path, text, lines = written
    assert path.name == "paper-check.md" and path.is_file()
    assert text.startswith("# The paper check\n")
    assert f"halfcar {hc.__version__}" in text
    assert len(lines) == len(report.SECTIONS)
    assert all(line.startswith("paper check ") for line in lines)


def test_one_section_per_claim_and_open_question(written):
    found = list(sections(written[1]))
    assert len(found) == len(HEADINGS)
    for heading, expect in zip(found, HEADINGS):
        assert heading.startswith(expect + ":"), (heading, expect)


def test_every_figure_exists(written):
    path, text, _ = written
    referenced = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(referenced) == len(HEADINGS)
    for name in referenced:
        figure = path.parent / name
        assert figure.is_file(), name
        assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in path.parent.glob("*.png")) == sorted(referenced)
    assert not list(path.parent.glob(".*"))   # no temporaries left


def test_each_section_has_a_paragraph_a_table_a_figure_and_commands(written):
    for heading, body in sections(written[1]).items():
        assert "**Result.**" in body, heading
        assert re.search(r"^\| .+ \|$\n^\|( -+:? \|)+$", body, flags=re.M), heading
        assert re.search(r"!\[[^\]]+\]\([\w.-]+\.png\)", body), heading
        block = re.search(r"Reproduce:\n\n```bash\n(.+?)\n```", body, flags=re.S)
        assert block, heading
        commands = block.group(1).splitlines()
        assert any(c.startswith("halfcar ") for c in commands), heading
        assert any(c.startswith('python -c "') for c in commands), heading


def test_the_commands_name_real_scenarios_and_functions(written):
    text = written[1]
    for command, file in re.findall(r"^halfcar (run|sweep|drive|chart) (\S+)", text, re.M):
        scenario = load_scenario(ROOT / file)
        needs = {"sweep": sweep_spec, "drive": drive_spec, "chart": chart_spec}
        if command in needs:
            needs[command](scenario)
    for name in re.findall(r"print\(pc\.(\w+)\(\)\.summary\(\)\)", text):
        assert callable(getattr(pc, name))


def test_the_summary_links_every_section(written):
    text = written[1]
    anchors = re.findall(r"\]\(#([^)]+)\)", text)
    assert len(anchors) == len(HEADINGS)
    for heading, anchor in zip(sections(text), anchors):
        slug = re.sub(r"[^\w\- ]", "", heading.lower()).replace(" ", "-")
        assert anchor == slug


def test_no_timestamp_or_path(written):
    path, text, _ = written
    assert not re.search(r"\d{4}-\d{2}-\d{2}|\d{2}:\d{2}:\d{2}", text)
    assert str(path.parent) not in text and "/tmp" not in text


def test_a_reproduce_command_prints_the_headline_numbers():
    command = 'python -c "from halfcar.analysis import paper_check as pc; ' \
              'print(pc.chart_flat_ride(speeds_kmh=(28.0,)).summary())"'
    code = command.split('"', 1)[1].rsplit('"', 1)[0]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT).stdout
    summary = ast.literal_eval(out.strip())
    assert summary["max_sync_height_error"] < 1e-12


def test_the_scenarios_hold_the_report_cars():
    """The paper-*.toml files (and the shipped ones the report names) build
    exactly the cars the report computes with."""
    ref = pc.reference_sedan()

    def chart(case):
        return float(pc.chart_ratio(ref, case.speed))

    def cases(name):
        return {c.name: c for c in load_scenario(ROOT / "scenarios" / f"{name}.toml").cases}

    c = cases("paper-linear-dampers")
    k28 = chart(c["ideal-chart"])
    assert c["ideal-chart"].vehicle == pc.reference_sedan(k28)
    assert c["linear-chart"].vehicle == pc.reference_sedan(k28, "linear")
    k_lin = float(pc.linear_chart_ratio(ref.wheelbase / c["linear-own-k"].speed, ref.epsilon,
                                        ref.front_damping_ratio, ref.front_frequency))
    assert c["linear-own-k"].vehicle == pc.reference_sedan(k_lin, "linear")
    for case in cases("paper-chart-speeds").values():
        assert case.vehicle == pc.reference_sedan(chart(case))
    speeds = [case.speed * 3.6 for case in cases("paper-chart-speeds").values()]
    assert speeds == pytest.approx(list(pc.SPEEDS_KMH))
    for case in cases("paper-passive-speeds").values():
        assert case.vehicle == pc.reference_sedan(k28)
    c = cases("paper-wheels")
    assert c["2-dof"].vehicle == pc.reference_sedan(k28)
    assert c["4-dof"].vehicle == pc.reference_sedan(k28, wheels=True)
    c = cases("paper-comfort-bump")
    for name, damper, wheels in (("ideal-2dof", "ideal", False), ("linear-2dof", "linear", False),
                                 ("ideal-4dof", "ideal", True), ("linear-4dof", "linear", True)):
        assert c[name].vehicle == pc.reference_sedan(k28, damper, wheels=wheels)
        assert c[name].road == hc.Bump(0.07, 0.9, at=1.0)
        assert c[name].seat_position == pc.COMFORT_SEAT
    c = cases("random-road")
    assert c["ideal"].vehicle == pc.reference_sedan(0.9098, wheels=True)
    assert c["linear"].vehicle == pc.reference_sedan(0.9098, "linear", wheels=True)
    assert cases("sedan-step")["chart"].vehicle == pc.reference_sedan(k28)
    drive = drive_spec(load_scenario(ROOT / "scenarios" / "smart-drive.toml"))
    assert drive.design_speed * 3.6 == pytest.approx(pc.DRIVE_DESIGN_KMH)
    flat = [x for h, length, v in drive.bumps for x in (h, length, v * 3.6)]
    assert flat == pytest.approx([x for bump in pc.DRIVE_BUMPS_KMH for x in bump])


def test_document_is_built_from_its_sections_alone():
    fig = report._figure(1)[0]
    s = report.Section("Claim 9: a test", "It holds.", "**Result.** Yes.", "x.png", fig)
    text = report.document([s])
    assert text == report.document([s])
    assert "## Claim 9: a test\n\n**Result.** Yes." in text
    assert "[Claim 9: a test](#claim-9-a-test) | It holds. |" in text


@pytest.mark.slow
def test_the_report_is_reproducible_bit_for_bit(written):
    """``halfcar report --force`` over the written set: the whole set is
    replaced (a stray file goes) by the same document and figures, byte for
    byte."""
    path, text, _ = written
    figures = {p.name: p.read_bytes() for p in path.parent.glob("*.png")}
    (path.parent / "stray.png").write_bytes(b"not a figure")
    forced = subprocess.run([sys.executable, "-m", "halfcar", "report", "-o",
                             str(path.parent), "--force"],
                            capture_output=True, text=True, cwd=ROOT)
    assert forced.returncode == 0, forced.stderr
    assert path.read_text(encoding="utf-8") == text
    assert sorted(p.name for p in path.parent.glob("*.png")) == sorted(figures)
    for name, data in figures.items():
        assert (path.parent / name).read_bytes() == data, name


def test_the_shipped_document_is_what_the_report_writes_today(written):
    """docs/paper-check/paper-check.md, bit for bit (the report has no
    timestamps): regenerate it with ``python -m halfcar report -o
    docs/paper-check --force`` after a change that moves a number."""
    shipped = (ROOT / "docs" / "paper-check" / "paper-check.md").read_text(encoding="utf-8")
    assert written[1] == shipped
