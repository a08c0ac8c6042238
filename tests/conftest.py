"""Fixtures shared by the test modules. Plain helpers (the project copy, the Snakemake call,
the brute-force root search) live in ``tests/support.py`` and are imported from there."""

import pytest
import yaml

from tests import support


@pytest.fixture
def ci_config():
    """A fresh, mutable copy of config/ci.yaml."""
    return yaml.safe_load(yaml.safe_dump(support.CI_CONFIG))


@pytest.fixture
def project_copy(tmp_path):
    """A copy of the project (Snakefile, workflow, config, profiles, src) in a temporary
    directory, to run Snakemake in without touching the checkout."""
    return support.copy_project(tmp_path / "project")
