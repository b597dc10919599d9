"""Planner Arena in a real browser (headless Chromium via Playwright) on a database from kns-ompl bench.

Skips, saying why, where Chromium (``/usr/bin/chromium``, Debian's package) or the ``playwright``
package is missing; CI installs both (``.ci/run``). With ``KNS_OMPL_SCREENSHOTS=DIR`` set it saves the
two screenshots that ``docs/benchmark.md`` shows into ``DIR``.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from harness_helpers import bench, write

CHROMIUM = Path("/usr/bin/chromium")
ANYTIME = Path(__file__).resolve().parents[2] / "benchmarks" / "anytime.toml"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
TIMEOUT_MS = 180_000   # a loaded CI machine renders slowly

pytestmark = pytest.mark.slow


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def arena(tmp_path_factory):
    """Planner Arena serving the database of ``benchmarks/anytime.toml`` (8 runs of 1 s); its URL and entries."""
    if not CHROMIUM.exists():
        pytest.skip(f"no Chromium at {CHROMIUM} (Debian: apt-get install chromium)")
    pytest.importorskip("playwright.sync_api", reason="the playwright package is not installed")
    out = tmp_path_factory.mktemp("arena-browser")
    # more and longer runs than the file: Planner Arena smooths the progress samples with loess (span 0.1),
    # which fails ("Chernobyl! trL>n") with about 40 samples per planner
    config = write(out / "anytime.toml", ANYTIME.read_text().replace("runs = 4", "runs = 8").replace(
        "time_limit = 0.5 ", "time_limit = 1.0 "))
    code, _, err = bench("bench", config, "--out", out)
    assert code == 0, err
    port = _free_port()
    env = dict(os.environ, DATABASE=str(out / "benchmark.db"))
    server = subprocess.Popen([sys.executable, "-m", "shiny", "run", "--host", "127.0.0.1", "--port", str(port),
                               "plannerarena.app:app"], env=env, cwd=out,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            assert server.poll() is None, server.stderr.read()
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            time.sleep(0.2)
        else:
            raise AssertionError("Planner Arena did not start in 60 s")
        entries = [f"{p}{k}" for p in ("RRTstar", "kBITstar") for k in ("", "+kns", "+ompl-shortcut")]
        yield f"http://127.0.0.1:{port}/", entries
    finally:
        server.terminate()
        server.wait(timeout=30)


def _select_all_planners(page, panel: str) -> list[str]:
    boxes = page.locator(f"#{panel}-planners input[type=checkbox]")
    boxes.first.wait_for(timeout=TIMEOUT_MS)
    for i in range(boxes.count()):
        boxes.nth(i).check()
    return [boxes.nth(i).get_attribute("value") for i in range(boxes.count())]


def _plot_src(page, panel: str) -> str | None:
    return page.evaluate(f"() => {{ const img = document.querySelector('#{panel}-plot img');"
                         " return img && img.naturalWidth > 100 ? img.src : null; }")


def _wait_for_new_plot(page, panel: str, old: str | None) -> None:
    """Wait until the plot of ``panel`` is a new image (not ``old``) and stays the same for a second."""
    deadline = time.monotonic() + TIMEOUT_MS / 1e3
    while time.monotonic() < deadline:
        src = _plot_src(page, panel)
        busy = page.evaluate(f"() => document.querySelector('#{panel}-plot').classList.contains('recalculating')")
        if src and src != old and not busy:
            page.wait_for_timeout(1000)
            if _plot_src(page, panel) == src:
                return
        page.wait_for_timeout(200)
    text = page.locator(f"#{panel}-plot").inner_text()
    raise AssertionError(f"no new {panel} plot within {TIMEOUT_MS / 1e3:.0f} s; the plot area says: {text!r}")


def _errors(page) -> list[str]:
    return [t for t in page.locator(".shiny-output-error, .shiny-notification-error").all_inner_texts() if t.strip()]


def test_planner_arena_plots_every_planner_entry_and_the_progress_of_best_cost(arena):
    from playwright.sync_api import sync_playwright

    url, entries = arena
    shots = os.environ.get("KNS_OMPL_SCREENSHOTS")
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.goto(url, timeout=TIMEOUT_MS)
            page.locator("#performance-attribute").wait_for(timeout=TIMEOUT_MS)
            _wait_for_new_plot(page, "performance", None)  # the default plot (time, 4 planners)
            before = _plot_src(page, "performance")
            page.select_option("#performance-attribute", "solution length")
            assert sorted(_select_all_planners(page, "performance")) == sorted(entries)
            _wait_for_new_plot(page, "performance", before)
            panel = page.locator("#performance-plot").locator("xpath=..").inner_text()
            assert all(entry in panel for entry in entries)  # the table under the plot lists every entry
            assert _errors(page) == []
            if shots:
                page.screenshot(path=str(Path(shots) / "plannerarena_performance.png"), full_page=True)
            # the simplifier's "simplified solution length": Planner Arena's switch draws it beside each box
            before = _plot_src(page, "performance")
            page.check("#performance-advanced_options")
            page.check("#performance-show_simplified")
            _wait_for_new_plot(page, "performance", before)
            assert _errors(page) == []
            page.uncheck("#performance-advanced_options")

            page.get_by_role("tab", name="Progress").click()
            page.locator("#progress-attribute").wait_for(timeout=TIMEOUT_MS)
            page.select_option("#progress-attribute", "best cost")
            progress_planners = _select_all_planners(page, "progress")
            assert {"RRTstar", "kBITstar"} <= set(progress_planners)
            try:
                _wait_for_new_plot(page, "progress", None)
            except AssertionError:
                if shots:
                    page.screenshot(path=str(Path(shots) / "progress_failed.png"), full_page=True)
                raise
            assert _errors(page) == []
            if shots:
                page.screenshot(path=str(Path(shots) / "plannerarena_progress.png"), full_page=True)
        finally:
            browser.close()
    assert shutil.which("chromium") or CHROMIUM.exists()
