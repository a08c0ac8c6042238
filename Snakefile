# Reproduction of Geminard & Laroche, Phys. Rev. E 68, 031305 (2003), end to end:
#   uv run snakemake -j2                      full reproduction (config/config.yaml)
#   uv run snakemake -j2 fig1                 one figure and only what it needs
#   uv run snakemake --report results/report.html
import os

from snakemake.utils import min_version

min_version("9.0")


# The directory of this Snakefile (the project root). Every file the workflow reads (package
# sources, schemas, config/config.yaml, captions, scripts) is found from here, so that the
# workflow also runs as a `module` of another Snakefile (see config/README.md); its outputs stay
# relative to the directory Snakemake runs in (results/...). workflow.basedir is that of the
# *main* Snakefile, which in a module is the user's: the Snakefile being parsed is this one.
BEAD_DIR = os.path.abspath(str(workflow.current_basedir))
# Used as a module with a `config:` key, that config is the whole config: Snakemake skips the
# configfile directive then, and so does the check below.
BEAD_MODULE_CONFIG = getattr(
    getattr(workflow, "modifier", None), "skip_configfile", False
)


# The full config, unless the user gives their own with --configfile: theirs is then the whole
# config (it is not merged onto this one), and the keys it leaves out take the schema's
# defaults (validated in workflow/rules/common.smk).
if not workflow.overwrite_configfiles and not BEAD_MODULE_CONFIG:
    import bouncing_bead.pipeline

    _shipped_config = bouncing_bead.pipeline.shown_path(
        os.path.join(BEAD_DIR, "config", "config.yaml"), os.getcwd()
    )
    try:  # a YAML syntax error named with its file and line
        bouncing_bead.pipeline.load_config_file(_shipped_config)
    except ValueError as err:
        raise WorkflowError(str(err)) from None

    configfile: _shipped_config


include: "workflow/rules/common.smk"


wildcard_constraints:
    sweep="|".join(SWEEP_NAMES),
    eps=r"[0-9.e+-]+",
    nu_c=r"[0-9.e+-]+",


include: "workflow/rules/simulate.smk"
include: "workflow/rules/fit.smk"
include: "workflow/rules/cycles.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/experiment.smk"
include: "workflow/rules/claims.smk"
include: "workflow/rules/impacts.smk"
include: "workflow/rules/model_variants.smk"
include: "workflow/rules/attractors.smk"
include: "workflow/rules/report.smk"


report: "workflow/report/workflow.rst"


# Steps of a few seconds at most run in Snakemake's own process: on SLURM, on the login node
# (docs/slurm.md). Every longer job is submitted: model_variants, fit, experiment_figures and
# the figures take 10 to 90 s each on the full config (CHANGELOG.md, Unreleased).
localrules:
    all,
    source_stamp,
    aggregate_sweep,
    aggregate,
    fit_free,
    cycles,
    orbit_thresholds,
    attractors,
    constants,
    comparison,
    provenance,
    experiment_tables,


rule all:
    default_target: True
    input:
        final_outputs(),


# Last, with every rule known: the Ctrl-C handler, the corrupt tables set aside (named only,
# on a dry run), the writability check and the report's config check.
include: "workflow/rules/startup.smk"
