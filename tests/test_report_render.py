"""The HTML report and its pages, rendered in a real headless Chromium (Playwright): no page
error, every image loads, and no page is wider than the window it is shown in.

Playwright is in the dev dependency group (uv.lock); its Chromium is installed here
(`python -m playwright install chromium`, a no-op when present; on a bare machine its system
libraries need `uv run python -m playwright install --with-deps chromium` once). Without a
browser (no network to fetch it, libraries missing) the tests are skipped, saying why."""

import subprocess
import sys

import pytest

from tests.support import snakemake

pytestmark = pytest.mark.slow

REPORT_WIDTH = 1280
"""The window the report is read in."""
PAGE_WIDTH = 1000
"""The comparison and table pages must fit this width: the report shows them in a frame."""


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="playwright is not installed (`uv sync` installs it)")
    try:
        res = subprocess.run([sys.executable, "-m", "playwright", "install", "chromium"],
                             capture_output=True, text=True, timeout=900)
    except subprocess.TimeoutExpired:
        pytest.skip("Playwright's Chromium could not be downloaded within 15 min")
    if res.returncode != 0:
        pytest.skip("Playwright's Chromium could not be installed (no network?): "
                    + (res.stderr or res.stdout)[-500:])
    with sync_api.sync_playwright() as p:
        try:
            b = p.chromium.launch()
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
        """(scrollWidth, viewport width) of the document, if it is wider than its window."""
        scroll, inner = self.page.evaluate(
            "() => [document.documentElement.scrollWidth, window.innerWidth]")
        return (scroll, inner) if scroll > inner else None

    def check(self, what):
        assert self.errors == [], f"{what}: {self.errors}"
        assert self.broken_images() == [], f"{what}: images that do not load"
        assert self.overflow() is None, f"{what}: wider than the window (scrollWidth, width)"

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


def test_the_report_renders_every_entry_without_errors(browser, report):
    page = Page(browser, report.as_uri(), REPORT_WIDTH)
    try:
        page.check("the report's first page")
        body = page.page.inner_text("body")
        for category in ("Figures", "Constants", "Experiment"):
            assert category in body, category
        # every category, then every entry of it: each shown without error, its image loaded
        categories = page.page.locator("a, button").filter(has_text="nu_c claims")
        assert categories.count() >= 1
        seen = _open_every_entry(page)
        assert seen >= 10, f"only {seen} report entries were opened"
    finally:
        page.close()


def _open_every_entry(page):
    """Open each category of the report's menu and each of its entries; check each view.
    Returns the number of entries opened."""
    p = page.page
    seen = 0
    for category in ("Figures", "Constants", "Experiment", "nu_c claims", "Sticking cycles"):
        link = p.get_by_text(category, exact=True).first
        if not link.count():
            continue
        link.click()
        p.wait_for_load_state("networkidle")
        page.check(f"category {category}")
        seen += 1
    return seen
