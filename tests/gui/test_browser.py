"""The GUI in a real browser: Debian's chromium driven headless by Playwright.

One server (``vedapy gui`` on a free port) for the module, one browser; short runs (the
force viewer, an AM approach at 10x the example's speed with 60 points). Screenshots go to
$VEDAPY_GUI_SCREENSHOTS (default: <tmp>/vedapy-gui-screenshots).
"""
from __future__ import annotations

import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")

pytest.importorskip("panel", reason="the gui extra (panel) is not installed")
playwright_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
if not CHROMIUM.exists():
    pytest.skip("chromium is not installed at /usr/bin/chromium (apt-get install chromium)",
                allow_module_level=True)

import vedapy  # noqa: E402
from vedapy.gui.session import example_label  # noqa: E402

VEDAPY_ROOT = Path(vedapy.__file__).resolve().parents[1]

SHOTS = Path(os.environ.get("VEDAPY_GUI_SCREENSHOTS", Path(tempfile.gettempdir()) / "vedapy-gui-screenshots"))
WAIT_MS = 90_000          # a run, or the first page of a cold server
# am-approach-basic/1 at 10x its speed, 60 points: (tab, key, value)
FAST_AM = (("Operating conditions and cantilever", "approach.velocity", "2000"),
           ("Simulation parameters", "simulation.points", "60"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server():
    port = _free_port()
    # the server runs the vedapy these tests import (an installed one, or a checkout's src/
    # on PYTHONPATH): the same files, so the same numba cache
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (str(VEDAPY_ROOT), os.environ.get("PYTHONPATH"))
                                                       if p)}
    proc = subprocess.Popen([sys.executable, "-m", "vedapy.cli", "gui", "--port", str(port),
                             "--workers", "1", "--time-limit", "120"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    url = f"http://localhost:{port}/"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:        # (a connection, not a page: a page would build a session for nothing)
                socket.create_connection(("127.0.0.1", port), timeout=2).close()
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(f"vedapy gui did not start:\n{proc.stdout.read()}")
                time.sleep(0.3)
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)


@pytest.fixture(scope="module")
def browser():
    with playwright_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=["--no-sandbox"])
        yield b
        b.close()


def _open(browser, url):
    page = browser.new_page(viewport={"width": 1500, "height": 2600}, accept_downloads=True)
    page.set_default_timeout(WAIT_MS)
    page.goto(url)
    page.locator(".vedapy-simulate button").wait_for()
    return page


@pytest.fixture(scope="module")
def page(browser, server):
    p = _open(browser, server)
    yield p
    p.close()


def shot(page, name: str) -> Path:
    SHOTS.mkdir(parents=True, exist_ok=True)
    path = SHOTS / f"{name}.png"
    page.screenshot(path=str(path), full_page=True)
    return path


def load_example(page, name: str) -> None:
    """Load an example and wait for the form rebuilt from it (typing into the old form
    before the new one arrives would be lost)."""
    build = next(c for c in page.locator(".vedapy-form").first.get_attribute("class").split()
                 if c.startswith("vedapy-build-"))
    page.locator(".vedapy-example select").select_option(label=example_label(name))
    page.locator(".vedapy-load-example button").click()
    page.locator(f".vedapy-form:not(.{build})").first.wait_for(state="attached")
    page.locator(".vedapy-status").get_by_text(f"Loaded example {name}").wait_for()


def set_field(page, key: str, text: str) -> None:
    box = page.locator(f".vedapy-field-{key.replace('.', '-').replace('_', '-')} input")
    box.fill(text)
    box.press("Enter")


def open_tab(page, title: str, where: str = ".vedapy-form") -> None:
    page.locator(f"{where} .bk-tab").get_by_text(title, exact=True).click()


def simulate(page, run: int) -> None:
    page.locator(".vedapy-simulate button").click()
    page.locator(".vedapy-status").get_by_text(f"Run {run}:").filter(has_text="done in").wait_for()


def plot_count(page, where: str = ".vedapy-figures") -> int:
    return page.locator(f"{where} .bk-Canvas").count()


def test_example_run_plot_and_netcdf_download(page, tmp_path):
    """Load force-viewer/1, simulate, see its plots, download the NetCDF and read it."""
    import xarray as xr
    load_example(page, "force-viewer/1")
    simulate(page, 1)
    deadline = time.monotonic() + 30
    while plot_count(page) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
    assert plot_count(page) >= 2          # force and interaction stiffness against gap
    shot(page, "1-force-viewer-run")
    with page.expect_download() as info:
        page.locator(".vedapy-download-nc button").click()
    target = tmp_path / "result.nc"
    info.value.save_as(target)
    with xr.open_dataset(target, engine="h5netcdf") as ds:
        assert ds.attrs["tool"] == "force-viewer"
        assert "force" in ds and ds["force"].attrs["units"] == "N"
        assert ds["force"].size == 1000           # motion.points
        assert 'tool = "force-viewer"' in ds.attrs["config"]


def test_bad_value_marked_at_its_field(page):
    """A negative stiffness: the field shows vedapy's message, Simulate is disabled."""
    load_example(page, "am-approach-basic/1")
    open_tab(page, "Operating conditions and cantilever")
    set_field(page, "cantilever.k", "-40")
    error = page.locator(".vedapy-field-error").get_by_text("cantilever.k = -40 N/m is out of range")
    error.wait_for()
    assert page.locator(".vedapy-simulate button").is_disabled()
    shot(page, "2-field-error")
    set_field(page, "cantilever.k", "40")
    error.wait_for(state="hidden")
    assert page.locator(".vedapy-simulate button").is_enabled()


