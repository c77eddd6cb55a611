"""The explorer in a real browser: Debian's chromium, driven by selenium
through chromedriver, against ``halfcar explore`` in a subprocess.

The page loads; dragging the speed slider changes the plotted curves and
the metrics (which equal a direct ``halfcar.simulate`` of the design at the
page's speed, bit for bit); "chart's k" sets the closed form's ratio and
the sync error falls to round-off; the downloaded scenario, run through
``halfcar run``, gives the page's metrics to the last digit; the save tool
writes a PNG; a value sent past a slider's range is refused in the page.
A screenshot goes to ``results/explore/explorer.png``.

Needs ``apt-get install chromium chromium-driver`` (``.ci/run`` does it) and
selenium (the ``test`` extra). Skipped where they are missing, except in CI
(``CI`` set), where their absence fails.
"""

import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import pytest

import halfcar as hc
from halfcar.explore.state import Design
from halfcar.io.hdf5 import read_results

from .serving import ROOT, served

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
SCREENSHOT = ROOT / "results" / "explore" / "explorer.png"
METRICS = ("third_peak_time", "rear_third_peak_time", "sync_height_error", "sync_time_error",
           "residual_pitch_rms", "event_pitch_rms", "event_pitch_peak", "switches")
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1500,1100")

#: Elements of the page by CSS selector, through Bokeh's shadow roots.
FIND = """
const selector = arguments[0];
function walk(root, out) {
  for (const el of root.querySelectorAll("*")) {
    if (el.matches(selector)) out.push(el);
    if (el.shadowRoot) walk(el.shadowRoot, out);
  }
  return out;
}
return walk(document, []);
"""
MODEL = "return Bokeh.documents[0].get_model_by_name(arguments[0])"


def _missing():
    what = [p for p in (CHROMIUM, CHROMEDRIVER) if not os.path.exists(p)]
    try:
        import selenium  # noqa: F401
    except ImportError:
        what.append("selenium")
    return what


