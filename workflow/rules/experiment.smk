# The paper's experiment (Figs. 2-3) in silico, or on a user's own recordings: generate the
# ramp's recordings and ground truth, analyse the recordings (never reading the truth), score
# the analysis against the truth, draw the figures.
EXP = config["experiment"]
EXP_SYNTHETIC = EXP["source"] == "synthetic"
# What Fig. 3 draws beside the data (experiment.model_line): with "fit" the constants of the
# nu_c = 0 sweep, so the only sweep the experiment target needs; else none at all.
MODEL_LINE = EXP["model_line"] or ("fit" if EXP_SYNTHETIC else "paper")
MODEL_CONSTANTS = (
    {"constants": "results/tables/constants_free.csv"} if MODEL_LINE == "fit" else {}
)
EXP_SOURCES = sources("sim", "experiment", "units.py")
EXP_MANIFEST = f"{EXP_DIR}/recordings.csv"
EXP_TRUTH = {
    "collisions": f"{EXP_DIR}/truth/collisions.parquet",
    "settings": f"{EXP_DIR}/truth/settings.parquet",
}


EXP_RECORDINGS = experiment_recordings()


rule experiment:
    input:
        EXPERIMENT_TABLES,
        EXP_FIGURES,


if EXP_SYNTHETIC:

    rule experiment_generate:
        input:
            EXP_SOURCES,
            KERNELS,
        output:
            recordings=EXP_RECORDINGS,
            manifest=EXP_MANIFEST,
            collisions=EXP_TRUTH["collisions"],
            truth=EXP_TRUTH["settings"],
        log:
            "results/logs/experiment/generate.log",
        priority: PRIORITY_CHAIN
        conda:
            CONDA_ENV
        threads: 1
        params:
            experiment=EXP,
            release_noise=config["simulation"]["release_noise"],
        script:
            "../scripts/experiment_generate.py"

else:

    rule experiment_manifest:
        input:
            EXP_RECORDINGS,
        output:
            EXP_MANIFEST,
        log:
            "results/logs/experiment/manifest.log",
        conda:
            CONDA_ENV
        params:
            recordings=EXP["recordings"],
            # (path, size, mtime) of every file: a changed or replaced file reruns the analysis
            identity=USER_RECORDINGS,
        script:
            "../scripts/experiment_manifest.py"


rule experiment_analyse:
    input:
        EXP_SOURCES,
        manifest=EXP_MANIFEST,
        recordings=EXP_RECORDINGS,
    output:
        events=f"{EXP_DIR}/analysis/events.parquet",
        settings=f"{EXP_DIR}/analysis/settings.parquet",
        injections=f"{EXP_DIR}/analysis/injections.parquet",
    log:
        "results/logs/experiment/analyse.log",
    priority: PRIORITY_LONG
    conda:
        CONDA_ENV
    threads: 1
    params:
        detect=EXP["detect"],
        eps=EXP["eps"],
        g=EXP["g"],
        seed=EXP["seed"],
    script:
        "../scripts/experiment_analyse.py"


rule experiment_tables:
    input:
        EXP_SOURCES,
        events=rules.experiment_analyse.output.events,
        settings=rules.experiment_analyse.output.settings,
        truth_collisions=EXP_TRUTH["collisions"] if EXP_SYNTHETIC else [],
        truth_settings=EXP_TRUTH["settings"] if EXP_SYNTHETIC else [],
    output:
        events="results/tables/experiment_events.parquet",
        energy="results/tables/experiment_energy.parquet",
        thresholds="results/tables/experiment_thresholds.csv",
    log:
        "results/logs/experiment/tables.log",
    conda:
        CONDA_ENV
    params:
        detect=EXP["detect"],
        gain=EXP["sensor"]["gain"],
        g=EXP["g"],
    script:
        "../scripts/experiment_tables.py"


rule experiment_impacts:
    # the distributions and correlations at impact from the detections (the paper's plan),
    # against the truth of the synthetic recordings (experiment.impacts)
    input:
        EXP_SOURCES,
        events=rules.experiment_analyse.output.events,
        settings=rules.experiment_analyse.output.settings,
        truth_collisions=EXP_TRUTH["collisions"] if EXP_SYNTHETIC else [],
        truth_settings=EXP_TRUTH["settings"] if EXP_SYNTHETIC else [],
    output:
        EXPERIMENT_IMPACT_TABLE,
    log:
        "results/logs/experiment/impacts.log",
    conda:
        CONDA_ENV
    params:
        g=EXP["g"],
        eps=EXP["eps"] if EXP_SYNTHETIC else float("nan"),
    script:
        "../scripts/experiment_impacts.py"


rule experiment_figures:
    input:
        sources("analysis", "plots", "paper.py", "experiment", "sim"),
        unpack(lambda w: MODEL_CONSTANTS),
        events=rules.experiment_tables.output.events,
        energy=rules.experiment_tables.output.energy,
        truth=EXP_TRUTH["collisions"] if EXP_SYNTHETIC else [],
        recordings=EXP_RECORDINGS,
        injections=rules.experiment_analyse.output.injections,
    output:
        fig2=[
            report(
                "results/figures/fig2.png",
                caption="../report/experiment_fig2.rst",
                category="Experiment",
                labels={"name": "fig2", "kind": "figure"},
            ),
            "results/figures/fig2.pdf",
        ],
        fig3=[
            report(
                "results/figures/fig3.png",
                caption="../report/experiment_fig3.rst",
                category="Experiment",
                labels={"name": "fig3", "kind": "figure"},
            ),
            "results/figures/fig3.pdf",
        ],
        detection=[
            report(
                "results/figures/experiment_detection.png",
                caption="../report/experiment_detection.rst",
                category="Experiment",
                labels={"name": "experiment_detection", "kind": "figure"},
            ),
            "results/figures/experiment_detection.pdf",
        ],
        efficiency=[
            report(
                "results/figures/experiment_efficiency.png",
                caption="../report/experiment_efficiency.rst",
                category="Experiment",
                labels={"name": "experiment_efficiency", "kind": "figure"},
            ),
            "results/figures/experiment_efficiency.pdf",
        ],
        worst_flights=[
            report(
                "results/figures/experiment_worst_flights.png",
                caption="../report/experiment_worst_flights.rst",
                category="Experiment",
                labels={"name": "experiment_worst_flights", "kind": "figure"},
            ),
            "results/figures/experiment_worst_flights.pdf",
        ],
    log:
        "results/logs/experiment/figures.log",
    conda:
        CONDA_ENV
    params:
        eps=EXP["eps"],
        figures=EXP["figures"],
        model_line=MODEL_LINE,
    script:
        "../scripts/experiment_figures.py"
