# Usage instructions for the Snakemake Workflow Catalog (https://snakemake.github.io/snakemake-workflow-catalog).
# The configuration keys are described in config/README.md (generated from workflow/schemas/).
usage:
  mandatory-flags:
    desc: >
      No flag is mandatory: the workflow runs on config/config.yaml (the full reproduction)
      unless given another config with --configfile (config/ci.yaml: a reduced run of a few
      minutes). The rules import the bouncing_bead package of this repository: run Snakemake
      in this project's uv environment (`uv run snakemake -j2`, pinned by uv.lock), or deploy
      the package into a conda environment per rule with `--sdm conda`
      (workflow/envs/bouncing_bead.yaml).
    flags: ""
  software-stack-deployment:
    conda: true
    apptainer: false
    apptainer+conda: false
  report: true
