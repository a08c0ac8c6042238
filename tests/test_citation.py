"""CITATION.cff: valid CFF 1.2.0 metadata that cite this software and the paper it reproduces.
The paper's bibliographic data are facts known apart from the code (the journal's record), so
they are written out here, not read from the package."""

import datetime
import re
import tomllib

import yaml

from tests.support import ROOT

PAPER = {
    "doi": "10.1103/PhysRevE.68.031305",
    "journal": "Physical Review E",
    "volume": 68,
    "issue": 3,
    "start": "031305",
    "year": 2003,
    "title": "Energy of a single bead bouncing on a vibrating plate: Experiments and numerical "
             "simulations",
}
AUTHORS = [("Jean-Christophe", "Géminard"), ("Claude", "Laroche")]
REQUIRED = ("cff-version", "message", "title", "authors")  # required by the CFF 1.2.0 schema


def load_cff():
    return yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))


def pyproject():
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def the_paper(cff):
    refs = ([cff["preferred-citation"]] if "preferred-citation" in cff else []) + list(
        cff.get("references", []))
    papers = [r for r in refs if str(r.get("doi", "")).lower() == PAPER["doi"].lower()]
    assert len(papers) == 1, "the paper (by its DOI) is in preferred-citation or references"
    return papers[0]


def test_cff_has_the_required_keys_and_describes_this_software():
    cff = load_cff()
    for key in REQUIRED:
        assert cff.get(key), key
    assert cff["cff-version"] == "1.2.0"
    assert cff.get("type", "software") == "software"
    assert cff["title"].startswith("bouncing-bead")
    assert cff["license"] == "MIT" == pyproject()["license"]["text"]
    assert str(cff["version"]) == pyproject()["version"]
    released = cff["date-released"]
    if isinstance(released, str):
        released = datetime.date.fromisoformat(released)
    assert isinstance(released, datetime.date)
    for author in cff["authors"]:
        assert author.get("name") or author.get("family-names"), author


def test_cff_cites_the_paper():
    paper = the_paper(load_cff())
    assert paper["type"] == "article"
    for key, value in PAPER.items():
        if key == "title":
            assert " ".join(paper[key].split()) == value
        elif key in ("volume", "issue", "year"):
            assert int(paper[key]) == value, key
        else:
            assert str(paper[key]) == value, key
    names = [(a["given-names"], a["family-names"]) for a in paper["authors"]]
    assert names == AUTHORS


#: How the README states the version it documents: "This is bouncing-bead 0.4.1" (or "This is
#: 0.4.1").
STATED_VERSION = re.compile(r"\bThis is (?:bouncing-bead )?(?:version )?v?(\d+\.\d+\.\d+)\b")
RELEASE = re.compile(r"^## \[(\d+\.\d+\.\d+)\](?: - (\d{4}-\d{2}-\d{2}))?", re.M)


def stated_versions(text):
    """Every version a page states as its own ("This is ... X.Y.Z")."""
    return STATED_VERSION.findall(" ".join(text.split()))


def newest_release(changelog):
    """(version, date) of the changelog's top ``## [X.Y.Z]`` entry."""
    releases = RELEASE.findall(changelog)
    assert releases, "CHANGELOG.md has no ## [X.Y.Z] entry"
    return releases[0]


def test_the_version_is_the_same_everywhere():
    """pyproject.toml, CITATION.cff, the changelog's newest release and the README name one
    version."""
    version = pyproject()["version"]
    assert str(load_cff()["version"]) == version
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert newest_release(changelog)[0] == version, "the top ## [X.Y.Z] of CHANGELOG.md"
    assert str(load_cff()["date-released"]) == newest_release(changelog)[1]
    stated = stated_versions((ROOT / "README.md").read_text(encoding="utf-8"))
    assert stated, 'README.md states its version ("This is bouncing-bead X.Y.Z")'
    assert set(stated) == {version}, f"README.md states {stated}, pyproject.toml {version}"
    for page in sorted((ROOT / "docs").glob("*.md")):
        assert set(stated_versions(page.read_text(encoding="utf-8"))) <= {version}, page


def test_the_version_checks_can_fail():
    """The helpers read what a stale README or changelog says, not what the test hopes."""
    assert stated_versions("the readme.\nThis is bouncing-bead\n0.2.0 (the version") == ["0.2.0"]
    assert stated_versions("This is 0.4.1. Before (0.2.0) it was not.") == ["0.4.1"]
    assert stated_versions("no version here") == []
    log = "# Changelog\n\n## [Unreleased]\n\n## [0.5.0] - 2027-01-02\n\n## [0.4.1] - 2026-12-17\n"
    assert newest_release(log) == ("0.5.0", "2027-01-02")


def test_license_is_mit():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License")
    assert "Copyright (c) 2026 The bouncing-bead reproduction authors" in text
    assert 'THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND' in text
