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


def test_the_version_is_the_same_everywhere():
    """pyproject.toml, CITATION.cff and the changelog's newest release name one version."""
    version = pyproject()["version"]
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    releases = re.findall(r"^## \[(\d+\.\d+\.\d+)\] - (\d{4}-\d{2}-\d{2})", changelog, re.M)
    assert releases and releases[0][0] == version
    assert str(load_cff()["date-released"]) == releases[0][1]


def test_license_is_mit():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License")
    assert "Copyright (c) 2026 The bouncing-bead reproduction authors" in text
    assert 'THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND' in text