@pytest.fixture
def browser(tmp_path):
    missing = _missing()
    if missing:
        message = (f"the browser test needs {', '.join(missing)} (apt-get install chromium "
                   "chromium-driver; pip install selenium)")
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in FLAGS:
        options.add_argument(flag)
    profile = tempfile.mkdtemp(prefix="halfcar-chromium-")
    options.add_argument(f"--user-data-dir={profile}")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    downloads = tmp_path / "downloads"
    downloads.mkdir()
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    try:
        driver.execute_cdp_cmd("Browser.setDownloadBehavior",
                               {"behavior": "allow", "downloadPath": str(downloads)})
        driver.set_script_timeout(30)
        yield driver, downloads
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def wait_for(condition, what, timeout=30.0):
    """``condition()`` once truthy (returned), polled; fail naming ``what``."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.1)


class Page:
    """The explorer's page in the browser, read through BokehJS's models."""

    def __init__(self, driver):
        self.driver = driver

    def value(self, name):
        return self.driver.execute_script(MODEL + ".value", name)

    def data(self, source, column):
        return self.driver.execute_script(
            "return Array.from(Bokeh.documents[0].get_model_by_name(arguments[0])"
            ".data[arguments[1]])", source, column)

    def settled(self):
        """The metrics once the server has answered the speed the slider shows
        (the table's speed row holds the speed they were computed at)."""
        def current():
            metrics = self.metrics()
            return metrics if metrics["flat_speed_kmh"] == self.value("speed_kmh") else None
        return wait_for(current, "the metrics of the slider's speed")

    def metrics(self):
        names = self.data("metrics", "name")
        values = self.data("metrics", "simulated")
        return {n: (math.nan if v is None else v) for n, v in zip(names, values)}

    def text(self, name):
        return self.driver.execute_script(MODEL + ".text", name)

    def shown(self, css_class):
        """The text a widget shows (inside its shadow root)."""
        (host,) = self.driver.execute_script(FIND, f".{css_class}")
        return self.driver.execute_script(
            "return Array.from(arguments[0].shadowRoot.children)"
            ".filter(e => !['STYLE', 'LINK'].includes(e.tagName))"
            ".map(e => e.innerText).join('\\n')", host)

    def inner(self, css_class, selector):
        (host,) = self.driver.execute_script(FIND, f".{css_class}")
        return self.driver.execute_script(
            "return arguments[0].shadowRoot.querySelector(arguments[1])", host, selector)

    def click(self, css_class):
        self.inner(css_class, "button").click()


def same(a, b):
    return a == b or (math.isnan(a) and math.isnan(b))


def direct_metrics(design):
    model = design.check()
    res = hc.simulate(model.vehicle, model.road, model.speed, design.duration, design.dt)
    return res.metrics().as_dict()


def downloaded(folder, name, timeout=30.0):
    path = folder / name
    wait_for(lambda: path.is_file() and path.stat().st_size > 0
             and not list(folder.glob("*.crdownload")), f"the download of {name}", timeout)
    return path


@pytest.mark.slow  # chromium's start-up and a dozen round trips
def test_the_explorer_in_a_real_browser(browser, tmp_path):
    driver, downloads = browser
    with served() as server:
        driver.get(server.url)
        page = Page(driver)
        wait_for(lambda: driver.execute_script(
            "return window.Bokeh !== undefined && Bokeh.documents.length > 0 && "
            "Bokeh.documents[0].get_model_by_name('metrics').data.name.length > 0"),
            "the page and its first metrics")
        assert driver.title == "halfcar explore"
        assert page.value("speed_kmh") == 28.0

        # -- the page shows the default design's exact metrics
        first = page.metrics()
        for name in METRICS:
            assert same(first[name], direct_metrics(Design())[name]), name
        rear, table = page.data("heave", "rear"), page.shown("hc-metrics_table")
        assert "sync |x1 - x2| / h" in table

        # -- drag the speed slider: new curves, new metrics, a direct run's
        from selenium.webdriver.common.action_chains import ActionChains

        handle = page.inner("hc-speed_kmh", ".noUi-handle")
        ActionChains(driver).click_and_hold(handle).move_by_offset(45, 0).release().perform()
        wait_for(lambda: page.value("speed_kmh") != 28.0, "the speed slider to move")
        moved = page.settled()
        speed = page.value("speed_kmh")
        assert speed > 35.0
        assert moved["sync_time_error"] != first["sync_time_error"]
        assert page.data("heave", "rear") != rear
        assert page.shown("hc-metrics_table") != table
        design = Design(speed_kmh=speed)
        for name, value in direct_metrics(design).items():
            assert same(moved[name], value), name

        # -- "chart's k": the closed form's ratio, the sync error at round-off
        page.click("hc-chart_k")
        k = wait_for(lambda: page.value("stiffness_ratio") != 1.2 and
                     page.value("stiffness_ratio"), "the chart's k")
        wait_for(lambda: page.metrics()["stiffness_ratio"] == k, "the metrics at the chart's k")
        eps, tau = 1.144 / 2.6, 2.6 / (speed / 3.6)
        c = math.pi * (1.0 + 2.0 / math.sqrt(1.0 - 0.25))
        assert k == pytest.approx(eps / (1 - eps) / (1 - tau * 2 * math.pi / c) ** 2, rel=1e-13)
        flat = page.metrics()
        assert flat["sync_height_error"] < 1e-9
        assert abs(flat["sync_time_error"]) < 1e-9
        assert "k2/k1 set to the chart's" in page.shown("hc-message")
        SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
        assert driver.save_screenshot(str(SCREENSHOT))
        assert SCREENSHOT.stat().st_size > 50_000

        # -- the downloaded scenario: halfcar run gives the page's metrics exactly
        page.click("hc-download")
        toml = downloaded(downloads, "explore.toml")
        assert toml.read_text() == page.text("toml")
        out = tmp_path / "run" / "explored.h5"
        run = subprocess.run([sys.executable, "-m", "halfcar", "run", str(toml), "-o", str(out),
                              "-q"], cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, run.stderr
        ran = read_results(out).metrics["design"].as_dict()
        for name in METRICS:
            assert same(ran[name], flat[name]), name

        # -- the figures as PNG: the heave figure's save tool
        driver.execute_script(FIND, ".bk-tool-icon-save")[0].click()
        png = downloaded(downloads, "explore-heave.png").read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
        width = int.from_bytes(png[16:20], "big")
        assert width >= 500

        # -- a value past the slider's range (a hand-made message) is refused
        heave = page.data("heave", "front")
        driver.execute_script(MODEL + ".value = 1000.0", "speed_kmh")
        wait_for(lambda: "Not simulated" in page.shown("hc-message"), "the refusal")
        assert "speed_kmh = 1000.0 km/h" in page.shown("hc-message")
        assert "<= 200" in page.shown("hc-message")
        assert driver.execute_script(MODEL + ".disabled", "download")
        assert page.data("heave", "front") == heave
        driver.execute_script(MODEL + ".value = 40.0", "speed_kmh")
        wait_for(lambda: page.shown("hc-message").strip() == "", "the recovery")
        assert not driver.execute_script(MODEL + ".disabled", "download")
        assert same(page.metrics()["residual_pitch_rms"],
                    direct_metrics(Design(speed_kmh=40.0, stiffness_ratio=k))
                    ["residual_pitch_rms"])

        errors = [e for e in driver.get_log("browser")
                  if e["level"] == "SEVERE" and "favicon" not in e["message"]]
        assert errors == []
        code, err = server.stop()
    assert code == 130, err
