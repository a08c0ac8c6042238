# Conda environment of every rule, for users who run Snakemake with `--sdm conda` instead of
# the default uv environment (`uv run snakemake`, pinned by uv.lock, which is what CI tests).
# It installs this repository's package with pip, which brings the same dependencies as
# pyproject.toml (unpinned here: uv.lock is the reference).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