def test_overlay_of_two_runs(page):
    """Two short AM approaches with different samples, overlaid in 'All runs', one highlighted."""
    load_example(page, "am-approach-basic/1")
    for tab, key, value in FAST_AM:
        open_tab(page, tab)
        set_field(page, key, value)
    simulate(page, 2)
    open_tab(page, "Tip-sample interaction")
    set_field(page, "sample.youngs_modulus", "5")
    simulate(page, 3)
    open_tab(page, "All runs", ".vedapy-results")
    select = page.locator(".vedapy-highlight select")
    labels = select.locator("option").all_inner_texts()
    assert labels == ["none", "2: am-approach-basic/1 (edited)", "3: am-approach-basic/1 (edited)"]
    select.select_option(index=len(labels) - 1)
    time.sleep(1.0)
    assert plot_count(page, ".vedapy-all-figures") >= 2     # amplitude and phase, a line per run
    shot(page, "3-overlay")


def test_two_sessions_do_not_share_runs(page, browser, server):
    """A second browser session beside the first, both running at once: each sees only its
    own runs (the 'All runs' selector offers the session's runs of the latest run's tool)."""
    other = _open(browser, server)
    try:
        load_example(page, "force-viewer/1")
        load_example(other, "force-viewer/2")
        page.locator(".vedapy-simulate button").click()
        other.locator(".vedapy-simulate button").click()
        page.locator(".vedapy-status").get_by_text("Run 4:").filter(has_text="done in").wait_for()
        other.locator(".vedapy-status").get_by_text("Run 1:").filter(has_text="done in").wait_for()
        open_tab(page, "All runs", ".vedapy-results")
        open_tab(other, "All runs", ".vedapy-results")
        assert other.locator(".vedapy-highlight select option").all_inner_texts() == ["none", "1: force-viewer/2"]
        mine = page.locator(".vedapy-highlight select option").all_inner_texts()
        assert mine == ["none", "1: force-viewer/1", "4: force-viewer/1"], mine   # (its force-viewer runs)
        shot(page, "5-session-a")
        shot(other, "5-session-b")
    finally:
        other.close()


def test_a_run_that_cannot_proceed_shows_its_message(page):
    """A run estimated to take days: the worker refuses it with vedapy's message (why, and
    what to change), shown on the page, not a traceback."""
    load_example(page, "am-approach-basic/1")
    open_tab(page, "Operating conditions and cantilever")
    set_field(page, "approach.velocity", "0.001")
    page.locator(".vedapy-simulate button").click()
    page.locator(".vedapy-status").get_by_text("failed").wait_for()
    problems = page.locator(".vedapy-run-error")
    problems.get_by_text("allow_long_run").wait_for()
    assert "Traceback" not in problems.inner_text()
    shot(page, "6-cannot-proceed")


def test_an_uploaded_sweep_picks_its_runs(page, sweep_nc):
    """A sweep's NetCDF (youngs_modulus x Q, one run failed): its base config in the form, a
    selector per axis; a done run drawn, the failed one shown by its message."""
    path, _, _ = sweep_nc
    open_tab(page, "This run", ".vedapy-results")
    page.locator(".vedapy-upload input[type=file]").set_input_files(str(path))
    page.locator(".vedapy-status").get_by_text("Loaded the sweep study.nc").wait_for()
    page.locator(".vedapy-sweep-summary").get_by_text("3 done, 1 failed").wait_for()
    page.locator(".vedapy-sweep-failed").get_by_text("simulated failure").wait_for()
    assert not page.locator(".vedapy-run-error").is_visible()     # (the last run's failure: gone)
    axes = page.locator(".vedapy-sweep-axis select")
    assert axes.count() == 2
    axes.nth(0).select_option(label="youngs_modulus = 5 GPa")
    axes.nth(1).select_option(label="Q = 300")
    page.locator(".vedapy-sweep-run-failed").get_by_text("failed: simulated failure").wait_for()
    assert plot_count(page) == 0
    axes.nth(1).select_option(label="Q = 100")
    page.locator(".vedapy-sweep-run-failed").wait_for(state="detached")
    deadline = time.monotonic() + 30
    while plot_count(page) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
    assert plot_count(page) >= 2           # amplitude and phase of (5 GPa, Q = 100)
    shot(page, "7-sweep")
    open_tab(page, "All runs", ".vedapy-results")
    assert page.locator(".vedapy-highlight select").input_value() == "study.nc: youngs_modulus = 5 GPa, Q = 100"
    assert plot_count(page, ".vedapy-all-figures") >= 2    # a line per done run, the one picked bold
    shot(page, "8-sweep-all-runs")
    open_tab(page, "This run", ".vedapy-results")


def test_cancel_a_long_run(page):
    """am-approach-basic/1 at a tenth of its speed (about 600,000 cycles): Cancel stops it.
    (Last: a cancel ends the worker, and the next run's worker starts cold.)"""
    load_example(page, "am-approach-basic/1")
    open_tab(page, "Operating conditions and cantilever")
    set_field(page, "approach.velocity", "20")
    page.locator(".vedapy-simulate button").click()
    page.locator(".vedapy-status").get_by_text("cycles").wait_for()
    shot(page, "4-running")
    page.locator(".vedapy-cancel button").click()
    page.locator(".vedapy-status").get_by_text("cancelled").wait_for()
    assert page.locator(".vedapy-simulate button").is_enabled()
