"""The HTML report and its pages, rendered in a real headless Chromium (Playwright): no page
error, every image loads, and no page is wider than the window it is shown in.

Playwright is in the dev dependency group (uv.lock); its Chromium is installed here
(`python -m playwright install chromium`, a no-op when present; on a bare machine its system
libraries need `uv run python -m playwright install --with-deps chromium` once). Without a
browser (no network to fetch it, libraries missing) the tests are skipped, saying why."""

import shutil
import subprocess
import sys

import pytest

from bouncing_bead import plots
from tests.support import snakemake

pytestmark = pytest.mark.slow

REPORT_WIDTH = 1280
"""The window the report is read in."""
PAGE_WIDTH = 1000
"""The comparison and table pages must fit this width: the report shows them in a frame."""


SYSTEM_CHROMIUM = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
"""A browser of the system's packages (apt-get install chromium), used where Playwright's own
download (cdn.playwright.dev) cannot be reached."""


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="playwright is not installed (`uv sync` installs it)")
    try:
        res = subprocess.run([sys.executable, "-m", "playwright", "install", "chromium"],
                             capture_output=True, text=True, timeout=900)
        installed = res.returncode == 0
        why = (res.stderr or res.stdout)[-300:]
    except subprocess.TimeoutExpired:
        installed, why = False, "the download took over 15 min"
    system = next((shutil.which(n) for n in SYSTEM_CHROMIUM if shutil.which(n)), None)
    if not installed and system is None:
        pytest.skip("no browser: Playwright's Chromium could not be installed (no network?) "
                    f"and no system Chromium is on PATH: {why}")
    with sync_api.sync_playwright() as p:
        try:
            b = (p.chromium.launch() if installed else
                 p.chromium.launch(executable_path=system, args=["--no-sandbox"]))
        except sync_api.Error as err:
            pytest.skip("Chromium does not start (its system libraries: run `uv run python -m "
                        f"playwright install --with-deps chromium`): {str(err)[:500]}")
        yield b
        b.close()


@pytest.fixture(scope="module")
def report(ci_run, tmp_path_factory):
    """The report of the session's CI run, in a directory of its own."""
    out = tmp_path_factory.mktemp("report") / "report.html"
    snakemake(ci_run, "--report", str(out), "--configfile", "config/ci.yaml")
    return out


class Page:
    """A page opened in a fresh tab, with the errors it raised (uncaught exceptions, console
    errors, failed requests)."""

    def __init__(self, browser, url, width):
        self.errors = []
        self.page = browser.new_page(viewport={"width": width, "height": 900})
        self.page.on("pageerror", lambda err: self.errors.append(f"page error: {err}"))
        self.page.on("console", lambda msg: msg.type == "error" and self.errors.append(
            f"console error: {msg.text}"))
        self.page.on("requestfailed", lambda req: self.errors.append(
            f"request failed: {req.url[:200]}"))
        self.page.goto(url, wait_until="load")
        self.page.wait_for_load_state("networkidle")
        self.width = width

    def broken_images(self):
        """Images, in the page and in its frames, that did not load (naturalWidth 0)."""
        broken = []
        for frame in self.page.frames:
            broken += frame.evaluate(
                "() => Array.from(document.images).filter(i => !i.complete || "
                "i.naturalWidth === 0).map(i => (i.getAttribute('src') || '').slice(0, 120))")
        return broken

    def overflow(self):
        """(frame, scrollWidth, width) of each document, the page's and those shown in its
        frames (the report shows an HTML result in one), that is wider than its window."""
        wide = []
        for frame in self.page.frames:
            scroll, inner = frame.evaluate(
                "() => [document.documentElement.scrollWidth, window.innerWidth]")
            if scroll > inner:
                wide.append((frame.url[:80], scroll, inner))
        return wide

    def check(self, what):
        assert self.errors == [], f"{what}: {self.errors}"
        broken = self.broken_images()
        assert broken == [], f"{what}: images that do not load: {broken}"
        wide = self.overflow()
        assert wide == [], f"{what}: wider than the window (frame, scrollWidth, width): {wide}"

    def close(self):
        self.page.close()


def test_the_comparison_and_table_pages_fit_1000_px_without_errors(browser, ci_run):
    pages = sorted((ci_run / "results/report").glob("*.html"))
    names = {p.stem for p in pages}
    assert {"comparison", "constants", "claims", "provenance", "convergence"} <= names
    for path in pages:
        page = Page(browser, path.as_uri(), PAGE_WIDTH)
        try:
            page.check(path.name)
            # text left, numbers right: the claims' text cells are not right-aligned
            aligns = page.page.evaluate(
                "() => Array.from(document.querySelectorAll('td.text')).slice(0, 50)"
                ".map(td => getComputedStyle(td).textAlign)")
            assert "right" not in aligns, path.name
        finally:
            page.close()


CATEGORIES = ("Constants", "Experiment", "Figures", "nu_c claims", "Sticking cycles")


def test_the_report_renders_every_entry_without_errors(browser, report):
    """The report's first page, then every entry of every category, each opened by its eye
    button from a fresh load of the report: a figure must show a loaded image, a page or table
    its HTML in a frame that fits."""
    page = Page(browser, report.as_uri(), REPORT_WIDTH)
    try:
        page.check("the report's first page")
        body = page.page.inner_text("body")
        for category in CATEGORIES:
            assert category in body, category
        opened = {}
        for category in CATEGORIES:
            n = _open_category(page, category).count()
            assert n >= 1, f"category {category} has no entry"
            for i in range(n):
                _open_category(page, category).nth(i).click()
                page.page.wait_for_load_state("networkidle")
                page.page.wait_for_function(
                    "() => document.querySelectorAll('iframe').length"
                    " + Array.from(document.images).filter(i => i.naturalWidth > 100).length > 0",
                    timeout=15_000)
                page.check(f"entry {i} of {category}")
                opened[(category, i)] = len(page.page.frames)
        assert len(opened) >= 20, f"only {len(opened)} report entries were opened"
        # the PDFs are outputs, not entries: one entry per figure
        assert sum(1 for c, _ in opened if c == "Figures") == len(
            plots.names(plots.SIMULATION_INPUTS))
    finally:
        page.close()


def _open_category(page, category):
    """Load the report afresh, open ``category``; its entries' eye buttons."""
    p = page.page
    p.goto(page.page.url.split("#")[0], wait_until="load")
    p.get_by_text(category, exact=True).first.click()
    eyes = p.locator('a[iconname="eye"]')
    eyes.first.wait_for(timeout=15_000)
    return eyes
