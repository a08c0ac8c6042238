"""The documentation's links: every relative link and image of README.md, docs/*.md (and
examples/README.md, config/README.md where present) resolves to a file of the repository, and
every #anchor to a heading of the Markdown file it names, by GitHub's slug rules. External
http(s) links are not fetched. The checker itself is tested on files with broken links."""

import re
import unicodedata
from pathlib import Path
from urllib.parse import unquote

import pytest

from tests.support import ROOT

FENCE = re.compile(r"^ {0,3}(```|~~~)")
HEADING = re.compile(r"^ {0,3}(#{1,6})[ \t]+(.*?)[ \t#]*$")
INLINE_LINK = re.compile(
    r"!?\[((?:[^\[\]]|\[[^\[\]]*\])*)\]\(\s*<?([^()\s<>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
REFERENCE_DEF = re.compile(r"^ {0,3}\[[^\]\n]+\]:[ \t]*<?(\S+?)>?(?:[ \t]+.*)?$", re.M)
HTML_ATTR = re.compile(r"<(?:a|img)\b[^>]*?\b(?:href|src)\s*=\s*[\"']([^\"']+)[\"']", re.I)
HTML_ANCHOR = re.compile(r"<a\b[^>]*?\b(?:name|id)\s*=\s*[\"']([^\"']+)[\"']", re.I)
CODE_SPAN = re.compile(r"(`+)(.+?)\1")
HTML_TAG = re.compile(r"(?<!\\)</?([A-Za-z][A-Za-z0-9-]*)(?:\s[^<>]*)?/?>")
#: The HTML a git host renders; any other tag (say <E> for a mean energy) is dropped from the page.
KEPT_TAGS = {"a", "img", "br", "sub", "sup", "details", "summary", "p", "div", "span"}
EXTERNAL = re.compile(r"^[a-z][a-z0-9+.-]*:", re.I)  # http:, https:, mailto:, ...


def prose_lines(text):
    """The lines of a Markdown text, as (line number, line with code blanked, raw line): lines of
    fenced and indented code blocks are blanked whole, code spans within a line by x's of the same
    length, so that offsets in the blanked line are offsets in the raw one."""
    fence = None
    previous_blank = True
    for number, line in enumerate(text.splitlines(), 1):
        match = FENCE.match(line)
        if fence is None and match:
            fence = match.group(1)
            yield number, "", line
            continue
        if fence is not None:
            if line.strip().startswith(fence):
                fence = None
            yield number, "", line
            continue
        if previous_blank and line.startswith(("    ", "\t")) and line.strip():
            yield number, "", line  # an indented code block (after a blank line; not a list item)
            continue
        previous_blank = not line.strip()
        yield number, CODE_SPAN.sub(lambda m: "x" * len(m.group(0)), line), line


def slug(heading):
    """GitHub's anchor of a heading: its rendered text, lowercased, every character that is not
    a letter, a digit, a space, a hyphen or an underscore removed, spaces turned to hyphens."""
    text = re.sub(r"!?\[((?:[^\[\]]|\[[^\[\]]*\])*)\]\([^)]*\)", r"\1", heading)  # links: text
    text = re.sub(r"<[^>]+>", "", text)  # inline HTML
    text = text.replace("`", "").lower()
    kept = "".join(c for c in text if c in " -_" or unicodedata.category(c)[0] in "LNM")
    return kept.replace(" ", "-")


def anchors(path):
    """Every anchor a Markdown file defines: its headings' slugs (a repeated slug gets -1, -2,
    ... as on GitHub) and explicit <a name=...> or id=... anchors."""
    found, seen = set(), {}
    text = path.read_text(encoding="utf-8")
    for _, line, raw in prose_lines(text):
        match = HEADING.match(raw) if line else None  # not in code
        if match:
            base = slug(match.group(2))
            n = seen.get(base, 0)
            seen[base] = n + 1
            found.add(base if n == 0 else f"{base}-{n}")
        found.update(HTML_ANCHOR.findall(line))
    return found


def links(path):
    """(line number, target) of every link and image of a Markdown file, outside code; a link's
    text may run over several lines."""
    rows = list(prose_lines(path.read_text(encoding="utf-8")))
    prose = "\n".join(line.ljust(len(raw)) for _, line, raw in rows)
    raw_text = "\n".join(raw for _, _, raw in rows)
    found = []
    for pattern in (INLINE_LINK, REFERENCE_DEF, HTML_ATTR):
        for match in pattern.finditer(prose):
            number = prose.count("\n", 0, match.start(2 if pattern is INLINE_LINK else 1)) + 1
            group = 2 if pattern is INLINE_LINK else 1
            target = raw_text[match.start(group):match.end(group)]
            found.append((number, match.start(group), target))
    return [(number, target) for number, _, target in sorted(found)]


def broken_links(path, root):
    """Every relative link of ``path`` that does not resolve inside ``root``, as messages."""
    path, root = Path(path).resolve(), Path(root).resolve()
    problems = []
    for number, target in links(path):
        if EXTERNAL.match(target):
            continue
        where = f"{path.relative_to(root)}:{number}: {target}"
        file_part, _, fragment = target.partition("#")
        file_part, fragment = unquote(file_part), unquote(fragment)
        dest = (path.parent / file_part).resolve() if file_part else path
        if not dest.is_relative_to(root):
            problems.append(f"{where}: points outside the repository")
            continue
        if not dest.exists():
            problems.append(f"{where}: no such file")
            continue
        if fragment and dest.suffix.lower() == ".md" and fragment not in anchors(dest):
            problems.append(f"{where}: no heading with the anchor #{fragment} in "
                            f"{dest.relative_to(root)}")
    return problems


def dropped_tags(path):
    """Raw HTML tags outside code that a git host would drop with their text, as messages."""
    return [f"{path.name}:{number}: {match.group(0)} is read as an HTML tag (escape its <)"
            for number, line, _ in prose_lines(path.read_text(encoding="utf-8"))
            for match in HTML_TAG.finditer(line) if match.group(1).lower() not in KEPT_TAGS]


PIPE = re.compile(r"(?<!\\)\|")


def ragged_tables(path):
    """Table rows whose number of cells is not their header's (a | in a cell left unescaped,
    which splits it), as messages."""
    problems, header = [], None
    for number, line, raw in prose_lines(path.read_text(encoding="utf-8")):
        if line and raw.lstrip().startswith("|"):
            cells = len(PIPE.findall(raw.strip()))
            if header is None:
                header = cells
            elif cells != header:
                problems.append(f"{path.name}:{number}: {cells - 1} cells, the header "
                                f"{header - 1} (escape a | inside a cell as \\|)")
        else:
            header = None
    return problems


def documents(root=ROOT):
    pages = [root / "README.md", *sorted((root / "docs").glob("*.md"))]
    pages += [root / "examples/README.md", root / "config/README.md"]
    return pages


@pytest.mark.parametrize("page", documents(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(page):
    assert broken_links(page, ROOT) == []


@pytest.mark.parametrize("page", documents(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_text_is_lost_as_an_html_tag(page):
    assert dropped_tags(page) == []


@pytest.mark.parametrize("page", documents(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_table_row_has_its_headers_cells(page):
    assert ragged_tables(page) == []


def test_the_readme_and_the_index_link_every_docs_page():
    pages = {p.name for p in (ROOT / "docs").glob("*.md")} - {"README.md"}
    assert {"model.md", "results.md", "experiment.md", "slurm.md", "configuration.md",
            "troubleshooting.md", "development.md"} <= pages
    for index, prefix in ((ROOT / "README.md", "docs/"), (ROOT / "docs/README.md", "")):
        targets = {t.partition("#")[0] for _, t in links(index)}
        missing = sorted(p for p in pages if prefix + p not in targets)
        assert missing == [], f"{index.name} does not link {missing}"


def test_the_readme_stays_a_front_page():
    assert len((ROOT / "README.md").read_text(encoding="utf-8").splitlines()) <= 250


# The checker on files with known faults: it must find each, and only those.

def test_slug_follows_githubs_rules():
    assert slug("What the paper's ν_c claims become") == "what-the-papers-ν_c-claims-become"
    assert slug("How to read `quality`") == "how-to-read-quality"
    assert slug("Model variants: what locks k = 2 at Γ = 1.5?") == (
        "model-variants-what-locks-k--2-at-γ--15")
    assert slug("See [the API](x.md) here") == "see-the-api-here"


def test_the_checker_finds_broken_links(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "img.png").write_bytes(b"")
    (tmp_path / "docs/other.md").write_text("# Other page\n\n## A section, with `code`\n\n"
                                            "## A section, with `code`\n")
    page = tmp_path / "README.md"
    page.write_text(
        "# Title\n\n"
        "[ok](docs/other.md) [ok anchor](docs/other.md#a-section-with-code)\n"
        "[ok repeated](docs/other.md#a-section-with-code-1) ![ok image](img.png)\n"
        "[ok here](#title) [external](https://example.org/nowhere) [mail](mailto:a@b.c)\n"
        "[a link whose text runs\nover two lines](docs/gone.md)\n"
        "[broken file](docs/missing.md)\n"
        "![broken image](docs/figures/none.png)\n"
        "[broken anchor](docs/other.md#no-such-heading)\n"
        "[broken local anchor](#nothing)\n"
        "[outside](../elsewhere/file.md)\n"
        "<img src=\"gone.png\">\n"
        "`[in code](not/checked.md)`\n\n"
        "```\n[in a fence](not/checked.md)\n# not a heading\n```\n\n"
        "[ref]: docs/also-missing.md\n")
    problems = broken_links(page, tmp_path)
    assert [p.split(": ")[1] for p in problems] == [
        "docs/gone.md", "docs/missing.md", "docs/figures/none.png",
        "docs/other.md#no-such-heading", "#nothing", "../elsewhere/file.md", "gone.png",
        "docs/also-missing.md"]
    assert "no heading with the anchor #no-such-heading" in problems[3]
    assert "points outside the repository" in problems[5]
    assert problems[0].startswith("README.md:7: ")  # the line where the link's target is
    assert "not-a-heading" not in anchors(page)


def test_the_checker_finds_text_a_git_host_drops(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("The mean <E> of Eq. (5), <H_b>, \\<E>, `<E>` and <img src=\"x.png\">.\n"
                    "</E> <br/>\n")
    assert [m.split(": ", 1)[1] for m in dropped_tags(page)] == [
        "<E> is read as an HTML tag (escape its <)", "</E> is read as an HTML tag (escape its <)"]


def test_the_checker_finds_a_split_cell(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("| a | b |\n|---|---|\n| 1 | \\|x\\| |\n| 2 | |x| |\n\n| one |\n|---|\n")
    assert ragged_tables(page) == [
        "page.md:4: 4 cells, the header 2 (escape a | inside a cell as \\|)"]
