# The paper's statements about bead-bead collisions (nu_c > 0), tested: the nu_c -> oo limit
# computed without event-driven simulation (a Markov chain of the energy from one plate
# collision to the next), b(nu_c) with a, b, Gamma_s free, the approach of the simulations to
# the limit, and the Fig. 3 thresholds against the exact bounds of the periodic orbits.
from bouncing_bead.analysis import thresholds


rule renewal_limit:
    input:
        sources("analysis", "pipeline"),
    output:
        limit=CLAIM_FIGURE_INPUTS["limit"],
        impacts=IMPACT_LIMIT_TABLE,
    log:
        "results/logs/renewal_limit.log",
    priority: PRIORITY_LONG
    conda:
        CONDA_ENV
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        points=pipeline.limit_points(config),
    script:
        "../scripts/renewal_limit.py"


rule claims:
    input:
        FIT_SOURCES,
        runs="results/tables/simulations.parquet",
        limit=CLAIM_FIGURE_INPUTS["limit"],
        constants="results/tables/constants.csv",
        impacts=IMPACT_TABLES["parquet"],
        per_eps=COLLISION_FIGURE_INPUTS["per_eps"],
    output:
        b_nu_c=CLAIM_TABLES["b_nu_c"],
        comparison=CLAIM_TABLES["comparison"],
        plateau=CLAIM_TABLES["plateau"],
        constants_limit=CLAIM_TABLES["constants_limit"],
        claims=CLAIM_TABLES["claims"],
    log:
        "results/logs/claims.log",
    conda:
        CONDA_ENV
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        fit=config["fit"],
        claims=config["claims"],
        impacts=config["impacts"],
        seed=config.get("seed", 0),
    script:
        "../scripts/claims.py"


rule orbit_thresholds:
    input:
        sources("analysis", "sim", "paper.py"),
    output:
        THRESHOLD_TABLE,
    log:
        "results/logs/orbit_thresholds.log",
    conda:
        CONDA_ENV
    params:
        eps=config["experiment"]["eps"],
        tolerance=config["claims"]["threshold_tolerance"],
    script:
        "../scripts/orbit_thresholds.py"


if THRESHOLD_VARIANT:

    rule experiment_threshold_variant:
        # the whole synthetic chain in one job (experiment.run_variant), at the eps of the
        # orbit_thresholds table's best_eps; its files under results/experiment/ of its own
        input:
            EXP_SOURCES,
            sources("analysis", "plots", "paper.py"),
            KERNELS,
            unpack(lambda w: MODEL_CONSTANTS),
        output:
            **VARIANT_TABLES,
            fig3=[
                report(
                    VARIANT_FIGURES[0],
                    caption="../report/experiment_fig3_threshold_eps.rst",
                    category="Experiment",
                    labels={"name": "fig3_threshold_eps", "kind": "figure"},
                ),
                VARIANT_FIGURES[1],
            ],
        log:
            "results/logs/experiment/threshold_variant.log",
        priority: PRIORITY_LONG
        conda:
            CONDA_ENV
        threads: 1
        resources:
            mem_mb=4000,
            runtime=60,
        params:
            experiment={
                **config["experiment"],
                "eps": thresholds.best_eps(
                    tolerance=config["claims"]["threshold_tolerance"]
                )[0],
            },
            directory="results/experiment/variant_threshold_eps",
            release_noise=config["simulation"]["release_noise"],
        script:
            "../scripts/experiment_variant.py"
