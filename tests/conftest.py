"""Fixtures shared by the test modules. Plain helpers (the project copy, the Snakemake call,
the brute-force root search) live in ``tests/support.py`` and are imported from there."""

import pytest
import yaml

from tests import support

SLOW_PATHS = ("tests/workflow/", "tests/test_cli.py")
"""Test files that are slow as a whole: the workflow end to end (Snakemake runs) and the
command line (each test starts a process). Heavier unit tests carry @pytest.mark.slow."""


def pytest_collection_modifyitems(config, items):
    """Mark every test of SLOW_PATHS ``slow``: the fast tier is -m "not slow and not slurm"."""
    for item in items:
        if item.nodeid.startswith(SLOW_PATHS):
            item.add_marker(pytest.mark.slow)


@pytest.fixture
def ci_config():
    """A fresh, mutable copy of config/ci.yaml."""
    return yaml.safe_load(yaml.safe_dump(support.CI_CONFIG))


@pytest.fixture
def project_copy(tmp_path):
    """A copy of the project (Snakefile, workflow, config, profiles, src) in a temporary
    directory, to run Snakemake in without touching the checkout."""
    return support.copy_project(tmp_path / "project")


@pytest.fixture(scope="session")
def ci_run(tmp_path_factory):
    """A copy of the project in which the workflow has run on config/ci.yaml (once per test
    session: the end-to-end tests, the module test and the report's browser test read it; none
    may change its results)."""
    work = support.copy_project(tmp_path_factory.mktemp("ci_run"))
    support.snakemake(work, "-j2", "--configfile", "config/ci.yaml")
    return work
